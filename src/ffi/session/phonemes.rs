//! Phonemes in: one, a batch, and revising the future (any thread).

use std::ffi::c_char;

use super::{handle, lipsync_session, push_failure, utf8};
use crate::ffi::result::{lipsync_status, Failure};

/// One phoneme for `lipsync_session_push_phonemes`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct lipsync_phoneme {
    /// The symbol, NUL-terminated UTF-8 (ARPAbet, SAMPA/X-SAMPA or IPA); `""`, `"sil"`, `"sp"`
    /// or `"_"` is a pause. Borrowed for the call only.
    pub symbol: *const c_char,
    /// Start, seconds on the audio clock (frames pushed since the stream began / sample rate).
    pub start_s: f64,
    /// End, seconds on the audio clock; greater than `start_s`.
    pub end_s: f64,
}

/// Schedules one phoneme spanning `[start_s, end_s)` on the audio clock. `symbol` is
/// NUL-terminated UTF-8 in the configured alphabet (ARPAbet with optional stress digit,
/// SAMPA/X-SAMPA, IPA); `""`, `"sil"`, `"sp"` or `"_"` is a pause. It is queued and scheduled
/// at the next `sample`/`update`; push it at least `lipsync_latency.phoneme_lead_s` before its
/// start for a full onset.
///
/// Errors: NULL `session`/`symbol` → `LIPSYNC_STATUS_NULL_ARGUMENT`; not UTF-8, or times not
/// finite with `0 <= start_s < end_s <= 1e7` → `LIPSYNC_STATUS_INVALID_ARGUMENT`; an unknown
/// symbol → `LIPSYNC_STATUS_UNKNOWN_PHONEME`; the queue full → `LIPSYNC_STATUS_QUEUE_FULL`.
/// Nothing is queued on failure.
///
/// Any thread, concurrently with every call but `free`. Not audio-thread safe (parses; the
/// queue may take a lock; failures allocate their message). `symbol` is borrowed for the call.
///
/// # Safety
/// `session` is NULL or a live handle; `symbol` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_push_phoneme(
    session: *mut lipsync_session,
    symbol: *const c_char,
    start_s: f64,
    end_s: f64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_push_phoneme", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_push_phoneme: session is NULL"))? };
        try_non_null!(symbol, "lipsync_session_push_phoneme: symbol");
        h.check_poison()?;
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        let symbol = unsafe { utf8(symbol, "symbol")? };
        h.phonemes
            .push_phoneme(symbol, start_s, end_s)
            .map_err(push_failure)
    })
}

/// Schedules `count` phonemes at once, all or nothing: every item is checked (and the alphabet
/// detected from the whole batch), then room for the whole batch is reserved in one atomic
/// step before any is queued, so under any concurrency a call queues all its items or none.
/// Errors as for `lipsync_session_push_phoneme` (an item's NULL symbol →
/// `LIPSYNC_STATUS_NULL_ARGUMENT`); the last error names the item's index. A `count` above
/// `max_phonemes` is `LIPSYNC_STATUS_QUEUE_FULL` before any item is read or any memory is
/// allocated. NULL `items` is `LIPSYNC_STATUS_NULL_ARGUMENT` even
/// with `count == 0`; `count == 0` with non-NULL `items` queues nothing and succeeds.
///
/// Any thread, concurrently with every call but `free`. Not audio-thread safe (allocates).
///
/// # Safety
/// `session` is NULL or a live handle; `items` is NULL or points to `count` readable
/// `lipsync_phoneme`s whose `symbol`s are NULL or NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_push_phonemes(
    session: *mut lipsync_session,
    items: *const lipsync_phoneme,
    count: usize,
) -> lipsync_status {
    ffi_guard!("lipsync_session_push_phonemes", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_push_phonemes: session is NULL"))? };
        try_non_null!(items, "lipsync_session_push_phonemes: items");
        h.check_poison()?;
        if count
            .checked_mul(size_of::<lipsync_phoneme>())
            .is_none_or(|b| b > isize::MAX as usize)
        {
            return Err(Failure::new(lipsync_status::InvalidArgument, "count overflows"));
        }
        // Bounded before anything proportional to `count` is read or allocated: a batch larger
        // than `max_phonemes` can never fit.
        h.phonemes.check_batch_len(count).map_err(push_failure)?;
        // SAFETY: non-NULL, `count` readable items by the caller's contract; the size fits in
        // `isize` (checked above).
        let items = unsafe { std::slice::from_raw_parts(items, count) };
        let mut batch = Vec::with_capacity(count);
        for (i, item) in items.iter().enumerate() {
            if item.symbol.is_null() {
                return Err(Failure::new(
                    lipsync_status::NullArgument,
                    format!("items[{i}].symbol is NULL"),
                ));
            }
            // SAFETY: non-NULL and NUL-terminated by the caller's contract.
            let symbol = unsafe { utf8(item.symbol, "symbol") }.map_err(|_| {
                Failure::new(
                    lipsync_status::InvalidArgument,
                    format!("items[{i}].symbol is not valid UTF-8"),
                )
            })?;
            batch.push((symbol, item.start_s, item.end_s));
        }
        h.phonemes.push_phonemes(&batch).map_err(push_failure)
    })
}

/// Barge-in: cancels every phoneme scheduled after `t_s` (one spanning it is cut there, or
/// cancelled too when it already shows and `t_s` is that close to the last sampled time); the
/// mouth relaxes smoothly from its current shape. A phoneme pushed again right after the cut
/// with the same start and symbol, before the next `sample`, is a revision: it keeps the
/// arrival of the one it replaces. Takes effect at the next `sample`/`update`.
///
/// Errors: NULL `session` → `LIPSYNC_STATUS_NULL_ARGUMENT`; `t_s` not finite →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT` ("invalid barge-in time"); the queue full →
/// `LIPSYNC_STATUS_QUEUE_FULL`. Any thread, concurrently with every call but `free`. Not
/// audio-thread safe.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_clear_after(
    session: *mut lipsync_session,
    t_s: f64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_clear_after", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_clear_after: session is NULL"))? };
        h.check_poison()?;
        h.phonemes.clear_after(t_s).map_err(push_failure)
    })
}
