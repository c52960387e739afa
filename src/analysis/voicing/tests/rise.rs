//! The rise off the contour: a frame whose F0 rises more than `rise_double_octaves` over the
//! previous frame's continues voicing only on an onset's strength at twice its period, a clear
//! short window, or a return from two or three periods after a short contour.

use super::*;

/// `voicing_eval`, the male sentences, seed 2, 7.29 s: a 113 Hz voice whose nasal runs into a
/// creaky /i/; the window's choice is F1's ringing at 272 Hz (2.4 times the F0, strength 0.59),
/// which correlates at twice its lag at 0.27 and on the short window not at all.
const RINGING: PeriodEstimate = PeriodEstimate {
    f0_hz: 272.0,
    strength: 0.59,
    aperiodicity: 0.42,
    strength_at_double: 0.27,
    local_strength: 0.0,
    rising_strength: 0.0,
};

#[test]
fn voicing_does_not_continue_onto_a_rise_that_correlates_at_one_lag_only() {
    let p = VoicingParams::DEFAULT;
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let ringing = RINGING;
    let frames = |e: PeriodEstimate| {
        let voice = at(113.0, CLEAR);
        loud(&[voice, voice, voice, e, e, e])
    };
    // It ends the voicing, and the frames after it (onsets now) are not voiced either…
    assert_eq!(delayed(p, &frames(ringing))[3..], [None, None]);
    // …which they are without the rule.
    let without = VoicingParams {
        rise_double_octaves: f32::INFINITY,
        ..p
    };
    assert_eq!(delayed(without, &frames(ringing))[3], Some(272.0));
    // A rise that correlates at twice its lag as an onset must (0.5), or on the short window as
    // a continuing frame may (0.8), is voice: a new syllable, a fast glide.
    let double = PeriodEstimate {
        strength_at_double: 0.6,
        ..ringing
    };
    assert_eq!(delayed(p, &frames(double))[3], Some(272.0));
    let local = PeriodEstimate {
        local_strength: 0.85,
        ..ringing
    };
    assert_eq!(delayed(p, &frames(local))[3], Some(272.0));
    // Not at four times the previous F0 or more, where the short window lies within one cycle of
    // the voice (creaky, seed 2, 0.43 s: F1's ringing at 585 Hz for 77 Hz, 0.80 on the short
    // window)…
    let far = PeriodEstimate {
        f0_hz: 585.0,
        local_strength: 0.85,
        ..ringing
    };
    let creak = |p: VoicingParams| {
        let voice = at(77.0, CLEAR);
        delayed(p, &loud(&[voice, voice, voice, far, far, far]))[3]
    };
    assert_eq!(creak(p), None);
    // …which the short window's exemption alone would voice.
    let exempt = VoicingParams {
        rise_short_window_octaves: f32::INFINITY,
        ..p
    };
    assert_eq!(creak(exempt), Some(585.0));
    // So is a rise of under a quarter octave, and one to two or three times the previous F0 (the
    // period choice coming back from two or three periods, which aspiration lifts).
    // Within 4 % of those multiples too (2.07 times), but not further off (2.15 times) nor at
    // four times, which is no return from a period the choice takes.
    for f0_hz in [130.0, 226.0, 339.0, 234.0] {
        assert_eq!(
            delayed(p, &frames(at(f0_hz, ringing)))[3],
            Some(f0_hz),
            "{f0_hz} Hz"
        );
    }
    for f0_hz in [243.0, 452.0] {
        assert_eq!(delayed(p, &frames(at(f0_hz, ringing)))[3], None, "{f0_hz} Hz");
    }
    // A fall is not judged so (the double-period strength of a long lag says little).
    assert_eq!(delayed(p, &frames(at(50.0, ringing)))[3], Some(50.0));
}

#[test]
fn a_return_from_two_periods_comes_only_after_a_short_contour() {
    let p = VoicingParams::DEFAULT;
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    // `voicing_eval`, the glide sentences, seed 2, 4.97 s: a 113 Hz voice whose nasal runs into
    // a vowel (the level up 9 dB); the window's choice is a ringing at 235 Hz, 2.07 times the
    // previous F0, which correlates at twice its lag at 0.34 and on the short window at 0.62.
    let ringing = PeriodEstimate {
        f0_hz: 235.0,
        strength: 0.54,
        aperiodicity: 0.46,
        strength_at_double: 0.34,
        local_strength: 0.62,
        rising_strength: 0.0,
    };
    let after = |p: VoicingParams, contour: usize| {
        let mut es = vec![at(113.5, CLEAR); contour];
        es.extend([ringing; 3]);
        delayed(p, &loud(&es))[contour..].to_vec()
    };
    // After a contour of six voiced frames (60 ms) it ends the voicing, and the frames after it
    // (onsets now) are not voiced either…
    assert_eq!(after(p, 6), [None, None]);
    assert_eq!(after(p, 20), [None, None]);
    // …which they are without the limit, as a return from two periods.
    let without = VoicingParams {
        return_run_max: u32::MAX,
        ..p
    };
    assert_eq!(after(without, 6), [Some(235.0), Some(235.0)]);
    // After a contour of up to five frames it is the period choice coming back from the two
    // periods it took at an onset (breathy voice, seed 1, 3.72 s: back from three periods after
    // five frames), and voicing continues at the voice's F0.
    for contour in 1..=5 {
        assert_eq!(after(p, contour)[0], Some(235.0), "{contour} frames");
    }
}

#[test]
fn a_rise_off_the_contour_gives_the_next_frame_no_hint() {
    // The next frame's period choice is hinted with this frame's F0 from the past alone
    // ([`VoicingTracker::provisional`]); a rise that the decision will not voice (the ringing
    // of [`RINGING`]: 272 Hz after a 113 Hz contour, 0.27 at twice its lag) gives it none.
    let ringing = RINGING;
    let hint = |p: VoicingParams, e: PeriodEstimate| {
        let mut t = VoicingTracker::new(p, 0.01);
        for _ in 0..3 {
            t.push_level(-20.0);
            let o = t.observe(
                Some(PeriodEstimate {
                    f0_hz: 113.0,
                    ..CLEAR
                }),
                -20.0,
                true,
                1.0,
            );
            t.decide(&o, None);
        }
        t.push_level(-20.0);
        let o = t.observe(Some(e), -20.0, true, 1.0);
        t.provisional(&o)
    };
    let p = VoicingParams::DEFAULT;
    assert_eq!(hint(p, ringing), None);
    // Without the rule it passes the continuing test and hints the next frame.
    let without = VoicingParams {
        rise_double_octaves: f32::INFINITY,
        ..p
    };
    assert_eq!(hint(without, ringing), Some(272.0));
    // A rise that correlates at twice its lag is a hint as before, and so is a frame on the
    // contour.
    let double = PeriodEstimate {
        strength_at_double: 0.6,
        ..ringing
    };
    assert_eq!(hint(p, double), Some(272.0));
    assert_eq!(
        hint(
            p,
            PeriodEstimate {
                f0_hz: 118.0,
                ..ringing
            }
        ),
        Some(118.0)
    );
}

#[test]
fn no_resumption_along_a_rise_the_rule_refused() {
    // `voicing_eval`, fast glides, seed 2, 6.49-6.51 s: after a 161 Hz contour the choice takes
    // F1's ringing at 366, 370, 401 Hz, 0.44-0.49 at twice its lag. The rise off the contour
    // leaves the first unvoiced; the resumption (which waives the strength at twice the period)
    // must not voice the next ones along the same rise.
    let p = VoicingParams::DEFAULT;
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let ringing = |f0_hz: f32, strength: f32, strength_at_double: f32| PeriodEstimate {
        f0_hz,
        strength,
        aperiodicity: 0.3,
        strength_at_double,
        local_strength: 0.0,
        rising_strength: 0.0,
    };
    let voice = at(161.5, CLEAR);
    let frames = loud(&[
        voice,
        voice,
        voice,
        ringing(366.0, 0.64, 0.44),
        ringing(370.0, 0.63, 0.47),
        ringing(401.0, 0.72, 0.49),
        ringing(405.0, 0.72, 0.49),
    ]);
    assert_eq!(delayed(p, &frames)[3..], [None, None, None]);
    // A weak frame back at the contour's F0 after the refused rise still resumes it.
    let back = loud(&[
        voice,
        voice,
        voice,
        ringing(366.0, 0.64, 0.44),
        ringing(165.0, 0.63, 0.44),
        at(166.0, CLEAR),
        at(166.0, CLEAR),
    ]);
    assert_eq!(delayed(p, &back)[3..], [None, Some(165.0), Some(166.0)]);
}
