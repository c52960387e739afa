//! Audio analysis: F0 (pitch), intensity and their running statistics, per hop.
//!
//! - [`Analyzer`] takes mono `f32` blocks of any size at 8–192 kHz and emits one [`Frame`] per
//!   hop (default 10 ms): time on the input clock, F0 or unvoiced, voicing confidence, RMS in
//!   dB, and the running statistics after the frame. Pitch and voicing come from the normalised
//!   autocorrelation and YIN's cumulative-mean-normalised difference, both from one FFT
//!   autocorrelation of the signal low-passed at 2 kHz and decimated to 8–16 kHz; the voicing
//!   decision looks back at earlier frames (hysteresis, the loudest level of the last second)
//!   and, where the lookahead allows, waits for the next frame's estimate.
//! - [`RunningStats`] replaces the paper's whole-clip F̄, F_min, F_max, Ī, I_min, I_max with a
//!   sliding window of recent voiced speech blended with a [`VoiceProfile`].
//! - [`FrameHistory`] answers "mean F0 and intensity over `[t0, t1]`" in O(1), also while the
//!   interval is still arriving.
//!
//! # Real-time use
//! Everything is allocated at creation. [`Analyzer::process`], [`RunningStats::push`],
//! [`FrameHistory::push`] and the queries never allocate, lock or panic (a test runs them
//! under an allocation guard). None of these types is shared between threads: each is `Send`
//! and driven by one thread at a time.
//!
//! # Causality
//! Frame `k` is centred at `k · hop` and uses input up to [`Analyzer::lookahead_s`] later, at
//! most 30 ms for any valid configuration: its window reaches `≈ 1/fmin` past its centre
//! (18.3 ms with the default 55 Hz floor at 16 kHz), and where that plus one hop stays within
//! 30 ms (`fmin` from about 50 Hz with the 10 ms hop) the voicing decision waits for frame
//! `k + 1` (28.3 ms by default), so frame `k` is emitted one hop later, still stamped
//! `k · hop`. Nothing looks further ahead: the voicing hysteresis and the F0 continuity use
//! earlier frames.

mod analyzer;
mod filters;
mod history;
mod pitch;
mod profile;
mod samples;
mod stats;
mod voicing;

pub use analyzer::{
    analyze_all, Analyzer, AnalyzerConfig, ConfigError, Frame, FMIN_FLOOR_HZ, RMS_FLOOR_DB, SAMPLE_RATE_RANGE,
};
pub use history::{FrameHistory, IntervalMeans};
pub use profile::{ProfileError, VoiceProfile};
pub use samples::downmix_into;
pub use stats::{Extremes, RunningStats, StatsConfig, StatsMode, StatsSnapshot};
