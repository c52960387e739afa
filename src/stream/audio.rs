//! The audio thread's half: a wait-free copy into a preallocated SPSC ring.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use ringbuf::traits::Producer;
use ringbuf::HeapProd;

/// Counters shared between the session's halves. Relaxed atomics: they are statistics, not
/// synchronisation (the ring itself orders the samples).
#[derive(Debug)]
pub(crate) struct Shared {
    /// Frames (per-channel sample groups) handed to `push_audio`, dropped ones included: the
    /// audio sample clock.
    pub clock_frames: AtomicU64,
    /// Frames dropped because the ring was full.
    pub dropped_frames: AtomicU64,
    /// Phonemes whose onset had already passed when they arrived.
    pub late_phonemes: AtomicU64,
    /// Unknown phoneme symbols (errors, or mapped to rest).
    pub unknown_symbols: AtomicU64,
    /// Phonemes refused: the queue was full or the times were invalid.
    pub rejected_phonemes: AtomicU64,
    /// Phonemes dropped because more than `max_phonemes` were scheduled.
    pub evicted_phonemes: AtomicU64,
    /// "Now" (`f64` bits; starts at −∞): the latest time sampled, but never more than
    /// [`CLOCK_LEAD_S`] ahead of the audio clock at the moment it was sampled (see
    /// [`Shared::note_sampled`]). Late phonemes and the forgetting of the past are judged
    /// against it, also when a worker thread schedules while another thread samples.
    pub now_bits: AtomicU64,
    /// The input sample rate, for the audio clock in seconds.
    sample_rate: f64,
}

/// How far ahead of the audio clock (frames pushed over the sample rate) a sampling time may
/// move the session's "now": the time against which phonemes are judged late and the past is
/// forgotten.
///
/// `sample(t)` answers for any finite `t`, but "now" becomes at most
/// `min(t, audio clock + CLOCK_LEAD_S)` and never moves back. A wrong time (1e300, a frame
/// time in milliseconds, 60 s while the audio is at 1 s) therefore cannot make later phonemes
/// late or forget phonemes scheduled ahead of the audio: "now" ends at most this far ahead of
/// the audio pushed so far, and phonemes that start more than `CLOCK_LEAD_S` plus the longest
/// onset ahead of the audio clock animate exactly as in a fresh session. A game samples at
/// its playback position, which trails the audio it has pushed, so in normal use "now" is the
/// latest sampling time; a session that is never given audio keeps "now" at `CLOCK_LEAD_S`,
/// so it forgets no past phonemes (push the audio, or silence, to move its clock).
pub const CLOCK_LEAD_S: f64 = 0.5;

impl Shared {
    pub fn new(sample_rate: u32) -> Self {
        Self {
            clock_frames: AtomicU64::new(0),
            dropped_frames: AtomicU64::new(0),
            late_phonemes: AtomicU64::new(0),
            unknown_symbols: AtomicU64::new(0),
            rejected_phonemes: AtomicU64::new(0),
            evicted_phonemes: AtomicU64::new(0),
            now_bits: AtomicU64::new(f64::NEG_INFINITY.to_bits()),
            sample_rate: f64::from(sample_rate.max(1)),
        }
    }

    /// The audio clock in seconds: frames pushed (dropped ones included) over the rate.
    pub fn clock_s(&self) -> f64 {
        self.clock_frames.load(Ordering::Acquire) as f64 / self.sample_rate
    }

    /// Moves "now" to `t`, but no further than [`CLOCK_LEAD_S`] ahead of the audio clock and
    /// never back. Lock-free, no allocation.
    pub fn note_sampled(&self, t: f64) {
        let t = t.min(self.clock_s() + CLOCK_LEAD_S);
        let mut cur = self.now_bits.load(Ordering::Relaxed);
        while f64::from_bits(cur) < t {
            match self
                .now_bits
                .compare_exchange_weak(cur, t.to_bits(), Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => break,
                Err(actual) => cur = actual,
            }
        }
    }

    pub fn now_s(&self) -> f64 {
        f64::from_bits(self.now_bits.load(Ordering::Relaxed))
    }
}

/// A read-only view of a session's audio clock, for any thread (`Send + Sync`).
#[derive(Debug)]
pub struct AudioClock {
    shared: Arc<Shared>,
    sample_rate: f64,
}

impl AudioClock {
    pub(crate) fn new(shared: Arc<Shared>, sample_rate: u32) -> Self {
        Self {
            shared,
            sample_rate: f64::from(sample_rate),
        }
    }

    /// Frames pushed so far, dropped ones included.
    pub fn frames(&self) -> u64 {
        self.shared.clock_frames.load(Ordering::Relaxed)
    }

    /// [`AudioClock::frames`] in seconds: the time base of phonemes and `sample`.
    pub fn seconds(&self) -> f64 {
        self.frames() as f64 / self.sample_rate
    }
}

/// Frames downmixed per step on the stack (no allocation).
const CHUNK: usize = 256;

/// The audio thread's half of a session: feed it every block the engine plays.
///
/// `push_audio` is wait-free: it downmixes into a stack buffer, copies into the preallocated
/// ring, and bumps an atomic clock. It never allocates, locks, blocks, logs or panics. When
/// the ring is full (the session has not drained it for longer than the ring holds), the
/// newest frames are dropped and counted, and the session later fills their place with
/// invalid (silent) frames so the clock stays right.
///
/// `Send`, not `Sync`: exactly one audio thread uses it.
pub struct AudioInput {
    producer: HeapProd<f32>,
    channels: usize,
    shared: Arc<Shared>,
}

impl std::fmt::Debug for AudioInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AudioInput")
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl AudioInput {
    pub(crate) fn new(producer: HeapProd<f32>, channels: usize, shared: Arc<Shared>) -> Self {
        Self {
            producer,
            channels: channels.max(1),
            shared,
        }
    }

    /// Channels per frame of the interleaved input.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Pushes interleaved samples (`channels` per frame; a trailing partial frame is ignored).
    /// Returns the number of frames that did not fit and were dropped. Real-time safe.
    pub fn push_audio(&mut self, interleaved: &[f32]) -> usize {
        let channels = self.channels;
        let frames = interleaved.len() / channels;
        let whole = interleaved.get(..frames * channels).unwrap_or(&[]);
        let dropped = match channels {
            // Mono goes straight into the ring.
            1 => frames - self.producer.push_slice(whole),
            _ => {
                let scale = 1.0 / channels as f32;
                let mut mono = [0.0f32; CHUNK];
                let mut dropped = 0usize;
                for block in whole.chunks(CHUNK * channels) {
                    let n = block.len() / channels;
                    if channels == 2 {
                        for (m, lr) in mono.iter_mut().zip(block.chunks_exact(2)) {
                            if let [l, r] = lr {
                                *m = (l + r) * 0.5;
                            }
                        }
                    } else {
                        for (m, frame) in mono.iter_mut().zip(block.chunks_exact(channels)) {
                            *m = frame.iter().sum::<f32>() * scale;
                        }
                    }
                    dropped += n - self.producer.push_slice(mono.get(..n).unwrap_or(&[]));
                }
                dropped
            }
        };
        if dropped > 0 {
            self.shared
                .dropped_frames
                .fetch_add(dropped as u64, Ordering::Relaxed);
        }
        self.shared
            .clock_frames
            .fetch_add(frames as u64, Ordering::Relaxed);
        dropped
    }

    /// Frames pushed so far, dropped ones included (the audio clock, in frames).
    pub fn clock_frames(&self) -> u64 {
        self.shared.clock_frames.load(Ordering::Relaxed)
    }
}
