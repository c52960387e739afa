//! Status codes, their static descriptions, and the per-thread last-error message.

use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, CStr, CString};

/// What a call did. Every fallible export returns one. The values are part of the ABI and are
/// **never renumbered**: new codes get new numbers, retired ones stay reserved (listed here as
/// comments). In C the type is a `uint32_t`, so a value from a newer library is still
/// well-defined; `lipsync_status_str` names it "unknown status".
///
/// After a failure, `lipsync_last_error()` on the same thread says what went wrong.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum lipsync_status {
    /// Success. Outputs were written.
    Ok = 0,
    /// A required pointer argument was NULL. Nothing happened.
    NullArgument = 1,
    /// An argument was out of range: a time that is NaN, infinite, negative or past 1e7 s,
    /// `end_s <= start_s`, text that is not UTF-8, or a size that overflows.
    InvalidArgument = 2,
    /// The configuration JSON is malformed, has an unknown key or a bad value; the last error
    /// names the key.
    InvalidConfig = 3,
    /// A phoneme symbol is not in the alphabet (with `"unknown_symbols": "error"`).
    UnknownPhoneme = 4,
    /// The output buffer holds fewer floats than `lipsync_session_channel_count()`.
    BufferTooSmall = 5,
    /// The phoneme queue is full: `sample`/`update` has not drained it. Nothing was queued.
    QueueFull = 6,
    /// The library panicked (a bug). If the session was in use, the handle is now poisoned.
    Panic = 7,
    /// An earlier call on this handle panicked; the handle only accepts `free` (and the
    /// read-only getters) now.
    Poisoned = 8,
    /// The threading contract was broken: another call on the same half of the handle (the
    /// audio half, or the session half) was running. Nothing happened. Also returned by
    /// `lipsync_session_flush_audio` when the worker or the decoder thread did not finish the
    /// flush in time: the session's audio is flushed, and that thread finishes it later.
    Busy = 9,
    /// A timing document (`lipsync_session_push_timing`) is malformed: the last error gives
    /// its 1-based line and what is wrong. Nothing was queued.
    InvalidTiming = 10,
    /// A word or character timing document needs a pronouncer (grapheme-to-phoneme) that
    /// this build does not have. Nothing was queued.
    NoPronouncer = 11,
}

/// Every status, in numeric order (not a `pub` associated constant, which cbindgen would emit).
pub(crate) const ALL_STATUSES: [lipsync_status; 12] = [
    lipsync_status::Ok,
    lipsync_status::NullArgument,
    lipsync_status::InvalidArgument,
    lipsync_status::InvalidConfig,
    lipsync_status::UnknownPhoneme,
    lipsync_status::BufferTooSmall,
    lipsync_status::QueueFull,
    lipsync_status::Panic,
    lipsync_status::Poisoned,
    lipsync_status::Busy,
    lipsync_status::InvalidTiming,
    lipsync_status::NoPronouncer,
];

impl lipsync_status {
    /// The static description (what `lipsync_status_str` returns).
    pub fn description(self) -> &'static CStr {
        match self {
            Self::Ok => c"ok",
            Self::NullArgument => c"a required pointer argument was NULL",
            Self::InvalidArgument => c"invalid argument",
            Self::InvalidConfig => c"invalid configuration",
            Self::UnknownPhoneme => c"unknown phoneme symbol",
            Self::BufferTooSmall => c"output buffer too small",
            Self::QueueFull => c"phoneme queue full",
            Self::Panic => c"internal panic (a bug in lipsync)",
            Self::Poisoned => c"session poisoned by an earlier panic",
            Self::Busy => {
                c"another call on the same half of the session is running, or a flush did not finish in time"
            }
            Self::InvalidTiming => c"malformed timing document",
            Self::NoPronouncer => c"no pronouncer for a word or character timing document",
        }
    }
}

/// The status as C code passes it in: a `uint32_t` that may hold any
/// value (taking the Rust enum by value from C would be undefined behaviour for unknown
/// values). `cbindgen.toml` renames it to `lipsync_status` and does not emit it, so the header
/// reads `lipsync_status_str(lipsync_status status)`.
pub type lipsync_status_code = u32;

/// A static description of `status`, never NULL, never freed: `"ok"`, `"phoneme queue full"`,
/// …, or `"unknown status"` for a value this library does not know. Any thread; audio-thread
/// safe.
#[no_mangle]
pub extern "C" fn lipsync_status_str(status: lipsync_status_code) -> *const c_char {
    ALL_STATUSES
        .iter()
        .find(|s| **s as u32 == status)
        .map_or(c"unknown status", |s| s.description())
        .as_ptr()
}

/// The message of the last call that failed **on the calling thread**, or `""` if none has.
/// Never NULL. Success does not clear it (like `errno`): check the status first.
///
/// The string is owned by the library and stays valid until the next failing lipsync call on
/// the same thread (or the thread's exit); copy it to keep it. Any thread; audio-thread safe.
/// Failures of `lipsync_session_push_audio` and `lipsync_session_channel_name` store a static
/// message without allocating. A message is at most about 1 KiB: one that would quote more of
/// the input (a huge config key, say) is cut and ends with `… (N more bytes not shown)`.
#[no_mangle]
pub extern "C" fn lipsync_last_error() -> *const c_char {
    let fixed = LAST_FIXED.with(Cell::get);
    if let Some(msg) = fixed {
        return msg.as_ptr();
    }
    LAST_OWNED
        .try_with(|m| m.borrow().as_ref().map(|s| s.as_ptr()))
        .ok()
        .flatten()
        .unwrap_or(c"".as_ptr())
}

thread_local! {
    /// The last failure when its message is static. No destructor, so setting it never
    /// allocates (not even the first time on a thread): the audio thread's failures use it.
    static LAST_FIXED: Cell<Option<&'static CStr>> = const { Cell::new(None) };
    /// The last failure when its message was formatted. Only read when `LAST_FIXED` is `None`.
    static LAST_OWNED: RefCell<Option<CString>> = const { RefCell::new(None) };
}

/// The most bytes of a formatted message kept as the last error (before the export's name).
/// A longer one (a config string that echoes a huge key, say) is cut at a character boundary
/// and ends with how much was left out, so a failure never copies an unbounded input.
pub(crate) const MAX_ERROR_BYTES: usize = 1024;

/// `msg`, or its first [`MAX_ERROR_BYTES`] (at a character boundary) and a note of the rest.
fn bounded(msg: &str) -> Cow<'_, str> {
    if msg.len() <= MAX_ERROR_BYTES {
        return Cow::Borrowed(msg);
    }
    let mut cut = MAX_ERROR_BYTES;
    while !msg.is_char_boundary(cut) {
        cut -= 1;
    }
    Cow::Owned(format!(
        "{}… ({} more bytes not shown)",
        &msg[..cut],
        msg.len() - cut
    ))
}

/// Why an export failed: the status and a message.
#[derive(Debug)]
pub(crate) struct Failure {
    status: lipsync_status,
    message: Message,
}

#[derive(Debug)]
enum Message {
    /// Already complete, export name included where it matters; no allocation.
    Fixed(&'static CStr),
    /// Formatted; the export's name is prefixed when recorded.
    Owned(Cow<'static, str>),
}

impl Failure {
    /// A failure with a static message (allocation-free; for the audio thread).
    pub(crate) const fn fixed(status: lipsync_status, message: &'static CStr) -> Self {
        Self {
            status,
            message: Message::Fixed(message),
        }
    }

    /// A failure with a formatted message.
    pub(crate) fn new(status: lipsync_status, message: impl Into<Cow<'static, str>>) -> Self {
        Self {
            status,
            message: Message::Owned(message.into()),
        }
    }

    /// The same message under another status.
    pub(crate) fn with_status(self, status: lipsync_status) -> Self {
        Self { status, ..self }
    }

    /// The failure a caught panic becomes.
    pub(crate) const fn panicked() -> Self {
        Self::fixed(
            lipsync_status::Panic,
            c"lipsync panicked (a bug; the session, if it was in use, is now poisoned)",
        )
    }

    /// The status of this failure.
    #[cfg(test)]
    pub(crate) fn status(&self) -> lipsync_status {
        self.status
    }

    /// Stores the message as this thread's last error and returns the status.
    pub(crate) fn record(self, export: &str) -> lipsync_status {
        match self.message {
            Message::Fixed(msg) => LAST_FIXED.with(|m| m.set(Some(msg))),
            Message::Owned(msg) => {
                let text = format!("{export}: {}", bounded(&msg)).replace('\0', "\\0");
                let c = CString::new(text).unwrap_or_default();
                // During thread teardown the slot may be gone; the status still tells.
                let _ = LAST_OWNED.try_with(|m| *m.borrow_mut() = Some(c));
                LAST_FIXED.with(|m| m.set(None));
            }
        }
        self.status
    }
}
