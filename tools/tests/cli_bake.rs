//! `lipsync bake`: CSV and JSON output, `--plot`, batch mode over a directory and a list, and
//! one-line errors with exit status 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use lipsync::rig::Rig;

const FPS: f64 = 60.0;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lipsync"))
}

fn data(name: &str) -> PathBuf {
    lipsync_testkit::harness::root()
        .join("tests/data/speech")
        .join(name)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsync-cli-bake-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin().arg("bake").args(args).output().expect("run lipsync")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn duration_s(wav: &Path) -> f64 {
    lipsync::formats::read_wav(wav).expect("wav").duration_s()
}

/// `lipsync bake WAV --phonemes PHONEMES -o OUT EXTRA…`.
fn bake_with(wav: &Path, phonemes: &Path, out: &Path, extra: &[&std::ffi::OsStr]) -> Output {
    let mut args = vec![wav.as_os_str(), "--phonemes".as_ref(), phonemes.as_os_str()];
    args.extend(["-o".as_ref(), out.as_os_str()]);
    args.extend(extra);
    run(&args)
}

/// Bakes kids_door to `out` with extra arguments; asserts success.
fn bake_kids(out: &Path, extra: &[&str]) {
    let extra: Vec<&std::ffi::OsStr> = extra.iter().map(std::ffi::OsStr::new).collect();
    let o = bake_with(&data("kids_door.wav"), &data("kids_door.tsv"), out, &extra);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn csv_has_the_rig_channels_and_one_row_per_frame() {
    let dir = temp_dir("csv");
    let csv = dir.join("out.csv");
    bake_kids(&csv, &["--rig", "arkit"]);
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let arkit = Rig::preset("arkit").expect("arkit");
    assert_eq!(arkit.channel_count(), 52);
    assert_eq!(header[0], "time_s");
    assert_eq!(&header[1..], arkit.channels());
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().expect("number")).collect())
        .collect();
    let expected = (duration_s(&data("kids_door.wav")) * FPS).floor() as usize + 1;
    assert_eq!(rows.len(), expected);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 53);
        assert!((row[0] - i as f64 / FPS).abs() < 1e-6, "row {i}: t = {}", row[0]);
        assert!(row[1..].iter().all(|w| (0.0..=1.0).contains(w)), "row {i}");
    }
    let jaw = 1 + arkit.channel_index("jawOpen").expect("jawOpen");
    assert!(rows.iter().any(|r| r[jaw] > 0.3), "the jaw never opens");
}

#[test]
fn json_has_fps_channels_and_frames() {
    let dir = temp_dir("json");
    let json = dir.join("out.json");
    bake_kids(&json, &["--rig", "paper", "--fps", "30"]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    assert_eq!(doc["fps"].as_f64(), Some(30.0));
    let channels = doc["channels"].as_array().expect("channels");
    let paper = Rig::preset("paper").expect("paper");
    assert_eq!(channels.len(), paper.channel_count());
    assert_eq!(channels[1].as_str(), Some("AAA"));
    let frames = doc["frames"].as_array().expect("frames");
    let expected = (duration_s(&data("kids_door.wav")) * 30.0).floor() as usize + 1;
    assert_eq!(frames.len(), expected);
    for f in frames {
        let f = f.as_array().expect("row");
        assert_eq!(f.len(), channels.len());
        assert!(f
            .iter()
            .all(|w| w.as_f64().is_some_and(|w| (0.0..=1.0).contains(&w))));
    }
}

#[test]
fn plot_writes_a_png_and_options_run() {
    let dir = temp_dir("plot");
    let csv = dir.join("out.csv");
    let png = dir.join("curves.png");
    let png_arg = png.to_str().expect("utf-8 temp path");
    bake_kids(
        &csv,
        &[
            "--plot",
            png_arg,
            "--stats",
            "clip",
            "--voice",
            "male",
            "--influence",
            "vv=0.5,cc=0.1",
            "--fast-speech",
            "always",
            "--alphabet",
            "ipa",
        ],
    );
    let bytes = std::fs::read(&png).expect("png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        bytes.len() > 5_000 && bytes.len() < 150_000,
        "{} bytes",
        bytes.len()
    );
    // `--plot` without a path writes beside the output.
    let json = dir.join("beside.json");
    bake_kids(&json, &["--plot"]);
    let beside = std::fs::read(dir.join("beside.png")).expect("beside.png");
    assert_eq!(&beside[..4], b"\x89PNG");
}

#[test]
fn stats_clip_differs_from_running() {
    let dir = temp_dir("stats");
    let (a, b) = (dir.join("running.csv"), dir.join("clip.csv"));
    bake_kids(&a, &["--stats", "running"]);
    bake_kids(&b, &["--stats", "clip"]);
    let (a, b) = (
        std::fs::read_to_string(a).expect("a"),
        std::fs::read_to_string(b).expect("b"),
    );
    assert_eq!(a.lines().count(), b.lines().count());
    assert_ne!(a, b, "whole-clip statistics should change some weights");
}

fn copy(from: &str, to: &Path) {
    std::fs::copy(data(from), to).expect("copy");
}

#[test]
fn batch_over_a_directory_reports_the_bad_file_and_bakes_the_rest() {
    let dir = temp_dir("batch");
    let input = dir.join("in");
    std::fs::create_dir_all(&input).expect("in");
    copy("kids_door.wav", &input.join("a.wav"));
    copy("kids_door.tsv", &input.join("a.tsv"));
    copy("quickstart.wav", &input.join("b.wav"));
    copy("quickstart.tsv", &input.join("b.tsv"));
    copy("sweep_1.wav", &input.join("c.wav"));
    std::fs::write(input.join("c.tsv"), "%% not a phoneme file\n0.1 0.2 garbage\n").expect("bad tsv");
    let out = dir.join("out");
    let o = run(&[
        input.as_os_str(),
        "--out-dir".as_ref(),
        out.as_os_str(),
        "--plot".as_ref(),
        "--jobs".as_ref(),
        "2".as_ref(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("baked 2 of 3 files (1 failed)"), "{err}");
    let failure: Vec<&str> = err.lines().filter(|l| l.starts_with("lipsync: ")).collect();
    assert_eq!(failure.len(), 1, "{err}");
    assert!(
        failure[0].contains("c.tsv:1:"),
        "the failure names the file and line: {err}"
    );
    for name in ["a.csv", "a.png", "b.csv", "b.png"] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    assert!(!out.join("c.csv").exists());
    let a = std::fs::read_to_string(out.join("a.csv")).expect("a.csv");
    let rows = (duration_s(&input.join("a.wav")) * FPS).floor() as usize + 1;
    assert_eq!(a.lines().count(), rows + 1);
}

#[test]
fn batch_over_a_list_writes_json() {
    let dir = temp_dir("list");
    copy("kids_door.wav", &dir.join("k.wav"));
    copy("kids_door.tsv", &dir.join("k.tsv"));
    copy("sweep_2.wav", &dir.join("s.wav"));
    copy("sweep_2.tsv", &dir.join("s.tsv"));
    let list = dir.join("list.txt");
    std::fs::write(&list, "# two clips\nk.wav\n\ns.wav\n").expect("list");
    let out = dir.join("out");
    let o = run(&[
        list.as_os_str(),
        "--out-dir".as_ref(),
        out.as_os_str(),
        "--format".as_ref(),
        "json".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("baked 2 of 2 files (0 failed)"));
    assert!(out.join("k.json").is_file() && out.join("s.json").is_file());
}

/// Asserts exit status 2 and a single stderr line `lipsync: …` containing `needle`.
fn assert_one_line_error(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("lipsync: ") && err.contains(needle), "{err}");
}

#[test]
fn errors_are_one_line_naming_the_file() {
    let dir = temp_dir("errors");
    let out = dir.join("out.csv");
    let wav = data("kids_door.wav");
    let tsv = data("kids_door.tsv");

    let missing = dir.join("missing.wav");
    let o = bake_with(&missing, &tsv, &out, &[]);
    assert_one_line_error(&o, "missing.wav");

    let rig = dir.join("rig.json");
    std::fs::write(&rig, "{\"name\": \"x\", \"channels\": [}").expect("rig");
    let o = bake_with(&wav, &tsv, &out, &["--rig".as_ref(), rig.as_os_str()]);
    assert_one_line_error(&o, "rig.json");

    let unknown = dir.join("unknown.tsv");
    std::fs::write(&unknown, "0.0\t0.5\tQQQ\n0.5\t1.0\tk\n").expect("tsv");
    let o = bake_with(&wav, &unknown, &out, &[]);
    assert_one_line_error(&o, "unknown.tsv");
    assert!(stderr(&o).contains("QQQ"));
    // Read as rest instead: a warning, and the bake goes on.
    let o = bake_with(&wav, &unknown, &out, &["--unknown".as_ref(), "rest".as_ref()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning"));

    let malformed = dir.join("malformed.tsv");
    std::fs::write(&malformed, "0.0\t0.5\tk\n0.5\tabc\tt\n").expect("tsv");
    let o = bake_with(&wav, &malformed, &out, &[]);
    assert_one_line_error(&o, "malformed.tsv:2:");

    let not_wav = dir.join("text.wav");
    std::fs::write(&not_wav, "hello").expect("text");
    let o = bake_with(&not_wav, &tsv, &out, &[]);
    assert_one_line_error(&o, "text.wav");

    let o = bake_with(&wav, &tsv, Path::new("x.txt"), &[]);
    assert_one_line_error(&o, "x.txt");

    let o = bake_with(&wav, &tsv, &out, &["--influence".as_ref(), "vv=2".as_ref()]);
    assert_one_line_error(&o, "influence");

    // Batch mode without --out-dir is a usage error.
    let o = run(&[dir.as_os_str()]);
    assert_one_line_error(&o, "--out-dir");
}

#[test]
fn csv_quotes_channel_names_with_commas_and_quotes() {
    let dir = temp_dir("csv-quoting");
    let rig = dir.join("rig.json");
    std::fs::write(
        &rig,
        r#"{"channels": ["jaw, open", "say \"ah\"", "plain"],
            "map": {"AAA": [["say \"ah\"", 1.0]], "MMM": [["plain", 1.0]], "jaw": [["jaw, open", 1.0]]}}"#,
    )
    .expect("rig");
    let csv = dir.join("out.csv");
    bake_kids(&csv, &["--rig", rig.to_str().expect("utf-8 path")]);
    let text = std::fs::read_to_string(&csv).expect("csv");
    // RFC 4180: a field with a comma or a quote is quoted, and its quotes doubled.
    assert_eq!(
        text.lines().next(),
        Some(r#"time_s,"jaw, open","say ""ah""",plain"#),
        "header as written"
    );
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_string)
        .collect();
    assert_eq!(header, ["time_s", "jaw, open", "say \"ah\"", "plain"]);
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
    let frames = (duration_s(&data("kids_door.wav")) * FPS).floor() as usize + 1;
    assert_eq!(rows.len(), frames);
    assert!(
        rows.iter().all(|r| r.len() == 4),
        "every row has the header's four fields"
    );
    // The jaw opens somewhere in speech: the quoted column carries the weights.
    let jaw_max = rows
        .iter()
        .map(|r| r[1].parse::<f32>().expect("weight"))
        .fold(0.0f32, f32::max);
    assert!(jaw_max > 0.3, "jaw column peaks at {jaw_max}");
}

/// Bakes `wav` with the timing file `fixture` of `tests/data/formats` to JSON (paper rig,
/// 100 fps), `format` forced or auto-detected when `None`; returns the frames.
fn bake_timing(name: &str, fixture: &str, format: Option<&str>) -> Vec<Vec<f64>> {
    let dir = temp_dir(name);
    let json = dir.join("out.json");
    let wav = data("kids_door.wav");
    let timing = lipsync_testkit::harness::root()
        .join("tests/data/formats")
        .join(fixture);
    let mut args: Vec<&std::ffi::OsStr> = vec![wav.as_os_str(), "--phonemes".as_ref(), timing.as_os_str()];
    if let Some(f) = format {
        args.extend(["--phoneme-format", f].map(std::ffi::OsStr::new));
    }
    args.extend(["--rig", "paper", "--fps", "100", "-o"].map(std::ffi::OsStr::new));
    args.push(json.as_os_str());
    let o = run(&args);
    assert!(o.status.success(), "{fixture} as {format:?}: {}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    doc["frames"]
        .as_array()
        .expect("frames")
        .iter()
        .map(|f| {
            f.as_array()
                .expect("row")
                .iter()
                .map(|w| w.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

/// The strongest non-rest weight of the frames in `[from_s, to_s]` at 100 fps.
fn peak_viseme(frames: &[Vec<f64>], from_s: f64, to_s: f64) -> f64 {
    let (a, b) = ((from_s * 100.0) as usize, (to_s * 100.0) as usize);
    frames[a..=b.min(frames.len() - 1)]
        .iter()
        .flat_map(|f| f[1..].iter().copied())
        .fold(0.0, f64::max)
}

#[test]
fn tts_timing_formats_bake_from_the_cli_forced_or_detected() {
    // (fixture, --phoneme-format, a span inside the first word, a span of the pause after it)
    let cases = [
        ("hello_world.azure.json", "azure", (0.12, 0.2), (0.0, 0.03)),
        ("halt.elevenlabs.json", "elevenlabs", (0.1, 0.25), (1.45, 1.5)),
        ("halt.openai.words.json", "words", (0.2, 0.45), (0.6, 0.65)),
    ];
    for (fixture, format, word, pause) in cases {
        let forced = bake_timing(&format!("timing-{format}"), fixture, Some(format));
        let detected = bake_timing(&format!("timing-{format}-auto"), fixture, None);
        assert_eq!(forced, detected, "{fixture}: auto-detection picks {format}");
        let speaking = peak_viseme(&forced, word.0, word.1);
        let resting = peak_viseme(&forced, pause.0, pause.1);
        assert!(
            speaking > 0.2,
            "{fixture}: the first word moves the mouth ({speaking})"
        );
        assert!(
            resting < speaking * 0.5,
            "{fixture}: the pause rests ({resting} vs {speaking} in the word)"
        );
    }
}

#[test]
fn a_timing_file_in_the_wrong_format_is_a_one_line_error() {
    let dir = temp_dir("timing-wrong");
    let out = dir.join("out.csv");
    let wav = data("kids_door.wav");
    let words = lipsync_testkit::harness::root().join("tests/data/formats/halt.openai.words.json");
    let o = run(&[
        wav.as_os_str(),
        "--phonemes".as_ref(),
        words.as_os_str(),
        "--phoneme-format".as_ref(),
        "azure".as_ref(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    assert_one_line_error(&o, "halt.openai.words.json");
    assert!(!out.exists(), "no output after an error");
}
