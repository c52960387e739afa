//! Sessions whose phonemes come from a decoder thread, over the C ABI: the microphone
//! recogniser (`lipsync::recognise::MicSession`) and live text alignment
//! (`lipsync::align::live::TextSession`), both feature `pocketsphinx`.
//!
//! Both are made as an ordinary `lipsync_session`, so an engine drives every mode with the
//! same calls (`push_audio` on the audio thread, `sample`/`update`/`flush_audio` on the game
//! thread, `latency`, `output_delay_s`, `start_worker`, `free`); only the constructor differs,
//! and text mode adds `push_text`, `push_text_at` and `clear_text_after`. The exports exist in
//! every build so the header does not depend on features; without the feature the
//! constructors fail with `LIPSYNC_STATUS_INVALID_CONFIG` saying so, which is how an engine
//! learns to fall back to the audio-only classifier.

use std::ffi::c_char;

use super::cast::BoxCastPtr;
use super::result::{lipsync_status, Failure};
#[cfg(feature = "pocketsphinx")]
use super::session::Handle;
use super::session::{handle, lipsync_session, sample_slice, utf8};
use crate::stream::AudioInput;

/// The audio half of a handle: the session's own ring, or that plus the decoder's.
pub(crate) enum AudioHalf {
    /// A session fed phonemes by the caller (or an audio-only session).
    Plain(AudioInput),
    /// A session fed by a decoder thread: the audio also goes to the decoder's ring.
    #[cfg(feature = "pocketsphinx")]
    Decoded(crate::stream::decoded::DecodedAudio),
}

impl AudioHalf {
    /// Wait-free, no allocation (both halves are ring copies).
    pub(super) fn push_audio(&mut self, interleaved: &[f32]) {
        match self {
            AudioHalf::Plain(a) => {
                let _dropped = a.push_audio(interleaved);
            }
            #[cfg(feature = "pocketsphinx")]
            AudioHalf::Decoded(a) => a.push_audio(interleaved),
        }
    }

    pub(super) fn channels(&self) -> usize {
        match self {
            AudioHalf::Plain(a) => a.channels(),
            #[cfg(feature = "pocketsphinx")]
            AudioHalf::Decoded(a) => a.channels(),
        }
    }
}

/// Where a handle's phonemes come from.
pub(crate) enum Source {
    /// `push_phoneme`, `push_phonemes`, `push_timing` (or none: audio-only mode).
    Caller,
    /// The recogniser's decoder thread (stopped and joined when the handle is freed).
    #[cfg(feature = "pocketsphinx")]
    Recogniser(crate::stream::decoded::DecoderThread),
    /// The live aligner's thread and the text input that feeds it lines.
    #[cfg(feature = "pocketsphinx")]
    Text(
        crate::stream::decoded::DecoderThread,
        crate::align::live::TextInput,
    ),
}

impl Source {
    /// Before the session flushes: the decoder decodes what it holds and queues its final
    /// phonemes (waiting while it progresses, up to 2 s without progress and 10 s in all).
    /// Returns whether it finished. Not for the audio thread.
    pub(super) fn flush_decoder(&self) -> bool {
        match self {
            Source::Caller => true,
            #[cfg(feature = "pocketsphinx")]
            Source::Recogniser(d) | Source::Text(d, _) => d.flush(),
        }
    }

    fn decoded_s(&self) -> f64 {
        match self {
            Source::Caller => 0.0,
            #[cfg(feature = "pocketsphinx")]
            Source::Recogniser(d) | Source::Text(d, _) => d.decoded_s(),
        }
    }
}

const NOT_TEXT: Failure = Failure::fixed(
    lipsync_status::InvalidArgument,
    c"the session was not made by lipsync_session_new_live_text: it takes no text",
);

/// The JSON of a `lipsync_session_new_*` call, or the defaults for NULL.
///
/// # Safety
/// `ptr` is NULL or a NUL-terminated string.
unsafe fn json_arg<'a>(ptr: *const c_char, what: &str, empty: &'a str) -> Result<&'a str, Failure> {
    if ptr.is_null() {
        Ok(empty)
    } else {
        // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
        unsafe { utf8(ptr, what) }.map_err(|f| f.with_status(lipsync_status::InvalidConfig))
    }
}

#[cfg(feature = "pocketsphinx")]
mod build {
    use super::{AudioHalf, Source};
    use crate::ffi::result::{lipsync_status, Failure};
    use crate::ffi::session::Handle;
    use crate::recognise::{CepstralMean, RecogniserConfig, CEPSTRA};
    use crate::stream::SessionConfig;

    fn invalid(e: impl std::fmt::Display) -> Failure {
        Failure::new(lipsync_status::InvalidConfig, e.to_string())
    }

    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct RecogniserDto {
        model_dir: Option<String>,
        output_delay_s: Option<f64>,
        cepstral_mean: Option<serde_json::Value>,
    }

    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct LiveTextDto {
        model_dir: Option<String>,
        dictionary: Option<String>,
        output_delay_s: Option<f64>,
        cepstral_mean: Option<serde_json::Value>,
    }

    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct AdaptiveDto {
        start: Vec<f32>,
        prior_frames: u32,
    }

    /// `"cepstral_mean"`: `"library"`, `"adaptive"` (`adaptive`, the config's default), or
    /// `{"start": [13 numbers], "prior_frames": 1–500}`.
    fn cepstral_mean(
        what: &str,
        value: serde_json::Value,
        adaptive: CepstralMean,
    ) -> Result<CepstralMean, Failure> {
        const EXPECTED: &str = "expected \"library\", \"adaptive\" or {\"start\": [13 numbers], \"prior_frames\": 1-500} (as lipsync_recogniser_cepstral_mean gives)";
        let mean = match &value {
            serde_json::Value::String(s) if s == "library" => CepstralMean::Library,
            serde_json::Value::String(s) if s == "adaptive" => adaptive,
            serde_json::Value::Object(_) => {
                let dto: AdaptiveDto = serde_json::from_value(value)
                    .map_err(|e| invalid(format!("{what} config: cepstral_mean: {e}; {EXPECTED}")))?;
                let start: [f32; CEPSTRA] = dto.start.as_slice().try_into().map_err(|_| {
                    invalid(format!(
                        "{what} config: cepstral_mean: start holds {} numbers, not {CEPSTRA}",
                        dto.start.len()
                    ))
                })?;
                CepstralMean::Adaptive {
                    start,
                    prior_frames: dto.prior_frames,
                }
            }
            _ => return Err(invalid(format!("{what} config: cepstral_mean: {EXPECTED}"))),
        };
        if let CepstralMean::Adaptive { prior_frames, .. } = &mean {
            if !(1..=500).contains(prior_frames) {
                return Err(invalid(format!(
                    "{what} config: cepstral_mean: prior_frames {prior_frames} is not within 1-500 (the library's window)"
                )));
            }
        }
        if !mean.is_valid() {
            return Err(invalid(format!(
                "{what} config: cepstral_mean: start holds a number that is not finite"
            )));
        }
        Ok(mean)
    }

    /// The recogniser's settings from `recogniser_json`.
    pub(super) fn recogniser_config(recogniser_json: &str) -> Result<RecogniserConfig, Failure> {
        let dto: RecogniserDto =
            serde_json::from_str(recogniser_json).map_err(|e| invalid(format!("recogniser config: {e}")))?;
        let mut r = RecogniserConfig::default();
        if let Some(d) = dto.model_dir {
            r.model_dir = d.into();
        }
        if let Some(d) = dto.output_delay_s {
            r.output_delay_s = d;
        }
        if let Some(c) = dto.cepstral_mean {
            r.cepstral_mean = cepstral_mean("recogniser", c, RecogniserConfig::default().cepstral_mean)?;
        }
        Ok(r)
    }

    /// The JSON of `"cepstral_mean"` for a start measured from `samples`, weighted as
    /// [`CALIBRATED_PRIOR_FRAMES`].
    pub(super) fn measure_cepstral_mean(
        samples: &[f32],
        sample_rate: u32,
        recogniser_json: &str,
    ) -> Result<String, Failure> {
        use crate::recognise::RecogniserError;
        let r = recogniser_config(recogniser_json)?;
        let start = crate::recognise::cepstral_mean_at(samples, sample_rate, &r).map_err(|e| match e {
            RecogniserError::NoSpeech
            | RecogniserError::TooLittleSpeech { .. }
            | RecogniserError::Config("sample_rate") => {
                Failure::new(lipsync_status::InvalidArgument, e.to_string())
            }
            e => invalid(e),
        })?;
        Ok(serde_json::json!({ "start": start, "prior_frames": CALIBRATED_PRIOR_FRAMES }).to_string())
    }

    /// The weight of a measured start: the library's window, the best of 50–500 on the
    /// development speech (docs/microphone.md, "Calibrating to a player's voice").
    const CALIBRATED_PRIOR_FRAMES: u32 = 500;

    pub(super) fn recogniser(config_json: &str, recogniser_json: &str) -> Result<Handle, Failure> {
        use crate::recognise::MicSession;
        let session = SessionConfig::from_json(config_json).map_err(invalid)?;
        let r = recogniser_config(recogniser_json)?;
        let (mic, audio) = MicSession::new(&session, &r).map_err(invalid)?;
        let (session, decoder) = mic.into_parts();
        Handle::new(
            session,
            AudioHalf::Decoded(audio.into_inner()),
            Source::Recogniser(decoder),
        )
    }

    pub(super) fn live_text(config_json: &str, aligner_json: &str) -> Result<Handle, Failure> {
        use crate::align::live::{LiveAlignerConfig, TextSession};
        let session = SessionConfig::from_json(config_json).map_err(invalid)?;
        let dto: LiveTextDto =
            serde_json::from_str(aligner_json).map_err(|e| invalid(format!("live text config: {e}")))?;
        let mut a = LiveAlignerConfig::default();
        if let Some(d) = dto.model_dir {
            a.model_dir = d.into();
        }
        a.dictionary = dto.dictionary.map(Into::into);
        if let Some(d) = dto.output_delay_s {
            a.output_delay_s = d;
        }
        if let Some(c) = dto.cepstral_mean {
            a.cepstral_mean = cepstral_mean("live text", c, LiveAlignerConfig::default().cepstral_mean)?;
        }
        let (text, audio) = TextSession::new(&session, &a).map_err(invalid)?;
        let (session, decoder, input) = text.into_parts();
        Handle::new(
            session,
            AudioHalf::Decoded(audio.into_inner()),
            Source::Text(decoder, input),
        )
    }
}

#[cfg(not(feature = "pocketsphinx"))]
mod build {
    use crate::ffi::result::{lipsync_status, Failure};
    use crate::ffi::session::Handle;

    const WITHOUT: Failure = Failure::fixed(
        lipsync_status::InvalidConfig,
        c"this library was built without the `pocketsphinx` feature: no recogniser or live text mode",
    );

    pub(super) fn recogniser(_: &str, _: &str) -> Result<Handle, Failure> {
        Err(WITHOUT)
    }

    pub(super) fn live_text(_: &str, _: &str) -> Result<Handle, Failure> {
        Err(WITHOUT)
    }

    pub(super) fn measure_cepstral_mean(_: &[f32], _: u32, _: &str) -> Result<String, Failure> {
        Err(WITHOUT)
    }
}

/// Makes a session whose phonemes come from PocketSphinx's phone recogniser listening to the
/// audio pushed (the microphone mode on human speech): a phoneme-mode session, ARPAbet, fed by
/// a decoder thread. Drive it with the ordinary calls; do not push phonemes yourself.
/// `lipsync_session_output_delay_s` gives the declared delay (200 ms by default): sample at
/// most that far behind the newest audio pushed.
///
/// `config_json` is the session's configuration as for `lipsync_session_new` (its `mode`,
/// `alphabet` and `unknown_symbols` are set here). `recogniser_json` is NULL or `"{}"` for the
/// defaults, or an object with any of `"model_dir"` (holding the acoustic model `en-us/`;
/// default `/usr/share/pocketsphinx/model/en-us`, Debian
/// `pocketsphinx-en-us`), `"output_delay_s"` (0–5; default 0.2) and `"cepstral_mean"` (how the
/// front end's mean cepstrum starts: `"adaptive"`, the default, from synthetic speech weighted
/// as 500 frames and moved every step; `"library"`, PocketSphinx's own; or
/// `{"start": [13 numbers], "prior_frames": 1–500}`, a start measured from the player's voice
/// by `lipsync_recogniser_cepstral_mean`, passed back as it gave it).
///
/// On success `*out` holds a new handle the caller owns and releases with
/// `lipsync_session_free` (which stops and joins the decoder thread); on failure `*out` is
/// untouched. Errors: NULL `out` → `LIPSYNC_STATUS_NULL_ARGUMENT`; bad JSON, an unknown key, a
/// setting out of range, a missing model, or a library built without the `pocketsphinx`
/// feature → `LIPSYNC_STATUS_INVALID_CONFIG` (`lipsync_last_error` says which).
///
/// Any thread; loads the model (about 10–20 ms) and spawns the decoder thread: a loading
/// thread, never the audio thread.
///
/// # Safety
/// `config_json` and `recogniser_json` are NULL or NUL-terminated strings; `out` is NULL or
/// valid for writing one pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_new_recogniser(
    config_json: *const c_char,
    recogniser_json: *const c_char,
    out: *mut *mut lipsync_session,
) -> lipsync_status {
    ffi_guard!("lipsync_session_new_recogniser", {
        try_non_null!(out, "lipsync_session_new_recogniser: out");
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let config = unsafe { json_arg(config_json, "config_json", "")? };
        // SAFETY: as above.
        let recogniser = unsafe { json_arg(recogniser_json, "recogniser_json", "{}")? };
        let handle = build::recogniser(config, recogniser)?;
        let ptr = lipsync_session::to_mut_ptr(handle);
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; written
        // only on success.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

/// Makes a session whose phonemes come from aligning each line's text to the audio as it
/// arrives (a TTS that gives audio but no phoneme events): a phoneme-mode session, ARPAbet, fed
/// by an aligner thread. Give each line with `lipsync_session_push_text` (or `_push_text_at`)
/// when the TTS starts speaking it; drive the session with the ordinary calls.
/// `lipsync_session_output_delay_s` gives the declared delay (150 ms by default).
///
/// `config_json` is as for `lipsync_session_new_recogniser`. `aligner_json` is NULL or `"{}"`
/// for the defaults, or an object with any of `"model_dir"` (holding `en-us/` and
/// `cmudict-en-us.dict`; default `/usr/share/pocketsphinx/model/en-us`), `"dictionary"` (a
/// CMU-format pronouncing dictionary; default `model_dir/cmudict-en-us.dict`),
/// `"output_delay_s"` (0–5; default 0.15) and `"cepstral_mean"` (as for
/// `lipsync_session_new_recogniser`; here `"adaptive"` weights its start as 100 frames).
///
/// Ownership, errors and threads as for `lipsync_session_new_recogniser`; it also loads the
/// dictionary (about 0.1 s; the whole call about 0.1–0.25 s).
///
/// # Safety
/// `config_json` and `aligner_json` are NULL or NUL-terminated strings; `out` is NULL or valid
/// for writing one pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_new_live_text(
    config_json: *const c_char,
    aligner_json: *const c_char,
    out: *mut *mut lipsync_session,
) -> lipsync_status {
    ffi_guard!("lipsync_session_new_live_text", {
        try_non_null!(out, "lipsync_session_new_live_text: out");
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let config = unsafe { json_arg(config_json, "config_json", "")? };
        // SAFETY: as above.
        let aligner = unsafe { json_arg(aligner_json, "aligner_json", "{}")? };
        let handle = build::live_text(config, aligner)?;
        let ptr = lipsync_session::to_mut_ptr(handle);
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; written
        // only on success.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

/// Measures the recogniser's front-end start for one player's voice and microphone (a "say a
/// sentence to set up your microphone" screen): the mean cepstrum of `samples` (mono, in
/// [-1, 1], at `sample_rate`, 8000–192000 Hz, converted to 16 kHz as a session converts its
/// input) through the acoustic model that `recogniser_json` (as for
/// `lipsync_session_new_recogniser`; NULL for the defaults) names. It needs at least 3 s of
/// loud speech (10 ms frames more than the recogniser's quiet margin, 19 dB by default, above
/// the room's noise: vowels and voiced consonants, 61–73 % of a reading's time on the
/// development speech: record 8 s of reading), and more is better (the development calibration
/// used 6–22 s). Whether a calibrated start beats the default for a game's players is not
/// settled (README, "Calibrating to a player's voice and microphone"). On success `*out_json` holds
/// `{"start": [13 numbers], "prior_frames": 500}`, a NUL-terminated UTF-8 string the caller
/// owns and releases with `lipsync_string_free`: pass it back as the value of
/// `"cepstral_mean"` in `recogniser_json`, and save it for the player's next session. The
/// audio is levelled as that recogniser levels its input (its `input_level`, speech at
/// −18 dBFS); the live text aligner levels to −12 dBFS, so a start measured here is about 6 dB
/// low in c0 for `aligner_json` (accepted there, but not measured so). On failure `*out_json`
/// is untouched.
///
/// Errors: NULL `out_json`, or NULL `samples` with `sample_count > 0` →
/// `LIPSYNC_STATUS_NULL_ARGUMENT`; a sample rate out of range, audio without speech (silence,
/// a steady noise, no samples), or less than 3 s of speech (a cough, a click, a word;
/// `lipsync_last_error` says how much was heard and how much is needed) →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`; bad
/// `recogniser_json`, a missing model, or a library built without the `pocketsphinx` feature →
/// `LIPSYNC_STATUS_INVALID_CONFIG`. `lipsync_last_error` says which.
///
/// Any thread; loads the model and decodes the audio (0.18 s of CPU for 7 s of speech,
/// measured): a loading or worker thread, never the audio thread. Deterministic.
///
/// # Safety
/// `samples` is NULL or points to `sample_count` readable floats; `recogniser_json` is NULL or
/// a NUL-terminated string; `out_json` is NULL or valid for writing one pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_recogniser_cepstral_mean(
    samples: *const f32,
    sample_count: usize,
    sample_rate: u32,
    recogniser_json: *const c_char,
    out_json: *mut *mut c_char,
) -> lipsync_status {
    ffi_guard!("lipsync_recogniser_cepstral_mean", {
        try_non_null!(out_json, "lipsync_recogniser_cepstral_mean: out_json");
        // SAFETY: NULL or pointing to `sample_count` floats by the caller's contract.
        let samples = unsafe { sample_slice(samples, sample_count, "samples")? };
        // SAFETY: NULL or NUL-terminated by the caller's contract.
        let recogniser = unsafe { json_arg(recogniser_json, "recogniser_json", "{}")? };
        let json = build::measure_cepstral_mean(samples, sample_rate, recogniser)?;
        let json = std::ffi::CString::new(json).map_err(|_| {
            Failure::fixed(
                lipsync_status::Panic,
                c"lipsync_recogniser_cepstral_mean: JSON with a NUL",
            )
        })?;
        // SAFETY: `out_json` is non-NULL and valid for a write by the caller's contract;
        // written only on success. The string is released by `lipsync_string_free`.
        unsafe { out_json.write(json.into_raw()) };
        Ok(())
    })
}

/// Releases a string the library gave the caller to own (`lipsync_recogniser_cepstral_mean`'s
/// `*out_json`). NULL is a no-op. Any thread.
///
/// # Safety
/// `string` is NULL or a string from `lipsync_recogniser_cepstral_mean`, unmodified (its length
/// is found again by its NUL: a NUL written into it frees the wrong size) and not freed
/// before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_string_free(string: *mut c_char) {
    let _status = ffi_guard!("lipsync_string_free", {
        if !string.is_null() {
            // SAFETY: by the caller's contract it came from `CString::into_raw` in
            // `lipsync_recogniser_cepstral_mean` and is freed once.
            drop(unsafe { std::ffi::CString::from_raw(string) });
        }
        Ok(())
    });
}

/// The text session's input, or why there is none.
#[cfg(feature = "pocketsphinx")]
fn text_input(h: &Handle) -> Result<&crate::align::live::TextInput, Failure> {
    h.check_poison()?;
    match &h.source {
        Source::Text(_, input) => Ok(input),
        _ => Err(NOT_TEXT),
    }
}

#[cfg(feature = "pocketsphinx")]
fn text_failure(e: crate::align::live::LiveAlignError) -> Failure {
    use crate::align::live::LiveAlignError;
    let status = match e {
        LiveAlignError::Stopped => lipsync_status::Poisoned,
        _ => lipsync_status::InvalidArgument,
    };
    Failure::new(status, e.to_string())
}

/// Pushes a line of text (UTF-8, as dialogue writes it) to a `lipsync_session_new_live_text`
/// session.
///
/// # Safety
/// `session` is NULL or a live handle; `text` is NULL or a NUL-terminated string; `out_id` is
/// NULL or valid for writing one `uint64_t`.
unsafe fn push_text(
    session: *const lipsync_session,
    text: *const c_char,
    start_s: Option<f64>,
    out_id: *mut u64,
) -> Result<(), Failure> {
    // SAFETY: NULL or a live handle by the caller's contract.
    let h = unsafe { handle(session, cstr!("push_text: session is NULL"))? };
    try_non_null!(text, "push_text: text");
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    let text = unsafe { utf8(text, "text")? };
    #[cfg(feature = "pocketsphinx")]
    {
        let input = text_input(h)?;
        let id = match start_s {
            Some(t) => input.push_text_at(text, t),
            None => input.push_text(text),
        }
        .map_err(text_failure)?;
        if !out_id.is_null() {
            // SAFETY: non-NULL and valid for a write by the caller's contract.
            unsafe { out_id.write(id) };
        }
        Ok(())
    }
    #[cfg(not(feature = "pocketsphinx"))]
    {
        let _ = (h, text, start_s, out_id);
        Err(NOT_TEXT)
    }
}

/// A line that starts now, at the audio pushed so far: give it when the TTS starts speaking
/// it. The text is pronounced here (dictionary, then letter-to-sound rules for unknown words)
/// and aligned as its audio arrives; a line that starts while another is being aligned ends
/// that one. On success `*out_id` (when not NULL) gets the line's number.
///
/// Errors: NULL `session`/`text` → `LIPSYNC_STATUS_NULL_ARGUMENT`; not UTF-8, a text without
/// words, or a session not made by `lipsync_session_new_live_text` →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`; the aligner thread stopped (its decoder failed) →
/// `LIPSYNC_STATUS_POISONED`. Nothing is queued on failure.
///
/// Any thread, concurrently with every call but `free`. Not audio-thread safe (pronounces the
/// text and allocates). `text` is borrowed for the call.
///
/// # Safety
/// `session` is NULL or a live handle; `text` is NULL or a NUL-terminated string; `out_id` is
/// NULL or valid for writing one `uint64_t`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_push_text(
    session: *mut lipsync_session,
    text: *const c_char,
    out_id: *mut u64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_push_text", {
        // SAFETY: forwarded from the caller's contract.
        unsafe { push_text(session, text, None, out_id) }
    })
}

/// As `lipsync_session_push_text`, for a line whose audio starts at `start_s` on the audio
/// clock (seconds of audio pushed; `lipsync_session_audio_clock_s` gives the clock). The aligner
/// keeps 1 s of past audio, so a line given up to 1 s late is still aligned from its start; one
/// given early waits for its audio. A negative or non-finite `start_s` →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`. Threads and the rest as for `lipsync_session_push_text`.
///
/// # Safety
/// `session` is NULL or a live handle; `text` is NULL or a NUL-terminated string; `out_id` is
/// NULL or valid for writing one `uint64_t`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_push_text_at(
    session: *mut lipsync_session,
    text: *const c_char,
    start_s: f64,
    out_id: *mut u64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_push_text_at", {
        // SAFETY: forwarded from the caller's contract.
        unsafe { push_text(session, text, Some(start_s), out_id) }
    })
}

/// Barge-in for a `lipsync_session_new_live_text` session: the line being aligned and those
/// waiting are dropped, and the phonemes after `t_s` are cleared (the mouth relaxes from
/// wherever it is). A non-finite `t_s`, or a session of another kind →
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`; the aligner thread stopped → `LIPSYNC_STATUS_POISONED`.
/// Any thread, concurrently with every call but `free`; not audio-thread safe.
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_clear_text_after(
    session: *mut lipsync_session,
    t_s: f64,
) -> lipsync_status {
    ffi_guard!("lipsync_session_clear_text_after", {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe {
            handle(
                session,
                cstr!("lipsync_session_clear_text_after: session is NULL"),
            )?
        };
        #[cfg(feature = "pocketsphinx")]
        {
            text_input(h)?.clear_after(t_s).map_err(text_failure)
        }
        #[cfg(not(feature = "pocketsphinx"))]
        {
            let _ = (h, t_s);
            Err(NOT_TEXT)
        }
    })
}

/// Seconds of audio the decoder thread of a recogniser or live text session has decoded and
/// queued the phonemes of (0 for other sessions and for NULL). Live the decoder keeps up on
/// its own; a tool or test that pushes audio faster than real time waits until this is within
/// one step (50 ms by default) of what it pushed (the decoder takes whole steps, and a flush or a line's
/// start may end one early; `lipsync_session_flush_audio` decodes the rest).
/// Any thread, concurrently with everything but `free`; audio-thread safe (one atomic load).
///
/// # Safety
/// `session` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_decoded_s(session: *const lipsync_session) -> f64 {
    ffi_guard_or!("lipsync_session_decoded_s", 0.0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        let h = unsafe { handle(session, cstr!("lipsync_session_decoded_s: session is NULL"))? };
        Ok(h.source.decoded_s())
    })
}
