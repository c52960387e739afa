/*
 * lipsync_playback.hpp: the timing logic of an engine plugin, engine-independent C++17 over
 * lipsync.hpp, so it is compiled and tested here (tests/cpp/playback.cpp, g++) against
 * simulated engine clocks. The Unreal component is a thin shell over it.
 *
 *   g++ -std=c++17 -Wall -Wextra -Iinclude app.cpp -Ltarget/release -llipsync
 *
 * - lipsync::InterpolatedClock: a clock that moves in audio-callback steps (frames pushed into
 *   the session, ~21 ms apart) made smooth and monotonic between steps with a smooth clock (in
 *   Unreal, FAudioDevice::GetInterpolatedAudioClock or FPlatformTime::Seconds).
 * - lipsync::TapPlayer: one character's lines, fed by a tap on the sound's own audio (Unreal:
 *   an ISourceBufferListener on its UAudioComponent, or a submix listener). The audio thread
 *   calls on_audio() for every block the tap sees; the game thread calls play() when it starts
 *   the sound and tick() every frame. The line's phonemes are stamped on the tap's own clock,
 *   which counts only audio it hears, and confirmed on the first block of the sound that reaches
 *   the tap, not on the game thread's clock at play(): a sound that starts buffers later
 *   (streamed, decoded, a busy mixer) stays in sync. The mouth samples
 *   output_latency_s behind the audio the tap has seen (the blocks still queued for the speaker).
 *   A pause or stop needs no call for timing (the tap stops, the clock runs out the audio in
 *   flight and holds); stop() cancels the rest of the line and lets the mouth relax; a seek is
 *   play() with the new start position.
 *
 * Threads: on_audio() is the one audio thread (wait-free: an atomic and try_push_audio, no
 * allocation, no lock); everything else is one game thread. play() allocates (it copies the
 * line); tick() does not.
 */
#ifndef LIPSYNC_PLAYBACK_HPP
#define LIPSYNC_PLAYBACK_HPP

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lipsync.hpp"

namespace lipsync {

/** A stepping clock made smooth: see the file header. Game thread. */
class InterpolatedClock {
public:
    /** An estimate this far from the stepping clock is a jump (a seek, a restart): follow it. */
    double snap_s = 0.15;
    /** Extrapolate at most this far past the last step; then hold (the source stalled). */
    double max_extrapolation_s = 0.2;
    /** The fraction of the error corrected per frame (bounded to [-0.5, +0.25] frames). */
    double gain = 0.1;

    double value() const noexcept { return value_; }

    /** Restarts at a known reading. */
    void reset(double raw_s, double wall_s) noexcept {
        started_ = true;
        moving_ = false;
        stalled_ = false;
        rejoining_ = false;
        raw_ = raw_s;
        value_ = raw_s;
        step_at_ = wall_s;
        last_wall_ = wall_s;
    }

    /** One frame: raw_s the stepping clock, wall_s the smooth clock, running whether the source
     *  plays (false: hold). Returns the estimate. */
    double update(double raw_s, double wall_s, bool running) noexcept {
        if (!started_) {
            reset(raw_s, wall_s);
            return value_;
        }
        const double dt = std::max(0.0, wall_s - last_wall_);
        const double frame_start = last_wall_;
        last_wall_ = wall_s;
        const bool stepped = raw_s != raw_;
        raw_ = raw_s;
        if (!running) {
            moving_ = false;
            if (stepped) value_ = raw_s;
            return value_;
        }
        if (!moving_) {
            // (Re)started: hold until the first step, then take it (it came within the frame).
            if (!stepped) return value_;
            moving_ = true;
            stalled_ = false;
            step_at_ = frame_start + dt * 0.5;
            value_ = raw_s + (wall_s - step_at_);
            return value_;
        }
        if (stepped) step_at_ = frame_start + dt * 0.5;
        const double since = wall_s - step_at_;
        const bool stalled = since > max_extrapolation_s;
        const double target = raw_s + std::min(since, max_extrapolation_s);
        const double predicted = value_ + dt;
        const double error = target - predicted;
        if (stepped && stalled_) rejoining_ = true;
        if (rejoining_) {
            // Steps again after a stall (the tap resumed, its first buffers not heard yet):
            // hold until the new steps catch up, never go back.
            if (target >= value_) rejoining_ = false;
            value_ = std::max(value_, target);
        } else if (std::fabs(error) > snap_s) {
            value_ = target;
        } else if (stalled) {
            value_ = std::max(value_, std::min(predicted, target));
        } else {
            value_ = predicted + std::max(-0.5 * dt, std::min(0.25 * dt, error * gain));
        }
        stalled_ = stalled;
        return value_;
    }

private:
    bool started_ = false;
    bool moving_ = false;
    bool stalled_ = false;
    bool rejoining_ = false;
    double raw_ = 0.0;
    double step_at_ = 0.0;
    double value_ = 0.0;
    double last_wall_ = 0.0;
};

/** One phoneme of a line, seconds from the line's start. */
struct LinePhoneme {
    std::string symbol;
    double start_s;
    double end_s;
};

/** One character's lines through a tap on its sound: see the file header. */
class TapPlayer {
public:
    /** session: mono (the tap downmixes); it must outlive the player. */
    explicit TapPlayer(Session &session) noexcept : session_(session) {
        clock_.max_extrapolation_s = output_latency_s_;
    }

    TapPlayer(const TapPlayer &) = delete;
    TapPlayer &operator=(const TapPlayer &) = delete;

    /** Seconds between the end of a block the tap sees and the moment it is heard: the mixer's
     *  queued buffers plus the block itself ((buffers + 1) x callback frames / rate). The mouth
     *  samples this far behind the tap, and after the tap stops it runs this far on. */
    void set_output_latency_s(double s) noexcept {
        output_latency_s_ = std::max(0.0, s);
        clock_.max_extrapolation_s = output_latency_s_;
    }
    double output_latency_s() const noexcept { return output_latency_s_; }

    /** Added to the sampling time: positive shows the mouth later. */
    double sync_offset_s = 0.0;
    /** After stop(), the mouth time runs on this long so the mouth relaxes. */
    double relax_s = 0.4;

    // ---- audio thread -----------------------------------------------------------------

    /** Every block the tap sees, mono. Stamps a line armed by play() on its first block. */
    lipsync_status on_audio(const float *mono, std::size_t frames) noexcept {
        if (armed_.load(std::memory_order_acquire) == kArmed) {
            start_clock_s_.store(session_.audio_clock_s(), std::memory_order_relaxed);
            armed_.store(kStarted, std::memory_order_release);
        }
        return session_.try_push_audio(mono, frames);
    }

    // ---- game thread ------------------------------------------------------------------

    /** The game starts the line's sound (from start_pos_s into it: a seek is a play). The
     *  phonemes go into the session when its first block reaches the tap. Allocates. */
    void play(const LinePhoneme *phonemes, std::size_t count, double start_pos_s = 0.0) {
        cancel_rest();
        line_.assign(phonemes, phonemes + count);
        batch_.reserve(count);
        start_pos_s_ = std::max(0.0, start_pos_s);
        stopped_ = false;
        // The tap's clock counts only audio it hears, so while the component is silent the
        // sound's first block will start exactly at the clock's current value: push the line on
        // that now, so its first phonemes get their onsets. The first block confirms it (or, when
        // other audio was still tapped in between, moves the line onto the real start).
        armed_.store(kArmed, std::memory_order_release);
        origin_s_ = session_.audio_clock_s() - start_pos_s_;
        push_line();
    }

    /** Plays the current line from start_pos_s (the sound was restarted there). */
    void seek(double start_pos_s) {
        std::vector<LinePhoneme> line;
        line.swap(line_);
        play(line.data(), line.size(), start_pos_s);
    }

    /** The sound stopped early (barge-in): the rest of the line is cancelled; the mouth relaxes. */
    void stop(double wall_s) noexcept {
        cancel_rest();
        armed_.store(kIdle, std::memory_order_release);
        stopped_ = true;
        stop_mouth_s_ = mouth_s_;
        stop_wall_s_ = wall_s;
    }

    /** One frame: wall_s is a smooth clock (seconds). Samples into out (channel_count floats). */
    lipsync_status tick(double wall_s, float *out, std::size_t len) noexcept {
        if (armed_.load(std::memory_order_acquire) == kStarted) {
            armed_.store(kIdle, std::memory_order_relaxed);
            const double origin = start_clock_s_.load(std::memory_order_relaxed) - start_pos_s_;
            if (std::fabs(origin - origin_s_) > 1e-9) {
                // Audio of something else reached the tap between play() and the line's start.
                session_.try_clear_after(std::min(origin_s_ + start_pos_s_, mouth_s_));
                origin_s_ = origin;
                push_line();
            }
        }
        // In audio-only mode (a microphone) the estimate itself runs output_delay_s behind the
        // newest audio: never sample closer to the tap than that (the clock runs up to one block
        // past the last one tapped, so keep a block more, and clamp).
        const double raw = session_.audio_clock_s();
        if (raw > last_raw_s_) last_block_s_ = raw - last_raw_s_;
        last_raw_s_ = raw;
        const double delay = session_.output_delay_s();
        const double behind = delay > 0.0 ? std::max(output_latency_s_, delay + last_block_s_) : output_latency_s_;
        clock_.max_extrapolation_s = behind;
        double t = clock_.update(raw, wall_s, true) - behind;
        if (delay > 0.0) t = std::min(t, raw - delay);
        if (stopped_) t = std::max(t, stop_mouth_s_ + std::min(std::max(0.0, wall_s - stop_wall_s_), relax_s));
        mouth_s_ = std::max(0.0, t + sync_offset_s);
        return session_.try_sample(mouth_s_, out, len);
    }

    /** The session time the mouth was last sampled at. */
    double mouth_s() const noexcept { return mouth_s_; }
    /** The line position the mouth shows (seconds from the line's start). */
    double line_position_s() const noexcept { return mouth_s_ - sync_offset_s - origin_s_; }
    /** Phonemes the session refused when the line went in (0 unless the line is too long). */
    std::size_t refused() const noexcept { return refused_; }
    const InterpolatedClock &clock() const noexcept { return clock_; }

private:
    enum : int { kIdle = 0, kArmed = 1, kStarted = 2 };

    void cancel_rest() noexcept {
        if (pushed_) session_.try_clear_after(mouth_s_);
        pushed_ = false;
    }

    void push_line() noexcept {
        batch_.clear();
        for (const LinePhoneme &p : line_) {
            if (p.end_s <= start_pos_s_) continue;
            lipsync_phoneme item;
            item.symbol = p.symbol.c_str();
            item.start_s = origin_s_ + std::max(p.start_s, start_pos_s_);
            item.end_s = origin_s_ + p.end_s;
            batch_.push_back(item);
        }
        refused_ = 0;
        if (!batch_.empty() && session_.try_push_phonemes(batch_.data(), batch_.size()) != LIPSYNC_STATUS_OK) {
            refused_ = batch_.size();
        }
        pushed_ = true;
    }

    Session &session_;
    InterpolatedClock clock_;
    double output_latency_s_ = 0.064;
    std::vector<LinePhoneme> line_;
    std::vector<lipsync_phoneme> batch_;
    std::atomic<int> armed_{kIdle};
    std::atomic<double> start_clock_s_{0.0};
    double start_pos_s_ = 0.0;
    double origin_s_ = 0.0;
    double mouth_s_ = 0.0;
    double last_raw_s_ = 0.0;
    double last_block_s_ = 0.0;
    double stop_mouth_s_ = 0.0;
    double stop_wall_s_ = 0.0;
    bool stopped_ = false;  // stop() was called: the mouth relaxes
    bool pushed_ = false;
    std::size_t refused_ = 0;
};

}  // namespace lipsync

#endif
