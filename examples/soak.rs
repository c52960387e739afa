//! Soak test: hours of simulated speech through one live `Session`, as fast as the machine
//! runs it, checking that memory stays flat and the clock never drifts.
//!
//! ```sh
//! cargo run --release --example soak -- --minutes 10      # what CI runs
//! cargo run --release --example soak -- --hours 24        # the full soak
//! ```
//!
//! Audio is synthetic speech from `lipsync_testkit::synth` (voiced vowels with pitch glides, noise
//! bursts, pauses; a pool of pre-rendered clips played in a random order at random levels) in
//! random blocks of 64–2048 frames; random phonemes are pushed 1–3 s ahead of the audio, with
//! an occasional barge-in (`clear_after`); the session is sampled at 60 fps of audio time.
//! Resident memory (`VmRSS` in `/proc/self/status`, Linux) is read after a warm-up, at the end,
//! and as a peak (`VmHWM`). The run fails (exit 1) if resident memory grew more than
//! `--rss-tolerance-kib` (default 1024 KiB) after the warm-up, if the analysed clock differs
//! from the frames pushed by even one frame, if a frame was dropped, or if any weight was
//! outside [0, 1] or not finite.

use std::process::ExitCode;
use std::time::Instant;

use lipsync::stream::{Session, SessionConfig};
use lipsync_testkit::synth::{render, Segment, Vowel};
use lipsync_testkit::Rng;

struct Args {
    audio_s: f64,
    sample_rate: u32,
    channels: u16,
    seed: u64,
    rss_tolerance_kib: u64,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        audio_s: 600.0,
        sample_rate: 48_000,
        channels: 2,
        seed: 1,
        rss_tolerance_kib: 1024,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = |name: &str| -> Result<f64, String> {
            it.next()
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("{name} needs a positive number"))
        };
        match a.as_str() {
            "--hours" => args.audio_s = value("--hours")? * 3600.0,
            "--minutes" => args.audio_s = value("--minutes")? * 60.0,
            "--seconds" => args.audio_s = value("--seconds")?,
            "--rate" => args.sample_rate = value("--rate")? as u32,
            "--channels" => args.channels = value("--channels")? as u16,
            "--seed" => args.seed = value("--seed")? as u64,
            "--rss-tolerance-kib" => args.rss_tolerance_kib = value("--rss-tolerance-kib")? as u64,
            "-h" | "--help" => {
                return Err("usage: soak [--hours H | --minutes M | --seconds S] [--rate HZ] \
                            [--channels N] [--seed N] [--rss-tolerance-kib K]"
                    .into())
            }
            other => return Err(format!("unknown argument {other} (try --help)")),
        }
    }
    Ok(args)
}

/// Resident and peak resident memory in KiB, from `/proc/self/status`.
fn rss_kib() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// A pool of synthetic speech clips, a few seconds each.
fn clip_pool(rate: u32, rng: &mut Rng) -> Vec<Vec<f32>> {
    let vowels = [Vowel::A, Vowel::I, Vowel::U];
    (0..8)
        .map(|k| {
            let mut segs = Vec::new();
            let mut dur = 0.0;
            while dur < 4.0 {
                let d = rng.range(0.05, 0.3) as f32;
                let seg = match rng.next_u64() % 6 {
                    0 => Segment::Noise {
                        dur_s: d * 0.5,
                        level_db: rng.range(-45.0, -25.0) as f32,
                    },
                    1 => Segment::Silence { dur_s: d },
                    2 => Segment::glide(
                        d,
                        rng.range(80.0, 250.0) as f32,
                        rng.range(80.0, 250.0) as f32,
                        *rng.pick(&vowels),
                    ),
                    _ => Segment::vowel(
                        d,
                        rng.range(80.0, 300.0) as f32,
                        *rng.pick(&vowels),
                        rng.range(-40.0, -10.0) as f32,
                    ),
                };
                dur += f64::from(d);
                segs.push(seg);
            }
            render(&segs, rate, k).samples
        })
        .collect()
}

const SYMBOLS: [&str; 24] = [
    "p", "b", "m", "f", "v", "θ", "t", "d", "s", "z", "ʃ", "k", "g", "l", "n", "ɹ", "w", "h", "a", "i", "u",
    "ɛ", "ə", "oʊ",
];

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("soak: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("soak: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &Args) -> Result<bool, String> {
    let rate = args.sample_rate;
    let ch = usize::from(args.channels.max(1));
    let config = {
        let mut c = SessionConfig::default();
        c.sample_rate = rate;
        c.channels = args.channels;
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        c
    };
    let mut rng = Rng(args.seed.max(1) * 0x9E37_79B9_7F4A_7C15);
    let pool = clip_pool(rate, &mut rng);
    let (mut session, mut audio) = Session::new(&config).map_err(|e| e.to_string())?;
    let phonemes = session.phoneme_input();
    let mut out = vec![0.0f32; session.channel_count()];
    let mut block = vec![0.0f32; 2048 * ch];

    let total_frames = (args.audio_s * f64::from(rate)) as u64;
    let warmup_frames = (total_frames / 10).clamp(u64::from(rate).min(total_frames), 60 * u64::from(rate));
    let fps = 60.0;
    let (rss_start_raw, _) = rss_kib();
    let mut rss_warm = None;
    let started = Instant::now();

    let mut pushed: u64 = 0;
    let mut clip = 0usize;
    let mut clip_pos = 0usize;
    let mut gain = 1.0f32;
    let mut next_frame: u64 = 0; // 60 fps frames sampled
    let mut ph_t = 0.05f64; // where the next phoneme starts
    let mut next_bargein = 30.0f64;
    let (mut samples, mut bad_weights, mut push_errors) = (0u64, 0u64, 0u64);
    let mut phonemes_pushed = 0u64;

    while pushed < total_frames {
        // One block of audio.
        let n = (64 + rng.next_u64() % 1985).min(total_frames - pushed) as usize;
        for f in 0..n {
            if clip_pos >= pool[clip].len() {
                clip = (rng.next_u64() % pool.len() as u64) as usize;
                clip_pos = 0;
                gain = rng.range(0.3, 1.5) as f32;
            }
            let x = pool[clip][clip_pos] * gain;
            clip_pos += 1;
            for c in 0..ch {
                block[f * ch + c] = x;
            }
        }
        audio.push_audio(&block[..n * ch]);
        pushed += n as u64;
        let now = pushed as f64 / f64::from(rate);

        // Phonemes 1–3 s ahead of the audio.
        while ph_t < now + rng.range(1.0, 3.0) {
            let d = rng.range(0.03, 0.2);
            let sym = if rng.next_u64() % 12 == 0 {
                ""
            } else {
                *rng.pick(&SYMBOLS)
            };
            match phonemes.push_phoneme(sym, ph_t, ph_t + d) {
                Ok(()) => phonemes_pushed += 1,
                Err(_) => push_errors += 1,
            }
            ph_t += d;
        }
        // A barge-in now and then: cancel what is ahead, start again after a pause.
        if now >= next_bargein {
            let cut = now + 0.3;
            if phonemes.clear_after(cut).is_err() {
                push_errors += 1;
            }
            ph_t = cut + 0.25;
            next_bargein = now + rng.range(20.0, 60.0);
        }

        // Sample every 60 fps frame the audio has reached.
        while (next_frame as f64) / fps <= now {
            let t = next_frame as f64 / fps;
            if session.sample(t, &mut out).is_err() {
                bad_weights += 1;
            }
            if out.iter().any(|w| !(w.is_finite() && (0.0..=1.0).contains(w))) {
                bad_weights += 1;
            }
            samples += 1;
            next_frame += 1;
        }

        if rss_warm.is_none() && pushed >= warmup_frames {
            rss_warm = Some(rss_kib().0);
        }
    }
    session.update();
    let elapsed = started.elapsed().as_secs_f64();
    let (rss_end, rss_peak) = rss_kib();
    let rss_warm = rss_warm.unwrap_or(rss_end);
    let c = session.counters();
    let analysed = session.analysed_frames();
    let clock = audio.clock_frames();
    let drift = analysed as i64 - pushed as i64;
    let grew = rss_end.saturating_sub(rss_warm);

    println!(
        "soak: {:.2} h of audio at {rate} Hz × {ch} ch in {elapsed:.1} s ({:.0}× real time)",
        args.audio_s / 3600.0,
        args.audio_s / elapsed
    );
    println!("  frames pushed {pushed}, audio clock {clock}, analysed {analysed}: drift {drift} frames");
    println!("  samples at 60 fps: {samples}; bad weights: {bad_weights}");
    println!(
        "  phonemes pushed {phonemes_pushed} (push errors {push_errors}); counters: dropped {} frames, late {}, unknown {}, rejected {}, evicted {}",
        c.dropped_frames, c.late_phonemes, c.unknown_symbols, c.rejected_phonemes, c.evicted_phonemes
    );
    println!(
        "  resident memory: {rss_start_raw} KiB at start, {rss_warm} KiB after warm-up ({:.0} s), {rss_end} KiB at end, peak {rss_peak} KiB: grew {grew} KiB (tolerance {} KiB)",
        warmup_frames as f64 / f64::from(rate), args.rss_tolerance_kib
    );
    let mut ok = true;
    let mut fail = |why: String| {
        eprintln!("soak: FAIL: {why}");
        ok = false;
    };
    if drift != 0 || clock != pushed {
        fail(format!(
            "clock drift: pushed {pushed}, clock {clock}, analysed {analysed}"
        ));
    }
    if c.dropped_frames != 0 {
        fail(format!("{} frames dropped", c.dropped_frames));
    }
    if bad_weights != 0 {
        fail(format!(
            "{bad_weights} samples with a weight outside [0, 1] or an error"
        ));
    }
    if grew > args.rss_tolerance_kib {
        fail(format!("resident memory grew {grew} KiB after warm-up"));
    }
    if push_errors != 0 {
        fail(format!("{push_errors} phoneme pushes refused"));
    }
    if ok {
        println!("soak: OK");
    }
    Ok(ok)
}
