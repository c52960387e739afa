//! Forced alignment measured: `lipsync::align` (PocketSphinx 5prealpha from Debian, through a
//! phone grammar) and, in the same run, PocketSphinx 5.1.1's own forced alignment (PyPI),
//! against reference phone timings; then the downstream checks of `tests/model_evidence.rs`
//! (p/b/m closure, labiodental dominance, vowel apex) on a bake driven by each alignment, and
//! the aligner's speed.
//!
//! ```sh
//! bash scripts/align_eval.sh    # makes the clips and PocketSphinx 5.1.1's alignments, then runs this
//! cargo run --release --features pocketsphinx --example align_eval -- MANIFEST.tsv
//! ```
//!
//! `ALIGN_FRATE=200` runs the aligner at another frame rate; `ALIGN_REFINE=0` without the
//! p/b/m closure widening (`AlignerConfig::refine_closures`); `ALIGN_DUMP=NAME` prints the alignment of the clip whose path ends
//! in NAME; `ALIGN_WRITE=1` writes each clip's alignment to `base.ours.tsv`;
//! `ALIGN_DEBUG_CLOSURE=1` prints each missed p/b/m closure.
//!
//! The manifest has one clip per line: `group<TAB>base<TAB>reference`, where `base.wav` is the
//! audio, `base.txt` its text (else the words of `base.words.tsv`), `base.tsv` the reference
//! timings, `base.ps5.tsv` PocketSphinx 5.1.1's alignment (optional) and `base.dtw.tsv` the
//! espeak-ng + DTW alignment of `scripts/dtw_reference.py` (optional: scored as a third aligner,
//! to measure that reference method where exact timings exist). `reference` names
//! where `base.tsv` comes from: `espeak` (espeak-ng's own phoneme events: exact), or another
//! aligner's name (human speech has no exact timings).
//!
//! Boundaries: reference and alignment are matched phone by phone (an edit-distance alignment
//! of the two phone sequences, pauses included, in which phones of the same manner may pair);
//! each matched pair but the clip's first gives one boundary, the error being the difference
//! of their start times.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use lipsync::align::{Aligner, AlignerConfig};
use lipsync::bake::{bake, BakeOptions, Baked};
use lipsync::formats::{
    is_silence_marker, parse_phoneme_file, read_wav, Label, ParseOptions, PhonemeFormat, PhonemeTrack,
};
use lipsync::phoneme::{parse_symbol, Alphabet, Phone};
use lipsync::rig::Rig;
use lipsync::viseme::{visemes_for, Viseme};
use lipsync_testkit::alignment::boundary_errors;

/// `(phone, start)` of each segment, as the scorer takes them.
fn starts(segments: &[Seg]) -> Vec<(Phone, f64)> {
    segments.iter().map(|s| (s.phone, s.start)).collect()
}

/// One segment of a timing file: its phone (silence included) and span.
#[derive(Clone, Copy, Debug)]
struct Seg {
    phone: Phone,
    start: f64,
    end: f64,
}

fn phone_of(symbol: &str) -> Phone {
    if symbol == "_" || is_silence_marker(symbol) {
        return Phone::SILENCE;
    }
    let arpabet = symbol
        .chars()
        .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit());
    let alphabet = if arpabet { Alphabet::Arpabet } else { Alphabet::Ipa };
    if let Ok(p) = parse_symbol(symbol, alphabet) {
        return p;
    }
    // A row of several IPA symbols (`ɑːɹ`): its first.
    for end in (1..symbol.len()).rev() {
        if let Some(head) = symbol.get(..end) {
            if let Ok(p) = parse_symbol(head, alphabet) {
                return p;
            }
        }
    }
    Phone::SILENCE
}

/// Segments of a track, merged pauses, gaps as pauses.
fn segments(track: &PhonemeTrack) -> Vec<Seg> {
    let mut out: Vec<Seg> = Vec::new();
    let mut t = 0.0;
    for it in &track.items {
        let phone = match &it.label {
            Label::Phoneme { symbol, .. } => phone_of(symbol),
            _ => Phone::SILENCE,
        };
        if it.start_s > t + 1e-6 {
            push(
                &mut out,
                Seg {
                    phone: Phone::SILENCE,
                    start: t,
                    end: it.start_s,
                },
            );
        }
        push(
            &mut out,
            Seg {
                phone,
                start: it.start_s,
                end: it.end_s,
            },
        );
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

/// The downstream checks on a bake, at the reference's phones: (passed, checked) for p/b/m
/// closure, labiodental dominance and vowel apex.
#[derive(Clone, Copy, Debug, Default)]
struct Checks {
    closure: (usize, usize),
    labiodental: (usize, usize),
    apex: (usize, usize),
}

const VOWEL_VISEMES: [Viseme; 7] = [
    Viseme::Aaa,
    Viseme::Ahh,
    Viseme::Ehh,
    Viseme::Iee,
    Viseme::Ohh,
    Viseme::Uuu,
    Viseme::Schwa,
];

fn at(b: &Baked, t: f64) -> [f32; 20] {
    b.sources[((t * b.fps).round().max(0.0) as usize).min(b.sources.len() - 1)]
}

fn checks(b: &Baked, reference: &[Seg]) -> Checks {
    let mut c = Checks::default();
    for (k, s) in reference.iter().enumerate() {
        let mid = 0.5 * (s.start + s.end);
        let w = at(b, mid);
        if s.phone.is_bilabial() {
            c.closure.1 += 1;
            let ok = w[Viseme::Mmm.index()] >= 0.9 && VOWEL_VISEMES.iter().all(|v| w[v.index()] <= 0.1);
            c.closure.0 += usize::from(ok);
            if std::env::var("ALIGN_DEBUG_CLOSURE").is_ok() && !ok {
                eprintln!(
                    "closure missed: {} ref {:.3}-{:.3} checked at {:.3}: MMM {:.2}",
                    s.phone.ipa(),
                    s.start,
                    s.end,
                    mid,
                    w[Viseme::Mmm.index()]
                );
            }
        }
        if s.phone.is_labiodental() {
            c.labiodental.1 += 1;
            let fff = w[Viseme::Fff.index()];
            let ok = Viseme::ALL
                .iter()
                .filter(|&&v| v != Viseme::Fff && v != Viseme::Rest)
                .all(|v| fff > w[v.index()]);
            c.labiodental.0 += usize::from(ok);
        }
        if s.phone.is_vowel() && s.end - s.start >= 0.06 {
            // The vowel's viseme peaks inside the reference vowel (searched up to the
            // neighbouring reference phones with the same viseme, as the model test does).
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
                let x = at(b, t)[v.index()];
                if x > best {
                    best = x;
                    best_t = t;
                }
                t += 0.001;
            }
            c.apex.1 += 1;
            c.apex.0 += usize::from(best_t >= s.start - 1e-3 && best_t <= s.end + 1e-3);
        }
    }
    c
}

#[derive(Default)]
struct Tally {
    errors: Vec<f64>,
    checks: Checks,
    clips: usize,
    failed: usize,
}

impl Tally {
    fn add(&mut self, errs: &[f64], c: Checks) {
        self.errors.extend_from_slice(errs);
        self.clips += 1;
        for (a, b) in [
            (&mut self.checks.closure, c.closure),
            (&mut self.checks.labiodental, c.labiodental),
            (&mut self.checks.apex, c.apex),
        ] {
            a.0 += b.0;
            a.1 += b.1;
        }
    }

    fn row(&mut self) -> String {
        if self.errors.is_empty() {
            return format!("| — | — | — | — | — | — | {} failed |", self.failed);
        }
        self.errors.sort_by(f64::total_cmp);
        let n = self.errors.len();
        let median = self.errors[n / 2] * 1000.0;
        let within = |t: f64| 100.0 * self.errors.iter().filter(|&&e| e <= t).count() as f64 / n as f64;
        let pct = |(a, b): (usize, usize)| {
            if b == 0 {
                "—".to_string()
            } else {
                format!("{:.0} % ({a}/{b})", 100.0 * a as f64 / b as f64)
            }
        };
        format!(
            "| {median:.1} ms | {:.1} % | {:.1} % | {} | {} | {} | {} bnd{} |",
            within(0.02),
            within(0.05),
            pct(self.checks.closure),
            pct(self.checks.labiodental),
            pct(self.checks.apex),
            n,
            if self.failed > 0 {
                format!(", {} failed", self.failed)
            } else {
                String::new()
            }
        )
    }
}

/// CPU time of this thread, seconds (Linux `/proc/thread-self/schedstat`; 0 elsewhere): the
/// machine is shared, so wall time overstates the cost.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|n| n.parse::<f64>().ok()))
        .map_or(0.0, |ns| ns * 1e-9)
}

/// The aligners compared: the name in the table and the suffix of its timing file beside each
/// clip (`base.SUFFIX.tsv`; none for ours, which runs here).
const ALIGNERS: [(&str, &str); 3] = [
    ("lipsync::align", ""),
    ("PocketSphinx 5.1.1", "ps5"),
    ("espeak-ng + DTW", "dtw"),
];

fn write_tsv(path: &str, track: &PhonemeTrack) -> std::io::Result<()> {
    let mut out = String::new();
    for it in &track.items {
        let label = match &it.label {
            Label::Phoneme { symbol, .. } => symbol.as_str(),
            _ => "sil",
        };
        out.push_str(&format!("{:.3}\t{:.3}\t{label}\n", it.start_s, it.end_s));
    }
    std::fs::write(path, out)
}

fn read_track(path: &Path) -> Option<PhonemeTrack> {
    parse_phoneme_file(path, PhonemeFormat::Tsv, &ParseOptions::default()).ok()
}

fn text_of(base: &str) -> Option<String> {
    if let Ok(t) = std::fs::read_to_string(format!("{base}.txt")) {
        return Some(t.trim().to_string());
    }
    let words = std::fs::read_to_string(format!("{base}.words.tsv")).ok()?;
    Some(
        words
            .lines()
            .filter_map(|l| l.split('\t').nth(2))
            .collect::<Vec<_>>()
            .join(" "),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (normalise_only, manifest) = match args.as_slice() {
        [flag, m] if flag == "--normalise" => (true, m.clone()),
        [m] => (false, m.clone()),
        _ => return Err("usage: align_eval [--normalise] MANIFEST.tsv".into()),
    };
    let lines = std::fs::read_to_string(&manifest)?;
    if normalise_only {
        // The words as lipsync says them, for PocketSphinx 5.1.1 (scripts/align_ps5.py).
        for line in lines
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        {
            let base = line.split('\t').nth(1).ok_or("bad manifest line")?;
            let text = text_of(base).ok_or_else(|| format!("{base}: no text"))?;
            std::fs::write(
                format!("{base}.norm.txt"),
                lipsync::g2p::normalise::words(&text).join(" ") + "\n",
            )?;
        }
        return Ok(());
    }
    let mut config = AlignerConfig::default();
    if let Ok(f) = std::env::var("ALIGN_FRATE") {
        config.frame_rate = f.parse()?;
    }
    if std::env::var("ALIGN_REFINE").is_ok_and(|v| v == "0") {
        config.refine_closures = false;
    }
    let t0 = Instant::now();
    let mut aligner = Aligner::new(&config)?;
    aligner.prepare(16_000)?;
    let load_s = t0.elapsed().as_secs_f64();
    let rig = Rig::preset("paper")?;
    let mut options = BakeOptions::default();
    options.fps = 1000.0;
    // (group, reference kind) → a tally per aligner of ALIGNERS
    let mut tallies: BTreeMap<(String, String), [Tally; 3]> = BTreeMap::new();
    let (mut audio_s, mut align_s) = (0.0, Vec::new());
    let mut unknown_words = 0usize;
    let mut words_total = 0usize;
    for line in lines
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
    {
        let f: Vec<&str> = line.split('\t').collect();
        let [group, base, reference] = f[..] else {
            return Err(format!("{manifest}: bad line {line:?}").into());
        };
        let audio = read_wav(format!("{base}.wav"))?;
        let samples = audio.to_mono();
        let seconds = samples.len() as f64 / f64::from(audio.sample_rate);
        let text = text_of(base).ok_or_else(|| format!("{base}: no .txt or .words.tsv"))?;
        let refs = segments(&read_track(Path::new(&format!("{base}.tsv"))).ok_or("reference")?);
        let tally = tallies
            .entry((group.to_string(), reference.to_string()))
            .or_default();
        let score = |t: &mut Tally, track: &PhonemeTrack| -> Result<(), Box<dyn std::error::Error>> {
            let b = bake(&samples, audio.sample_rate, track, &rig, &options)?;
            t.add(
                &boundary_errors(&starts(&refs), &starts(&segments(track))),
                checks(&b, &refs),
            );
            Ok(())
        };
        let started = Instant::now();
        let cpu0 = thread_cpu_s();
        let result = aligner.align(&samples, audio.sample_rate, &text);
        let took = started.elapsed().as_secs_f64();
        let cpu = thread_cpu_s() - cpu0;
        match result {
            Ok(a) => {
                audio_s += seconds;
                align_s.push((took, seconds, cpu));
                unknown_words += a.unknown_words().count();
                words_total += a.words.len();
                let track = a.to_track();
                if std::env::var("ALIGN_DUMP").is_ok_and(|d| base.ends_with(&d)) {
                    for it in &track.items {
                        eprintln!("{:.3}\t{:.3}\t{:?}", it.start_s, it.end_s, it.label);
                    }
                }
                if std::env::var("ALIGN_WRITE").is_ok() {
                    write_tsv(&format!("{base}.ours.tsv"), &track)?;
                }
                if std::env::var("ALIGN_DEBUG_CLOSURE").is_ok() {
                    eprintln!("{base}:");
                }
                score(&mut tally[0], &track)?;
            }
            Err(e) => {
                eprintln!("{base}: {e}");
                tally[0].failed += 1;
            }
        }
        for (k, (_, suffix)) in ALIGNERS.iter().enumerate().skip(1) {
            if suffix == &"ps5" && reference == "pocketsphinx-5.1.1" {
                continue;
            }
            match read_track(Path::new(&format!("{base}.{suffix}.tsv"))) {
                Some(t) => score(&mut tally[k], &t)?,
                // No comparison file: PocketSphinx 5.1.1 failed on the clip (it lacks a word);
                // the DTW reference is made only for some sets.
                None if suffix == &"ps5" => tally[k].failed += 1,
                None => {}
            }
        }
    }
    println!("Boundary error against the reference, and the checks of tests/model_evidence.rs on the aligned bake (paper rig, 1 ms frames), at the reference's phones.\n");
    println!("| group | reference | aligner | median | ≤ 20 ms | ≤ 50 ms | p/b/m closed | labiodental | vowel apex | boundaries |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut all: BTreeMap<String, [Tally; 3]> = BTreeMap::new();
    for ((group, reference), tally) in &mut tallies {
        for (k, t) in tally.iter_mut().enumerate() {
            if k == 0 || t.clips > 0 || t.failed > 0 {
                println!("| {group} | {reference} | {} {}", ALIGNERS[k].0, t.row());
            }
        }
        let sum = all.entry(reference.clone()).or_default();
        for (a, t) in sum.iter_mut().zip(tally.iter()) {
            a.errors.extend_from_slice(&t.errors);
            a.failed += t.failed;
            a.clips += t.clips;
            let (dst, src) = (&mut a.checks, t.checks);
            for (d, s) in [
                (&mut dst.closure, src.closure),
                (&mut dst.labiodental, src.labiodental),
                (&mut dst.apex, src.apex),
            ] {
                d.0 += s.0;
                d.1 += s.1;
            }
        }
    }
    for (reference, tally) in &mut all {
        for (k, t) in tally.iter_mut().enumerate() {
            if k == 0 || t.clips > 0 {
                println!("| **all** | {reference} | {} {}", ALIGNERS[k].0, t.row());
            }
        }
    }
    let mut rt: Vec<f64> = align_s.iter().map(|(_, s, c)| s / c.max(1e-9)).collect();
    rt.sort_by(f64::total_cmp);
    let wall: f64 = align_s.iter().map(|(t, _, _)| t).sum();
    let cpu: f64 = align_s.iter().map(|(_, _, c)| c).sum();
    println!(
        "\nSpeed, one thread: {:.1} s of audio aligned in {:.2} s of CPU = {:.0}× real time (per clip median {:.0}×, slowest {:.0}×); wall clock {:.2} s = {:.0}× on this shared machine; dictionary load {:.2} s. Frame rate {} /s.",
        audio_s,
        cpu,
        audio_s / cpu.max(1e-9),
        rt.get(rt.len() / 2).copied().unwrap_or(0.0),
        rt.first().copied().unwrap_or(0.0),
        wall,
        audio_s / wall.max(1e-9),
        load_s,
        config.frame_rate
    );
    println!(
        "Words not in the dictionary (pronounced from stems or rules): {unknown_words} of {words_total}."
    );
    Ok(())
}
