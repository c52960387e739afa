/*
 * The C++ wrapper (include/lipsync.hpp) end to end: streams a clip through lipsync::Session,
 * compares every 60 fps frame with the Rust offline bake within 1e-4, checks the lips close at
 * every p/b/m, and checks the error paths (lipsync::Error, try_* statuses, move-only handle).
 *
 *   g++ -std=c++17 -Wall -Wextra -Werror -Iinclude tests/cpp/stream.cpp target/release/liblipsync.a \
 *       -lpthread -ldl -lm -o stream && ./stream DIR
 *
 * DIR is written by tests/bindings.rs: config.json, audio.f32 (mono f32, native endianness),
 * phonemes.tsv (start_s TAB end_s TAB symbol), reference.csv (channel names, then one row per
 * frame). The audio is pushed from a second thread, as an engine's audio callback would.
 */
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "lipsync.hpp"

static_assert(!std::is_copy_constructible_v<lipsync::Session>, "Session must be move-only");
static_assert(std::is_nothrow_move_constructible_v<lipsync::Session>, "Session moves without throwing");

namespace {

constexpr double kFps = 60.0;
constexpr double kTolerance = 1e-4;
constexpr std::size_t kBlock = 256;

int failures = 0;

void expect(bool ok, const std::string &what) {
    if (!ok) {
        std::fprintf(stderr, "FAIL: %s\n", what.c_str());
        failures++;
    }
}

std::string slurp(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "cannot open %s\n", path.c_str());
        std::exit(2);
    }
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Phoneme {
    double start_s, end_s;
    std::string symbol;
};

bool is_bilabial(const std::string &s) { return s == "p" || s == "b" || s == "m"; }

std::size_t index_of(const std::vector<std::string> &names, const char *name) {
    for (std::size_t i = 0; i < names.size(); i++) {
        if (names[i] == name) return i;
    }
    std::fprintf(stderr, "no channel %s\n", name);
    std::exit(2);
}

void error_paths(const std::string &config) {
    // A bad key: the throwing constructor names it.
    try {
        lipsync::Session bad("{\"no_such_key\": 1}");
        expect(false, "a bad config must throw");
    } catch (const lipsync::Error &e) {
        expect(e.status() == LIPSYNC_STATUS_INVALID_CONFIG, "bad config status");
        expect(std::string(e.what()).find("no_such_key") != std::string::npos,
               std::string("the message names the key: ") + e.what());
    }
    // The noexcept form leaves the target untouched.
    lipsync::Session empty;
    expect(lipsync::Session::try_create("{\"sample_rate\": 1}", empty) == LIPSYNC_STATUS_INVALID_CONFIG,
           "try_create reports INVALID_CONFIG");
    expect(!empty, "try_create leaves the session empty on failure");
    expect(empty.try_push_audio(nullptr, 0) == LIPSYNC_STATUS_NULL_ARGUMENT, "an empty session is NULL");
    expect(empty.channel_count() == 0, "an empty session has no channels");

    lipsync::Session s(config);
    expect(s.try_push_phoneme("@@nope@@", 0.1, 0.2) == LIPSYNC_STATUS_UNKNOWN_PHONEME, "unknown symbol status");
    try {
        s.push_phoneme("@@nope@@", 0.1, 0.2);
        expect(false, "an unknown symbol must throw");
    } catch (const lipsync::Error &e) {
        expect(e.status() == LIPSYNC_STATUS_UNKNOWN_PHONEME, "unknown symbol exception status");
        expect(std::string(e.what()).size() > std::string(lipsync::status_str(e.status())).size() + 2,
               "the exception carries lipsync_last_error");
    }
    expect(s.try_push_phoneme("a", 0.5, 0.4) == LIPSYNC_STATUS_INVALID_ARGUMENT, "end before start");
    // A long symbol goes through the heap path and is refused by the library, not truncated.
    expect(s.try_push_phoneme(std::string(200, 'a'), 0.1, 0.2) != LIPSYNC_STATUS_OK, "a 200-byte symbol is refused");
    // string_view need not be NUL-terminated: "ab" viewed as "a" is the phoneme "a".
    const char ab[] = {'a', 'b'};
    expect(s.try_push_phoneme(std::string_view(ab, 1), 0.1, 0.2) == LIPSYNC_STATUS_OK, "a view is NUL-terminated");
    std::vector<float> few(1);
    expect(s.try_sample(0.0, few.data(), few.size()) == LIPSYNC_STATUS_BUFFER_TOO_SMALL, "buffer too small");
    expect(s.channel_name(s.channel_count()) == nullptr, "out-of-range channel name is NULL");

    lipsync::Session moved = std::move(s);
    expect(!s && moved, "moving transfers the handle");
    expect(moved.channel_count() > 0, "the moved-to session works");
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];
    const std::string config = slurp(dir + "/config.json");
    const std::string audio_bytes = slurp(dir + "/audio.f32");
    std::vector<float> audio(audio_bytes.size() / sizeof(float));
    std::memcpy(audio.data(), audio_bytes.data(), audio.size() * sizeof(float));

    std::vector<Phoneme> phonemes;
    double longest = 0.0;
    {
        std::istringstream tsv(slurp(dir + "/phonemes.tsv"));
        std::string line;
        while (std::getline(tsv, line)) {
            std::istringstream fields(line);
            Phoneme p;
            if (!(fields >> p.start_s >> p.end_s >> p.symbol)) {
                std::fprintf(stderr, "bad phoneme line: %s\n", line.c_str());
                return 2;
            }
            longest = std::fmax(longest, p.end_s - p.start_s);
            phonemes.push_back(p);
        }
    }

    std::istringstream csv(slurp(dir + "/reference.csv"));
    std::string header;
    std::getline(csv, header);
    std::vector<std::vector<float>> reference;
    for (std::string row; std::getline(csv, row);) {
        std::vector<float> values;
        std::istringstream cells(row);
        for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stof(cell));
        reference.push_back(values);
    }

    try {
        error_paths(config);

        lipsync::Session session(config);
        const std::vector<std::string> names = session.channel_names();
        {
            std::string joined;
            for (const auto &n : names) joined += (joined.empty() ? "" : ",") + n;
            expect(joined == header, "channel names match the bake: " + joined);
        }
        const std::size_t close = index_of(names, "mouthClose");
        const std::size_t jaw = index_of(names, "jawOpen");
        const lipsync_latency lat = session.latency();
        const double audio_lead = lat.max_onset_s + longest + lat.weight_settle_s;
        const std::size_t key = config.find("\"sample_rate\":");
        const unsigned rate = key == std::string::npos ? 48000u
                                                       : static_cast<unsigned>(std::stoul(config.substr(key + 14)));

        // Phonemes up front (a TTS that runs ahead), alternating the two forms.
        for (std::size_t i = 0; i < phonemes.size(); i++) {
            const Phoneme &p = phonemes[i];
            if (i % 2) {
                session.push_phoneme(p.symbol, p.start_s, p.end_s);
            } else if (session.try_push_phoneme(p.symbol, p.start_s, p.end_s) != LIPSYNC_STATUS_OK) {
                throw lipsync::Error(LIPSYNC_STATUS_INVALID_ARGUMENT);
            }
        }

        // The audio thread: try_push_audio only, paced to stay `audio_lead` ahead of `wanted`.
        std::atomic<std::size_t> pushed{0};
        std::atomic<double> wanted{0.0};
        std::atomic<bool> stop{false};
        std::atomic<lipsync_status> audio_status{LIPSYNC_STATUS_OK};
        std::thread audio_thread([&] {
            static const float silence[kBlock] = {};
            std::size_t pos = 0;
            while (!stop.load()) {
                if (static_cast<double>(pos) / rate >= wanted.load() + audio_lead) {
                    std::this_thread::yield();
                    continue;
                }
                const float *block = silence;
                std::size_t n = kBlock;
                if (pos < audio.size()) {
                    block = audio.data() + pos;
                    n = std::min(kBlock, audio.size() - pos);
                }
                lipsync_status st = session.try_push_audio(block, n);
                if (st != LIPSYNC_STATUS_OK) {
                    audio_status = st;
                    return;
                }
                pos += n;
                pushed = pos;
            }
        });

        std::vector<float> row(session.channel_count());
        double worst = 0.0, min_close = 1.0, max_jaw = 0.0, close_over_jaw = -1.0;
        std::size_t bilabials = 0, next = 0;
        for (std::size_t i = 0; i < reference.size(); i++) {
            const double t = static_cast<double>(i) / kFps;
            wanted = t;
            while (static_cast<double>(pushed.load()) / rate < t + audio_lead && audio_status == LIPSYNC_STATUS_OK) {
                std::this_thread::yield();
            }
            // Bilabial midpoints up to t: the lips must be shut there.
            for (; next < phonemes.size() && (phonemes[next].start_s + phonemes[next].end_s) / 2 <= t; next++) {
                if (!is_bilabial(phonemes[next].symbol)) continue;
                session.sample((phonemes[next].start_s + phonemes[next].end_s) / 2, row.data(), row.size());
                min_close = std::fmin(min_close, row[close]);
                max_jaw = std::fmax(max_jaw, static_cast<double>(row[jaw]) - row[close]);
                bilabials++;
            }
            session.sample(t, row.data(), row.size());
            close_over_jaw = std::fmax(close_over_jaw, static_cast<double>(row[close]) - row[jaw]);
            for (std::size_t c = 0; c < row.size() && c < reference[i].size(); c++) {
                worst = std::fmax(worst, std::fabs(static_cast<double>(row[c]) - reference[i][c]));
            }
        }
        stop = true;
        audio_thread.join();
        expect(audio_status == LIPSYNC_STATUS_OK, "push_audio failed on the audio thread");

        const lipsync_counters counters = session.counters();
        expect(worst <= kTolerance, "every frame matches the bake within 1e-4");
        expect(bilabials > 0, "the clip has bilabials");
        expect(min_close >= 0.12, "mouthClose >= 0.12 (0.15 x a closure of 0.9: it seals the jaw it comes with) at every p/b/m midpoint");
        expect(max_jaw <= 0.1, "lips apart by at most 0.1 (jawOpen - mouthClose) at every p/b/m midpoint");
        expect(close_over_jaw <= 0.0, "mouthClose <= jawOpen at every frame (ARKit)");
        expect(counters.dropped_frames == 0 && counters.late_phonemes == 0 && counters.rejected_phonemes == 0,
               "nothing dropped, late or rejected");
        std::printf("lipsync %s: frames %zu, channels %zu, max diff %.3g; %zu bilabials, min mouthClose %.3f, "
                    "max lip gap %.3f; dropped %llu late %llu: %s\n",
                    lipsync::version(), reference.size(), row.size(), worst, bilabials, min_close, max_jaw,
                    static_cast<unsigned long long>(counters.dropped_frames),
                    static_cast<unsigned long long>(counters.late_phonemes), failures ? "FAIL" : "ok");

        // Audio-only calibration: the clip's first half as one open-vowel take; the JSON
        // drives an audio-only session, and a tongue-only viseme is refused.
        const lipsync_calibration_take take{"AHH", audio.data(), audio.size() / 2};
        const std::string profiles = lipsync::calibrate_audio_only(&take, 1, rate);
        expect(profiles.size() > 1000 && profiles.front() == '{', "calibrated profiles JSON");
        lipsync::Session mic("{\"mode\": \"audio_only\", \"sample_rate\": " + std::to_string(rate) +
                             ", \"audio_only_profiles\": " + profiles + "}");
        expect(lipsync_session_output_delay_s(mic.get()) > 0.05, "audio-only delay declared");
        const lipsync_calibration_take tongue{"TTT", audio.data(), audio.size()};
        std::string untouched = "x";
        expect(lipsync::try_calibrate_audio_only(&tongue, 1, rate, untouched) == LIPSYNC_STATUS_INVALID_ARGUMENT &&
                   untouched == "x",
               "a tongue-only take is refused and the output untouched");
        std::printf("calibration (C++): %zu bytes of profiles: %s\n", profiles.size(), failures ? "FAIL" : "ok");
    } catch (const lipsync::Error &e) {
        std::fprintf(stderr, "lipsync::Error: %s\n", e.what());
        return 1;
    }
    return failures ? 1 : 0;
}
