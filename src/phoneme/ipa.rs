//! IPA as espeak-ng and the Montreal Forced Aligner print it.
//!
//! A symbol is normalised before lookup: stress marks (`ˈ ˌ`, ASCII `'` and `,`) are read and
//! removed; `:` becomes `ː`; ASCII `g` becomes `ɡ` (U+0261); ligatures (`ʧ ʤ ʦ`) are spelled
//! out; the syllabic marks U+0329/U+030D set the syllabic flag; tie bars, espeak-ng's
//! zero-width joiner, other combining diacritics (nasal `̃`, non-syllabic `̯` …), and modifier
//! letters (`ʰ ʲ ʷ ˠ ˤ ʼ`) are dropped, since a viseme cannot show them. MFA's spellings
//! (`aj ej ow aw ɔj əw`) map to the espeak-ng ones (`aɪ eɪ oʊ aʊ ɔɪ əʊ`).

use super::inventory::{lookup, Entry};
use super::small::SmallStr;
use super::{Parsed, Stress};

/// Longest normalised symbol accepted, in bytes (the longest phone, `aɪɚ`, takes 7).
const MAX_BYTES: usize = 32;

/// A normalised symbol.
struct Normalised {
    text: SmallStr<MAX_BYTES>,
    stress: Stress,
    syllabic: bool,
}

/// Zero-width characters espeak-ng and others use to tie or separate letters.
const fn is_joiner(c: char) -> bool {
    matches!(
        c,
        '\u{200B}' | '\u{200C}' | '\u{200D}' | '\u{2060}' | '\u{FEFF}' | '\u{0361}' | '\u{035C}'
    )
}

/// Characters dropped from a symbol: diacritics and marks a mouth shape cannot show.
const fn is_ignored(c: char) -> bool {
    matches!(c, '\u{0300}'..='\u{036F}') // combining diacritics (syllabic handled before)
        || matches!(
            c,
            'ʰ' | 'ʱ' | 'ʲ' | 'ʷ' | 'ˠ' | 'ˤ' | 'ⁿ' | 'ˡ' | 'ʼ' | 'ˀ' | 'ˑ' | '˺' | '.' | '‿' | '-'
        )
        || matches!(c, '\u{02E5}'..='\u{02E9}') // tone letters
        || is_joiner(c)
}

/// Single characters with a canonical replacement.
const fn replacement(c: char) -> Option<&'static str> {
    Some(match c {
        'g' => "ɡ",
        ':' => "ː",
        'ʧ' => "tʃ",
        'ʤ' => "dʒ",
        'ʦ' => "ts",
        'ʣ' => "dz",
        'ʨ' => "tɕ",
        'ʥ' => "dʑ",
        'ǝ' => "ə",
        'ɩ' => "ɪ",
        'ɷ' | 'ᴜ' => "ʊ",
        'α' => "ɑ",
        'ε' => "ɛ",
        'ł' => "ɫ",
        '˞' => "ɹ", // rhotic hook: ə˞ → əɹ → ɚ below
        'ã' => "a",
        'ẽ' => "e",
        'ĩ' => "i",
        'õ' => "o",
        'ũ' => "u",
        _ => return None,
    })
}

fn normalise(s: &str) -> Option<Normalised> {
    let mut out = Normalised {
        text: SmallStr::new(),
        stress: Stress::Unmarked,
        syllabic: false,
    };
    let mark = |out: &mut Normalised, stress| {
        if out.stress == Stress::Unmarked {
            out.stress = stress;
        }
    };
    for c in s.chars() {
        let ok = match c {
            'ˈ' | '\'' | 'ʹ' | '′' | '’' => {
                mark(&mut out, Stress::Primary);
                true
            }
            'ˌ' | ',' | '͵' => {
                mark(&mut out, Stress::Secondary);
                true
            }
            '\u{0329}' | '\u{030D}' => {
                out.syllabic = true;
                true
            }
            c if is_ignored(c) => true,
            c => match replacement(c) {
                Some(r) => out.text.push_str(r),
                None => out.text.push(c),
            },
        };
        if !ok {
            return None; // too long to be one phone
        }
    }
    (!out.text.is_empty()).then_some(out)
}

/// Spellings of other tools → canonical spelling.
const ALIASES: &[(&str, &str)] = &[
    // MFA English.
    ("aj", "aɪ"),
    ("aw", "aʊ"),
    ("ej", "eɪ"),
    ("ow", "oʊ"),
    ("ɔj", "ɔɪ"),
    ("oj", "ɔɪ"),
    ("əw", "əʊ"),
    // Rhotic hook and r-coloured spellings.
    ("əɹ", "ɚ"),
    ("ɜɹ", "ɝ"),
    ("ɜːɹ", "ɝ"),
    ("ɝː", "ɝ"),
    ("ɚː", "ɚ"),
    // espeak-ng ties its syllabic l as `ə‍l` (bottle).
    ("əl", "l"),
];

fn resolve(text: &str) -> Option<(&'static Entry, bool)> {
    if let Some(e) = lookup(text) {
        return Some((e, false));
    }
    if let Some(&(from, to)) = ALIASES.iter().find(|(from, _)| *from == text) {
        return lookup(to).map(|e| (e, from == "əl"));
    }
    // A length the table does not distinguish (`æː`, geminate `sː`) keeps the short phone.
    if text.contains('ː') {
        let mut short = SmallStr::<MAX_BYTES>::new();
        for c in text.chars().filter(|&c| c != 'ː') {
            short.push(c);
        }
        return lookup(short.as_str())
            .filter(|e| e.manner != super::Manner::Diphthong)
            .map(|e| (e, false));
    }
    None
}

/// Parses a trimmed, non-silence IPA symbol.
pub(crate) fn parse(s: &str) -> Option<Parsed> {
    let n = normalise(s)?;
    let (entry, syllabic) = resolve(n.text.as_str())?;
    Some(Parsed {
        entry,
        stress: n.stress,
        syllabic: n.syllabic || syllabic,
    })
}

/// Splits IPA text (`kˈɪdz ɑː‍ɹ tˈɔːkɪŋ`) into phone symbols, as slices of `text`.
///
/// Whitespace and espeak-ng's `_` separators (`--ipa=1`) split words and phones. When the text
/// ties its multi-letter phones (espeak-ng `--ipa=3` joins them with U+200D, others use the tie
/// bar `t͡ʃ`), exactly the tied letters form one phone; otherwise the longest run of up to
/// four letters that is one known vowel, diphthong, `tʃ` or `dʒ` wins (`aɪ`, `oːɹ`, `tʃ`;
/// but `dz` in `kɪdz` stays two phones). Stress marks stay with the
/// phone they precede; diacritics and length marks with the letter they follow. A letter that
/// is no known phone comes out alone, so [`parse_symbol`](super::parse_symbol) can report it.
///
/// Never allocates; the iterator borrows `text`.
pub fn split_ipa(text: &str) -> IpaSplit<'_> {
    IpaSplit {
        rest: text,
        tied: text.chars().any(is_joiner),
    }
}

/// Iterator returned by [`split_ipa`].
#[derive(Clone, Debug)]
pub struct IpaSplit<'a> {
    rest: &'a str,
    tied: bool,
}

/// A character that belongs to the letter before it: length, rhotic hook, diacritics.
fn is_trailing(c: char) -> bool {
    matches!(c, 'ː' | ':' | '˞') || (is_ignored(c) && !is_joiner(c) && !is_separator(c))
}

const fn is_stress(c: char) -> bool {
    matches!(c, 'ˈ' | 'ˌ' | '\'')
}

fn is_separator(c: char) -> bool {
    c.is_whitespace() || matches!(c, '_' | '.' | '-' | ',' | '|' | '‖')
}

impl<'a> Iterator for IpaSplit<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let s = self.rest.trim_start_matches(is_separator);
        if s.is_empty() {
            self.rest = s;
            return None;
        }
        let mut it = s.char_indices().peekable();
        let mut offset = 0; // byte offset just past what has been consumed
        while let Some(&(i, c)) = it.peek() {
            if !is_stress(c) {
                break;
            }
            it.next();
            offset = i + c.len_utf8();
        }
        // Ends of the first up-to-four letter groups (a letter, its trailing marks, and in
        // tied text the letters joined to it).
        let mut ends = [0usize; 4];
        let mut count = 0;
        while count < ends.len() {
            match it.peek() {
                Some(&(_, c)) if !is_separator(c) && !is_stress(c) => {}
                _ => break,
            }
            if let Some((i, c)) = it.next() {
                offset = i + c.len_utf8();
            }
            while let Some(&(j, d)) = it.peek() {
                if is_trailing(d) {
                    it.next();
                    offset = j + d.len_utf8();
                } else if is_joiner(d) {
                    it.next();
                    offset = j + d.len_utf8();
                    if let Some(&(k, e)) = it.peek() {
                        if !is_separator(e) {
                            it.next();
                            offset = k + e.len_utf8();
                        }
                    }
                } else {
                    break;
                }
            }
            if let Some(slot) = ends.get_mut(count) {
                *slot = offset;
            }
            count += 1;
            if self.tied {
                break; // tied text: one letter group is one phone
            }
        }
        let take = if count == 0 {
            offset // stress marks with no letter: hand them on, so the caller sees them
        } else {
            let single = ends.first().copied().unwrap_or(offset);
            let known = |e: &usize| {
                s.get(..*e).and_then(parse).is_some_and(|p| {
                    // Untied letters merge into vowels and tʃ dʒ only: English `kɪdz` is
                    // d + z, while a German `ts` is printed tied.
                    *e == single || p.entry.manner.is_vowel() || matches!(p.entry.ipa, "tʃ" | "dʒ")
                }) && *e > 0
            };
            let mut candidates = ends.iter().take(count).rev();
            candidates
                .find(|e| known(e))
                .or_else(|| ends.first())
                .copied()
                .unwrap_or(offset)
        };
        let take = if take > 0 && s.is_char_boundary(take) {
            take
        } else {
            s.len()
        };
        let (sym, rest) = s.split_at(take);
        self.rest = rest;
        Some(sym)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet, Manner, Phone, Place};

    fn ipa(s: &str) -> Option<Phone> {
        parse_symbol(s, Alphabet::Ipa).ok()
    }

    #[test]
    fn espeak_inventory() {
        let all = "ə ɪ iː ɛ æ ɑː ɒ ɔː ʊ uː ʌ ɜː eɪ aɪ ɔɪ aʊ oʊ əʊ ɪə eə ʊə ɚ ᵻ ɐ i ɾ ʔ ɹ l n m ŋ \
                   θ ð s z ʃ ʒ tʃ dʒ h w j p b t d k ɡ g f v aɪə oːɹ ɑːɹ ɛɹ ɪɹ ʊɹ n̩ l̩";
        for s in all.split_whitespace() {
            assert!(ipa(s).is_some(), "{s}");
        }
    }

    #[test]
    fn normalisation() {
        assert_eq!(ipa("g"), ipa("ɡ"));
        assert_eq!(
            ipa("'a\u{200D}ɪ").map(|p| (p.ipa(), p.stress())),
            Some(("aɪ", Stress::Primary))
        );
        assert_eq!(
            ipa("ˌoː\u{200D}ɹ").map(|p| (p.ipa(), p.stress())),
            Some(("oːɹ", Stress::Secondary))
        );
        assert_eq!(ipa("t͡ʃ").map(|p| p.ipa()), Some("tʃ"));
        assert_eq!(ipa("ʧ").map(|p| p.ipa()), Some("tʃ"));
        assert_eq!(ipa("tʰ").map(|p| p.ipa()), Some("t"));
        assert_eq!(ipa("ɔ̃").map(|p| p.ipa()), Some("ɔ"));
        assert_eq!(ipa("a:").map(|p| p.ipa()), Some("aː"));
        assert_eq!(ipa("æː").map(|p| p.ipa()), Some("æ"));
        assert_eq!(ipa("ə˞").map(|p| p.ipa()), Some("ɚ"));
        assert_eq!(ipa("ɫ̩").map(|p| (p.ipa(), p.is_syllabic())), Some(("ɫ", true)));
        assert_eq!(
            ipa("ə\u{200D}l").map(|p| (p.ipa(), p.is_syllabic())),
            Some(("l", true))
        );
        assert_eq!(ipa("aj").map(|p| p.ipa()), Some("aɪ"));
        assert_eq!(ipa("ow").map(|p| p.ipa()), Some("oʊ"));
        assert_eq!(
            ipa("ç").map(|p| (p.manner(), p.place())),
            Some((Manner::Fricative, Some(Place::Palatal)))
        );
        assert_eq!(ipa("ˈ"), None);
        assert_eq!(ipa("q̃ʰ").map(|p| p.ipa()), Some("q"));
        assert_eq!(ipa("xyz"), None);
    }

    fn split(s: &str) -> Vec<&str> {
        split_ipa(s).collect()
    }

    #[test]
    fn splits_espeak_output() {
        // `espeak-ng -q --ipa=3 -v en-us "kids are talking by the door"`
        let tied = "kˈɪdz ɑː\u{200D}ɹ tˈɔːkɪŋ ba\u{200D}ɪ ðə dˈoː\u{200D}ɹ";
        assert_eq!(
            split(tied),
            [
                "k",
                "ˈɪ",
                "d",
                "z",
                "ɑː\u{200D}ɹ",
                "t",
                "ˈɔː",
                "k",
                "ɪ",
                "ŋ",
                "b",
                "a\u{200D}ɪ",
                "ð",
                "ə",
                "d",
                "ˈoː\u{200D}ɹ"
            ]
        );
        // `--ipa` (untied): longest match.
        assert_eq!(
            split("kˈɪdz ɑːɹ baɪ dˈoːɹ"),
            ["k", "ˈɪ", "d", "z", "ɑːɹ", "b", "aɪ", "d", "ˈoːɹ"]
        );
        // `--ipa=1`: underscores.
        assert_eq!(split("k_ˈɪ_d_z"), ["k", "ˈɪ", "d", "z"]);
        assert_eq!(split("bˈʌʔn̩"), ["b", "ˈʌ", "ʔ", "n̩"]);
        assert_eq!(
            split("t\u{200D}svˈa\u{200D}ɪ"),
            ["t\u{200D}s", "v", "ˈa\u{200D}ɪ"]
        );
        assert_eq!(split(""), Vec::<&str>::new());
        assert_eq!(split("  ˈ "), ["ˈ"]);
        for sym in split("kˈɪdz ɑːɹ tˈɔːkɪŋ baɪ ðə dˈoːɹ həlˈoʊ fˈaɪɚ") {
            assert!(ipa(sym).is_some(), "{sym}");
        }
    }
}
