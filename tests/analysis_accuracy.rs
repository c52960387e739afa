//! Pitch accuracy on synthetic voices with known F0 (steady vowels 60–400 Hz, glides, vibrato,
//! level changes, noise bursts, silence), at several sample rates. Targets from the issue:
//! ≥ 99 % of voiced frames within 50 cents, ≤ 0.5 % gross errors, ≤ 5 % of unvoiced frames
//! called voiced.

use lipsync::analysis::{analyze_all, Analyzer, AnalyzerConfig};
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
