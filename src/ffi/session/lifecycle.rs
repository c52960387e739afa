//! Making and freeing a session handle.

use std::ffi::c_char;

use super::{lipsync_session, utf8, Handle};
use crate::ffi::cast::BoxCastPtr;
use crate::ffi::decoded::{AudioHalf, Source};
use crate::ffi::result::{lipsync_status, Failure};
use crate::stream::Session;

/// Makes a session from a JSON configuration and writes it to `*out`.
///
/// `config_json` is NULL, `""` or `"{}"` for the defaults, or a JSON object with any of these
/// keys (an unknown key or a bad value is `LIPSYNC_STATUS_INVALID_CONFIG`, and
/// `lipsync_last_error()` names the key):
///
/// | key | default | meaning |
/// |---|---|---|
/// | `sample_rate` | 48000 | input sample rate, Hz (8000–192000) |
/// | `channels` | 1 | interleaved channels per frame of `push_audio` input (1–64; downmixed) |
/// | `rig` | `"arkit"` | a preset name (`paper`, `arkit`, `oculus`, `rpm`, `vrm`, `rhubarb`, `preston-blair`) or an inline mapping `{"name", "channels", "map": {"AAA": [["jawOpen", 0.7]], …}}` |
/// | `voice` | `"auto"` | `auto`, `male`, `female`, `child`, or `{"f0_mean_hz", "f0_low_hz", "f0_high_hz", "rms_mean_db", "rms_low_db", "rms_high_db", "prior_weight_s"}` |
/// | `alphabet` | `"auto"` | phoneme alphabet: `auto` (detected), `arpabet`, `sampa`, `ipa` |
/// | `unknown_symbols` | `"error"` | an unknown phoneme is refused (`error`) or becomes a pause (`rest`) |
/// | `stats_window_s` | 6 | seconds of voiced speech in the running pitch/intensity statistics (0.1–3600) |
/// | `history_s` | 10 | seconds of analysis and phonemes kept behind the newest audio (1–600) |
/// | `ring_s` | 1 | seconds of audio the ring holds between `sample`/`update` calls (0.05–30) |
/// | `max_phonemes` | 8192 | phonemes held or queued at once: all ahead of the sampling time plus `history_s` behind it (a 10-minute line fits); a push that does not fit is refused whole with `LIPSYNC_STATUS_QUEUE_FULL`, and nothing queued is ever dropped (16–1000000) |
/// | `fmin_hz`, `fmax_hz` | 55, 600 | F0 search range, Hz |
/// | `weights` | `{"w_min": 0.45, "w_neutral": 0.75, "w_max": 1.0}` | Eq. 1–2 articulation weights, `0 ≤ w_min ≤ w_neutral ≤ w_max ≤ 1` |
/// | `coarticulation` | see below | the coarticulation model |
///
/// `coarticulation` keys (seconds unless noted): `onset_s` 0.12, `offset_s` 0.12,
/// `lip_heavy_onset_s` 0.15, `lip_heavy_offset_s` 0.15, `apex_fraction` 0.75,
/// `influence` `{"vv": 0.8, "vc": 0.4, "cc": 0.2, "cv": 0.4}`, `fast_speech` `"auto"`
/// (`always`, `never`), `fast_rate` 12 (phonemes/s), `rate_window_s` 2, `reduction_threshold_s`
/// 0.03, `stress_gain` 1.15, `pause_min_s` 0.1, `tongue_only_lip_share` 0.6, `curve` `"paper"`
/// (`smooth`), `rules` `{"bilabial_closure", "labiodental_contact", "stressed_vowels",
/// "pause_relax", "merge_duplicates", "tongue_only_neighbours", "fast_speech_reduction",
/// "jaw_lip"}` (all `true`).
///
/// Every buffer the session will need is allocated here. On success `*out` holds a new handle
/// the caller owns and releases with `lipsync_session_free`; on failure `*out` is untouched.
/// `config_json` is borrowed for the call only. NULL `out` gives
/// `LIPSYNC_STATUS_NULL_ARGUMENT`; text that is not UTF-8 `LIPSYNC_STATUS_INVALID_ARGUMENT`; a
/// rig channel name containing NUL (`\u0000` in the JSON), which a C string cannot hold,
/// `LIPSYNC_STATUS_INVALID_CONFIG` naming the channel.
/// Any thread; not audio-thread safe (allocates).
///
/// # Safety
/// `config_json` is NULL or a NUL-terminated string; `out` is NULL or valid for writing one
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_new(
    config_json: *const c_char,
    out: *mut *mut lipsync_session,
) -> lipsync_status {
    ffi_guard!("lipsync_session_new", {
        try_non_null!(out, "lipsync_session_new: out");
        let json = if config_json.is_null() {
            ""
        } else {
            // SAFETY: non-NULL, and NUL-terminated by the caller's contract.
            unsafe { utf8(config_json, "config_json")? }
        };
        let (session, audio) = Session::from_json(json)
            .map_err(|e| Failure::new(lipsync_status::InvalidConfig, e.to_string()))?;
        let handle = Handle::new(session, AudioHalf::Plain(audio), Source::Caller)?;
        let ptr = lipsync_session::to_mut_ptr(handle);
        // SAFETY: `out` is non-NULL and valid for a write by the caller's contract; it is
        // written only now that everything has succeeded.
        unsafe { out.write(ptr) };
        Ok(())
    })
}

/// Releases a session and everything it owns, including the strings `channel_name` returned.
/// NULL is a no-op. Call it only when no other call on the handle is running or will start
/// (join the audio and phoneme threads first). Not audio-thread safe (frees memory).
///
/// # Safety
/// `session` is NULL or a handle from `lipsync_session_new` not freed before.
#[no_mangle]
pub unsafe extern "C" fn lipsync_session_free(session: *mut lipsync_session) {
    let _status = ffi_guard!("lipsync_session_free", {
        // SAFETY: NULL or a live handle from `lipsync_session_new` that no other call uses,
        // freed once, by the caller's contract.
        unsafe { lipsync_session::free(session) };
        Ok(())
    });
}
