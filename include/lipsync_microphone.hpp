/*
 * lipsync_microphone.hpp: which engine a microphone session runs, engine-independent C++17 over
 * lipsync.hpp, so the choice is compiled and tested here (tests/cpp/microphone.cpp, g++) and the
 * Unreal microphone component only resolves the model directory and logs the answer.
 *
 *   g++ -std=c++17 -Wall -Wextra -Iinclude app.cpp target/release/liblipsync.a -lpthread -ldl -lm
 *
 * lipsync::create_microphone_session makes the phone recogniser's session
 * (Session::try_create_recogniser: PocketSphinx's phones into the phoneme-driven model, declared
 * delay 200 ms, feature `pocketsphinx`) when it is wanted and its model directory was found, and
 * the audio-only classifier's session ("mode": "audio_only", 82.5 ms) otherwise, or when the
 * recogniser refuses (a library built without the feature, a model that does not load). The
 * answer says which it made and why. Both are ordinary sessions: lipsync::TapPlayer and
 * lipsync::CaptureInput (lipsync_playback.hpp) drive either, sampling at least the session's
 * output_delay_s behind the newest audio.
 *
 * Calibration to a player's voice: record the player reading for 8 s (a CalibrationRecorder
 * with one prompt, fed by CaptureInput as for the classifier's takes), measure the recogniser's
 * start with measure_voice_calibration, save the JSON with the player's settings and give it as
 * MicrophoneOptions::cepstral_mean. A saved start the library refuses (a damaged save) does not
 * cost the player the recogniser: it runs with the default start, and the choice says why.
 *
 * Threads: a loading or the game thread (the recogniser loads its model, ~10–20 ms, and starts its
 * decoder thread); never the audio thread. Allocates.
 */
#ifndef LIPSYNC_MICROPHONE_HPP
#define LIPSYNC_MICROPHONE_HPP

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "lipsync.hpp"

namespace lipsync {

/** The engine behind a microphone session. */
enum class MicrophoneEngine {
    /** The audio-only classifier ("mode": "audio_only"). */
    Classifier,
    /** The phone recogniser (lipsync_session_new_recogniser). */
    Recogniser,
};

inline const char *microphone_engine_name(MicrophoneEngine engine) noexcept {
    return engine == MicrophoneEngine::Recogniser ? "recogniser" : "classifier";
}

/** What the engine asks for. */
struct MicrophoneOptions {
    /** Try the recogniser at all (Unreal: ULipsyncMicrophoneComponent::bUseRecogniser). */
    bool use_recogniser = true;
    /** The model directory, holding the acoustic model en-us/ (UTF-8 path). */
    std::string model_dir;
    /** The engine found model_dir/en-us (Unreal: FPaths::DirectoryExists). When false the
     *  recogniser is not tried, so the library does not log a failed model load. */
    bool model_found = false;
    /** The recogniser's declared delay, seconds; negative: the library's default (0.2). */
    double recogniser_delay_s = -1.0;
    /** The recogniser's cepstral-mean start: the JSON measure_voice_calibration gave (saved with
     *  the player's settings), or "\"adaptive\"" / "\"library\""; empty: the default start
     *  (Unreal: ULipsyncMicrophoneComponent::RecogniserCalibration). */
    std::string cepstral_mean;
};

/** What create_microphone_session made. */
struct MicrophoneChoice {
    MicrophoneEngine engine = MicrophoneEngine::Classifier;
    /** LIPSYNC_STATUS_OK when `out` holds a session; else the classifier's own failure (a bad
     *  config), and `out` is untouched. */
    lipsync_status status = LIPSYNC_STATUS_OK;
    /** Why the classifier runs (empty when the recogniser does). */
    std::string reason;
    /** Why options.cepstral_mean was not used (empty when it was, or none was given): the
     *  library refused it, and the recogniser runs with the default start. */
    std::string calibration_problem;
    /** The recogniser runs from a measured start: options.cepstral_mean is a {"start": ...}
     *  object the library took (not "adaptive", "library" or null, which are no calibration). */
    bool calibrated = false;

    bool ok() const noexcept { return status == LIPSYNC_STATUS_OK; }
    /** One line for a log: "recogniser", "recogniser, calibrated", "recogniser (calibration
     *  refused: <why>)" or "classifier (<reason>)". */
    std::string describe() const {
        std::string line = microphone_engine_name(engine);
        if (calibrated) line += ", calibrated";
        if (!calibration_problem.empty()) line += " (calibration refused: " + calibration_problem + ")";
        if (!reason.empty()) line += " (" + reason + ")";
        return line;
    }
};

/** A JSON string literal: quotes, backslashes and control characters escaped. */
inline std::string json_string(std::string_view text) {
    std::string out = "\"";
    for (const char ch : text) {
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (static_cast<unsigned char>(ch) < 0x20) {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(ch)));
            out += escaped;
        } else {
            out += ch;
        }
    }
    out += '"';
    return out;
}

/** True when `cepstral_mean` is a measured start, a JSON object with "start" (what
 *  measure_voice_calibration gives), not "\"adaptive\"", "\"library\"" or null. Whether the
 *  library takes it is the library's to say. */
inline bool is_measured_start(std::string_view cepstral_mean) noexcept {
    const std::size_t at = cepstral_mean.find_first_not_of(" \t\r\n");
    return at != std::string_view::npos && cepstral_mean[at] == '{' && cepstral_mean.find("\"start\"") != std::string_view::npos;
}

/** The recogniser_json of lipsync_session_new_recogniser for these options (with their
 *  cepstral_mean when `calibrated` and it is not empty). */
inline std::string recogniser_json(const MicrophoneOptions &options, bool calibrated = true) {
    std::string json = "{\"model_dir\": " + json_string(options.model_dir);
    if (calibrated && !options.cepstral_mean.empty()) json += ", \"cepstral_mean\": " + options.cepstral_mean;
    if (options.recogniser_delay_s >= 0.0) {
        // Whole microseconds as integers: "%f" would write the locale's decimal separator (a
        // game that set a comma locale would get "0,200000", which is not JSON).
        const long long us = std::llround(options.recogniser_delay_s * 1e6);
        char delay[64];
        std::snprintf(delay, sizeof delay, ", \"output_delay_s\": %lld.%06lld", us / 1000000, us % 1000000);
        json += delay;
    }
    return json + "}";
}

/**
 * Makes the microphone's session into `out`: see the file header. `config_json` is the session's
 * configuration in "mode": "audio_only" (rate, one channel, rig, voice, "audio_only_profiles");
 * the recogniser takes the same one (the library sets its mode and alphabet). A recogniser that
 * refuses options.cepstral_mean (its message names cepstral_mean) is made again with the default
 * start (calibration_problem says why); one that refuses for any other reason (no model, the
 * library built without the recogniser) falls back to the classifier at once, with the library's
 * message as the reason.
 */
inline MicrophoneChoice create_microphone_session(const char *config_json, const MicrophoneOptions &options,
                                                  Session &out) {
    MicrophoneChoice choice;
    if (!options.use_recogniser) {
        choice.reason = "the recogniser is switched off";
    } else if (!options.model_found) {
        choice.reason = "no recogniser model at " + options.model_dir;
    } else {
        const bool with_calibration = !options.cepstral_mean.empty();
        std::string recogniser = recogniser_json(options, true);
        if (Session::try_create_recogniser(config_json, recogniser.c_str(), out) == LIPSYNC_STATUS_OK) {
            choice.engine = MicrophoneEngine::Recogniser;
            choice.calibrated = with_calibration && is_measured_start(options.cepstral_mean);
            return choice;
        }
        choice.reason = last_error();
        if (with_calibration && choice.reason.find("cepstral_mean") != std::string::npos) {
            // The start is what was refused: try once more without it.
            const std::string refused = choice.reason;
            recogniser = recogniser_json(options, false);
            if (Session::try_create_recogniser(config_json, recogniser.c_str(), out) == LIPSYNC_STATUS_OK) {
                choice.engine = MicrophoneEngine::Recogniser;
                choice.reason.clear();
                choice.calibration_problem = refused;
                return choice;
            }
            choice.reason = last_error();
        }
    }
    choice.status = Session::try_create(config_json, out);
    return choice;
}

/**
 * The recogniser's start measured from a take of the player speaking (try_measure_cepstral_mean
 * with options' model directory): `count` mono samples at `sample_rate`, e.g. a
 * CalibrationRecorder's take(0). Writes the JSON for MicrophoneOptions::cepstral_mean into
 * `json_out` (untouched on failure) and returns the status; on failure `problem` gets the
 * library's message (for too little speech: how much was heard and how much is needed, 3 s).
 * A loading thread, or the game thread behind a calibration screen: it loads the model and
 * decodes the take (~0.2 s for 8 s); never the audio thread. Allocates.
 */
inline lipsync_status measure_voice_calibration(const float *samples, std::size_t count, int sample_rate,
                                                const MicrophoneOptions &options, std::string &json_out,
                                                std::string &problem) {
    if (!options.model_found) {
        problem = "no recogniser model at " + options.model_dir;
        return LIPSYNC_STATUS_INVALID_CONFIG;
    }
    const std::string recogniser = recogniser_json(options, false);
    const lipsync_status status = try_measure_cepstral_mean(
        samples, count, static_cast<std::uint32_t>(sample_rate > 0 ? sample_rate : 0), recogniser.c_str(), json_out);
    if (status != LIPSYNC_STATUS_OK) problem = last_error();
    return status;
}

}  // namespace lipsync

#endif  // LIPSYNC_MICROPHONE_HPP
