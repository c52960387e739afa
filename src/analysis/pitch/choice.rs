//! The period choice: which peak of the normalised autocorrelation is the period
//! ([`PeriodDetector::choose_lag`]), with the constants of the choice and of the short-window
//! refinement ([`LagParams`]).

use super::{PeriodDetector, NEAR_OCTAVES};

impl PeriodDetector {
    /// The lag of the period: a peak of the normalised autocorrelation, `None` when there is
    /// none. The shortest peak within `peak_tolerance` of the highest wins (a multiple of the
    /// period scores as high as the period itself; half of it, when the second harmonic
    /// dominates, scores lower). A peak at a half or a third of that lag within
    /// `submultiple_tolerance` of it wins next (breathy voice: aspiration noise lifts the
    /// multiples of the period), unless its own odd multiples show it is no period
    /// ([`Self::odd_multiples_hold`], judged over two of them, or at an onset over one for
    /// half the lag); at an onset half the lag wins within `onset_half_tolerance`, and where it
    /// does so beyond `submultiple_tolerance` with an odd multiple in range to confirm it, the
    /// strength of the peak it halved is kept for the voicing decision (`halved_strength`, see
    /// [`super::PeriodEstimate::strength`]). Then a peak within a quarter octave of the
    /// previous frame's F0 that beats the winner by `continuity_margin` continues the contour
    /// there; after `run`
    /// ([`LagParams::steady_frames`]) steady frames it need only come within `jump_cost` of a
    /// winner at a longer lag than that range when its own lag's odd multiples hold
    /// ([`Self::odd_multiples_hold`]; off a steady contour only as
    /// [`Self::holds_off_contour`] allows), within `rise_cost` of one at a shorter lag whose odd
    /// multiples do not or that is no submultiple of the lag of the peak near the previous F0.
    pub(super) fn choose_lag(&mut self, prev_f0_hz: f32, run: u32) -> Option<usize> {
        let (lo, hi) = (self.tau_min, self.tau_max);
        // The interior peaks at lags lo..hi: a flag per lag, then the highest peak's value, in
        // passes without branches (they vectorise; whether a lag is a peak is data, so a
        // branch on it mispredicts often). The searches below read the flags: the first from
        // the shortest lag on until it finds a peak within `peak_tolerance` of the highest, the
        // others a few lags each.
        let lags = hi - lo;
        let mut highest = f32::NEG_INFINITY;
        {
            let (Some(before), Some(at), Some(after), Some(flags)) = (
                self.nacf.get(lo - 1..hi - 1),
                self.nacf.get(lo..hi),
                self.nacf.get(lo + 1..=hi),
                self.peak_flags.get_mut(..lags),
            ) else {
                return None;
            };
            // Indexed (over the zipped slices it does not vectorise).
            let (before, at, after) = (&before[..lags], &at[..lags], &after[..lags]);
            for i in 0..lags {
                flags[i] = u32::from((at[i] >= before[i]) & (at[i] > after[i]));
            }
            // The highest in eight lanes, by comparison (one running maximum does not
            // vectorise, nor does `f32::max`'s NaN rule; the values are never NaN, and the
            // maximum does not depend on the order).
            let mut lanes = [f32::NEG_INFINITY; 8];
            let (values, marks) = (at.chunks_exact(8), flags.chunks_exact(8));
            let larger = |m: f32, v: f32| if v > m { v } else { m };
            for (&v, &f) in values.remainder().iter().zip(marks.remainder()) {
                highest = larger(highest, if f != 0 { v } else { f32::NEG_INFINITY });
            }
            for (vs, fs) in values.zip(marks) {
                for ((l, &v), &f) in lanes.iter_mut().zip(vs).zip(fs) {
                    *l = larger(*l, if f != 0 { v } else { f32::NEG_INFINITY });
                }
            }
            highest = lanes.iter().fold(highest, |m, &l| larger(m, l));
        }
        let flags = self.peak_flags.get(..lags).unwrap_or_default();
        let nacf = self.nacf.as_slice();
        let value = |tau: usize| nacf.get(tau).copied().unwrap_or(f32::NEG_INFINITY);
        // The peaks within [from, to], shortest first.
        let peaks_in = move |from: usize, to: usize| {
            (from.max(lo)..=to.min(hi - 1)).filter(move |&tau| flags.get(tau - lo).is_some_and(|&f| f != 0))
        };
        // The highest peak within [from, to] (the longest of equals).
        let best_in =
            |from: usize, to: usize| peaks_in(from, to).max_by(|&a, &b| value(a).total_cmp(&value(b)));
        let p = &self.lag_params;
        let mut tau = peaks_in(lo, hi).find(|&tau| value(tau) >= highest - p.peak_tolerance)?;
        'shorter: loop {
            for k in [2.0f32, 3.0] {
                let centre = tau as f32 / k;
                let reach = (centre * 0.04).max(1.0);
                let (from, to) = (
                    (centre - reach).floor() as usize,
                    (centre + reach).ceil() as usize,
                );
                // Half or a third of the lag must be a period by its own odd multiples
                // ([`Self::odd_multiples_hold`]). Judged where two of them lie in range: before
                // a vowel whose second harmonic sits on F1 (/h/ or frication through the tract,
                // 245 Hz under a 490 Hz F1: `voicing_eval`, fricatives, 8.71–8.74 s) half the
                // period comes within the tolerance, its odd multiples 0.1 under the even ones;
                // one odd multiple against one even one says little mid-voice (aspiration lifts
                // one multiple or another: judging a lone pair cost breathy voice 0.005–0.024).
                // At an onset (no contour to hold) half the lag is judged on one: on a falling
                // glide the full window smears the period's correlation and half of it comes
                // within the tolerance, its odd multiples troughs or lower peaks.
                // At an onset half the lag may lie further under it (`onset_half_tolerance`):
                // a breathy onset has no contour to hold, and aspiration lifts two periods
                // 0.11–0.19 over the period (`voicing_eval`, breathy: seed 1 3.80 s, seed 2
                // 5.94 s, seed 3 at 44.1 kHz 4.37 s, where three halves correlate within
                // 0.03–0.05 of two).
                let onset_half = prev_f0_hz <= 0.0 && k == 2.0;
                let min_count = if onset_half { 1 } else { 2 };
                let tolerance = if onset_half {
                    p.onset_half_tolerance
                } else {
                    p.submultiple_tolerance
                };
                if let Some(t) = best_in(from, to).filter(|&t| {
                    value(t) >= value(tau) - tolerance
                        && self.odd_multiples_hold(t, min_count, &best_in, &value)
                }) {
                    // Taken beyond the ordinary tolerance, the half keeps the strength of the
                    // peak it halved where an odd multiple in range confirms it: the window
                    // correlates at twice the period, and the half's own peak is no measure of
                    // the voice's periodicity where aspiration lifts the multiples.
                    if value(t) < value(tau) - p.submultiple_tolerance && self.odd_multiple_in_range(t) {
                        self.halved_strength = Some(value(tau));
                    }
                    tau = t;
                    continue 'shorter;
                }
            }
            break;
        }
        if prev_f0_hz > 0.0 {
            let prev_tau = self.rate / prev_f0_hz;
            let spread = NEAR_OCTAVES.exp2();
            let (from, to) = (
                (prev_tau / spread).ceil() as usize,
                (prev_tau * spread).floor() as usize,
            );
            // On a steady contour ([`LagParams::steady_frames`]), a jump more than a quarter
            // octave down (in practice an octave or more) costs `jump_cost` where the previous
            // period's odd multiples hold, one up
            // `rise_cost` where the choice's odd multiples do not (it is likely half the
            // period, smeared less by a fast glide than the period itself) or where it is no
            // submultiple of the contour's peak (below).
            // The frame after an onset whose choice halved a higher peak (`halved_before`)
            // counts as steady: its window holds the same aspiration (`voicing_eval`, breathy,
            // seed 1, 3.81 s: 57 Hz for 174 Hz after the onset's 172 Hz).
            // Off a steady contour the octave-low cost holds only a contour's peak that is a
            // period by all its multiples against a choice at about twice its lag
            // ([`Self::holds_off_contour`]).
            let steady = run >= p.steady_frames || self.after_half;
            let lower = tau > to;
            // A rise of more than `far_rise_octaves` (a third of the period or less: a
            // formant's ringing within each cycle where the voice correlates weakly at its
            // period) costs `far_rise_cost` where the choice's multiples do not all hold.
            let far_rise = steady
                && (prev_tau / tau as f32).log2() >= p.far_rise_octaves
                && !self.multiples_hold(tau, &best_in, &value);
            let near = best_in(from, to);
            // A rise to a lag that is no submultiple of the contour's peak (not within 4 % of a
            // half, a third, …: not the same voice's period slipping to a harmonic) is another
            // peak, not the voice: in creak, a lag between two cycles of alternating length.
            let harmonic = near.is_none_or(|t| is_submultiple(tau, t));
            let higher = steady
                && tau < from
                && (far_rise || !harmonic || !self.odd_multiples_hold(tau, 1, &best_in, &value));
            let margin = |t: usize| {
                if far_rise {
                    -p.far_rise_cost
                } else if higher {
                    -p.rise_cost
                } else if lower
                    && self.odd_multiples_hold(t, p.jump_check_multiples, &best_in, &value)
                    && (steady || self.holds_off_contour(t, tau, &best_in, &value))
                {
                    -p.jump_cost
                } else {
                    p.continuity_margin
                }
            };
            let kept = near.filter(|&t| value(t) >= value(tau) + margin(t));
            // The contour's candidate, for the decision with the next frame
            // ([`super::unconfirmed_jump`]).
            self.near_prev_lag = near;
            if kept.is_some() {
                self.free_lag = Some(tau).filter(|&t| kept != Some(t));
                return kept;
            }
        }
        Some(tau)
    }

    /// Whether lag `t`'s multiples from two (those within the lag range) correlate on average
    /// within [`LagParams::multiple_deficit`] of `t` itself: a period's do (each is a period
    /// too), a formant's ringing within each cycle does not reach into the next cycles (at a
    /// third of the period, two thirds of it is a trough). True where no multiple is in range.
    /// A multiple with no peak near it counts as −1. `best_in` and `value` are
    /// [`Self::choose_lag`]'s.
    fn multiples_hold(
        &self,
        t: usize,
        best_in: &impl Fn(usize, usize) -> Option<usize>,
        value: &impl Fn(usize) -> f32,
    ) -> bool {
        let near = |centre: f32| peak_near(centre, best_in, value);
        let (mut deficit, mut count) = (0.0f32, 0u32);
        let v = value(t);
        let t = t as f32;
        let mut m = 2.0f32;
        while t * m * 1.04 < self.tau_max as f32 {
            deficit += v - near(t * m);
            count += 1;
            m += 1.0;
        }
        count == 0 || deficit <= self.lag_params.multiple_deficit * count as f32
    }

    /// Whether the peak near the previous F0, at lag `t`, holds against a choice at `tau`
    /// octave-low off a steady contour (a contour of one frame, or at an onset's next frame):
    /// `tau` is under [`LagParams::off_contour_jump_ratio`] times `t` (about an octave, not
    /// three periods), `t`'s multiples hold ([`Self::multiples_hold`]) and its odd multiples
    /// correlate within [`LagParams::off_contour_odd_deficit`] of the even ones below them,
    /// judged on one. A breathy onset whose next frame falls to two periods as aspiration
    /// lifts them passes (`voicing_eval`, breathy, seed 2 5.96 s: 51 lags at 0.49, 103 at
    /// 0.66); F1's ringing at two or three times a male voice's F0, which an onset took and
    /// the next frame leaves for the period, does not (the male sentences at 44.1 kHz,
    /// 13.09 s: its odd multiple 0.27 under the period; 4.34 s: the period three times its
    /// lag, every multiple of the ringing a peak).
    fn holds_off_contour(
        &self,
        t: usize,
        tau: usize,
        best_in: &impl Fn(usize, usize) -> Option<usize>,
        value: &impl Fn(usize) -> f32,
    ) -> bool {
        let p = &self.lag_params;
        (tau as f32) < p.off_contour_jump_ratio * t as f32
            && self.odd_multiples_within(t, 1, p.off_contour_odd_deficit, best_in, value)
            && self.multiples_hold(t, best_in, value)
    }

    /// Whether three times lag `t` (its first odd multiple) lies in the lag range, as
    /// [`Self::odd_multiples_hold`] counts it.
    fn odd_multiple_in_range(&self, t: usize) -> bool {
        t as f32 * 3.0 * 1.04 < self.tau_max as f32
    }

    /// Whether lag `t`'s odd multiples from three (those within the lag range) correlate
    /// about as well as the even multiples just below them: on average within
    /// [`LagParams::odd_multiple_deficit`]. True where fewer than `min_count` odd multiples
    /// are in range: with none (a lag over a third of the longest, an F0 under about 3.1 times
    /// the floor) the octave-low cost then applies unchecked, the rise cost not at all (turning
    /// the low cost off there instead cost breathy voice 0.037 on one run; docs/analyzer.md,
    /// "Period"); the octave-low cost asks for two ([`LagParams::jump_check_multiples`]). A
    /// multiple with no peak near it counts as −1. A true period's multiples all do (in breathy voice
    /// aspiration lifts one or another, not every second); half a period's odd multiples are
    /// troughs, or lower peaks where the second harmonic dominates. `best_in` and `value` are
    /// [`Self::choose_lag`]'s: the highest peak within a range of lags, and a peak's value.
    fn odd_multiples_hold(
        &self,
        t: usize,
        min_count: u32,
        best_in: &impl Fn(usize, usize) -> Option<usize>,
        value: &impl Fn(usize) -> f32,
    ) -> bool {
        self.odd_multiples_within(t, min_count, self.lag_params.odd_multiple_deficit, best_in, value)
    }

    /// [`Self::odd_multiples_hold`] with the average deficit allowed `max_deficit`.
    fn odd_multiples_within(
        &self,
        t: usize,
        min_count: u32,
        max_deficit: f32,
        best_in: &impl Fn(usize, usize) -> Option<usize>,
        value: &impl Fn(usize) -> f32,
    ) -> bool {
        let near = |centre: f32| peak_near(centre, best_in, value);
        let (mut deficit, mut count) = (0.0f32, 0u32);
        let t = t as f32;
        let mut m = 3.0f32;
        while t * m * 1.04 < self.tau_max as f32 {
            deficit += near(t * (m - 1.0)) - near(t * m);
            count += 1;
            m += 2.0;
        }
        count < min_count || deficit <= max_deficit * count as f32
    }
}

/// The constants of the period choice ([`PeriodDetector::choose_lag`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LagParams {
    /// A peak of the normalised autocorrelation this close to the highest may be the period.
    pub peak_tolerance: f32,
    /// A peak at a half or a third of the chosen lag this close to it is the period.
    pub submultiple_tolerance: f32,
    /// At an onset (no previous F0), a peak at half the chosen lag this close to it is the
    /// period (with its odd multiples' check as for `submultiple_tolerance`).
    pub onset_half_tolerance: f32,
    /// A peak near the previous frame's F0 that beats the choice by this much continues the
    /// contour (the choice is then likely half the period, a dominant second harmonic).
    pub continuity_margin: f32,
    /// The refinement's window, in periods of the chosen lag (the pairs' span is one period
    /// more).
    pub refine_periods: f32,
    /// How far the refinement may move the period, as a fraction of it.
    pub refine_reach: f32,
    /// The short window's normalised autocorrelation needed to move to twice or half the
    /// period near the previous frame's F0, or to twice it at an onset.
    pub switch_strength: f32,
    /// How much better twice the period must correlate on the short window at an onset (no
    /// previous F0) to replace the period.
    pub onset_double_margin: f32,
    /// How far the walk from twice or half the period may move it, as a fraction of it.
    pub octave_reach: f32,
    /// With a previous F0, where neither twice nor half the period switches, the short window
    /// also tries three times up to this many times the period and the same fractions of it
    /// (2: none beyond the octave).
    pub switch_multiples: u32,
    /// After this many frames in a row, each within a quarter octave of the one before, a
    /// choice more than a quarter octave longer than the previous period (in practice a
    /// multiple of it, an octave-low jump: aspiration noise lifts
    /// two or three periods of a breathy voice over the period itself) ...
    pub steady_frames: u32,
    /// ... loses to a peak near the previous F0 unless it beats that by this much, where the
    /// odd multiples of that peak's lag hold ([`PeriodDetector::odd_multiples_hold`]).
    pub jump_cost: f32,
    /// After the same steady frames, a choice at a shorter lag than a quarter octave under
    /// the previous period whose odd multiples do not hold (likely half the period: on a fast
    /// glide the full window smears the period's correlation more than half of it), or that
    /// is no submultiple of the peak near the previous F0 (not within 4 % of a half, a third,
    /// … of its lag: in creak, a lag between two cycles of alternating length), loses to that
    /// peak unless it beats it by this much.
    pub rise_cost: f32,
    /// How much lower, on average, the odd multiples of a lag may correlate than the even
    /// ones just below them for it to be a period.
    pub odd_multiple_deficit: f32,
    /// The octave-low cost's check of the previous period's odd multiples
    /// ([`PeriodDetector::odd_multiples_hold`]) passes where fewer than this many lie in the
    /// lag range: one pair is no evidence of half a period (aspiration lifts one multiple or
    /// another, and one odd multiple 0.1 under the even one below it is as likely a period's),
    /// a deficit repeated at two or more is.
    pub jump_check_multiples: u32,
    /// Off a steady contour the octave-low cost applies only to a choice under this many
    /// times the lag of the peak near the previous F0 ([`PeriodDetector::holds_off_contour`]).
    pub off_contour_jump_ratio: f32,
    /// … and where that peak's odd multiples correlate on average within this much of the
    /// even ones below them (judged on one).
    pub off_contour_odd_deficit: f32,
    /// After the same steady frames, a choice at least this many octaves over the previous F0
    /// (a third of the period or less) whose multiples do not all hold
    /// ([`PeriodDetector::multiples_hold`]) …
    pub far_rise_octaves: f32,
    /// … loses to a peak near the previous F0 unless it beats that by this much.
    pub far_rise_cost: f32,
    /// How much lower, on average, a lag's multiples may correlate than the lag itself for
    /// [`PeriodDetector::multiples_hold`].
    pub multiple_deficit: f32,
    /// Where a frame's F0 jumped more than a quarter octave from the previous frame's, the
    /// next frame is given the previous frame's F0 instead as its continuity hint, and the
    /// contour's run as before the jump, when that contour had lasted at least this many
    /// steady frames ([`PeriodDetector::continuity_hint`]).
    pub resume_run: u32,
}

impl LagParams {
    pub(crate) const DEFAULT: LagParams = LagParams {
        peak_tolerance: 0.04,
        submultiple_tolerance: 0.1,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): breathy voice's gross errors 2.3 / 1.6
        // / 3.6 / 4.9 -> 2.1 / 1.1 / 3.1 / 4.7 %, no voice's accuracy lower; 0.21-0.23 measure
        // the same, 0.2 keeps 0.3 point more on 44.1 kHz, 0.24-0.25 cost the low male
        // sentences on seed 2 0.001, 0.3 creak 0.001-0.005. Thirds judged so too cost breathy
        // voice 0.021 at 44.1 kHz.
        onset_half_tolerance: 0.22,
        continuity_margin: 0.02,
        refine_periods: 2.5,
        refine_reach: 0.08,
        switch_strength: 0.85,
        // 0.02, 0.05 and 0.1 measure the same on the fast glides (16 and 44.1 kHz, seeds 1 and
        // 2); at 0.02 the 590 Hz harmonic tone of `finds_the_period_of_a_harmonic_tone` (a
        // period of 13.56 lags at 8 kHz) comes out an octave low.
        onset_double_margin: 0.1,
        // Twice the refinement's: on a falling glide twice the half period that the full
        // window chose lay 9–10 % under the period (`voicing_eval`, fast glides).
        octave_reach: 0.16,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): 4 against 2 gains the fast glides 0.011
        // on seed 1 and creak 0.004 on seed 2, no voice lower; 8 adds 0.001 on the male
        // sentences.
        switch_multiples: 4,
        // `voicing_eval` (16 kHz seeds 1 and 2, 44.1 kHz): without the odd multiples' check a
        // cost of 0.1 gained breathy voice only 0.003–0.008, and 0.2 locked a contour that
        // had started an octave high in frication (fricatives −0.011, −0.015 at 44.1 kHz).
        // With it (0.08; 0.1 cost the glide sentences 0.006 at 44.1 kHz), 0.2 gains breathy
        // voice 0.005–0.013 less than 0.25.
        steady_frames: 2,
        jump_cost: 0.25,
        odd_multiple_deficit: 0.08,
        // `voicing_eval` (16 kHz seeds 1 and 2, 44.1 kHz seeds 1 and 3): 2 against 1 takes
        // breathy voice from 0.920 to 0.943 on seed 1 (0.808 to 0.862 on seed 3 at 44.1 kHz);
        // a tolerance of 0.12 for all counts instead held contours an octave high in
        // frication (fricatives -0.003 and -0.007).
        jump_check_multiples: 2,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): breathy voice 0.953 / 0.953 / 0.863 /
        // 0.868 -> 0.953 / 0.961 / 0.870 / 0.896, no voice lower. The cost off a steady contour
        // unchecked cost the male sentences at 44.1 kHz 0.003 (gross 0.9 -> 2.4 %); a ratio of
        // 3.5 (three periods too) 0.002 there (gross 2.2 %); a deficit of 0.1-0.12 loses
        // breathy voice's gain at 44.1 kHz (0.13 on its odd multiple), 0.25 also takes the
        // female sentences' gross on seed 3 at 44.1 kHz 2.2 -> 1.8 % (0.25 on the odd multiple,
        // the ringing's 0.26-0.27), 0.3 costs the male sentences at 44.1 kHz 0.001.
        off_contour_jump_ratio: 2.5,
        off_contour_odd_deficit: 0.2,
        // 0.05 and 0.1 measure alike on accuracy (fast glides at 44.1 kHz −0.005 with either,
        // +0.008 to +0.011 on seed 2); 0.1 removes more of the octave-high frames (fast glides'
        // gross 3.4 → 1.9 % against 2.4 % on seed 1); 0.25 cost fast glides 0.007 at 44.1 kHz.
        // For a rise that is no submultiple (four runs, 16 and 44.1 kHz, seeds 1-3), 0.02 and
        // 0.05 gain creak less (seed 3 at 44.1 kHz 0.438 and 0.439 against 0.441), 0.2 costs
        // creak at 44.1 kHz 0.003 and fast glides on seed 1 0.002; without the submultiple
        // exemption (a rise by an octave) 0.02 held the female sentences at 44.1 kHz an octave
        // low (0.947 -> 0.936).
        rise_cost: 0.1,
        // `voicing_eval` (16 kHz seeds 1 and 2, 44.1 kHz), with the next frame's check
        // ([`super::unconfirmed_jump`]): 1.4 octaves and 0.2 take the male sentences' gross
        // errors from 3.9 to 1.6 % on seed 2; without the multiples' check (0.1) the far rise
        // cost also held breathy voice's onsets at three periods (seed 1 4.7 -> 6.5 % gross);
        // 0.2 there 2.2 %, a cost of 0.3 1.6-2.2 % but fast glides -0.002.
        far_rise_octaves: 1.4,
        far_rise_cost: 0.2,
        multiple_deficit: 0.1,
        // 0 (and 2) cost the glide sentences 0.007 at 44.1 kHz (a contour that had started
        // an octave high at an onset was held there: its recovery undone); 4 measures the
        // same as 3 on accuracy, 5 loses breathy voice's gain (seed 1 -0.008).
        resume_run: 3,
    };
}

/// Whether lag `short` is within 4 % of a half, a third, … of lag `long` (a whole multiple of
/// it, two or more times), or within one lag of it: integer lags round a short period by up to
/// one lag, more than 4 % of it at an F0 ceiling over about 650 Hz at 16 kHz.
fn is_submultiple(short: usize, long: usize) -> bool {
    let k = (long as f32 / short as f32).round();
    let off = (long as f32 - k * short as f32).abs();
    k >= 2.0 && off <= (0.04 * k * short as f32).max(1.0)
}

/// The highest peak within 4 % of lag `centre` (at least one lag), −1 where there is none
/// (the multiples checks of [`PeriodDetector::choose_lag`]; `best_in` and `value` are its).
fn peak_near(
    centre: f32,
    best_in: &impl Fn(usize, usize) -> Option<usize>,
    value: &impl Fn(usize) -> f32,
) -> f32 {
    let reach = (centre * 0.04).max(1.0);
    best_in(
        (centre - reach).floor() as usize,
        (centre + reach).ceil() as usize,
    )
    .map_or(-1.0, value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_submultiple_is_judged_within_one_lag_at_short_lags() {
        // Lag 11 is twice 5 within one lag, 10 % of it: a true octave at a high F0 ceiling.
        assert!(is_submultiple(5, 11), "one lag off");
        assert!(is_submultiple(32, 64) && is_submultiple(32, 97));
        assert!(!is_submultiple(32, 80) && !is_submultiple(32, 40));
    }

    /// A detector at 8 kHz (lags 13–146) whose normalised autocorrelation has the given peaks
    /// (each with neighbours 0.05 lower) and is 0 elsewhere.
    fn with_peaks(params: LagParams, peaks: &[(usize, f32)]) -> PeriodDetector {
        let mut det = PeriodDetector::new(8000.0, 55.0, 600.0, params);
        det.nacf.fill(0.0);
        for &(tau, v) in peaks {
            det.nacf[tau] = v;
            det.nacf[tau - 1] = v - 0.05;
            det.nacf[tau + 1] = v - 0.05;
        }
        det
    }

    #[test]
    fn an_onset_does_not_take_half_the_period_whose_odd_multiples_are_low() {
        // A falling glide's first voiced frame (`voicing_eval`, fast glides, seed 1, 1.23 s,
        // 258 Hz): the full window smears the period (31 lags), and half of it comes within
        // the submultiple tolerance; its odd multiples (46, 77) lie 0.2 under the even ones.
        let peaks = [(15, 0.820), (31, 0.866), (46, 0.622), (62, 0.496), (77, 0.293)];
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(0.0, 0), Some(31), "onset");
        // Two odd multiples lie in range, so the half is no period mid-voice either.
        assert_eq!(det.choose_lag(8000.0 / 15.0, 0), Some(31));
        // A half with one odd multiple in range (an F0 of 3.1–5.2 times the floor: here 200 Hz
        // over a 100 Hz period) is judged on that one at an onset, and on none mid-voice.
        let one = [(40, 0.820), (80, 0.866), (120, 0.620)];
        let mut det = with_peaks(LagParams::DEFAULT, &one);
        assert_eq!(det.choose_lag(0.0, 0), Some(80), "onset, one odd multiple");
        assert_eq!(det.choose_lag(200.0, 0), Some(40), "mid-voice, one odd multiple");
        // Where every multiple of the half is a peak about as high (aspiration lifting the
        // multiples of a breathy voice's period), the half is the period at an onset too.
        let every: Vec<(usize, f32)> = (1..=9)
            .map(|k| (15 * k + k / 2, if k == 2 { 0.866 } else { 0.820 }))
            .collect();
        let mut held = with_peaks(LagParams::DEFAULT, &every);
        assert_eq!(held.choose_lag(0.0, 0), Some(15));
    }

    #[test]
    fn a_breathy_onset_takes_half_the_lag_further_under_it_and_keeps_its_strength() {
        // A breathy onset at 174 Hz (`voicing_eval`, breathy, seed 1, 3.80 s): aspiration lifts
        // two periods (92) 0.18 over the period (46), whose odd multiple (three periods, 138)
        // correlates within 0.03 of two.
        let peaks = [
            (22, 0.37),
            (34, 0.19),
            (46, 0.49),
            (57, 0.24),
            (69, 0.18),
            (79, 0.27),
            (92, 0.67),
            (101, 0.28),
            (116, 0.33),
            (129, 0.19),
            (138, 0.64),
        ];
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(0.0, 0), Some(46));
        // The voicing decision sees the strength of the two periods, which the window holds.
        assert_eq!(det.voicing_strength(0.49), 0.67);
        // With the ordinary tolerance (0.1) two periods win, with their own strength.
        let mut ordinary = with_peaks(
            LagParams {
                onset_half_tolerance: LagParams::DEFAULT.submultiple_tolerance,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(ordinary.choose_lag(0.0, 0), Some(92));
        assert_eq!(ordinary.voicing_strength(0.67), 0.67);
        // Mid-voice (here a previous F0 near none of these peaks) the tolerance stays the
        // ordinary one.
        let mut mid = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(mid.choose_lag(8000.0 / 60.0, 0), Some(92));
        // A half whose odd multiples fall short is no period (three halves 0.3 under two).
        let low: Vec<(usize, f32)> = peaks
            .iter()
            .map(|&(t, v)| (t, if t == 138 { 0.37 } else { v }))
            .collect();
        let mut det = with_peaks(LagParams::DEFAULT, &low);
        assert_eq!(det.choose_lag(0.0, 0), Some(92));
        // Where no odd multiple lies in range (seed 2, 5.94 s, 155 Hz: three halves at 155 lags)
        // the half wins, but keeps its own strength.
        let none = [
            (18, 0.35),
            (26, 0.32),
            (52, 0.47),
            (78, 0.16),
            (103, 0.58),
            (129, 0.28),
        ];
        let mut det = with_peaks(LagParams::DEFAULT, &none);
        assert_eq!(det.choose_lag(0.0, 0), Some(52));
        assert_eq!(det.voicing_strength(0.47), 0.47);
        // Within the ordinary tolerance the half keeps its own strength too.
        let close = [(46, 0.60), (92, 0.67), (138, 0.64)];
        let mut det = with_peaks(LagParams::DEFAULT, &close);
        assert_eq!(det.choose_lag(0.0, 0), Some(46));
        assert_eq!(det.voicing_strength(0.60), 0.60);
    }

    #[test]
    fn the_frame_after_a_halved_onset_holds_its_contour_against_an_octave_low_jump() {
        // The frame after the breathy onset of the test above (`voicing_eval`, breathy, seed 1,
        // 3.81 s, hinted with the onset's 172 Hz): three periods (139) beat the period (47) by
        // 0.20, within the jump cost (0.25) of a steady contour.
        let peaks = [
            (23, 0.25),
            (35, 0.26),
            (47, 0.52),
            (58, 0.29),
            (70, 0.20),
            (82, 0.28),
            (92, 0.65),
            (104, 0.14),
            (116, 0.17),
            (127, 0.27),
            (139, 0.72),
        ];
        let prev_f0 = 8000.0 / 46.4;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        det.after_half = true;
        assert_eq!(det.choose_lag(prev_f0, 0), Some(47));
        // After any other onset the contour is one frame old, no steady contour: three periods.
        det.after_half = false;
        assert_eq!(det.choose_lag(prev_f0, 0), Some(139));
    }

    #[test]
    fn off_a_steady_contour_only_a_period_by_its_multiples_holds_against_an_octave_low_jump() {
        // The frame after a breathy onset at 157 Hz (`voicing_eval`, breathy, seed 2, 5.96 s;
        // the onset took the period without halving): aspiration lifts two periods (103) 0.17
        // over the period (51), which has no odd multiple in range.
        let peaks = [
            (18, 0.23),
            (43, 0.29),
            (51, 0.49),
            (60, 0.26),
            (68, 0.15),
            (85, 0.19),
            (93, 0.25),
            (103, 0.66),
            (111, 0.44),
            (121, 0.20),
        ];
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(157.2, 0), Some(51));
        assert_eq!(det.choose_lag(157.2, 1), Some(51));
        // Without the rule (a ratio that no jump is under) two periods win.
        let mut free = with_peaks(
            LagParams {
                off_contour_jump_ratio: 0.0,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(free.choose_lag(157.2, 0), Some(103));
        // F1's ringing at twice a male voice's F0, which the onset took (the male sentences at
        // 44.1 kHz, 13.09 s, decimated to 8.82 kHz): its odd multiple lies 0.27 under the
        // period, so the period wins.
        let ringing = [
            (17, 0.59),
            (34, 0.61),
            (51, 0.54),
            (68, 0.75),
            (103, 0.48),
            (137, 0.59),
        ];
        let mut det = with_peaks(LagParams::DEFAULT, &ringing);
        assert_eq!(det.choose_lag(8000.0 / 34.0, 0), Some(68));
        // On a steady contour the jump cost holds it (one odd multiple judges nothing there).
        assert_eq!(det.choose_lag(8000.0 / 34.0, 2), Some(34));
        // The ringing at three times the F0, every multiple a peak (4.34 s): the period's lag
        // is three times the ringing's, past the ratio.
        let third = [(33, 0.71), (65, 0.64), (98, 0.83), (131, 0.59)];
        let mut det = with_peaks(LagParams::DEFAULT, &third);
        assert_eq!(det.choose_lag(8000.0 / 33.0, 0), Some(98));
        let mut wide = with_peaks(
            LagParams {
                off_contour_jump_ratio: 3.5,
                ..LagParams::DEFAULT
            },
            &third,
        );
        assert_eq!(wide.choose_lag(8000.0 / 33.0, 0), Some(33));
    }

    #[test]
    fn a_steady_contour_does_not_jump_an_octave_low_in_aspiration() {
        // Breathy voice at 257 Hz (`voicing_eval`, breathy, 2.64 s): aspiration lifts two and
        // four periods over the period; the odd multiple (three periods) holds.
        let peaks = [(31, 0.820), (63, 0.923), (94, 0.846), (126, 0.878)];
        let prev_f0 = 8000.0 / 31.0;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 2), Some(31), "steady contour");
        // Not yet steady the period holds too, its multiples all a period's
        // ([`PeriodDetector::holds_off_contour`]); without that rule, or without the cost, two
        // periods win.
        assert_eq!(det.choose_lag(prev_f0, 1), Some(31));
        let mut unsteady = with_peaks(
            LagParams {
                off_contour_jump_ratio: 0.0,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(unsteady.choose_lag(prev_f0, 1), Some(63));
        let mut free = with_peaks(
            LagParams {
                jump_cost: -LagParams::DEFAULT.continuity_margin,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(free.choose_lag(prev_f0, 2), Some(63));
    }

    #[test]
    fn one_low_odd_multiple_does_not_let_a_steady_contour_jump_an_octave_low() {
        // Breathy voice at 252 Hz (`voicing_eval`, breathy, seed 1, 2.70 s, eight frames at
        // 126 Hz before): two and four periods beat the period, and its one odd multiple in
        // range (three periods, 95) lies 0.106 under the even one below it.
        let peaks = [(32, 0.722), (63, 0.850), (95, 0.744), (127, 0.906)];
        let prev_f0 = 8000.0 / 31.67;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 10), Some(32));
        let mut one = with_peaks(
            LagParams {
                jump_check_multiples: 1,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(one.choose_lag(prev_f0, 10), Some(63));
    }

    #[test]
    fn a_contour_an_octave_high_is_not_held_where_its_odd_multiples_are_low() {
        // A 245 Hz voice whose contour started at 490 Hz in frication (`voicing_eval`,
        // fricatives, 44.1 kHz, 8.74 s, decimated to 8.82 kHz): every multiple of the half
        // period is a peak, the odd ones 0.10–0.11 under the even ones before them.
        let peaks = [
            (18, 0.890),
            (36, 0.992),
            (54, 0.879),
            (71, 0.981),
            (89, 0.882),
            (107, 0.989),
            (125, 0.884),
            (143, 0.985),
        ];
        let prev_f0 = 8000.0 / 18.0;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 5), Some(36));
        let mut unchecked = with_peaks(
            LagParams {
                odd_multiple_deficit: f32::INFINITY,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(unchecked.choose_lag(prev_f0, 5), Some(18));
    }

    #[test]
    fn half_the_period_is_no_period_where_its_odd_multiples_fall_short() {
        // A 245 Hz vowel after /h/, its second harmonic on F1 (`voicing_eval`, fricatives,
        // seed 1, 8.74 s): half the period (16 lags) correlates within the submultiple
        // tolerance of the period (32), but its odd multiples (48, 80, 112) lie 0.10–0.12
        // under the even ones. An onset, so no contour decides.
        let peaks = [
            (16, 0.888),
            (32, 0.980),
            (48, 0.878),
            (64, 0.987),
            (80, 0.879),
            (96, 0.974),
            (112, 0.857),
            (128, 0.965),
        ];
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(0.0, 0), Some(32));
        let mut unchecked = with_peaks(
            LagParams {
                odd_multiple_deficit: f32::INFINITY,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(unchecked.choose_lag(0.0, 0), Some(16));
        // A breathy voice at 250 Hz whose choice fell on two periods (`voicing_eval`,
        // breathy, seed 1, 2.66 s): the period has one odd multiple in range (three
        // periods), 0.096 under two periods (more than the 0.08 the odd multiples may lack).
        // Mid-voice one pair does not judge it: the period is taken. At an onset half the
        // lag is judged on one pair (a falling glide's first frame,
        // `an_onset_does_not_take_half_the_period_whose_odd_multiples_are_low`), and two
        // periods stay: measured on the four runs, the two rules together score within 0.001
        // of the better of each alone on every voice (docs/analyzer.md, "Half a period at an
        // onset, and one odd multiple").
        let breathy = [(32, 0.777), (63, 0.827), (96, 0.731)];
        let mut det = with_peaks(LagParams::DEFAULT, &breathy);
        assert_eq!(det.choose_lag(250.0, 0), Some(32), "mid-voice");
        assert_eq!(det.choose_lag(0.0, 0), Some(63), "onset");
    }

    #[test]
    fn a_steady_contour_does_not_rise_to_a_third_of_its_period_on_a_formants_ringing() {
        // A male voice at 89 Hz whose cycles alternate (`voicing_eval`, male sentences, seed
        // 2, 1.23 s): the period correlates at 0.60, a formant ringing within each cycle at a
        // third of it at 0.66. Two thirds of the period is no peak, so the ringing is no
        // period; its odd multiple (three times it, the period) holds, so the rise cost does
        // not apply.
        let peaks = [(30, 0.66), (90, 0.60)];
        let prev_f0 = 8000.0 / 90.0;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 2), Some(90), "steady contour");
        assert_eq!(det.choose_lag(prev_f0, 1), Some(30), "not yet steady");
        let mut free = with_peaks(
            LagParams {
                far_rise_cost: -LagParams::DEFAULT.continuity_margin,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(free.choose_lag(prev_f0, 2), Some(30));
        // Where every multiple of the shorter lag is a peak about as high, it is a period.
        let every: Vec<(usize, f32)> = (1..=4)
            .map(|k| (30 * k, if k == 3 { 0.60 } else { 0.66 }))
            .collect();
        let mut held = with_peaks(LagParams::DEFAULT, &every);
        assert_eq!(held.choose_lag(prev_f0, 2), Some(30));
    }

    #[test]
    fn the_choice_before_the_contours_step_is_kept_where_the_step_moves_it() {
        // `voicing_eval`, onsets and offsets, seed 1, 3.31 s: a formant's ringing at 365 Hz
        // (lag 22, 0.301) over a steady contour at 79 Hz (lag 101, 0.184): the far-rise cost
        // moves the choice to the contour's peak, and the lag it moved from is kept for the
        // voicing decision ([`PeriodDetector::free_estimate`]).
        let peaks = [(22, 0.301), (101, 0.184)];
        let prev_f0 = 8000.0 / 101.4;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 21), Some(101));
        assert_eq!(det.free_lag, Some(22));
        // Not yet steady, the choice stands: no lag moved from (the estimate clears it per
        // call; so does a step to the lag the choice had).
        det.free_lag = None;
        assert_eq!(det.choose_lag(prev_f0, 1), Some(22));
        assert_eq!(det.free_lag, None);
        let mut near = with_peaks(LagParams::DEFAULT, &[(101, 0.9)]);
        assert_eq!(near.choose_lag(prev_f0, 21), Some(101));
        assert_eq!(near.free_lag, None);
    }

    #[test]
    fn a_steady_contour_does_not_rise_to_a_lag_that_is_no_submultiple_of_its_period() {
        // Creak at 75 Hz whose cycles alternate in length (`voicing_eval`, creaky, seed 1,
        // 10.49 s; 97.9 Hz before the rule): a peak at 82 lags, 0.27 octave over the contour,
        // beats the period (104) by 0.04. 104 / 82 is no whole number, and 3 × 82 lies past
        // the longest lag, so the odd multiples' test passes it.
        let peaks = [
            (22, 0.226),
            (70, 0.157),
            (82, 0.505),
            (92, 0.405),
            (104, 0.464),
            (115, 0.180),
        ];
        let prev_f0 = 77.6;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 7), Some(104), "steady contour");
        assert_eq!(det.choose_lag(prev_f0, 1), Some(82), "not yet steady");
        let mut free = with_peaks(
            LagParams {
                rise_cost: -LagParams::DEFAULT.continuity_margin,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(free.choose_lag(prev_f0, 7), Some(82));
        // A rise by an octave whose odd multiples hold is the voice's (`voicing_eval`, female
        // sentences, 44.1 kHz, 18.70 s: a contour an octave low returns to the period).
        let octave = [(43, 0.890), (86, 0.886), (129, 0.910)];
        let mut det = with_peaks(LagParams::DEFAULT, &octave);
        assert_eq!(det.choose_lag(8000.0 / 86.0, 3), Some(43));
        assert!(is_submultiple(43, 86) && is_submultiple(41, 125) && !is_submultiple(82, 104));
    }

    #[test]
    fn a_steady_contour_does_not_jump_an_octave_high_on_a_half_period() {
        // The period (36 lags) smeared by a fast glide, half of it (18) within the peak
        // tolerance and winning; its odd multiples (54, 90) are troughs.
        let peaks = [(18, 0.80), (36, 0.81), (72, 0.78)];
        let prev_f0 = 8000.0 / 36.0;
        let mut det = with_peaks(LagParams::DEFAULT, &peaks);
        assert_eq!(det.choose_lag(prev_f0, 2), Some(36), "steady contour");
        assert_eq!(det.choose_lag(prev_f0, 1), Some(18));
        let mut free = with_peaks(
            LagParams {
                rise_cost: -LagParams::DEFAULT.continuity_margin,
                ..LagParams::DEFAULT
            },
            &peaks,
        );
        assert_eq!(free.choose_lag(prev_f0, 2), Some(18));
        // Where the shorter lag's odd multiples hold (every multiple of 18 a peak about as
        // high), it is a period, and the contour may rise to it.
        let every: Vec<(usize, f32)> = (1..=8)
            .map(|k| (18 * k, if k == 2 { 0.81 } else { 0.80 }))
            .collect();
        let mut held = with_peaks(LagParams::DEFAULT, &every);
        assert_eq!(held.choose_lag(prev_f0, 2), Some(18));
    }
}
