//! The period detector: YIN's cumulative-mean-normalised difference (de Cheveigné & Kawahara
//! 2002) computed through a realfft autocorrelation on the decimated signal.
//!
//! The difference function uses the shrinking ("type II") window of the whole segment, so one
//! forward and one inverse FFT per hop suffice; each lag's sum is divided by its number of
//! terms, which removes the bias toward long lags that the shrinking window would otherwise add.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// The result for one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PeriodEstimate {
    /// Estimated F0 in Hz (meaningful only when `aperiodicity` is low).
    pub f0_hz: f32,
    /// The normalised difference at the chosen lag: 0 for a perfectly periodic segment,
    /// about 1 for noise.
    pub aperiodicity: f32,
}

/// Preallocated YIN state for segments of a fixed length.
pub(crate) struct PeriodDetector {
    rate: f32,
    tau_min: usize,
    tau_max: usize,
    segment_len: usize,
    threshold: f32,
    r2c: Arc<dyn RealToComplex<f32>>,
    c2r: Arc<dyn ComplexToReal<f32>>,
    time: Vec<f32>,
    spectrum: Vec<Complex<f32>>,
    scratch_forward: Vec<Complex<f32>>,
    scratch_inverse: Vec<Complex<f32>>,
    /// `1/(len − τ)`: each lag's number of terms, inverted once.
    inv_terms: Vec<f64>,
    /// Running sum of the per-lag differences (YIN's cumulative mean, times τ).
    running: Vec<f32>,
    cmndf: Vec<f32>,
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

/// Σ x² of `xs` in f64, in four independent lanes (no serial add chain).
fn sum_squares_f64(xs: &[f32]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let chunks = xs.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l += f64::from(x) * f64::from(x);
        }
    }
    let tail: f64 = tail.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

impl PeriodDetector {
    /// `rate` is the decimated sample rate; lags cover `fmin..=fmax`.
    pub(crate) fn new(rate: f32, fmin_hz: f32, fmax_hz: f32, threshold: f32) -> Self {
        let tau_min = ((rate / fmax_hz).floor() as usize).max(2);
        let tau_max = ((rate / fmin_hz).ceil() as usize).max(tau_min + 2);
        let segment_len = 2 * tau_max;
        // Linear (not circular) correlation up to lag tau_max needs len + tau_max + 1 points.
        let n = fft_friendly(segment_len + tau_max + 1);
        let mut planner = RealFftPlanner::<f32>::new();
        let r2c = planner.plan_fft_forward(n);
        let c2r = planner.plan_fft_inverse(n);
        let scratch_forward = r2c.make_scratch_vec();
        let scratch_inverse = c2r.make_scratch_vec();
        Self {
            rate,
            tau_min,
            tau_max,
            segment_len,
            threshold,
            time: r2c.make_input_vec(),
            spectrum: r2c.make_output_vec(),
            r2c,
            c2r,
            scratch_forward,
            scratch_inverse,
            inv_terms: (0..=tau_max)
                .map(|tau| 1.0 / (segment_len - tau) as f64)
                .collect(),
            running: vec![0.0; tau_max + 2],
            cmndf: vec![1.0; tau_max + 2],
        }
    }

    /// Samples per segment (at the decimated rate): two periods of `fmin`.
    pub(crate) fn segment_len(&self) -> usize {
        self.segment_len
    }

    /// Estimates the period of `segment` (exactly [`Self::segment_len`] samples). No allocation.
    pub(crate) fn estimate(&mut self, segment: &[f32]) -> PeriodEstimate {
        let len = self.segment_len;
        let unvoiced = PeriodEstimate {
            f0_hz: 0.0,
            aperiodicity: 1.0,
        };
        let Some(segment) = segment.get(..len) else {
            return unvoiced;
        };

        let total = sum_squares_f64(segment);
        if total <= 1e-12 {
            return unvoiced;
        }

        // Autocorrelation r(τ) = Σ x[j]·x[j+τ] through |FFT|². The inverse overwrote the
        // buffer last time: copy the segment, zero only the padding.
        let padded = self.time.len();
        let (head, pad) = self.time.split_at_mut(len.min(padded));
        head.copy_from_slice(segment);
        pad.fill(0.0);
        if self
            .r2c
            .process_with_scratch(&mut self.time, &mut self.spectrum, &mut self.scratch_forward)
            .is_err()
        {
            return unvoiced;
        }
        for c in &mut self.spectrum {
            *c = Complex::new(c.re * c.re + c.im * c.im, 0.0);
        }
        // The inverse rejects a non-zero imaginary part in DC/Nyquist; ours are zero by
        // construction, so an error here cannot carry a wrong result: treat it as unvoiced.
        if self
            .c2r
            .process_with_scratch(&mut self.spectrum, &mut self.time, &mut self.scratch_inverse)
            .is_err()
        {
            return unvoiced;
        }
        let scale = 1.0 / self.time.len() as f64;

        // d(τ)/terms (YIN step 2 with the bias removed) and its running sum. The energy of the
        // two overlapping parts, Σ_{j<len−τ} x² + Σ_{j≥τ} x², loses two squares per lag. The
        // two serial chains (energy, running sum) stay in f64; the division is a later pass.
        let tau_max = self.tau_max;
        let (Some(r), Some(inv), Some(dtau), Some(running)) = (
            self.time.get(1..=tau_max),
            self.inv_terms.get(1..=tau_max),
            self.cmndf.get_mut(1..=tau_max),
            self.running.get_mut(1..=tau_max),
        ) else {
            return unvoiced;
        };
        let mut energy = 2.0 * total;
        let mut sum = 0.0f64;
        let mut front = segment.iter();
        let mut back = segment.iter().rev();
        for (k, (((&r, &inv), dt), run)) in r.iter().zip(inv).zip(dtau).zip(running).enumerate() {
            let a = f64::from(front.next().copied().unwrap_or(0.0));
            let b = f64::from(back.next().copied().unwrap_or(0.0));
            energy -= a * a + b * b;
            let d = ((energy - 2.0 * f64::from(r) * scale) * inv).max(0.0);
            sum += d;
            *dt = (d * (k + 1) as f64) as f32;
            *run = sum as f32;
        }
        // Cumulative-mean normalisation (YIN step 3): d(τ)·τ / Σ_{k≤τ} d(k), vectorised.
        self.cmndf[0] = 1.0;
        for (c, &run) in self.cmndf[1..=tau_max].iter_mut().zip(&self.running[1..=tau_max]) {
            *c = if run > 0.0 { *c / run } else { 1.0 };
        }

        // Absolute threshold (YIN step 4): first dip under the threshold, then its local minimum;
        // otherwise the global minimum, reported with its (high) aperiodicity.
        let mut best = None;
        let mut tau = self.tau_min;
        while tau <= self.tau_max {
            if self.cmndf[tau] < self.threshold {
                while tau < self.tau_max && self.cmndf[tau + 1] < self.cmndf[tau] {
                    tau += 1;
                }
                best = Some(tau);
                break;
            }
            tau += 1;
        }
        let best = best.unwrap_or_else(|| {
            (self.tau_min..=self.tau_max)
                .min_by(|&a, &b| self.cmndf[a].total_cmp(&self.cmndf[b]))
                .unwrap_or(self.tau_min)
        });

        // Parabolic interpolation around the minimum (YIN step 5).
        let y0 = self.cmndf[best];
        let mut period = best as f32;
        if best > 1 && best < self.tau_max {
            let ym = self.cmndf[best - 1];
            let yp = self.cmndf[best + 1];
            let denom = ym - 2.0 * y0 + yp;
            if denom > 1e-9 {
                period += (0.5 * (ym - yp) / denom).clamp(-1.0, 1.0);
            }
        }
        PeriodEstimate {
            f0_hz: self.rate / period,
            aperiodicity: y0.clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_period_of_a_harmonic_tone() {
        let rate = 8000.0;
        let mut det = PeriodDetector::new(rate, 55.0, 600.0, 0.15);
        for f0 in [60.0f32, 110.0, 220.0, 400.0, 590.0] {
            let seg: Vec<f32> = (0..det.segment_len())
                .map(|i| {
                    let t = i as f32 / rate;
                    (1..6)
                        .map(|h| (2.0 * std::f32::consts::PI * f0 * h as f32 * t).sin() / h as f32)
                        .sum()
                })
                .collect();
            let est = det.estimate(&seg);
            let cents = 1200.0 * (est.f0_hz / f0).log2();
            assert!(cents.abs() < 10.0, "f0 {f0}: got {} ({cents} cents)", est.f0_hz);
            assert!(est.aperiodicity < 0.1);
        }
    }

    #[test]
    fn silence_is_aperiodic() {
        let mut det = PeriodDetector::new(8000.0, 55.0, 600.0, 0.15);
        let seg = vec![0.0; det.segment_len()];
        assert_eq!(det.estimate(&seg).aperiodicity, 1.0);
    }

    #[test]
    fn fft_sizes_are_smooth() {
        assert_eq!(fft_friendly(7), 16);
        assert_eq!(fft_friendly(439), 480);
        assert_eq!(fft_friendly(481), 512);
        assert_eq!(fft_friendly(720), 720);
        assert_eq!(fft_friendly(721), 768);
    }
}
