//! The audio thread's half: pushing audio into the ring.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::Ordering;

use super::{handle, lipsync_session, Claim, AUDIO_BUSY};
use crate::ffi::result::{lipsync_status, Failure};

/// Pushes `frames` frames of interleaved float audio (`channels` samples per frame, as
/// configured; downmixed to mono) from the audio thread. Times on the audio clock count the
/// frames pushed here.
///
/// **Audio-thread safe**: wait-free, no allocation, no lock, no logging — on failure too (the
/// last-error message is static). Call it from exactly one audio thread at a time; it may run
/// concurrently with every other call but `free`. When the ring is full (`sample`/`update` not
/// called for longer than `ring_s`), the newest frames are dropped, counted in
/// `lipsync_counters.dropped_frames`, and the call still returns `LIPSYNC_STATUS_OK`; the
/// clock stays right. Audio that runs more than the config's `history_s` ahead of the sampling
/// time makes the session forget the phonemes being sampled: keep the audio near playback.
///
/// Errors: NULL `session` or `interleaved` gives `LIPSYNC_STATUS_NULL_ARGUMENT` (even with
/// `frames == 0`); `frames * channels` overflowing gives `LIPSYNC_STATUS_INVALID_ARGUMENT`; a
/// second concurrent caller gets `LIPSYNC_STATUS_BUSY`; a poisoned handle
/// `LIPSYNC_STATUS_POISONED`.
///
/// # Safety
/// `session` is NULL or a live handle; `interleaved` is NULL or points to `frames * channels`
/// readable floats.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_push_audio(
    session: *mut lipsync_session,
    interleaved: *const f32,
    frames: usize,
) -> lipsync_status {
    ffi_guard!("lipsync_session_push_audio", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_push_audio: session is NULL"))? };
        try_non_null!(interleaved, "lipsync_session_push_audio: interleaved");
        h.check_poison()?;
        let len = frames
            .checked_mul(h.audio_channels)
            .filter(|n| {
                n.checked_mul(size_of::<f32>())
                    .is_some_and(|b| b <= isize::MAX as usize)
            })
            .ok_or(Failure::fixed(
                lipsync_status::InvalidArgument,
                c"lipsync_session_push_audio: frames * channels overflows",
            ))?;
        // SAFETY: non-NULL, and `len` readable floats by the caller's contract; `len` bytes fit
        // in `isize` (checked above).
        let samples = unsafe { std::slice::from_raw_parts(interleaved, len) };
        let _claim = Claim::take(&h.audio_busy).ok_or(AUDIO_BUSY)?;
        // SAFETY: `_claim` holds `audio_busy` until the end of this block, so this is the only
        // reference to the audio half (see the `Sync` impl).
        let audio = unsafe { &mut *h.audio.get() };
        match catch_unwind(AssertUnwindSafe(|| audio.push_audio(samples))) {
            Ok(()) => Ok(()),
            Err(_) => {
                h.poisoned.store(true, Ordering::Release);
                Err(Failure::panicked())
            }
        }
    })
}
