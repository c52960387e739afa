//! The voicing decision, frame by frame, from the past only (so it adds no lookahead).

use super::pitch::PeriodEstimate;

/// The tunable constants of [`VoicingTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VoicingParams {
    /// Strength (normalised autocorrelation at the period) needed at an onset.
    pub onset_strength: f32,
    /// Aperiodicity (YIN's normalised difference at the period) allowed at an onset.
    pub onset_aperiodicity: f32,
    /// Continuing voicing needs this much less strength than an onset…
    pub continue_strength_slack: f32,
    /// …and tolerates this much more aperiodicity.
    pub continue_aperiodicity_slack: f32,
    /// How far below the loudest recent frame a frame may be and still be voiced, in dB…
    pub relative_silence_db: f32,
    /// …and how much further for a frame of strength 1, the extra growing linearly from
    /// strength [`CLEAR_STRENGTH`] (a clean vowel 40 dB under the loudest speech is voice;
    /// hum and reverberation tails, less periodic, are not).
    pub clear_extra_db: f32,
    /// How fast the loudest-recent-frame reference forgets, dB per second.
    pub level_decay_db_per_s: f32,
    /// Strength at twice the period needed at an onset (rejects narrow-band noise).
    pub onset_double_strength: f32,
}

/// Strength from which a frame may be quieter than `relative_silence_db` and still be voiced.
const CLEAR_STRENGTH: f32 = 0.9;

impl VoicingParams {
    /// The analyzer's defaults (the onset thresholds come from [`AnalyzerConfig`]), chosen on
    /// the speech-like test voices and the development speech (`examples/voicing_eval.rs`).
    ///
    /// [`AnalyzerConfig`]: super::AnalyzerConfig
    pub(crate) const DEFAULT: VoicingParams = VoicingParams {
        onset_strength: 0.6,
        onset_aperiodicity: 0.6,
        continue_strength_slack: 0.15,
        continue_aperiodicity_slack: 0.1,
        // Praat's silence threshold, 0.03 of the peak amplitude, is about 30 dB.
        relative_silence_db: 30.0,
        clear_extra_db: 15.0,
        // Slow: Praat compares with the whole recording's peak; 1 dB/s still lets a speaker who
        // turns 20 dB quieter be voiced again after a few seconds.
        level_decay_db_per_s: 1.0,
        onset_double_strength: 0.5,
    };
}

/// A frame is voiced when its period lies in the F0 range, it is no more than
/// `relative_silence_db` below a decaying maximum of recent frame levels (Praat's silence
/// threshold, made causal), its strength reaches the onset threshold and its aperiodicity stays
/// under the onset threshold; an onset also needs strength at twice the period (a formant
/// ringing in noise correlates at one lag, a voice at every multiple of its period). The
/// thresholds relax while the previous frame is voiced: voicing
/// starts on clear evidence and holds through weak stretches (offsets, creak, fast glides), a
/// one-sided form of the hysteresis that Praat's path search gets from its voiced–unvoiced
/// transition cost. Strength falls for noise but not when part of the window is silent;
/// aperiodicity rejects narrow-band noise (/h/, fricatives near the 2 kHz low-pass) whose
/// autocorrelation alone looks periodic.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VoicingTracker {
    params: VoicingParams,
    /// The previous frame's F0, 0 when it was unvoiced.
    prev_f0_hz: f32,
    /// A decaying maximum of the frame levels, dBFS.
    level_ref_db: f32,
}

impl VoicingTracker {
    pub(crate) fn new(params: VoicingParams) -> Self {
        Self {
            params,
            prev_f0_hz: 0.0,
            level_ref_db: f32::NEG_INFINITY,
        }
    }

    pub(crate) fn reset(&mut self) {
        *self = Self::new(self.params);
    }

    /// The previous frame's F0, 0 when it was unvoiced.
    pub(crate) fn prev_f0_hz(&self) -> f32 {
        self.prev_f0_hz
    }

    /// Decides one frame from its estimate (`None` when the frame was not analysed: silent or
    /// invalid), its level and whether the estimate's F0 lies in range; `Some(f0)` when voiced.
    pub(crate) fn decide(
        &mut self,
        est: Option<PeriodEstimate>,
        rms_db: f32,
        hop_s: f32,
        in_range: bool,
    ) -> Option<f32> {
        let p = &self.params;
        self.level_ref_db = (self.level_ref_db - p.level_decay_db_per_s * hop_s).max(rms_db);
        let (strength, aperiodicity, double) = if self.prev_f0_hz > 0.0 {
            (
                p.onset_strength - p.continue_strength_slack,
                p.onset_aperiodicity + p.continue_aperiodicity_slack,
                0.0,
            )
        } else {
            (p.onset_strength, p.onset_aperiodicity, p.onset_double_strength)
        };
        let loud_enough = |e: &PeriodEstimate| {
            let clear = ((e.strength - CLEAR_STRENGTH) / (1.0 - CLEAR_STRENGTH)).clamp(0.0, 1.0);
            rms_db > self.level_ref_db - p.relative_silence_db - p.clear_extra_db * clear
        };
        let f0 = est
            .filter(|e| {
                in_range
                    && loud_enough(e)
                    && e.strength >= strength
                    && e.aperiodicity <= aperiodicity
                    && e.strength_at_double >= double
            })
            .map(|e| e.f0_hz);
        self.prev_f0_hz = f0.unwrap_or(0.0);
        f0
    }
}
