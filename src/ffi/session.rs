//! `lipsync_session`: the streaming session behind one C handle.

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

pub(super) fn push_failure(e: PushError) -> Failure {
    let status = match e {
        PushError::Phoneme(_) => lipsync_status::UnknownPhoneme,
        PushError::InvalidTime { .. } | PushError::InvalidClearTime { .. } => lipsync_status::InvalidArgument,
        PushError::QueueFull => lipsync_status::QueueFull,
        PushError::Disconnected => lipsync_status::Poisoned,
    };
    Failure::new(status, e.to_string())
}

/// Makes a session from a JSON configuration and writes it to `*out`.
///
/// `config_json` is NULL, `""` or `"{}"` for the defaults, or a JSON object with any of these
/// keys (an unknown key or a bad value is `LIPSYNC_STATUS_INVALID_CONFIG`, and
/// `lipsync_last_error()` names the key):
///
/// | key | default | meaning |
/// |---|---|---|
/// | `sample_rate` | 48000 | input sample rate, Hz (8000–192000) |
/// | `channels` | 1 | interleaved channels per frame of `push_audio` input (1–64; downmixed) |
/// | `rig` | `"arkit"` | a preset name (`paper`, `arkit`, `oculus`, `rpm`, `vrm`, `rhubarb`, `preston-blair`) or an inline mapping `{"name", "channels", "map": {"AAA": [["jawOpen", 0.7]], …}}` |
/// | `voice` | `"auto"` | `auto`, `male`, `female`, `child`, or `{"f0_mean_hz", "f0_low_hz", "f0_high_hz", "rms_mean_db", "rms_low_db", "rms_high_db", "prior_weight_s"}` |
/// | `alphabet` | `"auto"` | phoneme alphabet: `auto` (detected), `arpabet`, `sampa`, `ipa` |
/// | `unknown_symbols` | `"error"` | an unknown phoneme is refused (`error`) or becomes a pause (`rest`) |
/// | `stats_window_s` | 6 | seconds of voiced speech in the running pitch/intensity statistics (0.1–3600) |
/// | `history_s` | 10 | seconds of analysis and phonemes kept behind the newest audio (1–600) |
/// | `ring_s` | 1 | seconds of audio the ring holds between `sample`/`update` calls (0.05–30) |
/// | `max_phonemes` | 8192 | phonemes held or queued at once: all ahead of the sampling time plus `history_s` behind it (a 10-minute line fits); a push that does not fit is refused whole with `LIPSYNC_STATUS_QUEUE_FULL`, and nothing queued is ever dropped (16–1000000) |
/// | `fmin_hz`, `fmax_hz` | 55, 600 | F0 search range, Hz |
/// | `weights` | `{"w_min": 0.45, "w_neutral": 0.75, "w_max": 1.0}` | Eq. 1–2 articulation weights, `0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1` |
/// | `coarticulation` | see below | the coarticulation model |
///
/// `coarticulation` keys (seconds unless noted): `onset_s` 0.12, `offset_s` 0.12,
/// `lip_heavy_onset_s` 0.15, `lip_heavy_offset_s` 0.15, `apex_fraction` 0.75,
/// `influence` `{"vv": 0.8, "vc": 0.4, "cc": 0.2, "cv": 0.4}`, `fast_speech` `"auto"`
/// (`always`, `never`), `fast_rate` 12 (phonemes/s), `rate_window_s` 2, `reduction_threshold_s`
/// 0.03, `stress_gain` 1.15, `pause_min_s` 0.1, `tongue_only_lip_share` 0.6, `curve` `"paper"`
/// (`smooth`), `rules` `{"bilabial_closure", "labiodental_contact", "stressed_vowels",
/// "pause_relax", "merge_duplicates", "tongue_only_neighbours", "fast_speech_reduction",
/// "jaw_lip"}` (all `true`).
///
/// Every buffer the session will need is allocated here. On success `*out` holds a new handle
/// the caller owns and releases with `lipsync_session_free`; on failure `*out` is untouched.
/// `config_json` is borrowed for the call only. NULL `out` gives
/// `LIPSYNC_STATUS_NULL_ARGUMENT`; text that is not UTF-8 `LIPSYNC_STATUS_INVALID_ARGUMENT`; a
/// rig channel name containing NUL (`\u0000` in the JSON), which a C string cannot hold,
/// `LIPSYNC_STATUS_INVALID_CONFIG` naming the channel.
/// Any thread; not audio-thread safe (allocates).
///
/// # Safety
/// `config_json` is NULL or a NUL-terminated string; `out` is NULL or valid for writing one
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_new(
    config_json: *const c_char,
    out: *mut *mut lipsync_session,
) -> lipsync_status {
    ffi_guard!("lipsync_session_new", {
        try_non_null!(out, "lipsync_session_new: out");
        let json = if config_json.is_null() {
            ""
        } else {
            // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
            unsafe { utf8(config_json, "config_json")? }
        };
        let (session, audio) = Session::from_json(json)
            .map_err(|e| Failure::new(lipsync_status::InvalidConfig, e.to_string()))?;
        let handle = Handle::new(session, AudioHalf::Plain(audio), Source::Caller)?;
        let ptr = lipsync_session::to_mut_ptr(handle);
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; it is
        // written only now that everything has succeeded.
        unsafe { out.write(ptr) };
        Ok(())
    })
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

/// Releases a session and everything it owns, including the strings `channel_name` returned.
/// NULL is a no-op. Call it only when no other call on the handle is running or will start
/// (join the audio and phoneme threads first). Not audio-thread safe (frees memory).
///
/// # Safety
/// `session` is NULL or a handle from `lipsync_session_new` not freed before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_free(session: *mut lipsync_session) {
    let _status = ffi_guard!("lipsync_session_free", {
        // SAFETY: NULL or a live handle from `lipsync_session_new` that no other call uses,
        // freed once, by the caller's contract.
        unsafe { lipsync_session::free(session) };
        Ok(())
    });
}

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

/// Barge-in: cancels every phoneme scheduled after `t_s` (one spanning it is cut there); the
/// mouth relaxes smoothly from its current shape. Takes effect at the next `sample`/`update`.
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
