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
//! p/b/m closure widening (`AlignerConfig::refine_closures`); `ALIGN_LOUD_PAUSES=0` without the
//! second search of a clip with a pause over speech (`AlignerConfig::recheck_loud_pauses`); `ALIGN_DUMP=NAME` prints the alignment of the clip whose path ends
//! in NAME; `ALIGN_WRITE=1` writes each clip's alignment to `base.ours.tsv`;
//! `ALIGN_DEBUG_CLOSURE=1` prints each missed p/b/m closure; `ALIGN_PAIRS=FILE` appends every
//! scored boundary (aligner, group, clip, definition, reference phones before/at/after, their
//! span, the paired phone and its span, the error) to FILE; `ALIGN_PER_CLIP=1` prints each
//! clip's seconds and aligner thread CPU seconds; `ALIGN_CLOSURE_WINDOW_MS=1` reads each
//! closure millisecond on its own (`hold_stops_over_closures_read_over`; default 5).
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
use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, Label, ParseOptions, PhonemeFormat, PhonemeTrack};
use lipsync::rig::Rig;
use lipsync::viseme::Viseme;
use lipsync_testkit::alignment::{
    boundary_errors, checks, hold_stops_over_closures_read_over, segments, sources_at, starts, Checks, Seg,
};

/// The two readings of a reference: as its file gives it, and (espeak-ng's only) with each
/// stop held over its closure (`hold_stops_over_closures`).
const DEFINITIONS: [&str; 2] = ["events", "closures"];

#[derive(Default)]
struct Score {
    errors: Vec<f64>,
    checks: Checks,
}

#[derive(Default)]
struct Tally {
    scores: [Score; 2],
    clips: usize,
    failed: usize,
}

impl Tally {
    fn add(&mut self, definition: usize, errs: &[f64], c: Checks) {
        let s = &mut self.scores[definition];
        s.errors.extend_from_slice(errs);
        s.checks.add(c);
        self.clips += usize::from(definition == 0);
    }

    fn merge(&mut self, other: &Tally) {
        for (a, b) in self.scores.iter_mut().zip(&other.scores) {
            a.errors.extend_from_slice(&b.errors);
            a.checks.add(b.checks);
        }
        self.clips += other.clips;
        self.failed += other.failed;
    }

    fn row(&mut self, definition: usize) -> String {
        let failed = self.failed;
        let s = &mut self.scores[definition];
        if s.errors.is_empty() {
            return format!("| — | — | — | — | — | — | {failed} failed |");
        }
        s.errors.sort_by(f64::total_cmp);
        let n = s.errors.len();
        let median = s.errors[n / 2] * 1000.0;
        let within = |t: f64| 100.0 * s.errors.iter().filter(|&&e| e <= t).count() as f64 / n as f64;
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
            pct(s.checks.closure),
            pct(s.checks.labiodental),
            pct(s.checks.apex),
            n,
            if failed > 0 {
                format!(", {failed} failed")
            } else {
                String::new()
            }
        )
    }
}

/// `ALIGN_DEBUG_CLOSURE=1`: each p/b/m a bake leaves open, with the aligned phones around it
/// and the bake's MMM every 10 ms over the reference phone.
fn debug_closures(who: &str, base: &str, b: &lipsync::bake::Baked, reference: &[Seg], track: &[Seg]) {
    for s in reference.iter().filter(|s| s.phone.is_bilabial()) {
        let (a, z) = s.closure.unwrap_or((s.start, s.end));
        let mid = 0.5 * (a + z);
        if lipsync_testkit::alignment::lips_closed_at(b, mid) {
            continue;
        }
        let near: Vec<String> = track
            .iter()
            .filter(|h| h.end > s.start - 0.1 && h.start < s.end + 0.1)
            .map(|h| format!("{} {:.3}-{:.3}", h.phone.ipa(), h.start, h.end))
            .collect();
        let mut mmm = Vec::new();
        let mut t = s.start;
        while t <= s.end + 1e-9 {
            mmm.push(format!("{:.2}", sources_at(b, t)[Viseme::Mmm.index()]));
            t += 0.01;
        }
        eprintln!(
            "{who} {base}: {} ref {:.3}-{:.3} (mid {mid:.3}) open; aligned [{}]; MMM {}",
            s.phone.ipa(),
            s.start,
            s.end,
            near.join(", "),
            mmm.join(" ")
        );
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
    if std::env::var("ALIGN_LOUD_PAUSES").is_ok_and(|v| v == "0") {
        config.recheck_loud_pauses = false;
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
    let debug = std::env::var("ALIGN_DEBUG_CLOSURE").is_ok();
    // 1 reads each closure millisecond on its own (the closure definition before its 5 ms window).
    let closure_window_ms: usize = match std::env::var("ALIGN_CLOSURE_WINDOW_MS") {
        Ok(v) => v
            .parse()
            .map_err(|_| format!("ALIGN_CLOSURE_WINDOW_MS={v:?}: not a count of ms"))?,
        Err(_) => lipsync_testkit::alignment::PERIOD_MS,
    };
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
        // Only espeak-ng's events put a stop at its release; the other references (aligners,
        // HTS labels) already span closures.
        let held = if reference == "espeak" {
            hold_stops_over_closures_read_over(&refs, &samples, audio.sample_rate, closure_window_ms)
        } else {
            refs.clone()
        };
        let tally = tallies
            .entry((group.to_string(), reference.to_string()))
            .or_default();
        let score = |t: &mut Tally,
                     who: &str,
                     track: &PhonemeTrack|
         -> Result<(), Box<dyn std::error::Error>> {
            let b = bake(&samples, audio.sample_rate, track, &rig, &options)?;
            let hyp = segments(track);
            for (k, r) in [&refs, &held].into_iter().enumerate() {
                t.add(k, &boundary_errors(&starts(r), &starts(&hyp)), checks(&b, r));
                if let Ok(path) = std::env::var("ALIGN_PAIRS") {
                    use std::io::Write;
                    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
                    for (i, j, e) in lipsync_testkit::alignment::boundary_pairs(&starts(r), &starts(&hyp)) {
                        if i == 0 || j == 0 {
                            continue;
                        }
                        let name = |s: Option<&Seg>| s.map_or("-".to_string(), |s| s.phone.ipa().to_string());
                        writeln!(
                            f,
                            "{who}\t{group}\t{base}\t{k}\t{}\t{}\t{}\t{:.4}\t{:.4}\t{}\t{:.4}\t{:.4}\t{e:.4}",
                            name(r.get(i.wrapping_sub(1))),
                            name(r.get(i)),
                            name(r.get(i + 1)),
                            r[i].start,
                            r[i].end,
                            name(hyp.get(j)),
                            hyp[j].start,
                            hyp[j].end,
                        )?;
                    }
                }
            }
            if debug {
                debug_closures(who, base, &b, &held, &hyp);
            }
            Ok(())
        };
        let started = Instant::now();
        let cpu0 = thread_cpu_s();
        let result = aligner.align(&samples, audio.sample_rate, &text);
        let took = started.elapsed().as_secs_f64();
        let cpu = thread_cpu_s() - cpu0;
        if std::env::var("ALIGN_PER_CLIP").is_ok() {
            eprintln!("CLIP\t{base}\t{seconds:.3}\t{cpu:.4}\t{}", result.is_ok());
        }
        match result {
            Ok(a) => {
                audio_s += seconds;
                align_s.push((took, seconds, cpu, base.to_string()));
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
                score(&mut tally[0], ALIGNERS[0].0, &track)?;
            }
            Err(e) => {
                eprintln!("{base}: {e}");
                tally[0].failed += 1;
            }
        }
        for (k, (name, suffix)) in ALIGNERS.iter().enumerate().skip(1) {
            if suffix == &"ps5" && reference == "pocketsphinx-5.1.1" {
                continue;
            }
            match read_track(Path::new(&format!("{base}.{suffix}.tsv"))) {
                Some(t) => score(&mut tally[k], name, &t)?,
                // No comparison file: PocketSphinx 5.1.1 failed on the clip (it lacks a word);
                // the DTW reference is made only for some sets.
                None if suffix == &"ps5" => tally[k].failed += 1,
                None => {}
            }
        }
    }
    let mut all: BTreeMap<String, [Tally; 3]> = BTreeMap::new();
    for ((_, reference), tally) in &tallies {
        let sum = all.entry(reference.clone()).or_default();
        for (a, t) in sum.iter_mut().zip(tally.iter()) {
            a.merge(t);
        }
    }
    for (d, definition) in DEFINITIONS.iter().enumerate() {
        if d == 0 {
            println!("Boundary error against the reference, and the checks of tests/model_evidence.rs on the aligned bake (paper rig, 1 ms frames), at the reference's phones.");
        } else {
            println!("\nThe same with espeak-ng's stops held over their closures (testkit `hold_stops_over_closures`: a stop's row starts where the silence before its release starts); other references unchanged.");
        }
        println!("\n| group | reference ({definition}) | aligner | median | ≤ 20 ms | ≤ 50 ms | p/b/m closed | labiodental | vowel apex | boundaries |");
        println!("|---|---|---|---|---|---|---|---|---|---|");
        for ((group, reference), tally) in &mut tallies {
            if d == 1 && reference != "espeak" {
                continue;
            }
            for (k, t) in tally.iter_mut().enumerate() {
                if k == 0 || t.clips > 0 || t.failed > 0 {
                    println!("| {group} | {reference} | {} {}", ALIGNERS[k].0, t.row(d));
                }
            }
        }
        for (reference, tally) in &mut all {
            if d == 1 && reference != "espeak" {
                continue;
            }
            for (k, t) in tally.iter_mut().enumerate() {
                if k == 0 || t.clips > 0 {
                    println!("| **all** | {reference} | {} {}", ALIGNERS[k].0, t.row(d));
                }
            }
        }
    }
    let mut rt: Vec<(f64, &str)> = align_s
        .iter()
        .map(|(_, s, c, base)| (s / c.max(1e-9), base.as_str()))
        .collect();
    rt.sort_by(|a, b| a.0.total_cmp(&b.0));
    let wall: f64 = align_s.iter().map(|(t, ..)| t).sum();
    let cpu: f64 = align_s.iter().map(|(_, _, c, _)| c).sum();
    println!(
        "\nSpeed, one thread: {:.1} s of audio aligned in {:.2} s of CPU = {:.0}× real time (per clip median {:.0}×, slowest {:.0}×); wall clock {:.2} s = {:.0}× on this shared machine; dictionary load {:.2} s. Frame rate {} /s.",
        audio_s,
        cpu,
        audio_s / cpu.max(1e-9),
        rt.get(rt.len() / 2).map_or(0.0, |r| r.0),
        rt.first().map_or(0.0, |r| r.0),
        wall,
        audio_s / wall.max(1e-9),
        load_s,
        config.frame_rate
    );
    let slowest: Vec<String> = rt
        .iter()
        .take(5)
        .map(|(x, base)| {
            format!(
                "{} {x:.0}×",
                Path::new(base)
                    .file_name()
                    .map_or(*base, |n| n.to_str().unwrap_or(base))
            )
        })
        .collect();
    println!("Slowest clips: {}.", slowest.join(", "));
    println!(
        "Words not in the dictionary (pronounced from stems or rules): {unknown_words} of {words_total}."
    );
    Ok(())
}
