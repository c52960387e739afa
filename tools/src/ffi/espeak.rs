//! espeak-ng through its C API (feature `espeak`; Debian `libespeak-ng-dev`): speech audio and
//! IPA phoneme events with their sample positions, chunk by chunk as the TTS produces them.
//! This is the TTS side of the NPC example and of tests that need real speech.
//!
//! espeak-ng keeps global state, so at most one [`Espeak`](crate::ffi::espeak::Espeak) exists at a time
//! ([`Espeak::new`](crate::ffi::espeak::Espeak::new) refuses a second); it is `Send`, not `Sync`. Synthesis runs synchronously on
//! the calling thread.

use std::ffi::{c_char, c_int, c_short, c_uint, c_void, CString};
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

#[repr(C)]
#[derive(Clone, Copy)]
union EventId {
    number: c_int,
    name: *const c_char,
    string: [c_char; 8],
}

#[repr(C)]
struct RawEvent {
    kind: c_int,
    unique_identifier: c_uint,
    text_position: c_int,
    length: c_int,
    audio_position: c_int,
    sample: c_int,
    user_data: *mut c_void,
    id: EventId,
}

type SynthCallback = unsafe extern "C" fn(*mut c_short, c_int, *mut RawEvent) -> c_int;

const AUDIO_OUTPUT_SYNCHRONOUS: c_int = 2;
const INITIALIZE_PHONEME_EVENTS: c_int = 0x0001;
const INITIALIZE_PHONEME_IPA: c_int = 0x0002;
const POS_CHARACTER: c_int = 1;
const CHARS_UTF8: c_uint = 1;
const EVENT_LIST_TERMINATED: c_int = 0;
const EVENT_WORD: c_int = 1;
const EVENT_END: c_int = 5;
const EVENT_MSG_TERMINATED: c_int = 6;
const EVENT_PHONEME: c_int = 7;
const PARAM_RATE: c_int = 1;
const PARAM_VOLUME: c_int = 2;
const PARAM_PITCH: c_int = 3;
const PARAM_RANGE: c_int = 4;

#[link(name = "espeak-ng")]
unsafe extern "C" {
    fn espeak_Initialize(output: c_int, buflength: c_int, path: *const c_char, options: c_int) -> c_int;
    fn espeak_SetSynthCallback(callback: SynthCallback);
    fn espeak_SetVoiceByName(name: *const c_char) -> c_int;
    fn espeak_SetParameter(parameter: c_int, value: c_int, relative: c_int) -> c_int;
    fn espeak_Synth(
        text: *const c_void,
        size: usize,
        position: c_uint,
        position_type: c_int,
        end_position: c_uint,
        flags: c_uint,
        unique_identifier: *mut c_uint,
        user_data: *mut c_void,
    ) -> c_int;
    fn espeak_Terminate() -> c_int;
}

/// One event from the TTS, positioned in samples from the start of the utterance.
#[derive(Clone, Debug, PartialEq)]
pub enum TtsEvent {
    /// A phoneme starts (IPA, as espeak-ng names it; empty for a pause).
    Phoneme {
        /// The IPA name.
        ipa: String,
        /// Its first sample.
        sample: u64,
    },
    /// A word starts.
    Word {
        /// Its first sample.
        sample: u64,
    },
    /// A clause or sentence ends.
    End {
        /// The sample it ends at.
        sample: u64,
    },
}

/// A failure of espeak-ng.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EspeakError {
    /// Another [`Espeak`] is alive (espeak-ng keeps global state).
    InUse,
    /// `espeak_Initialize` failed (its return value; usually missing voice data).
    Initialise(i32),
    /// A voice name or text holds a NUL byte.
    Nul {
        /// Which argument: `voice name` or `text`.
        what: &'static str,
    },
    /// espeak-ng does not know the voice.
    UnknownVoice(String),
    /// espeak-ng refused a prosody parameter.
    Parameter {
        /// espeak-ng's parameter number.
        param: i32,
        /// The value refused.
        value: i32,
    },
    /// The chunk callback panicked; synthesis stopped.
    CallbackPanicked,
    /// `espeak_Synth` returned an error status.
    Synthesis(i32),
}

impl fmt::Display for EspeakError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("espeak-ng: ")?;
        match self {
            EspeakError::InUse => f.write_str("another Espeak instance is alive"),
            EspeakError::Initialise(rate) => write!(f, "initialisation failed ({rate})"),
            EspeakError::Nul { what } => write!(f, "{what} holds a NUL"),
            EspeakError::UnknownVoice(name) => write!(f, "unknown voice '{name}'"),
            EspeakError::Parameter { param, value } => write!(f, "parameter {param} = {value} refused"),
            EspeakError::CallbackPanicked => f.write_str("the chunk callback panicked"),
            EspeakError::Synthesis(status) => write!(f, "synthesis failed ({status})"),
        }
    }
}

impl std::error::Error for EspeakError {}

/// How the TTS speaks.
#[derive(Clone, Debug, PartialEq)]
pub struct Voice {
    /// espeak-ng voice name, e.g. `en-us`, `en-us+f3` (a female variant).
    pub name: String,
    /// Words per minute (80–450; 175 is espeak's normal).
    pub rate_wpm: i32,
    /// Base pitch, 0–100 (50 normal).
    pub pitch: i32,
    /// Pitch range, 0–100 (50 normal).
    pub range: i32,
    /// Amplitude, 0–200 (100 normal).
    pub amplitude: i32,
}

impl Default for Voice {
    fn default() -> Self {
        Self {
            name: "en-us".into(),
            rate_wpm: 175,
            pitch: 50,
            range: 50,
            amplitude: 100,
        }
    }
}

static IN_USE: AtomicBool = AtomicBool::new(false);

/// What the callback writes into while `speak` runs.
struct Sink<'a> {
    on_chunk: &'a mut dyn FnMut(&[i16], &[TtsEvent]) -> bool,
    stopped: bool,
    events: Vec<TtsEvent>,
    panicked: bool,
}

/// The espeak-ng engine (one at a time).
pub struct Espeak {
    sample_rate: u32,
}

impl fmt::Debug for Espeak {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Espeak")
            .field("sample_rate", &self.sample_rate)
            .finish()
    }
}

fn phoneme_name(id: &EventId) -> String {
    // SAFETY: for phoneme events espeak-ng fills `string` (8 bytes, NUL-terminated unless the
    // name needs all 8); reading the array is reading plain bytes.
    let bytes = unsafe { id.string };
    let raw: Vec<u8> = bytes.iter().map(|&c| c as u8).take_while(|&b| b != 0).collect();
    String::from_utf8_lossy(&raw).into_owned()
}

unsafe extern "C" fn callback(wav: *mut c_short, count: c_int, events: *mut RawEvent) -> c_int {
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if events.is_null() {
            return 0;
        }
        // SAFETY: espeak-ng passes an event list terminated by LIST_TERMINATED; every event
        // carries the `user_data` given to `espeak_Synth`, which is our live `Sink`.
        let sink = unsafe { (*events).user_data as *mut Sink<'_> };
        if sink.is_null() {
            return 0;
        }
        // SAFETY: `speak` keeps the sink alive and exclusively ours for the whole synthesis.
        let sink = unsafe { &mut *sink };
        sink.events.clear();
        let mut e = events;
        loop {
            // SAFETY: `e` stays within the list: we stop at the terminator.
            let ev = unsafe { &*e };
            let sample = u64::try_from(ev.sample).unwrap_or(0);
            match ev.kind {
                EVENT_LIST_TERMINATED => break,
                EVENT_PHONEME => sink.events.push(TtsEvent::Phoneme {
                    ipa: phoneme_name(&ev.id),
                    sample,
                }),
                EVENT_WORD => sink.events.push(TtsEvent::Word { sample }),
                EVENT_END | EVENT_MSG_TERMINATED => sink.events.push(TtsEvent::End { sample }),
                _ => {}
            }
            // SAFETY: the terminator has not been reached, so the next event exists.
            e = unsafe { e.add(1) };
        }
        let samples: &[i16] = if wav.is_null() || count <= 0 {
            &[]
        } else {
            // SAFETY: espeak-ng hands `count` samples at `wav`, valid for this call.
            unsafe { std::slice::from_raw_parts(wav, count as usize) }
        };
        let events = std::mem::take(&mut sink.events);
        let go_on = (sink.on_chunk)(samples, &events);
        sink.events = events;
        if go_on {
            0
        } else {
            sink.stopped = true;
            1
        }
    }));
    match result {
        Ok(r) => r,
        Err(_) => {
            // A panic in the user's closure: tell espeak-ng to stop (non-zero), report it later.
            // SAFETY: `events` is NULL or espeak-ng's event list for this call.
            if let Some(ev) = unsafe { events.as_ref() } {
                // SAFETY: `user_data` is our live `Sink` (see above); only its flag is written.
                if let Some(sink) = unsafe { (ev.user_data as *mut Sink<'_>).as_mut() } {
                    sink.panicked = true;
                }
            }
            1
        }
    }
}

impl Espeak {
    /// Initialises espeak-ng in synchronous mode with IPA phoneme events.
    ///
    /// # Errors
    /// Another instance exists, or espeak-ng could not find its data.
    pub fn new() -> Result<Espeak, EspeakError> {
        if IN_USE.swap(true, Ordering::AcqRel) {
            return Err(EspeakError::InUse);
        }
        // SAFETY: plain C call; NULL path means the default data directory.
        let rate = unsafe {
            espeak_Initialize(
                AUDIO_OUTPUT_SYNCHRONOUS,
                100,
                std::ptr::null(),
                INITIALIZE_PHONEME_EVENTS | INITIALIZE_PHONEME_IPA,
            )
        };
        if rate <= 0 {
            IN_USE.store(false, Ordering::Release);
            return Err(EspeakError::Initialise(rate));
        }
        // SAFETY: `callback` matches `t_espeak_callback`.
        unsafe { espeak_SetSynthCallback(callback) };
        Ok(Espeak {
            sample_rate: rate as u32,
        })
    }

    /// The sample rate of the audio it produces (22 050 Hz for espeak-ng's voices).
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Selects the voice and its prosody.
    ///
    /// # Errors
    /// An unknown voice name, or a rejected parameter.
    pub fn set_voice(&mut self, voice: &Voice) -> Result<(), EspeakError> {
        let name = CString::new(voice.name.as_str()).map_err(|_| EspeakError::Nul { what: "voice name" })?;
        // SAFETY: `name` is a valid NUL-terminated string for the call's duration.
        if unsafe { espeak_SetVoiceByName(name.as_ptr()) } != 0 {
            return Err(EspeakError::UnknownVoice(voice.name.clone()));
        }
        // Parameters after the voice: selecting a voice resets them.
        for (param, value) in [
            (PARAM_RATE, voice.rate_wpm),
            (PARAM_PITCH, voice.pitch),
            (PARAM_RANGE, voice.range),
            (PARAM_VOLUME, voice.amplitude),
        ] {
            // SAFETY: plain C call with integer arguments.
            if unsafe { espeak_SetParameter(param, value, 0) } != 0 {
                return Err(EspeakError::Parameter { param, value });
            }
        }
        Ok(())
    }

    /// Speaks `text`, calling `on_chunk` with each block of audio and the events in it as the
    /// TTS produces them (positions in samples from the start of this utterance). `on_chunk`
    /// returns `false` to stop the synthesis (a barge-in). Returns whether it ran to the end.
    ///
    /// # Errors
    /// Text with a NUL, a synthesis failure, or a panic in `on_chunk` (synthesis stops).
    pub fn speak(
        &mut self,
        text: &str,
        mut on_chunk: impl FnMut(&[i16], &[TtsEvent]) -> bool,
    ) -> Result<bool, EspeakError> {
        let text = CString::new(text).map_err(|_| EspeakError::Nul { what: "text" })?;
        let mut sink = Sink {
            on_chunk: &mut on_chunk,
            events: Vec::with_capacity(64),
            panicked: false,
            stopped: false,
        };
        let bytes = text.as_bytes_with_nul();
        // SAFETY: `text` and `sink` outlive the synchronous call; the callback only touches
        // `sink` through the `user_data` pointer given here.
        let status = unsafe {
            espeak_Synth(
                bytes.as_ptr().cast(),
                bytes.len(),
                0,
                POS_CHARACTER,
                0,
                CHARS_UTF8,
                std::ptr::null_mut(),
                (&mut sink as *mut Sink<'_>).cast(),
            )
        };
        if sink.panicked {
            return Err(EspeakError::CallbackPanicked);
        }
        if sink.stopped {
            return Ok(false);
        }
        if status != 0 {
            return Err(EspeakError::Synthesis(status));
        }
        Ok(true)
    }
}

impl Drop for Espeak {
    fn drop(&mut self) {
        // SAFETY: plain C call; we are the only instance.
        unsafe { espeak_Terminate() };
        IN_USE.store(false, Ordering::Release);
    }
}
