//! Alphabet auto-detection: which alphabet reads the most symbols of a list.

use super::{is_silence_label, parse_parsed, Alphabet};

/// The outcome of [`Alphabet::detect_scored`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Detection {
    /// The chosen alphabet.
    pub alphabet: Alphabet,
    /// Symbols the chosen alphabet reads (silence labels excluded).
    pub recognised: usize,
    /// Symbols considered (silence labels excluded).
    pub considered: usize,
    /// Another alphabet reads as many symbols but spells some of them as different phones
    /// (`D T S Z N` are d t s z n in ARPAbet, ð θ ʃ ʒ ŋ in SAMPA), or nothing was recognised:
    /// set the alphabet explicitly.
    pub ambiguous: bool,
}

/// Which alphabet the look of the symbols suggests, used to break ties:
/// non-ASCII → IPA; upper-case letters and stress digits only → ARPAbet; SAMPA punctuation →
/// SAMPA; otherwise IPA (lower-case ASCII letters read the same in IPA and SAMPA).
fn hint<S: AsRef<str>>(symbols: &[S]) -> Alphabet {
    let (mut non_ascii, mut lower, mut sampa_marks, mut any) = (false, false, false, false);
    for s in symbols.iter().map(|s| s.as_ref().trim()) {
        if is_silence_label(s) {
            continue;
        }
        any = true;
        non_ascii |= !s.is_ascii();
        lower |= s.bytes().any(|b| b.is_ascii_lowercase());
        sampa_marks |= s.bytes().any(|b| b":@{}\"%=\\`?&~".contains(&b));
    }
    if non_ascii {
        Alphabet::Ipa
    } else if sampa_marks {
        Alphabet::Sampa
    } else if any && !lower {
        Alphabet::Arpabet
    } else {
        Alphabet::Ipa
    }
}

impl Alphabet {
    /// The alphabet of `symbols` (see [`Alphabet::detect_scored`] for the details and the
    /// ambiguity flag).
    pub fn detect<S: AsRef<str>>(symbols: &[S]) -> Alphabet {
        Self::detect_scored(symbols).alphabet
    }

    /// Detects the alphabet of `symbols`: the one that reads the most of them; ties go to the
    /// alphabet the symbols look like (non-ASCII → IPA, upper case and digits only → ARPAbet,
    /// SAMPA punctuation → SAMPA, else IPA). Silence labels are shared and do not count.
    ///
    /// Never panics or allocates; cost is three parses per symbol.
    pub fn detect_scored<S: AsRef<str>>(symbols: &[S]) -> Detection {
        let mut score = [0usize; 3];
        let mut considered = 0;
        for s in symbols.iter().map(|s| s.as_ref().trim()) {
            if is_silence_label(s) {
                continue;
            }
            considered += 1;
            for a in Alphabet::ALL {
                if parse_parsed(s, a).is_some() {
                    if let Some(n) = score.get_mut(a.slot()) {
                        *n += 1;
                    }
                }
            }
        }
        let best = score.iter().copied().max().unwrap_or(0);
        let tied = |a: Alphabet| score.get(a.slot()).copied() == Some(best);
        let preferred = hint(symbols);
        let alphabet = if tied(preferred) {
            preferred
        } else {
            Alphabet::ALL.into_iter().find(|&a| tied(a)).unwrap_or(preferred)
        };
        // Ambiguous when a tied rival reads some symbol as a different phone.
        let differs = |other: Alphabet| {
            symbols.iter().any(|s| {
                let s = s.as_ref();
                parse_parsed(s, alphabet).map(|p| p.entry.ipa) != parse_parsed(s, other).map(|p| p.entry.ipa)
            })
        };
        let ambiguous = (considered > 0 && best == 0)
            || Alphabet::ALL
                .into_iter()
                .any(|a| a != alphabet && tied(a) && differs(a));
        Detection {
            alphabet,
            recognised: best,
            considered,
            ambiguous,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_each_alphabet() {
        let arpa = ["HH", "AH0", "L", "OW1", "sil", "K", "IH1", "D", "Z"];
        assert_eq!(Alphabet::detect(&arpa), Alphabet::Arpabet);
        let lower_arpa = ["hh", "ah0", "l", "ow1"];
        assert_eq!(Alphabet::detect(&lower_arpa), Alphabet::Arpabet);
        let paper = "k I d z A: t O: k I N b aI D @ d O:";
        let sampa: Vec<&str> = paper.split(' ').collect();
        let d = Alphabet::detect_scored(&sampa);
        assert_eq!(d.alphabet, Alphabet::Sampa);
        assert_eq!((d.recognised, d.considered), (16, 16));
        assert!(!d.ambiguous);
        let espeak = [
            "k", "ˈɪ", "d", "z", "ɑːɹ", "t", "ˈɔː", "k", "ɪ", "ŋ", "b", "aɪ", "ð", "ə",
        ];
        assert_eq!(Alphabet::detect(&espeak), Alphabet::Ipa);
        let mfa = ["h", "ə", "l", "ow", "spn", "tʃ", "ɫ", "ɾ"];
        assert_eq!(Alphabet::detect(&mfa), Alphabet::Ipa);
    }

    #[test]
    fn ambiguity() {
        let d = Alphabet::detect_scored(&["D", "T", "S"]);
        assert_eq!(d.alphabet, Alphabet::Arpabet);
        assert!(d.ambiguous);
        let d = Alphabet::detect_scored(&["k", "t", "m"]);
        assert!(!d.ambiguous, "{d:?}");
        let d = Alphabet::detect_scored(&["???x", "qqq"]);
        assert!(d.ambiguous);
        let empty: [&str; 0] = [];
        assert_eq!(Alphabet::detect_scored(&empty).considered, 0);
    }
}
