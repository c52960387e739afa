//! `lipsync analyze IN.wav [-o OUT.csv|OUT.json] [--voice …] [--fmin HZ] [--fmax HZ] [--hop-ms MS]`

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use lipsync::analysis::{analyze_all, Analyzer, AnalyzerConfig, Frame, StatsConfig, StatsMode, VoiceProfile};
use lipsync::formats::wav::read_wav;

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

/// Runs the subcommand.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    let audio = read_wav(&args.input).map_err(|e| CliError::plain(e.to_string()))?;
    if audio.frames() == 0 {
        return Err(CliError::at(&args.input, "the WAV file holds no audio samples"));
    }
    let voice = VoiceProfile::from_name(&args.voice)
        .ok_or_else(|| CliError::plain(format!("unknown voice '{}'", args.voice)))?;
    let config = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = audio.sample_rate;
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
    let lookahead_s = Analyzer::new(config)
        .map_err(|e| CliError::at(&args.input, e.to_string()))?
        .lookahead_s();
    let mono = audio.to_mono();
    let frames = analyze_all(&mono, config).map_err(|e| CliError::at(&args.input, e.to_string()))?;

    match &args.output {
        None => {
            print!(
                "{}",
                summary(&args.input, audio.duration_s(), &frames, config, lookahead_s)
            );
            Ok(())
        }
        Some(out) => {
            let text = match extension(out).as_deref() {
                Some("csv") => to_csv(&frames)?,
                Some("json") => to_json(&frames, config, lookahead_s)?.into_bytes(),
                _ => return Err(CliError::at(out, "output must end in .csv or .json")),
            };
            std::fs::write(out, text).map_err(|e| CliError::at(out, format!("cannot write: {e}")))
        }
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// CSV: the four required columns first, then confidence, validity and the running statistics.
fn to_csv(frames: &[Frame]) -> Result<Vec<u8>, CliError> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(frames.len() * 96));
    let encode = |e: csv::Error| CliError::plain(format!("cannot encode CSV: {e}"));
    w.write_record([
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
    ])
    .map_err(encode)?;
    for f in frames {
        let st = &f.stats;
        w.write_record([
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
        ])
        .map_err(encode)?;
    }
    w.into_inner()
        .map_err(|e| CliError::plain(format!("cannot encode CSV: {e}")))
}

fn to_json(frames: &[Frame], config: AnalyzerConfig, lookahead_s: f64) -> Result<String, CliError> {
    let frames: Vec<serde_json::Value> = frames
        .iter()
        .map(|f| {
            serde_json::json!({
                "time_s": f.time_s,
                "f0_hz": f.f0_hz,
                "voiced": f.voiced,
                "rms_db": f.rms_db,
                "confidence": f.confidence,
                "valid": f.valid,
                "stats": f.stats,
            })
        })
        .collect();
    let doc = serde_json::json!({
        "sample_rate": config.sample_rate,
        "hop_s": config.hop_s,
        "lookahead_s": lookahead_s,
        "frames": frames,
    });
    serde_json::to_string_pretty(&doc).map_err(|e| CliError::plain(format!("cannot encode JSON: {e}")))
}

/// Whole-file summary: statistics over every voiced frame (unbounded window, no prior).
fn summary(
    path: &Path,
    duration_s: f64,
    frames: &[Frame],
    config: AnalyzerConfig,
    lookahead_s: f64,
) -> String {
    let voiced: Vec<&Frame> = frames.iter().filter(|f| f.voiced).collect();
    let mut clip = lipsync::analysis::RunningStats::new(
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
    for f in &voiced {
        clip.push(f.f0_hz, f.rms_db);
    }
    let mut s = String::new();
    let _ = writeln!(s, "file         {}", path.display());
    let _ = writeln!(
        s,
        "duration     {duration_s:.2} s at {} Hz, {} frames every {:.0} ms (lookahead {:.1} ms)",
        config.sample_rate,
        frames.len(),
        config.hop_s * 1000.0,
        lookahead_s * 1000.0
    );
    let share = voiced.len() as f64 / frames.len().max(1) as f64;
    let _ = writeln!(s, "voiced       {:.1} % of frames", share * 100.0);
    match clip.observed() {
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
