use super::*;

/// Pushes a frame's level and decides it from the past alone.
fn now(t: &mut VoicingTracker, est: Option<PeriodEstimate>, db: f32) -> Option<f32> {
    let o = t.observe(est, db, true, 1.0);
    t.decide(&o, None)
}

/// A loud, in-range frame at 200 Hz that passes every test but strength: its strength lies
/// under the continuing threshold (0.6 − 0.15), and `local_strength` decides.
fn weak_frame(local_strength: f32) -> PeriodEstimate {
    PeriodEstimate {
        f0_hz: 200.0,
        aperiodicity: 0.3,
        strength: 0.3,
        strength_at_double: 0.9,
        local_strength,
        rising_strength: 0.0,
    }
}

/// A tracker that has seen one loud frame at -20 dBFS and decided it as `prev` (voiced
/// or not), then the level of the next frame.
fn tracker_after(prev: PeriodEstimate) -> VoicingTracker {
    let mut t = VoicingTracker::new(VoicingParams::DEFAULT, 0.01);
    t.push_level(-20.0);
    now(&mut t, Some(prev), -20.0);
    t.push_level(-20.0);
    t
}

#[test]
fn a_clear_short_window_continues_voicing_but_never_starts_it() {
    let p = VoicingParams::DEFAULT;
    assert!(weak_frame(0.0).strength < p.onset_strength - p.continue_strength_slack);
    let clear = PeriodEstimate {
        strength: 0.95,
        local_strength: 0.95,
        ..weak_frame(0.95)
    };
    // Continuing: a short window at 0.85 (≥ 0.8) carries the weak frame…
    let mut t = tracker_after(clear);
    assert!(t.prev_f0_hz() > 0.0);
    assert_eq!(now(&mut t, Some(weak_frame(0.85)), -20.0), Some(200.0));
    // …one at 0.7 does not.
    let mut t = tracker_after(clear);
    assert_eq!(now(&mut t, Some(weak_frame(0.7)), -20.0), None);
    // At an onset (the previous frame unvoiced) 0.85 does not either.
    let mut t = tracker_after(weak_frame(0.0));
    assert_eq!(t.prev_f0_hz(), 0.0);
    assert_eq!(now(&mut t, Some(weak_frame(0.85)), -20.0), None);
}

#[test]
fn weak_continuing_frames_far_under_recent_speech_end_voicing() {
    let p = VoicingParams::DEFAULT;
    // Between the continuing and the onset strength, no short-window help.
    let fading = PeriodEstimate {
        strength: 0.5,
        ..weak_frame(0.5)
    };
    assert!(fading.strength >= p.onset_strength - p.continue_strength_slack);
    assert!(fading.strength < p.onset_strength - p.continue_quiet_strength_slack);
    let clear = PeriodEstimate {
        strength: 0.95,
        local_strength: 0.95,
        ..weak_frame(0.95)
    };
    // A frame at `db` after a clear voiced one at -20 dBFS (the loudest of the last second).
    let after_clear_with = |p: VoicingParams, e: PeriodEstimate, db: f32| {
        let mut t = VoicingTracker::new(p, 0.01);
        t.push_level(-20.0);
        now(&mut t, Some(clear), -20.0);
        t.push_level(db);
        now(&mut t, Some(e), db)
    };
    let after_clear = |e: PeriodEstimate, db: f32| after_clear_with(p, e, db);
    // 15 dB down the slack holds voicing, 25 dB down it does not…
    assert_eq!(after_clear(fading, -35.0), Some(200.0));
    assert_eq!(after_clear(fading, -45.0), None);
    // (which is this rule's doing: without it the frame continues)
    let without = VoicingParams {
        continue_within_db: f32::INFINITY,
        ..p
    };
    assert_eq!(after_clear_with(without, fading, -45.0), Some(200.0));
    // …there a strength near the onset's still continues it, and so does a clear short
    // window.
    let firm = PeriodEstimate {
        strength: 0.65,
        ..fading
    };
    assert_eq!(after_clear(firm, -45.0), Some(200.0));
    assert_eq!(after_clear(weak_frame(0.85), -45.0), Some(200.0));
}

#[test]
fn quiet_mains_hum_never_starts_voicing_but_a_voice_there_does() {
    // A perfectly periodic frame (voiced down to 45 dB under the reference).
    let clean = |f0_hz: f32| PeriodEstimate {
        f0_hz,
        aperiodicity: 0.02,
        strength: 1.0,
        strength_at_double: 1.0,
        local_strength: 1.0,
        rising_strength: 0.0,
    };
    // An onset at `db` after one earlier frame at `ref_db`, decided `prev`.
    let decide_with = |p: VoicingParams, prev: PeriodEstimate, ref_db: f32, f0_hz: f32, db: f32| {
        let mut t = VoicingTracker::new(p, 0.01);
        t.push_level(ref_db);
        now(&mut t, Some(prev), ref_db);
        t.push_level(db);
        now(&mut t, Some(clean(f0_hz)), db)
    };
    let decide = |prev: PeriodEstimate, ref_db: f32, f0_hz: f32, db: f32| {
        decide_with(VoicingParams::DEFAULT, prev, ref_db, f0_hz, db)
    };
    let unvoiced = weak_frame(0.0);
    // Nothing louder heard: 60 Hz (or 50 Hz) at -55 dBFS is hum…
    assert_eq!(decide(unvoiced, -55.0, 60.0, -55.0), None);
    assert_eq!(decide(unvoiced, -56.0, 50.0, -55.0), None);
    // …by this rule alone: without it both start voicing.
    let without = VoicingParams {
        hum_max_db: f32::NEG_INFINITY,
        ..VoicingParams::DEFAULT
    };
    assert_eq!(decide_with(without, unvoiced, -55.0, 60.0, -55.0), Some(60.0));
    assert_eq!(decide_with(without, unvoiced, -56.0, 50.0, -55.0), Some(50.0));
    // Out of the band, or louder than -45 dBFS: a voice.
    assert_eq!(decide(unvoiced, -55.0, 120.0, -55.0), Some(120.0));
    assert_eq!(decide(unvoiced, -55.0, 70.0, -55.0), Some(70.0));
    assert_eq!(decide(unvoiced, -40.0, 60.0, -40.0), Some(60.0));
    // 30 dB under speech of the last second: a quiet low voice, judged as any other.
    assert_eq!(decide(unvoiced, -25.0, 60.0, -55.0), Some(60.0));
    // Continuing voicing that falls to 60 Hz stays voiced.
    assert_eq!(decide(clean(80.0), -55.0, 60.0, -55.0), Some(60.0));
}

/// A clearly voiced frame at 200 Hz.
const CLEAR: PeriodEstimate = PeriodEstimate {
    f0_hz: 200.0,
    aperiodicity: 0.1,
    strength: 0.95,
    strength_at_double: 0.9,
    local_strength: 0.95,
    rising_strength: 0.0,
};

/// `CLEAR` with another strength (and no short-window help).
fn with_strength(strength: f32) -> PeriodEstimate {
    PeriodEstimate {
        strength,
        local_strength: 0.0,
        ..CLEAR
    }
}

/// Decides `frames` (estimate, level in dBFS) each when the next one is observed, as the
/// analyzer does; the last frame is left undecided.
fn delayed(p: VoicingParams, frames: &[(Option<PeriodEstimate>, f32)]) -> Vec<Option<f32>> {
    let with_share: Vec<_> = frames.iter().map(|&(est, db)| (est, db, 1.0)).collect();
    delayed_with_share(p, &with_share)
}

/// [`delayed`] with each frame's share of power under the low-pass corner.
fn delayed_with_share(p: VoicingParams, frames: &[(Option<PeriodEstimate>, f32, f32)]) -> Vec<Option<f32>> {
    let mut t = VoicingTracker::new(p, 0.01);
    let mut pending: Option<Observation> = None;
    let mut out = Vec::new();
    for &(est, db, share) in frames {
        t.push_level(db);
        let o = t.observe(est, db, true, share);
        if let Some(frame) = pending {
            out.push(t.decide(&frame, Some(&o)));
        }
        pending = Some(o);
    }
    out
}

/// The same frames decided from the past alone (the last one left out too).
fn immediate(p: VoicingParams, frames: &[(Option<PeriodEstimate>, f32)]) -> Vec<Option<f32>> {
    let mut t = VoicingTracker::new(p, 0.01);
    let mut out: Vec<_> = frames
        .iter()
        .map(|&(est, db)| {
            t.push_level(db);
            now(&mut t, est, db)
        })
        .collect();
    out.pop();
    out
}

fn loud(es: &[PeriodEstimate]) -> Vec<(Option<PeriodEstimate>, f32)> {
    es.iter().map(|&e| (Some(e), -20.0)).collect()
}

#[test]
fn a_weak_frame_between_voiced_ones_is_bridged() {
    let p = VoicingParams::DEFAULT;
    // Under the continuing strength (0.45), over the bridge's (0.3).
    let dip = with_strength(0.35);
    // Passes the continuing test but not the onset's (0.6).
    let mid = with_strength(0.55);
    let frames = loud(&[CLEAR, CLEAR, dip, mid, mid, mid]);
    let voiced = vec![Some(200.0); 5];
    assert_eq!(delayed(p, &frames), voiced);
    // From the past alone the dip ends the voicing and the frames after it cannot
    // start it again…
    assert_eq!(
        immediate(p, &frames),
        [Some(200.0), Some(200.0), None, None, None]
    );
    // …and so it is without the bridge.
    let without = VoicingParams {
        bridge_strength: 2.0,
        ..p
    };
    assert_eq!(
        delayed(without, &frames),
        [Some(200.0), Some(200.0), None, None, None]
    );
    // Not for a frame weaker than the bridge's strength, nor for one at another F0.
    let too_weak = loud(&[CLEAR, CLEAR, with_strength(0.25), mid, mid, mid]);
    assert_eq!(delayed(p, &too_weak)[2], None);
    let elsewhere = PeriodEstimate { f0_hz: 300.0, ..dip };
    assert_eq!(
        delayed(p, &loud(&[CLEAR, CLEAR, elsewhere, mid, mid, mid]))[2],
        None
    );
}

#[test]
fn two_weak_frames_in_a_row_in_a_loud_vowel_are_bridged() {
    let p = VoicingParams::DEFAULT;
    // Creak (`voicing_eval`, creaky, seed 1, 1.85-1.86 s): two frames under the continuing
    // strength (0.45) and over the bridge's (0.3), at the loudest frame's level, then one that
    // continues voicing.
    let (dip, dip2, mid) = (with_strength(0.39), with_strength(0.4), with_strength(0.55));
    let frames = loud(&[CLEAR, CLEAR, dip, dip2, mid, mid]);
    assert_eq!(delayed(p, &frames), vec![Some(200.0); 5]);
    // Without the rule the first weak frame ends voicing (the next one is no continuing
    // frame), and the frames after it cannot start it again.
    let without = VoicingParams {
        weak_pair_within_db: f32::NEG_INFINITY,
        ..p
    };
    assert_eq!(
        delayed(without, &frames),
        [Some(200.0), Some(200.0), None, None, None]
    );
    // Not in frames 10 dB under the loudest recent one (an offset decaying into a pause)…
    let fading = [
        (Some(CLEAR), -20.0),
        (Some(CLEAR), -20.0),
        (Some(dip), -30.0),
        (Some(dip2), -30.0),
        (Some(mid), -30.0),
    ];
    assert_eq!(delayed(p, &fading)[2], None);
    // …nor on a quiet mains-hum period where no louder speech has been heard (a recording's
    // opening hum that voicing entered at 67 Hz, just over the hum band).
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let hum = [
        (Some(at(67.0, CLEAR)), -52.0),
        (Some(at(67.0, CLEAR)), -52.0),
        (Some(at(60.0, dip)), -53.0),
        (Some(at(61.0, dip2)), -53.0),
        (Some(at(60.0, mid)), -53.0),
    ];
    assert_eq!(delayed(p, &hum)[..3], [Some(67.0), Some(67.0), None]);
    let elsewhere = [
        (Some(at(70.0, CLEAR)), -52.0),
        (Some(at(70.0, CLEAR)), -52.0),
        (Some(at(70.0, dip)), -53.0),
        (Some(at(71.0, dip2)), -53.0),
        (Some(at(70.0, mid)), -53.0),
    ];
    assert_eq!(delayed(p, &elsewhere)[2], Some(70.0));
}

#[test]
fn voicing_resumes_a_steady_contour_in_a_loud_vowel_at_the_continuing_strength() {
    let p = VoicingParams::DEFAULT;
    // Creak (`voicing_eval`, creaky): a frame that breaks a steady contour, then one between
    // the continuing strength (0.45) and the onset's (0.6) at the contour's F0, carried on by
    // the next frame.
    let (gap, weak, mid) = (with_strength(0.2), with_strength(0.5), with_strength(0.55));
    let frames = loud(&[CLEAR, CLEAR, CLEAR, gap, weak, mid, mid]);
    let resumed = [
        Some(200.0),
        Some(200.0),
        Some(200.0),
        None,
        Some(200.0),
        Some(200.0),
    ];
    assert_eq!(delayed(p, &frames), resumed);
    // Without the rule the weak frame is no onset, nor is the next one.
    let without = VoicingParams {
        loud_resume_run: u32::MAX,
        ..p
    };
    assert_eq!(delayed(without, &frames)[3..], [None, None, None]);
    // Not after a contour of two frames, nor at another F0, nor 10 dB under the loudest
    // recent frame.
    assert_eq!(
        delayed(p, &loud(&[with_strength(0.2), CLEAR, CLEAR, gap, weak, mid, mid]))[4],
        None
    );
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let elsewhere = loud(&[
        CLEAR,
        CLEAR,
        CLEAR,
        gap,
        at(300.0, weak),
        at(300.0, mid),
        at(300.0, mid),
    ]);
    assert_eq!(delayed(p, &elsewhere)[4], None);
    let quiet: Vec<_> = frames
        .iter()
        .enumerate()
        .map(|(i, &(e, db))| (e, if i >= 3 { -30.0 } else { db }))
        .collect();
    assert_eq!(delayed(p, &quiet)[4], None);
}

#[test]
fn voicing_resumes_shortly_after_a_break_without_the_double_period_test() {
    let p = VoicingParams::DEFAULT;
    let gap = with_strength(0.2);
    // Clear but for its strength at twice the period (an onset needs 0.5).
    let single = PeriodEstimate {
        strength_at_double: 0.2,
        ..CLEAR
    };
    // Then frames that continue voicing but would not start it (a next frame that starts
    // voicing by itself is led without the double-period test anyway).
    let carried = with_strength(0.55);
    let with_gap = |n: usize, db: f32| {
        let mut frames = loud(&[CLEAR, CLEAR]);
        frames.extend(std::iter::repeat_n((Some(gap), -20.0), n));
        frames.extend([(Some(single), db), (Some(carried), db), (Some(carried), db)]);
        frames
    };
    // Two frames after the break: voiced again…
    let frames = with_gap(2, -20.0);
    let resumed = delayed(p, &frames);
    assert_eq!(resumed[4], Some(200.0), "{resumed:?}");
    // …which neither the past alone nor the tracker without the rule does.
    assert_eq!(immediate(p, &frames)[4], None);
    let without = VoicingParams {
        resume_within_s: 0.0,
        ..p
    };
    assert_eq!(delayed(without, &frames)[4], None);
    // Not 0.3 s after the break (the rule allows 0.2 s), nor 25 dB under the speech.
    assert_eq!(delayed(p, &with_gap(30, -20.0))[32], None);
    assert_eq!(delayed(p, &with_gap(2, -45.0))[4], None);
    // Nor where nothing was voiced before.
    let fresh = loud(&[gap, gap, single, carried, carried]);
    assert_eq!(delayed(p, &fresh)[2], None);
}

#[test]
fn a_frame_before_one_that_is_nothing_like_voice_needs_the_onset_strength() {
    let p = VoicingParams::DEFAULT;
    // Continuing voicing at 0.5 (over 0.45, under the onset's 0.6), then silence (not
    // analysed) or a frame that would not even be bridged.
    let fading = with_strength(0.5);
    for after in [None, Some(with_strength(0.1))] {
        let frames = [
            (Some(CLEAR), -20.0),
            (Some(CLEAR), -20.0),
            (Some(fading), -20.0),
            (after, -20.0),
            (after, -20.0),
        ];
        assert_eq!(delayed(p, &frames)[2], None, "{after:?}");
        // (from the past alone it is voiced)
        assert_eq!(immediate(p, &frames)[2], Some(200.0));
    }
    // Followed by voice, it stays voiced; so does a frame at 0.7 before silence.
    assert_eq!(
        delayed(p, &loud(&[CLEAR, CLEAR, fading, CLEAR, CLEAR]))[2],
        Some(200.0)
    );
    let firm = [
        (Some(CLEAR), -20.0),
        (Some(with_strength(0.7)), -20.0),
        (None, -20.0),
    ];
    assert_eq!(delayed(p, &firm)[1], Some(200.0));
    // A lone onset between non-voice frames is not voiced (the past alone voices it).
    let blip = [
        (Some(gap()), -20.0),
        (Some(CLEAR), -20.0),
        (None, -20.0),
        (None, -20.0),
    ];
    assert_eq!(delayed(p, &blip)[1], None);
    assert_eq!(immediate(p, &blip)[1], Some(200.0));
    let onset = loud(&[gap(), CLEAR, CLEAR, CLEAR]);
    assert_eq!(delayed(p, &onset)[1], Some(200.0));
}

#[test]
fn far_under_recent_speech_a_next_frame_that_would_not_continue_is_nothing_like_voice() {
    let p = VoicingParams::DEFAULT;
    // A continuing frame at 0.57 (over the quiet continuing 0.55, under the onset's 0.6),
    // then one at 0.5 (a bridge's strength, not a quiet continuing frame's), at `db` after
    // clear voice at -20 dBFS.
    let tail = |db: f32| {
        [
            (Some(CLEAR), -20.0),
            (Some(CLEAR), -20.0),
            (Some(with_strength(0.57)), db),
            (Some(with_strength(0.4)), db),
            (None, db),
        ]
    };
    // 25 dB down the frame ends the voicing…
    assert_eq!(delayed(p, &tail(-45.0))[2], None);
    // …which it does not without the level condition (the next frame is a bridge's)…
    let without = VoicingParams {
        continue_within_db: f32::INFINITY,
        ..p
    };
    assert_eq!(delayed(without, &tail(-45.0))[2], Some(200.0));
    // …nor 10 dB down.
    assert_eq!(delayed(p, &tail(-30.0))[2], Some(200.0));
}

fn gap() -> PeriodEstimate {
    with_strength(0.1)
}

#[test]
fn an_onset_just_under_the_onset_strength_leads_a_frame_that_starts_voicing() {
    let p = VoicingParams::DEFAULT;
    // Under the onset strength (0.6), over it less the slack (0.55).
    let weak_onset = with_strength(0.57);
    let frames = |next: PeriodEstimate| loud(&[gap(), gap(), weak_onset, next, CLEAR, CLEAR]);
    let third = |p: VoicingParams, next: PeriodEstimate| delayed(p, &frames(next))[2];
    // Before a clear frame at the same F0 it is voiced…
    assert_eq!(third(p, CLEAR), Some(200.0));
    // …which neither the past alone nor the tracker without the rule does.
    assert_eq!(immediate(p, &frames(CLEAR))[2], None);
    let without = VoicingParams {
        lead_strength_slack: 0.0,
        ..p
    };
    assert_eq!(third(without, CLEAR), None);
    // Not before a frame that would only continue voicing (0.55), nor before one at
    // another F0, nor when it is weaker than the slack allows.
    assert_eq!(third(p, with_strength(0.55)), None);
    assert_eq!(
        third(
            p,
            PeriodEstimate {
                f0_hz: 300.0,
                ..CLEAR
            }
        ),
        None
    );
    let weaker = loud(&[gap(), gap(), with_strength(0.53), CLEAR, CLEAR, CLEAR]);
    assert_eq!(delayed(p, &weaker)[2], None);
}

#[test]
fn a_clear_onset_before_a_frame_that_starts_voicing_needs_no_strength_at_twice_the_period() {
    let p = VoicingParams::DEFAULT;
    // A 111 Hz vowel after a fricative (`voicing_eval`, fricatives, seed 2, 4.71 s): its
    // first frame reaches the onset strength (0.8 ≥ 0.6) but twice its period overlaps
    // mostly the window's part before the voice (0.47 < 0.5).
    let onset = PeriodEstimate {
        strength: 0.8,
        strength_at_double: 0.47,
        ..with_strength(0.8)
    };
    let frames = |this: PeriodEstimate, next: PeriodEstimate| loud(&[gap(), gap(), this, next, CLEAR, CLEAR]);
    let third = |this: PeriodEstimate, next: PeriodEstimate| delayed(p, &frames(this, next))[2];
    // Before a frame that passes the whole onset test at the same F0 it is voiced…
    assert_eq!(third(onset, CLEAR), Some(200.0));
    // …which the past alone does not do.
    assert_eq!(immediate(p, &frames(onset, CLEAR))[2], None);
    // Not before a frame that would only continue voicing, nor under the onset strength
    // (the lead's slack keeps the check at twice the period).
    assert_eq!(third(onset, with_strength(0.55)), None);
    let weaker = PeriodEstimate {
        strength: 0.57,
        ..onset
    };
    assert_eq!(third(weaker, CLEAR), None);
    assert_eq!(
        third(
            PeriodEstimate {
                strength_at_double: 0.9,
                ..weaker
            },
            CLEAR
        ),
        Some(200.0),
        "the lead as before"
    );
}

#[test]
fn an_onset_counts_its_strength_with_the_rise_in_level_divided_out() {
    let p = VoicingParams::DEFAULT;
    // A low voice's first frame (`voicing_eval`, low male, seed 1, 8.74 s): 0.53 as
    // measured, 0.82 with the window's rise in level divided out; twice its period lies
    // beyond the longest lag (1).
    let ramp = PeriodEstimate {
        f0_hz: 64.0,
        strength: 0.53,
        rising_strength: 0.82,
        strength_at_double: 1.0,
        ..CLEAR
    };
    let onset = |est: PeriodEstimate| {
        let frames = loud(&[gap(), gap(), est, CLEAR, CLEAR]);
        (immediate(p, &frames)[2], delayed(p, &frames)[2])
    };
    assert_eq!(onset(ramp), (Some(64.0), Some(64.0)));
    // Without the rise divided out it is no onset.
    assert_eq!(
        onset(PeriodEstimate {
            rising_strength: 0.0,
            ..ramp
        }),
        (None, None)
    );
    // Only with the strength at twice the period, which no lead or resumption waives here.
    assert_eq!(
        onset(PeriodEstimate {
            strength_at_double: 0.3,
            ..ramp
        }),
        (None, None)
    );
    // Continuing voicing has its own thresholds and does not use it.
    let weak = PeriodEstimate {
        strength: 0.3,
        rising_strength: 0.9,
        local_strength: 0.0,
        ..ramp
    };
    let frames = loud(&[CLEAR, CLEAR, weak, gap(), gap()]);
    assert_eq!(immediate(p, &frames)[2], None);
}

#[test]
fn a_frame_with_most_of_its_power_above_the_low_pass_is_not_voiced() {
    let p = VoicingParams::DEFAULT;
    // Clear voice at -20 dBFS whose third frame has `share` of its power under the
    // low-pass corner (a sibilant over a voice bar), continuing voicing or starting it.
    let frames = |share: f32, onset: bool| {
        let mut f = vec![
            (Some(if onset { gap() } else { CLEAR }), -20.0, 1.0),
            (Some(if onset { gap() } else { CLEAR }), -20.0, 1.0),
            (Some(CLEAR), -20.0, share),
        ];
        f.extend([(Some(CLEAR), -20.0, 1.0); 3]);
        f
    };
    for onset in [false, true] {
        let third = |p: VoicingParams, share: f32| delayed_with_share(p, &frames(share, onset))[2];
        assert_eq!(third(p, 0.2), None, "onset {onset}");
        // Half of it under the corner is voice…
        assert_eq!(third(p, 0.5), Some(200.0), "onset {onset}");
        // …and without the rule so is a fifth.
        let without = VoicingParams {
            min_low_band_share: 0.0,
            ..p
        };
        assert_eq!(third(without, 0.2), Some(200.0), "onset {onset}");
    }
}

#[test]
fn the_level_reference_forgets_a_louder_past_within_its_window() {
    // 10 ms frames, 1 s window: loud for 3 s, then 20 dB quieter.
    let mut level = WindowMax::new(100.0);
    let loud: Vec<f32> = (0..300).map(|_| level.push(-20.0)).collect();
    assert!(loud.iter().all(|&r| r == -20.0));
    let quiet: Vec<f32> = (0..300).map(|_| level.push(-40.0)).collect();
    let forgotten = quiet
        .iter()
        .position(|&r| r == -40.0)
        .expect("forgets the loud past");
    // Between one window (100 frames) and one window plus a block.
    assert!(
        (100..=115).contains(&forgotten),
        "forgot after {forgotten} frames"
    );
    assert!(quiet[..forgotten].iter().all(|&r| r == -20.0));
}

#[test]
fn a_next_frame_is_like_voice_at_the_period_choices_own_pick_where_the_contour_moved_it() {
    let p = VoicingParams::DEFAULT;
    // `voicing_eval`, onsets and offsets, seed 1, 3.30 s: a continuing frame at 78.9 Hz with
    // strength 0.557 (under the onset's 0.6) before the vowel's last frame, whose period
    // choice picked a formant's ringing at 365 Hz (strength 0.301, YIN's difference 0.738:
    // a bridge's) and the far-rise cost moved to the contour's weak peak at 79.3 Hz (0.184).
    let voice = PeriodEstimate { f0_hz: 79.5, ..CLEAR };
    let fading = PeriodEstimate {
        f0_hz: 78.9,
        aperiodicity: 0.438,
        ..with_strength(0.557)
    };
    let moved = PeriodEstimate {
        f0_hz: 79.3,
        aperiodicity: 0.75,
        ..with_strength(0.184)
    };
    let own = PeriodEstimate {
        f0_hz: 365.0,
        aperiodicity: 0.738,
        strength_at_double: 0.139,
        ..with_strength(0.301)
    };
    assert!(own.strength >= p.bridge_strength && moved.strength < p.bridge_strength);
    let decide = |free: Option<PeriodEstimate>| {
        let mut t = VoicingTracker::new(p, 0.01);
        for _ in 0..2 {
            t.push_level(-22.0);
            let o = t.observe(Some(voice), -22.0, true, 1.0);
            t.decide(&o, None);
        }
        t.push_level(-25.8);
        let frame = t.observe(Some(fading), -25.8, true, 1.0);
        t.push_level(-27.5);
        let next = t.observe(Some(moved), -27.5, true, 1.0).with_free(free);
        t.decide(&frame, Some(&next))
    };
    // The next frame is like voice at the choice's own pick: the frame stays voiced…
    assert_eq!(decide(Some(own)), Some(78.9));
    // …where at the contour's peak alone it is nothing like voice, and the frame would need
    // the onset's strength.
    assert_eq!(decide(None), None);
    // An own pick that is no voice either (under the bridge's strength) does not help.
    assert_eq!(decide(Some(with_strength(0.2))), None);
}

#[test]
fn a_loud_resumption_never_starts_voicing_on_a_quiet_mains_hum_period() {
    let p = VoicingParams::DEFAULT;
    // A quiet low voice that started at 67 Hz (just over the hum band) and fell into it, then
    // broke off: a contour of three voiced frames at -52 dBFS, where no louder speech has been
    // heard, one frame under the bridge's strength, then a frame between the continuing
    // strength and the onset's carried on by the next.
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let frames = |f0_hz: f32| {
        [
            (Some(at(67.0, CLEAR)), -52.0),
            (Some(at(f0_hz + 1.0, CLEAR)), -52.0),
            (Some(at(f0_hz + 1.0, CLEAR)), -52.0),
            (Some(at(f0_hz, gap())), -52.0),
            (Some(at(f0_hz, with_strength(0.5))), -52.0),
            (Some(at(f0_hz, with_strength(0.55))), -52.0),
            (Some(at(f0_hz, with_strength(0.55))), -52.0),
        ]
    };
    // Over the hum band (70 Hz) the contour resumes at the continuing strength…
    let voice = delayed(p, &frames(70.0));
    assert_eq!(voice[..3], [Some(67.0), Some(71.0), Some(71.0)]);
    assert_eq!(voice[3..5], [None, Some(70.0)]);
    // …at 60 Hz, voiced only while it continued, it does not resume: a quiet periodic frame
    // there is hum (the onset test says so too; this resumption asks no onset test).
    let hum = delayed(p, &frames(60.0));
    assert_eq!(hum[..3], [Some(67.0), Some(61.0), Some(61.0)]);
    assert_eq!(hum[3..], [None, None, None]);
    // Louder than the hum's -45 dBFS, the same frames at 60 Hz are a low voice and resume.
    let loud_low: Vec<_> = frames(60.0).iter().map(|&(e, _)| (e, -30.0)).collect();
    assert_eq!(delayed(p, &loud_low)[4], Some(60.0));
}

#[test]
fn a_loud_resumption_comes_within_resume_within_s_of_the_last_voiced_frame() {
    let p = VoicingParams::DEFAULT;
    // A steady contour of three clear frames, `n` loud unvoiced frames, then a frame between
    // the continuing strength (0.45) and the onset's (0.6) at the contour's F0, carried on by
    // the next (0.55: continues voicing, would not start it).
    let with_gap = |n: usize| {
        let mut frames = loud(&[CLEAR, CLEAR, CLEAR]);
        frames.extend(std::iter::repeat_n((Some(gap()), -20.0), n));
        frames.extend(loud(&[
            with_strength(0.5),
            with_strength(0.55),
            with_strength(0.55),
        ]));
        frames
    };
    // Two frames after the break it resumes, and 0.2 s after it still does…
    assert_eq!(delayed(p, &with_gap(2))[5], Some(200.0));
    assert_eq!(delayed(p, &with_gap(19))[22], Some(200.0));
    // …0.3 s after it, the contour is another vowel's and the weak frame no onset.
    assert_eq!(delayed(p, &with_gap(30))[33..], [None, None]);
    // (The time is `resume_within_s`: with 0.5 s the same frame resumes.)
    let longer = VoicingParams {
        resume_within_s: 0.5,
        ..p
    };
    assert_eq!(delayed(longer, &with_gap(30))[33], Some(200.0));
}

#[test]
fn two_weak_frames_are_bridged_only_at_one_f0() {
    let p = VoicingParams::DEFAULT;
    // Two frames under the continuing strength (0.45) and over the bridge's (0.3) in the body of
    // a loud vowel, the second `f0_hz`, then frames that continue voicing at the first's F0.
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    let frames = |f0_hz: f32| {
        loud(&[
            CLEAR,
            CLEAR,
            with_strength(0.39),
            at(f0_hz, with_strength(0.4)),
            with_strength(0.55),
            with_strength(0.55),
        ])
    };
    // At the same F0 (and 10 % off, within a quarter octave) the first weak frame is voiced…
    assert_eq!(delayed(p, &frames(200.0))[2], Some(200.0));
    assert_eq!(delayed(p, &frames(220.0))[2], Some(200.0));
    // …before a weak frame half an octave away (a formant's ringing, another voice), it is not:
    // nothing carries it, and voicing ends there.
    assert_eq!(delayed(p, &frames(283.0))[2..4], [None, None]);
}

#[test]
fn a_resumed_contour_counts_only_voiced_frames_in_a_row_at_one_f0() {
    let p = VoicingParams::DEFAULT;
    let at = |f0_hz: f32, e: PeriodEstimate| PeriodEstimate { f0_hz, ..e };
    // After `lead`, two clear frames at 200 Hz, a break, then a frame between the continuing
    // strength (0.45) and the onset's (0.6) carried on by the next (0.55).
    let frames = |lead: &[PeriodEstimate]| {
        let mut es = lead.to_vec();
        es.extend([
            CLEAR,
            CLEAR,
            gap(),
            with_strength(0.5),
            with_strength(0.55),
            with_strength(0.55),
        ]);
        loud(&es)
    };
    let weak_at = |lead: &[PeriodEstimate]| delayed(p, &frames(lead))[lead.len() + 3];
    // Three steady frames before the break: it resumes.
    assert_eq!(weak_at(&[CLEAR]), Some(200.0));
    // Two frames at 300 Hz before them (a jump of 0.58 octave): the contour is two frames long,
    // and it does not…
    let high = at(300.0, CLEAR);
    let voiced = delayed(p, &frames(&[high, high]));
    assert_eq!(voiced[..4], [Some(300.0), Some(300.0), Some(200.0), Some(200.0)]);
    assert_eq!(weak_at(&[high, high]), None);
    // …nor after two frames before a break of their own.
    let voiced = delayed(p, &frames(&[CLEAR, CLEAR, gap()]));
    assert_eq!(
        voiced[..5],
        [Some(200.0), Some(200.0), None, Some(200.0), Some(200.0)]
    );
    assert_eq!(weak_at(&[CLEAR, CLEAR, gap()]), None);
}

/// The rise off the contour (`VoicingParams::rise_double_octaves` and what exempts a rise).
mod rise;
