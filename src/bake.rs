//! Offline baking: a whole clip and its phoneme track → weights per frame for a rig.
//!
//! A bake *is* a live [`Session`]: the track goes into its phoneme queue, the clip into its
//! audio ring a second at a time, [`Session::flush_audio`] ends it, and each frame is sampled
//! once the audio it depends on has been analysed. So a stream that keeps the documented lead
//! equals the bake by construction, however its work is split in time. Allocating; not for the
//! audio thread.

use std::fmt;

use crate::analysis::{analyze_all, AnalyzerConfig, ConfigError, Frame, FrameHistory, StatsSnapshot};
use crate::coarticulation::{Articulation, CoarticulationConfig, CoarticulationError, Timeline, Unit};
use crate::expressive::{WeightRange, WeightRangeError};
use crate::formats::{Label, PhonemeTrack};
use crate::phoneme::{Alphabet, Phone, PhonemeError, PhonemeParser, Stress, UnknownPolicy};
use crate::rig::{Rig, SOURCE_COUNT};
pub use crate::schedule::peak_weight;
use crate::schedule::{Item, F0_WIDEN_S};
use crate::stream::{Build, Session, SessionError};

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
    ///
    /// # Errors
    /// [`ModelError`] naming the parameter at fault.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.weights.validate().map_err(ModelError::Weights)?;
        self.coarticulation.validate().map_err(ModelError::Coarticulation)
    }
}

/// Why a model parameter was refused.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// The Eq. 1–2 weights are not `0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1`.
    Weights(WeightRangeError),
    /// A coarticulation parameter is out of range.
    Coarticulation(CoarticulationError),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Weights(e) => e.fmt(f),
            ModelError::Coarticulation(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ModelError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ModelError::Weights(e) => Some(e),
            ModelError::Coarticulation(e) => Some(e),
        }
    }
}

/// Options of [`bake`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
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
#[non_exhaustive]
pub enum BakeError {
    /// The analyzer refused the audio's format or its settings.
    Analyzer(ConfigError),
    /// A phoneme symbol is unknown (under [`UnknownPolicy::Error`]).
    Phoneme(PhonemeError),
    /// A model parameter is invalid.
    Model(ModelError),
    /// The frame rate is not within (0, 1000].
    Fps(f64),
    /// The session the bake runs refused (it names the setting).
    Session(SessionError),
    /// The track holds more phonemes than a session can (1 000 000).
    TooManyPhonemes(usize),
}

impl fmt::Display for BakeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BakeError::Analyzer(e) => write!(f, "{e}"),
            BakeError::Phoneme(e) => write!(f, "{e}"),
            BakeError::Model(e) => write!(f, "{e}"),
            BakeError::Fps(fps) => write!(f, "fps {fps} must be within (0, 1000]"),
            BakeError::Session(e) => write!(f, "{e}"),
            BakeError::TooManyPhonemes(n) => write!(f, "{n} phonemes is more than a session holds (1000000)"),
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

/// Audio fed to the bake's session per step (and the size of its ring), in seconds.
const BAKE_STEP_S: f64 = 1.0;

/// Bakes a clip: analysis, expressive weights, coarticulation, rig — by running a [`Session`]
/// over it (see the module docs). Frames run from 0 to the end of the audio at `options.fps`.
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
        return Err(BakeError::Fps(options.fps));
    }
    options.model.validate().map_err(BakeError::Model)?;
    let analyzer = AnalyzerConfig {
        sample_rate,
        ..options.analyzer
    };
    analyzer.validate().map_err(BakeError::Analyzer)?;
    let ParsedTrack {
        items,
        labels,
        unknown_symbols,
    } = articulations(track, options.alphabet, options.unknown)?;
    // What a live session would accept; anything else was never schedulable.
    let mut queued: Vec<(Item, usize)> = items
        .iter()
        .enumerate()
        .filter(|(_, (_, s, e))| s.is_finite() && e.is_finite() && *s >= 0.0 && e > s)
        .map(|(i, &(what, s, e))| (Item::new(what, s, e), i))
        .collect();
    queued.sort_by(|a, b| Item::order(&a.0, &b.0));
    let fixed_stats = (options.stats == StatsSource::Clip).then(|| clip_stats_of(samples, analyzer, &items));
    let fixed_stats = fixed_stats.transpose().map_err(BakeError::Analyzer)?;
    let step = ((BAKE_STEP_S * f64::from(sample_rate)) as usize).max(256);
    let (mut session, mut audio) = Session::build(Build {
        resolved: crate::stream::Resolved {
            analyzer,
            model: options.model,
            rig: rig.clone(),
            alphabet: None,
            unknown: options.unknown,
            audio_only: None,
        },
        sample_rate,
        channels: 1,
        ring_frames: step,
        max_phonemes: queued.len() + 16,
        history_s: 10.0,
        history_frames: 0,
        keep_past: true,
        max_drain_frames: step,
    })
    .map_err(BakeError::Session)?;
    if let Some(stats) = fixed_stats {
        session.set_fixed_stats(stats);
    }
    let only_items: Vec<Item> = queued.iter().map(|(item, _)| *item).collect();
    session
        .phoneme_input()
        .push_items(&only_items)
        .map_err(|_| BakeError::TooManyPhonemes(only_items.len()))?;

    // A frame is final once every phoneme whose curve reaches it has its audio analysed: the
    // longest onset, the longest phoneme, and the weight's settling time.
    let latency = session.latency();
    let longest = items
        .iter()
        .filter(|(w, _, _)| !matches!(w, Articulation::Phone(p) if p.is_silence()))
        .map(|(_, s, e)| e - s)
        .fold(0.0f64, f64::max);
    let audio_lead = latency.max_onset_s + longest + latency.weight_settle_s + F0_WIDEN_S;

    let duration_s = samples.len() as f64 / f64::from(sample_rate);
    let count = (duration_s * options.fps).floor() as usize + 1;
    let mut sources = Vec::with_capacity(count);
    let mut rows = Vec::with_capacity(count);
    let channels = rig.channel_count();
    let mut next = 0usize;
    let mut sample_until = |session: &mut Session, until_s: f64, next: &mut usize| {
        while *next < count && (*next as f64 / options.fps) <= until_s {
            let mut row = vec![0.0; channels];
            // The time is finite and the row fits the rig: sampling cannot fail.
            let _ = session.sample(*next as f64 / options.fps, &mut row);
            sources.push(*session.last_sources());
            rows.push(row);
            *next += 1;
        }
    };
    for chunk in samples.chunks(step) {
        audio.push_audio(chunk);
        session.update();
        let analysed = session.analysed_s();
        sample_until(&mut session, analysed - audio_lead, &mut next);
    }
    session.flush_audio();
    sample_until(&mut session, f64::INFINITY, &mut next);

    // The report: every phoneme with its final weight, in the scheduler's order.
    let units = session.units();
    let labels: Vec<String> = queued
        .iter()
        .map(|(_, i)| labels.get(*i).cloned().unwrap_or_default())
        .collect();
    let timeline = Timeline::build(&units, &options.model.coarticulation);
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

/// The paper's whole-clip statistics of a clip (a pre-pass: the whole clip must be known).
fn clip_stats_of(
    samples: &[f32],
    analyzer: AnalyzerConfig,
    items: &[(Articulation, f64, f64)],
) -> Result<StatsSnapshot, ConfigError> {
    let frames = analyze_all(samples, analyzer)?;
    let mut history = FrameHistory::new(analyzer.hop_s, frames.len() + 1);
    for f in &frames {
        history.push(f);
    }
    Ok(clip_stats(&frames, items, &history))
}
