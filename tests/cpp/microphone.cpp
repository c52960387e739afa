// The microphone's engine choice (include/lipsync_microphone.hpp) and the microphone path with
// either engine (lipsync::CaptureInput into lipsync::TapPlayer, as ULipsyncMicrophoneComponent
// drives them), against the library this run built. One case per run (tests/bindings_recogniser.rs
// has one #[test] per case):
//
//   g++ -std=c++17 -Iinclude tests/cpp/microphone.cpp target/release/liblipsync.a -lpthread -ldl -lm
//       [-lpocketsphinx -lsphinxbase]
//   ./microphone DIR CASE BUILD MODEL_DIR   CASE: choose capture calibrate   BUILD: with | without
//
// BUILD says whether the library was built with the `pocketsphinx` feature (what the test expects);
// MODEL_DIR holds the recogniser's acoustic model (en-us/). DIR holds clip.f32 (mono)
// and rate.txt.
#include <algorithm>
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

// Decodes `x` through `s` as tests/c/decoded.c does (160-frame blocks, the decoder's whole 50 ms
// steps waited for, a flush), then samples every 10 ms: deterministic for one start.
std::vector<float> decode_and_sample(lipsync::Session &s, const std::vector<float> &x) {
    const std::size_t step = static_cast<std::size_t>(0.05 * rate);
    for (std::size_t pushed = 0; pushed < x.size();) {
        const std::size_t n = std::min<std::size_t>(160, x.size() - pushed);
        s.try_push_audio(x.data() + pushed, n);
        pushed += n;
        s.try_update();
        const double want = pushed >= step ? static_cast<double>(pushed - step + 1) / rate : 0.0;
        for (int spin = 0; s.decoded_s() < want - 1e-9 && spin < 60000; spin++) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    expect(s.try_flush_audio() == LIPSYNC_STATUS_OK, "flush");
    const std::size_t channels = s.channel_count();
    const std::size_t frames = static_cast<std::size_t>(static_cast<double>(x.size()) / rate * 100.0);
    std::vector<float> out(frames * channels);
    for (std::size_t k = 0; k < frames; k++) s.try_sample(static_cast<double>(k) * 0.01, out.data() + k * channels, channels);
    return out;
}

double largest_difference(const std::vector<float> &a, const std::vector<float> &b) {
    double worst = a.size() == b.size() ? 0.0 : 1e9;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); i++) worst = std::max(worst, static_cast<double>(std::fabs(a[i] - b[i])));
    return worst;
}

// Calibration to the player's voice, as the Unreal microphone component runs it: a take of the
// player speaking recorded through CaptureInput into a one-prompt CalibrationRecorder (the clip
// twice: 5.9 s), measured by measure_voice_calibration, given back as
// MicrophoneOptions::cepstral_mean. The calibrated start reaches the session: a start far from
// the default decodes the clip differently, the default twice decodes it the same. A take with
// too little speech, a damaged saved start and a missing model are refused with the reason;
// without the feature nothing is measured and the reason names it.
void calibrate() {
    const std::string cfg = config();
    lipsync::Session session;
    const lipsync::MicrophoneChoice c = lipsync::create_microphone_session(cfg.c_str(), options(true, model_dir), session);
    expect(c.ok(), "a session");
    if (!c.ok()) return;
    lipsync::TapPlayer player(session);
    lipsync::CaptureInput input(player, rate);
    std::vector<float> twice(audio);
    twice.insert(twice.end(), audio.begin(), audio.end());
    const int callback = rate / 100;
    const std::size_t whole = twice.size() / static_cast<std::size_t>(callback) * static_cast<std::size_t>(callback);
    lipsync::CalibrationRecorder recorder({"Read the sentence on the screen"}, static_cast<double>(whole) / rate, rate);
    input.set_recorder(&recorder);
    expect(recorder.sample_rate() == 0, "a take not begun has no rate");
    recorder.begin(rate);
    for (std::size_t at = 0; at + static_cast<std::size_t>(callback) <= twice.size(); at += static_cast<std::size_t>(callback)) {
        input.on_capture(twice.data() + at, static_cast<std::size_t>(callback), 1, static_cast<double>(at) / rate, false);
    }
    input.set_recorder(nullptr);
    expect(recorder.complete(), "the take is recorded");
    // The rate the take was begun at outlives the device (the Unreal component's
    // FinishVoiceCalibration reads it after StopCapture); a take begun without one has none.
    expect(recorder.sample_rate() == rate, "the take's rate: " + std::to_string(recorder.sample_rate()));
    lipsync::CalibrationRecorder unknown({"Read"}, 1.0, rate);
    unknown.begin();
    expect(unknown.sample_rate() == 0, "a take begun without a rate has none");
    const std::vector<float> &take = recorder.take(0);
    // The take is the voice fed, sample for sample (mono: no mixing).
    expect(take.size() == whole && std::equal(take.begin(), take.end(), twice.begin()), "the take is the voice fed");
    std::string json, problem;
    const lipsync_status measured = lipsync::measure_voice_calibration(take.data(), take.size(), rate, options(true, model_dir), json, problem);
    std::string short_json, short_problem;
    const lipsync_status short_take = lipsync::measure_voice_calibration(take.data(), static_cast<std::size_t>(rate), rate,
                                                                         options(true, model_dir), short_json, short_problem);
    std::string none_json, none_problem;
    const lipsync_status no_model = lipsync::measure_voice_calibration(take.data(), take.size(), rate,
                                                                       options(true, "/nonexistent/lipsync-model"), none_json, none_problem);
    expect(no_model == LIPSYNC_STATUS_INVALID_CONFIG && contains(none_problem, "no recogniser model") && none_json.empty(),
           "no model: " + none_problem);
    if (!with_feature) {
        expect(measured == LIPSYNC_STATUS_INVALID_CONFIG && contains(problem, "pocketsphinx") && json.empty(),
               "without the feature nothing is measured: " + problem);
        lipsync::MicrophoneOptions o = options(true, model_dir);
        o.cepstral_mean = "{\"start\": [1, 2], \"prior_frames\": 500}";
        lipsync::Session s;
        const lipsync::MicrophoneChoice fallback = lipsync::create_microphone_session(cfg.c_str(), o, s);
        expect(fallback.ok() && s && fallback.engine == lipsync::MicrophoneEngine::Classifier && contains(fallback.reason, "pocketsphinx"),
               "without the feature the classifier runs: " + fallback.describe());
        std::printf("calibrate: %s; %s\n", problem.c_str(), fallback.describe().c_str());
        return;
    }
    expect(measured == LIPSYNC_STATUS_OK && contains(json, "\"start\":[") && contains(json, "\"prior_frames\":500"),
           "a measured start: " + json + " " + problem);
    expect(short_take == LIPSYNC_STATUS_INVALID_ARGUMENT && short_json.empty() && contains(short_problem, "s of speech") &&
               contains(short_problem, "at least 3.00 s"),
           "a second of speech is refused with the figures: " + short_problem);

    auto decoded_with = [&](const std::string &mean, lipsync::MicrophoneChoice &choice) {
        lipsync::MicrophoneOptions o = options(true, model_dir);
        o.cepstral_mean = mean;
        lipsync::Session s;
        choice = lipsync::create_microphone_session(cfg.c_str(), o, s);
        return choice.engine == lipsync::MicrophoneEngine::Recogniser ? decode_and_sample(s, audio) : std::vector<float>();
    };
    lipsync::MicrophoneChoice plain, plain2, mine, far, damaged;
    const std::vector<float> w_default = decoded_with("", plain);
    const std::vector<float> w_default2 = decoded_with("", plain2);
    const std::vector<float> w_mine = decoded_with(json, mine);
    const std::string far_start = "{\"start\": [75, -18, -5, -3, -3, -6, -1, -7, -8, -3, -3, -2, -3], \"prior_frames\": 500}";
    const std::vector<float> w_far = decoded_with(far_start, far);
    const std::vector<float> w_damaged = decoded_with("{\"start\": [1, 2], \"prior_frames\": 500}", damaged);
    expect(!plain.calibrated && plain.calibration_problem.empty(), "no calibration: " + plain.describe());
    expect(mine.engine == lipsync::MicrophoneEngine::Recogniser && mine.calibrated && mine.calibration_problem.empty() &&
               contains(mine.describe(), "recogniser, calibrated"),
           "the measured start is taken: " + mine.describe());
    expect(far.calibrated, "a far start is taken: " + far.describe());
    expect(damaged.engine == lipsync::MicrophoneEngine::Recogniser && !damaged.calibrated &&
               contains(damaged.calibration_problem, "cepstral_mean") && contains(damaged.describe(), "calibration refused"),
           "a damaged start: the recogniser with the default start, and why: " + damaged.describe());
    // "adaptive", "library" and null are taken but are no measured start: not "calibrated".
    for (const char *mean : {"\"adaptive\"", "\"library\"", "null"}) {
        lipsync::MicrophoneOptions o = options(true, model_dir);
        o.cepstral_mean = mean;
        lipsync::Session s;
        const lipsync::MicrophoneChoice choice = lipsync::create_microphone_session(cfg.c_str(), o, s);
        expect(choice.engine == lipsync::MicrophoneEngine::Recogniser && !choice.calibrated && choice.calibration_problem.empty(),
               std::string(mean) + " is taken and is no calibration: " + choice.describe());
    }
    const double same = largest_difference(w_default, w_default2);
    const double moved = largest_difference(w_default, w_far);
    const double damaged_diff = largest_difference(w_default, w_damaged);
    expect(!w_default.empty() && same < 1e-6, "the default start twice decodes alike (" + std::to_string(same) + ")");
    expect(moved > 0.1, "a far start decodes differently (" + std::to_string(moved) + ")");
    expect(damaged_diff < 1e-6, "a damaged start decodes as the default (" + std::to_string(damaged_diff) + ")");
    std::printf("calibrate: %s; default twice %.2g, far start %.3f, measured start %.3f from the default; short take: %s; damaged: %s\n",
                mine.describe().c_str(), same, moved, largest_difference(w_default, w_mine), short_problem.c_str(),
                damaged.describe().c_str());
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
    else if (name == "calibrate") calibrate();
    else {
        std::fprintf(stderr, "unknown case %s\n", name.c_str());
        return 2;
    }
    std::printf("microphone %s (C++, %s pocketsphinx): %s\n", name.c_str(), with_feature ? "with" : "without", failures ? "FAIL" : "ok");
    return failures ? 1 : 0;
}
