//! One pipeline: a session gives the offline bake's weights however its work is split in time
//! (drain granularity, sampling lag, phonemes before, with or after their audio), to the last
//! frame once the audio is flushed; both modes give the same weights directly and in worker
//! mode, through Rust and the C ABI; lines of any real length keep every future phoneme; a
//! batch goes in whole or not at all under any concurrency; the documented defaults are the
//! code's.

#![expect(unsafe_code, reason = "the C ABI half calls the exports from Rust")]

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use lipsync::formats::{Label, PhonemeTrack};
use lipsync::phoneme::Alphabet;
use lipsync::stream::{Mode, PushError, Session, SessionConfig, DEFAULT_MAX_PHONEMES};
use lipsync::viseme::Viseme;
use lipsync_testkit::clips::speech_clip as clip;
use lipsync_testkit::frames::{bake_ipa_arkit as baked, max_diff};
use lipsync_testkit::harness::root;

fn items(track: &PhonemeTrack) -> Vec<(String, f64, f64)> {
    track
        .items
        .iter()
        .map(|i| {
            let s = match &i.label {
                Label::Phoneme { symbol, .. } => symbol.clone(),
                _ => String::new(),
            };
            (s, i.start_s, i.end_s)
        })
        .collect()
}

fn config(rate: u32) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.alphabet = Some(Alphabet::Ipa);
    c.ring_s = 8.0;
    c
}

/// When the phonemes reach the session, relative to their audio.
#[derive(Clone, Copy, Debug)]
enum Arrival {
    /// All of them before any audio (a TTS that knows the whole line).
    AllFirst,
    /// Each as its audio starts arriving.
    WithAudio,
    /// Each once its audio has wholly arrived (an aligner running behind the audio).
    AfterAudio,
}

/// How a live caller splits the work.
#[derive(Clone, Copy, Debug)]
struct Split {
    /// Audio frames per `push_audio`.
    block: usize,
    /// Audio frames between drains (`sample` calls): one block, or 2 s of audio.
    drain_every: usize,
    /// The sampling time stays this far behind the audio head.
    lag_s: f64,
    arrival: Arrival,
}

/// Streams a clip as `split` says and returns every 60 fps frame, the last ones included
/// (sampled after `flush_audio`).
fn stream(samples: &[f32], rate: u32, track: &PhonemeTrack, split: Split) -> Vec<Vec<f32>> {
    let (mut session, mut audio) = Session::new(&config(rate)).expect("session");
    let input = session.phoneme_input();
    let mut pending = items(track);
    if let Arrival::AllFirst = split.arrival {
        input.push_phonemes(&pending).expect("push");
        pending.clear();
    }
    let fps = 60.0;
    let count = (samples.len() as f64 / f64::from(rate) * fps).floor() as usize + 1;
    let mut out = Vec::with_capacity(count);
    let mut row = vec![0.0f32; session.channel_count()];
    let mut pushed = 0usize;
    let mut since_drain = 0usize;
    let mut next = 0usize;
    while pushed < samples.len() {
        let end = (pushed + split.block).min(samples.len());
        assert_eq!(audio.push_audio(&samples[pushed..end]), 0, "nothing dropped");
        since_drain += end - pushed;
        pushed = end;
        let head = pushed as f64 / f64::from(rate);
        while let Some((_, start, stop)) = pending.get(next) {
            let due = match split.arrival {
                Arrival::AllFirst => true,
                Arrival::WithAudio => *start <= head,
                Arrival::AfterAudio => *stop <= head,
            };
            if !due {
                break;
            }
            input.push_phonemes(&pending[next..next + 1]).expect("push");
            next += 1;
        }
        if since_drain < split.drain_every && pushed < samples.len() {
            continue;
        }
        since_drain = 0;
        while out.len() < count && (out.len() as f64 / fps) + split.lag_s <= head {
            session.sample(out.len() as f64 / fps, &mut row).expect("sample");
            out.push(row.clone());
        }
    }
    input.push_phonemes(&pending[next..]).expect("push the rest");
    session.flush_audio();
    while out.len() < count {
        session.sample(out.len() as f64 / fps, &mut row).expect("sample");
        out.push(row.clone());
    }
    let c = session.counters();
    assert_eq!((c.late_phonemes, c.dropped_frames), (0, 0), "{split:?}: {c:?}");
    out
}

#[test]
fn streaming_equals_the_bake_for_any_split_in_time_to_the_last_frame() {
    for name in ["female_normal", "male_fast"] {
        let (samples, rate, track) = clip(name);
        let reference = baked(&samples, rate, &track);
        let (probe, _) = Session::new(&config(rate)).expect("session");
        let lat = probe.latency();
        let longest = track
            .items
            .iter()
            .map(|i| i.end_s - i.start_s)
            .fold(0.0, f64::max);
        // The documented leads: audio analysed this far past a frame, phonemes known this far
        // ahead of it.
        let audio_lead = lat.max_onset_s + longest + lat.weight_settle_s;
        let phoneme_lead = lat.phoneme_lead_s + longest;
        let two_s = 2 * rate as usize;
        let mut splits = Vec::new();
        for (block, drain_every) in [(64, 64), (256, two_s), (1024, 1024)] {
            for lag in [audio_lead, 1.0, 3.0] {
                splits.push(Split {
                    block,
                    drain_every,
                    lag_s: lag,
                    arrival: Arrival::AllFirst,
                });
            }
            splits.push(Split {
                block,
                drain_every,
                lag_s: (phoneme_lead + 0.05).max(audio_lead),
                arrival: Arrival::WithAudio,
            });
            splits.push(Split {
                block,
                drain_every,
                lag_s: phoneme_lead + longest + 0.05,
                arrival: Arrival::AfterAudio,
            });
        }
        for split in splits {
            let streamed = stream(&samples, rate, &track, split);
            let (d, at) = max_diff(&streamed, &reference.frames);
            assert!(
                d <= 1e-4,
                "{name} {split:?}: differs by {d} at frame {at} of {}",
                streamed.len()
            );
        }
    }
}

#[test]
fn without_a_flush_the_last_phoneme_never_settles() {
    // The mutation check for the test above: the same stream without `flush_audio` differs
    // from the bake at the clip's end. A line cut 10 ms after a vowel (whose weight depends on
    // the audio), as a TTS's chunk can end.
    let (samples, rate, mut track) = clip("female_normal");
    let vowels = [
        "ɑː", "æ", "ʌ", "ɔː", "ɪ", "i", "ɛ", "ə", "eɪ", "aɪ", "oʊ", "uː", "iː",
    ];
    while track.items.last().is_some_and(
        |i| !matches!(&i.label, Label::Phoneme { symbol, .. } if vowels.contains(&symbol.as_str())),
    ) {
        track.items.pop();
    }
    let end = track.items.last().expect("a phoneme").end_s + 0.01;
    let samples = samples[..(end * f64::from(rate)) as usize].to_vec();
    let reference = baked(&samples, rate, &track);
    let (mut s, mut audio) = Session::new(&config(rate)).expect("session");
    s.phoneme_input().push_phonemes(&items(&track)).expect("push");
    audio.push_audio(&samples);
    let mut row = vec![0.0; s.channel_count()];
    let frames: Vec<Vec<f32>> = (0..reference.frames.len())
        .map(|i| {
            s.sample(i as f64 / 60.0, &mut row).expect("sample");
            row.clone()
        })
        .collect();
    let (d, at) = max_diff(&frames, &reference.frames);
    assert!(
        d > 1e-3 && at * 10 > frames.len() * 8,
        "unflushed differs by {d} at {at}"
    );
    // Flushing mends it, and more audio afterwards continues on the same clock.
    s.flush_audio();
    let flushed: Vec<Vec<f32>> = (0..reference.frames.len())
        .map(|i| {
            s.sample(i as f64 / 60.0, &mut row).expect("sample");
            row.clone()
        })
        .collect();
    let (d, at) = max_diff(&flushed, &reference.frames);
    assert!(d <= 1e-4, "flushed differs by {d} at {at}");
    let before = s.analysed_frames();
    audio.push_audio(&samples[..1000]);
    s.update();
    assert_eq!(
        s.analysed_frames(),
        before + 1000,
        "the clock goes on from the real end"
    );
}

/// Samples every frame of `count` at 60 fps after the session has everything.
fn frames_direct(s: &mut Session, count: usize) -> Vec<Vec<f32>> {
    let mut row = vec![0.0; s.channel_count()];
    (0..count)
        .map(|i| {
            s.sample(i as f64 / 60.0, &mut row).expect("sample");
            row.clone()
        })
        .collect()
}

#[test]
fn both_modes_give_the_same_weights_directly_and_in_worker_mode() {
    let (samples, rate, track) = clip("male_normal");
    let count = (samples.len() as f64 / f64::from(rate) * 60.0) as usize;
    for mode in [Mode::Phonemes, Mode::AudioOnly] {
        let mut cfg = config(rate);
        cfg.mode = mode;
        let (mut direct, mut audio) = Session::new(&cfg).expect("session");
        direct
            .phoneme_input()
            .push_phonemes(&items(&track))
            .expect("push");
        audio.push_audio(&samples);
        direct.flush_audio();
        let expected = frames_direct(&mut direct, count);
        let moving = expected.iter().flatten().fold(0.0f32, |m, &w| m.max(w));
        assert!(moving > 0.5, "{mode:?}: the mouth moves ({moving})");

        let (session, mut audio) = Session::new(&cfg).expect("session");
        let input = session.phoneme_input();
        let (worker, mut sampler) = session.into_worker(Duration::from_millis(1)).expect("thread");
        input.push_phonemes(&items(&track)).expect("push");
        audio.push_audio(&samples);
        sampler.flush_audio();
        let deadline = Instant::now() + Duration::from_secs(20);
        while !sampler.flush_done() {
            assert!(Instant::now() < deadline, "{mode:?}: the worker did not flush");
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut row = vec![0.0; sampler.channel_count()];
        let mut got = Vec::with_capacity(count);
        for i in 0..count {
            let t = i as f64 / 60.0;
            while !sampler.covers(t) {
                assert!(
                    Instant::now() < deadline,
                    "{mode:?}: the worker's window did not reach {t}"
                );
                sampler.sample(t, &mut row).expect("sample");
                std::thread::sleep(Duration::from_millis(1));
            }
            sampler.sample(t, &mut row).expect("sample");
            got.push(row.clone());
        }
        let (d, at) = max_diff(&got, &expected);
        assert!(
            d <= 1e-6,
            "{mode:?}: worker differs from direct by {d} at frame {at}"
        );
        drop(worker);
    }
}

#[test]
fn both_modes_give_the_same_weights_directly_and_in_worker_mode_through_the_c_abi() {
    use lipsync::ffi::*;
    let (samples, rate, track) = clip("male_normal");
    let count = (samples.len() as f64 / f64::from(rate) * 60.0) as usize;
    let symbols: Vec<std::ffi::CString> = items(&track)
        .iter()
        .map(|(s, _, _)| std::ffi::CString::new(s.as_str()).expect("symbol"))
        .collect();
    let phonemes: Vec<lipsync_phoneme> = track
        .items
        .iter()
        .zip(&symbols)
        .map(|(i, s)| lipsync_phoneme {
            symbol: s.as_ptr(),
            start_s: i.start_s,
            end_s: i.end_s,
        })
        .collect();
    for mode in ["phonemes", "audio_only"] {
        let json = std::ffi::CString::new(format!(
            r#"{{"sample_rate": {rate}, "alphabet": "ipa", "ring_s": 8, "mode": "{mode}"}}"#
        ))
        .expect("json");
        let run = |worker: bool| -> Vec<Vec<f32>> {
            let mut s = std::ptr::null_mut();
            // SAFETY: valid pointers for every call; the handle is freed once at the end.
            unsafe {
                assert_eq!(lipsync_session_new(json.as_ptr(), &mut s), lipsync_status::Ok);
                if worker {
                    assert_eq!(lipsync_session_start_worker(s, 0.001), lipsync_status::Ok);
                    assert_eq!(
                        lipsync_session_start_worker(s, 0.001),
                        lipsync_status::InvalidArgument
                    );
                }
                assert_eq!(
                    lipsync_session_push_phonemes(s, phonemes.as_ptr(), phonemes.len()),
                    lipsync_status::Ok
                );
                assert_eq!(
                    lipsync_session_push_audio(s, samples.as_ptr(), samples.len()),
                    lipsync_status::Ok
                );
                assert_eq!(lipsync_session_flush_audio(s), lipsync_status::Ok);
                let total = samples.len() as f64 / f64::from(rate);
                assert!((lipsync_session_analysed_s(s) - total).abs() < 1e-9);
                let n = lipsync_session_channel_count(s);
                let mut row = vec![0.0f32; n];
                let frames = (0..count)
                    .map(|i| {
                        assert_eq!(
                            lipsync_session_sample(s, i as f64 / 60.0, row.as_mut_ptr(), n),
                            lipsync_status::Ok
                        );
                        row.clone()
                    })
                    .collect();
                lipsync_session_free(s);
                frames
            }
        };
        let direct = run(false);
        let worker = run(true);
        let (d, at) = max_diff(&worker, &direct);
        assert!(
            d <= 1e-6,
            "{mode}: C worker differs from direct by {d} at frame {at}"
        );
        let moving = direct.iter().flatten().fold(0.0f32, |m, &w| m.max(w));
        assert!(moving > 0.5, "{mode}: the mouth moves ({moving})");
    }
}

/// A 10-minute line: "m a" pairs, 75 ms each, about 8000 phonemes.
fn long_line() -> Vec<(&'static str, f64, f64)> {
    (0..8000)
        .map(|i| {
            let t = 0.2 + i as f64 * 0.075;
            (if i % 2 == 0 { "m" } else { "ɑ" }, t, t + 0.075)
        })
        .collect()
}

/// The mouth at the midpoint of the first `m`, then at the last `ɑ`.
fn first_closure_and_last_vowel(s: &mut Session, line: &[(&str, f64, f64)]) -> (f32, f32) {
    let mut row = vec![0.0; s.channel_count()];
    let (_, a, b) = line[0];
    s.sample(0.5 * (a + b), &mut row).expect("sample");
    let closed = s.last_sources()[Viseme::Mmm.index()];
    let (_, a, b) = line[line.len() - 1];
    s.sample(0.5 * (a + b), &mut row).expect("sample");
    let open = s.last_sources()[Viseme::Ahh.index()].max(s.last_sources()[Viseme::Aaa.index()]);
    (closed, open)
}

#[test]
fn a_ten_minute_line_pushed_at_once_plays_from_its_first_phoneme() {
    let line = long_line();
    for one_by_one in [false, true] {
        let (mut s, _audio) = Session::new(&config(16_000)).expect("session");
        let input = s.phoneme_input();
        if one_by_one {
            for item in &line {
                input
                    .push_phonemes(std::slice::from_ref(item))
                    .expect("one by one");
            }
        } else {
            input.push_phonemes(&line).expect("at once");
        }
        s.update();
        assert_eq!(s.scheduled_phonemes(), line.len());
        let (closed, open) = first_closure_and_last_vowel(&mut s, &line);
        assert!(
            closed >= 0.9,
            "one by one {one_by_one}: the first m closes the lips ({closed})"
        );
        assert!(
            open > 0.3,
            "one by one {one_by_one}: the last vowel opens ({open})"
        );
        let c = s.counters();
        assert_eq!((c.evicted_phonemes, c.rejected_phonemes), (0, 0), "{c:?}");
    }
}

#[test]
fn a_line_beyond_the_budget_is_refused_whole_and_loses_nothing() {
    let line = long_line();
    let mut cfg = config(16_000);
    cfg.max_phonemes = 4096;
    let (mut s, mut audio) = Session::new(&cfg).expect("session");
    let input = s.phoneme_input();
    input.push_phonemes(&line[..100]).expect("a first sentence");
    assert_eq!(input.push_phonemes(&line[100..]), Err(PushError::QueueFull));
    s.update();
    assert_eq!(s.scheduled_phonemes(), 100, "the refused batch queued nothing");
    assert_eq!(s.phonemes_held(), 100);
    // One by one, the pushes succeed until the budget is full, then each is refused.
    let mut accepted = 100;
    for item in &line[100..] {
        match input.push_phonemes(std::slice::from_ref(item)) {
            Ok(()) => accepted += 1,
            Err(PushError::QueueFull) => break,
            Err(e) => panic!("{e}"),
        }
    }
    assert_eq!(accepted, 4096);
    s.update();
    assert_eq!(s.scheduled_phonemes(), 4096);
    let (closed, _) = first_closure_and_last_vowel(&mut s, &line[..4096]);
    assert!(closed >= 0.9, "the first m still closes the lips ({closed})");
    // Once the sampling time (and the audio clock: "now" runs at most CLOCK_LEAD_S ahead of
    // it) has passed the first ones by the history, there is room again.
    let silence = vec![0.0f32; 16_000];
    for _ in 0..=(line[2000].1 as usize) {
        audio.push_audio(&silence);
    }
    let mut row = vec![0.0; s.channel_count()];
    s.sample(line[2000].1, &mut row).expect("sample");
    input
        .push_phonemes(&line[4096..4200])
        .expect("room once the past is forgotten");
}

#[test]
fn concurrent_batches_go_in_whole_or_not_at_all_and_the_counters_add_up() {
    const THREADS: usize = 4;
    const BATCH: usize = 600;
    const ROUNDS: usize = 150;
    for round in 0..ROUNDS {
        let mut cfg = config(16_000);
        cfg.max_phonemes = 1024;
        let (mut s, _audio) = Session::new(&cfg).expect("session");
        let go = Arc::new(AtomicBool::new(false));
        let accepted = Arc::new(AtomicU64::new(0));
        let handles: Vec<_> = (0..THREADS)
            .map(|k| {
                let input = s.phoneme_input();
                let go = Arc::clone(&go);
                let accepted = Arc::clone(&accepted);
                std::thread::spawn(move || {
                    let batch: Vec<(&str, f64, f64)> = (0..BATCH)
                        .map(|i| {
                            let t = 1.0 + (k * BATCH + i) as f64 * 0.05;
                            ("a", t, t + 0.05)
                        })
                        .collect();
                    while !go.load(Ordering::Acquire) {
                        std::hint::spin_loop();
                    }
                    match input.push_phonemes(&batch) {
                        Ok(()) => {
                            accepted.fetch_add(1, Ordering::Relaxed);
                        }
                        Err(PushError::QueueFull) => {}
                        Err(e) => panic!("{e}"),
                    }
                })
            })
            .collect();
        go.store(true, Ordering::Release);
        // The session drains while they push.
        for _ in 0..50 {
            s.update();
        }
        for h in handles {
            h.join().expect("pusher");
        }
        s.update();
        let ok = accepted.load(Ordering::Relaxed) as usize;
        assert_eq!(ok, 1, "round {round}: exactly one 600-batch fits in 1024");
        assert_eq!(
            s.scheduled_phonemes(),
            ok * BATCH,
            "round {round}: whole batches only"
        );
        let c = s.counters();
        assert_eq!(
            c.rejected_phonemes as usize,
            (THREADS - ok) * BATCH,
            "round {round}"
        );
    }
}

/// Several producers push batches of different sizes at once, round after round, while the
/// session drains: each call queues all its items or none. Checked per call, not only in
/// total: every batch has its own stretch of the timeline, and after the round the mouth
/// moves at every phoneme of each accepted batch and at none of each refused one. The
/// counters add up: scheduled = the accepted sizes, refused = the refused sizes, the budget
/// held = what is scheduled.
#[test]
fn every_concurrent_batch_goes_in_whole_or_not_at_all_checked_per_call() {
    const SIZES: [usize; 5] = [90, 170, 260, 410, 530];
    const ROUNDS: usize = 60;
    let (mut some, mut all_in) = (0, 0);
    for round in 0..ROUNDS {
        let mut cfg = config(16_000);
        cfg.max_phonemes = 1024;
        let (mut s, _audio) = Session::new(&cfg).expect("session");
        let go = Arc::new(AtomicBool::new(false));
        // Thread k's batch: "m ɑ m ɑ …" 0.1 s apart from 1 + 100·k s on.
        let batch = |k: usize| -> Vec<(&'static str, f64, f64)> {
            (0..SIZES[k])
                .map(|i| {
                    let t = 1.0 + 100.0 * k as f64 + i as f64 * 0.1;
                    (if i % 2 == 0 { "m" } else { "ɑ" }, t, t + 0.08)
                })
                .collect()
        };
        let handles: Vec<_> = (0..SIZES.len())
            .map(|k| {
                let input = s.phoneme_input();
                let go = Arc::clone(&go);
                let items = batch(k);
                std::thread::spawn(move || {
                    while !go.load(Ordering::Acquire) {
                        std::hint::spin_loop();
                    }
                    match input.push_phonemes(&items) {
                        Ok(()) => true,
                        Err(PushError::QueueFull) => false,
                        Err(e) => panic!("{e}"),
                    }
                })
            })
            .collect();
        go.store(true, Ordering::Release);
        for _ in 0..20 {
            s.update();
        }
        let accepted: Vec<bool> = handles.into_iter().map(|h| h.join().expect("pusher")).collect();
        s.update();
        let in_sum: usize = (0..SIZES.len()).filter(|&k| accepted[k]).map(|k| SIZES[k]).sum();
        let out_sum: usize = (0..SIZES.len()).filter(|&k| !accepted[k]).map(|k| SIZES[k]).sum();
        assert!(in_sum <= 1024, "round {round}: {in_sum} queued beyond the budget");
        // Greedy in any order fills at least until the smallest refused batch no longer fits.
        if let Some(k) = (0..SIZES.len()).find(|&k| !accepted[k]) {
            assert!(
                in_sum + SIZES[k] > 1024,
                "round {round}: batch {k} refused though it fits"
            );
        }
        assert_eq!(s.scheduled_phonemes(), in_sum, "round {round}: {accepted:?}");
        assert_eq!(s.phonemes_held(), in_sum, "round {round}");
        let c = s.counters();
        assert_eq!(c.rejected_phonemes as usize, out_sum, "round {round}: {c:?}");
        assert_eq!(c.evicted_phonemes, 0);
        let mut out = vec![0.0; s.channel_count()];
        for (k, &ok) in accepted.iter().enumerate() {
            for (i, &(_, a, b)) in batch(k).iter().enumerate() {
                s.sample(0.5 * (a + b), &mut out).expect("sample");
                let open = s.last_sources()[1..18].iter().fold(0.0f32, |m, &w| m.max(w));
                assert!(
                    (open > 0.3) == ok,
                    "round {round}: batch {k} (accepted {ok}) item {i}: mouth {open}"
                );
            }
        }
        some += usize::from(accepted.iter().any(|&a| !a));
        all_in += usize::from(accepted.iter().filter(|&&a| a).count() >= 2);
    }
    // The rounds did race: refusals happened, and several batches went in together.
    assert!(
        some > 0 && all_in > 0,
        "refused in {some} rounds, ≥ 2 accepted in {all_in}"
    );
}

#[test]
fn the_documented_defaults_are_the_code_s() {
    let d = SessionConfig::default();
    assert_eq!(d.max_phonemes, DEFAULT_MAX_PHONEMES);
    let numbers: [(&str, f64); 8] = [
        ("sample_rate", f64::from(d.sample_rate)),
        ("channels", f64::from(d.channels)),
        ("stats_window_s", f64::from(d.stats_window_s)),
        ("history_s", f64::from(d.history_s)),
        ("ring_s", f64::from(d.ring_s)),
        ("max_phonemes", d.max_phonemes as f64),
        ("fmin_hz", f64::from(d.fmin_hz)),
        ("fmax_hz", f64::from(d.fmax_hz)),
    ];
    // The header's table: "| `key` | default | meaning |".
    let header = std::fs::read_to_string(root().join("include/lipsync.h")).expect("header");
    // The README's list: "`key` (default)".
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    let readme = readme.split_whitespace().collect::<Vec<_>>().join(" ");
    for (key, value) in numbers {
        let row = header
            .lines()
            .find(|l| l.contains(&format!("| `{key}` |")))
            .or_else(|| {
                // fmin/fmax share a row: "| `fmin_hz`, `fmax_hz` | 55, 600 |".
                header
                    .lines()
                    .find(|l| l.contains(&format!("`{key}`")) && l.contains("| `fmin_hz`, `fmax_hz` |"))
            })
            .unwrap_or_else(|| panic!("the header documents {key}"));
        let cell = row.split('|').nth(2).expect("a default column").trim();
        let documented: Vec<f64> = cell.split(',').filter_map(|v| v.trim().parse().ok()).collect();
        assert!(
            documented.contains(&value),
            "header: {key} documented as {cell}, the code's default is {value}"
        );
        let mention = format!("`{key}` (");
        let at = readme
            .find(&mention)
            .or_else(|| readme.find("`fmin_hz`/`fmax_hz` ("))
            .unwrap_or_else(|| panic!("the README documents {key}"));
        let after = &readme[at..];
        let inside = &after[after.find('(').expect("(") + 1..after.find(')').expect(")")];
        let documented: Vec<f64> = inside
            .split(|c: char| c == '/' || c == ':' || c.is_whitespace())
            .filter_map(|v| v.trim().parse().ok())
            .collect();
        assert!(
            documented.contains(&value),
            "README: {key} documented as ({inside}), the code's default is {value}"
        );
    }
}
