//! Phoneme-timing readers and WAV I/O against real and hand-made fixtures
//! (`tests/data/formats/README.md` says where each comes from).

use std::path::{Path, PathBuf};

use lipsync::formats::{
    detect_format, parse_phoneme_bytes, parse_phoneme_file, parse_phonemes, read_wav, textgrid,
    write_wav_mono_16, FormatErrorKind, Label, ParseOptions, PhonemeFormat, PhonemeTrack,
};
use lipsync::viseme::Viseme;
use lipsync_testkit::Rng;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/formats")
        .join(name)
}

fn read(name: &str) -> String {
    std::fs::read_to_string(data(name)).expect("fixture")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsync-formats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn auto(text: &str) -> PhonemeTrack {
    parse_phonemes(text, PhonemeFormat::Auto, &ParseOptions::default()).expect("parses")
}

fn symbols(t: &PhonemeTrack) -> Vec<String> {
    t.items
        .iter()
        .map(|i| match &i.label {
            Label::Phoneme { symbol, .. } => symbol.clone(),
            Label::Silence => "_".into(),
            Label::Viseme(v) => v.name().into(),
        })
        .collect()
}

fn phon(symbol: &str, stress: Option<u8>) -> Label {
    Label::Phoneme {
        symbol: symbol.into(),
        stress,
    }
}

fn assert_sorted_and_valid(t: &PhonemeTrack) {
    for w in t.items.windows(2) {
        assert!(w[0].start_s <= w[1].start_s);
    }
    for i in &t.items {
        assert!(i.start_s.is_finite() && i.end_s.is_finite() && i.end_s >= i.start_s);
    }
}

#[test]
fn pocketsphinx_real_alignment() {
    let text = read("hello_world.pocketsphinx.json");
    assert_eq!(detect_format(&text).unwrap(), PhonemeFormat::PocketSphinx);
    let t = auto(&text);
    assert_sorted_and_valid(&t);
    assert_eq!(symbols(&t), ["HH", "AH", "L", "OW", "W", "ER", "L", "D", "_"]);
    assert!((t.items[0].end_s - 0.06).abs() < 1e-9);
    assert!((t.items[8].start_s - 0.69).abs() < 1e-9);
    assert!((t.items[8].end_s - 1.02).abs() < 1e-9);
}

#[test]
fn pocketsphinx_to_textgrid_output_matches_the_json() {
    let json = auto(&read("hello_world.pocketsphinx.json"));
    let grid = auto(&read("hello_world.pocketsphinx.TextGrid"));
    assert_sorted_and_valid(&grid);
    // The TextGrid adds a trailing "" gap interval; otherwise identical.
    let speech = |t: &PhonemeTrack| -> Vec<(String, f64, f64)> {
        t.items
            .iter()
            .filter_map(|i| match &i.label {
                Label::Phoneme { symbol, .. } => Some((symbol.clone(), i.start_s, i.end_s)),
                _ => None,
            })
            .collect()
    };
    let (a, b) = (speech(&json), speech(&grid));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        assert!((x.1 - y.1).abs() < 1e-6 && (x.2 - y.2).abs() < 1e-6);
    }
    assert_eq!(grid.items.last().unwrap().label, Label::Silence);
    let names = textgrid::tier_names(&read("hello_world.pocketsphinx.TextGrid")).unwrap();
    assert_eq!(names, ["words", "phones"]);
}

#[test]
fn pocketsphinx_several_utterances() {
    let one = read("hello_world.pocketsphinx.json");
    let shifted = one.replace("\"b\":0.", "\"b\":5.");
    let t = auto(&format!("{}\n{}\n", one.trim(), shifted.trim()));
    assert_eq!(t.len(), 18);
    assert_sorted_and_valid(&t);
    assert!(t.items[9].start_s >= 5.0);
}

#[test]
fn textgrid_long_and_short_forms_agree() {
    let long = auto(&read("mfa_long.TextGrid"));
    let short = auto(&read("mfa_short.TextGrid"));
    assert_eq!(long, short);
    assert_eq!(symbols(&long), ["_", "k", "ɪ", "d", "z", "ɑː", "ɹ", "_"]);
    // The words tier, with its escaped quote, by name override.
    let opts = ParseOptions {
        tier: Some("WORDS".into()),
        ..ParseOptions::default()
    };
    let words = parse_phonemes(&read("mfa_long.TextGrid"), PhonemeFormat::TextGrid, &opts).unwrap();
    assert_eq!(words.items[2].label, phon("say \"are\"", None));
    let by_index = ParseOptions {
        tier: Some("#1".into()),
        ..ParseOptions::default()
    };
    let w2 = parse_phonemes(&read("mfa_short.TextGrid"), PhonemeFormat::Auto, &by_index).unwrap();
    assert_eq!(words, w2);
}

#[test]
fn textgrid_speaker_tiers_points_and_maus_pause() {
    let text = read("maus_speakers.TextGrid");
    let t = auto(&text);
    assert_eq!(symbols(&t), ["h", "aI", "_"]);
    let opts = ParseOptions {
        tier: Some("events".into()),
        ..ParseOptions::default()
    };
    let e = parse_phonemes(&text, PhonemeFormat::Auto, &opts).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::NoPhoneTier);
    assert!(e.message().contains("point tier"), "{e}");
}

#[test]
fn textgrid_missing_phone_tier_lists_tiers() {
    let text = read("mfa_long.TextGrid").replace("\"phones\"", "\"segs\"");
    let e = parse_phonemes(&text, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::NoPhoneTier);
    assert!(e.message().contains("\"words\", \"segs\""), "{e}");
}

#[test]
fn textgrid_utf16_with_bom_from_file() {
    let text = read("mfa_long.TextGrid");
    for (name, little) in [("le.TextGrid", true), ("be.TextGrid", false)] {
        let mut bytes = if little {
            vec![0xFF, 0xFE]
        } else {
            vec![0xFE, 0xFF]
        };
        for u in text.encode_utf16() {
            bytes.extend_from_slice(&if little { u.to_le_bytes() } else { u.to_be_bytes() });
        }
        let p = tmp(name);
        std::fs::write(&p, &bytes).unwrap();
        let t = parse_phoneme_file(&p, PhonemeFormat::Auto, &ParseOptions::default()).unwrap();
        assert_eq!(symbols(&t), ["_", "k", "ɪ", "d", "z", "ɑː", "ɹ", "_"]);
    }
    // UTF-8 with BOM, through the byte entry point.
    let mut bytes = vec![0xEF, 0xBB, 0xBF];
    bytes.extend_from_slice(text.as_bytes());
    let t = parse_phoneme_bytes(&bytes, PhonemeFormat::Auto, &ParseOptions::default()).unwrap();
    assert_eq!(t.len(), 8);
}

#[test]
fn textgrid_errors_have_lines() {
    let text = read("mfa_long.TextGrid");
    let bad = text.replace("xmax = 0.27 ", "xmax = 0.1 ");
    let e = parse_phonemes(&bad, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert!(e.message().contains("before xmin"), "{e}");
    assert_eq!(e.line(), Some(46));
    let bad = text.replace("text = \"d\" ", "text = \"d ");
    let e = parse_phonemes(&bad, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert!(e.line().is_some(), "{e}");
    let bad = text.replace("xmin = 0.18 ", "xmin = \"x\" ");
    let e = parse_phonemes(&bad, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert!(e.message().contains("expected tier 2 interval 3 xmin"), "{e}");
    assert_eq!(e.line(), Some(46));
    let e = parse_phonemes(
        "File type = \"ooBinaryFile\"",
        PhonemeFormat::TextGrid,
        &ParseOptions::default(),
    )
    .unwrap_err();
    assert!(e.message().contains("binary"), "{e}");
    assert!(parse_phonemes("", PhonemeFormat::TextGrid, &ParseOptions::default()).is_err());
}

#[test]
fn polly_marks() {
    let text = read("hello.polly.marks");
    assert_eq!(detect_format(&text).unwrap(), PhonemeFormat::Polly);
    let t = auto(&text);
    let got: Vec<Label> = t.items.iter().map(|i| i.label.clone()).collect();
    let want = [
        Viseme::Gk,
        Viseme::Ehh,
        Viseme::Ttt,
        Viseme::Ohh,
        Viseme::Uuu,
        Viseme::Rest,
    ];
    assert_eq!(got, want.map(Label::Viseme));
    assert!((t.items[0].start_s - 0.006).abs() < 1e-12);
    assert!((t.items[0].end_s - 0.073).abs() < 1e-12);
    let last = t.items.last().unwrap();
    assert!((last.duration_s() - ParseOptions::DEFAULT_POLLY_LAST_S).abs() < 1e-12);
    let opts = ParseOptions {
        polly_last_duration_s: 0.5,
        ..ParseOptions::default()
    };
    let t = parse_phonemes(&text, PhonemeFormat::Polly, &opts).unwrap();
    assert!((t.items.last().unwrap().end_s - 1.06).abs() < 1e-12);
    let bad = format!("{text}{{\"time\":600,\"type\":\"viseme\",\"value\":\"x\"}}\n");
    let e = parse_phonemes(&bad, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert_eq!(e.line(), Some(9));
    let bad = text.replace("{\"time\":6,\"type\":\"word\"", "[\"time\",6");
    let e = parse_phonemes(&bad, PhonemeFormat::Polly, &ParseOptions::default()).unwrap_err();
    assert_eq!(e.line(), Some(2));
}

#[test]
fn tsv_and_csv() {
    let t = auto(&read("kids.tsv"));
    assert_eq!(
        t.items.iter().map(|i| i.label.clone()).collect::<Vec<_>>(),
        [
            Label::Silence,
            phon("K", None),
            phon("IH", Some(1)),
            phon("D", None),
            phon("Z", None)
        ]
    );
    let t = auto(&read("kids.csv"));
    assert_eq!(symbols(&t), ["_", "k", "I"]);
    // Unsorted input comes out sorted.
    let t = auto("0.2\t0.3\tB\n0.0\t0.1\tA\n");
    assert_eq!(symbols(&t), ["A", "B"]);
}

#[test]
fn tsv_errors_name_line_and_problem() {
    let cases = [
        ("0\t0.1\tA\n0.1\t0.2\n", 2, "columns"),
        ("0\t0.1\tA\tx\n", 1, "stress"),
        ("# c\n0\tNaN\tA\n", 2, "not finite"),
        ("0\t0.1\tA\n\n0.5\tabc\tB\n", 3, "not a number"),
        ("0.5\t0.4\tA\n", 1, "before start_s"),
        ("0,1,A,1,extra\n", 1, "columns"),
    ];
    for (text, line, what) in cases {
        let e = parse_phonemes(text, PhonemeFormat::Tsv, &ParseOptions::default()).unwrap_err();
        assert_eq!(e.line(), Some(line), "{text:?}: {e}");
        assert!(e.message().contains(what), "{text:?}: {e}");
        assert!(e.to_string().starts_with(&format!("line {line}: ")), "{e}");
    }
    assert!(auto("").is_empty());
    assert!(auto("# only a comment\n\n").is_empty());
}

#[test]
fn file_errors_name_the_path() {
    let missing = data("does-not-exist.TextGrid");
    let e = parse_phoneme_file(&missing, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::Io);
    assert!(e.to_string().contains("does-not-exist.TextGrid"), "{e}");
    let p = tmp("latin1.tsv");
    std::fs::write(&p, b"0\t0.1\tA\n0.1\t0.2\t\xe9\n").unwrap();
    let e = parse_phoneme_file(&p, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::NotText);
    assert_eq!(e.line(), Some(2));
    assert!(e.to_string().contains("latin1.tsv:2: not UTF-8 text"), "{e}");
    let p = tmp("bad.tsv");
    std::fs::write(&p, "0\t0.1\tA\n0.1\n").unwrap();
    let e = parse_phoneme_file(&p, PhonemeFormat::Auto, &ParseOptions::default()).unwrap_err();
    assert!(e.to_string().contains("bad.tsv:2: "), "{e}");
}

#[test]
fn no_input_panics() {
    let formats = [
        PhonemeFormat::Auto,
        PhonemeFormat::TextGrid,
        PhonemeFormat::PocketSphinx,
        PhonemeFormat::Polly,
        PhonemeFormat::Tsv,
    ];
    let opts = ParseOptions::default();
    let fixtures = [
        "hello_world.pocketsphinx.json",
        "hello_world.pocketsphinx.TextGrid",
        "mfa_long.TextGrid",
        "mfa_short.TextGrid",
        "maus_speakers.TextGrid",
        "hello.polly.marks",
        "kids.tsv",
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for name in fixtures {
        let text = read(name);
        let bytes = text.as_bytes();
        // Every truncation point.
        for cut in (0..=text.len()).filter(|&c| text.is_char_boundary(c)) {
            for f in formats {
                let _ = parse_phonemes(&text[..cut], f, &opts);
            }
        }
        // Random byte flips, through the byte entry point (invalid UTF-8 included).
        for _ in 0..300 {
            let mut b = bytes.to_vec();
            for _ in 0..1 + rng.next_u64() % 4 {
                let i = (rng.next_u64() % b.len() as u64) as usize;
                b[i] = (rng.next_u64() & 0xFF) as u8;
            }
            for f in formats {
                if let Ok(t) = parse_phoneme_bytes(&b, f, &opts) {
                    assert_sorted_and_valid(&t);
                }
            }
        }
    }
    // Garbage, deep nesting, huge lines.
    let garbage: Vec<u8> = (0..4096).map(|_| (rng.next_u64() & 0xFF) as u8).collect();
    let deep = format!("{}{}", "{\"w\":[".repeat(5000), "]}".repeat(5000));
    let huge = format!("0\t1\t{}\n", "A".repeat(1 << 20));
    let huge_grid = format!("File type = \"ooTextFile\"\n{}", "9".repeat(1 << 16));
    for f in formats {
        let _ = parse_phoneme_bytes(&garbage, f, &opts);
        let _ = parse_phonemes(&deep, f, &opts);
        let _ = parse_phonemes(&huge, f, &opts);
        let _ = parse_phonemes(&huge_grid, f, &opts);
        let _ = parse_phonemes("{\"w\":5}", f, &opts);
        let _ = parse_phonemes("File type = \"ooTextFile\"\n\"TextGrid\" 0 1 1e300", f, &opts);
    }
}

#[test]
fn wav_round_trip_and_mono() {
    let p = tmp("tone.wav");
    let samples: Vec<f32> = (0..1600).map(|i| (i as f32 * 0.05).sin() * 0.5).collect();
    write_wav_mono_16(&p, 16000, &samples).unwrap();
    let a = read_wav(&p).unwrap();
    assert_eq!((a.sample_rate, a.channels, a.frames()), (16000, 1, 1600));
    assert!((a.duration_s() - 0.1).abs() < 1e-9);
    for (x, y) in samples.iter().zip(&a.samples) {
        assert!((x - y).abs() < 1e-4);
    }
    assert_eq!(a.to_mono(), a.samples);

    // Stereo 24-bit and float.
    let spec = |bits, fmt| hound::WavSpec {
        channels: 2,
        sample_rate: 8000,
        bits_per_sample: bits,
        sample_format: fmt,
    };
    let p24 = tmp("s24.wav");
    let mut w = hound::WavWriter::create(&p24, spec(24, hound::SampleFormat::Int)).unwrap();
    for s in [-8_388_608i32, 8_388_607, 4_194_304, 0] {
        w.write_sample(s).unwrap();
    }
    w.finalize().unwrap();
    let a = read_wav(&p24).unwrap();
    assert_eq!(a.channels, 2);
    assert_eq!(a.samples[0], -1.0);
    assert!(a.samples.iter().all(|s| (-1.0..1.0).contains(s)));
    let m = a.to_mono();
    assert_eq!(m.len(), 2);
    assert!((m[0] - 0.0).abs() < 1e-6 && (m[1] - 0.25).abs() < 1e-6);

    let pf = tmp("f32.wav");
    let mut w = hound::WavWriter::create(&pf, spec(32, hound::SampleFormat::Float)).unwrap();
    for s in [0.5f32, -0.25, f32::NAN, 1.0] {
        w.write_sample(s).unwrap();
    }
    w.finalize().unwrap();
    let a = read_wav(&pf).unwrap();
    assert_eq!(a.samples, [0.5, -0.25, 0.0, 1.0]);
}

#[test]
fn wav_errors_are_clear() {
    let e = read_wav(tmp("missing.wav")).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::Io);
    assert!(e.to_string().contains("missing.wav"), "{e}");

    let empty = tmp("empty.wav");
    std::fs::write(&empty, b"").unwrap();
    assert!(read_wav(&empty).unwrap_err().message().contains("empty"));

    let text = tmp("text.wav");
    std::fs::write(&text, b"this is not a wav file at all, just text\n").unwrap();
    let e = read_wav(&text).unwrap_err();
    assert!(e.message().contains("not a valid WAV"), "{e}");

    let good = tmp("good.wav");
    write_wav_mono_16(&good, 16000, &[0.1; 1000]).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let head = tmp("head.wav");
    std::fs::write(&head, &bytes[..20]).unwrap();
    let e = read_wav(&head).unwrap_err();
    assert!(e.message().contains("truncated WAV header"), "{e}");

    // Lying header: the data chunk claims 2000 bytes, the file holds 600.
    let cut = tmp("cut.wav");
    std::fs::write(&cut, &bytes[..44 + 600]).unwrap();
    let e = read_wav(&cut).unwrap_err();
    assert!(e.message().contains("declares 1000 samples"), "{e}");
    assert!(e.message().contains("after 300"), "{e}");
    assert!(e.to_string().contains("cut.wav"), "{e}");

    // A data size near 4 GiB must not reserve 4 GiB.
    let mut lie = bytes.clone();
    lie[40..44].copy_from_slice(&0xFFFF_FFFEu32.to_le_bytes());
    let p = tmp("lie.wav");
    std::fs::write(&p, &lie).unwrap();
    assert!(read_wav(&p).is_err());

    assert!(write_wav_mono_16(tmp("zero.wav"), 0, &[0.0]).is_err());
    assert!(write_wav_mono_16(Path::new("/nonexistent-dir/x.wav"), 8000, &[0.0]).is_err());
}

#[test]
fn wav_header_fuzz_never_panics() {
    let good = tmp("fuzz-src.wav");
    write_wav_mono_16(&good, 16000, &[0.25; 64]).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let mut rng = Rng(42);
    let p = tmp("fuzz.wav");
    for _ in 0..400 {
        let mut b = bytes.clone();
        for _ in 0..1 + rng.next_u64() % 3 {
            let i = (rng.next_u64() % 44) as usize;
            b[i] = (rng.next_u64() & 0xFF) as u8;
        }
        let len = 1 + (rng.next_u64() as usize % b.len());
        std::fs::write(&p, &b[..len]).unwrap();
        if let Ok(a) = read_wav(&p) {
            assert!(a.channels > 0 && a.sample_rate > 0);
            assert_eq!(a.samples.len() % usize::from(a.channels), 0);
        }
    }
}

/// A reader that counts the bytes taken from it.
struct Counting<R> {
    inner: R,
    taken: std::rc::Rc<std::cell::Cell<usize>>,
}

impl<R: std::io::Read> std::io::Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.taken.set(self.taken.get() + n);
        Ok(n)
    }
}

/// `WavStream` streams: a block of samples costs about a block of the file, not the file, and
/// its blocks, in mono or interleaved, equal `read_wav`'s samples.
#[test]
fn wav_stream_reads_only_what_it_is_asked_for() {
    let p = tmp("stream.wav");
    let samples: Vec<f32> = (0..160_000).map(|i| (i as f32 * 0.01).sin() * 0.5).collect();
    write_wav_mono_16(&p, 16000, &samples).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let taken = std::rc::Rc::new(std::cell::Cell::new(0));
    let reader = Counting {
        inner: std::io::Cursor::new(bytes.clone()),
        taken: taken.clone(),
    };
    let mut stream = lipsync::formats::WavStream::from_reader(reader, None).unwrap();
    assert_eq!(stream.declared_frames(), 160_000);
    let mut block = vec![0.0f32; 1000];
    assert_eq!(stream.read_mono(&mut block).unwrap(), 1000);
    assert!(
        taken.get() <= 44 + 2 * 1000 + 8192,
        "read {} bytes of {} for 1000 samples",
        taken.get(),
        bytes.len()
    );
    let whole = read_wav(&p).unwrap().samples;
    let mut streamed = block.clone();
    loop {
        let n = stream.read_mono(&mut block).unwrap();
        if n == 0 {
            break;
        }
        streamed.extend_from_slice(&block[..n]);
    }
    assert_eq!(streamed, whole);
    assert_eq!(taken.get(), bytes.len());
    // Stereo: read_mono averages each frame; read gives whole frames only.
    let mut st = write_stereo(&tmp("stereo.wav"));
    let mut three = [0.0f32; 3];
    assert_eq!(
        st.read(&mut three).unwrap(),
        2,
        "one whole stereo frame fits in 3"
    );
    let mut mono = [0.0f32; 4];
    assert_eq!(st.read_mono(&mut mono).unwrap(), 3, "the remaining three frames");
    assert!((mono[0] - 0.5 * (0.25 + -0.25)).abs() < 1e-4);
}

fn write_stereo(p: &Path) -> lipsync::formats::WavStream {
    let spec = hound::WavSpec {
        channels: 2,
        sample_rate: 8000,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(p, spec).unwrap();
    for _ in 0..4 {
        w.write_sample(8192i16).unwrap();
        w.write_sample(-8192i16).unwrap();
    }
    w.finalize().unwrap();
    lipsync::formats::WavStream::open(p).unwrap()
}

#[test]
fn a_file_with_more_intervals_than_the_bound_is_refused_at_the_first_one_over() {
    use lipsync::formats::MAX_PHONEME_INTERVALS;
    let options = ParseOptions::default();
    let tsv = "0 0 a\n".repeat(MAX_PHONEME_INTERVALS + 1);
    let e = parse_phonemes(&tsv, PhonemeFormat::Tsv, &options).unwrap_err();
    assert_eq!(e.kind(), FormatErrorKind::Syntax, "{e}");
    assert_eq!(e.line(), Some(MAX_PHONEME_INTERVALS + 1), "{e}");
    assert!(e.to_string().contains("intervals"), "{e}");
    // Exactly the bound is still read.
    let at_bound = &tsv[..tsv.len() - "0 0 a\n".len()];
    let track = parse_phonemes(at_bound, PhonemeFormat::Tsv, &options).unwrap();
    assert_eq!(track.len(), MAX_PHONEME_INTERVALS);
    // Polly marks and PocketSphinx phones have the same bound.
    let polly = "{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"}\n".repeat(MAX_PHONEME_INTERVALS + 1);
    let e = parse_phonemes(&polly, PhonemeFormat::Polly, &options).unwrap_err();
    assert!(e.to_string().contains("intervals"), "{e}");
    let phones = "{\"b\":0.0,\"d\":0.1,\"t\":\"AH\"},".repeat(MAX_PHONEME_INTERVALS + 1);
    let ps = format!(
        "{{\"b\":0.0,\"d\":1.0,\"t\":\"x\",\"w\":[{{\"b\":0.0,\"d\":1.0,\"t\":\"x\",\"w\":[{}]}}]}}",
        phones.trim_end_matches(',')
    );
    let e = parse_phonemes(&ps, PhonemeFormat::PocketSphinx, &options).unwrap_err();
    assert!(e.to_string().contains("intervals"), "{e}");
}
