//! The phoneme half: any thread parses symbols and sends them through a bounded
//! crossbeam channel to the session, which schedules them on its next drain.

use std::fmt;
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};
use std::sync::Arc;

use crossbeam_channel::{Sender, TrySendError};

use super::audio::Shared;
use crate::coarticulation::Articulation;
use crate::phoneme::{parse_symbol, Alphabet, Phone, PhonemeError, UnknownPolicy};
use crate::schedule::Item;
use crate::viseme::Viseme;

/// Phoneme times beyond this (about 115 days of audio) are refused as nonsense.
pub const MAX_TIME_S: f64 = 1.0e7;

/// What travels from [`PhonemeInput`] to the session.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Message {
    Phoneme(Item),
    ClearAfter(f64),
}

/// The phoneme budget shared by every [`PhonemeInput`] and the session: messages queued plus
/// phonemes the session holds never exceed `capacity`. A push reserves its whole batch with one
/// compare-and-swap before anything is queued, so a batch goes in whole or not at all, whatever
/// other threads push at the same moment; the session gives the room back as it forgets past
/// phonemes.
#[derive(Debug)]
pub(crate) struct Budget {
    held: AtomicUsize,
    capacity: usize,
}

impl Budget {
    pub fn new(capacity: usize) -> Self {
        Self {
            held: AtomicUsize::new(0),
            capacity,
        }
    }

    /// Reserves room for `n`, all or nothing.
    pub fn reserve(&self, n: usize) -> bool {
        let mut cur = self.held.load(Ordering::Relaxed);
        loop {
            let Some(next) = cur.checked_add(n).filter(|&x| x <= self.capacity) else {
                return false;
            };
            match self
                .held
                .compare_exchange_weak(cur, next, Ordering::AcqRel, Ordering::Relaxed)
            {
                Ok(_) => return true,
                Err(actual) => cur = actual,
            }
        }
    }

    /// Gives back room for `n`.
    pub fn release(&self, n: usize) {
        if n > 0 {
            self.held.fetch_sub(n, Ordering::AcqRel);
        }
    }

    /// Messages queued plus phonemes held.
    pub fn held(&self) -> usize {
        self.held.load(Ordering::Relaxed)
    }

    /// The most that may be held.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

/// Why a phoneme (or a barge-in) was refused. Nothing was scheduled.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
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
    /// The barge-in time given to `clear_after` is NaN or infinite.
    InvalidClearTime {
        /// The time as given.
        t_s: f64,
    },
    /// The session's phoneme budget (`max_phonemes`: phonemes held plus those queued) has no
    /// room for the whole batch; nothing was queued. The session makes room as the sampling
    /// time passes phonemes (they are forgotten once behind the history).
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
            PushError::InvalidClearTime { t_s } => {
                write!(
                    f,
                    "invalid barge-in time {t_s} s for clear_after (need a finite time)"
                )
            }
            PushError::QueueFull => f.write_str(
                "phoneme queue full: max_phonemes are held or queued (nothing of this call was queued)",
            ),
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
    budget: Arc<Budget>,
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
        budget: Arc<Budget>,
        fixed: Option<Alphabet>,
        unknown: UnknownPolicy,
    ) -> Self {
        Self {
            sender,
            shared,
            budget,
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

    /// Reserves room for `n` messages, counting a refusal.
    fn reserve(&self, n: usize) -> Result<(), PushError> {
        if self.budget.reserve(n) {
            Ok(())
        } else {
            self.shared
                .rejected_phonemes
                .fetch_add(n as u64, Ordering::Relaxed);
            Err(PushError::QueueFull)
        }
    }

    /// Sends a message whose room is reserved. The channel holds the whole budget, so it is
    /// never full; it fails only when the session is gone.
    fn send_reserved(&self, msg: Message) -> Result<(), PushError> {
        self.sender.try_send(msg).map_err(|e| {
            self.budget.release(1);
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
        self.reserve(1)?;
        self.send_reserved(Message::Phoneme(Item::new(what, start_s, end_s)))
    }

    /// The most phonemes held or queued at once (`max_phonemes`): no batch larger than this
    /// can ever fit.
    pub fn max_phonemes(&self) -> usize {
        self.budget.capacity()
    }

    /// Refuses a batch of `n` that can never fit (more than `max_phonemes`), counting it,
    /// before anything proportional to `n` is read or allocated.
    pub(crate) fn check_batch_len(&self, n: usize) -> Result<(), PushError> {
        if n > self.budget.capacity() {
            self.shared
                .rejected_phonemes
                .fetch_add(n as u64, Ordering::Relaxed);
            return Err(PushError::QueueFull);
        }
        Ok(())
    }

    /// Schedules a batch of `(symbol, start_s, end_s)`, all or nothing: every item is checked,
    /// then room for the whole batch is reserved in one step before any is queued, so under
    /// any concurrency a call queues all of its items or none. The alphabet is detected from
    /// the whole batch. A batch larger than `max_phonemes` is refused before anything is
    /// parsed.
    ///
    /// # Errors
    /// The first [`PushError`], naming the item's position for an unknown symbol.
    pub fn push_phonemes<S: AsRef<str>>(&self, items: &[(S, f64, f64)]) -> Result<(), PushError> {
        self.check_batch_len(items.len())?;
        let symbols: Vec<&str> = items.iter().map(|(s, _, _)| s.as_ref()).collect();
        let alphabet = self.resolve_alphabet(&symbols);
        let mut parsed = Vec::with_capacity(items.len());
        for (i, (s, start, end)) in items.iter().enumerate() {
            if let Err(e) = check_times(*start, *end) {
                self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
                return Err(e);
            }
            parsed.push(Item::new(self.parse(s.as_ref(), alphabet, i)?, *start, *end));
        }
        self.reserve(parsed.len())?;
        for item in parsed {
            self.send_reserved(Message::Phoneme(item))?;
        }
        Ok(())
    }

    /// Queues already parsed phonemes, all or nothing (the offline bake's path into the same
    /// queue). Allocating nothing; any thread.
    pub(crate) fn push_items(&self, items: &[Item]) -> Result<(), PushError> {
        self.reserve(items.len())?;
        for item in items {
            self.send_reserved(Message::Phoneme(*item))?;
        }
        Ok(())
    }

    /// What an unknown symbol does in this session (the C ABI's timing documents follow it).
    pub(crate) fn unknown_policy(&self) -> UnknownPolicy {
        self.unknown
    }

    /// Queues parsed articulations (a whole timing document), all or nothing: every item's
    /// times are checked first, and `unknown_symbols` that the caller's parser read as rest
    /// are counted.
    pub(crate) fn push_parsed(
        &self,
        items: &[(Articulation, f64, f64)],
        unknown_symbols: usize,
    ) -> Result<(), PushError> {
        self.check_batch_len(items.len())?;
        let mut parsed = Vec::with_capacity(items.len());
        for &(what, start, end) in items {
            if let Err(e) = check_times(start, end) {
                self.shared.rejected_phonemes.fetch_add(1, Ordering::Relaxed);
                return Err(e);
            }
            parsed.push(Item::new(what, start, end));
        }
        self.shared
            .unknown_symbols
            .fetch_add(unknown_symbols as u64, Ordering::Relaxed);
        self.push_items(&parsed)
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
        self.reserve(1)?;
        self.send_reserved(Message::Phoneme(Item::new(
            Articulation::Viseme(viseme),
            start_s,
            end_s,
        )))
    }

    /// Barge-in: cancels everything scheduled after `t_s` (a phoneme spanning it is cut at
    /// `t_s`, or cancelled too when its curve already shows and `t_s` lies within the longest
    /// onset of the last sampled time); the mouth relaxes smoothly from wherever it is. A
    /// phoneme pushed again with the same start and symbol before the next sample is a
    /// revision (a recogniser or aligner replacing its tail): it keeps the arrival of the one
    /// it replaces, and is not counted late again.
    ///
    /// # Errors
    /// [`PushError::InvalidClearTime`] for a non-finite time, or the queue errors.
    pub fn clear_after(&self, t_s: f64) -> Result<(), PushError> {
        if !t_s.is_finite() {
            return Err(PushError::InvalidClearTime { t_s });
        }
        self.reserve(1)?;
        self.send_reserved(Message::ClearAfter(t_s.max(0.0)))
    }
}
