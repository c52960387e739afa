//! Shared by the cross-language and CLI tests (`tests/c_abi.rs`, `tests/c_decoded.rs`,
//! `tests/bindings.rs`, `tools/tests/`): the repository root, where the built library is, tool
//! checks, the C compile and link, scratch dirs, command runs, and the clip-and-bake fixture
//! they compare with.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::Label;
use lipsync::phoneme::Alphabet;
use lipsync::rig::Rig;

/// The repository (workspace) root: `tests/data`, `include`, `bindings` are under it.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("testkit/ sits in the workspace root")
}

/// Where cargo put `liblipsync.{a,so}` for this test run: next to the test binary (cargo builds
/// the library with every crate type listed in Cargo.toml as the test's dependency).
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe.parent().expect("deps dir").to_path_buf();
    for lib in ["liblipsync.a", "liblipsync.so"] {
        assert!(
            dir.join(lib).is_file(),
            "{lib} not found in {} (Cargo.toml's crate-type must keep staticlib and cdylib)",
            dir.display()
        );
    }
    dir
}

/// The libraries rustc reports for the staticlib on Linux (`cargo rustc --release --lib
/// --crate-type staticlib -- --print native-static-libs`): what a program linking
/// `liblipsync.a` adds after it.
pub const NATIVE_STATIC_LIBS: &[&str] = &["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl", "-lc"];

/// The system PocketSphinx (Debian `libpocketsphinx-dev`), which a program linking the static
/// library adds when the runtime was built with its `pocketsphinx` feature.
pub const POCKETSPHINX_LIBS: &[&str] = &["-lpocketsphinx", "-lsphinxbase"];

/// What a C or C++ program linking the static library adds for the runtime's optional parts
/// (beyond [`NATIVE_STATIC_LIBS`]): pass `cfg!(feature = "pocketsphinx")` from a test of the
/// runtime, whose features the testkit cannot see.
pub fn runtime_libs(pocketsphinx: bool) -> &'static [&'static str] {
    if pocketsphinx {
        POCKETSPHINX_LIBS
    } else {
        &[]
    }
}

/// How [`compile_c`] builds and links a C test program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CBuild {
    /// `-Werror` against the static library.
    Plain,
    /// The same under ASan + UBSan, against the shared library (found through an rpath to
    /// [`lib_dir`]; run it with `LD_LIBRARY_PATH` set to that too, since cargo's own
    /// `LD_LIBRARY_PATH` may list an older uplifted copy that outranks the rpath).
    Sanitized,
}

/// Compiles the C99 program `source` (relative to [`root`]) with `-Wall -Wextra -Werror`
/// against `include/` and this run's library, linked as `build` says, then `extra_libs` (for
/// example the system PocketSphinx). The executable is `dir/plain` or `dir/sanitized`.
pub fn compile_c(source: &str, dir: &Path, build: CBuild, extra_libs: &[&str]) -> PathBuf {
    require("cc", "--version", "gcc");
    let libs = lib_dir();
    let exe = dir.join(match build {
        CBuild::Plain => "plain",
        CBuild::Sanitized => "sanitized",
    });
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
        .arg("-I")
        .arg(root().join("include"))
        .arg(root().join(source));
    match build {
        CBuild::Plain => {
            cmd.arg(libs.join("liblipsync.a")).args(NATIVE_STATIC_LIBS);
        }
        CBuild::Sanitized => {
            cmd.args([
                "-fsanitize=address,undefined",
                "-fno-omit-frame-pointer",
                "-fno-sanitize-recover=all",
            ])
            .arg("-L")
            .arg(&libs)
            .arg(format!("-Wl,-rpath,{}", libs.display()))
            .args(["-llipsync", "-lpthread", "-ldl", "-lm"]);
        }
    }
    cmd.args(extra_libs).arg("-o").arg(&exe);
    run(&mut cmd, &format!("cc {source}"));
    exe
}

/// Compiles the C++17 program `sources` (relative to [`root`], or absolute) with `-Wall -Wextra
/// -Werror` and `flags` against `include/` (with the Unreal plugin's public headers on the
/// include path too) and this run's static library, then `libs`, into `exe`.
pub fn compile_cpp(sources: &[&Path], flags: &[&str], libs: &[&str], exe: &Path) {
    require("g++", "--version", "g++");
    let mut cmd = Command::new("g++");
    cmd.args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
        .args(flags)
        .arg("-I")
        .arg(root().join("include"))
        .arg("-I")
        .arg(root().join("bindings/unreal/Lipsync/Source/Lipsync/Public"));
    for s in sources {
        cmd.arg(root().join(s));
    }
    cmd.arg(lib_dir().join("liblipsync.a"))
        .args(NATIVE_STATIC_LIBS)
        .args(libs)
        .arg("-o")
        .arg(exe);
    let names: Vec<String> = sources.iter().map(|s| s.display().to_string()).collect();
    run(&mut cmd, &format!("g++ {}", names.join(" ")));
}

/// Fails (never skips) when a tool is missing, naming the Debian package that provides it.
pub fn require(tool: &str, version_arg: &str, package: &str) {
    let found = Command::new(tool)
        .arg(version_arg)
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "`{tool}` is not installed; install the Debian package `{package}` (apt-get install {package})"
    );
}

/// Cargo's temp dir for tests, `target/tmp` (what `CARGO_TARGET_TMPDIR` gives an integration
/// test), found from the running test binary (`target/<profile>/deps/…`).
pub fn target_tmpdir() -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let profile_dir = exe
        .ancestors()
        .find(|d| d.file_name().is_some_and(|n| n == "deps" || n == "examples"))
        .and_then(Path::parent)
        .expect("the test binary runs from target/<profile>/deps");
    profile_dir.parent().expect("target dir").join("tmp")
}

/// A fresh, empty scratch directory for `suite`/`name` under cargo's test temp dir.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = target_tmpdir().join(suite).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Prints a finished command's output and asserts it succeeded; returns its stdout.
pub fn check(out: Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    println!("{what}: {}\n{stdout}{stderr}", out.status);
    assert!(
        out.status.success(),
        "{what} failed ({})\n{stdout}\n{stderr}",
        out.status
    );
    stdout
}

/// Runs `cmd` and [`check`]s it.
pub fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    check(out, what)
}

/// The phoneme symbol of a label, `_` for a pause.
pub fn symbol(label: &Label) -> String {
    match label {
        Label::Phoneme { symbol, .. } => symbol.clone(),
        _ => "_".into(),
    }
}

/// Writes the clip (`audio.f32`), its phonemes (`phonemes.tsv`), the session config
/// (`config.json`) and the Rust bake at 60 fps for the ARKit rig (`reference.csv`) into `dir`.
pub fn stream_data(dir: &Path) {
    stream_data_of(dir, "male_normal");
}

/// [`stream_data`] for the clip `tests/data/speech/{clip}.wav` with its `.tsv`.
pub fn stream_data_of(dir: &Path, clip: &str) {
    let (samples, rate, track) = crate::clips::speech_clip(clip);
    let options = {
        let mut c = BakeOptions::default();
        c.alphabet = Some(Alphabet::Ipa);
        c
    };
    let rig = Rig::preset("arkit").expect("rig");
    let baked = bake(&samples, rate, &track, &rig, &options).expect("bake");

    let config = format!(
        "{{\"sample_rate\": {}, \"alphabet\": \"ipa\", \"rig\": \"arkit\", \"ring_s\": 4.0}}",
        rate
    );
    std::fs::write(dir.join("config.json"), config).expect("config");
    let bytes: Vec<u8> = samples.iter().flat_map(|s| s.to_ne_bytes()).collect();
    std::fs::write(dir.join("audio.f32"), bytes).expect("audio");
    let tsv: String = track
        .items
        .iter()
        .map(|i| format!("{:.6}\t{:.6}\t{}\n", i.start_s, i.end_s, symbol(&i.label)))
        .collect();
    std::fs::write(dir.join("phonemes.tsv"), tsv).expect("phonemes");
    let mut csv = baked.channels.join(",");
    csv.push('\n');
    for row in &baked.frames {
        let line: Vec<String> = row.iter().map(|w| w.to_string()).collect();
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    std::fs::write(dir.join("reference.csv"), csv).expect("reference");
}
