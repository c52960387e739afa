//! The period refined on a short window centred on the segment ([`PeriodDetector::refine`]):
//! the full window averages the period over two periods of the F0 floor while it changes; a
//! window of a few periods follows a glide or a jittered cycle. Time-domain sums at a few lags
//! around the full window's choice, after it.

use super::{PeriodDetector, NEAR_OCTAVES};

/// Σ x·y in eight f32 lanes (it vectorises).
pub(super) fn dot(x: &[f32], y: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let tail: f32 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for ((l, &p), &q) in lanes.iter_mut().zip(a).zip(b) {
            *l += p * q;
        }
    }
    lanes.iter().sum::<f32>() + tail
}

/// Where [`PeriodDetector::walk`] ended: the refined period, the normalised difference at its
/// nearest lag, and the interpolating parabola's value there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Walked {
    period: f32,
    nd: f32,
    nd_between: f32,
}

impl PeriodDetector {
    /// The period refined on a short window centred on the segment's centre ([`Self::walk`],
    /// [`LagParams::refine_periods`] periods long), and the normalised autocorrelation there
    /// ([`PeriodEstimate::local_strength`]: also when the refined period is rejected, 0 when the
    /// walk fails). The full window averages the period over two
    /// periods of the F0 floor (36.5 ms by default) while it changes; the short one follows a
    /// glide or a jittered cycle. The refined period is kept only where the short window
    /// correlates at least as well as the full one (`strength`): in aspiration noise a short
    /// window is noisier than the long one, and the refined period then wanders.
    ///
    /// Then twice or half the period, on the same short window ([`Self::octave_switch`]), also
    /// where the refined period was rejected.
    ///
    /// [`PeriodEstimate::local_strength`]: super::PeriodEstimate::local_strength
    /// [`LagParams::refine_periods`]: super::LagParams::refine_periods
    pub(super) fn refine(&self, segment: &[f32], period: f32, prev_f0_hz: f32, strength: f32) -> (f32, f32) {
        let Some(walked) = self.walk(segment, period, period, self.lag_params.refine_reach) else {
            return (period, 0.0);
        };
        let accepted = 1.0 - walked.nd >= strength;
        let kept = Walked {
            period: if accepted { walked.period } else { period },
            ..walked
        };
        // Where the short window correlates less than the full one, an octave candidate need
        // not reach the full window's correlation: requiring it changed no breathy voice and
        // cost the fast glides 0.019 (`voicing_eval`, 16 kHz, seed 2).
        self.octave_switch(segment, kept, prev_f0_hz)
            .unwrap_or((kept.period, 1.0 - kept.nd))
    }

    /// Twice or half `base.period` on the short window, or `None` to keep it: the switched
    /// period and its correlation.
    ///
    /// With a previous F0 (`prev_f0_hz`, 0 when the previous frame was unvoiced), the
    /// candidate must lie within a quarter octave of it and correlate at least as well as
    /// `base` and at least [`LagParams::switch_strength`]. On a fast glide the full window
    /// smears the correlation at the period more than at half of it (the misalignment grows
    /// with the lag), so half the period can win the full window's choice for several frames,
    /// and an octave jump within one 10 ms hop is not a voice. At an onset (no previous F0),
    /// twice the period wins when it correlates at least that much and better than `base` by
    /// [`LagParams::onset_double_margin`], compared between lags ([`Walked::nd_between`]: at a
    /// high F0 the nearest lag may be half a lag off the period and twice it less so, which
    /// alone lowers the difference there by more than the margin).
    ///
    /// Where neither twice nor half the period switches, with a previous F0, three or four
    /// times the period or a third or a quarter of it ([`LagParams::switch_multiples`]) may,
    /// on the same terms compared between lags ([`Walked::nd_between`]), with a window of at
    /// least 1.25 candidate periods: in creak the full window's choice often falls on a
    /// formant's ringing (two cycles of F1, four or five times the F0), and a contour that
    /// held the period a frame ago should not be left for it.
    ///
    /// The candidate's walk reaches [`LagParams::octave_reach`]: twice a half period found on
    /// a glide lies further from the period than the refinement's reach; where the walk ends
    /// must still lie in the lag range (and near the previous F0).
    ///
    /// [`LagParams::switch_strength`]: super::LagParams::switch_strength
    /// [`LagParams::onset_double_margin`]: super::LagParams::onset_double_margin
    /// [`LagParams::octave_reach`]: super::LagParams::octave_reach
    /// [`LagParams::switch_multiples`]: super::LagParams::switch_multiples
    fn octave_switch(&self, segment: &[f32], base: Walked, prev_f0_hz: f32) -> Option<(f32, f32)> {
        let p = &self.lag_params;
        let period = base.period;
        let in_range = |tau: f32| tau <= self.tau_max as f32 && tau >= self.tau_min as f32;
        let walk = |candidate: f32| {
            self.walk(segment, candidate, period, p.octave_reach)
                .filter(|w| in_range(w.period))
        };
        let strong = |w: &Walked| 1.0 - w.nd >= p.switch_strength;
        if prev_f0_hz > 0.0 {
            let prev_tau = self.rate / prev_f0_hz;
            let spread = NEAR_OCTAVES.exp2();
            let near = |tau: f32| tau >= prev_tau / spread && tau <= prev_tau * spread;
            let better = |candidate: f32| {
                walk(candidate)
                    .filter(|w| near(w.period) && w.nd <= base.nd && strong(w))
                    .map(|w| (w.period, 1.0 - w.nd))
            };
            // Beyond the octave, compared between lags (as at an onset): a multiple of the
            // period lies on the lag grid more or less exactly than the period, which alone
            // moves the difference at the nearest lag.
            let base_between = base.nd_between;
            let better_k = |k: f32| {
                let candidate = period * k;
                // The window at least 1.25 candidate periods long, as for twice the period.
                let base = period.max(candidate / 2.0);
                self.walk(segment, candidate, base, p.octave_reach)
                    .filter(|w| {
                        in_range(w.period)
                            && near(w.period)
                            && w.nd_between <= base_between
                            && 1.0 - w.nd_between >= p.switch_strength
                    })
                    .map(|w| (w.period, 1.0 - w.nd))
            };
            let octave = [2.0f32, 0.5]
                .into_iter()
                .map(|k| period * k)
                .filter(|&c| near(c) && in_range(c))
                .find_map(better);
            // Most frames lie near the previous F0: no multiple from three on can be near it
            // unless the two are at least three times a quarter octave's spread apart.
            let apart = prev_tau.max(period) >= 3.0 / spread * prev_tau.min(period);
            octave.or_else(|| {
                apart
                    .then(|| {
                        (3..=p.switch_multiples)
                            .flat_map(|k| [k as f32, 1.0 / k as f32])
                            .filter(|&k| near(period * k) && in_range(period * k))
                            .find_map(better_k)
                    })
                    .flatten()
            })
        } else {
            Some(2.0 * period)
                .filter(|&c| in_range(c))
                .and_then(walk)
                .filter(|w| w.nd_between + p.onset_double_margin <= base.nd_between && strong(w))
                .map(|w| (w.period, 1.0 - w.nd))
        }
    }

    /// The normalised difference `1 − 2·Σ x[j]·x[j+τ] / (Σ x[j]² + Σ x[j+τ]²)` over `j` in a
    /// window of [`LagParams::refine_periods`] times `base` (the pairs' whole span centred on the
    /// segment's centre, so the lookahead does not grow), at integer lags from the nearest to
    /// `period` downhill to a local minimum within `reach` times it (at least two
    /// lags; not limited to the detector's lag range), then parabolic interpolation there
    /// ([`Walked`]). `None` when the walk reaches the edge of its reach or the window does not
    /// fit. No allocation.
    fn walk(&self, segment: &[f32], period: f32, base: f32, reach: f32) -> Option<Walked> {
        let p = &self.lag_params;
        let len = segment.len();
        let reach = (period * reach).max(2.0);
        // Not clamped to the detector's lag range: near its ends the refined period may leave
        // it by up to the reach, and the analyzer's range check then calls the frame unvoiced.
        // Clamping (to the range, or one lag beyond it) was measured worse: frames of low voices
        // whose walk ran past `tau_min` came out voiced at 580–611 Hz, all wrong
        // (`voicing_eval -- --no-praat`, 16 kHz, seed 1: low male sentences' gross 1.2 → 1.4 %).
        let lo = ((period - reach).floor() as usize).max(1);
        let hi = (period + reach).ceil() as usize;
        // The window: `refine_periods` periods, at least 8 samples, and short enough that the pairs
        // at the longest lag still fit in the segment.
        let w = ((p.refine_periods * base).round() as usize).max(8);
        let w = w.min(len.saturating_sub(hi));
        if w < 8 {
            return None;
        }
        let centre = len as f32 / 2.0;
        let start = (centre - (w as f32 + period) / 2.0).round().max(0.0) as usize;
        let start = start.min(len - w - hi);
        let x = segment.get(start..start + w)?;
        let xx = dot(x, x);
        // Σ y² of the pairs' second halves at lag `tau`, and the normalised difference there
        // given it. Neighbouring lags' sums follow from one another by the two squares that
        // enter and leave the window, so each lag after the first costs one dot product. A
        // sample that enters never leaves within the reach (the window is longer), so the
        // running sum loses precision only when most of the first lag's energy has left it (a
        // loud stretch sliding out over near-silence): under a sixteenth of it, it is summed
        // again.
        let window = |tau: usize| segment.get(start + tau..start + tau + w);
        let exact = |tau: usize| window(tau).map_or(0.0, |y| dot(y, y));
        // Indices within the segment whenever it is called (see the loops' bounds).
        let square = |i: usize| segment.get(i).map_or(0.0, |&v| v * v);
        let mut tau = (period.round() as usize).clamp(lo, hi);
        let mut yy_here = exact(tau);
        let floor = yy_here / 16.0;
        let checked = |tau: usize, yy: f32| if yy >= floor { yy } else { exact(tau) };
        let energy_before = |tau: usize, yy: f32| {
            checked(
                tau - 1,
                yy + square(start + tau - 1) - square(start + tau - 1 + w),
            )
        };
        let energy_after =
            |tau: usize, yy: f32| checked(tau + 1, yy - square(start + tau) + square(start + tau + w));
        let nd = |tau: usize, yy: f32| -> f32 {
            let Some(y) = window(tau) else {
                return 2.0;
            };
            let e = xx + yy;
            if e > 0.0 {
                1.0 - 2.0 * dot(x, y) / e
            } else {
                2.0
            }
        };
        let mut here = nd(tau, yy_here);
        let (mut yy_below, mut below) = (0.0, f32::INFINITY);
        if tau > lo {
            yy_below = energy_before(tau, yy_here);
            below = nd(tau - 1, yy_below);
        }
        let (mut yy_above, mut above) = (0.0, f32::INFINITY);
        if tau < hi {
            yy_above = energy_after(tau, yy_here);
            above = nd(tau + 1, yy_above);
        }
        // Downhill, one lag at a time, to a local minimum.
        if below < here {
            while below < here {
                if tau - 1 <= lo {
                    return None;
                }
                (above, here) = (here, below);
                yy_here = yy_below;
                tau -= 1;
                yy_below = energy_before(tau, yy_here);
                below = nd(tau - 1, yy_below);
            }
        } else {
            while above < here {
                if tau + 1 >= hi {
                    return None;
                }
                (below, here) = (here, above);
                yy_here = yy_above;
                tau += 1;
                yy_above = energy_after(tau, yy_here);
                above = nd(tau + 1, yy_above);
            }
        }
        let denom = below - 2.0 * here + above;
        let mut refined = tau as f32;
        let mut nd_between = here;
        if denom > 1e-9 && below.is_finite() && above.is_finite() {
            let shift = (0.5 * (below - above) / denom).clamp(-1.0, 1.0);
            refined += shift;
            // The parabola's value at its vertex (`shift` clamped: at the clamped point).
            nd_between = (here + 0.5 * (above - below) * shift + 0.5 * denom * shift * shift).min(here);
        }
        Some(Walked {
            period: refined,
            nd: here,
            nd_between,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{LagParams, PeriodDetector};
    use super::Walked;

    #[test]
    fn the_walk_keeps_its_window_energy_exact_when_a_loud_stretch_leaves_it() {
        // A quiet periodic background (period 94 at 8 kHz, 94 dB under the onset) with a loud
        // onset in the last samples of the pairs' second half at the starting lag 100: as the
        // walk moves down towards 94, the onset slides out of the window and the energy left is
        // far under the rounding of the first lag's sum.
        let det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        let len = det.segment_len();
        let mut seg: Vec<f32> = (0..len)
            .map(|i| 1e-5 * (2.0 * std::f32::consts::PI * i as f32 / 94.0).sin())
            .collect();
        // The walk's window at period 100 (see `walk`): 184 samples from 0.
        let w = 184;
        for v in &mut seg[100 + w - 6..100 + w] {
            *v = 0.5;
        }
        let Walked {
            period: refined, nd, ..
        } = det
            .walk(&seg, 100.0, 100.0, LagParams::DEFAULT.refine_reach)
            .expect("a minimum within reach");
        let tau = refined.round() as usize;
        let (x, y) = (&seg[..w], &seg[tau..tau + w]);
        let dot = |a: &[f32], b: &[f32]| {
            a.iter()
                .zip(b)
                .map(|(p, q)| f64::from(*p) * f64::from(*q))
                .sum::<f64>()
        };
        let exact = 1.0 - 2.0 * dot(x, y) / (dot(x, x) + dot(y, y));
        println!("refined {refined}, nd {nd}, exact at {tau}: {exact}");
        assert!((0.0..=2.0).contains(&nd), "nd {nd}");
        assert!((f64::from(nd) - exact).abs() < 1e-3, "nd {nd} against {exact}");
    }

    /// At 8 kHz: a tone of period `period` (lags) whose second harmonic is `second` times
    /// its fundamental, a whole segment long.
    fn tone(det: &PeriodDetector, period: f32, second: f32) -> Vec<f32> {
        (0..det.segment_len())
            .map(|i| {
                let p = 2.0 * std::f32::consts::PI * i as f32 / period;
                p.sin() + second * (2.0 * p).sin()
            })
            .collect()
    }

    #[test]
    fn twice_a_half_period_is_tried_also_where_the_refined_period_is_rejected() {
        // Period 36 with a dominant second harmonic; the full window chose 18, and it
        // correlated better there than the short window does (`strength` 0.999), so the
        // refined period is rejected. The previous frame was at the period.
        let det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        let seg = tone(&det, 36.0, 3.0);
        let (period, local) = det.refine(&seg, 18.0, 8000.0 / 36.0, 0.999);
        assert!(
            (period - 36.0).abs() < 0.5,
            "period {period}, local strength {local}"
        );
        assert!(local > 0.99, "{local}");
    }

    #[test]
    fn the_octave_candidate_reaches_a_period_beyond_the_refinements_reach() {
        // Twice a half period chosen on a falling glide lies about 10 % under the period:
        // 2 · 17 = 34 against 37.4. The refinement's own reach (8 %) stops short of it.
        let det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        let seg = tone(&det, 37.4, 3.0);
        let prev_f0 = 8000.0 / 34.0;
        let half = Walked {
            period: 17.0,
            nd: 0.3,
            nd_between: 0.3,
        };
        let (period, _) = det
            .octave_switch(&seg, half, prev_f0)
            .expect("twice the half period, walked to the period");
        assert!((period - 37.4).abs() < 0.5, "period {period}");
        let short_reach = PeriodDetector::new(
            8000.0,
            55.0,
            600.0,
            LagParams {
                octave_reach: LagParams::DEFAULT.refine_reach,
                ..LagParams::DEFAULT
            },
        );
        assert_eq!(short_reach.octave_switch(&seg, half, prev_f0), None);
    }

    #[test]
    fn four_times_the_period_near_the_previous_f0_wins_beyond_the_octave() {
        // Period 100 lags whose fourth harmonic dominates; the full window chose a quarter of
        // the period (it correlates 0.9 there). The previous frame was at the period: neither
        // twice nor half the choice lies near it, four times it does.
        let det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        let seg: Vec<f32> = (0..det.segment_len())
            .map(|i| {
                let p = 2.0 * std::f32::consts::PI * i as f32 / 100.0;
                p.sin() + 3.0 * (4.0 * p).sin()
            })
            .collect();
        let (period, local) = det.refine(&seg, 25.0, 80.0, 0.9);
        assert!((period - 100.0).abs() < 1.0, "period {period}, local {local}");
        assert!(local > 0.99, "{local}");
        // Without the multiples the quarter period stays.
        let octave_only = PeriodDetector::new(
            8000.0,
            55.0,
            600.0,
            LagParams {
                switch_multiples: 2,
                ..LagParams::DEFAULT
            },
        );
        let (period, _) = octave_only.refine(&seg, 25.0, 80.0, 0.9);
        assert!((period - 25.0).abs() < 1.0, "period {period}");
        // Nor does the switch happen without a previous F0 near four times the choice.
        let (period, _) = det.refine(&seg, 25.0, 120.0, 0.9);
        assert!((period - 25.0).abs() < 1.0, "period {period}");
    }

    #[test]
    fn at_an_onset_twice_the_period_wins_only_when_it_correlates_clearly_better() {
        let det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        // Half the period chosen (the second harmonic dominates): twice it correlates far
        // better, so it wins without a previous F0.
        let seg = tone(&det, 36.0, 3.0);
        let (period, _) = det.refine(&seg, 18.0, 0.0, 0.0);
        assert!((period - 36.0).abs() < 0.5, "period {period}");
        // The period itself: twice it correlates as well, not better, so it stays.
        let seg = tone(&det, 18.0, 0.3);
        let (period, _) = det.refine(&seg, 18.0, 0.0, 0.0);
        assert!((period - 18.0).abs() < 0.5, "period {period}");
    }

    #[test]
    fn the_short_window_follows_a_fast_glide() {
        // Harmonic tones at the turn of a fast glide (log F0 a parabola, an octave 50 ms from
        // the turn, a peak and a valley) whose F0 at the segment's centre is `f0`: the full
        // window's average period is off there (25–44 cents), the short centred window less
        // (2–16 cents). A window as long as the segment allows stands for the full window's
        // averaging.
        let rate = 8000.0f64;
        let long = LagParams {
            refine_periods: f32::INFINITY,
            ..LagParams::DEFAULT
        };
        for f0 in [110.0f64, 180.0, 300.0] {
            for turn in [-1.0f64, 1.0] {
                let mut errors = [0.0f32; 2];
                for (err, params) in errors.iter_mut().zip([LagParams::DEFAULT, long]) {
                    let mut det = PeriodDetector::new(rate as f32, 55.0, 600.0, params);
                    let len = det.segment_len();
                    let centre = len as f64 / 2.0;
                    let f0_at = |i: f64| {
                        let t = (i - centre) / rate;
                        f0 * (turn * (t / 0.05).powi(2)).exp2()
                    };
                    // The phase is F0's integral (midpoint rule), zero at the centre.
                    let mut phase: Vec<f64> = vec![0.0; len];
                    let mid = len / 2;
                    for i in mid + 1..len {
                        phase[i] = phase[i - 1] + 2.0 * std::f64::consts::PI * f0_at(i as f64 - 0.5) / rate;
                    }
                    for i in (0..mid).rev() {
                        phase[i] = phase[i + 1] - 2.0 * std::f64::consts::PI * f0_at(i as f64 + 0.5) / rate;
                    }
                    let seg: Vec<f32> = phase
                        .iter()
                        .map(|&p| {
                            (1..6)
                                .map(|h| (f64::from(h) * p).sin() / f64::from(h))
                                .sum::<f64>() as f32
                        })
                        .collect();
                    let est = det.estimate(&seg, f0 as f32);
                    *err = 1200.0 * (f64::from(est.f0_hz) / f0).log2() as f32;
                }
                let [short, long] = errors;
                println!("f0 {f0}, turn {turn}: short window {short:+.1} cents, long {long:+.1}");
                assert!(short.abs() < 20.0, "f0 {f0}, turn {turn}: {short} cents");
                assert!(
                    short.abs() < 0.7 * long.abs(),
                    "f0 {f0}, turn {turn}: {short} vs {long} cents"
                );
            }
        }
    }
}
