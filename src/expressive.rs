//! Expressive viseme weights (the paper's §3.3, Eq. 1–2): a phoneme's mean pitch and intensity,
//! read against the speaker's statistics, scale its viseme between `w_min` and `w_max` around
//! the neutral weight W̄_p — hyper-articulation when the voice is high and loud, hypo when low
//! and soft.
//!
//! Plain functions over plain data: any thread may call them; nothing allocates.

use crate::analysis::StatsSnapshot;
use crate::phoneme::{Manner, Phone};

/// The weight range of Eq. 1–2.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WeightRange {
    /// W_min: the weight at (or below) the speaker's low pitch/intensity extreme.
    pub w_min: f32,
    /// W̄_p: the neutral weight, at the speaker's mean.
    pub w_neutral: f32,
    /// W_max: the weight at (or above) the high extreme.
    pub w_max: f32,
}

impl Default for WeightRange {
    fn default() -> Self {
        Self {
            w_min: 0.45,
            w_neutral: 0.75,
            w_max: 1.0,
        }
    }
}

impl WeightRange {
    /// Checks `0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1`.
    ///
    /// # Errors
    ///
    /// [`WeightRangeError::NotOrdered`] with the three values.
    pub fn validate(&self) -> Result<(), WeightRangeError> {
        let ok = [self.w_min, self.w_neutral, self.w_max]
            .iter()
            .all(|w| w.is_finite())
            && 0.0 <= self.w_min
            && self.w_min <= self.w_neutral
            && self.w_neutral <= self.w_max
            && self.w_max <= 1.0;
        if ok {
            Ok(())
        } else {
            Err(WeightRangeError::NotOrdered {
                w_min: self.w_min,
                w_neutral: self.w_neutral,
                w_max: self.w_max,
            })
        }
    }
}

/// Eq. 1–2 weights that were refused.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum WeightRangeError {
    /// Not `0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1` (or not finite).
    NotOrdered {
        /// W_min given.
        w_min: f32,
        /// W̄_p given.
        w_neutral: f32,
        /// W_max given.
        w_max: f32,
    },
}

impl std::fmt::Display for WeightRangeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WeightRangeError::NotOrdered {
                w_min,
                w_neutral,
                w_max,
            } => write!(
                f,
                "weights need 0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1 (got {w_min}, {w_neutral}, {w_max})"
            ),
        }
    }
}

impl std::error::Error for WeightRangeError {}

/// The piecewise-linear map of Eq. 1 (and 2): through (low, w_min), (mean, w_neutral),
/// (high, w_max), clamped to [w_min, w_max].
///
/// The printed Eq. 1 uses F̄_p in its lower branch; this follows the line through
/// (F_min, W_min) and (F̄, W̄_p) that the text describes. Degenerate statistics (low ≥ mean or
/// mean ≥ high) give the neutral weight on that side.
pub fn piecewise_weight(value: f32, low: f32, mean: f32, high: f32, range: &WeightRange) -> f32 {
    if !value.is_finite() {
        return range.w_neutral;
    }
    let w = if value >= mean {
        if high > mean {
            (value - mean) * (range.w_max - range.w_neutral) / (high - mean) + range.w_neutral
        } else {
            range.w_neutral
        }
    } else if mean > low {
        (value - low) * (range.w_neutral - range.w_min) / (mean - low) + range.w_min
    } else {
        range.w_neutral
    };
    w.clamp(range.w_min, range.w_max)
}

/// W_F of Eq. 1 for a phoneme whose mean F0 is `f0_hz`. Pitch is compared in semitones (log
/// frequency), which is how pitch is heard; the anchors are the same three points.
pub fn pitch_weight(f0_hz: f32, stats: &StatsSnapshot, range: &WeightRange) -> f32 {
    let st = |f: f32| 12.0 * f.max(1.0).log2();
    piecewise_weight(
        st(f0_hz),
        st(stats.f0_low_hz),
        st(stats.f0_mean_hz),
        st(stats.f0_high_hz),
        range,
    )
}

/// W_I of Eq. 2 for a phoneme whose mean intensity is `rms_db`.
pub fn intensity_weight(rms_db: f32, stats: &StatsSnapshot, range: &WeightRange) -> f32 {
    piecewise_weight(
        rms_db,
        stats.rms_low_db,
        stats.rms_mean_db,
        stats.rms_high_db,
        range,
    )
}

/// The paper's choice of weight by phoneme class: vowels average W_F and W_I; plosives and
/// fricatives (affricates included) use W_F; every other consonant keeps W̄_p. A missing mean
/// (no voiced frame, no frame at all) counts as the speaker's mean, i.e. neutral.
pub fn phoneme_weight(
    phone: &Phone,
    f0_hz: Option<f32>,
    rms_db: Option<f32>,
    stats: &StatsSnapshot,
    range: &WeightRange,
) -> f32 {
    let wf = f0_hz.map_or(range.w_neutral, |f| pitch_weight(f, stats, range));
    let wi = rms_db.map_or(range.w_neutral, |i| intensity_weight(i, stats, range));
    match phone.manner() {
        Manner::Vowel | Manner::Diphthong => 0.5 * (wf + wi),
        Manner::Plosive | Manner::Fricative | Manner::Affricate => wf,
        _ => range.w_neutral,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet};

    fn stats() -> StatsSnapshot {
        StatsSnapshot {
            f0_mean_hz: 200.0,
            f0_low_hz: 150.0,
            f0_high_hz: 260.0,
            rms_mean_db: -25.0,
            rms_low_db: -40.0,
            rms_high_db: -15.0,
            speech_s: 5.0,
        }
    }

    #[test]
    fn passes_through_the_three_anchors_and_clamps() {
        let r = WeightRange::default();
        assert_eq!(piecewise_weight(10.0, 0.0, 10.0, 20.0, &r), r.w_neutral);
        assert_eq!(piecewise_weight(0.0, 0.0, 10.0, 20.0, &r), r.w_min);
        assert_eq!(piecewise_weight(20.0, 0.0, 10.0, 20.0, &r), r.w_max);
        assert_eq!(piecewise_weight(-5.0, 0.0, 10.0, 20.0, &r), r.w_min);
        assert_eq!(piecewise_weight(99.0, 0.0, 10.0, 20.0, &r), r.w_max);
        let mid_low = piecewise_weight(5.0, 0.0, 10.0, 20.0, &r);
        assert!((mid_low - 0.5 * (r.w_min + r.w_neutral)).abs() < 1e-6);
        assert_eq!(piecewise_weight(f32::NAN, 0.0, 10.0, 20.0, &r), r.w_neutral);
        assert_eq!(piecewise_weight(3.0, 10.0, 10.0, 10.0, &r), r.w_neutral);
    }

    #[test]
    fn class_rules_follow_the_paper() {
        let r = WeightRange::default();
        let s = stats();
        let ipa = |x: &str| parse_symbol(x, Alphabet::Ipa).expect("known symbol");
        let high_loud = (Some(260.0), Some(-15.0));
        // Vowel: mean of W_F and W_I.
        let a = phoneme_weight(&ipa("ɑ"), Some(260.0), Some(-25.0), &s, &r);
        assert!((a - 0.5 * (r.w_max + r.w_neutral)).abs() < 1e-5, "{a}");
        // Plosive: W_F only, loudness ignored.
        let p = phoneme_weight(&ipa("p"), Some(260.0), Some(-40.0), &s, &r);
        assert!((p - r.w_max).abs() < 1e-5);
        // Nasal: neutral whatever the voice does.
        let m = phoneme_weight(&ipa("m"), high_loud.0, high_loud.1, &s, &r);
        assert_eq!(m, r.w_neutral);
        // Unvoiced fricative with no F0: neutral.
        assert_eq!(phoneme_weight(&ipa("s"), None, Some(-20.0), &s, &r), r.w_neutral);
    }
}
