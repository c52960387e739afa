/*
 * lipsync_playback.hpp: the timing logic of an engine plugin, engine-independent C++17 over
 * lipsync.hpp, so it is compiled and tested here (tests/cpp/playback.cpp, g++) against
 * simulated engine clocks. The Unreal component is a thin shell over it.
 *
 *   g++ -std=c++17 -Wall -Wextra -Iinclude app.cpp -Ltarget/release -llipsync
 *
 * - lipsync::InterpolatedClock: a clock that moves in audio-callback steps (frames pushed into
 *   the session, ~21 ms apart) made smooth and monotonic between steps with a smooth clock (in
 *   Unreal, FPlatformTime::Seconds).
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
 * - lipsync::CaptureInput: a microphone's capture callbacks (Unreal: Audio::FAudioCapture's
 *   FOnAudioCaptureFunction, on the capture thread) into a TapPlayer whose session is in
 *   "mode": "audio_only": downmixes, and fills a jump in the stream time (buffers the device
 *   dropped) with silence, so the session's clock stays on the device's. The TapPlayer then
 *   samples at least the session's output_delay_s behind the newest captured audio.
 * - lipsync::CalibrationRecorder: the audio-only calibration flow (one take per prompted mouth
 *   shape, recorded from the capture thread, then try_calibrate_audio_only).
 * - lipsync::parse_alignment_tsv: aligner TSV/CSV lines into LinePhonemes (C#'s
 *   LipsyncAlignment.ParseTsv's rules; PlayLine and PushAlignmentTsv in Unreal use it).
 *
 * Threads: on_audio() and CaptureInput::on_capture() are the one audio (or capture) thread
 * (wait-free: an atomic and try_push_audio, no allocation, no lock); everything else is one game
 * thread. play() allocates (it copies the line); tick() does not.
 *
 * The smooth clock given to tick() need not run at the audio device's rate: the estimate eases
 * onto each step of the tap's clock, so a device drifting 0.1 % from it stays in sync
 * (tests/cpp/playback.cpp "drift"). It should be smooth frame to frame (Unreal's
 * FAudioDevice::GetInterpolatedAudioClock is not: it restarts from each mixer callback at the
 * time the render thread recorded it).
 */
#ifndef LIPSYNC_PLAYBACK_HPP
#define LIPSYNC_PLAYBACK_HPP

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>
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
        // The clock moves by one or more callbacks per frame; keep the largest such step (a
        // stall's catch-up over 0.1 s aside), so the distance behind does not judder with them.
        const double raw = session_.audio_clock_s();
        if (raw > last_raw_s_ && raw - last_raw_s_ <= 0.1) last_block_s_ = std::max(last_block_s_, raw - last_raw_s_);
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

/** The audio-only calibration flow, fed from the capture thread: one take per prompted mouth shape
 *  (prompt()), recorded once begin() is called until it holds take_s seconds; then calibrate()
 *  (lipsync::try_calibrate_audio_only) returns the profiles JSON for the config's
 *  "audio_only_profiles". C#: LipsyncMicCalibration. Threads: append() the capture thread (no
 *  allocation, no lock); everything else the game thread; calibrate() a loading thread. */
class CalibrationRecorder {
public:
    /** visemes: e.g. {"AAA", "IEE", "UUU", "MMM"} (see lipsync_calibration_take). Allocates. */
    CalibrationRecorder(std::vector<std::string> visemes, double take_s, int sample_rate)
        : visemes_(std::move(visemes)), rate_(sample_rate > 0 ? sample_rate : 1), take_rates_(visemes_.size(), 0) {
        const auto n = static_cast<std::size_t>(std::llround(std::max(0.0, take_s) * rate_));
        takes_.assign(visemes_.size(), std::vector<float>(std::max<std::size_t>(n, 1)));
    }

    std::size_t count() const noexcept { return visemes_.size(); }
    /** The take being prompted or recorded (count() when every take is in). */
    std::size_t current() const noexcept { return current_.load(std::memory_order_acquire); }
    bool complete() const noexcept { return current() >= visemes_.size(); }
    /** The shape to show the player, or nullptr when done. */
    const char *prompt() const noexcept { return complete() ? nullptr : visemes_[current()].c_str(); }
    bool recording() const noexcept { return recording_.load(std::memory_order_acquire); }

    /** Starts recording the current take (the player holds the prompted shape). Game thread. */
    void begin() noexcept { start(0); }

    /** begin(), noting the rate the take is fed at (the capture device's, now): sample_rate()
     *  gives it back after the device is closed, and calibrate() measures the take at it. A rate
     *  of 0 or less: unknown. Game thread. */
    void begin(int fed_sample_rate) noexcept { start(fed_sample_rate > 0 ? fed_sample_rate : 0); }

    /** The rate the last take was begun at with begin(int), or 0 when it is unknown (begun with
     *  begin(), or never begun). */
    int sample_rate() const noexcept { return fed_rate_; }

    /** Starts over. Game thread, while not recording. */
    void restart() noexcept {
        if (!recording()) current_.store(0, std::memory_order_release);
    }

    /** Mono frames from the capture thread: copied into the current take while recording; a
     *  full take stops recording and moves to the next prompt. */
    void append(const float *mono, std::size_t n) noexcept {
        if (!recording_.load(std::memory_order_acquire)) return;
        std::vector<float> &take = takes_[current_.load(std::memory_order_relaxed)];
        const std::size_t k = std::min(n, take.size() - filled_);
        std::copy(mono, mono + k, take.begin() + static_cast<std::ptrdiff_t>(filled_));
        filled_ += k;
        if (filled_ == take.size()) {
            current_.fetch_add(1, std::memory_order_release);
            recording_.store(false, std::memory_order_release);
        }
    }

    /** The recorded takes (valid once complete()). */
    const std::vector<float> &take(std::size_t i) const noexcept { return takes_[i]; }
    const std::string &viseme(std::size_t i) const noexcept { return visemes_[i]; }

    /** Why calibrate() would refuse without calling the library (lipsync::last_error() is then
     *  not set): not every take is in, or begin(int) noted two different rates for the takes (the
     *  device changed between them: record them again). nullptr when it would not. */
    const char *refusal() const noexcept {
        if (!complete()) return "not every take is in";
        return fed_rate() < 0 ? "the takes were recorded at two sample rates (the device changed): record them again"
                              : nullptr;
    }

    /** Calibrates from the takes into json_out: LIPSYNC_STATUS_INVALID_ARGUMENT when refusal()
     *  says why, else try_calibrate_audio_only's status. The takes are measured at the rate
     *  begin(int) noted for them (a take begun with begin() at the others'), else at the
     *  constructor's: a recorder made before the device was opened guessed its rate. The takes'
     *  length in samples is still the constructor's rate times take_s, so a take fed at another
     *  rate lasts longer or shorter in seconds. A loading thread (tens of ms). */
    lipsync_status calibrate(std::string &json_out, const char *base_profiles_json = nullptr) const {
        if (refusal() != nullptr) return LIPSYNC_STATUS_INVALID_ARGUMENT;
        const int rate = fed_rate() > 0 ? fed_rate() : rate_;
        std::vector<lipsync_calibration_take> items(visemes_.size());
        for (std::size_t i = 0; i < items.size(); i++) {
            items[i].viseme = visemes_[i].c_str();
            items[i].samples = takes_[i].data();
            items[i].sample_count = takes_[i].size();
        }
        return try_calibrate_audio_only(items.data(), items.size(), static_cast<std::uint32_t>(rate), json_out,
                                        base_profiles_json);
    }

private:
    /** The one rate begin(int) noted for the takes; 0: none noted; -1: two different ones. */
    int fed_rate() const noexcept {
        int rate = 0;
        for (const int fed : take_rates_) {
            if (fed > 0 && rate > 0 && fed != rate) return -1;
            if (fed > 0) rate = fed;
        }
        return rate;
    }

    void start(int fed_sample_rate) noexcept {
        if (complete() || recording()) return;
        fed_rate_ = fed_sample_rate;
        take_rates_[current()] = fed_sample_rate;
        filled_ = 0;
        recording_.store(true, std::memory_order_release);
    }

    std::vector<std::string> visemes_;
    int rate_;
    std::vector<int> take_rates_;  // each take's rate from begin(int); 0: unknown
    int fed_rate_ = 0;
    std::vector<std::vector<float>> takes_;
    std::atomic<std::size_t> current_{0};
    std::atomic<bool> recording_{false};
    std::size_t filled_ = 0;  // the capture thread's, while recording
};

/** A capture device into a TapPlayer: see the file header. on_capture: the capture thread. */
class CaptureInput {
public:
    /** sample_rate: the session's (and the device's) rate; player must outlive this. */
    CaptureInput(TapPlayer &player, int sample_rate) noexcept : player_(player), rate_(sample_rate > 0 ? sample_rate : 1) {}

    CaptureInput(const CaptureInput &) = delete;
    CaptureInput &operator=(const CaptureInput &) = delete;

    /** The longest gap filled with silence, seconds (a longer one is cut to it). */
    double max_gap_s = 2.0;

    /** Game thread: records calibration takes from the captured audio (nullptr: none). The
     *  recorder must outlive the capture, or be unset first. */
    void set_recorder(CalibrationRecorder *recorder) noexcept { recorder_.store(recorder, std::memory_order_release); }

    /** One capture callback: `frames` interleaved frames of `channels`, the stream time of its
     *  first frame (seconds), whether the device reported an overflow. Returns the last push's
     *  status. No allocation, no lock. */
    lipsync_status on_capture(const float *interleaved, std::size_t frames, int channels, double stream_time_s,
                              bool overflow) noexcept {
        if (interleaved == nullptr || channels <= 0) return LIPSYNC_STATUS_NULL_ARGUMENT;
        if (overflow) overflows_.fetch_add(1, std::memory_order_relaxed);
        lipsync_status status = LIPSYNC_STATUS_OK;
        if (!started_) {
            started_ = true;
            origin_s_ = stream_time_s;
        } else {
            // Frames the device produced that never reached us: keep the clock on the device's.
            const double expected = origin_s_ + static_cast<double>(pushed_) / rate_;
            const double missing_s = stream_time_s - expected;
            if (missing_s * rate_ >= 1.0) {
                const auto missing = static_cast<std::uint64_t>(std::llround(std::min(missing_s, max_gap_s) * rate_));
                gaps_.fetch_add(1, std::memory_order_relaxed);
                silence_.fetch_add(missing, std::memory_order_relaxed);
                std::fill(mono_, mono_ + kChunk, 0.0f);
                for (std::uint64_t done = 0; done < missing;) {
                    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, missing - done));
                    status = player_.on_audio(mono_, n);
                    done += n;
                }
                // A gap cut to max_gap_s: what is left of it is not time the clock counts.
                pushed_ += missing;
                origin_s_ = stream_time_s - static_cast<double>(pushed_) / rate_;
            }
        }
        const float scale = 1.0f / static_cast<float>(channels);
        for (std::size_t done = 0; done < frames;) {
            const std::size_t n = std::min(kChunk, frames - done);
            for (std::size_t f = 0; f < n; f++) {
                const float *frame = interleaved + (done + f) * static_cast<std::size_t>(channels);
                float sum = 0.0f;
                for (int c = 0; c < channels; c++) sum += frame[c];
                mono_[f] = sum * scale;
            }
            status = player_.on_audio(mono_, n);
            if (CalibrationRecorder *recorder = recorder_.load(std::memory_order_acquire)) recorder->append(mono_, n);
            done += n;
        }
        pushed_ += frames;
        return status;
    }

    /** Gaps filled with silence, frames of it, and overflows the device reported. Any thread. */
    std::uint64_t gaps() const noexcept { return gaps_.load(std::memory_order_relaxed); }
    std::uint64_t silence_frames() const noexcept { return silence_.load(std::memory_order_relaxed); }
    std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }

private:
    static constexpr std::size_t kChunk = 512;
    TapPlayer &player_;
    double rate_;
    bool started_ = false;
    double origin_s_ = 0.0;     // the stream time of the first frame pushed
    std::uint64_t pushed_ = 0;  // frames pushed, silence included
    std::atomic<std::uint64_t> gaps_{0};
    std::atomic<std::uint64_t> silence_{0};
    std::atomic<std::uint64_t> overflows_{0};
    std::atomic<CalibrationRecorder *> recorder_{nullptr};
    float mono_[kChunk];
};

/** Aligner TSV/CSV lines (start_s, end_s, phoneme[, stress digit]) into phonemes: a line that is
 *  empty, starts with '#' or whose first field is not a number (a header) is skipped; a tab in the
 *  line makes tabs the separator, else commas; an ARPAbet stress column is appended (AA + 1 ->
 *  AA1). C#'s LipsyncAlignment.ParseTsv reads the same lines the same way, but throws on a
 *  malformed line after the first; this skips it (Unreal builds without exceptions). Allocates. */
inline std::vector<LinePhoneme> parse_alignment_tsv(std::string_view text) {
    std::vector<LinePhoneme> out;
    auto trim = [](std::string_view v) {
        while (!v.empty() && (v.front() == ' ' || v.front() == '\t' || v.front() == '\r')) v.remove_prefix(1);
        while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\r')) v.remove_suffix(1);
        return v;
    };
    auto number = [](std::string_view v, double &out_value) {
        if (v.empty()) return false;
        const std::string copy(v);
        char *end = nullptr;
        out_value = std::strtod(copy.c_str(), &end);
        return end == copy.c_str() + copy.size();
    };
    while (!text.empty()) {
        const std::size_t nl = text.find('\n');
        std::string_view line = text.substr(0, nl);
        text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (trim(line).empty() || trim(line).front() == '#') continue;
        const char sep = line.find('\t') != std::string_view::npos ? '\t' : ',';
        std::vector<std::string_view> fields;
        for (std::size_t at = 0;;) {
            const std::size_t next = line.find(sep, at);
            fields.push_back(trim(line.substr(at, next == std::string_view::npos ? std::string_view::npos : next - at)));
            if (next == std::string_view::npos) break;
            at = next + 1;
        }
        double start = 0.0, end = 0.0;
        if (fields.size() < 2 || !number(fields[0], start) || !number(fields[1], end)) continue;
        std::string symbol(fields.size() > 2 ? fields[2] : std::string_view());
        if (fields.size() > 3 && fields[3].size() == 1 && fields[3][0] >= '0' && fields[3][0] <= '9') symbol += fields[3];
        out.push_back({symbol, start, end});
    }
    return out;
}

}  // namespace lipsync

#endif
