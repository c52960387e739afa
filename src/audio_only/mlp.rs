//! The audio-only classifier: a perceptron with one hidden layer (ReLU) over the stacked,
//! standardised features, with a softmax over the profiled visemes; and its trainer (minibatch
//! Adam, weight decay, early stopping on held-out recordings), used to fit the built-in
//! profiles and to adapt them to one speaker.
//!
//! [`Network::forward`] never allocates (the audio thread calls it per 10 ms frame);
//! [`train`] allocates and belongs on a loading or worker thread.

#![allow(
    clippy::needless_range_loop,
    reason = "matrix code reads clearer with explicit indices"
)]

use serde::{Deserialize, Serialize};

use super::features::DIM;
use super::profiles::PROFILE_COUNT;

/// Hidden units.
pub(crate) const HIDDEN: usize = 128;

/// The network's parameters. Weights are row-major: `w1[j · DIM + i]` joins input `i` to hidden
/// unit `j`, `w2[k · HIDDEN + j]` hidden unit `j` to output `k`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Network {
    /// Subtracted from each input before scaling.
    pub input_mean: Vec<f32>,
    /// Multiplies each centred input (1 / standard deviation over the training frames).
    pub input_scale: Vec<f32>,
    pub w1: Vec<f32>,
    pub b1: Vec<f32>,
    pub w2: Vec<f32>,
    pub b2: Vec<f32>,
}

/// One training frame: stacked features, profile index, and the recording it came from.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub x: [f32; DIM],
    pub label: u8,
    pub group: u32,
}

/// Settings of [`train`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrainOptions<'a> {
    pub max_epochs: usize,
    pub learning_rate: f32,
    pub batch: usize,
    /// Weight decay towards `anchor` (or towards zero without one), per step; with an anchor
    /// it pulls the biases too.
    pub decay: f32,
    /// Parameters the weights are pulled towards (speaker adaptation keeps near the defaults).
    pub anchor: Option<&'a Network>,
    /// Hold out every recording whose group is ≡ 0 mod this (≥ 2) and keep the epoch that
    /// classifies them best; `None` trains all `max_epochs` on everything.
    pub hold_out_every: Option<u32>,
    /// Epochs without a better held-out score before stopping.
    pub patience: usize,
    /// Stop after this many optimiser steps (speaker adaptation: the same amount of change
    /// however long the takes are).
    pub max_steps: Option<usize>,
    /// Only these outputs (bit `k` for output `k`) take part in the loss, a softmax over them
    /// alone: adapting from takes of a few visemes must not teach the network that the others
    /// never occur. `None`: all.
    pub classes: Option<u32>,
    pub seed: u64,
}

/// SplitMix64: a small, fixed generator, so fitting is reproducible across platforms and crate
/// versions (a seeded library RNG may change its stream between releases).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [−1, 1).
    fn symmetric(&mut self) -> f32 {
        ((self.next() >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

impl Network {
    /// Glorot-uniform initial weights, with the input standardisation measured on `samples`.
    pub(crate) fn init(samples: &[Sample], seed: u64) -> Network {
        let mut mean = vec![0.0f64; DIM];
        let mut sq = vec![0.0f64; DIM];
        for s in samples {
            for i in 0..DIM {
                let v = f64::from(s.x[i]);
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
        let b1 = (6.0 / (DIM + HIDDEN) as f32).sqrt();
        let b2 = (6.0 / (HIDDEN + PROFILE_COUNT) as f32).sqrt();
        Network {
            input_mean,
            input_scale,
            w1: (0..HIDDEN * DIM).map(|_| b1 * rng.symmetric()).collect(),
            b1: (0..HIDDEN).map(|_| b1 * rng.symmetric()).collect(),
            w2: (0..PROFILE_COUNT * HIDDEN)
                .map(|_| b2 * rng.symmetric())
                .collect(),
            b2: (0..PROFILE_COUNT).map(|_| b2 * rng.symmetric()).collect(),
        }
    }

    /// Whether every parameter vector has its length and every number is finite.
    pub(crate) fn is_valid(&self) -> bool {
        let shapes = self.input_mean.len() == DIM
            && self.input_scale.len() == DIM
            && self.w1.len() == HIDDEN * DIM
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

    /// The standardised input, the hidden activations and the output logits. Never allocates.
    #[inline]
    pub(crate) fn forward(
        &self,
        x: &[f32; DIM],
        z: &mut [f32; DIM],
        h: &mut [f32; HIDDEN],
        logits: &mut [f32; PROFILE_COUNT],
    ) {
        for i in 0..DIM {
            z[i] = (x[i] - self.input_mean[i]) * self.input_scale[i];
        }
        for (j, hj) in h.iter_mut().enumerate() {
            let row = &self.w1[j * DIM..(j + 1) * DIM];
            let s = self.b1[j] + row.iter().zip(z.iter()).map(|(w, v)| w * v).sum::<f32>();
            *hj = s.max(0.0);
        }
        for (k, o) in logits.iter_mut().enumerate() {
            let row = &self.w2[k * HIDDEN..(k + 1) * HIDDEN];
            *o = self.b2[k] + row.iter().zip(h.iter()).map(|(w, v)| w * v).sum::<f32>();
        }
    }

    fn predict(&self, x: &[f32; DIM]) -> usize {
        let (mut z, mut h, mut o) = ([0.0; DIM], [0.0; HIDDEN], [0.0; PROFILE_COUNT]);
        self.forward(x, &mut z, &mut h, &mut o);
        (0..PROFILE_COUNT).fold(0, |b, k| if o[k] > o[b] { k } else { b })
    }
}

/// Adam moments for one parameter vector.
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
    #[allow(clippy::too_many_arguments, reason = "one optimiser step's inputs")]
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

/// Trains `net` (its input standardisation stays) on `samples` by minibatch Adam on the
/// cross-entropy. Returns the best network seen (by held-out accuracy when holding out).
pub(crate) fn train(mut net: Network, samples: &[Sample], opts: &TrainOptions<'_>) -> Network {
    let held_out = |s: &Sample| opts.hold_out_every.is_some_and(|m| s.group % m.max(2) == 0);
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
    let mut rng = SplitMix(opts.seed ^ 0x5EED);
    let mut order = train_idx;
    let (mut mw1, mut mb1) = (Moments::new(HIDDEN * DIM), Moments::new(HIDDEN));
    let (mut mw2, mut mb2) = (Moments::new(PROFILE_COUNT * HIDDEN), Moments::new(PROFILE_COUNT));
    let (mut gw1, mut gb1) = (vec![0.0f32; HIDDEN * DIM], vec![0.0f32; HIDDEN]);
    let (mut gw2, mut gb2) = (vec![0.0f32; PROFILE_COUNT * HIDDEN], vec![0.0f32; PROFILE_COUNT]);
    let mut best = (f64::NEG_INFINITY, net.clone());
    let mut since_best = 0;
    let mut t = 0;
    let batch = opts.batch.max(1);
    let mask = opts.classes.unwrap_or(u32::MAX);
    let allowed: [bool; PROFILE_COUNT] = std::array::from_fn(|k| mask >> k & 1 == 1);
    let bias_decay = if opts.anchor.is_some() { opts.decay } else { 0.0 };
    let max_steps = opts.max_steps.unwrap_or(usize::MAX);
    'epochs: for _ in 0..opts.max_epochs {
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        for chunk in order.chunks(batch) {
            if t as usize >= max_steps {
                break 'epochs;
            }
            gw1.iter_mut()
                .chain(&mut gb1)
                .chain(&mut gw2)
                .chain(&mut gb2)
                .for_each(|g| *g = 0.0);
            let (mut z, mut h, mut o) = ([0.0; DIM], [0.0; HIDDEN], [0.0; PROFILE_COUNT]);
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
                    let grow = &mut gw1[j * DIM..(j + 1) * DIM];
                    for i in 0..DIM {
                        grow[i] += d_h[j] * z[i];
                    }
                }
            }
            let scale = 1.0 / chunk.len() as f32;
            gw1.iter_mut()
                .chain(&mut gb1)
                .chain(&mut gw2)
                .chain(&mut gb2)
                .for_each(|g| *g *= scale);
            t += 1;
            let lr = opts.learning_rate;
            let a = opts.anchor;
            mw1.step(&mut net.w1, &gw1, a.map(|a| &a.w1[..]), opts.decay, lr, t);
            mb1.step(&mut net.b1, &gb1, a.map(|a| &a.b1[..]), bias_decay, lr, t);
            mw2.step(&mut net.w2, &gw2, a.map(|a| &a.w2[..]), opts.decay, lr, t);
            mb2.step(&mut net.b2, &gb2, a.map(|a| &a.b2[..]), bias_decay, lr, t);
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
            if since_best >= opts.patience {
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
