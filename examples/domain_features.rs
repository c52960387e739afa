//! Per-clip features that might tell synthetic (TTS) speech from human speech, for a domain
//! gate between the recogniser and the classifier (docs/microphone.md, "Fusion with the classifier" and "A domain gate"). All
//! causal and running; each clip's summary is printed as one tab-separated line.
//!
//! ```sh
//! bash scripts/make_tts_domain_clips.sh        # espeak-ng, flite, festival clips into .cache/tts_domain
//! cargo run --release --example domain_features -- .cache/human_speech/labelled/dev/*.wav .cache/tts_domain/*.wav
//! ```
//!
//! Columns: voiced frames (`lipsync::analysis`); the analyser's voicing confidence (the
//! normalised autocorrelation at the period) over voiced frames, median, 25th percentile and
//! the share above 0.95; frame-to-frame F0 change and its second difference (cents, median
//! over runs of voiced frames); the share of samples that are exactly zero; the 5th percentile
//! of the frame level below the 95th (dB); and the classifier's confidence as the fusion gate
//! computes it (its strongest viseme's share of the speech posterior) averaged over the first
//! 500 speech frames and over the first 50.

use lipsync::analysis::{Analyzer, AnalyzerConfig};
use lipsync::audio_only::{AudioOnly, AudioOnlyConfig, CoarseClass, PROFILED};

fn percentile(v: &mut [f32], p: f32) -> f32 {
    if v.is_empty() {
        return f32::NAN;
    }
    v.sort_by(f32::total_cmp);
    v[((v.len() - 1) as f32 * p).round() as usize]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("clip\tvoiced\tconf_med\tconf_p25\tconf>0.95\tdF0_cents\td2F0_cents\tzeros\tfloor_db\tclassifier_500\tclassifier_50");
    for path in std::env::args().skip(1) {
        let audio = lipsync::formats::read_wav(&path)?;
        // Both analysers take mono; a stereo file is mixed down.
        let samples = audio.to_mono();
        let mut c = AnalyzerConfig::default();
        c.sample_rate = audio.sample_rate;
        let mut analyzer = Analyzer::new(c)?;
        let mut frames = Vec::new();
        analyzer.process(&samples, |f| frames.push(*f));
        let mut conf: Vec<f32> = frames.iter().filter(|f| f.voiced).map(|f| f.confidence).collect();
        let voiced = conf.len();
        let above = conf.iter().filter(|&&c| c > 0.95).count() as f32 / voiced.max(1) as f32;
        let (mut d1, mut d2) = (Vec::new(), Vec::new());
        for w in frames.windows(3) {
            if w.iter().all(|f| f.voiced) {
                let l: Vec<f32> = w.iter().map(|f| 1200.0 * f.f0_hz.log2()).collect();
                d1.push((l[2] - l[1]).abs());
                d2.push((l[2] - 2.0 * l[1] + l[0]).abs());
            }
        }
        let zeros = samples.iter().filter(|&&x| x == 0.0).count() as f32 / samples.len().max(1) as f32;
        let mut rms: Vec<f32> = frames.iter().map(|f| f.rms_db).collect();
        let top = percentile(&mut rms, 0.95);
        let floor = percentile(&mut rms, 0.05) - top;

        let mut ac = AudioOnlyConfig::default();
        ac.sample_rate = audio.sample_rate;
        let mut classifier = AudioOnly::new(ac)?;
        let mut shares = Vec::new();
        classifier.process(&samples, |f| {
            if f.class != CoarseClass::Rest && shares.len() < 500 {
                let strongest = PROFILED
                    .iter()
                    .map(|v| f.sources[v.index()])
                    .fold(0.0f32, f32::max);
                shares.push(strongest / (1.0 - f.class_probs[0]).max(1e-3));
            }
        });
        let mean = |n: usize| shares.iter().take(n).sum::<f32>() / shares.len().min(n).max(1) as f32;

        let name = std::path::Path::new(&path)
            .file_stem()
            .map_or_else(|| path.clone(), |s| s.to_string_lossy().into_owned());
        println!(
            "{name}\t{voiced}\t{:.3}\t{:.3}\t{above:.2}\t{:.1}\t{:.1}\t{zeros:.3}\t{floor:.1}\t{:.3}\t{:.3}",
            percentile(&mut conf.clone(), 0.5),
            percentile(&mut conf, 0.25),
            percentile(&mut d1, 0.5),
            percentile(&mut d2, 0.5),
            mean(500),
            mean(50),
        );
    }
    Ok(())
}
