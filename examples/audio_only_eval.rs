//! Measures the audio-only mode against the phoneme-driven output, per voice, with the
//! built-in profiles and after calibration, and prints the table.
//!
//! ```sh
//! cargo run --release --example audio_only_eval                 # the table (committed clips only)
//! cargo run --release --example audio_only_eval -- --fit DIR... # refit src/audio_only/default_profiles.json
//! AO_FIT_OUT=FILE cargo run --release --example audio_only_eval -- --fit DIR... # write FILE instead
//! ```
//!
//! A `DIR@K` argument counts DIR's clips K times in the fit (weighted; the copies of a clip
//! share its hold-out group, so none is trained on while another is held out for early
//! stopping).
//!
//! Each `DIR` holds training clips from `scripts/make_audio_only_clips.sh --train DIR`,
//! `--train-extra DIR`, `--train-more DIR` (voices and texts disjoint from every test clip) or
//! `--train-warp DIR …` (speed-perturbed copies of those); the built-in profiles use all four,
//! in that order (the fit takes about 6 minutes on 2 cores). The table after a fit uses the
//! freshly fitted profiles; after it come the calibration times and the estimator's cost per
//! frame. The reference per 10 ms frame is the coarse class of `bake(...)`'s sources
//! ([`CoarseClass::of_sources`], floor 0.15). Two figures per row:
//! **speech** = frames where the reference is not rest, five classes (an estimated rest
//! counts as closed); **all** = every frame, rest merged into closed.

use std::path::{Path, PathBuf};

use lipsync::audio_only::{AudioOnly, AudioOnlyConfig, Label, LabelledRecording, Profiles};
use lipsync::viseme::Viseme;

use lipsync_testkit::clips::{labels, load, score, speech_dir, take, Clip, Score, VOICES};

/// The calibration takes a game would record: AAA (or AHH), IEE, UUU (or OHH), MMM, SSS.
fn takes_from(clip: &Clip, labels: &[Label], seconds: f64) -> Vec<(Viseme, Vec<f32>)> {
    let shapes: [&[Viseme]; 5] = [
        &[Viseme::Aaa, Viseme::Ahh],
        &[Viseme::Iee],
        &[Viseme::Uuu, Viseme::Ohh],
        &[Viseme::Mmm],
        &[Viseme::Sss],
    ];
    shapes
        .iter()
        .filter_map(|c| take(clip, labels, c, seconds))
        .collect()
}

fn pct(a: usize, n: usize) -> f64 {
    100.0 * a as f64 / n.max(1) as f64
}

fn fit(dirs: &[String]) -> Profiles {
    let mut clips: Vec<Clip> = Vec::new();
    let mut repeats: Vec<usize> = Vec::new();
    for arg in dirs {
        // DIR@K: DIR's clips count K times (the copies share a hold-out group).
        let (dir, k) = arg
            .rsplit_once('@')
            .and_then(|(d, k)| Some((d, k.parse::<usize>().ok().filter(|&k| k > 0)?)))
            .unwrap_or((arg.as_str(), 1));
        let dir = Path::new(dir);
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("dir")
            .filter_map(|e| {
                let n = e.ok()?.file_name().into_string().ok()?;
                n.strip_suffix(".wav").map(str::to_string)
            })
            .collect();
        names.sort();
        clips.extend(names.iter().map(|n| load(dir, n)));
        repeats.extend(std::iter::repeat_n(k, names.len()));
    }
    let labs: Vec<Vec<Label>> = clips.iter().map(labels).collect();
    let mut recs: Vec<LabelledRecording<'_>> = Vec::new();
    let mut groups: Vec<u32> = Vec::new();
    for (g, ((c, l), k)) in clips.iter().zip(&labs).zip(&repeats).enumerate() {
        for _ in 0..*k {
            recs.push(c.recording(l));
            groups.push(g as u32);
        }
    }
    let started = std::time::Instant::now();
    let p = lipsync_tools::train::fit_grouped(&recs, &groups).expect("fit");
    let out = std::env::var_os("AO_FIT_OUT").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/audio_only/default_profiles.json"),
        PathBuf::from,
    );
    std::fs::write(&out, p.to_json() + "\n").expect("write");
    eprintln!("fit took {:.0} s", started.elapsed().as_secs_f64());
    println!(
        "fitted {} clips ({} with repeats) -> {}",
        clips.len(),
        recs.len(),
        out.display()
    );
    p
}

fn env_or<T: std::str::FromStr>(k: &str, d: T) -> T {
    std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fitted = (args.len() >= 3 && args[1] == "--fit").then(|| fit(&args[2..]));
    let dir = speech_dir();
    // Spelled out (the defaults, with overrides for tuning) so that a fit never parses the
    // built-in profiles it replaces.
    let base = {
        let mut c = AudioOnlyConfig::default();
        c.sample_rate = 16_000;
        c.lookahead_frames = env_or("AO_LOOKAHEAD", 0);
        c.temperature = env_or("AO_TEMP", 1.0);
        c.prior_weight = env_or("AO_PRIOR", 0.0);
        c.profiles = fitted.unwrap_or_default();
        c
    };
    println!(
        "delay {:.1} ms (window/2 12.5 ms + context 40 ms + smoothing 30 ms + {} extra frames)",
        AudioOnly::new(base.clone()).expect("config").delay_s() * 1000.0,
        base.lookahead_frames
    );
    println!("| voice | test clips | calibration clip | frames (speech/all) | default speech | default all | calibrated speech | calibrated all |");
    println!("|---|---|---|---|---|---|---|---|");
    let (mut tot_default, mut tot_calibrated) = (Score::default(), Score::default());
    let mut calibration_s: Vec<(f64, f64)> = Vec::new();
    let row = |label: &str, d: &Score, c: &Score| {
        println!(
            "| {label} | {}/{} | {:.1} % | {:.1} % | {:.1} % | {:.1} % |",
            d.speech,
            d.all,
            pct(d.speech_agree, d.speech),
            pct(d.all_agree, d.all),
            pct(c.speech_agree, c.speech),
            pct(c.all_agree, c.all)
        );
    };
    for (voice, tests, cal) in VOICES {
        let cal_clip = load(&dir, cal);
        let cal_labels = labels(&cal_clip);
        let started = std::time::Instant::now();
        let calibrated = base
            .profiles
            .calibrate(&[cal_clip.recording(&cal_labels)])
            .expect("calibrate");
        calibration_s.push((
            started.elapsed().as_secs_f64(),
            cal_clip.samples.len() as f64 / f64::from(cal_clip.rate),
        ));
        let cal_config = {
            let mut c = base.clone();
            c.profiles = calibrated;
            c
        };
        let (mut d, mut c) = (Score::default(), Score::default());
        for t in tests {
            let clip = load(&dir, t);
            d += score(&clip, &base);
            c += score(&clip, &cal_config);
        }
        tot_default += d;
        tot_calibrated += c;
        row(&format!("{voice} | {} | {cal}", tests.join(", ")), &d, &c);
    }
    row("**all** | |", &tot_default, &tot_calibrated);
    // Calibration the way a game does it: one take per mouth shape ("say aaa … mmm … sss"),
    // cut from the calibration clip and looped to 1.5 s each; and a saved calibration refined
    // again from the same clip (twice).
    println!();
    println!("| voice | calibrated from takes (visemes) | calibrated twice | calibrated three times |");
    println!("|---|---|---|---|");
    let mut takes_tot = [Score::default(); 3];
    for (voice, tests, cal) in VOICES {
        let cal_clip = load(&dir, cal);
        let cal_labels = labels(&cal_clip);
        let rec = [cal_clip.recording(&cal_labels)];
        let takes = takes_from(&cal_clip, &cal_labels, env_or("AO_TAKE_S", 1.5));
        let names: Vec<&str> = takes.iter().map(|(v, _)| v.name()).collect();
        let borrowed: Vec<(Viseme, &[f32])> = takes.iter().map(|(v, t)| (*v, t.as_slice())).collect();
        let from_takes = base
            .profiles
            .calibrate_takes(&borrowed, cal_clip.rate)
            .expect("takes");
        let twice = base
            .profiles
            .calibrate(&rec)
            .and_then(|p| p.calibrate(&rec))
            .expect("twice");
        let thrice = twice.calibrate(&rec).expect("three times");
        let mut row = [Score::default(); 3];
        for t in tests {
            let clip = load(&dir, t);
            for (r, p) in row.iter_mut().zip([&from_takes, &twice, &thrice]) {
                let config = {
                    let mut c = base.clone();
                    c.profiles = p.clone();
                    c
                };
                *r += score(&clip, &config);
            }
        }
        for (t, r) in takes_tot.iter_mut().zip(row) {
            *t += r;
        }
        let [a, b, c] = row.map(|r| pct(r.speech_agree, r.speech));
        println!(
            "| {voice} | {a:.1} % ({}) | {b:.1} % | {c:.1} % |",
            names.join(" ")
        );
    }
    let [a, b, c] = takes_tot.map(|r| pct(r.speech_agree, r.speech));
    println!("| **all** | {a:.1} % | {b:.1} % | {c:.1} % |");
    for (took, audio) in &calibration_s {
        println!("calibration: {took:.2} s for a {audio:.1} s clip");
    }
    // Cost on this machine: the whole estimator (front end, networks, smoothing) per frame.
    let clip = load(&dir, "quickstart");
    let mut times: Vec<f64> = (0..7)
        .map(|_| {
            let mut ao = AudioOnly::new(base.clone()).expect("config");
            let mut frames = 0usize;
            let started = std::time::Instant::now();
            ao.process(&clip.samples, |_| frames += 1);
            started.elapsed().as_secs_f64() / frames.max(1) as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "cost: {:.1} µs per 10 ms frame (median of 7 runs), {:.0}× faster than real time",
        times[3] * 1e6,
        0.010 / times[3]
    );
}
