//! Bad files: empty, truncated, binary garbage, the wrong encoding, a huge line, a TextGrid
//! without the tier, JSON of the wrong shape, a WAV whose header lies. Each goes through the
//! parsers directly (an error naming the problem, never a panic) and through the CLI (exit
//! status 2 and one stderr line naming the file).
//!
//! `cargo test --release --test bad_input_files`

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use lipsync::formats::{
    decode_text, parse_phoneme_bytes, parse_phoneme_file, parse_phonemes, read_wav, FormatErrorKind,
    ParseOptions, PhonemeFormat,
};
use lipsync::rig::Rig;
use lipsync::stream::{Session, SessionConfig};

const FORMATS: [PhonemeFormat; 5] = [
    PhonemeFormat::Auto,
    PhonemeFormat::TextGrid,
    PhonemeFormat::PocketSphinx,
    PhonemeFormat::Polly,
    PhonemeFormat::Tsv,
];

fn fixture(name: &str) -> PathBuf {
    lipsync_testkit::harness::root().join("tests/data").join(name)
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsync-bad-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

fn bake(wav: &Path, phonemes: &Path, extra: &[&str]) -> Output {
    let out = tmp(&format!(
        "{}.csv",
        phonemes.file_name().unwrap_or_default().to_string_lossy()
    ));
    Command::new(env!("CARGO_BIN_EXE_lipsync"))
        .arg("bake")
        .arg(wav)
        .arg("--phonemes")
        .arg(phonemes)
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .expect("run lipsync")
}

fn analyze(wav: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lipsync"))
        .arg("analyze")
        .arg(wav)
        .arg("-o")
        .arg(tmp("frames.csv"))
        .output()
        .expect("run lipsync")
}

/// Exit 2, one stderr line `lipsync: …` naming `file` (and `needle`, if any).
fn assert_one_line_error(o: &Output, file: &Path, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    let name = file.file_name().unwrap_or_default().to_string_lossy();
    assert_eq!(o.status.code(), Some(2), "{name}: {err}");
    assert_eq!(err.lines().count(), 1, "{name}: one line: {err}");
    assert!(err.starts_with("lipsync: "), "{err}");
    assert!(err.contains(&*name), "names {name}: {err}");
    assert!(err.contains(needle), "{name}: wants {needle:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Every format on `bytes`: Ok or an error, never a panic; the error message is non-empty.
fn parse_every_way(bytes: &[u8]) -> Vec<Result<usize, String>> {
    FORMATS
        .iter()
        .map(|&f| {
            parse_phoneme_bytes(bytes, f, &ParseOptions::default())
                .map(|t| {
                    for i in &t.items {
                        assert!(i.end_s >= i.start_s, "{f:?}: {i:?}");
                    }
                    t.len()
                })
                .map_err(|e| {
                    assert!(!e.message().is_empty());
                    e.to_string()
                })
        })
        .collect()
}

fn speech_wav() -> PathBuf {
    fixture("speech/kids_door.wav")
}

fn garbage(n: usize, seed: u64) -> Vec<u8> {
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 32) as u8
        })
        .collect()
}

#[test]
fn empty_files() {
    for (f, r) in FORMATS.iter().zip(parse_every_way(b"")) {
        match f {
            PhonemeFormat::TextGrid => assert!(r.is_err(), "TextGrid needs its header"),
            _ => assert_eq!(r, Ok(0), "{f:?}: documented as an empty track"),
        }
    }
    // An empty TSV is an empty track (documented): the bake succeeds with the mouth at rest.
    let p = write("empty.tsv", b"");
    let o = bake(&speech_wav(), &p, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(tmp("empty.tsv.csv")).expect("csv");
    for row in csv.lines().skip(1) {
        for w in row.split(',').skip(1) {
            let w: f32 = w.parse().expect("number");
            assert!((0.0..=1.0).contains(&w), "{row}");
        }
    }
    let p = write("empty.TextGrid", b"");
    assert_one_line_error(
        &bake(&speech_wav(), &p, &["--phoneme-format", "textgrid"]),
        &p,
        "",
    );
    let w = write("empty.wav", b"");
    let err = read_wav(&w).expect_err("empty");
    assert!(err.to_string().contains("empty"), "{err}");
    assert_one_line_error(&analyze(&w), &w, "empty");
    assert_one_line_error(&bake(&w, &fixture("speech/kids_door.tsv"), &[]), &w, "empty");
}

#[test]
fn truncated_phoneme_files() {
    for name in [
        "formats/mfa_long.TextGrid",
        "formats/mfa_short.TextGrid",
        "formats/hello_world.pocketsphinx.json",
        "formats/hello.polly.marks",
        "formats/kids.tsv",
    ] {
        let full = std::fs::read(fixture(name)).expect("fixture");
        // Every cut point for the small fixtures would be slow through the CLI; parse each
        // directly and send a few through the CLI.
        for cut in 0..full.len() {
            parse_every_way(&full[..cut]);
        }
        let cut = full.len() * 2 / 3;
        let file = format!("truncated_{}", name.replace('/', "_"));
        let p = write(&file, &full[..cut]);
        let o = bake(&speech_wav(), &p, &[]);
        if o.status.code() != Some(0) {
            assert_one_line_error(&o, &p, "");
        }
    }
    // A TextGrid cut mid-interval is an error with a line, not a short track.
    let tg = std::fs::read_to_string(fixture("formats/mfa_long.TextGrid")).expect("fixture");
    let cut = &tg[..tg.find("intervals [3]").expect("interval") + 5];
    let err = parse_phonemes(cut, PhonemeFormat::TextGrid, &ParseOptions::default()).expect_err("cut");
    assert!(err.line().is_some(), "{err}");
}

#[test]
fn binary_garbage() {
    for seed in 1..200u64 {
        let g = garbage(((seed * 37) % 3000) as usize, seed);
        parse_every_way(&g);
    }
    // Garbage with a plausible start.
    for prefix in [
        &b"File type = \"ooTextFile\"\n"[..],
        b"{\"w\":",
        b"{\"type\":",
        b"0\t1\t",
    ] {
        for seed in 1..50u64 {
            let mut g = prefix.to_vec();
            g.extend(garbage(500, seed));
            parse_every_way(&g);
        }
    }
    let p = write("garbage.TextGrid", &garbage(4096, 99));
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "");
    let w = write("garbage.wav", &garbage(4096, 98));
    assert_one_line_error(&analyze(&w), &w, "not");
    // A phoneme file given as the WAV and vice versa.
    let tsv = fixture("speech/kids_door.tsv");
    assert_one_line_error(&bake(&tsv, &tsv, &[]), &tsv, "");
    let wav = speech_wav();
    assert_one_line_error(&bake(&wav, &wav, &[]), &wav, "");
}

#[test]
fn wrong_encodings() {
    // Latin-1 "é" in a TSV: not UTF-8, with the line.
    let latin1 = b"0.0\t0.1\tsil\n0.1\t0.2\tk\n0.2\t0.3\t\xe9\n";
    let err = decode_text(latin1).expect_err("latin-1");
    assert_eq!(err.kind(), FormatErrorKind::NotText);
    assert_eq!(err.line(), Some(3));
    let p = write("latin1.tsv", latin1);
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "UTF-8");
    // UTF-16 LE with a BOM is fine (Praat writes it); an odd byte count is not.
    let tg = std::fs::read_to_string(fixture("formats/mfa_long.TextGrid")).expect("fixture");
    let mut le = vec![0xFF, 0xFE];
    le.extend(tg.encode_utf16().flat_map(u16::to_le_bytes));
    assert!(parse_phoneme_bytes(&le, PhonemeFormat::Auto, &ParseOptions::default()).is_ok());
    le.push(b'x');
    let p = write("odd_utf16.TextGrid", &le);
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "UTF-16");
    // UTF-16 with an unpaired surrogate.
    let bad = [0xFF, 0xFE, 0x41, 0x00, 0x00, 0xD8, 0x41, 0x00];
    assert_eq!(
        decode_text(&bad).expect_err("surrogate").kind(),
        FormatErrorKind::NotText
    );
    // UTF-32 LE: NUL-heavy; whatever it decodes to, it is no phoneme file.
    let mut u32le = vec![0xFF, 0xFE, 0, 0];
    u32le.extend("0.0\t0.1\ta\n".chars().flat_map(|c| (c as u32).to_le_bytes()));
    parse_every_way(&u32le);
    let p = write("utf32.tsv", &u32le);
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "");
    // NUL bytes inside UTF-8.
    parse_every_way(b"0.0\t0.1\ta\0b\n\0\0\0\n");
}

#[test]
fn a_huge_line() {
    // 16 MiB without a newline, in every format's clothing.
    let big = "a".repeat(16 << 20);
    for text in [
        big.clone(),
        format!("0.0\t0.1\t{big}\n"),
        format!("{{\"type\":\"viseme\",\"time\":0,\"value\":\"{big}\"}}"),
        format!("{{\"b\":0,\"d\":1,\"w\":[{{\"b\":0,\"d\":1,\"t\":\"{big}\"}}]}}"),
        format!("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n{big}"),
    ] {
        let start = std::time::Instant::now();
        parse_every_way(text.as_bytes());
        assert!(start.elapsed().as_secs() < 20, "linear, not quadratic");
    }
    let p = write("huge_line.tsv", format!("0.0\t0.1\t{big}\n").as_bytes());
    let o = bake(&speech_wav(), &p, &[]);
    assert_one_line_error(&o, &p, "");
    assert!(
        o.stderr.len() < 2000,
        "the message is short, not the 16 MiB symbol"
    );
    // Deep nesting in JSON: serde's recursion limit, not a stack overflow.
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    for text in [format!("{{\"w\":{deep}}}"), format!("{{\"type\":{deep}}}")] {
        parse_every_way(text.as_bytes());
    }
    assert!(Rig::from_json(&format!("{{\"map\":{deep}}}")).is_err());
    assert!(Session::from_json(&format!("{{\"rig\":{deep}}}")).is_err());
}

#[test]
fn a_textgrid_without_the_tier() {
    let tg = std::fs::read_to_string(fixture("formats/mfa_long.TextGrid")).expect("fixture");
    let opts = ParseOptions {
        tier: Some("nosuchtier".into()),
        ..ParseOptions::default()
    };
    let err = parse_phonemes(&tg, PhonemeFormat::TextGrid, &opts).expect_err("no tier");
    assert_eq!(err.kind(), FormatErrorKind::NoPhoneTier);
    assert!(err.message().contains("nosuchtier"), "{err}");
    for tier in ["0", "#99", "", "-1"] {
        let opts = ParseOptions {
            tier: Some(tier.into()),
            ..ParseOptions::default()
        };
        assert!(
            parse_phonemes(&tg, PhonemeFormat::TextGrid, &opts).is_err(),
            "tier {tier:?}"
        );
    }
    let p = write("tiers.TextGrid", tg.as_bytes());
    assert_one_line_error(
        &bake(&speech_wav(), &p, &["--tier", "nosuchtier"]),
        &p,
        "nosuchtier",
    );
    // Only a words tier: no phone tier by default.
    let words_only = tg[..tg.find("    item [2]:").expect("item 2")].replace("size = 2", "size = 1");
    let err = parse_phonemes(&words_only, PhonemeFormat::TextGrid, &ParseOptions::default())
        .expect_err("words only");
    assert_eq!(err.kind(), FormatErrorKind::NoPhoneTier, "{err}");
    let p = write("words_only.TextGrid", words_only.as_bytes());
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "tier");
    // A header that claims more tiers than it has.
    let lying = tg.replace("size = 2", "size = 2000000000");
    assert!(parse_phonemes(&lying, PhonemeFormat::TextGrid, &ParseOptions::default()).is_err());
    let lying = tg.replace("intervals: size = 4", "intervals: size = 4000000000");
    assert!(parse_phonemes(&lying, PhonemeFormat::TextGrid, &ParseOptions::default()).is_err());
}

#[test]
fn json_of_the_wrong_shape() {
    let shapes = [
        "[]",
        "[{\"b\":0}]",
        "{\"w\": 5}",
        "{\"w\": [5]}",
        "{\"w\": [{\"b\": \"zero\", \"d\": 1, \"t\": \"a\"}]}",
        "{\"b\": 0, \"d\": -1, \"w\": [{\"b\": 0, \"d\": -1, \"t\": \"AH\"}]}",
        "{\"b\": 1e400, \"d\": 1, \"w\": []}",
        "{\"type\": 5, \"time\": 0, \"value\": \"p\"}",
        "{\"type\": \"viseme\", \"time\": -5, \"value\": \"p\"}",
        "{\"type\": \"viseme\", \"time\": 1e300, \"value\": \"p\"}",
        "{\"type\": \"viseme\", \"time\": 0, \"value\": null}",
        "{\"type\": \"viseme\", \"time\": 0, \"value\": \"p\"}\n[1]",
        "{\"type\": \"viseme\"}",
        "{\"x\": 1}",
        "null",
        "\"text\"",
        "{}",
    ];
    for s in shapes {
        parse_every_way(s.as_bytes());
    }
    let p = write(
        "shape.json",
        b"{\"w\": [{\"b\": \"zero\", \"d\": 1, \"t\": \"a\"}]}",
    );
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "");
    let p = write(
        "shape.marks",
        b"{\"type\": \"viseme\", \"time\": -5, \"value\": \"p\"}\n",
    );
    assert_one_line_error(&bake(&speech_wav(), &p, &[]), &p, "");
    // Rig JSON of the wrong shape: errors naming the JSON path.
    let rigs = [
        ("[]", ""),
        ("{\"channels\": \"jawOpen\"}", "channels"),
        ("{\"channels\": [\"a\"], \"map\": {\"AAA\": \"a\"}}", "map.AAA"),
        (
            "{\"channels\": [\"a\"], \"map\": {\"AAA\": [[\"a\", 2]]}}",
            "map.AAA",
        ),
        ("{\"channels\": [\"a\"], \"map\": {\"AAA\": [[\"a\", NaN]]}}", ""),
        ("{\"channels\": [\"a\"], \"map\": {\"ZZZ\": [[\"a\", 1]]}}", "ZZZ"),
        ("{\"channels\": [], \"map\": {}}", ""),
        ("{\"channels\": [\"a\"], \"map\": {\"AAA\": [[\"b\", 1]]}}", "b"),
    ];
    for (json, at) in rigs {
        let err = Rig::from_json(json).expect_err(json);
        assert!(err.to_string().contains(at), "{json}: {err}");
    }
    let p = write("rig.json", b"{\"channels\": \"jawOpen\"}");
    assert_one_line_error(
        &bake(
            &speech_wav(),
            &fixture("speech/kids_door.tsv"),
            &["--rig", p.to_str().expect("utf-8")],
        ),
        &p,
        "channels",
    );
    // Session configs of the wrong shape.
    for json in [
        "{\"sample_rate\": \"48000\"}",
        "{\"channels\": -1}",
        "{\"rig\": 5}",
        "{\"rig\": {\"channels\": 5}}",
        "{\"voice\": {\"low_hz\": \"x\"}}",
        "{\"weights\": [1, 2]}",
        "{\"coarticulation\": null}",
    ] {
        let err = SessionConfig::from_json(json)
            .map_err(|e| e.to_string())
            .and_then(|c| Session::new(&c).map(|_| ()).map_err(|e| e.to_string()))
            .expect_err(json);
        assert!(!err.is_empty());
    }
}

/// A 16-bit mono PCM WAV header: `rate`, `channels`, `bits`, declaring `data_len` bytes.
fn wav_header(rate: u32, channels: u16, bits: u16, format: u16, data_len: u32, riff_len: u32) -> Vec<u8> {
    let block = channels.wrapping_mul(bits / 8);
    let mut h = Vec::new();
    h.extend(b"RIFF");
    h.extend(riff_len.to_le_bytes());
    h.extend(b"WAVEfmt ");
    h.extend(16u32.to_le_bytes());
    h.extend(format.to_le_bytes());
    h.extend(channels.to_le_bytes());
    h.extend(rate.to_le_bytes());
    h.extend(rate.wrapping_mul(u32::from(block)).to_le_bytes());
    h.extend(block.to_le_bytes());
    h.extend(bits.to_le_bytes());
    h.extend(b"data");
    h.extend(data_len.to_le_bytes());
    h
}

fn pcm(n: usize) -> Vec<u8> {
    (0..n)
        .flat_map(|i| (((i as f32 * 0.05).sin() * 8000.0) as i16).to_le_bytes())
        .collect()
}

#[test]
fn wavs_with_lying_headers() {
    let tsv = fixture("speech/kids_door.tsv");
    // The data chunk claims far more than the file holds.
    let mut w = wav_header(16_000, 1, 16, 1, u32::MAX - 100, u32::MAX);
    w.extend(pcm(1000));
    let p = write("lying_data.wav", &w);
    let err = read_wav(&p).expect_err("lying");
    assert!(err.to_string().contains("lying_data.wav"), "{err}");
    assert_one_line_error(&analyze(&p), &p, "");
    assert_one_line_error(&bake(&p, &tsv, &[]), &p, "");
    // Claims 2000 samples, holds 1000: truncated, naming both counts.
    let mut w = wav_header(16_000, 1, 16, 1, 4000, 36 + 4000);
    w.extend(pcm(1000));
    let p = write("short_data.wav", &w);
    let err = read_wav(&p).expect_err("short");
    assert!(
        err.to_string().contains("2000") && err.to_string().contains("1000"),
        "{err}"
    );
    assert_one_line_error(&analyze(&p), &p, "truncated");
    // Header cut short.
    let p = write("cut_header.wav", &wav_header(16_000, 1, 16, 1, 0, 36)[..30]);
    assert_one_line_error(&analyze(&p), &p, "");
    // Nonsense fields.
    let bad = [
        ("rate0.wav", wav_header(0, 1, 16, 1, 2000, 2036)),
        ("channels0.wav", wav_header(16_000, 0, 16, 1, 2000, 2036)),
        ("bits0.wav", wav_header(16_000, 1, 0, 1, 2000, 2036)),
        ("bits64.wav", wav_header(16_000, 1, 64, 1, 2000, 2036)),
        ("float16.wav", wav_header(16_000, 1, 16, 3, 2000, 2036)),
        ("adpcm.wav", wav_header(16_000, 1, 4, 2, 2000, 2036)),
        ("channels300.wav", wav_header(16_000, 300, 16, 1, 2000, 2036)),
    ];
    for (name, mut w) in bad {
        w.extend(pcm(1000));
        let p = write(name, &w);
        // read_wav may accept 300 channels (a valid if odd file); the rest are errors.
        if let Ok(a) = read_wav(&p) {
            assert_eq!(name, "channels300.wav", "{a:?}");
        }
        let o = analyze(&p);
        if o.status.code() != Some(0) {
            assert_one_line_error(&o, &p, "");
        }
        let o = bake(&p, &tsv, &[]);
        if o.status.code() != Some(0) {
            assert_one_line_error(&o, &p, "");
        }
    }
    // Rates the analysis cannot take: refused by the CLI, naming the file and the rate.
    for rate in [1u32, 7_999, 1_000_000_000] {
        let mut w = wav_header(rate, 1, 16, 1, 2000, 2036);
        w.extend(pcm(1000));
        let p = write(&format!("rate{rate}.wav"), &w);
        assert!(read_wav(&p).is_ok(), "the file itself is readable");
        assert_one_line_error(&analyze(&p), &p, &rate.to_string());
        assert_one_line_error(&bake(&p, &tsv, &[]), &p, &rate.to_string());
    }
    // A header with no samples.
    let p = write("nodata.wav", &wav_header(16_000, 1, 16, 1, 0, 36));
    assert_one_line_error(&analyze(&p), &p, "");
}

#[test]
fn missing_files_and_directories() {
    let dir = tmp("a_dir");
    std::fs::create_dir_all(&dir).expect("dir");
    assert!(read_wav(&dir).is_err());
    assert!(parse_phoneme_file(&dir, PhonemeFormat::Auto, &ParseOptions::default()).is_err());
    let missing = tmp("missing.tsv");
    let o = bake(&speech_wav(), &missing, &[]);
    assert_one_line_error(&o, &missing, "");
}

/// Crashes and hangs the fuzzers found (`fuzz/`) stay fixed.
#[test]
fn fuzz_regressions() {
    // fuzz/rig, 2 minutes: a map whose every list is empty loaded as a rig with no entries,
    // which `to_json` wrote as `"map": {}` and `from_json` then refused. Now refused up front.
    for json in [
        r#"{"name":"x","channels":["a","bcbbbbbbbbb"],"map":{"MMM":[]}}"#,
        r#"{"name":"x","channels":["a"],"map":{"AAA":[],"MMM":[],"jaw":[]}}"#,
        r#"{"name":"x","channels":["a","b"],"map":{"AAA":[["a",0.5]],"AAA":[]}}"#,
    ] {
        let err = Rig::from_json(json).expect_err(json);
        assert_eq!(err.at(), "map", "{err}");
        assert!(err.message().contains("empty"), "{err}");
    }
    // Every rig that loads round-trips through `to_json` (the fuzz target's own check).
    for name in Rig::preset_names() {
        let rig = Rig::preset(name).expect("preset");
        let again = Rig::from_json(&rig.to_json()).expect("round-trips");
        assert_eq!(rig.channels(), again.channels(), "{name}");
    }
    let rig =
        Rig::from_json(r#"{"channels":["a","b"],"map":{"AAA":[["a",0.5]],"MMM":[]}}"#).expect("one entry");
    assert!(Rig::from_json(&rig.to_json()).is_ok());
}

/// Runs `cmd`, killing it after `secs` seconds (a reader blocked on a FIFO, or one streaming
/// `/dev/zero` into memory, would otherwise never return): a timeout fails the test.
fn run_bounded(mut cmd: Command, secs: u64) -> Output {
    use std::process::Stdio;
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run lipsync");
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed().as_secs() >= secs {
            let _ = child.kill();
            let o = child.wait_with_output().expect("output");
            panic!(
                "still running after {secs} s (blocked or reading forever): {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

fn lipsync(args: &[&std::ffi::OsStr]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lipsync"));
    c.args(args);
    c
}

fn os(s: &(impl AsRef<std::ffi::OsStr> + ?Sized)) -> &std::ffi::OsStr {
    s.as_ref()
}

/// A FIFO with no writer (opening it for reading would block forever).
#[cfg(unix)]
fn fifo(name: &str) -> PathBuf {
    let p = tmp(name);
    let _ = std::fs::remove_file(&p);
    let ok = Command::new("mkfifo").arg(&p).status().expect("mkfifo").success();
    assert!(ok, "mkfifo {}", p.display());
    p
}

/// Devices, FIFOs and directories as every input the CLI reads: exit 2 with one line naming
/// the file and what it is, at once (never blocking on the FIFO, never reading the device).
#[cfg(unix)]
#[test]
fn special_files_as_inputs_are_refused_by_type() {
    let wav = speech_wav();
    let tsv = fixture("speech/kids_door.tsv");
    let dir = tmp("special_dir");
    std::fs::create_dir_all(&dir).expect("dir");
    let pipe = fifo("special.fifo");
    let out = tmp("special_out.csv");
    let cases: Vec<(PathBuf, &str)> = vec![
        (PathBuf::from("/dev/zero"), "character device"),
        (PathBuf::from("/dev/urandom"), "character device"),
        (pipe.clone(), "FIFO"),
        (dir.clone(), "directory"),
    ];
    for (special, what) in &cases {
        // As the phoneme file, forced to each format and auto-detected.
        for format in ["auto", "tsv", "textgrid", "pocketsphinx"] {
            let o = run_bounded(
                lipsync(&[
                    os("bake"),
                    os(&wav),
                    os("--phonemes"),
                    os(special),
                    os("--phoneme-format"),
                    os(format),
                    os("-o"),
                    os(&out),
                ]),
                20,
            );
            assert_one_line_error(&o, special, what);
        }
        // As the rig table.
        let o = run_bounded(
            lipsync(&[
                os("bake"),
                os(&wav),
                os("--phonemes"),
                os(&tsv),
                os("--rig"),
                os(special),
                os("-o"),
                os(&out),
            ]),
            20,
        );
        assert_one_line_error(&o, special, what);
        // As the WAV, for analyze and bake: the reason, not "empty file".
        let o = run_bounded(lipsync(&[os("analyze"), os(special)]), 20);
        assert_one_line_error(&o, special, what);
        assert!(!String::from_utf8_lossy(&o.stderr).contains("empty"));
        if special != &dir {
            let o = run_bounded(
                lipsync(&[
                    os("bake"),
                    os(special),
                    os("--phonemes"),
                    os(&tsv),
                    os("-o"),
                    os(&out),
                ]),
                20,
            );
            assert_one_line_error(&o, special, what);
        }
        // The readers themselves, by kind.
        let err = read_wav(special).expect_err("special wav");
        assert_eq!(err.kind(), FormatErrorKind::NotAFile, "{err}");
        let err = parse_phoneme_file(special, PhonemeFormat::Auto, &ParseOptions::default())
            .expect_err("special phonemes");
        assert_eq!(err.kind(), FormatErrorKind::NotAFile, "{err}");
    }
    // A batch list that is a FIFO (a `.txt` path).
    let list = fifo("special_list.txt");
    let o = run_bounded(
        lipsync(&[os("bake"), os(&list), os("--out-dir"), os(&tmp("special_batch"))]),
        20,
    );
    assert_one_line_error(&o, &list, "FIFO");
}

/// Phoneme files over 256 MiB and rig tables or batch lists over 16 MiB are refused by
/// size before a byte is read (the files here are sparse: instant, no disk used).
#[test]
fn oversized_inputs_are_refused_by_size() {
    let sparse = |name: &str, len: u64| {
        let p = tmp(name);
        let f = std::fs::File::create(&p).expect("create");
        f.set_len(len).expect("set_len");
        p
    };
    let wav = speech_wav();
    let tsv = fixture("speech/kids_door.tsv");
    let out = tmp("oversized.csv");
    let big = sparse("oversized.tsv", (256 << 20) + 1);
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&wav),
            os("--phonemes"),
            os(&big),
            os("-o"),
            os(&out),
        ]),
        20,
    );
    assert_one_line_error(&o, &big, "too large");
    let err = parse_phoneme_file(&big, PhonemeFormat::Auto, &ParseOptions::default()).expect_err("big");
    assert_eq!(err.kind(), FormatErrorKind::TooLarge, "{err}");
    // Exactly at the bound is read (and is then just a file of NUL bytes).
    let at_bound = lipsync::formats::read_regular_file(&sparse("at_bound.tsv", 4096), 4096);
    assert_eq!(at_bound.map(|b| b.len()).ok(), Some(4096));
    let over = lipsync::formats::read_regular_file(&sparse("over_bound.tsv", 4097), 4096).expect_err("over");
    assert_eq!(over.kind(), FormatErrorKind::TooLarge);
    let rig = sparse("oversized_rig.json", (16 << 20) + 1);
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&wav),
            os("--phonemes"),
            os(&tsv),
            os("--rig"),
            os(&rig),
            os("-o"),
            os(&out),
        ]),
        20,
    );
    assert_one_line_error(&o, &rig, "too large");
    let list = sparse("oversized_list.txt", (16 << 20) + 1);
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&list),
            os("--out-dir"),
            os(&tmp("oversized_batch")),
        ]),
        20,
    );
    assert_one_line_error(&o, &list, "too large");
}

/// A 16 kHz mono 16-bit WAV of `seconds` of silence with a tone burst, written sparse: the
/// header, one second of tone, then zeros the file system does not store.
fn long_wav(name: &str, seconds: u64) -> PathBuf {
    let samples = seconds * 16_000;
    let data = (samples * 2) as u32;
    let p = tmp(name);
    let mut bytes = wav_header(16_000, 1, 16, 1, data, 36 + data);
    bytes.extend(pcm(16_000));
    std::fs::write(&p, &bytes).expect("write");
    let f = std::fs::OpenOptions::new().write(true).open(&p).expect("open");
    f.set_len(44 + u64::from(data)).expect("set_len");
    p
}

/// Under a 200 MB address-space limit, a 64 MB WAV (34 minutes) still analyses and bakes:
/// the reader streams. Reading it whole took 4.3× its size and aborted with "memory
/// allocation of … bytes failed" (exit 134) under such a limit; whatever happens now, it is
/// never an abort.
#[cfg(unix)]
#[test]
fn a_wav_larger_than_the_memory_limit_streams() {
    let wav = long_wav("long.wav", 2048);
    let tsv = write("long.tsv", b"0.1\t0.3\tAA1\n1000.0\t1000.2\tM\n");
    let limited = |args: &[&std::ffi::OsStr]| {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg("ulimit -v 200000 && exec \"$@\"")
            .arg("sh")
            .arg(env!("CARGO_BIN_EXE_lipsync"))
            .args(args);
        run_bounded(c, 300)
    };
    let frames = tmp("long_frames.csv");
    let o = limited(&[os("analyze"), os(&wav), os("-o"), os(&frames)]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = std::fs::read_to_string(&frames).expect("frames").lines().count();
    assert_eq!(rows, 1 + 204_801, "a frame every 10 ms, the header first");
    let baked = tmp("long_baked.csv");
    let o = limited(&[
        os("bake"),
        os(&wav),
        os("--phonemes"),
        os(&tsv),
        os("--fps"),
        os("10"),
        os("-o"),
        os(&baked),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = std::fs::read_to_string(&baked).expect("baked").lines().count();
    assert_eq!(rows, 1 + 20_481, "a frame every 0.1 s to the end");
    let _ = std::fs::remove_file(&wav);
}

/// A WAV whose data ends early is found out at its end, after frames were streamed: the
/// output file is not left behind half-written (and an existing one is kept).
#[test]
fn a_truncated_wav_leaves_no_partial_output() {
    let mut w = wav_header(16_000, 1, 16, 1, 16_000 * 2 * 5, 36 + 16_000 * 2 * 5);
    w.extend(pcm(16_000 * 3));
    let p = write("truncated_5s.wav", &w);
    let out = tmp("truncated_5s.csv");
    std::fs::write(&out, b"keep me").expect("write");
    let o = bake_to(&p, &fixture("speech/kids_door.tsv"), &out);
    assert_one_line_error(&o, &p, "truncated");
    assert_eq!(std::fs::read(&out).expect("kept"), b"keep me");
    let o = run_bounded(lipsync(&[os("analyze"), os(&p), os("-o"), os(&out)]), 60);
    assert_one_line_error(&o, &p, "truncated");
    assert_eq!(std::fs::read(&out).expect("kept"), b"keep me");
}

fn bake_to(wav: &Path, phonemes: &Path, out: &Path) -> Output {
    run_bounded(
        lipsync(&[
            os("bake"),
            os(wav),
            os("--phonemes"),
            os(phonemes),
            os("-o"),
            os(out),
        ]),
        60,
    )
}

/// No output may be an input of the same run: by name, through a hard or symbolic link, in
/// single and batch mode. Each is exit 2 with one line, and the input is untouched.
#[test]
fn outputs_never_overwrite_inputs() {
    let dir = tmp("same_dir");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let wav = dir.join("a.wav");
    std::fs::copy(speech_wav(), &wav).expect("wav");
    let csv = dir.join("a.csv");
    let phonemes = std::fs::read(fixture("speech/kids_door.tsv")).expect("tsv");
    std::fs::write(&csv, &phonemes).expect("csv");
    // Single mode: -o is the phoneme file.
    let o = bake_to(&wav, &csv, &csv);
    assert_one_line_error(&o, &csv, "input");
    assert_eq!(
        std::fs::read(&csv).expect("csv"),
        phonemes,
        "the phonemes survive"
    );
    // Through a hard link and a symbolic link.
    let hard = dir.join("hard.csv");
    std::fs::hard_link(&csv, &hard).expect("hard link");
    assert_one_line_error(&bake_to(&wav, &csv, &hard), &hard, "same file");
    #[cfg(unix)]
    {
        let soft = dir.join("soft.csv");
        std::os::unix::fs::symlink(&csv, &soft).expect("symlink");
        assert_one_line_error(&bake_to(&wav, &csv, &soft), &soft, "same file");
        let soft_wav = dir.join("soft_wav.csv");
        std::os::unix::fs::symlink(&wav, &soft_wav).expect("symlink");
        let o = run_bounded(lipsync(&[os("analyze"), os(&wav), os("-o"), os(&soft_wav)]), 60);
        assert_one_line_error(&o, &soft_wav, "same file");
        std::fs::remove_file(&soft).expect("rm");
        std::fs::remove_file(&soft_wav).expect("rm");
    }
    std::fs::remove_file(&hard).expect("rm");
    // --plot and --html over an input.
    let png = dir.join("a.png");
    std::fs::write(&png, b"not a plot").expect("png");
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&wav),
            os("--phonemes"),
            os(&png),
            os("--phoneme-format"),
            os("tsv"),
            os("--plot"),
            os(&png),
        ]),
        60,
    );
    assert_one_line_error(&o, &png, "input");
    assert_eq!(std::fs::read(&png).expect("png"), b"not a plot");
    std::fs::remove_file(&png).expect("rm");
    // Batch mode: --out-dir is the input folder, and a.csv is a.wav's phoneme file.
    let o = run_bounded(lipsync(&[os("bake"), os(&dir), os("--out-dir"), os(&dir)]), 60);
    assert_one_line_error(&o, &csv, "input");
    assert_eq!(
        std::fs::read(&csv).expect("csv"),
        phonemes,
        "the phonemes survive"
    );
    // With JSON output there is no clash: the batch bakes.
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&dir),
            os("--out-dir"),
            os(&dir),
            os("--format"),
            os("json"),
        ]),
        60,
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("a.json").is_file());
    assert_eq!(std::fs::read(&csv).expect("csv"), phonemes);
}

/// A `.json` or `.TextGrid` that fails to parse reports that format's error, not a TSV
/// column count.
#[test]
fn json_and_textgrid_errors_are_their_format_s() {
    let wav = speech_wav();
    for (name, body, needle) in [
        ("array.json", &b"[1, 2, 3]"[..], "JSON object"),
        ("broken.json", b"{\"b\": 0, \"d\": ", "JSON"),
        ("numbers.json", b"0.0 0.1 AA", "JSON"),
        ("broken.marks", b"[{\"time\": 0}]", "JSON object"),
        (
            "header.TextGrid",
            b"File typ = \"ooTextFile\"\nxmin = 0\n",
            "TextGrid",
        ),
        ("words.TextGrid", b"just some words\n", "TextGrid"),
    ] {
        let p = write(name, body);
        let o = bake(&wav, &p, &[]);
        assert_one_line_error(&o, &p, needle);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("columns"), "{name}: {err}");
    }
    // Forced TSV still reads a TSV named .json (the flag wins over the extension).
    let p = write("tsv_named.json", b"0.0\t0.2\tAA1\n");
    let o = bake(&wav, &p, &["--phoneme-format", "tsv"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A plot that cannot be written is one clean line: the operating system's reason, not the
/// image encoder's `Debug` form.
#[test]
fn plot_write_errors_are_one_clean_line() {
    let png = tmp("no_such_dir").join("deeper").join("x.png");
    let o = run_bounded(
        lipsync(&[
            os("bake"),
            os(&speech_wav()),
            os("--phonemes"),
            os(&fixture("speech/kids_door.tsv")),
            os("--plot"),
            os(&png),
        ]),
        60,
    );
    assert_one_line_error(&o, &png, "No such file or directory");
    let err = String::from_utf8_lossy(&o.stderr);
    for debug in ["ImageError", "IoError", "Os {", "kind:"] {
        assert!(!err.contains(debug), "{err}");
    }
}
