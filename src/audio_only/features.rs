//! The streaming MFCC front end: pre-emphasis, Hamming window, realfft power spectrum, mel
//! filterbank, log, DCT-II; a running speech level; causal cepstral mean normalisation.
//! Allocated once in [`FrontEnd::new`]; [`FrontEnd::push`] never allocates.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};

/// Cepstral coefficients kept (c1…c12; c0 is dropped).
pub(crate) const CEPS: usize = 12;
/// Per-frame vector: c1…c12, then the frame's level relative to the running speech level (/10 dB).
pub(crate) const BASE: usize = CEPS + 1;
/// Frame offsets stacked into the feature vector of frame `t` (in order).
pub(crate) const OFFSETS: [i32; 5] = [-4, -2, 0, 2, 4];
/// Largest backward offset, frames.
const BACK: usize = 4;
/// Lookahead of the stacked features (the largest forward offset), frames.
pub(crate) const CONTEXT: usize = 4;
/// Stacked feature vector length.
pub(crate) const DIM: usize = OFFSETS.len() * BASE;
/// Index of the centre block (offset 0).
pub(crate) const CENTRE: usize = {
    let mut i = 0;
    while OFFSETS[i] != 0 {
        i += 1;
    }
    i * BASE
};
const STACK: usize = BACK + CONTEXT + 1;

/// Whether stacked index `i` is a cepstral coefficient (normalised by the running mean).
pub(crate) const fn is_cep(i: usize) -> bool {
    i % BASE < CEPS
}
const MEL_BANDS: usize = 26;
const MEL_LOW_HZ: f32 = 100.0;
const MEL_HIGH_HZ: f32 = 7_600.0;
const PRE_EMPHASIS: f32 = 0.97;
/// Frames of speech over which the cepstral mean runs (an exponential window of about 3 s).
const CMN_FRAMES: f32 = 300.0;
/// Weight of the prior mean, in frames.
const CMN_PRIOR_FRAMES: f32 = 150.0;
/// Frames quieter than the speech level by this much are silence.
pub(crate) const SILENCE_BELOW_LEVEL_DB: f32 = 30.0;
/// Frames quieter than this (dBFS) are silence whatever the level.
pub(crate) const SILENCE_FLOOR_DB: f32 = -65.0;
/// The initial speech level (dBFS).
pub(crate) const LEVEL_PRIOR_DB: f32 = -20.0;

/// One analysed frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Features {
    /// Raw (un-normalised) features.
    pub raw: [f32; DIM],
    /// Features after cepstral mean normalisation (the level entry is left as is).
    pub normalised: [f32; DIM],
    /// RMS of the window in dBFS (floored at −120).
    pub rms_db: f32,
    /// Running speech level after this frame, dBFS.
    pub level_db: f32,
    /// Whether the frame counts as speech (not silence).
    pub speech: bool,
}

pub(crate) struct FrontEnd {
    window_len: usize,
    hop: usize,
    ring: Vec<f32>,
    pos: usize,
    pushed: u64,
    next_emit: u64,
    hamming: Vec<f32>,
    fft: Arc<dyn RealToComplex<f32>>,
    fft_in: Vec<f32>,
    fft_out: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
    /// Per mel band: first bin and weights.
    mel_start: [usize; MEL_BANDS],
    mel_weights: Vec<Vec<f32>>,
    dct: [[f32; MEL_BANDS]; CEPS],
    mean: [f32; BASE],
    mean_frames: f32,
    /// The cepstral mean stays at its prior (calibration takes of one mouth shape each).
    frozen: bool,
    level_db: f32,
    /// The last `STACK` per-frame analyses, by frame number modulo `STACK`.
    recent: [Base; STACK],
    frames: u64,
}

#[derive(Clone, Copy, Debug)]
struct Base {
    raw: [f32; BASE],
    normalised: [f32; BASE],
    rms_db: f32,
    level_db: f32,
    speech: bool,
}

const SILENT: Base = Base {
    raw: [0.0; BASE],
    normalised: [0.0; BASE],
    rms_db: -120.0,
    level_db: LEVEL_PRIOR_DB,
    speech: false,
};

fn mel(hz: f32) -> f32 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn hz(mel: f32) -> f32 {
    700.0 * (10f32.powf(mel / 2595.0) - 1.0)
}

impl FrontEnd {
    pub(crate) fn new(
        sample_rate: u32,
        window_s: f32,
        hop_s: f32,
        prior_mean: &[f32; BASE],
        level_db: f32,
    ) -> Self {
        let rate = sample_rate as f32;
        let window_len = ((window_s * rate).round() as usize).max(16);
        let hop = ((hop_s * rate).round() as usize).max(1);
        let n_fft = window_len.next_power_of_two();
        let mut planner = RealFftPlanner::<f32>::new();
        let fft = planner.plan_fft_forward(n_fft);
        let fft_in = fft.make_input_vec();
        let fft_out = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        let hamming = (0..window_len)
            .map(|i| 0.54 - 0.46 * (2.0 * std::f32::consts::PI * i as f32 / (window_len - 1) as f32).cos())
            .collect();
        let high = MEL_HIGH_HZ.min(0.475 * rate);
        let (lo, hi) = (mel(MEL_LOW_HZ), mel(high));
        let edges: Vec<f32> = (0..MEL_BANDS + 2)
            .map(|i| hz(lo + (hi - lo) * i as f32 / (MEL_BANDS + 1) as f32) * n_fft as f32 / rate)
            .collect();
        let bins = n_fft / 2 + 1;
        let mut mel_start = [0usize; MEL_BANDS];
        let mut mel_weights = Vec::with_capacity(MEL_BANDS);
        for b in 0..MEL_BANDS {
            let (l, c, r) = (edges[b], edges[b + 1], edges[b + 2]);
            let first = (l.floor() as usize + 1).min(bins - 1);
            let last = (r.ceil() as usize).min(bins - 1).max(first);
            let mut w = Vec::with_capacity(last - first + 1);
            for k in first..=last {
                let f = k as f32;
                let v = if f <= c {
                    (f - l) / (c - l).max(1e-6)
                } else {
                    (r - f) / (r - c).max(1e-6)
                };
                w.push(v.clamp(0.0, 1.0));
            }
            // A band narrower than a bin still gets its nearest bin.
            if w.iter().all(|&v| v == 0.0) {
                w.clear();
                w.push(1.0);
                mel_start[b] = (c.round() as usize).min(bins - 1);
            } else {
                mel_start[b] = first;
            }
            mel_weights.push(w);
        }
        let mut dct = [[0.0f32; MEL_BANDS]; CEPS];
        for (i, row) in dct.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (std::f32::consts::PI * (i + 1) as f32 * (j as f32 + 0.5) / MEL_BANDS as f32).cos()
                    * (2.0 / MEL_BANDS as f32).sqrt();
            }
        }
        let half = window_len / 2;
        FrontEnd {
            window_len,
            hop,
            ring: vec![0.0; window_len],
            pos: 0,
            pushed: 0,
            next_emit: (window_len - half) as u64,
            hamming,
            fft,
            fft_in,
            fft_out,
            scratch,
            mel_start,
            mel_weights,
            dct,
            mean: *prior_mean,
            mean_frames: CMN_PRIOR_FRAMES,
            frozen: false,
            level_db,
            recent: [SILENT; STACK],
            frames: 0,
        }
    }

    /// Keeps the cepstral mean at its prior from now on: a take of one held mouth shape would
    /// otherwise pull the running mean onto that shape and normalise it away.
    pub(crate) fn freeze_mean(&mut self) {
        self.frozen = true;
    }

    /// Forgets all input; the running mean and level restart from the given priors.
    pub(crate) fn reset(&mut self, prior_mean: &[f32; BASE], level_db: f32) {
        self.recent = [SILENT; STACK];
        self.frames = 0;
        self.ring.iter_mut().for_each(|v| *v = 0.0);
        self.pos = 0;
        self.pushed = 0;
        self.next_emit = (self.window_len - self.window_len / 2) as u64;
        self.mean = *prior_mean;
        self.mean_frames = CMN_PRIOR_FRAMES;
        self.level_db = level_db;
    }

    /// Copies `other`'s running state (not its fixed tables) into this front end, which must
    /// have been made with the same settings. No allocation.
    pub(crate) fn copy_state_from(&mut self, other: &FrontEnd) {
        if self.ring.len() == other.ring.len() {
            self.ring.copy_from_slice(&other.ring);
        }
        self.pos = other.pos;
        self.pushed = other.pushed;
        self.next_emit = other.next_emit;
        self.mean = other.mean;
        self.mean_frames = other.mean_frames;
        self.frozen = other.frozen;
        self.level_db = other.level_db;
        self.recent = other.recent;
        self.frames = other.frames;
    }

    /// Seconds from a frame's centre to the last sample its stacked features need.
    pub(crate) fn lookahead_s(&self, sample_rate: u32, hop_s: f32) -> f64 {
        (self.window_len - self.window_len / 2) as f64 / f64::from(sample_rate)
            + CONTEXT as f64 * f64::from(hop_s)
    }

    /// Feeds one sample; returns a frame when one completes.
    #[inline]
    pub(crate) fn push(&mut self, x: f32, cmn: bool) -> Option<Features> {
        let x = if x.is_finite() { x.clamp(-4.0, 4.0) } else { 0.0 };
        self.ring[self.pos] = x;
        self.pos = (self.pos + 1) % self.window_len;
        self.pushed += 1;
        if self.pushed < self.next_emit {
            return None;
        }
        self.next_emit += self.hop as u64;
        let b = self.frame(cmn);
        let k = self.frames;
        self.recent[(k % STACK as u64) as usize] = b;
        self.frames += 1;
        if k < CONTEXT as u64 {
            return None;
        }
        // Target frame t = k − C; blocks t + o for each offset o (clamped at frame 0).
        let t = k - CONTEXT as u64;
        let at = |o: i32| {
            let i = (t as i64 + i64::from(o)).max(0) as u64;
            &self.recent[(i % STACK as u64) as usize]
        };
        let centre = *at(0);
        let mut raw = [0.0f32; DIM];
        let mut normalised = [0.0f32; DIM];
        for (j, &o) in OFFSETS.iter().enumerate() {
            let blk = at(o);
            raw[j * BASE..(j + 1) * BASE].copy_from_slice(&blk.raw);
            normalised[j * BASE..(j + 1) * BASE].copy_from_slice(&blk.normalised);
        }
        Some(Features {
            raw,
            normalised,
            rms_db: centre.rms_db,
            level_db: centre.level_db,
            speech: centre.speech,
        })
    }

    fn frame(&mut self, cmn: bool) -> Base {
        let n = self.window_len;
        let mut energy = 0.0f64;
        let mut prev = self.ring[self.pos]; // oldest sample
        for i in 0..n {
            let s = self.ring[(self.pos + i) % n];
            energy += f64::from(s) * f64::from(s);
            let e = s - PRE_EMPHASIS * prev;
            prev = s;
            self.fft_in[i] = e * self.hamming[i];
        }
        for v in self.fft_in[n..].iter_mut() {
            *v = 0.0;
        }
        let rms_db = (10.0 * ((energy / n as f64) + 1e-12).log10()).max(-120.0) as f32;
        if self
            .fft
            .process_with_scratch(&mut self.fft_in, &mut self.fft_out, &mut self.scratch)
            .is_err()
        {
            self.fft_out.iter_mut().for_each(|c| *c = Complex::new(0.0, 0.0));
        }
        let mut logmel = [0.0f32; MEL_BANDS];
        for (b, lm) in logmel.iter_mut().enumerate() {
            let start = self.mel_start[b];
            let mut acc = 0.0f32;
            for (k, w) in self.mel_weights[b].iter().enumerate() {
                if let Some(c) = self.fft_out.get(start + k) {
                    acc += w * c.norm_sqr();
                }
            }
            *lm = (acc + 1e-10).ln();
        }
        let mut raw = [0.0f32; BASE];
        for (i, row) in self.dct.iter().enumerate() {
            raw[i] = row.iter().zip(&logmel).map(|(a, b)| a * b).sum::<f32>();
        }
        // Running speech level: quick to rise, slow to fall, frozen in silence.
        let speech_like = rms_db > (self.level_db - SILENCE_BELOW_LEVEL_DB).max(SILENCE_FLOOR_DB);
        if rms_db > self.level_db {
            self.level_db += 0.1 * (rms_db - self.level_db);
        } else if speech_like {
            self.level_db += 0.005 * (rms_db - self.level_db);
        }
        let speech = rms_db > (self.level_db - SILENCE_BELOW_LEVEL_DB).max(SILENCE_FLOOR_DB);
        raw[CEPS] = ((rms_db - self.level_db) / 10.0).max(-SILENCE_BELOW_LEVEL_DB / 10.0 - 1.0);
        if speech && !self.frozen && raw.iter().all(|v| v.is_finite()) {
            self.mean_frames = (self.mean_frames + 1.0).min(CMN_FRAMES);
            let a = 1.0 / self.mean_frames;
            for (m, r) in self.mean.iter_mut().zip(&raw).take(CEPS) {
                *m += a * (r - *m);
            }
        }
        let mut normalised = raw;
        if cmn {
            for (v, m) in normalised.iter_mut().zip(&self.mean).take(CEPS) {
                *v -= m;
            }
        }
        for v in normalised.iter_mut().chain(raw.iter_mut()) {
            if !v.is_finite() {
                *v = 0.0;
            }
        }
        Base {
            raw,
            normalised,
            rms_db,
            level_db: self.level_db,
            speech,
        }
    }
}
