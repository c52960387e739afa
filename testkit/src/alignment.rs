//! Scoring a phone alignment against a reference (`tests/align.rs`, `examples/align_eval.rs`):
//! the reference's segments, the boundary errors of the phones an edit-distance pairing
//! matches, espeak-ng's stops held over their closures, and the downstream checks of
//! `tests/model_evidence.rs` on a bake.

use lipsync::bake::Baked;
use lipsync::formats::{is_silence_marker, Label, PhonemeTrack};
use lipsync::phoneme::{parse_symbol, Alphabet, Manner, Phone};
use lipsync::viseme::{visemes_for, Viseme};

/// One segment of a timing file: its phone (silence included) and span, seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seg {
    /// The phone; [`Phone::SILENCE`] for a pause.
    pub phone: Phone,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
    /// A stop's closure as [`hold_stops_over_closures`] recovered it (`None` elsewhere): the
    /// span up to its release over which the lips of a p or b are shut. The closure check
    /// looks at its midpoint rather than the segment's.
    pub closure: Option<(f64, f64)>,
}

impl Seg {
    /// A segment without a recovered closure.
    pub fn new(phone: Phone, start: f64, end: f64) -> Seg {
        Seg {
            phone,
            start,
            end,
            closure: None,
        }
    }
}

/// The phone of a timing row: ARPAbet (`AO1`), IPA as espeak-ng names it, and for a row of
/// several IPA symbols (`ɑːɹ`) its first; silence markers, `_` and anything unparsable are
/// silence.
pub fn phone_of(symbol: &str) -> Phone {
    if symbol == "_" || is_silence_marker(symbol) {
        return Phone::SILENCE;
    }
    let arpabet = symbol
        .chars()
        .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit());
    let alphabet = if arpabet { Alphabet::Arpabet } else { Alphabet::Ipa };
    (1..=symbol.len())
        .rev()
        .filter_map(|n| symbol.get(..n))
        .find_map(|s| parse_symbol(s, alphabet).ok())
        .unwrap_or(Phone::SILENCE)
}

/// The segments of a track in order: neighbouring pauses merged, gaps as pauses, empty items
/// dropped.
pub fn segments(track: &PhonemeTrack) -> Vec<Seg> {
    let mut out: Vec<Seg> = Vec::new();
    let mut t = 0.0;
    for it in &track.items {
        let phone = match &it.label {
            Label::Phoneme { symbol, .. } => phone_of(symbol),
            _ => Phone::SILENCE,
        };
        if it.start_s > t + 1e-6 {
            push(&mut out, Seg::new(Phone::SILENCE, t, it.start_s));
        }
        push(&mut out, Seg::new(phone, it.start_s, it.end_s));
        t = it.end_s;
    }
    out
}

fn push(out: &mut Vec<Seg>, s: Seg) {
    if s.end <= s.start {
        return;
    }
    if let Some(last) = out.last_mut() {
        if last.phone.is_silence() && s.phone.is_silence() {
            last.end = s.end;
            return;
        }
    }
    out.push(s);
}

/// `(phone, start)` of each segment, as [`boundary_errors`] takes them.
pub fn starts(segments: &[Seg]) -> Vec<(Phone, f64)> {
    segments.iter().map(|s| (s.phone, s.start)).collect()
}

/// `(phone, start)` of each item of a track as it stands, no pauses merged or gaps filled:
/// phonemes by [`phone_of`], pauses and other labels as silence. What the live evaluations
/// pair, a finished line's alignment or a clip's exact events.
pub fn item_starts(track: &PhonemeTrack) -> Vec<(Phone, f64)> {
    track
        .items
        .iter()
        .map(|it| {
            let phone = match &it.label {
                Label::Phoneme { symbol, .. } => phone_of(symbol),
                _ => Phone::SILENCE,
            };
            (phone, it.start_s)
        })
        .collect()
}

/// The nearest-rank `p`-quantile of `values` (`p` in 0..=1; 0.5 is the median, the upper one
/// of an even count); NaN when empty, so that no figure is made up.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize]
}

/// The median of `errors` and the share of them at most `within` (both 0 when empty).
pub fn median_and_share_within(errors: &[f64], within: f64) -> (f64, f64) {
    if errors.is_empty() {
        return (0.0, 0.0);
    }
    let mut e = errors.to_vec();
    e.sort_by(f64::total_cmp);
    let share = e.iter().filter(|&&x| x <= within).count() as f64 / e.len() as f64;
    (e[e.len() / 2], share)
}

/// How far below the clip's loudest 10 ms a millisecond must be to count as a stop's closure,
/// dB. espeak-ng's closures are digital silence or a vowel's decaying tail (25–40 dB down);
/// the bursts and aspiration after them are 15–25 dB down, voicing louder still.
pub const CLOSURE_QUIET_DB: f64 = 30.0;

/// The window, ms, over which a closure's level is read when single milliseconds of it are
/// over [`CLOSURE_QUIET_DB`]: one pitch period of a voice at 200 Hz (espeak-ng's female voices
/// are at 200–250 Hz; the male ones' closures are digital silence).
pub const PERIOD_MS: usize = 5;

/// The shortest quiet stretch taken for a closure, seconds.
const MIN_CLOSURE_S: f64 = 0.005;

/// What the phone before a stop keeps of its own row when the stop takes its closure back,
/// seconds.
const KEEP_BEFORE_S: f64 = 0.01;

/// The closure taken for a stop after a pause, seconds: the shortest espeak-ng makes after a
/// sound (its pre-pause at 230 words/min, measured with this function).
const CLOSURE_AFTER_PAUSE_S: f64 = 0.02;

/// espeak-ng's reference with each stop (plosive or affricate) over its closure rather than
/// from its release.
///
/// espeak-ng sends a stop's phoneme event after the stop's pre-pause (`synthesize.c`,
/// `Generate`: `DoPause(p->prepause)` precedes `DoPhonemeMarker`), so an unvoiced stop's row
/// (and a voiced one's after a consonant) holds only its burst and what follows, while its
/// silent closure ends the row before it: the lips of a p or b are already open over the
/// row. Phonetic labels (TIMIT's closure plus release, HTS, forced aligners) put a stop over
/// its closure. Here each stop directly after a sounding phone takes back the quiet stretch
/// (every millisecond [`CLOSURE_QUIET_DB`] below the clip's loudest 10 ms, on its own or
/// over the [`PERIOD_MS`] ms ending at it) that ends at its event, when it is at least 5 ms; the phone before keeps at least 10 ms; that stretch is the
/// stop's [`Seg::closure`]. A stop after a pause keeps its start (where its closure begins
/// inside the silence is not in the audio) and gets the last 20 ms of the pause as its
/// closure. A voiced stop whose closure is voiced inside its own row (espeak-ng's
/// pre-voicing, after a vowel) is left as it is.
pub fn hold_stops_over_closures(reference: &[Seg], samples: &[f32], rate: u32) -> Vec<Seg> {
    hold_stops_over_closures_read_over(reference, samples, rate, PERIOD_MS)
}

/// [`hold_stops_over_closures`] with a closure's level read over `window_ms` ms instead of
/// [`PERIOD_MS`] (1: every millisecond on its own, the definition before the window).
pub fn hold_stops_over_closures_read_over(
    reference: &[Seg],
    samples: &[f32],
    rate: u32,
    window_ms: usize,
) -> Vec<Seg> {
    let per_ms = (rate as usize / 1000).max(1);
    let level: Vec<f64> = samples
        .chunks_exact(per_ms)
        .map(|c| c.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>() / per_ms as f64)
        .collect();
    let loudest = level
        .windows(10)
        .map(|w| w.iter().sum::<f64>() / 10.0)
        .fold(0.0f64, f64::max);
    let quiet = loudest * 10f64.powf(-CLOSURE_QUIET_DB / 10.0);
    let mut out = reference.to_vec();
    for i in 1..out.len() {
        let (prev, stop) = (out[i - 1], out[i]);
        let is_stop = matches!(stop.phone.manner(), Manner::Plosive | Manner::Affricate)
            && !matches!(stop.phone.ipa(), "ʔ" | "ɾ");
        if !is_stop {
            continue;
        }
        if prev.phone.is_silence() {
            out[i].closure = Some(((stop.start - CLOSURE_AFTER_PAUSE_S).max(prev.start), stop.start));
            continue;
        }
        let floor = ((prev.start + KEEP_BEFORE_S) * 1000.0).ceil() as usize;
        let event = (stop.start * 1000.0).floor() as usize;
        let mut onset = event;
        while onset > floor && closure_quiet_at(&level, onset - 1, quiet, window_ms.max(1)) {
            onset -= 1;
        }
        if event - onset >= (MIN_CLOSURE_S * 1000.0) as usize {
            let t = onset as f64 / 1000.0;
            out[i - 1].end = t;
            out[i].start = t;
            out[i].closure = Some((t, stop.start));
        }
    }
    out
}

/// Whether millisecond `k` of `level` (mean power per ms) belongs to a closure: it is below
/// `quiet`, or the mean over the `window_ms` ms ending at it ([`PERIOD_MS`]) is. A closure that is not
/// digital silence (espeak-ng's `+f3`/`+f5` voices, `female_*`: a residue periodic at the
/// voice's f0, −30 to −50 dB) is as loud as its pitch pulses make each millisecond, so single
/// milliseconds of it rise above the line; their level over a period does not. The window
/// looks back, away from the event: before a closure the louder phone it ends rules the mean,
/// so the walk still stops where that phone's sound stops.
fn closure_quiet_at(level: &[f64], k: usize, quiet: f64, window_ms: usize) -> bool {
    let Some(&l) = level.get(k) else { return false };
    if l < quiet {
        return true;
    }
    let from = (k + 1).saturating_sub(window_ms);
    let window = &level[from..=k];
    window.len() == window_ms && window.iter().sum::<f64>() / (window_ms as f64) < quiet
}

/// Start-time errors, in seconds, of the phones that an edit-distance pairing of `reference`
/// and `hypothesis` (each `(phone, start_s)`, in order) matches. Substitution costs 0 for the
/// same phone, 0.4 within a manner, 1 otherwise and 2.5 between silence and speech; insertion
/// and deletion cost 1. The first pair is left out (both start at the clip's edge).
pub fn boundary_errors(reference: &[(Phone, f64)], hypothesis: &[(Phone, f64)]) -> Vec<f64> {
    boundary_pairs(reference, hypothesis)
        .into_iter()
        .map(|(_, _, e)| e)
        .collect()
}

/// The pairs [`boundary_errors`] scores: `(reference index, hypothesis index, error in
/// seconds)`, last pair first.
pub fn boundary_pairs(reference: &[(Phone, f64)], hypothesis: &[(Phone, f64)]) -> Vec<(usize, usize, f64)> {
    let cost = |a: &Phone, b: &Phone| {
        if a.is_silence() != b.is_silence() {
            2.5
        } else if a.ipa() == b.ipa() {
            0.0
        } else if a.manner() == b.manner() {
            0.4
        } else {
            1.0
        }
    };
    let (r, h) = (reference, hypothesis);
    let (n, m) = (r.len(), h.len());
    let mut d = vec![vec![0.0f64; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i as f64;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j as f64;
    }
    for i in 1..=n {
        for j in 1..=m {
            d[i][j] = (d[i - 1][j - 1] + cost(&r[i - 1].0, &h[j - 1].0))
                .min(d[i - 1][j] + 1.0)
                .min(d[i][j - 1] + 1.0);
        }
    }
    let (mut i, mut j, mut errs) = (n, m, Vec::new());
    while i > 0 && j > 0 {
        if (d[i][j] - (d[i - 1][j - 1] + cost(&r[i - 1].0, &h[j - 1].0))).abs() < 1e-9 {
            if i > 1 && j > 1 {
                errs.push((i - 1, j - 1, (r[i - 1].1 - h[j - 1].1).abs()));
            }
            i -= 1;
            j -= 1;
        } else if (d[i][j] - (d[i - 1][j] + 1.0)).abs() < 1e-9 {
            i -= 1;
        } else {
            j -= 1;
        }
    }
    errs
}

/// The downstream checks of `tests/model_evidence.rs` on a bake, at the reference's phones:
/// (passed, checked) for each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Checks {
    /// p, b, m: at the phone's midpoint (its [`Seg::closure`]'s, when it has one) MMM ≥ 0.9
    /// and every vowel viseme ≤ 0.1.
    pub closure: (usize, usize),
    /// f, v: at the midpoint FFF above every other viseme but rest.
    pub labiodental: (usize, usize),
    /// A vowel of 60 ms or more: its viseme peaks inside it (searched up to the neighbouring
    /// reference phones with the same viseme).
    pub apex: (usize, usize),
}

impl Checks {
    /// Adds another clip's counts.
    pub fn add(&mut self, other: Checks) {
        for (a, b) in [
            (&mut self.closure, other.closure),
            (&mut self.labiodental, other.labiodental),
            (&mut self.apex, other.apex),
        ] {
            a.0 += b.0;
            a.1 += b.1;
        }
    }
}

/// The bake's source weights at `t` seconds (the nearest frame, clamped to the clip).
pub fn sources_at(b: &Baked, t: f64) -> [f32; 20] {
    b.sources[((t * b.fps).round().max(0.0) as usize).min(b.sources.len() - 1)]
}

/// Whether the lips are closed at `t`: MMM ≥ 0.9 and every vowel viseme ≤ 0.1.
pub fn lips_closed_at(b: &Baked, t: f64) -> bool {
    let w = sources_at(b, t);
    w[Viseme::Mmm.index()] >= 0.9
        && Viseme::ALL
            .iter()
            .filter(|v| v.is_vowel())
            .all(|v| w[v.index()] <= 0.1)
}

/// Whether FFF is above every other viseme but rest at `t` (a labiodental's contact).
pub fn labiodental_dominates_at(b: &Baked, t: f64) -> bool {
    let w = sources_at(b, t);
    let fff = w[Viseme::Fff.index()];
    Viseme::ALL
        .iter()
        .filter(|&&v| v != Viseme::Fff && v != Viseme::Rest)
        .all(|v| fff > w[v.index()])
}

/// When the vowel `reference[k]`'s viseme peaks (1 ms steps), searched up to 150 ms either side
/// but never past a neighbouring reference phone with the same viseme (whose curve shares the
/// channel).
pub fn vowel_peak_s(b: &Baked, reference: &[Seg], k: usize) -> f64 {
    let s = &reference[k];
    let v = visemes_for(&s.phone).first();
    let mut lo = s.start - 0.15;
    let mut hi = s.end + 0.15;
    for (o, q) in reference.iter().enumerate() {
        if o != k && !q.phone.is_silence() && visemes_for(&q.phone).visemes().any(|x| x == v) {
            if q.end <= s.start {
                lo = lo.max(q.end);
            } else if q.start >= s.end {
                hi = hi.min(q.start);
            }
        }
    }
    let (mut best_t, mut best) = (lo, -1.0f32);
    let mut t = lo.max(0.0);
    while t <= hi {
        let x = sources_at(b, t)[v.index()];
        if x > best {
            best = x;
            best_t = t;
        }
        t += 0.001;
    }
    best_t
}

/// The checks on bake `b` at the phones of `reference`.
pub fn checks(b: &Baked, reference: &[Seg]) -> Checks {
    let mut c = Checks::default();
    for (k, s) in reference.iter().enumerate() {
        let mid = 0.5 * (s.start + s.end);
        if s.phone.is_bilabial() {
            let (a, z) = s.closure.unwrap_or((s.start, s.end));
            c.closure.1 += 1;
            c.closure.0 += usize::from(lips_closed_at(b, 0.5 * (a + z)));
        }
        if s.phone.is_labiodental() {
            c.labiodental.1 += 1;
            c.labiodental.0 += usize::from(labiodental_dominates_at(b, mid));
        }
        if s.phone.is_vowel() && s.end - s.start >= 0.06 {
            let peak = vowel_peak_s(b, reference, k);
            c.apex.1 += 1;
            c.apex.0 += usize::from(peak >= s.start - 1e-3 && peak <= s.end + 1e-3);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(symbol: &str, start: f64, end: f64) -> Seg {
        Seg::new(phone_of(symbol), start, end)
    }

    #[test]
    fn a_stop_takes_back_the_silence_before_its_event_and_nothing_else_moves() {
        // 16 kHz: a loud vowel 0–0.2 s, silence 0.2–0.24 s (the closure), a burst 0.24–0.26 s.
        let rate = 16_000;
        let mut samples = vec![0.0f32; 8000];
        for (n, x) in samples.iter_mut().enumerate() {
            let t = n as f64 / f64::from(rate);
            *x = if t < 0.2 {
                0.5 * (t * 900.0).sin() as f32
            } else if (0.24..0.26).contains(&t) {
                0.1 * (t * 5000.0).sin() as f32
            } else if t >= 0.26 {
                0.5 * (t * 700.0).sin() as f32
            } else {
                0.0
            };
        }
        let reference = vec![
            seg("_", 0.0, 0.05),
            seg("æ", 0.05, 0.24),
            seg("p", 0.24, 0.26),
            seg("ʌ", 0.26, 0.5),
        ];
        let held = hold_stops_over_closures(&reference, &samples, rate);
        assert!((held[2].start - 0.2).abs() < 0.002, "{:?}", held[2]);
        assert_eq!(held[2].closure, Some((held[2].start, 0.24)));
        assert_eq!(held[1].end, held[2].start);
        assert_eq!((held[0], held[3]), (reference[0], reference[3]));
        // After a pause the stop stays at its event, its closure the pause's last 20 ms.
        let after_pause = vec![seg("_", 0.0, 0.24), seg("p", 0.24, 0.26), seg("ʌ", 0.26, 0.5)];
        let held = hold_stops_over_closures(&after_pause, &samples, rate);
        assert_eq!(held[1].start, 0.24);
        assert_eq!(held[1].closure, Some((0.22, 0.24)));
        // A loud phone before keeps its row.
        let loud = vec![seg("ʌ", 0.0, 0.2), seg("p", 0.2, 0.26), seg("ʌ", 0.26, 0.5)];
        assert_eq!(hold_stops_over_closures(&loud, &samples, rate), loud);
    }

    #[test]
    fn a_closure_with_pitch_pulses_over_the_line_is_taken_whole_and_a_vowel_tail_is_not() {
        // 16 kHz: a loud vowel 0–0.2 s; 0.2–0.24 s a closure whose residue is one 1-ms pulse
        // every 4 ms at −28 dB under the vowel and −45 dB between; a burst 0.24–0.26 s.
        let rate = 16_000;
        let amp = |db: f64| 0.5 * 10f64.powf(db / 20.0);
        let mut samples = vec![0.0f32; 8000];
        for (n, x) in samples.iter_mut().enumerate() {
            let t = n as f64 / f64::from(rate);
            let ms = n / 16;
            let a = if t < 0.2 {
                0.5
            } else if t < 0.24 {
                amp(if ms % 4 == 3 { -28.0 } else { -45.0 })
            } else if t < 0.26 {
                0.1
            } else {
                0.5
            };
            *x = (a * (t * 8000.0 * std::f64::consts::PI).sin()) as f32;
        }
        let reference = vec![seg("æ", 0.0, 0.24), seg("p", 0.24, 0.26), seg("ʌ", 0.26, 0.5)];
        let held = hold_stops_over_closures(&reference, &samples, rate);
        // Within a period of the closure's start (a pulse there has the vowel in its window).
        assert!((0.2..=0.205).contains(&held[1].start), "{:?}", held[1]);
        // Per millisecond alone the walk stops at the last pulse (0.239 s): no closure.
        let level: Vec<f64> = samples
            .chunks_exact(16)
            .map(|c| c.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>() / 16.0)
            .collect();
        let quiet = 0.125 * 10f64.powf(-CLOSURE_QUIET_DB / 10.0);
        assert!(level[239] > quiet && closure_quiet_at(&level, 239, quiet, PERIOD_MS));
        let per_ms = hold_stops_over_closures_read_over(&reference, &samples, rate, 1);
        assert_eq!(per_ms, reference);
        // The vowel's last millisecond is loud over any window.
        assert!(!closure_quiet_at(&level, 199, quiet, PERIOD_MS));
    }
}
