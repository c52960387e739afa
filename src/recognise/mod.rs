//! Microphone mode through a phone recogniser (feature `pocketsphinx`): PocketSphinx's en-us
//! acoustic model, trained on human speech, decodes phones without a transcript (allphone
//! search), and each phone enters the phoneme-driven model of an ordinary phoneme-mode
//! [`Session`] as a TTS's phonemes do, so the scheduler, the coarticulation rules (bilabials
//! close, pauses rest) and the pitch/energy weights all apply to the microphone.
//!
//! ```text
//!  audio thread ──MicAudio::push_audio──┬─▶ session's SPSC ring ─▶ pitch/energy analysis ─┐
//!                                       └─▶ decoder's SPSC ring ─▶ decoder thread          │
//!  decoder thread: PocketSphinx allphone, every chunk ─▶ PhonemeInput (push / clear_after) ┤
//!  game thread ──MicSession::sample(t)───────────────────────────────────────────────────┴▶ weights
//! ```
//!
//! | call | thread | real-time safe |
//! |---|---|---|
//! | [`MicAudio::push_audio`] | the one audio thread | yes: two wait-free ring copies, no allocation, lock, log or panic |
//! | [`MicSession::sample`], [`MicSession::update`] | the game thread | as [`Session::sample`] |
//! | [`MicSession::new`], [`MicSession::flush_audio`], [`MicSession::wait_decoded`] | a game or loading thread | no (allocate, spawn, wait) |
//!
//! **Revisions.** The decoder runs on its own thread in chunks of [`RecogniserConfig::chunk_s`].
//! After each chunk it reads the current best phone sequence of the open utterance; phones
//! that are new are pushed, and where the sequence changed (the growing last phone always
//! does) the old tail is cut with [`crate::stream::PhonemeInput::clear_after`] and the new
//! tail pushed, so late and revised phones follow the scheduler's own rules (a phone pushed
//! again with its start and symbol unchanged, the growing last phone, keeps its first arrival
//! and is not late again).
//!
//! **Delay.** A phone is known about one chunk after its audio, and stops changing a little
//! later, so the output is sampled [`RecogniserConfig::output_delay_s`] (200 ms by default)
//! behind the newest audio ([`MicSession::latency`]'s `output_delay_s`).
//!
//! **Cost.** The search is a phone loop without a phone LM, scoring the acoustic model on
//! every frame with each codebook's two best Gaussians (`-ds 1 -topn 2`), in 50 ms steps, and
//! it rests in pauses: after [`RecogniserConfig::skip_pauses_after_s`] of quiet the utterance
//! ends and nothing is decoded until the level rises (docs/microphone.md, "Cost", for the figures).
//!
//! **Model.** Debian `pocketsphinx-en-us` (`/usr/share/pocketsphinx/model/en-us`, BSD-2-Clause
//! like the library): the acoustic model `en-us/` (6.4 MB), and the phone language model
//! `en-us-phone.lm.bin` (0.8 MB) only with [`RecogniserConfig::phone_lm`]; the word LM and
//! dictionary are not used.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::audio_only::fusion::{Fusion, FusionConfig};
use crate::ffi::pocketsphinx::{Decoder, DecoderError, Segment};
use crate::phoneme::{Alphabet, UnknownPolicy};
use crate::stream::decoded::{
    extend_pcm, to_pcm, DecodedAudio, DecodedError, DecodedSession, DecodedSettings, DecoderLoop, Feed,
    DECODER_RATE,
};
use crate::stream::{Latency, Mode, PhonemeInput, SampleError, Session, SessionConfig, SessionError};

mod cepstral;
mod level;
mod quiet;
pub(crate) use level::Leveller;
use quiet::QuietGate;

/// Where Debian's `pocketsphinx-en-us` installs the model.
pub const DEBIAN_MODEL_DIR: &str = "/usr/share/pocketsphinx/model/en-us";

pub use crate::ffi::pocketsphinx::CEPSTRA;
pub(crate) use cepstral::start_cepstral_mean;
pub use cepstral::{
    calibration_speech_s, cepstral_mean_at, cepstral_mean_of, measure_cepstral_mean, CepstralMean,
    CepstralMeasurement, MIN_CALIBRATION_SPEECH_S, TTS_CEPSTRAL_MEAN,
};
pub use level::InputLevel;

/// The default [`RecogniserConfig::quiet_margin_db`] (docs/microphone.md, "A second development
/// set, and the defaults chosen on both").
pub(crate) const RECOGNISER_QUIET_MARGIN_DB: f32 = 19.0;

/// Settings of the recogniser; the rest of the session is an ordinary [`SessionConfig`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RecogniserConfig {
    /// The model directory: the acoustic model `en-us/`, and `en-us-phone.lm.bin` when
    /// [`Self::phone_lm`] is on.
    pub model_dir: PathBuf,
    /// Score phone sequences with the model's phone trigram LM (`en-us-phone.lm.bin`). Off by
    /// default: the unconstrained phone loop is cheaper (the LM's trie reads were a third of
    /// the decoder thread) and scores as well on human dev speech (with the defaults of 2026-12-17,
    /// 62.9 % agreement against 61.5 % with the LM at `-lw 1`, `-pbeam 1e-8`; docs/microphone.md, "Cost").
    pub phone_lm: bool,
    /// The phone loop's insertion penalty (PocketSphinx's `-pip`, a probability, scaled by
    /// `phone_lm_weight`) when there is no phone LM: lower inserts fewer phones.
    pub phone_insertion_penalty: f32,
    /// Phone language-model weight of the allphone search (PocketSphinx's `-lw`): 2 (its
    /// default, 6.5, makes the search stick to frequent phone sequences). Without the LM it
    /// scales the insertion penalty.
    pub phone_lm_weight: f32,
    /// Search beam (PocketSphinx's `-beam`), and the phone-exit beam `-pbeam` unless
    /// [`Self::phone_beam`] sets it. Without the phone LM the beams barely change the cost
    /// (every phone stays active, and each phone's Gaussians are scored).
    pub beam: f64,
    /// Phone-exit beam (PocketSphinx's `-pbeam`); `None` (the default): [`Self::beam`]. With
    /// the phone LM, the Debian library's allphone search scores the LM for every phone that
    /// exits within this beam times every successor, so a narrower one is cheaper.
    pub phone_beam: Option<f64>,
    /// Compute the acoustic scores of every `frame_downsampling`-th frame only and reuse them
    /// in between (PocketSphinx's `-ds`): 1 (the default), every frame. 2 halves the Gaussian
    /// evaluation, which is most of the decoder's time without a phone LM, but cost 10.8
    /// points of agreement on human dev speech with the defaults of 2026-12-17 (docs/microphone.md,
    /// "Cost"; on dev ∪ dev2 with today's defaults 47.2 % against 49.8 %).
    pub frame_downsampling: u32,
    /// Gaussians per codebook scored in full (PocketSphinx's `-topn`): 2 by default (the
    /// library's is 4). Chosen on human dev ∪ dev2 speech with the 19 dB quiet margin: 53.7 %
    /// agreement against 52.7 % with 1; 3 scores 54.0 % but costs 5.27 % of a core at 48 kHz,
    /// over the 4.5 % budget, and 4 at 20 dB 53.4 % (docs/microphone.md, "A second
    /// development set, and the defaults chosen on both").
    pub top_gaussians: u32,
    /// At most this many phone models active per frame (PocketSphinx's `-maxhmmpf`; the
    /// library's default is 30000, which the allphone search of a 42-phone set never reaches).
    pub max_hmms_per_frame: u32,
    /// Audio decoded per step, seconds (the decoder thread's period): 0.05 by default, from
    /// 0.01 to 1, and at most [`Self::skip_pauses_after_s`] while pauses are skipped (the
    /// error then names that field). Shorter steps end an utterance sooner in a pause (the
    /// quiet is checked after each step).
    pub chunk_s: f64,
    /// Added to every recognised phone's start and end, seconds (a start before 0 becomes
    /// 0): corrects a constant bias of the decoder's phone boundaries. 0 by default (on human
    /// dev speech every shift from -30 to +30 ms scored less; docs/microphone.md, "Cost");
    /// from -0.1 to 0.1.
    pub phone_time_shift_s: f64,
    /// The declared output delay: sample this far behind the newest audio.
    pub output_delay_s: f64,
    /// An utterance is ended (and the search's history dropped) at the first pause of at
    /// least `pause_s` after this long, or at twice this long in any case.
    pub max_utterance_s: f64,
    /// A silence of at least this long ends an utterance past `max_utterance_s`.
    pub pause_s: f64,
    /// Stop decoding in pauses: once the input has stayed quiet (every 10 ms frame within
    /// [`RecogniserConfig::quiet_margin_db`] of the noise floor) for this long, the utterance
    /// is ended and no frames are decoded until the level rises again; the next utterance
    /// then starts with the last 100 ms of the quiet heard since (or the last step, if longer)
    /// as its lead-in, so that weak onsets under the margin are decoded. 0.12 s by default
    /// (from `chunk_s` to 10 s); `None`: decode everything (on human dev speech 2.6 points
    /// more agreement but 25 points fewer pause frames at rest; docs/microphone.md, "Cost").
    pub skip_pauses_after_s: Option<f64>,
    /// A frame is quiet when its level is at most this far above the noise floor (the
    /// running minimum of the frame levels, rising 2 dB/s; digital silence, below -100 dBFS,
    /// is quiet and leaves the floor alone): 19 dB by default. The same margin tells speech
    /// frames for [`Self::input_level`]. Chosen on human dev ∪ dev2 speech (docs/microphone.md,
    /// "A second development set, and the defaults chosen on both"): at 25 dB (the old
    /// default) the speech of a room whose noise floor is 15–20 dB under it was taken for a
    /// pause and not decoded (dev2 46.1 % with the old defaults against 50.3 % with `-topn 2`
    /// and 19 dB); lower margins leave fewer pause frames at rest (81 % at 19 dB, 76 % at 15 dB).
    pub quiet_margin_db: f32,
    /// Fusion with the audio-only classifier, which then runs on the decoder thread on the
    /// same audio (about 0.2 % of a core): where its averaged confidence rises above `high`
    /// its visemes, as phones, replace the recogniser's phones until it falls below `low`
    /// (`(low, high)`). The classifier was trained on synthetic speech and is surer on speech
    /// like it. `None` (the default): the recogniser's phones only, because on human speech
    /// the gate sometimes picks the classifier and costs agreement and pauses (docs/microphone.md,
    /// "Fusion with the classifier"; `Some((0.50, 0.61))` is the setting measured there).
    pub classifier_gate: Option<(f32, f32)>,
    /// Speech frames (10 ms each) the gate's confidence is averaged over.
    pub classifier_gate_frames: u32,
    /// Where the classifier shows closed lips (`MMM`) for at least this long and the
    /// recogniser has no p/b/m there, an `M` is put in. `None` (the default): off; on human
    /// speech it closes more p/b/m but closes the mouth in pauses and vowels too.
    pub classifier_closure_s: Option<f64>,
    /// The front end's cepstral mean: [`CepstralMean::Adaptive`] from [`TTS_CEPSTRAL_MEAN`]
    /// by default (on the espeak-ng calibration clips 58.5 % agreement at 200 ms against
    /// 46.2 % with [`CepstralMean::Library`], on human dev speech 63.1 % both; docs/microphone.md,
    /// "The cepstral mean").
    pub cepstral_mean: CepstralMean,
    /// A gain on the decoder thread that brings speech toward one level before the 16-bit
    /// conversion and the acoustic model ([`InputLevel`], the default): on human dev ∪ dev2
    /// speech at 200 ms with today's defaults, 53.1 % agreement 40 dB under the recordings'
    /// level against 37.8 % without it, 53.5 % 9.5 dB over it against 52.0 % (but fewer pause
    /// frames at rest there, 72.6 % against 90.6 %); README, "Calibrating to a player's voice
    /// and microphone" ("Input level"). `None`: the input as it comes.
    pub input_level: Option<InputLevel>,
}

impl RecogniserConfig {
    /// Whether every setting is in range: the checks [`MicSession::new`] and
    /// [`cepstral_mean_of`] make before they load the model.
    ///
    /// # Errors
    /// [`RecogniserError::Config`] naming the first setting out of range.
    pub(crate) fn validate(&self) -> Result<(), RecogniserError> {
        let r = self;
        if !(r.chunk_s >= 0.01 && r.chunk_s <= 1.0) {
            return Err(RecogniserError::Config("chunk_s"));
        }
        if !(r.output_delay_s >= 0.0 && r.output_delay_s <= 5.0) {
            return Err(RecogniserError::Config("output_delay_s"));
        }
        if !(r.phone_lm_weight.is_finite() && r.phone_lm_weight > 0.0) {
            return Err(RecogniserError::Config("phone_lm_weight"));
        }
        if !(r.phone_insertion_penalty > 0.0 && r.phone_insertion_penalty <= 1.0) {
            return Err(RecogniserError::Config("phone_insertion_penalty"));
        }
        if !(r.beam > 0.0 && r.beam < 1.0) {
            return Err(RecogniserError::Config("beam"));
        }
        if r.phone_beam.is_some_and(|b| !(b > 0.0 && b < 1.0)) {
            return Err(RecogniserError::Config("phone_beam"));
        }
        if !(r.phone_time_shift_s >= -0.1 && r.phone_time_shift_s <= 0.1) {
            return Err(RecogniserError::Config("phone_time_shift_s"));
        }
        if !(r.max_utterance_s >= 1.0 && r.pause_s > 0.0) {
            return Err(RecogniserError::Config("max_utterance_s"));
        }
        if !(1..=4).contains(&r.frame_downsampling) {
            return Err(RecogniserError::Config("frame_downsampling"));
        }
        if !(1..=64).contains(&r.top_gaussians) {
            return Err(RecogniserError::Config("top_gaussians"));
        }
        if r.max_hmms_per_frame < 10 {
            return Err(RecogniserError::Config("max_hmms_per_frame"));
        }
        if r.classifier_gate
            .is_some_and(|(low, high)| !(low.is_finite() && high.is_finite() && low <= high))
        {
            return Err(RecogniserError::Config("classifier_gate"));
        }
        if r.skip_pauses_after_s
            .is_some_and(|s| !(s >= r.chunk_s && s <= 10.0))
        {
            return Err(RecogniserError::Config("skip_pauses_after_s"));
        }
        if !(r.quiet_margin_db.is_finite() && r.quiet_margin_db >= 0.0) {
            return Err(RecogniserError::Config("quiet_margin_db"));
        }
        if r.classifier_gate_frames == 0 {
            return Err(RecogniserError::Config("classifier_gate_frames"));
        }
        if r.classifier_closure_s.is_some_and(|s| !(s > 0.0 && s < 1.0)) {
            return Err(RecogniserError::Config("classifier_closure_s"));
        }
        if !r.cepstral_mean.is_valid() {
            return Err(RecogniserError::Config("cepstral_mean"));
        }
        if r.input_level.is_some_and(|l| !l.is_valid()) {
            return Err(RecogniserError::Config("input_level"));
        }
        Ok(())
    }
}

impl Default for RecogniserConfig {
    fn default() -> Self {
        Self {
            model_dir: PathBuf::from(DEBIAN_MODEL_DIR),
            phone_lm: false,
            phone_insertion_penalty: 0.1,
            phone_lm_weight: 2.0,
            beam: 1e-20,
            phone_beam: None,
            frame_downsampling: 1,
            top_gaussians: 2,
            max_hmms_per_frame: 30_000,
            chunk_s: 0.05,
            phone_time_shift_s: 0.0,
            output_delay_s: 0.2,
            max_utterance_s: 10.0,
            pause_s: 0.3,
            skip_pauses_after_s: Some(0.12),
            quiet_margin_db: RECOGNISER_QUIET_MARGIN_DB,
            classifier_gate: None,
            classifier_gate_frames: 500,
            classifier_closure_s: None,
            cepstral_mean: CepstralMean::default(),
            input_level: Some(InputLevel::default()),
        }
    }
}

/// Why a recognising session could not be made.
#[derive(Debug)]
#[non_exhaustive]
pub enum RecogniserError {
    /// The session refused its configuration.
    Session(SessionError),
    /// PocketSphinx refused its arguments or model.
    Decoder(DecoderError),
    /// A setting is out of range (named).
    Config(&'static str),
    /// [`cepstral_mean_at`] heard no speech: no frame above the pause detector's margin
    /// (silence, a steady noise, or no audio), or no frame the front end keeps.
    NoSpeech,
    /// [`cepstral_mean_at`] heard less speech than a stable start needs (a cough, a click, a
    /// word): `heard_s` seconds of it, and [`MIN_CALIBRATION_SPEECH_S`] needed.
    TooLittleSpeech {
        /// Seconds of speech heard (10 ms frames above the pause detector's margin).
        heard_s: f64,
        /// Seconds of speech needed.
        needed_s: f64,
    },
}

impl std::fmt::Display for RecogniserError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecogniserError::Session(e) => write!(f, "{e}"),
            RecogniserError::Decoder(e) => write!(f, "{e}"),
            RecogniserError::Config(k) => write!(f, "recogniser setting `{k}` is out of range"),
            RecogniserError::NoSpeech => {
                write!(
                    f,
                    "the audio holds no speech (silence, or a steady noise; read aloud for about 8 s)"
                )
            }
            RecogniserError::TooLittleSpeech { heard_s, needed_s } => write!(
                f,
                "the audio holds {heard_s:.2} s of speech; a calibration needs at least {needed_s:.2} s (read aloud for about 8 s)"
            ),
        }
    }
}

impl std::error::Error for RecogniserError {}

/// The audio thread's half: feeds the session and the decoder. `Send`.
pub struct MicAudio {
    inner: DecodedAudio,
}

impl std::fmt::Debug for MicAudio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MicAudio")
            .field("channels", &self.inner.channels())
            .finish_non_exhaustive()
    }
}

impl MicAudio {
    /// Pushes an interleaved block. Wait-free: two ring copies, no allocation, lock or log;
    /// what does not fit is dropped and counted.
    pub fn push_audio(&mut self, interleaved: &[f32]) {
        self.inner.push_audio(interleaved);
    }

    /// The C ABI's audio half.
    pub(crate) fn into_inner(self) -> DecodedAudio {
        self.inner
    }
}

/// A phoneme-mode session whose phonemes come from the recogniser. The game thread's half.
pub struct MicSession {
    decoded: DecodedSession,
    /// Boxed: only `Debug` reads it, and it would make the session 200 bytes larger.
    config: Box<RecogniserConfig>,
}

impl std::fmt::Debug for MicSession {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MicSession")
            .field("session", self.decoded.session())
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl MicSession {
    /// A phoneme-mode session built from `session` (its mode and alphabet are set here:
    /// phonemes, ARPAbet) and a decoder thread loaded with the model. Allocates everything
    /// and spawns the thread; at 48 kHz this takes about 9 ms with the model files cached
    /// (median of 7; 19 ms the first time).
    ///
    /// # Errors
    /// [`RecogniserError`] when the session or the decoder refuses its settings or the
    /// model is missing.
    pub fn new(
        session: &SessionConfig,
        recogniser: &RecogniserConfig,
    ) -> Result<(MicSession, MicAudio), RecogniserError> {
        let r = recogniser;
        r.validate()?;
        let mut config = session.clone();
        config.mode = Mode::Phonemes;
        config.alphabet = Some(Alphabet::Arpabet);
        config.unknown_symbols = UnknownPolicy::Rest;
        let rate = config.sample_rate;
        // The decoder thread converts the input to the model's 16 kHz.
        let mut decoder = new_decoder(r)?;
        start_cepstral_mean(&mut decoder, &r.cepstral_mean);
        // The classifier of the fusion hears the decoder's 16 kHz audio, before the gain.
        let fusion = fusion_of(r, DECODER_RATE, config.audio_only_profiles.clone())?;
        let settings = DecodedSettings {
            chunk_s: r.chunk_s,
            output_delay_s: r.output_delay_s,
            thread_name: "lipsync-recogniser",
        };
        let chunk = settings.chunk_frames(rate);
        let (decoded, audio) = DecodedSession::new(&config, &settings, |phonemes| DecoderThread {
            decoder,
            phonemes,
            chunk,
            config: r.clone(),
            fusion,
            quiet: QuietGate::new(),
            level: r.input_level.map(Leveller::new),
        })
        .map_err(|e| match e {
            DecodedError::Session(e) => RecogniserError::Session(e),
            DecodedError::Thread => RecogniserError::Config("thread"),
        })?;
        Ok((
            MicSession {
                decoded,
                config: Box::new(r.clone()),
            },
            MicAudio { inner: audio },
        ))
    }

    /// The session's delays, with the recogniser's declared `output_delay_s` (the same as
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

    /// Drains audio and the recognised phonemes, then samples at `t` (see
    /// [`Session::sample`]); sample at most `latency().output_delay_s` behind the newest audio.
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

    /// Seconds of audio the recogniser has decoded and queued the phones of.
    pub fn decoded_s(&self) -> f64 {
        self.decoded.decoder().decoded_s()
    }

    /// Seconds the decoder thread has spent decoding (its CPU cost).
    pub fn decoding_busy_s(&self) -> f64 {
        self.decoded.decoder().busy_s()
    }

    /// Waits (up to `timeout`) until the decoder has decoded the first `frames` mono frames
    /// pushed, or all of them but a partial chunk (which waits for more audio or a flush), and
    /// queued their phones. For offline evaluation that plays a clip faster than real time:
    /// live, the decoder keeps up on its own (it needs a few percent of a core). Returns
    /// whether it got there.
    pub fn wait_decoded(&self, frames: u64, timeout: Duration) -> bool {
        self.decoded.decoder().wait_decoded(frames, timeout)
    }

    /// The utterance has ended: the decoder decodes what it holds, ends its utterance (the
    /// final pass) and queues the final phones, and the session analyses its audio to the end
    /// ([`Session::flush_audio`]). Waits for the decoder while it progresses; returns false
    /// if it made no progress for 2 s or had not finished in 10 s (it then ends the utterance
    /// when it gets to it).
    pub fn flush_audio(&mut self) -> bool {
        self.decoded.flush_audio()
    }

    /// The session and its decoder thread, for the C ABI's handle.
    pub(crate) fn into_parts(self) -> (Session, crate::stream::decoded::DecoderThread) {
        self.decoded.into_parts()
    }
}

fn decoder_args(r: &RecogniserConfig, rate: u32) -> Vec<(&'static str, String)> {
    let nfft = (0.025625 * f64::from(rate)).ceil() as u32;
    let mut args = vec![("-hmm", r.model_dir.join("en-us").to_string_lossy().into_owned())];
    if r.phone_lm {
        let lm = r.model_dir.join("en-us-phone.lm.bin");
        args.push(("-allphone", lm.to_string_lossy().into_owned()));
    } else {
        // The phone loop is added after `ps_init` (no search is built from the arguments).
        args.push(("-dict", "/dev/null".into()));
        args.push(("-pip", r.phone_insertion_penalty.to_string()));
    }
    args.extend([
        // Context-independent phone models (5.x's default; Debian's 5prealpha defaults to
        // triphones, which cost about 2 s of CPU per second of audio here).
        ("-allphone_ci", "yes".into()),
        ("-lw", r.phone_lm_weight.to_string()),
        ("-samprate", rate.to_string()),
        ("-nfft", nfft.next_power_of_two().to_string()),
        ("-beam", format!("{:e}", r.beam)),
        ("-pbeam", format!("{:e}", r.phone_beam.unwrap_or(r.beam))),
        ("-backtrace", "no".into()),
        ("-ds", r.frame_downsampling.to_string()),
        ("-topn", r.top_gaussians.to_string()),
        ("-maxhmmpf", r.max_hmms_per_frame.to_string()),
        // The front end's voice-activity detection (5prealpha's default) drops the frames it
        // takes for silence, so every later phone time of the utterance would come early by
        // the silence dropped before it (the aligner measured up to 380 ms): keep every frame.
        ("-remove_silence", "no".into()),
    ]);
    args
}

/// A decoder with `r`'s settings at the model's 16 kHz, its phone search set up.
fn new_decoder(r: &RecogniserConfig) -> Result<Decoder, RecogniserError> {
    let args = decoder_args(r, DECODER_RATE);
    let borrowed: Vec<(&str, &str)> = args.iter().map(|(k, v)| (*k, v.as_str())).collect();
    let mut decoder = Decoder::new(&borrowed).map_err(RecogniserError::Decoder)?;
    if !r.phone_lm {
        decoder
            .set_phone_loop_search("phones")
            .map_err(RecogniserError::Decoder)?;
    }
    Ok(decoder)
}

/// The decoder thread's classifier ([`crate::audio_only::fusion`]), with the session's
/// profiles so that a calibration applies to it too.
fn fusion_of(
    r: &RecogniserConfig,
    rate: u32,
    profiles: Option<crate::audio_only::Profiles>,
) -> Result<Fusion, RecogniserError> {
    let config = FusionConfig {
        gate: r.classifier_gate,
        gate_frames: r.classifier_gate_frames,
        closure_min_s: r.classifier_closure_s,
    };
    Fusion::new(rate, profiles, config).map_err(|_| RecogniserError::Config("audio_only_profiles"))
}

/// A recognised phone on the audio clock.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Phone {
    /// ARPAbet.
    pub(crate) symbol: String,
    pub(crate) start_s: f64,
    pub(crate) end_s: f64,
}

/// The allphone search: the recogniser's [`DecoderLoop`].
struct DecoderThread {
    decoder: Decoder,
    phonemes: PhonemeInput,
    /// Input frames per step.
    chunk: usize,
    config: RecogniserConfig,
    fusion: Fusion,
    quiet: QuietGate,
    level: Option<Leveller>,
}

/// Samples per 10 ms frame at the decoder's rate.
const FRAME_SAMPLES: usize = (DECODER_RATE / 100) as usize;

/// Quiet audio decoded before an utterance that starts after a skipped pause, in 16 kHz
/// samples: 100 ms, or the last step if that is longer. Weak onsets (/h/, /f/, /s/) under the
/// quiet margin begin before the first frame that is heard; the lead-in is its own length so
/// that a shorter step does not shorten it.
const LEAD_IN_SAMPLES: usize = 10 * FRAME_SAMPLES;

/// The speech phones of `segs`, the segmentation of an utterance that began at `offset_s` on
/// the audio clock, each moved by `shift_s` (a start before 0 becomes 0): silence and the
/// model's noise phones (`SIL`, `+NSN+` …) are pauses.
///
/// Frames are counted from the utterance's first segment, which always starts at its first
/// frame: Debian's 5prealpha allphone search does not restart its frame count with an
/// utterance (the second utterance's first frame is numbered after the first's last), which
/// put every phone after the first utterance restart late by the whole of the audio before it.
fn phones_of(segs: &[Segment], offset_s: f64, shift_s: f64, out: &mut Vec<Phone>) {
    out.clear();
    let first = segs.first().map_or(0, |s| s.start);
    for s in segs {
        let (start, end) = (s.start - first, s.end - first);
        if s.phone == "SIL" || s.phone.starts_with('+') || end < start {
            continue;
        }
        let end_s = offset_s + shift_s + f64::from(end + 1) * 0.01;
        if end_s <= 0.0 {
            continue;
        }
        out.push(Phone {
            symbol: s.phone.clone(),
            start_s: (offset_s + shift_s + f64::from(start) * 0.01).max(0.0),
            end_s,
        });
    }
}

impl DecoderLoop for DecoderThread {
    fn run(mut self, mut feed: Feed) {
        let mut pcm: Vec<i16> = Vec::with_capacity(self.chunk);
        // The last LEAD_IN_SAMPLES of quiet (at least the last chunk) while the search rests:
        // the next utterance's lead-in. Sized roughly (`self.chunk` counts input frames, the
        // lead 16 kHz samples): this is the decoder thread, which may grow it.
        let mut lead: Vec<i16> = Vec::with_capacity(self.chunk.max(LEAD_IN_SAMPLES) + self.chunk);
        let mut lead_start: u64 = 0;
        let mut segs: Vec<Segment> = Vec::new();
        let mut current: Vec<Phone> = Vec::new();
        let mut pushed: Vec<Phone> = Vec::new();
        let mut utt_start: u64 = 0;
        let mut in_utt = false;
        let rate = f64::from(DECODER_RATE);
        let skip_after = self.config.skip_pauses_after_s;
        while !feed.stopped() {
            let flush = feed.flush_ticket();
            let avail = feed.available();
            if avail < self.chunk && flush.is_none() {
                feed.waiting_for_audio(avail);
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
            let started = Instant::now();
            let before = feed.frames_out();
            let in_before = feed.frames_in();
            let taken = feed.take(self.chunk);
            self.fusion.push_audio(taken);
            let margin = self.config.quiet_margin_db;
            match self.level.as_mut() {
                Some(l) => l.levelled_pcm(taken, margin, &mut pcm),
                None => to_pcm(taken, &mut pcm),
            }
            let mut heard = self.quiet.push(taken, self.config.quiet_margin_db);
            // Everything pushed before the flush is in: this step took what was left (less
            // than a chunk), or nothing is left.
            let short = feed.frames_in() - in_before < self.chunk as u64;
            let drained = short || feed.available() == 0;
            let flushing = flush.is_some() && drained;
            if flushing {
                // What the resampler still holds belongs to this utterance.
                let rest = feed.drain();
                self.fusion.push_audio(rest);
                match self.level.as_mut() {
                    Some(l) => l.extend_pcm(rest, margin, &mut pcm),
                    None => extend_pcm(rest, &mut pcm),
                }
                heard |= self.quiet.push(rest, self.config.quiet_margin_db);
            }
            if !in_utt {
                if skip_after.is_some() && !heard {
                    // A pause: nothing to decode; keep the newest quiet audio as the next
                    // lead-in (consecutive quiet chunks are contiguous).
                    lead.extend_from_slice(&pcm);
                    let excess = lead.len().saturating_sub(LEAD_IN_SAMPLES.max(pcm.len()));
                    lead.drain(..excess);
                    lead_start = before + pcm.len() as u64 - lead.len() as u64;
                    feed.step_done(started);
                    if let (Some(ticket), true) = (flush, flushing) {
                        lead.clear();
                        feed.flush_served(ticket);
                    }
                    continue;
                }
                if self.decoder.start_utt().is_err() {
                    return feed.fail();
                }
                in_utt = true;
                // Times are counted in 16 kHz samples from here.
                utt_start = if lead.is_empty() { before } else { lead_start };
                pushed.clear();
                self.fusion.start_utterance(utt_start as f64 / rate);
                if !lead.is_empty() && self.decoder.process(&lead).is_err() {
                    return feed.fail();
                }
                lead.clear();
            }
            if !pcm.is_empty() && self.decoder.process(&pcm).is_err() {
                return feed.fail();
            }
            if matches!(self.config.cepstral_mean, CepstralMean::Adaptive { .. }) {
                // The running mean of what was heard, including this step, for the next.
                self.decoder.update_cepstral_mean();
            }
            let utt_s = (feed.frames_out() - utt_start) as f64 / rate;
            let pause = skip_after.is_some_and(|s| self.quiet.quiet_s() >= s);
            let end = flushing || pause || self.should_end(&segs, utt_s);
            if end {
                let _ = self.decoder.end_utt();
                in_utt = false;
            }
            self.decoder.segments(&mut segs);
            let shift = self.config.phone_time_shift_s;
            phones_of(&segs, utt_start as f64 / rate, shift, &mut current);
            self.fusion.fuse(&mut current);
            self.publish(&current, &mut pushed);
            if end {
                segs.clear();
            }
            feed.step_done(started);
            if let (Some(ticket), true) = (flush, flushing) {
                feed.flush_served(ticket);
            }
        }
        if in_utt {
            let _ = self.decoder.end_utt();
        }
    }
}

impl DecoderThread {
    /// End the utterance at a long enough pause once it is long, or when it is very long.
    fn should_end(&self, segs: &[Segment], utt_s: f64) -> bool {
        let c = &self.config;
        if utt_s >= 2.0 * c.max_utterance_s {
            return true;
        }
        utt_s >= c.max_utterance_s
            && segs
                .last()
                .is_some_and(|s| s.phone == "SIL" && f64::from(s.end - s.start + 1) * 0.01 >= c.pause_s)
    }

    /// Pushes what is new in `current` against `pushed` (the phones of this utterance the
    /// session holds): the first difference and everything after it is cut and pushed again.
    fn publish(&mut self, current: &[Phone], pushed: &mut Vec<Phone>) {
        let same = pushed.iter().zip(current).take_while(|(a, b)| a == b).count();
        if same < pushed.len() {
            // Cut from the first phone that changed (its successors go with it). If the
            // session's queue is full, nothing is cut: the next step tries again.
            if self.phonemes.clear_after(pushed[same].start_s).is_err() {
                return;
            }
            pushed.truncate(same);
        }
        for p in &current[same..] {
            if self.phonemes.push_phoneme(&p.symbol, p.start_s, p.end_s).is_ok() {
                pushed.push(p.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(phone: &str, start: i32, end: i32) -> Segment {
        Segment {
            phone: phone.into(),
            start,
            end,
        }
    }

    #[test]
    fn phones_move_by_the_shift_and_never_start_before_zero() {
        // Frames counted from the utterance's first segment (here numbered from 500, as the
        // Debian library numbers a later utterance's frames).
        let segs = [
            seg("SIL", 500, 502),
            seg("AH", 503, 510),
            seg("+NSN+", 511, 512),
            seg("M", 513, 520),
        ];
        let mut out = Vec::new();
        let times = |out: &[Phone]| -> Vec<(String, f64, f64)> {
            out.iter()
                .map(|p| (p.symbol.clone(), p.start_s, p.end_s))
                .collect()
        };
        let close = |a: &[(String, f64, f64)], b: &[(&str, f64, f64)]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| x.0 == y.0 && (x.1 - y.1).abs() < 1e-9 && (x.2 - y.2).abs() < 1e-9)
        };
        phones_of(&segs, 1.0, 0.0, &mut out);
        let unshifted = times(&out);
        assert!(
            close(&unshifted, &[("AH", 1.03, 1.11), ("M", 1.13, 1.21)]),
            "{unshifted:?}"
        );
        phones_of(&segs, 1.0, -0.02, &mut out);
        let early = times(&out);
        assert!(
            close(&early, &[("AH", 1.01, 1.09), ("M", 1.11, 1.19)]),
            "{early:?}"
        );
        phones_of(&segs, 1.0, 0.03, &mut out);
        let late = times(&out);
        assert!(close(&late, &[("AH", 1.06, 1.14), ("M", 1.16, 1.24)]), "{late:?}");
        // At the start of the audio: a start before 0 becomes 0, a phone ending before 0 goes.
        let segs = [seg("B", 0, 1), seg("AH", 2, 9)];
        phones_of(&segs, 0.0, -0.05, &mut out);
        let clamped = times(&out);
        assert!(close(&clamped, &[("AH", 0.0, 0.05)]), "{clamped:?}");
    }
}
