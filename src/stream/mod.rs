//! The streaming runtime: what a game engine calls every audio block and every frame.
//!
//! ```text
//!  audio thread ──AudioInput::push_audio──▶ [SPSC ring] ──▶ analyzer ──▶ frame history ─┐
//!  any thread ──PhonemeInput::push_phoneme──▶ [bounded channel] ──▶ scheduler ──────────┤
//!  game thread ──Session::sample(t)──────────────────────────────────────────────────────┴▶ weights
//! ```
//!
//! | call | thread | real-time safe |
//! |---|---|---|
//! | [`AudioInput::push_audio`] | the one audio thread | yes: wait-free, no allocation |
//! | [`PhonemeInput::push_phoneme`], `push_phonemes`, `clear_after` | any | no (parses; may lock inside the channel) |
//! | [`Session::sample`], [`Session::update`], [`Session::flush_audio`] | the game thread (one at a time) | no lock, no allocation |
//! | [`Sampler::sample`] (worker mode, [`Session::into_worker`]) | the game thread | only reads: no lock, no allocation |
//! | [`Sampler::flush_audio`], [`Sampler::covers`] | the game thread | wait-free |
//!
//! The session runs one of two engines, chosen by [`SessionConfig::mode`] ([`Mode`]): phoneme
//! mode (analysis, the phoneme store and a timeline window around the sampling time) or
//! audio-only mode (the viseme estimator). Each works directly and in worker mode. The offline
//! bake ([`crate::bake::bake`]) is a session fed the whole clip, so a stream with the
//! documented lead equals it by construction.
//!
//! All times are seconds on the audio clock: frames pushed since the stream began (dropped
//! ones included) over the sample rate.

mod audio;
mod config;
/// The phoneme-mode session fed by a decoder thread (the recogniser's and the live aligner's).
#[cfg(feature = "pocketsphinx")]
pub(crate) mod decoded;
mod engine;
mod phonemes;
mod session;
mod worker;

pub use audio::{AudioClock, AudioInput, CLOCK_LEAD_S};
pub(crate) use config::Resolved;
pub use config::{ConfigError, SessionConfig, VoiceSpec, DEFAULT_MAX_PHONEMES};
pub use phonemes::{PhonemeInput, PushError, MAX_TIME_S};
pub(crate) use session::Build;
pub use session::{Counters, Latency, Mode, SampleError, Session, SessionError, MAX_DRAIN_FRAMES};
pub use worker::{Sampler, Worker};
