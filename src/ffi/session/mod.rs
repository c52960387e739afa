//! `lipsync_session`: the streaming session behind one C handle. This module holds the handle
//! (its halves, their claims, poisoning) and the helpers the other ffi modules share; the
//! exports are split by the data flow: [`lifecycle`] (new, free), [`audio`] (the audio thread's
//! push), [`phonemes`] (phonemes in, any thread) and [`sampling`] (the game thread's reads).

// In the data flow's order, which is the header's (cbindgen reads the modules in this order;
// blank lines keep rustfmt from sorting them).
mod lifecycle;

mod audio;

mod phonemes;

mod sampling;

pub use audio::lipsync_session_push_audio;
pub use lifecycle::{lipsync_session_free, lipsync_session_new};
pub use phonemes::{
    lipsync_phoneme, lipsync_session_clear_after, lipsync_session_push_phoneme, lipsync_session_push_phonemes,
};
pub use sampling::{
    lipsync_counters, lipsync_latency, lipsync_session_audio_clock_s, lipsync_session_channel_count,
    lipsync_session_channel_name, lipsync_session_counters, lipsync_session_latency,
    lipsync_session_output_delay_s, lipsync_session_sample,
};

use std::cell::UnsafeCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use super::cast::{BoxCastPtr, Castable};
use super::decoded::{AudioHalf, Source};
use super::result::{lipsync_status, Failure};
use crate::stream::{Counters, PhonemeInput, PushError, SampleError, Sampler, Session, Worker};

/// How the session half runs: on the caller's thread, or on a worker thread
/// (`lipsync_session_start_worker`).
pub(super) enum Runner {
    /// `sample` and `update` drain and analyse on the calling thread.
    Direct(Session),
    /// A worker thread drains and analyses; `sample` only reads what it published.
    Worker(
        #[expect(
            dead_code,
            reason = "owned so that freeing the handle stops and joins the thread"
        )]
        Worker,
        Sampler,
    ),
    /// The worker thread could not be started; the session is gone.
    Gone,
}

pub(super) const GONE: Failure = Failure::fixed(
    lipsync_status::InvalidArgument,
    c"the session's worker thread could not be started and the session is gone; free it",
);

impl Runner {
    fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, SampleError> {
        match self {
            Runner::Direct(s) => s.sample(t, out),
            Runner::Worker(_, sampler) => sampler.sample(t, out),
            Runner::Gone => Err(SampleError::InvalidTime),
        }
    }

    fn counters(&self) -> Result<Counters, Failure> {
        match self {
            Runner::Direct(s) => Ok(s.counters()),
            Runner::Worker(_, sampler) => Ok(sampler.counters()),
            Runner::Gone => Err(GONE),
        }
    }
}

/// A live lip-sync session (opaque). Made by `lipsync_session_new`, released by
/// `lipsync_session_free`; the caller owns it in between.
///
/// It owns the Rust `Session` (the game thread's half: analysis, scheduling, sampling), its
/// audio input (the audio thread's half: a wait-free ring producer), a phoneme input (any
/// thread), and a copy of the rig's channel names.
///
/// Threads:
/// - `push_audio` from exactly one audio thread at a time, concurrently with every other call;
/// - `push_phoneme`, `push_phonemes`, `clear_after` from any threads, concurrently;
/// - `sample`, `update`, `counters` from one thread at a time (usually the game thread);
/// - `channel_count`, `channel_name`, `latency` from any thread;
/// - `free` only once no other call on the handle is running or will start.
///
/// A second concurrent caller of a "one thread at a time" half gets `LIPSYNC_STATUS_BUSY`
/// instead of a data race.
pub struct lipsync_session {
    _private: [u8; 0],
}

/// What a `lipsync_session` pointer really points to.
pub(crate) struct Handle {
    /// The session half. Only touched while `session_busy` is held (see [`Handle::with_session`]).
    session: UnsafeCell<Runner>,
    /// Set while a call holds `session`.
    session_busy: AtomicBool,
    /// The audio half. Only touched while `audio_busy` is held (see
    /// [`lipsync_session_push_audio`]).
    audio: UnsafeCell<AudioHalf>,
    /// Set while a call holds `audio`.
    audio_busy: AtomicBool,
    /// `Send + Sync`: used from any thread without a claim.
    pub(super) phonemes: PhonemeInput,
    /// Interleaved channels per audio frame (immutable).
    audio_channels: usize,
    /// The rig's channel names (immutable), so the getters never touch `session`.
    channel_names: Box<[CString]>,
    /// The session's latency figures (immutable).
    latency: lipsync_latency,
    /// The output's delay behind the audio clock (immutable; audio-only mode).
    output_delay_s: f64,
    /// The audio clock (frames pushed, dropped ones included), shared with the audio half.
    clock: std::sync::Arc<crate::stream::AudioClock>,
    /// Set when a panic escaped the session or the audio half.
    poisoned: AtomicBool,
    /// Where the phonemes come from: the caller, or a decoder thread (dropped after the
    /// session, which it feeds).
    pub(super) source: Source,
}

impl Castable for lipsync_session {
    type RustType = Handle;
}

impl BoxCastPtr for lipsync_session {}

// SAFETY: `Handle` is shared between threads only through `&Handle`. Its `UnsafeCell`s are
// the only non-`Sync` parts, and each is only dereferenced by a call that has first won the
// matching `*_busy` flag with an acquire compare-and-swap and releases it with a release store
// when done, so at most one thread holds a `&mut` to each at a time, and every holder sees the
// previous holder's writes. The values inside are `Send` (`Session`, `AudioHalf`), so handing
// them from thread to thread this way is sound. Everything else is immutable or atomic, or is
// `PhonemeInput`, which is `Sync`.
unsafe impl Sync for Handle {}

/// A claim on one half of the handle, released on drop (also when unwinding).
struct Claim<'a>(&'a AtomicBool);

impl<'a> Claim<'a> {
    /// One compare-and-swap: wait-free.
    fn take(flag: &'a AtomicBool) -> Option<Self> {
        flag.compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .ok()
            .map(|_| Claim(flag))
    }
}

impl Drop for Claim<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

const POISONED: Failure = Failure::fixed(
    lipsync_status::Poisoned,
    c"the session is poisoned: an earlier call panicked; free it and make a new one",
);
const SESSION_BUSY: Failure = Failure::fixed(
    lipsync_status::Busy,
    c"another sample/update/counters call on this session is running (one thread at a time)",
);
const AUDIO_BUSY: Failure = Failure::fixed(
    lipsync_status::Busy,
    c"lipsync_session_push_audio: another push_audio on this session is running (one audio thread)",
);

impl Handle {
    pub(super) fn check_poison(&self) -> Result<(), Failure> {
        if self.poisoned.load(Ordering::Acquire) {
            Err(POISONED)
        } else {
            Ok(())
        }
    }

    /// Runs `f` with exclusive access to the session; a panic inside poisons the handle.
    pub(crate) fn with_session<R>(
        &self,
        f: impl FnOnce(&mut Runner) -> Result<R, Failure>,
    ) -> Result<R, Failure> {
        self.check_poison()?;
        let _claim = Claim::take(&self.session_busy).ok_or(SESSION_BUSY)?;
        // SAFETY: `_claim` holds `session_busy` until the end of this function, so no other
        // reference to the session exists (see the `Sync` impl); the handle outlives the call.
        let session = unsafe { &mut *self.session.get() };
        match catch_unwind(AssertUnwindSafe(|| f(session))) {
            Ok(r) => r,
            Err(_) => {
                self.poisoned.store(true, Ordering::Release);
                Err(Failure::panicked())
            }
        }
    }
}

/// A session handle from a pointer, or a NULL-argument failure.
///
/// # Safety
/// `ptr` is NULL or a live handle from `lipsync_session_new`.
pub(super) unsafe fn handle<'a>(
    ptr: *const lipsync_session,
    null: &'static CStr,
) -> Result<&'a Handle, Failure> {
    // SAFETY: forwarded from the caller.
    unsafe { lipsync_session::as_ref(ptr) }.ok_or(Failure::fixed(lipsync_status::NullArgument, null))
}

/// A `&str` from a NUL-terminated C string.
///
/// # Safety
/// `ptr` is non-NULL and points to a NUL-terminated string that lives for `'a`.
pub(crate) unsafe fn utf8<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, Failure> {
    // SAFETY: forwarded from the caller.
    let bytes = unsafe { CStr::from_ptr(ptr) };
    bytes.to_str().map_err(|e| {
        Failure::new(
            lipsync_status::InvalidArgument,
            format!("{what} is not valid UTF-8 ({e})"),
        )
    })
}

/// The `count` samples at `ptr`, for the exports that take a clip as a pointer and a count:
/// empty for a count of 0 (the pointer may then be NULL), else `NullArgument` for a NULL
/// pointer and `InvalidArgument` for a count whose bytes overflow `isize`. `what` names the
/// argument in the error, e.g. `"samples"` or `format_args!("take {i}'s samples")` (the
/// export's name is put before it when the error is recorded). Allocates only for an error,
/// and is not for the audio thread.
///
/// # Safety
/// `ptr` is NULL or points to `count` initialised floats that stay unchanged for `'a`.
pub(crate) unsafe fn sample_slice<'a>(
    ptr: *const f32,
    count: usize,
    what: impl std::fmt::Display,
) -> Result<&'a [f32], Failure> {
    if count == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Failure::new(
            lipsync_status::NullArgument,
            format!("{what} is NULL"),
        ));
    }
    if count > isize::MAX as usize / size_of::<f32>() {
        return Err(Failure::new(
            lipsync_status::InvalidArgument,
            format!("{what}: a count of {count} samples is too large"),
        ));
    }
    // SAFETY: non-NULL, so pointing to `count` floats by the caller's contract; the length
    // fits in `isize` bytes (checked above).
    Ok(unsafe { std::slice::from_raw_parts(ptr, count) })
}

pub(super) fn push_failure(e: PushError) -> Failure {
    let status = match e {
        PushError::Phoneme(_) => lipsync_status::UnknownPhoneme,
        PushError::InvalidTime { .. } | PushError::InvalidClearTime { .. } => lipsync_status::InvalidArgument,
        PushError::QueueFull => lipsync_status::QueueFull,
        PushError::Disconnected => lipsync_status::Poisoned,
    };
    Failure::new(status, e.to_string())
}

impl Handle {
    /// A handle around a session, its audio half and its phonemes' source. Allocates.
    pub(super) fn new(session: Session, audio: AudioHalf, source: Source) -> Result<Handle, Failure> {
        let rig = session.rig();
        // C strings cannot hold a NUL: such a name is refused, never altered (stripping it
        // could give two channels one name).
        let channel_names = (0..rig.channel_count())
            .map(|i| {
                let name = rig.channel_name(i).unwrap_or_default();
                CString::new(name).map_err(|_| {
                    Failure::new(
                        lipsync_status::InvalidConfig,
                        format!(
                            "rig: channel {i} name {:?} contains a NUL character, which a C string cannot hold",
                            name.chars().take(64).collect::<String>()
                        ),
                    )
                })
            })
            .collect::<Result<Box<[CString]>, Failure>>()?;
        let l = session.latency();
        let handle = Handle {
            phonemes: session.phoneme_input(),
            audio_channels: audio.channels(),
            channel_names,
            latency: lipsync_latency {
                analysis_lookahead_s: l.analysis_lookahead_s,
                weight_settle_s: l.weight_settle_s,
                max_onset_s: l.max_onset_s,
                phoneme_lead_s: l.phoneme_lead_s,
            },
            output_delay_s: l.output_delay_s,
            clock: session.audio_clock(),
            session: UnsafeCell::new(Runner::Direct(session)),
            session_busy: AtomicBool::new(false),
            audio: UnsafeCell::new(audio),
            audio_busy: AtomicBool::new(false),
            poisoned: AtomicBool::new(false),
            source,
        };
        Ok(handle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn new_session() -> *mut lipsync_session {
        let mut s = std::ptr::null_mut();
        // SAFETY: a valid config string and out-pointer.
        let status = unsafe { lipsync_session_new(c"{\"sample_rate\": 16000}".as_ptr(), &mut s) };
        assert_eq!(status, lipsync_status::Ok);
        s
    }

    #[test]
    fn a_panic_holding_the_session_poisons_the_handle() {
        let s = new_session();
        // SAFETY: a live handle.
        let h = unsafe { lipsync_session::as_ref(s) }.expect("handle");
        let r: Result<(), Failure> = h.with_session(|_| panic!("test panic"));
        assert_eq!(
            r.map_err(|f| f.status()).expect_err("panicked"),
            lipsync_status::Panic
        );
        let mut out = vec![0.0f32; h.channel_names.len()];
        // SAFETY: a live handle and a buffer of `out.len()` floats.
        let status = unsafe { lipsync_session_sample(s, 0.0, out.as_mut_ptr(), out.len()) };
        assert_eq!(status, lipsync_status::Poisoned);
        let audio = [0.0f32; 16];
        // SAFETY: a live handle and 16 readable floats.
        let status = unsafe { lipsync_session_push_audio(s, audio.as_ptr(), audio.len()) };
        assert_eq!(status, lipsync_status::Poisoned);
        // SAFETY: as above; a valid symbol.
        let status = unsafe { lipsync_session_push_phoneme(s, c"AA1".as_ptr(), 0.0, 0.1) };
        assert_eq!(status, lipsync_status::Poisoned);
        // SAFETY: `lipsync_last_error` never returns NULL.
        let msg = unsafe { CStr::from_ptr(super::super::lipsync_last_error()) };
        assert!(msg.to_string_lossy().contains("poisoned"), "{msg:?}");
        // The read-only getters and free still work.
        // SAFETY: a live handle.
        assert_eq!(unsafe { lipsync_session_channel_count(s) }, out.len());
        // SAFETY: a live handle, freed once.
        unsafe { lipsync_session_free(s) };
    }

    #[test]
    fn a_second_concurrent_caller_gets_busy() {
        let s = new_session();
        // SAFETY: a live handle.
        let h = unsafe { lipsync_session::as_ref(s) }.expect("handle");
        let inner = h.with_session(|_| {
            let mut c = lipsync_counters::default();
            // SAFETY: a live handle and a valid out-pointer.
            Ok(unsafe { lipsync_session_counters(s, &mut c) })
        });
        assert_eq!(inner.ok(), Some(lipsync_status::Busy));
        let _audio_claim = Claim::take(&h.audio_busy).expect("free");
        let audio = [0.0f32; 4];
        // SAFETY: a live handle and 4 readable floats.
        let status = unsafe { lipsync_session_push_audio(s, audio.as_ptr(), 4) };
        assert_eq!(status, lipsync_status::Busy);
        drop(_audio_claim);
        // SAFETY: as above.
        let status = unsafe { lipsync_session_push_audio(s, audio.as_ptr(), 4) };
        assert_eq!(status, lipsync_status::Ok);
        // SAFETY: a live handle, freed once.
        unsafe { lipsync_session_free(s) };
    }
}
