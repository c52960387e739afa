//! Voicing and pitch of the analyzer against Praat, on speech-like voices with exact truth and
//! on real speech.
//!
//! Run (needs python3 with praat-parselmouth and numpy, `pip install praat-parselmouth numpy`;
//! the development speech comes from `scripts/fetch_dev_speech.sh`):
//!
//! ```text
//! scripts/fetch_dev_speech.sh
//! cargo run --release --example voicing_eval -- [--out DIR] [--rate HZ] [--seconds S] [--dev DIR]
//!     [--seed N] [--no-praat] [--reuse-praat] [--dump]
//! ```
//!
//! It renders the speech-like voices of `lipsync_testkit::speechlike` (one clip per condition,
//! and sentence-like speech per kind of voice, `--seconds` each, default 20) at `--rate` (default
//! 16 000 Hz; `--seed`, default 1, picks the voices' random draws), writes them as float WAVs
//! to `--out` (default `target/voicing_eval`), analyses them with `lipsync::analysis::analyze_all`
//! (default configuration) and with Praat through `scripts/praat_voicing.py`
//! (`to_pitch_ac(0.01, 55, 600)`), and prints per voice the raw pitch accuracy, gross error rate
//! and false-voiced rate of both. Then, on every WAV in `--dev` (default `.cache/dev_speech/wav`,
//! when it exists; a `--dev` that is not a directory is an error), the voicing agreement of
//! lipsync with Praat on lipsync's frame grid, and the time each took on all the audio (Praat's
//! measured by the script around `to_pitch_ac` alone, lipsync's here around `analyze_all` alone).
//! `--no-praat` skips Praat; `--reuse-praat` reads Praat's tracks from an earlier run's `--out`
//! instead of running it again. `--dump` also writes `NAME.frames.csv` per voice: time, true F0
//! (NaN for real speech), lipsync's F0, confidence and intensity, Praat's F0.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use lipsync::analysis::{analyze_all, AnalyzerConfig, Frame};
use lipsync_testkit::speechlike::{conditions, score, speakers, Score, Voice};

struct Args {
    out: PathBuf,
    rate: u32,
    seed: u64,
    seconds: f64,
    dev: Option<PathBuf>,
    praat: bool,
    dump: bool,
    reuse: bool,
}

fn parse_args() -> Result<Args, Box<dyn Error>> {
    let mut args = Args {
        out: PathBuf::from("target/voicing_eval"),
        rate: 16_000,
        seed: 1,
        seconds: 20.0,
        dev: None,
        praat: true,
        dump: false,
        reuse: false,
    };
    let default_dev = PathBuf::from(".cache/dev_speech/wav");
    if default_dev.is_dir() {
        args.dev = Some(default_dev);
    }
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--out" => args.out = PathBuf::from(value()?),
            "--rate" => args.rate = value()?.parse()?,
            "--seed" => args.seed = value()?.parse()?,
            "--seconds" => args.seconds = value()?.parse()?,
            "--dev" => {
                let dir = PathBuf::from(value()?);
                if !dir.is_dir() {
                    return Err(format!(
                        "--dev {}: no such directory (fetch the development speech with \
                         scripts/fetch_dev_speech.sh, or leave out --dev)",
                        dir.display()
                    )
                    .into());
                }
                args.dev = Some(dir);
            }
            "--no-praat" => args.praat = false,
            "--dump" => args.dump = true,
            "--reuse-praat" => args.reuse = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    Ok(args)
}

/// A track: `(time_s, f0_hz or 0)` per frame.
type Track = Vec<(f64, f32)>;

fn write_wav(path: &Path, samples: &[f32], rate: u32) -> Result<(), Box<dyn Error>> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::create(path, spec)?;
    for &x in samples {
        w.write_sample(x)?;
    }
    w.finalize()?;
    Ok(())
}

fn read_wav(path: &Path) -> Result<(Vec<f32>, u32), Box<dyn Error>> {
    let mut r = hound::WavReader::open(path)?;
    let spec = r.spec();
    let ch = usize::from(spec.channels.max(1));
    let raw: Vec<f32> = match spec.sample_format {
        hound::SampleFormat::Float => r.samples::<f32>().collect::<Result<_, _>>()?,
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1i64 << (spec.bits_per_sample - 1)) as f32;
            r.samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect::<Result<_, _>>()?
        }
    };
    let mono = raw
        .chunks(ch)
        .map(|c| c.iter().sum::<f32>() / ch as f32)
        .collect();
    Ok((mono, spec.sample_rate))
}

/// lipsync's frames and the seconds `analyze_all` took.
fn lipsync_frames(samples: &[f32], rate: u32) -> Result<(Vec<Frame>, f64), Box<dyn Error>> {
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = rate;
        c
    };
    let t = Instant::now();
    let frames = analyze_all(samples, config)?;
    Ok((frames, t.elapsed().as_secs_f64()))
}

fn track_of(frames: &[Frame]) -> Track {
    frames.iter().map(|f| (f.time_s, f.f0_hz)).collect()
}

/// Per-frame CSV for inspection.
fn dump(
    path: &Path,
    v: Option<&Voice>,
    frames: &[Frame],
    praat: Option<&Track>,
) -> Result<(), Box<dyn Error>> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "time_s,true_f0,scored,f0,confidence,rms_db,praat_f0")?;
    for (i, f) in frames.iter().enumerate() {
        let p = praat.and_then(|p| p.get(i)).map_or(f32::NAN, |p| p.1);
        writeln!(
            w,
            "{:.3},{:.2},{},{:.2},{:.3},{:.1},{:.2}",
            f.time_s,
            v.map_or(f32::NAN, |v| v.f0_at(f.time_s)),
            u8::from(v.is_some_and(|v| v.scored(f.time_s))),
            f.f0_hz,
            f.confidence,
            f.rms_db,
            p
        )?;
    }
    Ok(())
}

/// Praat's frames as written by `scripts/praat_voicing.py`.
fn read_praat(wav: &Path) -> Result<Track, Box<dyn Error>> {
    let path = PathBuf::from(format!("{}.praat.csv", wav.display()));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let mut it = line.split(',');
        let (Some(t), Some(f)) = (it.next(), it.next()) else {
            continue;
        };
        out.push((t.parse()?, f.parse()?));
    }
    Ok(out)
}

/// Praat's track at `t`: voicing of the nearest frame, F0 interpolated between voiced
/// neighbours; `None` outside Praat's frames. Unvoiced frames are 0 (and NaN never occurs).
fn praat_at(praat: &[(f64, f32)], t: f64) -> Option<f32> {
    let (first, _) = *praat.first()?;
    let dt = praat.get(1).map_or(0.01, |p| p.0 - first);
    let pos = (t - first) / dt;
    if pos < -0.5 || pos > praat.len() as f64 - 0.5 {
        return None;
    }
    let near = pos.round().clamp(0.0, (praat.len() - 1) as f64) as usize;
    let lo = pos.floor().clamp(0.0, (praat.len() - 1) as f64) as usize;
    let hi = (lo + 1).min(praat.len() - 1);
    let frac = (pos - lo as f64).clamp(0.0, 1.0) as f32;
    let (fl, fh, fn_) = (praat[lo].1, praat[hi].1, praat[near].1);
    Some(if fn_ <= 0.0 {
        0.0
    } else if fl > 0.0 && fh > 0.0 {
        fl * (1.0 - frac) + fh * frac
    } else {
        fn_
    })
}

/// Praat resampled onto the frame times of `grid` (outside its frames: unvoiced).
fn praat_on(grid: &Track, praat: &[(f64, f32)]) -> Track {
    grid.iter()
        .map(|&(t, _)| (t, praat_at(praat, t).unwrap_or(0.0)))
        .collect()
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn row(name: &str, secs: f64, ours: &Score, praat: Option<&Score>) {
    let p = praat.map_or_else(
        || "– | – | –".to_string(),
        |p| {
            format!(
                "{:.3} | {} | {}",
                p.raw_pitch_accuracy,
                pct(p.gross_errors),
                pct(p.false_voiced)
            )
        },
    );
    println!(
        "| {name} | {secs:.1} s | {:.3} | {} | {} | {p} |",
        ours.raw_pitch_accuracy,
        pct(ours.gross_errors),
        pct(ours.false_voiced),
    );
}

/// Voicing agreement of two tracks on `ours`' frames where Praat has a frame, and the share
/// within 50 cents where both are voiced: (frames, agree, ours-only, praat-only, within 50 c).
fn agreement(ours: &Track, praat: &[(f64, f32)]) -> (usize, usize, usize, usize, usize, usize) {
    let (mut n, mut agree, mut ours_only, mut praat_only, mut both, mut close) = (0, 0, 0, 0, 0, 0);
    for &(t, f) in ours {
        let Some(p) = praat_at(praat, t) else {
            continue;
        };
        n += 1;
        match (f > 0.0, p > 0.0) {
            (true, true) => {
                agree += 1;
                both += 1;
                if (1200.0 * (f / p).log2()).abs() <= 50.0 {
                    close += 1;
                }
            }
            (false, false) => agree += 1,
            (true, false) => ours_only += 1,
            (false, true) => praat_only += 1,
        }
    }
    (n, agree, ours_only, praat_only, both, close)
}

fn run_praat(wavs: &[PathBuf]) -> Result<f64, Box<dyn Error>> {
    let out = Command::new("python3")
        .arg("scripts/praat_voicing.py")
        .args(wavs)
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "scripts/praat_voicing.py failed: {}",
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(text.trim())?;
    Ok(v["praat_s"].as_f64().unwrap_or(f64::NAN))
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = parse_args()?;
    std::fs::create_dir_all(&args.out)?;
    let mut voices: Vec<Voice> = conditions(args.rate, args.seed);
    voices.extend(speakers(args.rate, args.seed, args.seconds));

    let mut wavs = Vec::new();
    for v in &voices {
        let path = args.out.join(format!("{}.wav", v.name));
        write_wav(&path, &v.samples, v.sample_rate)?;
        wavs.push(path);
    }
    let mut dev = Vec::new();
    if let Some(dir) = &args.dev {
        let mut names: Vec<PathBuf> = std::fs::read_dir(dir)?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "wav"))
            .collect();
        names.sort();
        for p in names {
            // A copy in --out, so Praat's tracks land beside it and the cache stays clean.
            let (samples, rate) = read_wav(&p)?;
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let copy = args.out.join(format!("dev_{name}"));
            write_wav(&copy, &samples, rate)?;
            dev.push((name, copy, samples, rate));
        }
    }

    let mut all: Vec<PathBuf> = wavs.clone();
    all.extend(dev.iter().map(|d| d.1.clone()));
    let praat_s = if args.praat && !args.reuse {
        Some(run_praat(&all)?)
    } else {
        None
    };

    let mut lipsync_s = 0.0;
    let mut audio_s = 0.0;
    let (mut worst_margin, mut worst_fv, mut worst_gross, mut mean_rpa) =
        (f64::INFINITY, 0.0f64, 0.0f64, 0.0);
    let mut dev_agreement = f64::NAN;
    println!(
        "## Speech-like voices with exact truth ({} Hz, seed {})\n",
        args.rate, args.seed
    );
    println!("| voice | length | lipsync raw pitch accuracy | gross | false voiced | Praat raw pitch accuracy | gross | false voiced |");
    println!("|---|---|---|---|---|---|---|---|");
    for (v, wav) in voices.iter().zip(&wavs) {
        let (frames, secs) = lipsync_frames(&v.samples, v.sample_rate)?;
        let track = track_of(&frames);
        lipsync_s += secs;
        audio_s += v.duration_s();
        let ours = score(v, &track);
        let praat_track = if args.praat {
            Some(praat_on(&track, &read_praat(wav)?))
        } else {
            None
        };
        if args.dump {
            dump(
                &args.out.join(format!("{}.frames.csv", v.name)),
                Some(v),
                &frames,
                praat_track.as_ref(),
            )?;
        }
        let praat = praat_track.map(|p| score(v, &p));
        row(v.name, v.duration_s(), &ours, praat.as_ref());
        if let Some(p) = &praat {
            worst_margin = worst_margin.min(ours.raw_pitch_accuracy - p.raw_pitch_accuracy);
        }
        worst_fv = worst_fv.max(ours.false_voiced);
        worst_gross = worst_gross.max(ours.gross_errors);
        mean_rpa += ours.raw_pitch_accuracy / voices.len() as f64;
    }

    if !dev.is_empty() && args.praat {
        println!("\n## Real speech: voicing agreement with Praat\n");
        println!("| file | length | agreement | lipsync only voiced | Praat only voiced | within 50 c (both voiced) |");
        println!("|---|---|---|---|---|---|");
        let mut total = (0, 0, 0, 0, 0, 0);
        let mut dev_s = 0.0;
        for (name, copy, samples, rate) in &dev {
            let (frames, secs) = lipsync_frames(samples, *rate)?;
            let track = track_of(&frames);
            lipsync_s += secs;
            let len = samples.len() as f64 / f64::from(*rate);
            audio_s += len;
            dev_s += len;
            let praat = read_praat(copy)?;
            if args.dump {
                let on_grid = praat_on(&track, &praat);
                dump(&copy.with_extension("frames.csv"), None, &frames, Some(&on_grid))?;
            }
            let a = agreement(&track, &praat);
            let n = a.0.max(1) as f64;
            println!(
                "| {name} | {len:.1} s | {} | {} | {} | {} |",
                pct(a.1 as f64 / n),
                pct(a.2 as f64 / n),
                pct(a.3 as f64 / n),
                pct(a.5 as f64 / a.4.max(1) as f64)
            );
            total = (
                total.0 + a.0,
                total.1 + a.1,
                total.2 + a.2,
                total.3 + a.3,
                total.4 + a.4,
                total.5 + a.5,
            );
        }
        let n = total.0.max(1) as f64;
        dev_agreement = total.1 as f64 / n;
        println!(
            "| **all** | {dev_s:.1} s | **{}** | {} | {} | {} |",
            pct(total.1 as f64 / n),
            pct(total.2 as f64 / n),
            pct(total.3 as f64 / n),
            pct(total.5 as f64 / total.4.max(1) as f64)
        );
    }

    println!(
        "\nSummary: mean raw pitch accuracy {mean_rpa:.3}; worst margin over Praat {worst_margin:+.3}; \
         worst false voiced {}; worst gross {}; real-speech agreement {}",
        pct(worst_fv),
        pct(worst_gross),
        pct(dev_agreement)
    );
    println!(
        "\nTime on all {audio_s:.1} s of audio: lipsync {:.1} ms",
        1e3 * lipsync_s
    );
    if let Some(p) = praat_s {
        println!(
            "Praat (to_pitch_ac, same files, same run): {:.1} ms: lipsync is {:.1}× faster",
            1e3 * p,
            p / lipsync_s
        );
    }
    Ok(())
}
