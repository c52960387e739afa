//! Session configuration, as a Rust struct and as the JSON the C ABI takes.

use serde::Deserialize;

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

/// A voice profile by name (`auto`, `male`, `female`, `child`) or given in full.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum VoiceSpec {
    /// A built-in profile.
    Name(String),
    /// A custom profile.
    Custom(VoiceProfile),
}

/// A rig by preset name (`paper`, `arkit`, `oculus`, `vrm`, `rhubarb`, …) or an inline
/// mapping in the JSON shape of [`Rig::from_json`].
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum RigSpec {
    /// A preset.
    Preset(String),
    /// An inline mapping.
    Mapping(serde_json::Value),
}

/// What a session is made from. Every field has a default; JSON keys are the field names, and
/// an unknown key is an error naming it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SessionConfig {
    /// Input sample rate, Hz (8 000–192 000). Default 48 000.
    pub sample_rate: u32,
    /// Interleaved channels per frame of `push_audio` input (1–64). Default 1.
    pub channels: u16,
    /// The speaker's voice profile. Default `auto`.
    pub voice: VoiceSpec,
    /// The rig. Default `arkit`.
    pub rig: RigSpec,
    /// Phoneme alphabet: `auto`, `arpabet`, `sampa` or `ipa`. Default `auto`.
    pub alphabet: String,
    /// Unknown phoneme symbols: `error` (refused) or `rest` (counted, treated as a pause).
    pub unknown_symbols: String,
    /// Seconds of voiced speech in the running statistics window. Default 6.
    pub stats_window_s: f32,
    /// Seconds of analysis and phonemes kept behind the newest audio, for interval means and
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
    /// `phonemes` (the default: phonemes plus audio) or `audio_only` (a microphone: visemes
    /// estimated from the audio alone, `output_delay_s` behind it; pushed phonemes are ignored).
    pub mode: String,
    /// Audio-only mode: extra smoothing frames (0–8, 10 ms of delay each). Default 0.
    pub audio_only_lookahead_frames: usize,
    /// Audio-only mode: calibrated profiles (the JSON of `audio_only::Profiles::to_json`, as an
    /// object or as a string holding it), or `null` for the built-in ones.
    pub audio_only_profiles: Option<serde_json::Value>,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            sample_rate: 48_000,
            channels: 1,
            voice: VoiceSpec::Name("auto".into()),
            rig: RigSpec::Preset("arkit".into()),
            alphabet: "auto".into(),
            unknown_symbols: "error".into(),
            stats_window_s: 6.0,
            history_s: 10.0,
            ring_s: 1.0,
            max_phonemes: DEFAULT_MAX_PHONEMES,
            fmin_hz: 55.0,
            fmax_hz: 600.0,
            weights: WeightRange::default(),
            coarticulation: CoarticulationConfig::default(),
            mode: "phonemes".into(),
            audio_only_lookahead_frames: 0,
            audio_only_profiles: None,
        }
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
    /// Parses JSON (`""`, `"{}"` or whitespace give the defaults).
    ///
    /// # Errors
    /// A message naming the key or value at fault, with its line and column.
    pub fn from_json(json: &str) -> Result<Self, String> {
        if json.trim().is_empty() {
            return Ok(Self::default());
        }
        let value: serde_json::Value = serde_json::from_str(json).map_err(|e| format!("config: {e}"))?;
        if !value.is_object() {
            return Err("config: expected a JSON object".into());
        }
        serde_json::from_value(value).map_err(|e| format!("config: {e}"))
    }

    pub(crate) fn resolve(&self) -> Result<Resolved, String> {
        let (lo, hi) = SAMPLE_RATE_RANGE;
        if !(lo..=hi).contains(&self.sample_rate) {
            return Err(format!(
                "sample_rate {} is not within {lo}–{hi} Hz",
                self.sample_rate
            ));
        }
        if !(1..=64).contains(&self.channels) {
            return Err(format!("channels {} is not within 1–64", self.channels));
        }
        let voice = match &self.voice {
            VoiceSpec::Name(n) => VoiceProfile::from_name(n)
                .ok_or_else(|| format!("voice '{n}' is not one of auto, male, female, child"))?,
            VoiceSpec::Custom(p) => {
                p.validate().map_err(|e| format!("voice: {e}"))?;
                *p
            }
        };
        let rig = match &self.rig {
            RigSpec::Preset(name) => Rig::preset(name).map_err(|e| format!("rig: {e}"))?,
            RigSpec::Mapping(v) => Rig::from_json(&v.to_string()).map_err(|e| format!("rig: {e}"))?,
        };
        let alphabet = match self.alphabet.trim().to_ascii_lowercase().as_str() {
            "auto" => None,
            other => Some(
                Alphabet::from_name(other)
                    .ok_or_else(|| format!("alphabet '{other}' is not one of auto, arpabet, sampa, ipa"))?,
            ),
        };
        let unknown = match self.unknown_symbols.trim().to_ascii_lowercase().as_str() {
            "error" => UnknownPolicy::Error,
            "rest" => UnknownPolicy::Rest,
            other => return Err(format!("unknown_symbols '{other}' is not error or rest")),
        };
        let checks = [
            ("history_s", self.history_s, 1.0, 600.0),
            ("ring_s", self.ring_s, 0.05, 30.0),
            ("stats_window_s", self.stats_window_s, 0.1, 3600.0),
        ];
        for (name, v, min, max) in checks {
            if !(v.is_finite() && v >= min && v <= max) {
                return Err(format!("{name} {v} is not within {min}–{max}"));
            }
        }
        if !(16..=1_000_000).contains(&self.max_phonemes) {
            return Err(format!(
                "max_phonemes {} is not within 16–1000000",
                self.max_phonemes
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
        analyzer.validate().map_err(|e| e.to_string())?;
        let model = ModelConfig {
            weights: self.weights,
            coarticulation: self.coarticulation,
        };
        model.validate()?;
        let audio_only = match self.mode.trim().to_ascii_lowercase().as_str() {
            "phonemes" => None,
            "audio_only" => {
                let profiles = match &self.audio_only_profiles {
                    None | Some(serde_json::Value::Null) => Profiles::default(),
                    // The JSON itself, or (as saved in a settings store) a string holding it.
                    Some(serde_json::Value::String(json)) => Profiles::from_json(json)
                        .map_err(|e| format!("audio_only_profiles (a string): {e}"))?,
                    Some(v) => Profiles::from_json(&v.to_string())
                        .map_err(|e| format!("audio_only_profiles: {e}"))?,
                };
                let c = AudioOnlyConfig {
                    sample_rate: self.sample_rate,
                    lookahead_frames: self.audio_only_lookahead_frames,
                    profiles,
                    ..AudioOnlyConfig::default()
                };
                c.validate().map_err(|e| format!("audio_only: {e}"))?;
                Some(c)
            }
            other => return Err(format!("mode '{other}' is not phonemes or audio_only")),
        };
        Ok(Resolved {
            analyzer,
            model,
            rig,
            alphabet,
            unknown,
            audio_only,
        })
    }
}
