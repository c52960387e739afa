//! Coarticulation (the paper's §3.4): each phoneme's viseme rises with a quadratic ease-in from
//! `onset` before the phoneme to its apex at 75 % of the phoneme, and eases out to zero `offset`
//! after it; onsets and offsets shrink by the influence coefficients when speech is fast; and
//! JALI's constraint, convention and habit rules shape the result.
//!
//! The apex follows the paper's text (75 % of the *phoneme*), not Eq. 4 as printed, which
//! divides by the viseme's duration and would push a short vowel's apex past its end.
//!
//! [`Timeline::build`] allocates (it runs when phonemes arrive); [`Timeline::sample`] does not
//! and may run on any thread that owns the timeline. Plain data: `Send + Sync`.

mod config;
mod timeline;

pub use config::{CoarticulationConfig, CoarticulationError, CurveShape, FastSpeech, Influence, Rules};
pub use timeline::{Articulation, Instance, Timeline, Unit};
