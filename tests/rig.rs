//! Rig presets (exact names from `reference/rigs.md`), retargeting and JSON rigs.

use lipsync::rig::{Rig, Source, SOURCE_COUNT};
use lipsync::viseme::Viseme;
use lipsync_testkit::alloc::{allocations_in, AllocDisabler};
use lipsync_testkit::Rng;

// The allocation guard for this test binary, in the counting mode the crate's dev-dependency
// enables (`warn_debug`, `warn_release`): a violation is counted per thread, not an abort.
#[global_allocator]
static ALLOC: AllocDisabler = AllocDisabler;

const ARKIT_52: [&str; 52] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthLeft",
    "mouthRight",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// ARKit channels speech does not use; every other ARKit channel must be driven.
const ARKIT_NON_SPEECH: [&str; 33] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawRight",
    "mouthLeft",
    "mouthRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
];

fn names(rig: &Rig) -> Vec<&str> {
    (0..rig.channel_count())
        .map(|i| rig.channel_name(i).unwrap())
        .collect()
}

fn one(source: Source, value: f32) -> [f32; SOURCE_COUNT] {
    let mut s = [0.0; SOURCE_COUNT];
    s[source.index()] = value;
    s
}

fn out(rig: &Rig, sources: &[f32; SOURCE_COUNT]) -> Vec<f32> {
    rig.apply_to_vec(sources)
}

fn ch(rig: &Rig, weights: &[f32], name: &str) -> f32 {
    weights[rig.channel_index(name).unwrap_or_else(|| panic!("{name}"))]
}

fn argmax(rig: &Rig, weights: &[f32]) -> String {
    let (i, _) = weights
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    rig.channel_name(i).unwrap().to_string()
}

#[test]
fn preset_channel_names_are_exact() {
    assert_eq!(names(&Rig::preset("arkit").unwrap()), ARKIT_52);
    assert_eq!(
        names(&Rig::preset("oculus").unwrap()),
        ["sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou"]
    );
    assert_eq!(
        names(&Rig::preset("rpm").unwrap()),
        [
            "viseme_sil",
            "viseme_PP",
            "viseme_FF",
            "viseme_TH",
            "viseme_DD",
            "viseme_kk",
            "viseme_CH",
            "viseme_SS",
            "viseme_nn",
            "viseme_RR",
            "viseme_aa",
            "viseme_E",
            "viseme_I",
            "viseme_O",
            "viseme_U"
        ]
    );
    assert_eq!(
        names(&Rig::preset("vrm").unwrap()),
        ["aa", "ih", "ou", "ee", "oh"]
    );
    assert_eq!(
        names(&Rig::preset("rhubarb").unwrap()),
        ["A", "B", "C", "D", "E", "F", "G", "H", "X"]
    );
    assert_eq!(
        names(&Rig::preset("preston-blair").unwrap()),
        ["AI", "E", "O", "U", "MBP", "FV", "L", "WQ", "etc", "rest"]
    );
    let paper = Rig::preset("paper").unwrap();
    let mut want: Vec<&str> = Viseme::ALL.iter().map(|v| v.name()).collect();
    want.extend(["jaw", "lip"]);
    assert_eq!(names(&paper), want);
    assert_eq!(Rig::preset("ARKit").unwrap().name(), "arkit");
    let e = Rig::preset("maya").unwrap_err();
    assert!(e.message().contains("arkit"), "{e}");
    for n in Rig::preset_names() {
        assert_eq!(Rig::preset(n).unwrap().name(), *n);
    }
}

#[test]
fn every_preset_channel_is_driven() {
    for name in Rig::preset_names() {
        let rig = Rig::preset(name).unwrap();
        for (i, c) in rig.channels().iter().enumerate() {
            if *name == "arkit" && ARKIT_NON_SPEECH.contains(&c.as_str()) {
                continue;
            }
            let driven = Source::ALL.iter().any(|s| out(&rig, &one(*s, 1.0))[i] > 0.0);
            assert!(driven, "{name}: channel {c} is never driven");
        }
    }
}

#[test]
fn paper_preset_is_identity() {
    let rig = Rig::preset("paper").unwrap();
    let mut s = [0.0; SOURCE_COUNT];
    for (i, x) in s.iter_mut().enumerate() {
        *x = i as f32 / SOURCE_COUNT as f32;
    }
    assert_eq!(out(&rig, &s), s);
}

#[test]
fn bilabial_closes_the_lips() {
    let mmm = one(Source::Viseme(Viseme::Mmm), 1.0);
    let arkit = Rig::preset("arkit").unwrap();
    let w = out(&arkit, &mmm);
    // ARKit's mouthClose closes the lips relative to the jaw: it comes with as much jawOpen
    // (lips sealed, jaw barely dropped), pressed (tests/rig_conventions.rs holds it for any input).
    assert!(ch(&arkit, &w, "mouthClose") > 0.1);
    assert!(ch(&arkit, &w, "mouthClose") <= ch(&arkit, &w, "jawOpen"));
    assert!(ch(&arkit, &w, "jawOpen") - ch(&arkit, &w, "mouthClose") <= 0.0);
    assert!(ch(&arkit, &w, "jawOpen") <= 0.2);
    assert!(ch(&arkit, &w, "mouthPressLeft") > 0.3 && ch(&arkit, &w, "mouthPressRight") > 0.3);
    for (rig, shape) in [
        ("oculus", "PP"),
        ("rpm", "viseme_PP"),
        ("rhubarb", "A"),
        ("preston-blair", "MBP"),
    ] {
        let rig = Rig::preset(rig).unwrap();
        let w = out(&rig, &mmm);
        assert_eq!(argmax(&rig, &w), shape);
        assert_eq!(w.iter().filter(|x| **x > 0.0).count(), 1, "{}", rig.name());
    }
    // VRM has no closed shape: MMM leaves the neutral (closed) pose.
    let vrm = Rig::preset("vrm").unwrap();
    assert!(out(&vrm, &mmm).iter().all(|x| *x == 0.0));
}

#[test]
fn arkit_shapes_are_plausible() {
    let rig = Rig::preset("arkit").unwrap();
    let w = out(&rig, &one(Source::Viseme(Viseme::Fff), 1.0));
    assert!(ch(&rig, &w, "mouthRollLower") > 0.4);
    assert!(ch(&rig, &w, "mouthUpperUpLeft") > 0.2);
    let w = out(&rig, &one(Source::Viseme(Viseme::Uuu), 1.0));
    assert_eq!(argmax(&rig, &w), "mouthPucker");
    let w = out(&rig, &one(Source::Viseme(Viseme::Aaa), 1.0));
    assert_eq!(argmax(&rig, &w), "jawOpen");
    let w = out(&rig, &one(Source::Jaw, 0.6));
    assert!((ch(&rig, &w, "jawOpen") - 0.6).abs() < 1e-6);
    assert!(out(&rig, &one(Source::Viseme(Viseme::Rest), 1.0))
        .iter()
        .all(|x| *x == 0.0));
    let w = out(&rig, &one(Source::Viseme(Viseme::Th), 1.0));
    assert!(ch(&rig, &w, "tongueOut") > 0.3);
}

#[test]
fn oculus_and_rhubarb_pick_the_expected_shape() {
    let oculus = Rig::preset("oculus").unwrap();
    let rhubarb = Rig::preset("rhubarb").unwrap();
    let cases = [
        (Viseme::Rest, "sil", "X"),
        (Viseme::Aaa, "aa", "D"),
        (Viseme::Ehh, "E", "C"),
        (Viseme::Iee, "ih", "B"),
        (Viseme::Ohh, "oh", "E"),
        (Viseme::Uuu, "ou", "F"),
        (Viseme::Fff, "FF", "G"),
        (Viseme::L, "nn", "H"),
        (Viseme::Ssh, "CH", "B"),
        (Viseme::Gk, "kk", "B"),
    ];
    for (v, o, r) in cases {
        let s = one(Source::Viseme(v), 1.0);
        assert_eq!(argmax(&oculus, &out(&oculus, &s)), o, "{v}");
        assert_eq!(argmax(&rhubarb, &out(&rhubarb, &s)), r, "{v}");
    }
}

#[test]
fn the_guard_sees_allocations() {
    let (_, n) = allocations_in(|| std::hint::black_box(Rig::preset("vrm")).is_ok());
    assert!(n >= 1, "the guard missed an allocation");
}

#[test]
fn outputs_stay_in_unit_range_without_allocating() {
    let rigs: Vec<Rig> = Rig::preset_names()
        .iter()
        .map(|n| Rig::preset(n).unwrap())
        .collect();
    let mut rng = Rng(7);
    let mut buf = vec![0.0f32; 64];
    for round in 0..2000 {
        let mut s = [0.0f32; SOURCE_COUNT];
        for x in s.iter_mut() {
            *x = match round % 4 {
                0 => rng.next_f32(),
                1 => rng.next_f32() * 4.0 - 2.0,
                2 => [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1.0][(rng.next_f32() * 4.0) as usize % 4],
                _ => 1.0,
            };
        }
        for rig in &rigs {
            let (n, allocs) = allocations_in(|| rig.apply(&s, &mut buf));
            assert_eq!(allocs, 0, "{}: apply allocated", rig.name());
            assert_eq!(n, rig.channel_count());
            assert!(buf[..n].iter().all(|w| (0.0..=1.0).contains(w)), "{}", rig.name());
        }
    }
    // A short buffer gets a prefix.
    let arkit = &rigs[1];
    let mut short = [5.0f32; 3];
    assert_eq!(arkit.apply(&[1.0; SOURCE_COUNT], &mut short), 3);
    assert!(short.iter().all(|w| (0.0..=1.0).contains(w)));
    assert_eq!(arkit.apply(&[1.0; SOURCE_COUNT], &mut []), 0);
}

#[test]
fn json_rig_loads() {
    let rig = Rig::from_json(
        r#"{"name":"mine","channels":["jawOpen","mouthClose","unused"],
            "map":{"AAA":[["jawOpen",0.7]],"mmm":[{"channel":"mouthClose","weight":1}],
                   "jaw":[["jawOpen",1.0]],"Rest":[]}}"#,
    )
    .unwrap();
    assert_eq!(rig.name(), "mine");
    assert_eq!(names(&rig), ["jawOpen", "mouthClose", "unused"]);
    let w = out(&rig, &one(Source::Viseme(Viseme::Aaa), 1.0));
    assert!((w[0] - 0.7).abs() < 1e-6 && w[1] == 0.0 && w[2] == 0.0);
    assert_eq!(out(&rig, &one(Source::Viseme(Viseme::Mmm), 0.5)), [0.0, 0.5, 0.0]);

    // Without "channels": in source order, then pair order.
    let rig = Rig::from_json(r#"{"map":{"lip":[["b",0.5]],"AAA":[["a",1],["b",0.2]]}}"#).unwrap();
    assert_eq!(names(&rig), ["a", "b"]);
    assert_eq!(rig.name(), "custom");
}

#[test]
fn presets_round_trip_through_json() {
    for n in Rig::preset_names() {
        let rig = Rig::preset(n).unwrap();
        let back = Rig::from_json(&rig.to_json()).unwrap();
        assert_eq!(back.channels(), rig.channels(), "{n}");
        assert_eq!(back.entries().len(), rig.entries().len(), "{n}");
        for (a, b) in back.entries().iter().zip(rig.entries()) {
            assert_eq!((a.source, a.channel), (b.source, b.channel));
            assert!((a.weight - b.weight).abs() < 1e-6);
        }
    }
}

#[test]
fn json_errors_are_specific() {
    let cases: [(&str, &str, &str); 17] = [
        ("{", "line 1", "invalid JSON"),
        ("[1]", "", "expected a JSON object"),
        (r#"{"map":{}}"#, "map", "is empty"),
        (r#"{"channels":["a"]}"#, "map", "missing"),
        (
            r#"{"map":{"AAA":[["a",1]]},"mapping":1}"#,
            "mapping",
            "unknown key",
        ),
        (r#"{"map":{"ZZZ":[["a",1]]}}"#, "map.ZZZ", "unknown source"),
        (
            r#"{"map":{"AAA":[["a",1.5]]}}"#,
            "map.AAA[0][1]",
            "outside [0, 1]",
        ),
        (
            r#"{"map":{"AAA":[["a",-0.1]]}}"#,
            "map.AAA[0][1]",
            "outside [0, 1]",
        ),
        (
            r#"{"map":{"AAA":[["a","x"]]}}"#,
            "map.AAA[0][1]",
            "must be a number",
        ),
        (
            r#"{"map":{"AAA":[[3,0.5]]}}"#,
            "map.AAA[0][0]",
            "must be a string",
        ),
        (r#"{"map":{"AAA":[["",0.5]]}}"#, "map.AAA[0][0]", "empty channel"),
        (
            r#"{"map":{"AAA":[["a",0.5],["a",0.2]]}}"#,
            "map.AAA[1]",
            "duplicate pair",
        ),
        (r#"{"map":{"AAA":[["a"]]}}"#, "map.AAA[0]", "array of 1"),
        (r#"{"map":{"AAA":"a"}}"#, "map.AAA", "list of"),
        (
            r#"{"map":{"AAA":[["a",1]],"aaa":[["b",1]]}}"#,
            "map.a",
            "already mapped",
        ),
        (
            r#"{"channels":["a","a"],"map":{"AAA":[["a",1]]}}"#,
            "channels[1]",
            "duplicate channel",
        ),
        (
            r#"{"channels":["a"],"map":{"AAA":[["b",1]]}}"#,
            "map.AAA[0]",
            "not in the channel list",
        ),
    ];
    for (text, at, what) in cases {
        let e = Rig::from_json(text).unwrap_err();
        assert!(e.at().starts_with(at), "{text}: at {:?} ({e})", e.at());
        assert!(e.message().contains(what), "{text}: {e}");
    }
    let e = Rig::from_json(r#"{"map":{"AAA":[["a",1e999]]}}"#).unwrap_err();
    assert!(e.message().contains("invalid JSON"), "{e}");
    let e = Rig::from_json(r#"{"map":{"Rest":[]}}"#).unwrap_err();
    assert!(e.message().contains("no channels"), "{e}");
    let e = Rig::from_json(r#"{"channels":"a","map":{"AAA":[]}}"#).unwrap_err();
    assert_eq!(e.at(), "channels");
}

#[test]
fn preset_or_file() {
    assert_eq!(Rig::from_preset_or_file("vrm").unwrap().channel_count(), 5);
    let dir = std::env::temp_dir().join(format!("lipsync-rig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("rig.json");
    std::fs::write(&good, Rig::preset("oculus").unwrap().to_json()).unwrap();
    let rig = Rig::from_preset_or_file(good.to_str().unwrap()).unwrap();
    assert_eq!(rig.channel_count(), 15);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"map":{"AAA":[["a",2]]}}"#).unwrap();
    let e = Rig::from_preset_or_file(bad.to_str().unwrap()).unwrap_err();
    assert!(e.to_string().contains("bad.json: map.AAA[0][1]"), "{e}");
    let e = Rig::from_preset_or_file("nope.json").unwrap_err();
    assert!(
        e.message().contains("no such file") && e.message().contains("paper"),
        "{e}"
    );
}

#[test]
fn source_names_parse() {
    assert_eq!(Source::from_name("AAA"), Some(Source::Viseme(Viseme::Aaa)));
    assert_eq!(Source::from_name("schwa"), Some(Source::Viseme(Viseme::Schwa)));
    assert_eq!(Source::from_name("jaw"), Some(Source::Jaw));
    assert_eq!(Source::from_name(" Lip "), Some(Source::Lip));
    assert_eq!(Source::from_name("tongue"), None);
    assert_eq!(SOURCE_COUNT, 20);
    assert_eq!(Source::Jaw.index(), 18);
    assert_eq!(Source::Lip.index(), 19);
}
