//! The front end's cepstral mean: how it starts and moves ([`CepstralMean`]), the start
//! measured on synthetic training speech ([`TTS_CEPSTRAL_MEAN`]), and the measurement itself
//! ([`cepstral_mean_of`]). Shared by the recogniser and the live text aligner.

use super::level::Leveller;
use super::quiet::QuietGate;
use super::{new_decoder, to_pcm, RecogniserConfig, RecogniserError, DECODER_RATE, FRAME_SAMPLES};
use crate::ffi::pocketsphinx::{Decoder, CEPSTRA};

/// The cepstral mean of synthetic training speech through the recogniser's front end: the
/// mean of three per-synthesiser means (espeak-ng, 8 voices; flite, 5 voices; festival's HTS
/// voice `cmu_us_slt_arctic_hts`; 8 sentences each, `scripts/make_tts_domain_clips.sh`, no
/// evaluation clip), each clip's mean taken by [`measure_cepstral_mean`] (as [`cepstral_mean_at`],
/// without its minimum of speech: a sentence may hold less) with the default settings,
/// so levelled as a default session levels its input, at the default 19 dB quiet margin
/// (`cargo run --release --features pocketsphinx --example cepstral_mean -- DIR/*.wav`;
/// measured on the clips as recorded, before the input level, it was c0 53.17, and levelled
/// at the old 25 dB margin 52.39: docs/microphone.md, "The cepstral mean" and "The start
/// measured as the session hears it"). The model's own start, `feat.params`' `-cmninit`
/// (c0 41.0), lies far below what these clips and the human dev clips measure (c0 48–61).
pub const TTS_CEPSTRAL_MEAN: [f32; CEPSTRA] = [
    52.49, 5.39, 1.71, 17.83, -7.08, 0.63, -2.78, -8.69, -0.47, -2.77, 3.42, -0.67, 1.76,
];

/// How the front end's cepstral mean (subtracted from every frame's cepstrum before the
/// acoustic model scores it) is started and moved.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum CepstralMean {
    /// The library's own live mean: it starts at the model's `feat.params` `-cmninit`
    /// (counted as no frames) and moves only when an utterance ends (to the running mean of
    /// the frames heard since the session began, which the library scales back to 500 frames
    /// once it holds 800) or once 8 s of frames are held, so a session's first 8 s are decoded
    /// with the model's start.
    Library,
    /// Starts at `start`, counted as `prior_frames` frames (10 ms each, from 1 to 500: the
    /// library's window is 500) already heard, and moves to the running mean after every
    /// decoder step, so it adapts to a voice and a channel within the first utterance. A
    /// model whose front end has no live mean of [`CEPSTRA`] cepstra keeps the library's.
    Adaptive {
        /// The start (13 cepstra).
        start: [f32; CEPSTRA],
        /// The weight of `start`, in frames.
        prior_frames: u32,
    },
}

impl CepstralMean {
    /// Whether the settings are in range: a finite start, weighted as 1 to 500 frames.
    pub(crate) fn is_valid(&self) -> bool {
        match self {
            CepstralMean::Library => true,
            CepstralMean::Adaptive { start, prior_frames } => {
                start.iter().all(|x| x.is_finite()) && (1..=500).contains(prior_frames)
            }
        }
    }
}

impl Default for CepstralMean {
    /// [`CepstralMean::Adaptive`] from [`TTS_CEPSTRAL_MEAN`], weighted as 500 frames.
    fn default() -> Self {
        CepstralMean::Adaptive {
            start: TTS_CEPSTRAL_MEAN,
            prior_frames: 500,
        }
    }
}

/// Sets the decoder's live cepstral mean to the start `mean` asks for. A model whose front end
/// has no live mean of [`CEPSTRA`] cepstra (another acoustic model, or one without cepstral
/// mean normalisation) keeps the library's own, as with [`CepstralMean::Library`]: the
/// per-step update is then a no-op too ([`Decoder::update_cepstral_mean`]), so such a model
/// works as it did before the adaptive mean.
pub(crate) fn start_cepstral_mean(decoder: &mut Decoder, mean: &CepstralMean) {
    if let CepstralMean::Adaptive { start, prior_frames } = mean {
        decoder.set_cepstral_mean(start, *prior_frames);
    }
}

/// The mean cepstrum of `samples` (mono, at 16 kHz, in [-1, 1]) through the recogniser's
/// front end (`config`'s model and arguments): the whole clip in one utterance, in 50 ms
/// steps, frames the library skips (negative c0) left out, the model's start counted as one
/// frame; past 800 frames (8 s) the library scales its running sum back to 500 frames, so for
/// a longer clip this is a mean that weights its later part more. What
/// [`TTS_CEPSTRAL_MEAN`] was estimated with; a [`CepstralMean::Adaptive`] start for a known
/// voice or channel. Allocates and loads the model: not for the audio thread.
///
/// # Errors
/// [`RecogniserError`] when the decoder refuses its settings or the model is missing.
pub fn cepstral_mean_of(
    samples: &[f32],
    config: &RecogniserConfig,
) -> Result<[f32; CEPSTRA], RecogniserError> {
    mean_and_start(samples, config).map(|m| m.mean)
}

/// What [`mean_and_start`] measured.
struct Measured {
    /// The mean cepstrum.
    mean: [f32; CEPSTRA],
    /// The model's start it began from.
    start: [f32; CEPSTRA],
}

impl Measured {
    /// The mean, or [`RecogniserError::NoSpeech`] when it is still the model's start: every
    /// frame kept moves the mean off it, so none was.
    fn kept(self) -> Result<[f32; CEPSTRA], RecogniserError> {
        if self.mean == self.start {
            return Err(RecogniserError::NoSpeech);
        }
        Ok(self.mean)
    }
}

/// [`cepstral_mean_of`] and the model's start it began from.
fn mean_and_start(samples: &[f32], config: &RecogniserConfig) -> Result<Measured, RecogniserError> {
    config.validate()?;
    decoded_mean(new_decoder(config)?, samples, config)
}

/// [`mean_and_start`] with a decoder made for `config`.
fn decoded_mean(
    mut decoder: Decoder,
    samples: &[f32],
    config: &RecogniserConfig,
) -> Result<Measured, RecogniserError> {
    let start = decoder
        .cepstral_mean()
        .ok_or(RecogniserError::Config("cepstral_mean"))?
        .0;
    decoder.set_cepstral_mean(&start, 1);
    // Levelled as the decoder thread levels what it hears ([`RecogniserConfig::input_level`]),
    // so that the mean measured is the one a session with the same settings would reach.
    let mut pcm = Vec::with_capacity(samples.len());
    match config.input_level {
        Some(level) => {
            Leveller::new(level).levelled_pcm(samples, config.quiet_margin_db, &mut pcm);
        }
        None => to_pcm(samples, &mut pcm),
    }
    decoder.start_utt().map_err(RecogniserError::Decoder)?;
    // In the decoder thread's steps (one call with a whole clip left some clips' mean at the
    // start), the mean moved after each as there.
    for step in pcm.chunks(5 * FRAME_SAMPLES) {
        decoder.process(step).map_err(RecogniserError::Decoder)?;
        decoder.update_cepstral_mean();
    }
    decoder.end_utt().map_err(RecogniserError::Decoder)?;
    let mean = decoder
        .cepstral_mean()
        .ok_or(RecogniserError::Config("cepstral_mean"))?
        .0;
    Ok(Measured { mean, start })
}

/// Seconds of speech in `samples` (16 kHz): 10 ms frames more than `margin_db` above the
/// noise floor ([`QuietGate`]).
fn speech_s_at_decoder_rate(samples: &[f32], margin_db: f32) -> f64 {
    let mut gate = QuietGate::new();
    let frames = samples
        .chunks(FRAME_SAMPLES)
        .filter(|frame| gate.push(frame, margin_db))
        .count();
    (frames * FRAME_SAMPLES) as f64 / f64::from(DECODER_RATE)
}

/// The seconds of speech [`cepstral_mean_at`] counts in `samples` (mono, in [-1, 1], at
/// `sample_rate`, 8–192 kHz): 10 ms frames more than `config`'s quiet margin (19 dB by
/// default) above the noise floor, as the decoder thread's pause detector tells speech from a
/// pause, on the input before the gain. Loud speech: vowels and voiced consonants count, most
/// closures and many weak fricatives do not (on the development speech a reading counts 61–73 %
/// of its time). A calibration screen can record until this reaches
/// [`MIN_CALIBRATION_SPEECH_S`]. No model, no decoding (a few ms for seconds of audio);
/// allocates when converting the rate: not for the audio thread.
///
/// # Errors
/// [`RecogniserError::Config`] (`"sample_rate"`) for a rate outside 8–192 kHz.
pub fn calibration_speech_s(
    samples: &[f32],
    sample_rate: u32,
    config: &RecogniserConfig,
) -> Result<f64, RecogniserError> {
    Ok(speech_s_at_decoder_rate(
        &at_decoder_rate(samples, sample_rate)?,
        config.quiet_margin_db,
    ))
}

/// `samples` at `sample_rate` converted to 16 kHz as a live session converts its input, or
/// [`RecogniserError::Config`] (`"sample_rate"`) for a rate outside 8–192 kHz.
fn at_decoder_rate(samples: &[f32], sample_rate: u32) -> Result<Vec<f32>, RecogniserError> {
    if !crate::audio_only::SAMPLE_RATE_RANGE.contains(&sample_rate) {
        return Err(RecogniserError::Config("sample_rate"));
    }
    Ok(crate::stream::decoded::to_decoder_rate(samples, sample_rate))
}

/// The least speech [`cepstral_mean_at`] takes a start from, seconds, as
/// [`calibration_speech_s`] counts it: a cough, a click or a word is refused. Measured on the
/// development speech (`cargo run --release --features pocketsphinx --example
/// cepstral_mean_spread`; docs/microphone.md, "How much speech a calibration needs" and "The
/// minimum at the 19 dB margin"): each speaker's clips cut into takes that start at a pause and
/// hold N s of speech. Chosen at the old 25 dB margin, where a take's c0 lay nearer the
/// speaker's whole speech than the default start from 3 s on; at the 19 dB default that no
/// longer holds for c0 alone (3 s: RMS 2.49 against the default's 1.41; 4 s: 1.41), while all
/// 13 cepstra are nearer from 1 s on (3 s: 12.39 against 22.07) and the takes' c0 spread
/// falls with speech (SD 3.04 at 0.25 s, 1.73 at 3 s, 1.02 at 4 s). More speech is better; the
/// engines record 8 s of reading.
pub const MIN_CALIBRATION_SPEECH_S: f64 = 3.0;

/// [`cepstral_mean_of`] for `samples` (mono, in [-1, 1]) at any session rate (8–192 kHz):
/// converted to 16 kHz as a live session converts them first. A start measured from a
/// player's own voice and microphone (a calibration screen's sentence), for
/// [`CepstralMean::Adaptive`]. The speech is counted once the model is loaded (about 10 ms)
/// and before the take is decoded (about 0.2 s of CPU for 7 s of speech), so a take that is
/// refused for its speech is not decoded, and a missing model is reported first. Allocates and
/// loads the model: not for the audio thread.
///
/// # Errors
/// [`RecogniserError::Config`] (`"sample_rate"`) for a rate outside 8–192 kHz, or for settings a
/// session would refuse; [`RecogniserError::Decoder`] when the model does not load;
/// [`RecogniserError::NoSpeech`] when no frame counts as speech ([`calibration_speech_s`] is 0:
/// silence, a steady noise, or no audio) or none was kept; [`RecogniserError::TooLittleSpeech`]
/// for less than [`MIN_CALIBRATION_SPEECH_S`] of speech (a cough, a click, one word).
pub fn cepstral_mean_at(
    samples: &[f32],
    sample_rate: u32,
    config: &RecogniserConfig,
) -> Result<[f32; CEPSTRA], RecogniserError> {
    let samples = at_decoder_rate(samples, sample_rate)?;
    config.validate()?;
    let decoder = new_decoder(config)?;
    let speech_s = speech_s_at_decoder_rate(&samples, config.quiet_margin_db);
    if speech_s == 0.0 {
        return Err(RecogniserError::NoSpeech);
    }
    // Compared in whole frames, so that exactly the minimum passes.
    if (speech_s * 100.0).round() < MIN_CALIBRATION_SPEECH_S * 100.0 {
        return Err(RecogniserError::TooLittleSpeech {
            heard_s: speech_s,
            needed_s: MIN_CALIBRATION_SPEECH_S,
        });
    }
    // After 3 s of counted speech a mean still at the start is not expected, but it is no
    // measurement.
    decoded_mean(decoder, &samples, config)?.kept()
}

/// What [`measure_cepstral_mean`] measured.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct CepstralMeasurement {
    /// The mean cepstrum ([`cepstral_mean_at`]'s result).
    pub mean: [f32; CEPSTRA],
    /// The seconds of speech heard ([`calibration_speech_s`]).
    pub speech_s: f64,
}

/// [`cepstral_mean_at`] without its minimum of speech: the mean and the speech it was measured
/// from. For means taken over many short clips, where no clip's mean is used alone
/// ([`TTS_CEPSTRAL_MEAN`], a mean over 8 sentences from each of 14 synthetic voices;
/// `examples/cepstral_mean`);
/// a start for one player is [`cepstral_mean_at`]'s. Allocates and loads the model: not for the
/// audio thread.
///
/// # Errors
/// As [`cepstral_mean_at`], but never [`RecogniserError::TooLittleSpeech`], and
/// [`RecogniserError::NoSpeech`] only when no frame was kept.
pub fn measure_cepstral_mean(
    samples: &[f32],
    sample_rate: u32,
    config: &RecogniserConfig,
) -> Result<CepstralMeasurement, RecogniserError> {
    let samples = at_decoder_rate(samples, sample_rate)?;
    Ok(CepstralMeasurement {
        mean: mean_and_start(&samples, config)?.kept()?,
        speech_s: speech_s_at_decoder_rate(&samples, config.quiet_margin_db),
    })
}
