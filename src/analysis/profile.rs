//! Voice profiles: the prior that running statistics start from and blend away from.

/// What a speaker's F0 and intensity usually are: the seed of the running statistics, and the
/// anchor that keeps a whole angry line looking more articulated than a calm one.
///
/// Intensity is RMS in dBFS over the analysis window; recording gain varies, so it has a
/// profile too.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VoiceProfile {
    /// Typical mean F0 (Hz).
    pub f0_mean_hz: f32,
    /// Typical low end of the F0 range (Hz).
    pub f0_low_hz: f32,
    /// Typical high end of the F0 range (Hz).
    pub f0_high_hz: f32,
    /// Typical mean speech intensity (dBFS).
    pub rms_mean_db: f32,
    /// Typical quiet end of voiced speech (dBFS).
    pub rms_low_db: f32,
    /// Typical loud end of voiced speech (dBFS).
    pub rms_high_db: f32,
    /// How many seconds of observed speech the profile is worth. Larger values keep the
    /// baseline closer to the profile; 0 trusts the window alone.
    pub prior_weight_s: f32,
}

/// Intensity defaults shared by the built-in profiles: normalised speech, peaks near −1 dBFS.
const RMS_MEAN_DB: f32 = -24.0;
const RMS_LOW_DB: f32 = -40.0;
const RMS_HIGH_DB: f32 = -15.0;

impl VoiceProfile {
    /// Adult male: 85–180 Hz, mean ≈ 120 Hz (Titze & Martin; Traunmüller & Eriksson).
    pub const MALE: VoiceProfile = VoiceProfile {
        f0_mean_hz: 120.0,
        f0_low_hz: 85.0,
        f0_high_hz: 180.0,
        rms_mean_db: RMS_MEAN_DB,
        rms_low_db: RMS_LOW_DB,
        rms_high_db: RMS_HIGH_DB,
        prior_weight_s: 3.0,
    };
    /// Adult female: 165–255 Hz, mean ≈ 210 Hz.
    pub const FEMALE: VoiceProfile = VoiceProfile {
        f0_mean_hz: 210.0,
        f0_low_hz: 165.0,
        f0_high_hz: 255.0,
        rms_mean_db: RMS_MEAN_DB,
        rms_low_db: RMS_LOW_DB,
        rms_high_db: RMS_HIGH_DB,
        prior_weight_s: 3.0,
    };
    /// Child: 220–400 Hz, mean ≈ 300 Hz.
    pub const CHILD: VoiceProfile = VoiceProfile {
        f0_mean_hz: 300.0,
        f0_low_hz: 220.0,
        f0_high_hz: 400.0,
        rms_mean_db: RMS_MEAN_DB,
        rms_low_db: RMS_LOW_DB,
        rms_high_db: RMS_HIGH_DB,
        prior_weight_s: 3.0,
    };
    /// Unknown speaker: a wide adult range with a light prior (half a second), so the
    /// observed voice takes over quickly.
    pub const AUTO: VoiceProfile = VoiceProfile {
        f0_mean_hz: 160.0,
        f0_low_hz: 90.0,
        f0_high_hz: 260.0,
        rms_mean_db: RMS_MEAN_DB,
        rms_low_db: RMS_LOW_DB,
        rms_high_db: RMS_HIGH_DB,
        prior_weight_s: 0.5,
    };

    /// The built-in profile names, as [`VoiceProfile::from_name`] accepts them.
    pub const NAMES: [&'static str; 4] = ["auto", "male", "female", "child"];

    /// A built-in profile by name (`auto`, `male`, `female`, `child`; case-insensitive).
    pub fn from_name(name: &str) -> Option<VoiceProfile> {
        match name.trim().to_ascii_lowercase().as_str() {
            "auto" => Some(Self::AUTO),
            "male" => Some(Self::MALE),
            "female" => Some(Self::FEMALE),
            "child" => Some(Self::CHILD),
            _ => None,
        }
    }

    /// Checks that every field is finite and each low < mean < high.
    ///
    /// # Errors
    ///
    /// [`ProfileError`] naming the field or ordering at fault.
    pub fn validate(&self) -> Result<(), ProfileError> {
        let fields = [
            ("f0_mean_hz", self.f0_mean_hz),
            ("f0_low_hz", self.f0_low_hz),
            ("f0_high_hz", self.f0_high_hz),
            ("rms_mean_db", self.rms_mean_db),
            ("rms_low_db", self.rms_low_db),
            ("rms_high_db", self.rms_high_db),
            ("prior_weight_s", self.prior_weight_s),
        ];
        if let Some(&(field, value)) = fields.iter().find(|(_, v)| !v.is_finite()) {
            return Err(ProfileError::NotFinite { field, value });
        }
        if !(self.f0_low_hz > 0.0 && self.f0_low_hz < self.f0_mean_hz && self.f0_mean_hz < self.f0_high_hz) {
            return Err(ProfileError::PitchOrder {
                low_hz: self.f0_low_hz,
                mean_hz: self.f0_mean_hz,
                high_hz: self.f0_high_hz,
            });
        }
        if !(self.rms_low_db < self.rms_mean_db && self.rms_mean_db < self.rms_high_db) {
            return Err(ProfileError::LevelOrder {
                low_db: self.rms_low_db,
                mean_db: self.rms_mean_db,
                high_db: self.rms_high_db,
            });
        }
        if self.prior_weight_s < 0.0 {
            return Err(ProfileError::NegativePriorWeight(self.prior_weight_s));
        }
        Ok(())
    }
}

impl Default for VoiceProfile {
    fn default() -> Self {
        Self::AUTO
    }
}

/// A voice profile that was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ProfileError {
    /// A field is NaN or infinite.
    NotFinite {
        /// The field, e.g. `f0_mean_hz`.
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// Not `0 < f0_low_hz < f0_mean_hz < f0_high_hz`.
    PitchOrder {
        /// `f0_low_hz`.
        low_hz: f32,
        /// `f0_mean_hz`.
        mean_hz: f32,
        /// `f0_high_hz`.
        high_hz: f32,
    },
    /// Not `rms_low_db < rms_mean_db < rms_high_db`.
    LevelOrder {
        /// `rms_low_db`.
        low_db: f32,
        /// `rms_mean_db`.
        mean_db: f32,
        /// `rms_high_db`.
        high_db: f32,
    },
    /// `prior_weight_s` is negative.
    NegativePriorWeight(f32),
}

impl std::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProfileError::NotFinite { field, value } => {
                write!(f, "voice profile {field} = {value} must be finite")
            }
            ProfileError::PitchOrder {
                low_hz,
                mean_hz,
                high_hz,
            } => write!(
                f,
                "voice profile needs 0 < f0_low_hz < f0_mean_hz < f0_high_hz (got {low_hz}, {mean_hz}, {high_hz})"
            ),
            ProfileError::LevelOrder {
                low_db,
                mean_db,
                high_db,
            } => write!(
                f,
                "voice profile needs rms_low_db < rms_mean_db < rms_high_db (got {low_db}, {mean_db}, {high_db})"
            ),
            ProfileError::NegativePriorWeight(v) => {
                write!(f, "voice profile prior_weight_s = {v} must be ≥ 0")
            }
        }
    }
}

impl std::error::Error for ProfileError {}
