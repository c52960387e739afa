//! The voicing decision, frame by frame, from the past only (so it adds no lookahead).

use super::pitch::PeriodEstimate;

/// The tunable constants of [`VoicingTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VoicingParams {
    /// Strength (normalised autocorrelation at the period) needed at an onset.
    pub onset_strength: f32,
    /// Aperiodicity (YIN's normalised difference at the period) allowed at an onset.
    pub onset_aperiodicity: f32,
    /// Continuing voicing needs this much less strength than an onset (in frames no more than
    /// `continue_within_db` under the loudest frame of the last `level_window_s`)…
    pub continue_strength_slack: f32,
    /// …and tolerates this much more aperiodicity.
    pub continue_aperiodicity_slack: f32,
    /// In a frame more than this many dB under the loudest frame of the last `level_window_s`
    /// continuing voicing needs strength within `continue_quiet_strength_slack` of the onset's
    /// instead (a voicing offset decaying into a pause, whose correlation lingers at 0.45–0.6,
    /// is not held).
    pub continue_within_db: f32,
    /// See `continue_within_db`.
    pub continue_quiet_strength_slack: f32,
    /// How far below the loudest recent frame a frame may be and still be voiced, in dB…
    pub relative_silence_db: f32,
    /// …and how much further for a frame of strength 1, the extra growing linearly from
    /// strength [`CLEAR_STRENGTH`] (a clean vowel 40 dB under the loudest speech is voice;
    /// hum and reverberation tails, less periodic, are not).
    pub clear_extra_db: f32,
    /// How far back the loudest-recent-frame reference looks, seconds: a frame is compared
    /// with the loudest frame of about this much past, so after the speaker (or the gain)
    /// turns quieter, the quieter speech is judged on its own level within this time.
    pub level_window_s: f32,
    /// Strength at twice the period needed at an onset (rejects narrow-band noise).
    pub onset_double_strength: f32,
    /// While voicing continues, a frame passes the strength test also when the normalised
    /// autocorrelation on the period detector's short centred window reaches this
    /// ([`PeriodEstimate::local_strength`]).
    pub continue_local_strength: f32,
    /// Voicing never starts on a period in this range (Hz) in a frame quieter than
    /// `hum_max_db` and within `hum_within_db` of the loudest frame of the last
    /// `level_window_s`: mains hum (50 or 60 Hz, ±10 %) is periodic enough to pass every other
    /// test, and where no speech has been heard (before the first speech of a stream, after a
    /// long pause) the loudness reference is the hum itself. Continuing voicing is not affected.
    pub hum_band_hz: (f32, f32),
    /// See `hum_band_hz`, dBFS.
    pub hum_max_db: f32,
    /// See `hum_band_hz`, dB.
    pub hum_within_db: f32,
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
        // On the development speech these agree with Praat 0.3 points more than no limit.
        // A quiet slack of 0 (the onset's 0.6) gains 0.1 point more but costs the speech-like
        // fast glides 0.016 (16 kHz, seed 2); 15 dB costs them 0.01-0.02.
        continue_within_db: 20.0,
        continue_quiet_strength_slack: 0.05,
        // Praat's silence threshold, 0.03 of the peak amplitude, is about 30 dB.
        relative_silence_db: 30.0,
        clear_extra_db: 15.0,
        // Praat compares with the whole recording's peak; a causal reference must forget it.
        // Every frame judged against a louder past after a drop in level (a quieter line, a
        // lower gain) is lost to the running statistics too, which then see only the loudest
        // frames of the quieter speech: forgetting at 1 dB/s lost them for 10 s after a 20 dB
        // drop. One second still spans most pauses within a phrase (on the development
        // speech, 2 s agrees with Praat 0.3 points more; see the README).
        level_window_s: 1.0,
        onset_double_strength: 0.5,
        continue_local_strength: 0.8,
        // On the development speech one recording opens with 0.7 s of 60 Hz hum at -68 to
        // -48 dBFS that Praat (against the whole recording's peak) calls unvoiced. The
        // speech-like low male voice has onsets near 58 Hz at -51 dBFS, but 25 dB and more
        // under its louder speech of the last second (a level condition alone, -50 dBFS,
        // cost it 0.012 of accuracy at 44.1 kHz).
        hum_band_hz: (45.0, 66.0),
        hum_max_db: -45.0,
        hum_within_db: 15.0,
    };
}

/// A frame is voiced when its period lies in the F0 range, it is no more than
/// `relative_silence_db` below the loudest frame of the last `level_window_s` (Praat's silence
/// threshold, made causal), its strength reaches the onset threshold and its aperiodicity stays
/// under the onset threshold; an onset also needs strength at twice the period (a formant
/// ringing in noise correlates at one lag, a voice at every multiple of its period). The
/// thresholds relax while the previous frame is voiced (the strength threshold less in frames
/// more than `continue_within_db` under the loudest recent frame): voicing
/// starts on clear evidence and holds through weak stretches (offsets, creak, fast glides), a
/// one-sided form of the hysteresis that Praat's path search gets from its voiced–unvoiced
/// transition cost. While voicing continues, the strength test also passes when the period
/// detector's short centred window correlates at the period at least `continue_local_strength`
/// ([`PeriodEstimate::local_strength`]): on a fast glide the full window smears the correlation
/// below the continuing threshold while a window of a few periods still sees the voice; an
/// onset never uses it. Voicing does not start on a period at mains-hum frequency (45–66 Hz)
/// in a frame under `hum_max_db` (−45 dBFS) that is within `hum_within_db` (15 dB) of the
/// loudest recent frame, that is, where no louder speech was heard. Strength falls for noise
/// but not when part of the window is silent; aperiodicity rejects narrow-band noise (/h/,
/// fricatives near the 2 kHz low-pass) whose autocorrelation alone looks periodic.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VoicingTracker {
    params: VoicingParams,
    /// The previous frame's F0, 0 when it was unvoiced.
    prev_f0_hz: f32,
    /// The loudest frame level of the last `level_window_s`, dBFS.
    level: WindowMax,
    /// The window's maximum as of the last [`VoicingTracker::push_level`].
    level_ref_db: f32,
}

/// Blocks in [`WindowMax`]'s window.
const LEVEL_BLOCKS: usize = 8;

/// The maximum of the last few seconds of frame levels, without a per-frame search: the window
/// is [`LEVEL_BLOCKS`] blocks of equal length, each keeping its own maximum, and the maximum is
/// that of the current (partial) block and the last `LEVEL_BLOCKS − 1` complete ones.
#[derive(Clone, Copy, Debug)]
struct WindowMax {
    blocks: [f32; LEVEL_BLOCKS],
    /// The block being filled.
    current: usize,
    /// Frames in the current block so far, and per block.
    filled: u32,
    block_frames: u32,
}

impl WindowMax {
    fn new(window_frames: f32) -> Self {
        let block_frames = (window_frames / (LEVEL_BLOCKS - 1) as f32).round().max(1.0) as u32;
        Self {
            blocks: [f32::NEG_INFINITY; LEVEL_BLOCKS],
            current: 0,
            filled: 0,
            block_frames,
        }
    }

    /// Adds one frame's level and returns the window's maximum (this frame included).
    fn push(&mut self, db: f32) -> f32 {
        if self.filled >= self.block_frames {
            self.current = (self.current + 1) % LEVEL_BLOCKS;
            self.filled = 0;
            if let Some(b) = self.blocks.get_mut(self.current) {
                *b = f32::NEG_INFINITY;
            }
        }
        if let Some(b) = self.blocks.get_mut(self.current) {
            *b = b.max(db);
        }
        self.filled += 1;
        self.blocks.iter().fold(f32::NEG_INFINITY, |m, &b| m.max(b))
    }
}

impl VoicingTracker {
    /// `hop_s` is the analyzer's frame period.
    pub(crate) fn new(params: VoicingParams, hop_s: f32) -> Self {
        Self {
            params,
            prev_f0_hz: 0.0,
            level: WindowMax::new(params.level_window_s / hop_s),
            level_ref_db: f32::NEG_INFINITY,
        }
    }

    pub(crate) fn reset(&mut self) {
        self.prev_f0_hz = 0.0;
        self.level_ref_db = f32::NEG_INFINITY;
        self.level = WindowMax::new(self.level.block_frames as f32 * (LEVEL_BLOCKS - 1) as f32);
    }

    /// The previous frame's F0, 0 when it was unvoiced.
    pub(crate) fn prev_f0_hz(&self) -> f32 {
        self.prev_f0_hz
    }

    /// Takes one frame's level into the loudness reference, before [`Self::decide`]. Returns
    /// whether the frame can be voiced at all: `false` when it lies so far below the reference
    /// that no estimate would pass, so the period detector need not run.
    pub(crate) fn push_level(&mut self, rms_db: f32) -> bool {
        let p = &self.params;
        self.level_ref_db = self.level.push(rms_db);
        rms_db > self.level_ref_db - p.relative_silence_db - p.clear_extra_db
    }

    /// Decides one frame (after [`Self::push_level`] with its level) from its estimate (`None`
    /// when the frame was not analysed: silent, invalid or too quiet), its level and whether
    /// the estimate's F0 lies in range; `Some(f0)` when voiced.
    #[inline]
    pub(crate) fn decide(&mut self, est: Option<PeriodEstimate>, rms_db: f32, in_range: bool) -> Option<f32> {
        let p = &self.params;
        let level_ref_db = self.level_ref_db;
        let near_loudest = rms_db >= level_ref_db - p.continue_within_db;
        let continuing = self.prev_f0_hz > 0.0;
        let (strength, aperiodicity, double) = if continuing {
            (
                if near_loudest {
                    p.onset_strength - p.continue_strength_slack
                } else {
                    p.onset_strength - p.continue_quiet_strength_slack
                },
                p.onset_aperiodicity + p.continue_aperiodicity_slack,
                0.0,
            )
        } else {
            (p.onset_strength, p.onset_aperiodicity, p.onset_double_strength)
        };
        let loud_enough = |e: &PeriodEstimate| {
            let clear = ((e.strength - CLEAR_STRENGTH) / (1.0 - CLEAR_STRENGTH)).clamp(0.0, 1.0);
            rms_db > level_ref_db - p.relative_silence_db - p.clear_extra_db * clear
        };
        // While voicing continues, a frame whose short centred window correlates clearly at
        // the period passes the strength test even where the full window's correlation has
        // fallen (a fast glide smears it).
        let strong = |e: &PeriodEstimate| {
            e.strength >= strength || (continuing && e.local_strength >= p.continue_local_strength)
        };
        // An onset on a quiet mains-hum period is hum, not voice.
        let hum = |e: &PeriodEstimate| {
            !continuing
                && rms_db < p.hum_max_db
                && rms_db > level_ref_db - p.hum_within_db
                && e.f0_hz >= p.hum_band_hz.0
                && e.f0_hz <= p.hum_band_hz.1
        };
        let f0 = est
            .filter(|e| {
                in_range
                    && !hum(e)
                    && loud_enough(e)
                    && strong(e)
                    && e.aperiodicity <= aperiodicity
                    && e.strength_at_double >= double
            })
            .map(|e| e.f0_hz);
        self.prev_f0_hz = f0.unwrap_or(0.0);
        f0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A loud, in-range frame at 200 Hz that passes every test but strength: its strength lies
    /// under the continuing threshold (0.6 − 0.15), and `local_strength` decides.
    fn weak_frame(local_strength: f32) -> PeriodEstimate {
        PeriodEstimate {
            f0_hz: 200.0,
            aperiodicity: 0.3,
            strength: 0.3,
            strength_at_double: 0.9,
            local_strength,
        }
    }

    /// A tracker that has seen one loud frame at -20 dBFS and decided it as `prev` (voiced
    /// or not), then the level of the next frame.
    fn tracker_after(prev: PeriodEstimate) -> VoicingTracker {
        let mut t = VoicingTracker::new(VoicingParams::DEFAULT, 0.01);
        t.push_level(-20.0);
        t.decide(Some(prev), -20.0, true);
        t.push_level(-20.0);
        t
    }

    #[test]
    fn a_clear_short_window_continues_voicing_but_never_starts_it() {
        let p = VoicingParams::DEFAULT;
        assert!(weak_frame(0.0).strength < p.onset_strength - p.continue_strength_slack);
        let clear = PeriodEstimate {
            strength: 0.95,
            local_strength: 0.95,
            ..weak_frame(0.95)
        };
        // Continuing: a short window at 0.85 (≥ 0.8) carries the weak frame…
        let mut t = tracker_after(clear);
        assert!(t.prev_f0_hz() > 0.0);
        assert_eq!(t.decide(Some(weak_frame(0.85)), -20.0, true), Some(200.0));
        // …one at 0.7 does not.
        let mut t = tracker_after(clear);
        assert_eq!(t.decide(Some(weak_frame(0.7)), -20.0, true), None);
        // At an onset (the previous frame unvoiced) 0.85 does not either.
        let mut t = tracker_after(weak_frame(0.0));
        assert_eq!(t.prev_f0_hz(), 0.0);
        assert_eq!(t.decide(Some(weak_frame(0.85)), -20.0, true), None);
    }

    #[test]
    fn weak_continuing_frames_far_under_recent_speech_end_voicing() {
        let p = VoicingParams::DEFAULT;
        // Between the continuing and the onset strength, no short-window help.
        let fading = PeriodEstimate {
            strength: 0.5,
            ..weak_frame(0.5)
        };
        assert!(fading.strength >= p.onset_strength - p.continue_strength_slack);
        assert!(fading.strength < p.onset_strength - p.continue_quiet_strength_slack);
        let clear = PeriodEstimate {
            strength: 0.95,
            local_strength: 0.95,
            ..weak_frame(0.95)
        };
        // A frame at `db` after a clear voiced one at -20 dBFS (the loudest of the last second).
        let after_clear_with = |p: VoicingParams, e: PeriodEstimate, db: f32| {
            let mut t = VoicingTracker::new(p, 0.01);
            t.push_level(-20.0);
            t.decide(Some(clear), -20.0, true);
            t.push_level(db);
            t.decide(Some(e), db, true)
        };
        let after_clear = |e: PeriodEstimate, db: f32| after_clear_with(p, e, db);
        // 15 dB down the slack holds voicing, 25 dB down it does not…
        assert_eq!(after_clear(fading, -35.0), Some(200.0));
        assert_eq!(after_clear(fading, -45.0), None);
        // (which is this rule's doing: without it the frame continues)
        let without = VoicingParams {
            continue_within_db: f32::INFINITY,
            ..p
        };
        assert_eq!(after_clear_with(without, fading, -45.0), Some(200.0));
        // …there a strength near the onset's still continues it, and so does a clear short
        // window.
        let firm = PeriodEstimate {
            strength: 0.65,
            ..fading
        };
        assert_eq!(after_clear(firm, -45.0), Some(200.0));
        assert_eq!(after_clear(weak_frame(0.85), -45.0), Some(200.0));
    }

    #[test]
    fn quiet_mains_hum_never_starts_voicing_but_a_voice_there_does() {
        // A perfectly periodic frame (voiced down to 45 dB under the reference).
        let clean = |f0_hz: f32| PeriodEstimate {
            f0_hz,
            aperiodicity: 0.02,
            strength: 1.0,
            strength_at_double: 1.0,
            local_strength: 1.0,
        };
        // An onset at `db` after one earlier frame at `ref_db`, decided `prev`.
        let decide_with = |p: VoicingParams, prev: PeriodEstimate, ref_db: f32, f0_hz: f32, db: f32| {
            let mut t = VoicingTracker::new(p, 0.01);
            t.push_level(ref_db);
            t.decide(Some(prev), ref_db, true);
            t.push_level(db);
            t.decide(Some(clean(f0_hz)), db, true)
        };
        let decide = |prev: PeriodEstimate, ref_db: f32, f0_hz: f32, db: f32| {
            decide_with(VoicingParams::DEFAULT, prev, ref_db, f0_hz, db)
        };
        let unvoiced = weak_frame(0.0);
        // Nothing louder heard: 60 Hz (or 50 Hz) at -55 dBFS is hum…
        assert_eq!(decide(unvoiced, -55.0, 60.0, -55.0), None);
        assert_eq!(decide(unvoiced, -56.0, 50.0, -55.0), None);
        // …by this rule alone: without it both start voicing.
        let without = VoicingParams {
            hum_max_db: f32::NEG_INFINITY,
            ..VoicingParams::DEFAULT
        };
        assert_eq!(decide_with(without, unvoiced, -55.0, 60.0, -55.0), Some(60.0));
        assert_eq!(decide_with(without, unvoiced, -56.0, 50.0, -55.0), Some(50.0));
        // Out of the band, or louder than -45 dBFS: a voice.
        assert_eq!(decide(unvoiced, -55.0, 120.0, -55.0), Some(120.0));
        assert_eq!(decide(unvoiced, -55.0, 70.0, -55.0), Some(70.0));
        assert_eq!(decide(unvoiced, -40.0, 60.0, -40.0), Some(60.0));
        // 30 dB under speech of the last second: a quiet low voice, judged as any other.
        assert_eq!(decide(unvoiced, -25.0, 60.0, -55.0), Some(60.0));
        // Continuing voicing that falls to 60 Hz stays voiced.
        assert_eq!(decide(clean(80.0), -55.0, 60.0, -55.0), Some(60.0));
    }

    #[test]
    fn the_level_reference_forgets_a_louder_past_within_its_window() {
        // 10 ms frames, 1 s window: loud for 3 s, then 20 dB quieter.
        let mut level = WindowMax::new(100.0);
        let loud: Vec<f32> = (0..300).map(|_| level.push(-20.0)).collect();
        assert!(loud.iter().all(|&r| r == -20.0));
        let quiet: Vec<f32> = (0..300).map(|_| level.push(-40.0)).collect();
        let forgotten = quiet
            .iter()
            .position(|&r| r == -40.0)
            .expect("forgets the loud past");
        // Between one window (100 frames) and one window plus a block.
        assert!(
            (100..=115).contains(&forgotten),
            "forgot after {forgotten} frames"
        );
        assert!(quiet[..forgotten].iter().all(|&r| r == -20.0));
    }
}
