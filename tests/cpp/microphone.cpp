// The microphone's engine choice (include/lipsync_microphone.hpp) and the microphone path with
// either engine (lipsync::CaptureInput into lipsync::TapPlayer, as ULipsyncMicrophoneComponent
// drives them), against the library this run built. One case per run (tests/bindings_recogniser.rs
// has one #[test] per case):
//
//   g++ -std=c++17 -Iinclude tests/cpp/microphone.cpp target/release/liblipsync.a -lpthread -ldl -lm
//       [-lpocketsphinx -lsphinxbase]
//   ./microphone DIR CASE BUILD MODEL_DIR   CASE: choose capture   BUILD: with | without
//
// BUILD says whether the library was built with the `pocketsphinx` feature (what the test expects);
// MODEL_DIR holds the recogniser's acoustic model (en-us/). DIR holds clip.f32 (mono)
// and rate.txt.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include "lipsync_microphone.hpp"
#include "lipsync_playback.hpp"

namespace {

int failures = 0;
std::vector<float> audio;
int rate = 16000;
bool with_feature = false;
std::string model_dir;
const double kRecogniserDelay = 0.2;  // the recogniser's declared default

void expect(bool ok, const std::string &what) {
    if (!ok) {
        std::fprintf(stderr, "FAIL: %s\n", what.c_str());
        failures++;
    }
}

bool contains(const std::string &text, const char *part) { return text.find(part) != std::string::npos; }

bool dir_exists(const std::string &path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string config() {
    return "{\"sample_rate\": " + std::to_string(rate) + ", \"channels\": 1, \"rig\": \"paper\", \"mode\": \"audio_only\", "
           "\"unknown_symbols\": \"rest\", \"ring_s\": 4.0}";
}

lipsync::MicrophoneOptions options(bool use, const std::string &dir) {
    lipsync::MicrophoneOptions o;
    o.use_recogniser = use;
    o.model_dir = dir;
    o.model_found = dir_exists(dir + "/en-us");
    return o;
}

// Pushes 1 s of the clip and waits for a decoder to catch up: a recogniser session decodes it.
double decoded_after_a_second(lipsync::Session &s) {
    const std::size_t n = std::min<std::size_t>(audio.size(), static_cast<std::size_t>(rate));
    for (std::size_t at = 0; at < n; at += 160) s.try_push_audio(audio.data() + at, std::min<std::size_t>(160, n - at));
    s.try_update();
    for (int i = 0; i < 200 && s.decoded_s() < 0.9; i++) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return s.decoded_s();
}

// The choice: recogniser with the feature and the model; the classifier, with the reason, when
// it is switched off, the model is not found, the model does not load, or the feature is absent.
void choose() {
    const std::string cfg = config();
    lipsync::Session plain;
    expect(lipsync::Session::try_create(cfg.c_str(), plain) == LIPSYNC_STATUS_OK, "a plain audio-only session");
    const double kClassifierDelay = plain.output_delay_s();
    expect(kClassifierDelay > 0.05 && kClassifierDelay < 0.15, "the classifier declares its delay");
    {
        lipsync::Session s;
        const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), options(true, model_dir), s);
        expect(c.ok() && s, "a session either way");
        const lipsync::MicrophoneEngine want = with_feature ? lipsync::MicrophoneEngine::Recogniser : lipsync::MicrophoneEngine::Classifier;
        expect(c.engine == want, std::string("engine with the model: ") + c.describe());
        const double delay = s.output_delay_s();
        expect(std::fabs(delay - (with_feature ? kRecogniserDelay : kClassifierDelay)) < 1e-9,
               "declared delay " + std::to_string(delay));
        const double decoded = decoded_after_a_second(s);
        // The recogniser's decoder thread runs; a classifier session has none (0).
        expect(with_feature ? decoded >= 0.9 : decoded == 0.0, "decoded " + std::to_string(decoded) + " s of 1 s pushed");
        if (!with_feature) expect(contains(c.reason, "pocketsphinx"), "the reason names the missing feature: " + c.reason);
        std::printf("choose: model at %s -> %s, delay %.4f s, decoded %.2f s\n", model_dir.c_str(), c.describe().c_str(), delay, decoded);
    }
    {
        lipsync::Session s;
        const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), options(false, model_dir), s);
        expect(c.ok() && s && c.engine == lipsync::MicrophoneEngine::Classifier, "switched off: " + c.describe());
            expect(std::fabs(s.output_delay_s() - kClassifierDelay) < 1e-12, "switched off: the classifier's delay " + std::to_string(s.output_delay_s()));
        std::printf("choose: switched off -> %s\n", c.describe().c_str());
    }
    {
        lipsync::Session s;
        const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), options(true, "/nonexistent/lipsync-model"), s);
        expect(c.ok() && s && c.engine == lipsync::MicrophoneEngine::Classifier, "no model: " + c.describe());
        expect(contains(c.reason, "no recogniser model at /nonexistent"), "no model: the reason says where: " + c.reason);
        std::printf("choose: no model -> %s\n", c.describe().c_str());
    }
    {
        // A directory the engine believed holds a model but does not: the library refuses it.
        lipsync::MicrophoneOptions o = options(true, "/nonexistent/lipsync-model");
        o.model_found = true;
        lipsync::Session s;
        const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), o, s);
        expect(c.ok() && s && c.engine == lipsync::MicrophoneEngine::Classifier, "a model that does not load: " + c.describe());
        expect(!c.reason.empty(), "a model that does not load: the library's reason");
        std::printf("choose: a model that does not load -> %s\n", c.describe().c_str());
    }
    {
        // A bad config fails in both engines: no session, the classifier's status.
        lipsync::Session s;
        const lipsync::MicrophoneChoice c = lipsync::create_microphone_session("{\"sample_rate\": -1}", options(true, model_dir), s);
        expect(!c.ok() && !s && c.status == LIPSYNC_STATUS_INVALID_CONFIG, "a bad config: no session");
    }
    expect(lipsync::json_string("a\"b\\c\n") == "\"a\\\"b\\\\c\\u000a\"", "json_string escapes " + lipsync::json_string("a\"b\\c\n"));
}

// The microphone path (Audio::FAudioCapture's 10 ms callbacks through CaptureInput into a
// TapPlayer, game frames at 60 Hz) with the chosen engine: the mouth is never closer than the
// session's output_delay_s to the newest audio, but no more than two callbacks and a frame further,
// never goes back, and moves. A recogniser's decoder is given the time it takes (the clip is fed
// faster than real time, so each callback waits until it is decoded, as it would be live).
void capture_with(bool use) {
    const std::string cfg = config();
    lipsync::Session session;
    const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), options(use, model_dir), session);
    expect(c.ok(), "a session");
    if (!c.ok()) return;
    const bool recogniser = c.engine == lipsync::MicrophoneEngine::Recogniser;
    expect(recogniser == (use && with_feature), "engine: " + c.describe());
    lipsync::TapPlayer player(session);
    lipsync::CaptureInput input(player, rate);
    const double delay = session.output_delay_s();
    const int callback = rate / 100;
    const double callback_s = static_cast<double>(callback) / rate;
    std::vector<float> w(session.channel_count()), stereo(2 * static_cast<std::size_t>(callback));
    double wall = 1.0, closest = 1e9, farthest = 0, prev = 0, back = 0, most = 0;
    long next = 0;
    const long callbacks = static_cast<long>(audio.size()) / callback;
    bool ticks_ok = true;
    while (next < callbacks) {
        wall += 1.0 / 60.0;
        for (; next < callbacks && 1.0 + (next + 1) * callback_s <= wall; next++) {
            for (int f = 0; f < callback; f++) {
                const float x = audio[static_cast<std::size_t>(next * callback + f)];
                stereo[2 * static_cast<std::size_t>(f)] = x;
                stereo[2 * static_cast<std::size_t>(f) + 1] = x;
            }
            input.on_capture(stereo.data(), static_cast<std::size_t>(callback), 2, next * callback_s, false);
        }
        if (recogniser) {
            const double pushed = session.audio_clock_s();
            // The decoder steps in whole steps (50 ms by default; 0.1 s of slack): wait, at most 5 s.
            for (int i = 0; i < 500 && session.decoded_s() + 0.1 < pushed; i++) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        ticks_ok = ticks_ok && player.tick(wall, w.data(), w.size()) == LIPSYNC_STATUS_OK;
        const double behind = session.audio_clock_s() - player.mouth_s();
        if (session.audio_clock_s() > delay + 0.1) {
            closest = std::min(closest, behind);
            farthest = std::max(farthest, behind);
        }
        back = std::max(back, prev - player.mouth_s());
        prev = player.mouth_s();
        for (float x : w) most = std::max(most, static_cast<double>(x));
    }
    const double slack = 2 * callback_s + 1.0 / 60.0;
    expect(ticks_ok, "every tick samples");
    expect(closest >= delay - 1e-9, "the mouth stays output_delay_s behind the newest audio (closest " + std::to_string(closest) + " s)");
    expect(farthest <= delay + slack, "and no more than two callbacks and a frame further (farthest " + std::to_string(farthest) + " s)");
    expect(back <= 0, "the mouth time never goes back");
    expect(most > 0.2, "the mouth moves (largest weight " + std::to_string(most) + ")");
    std::printf("capture (%s): delay %.4f s, mouth %.4f..%.4f s behind the newest audio, largest weight %.3f\n", c.describe().c_str(), delay,
                closest, farthest, most);
}

void capture() {
    capture_with(true);
    capture_with(false);
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: microphone DIR CASE with|without MODEL_DIR\n");
        return 2;
    }
    const std::string dir = argv[1], name = argv[2];
    with_feature = std::string(argv[3]) == "with";
    model_dir = argv[4];
    {
        std::ifstream f(dir + "/clip.f32", std::ios::binary);
        std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        audio.resize(bytes.size() / 4);
        std::memcpy(audio.data(), bytes.data(), audio.size() * 4);
        std::ifstream r(dir + "/rate.txt");
        r >> rate;
    }
    expect(audio.size() > static_cast<std::size_t>(rate), "a clip of over a second");
    if (name == "choose") choose();
    else if (name == "capture") capture();
    else {
        std::fprintf(stderr, "unknown case %s\n", name.c_str());
        return 2;
    }
    std::printf("microphone %s (C++, %s pocketsphinx): %s\n", name.c_str(), with_feature ? "with" : "without", failures ? "FAIL" : "ok");
    return failures ? 1 : 0;
}
