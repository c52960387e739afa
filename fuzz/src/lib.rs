//! Shared bodies of the fuzz targets, so that `tests/bad_input_files.rs` and the targets run the
//! same code on a crash input.

use lipsync::formats::{parse_phoneme_bytes, ParseOptions, PhonemeFormat};

/// Every phoneme-file reader on `data`: auto-detection and each format forced. The first byte
/// picks the TextGrid tier option so that the tier lookup is fuzzed too.
pub fn phonemes(data: &[u8]) {
    let (tier, body) = match data.split_first() {
        Some((&b, rest)) if b < 8 => (Some(b.to_string()), rest),
        Some((&b, rest)) if b < 16 => (Some("phones".to_string()), rest),
        _ => (None, data),
    };
    let options = ParseOptions {
        tier,
        ..ParseOptions::default()
    };
    for f in [
        PhonemeFormat::Auto,
        PhonemeFormat::TextGrid,
        PhonemeFormat::PocketSphinx,
        PhonemeFormat::Polly,
        PhonemeFormat::Tsv,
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
