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
//! cargo run --release -p lipsync-tools --features espeak,pocketsphinx --example tts_npc -- --text-only
//! ```
//!
//! `--text-only` drives the mouth from espeak-ng's audio and the line's text alone, as for a
//! TTS that gives no phoneme events: the text is given as the line starts and aligned live as
//! the audio arrives (`lipsync::align::live`, feature `pocketsphinx`); espeak-ng's phoneme
//! events still feed a second, event-driven session on the same audio, and the summary says how
//! well the two agree (the coarse-class agreement of `../shared/reference/mic-metric.md` over the
//! event-driven run's speech frames, and the boundary error of the aligned phones against the
//! events), with the aligner thread's CPU time per second of audio.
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
    /// Drive the mouth from the audio and the text only (espeak-ng's phoneme events are
    /// ignored but for the comparison); needs the `pocketsphinx` feature.
    #[arg(long)]
    text_only: bool,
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

/// The session settings both runs share: the TTS's rate, the chosen rig, the voice's sex
/// (espeak-ng's `+f` variants are female) and a 4 s ring, since the TTS pushes audio ahead.
fn session_config(rate: u32, args: &Args) -> Result<SessionConfig, Box<dyn Error>> {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.rig = lipsync::rig::Rig::preset(&args.rig)?;
    c.voice = if args.voice.contains("+f") {
        lipsync::stream::VoiceSpec::Female
    } else {
        lipsync::stream::VoiceSpec::Male
    };
    c.ring_s = 4.0;
    Ok(c)
}

fn speak_line(
    tts: &mut Espeak,
    text: &str,
    args: &Args,
    csv: &mut Option<std::fs::File>,
    clock_offset: f64,
    live: Option<&mut (text_only::Live, text_only::Audio)>,
) -> Result<LineResult, Box<dyn Error>> {
    let rate = tts.sample_rate();
    let config = {
        let mut c = session_config(rate, args)?;
        // espeak-ng's events name their phonemes in IPA.
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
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
    let (mut text_live, mut text_audio) = match live {
        Some(pair) => {
            let (l, a) = pair;
            // The text-driven session runs on one clock for every line: this line starts at
            // `clock_offset` on it.
            a.pad_to(clock_offset);
            l.start_line(text, clock_offset)?;
            (Some(l), Some(a))
        }
        None => (None, None),
    };

    std::thread::scope(|scope| -> Result<(), Box<dyn Error>> {
        // The TTS thread: the one producer of audio (as an audio thread would be) and of
        // phoneme events, paced to stay TTS_LEAD_S ahead of playback.
        let tts_thread = scope.spawn(|| -> Result<Vec<(String, f64, f64)>, String> {
            let mut pending: Option<(String, f64)> = None;
            let mut heard = Vec::new();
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
                            heard.push((p, start, t));
                        }
                    }
                    pending = ipa.map(|p| (p, t));
                }
                mono.clear();
                mono.extend(chunk.iter().map(|&s| f32::from(s) / 32768.0));
                audio.push_audio(&mono);
                if let Some(a) = text_audio.as_mut() {
                    a.push(&mono);
                }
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
            r.map(|_| heard).map_err(|e| e.to_string())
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
                    if let Some(l) = text_live.as_mut() {
                        l.clear_after(clock_offset + t)?;
                    }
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
            let mut src = session.last_sources();
            if let Some(l) = text_live.as_mut() {
                // The aligner needs the audio up to its declared delay past `t`.
                l.wait_for(clock_offset + t, finished.load(Ordering::Acquire));
                let reference = *src;
                src = l.sample(clock_offset + t, &reference, &mut weights)?;
            }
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
        let events = tts_thread.join().map_err(|_| "TTS thread panicked")??;
        result.phonemes = events.len();
        result.seconds = frame as f64 / 60.0;
        if let Some(l) = text_live.as_mut() {
            l.end_line(&events, clock_offset);
        }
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
            let r = speak_line(&mut tts, line, &args, &mut None, 0.0, None)?;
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
    let mut live = if args.text_only {
        Some(text_only::new(tts.sample_rate(), &args)?)
    } else {
        None
    };
    let mut offset = 0.0;
    for line in &lines {
        let r = speak_line(&mut tts, line, &args, &mut csv, offset, live.as_mut())?;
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
    if let Some((l, _)) = &live {
        println!("{}", l.summary());
    }
    if let Some(p) = &args.out {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// `--text-only`: a text-aligning session beside the event-driven one, and the comparison.
#[cfg(feature = "pocketsphinx")]
mod text_only {
    use std::error::Error;
    use std::time::Duration;

    use lipsync::align::live::{LiveAlignerConfig, TextAudio, TextSession};
    use lipsync::audio_only::CoarseClass;
    use lipsync::phoneme::Phone;
    use lipsync::rig::SOURCE_COUNT;
    use lipsync_testkit::alignment::{boundary_errors, item_starts, phone_of};

    use super::Args;

    /// mic-metric.md: a strongest weight below this is rest.
    const FLOOR: f32 = 0.15;

    /// The audio half, on the TTS thread.
    pub struct Audio {
        audio: TextAudio,
        pushed: u64,
        rate: u32,
    }

    /// The game thread's half and the running scores.
    pub struct Live {
        session: TextSession,
        rate: u32,
        flushed: bool,
        agree: usize,
        scored: usize,
        boundary_errors: Vec<f64>,
        incomplete_lines: usize,
    }

    pub fn new(rate: u32, args: &Args) -> Result<(Live, Audio), Box<dyn Error>> {
        let c = super::session_config(rate, args)?;
        let (session, audio) = TextSession::new(&c, &LiveAlignerConfig::default())?;
        Ok((
            Live {
                session,
                rate,
                flushed: false,
                agree: 0,
                scored: 0,
                boundary_errors: Vec::new(),
                incomplete_lines: 0,
            },
            Audio {
                audio,
                pushed: 0,
                rate,
            },
        ))
    }

    impl Audio {
        pub fn push(&mut self, mono: &[f32]) {
            self.audio.push_audio(mono);
            self.pushed += mono.len() as u64;
        }

        /// Silence up to `t_s` on the session's clock (between lines).
        pub fn pad_to(&mut self, t_s: f64) {
            let to = (t_s * f64::from(self.rate)).round() as u64;
            let zeros = [0.0f32; 256];
            while self.pushed < to {
                let n = ((to - self.pushed) as usize).min(zeros.len());
                self.push(&zeros[..n]);
            }
        }
    }

    impl Live {
        pub fn start_line(&mut self, text: &str, at_s: f64) -> Result<(), Box<dyn Error>> {
            self.flushed = false;
            self.session.push_text_at(text, at_s)?;
            Ok(())
        }

        pub fn clear_after(&mut self, t_s: f64) -> Result<(), Box<dyn Error>> {
            Ok(self.session.clear_after(t_s)?)
        }

        /// Waits until the aligner has the audio up to `t_s` plus its declared delay (once
        /// the TTS has finished, until it has all of it).
        pub fn wait_for(&mut self, t_s: f64, tts_finished: bool) {
            if tts_finished {
                if !self.flushed {
                    if !self.session.flush_audio() {
                        eprintln!("tts_npc: the live aligner made no progress on the flush for 2 s");
                    }
                    self.flushed = true;
                }
                return;
            }
            let need = t_s + self.session.latency().output_delay_s;
            while self.session.decoded_s() < need && !self.session.failed() {
                std::thread::sleep(Duration::from_micros(200));
            }
        }

        /// Samples the text-driven mouth at `t_s` into `weights` and scores its coarse class
        /// against the event-driven run's `reference` sources.
        pub fn sample(
            &mut self,
            t_s: f64,
            reference: &[f32; SOURCE_COUNT],
            weights: &mut [f32],
        ) -> Result<&[f32; SOURCE_COUNT], Box<dyn Error>> {
            self.session.sample(t_s, weights)?;
            let src = self.session.session().last_sources();
            let r = CoarseClass::of_sources(reference, FLOOR);
            if r != CoarseClass::Rest {
                self.scored += 1;
                self.agree += usize::from(r.mouth() == CoarseClass::of_sources(src, FLOOR).mouth());
            }
            Ok(src)
        }

        /// The line is over: its aligned phones against espeak-ng's `events`.
        pub fn end_line(&mut self, events: &[(String, f64, f64)], offset_s: f64) {
            if !self.flushed {
                if !self.session.flush_audio() {
                    eprintln!("tts_npc: the live aligner made no progress on the flush for 2 s");
                }
                self.flushed = true;
            }
            let mut reference: Vec<(Phone, f64)> = Vec::with_capacity(events.len() + 1);
            let mut t = 0.0;
            for (p, start, end) in events {
                if *start > t + 1e-6 {
                    reference.push((Phone::SILENCE, offset_s + t));
                }
                reference.push((phone_of(p), offset_s + start));
                t = *end;
            }
            for line in self.session.finished_lines() {
                self.incomplete_lines += usize::from(!line.complete);
                let aligned: Vec<(Phone, f64)> = item_starts(&line.alignment.to_track())
                    .into_iter()
                    .filter(|&(_, start)| start >= line.start_s - 1e-9)
                    .collect();
                self.boundary_errors.extend(boundary_errors(&reference, &aligned));
            }
        }

        pub fn summary(&self) -> String {
            let mut e = self.boundary_errors.clone();
            e.sort_by(f64::total_cmp);
            let (median_ms, within) = if e.is_empty() {
                (f64::NAN, f64::NAN)
            } else {
                (
                    1000.0 * e[e.len() / 2],
                    100.0 * e.iter().filter(|&&x| x <= 0.05).count() as f64 / e.len() as f64,
                )
            };
            let audio_s = self.session.decoded_s();
            let cpu = thread_cpu_s("lipsync-livetex")
                .map(|s| format!("{:.1} ms per s of audio (thread CPU time)", 1000.0 * s / audio_s))
                .unwrap_or_else(|| {
                    format!(
                        "{:.1} ms per s of audio (wall time of its steps)",
                        1000.0 * self.session.decoding_busy_s() / audio_s
                    )
                });
            format!(
                "text only (espeak-ng audio + text; its phoneme events ignored), declared delay {:.0} ms:\n  \
                 coarse-class agreement with the event-driven run {:.1} % over {} speech frames (mic-metric.md)\n  \
                 boundary error against espeak-ng's events: median {median_ms:.1} ms, {within:.1} % within 50 ms over {} phones{}\n  \
                 aligner: {cpu} at {} Hz",
                1000.0 * self.session.latency().output_delay_s,
                100.0 * self.agree as f64 / self.scored.max(1) as f64,
                self.scored,
                e.len(),
                if self.incomplete_lines > 0 {
                    format!(" ({} lines cut short)", self.incomplete_lines)
                } else {
                    String::new()
                },
                self.rate,
            )
        }
    }

    /// CPU time of this process's thread called `name` (Linux: `/proc/self/task/*/schedstat`,
    /// nanoseconds on the CPU).
    fn thread_cpu_s(name: &str) -> Option<f64> {
        for task in std::fs::read_dir("/proc/self/task").ok()?.flatten() {
            let comm = std::fs::read_to_string(task.path().join("comm")).ok()?;
            if comm.trim() == name {
                let stat = std::fs::read_to_string(task.path().join("schedstat")).ok()?;
                let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
                return Some(ns * 1e-9);
            }
        }
        None
    }
}

/// `--text-only` without the `pocketsphinx` feature: refused.
#[cfg(not(feature = "pocketsphinx"))]
mod text_only {
    use std::error::Error;

    use lipsync::rig::SOURCE_COUNT;

    use super::Args;

    pub enum Audio {}
    pub enum Live {}

    pub fn new(_rate: u32, _args: &Args) -> Result<(Live, Audio), Box<dyn Error>> {
        Err("--text-only needs the live aligner: build with --features espeak,pocketsphinx".into())
    }

    impl Audio {
        pub fn push(&mut self, _mono: &[f32]) {
            match *self {}
        }
        pub fn pad_to(&mut self, _t_s: f64) {
            match *self {}
        }
    }

    impl Live {
        pub fn start_line(&mut self, _text: &str, _at_s: f64) -> Result<(), Box<dyn Error>> {
            match *self {}
        }
        pub fn clear_after(&mut self, _t_s: f64) -> Result<(), Box<dyn Error>> {
            match *self {}
        }
        pub fn wait_for(&mut self, _t_s: f64, _tts_finished: bool) {
            match *self {}
        }
        pub fn sample(
            &mut self,
            _t_s: f64,
            _reference: &[f32; SOURCE_COUNT],
            _weights: &mut [f32],
        ) -> Result<&[f32; SOURCE_COUNT], Box<dyn Error>> {
            match *self {}
        }
        pub fn end_line(&mut self, _events: &[(String, f64, f64)], _offset_s: f64) {
            match *self {}
        }
        pub fn summary(&self) -> String {
            match *self {}
        }
    }
}
