//! Property tests (`proptest`): the parsers never panic on random or mutated input; the
//! scheduler on random phoneme streams, block sizes and sampling times always gives finite
//! weights in [0, 1]; and the same phonemes in any arrival order give the same output once
//! all have arrived. Case counts are modest: the file runs in well under a minute in release.
//!
//! `cargo test --release --test properties` (`PROPTEST_CASES=N` to run more).

use std::path::Path;

use lipsync::formats::{parse_phoneme_bytes, ParseOptions, PhonemeFormat};
use lipsync::phoneme::{parse_symbol, Alphabet, PhonemeParser};
use lipsync::rig::Rig;
use lipsync::stream::{Session, SessionConfig};
use proptest::prelude::*;

const FORMATS: [PhonemeFormat; 5] = [
    PhonemeFormat::Auto,
    PhonemeFormat::TextGrid,
    PhonemeFormat::PocketSphinx,
    PhonemeFormat::Polly,
    PhonemeFormat::Tsv,
];

fn fixtures() -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats");
    let mut out: Vec<Vec<u8>> = [
        "mfa_long.TextGrid",
        "mfa_short.TextGrid",
        "maus_speakers.TextGrid",
        "hello_world.pocketsphinx.TextGrid",
        "hello_world.pocketsphinx.json",
        "hello.polly.marks",
        "kids.tsv",
        "kids.csv",
    ]
    .iter()
    .map(|n| std::fs::read(dir.join(n)).expect("fixture"))
    .collect();
    out.push(br#"{"name":"x","channels":["a","b"],"map":{"AAA":[["a",0.5]],"jaw":[["b",1]]}}"#.to_vec());
    out.push(br#"{"sample_rate":16000,"channels":2,"rig":"vrm","voice":"male","max_phonemes":64}"#.to_vec());
    out
}

fn parse_all_ways(bytes: &[u8]) {
    for f in FORMATS {
        if let Ok(t) = parse_phoneme_bytes(bytes, f, &ParseOptions::default()) {
            for i in &t.items {
                assert!(i.end_s >= i.start_s, "{f:?}: {i:?}");
            }
        }
    }
    let text = String::from_utf8_lossy(bytes);
    let _ = Rig::from_json(&text);
    if let Ok(c) = SessionConfig::from_json(&text) {
        // Keep it cheap: only build sessions whose ring and history are small.
        if c.ring_s <= 2.0 && c.history_s <= 20.0 && c.max_phonemes <= 4096 {
            let _ = Session::new(&c);
        }
    }
}

/// One mutation of `base`: flip, insert, delete, duplicate a span, or splice in a token.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Insert(usize, u8),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Token(usize, usize),
}

const TOKENS: [&str; 14] = [
    "\"",
    "\n",
    "\t",
    "{",
    "}",
    "[",
    "]",
    ",",
    "-1e309",
    "NaN",
    "1e308",
    "size = 99999999",
    "xmin = ",
    "\u{FEFF}",
];

fn apply(base: &[u8], muts: &[Mutation]) -> Vec<u8> {
    let mut v = base.to_vec();
    for m in muts {
        let n = v.len().max(1);
        match *m {
            Mutation::Flip(i, b) => {
                if let Some(x) = v.get_mut(i % n) {
                    *x ^= b;
                }
            }
            Mutation::Insert(i, b) => v.insert((i % n).min(v.len()), b),
            Mutation::Delete(i, len) => {
                let a = (i % n).min(v.len());
                let b = (a + len % 64).min(v.len());
                v.drain(a..b);
            }
            Mutation::Duplicate(i, len) => {
                let a = (i % n).min(v.len());
                let b = (a + len % 256).min(v.len());
                let span = v[a..b].to_vec();
                v.splice(b..b, span);
            }
            Mutation::Token(i, t) => {
                let at = (i % n).min(v.len());
                v.splice(at..at, TOKENS[t % TOKENS.len()].bytes());
            }
        }
    }
    v
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1u8..).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, l)| Mutation::Delete(i, l)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, l)| Mutation::Duplicate(i, l)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, t)| Mutation::Token(i, t)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn parsers_never_panic_on_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        parse_all_ways(&bytes);
    }

    #[test]
    fn parsers_never_panic_on_random_text(text in "\\PC{0,400}") {
        parse_all_ways(text.as_bytes());
        let prefixed = format!("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n{text}");
        parse_all_ways(prefixed.as_bytes());
    }

    #[test]
    fn parsers_never_panic_on_mutated_fixtures(
        which in 0usize..10,
        muts in proptest::collection::vec(mutation(), 1..8),
    ) {
        let base = &fixtures()[which];
        parse_all_ways(&apply(base, &muts));
    }

    #[test]
    fn symbol_parsers_never_panic(symbols in proptest::collection::vec("\\PC{0,6}", 0..20)) {
        for s in &symbols {
            for a in Alphabet::ALL {
                let _ = parse_symbol(s, a);
            }
        }
        let mut p = PhonemeParser::new();
        let _ = p.parse_all(&symbols);
        let _ = Alphabet::detect_scored(&symbols);
    }
}

const RATE: u32 = 16_000;
const SYMBOLS: [&str; 16] = [
    "p", "b", "m", "f", "v", "a", "i", "u", "o", "e", "s", "ʃ", "t", "k", "l", "",
];

fn test_config(max_phonemes: usize) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = RATE;
    c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
    c.ring_s = 4.0;
    c.max_phonemes = max_phonemes;
    c
}

/// Deterministic voiced-ish audio with loudness and pitch changes.
fn audio(seconds: f64, seed: u32) -> Vec<f32> {
    let n = (seconds * f64::from(RATE)) as usize;
    let mut x = seed | 1;
    (0..n)
        .map(|i| {
            let t = i as f32 / RATE as f32;
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let f0 = 110.0 + 60.0 * (t * 0.7).sin();
            let env = 0.05 + 0.2 * (t * 3.0).sin().abs();
            env * (2.0 * std::f32::consts::PI * f0 * t).sin() + 0.01 * (x as f32 / u32::MAX as f32 - 0.5)
        })
        .collect()
}

type Phon = (usize, f64, f64);

fn phoneme_stream() -> impl Strategy<Value = Vec<Phon>> {
    proptest::collection::vec((0usize..SYMBOLS.len(), 0.0f64..3.0, 0.005f64..0.4), 0..60)
        .prop_map(|v| v.into_iter().map(|(s, start, d)| (s, start, start + d)).collect())
}

fn check(out: &[f32]) -> Result<(), TestCaseError> {
    for &w in out {
        prop_assert!(w.is_finite() && (0.0..=1.0).contains(&w), "weight {}", w);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn weights_are_finite_and_in_0_1(
        phonemes in phoneme_stream(),
        blocks in proptest::collection::vec(1usize..3000, 1..40),
        times in proptest::collection::vec(-1.0f64..4.0, 1..80),
        interleave in any::<u64>(),
        max_phonemes in 16usize..64,
    ) {
        let (mut s, mut input) = Session::new(&test_config(max_phonemes)).expect("session");
        let ph = s.phoneme_input();
        let samples = audio(3.5, interleave as u32);
        let mut out = vec![0.0; s.channel_count()];
        let mut pos = 0;
        let mut next_ph = 0;
        let mut step = 0u64;
        // Audio blocks, phoneme pushes and samples interleaved as the random seed says.
        for (bi, &b) in blocks.iter().cycle().take(200).enumerate() {
            if pos < samples.len() {
                let end = (pos + b).min(samples.len());
                input.push_audio(&samples[pos..end]);
                pos = end;
            }
            step = step.wrapping_mul(6364136223846793005).wrapping_add(interleave | 1);
            let burst = (step >> 60) as usize;
            for _ in 0..burst {
                if let Some(&(sym, a, e)) = phonemes.get(next_ph) {
                    let _ = ph.push_phoneme(SYMBOLS[sym], a, e);
                    next_ph += 1;
                }
            }
            if step >> 62 == 0 {
                let _ = ph.clear_after(times[bi % times.len()].abs());
            }
            let t = times[bi % times.len()];
            s.sample(t, &mut out).expect("sample");
            check(&out)?;
            for &src in s.last_sources() {
                prop_assert!(src.is_finite() && (0.0..=1.0).contains(&src));
            }
        }
        for &t in &times {
            s.sample(t, &mut out).expect("sample");
            check(&out)?;
        }
    }

    #[test]
    fn arrival_order_does_not_change_the_output(
        phonemes in phoneme_stream(),
        order_a in any::<u64>(),
        order_b in any::<u64>(),
        chunk_a in 1usize..20,
        chunk_b in 1usize..20,
        block in 64usize..2048,
    ) {
        let samples = audio(3.5, 11);
        let run = |order: u64, chunk: usize| -> Vec<f32> {
            let (mut s, mut input) = Session::new(&test_config(512)).expect("session");
            let ph = s.phoneme_input();
            // A seeded Fisher–Yates shuffle of the arrival order.
            let mut idx: Vec<usize> = (0..phonemes.len()).collect();
            let mut x = order | 1;
            for i in (1..idx.len()).rev() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                idx.swap(i, (x % (i as u64 + 1)) as usize);
            }
            // Phonemes in chunks, interleaved with audio blocks and drains (no sampling, so
            // none is late: every one arrives before any time is sampled).
            let mut pos = 0;
            for c in idx.chunks(chunk) {
                let items: Vec<(&str, f64, f64)> =
                    c.iter().map(|&i| (SYMBOLS[phonemes[i].0], phonemes[i].1, phonemes[i].2)).collect();
                ph.push_phonemes(&items).expect("push");
                let end = (pos + block).min(samples.len());
                input.push_audio(&samples[pos..end]);
                pos = end;
                s.update();
            }
            while pos < samples.len() {
                let end = (pos + block).min(samples.len());
                input.push_audio(&samples[pos..end]);
                pos = end;
                s.update();
            }
            let mut all = Vec::new();
            let mut out = vec![0.0; s.channel_count()];
            for k in 0..=(3.5 * 60.0) as usize {
                s.sample(k as f64 / 60.0, &mut out).expect("sample");
                all.extend_from_slice(&out);
            }
            all
        };
        let a = run(order_a, chunk_a);
        let b = run(order_b, chunk_b);
        prop_assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            prop_assert!(x.to_bits() == y.to_bits(), "frame {} channel {}: {} vs {}", i / 52, i % 52, x, y);
        }
    }
}

/// Any finite sampling time: huge, negative, tiny, or a frame time in milliseconds.
fn any_finite_time() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |t| t.is_finite()),
        -1.0e3f64..1.0e3,
        0.0f64..1.0e12,
        (0u32..100_000).prop_map(f64::from), // milliseconds passed as seconds
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(lipsync::stream::MAX_TIME_S),
    ]
}

/// The weights of `s` at the middle and edges of every phoneme of `line`, and a grid around.
fn weights_over(s: &mut Session, line: &[(&str, f64, f64)]) -> Vec<f32> {
    let (first, last) = (line[0].1, line[line.len() - 1].2);
    let mut out = vec![0.0; s.channel_count()];
    let mut all = Vec::new();
    let mut t = first - 0.3;
    while t <= last + 0.3 {
        s.sample(t, &mut out).expect("sample");
        all.extend_from_slice(&out);
        t += 1.0 / 60.0;
    }
    all
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    /// Item 1 of issue 14: after any sequence of `sample` calls with arbitrary finite times
    /// (and audio between them), phonemes pushed ahead of the audio clock animate exactly as
    /// in a fresh session that got the same audio. Without the clock rule ("now" at most
    /// `CLOCK_LEAD_S` ahead of the audio clock) one time of 1e9 makes them all late.
    #[test]
    fn no_sampling_time_poisons_the_clock(
        audio_s in 0.0f64..2.0,
        times in proptest::collection::vec(any_finite_time(), 1..24),
        split in 0usize..24,
        seed in any::<u32>(),
    ) {
        let samples = audio(audio_s, seed);
        let half = samples.len() * split.min(times.len()) / times.len();
        let (mut fresh, mut fresh_audio) = Session::new(&test_config(512)).expect("session");
        let (mut s, mut s_audio) = Session::new(&test_config(512)).expect("session");
        let mut out = vec![0.0; s.channel_count()];
        // The poisoned session: wrong times before, between and after its audio.
        for (i, &t) in times.iter().enumerate() {
            if i == split.min(times.len()) {
                s_audio.push_audio(&samples[..half]);
            }
            s.sample(t, &mut out).expect("any finite time is sampled");
            check(&out)?;
        }
        if split >= times.len() {
            s_audio.push_audio(&samples[..half]);
        }
        s_audio.push_audio(&samples[half..]);
        fresh_audio.push_audio(&samples);
        s.update();
        fresh.update();
        // A line starting beyond the clock plus the lead (the longest onset and half the
        // rate window) plus the clock rule's margin.
        let clock = samples.len() as f64 / f64::from(RATE);
        let start = clock + lipsync::stream::CLOCK_LEAD_S + fresh.latency().phoneme_lead_s + 0.01;
        let line: Vec<(&str, f64, f64)> = ["m", "a", "p", "i", "f", "u", "s", "o"]
            .iter()
            .enumerate()
            .map(|(i, &p)| (p, start + i as f64 * 0.09, start + (i + 1) as f64 * 0.09))
            .collect();
        s.phoneme_input().push_phonemes(&line).expect("push");
        fresh.phoneme_input().push_phonemes(&line).expect("push");
        let a = weights_over(&mut s, &line);
        let b = weights_over(&mut fresh, &line);
        prop_assert_eq!(s.counters().late_phonemes, 0, "{:?}", s.counters());
        prop_assert_eq!(s.scheduled_phonemes(), line.len());
        prop_assert!(a.iter().any(|&w| w > 0.3), "the line animates");
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            prop_assert!(x.to_bits() == y.to_bits(), "frame {} channel {}: {} vs fresh {}", i / 52, i % 52, x, y);
        }
    }
}
