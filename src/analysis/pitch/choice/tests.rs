//! The period choice's unit tests: `choose_lag` on hand-written peak lists taken from
//! `voicing_eval` frames.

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
