//! Small causal IIR filters used ahead of pitch tracking: a DC blocker and a 4th-order
//! Butterworth low-pass for decimation, evaluated only at the samples the decimation keeps
//! ([`PitchFilters`]). All state is inline and `Copy`; filtering never allocates.
//!
//! Filtering does not flush denormals itself: the caller runs
//! [`PitchFilters::flush_denormals`] once per run of samples (at most one hop), which keeps
//! decaying state out of the denormal range without a compare on every sample.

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

/// Butterworth pole pairs of a 4th-order low-pass: Q = 1/(2 cos(π/8)), 1/(2 cos(3π/8)).
const LOWPASS_Q: [f32; 2] = [0.541_196_1, 1.306_563];

/// RBJ cookbook low-pass coefficients, normalised by `a0`, in `f64`.
#[derive(Clone, Copy, Debug)]
struct BiquadCoefficients {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
}

impl BiquadCoefficients {
    fn lowpass(sample_rate: f32, cutoff_hz: f32, q: f32) -> Self {
        let w0 = 2.0 * std::f64::consts::PI * f64::from(cutoff_hz) / f64::from(sample_rate);
        let alpha = w0.sin() / (2.0 * f64::from(q));
        let cos = w0.cos();
        let a0 = 1.0 + alpha;
        Self {
            b0: ((1.0 - cos) / 2.0) / a0,
            b1: (1.0 - cos) / a0,
            b2: ((1.0 - cos) / 2.0) / a0,
            a1: (-2.0 * cos) / a0,
            a2: (1.0 - alpha) / a0,
        }
    }
}

/// A direct-form-I biquad: the per-sample reference the polyphase chain is tested against.
#[cfg(test)]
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

#[cfg(test)]
impl Biquad {
    fn lowpass(sample_rate: f32, cutoff_hz: f32, q: f32) -> Self {
        let c = BiquadCoefficients::lowpass(sample_rate, cutoff_hz, q);
        Self {
            b0: c.b0 as f32,
            b1: c.b1 as f32,
            b2: c.b2 as f32,
            a1: c.a1 as f32,
            a2: c.a2 as f32,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }

    fn process(&mut self, x: f32) -> f32 {
        let t = self.b0 * x + self.b1 * self.x1 + self.b2 * self.x2 - self.a2 * self.y2;
        let y = t - self.a1 * self.y1;
        self.x2 = self.x1;
        self.x1 = x;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// Fourth-order Butterworth low-pass as a cascade of two biquads, one sample at a time: the
/// reference for [`PitchFilters`]. The low-pass is the anti-alias filter before decimation;
/// it also removes the upper formants, which makes the period easier to find.
#[cfg(test)]
#[derive(Clone, Copy, Debug)]
pub(crate) struct LowPass4 {
    stages: [Biquad; 2],
}

#[cfg(test)]
impl LowPass4 {
    pub(crate) fn new(sample_rate: f32, cutoff_hz: f32) -> Self {
        Self {
            stages: LOWPASS_Q.map(|q| Biquad::lowpass(sample_rate, cutoff_hz, q)),
        }
    }

    pub(crate) fn process(&mut self, x: f32) -> f32 {
        let [a, b] = &mut self.stages;
        b.process(a.process(x))
    }
}

/// The largest decimation factor (192 kHz down to 8 kHz).
pub(crate) const MAX_DECIMATION: usize = 24;
/// Input samples filtered per stage on the stack.
const STAGE: usize = 256;
/// Room for the longest numerator, `4·M + 1` taps.
const NUM_SLOTS: usize = 4 * MAX_DECIMATION + 1;
/// Groups of `M` input samples the numerator reaches back: `4M` samples, so the four groups
/// before the kept sample's own.
const HISTORY: usize = 4;
/// Kept outputs computed together (SSE's four `f32` lanes, one output per lane).
const QUAD: usize = 4;
/// Room for the phase rows at any decimation: `M` rows of [`PitchFilters::row_len`] columns,
/// at most `9·M + STAGE − 2` slots, rounded up to a power of two so that a masked index needs
/// no bounds check in the DC blocker's loop.
const ROW_SLOTS: usize = (9 * MAX_DECIMATION + STAGE).next_power_of_two();

/// The analyzer's whole filter chain: the DC blocker at the input rate (its output is the
/// energy window's), then the 4th-order low-pass evaluated only at the samples the decimation
/// by `M` keeps.
///
/// The low-pass `N(z)/A(z)` is rewritten in polyphase form: with `A`'s poles `pᵢ`,
/// `A(z)·Πᵢ(1 + pᵢz⁻¹ + … + pᵢ^(M−1)z^−(M−1)) = Πᵢ(1 − pᵢ^M z^−M) = D(z^M)`, so
/// `H(z) = P(z)/D(z^M)` with the numerator `P = N·Π(…)` (`4M + 1` taps). A kept output is then
/// a `4M + 1`-tap dot product of the DC-blocked input plus a 4th-order recursion over the
/// previous *kept* outputs alone: the discarded samples are never computed. It is the same
/// filter as the cascade of two biquads; the outputs differ from it by float rounding (the
/// unit tests bound the difference at every rate).
///
/// The DC blocker writes its output split into the decimation's `M` phases (row `p` holds the
/// samples `≡ p (mod M)`), so the dot products of four consecutive kept outputs read four
/// consecutive values of a row per tap: one vector multiply-add per tap for four outputs. Each
/// output keeps the four partial sums and the order of a one-output-at-a-time dot product in
/// four lanes, so the bits are those of that form (a unit test compares them).
///
/// `Copy` with its history inline, so the analyzer's scratch copy is a plain copy.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PitchFilters {
    dc: DcBlocker,
    decimation: usize,
    /// `num[k]` multiplies the DC output `k` samples before the kept one (`k ≤ 4M`).
    num: [f32; NUM_SLOTS],
    /// `D(z^M) = 1 + den[0]·z^−M + … + den[3]·z^−4M`.
    den: [f32; 4],
    /// The DC outputs by phase: row `p` (`row_len` slots from `p·row_len`) holds at column `c`
    /// the sample of phase `p` in group `c − HISTORY` of the stage (a group is the kept sample
    /// and the `M − 1` after it). Before each stage, columns `0..HISTORY` are the four groups
    /// before the current one, and column `HISTORY` the current group as far as it arrived.
    rows: [f32; ROW_SLOTS],
    /// `HISTORY` + the most groups a stage touches + the three columns a last, partial quad
    /// reads past its outputs.
    row_len: usize,
    /// The last four kept outputs, newest first.
    kept: [f32; 4],
    /// Input samples since the last kept one, modulo the decimation.
    phase: usize,
}

/// `a · b` for polynomials in `z⁻¹` (coefficients from `z⁰`).
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// The polyphase form of one biquad `(b0 + b1z⁻¹ + b2z⁻²)/(1 + a1z⁻¹ + a2z⁻²)` with complex
/// poles, for decimation `m`: the numerator `P` (`2m + 1` taps) and `D`'s two coefficients
/// (of `z^−m` and `z^−2m`).
fn polyphase_biquad(c: &BiquadCoefficients, m: usize) -> (Vec<f64>, [f64; 2]) {
    // Poles: z² + a1·z + a2 = 0, a conjugate pair for a Butterworth low-pass. A real pair
    // (never designed here) is handled by the same formulas with zero imaginary parts.
    let disc = c.a1 * c.a1 - 4.0 * c.a2;
    let (re, im) = if disc < 0.0 {
        (-0.5 * c.a1, 0.5 * (-disc).sqrt())
    } else {
        (-0.5 * c.a1, 0.0)
    };
    let (p, q) = if disc < 0.0 {
        ((re, im), (re, -im))
    } else {
        let r = 0.5 * disc.sqrt();
        ((re + r, 0.0), (re - r, 0.0))
    };
    let cmul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    // Powers p^k, q^k for k = 0..=m.
    let powers = |z: (f64, f64)| {
        let mut v = vec![(1.0, 0.0)];
        for k in 1..=m {
            v.push(cmul(v[k - 1], z));
        }
        v
    };
    let (pp, qp) = (powers(p), powers(q));
    // G_p·G_q: coefficient n is Σ_{k+l=n} p^k q^l (real for a conjugate or real pair).
    let mut g = vec![0.0; 2 * m - 1];
    for (k, &a) in pp.iter().take(m).enumerate() {
        for (l, &b) in qp.iter().take(m).enumerate() {
            g[k + l] += cmul(a, b).0;
        }
    }
    let numerator = poly_mul(&[c.b0, c.b1, c.b2], &g);
    // (1 − p^m z^−m)(1 − q^m z^−m) = 1 − (p^m + q^m) z^−m + p^m q^m z^−2m.
    let (pm, qm) = (pp[m], qp[m]);
    let den = [-(pm.0 + qm.0), cmul(pm, qm).0];
    (numerator, den)
}

impl PitchFilters {
    /// The chain for `sample_rate`, a low-pass corner of `cutoff_hz` and a decimation by
    /// `decimation` (clamped to 1..=[`MAX_DECIMATION`]). Allocates only while designing.
    pub(crate) fn new(sample_rate: f32, cutoff_hz: f32, decimation: usize) -> Self {
        let m = decimation.clamp(1, MAX_DECIMATION);
        let (mut numerator, mut den) = (vec![1.0], vec![1.0]);
        for q in LOWPASS_Q {
            let (n, d) = polyphase_biquad(&BiquadCoefficients::lowpass(sample_rate, cutoff_hz, q), m);
            numerator = poly_mul(&numerator, &n);
            den = poly_mul(&den, &[1.0, d[0], d[1]]);
        }
        let mut num = [0.0f32; NUM_SLOTS];
        for (slot, &c) in num.iter_mut().zip(&numerator) {
            *slot = c as f32;
        }
        let mut d = [0.0f32; 4];
        for (slot, &c) in d.iter_mut().zip(den.iter().skip(1)) {
            *slot = c as f32;
        }
        Self {
            dc: DcBlocker::new(sample_rate),
            decimation: m,
            num,
            den: d,
            rows: [0.0; ROW_SLOTS],
            // A stage of `STAGE` samples from phase `M − 1` ends in column
            // `HISTORY + (STAGE + M − 2) / M`; the next stage's start is one further, and a
            // quad reads three past its first output.
            row_len: HISTORY + (STAGE + m - 2) / m + 1 + (QUAD - 1),
            kept: [0.0; 4],
            phase: 0,
        }
    }

    /// Filters `input` (already sanitized): writes the DC-blocked samples into `dc_out`
    /// (sample for sample, over the shorter of the two) and passes the kept low-passed samples
    /// to `keep`, in order, a slice at a time. Any split of the input into calls gives the
    /// same outputs, bit for bit. Never allocates.
    pub(crate) fn process_into(&mut self, input: &[f32], dc_out: &mut [f32], keep: impl FnMut(&[f32])) {
        // The common decimations (16 and 22.05 kHz: 2, 44.1 kHz: 5, 48 kHz: 6) get loops
        // unrolled over the phases and the taps.
        match self.decimation {
            1 => self.run::<1>(input, dc_out, keep),
            2 => self.run::<2>(input, dc_out, keep),
            3 => self.run::<3>(input, dc_out, keep),
            4 => self.run::<4>(input, dc_out, keep),
            5 => self.run::<5>(input, dc_out, keep),
            6 => self.run::<6>(input, dc_out, keep),
            _ => self.run::<0>(input, dc_out, keep),
        }
    }

    /// [`PitchFilters::process_into`] for a decimation of `M` (0: any, read at run time).
    ///
    /// The DC blocker and the recursion are two serial chains (one multiply and one add per
    /// input sample; four dependent operations per kept output) and neither depends on the
    /// other's recent steps, so they are interleaved: quad by quad, the DC blocker runs
    /// through quad `q`'s groups, the numerator computes its four outputs, and the recursion
    /// runs over quad `q − 1`'s, in one loop body that the CPU overlaps (run one after the
    /// other over a whole stage, each waited on its own chain). Every operation and its order
    /// is that of the one-after-the-other form, so the bits are too.
    fn run<const M: usize>(&mut self, input: &[f32], dc_out: &mut [f32], mut keep: impl FnMut(&[f32])) {
        let n = input.len().min(dc_out.len());
        let (Some(input), Some(dc_out)) = (input.get(..n), dc_out.get_mut(..n)) else {
            return;
        };
        let m = if M > 0 { M } else { self.decimation.max(1) };
        let row_len = self.row_len;
        let den = self.den;
        // Room for the last quad's three extra lanes.
        let mut kept_out = [0.0f32; STAGE + QUAD];
        for (x, o) in input.chunks(STAGE).zip(dc_out.chunks_mut(STAGE)) {
            let len = x.len();
            let p0 = self.phase;
            // The kept samples are the phase-0 ones: the current group's if it starts here.
            let first = (m - p0) % m;
            let count = if first < len { (len - 1 - first) / m + 1 } else { 0 };
            let first_col = HISTORY + usize::from(p0 != 0);
            let quads = count.div_ceil(QUAD);
            let mut dc = DcRun {
                x1: self.dc.x1,
                y1: self.dc.y1,
                phase: p0,
                col: HISTORY,
            };
            let mut state = self.kept;
            let mut done = 0;
            for q in 0..quads {
                // Through quad q's last group (the numerator of a kept output reads its own
                // sample and earlier ones only).
                let end = (first + (q + 1) * QUAD * m).min(len);
                if let (Some(xs), Some(os)) = (x.get(done..end), o.get_mut(done..end)) {
                    dc_span::<M>(&mut self.rows, row_len, self.dc.r, m, &mut dc, xs, os);
                }
                done = end;
                let w = if M > 0 {
                    fir_quad::<M>(&self.rows, row_len, first_col + q * QUAD, &self.num)
                } else {
                    fir_quad_any(&self.rows, row_len, m, first_col + q * QUAD, &self.num)
                };
                if let Some(out) = kept_out.get_mut(q * QUAD..(q + 1) * QUAD) {
                    out.copy_from_slice(&w);
                }
                if let Some(prev) = q
                    .checked_sub(1)
                    .and_then(|p| kept_out.get_mut(p * QUAD..q * QUAD))
                {
                    state = recursion(prev, state, den);
                }
            }
            if let (Some(xs), Some(os)) = (x.get(done..), o.get_mut(done..)) {
                dc_span::<M>(&mut self.rows, row_len, self.dc.r, m, &mut dc, xs, os);
            }
            if let Some(last) = quads
                .checked_sub(1)
                .and_then(|l| kept_out.get_mut(l * QUAD..count))
            {
                state = recursion(last, state, den);
            }
            self.kept = state;
            (self.dc.x1, self.dc.y1) = (dc.x1, dc.y1);
            keep(kept_out.get(..count).unwrap_or_default());
            // The four groups before the next sample's, and its own so far, to the front.
            let next_col = HISTORY + (p0 + len) / m;
            let from = next_col - HISTORY;
            for row in self.rows.chunks_exact_mut(row_len).take(m) {
                if from + HISTORY < row.len() {
                    row.copy_within(from..=from + HISTORY, 0);
                }
            }
            self.phase = (p0 + len) % m;
        }
    }

    /// Zeroes state that has decayed below the denormal guard.
    pub(crate) fn flush_denormals(&mut self) {
        self.dc.flush_denormals();
        let m = self.decimation;
        for row in self.rows.chunks_exact_mut(self.row_len).take(m) {
            for x in row.iter_mut().take(HISTORY + 1) {
                *x = flush(*x);
            }
        }
        for x in &mut self.kept {
            *x = flush(*x);
        }
    }

    pub(crate) fn reset(&mut self) {
        self.dc.reset();
        self.rows = [0.0; ROW_SLOTS];
        self.kept = [0.0; 4];
        self.phase = 0;
    }
}

/// The DC blocker's state within a stage: its last input and output, and where its next
/// output goes in the phase rows (phase, column).
struct DcRun {
    x1: f32,
    y1: f32,
    phase: usize,
    col: usize,
}

/// The DC blocker over `x` (one sample at a time: its state is the loop-carried chain, the
/// same arithmetic as [`DcBlocker::process`]): its output into `out` and into the phase rows
/// from `(dc.phase, dc.col)` on, for a decimation of `M` (0: `m`, read at run time).
#[inline(always)]
fn dc_span<const M: usize>(
    rows: &mut [f32; ROW_SLOTS],
    row_len: usize,
    r: f32,
    m: usize,
    dc: &mut DcRun,
    x: &[f32],
    out: &mut [f32],
) {
    let (mut x1, mut y1) = (dc.x1, dc.y1);
    let mut step = |v: f32| {
        let y = (v - x1) + r * y1;
        x1 = v;
        y1 = y;
        y
    };
    let (mut p, mut col) = (dc.phase, dc.col);
    // Always within the rows (see `row_len`); the mask only spares the bounds check.
    let put = |rows: &mut [f32; ROW_SLOTS], p: usize, col: usize, y: f32| {
        if let Some(slot) = rows.get_mut((p * row_len + col) & (ROW_SLOTS - 1)) {
            *slot = y;
        }
    };
    if M == 0 {
        for (o, &v) in out.iter_mut().zip(x) {
            let y = step(v);
            *o = y;
            put(rows, p, col, y);
            p += 1;
            if p == m {
                p = 0;
                col += 1;
            }
        }
    } else {
        // Up to the next group's start, then whole groups (the phases unrolled), then the
        // rest of the last group.
        let head = ((M - p) % M).min(x.len());
        let (hx, bx) = x.split_at(head);
        let (ho, bo) = out.split_at_mut(head.min(out.len()));
        for (o, &v) in ho.iter_mut().zip(hx) {
            let y = step(v);
            *o = y;
            put(rows, p, col, y);
            p += 1;
        }
        if p == M {
            p = 0;
            col += 1;
        }
        let groups = bx.chunks_exact(M);
        let tail = groups.remainder();
        let mut out_groups = bo.chunks_exact_mut(M);
        for (xs, os) in groups.zip(&mut out_groups) {
            for (q, (o, &v)) in os.iter_mut().zip(xs).enumerate() {
                let y = step(v);
                *o = y;
                put(rows, q, col, y);
            }
            col += 1;
        }
        for (q, (o, &v)) in out_groups.into_remainder().iter_mut().zip(tail).enumerate() {
            let y = step(v);
            *o = y;
            put(rows, q, col, y);
            p = q + 1;
        }
    }
    (dc.x1, dc.y1, dc.phase, dc.col) = (x1, y1, p, col);
}

/// The denominator's recursion over the kept outputs, in place: `y = w − ((d1·y₋₁ + d2·y₋₂) +
/// (d3·y₋₃ + d4·y₋₄))`, from and returning the last four outputs, newest first. Unrolled by
/// four so the state rotates by renaming, not by moves.
#[inline(always)]
fn recursion(ys: &mut [f32], state: [f32; 4], den: [f32; 4]) -> [f32; 4] {
    let [d1, d2, d3, d4] = den;
    let [mut k1, mut k2, mut k3, mut k4] = state;
    let mut quads = ys.chunks_exact_mut(4);
    for q in &mut quads {
        if let [a, b, c, d] = q {
            *a -= (d1 * k1 + d2 * k2) + (d3 * k3 + d4 * k4);
            *b -= (d1 * *a + d2 * k1) + (d3 * k2 + d4 * k3);
            *c -= (d1 * *b + d2 * *a) + (d3 * k1 + d4 * k2);
            *d -= (d1 * *c + d2 * *b) + (d3 * *a + d4 * k1);
            (k4, k3, k2, k1) = (*a, *b, *c, *d);
        }
    }
    for y in quads.into_remainder() {
        *y -= (d1 * k1 + d2 * k2) + (d3 * k3 + d4 * k4);
        (k4, k3, k2, k1) = (k3, k2, k1, *y);
    }
    [k1, k2, k3, k4]
}

/// The numerator's dot products of four consecutive kept outputs, the first in column `col`,
/// for a decimation of `M`. Tap `k` (the DC output `k` samples before the kept one) is phase
/// `(−k) mod M` of the group `⌈k/M⌉` before: four consecutive values of one row. Each output
/// sums its taps as a one-output dot product over four lanes does: tap `k` into lane
/// `3 − k mod 4`, oldest first, the lanes added `(0 + 2) + (1 + 3)`.
#[inline(always)]
fn fir_quad<const M: usize>(rows: &[f32], row_len: usize, col: usize, num: &[f32; NUM_SLOTS]) -> [f32; QUAD] {
    const SPAN: usize = HISTORY + QUAD;
    // Each row's columns `col − HISTORY ..= col + 3`, copied out with one bounds check per
    // row: the taps then read a local array at constant offsets (the loop unrolls).
    let mut windows = [[0.0f32; SPAN]; M];
    for (p, w) in windows.iter_mut().enumerate() {
        let at = p * row_len + col - HISTORY;
        if let Some(s) = rows.get(at..at + SPAN) {
            w.copy_from_slice(s);
        }
    }
    // By `k mod 4`: lane `3 − k mod 4` of the one-output form.
    let mut acc = [[0.0f32; QUAD]; 4];
    for k in (0..=4 * M).rev() {
        let back = k.div_ceil(M);
        let (Some(window), Some(sum), Some(&c)) =
            (windows.get((M - k % M) % M), acc.get_mut(k % 4), num.get(k))
        else {
            continue;
        };
        if let Some(x) = window.get(HISTORY - back..SPAN - back) {
            for (a, &x) in sum.iter_mut().zip(x) {
                *a += c * x;
            }
        }
    }
    // Lanes (0 + 2) + (1 + 3), i.e. `k mod 4` (3 + 1) + (2 + 0).
    let [s0, s1, s2, s3] = acc;
    std::array::from_fn(|j| (s3[j] + s1[j]) + (s2[j] + s0[j]))
}

/// [`fir_quad`] for a decimation `m` read at run time (the rates with no unrolled loop).
fn fir_quad_any(rows: &[f32], row_len: usize, m: usize, col: usize, num: &[f32; NUM_SLOTS]) -> [f32; QUAD] {
    let mut acc = [[0.0f32; QUAD]; 4];
    for k in (0..=4 * m).rev() {
        let at = ((m - k % m) % m) * row_len + col - k.div_ceil(m);
        let (Some(x), Some(lane), Some(&c)) = (rows.get(at..at + QUAD), acc.get_mut(k % 4), num.get(k))
        else {
            continue;
        };
        for (a, &x) in lane.iter_mut().zip(x) {
            *a += c * x;
        }
    }
    let [s0, s1, s2, s3] = acc;
    std::array::from_fn(|j| (s3[j] + s1[j]) + (s2[j] + s0[j]))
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

    fn test_signal(rate: f32, len: usize) -> Vec<f32> {
        (0..len)
            .map(|i| {
                let t = i as f32 / rate;
                0.4 * (2.0 * std::f32::consts::PI * 190.0 * t).sin()
                    + 0.2 * (2.0 * std::f32::consts::PI * 3100.0 * t).sin()
                    + 0.05 * ((i * 7919) % 13) as f32
                    - 0.3
            })
            .collect()
    }

    /// Runs the chain over `input` in blocks of the given lengths (cycled).
    fn chain(rate: f32, m: usize, input: &[f32], blocks: &[usize]) -> (Vec<f32>, Vec<f32>) {
        let mut chain = PitchFilters::new(rate, 2000.0, m);
        let mut dc_out = vec![0.0; input.len()];
        let mut kept = Vec::new();
        let mut at = 0;
        for len in blocks.iter().cycle() {
            if at >= input.len() {
                break;
            }
            let end = (at + len).min(input.len());
            chain.process_into(&input[at..end], &mut dc_out[at..end], |ys| {
                kept.extend_from_slice(ys)
            });
            at = end;
        }
        (dc_out, kept)
    }

    #[test]
    fn the_polyphase_chain_equals_the_biquad_cascade_at_every_decimation() {
        for (rate, m) in [
            (8_000.0, 1),
            (16_000.0, 2),
            (24_000.0, 3),
            (48_000.0, 6),
            (96_000.0, 12),
            (192_000.0, 24),
        ] {
            let input = test_signal(rate, 30_000);
            let (dc_out, kept) = chain(rate, m, &input, &[input.len()]);
            let (mut dc, mut lp) = (DcBlocker::new(rate), LowPass4::new(rate, 2000.0));
            let mut reference = Vec::new();
            for (i, &x) in input.iter().enumerate() {
                let y = dc.process(x);
                // The DC blocker is the same arithmetic: bit for bit.
                assert_eq!(y.to_bits(), dc_out[i].to_bits(), "dc {i} at {rate} Hz");
                let low = lp.process(y);
                if i % m == 0 {
                    reference.push(low);
                }
            }
            assert_eq!(kept.len(), reference.len(), "{rate} Hz");
            // The same filter up to float rounding: far below the signal (≈ 0.4) and below
            // 16-bit audio's step (3e-5).
            let worst = kept
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 2e-5, "{rate} Hz: worst difference {worst}");
        }
    }

    /// The one-output-at-a-time form the four-output one must equal bit for bit: a kept
    /// output's dot product over the DC history in four lanes (the numerator reversed and
    /// zero-padded at the front to whole lanes), then the recursion.
    fn one_at_a_time(rate: f32, m: usize, input: &[f32]) -> Vec<f32> {
        let chain = PitchFilters::new(rate, 2000.0, m);
        let taps = (4 * m + 1).div_ceil(4) * 4;
        let mut fir = vec![0.0f32; taps];
        for k in 0..=4 * m {
            fir[taps - 1 - k] = chain.num[k];
        }
        let [d1, d2, d3, d4] = chain.den;
        let mut dc = DcBlocker::new(rate);
        let mut history = vec![0.0f32; taps - 1];
        let [mut k1, mut k2, mut k3, mut k4] = [0.0f32; 4];
        let mut out = Vec::new();
        for (i, &x) in input.iter().enumerate() {
            history.push(dc.process(x));
            if i % m == 0 {
                let window = &history[history.len() - taps..];
                let mut acc = [0.0f32; 4];
                for (c, w) in fir.chunks_exact(4).zip(window.chunks_exact(4)) {
                    for l in 0..4 {
                        acc[l] += c[l] * w[l];
                    }
                }
                let w = (acc[0] + acc[2]) + (acc[1] + acc[3]);
                let y = w - ((d1 * k1 + d2 * k2) + (d3 * k3 + d4 * k4));
                (k4, k3, k2, k1) = (k3, k2, k1, y);
                out.push(y);
            }
        }
        out
    }

    #[test]
    fn four_outputs_at_a_time_give_the_bits_of_one_at_a_time() {
        for m in 1..=MAX_DECIMATION {
            let rate = 8_000.0 * m as f32;
            let input = test_signal(rate, 3_001 + 37 * m);
            let reference = one_at_a_time(rate, m, &input);
            for blocks in [&[input.len()][..], &[1usize], &[7, 160, 255, 256, 2], &[513, 3]] {
                let (_, kept) = chain(rate, m, &input, blocks);
                assert_eq!(kept.len(), reference.len(), "M = {m}");
                for (i, (a, b)) in kept.iter().zip(&reference).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "M = {m}, {blocks:?}, output {i}: {a} against {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn any_split_into_blocks_gives_the_same_bits() {
        for (rate, m) in [(16_000.0, 2), (44_100.0, 5), (48_000.0, 6), (192_000.0, 24)] {
            let input = test_signal(rate, 5_001);
            let whole = chain(rate, m, &input, &[input.len()]);
            // Odd lengths, so the kept samples fall anywhere within a block.
            for blocks in [&[1usize][..], &[7, 160, 255, 256, 2], &[513, 3]] {
                let split = chain(rate, m, &input, blocks);
                assert_eq!(whole.0, split.0, "dc at {rate} Hz, {blocks:?}");
                assert_eq!(whole.1.len(), split.1.len());
                for (a, b) in whole.1.iter().zip(&split.1) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{rate} Hz, {blocks:?}");
                }
            }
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
