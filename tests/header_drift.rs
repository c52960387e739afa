//! `include/lipsync.h` is generated from `src/ffi` by cbindgen with `cbindgen.toml`; this test
//! regenerates it and fails when the checked-in header differs. Rewrite it with
//! `LIPSYNC_BLESS_HEADER=1 cargo test --test header_drift`.
//!
//! The version macros are written here from Cargo's version (not hand-synced), through
//! cbindgen's `after_includes`.

use std::path::Path;

fn generate() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    config.after_includes = Some(format!(
        "\n/* The version this header was generated for; lipsync_version() gives the library's. */\n\
         #define LIPSYNC_VERSION \"{}\"\n\
         #define LIPSYNC_VERSION_MAJOR {}\n\
         #define LIPSYNC_VERSION_MINOR {}\n\
         #define LIPSYNC_VERSION_PATCH {}",
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION_MAJOR"),
        env!("CARGO_PKG_VERSION_MINOR"),
        env!("CARGO_PKG_VERSION_PATCH"),
    ));
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/ffi/mod.rs"))
        .generate()
        .expect("cbindgen failed on src/ffi")
        .write(&mut out);
    String::from_utf8(out).expect("cbindgen wrote UTF-8")
}

#[test]
fn header_matches_src_ffi() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/lipsync.h");
    let fresh = generate();
    if std::env::var_os("LIPSYNC_BLESS_HEADER").is_some_and(|v| v == "1") {
        std::fs::write(&path, &fresh).expect("write include/lipsync.h");
        return;
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    if checked_in != fresh {
        let first = checked_in
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| checked_in.lines().count().min(fresh.lines().count()));
        panic!(
            "include/lipsync.h is out of date with src/ffi (first difference at line {}: \
             checked in {:?}, generated {:?}).\nRegenerate it with \
             `LIPSYNC_BLESS_HEADER=1 cargo test --test header_drift` and commit it.",
            first + 1,
            checked_in.lines().nth(first).unwrap_or("<end of file>"),
            fresh.lines().nth(first).unwrap_or("<end of file>"),
        );
    }
}
