//! Offline baking: a whole clip and its phoneme track → weights per frame for a rig.
//!
//! A bake *is* a live [`Session`]: the track goes into its phoneme queue, the clip into its
//! audio ring a few seconds at a time, [`Session::flush_audio`] ends it, and each frame is sampled
//! once the audio it depends on has been analysed. So a stream that keeps the documented lead
//! equals the bake by construction, however its work is split in time. Allocating; not for the
//! audio thread.

use std::fmt;

mod clip_stats;
use clip_stats::ClipStats;

#[cfg(test)]
use crate::analysis::{analyze_all, Frame, FrameHistory, StatsSnapshot};
use crate::analysis::{AnalyzerConfig, ConfigError};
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

impl Baked {
    /// A [`bake_streaming`] run's summary with the frames and sources its sink collected.
    pub fn from_summary(
        summary: BakeSummary,
        frames: Vec<Vec<f32>>,
        sources: Vec<[f32; SOURCE_COUNT]>,
    ) -> Baked {
        Baked {
            fps: summary.fps,
            channels: summary.channels,
            frames,
            sources,
            units: summary.units,
            labels: summary.labels,
            timeline: summary.timeline,
            unknown_symbols: summary.unknown_symbols,
            duration_s: summary.duration_s,
        }
    }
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

/// The paper's whole-clip statistics from every frame and a history of them all: the
/// reference [`ClipStats`] must equal (it holds O(phonemes), not O(frames)).
#[cfg(test)]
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

/// Audio fed to the bake's session per step (and the size of its ring), in seconds. Each step
/// settles the weights of the phonemes its audio completes and so rebuilds the timeline window
/// once (about 11 s of phonemes): a longer step rebuilds less often. Three seconds is the most
/// that keeps the step's frames within 3 s (`WINDOW_AHEAD_S / 2`) of the window's centre, past
/// which sampling would rebuild it a second time. The frames do not depend on the step (the
/// session's output does not depend on how its drains are split).
const BAKE_STEP_S: f64 = 3.0;

/// Samples per `push_audio` call, as an audio callback delivers them: a copy of this size
/// stays in the CPU's vector loop (larger ones become `rep movsb`, which callgrind counts a
/// byte at a time; the time is the same).
const BAKE_PUSH_BLOCK: usize = 1024;

/// Bakes a clip: analysis, expressive weights, coarticulation, rig — by running a [`Session`]
/// over it (see the module docs). Frames run from 0 to the end of the audio at `options.fps`.
/// The clip and every frame are in memory; [`bake_streaming`] is the same bake with neither.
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
    // Every frame's row, reserved once: `floor(duration · fps) + 1` frames.
    let expected = if options.fps.is_finite() && options.fps > 0.0 && options.fps <= 1000.0 {
        (samples.len() as f64 / f64::from(sample_rate.max(1)) * options.fps) as usize + 1
    } else {
        0
    };
    let mut frames = Vec::with_capacity(expected);
    let mut sources = Vec::with_capacity(expected);
    let summary = bake_streaming(
        sample_rate,
        |feed: &mut dyn FnMut(&[f32]) -> Result<(), BakeError>| feed(samples),
        track,
        rig,
        options,
        |frame: BakedFrame<'_>| {
            frames.push(frame.weights.to_vec());
            sources.push(*frame.sources);
            Ok(())
        },
    )?;
    Ok(Baked::from_summary(summary, frames, sources))
}

/// One frame of a [`bake_streaming`] run, lent to its sink.
#[derive(Clone, Copy, Debug)]
pub struct BakedFrame<'a> {
    /// Frame number, from 0; the frame is at `index / fps` seconds.
    pub index: usize,
    /// `index / fps`.
    pub time_s: f64,
    /// The rig's channel weights.
    pub weights: &'a [f32],
    /// The model's source weights (18 visemes, jaw, lip), before the rig.
    pub sources: &'a [f32; SOURCE_COUNT],
}

/// What a [`bake_streaming`] run reports besides its frames: a [`Baked`] without `frames`
/// and `sources`.
#[derive(Clone, Debug)]
pub struct BakeSummary {
    /// Frames per second.
    pub fps: f64,
    /// The rig's channel names.
    pub channels: Vec<String>,
    /// Frames handed to the sink: `floor(duration_s · fps) + 1`.
    pub frames: usize,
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

/// [`bake`] with the audio streamed in and the frames streamed out, so memory does not grow
/// with the clip: a second of audio, the session, and the phoneme track (plus, for
/// [`StatsSource::Clip`], a few numbers per phoneme).
///
/// `clip` plays the whole mono clip through the callback it is given, in blocks of any size,
/// and returns the callback's first error (or its own, e.g. a read error). It is called once,
/// or twice with [`StatsSource::Clip`]: the paper's whole-clip statistics need a pass over
/// the clip before the first frame. `sink` receives every frame in order, once, as soon as it
/// is final. The frames equal [`bake`]'s, which is this function collecting them.
///
/// # Errors
/// [`BakeError`] (converted into `E`) as [`bake`]; `clip`'s and `sink`'s errors as they are.
pub fn bake_streaming<E, C, S>(
    sample_rate: u32,
    mut clip: C,
    track: &PhonemeTrack,
    rig: &Rig,
    options: &BakeOptions,
    sink: S,
) -> Result<BakeSummary, E>
where
    E: From<BakeError>,
    C: FnMut(&mut dyn FnMut(&[f32]) -> Result<(), E>) -> Result<(), E>,
    S: FnMut(BakedFrame<'_>) -> Result<(), E>,
{
    if !(options.fps.is_finite() && options.fps > 0.0 && options.fps <= 1000.0) {
        return Err(BakeError::Fps(options.fps).into());
    }
    options.model.validate().map_err(BakeError::Model)?;
    let analyzer = AnalyzerConfig {
        sample_rate,
        ..options.analyzer
    };
    analyzer.validate().map_err(BakeError::Analyzer)?;
    let ParsedTrack {
        items,
        mut labels,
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
    let fixed_stats = if options.stats == StatsSource::Clip {
        let mut pass = ClipStats::new(analyzer, &items).map_err(BakeError::Analyzer)?;
        clip(&mut |block: &[f32]| {
            pass.push(block);
            Ok(())
        })?;
        Some(pass.finish(&items))
    } else {
        None
    };
    let step = ((BAKE_STEP_S * f64::from(sample_rate)) as usize).max(256);
    let (mut session, audio) = Session::build(Build {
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
    drop(only_items);

    // A frame is final once every phoneme whose curve reaches it has its audio analysed: the
    // longest onset, the longest phoneme, and the weight's settling time.
    let latency = session.latency();
    let longest = items
        .iter()
        .filter(|(w, _, _)| !matches!(w, Articulation::Phone(p) if p.is_silence()))
        .map(|(_, s, e)| e - s)
        .fold(0.0f64, f64::max);
    let audio_lead = latency.max_onset_s + longest + latency.weight_settle_s + F0_WIDEN_S;
    drop(items);

    let mut run = Run {
        row: vec![0.0; rig.channel_count()],
        session,
        audio,
        sink,
        next: 0,
        fps: options.fps,
        sample_rate,
        audio_lead,
        pending: Vec::with_capacity(step),
        step,
        pushed: 0,
    };
    clip(&mut |block: &[f32]| run.feed(block))?;
    let pending = std::mem::take(&mut run.pending);
    if !pending.is_empty() {
        run.push(&pending)?;
    }
    run.session.flush_audio();
    let duration_s = run.pushed as f64 / f64::from(sample_rate);
    let count = (duration_s * options.fps).floor() as usize + 1;
    run.sample_until(f64::INFINITY, count)?;

    // The report: every phoneme with its final weight, in the scheduler's order.
    let units = run.session.units();
    let labels: Vec<String> = queued
        .iter()
        // Each track row is queued at most once, so its label can move out.
        .map(|(_, i)| labels.get_mut(*i).map(std::mem::take).unwrap_or_default())
        .collect();
    let timeline = Timeline::build(&units, &options.model.coarticulation);
    Ok(BakeSummary {
        fps: options.fps,
        channels: rig.channels().to_vec(),
        frames: run.next,
        units,
        labels,
        timeline,
        unknown_symbols,
        duration_s,
    })
}

/// The session of a streaming bake, fed in steps of `step` samples (as a whole slice was fed
/// before streaming: the same pushes, so the same frames), with its sink.
struct Run<S> {
    session: Session,
    audio: crate::stream::AudioInput,
    sink: S,
    row: Vec<f32>,
    /// The next frame to sample.
    next: usize,
    fps: f64,
    sample_rate: u32,
    audio_lead: f64,
    /// Samples waiting for a whole step.
    pending: Vec<f32>,
    step: usize,
    /// Samples pushed into the session.
    pushed: u64,
}

impl<S> Run<S> {
    fn feed<E>(&mut self, mut block: &[f32]) -> Result<(), E>
    where
        S: FnMut(BakedFrame<'_>) -> Result<(), E>,
    {
        while !block.is_empty() {
            if self.pending.is_empty() && block.len() >= self.step {
                let (head, rest) = block.split_at(self.step);
                self.push(head)?;
                block = rest;
            } else {
                let take = (self.step - self.pending.len()).min(block.len());
                let (head, rest) = block.split_at(take);
                self.pending.extend_from_slice(head);
                block = rest;
                if self.pending.len() == self.step {
                    let pending = std::mem::take(&mut self.pending);
                    let result = self.push(&pending);
                    self.pending = pending;
                    self.pending.clear();
                    result?;
                }
            }
        }
        Ok(())
    }

    /// One step of audio into the session, then every frame that is final.
    fn push<E>(&mut self, chunk: &[f32]) -> Result<(), E>
    where
        S: FnMut(BakedFrame<'_>) -> Result<(), E>,
    {
        for block in chunk.chunks(BAKE_PUSH_BLOCK) {
            self.audio.push_audio(block);
        }
        self.pushed += chunk.len() as u64;
        self.session.update();
        // Frames past the audio pushed so far wait for the end (their count is not known).
        let until = (self.session.analysed_s() - self.audio_lead)
            .min(self.pushed as f64 / f64::from(self.sample_rate));
        self.sample_until(until, usize::MAX)
    }

    /// Samples every frame at or before `until_s`, below frame `count`.
    fn sample_until<E>(&mut self, until_s: f64, count: usize) -> Result<(), E>
    where
        S: FnMut(BakedFrame<'_>) -> Result<(), E>,
    {
        while self.next < count && (self.next as f64 / self.fps) <= until_s {
            let time_s = self.next as f64 / self.fps;
            // The time is finite and the row fits the rig: sampling cannot fail.
            let _ = self.session.sample(time_s, &mut self.row);
            (self.sink)(BakedFrame {
                index: self.next,
                time_s,
                weights: &self.row,
                sources: self.session.last_sources(),
            })?;
            self.next += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::Phone;

    /// The streaming whole-clip statistics equal the reference built from every frame and a
    /// history of the whole clip, on intervals of every shape: shorter than a hop, reversed,
    /// past the end, before the start, overlapping.
    #[test]
    fn streaming_clip_stats_equal_the_whole_history() {
        let rate = 16_000u32;
        let samples: Vec<f32> = (0..rate as usize * 3)
            .map(|i| {
                let t = i as f32 / rate as f32;
                let level = if (t * 2.0).fract() < 0.6 { 0.3 } else { 0.001 };
                level * (2.0 * std::f32::consts::PI * (120.0 + 40.0 * t) * t).sin()
            })
            .collect();
        let config = AnalyzerConfig {
            sample_rate: rate,
            ..AnalyzerConfig::default()
        };
        let a = Articulation::Phone(Phone::SILENCE);
        let mut items = vec![(a, 0.0, 0.5)];
        let v = articulations(
            &PhonemeTrack::from_items(vec![crate::formats::TimedLabel {
                start_s: 0.0,
                end_s: 1.0,
                label: crate::formats::Label::from_symbol("AA1", None),
            }]),
            None,
            UnknownPolicy::Error,
        )
        .expect("AA")
        .items[0]
            .0;
        for (s, e) in [
            (0.0, 0.2),
            (0.101, 0.104),
            (0.5, 0.3),
            (1.0, 2.5),
            (2.9, 4.0),
            (5.0, 6.0),
            (-1.0, 0.05),
            (0.2, 2.2),
            (0.005, 0.005),
            (f64::NAN, 1.0),
        ] {
            items.push((v, s, e));
        }
        let frames = analyze_all(&samples, config).expect("frames");
        let mut history = FrameHistory::new(config.hop_s, frames.len() + 1);
        for f in &frames {
            history.push(f);
        }
        let reference = clip_stats(&frames, &items, &history);
        for block in [samples.len(), 1000, 333] {
            let mut pass = ClipStats::new(config, &items).expect("config");
            for b in samples.chunks(block) {
                pass.push(b);
            }
            assert_eq!(pass.finish(&items), reference, "blocks of {block}");
        }
    }

    /// A streaming bake hands frames out while the clip is still being fed (so its memory does
    /// not hold the clip's frames), in any block size, and gives exactly `bake`'s frames, with
    /// running and with whole-clip statistics (whose pre-pass plays the clip twice).
    #[test]
    fn streaming_bake_emits_frames_early_and_equals_bake() {
        let rate = 16_000u32;
        let seconds = 8usize;
        let samples: Vec<f32> = (0..rate as usize * seconds)
            .map(|i| {
                let t = i as f32 / rate as f32;
                0.3 * (2.0 * std::f32::consts::PI * 140.0 * t).sin() * (t * 3.0).sin().abs()
            })
            .collect();
        let items: Vec<crate::formats::TimedLabel> = (0..seconds * 4)
            .map(|k| crate::formats::TimedLabel {
                start_s: k as f64 * 0.25,
                end_s: k as f64 * 0.25 + 0.2,
                label: crate::formats::Label::from_symbol(["M", "AA1", "S", "IY1"][k % 4], None),
            })
            .collect();
        let track = PhonemeTrack::from_items(items);
        let rig = Rig::preset("arkit").expect("arkit");
        for stats in [StatsSource::Running, StatsSource::Clip] {
            let options = BakeOptions {
                stats,
                ..BakeOptions::default()
            };
            let whole = bake(&samples, rate, &track, &rig, &options).expect("bake");
            for block in [1000usize, 16_000, 37_777] {
                let mut frames: Vec<Vec<f32>> = Vec::new();
                let mut fed = 0usize;
                let mut passes = 0;
                // Frames already out when the clip's second half starts, in the last pass.
                let mut out_at_half = 0usize;
                let frames_len = std::cell::Cell::new(0usize);
                let summary = bake_streaming(
                    rate,
                    |feed: &mut dyn FnMut(&[f32]) -> Result<(), BakeError>| {
                        passes += 1;
                        fed = 0;
                        for b in samples.chunks(block) {
                            if fed >= samples.len() / 2 && out_at_half == 0 {
                                out_at_half = frames_len.get();
                            }
                            feed(b)?;
                            fed += b.len();
                        }
                        Ok(())
                    },
                    &track,
                    &rig,
                    &options,
                    |f: BakedFrame<'_>| {
                        assert_eq!(f.index, frames.len());
                        frames.push(f.weights.to_vec());
                        frames_len.set(frames.len());
                        Ok(())
                    },
                )
                .expect("streaming bake");
                let want_passes = if stats == StatsSource::Clip { 2 } else { 1 };
                assert_eq!(passes, want_passes, "{stats:?}");
                assert!(
                    out_at_half > 60 * seconds / 4,
                    "{stats:?}, blocks of {block}: frames stream out before the clip ends ({out_at_half})"
                );
                assert_eq!(summary.frames, whole.frames.len());
                assert_eq!(frames, whole.frames, "{stats:?}, blocks of {block}");
            }
        }
    }
}
