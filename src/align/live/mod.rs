//! Live forced alignment (feature `pocketsphinx`): a line's text is given when the TTS starts
//! speaking it, and its phones are aligned as the audio arrives, so a TTS that gives audio but
//! no phoneme events still drives the full phoneme model of an ordinary phoneme-mode
//! [`Session`] (scheduler, coarticulation, pitch/energy weights), with a declared delay.
//!
//! ```text
//!  audio thread ──TextAudio::push_audio──┬─▶ session's SPSC ring ─▶ pitch/energy analysis ──┐
//!                                        └─▶ aligner's SPSC ring ─▶ aligner thread          │
//!  any thread ──TextSession::push_text──▶ channel ─▶ aligner thread                          │
//!  aligner thread: grammar search over the line, every chunk ─▶ PhonemeInput (push/clear_after)┤
//!  game thread ──TextSession::sample(t)─────────────────────────────────────────────────────┴▶ weights
//! ```
//!
//! | call | thread | real-time safe |
//! |---|---|---|
//! | [`TextAudio::push_audio`] | the one audio thread | yes: two wait-free ring copies and one atomic add; no allocation, lock, log or panic |
//! | [`TextSession::sample`], [`TextSession::update`] | the game thread | as [`Session::sample`] |
//! | [`TextSession::push_text`], [`TextSession::push_text_at`], [`TextSession::clear_after`], [`TextInput`]'s | any thread (`TextInput` is `Clone + Send + Sync`) | no: pronounce the text and allocate |
//! | [`TextSession::new`], [`TextSession::flush_audio`], [`TextSession::wait_decoded`], [`TextSession::finished_lines`] | a game or loading thread | no (allocate, spawn, wait) |
//!
//! **How.** Each line is pronounced by [`crate::g2p`] and becomes the same finite-state grammar
//! the offline [`super::Aligner`] searches (exactly the line's phones, optional silence
//! between words). The aligner thread runs it as one PocketSphinx utterance that starts at the
//! line's start on the audio clock, in chunks of [`LiveAlignerConfig::chunk_s`]. After each
//! chunk it reads the search's current best path (a prefix of the line) and, as
//! [`crate::recognise::MicSession`] does, pushes the phones that are new and cuts and
//! re-pushes from the first one that changed (the growing last phone always does) with
//! [`crate::stream::PhonemeInput::clear_after`]. A line ends when its last word is followed by
//! [`LiveAlignerConfig::end_pause_s`] of silence, when the next line starts, at
//! [`TextSession::flush_audio`], or after [`LiveAlignerConfig::max_line_s`]; its final search
//! pass replaces the partial phones, and [`TextSession::finished_lines`] reports it.
//!
//! **Settings that mattered** (measured on the committed espeak-ng clips, docs/alignment.md, "Live"):
//! 200 frames/s (at 100 the best partial path of fast speech, whose phones are shorter than the
//! model's three 10 ms states, stalls for up to 2 s before it is revised; at 200 a phone's
//! times stop moving a median 70 ms after it ends), feature downsampling `-ds 2` (the acoustic
//! scores of every other frame: half the cost, the same stability), a causal cepstral mean
//! started from synthetic speech and moved after every step, so the voice's own mean is learnt
//! within the first line ([`LiveAlignerConfig::cepstral_mean`]; carried from line to line),
//! and `-remove_silence no` (every frame keeps its time).
//!
//! **Delay.** A phone is known one chunk after its audio and stops changing a little later,
//! so the output is sampled [`LiveAlignerConfig::output_delay_s`] behind the newest audio
//! ([`TextSession::latency`]'s `output_delay_s`).

use std::collections::VecDeque;
use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender};

use super::{grammar, phone_word, Alignment, SIL_WORD};
use crate::ffi::pocketsphinx::{Decoder, DecoderError};
use crate::g2p::{G2pError, Pronouncer, WordPronunciation, PHONES};
use crate::phoneme::{Alphabet, UnknownPolicy};
use crate::recognise::{
    start_cepstral_mean, CepstralMean, InputLevel, Leveller, DEBIAN_MODEL_DIR, TTS_CEPSTRAL_MEAN,
};
use crate::stream::decoded::{
    DecodedAudio, DecodedError, DecodedSession, DecodedSettings, DecoderStatus, DecoderThread, DECODER_RATE,
};
use crate::stream::{AudioClock, Latency, Mode, SampleError, Session, SessionConfig, SessionError};

mod path;
mod worker;

/// Settings of the live aligner; the rest of the session is an ordinary [`SessionConfig`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LiveAlignerConfig {
    /// The model directory (holding `en-us/` and `cmudict-en-us.dict`).
    pub model_dir: PathBuf,
    /// The pronouncing dictionary; `None` for `model_dir/cmudict-en-us.dict`.
    pub dictionary: Option<PathBuf>,
    /// Feature frames per second (PocketSphinx's `-frate`): 200.
    pub frame_rate: u32,
    /// Search beam (PocketSphinx's `-beam` and `-pbeam`; `-wbeam` is its square root).
    pub beam: f64,
    /// Acoustic scores are computed for one frame in this many (PocketSphinx's `-ds`): 2.
    pub score_every: u32,
    /// Gaussians per codebook scored (PocketSphinx's `-topn`): 4, the library's default.
    pub top_gaussians: u32,
    /// Audio searched per step, seconds (the aligner thread's period).
    pub chunk_s: f64,
    /// The declared output delay: sample this far behind the newest audio.
    pub output_delay_s: f64,
    /// A line whose every word has been heard ends after this much silence.
    pub end_pause_s: f64,
    /// A line is ended after this long in any case.
    pub max_line_s: f64,
    /// How late a line's text may come: the aligner keeps this much of the audio it has
    /// passed, so a line whose start is up to this far in the past is still aligned from its
    /// start.
    pub text_lag_s: f64,
    /// The front end's cepstral mean, as the recogniser's
    /// ([`crate::recognise::RecogniserConfig::cepstral_mean`]): by default
    /// [`CepstralMean::Adaptive`] from [`TTS_CEPSTRAL_MEAN`] weighted as 100 frames (0.5 s at
    /// 200 frames/s), moved after every step. [`CepstralMean::Library`] keeps the library's
    /// own mean, which starts at the model's `-cmninit` (c0 41.0) and moves only at a line's
    /// end or after 4 s of frames, so a session's first line is aligned with the model's
    /// start (docs/alignment.md, "The cepstral mean" under "Live": 73.8 % agreement at 150 ms against 80.6 % with
    /// the default on the espeak-ng clips at 16 kHz; the recogniser's weight of 500 frames
    /// scores 81.6 % there, but on `tests/align_live.rs`' six clips 30 dB quieter 36.8 %,
    /// where 100 frames keeps 68.0 % and the library's mean 52.4 %).
    pub cepstral_mean: CepstralMean,
    /// A gain on the aligner thread that brings speech toward one level before the 16-bit
    /// conversion and the acoustic model, as the recogniser's
    /// ([`crate::recognise::RecogniserConfig::input_level`]), but with speech peaks brought
    /// to −12 dBFS (the recogniser's −18 cost these clips 1.9 points at their own level; on
    /// the espeak-ng clips at 150 ms, 80.5–81.4 % agreement from 40 dB under their level to
    /// 10 dB over it, against 44.6–81.2 % without; docs/alignment.md, "The input level" under
    /// "Live"). `None`: the input as it comes.
    pub input_level: Option<InputLevel>,
}

/// The live aligner's input level: the recogniser's, with speech peaks at −12 dBFS (and its
/// own 25 dB speech margin, where the recogniser's pause detector now uses 19 dB).
const LIVE_INPUT_LEVEL: InputLevel = {
    let mut level = InputLevel::DEFAULT;
    level.target_db = -12.0;
    level
};

impl Default for LiveAlignerConfig {
    fn default() -> Self {
        Self {
            model_dir: PathBuf::from(DEBIAN_MODEL_DIR),
            dictionary: None,
            frame_rate: 200,
            beam: 1e-40,
            score_every: 2,
            top_gaussians: 4,
            chunk_s: 0.05,
            output_delay_s: 0.15,
            end_pause_s: 0.3,
            max_line_s: 30.0,
            text_lag_s: 1.0,
            cepstral_mean: CepstralMean::Adaptive {
                start: TTS_CEPSTRAL_MEAN,
                prior_frames: 100,
            },
            input_level: Some(LIVE_INPUT_LEVEL),
        }
    }
}

/// Why a live aligner could not be made, or refused a line.
#[derive(Debug)]
#[non_exhaustive]
pub enum LiveAlignError {
    /// The session refused its configuration.
    Session(SessionError),
    /// PocketSphinx refused its arguments or model.
    Decoder(DecoderError),
    /// The pronouncing dictionary could not be loaded.
    Dictionary(G2pError),
    /// A setting is out of range (named).
    Config(&'static str),
    /// The line has no word to say (empty, or punctuation only).
    NoWords,
    /// A line's start time is negative or not finite.
    InvalidTime {
        /// The time given, seconds.
        start_s: f64,
    },
    /// The aligner thread has stopped (its decoder failed); the session no longer aligns.
    Stopped,
}

impl fmt::Display for LiveAlignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LiveAlignError::Session(e) => write!(f, "{e}"),
            LiveAlignError::Decoder(e) => write!(f, "{e}"),
            LiveAlignError::Dictionary(e) => write!(f, "{e}"),
            LiveAlignError::Config(k) => write!(f, "live aligner setting `{k}` is out of range"),
            LiveAlignError::NoWords => write!(f, "the line has no words to align"),
            LiveAlignError::InvalidTime { start_s } => {
                write!(f, "a line cannot start at {start_s} s")
            }
            LiveAlignError::Stopped => write!(f, "the live aligner's thread has stopped"),
        }
    }
}

impl std::error::Error for LiveAlignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LiveAlignError::Session(e) => Some(e),
            LiveAlignError::Decoder(e) => Some(e),
            LiveAlignError::Dictionary(e) => Some(e),
            _ => None,
        }
    }
}

/// A line the aligner has finished: its final alignment, on the session's audio clock.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveLine {
    /// The number [`TextSession::push_text`] returned for it.
    pub id: u64,
    /// Where the line's utterance began, seconds on the audio clock.
    pub start_s: f64,
    /// Where it ended.
    pub end_s: f64,
    /// The phones and words heard (all of the line's, when [`LiveLine::complete`]), times on
    /// the audio clock; `duration_s` is [`LiveLine::end_s`].
    pub alignment: Alignment,
    /// Per phone of the alignment, the audio clock (seconds of audio decoded) when its symbol
    /// and times last changed: `settled_s[i] - phones[i].end_s` is how late phone `i` stopped
    /// changing.
    pub settled_s: Vec<f64>,
    /// Whether every word of the line was heard and the final search pass found a path
    /// through the whole line. When it did not (the line was cut short, or the search ended
    /// outside the grammar's final state) the last partial path is kept.
    pub complete: bool,
}

enum Control {
    Line(Line),
    /// Cancel the line in progress and those waiting, and clear the phonemes after `t`.
    Cancel(f64),
}

struct Line {
    id: u64,
    start_frame: u64,
    words: Vec<WordPronunciation>,
    grammar: String,
}

/// The audio thread's half: feeds the session and the aligner. `Send`.
pub struct TextAudio {
    inner: DecodedAudio,
}

impl fmt::Debug for TextAudio {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TextAudio")
            .field("channels", &self.inner.channels())
            .finish_non_exhaustive()
    }
}

impl TextAudio {
    /// Pushes an interleaved block (the session's `channels` per frame). Wait-free: two ring
    /// copies, no allocation, lock or log; what does not fit is dropped and counted (the
    /// aligner searches silence in its place, so its clock stays the session's).
    pub fn push_audio(&mut self, interleaved: &[f32]) {
        self.inner.push_audio(interleaved);
    }

    /// The C ABI's audio half.
    pub(crate) fn into_inner(self) -> DecodedAudio {
        self.inner
    }
}

/// The text half of a [`TextSession`], for any thread (a TTS callback): `Clone + Send + Sync`.
#[derive(Clone)]
pub struct TextInput {
    pronouncer: Arc<Pronouncer>,
    control: Sender<Control>,
    status: DecoderStatus,
    /// Line numbers handed out.
    next_id: Arc<AtomicU64>,
    clock: Arc<AudioClock>,
    rate: u32,
}

impl fmt::Debug for TextInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TextInput")
            .field("rate", &self.rate)
            .finish_non_exhaustive()
    }
}

impl TextInput {
    /// A line that starts now: at the audio pushed so far. Returns the line's number (see
    /// [`LiveLine::id`]).
    ///
    /// # Errors
    /// As [`TextInput::push_text_at`].
    pub fn push_text(&self, text: &str) -> Result<u64, LiveAlignError> {
        self.push_text_at(text, self.clock.seconds())
    }

    /// A line whose audio starts at `start_s` on the session's audio clock (seconds of audio
    /// pushed). Give it as soon as the TTS starts speaking: the aligner holds
    /// [`LiveAlignerConfig::text_lag_s`] of past audio, so a line given a little late is still
    /// aligned from its start, and one given early waits for its audio. A line that starts
    /// while another is being aligned ends that one. Pronounces the text here (allocates).
    ///
    /// # Errors
    /// [`LiveAlignError::NoWords`] for a text without words, [`LiveAlignError::InvalidTime`]
    /// for a negative or non-finite start, [`LiveAlignError::Stopped`] when the aligner
    /// thread has stopped.
    pub fn push_text_at(&self, text: &str, start_s: f64) -> Result<u64, LiveAlignError> {
        if !(start_s.is_finite() && start_s >= 0.0) {
            return Err(LiveAlignError::InvalidTime { start_s });
        }
        let words = self.pronouncer.pronounce_text(text);
        if words.is_empty() {
            return Err(LiveAlignError::NoWords);
        }
        if self.status.failed() {
            return Err(LiveAlignError::Stopped);
        }
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let line = Line {
            id,
            start_frame: (start_s * f64::from(self.rate)).round() as u64,
            grammar: grammar(&words),
            words,
        };
        self.control
            .send(Control::Line(line))
            .map_err(|_| LiveAlignError::Stopped)?;
        Ok(id)
    }

    /// Barge-in: the line being aligned and the lines waiting are dropped, and the phonemes
    /// after `t_s` are cleared (the mouth relaxes from wherever it is).
    ///
    /// # Errors
    /// [`LiveAlignError::InvalidTime`] for a non-finite time, [`LiveAlignError::Stopped`] when
    /// the aligner thread has stopped.
    pub fn clear_after(&self, t_s: f64) -> Result<(), LiveAlignError> {
        if !t_s.is_finite() {
            return Err(LiveAlignError::InvalidTime { start_s: t_s });
        }
        self.control
            .send(Control::Cancel(t_s.max(0.0)))
            .map_err(|_| LiveAlignError::Stopped)
    }
}

/// A phoneme-mode session whose phonemes come from aligning each line's text to the audio as
/// it arrives. The game thread's half.
pub struct TextSession {
    decoded: DecodedSession,
    input: TextInput,
    finished: Receiver<LiveLine>,
    config: LiveAlignerConfig,
}

impl fmt::Debug for TextSession {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TextSession")
            .field("session", self.decoded.session())
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl TextSession {
    /// A phoneme-mode session built from `session` (its mode and alphabet are set here:
    /// phonemes, ARPAbet) and an aligner thread loaded with the model. Allocates everything,
    /// loads the dictionary (about 0.1 s) and the model (about 10–20 ms) and spawns the thread: about
    /// 0.1–0.25 s in all.
    ///
    /// # Errors
    /// [`LiveAlignError`] when the session or the decoder refuses its settings, or the model
    /// or the dictionary is missing.
    pub fn new(
        session: &SessionConfig,
        aligner: &LiveAlignerConfig,
    ) -> Result<(TextSession, TextAudio), LiveAlignError> {
        let a = aligner;
        if !(50..=400).contains(&a.frame_rate) {
            return Err(LiveAlignError::Config("frame_rate"));
        }
        if !(a.chunk_s >= 0.01 && a.chunk_s <= 1.0) {
            return Err(LiveAlignError::Config("chunk_s"));
        }
        if !(a.output_delay_s >= 0.0 && a.output_delay_s <= 5.0) {
            return Err(LiveAlignError::Config("output_delay_s"));
        }
        if !(a.beam > 0.0 && a.beam < 1.0) {
            return Err(LiveAlignError::Config("beam"));
        }
        if !(1..=4).contains(&a.score_every) {
            return Err(LiveAlignError::Config("score_every"));
        }
        if !(1..=16).contains(&a.top_gaussians) {
            return Err(LiveAlignError::Config("top_gaussians"));
        }
        if !(a.end_pause_s > 0.0 && a.max_line_s >= 1.0 && a.max_line_s.is_finite()) {
            return Err(LiveAlignError::Config("end_pause_s"));
        }
        if !(a.text_lag_s >= 0.0 && a.text_lag_s <= 10.0) {
            return Err(LiveAlignError::Config("text_lag_s"));
        }
        if !a.cepstral_mean.is_valid() {
            return Err(LiveAlignError::Config("cepstral_mean"));
        }
        if a.input_level.is_some_and(|l| !l.is_valid()) {
            return Err(LiveAlignError::Config("input_level"));
        }
        let dict = a
            .dictionary
            .clone()
            .unwrap_or_else(|| a.model_dir.join("cmudict-en-us.dict"));
        let pronouncer = Arc::new(Pronouncer::from_cmudict_file(dict).map_err(LiveAlignError::Dictionary)?);
        let mut config = session.clone();
        config.mode = Mode::Phonemes;
        config.alphabet = Some(Alphabet::Arpabet);
        config.unknown_symbols = UnknownPolicy::Rest;
        let rate = config.sample_rate;
        // The decoder thread converts the input to the model's 16 kHz.
        let mut decoder =
            Decoder::new(&borrow(&worker::decoder_args(a, DECODER_RATE))).map_err(LiveAlignError::Decoder)?;
        for p in PHONES {
            decoder
                .add_word(&phone_word(p), p)
                .map_err(LiveAlignError::Decoder)?;
        }
        decoder
            .add_word(SIL_WORD, "SIL")
            .map_err(LiveAlignError::Decoder)?;
        // A model without a live mean of 13 cepstra keeps the library's, as in the recogniser.
        start_cepstral_mean(&mut decoder, &a.cepstral_mean);
        let (control, lines) = crossbeam_channel::unbounded();
        let (done, finished) = crossbeam_channel::unbounded();
        let history_cap = (a.text_lag_s * f64::from(DECODER_RATE)) as usize;
        let settings = DecodedSettings {
            chunk_s: a.chunk_s,
            output_delay_s: a.output_delay_s,
            thread_name: "lipsync-livetext",
        };
        let chunk = settings.chunk_frames(rate);
        let (decoded, audio) = DecodedSession::new(&config, &settings, |phonemes| worker::Worker {
            decoder,
            phonemes,
            lines,
            done,
            frate: f64::from(a.frame_rate),
            chunk,
            history: VecDeque::with_capacity(history_cap + chunk),
            history_cap,
            level: a.input_level.map(Leveller::new),
            config: a.clone(),
        })
        .map_err(|e| match e {
            DecodedError::Session(e) => LiveAlignError::Session(e),
            DecodedError::Thread => LiveAlignError::Config("thread"),
        })?;
        let input = TextInput {
            pronouncer,
            control,
            status: decoded.decoder().status(),
            next_id: Arc::new(AtomicU64::new(0)),
            clock: decoded.session().audio_clock(),
            rate,
        };
        Ok((
            TextSession {
                decoded,
                input,
                finished,
                config: a.clone(),
            },
            TextAudio { inner: audio },
        ))
    }

    /// A handle for giving lines from any thread.
    pub fn text_input(&self) -> TextInput {
        self.input.clone()
    }

    /// [`TextInput::push_text`]: a line that starts at the audio pushed so far.
    ///
    /// # Errors
    /// As [`TextInput::push_text_at`].
    pub fn push_text(&self, text: &str) -> Result<u64, LiveAlignError> {
        self.input.push_text(text)
    }

    /// [`TextInput::push_text_at`]: a line whose audio starts at `start_s`.
    ///
    /// # Errors
    /// As [`TextInput::push_text_at`].
    pub fn push_text_at(&self, text: &str, start_s: f64) -> Result<u64, LiveAlignError> {
        self.input.push_text_at(text, start_s)
    }

    /// [`TextInput::clear_after`]: barge-in.
    ///
    /// # Errors
    /// As [`TextInput::clear_after`].
    pub fn clear_after(&self, t_s: f64) -> Result<(), LiveAlignError> {
        self.input.clear_after(t_s)
    }

    /// The session's delays, with the aligner's declared `output_delay_s` (the same as
    /// `session().latency()`).
    pub fn latency(&self) -> Latency {
        self.decoded.latency()
    }

    /// The underlying phoneme-mode session.
    pub fn session(&self) -> &Session {
        self.decoded.session()
    }

    /// Channels `sample` writes.
    pub fn channel_count(&self) -> usize {
        self.decoded.channel_count()
    }

    /// Drains audio and the aligned phonemes, then samples at `t` (see [`Session::sample`]);
    /// sample at most `latency().output_delay_s` behind the newest audio.
    ///
    /// # Errors
    /// As [`Session::sample`].
    pub fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, SampleError> {
        self.decoded.sample(t, out)
    }

    /// Drains audio and phonemes without sampling.
    pub fn update(&mut self) {
        self.decoded.update();
    }

    /// The lines finished since the last call, oldest first (allocates).
    pub fn finished_lines(&self) -> Vec<LiveLine> {
        self.finished.try_iter().collect()
    }

    /// Seconds of audio the aligner has consumed (and queued the phones of).
    pub fn decoded_s(&self) -> f64 {
        self.decoded.decoder().decoded_s()
    }

    /// Seconds the aligner thread has spent searching (wall time of its steps; the thread is
    /// named `lipsync-livetext`, for a CPU-time reading).
    pub fn decoding_busy_s(&self) -> f64 {
        self.decoded.decoder().busy_s()
    }

    /// Whether the aligner thread has stopped on a decoder failure.
    pub fn failed(&self) -> bool {
        self.decoded.decoder().failed()
    }

    /// Waits (up to `timeout`) until the aligner has consumed the first `frames` mono frames
    /// pushed, or all of them but a partial chunk (which waits for more audio or a flush), and
    /// queued their phones. For offline evaluation that plays audio faster than real time: live, the
    /// aligner keeps up on its own. Returns whether it got there.
    pub fn wait_decoded(&self, frames: u64, timeout: Duration) -> bool {
        self.decoded.decoder().wait_decoded(frames, timeout)
    }

    /// The audio so far is complete: the aligner searches what it holds, ends the line in
    /// progress (its final pass) and queues its final phones, and the session analyses its
    /// audio to the end ([`Session::flush_audio`]). Waits for the aligner while it
    /// progresses; returns false if it made no progress for 2 s or had not finished in 10 s (it
    /// then ends the line when it gets to it). Later audio and lines continue on the same clock.
    pub fn flush_audio(&mut self) -> bool {
        self.decoded.flush_audio()
    }

    /// The session, its aligner thread and the text input, for the C ABI's handle.
    pub(crate) fn into_parts(self) -> (Session, DecoderThread, TextInput) {
        let (session, decoder) = self.decoded.into_parts();
        (session, decoder, self.input)
    }
}

fn borrow<'a>(args: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    args.iter().map(|(k, v)| (*k, v.as_str())).collect()
}
