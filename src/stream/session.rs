//! The game thread's half: drains audio and phonemes, keeps the analysis and the viseme
//! timeline, and answers `sample(t)`.

use std::fmt;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crossbeam_channel::Receiver;
use ringbuf::traits::{Consumer, Observer, Split};
use ringbuf::{HeapCons, HeapRb};

use super::audio::{AudioClock, AudioInput, Shared};
use super::config::{ConfigError, Resolved, SessionConfig};
use super::engine::Engine;
use super::phonemes::{Budget, Message, PhonemeInput};
use crate::rig::{Rig, SOURCE_COUNT};

/// Frames popped from the ring per analysis step (stack-free: a preallocated buffer).
const DRAIN_CHUNK: usize = 1024;

/// The most audio frames one drain (`update`, or `sample`'s drain) analyses, dropped frames
/// filled in included: 1 s at 48 kHz, 0.25 s at 192 kHz. The analysis costs about the same
/// per frame whatever the rate, so this bounds the work of one call (a few milliseconds in
/// audio-only mode at 192 kHz, the costliest case) however large the ring (`ring_s` up to
/// 30 s): a backlog is analysed over the next calls, at many times real time. (Frames the
/// audio thread dropped are filled in within the same bound again, so one call analyses at
/// most twice this.) `flush_audio` drains everything pushed before it.
pub const MAX_DRAIN_FRAMES: usize = 48_000;

/// Why a session could not be made.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SessionError {
    /// A setting is invalid (the key is named).
    Config(ConfigError),
    /// The analyzer refused its settings.
    Analyzer(crate::analysis::ConfigError),
    /// The audio-only estimator refused its settings or profiles.
    AudioOnly(crate::audio_only::AudioOnlyError),
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SessionError::Config(e) => write!(f, "{e}"),
            SessionError::Analyzer(e) => write!(f, "{e}"),
            SessionError::AudioOnly(e) => write!(f, "audio_only: {e}"),
        }
    }
}

impl std::error::Error for SessionError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SessionError::Config(e) => Some(e),
            SessionError::Analyzer(e) => Some(e),
            SessionError::AudioOnly(e) => Some(e),
        }
    }
}

impl From<ConfigError> for SessionError {
    fn from(e: ConfigError) -> Self {
        SessionError::Config(e)
    }
}

/// Why `sample` refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SampleError {
    /// The output holds fewer values than the rig has channels.
    BufferTooSmall {
        /// Channels the rig has.
        needed: usize,
        /// Values the buffer holds.
        given: usize,
    },
    /// The time is NaN or infinite.
    InvalidTime,
}

impl fmt::Display for SampleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleError::BufferTooSmall { needed, given } => {
                write!(
                    f,
                    "output buffer holds {given} values, the rig has {needed} channels"
                )
            }
            SampleError::InvalidTime => f.write_str("sample time is not finite"),
        }
    }
}

impl std::error::Error for SampleError {}

/// The session's counters, read with [`Session::counters`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Audio frames dropped because the ring was full.
    pub dropped_frames: u64,
    /// Phonemes whose onset had passed when they arrived (they start from the current weight).
    pub late_phonemes: u64,
    /// Unknown phoneme symbols seen.
    pub unknown_symbols: u64,
    /// Phonemes refused (no room within `max_phonemes`, invalid times).
    pub rejected_phonemes: u64,
    /// Phonemes dropped after they were queued. Always 0: a push that does not fit is refused
    /// before anything is queued, and only the past is forgotten (kept for the C ABI's layout).
    pub evicted_phonemes: u64,
}

/// The delays of the session, in seconds (see the README's latency section).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Latency {
    /// How far past a frame's centre the analyzer reads: a frame exists this long after its
    /// time.
    pub analysis_lookahead_s: f64,
    /// How long after a phoneme ends its audio must have arrived for its peak weight to be
    /// final (the interval, the 50 ms around unvoiced consonants, one hop, the lookahead).
    pub weight_settle_s: f64,
    /// The longest onset: a phoneme known less than this before its start begins late.
    pub max_onset_s: f64,
    /// How far ahead of a sampling time phonemes must be known, beyond the longest phoneme,
    /// for the output to equal an offline bake (the longest onset plus half the speech-rate
    /// window, whose neighbours decide fast speech).
    pub phoneme_lead_s: f64,
    /// In audio-only mode, how far behind the audio clock the estimate runs (like
    /// OVRLipSync's `frameDelay`): sample at most this far behind the newest audio, or delay
    /// playback by it. 0 in phoneme mode, where the timing comes from the phonemes.
    pub output_delay_s: f64,
}

pub(crate) fn counters_of(s: &Shared) -> Counters {
    Counters {
        dropped_frames: s.dropped_frames.load(Ordering::Relaxed),
        late_phonemes: s.late_phonemes.load(Ordering::Relaxed),
        unknown_symbols: s.unknown_symbols.load(Ordering::Relaxed),
        rejected_phonemes: s.rejected_phonemes.load(Ordering::Relaxed),
        evicted_phonemes: s.evicted_phonemes.load(Ordering::Relaxed),
    }
}

/// Which way a session runs: the mode is chosen by `SessionConfig::mode` and fixed at creation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Mode {
    /// Phonemes plus the audio's pitch and energy (a TTS or an aligner).
    Phonemes,
    /// Visemes estimated from the audio alone (a microphone); pushed phonemes are ignored.
    AudioOnly,
}

/// What [`Session::new`] builds from, beyond the validated config: the offline bake's sizes.
#[derive(Debug)]
pub(crate) struct Build {
    pub resolved: Resolved,
    pub sample_rate: u32,
    pub channels: usize,
    pub ring_frames: usize,
    pub max_phonemes: usize,
    pub history_s: f64,
    /// Frames of analysis kept (at least `history_s` worth).
    pub history_frames: usize,
    /// Never forget past phonemes (the bake reports them all).
    pub keep_past: bool,
    /// Most frames one drain analyses ([`MAX_DRAIN_FRAMES`] for a live session; the bake
    /// drains its whole one-second ring per step).
    pub max_drain_frames: usize,
}

/// The game thread's half of a live session.
///
/// `sample(t)` drains the audio ring and the phoneme queue (the drain/analysis step, also
/// callable alone as [`Session::update`]), then evaluates the mode's engine at `t` and maps it
/// to the rig. Nothing on that path allocates once the session is made: every buffer has its
/// final size (the tests run it under an allocation guard). `Send`; one thread at a time.
pub struct Session {
    shared: Arc<Shared>,
    budget: Arc<Budget>,
    consumer: HeapCons<f32>,
    receiver: Receiver<Message>,
    phonemes: PhonemeInput,
    drain: Vec<f32>,
    filled_frames: u64,
    /// Most audio frames analysed (or dropped frames filled in) per drain: one ring's worth,
    /// at most [`MAX_DRAIN_FRAMES`].
    fill_budget: u64,
    rig: Rig,
    engine: Engine,
    latency: Latency,
    sample_rate: u32,
    now_s: f64,
    history_s: f64,
    keep_past: bool,
    sources: [f32; SOURCE_COUNT],
}

impl fmt::Debug for Session {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Session")
            .field("rig", &self.rig.name())
            .field("mode", &self.mode())
            .field("phonemes", &self.scheduled_phonemes())
            .field("counters", &self.counters())
            .finish_non_exhaustive()
    }
}

impl Session {
    /// Makes a session and its audio half. Allocates everything it will ever need.
    ///
    /// # Errors
    /// [`SessionError`] naming the invalid setting.
    pub fn new(config: &SessionConfig) -> Result<(Session, AudioInput), SessionError> {
        let resolved = config.resolve()?;
        let history_s = f64::from(config.history_s);
        Session::build(Build {
            resolved,
            sample_rate: config.sample_rate,
            channels: usize::from(config.channels),
            ring_frames: ((f64::from(config.ring_s) * f64::from(config.sample_rate)) as usize).max(256),
            max_phonemes: config.max_phonemes,
            history_s,
            history_frames: 0,
            keep_past: false,
            max_drain_frames: MAX_DRAIN_FRAMES,
        })
    }

    pub(crate) fn build(b: Build) -> Result<(Session, AudioInput), SessionError> {
        let Build {
            resolved: r,
            sample_rate,
            channels,
            ring_frames,
            max_phonemes,
            history_s,
            history_frames,
            keep_past,
            max_drain_frames,
        } = b;
        let engine = Engine::new(&r, max_phonemes, history_s, history_frames)?;
        let latency = engine.latency(&r.model);
        let shared = Arc::new(Shared::new(sample_rate));
        let budget = Arc::new(Budget::new(max_phonemes));
        let (producer, consumer) = HeapRb::<f32>::new(ring_frames).split();
        // The budget bounds what is queued, so the channel is never full.
        let (sender, receiver) = crossbeam_channel::bounded(max_phonemes);
        let phonemes = PhonemeInput::new(
            sender,
            Arc::clone(&shared),
            Arc::clone(&budget),
            r.alphabet,
            r.unknown,
        );
        let session = Session {
            shared: Arc::clone(&shared),
            budget,
            consumer,
            receiver,
            phonemes,
            drain: vec![0.0; DRAIN_CHUNK],
            filled_frames: 0,
            fill_budget: ring_frames.min(max_drain_frames).max(1) as u64,
            rig: r.rig,
            engine,
            latency,
            sample_rate,
            now_s: f64::NEG_INFINITY,
            history_s,
            keep_past,
            sources: [0.0; SOURCE_COUNT],
        };
        let audio = AudioInput::new(producer, channels, shared);
        Ok((session, audio))
    }

    /// [`Session::new`] from JSON (`""` or `"{}"` for the defaults).
    ///
    /// # Errors
    /// [`SessionError`] naming the key or value at fault.
    pub fn from_json(json: &str) -> Result<(Session, AudioInput), SessionError> {
        let config = SessionConfig::from_json(json)?;
        Session::new(&config)
    }

    /// A handle for pushing phonemes from any thread.
    pub fn phoneme_input(&self) -> PhonemeInput {
        self.phonemes.clone()
    }

    /// The rig in use.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The mode the session runs.
    pub fn mode(&self) -> Mode {
        match self.engine {
            Engine::Phonemes(_) => Mode::Phonemes,
            Engine::AudioOnly(_) => Mode::AudioOnly,
        }
    }

    /// Channels `sample` writes.
    pub fn channel_count(&self) -> usize {
        self.rig.channel_count()
    }

    /// A handle on the audio clock (frames pushed, dropped ones included) for any thread: a TTS
    /// anchors its phoneme times to it.
    pub fn audio_clock(&self) -> Arc<AudioClock> {
        Arc::new(AudioClock::new(Arc::clone(&self.shared), self.sample_rate))
    }

    /// Phonemes scheduled now (never more than `max_phonemes`; 0 in audio-only mode).
    pub fn scheduled_phonemes(&self) -> usize {
        match &self.engine {
            Engine::Phonemes(e) => e.scheduler.len(),
            Engine::AudioOnly(_) => 0,
        }
    }

    /// Phonemes held or queued, against `max_phonemes`: the room a push needs.
    pub fn phonemes_held(&self) -> usize {
        self.budget.held()
    }

    /// The counters.
    pub fn counters(&self) -> Counters {
        counters_of(&self.shared)
    }

    /// The session's delays.
    pub fn latency(&self) -> Latency {
        self.latency
    }

    /// Declares the delay of a phoneme source that lags the audio (the microphone
    /// recogniser's): [`Session::latency`] then reports it as `output_delay_s`.
    #[cfg(feature = "pocketsphinx")]
    pub(crate) fn declare_output_delay(&mut self, output_delay_s: f64) {
        self.latency.output_delay_s = output_delay_s;
    }

    /// Audio frames analysed so far.
    pub fn analysed_frames(&self) -> u64 {
        self.engine.samples_seen()
    }

    /// The input sample rate.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Seconds of audio analysed so far (the analysis clock).
    pub fn analysed_s(&self) -> f64 {
        self.analysed_frames() as f64 / f64::from(self.sample_rate)
    }

    /// The drain/analysis step: analyses the audio that arrived, schedules the phonemes that
    /// arrived, settles peak weights whose audio is now complete. Runs inside `sample`; call it
    /// on its own to spread the work. One call analyses at most [`MAX_DRAIN_FRAMES`] of audio
    /// (the rest waits for the next call). No allocation, no lock.
    pub fn update(&mut self) {
        self.now_s = self.now_s.max(self.shared.now_s());
        self.drain_audio();
        self.drain_phonemes();
        self.engine.settle_and_refresh(self.now_s);
    }

    /// Declares the audio pushed so far complete: drains the whole ring and analyses it to its
    /// end, as the offline bake does at a clip's end, so the last phonemes settle and the last
    /// frames come out as the bake's. Later audio continues on the same clock (a session can
    /// speak many utterances): the end-of-audio frames it replaces are analysed again. Call it
    /// after the last block of an utterance has been pushed. No lock, no allocation; any thread
    /// that may call `sample`.
    pub fn flush_audio(&mut self) {
        self.now_s = self.now_s.max(self.shared.now_s());
        // Everything pushed before this call, and no more: a producer that keeps pushing
        // faster than the drain cannot keep the call from returning.
        let pushed = self.shared.clock_frames.load(Ordering::Acquire);
        // Each drain is bounded (a ring's worth, and as much of the dropped backlog), so go on
        // while it makes progress: after an overflow the backlog can be many rings long.
        loop {
            let before = self.analysed_frames();
            let more = self.drain_audio();
            let after = self.analysed_frames();
            if after >= pushed || (!more && after == before) {
                break;
            }
        }
        self.drain_phonemes();
        self.engine.flush();
        self.engine.settle_and_refresh(self.now_s);
    }

    pub(crate) fn engine(&self) -> &Engine {
        &self.engine
    }

    pub(crate) fn shared(&self) -> &Arc<Shared> {
        &self.shared
    }

    /// Drains at most a ring's worth; returns whether more may be waiting.
    fn drain_audio(&mut self) -> bool {
        let Session {
            consumer,
            engine,
            drain,
            fill_budget,
            ..
        } = self;
        // At most a ring's worth per call, for the same reason as the fill below.
        let mut budget = *fill_budget as usize;
        let mut ring_empty = false;
        while budget > 0 {
            // Two index loads, where `pop_slice` on an empty ring costs about a hundred
            // instructions: `sample` drains first at every frame, and mostly finds nothing.
            if consumer.is_empty() {
                ring_empty = true;
                break;
            }
            let take = budget.min(drain.len());
            let n = consumer.pop_slice(&mut drain[..take]);
            if n == 0 {
                ring_empty = true;
                break;
            }
            budget -= n;
            engine.process(&drain[..n]);
        }
        // Frames the audio thread dropped take their place as invalid (NaN → silent) frames,
        // so the analysis clock stays on the audio clock.
        // The work is bounded per call (a ring's worth), so a producer running absurdly fast
        // (ALSA's null device delivers silence far faster than real time) cannot stall the
        // game thread: the rest is filled on later calls.
        // Drops follow what the ring held when it filled, so fill only once the ring is empty.
        if !ring_empty {
            return true;
        }
        let dropped = self.shared.dropped_frames.load(Ordering::Relaxed);
        let backlog = dropped.saturating_sub(self.filled_frames);
        let mut missing = backlog.min(self.fill_budget);
        let filled = self.filled_frames + missing;
        if missing > 0 {
            self.drain.fill(f32::NAN);
            while missing > 0 {
                let n = (missing as usize).min(self.drain.len());
                self.engine.process(&self.drain[..n]);
                missing -= n as u64;
            }
            self.filled_frames = filled;
        }
        false
    }

    fn drain_phonemes(&mut self) {
        let now = self.now_s;
        // `is_empty` first: cheaper than a failed `try_recv`, and the queue is empty at most
        // calls (every `sample` drains).
        while !self.receiver.is_empty() {
            let Ok(msg) = self.receiver.try_recv() else {
                break;
            };
            let outcome = self.engine.take(msg, now);
            self.budget.release(outcome.released);
            if outcome.late {
                self.shared.late_phonemes.fetch_add(1, Ordering::Relaxed);
            }
            if outcome.dropped {
                self.shared.evicted_phonemes.fetch_add(1, Ordering::Relaxed);
            }
        }
        self.forget_past();
    }

    /// Forgets what lies wholly behind the sampling time's history, giving its room back.
    fn forget_past(&mut self) {
        if !self.keep_past && self.now_s.is_finite() {
            let forgotten = self.engine.forget_before(self.now_s - self.history_s);
            self.budget.release(forgotten);
        }
    }

    /// Weights for time `t` (seconds on the audio clock) into `out`, one per rig channel, each
    /// 0–1: any frame rate, variable steps, and backwards (scrubbing; pure for a given state).
    /// Returns the number of channels written. Drains pending input first. No allocation.
    ///
    /// `t` also moves the session's "now" (what later phonemes are judged late against and
    /// the past is forgotten behind), but at most [`CLOCK_LEAD_S`](super::CLOCK_LEAD_S) ahead
    /// of the audio clock and never back: no finite `t` can leave a session that ignores new
    /// phonemes (see [`CLOCK_LEAD_S`](super::CLOCK_LEAD_S)).
    ///
    /// # Errors
    /// [`SampleError`]; `out` is untouched then.
    pub fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, SampleError> {
        let needed = self.rig.channel_count();
        if out.len() < needed {
            return Err(SampleError::BufferTooSmall {
                needed,
                given: out.len(),
            });
        }
        if !t.is_finite() {
            return Err(SampleError::InvalidTime);
        }
        // Phonemes that arrived before this call are judged against the frames already shown
        // (the previous sampling time), so the drain comes first.
        self.update();
        // "Now" follows `t` up to `CLOCK_LEAD_S` ahead of the audio clock (see there).
        self.shared.note_sampled(t);
        self.now_s = self.now_s.max(self.shared.now_s());
        self.forget_past();
        self.engine.sources_at(t, &mut self.sources);
        Ok(self.rig.apply(&self.sources, out))
    }

    /// Whether the session runs the audio-only (microphone) mode.
    pub fn is_audio_only(&self) -> bool {
        self.mode() == Mode::AudioOnly
    }

    /// The model's source weights (18 visemes, jaw, lip) of the last `sample`, before the rig.
    pub fn last_sources(&self) -> &[f32; SOURCE_COUNT] {
        &self.sources
    }

    /// Every phoneme held, in order, with its current weight (allocating; for reports).
    pub(crate) fn units(&self) -> Vec<crate::coarticulation::Unit> {
        match &self.engine {
            Engine::Phonemes(e) => e.scheduler.units(),
            Engine::AudioOnly(_) => Vec::new(),
        }
    }

    /// Fixed statistics for every weight (the bake's whole-clip mode).
    pub(crate) fn set_fixed_stats(&mut self, stats: crate::analysis::StatsSnapshot) {
        if let Engine::Phonemes(e) = &mut self.engine {
            e.scheduler.set_fixed_stats(Some(stats));
        }
    }
}
