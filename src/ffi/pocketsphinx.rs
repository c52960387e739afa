//! A minimal safe binding of the PocketSphinx C API (feature `pocketsphinx`), used by
//! [`crate::recognise`]: a phone decoder (allphone search) fed 16-bit audio, whose current
//! best phone segmentation can be read at any time.
//!
//! Links the system library: Debian `libpocketsphinx-dev` (PocketSphinx 5prealpha, with
//! sphinxbase) and its model, `pocketsphinx-en-us`. The calls used (`ps_args`, `ps_init`,
//! `ps_start_utt`, `ps_process_raw`, `ps_end_utt`, `ps_seg_iter`/`_next`/`_word`/`_frames`,
//! `ps_free`, `cmd_ln_parse_r`, `cmd_ln_free_r`, `err_set_logfp`; for [`crate::align`]'s
//! forced alignment `ps_add_word`, `ps_set_jsgf_string`, `ps_set_search`, `ps_get_config`,
//! `cmd_ln_set_float_r`; for the recogniser's cepstral mean `ps_get_feat` and
//! `cmn_live_update`) exist with the same signatures in 5prealpha; 5.x renamed the
//! configuration calls (`ps_config_*`), so this binding targets the Debian library. The
//! cepstral mean is reached through two of sphinxbase's public structs, whose leading fields
//! are mirrored here (`FeatPrefix`, `Cmn`: `feat.h` and `cmn.h` of 5prealpha), so the
//! binding also depends on their layout; a feature computer whose cepstra are not
//! [`CEPSTRA`] long is not touched.
//!
//! Every `unsafe` of the crate lives under `src/ffi/`; the rest of the crate sees only
//! [`Decoder`].

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt;

// The library's handles are opaque: `ps_decoder_t`, `cmd_ln_t`, `arg_t` and `ps_seg_t` are all
// passed as `void` pointers here. The two `repr(C)` mirrors below are private and named by no
// export, so cbindgen does not put them into the header.

#[link(name = "pocketsphinx")]
#[link(name = "sphinxbase")]
extern "C" {
    fn ps_args() -> *const c_void;
    fn ps_init(config: *mut c_void) -> *mut c_void;
    fn ps_free(ps: *mut c_void) -> c_int;
    fn ps_start_utt(ps: *mut c_void) -> c_int;
    fn ps_process_raw(
        ps: *mut c_void,
        data: *const i16,
        n_samples: usize,
        no_search: c_int,
        full_utt: c_int,
    ) -> c_int;
    fn ps_end_utt(ps: *mut c_void) -> c_int;
    fn ps_add_word(ps: *mut c_void, word: *const c_char, phones: *const c_char, update: c_int) -> c_int;
    fn ps_set_jsgf_string(ps: *mut c_void, name: *const c_char, jsgf: *const c_char) -> c_int;
    fn ps_set_search(ps: *mut c_void, name: *const c_char) -> c_int;
    fn ps_set_allphone_file(ps: *mut c_void, name: *const c_char, path: *const c_char) -> c_int;
    fn ps_seg_iter(ps: *mut c_void) -> *mut c_void;
    fn ps_seg_next(seg: *mut c_void) -> *mut c_void;
    fn ps_seg_word(seg: *mut c_void) -> *const c_char;
    fn ps_seg_frames(seg: *mut c_void, out_sf: *mut c_int, out_ef: *mut c_int);
    fn cmd_ln_parse_r(
        inout: *mut c_void,
        defn: *const c_void,
        argc: i32,
        argv: *mut *mut c_char,
        strict: i32,
    ) -> *mut c_void;
    fn cmd_ln_free_r(cmdln: *mut c_void) -> c_int;
    fn ps_get_config(ps: *mut c_void) -> *mut c_void;
    fn cmd_ln_set_float_r(cmdln: *mut c_void, name: *const c_char, fv: f64);
    fn err_set_logfp(stream: *mut c_void);
    fn ps_get_feat(ps: *mut c_void) -> *mut FeatPrefix;
    fn cmn_live_update(cmn: *mut Cmn);
}

/// The leading fields of sphinxbase 5prealpha's `feat_t` (`sphinxbase/feat.h`), up to the
/// cepstral-mean state: only `cmn_struct` is read.
#[repr(C)]
struct FeatPrefix {
    refcount: c_int,
    name: *mut c_char,
    cepsize: i32,
    n_stream: i32,
    stream_len: *mut u32,
    window_size: i32,
    n_sv: i32,
    sv_len: *mut u32,
    subvecs: *mut *mut i32,
    sv_buf: *mut f32,
    sv_dim: i32,
    cmn: c_int,
    varnorm: i32,
    agc: c_int,
    compute_feat: *mut c_void,
    cmn_struct: *mut Cmn,
}

/// sphinxbase's `cmn_t` (`sphinxbase/cmn.h`; `mfcc_t` is `float` in the Debian build).
#[repr(C)]
struct Cmn {
    cmn_mean: *mut f32,
    cmn_var: *mut f32,
    sum: *mut f32,
    nframe: i32,
    veclen: i32,
}

/// Cepstra per frame of the en-us model (`-ncep`): the live mean's length.
pub const CEPSTRA: usize = 13;

/// Why the decoder could not be made or refused a call.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DecoderError {
    /// An argument holds a NUL byte.
    Nul(String),
    /// `cmd_ln_parse_r` refused the arguments (an unknown flag or bad value).
    Arguments(String),
    /// `ps_init` failed: usually a model path that does not exist.
    Init(String),
    /// A decoding call returned an error code.
    Call(&'static str, i32),
}

impl fmt::Display for DecoderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecoderError::Nul(a) => write!(f, "pocketsphinx argument holds a NUL byte: {a:?}"),
            DecoderError::Arguments(a) => write!(f, "pocketsphinx refused the arguments {a}"),
            DecoderError::Init(a) => write!(
                f,
                "pocketsphinx could not start with {a} (is Debian `pocketsphinx-en-us` installed?)"
            ),
            DecoderError::Call(call, code) => write!(f, "pocketsphinx {call} returned {code}"),
        }
    }
}

impl std::error::Error for DecoderError {}

/// One decoded segment: a phone (or `SIL`, or a noise phone such as `+NSN+`) over frames
/// `start..=end` (10 ms frames at the default frame rate) of the current utterance.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Segment {
    /// The phone as the model's phone set spells it (CMU ARPAbet without stress: `AH`, `M`).
    pub phone: String,
    /// First frame.
    pub start: i32,
    /// Last frame (inclusive).
    pub end: i32,
}

/// A PocketSphinx decoder. Allocates and decodes: run it on a worker thread, never the audio
/// thread. `Send` (the library keeps no thread-local state per decoder), not `Sync`.
pub struct Decoder {
    ps: *mut c_void,
    in_utt: bool,
}

// SAFETY: a `c_void` is a heap object owned by this value alone; PocketSphinx has no
// thread affinity, so moving it to another thread is sound. `&self` methods do not exist for
// the C calls, so no two threads can use it at once.
unsafe impl Send for Decoder {}

impl fmt::Debug for Decoder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Decoder")
            .field("in_utt", &self.in_utt)
            .finish_non_exhaustive()
    }
}

impl Decoder {
    /// Makes a decoder from command-line style arguments (`[("-hmm", dir), ("-allphone",
    /// lm), ("-lw", "2")]`). PocketSphinx's log output is switched off (process-wide).
    ///
    /// # Errors
    /// [`DecoderError`] when an argument is refused or the model cannot be loaded.
    pub fn new(args: &[(&str, &str)]) -> Result<Decoder, DecoderError> {
        let shown = format!("{args:?}");
        let mut owned: Vec<CString> = Vec::with_capacity(args.len() * 2);
        for (k, v) in args {
            for s in [k, v] {
                owned.push(CString::new(*s).map_err(|_| DecoderError::Nul(s.to_string()))?);
            }
        }
        let mut argv: Vec<*mut c_char> = owned.iter().map(|s| s.as_ptr().cast_mut()).collect();
        // SAFETY: NULL is the documented way to disable logging.
        unsafe { err_set_logfp(std::ptr::null_mut()) };
        // SAFETY: `argv` holds `argc` valid NUL-terminated strings that outlive the call
        // (`cmd_ln_parse_r` copies what it keeps); `ps_args()` is a static definition table.
        let config = unsafe {
            cmd_ln_parse_r(
                std::ptr::null_mut(),
                ps_args(),
                argv.len() as i32,
                argv.as_mut_ptr(),
                1,
            )
        };
        if config.is_null() {
            return Err(DecoderError::Arguments(shown));
        }
        // SAFETY: `config` is a valid configuration; `ps_init` retains it on success.
        let ps = unsafe { ps_init(config) };
        // SAFETY: drops our reference to `config` (the decoder holds its own).
        unsafe { cmd_ln_free_r(config) };
        if ps.is_null() {
            return Err(DecoderError::Init(shown));
        }
        Ok(Decoder { ps, in_utt: false })
    }

    /// Starts an utterance (frame numbers restart at 0).
    ///
    /// # Errors
    /// [`DecoderError::Call`] if the library refuses.
    pub fn start_utt(&mut self) -> Result<(), DecoderError> {
        // SAFETY: `self.ps` is a live decoder.
        let r = unsafe { ps_start_utt(self.ps) };
        if r < 0 {
            return Err(DecoderError::Call("ps_start_utt", r));
        }
        self.in_utt = true;
        Ok(())
    }

    /// Decodes `samples` (16-bit mono at the configured `-samprate`); returns the frames
    /// searched.
    ///
    /// # Errors
    /// [`DecoderError::Call`] if no utterance is open or the library refuses.
    pub fn process(&mut self, samples: &[i16]) -> Result<i32, DecoderError> {
        if !self.in_utt {
            return Err(DecoderError::Call("ps_process_raw (no utterance)", -1));
        }
        // SAFETY: `samples` is a valid slice of `len` i16 for the duration of the call.
        let r = unsafe { ps_process_raw(self.ps, samples.as_ptr(), samples.len(), 0, 0) };
        if r < 0 {
            return Err(DecoderError::Call("ps_process_raw", r));
        }
        Ok(r)
    }

    /// Adds `word` with the pronunciation `phones` (space-separated phones of the model) to
    /// the dictionary, or replaces its pronunciation. Searches made afterwards see it.
    ///
    /// # Errors
    /// [`DecoderError::Nul`] for a NUL byte, [`DecoderError::Call`] when the library refuses
    /// (a phone the model does not have).
    pub fn add_word(&mut self, word: &str, phones: &str) -> Result<(), DecoderError> {
        let w = CString::new(word).map_err(|_| DecoderError::Nul(word.to_string()))?;
        let p = CString::new(phones).map_err(|_| DecoderError::Nul(phones.to_string()))?;
        // SAFETY: live decoder; both strings are NUL-terminated and outlive the call (the
        // library copies them).
        let r = unsafe { ps_add_word(self.ps, w.as_ptr(), p.as_ptr(), 1) };
        if r < 0 {
            return Err(DecoderError::Call("ps_add_word", r));
        }
        Ok(())
    }

    /// Parses the JSGF grammar `jsgf` into a finite-state grammar search called `name`
    /// (replacing one of that name) and makes it the active search. Every word of the grammar
    /// must be in the dictionary. Not during an utterance.
    ///
    /// # Errors
    /// [`DecoderError::Nul`] for a NUL byte, [`DecoderError::Call`] when the grammar does not
    /// parse, names a word the dictionary lacks, or an utterance is open.
    pub fn set_jsgf_search(&mut self, name: &str, jsgf: &str) -> Result<(), DecoderError> {
        if self.in_utt {
            return Err(DecoderError::Call("ps_set_jsgf_string (utterance open)", -1));
        }
        let n = CString::new(name).map_err(|_| DecoderError::Nul(name.to_string()))?;
        let g = CString::new(jsgf).map_err(|_| DecoderError::Nul("grammar".to_string()))?;
        // SAFETY: live decoder, NUL-terminated strings that outlive the call (the grammar is
        // parsed and compiled inside it).
        let r = unsafe { ps_set_jsgf_string(self.ps, n.as_ptr(), g.as_ptr()) };
        if r < 0 {
            return Err(DecoderError::Call("ps_set_jsgf_string", r));
        }
        // SAFETY: as above; `name` was just added as a search.
        let r = unsafe { ps_set_search(self.ps, n.as_ptr()) };
        if r < 0 {
            return Err(DecoderError::Call("ps_set_search", r));
        }
        Ok(())
    }

    /// Sets the pruning beams (`-beam`, `-pbeam`, `-wbeam`: probabilities in (0, 1], e.g.
    /// `1e-80`) that searches made afterwards use ([`Decoder::set_jsgf_search`] reads them when
    /// it builds its search; the active search keeps its own). The model stays loaded, so one
    /// decoder can search with several beams. Not during an utterance.
    ///
    /// # Errors
    /// [`DecoderError::Call`] for a beam outside (0, 1] or an open utterance.
    pub fn set_beams(&mut self, hmm: f64, phone: f64, word: f64) -> Result<(), DecoderError> {
        if self.in_utt {
            return Err(DecoderError::Call("cmd_ln_set_float_r (utterance open)", -1));
        }
        if ![hmm, phone, word].iter().all(|b| *b > 0.0 && *b <= 1.0) {
            return Err(DecoderError::Call("cmd_ln_set_float_r (beam outside (0, 1])", -1));
        }
        // SAFETY: live decoder; `ps_get_config` returns its own configuration (not a new
        // reference), valid while the decoder lives.
        let config = unsafe { ps_get_config(self.ps) };
        if config.is_null() {
            return Err(DecoderError::Call("ps_get_config", -1));
        }
        for (name, value) in [(c"-beam", hmm), (c"-pbeam", phone), (c"-wbeam", word)] {
            // SAFETY: `config` is live; each name is a static NUL-terminated string of a
            // floating-point argument that `ps_args()` defines, so the call stores the value.
            unsafe { cmd_ln_set_float_r(config, name.as_ptr(), value) };
        }
        Ok(())
    }

    /// Adds a phone-loop search called `name` with no phone language model (every phone may
    /// follow every other, each at the insertion penalty `-pip` scaled by `-lw`; the Debian
    /// library's unconstrained allphone search) and makes it the active search. Not during
    /// an utterance.
    ///
    /// # Errors
    /// [`DecoderError::Nul`] for a NUL byte, [`DecoderError::Call`] when the library refuses
    /// or an utterance is open.
    pub fn set_phone_loop_search(&mut self, name: &str) -> Result<(), DecoderError> {
        if self.in_utt {
            return Err(DecoderError::Call("ps_set_allphone_file (utterance open)", -1));
        }
        let n = CString::new(name).map_err(|_| DecoderError::Nul(name.to_string()))?;
        // SAFETY: live decoder, a NUL-terminated name that outlives the call; a NULL path is
        // the documented "no language model" (the search is built without one).
        let r = unsafe { ps_set_allphone_file(self.ps, n.as_ptr(), std::ptr::null()) };
        if r < 0 {
            return Err(DecoderError::Call("ps_set_allphone_file", r));
        }
        // SAFETY: as above; `name` was just added as a search.
        let r = unsafe { ps_set_search(self.ps, n.as_ptr()) };
        if r < 0 {
            return Err(DecoderError::Call("ps_set_search", r));
        }
        Ok(())
    }

    /// Decodes a whole utterance's `samples` in one call (PocketSphinx's `full_utt`, which
    /// lets the front end normalise over the whole utterance); returns the frames searched.
    ///
    /// # Errors
    /// As [`Decoder::process`].
    pub fn process_full(&mut self, samples: &[i16]) -> Result<i32, DecoderError> {
        if !self.in_utt {
            return Err(DecoderError::Call("ps_process_raw (no utterance)", -1));
        }
        // SAFETY: `samples` is a valid slice of `len` i16 for the duration of the call.
        let r = unsafe { ps_process_raw(self.ps, samples.as_ptr(), samples.len(), 0, 1) };
        if r < 0 {
            return Err(DecoderError::Call("ps_process_raw", r));
        }
        Ok(r)
    }

    /// Ends the utterance (the final search pass); the segments stay readable.
    ///
    /// # Errors
    /// [`DecoderError::Call`] if the library refuses.
    pub fn end_utt(&mut self) -> Result<(), DecoderError> {
        if !self.in_utt {
            return Ok(());
        }
        self.in_utt = false;
        // SAFETY: `self.ps` is a live decoder with an open utterance.
        let r = unsafe { ps_end_utt(self.ps) };
        if r < 0 {
            return Err(DecoderError::Call("ps_end_utt", r));
        }
        Ok(())
    }

    fn cmn(&mut self) -> Option<&mut Cmn> {
        // SAFETY: live decoder; `ps_get_feat` returns the decoder's own feature computer (not
        // a new reference), valid while the decoder lives; `FeatPrefix` mirrors the leading
        // fields of the installed `feat_t`, so `cmn_struct` is read at its offset.
        unsafe {
            let feat = ps_get_feat(self.ps);
            if feat.is_null() || (*feat).cepsize as usize != CEPSTRA || (*feat).cmn_struct.is_null() {
                return None;
            }
            let cmn = &mut *(*feat).cmn_struct;
            (cmn.veclen as usize == CEPSTRA && !cmn.cmn_mean.is_null() && !cmn.sum.is_null()).then_some(cmn)
        }
    }

    /// The live cepstral mean the front end subtracts now, and the frames its running sum
    /// holds; `None` when the model's cepstra are not [`CEPSTRA`] long.
    pub fn cepstral_mean(&mut self) -> Option<([f32; CEPSTRA], i32)> {
        let cmn = self.cmn()?;
        let mut mean = [0.0; CEPSTRA];
        // SAFETY: `cmn_mean` holds `veclen` (= CEPSTRA) floats.
        let live = unsafe { std::slice::from_raw_parts(cmn.cmn_mean, CEPSTRA) };
        mean.copy_from_slice(live);
        Some((mean, cmn.nframe))
    }

    /// Sets the live cepstral mean to `mean`, as if it were the mean of `frames` frames
    /// heard (1 to 500; the library's own start counts as none, and it scales its sum back to
    /// 500 frames once it holds 800): later frames move it by their share.
    /// Returns false when the mean cannot be reached ([`Decoder::cepstral_mean`]).
    pub fn set_cepstral_mean(&mut self, mean: &[f32; CEPSTRA], frames: u32) -> bool {
        let Some(cmn) = self.cmn() else {
            return false;
        };
        let frames = frames.clamp(1, 500);
        // SAFETY: `cmn_mean` and `sum` each hold `veclen` (= CEPSTRA) floats.
        let (live, sum) = unsafe {
            (
                std::slice::from_raw_parts_mut(cmn.cmn_mean, CEPSTRA),
                std::slice::from_raw_parts_mut(cmn.sum, CEPSTRA),
            )
        };
        for ((l, s), m) in live.iter_mut().zip(sum.iter_mut()).zip(mean) {
            *l = *m;
            *s = *m * frames as f32;
        }
        cmn.nframe = frames as i32;
        true
    }

    /// Moves the live cepstral mean to the running mean of what was heard (the library does
    /// this at the end of each utterance; calling it between steps makes it adapt sooner).
    pub fn update_cepstral_mean(&mut self) {
        if let Some(cmn) = self.cmn() {
            // SAFETY: `cmn` is the decoder's live CMN state.
            unsafe { cmn_live_update(cmn) };
        }
    }

    /// The current best segmentation of the utterance (partial while it is open), into `out`
    /// (cleared first).
    pub fn segments(&mut self, out: &mut Vec<Segment>) {
        out.clear();
        // SAFETY: `self.ps` is a live decoder; the iterator is walked to its end (where
        // `ps_seg_next` frees it and returns NULL) or freed explicitly, and the word pointer
        // is copied before the next call.
        unsafe {
            let mut seg = ps_seg_iter(self.ps);
            while !seg.is_null() {
                let word = ps_seg_word(seg);
                let (mut sf, mut ef) = (0, 0);
                ps_seg_frames(seg, &mut sf, &mut ef);
                if !word.is_null() {
                    out.push(Segment {
                        phone: CStr::from_ptr(word).to_string_lossy().into_owned(),
                        start: sf,
                        end: ef,
                    });
                }
                seg = ps_seg_next(seg);
            }
        }
    }
}

impl Drop for Decoder {
    fn drop(&mut self) {
        if self.in_utt {
            // SAFETY: live decoder with an open utterance.
            unsafe { ps_end_utt(self.ps) };
        }
        // SAFETY: `self.ps` came from `ps_init` and is released exactly once.
        unsafe { ps_free(self.ps) };
    }
}
