//! `lipsync analyze IN.wav [-o OUT.csv|OUT.json] [--voice …] [--fmin HZ] [--fmax HZ] [--hop-ms MS]`

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use lipsync::analysis::{
    Analyzer, AnalyzerConfig, Frame, RunningStats, StatsConfig, StatsMode, VoiceProfile,
};
use lipsync::formats::WavStream;

use crate::files::{write_atomically, write_error, Inputs};
use crate::CliError;

/// Arguments of `lipsync analyze`.
#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    /// Input WAV file (any rate from 8 to 192 kHz; channels are averaged).
    input: PathBuf,
    /// Write every frame to OUT.csv or OUT.json (by extension); without it, print a summary.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// Voice profile that seeds the running statistics.
    #[arg(long, default_value = "auto", value_parser = ["auto", "male", "female", "child"])]
    voice: String,
    /// Lowest F0 searched, Hz (≥ 35).
    #[arg(long, value_name = "HZ", default_value_t = 55.0)]
    fmin: f32,
    /// Highest F0 searched, Hz.
    #[arg(long, value_name = "HZ", default_value_t = 600.0)]
    fmax: f32,
    /// Hop between frames, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 10.0)]
    hop_ms: f64,
}

/// Samples read from the WAV per block (mono frames).
const BLOCK: usize = 1 << 15;

/// Runs the subcommand. The WAV is streamed: memory does not grow with its length.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let format = match &args.output {
        None => None,
        Some(out) => match extension(out).as_deref() {
            Some("csv") => Some(Format::Csv),
            Some("json") => Some(Format::Json),
            _ => return Err(CliError::at(out, "output must end in .csv or .json")),
        },
    };
    let mut inputs = Inputs::default();
    inputs.add(&args.input);
    if let Some(out) = &args.output {
        inputs.check_output(out)?;
    }
    let mut wav = WavStream::open(&args.input).map_err(|e| CliError::plain(e.to_string()))?;
    if wav.declared_frames() == 0 {
        return Err(CliError::at(&args.input, "the WAV file holds no audio samples"));
    }
    let voice = VoiceProfile::from_name(&args.voice)
        .ok_or_else(|| CliError::plain(format!("unknown voice '{}'", args.voice)))?;
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = wav.sample_rate();
        c.hop_s = args.hop_ms / 1000.0;
        c.fmin_hz = args.fmin;
        c.fmax_hz = args.fmax;
        c.stats = {
            let mut c = StatsConfig::default();
            c.voice = voice;
            c
        };
        c
    };
    let mut analyzer = Analyzer::new(config).map_err(|e| CliError::at(&args.input, e.to_string()))?;
    let lookahead_s = analyzer.lookahead_s();

    match (&args.output, format) {
        (Some(out), Some(Format::Csv)) => write_atomically(out, |w| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(CSV_HEADER).map_err(encode(out))?;
            stream_frames(&mut wav, &mut analyzer, |f| {
                csv.write_record(csv_row(f)).map_err(encode(out))
            })?;
            csv.flush().map_err(write_error(out))
        }),
        (Some(out), _) => write_atomically(out, |w| {
            write!(
                w,
                "{{\n  \"sample_rate\": {},\n  \"hop_s\": {},\n  \"lookahead_s\": {},\n  \"frames\": [",
                config.sample_rate, config.hop_s, lookahead_s
            )
            .map_err(write_error(out))?;
            let mut first = true;
            stream_frames(&mut wav, &mut analyzer, |f| {
                w.write_all(if first { b"\n    " } else { b",\n    " })
                    .map_err(write_error(out))?;
                first = false;
                serde_json::to_writer(&mut *w, &json_frame(f))
                    .map_err(|e| CliError::at(out, format!("cannot write: {e}")))
            })?;
            w.write_all(b"\n  ]\n}\n").map_err(write_error(out))
        }),
        (None, _) => {
            let mut summary = Summary::new(config);
            let samples = stream_frames(&mut wav, &mut analyzer, |f| {
                summary.push(f);
                Ok(())
            })?;
            let duration_s = samples as f64 / f64::from(config.sample_rate);
            print!("{}", summary.text(&args.input, duration_s, config, lookahead_s));
            Ok(())
        }
    }
}

#[derive(Clone, Copy)]
enum Format {
    Csv,
    Json,
}

/// Streams the WAV through the analyzer, handing each frame to `on_frame`; returns the mono
/// samples read. A WAV found truncated at its end is an error after its frames went out
/// (the caller's output is then discarded).
fn stream_frames(
    wav: &mut WavStream,
    analyzer: &mut Analyzer,
    mut on_frame: impl FnMut(&Frame) -> Result<(), CliError>,
) -> Result<u64, CliError> {
    let mut buf = vec![0.0f32; BLOCK];
    let mut failed: Option<CliError> = None;
    let mut samples = 0u64;
    loop {
        let n = wav
            .read_mono(&mut buf)
            .map_err(|e| CliError::plain(e.to_string()))?;
        if n == 0 {
            break;
        }
        samples += n as u64;
        analyzer.process(&buf[..n], |f| {
            if failed.is_none() {
                failed = on_frame(f).err();
            }
        });
        if failed.is_some() {
            break;
        }
    }
    if failed.is_none() {
        analyzer.flush(|f| {
            if failed.is_none() {
                failed = on_frame(f).err();
            }
        });
    }
    match failed {
        Some(e) => Err(e),
        None => Ok(samples),
    }
}

fn encode(out: &Path) -> impl Fn(csv::Error) -> CliError + '_ {
    move |e| CliError::at(out, format!("cannot write CSV: {e}"))
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// CSV: the four required columns first, then confidence, validity and the running statistics.
const CSV_HEADER: [&str; 12] = [
    "time_s",
    "f0_hz",
    "voiced",
    "rms_db",
    "confidence",
    "valid",
    "f0_mean_hz",
    "f0_low_hz",
    "f0_high_hz",
    "rms_mean_db",
    "rms_low_db",
    "rms_high_db",
];

fn csv_row(f: &Frame) -> [String; 12] {
    let st = &f.stats;
    [
        format!("{:.3}", f.time_s),
        format!("{:.2}", f.f0_hz),
        u8::from(f.voiced).to_string(),
        format!("{:.2}", f.rms_db),
        format!("{:.3}", f.confidence),
        u8::from(f.valid).to_string(),
        format!("{:.2}", st.f0_mean_hz),
        format!("{:.2}", st.f0_low_hz),
        format!("{:.2}", st.f0_high_hz),
        format!("{:.2}", st.rms_mean_db),
        format!("{:.2}", st.rms_low_db),
        format!("{:.2}", st.rms_high_db),
    ]
}

fn json_frame(f: &Frame) -> serde_json::Value {
    serde_json::json!({
        "time_s": f.time_s,
        "f0_hz": f.f0_hz,
        "voiced": f.voiced,
        "rms_db": f.rms_db,
        "confidence": f.confidence,
        "valid": f.valid,
        "stats": f.stats,
    })
}

/// Whole-file summary: statistics over every voiced frame (unbounded window, no prior),
/// gathered as the frames stream by.
struct Summary {
    clip: RunningStats,
    frames: u64,
    voiced: u64,
}

impl Summary {
    fn new(config: AnalyzerConfig) -> Self {
        let clip = RunningStats::new(
            {
                let mut c = config.stats;
                c.mode = StatsMode::Unbounded;
                c.voice = VoiceProfile {
                    prior_weight_s: 0.0,
                    ..config.stats.voice
                };
                c
            },
            config.hop_s as f32,
        );
        Summary {
            clip,
            frames: 0,
            voiced: 0,
        }
    }

    fn push(&mut self, f: &Frame) {
        self.frames += 1;
        if f.voiced {
            self.voiced += 1;
            self.clip.push(f.f0_hz, f.rms_db);
        }
    }

    fn text(&mut self, path: &Path, duration_s: f64, config: AnalyzerConfig, lookahead_s: f64) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "file         {}", path.display());
        let _ = writeln!(
            s,
            "duration     {duration_s:.2} s at {} Hz, {} frames every {:.0} ms (lookahead {:.1} ms)",
            config.sample_rate,
            self.frames,
            config.hop_s * 1000.0,
            lookahead_s * 1000.0
        );
        let share = self.voiced as f64 / self.frames.max(1) as f64;
        let _ = writeln!(s, "voiced       {:.1} % of frames", share * 100.0);
        match self.clip.observed() {
            Some(o) => {
                let _ = writeln!(
                    s,
                    "F0           mean {:.1} Hz, low {:.1} Hz, high {:.1} Hz (5th/95th percentile)",
                    o.f0_mean_hz, o.f0_low_hz, o.f0_high_hz
                );
                let _ = writeln!(
                    s,
                    "intensity    mean {:.1} dBFS, low {:.1} dBFS, high {:.1} dBFS (voiced frames)",
                    o.rms_mean_db, o.rms_low_db, o.rms_high_db
                );
            }
            None => {
                let _ = writeln!(s, "F0           no voiced frames");
            }
        }
        s
    }
}
