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
mod tests;
