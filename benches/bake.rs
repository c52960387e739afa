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
//! the analysis (`analyze_all` alone) and the rest is printed too. Each is reported as wall
//! time and, on Linux, as the thread's CPU time (`/proc/thread-self/schedstat`), which does
//! not count the time other processes held the core: read that one on a shared machine.
//! It also prints the fastest run's wall time (with many short runs, `BAKE_BENCH_S=10
//! BAKE_BENCH_RUNS=201`, the steadiest figure to compare two builds by) and FNV digests of
//! every baked weight and every analysis frame (equal digests: a speed change kept the bits).
//!
//! For instruction counts, shorten it: `BAKE_BENCH_S=60 BAKE_BENCH_RUNS=1 valgrind
//! --tool=callgrind target/release/deps/bake-*` (the seconds of speech and the timed runs;
//! the 2 s verdict is then scaled to the hour).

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

/// `name` from the environment, or `default`.
fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
const TARGET: Duration = Duration::from_secs(2);

/// The committed clips concatenated (audio and shifted tracks) until they last `seconds`.
fn speech(seconds: f64) -> Result<(Vec<f32>, u32, PhonemeTrack), Box<dyn Error>> {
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
    let mut samples = Vec::with_capacity((seconds * f64::from(rate)) as usize + 200_000);
    let mut items = Vec::new();
    'fill: loop {
        for (audio, track) in &clips {
            let offset = samples.len() as f64 / f64::from(rate);
            if offset >= seconds {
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

/// This thread's time on a CPU so far (Linux `schedstat`, nanoseconds): unlike wall time it
/// does not grow while other processes hold the core, so it is the figure to read on a shared
/// machine. `None` elsewhere.
fn cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// Wall and CPU time of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration, Option<Duration>) {
    let (cpu0, t) = (cpu_time(), Instant::now());
    let out = f();
    let wall = t.elapsed();
    let cpu = cpu_time().zip(cpu0).map(|(b, a)| b.saturating_sub(a));
    (out, wall, cpu)
}

/// FNV-1a over 32-bit words.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn words(&mut self, words: impl IntoIterator<Item = u32>) {
        for w in words {
            self.0 = (self.0 ^ u64::from(w)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn Error>> {
    let seconds = env_or("BAKE_BENCH_S", HOUR_S);
    let runs = env_or("BAKE_BENCH_RUNS", RUNS).max(1);
    let (samples, rate, track) = speech(seconds)?;
    let rig = Rig::preset("arkit")?;
    let options = BakeOptions::default();
    let duration_s = samples.len() as f64 / f64::from(rate);
    println!(
        "input    {duration_s:.0} s of speech at {rate} Hz, {} phoneme rows, ARKit rig ({} channels), {} fps",
        track.len(),
        rig.channel_count(),
        options.fps
    );

    let warm_up = black_box(bake(&samples, rate, &track, &rig, &options)?);
    let frames = warm_up.frames.len();
    // FNV-1a over every baked weight's bits: equal digests, equal output (a speed change
    // that should not alter the floats is checked with it).
    let mut baked_digest = Fnv::default();
    for row in &warm_up.frames {
        baked_digest.words(row.iter().map(|w| w.to_bits()));
    }
    drop(warm_up);
    let mut total = Vec::with_capacity(runs);
    let mut analysis = Vec::with_capacity(runs);
    let (mut total_cpu, mut analysis_cpu) = (Vec::new(), Vec::new());
    let config = {
        let mut c = options.analyzer;
        c.sample_rate = rate;
        c
    };
    let mut analysis_digest = Fnv::default();
    for run in 0..runs {
        let (baked, wall, cpu) = timed(|| bake(black_box(&samples), rate, &track, &rig, &options));
        black_box(baked?);
        total.push(wall);
        total_cpu.extend(cpu);
        let (frames, wall, cpu) = timed(|| analyze_all(black_box(&samples), config));
        let frames = black_box(frames?);
        analysis.push(wall);
        analysis_cpu.extend(cpu);
        if run == 0 {
            // Every analysis frame's F0, confidence and intensity bits, outside the timing.
            for f in &frames {
                analysis_digest.words([f.f0_hz, f.confidence, f.rms_db].map(f32::to_bits));
            }
        }
    }
    let ms = |d: Duration| d.as_secs_f64() * 1000.0;
    // The target is for an hour: a shorter run is scaled to one.
    let per_hour = |d: Duration| d.as_secs_f64() * HOUR_S / duration_s;
    let target = TARGET.as_secs_f64();
    println!(
        "frames   {frames}; output digest {:016x} (baked weights), {:016x} (analysis frames)",
        baked_digest.0, analysis_digest.0
    );
    let report = |what: &str, total: Duration, analysis: Duration| {
        println!(
            "{what:<5} bake {:.0} ms median of {runs} (one core), {:.0} ms per hour of speech: {:.2} × the 2 s target ({}); analysis ≈ {:.0} ms (analyze_all alone), the rest ≈ {:.0} ms",
            ms(total),
            per_hour(total) * 1000.0,
            per_hour(total) / target,
            if per_hour(total) <= target { "met" } else { "missed" },
            ms(analysis),
            ms(total.saturating_sub(analysis))
        );
    };
    report("wall", median(total.clone()), median(analysis.clone()));
    if total_cpu.len() == runs && analysis_cpu.len() == runs {
        report("cpu", median(total_cpu), median(analysis_cpu));
    }
    // The least disturbed run: on a shared machine, with many short runs
    // (`BAKE_BENCH_S=10 BAKE_BENCH_RUNS=201`), the steadiest figure to compare builds by. Wall
    // time: the thread CPU time advances by scheduler ticks (4 ms here), too coarse for them.
    let fastest = |v: &[Duration]| v.iter().copied().min().unwrap_or_default();
    println!(
        "fastest  bake {:.0} ms per hour, analysis {:.0} ms per hour (wall time, fastest of {runs})",
        per_hour(fastest(&total)) * 1000.0,
        per_hour(fastest(&analysis)) * 1000.0
    );
    Ok(())
}
