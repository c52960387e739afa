//! TTS-driven NPC dialogue: espeak-ng speaks lines through its C API, and its audio chunks and
//! IPA phoneme events feed a live lipsync session exactly as a game would feed them — audio on
//! the TTS thread as it is produced, phonemes as they arrive, and the game loop sampling the
//! mouth at 60 fps at the playback position.
//!
//! Run (Debian `libespeak-ng-dev`):
//!
//! ```sh
//! cargo run --release -p lipsync-tools --features espeak --example tts_npc -- "Halt! Who goes there?"
//! cargo run --release -p lipsync-tools --features espeak --example tts_npc -- --pitch 80 --amplitude 180 "Run!"
//! cargo run --release -p lipsync-tools --features espeak --example tts_npc -- --range-demo      # calm vs aroused
//! cargo run --release -p lipsync-tools --features espeak --example tts_npc -- --interrupt-at 1.0 "A long line…"
//! cargo run --release -p lipsync-tools --features espeak --example tts_npc -- --out curves.csv "Hello."
//! ```
//!
//! Without a sound card it runs on a simulated playback clock (as fast as it can); with
//! `--realtime` it paces the game loop to the wall clock. The terminal shows a meter per mouth
//! channel while it speaks (when stdout is a terminal) and a summary at the end.

use std::error::Error;
use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Parser;
use lipsync::stream::{Session, SessionConfig};
use lipsync::viseme::Viseme;
use lipsync_tools::ffi::espeak::{Espeak, TtsEvent, Voice};

/// Speak lines with espeak-ng and animate a mouth from them.
#[derive(Parser, Debug)]
struct Args {
    /// Lines to speak (default: two NPC lines).
    lines: Vec<String>,
    /// espeak-ng voice (`en-us`, `en-us+f3`, `en-gb`, …).
    #[arg(long, default_value = "en-us")]
    voice: String,
    /// Words per minute.
    #[arg(long, default_value_t = 175)]
    rate: i32,
    /// Base pitch, 0–100.
    #[arg(long, default_value_t = 50)]
    pitch: i32,
    /// Amplitude, 0–200.
    #[arg(long, default_value_t = 100)]
    amplitude: i32,
    /// Barge in at this playback time (seconds): the rest is cancelled, the mouth relaxes.
    #[arg(long, value_name = "SECONDS")]
    interrupt_at: Option<f64>,
    /// Rig preset for the output channels.
    #[arg(long, default_value = "arkit")]
    rig: String,
    /// Write the sampled curves (60 fps) to this CSV.
    #[arg(long, value_name = "CSV")]
    out: Option<std::path::PathBuf>,
    /// Pace the game loop to the wall clock instead of running as fast as possible.
    #[arg(long)]
    realtime: bool,
    /// Speak one line calm, neutral and aroused, and print how strongly each articulates.
    #[arg(long)]
    range_demo: bool,
}

/// How far the TTS may run ahead of playback: enough lead for exact weights (see
/// `Session::latency`), bounded so the audio ring never overflows.
const TTS_LEAD_S: f64 = 1.6;

struct LineResult {
    seconds: f64,
    phonemes: usize,
    mean_articulation: f64,
    peak_jaw: f32,
    interrupted: bool,
}

fn speak_line(
    tts: &mut Espeak,
    text: &str,
    args: &Args,
    csv: &mut Option<std::fs::File>,
    clock_offset: f64,
) -> Result<LineResult, Box<dyn Error>> {
    let rate = tts.sample_rate();
    let config = {
        let mut c = SessionConfig::default();
        c.sample_rate = rate;
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        c.rig = lipsync::rig::Rig::preset(&args.rig)?;
        c.voice = if args.voice.contains("+f") {
            lipsync::stream::VoiceSpec::Female
        } else {
            lipsync::stream::VoiceSpec::Male
        };
        c.ring_s = 4.0;
        c
    };
    let (mut session, mut audio) = Session::new(&config)?;
    let phonemes = session.phoneme_input();
    let playback = Arc::new(AtomicU64::new(0f64.to_bits()));
    let stop = Arc::new(AtomicBool::new(false));
    let finished = Arc::new(AtomicBool::new(false));
    let produced = Arc::new(AtomicU64::new(0));

    let mut weights = vec![0.0f32; session.channel_count()];
    let names: Vec<String> = session.rig().channels().to_vec();
    let shown: Vec<usize> = [
        "jawOpen",
        "mouthClose",
        "mouthFunnel",
        "mouthPucker",
        "mouthSmileLeft",
        "mouthRollLower",
    ]
    .iter()
    .filter_map(|n| names.iter().position(|c| c == n))
    .collect();
    let live_view = std::io::stdout().is_terminal();
    let mut result = LineResult {
        seconds: 0.0,
        phonemes: 0,
        mean_articulation: 0.0,
        peak_jaw: 0.0,
        interrupted: false,
    };
    let mut speech_frames = 0usize;
    let mut articulation_sum = 0.0f64;

    std::thread::scope(|scope| -> Result<(), Box<dyn Error>> {
        // The TTS thread: the one producer of audio (as an audio thread would be) and of
        // phoneme events, paced to stay TTS_LEAD_S ahead of playback.
        let tts_thread = scope.spawn(|| -> Result<usize, String> {
            let mut pending: Option<(String, f64)> = None;
            let mut count = 0usize;
            let mut mono = Vec::with_capacity(4096);
            let r = tts.speak(text, |chunk, events| {
                for ev in events {
                    let (ipa, t) = match ev {
                        TtsEvent::Phoneme { ipa, sample } => {
                            (Some(ipa.clone()), *sample as f64 / f64::from(rate))
                        }
                        TtsEvent::End { sample } => (None, *sample as f64 / f64::from(rate)),
                        TtsEvent::Word { .. } => continue,
                    };
                    // A phoneme ends where the next event begins: push it then.
                    if let Some((p, start)) = pending.take() {
                        if t > start {
                            if let Err(e) = phonemes.push_phoneme(&p, start, t) {
                                eprintln!("tts_npc: phoneme {p:?} at {start:.3}: {e}");
                            }
                            count += 1;
                        }
                    }
                    pending = ipa.map(|p| (p, t));
                }
                mono.clear();
                mono.extend(chunk.iter().map(|&s| f32::from(s) / 32768.0));
                audio.push_audio(&mono);
                let made = produced.fetch_add(chunk.len() as u64, Ordering::Relaxed) + chunk.len() as u64;
                let made_s = made as f64 / f64::from(rate);
                while made_s - f64::from_bits(playback.load(Ordering::Relaxed)) > TTS_LEAD_S {
                    if stop.load(Ordering::Relaxed) {
                        return false;
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
                !stop.load(Ordering::Relaxed)
            });
            finished.store(true, Ordering::Release);
            r.map(|_| count).map_err(|e| e.to_string())
        });

        // The game loop: 60 fps at the playback position.
        let start = Instant::now();
        let mut frame = 0u64;
        loop {
            let t = frame as f64 / 60.0;
            playback.store(t.to_bits(), Ordering::Relaxed);
            if let Some(at) = args.interrupt_at {
                if t >= at - clock_offset && !stop.load(Ordering::Relaxed) {
                    stop.store(true, Ordering::Relaxed);
                    phonemes.clear_after(t)?;
                    result.interrupted = true;
                }
            }
            // The TTS runs ahead of playback, as it would in a game; wait for it to be far
            // enough ahead (or done) so the phonemes are in before their onsets.
            let mut audio_end = produced.load(Ordering::Relaxed) as f64 / f64::from(rate);
            while !finished.load(Ordering::Acquire) && audio_end < t + TTS_LEAD_S - 0.1 {
                std::thread::sleep(Duration::from_micros(200));
                audio_end = produced.load(Ordering::Relaxed) as f64 / f64::from(rate);
            }
            if finished.load(Ordering::Acquire) && t > audio_end + 0.3 {
                break;
            }
            session.sample(t, &mut weights)?;
            let src = session.last_sources();
            let mouth = src[1..Viseme::COUNT].iter().copied().fold(0.0f32, f32::max);
            if mouth > 0.05 {
                speech_frames += 1;
                articulation_sum += f64::from(mouth);
            }
            result.peak_jaw = result.peak_jaw.max(src[Viseme::COUNT]);
            if let Some(f) = csv.as_mut() {
                let row: Vec<String> = weights.iter().map(|w| format!("{w:.4}")).collect();
                writeln!(f, "{:.4},{}", t + clock_offset, row.join(","))?;
            }
            if live_view && frame % 2 == 0 {
                let bars: Vec<String> = shown
                    .iter()
                    .map(|&i| {
                        let n = (weights[i] * 10.0).round() as usize;
                        format!("{:>14} {:<10}", names[i], "█".repeat(n.min(10)))
                    })
                    .collect();
                print!("\r{:6.2} s {}", t + clock_offset, bars.join(" "));
                std::io::stdout().flush()?;
            }
            frame += 1;
            if args.realtime {
                let due = start + Duration::from_secs_f64(frame as f64 / 60.0);
                if let Some(wait) = due.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
            }
        }
        if live_view {
            println!();
        }
        result.phonemes = tts_thread.join().map_err(|_| "TTS thread panicked")??;
        result.seconds = frame as f64 / 60.0;
        Ok(())
    })?;
    result.mean_articulation = articulation_sum / speech_frames.max(1) as f64;
    let c = session.counters();
    if c.dropped_frames > 0 || c.rejected_phonemes > 0 {
        eprintln!(
            "note: {} audio frames dropped, {} phonemes refused",
            c.dropped_frames, c.rejected_phonemes
        );
    }
    Ok(result)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let mut tts = Espeak::new()?;
    let mut csv = match &args.out {
        Some(p) => Some(std::fs::File::create(p)?),
        None => None,
    };
    if args.range_demo {
        let line = "Bob brought five big maps of the far valley back home.";
        println!("| style | pitch | amplitude | mean articulation | peak jaw |");
        println!("|---|---|---|---|---|");
        for (style, pitch, amp) in [("calm", 25, 60), ("neutral", 50, 100), ("aroused", 80, 180)] {
            tts.set_voice(&Voice {
                name: args.voice.clone(),
                rate_wpm: args.rate,
                pitch,
                range: 50,
                amplitude: amp,
            })?;
            let r = speak_line(&mut tts, line, &args, &mut None, 0.0)?;
            println!(
                "| {style} | {pitch} | {amp} | {:.3} | {:.3} |",
                r.mean_articulation, r.peak_jaw
            );
        }
        return Ok(());
    }
    tts.set_voice(&Voice {
        name: args.voice.clone(),
        rate_wpm: args.rate,
        pitch: args.pitch,
        range: 50,
        amplitude: args.amplitude,
    })?;
    if let Some(f) = csv.as_mut() {
        let config = {
            let mut c = SessionConfig::default();
            c.rig = lipsync::rig::Rig::preset(&args.rig)?;
            c
        };
        let (s, _) = Session::new(&config)?;
        writeln!(f, "time_s,{}", s.rig().channels().join(","))?;
    }
    let lines = if args.lines.is_empty() {
        vec![
            "Halt, traveller! The bridge is closed until the morning.".to_string(),
            "If you must cross, pay the toll of five silver pieces.".to_string(),
        ]
    } else {
        args.lines.clone()
    };
    let mut offset = 0.0;
    for line in &lines {
        let r = speak_line(&mut tts, line, &args, &mut csv, offset)?;
        println!(
            "\"{line}\": {:.2} s, {} phonemes, mean articulation {:.3}, peak jaw {:.3}{}",
            r.seconds,
            r.phonemes,
            r.mean_articulation,
            r.peak_jaw,
            if r.interrupted { " (interrupted)" } else { "" }
        );
        offset += r.seconds;
        if r.interrupted {
            break;
        }
    }
    if let Some(p) = &args.out {
        println!("wrote {}", p.display());
    }
    Ok(())
}
