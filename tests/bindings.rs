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

use lipsync_testkit::harness::{lib_dir, require, root, run, scratch, stream_data};

/// The libraries rustc reports for the staticlib on Linux (as in `tests/c_abi.rs`).
const NATIVE_STATIC_LIBS: &[&str] = &["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl", "-lc"];

fn gxx(sources: &[&str], extra: &[&str], exe: &Path) {
    require("g++", "--version", "g++");
    let mut cmd = Command::new("g++");
    cmd.args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
        .arg("-I")
        .arg(root().join("include"))
        .arg("-I")
        .arg(root().join("bindings/unreal/Lipsync/Source/Lipsync/Public"))
        .args(extra);
    for s in sources {
        cmd.arg(root().join(s));
    }
    cmd.arg(lib_dir().join("liblipsync.a"))
        .args(NATIVE_STATIC_LIBS)
        .arg("-o")
        .arg(exe);
    run(&mut cmd, &format!("g++ {}", sources.join(" ")));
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
    let mut cmd = Command::new("g++");
    cmd.args([
        "-std=c++17",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-fno-exceptions",
        "-fno-rtti",
    ])
    .arg("-I")
    .arg(root().join("include"))
    .arg("-I")
    .arg(root().join("bindings/unreal/Lipsync/Source/Lipsync/Public"))
    .arg(&source)
    .arg(lib_dir().join("liblipsync.a"))
    .args(NATIVE_STATIC_LIBS)
    .arg("-o")
    .arg(&exe);
    run(&mut cmd, "g++ -fno-exceptions lipsync.hpp");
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
    assert_eq!(cpp_characters().len(), 8, "one line per character");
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
    let sample = root().join("bindings/unity/Samples~/TalkingHead/TalkingHeadSample.cs");
    sources.push(sample);
    mcs(&sources, "library", &dir.join("Lipsync.Runtime.dll"), &[stub]);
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
