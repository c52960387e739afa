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
 * Threads: a loading or the game thread (the recogniser loads its model, ~0.2 s, and starts its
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
};

/** What create_microphone_session made. */
struct MicrophoneChoice {
    MicrophoneEngine engine = MicrophoneEngine::Classifier;
    /** LIPSYNC_STATUS_OK when `out` holds a session; else the classifier's own failure (a bad
     *  config), and `out` is untouched. */
    lipsync_status status = LIPSYNC_STATUS_OK;
    /** Why the classifier runs (empty when the recogniser does). */
    std::string reason;

    bool ok() const noexcept { return status == LIPSYNC_STATUS_OK; }
    /** One line for a log: "recogniser" or "classifier (<reason>)". */
    std::string describe() const {
        std::string line = microphone_engine_name(engine);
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

/** The recogniser_json of lipsync_session_new_recogniser for these options. */
inline std::string recogniser_json(const MicrophoneOptions &options) {
    std::string json = "{\"model_dir\": " + json_string(options.model_dir);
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
 * refuses for any reason falls back to the classifier, with the library's message as the reason.
 */
inline MicrophoneChoice create_microphone_session(const char *config_json, const MicrophoneOptions &options,
                                                  Session &out) {
    MicrophoneChoice choice;
    if (!options.use_recogniser) {
        choice.reason = "the recogniser is switched off";
    } else if (!options.model_found) {
        choice.reason = "no recogniser model at " + options.model_dir;
    } else {
        const std::string recogniser = recogniser_json(options);
        if (Session::try_create_recogniser(config_json, recogniser.c_str(), out) == LIPSYNC_STATUS_OK) {
            choice.engine = MicrophoneEngine::Recogniser;
            return choice;
        }
        choice.reason = last_error();
    }
    choice.status = Session::try_create(config_json, out);
    return choice;
}

}  // namespace lipsync

#endif  // LIPSYNC_MICROPHONE_HPP
