//! The C ABI: every `unsafe` block and every `#[no_mangle]` export of the crate lives here.
//!
//! The exports are generated into the checked-in `include/lipsync.h` by cbindgen (with
//! `cbindgen.toml`; `tests/header_drift.rs` fails when the two drift apart and rewrites the
//! header under `LIPSYNC_BLESS_HEADER=1`). The Rust doc comments on the exports *are* the C
//! documentation.
//!
//! # Conventions
//!
//! - One opaque handle, [`lipsync_session`], made by [`lipsync_session_new`] (phonemes from
//!   the caller, or audio-only), [`lipsync_session_new_recogniser`] (phonemes from the
//!   recogniser: the microphone on human speech) or [`lipsync_session_new_live_text`]
//!   (phonemes from live alignment of pushed text), and released by [`lipsync_session_free`]
//!   (which accepts NULL); every mode is driven by the same calls; and [`lipsync_profiles`] for an audio-only
//!   calibration ([`lipsync_audio_only_calibrate`], [`lipsync_profiles_free`]). One string the
//!   caller owns, from [`lipsync_recogniser_cepstral_mean`] (the recogniser calibrated to a
//!   player's voice), released by [`lipsync_string_free`].
//! - Every fallible call returns a [`lipsync_status`]; the values are never renumbered.
//!   Outputs go in trailing out-parameters that are written only on success.
//! - A NULL pointer argument gives [`lipsync_status::NullArgument`], never a crash.
//! - Every export runs inside a panic guard. A panic inside a call that touched the session
//!   gives [`lipsync_status::Panic`] and poisons the handle: later calls on it return
//!   [`lipsync_status::Poisoned`] (only `free`, `channel_count`, `channel_name` and `latency`
//!   still work).
//! - [`lipsync_last_error`] gives this thread's last failure message (never NULL).
//!
//! # Threads
//!
//! | call | may run on | concurrently with | audio-thread safe |
//! |---|---|---|---|
//! | `push_audio` | exactly one audio thread | every other call but `free` | yes: wait-free, no allocation, no lock, also on failure |
//! | `push_phoneme`, `push_phonemes`, `push_timing`, `clear_after` | any thread | each other and every call but `free` | no (parse, allocate on failure, the channel may lock) |
//! | `sample`, `update`, `counters`, `flush_audio`, `analysed_s` | one thread at a time (the game thread) | `push_*`, `clear_after`, the getters | no lock, no allocation on success; not meant for the audio thread (`flush_audio` in worker mode waits for the worker's next poll) |
//! | `push_text`, `push_text_at`, `clear_text_after` (live text sessions) | any thread | each other and every call but `free` | no (pronounce, allocate) |
//! | `new_recogniser`, `new_live_text` | any thread (a loading thread: the recogniser ~10–20 ms, the live text aligner ~0.1–0.25 s, most of it the dictionary) | everything | no (load the model, spawn the decoder thread) |
//! | `decoded_s` | any thread | everything but `free` | yes |
//! | `start_worker` | the game thread, once | `push_*`, `clear_after`, the getters | no (spawns a thread) |
//! | `channel_count`, `channel_name`, `latency` | any thread | everything but `free` | yes |
//! | `version`, `status_str`, `last_error` | any thread | everything | yes |
//! | `audio_only_calibrate`, `profiles_json`, `profiles_free` | any thread (a loading or worker thread: calibration takes ~50 ms for a few seconds of takes) | everything (free: nothing on the same profiles) | no |
//! | `aligner_new`, `aligner_align`, `alignment_*`, `aligner_free` | any thread (a loading thread: alignment decodes the clip, ~1/40 of its duration) | everything (`align`: one thread at a time per aligner, else `BUSY`) | no |
//! | `free` | any thread | nothing on the same handle | no |
//!
//! Breaking the "one thread at a time" rules does not cause undefined behaviour: each half of
//! the handle (audio, session) is claimed with one compare-and-swap, and a second caller gets
//! [`lipsync_status::Busy`] instead of a data race.

#![expect(non_camel_case_types, reason = "C naming: the exported types are lipsync_*")]

#[macro_use]
mod guard;
mod align;
mod calibration;
mod cast;
mod decoded;
/// The PocketSphinx phone decoder behind `crate::recognise` (feature `pocketsphinx`): imports
/// only, nothing exported, so it stays out of the header.
///
/// cbindgen:ignore
#[cfg(feature = "pocketsphinx")]
pub(crate) mod pocketsphinx;
mod result;
mod session;
mod timing;
mod worker;

pub use align::{
    lipsync_aligner, lipsync_aligner_align, lipsync_aligner_free, lipsync_aligner_new, lipsync_alignment,
    lipsync_alignment_free, lipsync_alignment_phoneme_count, lipsync_alignment_phonemes,
    lipsync_alignment_unknown_word_count,
};
pub use calibration::{
    lipsync_audio_only_calibrate, lipsync_calibration_take, lipsync_profiles, lipsync_profiles_free,
    lipsync_profiles_json,
};
pub use decoded::{
    lipsync_recogniser_cepstral_mean, lipsync_session_clear_text_after, lipsync_session_decoded_s,
    lipsync_session_new_live_text, lipsync_session_new_recogniser, lipsync_session_push_text,
    lipsync_session_push_text_at, lipsync_string_free,
};
pub use result::{lipsync_last_error, lipsync_status, lipsync_status_str};
pub use session::{
    lipsync_counters, lipsync_latency, lipsync_phoneme, lipsync_session, lipsync_session_audio_clock_s,
    lipsync_session_channel_count, lipsync_session_channel_name, lipsync_session_clear_after,
    lipsync_session_counters, lipsync_session_free, lipsync_session_latency, lipsync_session_new,
    lipsync_session_output_delay_s, lipsync_session_push_audio, lipsync_session_push_phoneme,
    lipsync_session_push_phonemes, lipsync_session_sample,
};
pub use timing::{lipsync_session_push_timing, lipsync_timing_format};
pub use worker::{
    lipsync_session_analysed_s, lipsync_session_flush_audio, lipsync_session_start_worker,
    lipsync_session_update,
};

use std::ffi::c_char;

/// The library version (`MAJOR.MINOR.PATCH`, as in Cargo.toml), a static NUL-terminated
/// string: never NULL, never freed. The header's `LIPSYNC_VERSION_*` macros give the version
/// the header was generated for. Any thread; audio-thread safe.
#[no_mangle]
pub extern "C" fn lipsync_version() -> *const c_char {
    const VERSION: &std::ffi::CStr = cstr!(env!("CARGO_PKG_VERSION"));
    VERSION.as_ptr()
}
