//! Reading the search's best path back into the line's words and phones.

use super::super::SIL_WORD;
use crate::ffi::pocketsphinx::Segment;
use crate::g2p::{with_stress, WordPronunciation};

/// A phone as pushed to the session, on the audio clock.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Phone {
    pub symbol: String,
    pub start_s: f64,
    pub end_s: f64,
    /// The word of the line it belongs to.
    pub word: usize,
}

/// What the best path so far says about a line: its phones (a prefix of the line's), whether
/// it has every word, and how long the silence after the last phone has lasted.
pub(super) struct Partial {
    pub phones: Vec<Phone>,
    pub all_words: bool,
    pub trailing_silence_s: f64,
}

/// Reads the search's segments (frames counted from the utterance's first segment: live, the
/// 5prealpha decoder's frame numbers carry on from the utterance before) back into the line's
/// words: each word takes the longest alternative whose phones come next, and the last word
/// heard may be a prefix of one.
pub(super) fn read_path(words: &[WordPronunciation], segs: &[Segment], frate: f64, offset_s: f64) -> Partial {
    let origin = segs.first().map_or(0, |s| s.start);
    let time = |f: i32| offset_s + f64::from(f - origin) / frate;
    let heard: Vec<(&str, f64, f64)> = segs
        .iter()
        .filter(|s| s.phone != SIL_WORD && s.phone.starts_with("ph_") && s.end >= s.start)
        .map(|s| (&s.phone[3..], time(s.start), time(s.end + 1)))
        .collect();
    let trailing_silence_s = match segs.last() {
        Some(s) if s.phone == SIL_WORD && s.end >= s.start => f64::from(s.end - s.start + 1) / frate,
        _ => 0.0,
    };
    let mut phones = Vec::with_capacity(heard.len());
    let mut i = 0;
    let mut words_done = 0;
    let same = |alt: &[&str], got: &[(&str, f64, f64)]| {
        alt.iter().zip(got).all(|(a, b)| a.eq_ignore_ascii_case(b.0))
    };
    for (wi, w) in words.iter().enumerate() {
        let rest = &heard[i..];
        if rest.is_empty() {
            break;
        }
        let full = w
            .alternatives
            .iter()
            .filter(|alt| alt.len() <= rest.len() && same(alt, rest))
            .max_by_key(|alt| alt.len());
        let (alt, n) = match full {
            Some(alt) => (alt, alt.len()),
            None => match w
                .alternatives
                .iter()
                .find(|alt| alt.len() > rest.len() && same(&alt[..rest.len()], rest))
            {
                Some(alt) => (alt, rest.len()),
                // The path left the line (it cannot, but nothing past here is pushed).
                None => break,
            },
        };
        for (symbol, &(_, start_s, end_s)) in with_stress(alt).into_iter().zip(&rest[..n]) {
            phones.push(Phone {
                symbol,
                start_s,
                end_s,
                word: wi,
            });
        }
        i += n;
        if n == alt.len() {
            words_done += 1;
        } else {
            break;
        }
    }
    Partial {
        phones,
        all_words: words_done == words.len() && i == heard.len(),
        trailing_silence_s,
    }
}
