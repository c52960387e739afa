//! The game thread's half: drains audio and phonemes, keeps the analysis and the viseme
//! timeline, and answers `sample(t)`.

use std::fmt;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crossbeam_channel::Receiver;
use ringbuf::traits::{Consumer, Split};
use ringbuf::{HeapCons, HeapRb};

use super::audio::{AudioClock, AudioInput, Shared};
use super::config::SessionConfig;
use super::phonemes::{Message, PhonemeInput};
use crate::analysis::{Analyzer, FrameHistory};
use crate::audio_only::AudioOnly;
use crate::bake::ModelConfig;
use crate::coarticulation::Timeline;
use crate::rig::{Rig, SOURCE_COUNT};
use crate::schedule::{Scheduler, F0_WIDEN_S};

/// Frames popped from the ring per analysis step (stack-free: a preallocated buffer).
const DRAIN_CHUNK: usize = 1024;

/// Why a session could not be made.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionError(pub String);

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SessionError {}

/// Why `sample` refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
    /// Phonemes refused (queue full, invalid times).
    pub rejected_phonemes: u64,
    /// Phonemes dropped because more than `max_phonemes` were scheduled.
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

/// The game thread's half of a live session.
///
/// `sample(t)` drains the audio ring and the phoneme queue (the drain/analysis step, also
/// callable alone as [`Session::update`]), then evaluates the viseme timeline at `t` and maps
/// it to the rig. Nothing on that path allocates once the session is made: every buffer has its
/// final size (the tests run it under an allocation guard). `Send`; one thread at a time.
pub struct Session {
    shared: Arc<Shared>,
    consumer: HeapCons<f32>,
    receiver: Receiver<Message>,
    phonemes: PhonemeInput,
    analyzer: Analyzer,
    history: FrameHistory,
    drain: Vec<f32>,
    filled_frames: u64,
    /// Most dropped frames filled in per drain (one ring's worth).
    fill_budget: u64,
    rig: Rig,
    model: ModelConfig,
    scheduler: Scheduler,
    /// The audio-only (microphone) estimator, in `mode: "audio_only"`.
    audio_only: Option<AudioOnly>,
    now_s: f64,
    history_s: f64,
    sources: [f32; SOURCE_COUNT],
}

impl fmt::Debug for Session {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Session")
            .field("rig", &self.rig.name())
            .field("phonemes", &self.scheduler.len())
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
        let r = config.resolve().map_err(SessionError)?;
        let analyzer = Analyzer::new(r.analyzer).map_err(|e| SessionError(e.to_string()))?;
        let hop = analyzer.hop_s();
        let shared = Arc::new(Shared::new());
        let ring_frames = ((f64::from(config.ring_s) * f64::from(config.sample_rate)) as usize).max(256);
        let (producer, consumer) = HeapRb::<f32>::new(ring_frames).split();
        let (sender, receiver) = crossbeam_channel::bounded(config.queue_capacity);
        let phonemes = PhonemeInput::new(sender, Arc::clone(&shared), r.alphabet, r.unknown);
        let history_frames = (f64::from(config.history_s) / hop).ceil() as usize + 2;
        let session = Session {
            shared: Arc::clone(&shared),
            consumer,
            receiver,
            phonemes,
            history: FrameHistory::new(hop, history_frames),
            analyzer,
            drain: vec![0.0; DRAIN_CHUNK],
            filled_frames: 0,
            fill_budget: ring_frames as u64,
            rig: r.rig,
            model: r.model,
            scheduler: Scheduler::new(r.model, config.max_phonemes),
            audio_only: match r.audio_only {
                Some(c) => Some(AudioOnly::new(c).map_err(|e| SessionError(format!("audio_only: {e}")))?),
                None => None,
            },
            now_s: f64::NEG_INFINITY,
            history_s: f64::from(config.history_s),
            sources: [0.0; SOURCE_COUNT],
        };
        let audio = AudioInput::new(producer, usize::from(config.channels), shared);
        Ok((session, audio))
    }

    /// [`Session::new`] from JSON (`""` or `"{}"` for the defaults).
    ///
    /// # Errors
    /// [`SessionError`] naming the key or value at fault.
    pub fn from_json(json: &str) -> Result<(Session, AudioInput), SessionError> {
        let config = SessionConfig::from_json(json).map_err(SessionError)?;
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

    /// Channels `sample` writes.
    pub fn channel_count(&self) -> usize {
        self.rig.channel_count()
    }

    /// A handle on the audio clock (frames pushed, dropped ones included) for any thread: a TTS
    /// anchors its phoneme times to it.
    pub fn audio_clock(&self) -> Arc<AudioClock> {
        Arc::new(AudioClock::new(Arc::clone(&self.shared), self.sample_rate()))
    }

    /// Phonemes scheduled now (never more than `max_phonemes`).
    pub fn scheduled_phonemes(&self) -> usize {
        self.scheduler.len()
    }

    /// The counters.
    pub fn counters(&self) -> Counters {
        let s = &self.shared;
        Counters {
            dropped_frames: s.dropped_frames.load(Ordering::Relaxed),
            late_phonemes: s.late_phonemes.load(Ordering::Relaxed),
            unknown_symbols: s.unknown_symbols.load(Ordering::Relaxed),
            rejected_phonemes: s.rejected_phonemes.load(Ordering::Relaxed),
            evicted_phonemes: s.evicted_phonemes.load(Ordering::Relaxed),
        }
    }

    /// The session's delays.
    pub fn latency(&self) -> Latency {
        let c = &self.model.coarticulation;
        let lookahead = self.analyzer.lookahead_s();
        let max_onset = f64::from(c.onset_s.max(c.lip_heavy_onset_s));
        Latency {
            analysis_lookahead_s: lookahead,
            weight_settle_s: F0_WIDEN_S + self.analyzer.hop_s() + lookahead,
            max_onset_s: max_onset,
            phoneme_lead_s: max_onset + 0.5 * f64::from(c.rate_window_s),
            output_delay_s: self.audio_only.as_ref().map_or(0.0, AudioOnly::delay_s),
        }
    }

    /// Audio frames analysed so far.
    pub fn analysed_frames(&self) -> u64 {
        self.analyzer.samples_seen()
    }

    /// The input sample rate.
    pub fn sample_rate(&self) -> u32 {
        self.analyzer.config().sample_rate
    }

    /// Seconds of audio analysed so far (the analysis clock).
    pub fn analysed_s(&self) -> f64 {
        self.analyzer.samples_seen() as f64 / f64::from(self.analyzer.config().sample_rate)
    }

    /// The drain/analysis step: analyses the audio that arrived, schedules the phonemes that
    /// arrived, settles peak weights whose audio is now complete. Runs inside `sample`; call it
    /// on its own to spread the work. No allocation, no lock.
    pub fn update(&mut self) {
        self.now_s = self.now_s.max(self.shared.now_s());
        self.drain_audio();
        self.drain_phonemes();
        self.scheduler.settle(&self.history, self.analyzer.hop_s());
        self.scheduler.rebuild_if_changed();
    }

    pub(crate) fn generation(&self) -> u64 {
        self.scheduler.generation()
    }

    pub(crate) fn timeline(&self) -> &Timeline {
        self.scheduler.timeline()
    }

    pub(crate) fn shared(&self) -> &Arc<Shared> {
        &self.shared
    }

    fn drain_audio(&mut self) {
        let Session {
            consumer,
            analyzer,
            history,
            drain,
            audio_only,
            fill_budget,
            ..
        } = self;
        // At most a ring's worth per call, for the same reason as the fill below.
        let mut budget = *fill_budget as usize;
        let mut ring_empty = false;
        while budget > 0 {
            let take = budget.min(drain.len());
            let n = consumer.pop_slice(&mut drain[..take]);
            if n == 0 {
                ring_empty = true;
                break;
            }
            budget -= n;
            let block = &drain[..n];
            analyzer.process(block, |f| {
                history.push(f);
            });
            if let Some(estimator) = audio_only.as_mut() {
                estimator.process(block, |_| {});
            }
        }
        // Frames the audio thread dropped take their place as invalid (NaN → silent) frames,
        // so the analysis clock stays on the audio clock.
        // The work is bounded per call (a ring's worth), so a producer running absurdly fast
        // (ALSA's null device delivers silence far faster than real time) cannot stall the
        // game thread: the rest is filled on later calls.
        // Drops follow what the ring held when it filled, so fill only once the ring is empty.
        if !ring_empty {
            return;
        }
        let dropped = self.shared.dropped_frames.load(Ordering::Relaxed);
        let backlog = dropped.saturating_sub(self.filled_frames);
        let mut missing = backlog.min(self.fill_budget);
        let dropped = self.filled_frames + missing;
        if missing > 0 {
            self.drain.fill(f32::NAN);
            while missing > 0 {
                let n = (missing as usize).min(self.drain.len());
                let Session {
                    analyzer,
                    history,
                    drain,
                    audio_only,
                    ..
                } = self;
                analyzer.process(&drain[..n], |f| {
                    history.push(f);
                });
                if let Some(estimator) = audio_only.as_mut() {
                    estimator.process(&drain[..n], |_| {});
                }
                missing -= n as u64;
            }
            self.filled_frames = dropped;
        }
    }

    fn drain_phonemes(&mut self) {
        while let Ok(msg) = self.receiver.try_recv() {
            match msg {
                Message::Phoneme { what, start_s, end_s } => {
                    let r = self.scheduler.schedule(what, start_s, end_s, self.now_s);
                    if r.late {
                        self.shared.late_phonemes.fetch_add(1, Ordering::Relaxed);
                    }
                    if r.evicted {
                        self.shared.evicted_phonemes.fetch_add(1, Ordering::Relaxed);
                    }
                }
                Message::ClearAfter(t) => self.scheduler.cut(t, self.now_s),
            }
        }
        // Forget what lies wholly behind the history.
        if let Some(latest) = self.history.latest_time_s() {
            self.scheduler
                .forget_before(latest.max(self.now_s) - self.history_s);
        }
    }

    /// Weights for time `t` (seconds on the audio clock) into `out`, one per rig channel, each
    /// 0–1: any frame rate, variable steps, and backwards (scrubbing; pure for a given state).
    /// Returns the number of channels written. Drains pending input first. No allocation.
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
        self.update();
        self.now_s = self.now_s.max(t);
        self.shared.note_sampled(t);
        match &self.audio_only {
            Some(estimator) => self.sources = estimator.sources_at(t),
            None => self.scheduler.timeline().sample(t, &mut self.sources),
        }
        Ok(self.rig.apply(&self.sources, out))
    }

    /// Whether the session runs the audio-only (microphone) mode.
    pub fn is_audio_only(&self) -> bool {
        self.audio_only.is_some()
    }

    /// The model's source weights (18 visemes, jaw, lip) of the last `sample`.
    pub fn last_sources(&self) -> &[f32; SOURCE_COUNT] {
        &self.sources
    }
}
