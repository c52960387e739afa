//! A minimum length for p/b/m after the grammar search, so a closure a frame or two off still
//! covers the recording's.
//!
//! The search places boundaries on a 10 ms frame grid, and a short stop (espeak-ng's last
//! 20–40 ms) often ends 10–20 ms before the recording's, so the lips open in the bake while the
//! recording is still closed. Each p, b or m shorter than [`MIN_CLOSURE_S`] is lengthened to
//! it, the added time taken after it ([`LEAD`] = 0) from the next phone, which keeps at least
//! half its length.
//!
//! Measured with `bash scripts/align_eval.sh` on espeak-ng speech and the human development
//! set (docs/alignment.md): the p/b/m check on espeak-ng rose from 79 % to
//! 95 % with the boundary figures unchanged or better, and stayed at 100 % on the human set.
//! Centred widening gave 92 % (80 ms: 96 %, but 88.5 % of boundaries within 50 ms); snapping
//! each p/b/m boundary to the steepest energy fall or rise within 30 ms gave 57 % alone and
//! lowered the widened figure to 88 %, so it is not used.

use super::AlignedPhone;

/// The longest pause next to a p, b or m that [`close_over_pauses`] gives to it, seconds: the
/// longest closure espeak-ng makes (about 110 ms at 110 words/min) with a margin, and shorter
/// than its shortest comma pause at 130 words/min (about 250 ms).
pub(crate) const MAX_CLOSURE_PAUSE_S: f64 = 0.15;

/// The shortest p, b or m left by [`widen_closures`], seconds.
pub(crate) const MIN_CLOSURE_S: f64 = 0.06;

/// The share of the added time put before the phone (the rest goes after it).
pub(crate) const LEAD: f64 = 0.0;

/// The shortest a neighbouring phone is left, seconds (and never less than half its length).
const MIN_NEIGHBOUR_S: f64 = 0.03;

fn is_bilabial(symbol: &str) -> bool {
    matches!(
        symbol.trim_end_matches(|c: char| c.is_ascii_digit()),
        "P" | "B" | "M"
    )
}

/// How far below the clip's loudest 10 ms a millisecond must be to count as silence (a stop's
/// closure), dB: espeak-ng's closures are digital silence or a vowel's fading tail (25–40 dB
/// down), the release bursts after them 15–25 dB down.
pub(crate) const QUIET_DB: f64 = 30.0;

/// The furthest [`hold_to_release`] moves a stop's end, seconds.
pub(crate) const MAX_HOLD_S: f64 = 0.03;

/// The mean power of each whole frame of `1 / per_s` seconds: frame `k` is the samples from
/// `k / per_s` seconds on, exactly on the clock at any rate (at 44.1 kHz a millisecond is 44
/// or 45 samples; whole-sample frames of 44 would drift 0.23 %, 70 ms in 30 s).
pub(crate) fn frame_powers(samples: &[f32], rate: u32, per_s: u32) -> Vec<f32> {
    let edge = |k: u64| (k * u64::from(rate) / u64::from(per_s)) as usize;
    let frames = (samples.len() as u64 * u64::from(per_s) / u64::from(rate)) as usize;
    (0..frames as u64)
        .map(|k| {
            let c = &samples[edge(k)..edge(k + 1)];
            c.iter().map(|&x| x * x).sum::<f32>() / c.len().max(1) as f32
        })
        .collect()
}

/// The clip's power per millisecond, and the level below which a millisecond is quiet
/// ([`QUIET_DB`] under the loudest 10 ms).
pub(crate) fn quiet_levels(samples: &[f32], rate: u32) -> (Vec<f32>, f32) {
    let level = frame_powers(samples, rate, 1000);
    let loudest = level
        .windows(10)
        .map(|w| w.iter().sum::<f32>() / 10.0)
        .fold(0.0f32, f32::max);
    (level, loudest * 10f32.powf(-(QUIET_DB as f32) / 10.0))
}

/// Holds each p or b whose audio is still silent at its aligned end on to the release: its end
/// (and the next phone's start) moves to the first loud millisecond, at most `max_s` later,
/// the next phone keeping at least half its length or [`MIN_NEIGHBOUR_S`]. A silence that has
/// not ended is the closure still held; the burst that ends it is the release.
pub(crate) fn hold_to_release(phones: &mut [AlignedPhone], level: &[f32], quiet: f32, max_s: f64) {
    for i in 0..phones.len().saturating_sub(1) {
        let base = phones[i].symbol.as_str();
        if !is_bilabial_stop(base) || !touching(phones[i].end_s, phones[i + 1].start_s) {
            continue;
        }
        let next = &phones[i + 1];
        let len = next.end_s - next.start_s;
        let limit = (phones[i].end_s + max_s).min(next.end_s - (0.5 * len).max(MIN_NEIGHBOUR_S).min(len));
        let mut ms = (phones[i].end_s * 1000.0).round() as usize;
        while (ms as f64 + 1.0) / 1000.0 <= limit && level.get(ms).is_some_and(|&l| l < quiet) {
            ms += 1;
        }
        let t = ms as f64 / 1000.0;
        if t > phones[i].end_s {
            phones[i].end_s = t;
            phones[i + 1].start_s = t;
        }
    }
}

fn is_bilabial_stop(symbol: &str) -> bool {
    matches!(symbol, "P" | "B")
}

/// Gives each pause of at most `max_pause_s` right before a p, b or m to it (of a longer one its
/// last [`MIN_CLOSURE_S`]), and one right after a p or b to it when a phone follows.
///
/// The acoustic model often labels a silent closure as a pause between words: "map of" comes
/// out as `P` over the vowel's fading end, a pause over the closure, then `AH` from the
/// release; "a map" as a pause over the quiet start of the `M`. A silence that ends in a
/// bilabial's release (or its murmur) is the lips shut, so the bilabial takes it: after a p or
/// b it is held to the next phone, which starts at the release; before a p, b or m it starts
/// where the pause does, or [`MIN_CLOSURE_S`] before its aligned start after a longer pause (the
/// lips close in the silence before a bilabial, for at least a closure's length). A pause after an m is left (the murmur has
/// ended; the lips may open), and so is a longer pause after a p or b (a real one, at a comma,
/// after the release) and the clip's end.
pub(crate) fn close_over_pauses(phones: &mut [AlignedPhone], max_pause_s: f64) {
    for i in 0..phones.len() {
        if !is_bilabial(&phones[i].symbol) {
            continue;
        }
        let before = i.checked_sub(1).map_or(0.0, |k| phones[k].end_s);
        let pause = phones[i].start_s - before;
        if pause > 1e-9 {
            phones[i].start_s -= if pause <= max_pause_s + 1e-9 {
                pause
            } else {
                MIN_CLOSURE_S
            };
        }
        let base = phones[i].symbol.trim_end_matches(|c: char| c.is_ascii_digit());
        if let Some(next) = phones.get(i + 1).map(|p| p.start_s) {
            let pause = next - phones[i].end_s;
            if is_bilabial_stop(base) && pause > 1e-9 && pause <= max_pause_s + 1e-9 {
                phones[i].end_s = next;
            }
        }
    }
}

/// The furthest past a stop's aligned end that [`release_into_pause`] looks for its release,
/// seconds.
pub(crate) const MAX_RELEASE_S: f64 = 0.15;

/// The quiet that must follow a release for [`release_into_pause`] to take it, ms (or the
/// pause's end).
const AFTER_RELEASE_MS: usize = 30;

/// The shortest quiet stretch before a release taken for the stop's closure, ms.
const MIN_RELEASE_CLOSURE_MS: usize = 5;

/// How far above the pause's own floor (its 20th percentile) a millisecond must be to count
/// as sound in [`release_into_pause`], dB (a noisy recording's pause is not silent).
const ABOVE_FLOOR_DB: f32 = 6.0;

/// How far above that quiet level a release must peak, dB.
const RELEASE_PEAK_DB: f32 = 5.0;

fn is_stop(symbol: &str) -> bool {
    matches!(symbol, "P" | "B" | "T" | "D" | "K" | "G" | "CH" | "JH")
}

/// Ends each stop that the search followed by a pause at its release, when the release lies
/// inside that pause.
///
/// The acoustic model's silence takes a phrase-final stop's closure and its weak burst: in
/// "Halt!" (espeak-ng) the search gives `T` 30 ms over the vowel's fading end and a pause from
/// there, while the audio holds 45 ms of closure, then 55 ms of burst and aspiration at −22 to
/// −27 dB, then silence. A stop is its closure and its release, so here the stop ends where
/// the release does: within [`MAX_RELEASE_S`] after its aligned end (and before the pause's),
/// the last run of sound that follows at least [`MIN_RELEASE_CLOSURE_MS`] of quiet, peaks
/// [`RELEASE_PEAK_DB`] above the quiet level and is followed by [`AFTER_RELEASE_MS`] of quiet
/// (or the pause's end) is the release. Quiet is `quiet` or [`ABOVE_FLOOR_DB`] over the pause's
/// floor, whichever is higher, so a noisy pause gives no release. Only the end moves.
pub(crate) fn release_into_pause(phones: &mut [AlignedPhone], level: &[f32], quiet: f32, duration_s: f64) {
    let ms_of = |t: f64| ((t * 1000.0).round().max(0.0) as usize).min(level.len());
    for i in 0..phones.len() {
        if !is_stop(phones[i].symbol.as_str()) {
            continue;
        }
        let pause_end = phones.get(i + 1).map_or(duration_s, |p| p.start_s);
        let pause_end_ms = ms_of(pause_end);
        let Some(mut in_pause) = level
            .get(ms_of(phones[i].end_s)..pause_end_ms)
            .map(<[f32]>::to_vec)
        else {
            continue;
        };
        if in_pause.is_empty() {
            continue;
        }
        in_pause.sort_by(f32::total_cmp);
        let quiet = quiet.max(in_pause[in_pause.len() / 5] * 10f32.powf(ABOVE_FLOOR_DB / 10.0));
        let peak = quiet * 10f32.powf(RELEASE_PEAK_DB / 10.0);
        let is_quiet = |ms: usize| level.get(ms).is_none_or(|&l| l < quiet);
        let to = ms_of((phones[i].end_s + MAX_RELEASE_S).min(pause_end));
        let mut release_end = None;
        let mut ms = ms_of(phones[i].start_s);
        while ms < to {
            if !is_quiet(ms) {
                ms += 1;
                continue;
            }
            let closure = ms;
            while ms < to && is_quiet(ms) {
                ms += 1;
            }
            let onset = ms;
            while ms < pause_end_ms.min(to + 50) && !is_quiet(ms) {
                ms += 1;
            }
            if onset >= to || ms > to || onset - closure < MIN_RELEASE_CLOSURE_MS {
                continue;
            }
            if !level[onset..ms].iter().any(|&l| l >= peak) {
                continue;
            }
            let mut after = ms;
            while after < pause_end_ms && after - ms < AFTER_RELEASE_MS && is_quiet(after) {
                after += 1;
            }
            if after == pause_end_ms || after - ms >= AFTER_RELEASE_MS {
                release_end = Some(ms as f64 / 1000.0);
            }
        }
        if let Some(t) = release_end.filter(|&t| t > phones[i].end_s + 1e-9) {
            phones[i].end_s = t;
        }
    }
}

fn touching(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// Widens each p, b and m of `phones` (in time order) shorter than `min_s` to `min_s`, putting
/// `lead` of the added time before it. A phone right before or after it gives up time down to
/// half its length or [`MIN_NEIGHBOUR_S`], whichever is longer; a pause gives what it has; the
/// clip's edges (0 and `duration_s`) bound it.
pub(crate) fn widen_closures(phones: &mut [AlignedPhone], min_s: f64, lead: f64, duration_s: f64) {
    let keep = |p: &AlignedPhone| {
        let len = p.end_s - p.start_s;
        (0.5 * len).max(MIN_NEIGHBOUR_S).min(len)
    };
    for i in 0..phones.len() {
        let (start, end) = (phones[i].start_s, phones[i].end_s);
        if !is_bilabial(&phones[i].symbol) || end - start >= min_s {
            continue;
        }
        let want = min_s - (end - start);
        let floor = match i.checked_sub(1).map(|k| &phones[k]) {
            Some(p) if touching(p.end_s, start) => p.start_s + keep(p),
            Some(p) => p.end_s,
            None => 0.0,
        };
        let ceiling = match phones.get(i + 1) {
            Some(p) if touching(p.start_s, end) => p.end_s - keep(p),
            Some(p) => p.start_s,
            None => duration_s,
        };
        let new_start = (start - lead * want).max(floor).min(start);
        let new_end = (end + (1.0 - lead) * want).min(ceiling).max(end);
        if i > 0 && touching(phones[i - 1].end_s, start) {
            phones[i - 1].end_s = new_start;
        }
        if i + 1 < phones.len() && touching(phones[i + 1].start_s, end) {
            phones[i + 1].start_s = new_end;
        }
        phones[i].start_s = new_start;
        phones[i].end_s = new_end;
    }
}

/// How far under the clip's speech level (the median 10 ms frame of its aligned phones) the
/// median frame of a pause may be and still count as speech in [`loud_pause_stretches`], dB.
/// A pause is silence or room noise, far under speech: in the evaluation clips every pause
/// of 100 ms or more between phones but one is 10–98 dB under; the one is `male_slow`'s "big
/// maps" (the ɪ at 0 dB, the m's murmur at −15 dB), 0.7 dB over.
pub(crate) const LOUD_PAUSE_DB: f32 = 6.0;

/// The shortest pause [`loud_pause_stretches`] looks at, seconds.
const MIN_LOUD_PAUSE_S: f64 = 0.1;

/// How far the quietest 5 % of a clip's 10 ms frames must lie under its speech level for
/// [`loud_pause_stretches`] to judge its pauses, dB: without that contrast (a noisy
/// recording) a quiet pause cannot be told from a loud one.
const CONTRAST_DB: f32 = 20.0;

/// The quiet run (every 10 ms frame [`QUIET_DB`] under the loudest) that bounds a loud
/// stretch, seconds: longer than any stop closure ([`MAX_CLOSURE_PAUSE_S`]), so a real pause.
const BOUNDING_QUIET_S: f64 = 0.15;

/// The stretches (start, end, seconds) around each pause of `phones` (the search's, in time
/// order) that lies over audio at speech level: a pause of at least [`MIN_LOUD_PAUSE_S`] whose
/// median 10 ms frame is at most [`LOUD_PAUSE_DB`] under the median frame of the aligned
/// phones, reaching out on each side to the nearest quiet run of [`BOUNDING_QUIET_S`] (a real
/// pause) or the clip's edge. Empty when there is none, or when the clip has no quiet to
/// compare with ([`CONTRAST_DB`]).
///
/// A pause is the mouth at rest: its audio is silence or the room, not speech. When the
/// acoustic model does not hear a stretch of speech (`male_slow`'s "big maps", which a free
/// phone loop of the same model reads as `UW UW SIL ER SIL`), the grammar search puts its
/// words into the stretch's neighbours at their shortest and a pause over it.
pub(crate) fn loud_pause_stretches(phones: &[AlignedPhone], samples: &[f32], rate: u32) -> Vec<(f64, f64)> {
    let db: Vec<f32> = frame_powers(samples, rate, 100)
        .into_iter()
        .map(|p| 10.0 * p.max(1e-12).log10())
        .collect();
    let frame = |t: f64| ((t * 100.0).round().max(0.0) as usize).min(db.len());
    let median = |mut v: Vec<f32>| {
        v.sort_by(f32::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let frames = |a: f64, b: f64| db.get(frame(a)..frame(b)).unwrap_or(&[]).to_vec();
    let Some(speech) = median(phones.iter().flat_map(|p| frames(p.start_s, p.end_s)).collect()) else {
        return Vec::new();
    };
    let mut sorted = db.clone();
    sorted.sort_by(f32::total_cmp);
    if sorted
        .get(sorted.len() / 20)
        .is_none_or(|&q| q > speech - CONTRAST_DB)
    {
        return Vec::new();
    }
    let loudest = sorted.last().copied().unwrap_or(0.0);
    let quiet = |k: usize| db[k] < loudest - QUIET_DB as f32;
    let run = (BOUNDING_QUIET_S * 100.0).round() as usize;
    let mut stretches = Vec::new();
    for w in phones.windows(2) {
        let (end, next) = (w[0].end_s, w[1].start_s);
        if next - end < MIN_LOUD_PAUSE_S - 1e-9
            || median(frames(end, next)).is_none_or(|m| m < speech - LOUD_PAUSE_DB)
        {
            continue;
        }
        // Out to the nearest quiet run on each side (its near end), or the clip's edge.
        let (mut k, mut quiet_run) = (frame(end), 0);
        while k > 0 && quiet_run < run {
            k -= 1;
            quiet_run = if quiet(k) { quiet_run + 1 } else { 0 };
        }
        let start = k + quiet_run;
        let (mut k, mut quiet_run) = (frame(next), 0);
        while k < db.len() && quiet_run < run {
            quiet_run = if quiet(k) { quiet_run + 1 } else { 0 };
            k += 1;
        }
        stretches.push((start as f64 / 100.0, (k - quiet_run) as f64 / 100.0));
    }
    stretches
}

/// For each word of `phones` (indices `0..n_words`), whether the gap after it (from its last
/// phone's end to the next word's first phone's start) is centred inside one of `stretches`.
pub(crate) fn boundaries_inside(
    phones: &[AlignedPhone],
    n_words: usize,
    stretches: &[(f64, f64)],
) -> Vec<bool> {
    (0..n_words)
        .map(|i| {
            let end = phones
                .iter()
                .filter(|p| p.word == i)
                .map(|p| p.end_s)
                .reduce(f64::max);
            let next = phones.iter().find(|p| p.word == i + 1).map(|p| p.start_s);
            match (end, next) {
                (Some(end), Some(next)) => {
                    let mid = 0.5 * (end + next);
                    stretches.iter().any(|&(a, b)| mid > a && mid < b)
                }
                _ => false,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phone(symbol: &str, start_s: f64, end_s: f64) -> AlignedPhone {
        AlignedPhone {
            symbol: symbol.into(),
            start_s,
            end_s,
            word: 0,
        }
    }

    fn spans(phones: &[AlignedPhone]) -> Vec<(f64, f64)> {
        phones
            .iter()
            .map(|p| ((p.start_s * 1e6).round() / 1e6, (p.end_s * 1e6).round() / 1e6))
            .collect()
    }

    #[test]
    fn a_short_pause_next_to_a_bilabial_becomes_its_closure() {
        // "map of": the pause after P is held to the release; "a map": the M takes the pause.
        let mut phones = vec![
            phone("AH0", 0.0, 0.1),
            phone("M", 0.15, 0.2),
            phone("AE1", 0.2, 0.3),
            phone("P", 0.3, 0.35),
            phone("AH1", 0.42, 0.5),
        ];
        close_over_pauses(&mut phones, 0.15);
        assert_eq!(
            spans(&phones),
            vec![(0.0, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.42), (0.42, 0.5)]
        );
    }

    #[test]
    fn long_pauses_pauses_after_m_and_the_clip_end_stay() {
        // The B takes only the last 60 ms of the 300 ms pause before it.
        let mut phones = vec![
            phone("AH0", 0.0, 0.1),
            phone("B", 0.4, 0.45),
            phone("M", 0.45, 0.5),
            phone("AA1", 0.55, 0.7),
            phone("P", 0.7, 0.75),
            phone("AA1", 1.0, 1.1),
        ];
        close_over_pauses(&mut phones, 0.15);
        assert_eq!(
            spans(&phones),
            vec![
                (0.0, 0.1),
                (0.34, 0.45),
                (0.45, 0.5),
                (0.55, 0.7),
                (0.7, 0.75),
                (1.0, 1.1)
            ]
        );
        // With the rule off (no pause short enough), nothing moves either: the mutation check
        // of the test above.
        let mut short = vec![
            phone("AH0", 0.0, 0.3),
            phone("P", 0.3, 0.35),
            phone("AH1", 0.42, 0.5),
        ];
        close_over_pauses(&mut short, 0.0);
        assert_eq!(spans(&short), vec![(0.0, 0.3), (0.3, 0.35), (0.42, 0.5)]);
    }

    #[test]
    fn a_stop_before_a_pause_ends_with_its_release_inside_the_pause() {
        // 1 ms levels: a vowel to 120 ms, its closure 120–160 ms, the release 160–200 ms at
        // -20 dB, silence after; the search gave T 100–130 ms and a pause to 400 ms.
        let level = |pause_floor: f32, burst: f32| -> Vec<f32> {
            (0..500)
                .map(|ms| match ms {
                    0..120 => 1.0,
                    160..200 => burst,
                    400.. => 1.0,
                    _ => pause_floor,
                })
                .collect()
        };
        let aligned = || {
            vec![
                phone("AA1", 0.0, 0.1),
                phone("T", 0.1, 0.13),
                phone("AH1", 0.4, 0.5),
            ]
        };
        let mut phones = aligned();
        release_into_pause(&mut phones, &level(0.0, 0.01), 1e-3, 0.5);
        assert_eq!(spans(&phones), vec![(0.0, 0.1), (0.1, 0.2), (0.4, 0.5)]);
        // The mutation checks: a release too weak to stand out, a pause as loud as the release
        // (a noisy recording), a nasal, and a stop with no pause after it are left as they are.
        for (floor, burst) in [(0.0, 1.2e-3), (0.004, 0.01)] {
            let mut phones = aligned();
            release_into_pause(&mut phones, &level(floor, burst), 1e-3, 0.5);
            assert_eq!(phones, aligned(), "floor {floor}, burst {burst}");
        }
        let mut nasal = aligned();
        nasal[1].symbol = "N".into();
        let before = nasal.clone();
        release_into_pause(&mut nasal, &level(0.0, 0.01), 1e-3, 0.5);
        assert_eq!(nasal, before);
        let mut touching = vec![
            phone("AA1", 0.0, 0.1),
            phone("T", 0.1, 0.13),
            phone("AH1", 0.13, 0.5),
        ];
        let before = touching.clone();
        release_into_pause(&mut touching, &level(0.0, 0.01), 1e-3, 0.5);
        assert_eq!(touching, before);
    }

    #[test]
    fn a_stop_silent_at_its_end_is_held_to_the_first_loud_millisecond() {
        // 1 ms levels: loud to 100 ms, silent 100–150 ms, loud after (the release at 150 ms).
        let level: Vec<f32> = (0..300)
            .map(|ms| if (100..150).contains(&ms) { 0.0 } else { 1.0 })
            .collect();
        let mut phones = vec![
            phone("AE1", 0.0, 0.1),
            phone("P", 0.1, 0.13),
            phone("AH1", 0.13, 0.3),
        ];
        hold_to_release(&mut phones, &level, 1e-3, 0.03);
        assert_eq!(spans(&phones), vec![(0.0, 0.1), (0.1, 0.15), (0.15, 0.3)]);
        // Already at the release, or an M: nothing moves.
        let mut at_release = vec![phone("P", 0.1, 0.15), phone("AH1", 0.15, 0.3)];
        hold_to_release(&mut at_release, &level, 1e-3, 0.03);
        assert_eq!(spans(&at_release), vec![(0.1, 0.15), (0.15, 0.3)]);
        let mut nasal = vec![phone("M", 0.1, 0.13), phone("AH1", 0.13, 0.3)];
        hold_to_release(&mut nasal, &level, 1e-3, 0.03);
        assert_eq!(spans(&nasal), vec![(0.1, 0.13), (0.13, 0.3)]);
    }

    /// 16 kHz audio: a 200 Hz tone at `amp` over each (start, end, amp), silence elsewhere.
    fn tone(spans: &[(f64, f64, f32)], seconds: f64) -> Vec<f32> {
        (0..(seconds * 16_000.0) as usize)
            .map(|n| {
                let t = n as f64 / 16_000.0;
                let amp = spans.iter().find(|s| t >= s.0 && t < s.1).map_or(0.0, |s| s.2);
                amp * (std::f64::consts::TAU * 200.0 * t).sin() as f32
            })
            .collect()
    }

    #[test]
    fn a_pause_over_speech_gives_the_stretch_out_to_the_real_pauses() {
        // Speech 0.2–1.0 s and 1.3–2.0 s, a real (silent) pause between; the search put a
        // pause over 0.5–0.8 s, where the audio is as loud as the rest.
        let audio = tone(&[(0.2, 1.0, 0.5), (1.3, 2.0, 0.5)], 2.2);
        let phones = vec![
            phone("B", 0.2, 0.3),
            phone("IH1", 0.3, 0.5),
            phone("G", 0.8, 1.0),
            phone("M", 1.3, 1.5),
            phone("AE1", 1.5, 2.0),
        ];
        let stretches = loud_pause_stretches(&phones, &audio, 16_000);
        assert_eq!(stretches.len(), 1, "{stretches:?}");
        let (a, b) = stretches[0];
        assert!(
            (a - 0.2).abs() < 0.015 && (b - 1.0).abs() < 0.015,
            "{stretches:?}"
        );
        // The mutation checks: the same pause over silence, and a recording as loud in its
        // pauses as in its speech (no contrast), give nothing.
        let silent = tone(&[(0.2, 0.5, 0.5), (0.8, 1.0, 0.5), (1.3, 2.0, 0.5)], 2.2);
        assert!(loud_pause_stretches(&phones, &silent, 16_000).is_empty());
        let noisy = tone(&[(0.0, 2.2, 0.5)], 2.2);
        assert!(loud_pause_stretches(&phones, &noisy, 16_000).is_empty());
    }

    #[test]
    fn boundaries_inside_a_stretch_are_those_whose_gap_is_centred_in_it() {
        let mut phones = vec![
            phone("B", 0.2, 0.3),
            phone("IH1", 0.3, 0.5),
            phone("G", 0.8, 1.0),
            phone("M", 1.3, 1.5),
        ];
        for (p, w) in phones.iter_mut().zip([0, 0, 1, 2]) {
            p.word = w;
        }
        assert_eq!(
            boundaries_inside(&phones, 3, &[(0.2, 1.0)]),
            vec![true, false, false]
        );
        assert_eq!(boundaries_inside(&phones, 3, &[]), vec![false, false, false]);
    }

    #[test]
    fn a_short_closure_grows_to_the_minimum_and_its_neighbours_give_the_time() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("B", 0.2, 0.23),
            phone("IY1", 0.23, 0.4),
        ];
        widen_closures(&mut phones, 0.06, 0.5, 0.5);
        assert_eq!(spans(&phones), vec![(0.0, 0.185), (0.185, 0.245), (0.245, 0.4)]);
    }

    #[test]
    fn the_lead_splits_the_added_time() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("M", 0.2, 0.23),
            phone("IY1", 0.23, 0.4),
        ];
        widen_closures(&mut phones, 0.06, 0.0, 0.5);
        assert_eq!(spans(&phones), vec![(0.0, 0.2), (0.2, 0.26), (0.26, 0.4)]);
    }

    #[test]
    fn long_closures_and_other_phones_are_left_alone() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("P", 0.2, 0.28),
            phone("T", 0.28, 0.3),
            phone("IY1", 0.3, 0.4),
        ];
        let before = phones.clone();
        widen_closures(&mut phones, 0.06, 0.5, 0.5);
        assert_eq!(phones, before);
    }

    #[test]
    fn a_short_neighbour_keeps_its_floor_and_pauses_and_clip_edges_bound_the_closure() {
        // The T before keeps 30 ms; a pause of 5 ms after the B gives its 5 ms.
        let mut phones = vec![
            phone("T", 0.0, 0.04),
            phone("B", 0.04, 0.07),
            phone("IY1", 0.075, 0.3),
        ];
        widen_closures(&mut phones, 0.06, 0.5, 0.3);
        assert_eq!(spans(&phones), vec![(0.0, 0.03), (0.03, 0.075), (0.075, 0.3)]);
        // At the clip's start nothing comes before 0.
        let mut phones = vec![phone("M", 0.0, 0.03), phone("UW1", 0.03, 0.3)];
        widen_closures(&mut phones, 0.06, 0.5, 0.3);
        assert_eq!(spans(&phones), vec![(0.0, 0.045), (0.045, 0.3)]);
    }

    #[test]
    fn frames_stay_on_the_clock_at_rates_that_are_not_whole_samples_per_ms() {
        // A click at 29.5 s of a 44.1 kHz clip lands in millisecond 29500 (whole 44-sample
        // frames would put it at 29567) and in 10 ms frame 2950 at 22.05 kHz.
        for (rate, per_s, frame) in [(44_100u32, 1000u32, 29_500usize), (22_050, 100, 2950)] {
            let mut x = vec![0.0f32; 30 * rate as usize];
            x[(29.5 * f64::from(rate)) as usize] = 1.0;
            let p = frame_powers(&x, rate, per_s);
            assert_eq!(p.len(), 30 * per_s as usize);
            let loud = p.iter().position(|&v| v > 0.0);
            assert_eq!(loud, Some(frame), "{rate} Hz");
        }
    }
}
