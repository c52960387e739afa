//! The period choice with the next frame (docs/analyzer.md, "The period with the next
//! frame"): gross errors on the speech-like voices where the diagnosis found them, each
//! ceiling under what the build before these rules measured (`cargo run --release --example
//! voicing_eval -- --seconds 20`, `--seed 2`: the same voices, the same scoring).
//!
//! Run: `cargo test --release --test octave_errors -- --nocapture`

use lipsync::analysis::{analyze_all, AnalyzerConfig};
use lipsync_testkit::speechlike;

/// The share of truly voiced frames more than 20 % off, default configuration.
fn gross_errors(v: &speechlike::Voice) -> f64 {
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = v.sample_rate;
        c
    };
    let frames = analyze_all(&v.samples, config).expect("valid config");
    let track: Vec<(f64, f32)> = frames.iter().map(|f| (f.time_s, f.f0_hz)).collect();
    speechlike::score(v, &track).gross_errors
}

fn voice(mut voices: Vec<speechlike::Voice>, name: &str) -> speechlike::Voice {
    let i = voices
        .iter()
        .position(|v| v.name == name)
        .expect("a voice of that name");
    voices.swap_remove(i)
}

#[test]
fn breathy_voice_does_not_stay_an_octave_low_where_the_next_frame_returns() {
    // Runs of two and three periods in the middle of a vowel: 6.7 % before the next frame
    // was hinted with the contour from before a jump (7.0 % with the undo alone), 4.7 % with it.
    // This ceiling holds the hint: without the undo (the hint kept) breathy measures 4.4 %.
    let breathy = voice(speechlike::conditions(16_000, 1), "breathy");
    let gross = gross_errors(&breathy);
    println!("breathy, seed 1: gross {:.1} %", 100.0 * gross);
    assert!(gross <= 0.055, "gross {gross}");
}

#[test]
fn a_male_voice_does_not_rise_to_a_formants_ringing() {
    // Picks at a third of the period or less (260–610 Hz for a voice of 75–110 Hz): 4.1 %
    // before, 3.9 % without the far-rise cost, 1.6 % with it. This ceiling holds the far-rise
    // cost and the hint (2.7 % without the hint).
    let male = voice(speechlike::speakers(16_000, 2, 20.0), "speech_male");
    let gross = gross_errors(&male);
    println!("male sentences, seed 2: gross {:.1} %", 100.0 * gross);
    assert!(gross <= 0.025, "gross {gross}");
}

#[test]
fn single_frames_off_the_contour_are_undone() {
    // Single frames at 287–606 Hz between correct ones and short octave-low runs: female
    // sentences 1.2 % before, 0.2 % after; low male sentences 1.1 % before (0.7 % with the
    // undo alone), 0.7 % after. The female ceiling holds the undo (0.8 % without it) and the
    // hint (1.0 % without it); the low male one fails only with all three rules off (1.1 %).
    let speakers = speechlike::speakers(16_000, 1, 20.0);
    let female = gross_errors(&voice(speakers.clone(), "speech_female"));
    let low = gross_errors(&voice(speakers, "speech_low_male"));
    println!(
        "seed 1: female sentences gross {:.1} %, low male {:.1} %",
        100.0 * female,
        100.0 * low
    );
    assert!(female <= 0.006, "female {female}");
    assert!(low <= 0.009, "low male {low}");
}

#[test]
fn a_glide_does_not_start_voicing_an_octave_high() {
    // At an onset the full window smears a falling glide's period, and half of it came within
    // the step to a half of the lag, its odd multiples troughs or lower peaks; the contour then
    // followed the half for 3–6 frames. Fast glides 0.9 % before the half was asked to show
    // odd multiples at an onset, 0.0 % after; glide sentences 2.3 % before, 1.4 % after (1.5 %
    // with the octave-low cost's check of two odd multiples, the test below).
    let fast = gross_errors(&voice(speechlike::conditions(16_000, 1), "fast_glides"));
    let sentences = gross_errors(&voice(speechlike::speakers(16_000, 1, 20.0), "speech_glides"));
    println!(
        "seed 1: fast glides gross {:.1} %, glide sentences {:.1} %",
        100.0 * fast,
        100.0 * sentences
    );
    assert!(fast <= 0.005, "fast glides {fast}");
    assert!(sentences <= 0.018, "glide sentences {sentences}");
}

#[test]
fn breathy_voice_does_not_jump_an_octave_low_on_one_low_odd_multiple() {
    // Mid-vowel runs at two periods (seed 1, 2.70 s: eight frames at 126 Hz for 252 Hz) where
    // the previous period's one odd multiple in range lay 0.08–0.11 under the even one below
    // it, which turned the octave-low cost off: 4.7 % before the cost's check asked for two odd
    // multiples, 2.3 % after.
    let breathy = voice(speechlike::conditions(16_000, 1), "breathy");
    let gross = gross_errors(&breathy);
    println!("breathy, seed 1: gross {:.1} %", 100.0 * gross);
    assert!(gross <= 0.035, "gross {gross}");
}

#[test]
fn voicing_does_not_continue_onto_a_formants_ringing_off_the_contour() {
    // Where a nasal runs into a vowel or a vowel turns creaky, the window's choice leaves the
    // contour for F1's ringing (2.2–2.5 or 4–5 times the F0), which continued voicing on the
    // relaxed test though it correlates at twice its lag at 0.2–0.4 (`VoicingParams::
    // rise_double_octaves`): male sentences on seed 2 1.6 % before, 0.0 % after; low male
    // sentences on seed 1 0.7 % before, 0.0 % after.
    let male = gross_errors(&voice(speechlike::speakers(16_000, 2, 20.0), "speech_male"));
    let low = gross_errors(&voice(speechlike::speakers(16_000, 1, 20.0), "speech_low_male"));
    println!(
        "male sentences, seed 2: gross {:.1} %; low male sentences, seed 1: {:.1} %",
        100.0 * male,
        100.0 * low
    );
    assert!(male <= 0.005, "male sentences {male}");
    assert!(low <= 0.003, "low male sentences {low}");
}

#[test]
fn creak_does_not_continue_onto_f1s_ringing_on_a_short_window_within_one_cycle() {
    // Runs of 1–2 frames at 6–8 times the F0 mid-contour, whose short window (2.5 of the
    // ringing's periods, under two thirds of one cycle of the voice) correlates at 0.8 and
    // more: 1.3 % before the short window's exemption from the rise's check stopped at two
    // octaves (`VoicingParams::rise_short_window_octaves`), 0.3 % after.
    let creak = gross_errors(&voice(speechlike::conditions(16_000, 2), "creaky"));
    println!("creak, seed 2: gross {:.1} %", 100.0 * creak);
    assert!(creak <= 0.008, "creak {creak}");
}
