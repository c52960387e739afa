//! Parameters of the coarticulation model, each with the paper's value (or the design's) as
//! default, and switches for every rule.

/// Influence coefficients c by phoneme-type pair (§3.4): they scale the onset and offset between
/// neighbours when speech is fast. `c = 1` keeps the raw timings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Influence {
    /// Vowel followed by vowel.
    pub vv: f32,
    /// Vowel followed by consonant.
    pub vc: f32,
    /// Consonant followed by consonant.
    pub cc: f32,
    /// Consonant followed by vowel.
    pub cv: f32,
}

impl Default for Influence {
    fn default() -> Self {
        Self {
            vv: 0.8,
            vc: 0.4,
            cc: 0.2,
            cv: 0.4,
        }
    }
}

impl Influence {
    /// The same coefficient for every pair (the paper's Figure 5 uses 0.1, 0.5 and 1).
    pub const fn uniform(c: f32) -> Self {
        Self {
            vv: c,
            vc: c,
            cc: c,
            cv: c,
        }
    }

    /// The coefficient for a `from` → `to` pair (`true` = vowel).
    pub fn between(&self, from_vowel: bool, to_vowel: bool) -> f32 {
        match (from_vowel, to_vowel) {
            (true, true) => self.vv,
            (true, false) => self.vc,
            (false, false) => self.cc,
            (false, true) => self.cv,
        }
    }

    /// Parses `vv=0.8,vc=0.4,cc=0.2,cv=0.4` (any subset; the rest keep their defaults).
    ///
    /// # Errors
    ///
    /// [`CoarticulationError`]: a part that is not `KEY=VALUE`, an unknown pair, a value that
    /// is not a number or is outside [0, 1].
    pub fn parse(text: &str) -> Result<Self, CoarticulationError> {
        let mut out = Self::default();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| CoarticulationError::NotKeyValue {
                    part: part.to_string(),
                })?;
            let key = key.trim();
            let slot = match key {
                "vv" => &mut out.vv,
                "vc" => &mut out.vc,
                "cc" => &mut out.cc,
                "cv" => &mut out.cv,
                other => {
                    return Err(CoarticulationError::UnknownPair {
                        key: other.to_string(),
                    })
                }
            };
            let v: f32 = value
                .trim()
                .parse()
                .map_err(|_| CoarticulationError::NotANumber {
                    key: key.to_string(),
                    value: value.trim().to_string(),
                })?;
            if !(0.0..=1.0).contains(&v) {
                return Err(CoarticulationError::OutOfRange {
                    parameter: influence_parameter(key),
                    value: v,
                    range: "[0, 1]",
                });
            }
            *slot = v;
        }
        Ok(out)
    }
}

/// When the influence coefficients apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FastSpeech {
    /// Where the measured speech rate exceeds [`CoarticulationConfig::fast_rate`] (the paper).
    Auto,
    /// Everywhere (as in the paper's Figure 5).
    Always,
    /// Never: raw onsets and offsets.
    Never,
}

/// The shape of each viseme's rise and fall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveShape {
    /// Eq. 3: quadratic ease-in `a²` up to the apex, ease-out `1 − b(2 − b)` after it.
    Paper,
    /// Smoothstep on both sides: zero slope at start, apex and end.
    Smooth,
}

/// Every rule can be switched off (each has a test that fails when it is).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rules {
    /// Constraint: p b m close the lips fully, over their whole closure, winning over any
    /// overlapping open viseme.
    pub bilabial_closure: bool,
    /// Constraint: f v bring lip to teeth, winning over overlapping lip shapes.
    pub labiodental_contact: bool,
    /// Convention: lexically stressed vowels articulate more strongly.
    pub stressed_vowels: bool,
    /// Convention: the mouth relaxes to rest in pauses of at least `pause_min_s`.
    pub pause_relax: bool,
    /// Habit: neighbouring duplicates merge into one long viseme ("pop band" → one MMM).
    pub merge_duplicates: bool,
    /// Habit: tongue-only visemes (GK L N TTT) take their lip shape from their neighbours.
    pub tongue_only_neighbours: bool,
    /// Fast speech: h and t shorter than `reduction_threshold_s` are dropped, shorter vowels
    /// become Schwa.
    pub fast_speech_reduction: bool,
    /// The JALI-style jaw and lip output channels.
    pub jaw_lip: bool,
}

impl Default for Rules {
    fn default() -> Self {
        Self {
            bilabial_closure: true,
            labiodental_contact: true,
            stressed_vowels: true,
            pause_relax: true,
            merge_duplicates: true,
            tongue_only_neighbours: true,
            fast_speech_reduction: true,
            jaw_lip: true,
        }
    }
}

/// The coarticulation model's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct CoarticulationConfig {
    /// Onset before a phoneme (Bailly: 120 ms).
    pub onset_s: f32,
    /// Offset after a phoneme (120 ms).
    pub offset_s: f32,
    /// Onset and offset of lip-heavy visemes (UUU OHH SSH; JALI: 150 ms).
    pub lip_heavy_onset_s: f32,
    /// Offset of lip-heavy visemes.
    pub lip_heavy_offset_s: f32,
    /// Where in the phoneme the apex sits (the text's 75 %, after Ito et al.).
    pub apex_fraction: f32,
    /// Influence coefficients for fast speech.
    pub influence: Influence,
    /// When they apply.
    pub fast_speech: FastSpeech,
    /// Speech faster than this many phonemes per second of speech counts as fast (12/s: ordinary
    /// conversational English runs at 10–12).
    pub fast_rate: f32,
    /// Width of the window the speech rate is measured over, centred on each phoneme.
    pub rate_window_s: f32,
    /// Fast-speech reduction threshold (prototype: 30 ms).
    pub reduction_threshold_s: f32,
    /// Gain on primary-stressed vowels (secondary stress gets half the boost).
    pub stress_gain: f32,
    /// Shortest gap between phonemes treated as a pause.
    pub pause_min_s: f32,
    /// Share of a neighbour's lip shape a tongue-only viseme carries.
    pub tongue_only_lip_share: f32,
    /// Curve shape.
    pub curve: CurveShape,
    /// Rule switches.
    pub rules: Rules,
}

impl Default for CoarticulationConfig {
    fn default() -> Self {
        Self {
            onset_s: 0.12,
            offset_s: 0.12,
            lip_heavy_onset_s: 0.15,
            lip_heavy_offset_s: 0.15,
            apex_fraction: 0.75,
            influence: Influence::default(),
            fast_speech: FastSpeech::Auto,
            fast_rate: 12.0,
            rate_window_s: 2.0,
            reduction_threshold_s: 0.03,
            stress_gain: 1.15,
            pause_min_s: 0.1,
            tongue_only_lip_share: 0.6,
            curve: CurveShape::Paper,
            rules: Rules::default(),
        }
    }
}

impl CoarticulationConfig {
    /// Checks that every duration is finite and non-negative and every fraction in range.
    ///
    /// # Errors
    ///
    /// [`CoarticulationError::OutOfRange`] naming the first parameter at fault.
    pub fn validate(&self) -> Result<(), CoarticulationError> {
        let i = &self.influence;
        let checks = [
            ("onset_s", self.onset_s, 0.0, 2.0, "0–2 s"),
            ("offset_s", self.offset_s, 0.0, 2.0, "0–2 s"),
            ("lip_heavy_onset_s", self.lip_heavy_onset_s, 0.0, 2.0, "0–2 s"),
            ("lip_heavy_offset_s", self.lip_heavy_offset_s, 0.0, 2.0, "0–2 s"),
            ("rate_window_s", self.rate_window_s, 0.0, 2.0, "0–2 s"),
            (
                "reduction_threshold_s",
                self.reduction_threshold_s,
                0.0,
                2.0,
                "0–2 s",
            ),
            ("pause_min_s", self.pause_min_s, 0.0, 2.0, "0–2 s"),
            ("influence vv", i.vv, 0.0, 1.0, "[0, 1]"),
            ("influence vc", i.vc, 0.0, 1.0, "[0, 1]"),
            ("influence cc", i.cc, 0.0, 1.0, "[0, 1]"),
            ("influence cv", i.cv, 0.0, 1.0, "[0, 1]"),
            ("apex_fraction", self.apex_fraction, 0.0, 1.0, "[0, 1]"),
            ("fast_rate", self.fast_rate, f32::MIN_POSITIVE, f32::MAX, "(0, ∞)"),
            ("stress_gain", self.stress_gain, 0.5, 2.0, "0.5–2"),
            (
                "tongue_only_lip_share",
                self.tongue_only_lip_share,
                0.0,
                1.0,
                "[0, 1]",
            ),
        ];
        for (parameter, value, min, max, range) in checks {
            if !(value.is_finite() && (min..=max).contains(&value)) {
                return Err(CoarticulationError::OutOfRange {
                    parameter,
                    value,
                    range,
                });
            }
        }
        Ok(())
    }
}

fn influence_parameter(key: &str) -> &'static str {
    match key {
        "vv" => "influence vv",
        "vc" => "influence vc",
        "cc" => "influence cc",
        _ => "influence cv",
    }
}

/// A coarticulation parameter that was refused.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum CoarticulationError {
    /// A parameter is not finite or outside its range.
    OutOfRange {
        /// The parameter, e.g. `onset_s` or `influence vc`.
        parameter: &'static str,
        /// The value given.
        value: f32,
        /// The range it must lie in, as text (`0–2 s`, `[0, 1]`).
        range: &'static str,
    },
    /// A part of an influence list is not `KEY=VALUE`.
    NotKeyValue {
        /// The part as given.
        part: String,
    },
    /// An influence key is not `vv`, `vc`, `cc` or `cv`.
    UnknownPair {
        /// The key as given.
        key: String,
    },
    /// An influence value is not a number.
    NotANumber {
        /// The key.
        key: String,
        /// The value as given.
        value: String,
    },
}

impl std::fmt::Display for CoarticulationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CoarticulationError::OutOfRange {
                parameter,
                value,
                range,
            } => write!(f, "{parameter} = {value} must be within {range}"),
            CoarticulationError::NotKeyValue { part } => write!(f, "influence '{part}' is not KEY=VALUE"),
            CoarticulationError::UnknownPair { key } => {
                write!(f, "unknown influence pair '{key}' (use vv, vc, cc, cv)")
            }
            CoarticulationError::NotANumber { key, value } => {
                write!(f, "influence {key}: '{value}' is not a number")
            }
        }
    }
}

impl std::error::Error for CoarticulationError {}
