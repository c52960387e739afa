//! Session configuration, as a Rust struct and as the JSON the C ABI takes.

use std::fmt;

use serde::Deserialize;

use super::session::Mode;

use crate::analysis::{AnalyzerConfig, StatsConfig, VoiceProfile, SAMPLE_RATE_RANGE};
use crate::audio_only::{AudioOnlyConfig, Profiles};
use crate::bake::ModelConfig;
use crate::coarticulation::CoarticulationConfig;
use crate::expressive::WeightRange;
use crate::phoneme::{Alphabet, UnknownPolicy};
use crate::rig::Rig;

/// The default `max_phonemes`: a 10-minute line (about 8000 phonemes) pushed at once, plus the
/// history behind the sampling time.
pub const DEFAULT_MAX_PHONEMES: usize = 8192;

/// The speaker's voice profile: a built-in one, or given in full.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum VoiceSpec {
    /// Unknown speaker: a wide adult range with a light prior ([`VoiceProfile::AUTO`]).
    #[default]
    Auto,
    /// [`VoiceProfile::MALE`].
    Male,
    /// [`VoiceProfile::FEMALE`].
    Female,
    /// [`VoiceProfile::CHILD`].
    Child,
    /// A custom or calibrated profile.
    Custom(VoiceProfile),
}

impl VoiceSpec {
    /// The profile it stands for.
    pub fn profile(&self) -> VoiceProfile {
        match self {
            VoiceSpec::Auto => VoiceProfile::AUTO,
            VoiceSpec::Male => VoiceProfile::MALE,
            VoiceSpec::Female => VoiceProfile::FEMALE,
            VoiceSpec::Child => VoiceProfile::CHILD,
            VoiceSpec::Custom(p) => *p,
        }
    }

    /// A built-in profile by name (`auto`, `male`, `female`, `child`; case-insensitive).
    pub fn from_name(name: &str) -> Option<VoiceSpec> {
        match name.trim().to_ascii_lowercase().as_str() {
            "auto" => Some(VoiceSpec::Auto),
            "male" => Some(VoiceSpec::Male),
            "female" => Some(VoiceSpec::Female),
            "child" => Some(VoiceSpec::Child),
            _ => None,
        }
    }
}

/// What a session is made from. Every field has a default ([`SessionConfig::default`]); set the
/// ones you need on a default value (the struct is `#[non_exhaustive]`, so new settings can
/// come without breaking callers). The C ABI and the CLI take the same settings as JSON
/// ([`SessionConfig::from_json`]), with the field names as keys.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SessionConfig {
    /// Input sample rate, Hz (8 000–192 000). Default 48 000.
    pub sample_rate: u32,
    /// Interleaved channels per frame of `push_audio` input (1–64). Default 1.
    pub channels: u16,
    /// The speaker's voice profile. Default [`VoiceSpec::Auto`].
    pub voice: VoiceSpec,
    /// The rig. Default the ARKit preset ([`Rig::preset`]`("arkit")`).
    pub rig: Rig,
    /// Phoneme alphabet, or `None` to detect it from the first phonemes. Default `None`.
    pub alphabet: Option<Alphabet>,
    /// What an unknown phoneme symbol does. Default [`UnknownPolicy::Error`] (refused).
    pub unknown_symbols: UnknownPolicy,
    /// Seconds of voiced speech in the running statistics window. Default 6.
    pub stats_window_s: f32,
    /// Seconds of analysis and phonemes kept behind the sampling time, for interval means and
    /// scrubbing back. Default 10.
    pub history_s: f32,
    /// Seconds of audio the ring holds between drains. Default 1.
    pub ring_s: f32,
    /// Phonemes the session holds or has queued at once: everything ahead of the sampling
    /// time plus the last `history_s` behind it (speech runs at 10–15 a second, so the default
    /// takes a 10-minute line pushed at once). A push that does not fit is refused whole
    /// (`QueueFull`); nothing already queued is ever dropped. Default [`DEFAULT_MAX_PHONEMES`].
    pub max_phonemes: usize,
    /// Lowest F0 searched, Hz. Default 55.
    pub fmin_hz: f32,
    /// Highest F0 searched, Hz. Default 600.
    pub fmax_hz: f32,
    /// Eq. 1–2 weights.
    pub weights: WeightRange,
    /// The coarticulation model.
    pub coarticulation: CoarticulationConfig,
    /// [`Mode::Phonemes`] (the default: phonemes plus audio) or [`Mode::AudioOnly`] (a
    /// microphone: visemes estimated from the audio alone, `output_delay_s` behind it; pushed
    /// phonemes are ignored).
    pub mode: Mode,
    /// Audio-only mode: extra smoothing frames (0–8, 10 ms of delay each). Default 0.
    pub audio_only_lookahead_frames: usize,
    /// Audio-only mode: calibrated profiles, or `None` for the built-in ones.
    pub audio_only_profiles: Option<Profiles>,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            sample_rate: 48_000,
            channels: 1,
            voice: VoiceSpec::Auto,
            rig: Rig::preset(DEFAULT_RIG)
                .unwrap_or_else(|e| unreachable!("the built-in {DEFAULT_RIG} preset: {e}")),
            alphabet: None,
            unknown_symbols: UnknownPolicy::Error,
            stats_window_s: 6.0,
            history_s: 10.0,
            ring_s: 1.0,
            max_phonemes: DEFAULT_MAX_PHONEMES,
            fmin_hz: 55.0,
            fmax_hz: 600.0,
            weights: WeightRange::default(),
            coarticulation: CoarticulationConfig::default(),
            mode: Mode::Phonemes,
            audio_only_lookahead_frames: 0,
            audio_only_profiles: None,
        }
    }
}

/// The default rig preset's name.
const DEFAULT_RIG: &str = "arkit";

/// Why a configuration was refused: the key at fault and why.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The JSON is malformed, not an object, has an unknown key or a value of the wrong type
    /// (the message names the key, with its line and column).
    Json {
        /// serde's message.
        message: String,
    },
    /// A value is out of range, unknown, or inconsistent with another.
    Invalid {
        /// The key (field) at fault, e.g. `ring_s`.
        key: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

impl ConfigError {
    fn invalid(key: &'static str, message: impl Into<String>) -> Self {
        ConfigError::Invalid {
            key,
            message: message.into(),
        }
    }

    /// The key at fault, when one is known.
    pub fn key(&self) -> Option<&'static str> {
        match self {
            ConfigError::Json { .. } => None,
            ConfigError::Invalid { key, .. } => Some(key),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Json { message } => write!(f, "config: {message}"),
            ConfigError::Invalid { message, .. } => f.write_str(message),
        }
    }
}

impl std::error::Error for ConfigError {}

/// A voice in the JSON form: a name or a full profile.
#[derive(Deserialize)]
#[serde(untagged)]
enum JsonVoice {
    Name(String),
    Custom(VoiceProfile),
}

/// A rig in the JSON form: a preset name or an inline mapping.
#[derive(Deserialize)]
#[serde(untagged)]
enum JsonRig {
    Preset(String),
    Mapping(serde_json::Value),
}

/// The JSON form of [`SessionConfig`], for the C ABI and the CLI: the same keys, names where
/// the Rust form has types. An unknown key is an error naming it.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct JsonConfig {
    sample_rate: u32,
    channels: u16,
    voice: JsonVoice,
    rig: JsonRig,
    alphabet: String,
    unknown_symbols: String,
    stats_window_s: f32,
    history_s: f32,
    ring_s: f32,
    max_phonemes: usize,
    fmin_hz: f32,
    fmax_hz: f32,
    weights: WeightRange,
    coarticulation: CoarticulationConfig,
    mode: String,
    audio_only_lookahead_frames: usize,
    audio_only_profiles: Option<serde_json::Value>,
}

impl Default for JsonConfig {
    /// [`SessionConfig::default`], spelled as JSON values: the defaults are defined once.
    fn default() -> Self {
        let d = SessionConfig::default();
        Self {
            sample_rate: d.sample_rate,
            channels: d.channels,
            voice: JsonVoice::Name("auto".into()),
            rig: JsonRig::Preset(DEFAULT_RIG.into()),
            alphabet: "auto".into(),
            unknown_symbols: "error".into(),
            stats_window_s: d.stats_window_s,
            history_s: d.history_s,
            ring_s: d.ring_s,
            max_phonemes: d.max_phonemes,
            fmin_hz: d.fmin_hz,
            fmax_hz: d.fmax_hz,
            weights: d.weights,
            coarticulation: d.coarticulation,
            mode: "phonemes".into(),
            audio_only_lookahead_frames: d.audio_only_lookahead_frames,
            audio_only_profiles: None,
        }
    }
}

impl JsonConfig {
    fn typed(self) -> Result<SessionConfig, ConfigError> {
        let voice = match self.voice {
            JsonVoice::Name(n) => VoiceSpec::from_name(&n).ok_or_else(|| {
                ConfigError::invalid(
                    "voice",
                    format!("voice '{n}' is not one of auto, male, female, child"),
                )
            })?,
            JsonVoice::Custom(p) => VoiceSpec::Custom(p),
        };
        let rig = match self.rig {
            JsonRig::Preset(name) => Rig::preset(&name),
            JsonRig::Mapping(v) => Rig::from_json(&v.to_string()),
        }
        .map_err(|e| ConfigError::invalid("rig", format!("rig: {e}")))?;
        let alphabet = match self.alphabet.trim().to_ascii_lowercase().as_str() {
            "auto" => None,
            other => Some(Alphabet::from_name(other).ok_or_else(|| {
                ConfigError::invalid(
                    "alphabet",
                    format!("alphabet '{other}' is not one of auto, arpabet, sampa, ipa"),
                )
            })?),
        };
        let unknown_symbols = match self.unknown_symbols.trim().to_ascii_lowercase().as_str() {
            "error" => UnknownPolicy::Error,
            "rest" => UnknownPolicy::Rest,
            other => {
                return Err(ConfigError::invalid(
                    "unknown_symbols",
                    format!("unknown_symbols '{other}' is not error or rest"),
                ))
            }
        };
        let mode = match self.mode.trim().to_ascii_lowercase().as_str() {
            "phonemes" => Mode::Phonemes,
            "audio_only" => Mode::AudioOnly,
            other => {
                return Err(ConfigError::invalid(
                    "mode",
                    format!("mode '{other}' is not phonemes or audio_only"),
                ))
            }
        };
        let audio_only_profiles = match self.audio_only_profiles {
            None | Some(serde_json::Value::Null) => None,
            // The JSON itself, or (as saved in a settings store) a string holding it.
            Some(serde_json::Value::String(json)) => Some(Profiles::from_json(&json).map_err(|e| {
                ConfigError::invalid(
                    "audio_only_profiles",
                    format!("audio_only_profiles (a string): {e}"),
                )
            })?),
            Some(v) => Some(Profiles::from_json(&v.to_string()).map_err(|e| {
                ConfigError::invalid("audio_only_profiles", format!("audio_only_profiles: {e}"))
            })?),
        };
        Ok(SessionConfig {
            sample_rate: self.sample_rate,
            channels: self.channels,
            voice,
            rig,
            alphabet,
            unknown_symbols,
            stats_window_s: self.stats_window_s,
            history_s: self.history_s,
            ring_s: self.ring_s,
            max_phonemes: self.max_phonemes,
            fmin_hz: self.fmin_hz,
            fmax_hz: self.fmax_hz,
            weights: self.weights,
            coarticulation: self.coarticulation,
            mode,
            audio_only_lookahead_frames: self.audio_only_lookahead_frames,
            audio_only_profiles,
        })
    }
}

/// A configuration resolved into the pieces a session is built from.
#[derive(Debug)]
pub(crate) struct Resolved {
    pub analyzer: AnalyzerConfig,
    pub model: ModelConfig,
    pub rig: Rig,
    pub alphabet: Option<Alphabet>,
    pub unknown: UnknownPolicy,
    pub audio_only: Option<AudioOnlyConfig>,
}

impl SessionConfig {
    /// Parses the JSON form (`""`, `"{}"` or whitespace give the defaults): the field names as
    /// keys, names for the typed fields (`"alphabet": "ipa"`, `"mode": "audio_only"`, `"rig":
    /// "arkit"` or an inline mapping, `"voice": "female"` or a profile object). Values are
    /// checked when the session is made.
    ///
    /// # Errors
    /// [`ConfigError`] naming the key or value at fault, with its line and column.
    pub fn from_json(json: &str) -> Result<Self, ConfigError> {
        if json.trim().is_empty() {
            return Ok(Self::default());
        }
        let value: serde_json::Value = serde_json::from_str(json).map_err(|e| ConfigError::Json {
            message: e.to_string(),
        })?;
        if !value.is_object() {
            return Err(ConfigError::Json {
                message: "expected a JSON object".into(),
            });
        }
        let dto: JsonConfig = serde_json::from_value(value).map_err(|e| ConfigError::Json {
            message: e.to_string(),
        })?;
        dto.typed()
    }

    pub(crate) fn resolve(&self) -> Result<Resolved, ConfigError> {
        let (lo, hi) = SAMPLE_RATE_RANGE;
        if !(lo..=hi).contains(&self.sample_rate) {
            return Err(ConfigError::invalid(
                "sample_rate",
                format!("sample_rate {} is not within {lo}–{hi} Hz", self.sample_rate),
            ));
        }
        if !(1..=64).contains(&self.channels) {
            return Err(ConfigError::invalid(
                "channels",
                format!("channels {} is not within 1–64", self.channels),
            ));
        }
        let voice = self.voice.profile();
        voice
            .validate()
            .map_err(|e| ConfigError::invalid("voice", format!("voice: {e}")))?;
        let checks = [
            ("history_s", self.history_s, 1.0, 600.0),
            ("ring_s", self.ring_s, 0.05, 30.0),
            ("stats_window_s", self.stats_window_s, 0.1, 3600.0),
        ];
        for (name, v, min, max) in checks {
            if !(v.is_finite() && v >= min && v <= max) {
                return Err(ConfigError::invalid(
                    name,
                    format!("{name} {v} is not within {min}–{max}"),
                ));
            }
        }
        if !(16..=1_000_000).contains(&self.max_phonemes) {
            return Err(ConfigError::invalid(
                "max_phonemes",
                format!("max_phonemes {} is not within 16–1000000", self.max_phonemes),
            ));
        }
        let analyzer = AnalyzerConfig {
            sample_rate: self.sample_rate,
            fmin_hz: self.fmin_hz,
            fmax_hz: self.fmax_hz,
            stats: StatsConfig {
                window_s: self.stats_window_s,
                voice,
                ..StatsConfig::default()
            },
            ..AnalyzerConfig::default()
        };
        analyzer
            .validate()
            .map_err(|e| ConfigError::invalid("fmin_hz", e.to_string()))?;
        let model = ModelConfig {
            weights: self.weights,
            coarticulation: self.coarticulation,
        };
        model
            .validate()
            .map_err(|e| ConfigError::invalid("coarticulation", e.to_string()))?;
        let audio_only = match self.mode {
            Mode::Phonemes => None,
            Mode::AudioOnly => {
                let c = AudioOnlyConfig {
                    sample_rate: self.sample_rate,
                    lookahead_frames: self.audio_only_lookahead_frames,
                    profiles: self.audio_only_profiles.clone().unwrap_or_default(),
                    ..AudioOnlyConfig::default()
                };
                c.validate()
                    .map_err(|e| ConfigError::invalid("audio_only", format!("audio_only: {e}")))?;
                Some(c)
            }
        };
        Ok(Resolved {
            analyzer,
            model,
            rig: self.rig.clone(),
            alphabet: self.alphabet,
            unknown: self.unknown_symbols,
            audio_only,
        })
    }
}
