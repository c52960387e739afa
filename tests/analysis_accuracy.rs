//! Pitch accuracy on synthetic voices with known F0, at several sample rates.
//!
//! - Steady pulses (`lipsync_testkit::synth`: steady vowels 60–400 Hz, glides, vibrato, level
//!   changes, noise bursts, silence): ≥ 99 % of voiced frames within 50 cents, ≤ 0.5 % gross
//!   errors, ≤ 5 % of unvoiced frames called voiced.
//! - Speech-like voices (`lipsync_testkit::speechlike`: onsets and offsets, breathy and creaky
//!   phonation, jitter and shimmer, a low male voice, fast glides, fricatives, pauses with room
//!   noise, and sentence-like speech of four kinds of voice): per voice, the raw pitch accuracy,
//!   gross error rate and false-voiced rate, printed as a table and each held to its own floor
//!   (set below what the analyzer measures, with margin; `examples/voicing_eval.rs` shows
//!   Praat's figures on the same voices).

use lipsync::analysis::{analyze_all, Analyzer, AnalyzerConfig};
use lipsync_testkit::speechlike;
use lipsync_testkit::synth::{accuracy_battery, render, score, PitchScore, Segment, Vowel};

fn run(rate: u32, segments: &[Segment]) -> PitchScore {
    let signal = render(segments, rate, 7);
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = rate;
        c
    };
    let guard = Analyzer::new(config).map(|a| a.lookahead_s()).unwrap_or(0.03) + 0.01;
    let frames = analyze_all(&signal.samples, config).expect("valid config");
    let estimates: Vec<(f64, f32)> = frames.iter().map(|f| (f.time_s, f.f0_hz)).collect();
    score(&estimates, &signal, guard)
}

fn assert_targets(rate: u32, s: PitchScore) {
    println!("{rate} Hz: {s:?}");
    assert!(
        s.voiced_frames > 1000,
        "{rate}: too few voiced frames scored: {s:?}"
    );
    assert!(
        s.unvoiced_frames > 100,
        "{rate}: too few unvoiced frames scored: {s:?}"
    );
    assert!(
        s.within_50_cents >= 0.99,
        "{rate} Hz: within 50 cents {:.4}: {s:?}",
        s.within_50_cents
    );
    assert!(
        s.gross_errors <= 0.005,
        "{rate} Hz: gross errors {:.4}: {s:?}",
        s.gross_errors
    );
    assert!(
        s.unvoiced_as_voiced <= 0.05,
        "{rate} Hz: unvoiced called voiced {:.4}: {s:?}",
        s.unvoiced_as_voiced
    );
}

#[test]
fn meets_accuracy_targets_at_16_khz() {
    assert_targets(16_000, run(16_000, &accuracy_battery()));
}

#[test]
fn meets_accuracy_targets_at_8_khz() {
    assert_targets(8_000, run(8_000, &accuracy_battery()));
}

#[test]
fn meets_accuracy_targets_at_44_1_khz() {
    assert_targets(44_100, run(44_100, &accuracy_battery()));
}

#[test]
fn meets_accuracy_targets_at_48_khz() {
    assert_targets(48_000, run(48_000, &accuracy_battery()));
}

#[test]
fn meets_accuracy_targets_at_22_05_and_96_khz() {
    for rate in [22_050, 96_000] {
        assert_targets(rate, run(rate, &accuracy_battery()));
    }
}

#[test]
fn works_at_192_khz() {
    let segs = [
        Segment::vowel(0.5, 100.0, Vowel::A, -20.0),
        Segment::Silence { dur_s: 0.2 },
        Segment::vowel(0.5, 300.0, Vowel::I, -20.0),
        Segment::Noise {
            dur_s: 0.3,
            level_db: -30.0,
        },
    ];
    let s = run(192_000, &segs);
    assert!(s.within_50_cents >= 0.99 && s.unvoiced_as_voiced <= 0.05, "{s:?}");
}

/// lipsync's score on one speech-like voice, default configuration.
fn speechlike_score(v: &speechlike::Voice) -> speechlike::Score {
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = v.sample_rate;
        c
    };
    let frames = analyze_all(&v.samples, config).expect("valid config");
    let track: Vec<(f64, f32)> = frames.iter().map(|f| (f.time_s, f.f0_hz)).collect();
    speechlike::score(v, &track)
}

/// Per-voice floors: (name, raw pitch accuracy at least, gross errors at most, false voiced at
/// most), a few points below what the analyzer measures on seeds 1–4 at 8, 16 and 44.1 kHz.
/// They guard against regressions; the targets (accuracy at least Praat's, gross
/// ≤ 1 %, false voiced ≤ 5 %) are not all met: see the README's "The analyzer" and docs/analyzer.md.
const SPEECHLIKE_FLOORS: [(&str, f64, f64, f64); 12] = [
    ("onsets_offsets", 0.97, 0.01, 0.05),
    ("breathy", 0.72, 0.20, 0.075),
    ("creaky", 0.37, 0.05, 0.035),
    ("jitter_shimmer", 0.82, 0.03, 0.05),
    ("low_male", 0.96, 0.01, 0.04),
    ("fast_glides", 0.55, 0.10, 0.05),
    ("fricatives", 0.95, 0.025, 0.05),
    ("pauses", 0.95, 0.01, 0.02),
    ("speech_female", 0.86, 0.055, 0.05),
    ("speech_male", 0.74, 0.06, 0.055),
    ("speech_low_male", 0.76, 0.025, 0.055),
    ("speech_glides", 0.78, 0.05, 0.055),
];

fn check_speechlike(rate: u32, seed: u64) {
    let mut voices = speechlike::conditions(rate, seed);
    voices.extend(speechlike::speakers(rate, seed, 20.0));
    println!("{rate} Hz, seed {seed}:");
    println!("| voice | voiced / unvoiced frames | raw pitch accuracy | gross | false voiced |");
    let mut failures = Vec::new();
    for (v, &(name, rpa_min, gross_max, fv_max)) in voices.iter().zip(&SPEECHLIKE_FLOORS) {
        assert_eq!(v.name, name);
        let s = speechlike_score(v);
        println!(
            "| {name} | {} / {} | {:.3} | {:.2} % | {:.2} % |",
            s.voiced_frames,
            s.unvoiced_frames,
            s.raw_pitch_accuracy,
            100.0 * s.gross_errors,
            100.0 * s.false_voiced
        );
        assert!(s.voiced_frames > 200 && s.unvoiced_frames > 100, "{name}: {s:?}");
        if s.raw_pitch_accuracy < rpa_min || s.gross_errors > gross_max || s.false_voiced > fv_max {
            failures.push(format!(
                "{name}: {s:?} (need accuracy ≥ {rpa_min}, gross ≤ {gross_max}, false voiced ≤ {fv_max})"
            ));
        }
    }
    assert!(failures.is_empty(), "{rate} Hz:\n{}", failures.join("\n"));
}

#[test]
fn speechlike_voices_meet_their_floors_at_16_khz() {
    check_speechlike(16_000, 1);
}

#[test]
fn speechlike_voices_meet_their_floors_with_another_seed() {
    check_speechlike(16_000, 2);
}

#[test]
fn speechlike_voices_meet_their_floors_at_44_1_and_8_khz() {
    check_speechlike(44_100, 3);
    check_speechlike(8_000, 4);
}
