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

    /// One sample: the reference [`PitchFilters::process_into`] is tested against.
    #[cfg(test)]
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

    #[cfg(test)]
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

    /// One sample: the reference [`PitchFilters::process_into`] is tested against.
    #[cfg(test)]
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

/// The DC blocker followed by the low-pass, run over blocks: the analyzer's whole filter
/// chain. Its output is bit-identical to calling [`DcBlocker::process`] and
/// [`LowPass4::process`] per sample; it is faster because a cascade of direct-form-I stages
/// shares its state (each stage's input history is the previous stage's output history), so
/// the loop carries 7 values instead of 11, and the loop is unrolled by two so that the
/// history shifts are register renames instead of moves.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PitchFilters {
    pub(crate) dc: DcBlocker,
    pub(crate) lowpass: LowPass4,
}

impl PitchFilters {
    pub(crate) fn new(sample_rate: f32, cutoff_hz: f32) -> Self {
        Self {
            dc: DcBlocker::new(sample_rate),
            lowpass: LowPass4::new(sample_rate, cutoff_hz),
        }
    }

    /// Filters `input` into `dc_out` (the DC-blocked input) and `lp_out` (that, low-passed),
    /// sample for sample, over the shortest of the three. Never allocates.
    pub(crate) fn process_into(&mut self, input: &[f32], dc_out: &mut [f32], lp_out: &mut [f32]) {
        let r = self.dc.r;
        let [p, q] = self.lowpass.stages;
        // The shared history: the raw input, the DC output (= first biquad's input), the first
        // biquad's output (= second biquad's input) and the second biquad's output.
        let mut raw1 = self.dc.x1;
        let (mut d1, mut d2) = (p.x1, p.x2);
        let (mut e1, mut e2) = (p.y1, p.y2);
        let (mut f1, mut f2) = (q.y1, q.y2);
        // One sample through the chain, in exactly the operations (and order) of the
        // per-sample `process` methods.
        macro_rules! step {
            ($x:expr, $raw1:ident, $d1:ident, $d2:ident, $e1:ident, $e2:ident, $f1:ident, $f2:ident) => {{
                let x = $x;
                let d = (x - $raw1) + r * $d1;
                let t = p.b0 * d + p.b1 * $d1 + p.b2 * $d2 - p.a2 * $e2;
                let e = t - p.a1 * $e1;
                let u = q.b0 * e + q.b1 * $e1 + q.b2 * $e2 - q.a2 * $f2;
                let f = u - q.a1 * $f1;
                $raw1 = x;
                $d2 = $d1;
                $d1 = d;
                $e2 = $e1;
                $e1 = e;
                $f2 = $f1;
                $f1 = f;
                (d, f)
            }};
        }
        let n = input.len().min(dc_out.len()).min(lp_out.len());
        let (Some(input), Some(dc_out), Some(lp_out)) =
            (input.get(..n), dc_out.get_mut(..n), lp_out.get_mut(..n))
        else {
            return;
        };
        let pairs = input.chunks_exact(2);
        let tail = pairs.remainder();
        let mut dc_pairs = dc_out.chunks_exact_mut(2);
        let mut lp_pairs = lp_out.chunks_exact_mut(2);
        for ((x, dp), lp) in pairs.zip(&mut dc_pairs).zip(&mut lp_pairs) {
            if let ([xa, xb], [da, db], [la, lb]) = (x, dp, lp) {
                let (d, f) = step!(*xa, raw1, d1, d2, e1, e2, f1, f2);
                *da = d;
                *la = f;
                let (d, f) = step!(*xb, raw1, d1, d2, e1, e2, f1, f2);
                *db = d;
                *lb = f;
            }
        }
        let dc_tail = dc_pairs.into_remainder();
        let lp_tail = lp_pairs.into_remainder();
        for ((&x, dt), lt) in tail.iter().zip(dc_tail).zip(lp_tail) {
            let (d, f) = step!(x, raw1, d1, d2, e1, e2, f1, f2);
            *dt = d;
            *lt = f;
        }
        self.dc.x1 = raw1;
        self.dc.y1 = d1;
        let [sp, sq] = &mut self.lowpass.stages;
        (sp.x1, sp.x2, sp.y1, sp.y2) = (d1, d2, e1, e2);
        (sq.x1, sq.x2, sq.y1, sq.y2) = (e1, e2, f1, f2);
    }

    /// Zeroes state that has decayed below the denormal guard.
    pub(crate) fn flush_denormals(&mut self) {
        self.dc.flush_denormals();
        self.lowpass.flush_denormals();
    }

    pub(crate) fn reset(&mut self) {
        self.dc.reset();
        self.lowpass.reset();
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
    fn the_block_chain_equals_the_per_sample_filters_bit_for_bit() {
        let rate = 16_000.0;
        let input: Vec<f32> = (0..1001)
            .map(|i| {
                let t = i as f32 / rate;
                0.4 * (2.0 * std::f32::consts::PI * 190.0 * t).sin() + 0.05 * ((i * 7919) % 13) as f32 - 0.3
            })
            .collect();
        let (mut dc, mut lp) = (DcBlocker::new(rate), LowPass4::new(rate, 2000.0));
        let mut chain = PitchFilters::new(rate, 2000.0);
        let (mut dc_out, mut lp_out) = (vec![0.0; input.len()], vec![0.0; input.len()]);
        // Odd block lengths, so both the unrolled pairs and the tail run.
        let mut at = 0;
        for len in [1, 2, 7, 160, 255, 256].iter().cycle() {
            if at >= input.len() {
                break;
            }
            let end = (at + len).min(input.len());
            chain.process_into(&input[at..end], &mut dc_out[at..end], &mut lp_out[at..end]);
            at = end;
        }
        for (i, &x) in input.iter().enumerate() {
            let y = dc.process(x);
            assert_eq!(y.to_bits(), dc_out[i].to_bits(), "dc {i}");
            assert_eq!(lp.process(y).to_bits(), lp_out[i].to_bits(), "low-pass {i}");
        }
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
