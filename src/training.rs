//! Training the audio-only classifier: the minibatch Adam optimiser that
//! [`Profiles::calibrate`] runs, and the parts the profile trainer builds on.
//!
//! A game needs none of this directly: it calls [`Profiles::calibrate`] /
//! [`Profiles::calibrate_takes`] and loads profiles with [`Profiles::from_json`]. The trainer
//! that fits profiles from scratch (`lipsync_tools::train::fit`, how the built-in profiles
//! were made) lives in the `lipsync-tools` crate and uses, from here:
//!
//! - [`Network`], the classifier's parameters (serialised as they are in the profiles JSON),
//!   with its forward pass [`Network::forward`] and [`Network::predict`];
//! - [`frames`] and [`labelled_frames`], the runtime's own front end over a recording;
//! - [`Trainer`], one epoch of minibatch Adam at a time, so that a caller can stop early;
//! - [`assemble`], which checks and packs the fitted parts into [`Profiles`].
//!
//! The profiles JSON format is defined by [`Profiles::to_json`] alone, whoever fitted them.
//! Everything here allocates; keep it off the audio thread. `Send + Sync` plain data.
//!
//! This module is versioned with the crate but meant for `lipsync-tools` of the same version;
//! it may change whenever the audio-only model does.

#![allow(
    clippy::needless_range_loop,
    reason = "matrix code reads clearer with explicit indices"
)]

use serde::{Deserialize, Serialize};

use crate::audio_only::{AudioOnlyError, Label, LabelledRecording, Profiles, PROFILED, PROFILE_COUNT};
use crate::viseme::Viseme;

/// Values per analysed frame: MFCC c1…c12, then the frame's level relative to the running
/// speech level (/10 dB).
pub const FRAME_FEATURES: usize = 13;
/// Length of the classifier's input: five frames (`t−4, t−2, t, t+2, t+4`) stacked.
pub const FEATURES: usize = 5 * FRAME_FEATURES;
/// Hidden units of each network.
pub const HIDDEN: usize = 128;
/// The speech level (dBFS) the front end assumes before it has heard any speech.
pub const LEVEL_PRIOR_DB: f32 = -20.0;

/// The network's parameters. Weights are row-major: `w1[j · FEATURES + i]` joins input `i` to
/// hidden unit `j`, `w2[k · HIDDEN + j]` hidden unit `j` to output `k` (a [`PROFILED`] viseme).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Network {
    /// Subtracted from each input before scaling.
    pub input_mean: Vec<f32>,
    /// Multiplies each centred input (1 / standard deviation over the training frames).
    pub input_scale: Vec<f32>,
    /// Input → hidden weights, `HIDDEN × FEATURES`.
    pub w1: Vec<f32>,
    /// Hidden biases, `HIDDEN`.
    pub b1: Vec<f32>,
    /// Hidden → output weights, `PROFILE_COUNT × HIDDEN`.
    pub w2: Vec<f32>,
    /// Output biases, `PROFILE_COUNT`.
    pub b2: Vec<f32>,
}

impl Network {
    /// Whether every parameter vector has its length and every number is finite.
    pub fn is_valid(&self) -> bool {
        let shapes = self.input_mean.len() == FEATURES
            && self.input_scale.len() == FEATURES
            && self.w1.len() == HIDDEN * FEATURES
            && self.b1.len() == HIDDEN
            && self.w2.len() == PROFILE_COUNT * HIDDEN
            && self.b2.len() == PROFILE_COUNT;
        shapes && self.params().all(|p| p.iter().all(|v| v.is_finite()))
    }

    fn params(&self) -> impl Iterator<Item = &Vec<f32>> {
        [
            &self.input_mean,
            &self.input_scale,
            &self.w1,
            &self.b1,
            &self.w2,
            &self.b2,
        ]
        .into_iter()
    }

    /// The standardised input, the hidden activations and the output logits. Never allocates
    /// (the audio thread calls it per 10 ms frame). Panics if the network is not
    /// [valid](Network::is_valid); [`Profiles`] only hold valid ones.
    #[inline]
    pub fn forward(
        &self,
        x: &[f32; FEATURES],
        z: &mut [f32; FEATURES],
        h: &mut [f32; HIDDEN],
        logits: &mut [f32; PROFILE_COUNT],
    ) {
        for i in 0..FEATURES {
            z[i] = (x[i] - self.input_mean[i]) * self.input_scale[i];
        }
        for (j, hj) in h.iter_mut().enumerate() {
            let row = &self.w1[j * FEATURES..(j + 1) * FEATURES];
            let s = self.b1[j] + row.iter().zip(z.iter()).map(|(w, v)| w * v).sum::<f32>();
            *hj = s.max(0.0);
        }
        for (k, o) in logits.iter_mut().enumerate() {
            let row = &self.w2[k * HIDDEN..(k + 1) * HIDDEN];
            *o = self.b2[k] + row.iter().zip(h.iter()).map(|(w, v)| w * v).sum::<f32>();
        }
    }

    /// The index of the highest-scoring profile for `x`.
    pub fn predict(&self, x: &[f32; FEATURES]) -> usize {
        let (mut z, mut h, mut o) = ([0.0; FEATURES], [0.0; HIDDEN], [0.0; PROFILE_COUNT]);
        self.forward(x, &mut z, &mut h, &mut o);
        (0..PROFILE_COUNT).fold(0, |b, k| if o[k] > o[b] { k } else { b })
    }
}

/// One training frame: stacked normalised features, profile index (into [`PROFILED`]), and the
/// recording it came from.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// The classifier's input.
    pub x: [f32; FEATURES],
    /// Profile index, `0..PROFILE_COUNT`.
    pub label: u8,
    /// Index of the recording the frame came from (for holding recordings out).
    pub group: u32,
}

/// Settings of a [`Trainer`].
#[derive(Clone, Copy, Debug)]
pub struct TrainOptions<'a> {
    /// Epochs at most ([`train`]).
    pub max_epochs: usize,
    /// Adam's step size.
    pub learning_rate: f32,
    /// Frames per minibatch.
    pub batch: usize,
    /// Weight decay towards `anchor` (or towards zero without one), per step; with an anchor
    /// it pulls the biases too.
    pub decay: f32,
    /// Parameters the weights are pulled towards (speaker adaptation keeps near the defaults).
    pub anchor: Option<&'a Network>,
    /// Stop after this many optimiser steps (speaker adaptation: the same amount of change
    /// however long the takes are).
    pub max_steps: Option<usize>,
    /// Only these outputs (bit `k` for output `k`) take part in the loss, a softmax over them
    /// alone: adapting from takes of a few visemes must not teach the network that the others
    /// never occur. `None`: all.
    pub classes: Option<u32>,
    /// Seeds the minibatch order.
    pub seed: u64,
}

/// SplitMix64: a small, fixed generator, so training is reproducible across platforms and crate
/// versions (a seeded library RNG may change its stream between releases).
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f32 {
        ((self.next_u64() >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Adam moments for one parameter vector.
#[derive(Debug)]
struct Moments {
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Moments {
    fn new(n: usize) -> Moments {
        Moments {
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }

    /// One Adam step on `w` with gradient `g`, decay towards `anchor` (weights only).
    fn step(&mut self, w: &mut [f32], g: &[f32], anchor: Option<&[f32]>, decay: f32, lr: f32, t: i32) {
        const B1: f32 = 0.9;
        const B2: f32 = 0.999;
        let c1 = 1.0 - B1.powi(t);
        let c2 = 1.0 - B2.powi(t);
        for i in 0..w.len() {
            let a = anchor.map_or(0.0, |a| a[i]);
            let gi = g[i] + decay * (w[i] - a);
            self.m[i] = B1 * self.m[i] + (1.0 - B1) * gi;
            self.v[i] = B2 * self.v[i] + (1.0 - B2) * gi * gi;
            w[i] -= lr * (self.m[i] / c1) / ((self.v[i] / c2).sqrt() + 1e-8);
        }
    }
}

/// Minibatch Adam on the cross-entropy, one epoch at a time: the caller decides when to stop
/// (after `max_epochs`, or early on a held-out score). The network's input standardisation is
/// never changed.
#[derive(Debug)]
pub struct Trainer<'a> {
    opts: TrainOptions<'a>,
    rng: SplitMix,
    order: Vec<usize>,
    moments: [Moments; 4],
    gw1: Vec<f32>,
    gb1: Vec<f32>,
    gw2: Vec<f32>,
    gb2: Vec<f32>,
    t: i32,
}

impl<'a> Trainer<'a> {
    /// A trainer over the samples at `indices` (a caller holding recordings out leaves
    /// theirs out).
    pub fn new(indices: Vec<usize>, opts: &TrainOptions<'a>) -> Trainer<'a> {
        Trainer {
            opts: *opts,
            rng: SplitMix(opts.seed ^ 0x5EED),
            order: indices,
            moments: [
                Moments::new(HIDDEN * FEATURES),
                Moments::new(HIDDEN),
                Moments::new(PROFILE_COUNT * HIDDEN),
                Moments::new(PROFILE_COUNT),
            ],
            gw1: vec![0.0; HIDDEN * FEATURES],
            gb1: vec![0.0; HIDDEN],
            gw2: vec![0.0; PROFILE_COUNT * HIDDEN],
            gb2: vec![0.0; PROFILE_COUNT],
            t: 0,
        }
    }

    /// Optimiser steps taken so far.
    pub fn steps(&self) -> usize {
        self.t as usize
    }

    /// One epoch: shuffles the training indices and takes one step per minibatch. Returns
    /// `false` when it stopped at `max_steps` (train no further).
    pub fn epoch(&mut self, net: &mut Network, samples: &[Sample]) -> bool {
        let opts = self.opts;
        for i in (1..self.order.len()).rev() {
            let j = self.rng.below(i + 1);
            self.order.swap(i, j);
        }
        let batch = opts.batch.max(1);
        let mask = opts.classes.unwrap_or(u32::MAX);
        let allowed: [bool; PROFILE_COUNT] = std::array::from_fn(|k| mask >> k & 1 == 1);
        let bias_decay = if opts.anchor.is_some() { opts.decay } else { 0.0 };
        let max_steps = opts.max_steps.unwrap_or(usize::MAX);
        let (gw1, gb1, gw2, gb2) = (&mut self.gw1, &mut self.gb1, &mut self.gw2, &mut self.gb2);
        for chunk in self.order.chunks(batch) {
            if self.t as usize >= max_steps {
                return false;
            }
            gw1.iter_mut()
                .chain(gb1.iter_mut())
                .chain(gw2.iter_mut())
                .chain(gb2.iter_mut())
                .for_each(|g| *g = 0.0);
            let (mut z, mut h, mut o) = ([0.0; FEATURES], [0.0; HIDDEN], [0.0; PROFILE_COUNT]);
            for &i in chunk {
                let s = &samples[i];
                net.forward(&s.x, &mut z, &mut h, &mut o);
                let max = (0..PROFILE_COUNT)
                    .filter(|&k| allowed[k])
                    .fold(f32::NEG_INFINITY, |a, k| a.max(o[k]));
                let mut sum = 0.0;
                for k in 0..PROFILE_COUNT {
                    o[k] = if allowed[k] { (o[k] - max).exp() } else { 0.0 };
                    sum += o[k];
                }
                // d(loss)/d(logit) = softmax − one-hot (zero for the outputs left out).
                let mut d_out = [0.0f32; PROFILE_COUNT];
                for k in 0..PROFILE_COUNT {
                    d_out[k] = o[k] / sum - f32::from(u8::from(k == usize::from(s.label)));
                }
                let mut d_h = [0.0f32; HIDDEN];
                for k in 0..PROFILE_COUNT {
                    gb2[k] += d_out[k];
                    let row = &net.w2[k * HIDDEN..(k + 1) * HIDDEN];
                    let grow = &mut gw2[k * HIDDEN..(k + 1) * HIDDEN];
                    for j in 0..HIDDEN {
                        grow[j] += d_out[k] * h[j];
                        d_h[j] += d_out[k] * row[j];
                    }
                }
                for j in 0..HIDDEN {
                    if h[j] <= 0.0 {
                        continue;
                    }
                    gb1[j] += d_h[j];
                    let grow = &mut gw1[j * FEATURES..(j + 1) * FEATURES];
                    for i in 0..FEATURES {
                        grow[i] += d_h[j] * z[i];
                    }
                }
            }
            let scale = 1.0 / chunk.len() as f32;
            gw1.iter_mut()
                .chain(gb1.iter_mut())
                .chain(gw2.iter_mut())
                .chain(gb2.iter_mut())
                .for_each(|g| *g *= scale);
            self.t += 1;
            let (lr, a, t) = (opts.learning_rate, opts.anchor, self.t);
            let [mw1, mb1, mw2, mb2] = &mut self.moments;
            mw1.step(&mut net.w1, gw1, a.map(|a| &a.w1[..]), opts.decay, lr, t);
            mb1.step(&mut net.b1, gb1, a.map(|a| &a.b1[..]), bias_decay, lr, t);
            mw2.step(&mut net.w2, gw2, a.map(|a| &a.w2[..]), opts.decay, lr, t);
            mb2.step(&mut net.b2, gb2, a.map(|a| &a.b2[..]), bias_decay, lr, t);
        }
        true
    }
}

/// Trains `net` on all `samples` for `max_epochs` (or until `max_steps`) and returns it. This
/// is calibration's training; a caller that stops early on held-out recordings drives a
/// [`Trainer`] itself.
pub fn train(mut net: Network, samples: &[Sample], opts: &TrainOptions<'_>) -> Network {
    if samples.is_empty() {
        return net;
    }
    let mut trainer = Trainer::new((0..samples.len()).collect(), opts);
    for _ in 0..opts.max_epochs {
        if !trainer.epoch(&mut net, samples) {
            break;
        }
    }
    net
}

/// Cepstral mean normalisation of the features in [`frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Normalisation {
    /// Raw features.
    Off,
    /// The runtime's running mean (as a session computes it).
    Running,
    /// Fixed at the prior (calibration: takes of single mouth shapes).
    Fixed,
}

/// One analysed frame of a recording.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Seconds from the recording's first sample to the frame's centre.
    pub time_s: f64,
    /// Whether the frame counts as speech (not silence).
    pub speech: bool,
    /// Running speech level after this frame, dBFS.
    pub level_db: f32,
    /// The frame's own raw (un-normalised) features.
    pub raw: [f32; FRAME_FEATURES],
    /// The classifier's input: stacked features, normalised as asked.
    pub normalised: [f32; FEATURES],
}

/// Runs the runtime's front end over `rec` (starting from the cepstral mean `prior` and the
/// speech level `level_db`) and calls `f` per 10 ms frame.
///
/// # Errors
/// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz.
pub fn frames(
    rec: &LabelledRecording<'_>,
    prior: &[f32; FRAME_FEATURES],
    level_db: f32,
    normalisation: Normalisation,
    f: impl FnMut(&Frame),
) -> Result<(), AudioOnlyError> {
    Profiles::training_frames(rec, prior, level_db, normalisation, f)
}

/// The profile index of `viseme` (its position in [`PROFILED`]), if it has a profile.
pub fn profile_index(viseme: Viseme) -> Option<usize> {
    PROFILED.iter().position(|&p| p == viseme)
}

/// The profile index labelled at time `t`, if a label covers it and has a profile.
pub fn label_at(labels: &[Label], t: f64) -> Option<usize> {
    labels
        .iter()
        .find(|l| t >= l.start_s && t < l.end_s)
        .and_then(|l| profile_index(l.viseme))
}

/// Every labelled speech frame of `recordings` as a [`Sample`] (group = recording index);
/// `raw_centre(k, raw)` sees each one's profile index and raw features.
///
/// # Errors
/// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz.
pub fn labelled_frames(
    recordings: &[LabelledRecording<'_>],
    prior: &[f32; FRAME_FEATURES],
    level_db: f32,
    normalisation: Normalisation,
    mut raw_centre: impl FnMut(usize, &[f32; FRAME_FEATURES]),
) -> Result<Vec<Sample>, AudioOnlyError> {
    let mut out = Vec::new();
    for (g, rec) in recordings.iter().enumerate() {
        frames(rec, prior, level_db, normalisation, |f| {
            if let (true, Some(k)) = (f.speech, label_at(rec.labels, f.time_s)) {
                raw_centre(k, &f.raw);
                out.push(Sample {
                    x: f.normalised,
                    label: k as u8,
                    group: g as u32,
                });
            }
        })?;
    }
    Ok(out)
}

/// Fitted parts packed into [`Profiles`]: the networks (1–8, averaged), the natural-log prior
/// and the mean raw frame of each [`PROFILED`] viseme, and the speaker's cepstral mean
/// (the last entry, the level, is unused) and speech level (dBFS).
///
/// # Errors
/// [`AudioOnlyError::Profiles`] as [`Profiles::validate`].
pub fn assemble(
    nets: Vec<Network>,
    log_prior: [f32; PROFILE_COUNT],
    class_means: [[f32; FRAME_FEATURES]; PROFILE_COUNT],
    cepstral_mean: [f32; FRAME_FEATURES],
    level_db: f32,
) -> Result<Profiles, AudioOnlyError> {
    let p = Profiles {
        nets,
        log_prior,
        class_means,
        cepstral_mean,
        level_db,
    };
    p.validate()?;
    Ok(p)
}
