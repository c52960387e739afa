//! # lipsync-tools
//!
//! The offline tools around the `lipsync` runtime; nothing here is linked by a game.
//!
//! - The `lipsync` command line (`src/bin/lipsync/`): `analyze`, `bake`, and batch baking of a
//!   folder in parallel (rayon) with a progress bar (indicatif).
//! - [`plot`]: viseme curves over time as a PNG, like the paper's Figure 5.
//! - [`html`]: a self-contained browser preview page: player, curves, and a 2D mouth.
//! - [`train`]: the audio-only profile trainer (fits profiles from scratch; calibration is
//!   the runtime's).
//! - [`ffi`]: foreign bindings; `ffi::espeak` (feature `espeak`) is espeak-ng's C API for the
//!   TTS-driven NPC example (`examples/tts_npc.rs`).
//!
//! Thread safety is stated on each item. Everything here allocates: keep it off the audio
//! thread.

#![deny(unsafe_code)]

#[allow(
    unsafe_code,
    reason = "foreign bindings: every unsafe of the tools lives here"
)]
pub mod ffi;
pub mod html;
pub mod plot;
pub mod train;
