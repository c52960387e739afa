//! The phoneme half: any thread parses symbols and sends them through a bounded
//! crossbeam channel to the session, which schedules them on its next drain.

use std::fmt;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

use crossbeam_channel::{Sender, TrySendError};

use super::audio::Shared;
use crate::coarticulation::Articulation;
use crate::phoneme::{parse_symbol, Alphabet, Phone, PhonemeError, UnknownPolicy};
use crate::viseme::Viseme;

/// Phoneme times beyond this (about 115 days of audio) are refused as nonsense.
pub const MAX_TIME_S: f64 = 1.0e7;

/// What travels from [`PhonemeInput`] to the session.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Message {
    Phoneme {
        what: Articulation,
        start_s: f64,
        end_s: f64,
    },
    ClearAfter(f64),
}

/// Why a phoneme (or a barge-in) was refused. Nothing was scheduled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PushError {
    /// An unknown symbol (with its position in the batch).
    Phoneme(PhonemeError),
    /// The times are not finite, not `0 ≤ start < end`, or beyond [`MAX_TIME_S`].
    InvalidTime {
        /// Start as given.
        start_s: f64,
        /// End as given.
        end_s: f64,
    },
    /// The queue to the session is full: the session has not drained it (call `sample` or
    /// `update`), or more than its capacity was pushed at once.
    QueueFull,
    /// The session is gone.
    Disconnected,
}

impl fmt::Display for PushError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PushError::Phoneme(e) => write!(f, "{e}"),
            PushError::InvalidTime { start_s, end_s } => write!(
                f,
                "invalid phoneme times {start_s}–{end_s} s (need finite 0 ≤ start < end ≤ {MAX_TIME_S})"
            ),
            PushError::QueueFull => f.write_str("phoneme queue full: the session has not drained it"),
            PushError::Disconnected => f.write_str("the session is gone"),
        }
    }
}

impl std::error::Error for PushError {}

/// The phoneme half of a session: cheap to clone, `Send + Sync`, usable from any thread (a TTS
/// callback, an aligner, the game thread). Not for the audio thread: parsing and the channel
/// may take a lock inside crossbeam when a receiver is parked.
#[derive(Clone)]
pub struct PhonemeInput {
    sender: Sender<Message>,
    shared: Arc<Shared>,
    /// 0 = not yet detected, else 1 + `Alphabet` index.
    alphabet: Arc<AtomicU8>,
    fixed: Option<Alphabet>,
    unknown: UnknownPolicy,
}

impl fmt::Debug for PhonemeInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PhonemeInput")
            .field("alphabet", &self.alphabet())
            .field("unknown", &self.unknown)
            .finish_non_exhaustive()
    }
}

fn encode(a: Alphabet) -> u8 {
    1 + Alphabet::ALL.iter().position(|&x| x == a).unwrap_or(0) as u8
}

fn decode(v: u8) -> Option<Alphabet> {
    v.checked_sub(1)
        .and_then(|i| Alphabet::ALL.get(usize::from(i)).copied())
}

fn check_times(start_s: f64, end_s: f64) -> Result<(), PushError> {
    let ok =
        start_s.is_finite() && end_s.is_finite() && start_s >= 0.0 && end_s > start_s && end_s <= MAX_TIME_S;
    if ok {
        Ok(())
    } else {
        Err(PushError::InvalidTime { start_s, end_s })
    }
}

impl PhonemeInput {
    pub(crate) fn new(
        sender: Sender<Message>,
        shared: Arc<Shared>,
        fixed: Option<Alphabet>,
        unknown: UnknownPolicy,
    ) -> Self {
        Self {
            sender,
            shared,
            alphabet: Arc::new(AtomicU8::new(fixed.map_or(0, encode))),
            fixed,
            unknown,
        }
    }

    /// The alphabet in use: the configured one, or the one detected from the first phonemes.
    pub fn alphabet(&self) -> Option<Alphabet> {
        self.fixed
            .or_else(|| decode(self.alphabet.load(Ordering::Relaxed)))
    }

    fn resolve_alphabet<S: AsRef<str>>(&self, symbols: &[S]) -> Alphabet {
        if let Some(a) = self.alphabet() {
            return a;
        }
        let d = Alphabet::detect_scored(symbols);
        // Remember a detection only once it rests on a few recognised symbols.
        if d.recognised >= 3 && !d.ambiguous {
            self.alphabet.store(encode(d.alphabet), Ordering::Relaxed);
        }
        d.alphabet
    }

    fn parse(&self, symbol: &str, alphabet: Alphabet, position: usize) -> Result<Articulation, PushError> {
        let s = symbol.trim();
        if s.is_empty() || crate::formats::is_silence_marker(s) {
            return Ok(Articulation::Phone(Phone::SILENCE));
        }
        match parse_symbol(s, alphabet) {
            Ok(p) => Ok(Articulation::Phone(p)),
            Err(e) => {
                self.shared.unknown_symbols.fetch_add(1, Ordering::Relaxed);
                match self.unknown {
                    UnknownPolicy::Rest => Ok(Articulation::Phone(Phone::SILENCE)),
                    UnknownPolicy::Error => Err(PushError::Phoneme(e.at(position))),
                }
            }
        }
    }

    fn send(&self, msg: Message) -> Result<(), PushError> {
        self.sender.try_send(msg).map_err(|e| {
            self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
            match e {
                TrySendError::Full(_) => PushError::QueueFull,
                TrySendError::Disconnected(_) => PushError::Disconnected,
            }
        })
    }

    /// Schedules one phoneme spanning `[start_s, end_s)` on the audio clock (seconds since the
    /// stream's first sample). An empty symbol or a silence marker (`sil`, `sp`, `_`) is a pause.
    ///
    /// # Errors
    /// [`PushError`]; nothing is scheduled then.
    pub fn push_phoneme(&self, symbol: &str, start_s: f64, end_s: f64) -> Result<(), PushError> {
        if let Err(e) = check_times(start_s, end_s) {
            self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
            return Err(e);
        }
        let alphabet = self.resolve_alphabet(&[symbol]);
        let what = self.parse(symbol, alphabet, 0)?;
        self.send(Message::Phoneme { what, start_s, end_s })
    }

    /// Schedules a batch of `(symbol, start_s, end_s)`, all or nothing: every item is checked,
    /// and the queue's room for the whole batch, before any is sent (if other threads fill the
    /// queue at the same moment, a batch can still be cut short by `QueueFull`). The alphabet is
    /// detected from the whole batch.
    ///
    /// # Errors
    /// The first [`PushError`], naming the item's position for an unknown symbol.
    pub fn push_phonemes<S: AsRef<str>>(&self, items: &[(S, f64, f64)]) -> Result<(), PushError> {
        let symbols: Vec<&str> = items.iter().map(|(s, _, _)| s.as_ref()).collect();
        let alphabet = self.resolve_alphabet(&symbols);
        let mut parsed = Vec::with_capacity(items.len());
        for (i, (s, start, end)) in items.iter().enumerate() {
            if let Err(e) = check_times(*start, *end) {
                self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
                return Err(e);
            }
            parsed.push((self.parse(s.as_ref(), alphabet, i)?, *start, *end));
        }
        if parsed.len()
            > self
                .sender
                .capacity()
                .unwrap_or(usize::MAX)
                .saturating_sub(self.sender.len())
        {
            self.shared
                .rejected_phonemes
                .fetch_add(parsed.len() as u64, Ordering::Relaxed);
            return Err(PushError::QueueFull);
        }
        for (what, start_s, end_s) in parsed {
            self.send(Message::Phoneme { what, start_s, end_s })?;
        }
        Ok(())
    }

    /// Schedules a viseme directly (for sources that give visemes, such as Polly marks).
    ///
    /// # Errors
    /// [`PushError::InvalidTime`], [`PushError::QueueFull`] or [`PushError::Disconnected`].
    pub fn push_viseme(&self, viseme: Viseme, start_s: f64, end_s: f64) -> Result<(), PushError> {
        if let Err(e) = check_times(start_s, end_s) {
            self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
            return Err(e);
        }
        self.send(Message::Phoneme {
            what: Articulation::Viseme(viseme),
            start_s,
            end_s,
        })
    }

    /// Barge-in: cancels everything scheduled after `t_s` (a phoneme spanning it is cut at
    /// `t_s`); the mouth relaxes smoothly from wherever it is.
    ///
    /// # Errors
    /// [`PushError::InvalidTime`] for a non-finite time, or the queue errors.
    pub fn clear_after(&self, t_s: f64) -> Result<(), PushError> {
        if !t_s.is_finite() {
            return Err(PushError::InvalidTime {
                start_s: t_s,
                end_s: t_s,
            });
        }
        self.send(Message::ClearAfter(t_s.max(0.0)))
    }
}
