//! The recogniser and live text modes through the C ABI (feature `pocketsphinx`):
//! `tests/c/decoded.c`, compiled against `include/lipsync.h` and this run's static library (plus
//! the system PocketSphinx), plays a committed clip through `lipsync_session_new_recogniser` /
//! `lipsync_session_new_live_text` with the ordinary session calls, and its weights must equal
//! those of the Rust `MicSession` / `TextSession` played the same way: the C handle is the Rust
//! session, the same phones in the same order. Also under ASan + UBSan (the shared library);
//! the C program checks the documented statuses too.
//!
//! ```sh
//! cargo test --release --features pocketsphinx --test c_decoded
//! ```

#![cfg(feature = "pocketsphinx")]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use lipsync::align::live::{LiveAlignerConfig, TextSession};
use lipsync::recognise::{MicSession, RecogniserConfig};
use lipsync::rig::Rig;
use lipsync::stream::SessionConfig;
use lipsync_testkit::clips::{self, speech_dir};
use lipsync_testkit::harness::{compile_c, lib_dir, run, scratch, CBuild, POCKETSPHINX_LIBS};

/// 4.8 s: a calibration needs 3 s of speech (`MIN_CALIBRATION_SPEECH_S`; male_normal holds 2.7).
const CLIP: &str = "male_slow";

/// `tests/c/decoded.c` built as `build` says, with the system PocketSphinx.
fn compile(dir: &Path, build: CBuild) -> PathBuf {
    compile_c("tests/c/decoded.c", dir, build, POCKETSPHINX_LIBS)
}

/// Writes the clip, its rate and its text for the C program; returns the samples and rate.
fn write_data(dir: &Path) -> (Vec<f32>, u32) {
    let clip = clips::load(&speech_dir(), CLIP);
    let bytes: Vec<u8> = clip.samples.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(dir.join("clip.f32"), bytes).expect("clip");
    std::fs::write(dir.join("rate.txt"), clip.rate.to_string()).expect("rate");
    std::fs::write(dir.join("text.txt"), clips::text_of(CLIP).expect("words")).expect("text");
    (clip.samples, clip.rate)
}

fn read_out(dir: &Path) -> Vec<f32> {
    std::fs::read(dir.join("out.f32"))
        .expect("out.f32")
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

fn session_config(rate: u32) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.rig = Rig::preset("paper").expect("rig");
    c
}

/// The C program's procedure in Rust: 160-frame blocks, `update` and a wait for the decoder's
/// whole steps after each, a flush, then every 10 ms sampled.
macro_rules! play {
    ($session:expr, $audio:expr, $samples:expr, $rate:expr) => {{
        let (mut s, mut a) = ($session, $audio);
        let mut pushed = 0u64;
        for b in $samples.chunks(160) {
            a.push_audio(b);
            pushed += b.len() as u64;
            s.update();
            assert!(s.wait_decoded(pushed, Duration::from_secs(60)), "decoder stalled");
        }
        assert!(s.flush_audio(), "the decoder did not finish the flush");
        let channels = s.channel_count();
        let frames = ($samples.len() as f64 / f64::from($rate) * 100.0) as usize;
        let mut out = vec![0.0f32; frames * channels];
        for (k, o) in out.chunks_exact_mut(channels).enumerate() {
            s.sample(k as f64 * 0.01, o).expect("sample");
        }
        out
    }};
}

fn assert_same(c: &[f32], rust: &[f32], what: &str) {
    assert_eq!(c.len(), rust.len(), "{what}: frame counts");
    let worst = c
        .iter()
        .zip(rust)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    // Not a vacuous match: the mouth moved.
    let moved = rust.iter().filter(|x| **x > 0.1).count();
    assert!(moved > 100, "{what}: only {moved} weights above 0.1");
    assert!(worst <= 1e-6, "{what}: C and Rust differ by up to {worst}");
}

#[test]
fn c_recogniser_session_gives_the_rust_mic_sessions_weights() {
    let dir = scratch("c_decoded", "recogniser");
    let (samples, rate) = write_data(&dir);
    let exe = compile(&dir, CBuild::Plain);
    let out = run(
        Command::new(&exe).arg(&dir).arg("recogniser"),
        "decoded recogniser",
    );
    assert!(out.contains(": ok"), "{out}");
    let (m, a) = MicSession::new(&session_config(rate), &RecogniserConfig::default()).expect("model");
    let rust = play!(m, a, samples, rate);
    assert_same(&read_out(&dir), &rust, "recogniser");
}

#[test]
fn c_live_text_session_gives_the_rust_text_sessions_weights() {
    let dir = scratch("c_decoded", "text");
    let (samples, rate) = write_data(&dir);
    let exe = compile(&dir, CBuild::Plain);
    let out = run(Command::new(&exe).arg(&dir).arg("text"), "decoded text");
    assert!(out.contains(": ok"), "{out}");
    let (t, a) = TextSession::new(&session_config(rate), &LiveAlignerConfig::default()).expect("model");
    t.push_text_at(&clips::text_of(CLIP).expect("words"), 0.0)
        .expect("text");
    let rust = play!(t, a, samples, rate);
    assert_same(&read_out(&dir), &rust, "live text");
}

/// A start measured by `lipsync_recogniser_cepstral_mean` round-trips: passed back as
/// `"cepstral_mean"`, the C session's weights are the Rust session's with that start (exactly the
/// start `cepstral_mean_at` measures, weighted as 500 frames), and they differ from the
/// default start's (so a key read and ignored would fail). The C program also checks that bad
/// values are refused by both constructors.
#[test]
fn c_recogniser_session_with_a_measured_start_gives_the_rust_sessions_weights() {
    use lipsync::recognise::{cepstral_mean_at, CepstralMean};
    let dir = scratch("c_decoded", "calibrated");
    let (samples, rate) = write_data(&dir);
    let exe = compile(&dir, CBuild::Plain);
    let out = run(
        Command::new(&exe).arg(&dir).arg("calibrated"),
        "decoded calibrated",
    );
    assert!(out.contains(": ok"), "{out}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("mean.json")).expect("mean.json"))
            .expect("JSON");
    let start = cepstral_mean_at(&samples, rate, &RecogniserConfig::default()).expect("mean");
    let from_c: Vec<f32> = json["start"]
        .as_array()
        .expect("start")
        .iter()
        .map(|x| x.as_f64().expect("number") as f32)
        .collect();
    assert_eq!(
        from_c,
        start.to_vec(),
        "the JSON's start is the measured one, exactly"
    );
    assert_eq!(json["prior_frames"], 500);
    let mut r = RecogniserConfig::default();
    r.cepstral_mean = CepstralMean::Adaptive {
        start,
        prior_frames: 500,
    };
    let (m, a) = MicSession::new(&session_config(rate), &r).expect("model");
    let rust = play!(m, a, samples, rate);
    let c = read_out(&dir);
    assert_same(&c, &rust, "calibrated recogniser");
    let (m, a) = MicSession::new(&session_config(rate), &RecogniserConfig::default()).expect("model");
    let default = play!(m, a, samples, rate);
    let differ = c
        .iter()
        .zip(&default)
        .filter(|(x, y)| (*x - *y).abs() > 1e-3)
        .count();
    assert!(differ > 50, "the measured start changed only {differ} weights");
}

#[test]
fn c_decoded_sessions_under_asan_and_ubsan() {
    let dir = scratch("c_decoded", "sanitized");
    write_data(&dir);
    let exe = compile(&dir, CBuild::Sanitized);
    // LeakSanitizer finds 1.2 kB that sphinxbase allocates (`__ckd_calloc__`, no lipsync frame
    // in the stack; `ps_init` failing on a missing model is one of the status checks) and never
    // frees: suppressed for that library only, so a leak of this program or of lipsync still
    // fails the run.
    let supp = dir.join("lsan.supp");
    std::fs::write(&supp, "leak:libsphinxbase.so\n").expect("suppressions");
    for mode in ["recogniser", "text", "calibrated"] {
        let mut cmd = Command::new(&exe);
        cmd.env("LD_LIBRARY_PATH", lib_dir())
            .env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=1")
            .env("LSAN_OPTIONS", format!("suppressions={}", supp.display()))
            .env("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1");
        let out = run(cmd.arg(&dir).arg(mode), "decoded (ASan+UBSan)");
        assert!(out.contains(": ok"), "{out}");
    }
}
