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
    prefix_energy: Vec<f64>,
    cmndf: Vec<f32>,
}

/// Smallest 2^a·3^b·5^c ≥ n: sizes that realfft transforms fastest.
fn fft_friendly(n: usize) -> usize {
    let mut m = n.max(2);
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
        m += 1;
    }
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
            prefix_energy: vec![0.0; segment_len + 1],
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

        // Autocorrelation r(τ) = Σ x[j]·x[j+τ] through |FFT|².
        self.time.fill(0.0);
        if let Some(head) = self.time.get_mut(..len) {
            head.copy_from_slice(segment);
        }
        if self
            .r2c
            .process_with_scratch(&mut self.time, &mut self.spectrum, &mut self.scratch_forward)
            .is_err()
        {
            return unvoiced;
        }
        for c in &mut self.spectrum {
            *c = Complex::new(c.norm_sqr(), 0.0);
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

        self.prefix_energy[0] = 0.0;
        let mut acc = 0.0f64;
        for (p, &x) in self.prefix_energy[1..].iter_mut().zip(segment) {
            acc += f64::from(x) * f64::from(x);
            *p = acc;
        }
        let total = acc;
        if total <= 1e-12 {
            return unvoiced;
        }

        // d(τ)/terms, cumulative-mean-normalised (YIN steps 2–3).
        let mut running = 0.0f64;
        self.cmndf[0] = 1.0;
        for tau in 1..=self.tau_max {
            let terms = (len - tau) as f64;
            let head = self.prefix_energy[len - tau];
            let tail = total - self.prefix_energy[tau];
            let r = f64::from(self.time[tau]) * scale;
            let d = ((head + tail - 2.0 * r) / terms).max(0.0);
            running += d;
            self.cmndf[tau] = if running > 0.0 {
                (d * tau as f64 / running) as f32
            } else {
                1.0
            };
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
        assert_eq!(fft_friendly(7), 8);
        assert_eq!(fft_friendly(439), 450);
    }
}
