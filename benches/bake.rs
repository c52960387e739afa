//! Speed of the offline bake: one hour of speech with its phonemes at 60 fps, analysis
//! included, on one core. Target: at most 2 s.
//!
//! Run: `cargo bench --bench bake`
//!
//! The hour is built in memory from the committed clips (`tests/data/speech/*.wav`, all 16 kHz
//! mono, with their `.tsv` phoneme tracks shifted to follow each other), repeated until it
//! lasts 3600 s. Each run is one `lipsync::bake::bake` call with the ARKit rig and the default
//! options (running statistics, 52 channels): analysis, expressive weights, coarticulation
//! and the rig. The bench is single-threaded and `bake` spawns no thread. One warm-up run,
//! then the median of 5, in milliseconds and as a ratio to the 2 s target; the split between
//! the analysis (`analyze_all` alone) and the rest is printed too.

use std::error::Error;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use lipsync::analysis::analyze_all;
use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat, PhonemeTrack, TimedLabel};
use lipsync::rig::Rig;

const HOUR_S: f64 = 3600.0;
const RUNS: usize = 5;
const TARGET: Duration = Duration::from_secs(2);

/// The committed clips concatenated (audio and shifted tracks) until they last an hour.
fn one_hour() -> Result<(Vec<f32>, u32, PhonemeTrack), Box<dyn Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/speech");
    let mut names: Vec<_> = std::fs::read_dir(&dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "wav"))
        .collect();
    names.sort();
    let mut clips = Vec::new();
    for wav in &names {
        let audio = read_wav(wav)?;
        let track = parse_phoneme_file(
            wav.with_extension("tsv"),
            PhonemeFormat::Tsv,
            &ParseOptions::default(),
        )?;
        clips.push((audio, track));
    }
    let rate = clips.first().ok_or("no clips")?.0.sample_rate;
    if clips.iter().any(|(a, _)| a.sample_rate != rate) {
        return Err("the clips differ in sample rate".into());
    }
    let mut samples = Vec::with_capacity((HOUR_S * f64::from(rate)) as usize + 200_000);
    let mut items = Vec::new();
    'fill: loop {
        for (audio, track) in &clips {
            let offset = samples.len() as f64 / f64::from(rate);
            if offset >= HOUR_S {
                break 'fill;
            }
            let clip_end = audio.duration_s();
            samples.extend(audio.to_mono());
            // Clip each track to its audio so the shifted tracks never overlap.
            items.extend(
                track
                    .items
                    .iter()
                    .filter(|i| i.start_s < clip_end)
                    .map(|i| TimedLabel {
                        start_s: i.start_s + offset,
                        end_s: i.end_s.min(clip_end) + offset,
                        label: i.label.clone(),
                    }),
            );
        }
    }
    Ok((samples, rate, PhonemeTrack::from_items(items)))
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn Error>> {
    let (samples, rate, track) = one_hour()?;
    let rig = Rig::preset("arkit")?;
    let options = BakeOptions::default();
    let duration_s = samples.len() as f64 / f64::from(rate);
    println!(
        "input    {duration_s:.0} s of speech at {rate} Hz, {} phoneme rows, ARKit rig ({} channels), {} fps",
        track.len(),
        rig.channel_count(),
        options.fps
    );

    let frames = black_box(bake(&samples, rate, &track, &rig, &options)?)
        .frames
        .len();
    let mut total = Vec::with_capacity(RUNS);
    let mut analysis = Vec::with_capacity(RUNS);
    for _ in 0..RUNS {
        let t = Instant::now();
        let baked = bake(black_box(&samples), rate, &track, &rig, &options)?;
        total.push(t.elapsed());
        black_box(baked);
        let config = {
            let mut c = options.analyzer;
            c.sample_rate = rate;
            c
        };
        let t = Instant::now();
        black_box(analyze_all(black_box(&samples), config)?);
        analysis.push(t.elapsed());
    }
    let (total, analysis) = (median(total), median(analysis));
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    println!("frames   {frames}");
    println!(
        "bake     {:.0} ms median of {RUNS} (one core): {:.2} × the 2 s target ({})",
        ms(total),
        total.as_secs_f64() / TARGET.as_secs_f64(),
        if total <= TARGET { "met" } else { "missed" }
    );
    println!(
        "of which analysis ≈ {:.0} ms (analyze_all alone), the rest ≈ {:.0} ms",
        ms(analysis),
        ms(total.saturating_sub(analysis))
    );
    Ok(())
}
