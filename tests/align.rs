//! Forced alignment (feature `pocketsphinx`) on the committed espeak-ng clips, whose phoneme
//! timings are espeak-ng's own events (exact): boundary error bounds that a broken aligner
//! fails, the wrong text shown to fail them, words missing from the dictionary reported, the
//! aligned bake closing the lips at nearly every p/b/m, and the C ABI giving the same phonemes.
#![cfg(feature = "pocketsphinx")]
#![expect(unsafe_code, reason = "the C ABI half calls the exports from Rust")]

use std::path::PathBuf;

use lipsync::align::{Aligner, AlignerConfig, Alignment};
use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, Label, ParseOptions, PhonemeFormat};
use lipsync::g2p::{Pronouncer, Source};
use lipsync::phoneme::{parse_symbol, Alphabet, Phone};
use lipsync::rig::Rig;
use lipsync_testkit::alignment::{
    boundary_errors, checks, hold_stops_over_closures, median_and_share_within, phone_of, Seg,
};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/speech")
        .join(name)
}

struct Clip {
    samples: Vec<f32>,
    rate: u32,
    /// Exact reference: (phone, start, end), pauses as silence.
    reference: Vec<(Phone, f64, f64)>,
    text: String,
}

fn clip(name: &str) -> Clip {
    let audio = read_wav(data(&format!("{name}.wav"))).expect("clip");
    let track = parse_phoneme_file(
        data(&format!("{name}.tsv")),
        PhonemeFormat::Tsv,
        &ParseOptions::default(),
    )
    .expect("tsv");
    let reference = track
        .items
        .iter()
        .map(|it| {
            let p = match &it.label {
                Label::Phoneme { symbol, .. } => phone_of(symbol),
                _ => Phone::SILENCE,
            };
            (p, it.start_s, it.end_s)
        })
        .collect();
    let words = std::fs::read_to_string(data(&format!("{name}.words.tsv"))).expect("words");
    let text = words
        .lines()
        .filter_map(|l| l.split('\t').nth(2))
        .collect::<Vec<_>>()
        .join(" ");
    Clip {
        samples: audio.to_mono(),
        rate: audio.sample_rate,
        reference,
        text,
    }
}

fn hyp(a: &Alignment) -> Vec<(Phone, f64, f64)> {
    a.to_track()
        .items
        .iter()
        .map(|it| {
            let p = match &it.label {
                Label::Phoneme { symbol, .. } => parse_symbol(symbol, Alphabet::Arpabet).expect("arpabet"),
                _ => Phone::SILENCE,
            };
            (p, it.start_s, it.end_s)
        })
        .collect()
}

/// `(phone, start)` of each `(phone, start, end)`, as the scorer takes them.
fn starts(phones: &[(Phone, f64, f64)]) -> Vec<(Phone, f64)> {
    phones.iter().map(|&(p, s, _)| (p, s)).collect()
}

fn median_and_within_50(e: Vec<f64>) -> (f64, f64) {
    median_and_share_within(&e, 0.05)
}

fn aligner() -> Aligner {
    Aligner::new(&AlignerConfig::default()).expect("Debian pocketsphinx-en-us")
}

const CLIPS: [&str; 6] = [
    "male_normal",
    "male_fast",
    "male_slow",
    "female_normal",
    "female_fast",
    "female_slow",
];

#[test]
fn boundaries_are_within_tens_of_milliseconds_of_espeak_ng_events() {
    let mut a = aligner();
    let mut all = Vec::new();
    for name in CLIPS {
        let c = clip(name);
        let al = a.align(&c.samples, c.rate, &c.text).expect("align");
        assert_eq!(al.words.len(), 11, "{name}: {:?}", al.words);
        let errs = boundary_errors(&starts(&c.reference), &starts(&hyp(&al)));
        assert!(errs.len() >= 25, "{name}: only {} phones matched", errs.len());
        let (median, within) = median_and_within_50(errs.clone());
        // male_slow is the least accurate (its "big maps" needs a second search).
        assert!(
            median <= 0.04 && within >= 0.6,
            "{name}: median {median:.3} s, {within:.2} within 50 ms"
        );
        all.extend(errs);
    }
    let (median, within) = median_and_within_50(all);
    assert!(
        median <= 0.025 && within >= 0.8,
        "all: median {median:.3} s, {within:.2} within 50 ms"
    );
}

#[test]
fn a_pause_over_speech_is_searched_again_without_it() {
    // male_slow's "big maps" (b from 1.435 s, m 1.775-1.891 s in espeak-ng's events) is speech
    // that the first search covers with a pause of over half a second.
    let c = clip("male_slow");
    let longest_pause_over_m = |a: &Alignment| {
        a.phones
            .windows(2)
            .map(|w| (w[0].end_s, w[1].start_s))
            .filter(|&(end, next)| end < 1.891 && next > 1.775)
            .map(|(end, next)| next - end)
            .fold(0.0, f64::max)
    };
    let again = aligner().align(&c.samples, c.rate, &c.text).expect("align");
    assert!(longest_pause_over_m(&again) < 0.1, "{:?}", again.phones);
    for sym in ["B", "M"] {
        assert!(
            again
                .phones
                .iter()
                .any(|p| p.symbol == sym && p.start_s < 1.891 && p.end_s > 1.435),
            "no {sym} over \"big maps\": {:?}",
            again.phones
        );
    }
    // The mutation check: without the second search the pause is there.
    let mut config = AlignerConfig::default();
    config.recheck_loud_pauses = false;
    let once = Aligner::new(&config)
        .expect("aligner")
        .align(&c.samples, c.rate, &c.text)
        .expect("align");
    assert!(longest_pause_over_m(&once) >= 0.5, "{:?}", once.phones);
}

#[test]
fn the_wrong_text_does_not_meet_the_bounds() {
    // The mutation check of the test above: another sentence of similar length aligned to
    // the same audio either finds no path or misses the boundaries.
    let mut a = aligner();
    let c = clip("male_normal");
    match a.align(
        &c.samples,
        c.rate,
        "Kids are talking by the door of the small green house.",
    ) {
        Err(_) => {}
        Ok(al) => {
            let (median, within) =
                median_and_within_50(boundary_errors(&starts(&c.reference), &starts(&hyp(&al))));
            assert!(
                median > 0.03 || within < 0.75,
                "wrong text: median {median:.3}, within {within:.2}"
            );
        }
    }
}

#[test]
fn words_missing_from_the_dictionary_are_reported_and_still_aligned() {
    // A dictionary that lacks "kids" and "talking": they come from stems, "door" by rule.
    let dict = "kid K IH D\nare AA R\ntalk T AO K\nby B AY\nthe DH AH\n";
    let mut a = Aligner::with_pronouncer(
        &AlignerConfig::default(),
        Pronouncer::from_cmudict_str(dict).unwrap(),
    );
    let c = clip("kids_door");
    let al = a.align(&c.samples, c.rate, &c.text).expect("align");
    let unknown: Vec<(&str, Source)> = al.unknown_words().map(|w| (w.word.as_str(), w.source)).collect();
    assert_eq!(
        unknown,
        [
            ("kids", Source::Stem),
            ("talking", Source::Stem),
            ("door", Source::Rules)
        ]
    );
    let (median, within) = median_and_within_50(boundary_errors(&starts(&c.reference), &starts(&hyp(&al))));
    assert!(
        median <= 0.03 && within >= 0.7,
        "median {median:.3}, within {within:.2}"
    );
}

#[test]
fn dialogue_punctuation_and_numbers_align() {
    let mut a = aligner();
    let c = clip("quickstart");
    // The clip says "Hello! I am a game character, and my mouth moves with my voice."
    let al = a
        .align(
            &c.samples,
            c.rate,
            "Hello!  I am a game character, and my mouth moves with my voice.",
        )
        .expect("align");
    assert_eq!(al.words[0].word, "hello");
    assert_eq!(al.words.len(), 13);
    assert!(
        a.align(&c.samples, c.rate, "?! ... —").is_err(),
        "punctuation only has no words"
    );
}

#[test]
fn the_aligned_bake_closes_the_lips_at_nearly_every_p_b_m() {
    // Checked at each p/b/m closure of the reference with espeak-ng's stops held over their
    // closures (lipsync_testkit::alignment::hold_stops_over_closures; docs/alignment.md, "Where a
    // stop is measured"): 46 of 48 here when written, `male_slow` (its "big maps" put in a pause by
    // the search) missing two; at least 45 asserted (93 %), so one more miss fails.
    let mut a = aligner();
    let rig = Rig::preset("paper").unwrap();
    let mut options = BakeOptions::default();
    options.fps = 1000.0;
    let (mut closed, mut checked) = (0, 0);
    for name in CLIPS {
        let c = clip(name);
        let al = a.align(&c.samples, c.rate, &c.text).expect("align");
        let b = bake(&c.samples, c.rate, &al.to_track(), &rig, &options).expect("bake");
        let reference: Vec<Seg> = c.reference.iter().map(|&(p, s, e)| Seg::new(p, s, e)).collect();
        let held = hold_stops_over_closures(&reference, &c.samples, c.rate);
        let k = checks(&b, &held).closure;
        closed += k.0;
        checked += k.1;
    }
    assert!(checked >= 48, "{checked}");
    assert!(
        closed * 100 >= checked * 93,
        "{closed} of {checked} p/b/m closures (exact espeak-ng times) closed on the aligned bake"
    );
}

#[test]
fn the_c_abi_gives_the_rust_alignment() {
    use lipsync::ffi::*;
    let c = clip("female_normal");
    let rust = aligner()
        .align(&c.samples, c.rate, &c.text)
        .expect("align")
        .to_track();
    let text = std::ffi::CString::new(c.text.clone()).unwrap();
    let mut aligner: *mut lipsync_aligner = std::ptr::null_mut();
    let mut out: *mut lipsync_alignment = std::ptr::null_mut();
    // SAFETY: valid pointers for the duration of each call; handles freed once.
    unsafe {
        assert_eq!(
            lipsync_aligner_new(std::ptr::null(), &mut aligner),
            lipsync_status::Ok
        );
        assert_eq!(
            lipsync_aligner_align(
                aligner,
                c.samples.as_ptr(),
                c.samples.len(),
                c.rate,
                std::ptr::null(),
                &mut out
            ),
            lipsync_status::NullArgument
        );
        assert!(out.is_null(), "no output on failure");
        assert_eq!(
            lipsync_aligner_align(
                aligner,
                std::ptr::null(),
                c.samples.len(),
                c.rate,
                text.as_ptr(),
                &mut out
            ),
            lipsync_status::NullArgument,
            "samples NULL with a frame count"
        );
        assert!(out.is_null(), "no output on failure");
        let status = lipsync_aligner_align(
            aligner,
            c.samples.as_ptr(),
            c.samples.len(),
            c.rate,
            text.as_ptr(),
            &mut out,
        );
        assert_eq!(status, lipsync_status::Ok);
        let n = lipsync_alignment_phoneme_count(out);
        let p = std::slice::from_raw_parts(lipsync_alignment_phonemes(out), n);
        assert_eq!(n, rust.items.len());
        for (c_item, r) in p.iter().zip(&rust.items) {
            let sym = std::ffi::CStr::from_ptr(c_item.symbol).to_str().unwrap();
            let want = match &r.label {
                Label::Phoneme { symbol, .. } => symbol.as_str(),
                _ => "sil",
            };
            assert_eq!((sym, c_item.start_s, c_item.end_s), (want, r.start_s, r.end_s));
        }
        assert_eq!(lipsync_alignment_unknown_word_count(out), 0);
        lipsync_alignment_free(out);
        lipsync_aligner_free(aligner);
        lipsync_alignment_free(std::ptr::null_mut());
        lipsync_aligner_free(std::ptr::null_mut());
    }
}
