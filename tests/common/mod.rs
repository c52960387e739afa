//! Shared by the cross-language tests (`tests/c_abi.rs`, `tests/bindings.rs`): the clip, its
//! phonemes, a session config and the Rust bake they are compared with.

use std::path::{Path, PathBuf};

use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, Label, ParseOptions, PhonemeFormat};
use lipsync::phoneme::Alphabet;
use lipsync::rig::Rig;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn symbol(label: &Label) -> String {
    match label {
        Label::Phoneme { symbol, .. } => symbol.clone(),
        _ => "_".into(),
    }
}

/// Writes the clip (`audio.f32`), its phonemes (`phonemes.tsv`), the session config
/// (`config.json`) and the Rust bake at 60 fps for the ARKit rig (`reference.csv`) into `dir`.
pub fn stream_data(dir: &Path) {
    let data = root().join("tests/data/speech");
    let wav = read_wav(data.join("male_normal.wav")).expect("clip");
    let samples = wav.to_mono();
    let track = parse_phoneme_file(
        data.join("male_normal.tsv"),
        PhonemeFormat::Tsv,
        &ParseOptions::default(),
    )
    .expect("track");
    let options = BakeOptions {
        alphabet: Some(Alphabet::Ipa),
        ..BakeOptions::default()
    };
    let rig = Rig::preset("arkit").expect("rig");
    let baked = bake(&samples, wav.sample_rate, &track, &rig, &options).expect("bake");

    let config = format!(
        "{{\"sample_rate\": {}, \"alphabet\": \"ipa\", \"rig\": \"arkit\", \"ring_s\": 2.0}}",
        wav.sample_rate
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
