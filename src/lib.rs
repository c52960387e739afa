//! # lipsync
//!
//! Real-time emotional lip sync for game characters: timestamped phonemes (from a TTS engine
//! or a forced aligner) plus the live audio of the same speech become per-frame blendshape
//! weights for any rig. The method is Charalambous, Yumak & van der Stappen, *Audio-driven
//! emotional speech animation for interactive virtual characters* (CAVW 2019), with running
//! statistics in place of the paper's whole-clip means.
//!
//! Modules follow the data flow:
//!
//! - [`analysis`]: pitch (F0), intensity and running statistics from the audio, per 10 ms hop;
//!   no allocation per hop.
//! - [`phoneme`]: ARPAbet, SAMPA/X-SAMPA and IPA symbols, with their classes.
//! - [`viseme`]: the paper's viseme set and the phoneme → viseme mapping.
//! - [`rig`]: viseme weights → a character rig's blendshape channels.
//! - [`schedule`]: the live phoneme set and its viseme timeline.
//! - [`stream`]: the real-time session: audio ring, phoneme channel, `sample(t)`, worker mode.
//! - [`formats`]: phoneme timing files (TextGrid, PocketSphinx JSON, Polly marks, TSV) and WAV.
//! - [`synth`]: test signals with known F0, and a scorer for pitch tracks.
//! - [`plot`]: viseme curves over time as a PNG, like the paper's Figure 5.
//! - [`html`]: a self-contained browser preview page: player, curves, and a 2D mouth.
//! - [`audio_only`]: visemes from audio alone (microphones), with a declared delay.
//! - [`ffi`]: the C ABI (`include/lipsync.h`).
//!
//! Thread safety is stated on each type. Nothing in this crate spawns a thread unless a type's
//! documentation says so.

#![deny(unsafe_code)]

pub mod analysis;
pub mod audio_only;
pub mod bake;
pub mod coarticulation;
pub mod expressive;
#[allow(unsafe_code, reason = "the C ABI: every unsafe and no_mangle lives here")]
pub mod ffi;
pub mod formats;
pub mod html;
pub mod phoneme;
pub mod plot;
pub mod rig;
pub mod schedule;
pub mod stream;
pub mod synth;
pub mod viseme;

/// The crate version, as in `Cargo.toml`.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
