//! `cargo afl build --release && cargo afl fuzz -i seeds/phonemes -o out/phoneme_files target/release/phoneme_files`
fn main() {
    afl::fuzz!(|data: &[u8]| lipsync_fuzz::phoneme_files(data));
}
