//! Shared bodies of the fuzz targets, so that `tests/bad_input_files.rs` and the targets run the
//! same code on a crash input.

use lipsync::formats::{parse_phoneme_bytes, ParseOptions, PhonemeFormat, SharedPronouncer};
use lipsync::phoneme::UnknownPolicy;

/// One rules-only pronouncer for the whole fuzzing process.
fn rules_pronouncer() -> SharedPronouncer {
    static SHARED: std::sync::OnceLock<SharedPronouncer> = std::sync::OnceLock::new();
    SHARED
        .get_or_init(|| SharedPronouncer::new(lipsync::g2p::Pronouncer::rules_only()))
        .clone()
}

/// Every phoneme-file reader on `data`: auto-detection and each format forced. The first byte
/// picks the TextGrid tier option so that the tier lookup is fuzzed too. The word and character
/// formats get the rules-only pronouncer (no dictionary file), so a crash input reproduces on
/// any machine.
pub fn phonemes(data: &[u8]) {
    let (tier, body) = match data.split_first() {
        Some((&b, rest)) if b < 8 => (Some(b.to_string()), rest),
        Some((&b, rest)) if b < 16 => (Some("phones".to_string()), rest),
        _ => (None, data),
    };
    let options = ParseOptions {
        tier,
        pronouncer: Some(rules_pronouncer()),
        unpronounced: if data.len().is_multiple_of(2) {
            UnknownPolicy::Error
        } else {
            UnknownPolicy::Rest
        },
        ..ParseOptions::default()
    };
    for f in [
        PhonemeFormat::Auto,
        PhonemeFormat::TextGrid,
        PhonemeFormat::PocketSphinx,
        PhonemeFormat::Polly,
        PhonemeFormat::Tsv,
        PhonemeFormat::Azure,
        PhonemeFormat::ElevenLabs,
        PhonemeFormat::Words,
    ] {
        if let Ok(track) = parse_phoneme_bytes(body, f, &options) {
            for i in &track.items {
                assert!(i.end_s >= i.start_s, "{f:?}: {i:?}");
            }
        }
    }
}

/// `SessionConfig::from_json` and `Session::from_json` (sessions with huge rings or histories
/// are skipped: they are valid, just slow to allocate).
pub fn config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(c) = lipsync::stream::SessionConfig::from_json(text) {
        if c.ring_s <= 2.0 && c.history_s <= 30.0 && c.max_phonemes <= 4096 {
            if let Ok((mut s, mut audio)) = lipsync::stream::Session::new(&c) {
                audio.push_audio(&[0.1; 512]);
                let mut out = vec![0.0; s.channel_count()];
                s.sample(0.01, &mut out).expect("sample");
                assert!(
                    out.iter().all(|w| w.is_finite() && (0.0..=1.0).contains(w)),
                    "{out:?}"
                );
            }
        }
    }
}

/// `Rig::from_json`; a rig that loads must round-trip through `to_json`.
pub fn rig(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(rig) = lipsync::rig::Rig::from_json(text) {
        let again = lipsync::rig::Rig::from_json(&rig.to_json()).expect("to_json round-trips");
        assert_eq!(rig.channels(), again.channels());
    }
}

/// The CLI's phoneme-file path after the read: the bytes as a file with each extension the
/// CLI meets (`.TextGrid`, `.json`, `.marks`, `.tsv`), auto-detected, so the extension-guided
/// detection and its JSON probe are fuzzed too.
pub fn phoneme_files(data: &[u8]) {
    for name in ["x.TextGrid", "x.json", "x.marks", "x.tsv"] {
        let path = std::path::Path::new(name);
        match lipsync::formats::parse_phoneme_file_bytes(
            data.to_vec(),
            path,
            PhonemeFormat::Auto,
            &ParseOptions::default(),
        ) {
            Ok(track) => {
                for i in &track.items {
                    assert!(i.end_s >= i.start_s, "{name}: {i:?}");
                }
            }
            Err(e) => assert_eq!(e.path(), Some(path), "{e}"),
        }
    }
}

/// The streaming WAV reader the CLI uses (`lipsync analyze`, `lipsync bake`): any bytes give
/// samples or an error, never a panic; mono and interleaved reads agree on the frame count;
/// every sample is finite.
pub fn wav(data: &[u8]) {
    use lipsync::formats::WavStream;
    let Ok(mut interleaved) = WavStream::from_reader(std::io::Cursor::new(data), None) else {
        return;
    };
    let channels = usize::from(interleaved.channels());
    let mut buf = vec![0.0f32; channels * 64];
    let mut samples = 0usize;
    while let Ok(n) = interleaved.read(&mut buf) {
        if n == 0 {
            break;
        }
        assert_eq!(n % channels, 0, "whole frames");
        for x in &buf[..n] {
            assert!(x.is_finite(), "{x}");
        }
        samples += n;
    }
    let Ok(mut mono) = WavStream::from_reader(std::io::Cursor::new(data), None) else {
        panic!("opened once, must open again");
    };
    let mut out = [0.0f32; 50];
    let mut frames = 0usize;
    while let Ok(n) = mono.read_mono(&mut out) {
        if n == 0 {
            break;
        }
        frames += n;
    }
    assert_eq!(
        frames,
        samples / channels,
        "mono frames = interleaved samples / channels"
    );
}

#[cfg(test)]
mod tests {
    /// Every target's body on its seeds (`cargo test --lib` here): the seeds are valid inputs
    /// the bodies accept, so a broken body shows before a fuzzing run.
    #[test]
    fn bodies_run_on_their_seeds() {
        let seeds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("seeds");
        type Body = fn(&[u8]);
        let targets: [(&str, Body); 5] = [
            ("phonemes", super::phonemes),
            ("phonemes", super::phoneme_files),
            ("wav", super::wav),
            ("config", super::config),
            ("rig", super::rig),
        ];
        for (dir, body) in targets {
            let mut n = 0;
            for entry in std::fs::read_dir(seeds.join(dir)).expect("seed dir") {
                let bytes = std::fs::read(entry.expect("entry").path()).expect("seed");
                body(&bytes);
                n += 1;
            }
            assert!(n > 0, "{dir}: no seeds");
        }
        // The timing-service seeds parse in their own format, so those arms of `phonemes` reach
        // the word and character readers rather than failing at the first byte.
        for (seed, format) in [
            ("hello_world.azure.json", super::PhonemeFormat::Azure),
            ("halt.elevenlabs.json", super::PhonemeFormat::ElevenLabs),
            ("halt.openai.words.json", super::PhonemeFormat::Words),
        ] {
            let bytes = std::fs::read(seeds.join("phonemes").join(seed)).expect("seed");
            let options = super::ParseOptions {
                pronouncer: Some(super::rules_pronouncer()),
                ..super::ParseOptions::default()
            };
            let track = super::parse_phoneme_bytes(&bytes, format, &options).expect(seed);
            assert!(!track.items.is_empty(), "{seed}: no phonemes");
        }
        // The WAV seeds open and hold samples.
        for entry in std::fs::read_dir(seeds.join("wav")).expect("wav seeds") {
            let bytes = std::fs::read(entry.expect("entry").path()).expect("seed");
            let mut s = lipsync::formats::WavStream::from_reader(std::io::Cursor::new(bytes), None)
                .expect("a valid seed");
            let mut buf = [0.0f32; 256];
            assert!(s.read(&mut buf).expect("samples") > 0);
        }
    }
}
