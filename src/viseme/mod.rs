//! The paper's viseme set (after JALI) and the phoneme → viseme mapping.
//!
//! [`visemes_for`] maps a [`Phone`](crate::phoneme::Phone) to one, two or three visemes with
//! their shares of its duration ([`VisemeSplit`]); the table and its departures from the paper
//! are documented below.
//!
//! # Mapping (paper section 3.2)
//!
//! Many-to-one, diphthongs to a pair of visemes with the duration split, r-coloured vowels to
//! vowel + `RRR`. The table is written over canonical IPA, so ARPAbet, SAMPA and IPA input
//! share it. Decisions, and where they differ from the paper or the authors' prototype:
//!
//! | visemes | phones | note |
//! |---|---|---|
//! | `AAA` | æ a aː | the widest jaw; the prototype maps SAMPA `{` here |
//! | `AHH` | ɑ ɑː ʌ ɒ | Figure 5 prints `A:` → AHH (the prototype code has AAA, and `V` ʌ → Schwa); ʌ and ɒ open the jaw like ɑ |
//! | `EHH` | e ɛ (and long) | |
//! | `IEE` | i ɪ ɨ ɯ, glide j | the prototype maps MAUS `j` to UUU, apparently a slip; the design says IEE |
//! | `OHH` | ɔ o ø œ ɶ (and long) | rounded mid vowels |
//! | `UUU` | u ʊ ʉ y ʏ, glides w ʍ ɥ | |
//! | `Schwa` | ə ɜ ɐ ᵻ ɘ ɵ ɤ | Figure 5 `@` → Schwa; Figure 1 prints `@` → AHH (see below) |
//! | `MMM` | p b m ɸ β | |
//! | `FFF` | f v ɱ ʋ pf | |
//! | `TH` | θ ð | the prototype maps SAMPA `T` to T, apparently a slip; the paper splits TTH into TTT and TH |
//! | `TTT` | t d ɾ ʈ ɖ | the paper's figures write `T` |
//! | `SSS` | s z ts dz | |
//! | `SSH` | ʃ ʒ tʃ dʒ ʂ ʐ ɕ ʑ tɕ dʑ ʈʂ ɖʐ | |
//! | `GK` | k ɡ ŋ c ɟ q ɢ ɴ ʔ h ɦ x ɣ χ ʁ ħ ʕ ç ʝ ɰ ʀ | h → GK and `N` → GK as in the paper |
//! | `L` | l ɫ ɭ ʎ ɬ ɮ | |
//! | `N` | n ɳ ɲ | |
//! | `RRR` | ɹ r ɻ ɽ | |
//! | `Rest` | silence | |
//!
//! Diphthongs split by [`DIPHTHONGS`]: `eɪ` → EHH IEE, `aɪ` → AHH IEE (Figure 5: `aI` → AHH
//! IEE), `ɔɪ` → OHH IEE, `aʊ` → AHH UUU, `oʊ`/`əʊ` → OHH UUU (Figure 1: `@U` → OHH UUU),
//! `ɪə` → IEE Schwa, `eə` → EHH Schwa, `ʊə` → UUU Schwa; triphthongs take three parts.
//! Every first part defaults to 0.5 of the duration. The prototype's 75/25 branch
//! (`CoarticulationEnhancement.AddDiphoneVisemes`) tests whether the diphthong's *name* is a
//! consonant, which never holds, so it always splits 50/50; [`MappingConfig::diphthong_split`]
//! sets another fraction.
//!
//! R-coloured vowels (`ɚ ɝ`, espeak-ng `oːɹ ɑːɹ ɛɹ`, ARPAbet `ER`, SAMPA `O:r`) are the vowel's
//! viseme then `RRR` ([`MappingConfig::rhotic_split`], default 0.5): `ɚ` → Schwa RRR.
//!
//! Two discrepancies in the paper:
//! - Figure 5 prints 16 SAMPA symbols ending in a plain `O:` ("door") but 18 visemes ending in
//!   `OHH RRR` (16 phones give 17 visemes with the `aI` split): the transcript it was made
//!   from carried the r. Write the last symbol `O:r` (one r-coloured phone) or `O: r` (two
//!   phones) to get the printed line; a plain `O:` gives `OHH`.
//! - Figure 1 maps "hello" `h@l@U` to `GK AHH L OHH UUU`, with `@` → AHH, while Figure 5 and the
//!   prototype map `@` → Schwa. We use Schwa throughout.
//!
//! Thread safety: everything here is plain data; any thread may use it.

mod mapping;

use std::fmt;

pub use mapping::{
    viseme_for, visemes_for, visemes_for_with, DiphthongEntry, MappingConfig, VisemePart, VisemeSplit,
    DIPHTHONGS,
};

/// One mouth shape of the paper's set (Charalambous et al. 2019, Fig. 3; the authors' Unity
/// prototype), plus [`Viseme::Rest`]. [`Viseme::name`] gives the paper's spelling (`AAA`, `Schwa`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Viseme {
    /// Mouth at rest (silence, pauses).
    Rest = 0,
    /// Widest open vowel, as in "cat" (æ a).
    Aaa,
    /// Open back vowel, as in "father", "cup", "lot" (ɑ ʌ ɒ; SAMPA `A:` per the paper's Fig. 5).
    Ahh,
    /// Mid front vowel, as in "bed" (ɛ e).
    Ehh,
    /// Close front spread vowel, as in "see", "kid" (i ɪ), and j.
    Iee,
    /// Rounded mid vowel, as in "thought", "door" (ɔ o).
    Ohh,
    /// Close rounded vowel, as in "boot", "put" (u ʊ), and w.
    Uuu,
    /// The neutral central vowel (ə ɜ), and reduced vowels in fast speech.
    Schwa,
    /// Bilabial closure: p b m.
    Mmm,
    /// Labiodental: f v.
    Fff,
    /// Dental: θ ð.
    Th,
    /// Alveolar stop: t d.
    Ttt,
    /// Alveolar sibilant: s z.
    Sss,
    /// Post-alveolar: ʃ ʒ tʃ dʒ.
    Ssh,
    /// Velar and glottal: k g ŋ h ʔ (tongue only).
    Gk,
    /// Lateral l (tongue only).
    L,
    /// Alveolar nasal n (tongue only).
    N,
    /// Rhotic ɹ r.
    Rrr,
}

impl Viseme {
    /// Every viseme, in declaration order (`Rest` first). Its index is `viseme as usize`.
    pub const ALL: [Viseme; 18] = [
        Viseme::Rest,
        Viseme::Aaa,
        Viseme::Ahh,
        Viseme::Ehh,
        Viseme::Iee,
        Viseme::Ohh,
        Viseme::Uuu,
        Viseme::Schwa,
        Viseme::Mmm,
        Viseme::Fff,
        Viseme::Th,
        Viseme::Ttt,
        Viseme::Sss,
        Viseme::Ssh,
        Viseme::Gk,
        Viseme::L,
        Viseme::N,
        Viseme::Rrr,
    ];

    /// Number of visemes, `Rest` included.
    pub const COUNT: usize = Self::ALL.len();

    /// The paper's spelling: `Rest AAA AHH EHH IEE OHH UUU Schwa MMM FFF TH TTT SSS SSH GK L N RRR`.
    pub const fn name(self) -> &'static str {
        match self {
            Viseme::Rest => "Rest",
            Viseme::Aaa => "AAA",
            Viseme::Ahh => "AHH",
            Viseme::Ehh => "EHH",
            Viseme::Iee => "IEE",
            Viseme::Ohh => "OHH",
            Viseme::Uuu => "UUU",
            Viseme::Schwa => "Schwa",
            Viseme::Mmm => "MMM",
            Viseme::Fff => "FFF",
            Viseme::Th => "TH",
            Viseme::Ttt => "TTT",
            Viseme::Sss => "SSS",
            Viseme::Ssh => "SSH",
            Viseme::Gk => "GK",
            Viseme::L => "L",
            Viseme::N => "N",
            Viseme::Rrr => "RRR",
        }
    }

    /// Parses the paper's spelling, case-insensitively (`"aaa"`, `"Schwa"`, `"T"` for `TTT`).
    pub fn from_name(name: &str) -> Option<Viseme> {
        let upper = name.trim().to_ascii_uppercase();
        if upper == "T" {
            return Some(Viseme::Ttt);
        }
        Self::ALL
            .iter()
            .copied()
            .find(|v| v.name().eq_ignore_ascii_case(&upper))
    }

    /// This viseme's index in [`Viseme::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Lip-heavy: `UUU OHH SSH`, the prototype's set (`LipHeavy.cs`); these get the longer
    /// onset/offset. JALI's set also has W, SZ and JY, which this viseme set folds into
    /// `UUU`, `SSS` and `SSH`/`IEE`, so they are not lip-heavy here.
    pub const fn is_lip_heavy(self) -> bool {
        matches!(self, Viseme::Uuu | Viseme::Ohh | Viseme::Ssh)
    }

    /// Tongue-only: `GK L N TTT` (paper 3.2 and 3.4); they do not pull the lips and take the
    /// lip shape from their neighbours.
    pub const fn is_tongue_only(self) -> bool {
        matches!(self, Viseme::Gk | Viseme::L | Viseme::N | Viseme::Ttt)
    }

    /// A vowel viseme: `AAA AHH EHH IEE OHH UUU Schwa`.
    pub const fn is_vowel(self) -> bool {
        matches!(
            self,
            Viseme::Aaa | Viseme::Ahh | Viseme::Ehh | Viseme::Iee | Viseme::Ohh | Viseme::Uuu | Viseme::Schwa
        )
    }
}

impl fmt::Display for Viseme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_index_matches_order() {
        for (i, v) in Viseme::ALL.iter().enumerate() {
            assert_eq!(v.index(), i);
            assert_eq!(Viseme::from_name(v.name()), Some(*v));
        }
        assert_eq!(Viseme::from_name("t"), Some(Viseme::Ttt));
        assert_eq!(Viseme::from_name("nope"), None);
    }

    #[test]
    fn classes() {
        let heavy: Vec<Viseme> = Viseme::ALL.into_iter().filter(|v| v.is_lip_heavy()).collect();
        assert_eq!(heavy, [Viseme::Ohh, Viseme::Uuu, Viseme::Ssh]);
        let tongue: Vec<Viseme> = Viseme::ALL.into_iter().filter(|v| v.is_tongue_only()).collect();
        assert_eq!(tongue, [Viseme::Ttt, Viseme::Gk, Viseme::L, Viseme::N]);
        assert_eq!(Viseme::ALL.into_iter().filter(|v| v.is_vowel()).count(), 7);
    }
}
