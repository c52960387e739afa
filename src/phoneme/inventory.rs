//! The canonical phone inventory: every phone this crate knows, keyed by its IPA spelling.
//!
//! All three alphabets resolve to an entry of this table, so manner and place are stated once.
//! Places the [`Place`] enum does not name are folded into the nearest named place, by where
//! the mouth is shaped (what a viseme can show): retroflex and alveolo-palatal → post-alveolar,
//! uvular → velar, pharyngeal → glottal, labial-velar (w) → velar (the lips round but never
//! close, so w must not count as bilabial for the lip-closure rule).

use super::{Manner, Place};

/// One canonical phone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Entry {
    /// Canonical IPA spelling (`ɡ` U+0261, length as `ː`, no stress or tie marks).
    pub(crate) ipa: &'static str,
    pub(crate) manner: Manner,
    pub(crate) place: Option<Place>,
    /// R-coloured vowel (`ɚ`, `ɝ`, `oːɹ` …).
    pub(crate) rhotic: bool,
}

const fn vowel(ipa: &'static str) -> Entry {
    Entry {
        ipa,
        manner: Manner::Vowel,
        place: None,
        rhotic: false,
    }
}

const fn rhotic(ipa: &'static str) -> Entry {
    Entry {
        ipa,
        manner: Manner::Vowel,
        place: None,
        rhotic: true,
    }
}

const fn diph(ipa: &'static str) -> Entry {
    Entry {
        ipa,
        manner: Manner::Diphthong,
        place: None,
        rhotic: false,
    }
}

const fn diph_r(ipa: &'static str) -> Entry {
    Entry {
        ipa,
        manner: Manner::Diphthong,
        place: None,
        rhotic: true,
    }
}

const fn cons(ipa: &'static str, manner: Manner, place: Place) -> Entry {
    Entry {
        ipa,
        manner,
        place: Some(place),
        rhotic: false,
    }
}

use Manner::{Affricate as Aff, Fricative as Fri, Glide as Gli, Liquid as Liq, Nasal as Nas, Plosive as Plo};
use Place::{
    Alveolar as Alv, Bilabial as Bil, Dental as Den, Glottal as Glo, Labiodental as Lab, Palatal as Pal,
    PostAlveolar as Pos, Velar as Vel,
};

/// The canonical spelling of silence.
pub(crate) const SILENCE_IPA: &str = "_";

/// Silence / pause.
pub(crate) const SILENCE: Entry = Entry {
    ipa: SILENCE_IPA,
    manner: Manner::Silence,
    place: None,
    rhotic: false,
};

/// Every phone. Order: monophthongs, r-coloured vowels, diphthongs, consonants by manner.
pub(crate) static INVENTORY: &[Entry] = &[
    // Monophthongs (English first, then other languages espeak-ng and MFA print).
    vowel("i"),
    vowel("iː"),
    vowel("ɪ"),
    vowel("e"),
    vowel("eː"),
    vowel("ɛ"),
    vowel("ɛː"),
    vowel("æ"),
    vowel("a"),
    vowel("aː"),
    vowel("ɑ"),
    vowel("ɑː"),
    vowel("ɒ"),
    vowel("ɒː"),
    vowel("ɔ"),
    vowel("ɔː"),
    vowel("o"),
    vowel("oː"),
    vowel("ʊ"),
    vowel("u"),
    vowel("uː"),
    vowel("ʌ"),
    vowel("ə"),
    vowel("ɜ"),
    vowel("ɜː"),
    vowel("ɐ"),
    vowel("ᵻ"),
    vowel("ɨ"),
    vowel("ʉ"),
    vowel("ʉː"),
    vowel("y"),
    vowel("yː"),
    vowel("ʏ"),
    vowel("ø"),
    vowel("øː"),
    vowel("œ"),
    vowel("ɶ"),
    vowel("ɯ"),
    vowel("ɤ"),
    vowel("ɘ"),
    vowel("ɵ"),
    // R-coloured vowels: espeak-ng prints the combined ones (`ɑːɹ`, `oːɹ`, `ɛɹ` …) as one phoneme.
    rhotic("ɚ"),
    rhotic("ɝ"),
    rhotic("ɑɹ"),
    rhotic("ɑːɹ"),
    rhotic("ɔɹ"),
    rhotic("ɔːɹ"),
    rhotic("oɹ"),
    rhotic("oːɹ"),
    rhotic("ɛɹ"),
    rhotic("ɛːɹ"),
    rhotic("eɹ"),
    rhotic("eːɹ"),
    rhotic("ɪɹ"),
    rhotic("iɹ"),
    rhotic("iːɹ"),
    rhotic("ʊɹ"),
    rhotic("uɹ"),
    rhotic("uːɹ"),
    rhotic("æɹ"),
    rhotic("aɹ"),
    rhotic("aːɹ"),
    rhotic("ʌɹ"),
    // Diphthongs and triphthongs.
    diph("eɪ"),
    diph("aɪ"),
    diph("ɔɪ"),
    diph("aʊ"),
    diph("oʊ"),
    diph("əʊ"),
    diph("ɪə"),
    diph("eə"),
    diph("ɛə"),
    diph("ʊə"),
    diph("iə"),
    diph("uə"),
    diph("ai"),
    diph("au"),
    diph("ei"),
    diph("ou"),
    diph("oi"),
    diph("ɔʏ"),
    diph("ɛɪ"),
    diph("œy"),
    diph("ʌʊ"),
    diph("ɑɪ"),
    diph("ɑʊ"),
    diph("eʊ"),
    diph("ɪʊ"),
    diph("aɪə"),
    diph("aʊə"),
    diph("eɪə"),
    diph("ɔɪə"),
    diph("əʊə"),
    diph_r("aɪɚ"),
    diph_r("aʊɚ"),
    // Plosives (the taps ɾ count as plosives: a very short alveolar closure).
    cons("p", Plo, Bil),
    cons("b", Plo, Bil),
    cons("t", Plo, Alv),
    cons("d", Plo, Alv),
    cons("ɾ", Plo, Alv),
    cons("ʈ", Plo, Pos),
    cons("ɖ", Plo, Pos),
    cons("c", Plo, Pal),
    cons("ɟ", Plo, Pal),
    cons("k", Plo, Vel),
    cons("ɡ", Plo, Vel),
    cons("q", Plo, Vel),
    cons("ɢ", Plo, Vel),
    cons("ʔ", Plo, Glo),
    // Fricatives.
    cons("ɸ", Fri, Bil),
    cons("β", Fri, Bil),
    cons("f", Fri, Lab),
    cons("v", Fri, Lab),
    cons("θ", Fri, Den),
    cons("ð", Fri, Den),
    cons("s", Fri, Alv),
    cons("z", Fri, Alv),
    cons("ɬ", Fri, Alv),
    cons("ɮ", Fri, Alv),
    cons("ʃ", Fri, Pos),
    cons("ʒ", Fri, Pos),
    cons("ʂ", Fri, Pos),
    cons("ʐ", Fri, Pos),
    cons("ɕ", Fri, Pos),
    cons("ʑ", Fri, Pos),
    cons("ç", Fri, Pal),
    cons("ʝ", Fri, Pal),
    cons("x", Fri, Vel),
    cons("ɣ", Fri, Vel),
    cons("χ", Fri, Vel),
    cons("ʁ", Fri, Vel),
    cons("ħ", Fri, Glo),
    cons("ʕ", Fri, Glo),
    cons("h", Fri, Glo),
    cons("ɦ", Fri, Glo),
    // Affricates.
    cons("tʃ", Aff, Pos),
    cons("dʒ", Aff, Pos),
    cons("ts", Aff, Alv),
    cons("dz", Aff, Alv),
    cons("tɕ", Aff, Pos),
    cons("dʑ", Aff, Pos),
    cons("ʈʂ", Aff, Pos),
    cons("ɖʐ", Aff, Pos),
    cons("pf", Aff, Lab),
    // Nasals.
    cons("m", Nas, Bil),
    cons("ɱ", Nas, Lab),
    cons("n", Nas, Alv),
    cons("ɳ", Nas, Pos),
    cons("ɲ", Nas, Pal),
    cons("ŋ", Nas, Vel),
    cons("ɴ", Nas, Vel),
    // Liquids (laterals and rhotics).
    cons("l", Liq, Alv),
    cons("ɫ", Liq, Alv),
    cons("ɭ", Liq, Pos),
    cons("ʎ", Liq, Pal),
    cons("ɹ", Liq, Alv),
    cons("r", Liq, Alv),
    cons("ɻ", Liq, Pos),
    cons("ɽ", Liq, Pos),
    cons("ʀ", Liq, Vel),
    // Glides.
    cons("w", Gli, Vel),
    cons("ʍ", Gli, Vel),
    cons("j", Gli, Pal),
    cons("ɥ", Gli, Pal),
    cons("ɰ", Gli, Vel),
    cons("ʋ", Gli, Lab),
];

/// The entry spelled exactly `ipa` (canonical form), if any.
pub(crate) fn lookup(ipa: &str) -> Option<&'static Entry> {
    if ipa == SILENCE_IPA {
        return Some(&SILENCE);
    }
    INVENTORY.iter().find(|e| e.ipa == ipa)
}

/// The entry for `base` lengthened (`ɔ` → `ɔː`) when the table has it, else `base` itself:
/// length is not visible, so a long form the table lacks (`æː`, geminate `sː`) keeps its class.
pub(crate) fn lookup_long(base: &'static Entry) -> &'static Entry {
    let mut s = super::small::SmallStr::<16>::new();
    if s.push_str(base.ipa) && s.push('ː') {
        if let Some(e) = lookup(s.as_str()) {
            return e;
        }
    }
    base
}

/// The r-coloured form of vowel `base` (`ɔː` → `ɔːɹ`, `ə` → `ɚ`), if the table has one.
pub(crate) fn lookup_rhotic(base: &'static Entry) -> Option<&'static Entry> {
    match base.ipa {
        "ə" => return lookup("ɚ"),
        "ɜ" | "ɜː" => return lookup("ɝ"),
        _ => {}
    }
    if base.manner != Manner::Vowel || base.rhotic {
        return None;
    }
    let mut s = super::small::SmallStr::<16>::new();
    if s.push_str(base.ipa) && s.push('ɹ') {
        lookup(s.as_str())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_are_unique_and_consistent() {
        for (i, a) in INVENTORY.iter().enumerate() {
            assert!(
                INVENTORY.iter().skip(i + 1).all(|b| b.ipa != a.ipa),
                "duplicate {}",
                a.ipa
            );
            assert_eq!(
                a.place.is_none(),
                matches!(a.manner, Manner::Vowel | Manner::Diphthong),
                "{}: vowels and only vowels lack a place",
                a.ipa
            );
            assert!(!a.ipa.contains('g'), "{}: use ɡ U+0261", a.ipa);
        }
    }

    #[test]
    fn long_and_rhotic_forms() {
        let o = lookup("ɔ").map(lookup_long).map(|e| e.ipa);
        assert_eq!(o, Some("ɔː"));
        let ae = lookup("æ").map(lookup_long).map(|e| e.ipa);
        assert_eq!(ae, Some("æ"));
        let door = lookup("oː").and_then(lookup_rhotic).map(|e| e.ipa);
        assert_eq!(door, Some("oːɹ"));
        let schwa = lookup("ə").and_then(lookup_rhotic).map(|e| e.ipa);
        assert_eq!(schwa, Some("ɚ"));
        assert!(lookup("t").and_then(lookup_rhotic).is_none());
    }
}
