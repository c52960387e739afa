//! Forced alignment (feature `pocketsphinx`): audio plus the text it speaks → the phonemes
//! with their times, offline, for a loading or tool thread (never the audio thread: it
//! allocates and decodes a whole clip; about 1/25 of real time on one core here, docs/alignment.md "Cost").
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use lipsync::align::{Aligner, AlignerConfig};
//! let audio = lipsync::formats::read_wav("line.wav")?;
//! let mut aligner = Aligner::new(&AlignerConfig::default())?;
//! let alignment = aligner.align(&audio.to_mono(), audio.sample_rate, "Halt! 5 silver, don't you know?")?;
//! for w in alignment.words.iter().filter(|w| w.source != lipsync::g2p::Source::Dictionary) {
//!     eprintln!("not in the dictionary: {} (pronounced by rule)", w.word);
//! }
//! let track = alignment.to_track(); // ready for lipsync::bake::bake or a session
//! # Ok(()) }
//! ```
//!
//! **How.** The text is normalised and pronounced by [`crate::g2p`] (the model's CMU
//! dictionary, stems, then letter-to-sound rules; every word gets a pronunciation). The
//! PocketSphinx decoder (Debian's 5prealpha, whose public API has no forced-alignment call)
//! runs a finite-state grammar search over exactly that phone sequence: a dictionary word per
//! phone (`ph_aa` … `ph_zh`), each text word a JSGF alternative of its pronunciations, an
//! optional silence (`ph_sil`) between words and at both ends, and no filler insertion. The
//! search's best path is the alignment; its segments give each phone's frames (a clip whose
//! search loses every path to pruning is searched again with wider beams, and one whose search
//! put a pause over audio at speech level is searched again with no pause inside that loud
//! stretch, [`AlignerConfig::recheck_loud_pauses`]). The stops and
//! bilabials are then refined ([`AlignerConfig::refine_closures`]): a stop followed by a pause
//! ends with its release when that lies inside the pause, a short pause next to a p, b or m
//! becomes its closure, a stop still silent at its aligned end is held to the release burst,
//! and one shorter than 60 ms is held on up to 60 ms, so the bake's closure covers the
//! recording's.
//!
//! **Model.** The recogniser's ([`crate::recognise::DEBIAN_MODEL_DIR`]): the acoustic model
//! `en-us/` and the dictionary `cmudict-en-us.dict`, both BSD-2-Clause (Debian
//! `pocketsphinx-en-us`).

use std::fmt;
use std::path::PathBuf;

use crate::ffi::pocketsphinx::{Decoder, DecoderError, Segment};
use crate::formats::{Label, PhonemeTrack, TimedLabel};
use crate::g2p::{with_stress, G2pError, Pronouncer, Source, WordPronunciation, PHONES};
use crate::recognise::DEBIAN_MODEL_DIR;

pub mod live;
mod refine;

/// Settings of an [`Aligner`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct AlignerConfig {
    /// The model directory (holding `en-us/` and `cmudict-en-us.dict`).
    pub model_dir: PathBuf,
    /// The pronouncing dictionary; `None` for `model_dir/cmudict-en-us.dict`.
    pub dictionary: Option<PathBuf>,
    /// Feature frames per second (PocketSphinx's `-frate`): the time resolution of the
    /// boundaries.
    pub frame_rate: u32,
    /// Refine the stops and bilabials after the search (on by default; `false` gives the
    /// search's own boundaries): a stop followed by a pause ends with its release when that
    /// lies inside the pause, a pause next to a p, b or m becomes its closure, a p or b whose audio is
    /// still silent at its aligned end is held to the release, and each p, b and m shorter
    /// than 60 ms is held on to 60 ms, so that the bake's closure covers the recording's.
    /// Measured in docs/alignment.md.
    pub refine_closures: bool,
    /// Search again when the search put a pause over audio at speech level (its median 10 ms
    /// frame within 6 dB of the aligned phones'): with no pause allowed between the words
    /// inside the loud stretch around it (out to the nearest quiet run of 150 ms). On by
    /// default; it costs that clip a second search. Measured in docs/alignment.md
    /// ("A pause over speech is not a pause").
    pub recheck_loud_pauses: bool,
}

impl Default for AlignerConfig {
    fn default() -> Self {
        Self {
            model_dir: PathBuf::from(DEBIAN_MODEL_DIR),
            dictionary: None,
            frame_rate: 100,
            refine_closures: true,
            recheck_loud_pauses: true,
        }
    }
}

/// Why an alignment failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum AlignError {
    /// The pronouncing dictionary could not be loaded.
    Dictionary(G2pError),
    /// PocketSphinx refused its arguments or model, or a call failed.
    Decoder(DecoderError),
    /// The text has no word to say (empty, or punctuation only).
    NoWords,
    /// The audio is empty, shorter than the phones need, or at an unusable rate.
    Audio {
        /// Seconds of audio given.
        seconds: f64,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// The search found no path through the text (audio and text do not match, or the audio
    /// is too short for it).
    NoPath {
        /// Phones in the text.
        phones: usize,
        /// Seconds of audio.
        seconds: f64,
    },
    /// A setting is out of range (named).
    Config(&'static str),
}

impl fmt::Display for AlignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AlignError::Dictionary(e) => write!(f, "{e}"),
            AlignError::Decoder(e) => write!(f, "{e}"),
            AlignError::NoWords => write!(f, "the text has no words to align"),
            AlignError::Audio { seconds, problem } => {
                write!(f, "cannot align {seconds:.3} s of audio: {problem}")
            }
            AlignError::NoPath { phones, seconds } => write!(
                f,
                "no alignment of {phones} phones to {seconds:.3} s of audio (does the text match the audio?)"
            ),
            AlignError::Config(k) => write!(f, "aligner setting `{k}` is out of range"),
        }
    }
}

impl std::error::Error for AlignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            AlignError::Dictionary(e) => Some(e),
            AlignError::Decoder(e) => Some(e),
            _ => None,
        }
    }
}

/// One aligned phone.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedPhone {
    /// ARPAbet with estimated stress on vowels (`AO1`, `AH0`; see
    /// [`Pronouncer::pronounce_token`]).
    pub symbol: String,
    /// Start, seconds from the start of the audio.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
    /// Index of its word in [`Alignment::words`].
    pub word: usize,
}

/// One aligned word.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignedWord {
    /// The word as normalised (`five` for `5`).
    pub word: String,
    /// Start of its first phone, seconds.
    pub start_s: f64,
    /// End of its last phone, seconds.
    pub end_s: f64,
    /// Where its pronunciation came from: anything but [`Source::Dictionary`] is a word the
    /// dictionary lacks.
    pub source: Source,
}

/// The result of [`Aligner::align`]: phones and words in time order, pauses between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// The phones.
    pub phones: Vec<AlignedPhone>,
    /// The words.
    pub words: Vec<AlignedWord>,
    /// Seconds of audio aligned.
    pub duration_s: f64,
}

impl Alignment {
    /// Words whose pronunciation is not from the dictionary (stems and rules).
    pub fn unknown_words(&self) -> impl Iterator<Item = &AlignedWord> {
        self.words.iter().filter(|w| w.source != Source::Dictionary)
    }

    /// The phones as a track with the pauses between them as silence, tiling 0 to
    /// [`Alignment::duration_s`] (what [`crate::bake::bake`] and the phoneme readers give).
    pub fn to_track(&self) -> PhonemeTrack {
        let mut items = Vec::with_capacity(self.phones.len() * 2 + 1);
        let mut t = 0.0;
        for p in &self.phones {
            if p.start_s > t + 1e-9 {
                items.push(TimedLabel {
                    start_s: t,
                    end_s: p.start_s,
                    label: Label::Silence,
                });
            }
            items.push(TimedLabel {
                start_s: p.start_s,
                end_s: p.end_s,
                label: Label::Phoneme {
                    symbol: p.symbol.clone(),
                    stress: None,
                },
            });
            t = p.end_s;
        }
        if self.duration_s > t + 1e-9 {
            items.push(TimedLabel {
                start_s: t,
                end_s: self.duration_s,
                label: Label::Silence,
            });
        }
        PhonemeTrack::from_items(items)
    }
}

/// A forced aligner: the pronouncer and a PocketSphinx decoder (made for the audio's sample
/// rate on first use, and again when the rate changes). `Send`, not `Sync`: one alignment at a
/// time; use one aligner per thread to align in parallel.
pub struct Aligner {
    pronouncer: Pronouncer,
    config: AlignerConfig,
    decoder: Option<(u32, Decoder)>,
}

/// The search's pruning beams (PocketSphinx's `-beam`/`-pbeam`, `-wbeam`).
#[derive(Clone, Copy)]
struct Beams {
    hmm: f64,
    word: f64,
}

impl Beams {
    /// The first search's: 85 of the 92 evaluation clips (69 espeak-ng, 23 human) find a path
    /// with them at 100 frames/s, and the rest are searched again at [`Beams::WIDE`]. Beams
    /// wide enough for every clip at once (1e-150) cost each search about a fifth more, which
    /// over the set outweighs the second searches (docs/alignment.md, "Cost").
    const FIRST: Beams = Beams {
        hmm: 1e-80,
        word: 1e-60,
    };
    /// The search again, for a clip whose first search lost every path.
    const WIDE: Beams = Beams {
        hmm: 1e-200,
        word: 1e-200,
    };
}

impl fmt::Debug for Aligner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Aligner")
            .field("config", &self.config)
            .field("pronouncer", &self.pronouncer)
            .finish_non_exhaustive()
    }
}

pub(crate) const SIL_WORD: &str = "ph_sil";

pub(crate) fn phone_word(phone: &str) -> String {
    format!("ph_{}", phone.to_ascii_lowercase())
}

impl Aligner {
    /// Loads the dictionary (about 0.1 s) and checks the model directory; the decoder itself
    /// loads on the first [`Aligner::align`] (about 10–20 ms, more when the model's files are
    /// not yet in the OS's cache).
    ///
    /// # Errors
    /// [`AlignError::Dictionary`] when the dictionary cannot be read,
    /// [`AlignError::Config`] for a frame rate outside 50–400.
    pub fn new(config: &AlignerConfig) -> Result<Aligner, AlignError> {
        if !(50..=400).contains(&config.frame_rate) {
            return Err(AlignError::Config("frame_rate"));
        }
        let dict = config
            .dictionary
            .clone()
            .unwrap_or_else(|| config.model_dir.join("cmudict-en-us.dict"));
        let pronouncer = Pronouncer::from_cmudict_file(dict).map_err(AlignError::Dictionary)?;
        Ok(Aligner::with_pronouncer(config, pronouncer))
    }

    /// An aligner with a pronouncer of your own (another dictionary, or rules only).
    pub fn with_pronouncer(config: &AlignerConfig, pronouncer: Pronouncer) -> Aligner {
        Aligner {
            pronouncer,
            config: config.clone(),
            decoder: None,
        }
    }

    /// The pronouncer (for [`Pronouncer::pronounce_token`] and friends).
    pub fn pronouncer(&self) -> &Pronouncer {
        &self.pronouncer
    }

    /// Loads the decoder for audio at `rate` now (about 0.1 s) rather than in the first
    /// [`Aligner::align`] at that rate.
    ///
    /// # Errors
    /// [`AlignError::Decoder`] when the model cannot be loaded.
    pub fn prepare(&mut self, rate: u32) -> Result<(), AlignError> {
        self.decoder(rate).map(|_| ())
    }

    /// The decoder for `rate`, made (again) when the rate differs.
    fn decoder(&mut self, rate: u32) -> Result<&mut Decoder, AlignError> {
        let slot = &mut self.decoder;
        if slot.as_ref().is_none_or(|(r, _)| *r != rate) {
            *slot = None;
            let hmm = self.config.model_dir.join("en-us").to_string_lossy().into_owned();
            let nfft = (0.025625 * f64::from(rate)).ceil() as u32;
            let args: Vec<(&str, String)> = vec![
                ("-hmm", hmm),
                // The decoder's dictionary holds only the phone words added below, so it
                // starts empty (the library needs a file; its fillers come from the model).
                ("-dict", "/dev/null".into()),
                ("-samprate", rate.to_string()),
                ("-nfft", nfft.next_power_of_two().to_string()),
                ("-frate", self.config.frame_rate.to_string()),
                // Each clip is normalised by its own cepstral mean: the default live mean
                // carries over from the clip before and shifts the next alignment.
                ("-cmn", "batch".into()),
                // The front end's voice-activity detection drops frames it takes for silence
                // (its noise estimate carries over from clip to clip), which shifts every
                // later time: alignment needs every frame.
                ("-remove_silence", "no".into()),
                ("-fsgusefiller", "no".into()),
                ("-fsgusealtpron", "no".into()),
                ("-bestpath", "no".into()),
                ("-backtrace", "no".into()),
            ];
            let borrowed: Vec<(&str, &str)> = args.iter().map(|(k, v)| (*k, v.as_str())).collect();
            let mut d = Decoder::new(&borrowed).map_err(AlignError::Decoder)?;
            for p in PHONES {
                d.add_word(&phone_word(p), p).map_err(AlignError::Decoder)?;
            }
            d.add_word(SIL_WORD, "SIL").map_err(AlignError::Decoder)?;
            *slot = Some((rate, d));
        }
        match slot {
            Some((_, d)) => Ok(d),
            None => Err(AlignError::Config("decoder")),
        }
    }

    /// Aligns `text` to `samples` (mono, any rate from 8 kHz; 16 kHz is the model's own):
    /// the phones and words of the text with their times. Allocates and decodes the whole
    /// clip: a loading or tool thread, never the audio thread.
    ///
    /// # Errors
    /// [`AlignError::NoWords`] for a text without words, [`AlignError::Audio`] for empty or
    /// unusable audio, [`AlignError::NoPath`] when the text cannot be fitted to the audio,
    /// [`AlignError::Decoder`] when PocketSphinx fails.
    pub fn align(&mut self, samples: &[f32], rate: u32, text: &str) -> Result<Alignment, AlignError> {
        let words = self.pronouncer.pronounce_text(text);
        self.align_words(samples, rate, &words)
    }

    /// As [`Aligner::align`], with the words already pronounced (from
    /// [`Pronouncer::pronounce_text`], or your own pronunciations).
    ///
    /// # Errors
    /// As [`Aligner::align`].
    pub fn align_words(
        &mut self,
        samples: &[f32],
        rate: u32,
        words: &[WordPronunciation],
    ) -> Result<Alignment, AlignError> {
        let seconds = samples.len() as f64 / f64::from(rate.max(1));
        if words.is_empty() {
            return Err(AlignError::NoWords);
        }
        if !(8000..=192_000).contains(&rate) {
            return Err(AlignError::Audio {
                seconds,
                problem: "sample rate outside 8–192 kHz",
            });
        }
        let frate = f64::from(self.config.frame_rate);
        let n_phones: usize = words.iter().map(|w| w.alternatives[0].len()).sum();
        // Every phone model has 3 emitting states, so needs 3 frames.
        if seconds * frate < 3.0 * n_phones as f64 {
            return Err(AlignError::NoPath {
                phones: n_phones,
                seconds,
            });
        }
        let grammar = grammar(words);
        let pcm: Vec<i16> = samples
            .iter()
            .map(|&x| (if x.is_finite() { x } else { 0.0 }.clamp(-1.0, 1.0) * 32767.0) as i16)
            .collect();
        let d = self.decoder(rate)?;
        let (mut aligned, beams) = search(d, Beams::FIRST, &grammar, &pcm, frate, words, seconds)?;
        if self.config.recheck_loud_pauses {
            let stretches = refine::loud_pause_stretches(&aligned.phones, samples, rate);
            if !stretches.is_empty() {
                // A pause over speech is a misheard stretch: search again with no pause
                // between the words the search put inside it (the audio there is speech).
                let inside = refine::boundaries_inside(&aligned.phones, words.len(), &stretches);
                let g = grammar_pausing(words, |i| !inside.get(i).copied().unwrap_or(false));
                let d = self.decoder(rate)?;
                // Without a path (a text that needs a pause there), the first search stands.
                // It starts at the beams the first search needed.
                match search(d, beams, &g, &pcm, frate, words, seconds) {
                    Ok((again, _)) => aligned = again,
                    Err(AlignError::NoPath { .. }) => {}
                    Err(e) => return Err(e),
                }
            }
        }
        if self.config.refine_closures {
            let (level, quiet) = refine::quiet_levels(samples, rate);
            refine::release_into_pause(&mut aligned.phones, &level, quiet, seconds);
            refine::close_over_pauses(&mut aligned.phones, refine::MAX_CLOSURE_PAUSE_S);
            refine::hold_to_release(&mut aligned.phones, &level, quiet, refine::MAX_HOLD_S);
            refine::widen_closures(&mut aligned.phones, refine::MIN_CLOSURE_S, refine::LEAD, seconds);
            for (wi, w) in aligned.words.iter_mut().enumerate() {
                let mut span = aligned.phones.iter().filter(|p| p.word == wi);
                if let Some(first) = span.next() {
                    w.start_s = first.start_s;
                    w.end_s = span.next_back().map_or(first.end_s, |p| p.end_s);
                }
            }
        }
        Ok(aligned)
    }
}

/// The search of `grammar` over `pcm` with `d`: at `first`, and again at [`Beams::WIDE`] if
/// that lost every path; the alignment and the beams that found it. The 5prealpha search
/// returns nothing when every path that reaches the grammar's final state was pruned (7 of the
/// 69 espeak-ng evaluation clips at the first beams, mostly the fast ones, and `male_slow`); it
/// is the pruning, not the frame rate. The same decoder searches again: the model stays loaded.
fn search(
    d: &mut Decoder,
    first: Beams,
    grammar: &str,
    pcm: &[i16],
    frate: f64,
    words: &[WordPronunciation],
    seconds: f64,
) -> Result<(Alignment, Beams), AlignError> {
    match decode(d, first, grammar, pcm, frate, words, seconds) {
        Err(AlignError::NoPath { .. }) if first.hmm > Beams::WIDE.hmm => {
            decode(d, Beams::WIDE, grammar, pcm, frate, words, seconds).map(|a| (a, Beams::WIDE))
        }
        other => other.map(|a| (a, first)),
    }
}

/// One search of `grammar` over `pcm` with `d` and `beams`, read back into words.
fn decode(
    d: &mut Decoder,
    beams: Beams,
    grammar: &str,
    pcm: &[i16],
    frate: f64,
    words: &[WordPronunciation],
    seconds: f64,
) -> Result<Alignment, AlignError> {
    d.set_beams(beams.hmm, beams.hmm, beams.word)
        .map_err(AlignError::Decoder)?;
    d.set_jsgf_search("align", grammar).map_err(AlignError::Decoder)?;
    d.start_utt().map_err(AlignError::Decoder)?;
    if let Err(e) = d.process_full(pcm) {
        // The utterance is closed so that the next search can start one.
        let _ = d.end_utt();
        return Err(AlignError::Decoder(e));
    }
    d.end_utt().map_err(AlignError::Decoder)?;
    let mut segs = Vec::new();
    d.segments(&mut segs);
    assemble(words, &segs, frate, seconds)
}

/// The JSGF grammar of exactly `words` in order, optional silence between and around them.
pub(crate) fn grammar(words: &[WordPronunciation]) -> String {
    grammar_pausing(words, |_| true)
}

/// As [`grammar`], the optional silence after word `i` (but the last) only where
/// `pause_after(i)`.
fn grammar_pausing(words: &[WordPronunciation], pause_after: impl Fn(usize) -> bool) -> String {
    let mut g = String::from("#JSGF V1.0;\ngrammar align;\npublic <line> = [ ");
    g.push_str(SIL_WORD);
    g.push_str(" ]");
    for (i, w) in words.iter().enumerate() {
        g.push_str(" (");
        for (k, alt) in w.alternatives.iter().enumerate() {
            if k > 0 {
                g.push_str(" |");
            }
            for p in alt {
                g.push(' ');
                g.push_str(&phone_word(p));
            }
        }
        g.push_str(" )");
        if i + 1 == words.len() || pause_after(i) {
            g.push_str(" [ ");
            g.push_str(SIL_WORD);
            g.push_str(" ]");
        }
    }
    g.push_str(";\n");
    g
}

/// Reads the search's segments back into words: each word takes the alternative whose phones
/// come next (the longest that matches).
fn assemble(
    words: &[WordPronunciation],
    segs: &[Segment],
    frate: f64,
    seconds: f64,
) -> Result<Alignment, AlignError> {
    let n_phones: usize = words.iter().map(|w| w.alternatives[0].len()).sum();
    let no_path = || AlignError::NoPath {
        phones: n_phones,
        seconds,
    };
    let phones: Vec<(&str, f64, f64)> = segs
        .iter()
        .filter(|s| s.phone != SIL_WORD && s.phone.starts_with("ph_"))
        .map(|s| {
            (
                &s.phone[3..],
                f64::from(s.start) / frate,
                (f64::from(s.end + 1) / frate).min(seconds),
            )
        })
        .collect();
    let mut out = Alignment {
        phones: Vec::new(),
        words: Vec::new(),
        duration_s: seconds,
    };
    let mut i = 0;
    for (wi, w) in words.iter().enumerate() {
        let alt = w
            .alternatives
            .iter()
            .filter(|alt| {
                alt.len() <= phones.len() - i
                    && alt
                        .iter()
                        .zip(&phones[i..])
                        .all(|(a, b)| a.eq_ignore_ascii_case(b.0))
            })
            .max_by_key(|alt| alt.len())
            .ok_or_else(no_path)?;
        let stressed = with_stress(alt);
        let span = &phones[i..i + alt.len()];
        for (sym, &(_, a, b)) in stressed.into_iter().zip(span) {
            out.phones.push(AlignedPhone {
                symbol: sym,
                start_s: a,
                end_s: b,
                word: wi,
            });
        }
        out.words.push(AlignedWord {
            word: w.word.clone(),
            start_s: span[0].1,
            end_s: span[span.len() - 1].2,
            source: w.source,
        });
        i += alt.len();
    }
    if i != phones.len() {
        return Err(no_path());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::pocketsphinx::CEPSTRA;
    use crate::formats::read_wav;

    /// The model's `feat.params` says `-cmn batch` too, and a whole clip in one call
    /// (`process_full`) is normalised by its own mean: whatever mean the decoder held before
    /// (the model's start c0 41.0, or 90), the same alignment, and the mean it leaves is the
    /// clip's (in block calls the library would use the live mean instead).
    #[test]
    fn each_clip_is_normalised_by_its_own_mean() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
        let audio = read_wav(dir.join("male_normal.wav")).expect("clip");
        let words = std::fs::read_to_string(dir.join("male_normal.words.tsv")).expect("words");
        let text = words
            .lines()
            .filter_map(|l| l.split('\t').nth(2))
            .collect::<Vec<_>>()
            .join(" ");
        let samples = audio.to_mono();
        let mut aligner = Aligner::new(&AlignerConfig::default()).expect("Debian pocketsphinx-en-us");
        // A fresh decoder's first clip differs from later ones by a 10 ms boundary whatever
        // the mean (other front-end state carried over: the noise estimate), so one first.
        aligner
            .align(&samples, audio.sample_rate, &text)
            .expect("alignment");
        let mut runs = Vec::new();
        for c0 in [41.0, 90.0] {
            let mut start = [0.0; CEPSTRA];
            start[0] = c0;
            let d = aligner.decoder(audio.sample_rate).expect("decoder");
            assert!(d.set_cepstral_mean(&start, 500));
            let alignment = aligner
                .align(&samples, audio.sample_rate, &text)
                .expect("alignment");
            let d = aligner.decoder(audio.sample_rate).expect("decoder");
            let (mean, _) = d.cepstral_mean().expect("mean");
            runs.push((alignment, mean));
        }
        assert_eq!(runs[0].0, runs[1].0, "the alignment depends on the mean before");
        assert_eq!(runs[0].1, runs[1].1, "the mean left is not the clip's own");
        let c0 = runs[0].1[0];
        assert!((45.0..70.0).contains(&c0), "the clip's c0 {c0}");
    }
}
