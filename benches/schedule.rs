//! The scheduler's cost for any arrival order and any overlap: the first `sample` after
//! 100 000 phonemes were pushed one by one (as through `lipsync_session_push_phoneme`), for
//!
//! - **in order**: back-to-back 80 ms phonemes, pushed first to last (the baseline);
//! - **reverse**: the same phonemes pushed last to first;
//! - **shuffled**: the same phonemes in a seeded random order;
//! - **same span**: every phoneme on one 80 ms span;
//! - **nested**: phoneme *i* spans `[1 + i·1 µs, 1000 s)`, pushed last to first (every one
//!   overlaps every other).
//!
//! and the offline bake of 2 s of audio with 100 000 phonemes on one span (the CLI's path),
//! beside the same bake with the phonemes back to back. Target: every ratio ≤ 3×.
//!
//! Run: `cargo bench --bench schedule` (`-- --phonemes N` to change the count). Medians of
//! 7 rounds; each round builds a fresh session (untimed).

use std::hint::black_box;
use std::time::{Duration, Instant};

use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{Label, PhonemeTrack, TimedLabel};
use lipsync::phoneme::Alphabet;
use lipsync::rig::Rig;
use lipsync::stream::{Session, SessionConfig};

const SYMBOLS: [&str; 6] = ["m", "ɑ", "t", "i", "f", "u"];

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn config() -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = 48_000;
    c.alphabet = Some(Alphabet::Ipa);
    c.max_phonemes = 1_000_000;
    c
}

/// The first `sample` after every item of `items` was pushed one by one.
fn first_sample(items: &[(&str, f64, f64)]) -> Duration {
    let rounds = (0..7)
        .map(|_| {
            let (mut session, _audio) = Session::new(&config()).expect("session");
            let input = session.phoneme_input();
            for &(s, a, b) in items {
                input.push_phoneme(s, a, b).expect("push");
            }
            let mut out = vec![0.0f32; session.channel_count()];
            let t = Instant::now();
            session.sample(black_box(0.5), &mut out).expect("sample");
            let elapsed = t.elapsed();
            black_box(&out);
            elapsed
        })
        .collect();
    median(rounds)
}

fn track(spans: &[(f64, f64)]) -> PhonemeTrack {
    PhonemeTrack::from_items(
        spans
            .iter()
            .enumerate()
            .map(|(i, &(start_s, end_s))| TimedLabel {
                start_s,
                end_s,
                label: Label::Phoneme {
                    symbol: SYMBOLS[i % SYMBOLS.len()].to_string(),
                    stress: None,
                },
            })
            .collect(),
    )
}

fn bake_time(spans: &[(f64, f64)]) -> Duration {
    let rate = 16_000;
    let samples: Vec<f32> = (0..2 * rate).map(|i| 0.3 * (i as f32 * 0.05).sin()).collect();
    let track = track(spans);
    let rig = Rig::preset("arkit").expect("rig");
    let mut options = BakeOptions::default();
    options.alphabet = Some(Alphabet::Ipa);
    let rounds = (0..3)
        .map(|_| {
            let t = Instant::now();
            let baked = bake(&samples, rate as u32, &track, &rig, &options).expect("bake");
            let elapsed = t.elapsed();
            black_box(&baked);
            elapsed
        })
        .collect();
    median(rounds)
}

/// A seeded shuffle (xorshift), so every run measures the same order.
fn shuffled<T: Copy>(v: &[T]) -> Vec<T> {
    let mut out = v.to_vec();
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in (1..out.len()).rev() {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        out.swap(i, (x % (i as u64 + 1)) as usize);
    }
    out
}

fn main() {
    let mut n = 100_000usize;
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--phonemes") {
        n = args.get(i + 1).and_then(|v| v.parse().ok()).unwrap_or(n);
    }
    let sym = |i: usize| SYMBOLS[i % SYMBOLS.len()];
    let in_order: Vec<(&str, f64, f64)> = (0..n)
        .map(|i| (sym(i), 1.0 + i as f64 * 0.08, 1.0 + (i + 1) as f64 * 0.08))
        .collect();
    let reverse: Vec<_> = in_order.iter().rev().copied().collect();
    let random = shuffled(&in_order);
    let same: Vec<_> = (0..n).map(|i| (sym(i), 1.0, 1.08)).collect();
    let nested: Vec<_> = (0..n)
        .rev()
        .map(|i| (sym(i), 1.0 + i as f64 * 1e-6, 1000.0))
        .collect();

    let base = first_sample(&in_order);
    println!("First `sample` after {n} phonemes pushed one by one (median of 7):\n");
    println!("| arrival | first sample | ratio to in order |");
    println!("|---|---|---|");
    for (name, items) in [
        ("in order", &in_order),
        ("reverse", &reverse),
        ("shuffled", &random),
        ("same span", &same),
        ("nested, reverse", &nested),
    ] {
        let d = if name == "in order" {
            base
        } else {
            first_sample(items)
        };
        println!(
            "| {name} | {:.2} ms | {:.2}× |",
            d.as_secs_f64() * 1e3,
            d.as_secs_f64() / base.as_secs_f64()
        );
    }

    let seq: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let a = i as f64 * 2.0 / n as f64;
            (a, a + 2.0 / n as f64)
        })
        .collect();
    let one_span: Vec<(f64, f64)> = (0..n).map(|_| (0.5, 1.5)).collect();
    let seq_bake = bake_time(&seq);
    let span_bake = bake_time(&one_span);
    println!("\nBake of 2 s of audio with {n} phonemes (median of 3):\n");
    println!("| phonemes | bake | ratio |");
    println!("|---|---|---|");
    println!(
        "| back to back | {:.0} ms | 1.00× |",
        seq_bake.as_secs_f64() * 1e3
    );
    println!(
        "| all on one span | {:.0} ms | {:.2}× |",
        span_bake.as_secs_f64() * 1e3,
        span_bake.as_secs_f64() / seq_bake.as_secs_f64()
    );
}
