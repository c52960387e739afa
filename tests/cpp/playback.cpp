// The Unreal plugin's timing logic (include/lipsync_playback.hpp) against a simulated engine: a
// mixer that renders the sound in 21 ms blocks and hands each to the tap (the source buffer
// listener) as it renders it, queued buffers between the tap and the speaker, a sound that
// starts at a block boundary buffers after Play, and game frames on a jittered clock. One case
// per run (tests/bindings.rs has one #[test] per case):
//
//   g++ -std=c++17 -Iinclude tests/cpp/playback.cpp target/release/liblipsync.a -lpthread -ldl -lm
//   ./playback DIR CASE        CASE: long-line pause seek stop smooth late-start audio-only
//                                    drift capture calibration tsv
//
// DIR holds audio.f32 (16 kHz mono) and phonemes.tsv (from tests/bindings.rs). The rig is
// "paper", so a closure is the MMM channel. "In sync" compares the line position the mouth
// shows with the position the simulated listener hears.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "lipsync_playback.hpp"

static std::atomic<long> g_allocations{0};
void *operator new(std::size_t n) {
    g_allocations++;
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
// noinline: with it inlined, g++ 12 -O1 takes the free() for a mismatched delete (-Wmismatched-new-delete).
[[gnu::noinline]] void operator delete(void *p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void *p, std::size_t) noexcept { std::free(p); }

namespace {

constexpr int kRate = 16000;
constexpr int kBlock = 336;  // 21 ms
constexpr double kBlockS = static_cast<double>(kBlock) / kRate;
constexpr int kQueued = 2;   // buffers between the tap and the speaker
const char *kConfig = R"({"sample_rate": 16000, "alphabet": "ipa", "rig": "paper", "ring_s": 4.0})";

int failures = 0;
std::vector<float> audio;
std::vector<lipsync::LinePhoneme> phonemes;
double clip_s = 0;
std::size_t mmm = 0, jaw = 0, rest_channel = 0;
unsigned rng = 12345;

void expect(bool ok, const std::string &what) {
    if (!ok) {
        std::fprintf(stderr, "FAIL: %s\n", what.c_str());
        failures++;
    }
}

double jitter() {
    rng = rng * 1664525u + 1013904223u;
    return ((rng >> 8) / static_cast<double>(1 << 24) - 0.5) * 0.2;
}

bool is_bilabial(const std::string &s) { return s == "p" || s == "b" || s == "m"; }

std::vector<lipsync::LinePhoneme> line_of(double line_s) {
    std::vector<lipsync::LinePhoneme> line;
    for (double at = 0; at + clip_s <= line_s + 1e-9; at += clip_s) {
        for (const auto &p : phonemes) line.push_back({p.symbol, p.start_s + at, p.end_s + at});
    }
    return line;
}

float sample_at(std::size_t i) { return audio[i % audio.size()]; }

/** The mixer, the sound and the tap. */
struct Engine {
    lipsync::Session session{kConfig};
    lipsync::TapPlayer player{session};
    std::vector<float> weights;
    double fps;
    double wall = 1.0;
    double line_s;
    // The sound: rendering from `pos` (line seconds) from block `next_block` on, if playing.
    bool playing = false;
    long next_block = 0;   // the next block boundary index the mixer renders at
    long start_block = 0;  // the sound renders from this boundary on
    double pos = 0;
    // Rendered blocks: (wall at render, line position) for the heard position.
    std::vector<std::pair<double, double>> rendered;
    double idle_heard = 0;  // heard position before anything was rendered
    double period = kBlockS;  // wall seconds per mixer block (less than kBlockS: the audio device runs fast)
    std::vector<float> block;

    Engine(double line_length_s, double frames_per_s) : fps(frames_per_s), line_s(line_length_s), block(kBlock) {
        player.set_output_latency_s((kQueued + 1) * kBlockS);
        weights.resize(session.channel_count());
        rendered.reserve(1 << 16);
        next_block = static_cast<long>(std::floor(wall / period)) + 1;
    }

    /** The game starts (or restarts) the sound at position `at`, `delay` blocks late. */
    void play(const std::vector<lipsync::LinePhoneme> &line, double at, int delay) {
        player.play(line.data(), line.size(), at);
        start_sound(at, delay);
    }
    void start_sound(double at, int delay) {
        playing = true;
        pos = at;
        start_block = static_cast<long>(std::floor(wall / period)) + 1 + delay;
    }
    void pause() { playing = false; }
    void resume(int delay) { start_sound(pos, delay); }

    double heard(double w) const {
        for (auto it = rendered.rbegin(); it != rendered.rend(); ++it) {
            const double from = it->first + kQueued * period;
            if (from <= w) return it->second + std::min(w - from, period) / period * kBlockS;
        }
        return idle_heard;
    }

    /** Runs the mixer up to wall time w: every block boundary renders the sound into the tap. */
    void mix_until(double w) {
        while (next_block * period <= w) {
            const double at = next_block * period;
            if (playing && next_block >= start_block && pos < line_s) {
                const std::size_t first = static_cast<std::size_t>(std::llround(pos * kRate));
                for (int i = 0; i < kBlock; i++) block[i] = first + i < static_cast<std::size_t>(line_s * kRate) ? sample_at(first + i) : 0.0f;
                player.on_audio(block.data(), block.size());
                rendered.emplace_back(at, pos);
                pos += kBlockS;
            }
            next_block++;
        }
    }

    /** One game frame; returns mouth - heard (line seconds). */
    double frame() {
        wall += (1.0 + jitter()) / fps;
        mix_until(wall);
        const lipsync_status st = player.tick(wall, weights.data(), weights.size());
        if (st != LIPSYNC_STATUS_OK) expect(false, std::string("tick: ") + lipsync::status_str(st));
        return player.line_position_s() - heard(wall);
    }

    /** Frames until the heard position reaches until_s; returns the worst |sync error| over
     *  the frames once the heard position is past `from_s` (the line or the seek has begun). */
    double run_to(double until_s, double from_s = 0.0) {
        double worst = 0;
        for (int k = 0; k < 2000000 && heard(wall) < until_s; k++) {
            const double err = frame();
            if (heard(wall) > from_s + 1e-9) worst = std::max(worst, std::fabs(err));
        }
        return worst;
    }
};

const lipsync::LinePhoneme &bilabial_after(const std::vector<lipsync::LinePhoneme> &line, double t) {
    for (const auto &p : line) {
        if (is_bilabial(p.symbol) && p.start_s >= t && p.end_s - p.start_s >= 0.04) return p;
    }
    std::fprintf(stderr, "no bilabial after %f\n", t);
    std::exit(2);
}

/** Plays on to the bilabial's middle (as heard): MMM on the closest frame. */
float closure_at(Engine &e, const lipsync::LinePhoneme &p) {
    const double mid = (p.start_s + p.end_s) / 2;
    float best = 0;
    double best_dist = 1e9;
    for (int k = 0; k < 200000 && e.heard(e.wall) < mid + 0.05; k++) {
        e.frame();
        const double d = std::fabs(e.heard(e.wall) - mid);
        if (d < best_dist) {
            best_dist = d;
            best = e.weights[mmm];
        }
    }
    return best;
}

void long_line() {
    const double line_s = 600.0;
    const auto line = line_of(line_s);
    expect(line.size() >= 5000, "a 10-minute line has thousands of phonemes");
    Engine e(line_s, 60.0);
    e.play(line, 0.0, 1);
    const auto &first = bilabial_after(line, 0.0);
    const float close = closure_at(e, first);
    expect(close >= 0.9f, "the first p/b/m closes the mouth (MMM " + std::to_string(close) + ")");
    expect(e.player.refused() == 0, "the whole line went in at once");
    const lipsync::LinePhoneme *last = &line[0];
    for (const auto &p : line) {
        if (is_bilabial(p.symbol) && p.end_s - p.start_s >= 0.04) last = &p;
    }
    e.play(line, last->start_s - 1.0, 1);   // UAudioComponent::Play(StartTime): a seek
    const float close_last = closure_at(e, *last);
    expect(close_last >= 0.9f, "the last p/b/m of the line closes (MMM " + std::to_string(close_last) + ")");
    std::printf("long line: %zu phonemes over %.0f s; first closure %.3f at %.3f s, last %.3f at %.1f s\n", line.size(),
                line_s, close, first.start_s, close_last, last->start_s);
}

void pause() {
    Engine e(clip_s, 60.0);
    e.play(phonemes, 0.0, 1);
    double worst = e.run_to(clip_s * 0.4);
    e.pause();   // UAudioComponent::SetPaused(true): the tap stops; nothing to tell the player
    const double paused_at = e.heard(e.wall + 1.0);
    double held_from = 0, moved = 0;
    std::vector<float> held;
    for (const double until = e.wall + 2.0; e.wall < until;) {
        worst = std::max(worst, std::fabs(e.frame()));
        if (e.wall > until - 1.5) {
            if (held.empty()) {
                held = e.weights;
                held_from = e.player.mouth_s();
            }
            moved = std::max(moved, std::fabs(e.player.mouth_s() - held_from));
            for (std::size_t i = 0; i < held.size(); i++) moved = std::max(moved, static_cast<double>(std::fabs(e.weights[i] - held[i])));
        }
    }
    expect(moved == 0.0, "the mouth holds through the pause (moved " + std::to_string(moved) + ")");
    expect(std::fabs(e.player.line_position_s() - paused_at) <= 1.0 / e.fps, "it holds where the audio stopped");
    e.resume(1);
    const auto &next = bilabial_after(phonemes, paused_at + 0.2);
    worst = std::max(worst, e.run_to(next.start_s));
    const float close = closure_at(e, next);
    expect(worst <= 1.0 / e.fps, "in sync within one frame through pause and resume (worst " + std::to_string(worst * 1000) + " ms)");
    expect(close >= 0.9f, "the first closure after resume closes (MMM " + std::to_string(close) + ")");
    std::printf("pause: held (moved %g), worst sync %.2f ms, next closure %.3f\n", moved, worst * 1000, close);
}

void seek() {
    const double line_s = clip_s * 4;
    const auto line = line_of(line_s);
    Engine e(line_s, 60.0);
    e.play(line, 0.0, 1);
    e.run_to(1.0);
    for (const double to : {clip_s * 2.5, clip_s * 0.6, clip_s * 3.1, 0.2}) {
        e.play(line, to, 0);
        const auto &next = bilabial_after(line, to + 0.15);
        // Until the new position is heard the old blocks in flight still play: count from then.
        bool reached = false;
        for (int k = 0; k < 100 && !reached; k++) {
            e.frame();
            const double h = e.heard(e.wall);
            reached = h >= to && h - to < 0.05;
        }
        double worst = 0;
        for (int k = 0; k < 100000 && e.heard(e.wall) < next.start_s; k++) worst = std::max(worst, std::fabs(e.frame()));
        const float close = closure_at(e, next);
        expect(reached, "the new position is heard");
        expect(worst <= 1.0 / e.fps, "in sync within one frame after a seek to " + std::to_string(to) + " s (worst " +
                                         std::to_string(worst * 1000) + " ms)");
        expect(close >= 0.9f, "the closure after a seek to " + std::to_string(to) + " s closes");
        std::printf("seek to %.2f s: worst sync %.2f ms, closure %.3f\n", to, worst * 1000, close);
    }
}

void stop() {
    Engine e(clip_s, 60.0);
    e.play(phonemes, 0.0, 1);
    const lipsync::LinePhoneme *vowel = &phonemes[0];
    for (const auto &p : phonemes) {
        if (p.symbol == "ɑː" && p.start_s > 0.5) {
            vowel = &p;
            break;
        }
    }
    e.run_to((vowel->start_s + vowel->end_s) / 2);
    float open_jaw = 0;
    for (std::size_t i = 0; i < e.weights.size(); i++) {
        if (i != rest_channel) open_jaw = std::max(open_jaw, e.weights[i]);
    }
    e.player.stop(e.wall);
    e.pause();
    for (const double until = e.wall + 0.45; e.wall < until;) e.frame();
    float most = 0;
    for (std::size_t i = 0; i < e.weights.size(); i++) {
        if (i != rest_channel) most = std::max(most, e.weights[i]);
    }
    expect(open_jaw > 0.5f, "the mouth is open before the stop (largest weight " + std::to_string(open_jaw) + ")");
    expect(most <= 0.02f, "0.45 s after the stop the mouth is at rest (largest weight " + std::to_string(most) + ")");
    std::printf("stop: largest weight %.3f before, %.4f after\n", open_jaw, most);
}

void smooth() {
    const double line_s = clip_s * 3;
    Engine e(line_s, 120.0);
    e.play(line_of(line_s), 0.0, 1);
    e.run_to(0.3);
    const double frame = 1.0 / 120.0;
    double prev = e.player.line_position_s(), prev_raw = e.session.audio_clock_s();
    double largest = 0, smallest = 1e9, largest_raw = 0, worst = 0;
    int counted = 0;
    const long before = g_allocations.load();
    while (e.heard(e.wall) < line_s - 0.5) {
        worst = std::max(worst, std::fabs(e.frame()));
        const double t = e.player.line_position_s(), raw = e.session.audio_clock_s();
        largest = std::max(largest, t - prev);
        smallest = std::min(smallest, t - prev);
        largest_raw = std::max(largest_raw, raw - prev_raw);
        prev = t;
        prev_raw = raw;
        counted++;
    }
    const long allocated = g_allocations.load() - before;
    expect(counted > 500, "frames counted");
    expect(smallest > 0, "the mouth time is monotonic (smallest step " + std::to_string(smallest * 1000) + " ms)");
    expect(largest <= 1.5 * frame, "no step over 1.5 frames (largest " + std::to_string(largest / frame) + " frames)");
    expect(largest_raw > 1.5 * frame, "the tap's clock does step: the test can fail");
    expect(worst <= frame, "within one frame of the heard position (worst " + std::to_string(worst * 1000) + " ms)");
    expect(allocated == 0, "tick and the tap allocate nothing per frame (" + std::to_string(allocated) + ")");
    std::printf("smooth: %d frames at 120 Hz, steps %.2f..%.2f frames (tap clock up to %.2f), worst sync %.2f ms, %ld allocations\n",
                counted, smallest / frame, largest / frame, largest_raw / frame, worst * 1000, allocated);
}

constexpr float kClosing = 0.9f;

void late_start(int buffers) {
    Engine e(clip_s, 60.0);
    lipsync::Session reference(kConfig);
    std::vector<lipsync_phoneme> items;
    for (const auto &p : phonemes) items.push_back({p.symbol.c_str(), p.start_s, p.end_s});
    reference.push_phonemes(items.data(), items.size());
    std::vector<float> padded(audio);
    padded.resize(audio.size() + kRate / 2, 0.0f);
    reference.push_audio(padded.data(), padded.size());
    reference.flush_audio();
    std::vector<float> ideal(reference.channel_count()), naive(reference.channel_count());
    const double play_wall = e.wall;
    e.play(phonemes, 0.0, buffers);
    int mouth_frame = -1, ideal_frame = -1, naive_frame = -1;
    for (int k = 0; k < 600 && (mouth_frame < 0 || ideal_frame < 0 || naive_frame < 0); k++) {
        e.frame();
        reference.sample(e.heard(e.wall), ideal.data(), ideal.size());
        reference.sample(std::max(0.0, e.wall - play_wall), naive.data(), naive.size());
        if (mouth_frame < 0 && e.weights[mmm] >= kClosing) mouth_frame = k;
        if (ideal_frame < 0 && ideal[mmm] >= kClosing) ideal_frame = k;
        if (naive_frame < 0 && naive[mmm] >= kClosing) naive_frame = k;
    }
    expect(mouth_frame >= 0 && ideal_frame >= 0, "both close");
    expect(std::abs(mouth_frame - ideal_frame) <= 1, std::to_string(buffers) + " buffers late: first closure at frame " +
                                                         std::to_string(mouth_frame) + ", the audio's at " + std::to_string(ideal_frame));
    if (buffers >= 3) expect(ideal_frame - naive_frame >= 2, "stamping at Play would be early: the test can fail");
    std::printf("late start by %d buffers: first closure at frame %d, the audio's at %d, stamped-at-Play at %d\n", buffers,
                mouth_frame, ideal_frame, naive_frame);
}

// Audio-only mode (a microphone through the tap): the mouth never samples closer to the newest
// audio than the estimator's declared delay (82.5 ms, more than the 64 ms output latency), and
// it moves.
void audio_only() {
    lipsync::Session session(R"({"sample_rate": 16000, "mode": "audio_only", "ring_s": 4.0})");
    lipsync::TapPlayer player(session);
    player.set_output_latency_s((kQueued + 1) * kBlockS);
    const double delay = session.output_delay_s();
    std::vector<float> w(session.channel_count()), block(kBlock);
    double wall = 1.0, closest = 1e9, most = 0;
    std::size_t pos = 0;
    for (long b = 0; pos + kBlock <= audio.size(); b++) {
        for (int i = 0; i < kBlock; i++) block[i] = audio[pos + i];
        player.on_audio(block.data(), block.size());
        pos += kBlock;
        for (double until = (b + 1) * kBlockS + 1.0; wall < until;) {
            wall += (1.0 + jitter()) / 60.0;
            expect(player.tick(wall, w.data(), w.size()) == LIPSYNC_STATUS_OK, "tick");
            // (Until the tap has that much audio the mouth waits at 0.)
            if (session.audio_clock_s() > delay) closest = std::min(closest, session.audio_clock_s() - player.mouth_s());
            for (float x : w) most = std::max(most, static_cast<double>(x));
        }
    }
    expect(delay > 0.08, "audio-only mode declares its delay (" + std::to_string(delay) + " s)");
    expect(closest >= delay - 1e-9, "the mouth stays output_delay_s behind the tap (closest " + std::to_string(closest) + " s)");
    expect(most > 0.3, "the mouth moves (largest weight " + std::to_string(most) + ")");
    std::printf("audio-only: delay %.4f s, mouth at least %.4f s behind the tap, largest weight %.3f\n", delay, closest, most);
}

// The smooth clock is the platform's (FPlatformTime::Seconds in the Unreal component), the raw
// clock the audio the tap has seen, and the two drift apart: an audio device whose crystal runs
// 0.1 % fast or slow against the CPU's clock, over two minutes at 120 Hz. The interpolated audio
// clock follows the device: the mouth stays within a frame of the heard position, monotonic, no
// step over 1.5 frames. (Unreal's FAudioDevice::GetInterpolatedAudioClock is not used as the
// smooth clock: it restarts from each mixer callback at the time the render thread recorded it,
// so its frame-to-frame steps carry that thread's wake-up jitter.)
void drift() {
    for (const double drift : {0.001, -0.001}) {
        const double line_s = 120.0;
        Engine e(line_s, 120.0);
        e.period = kBlockS / (1.0 + drift);
        e.next_block = static_cast<long>(std::floor(e.wall / e.period)) + 1;
        e.play(line_of(line_s), 0.0, 1);
        e.run_to(0.3);
        const double lag0 = e.wall - e.heard(e.wall);
        const double frame = 1.0 / 120.0;
        double prev = e.player.line_position_s(), largest = 0, smallest = 1e9, worst = 0;
        while (e.heard(e.wall) < line_s - 0.5) {
            worst = std::max(worst, std::fabs(e.frame()));
            const double t = e.player.line_position_s();
            largest = std::max(largest, t - prev);
            smallest = std::min(smallest, t - prev);
            prev = t;
        }
        const double lag = e.wall - e.heard(e.wall) - lag0;   // how far the two clocks parted
        expect(std::fabs(lag) > 0.1, "the audio clock and the platform clock drift apart: the test can fail");
        expect(smallest > 0, "the mouth time is monotonic (smallest step " + std::to_string(smallest * 1000) + " ms)");
        expect(largest <= 1.5 * frame, "no step over 1.5 frames (largest " + std::to_string(largest / frame) + " frames)");
        expect(worst <= frame, "within one frame of the heard position (worst " + std::to_string(worst * 1000) + " ms)");
        std::printf("drift %+.1f %%: the clocks part by %.3f s over %.0f s; mouth steps %.2f..%.2f frames, worst sync %.2f ms\n",
                    drift * 100, lag, line_s, smallest / frame, largest / frame, worst * 1000);
    }
}

// A microphone through lipsync::CaptureInput (Audio::FAudioCapture's callback) into an
// audio-only TapPlayer: 10 ms callbacks at the device's stream time, the first 0.3 s after the
// game starts, and 0.25 s of buffers lost at 3 s. Before the device starts nothing moves; the
// session's clock is the device's stream time at every callback (the gap filled with silence);
// the mouth is never closer than output_delay_s to the newest audio and never goes back; the
// capture callback and tick allocate nothing.
void capture() {
    lipsync::Session session(R"({"sample_rate": 16000, "mode": "audio_only", "ring_s": 4.0})");
    lipsync::TapPlayer player(session);
    lipsync::CaptureInput input(player, kRate);
    const double delay = session.output_delay_s();
    constexpr int kCallback = 160;
    std::vector<float> w(session.channel_count()), stereo(2 * kCallback);
    double wall = 1.0, closest = 1e9, prev = 0, back = 0, clock_err = 0, largest_step = 0, prev_wall = 1.0;
    const double device_start = 1.3;
    long next = 0, frame_index = 0;
    bool lost = false, moved_early = false, ticks_ok = true;
    const long before = g_allocations.load();
    while (wall < 8.0) {
        wall += (1.0 + jitter()) / 60.0;
        for (; device_start + (next + 1) * kCallback / static_cast<double>(kRate) <= wall; next++) {
            const double stream_time = next * kCallback / static_cast<double>(kRate);
            if (stream_time >= 3.0 && stream_time < 3.25) {
                lost = true;   // the device dropped these buffers
                continue;
            }
            for (int f = 0; f < kCallback; f++) {
                const float x = audio[(frame_index + f) % audio.size()];
                stereo[2 * f] = x;
                stereo[2 * f + 1] = x;
            }
            frame_index += kCallback;
            input.on_capture(stereo.data(), kCallback, 2, stream_time, lost);
            lost = false;
            clock_err = std::max(clock_err, std::fabs(session.audio_clock_s() - (stream_time + kCallback / static_cast<double>(kRate))));
        }
        ticks_ok = ticks_ok && player.tick(wall, w.data(), w.size()) == LIPSYNC_STATUS_OK;
        if (wall < device_start) {
            moved_early = moved_early || session.audio_clock_s() != 0.0 || player.mouth_s() != 0.0;
            continue;
        }
        if (session.audio_clock_s() > delay) closest = std::min(closest, session.audio_clock_s() - player.mouth_s());
        back = std::max(back, prev - player.mouth_s());
        // Smooth once running, away from the gap (the mouth waits there for the audio to resume).
        if (wall > device_start + 1.0 && std::fabs(wall - 1.3 - 3.25) > 0.5) largest_step = std::max(largest_step, (player.mouth_s() - prev) / (wall - prev_wall));
        prev = player.mouth_s();
        prev_wall = wall;
    }
    const long allocated = g_allocations.load() - before;
    expect(ticks_ok, "every tick samples");
    expect(!moved_early, "nothing moves before the device starts");
    expect(clock_err < 1e-9, "the session's clock is the device's stream time at every callback (off by " + std::to_string(clock_err) + " s)");
    expect(input.gaps() == 1 && input.overflows() == 1, "one gap and one overflow counted");
    expect(input.silence_frames() == static_cast<std::uint64_t>(0.25 * kRate), "the lost 0.25 s is filled with silence (" +
                                                                                std::to_string(input.silence_frames()) + " frames)");
    expect(closest >= delay - 1e-9, "the mouth stays output_delay_s behind the newest audio (closest " + std::to_string(closest) + " s)");
    expect(back <= 0, "the mouth time never goes back");
    expect(largest_step <= 1.5, "the mouth time steps at most 1.5 frames (" + std::to_string(largest_step) + ")");
    expect(allocated == 0, "the capture callback and tick allocate nothing (" + std::to_string(allocated) + ")");
    std::printf("capture: clock off by %.2g s, %llu gap of %llu frames, mouth at least %.4f s behind the newest audio (delay %.4f), "
                "largest step %.2f frames, %ld allocations\n",
                clock_err, static_cast<unsigned long long>(input.gaps()), static_cast<unsigned long long>(input.silence_frames()), closest,
                delay, largest_step, allocated);
}

// The calibration flow through the capture callback: four prompts, each recorded after begin();
// each take is the captured audio from then on; calibrate() returns profiles an audio-only
// session accepts.
void calibration() {
    lipsync::Session session(R"({"sample_rate": 16000, "mode": "audio_only", "ring_s": 4.0})");
    lipsync::TapPlayer player(session);
    lipsync::CaptureInput input(player, kRate);
    lipsync::CalibrationRecorder recorder({"AAA", "IEE", "UUU", "MMM"}, 1.0, kRate);
    input.set_recorder(&recorder);
    constexpr int kCallback = 160;
    long frame_index = 0;
    std::vector<long> from(recorder.count());
    auto callback = [&] {
        input.on_capture(&audio[frame_index % (audio.size() - kCallback)], kCallback, 1, frame_index / static_cast<double>(kRate), false);
        frame_index += kCallback;
    };
    while (!recorder.complete()) {
        for (int k = 0; k < 30; k++) callback();
        expect(!recorder.recording(), "nothing is recorded before begin()");
        from[recorder.current()] = frame_index;
        recorder.begin();
        const std::size_t at = recorder.current();
        while (recorder.current() == at) callback();
    }
    long wrong = 0;
    for (std::size_t t = 0; t < recorder.count(); t++) {
        for (std::size_t i = 0; i < recorder.take(t).size(); i++) {
            const long f = from[t] + static_cast<long>(i);
            const float want = audio[static_cast<std::size_t>(f - f % kCallback) % (audio.size() - kCallback) + static_cast<std::size_t>(f % kCallback)];
            if (recorder.take(t)[i] != want) wrong++;
        }
    }
    expect(wrong == 0, "each take is the captured audio from begin() on (" + std::to_string(wrong) + " differ)");
    std::string json;
    const lipsync_status st = recorder.calibrate(json);
    expect(st == LIPSYNC_STATUS_OK, std::string("calibrate: ") + lipsync::last_error());
    lipsync::Session calibrated;
    const std::string config = R"({"sample_rate": 16000, "mode": "audio_only", "audio_only_profiles": )" + json + "}";
    expect(lipsync::Session::try_create(config.c_str(), calibrated) == LIPSYNC_STATUS_OK, "a session takes the calibrated profiles");
    std::printf("calibration: %zu takes of %zu frames, %ld differ, profiles %zu bytes\n", recorder.count(), recorder.take(0).size(), wrong,
                json.size());

    // A recorder made before the device was opened guesses its rate (Unreal's BeginCalibration:
    // 48 kHz); takes begun with begin(rate) are measured at the rate noted, so they calibrate as
    // the same takes given at that rate do. Takes noted at two rates are refused.
    lipsync::CalibrationRecorder guessed({"AAA", "IEE"}, 1.0, 48000);
    input.set_recorder(&guessed);
    while (!guessed.complete()) {
        guessed.begin(kRate);
        const std::size_t at = guessed.current();
        while (guessed.current() == at) callback();
    }
    input.set_recorder(nullptr);
    std::string noted;
    expect(guessed.calibrate(noted) == LIPSYNC_STATUS_OK, std::string("calibrate at the noted rate: ") + lipsync::last_error());
    std::vector<lipsync_calibration_take> items(guessed.count());
    for (std::size_t i = 0; i < items.size(); i++) {
        items[i].viseme = guessed.viseme(i).c_str();
        items[i].samples = guessed.take(i).data();
        items[i].sample_count = guessed.take(i).size();
    }
    std::string direct;
    expect(lipsync::try_calibrate_audio_only(items.data(), items.size(), kRate, direct) == LIPSYNC_STATUS_OK, "calibrate directly");
    expect(noted == direct, "takes begun at a noted rate are measured at it, not at the constructor's guess");
    // The same 1 s takes, begun at one rate, calibrate; begun at two, they are refused, and
    // refusal() says why (the library is not called, so last_error() would not).
    for (const int second : {kRate, 2 * kRate}) {
        lipsync::CalibrationRecorder takes({"AAA", "IEE"}, 1.0, kRate);
        input.set_recorder(&takes);
        for (const int rate : {kRate, second}) {
            takes.begin(rate);
            while (takes.recording()) callback();
        }
        input.set_recorder(nullptr);
        std::string out;
        const lipsync_status st = takes.calibrate(out);
        if (second == kRate) {
            expect(st == LIPSYNC_STATUS_OK && takes.refusal() == nullptr, std::string("takes at one rate calibrate: ") + lipsync::last_error());
        } else {
            expect(takes.complete() && st == LIPSYNC_STATUS_INVALID_ARGUMENT && takes.refusal() != nullptr,
                   "takes noted at two rates are refused, with the reason");
        }
    }
    std::printf("calibration: takes noted at %d Hz in a recorder made for 48000 Hz measured at %d Hz; two rates refused\n", kRate,
                kRate);
}

// The aligner TSV reader Unreal's PlayLine uses: comments, a header, CRLF, commas, a stress
// column and a malformed line.
void tsv() {
    const auto got = lipsync::parse_alignment_tsv(
        "start\tend\tphone\n# a comment\n0.10\t0.25\tHH\r\n0.25\t0.40\tAH\t0\n\n0.40,0.55,L\nbroken line\n0.55\t0.80\tOW\t1\n");
    const std::vector<lipsync::LinePhoneme> want = {{"HH", 0.10, 0.25}, {"AH0", 0.25, 0.40}, {"L", 0.40, 0.55}, {"OW1", 0.55, 0.80}};
    expect(got.size() == want.size(), "four phonemes (" + std::to_string(got.size()) + ")");
    for (std::size_t i = 0; i < std::min(got.size(), want.size()); i++) {
        expect(got[i].symbol == want[i].symbol && got[i].start_s == want[i].start_s && got[i].end_s == want[i].end_s,
               "phoneme " + std::to_string(i) + " is " + want[i].symbol + " (got " + got[i].symbol + ")");
    }
    const auto file = lipsync::parse_alignment_tsv([] {
        std::ostringstream all;
        for (const auto &p : phonemes) all << p.start_s << '\t' << p.end_s << '\t' << p.symbol << '\n';
        return all.str();
    }());
    expect(file.size() == phonemes.size(), "every line of the clip's TSV is read");
    std::printf("tsv: %zu phonemes from the sample, %zu from the clip's TSV\n", got.size(), file.size());
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: playback DIR CASE\n");
        return 2;
    }
    const std::string dir = argv[1], name = argv[2];
    {
        std::ifstream f(dir + "/audio.f32", std::ios::binary);
        std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        audio.resize(bytes.size() / 4);
        std::memcpy(audio.data(), bytes.data(), audio.size() * 4);
    }
    {
        std::ifstream f(dir + "/phonemes.tsv");
        std::string line;
        while (std::getline(f, line)) {
            std::istringstream in(line);
            lipsync::LinePhoneme p;
            if (in >> p.start_s >> p.end_s >> p.symbol) phonemes.push_back(p);
        }
    }
    clip_s = static_cast<double>(audio.size()) / kRate;
    {
        lipsync::Session probe(kConfig);
        for (std::size_t i = 0; i < probe.channel_count(); i++) {
            const std::string n = probe.channel_name(i);
            if (n == "MMM") mmm = i;
            if (n == "jaw") jaw = i;
            if (n == "Rest") rest_channel = i;
        }
    }
    if (name == "long-line") long_line();
    else if (name == "pause") pause();
    else if (name == "seek") seek();
    else if (name == "stop") stop();
    else if (name == "smooth") smooth();
    else if (name == "audio-only") audio_only();
    else if (name == "drift") drift();
    else if (name == "capture") capture();
    else if (name == "tsv") tsv();
    else if (name == "calibration") calibration();
    else if (name == "late-start") {
        late_start(1);
        late_start(3);
    } else {
        std::fprintf(stderr, "unknown case %s\n", name.c_str());
        return 2;
    }
    std::printf("playback %s (C++): %s\n", name.c_str(), failures ? "FAIL" : "ok");
    return failures ? 1 : 0;
}
