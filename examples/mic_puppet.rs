//! Microphone puppet: a mouth driven from a live input device or a WAV file played in real time,
//! without phonemes, drawn in the terminal, with the mode's delay shown. Built with the
//! `pocketsphinx` feature it uses the recogniser ([`lipsync::recognise::MicSession`]:
//! PocketSphinx's phones into the phoneme-driven model, 200 ms behind); without it, or with
//! `--classifier`, the audio-only classifier (`Mode::AudioOnly`).
//!
//! Run (Linux: Debian `libasound2-dev`; for the recogniser also `libpocketsphinx-dev` and
//! `pocketsphinx-en-us`):
//!
//! ```sh
//! cargo run --release --features cpal --example mic_puppet                      # default input device
//! cargo run --release --features cpal --example mic_puppet -- --device null --seconds 2   # ALSA's null device, headless
//! cargo run --release --features cpal --example mic_puppet -- --input tests/data/speech/female_normal.wav
//! cargo run --release --features cpal,pocketsphinx --example mic_puppet -- --input .cache/human_speech/labelled/dev/librivox_0870.wav
//! cargo run --release --features cpal,pocketsphinx --example mic_puppet -- --input .cache/human_speech/labelled/dev/goforward.wav --strip
//! ```
//!
//! `--strip` ends with a still of the whole run as text: the mouth every 40 ms, above the
//! phoneme-driven mouth of the file's labels when an `X.tsv` sits beside `X.wav`.
//!
//! The audio callback only pushes into the session's wait-free rings (`AudioInput::push_audio`,
//! or `MicAudio::push_audio`, which also feeds the decoder thread); the main thread samples the
//! session at 60 fps, `delay` behind the audio clock.
//!
//! A device without a clock (ALSA's `null` delivers silence as fast as it is read) runs ahead of
//! real time: the callback keeps only what the wall clock allows ([`WallClockPacer`]: at most
//! 0.25 s plus 0.1 % ahead, far above a real device's crystal drift) and the summary says how much
//! it discarded, so `--device null --seconds 2` analyses about 2 s, not minutes.

use std::error::Error;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Parser;
use cpal::traits::{DeviceTrait, HostTrait, StreamTrait};
use lipsync::rig::Rig;
use lipsync::stream::{Session, SessionConfig};
use lipsync::viseme::Viseme;

/// Animate a mouth from a microphone, without phonemes.
#[derive(Parser, Debug)]
struct Args {
    /// Input device: a cpal device id (`alsa:hw:0,0`), or `null` for ALSA's null device.
    #[arg(long)]
    device: Option<String>,
    /// Play this WAV in real time instead of opening a device.
    #[arg(long, value_name = "WAV")]
    input: Option<PathBuf>,
    /// Stop after this many seconds.
    #[arg(long)]
    seconds: Option<f64>,
    /// Use the audio-only classifier even when the recogniser is built in.
    #[arg(long)]
    classifier: bool,
    /// At the end, print a still of the whole run: the mouth every 40 ms as text (for a file
    /// with an `X.tsv` of phoneme labels beside `X.wav`, above the phoneme-driven reference).
    #[arg(long)]
    strip: bool,
}

/// Columns of the still: one per 40 ms.
const STRIP_STEP_S: f64 = 0.04;

/// The still's glyph of a mouth: `_` rest, `=` closed lips, then by class (`O` open, `o`
/// rounded, `e` spread, `f` fricative), `-` a mouth between shapes (tongue-only visemes).
fn glyph(sources: &[f32; lipsync::rig::SOURCE_COUNT]) -> char {
    use lipsync::audio_only::CoarseClass;
    match CoarseClass::of_sources(sources, 0.15) {
        CoarseClass::Rest => '_',
        CoarseClass::Closed => '=',
        CoarseClass::Open => 'O',
        CoarseClass::Rounded => 'o',
        CoarseClass::Spread => 'e',
        CoarseClass::Fricative => 'f',
    }
}

/// Prints `rows` (label, one glyph per [`STRIP_STEP_S`]) in lines of 4 s under a time ruler.
fn print_strip(rows: &[(&str, Vec<char>)]) {
    let per_line = (4.0 / STRIP_STEP_S).round() as usize;
    let len = rows.iter().map(|r| r.1.len()).max().unwrap_or(0);
    println!(
        "\nmouth every {:.0} ms: `_` rest  `=` lips closed  `O` open  `o` rounded  `e` spread  `f` fricative",
        STRIP_STEP_S * 1e3
    );
    for start in (0..len).step_by(per_line) {
        let end = (start + per_line).min(len);
        let ruler: String = (start..end)
            .map(|k| if k % 25 == 0 { '|' } else { ' ' })
            .collect();
        println!(
            "\n{:>10} {ruler}  ({:.0}–{:.0} s)",
            "t",
            start as f64 * STRIP_STEP_S,
            end as f64 * STRIP_STEP_S
        );
        for (label, glyphs) in rows {
            let line: String = glyphs.iter().skip(start).take(end - start).collect();
            println!("{label:>10} {line}");
        }
    }
}

/// Keeps a capture stream to the wall clock: a block that would put the frames kept more than
/// `0.25 s + 0.1 %` ahead of the time since the first callback is discarded and counted. A real
/// device is never that far ahead, so it keeps everything. Audio thread: no allocation, no lock
/// (`Instant::now` and two atomics).
struct WallClockPacer {
    rate: f64,
    start: Option<Instant>,
    kept: u64,
    delivered: Arc<AtomicU64>,
    discarded: Arc<AtomicU64>,
}

impl WallClockPacer {
    const SLACK_S: f64 = 0.25;
    const DRIFT: f64 = 0.001;

    fn new(rate: u32) -> WallClockPacer {
        WallClockPacer {
            rate: f64::from(rate),
            start: None,
            kept: 0,
            delivered: Arc::new(AtomicU64::new(0)),
            discarded: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Whether to keep a block of `frames` delivered at `now`.
    fn keep(&mut self, frames: usize, now: Instant) -> bool {
        let frames = frames as u64;
        self.delivered.fetch_add(frames, Ordering::Relaxed);
        let elapsed = now.duration_since(*self.start.get_or_insert(now)).as_secs_f64();
        let allowed = (elapsed * (1.0 + Self::DRIFT) + Self::SLACK_S) * self.rate;
        if (self.kept + frames) as f64 > allowed {
            self.discarded.fetch_add(frames, Ordering::Relaxed);
            return false;
        }
        self.kept += frames;
        true
    }
}

/// The mouth's source: the classifier's session, or the recogniser's.
enum Mouth {
    Classifier(Session),
    #[cfg(feature = "pocketsphinx")]
    Recogniser(lipsync::recognise::MicSession),
}

/// The audio thread's half of either.
enum Feed {
    Classifier(lipsync::stream::AudioInput),
    #[cfg(feature = "pocketsphinx")]
    Recogniser(lipsync::recognise::MicAudio),
}

impl Feed {
    /// Wait-free, no allocation: the rings' pushes.
    fn push_audio(&mut self, interleaved: &[f32]) {
        match self {
            Feed::Classifier(a) => {
                // What does not fit is dropped and counted by the session.
                let _ = a.push_audio(interleaved);
            }
            #[cfg(feature = "pocketsphinx")]
            Feed::Recogniser(a) => a.push_audio(interleaved),
        }
    }
}

impl Mouth {
    fn new(config: &SessionConfig, classifier: bool) -> Result<(Mouth, Feed, &'static str), Box<dyn Error>> {
        #[cfg(feature = "pocketsphinx")]
        if !classifier {
            let mut c = config.clone();
            c.mode = lipsync::stream::Mode::Phonemes;
            let (m, a) =
                lipsync::recognise::MicSession::new(&c, &lipsync::recognise::RecogniserConfig::default())?;
            return Ok((Mouth::Recogniser(m), Feed::Recogniser(a), "recogniser"));
        }
        let _ = classifier;
        let (s, a) = Session::new(config)?;
        Ok((Mouth::Classifier(s), Feed::Classifier(a), "classifier"))
    }

    fn session(&self) -> &Session {
        match self {
            Mouth::Classifier(s) => s,
            #[cfg(feature = "pocketsphinx")]
            Mouth::Recogniser(m) => m.session(),
        }
    }

    fn update(&mut self) {
        match self {
            Mouth::Classifier(s) => s.update(),
            #[cfg(feature = "pocketsphinx")]
            Mouth::Recogniser(m) => m.update(),
        }
    }

    fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, lipsync::stream::SampleError> {
        match self {
            Mouth::Classifier(s) => s.sample(t, out),
            #[cfg(feature = "pocketsphinx")]
            Mouth::Recogniser(m) => m.sample(t, out),
        }
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    run(&args)
}

fn draw(
    opening: f32,
    width: f32,
    closed: bool,
    delay_ms: f64,
    t: f64,
    tty: bool,
) -> Result<(), Box<dyn Error>> {
    let w = 8 + (width * 14.0).round() as usize;
    let h = if closed {
        0
    } else {
        (opening * 4.0).round() as usize
    };
    let mut lines = Vec::with_capacity(6);
    lines.push(format!("  {}", "_".repeat(w)));
    if h == 0 {
        lines.push(format!(" <{}>", "=".repeat(w)));
    } else {
        for _ in 0..h {
            lines.push(format!(" |{}|", " ".repeat(w)));
        }
        lines.push(format!("  {}", "‾".repeat(w)));
    }
    while lines.len() < 6 {
        lines.push(String::new());
    }
    let status = format!("t {t:6.2} s   delay {delay_ms:.0} ms   open {opening:.2}   width {width:.2}");
    let mut out = std::io::stdout();
    if tty {
        write!(out, "\x1b[7A\r")?;
        for l in &lines {
            writeln!(out, "\x1b[2K{l}")?;
        }
        writeln!(out, "\x1b[2K{status}")?;
    }
    out.flush()?;
    Ok(())
}

fn run(args: &Args) -> Result<(), Box<dyn Error>> {
    let mut config = {
        let mut c = SessionConfig::default();
        c.mode = lipsync::stream::Mode::AudioOnly;
        c.rig = Rig::preset("paper")?;
        c
    };
    let file = match &args.input {
        Some(p) => Some(lipsync::formats::read_wav(p)?),
        None => None,
    };
    let host = cpal::default_host();
    let device = if file.is_some() {
        None
    } else {
        Some(match args.device.as_deref() {
            None => host
                .default_input_device()
                .ok_or("no default input device (try --device null or --input FILE.wav)")?,
            Some(n) => {
                let id: cpal::DeviceId = if n.contains(':') {
                    n.parse()?
                } else {
                    format!("alsa:{n}").parse()?
                };
                host.device_by_id(&id)
                    .ok_or_else(|| format!("no input device '{n}'"))?
            }
        })
    };
    let stream_config = match &device {
        Some(d) => {
            let c: cpal::StreamConfig = d.default_input_config()?.config();
            config.sample_rate = c.sample_rate;
            config.channels = c.channels;
            Some(c)
        }
        None => {
            let f = file.as_ref().ok_or("no input")?;
            config.sample_rate = f.sample_rate;
            config.channels = f.channels;
            None
        }
    };
    let (mut mouth, audio, path) = Mouth::new(&config, args.classifier)?;
    // Both sessions declare their delay (the recogniser's phones arrive behind the audio).
    let delay = mouth.session().latency().output_delay_s;
    let stop = Arc::new(AtomicBool::new(false));

    // The audio thread: a device callback, or a file player paced to the wall clock.
    let mut audio = Some(audio);
    let mut pacer = WallClockPacer::new(config.sample_rate);
    let (delivered, discarded) = (Arc::clone(&pacer.delivered), Arc::clone(&pacer.discarded));
    let channels = usize::from(config.channels.max(1));
    let _stream = match (&device, stream_config) {
        (Some(d), Some(c)) => {
            let mut input = audio.take().ok_or("audio input taken")?;
            let stream = d.build_input_stream::<f32, _, _>(
                c,
                move |data: &[f32], _| {
                    if pacer.keep(data.len() / channels, Instant::now()) {
                        input.push_audio(data);
                    }
                },
                |e| eprintln!("input stream: {e}"),
                None,
            )?;
            stream.play()?;
            Some(stream)
        }
        _ => None,
    };
    let player = match (file, audio.take()) {
        (Some(f), Some(mut input)) => {
            let stop = Arc::clone(&stop);
            Some(std::thread::spawn(move || {
                let start = Instant::now();
                let block = (f.sample_rate as usize / 100) * usize::from(f.channels);
                for (i, chunk) in f.samples.chunks(block).enumerate() {
                    if stop.load(Ordering::Relaxed) {
                        break;
                    }
                    input.push_audio(chunk);
                    let due = start + Duration::from_millis(10 * (i as u64 + 1));
                    if let Some(w) = due.checked_duration_since(Instant::now()) {
                        std::thread::sleep(w);
                    }
                }
            }))
        }
        _ => None,
    };

    let tty = std::io::stdout().is_terminal();
    if tty {
        print!("{}", "\n".repeat(7));
    }
    let mut weights = vec![0.0f32; mouth.session().channel_count()];
    let start = Instant::now();
    let mut frames = 0u64;
    let mut open_frames = 0u64;
    // (t, sources) of each drawn frame, for --strip.
    let mut drawn: Vec<(f64, [f32; lipsync::rig::SOURCE_COUNT])> = Vec::new();
    loop {
        let wall = start.elapsed().as_secs_f64();
        if args.seconds.is_some_and(|s| wall >= s) {
            break;
        }
        if let Some(p) = &player {
            if p.is_finished() && wall > 0.5 + mouth.session().analysed_s() {
                break;
            }
        }
        // Sample the newest time whose estimate exists: the audio clock minus the delay.
        mouth.update();
        let t = (mouth.session().analysed_s() - delay).max(0.0);
        mouth.sample(t, &mut weights)?;
        let src = mouth.session().last_sources();
        if args.strip {
            drawn.push((t, *src));
        }
        let opening = src[Viseme::COUNT];
        let spread = src[Viseme::Iee.index()] + src[Viseme::Ehh.index()];
        let round = src[Viseme::Uuu.index()] + src[Viseme::Ohh.index()];
        let width = (0.5 + 0.5 * spread - 0.5 * round).clamp(0.0, 1.0);
        let closed = src[Viseme::Mmm.index()] > 0.5 || opening < 0.05;
        open_frames += u64::from(!closed);
        draw(opening, width, closed, delay * 1000.0, t, tty)?;
        frames += 1;
        std::thread::sleep(Duration::from_millis(16));
    }
    stop.store(true, Ordering::Relaxed);
    if let Some(p) = player {
        let _ = p.join();
    }
    let session = mouth.session();
    let c = session.counters();
    println!(
        "mic_puppet ({path}): {:.2} s of audio analysed at {} Hz, {frames} frames drawn ({open_frames} open), delay {:.0} ms, {} frames dropped",
        session.analysed_s(),
        config.sample_rate,
        delay * 1000.0,
        c.dropped_frames
    );
    let rate = f64::from(config.sample_rate);
    let (delivered_s, discarded_s) = (
        delivered.load(Ordering::Relaxed) as f64 / rate,
        discarded.load(Ordering::Relaxed) as f64 / rate,
    );
    if discarded_s > 0.0 {
        println!(
            "mic_puppet: the device delivered {delivered_s:.2} s of audio in {:.2} s, ahead of real time (a device without a clock, like ALSA's null); {discarded_s:.2} s of it discarded to keep to the wall clock",
            start.elapsed().as_secs_f64()
        );
    }
    if args.strip {
        strip(args, &drawn);
    }
    Ok(())
}

/// The still of `drawn` (each column the frame drawn nearest its time), and the reference.
fn strip(args: &Args, drawn: &[(f64, [f32; lipsync::rig::SOURCE_COUNT])]) {
    let Some(end) = drawn.last().map(|d| d.0) else {
        return;
    };
    let columns = (end / STRIP_STEP_S).floor() as usize + 1;
    let mut next = 0;
    let heard: Vec<char> = (0..columns)
        .map(|k| {
            let t = k as f64 * STRIP_STEP_S;
            while next + 1 < drawn.len() && (drawn[next + 1].0 - t).abs() <= (drawn[next].0 - t).abs() {
                next += 1;
            }
            glyph(&drawn[next].1)
        })
        .collect();
    let mut rows = vec![("heard", heard)];
    // The phoneme-driven mouth of the file's labels, when it has them.
    if let Some(input) = &args.input {
        let labels = input.with_extension("tsv");
        if let (true, Some(dir), Some(name)) = (
            labels.exists(),
            input.parent(),
            input.file_stem().and_then(|s| s.to_str()),
        ) {
            let (clip, _) = lipsync_testkit::clips::load_with_track(dir, name);
            let reference: Vec<char> = (0..columns)
                .map(|k| {
                    let i = ((k as f64 * STRIP_STEP_S) / 0.01).round() as usize;
                    clip.reference.get(i).map_or(' ', glyph)
                })
                .collect();
            rows.insert(0, ("phonemes", reference));
        }
    }
    print_strip(&rows);
}
