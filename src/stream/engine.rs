//! The two modes of a session as types: each engine runs only the work its mode needs, and
//! both run the same way directly on the game thread or on a worker thread.

use super::config::Resolved;
use super::phonemes::Message;
use super::session::{Latency, SessionError};
use crate::analysis::{Analyzer, FrameHistory};
use crate::audio_only::{AudioOnly, SourceTrack};
use crate::bake::ModelConfig;
use crate::coarticulation::Timeline;
use crate::rig::SOURCE_COUNT;
use crate::schedule::{Added, Scheduler, F0_WIDEN_S};

/// Phoneme mode: pitch and energy analysis, the phoneme store and its viseme timeline.
#[derive(Debug)]
pub(crate) struct PhonemeEngine {
    pub analyzer: Analyzer,
    /// A scratch copy of `analyzer` that ends the input so far ([`Engine::flush`]) while the
    /// real one goes on with the stream.
    scratch: Analyzer,
    pub history: FrameHistory,
    pub scheduler: Scheduler,
}

/// Audio-only (microphone) mode: the viseme estimator alone.
#[derive(Debug)]
pub(crate) struct AudioOnlyEngine {
    pub estimator: AudioOnly,
    /// The estimator's state padded with silence to the end of the input ([`Engine::flush`]).
    scratch: AudioOnly,
    /// Sample `scratch` (the utterance has ended) until more audio comes.
    flushed: bool,
}

/// The mode's engine.
#[derive(Debug)]
pub(crate) enum Engine {
    Phonemes(Box<PhonemeEngine>),
    AudioOnly(Box<AudioOnlyEngine>),
}

/// What taking one message did.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Taken {
    /// Budget to give back (a message that holds no phoneme, or phonemes removed).
    pub released: usize,
    pub late: bool,
    pub dropped: bool,
}

/// What the worker publishes for the sampler.
#[derive(Clone, Debug)]
pub(crate) enum Published {
    Timeline(Timeline),
    Sources(SourceTrack),
}

impl Published {
    /// Copies `engine`'s current output in. No allocation once capacities match.
    pub fn copy_from(&mut self, engine: &Engine) {
        match (self, engine) {
            (Published::Timeline(t), Engine::Phonemes(e)) => t.copy_from(e.scheduler.timeline()),
            (Published::Sources(s), Engine::AudioOnly(e)) => s.copy_from(e.track()),
            // The mode is fixed at creation, so the kinds always match.
            _ => {}
        }
    }

    /// The source weights at `t`.
    pub fn sources_at(&self, t: f64, out: &mut [f32; SOURCE_COUNT]) {
        match self {
            Published::Timeline(timeline) => timeline.sample(t, out),
            Published::Sources(track) => *out = track.sources_at(t),
        }
    }
}

impl AudioOnlyEngine {
    fn track(&self) -> &SourceTrack {
        if self.flushed {
            self.scratch.track()
        } else {
            self.estimator.track()
        }
    }
}

impl Engine {
    /// Builds the engine of the resolved mode. `history_frames` of 0 means `history_s` worth.
    pub fn new(
        r: &Resolved,
        max_phonemes: usize,
        history_s: f64,
        history_frames: usize,
    ) -> Result<Engine, SessionError> {
        match &r.audio_only {
            None => {
                let analyzer = Analyzer::new(r.analyzer).map_err(SessionError::Analyzer)?;
                let scratch = Analyzer::new(r.analyzer).map_err(SessionError::Analyzer)?;
                let hop = analyzer.hop_s();
                let frames = history_frames.max((history_s / hop).ceil() as usize + 2);
                Ok(Engine::Phonemes(Box::new(PhonemeEngine {
                    analyzer,
                    scratch,
                    history: FrameHistory::new(hop, frames),
                    scheduler: Scheduler::new(r.model, max_phonemes),
                })))
            }
            Some(c) => {
                let estimator = AudioOnly::new(c.clone()).map_err(SessionError::AudioOnly)?;
                let scratch = AudioOnly::new(c.clone()).map_err(SessionError::AudioOnly)?;
                Ok(Engine::AudioOnly(Box::new(AudioOnlyEngine {
                    estimator,
                    scratch,
                    flushed: false,
                })))
            }
        }
    }

    /// The delays of this engine.
    pub fn latency(&self, model: &ModelConfig) -> Latency {
        let c = &model.coarticulation;
        let max_onset = f64::from(c.onset_s.max(c.lip_heavy_onset_s));
        match self {
            Engine::Phonemes(e) => {
                let lookahead = e.analyzer.lookahead_s();
                Latency {
                    analysis_lookahead_s: lookahead,
                    weight_settle_s: F0_WIDEN_S + e.analyzer.hop_s() + lookahead,
                    max_onset_s: max_onset,
                    phoneme_lead_s: max_onset + 0.5 * f64::from(c.rate_window_s),
                    output_delay_s: 0.0,
                }
            }
            // No phonemes are used: only the estimator's own delay applies.
            Engine::AudioOnly(e) => Latency {
                analysis_lookahead_s: 0.0,
                weight_settle_s: 0.0,
                max_onset_s: 0.0,
                phoneme_lead_s: 0.0,
                output_delay_s: e.estimator.delay_s(),
            },
        }
    }

    /// Input samples analysed.
    pub fn samples_seen(&self) -> u64 {
        match self {
            Engine::Phonemes(e) => e.analyzer.samples_seen(),
            Engine::AudioOnly(e) => e.estimator.samples_seen(),
        }
    }

    /// Analyses a mono block. No allocation.
    pub fn process(&mut self, block: &[f32]) {
        if block.is_empty() {
            return;
        }
        match self {
            Engine::Phonemes(e) => {
                let PhonemeEngine {
                    analyzer,
                    history,
                    scheduler,
                    ..
                } = &mut **e;
                let hop = analyzer.hop_s();
                let mut first_new: Option<u64> = None;
                let mut replaced = false;
                analyzer.process(block, |f| {
                    first_new.get_or_insert(f.index);
                    replaced |= history.push_or_replace(f).is_some();
                });
                // Real audio after a flush: the end-of-audio frames are superseded, and the
                // weights that used them (or ended beyond them) are open again.
                if let Some(first) = first_new {
                    if replaced || scheduler.is_complete() {
                        scheduler.unsettle_from(first as f64 * hop);
                    }
                    scheduler.set_complete(false);
                }
            }
            Engine::AudioOnly(e) => {
                e.estimator.process(block, |_| {});
                e.flushed = false;
            }
        }
    }

    /// Ends the input so far (see [`super::Session::flush_audio`]).
    pub fn flush(&mut self) {
        match self {
            Engine::Phonemes(e) => {
                let PhonemeEngine {
                    analyzer,
                    scratch,
                    history,
                    scheduler,
                } = &mut **e;
                scratch.copy_state_from(analyzer);
                let hop = analyzer.hop_s();
                let mut replaced: Option<u64> = None;
                scratch.flush(|f| {
                    if let Some(i) = history.push_or_replace(f) {
                        replaced.get_or_insert(i);
                    }
                });
                if let Some(i) = replaced {
                    scheduler.unsettle_from(i as f64 * hop);
                }
                scheduler.set_complete(true);
            }
            Engine::AudioOnly(e) => {
                e.estimator.flush_into(&mut e.scratch);
                e.flushed = true;
            }
        }
    }

    /// Takes one queued message.
    pub fn take(&mut self, msg: Message, now_s: f64) -> Taken {
        match self {
            Engine::Phonemes(e) => match msg {
                Message::Phoneme(item) => match e.scheduler.add(item, now_s) {
                    Added::InTime | Added::Revised => Taken::default(),
                    Added::Late => Taken {
                        late: true,
                        ..Taken::default()
                    },
                    Added::Full => Taken {
                        released: 1,
                        dropped: true,
                        ..Taken::default()
                    },
                },
                Message::ClearAfter(t) => Taken {
                    released: 1 + e.scheduler.cut(t, now_s),
                    ..Taken::default()
                },
            },
            // Audio-only mode ignores phonemes: each message only gives its room back.
            Engine::AudioOnly(_) => Taken {
                released: 1,
                ..Taken::default()
            },
        }
    }

    /// Forgets past phonemes; returns how many.
    pub fn forget_before(&mut self, horizon_s: f64) -> usize {
        match self {
            Engine::Phonemes(e) => e.scheduler.forget_before(horizon_s),
            Engine::AudioOnly(_) => 0,
        }
    }

    /// Settles weights from the new frames and keeps the timeline's window on `now_s`.
    pub fn settle_and_refresh(&mut self, now_s: f64) {
        if let Engine::Phonemes(e) = self {
            let hop = e.analyzer.hop_s();
            e.scheduler.settle(&e.history, hop);
            e.scheduler.refresh(now_s);
        }
    }

    /// The source weights at `t` (direct mode: exact at any `t`).
    pub fn sources_at(&mut self, t: f64, out: &mut [f32; SOURCE_COUNT]) {
        match self {
            Engine::Phonemes(e) => e.scheduler.sample(t, out),
            Engine::AudioOnly(e) => *out = e.track().sources_at(t),
        }
    }

    /// A value the worker can publish, of this engine's kind.
    pub fn published(&self) -> Published {
        match self {
            Engine::Phonemes(e) => Published::Timeline(e.scheduler.timeline().clone()),
            Engine::AudioOnly(e) => Published::Sources(e.track().clone()),
        }
    }

    /// A number that changes whenever the output may have changed.
    pub fn generation(&self) -> u64 {
        match self {
            Engine::Phonemes(e) => e.scheduler.generation(),
            Engine::AudioOnly(e) => e.track().emitted() + u64::from(e.flushed),
        }
    }

    /// The times at which the published output is exact (all times in audio-only mode).
    pub fn zone(&self) -> (f64, f64) {
        match self {
            Engine::Phonemes(e) => e.scheduler.zone(),
            Engine::AudioOnly(_) => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }
}
