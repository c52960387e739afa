//! The C ABI from C: programs under `tests/c/` compiled with `cc -std=c99 -Wall -Wextra -Werror`
//! against `include/lipsync.h` and the library this `cargo test` run built, then run three
//! ways: plain (static library), under ASan + UBSan (shared library), and the plain build under
//! valgrind (no invalid access, no definite or indirect leak). Also: the header compiles as
//! C99 and as C++17, the C example builds and runs, the hot exports do not allocate, and the
//! status codes keep their numbers.
//!
//! `tests/c/stream.c` streams a clip from an audio thread in 256-frame blocks, pushes its
//! phonemes from a second thread, samples at 60 fps on the main thread, and compares every
//! frame with the Rust offline bake (written here into a temp dir) within 1e-4.
//!
//! A missing tool fails the test with the Debian package to install (`gcc`, `g++`,
//! `valgrind`); nothing is skipped silently.

#![expect(unsafe_code, reason = "the allocation test calls the C ABI exports from Rust")]

use std::path::{Path, PathBuf};
use std::process::Command;

use lipsync_testkit::harness::{
    compile_c, lib_dir, require, root, run, runtime_libs, scratch, stream_data, stream_data_of, CBuild,
};

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use lipsync::ffi::*;

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

/// `source` compiled as `build` says, linked with what this run's runtime needs.
fn compile(source: &str, dir: &Path, build: CBuild) -> PathBuf {
    compile_c(source, dir, build, runtime_libs(cfg!(feature = "pocketsphinx")))
}

fn sanitized(exe: &Path) -> Command {
    let mut cmd = Command::new(exe);
    // Cargo's LD_LIBRARY_PATH for tests also lists target/<profile>, which may hold an older
    // uplifted liblipsync.so, and it outranks the rpath: point it at this run's library.
    cmd.env("LD_LIBRARY_PATH", lib_dir())
        .env(
            "ASAN_OPTIONS",
            "detect_leaks=1:abort_on_error=1:strict_string_checks=1",
        )
        .env("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1");
    cmd
}

fn valgrind(exe: &Path) -> Command {
    require("valgrind", "--version", "valgrind");
    let mut cmd = Command::new("valgrind");
    cmd.args([
        "--error-exitcode=1",
        "--leak-check=full",
        "--errors-for-leak-kinds=definite,indirect",
        "--show-leak-kinds=definite,indirect",
        "--track-origins=yes",
        "--quiet",
    ])
    .arg(exe);
    cmd
}

fn assert_stream_ok(stdout: &str) {
    assert!(stdout.contains(": ok"), "stream.c did not report ok: {stdout}");
}

#[test]
fn c_stream_from_three_threads_matches_the_rust_bake() {
    let dir = scratch("c_abi", "stream_plain");
    stream_data(&dir);
    let exe = compile("tests/c/stream.c", &dir, CBuild::Plain);
    assert_stream_ok(&run(Command::new(&exe).arg(&dir), "stream (plain)"));
}

/// The TTS pattern of issue 11: every phoneme first, the audio pushed from another thread far
/// faster than real time, sampling 1 s behind the audio head, the end flushed; on a female and
/// a male voice, direct and in worker mode.
#[test]
fn c_tts_pattern_matches_the_rust_bake_to_the_last_frame() {
    for clip in ["female_normal", "male_fast"] {
        let dir = scratch("c_abi", &format!("stream_tts_{clip}"));
        stream_data_of(&dir, clip);
        let exe = compile("tests/c/stream.c", &dir, CBuild::Plain);
        for pattern in ["tts", "tts-worker"] {
            let out = run(Command::new(&exe).arg(&dir).arg(pattern), "stream (tts)");
            assert_stream_ok(&out);
            assert!(out.contains(pattern), "{out}");
        }
    }
}

#[test]
fn c_tts_pattern_under_asan_and_ubsan() {
    let dir = scratch("c_abi", "stream_tts_sanitized");
    stream_data_of(&dir, "female_normal");
    let exe = compile("tests/c/stream.c", &dir, CBuild::Sanitized);
    assert_stream_ok(&run(
        sanitized(&exe).arg(&dir).arg("tts-worker"),
        "stream tts-worker (ASan+UBSan)",
    ));
}

#[test]
fn c_stream_under_asan_and_ubsan() {
    let dir = scratch("c_abi", "stream_sanitized");
    stream_data(&dir);
    let exe = compile("tests/c/stream.c", &dir, CBuild::Sanitized);
    assert_stream_ok(&run(sanitized(&exe).arg(&dir), "stream (ASan+UBSan)"));
}

#[test]
fn c_stream_under_valgrind() {
    let dir = scratch("c_abi", "stream_valgrind");
    stream_data(&dir);
    let exe = compile("tests/c/stream.c", &dir, CBuild::Plain);
    assert_stream_ok(&run(valgrind(&exe).arg(&dir), "stream (valgrind)"));
}

#[test]
fn c_bad_input_gives_the_documented_statuses() {
    let dir = scratch("c_abi", "bad_input_plain");
    let exe = compile("tests/c/bad_input.c", &dir, CBuild::Plain);
    run(&mut Command::new(&exe), "bad_input (plain)");
}

#[test]
fn c_bad_input_under_asan_and_ubsan() {
    let dir = scratch("c_abi", "bad_input_sanitized");
    let exe = compile("tests/c/bad_input.c", &dir, CBuild::Sanitized);
    run(&mut sanitized(&exe), "bad_input (ASan+UBSan)");
}

#[test]
fn c_bad_input_under_valgrind() {
    let dir = scratch("c_abi", "bad_input_valgrind");
    let exe = compile("tests/c/bad_input.c", &dir, CBuild::Plain);
    run(&mut valgrind(&exe), "bad_input (valgrind)");
}

#[test]
fn c_concurrent_batches_go_in_whole_or_not_at_all() {
    let dir = scratch("c_abi", "concurrent_batches_plain");
    let exe = compile("tests/c/concurrent_batches.c", &dir, CBuild::Plain);
    run(&mut Command::new(&exe), "concurrent_batches (plain)");
}

#[test]
fn c_concurrent_batches_under_asan_and_ubsan() {
    let dir = scratch("c_abi", "concurrent_batches_sanitized");
    let exe = compile("tests/c/concurrent_batches.c", &dir, CBuild::Sanitized);
    run(&mut sanitized(&exe), "concurrent_batches (ASan+UBSan)");
}

#[test]
fn c_timing_documents_push_whole_or_fail_with_their_line() {
    let dir = scratch("c_abi", "timing_plain");
    let exe = compile("tests/c/timing.c", &dir, CBuild::Plain);
    run(&mut Command::new(&exe), "timing (plain)");
}

#[test]
fn c_timing_documents_under_asan_and_ubsan() {
    let dir = scratch("c_abi", "timing_sanitized");
    let exe = compile("tests/c/timing.c", &dir, CBuild::Sanitized);
    run(&mut sanitized(&exe), "timing (ASan+UBSan)");
}

#[test]
fn c_timing_documents_under_valgrind() {
    let dir = scratch("c_abi", "timing_valgrind");
    let exe = compile("tests/c/timing.c", &dir, CBuild::Plain);
    run(&mut valgrind(&exe), "timing (valgrind)");
}

#[test]
fn header_compiles_as_c99_and_cpp17() {
    require("cc", "--version", "gcc");
    require("g++", "--version", "g++");
    let header = root().join("include/lipsync.h");
    run(
        Command::new("cc")
            .args([
                "-std=c99",
                "-pedantic",
                "-fsyntax-only",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-x",
                "c",
            ])
            .arg(&header),
        "cc -std=c99 -fsyntax-only lipsync.h",
    );
    run(
        Command::new("g++")
            .args([
                "-std=c++17",
                "-fsyntax-only",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-x",
                "c++",
            ])
            .arg(&header),
        "g++ -std=c++17 -fsyntax-only lipsync.h",
    );
}

#[test]
fn c_example_builds_with_its_documented_line_and_runs() {
    require("cc", "--version", "gcc");
    let source = std::fs::read_to_string(root().join("examples/c/quickstart.c")).expect("example");
    assert!(
        source.contains(
            "cc -std=c99 -Wall -Wextra -Iinclude examples/c/quickstart.c -Ltarget/release -llipsync"
        ),
        "the example's build line changed; update this test with it"
    );
    let dir = scratch("c_abi", "example");
    let libs = lib_dir();
    let exe = dir.join("quickstart");
    // The documented line, with this run's library directory for `target/release`.
    run(
        Command::new("cc")
            .current_dir(root())
            .args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-Iinclude",
                "examples/c/quickstart.c",
            ])
            .arg(format!("-L{}", libs.display()))
            .args(["-llipsync", "-lpthread", "-ldl", "-lm", "-o"])
            .arg(&exe),
        "cc examples/c/quickstart.c",
    );
    let out = run(Command::new(&exe).env("LD_LIBRARY_PATH", &libs), "quickstart");
    assert!(
        out.contains("lipsync 0.1") || out.starts_with("lipsync "),
        "{out}"
    );
    assert!(out.contains("t=1.20s"), "the example stopped early: {out}");
}

#[test]
fn status_codes_are_never_renumbered() {
    let expected = [
        (lipsync_status::Ok, 0),
        (lipsync_status::NullArgument, 1),
        (lipsync_status::InvalidArgument, 2),
        (lipsync_status::InvalidConfig, 3),
        (lipsync_status::UnknownPhoneme, 4),
        (lipsync_status::BufferTooSmall, 5),
        (lipsync_status::QueueFull, 6),
        (lipsync_status::Panic, 7),
        (lipsync_status::Poisoned, 8),
        (lipsync_status::Busy, 9),
        (lipsync_status::InvalidTiming, 10),
        (lipsync_status::NoPronouncer, 11),
    ];
    for (status, value) in expected {
        assert_eq!(status as u32, value, "{status:?} was renumbered");
    }
}

fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, u32) {
    reset_violation_count();
    let r = assert_no_alloc(f);
    (r, violation_count())
}

#[test]
fn push_audio_and_sample_do_not_allocate_and_push_audio_failures_neither() {
    let mut session = std::ptr::null_mut();
    // SAFETY: a NUL-terminated config and a valid out-pointer.
    let status = unsafe {
        lipsync_session_new(
            c"{\"sample_rate\": 16000, \"alphabet\": \"arpabet\"}".as_ptr(),
            &mut session,
        )
    };
    assert_eq!(status, lipsync_status::Ok);
    // SAFETY: a live handle.
    let channels = unsafe { lipsync_session_channel_count(session) };
    // SAFETY: a live handle and a NUL-terminated symbol.
    let status = unsafe { lipsync_session_push_phoneme(session, c"AA1".as_ptr(), 0.3, 0.6) };
    assert_eq!(status, lipsync_status::Ok);
    let block: Vec<f32> = (0..256).map(|i| (i as f32 * 0.05).sin() * 0.3).collect();
    let mut out = vec![0.0f32; channels];
    let handle = session as usize;
    // On a fresh thread, so the first use of the thread-local error slot is inside the guard.
    let ((), n) = std::thread::spawn(move || {
        let session = handle as *mut lipsync_session;
        allocations_in(|| {
            for i in 0..200 {
                // SAFETY: a live handle and 256 readable floats; one audio thread.
                let s = unsafe { lipsync_session_push_audio(session, block.as_ptr(), block.len()) };
                assert_eq!(s, lipsync_status::Ok);
                if i % 4 == 3 {
                    // SAFETY: a live handle and `channels` writable floats; one sampling thread.
                    let s = unsafe {
                        lipsync_session_sample(session, i as f64 * 0.004, out.as_mut_ptr(), out.len())
                    };
                    assert_eq!(s, lipsync_status::Ok);
                }
            }
            // The audio thread's failure paths store static messages.
            // SAFETY: NULL arguments are checked.
            let s = unsafe { lipsync_session_push_audio(std::ptr::null_mut(), block.as_ptr(), 1) };
            assert_eq!(s, lipsync_status::NullArgument);
            // SAFETY: as above.
            let s = unsafe { lipsync_session_push_audio(session, std::ptr::null(), 1) };
            assert_eq!(s, lipsync_status::NullArgument);
            // SAFETY: the size overflows and is refused before any read.
            let s = unsafe { lipsync_session_push_audio(session, block.as_ptr(), usize::MAX) };
            assert_eq!(s, lipsync_status::InvalidArgument);
            // SAFETY: a live handle; an out-of-range index gives NULL.
            assert!(unsafe { lipsync_session_channel_name(session, channels) }.is_null());
            assert!(!lipsync_last_error().is_null());
            // The audio clock: 200 blocks of 256 frames at 16 kHz, readable from any thread.
            // SAFETY: a live handle.
            let clock = unsafe { lipsync_session_audio_clock_s(session) };
            assert!((clock - 200.0 * 256.0 / 16_000.0).abs() < 1e-12, "{clock}");
            // SAFETY: NULL gives 0.
            assert_eq!(unsafe { lipsync_session_audio_clock_s(std::ptr::null()) }, 0.0);
        })
    })
    .join()
    .expect("audio thread");
    assert_eq!(n, 0, "the audio-thread exports allocated {n} times");
    // SAFETY: a live handle, no other call running.
    unsafe { lipsync_session_free(session) };
}

/// `lipsync_recogniser_cepstral_mean` exists in every build: without the `pocketsphinx` feature
/// it says so with `LIPSYNC_STATUS_INVALID_CONFIG` (as `lipsync_session_new_recogniser` does) and
/// writes nothing; with it, a tone in syllables over a quiet room's noise (5 s, 0.3 s on and
/// 0.1 s off: 3.8 s of speech, more than the 3 s a calibration needs) measures a start that a
/// recogniser session takes back.
#[test]
fn recogniser_cepstral_mean_is_measured_or_refused_with_the_reason() {
    let mut seed = 5u32;
    let tone: Vec<f32> = (0..80_000)
        .map(|i| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let room = ((seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 0.002;
            let on = i % 6_400 < 4_800;
            room + if on { (i as f32 * 0.07).sin() * 0.3 } else { 0.0 }
        })
        .collect();
    let mut json: *mut std::ffi::c_char = std::ptr::null_mut();
    // SAFETY: tone.len() (80 000) readable floats, a NULL recogniser_json, a valid out-pointer.
    let status = unsafe {
        lipsync_recogniser_cepstral_mean(tone.as_ptr(), tone.len(), 16_000, std::ptr::null(), &mut json)
    };
    // SAFETY: lipsync_last_error is NUL-terminated.
    let error = unsafe { std::ffi::CStr::from_ptr(lipsync_last_error()) }
        .to_string_lossy()
        .into_owned();
    if cfg!(feature = "pocketsphinx") {
        assert_eq!(status, lipsync_status::Ok, "{error}");
        assert!(!json.is_null());
        // SAFETY: a NUL-terminated string from the export.
        let text = unsafe { std::ffi::CStr::from_ptr(json) }
            .to_str()
            .expect("UTF-8")
            .to_owned();
        // SAFETY: the export's string, freed once.
        unsafe { lipsync_string_free(json) };
        let value: serde_json::Value = serde_json::from_str(&text).expect("JSON");
        assert_eq!(value["start"].as_array().map(Vec::len), Some(13), "{text}");
        let recogniser = std::ffi::CString::new(format!("{{\"cepstral_mean\": {text}}}")).expect("no NUL");
        let mut session = std::ptr::null_mut();
        // SAFETY: NUL-terminated strings and a valid out-pointer.
        let status =
            unsafe { lipsync_session_new_recogniser(std::ptr::null(), recogniser.as_ptr(), &mut session) };
        assert_eq!(status, lipsync_status::Ok);
        // SAFETY: a live handle, freed once.
        unsafe { lipsync_session_free(session) };
    } else {
        assert_eq!(status, lipsync_status::InvalidConfig);
        assert!(error.contains("pocketsphinx"), "{error}");
        assert!(json.is_null());
    }
    // SAFETY: NULL out_json is refused before anything is read.
    let status = unsafe {
        lipsync_recogniser_cepstral_mean(
            tone.as_ptr(),
            tone.len(),
            16_000,
            std::ptr::null(),
            std::ptr::null_mut(),
        )
    };
    assert_eq!(status, lipsync_status::NullArgument);
}

/// The exports that take a clip as a pointer and a count check both before they read: a NULL
/// pointer with samples to read is `NullArgument` naming the argument once, after the export, a
/// count whose bytes overflow `isize` (the first such count) is `InvalidArgument`, and a count
/// of 0 reads nothing, so its pointer may be NULL.
#[test]
fn a_clip_given_as_a_pointer_and_a_count_is_checked_before_it_is_read() {
    let error = || {
        // SAFETY: lipsync_last_error is NUL-terminated.
        unsafe { std::ffi::CStr::from_ptr(lipsync_last_error()) }
            .to_string_lossy()
            .into_owned()
    };
    let never_read = std::ptr::NonNull::<f32>::dangling().as_ptr();
    let too_many = isize::MAX as usize / size_of::<f32>() + 1;
    let too_large = |export: &str, what: &str| {
        let e = error();
        assert!(
            e == format!("{export}: {what}: a count of {too_many} samples is too large"),
            "{e}"
        );
    };
    let mut json: *mut std::ffi::c_char = std::ptr::null_mut();
    // SAFETY: each call is refused before it reads `samples`; `json` is a valid out-pointer.
    unsafe {
        let status =
            lipsync_recogniser_cepstral_mean(std::ptr::null(), 16_000, 16_000, std::ptr::null(), &mut json);
        assert_eq!(status, lipsync_status::NullArgument);
        assert_eq!(error(), "lipsync_recogniser_cepstral_mean: samples is NULL");
        let status =
            lipsync_recogniser_cepstral_mean(never_read, too_many, 16_000, std::ptr::null(), &mut json);
        assert_eq!(status, lipsync_status::InvalidArgument);
        too_large("lipsync_recogniser_cepstral_mean", "samples");
        let status =
            lipsync_recogniser_cepstral_mean(std::ptr::null(), 0, 16_000, std::ptr::null(), &mut json);
        assert_ne!(status, lipsync_status::NullArgument, "{}", error());
    }
    assert!(json.is_null(), "nothing written on failure");

    let viseme = c"MMM";
    let mut profiles = std::ptr::null_mut();
    let calibrate = |samples: *const f32, sample_count: usize, profiles: &mut *mut lipsync_profiles| {
        let take = lipsync_calibration_take {
            viseme: viseme.as_ptr(),
            samples,
            sample_count,
        };
        // SAFETY: one take whose samples are refused before they are read, a valid out-pointer.
        unsafe { lipsync_audio_only_calibrate(std::ptr::null(), &take, 1, 16_000, profiles) }
    };
    assert_eq!(
        calibrate(std::ptr::null(), 100, &mut profiles),
        lipsync_status::NullArgument
    );
    assert_eq!(error(), "lipsync_audio_only_calibrate: take 0's samples is NULL");
    assert_eq!(
        calibrate(never_read, too_many, &mut profiles),
        lipsync_status::InvalidArgument
    );
    too_large("lipsync_audio_only_calibrate", "take 0's samples");
    // An empty take is read as no audio (and refused for holding no speech), not as NULL.
    assert_ne!(
        calibrate(std::ptr::null(), 0, &mut profiles),
        lipsync_status::NullArgument,
        "{}",
        error()
    );
    assert!(profiles.is_null(), "nothing written on failure");
}
