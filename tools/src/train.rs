//! The audio-only profile trainer: fits [`Profiles`] from labelled speech, from scratch. This
//! is how the built-in profiles (`src/audio_only/default_profiles.json`) were made:
//! `cargo run --release --example audio_only_eval -- --fit TRAIN EXTRA MORE WARP`.
//!
//! It runs the runtime's own front end and optimiser ([`lipsync::training`]) and adds what only
//! fitting from scratch needs: the cepstral mean and speech-level priors, each viseme's mean
//! frame and prior, Glorot initialisation, early stopping on held-out recordings, and an
//! ensemble of networks trained in parallel on rayon's pool. The result is ordinary
//! [`Profiles`]: [`Profiles::to_json`] saves it in the one profiles JSON format.
//!
//! Thread safety: [`fit`] may run on any thread (it uses rayon's global pool); it allocates and
//! takes seconds to minutes: never on the audio thread.

use lipsync::audio_only::{AudioOnlyError, CalibrationProblem, LabelledRecording, Profiles, PROFILE_COUNT};
use lipsync::training::{
    assemble, frames, labelled_frames, Network, Normalisation, Sample, SplitMix, TrainOptions, Trainer,
    FEATURES, FRAME_FEATURES, HIDDEN, LEVEL_PRIOR_DB,
};
use rayon::prelude::*;

/// Networks in fitted profiles: their average varies less with the random initialisation than
/// any one of them.
pub const ENSEMBLE: usize = 3;

/// Training settings of [`fit`] (the epochs with held-out recordings; 20 without).
const FIT: TrainOptions<'static> = TrainOptions {
    max_epochs: 60,
    learning_rate: 1e-3,
    batch: 256,
    decay: 4e-4,
    anchor: None,
    max_steps: None,
    classes: None,
    seed: 1,
};
/// Every tenth recording is held out for early stopping (when there are at least ten).
pub const HOLD_OUT_EVERY: u32 = 10;
/// Epochs without a better held-out score before stopping.
pub const PATIENCE: usize = 8;

/// Fits profiles from labelled speech of one or more speakers: the cepstral mean prior, the
/// speech level and each viseme's mean frame (pass 1), then the classifier on the stacked
/// normalised features (pass 2, through the same causal front end the runtime uses): three
/// networks from different seeds, trained in parallel on rayon's pool by minibatch Adam with
/// early stopping on every tenth recording. Deterministic.
///
/// # Errors
/// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz,
/// [`AudioOnlyError::Calibration`] when no speech or too few labelled speech frames were
/// found.
pub fn fit(recordings: &[LabelledRecording<'_>]) -> Result<Profiles, AudioOnlyError> {
    let groups: Vec<u32> = (0..recordings.len() as u32).collect();
    fit_grouped(recordings, &groups)
}

/// As [`fit`], with `groups[i]` the hold-out group of `recordings[i]`: recordings of one group
/// are held out for early stopping together (group ≡ 0 mod [`HOLD_OUT_EVERY`], when there are
/// at least that many groups), so a recording listed several times (weighted) is never both
/// trained on and held out. [`fit`] is every recording its own group.
///
/// # Errors
/// As [`fit`].
///
/// # Panics
/// When `groups` and `recordings` differ in length.
pub fn fit_grouped(recordings: &[LabelledRecording<'_>], groups: &[u32]) -> Result<Profiles, AudioOnlyError> {
    assert_eq!(groups.len(), recordings.len(), "one group per recording");
    let mut prior = [0.0f64; FRAME_FEATURES];
    let mut level = 0.0f64;
    let mut n_prior = 0usize;
    for rec in recordings {
        frames(
            rec,
            &[0.0; FRAME_FEATURES],
            LEVEL_PRIOR_DB,
            Normalisation::Off,
            |f| {
                if f.speech {
                    // The last entry is the relative level, not a cepstrum.
                    for (p, r) in prior.iter_mut().zip(&f.raw).take(FRAME_FEATURES - 1) {
                        *p += f64::from(*r);
                    }
                    level += f64::from(f.level_db);
                    n_prior += 1;
                }
            },
        )?;
    }
    if n_prior == 0 {
        return Err(AudioOnlyError::Calibration(CalibrationProblem::NoSpeech));
    }
    let mut cepstral_mean = [0.0f32; FRAME_FEATURES];
    for (c, p) in cepstral_mean.iter_mut().zip(&prior) {
        *c = (p / n_prior as f64) as f32;
    }
    let level_db = (level / n_prior as f64) as f32;
    let mut sums = [[0.0f64; FRAME_FEATURES]; PROFILE_COUNT];
    let mut counts = [0usize; PROFILE_COUNT];
    let mut samples = labelled_frames(
        recordings,
        &cepstral_mean,
        level_db,
        Normalisation::Running,
        |k, raw| {
            counts[k] += 1;
            for (s, r) in sums[k].iter_mut().zip(raw) {
                *s += f64::from(*r);
            }
        },
    )?;
    for s in &mut samples {
        s.group = groups[s.group as usize];
    }
    if samples.len() < FEATURES * 4 {
        return Err(AudioOnlyError::Calibration(CalibrationProblem::TooFewFrames {
            found: samples.len(),
            needed: FEATURES * 4,
        }));
    }
    let total = samples.len() as f32;
    let mut log_prior = [0.0f32; PROFILE_COUNT];
    let mut class_means = [[0.0f32; FRAME_FEATURES]; PROFILE_COUNT];
    for k in 0..PROFILE_COUNT {
        log_prior[k] = ((counts[k] as f32 + 1.0) / (total + PROFILE_COUNT as f32)).ln();
        // A viseme never seen sits at the mean of all speech.
        for (i, m) in class_means[k].iter_mut().enumerate() {
            *m = if counts[k] == 0 {
                cepstral_mean[i]
            } else {
                (sums[k][i] / counts[k] as f64) as f32
            };
        }
    }
    let distinct = {
        let mut g = groups.to_vec();
        g.sort_unstable();
        g.dedup();
        g.len()
    };
    let hold_out = (distinct >= HOLD_OUT_EVERY as usize).then_some(HOLD_OUT_EVERY);
    let options = TrainOptions {
        max_epochs: if hold_out.is_some() { FIT.max_epochs } else { 20 },
        ..FIT
    };
    let nets = (0..ENSEMBLE as u64)
        .into_par_iter()
        .map(|i| {
            let seed = FIT.seed + i;
            train_held_out(
                init(&samples, seed),
                &samples,
                &TrainOptions { seed, ..options },
                hold_out,
            )
        })
        .collect();
    assemble(nets, log_prior, class_means, cepstral_mean, level_db)
}

/// Glorot-uniform initial weights, with the input standardisation measured on `samples`.
pub fn init(samples: &[Sample], seed: u64) -> Network {
    let mut mean = vec![0.0f64; FEATURES];
    let mut sq = vec![0.0f64; FEATURES];
    for s in samples {
        for (i, x) in s.x.iter().enumerate() {
            let v = f64::from(*x);
            mean[i] += v;
            sq[i] += v * v;
        }
    }
    let n = samples.len().max(1) as f64;
    let input_mean: Vec<f32> = mean.iter().map(|m| (m / n) as f32).collect();
    let input_scale = mean
        .iter()
        .zip(&sq)
        .map(|(m, q)| {
            let var = (q / n - (m / n) * (m / n)).max(0.0);
            (1.0 / var.sqrt().max(1e-3)) as f32
        })
        .collect();
    let mut rng = SplitMix(seed);
    let b1 = (6.0 / (FEATURES + HIDDEN) as f32).sqrt();
    let b2 = (6.0 / (HIDDEN + PROFILE_COUNT) as f32).sqrt();
    Network {
        input_mean,
        input_scale,
        w1: (0..HIDDEN * FEATURES).map(|_| b1 * rng.symmetric()).collect(),
        b1: (0..HIDDEN).map(|_| b1 * rng.symmetric()).collect(),
        w2: (0..PROFILE_COUNT * HIDDEN)
            .map(|_| b2 * rng.symmetric())
            .collect(),
        b2: (0..PROFILE_COUNT).map(|_| b2 * rng.symmetric()).collect(),
    }
}

/// Trains `net` on `samples`. With `hold_out_every = Some(m)`, every recording whose group is
/// ≡ 0 mod `m` (≥ 2) is held out, and the network of the epoch that classifies them best is
/// returned, stopping after [`PATIENCE`] epochs without improvement; with `None`, all
/// `max_epochs` on everything.
pub fn train_held_out(
    mut net: Network,
    samples: &[Sample],
    opts: &TrainOptions<'_>,
    hold_out_every: Option<u32>,
) -> Network {
    let held_out = |s: &Sample| hold_out_every.is_some_and(|m| s.group % m.max(2) == 0);
    let train_idx: Vec<usize> = (0..samples.len()).filter(|&i| !held_out(&samples[i])).collect();
    let val_idx: Vec<usize> = (0..samples.len()).filter(|&i| held_out(&samples[i])).collect();
    if train_idx.is_empty() {
        return net;
    }
    let accuracy = |n: &Network| {
        let ok = val_idx
            .iter()
            .filter(|&&i| n.predict(&samples[i].x) == usize::from(samples[i].label))
            .count();
        ok as f64 / val_idx.len().max(1) as f64
    };
    let mut trainer = Trainer::new(train_idx, opts);
    let mut best = (f64::NEG_INFINITY, net.clone());
    let mut since_best = 0;
    for _ in 0..opts.max_epochs {
        if !trainer.epoch(&mut net, samples) {
            break;
        }
        if val_idx.is_empty() {
            continue;
        }
        let acc = accuracy(&net);
        if acc > best.0 {
            best = (acc, net.clone());
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= PATIENCE {
                break;
            }
        }
    }
    if val_idx.is_empty() {
        net
    } else {
        best.1
    }
}
