//! `cargo afl build --release && cargo afl fuzz -i seeds/wav -o out/wav target/release/wav`
fn main() {
    afl::fuzz!(|data: &[u8]| lipsync_fuzz::wav(data));
}
