//! Bad input to the live API: hostile audio, hostile phoneme streams, impossible
//! configurations. Every case ends in its documented outcome (an error naming the problem, or
//! a defined fallback) and every sampled weight is finite and in [0, 1]. Nothing panics.
//!
//! `cargo test --release --test bad_input`

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use lipsync::analysis::{Analyzer, AnalyzerConfig, ConfigError};
use lipsync::stream::{
    AudioInput, Mode, PhonemeInput, PushError, SampleError, Session, SessionConfig, CLOCK_LEAD_S,
    MAX_DRAIN_FRAMES, MAX_TIME_S,
};

const RATE: u32 = 16_000;

fn config() -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = RATE;
    c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
    c.ring_s = 4.0;
    c
}

fn session(config: &SessionConfig) -> (Session, AudioInput) {
    Session::new(config).expect("valid config")
}

/// Phonemes of "papa sees" every 0.6 s over `dur_s`.
fn speech(input: &PhonemeInput, dur_s: f64) {
    let word = [
        ("p", 0.08),
        ("a", 0.15),
        ("p", 0.08),
        ("a", 0.12),
        ("s", 0.1),
        ("i", 0.07),
    ];
    let mut t = 0.05;
    while t < dur_s - 0.6 {
        for (s, d) in word {
            input.push_phoneme(s, t, t + d).expect("push");
            t += d;
        }
    }
}

/// Asserts every weight is finite and in [0, 1]; returns their sum.
fn check(weights: &[f32], context: &str) -> f32 {
    for (i, &w) in weights.iter().enumerate() {
        assert!(
            w.is_finite() && (0.0..=1.0).contains(&w),
            "{context}: channel {i} = {w}"
        );
    }
    weights.iter().sum()
}

/// Samples at 60 fps over `[0, dur_s]`; returns the largest weight sum.
fn sample_all(s: &mut Session, dur_s: f64, context: &str) -> f32 {
    let mut out = vec![0.0; s.channel_count()];
    let mut peak = 0.0f32;
    let frames = (dur_s * 60.0) as usize;
    for k in 0..=frames {
        let t = k as f64 / 60.0;
        s.sample(t, &mut out).expect("sample");
        peak = peak.max(check(&out, &format!("{context} t={t:.3}")));
        for &src in s.last_sources() {
            assert!(
                src.is_finite() && (0.0..=1.0).contains(&src),
                "{context}: source {src}"
            );
        }
    }
    peak
}

/// Pushes `samples` in 256-frame blocks with phonemes for speech over it, then samples it all.
fn run_signal(samples: &[f32], context: &str) -> (f32, Session) {
    let (mut s, mut audio) = session(&config());
    speech(&s.phoneme_input(), samples.len() as f64 / f64::from(RATE));
    for block in samples.chunks(256) {
        audio.push_audio(block);
    }
    let dur = samples.len() as f64 / f64::from(RATE);
    let peak = sample_all(&mut s, dur, context);
    assert_eq!(s.analysed_frames(), samples.len() as u64, "{context}: the clock");
    assert_eq!(s.counters().dropped_frames, 0, "{context}");
    (peak, s)
}

/// A speech-like voiced signal: a 150 Hz pulse-ish tone at about −20 dBFS.
fn voice(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let t = i as f32 / RATE as f32;
            let p = (t * 150.0).fract();
            0.1 * ((2.0 * std::f32::consts::PI * 150.0 * t).sin() + 0.5 * (1.0 - 2.0 * p))
        })
        .collect()
}

/// xorshift noise in [-1, 1).
fn noise(n: usize, seed: u32) -> Vec<f32> {
    let mut x = seed.max(1);
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x as f32 / u32::MAX as f32) * 2.0 - 1.0
        })
        .collect()
}

const N: usize = 2 * RATE as usize;

#[test]
fn nan_and_infinite_samples_are_silence_and_never_reach_the_weights() {
    for (name, bad) in [
        ("NaN", f32::NAN),
        ("+Inf", f32::INFINITY),
        ("-Inf", f32::NEG_INFINITY),
    ] {
        // All bad.
        let (peak, _) = run_signal(&vec![bad; N], name);
        assert!(peak > 0.0, "{name}: the phonemes still animate (neutral weights)");
        // Sprinkled into a voice.
        let mut v = voice(N);
        for x in v.iter_mut().step_by(97) {
            *x = bad;
        }
        run_signal(&v, &format!("{name} sprinkled"));
        // The analyzer marks the frames invalid and keeps its numbers finite.
        let mut a = Analyzer::new({
            let mut c = AnalyzerConfig::default();
            c.sample_rate = RATE;
            c
        })
        .expect("analyzer");
        let mut frames = 0;
        let mut invalid = 0;
        a.process(&vec![bad; 8000], |f| {
            frames += 1;
            invalid += usize::from(!f.valid);
            assert!(
                f.f0_hz.is_finite() && f.rms_db.is_finite() && f.confidence.is_finite(),
                "{f:?}"
            );
            assert!(!f.voiced, "{name}: a bad frame is unvoiced");
        });
        assert!(frames > 0 && invalid > 0, "{name}: {invalid} of {frames} invalid");
        let st = a.stats();
        assert!(
            format!("{st:?}").find("NaN").is_none(),
            "{name}: stats stay finite: {st:?}"
        );
    }
}

#[test]
fn denormals_clipping_dc_silence_and_noise() {
    let denormal = f32::from_bits(1); // the smallest subnormal
    let signals: Vec<(&str, Vec<f32>)> = vec![
        (
            "denormals",
            (0..N)
                .map(|i| if i % 2 == 0 { denormal } else { -denormal })
                .collect(),
        ),
        (
            "full-scale clipping",
            voice(N).iter().map(|x| (x * 100.0).clamp(-1.0, 1.0)).collect(),
        ),
        (
            "beyond full scale (±1e6)",
            voice(N).iter().map(|x| x * 1e7).collect(),
        ),
        (
            "f32::MAX square",
            (0..N)
                .map(|i| if (i / 40) % 2 == 0 { f32::MAX } else { -f32::MAX })
                .collect(),
        ),
        ("DC offset 0.5", voice(N).iter().map(|x| x + 0.5).collect()),
        ("DC only 1.0", vec![1.0; N]),
        ("silence", vec![0.0; N]),
        ("white noise", noise(N, 7)),
    ];
    for (name, samples) in &signals {
        let (peak, _) = run_signal(samples, name);
        assert!(peak > 0.0, "{name}: phonemes still animate");
    }
}

#[test]
fn one_sample_and_zero_sample_blocks() {
    let (mut s, mut audio) = session(&config());
    speech(&s.phoneme_input(), 1.0);
    let v = voice(RATE as usize);
    let mut out = vec![0.0; s.channel_count()];
    for (i, x) in v.iter().enumerate() {
        assert_eq!(audio.push_audio(&[]), 0, "an empty block drops nothing");
        assert_eq!(audio.push_audio(std::slice::from_ref(x)), 0);
        if i % 160 == 0 {
            s.sample(i as f64 / f64::from(RATE), &mut out).expect("sample");
            check(&out, "1-sample blocks");
        }
    }
    assert_eq!(audio.clock_frames(), RATE as u64);
    sample_all(&mut s, 1.0, "1-sample blocks");
    assert_eq!(
        s.analysed_frames(),
        RATE as u64,
        "empty blocks do not move the clock"
    );

    // Stereo: a trailing partial frame (one sample) is ignored, not half-counted.
    let (mut s, mut audio) = session(&{
        let mut c = config();
        c.channels = 2;
        c
    });
    for _ in 0..1000 {
        audio.push_audio(&[0.1]);
        audio.push_audio(&[]);
    }
    assert_eq!(audio.clock_frames(), 0);
    audio.push_audio(&[0.1, 0.2, 0.3]);
    assert_eq!(audio.clock_frames(), 1);
    s.sample(0.0, &mut out).expect("sample");
    check(&out, "stereo partial frame");
}

#[test]
fn a_block_longer_than_the_ring_drops_the_rest_counts_it_and_keeps_the_clock() {
    let cfg = {
        let mut c = config();
        c.ring_s = 0.05;
        c
    };
    let (mut s, mut audio) = session(&cfg);
    speech(&s.phoneme_input(), 10.0);
    let big = voice(10 * RATE as usize);
    let dropped = audio.push_audio(&big);
    assert!(dropped > 0 && dropped < big.len(), "{dropped}");
    assert_eq!(s.counters().dropped_frames, dropped as u64);
    assert_eq!(
        audio.clock_frames(),
        big.len() as u64,
        "dropped frames still count on the clock"
    );
    sample_all(&mut s, 10.0, "block longer than the ring");
    assert_eq!(
        s.analysed_frames(),
        big.len() as u64,
        "dropped frames filled: no clock drift"
    );
    // Recovers: the next block fits and nothing more is dropped.
    assert_eq!(audio.push_audio(&voice(256)), 0);
    assert_eq!(s.counters().dropped_frames, dropped as u64);
}

#[test]
fn impossible_sample_rates_are_refused_naming_sample_rate() {
    for rate in [0u32, 1, 7_999, 192_001, 1_000_000_000, u32::MAX] {
        let err = Session::new(&{
            let mut c = config();
            c.sample_rate = rate;
            c
        })
        .expect_err("refused");
        assert!(err.to_string().contains("sample_rate"), "{rate}: {err}");
        assert!(err.to_string().contains(&rate.to_string()), "{rate}: {err}");
        let e = Analyzer::new({
            let mut c = AnalyzerConfig::default();
            c.sample_rate = rate;
            c
        })
        .expect_err("refused");
        assert_eq!(e, ConfigError::SampleRate(rate));
        let json = format!("{{\"sample_rate\": {rate}}}");
        let err = Session::from_json(&json).expect_err("refused");
        assert!(err.to_string().contains("sample_rate"), "{err}");
    }
    // Beyond u32 in JSON: a parse error naming the value, not a wrap-around.
    let err = Session::from_json("{\"sample_rate\": 1e12}").expect_err("refused");
    assert!(err.to_string().starts_with("config:"), "{err}");
    let err = Session::from_json("{\"sample_rate\": -48000}").expect_err("refused");
    assert!(err.to_string().starts_with("config:"), "{err}");
    // The edges work.
    for rate in [8_000u32, 192_000] {
        let (mut s, mut audio) = session(&{
            let mut c = config();
            c.sample_rate = rate;
            c
        });
        speech(&s.phoneme_input(), 1.0);
        audio.push_audio(&noise(rate as usize, 3));
        sample_all(&mut s, 1.0, &format!("{rate} Hz"));
    }
}

#[test]
fn channel_counts_outside_1_to_64_are_refused_naming_channels() {
    for channels in [0u16, 65, 300, u16::MAX] {
        let err = Session::new(&{
            let mut c = config();
            c.channels = channels;
            c
        })
        .expect_err("refused");
        assert!(err.to_string().contains("channels"), "{channels}: {err}");
        assert!(
            err.to_string().contains(&channels.to_string()),
            "{channels}: {err}"
        );
    }
    let err = Session::from_json("{\"channels\": 300}").expect_err("refused");
    assert!(err.to_string().contains("channels"), "{err}");
    let err = Session::from_json("{\"channels\": 70000}").expect_err("refused");
    assert!(err.to_string().starts_with("config:"), "{err}");
    // 64 works, downmixed.
    let (mut s, mut audio) = session(&{
        let mut c = config();
        c.channels = 64;
        c
    });
    assert_eq!(audio.channels(), 64);
    speech(&s.phoneme_input(), 1.0);
    let mono = voice(RATE as usize);
    let inter: Vec<f32> = mono.iter().flat_map(|&x| std::iter::repeat_n(x, 64)).collect();
    assert_eq!(audio.push_audio(&inter), 0);
    sample_all(&mut s, 1.0, "64 channels");
    assert_eq!(s.analysed_frames(), RATE as u64);
}

#[test]
fn other_impossible_settings_are_refused_naming_the_key() {
    let cases = [
        ("{\"ring_s\": 0}", "ring_s"),
        ("{\"ring_s\": 1e9}", "ring_s"),
        ("{\"history_s\": -1}", "history_s"),
        ("{\"stats_window_s\": 0}", "stats_window_s"),
        ("{\"max_phonemes\": 0}", "max_phonemes"),
        ("{\"max_phonemes\": 18446744073709551615}", "max_phonemes"),
        ("{\"max_phonemes\": 15}", "max_phonemes"),
        ("{\"queue_capacity\": 64}", "queue_capacity"),
        ("{\"fmin_hz\": 1000, \"fmax_hz\": 100}", "F0 range"),
        ("{\"voice\": \"robot\"}", "voice"),
        ("{\"rig\": \"nope\"}", "rig"),
        ("{\"alphabet\": \"klingon\"}", "alphabet"),
        ("{\"unknown_symbols\": \"ignore\"}", "unknown_symbols"),
        ("{\"no_such_key\": 1}", "no_such_key"),
        ("[1, 2]", "object"),
        ("\"arkit\"", "object"),
        ("{", "config"),
    ];
    for (json, needle) in cases {
        let err = Session::from_json(json).expect_err(json);
        assert!(err.to_string().contains(needle), "{json}: {err}");
    }
}

#[test]
fn bad_phonemes_are_refused_with_the_reason_and_counted() {
    let (mut s, mut audio) = session(&config());
    let input = s.phoneme_input();
    // Unknown symbols: an error naming the symbol, counted.
    match input.push_phoneme("QQQ", 0.1, 0.2) {
        Err(PushError::Phoneme(e)) => assert_eq!(e.symbol(), "QQQ"),
        other => panic!("{other:?}"),
    }
    match input.push_phonemes(&[("a", 0.1, 0.2), ("☃", 0.2, 0.3)]) {
        Err(PushError::Phoneme(e)) => {
            assert_eq!(e.position(), 1);
            assert!(e.to_string().contains('☃'), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.counters().unknown_symbols, 2);
    // Empty strings and whitespace are pauses.
    input.push_phoneme("", 0.3, 0.4).expect("empty is a pause");
    input.push_phoneme("   ", 0.4, 0.5).expect("blank is a pause");
    input.push_phonemes::<&str>(&[]).expect("an empty batch");
    // Bad times.
    let bad = [
        (0.5, 0.5),   // zero duration
        (0.6, 0.5),   // end before start
        (-0.1, 0.5),  // negative start
        (-1.0, -0.5), // negative both
        (f64::NAN, 0.5),
        (0.5, f64::NAN),
        (f64::INFINITY, f64::INFINITY),
        (0.0, f64::INFINITY),
        (f64::NEG_INFINITY, 0.5),
        (3.15e7, 3.15e7 + 0.1),  // a year ahead
        (0.0, MAX_TIME_S * 2.0), // ends beyond the horizon
        (f64::MAX / 2.0, f64::MAX),
    ];
    let before = s.counters().rejected_phonemes;
    for (a, b) in bad {
        match input.push_phoneme("a", a, b) {
            Err(e @ PushError::InvalidTime { .. }) => {
                assert!(e.to_string().contains("invalid phoneme times"), "{e}")
            }
            other => panic!("{a}–{b}: {other:?}"),
        }
        assert!(
            matches!(
                input.push_phonemes(&[("a", 1.0, 1.1), ("a", a, b)]),
                Err(PushError::InvalidTime { .. })
            ),
            "batch {a}–{b}"
        );
        let e = input.clear_after(a);
        assert!(a.is_finite() == e.is_ok(), "clear_after({a}): {e:?}");
        if let Err(e) = e {
            // A barge-in time is one time, not a phoneme's span ("invalid phoneme times NaN–NaN").
            let msg = e.to_string();
            assert!(
                matches!(e, PushError::InvalidClearTime { .. })
                    && msg.contains("clear_after")
                    && !msg.contains("phoneme times"),
                "clear_after({a}): {msg}"
            );
        }
    }
    assert_eq!(s.counters().rejected_phonemes - before, 2 * bad.len() as u64);
    // Days ahead (but within MAX_TIME_S) is accepted and harmless.
    input.push_phoneme("a", 9.0e6, 9.0e6 + 0.1).expect("days ahead");
    audio.push_audio(&voice(RATE as usize));
    sample_all(&mut s, 1.0, "after bad phonemes");
    let mut out = vec![0.0; s.channel_count()];
    s.sample(9.0e6 + 0.075, &mut out).expect("far ahead");
    check(&out, "days ahead");
    // Bad sampling: errors, `out` untouched.
    out.fill(7.0);
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(s.sample(t, &mut out), Err(SampleError::InvalidTime));
    }
    assert!(out.iter().all(|&w| w == 7.0), "out untouched on error");
    let n = s.channel_count();
    assert_eq!(
        s.sample(0.5, &mut out[..n - 1]),
        Err(SampleError::BufferTooSmall {
            needed: n,
            given: n - 1
        })
    );
    // Extreme but finite times are answered.
    for t in [-1e300, -1.0, 0.0, 1e300, f64::MAX, f64::MIN] {
        s.sample(t, &mut out).expect("finite time");
        check(&out, &format!("t={t}"));
    }
}

#[test]
fn unknown_symbols_as_rest_are_counted_and_pause() {
    let (mut s, mut audio) = session(&{
        let mut c = config();
        c.unknown_symbols = lipsync::phoneme::UnknownPolicy::Rest;
        c
    });
    let input = s.phoneme_input();
    for (i, sym) in [
        "QQQ",
        "☃",
        "\u{0}",
        "\u{202e}",
        "a\tb",
        "🙂🙂",
        &"x".repeat(100_000),
    ]
    .iter()
    .enumerate()
    {
        let t = i as f64 * 0.1;
        input.push_phoneme(sym, t, t + 0.1).expect("rest");
    }
    assert_eq!(s.counters().unknown_symbols, 7);
    audio.push_audio(&voice(RATE as usize));
    let peak = sample_all(&mut s, 1.0, "unknown as rest");
    assert!(peak >= 0.0);
}

#[test]
fn overlapping_and_duplicate_phonemes_stay_bounded() {
    let (mut s, mut audio) = session(&config());
    let input = s.phoneme_input();
    for _ in 0..20 {
        input.push_phoneme("a", 0.2, 0.5).expect("duplicate");
    }
    // Every phoneme overlapping every other.
    for (i, sym) in ["p", "a", "i", "u", "f", "s", "m", "o", "e", "t"]
        .iter()
        .enumerate()
    {
        let t = 0.3 + i as f64 * 0.01;
        input.push_phoneme(sym, t, t + 0.6).expect("overlap");
        input.push_phoneme(sym, 0.0, 2.0).expect("spans all");
    }
    // Nested and touching.
    input.push_phoneme("m", 1.0, 1.5).expect("outer");
    input.push_phoneme("a", 1.1, 1.2).expect("inner");
    input.push_phoneme("a", 1.2, 1.2 + 1e-12).expect("tiny");
    audio.push_audio(&voice(2 * RATE as usize));
    let peak = sample_all(&mut s, 2.0, "overlaps");
    assert!(peak > 0.0);
}

/// The scheduled-phoneme count.
fn scheduled(s: &Session) -> usize {
    s.scheduled_phonemes()
}

#[test]
fn the_budget_refuses_beyond_max_phonemes_exactly_and_never_evicts_the_future() {
    let cfg = {
        let mut c = config();
        c.max_phonemes = 32;
        c
    };
    let (mut s, mut audio) = session(&cfg);
    let input = s.phoneme_input();
    for i in 0..32 {
        input.push_phoneme("a", i as f64, i as f64 + 0.5).expect("fits");
    }
    assert_eq!(input.push_phoneme("a", 100.0, 100.5), Err(PushError::QueueFull));
    // A batch that would not fit is refused whole.
    assert_eq!(
        input.push_phonemes(&[("a", 101.0, 101.5)]),
        Err(PushError::QueueFull)
    );
    assert_eq!(s.counters().rejected_phonemes, 2);
    s.update();
    assert_eq!(scheduled(&s), 32, "every queued phoneme is scheduled");
    assert_eq!(s.counters().evicted_phonemes, 0, "nothing queued is dropped");
    // Every one of them animates, the first as well as the last.
    let mut out = vec![0.0; s.channel_count()];
    s.sample(0.3, &mut out).expect("sample");
    let first = s.last_sources()[1..18].iter().sum::<f32>(); // visemes, Rest excluded
                                                             // The audio clock reaches 32 s ("now" runs at most CLOCK_LEAD_S ahead of it).
    let silence = vec![0.0f32; RATE as usize];
    for _ in 0..32 {
        audio.push_audio(&silence);
    }
    s.sample(31.3, &mut out).expect("sample");
    let last = s.last_sources()[1..18].iter().sum::<f32>();
    assert!(first > 0.1 && last > 0.1, "first {first}, last {last}");
    // Sampling at 31.3 s (with the audio there) puts phonemes wholly behind the history
    // (10 s) out of the budget, so the queue takes more again.
    input
        .push_phoneme("a", 200.0, 200.5)
        .expect("after the past was forgotten");
}

#[test]
fn a_million_phonemes_in_a_burst_keep_memory_bounded() {
    const BURST: usize = 1_000_000;
    let cfg = {
        let mut c = config();
        c.max_phonemes = 512;
        c
    };
    let (mut s, mut audio) = session(&cfg);
    let input = s.phoneme_input();
    let done = Arc::new(AtomicBool::new(false));
    let pusher = {
        let done = Arc::clone(&done);
        std::thread::spawn(move || {
            let (mut ok, mut full) = (0u64, 0u64);
            for i in 0..BURST {
                // 10 ms each: 10 000 s of speech, all ahead of the sampling.
                let t = 1.0 + i as f64 * 0.01;
                match input.push_phoneme(if i % 2 == 0 { "a" } else { "p" }, t, t + 0.01) {
                    Ok(()) => ok += 1,
                    Err(PushError::QueueFull) => full += 1,
                    Err(e) => panic!("{e}"),
                }
            }
            done.store(true, Ordering::Release);
            (ok, full)
        })
    };
    let mut out = vec![0.0; s.channel_count()];
    let block = voice(267);
    let mut max_seen = 0;
    let mut k = 0u64;
    while !done.load(Ordering::Acquire) {
        audio.push_audio(&block);
        let t = k as f64 / 60.0;
        s.sample(t, &mut out).expect("sample");
        check(&out, "burst");
        max_seen = max_seen.max(scheduled(&s));
        assert!(max_seen <= 512, "scheduled {max_seen} > max_phonemes");
        k += 1;
    }
    let (ok, full) = pusher.join().expect("pusher");
    s.update();
    max_seen = max_seen.max(scheduled(&s));
    let c = s.counters();
    eprintln!(
        "burst: {ok} queued, {full} refused (queue full), {} evicted, {} late, {max_seen} at most scheduled, {k} samples",
        c.evicted_phonemes, c.late_phonemes
    );
    assert_eq!(ok + full, BURST as u64);
    assert_eq!(c.rejected_phonemes, full, "every refusal counted");
    assert!(max_seen <= 512);
    assert!(ok >= 512, "the budget filled ({ok})");
    // Nothing queued is ever dropped: what got in is scheduled, or was forgotten once the
    // sampling time had left it behind the history.
    assert_eq!(c.evicted_phonemes, 0, "{c:?}");
    assert!(scheduled(&s) as u64 <= ok);
    for t in [0.0, 5.0, 9_000.0, 10_000.5] {
        s.sample(t, &mut out).expect("sample");
        check(&out, "after the burst");
    }
}

/// The weights over a line, sampled at 60 fps from 0.3 s before it to 0.3 s after it.
fn weights_over_line(
    sample: &mut dyn FnMut(f64, &mut [f32]),
    channels: usize,
    from: f64,
    to: f64,
) -> Vec<f32> {
    let mut out = vec![0.0; channels];
    let mut all = Vec::new();
    let mut k = 0;
    while from - 0.3 + k as f64 / 60.0 <= to + 0.3 {
        sample(from - 0.3 + k as f64 / 60.0, &mut out);
        all.extend_from_slice(&out);
        k += 1;
    }
    all
}

/// "ma pi" starting at `start`.
fn line_at(start: f64) -> Vec<(&'static str, f64, f64)> {
    ["m", "a", "p", "i"]
        .iter()
        .enumerate()
        .map(|(i, &p)| (p, start + i as f64 * 0.1, start + (i + 1) as f64 * 0.1))
        .collect()
}

#[test]
fn a_wrong_sampling_time_never_silences_later_phonemes() {
    // The audio is at 1 s. Each wrong time: far future, a day, a minute ahead, the frame time
    // in milliseconds, the largest float. The old rule (the largest time ever sampled is "now")
    // made every later phoneme late, and the mouth never moved again.
    for wrong in [1.0e300, 1.0e9, 86_400.0, 60.0, 1000.0, f64::MAX] {
        let run = |wrong: Option<f64>| {
            let (mut s, mut audio) = session(&config());
            audio.push_audio(&voice(RATE as usize));
            let mut out = vec![0.0; s.channel_count()];
            s.sample(0.5, &mut out).expect("sample");
            if let Some(t) = wrong {
                s.sample(t, &mut out).expect("a finite time is sampled");
                check(&out, "the wrong time");
            }
            let start = 1.0 + CLOCK_LEAD_S + s.latency().phoneme_lead_s + 0.01;
            let line = line_at(start);
            s.phoneme_input().push_phonemes(&line).expect("push");
            let channels = s.channel_count();
            let w = weights_over_line(
                &mut |t, out| {
                    s.sample(t, out).expect("sample");
                },
                channels,
                start,
                start + 0.4,
            );
            (w, s.counters().late_phonemes)
        };
        let (fresh, _) = run(None);
        let (after, late) = run(Some(wrong));
        assert_eq!(late, 0, "after sampling {wrong}: phonemes judged late");
        assert!(fresh.iter().any(|&w| w > 0.3), "the line animates");
        assert!(
            fresh.iter().zip(&after).all(|(a, b)| a.to_bits() == b.to_bits()),
            "after sampling {wrong} the line does not animate as in a fresh session"
        );
    }
}

#[test]
fn a_wrong_sampling_time_in_worker_mode_never_silences_later_phonemes() {
    let wait_covered = |sampler: &mut lipsync::stream::Sampler, t: f64| {
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        let mut out = vec![0.0; sampler.channel_count()];
        // Sampling moves the worker's window to `t`; wait until it has published it.
        while !sampler.covers(t) {
            sampler.sample(t, &mut out).expect("sample");
            assert!(
                std::time::Instant::now() < deadline,
                "the worker never covered {t}"
            );
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    };
    let run = |wrong: Option<f64>| {
        let (s, mut audio) = session(&config());
        audio.push_audio(&voice(RATE as usize));
        let input = s.phoneme_input();
        let lead = s.latency().phoneme_lead_s;
        let (_worker, mut sampler) = s
            .into_worker(std::time::Duration::from_millis(1))
            .expect("worker");
        let mut out = vec![0.0; sampler.channel_count()];
        sampler.sample(0.5, &mut out).expect("sample");
        if let Some(t) = wrong {
            sampler.sample(t, &mut out).expect("a finite time is sampled");
        }
        // Let the worker drain with that "now".
        std::thread::sleep(std::time::Duration::from_millis(20));
        let start = 1.0 + CLOCK_LEAD_S + lead + 0.01;
        let line = line_at(start);
        let before = sampler.counters().late_phonemes;
        input.push_phonemes(&line).expect("push");
        // Wait until the worker has scheduled the line (its window moved to the line).
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
        loop {
            wait_covered(&mut sampler, start + 0.2);
            sampler.sample(start + 0.15, &mut out).expect("sample");
            if sampler.last_sources()[1..18].iter().any(|&w| w > 0.3) {
                break;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "after sampling {wrong:?} the worker never animated the line"
            );
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        (sampler.counters().late_phonemes - before, *sampler.last_sources())
    };
    let (_, fresh) = run(None);
    for wrong in [1.0e300, 1.0e9, 60.0, 1000.0] {
        let (late, after) = run(Some(wrong));
        assert_eq!(late, 0, "after sampling {wrong}: phonemes judged late");
        assert_eq!(after, fresh, "after sampling {wrong}");
    }
}

#[test]
fn a_wrong_sampling_time_in_audio_only_mode_changes_nothing_later() {
    let cfg = {
        let mut c = config();
        c.mode = Mode::AudioOnly;
        c
    };
    let run = |wrong: Option<f64>| {
        let (mut s, mut audio) = session(&cfg);
        let mut out = vec![0.0; s.channel_count()];
        audio.push_audio(&voice(RATE as usize / 2));
        if let Some(t) = wrong {
            s.sample(t, &mut out).expect("a finite time is sampled");
        }
        audio.push_audio(&voice(RATE as usize));
        let mut all = Vec::new();
        for k in 0..90 {
            s.sample(k as f64 / 60.0, &mut out).expect("sample");
            all.extend_from_slice(&out);
        }
        all
    };
    let fresh = run(None);
    assert!(fresh.iter().any(|&w| w > 0.05), "the voice moves the mouth");
    for wrong in [1.0e300, 1.0e9, 60.0, -1.0e9] {
        let after = run(Some(wrong));
        assert!(
            fresh.iter().zip(&after).all(|(a, b)| a.to_bits() == b.to_bits()),
            "audio-only output after sampling {wrong} differs"
        );
    }
}

#[test]
fn one_update_analyses_a_bounded_amount_of_audio_however_large_the_ring() {
    // 192 kHz audio-only with a 30 s ring: one update used to analyse the whole ring (about
    // 0.3 s of work on the game thread). Now at most MAX_DRAIN_FRAMES (twice that with drops
    // filled in) per call; the backlog goes over the next calls, and nothing is lost.
    for mode in [Mode::AudioOnly, Mode::Phonemes] {
        let mut c = config();
        c.sample_rate = 192_000;
        c.ring_s = 30.0;
        c.mode = mode;
        let (mut s, mut audio) = session(&c);
        let block = vec![0.01f32; 192_000];
        for _ in 0..30 {
            audio.push_audio(&block);
        }
        assert_eq!(s.counters().dropped_frames, 0);
        let mut calls = 0u64;
        let mut last = 0u64;
        while s.analysed_frames() < 30 * 192_000 {
            s.update();
            calls += 1;
            let step = s.analysed_frames() - last;
            assert!(
                step <= MAX_DRAIN_FRAMES as u64,
                "{mode:?}: one update analysed {step} frames"
            );
            assert!(step > 0, "{mode:?}: every call makes progress");
            last = s.analysed_frames();
        }
        assert_eq!(
            calls,
            (30 * 192_000u64).div_ceil(MAX_DRAIN_FRAMES as u64),
            "{mode:?}"
        );
    }
}
