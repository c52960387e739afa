//! The period detector: YIN's cumulative-mean-normalised difference (de Cheveigné & Kawahara
//! 2002) computed through an FFT autocorrelation on the decimated signal.
//!
//! The difference function uses the shrinking ("type II") window of the whole segment, so one
//! forward and one inverse FFT per hop suffice; each lag's sum is divided by its number of
//! terms, which removes the bias toward long lags that the shrinking window would otherwise add.
//!
//! The autocorrelation of the real segment runs on complex FFTs of half its padded length: the
//! segment is packed two samples per complex value, and one fused pass turns the packed
//! spectrum into |X|² and packs that for the inverse (the textbook two-for-one real FFT, with
//! the power spectrum taken between the halves), so no separate real-FFT post- and
//! pre-processing passes run.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

mod choice;
mod path;
mod refine;

pub(crate) use choice::LagParams;
pub(crate) use path::unconfirmed_jump;

/// The result for one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PeriodEstimate {
    /// Estimated F0 in Hz (meaningful only when `aperiodicity` is low).
    pub f0_hz: f32,
    /// The normalised difference at the chosen lag: 0 for a perfectly periodic segment,
    /// about 1 for noise. Like `strength` and `strength_at_double`, on the full window at the
    /// lag YIN chose there, not recomputed for the refined period: after the refinement's octave
    /// switch ([`PeriodDetector::estimate`]'s `refine`) `f0_hz` is about half or twice the F0 of
    /// that lag, and this and `strength` still describe the lag before the switch.
    pub aperiodicity: f32,
    /// The normalised autocorrelation at the chosen lag, `2·Σ x[j]·x[j+τ] / (Σ x[j]² + Σ x[j+τ]²)`
    /// over the overlapping parts: 1 for a perfectly periodic segment, about 0 for noise. Unlike
    /// `aperiodicity` it does not fall when part of the segment is silent, nor with a change of
    /// amplitude (onsets, offsets, shimmer). At an onset whose choice took half of a higher
    /// peak beyond the ordinary submultiple tolerance, confirmed by an odd multiple, that
    /// peak's (the window correlates at twice the period; [`LagParams::onset_half_tolerance`]).
    pub strength: f32,
    /// The same at twice the chosen lag (twice the switched period after an octave switch; 1
    /// when that lies beyond the longest lag): a periodic
    /// segment scores there about as high as at the period, narrow-band noise (a formant
    /// ringing, /h/, fricatives) much lower.
    pub strength_at_double: f32,
    /// The normalised autocorrelation on the refinement's short centred window at the minimum
    /// its walk found: near the full window's period, or at the switched period after an octave
    /// switch. Set also when the refinement was rejected (the short window correlated less than
    /// `strength`; `f0_hz` is then the full window's, or its octave switch's). 0 when the walk found no minimum within
    /// its reach or the window did not fit.
    pub local_strength: f32,
    /// At an onset, `strength` with the window's rise in level divided out: where no previous
    /// F0 was given and the overlapping part after the lag carries at least [`ONSET_RISE`]
    /// times the energy of the part before it (`Eb ≥ 4·Ea`, 6 dB), `strength·(Ea + Eb) /
    /// (2·√(Ea·Eb))`, else 0. The normalised autocorrelation of a periodic signal whose level
    /// differs by that ratio between the two parts is at most `2·√(Ea·Eb) / (Ea + Eb)`: a
    /// voice's onset ramp holds a low voice's first frames under the onset strength (a 64 Hz
    /// voice ramping up over 20 ms: 0.53, the two parts' energies 1 : 7.4), however periodic it is.
    /// The factor is capped at 1.6 (`MAX_RISE_FACTOR`). A level that falls (a ringing decaying,
    /// an offset) is not divided out.
    pub rising_strength: f32,
}

/// Preallocated YIN state for segments of a fixed length.
pub(crate) struct PeriodDetector {
    rate: f32,
    tau_min: usize,
    tau_max: usize,
    segment_len: usize,
    lag_params: LagParams,
    /// Complex FFTs of half the padded length `n`.
    forward: Arc<dyn Fft<f32>>,
    inverse: Arc<dyn Fft<f32>>,
    /// The packed segment, then the packed power spectrum (both FFTs' input).
    packed: Vec<Complex<f32>>,
    /// Both FFTs' output.
    spectrum: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
    /// `(cos, sin)` of `2πk/n` for `k ≤ n/4`: the split between the packed halves.
    twiddles: Vec<(f32, f32)>,
    /// The same for `0 < k < n/4`, one array each (lane-wise).
    cos: Vec<f32>,
    sin: Vec<f32>,
    /// The fused pass's working lanes.
    lanes: Lanes,
    /// `1/(4n)`: the unnormalised inverse and the packing's factor 4.
    scale: f64,
    /// The autocorrelation, lags `0..=tau_max` (unscaled; the length rounded up to even, one or
    /// two spare lags).
    autocorr: Vec<f32>,
    /// `1/(len − τ)`: each lag's number of terms, inverted once.
    inv_terms: Vec<f64>,
    /// `τ` as `f64`, per lag.
    taus: Vec<f64>,
    /// The energy of the two overlapping parts per lag (a serial chain, so a pass of its own).
    energies: Vec<f64>,
    /// The two squares the energy loses per lag (working space).
    lost: Vec<f64>,
    /// YIN's difference per lag, divided by its number of terms, lags `1..=running_upto`.
    diffs: Vec<f64>,
    /// Running sum of `diffs` (YIN's cumulative mean, times τ), lags `1..=running_upto`. It
    /// and the normalised difference `diffs·τ / running` are taken only as far as the lags the
    /// choice looks at ([`Self::cmndf`]).
    running: Vec<f32>,
    /// The last lag in `running`, and `diffs` summed (in f64) up to it.
    running_upto: usize,
    running_sum: f64,
    /// The normalised autocorrelation per lag (see [`PeriodEstimate::strength`]).
    nacf: Vec<f32>,
    /// 1 where lag `tau_min + i` is an interior peak of `nacf` (working space of
    /// [`Self::choose_lag`]).
    peak_flags: Vec<u32>,
    /// How many calls in a row, up to the last, gave an F0 within a quarter octave of their
    /// `prev_f0_hz` (0 after a call without one): the contour the next choice continues.
    /// [`Self::continuity_hint`] sets it back to [`Self::run_before`] where it resumes a
    /// contour from before a jump.
    contour_run: u32,
    /// The run the last call started from ([`Self::continuity_hint`]).
    run_before: u32,
    /// Whether the last call's choice halved a higher peak at an onset, confirmed by an odd
    /// multiple (`halved_strength`): the next call's choice then counts as on a steady contour
    /// (the jump costs of [`Self::choose_lag`] apply), as the same aspiration lifts the
    /// multiples of the frame after the onset.
    halved_before: bool,
    /// `halved_before` as the current call found it ([`Self::choose_lag`] reads it).
    after_half: bool,
    /// The highest peak of `nacf` within a quarter octave of the last call's `prev_f0_hz` (the
    /// hint: the previous frame's F0, or after a jump the F0 decided before it)
    /// ([`Self::choose_lag`]'s working result; `None` without a previous F0 or a peak there).
    near_prev_lag: Option<usize>,
    /// Its F0, interpolated ([`Self::contour_f0_hz`]).
    contour_f0_hz: f32,
    /// The lag the last call's choice had before the contour's step moved it (`None` where
    /// the step kept it) ([`Self::choose_lag`]'s working result).
    free_lag: Option<usize>,
    /// That lag's estimate ([`Self::free_estimate`]).
    free_estimate: Option<PeriodEstimate>,
    /// The strength of the peak that the last call's choice halved at an onset beyond the
    /// ordinary submultiple tolerance ([`Self::choose_lag`]), `None` where it did not.
    halved_strength: Option<f32>,
}

/// Smallest multiple of 16 of the form 2^a·3^b·5^c that is ≥ n: realfft transforms these
/// fastest (the factor 16 lets RustFFT use its SIMD radix-4 butterflies; 480 beats 450).
fn fft_friendly(n: usize) -> usize {
    let mut m = n.max(16).div_ceil(16) * 16;
    loop {
        let mut k = m;
        for p in [2, 3, 5] {
            while k % p == 0 {
                k /= p;
            }
        }
        if k == 1 {
            return m;
        }
        m += 16;
    }
}

/// The FFT length for `n` points: the next power of two when it is at most 10 % longer than
/// [`fft_friendly`]'s, else that. The transforms run on `n/2` complex points, and RustFFT's
/// power-of-two ones up to 512 points are single AVX butterflies, fewer instructions than its
/// mixed radices on fewer points (at 16 kHz, n = 512 instead of 480: two 256-point complex FFTs
/// instead of 240-point ones, the bake bench's instructions −2.3 %).
fn fft_len(n: usize) -> usize {
    let smooth = fft_friendly(n);
    let pow2 = n.max(16).next_power_of_two();
    if pow2 * 10 <= smooth * 11 {
        pow2
    } else {
        smooth
    }
}

/// Σ of `xs`, in four independent lanes (no serial add chain).
fn sum_f64(xs: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let chunks = xs.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l += x;
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// The fused pass's lanes: for `0 < k < n/4`, the real and imaginary parts of `Z[k]` and
/// `Z[h−k]`, then of `Y[k]` and `Y[h−k]`.
struct Lanes {
    kr: Vec<f32>,
    ki: Vec<f32>,
    jr: Vec<f32>,
    ji: Vec<f32>,
}

/// `(p + q, p − q)` with `p = 4|X[k]|²`, `q = 4|X[h−k]|²`, from the packed spectrum's
/// `Z[k]`, `Z[h−k]` and `(c, s)` of `2πk/n`: 2E = Z[k] + conj Z[h−k], 2O = −i(Z[k] − conj
/// Z[h−k]), Q = W^k·2O with W^k = c − i·s, p = |2E + Q|², q = |2E − Q|².
#[inline(always)]
fn split_powers(zk: Complex<f32>, zj: Complex<f32>, c: f32, s: f32) -> (f32, f32) {
    let (ar, ai) = (zk.re + zj.re, zk.im - zj.im);
    let (br, bi) = (zk.im + zj.im, zj.re - zk.re);
    let (qr, qi) = (c * br + s * bi, c * bi - s * br);
    let (pr, pi) = (ar + qr, ai + qi);
    let (mr, mi) = (ar - qr, ai - qi);
    let p = pr * pr + pi * pi;
    let q = mr * mr + mi * mi;
    (p + q, p - q)
}

impl PeriodDetector {
    /// `rate` is the decimated sample rate; lags cover `fmin..=fmax`.
    pub(crate) fn new(rate: f32, fmin_hz: f32, fmax_hz: f32, lag_params: LagParams) -> Self {
        let tau_min = ((rate / fmax_hz).floor() as usize).max(2);
        let tau_max = ((rate / fmin_hz).ceil() as usize).max(tau_min + 2);
        let segment_len = 2 * tau_max;
        // Linear (not circular) correlation up to lag tau_max needs len + tau_max + 1 points.
        let n = fft_len(segment_len + tau_max + 1);
        let half = n / 2;
        let mut planner = FftPlanner::<f32>::new();
        let forward = planner.plan_fft_forward(half);
        let inverse = planner.plan_fft_inverse(half);
        let scratch_len = forward
            .get_outofplace_scratch_len()
            .max(inverse.get_outofplace_scratch_len());
        let twiddles: Vec<(f32, f32)> = (0..=half / 2)
            .map(|k| {
                let theta = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                (theta.cos() as f32, theta.sin() as f32)
            })
            .collect();
        let inner = twiddles.get(1..half / 2).unwrap_or_default();
        let cos: Vec<f32> = inner.iter().map(|&(c, _)| c).collect();
        let sin: Vec<f32> = inner.iter().map(|&(_, s)| s).collect();
        let lanes = Lanes {
            kr: vec![0.0; inner.len()],
            ki: vec![0.0; inner.len()],
            jr: vec![0.0; inner.len()],
            ji: vec![0.0; inner.len()],
        };
        Self {
            rate,
            tau_min,
            tau_max,
            segment_len,
            lag_params,
            forward,
            inverse,
            packed: vec![Complex::new(0.0, 0.0); half],
            spectrum: vec![Complex::new(0.0, 0.0); half],
            scratch: vec![Complex::new(0.0, 0.0); scratch_len],
            twiddles,
            cos,
            sin,
            lanes,
            scale: 1.0 / (4.0 * n as f64),
            autocorr: vec![0.0; (tau_max + 2).next_multiple_of(2)],
            inv_terms: (0..=tau_max)
                .map(|tau| 1.0 / (segment_len - tau) as f64)
                .collect(),
            taus: (0..=tau_max).map(|tau| tau as f64).collect(),
            energies: vec![0.0; tau_max + 2],
            lost: vec![0.0; tau_max],
            diffs: vec![0.0; tau_max + 2],
            running: vec![0.0; tau_max + 2],
            running_upto: 0,
            running_sum: 0.0,
            nacf: vec![0.0; tau_max + 2],
            peak_flags: vec![0; tau_max + 2],
            contour_run: 0,
            run_before: 0,
            halved_before: false,
            after_half: false,
            near_prev_lag: None,
            contour_f0_hz: 0.0,
            free_lag: None,
            free_estimate: None,
            halved_strength: None,
        }
    }

    /// The state carried from one call to the next (the steady contour's run, and the one the
    /// last call started from), copied from
    /// `other`, a detector of the same configuration: a scratch analyzer's frames then match
    /// the stream's.
    pub(crate) fn copy_state_from(&mut self, other: &PeriodDetector) {
        self.contour_run = other.contour_run;
        self.run_before = other.run_before;
        self.halved_before = other.halved_before;
    }

    /// Forgets the contour, as after [`Self::new`].
    pub(crate) fn reset(&mut self) {
        self.contour_run = 0;
        self.run_before = 0;
        self.halved_before = false;
    }

    /// `4n · r(τ)` for `τ ≤ tau_max` into `autocorr`, where `r(τ) = Σ x[j]·x[j+τ]` over the
    /// segment. Two complex FFTs of `n/2` points and one fused pass between them.
    fn autocorrelate(&mut self, segment: &[f32]) {
        let half = self.packed.len();
        // z[m] = x[2m] + i·x[2m+1], zero-padded.
        let pairs = segment.chunks_exact(2);
        let odd_tail = pairs.remainder().first().copied();
        let mut filled = 0;
        for (z, pair) in self.packed.iter_mut().zip(pairs) {
            *z = Complex::new(pair[0], pair[1]);
            filled += 1;
        }
        if let (Some(x), Some(z)) = (odd_tail, self.packed.get_mut(filled)) {
            *z = Complex::new(x, 0.0);
            filled += 1;
        }
        if let Some(pad) = self.packed.get_mut(filled..) {
            pad.fill(Complex::new(0.0, 0.0));
        }
        self.forward
            .process_outofplace_with_scratch(&mut self.packed, &mut self.spectrum, &mut self.scratch);

        // With Z the packed spectrum and W = e^(−2πi/n): 2E[k] = Z[k] + conj Z[h−k] (even
        // samples), 2O[k] = −i(Z[k] − conj Z[h−k]) (odd samples), X[k] = E + W^k·O and
        // X[h−k] = conj(E − W^k·O). Their powers p = 4|X[k]|², q = 4|X[h−k]|² pack for the
        // inverse as Y[k] = (p + q) + i(p − q)·e^(2πik/n) and Y[h−k] = (p + q) + i(p − q)·W^k,
        // whose inverse FFT is 4n·(r[2m] + i·r[2m+1]).
        let quarter = half / 2;
        let (spectrum, packed) = (&self.spectrum, &mut self.packed);
        // k = 0 pairs with itself (Z[h] ≡ Z[0]), and so does k = h/2.
        for k in [0, quarter] {
            let (Some(&z), Some(&(c, s))) = (spectrum.get(k), self.twiddles.get(k)) else {
                continue;
            };
            let (sum, diff) = split_powers(z, z, c, s);
            if let Some(y) = packed.get_mut(k) {
                *y = Complex::new(sum - diff * s, diff * c);
            }
        }
        // 0 < k < h/2 with j = h − k: gathered into lanes (Z[j] reversed, so lane i holds the
        // pair (k, j) = (1 + i, h − 1 − i)), computed lane-wise (it vectorises), scattered back.
        let (Some(lo_z), Some(hi_z)) = (spectrum.get(1..quarter), spectrum.get(quarter + 1..)) else {
            return;
        };
        // Indexed over slices cut to one length (zips of five or more iterators do not
        // vectorise; neither does one loop over the interleaved, reversed pairs).
        let lanes = &mut self.lanes;
        let m = lanes.kr.len();
        let (Some(kr), Some(ki), Some(jr), Some(ji), Some(cos), Some(sin), Some(lo_z), Some(hi_z)) = (
            lanes.kr.get_mut(..m),
            lanes.ki.get_mut(..m),
            lanes.jr.get_mut(..m),
            lanes.ji.get_mut(..m),
            self.cos.get(..m),
            self.sin.get(..m),
            lo_z.get(..m),
            hi_z.get(..m),
        ) else {
            return;
        };
        for i in 0..m {
            (kr[i], ki[i]) = (lo_z[i].re, lo_z[i].im);
        }
        for i in 0..m {
            let zj = hi_z[m - 1 - i];
            (jr[i], ji[i]) = (zj.re, zj.im);
        }
        for i in 0..m {
            let (c, s) = (cos[i], sin[i]);
            let (sum, diff) = split_powers(Complex::new(kr[i], ki[i]), Complex::new(jr[i], ji[i]), c, s);
            // Y[k] into (kr, ki), Y[j] into (jr, ji).
            (kr[i], ki[i], jr[i], ji[i]) = (sum - diff * s, diff * c, sum + diff * s, diff * c);
        }
        let (lo_y, hi_y) = packed.split_at_mut(quarter + 1);
        let (Some(lo_y), Some(hi_y)) = (lo_y.get_mut(1..=m), hi_y.get_mut(..m)) else {
            return;
        };
        for i in 0..m {
            lo_y[i] = Complex::new(kr[i], ki[i]);
        }
        for i in 0..m {
            hi_y[m - 1 - i] = Complex::new(jr[i], ji[i]);
        }
        self.inverse
            .process_outofplace_with_scratch(&mut self.packed, &mut self.spectrum, &mut self.scratch);
        // `autocorr` has an even length.
        for (pair, y) in self.autocorr.chunks_exact_mut(2).zip(&self.spectrum) {
            pair.copy_from_slice(&[y.re, y.im]);
        }
    }

    /// Samples per segment (at the decimated rate): two periods of `fmin`.
    pub(crate) fn segment_len(&self) -> usize {
        self.segment_len
    }

    /// Estimates the period of `segment` (exactly [`Self::segment_len`] samples), preferring a
    /// period near `prev_f0_hz` (the previous frame's F0, 0 when it was unvoiced). No allocation.
    // Not inlined: one call per hop, and profiles then show the detector on its own.
    #[inline(never)]
    pub(crate) fn estimate(&mut self, segment: &[f32], prev_f0_hz: f32) -> PeriodEstimate {
        let len = self.segment_len;
        let unvoiced = PeriodEstimate {
            f0_hz: 0.0,
            aperiodicity: 1.0,
            strength: 0.0,
            strength_at_double: 0.0,
            local_strength: 0.0,
            rising_strength: 0.0,
        };
        let run = std::mem::take(&mut self.contour_run);
        self.run_before = run;
        self.near_prev_lag = None;
        self.contour_f0_hz = 0.0;
        self.free_lag = None;
        self.free_estimate = None;
        self.halved_strength = None;
        self.after_half = std::mem::take(&mut self.halved_before);
        let Some(segment) = segment.get(..len) else {
            return unvoiced;
        };

        // The two squares the overlapping parts' energy loses per lag (the segment is two
        // longest lags long, so they are every sample's square once, and their sum the
        // segment's energy).
        let tau_max = self.tau_max;
        debug_assert_eq!(len, 2 * tau_max, "the energy below relies on it");
        let (Some(lost), Some(head), Some(tail)) = (
            self.lost.get_mut(..tau_max),
            segment.get(..tau_max),
            segment.get(len - tau_max..),
        ) else {
            return unvoiced;
        };
        // Indexed over slices cut to one length, so the bounds checks go and the pass
        // vectorises (a zip with a reversed iterator does not).
        let n = tau_max;
        let (lost, head, tail) = (&mut lost[..n], &head[..n], &tail[..n]);
        for i in 0..n {
            let (a, b) = (f64::from(head[i]), f64::from(tail[n - 1 - i]));
            lost[i] = a * a + b * b;
        }
        let total = sum_f64(lost);
        if total <= 1e-12 {
            return unvoiced;
        }

        // Autocorrelation r(τ) = Σ x[j]·x[j+τ] through |FFT|².
        self.autocorrelate(segment);
        // `2·scale`: doubling is exact, so `r·(2·scale)` has the bits of `2·r·scale`.
        let scale2 = 2.0 * self.scale;

        // Per lag, the energy of the two overlapping parts (a serial chain, so a pass of its
        // own) and the normalised autocorrelation. YIN's difference d(τ)/terms (step 2 with the
        // bias removed) and its running sum are taken only as far as the choice reads
        // ([`Self::cmndf`]). The chain and the difference stay in f64.
        let (Some(r), Some(energies), Some(nacf), Some(lost)) = (
            self.autocorr.get(1..=tau_max),
            self.energies.get_mut(1..=tau_max),
            self.nacf.get_mut(1..=tau_max),
            self.lost.get(..tau_max),
        ) else {
            return unvoiced;
        };
        let (r, energies, nacf, lost) = (&r[..n], &mut energies[..n], &mut nacf[..n], &lost[..n]);
        let mut energy = 2.0 * total;
        for (en, &l) in energies.iter_mut().zip(lost.iter()) {
            energy -= l;
            *en = energy;
        }
        for i in 0..n {
            let (corr, en) = ((f64::from(r[i]) * scale2) as f32, energies[i] as f32);
            // Divided unconditionally, then selected: a division under the branch does not
            // vectorise.
            let q = corr / en;
            nacf[i] = if en > 0.0 { q } else { 0.0 };
        }
        self.running_upto = 0;
        self.running_sum = 0.0;

        let Some(chosen) = self.choose_lag(prev_f0_hz, run) else {
            return unvoiced;
        };
        if let Some(t) = self.near_prev_lag {
            self.contour_f0_hz = self.rate / self.peak_lag(t);
        }
        if let Some(t) = self.free_lag {
            self.free_estimate = Some(self.lag_estimate(t));
        }
        // The local minimum of the normalised difference next to the chosen peak.
        let mut best = chosen;
        while best > self.tau_min && self.cmndf(best - 1) < self.cmndf(best) {
            best -= 1;
        }
        while best < self.tau_max && self.cmndf(best + 1) < self.cmndf(best) {
            best += 1;
        }

        // Parabolic interpolation around the minimum (YIN step 5).
        let y0 = self.cmndf(best);
        let mut period = best as f32;
        if best > 1 && best < self.tau_max {
            let ym = self.cmndf(best - 1);
            let yp = self.cmndf(best + 1);
            let denom = ym - 2.0 * y0 + yp;
            if denom > 1e-9 {
                period += (0.5 * (ym - yp) / denom).clamp(-1.0, 1.0);
            }
        }
        // The strength at the period: the best of the lag and its neighbours (the true period
        // lies between two lags).
        let strength = self.nacf[best - 1..=(best + 1).min(self.tau_max)]
            .iter()
            .fold(-1.0f32, |m, &v| m.max(v));
        let rising_strength = if prev_f0_hz > 0.0 {
            0.0
        } else {
            rising_strength(segment, best, strength)
        };
        let (period, local_strength) = self.refine(segment, period, prev_f0_hz, strength);
        // Twice the period the refinement settled on: after an octave switch, twice the full
        // window's lag would be the new period itself (or half of it).
        let lag = if (period / best as f32 - 1.0).abs() > 0.25 {
            period.round() as usize
        } else {
            best
        };
        let double = 2 * lag;
        let strength_at_double = self
            .nacf
            .get(double - 1..=(double + 1).min(self.tau_max))
            .filter(|_| double < self.tau_max)
            .map_or(1.0, |near| near.iter().fold(-1.0f32, |m, &v| m.max(v)));
        let strength = self.voicing_strength(strength);
        let f0_hz = self.rate / period;
        if prev_f0_hz > 0.0 && (f0_hz / prev_f0_hz).log2().abs() <= NEAR_OCTAVES {
            self.contour_run = run.saturating_add(1);
        }
        self.halved_before = self.halved_strength.is_some();
        PeriodEstimate {
            f0_hz,
            aperiodicity: y0.clamp(0.0, 1.0),
            strength: strength.clamp(0.0, 1.0),
            strength_at_double: strength_at_double.clamp(0.0, 1.0),
            local_strength: local_strength.clamp(0.0, 1.0),
            rising_strength: rising_strength.clamp(0.0, 1.0),
        }
    }

    /// The strength the last call reports for the period whose own peak correlates at
    /// `strength`: at an onset whose choice halved a higher peak beyond the ordinary
    /// submultiple tolerance, with an odd multiple to confirm the half
    /// ([`LagParams::onset_half_tolerance`]), that peak's (the window correlates at twice the
    /// period, where aspiration lifts it over the period itself).
    fn voicing_strength(&self, strength: f32) -> f32 {
        self.halved_strength.map_or(strength, |h| strength.max(h))
    }

    /// The estimate of the full window's peak at lag `t` as it stands, without the refinement:
    /// its F0, the normalised difference at the local minimum next to it, the strength at it
    /// and at twice it (the short window's strength 0).
    fn lag_estimate(&mut self, t: usize) -> PeriodEstimate {
        let mut best = t;
        while best > self.tau_min && self.cmndf(best - 1) < self.cmndf(best) {
            best -= 1;
        }
        while best < self.tau_max && self.cmndf(best + 1) < self.cmndf(best) {
            best += 1;
        }
        let aperiodicity = self.cmndf(best).clamp(0.0, 1.0);
        let tau_max = self.tau_max;
        let near = |nacf: &[f32], at: usize| {
            nacf.get(at.saturating_sub(1)..=(at + 1).min(tau_max))
                .map_or(0.0, |v| v.iter().fold(-1.0f32, |m, &x| m.max(x)))
        };
        let double = 2 * best;
        PeriodEstimate {
            f0_hz: self.rate / self.peak_lag(t),
            aperiodicity,
            strength: near(&self.nacf, best).clamp(0.0, 1.0),
            strength_at_double: if double < self.tau_max {
                near(&self.nacf, double).clamp(0.0, 1.0)
            } else {
                1.0
            },
            local_strength: 0.0,
            rising_strength: 0.0,
        }
    }

    /// The estimate the last call would have given at its choice before the contour's step
    /// moved it to the peak near the previous F0 (the full window's, [`Self::lag_estimate`]),
    /// `None` where the step kept the choice: whether the frame is anything like voice does
    /// not depend on which period the contour prefers.
    pub(crate) fn free_estimate(&self) -> Option<PeriodEstimate> {
        self.free_estimate
    }

    /// The lag of the autocorrelation peak at integer lag `t`, interpolated by the parabola
    /// through it and its neighbours (at most half a lag away).
    fn peak_lag(&self, t: usize) -> f32 {
        let at = |tau: usize| self.nacf.get(tau).copied().unwrap_or(0.0);
        let (a, b, c) = (at(t - 1), at(t), at(t + 1));
        let denom = a - 2.0 * b + c;
        let shift = if denom < -1e-9 {
            (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        t as f32 + shift
    }

    /// The F0 of the highest autocorrelation peak within a quarter octave of the last call's
    /// `prev_f0_hz` (its lag interpolated on the full window's autocorrelation), 0 when that
    /// call had no previous F0 or found no peak there: the contour's candidate, which
    /// [`unconfirmed_jump`] puts back where the chosen period jumped away and the next frame
    /// does not follow.
    pub(crate) fn contour_f0_hz(&self) -> f32 {
        self.contour_f0_hz
    }

    /// YIN's cumulative-mean-normalised difference at lag `tau` (step 3): `d(τ)·τ / Σ_{k≤τ} d(k)`,
    /// 1 where the sum is 0 or `tau` is out of range. Extends the running sum as far as `tau`
    /// (and a few lags on: the walk to the local minimum asks for one lag at a time).
    #[inline(always)]
    fn cmndf(&mut self, tau: usize) -> f32 {
        if tau == 0 || tau > self.tau_max {
            return 1.0;
        }
        if tau > self.running_upto {
            self.extend_running(tau);
        }
        match (self.diffs.get(tau), self.taus.get(tau), self.running.get(tau)) {
            (Some(&d), Some(&t), Some(&run)) if run > 0.0 => (d * t) as f32 / run,
            _ => 1.0,
        }
    }

    /// YIN's difference and its running sum from `running_upto + 1` to `tau` and seven lags
    /// on (not past `tau_max`). Out of line: [`Self::cmndf`] mostly reads lags already summed.
    #[inline(never)]
    fn extend_running(&mut self, tau: usize) {
        let upto = (tau + 7).min(self.tau_max);
        let from = self.running_upto + 1;
        if let (Some(r), Some(energies), Some(inv), Some(diffs), Some(running)) = (
            self.autocorr.get(from..=upto),
            self.energies.get(from..=upto),
            self.inv_terms.get(from..=upto),
            self.diffs.get_mut(from..=upto),
            self.running.get_mut(from..=upto),
        ) {
            let mut sum = self.running_sum;
            for ((((run, d), &r), &en), &inv) in running.iter_mut().zip(diffs).zip(r).zip(energies).zip(inv) {
                let c = 2.0 * f64::from(r) * self.scale;
                *d = ((en - c) * inv).max(0.0);
                sum += *d;
                *run = sum as f32;
            }
            self.running_sum = sum;
            self.running_upto = upto;
        }
    }
}

/// "Near the previous F0": within this many octaves.
const NEAR_OCTAVES: f32 = 0.25;

/// How much more energy the part of the window after the lag must carry than the part before
/// it for [`PeriodEstimate::rising_strength`] (4: 6 dB, twice the amplitude, an onset's ramp
/// rather than the fluctuation of an ongoing sound). `voicing_eval` (16 and 44.1 kHz, seeds
/// 1–3): 2 gains the same low male onsets but raised the low male sentences' false voiced
/// 4.3 → 4.5 % (1: 4.9 %, formant ringings at 280–320 Hz that a 1.04–1.07 factor lifted over
/// the onset strength); 8 lost one of the two low male onsets.
const ONSET_RISE: f32 = 4.0;

/// The most [`PeriodEstimate::rising_strength`] raises a strength: a window whose energy rises
/// more steeply than a voice's ramp (1 : 7.4 measured, a factor of 1.54; 1.6 is reached at
/// about 1 : 8.2) is a noise burst or a click's leading edge, not an onset whose correlation
/// its ramp alone held down.
const MAX_RISE_FACTOR: f32 = 1.6;

/// [`PeriodEstimate::rising_strength`] of `segment` at lag `lag`, given the `strength` there.
fn rising_strength(segment: &[f32], lag: usize, strength: f32) -> f32 {
    let len = segment.len();
    let (Some(before), Some(after)) = (segment.get(..len.saturating_sub(lag)), segment.get(lag..)) else {
        return 0.0;
    };
    let (ea, eb) = (refine::dot(before, before), refine::dot(after, after));
    if ea > 0.0 && eb >= ONSET_RISE * ea {
        strength * ((ea + eb) / (2.0 * (ea * eb).sqrt())).min(MAX_RISE_FACTOR)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests;
