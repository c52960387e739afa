//! Phoneme parsing and the phoneme → viseme mapping, end to end: each alphabet's inventory,
//! stress, detection, the unknown-symbol policy, the paper's Figures 1 and 5, espeak-ng output,
//! and garbage input.
//!
//! Run: `cargo test --test phoneme_viseme`

use lipsync::phoneme::{
    parse_symbol, split_ipa, Alphabet, Manner, Phone, PhonemeParser, Place, Stress, UnknownPolicy,
};
use lipsync::viseme::{visemes_for, Viseme};
use lipsync_testkit::Rng;

use Manner::{
    Affricate as Aff, Diphthong as Dip, Fricative as Fri, Glide as Gli, Liquid as Liq, Nasal as Nas,
    Plosive as Plo, Vowel as Vow,
};
use Place::{
    Alveolar as Alv, Bilabial as Bil, Dental as Den, Glottal as Glo, Labiodental as Lab, Palatal as Pal,
    PostAlveolar as Pos, Velar as Vel,
};

/// (ARPAbet, SAMPA, IPA, manner, place) for the English inventory.
const ENGLISH: &[(&str, &str, &str, Manner, Option<Place>)] = &[
    ("AA", "A:", "ɑː", Vow, None),
    ("AE", "{", "æ", Vow, None),
    ("AH", "V", "ʌ", Vow, None),
    ("AO", "O:", "ɔː", Vow, None),
    ("AW", "aU", "aʊ", Dip, None),
    ("AY", "aI", "aɪ", Dip, None),
    ("EH", "E", "ɛ", Vow, None),
    ("ER", "3`", "ɝ", Vow, None),
    ("EY", "eI", "eɪ", Dip, None),
    ("IH", "I", "ɪ", Vow, None),
    ("IY", "i:", "iː", Vow, None),
    ("OW", "oU", "oʊ", Dip, None),
    ("OY", "OI", "ɔɪ", Dip, None),
    ("UH", "U", "ʊ", Vow, None),
    ("UW", "u:", "uː", Vow, None),
    ("B", "b", "b", Plo, Some(Bil)),
    ("CH", "tS", "tʃ", Aff, Some(Pos)),
    ("D", "d", "d", Plo, Some(Alv)),
    ("DH", "D", "ð", Fri, Some(Den)),
    ("F", "f", "f", Fri, Some(Lab)),
    ("G", "g", "ɡ", Plo, Some(Vel)),
    ("HH", "h", "h", Fri, Some(Glo)),
    ("JH", "dZ", "dʒ", Aff, Some(Pos)),
    ("K", "k", "k", Plo, Some(Vel)),
    ("L", "l", "l", Liq, Some(Alv)),
    ("M", "m", "m", Nas, Some(Bil)),
    ("N", "n", "n", Nas, Some(Alv)),
    ("NG", "N", "ŋ", Nas, Some(Vel)),
    ("P", "p", "p", Plo, Some(Bil)),
    ("R", "r", "ɹ", Liq, Some(Alv)),
    ("S", "s", "s", Fri, Some(Alv)),
    ("SH", "S", "ʃ", Fri, Some(Pos)),
    ("T", "t", "t", Plo, Some(Alv)),
    ("TH", "T", "θ", Fri, Some(Den)),
    ("V", "v", "v", Fri, Some(Lab)),
    ("W", "w", "w", Gli, Some(Vel)),
    ("Y", "j", "j", Gli, Some(Pal)),
    ("Z", "z", "z", Fri, Some(Alv)),
    ("ZH", "Z", "ʒ", Fri, Some(Pos)),
];

fn phone(s: &str, a: Alphabet) -> Phone {
    match parse_symbol(s, a) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

fn viseme_line(phones: &[Phone]) -> String {
    phones
        .iter()
        .flat_map(|p| visemes_for(p).visemes().collect::<Vec<_>>())
        .map(Viseme::name)
        .collect::<Vec<_>>()
        .join(" ")
}

fn parse_line(line: &str, a: Alphabet) -> Vec<Phone> {
    line.split_whitespace().map(|s| phone(s, a)).collect()
}

#[test]
fn english_inventory_in_every_alphabet() {
    for &(arpa, sampa, ipa, manner, place) in ENGLISH {
        for (s, a) in [
            (arpa, Alphabet::Arpabet),
            (sampa, Alphabet::Sampa),
            (ipa, Alphabet::Ipa),
        ] {
            let p = phone(s, a);
            assert_eq!((p.manner(), p.place()), (manner, place), "{s} in {a}");
        }
        // ARPAbet has no length: compare vowel quality only (AA is ɑ, SAMPA A: is ɑː).
        let a = phone(arpa, Alphabet::Arpabet).ipa().trim_end_matches('ː');
        let s = phone(sampa, Alphabet::Sampa).ipa().trim_end_matches('ː');
        let i = phone(ipa, Alphabet::Ipa).ipa().trim_end_matches('ː');
        if arpa != "OW" {
            assert_eq!((a, s), (i, i), "{arpa} {sampa} {ipa}");
        }
        assert_eq!(
            visemes_for(&phone(arpa, Alphabet::Arpabet)),
            visemes_for(&phone(ipa, Alphabet::Ipa)),
            "{arpa} and {ipa} look alike"
        );
    }
    // The rest of the English SAMPA list and the espeak-ng IPA list.
    for s in ["Q", "@", "3:", "@U", "I@", "e@", "U@", "e", "r\\", "@`"] {
        let _ = phone(s, Alphabet::Sampa);
    }
    for s in "ə ɒ ɜː əʊ ɪə eə ʊə ɚ ᵻ ɐ i ɾ ʔ aɪə oːɹ ɑːɹ ɛɹ ɪɹ ʊɹ n̩ l̩ ɫ ç aj ej ow".split(' ')
    {
        let _ = phone(s, Alphabet::Ipa);
    }
}

#[test]
fn stress_in_each_alphabet() {
    let cases = [
        ("AH1", Alphabet::Arpabet, Stress::Primary),
        ("IY2", Alphabet::Arpabet, Stress::Secondary),
        ("ER0", Alphabet::Arpabet, Stress::Unstressed),
        ("ˈaɪ", Alphabet::Ipa, Stress::Primary),
        ("ˌɪ", Alphabet::Ipa, Stress::Secondary),
        ("'ɔː", Alphabet::Ipa, Stress::Primary),
        ("\"aI", Alphabet::Sampa, Stress::Primary),
        ("%@U", Alphabet::Sampa, Stress::Secondary),
        ("I", Alphabet::Sampa, Stress::Unmarked),
    ];
    for (s, a, want) in cases {
        assert_eq!(phone(s, a).stress(), want, "{s}");
    }
}

#[test]
fn paper_figure_5() {
    let printed = "GK IEE T SSS AHH T OHH GK IEE GK MMM AHH IEE TH Schwa T OHH RRR";
    let expected: Vec<&str> = printed
        .split(' ')
        .map(|v| Viseme::from_name(v).map_or("?", Viseme::name))
        .collect();
    let expected = expected.join(" ");
    // The last symbol written r-coloured, as one phone…
    let joined = parse_line("k I d z A: t O: k I N b aI D @ d O:r", Alphabet::Sampa);
    assert_eq!(joined.len(), 16);
    assert_eq!(viseme_line(&joined), expected);
    // …or as two.
    let split = parse_line("k I d z A: t O: k I N b aI D @ d O: r", Alphabet::Sampa);
    assert_eq!(viseme_line(&split), expected);
    // As printed (plain `O:`), the final RRR is missing.
    let printed_sampa = parse_line("k I d z A: t O: k I N b aI D @ d O:", Alphabet::Sampa);
    assert_eq!(viseme_line(&printed_sampa), expected.trim_end_matches(" RRR"));
    // ARPAbet `AO R` gives the same end.
    let arpa = parse_line("D AO1 R", Alphabet::Arpabet);
    assert_eq!(viseme_line(&arpa), "TTT OHH RRR");
}

#[test]
fn paper_figure_1() {
    // "hello" h@l@U → the paper prints GK AHH L OHH UUU; we map @ to Schwa, as Figure 5 does.
    let hello = parse_line("h @ l @U", Alphabet::Sampa);
    assert_eq!(viseme_line(&hello), "GK Schwa L OHH UUU");
}

#[test]
fn espeak_ng_output() {
    // `espeak-ng -q --ipa=3 -v en-us "kids are talking by the door"` (U+200D ties phones).
    let us = "kˈɪdz ɑː\u{200D}ɹ tˈɔːkɪŋ ba\u{200D}ɪ ðə dˈoː\u{200D}ɹ";
    let mut parser = PhonemeParser::new();
    let symbols: Vec<&str> = split_ipa(us).collect();
    assert_eq!(Alphabet::detect(&symbols), Alphabet::Ipa);
    let phones = parser.parse_all(&symbols).unwrap_or_default();
    assert_eq!(
        viseme_line(&phones),
        "GK IEE TTT SSS AHH RRR TTT OHH GK IEE GK MMM AHH IEE TH Schwa TTT OHH RRR"
    );
    assert_eq!(phones.get(1).map(|p| p.stress()), Some(Stress::Primary));
    // en-gb drops both r's: "are" ɑː, "door" dˈɔː.
    let gb = "kˈɪdz ɑː tˈɔːkɪŋ ba\u{200D}ɪ ðə dˈɔː";
    let symbols: Vec<&str> = split_ipa(gb).collect();
    let phones = parser.parse_all(&symbols).unwrap_or_default();
    assert_eq!(
        viseme_line(&phones),
        "GK IEE TTT SSS AHH TTT OHH GK IEE GK MMM AHH IEE TH Schwa TTT OHH"
    );
    // "bottle button" in en-us: flap, tied syllabic l, glottal stop, syllabic n.
    let symbols: Vec<&str> = split_ipa("bˈɑːɾə\u{200D}l bˈʌʔn̩").collect();
    let phones = parser.parse_all(&symbols).unwrap_or_default();
    assert_eq!(viseme_line(&phones), "MMM AHH TTT L MMM AHH GK N");
    assert!(phones.get(3).is_some_and(|p| p.is_syllabic()));
}

#[test]
fn unknown_symbols() {
    let mut strict = PhonemeParser::new().with_alphabet(Some(Alphabet::Sampa));
    let err = strict.parse_all(&["k", "I", "d", "QQQ", "z"]).err();
    let text = err.map(|e| e.to_string()).unwrap_or_default();
    assert!(text.contains("\"QQQ\"") && text.contains("position 3"), "{text}");

    let mut lenient = PhonemeParser::new()
        .with_alphabet(Some(Alphabet::Arpabet))
        .with_unknown_policy(UnknownPolicy::Rest);
    let phones = lenient
        .parse_all(&["HH", "AH0", "¿", "L", "OW1", "B7"])
        .unwrap_or_default();
    assert_eq!(viseme_line(&phones), "GK Schwa Rest L OHH UUU Rest");
    assert_eq!(lenient.unknown_count(), 2);
    assert_eq!(lenient.last_unknown().map(|e| e.position()), Some(5));
}

#[test]
fn garbage_never_panics() {
    let alphabet: Vec<char> = "aAeEiIoOuU@{}3:\"%=\\`?_#|<>+[]0123456789 \t\nˈˌːɪʊəɚɹʃʒθðŋɡg'\u{200D}\u{0329}\u{0361}\u{0303}ʰ˞-.,😀\u{FFFF}\u{10FFFF}ǅ"
        .chars()
        .collect();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut parser = PhonemeParser::new().with_unknown_policy(UnknownPolicy::Rest);
    let mut strict = PhonemeParser::new();
    for round in 0..20_000 {
        let len = (rng.next_u64() % 12) as usize;
        let s: String = (0..len)
            .filter_map(|_| alphabet.get((rng.next_u64() % alphabet.len() as u64) as usize))
            .collect();
        for a in Alphabet::ALL {
            if let Ok(p) = parse_symbol(&s, a) {
                let split = visemes_for(&p);
                let sum: f32 = split.parts().iter().map(|p| p.fraction).sum();
                assert!((sum - 1.0).abs() < 1e-5, "{s:?}");
            }
        }
        let _ = parser.parse_next(&s);
        let _ = strict.parse_next(&s);
        let pieces: Vec<&str> = split_ipa(&s).collect();
        assert!(pieces.iter().all(|p| !p.is_empty()), "{s:?} → {pieces:?}");
        if round % 100 == 0 {
            let _ = Alphabet::detect_scored(&pieces);
            let _ = parser.parse_all(&pieces);
        }
    }
    let long = "ɑː".repeat(10_000);
    for a in Alphabet::ALL {
        assert!(parse_symbol(&long, a).is_err());
    }
    assert!(split_ipa(&long).count() > 0);
    assert!(parser.unknown_count() > 0);
}
