//! Small causal IIR filters used ahead of pitch tracking: a DC blocker and a Butterworth
//! low-pass for decimation. All state is inline and `Copy`, so the analyzer's sample loop keeps
//! it in registers; `process` never allocates.
//!
//! `process` does not flush denormals itself: the caller runs [`DcBlocker::flush_denormals`] /
//! [`LowPass4::flush_denormals`] once per run of samples (at most one hop), which keeps decaying
//! state out of the denormal range without a compare on every sample.

/// State below this is flushed to zero so that decaying filters never go denormal for long
/// (denormal arithmetic is up to 100× slower on x86 and would stall the analysis in silence).
const FLUSH: f32 = 1e-20;

#[inline]
fn flush(x: f32) -> f32 {
    if x.abs() < FLUSH {
        0.0
    } else {
        x
    }
}

/// One-pole DC blocker, `y[n] = x[n] - x[n-1] + r·y[n-1]`, corner about 20 Hz.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DcBlocker {
    r: f32,
    x1: f32,
    y1: f32,
}

impl DcBlocker {
    pub(crate) fn new(sample_rate: f32) -> Self {
        let r = 1.0 - (2.0 * std::f32::consts::PI * 20.0 / sample_rate);
        Self {
            r: r.clamp(0.9, 0.99999),
            x1: 0.0,
            y1: 0.0,
        }
    }

    #[inline(always)]
    pub(crate) fn process(&mut self, x: f32) -> f32 {
        // The recursive term last: the loop-carried chain is one multiply and one add.
        let y = (x - self.x1) + self.r * self.y1;
        self.x1 = x;
        self.y1 = y;
        y
    }

    /// Zeroes state that has decayed below the denormal guard.
    pub(crate) fn flush_denormals(&mut self) {
        self.y1 = flush(self.y1);
    }

    pub(crate) fn reset(&mut self) {
        self.x1 = 0.0;
        self.y1 = 0.0;
    }
}

/// A direct-form-I biquad (RBJ cookbook coefficients).
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b0: f32,
    b1: f32,
    b2: f32,
    a1: f32,
    a2: f32,
    x1: f32,
    x2: f32,
    y1: f32,
    y2: f32,
}

impl Biquad {
    fn lowpass(sample_rate: f32, cutoff_hz: f32, q: f32) -> Self {
        let w0 = 2.0 * std::f64::consts::PI * f64::from(cutoff_hz) / f64::from(sample_rate);
        let alpha = w0.sin() / (2.0 * f64::from(q));
        let cos = w0.cos();
        let a0 = 1.0 + alpha;
        Self {
            b0: (((1.0 - cos) / 2.0) / a0) as f32,
            b1: ((1.0 - cos) / a0) as f32,
            b2: (((1.0 - cos) / 2.0) / a0) as f32,
            a1: ((-2.0 * cos) / a0) as f32,
            a2: ((1.0 - alpha) / a0) as f32,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }

    #[inline(always)]
    fn process(&mut self, x: f32) -> f32 {
        // Everything but `a1·y1` is known a sample early, so the loop-carried chain is one
        // multiply and one subtract.
        let t = self.b0 * x + self.b1 * self.x1 + self.b2 * self.x2 - self.a2 * self.y2;
        let y = t - self.a1 * self.y1;
        self.x2 = self.x1;
        self.x1 = x;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }

    fn flush_denormals(&mut self) {
        self.x1 = flush(self.x1);
        self.x2 = flush(self.x2);
        self.y1 = flush(self.y1);
        self.y2 = flush(self.y2);
    }

    fn reset(&mut self) {
        self.x1 = 0.0;
        self.x2 = 0.0;
        self.y1 = 0.0;
        self.y2 = 0.0;
    }
}

/// Fourth-order Butterworth low-pass (two biquads), the anti-alias filter before decimation.
/// It also removes the upper formants, which makes the period easier to find.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LowPass4 {
    stages: [Biquad; 2],
}

impl LowPass4 {
    pub(crate) fn new(sample_rate: f32, cutoff_hz: f32) -> Self {
        // Butterworth pole pairs of a 4th-order filter: Q = 1/(2 cos(π/8)), 1/(2 cos(3π/8)).
        Self {
            stages: [
                Biquad::lowpass(sample_rate, cutoff_hz, 0.541_196_1),
                Biquad::lowpass(sample_rate, cutoff_hz, 1.306_563),
            ],
        }
    }

    #[inline(always)]
    pub(crate) fn process(&mut self, x: f32) -> f32 {
        let [a, b] = &mut self.stages;
        b.process(a.process(x))
    }

    /// Zeroes state that has decayed below the denormal guard.
    pub(crate) fn flush_denormals(&mut self) {
        for s in &mut self.stages {
            s.flush_denormals();
        }
    }

    pub(crate) fn reset(&mut self) {
        for s in &mut self.stages {
            s.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain(f: f32, rate: f32) -> f32 {
        let mut lp = LowPass4::new(rate, 2000.0);
        let n = (rate as usize) / 2;
        let mut peak = 0.0f32;
        for i in 0..n {
            let x = (2.0 * std::f32::consts::PI * f * i as f32 / rate).sin();
            let y = lp.process(x);
            if i > n / 2 {
                peak = peak.max(y.abs());
            }
        }
        peak
    }

    #[test]
    fn lowpass_passes_speech_f0_and_cuts_above_nyquist_of_decimated_rate() {
        assert!((gain(200.0, 48_000.0) - 1.0).abs() < 0.02);
        assert!(gain(4_000.0, 48_000.0) < 0.07, "{}", gain(4_000.0, 48_000.0));
    }

    #[test]
    fn dc_blocker_removes_offset() {
        let mut dc = DcBlocker::new(16_000.0);
        let mut last = 1.0;
        for _ in 0..16_000 {
            last = dc.process(0.5);
        }
        assert!(last.abs() < 1e-3);
    }
}
