//! The recogniser front end's mean cepstrum of 16 kHz WAV files
//! (`lipsync::recognise::cepstral_mean_of`): each file's, each group's (files whose names share
//! the text before the first `_`, e.g. `espeak_…`, `flite_…`), and the mean of the group means,
//! printed as a `CepstralMean::Adaptive` start. `TTS_CEPSTRAL_MEAN` is its last line on the
//! clips of `scripts/make_tts_domain_clips.sh`:
//!
//! ```sh
//! bash scripts/make_tts_domain_clips.sh /tmp/tts_domain
//! cargo run --release --features pocketsphinx --example cepstral_mean -- /tmp/tts_domain/*.wav
//! ```

use std::collections::BTreeMap;

use lipsync::recognise::{cepstral_mean_of, RecogniserConfig, CEPSTRA};

fn show(v: &[f32; CEPSTRA]) -> String {
    v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ")
}

fn mean(vs: &[[f32; CEPSTRA]]) -> [f32; CEPSTRA] {
    let mut m = [0.0; CEPSTRA];
    for v in vs {
        for (a, b) in m.iter_mut().zip(v) {
            *a += b / vs.len() as f32;
        }
    }
    m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The clips as recorded, not levelled (`input_level`): TTS_CEPSTRAL_MEAN was measured so,
    // before the recogniser levelled its input.
    let mut config = RecogniserConfig::default();
    config.input_level = None;
    let mut groups: BTreeMap<String, Vec<[f32; CEPSTRA]>> = BTreeMap::new();
    for path in std::env::args().skip(1) {
        let audio = lipsync::formats::read_wav(&path)?;
        if audio.sample_rate != 16_000 {
            return Err(format!("{path}: {} Hz, not 16 kHz", audio.sample_rate).into());
        }
        let m = cepstral_mean_of(&audio.to_mono(), &config)?;
        println!("{path}: {}", show(&m));
        let name = std::path::Path::new(&path)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let group = name.split('_').next().unwrap_or_default().to_string();
        groups.entry(group).or_default().push(m);
    }
    let mut means = Vec::new();
    for (g, vs) in &groups {
        let m = mean(vs);
        println!("{g} ({} files): {}", vs.len(), show(&m));
        means.push(m);
    }
    println!(
        "mean of the {} group means: [{}]",
        means.len(),
        show(&mean(&means))
    );
    Ok(())
}
