//! Measures the audio-only mode against the phoneme-driven output, per voice, with the
//! built-in profiles and after calibration, and prints the table.
//!
//! ```sh
//! cargo run --release --example audio_only_eval                 # the table (committed clips only)
//! cargo run --release --example audio_only_eval -- --fit DIR... # refit src/audio_only/default_profiles.json
//! ```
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

use lipsync::audio_only::{
    AudioOnly, AudioOnlyConfig, CoarseClass, Label, LabelledRecording, Profiles, PROFILED,
};
use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat};
use lipsync::phoneme::UnknownPolicy;
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::viseme::Viseme;

const FLOOR: f32 = 0.15;

struct Clip {
    samples: Vec<f32>,
    rate: u32,
    reference: Vec<[f32; SOURCE_COUNT]>,
}

fn load(dir: &Path, name: &str) -> Clip {
    let audio = read_wav(dir.join(format!("{name}.wav"))).expect("wav");
    let track = parse_phoneme_file(
        dir.join(format!("{name}.tsv")),
        PhonemeFormat::Tsv,
        &ParseOptions::default(),
    )
    .expect("tsv");
    let samples = audio.to_mono();
    let options = BakeOptions {
        fps: 100.0,
        unknown: UnknownPolicy::Rest,
        ..BakeOptions::default()
    };
    let baked = bake(
        &samples,
        audio.sample_rate,
        &track,
        &Rig::preset("paper").expect("rig"),
        &options,
    )
    .expect("bake");
    Clip {
        samples,
        rate: audio.sample_rate,
        reference: baked.sources,
    }
}

/// Per-frame training/calibration labels: the dominant profiled viseme of the reference.
fn labels(clip: &Clip) -> Vec<Label> {
    clip.reference
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let (v, w) = PROFILED.iter().map(|&v| (v, s[v.index()])).fold(
                (Viseme::Rest, f32::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
            let t = i as f64 * 0.01;
            (w >= FLOOR).then_some(Label {
                viseme: v,
                start_s: t - 0.005,
                end_s: t + 0.005,
            })
        })
        .collect()
}

/// (speech agreement, speech frames, all agreement, all frames)
fn score(clip: &Clip, config: &AudioOnlyConfig) -> (usize, usize, usize, usize) {
    let mut est = Vec::new();
    let mut ao = AudioOnly::new(config.clone()).expect("config");
    ao.process(&clip.samples, |f| est.push(f.class));
    // Flush the lookahead with silence so every frame of the clip is estimated.
    let pad = vec![0.0f32; (ao.delay_s() * f64::from(clip.rate)) as usize + 1];
    ao.process(&pad, |f| est.push(f.class));
    let (mut sa, mut sn, mut aa, mut an) = (0, 0, 0, 0);
    let debug = std::env::var("AO_DEBUG").is_ok();
    for (i, (r, e)) in clip.reference.iter().zip(&est).enumerate() {
        let r = CoarseClass::of_sources(r, FLOOR);
        if debug {
            eprintln!("{i}\t{r}\t{e}");
        }
        let ok = r.mouth() == e.mouth();
        an += 1;
        aa += usize::from(ok);
        if r != CoarseClass::Rest {
            sn += 1;
            sa += usize::from(ok);
        }
    }
    (sa, sn, aa, an)
}

/// One take per mouth shape the clip has (AAA or AHH, IEE, UUU or OHH, MMM, SSS): the samples
/// of its labelled frames, looped to `seconds`.
fn takes_from(clip: &Clip, labels: &[Label], seconds: f64) -> Vec<(Viseme, Vec<f32>)> {
    let want = [
        [Viseme::Aaa, Viseme::Ahh],
        [Viseme::Iee, Viseme::Iee],
        [Viseme::Uuu, Viseme::Ohh],
        [Viseme::Mmm, Viseme::Mmm],
        [Viseme::Sss, Viseme::Sss],
    ];
    let rate = f64::from(clip.rate);
    let mut out = Vec::new();
    for choices in want {
        for v in choices {
            let cut: Vec<f32> = labels
                .iter()
                .filter(|l| l.viseme == v)
                .flat_map(|l| {
                    let a = ((l.start_s.max(0.0)) * rate) as usize;
                    let b = ((l.end_s * rate) as usize).min(clip.samples.len());
                    clip.samples[a.min(b)..b].iter().copied()
                })
                .collect();
            if cut.len() < (0.05 * rate) as usize {
                continue;
            }
            let n = (seconds * rate) as usize;
            out.push((v, cut.iter().copied().cycle().take(n).collect()));
            break;
        }
    }
    out
}

fn pct(a: usize, n: usize) -> f64 {
    100.0 * a as f64 / n.max(1) as f64
}

fn fit(dirs: &[String]) -> Profiles {
    let mut clips: Vec<Clip> = Vec::new();
    for dir in dirs {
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
    }
    let labs: Vec<Vec<Label>> = clips.iter().map(labels).collect();
    let recs: Vec<LabelledRecording<'_>> = clips
        .iter()
        .zip(&labs)
        .map(|(c, l)| LabelledRecording {
            samples: &c.samples,
            sample_rate: c.rate,
            labels: l,
        })
        .collect();
    let started = std::time::Instant::now();
    let p = Profiles::fit(&recs).expect("fit");
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/audio_only/default_profiles.json");
    std::fs::write(&out, p.to_json() + "\n").expect("write");
    eprintln!("fit took {:.0} s", started.elapsed().as_secs_f64());
    println!("fitted {} clips -> {}", clips.len(), out.display());
    p
}

fn env_or<T: std::str::FromStr>(k: &str, d: T) -> T {
    std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fitted = (args.len() >= 3 && args[1] == "--fit").then(|| fit(&args[2..]));
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
    // Spelled out (the defaults, with overrides for tuning) so that a fit never parses the
    // built-in profiles it replaces.
    let base = AudioOnlyConfig {
        sample_rate: 16_000,
        lookahead_frames: env_or("AO_LOOKAHEAD", 0),
        temperature: env_or("AO_TEMP", 1.0),
        prior_weight: env_or("AO_PRIOR", 0.0),
        profiles: fitted.unwrap_or_default(),
    };
    let voices: [(&str, &[&str], &str); 4] = [
        (
            "en-us (male)",
            &["male_normal", "male_fast", "kids_door", "sweep_3"],
            "male_slow",
        ),
        (
            "en-us+f3 (female)",
            &["female_normal", "female_fast", "quickstart"],
            "female_slow",
        ),
        ("en-us+m3 (male)", &["ao_m3_test"], "ao_m3_cal"),
        ("en-us+f5 (female)", &["ao_f5_test"], "ao_f5_cal"),
    ];
    println!(
        "delay {:.1} ms (window/2 12.5 ms + context 40 ms + smoothing 30 ms + {} extra frames)",
        AudioOnly::new(base.clone()).expect("config").delay_s() * 1000.0,
        base.lookahead_frames
    );
    println!("| voice | test clips | calibration clip | frames (speech/all) | default speech | default all | calibrated speech | calibrated all |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut tot = [0usize; 8];
    let mut calibration_s: Vec<(f64, f64)> = Vec::new();
    for (voice, tests, cal) in voices {
        let cal_clip = load(&dir, cal);
        let cal_labels = labels(&cal_clip);
        let started = std::time::Instant::now();
        let calibrated = base
            .profiles
            .calibrate(&[LabelledRecording {
                samples: &cal_clip.samples,
                sample_rate: cal_clip.rate,
                labels: &cal_labels,
            }])
            .expect("calibrate");
        calibration_s.push((
            started.elapsed().as_secs_f64(),
            cal_clip.samples.len() as f64 / f64::from(cal_clip.rate),
        ));
        let cal_config = AudioOnlyConfig {
            profiles: calibrated,
            ..base.clone()
        };
        let mut d = (0, 0, 0, 0);
        let mut c = (0, 0, 0, 0);
        for t in tests {
            let clip = load(&dir, t);
            let a = score(&clip, &base);
            let b = score(&clip, &cal_config);
            d = (d.0 + a.0, d.1 + a.1, d.2 + a.2, d.3 + a.3);
            c = (c.0 + b.0, c.1 + b.1, c.2 + b.2, c.3 + b.3);
        }
        for (i, v) in [d.0, d.1, d.2, d.3, c.0, c.1, c.2, c.3].iter().enumerate() {
            tot[i] += v;
        }
        println!(
            "| {voice} | {} | {cal} | {}/{} | {:.1} % | {:.1} % | {:.1} % | {:.1} % |",
            tests.join(", "),
            d.1,
            d.3,
            pct(d.0, d.1),
            pct(d.2, d.3),
            pct(c.0, c.1),
            pct(c.2, c.3)
        );
    }
    println!(
        "| **all** | | | {}/{} | {:.1} % | {:.1} % | {:.1} % | {:.1} % |",
        tot[1],
        tot[3],
        pct(tot[0], tot[1]),
        pct(tot[2], tot[3]),
        pct(tot[4], tot[5]),
        pct(tot[6], tot[7])
    );
    // Calibration the way a game does it: one take per mouth shape ("say aaa … mmm … sss"),
    // cut from the calibration clip and looped to 1.5 s each; and a saved calibration refined
    // again from the same clip (twice).
    println!();
    println!("| voice | calibrated from takes (visemes) | calibrated twice | calibrated three times |");
    println!("|---|---|---|---|");
    let mut takes_tot = [0usize; 6];
    for (voice, tests, cal) in voices {
        let cal_clip = load(&dir, cal);
        let cal_labels = labels(&cal_clip);
        let rec = [LabelledRecording {
            samples: &cal_clip.samples,
            sample_rate: cal_clip.rate,
            labels: &cal_labels,
        }];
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
        let mut row = [0usize; 6];
        for t in tests {
            let clip = load(&dir, t);
            for (k, p) in [&from_takes, &twice, &thrice].into_iter().enumerate() {
                let config = AudioOnlyConfig {
                    profiles: p.clone(),
                    ..base.clone()
                };
                let (a, n, _, _) = score(&clip, &config);
                row[2 * k] += a;
                row[2 * k + 1] += n;
            }
        }
        for (t, r) in takes_tot.iter_mut().zip(&row) {
            *t += r;
        }
        println!(
            "| {voice} | {:.1} % ({}) | {:.1} % | {:.1} % |",
            pct(row[0], row[1]),
            names.join(" "),
            pct(row[2], row[3]),
            pct(row[4], row[5])
        );
    }
    println!(
        "| **all** | {:.1} % | {:.1} % | {:.1} % |",
        pct(takes_tot[0], takes_tot[1]),
        pct(takes_tot[2], takes_tot[3]),
        pct(takes_tot[4], takes_tot[5])
    );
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
