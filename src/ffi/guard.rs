//! The panic guard around every export, and the argument-check helpers.
//!
//! A panic must never unwind into C (since Rust 1.81 it aborts, which would take the Unity or
//! Unreal editor down with it), so each export's body runs inside [`ffi_guard!`], which maps a
//! panic to `LIPSYNC_STATUS_PANIC` (or NULL / 0 for exports that return a pointer or a size).

/// A `&'static CStr` from string literals, built at compile time (no allocation at run time).
macro_rules! cstr {
    ($($s:expr),+ $(,)?) => {{
        const S: &::std::ffi::CStr =
            match ::std::ffi::CStr::from_bytes_with_nul(concat!($($s),+, "\0").as_bytes()) {
                Ok(s) => s,
                Err(_) => c"lipsync: message with an interior NUL",
            };
        S
    }};
}

/// Runs an export's body, which yields `Result<(), Failure>`, inside `catch_unwind`.
///
/// `Ok` gives `LIPSYNC_STATUS_OK`; an error is recorded as this thread's last error (prefixed
/// with the export's name) and its status returned; a panic gives `LIPSYNC_STATUS_PANIC`.
/// (The handle-level guard in `session/mod.rs` additionally poisons the handle when the panic
/// happened while the session was held.)
macro_rules! ffi_guard {
    ($name:literal, $body:block) => {{
        let run = || -> ::std::result::Result<(), $crate::ffi::result::Failure> { $body };
        match ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(run)) {
            Ok(Ok(())) => $crate::ffi::result::lipsync_status::Ok,
            Ok(Err(failure)) => failure.record($name),
            Err(_) => $crate::ffi::result::Failure::panicked().record($name),
        }
    }};
}

/// Like [`ffi_guard!`] for exports that return a value instead of a status: the body yields
/// `Result<T, Failure>`; a failure or a panic is recorded and gives `$fallback`.
macro_rules! ffi_guard_or {
    ($name:literal, $fallback:expr, $body:block) => {{
        let run = || -> ::std::result::Result<_, $crate::ffi::result::Failure> { $body };
        match ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(run)) {
            Ok(Ok(value)) => value,
            Ok(Err(failure)) => {
                failure.record($name);
                $fallback
            }
            Err(_) => {
                $crate::ffi::result::Failure::panicked().record($name);
                $fallback
            }
        }
    }};
}

/// Fails with `LIPSYNC_STATUS_NULL_ARGUMENT` and a static message naming the argument when a
/// pointer is NULL. No allocation, so it is usable on the audio thread.
macro_rules! try_non_null {
    ($ptr:expr, $arg:literal) => {
        if $ptr.is_null() {
            return Err($crate::ffi::result::Failure::fixed(
                $crate::ffi::result::lipsync_status::NullArgument,
                cstr!($arg, " is NULL"),
            ));
        }
    };
}
