//! Each coarticulation rule, on hand-made phoneme sequences: the rule's effect is asserted with
//! the rule on, and the same assertion is shown to fail with the rule off.

use lipsync::coarticulation::{
    Articulation, CoarticulationConfig, CurveShape, FastSpeech, Influence, Rules, Timeline, Unit,
};
use lipsync::phoneme::{parse_symbol, Alphabet, Stress};
use lipsync::rig::SOURCE_COUNT;
use lipsync::viseme::Viseme;

fn unit(ipa: &str, start_s: f64, end_s: f64) -> Unit {
    Unit::new(
        Articulation::Phone(parse_symbol(ipa, Alphabet::Ipa).expect("known IPA")),
        start_s,
        end_s,
        0.8,
    )
}

/// Units from `(ipa, duration)` laid end to end from t = 0; `"_"` is a pause (no unit).
fn seq(phones: &[(&str, f64)]) -> Vec<Unit> {
    let mut t = 0.0;
    let mut out = Vec::new();
    for &(p, d) in phones {
        if p != "_" {
            out.push(unit(p, t, t + d));
        }
        t += d;
    }
    out
}

fn sample(units: &[Unit], config: &CoarticulationConfig, t: f64) -> [f32; SOURCE_COUNT] {
    let mut out = [0.0; SOURCE_COUNT];
    Timeline::build(units, config).sample(t, &mut out);
    out
}

fn without(f: impl Fn(&mut Rules)) -> CoarticulationConfig {
    let mut c = CoarticulationConfig::default();
    f(&mut c.rules);
    c
}

fn w(out: &[f32; SOURCE_COUNT], v: Viseme) -> f32 {
    out[v.index()]
}

fn max_open_vowel(out: &[f32; SOURCE_COUNT]) -> f32 {
    [Viseme::Aaa, Viseme::Ahh, Viseme::Ehh, Viseme::Ohh, Viseme::Schwa]
        .iter()
        .map(|&v| w(out, v))
        .fold(0.0, f32::max)
}

#[test]
fn bilabial_closure_shuts_the_lips_over_open_vowels() {
    let units = seq(&[("ɑ", 0.12), ("m", 0.06), ("ɑ", 0.12)]);
    let mid = 0.15;
    let closed = |c: &CoarticulationConfig| {
        let out = sample(&units, c, mid);
        w(&out, Viseme::Mmm) >= 0.9 && max_open_vowel(&out) <= 0.1
    };
    assert!(closed(&CoarticulationConfig::default()));
    assert!(!closed(&without(|r| r.bilabial_closure = false)));
}

#[test]
fn labiodental_contact_dominates_its_fricative() {
    let units = seq(&[("u", 0.12), ("f", 0.05), ("ɑ", 0.12)]);
    let mid = 0.145;
    let dominant = |c: &CoarticulationConfig| {
        let out = sample(&units, c, mid);
        let f = w(&out, Viseme::Fff);
        Viseme::ALL
            .iter()
            .filter(|&&v| v != Viseme::Fff && v != Viseme::Rest)
            .all(|&v| w(&out, v) < 0.5 * f)
    };
    assert!(dominant(&CoarticulationConfig::default()));
    assert!(!dominant(&without(|r| r.labiodental_contact = false)));
}

#[test]
fn stressed_vowels_articulate_more_strongly() {
    let stressed = |c: &CoarticulationConfig| {
        let mut u = seq(&[("ɑ", 0.15), ("_", 0.5), ("ɑ", 0.15)]);
        if let Articulation::Phone(p) = u[0].what {
            u[0].what = Articulation::Phone(p.with_stress(Stress::Primary));
        }
        let peak = |t: f64| w(&sample(&u, c, t), Viseme::Ahh);
        // Apexes at 75 % of each vowel.
        peak(0.1125) > peak(0.65 + 0.1125) + 0.05
    };
    assert!(stressed(&CoarticulationConfig::default()));
    assert!(!stressed(&without(|r| r.stressed_vowels = false)));
}

#[test]
fn the_mouth_relaxes_in_pauses() {
    let units = seq(&[("ɑ", 0.12), ("_", 0.16), ("ɑ", 0.12)]);
    let middle = 0.2;
    let relaxed = |c: &CoarticulationConfig| {
        let out = sample(&units, c, middle);
        w(&out, Viseme::Rest) == 1.0 && max_open_vowel(&out) == 0.0
    };
    assert!(relaxed(&CoarticulationConfig::default()));
    assert!(!relaxed(&without(|r| r.pause_relax = false)));
}

#[test]
fn duplicate_neighbours_merge_into_one_long_viseme() {
    // "pop band": p ɒ p b æ n d — the p b pair is one MMM.
    let units = seq(&[
        ("p", 0.06),
        ("ɒ", 0.1),
        ("p", 0.05),
        ("b", 0.05),
        ("æ", 0.12),
        ("n", 0.06),
        ("d", 0.05),
    ]);
    let mmm_count = |c: &CoarticulationConfig| {
        Timeline::build(&units, c)
            .instances()
            .iter()
            .filter(|i| i.viseme == Viseme::Mmm)
            .count()
    };
    assert_eq!(mmm_count(&CoarticulationConfig::default()), 2);
    assert_eq!(mmm_count(&without(|r| r.merge_duplicates = false)), 3);
}

#[test]
fn tongue_only_visemes_take_their_lip_shape_from_neighbours() {
    let units = seq(&[("u", 0.1), ("l", 0.15), ("u", 0.1)]);
    let mid_l = 0.175;
    let rounded = |c: &CoarticulationConfig| w(&sample(&units, c, mid_l), Viseme::Uuu) >= 0.4;
    assert!(rounded(&CoarticulationConfig::default()));
    assert!(!rounded(&without(|r| r.tongue_only_neighbours = false)));
}

#[test]
fn fast_speech_drops_short_h_and_t_and_reduces_short_vowels() {
    let units = seq(&[("ɑ", 0.1), ("h", 0.02), ("ɪ", 0.02), ("t", 0.02), ("ɑ", 0.1)]);
    let reduced = |c: &CoarticulationConfig| {
        let t = Timeline::build(&units, c);
        let has = |v: Viseme| t.instances().iter().any(|i| i.viseme == v);
        !has(Viseme::Gk) && !has(Viseme::Ttt) && !has(Viseme::Iee) && has(Viseme::Schwa)
    };
    assert!(reduced(&CoarticulationConfig::default()));
    assert!(!reduced(&without(|r| r.fast_speech_reduction = false)));
}

#[test]
fn jaw_and_lip_channels_follow_the_visemes() {
    let units = seq(&[("ɑ", 0.15), ("u", 0.15)]);
    let on = sample(&units, &CoarticulationConfig::default(), 0.11);
    let (jaw, lip) = (on[Viseme::COUNT], on[Viseme::COUNT + 1]);
    assert!(jaw > 0.4 && lip > 0.0, "{jaw} {lip}");
    let rounded = sample(&units, &CoarticulationConfig::default(), 0.26);
    assert!(
        rounded[Viseme::COUNT + 1] > rounded[Viseme::COUNT],
        "u is more lip than jaw"
    );
    let off = sample(&units, &without(|r| r.jaw_lip = false), 0.11);
    assert_eq!((off[Viseme::COUNT], off[Viseme::COUNT + 1]), (0.0, 0.0));
}

#[test]
fn influence_coefficients_shrink_onsets_only_in_fast_speech() {
    let onset_of_second = |units: &[Unit], c: &CoarticulationConfig| {
        let t = Timeline::build(units, c);
        let second = units[1].start_s;
        t.instances()
            .iter()
            .find(|i| (i.phone_start_s - second).abs() < 1e-9)
            .map(|i| second - i.start_s)
            .expect("instance")
    };
    // Consonant → vowel at 20 phonemes per second: c = 0.4 of 120 ms.
    let fast: Vec<Unit> = seq(&[("s", 0.05), ("ɑ", 0.05), ("s", 0.05), ("ɑ", 0.05), ("s", 0.05)]);
    let auto = CoarticulationConfig::default();
    assert!((onset_of_second(&fast, &auto) - 0.4 * 0.12).abs() < 1e-6);
    // Slow speech (5 per second): raw onset.
    let slow: Vec<Unit> = seq(&[("s", 0.2), ("ɑ", 0.2), ("s", 0.2)]);
    assert!((onset_of_second(&slow, &auto) - 0.12).abs() < 1e-6);
    // Forced on, with the coefficients given: c = 1 keeps the raw timing.
    let mut always = {
        let mut c = CoarticulationConfig::default();
        c.fast_speech = FastSpeech::Always;
        c.influence = Influence::uniform(1.0);
        c
    };
    assert!((onset_of_second(&slow, &always) - 0.12).abs() < 1e-6);
    always.influence = Influence::parse("cv=0.25").expect("valid");
    assert!((onset_of_second(&slow, &always) - 0.25 * 0.12).abs() < 1e-6);
    assert!(Influence::parse("xx=1").is_err() && Influence::parse("vv=2").is_err());
}

#[test]
fn curves_ease_in_to_the_apex_at_75_percent_and_ease_out_after() {
    let units = [unit("ɑ", 1.0, 1.2)];
    let c = CoarticulationConfig::default();
    let t = Timeline::build(&units, &c);
    let inst = t.instances()[0];
    assert!((inst.start_s - 0.88).abs() < 1e-6 && (inst.apex_s - 1.15).abs() < 1e-9);
    assert!((inst.end_s - 1.32).abs() < 1e-6);
    // Eq. 3: a² half way up, (1 − b)² half way down.
    let half_up = inst.weight_at(0.5 * (inst.start_s + inst.apex_s), CurveShape::Paper);
    assert!((half_up - 0.25 * 0.8).abs() < 1e-5, "{half_up}");
    let half_down = inst.weight_at(0.5 * (inst.apex_s + inst.end_s), CurveShape::Paper);
    assert!((half_down - 0.25 * 0.8).abs() < 1e-5, "{half_down}");
    assert_eq!(inst.weight_at(inst.apex_s, CurveShape::Paper), 0.8);
    // Sampling is pure: any order, same answer.
    let mut a = [0.0; SOURCE_COUNT];
    let mut b = [0.0; SOURCE_COUNT];
    t.sample(1.1, &mut a);
    t.sample(5.0, &mut b);
    t.sample(1.1, &mut b);
    assert_eq!(a, b);
    // No phonemes: rest.
    let empty = Timeline::build(&[], &c);
    empty.sample(0.5, &mut a);
    assert_eq!(a[Viseme::Rest.index()], 1.0);
    assert!(a[1..].iter().all(|&x| x == 0.0));
}
