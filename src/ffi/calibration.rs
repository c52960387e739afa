//! Audio-only calibration over the C ABI: adapt the mouth-shape profiles to one speaker from
//! a few labelled takes, and hand back the JSON a session config takes as
//! `"audio_only_profiles"`.

use std::ffi::{c_char, CString};

use super::cast::{BoxCastPtr, Castable};
use super::result::{lipsync_status, Failure};
use super::session::{sample_slice, utf8};
use crate::audio_only::{AudioOnlyError, Profiles, PROFILED};
use crate::viseme::Viseme;

/// One calibration take: the speaker holding one mouth shape ("aaa", "eee", "ooo", "mmm",
/// "sss" …) for a second or two, as mono float samples.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct lipsync_calibration_take {
    /// The viseme said, in the paper's spelling, case-insensitive: one of `MMM AAA AHH Schwa
    /// EHH IEE OHH UUU FFF TH SSS SSH` (the profiled visemes).
    pub viseme: *const c_char,
    /// Mono samples at the call's `sample_rate`; may be NULL when `sample_count` is 0.
    pub samples: *const f32,
    /// Number of samples.
    pub sample_count: usize,
}

/// Calibrated audio-only profiles, made by `lipsync_audio_only_calibrate` and released with
/// `lipsync_profiles_free`. Opaque (no `repr(C)`, so cbindgen declares it without a body).
pub struct lipsync_profiles {
    _private: [u8; 0],
}

/// What a `lipsync_profiles` pointer really points to.
pub(crate) struct ProfilesHandle {
    json: CString,
}

impl Castable for lipsync_profiles {
    type RustType = ProfilesHandle;
}

impl BoxCastPtr for lipsync_profiles {}

fn calibration_failure(e: AudioOnlyError) -> Failure {
    Failure::new(lipsync_status::InvalidArgument, e.to_string())
}

/// Adapts the audio-only mode's mouth-shape profiles to one speaker from `take_count` takes
/// (each labelled whole with its viseme; a few seconds in all is enough), starting from
/// `base_profiles_json` (a previous calibration's JSON) or, when it is NULL, from the built-in
/// profiles. On success `*out` holds a new handle the caller owns and releases with
/// `lipsync_profiles_free`; `lipsync_profiles_json` gives the JSON to put in a session config
/// as `"audio_only_profiles"` (and to save for the player's next session). On failure `*out`
/// is untouched.
///
/// Errors: NULL `takes`, `out` or a take's `viseme`, or NULL `samples` with
/// `sample_count > 0`, give `LIPSYNC_STATUS_NULL_ARGUMENT`; `take_count == 0`, a viseme name
/// that is not profiled or not UTF-8, a sample rate outside 8000–192000 Hz, or takes without
/// speech give `LIPSYNC_STATUS_INVALID_ARGUMENT`; `base_profiles_json` that is not UTF-8 or not
/// valid profiles gives `LIPSYNC_STATUS_INVALID_CONFIG`. `lipsync_last_error` says which.
///
/// Any thread; takes about 50 ms for a few seconds of takes (measured): call it from a loading or worker
/// thread, never the audio thread. Deterministic: the same takes give the same profiles.
///
/// # Safety
/// `base_profiles_json` is NULL or a NUL-terminated string; `takes` is NULL or points to
/// `take_count` readable takes, each with a NUL-terminated `viseme` (or NULL) and `samples`
/// pointing to `sample_count` readable floats (or NULL); `out` is NULL or valid for writing one
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_audio_only_calibrate(
    base_profiles_json: *const c_char,
    takes: *const lipsync_calibration_take,
    take_count: usize,
    sample_rate: u32,
    out: *mut *mut lipsync_profiles,
) -> lipsync_status {
    ffi_guard!("lipsync_audio_only_calibrate", {
        try_non_null!(out, "lipsync_audio_only_calibrate: out");
        try_non_null!(takes, "lipsync_audio_only_calibrate: takes");
        if take_count == 0 {
            return Err(Failure::fixed(
                lipsync_status::InvalidArgument,
                c"lipsync_audio_only_calibrate: take_count is 0",
            ));
        }
        let base = if base_profiles_json.is_null() {
            Profiles::default()
        } else {
            // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
            let json = unsafe { utf8(base_profiles_json, "base_profiles_json") }
                .map_err(|f| f.with_status(lipsync_status::InvalidConfig))?;
            Profiles::from_json(json).map_err(|e| {
                Failure::new(lipsync_status::InvalidConfig, format!("base_profiles_json: {e}"))
            })?
        };
        // SAFETY: non-NULL and pointing to `take_count` takes by the caller's contract.
        let raw = unsafe { std::slice::from_raw_parts(takes, take_count) };
        let mut parsed: Vec<(Viseme, &[f32])> = Vec::with_capacity(take_count);
        for (i, take) in raw.iter().enumerate() {
            try_non_null!(take.viseme, "lipsync_audio_only_calibrate: a take's viseme");
            // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
            let name = unsafe { utf8(take.viseme, "a take's viseme")? };
            let viseme = Viseme::from_name(name)
                .filter(|v| PROFILED.contains(v))
                .ok_or_else(|| {
                    Failure::new(
                        lipsync_status::InvalidArgument,
                        format!(
                            "take {i}: {name:?} is not a profiled viseme (MMM AAA AHH Schwa EHH IEE OHH UUU FFF TH SSS SSH)"
                        ),
                    )
                })?;
            // SAFETY: NULL or pointing to `sample_count` floats by the caller's contract.
            let samples = unsafe {
                sample_slice(
                    take.samples,
                    take.sample_count,
                    format_args!("take {i}'s samples"),
                )?
            };
            parsed.push((viseme, samples));
        }
        let calibrated = base
            .calibrate_takes(&parsed, sample_rate)
            .map_err(calibration_failure)?;
        let json = CString::new(calibrated.to_json()).map_err(|_| {
            Failure::fixed(
                lipsync_status::Panic,
                c"lipsync_audio_only_calibrate: profiles JSON with a NUL",
            )
        })?;
        let ptr = lipsync_profiles::to_mut_ptr(ProfilesHandle { json });
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; it is
        // written only now that everything has succeeded.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

/// The profiles' JSON (UTF-8, NUL-terminated, about 350 KB), owned by `profiles` and valid
/// until `lipsync_profiles_free`; NULL for NULL. Splice it into a session config as the value
/// of `"audio_only_profiles"`. Any thread.
///
/// # Safety
/// `profiles` is NULL or a live handle from `lipsync_audio_only_calibrate`.
#[no_mangle]
pub unsafe extern "C" fn lipsync_profiles_json(profiles: *const lipsync_profiles) -> *const c_char {
    ffi_guard_or!("lipsync_profiles_json", std::ptr::null(), {
        // SAFETY: NULL or a live handle by the caller's contract.
        Ok(unsafe { lipsync_profiles::as_ref(profiles) }.map_or(std::ptr::null(), |p| p.json.as_ptr()))
    })
}

/// Releases profiles made by `lipsync_audio_only_calibrate`, and their JSON string. NULL is a
/// no-op. Any thread.
///
/// # Safety
/// `profiles` is NULL or a handle from `lipsync_audio_only_calibrate` not freed before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_profiles_free(profiles: *mut lipsync_profiles) {
    let _status = ffi_guard!("lipsync_profiles_free", {
        // SAFETY: NULL or a live handle, freed once, by the caller's contract.
        unsafe { lipsync_profiles::free(profiles) };
        Ok(())
    });
}
