//! `lipsync analyze`: output formats, the summary, and one-line errors with exit status 2.

use std::path::{Path, PathBuf};
use std::process::Command;

use lipsync_testkit::synth::{render, Segment, Vowel};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lipsync"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsync-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn write_voice(path: &Path, rate: u32) {
    let sig = render(
        &[
            Segment::Silence { dur_s: 0.2 },
            Segment::vowel(0.8, 150.0, Vowel::A, -20.0),
            Segment::Silence { dur_s: 0.2 },
        ],
        rate,
        1,
    );
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).expect("create wav");
    for x in sig.samples {
        w.write_sample((x * 32767.0) as i16).expect("write");
    }
    w.finalize().expect("finalize");
}

#[test]
fn csv_starts_with_the_required_columns_and_covers_the_clip() {
    let dir = temp_dir("csv");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 16_000);
    let csv = dir.join("out.csv");
    let st = bin()
        .args(["analyze"])
        .arg(&wav)
        .arg("-o")
        .arg(&csv)
        .status()
        .expect("run");
    assert!(st.success());
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header");
    assert!(header.starts_with("time_s,f0_hz,voiced,rms_db"), "{header}");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 121, "frames at 0, 10 ms, …, 1.2 s");
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[120][0] - 1.2).abs() < 1e-9);
    // Silence unvoiced with f0 0; the vowel voiced at 150 Hz.
    assert_eq!((rows[5][1], rows[5][2]), (0.0, 0.0));
    let mid = &rows[60];
    assert_eq!(mid[2], 1.0);
    assert!((mid[1] - 150.0).abs() < 2.0, "{mid:?}");
}

#[test]
fn json_carries_the_same_frames() {
    let dir = temp_dir("json");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 44_100);
    let json = dir.join("out.json");
    let st = bin()
        .args(["analyze", "--voice", "male", "--hop-ms", "20"])
        .arg(&wav)
        .arg("-o")
        .arg(&json)
        .status()
        .expect("run");
    assert!(st.success());
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("valid");
    let frames = doc["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), 61);
    let f = &frames[30];
    assert_eq!(f["voiced"], true);
    assert!((f["f0_hz"].as_f64().expect("f0") - 150.0).abs() < 2.0);
    assert!(f["rms_db"].is_number() && f["stats"]["f0_mean_hz"].is_number());
    assert_eq!(doc["sample_rate"], 44_100);
}

#[test]
fn summary_without_output() {
    let dir = temp_dir("summary");
    let wav = dir.join("voice.wav");
    write_voice(&wav, 16_000);
    let out = bin().arg("analyze").arg(&wav).output().expect("run");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in ["duration", "1.20 s", "voiced", "F0", "mean 15", "intensity"] {
        assert!(text.contains(needle), "missing {needle:?} in:\n{text}");
    }
}

#[test]
fn bad_files_exit_2_with_one_line_naming_the_file() {
    let dir = temp_dir("bad");
    let good = dir.join("voice.wav");
    write_voice(&good, 16_000);
    let bytes = std::fs::read(&good).expect("read");
    let empty = dir.join("empty.wav");
    std::fs::write(&empty, b"").expect("write");
    let truncated = dir.join("truncated.wav");
    std::fs::write(&truncated, &bytes[..100]).expect("write");
    let garbage = dir.join("garbage.wav");
    std::fs::write(&garbage, b"this is not a wav file at all, just text\n").expect("write");
    let header_only = dir.join("header.wav");
    std::fs::write(&header_only, &bytes[..44]).expect("write");
    let missing = dir.join("missing.wav");
    let rate_7999 = dir.join("rate.wav");
    write_voice(&rate_7999, 7_999);
    for (path, what) in [
        (&missing, "missing"),
        (&empty, "empty"),
        (&truncated, "truncated"),
        (&garbage, "not a WAV"),
        (&header_only, "no samples"),
        (&rate_7999, "7999 Hz"),
    ] {
        let out = bin().arg("analyze").arg(path).output().expect("run");
        assert_eq!(out.status.code(), Some(2), "{what}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
        assert!(err.contains(&*path.to_string_lossy()), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    let out = bin()
        .arg("analyze")
        .arg(&good)
        .args(["-o", "x.txt"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
}
