//! The game thread's half: drains audio and phonemes, keeps the analysis and the viseme
//! timeline, and answers `sample(t)`.

use std::fmt;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crossbeam_channel::Receiver;
use ringbuf::traits::{Consumer, Split};
use ringbuf::{HeapCons, HeapRb};

use super::audio::{AudioInput, Shared};
use super::config::SessionConfig;
use super::phonemes::{Message, PhonemeInput};
use crate::analysis::{Analyzer, FrameHistory};
use crate::bake::{peak_weight, ModelConfig};
use crate::coarticulation::{Articulation, Timeline, Unit};
use crate::rig::{Rig, SOURCE_COUNT};
use crate::viseme::Viseme;

/// Frames popped from the ring per analysis step (stack-free: a preallocated buffer).
const DRAIN_CHUNK: usize = 1024;
/// How far around a plosive or fricative its F0 may be taken from (see `peak_weight`).
const F0_WIDEN_S: f64 = 0.05;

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
}

#[derive(Clone, Copy, Debug)]
struct Tracked {
    unit: Unit,
    settled: bool,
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
    rig: Rig,
    model: ModelConfig,
    units: Vec<Tracked>,
    unit_buf: Vec<Unit>,
    timeline: Timeline,
    dirty: bool,
    now_s: f64,
    history_s: f64,
    sources: [f32; SOURCE_COUNT],
}

impl fmt::Debug for Session {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Session")
            .field("rig", &self.rig.name())
            .field("units", &self.units.len())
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
        let shared = Arc::new(Shared::default());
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
            rig: r.rig,
            model: r.model,
            units: Vec::with_capacity(config.max_phonemes),
            unit_buf: Vec::with_capacity(config.max_phonemes),
            timeline: Timeline::with_capacity(&r.model.coarticulation, config.max_phonemes),
            dirty: false,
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
        }
    }

    /// Seconds of audio analysed so far (the analysis clock).
    pub fn analysed_s(&self) -> f64 {
        self.analyzer.samples_seen() as f64 / f64::from(self.analyzer.config().sample_rate)
    }

    /// The drain/analysis step: analyses the audio that arrived, schedules the phonemes that
    /// arrived, settles peak weights whose audio is now complete. Runs inside `sample`; call it
    /// on its own to spread the work. No allocation, no lock.
    pub fn update(&mut self) {
        self.drain_audio();
        self.drain_phonemes();
        self.settle_weights();
        if self.dirty {
            self.unit_buf.clear();
            self.unit_buf.extend(self.units.iter().map(|t| t.unit));
            self.timeline.rebuild(&self.unit_buf);
            self.dirty = false;
        }
    }

    fn drain_audio(&mut self) {
        let Session {
            consumer,
            analyzer,
            history,
            drain,
            ..
        } = self;
        loop {
            let n = consumer.pop_slice(drain);
            if n == 0 {
                break;
            }
            analyzer.process(&drain[..n], |f| {
                history.push(f);
            });
        }
        // Frames the audio thread dropped take their place as invalid (NaN → silent) frames,
        // so the analysis clock stays on the audio clock.
        let dropped = self.shared.dropped_frames.load(Ordering::Relaxed);
        let mut missing = dropped.saturating_sub(self.filled_frames);
        if missing > 0 {
            self.drain.fill(f32::NAN);
            while missing > 0 {
                let n = (missing as usize).min(self.drain.len());
                let Session {
                    analyzer,
                    history,
                    drain,
                    ..
                } = self;
                analyzer.process(&drain[..n], |f| {
                    history.push(f);
                });
                missing -= n as u64;
            }
            self.filled_frames = dropped;
        }
    }

    fn drain_phonemes(&mut self) {
        while let Ok(msg) = self.receiver.try_recv() {
            match msg {
                Message::Phoneme { what, start_s, end_s } => self.schedule(what, start_s, end_s),
                Message::ClearAfter(t) => self.cut(t),
            }
        }
        // Forget what lies wholly behind the history.
        if let Some(latest) = self.history.latest_time_s() {
            let horizon = latest.max(self.now_s) - self.history_s;
            let old = self.units.partition_point(|t| t.unit.end_s < horizon);
            if old > 0 {
                self.units.drain(..old);
                self.dirty = true;
            }
            self.timeline.drop_releases_before(horizon);
        }
    }

    fn schedule(&mut self, what: Articulation, start_s: f64, end_s: f64) {
        if self.units.len() == self.units.capacity() {
            // Bounded memory: the oldest phoneme goes.
            self.units.remove(0);
            self.shared.evicted_phonemes.fetch_add(1, Ordering::Relaxed);
        }
        let mut unit = Unit::new(what, start_s, end_s, self.model.weights.w_neutral);
        let c = &self.model.coarticulation;
        let onset = f64::from(c.onset_s.max(c.lip_heavy_onset_s));
        if start_s - onset < self.now_s {
            unit.not_before_s = self.now_s;
            self.shared.late_phonemes.fetch_add(1, Ordering::Relaxed);
        }
        let at = self
            .units
            .partition_point(|t| (t.unit.start_s, t.unit.end_s) <= (start_s, end_s));
        self.units.insert(at, Tracked { unit, settled: false });
        self.dirty = true;
    }

    /// Barge-in at `t`: later phonemes go, one spanning `t` ends there, and the mouth eases out
    /// from its current shape.
    fn cut(&mut self, t: f64) {
        let now = self.now_s;
        if now.is_finite() {
            // What the mouth shows now decays from there (only matters if the cut reaches the
            // curves active now).
            let mut current = [0.0f32; SOURCE_COUNT];
            self.timeline.sample(now, &mut current);
            let c = &self.model.coarticulation;
            let onset = f64::from(c.onset_s.max(c.lip_heavy_onset_s));
            if t <= now + onset {
                for v in Viseme::ALL.iter().skip(1) {
                    let dur = if v.is_lip_heavy() {
                        c.lip_heavy_offset_s
                    } else {
                        c.offset_s
                    };
                    self.timeline
                        .add_release(*v, now, current[v.index()], f64::from(dur));
                }
            }
        }
        let first_after = self.units.partition_point(|x| x.unit.start_s < t);
        self.units.truncate(first_after);
        if let Some(last) = self.units.last_mut() {
            if last.unit.end_s > t {
                if t - last.unit.start_s >= 1e-3 {
                    last.unit.end_s = t;
                    last.settled = false;
                } else {
                    self.units.pop();
                }
            }
        }
        self.dirty = true;
    }

    fn settle_weights(&mut self) {
        let Some(latest) = self.history.latest_time_s() else {
            return;
        };
        let settle = F0_WIDEN_S + self.analyzer.hop_s();
        let range = self.model.weights;
        for t in self.units.iter_mut().filter(|t| !t.settled) {
            let u = &mut t.unit;
            let stats = self.history.stats_at(u.end_s).unwrap_or_default();
            let w = peak_weight(&u.what, u.start_s, u.end_s, &self.history, &stats, &range);
            if w != u.weight {
                u.weight = w;
                self.dirty = true;
            }
            t.settled = latest >= u.end_s + settle;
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
        self.timeline.sample(t, &mut self.sources);
        Ok(self.rig.apply(&self.sources, out))
    }

    /// The model's source weights (18 visemes, jaw, lip) of the last `sample`.
    pub fn last_sources(&self) -> &[f32; SOURCE_COUNT] {
        &self.sources
    }
}
