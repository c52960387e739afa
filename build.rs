//! Gives the shared library a SONAME on ELF targets (`readelf -d liblipsync.so` shows
//! `SONAME liblipsync.so`), so a game linked against it records the name, not the build
//! machine's path, and finds the copy staged beside its binary (Unreal's
//! `RuntimeDependencies`, Unity's `Plugins/`). Only the cdylib gets the flag.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if matches!(
        os.as_str(),
        "linux" | "android" | "freebsd" | "netbsd" | "openbsd"
    ) {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,liblipsync.so");
    }
}
