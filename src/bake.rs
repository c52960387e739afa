//! Offline baking: a whole clip and its phoneme track → weights per frame for a rig. The same
//! model the streaming session runs, fed everything at once. Allocating; not for the audio
//! thread.

use std::fmt;

use crate::analysis::{analyze_all, AnalyzerConfig, ConfigError, Frame, FrameHistory, StatsSnapshot};
use crate::coarticulation::{Articulation, CoarticulationConfig, Timeline, Unit};
use crate::expressive::{phoneme_weight, WeightRange};
use crate::formats::{Label, PhonemeTrack};
use crate::phoneme::{Alphabet, Phone, PhonemeError, PhonemeParser, Stress, UnknownPolicy};
use crate::rig::{Rig, SOURCE_COUNT};

/// Where Eq. 1–2 take F̄, F_min, F_max, Ī, I_min, I_max from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StatsSource {
    /// The running statistics at each phoneme's end (this crate's default; works on live speech).
    Running,
    /// The paper's whole-clip values: F̄ and Ī the means of the phonemes' means, the extremes
    /// the minimum and maximum over the clip's voiced frames.
    Clip,
}

/// The animation model's parameters: Eq. 1–2 weights and the coarticulation model.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// W_min, W̄_p, W_max.
    pub weights: WeightRange,
    /// Curves, onsets, influence and rules.
    pub coarticulation: CoarticulationConfig,
}

impl ModelConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), String> {
        self.weights.validate().map_err(str::to_string)?;
        self.coarticulation.validate()
    }
}

/// Options of [`bake`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BakeOptions {
    /// Output frames per second.
    pub fps: f64,
    /// Phoneme alphabet; `None` detects it from the track.
    pub alphabet: Option<Alphabet>,
    /// What an unknown phoneme symbol does.
    pub unknown: UnknownPolicy,
    /// Running or whole-clip statistics.
    pub stats: StatsSource,
    /// Analyzer settings (the sample rate is taken from the audio).
    pub analyzer: AnalyzerConfig,
    /// The model.
    pub model: ModelConfig,
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            fps: 60.0,
            alphabet: None,
            unknown: UnknownPolicy::Error,
            stats: StatsSource::Running,
            analyzer: AnalyzerConfig::default(),
            model: ModelConfig::default(),
        }
    }
}

/// Why a bake failed.
#[derive(Debug)]
pub enum BakeError {
    /// The analyzer refused the audio's format or its settings.
    Analyzer(ConfigError),
    /// A phoneme symbol is unknown (under [`UnknownPolicy::Error`]).
    Phoneme(PhonemeError),
    /// A model parameter or option is invalid.
    Config(String),
}

impl fmt::Display for BakeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BakeError::Analyzer(e) => write!(f, "{e}"),
            BakeError::Phoneme(e) => write!(f, "{e}"),
            BakeError::Config(e) => f.write_str(e),
        }
    }
}

impl std::error::Error for BakeError {}

/// A baked clip.
#[derive(Clone, Debug)]
pub struct Baked {
    /// Frames per second.
    pub fps: f64,
    /// The rig's channel names.
    pub channels: Vec<String>,
    /// One row per frame, frame `i` at `i / fps`, from 0 to the end of the audio.
    pub frames: Vec<Vec<f32>>,
    /// The model's source weights per frame (18 visemes, jaw, lip), before the rig.
    pub sources: Vec<[f32; SOURCE_COUNT]>,
    /// The scheduled phonemes with their expressive weights.
    pub units: Vec<Unit>,
    /// The phoneme labels, as given, parallel to `units`.
    pub labels: Vec<String>,
    /// The scheduled viseme curves.
    pub timeline: Timeline,
    /// Unknown symbols mapped to rest (under [`UnknownPolicy::Rest`]).
    pub unknown_symbols: usize,
    /// The audio's duration in seconds.
    pub duration_s: f64,
}

fn stress_from_digit(d: u8) -> Stress {
    match d {
        1 => Stress::Primary,
        2 => Stress::Secondary,
        _ => Stress::Unstressed,
    }
}

/// A phoneme track parsed into articulations.
#[derive(Clone, Debug, Default)]
pub struct ParsedTrack {
    /// Each item's articulation (silence kept as [`Phone::SILENCE`]) and interval.
    pub items: Vec<(Articulation, f64, f64)>,
    /// The labels as given, parallel to `items`.
    pub labels: Vec<String>,
    /// Unknown symbols mapped to rest.
    pub unknown_symbols: usize,
}

/// Parses a track's labels into articulations (silence kept), with their labels.
///
/// # Errors
/// [`BakeError::Phoneme`] for an unknown symbol under [`UnknownPolicy::Error`].
pub fn articulations(
    track: &PhonemeTrack,
    alphabet: Option<Alphabet>,
    unknown: UnknownPolicy,
) -> Result<ParsedTrack, BakeError> {
    let symbols: Vec<&str> = track
        .items
        .iter()
        .filter_map(|i| match &i.label {
            Label::Phoneme { symbol, .. } => Some(symbol.as_str()),
            _ => None,
        })
        .collect();
    let alphabet = alphabet.unwrap_or_else(|| Alphabet::detect(&symbols));
    let mut parser = PhonemeParser::new()
        .with_alphabet(Some(alphabet))
        .with_unknown_policy(unknown);
    let mut out = Vec::with_capacity(track.items.len());
    let mut labels = Vec::with_capacity(track.items.len());
    for item in &track.items {
        let (what, label) = match &item.label {
            Label::Phoneme { symbol, stress } => {
                let mut phone = parser.parse_next(symbol).map_err(BakeError::Phoneme)?;
                if let Some(d) = stress {
                    phone = phone.with_stress(stress_from_digit(*d));
                }
                (Articulation::Phone(phone), symbol.clone())
            }
            Label::Viseme(v) => (Articulation::Viseme(*v), v.name().to_string()),
            Label::Silence => (Articulation::Phone(Phone::SILENCE), "_".to_string()),
        };
        out.push((what, item.start_s, item.end_s));
        labels.push(label);
    }
    Ok(ParsedTrack {
        items: out,
        labels,
        unknown_symbols: parser.unknown_count(),
    })
}

/// The expressive peak weight of one phoneme from the analysis frames (Eq. 1–2): F_p and I_p
/// are the interval means over the phoneme; an unvoiced plosive or fricative takes F_p from
/// the 50 ms around it.
pub fn peak_weight(
    what: &Articulation,
    start_s: f64,
    end_s: f64,
    history: &FrameHistory,
    stats: &StatsSnapshot,
    range: &WeightRange,
) -> f32 {
    let Articulation::Phone(phone) = what else {
        return range.w_neutral;
    };
    let means = history.interval(start_s, end_s);
    let mut f0 = means.f0_hz;
    if f0.is_none() && (phone.is_plosive() || phone.is_fricative()) {
        f0 = history.interval(start_s - 0.05, end_s + 0.05).f0_hz;
    }
    phoneme_weight(phone, f0, means.rms_db, stats, range)
}

/// The paper's whole-clip statistics.
fn clip_stats(frames: &[Frame], items: &[(Articulation, f64, f64)], history: &FrameHistory) -> StatsSnapshot {
    let voiced: Vec<&Frame> = frames.iter().filter(|f| f.voiced).collect();
    let (mut f0s, mut dbs) = (Vec::new(), Vec::new());
    for (what, s, e) in items {
        if matches!(what, Articulation::Phone(p) if p.is_silence()) {
            continue;
        }
        let m = history.interval(*s, *e);
        f0s.extend(m.f0_hz);
        dbs.extend(m.rms_db);
    }
    let mean = |v: &[f32], fallback: f32| {
        if v.is_empty() {
            fallback
        } else {
            v.iter().sum::<f32>() / v.len() as f32
        }
    };
    let fold = |it: &mut dyn Iterator<Item = f32>, min: bool| {
        it.fold(if min { f32::INFINITY } else { f32::NEG_INFINITY }, |a, b| {
            if min {
                a.min(b)
            } else {
                a.max(b)
            }
        })
    };
    let profile = frames.last().map(|f| f.stats).unwrap_or_default();
    if voiced.is_empty() {
        return profile;
    }
    StatsSnapshot {
        f0_mean_hz: mean(&f0s, profile.f0_mean_hz),
        f0_low_hz: fold(&mut voiced.iter().map(|f| f.f0_hz), true),
        f0_high_hz: fold(&mut voiced.iter().map(|f| f.f0_hz), false),
        rms_mean_db: mean(&dbs, profile.rms_mean_db),
        rms_low_db: fold(&mut voiced.iter().map(|f| f.rms_db), true),
        rms_high_db: fold(&mut voiced.iter().map(|f| f.rms_db), false),
        speech_s: voiced.len() as f32 * 0.01,
    }
}

/// Bakes a clip: analysis, expressive weights, coarticulation, rig. Frames run from 0 to the
/// end of the audio at `options.fps`.
///
/// # Errors
/// [`BakeError`] for an unsupported sample rate, invalid options or an unknown phoneme.
pub fn bake(
    samples: &[f32],
    sample_rate: u32,
    track: &PhonemeTrack,
    rig: &Rig,
    options: &BakeOptions,
) -> Result<Baked, BakeError> {
    if !(options.fps.is_finite() && options.fps > 0.0 && options.fps <= 1000.0) {
        return Err(BakeError::Config(format!(
            "fps {} must be within (0, 1000]",
            options.fps
        )));
    }
    options.model.validate().map_err(BakeError::Config)?;
    let analyzer = AnalyzerConfig {
        sample_rate,
        ..options.analyzer
    };
    let frames = analyze_all(samples, analyzer).map_err(BakeError::Analyzer)?;
    let mut history = FrameHistory::new(analyzer.hop_s, frames.len() + 1);
    for f in &frames {
        history.push(f);
    }
    let ParsedTrack {
        items,
        labels,
        unknown_symbols,
    } = articulations(track, options.alphabet, options.unknown)?;
    let clip = (options.stats == StatsSource::Clip).then(|| clip_stats(&frames, &items, &history));
    let range = options.model.weights;
    let units: Vec<Unit> = items
        .iter()
        .map(|&(what, start_s, end_s)| {
            let stats = clip.or_else(|| history.stats_at(end_s)).unwrap_or_default();
            Unit::new(
                what,
                start_s,
                end_s,
                peak_weight(&what, start_s, end_s, &history, &stats, &range),
            )
        })
        .collect();
    let timeline = Timeline::build(&units, &options.model.coarticulation);
    let duration_s = samples.len() as f64 / f64::from(sample_rate);
    let count = (duration_s * options.fps).floor() as usize + 1;
    let mut sources = Vec::with_capacity(count);
    let mut rows = Vec::with_capacity(count);
    let mut src = [0.0f32; SOURCE_COUNT];
    for i in 0..count {
        timeline.sample(i as f64 / options.fps, &mut src);
        sources.push(src);
        let mut row = vec![0.0; rig.channel_count()];
        rig.apply(&src, &mut row);
        rows.push(row);
    }
    Ok(Baked {
        fps: options.fps,
        channels: rig.channels().to_vec(),
        frames: rows,
        sources,
        units,
        labels,
        timeline,
        unknown_symbols,
        duration_s,
    })
}
