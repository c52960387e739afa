//! The engine bindings against the library this `cargo test` run built:
//!
//! - `include/lipsync.hpp`: `tests/cpp/stream.cpp` and `tests/cpp/characters.cpp` compiled by
//!   `g++ -std=c++17 -Wall -Wextra -Werror` (static library) and run; the header also compiles
//!   with `-fno-exceptions` (Unreal's default), where only the `try_*` forms exist.
//! - Unity: the P/Invoke layer and `LipsyncSession` (`bindings/unity/Runtime/*.cs`, less the
//!   MonoBehaviour) plus `tests/csharp/StreamTest.cs`, compiled by Mono's `mcs` and run by
//!   `mono` against `liblipsync.so` copied next to the exe; the MonoBehaviour and the rest of the
//!   runtime compiled against `tests/unity_stub/UnityEngine.cs`, so a typo fails the build.
//! - The C# and C++ character tables print the same canonical lines.
//!
//! Both stream programs read the clip, phonemes and Rust bake written here into a temp dir
//! (as `tests/c_abi.rs` does for C), compare every 60 fps frame within 1e-4 and check the lips
//! close at each p/b/m. A missing tool fails the test with the Debian package to install
//! (`g++`, `mono-mcs`, `mono-runtime`); nothing is skipped silently.

use std::path::{Path, PathBuf};
use std::process::Command;

use lipsync_testkit::harness::{
    compile_cpp, lib_dir, require, root, run, runtime_libs, scratch, stream_data, NATIVE_STATIC_LIBS,
};

fn gxx(sources: &[&str], flags: &[&str], exe: &Path) {
    let sources: Vec<&Path> = sources.iter().map(Path::new).collect();
    compile_cpp(&sources, flags, runtime_libs(cfg!(feature = "pocketsphinx")), exe);
}

fn assert_ok(stdout: &str, what: &str) {
    assert!(stdout.contains(": ok"), "{what} did not report ok: {stdout}");
}

#[test]
fn cpp_wrapper_streams_a_clip_matching_the_bake_and_closes_the_lips() {
    let dir = scratch("bindings", "cpp_stream");
    stream_data(&dir);
    let exe = dir.join("stream");
    gxx(&["tests/cpp/stream.cpp"], &["-pthread"], &exe);
    assert_ok(&run(Command::new(&exe).arg(&dir), "stream (C++)"), "stream.cpp");
}

/// Builds `tests/cpp/playback.cpp` (the Unreal plugin's engine-free timing logic,
/// `include/lipsync_playback.hpp`, against a simulated mixer and tap) and runs one case.
fn cpp_playback(case: &str) -> String {
    let dir = scratch("bindings", &format!("cpp_playback_{case}"));
    stream_data(&dir);
    let exe = dir.join("playback");
    gxx(&["tests/cpp/playback.cpp"], &["-pthread"], &exe);
    let out = run(
        Command::new(&exe).arg(&dir).arg(case),
        &format!("playback {case} (C++)"),
    );
    assert_ok(&out, &format!("playback.cpp {case}"));
    out
}

#[test]
fn cpp_a_ten_minute_line_given_at_once_plays_from_its_first_phoneme() {
    cpp_playback("long-line");
}

#[test]
fn cpp_pause_holds_the_mouth_and_resume_is_in_sync_within_a_frame() {
    cpp_playback("pause");
}

#[test]
fn cpp_seeks_forwards_and_backwards_are_in_sync_within_a_frame() {
    cpp_playback("seek");
}

#[test]
fn cpp_audio_only_mode_samples_its_declared_delay_behind_the_tap() {
    cpp_playback("audio-only");
}

#[test]
fn cpp_stop_relaxes_the_mouth() {
    cpp_playback("stop");
}

#[test]
fn cpp_a_21_ms_tap_clock_gives_a_smooth_monotonic_mouth_time_at_120_hz() {
    cpp_playback("smooth");
}

#[test]
fn cpp_a_sound_starting_buffers_after_play_closes_within_a_frame_of_its_audio() {
    cpp_playback("late-start");
}

#[test]
fn cpp_audio_clock_drifting_from_the_platform_clock_stays_in_sync_and_smooth() {
    cpp_playback("drift");
}

#[test]
fn cpp_capture_input_keeps_the_device_clock_through_gaps_and_samples_behind_the_delay() {
    cpp_playback("capture");
}

#[test]
fn cpp_calibration_recorder_records_the_prompted_takes_and_calibrates() {
    cpp_playback("calibration");
}

#[test]
fn cpp_alignment_tsv_reader_skips_comments_headers_and_bad_lines() {
    cpp_playback("tsv");
}

#[test]
fn cpp_wrapper_compiles_without_exceptions() {
    require("g++", "--version", "g++");
    let dir = scratch("bindings", "cpp_noexcept");
    let source = dir.join("noexcept.cpp");
    // Only the try_* forms exist; a throwing call would not compile.
    std::fs::write(
        &source,
        "#include \"lipsync.hpp\"\n#include \"LipsyncCharacterTables.h\"\n\
         static_assert(LIPSYNC_HPP_EXCEPTIONS == 0, \"-fno-exceptions must be detected\");\n\
         int main() {\n  lipsync::Session s;\n  float w[64];\n\
           if (lipsync::Session::try_create(\"{}\", s) != LIPSYNC_STATUS_OK) return 1;\n\
           if (s.try_push_phoneme(\"AA1\", 0.1, 0.3) != LIPSYNC_STATUS_OK) return 1;\n\
           std::string json;\n\
           if (lipsync::try_calibrate_audio_only(nullptr, 0, 16000, json) != LIPSYNC_STATUS_NULL_ARGUMENT) return 1;\n\
           return s.try_sample(0.2, w, 64) == LIPSYNC_STATUS_OK ? 0 : 1;\n}\n",
    )
    .expect("source");
    let exe = dir.join("noexcept");
    compile_cpp(
        &[&source],
        &["-fno-exceptions", "-fno-rtti"],
        runtime_libs(cfg!(feature = "pocketsphinx")),
        &exe,
    );
    run(&mut Command::new(&exe), "noexcept");
}

/// The canonical `character NAME|RIG|channel=morph;...` lines a program printed.
fn character_lines(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| l.starts_with("character "))
        .map(str::to_owned)
        .collect()
}

fn cpp_characters() -> Vec<String> {
    let dir = scratch("bindings", "cpp_characters");
    let exe = dir.join("characters");
    gxx(&["tests/cpp/characters.cpp"], &[], &exe);
    let out = run(&mut Command::new(&exe), "characters (C++)");
    assert_ok(&out, "characters.cpp");
    character_lines(&out)
}

#[test]
fn cpp_character_tables_fit_the_library() {
    assert_eq!(cpp_characters().len(), 9, "one line per character");
}

// ---------------------------------------------------------------------------------------------
// Unity (Mono)

const UNITY_RUNTIME: &str = "bindings/unity/Runtime";
/// The engine-free part of the runtime: what the Mono test program links.
const ENGINE_FREE: &[&str] = &[
    "LipsyncNative.cs",
    "LipsyncSession.cs",
    "LipsyncCharacters.cs",
    "LipsyncAlignment.cs",
    "LipsyncPlayback.cs",
    "LipsyncMicInput.cs",
];

fn mcs(sources: &[PathBuf], target: &str, out: &Path, refs: &[PathBuf]) {
    require("mcs", "--version", "mono-mcs");
    let mut cmd = Command::new("mcs");
    cmd.args(["-unsafe", "-warnaserror", "-nologo", "-langversion:7.2"])
        .arg(format!("-target:{target}"))
        .arg(format!("-out:{}", out.display()));
    for r in refs {
        cmd.arg(format!("-r:{}", r.display()));
    }
    cmd.args(sources);
    run(&mut cmd, &format!("mcs -out:{}", out.display()));
}

fn runtime_sources(names: &[&str]) -> Vec<PathBuf> {
    names.iter().map(|n| root().join(UNITY_RUNTIME).join(n)).collect()
}

/// Builds the Mono test program next to a copy of `liblipsync.so` (Mono's `DllImport("lipsync")`
/// probes `liblipsync.so` in the exe's directory, then the dlopen path).
fn mono_test_exe(dir: &Path) -> PathBuf {
    let mut sources = runtime_sources(ENGINE_FREE);
    sources.push(root().join("tests/csharp/StreamTest.cs"));
    let exe = dir.join("StreamTest.exe");
    mcs(&sources, "exe", &exe, &[]);
    std::fs::copy(lib_dir().join("liblipsync.so"), dir.join("liblipsync.so")).expect("copy liblipsync.so");
    exe
}

fn mono(exe: &Path, args: &[&Path]) -> String {
    require("mono", "--version", "mono-runtime");
    let dir = exe.parent().expect("exe dir");
    let mut cmd = Command::new("mono");
    cmd.arg("--debug").arg(exe).args(args).env("LD_LIBRARY_PATH", dir);
    run(&mut cmd, &format!("mono {}", exe.display()))
}

/// Builds `tests/csharp/PlaybackTest.cs` (the driver's engine-free timing logic against a
/// simulated engine) once per case directory and runs one case.
fn csharp_playback(case: &str) -> String {
    let dir = scratch("bindings", &format!("csharp_playback_{case}"));
    stream_data(&dir);
    let mut sources = runtime_sources(ENGINE_FREE);
    sources.push(root().join("tests/csharp/PlaybackTest.cs"));
    let exe = dir.join("PlaybackTest.exe");
    mcs(&sources, "exe", &exe, &[]);
    std::fs::copy(lib_dir().join("liblipsync.so"), dir.join("liblipsync.so")).expect("copy liblipsync.so");
    let out = mono(&exe, &[&dir, Path::new(case)]);
    assert_ok(&out, &format!("PlaybackTest.exe {case}"));
    out
}

#[test]
fn csharp_a_ten_minute_line_given_at_once_plays_from_its_first_phoneme() {
    csharp_playback("long-line");
}

#[test]
fn csharp_pause_holds_the_mouth_and_resume_is_in_sync_within_a_frame() {
    csharp_playback("pause");
}

#[test]
fn csharp_seeks_forwards_and_backwards_are_in_sync_within_a_frame() {
    csharp_playback("seek");
}

#[test]
fn csharp_stop_relaxes_the_mouth() {
    csharp_playback("stop");
}

#[test]
fn csharp_a_21_ms_audio_clock_gives_a_smooth_monotonic_mouth_time_at_120_hz() {
    csharp_playback("smooth");
}

#[test]
fn csharp_a_sound_starting_buffers_after_play_closes_within_a_frame_of_its_audio() {
    csharp_playback("late-start");
}

#[test]
fn csharp_per_frame_playback_allocates_nothing() {
    csharp_playback("alloc");
}

/// Builds `tests/csharp/MicTest.cs` (the Unity microphone path's engine-free logic against a
/// simulated microphone writing into a looping clip) and runs one case.
fn csharp_mic(case: &str) -> String {
    let dir = scratch("bindings", &format!("csharp_mic_{case}"));
    stream_data(&dir);
    let mut sources = runtime_sources(ENGINE_FREE);
    sources.push(root().join("tests/csharp/MicTest.cs"));
    let exe = dir.join("MicTest.exe");
    mcs(&sources, "exe", &exe, &[]);
    std::fs::copy(lib_dir().join("liblipsync.so"), dir.join("liblipsync.so")).expect("copy liblipsync.so");
    let out = mono(&exe, &[&dir, Path::new(case)]);
    assert_ok(&out, &format!("MicTest.exe {case}"));
    out
}

#[test]
fn csharp_mic_reads_every_frame_across_the_looping_clips_wrap() {
    csharp_mic("wrap");
}

#[test]
fn csharp_mic_stall_longer_than_the_clip_keeps_the_device_clock() {
    csharp_mic("gap");
}

#[test]
fn csharp_mic_waits_for_the_device_to_start() {
    csharp_mic("start-delay");
}

#[test]
fn csharp_mic_samples_at_least_output_delay_behind_the_newest_audio() {
    csharp_mic("delay");
}

#[test]
fn csharp_mic_per_frame_update_allocates_nothing() {
    csharp_mic("alloc");
}

#[test]
fn csharp_mic_calibration_flow_records_the_prompted_takes_and_calibrates() {
    csharp_mic("calibration");
}

#[test]
fn csharp_session_streams_a_clip_matching_the_bake_and_closes_the_lips() {
    let dir = scratch("bindings", "csharp_stream");
    stream_data(&dir);
    let exe = mono_test_exe(&dir);
    assert_ok(&mono(&exe, &[&dir]), "StreamTest.exe");
}

#[test]
fn csharp_and_cpp_character_tables_agree() {
    let dir = scratch("bindings", "csharp_characters");
    let exe = mono_test_exe(&dir);
    let out = mono(&exe, &[Path::new("--characters")]);
    assert_ok(&out, "StreamTest.exe --characters");
    assert_eq!(
        character_lines(&out),
        cpp_characters(),
        "the C# and C++ character tables differ"
    );
}

/// Each character's default mapping, under the shared name rule (a prefix ending in '.', '_' or
/// '__'), resolves every renamed channel to exactly one of the shape names its exporter writes
/// (`tests/data/shapes/exporter_shapes.tsv`: VRoid 0.x in Unity and Unreal, VRoid 1.x, Daz
/// Genesis 8, VRChat, VRM 1.0 expressions, Character Creator 3 and 4), in C# and in C++ alike.
#[test]
fn character_mappings_resolve_against_the_exporters_shape_names() {
    let shapes = root().join("tests/data/shapes/exporter_shapes.tsv");
    let dir = scratch("bindings", "csharp_shapes");
    let exe = mono_test_exe(&dir);
    let cs = mono(&exe, &[Path::new("--shapes"), &shapes]);
    assert!(cs.contains("shapes: ok"), "{cs}");
    let cpp_dir = scratch("bindings", "cpp_shapes");
    let cpp_exe = cpp_dir.join("characters");
    gxx(&["tests/cpp/characters.cpp"], &[], &cpp_exe);
    let cpp = run(
        Command::new(&cpp_exe).arg("--shapes").arg(&shapes),
        "characters --shapes",
    );
    assert!(cpp.contains("shapes: ok"), "{cpp}");
    let lines = |out: &str| -> Vec<String> {
        out.lines()
            .filter(|l| l.starts_with("resolve "))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(
        lines(&cs),
        lines(&cpp),
        "the C# and C++ name rules resolve differently"
    );
    assert_eq!(lines(&cs).len(), 8, "one line per exporter:\n{cs}");
    let line_of = |exporter: &str| {
        lines(&cs)
            .into_iter()
            .find(|l| l.contains(&format!("|{exporter}|")))
            .unwrap_or_else(|| panic!("no line for {exporter}:\n{cs}"))
    };
    // Both Character Creator naming forms, each against its own generation's shapes.
    let cc3 = line_of("cc3-std");
    let cc4 = line_of("cc4-ext");
    for (channel, cc3_name) in [
        ("V_Open", "Open"),
        ("V_Tight_O", "Tight-O"),
        ("V_Lip_Open", "Lip_Open"),
        ("V_Tongue_Curl_U", "Tongue_Curl-U"),
    ] {
        assert!(
            cc3.contains(&format!("{channel}={cc3_name};"))
                || cc3.ends_with(&format!("{channel}={cc3_name}")),
            "{cc3}"
        );
        assert!(cc4.contains(&format!("{channel}={channel}")), "{cc4}");
    }
    // VRM 1.0: the five vowels are the preset expressions of the same name.
    let vrm = line_of("vrm-1.0-expressions");
    for vowel in ["aa", "ih", "ou", "ee", "oh"] {
        assert!(vrm.contains(&format!("{vowel}={vowel}")), "{vrm}");
    }
    let vroid_unreal = lines(&cs)
        .into_iter()
        .find(|l| l.contains("vroid-0.x-unreal"))
        .expect("VRoid in Unreal");
    assert!(
        vroid_unreal.contains("aa=Face_M_F00_000_00_Fcl_MTH_A"),
        "{vroid_unreal}"
    );
}

/// The default Unity mapping binds exactly the channels the character's rig writes (so the
/// driver never sets eye, brow or cheek shapes the animator owns).
#[test]
fn unity_default_mappings_bind_only_the_channels_each_rig_drives() {
    let dir = scratch("bindings", "csharp_driven");
    let exe = mono_test_exe(&dir);
    let out = mono(&exe, &[Path::new("--characters")]);
    let mut checked = 0;
    for line in out.lines().filter_map(|l| l.strip_prefix("driven ")) {
        let mut parts = line.splitn(3, '|');
        let (name, rig_json, driven) = (
            parts.next().expect("name"),
            parts.next().expect("rig"),
            parts.next().unwrap_or(""),
        );
        let rig = match rig_json.strip_prefix('"').and_then(|r| r.strip_suffix('"')) {
            Some(preset) => lipsync::rig::Rig::preset(preset).expect("preset"),
            None => lipsync::rig::Rig::from_json(rig_json).expect("inline rig"),
        };
        let mut want: Vec<&str> = rig
            .channels()
            .iter()
            .enumerate()
            .filter(|(i, _)| rig.entries().iter().any(|e| e.channel == *i && e.weight > 0.0))
            .map(|(_, c)| c.as_str())
            .collect();
        let mut got: Vec<&str> = driven.split(';').filter(|s| !s.is_empty()).collect();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(
            got, want,
            "{name}: the C# mapping binds other channels than the rig drives"
        );
        if name == "ARKit" {
            assert!(!got.contains(&"eyeBlinkLeft") && !got.contains(&"browInnerUp"));
        }
        checked += 1;
    }
    assert_eq!(checked, 9, "one driven line per character:\n{out}");
}

#[test]
fn unity_monobehaviour_compiles_against_the_unityengine_stand_in() {
    let dir = scratch("bindings", "unity_stub");
    let stub = dir.join("UnityEngine.dll");
    mcs(
        &[root().join("tests/unity_stub/UnityEngine.cs")],
        "library",
        &stub,
        &[],
    );
    let mut sources = Vec::new();
    for entry in std::fs::read_dir(root().join(UNITY_RUNTIME)).expect("runtime dir") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "cs") {
            sources.push(path);
        }
    }
    sources.sort();
    assert!(
        sources.len() > ENGINE_FREE.len(),
        "the MonoBehaviour sources are missing"
    );
    let runtime_only = sources.clone();
    let sample = root().join("bindings/unity/Samples~/TalkingHead/TalkingHeadSample.cs");
    sources.push(sample);
    mcs(
        &sources,
        "library",
        &dir.join("Lipsync.Runtime.dll"),
        std::slice::from_ref(&stub),
    );

    // Once more with UniVRM 1.0 (its stand-in) and the Android branch compiled in, so the
    // Vrm10Instance expression path and the permission request are type-checked too.
    let vrm = dir.join("VRM10.dll");
    mcs(
        &[root().join("tests/unity_stub/UniVRM10.cs")],
        "library",
        &vrm,
        std::slice::from_ref(&stub),
    );
    require("mcs", "--version", "mono-mcs");
    let mut cmd = Command::new("mcs");
    cmd.args([
        "-unsafe",
        "-warnaserror",
        "-nologo",
        "-langversion:7.2",
        "-target:library",
        "-define:LIPSYNC_UNIVRM10",
        "-define:UNITY_ANDROID",
    ])
    .arg(format!("-out:{}", dir.join("Lipsync.Runtime.Vrm.dll").display()))
    .arg(format!("-r:{}", stub.display()))
    .arg(format!("-r:{}", vrm.display()))
    .args(&runtime_only);
    run(&mut cmd, "mcs -define:LIPSYNC_UNIVRM10 -define:UNITY_ANDROID");
}

// ---------------------------------------------------------------------------------------------
// Drift between the header and the bindings

/// Every function `include/lipsync.h` exports.
fn header_exports() -> Vec<String> {
    let header = std::fs::read_to_string(root().join("include/lipsync.h")).expect("header");
    header
        .lines()
        .filter(|l| !l.starts_with(' ') && !l.starts_with('#') && !l.starts_with("typedef"))
        .filter_map(|l| {
            // `lipsync_status lipsync_session_new(` -> the last word before the parenthesis.
            let before = &l[..l.find('(')?];
            let name = before.rsplit([' ', '*']).next()?;
            name.starts_with("lipsync_").then(|| name.to_owned())
        })
        .collect()
}

#[test]
fn csharp_pinvoke_declares_every_export_of_the_header() {
    let exports = header_exports();
    assert!(exports.len() >= 16, "parsed too few exports: {exports:?}");
    let pinvoke = std::fs::read_to_string(root().join(UNITY_RUNTIME).join("LipsyncNative.cs"))
        .expect("LipsyncNative.cs");
    let missing: Vec<&String> = exports
        .iter()
        .filter(|name| !pinvoke.contains(&format!(" {name}(")))
        .collect();
    assert!(missing.is_empty(), "LipsyncNative.cs lacks {missing:?}");
}

/// The names between `{` and `}` after `marker` (an enum body), in order.
fn enum_names(path: &str, marker: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join(path)).expect(path);
    let start = text
        .find(marker)
        .unwrap_or_else(|| panic!("{marker} not in {path}"));
    let body = &text[start..];
    let open = body.find('{').expect("{") + 1;
    let close = body.find('}').expect("}");
    body[open..close]
        .split(',')
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
        .collect()
}

#[test]
fn character_enums_list_the_tables_in_order() {
    let tables = std::fs::read_to_string(
        root().join("bindings/unreal/Lipsync/Source/Lipsync/Public/LipsyncCharacterTables.h"),
    )
    .expect("tables");
    let start = tables.find("kCharacters[] = {").expect("kCharacters");
    let table: Vec<String> = tables[start..]
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with("};"))
        .filter_map(|l| {
            l.trim()
                .strip_prefix("{\"")
                .and_then(|r| r.split('"').next())
                .map(str::to_owned)
        })
        .collect();
    let unreal = enum_names(
        "bindings/unreal/Lipsync/Source/Lipsync/Public/LipsyncTypes.h",
        "enum class ELipsyncCharacter",
    );
    let unity = enum_names(
        "bindings/unity/Runtime/LipsyncCharacters.cs",
        "public enum LipsyncCharacter",
    );
    assert_eq!(unreal, table, "ELipsyncCharacter differs from kCharacters");
    assert_eq!(unity, table, "C# LipsyncCharacter differs from kCharacters");
}

// ---------------------------------------------------------------------------------------------
// The Unity package's .meta files

/// The native plugin slots: path under the package, then (platform entry, CPU) pairs that must
/// be enabled; every other platform entry must be disabled.
const UNITY_PLUGIN_SLOTS: &[(&str, &[(&str, &str)])] = &[
    (
        "Plugins/x86_64/liblipsync.so",
        &[("Editor: Editor", "x86_64"), ("Standalone: Linux64", "x86_64")],
    ),
    (
        "Plugins/x86_64/lipsync.dll",
        &[("Editor: Editor", "x86_64"), ("Standalone: Win64", "x86_64")],
    ),
    (
        "Plugins/macOS/liblipsync.dylib",
        &[
            ("Editor: Editor", "AnyCPU"),
            ("Standalone: OSXUniversal", "AnyCPU"),
        ],
    ),
    (
        "Plugins/Android/arm64-v8a/liblipsync.so",
        &[("Android: Android", "ARM64")],
    ),
    (
        "Plugins/Android/armeabi-v7a/liblipsync.so",
        &[("Android: Android", "ARMv7")],
    ),
    ("Plugins/iOS/liblipsync.a", &[("iPhone: iOS", "ARM64")]),
];

/// The `platformData` entries of a PluginImporter .meta: (first, enabled, CPU, OS).
fn plugin_platforms(meta: &str) -> Vec<(String, bool, String, String)> {
    let mut out = Vec::new();
    let lines: Vec<&str> = meta.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        if lines[i] == "  - first:" && i + 1 < lines.len() {
            let first = lines[i + 1].trim().to_owned();
            let (mut enabled, mut cpu, mut os) = (false, String::new(), String::new());
            let mut j = i + 2;
            while j < lines.len() && lines[j] != "  - first:" && !lines[j].starts_with("  userData") {
                let l = lines[j].trim();
                if let Some(v) = l.strip_prefix("enabled: ") {
                    enabled = v == "1";
                } else if let Some(v) = l.strip_prefix("CPU: ") {
                    cpu = v.to_owned();
                } else if let Some(v) = l.strip_prefix("OS: ") {
                    os = v.to_owned();
                }
                j += 1;
            }
            out.push((first, enabled, cpu, os));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Every problem of the package's .meta files, as lines.
fn unity_meta_problems(package: &Path) -> Vec<String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("read_dir") {
            let path = entry.expect("entry").path();
            out.push(path.clone());
            if path.is_dir() {
                walk(&path, out);
            }
        }
    }
    let mut all = Vec::new();
    walk(package, &mut all);
    all.sort();
    let mut problems = Vec::new();
    let mut guids = std::collections::HashMap::new();
    let rel = |p: &Path| {
        p.strip_prefix(package)
            .expect("inside")
            .to_string_lossy()
            .replace('\\', "/")
    };
    for path in &all {
        let name = path.file_name().expect("name").to_string_lossy().into_owned();
        if name.ends_with(".meta") {
            let asset = path.with_file_name(name.trim_end_matches(".meta"));
            let asset_rel = rel(&asset);
            let slot = UNITY_PLUGIN_SLOTS.iter().find(|(p, _)| *p == asset_rel);
            if !asset.exists() && slot.is_none() {
                problems.push(format!("{}: no asset beside it", rel(path)));
            }
            let text = std::fs::read_to_string(path).unwrap_or_default();
            let mut lines = text.lines();
            if lines.next() != Some("fileFormatVersion: 2") {
                problems.push(format!("{}: does not start with fileFormatVersion: 2", rel(path)));
            }
            match lines.next().and_then(|l| l.strip_prefix("guid: ")) {
                Some(g)
                    if g.len() == 32
                        && g.bytes()
                            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b)) =>
                {
                    if let Some(other) = guids.insert(g.to_owned(), rel(path)) {
                        problems.push(format!("{}: guid {g} also in {other}", rel(path)));
                    }
                }
                _ => problems.push(format!("{}: second line is not a 32-hex-digit guid", rel(path))),
            }
            let folder = text.lines().any(|l| l == "folderAsset: yes");
            if asset.is_dir() != folder {
                problems.push(format!("{}: folderAsset does not match the asset", rel(path)));
            }
            if !text
                .lines()
                .any(|l| !l.starts_with(' ') && l.ends_with("Importer:"))
            {
                problems.push(format!("{}: names no importer", rel(path)));
            }
            if let Some((_, enabled)) = slot {
                if !text.contains("\nPluginImporter:\n") {
                    problems.push(format!("{}: a native plugin needs a PluginImporter", rel(path)));
                }
                let platforms = plugin_platforms(&text);
                for (first, on, cpu, _) in &platforms {
                    let want = enabled.iter().find(|(f, _)| f == first);
                    match want {
                        Some((_, want_cpu)) if !on || cpu != want_cpu => problems.push(format!(
                            "{}: {first} must be enabled with CPU {want_cpu} (enabled {on}, CPU {cpu})",
                            rel(path)
                        )),
                        None if *on => problems.push(format!("{}: {first} must be disabled", rel(path))),
                        _ => {}
                    }
                }
                for (f, _) in enabled.iter() {
                    if !platforms.iter().any(|(first, ..)| first == f) {
                        problems.push(format!("{}: no {f} entry", rel(path)));
                    }
                }
                let editor_os = platforms
                    .iter()
                    .find(|(f, ..)| f == "Editor: Editor")
                    .map(|p| p.3.clone());
                let want_os = match asset_rel.as_str() {
                    "Plugins/x86_64/liblipsync.so" => Some("Linux"),
                    "Plugins/x86_64/lipsync.dll" => Some("Windows"),
                    "Plugins/macOS/liblipsync.dylib" => Some("OSX"),
                    _ => None,
                };
                if let Some(os) = want_os {
                    if editor_os.as_deref() != Some(os) {
                        problems.push(format!("{}: the editor entry must set OS {os}", rel(path)));
                    }
                }
                if asset_rel.ends_with(".a") && !text.contains("Exclude iOS: 0") {
                    problems.push(format!(
                        "{}: the static library must be included on iOS",
                        rel(path)
                    ));
                }
            }
        } else if !(path.is_dir() && name.ends_with('~')) {
            // Unity skips folders ending in '~' (Samples~) but their files are imported into a
            // project with the sample, so they carry .meta files too.
            let meta = path.with_file_name(format!("{name}.meta"));
            if !meta.is_file() {
                problems.push(format!("{}: no .meta", rel(path)));
            }
        }
    }
    for (slot, _) in UNITY_PLUGIN_SLOTS {
        if !package.join(format!("{slot}.meta")).is_file() {
            problems.push(format!("{slot}.meta: missing"));
        }
    }
    problems
}

#[test]
fn every_unity_package_file_has_a_well_formed_meta_and_plugins_set_their_platforms() {
    let package = root().join("bindings/unity");
    let problems = unity_meta_problems(&package);
    assert!(
        problems.is_empty(),
        "Unity package .meta problems:\n{}",
        problems.join("\n")
    );

    // The check fails on what it names: a file without a .meta, a broken guid, a plugin
    // enabled for the wrong CPU.
    let copy = scratch("bindings", "unity_meta_mutants");
    let _ = std::fs::remove_dir_all(&copy);
    copy_tree(&package, &copy);
    std::fs::write(copy.join("Runtime/Unmetad.cs"), "// no meta\n").expect("write");
    let arm = copy.join("Plugins/Android/arm64-v8a/liblipsync.so.meta");
    let text = std::fs::read_to_string(&arm).expect("meta");
    std::fs::write(&arm, text.replace("CPU: ARM64", "CPU: ARMv7")).expect("write");
    let pkg = copy.join("package.json.meta");
    let text = std::fs::read_to_string(&pkg).expect("meta");
    let guid_line = text.lines().nth(1).expect("guid line").to_owned();
    std::fs::write(&pkg, text.replace(&guid_line, "guid: not-a-guid")).expect("write");
    let problems = unity_meta_problems(&copy).join("\n");
    for expected in [
        "Runtime/Unmetad.cs: no .meta",
        "arm64-v8a/liblipsync.so.meta: Android: Android must be enabled with CPU ARM64",
        "package.json.meta: second line is not a 32-hex-digit guid",
    ] {
        assert!(
            problems.contains(expected),
            "the check missed {expected:?}:\n{problems}"
        );
    }
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read_dir") {
        let path = entry.expect("entry").path();
        let dest = to.join(path.file_name().expect("name"));
        if path.is_dir() {
            copy_tree(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).expect("copy");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Linking the shared and static libraries from an engine

#[test]
fn the_shared_library_has_a_soname() {
    require("readelf", "--version", "binutils");
    let out = run(
        Command::new("readelf")
            .arg("-d")
            .arg(lib_dir().join("liblipsync.so")),
        "readelf -d liblipsync.so",
    );
    assert!(
        out.lines()
            .any(|l| l.contains("(SONAME)") && l.contains("[liblipsync.so]")),
        "no SONAME liblipsync.so (build.rs sets it):\n{out}"
    );
}

/// The Unreal ThirdParty module links the static library on Linux with every library rustc
/// lists for it (the same list this file links the C++ tests with).
#[test]
fn unreal_links_the_linux_static_library_with_rustcs_native_libs() {
    let build = std::fs::read_to_string(
        root().join("bindings/unreal/Lipsync/Source/ThirdParty/LipsyncLibrary/LipsyncLibrary.Build.cs"),
    )
    .expect("Build.cs");
    let linux = &build[build.find("UnrealTargetPlatform.Linux").expect("Linux branch")..];
    let static_part = &linux[linux.find("else").expect("static branch")..];
    let line = static_part
        .lines()
        .find(|l| l.contains("PublicSystemLibraries"))
        .expect("PublicSystemLibraries");
    let listed: Vec<&str> = line.split('"').skip(1).step_by(2).collect();
    let want: Vec<&str> = NATIVE_STATIC_LIBS
        .iter()
        .map(|l| l.trim_start_matches("-l"))
        .collect();
    assert_eq!(listed, want, "LipsyncLibrary.Build.cs Linux static libraries");
}

/// Each Unreal source includes the header of what it uses, so it compiles without the shared
/// PCH (`-NoPCH -NoUnity`); the list covers the engine types the plugin touches.
#[test]
fn unreal_sources_include_what_they_use() {
    const USES: &[(&str, &str)] = &[
        ("FPlatformProcess::", "HAL/PlatformProcess.h"),
        ("FPlatformTime::", "HAL/PlatformTime.h"),
        ("FPaths::", "Misc/Paths.h"),
        ("IPluginManager::", "Interfaces/IPluginManager.h"),
        ("UAudioComponent*", "Components/AudioComponent.h"),
        ("USkeletalMeshComponent*", "Components/SkeletalMeshComponent.h"),
        ("FAudioDevice", "AudioDevice.h"),
        ("ISourceBufferListener", "Audio.h"),
        ("ISubmixBufferListener", "ISubmixBufferListener.h"),
        ("lipsync::TapPlayer", "lipsync_playback.hpp"),
        ("IMPLEMENT_MODULE", "Modules/ModuleManager.h"),
    ];
    let dir = root().join("bindings/unreal/Lipsync/Source/Lipsync");
    let mut problems = Vec::new();
    for sub in ["Private", "Public"] {
        for entry in std::fs::read_dir(dir.join(sub)).expect("dir") {
            let path = entry.expect("entry").path();
            let text = std::fs::read_to_string(&path).expect("source");
            // Each line with its #if nesting depth.
            let mut depth = 0usize;
            let lines: Vec<(usize, &str)> = text
                .lines()
                .map(|l| {
                    let t = l.trim_start();
                    if t.starts_with("#endif") {
                        depth = depth.saturating_sub(1);
                    }
                    let at = depth;
                    if t.starts_with("#if") {
                        depth += 1;
                    }
                    (at, l)
                })
                .collect();
            // What this file includes unconditionally, plus what its own header (X.cpp -> X.h) does.
            let mut unconditional: Vec<String> = lines
                .iter()
                .filter(|(d, l)| *d == 0 && l.contains("#include"))
                .map(|(_, l)| l.trim().to_owned())
                .collect();
            let conditional: Vec<String> = lines
                .iter()
                .filter(|(d, l)| *d > 0 && l.contains("#include"))
                .map(|(_, l)| l.trim().to_owned())
                .collect();
            if path.extension().is_some_and(|e| e == "cpp") {
                let header = dir
                    .join("Public")
                    .join(path.with_extension("h").file_name().expect("name"));
                let own = std::fs::read_to_string(header).unwrap_or_default();
                unconditional.extend(
                    own.lines()
                        .filter(|l| l.contains("#include"))
                        .map(|l| l.trim().to_owned()),
                );
            }
            for (token, header) in USES {
                let include = format!("#include \"{header}\"");
                let uses: Vec<usize> = lines
                    .iter()
                    .filter(|(_, l)| {
                        !l.trim_start().starts_with("//") && !l.contains("#include") && l.contains(token)
                    })
                    .map(|(d, _)| *d)
                    .collect();
                let name = token
                    .trim_end_matches(['*', ':'])
                    .rsplit("::")
                    .next()
                    .unwrap_or(token);
                if uses.is_empty() || text.contains(&format!("class {name};")) {
                    continue;
                }
                let ok = unconditional.iter().any(|l| l.starts_with(&include))
                    || (uses.iter().all(|&d| d > 0) && conditional.iter().any(|l| l.starts_with(&include)));
                if !ok {
                    problems.push(format!(
                        "{}: uses {token} without #include \"{header}\"",
                        path.display()
                    ));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Writes the `*.generated.h` files the plugin's headers include, as UnrealHeaderTool would for
/// the stub: `GENERATED_BODY()` on line N of `X.h` expands to `X_h_N_GENERATED_BODY`, defined
/// here as `using Super = <first base>;` (tests/unreal_stub/UObject/ObjectMacros.h).
fn write_generated_headers(public: &Path, out: &Path) {
    std::fs::create_dir_all(out).expect("generated dir");
    for entry in std::fs::read_dir(public).expect("Public") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("header");
        let stem = path.file_stem().expect("stem").to_string_lossy().into_owned();
        if !text.contains(&format!("#include \"{stem}.generated.h\"")) {
            continue;
        }
        let file_id = format!("{stem}_h");
        let mut generated = format!(
            "#pragma once\n#include \"UObject/ObjectMacros.h\"\n#undef CURRENT_FILE_ID\n#define CURRENT_FILE_ID {file_id}\n"
        );
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            if !line.contains("GENERATED_BODY()") {
                continue;
            }
            let base = lines[..i]
                .iter()
                .rev()
                .find_map(|l| {
                    let l = l.trim();
                    let after = l.strip_prefix("class ")?.split_once(": public ")?.1;
                    after.split([',', ' ']).next().map(str::to_owned)
                })
                .unwrap_or_else(|| panic!("{}: GENERATED_BODY without a class", path.display()));
            generated.push_str(&format!(
                "#define {file_id}_{}_GENERATED_BODY public: using Super = {base}; private:\n",
                i + 1
            ));
        }
        std::fs::write(out.join(format!("{stem}.generated.h")), generated).expect("write");
    }
}

/// Every source of the Unreal module compiles on its own (no PCH, nothing forced in) against
/// `tests/unreal_stub/`, a stand-in for the engine headers it includes: a missing include, a
/// misspelt member or a wrong signature (against the stub's engine signatures) fails. The
/// platform branches compile too: Windows with `LIPSYNC_DYNAMIC` (the DLL search) and Android
/// (the permission request). `tests/unreal_stub/README.md` says what this does not prove.
#[test]
fn unreal_plugin_sources_compile_against_the_engine_stub_without_pch() {
    require("g++", "--version", "g++");
    let module = root().join("bindings/unreal/Lipsync/Source/Lipsync");
    let dir = scratch("bindings", "unreal_stub");
    let generated = dir.join("generated");
    write_generated_headers(&module.join("Public"), &generated);
    let mut sources: Vec<PathBuf> = std::fs::read_dir(module.join("Private"))
        .expect("Private")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "cpp"))
        .collect();
    sources.sort();
    assert!(sources.len() >= 5, "the plugin's sources: {sources:?}");
    let variants: &[(&str, &[&str])] = &[
        ("default", &[]),
        (
            "windows-dynamic",
            &["-DPLATFORM_WINDOWS=1", "-DLIPSYNC_DYNAMIC=1"],
        ),
        ("android", &["-DPLATFORM_ANDROID=1"]),
    ];
    for source in &sources {
        for (variant, defines) in variants {
            let mut cmd = Command::new("g++");
            // Unreal's defaults: no exceptions (the module sets bEnableExceptions = false), no RTTI.
            cmd.args([
                "-std=c++17",
                "-fsyntax-only",
                "-fno-exceptions",
                "-fno-rtti",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-Wno-unused-parameter",
            ])
            .arg("-DLIPSYNC_API=")
            .args(*defines)
            .arg("-I")
            .arg(module.join("Public"))
            .arg("-I")
            .arg(&generated)
            .arg("-I")
            .arg(root().join("tests/unreal_stub"))
            .arg("-I")
            .arg(root().join("include"))
            .arg(source);
            run(
                &mut cmd,
                &format!("g++ -fsyntax-only {} ({variant})", source.display()),
            );
        }
    }

    // The check catches a missing include: LipsyncModule.cpp without HAL/PlatformProcess.h.
    let module_cpp = std::fs::read_to_string(module.join("Private/LipsyncModule.cpp")).expect("module");
    let mutant = dir.join("LipsyncModuleMutant.cpp");
    std::fs::write(
        &mutant,
        module_cpp.replace("#include \"HAL/PlatformProcess.h\"\n", ""),
    )
    .expect("mutant");
    let out = Command::new("g++")
        .args(["-std=c++17", "-fsyntax-only", "-fno-exceptions", "-DLIPSYNC_API="])
        .arg("-I")
        .arg(module.join("Public"))
        .arg("-I")
        .arg(&generated)
        .arg("-I")
        .arg(root().join("tests/unreal_stub"))
        .arg(&mutant)
        .output()
        .expect("g++");
    assert!(
        !out.status.success() && String::from_utf8_lossy(&out.stderr).contains("FPlatformProcess"),
        "a source missing HAL/PlatformProcess.h must not compile against the stub"
    );
}

/// The microphone components' choice (`LipsyncSession.TryRecogniser`): a recogniser session
/// when the library has the `pocketsphinx` feature and the model is found, else null with the
/// reason, the cue for the classifier; and the calibration to a player's voice as the Unity
/// driver runs it (a take recorded through `LipsyncMicReader`, measured, reaching the session;
/// too little speech and a damaged start refused with the reason) (`tests/csharp/DecodedTest.cs`).
#[test]
fn csharp_try_recogniser_gives_a_session_or_the_reason_to_fall_back() {
    let dir = scratch("bindings", "csharp_decoded");
    // 4.8 s of speech: a calibration needs 3 s of it (`MIN_CALIBRATION_SPEECH_S`).
    let clip = lipsync_testkit::clips::load(&lipsync_testkit::clips::speech_dir(), "male_slow");
    assert_eq!(clip.rate, 16_000);
    let bytes: Vec<u8> = clip.samples.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(dir.join("voice.f32"), bytes).expect("voice");
    let mut sources = runtime_sources(ENGINE_FREE);
    sources.push(root().join("tests/csharp/DecodedTest.cs"));
    let exe = dir.join("DecodedTest.exe");
    mcs(&sources, "exe", &exe, &[]);
    std::fs::copy(lib_dir().join("liblipsync.so"), dir.join("liblipsync.so")).expect("copy liblipsync.so");
    let mode = if cfg!(feature = "pocketsphinx") {
        "with"
    } else {
        "without"
    };
    let out = mono(&exe, &[Path::new(mode), &dir]);
    assert_ok(&out, &format!("DecodedTest.exe {mode}"));
    assert!(out.contains("voice calibration: "), "{out}");
}
