//! Quickstart: bake a bundled clip (3.7 s of espeak-ng speech with its exact phoneme timings)
//! into ARKit blendshape curves, and plot its viseme curves.
//!
//! Run: `cargo run --release --example quickstart`
//!
//! It reads `tests/data/speech/quickstart.wav` and `quickstart.tsv`, writes
//! `out/quickstart.csv` (header `time_s` then the 52 ARKit channels, one row per 60 fps frame)
//! and `out/quickstart.png`, and prints the duration, the frame count and a few peaks.

use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;

use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat};
use lipsync::rig::Rig;
use lipsync_tools::plot::plot_visemes;

fn main() -> Result<(), Box<dyn Error>> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
    let audio = read_wav(data.join("quickstart.wav"))?;
    let track = parse_phoneme_file(
        data.join("quickstart.tsv"),
        PhonemeFormat::Auto,
        &ParseOptions::default(),
    )?;
    let rig = Rig::preset("arkit")?;
    let baked = bake(
        &audio.to_mono(),
        audio.sample_rate,
        &track,
        &rig,
        &BakeOptions::default(),
    )?;

    let out = Path::new("out");
    std::fs::create_dir_all(out)?;
    let mut csv = String::from("time_s");
    for name in &baked.channels {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push('\n');
    for (i, row) in baked.frames.iter().enumerate() {
        write!(csv, "{:.6}", i as f64 / baked.fps)?;
        for w in row {
            write!(csv, ",{w:.4}")?;
        }
        csv.push('\n');
    }
    let csv_path = out.join("quickstart.csv");
    std::fs::write(&csv_path, csv)?;
    let png_path = out.join("quickstart.png");
    plot_visemes(&baked, &png_path, "quickstart.wav: viseme curves")?;

    println!("wrote {} and {}", csv_path.display(), png_path.display());
    println!(
        "clip    {:.2} s, {} phonemes, {} frames at {} fps, {} channels",
        baked.duration_s,
        baked.units.len(),
        baked.frames.len(),
        baked.fps,
        baked.channels.len()
    );
    for name in ["jawOpen", "mouthClose", "mouthFunnel", "mouthPucker"] {
        let Some(c) = rig.channel_index(name) else {
            continue;
        };
        let (frame, peak) = baked
            .frames
            .iter()
            .enumerate()
            .map(|(i, row)| (i, row[c]))
            .fold((0, 0.0f32), |best, x| if x.1 > best.1 { x } else { best });
        println!("{name:<12} peak {peak:.3} at {:.2} s", frame as f64 / baked.fps);
    }
    Ok(())
}
