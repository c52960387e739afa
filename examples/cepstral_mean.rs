//! The recogniser front end's mean cepstrum of WAV files, as a session with the default
//! settings hears them (`lipsync::recognise::measure_cepstral_mean`, `cepstral_mean_at` without
//! its minimum of speech, which one sentence may not hold: converted to 16 kHz and levelled by
//! the default input level first): each file's, each group's (files whose names
//! share the text before the first `_`, e.g. `espeak_…`, `flite_…`), and the mean of the group
//! means, printed as a `CepstralMean::Adaptive` start. `TTS_CEPSTRAL_MEAN` is its last line on
//! the clips of `scripts/make_tts_domain_clips.sh`:
//!
//! ```sh
//! bash scripts/make_tts_domain_clips.sh /tmp/tts_domain
//! cargo run --release --features pocketsphinx --example cepstral_mean -- /tmp/tts_domain/*.wav
//! ```

use std::collections::BTreeMap;

use lipsync::recognise::{measure_cepstral_mean, RecogniserConfig, CEPSTRA};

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
    // The default settings, so the input level too: the mean measured is the one the front end
    // reaches on these clips in a default session (before 2026-12-18 the constant was measured
    // on the clips as recorded, before the recogniser levelled its input).
    let config = RecogniserConfig::default();
    let mut groups: BTreeMap<String, Vec<[f32; CEPSTRA]>> = BTreeMap::new();
    for path in std::env::args().skip(1) {
        let audio = lipsync::formats::read_wav(&path)?;
        let m = measure_cepstral_mean(&audio.to_mono(), audio.sample_rate, &config)
            .map_err(|e| format!("{path}: {e}"))?
            .mean;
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
