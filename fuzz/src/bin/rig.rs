//! `cargo afl build --release && cargo afl fuzz -i seeds/rig -o out/rig target/release/rig`
fn main() {
    afl::fuzz!(|data: &[u8]| lipsync_fuzz::rig(data));
}
