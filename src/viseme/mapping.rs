//! Phoneme → viseme mapping: the table documented in the parent module.

use super::Viseme;
use crate::phoneme::{Manner, Phone, Place};

/// One part of a phone's viseme sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisemePart {
    /// The viseme.
    pub viseme: Viseme,
    /// Its share of the phone's duration, in (0, 1]; the parts of a split sum to 1.
    pub fraction: f32,
}

/// The visemes of one phone, in time order: one part, or two or three for diphthongs,
/// triphthongs and r-coloured vowels. A fixed array, no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisemeSplit {
    parts: [VisemePart; VisemeSplit::MAX_PARTS],
    len: u8,
}

/// A fraction in [0.05, 0.95]; NaN becomes 0.5. Keeps both parts of a split visible.
fn clamp_fraction(f: f32) -> f32 {
    if f.is_nan() {
        0.5
    } else {
        f.clamp(0.05, 0.95)
    }
}

impl VisemeSplit {
    /// Most parts a phone maps to.
    pub const MAX_PARTS: usize = 3;

    /// The whole duration as one viseme.
    pub const fn single(viseme: Viseme) -> Self {
        let part = VisemePart {
            viseme,
            fraction: 1.0,
        };
        Self {
            parts: [part; Self::MAX_PARTS],
            len: 1,
        }
    }

    /// `first` for `first_fraction` of the duration (clamped to [0.05, 0.95]), then `second`.
    pub fn pair(first: Viseme, second: Viseme, first_fraction: f32) -> Self {
        let f = clamp_fraction(first_fraction);
        let a = VisemePart {
            viseme: first,
            fraction: f,
        };
        let b = VisemePart {
            viseme: second,
            fraction: 1.0 - f,
        };
        Self {
            parts: [a, b, b],
            len: 2,
        }
    }

    /// Three visemes with the given fractions of the first two (each clamped; the third gets
    /// the rest, at least 0.05).
    pub fn triple(visemes: [Viseme; 3], first: f32, second: f32) -> Self {
        let a = clamp_fraction(first);
        let b = clamp_fraction(second).min(0.95 - a).max(0.0);
        let c = 1.0 - a - b;
        let [va, vb, vc] = visemes;
        let part = |viseme, fraction| VisemePart { viseme, fraction };
        Self {
            parts: [part(va, a), part(vb, b), part(vc, c)],
            len: 3,
        }
    }

    /// The parts, in time order (1 to [`VisemeSplit::MAX_PARTS`]).
    pub fn parts(&self) -> &[VisemePart] {
        self.parts
            .get(..usize::from(self.len))
            .unwrap_or(&self.parts[..1])
    }

    /// Number of parts.
    pub fn len(&self) -> usize {
        self.parts().len()
    }

    /// Always `false`: a split has at least one part.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The first (or only) viseme.
    pub fn first(&self) -> Viseme {
        self.parts[0].viseme
    }

    /// The visemes, in time order.
    pub fn visemes(&self) -> impl Iterator<Item = Viseme> + '_ {
        self.parts().iter().map(|p| p.viseme)
    }

    /// Each part's time span within `[start, end]` (seconds), in order; the last part ends
    /// exactly at `end`.
    pub fn spans(&self, start: f64, end: f64) -> impl Iterator<Item = (Viseme, f64, f64)> + '_ {
        let duration = end - start;
        let n = self.len();
        let mut t = start;
        self.parts().iter().enumerate().map(move |(i, p)| {
            let from = t;
            let to = if i + 1 == n {
                end
            } else {
                from + duration * f64::from(p.fraction)
            };
            t = to;
            (p.viseme, from, to)
        })
    }
}

/// A diphthong or triphthong's viseme parts and default first-part fractions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiphthongEntry {
    /// Canonical IPA spelling ([`Phone::ipa`]).
    pub ipa: &'static str,
    /// The visemes in order; the third is `None` for a diphthong.
    pub visemes: (Viseme, Viseme, Option<Viseme>),
    /// Fraction of the duration for the first part (and, for triphthongs, the second).
    pub fractions: (f32, f32),
}

const fn d2(ipa: &'static str, a: Viseme, b: Viseme) -> DiphthongEntry {
    DiphthongEntry {
        ipa,
        visemes: (a, b, None),
        fractions: (0.5, 0.5),
    }
}

const fn d3(ipa: &'static str, a: Viseme, b: Viseme, c: Viseme) -> DiphthongEntry {
    DiphthongEntry {
        ipa,
        visemes: (a, b, Some(c)),
        fractions: (0.4, 0.3),
    }
}

use Viseme::{Aaa, Ahh, Ehh, Fff, Gk, Iee, Mmm, Ohh, Rrr, Schwa, Ssh, Sss, Th, Ttt, Uuu};

/// Every diphthong and triphthong of the phone inventory, with its viseme parts.
pub static DIPHTHONGS: &[DiphthongEntry] = &[
    d2("eɪ", Ehh, Iee),
    d2("aɪ", Ahh, Iee),
    d2("ɔɪ", Ohh, Iee),
    d2("aʊ", Ahh, Uuu),
    d2("oʊ", Ohh, Uuu),
    d2("əʊ", Ohh, Uuu),
    d2("ɪə", Iee, Schwa),
    d2("eə", Ehh, Schwa),
    d2("ɛə", Ehh, Schwa),
    d2("ʊə", Uuu, Schwa),
    d2("iə", Iee, Schwa),
    d2("uə", Uuu, Schwa),
    d2("ai", Ahh, Iee),
    d2("au", Ahh, Uuu),
    d2("ei", Ehh, Iee),
    d2("ou", Ohh, Uuu),
    d2("oi", Ohh, Iee),
    d2("ɔʏ", Ohh, Uuu),
    d2("ɛɪ", Ehh, Iee),
    d2("œy", Ohh, Uuu),
    d2("ʌʊ", Ahh, Uuu),
    d2("ɑɪ", Ahh, Iee),
    d2("ɑʊ", Ahh, Uuu),
    d2("eʊ", Ehh, Uuu),
    d2("ɪʊ", Iee, Uuu),
    d3("aɪə", Ahh, Iee, Schwa),
    d3("aʊə", Ahh, Uuu, Schwa),
    d3("eɪə", Ehh, Iee, Schwa),
    d3("ɔɪə", Ohh, Iee, Schwa),
    d3("əʊə", Ohh, Uuu, Schwa),
    d3("aɪɚ", Ahh, Iee, Rrr),
    d3("aʊɚ", Ahh, Uuu, Rrr),
];

/// Tunable parts of the mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappingConfig {
    /// First-part fraction for every two-part diphthong; `None` uses [`DIPHTHONGS`] (0.5).
    pub diphthong_split: Option<f32>,
    /// The vowel's fraction of an r-coloured vowel (the rest is `RRR`). Default 0.5.
    pub rhotic_split: f32,
}

impl Default for MappingConfig {
    fn default() -> Self {
        Self {
            diphthong_split: None,
            rhotic_split: 0.5,
        }
    }
}

/// The viseme of a monophthong or consonant, by canonical IPA; `None` for diphthongs,
/// r-coloured vowels and spellings outside the table.
pub(crate) fn single_viseme(ipa: &str) -> Option<Viseme> {
    use Viseme::{L, N};
    Some(match ipa {
        "_" => Viseme::Rest,
        "æ" | "a" | "aː" => Aaa,
        "ɑ" | "ɑː" | "ʌ" | "ɒ" | "ɒː" => Ahh,
        "e" | "eː" | "ɛ" | "ɛː" => Ehh,
        "i" | "iː" | "ɪ" | "ɨ" | "ɯ" | "j" => Iee,
        "ɔ" | "ɔː" | "o" | "oː" | "ø" | "øː" | "œ" | "ɶ" => Ohh,
        "u" | "uː" | "ʊ" | "ʉ" | "ʉː" | "y" | "yː" | "ʏ" | "w" | "ʍ" | "ɥ" => Uuu,
        "ə" | "ɜ" | "ɜː" | "ɐ" | "ᵻ" | "ɘ" | "ɵ" | "ɤ" => Schwa,
        "p" | "b" | "m" | "ɸ" | "β" => Mmm,
        "f" | "v" | "ɱ" | "ʋ" | "pf" => Fff,
        "θ" | "ð" => Th,
        "t" | "d" | "ɾ" | "ʈ" | "ɖ" => Ttt,
        "s" | "z" | "ts" | "dz" => Sss,
        "ʃ" | "ʒ" | "tʃ" | "dʒ" | "ʂ" | "ʐ" | "ɕ" | "ʑ" | "tɕ" | "dʑ" | "ʈʂ" | "ɖʐ" => Ssh,
        "k" | "ɡ" | "ŋ" | "c" | "ɟ" | "q" | "ɢ" | "ɴ" | "ʔ" | "h" | "ɦ" | "x" | "ɣ" | "χ" | "ʁ" | "ħ"
        | "ʕ" | "ç" | "ʝ" | "ɰ" | "ʀ" => Gk,
        "l" | "ɫ" | "ɭ" | "ʎ" | "ɬ" | "ɮ" => L,
        "n" | "ɳ" | "ɲ" => N,
        "ɹ" | "r" | "ɻ" | "ɽ" => Rrr,
        _ => return None,
    })
}

/// Last-resort viseme from the classes, for a phone outside the table (none in the current
/// inventory; a test checks that).
fn by_class(phone: &Phone) -> Viseme {
    match (phone.manner(), phone.place()) {
        (Manner::Silence, _) => Viseme::Rest,
        (Manner::Vowel | Manner::Diphthong, _) => Schwa,
        (_, Some(Place::Bilabial)) => Mmm,
        (_, Some(Place::Labiodental)) => Fff,
        (_, Some(Place::Dental)) => Th,
        (Manner::Nasal, _) => Viseme::N,
        (Manner::Liquid, _) => Viseme::L,
        (Manner::Fricative | Manner::Affricate, Some(Place::Alveolar)) => Sss,
        (_, Some(Place::Alveolar)) => Ttt,
        (_, Some(Place::PostAlveolar)) => Ssh,
        (Manner::Glide, Some(Place::Palatal)) => Iee,
        _ => Gk,
    }
}

/// The visemes of `phone` with the default [`MappingConfig`].
pub fn visemes_for(phone: &Phone) -> VisemeSplit {
    visemes_for_with(phone, &MappingConfig::default())
}

/// The visemes of `phone`: silence → `Rest`; diphthongs by [`DIPHTHONGS`]; r-coloured vowels
/// → vowel + `RRR`; everything else one viseme. Never panics or allocates.
pub fn visemes_for_with(phone: &Phone, config: &MappingConfig) -> VisemeSplit {
    let ipa = phone.ipa();
    // Only diphthongs have a [`DIPHTHONGS`] entry (a test checks it for the whole inventory),
    // so the other phones skip the search (the timeline splits every phoneme at each rebuild).
    if phone.manner() == Manner::Diphthong {
        if let Some(d) = DIPHTHONGS.iter().find(|d| d.ipa == ipa) {
            return match d.visemes {
                (a, b, None) => VisemeSplit::pair(a, b, config.diphthong_split.unwrap_or(d.fractions.0)),
                (a, b, Some(c)) => VisemeSplit::triple([a, b, c], d.fractions.0, d.fractions.1),
            };
        }
    }
    if phone.is_rhotic_vowel() {
        let vowel = match ipa {
            "ɚ" | "ɝ" => Some(Schwa),
            _ => ipa.strip_suffix('ɹ').and_then(single_viseme),
        };
        return VisemeSplit::pair(vowel.unwrap_or(Schwa), Rrr, config.rhotic_split);
    }
    VisemeSplit::single(single_viseme(ipa).unwrap_or_else(|| by_class(phone)))
}

/// The main viseme of `phone`: the first part of [`visemes_for`].
pub fn viseme_for(phone: &Phone) -> Viseme {
    visemes_for(phone).first()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet};

    fn names(split: &VisemeSplit) -> Vec<&'static str> {
        split.visemes().map(Viseme::name).collect()
    }

    #[test]
    fn every_phone_has_an_explicit_mapping() {
        for phone in Phone::inventory() {
            let ipa = phone.ipa();
            let explicit = single_viseme(ipa).is_some()
                || DIPHTHONGS.iter().any(|d| d.ipa == ipa)
                || phone.is_rhotic_vowel();
            assert!(explicit, "{ipa} falls back to its class");
            if phone.is_rhotic_vowel() && !phone.manner().eq(&Manner::Diphthong) {
                let base = ipa.strip_suffix('ɹ');
                assert!(
                    matches!(ipa, "ɚ" | "ɝ") || base.and_then(single_viseme).is_some(),
                    "{ipa}"
                );
            }
            // A diphthong entry exists for exactly the diphthongs.
            assert_eq!(
                DIPHTHONGS.iter().any(|d| d.ipa == ipa),
                phone.manner() == Manner::Diphthong,
                "{ipa}"
            );
        }
        assert!(DIPHTHONGS
            .iter()
            .all(|d| Phone::inventory().any(|p| p.ipa() == d.ipa)));
    }

    #[test]
    fn splits_sum_to_one() {
        let configs = [
            MappingConfig::default(),
            MappingConfig {
                diphthong_split: Some(0.75),
                rhotic_split: 0.6,
            },
            MappingConfig {
                diphthong_split: Some(f32::NAN),
                rhotic_split: 7.0,
            },
        ];
        for config in &configs {
            for phone in Phone::inventory() {
                let split = visemes_for_with(&phone, config);
                let sum: f32 = split.parts().iter().map(|p| p.fraction).sum();
                assert!((sum - 1.0).abs() < 1e-6, "{} sums to {sum}", phone.ipa());
                assert!(split.parts().iter().all(|p| p.fraction > 0.0));
                assert_eq!(
                    split.len() > 1,
                    phone.manner() == Manner::Diphthong || phone.is_rhotic_vowel()
                );
            }
        }
        let p = parse_symbol("aI", Alphabet::Sampa).unwrap_or(Phone::SILENCE);
        let s = visemes_for_with(
            &p,
            &MappingConfig {
                diphthong_split: Some(0.75),
                ..MappingConfig::default()
            },
        );
        let spans: Vec<(Viseme, f64, f64)> = s.spans(1.0, 1.2).collect();
        assert_eq!(spans.len(), 2);
        assert!(spans.iter().all(|(_, a, b)| b > a));
        assert!((spans[0].2 - 1.15).abs() < 1e-6);
        assert_eq!(spans[1].2, 1.2);
    }

    #[test]
    fn rhotic_vowels_end_in_rrr() {
        for (s, a, want) in [
            ("oːɹ", Alphabet::Ipa, ["OHH", "RRR"]),
            ("ɑːɹ", Alphabet::Ipa, ["AHH", "RRR"]),
            ("ɛɹ", Alphabet::Ipa, ["EHH", "RRR"]),
            ("ɪɹ", Alphabet::Ipa, ["IEE", "RRR"]),
            ("ʊɹ", Alphabet::Ipa, ["UUU", "RRR"]),
            ("ɚ", Alphabet::Ipa, ["Schwa", "RRR"]),
            ("ER1", Alphabet::Arpabet, ["Schwa", "RRR"]),
            ("O:r", Alphabet::Sampa, ["OHH", "RRR"]),
            ("@`", Alphabet::Sampa, ["Schwa", "RRR"]),
        ] {
            let p = parse_symbol(s, a).unwrap_or(Phone::SILENCE);
            assert_eq!(names(&visemes_for(&p)), want, "{s}");
        }
        let fire = parse_symbol("aɪɚ", Alphabet::Ipa).unwrap_or(Phone::SILENCE);
        assert_eq!(names(&visemes_for(&fire)), ["AHH", "IEE", "RRR"]);
    }

    #[test]
    fn silence_is_rest_and_classes_fallback() {
        assert_eq!(viseme_for(&Phone::SILENCE), Viseme::Rest);
        assert_eq!(VisemeSplit::single(Viseme::Mmm).first(), Viseme::Mmm);
        assert!(!VisemeSplit::single(Viseme::Mmm).is_empty());
        let t = VisemeSplit::triple([Ahh, Iee, Schwa], 0.9, 0.9);
        let sum: f32 = t.parts().iter().map(|p| p.fraction).sum();
        assert!((sum - 1.0).abs() < 1e-6 && t.parts().iter().all(|p| p.fraction > 0.0));
    }
}
