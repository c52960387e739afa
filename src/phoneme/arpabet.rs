//! ARPAbet (CMU 39, case-insensitive, stress digits 0/1/2 on vowels), plus the TIMIT extras
//! that aligners still emit (`AX AXR IX UX DX NX Q WH HV EL EM EN ENG`).

use super::inventory::{lookup, Entry};
use super::{Parsed, Stress};

/// ARPAbet symbol (upper case) → canonical IPA, and whether it is a vowel (takes a digit).
/// `AH` and `ER` are resolved by stress in [`parse`].
const TABLE: &[(&str, &str, bool)] = &[
    ("AA", "ɑ", true),
    ("AE", "æ", true),
    ("AH", "ʌ", true),
    ("AO", "ɔ", true),
    ("AW", "aʊ", true),
    ("AY", "aɪ", true),
    ("EH", "ɛ", true),
    ("ER", "ɝ", true),
    ("EY", "eɪ", true),
    ("IH", "ɪ", true),
    ("IY", "i", true),
    ("OW", "oʊ", true),
    ("OY", "ɔɪ", true),
    ("UH", "ʊ", true),
    ("UW", "u", true),
    ("B", "b", false),
    ("CH", "tʃ", false),
    ("D", "d", false),
    ("DH", "ð", false),
    ("F", "f", false),
    ("G", "ɡ", false),
    ("HH", "h", false),
    ("JH", "dʒ", false),
    ("K", "k", false),
    ("L", "l", false),
    ("M", "m", false),
    ("N", "n", false),
    ("NG", "ŋ", false),
    ("P", "p", false),
    ("R", "ɹ", false),
    ("S", "s", false),
    ("SH", "ʃ", false),
    ("T", "t", false),
    ("TH", "θ", false),
    ("V", "v", false),
    ("W", "w", false),
    ("Y", "j", false),
    ("Z", "z", false),
    ("ZH", "ʒ", false),
    // TIMIT / extended ARPAbet.
    ("AX", "ə", true),
    ("AX-H", "ə", true),
    ("AXR", "ɚ", true),
    ("IX", "ᵻ", true),
    ("UX", "ʉ", true),
    ("DX", "ɾ", false),
    ("NX", "n", false),
    ("Q", "ʔ", false),
    ("WH", "ʍ", false),
    ("HV", "ɦ", false),
];

/// Syllabic consonants of TIMIT: symbol → IPA of the consonant.
const SYLLABIC: &[(&str, &str)] = &[("EL", "l"), ("EM", "m"), ("EN", "n"), ("ENG", "ŋ")];

/// The CMU 39, for tests and documentation.
#[cfg(test)]
pub(crate) const CMU39: [&str; 39] = [
    "AA", "AE", "AH", "AO", "AW", "AY", "B", "CH", "D", "DH", "EH", "ER", "EY", "F", "G", "HH", "IH", "IY",
    "JH", "K", "L", "M", "N", "NG", "OW", "OY", "P", "R", "S", "SH", "T", "TH", "UH", "UW", "V", "W", "Y",
    "Z", "ZH",
];

/// Parses a trimmed, non-silence ARPAbet symbol.
pub(crate) fn parse(s: &str) -> Option<Parsed> {
    // Split off one trailing stress digit; ARPAbet symbols are ASCII, so byte slicing is safe
    // once we know the last byte is an ASCII digit.
    let (base, stress) = match s.as_bytes().last() {
        Some(b'0') => (s.get(..s.len() - 1)?, Some(Stress::Unstressed)),
        Some(b'1') => (s.get(..s.len() - 1)?, Some(Stress::Primary)),
        Some(b'2') => (s.get(..s.len() - 1)?, Some(Stress::Secondary)),
        _ => (s, None),
    };
    if base.is_empty() || base.len() > 4 || !base.is_ascii() {
        return None;
    }
    if let Some(&(_, ipa)) = SYLLABIC.iter().find(|(a, _)| a.eq_ignore_ascii_case(base)) {
        return Some(Parsed {
            entry: lookup(ipa)?,
            stress: stress.unwrap_or_default(),
            syllabic: true,
        });
    }
    let &(_, ipa, is_vowel) = TABLE.iter().find(|(a, _, _)| a.eq_ignore_ascii_case(base))?;
    if stress.is_some() && !is_vowel {
        // A digit on a consonant is malformed: CMUdict never writes one.
        return None;
    }
    let stress = stress.unwrap_or_default();
    // CMUdict writes the reduced vowels as the unstressed forms of AH and ER.
    let ipa = match (ipa, stress) {
        ("ʌ", Stress::Unstressed) => "ə",
        ("ɝ", Stress::Unstressed) => "ɚ",
        _ => ipa,
    };
    let entry: &'static Entry = lookup(ipa)?;
    Some(Parsed {
        entry,
        stress,
        syllabic: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet, Manner, Place};

    #[test]
    fn every_table_entry_resolves() {
        for (a, ipa, _) in TABLE {
            assert!(lookup(ipa).is_some(), "{a} → {ipa}");
        }
        for s in CMU39 {
            assert!(parse(s).is_some(), "{s}");
        }
    }

    #[test]
    fn stress_digits_and_reduced_vowels() {
        let p = |s| parse_symbol(s, Alphabet::Arpabet).ok();
        assert_eq!(
            p("AH1").map(|p| (p.ipa(), p.stress())),
            Some(("ʌ", Stress::Primary))
        );
        assert_eq!(
            p("AH0").map(|p| (p.ipa(), p.stress())),
            Some(("ə", Stress::Unstressed))
        );
        assert_eq!(p("ah2").map(|p| p.stress()), Some(Stress::Secondary));
        assert_eq!(p("ER0").map(|p| p.ipa()), Some("ɚ"));
        assert_eq!(p("ER1").map(|p| p.ipa()), Some("ɝ"));
        assert_eq!(p("IY").map(|p| p.stress()), Some(Stress::Unmarked));
        assert_eq!(p("B1"), None);
        assert_eq!(p("AH3"), None);
        assert_eq!(p("1"), None);
        assert_eq!(p("EN").map(|p| (p.ipa(), p.is_syllabic())), Some(("n", true)));
        assert_eq!(
            p("zh").map(|p| (p.manner(), p.place())),
            Some((Manner::Fricative, Some(Place::PostAlveolar)))
        );
    }
}
