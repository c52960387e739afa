//! The game thread's half: sampling weights, counters, and the fixed figures (latency, clock, channels).

use std::ffi::c_char;

use super::{handle, lipsync_session, Runner, GONE};
use crate::ffi::result::{lipsync_status, Failure};
use crate::stream::SampleError;

/// Session latency figures, in seconds (see the README's latency section). For the stream to
/// equal an offline bake, phonemes must be known `phoneme_lead_s` plus the longest phoneme
/// ahead of the sampling time, and audio must have arrived `max_onset_s` plus the longest
/// phoneme plus `weight_settle_s` ahead of it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct lipsync_latency {
    /// How far past a frame's centre the analyser reads.
    pub analysis_lookahead_s: f64,
    /// How long after a phoneme ends its audio must have arrived for its weight to be final.
    pub weight_settle_s: f64,
    /// The longest onset: a phoneme known less than this before its start begins late.
    pub max_onset_s: f64,
    /// How far ahead of a sampling time phonemes must be known, beyond the longest phoneme.
    pub phoneme_lead_s: f64,
}

/// Session counters (monotonic since `lipsync_session_new`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct lipsync_counters {
    /// Audio frames dropped because the ring was full (`sample`/`update` not called often
    /// enough).
    pub dropped_frames: u64,
    /// Phonemes whose onset had passed when they were scheduled.
    pub late_phonemes: u64,
    /// Unknown phoneme symbols seen.
    pub unknown_symbols: u64,
    /// Phonemes refused (queue full, invalid times).
    pub rejected_phonemes: u64,
    /// Phonemes dropped because more than `max_phonemes` were scheduled.
    pub evicted_phonemes: u64,
}

/// Writes the weights at time `t_s` (seconds on the audio clock: usually the engine's playback
/// position) into `out`: exactly `lipsync_session_channel_count()` floats, each 0–1, in
/// `lipsync_session_channel_name` order. Any frame rate, variable steps, and backwards
/// (scrubbing). It first drains the pending audio and phonemes (`lipsync_session_update`).
///
/// The clock: the latest sampling time is the session's "now", against which later phonemes
/// are judged late and past ones forgotten, but "now" never runs more than 0.5 s
/// (`CLOCK_LEAD_S`) ahead of the audio clock (`lipsync_session_audio_clock_s`) and never moves
/// back. Any finite `t_s` is answered, yet a wrong one (1e300, a frame time in milliseconds,
/// 60 s while the audio is at 1 s) cannot silence the session: phonemes that start more than
/// 0.5 s plus `lipsync_latency.phoneme_lead_s` ahead of the audio clock animate exactly as in
/// a fresh session. Sample at the playback position, which trails the audio pushed; a session
/// that is never given audio keeps "now" at 0.5 s and forgets no phonemes.
///
/// Errors: NULL `session`/`out` → `LIPSYNC_STATUS_NULL_ARGUMENT`; `len` below the channel
/// count → `LIPSYNC_STATUS_BUFFER_TOO_SMALL`; `t_s` not finite →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`; another `sample`/`update`/`counters` running →
/// `LIPSYNC_STATUS_BUSY`. `out` is untouched on failure.
///
/// One thread at a time (the game thread), concurrently with `push_*`, `clear_after` and the
/// getters. No lock and no allocation on success; not meant for the audio thread (it runs the
/// analysis).
///
/// # Safety
/// `session` is NULL or a live handle; `out` is NULL or points to `len` writable floats.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_sample(
    session: *mut lipsync_session,
    t_s: f64,
    out: *mut f32,
    len: usize,
) -> lipsync_status {
    ffi_guard!("lipsync_session_sample", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_sample: session is NULL"))? };
        try_non_null!(out, "lipsync_session_sample: out");
        let needed = h.channel_names.len();
        if len < needed {
            return Err(Failure::new(
                lipsync_status::BufferTooSmall,
                format!("out holds {len} floats, the rig has {needed} channels"),
            ));
        }
        if !t_s.is_finite() {
            return Err(Failure::new(
                lipsync_status::InvalidArgument,
                format!("t_s {t_s} is not finite"),
            ));
        }
        h.with_session(|s| {
            // SAFETY: non-NULL and `len` writable floats by the caller's contract; `len >=
            // needed > 0` floats fit in memory, so the size fits in `isize`.
            let out = unsafe { std::slice::from_raw_parts_mut(out, len) };
            if matches!(s, Runner::Gone) {
                return Err(GONE);
            }
            s.sample(t_s, out).map(|_| ()).map_err(|e| {
                let status = match e {
                    SampleError::BufferTooSmall { .. } => lipsync_status::BufferTooSmall,
                    SampleError::InvalidTime => lipsync_status::InvalidArgument,
                };
                Failure::new(status, e.to_string())
            })
        })
    })
}

/// Writes the session's counters to `*out` (untouched on failure). Same thread rules as
/// `lipsync_session_sample` (it reads the session half).
///
/// # Safety
/// `session` is NULL or a live handle; `out` is NULL or valid for writing one
/// `lipsync_counters`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_counters(
    session: *const lipsync_session,
    out: *mut lipsync_counters,
) -> lipsync_status {
    ffi_guard!("lipsync_session_counters", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_counters: session is NULL"))? };
        try_non_null!(out, "lipsync_session_counters: out");
        let c = h.with_session(|r| r.counters())?;
        let counters = lipsync_counters {
            dropped_frames: c.dropped_frames,
            late_phonemes: c.late_phonemes,
            unknown_symbols: c.unknown_symbols,
            rejected_phonemes: c.rejected_phonemes,
            evicted_phonemes: c.evicted_phonemes,
        };
        // SAFETY: non-NULL and valid for a write by the caller's contract.
        unsafe { out.write(counters) };
        Ok(())
    })
}

/// Writes the session's latency figures to `*out` (untouched on failure). Fixed when the
/// session is made. Any thread; audio-thread safe.
///
/// # Safety
/// `session` is NULL or a live handle; `out` is NULL or valid for writing one
/// `lipsync_latency`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_latency(
    session: *const lipsync_session,
    out: *mut lipsync_latency,
) -> lipsync_status {
    ffi_guard!("lipsync_session_latency", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_latency: session is NULL"))? };
        try_non_null!(out, "lipsync_session_latency: out");
        // SAFETY: non-NULL and valid for a write by the caller's contract.
        unsafe { out.write(h.latency) };
        Ok(())
    })
}

/// The audio clock in seconds: frames handed to `lipsync_session_push_audio` so far (dropped
/// ones included) over the sample rate — the time base of every phoneme and `sample` time, so a
/// TTS can anchor its events to it. 0 for a NULL `session`. Any thread, concurrently with
/// everything but `free`; audio-thread safe (one atomic load). Works on a poisoned handle.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_audio_clock_s(session: *const lipsync_session) -> f64 {
    ffi_guard_or!("lipsync_session_audio_clock_s", 0.0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_audio_clock_s: session is NULL"))? };
        Ok(h.clock.seconds())
    })
}

/// How far the output runs behind the audio clock, in seconds: in `"mode": "audio_only"` the
/// estimator's delay (sample at most this far behind the newest audio pushed, or delay
/// playback by it, like OVRLipSync's `frameDelay`); in a recogniser or live text session the
/// declared delay of its decoder (`lipsync_session_new_recogniser`); 0 in the phoneme mode,
/// whose timing comes from the phonemes. 0 for a NULL `session`. Any thread, concurrently with everything but
/// `free`; audio-thread safe. Works on a poisoned handle.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_output_delay_s(session: *const lipsync_session) -> f64 {
    ffi_guard_or!("lipsync_session_output_delay_s", 0.0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_output_delay_s: session is NULL"))? };
        Ok(h.output_delay_s)
    })
}

/// The number of floats `lipsync_session_sample` writes: the rig's channel count. 0 for a NULL
/// `session`. Any thread, concurrently with everything but `free`; audio-thread safe. Works on
/// a poisoned handle.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_channel_count(session: *const lipsync_session) -> usize {
    ffi_guard_or!("lipsync_session_channel_count", 0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_channel_count: session is NULL"))? };
        Ok(h.channel_names.len())
    })
}

/// The name of output channel `index` (e.g. `"jawOpen"`), NUL-terminated UTF-8 owned by the
/// session and valid until `lipsync_session_free`; NULL when `session` is NULL or `index` is
/// out of range (with a static last-error message). Any thread, concurrently with everything
/// but `free`; audio-thread safe. Works on a poisoned handle.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_channel_name(
    session: *const lipsync_session,
    index: usize,
) -> *const c_char {
    ffi_guard_or!("lipsync_session_channel_name", std::ptr::null(), {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_channel_name: session is NULL"))? };
        h.channel_names
            .get(index)
            .map(|n| n.as_ptr())
            .ok_or(Failure::fixed(
                lipsync_status::InvalidArgument,
                c"lipsync_session_channel_name: index is out of range (see lipsync_session_channel_count)",
            ))
    })
}
