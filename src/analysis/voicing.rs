//! The voicing decision, frame by frame, from the past and (where the lookahead allows) the
//! next frame.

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
    /// long pause) the loudness reference is the hum itself. Continuing voicing is not affected,
    /// except that the weak pair (`weak_pair_within_db`) does not hold voicing on such a period.
    pub hum_band_hz: (f32, f32),
    /// See `hum_band_hz`, dBFS.
    pub hum_max_db: f32,
    /// See `hum_band_hz`, dB.
    pub hum_within_db: f32,
    /// The decision with the next frame known ([`VoicingTracker::decide`] given `next`):
    /// right after a voiced frame, a frame that fails the continuing test is still voiced
    /// when the next frame passes it and this frame reaches this strength…
    pub bridge_strength: f32,
    /// …and this aperiodicity at most, with its F0 within `bridge_octaves` of both
    /// neighbours'. A next frame that fails even these (or was not analysed) is nothing like
    /// voice, and so is one that fails the continuing test after a frame more than
    /// `continue_within_db` under the loudest recent one: the frame before it is voiced only if
    /// it continues voicing with at least the onset strength.
    pub bridge_aperiodicity: f32,
    /// See `bridge_aperiodicity`; also how close the F0 of a resumed onset must be to the
    /// next frame's.
    pub bridge_octaves: f32,
    /// Within this long after the last voiced frame (seconds), in a frame no more than
    /// `continue_within_db` under the loudest recent one, an onset that the next frame
    /// carries on (it passes the continuing test with an F0 within `bridge_octaves`) needs
    /// no strength at twice the period: voicing that broke off for a few weak frames
    /// resumes on the first clear one.
    pub resume_within_s: f32,
    /// A frame is voiced only where at least this share of its power lies under the
    /// analyzer's low-pass corner (2 kHz), the band the period detector sees (0.35; the
    /// analyzer turns the rule off, 0, under 16 kHz input, where the band above holds a
    /// voice's upper formants). A next frame under it is "nothing like voice", so the weak
    /// last frame before a sibilant is not bridged into it. In a sibilant or
    /// a voiced fricative (/z/, /ʒ/) the band above carries most of the power, and Praat, which
    /// correlates the whole band, finds no voice there even where a weak voice bar under
    /// 2 kHz is periodic.
    pub min_low_band_share: f32,
    /// An onset right before a frame that passes the onset test itself (at an F0 within
    /// `bridge_octaves`) needs this much less strength: Praat's path search starts voicing
    /// on the weaker frame before a clear one where its correlation beats the unvoiced
    /// candidate, which a causal onset test sees only with the next frame. (A leading onset
    /// that reaches the full onset strength needs no strength at twice the period either: its
    /// window's part before the voice holds most of that lag's overlap. That rule does not use
    /// this slack.)
    pub lead_strength_slack: f32,
    /// Right after a voiced frame, in a frame no more than this many dB under the loudest
    /// recent one, a frame that fails the continuing test is voiced by the bridge's test also
    /// when the next frame passes only the bridge's test (at an F0 within `bridge_octaves`),
    /// not the continuing one: weak frames in the body of a loud vowel (creak) are voice. The
    /// rule chains: each weak frame is judged with the next, so a run of weak loud frames
    /// stays voiced until a frame fails even the bridge's test. Not on a quiet mains-hum
    /// period (`hum_band_hz`).
    pub weak_pair_within_db: f32,
    /// Within `resume_within_s` of the last voiced frame, in a frame within
    /// `weak_pair_within_db` of the loudest recent one, an onset that the next frame carries on
    /// at an F0 within `bridge_octaves` of the last voiced frame's needs only the continuing
    /// thresholds, where that frame ended a contour of at least this many voiced frames, each
    /// within `bridge_octaves` of the one before: voicing that broke off for a frame or two in
    /// the body of a loud vowel resumes the contour it left. Not on a quiet mains-hum period.
    pub loud_resume_run: u32,
    /// A frame whose F0 lies more than this many octaves over the previous frame's continues
    /// voicing only where its strength at twice the period reaches `onset_double_strength` (as
    /// an onset's must) or its short centred window correlates at `continue_local_strength`
    /// (for a rise under `rise_short_window_octaves`):
    /// where a formant's ringing takes the period choice off the contour (F1 at 2.2-2.5 or
    /// 4-5 times the F0 as a nasal runs into a vowel or a vowel turns creaky), it correlates
    /// at one lag, a voice at every multiple of its period. Not for a rise to within 4 % of
    /// two or three times the previous F0: that is the period choice coming back from two or
    /// three periods (aspiration lifts those multiples), which the previous frames held.
    pub rise_double_octaves: f32,
    /// The short window's exemption from `rise_double_octaves` holds only for a rise of less
    /// than this many octaves: at four times the previous F0 or more, the short window's 2.5
    /// periods span under two thirds of one cycle of the voice, where a formant's ringing
    /// correlates (creak's F1 at 6-8 times the F0).
    pub rise_short_window_octaves: f32,
    /// The return from two or three periods exempts a rise from `rise_double_octaves` only
    /// where the contour it leaves is at most this many voiced frames long: the period choice
    /// takes two or three periods at an onset (aspiration lifts those multiples) and comes
    /// back within the first few frames, while a contour held longer is the voice's own F0,
    /// and a jump from it to twice that F0 is a formant's ringing (a nasal running into a
    /// vowel).
    pub return_run_max: u32,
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
        // speech, 2 s agrees with Praat 0.3 points more; see docs/analyzer.md, "Voicing").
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
        // On the speech-like voices (16 and 44.1 kHz, seeds 1 and 2) a bridge strength of
        // 0.2 gains creaky stretches 0.003 more, 0.4 loses 0.005 on the male speech; the
        // aperiodicity (0.7-0.9) and the F0 span (0.15-0.5 octave) move no figure by more
        // than 0.004.
        bridge_strength: 0.3,
        bridge_aperiodicity: 0.8,
        bridge_octaves: 0.25,
        // 0.1 s gains the fast glides 0.02 less; 0.3 s (and no limit) raise the low male
        // speech's false voiced over 5 % (seed 1).
        resume_within_s: 0.2,
        min_low_band_share: 0.35,
        // 0.1 (an onset strength of 0.5) gains the speech-like voices 0.012 more but agrees
        // with Praat 0.08 points less on the development speech; letting the next frame pass
        // only the continuing test instead raises false voiced to 4.7-5.0 %.
        lead_strength_slack: 0.05,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): 6 dB gains creak 0.003-0.009 and
        // changes no frame of the development speech; 3 dB gains about half as much; 10 dB
        // and 20 dB voice one and five more frames there than Praat (95.58 and 95.52 %
        // agreement against 95.60 %), and 20 dB raised the low male sentences' false voiced
        // 4.4 -> 4.8 % (seed 3, 44.1 kHz). Without the hum check a recording's opening hum
        // held voicing six frames longer (95.51 %).
        weak_pair_within_db: 6.0,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): 2, 3 and 5 measure the same on the
        // speech-like voices (creak +0.003/+0.003/+0.005, breathy on seed 2 +0.015); 5 agrees
        // with Praat on one frame of the development speech fewer. Without the contour (0 or 1)
        // breathy voice on seed 1 resumed a run an octave low (gross 2.3 -> 3.1 %, Praat's
        // frames too); without the F0 check as well, breathy and creak gained 0.003-0.019 more
        // but 0.5-0.8 point more gross errors.
        loud_resume_run: 3,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): the male sentences' gross errors 0.8 /
        // 1.6 / 1.8 / 2.1 -> 0.2 / 0.0 / 1.2 / 0.5 %, no voice's accuracy lower by more than
        // 0.001. Without the short window's exemption the glide sentences lost 0.006 (a new
        // syllable 0.55 octave up on a fast fall), without the return from two or three
        // periods breathy voice 0.002-0.003; counting four periods too keeps creaky ringings
        // at 4.1 times the F0 (the male sentences on seed 3 at 44.1 kHz 1.9 % gross).
        rise_double_octaves: 0.25,
        // `voicing_eval`: creak's gross errors on seed 2 and on seed 3 at 44.1 kHz 1.3 -> 0.3 %
        // and 2.1 -> 1.0 %, nothing lower; 1.4 (a third of the previous period) and 1.0 the same
        // but the glide sentences 0.002 lower on seed 2 (an alternating octave run after which
        // the correct frames no longer continued voicing).
        rise_short_window_octaves: 2.0,
        // `voicing_eval` (16 and 44.1 kHz, seeds 1-3): the returns that were right came after
        // contours of 1-5 frames (breathy voice's onsets at two or three periods), every one
        // after 6 or more was wrong (nasal-to-vowel ringings, offsets into a pause); the glide
        // sentences' gross errors 1.4 -> 1.0 % (seed 2) and 1.1 -> 0.8 % (seed 3, 44.1 kHz),
        // the male sentences' at 44.1 kHz 1.2 -> 0.9 %, false voiced 0.1-0.7 point lower on 17
        // voice-runs, the glide sentences 0.001-0.002 lower (a syllable at twice the F0,
        // frames at an offset that had continued from the ringing). 3 and 4 cost breathy voice
        // 0.002 (seed 1); 6 and 8 keep the false-voiced gains but not the glide sentences'.
        return_run_max: 5,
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
/// onset never uses it, except the loud resumption (`loud_resume_run`), which asks the
/// continuing test of a frame the next one carries on. Voicing does not start on a period at mains-hum frequency (45–66 Hz)
/// in a frame under `hum_max_db` (−45 dBFS) that is within `hum_within_db` (15 dB) of the
/// loudest recent frame, that is, where no louder speech was heard. Strength falls for noise
/// but not when part of the window is silent (at an onset it falls with the window's rise in
/// level, which [`PeriodEstimate::rising_strength`] divides out); aperiodicity rejects narrow-band noise (/h/,
/// fricatives near the 2 kHz low-pass) whose autocorrelation alone looks periodic.
///
/// Where the analyzer can wait one more hop, a frame is decided when the next frame's
/// estimate exists ([`VoicingTracker::decide`] given `next`), which Praat's path search gets
/// from the whole track: a weak frame between voiced ones is voiced (in a frame within 6 dB
/// of the loudest recent one, a run of them), voicing that broke off resumes on the first
/// clear frame without the test at twice the period (in a loud frame, on the first frame that
/// passes the continuing test at the steady contour's F0), an onset just under
/// the onset strength before a frame that starts voicing by itself leads it (and one that
/// reaches the onset strength does without the test at twice the period), and a weak
/// continuing frame (or a lone onset) followed by a frame that is nothing like voice is not.
/// A frame with less than `min_low_band_share` (0.35) of its power under the analyzer's
/// low-pass corner (a sibilant, a voiced fricative) is never voiced; the rule is off under
/// 16 kHz input.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VoicingTracker {
    params: VoicingParams,
    /// The previous frame's F0, 0 when it was unvoiced.
    prev_f0_hz: f32,
    /// Frames decided since the last voiced frame (0: the previous frame was voiced).
    since_voiced: u32,
    /// The F0 of the last voiced frame (0 before any).
    last_voiced_f0_hz: f32,
    /// The F0 of the last frame the rise off the contour ([`Self::rose_off_contour`]) left
    /// unvoiced, followed by the unvoiced frames since at a close F0 as weak at twice their
    /// period (0 when none: voiced since, or voicing broke off otherwise).
    refused_rise_f0_hz: f32,
    /// Voiced frames in a row up to the last voiced one, each within `bridge_octaves` of the
    /// one before (the contour that `loud_resume_run` asks of a resumption).
    voiced_run: u32,
    /// `resume_within_s` in frames.
    resume_frames: u32,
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
            since_voiced: u32::MAX,
            last_voiced_f0_hz: 0.0,
            refused_rise_f0_hz: 0.0,
            voiced_run: 0,
            resume_frames: (params.resume_within_s / hop_s).round() as u32,
            level: WindowMax::new(params.level_window_s / hop_s),
            level_ref_db: f32::NEG_INFINITY,
        }
    }

    pub(crate) fn reset(&mut self) {
        self.prev_f0_hz = 0.0;
        self.since_voiced = u32::MAX;
        self.last_voiced_f0_hz = 0.0;
        self.refused_rise_f0_hz = 0.0;
        self.voiced_run = 0;
        self.level_ref_db = f32::NEG_INFINITY;
        self.level = WindowMax::new(self.level.block_frames as f32 * (LEVEL_BLOCKS - 1) as f32);
    }

    /// Whether [`Self::observe`]'s `low_band_share` is read (`min_low_band_share` is over 0).
    pub(crate) fn asks_low_band_share(&self) -> bool {
        self.params.min_low_band_share > 0.0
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

    /// What [`Self::decide`] needs of the frame whose level was pushed last: its estimate
    /// (`None` when the frame was not analysed: silent, invalid or too quiet), its level and
    /// whether the estimate's F0 lies in range.
    pub(crate) fn observe(
        &self,
        est: Option<PeriodEstimate>,
        rms_db: f32,
        in_range: bool,
        low_band_share: f32,
    ) -> Observation {
        Observation {
            est,
            rms_db,
            in_range,
            low_band_share,
            level_ref_db: self.level_ref_db,
            free: None,
        }
    }

    /// The F0 that `frame` gets from the past alone (the previous decision), without
    /// deciding it: `Some(f0)` when it passes, and does not rise off the contour
    /// ([`Self::rose_off_contour`], as in [`Self::decide`]; a ringing that the decision
    /// will not voice is no contour for the next frame's period choice to follow).
    pub(crate) fn provisional(&self, frame: &Observation) -> Option<f32> {
        let continuing = self.prev_f0_hz > 0.0;
        frame
            .est
            .filter(|e| self.passes(frame, e, continuing, Relax::Off) && !self.rose_off_contour(e))
            .map(|e| e.f0_hz)
    }

    /// Decides `frame` (the frame after the one decided last); `Some(f0)` when voiced.
    ///
    /// Without `next` the decision takes the past alone. With `next` (the following frame,
    /// observed since) it also asks whether the next frame carries the voicing on: a weak
    /// frame between voiced ones is voiced (`bridge_*`; in a loud frame also before a next
    /// frame as weak, `weak_pair_within_db`), so is an onset shortly after
    /// voicing broke off that lacks only the strength at twice the period
    /// (`resume_within_s`), or in a loud frame one that resumes a steady contour at its F0
    /// with only the continuing thresholds (`loud_resume_run`), and a frame followed by one
    /// that is nothing like voice is voiced
    /// only if it continues voicing with at least the onset strength (a tail of weak frames
    /// into a pause, a one-frame blip); an onset up to `lead_strength_slack` under the onset
    /// strength is voiced before a next frame that starts voicing by itself at a close F0, and
    /// one that reaches the onset strength is voiced there without the strength at twice the
    /// period.
    #[inline]
    pub(crate) fn decide(&mut self, frame: &Observation, next: Option<&Observation>) -> Option<f32> {
        let continuing = self.prev_f0_hz > 0.0;
        let f0 = frame
            .est
            .filter(|e| match next {
                None => self.passes(frame, e, continuing, Relax::Off),
                Some(next) => self.passes_with_next(frame, e, next),
            })
            .filter(|e| !self.rose_off_contour(e))
            .map(|e| e.f0_hz);
        // The rise the rule refused, and the unvoiced frames that continue it (read before
        // `prev_f0_hz` moves on).
        self.refused_rise_f0_hz = match (f0, frame.est) {
            (None, Some(e)) if self.rose_off_contour(&e) || self.along_refused_rise(&e) => e.f0_hz,
            _ => 0.0,
        };
        if let Some(f) = f0 {
            let steady =
                self.prev_f0_hz > 0.0 && (f / self.prev_f0_hz).log2().abs() <= self.params.bridge_octaves;
            self.voiced_run = if steady {
                self.voiced_run.saturating_add(1)
            } else {
                1
            };
            self.last_voiced_f0_hz = f;
        }
        self.prev_f0_hz = f0.unwrap_or(0.0);
        self.since_voiced = if f0.is_some() {
            0
        } else {
            self.since_voiced.saturating_add(1)
        };
        f0
    }

    /// [`Self::decide`]'s test with the next frame known.
    fn passes_with_next(&self, frame: &Observation, e: &PeriodEstimate, next: &Observation) -> bool {
        let p = &self.params;
        let continuing = self.prev_f0_hz > 0.0;
        let close = |a: f32, b: f32| (a / b).log2().abs() <= p.bridge_octaves;
        let next_est = next.est.filter(|n| n.f0_hz > 0.0);
        // The next frame would pass after a voiced frame, close to this frame's F0…
        let carried =
            next_est.is_some_and(|n| close(e.f0_hz, n.f0_hz) && self.passes(next, &n, true, Relax::Off));
        // …or it is nothing like voice: not even a bridge's, or in a frame far under the
        // loudest recent one (an offset decaying into a pause), not a continuing frame's.
        let quiet = frame.rms_db < frame.level_ref_db - p.continue_within_db;
        // Either estimate of the next frame: the contour's choice, or the choice's own pick
        // where the contour's step moved it (voice or not does not depend on the contour).
        let like_voice = |n: &PeriodEstimate| {
            n.f0_hz > 0.0
                && self.passes(next, n, true, Relax::Bridge)
                && (!quiet || self.passes(next, n, true, Relax::Off))
        };
        let like = next_est.is_some_and(|n| like_voice(&n)) || next.free.is_some_and(|n| like_voice(&n));
        if self.passes(frame, e, continuing, Relax::Off) {
            return like || (continuing && e.strength >= p.onset_strength);
        }
        // Within `weak_pair_within_db` of the loudest recent frame: the body of a vowel.
        let loud = frame.rms_db >= frame.level_ref_db - p.weak_pair_within_db;
        if continuing {
            // In a loud frame a next frame that passes the bridge's test at a close F0 carries
            // this one too: creak's alternating cycles hold its full-window correlation at
            // 0.3-0.45 for two frames in a row in the body of a vowel, where an offset into a
            // pause has fallen further. Not on a quiet mains-hum period, where no louder speech
            // has been heard.
            let weak_pair = || {
                loud && !self.hum(frame, e)
                    && next_est.is_some_and(|n| {
                        close(e.f0_hz, n.f0_hz) && self.passes(next, &n, true, Relax::Bridge)
                    })
            };
            (carried || weak_pair())
                && close(e.f0_hz, self.prev_f0_hz)
                && self.passes(frame, e, true, Relax::Bridge)
        } else {
            let near_loudest = frame.rms_db >= frame.level_ref_db - p.continue_within_db;
            // Not along a rise the rule off the contour just refused for want of the strength at
            // twice its period, which the resumption waives: F1's ringing at twice a fast glide's
            // F0 (`voicing_eval`, fast glides, seed 2, 6.49-6.51 s: 366, 370, 401 Hz after a
            // 161 Hz contour, 0.44-0.49 at twice the lag).
            let resumed = carried
                && near_loudest
                && self.since_voiced <= self.resume_frames
                && !self.along_refused_rise(e)
                && self.passes(frame, e, false, Relax::Resume);
            // In a loud frame, voicing that broke off for a frame or two in the body of a
            // vowel resumes its contour at the continuing thresholds: at an F0 within
            // `bridge_octaves` of the last voiced frame's, where that frame ended a contour of
            // `loud_resume_run` voiced frames (creak's weak frames, 0.45-0.55, between clear ones).
            let loud_resumed = || {
                carried
                    && loud
                    && !self.hum(frame, e)
                    && self.since_voiced <= self.resume_frames
                    && self.voiced_run >= p.loud_resume_run
                    && close(e.f0_hz, self.last_voiced_f0_hz)
                    && self.passes(frame, e, true, Relax::Off)
            };
            // The next frame starts voicing by itself: this one may lead it with less strength,
            // or with the onset strength and no strength at twice the period (at an onset the
            // window's part before the voice holds most of twice the period's overlap; the
            // next frame's window shows the multiples).
            let leads = || {
                next_est.is_some_and(|n| close(e.f0_hz, n.f0_hz) && self.passes(next, &n, false, Relax::Off))
                    && (self.passes(frame, e, false, Relax::Lead)
                        || self.passes(frame, e, false, Relax::Resume))
            };
            resumed || loud_resumed() || leads()
        }
    }

    /// Whether estimate `e` of `frame` is voice: after a voiced frame (`continuing`) by the
    /// continuing thresholds, else by the onset's; `relax` loosens them.
    fn passes(&self, frame: &Observation, e: &PeriodEstimate, continuing: bool, relax: Relax) -> bool {
        let p = &self.params;
        let (rms_db, level_ref_db) = (frame.rms_db, frame.level_ref_db);
        let near_loudest = rms_db >= level_ref_db - p.continue_within_db;
        let (mut strength, mut aperiodicity, mut double) = if continuing {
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
        match relax {
            Relax::Off => {}
            Relax::Bridge => {
                strength = p.bridge_strength;
                aperiodicity = p.bridge_aperiodicity;
            }
            Relax::Resume => double = 0.0,
            Relax::Lead => strength -= p.lead_strength_slack,
        }
        let clear = ((e.strength - CLEAR_STRENGTH) / (1.0 - CLEAR_STRENGTH)).clamp(0.0, 1.0);
        let loud_enough = rms_db > level_ref_db - p.relative_silence_db - p.clear_extra_db * clear;
        // While voicing continues, a frame whose short centred window correlates clearly at
        // the period passes the strength test even where the full window's correlation has
        // fallen (a fast glide smears it). At an onset, the strength with the window's rise in level divided out counts too
        // (a voice's ramp lowers a low voice's correlation at its long lag), but only with the
        // strength at twice the period, whichever rule waives that: a window whose later part
        // alone holds a voice is no evidence of it without its multiples. (Where twice the
        // period lies past the longest lag, an F0 under twice the floor, that strength is 1
        // and the check passes: there the cap on the rise's factor is the guard.)
        let strong = e.strength >= strength
            || (continuing && e.local_strength >= p.continue_local_strength)
            || (!continuing
                && e.rising_strength >= strength
                && e.strength_at_double >= p.onset_double_strength);
        // An onset on a quiet mains-hum period is hum, not voice.
        let hum = !continuing && self.hum(frame, e);
        frame.in_range
            && frame.low_band_share >= p.min_low_band_share
            && !hum
            && loud_enough
            && strong
            && e.aperiodicity <= aperiodicity
            && e.strength_at_double >= double
    }
}

impl VoicingTracker {
    /// Whether `e` continues voicing at an F0 more than `rise_double_octaves` over the previous
    /// frame's, no return from two or three periods (after a contour of at most
    /// `return_run_max` frames), without the strength at twice its period
    /// that an onset needs or (under `rise_short_window_octaves`) a clear short window.
    fn rose_off_contour(&self, e: &PeriodEstimate) -> bool {
        let p = &self.params;
        // The cheap tests first: most voiced frames correlate at twice their period.
        if self.prev_f0_hz <= 0.0 || e.strength_at_double >= p.onset_double_strength {
            return false;
        }
        let ratio = e.f0_hz / self.prev_f0_hz;
        let octaves = ratio.log2();
        let clear_short =
            e.local_strength >= p.continue_local_strength && octaves < p.rise_short_window_octaves;
        let k = ratio.round();
        let back_from_multiple =
            (2.0..=3.0).contains(&k) && (ratio - k).abs() <= 0.04 * k && self.voiced_run <= p.return_run_max;
        octaves > p.rise_double_octaves && !back_from_multiple && !clear_short
    }

    /// Whether `e`, an onset, continues the rise last refused (`refused_rise_f0_hz`): within
    /// `bridge_octaves` of its F0, without an onset's strength at twice its period.
    fn along_refused_rise(&self, e: &PeriodEstimate) -> bool {
        let p = &self.params;
        self.prev_f0_hz <= 0.0
            && self.refused_rise_f0_hz > 0.0
            && e.strength_at_double < p.onset_double_strength
            && (e.f0_hz / self.refused_rise_f0_hz).log2().abs() <= p.bridge_octaves
    }

    /// Whether estimate `e` of `frame` lies on a mains-hum period where no louder speech has
    /// been heard: `hum_band_hz`, in a frame under `hum_max_db` within `hum_within_db` of the
    /// loudest recent frame.
    fn hum(&self, frame: &Observation, e: &PeriodEstimate) -> bool {
        let p = &self.params;
        frame.rms_db < p.hum_max_db
            && frame.rms_db > frame.level_ref_db - p.hum_within_db
            && e.f0_hz >= p.hum_band_hz.0
            && e.f0_hz <= p.hum_band_hz.1
    }
}

/// One frame as [`VoicingTracker::decide`] takes it: its estimate, level and range check, and
/// the loudness reference as of that frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Observation {
    est: Option<PeriodEstimate>,
    rms_db: f32,
    in_range: bool,
    /// The share of the frame's power under the low-pass corner (1 when not analysed).
    low_band_share: f32,
    level_ref_db: f32,
    /// The estimate at the period choice's own pick where the contour's step moved it
    /// ([`super::pitch::PeriodDetector::free_estimate`]; `None` where it did not).
    free: Option<PeriodEstimate>,
}

impl Observation {
    /// The same frame with the estimate at the choice's own pick where the contour's step
    /// moved it.
    pub(crate) fn with_free(self, free: Option<PeriodEstimate>) -> Self {
        Self { free, ..self }
    }

    /// The estimate's F0, 0 when the frame was not analysed.
    pub(crate) fn f0_hz(&self) -> f32 {
        self.est.map_or(0.0, |e| e.f0_hz)
    }

    /// The same frame with its estimate's F0 replaced (the period choice's with the next frame
    /// known) and its range check redone; unchanged when the frame was not analysed.
    pub(crate) fn with_f0(self, f0_hz: f32, in_range: bool) -> Self {
        Self {
            est: self.est.map(|e| PeriodEstimate { f0_hz, ..e }),
            in_range,
            ..self
        }
    }
}

/// Which loosened thresholds [`VoicingTracker::passes`] applies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Relax {
    /// The thresholds as they are.
    Off,
    /// `bridge_*` (after a voiced frame): a weak frame between voiced ones.
    Bridge,
    /// No strength needed at twice the period (at an onset: `resume_within_s`, or a lead that
    /// reaches the onset strength).
    Resume,
    /// `lead_strength_slack` (at an onset before a frame that passes the onset test).
    Lead,
}

#[cfg(test)]
mod tests;
