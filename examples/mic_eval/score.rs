//! The metric of `mic-metric.md` for `mic_eval`: each clip's reference (the phoneme-driven
//! bake of its labels), the coarse class of a frame, and the tallies per speaker and set.

use std::collections::BTreeMap;
use std::path::Path;

use lipsync::formats::Label;
use lipsync::rig::{Source, SOURCE_COUNT};
use lipsync::viseme::Viseme;

/// A frame whose strongest mouth weight is under this is at rest.
const FLOOR: f32 = 0.15;

/// The metric's class: 0 closed (and rest), 1 open, 2 rounded, 3 spread, 4 fricative; and
/// whether it is rest (strongest weight below the floor).
pub fn class_of(s: &[f32; SOURCE_COUNT]) -> (usize, bool) {
    let (class, weight) = strongest(s);
    if weight.is_nan() || weight < FLOOR {
        (0, true)
    } else {
        (class, false)
    }
}

/// The class of the strongest channel among the metric's, and its weight.
pub fn strongest(s: &[f32; SOURCE_COUNT]) -> (usize, f32) {
    use Viseme::*;
    let groups: [(usize, &[Viseme]); 5] = [
        (0, &[Mmm]),
        (1, &[Aaa, Ahh, Ehh]),
        (2, &[Ohh, Uuu]),
        (3, &[Iee]),
        (4, &[Fff, Th, Sss, Ssh]),
    ];
    let mut best = (0usize, f32::NEG_INFINITY);
    for (c, vs) in groups {
        for v in vs {
            let w = s[v.index()];
            if w > best.1 {
                best = (c, w);
            }
        }
    }
    best
}

pub struct Clip {
    pub set: String,
    pub speaker: String,
    pub name: String,
    pub samples: Vec<f32>,
    pub rate: u32,
    /// Per 10 ms frame: the reference sources, and whether the phoneme track is speech there.
    pub reference: Vec<[f32; SOURCE_COUNT]>,
    pub speech: Vec<bool>,
    /// Midpoints of p/b/m.
    pub bilabials: Vec<f64>,
}

fn is_pause(symbol: &str) -> bool {
    let s = symbol.trim().to_ascii_lowercase();
    s.is_empty()
        || s.starts_with('+')
        || s.starts_with('_')
        || ["sil", "sp", "spn", "pau"].contains(&s.as_str())
}

pub fn load(dir: &Path, set: &str, speaker: &str, name: &str) -> Clip {
    // The reference: the phoneme-driven bake at 100 fps on the paper rig, as the espeak-ng
    // scoring does.
    let (reference, track) = lipsync_testkit::clips::load_with_track(dir, name);
    let n = reference.reference.len();
    let mut speech = vec![false; n];
    let mut bilabials = Vec::new();
    for item in &track.items {
        let Label::Phoneme { symbol, .. } = &item.label else {
            continue;
        };
        if is_pause(symbol) {
            continue;
        }
        let a = (item.start_s / 0.01).ceil().max(0.0) as usize;
        let b = ((item.end_s / 0.01).ceil() as usize).min(n);
        for s in speech.iter_mut().take(b).skip(a) {
            *s = true;
        }
        let base = symbol
            .trim()
            .trim_end_matches(|c: char| c.is_ascii_digit())
            .to_ascii_lowercase();
        if ["p", "b", "m"].contains(&base.as_str()) {
            bilabials.push(0.5 * (item.start_s + item.end_s));
        }
    }
    Clip {
        set: set.into(),
        speaker: speaker.into(),
        name: name.into(),
        samples: reference.samples,
        rate: reference.rate,
        reference: reference.reference,
        speech,
        bilabials,
    }
}

/// The figures of the metric, summable.
#[derive(Clone, Default)]
pub struct Tally {
    pub confusion: [[usize; 5]; 5],
    pub closures: (usize, usize),
    pub pause_rest: (usize, usize),
    /// Pause frames where the reference itself is at rest (the phoneme-driven model eases
    /// out of a phone and anticipates the next, so a short pause need not rest).
    pub pause_reference_rest: usize,
    pub pause_jaw: Vec<f32>,
    pub audio_s: f64,
}

impl Tally {
    pub fn add(&mut self, o: &Tally) {
        for (a, b) in self.confusion.iter_mut().zip(&o.confusion) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self.closures.0 += o.closures.0;
        self.closures.1 += o.closures.1;
        self.pause_rest.0 += o.pause_rest.0;
        self.pause_rest.1 += o.pause_rest.1;
        self.pause_reference_rest += o.pause_reference_rest;
        self.pause_jaw.extend_from_slice(&o.pause_jaw);
        self.audio_s += o.audio_s;
    }

    pub fn frames(&self) -> usize {
        self.confusion.iter().flatten().sum()
    }

    /// (agreement, chance, κ).
    pub fn agreement(&self) -> (f64, f64, f64) {
        let n = self.frames().max(1) as f64;
        let agree: usize = (0..5).map(|i| self.confusion[i][i]).sum();
        let p = agree as f64 / n;
        let rows: Vec<f64> = (0..5)
            .map(|i| self.confusion[i].iter().sum::<usize>() as f64 / n)
            .collect();
        let cols: Vec<f64> = (0..5)
            .map(|j| (0..5).map(|i| self.confusion[i][j]).sum::<usize>() as f64 / n)
            .collect();
        let pe: f64 = rows.iter().zip(&cols).map(|(r, c)| r * c).sum();
        let chance = rows.iter().copied().fold(0.0, f64::max);
        (p, chance, if pe < 1.0 { (p - pe) / (1.0 - pe) } else { 0.0 })
    }

    pub fn median_jaw(&self) -> f64 {
        let mut v = self.pause_jaw.clone();
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(f32::total_cmp);
        f64::from(v[v.len() / 2])
    }
}

pub fn score(clip: &Clip, est: &[[f32; SOURCE_COUNT]]) -> Tally {
    let mut t = Tally {
        audio_s: clip.samples.len() as f64 / f64::from(clip.rate),
        ..Tally::default()
    };
    let jaw = Source::Jaw.index();
    for (i, (r, e)) in clip.reference.iter().zip(est).enumerate() {
        let (ec, erest) = class_of(e);
        if clip.speech[i] {
            let (rc, _) = class_of(r);
            t.confusion[rc][ec] += 1;
        } else {
            t.pause_rest.1 += 1;
            t.pause_rest.0 += usize::from(erest);
            t.pause_reference_rest += usize::from(class_of(r).1);
            t.pause_jaw.push(e[jaw]);
        }
    }
    for m in &clip.bilabials {
        let k = (m / 0.01).round() as usize;
        if let Some(e) = est.get(k) {
            t.closures.1 += 1;
            t.closures.0 += usize::from(class_of(e).0 == 0);
        }
    }
    t
}

pub fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

pub fn print_table(title: &str, rows: &BTreeMap<(String, String), Tally>) {
    println!("\n{title}\n");
    println!("| set | speaker | speech frames | agreement | chance | κ | p/b/m closed | pause frames at rest | median jaw in pauses |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut sets: BTreeMap<String, Tally> = BTreeMap::new();
    let line = |set: &str, spk: &str, t: &Tally| {
        let (a, c, k) = t.agreement();
        println!(
            "| {set} | {spk} | {} | {} | {} | {k:.2} | {} ({}/{}) | {} ({}/{}) | {:.3} |",
            t.frames(),
            pct(a),
            pct(c),
            pct(t.closures.0 as f64 / t.closures.1.max(1) as f64),
            t.closures.0,
            t.closures.1,
            pct(t.pause_rest.0 as f64 / t.pause_rest.1.max(1) as f64),
            t.pause_rest.0,
            t.pause_rest.1,
            t.median_jaw()
        );
    };
    for ((set, spk), t) in rows {
        line(set, spk, t);
        sets.entry(set.clone()).or_default().add(t);
    }
    for (set, t) in &sets {
        line(&format!("**{set}**"), "**all**", t);
    }
    // Every set run, pooled (frame-weighted): the figure a choice on dev ∪ dev2 is made on.
    if sets.len() > 1 {
        let mut pooled = Tally::default();
        sets.values().for_each(|t| pooled.add(t));
        let names: Vec<&str> = sets.keys().map(String::as_str).collect();
        line(&format!("**{}**", names.join(" ∪ ")), "**pooled**", &pooled);
    }
    // The same share for the reference: what the phoneme-driven model of the labels shows.
    let reference: Vec<String> = sets
        .iter()
        .map(|(set, t)| {
            let (r, n) = (t.pause_reference_rest, t.pause_rest.1);
            format!("{set} {} ({r}/{n})", pct(r as f64 / n.max(1) as f64))
        })
        .collect();
    println!(
        "\npause frames at which the reference itself is at rest: {}",
        reference.join(", ")
    );
    // MIC_EVAL_CONFUSION=1: each set's frames, reference class × shown class (rest is closed).
    if std::env::var("MIC_EVAL_CONFUSION").is_ok() {
        for (set, t) in &sets {
            print_confusion(set, t);
        }
    }
}

/// A set's confusion matrix: speech frames by the reference's class (rows) and the class shown
/// (columns), with each row's recall and each column's precision.
fn print_confusion(set: &str, t: &Tally) {
    const NAMES: [&str; 5] = ["closed", "open", "rounded", "spread", "fricative"];
    println!("\n{set}: reference class × shown class (speech frames; rest counts as closed)\n");
    println!("| reference \\ shown | {} | recall |", NAMES.join(" | "));
    println!("|---|---|---|---|---|---|---|");
    for (name, row) in NAMES.iter().zip(&t.confusion) {
        let n: usize = row.iter().sum();
        let hit = row[NAMES.iter().position(|x| x == name).unwrap_or(0)];
        let cells: Vec<String> = row.iter().map(usize::to_string).collect();
        println!(
            "| {name} | {} | {} of {n} |",
            cells.join(" | "),
            pct(hit as f64 / n.max(1) as f64)
        );
    }
    let precision: Vec<String> = (0..5)
        .map(|j| {
            let shown: usize = t.confusion.iter().map(|r| r[j]).sum();
            pct(t.confusion[j][j] as f64 / shown.max(1) as f64)
        })
        .collect();
    println!("| precision | {} | |", precision.join(" | "));
}
