//! Scoring a pitch track against a voice's truth: raw pitch accuracy, gross errors, false voiced.

use super::Voice;

/// Accuracy of a pitch track on a [`Voice`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Score {
    /// Truly voiced frames scored.
    pub voiced_frames: usize,
    /// Truly unvoiced frames scored.
    pub unvoiced_frames: usize,
    /// Share of truly voiced frames given an F0 within 50 cents.
    pub raw_pitch_accuracy: f64,
    /// Share of truly voiced frames given an F0 more than 20 % off.
    pub gross_errors: f64,
    /// Share of truly voiced frames called unvoiced.
    pub voiced_missed: f64,
    /// Share of truly unvoiced frames called voiced.
    pub false_voiced: f64,
}

/// Scores `(time_s, f0_hz or 0)` frames against `voice`.
pub fn score(voice: &Voice, track: &[(f64, f32)]) -> Score {
    let mut s = Score::default();
    let (mut ok, mut gross, mut missed, mut fv) = (0usize, 0usize, 0usize, 0usize);
    for &(t, f0) in track {
        if t < 0.0 || t > voice.duration_s() || !voice.scored(t) {
            continue;
        }
        let truth = voice.f0_at(t);
        if truth > 0.0 {
            s.voiced_frames += 1;
            if f0 <= 0.0 {
                missed += 1;
                continue;
            }
            let cents = 1200.0 * f64::from(f0 / truth).log2();
            if cents.abs() <= 50.0 {
                ok += 1;
            }
            if (f64::from(f0) / f64::from(truth) - 1.0).abs() > 0.2 {
                gross += 1;
            }
        } else {
            s.unvoiced_frames += 1;
            if f0 > 0.0 {
                fv += 1;
            }
        }
    }
    let v = s.voiced_frames.max(1) as f64;
    s.raw_pitch_accuracy = ok as f64 / v;
    s.gross_errors = gross as f64 / v;
    s.voiced_missed = missed as f64 / v;
    s.false_voiced = fv as f64 / s.unvoiced_frames.max(1) as f64;
    s
}
