/*
 * lipsync.hpp: a header-only C++17 RAII wrapper over lipsync.h.
 *
 *   g++ -std=c++17 -Wall -Wextra -Iinclude app.cpp -Ltarget/release -llipsync
 *
 * - lipsync::Session owns one lipsync_session (move-only; the destructor frees it).
 * - Every fallible call has a noexcept try_* form that returns the lipsync_status, for engines
 *   built without exceptions (Unreal's default, bEnableExceptions = false). When exceptions
 *   are on (__cpp_exceptions), the plain form throws lipsync::Error, whose what() is the
 *   library's lipsync_last_error() message, copied on the failing thread.
 * - Threads are the C header's: push_audio from one audio thread, push_phoneme / clear_after
 *   from any thread, sample / update / counters from one thread at a time (the game thread).
 *   try_push_audio and try_sample add nothing that allocates or locks.
 * - Session::try_create_recogniser / try_create_live_text make the sessions whose phonemes come
 *   from a decoder thread (feature `pocketsphinx`); without the feature they return
 *   LIPSYNC_STATUS_INVALID_CONFIG. lipsync_microphone.hpp chooses between the recogniser and the
 *   audio-only classifier for a microphone.
 * - calibrate_audio_only adapts the audio-only mode to a speaker and returns the JSON for the
 *   config's "audio_only_profiles" (a loading thread: ~50 ms for a few seconds of takes).
 * - try_measure_cepstral_mean measures the recogniser's start from a player's voice
 *   (lipsync_recogniser_cepstral_mean) and returns the JSON for recogniser_json's
 *   "cepstral_mean" (a loading thread: loads the model and decodes, ~0.2 s for 8 s).
 */
#ifndef LIPSYNC_HPP
#define LIPSYNC_HPP

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lipsync.h"

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define LIPSYNC_HPP_EXCEPTIONS 1
#include <exception>
#else
#define LIPSYNC_HPP_EXCEPTIONS 0
#endif

namespace lipsync {

/** The library's version string (static). */
inline const char *version() noexcept { return lipsync_version(); }

/** A static description of a status ("ok", "phoneme queue full", ...). */
inline const char *status_str(lipsync_status status) noexcept { return lipsync_status_str(status); }

/** This thread's last failure message (valid until the next failing call on this thread). */
inline const char *last_error() noexcept { return lipsync_last_error(); }

#if LIPSYNC_HPP_EXCEPTIONS
/** A failed call: its status and the library's message, copied when the call failed. */
class Error : public std::exception {
public:
    explicit Error(lipsync_status status)
        : status_(status), message_(std::string(lipsync_status_str(status)) + ": " + lipsync_last_error()) {}
    lipsync_status status() const noexcept { return status_; }
    const char *what() const noexcept override { return message_.c_str(); }

private:
    lipsync_status status_;
    std::string message_;
};

namespace detail {
inline void check(lipsync_status status) {
    if (status != LIPSYNC_STATUS_OK) {
        throw Error(status);
    }
}
}  // namespace detail
#endif

struct SessionDeleter {
    void operator()(lipsync_session *session) const noexcept { lipsync_session_free(session); }
};

class Session {
public:
    /** An empty session (no handle); fill it with try_create. */
    Session() noexcept = default;

#if LIPSYNC_HPP_EXCEPTIONS
    /** Makes a session from a JSON configuration (NULL or "" for the defaults); throws Error. */
    explicit Session(const char *config_json) { detail::check(try_create(config_json, *this)); }
    explicit Session(const std::string &config_json) : Session(config_json.c_str()) {}
#endif

    Session(Session &&) noexcept = default;
    Session &operator=(Session &&) noexcept = default;
    Session(const Session &) = delete;
    Session &operator=(const Session &) = delete;
    ~Session() = default;

    /** Makes a session into `out` (replacing what it held) or leaves `out` untouched. */
    static lipsync_status try_create(const char *config_json, Session &out) noexcept {
        lipsync_session *raw = nullptr;
        const lipsync_status status = lipsync_session_new(config_json, &raw);
        return out.adopt(status, raw);
    }

    /** A session whose phonemes come from the phone recogniser listening to the pushed audio
     *  (lipsync_session_new_recogniser: the microphone mode on human speech) into `out`, or
     *  `out` untouched. `recogniser_json`: NULL or "{}" for the defaults, or {"model_dir": ...,
     *  "output_delay_s": ..., "cepstral_mean": ...} (the start a calibration measured with
     *  try_measure_cepstral_mean below). LIPSYNC_STATUS_INVALID_CONFIG when the library was built without
     *  the `pocketsphinx` feature or the model is missing (last_error() says which): the cue to
     *  fall back to an "audio_only" session (lipsync_microphone.hpp does). Loads the model
     *  (~10–20 ms) and starts the decoder thread: a loading thread, never the audio thread. */
    static lipsync_status try_create_recogniser(const char *config_json, const char *recogniser_json,
                                                Session &out) noexcept {
        lipsync_session *raw = nullptr;
        const lipsync_status status = lipsync_session_new_recogniser(config_json, recogniser_json, &raw);
        return out.adopt(status, raw);
    }

    /** A session aligning each line's text to its audio as it arrives
     *  (lipsync_session_new_live_text) into `out`, or `out` untouched; give the lines with
     *  try_push_text / try_push_text_at. Statuses and threads as for try_create_recogniser. */
    static lipsync_status try_create_live_text(const char *config_json, const char *aligner_json,
                                               Session &out) noexcept {
        lipsync_session *raw = nullptr;
        const lipsync_status status = lipsync_session_new_live_text(config_json, aligner_json, &raw);
        return out.adopt(status, raw);
    }

    lipsync_session *get() const noexcept { return handle_.get(); }
    explicit operator bool() const noexcept { return handle_ != nullptr; }
    /** Frees the session now (only when no other thread calls it). */
    void reset() noexcept { handle_.reset(); }

    // --- audio thread -------------------------------------------------------------------
    /** `frames` interleaved frames (the configured channel count). Wait-free, no allocation. */
    lipsync_status try_push_audio(const float *interleaved, std::size_t frames) noexcept {
        return lipsync_session_push_audio(handle_.get(), interleaved, frames);
    }

    // --- any thread ---------------------------------------------------------------------
    /** One phoneme on the audio clock. The symbol is copied into a NUL-terminated buffer
     *  (on the stack up to 63 bytes); an embedded NUL ends the symbol. */
    lipsync_status try_push_phoneme(std::string_view symbol, double start_s, double end_s) noexcept {
        char small[64];
        if (symbol.size() < sizeof small) {
            std::memcpy(small, symbol.data(), symbol.size());
            small[symbol.size()] = '\0';
            return lipsync_session_push_phoneme(handle_.get(), small, start_s, end_s);
        }
        std::string big(symbol);  // a symbol this long is an error anyway; the library says which
        return lipsync_session_push_phoneme(handle_.get(), big.c_str(), start_s, end_s);
    }

    /** A batch, all or nothing (symbols must already be NUL-terminated). */
    lipsync_status try_push_phonemes(const lipsync_phoneme *items, std::size_t count) noexcept {
        return lipsync_session_push_phonemes(handle_.get(), items, count);
    }

    /** Live text sessions only: a line (UTF-8) that starts now, at the audio pushed so far;
     *  `out_id` (may be NULL) gets its number. Not audio-thread safe (pronounces and allocates). */
    lipsync_status try_push_text(const char *text, std::uint64_t *out_id = nullptr) noexcept {
        return lipsync_session_push_text(handle_.get(), text, out_id);
    }
    /** As try_push_text, for a line whose audio starts at start_s on the audio clock. */
    lipsync_status try_push_text_at(const char *text, double start_s, std::uint64_t *out_id = nullptr) noexcept {
        return lipsync_session_push_text_at(handle_.get(), text, start_s, out_id);
    }
    /** Live text sessions only: drops the lines being aligned and the phonemes after t_s. */
    lipsync_status try_clear_text_after(double t_s) noexcept {
        return lipsync_session_clear_text_after(handle_.get(), t_s);
    }

    /** Barge-in: cancels every phoneme after t_s. */
    lipsync_status try_clear_after(double t_s) noexcept {
        return lipsync_session_clear_after(handle_.get(), t_s);
    }

    // --- one thread at a time (the game thread) -------------------------------------------
    /** Weights (0-1) at t_s into out[0 .. channel_count()). No allocation, no lock. */
    lipsync_status try_sample(double t_s, float *out, std::size_t len) noexcept {
        return lipsync_session_sample(handle_.get(), t_s, out, len);
    }
    lipsync_status try_update() noexcept { return lipsync_session_update(handle_.get()); }
    /** The audio so far is complete: analyse it to its end (an utterance's last block is in). */
    lipsync_status try_flush_audio() noexcept { return lipsync_session_flush_audio(handle_.get()); }
    /** Drain and analyse on a worker thread polling every poll_s seconds; sample then only reads. */
    lipsync_status try_start_worker(double poll_s) noexcept {
        return lipsync_session_start_worker(handle_.get(), poll_s);
    }
    /** Seconds of audio the output includes (worker mode: analysed and published). */
    double analysed_s() noexcept { return lipsync_session_analysed_s(handle_.get()); }
    lipsync_status try_counters(lipsync_counters &out) const noexcept {
        return lipsync_session_counters(handle_.get(), &out);
    }

    // --- any thread, never fail on a live handle -----------------------------------------
    /// Seconds the output runs behind the audio clock (audio-only mode; 0 with phonemes).
    /// Any thread.
    double output_delay_s() const noexcept { return lipsync_session_output_delay_s(handle_.get()); }
    /// Seconds of audio a recogniser or live text session's decoder has decoded (0 for other
    /// sessions). Any thread; audio-thread safe (one atomic load).
    double decoded_s() const noexcept { return lipsync_session_decoded_s(handle_.get()); }
    /// The audio clock in seconds (frames pushed over the rate). Any thread.
    double audio_clock_s() const noexcept { return lipsync_session_audio_clock_s(handle_.get()); }

    lipsync_status try_latency(lipsync_latency &out) const noexcept {
        return lipsync_session_latency(handle_.get(), &out);
    }
    std::size_t channel_count() const noexcept { return lipsync_session_channel_count(handle_.get()); }
    /** NULL when out of range; owned by the session. */
    const char *channel_name(std::size_t index) const noexcept {
        return lipsync_session_channel_name(handle_.get(), index);
    }
    /** Allocating convenience: every channel name, in sample() order. */
    std::vector<std::string> channel_names() const {
        std::vector<std::string> names;
        names.reserve(channel_count());
        for (std::size_t i = 0; i < channel_count(); i++) {
            names.emplace_back(channel_name(i));
        }
        return names;
    }

#if LIPSYNC_HPP_EXCEPTIONS
    // Throwing forms. Not for the audio thread: throwing allocates.
    void push_audio(const float *interleaved, std::size_t frames) {
        detail::check(try_push_audio(interleaved, frames));
    }
    void push_phoneme(std::string_view symbol, double start_s, double end_s) {
        detail::check(try_push_phoneme(symbol, start_s, end_s));
    }
    void push_phonemes(const lipsync_phoneme *items, std::size_t count) {
        detail::check(try_push_phonemes(items, count));
    }
    void clear_after(double t_s) { detail::check(try_clear_after(t_s)); }
    void sample(double t_s, float *out, std::size_t len) { detail::check(try_sample(t_s, out, len)); }
    void update() { detail::check(try_update()); }
    void flush_audio() { detail::check(try_flush_audio()); }
    void start_worker(double poll_s) { detail::check(try_start_worker(poll_s)); }
    lipsync_counters counters() const {
        lipsync_counters c{};
        detail::check(try_counters(c));
        return c;
    }
    lipsync_latency latency() const {
        lipsync_latency l{};
        detail::check(try_latency(l));
        return l;
    }
#endif

private:
    /** Takes `raw` (what a constructor call wrote; call it after that call, not in the same
     *  expression: argument order is unspecified) when `status` is OK, else leaves this
     *  session as it was; returns `status`. */
    lipsync_status adopt(lipsync_status status, lipsync_session *raw) noexcept {
        if (status == LIPSYNC_STATUS_OK) {
            handle_.reset(raw);
        }
        return status;
    }

    std::unique_ptr<lipsync_session, SessionDeleter> handle_;
};

struct ProfilesDeleter {
    void operator()(lipsync_profiles *profiles) const noexcept { lipsync_profiles_free(profiles); }
};

/**
 * Audio-only calibration (lipsync_audio_only_calibrate): adapts the built-in profiles, or
 * `base_profiles_json` (a saved calibration), to one speaker from `count` takes, and writes the
 * profiles' JSON, for the config's "audio_only_profiles", into `json_out` (untouched on
 * failure). Not for the audio thread: it allocates and takes ~50 ms for a few seconds of takes.
 * Not noexcept: copying the ~355 KB JSON into `json_out` can throw std::bad_alloc (without
 * exceptions, an allocation failure aborts as for any std::string).
 */
inline lipsync_status try_calibrate_audio_only(const lipsync_calibration_take *takes, std::size_t count,
                                               std::uint32_t sample_rate, std::string &json_out,
                                               const char *base_profiles_json = nullptr) {
    lipsync_profiles *raw = nullptr;
    const lipsync_status status = lipsync_audio_only_calibrate(base_profiles_json, takes, count, sample_rate, &raw);
    if (status == LIPSYNC_STATUS_OK) {
        const std::unique_ptr<lipsync_profiles, ProfilesDeleter> owned(raw);
        json_out.assign(lipsync_profiles_json(owned.get()));
    }
    return status;
}

struct StringDeleter {
    void operator()(char *string) const noexcept { lipsync_string_free(string); }
};

/**
 * The recogniser's cepstral-mean start measured from a player's voice and microphone
 * (lipsync_recogniser_cepstral_mean): `count` mono samples at `sample_rate` (8-192 kHz) of the
 * player speaking, at least 3 s of speech (61–73 % of a reading's time counts: record 8 s); `recogniser_json`
 * as for Session::try_create_recogniser (NULL: the defaults; its "model_dir" names the model).
 * Writes {"start": [13 numbers], "prior_frames": 500} into `json_out` (untouched on failure):
 * pass it back as "cepstral_mean" and save it with the player's settings. Statuses:
 * LIPSYNC_STATUS_INVALID_ARGUMENT for too little speech (last_error() says how much was heard
 * and how much is needed), silence or a rate out of range; LIPSYNC_STATUS_INVALID_CONFIG for bad
 * JSON, a missing model or a library built without the `pocketsphinx` feature. A loading
 * thread, never the audio thread (loads the model and decodes: ~0.2 s for 8 s). Not noexcept:
 * copying into `json_out` can throw std::bad_alloc.
 */
inline lipsync_status try_measure_cepstral_mean(const float *samples, std::size_t count, std::uint32_t sample_rate,
                                                const char *recogniser_json, std::string &json_out) {
    char *raw = nullptr;
    const lipsync_status status = lipsync_recogniser_cepstral_mean(samples, count, sample_rate, recogniser_json, &raw);
    if (status == LIPSYNC_STATUS_OK) {
        const std::unique_ptr<char, StringDeleter> owned(raw);
        json_out.assign(owned.get());
    }
    return status;
}

#if LIPSYNC_HPP_EXCEPTIONS
/** try_calibrate_audio_only that returns the JSON and throws Error on failure. */
inline std::string calibrate_audio_only(const lipsync_calibration_take *takes, std::size_t count,
                                        std::uint32_t sample_rate, const char *base_profiles_json = nullptr) {
    std::string json;
    detail::check(try_calibrate_audio_only(takes, count, sample_rate, json, base_profiles_json));
    return json;
}
#endif

}  // namespace lipsync

#endif  // LIPSYNC_HPP
