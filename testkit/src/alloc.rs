//! The allocation counter: runs code with allocation forbidden and counts the violations.
//!
//! The guard only sees allocations when the test binary installs it as the global allocator,
//! which a library cannot do for it; each test crate that counts allocations declares
//!
//! ```ignore
//! #[global_allocator]
//! static ALLOC: lipsync_testkit::alloc::AllocDisabler = lipsync_testkit::alloc::AllocDisabler;
//! ```
//!
//! `assert_no_alloc` runs in its counting mode here (`warn_debug`, `warn_release`): a violation
//! is counted per thread instead of aborting, so a test can report and check itself.

pub use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};

/// Runs `f` with allocation forbidden on this thread; returns its result and the number of
/// allocations it attempted (0 means real-time safe on this path).
pub fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, u32) {
    reset_violation_count();
    let r = assert_no_alloc(f);
    (r, violation_count())
}
