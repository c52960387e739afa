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
