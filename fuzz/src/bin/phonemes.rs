//! `cargo afl build --release && cargo afl fuzz -i seeds/phonemes -o out/phonemes target/release/phonemes`
fn main() {
    afl::fuzz!(|data: &[u8]| lipsync_fuzz::phonemes(data));
}
