//! The real-time paths of a live session, each beside a baseline measured in the same run:
//!
//! - `push_audio` of a 256-frame stereo block (the audio callback's whole cost; target
//!   ≤ 0.5 µs), beside a bare `ringbuf` `push_slice` of the same 256 mono samples (the floor)
//!   and a `Mutex<Vec<f32>>` append (what a naive callback would do);
//! - `sample` on the 52-channel ARKit rig with a sentence scheduled (target ≤ 1 µs), beside
//!   `Rig::apply` alone (the mapping it must do anyway);
//! - the drain/analysis step for 16.7 ms of 48 kHz audio (one 60 fps frame's worth);
//! - the memory of a live session with the default configuration (fixed after creation;
//!   target ≤ 1 MiB), counted by a counting allocator, beside the 1 s audio ring alone.
//!
//! Run: `cargo bench --bench runtime`. Medians of 21 rounds; the machine is shared, so read
//! the ratios.

use std::alloc::System;
use std::hint::black_box;
use std::time::Instant;

use cap::Cap;
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::stream::{Session, SessionConfig};
use lipsync_testkit::synth::{accuracy_battery, render};
use ringbuf::traits::{Consumer, Producer, Split};

/// Counts live heap bytes, to measure a session's footprint.
#[global_allocator]
static ALLOCATOR: Cap<System> = Cap::new(System, usize::MAX);

fn live() -> isize {
    ALLOCATOR.allocated() as isize
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median nanoseconds per call of `f`, over 21 rounds of `iters` calls.
fn time_ns(iters: usize, mut f: impl FnMut()) -> f64 {
    let rounds: Vec<f64> = (0..21)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    median(rounds)
}

/// As [`time_ns`], with `reset` run untimed before each round.
fn time_rounds(iters: usize, mut reset: impl FnMut(), mut f: impl FnMut()) -> f64 {
    let rounds: Vec<f64> = (0..21)
        .map(|_| {
            reset();
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    median(rounds)
}

fn main() {
    let rate = 48_000;
    let config = {
        let mut c = SessionConfig::default();
        c.sample_rate = rate;
        c.channels = 2;
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        c
    };

    // Memory of a live session.
    let before = live();
    let (session, audio) = Session::new(&config).expect("session");
    let session_bytes = live() - before;
    drop((session, audio));
    let before = live();
    let ring = ringbuf::HeapRb::<f32>::new(rate as usize);
    let ring_bytes = live() - before;
    drop(ring);

    // push_audio: 256 stereo frames per call, drained between rounds by a consumer.
    let voice = render(&accuracy_battery(), rate, 1).samples;
    let block: Vec<f32> = voice[..256].iter().flat_map(|&x| [x, x]).collect();
    let (mut session, mut audio) = Session::new(&config).expect("session");
    // 150 blocks per round fit the 1 s ring; each round starts empty (drained untimed).
    let push_ns = time_rounds(
        150,
        || session.update(),
        || {
            assert_eq!(audio.push_audio(black_box(&block)), 0);
        },
    );
    let (mut prod, mut cons) = ringbuf::HeapRb::<f32>::new(rate as usize).split();
    let mono = &voice[..256];
    let mut sink = vec![0.0f32; rate as usize];
    let ring_ns = time_rounds(
        150,
        || {
            cons.pop_slice(&mut sink);
        },
        || {
            assert_eq!(prod.push_slice(black_box(mono)), 256);
        },
    );
    let locked = parking_lot::Mutex::new(Vec::<f32>::with_capacity(512 * 150));
    let mutex_ns = time_rounds(
        150,
        || locked.lock().clear(),
        || locked.lock().extend_from_slice(black_box(&block)),
    );

    // A sentence scheduled, audio analysed, then sample in a steady state.
    let input = session.phoneme_input();
    let sentence = [
        ("b", 0.10, 0.16),
        ("ɑ", 0.16, 0.30),
        ("b", 0.30, 0.36),
        ("b", 0.36, 0.40),
        ("ɹ", 0.40, 0.46),
        ("ɔː", 0.46, 0.60),
        ("t", 0.60, 0.66),
        ("f", 0.66, 0.74),
        ("aɪ", 0.74, 0.92),
        ("v", 0.92, 1.00),
    ];
    input.push_phonemes(&sentence).expect("push");
    let stereo: Vec<f32> = voice[..rate as usize].iter().flat_map(|&x| [x, x]).collect();
    for b in stereo.chunks(512) {
        audio.push_audio(b);
        session.update();
    }
    let mut out = vec![0.0f32; session.channel_count()];
    let mut t = 0.0;
    let sample_ns = time_ns(2000, || {
        t += 1.0 / 60_000.0;
        black_box(
            session
                .sample(black_box(0.3 + t % 0.6), &mut out)
                .expect("sample"),
        );
    });
    let rig = Rig::preset("arkit").expect("rig");
    let sources = [0.3f32; SOURCE_COUNT];
    let apply_ns = time_ns(2000, || {
        black_box(rig.apply(black_box(&sources), &mut out));
    });

    // One 60 fps frame of audio (800 stereo frames at 48 kHz) drained and analysed.
    let frame: Vec<f32> = voice[..800].iter().flat_map(|&x| [x, x]).collect();
    let drain_ns = time_ns(50, || {
        audio.push_audio(&frame);
        session.update();
    }) - push_ns * (800.0 / 256.0);

    println!("| path | median | baseline | ratio | target |");
    println!("|---|---|---|---|---|");
    println!(
        "| push_audio, 256 stereo frames | {:.0} ns | ringbuf push_slice of 256 mono: {:.0} ns; Mutex<Vec> append: {:.0} ns | {:.2}× / {:.2}× | ≤ 500 ns: {} |",
        push_ns,
        ring_ns,
        mutex_ns,
        push_ns / ring_ns,
        push_ns / mutex_ns,
        if push_ns <= 500.0 { "met" } else { "missed" }
    );
    println!(
        "| sample, ARKit 52 channels | {:.0} ns | Rig::apply alone: {:.0} ns | {:.2}× | ≤ 1000 ns: {} |",
        sample_ns,
        apply_ns,
        sample_ns / apply_ns,
        if sample_ns <= 1000.0 { "met" } else { "missed" }
    );
    println!(
        "| drain + analysis of 16.7 ms at 48 kHz | {:.1} µs | — | {:.2} % of the frame | — |",
        drain_ns / 1000.0,
        drain_ns / 16_667_000.0 * 100.0
    );
    println!(
        "| live session memory (default config, 48 kHz) | {:.0} KiB | the 1 s ring alone: {:.0} KiB | {:.2}× | ≤ 1024 KiB: {} |",
        session_bytes as f64 / 1024.0,
        ring_bytes as f64 / 1024.0,
        session_bytes as f64 / ring_bytes as f64,
        if session_bytes <= 1024 * 1024 { "met" } else { "missed" }
    );
}
