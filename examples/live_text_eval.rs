//! The live text aligner (`lipsync::align::live`) on the committed espeak-ng clips, whose
//! phoneme times are espeak-ng's own events: the coarse-class agreement of the sampled mouth
//! with the event-driven bake (`../shared/reference/mic-metric.md`) at several declared
//! delays, the boundary error of the aligned phones, how late phones stop changing, and the
//! aligner thread's CPU time and the sampling thread's time per second of audio, at 16, 22.05, 44.1 and 48 kHz (the 16 kHz
//! clips resampled by linear interpolation; the aligner brings each back to 16 kHz on its
//! thread), beside the offline aligner's bake.
//!
//! ```sh
//! cargo run --release --features pocketsphinx --example live_text_eval
//! LIVE_RATES=22050 LIVE_DELAYS=0.15 cargo run --release --features pocketsphinx --example live_text_eval
//! LIVE_SCORE_EVERY=1 LIVE_TOPN=2 LIVE_CHUNK_S=0.1 cargo run --release --features pocketsphinx --example live_text_eval
//! LIVE_CMN=library cargo run --release --features pocketsphinx --example live_text_eval
//! LIVE_MIC_COST=48000,22050 cargo run --release --features pocketsphinx --example live_text_eval
//! ```
//!
//! `LIVE_CMN=library` keeps the library's own cepstral mean (`CepstralMean::Library`, the
//! model's start held through each clip) instead of the default adaptive one.
//!
//! `LIVE_GAIN=0.03` scales the audio before the aligner hears it (a quieter microphone; the
//! references stay the clips'); `LIVE_LEVEL=off` turns the input level off
//! (`LiveAlignerConfig::input_level = None`), `LIVE_LEVEL=-12` sets its target (dBFS).
//!
//! `LIVE_MIC_COST` measures the microphone recogniser (`lipsync::recognise::MicSession`, which
//! shares the decoder thread and its resampling) instead: its decoder thread's CPU per second of
//! audio on the same clips at each rate listed, and nothing else.
//!
//! The figures are espeak-ng speech only. CPU is the thread's own time
//! (`/proc/self/task/*/schedstat`, Linux), so a loaded machine inflates it less than wall
//! time, but does not leave it untouched (shared caches).

use std::error::Error;
use std::time::{Duration, Instant};

use lipsync::align::live::{LiveAlignerConfig, LiveLine, TextSession};
use lipsync::align::{Aligner, AlignerConfig};
use lipsync::bake::{bake, BakeOptions};
use lipsync::recognise::CepstralMean;
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::stream::SessionConfig;
use lipsync_testkit::alignment::{boundary_errors, item_starts, percentile};
use lipsync_testkit::clips::{self, coarse_agreement, exact_starts, speech_dir, text_of};

const CLIPS: [&str; 9] = [
    "male_normal",
    "male_fast",
    "male_slow",
    "female_normal",
    "female_fast",
    "female_slow",
    "kids_door",
    "ao_m3_test",
    "ao_f5_test",
];

const DELAYS: [f64; 4] = [0.1, 0.15, 0.2, 0.3];

fn thread_cpu_s(name: &str) -> Option<f64> {
    for task in std::fs::read_dir("/proc/self/task").ok()?.flatten() {
        let comm = std::fs::read_to_string(task.path().join("comm")).ok()?;
        if comm.trim() == name {
            let stat = std::fs::read_to_string(task.path().join("schedstat")).ok()?;
            return Some(stat.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9);
        }
    }
    None
}

fn env<T: std::str::FromStr>(key: &str) -> Option<T> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

fn config(delay: f64) -> LiveAlignerConfig {
    let mut c = LiveAlignerConfig::default();
    c.output_delay_s = delay;
    if let Some(v) = env("LIVE_SCORE_EVERY") {
        c.score_every = v;
    }
    if let Some(v) = env("LIVE_TOPN") {
        c.top_gaussians = v;
    }
    if let Some(v) = env("LIVE_CHUNK_S") {
        c.chunk_s = v;
    }
    if let Some(v) = env("LIVE_BEAM") {
        c.beam = v;
    }
    if let Some(v) = env("LIVE_FRAME_RATE") {
        c.frame_rate = v;
    }
    if std::env::var("LIVE_CMN").is_ok_and(|v| v == "library") {
        c.cepstral_mean = CepstralMean::Library;
    }
    // LIVE_LEVEL=off: the input as it comes, without the input level; a number: the level's
    // target (dBFS).
    if let Ok(v) = std::env::var("LIVE_LEVEL") {
        c.input_level = v.parse().ok().and_then(|target_db| {
            let mut level = c.input_level?;
            level.target_db = target_db;
            Some(level)
        });
    }
    c
}

struct Run {
    sources: Vec<[f32; SOURCE_COUNT]>,
    line: Option<LiveLine>,
    cpu_s: Option<f64>,
    /// The playing thread's time in pushing the audio and in the session's analysis and
    /// sampling: wall time around those calls only (this example's waits for the aligner left
    /// out), so an upper bound of their CPU time (a thread's CPU clock from `/proc` is updated
    /// only when it is switched out, too coarse for calls of microseconds).
    session_s: f64,
    audio_s: f64,
}

/// The clip in 10 ms blocks plus 1 s of silence, each 10 ms frame sampled once the audio has
/// reached it plus the delay; the clip is first resampled from `rate` to `to_rate` (linear
/// interpolation).
fn play(
    samples: &[f32],
    rate: u32,
    to_rate: u32,
    text: &str,
    frames: usize,
    delay: f64,
) -> Result<Run, Box<dyn Error>> {
    let mut audio = resample(samples, rate, to_rate);
    // LIVE_GAIN=0.03: the audio scaled before the aligner hears it (a quieter microphone; the
    // references stay the clips').
    if let Some(gain) = env::<f32>("LIVE_GAIN") {
        audio.iter_mut().for_each(|x| *x *= gain);
    }
    let rate = to_rate;
    audio.extend(std::iter::repeat_n(0.0, rate as usize));
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.rig = Rig::preset("paper")?;
    let (mut t, mut a) = TextSession::new(&c, &config(delay))?;
    t.push_text_at(text, 0.0)?;
    let mut out = [0.0f32; SOURCE_COUNT];
    let mut sources = Vec::with_capacity(frames);
    let mut pushed = 0u64;
    let mut session = Duration::ZERO;
    for b in audio.chunks(rate as usize / 100) {
        let started = Instant::now();
        a.push_audio(b);
        session += started.elapsed();
        pushed += b.len() as u64;
        if !t.wait_decoded(pushed, Duration::from_secs(30)) {
            return Err("the aligner stalled".into());
        }
        let started = Instant::now();
        // Analyse everything pushed, also past the last sampled frame (the trailing silence
        // would otherwise be analysed in the untimed flush below).
        t.update();
        while sources.len() < frames && sources.len() as f64 * 0.01 + delay <= pushed as f64 / f64::from(rate)
        {
            t.sample(sources.len() as f64 * 0.01, &mut out)?;
            sources.push(out);
        }
        session += started.elapsed();
    }
    if !t.flush_audio() {
        return Err("the aligner made no progress on the flush for 2 s".into());
    }
    while sources.len() < frames {
        t.sample(sources.len() as f64 * 0.01, &mut out)?;
        sources.push(out);
    }
    let cpu_s = thread_cpu_s("lipsync-livetex");
    Ok(Run {
        sources,
        line: t.finished_lines().into_iter().next(),
        cpu_s,
        session_s: session.as_secs_f64(),
        audio_s: audio.len() as f64 / f64::from(rate),
    })
}

/// The recogniser's decoder thread CPU per second of audio over every clip at `to_rate`.
fn mic_cost(to_rate: u32) -> Result<(), Box<dyn Error>> {
    use lipsync::recognise::{MicSession, RecogniserConfig};
    let (mut cpu, mut audio_s) = (0.0, 0.0);
    for name in CLIPS {
        let clip = clips::load(&speech_dir(), name);
        let audio = resample(&clip.samples, clip.rate, to_rate);
        let mut c = SessionConfig::default();
        c.sample_rate = to_rate;
        c.rig = Rig::preset("paper")?;
        let (mut m, mut a) = MicSession::new(&c, &RecogniserConfig::default())?;
        let mut out = vec![0.0f32; m.channel_count()];
        let (mut pushed, mut next) = (0u64, 0.0);
        let delay = m.latency().output_delay_s;
        for b in audio.chunks(to_rate as usize / 100) {
            a.push_audio(b);
            pushed += b.len() as u64;
            if !m.wait_decoded(pushed, Duration::from_secs(30)) {
                return Err("the recogniser stalled".into());
            }
            while next + delay <= pushed as f64 / f64::from(to_rate) {
                m.sample(next, &mut out)?;
                next += 0.01;
            }
        }
        if !m.flush_audio() {
            return Err("the recogniser made no progress on the flush for 2 s".into());
        }
        // The thread's name, as /proc shows it (15 bytes).
        cpu += thread_cpu_s("lipsync-recogni").unwrap_or(f64::NAN);
        audio_s += audio.len() as f64 / f64::from(to_rate);
    }
    println!(
        "| recogniser at {} kHz | {:.1} s of audio | decoder thread CPU {:.1} ms per s of audio ({:.1} % of a core) |",
        f64::from(to_rate) / 1000.0,
        audio_s,
        1000.0 * cpu / audio_s,
        100.0 * cpu / audio_s
    );
    Ok(())
}

/// `samples` at `rate` resampled to `to_rate` by linear interpolation.
fn resample(samples: &[f32], rate: u32, to_rate: u32) -> Vec<f32> {
    let step = f64::from(rate) / f64::from(to_rate);
    let len = (samples.len() as f64 / step).floor() as usize;
    (0..len)
        .map(|i| {
            let pos = i as f64 * step;
            let k = pos as usize;
            let frac = (pos - k as f64) as f32;
            let x = samples.get(k).copied().unwrap_or(0.0);
            let next = samples.get(k + 1).copied().unwrap_or(0.0);
            x + (next - x) * frac
        })
        .collect()
}

fn main() -> Result<(), Box<dyn Error>> {
    if let Ok(rates) = std::env::var("LIVE_MIC_COST") {
        for r in rates.split(',').filter_map(|r| r.trim().parse().ok()) {
            mic_cost(r)?;
        }
        return Ok(());
    }
    let c = config(0.15);
    println!(
        "live aligner: {} frames/s, scores every {} frame(s), top {} Gaussians, beam {:e}, chunk {} ms; espeak-ng clips: {}",
        c.frame_rate,
        c.score_every,
        c.top_gaussians,
        c.beam,
        1000.0 * c.chunk_s,
        CLIPS.len()
    );
    println!();
    println!("| input | declared delay | agreement (mic-metric) | boundary median | ≤ 20 ms | ≤ 50 ms | phones settle after their end: median / 90th pct | aligner CPU per s of audio | sampling thread per s of audio (wall time in push and sample) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let list = |key: &str, default: &str| -> Vec<f64> {
        std::env::var(key)
            .unwrap_or_else(|_| default.into())
            .split(',')
            .filter_map(|v| v.trim().parse().ok())
            .collect()
    };
    let delays = list("LIVE_DELAYS", &DELAYS.map(|d| d.to_string()).join(","));
    for to_rate in list("LIVE_RATES", "16000,22050,44100,48000") {
        let to_rate = to_rate as u32;
        let label = format!("{} kHz", f64::from(to_rate) / 1000.0);
        for &delay in &delays {
            let (mut agree, mut n) = (0, 0);
            let mut errors = Vec::new();
            let mut late = Vec::new();
            let (mut cpu, mut session, mut audio, mut incomplete) = (0.0, 0.0, 0.0, 0);
            for name in CLIPS {
                let clip = clips::load(&speech_dir(), name);
                let run = play(
                    &clip.samples,
                    clip.rate,
                    to_rate,
                    &text_of(name)?,
                    clip.reference.len(),
                    delay,
                )?;
                let (a, m) = coarse_agreement(&clip.reference, &run.sources);
                agree += a;
                n += m;
                if let Some(line) = &run.line {
                    incomplete += usize::from(!line.complete);
                    errors.extend(boundary_errors(
                        &exact_starts(name, 0.0)?,
                        &item_starts(&line.alignment.to_track()),
                    ));
                    late.extend(
                        line.settled_s
                            .iter()
                            .zip(&line.alignment.phones)
                            .map(|(s, p)| s - p.end_s),
                    );
                } else {
                    incomplete += 1;
                }
                cpu += run.cpu_s.unwrap_or(f64::NAN);
                session += run.session_s;
                audio += run.audio_s;
            }
            let boundary_median = percentile(&errors, 0.5);
            let within = |x: f64| {
                100.0 * errors.iter().filter(|&&e| e <= x).count() as f64 / errors.len().max(1) as f64
            };
            println!(
                "| {label} | {:.0} ms | {:.1} % of {n} | {:.1} ms | {:.1} % | {:.1} % | {:.0} / {:.0} ms | {:.1} ms ({:.1} % of a core){} | {:.1} ms ({:.1} %) |",
                1000.0 * delay,
                100.0 * agree as f64 / n as f64,
                1000.0 * boundary_median,
                within(0.02),
                within(0.05),
                1000.0 * percentile(&late, 0.5),
                1000.0 * percentile(&late, 0.9),
                1000.0 * cpu / audio,
                100.0 * cpu / audio,
                if incomplete > 0 { format!("; {incomplete} lines incomplete") } else { String::new() },
                1000.0 * session / audio,
                100.0 * session / audio,
            );
        }
    }
    // The ceiling for the same metric: the offline aligner's bake of the whole clip.
    let mut aligner = Aligner::new(&AlignerConfig::default())?;
    let (mut agree, mut n) = (0, 0);
    let mut errors = Vec::new();
    let mut options = BakeOptions::default();
    options.fps = 100.0;
    for name in CLIPS {
        let clip = clips::load(&speech_dir(), name);
        let al = aligner.align(&clip.samples, clip.rate, &text_of(name)?)?;
        let b = bake(
            &clip.samples,
            clip.rate,
            &al.to_track(),
            &Rig::preset("paper")?,
            &options,
        )?;
        let (a, m) = coarse_agreement(&clip.reference, &b.sources);
        agree += a;
        n += m;
        errors.extend(boundary_errors(
            &exact_starts(name, 0.0)?,
            &item_starts(&al.to_track()),
        ));
    }
    println!(
        "| offline `Aligner` + bake (16 kHz) | — | {:.1} % of {n} | {:.1} ms | | {:.1} % | | | |",
        100.0 * agree as f64 / n as f64,
        1000.0 * percentile(&errors, 0.5),
        100.0 * errors.iter().filter(|&&e| e <= 0.05).count() as f64 / errors.len().max(1) as f64,
    );
    Ok(())
}
