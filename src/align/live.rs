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
//! **Settings that mattered** (measured on the committed espeak-ng clips, README "Live text"):
//! 200 frames/s (at 100 the best partial path of fast speech, whose phones are shorter than the
//! model's three 10 ms states, stalls for up to 2 s before it is revised; at 200 a phone's
//! times stop moving a median 70 ms after it ends), feature downsampling `-ds 2` (the acoustic
//! scores of every other frame: half the cost, the same stability), a causal cepstral mean
//! (`-cmn live`, carried from line to line, so the voice's own mean is learnt after the first
//! line) and `-remove_silence no` (every frame keeps its time).
//!
//! **Delay.** A phone is known one chunk after its audio and stops changing a little later,
//! so the output is sampled [`LiveAlignerConfig::output_delay_s`] behind the newest audio
//! ([`TextSession::latency`]'s `output_delay_s`).

use std::collections::VecDeque;
use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};
use ringbuf::traits::{Consumer, Observer, Split};
use ringbuf::{HeapCons, HeapProd, HeapRb};

use super::{grammar, phone_word, AlignedPhone, AlignedWord, Alignment, SIL_WORD};
use crate::ffi::pocketsphinx::{Decoder, DecoderError, Segment};
use crate::g2p::{with_stress, G2pError, Pronouncer, WordPronunciation, PHONES};
use crate::phoneme::{Alphabet, UnknownPolicy};
use crate::recognise::DEBIAN_MODEL_DIR;
use crate::stream::{
    AudioClock, AudioInput, Latency, Mode, PhonemeInput, SampleError, Session, SessionConfig, SessionError,
};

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
}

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

/// State shared by the audio half, the aligner thread and the session half.
#[derive(Debug, Default)]
struct Shared {
    /// Mono frames the aligner has consumed (searched, or passed between lines).
    decoded: AtomicU64,
    /// Mono frames the audio thread could not fit into the aligner's ring.
    dropped: AtomicU64,
    /// Flush requests and completions: the thread serves a request when `flush_done` catches
    /// up with `flush_requested`.
    flush_requested: AtomicU64,
    flush_done: AtomicU64,
    /// Stop the thread.
    stop: AtomicBool,
    /// The thread has stopped on a decoder failure.
    failed: AtomicBool,
    /// Time spent searching, nanoseconds (wall time of the steps, for the cost figure).
    busy_ns: AtomicU64,
    /// Line numbers handed out.
    next_id: AtomicU64,
}

/// The audio thread's half: feeds the session and the aligner. `Send`.
pub struct TextAudio {
    audio: AudioInput,
    ring: HeapProd<f32>,
    channels: usize,
    shared: Arc<Shared>,
}

impl fmt::Debug for TextAudio {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TextAudio")
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl TextAudio {
    /// Pushes an interleaved block (the session's `channels` per frame). Wait-free: two ring
    /// copies, no allocation, lock or log; what does not fit is dropped and counted (the
    /// aligner searches silence in its place, so its clock stays the session's).
    pub fn push_audio(&mut self, interleaved: &[f32]) {
        self.audio.push_audio(interleaved);
        let dropped = crate::recognise::push_mono(&mut self.ring, self.channels, interleaved);
        if dropped > 0 {
            self.shared.dropped.fetch_add(dropped, Ordering::Relaxed);
        }
    }
}

/// The text half of a [`TextSession`], for any thread (a TTS callback): `Clone + Send + Sync`.
#[derive(Clone)]
pub struct TextInput {
    pronouncer: Arc<Pronouncer>,
    control: Sender<Control>,
    shared: Arc<Shared>,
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
        if self.shared.failed.load(Ordering::Acquire) {
            return Err(LiveAlignError::Stopped);
        }
        let id = self.shared.next_id.fetch_add(1, Ordering::Relaxed);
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
    session: Session,
    input: TextInput,
    shared: Arc<Shared>,
    finished: Receiver<LiveLine>,
    thread: Option<JoinHandle<()>>,
    config: LiveAlignerConfig,
    rate: u32,
}

impl fmt::Debug for TextSession {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TextSession")
            .field("session", &self.session)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl TextSession {
    /// A phoneme-mode session built from `session` (its mode and alphabet are set here:
    /// phonemes, ARPAbet) and an aligner thread loaded with the model. Allocates everything,
    /// loads the dictionary (about 0.3 s) and the model (about 0.2 s) and spawns the thread.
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
        let (s, audio) = Session::new(&config).map_err(LiveAlignError::Session)?;
        let decimation = decimation(rate);
        let mut decoder = Decoder::new(&borrow(&decoder_args(a, rate / decimation as u32)))
            .map_err(LiveAlignError::Decoder)?;
        for p in PHONES {
            decoder
                .add_word(&phone_word(p), p)
                .map_err(LiveAlignError::Decoder)?;
        }
        decoder
            .add_word(SIL_WORD, "SIL")
            .map_err(LiveAlignError::Decoder)?;
        let ring_frames = ((f64::from(config.ring_s) * f64::from(rate)) as usize).max(4096);
        let (producer, consumer) = HeapRb::<f32>::new(ring_frames).split();
        let shared = Arc::new(Shared::default());
        let (control, lines) = crossbeam_channel::unbounded();
        let (done, finished) = crossbeam_channel::unbounded();
        let chunk = ((a.chunk_s * f64::from(rate)) as usize).max(1);
        let worker = Worker {
            decoder,
            consumer,
            phonemes: s.phoneme_input(),
            shared: Arc::clone(&shared),
            lines,
            done,
            rate: f64::from(rate),
            frate: f64::from(a.frame_rate),
            chunk,
            history: VecDeque::with_capacity((a.text_lag_s * f64::from(rate)) as usize + chunk),
            history_cap: (a.text_lag_s * f64::from(rate)) as usize,
            frames: 0,
            decimator: Decimator::new(decimation),
            config: a.clone(),
        };
        let thread = std::thread::Builder::new()
            .name("lipsync-livetext".into())
            .spawn(move || worker.run())
            .map_err(|_| LiveAlignError::Config("thread"))?;
        let input = TextInput {
            pronouncer,
            control,
            shared: Arc::clone(&shared),
            clock: s.audio_clock(),
            rate,
        };
        let text_audio = TextAudio {
            audio,
            ring: producer,
            channels: usize::from(config.channels),
            shared: Arc::clone(&shared),
        };
        Ok((
            TextSession {
                session: s,
                input,
                shared,
                finished,
                thread: Some(thread),
                config: a.clone(),
                rate,
            },
            text_audio,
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

    /// The session's delays, with the aligner's declared `output_delay_s`.
    pub fn latency(&self) -> Latency {
        let mut l = self.session.latency();
        l.output_delay_s = self.config.output_delay_s;
        l
    }

    /// The underlying phoneme-mode session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// Channels `sample` writes.
    pub fn channel_count(&self) -> usize {
        self.session.channel_count()
    }

    /// Drains audio and the aligned phonemes, then samples at `t` (see [`Session::sample`]);
    /// sample at most `latency().output_delay_s` behind the newest audio.
    ///
    /// # Errors
    /// As [`Session::sample`].
    pub fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, SampleError> {
        self.session.sample(t, out)
    }

    /// Drains audio and phonemes without sampling.
    pub fn update(&mut self) {
        self.session.update();
    }

    /// The lines finished since the last call, oldest first (allocates).
    pub fn finished_lines(&self) -> Vec<LiveLine> {
        self.finished.try_iter().collect()
    }

    /// Seconds of audio the aligner has consumed (and queued the phones of).
    pub fn decoded_s(&self) -> f64 {
        self.shared.decoded.load(Ordering::Acquire) as f64 / f64::from(self.rate)
    }

    /// Seconds the aligner thread has spent searching (wall time of its steps; the thread is
    /// named `lipsync-livetext`, for a CPU-time reading).
    pub fn decoding_busy_s(&self) -> f64 {
        self.shared.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }

    /// Whether the aligner thread has stopped on a decoder failure.
    pub fn failed(&self) -> bool {
        self.shared.failed.load(Ordering::Acquire)
    }

    /// Waits (up to `timeout`) until the aligner has consumed `frames` mono frames (whole
    /// chunks only: the last partial chunk waits for more audio or a flush) and queued their
    /// phones. For offline evaluation that plays audio faster than real time: live, the
    /// aligner keeps up on its own. Returns whether it got there.
    pub fn wait_decoded(&self, frames: u64, timeout: Duration) -> bool {
        let chunk = ((self.config.chunk_s * f64::from(self.rate)) as u64).max(1);
        let target = frames / chunk * chunk;
        let until = Instant::now() + timeout;
        while self.shared.decoded.load(Ordering::Acquire) < target {
            if Instant::now() > until || self.failed() {
                return false;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        true
    }

    /// The audio so far is complete: the aligner searches what it holds, ends the line in
    /// progress (its final pass) and queues its final phones, and the session analyses its
    /// audio to the end ([`Session::flush_audio`]). Waits (up to 2 s) for the aligner. Later
    /// audio and lines continue on the same clock.
    pub fn flush_audio(&mut self) {
        let ticket = self.shared.flush_requested.fetch_add(1, Ordering::AcqRel) + 1;
        let until = Instant::now() + Duration::from_secs(2);
        while self.shared.flush_done.load(Ordering::Acquire) < ticket
            && Instant::now() < until
            && !self.failed()
        {
            std::thread::sleep(Duration::from_micros(200));
        }
        self.session.flush_audio();
    }
}

impl Drop for TextSession {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn borrow<'a>(args: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
    args.iter().map(|(k, v)| (*k, v.as_str())).collect()
}

/// The factor by which audio is decimated for the decoder: rates that are whole multiples of
/// the model's 16 kHz go to 16 kHz (its front end at 48 kHz costs about a third more); other
/// rates are searched as they are.
fn decimation(rate: u32) -> usize {
    if rate > 16_000 && rate % 16_000 == 0 {
        (rate / 16_000) as usize
    } else {
        1
    }
}

/// A windowed-sinc low-pass (7.2 kHz) evaluated at every `factor`-th input sample. Its state
/// starts with half the filter's length of zeros, so output sample `k` is centred on input
/// sample `k * factor`: the decimated audio keeps the input's times.
struct Decimator {
    factor: usize,
    taps: Vec<f32>,
    buf: Vec<f32>,
    out: Vec<f32>,
}

impl Decimator {
    fn new(factor: usize) -> Decimator {
        let taps = if factor <= 1 {
            vec![1.0]
        } else {
            let n = 16 * factor + 1;
            let mid = (n / 2) as f64;
            let fc = 7200.0 / (16_000.0 * factor as f64);
            let mut t: Vec<f64> = (0..n)
                .map(|i| {
                    let x = i as f64 - mid;
                    let sinc = if x == 0.0 {
                        2.0 * fc
                    } else {
                        (2.0 * std::f64::consts::PI * fc * x).sin() / (std::f64::consts::PI * x)
                    };
                    let w = 0.42 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()
                        + 0.08 * (4.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
                    sinc * w
                })
                .collect();
            let sum: f64 = t.iter().sum();
            t.iter_mut().for_each(|x| *x /= sum);
            t.into_iter().map(|x| x as f32).collect()
        };
        let mut d = Decimator {
            factor: factor.max(1),
            buf: Vec::new(),
            out: Vec::new(),
            taps,
        };
        d.reset();
        d
    }

    /// A new utterance: the filter forgets the audio before it.
    fn reset(&mut self) {
        self.buf.clear();
        self.buf.resize(self.taps.len() / 2, 0.0);
    }

    fn process(&mut self, input: impl Iterator<Item = f32>) -> &[f32] {
        self.buf
            .extend(input.map(|x| if x.is_finite() { x } else { 0.0 }));
        self.out.clear();
        let n = self.taps.len();
        let mut pos = 0;
        while pos + n <= self.buf.len() {
            let y: f32 = self
                .taps
                .iter()
                .zip(&self.buf[pos..pos + n])
                .map(|(a, b)| a * b)
                .sum();
            self.out.push(y);
            pos += self.factor;
        }
        self.buf.drain(..pos);
        &self.out
    }
}

fn decoder_args(a: &LiveAlignerConfig, rate: u32) -> Vec<(&'static str, String)> {
    let nfft = (0.025625 * f64::from(rate)).ceil() as u32;
    vec![
        ("-hmm", a.model_dir.join("en-us").to_string_lossy().into_owned()),
        // The decoder's dictionary holds only the phone words (as the offline aligner's).
        ("-dict", "/dev/null".into()),
        ("-samprate", rate.to_string()),
        ("-nfft", nfft.next_power_of_two().to_string()),
        ("-frate", a.frame_rate.to_string()),
        // Live, the mean can only be causal; it carries over from line to line.
        ("-cmn", "live".into()),
        // Every frame keeps its time (the front end's voice-activity detection drops frames).
        ("-remove_silence", "no".into()),
        // Acoustic scores of one frame in `score_every` (the rest reuse them): at 2, half the
        // cost for the same stability.
        ("-ds", a.score_every.to_string()),
        ("-topn", a.top_gaussians.to_string()),
        ("-fsgusefiller", "no".into()),
        ("-fsgusealtpron", "no".into()),
        ("-bestpath", "no".into()),
        ("-beam", format!("{:e}", a.beam)),
        ("-pbeam", format!("{:e}", a.beam)),
        ("-wbeam", format!("{:e}", a.beam.sqrt())),
        ("-backtrace", "no".into()),
    ]
}

/// A phone as pushed to the session, on the audio clock.
#[derive(Clone, Debug, PartialEq)]
struct Phone {
    symbol: String,
    start_s: f64,
    end_s: f64,
    word: usize,
}

/// What the best path so far says about a line: its phones (a prefix of the line's), whether
/// it has every word, and how long the silence after the last phone has lasted.
struct Partial {
    phones: Vec<Phone>,
    all_words: bool,
    trailing_silence_s: f64,
}

/// Reads the search's segments (frames counted from the utterance's first segment: live, the
/// 5prealpha decoder's frame numbers carry on from the utterance before) back into the line's
/// words: each word takes the longest alternative whose phones come next, and the last word
/// heard may be a prefix of one.
fn read_path(words: &[WordPronunciation], segs: &[Segment], frate: f64, offset_s: f64) -> Partial {
    let origin = segs.first().map_or(0, |s| s.start);
    let time = |f: i32| offset_s + f64::from(f - origin) / frate;
    let heard: Vec<(&str, f64, f64)> = segs
        .iter()
        .filter(|s| s.phone != SIL_WORD && s.phone.starts_with("ph_") && s.end >= s.start)
        .map(|s| (&s.phone[3..], time(s.start), time(s.end + 1)))
        .collect();
    let trailing_silence_s = match segs.last() {
        Some(s) if s.phone == SIL_WORD && s.end >= s.start => f64::from(s.end - s.start + 1) / frate,
        _ => 0.0,
    };
    let mut phones = Vec::with_capacity(heard.len());
    let mut i = 0;
    let mut words_done = 0;
    let same = |alt: &[&str], got: &[(&str, f64, f64)]| {
        alt.iter().zip(got).all(|(a, b)| a.eq_ignore_ascii_case(b.0))
    };
    for (wi, w) in words.iter().enumerate() {
        let rest = &heard[i..];
        if rest.is_empty() {
            break;
        }
        let full = w
            .alternatives
            .iter()
            .filter(|alt| alt.len() <= rest.len() && same(alt, rest))
            .max_by_key(|alt| alt.len());
        let (alt, n) = match full {
            Some(alt) => (alt, alt.len()),
            None => match w
                .alternatives
                .iter()
                .find(|alt| alt.len() > rest.len() && same(&alt[..rest.len()], rest))
            {
                Some(alt) => (alt, rest.len()),
                // The path left the line (it cannot, but nothing past here is pushed).
                None => break,
            },
        };
        for (symbol, &(_, start_s, end_s)) in with_stress(alt).into_iter().zip(&rest[..n]) {
            phones.push(Phone {
                symbol,
                start_s,
                end_s,
                word: wi,
            });
        }
        i += n;
        if n == alt.len() {
            words_done += 1;
        } else {
            break;
        }
    }
    Partial {
        phones,
        all_words: words_done == words.len() && i == heard.len(),
        trailing_silence_s,
    }
}

/// A line being aligned.
struct Active {
    line: Line,
    start_frame: u64,
    pushed: Vec<Phone>,
    settled_s: Vec<f64>,
}

struct Worker {
    decoder: Decoder,
    consumer: HeapCons<f32>,
    phonemes: PhonemeInput,
    shared: Arc<Shared>,
    lines: Receiver<Control>,
    done: Sender<LiveLine>,
    rate: f64,
    frate: f64,
    chunk: usize,
    /// The audio consumed most recently, for a line whose text comes after its start.
    history: VecDeque<f32>,
    history_cap: usize,
    /// Mono frames consumed so far: the aligner's audio clock.
    frames: u64,
    /// The decoder's input: 16 kHz from whole multiples of it.
    decimator: Decimator,
    config: LiveAlignerConfig,
}

fn to_pcm(samples: impl Iterator<Item = f32>, out: &mut Vec<i16>) {
    out.clear();
    out.extend(samples.map(|x| (if x.is_finite() { x } else { 0.0 }.clamp(-1.0, 1.0) * 32767.0) as i16));
}

impl Worker {
    fn run(mut self) {
        let mut block = vec![0.0f32; self.chunk];
        let mut pcm: Vec<i16> = Vec::with_capacity(self.history_cap.max(self.chunk));
        let mut segs: Vec<Segment> = Vec::new();
        let mut waiting: VecDeque<Line> = VecDeque::new();
        let mut active: Option<Active> = None;
        let mut seen_dropped = 0u64;
        while !self.shared.stop.load(Ordering::Acquire) {
            for c in self.lines.try_iter() {
                match c {
                    Control::Line(l) => waiting.push_back(l),
                    Control::Cancel(t) => {
                        waiting.clear();
                        if active.take().is_some() {
                            let _ = self.decoder.end_utt();
                        }
                        let _ = self.phonemes.clear_after(t);
                    }
                }
            }
            // A line whose start has come ends the one in progress and starts.
            if waiting.front().is_some_and(|l| l.start_frame <= self.frames) {
                if let Some(a) = active.take() {
                    self.finish(a, &mut segs);
                }
                if let Some(line) = waiting.pop_front() {
                    match self.start(line, &mut pcm) {
                        Ok(a) => active = Some(a),
                        Err(_) => return self.fail(),
                    }
                }
                continue;
            }
            let started = Instant::now();
            let flush_wanted = self.shared.flush_done.load(Ordering::Acquire)
                < self.shared.flush_requested.load(Ordering::Acquire);
            let dropped = self.shared.dropped.load(Ordering::Relaxed);
            let avail = self.consumer.occupied_len() + (dropped - seen_dropped) as usize;
            // Stop at the next line's start, so that it starts there exactly.
            let want = match waiting.front() {
                Some(l) => self.chunk.min((l.start_frame - self.frames) as usize),
                None => self.chunk,
            };
            if avail < want && !(flush_wanted && avail > 0) {
                if flush_wanted {
                    // Everything pushed has been consumed: the line in progress ends here.
                    if let Some(a) = active.take() {
                        self.finish(a, &mut segs);
                    }
                    self.shared.flush_done.store(
                        self.shared.flush_requested.load(Ordering::Acquire),
                        Ordering::Release,
                    );
                }
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
            // Frames the audio thread dropped are searched as silence, so the clocks stay equal.
            let n = if dropped > seen_dropped {
                let n = ((dropped - seen_dropped) as usize).min(want);
                seen_dropped += n as u64;
                block[..n].fill(0.0);
                n
            } else {
                self.consumer.pop_slice(&mut block[..avail.min(want)])
            };
            self.frames += n as u64;
            self.remember(&block[..n]);
            if let Some(a) = active.as_mut() {
                to_pcm(
                    self.decimator.process(block[..n].iter().copied()).iter().copied(),
                    &mut pcm,
                );
                if !pcm.is_empty() && self.decoder.process(&pcm).is_err() {
                    return self.fail();
                }
                self.decoder.segments(&mut segs);
                let offset_s = a.start_frame as f64 / self.rate;
                let partial = read_path(&a.line.words, &segs, self.frate, offset_s);
                let now_s = self.frames as f64 / self.rate;
                self.publish(a, &partial.phones, now_s);
                let line_s = (self.frames - a.start_frame) as f64 / self.rate;
                let heard_all = partial.all_words && partial.trailing_silence_s >= self.config.end_pause_s;
                if heard_all || line_s >= self.config.max_line_s {
                    if let Some(a) = active.take() {
                        self.finish(a, &mut segs);
                    }
                }
            }
            self.shared
                .busy_ns
                .fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
            self.shared.decoded.store(self.frames, Ordering::Release);
        }
        if active.is_some() {
            let _ = self.decoder.end_utt();
        }
    }

    fn fail(&self) {
        self.shared.failed.store(true, Ordering::Release);
    }

    /// Keeps the last `history_cap` frames consumed.
    fn remember(&mut self, samples: &[f32]) {
        if self.history_cap == 0 {
            return;
        }
        let over = (self.history.len() + samples.len()).saturating_sub(self.history_cap);
        self.history.drain(..over.min(self.history.len()));
        let skip = samples.len().saturating_sub(self.history_cap);
        self.history.extend(&samples[skip..]);
    }

    /// Starts the line's utterance, searching first the audio already passed since its start
    /// (as much as the history holds).
    fn start(&mut self, line: Line, pcm: &mut Vec<i16>) -> Result<Active, DecoderError> {
        let back = ((self.frames - line.start_frame.min(self.frames)) as usize).min(self.history.len());
        let start_frame = self.frames - back as u64;
        self.decoder.set_jsgf_search("live", &line.grammar)?;
        self.decoder.start_utt()?;
        self.decimator.reset();
        if back > 0 {
            let from = self.history.len() - back;
            to_pcm(
                self.decimator
                    .process(self.history.range(from..).copied())
                    .iter()
                    .copied(),
                pcm,
            );
            if !pcm.is_empty() {
                self.decoder.process(pcm)?;
            }
        }
        Ok(Active {
            line,
            start_frame,
            pushed: Vec::new(),
            settled_s: Vec::new(),
        })
    }

    /// Pushes what is new in `current` against what the session holds of this line: the first
    /// difference and everything after it is cut and pushed again.
    fn publish(&mut self, a: &mut Active, current: &[Phone], now_s: f64) {
        let same = a.pushed.iter().zip(current).take_while(|(x, y)| x == y).count();
        if same < a.pushed.len() {
            let _ = self.phonemes.clear_after(a.pushed[same].start_s);
            a.pushed.truncate(same);
            a.settled_s.truncate(same);
        }
        for p in &current[same..] {
            if self.phonemes.push_phoneme(&p.symbol, p.start_s, p.end_s).is_ok() {
                a.pushed.push(p.clone());
                a.settled_s.push(now_s);
            }
        }
    }

    /// Ends the line's utterance: the final pass's path replaces the partial one where it
    /// found one, and the line is reported.
    fn finish(&mut self, mut a: Active, segs: &mut Vec<Segment>) {
        let now_s = self.frames as f64 / self.rate;
        let offset_s = a.start_frame as f64 / self.rate;
        let ended = self.decoder.end_utt().is_ok();
        self.decoder.segments(segs);
        let last = read_path(&a.line.words, segs, self.frate, offset_s);
        let complete = ended && last.all_words;
        if complete {
            self.publish(&mut a, &last.phones, now_s);
        }
        let mut words: Vec<AlignedWord> = Vec::new();
        let mut last_word = None;
        for p in &a.pushed {
            match words.last_mut() {
                Some(w) if last_word == Some(p.word) => w.end_s = p.end_s,
                _ => {
                    let w = &a.line.words[p.word];
                    words.push(AlignedWord {
                        word: w.word.clone(),
                        start_s: p.start_s,
                        end_s: p.end_s,
                        source: w.source,
                    });
                    last_word = Some(p.word);
                }
            }
        }
        let all_heard = words.len() == a.line.words.len();
        let line = LiveLine {
            id: a.line.id,
            start_s: offset_s,
            end_s: now_s,
            alignment: Alignment {
                phones: a
                    .pushed
                    .iter()
                    .map(|p| AlignedPhone {
                        symbol: p.symbol.clone(),
                        start_s: p.start_s,
                        end_s: p.end_s,
                        word: p.word,
                    })
                    .collect(),
                words,
                duration_s: now_s,
            },
            settled_s: a.settled_s,
            complete: complete && all_heard,
        };
        let _ = self.done.send(line);
    }
}
