//! Phoneme symbols in three alphabets (ARPAbet, SAMPA/X-SAMPA, IPA) and their classes.
//!
//! Every symbol resolves to a [`Phone`]: a canonical IPA spelling plus manner, place, stress and
//! the flags the coarticulation rules need. The same phone comes out whichever alphabet spelled
//! it (ARPAbet `DH`, SAMPA `D` and IPA `ð` are one phone), so the viseme mapping in
//! [`crate::viseme`] is written once, over IPA.
//!
//! - [`parse_symbol`] parses one symbol in a known alphabet.
//! - [`Alphabet::detect`] guesses the alphabet of a list of symbols.
//! - [`PhonemeParser`] parses a sequence (or a stream), detects the alphabet when none is set,
//!   moves syllable-initial stress marks onto their vowel, and either fails on an unknown
//!   symbol or maps it to silence and counts it ([`UnknownPolicy`]).
//! - [`split_ipa`] cuts an espeak-ng style IPA word (`kˈɪdz`, `t‍svˈa‍ɪ`) into phone symbols.
//!
//! Parsing never panics and never allocates (only [`PhonemeParser::parse_all`] allocates its
//! output `Vec`); errors are `Copy` and carry the symbol inline.
//!
//! Thread safety: everything here is plain data (`Send + Sync`); any thread may use it.

mod arpabet;
mod detect;
mod inventory;
mod ipa;
mod parser;
mod sampa;
mod small;

use std::fmt;

pub use detect::Detection;
pub use ipa::{split_ipa, IpaSplit};
pub use parser::{PhonemeParser, UnknownPolicy};

use inventory::Entry;
use small::SmallStr;

/// A phoneme alphabet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Alphabet {
    /// CMU ARPAbet (39 phonemes, stress digits 0/1/2 on vowels), as CMUdict, PocketSphinx and
    /// MFA's English ARPA models print it; case-insensitive. TIMIT extras (`AX`, `DX`, `EL` …)
    /// are accepted too.
    Arpabet,
    /// SAMPA / X-SAMPA (the paper's notation, MAUS): `tS`, `A:`, `{`, `@U`, `r\`, `"` and `%`
    /// stress, `=` syllabic. Case-sensitive (`D` is ð, `d` is d).
    Sampa,
    /// IPA as espeak-ng and the Montreal Forced Aligner print it (`aɪ`, `oːɹ`, `tʃ`, `ˈ`, `n̩`).
    Ipa,
}

impl Alphabet {
    /// All alphabets, in detection tie-break order for lower-case ASCII input.
    pub const ALL: [Alphabet; 3] = [Alphabet::Ipa, Alphabet::Sampa, Alphabet::Arpabet];

    /// Display name: `ARPAbet`, `SAMPA`, `IPA`.
    pub const fn name(self) -> &'static str {
        match self {
            Alphabet::Arpabet => "ARPAbet",
            Alphabet::Sampa => "SAMPA",
            Alphabet::Ipa => "IPA",
        }
    }

    /// Parses a name, case-insensitively: `arpabet`/`arpa`/`cmu`, `sampa`/`x-sampa`/`xsampa`,
    /// `ipa`.
    pub fn from_name(name: &str) -> Option<Alphabet> {
        match name.trim().to_ascii_lowercase().as_str() {
            "arpabet" | "arpa" | "cmu" => Some(Alphabet::Arpabet),
            "sampa" | "x-sampa" | "xsampa" | "x_sampa" => Some(Alphabet::Sampa),
            "ipa" => Some(Alphabet::Ipa),
            _ => None,
        }
    }

    const fn slot(self) -> usize {
        match self {
            Alphabet::Ipa => 0,
            Alphabet::Sampa => 1,
            Alphabet::Arpabet => 2,
        }
    }
}

impl fmt::Display for Alphabet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Manner class, as the rules of the paper's section 3.3–3.4 use it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Manner {
    /// Monophthong (r-coloured vowels included).
    Vowel,
    /// Diphthong or triphthong: a vowel whose quality moves (`aɪ`, `aɪə`).
    Diphthong,
    /// Stop, including the glottal stop and the alveolar tap `ɾ`.
    Plosive,
    /// Fricative, including `h`.
    Fricative,
    /// Affricate (`tʃ dʒ ts dz`).
    Affricate,
    /// Nasal stop.
    Nasal,
    /// Lateral or rhotic (`l ɫ ɹ r`).
    Liquid,
    /// Glide / semivowel (`w j`).
    Glide,
    /// Silence or pause.
    Silence,
}

impl Manner {
    /// Every class, in declaration order.
    pub const ALL: [Manner; 9] = [
        Manner::Vowel,
        Manner::Diphthong,
        Manner::Plosive,
        Manner::Fricative,
        Manner::Affricate,
        Manner::Nasal,
        Manner::Liquid,
        Manner::Glide,
        Manner::Silence,
    ];

    /// Lower-case English name (`"vowel"`, `"plosive"`).
    pub const fn name(self) -> &'static str {
        match self {
            Manner::Vowel => "vowel",
            Manner::Diphthong => "diphthong",
            Manner::Plosive => "plosive",
            Manner::Fricative => "fricative",
            Manner::Affricate => "affricate",
            Manner::Nasal => "nasal",
            Manner::Liquid => "liquid",
            Manner::Glide => "glide",
            Manner::Silence => "silence",
        }
    }

    /// Vowels and diphthongs.
    pub const fn is_vowel(self) -> bool {
        matches!(self, Manner::Vowel | Manner::Diphthong)
    }

    /// Everything except vowels, diphthongs and silence.
    pub const fn is_consonant(self) -> bool {
        !self.is_vowel() && !matches!(self, Manner::Silence)
    }
}

impl fmt::Display for Manner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Place of articulation of a consonant. Places outside this list are folded into the nearest
/// (retroflex → post-alveolar, uvular → velar, pharyngeal → glottal, labial-velar `w` → velar).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Place {
    /// Both lips (`p b m`).
    Bilabial,
    /// Lower lip and upper teeth (`f v`).
    Labiodental,
    /// Tongue and teeth (`θ ð`).
    Dental,
    /// Tongue tip and alveolar ridge (`t d s z n l ɹ`).
    Alveolar,
    /// Behind the ridge (`ʃ ʒ tʃ dʒ`; also retroflex and alveolo-palatal).
    PostAlveolar,
    /// Hard palate (`j ç ɲ`).
    Palatal,
    /// Soft palate (`k ɡ ŋ`; also uvular, and `w`).
    Velar,
    /// Glottis (`h ʔ`; also pharyngeal).
    Glottal,
}

impl Place {
    /// Lower-case English name (`"bilabial"`, `"post-alveolar"`).
    pub const fn name(self) -> &'static str {
        match self {
            Place::Bilabial => "bilabial",
            Place::Labiodental => "labiodental",
            Place::Dental => "dental",
            Place::Alveolar => "alveolar",
            Place::PostAlveolar => "post-alveolar",
            Place::Palatal => "palatal",
            Place::Velar => "velar",
            Place::Glottal => "glottal",
        }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Lexical stress of a vowel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stress {
    /// Marked unstressed (ARPAbet digit `0`).
    Unstressed,
    /// Primary stress (ARPAbet `1`, IPA `ˈ`, SAMPA `"`).
    Primary,
    /// Secondary stress (ARPAbet `2`, IPA `ˌ`, SAMPA `%`).
    Secondary,
    /// No stress information (consonants; IPA and SAMPA vowels without a mark; MFA IPA).
    #[default]
    Unmarked,
}

impl Stress {
    /// Primary or secondary.
    pub const fn is_stressed(self) -> bool {
        matches!(self, Stress::Primary | Stress::Secondary)
    }
}

/// One phone: a canonical IPA spelling with its classes. Small and `Copy`.
///
/// Two phones are equal when spelling, classes, stress and flags all agree; compare
/// [`Phone::ipa`] to ignore stress.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Phone {
    ipa: &'static str,
    manner: Manner,
    place: Option<Place>,
    stress: Stress,
    syllabic: bool,
    rhotic: bool,
}

impl Phone {
    /// Silence (pause, `sil`, `sp`, an empty label). Its [`ipa`](Phone::ipa) is `_`.
    pub const SILENCE: Phone = Phone::from_entry(&inventory::SILENCE, Stress::Unmarked, false);

    const fn from_entry(e: &Entry, stress: Stress, syllabic: bool) -> Phone {
        Phone {
            ipa: e.ipa,
            manner: e.manner,
            place: e.place,
            stress,
            syllabic,
            rhotic: e.rhotic,
        }
    }

    /// A compact code for this phone (inventory entry, stress, syllabic flag), for the
    /// session's 4-byte phoneme store; [`Phone::from_code`] gives the phone back. Codes order
    /// phones deterministically, which breaks ties between phonemes on the same span.
    pub(crate) fn code(&self) -> u32 {
        let entry = if self.manner == Manner::Silence {
            0
        } else {
            inventory::INVENTORY
                .iter()
                .position(|e| e.ipa == self.ipa && e.manner == self.manner)
                .map_or(0, |i| i as u32 + 1)
        };
        let stress = match self.stress {
            Stress::Unstressed => 0,
            Stress::Primary => 1,
            Stress::Secondary => 2,
            Stress::Unmarked => 3,
        };
        (entry << 3) | (stress << 1) | u32::from(self.syllabic)
    }

    /// The phone of a [`Phone::code`]; `None` for a code no phone has.
    pub(crate) fn from_code(code: u32) -> Option<Phone> {
        let entry = match code >> 3 {
            0 => &inventory::SILENCE,
            i => inventory::INVENTORY.get(i as usize - 1)?,
        };
        let stress = match (code >> 1) & 3 {
            0 => Stress::Unstressed,
            1 => Stress::Primary,
            2 => Stress::Secondary,
            _ => Stress::Unmarked,
        };
        Some(Phone::from_entry(entry, stress, code & 1 == 1))
    }

    /// Every phone of the inventory (silence excluded), unstressed and not syllabic.
    pub fn inventory() -> impl Iterator<Item = Phone> {
        inventory::INVENTORY
            .iter()
            .map(|e| Phone::from_entry(e, Stress::Unmarked, false))
    }

    /// Canonical IPA spelling: `ɡ` (U+0261) not `g`, length as `ː`, no stress or tie marks;
    /// `_` for silence.
    pub const fn ipa(&self) -> &'static str {
        self.ipa
    }

    /// Manner class.
    pub const fn manner(&self) -> Manner {
        self.manner
    }

    /// Place of articulation; `None` for vowels, diphthongs and silence.
    pub const fn place(&self) -> Option<Place> {
        self.place
    }

    /// Lexical stress as written (ARPAbet digit, IPA `ˈ ˌ`, SAMPA `" %`).
    pub const fn stress(&self) -> Stress {
        self.stress
    }

    /// This phone with `stress` instead.
    pub const fn with_stress(self, stress: Stress) -> Phone {
        Phone { stress, ..self }
    }

    /// Marked syllabic (IPA U+0329 as in `n̩`, SAMPA `n=`, ARPAbet `EN EL EM`).
    pub const fn is_syllabic(&self) -> bool {
        self.syllabic
    }

    /// Vowel or diphthong.
    pub const fn is_vowel(&self) -> bool {
        self.manner.is_vowel()
    }

    /// Any consonant (not a vowel, not silence).
    pub const fn is_consonant(&self) -> bool {
        self.manner.is_consonant()
    }

    /// Silence or pause.
    pub const fn is_silence(&self) -> bool {
        matches!(self.manner, Manner::Silence)
    }

    /// Bilabial consonant (`p b m`, and `ɸ β`); the lips close or nearly close.
    pub const fn is_bilabial(&self) -> bool {
        matches!(self.place, Some(Place::Bilabial))
    }

    /// Labiodental consonant (`f v ɱ ʋ pf`); lower lip against the upper teeth.
    pub const fn is_labiodental(&self) -> bool {
        matches!(self.place, Some(Place::Labiodental))
    }

    /// Dental consonant (`θ ð`).
    pub const fn is_dental(&self) -> bool {
        matches!(self.place, Some(Place::Dental))
    }

    /// Plosive (the paper's pitch-driven consonants are plosives and fricatives).
    pub const fn is_plosive(&self) -> bool {
        matches!(self.manner, Manner::Plosive)
    }

    /// Fricative.
    pub const fn is_fricative(&self) -> bool {
        matches!(self.manner, Manner::Fricative)
    }

    /// The glottal fricatives `h` and `ɦ` (SAMPA `h\`): the fast-speech rule drops short ones.
    pub fn is_h(&self) -> bool {
        matches!(self.ipa, "h" | "ɦ")
    }

    /// The phoneme `t` only (not `d`, not the tap `ɾ`): the fast-speech rule drops a short `t`.
    pub fn is_t(&self) -> bool {
        self.ipa == "t"
    }

    /// R-coloured vowel (`ɚ ɝ`, `oːɹ`, `ɑːɹ`, ARPAbet `ER`, SAMPA `@\``, `O:r`); maps to a
    /// vowel viseme followed by `RRR`.
    pub const fn is_rhotic_vowel(&self) -> bool {
        self.rhotic && self.manner.is_vowel()
    }
}

impl fmt::Display for Phone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.stress {
            Stress::Primary => f.write_str("ˈ")?,
            Stress::Secondary => f.write_str("ˌ")?,
            Stress::Unstressed | Stress::Unmarked => {}
        }
        f.write_str(self.ipa)?;
        if self.syllabic {
            f.write_str("\u{0329}")?;
        }
        Ok(())
    }
}

/// Bytes of the offending symbol kept in an [`UnknownSymbol`]; longer symbols are cut.
const ERROR_SYMBOL_BYTES: usize = 40;

/// A phoneme symbol that could not be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PhonemeError {
    /// The symbol is in no inventory of its alphabet (or of any alphabet, when none was set).
    UnknownSymbol(UnknownSymbol),
}

impl PhonemeError {
    fn new(symbol: &str, position: usize, alphabet: Option<Alphabet>) -> Self {
        PhonemeError::UnknownSymbol(UnknownSymbol::new(symbol, position, alphabet))
    }

    fn unknown(&self) -> &UnknownSymbol {
        match self {
            PhonemeError::UnknownSymbol(u) => u,
        }
    }

    /// The symbol as given (possibly cut, see [`PhonemeError::is_truncated`]).
    pub fn symbol(&self) -> &str {
        self.unknown().symbol()
    }

    /// Whether [`PhonemeError::symbol`] was cut short.
    pub fn is_truncated(&self) -> bool {
        self.unknown().truncated
    }

    /// Index of the symbol in its sequence (0 for [`parse_symbol`]).
    pub fn position(&self) -> usize {
        self.unknown().position
    }

    /// This error, moved to `position`.
    pub fn at(self, position: usize) -> Self {
        match self {
            PhonemeError::UnknownSymbol(u) => PhonemeError::UnknownSymbol(UnknownSymbol { position, ..u }),
        }
    }

    /// The alphabet the symbol was read in; `None` when no alphabet was set and none matched.
    pub fn alphabet(&self) -> Option<Alphabet> {
        self.unknown().alphabet
    }
}

impl fmt::Display for PhonemeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PhonemeError::UnknownSymbol(u) => u.fmt(f),
        }
    }
}

/// An unknown phoneme symbol: which symbol, where, and in which alphabet.
///
/// `Copy`, no allocation: the symbol is stored inline, cut at a character boundary after
/// 40 bytes ([`UnknownSymbol::is_truncated`]).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct UnknownSymbol {
    symbol: SmallStr<ERROR_SYMBOL_BYTES>,
    truncated: bool,
    position: usize,
    alphabet: Option<Alphabet>,
}

impl UnknownSymbol {
    fn new(symbol: &str, position: usize, alphabet: Option<Alphabet>) -> Self {
        let (symbol, truncated) = SmallStr::truncated(symbol);
        Self {
            symbol,
            truncated,
            position,
            alphabet,
        }
    }

    /// The symbol as given (possibly cut, see [`UnknownSymbol::is_truncated`]).
    pub fn symbol(&self) -> &str {
        self.symbol.as_str()
    }

    /// Whether [`UnknownSymbol::symbol`] was cut short.
    pub const fn is_truncated(&self) -> bool {
        self.truncated
    }

    /// Index of the symbol in its sequence (0 for [`parse_symbol`]).
    pub const fn position(&self) -> usize {
        self.position
    }

    /// The alphabet the symbol was read in; `None` when no alphabet was set and none matched.
    pub const fn alphabet(&self) -> Option<Alphabet> {
        self.alphabet
    }
}

impl fmt::Debug for UnknownSymbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UnknownSymbol")
            .field("symbol", &self.symbol())
            .field("truncated", &self.truncated)
            .field("position", &self.position)
            .field("alphabet", &self.alphabet)
            .finish()
    }
}

impl fmt::Display for UnknownSymbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown phoneme symbol {:?}", self.symbol())?;
        if self.truncated {
            f.write_str("…")?;
        }
        write!(f, " at position {}", self.position)?;
        match self.alphabet {
            Some(a) => write!(f, " (not valid {a})"),
            None => f.write_str(" (not valid ARPAbet, SAMPA or IPA)"),
        }
    }
}

impl std::error::Error for PhonemeError {}

/// Internal result of an alphabet's parser, before it becomes a [`Phone`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Parsed {
    pub(crate) entry: &'static Entry,
    pub(crate) stress: Stress,
    pub(crate) syllabic: bool,
}

impl Parsed {
    const fn plain(entry: &'static Entry) -> Self {
        Self {
            entry,
            stress: Stress::Unmarked,
            syllabic: false,
        }
    }
}

/// Labels every alphabet reads as silence: empty or blank, `sil`, `sp`, `spn` (spoken noise),
/// `pau`, `h#`, `epi`, anything in `<…>`, `[…]` or `+…+` (MAUS `<p:>`, PocketSphinx `+NSN+`),
/// and runs of `_ # | ‖` optionally with `:` or `!` (espeak-ng pauses such as `_:`).
fn is_silence_label(s: &str) -> bool {
    if s.is_empty() {
        return true;
    }
    if ["sil", "sp", "spn", "pau", "h#", "epi", "sil0"]
        .iter()
        .any(|w| s.eq_ignore_ascii_case(w))
    {
        return true;
    }
    let wrapped = |open: char, close: char| s.len() >= 2 && s.starts_with(open) && s.ends_with(close);
    if wrapped('<', '>') || wrapped('[', ']') || wrapped('+', '+') {
        return true;
    }
    let mut chars = s.chars();
    matches!(chars.next(), Some('_' | '#' | '|' | '‖'))
        && chars.all(|c| matches!(c, '_' | '#' | '|' | '‖' | ':' | '!'))
}

/// Parses one symbol of `alphabet` into a [`Phone`]. Surrounding whitespace is ignored; an
/// empty or silence label gives [`Phone::SILENCE`].
///
/// Never panics and never allocates.
///
/// # Errors
///
/// [`PhonemeError`] naming the symbol (position 0; [`PhonemeError::at`] relocates it) when the
/// symbol is not in `alphabet`.
pub fn parse_symbol(symbol: &str, alphabet: Alphabet) -> Result<Phone, PhonemeError> {
    parse_parsed(symbol, alphabet)
        .map(|p| Phone::from_entry(p.entry, p.stress, p.syllabic))
        .ok_or_else(|| PhonemeError::new(symbol, 0, Some(alphabet)))
}

fn parse_parsed(symbol: &str, alphabet: Alphabet) -> Option<Parsed> {
    let s = symbol.trim();
    if is_silence_label(s) {
        return Some(Parsed::plain(&inventory::SILENCE));
    }
    match alphabet {
        Alphabet::Arpabet => arpabet::parse(s),
        Alphabet::Sampa => sampa::parse(s),
        Alphabet::Ipa => ipa::parse(s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silence_labels() {
        for s in [
            "", "  ", "sil", "SIL", "sp", "SP", "spn", "<p:>", "+NSN+", "_", "_:", "||", "[noise]",
        ] {
            for a in Alphabet::ALL {
                assert_eq!(parse_symbol(s, a), Ok(Phone::SILENCE), "{s:?} in {a}");
            }
        }
        assert!(Phone::SILENCE.is_silence());
        assert_eq!(Phone::SILENCE.ipa(), "_");
    }

    #[test]
    fn error_names_symbol_and_position() {
        let e = parse_symbol("XQ9", Alphabet::Arpabet).err();
        let e = e.map(|e| e.at(7));
        assert_eq!(e.map(|e| e.position()), Some(7));
        let text = e.map(|e| e.to_string()).unwrap_or_default();
        assert!(text.contains("\"XQ9\""), "{text}");
        assert!(text.contains("position 7"), "{text}");
        assert!(text.contains("ARPAbet"), "{text}");
        let long = "ɪ".repeat(100);
        let e = parse_symbol(&long, Alphabet::Ipa).err();
        assert_eq!(e.map(|e| e.is_truncated()), Some(true));
        assert_eq!(e.map(|e| e.symbol().len()), Some(ERROR_SYMBOL_BYTES));
    }

    #[test]
    fn phone_predicates() {
        let p = |s| parse_symbol(s, Alphabet::Ipa).unwrap_or(Phone::SILENCE);
        assert!(p("t").is_t() && !p("d").is_t() && !p("ɾ").is_t());
        assert!(p("h").is_h() && p("ɦ").is_h() && !p("x").is_h());
        assert!(p("m").is_bilabial() && !p("w").is_bilabial());
        assert!(p("f").is_labiodental());
        assert!(p("aɪ").is_vowel() && !p("aɪ").is_consonant());
        assert!(p("ɚ").is_rhotic_vowel() && p("oːɹ").is_rhotic_vowel() && !p("ɹ").is_rhotic_vowel());
        assert_eq!(p("ˈaɪ").to_string(), "ˈaɪ");
        assert_eq!(p("n̩").to_string(), "n\u{0329}");
        assert_eq!(Alphabet::from_name("X-SAMPA"), Some(Alphabet::Sampa));
        assert_eq!(Alphabet::from_name("klingon"), None);
    }
}
