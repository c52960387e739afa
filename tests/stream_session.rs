//! The streaming session: semantics (late phonemes, partial weights, duplicates, scrubbing,
//! barge-in, overflow) and streaming ≡ offline bake.

use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{Label, PhonemeTrack};
use lipsync::phoneme::Alphabet;
use lipsync::rig::Rig;
use lipsync::stream::{AudioInput, Session, SessionConfig};
use lipsync::viseme::Viseme;
use lipsync_testkit::clips::speech_clip as clip;
use lipsync_testkit::frames::{bake_ipa_arkit, max_diff};

/// Test sessions: IPA phonemes, and a ring long enough for a whole clip pushed at once.
fn config(rate: u32) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.alphabet = Some(Alphabet::Ipa);
    c.ring_s = 8.0;
    c
}

fn symbol(label: &Label) -> String {
    match label {
        Label::Phoneme { symbol, .. } => symbol.clone(),
        _ => String::new(),
    }
}

#[derive(Clone, Copy, Debug)]
enum Order {
    Forward,
    Reversed,
    RandomChunks(u64),
}

/// Streams `samples` in `block`-frame blocks, pushes phonemes ahead of the audio in the given
/// order, and samples each 60 fps frame once the audio is `audio_lead_s` past it. Returns the
/// streamed frames.
fn stream(samples: &[f32], rate: u32, track: &PhonemeTrack, block: usize, order: Order) -> Vec<Vec<f32>> {
    let (mut session, mut audio) = Session::new(&config(rate)).expect("session");
    let input = session.phoneme_input();
    let lat = session.latency();
    let longest = track
        .items
        .iter()
        .map(|i| i.end_s - i.start_s)
        .fold(0.0, f64::max);
    let phoneme_lead = lat.phoneme_lead_s + longest;
    let audio_lead = lat.max_onset_s + longest + lat.weight_settle_s;
    let mut items: Vec<(String, f64, f64)> = track
        .items
        .iter()
        .map(|i| (symbol(&i.label), i.start_s, i.end_s))
        .collect();
    let mut rng = match order {
        Order::RandomChunks(seed) => seed | 1,
        _ => 1,
    };
    let mut next_rand = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    if let Order::Reversed = order {
        items.reverse();
        input.push_phonemes(&items).expect("push");
        items.clear();
    }
    let fps = 60.0;
    let duration = samples.len() as f64 / f64::from(rate);
    let total_frames = (duration * fps).floor() as usize + 1;
    let mut out = Vec::with_capacity(total_frames);
    let mut row = vec![0.0f32; session.channel_count()];
    let mut pushed_audio = 0usize;
    let mut next_phoneme = 0usize;
    while out.len() < total_frames {
        let audio_t = pushed_audio as f64 / f64::from(rate);
        // Phonemes ahead of the audio by the lead, in chunks.
        while next_phoneme < items.len() && items[next_phoneme].1 < audio_t + phoneme_lead {
            let chunk = match order {
                Order::RandomChunks(_) => 1 + (next_rand() % 7) as usize,
                _ => 1,
            };
            let end = (next_phoneme + chunk).min(items.len());
            let mut batch = items[next_phoneme..end].to_vec();
            if matches!(order, Order::RandomChunks(_)) && next_rand() % 2 == 0 {
                batch.reverse();
            }
            input.push_phonemes(&batch).expect("push");
            next_phoneme = end;
        }
        if pushed_audio < samples.len() {
            let end = (pushed_audio + block).min(samples.len());
            assert_eq!(
                audio.push_audio(&samples[pushed_audio..end]),
                0,
                "nothing dropped"
            );
            pushed_audio = end;
        } else {
            // The end of the clip: the audio is complete, analysed to its end as the bake does.
            session.flush_audio();
        }
        let audio_t = pushed_audio as f64 / f64::from(rate);
        let complete = pushed_audio >= samples.len() && next_phoneme >= items.len();
        while out.len() < total_frames {
            let t = out.len() as f64 / fps;
            if t + audio_lead > audio_t && !complete {
                break;
            }
            session.sample(t, &mut row).expect("sample");
            out.push(row.clone());
        }
    }
    out
}

#[test]
fn streaming_equals_offline_bake_for_any_block_size_and_arrival_order() {
    let (samples, rate, track) = clip("male_normal");
    let baked = bake_ipa_arkit(&samples, rate, &track);
    for block in [64, 256, 441, 1024, 4096] {
        for order in [Order::Forward, Order::Reversed, Order::RandomChunks(block as u64)] {
            let streamed = stream(&samples, rate, &track, block, order);
            assert_eq!(streamed.len(), baked.frames.len());
            let (d, at) = max_diff(&streamed, &baked.frames);
            assert!(
                d <= 1e-4,
                "block {block}, {order:?}: differs by {d} at frame {at}"
            );
        }
    }
}

fn push_all(audio: &mut AudioInput, samples: &[f32]) {
    for b in samples.chunks(512) {
        audio.push_audio(b);
    }
}

#[test]
fn no_phonemes_means_rest() {
    let (mut s, mut audio) = Session::new(&config(16_000)).expect("session");
    push_all(&mut audio, &vec![0.1; 16_000]);
    let mut out = vec![1.0; s.channel_count()];
    s.sample(0.5, &mut out).expect("sample");
    assert!(out.iter().all(|&w| w == 0.0), "{out:?}");
    assert_eq!(s.last_sources()[Viseme::Rest.index()], 1.0);
}

fn aaa(s: &Session) -> f32 {
    s.last_sources()[Viseme::Ahh.index()]
}

#[test]
fn a_late_phoneme_starts_from_the_current_weight_without_a_jump() {
    let (samples, rate, _) = clip("male_normal");
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    push_all(&mut audio, &samples);
    let input = s.phoneme_input();
    let mut out = vec![0.0; s.channel_count()];
    let mut prev = 0.0;
    let mut max_step = 0.0f32;
    for i in 0..60 {
        let t = 1.0 + f64::from(i) / 60.0;
        if i == 20 {
            // Arrives when its own onset (and start) have passed.
            input.push_phoneme("ɑ", t - 0.05, t + 0.15).expect("push");
        }
        s.sample(t, &mut out).expect("sample");
        let w = aaa(&s);
        max_step = max_step.max((w - prev).abs());
        prev = w;
    }
    assert_eq!(s.counters().late_phonemes, 1);
    assert!(max_step < 0.35, "late phoneme jumped by {max_step} in one frame");
    let first_after = {
        let (mut s2, mut a2) = Session::new(&config(rate)).expect("session");
        push_all(&mut a2, &samples);
        let mut o = vec![0.0; s2.channel_count()];
        s2.sample(1.0 + 20.0 / 60.0 - 1.0 / 60.0, &mut o).expect("sample");
        s2.phoneme_input()
            .push_phoneme("ɑ", 1.0 + 20.0 / 60.0 - 0.05, 1.0 + 20.0 / 60.0 + 0.15)
            .expect("push");
        s2.sample(1.0 + 20.0 / 60.0, &mut o).expect("sample");
        aaa(&s2)
    };
    assert!(
        first_after < 0.05,
        "starts from the current (zero) weight, got {first_after}"
    );
}

/// Samples `(index, t)` frames at 60 fps from 0.9 s, calling `at(i, input)` before each;
/// returns the Ahh weight per frame and the late count.
fn ahh_frames(at: impl Fn(usize, &lipsync::stream::PhonemeInput)) -> (Vec<f32>, u64) {
    let (samples, rate, _) = clip("male_normal");
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    push_all(&mut audio, &samples);
    let input = s.phoneme_input();
    let mut out = vec![0.0; s.channel_count()];
    let mut weights = Vec::new();
    for i in 0..60 {
        at(i, &input);
        s.sample(0.9 + i as f64 / 60.0, &mut out).expect("sample");
        weights.push(aaa(&s));
    }
    (weights, s.counters().late_phonemes)
}

fn largest_step(w: &[f32]) -> f32 {
    w.windows(2).map(|p| (p[1] - p[0]).abs()).fold(0.0, f32::max)
}

/// The largest difference of two weight tracks from frame `from` on.
fn largest_difference(a: &[f32], b: &[f32], from: usize) -> f32 {
    a.iter()
        .zip(b)
        .skip(from)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn a_revised_phoneme_keeps_its_arrival_and_is_not_late_again() {
    // A recogniser's growing last phone: pushed in time, then cut and pushed again with a
    // later end once its onset has begun. It must go on as if pushed once with the later end;
    // another articulation pushed in its place is late as before.
    let revision = |symbol: &'static str| {
        move |i: usize, input: &lipsync::stream::PhonemeInput| match i {
            0 => input.push_phoneme("ɑ", 1.2, 1.3).expect("push"),
            // t = 1.15: inside the onset (from 1.05), before the start.
            15 => {
                input.clear_after(1.2).expect("clear");
                input.push_phoneme(symbol, 1.2, 1.5).expect("push");
            }
            _ => {}
        }
    };
    let (once, late_once) = ahh_frames(|i, input| {
        if i == 0 {
            input.push_phoneme("ɑ", 1.2, 1.5).expect("push");
        }
    });
    let (revised, late_revised) = ahh_frames(revision("ɑ"));
    assert_eq!((late_once, late_revised), (0, 0));
    let worst = largest_difference(&once, &revised, 15);
    assert!(worst < 0.02, "the revised phoneme differs by {worst}");
    let (_, late_other) = ahh_frames(revision("u"));
    assert_eq!(late_other, 1, "another articulation in its place is late");
}

#[test]
fn a_phoneme_pushed_again_after_its_cut_has_been_sampled_is_late() {
    // Cancelled, sampled for ten frames, then sent again at the same times: not a revision,
    // so it rises from where the mouth is, without a jump, and counts as late.
    let (w, late) = ahh_frames(|i, input| match i {
        0 => input.push_phoneme("ɑ", 1.2, 1.5).expect("push"),
        15 => input.clear_after(1.2).expect("clear"),
        25 => input.push_phoneme("ɑ", 1.2, 1.5).expect("push"),
        _ => {}
    });
    assert_eq!(late, 1);
    assert!(largest_step(&w) < 0.35, "a jump of {}", largest_step(&w));
}

#[test]
fn a_late_phoneme_revised_twice_counts_as_late_once() {
    let (_, late) = ahh_frames(|i, input| match i {
        15 => input.push_phoneme("ɑ", 1.15, 1.3).expect("push"),
        16 | 17 => {
            input.clear_after(1.15).expect("clear");
            input
                .push_phoneme("ɑ", 1.15, 1.3 + 0.05 * (i - 15) as f64)
                .expect("push");
        }
        _ => {}
    });
    assert_eq!(late, 1);
}

#[test]
fn a_barge_in_inside_a_phoneme_eases_out_without_a_jump() {
    // The cut falls inside a phoneme whose curve shows: shortening it must not move its peak
    // under the mouth in one frame.
    let (w, _) = ahh_frames(|i, input| match i {
        0 => input.push_phoneme("ɑ", 1.2, 1.5).expect("push"),
        21 => input.clear_after(1.25).expect("clear"),
        _ => {}
    });
    assert!(largest_step(&w) < 0.35, "a jump of {}", largest_step(&w));
    assert!(w[59] < 0.01, "eased out: {}", w[59]);
}

#[test]
fn a_revision_keeps_the_phoneme_that_ends_at_the_cut() {
    // A recogniser's revision cuts at the start of the phone that changed; the phone before it
    // ends there (its f32 duration puts its end a hair past the cut) and shows: it stays.
    let (once, _) = ahh_frames(|i, input| {
        if i == 0 {
            input
                .push_phonemes(&[("ɑ", 1.0, 1.2), ("u", 1.2, 1.4)])
                .expect("push");
        }
    });
    let (revised, late) = ahh_frames(|i, input| match i {
        0 => input
            .push_phonemes(&[("ɑ", 1.0, 1.2), ("u", 1.2, 1.3)])
            .expect("push"),
        12 => {
            input.clear_after(1.2).expect("clear");
            input.push_phoneme("u", 1.2, 1.4).expect("push");
        }
        _ => {}
    });
    assert_eq!(late, 0);
    let worst = largest_difference(&once, &revised, 12);
    assert!(worst < 0.02, "the phoneme before the cut moved by {worst}");
}

#[test]
fn a_late_exact_twin_changes_nothing() {
    let (single, _) = ahh_frames(|i, input| {
        if i == 0 {
            input.push_phoneme("ɑ", 1.2, 1.5).expect("push");
        }
    });
    let (twin, late) = ahh_frames(|i, input| match i {
        0 => input.push_phoneme("ɑ", 1.2, 1.5).expect("push"),
        20 => input.push_phoneme("ɑ", 1.2, 1.5).expect("push"),
        _ => {}
    });
    assert_eq!(late, 1);
    let worst = largest_difference(&single, &twin, 0);
    assert!(worst < 1e-6, "the late twin moved the mouth by {worst}");
}

#[test]
fn peak_weights_use_partial_audio_then_settle() {
    let (samples, rate, _) = clip("male_normal");
    let track_end = 0.5;
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    s.phoneme_input().push_phoneme("ɑ", 0.3, track_end).expect("push");
    let mut out = vec![0.0; s.channel_count()];
    // Audio up to 0.4 s: the vowel's interval is half there.
    push_all(&mut audio, &samples[..(0.4 * f64::from(rate)) as usize]);
    s.sample(0.35, &mut out).expect("sample");
    let partial: Vec<f32> = out.clone();
    let partial_sources = *s.last_sources();
    push_all(&mut audio, &samples[(0.4 * f64::from(rate)) as usize..]);
    s.sample(0.35, &mut out).expect("sample");
    let settled = out.clone();
    // The settled value equals an offline bake of the same phoneme over the same audio.
    let track = PhonemeTrack::from_items(vec![lipsync::formats::TimedLabel {
        start_s: 0.3,
        end_s: track_end,
        label: Label::Phoneme {
            symbol: "ɑ".into(),
            stress: None,
        },
    }]);
    let mut options = {
        let mut c = BakeOptions::default();
        c.alphabet = Some(Alphabet::Ipa);
        c.fps = 100.0;
        c
    };
    options.analyzer.sample_rate = rate;
    let b = bake(
        &samples,
        rate,
        &track,
        &Rig::preset("arkit").expect("rig"),
        &options,
    )
    .expect("bake");
    let (d, _) = max_diff(
        std::slice::from_ref(&settled),
        std::slice::from_ref(&b.frames[35]),
    );
    assert!(d < 1e-4, "settled differs from offline by {d}");
    assert!(partial.iter().all(|w| w.is_finite() && (0.0..=1.0).contains(w)));
    assert!(partial_sources
        .iter()
        .all(|w| w.is_finite() && (0.0..=1.0).contains(w)));
    assert_ne!(partial, settled, "the partial mean was used, then replaced");
}

#[test]
fn duplicate_phonemes_collapse_and_overlaps_combine_by_maximum() {
    let (samples, rate, _) = clip("male_normal");
    let run = |pushes: &[(&str, f64, f64)]| {
        let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
        push_all(&mut audio, &samples);
        s.phoneme_input().push_phonemes(pushes).expect("push");
        let mut out = vec![0.0; s.channel_count()];
        (0..40)
            .map(|i| {
                s.sample(0.2 + f64::from(i) / 100.0, &mut out).expect("sample");
                *s.last_sources()
            })
            .collect::<Vec<_>>()
    };
    let once = run(&[("ɑ", 0.3, 0.45)]);
    let twice = run(&[("ɑ", 0.3, 0.45), ("ɑ", 0.3, 0.45)]);
    assert_eq!(once, twice, "an exact duplicate changes nothing");
    let overlap = run(&[("ɑ", 0.3, 0.45), ("u", 0.35, 0.5)]);
    assert!(overlap
        .iter()
        .any(|s| s[Viseme::Ahh.index()] > 0.3 && s[Viseme::Uuu.index()] > 0.3));
}

#[test]
fn sampling_backwards_is_allowed_and_pure() {
    let (samples, rate, track) = clip("male_normal");
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    let items: Vec<(String, f64, f64)> = track
        .items
        .iter()
        .map(|i| (symbol(&i.label), i.start_s, i.end_s))
        .collect();
    s.phoneme_input().push_phonemes(&items).expect("push");
    push_all(&mut audio, &samples);
    let mut a = vec![0.0; s.channel_count()];
    let mut b = vec![0.0; s.channel_count()];
    s.sample(2.0, &mut a).expect("sample");
    for t in [1.5, 0.2, 1.0, 2.5] {
        s.sample(t, &mut b).expect("sample");
    }
    s.sample(2.0, &mut b).expect("sample");
    assert_eq!(a, b);
}

#[test]
fn clear_after_cancels_later_phonemes_and_the_mouth_relaxes_smoothly() {
    let (samples, rate, _) = clip("male_normal");
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    push_all(&mut audio, &samples);
    let input = s.phoneme_input();
    input
        .push_phonemes(&[("ɑ", 0.9, 1.2), ("u", 1.2, 1.5), ("ɑ", 1.5, 1.8)])
        .expect("push");
    let mut out = vec![0.0; s.channel_count()];
    let mut prev: Option<[f32; 20]> = None;
    let mut max_step = 0.0f32;
    let mut after = Vec::new();
    for i in 0..90 {
        let t = 0.8 + f64::from(i) / 60.0;
        if i == 21 {
            input.clear_after(t).expect("clear");
        }
        s.sample(t, &mut out).expect("sample");
        let src = *s.last_sources();
        if let Some(p) = prev {
            for (x, y) in src.iter().zip(p.iter()).take(Viseme::COUNT).skip(1) {
                max_step = max_step.max((x - y).abs());
            }
        }
        prev = Some(src);
        if t > 1.3 {
            after.push(src);
        }
    }
    assert!(max_step < 0.3, "a jump of {max_step} in one 60 fps frame");
    for src in &after {
        assert_eq!(src[Viseme::Uuu.index()], 0.0, "later phonemes are gone");
        assert!(src[Viseme::Rest.index()] > 0.99);
    }
}

#[test]
fn a_full_ring_drops_and_counts_and_keeps_the_clock() {
    let rate = 16_000;
    let cfg = {
        let mut c = config(rate);
        c.ring_s = 0.5;
        c
    };
    let (mut s, mut audio) = Session::new(&cfg).expect("session");
    let mut dropped = 0;
    for _ in 0..(3 * rate / 256) {
        dropped += audio.push_audio(&[0.2; 256]);
    }
    assert!(dropped as f64 > 2.0 * f64::from(rate), "{dropped}");
    assert_eq!(s.counters().dropped_frames, dropped as u64);
    // Each drain does a bounded amount of work (a ring's worth of audio and of fill), so the
    // clock catches up over a few calls, never stalling one.
    let pushed = (3 * rate / 256 * 256) as f64 / f64::from(rate);
    let mut calls = 0;
    while s.analysed_s() < pushed - 1e-9 && calls < 100 {
        s.update();
        calls += 1;
    }
    assert!(calls <= 8, "caught up in {calls} drains");
    assert!(
        (s.analysed_s() - pushed).abs() < 1e-9,
        "{} vs {pushed}",
        s.analysed_s()
    );
    // And it recovers: new audio is analysed.
    assert_eq!(audio.push_audio(&[0.2; 256]), 0);
}

#[test]
fn bad_config_names_the_key() {
    for (json, needle) in [
        (r#"{"sample_rat": 48000}"#, "sample_rat"),
        (r#"{"sample_rate": 7999}"#, "7999"),
        (r#"{"rig": "nope"}"#, "nope"),
        (r#"{"voice": "robot"}"#, "robot"),
        (r#"{"channels": 0}"#, "channels"),
        (r#"{"alphabet": "klingon"}"#, "klingon"),
        (r#"{"coarticulation": {"onset_s": -1}}"#, "onset_s"),
        (r#"[1, 2]"#, "object"),
    ] {
        let err = Session::from_json(json).expect_err(json).to_string();
        assert!(err.contains(needle), "{json}: {err}");
    }
    assert!(Session::from_json("").is_ok() && Session::from_json("{}").is_ok());
    let (s, _) = Session::from_json(r#"{"rig": {"map": {"AAA": [["open", 1.0]]}}}"#).expect("inline rig");
    assert_eq!(s.channel_count(), 1);
}

#[test]
fn a_flush_after_an_overflow_many_rings_long_analyses_to_the_end() {
    let rate = 16_000;
    let mut c = config(rate);
    c.ring_s = 0.5;
    let (mut s, mut audio) = Session::new(&c).expect("session");
    // 10 s pushed with no drain: the ring keeps 0.5 s and 9.5 s are dropped (counted), far
    // more than one drain fills.
    let block: Vec<f32> = (0..256).map(|i| (i as f32 * 0.1).sin() * 0.2).collect();
    let blocks = 10 * rate as usize / block.len();
    for _ in 0..blocks {
        audio.push_audio(&block);
    }
    s.flush_audio();
    let expected = (blocks * block.len()) as f64 / f64::from(rate);
    assert!(
        (s.analysed_s() - expected).abs() < 0.02,
        "{} of {expected} s analysed",
        s.analysed_s()
    );
}

#[test]
fn threads_push_and_sample_concurrently() {
    let (samples, rate, track) = clip("male_normal");
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    let input = s.phoneme_input();
    let items: Vec<(String, f64, f64)> = track
        .items
        .iter()
        .map(|i| (symbol(&i.label), i.start_s, i.end_s))
        .collect();
    let repeats = 4;
    let dur = samples.len() as f64 / f64::from(rate);
    std::thread::scope(|scope| {
        scope.spawn(move || {
            for k in 0..repeats {
                for b in samples.chunks(256) {
                    audio.push_audio(b);
                }
                let _ = k;
            }
        });
        scope.spawn(move || {
            for k in 0..repeats {
                let shifted: Vec<(String, f64, f64)> = items
                    .iter()
                    .map(|(p, a, b)| (p.clone(), a + dur * f64::from(k), b + dur * f64::from(k)))
                    .collect();
                for chunk in shifted.chunks(5) {
                    while input.push_phonemes(chunk).is_err() {
                        std::thread::yield_now();
                    }
                }
            }
        });
        let mut out = vec![0.0; s.channel_count()];
        let mut t = 0.0;
        while t < dur * f64::from(repeats) {
            s.sample(t, &mut out).expect("sample");
            // The model's own output, before the rig's clamp.
            assert!(s
                .last_sources()
                .iter()
                .all(|w| w.is_finite() && (0.0..=1.0).contains(w)));
            t += 1.0 / 240.0;
        }
    });
    // One `update` does a bounded amount of work (a ring's worth); `flush_audio` drains all.
    s.flush_audio();
    let expected = dur * f64::from(repeats);
    // The producer runs far ahead of real time, so the ring may overflow; dropped frames are
    // counted and still advance the clock.
    assert!(
        (s.analysed_s() - expected).abs() < 0.02,
        "{} of {expected} s analysed",
        s.analysed_s()
    );
}

#[test]
fn worker_mode_gives_the_same_weights_as_direct_mode() {
    let (samples, rate, track) = clip("male_normal");
    let items: Vec<(String, f64, f64)> = track
        .items
        .iter()
        .map(|i| (symbol(&i.label), i.start_s, i.end_s))
        .collect();
    let times: Vec<f64> = (0..170).map(|i| f64::from(i) / 60.0).collect();

    let (mut direct, mut audio) = Session::new(&config(rate)).expect("session");
    direct.phoneme_input().push_phonemes(&items).expect("push");
    push_all(&mut audio, &samples);
    let mut out = vec![0.0; direct.channel_count()];
    let expected: Vec<Vec<f32>> = times
        .iter()
        .map(|&t| {
            direct.sample(t, &mut out).expect("sample");
            out.clone()
        })
        .collect();

    let (session, mut audio) = Session::new(&config(rate)).expect("session");
    let input = session.phoneme_input();
    let (worker, mut sampler) = session
        .into_worker(std::time::Duration::from_millis(1))
        .expect("thread");
    input.push_phonemes(&items).expect("push");
    push_all(&mut audio, &samples);
    let total = samples.len() as f64 / f64::from(rate);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    // Wait (without sampling, which would move "now" and make the phonemes late) until the
    // worker has analysed everything and published it.
    while sampler.analysed_s() < total - 1e-9 {
        assert!(std::time::Instant::now() < deadline, "worker did not catch up");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    // One more round so the settled weights of the last phonemes are published too.
    std::thread::sleep(std::time::Duration::from_millis(20));
    for (t, want) in times.iter().zip(&expected) {
        sampler.sample(*t, &mut out).expect("sample");
        let (d, _) = max_diff(std::slice::from_ref(&out), std::slice::from_ref(want));
        assert!(d <= 1e-6, "worker differs from direct by {d} at {t}");
    }
    let session = worker.stop().expect("the session comes back");
    assert_eq!(session.counters().dropped_frames, 0);
}

#[test]
fn interleaved_channels_are_downmixed_alike() {
    let (samples, rate, track) = clip("male_normal");
    let items: Vec<(String, f64, f64)> = track
        .items
        .iter()
        .map(|i| (symbol(&i.label), i.start_s, i.end_s))
        .collect();
    let run = |channels: u16| {
        let cfg = {
            let mut c = config(rate);
            c.channels = channels;
            c
        };
        let (mut s, mut audio) = Session::new(&cfg).expect("session");
        s.phoneme_input().push_phonemes(&items).expect("push");
        let interleaved: Vec<f32> = samples
            .iter()
            .flat_map(|&x| std::iter::repeat_n(x, usize::from(channels)))
            .collect();
        for b in interleaved.chunks(usize::from(channels) * 301) {
            audio.push_audio(b);
        }
        let mut out = vec![0.0; s.channel_count()];
        (0..150)
            .map(|i| {
                s.sample(f64::from(i) / 60.0, &mut out).expect("sample");
                out.clone()
            })
            .collect::<Vec<_>>()
    };
    let mono = run(1);
    for channels in [2, 3, 6] {
        let (d, at) = max_diff(&run(channels), &mono);
        assert!(d < 1e-5, "{channels} channels differ by {d} at frame {at}");
    }
}

#[test]
fn audio_only_mode_drives_the_mouth_without_phonemes() {
    let (samples, rate, track) = clip("male_normal");
    let cfg = {
        let mut c = config(rate);
        c.mode = lipsync::stream::Mode::AudioOnly;
        c
    };
    let (mut s, mut audio) = Session::new(&cfg).expect("session");
    assert!(s.is_audio_only());
    let delay = s.latency().output_delay_s;
    assert!(delay > 0.0 && delay < 0.1, "declared delay {delay}");
    let mut out = vec![0.0; s.channel_count()];
    // Silence first: rest.
    audio.push_audio(&vec![0.0; rate as usize / 2]);
    s.sample(0.2, &mut out).expect("sample");
    assert!(out.iter().all(|&w| w < 0.05), "silence is rest: {out:?}");
    // Then the clip, shifted by the half second of silence; sample every open vowel midpoint.
    push_all(&mut audio, &samples);
    let mut open = 0;
    let mut vowels = 0;
    for item in &track.items {
        let sym = symbol(&item.label);
        if ["ɑː", "æ", "ʌ", "ɔː"].contains(&sym.as_str()) {
            vowels += 1;
            s.sample(0.5 + 0.5 * (item.start_s + item.end_s), &mut out)
                .expect("sample");
            open += usize::from(s.last_sources()[Viseme::COUNT] > 0.2);
        }
    }
    assert!(
        vowels >= 5 && open * 10 >= vowels * 7,
        "{open} of {vowels} open vowels open the jaw"
    );
    let bad = Session::from_json(r#"{"mode": "telepathy"}"#)
        .expect_err("bad mode")
        .to_string();
    assert!(bad.contains("telepathy"), "{bad}");
}
