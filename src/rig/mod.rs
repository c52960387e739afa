//! Retargeting: the model's source vector → a character rig's blendshape channels.
//!
//! The model produces [`SOURCE_COUNT`] values in [0, 1]: the 18 visemes in [`Viseme::ALL`]
//! order, then two JALI-style controls, [`Source::Jaw`] (extra jaw opening) and
//! [`Source::Lip`] (extra lip articulation). A [`Rig`] is a fixed list of channel names and a
//! flat table of `(source, channel, weight)` entries; [`Rig::apply`] sums
//! `source × weight` into each channel and clamps the result to [0, 1].
//!
//! Presets ([`Rig::preset`], names in [`Rig::preset_names`]):
//!
//! | name | channels |
//! |---|---|
//! | `paper` | 20: the 18 visemes by [`Viseme::name`] (`Rest` included), then `jaw`, `lip`; identity |
//! | `arkit` | the 52 Apple ARKit blendshapes, in Unreal's `EARFaceBlendShape` order |
//! | `oculus` | the 15 Oculus/OpenXR visemes `sil PP FF TH DD kk CH SS nn RR aa E ih oh ou` |
//! | `rpm` | the same 15 with Ready Player Me names (`viseme_sil` … `viseme_I`, `viseme_O`, `viseme_U`) |
//! | `vrm` | the 5 VRM vowels `aa ih ou ee oh` |
//! | `rhubarb` | Rhubarb Lip Sync mouths `A B C D E F G H X` |
//! | `preston-blair` | `AI E O U MBP FV L WQ etc rest` |
//!
//! Custom rigs load from JSON ([`Rig::from_json`]) or are built in code
//! ([`Rig::from_table`]). Weights are 0–1 (Unity's 0–100 is the binding's business).
//!
//! Thread safety: [`Rig`] is immutable plain data, `Send + Sync`; share it by reference or
//! `Arc`. [`Rig::apply`] takes `&self`, never allocates, locks or panics, and may run on any
//! thread, the audio thread included. Construction and JSON loading allocate.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::Path;

use crate::viseme::Viseme;

mod json;
mod presets;

/// Number of model outputs a rig maps from: the visemes, then jaw and lip.
pub const SOURCE_COUNT: usize = Viseme::COUNT + 2;

/// One model output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Source {
    /// A viseme's weight.
    Viseme(Viseme),
    /// JALI-style jaw control: extra jaw opening, 0–1, on top of the visemes' own.
    Jaw,
    /// JALI-style lip control: extra lip articulation, 0–1.
    Lip,
}

impl Source {
    /// Every source, in source-vector order.
    pub const ALL: [Source; SOURCE_COUNT] = {
        let mut all = [Source::Jaw; SOURCE_COUNT];
        let mut i = 0;
        while i < Viseme::COUNT {
            all[i] = Source::Viseme(Viseme::ALL[i]);
            i += 1;
        }
        all[Viseme::COUNT] = Source::Jaw;
        all[Viseme::COUNT + 1] = Source::Lip;
        all
    };

    /// Position in the source vector: a viseme's [`Viseme::index`], then `Jaw`, `Lip`.
    pub const fn index(self) -> usize {
        match self {
            Source::Viseme(v) => v.index(),
            Source::Jaw => Viseme::COUNT,
            Source::Lip => Viseme::COUNT + 1,
        }
    }

    /// The source at `index`, `None` past the end.
    pub fn from_index(index: usize) -> Option<Source> {
        Self::ALL.get(index).copied()
    }

    /// The spelling [`Source::from_name`] accepts: [`Viseme::name`], `jaw`, `lip`.
    pub const fn name(self) -> &'static str {
        match self {
            Source::Viseme(v) => v.name(),
            Source::Jaw => "jaw",
            Source::Lip => "lip",
        }
    }

    /// Parses a source name case-insensitively: a viseme (`"AAA"`, `"Schwa"`), `"jaw"`, `"lip"`.
    pub fn from_name(name: &str) -> Option<Source> {
        let n = name.trim();
        if n.eq_ignore_ascii_case("jaw") {
            Some(Source::Jaw)
        } else if n.eq_ignore_ascii_case("lip") {
            Some(Source::Lip)
        } else {
            Viseme::from_name(n).map(Source::Viseme)
        }
    }
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The largest rig table [`Rig::from_preset_or_file`] reads: 16 MiB (a full ARKit table is
/// about 10 KB).
pub const MAX_RIG_FILE_BYTES: u64 = 16 << 20;

/// A rig that could not be built: which step failed, where, and what was wrong.
///
/// [`RigError::at`] and [`RigError::message`] give the location and reason of any variant.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RigError {
    /// `name` is not a preset ([`Rig::preset`]).
    UnknownPreset {
        /// The name given.
        name: String,
    },
    /// [`Rig::from_preset_or_file`]: `arg` names neither a preset nor an existing file.
    NotFound {
        /// The argument given.
        arg: String,
    },
    /// The rig file exists but could not be read.
    Read {
        /// The file.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// The rig text is not JSON.
    Json {
        /// `line L column C`, prefixed by the file when read from one.
        at: String,
        /// serde_json's message.
        message: String,
    },
    /// The JSON is well formed but a field is wrong.
    Invalid {
        /// The JSON path, such as `map.AAA[1][1]`, prefixed by the file when read from one;
        /// empty for the document itself.
        at: String,
        /// What is wrong.
        message: String,
    },
}

impl RigError {
    pub(crate) fn new(at: impl Into<String>, message: impl Into<String>) -> Self {
        RigError::Invalid {
            at: at.into(),
            message: message.into(),
        }
    }

    /// Where: a JSON path such as `map.AAA[1][1]`, a file path, or empty.
    pub fn at(&self) -> &str {
        match self {
            RigError::UnknownPreset { .. } => "",
            RigError::NotFound { arg } => arg,
            RigError::Read { path, .. } => path,
            RigError::Json { at, .. } | RigError::Invalid { at, .. } => at,
        }
    }

    /// What was wrong.
    pub fn message(&self) -> String {
        match self {
            RigError::UnknownPreset { name } => {
                format!(
                    "unknown rig preset {name:?}; presets: {}",
                    presets::NAMES.join(", ")
                )
            }
            RigError::NotFound { .. } => {
                format!("not a preset ({}) and no such file", presets::NAMES.join(", "))
            }
            RigError::Read { message, .. } => format!("cannot read: {message}"),
            RigError::Json { message, .. } => format!("invalid JSON: {message}"),
            RigError::Invalid { message, .. } => message.clone(),
        }
    }

    /// The same error located inside the file `path`.
    fn in_file(self, path: &str) -> Self {
        let prefix = |at: String| {
            if at.is_empty() {
                path.to_string()
            } else {
                format!("{path}: {at}")
            }
        };
        match self {
            RigError::Json { at, message } => RigError::Json {
                at: prefix(at),
                message,
            },
            RigError::Invalid { at, message } => RigError::Invalid {
                at: prefix(at),
                message,
            },
            other => other,
        }
    }
}

impl fmt::Display for RigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = self.at();
        if at.is_empty() {
            f.write_str(&self.message())
        } else {
            write!(f, "{at}: {}", self.message())
        }
    }
}

impl std::error::Error for RigError {}

/// One row of the retarget table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The model output read.
    pub source: Source,
    /// Index into [`Rig::channels`].
    pub channel: usize,
    /// Multiplier, in [0, 1].
    pub weight: f32,
}

/// A retarget table: channel names plus `(source, channel, weight)` entries.
///
/// `Send + Sync`; [`Rig::apply`] is allocation-free (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    name: String,
    channels: Vec<String>,
    /// Sorted by (source, channel); one entry per pair.
    table: Vec<Entry>,
    /// `table` with each source as its index, what [`Rig::apply`] runs (no `match` per entry).
    mix: Vec<Mix>,
    /// One past each source's last entry in `mix` (sorted by source, so source `s` reads
    /// `mix[source_ends[s - 1]..source_ends[s]]`).
    source_ends: [usize; SOURCE_COUNT],
}

/// An [`Entry`] as [`Rig::apply`] reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Mix {
    source: usize,
    channel: usize,
    weight: f32,
}

impl Rig {
    /// The preset names [`Rig::preset`] accepts.
    pub fn preset_names() -> &'static [&'static str] {
        presets::NAMES
    }

    /// A built-in rig (see the module docs), by case-insensitive name.
    ///
    /// # Errors
    ///
    /// An unknown name; the message lists the presets.
    pub fn preset(name: &str) -> Result<Rig, RigError> {
        presets::build(name.trim())
    }

    /// A rig from channel names and `(source, channel name, weight)` triples.
    ///
    /// # Errors
    ///
    /// No channels, an empty or duplicate channel name, an entry naming a channel not in
    /// `channels`, a weight not finite or outside [0, 1], or a duplicate (source, channel) pair.
    pub fn from_table<S: AsRef<str>>(
        name: &str,
        channels: &[S],
        entries: &[(Source, &str, f32)],
    ) -> Result<Rig, RigError> {
        let channels: Vec<String> = channels.iter().map(|c| c.as_ref().to_string()).collect();
        let mut b = Builder::new(name, channels)?;
        for (i, &(source, ch, w)) in entries.iter().enumerate() {
            b.add(&format!("entries[{i}]"), source, ch, w)?;
        }
        b.finish()
    }

    /// The preset `arg` names, else the JSON file at path `arg` (see [`Rig::from_json`]).
    /// For a CLI's `--rig paper|arkit|oculus|vrm|rhubarb|path.json`.
    ///
    /// # Errors
    ///
    /// Neither a preset nor a readable file (a regular file of at most
    /// [`MAX_RIG_FILE_BYTES`]), or the file's JSON is invalid.
    pub fn from_preset_or_file(arg: &str) -> Result<Rig, RigError> {
        if let Ok(rig) = Rig::preset(arg) {
            return Ok(rig);
        }
        let path = Path::new(arg);
        if !path.exists() {
            return Err(RigError::NotFound { arg: arg.to_string() });
        }
        // A regular file of bounded size: `/dev/zero` or a FIFO must not read forever.
        let read_error = |message: String| RigError::Read {
            path: arg.to_string(),
            message,
        };
        let bytes = crate::formats::read_regular_file(path, MAX_RIG_FILE_BYTES)
            .map_err(|e| read_error(e.message().into_owned()))?;
        let text = String::from_utf8(bytes).map_err(|_| read_error("not UTF-8 text".into()))?;
        Rig::from_json(&text).map_err(|e| e.in_file(arg))
    }

    /// The rig's name (the preset name, or the JSON `name`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of output channels.
    pub fn channel_count(&self) -> usize {
        self.channels.len()
    }

    /// Channel `i`'s name.
    pub fn channel_name(&self, i: usize) -> Option<&str> {
        self.channels.get(i).map(String::as_str)
    }

    /// The index of the channel called `name` (exact match).
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// All channel names, in output order.
    pub fn channels(&self) -> &[String] {
        &self.channels
    }

    /// The retarget table, sorted by (source, channel).
    pub fn entries(&self) -> &[Entry] {
        &self.table
    }

    /// Writes the first `min(out.len(), channel_count())` channel weights into `out` and
    /// returns how many it wrote; the rest of `out` is left alone.
    ///
    /// Each channel is `Σ clamp(source) × weight` over the table, clamped to [0, 1]. Sources
    /// are clamped to [0, 1] first, and NaN counts as 0, so the output is always in [0, 1].
    ///
    /// Real-time safe: no allocation, no locks, no panics; any thread.
    pub fn apply(&self, sources: &[f32; SOURCE_COUNT], out: &mut [f32]) -> usize {
        let n = out.len().min(self.channels.len());
        let out = &mut out[..n];
        out.fill(0.0);
        // The table is sorted by source: each source is clamped once, for its run of entries.
        // A source at 0 adds nothing (each sum starts at +0 and only grows, so adding ±0
        // leaves its bits alone): its entries are skipped. Most visemes are at 0 in most
        // frames. The entries that remain add in the table's order, as before.
        let mut start = 0;
        for (&s, &end) in sources.iter().zip(&self.source_ends) {
            let s = clamp01(s);
            if s != 0.0 {
                for m in self.mix.get(start..end).unwrap_or_default() {
                    if let Some(o) = out.get_mut(m.channel) {
                        *o += s * m.weight;
                    }
                }
            }
            start = end;
        }
        for o in out.iter_mut() {
            *o = clamp01(*o);
        }
        n
    }

    /// [`Rig::apply`] into a new vector of `channel_count()` weights. Allocates.
    pub fn apply_to_vec(&self, sources: &[f32; SOURCE_COUNT]) -> Vec<f32> {
        let mut out = vec![0.0; self.channels.len()];
        self.apply(sources, &mut out);
        out
    }
}

fn clamp01(x: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0)
    }
}

/// Collects and validates entries.
pub(crate) struct Builder {
    name: String,
    channels: Vec<String>,
    /// Channel name → index, so large JSON tables build in linear time.
    index: HashMap<String, usize>,
    /// (source index, channel index) pairs already mapped.
    pairs: HashSet<(usize, usize)>,
    table: Vec<Entry>,
}

impl Builder {
    pub(crate) fn new(name: &str, channels: Vec<String>) -> Result<Builder, RigError> {
        let mut index = HashMap::with_capacity(channels.len());
        for (i, c) in channels.iter().enumerate() {
            if c.trim().is_empty() {
                return Err(RigError::new(format!("channels[{i}]"), "empty channel name"));
            }
            if let Some(j) = index.insert(c.clone(), i) {
                return Err(RigError::new(
                    format!("channels[{i}]"),
                    format!("duplicate channel {c:?} (also channels[{j}])"),
                ));
            }
        }
        Ok(Builder {
            name: name.to_string(),
            channels,
            index,
            pairs: HashSet::new(),
            table: Vec::new(),
        })
    }

    pub(crate) fn add(
        &mut self,
        at: &str,
        source: Source,
        channel: &str,
        weight: f32,
    ) -> Result<(), RigError> {
        check_weight(at, f64::from(weight))?;
        let Some(&ci) = self.index.get(channel) else {
            return Err(RigError::new(
                at,
                format!("channel {channel:?} is not in the channel list"),
            ));
        };
        if !self.pairs.insert((source.index(), ci)) {
            return Err(RigError::new(
                at,
                format!("duplicate pair: {source} → {channel:?} is already mapped"),
            ));
        }
        self.table.push(Entry {
            source,
            channel: ci,
            weight,
        });
        Ok(())
    }

    pub(crate) fn has_channel(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// Appends a channel unless it is already there.
    pub(crate) fn push_channel(&mut self, name: &str) {
        if !self.index.contains_key(name) {
            self.index.insert(name.to_string(), self.channels.len());
            self.channels.push(name.to_string());
        }
    }

    pub(crate) fn finish(mut self) -> Result<Rig, RigError> {
        if self.channels.is_empty() {
            return Err(RigError::new("channels", "the rig has no channels"));
        }
        self.table.sort_by_key(|e| (e.source.index(), e.channel));
        let mix = self
            .table
            .iter()
            .map(|e| Mix {
                source: e.source.index(),
                channel: e.channel,
                weight: e.weight,
            })
            .collect();
        let source_ends = std::array::from_fn(|s| self.table.partition_point(|e| e.source.index() <= s));
        Ok(Rig {
            name: self.name,
            channels: self.channels,
            table: self.table,
            mix,
            source_ends,
        })
    }
}

pub(crate) fn check_weight(at: &str, w: f64) -> Result<(), RigError> {
    if !w.is_finite() {
        return Err(RigError::new(at, "weight is not finite"));
    }
    if !(0.0..=1.0).contains(&w) {
        return Err(RigError::new(at, format!("weight {w} is outside [0, 1]")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn apply_equals_the_table_summed_in_order_bit_for_bit() {
        // The table's own definition: every entry added in table order, then clamped.
        let reference = |rig: &Rig, sources: &[f32; SOURCE_COUNT]| {
            let mut out = vec![0.0f32; rig.channel_count()];
            for e in rig.entries() {
                out[e.channel] += clamp01(sources[e.source.index()]) * e.weight;
            }
            out.iter().map(|&o| clamp01(o).to_bits()).collect::<Vec<_>>()
        };
        let mut state = 0x2545_f491_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state % 1400) as f32 / 1000.0 - 0.2
        };
        for name in Rig::preset_names() {
            let rig = Rig::preset(name).expect("preset");
            for round in 0..50 {
                let mut sources = [0.0f32; SOURCE_COUNT];
                sources.iter_mut().for_each(|s| *s = next());
                if round == 0 {
                    sources[3] = f32::NAN;
                }
                let mut out = vec![0.0f32; rig.channel_count()];
                rig.apply(&sources, &mut out);
                let got: Vec<u32> = out.iter().map(|o| o.to_bits()).collect();
                assert_eq!(got, reference(&rig, &sources), "{name}, round {round}");
            }
        }
    }

    #[test]
    fn sources_round_trip() {
        for (i, s) in Source::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(Source::from_name(s.name()), Some(*s));
            assert_eq!(Source::from_index(i), Some(*s));
        }
        assert_eq!(Source::from_name("JAW"), Some(Source::Jaw));
        assert_eq!(Source::from_name("nope"), None);
        assert_eq!(Source::from_index(SOURCE_COUNT), None);
    }

    #[test]
    fn apply_clamps_and_respects_out_len() {
        let rig = Rig::from_table(
            "t",
            &["a", "b"],
            &[
                (Source::Jaw, "a", 1.0),
                (Source::Lip, "a", 1.0),
                (Source::Lip, "b", 0.5),
            ],
        )
        .unwrap();
        let mut src = [0.0; SOURCE_COUNT];
        src[Source::Jaw.index()] = 0.8;
        src[Source::Lip.index()] = f32::NAN;
        let mut out = [9.0; 3];
        assert_eq!(rig.apply(&src, &mut out), 2);
        assert_eq!(out, [0.8, 0.0, 9.0]);
        src[Source::Lip.index()] = 7.0;
        assert_eq!(rig.apply(&src, &mut out[..1]), 1);
        assert_eq!(out[0], 1.0);
    }

    #[test]
    fn send_sync() {
        fn check<T: Send + Sync>() {}
        check::<Rig>();
        check::<RigError>();
    }
}
