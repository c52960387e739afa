//! The microphone components' engine choice in C++ (`include/lipsync_microphone.hpp`, what the
//! Unreal `ULipsyncMicrophoneComponent` calls) against the library this `cargo test` run built:
//! `tests/cpp/microphone.cpp`, compiled by `g++ -std=c++17 -Wall -Wextra -Werror` with the static
//! library (plus the system PocketSphinx when the run has the `pocketsphinx` feature) and run.
//!
//! Without the feature the recogniser is refused and the classifier runs, with the reason; with
//! it (and Debian's `pocketsphinx-en-us` model) the recogniser runs. Either way the microphone
//! path samples the session's declared `output_delay_s` behind the newest captured audio.
//!
//! ```sh
//! cargo test --release --test bindings_recogniser                          # the fallback
//! cargo test --release --features pocketsphinx --test bindings_recogniser  # the recogniser
//! ```

use std::path::Path;
use std::process::Command;

use lipsync_testkit::clips::{self, speech_dir};
use lipsync_testkit::harness::{compile_cpp, run, scratch, POCKETSPHINX_LIBS};

/// Debian `pocketsphinx-en-us`.
const MODEL_DIR: &str = "/usr/share/pocketsphinx/model/en-us";
const CLIP: &str = "male_normal";

fn build_flag() -> &'static str {
    if cfg!(feature = "pocketsphinx") {
        "with"
    } else {
        "without"
    }
}

fn write_clip(dir: &Path) {
    let clip = clips::load(&speech_dir(), CLIP);
    let bytes: Vec<u8> = clip.samples.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(dir.join("clip.f32"), bytes).expect("clip");
    std::fs::write(dir.join("rate.txt"), clip.rate.to_string()).expect("rate");
}

/// Builds `tests/cpp/microphone.cpp` and runs one case.
fn cpp_microphone(case: &str) -> String {
    let dir = scratch("bindings_recogniser", case);
    write_clip(&dir);
    let exe = dir.join("microphone");
    let libs = if cfg!(feature = "pocketsphinx") {
        POCKETSPHINX_LIBS
    } else {
        &[]
    };
    compile_cpp(
        &[Path::new("tests/cpp/microphone.cpp")],
        &["-pthread"],
        libs,
        &exe,
    );
    let out = run(
        Command::new(&exe)
            .arg(&dir)
            .arg(case)
            .arg(build_flag())
            .arg(MODEL_DIR),
        &format!("microphone {case} (C++)"),
    );
    assert!(
        out.contains(": ok"),
        "microphone.cpp {case} did not report ok: {out}"
    );
    out
}

#[test]
fn cpp_microphone_uses_the_recogniser_when_built_in_and_found_else_the_classifier_with_the_reason() {
    let out = cpp_microphone("choose");
    let want = if cfg!(feature = "pocketsphinx") {
        "-> recogniser,"
    } else {
        "-> classifier ("
    };
    assert!(out.contains(want), "expected `{want}` in:\n{out}");
}

#[test]
fn cpp_microphone_path_samples_the_chosen_sessions_declared_delay_behind_the_capture() {
    let out = cpp_microphone("capture");
    let recogniser_runs = out.matches("capture (recogniser)").count();
    let classifier_runs = out.matches("capture (classifier").count();
    let want = usize::from(cfg!(feature = "pocketsphinx"));
    assert!(
        recogniser_runs == want && classifier_runs == 2 - want,
        "one run per engine asked for:\n{out}"
    );
}

/// Calibration to a player's voice through the engine-free C++ the Unreal microphone component
/// calls (`lipsync::measure_voice_calibration`, `MicrophoneOptions::cepstral_mean`): a take
/// recorded through `CaptureInput` is measured, the start reaches the session (a start far from
/// the default decodes the clip differently; the default twice alike), a second of speech, a
/// damaged start and a missing model are refused with the reason; without the feature the
/// reason names it.
#[test]
fn cpp_microphone_calibration_is_measured_from_a_take_and_reaches_the_recogniser() {
    let out = cpp_microphone("calibrate");
    let want = if cfg!(feature = "pocketsphinx") {
        "calibrate: recogniser, calibrated;"
    } else {
        "calibrate: "
    };
    assert!(out.contains(want), "expected `{want}` in:\n{out}");
}
