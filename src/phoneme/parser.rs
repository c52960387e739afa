//! Sequence and stream parsing, with alphabet detection and the unknown-symbol policy.

use super::{inventory, parse_parsed, Alphabet, Parsed, Phone, PhonemeError, Stress};

/// What [`PhonemeParser`] does with a symbol it cannot read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UnknownPolicy {
    /// Fail with a [`PhonemeError`] naming the symbol and its position.
    #[default]
    Error,
    /// Read it as silence (the viseme `Rest`), count it ([`PhonemeParser::unknown_count`]) and
    /// keep the latest as a warning ([`PhonemeParser::last_unknown`]).
    Rest,
}

/// Parses phoneme sequences, one utterance at a time ([`PhonemeParser::parse_all`]) or as a
/// stream ([`PhonemeParser::parse_next`]).
///
/// - Alphabet: fixed with [`PhonemeParser::with_alphabet`], or detected when `None`
///   (per utterance in `parse_all`; from the symbols seen so far in `parse_next`, so fix it
///   for streams whose first symbols are ambiguous, such as ARPAbet `D`).
/// - Stress written on a consonant (syllable-initial IPA `ˈkɪdz`, SAMPA `"kId`) moves to the
///   next vowel or syllabic consonant before a pause.
///
/// Plain data (`Send + Sync`); one parser per stream.
#[derive(Clone, Debug, Default)]
pub struct PhonemeParser {
    alphabet: Option<Alphabet>,
    unknown: UnknownPolicy,
    position: usize,
    unknown_count: usize,
    last_unknown: Option<PhonemeError>,
    pending_stress: Stress,
    /// Streaming detection: symbols each alphabet has read so far.
    tally: [usize; 3],
}

impl PhonemeParser {
    /// A parser that detects the alphabet and fails on unknown symbols.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the alphabet (`None` = detect).
    pub fn with_alphabet(mut self, alphabet: Option<Alphabet>) -> Self {
        self.alphabet = alphabet;
        self
    }

    /// Sets the unknown-symbol policy.
    pub fn with_unknown_policy(mut self, policy: UnknownPolicy) -> Self {
        self.unknown = policy;
        self
    }

    /// The fixed alphabet, or `None` when detecting.
    pub fn alphabet(&self) -> Option<Alphabet> {
        self.alphabet
    }

    /// The unknown-symbol policy.
    pub fn unknown_policy(&self) -> UnknownPolicy {
        self.unknown
    }

    /// Position the next [`PhonemeParser::parse_next`] symbol will get.
    pub fn position(&self) -> usize {
        self.position
    }

    /// Unknown symbols read as silence so far under [`UnknownPolicy::Rest`] (since creation or
    /// [`PhonemeParser::reset`]).
    pub fn unknown_count(&self) -> usize {
        self.unknown_count
    }

    /// The latest unknown symbol read as silence, as a warning.
    pub fn last_unknown(&self) -> Option<PhonemeError> {
        self.last_unknown
    }

    /// Forgets position, pending stress, streaming detection and the unknown count.
    pub fn reset(&mut self) {
        *self = Self {
            alphabet: self.alphabet,
            unknown: self.unknown,
            ..Self::default()
        };
    }

    /// Parses the next symbol of a stream. Its position is [`PhonemeParser::position`], which
    /// then advances (also on error). Never panics or allocates.
    ///
    /// # Errors
    ///
    /// Under [`UnknownPolicy::Error`], a [`PhonemeError`] naming the symbol and its position.
    pub fn parse_next(&mut self, symbol: &str) -> Result<Phone, PhonemeError> {
        let position = self.position;
        self.position = self.position.saturating_add(1);
        let parsed = match self.alphabet {
            Some(a) => parse_parsed(symbol, a).ok_or(Some(a)),
            None => self.detect_one(symbol).ok_or(None),
        };
        match parsed {
            Ok(p) => Ok(self.place_stress(p)),
            Err(alphabet) => {
                let err = PhonemeError::new(symbol, position, alphabet);
                self.pending_stress = Stress::Unmarked;
                match self.unknown {
                    UnknownPolicy::Error => Err(err),
                    UnknownPolicy::Rest => {
                        self.unknown_count = self.unknown_count.saturating_add(1);
                        self.last_unknown = Some(err);
                        Ok(Phone::SILENCE)
                    }
                }
            }
        }
    }

    /// Parses a whole utterance; phone `i` is symbol `i`, and errors name the index in
    /// `symbols`. With no fixed alphabet, detects it from all of `symbols` first. Resets the
    /// position and pending stress (not the unknown count). Allocates the returned `Vec`.
    ///
    /// # Errors
    ///
    /// Under [`UnknownPolicy::Error`], the first unknown symbol.
    pub fn parse_all<S: AsRef<str>>(&mut self, symbols: &[S]) -> Result<Vec<Phone>, PhonemeError> {
        let fixed = self.alphabet;
        if fixed.is_none() {
            self.alphabet = Some(Alphabet::detect(symbols));
        }
        self.position = 0;
        self.pending_stress = Stress::Unmarked;
        let out: Result<Vec<Phone>, PhonemeError> =
            symbols.iter().map(|s| self.parse_next(s.as_ref())).collect();
        self.alphabet = fixed;
        out
    }

    /// Streaming detection: read `symbol` in the alphabet that has read the most symbols so
    /// far among those that can read it.
    fn detect_one(&mut self, symbol: &str) -> Option<Parsed> {
        let results = Alphabet::ALL.map(|a| (a, parse_parsed(symbol, a)));
        let silence = results
            .iter()
            .any(|(_, p)| p.is_some_and(|p| p.entry.ipa == inventory::SILENCE_IPA));
        if !silence {
            for (a, p) in &results {
                if p.is_some() {
                    if let Some(n) = self.tally.get_mut(a.slot()) {
                        *n += 1;
                    }
                }
            }
        }
        let hint = Alphabet::detect(&[symbol]);
        results
            .iter()
            .filter_map(|(a, p)| p.map(|p| (*a, p)))
            .max_by_key(|(a, _)| {
                let tally = self.tally.get(a.slot()).copied().unwrap_or(0);
                (tally, *a == hint)
            })
            .map(|(_, p)| p)
    }

    /// Moves a stress mark written on a consonant onto the next vowel.
    fn place_stress(&mut self, p: Parsed) -> Phone {
        let phone = Phone::from_entry(p.entry, p.stress, p.syllabic);
        if phone.is_vowel() || phone.is_syllabic() {
            let pending = std::mem::take(&mut self.pending_stress);
            if phone.stress() == Stress::Unmarked && pending != Stress::Unmarked {
                return phone.with_stress(pending);
            }
            phone
        } else if phone.is_silence() {
            self.pending_stress = Stress::Unmarked;
            phone
        } else {
            if phone.stress() != Stress::Unmarked {
                self.pending_stress = phone.stress();
            }
            phone.with_stress(Stress::Unmarked)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_and_policies() {
        let mut p = PhonemeParser::new().with_alphabet(Some(Alphabet::Arpabet));
        let e = p.parse_all(&["HH", "AH0", "XX", "OW1"]).err();
        assert_eq!(
            e.map(|e| (e.position(), e.symbol().to_owned())),
            Some((2, "XX".to_owned()))
        );
        let mut p = p.with_unknown_policy(UnknownPolicy::Rest);
        let phones = p.parse_all(&["HH", "XX", "L", "??", "OW1"]);
        assert_eq!(phones.as_ref().map(|v| v.len()), Ok(5));
        assert_eq!(phones.ok().and_then(|v| v.get(1).copied()), Some(Phone::SILENCE));
        assert_eq!(p.unknown_count(), 2);
        assert_eq!(p.last_unknown().map(|e| e.position()), Some(3));
        p.reset();
        assert_eq!(p.unknown_count(), 0);
    }

    #[test]
    fn stress_moves_from_onset_to_vowel() {
        let mut p = PhonemeParser::new().with_alphabet(Some(Alphabet::Ipa));
        let v = p.parse_all(&["ˈk", "ɪ", "d", "z"]).unwrap_or_default();
        let stresses: Vec<Stress> = v.iter().map(|p| p.stress()).collect();
        assert_eq!(
            stresses,
            [
                Stress::Unmarked,
                Stress::Primary,
                Stress::Unmarked,
                Stress::Unmarked
            ]
        );
        let mut p = PhonemeParser::new().with_alphabet(Some(Alphabet::Sampa));
        let v = p.parse_all(&["\"k", "_", "I"]).unwrap_or_default();
        assert_eq!(v.get(2).map(|p| p.stress()), Some(Stress::Unmarked));
    }

    #[test]
    fn streaming_detection_follows_the_evidence() {
        let mut p = PhonemeParser::new();
        let ipa: Vec<&str> = ["k", "I", "d", "z", "A:", "D"]
            .iter()
            .map(|s| p.parse_next(s).map(|p| p.ipa()).unwrap_or("?"))
            .collect();
        // `D` after SAMPA-only symbols is read as SAMPA ð, not ARPAbet d.
        assert_eq!(ipa, ["k", "ɪ", "d", "z", "ɑː", "ð"]);
        assert_eq!(p.parse_next("%%%").map_err(|e| e.alphabet()), Err(None));
    }
}
