//! How much speech a calibration needs (`lipsync::recognise::cepstral_mean_at`): each speaker's
//! labelled clips back to back (files whose names share the text before the first `_`), cut
//! into takes that start where a pause (a `sil` label) starts, as a calibration screen's
//! recording starts before the player speaks, and end once they hold N s of speech as
//! `calibration_speech_s` counts it (what `cepstral_mean_at` requires
//! `MIN_CALIBRATION_SPEECH_S` of). Each take is measured on its own with the default settings
//! (levelled), against the speaker's whole speech measured in one go. Prints, per N, the takes
//! (a take may overlap the next), the labelled speech they hold (median), how far their c0 lies
//! from the speaker's (RMS and largest), the RMS distance of all 13 cepstra, and the spread of
//! the takes' c0 within a speaker (pooled SD); and the default start's distance for scale.
//! Development speech only:
//!
//! ```sh
//! cargo run --release --features pocketsphinx --example cepstral_mean_spread -- \
//!     .cache/human_speech/labelled/dev
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use lipsync::recognise::{calibration_speech_s, cepstral_mean_of, RecogniserConfig, TTS_CEPSTRAL_MEAN};

const RATE: u32 = 16_000;
/// 10 ms at [`RATE`].
const FRAME: usize = 160;

/// One speaker's clips back to back: the samples, the labelled speech intervals and the starts
/// of the pauses (seconds).
#[derive(Default)]
struct Speaker {
    samples: Vec<f32>,
    speech: Vec<(f64, f64)>,
    pauses: Vec<f64>,
}

impl Speaker {
    fn add_labels(&mut self, path: &Path, offset_s: f64) -> Result<(), Box<dyn std::error::Error>> {
        for line in std::fs::read_to_string(path)?.lines() {
            let f: Vec<&str> = line.split('\t').collect();
            if f.len() < 3 {
                continue;
            }
            let (a, b) = (f[0].parse::<f64>()? + offset_s, f[1].parse::<f64>()? + offset_s);
            if f[2] == "sil" {
                self.pauses.push(a);
            } else {
                self.speech.push((a, b));
            }
        }
        Ok(())
    }

    /// Labelled speech between `a` and `b` seconds.
    fn labelled_s(&self, a: f64, b: f64) -> f64 {
        self.speech
            .iter()
            .map(|&(p, q)| (q.min(b) - p.max(a)).max(0.0))
            .sum()
    }
}

/// The shortest take from sample `from` (in whole 10 ms frames) that holds `need_s` of speech
/// as `calibration_speech_s` counts it, or `None` when the rest does not.
fn take_end(x: &[f32], from: usize, need_s: f64, config: &RecogniserConfig) -> Option<usize> {
    let heard = |end: usize| calibration_speech_s(&x[from..end], RATE, config).unwrap_or(0.0);
    let frames = (x.len() - from) / FRAME;
    if heard(from + frames * FRAME) + 1e-9 < need_s {
        return None;
    }
    let (mut lo, mut hi) = (0, frames);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if heard(from + mid * FRAME) + 1e-9 >= need_s {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(from + lo * FRAME)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| ".cache/human_speech/labelled/dev".into());
    let mut names: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "wav"))
        .collect();
    names.sort();
    let mut speakers: BTreeMap<String, Speaker> = BTreeMap::new();
    for wav in &names {
        let audio = lipsync::formats::read_wav(wav)?;
        if audio.sample_rate != RATE {
            return Err(format!("{}: {} Hz, not 16 kHz", wav.display(), audio.sample_rate).into());
        }
        let stem = wav.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let group = stem.split('_').next().unwrap_or_default().to_string();
        let s = speakers.entry(group).or_default();
        let offset = s.samples.len() as f64 / f64::from(RATE);
        s.add_labels(&wav.with_extension("tsv"), offset)?;
        s.samples.extend(audio.to_mono());
    }
    let config = RecogniserConfig::default();
    let mut whole = BTreeMap::new();
    for (name, s) in &speakers {
        let m = cepstral_mean_of(&s.samples, &config)?;
        println!(
            "{name}: {:.1} s, {:.1} s of labelled speech, {:.1} s as calibration_speech_s counts it, {} pauses, c0 {:.2}",
            s.samples.len() as f64 / f64::from(RATE),
            s.labelled_s(0.0, f64::INFINITY),
            calibration_speech_s(&s.samples, RATE, &config)?,
            s.pauses.len(),
            m[0]
        );
        whole.insert(name.clone(), m);
    }
    let (mut sq0, mut sq) = (0.0f64, 0.0f64);
    for w in whole.values() {
        sq0 += f64::from(TTS_CEPSTRAL_MEAN[0] - w[0]).powi(2);
        sq += TTS_CEPSTRAL_MEAN
            .iter()
            .zip(w)
            .map(|(p, q)| f64::from(p - q).powi(2))
            .sum::<f64>();
    }
    let k = whole.len() as f64;
    println!(
        "the default start (TTS_CEPSTRAL_MEAN) from the speakers': c0 RMS {:.2}, 13 cepstra RMS {:.2}",
        (sq0 / k).sqrt(),
        (sq / k).sqrt()
    );
    println!("speech s | takes | labelled s (median) | c0 RMS from the speaker's | c0 largest | 13 cepstra RMS | c0 SD between takes");
    for need in [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0] {
        let (mut n, mut sq0, mut big0, mut sq) = (0usize, 0.0f64, 0.0f64, 0.0f64);
        let mut labelled = Vec::new();
        // Within each speaker: the squared deviations of the takes' c0 from their own mean.
        let (mut within, mut within_dof) = (0.0f64, 0usize);
        for (name, s) in &speakers {
            let w = &whole[name];
            let mut c0s = Vec::new();
            for &p in &s.pauses {
                let from = ((p * f64::from(RATE)) as usize).min(s.samples.len());
                let Some(end) = take_end(&s.samples, from, need, &config) else {
                    continue;
                };
                let m = cepstral_mean_of(&s.samples[from..end], &config)?;
                labelled.push(s.labelled_s(p, end as f64 / f64::from(RATE)));
                let d0 = f64::from(m[0] - w[0]);
                c0s.push(f64::from(m[0]));
                n += 1;
                sq0 += d0 * d0;
                big0 = big0.max(d0.abs());
                sq += m
                    .iter()
                    .zip(w)
                    .map(|(p, q)| f64::from(p - q).powi(2))
                    .sum::<f64>();
            }
            if c0s.len() > 1 {
                let mean = c0s.iter().sum::<f64>() / c0s.len() as f64;
                within += c0s.iter().map(|c| (c - mean).powi(2)).sum::<f64>();
                within_dof += c0s.len() - 1;
            }
        }
        if n == 0 {
            println!("{need:>8} | no take holds that much");
            continue;
        }
        labelled.sort_by(f64::total_cmp);
        println!(
            "{need:>8} | {n:>5} | {:>19.2} | {:>25.2} | {big0:>10.2} | {:>14.2} | {:>19.2}",
            labelled[labelled.len() / 2],
            (sq0 / n as f64).sqrt(),
            (sq / n as f64).sqrt(),
            if within_dof > 0 {
                (within / within_dof as f64).sqrt()
            } else {
                f64::NAN
            }
        );
    }
    Ok(())
}
