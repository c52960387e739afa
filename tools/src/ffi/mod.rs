//! Foreign functions the tools call: every `unsafe` block of the tools crate lives here.
//!
//! - `espeak` (feature `espeak`): espeak-ng's C API, for the TTS-driven NPC example.

/// espeak-ng's C API (feature `espeak`, links `libespeak-ng`; Debian `libespeak-ng-dev`).
#[cfg(feature = "espeak")]
pub mod espeak;
