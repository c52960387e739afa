//! Forced alignment over the C ABI (`lipsync::align`, feature `pocketsphinx`): audio plus its
//! text → phonemes with times, ready for `lipsync_session_push_phonemes`. The exports exist in
//! every build so the header does not depend on features; without the feature,
//! `lipsync_aligner_new` fails with `LIPSYNC_STATUS_INVALID_CONFIG` saying so.

use std::ffi::{c_char, CString};

use super::cast::{BoxCastPtr, Castable};
use super::result::{lipsync_status, Failure};
use super::session::{lipsync_phoneme, sample_slice, utf8};

/// A forced aligner: the pronouncing dictionary and a PocketSphinx decoder. Made by
/// `lipsync_aligner_new`, released by `lipsync_aligner_free`. One alignment at a time: a second
/// thread calling `lipsync_aligner_align` while one runs gets `LIPSYNC_STATUS_BUSY` (make one
/// aligner per thread to align in parallel). Opaque.
pub struct lipsync_aligner {
    _private: [u8; 0],
}

/// The result of `lipsync_aligner_align`: the phonemes of the text with their times, owned by
/// this handle until `lipsync_alignment_free`. Read-only, so any thread may read it. Opaque.
pub struct lipsync_alignment {
    _private: [u8; 0],
}

/// What a `lipsync_aligner` pointer really points to.
pub(crate) struct AlignerHandle {
    #[cfg(feature = "pocketsphinx")]
    aligner: std::sync::Mutex<crate::align::Aligner>,
}

/// What a `lipsync_alignment` pointer really points to. `phonemes[i].symbol` points into
/// `symbols[i]` (a `CString`'s heap buffer, which does not move with the vector).
pub(crate) struct AlignmentHandle {
    #[expect(dead_code, reason = "never read: owns the strings `phonemes` points into")]
    symbols: Vec<CString>,
    phonemes: Vec<lipsync_phoneme>,
    unknown_words: usize,
}

impl Castable for lipsync_aligner {
    type RustType = AlignerHandle;
}
impl BoxCastPtr for lipsync_aligner {}
impl Castable for lipsync_alignment {
    type RustType = AlignmentHandle;
}
impl BoxCastPtr for lipsync_alignment {}

#[cfg(feature = "pocketsphinx")]
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct AlignerConfigDto {
    model_dir: Option<String>,
    dictionary: Option<String>,
    frame_rate: Option<u32>,
}

#[cfg(feature = "pocketsphinx")]
fn make_aligner(json: &str) -> Result<AlignerHandle, Failure> {
    use crate::align::{Aligner, AlignerConfig};
    let dto: AlignerConfigDto = serde_json::from_str(json)
        .map_err(|e| Failure::new(lipsync_status::InvalidConfig, format!("aligner config: {e}")))?;
    let mut config = AlignerConfig::default();
    if let Some(d) = dto.model_dir {
        config.model_dir = d.into();
    }
    config.dictionary = dto.dictionary.map(Into::into);
    if let Some(f) = dto.frame_rate {
        config.frame_rate = f;
    }
    let aligner =
        Aligner::new(&config).map_err(|e| Failure::new(lipsync_status::InvalidConfig, e.to_string()))?;
    Ok(AlignerHandle {
        aligner: std::sync::Mutex::new(aligner),
    })
}

#[cfg(not(feature = "pocketsphinx"))]
fn make_aligner(_json: &str) -> Result<AlignerHandle, Failure> {
    Err(Failure::fixed(
        lipsync_status::InvalidConfig,
        c"lipsync_aligner_new: this library was built without the `pocketsphinx` feature",
    ))
}

/// Makes an aligner. `config_json` is NULL or `"{}"` for the defaults, or an object with any of
/// `"model_dir"` (the PocketSphinx model directory holding `en-us/` and `cmudict-en-us.dict`;
/// default `/usr/share/pocketsphinx/model/en-us`, Debian `pocketsphinx-en-us`), `"dictionary"`
/// (a CMU-format pronouncing dictionary; default `model_dir/cmudict-en-us.dict`) and
/// `"frame_rate"` (feature frames per second, 50–400; default 100). On success `*out` holds a
/// handle the caller owns and releases with `lipsync_aligner_free`; on failure it is untouched.
///
/// Errors: NULL `out` gives `LIPSYNC_STATUS_NULL_ARGUMENT`; bad JSON, an unknown key, a missing
/// model or dictionary, or a library built without the `pocketsphinx` feature give
/// `LIPSYNC_STATUS_INVALID_CONFIG` (`lipsync_last_error` says which).
///
/// Any thread; loads the 3 MB dictionary (about 0.1 s): a loading thread, never the audio
/// thread.
///
/// # Safety
/// `config_json` is NULL or a NUL-terminated string; `out` is NULL or valid for writing one
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_aligner_new(
    config_json: *const c_char,
    out: *mut *mut lipsync_aligner,
) -> lipsync_status {
    ffi_guard!("lipsync_aligner_new", {
        try_non_null!(out, "lipsync_aligner_new: out");
        let json = if config_json.is_null() {
            "{}"
        } else {
            // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
            unsafe { utf8(config_json, "config_json") }
                .map_err(|f| f.with_status(lipsync_status::InvalidConfig))?
        };
        let handle = make_aligner(json)?;
        let ptr = lipsync_aligner::to_mut_ptr(handle);
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; written
        // only on success.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

/// Aligns `text` (UTF-8, as a game's dialogue writes it: punctuation, numbers and contractions
/// are read as spoken) to `frame_count` mono float samples at `sample_rate` (8000–192000 Hz).
/// On success `*out` holds a new `lipsync_alignment` the caller owns and releases with
/// `lipsync_alignment_free`; on failure it is untouched. Words missing from the dictionary are
/// pronounced by rule and counted (`lipsync_alignment_unknown_word_count`), never dropped.
///
/// Errors: NULL `aligner`, `text`, `out`, or NULL `samples` with `frame_count > 0`, give
/// `LIPSYNC_STATUS_NULL_ARGUMENT`; text without words or not UTF-8, unusable audio (empty,
/// a bad rate, shorter than the text needs) or a text that cannot be fitted to the audio give
/// `LIPSYNC_STATUS_INVALID_ARGUMENT`; a model that fails to load gives
/// `LIPSYNC_STATUS_INVALID_CONFIG`; another thread aligning with the same aligner gives
/// `LIPSYNC_STATUS_BUSY`.
///
/// Any thread (one at a time per aligner); decodes the whole clip, about 1/40 of its duration
/// here: a loading or worker thread, never the audio thread.
///
/// # Safety
/// `aligner` is NULL or a live handle from `lipsync_aligner_new`; `samples` is NULL or points
/// to `frame_count` readable floats; `text` is NULL or NUL-terminated; `out` is NULL or valid for
/// writing one pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_aligner_align(
    aligner: *const lipsync_aligner,
    samples: *const f32,
    frame_count: usize,
    sample_rate: u32,
    text: *const c_char,
    out: *mut *mut lipsync_alignment,
) -> lipsync_status {
    ffi_guard!("lipsync_aligner_align", {
        try_non_null!(out, "lipsync_aligner_align: out");
        try_non_null!(text, "lipsync_aligner_align: text");
        // SAFETY: NULL or a live handle by the caller's contract.
        let handle = unsafe { lipsync_aligner::as_ref(aligner) }.ok_or(Failure::fixed(
            lipsync_status::NullArgument,
            c"lipsync_aligner_align: aligner is NULL",
        ))?;
        // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
        let text = unsafe { utf8(text, "text")? };
        // SAFETY: NULL or pointing to `frame_count` floats by the caller's contract.
        let samples = unsafe { sample_slice(samples, frame_count, "samples")? };
        let result = align(handle, samples, sample_rate, text)?;
        let ptr = lipsync_alignment::to_mut_ptr(result);
        // SAFETY: `out` is non-NULL and valid for a write; written only on success.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

#[cfg(feature = "pocketsphinx")]
fn align(handle: &AlignerHandle, samples: &[f32], rate: u32, text: &str) -> Result<AlignmentHandle, Failure> {
    use crate::align::AlignError;
    use crate::formats::Label;
    let mut aligner = match handle.aligner.try_lock() {
        Ok(a) => a,
        Err(std::sync::TryLockError::WouldBlock) => {
            return Err(Failure::fixed(
                lipsync_status::Busy,
                c"lipsync_aligner_align: another thread is aligning with this aligner",
            ))
        }
        Err(std::sync::TryLockError::Poisoned(_)) => {
            return Err(Failure::fixed(
                lipsync_status::Poisoned,
                c"lipsync_aligner_align: an earlier call panicked",
            ))
        }
    };
    let a = aligner.align(samples, rate, text).map_err(|e| {
        let status = match e {
            AlignError::Dictionary(_) | AlignError::Decoder(_) | AlignError::Config(_) => {
                lipsync_status::InvalidConfig
            }
            _ => lipsync_status::InvalidArgument,
        };
        Failure::new(status, e.to_string())
    })?;
    let track = a.to_track();
    let mut symbols = Vec::with_capacity(track.items.len());
    let mut times = Vec::with_capacity(track.items.len());
    for it in &track.items {
        let s = match &it.label {
            Label::Phoneme { symbol, .. } => symbol.as_str(),
            _ => "sil",
        };
        symbols.push(CString::new(s).map_err(|_| Failure::fixed(lipsync_status::Panic, c"NUL in a phone"))?);
        times.push((it.start_s, it.end_s));
    }
    let phonemes = symbols
        .iter()
        .zip(times)
        .map(|(s, (start_s, end_s))| lipsync_phoneme {
            symbol: s.as_ptr(),
            start_s,
            end_s,
        })
        .collect();
    Ok(AlignmentHandle {
        symbols,
        phonemes,
        unknown_words: a.unknown_words().count(),
    })
}

#[cfg(not(feature = "pocketsphinx"))]
fn align(_: &AlignerHandle, _: &[f32], _: u32, _: &str) -> Result<AlignmentHandle, Failure> {
    Err(Failure::fixed(
        lipsync_status::InvalidConfig,
        c"lipsync_aligner_align: this library was built without the `pocketsphinx` feature",
    ))
}

/// The number of entries of `lipsync_alignment_phonemes` (0 for NULL). Any thread.
///
/// # Safety
/// `alignment` is NULL or a live handle from `lipsync_aligner_align`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_alignment_phoneme_count(alignment: *const lipsync_alignment) -> usize {
    ffi_guard_or!("lipsync_alignment_phoneme_count", 0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        Ok(unsafe { lipsync_alignment::as_ref(alignment) }.map_or(0, |a| a.phonemes.len()))
    })
}

/// The aligned phonemes in time order, tiling the audio from 0 to its end: ARPAbet with stress
/// digits (`"HH"`, `"AO1"`), pauses as `"sil"`, times in seconds from the start of the audio
/// given. The array and its strings belong to `alignment` and stay valid until
/// `lipsync_alignment_free`; pass them straight to `lipsync_session_push_phonemes` (adding the
/// line's start time on the session's clock). NULL for NULL. Any thread.
///
/// # Safety
/// `alignment` is NULL or a live handle from `lipsync_aligner_align`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_alignment_phonemes(
    alignment: *const lipsync_alignment,
) -> *const lipsync_phoneme {
    ffi_guard_or!("lipsync_alignment_phonemes", std::ptr::null(), {
        // SAFETY: NULL or a live handle by the caller's contract.
        Ok(unsafe { lipsync_alignment::as_ref(alignment) }.map_or(std::ptr::null(), |a| a.phonemes.as_ptr()))
    })
}

/// How many words of the text were not in the pronouncing dictionary (pronounced from a stem
/// or by letter-to-sound rules instead); 0 for NULL. Any thread.
///
/// # Safety
/// `alignment` is NULL or a live handle from `lipsync_aligner_align`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_alignment_unknown_word_count(alignment: *const lipsync_alignment) -> usize {
    ffi_guard_or!("lipsync_alignment_unknown_word_count", 0, {
        // SAFETY: NULL or a live handle by the caller's contract.
        Ok(unsafe { lipsync_alignment::as_ref(alignment) }.map_or(0, |a| a.unknown_words))
    })
}

/// Releases an alignment and its strings. NULL is a no-op. Any thread, once nothing reads it.
///
/// # Safety
/// `alignment` is NULL or a handle from `lipsync_aligner_align` not freed before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_alignment_free(alignment: *mut lipsync_alignment) {
    let _status = ffi_guard!("lipsync_alignment_free", {
        // SAFETY: NULL or a live handle, freed once, by the caller's contract.
        unsafe { lipsync_alignment::free(alignment) };
        Ok(())
    });
}

/// Releases an aligner. NULL is a no-op. Any thread, once no other call uses it.
///
/// # Safety
/// `aligner` is NULL or a handle from `lipsync_aligner_new` not freed before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_aligner_free(aligner: *mut lipsync_aligner) {
    let _status = ffi_guard!("lipsync_aligner_free", {
        // SAFETY: NULL or a live handle, freed once, by the caller's contract.
        unsafe { lipsync_aligner::free(aligner) };
        Ok(())
    });
}
