//! The paper's viseme set (after JALI) and the phoneme → viseme mapping.
//!
//! Thread safety: everything here is plain data; any thread may use it.

use std::fmt;

/// One mouth shape of the paper's set (Charalambous et al. 2019, Fig. 3; the authors' Unity
/// prototype), plus [`Viseme::Rest`]. [`Viseme::name`] gives the paper's spelling (`AAA`, `Schwa`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Viseme {
    /// Mouth at rest (silence, pauses).
    Rest = 0,
    /// Wide open vowel, as in "father" (ɑ).
    Aaa,
    /// Open-mid vowel, as in "cup", "cat" (ʌ æ a).
    Ahh,
    /// Mid front vowel, as in "bed" (ɛ e).
    Ehh,
    /// Close front spread vowel, as in "see", "kid" (i ɪ).
    Iee,
    /// Rounded mid/back vowel, as in "thought", "go" (ɔ o).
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
    /// Velar: k g ŋ (tongue only).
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
}
