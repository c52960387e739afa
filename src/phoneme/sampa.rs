//! SAMPA and X-SAMPA, case-sensitive: English SAMPA (the paper's notation and MAUS output)
//! plus the X-SAMPA symbols for other languages. Marks: `"` primary and `%` secondary stress
//! (a leading `'` is read as primary too), `=` or `_=` syllabic, `:` length, `~` nasal and
//! `_x` diacritics ignored. A vowel followed by `r`, `r\` or `` ` `` is r-coloured (`O:r` is
//! IPA `ɔːɹ`), as a British transcript writes the r of "door" that an American one pronounces.

use super::inventory::{lookup, lookup_long, lookup_rhotic, Entry};
use super::{Manner, Parsed, Stress};

/// SAMPA/X-SAMPA base symbol (no length, stress or diacritics) → canonical IPA.
/// English SAMPA `r` is the approximant ɹ (as in the paper); X-SAMPA's trill is not separable
/// from it in ASCII, and both map to the same viseme.
pub(crate) const TABLE: &[(&str, &str)] = &[
    // English SAMPA consonants.
    ("p", "p"),
    ("b", "b"),
    ("t", "t"),
    ("d", "d"),
    ("k", "k"),
    ("g", "ɡ"),
    ("f", "f"),
    ("v", "v"),
    ("T", "θ"),
    ("D", "ð"),
    ("s", "s"),
    ("z", "z"),
    ("S", "ʃ"),
    ("Z", "ʒ"),
    ("h", "h"),
    ("tS", "tʃ"),
    ("dZ", "dʒ"),
    ("m", "m"),
    ("n", "n"),
    ("N", "ŋ"),
    ("l", "l"),
    ("r", "ɹ"),
    ("w", "w"),
    ("j", "j"),
    // English SAMPA vowels.
    ("i", "i"),
    ("I", "ɪ"),
    ("e", "e"),
    ("E", "ɛ"),
    ("{", "æ"),
    ("A", "ɑ"),
    ("Q", "ɒ"),
    ("O", "ɔ"),
    ("U", "ʊ"),
    ("u", "u"),
    ("V", "ʌ"),
    ("@", "ə"),
    ("3", "ɜ"),
    // English SAMPA diphthongs (and the American `oU`).
    ("eI", "eɪ"),
    ("aI", "aɪ"),
    ("OI", "ɔɪ"),
    ("aU", "aʊ"),
    ("@U", "əʊ"),
    ("oU", "oʊ"),
    ("I@", "ɪə"),
    ("e@", "eə"),
    ("E@", "ɛə"),
    ("U@", "ʊə"),
    ("aI@", "aɪə"),
    ("aU@", "aʊə"),
    // X-SAMPA.
    ("r\\", "ɹ"),
    ("@`", "ɚ"),
    ("3`", "ɝ"),
    ("4", "ɾ"),
    ("?", "ʔ"),
    ("5", "ɫ"),
    ("x", "x"),
    ("G", "ɣ"),
    ("C", "ç"),
    ("j\\", "ʝ"),
    ("J", "ɲ"),
    ("L", "ʎ"),
    ("R", "ʁ"),
    ("R\\", "ʀ"),
    ("X", "χ"),
    ("B", "β"),
    ("p\\", "ɸ"),
    ("F", "ɱ"),
    ("P", "ʋ"),
    ("v\\", "ʋ"),
    ("ts", "ts"),
    ("dz", "dz"),
    ("pf", "pf"),
    ("s\\", "ɕ"),
    ("z\\", "ʑ"),
    ("ts\\", "tɕ"),
    ("dz\\", "dʑ"),
    ("s`", "ʂ"),
    ("z`", "ʐ"),
    ("t`", "ʈ"),
    ("d`", "ɖ"),
    ("n`", "ɳ"),
    ("l`", "ɭ"),
    ("r`", "ɽ"),
    ("r\\`", "ɻ"),
    ("c", "c"),
    ("J\\", "ɟ"),
    ("q", "q"),
    ("G\\", "ɢ"),
    ("N\\", "ɴ"),
    ("h\\", "ɦ"),
    ("X\\", "ħ"),
    ("?\\", "ʕ"),
    ("K", "ɬ"),
    ("K\\", "ɮ"),
    ("W", "ʍ"),
    ("H", "ɥ"),
    ("M\\", "ɰ"),
    ("a", "a"),
    ("o", "o"),
    ("y", "y"),
    ("Y", "ʏ"),
    ("2", "ø"),
    ("9", "œ"),
    ("&", "ɶ"),
    ("M", "ɯ"),
    ("7", "ɤ"),
    ("1", "ɨ"),
    ("}", "ʉ"),
    ("8", "ɵ"),
    ("6", "ɐ"),
    ("@\\", "ɘ"),
    ("I\\", "ᵻ"),
    ("U\\", "ʊ"),
];

/// The English SAMPA inventory (the issue's list), for tests.
#[cfg(test)]
pub(crate) const ENGLISH: &[&str] = &[
    "p", "b", "t", "d", "k", "g", "f", "v", "T", "D", "s", "z", "S", "Z", "h", "tS", "dZ", "m", "n", "N",
    "l", "r", "w", "j", "i:", "I", "e", "E", "{", "A:", "Q", "O:", "U", "u:", "V", "@", "3:", "eI", "aI",
    "OI", "aU", "@U", "I@", "e@", "U@",
];

fn base(s: &str) -> Option<&'static Entry> {
    let &(_, ipa) = TABLE.iter().find(|(x, _)| *x == s)?;
    lookup(ipa)
}

/// `s` without its length mark, resolved, lengthened when it had one.
fn with_length(s: &str) -> Option<&'static Entry> {
    match s.strip_suffix(':') {
        Some(short) if !short.is_empty() => base(short).map(lookup_long),
        _ => base(s),
    }
}

/// Parses a trimmed, non-silence SAMPA/X-SAMPA symbol.
pub(crate) fn parse(s: &str) -> Option<Parsed> {
    let (stress, rest) = match s.chars().next() {
        Some('"') | Some('\'') => (Stress::Primary, s.get(1..)?),
        Some('%') => (Stress::Secondary, s.get(1..)?),
        _ => (Stress::Unmarked, s),
    };
    let mut syllabic = false;
    let mut rest = rest;
    for mark in ["_=", "="] {
        if let Some(r) = rest.strip_suffix(mark) {
            rest = r;
            syllabic = true;
            break;
        }
    }
    // X-SAMPA diacritics follow an underscore (`t_h`, `a_~`); a leading `_` is silence and was
    // handled before, so cut at the first underscore after position 0.
    if let Some(i) = rest.get(1..).and_then(|r| r.find('_')) {
        rest = rest.get(..i + 1)?;
    }
    let rest = rest.trim_end_matches('~');
    let rest = rest.strip_suffix(":\\").unwrap_or(rest); // half-long
    if rest.is_empty() {
        return None;
    }
    let entry = with_length(rest).or_else(|| rhotic(rest))?;
    Some(Parsed {
        entry,
        stress,
        syllabic,
    })
}

/// `O:r`, `O:r\`, ``O:` ``: an r-coloured vowel written as vowel + r.
fn rhotic(s: &str) -> Option<&'static Entry> {
    let vowel = s
        .strip_suffix("r\\")
        .or_else(|| s.strip_suffix('r'))
        .or_else(|| s.strip_suffix('`'))?;
    let v = with_length(vowel)?;
    if v.manner != Manner::Vowel {
        return None;
    }
    lookup_rhotic(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet};

    #[test]
    fn every_table_entry_resolves() {
        for (x, ipa) in TABLE {
            assert!(lookup(ipa).is_some(), "{x} → {ipa}");
            assert_eq!(parse(x).map(|p| p.entry.ipa), Some(*ipa), "{x}");
        }
        for s in ENGLISH {
            assert!(parse(s).is_some(), "{s}");
        }
    }

    #[test]
    fn marks() {
        let p = |s| parse_symbol(s, Alphabet::Sampa).ok();
        assert_eq!(
            p("\"A:").map(|p| (p.ipa(), p.stress())),
            Some(("ɑː", Stress::Primary))
        );
        assert_eq!(
            p("%@U").map(|p| (p.ipa(), p.stress())),
            Some(("əʊ", Stress::Secondary))
        );
        assert_eq!(p("n=").map(|p| (p.ipa(), p.is_syllabic())), Some(("n", true)));
        assert_eq!(p("l_=").map(|p| p.is_syllabic()), Some(true));
        assert_eq!(p("t_h").map(|p| p.ipa()), Some("t"));
        assert_eq!(p("a~").map(|p| p.ipa()), Some("a"));
        assert_eq!(p("{:").map(|p| p.ipa()), Some("æ"));
        assert_eq!(
            p("O:r").map(|p| (p.ipa(), p.is_rhotic_vowel())),
            Some(("ɔːɹ", true))
        );
        assert_eq!(p("A:r\\").map(|p| p.ipa()), Some("ɑːɹ"));
        assert_eq!(p("@`").map(|p| p.ipa()), Some("ɚ"));
        assert_eq!(p("3:").map(|p| p.ipa()), Some("ɜː"));
        assert_eq!(p("tr"), None);
        assert_eq!(p("\""), None);
        assert_eq!(p("AA"), None);
    }
}
