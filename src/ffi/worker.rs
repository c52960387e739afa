//! The worker and flush exports of `lipsync_session`: `update`, `flush_audio`, `analysed_s`
//! and `start_worker` (how the session half runs; the handle itself is in `session/mod.rs`).

use super::result::{lipsync_status, Failure};
use super::session::{handle, lipsync_session, Runner, GONE};

/// Drains pending audio and phonemes and runs the analysis, without sampling; `sample` does
/// it too. Call it to spread the work (e.g. once per engine tick, before `sample`) or to keep
/// the audio ring from overflowing while not sampling. One call analyses at most 48 000 audio
/// frames (1 s at 48 kHz; `MAX_DRAIN_FRAMES`, twice that when dropped frames are filled in),
/// so its cost is bounded whatever `ring_s` and the rate; a larger backlog is analysed over the
/// next calls. Same thread rules and errors as `lipsync_session_sample`. No lock, no
/// allocation.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_update(session: *mut lipsync_session) -> lipsync_status {
    ffi_guard!("lipsync_session_update", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_update: session is NULL"))? };
        h.with_session(|r| match r {
            Runner::Direct(s) => {
                s.update();
                Ok(())
            }
            // The worker drains on its own.
            Runner::Worker(..) => Ok(()),
            Runner::Gone => Err(GONE),
        })
    })
}

/// Declares the audio pushed so far complete: drains it and analyses it to its end, as
/// `lipsync bake` does at a clip's end, so the last phonemes of an utterance settle and its last
/// frames equal the bake's. Later audio continues on the same clock (a session can speak many
/// utterances); the end-of-audio analysis it supersedes is redone. Call it after pushing an
/// utterance's last block (from any thread but the audio thread, once that block is pushed).
/// In worker mode the worker does it on its next poll. A recogniser or live text session's
/// decoder thread first decodes what it holds and queues its final phonemes (this call waits
/// for it while it progresses); `LIPSYNC_STATUS_BUSY` if it made no progress for 2 s or had not
/// finished in 10 s (the session's audio is flushed all the same, and the decoder ends its
/// utterance when it gets to it). Same thread rules and errors as `lipsync_session_update`. No lock, no allocation.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_flush_audio(session: *mut lipsync_session) -> lipsync_status {
    ffi_guard!("lipsync_session_flush_audio", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_flush_audio: session is NULL"))? };
        h.check_poison()?;
        // A recogniser or live text session: its decoder first decodes what it holds.
        let decoder_finished = h.source.flush_decoder();
        // What the call returns once the session itself has flushed.
        let decoder_outcome = if decoder_finished {
            Ok(())
        } else {
            Err(Failure::fixed(
                lipsync_status::Busy,
                c"lipsync_session_flush_audio: the decoder made no progress for 2 s or had not finished in 10 s (it ends its utterance when it gets to it)",
            ))
        };
        h.with_session(|r| match r {
            Runner::Direct(s) => {
                s.flush_audio();
                decoder_outcome
            }
            Runner::Worker(_, sampler) => {
                // Wait for the worker's next poll (at most a poll period, by design a few ms),
                // so that a sample after this call sees the flushed end.
                sampler.flush_audio();
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
                while !sampler.flush_done() {
                    if std::time::Instant::now() > deadline {
                        return Err(Failure::fixed(
                            lipsync_status::Busy,
                            c"lipsync_session_flush_audio: the worker did not flush within 2 s (it flushes on its next poll)",
                        ));
                    }
                    std::thread::sleep(std::time::Duration::from_micros(200));
                }
                decoder_outcome
            }
            Runner::Gone => Err(GONE),
        })
    })
}

/// Seconds of audio the output includes: analysed so far in direct mode (what `update` or
/// `sample` has drained), analysed and published by the worker in worker mode. A caller that
/// needs exact weights at `t` waits until this passes `t` plus the lead in `lipsync_latency`
/// (see the README's latency section). 0 for a NULL `session`. Same thread rules as
/// `lipsync_session_sample`; no lock, no allocation.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_analysed_s(session: *mut lipsync_session) -> f64 {
    ffi_guard_or!("lipsync_session_analysed_s", 0.0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_analysed_s: session is NULL"))? };
        h.with_session(|r| match r {
            Runner::Direct(s) => Ok(s.analysed_s()),
            Runner::Worker(_, sampler) => Ok(sampler.analysed_s()),
            Runner::Gone => Err(GONE),
        })
    })
}

/// Moves the draining and analysis onto a worker thread that polls every `poll_s` seconds
/// (0.001–0.1; a few milliseconds is plenty for 60 fps). Afterwards `sample` only reads what
/// the worker published (no analysis on the calling thread), `update` does nothing, and
/// `flush_audio` is done on the worker's next poll. Both modes work this way. The thread stops
/// in `lipsync_session_free`. A second call, or a poll outside the range, is
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`. Same thread rules as `lipsync_session_sample`; allocates
/// (spawns a thread): not for the audio thread.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_start_worker(
    session: *mut lipsync_session,
    poll_s: f64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_start_worker", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_start_worker: session is NULL"))? };
        if !(0.001..=0.1).contains(&poll_s) {
            return Err(Failure::new(
                lipsync_status::InvalidArgument,
                format!("poll_s {poll_s} is not within 0.001–0.1"),
            ));
        }
        h.with_session(|r| {
            if !matches!(r, Runner::Direct(_)) {
                return Err(Failure::fixed(
                    lipsync_status::InvalidArgument,
                    c"lipsync_session_start_worker: the session already runs a worker",
                ));
            }
            let Runner::Direct(session) = std::mem::replace(r, Runner::Gone) else {
                return Err(GONE);
            };
            let (worker, sampler) = session
                .into_worker(std::time::Duration::from_secs_f64(poll_s))
                .map_err(|e| Failure::new(lipsync_status::InvalidArgument, format!("worker thread: {e}")))?;
            *r = Runner::Worker(worker, sampler);
            Ok(())
        })
    })
}
