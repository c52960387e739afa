//! Audio-only mode: visemes from the live audio alone, for microphones (no phonemes).
//!
//! Per 10 ms hop, a 25 ms window of the input goes through pre-emphasis, a Hamming window, a
//! `realfft` power spectrum, a 26-band mel filterbank (100–7600 Hz), log and DCT: MFCC c1…c12
//! (c0 dropped), plus the frame's level relative to a running speech level. The cepstra are
//! normalised by a causal running mean over the last ~3 s of speech (per-speaker cepstral mean
//! normalisation). Frames `t−4, t−2, t, t+2, t+4` are stacked (65 values). A small classifier
//! (the [`Profiles`]: three perceptrons with one hidden layer of 128 ReLU units and a softmax,
//! their posteriors averaged) scores 12 profiled visemes (MMM, AAA, AHH, Schwa, EHH, IEE, OHH,
//! UUU, FFF, TH, SSS, SSH); the posteriors are averaged over frames `t−6 … t+3` (widened by
//! `lookahead_frames` on both sides), and frames quieter than the speech level by 30 dB (or
//! below −65 dBFS) are rest. The jaw follows the level; the viseme sources are the posteriors.
//!
//! **Delay**: frame `k` describes the audio centred at `k · 10 ms` and is emitted once the input
//! reaches `k · 10 ms + `[`AudioOnly::delay_s`] (half a window, the stacked context and the
//! smoothing lookahead: 12.5 + 40 + 30 = 82.5 ms by default, plus 10 ms per
//! `lookahead_frames`), like OVRLipSync's `frameDelay`. A session that wants
//! the mouth in sync with playback delays the audio by the same amount, or accepts the lag.
//!
//! [`CoarseClass`] groups visemes into the mouth classes the accuracy is measured on (closed,
//! open, rounded, spread, fricative, and rest).
//!
//! # Threads and real-time safety
//! [`AudioOnly::new`] allocates everything (FFT plan, buffers, the frame ring).
//! [`AudioOnly::process`], [`AudioOnly::sources_at`], [`AudioOnly::latest`] and
//! [`AudioOnly::reset`] never allocate, lock, log or panic, on any input (NaN, infinities,
//! silence, clipping): `process` is real-time safe and may run on the audio thread. An
//! [`AudioOnly`] is `Send` and driven by one thread at a time (`&mut self`); to read the
//! sources from another thread, copy them out of `on_frame` into your own hand-off (e.g. the
//! session's triple buffer). [`Profiles`] are plain data (`Send + Sync`); [`Profiles::calibrate`]
//! (and the trainer, `lipsync_tools::train::fit`) allocate and belong on a loading or worker
//! thread.

mod features;
#[cfg(feature = "pocketsphinx")]
pub(crate) mod fusion;
mod mlp;
mod profiles;

use std::fmt;
use std::ops::RangeInclusive;

pub use profiles::{Label, LabelledRecording, Profiles, PROFILED, PROFILE_COUNT};

use crate::rig::SOURCE_COUNT;
use crate::viseme::Viseme;
use features::FrontEnd;

/// Hop between frames, seconds.
pub const HOP_S: f32 = 0.010;
/// Analysis window, seconds.
pub const WINDOW_S: f32 = 0.025;
/// Sample rates accepted.
pub const SAMPLE_RATE_RANGE: RangeInclusive<u32> = 8_000..=192_000;
/// Largest [`AudioOnlyConfig::lookahead_frames`].
pub const MAX_LOOKAHEAD_FRAMES: usize = 8;
/// Frames kept for [`AudioOnly::sources_at`] (1.28 s).
pub const HISTORY_FRAMES: usize = 128;

/// Coarse mouth classes: what the mouth visibly does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CoarseClass {
    /// Silence: mouth at rest (visually closed).
    Rest,
    /// Lips closed: MMM (p b m).
    Closed,
    /// Jaw open: AAA, AHH, Schwa.
    Open,
    /// Lips rounded: OHH, UUU.
    Rounded,
    /// Lips spread: IEE, EHH.
    Spread,
    /// Lips or teeth narrowed for frication: FFF, TH, SSS, SSH.
    Fricative,
}

impl CoarseClass {
    /// Every class.
    pub const ALL: [CoarseClass; 6] = [
        CoarseClass::Rest,
        CoarseClass::Closed,
        CoarseClass::Open,
        CoarseClass::Rounded,
        CoarseClass::Spread,
        CoarseClass::Fricative,
    ];

    /// Lower-case name: `rest closed open rounded spread fricative`.
    pub const fn name(self) -> &'static str {
        match self {
            CoarseClass::Rest => "rest",
            CoarseClass::Closed => "closed",
            CoarseClass::Open => "open",
            CoarseClass::Rounded => "rounded",
            CoarseClass::Spread => "spread",
            CoarseClass::Fricative => "fricative",
        }
    }

    /// The class of a viseme; `None` for the tongue-only visemes (TTT, GK, L, N, RRR).
    pub const fn of(v: Viseme) -> Option<CoarseClass> {
        match v {
            Viseme::Rest => Some(CoarseClass::Rest),
            Viseme::Mmm => Some(CoarseClass::Closed),
            Viseme::Aaa | Viseme::Ahh | Viseme::Schwa => Some(CoarseClass::Open),
            Viseme::Ohh | Viseme::Uuu => Some(CoarseClass::Rounded),
            Viseme::Iee | Viseme::Ehh => Some(CoarseClass::Spread),
            Viseme::Fff | Viseme::Th | Viseme::Sss | Viseme::Ssh => Some(CoarseClass::Fricative),
            Viseme::Ttt | Viseme::Gk | Viseme::L | Viseme::N | Viseme::Rrr => None,
        }
    }

    /// The coarse class of a source vector (e.g. one frame of the phoneme-driven
    /// [`bake`](crate::bake::bake) output): the class whose strongest viseme is strongest,
    /// tongue-only visemes and the `Rest` viseme (the model's complement of the others)
    /// ignored; `Rest` when that weight is below `floor`.
    pub fn of_sources(sources: &[f32; SOURCE_COUNT], floor: f32) -> CoarseClass {
        let mut best = (CoarseClass::Rest, f32::NEG_INFINITY);
        for v in Viseme::ALL {
            if let Some(c) = CoarseClass::of(v) {
                let w = sources[v.index()];
                if c != CoarseClass::Rest && w > best.1 {
                    best = (c, w);
                }
            }
        }
        if best.1.is_nan() || best.1 < floor {
            CoarseClass::Rest
        } else {
            best.0
        }
    }

    /// The visible mouth: `Rest` counts as `Closed` (the five-class comparison).
    pub const fn mouth(self) -> CoarseClass {
        match self {
            CoarseClass::Rest => CoarseClass::Closed,
            c => c,
        }
    }
}

impl fmt::Display for CoarseClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why an [`AudioOnly`] or a [`Profiles`] could not be made.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum AudioOnlyError {
    /// The sample rate is outside [`SAMPLE_RATE_RANGE`].
    SampleRate(u32),
    /// A configuration value is out of range.
    Config {
        /// The field, e.g. `temperature`.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// What it must be, as text.
        expected: &'static str,
    },
    /// Profiles are invalid.
    Profiles(ProfilesProblem),
    /// Fitting or calibration found nothing usable.
    Calibration(CalibrationProblem),
}

/// What is wrong with a set of [`Profiles`].
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ProfilesProblem {
    /// The text is not profiles JSON.
    Malformed,
    /// The JSON was saved by another audio-only model (its `format` string): calibrate again.
    OtherModel {
        /// The format the JSON declares.
        format: String,
    },
    /// An array has the wrong length.
    WrongLength,
    /// Not 1–8 networks.
    NetworkCount(usize),
    /// A classifier of the wrong shape or with a non-finite weight.
    NetworkShape,
    /// A non-finite number outside the networks.
    NonFinite,
}

impl fmt::Display for ProfilesProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProfilesProblem::Malformed => f.write_str("malformed profiles JSON"),
            ProfilesProblem::OtherModel { format } => write!(
                f,
                "profiles JSON is for another audio-only model ({format:?}); calibrate again"
            ),
            ProfilesProblem::WrongLength => f.write_str("profiles JSON has arrays of the wrong length"),
            ProfilesProblem::NetworkCount(n) => write!(f, "profiles need 1–8 networks, not {n}"),
            ProfilesProblem::NetworkShape => {
                f.write_str("profiles have a classifier of the wrong shape or a non-finite weight")
            }
            ProfilesProblem::NonFinite => f.write_str("profiles contain a non-finite number"),
        }
    }
}

/// Why fitting or calibrating found nothing usable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CalibrationProblem {
    /// No frame of the recordings is speech.
    NoSpeech,
    /// No speech frame carries a label.
    NoLabelledSpeech,
    /// Fewer labelled speech frames than fitting needs.
    TooFewFrames {
        /// Labelled speech frames found.
        found: usize,
        /// The least fitting needs.
        needed: usize,
    },
}

impl fmt::Display for CalibrationProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CalibrationProblem::NoSpeech => f.write_str("no speech in the recordings"),
            CalibrationProblem::NoLabelledSpeech => {
                f.write_str("no labelled speech frames in the calibration recording")
            }
            CalibrationProblem::TooFewFrames { found, needed } => {
                write!(
                    f,
                    "too few labelled speech frames ({found}; at least {needed} needed)"
                )
            }
        }
    }
}

impl fmt::Display for AudioOnlyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AudioOnlyError::SampleRate(r) => write!(f, "sample rate {r} Hz is outside 8000–192000"),
            AudioOnlyError::Config {
                parameter,
                value,
                expected,
            } => write!(f, "{parameter} = {value} must be {expected}"),
            AudioOnlyError::Profiles(p) => p.fmt(f),
            AudioOnlyError::Calibration(c) => c.fmt(f),
        }
    }
}

impl std::error::Error for AudioOnlyError {}

/// Settings of [`AudioOnly`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct AudioOnlyConfig {
    /// Input sample rate, 8–192 kHz. Profiles are fitted at 16 kHz and use 100–7600 Hz, so any
    /// rate ≥ 16 kHz sees the same features; at 8–15 kHz the top bands are missing.
    pub sample_rate: u32,
    /// Extra frames of posterior smoothing (0–[`MAX_LOOKAHEAD_FRAMES`]), on top of the built-in
    /// window (6 frames back, 3 ahead); widens it on both sides, each frame adds 10 ms to the
    /// delay. Default 0.
    pub lookahead_frames: usize,
    /// Softmax temperature on the classifier's scores (> 0; higher is softer). Default 1 (the
    /// posteriors as trained).
    pub temperature: f32,
    /// Extra weight of the class priors added to the scores (≥ 0). The classifier already
    /// carries the training priors; more favours the frequent visemes. Default 0.
    pub prior_weight: f32,
    /// The mouth-shape profiles.
    pub profiles: Profiles,
}

impl Default for AudioOnlyConfig {
    fn default() -> Self {
        AudioOnlyConfig {
            sample_rate: 16_000,
            lookahead_frames: 0,
            temperature: 1.0,
            prior_weight: 0.0,
            profiles: Profiles::default(),
        }
    }
}

impl AudioOnlyConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), AudioOnlyError> {
        if !SAMPLE_RATE_RANGE.contains(&self.sample_rate) {
            return Err(AudioOnlyError::SampleRate(self.sample_rate));
        }
        if self.lookahead_frames > MAX_LOOKAHEAD_FRAMES {
            return Err(AudioOnlyError::Config {
                parameter: "lookahead_frames",
                value: self.lookahead_frames as f64,
                expected: "at most 8",
            });
        }
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return Err(AudioOnlyError::Config {
                parameter: "temperature",
                value: f64::from(self.temperature),
                expected: "finite and > 0",
            });
        }
        if !(self.prior_weight.is_finite() && self.prior_weight >= 0.0) {
            return Err(AudioOnlyError::Config {
                parameter: "prior_weight",
                value: f64::from(self.prior_weight),
                expected: "finite and >= 0",
            });
        }
        self.profiles.validate()
    }
}

/// One estimated frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AudioOnlyFrame {
    /// Frame number; frame `k` describes the audio centred at `k · 10 ms`.
    pub index: u64,
    /// `index · 10 ms`, on the input clock (seconds from the first sample processed).
    pub time_s: f64,
    /// The dominant coarse mouth class.
    pub class: CoarseClass,
    /// The dominant viseme (`Rest` in silence).
    pub viseme: Viseme,
    /// Probability per coarse class, in [`CoarseClass::ALL`] order (sums to 1).
    pub class_probs: [f32; 6],
    /// Source weights (18 visemes, jaw, lip) for [`Rig::apply`](crate::rig::Rig::apply).
    pub sources: [f32; SOURCE_COUNT],
    /// RMS of the frame's window, dBFS.
    pub rms_db: f32,
    /// The running speech level, dBFS.
    pub level_db: f32,
}

/// Built-in posterior smoothing: frames after the output frame (each adds 10 ms of delay) …
pub(crate) const SMOOTH_AHEAD: usize = 3;
/// … and before it (free: already analysed). [`AudioOnlyConfig::lookahead_frames`] widens both.
pub(crate) const SMOOTH_BACK: usize = 6;
const RING: usize = SMOOTH_BACK + SMOOTH_AHEAD + 2 * MAX_LOOKAHEAD_FRAMES + 1;

/// The audio-only estimator. See the [module docs](self) for the method, delay and threads.
pub struct AudioOnly {
    config: AudioOnlyConfig,
    front: FrontEnd,
    delay_s: f64,
    /// Smoothing ring: per frame, posteriors of the profiled visemes then silence; plus level info.
    post: [[f32; PROFILE_COUNT + 1]; RING],
    levels: [(f32, f32); RING],
    produced: u64,
    track: SourceTrack,
    latest: Option<AudioOnlyFrame>,
    /// Input samples fed (the clock [`AudioOnly::flush_into`] pads from).
    samples: u64,
}

/// The last [`HISTORY_FRAMES`] emitted source vectors, for [`SourceTrack::sources_at`] on any
/// thread that holds a copy (the worker's hand-off). Copying one into another of the same kind
/// never allocates.
#[derive(Clone, Debug)]
pub struct SourceTrack {
    history: Box<[(f64, [f32; SOURCE_COUNT])]>,
    emitted: u64,
}

impl SourceTrack {
    fn new() -> Self {
        Self {
            history: vec![(0.0, rest_sources()); HISTORY_FRAMES].into_boxed_slice(),
            emitted: 0,
        }
    }

    /// Copies `other` into this track. No allocation.
    pub fn copy_from(&mut self, other: &SourceTrack) {
        self.history.copy_from_slice(&other.history);
        self.emitted = other.emitted;
    }

    /// Frames emitted so far.
    pub fn emitted(&self) -> u64 {
        self.emitted
    }

    /// Source weights at input-clock time `t_s`, interpolated linearly between the two
    /// emitted frames around it; the newest frame for later times, the oldest kept frame
    /// ([`HISTORY_FRAMES`] back) for earlier ones, rest before any frame. Never allocates.
    pub fn sources_at(&self, t_s: f64) -> [f32; SOURCE_COUNT] {
        if self.emitted == 0 {
            return rest_sources();
        }
        let newest = self.emitted - 1;
        let oldest = self.emitted.saturating_sub(HISTORY_FRAMES as u64);
        let pos = if t_s.is_finite() {
            t_s / f64::from(HOP_S)
        } else {
            newest as f64
        };
        let pos = pos.clamp(oldest as f64, newest as f64);
        let i0 = pos.floor() as u64;
        let i1 = (i0 + 1).min(newest);
        let a = (pos - i0 as f64) as f32;
        let s0 = &self.history[(i0 % HISTORY_FRAMES as u64) as usize].1;
        let s1 = &self.history[(i1 % HISTORY_FRAMES as u64) as usize].1;
        let mut out = [0.0f32; SOURCE_COUNT];
        for ((o, x), y) in out.iter_mut().zip(s0).zip(s1) {
            *o = x + a * (y - x);
        }
        out
    }
}

impl fmt::Debug for AudioOnly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("AudioOnly")
            .field("config", &self.config)
            .field("delay_s", &self.delay_s)
            .field("emitted", &self.track.emitted)
            .finish_non_exhaustive()
    }
}

fn rest_sources() -> [f32; SOURCE_COUNT] {
    let mut s = [0.0; SOURCE_COUNT];
    s[Viseme::Rest.index()] = 1.0;
    s
}

impl AudioOnly {
    /// Builds the estimator; allocates everything it will use.
    ///
    /// # Errors
    /// [`AudioOnlyError`] for an invalid configuration.
    pub fn new(config: AudioOnlyConfig) -> Result<AudioOnly, AudioOnlyError> {
        config.validate()?;
        let front = FrontEnd::new(
            config.sample_rate,
            WINDOW_S,
            HOP_S,
            &config.profiles.cepstral_mean,
            config.profiles.level_db,
        );
        let delay_s = front.lookahead_s(config.sample_rate, HOP_S)
            + (SMOOTH_AHEAD + config.lookahead_frames) as f64 * f64::from(HOP_S);
        Ok(AudioOnly {
            front,
            delay_s,
            post: [[0.0; PROFILE_COUNT + 1]; RING],
            levels: [(-120.0, 0.0); RING],
            produced: 0,
            track: SourceTrack::new(),
            latest: None,
            samples: 0,
            config,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &AudioOnlyConfig {
        &self.config
    }

    /// Declared delay: frame `k` (centred at `k · 10 ms`) is emitted once the input reaches
    /// `k · 10 ms + delay_s()`. Half the window, the 40 ms stacked context, and
    /// `(3 + lookahead_frames) · 10 ms` of smoothing lookahead.
    pub fn delay_s(&self) -> f64 {
        self.delay_s
    }

    /// Forgets all input (the profiles and configuration stay). Never allocates.
    pub fn reset(&mut self) {
        self.front
            .reset(&self.config.profiles.cepstral_mean, self.config.profiles.level_db);
        self.produced = 0;
        self.track.emitted = 0;
        self.latest = None;
        self.samples = 0;
    }

    /// Copies `other`'s running state into this estimator, which must have been made with the
    /// same configuration. No allocation.
    pub fn copy_state_from(&mut self, other: &AudioOnly) {
        self.front.copy_state_from(&other.front);
        self.post = other.post;
        self.levels = other.levels;
        self.produced = other.produced;
        self.track.copy_from(&other.track);
        self.latest = other.latest;
        self.samples = other.samples;
    }

    /// Ends the input so far without ending the stream: `scratch` (an estimator made with the
    /// same configuration) takes this one's state and is fed silence until every frame up to
    /// the end of the input is emitted. Sample `scratch` for the end of the utterance; this
    /// estimator continues unchanged when more audio comes. No allocation.
    pub fn flush_into(&self, scratch: &mut AudioOnly) {
        scratch.copy_state_from(self);
        let end_frame =
            (self.samples as f64 / (f64::from(self.config.sample_rate) * f64::from(HOP_S))).floor() as u64;
        let zeros = [0.0f32; 64];
        // Bounded: the delay plus a window is well under a second of silence.
        let limit = (f64::from(self.config.sample_rate) * (self.delay_s + 0.1)).ceil() as u64 + 64;
        let mut fed = 0u64;
        while scratch.track.emitted <= end_frame && fed < limit {
            scratch.process(&zeros, |_| {});
            fed += zeros.len() as u64;
        }
        // The padding is not input: the clock stays at the end of the real audio.
        scratch.samples = self.samples;
    }

    /// Input samples fed so far.
    pub fn samples_seen(&self) -> u64 {
        self.samples
    }

    /// The emitted source vectors.
    pub fn track(&self) -> &SourceTrack {
        &self.track
    }

    /// Feeds mono samples (any block size, also 0 or 1); calls `on_frame` for each frame that
    /// completes. Real-time safe: never allocates, locks or panics; non-finite samples count
    /// as 0 and samples are clamped to ±4.
    pub fn process(&mut self, mono: &[f32], mut on_frame: impl FnMut(&AudioOnlyFrame)) {
        self.samples += mono.len() as u64;
        for &x in mono {
            if let Some(f) = self.front.push(x, true) {
                self.analysed(&f, &mut on_frame);
            }
        }
    }

    /// Downmixes interleaved samples (`channels` ≥ 1) and feeds them. Real-time safe.
    pub fn process_interleaved(
        &mut self,
        block: &[f32],
        channels: usize,
        mut on_frame: impl FnMut(&AudioOnlyFrame),
    ) {
        let channels = channels.max(1);
        let scale = 1.0 / channels as f32;
        self.samples += (block.len() / channels) as u64;
        for frame in block.chunks_exact(channels) {
            let x = frame.iter().sum::<f32>() * scale;
            if let Some(f) = self.front.push(x, true) {
                self.analysed(&f, &mut on_frame);
            }
        }
    }

    fn analysed(&mut self, f: &features::Features, on_frame: &mut impl FnMut(&AudioOnlyFrame)) {
        let slot = (self.produced % RING as u64) as usize;
        let p = &mut self.post[slot];
        if f.speech {
            let mut post = [0.0f32; PROFILE_COUNT];
            let profiles = &self.config.profiles;
            profiles.posteriors(
                &f.normalised,
                self.config.temperature,
                self.config.prior_weight,
                &mut post,
            );
            p[..PROFILE_COUNT].copy_from_slice(&post);
            p[PROFILE_COUNT] = 0.0;
        } else {
            p.iter_mut().for_each(|v| *v = 0.0);
            p[PROFILE_COUNT] = 1.0;
        }
        self.levels[slot] = (f.rms_db, f.level_db);
        self.produced += 1;
        let extra = self.config.lookahead_frames as u64;
        let la = extra + SMOOTH_AHEAD as u64;
        if self.produced <= la {
            return;
        }
        // Output frame index: produced − 1 − la, smoothed over [out − back, out + la].
        let out = self.produced - 1 - la;
        let first = out.saturating_sub(extra + SMOOTH_BACK as u64);
        let mut avg = [0.0f32; PROFILE_COUNT + 1];
        let mut n = 0.0f32;
        for k in first..self.produced {
            let row = &self.post[(k % RING as u64) as usize];
            for (a, r) in avg.iter_mut().zip(row) {
                *a += r;
            }
            n += 1.0;
        }
        for a in avg.iter_mut() {
            *a /= n;
        }
        let (rms_db, level_db) = self.levels[(out % RING as u64) as usize];
        let frame = self.frame(out, &avg, rms_db, level_db);
        self.track.history[(out % HISTORY_FRAMES as u64) as usize] = (frame.time_s, frame.sources);
        self.track.emitted = out + 1;
        self.latest = Some(frame);
        on_frame(&frame);
    }

    fn frame(
        &self,
        index: u64,
        avg: &[f32; PROFILE_COUNT + 1],
        rms_db: f32,
        level_db: f32,
    ) -> AudioOnlyFrame {
        let silence = avg[PROFILE_COUNT];
        let mut class_probs = [0.0f32; 6];
        class_probs[0] = silence;
        let mut sources = [0.0f32; SOURCE_COUNT];
        let mut best = (Viseme::Rest, silence);
        for (k, &v) in PROFILED.iter().enumerate() {
            let c = Profiles::class_of(k);
            class_probs[c as usize] += avg[k];
            sources[v.index()] = avg[k];
            if avg[k] > best.1 {
                best = (v, avg[k]);
            }
        }
        sources[Viseme::Rest.index()] = silence;
        let mut class = CoarseClass::Rest;
        let mut cp = f32::NEG_INFINITY;
        for (c, &p) in CoarseClass::ALL.iter().zip(&class_probs) {
            if p > cp {
                cp = p;
                class = *c;
            }
        }
        // Jaw: level within 24 dB below the speech level, damped when the lips are closed.
        let loud = ((rms_db - level_db + 24.0) / 24.0).clamp(0.0, 1.0);
        let jaw = loud * (1.0 - class_probs[CoarseClass::Closed as usize] - silence).clamp(0.0, 1.0);
        sources[SOURCE_COUNT - 2] = if jaw.is_finite() { jaw } else { 0.0 };
        for s in sources.iter_mut() {
            if !s.is_finite() {
                *s = 0.0;
            }
            *s = s.clamp(0.0, 1.0);
        }
        AudioOnlyFrame {
            index,
            time_s: index as f64 * f64::from(HOP_S),
            class,
            viseme: best.0,
            class_probs,
            sources,
            rms_db,
            level_db,
        }
    }

    /// The last emitted frame, if any.
    pub fn latest(&self) -> Option<&AudioOnlyFrame> {
        self.latest.as_ref()
    }

    /// Source weights at input-clock time `t_s` ([`SourceTrack::sources_at`]): the last
    /// `delay_s()` of input has no frame yet, so later times get the newest frame. Never
    /// allocates.
    pub fn sources_at(&self, t_s: f64) -> [f32; SOURCE_COUNT] {
        self.track.sources_at(t_s)
    }
}
