//! The rig presets hold their published conventions (`shared/reference/rigs.md`) as invariants:
//!
//! - ARKit: `mouthClose <= jawOpen` at every frame for any input (Apple defines `mouthClose`
//!   relative to the jaw; above `jawOpen` the lips pass through each other on conforming rigs),
//!   for any source weights, random phoneme streams through a live session, and every bundled
//!   clip; and at every p/b/m the lips still read as closed: pressed, with `mouthClose`
//!   cancelling the jaw it comes with.
//! - Oculus / Ready Player Me (PP, FF), Rhubarb (A for P/B/M, G for F/V), Preston Blair (MBP,
//!   FV): the closure and labiodental shape dominates at every p/b/m and f/v midpoint of every
//!   bundled clip (closures at 0.85 or more); VRM (vowels only): the mouth is nearly shut at
//!   every p/b/m.
//!
//! `cargo test --release --test rig_conventions` (`PROPTEST_CASES=N` to run more).

use std::path::PathBuf;

use lipsync::bake::{bake, BakeOptions, Baked};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat};
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::stream::{Session, SessionConfig};
use proptest::prelude::*;

fn arkit_pair(rig: &Rig) -> (usize, usize) {
    (
        rig.channel_index("mouthClose").expect("mouthClose"),
        rig.channel_index("jawOpen").expect("jawOpen"),
    )
}

/// Every bundled clip with its phoneme timings, baked once with the paper rig: its per-frame
/// source weights are what every preset is applied to.
fn clips() -> Vec<(String, Baked)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("speech dir")
        .filter_map(|e| {
            let p = e.expect("entry").path();
            let stem = p.file_stem()?.to_str()?.to_owned();
            (p.extension()? == "wav" && dir.join(format!("{stem}.tsv")).is_file()).then_some(stem)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 10, "bundled clips: {names:?}");
    let mut options = BakeOptions::default();
    options.fps = 200.0;
    names
        .into_iter()
        .map(|name| {
            let wav = read_wav(dir.join(format!("{name}.wav"))).expect("wav");
            let track = parse_phoneme_file(
                dir.join(format!("{name}.tsv")),
                PhonemeFormat::Tsv,
                &ParseOptions::default(),
            )
            .expect("tsv");
            let rig = Rig::preset("paper").expect("paper");
            let baked = bake(&wav.to_mono(), wav.sample_rate, &track, &rig, &options).expect("bake");
            (name, baked)
        })
        .collect()
}

fn is_label(label: &str, set: &[&str]) -> bool {
    let bare = label
        .trim_end_matches(|c: char| c.is_ascii_digit())
        .to_lowercase();
    set.contains(&bare.as_str())
}

/// (clip, label, source weights at its midpoint) for each phoneme of at least 40 ms in `set`.
fn midpoints<'a>(clips: &'a [(String, Baked)], set: &[&str]) -> Vec<(&'a str, &'a str, [f32; SOURCE_COUNT])> {
    let mut out = Vec::new();
    for (name, b) in clips {
        for (unit, label) in b.units.iter().zip(&b.labels) {
            if unit.end_s - unit.start_s < 0.04 || !is_label(label, set) {
                continue;
            }
            let t = (unit.start_s + unit.end_s) / 2.0;
            let i = ((t * b.fps).round() as usize).min(b.sources.len() - 1);
            out.push((name.as_str(), label.as_str(), b.sources[i]));
        }
    }
    out
}

const BILABIALS: &[&str] = &["p", "b", "m"];
const LABIODENTALS: &[&str] = &["f", "v"];

#[test]
fn arkit_mouth_close_never_exceeds_jaw_open_on_any_bundled_clip() {
    let rig = Rig::preset("arkit").expect("arkit");
    let (close, jaw) = arkit_pair(&rig);
    let mut frames = 0;
    let mut out = vec![0.0; rig.channel_count()];
    for (name, b) in &clips() {
        for (i, s) in b.sources.iter().enumerate() {
            rig.apply(s, &mut out);
            assert!(
                out[close] <= out[jaw],
                "{name} frame {i}: mouthClose {} > jawOpen {}",
                out[close],
                out[jaw]
            );
            frames += 1;
        }
    }
    assert!(frames > 5000, "frames checked: {frames}");
}

#[test]
fn arkit_closures_still_read_as_closed() {
    let rig = Rig::preset("arkit").expect("arkit");
    let (close, jaw) = arkit_pair(&rig);
    let press = rig.channel_index("mouthPressLeft").expect("press");
    let clips = clips();
    let points = midpoints(&clips, BILABIALS);
    assert!(points.len() >= 20, "bilabials: {}", points.len());
    for (name, label, s) in points {
        let w = rig.apply_to_vec(&s);
        // The lip gap: the jaw's opening that mouthClose does not cancel.
        let gap = w[jaw] - w[close];
        assert!(
            gap <= 0.1,
            "{name} {label}: lips apart by {gap} (jaw {}, close {})",
            w[jaw],
            w[close]
        );
        assert!(
            w[close] >= 0.12,
            "{name} {label}: mouthClose {} does not seal the jaw it comes with",
            w[close]
        );
        assert!(w[press] >= 0.5, "{name} {label}: lips not pressed ({})", w[press]);
        for open in ["mouthFunnel", "mouthLowerDownLeft", "mouthUpperUpLeft"] {
            let v = w[rig.channel_index(open).expect(open)];
            assert!(
                v <= 0.1,
                "{name} {label}: {open} {v} at a closure (sources {s:?}, weights {w:?})"
            );
        }
    }
}

/// The closure and labiodental shapes dominate at every p/b/m and f/v midpoint.
#[test]
fn viseme_presets_show_their_closure_and_labiodental_shapes() {
    let clips = clips();
    let bilabials = midpoints(&clips, BILABIALS);
    let labiodentals = midpoints(&clips, LABIODENTALS);
    assert!(labiodentals.len() >= 5, "labiodentals: {}", labiodentals.len());
    for (preset, closed, teeth) in [
        ("oculus", "PP", "FF"),
        ("rpm", "viseme_PP", "viseme_FF"),
        ("rhubarb", "A", "G"),
        ("preston-blair", "MBP", "FV"),
    ] {
        let rig = Rig::preset(preset).expect(preset);
        for (points, want) in [(&bilabials, closed), (&labiodentals, teeth)] {
            for (name, label, s) in points.iter() {
                let w = rig.apply_to_vec(s);
                let best = (0..w.len())
                    .max_by(|&a, &b| w[a].total_cmp(&w[b]))
                    .expect("channels");
                assert_eq!(
                    rig.channel_name(best),
                    Some(want),
                    "{preset}: {name} {label}: {:?} dominates, not {want} (weights {w:?})",
                    rig.channel_name(best)
                );
                // Closures are held shut (the model's rule); labiodentals only dominate, and
                // fast speech scales them down.
                let wi = rig.channel_index(want).expect(want);
                let floor = if want == closed { 0.85 } else { 0.3 };
                assert!(w[wi] >= floor, "{preset}: {name} {label}: {want} only {}", w[wi]);
            }
        }
    }
    // VRM has vowels only: at a closure all of them are nearly shut.
    let vrm = Rig::preset("vrm").expect("vrm");
    for (name, label, s) in &bilabials {
        let w = vrm.apply_to_vec(s);
        let open: f32 = w.iter().sum();
        assert!(
            open <= 0.15,
            "vrm: {name} {label}: vowels sum to {open} at a closure ({w:?})"
        );
    }
}

const RATE: u32 = 16_000;
const SYMBOLS: [&str; 15] = [
    "p", "b", "m", "f", "v", "a", "i", "u", "o", "e", "s", "ʃ", "t", "k", "l",
];

fn voiced(seconds: f64, seed: u32) -> Vec<f32> {
    let mut x = seed | 1;
    (0..(seconds * f64::from(RATE)) as usize)
        .map(|i| {
            let t = i as f32 / RATE as f32;
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let f0 = 120.0 + 50.0 * (t * 0.9).sin();
            let env = 0.05 + 0.3 * (t * 2.3).sin().abs();
            env * ((std::f32::consts::TAU * f0 * t).sin() + 0.1 * ((x >> 8) as f32 / 16_777_216.0 - 0.5))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Any source weights at all (out of range and NaN included): the rig's output keeps it.
    #[test]
    fn arkit_mouth_close_never_exceeds_jaw_open_for_any_sources(
        sources in proptest::array::uniform20(prop_oneof![
            8 => 0.0f32..=1.0,
            1 => -2.0f32..3.0,
            1 => Just(f32::NAN),
        ])
    ) {
        let rig = Rig::preset("arkit").expect("arkit");
        let (close, jaw) = arkit_pair(&rig);
        let mut s = [0.0f32; SOURCE_COUNT];
        s.copy_from_slice(&sources[..SOURCE_COUNT]);
        let w = rig.apply_to_vec(&s);
        prop_assert!(w[close] <= w[jaw], "mouthClose {} > jawOpen {}", w[close], w[jaw]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random phoneme tracks through a live ARKit session, sampled at 120 Hz over their span.
    #[test]
    fn arkit_mouth_close_never_exceeds_jaw_open_for_random_tracks(
        track in proptest::collection::vec((0usize..SYMBOLS.len(), 0.0f64..2.5, 0.02f64..0.3), 1..50),
        seed in any::<u32>(),
    ) {
        let mut config = SessionConfig::default();
        config.sample_rate = RATE;
        config.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        config.ring_s = 4.0;
        config.rig = Rig::preset("arkit").expect("arkit");
        let (mut session, mut input) = Session::new(&config).expect("session");
        let (close, jaw) = arkit_pair(&config.rig);
        let ph = session.phoneme_input();
        for &(sym, start, d) in &track {
            let _ = ph.push_phoneme(SYMBOLS[sym], start, start + d);
        }
        input.push_audio(&voiced(3.0, seed));
        session.flush_audio();
        let mut out = vec![0.0; session.channel_count()];
        for k in 0..360 {
            session.sample(f64::from(k) / 120.0, &mut out).expect("sample");
            prop_assert!(out[close] <= out[jaw], "t {}: mouthClose {} > jawOpen {}", f64::from(k) / 120.0, out[close], out[jaw]);
        }
    }
}
