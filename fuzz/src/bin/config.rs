//! `cargo afl build --release && cargo afl fuzz -i seeds/config -o out/config target/release/config`
fn main() {
    afl::fuzz!(|data: &[u8]| lipsync_fuzz::config(data));
}
