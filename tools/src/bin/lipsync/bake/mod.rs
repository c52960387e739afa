//! `lipsync bake IN.wav --phonemes FILE -o OUT.csv|OUT.json [--plot [OUT.png]] [--html
//! [OUT.html]] [options]`, and batch mode `lipsync bake DIR|LIST.txt --out-dir OUT [--format
//! csv|json] [--plot] [--html]`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use lipsync::analysis::VoiceProfile;
use lipsync::bake::{bake_streaming, BakeError, BakeOptions, BakeSummary, Baked, BakedFrame, StatsSource};
use lipsync::coarticulation::{FastSpeech, Influence};
use lipsync::formats::{parse_phoneme_file, Label, ParseOptions, PhonemeFormat, PhonemeTrack, WavStream};
use lipsync::phoneme::{Alphabet, UnknownPolicy};
use lipsync::rig::{Rig, SOURCE_COUNT};

use crate::align::{text_arg, track_for_text};
use crate::files::{load_rig, write_atomically, Inputs, MAX_HTML_WAV_BYTES};
use crate::CliError;

mod batch;
mod output;

use batch::batch;
use output::{write_html, write_plot, FrameWriter};

/// Mono samples read from a WAV per block.
const BLOCK: usize = 1 << 15;

/// Arguments of `lipsync bake`.
#[derive(Args, Debug)]
pub struct BakeArgs {
    /// A WAV file; or, for batch mode, a directory of WAV files or a LIST.txt of WAV paths (one
    /// per line, relative to the list's folder; blank lines and `#` comments skipped).
    input: PathBuf,
    /// The phoneme timing file of a single WAV (batch mode finds `X.TextGrid`, `X.json`,
    /// `X.tsv`, `X.csv`, `X.marks` or `X.txt` beside each `X.wav`).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["text", "text_file"])]
    phonemes: Option<PathBuf>,
    /// Instead of a phoneme file: the text the WAV speaks, aligned to it first (`lipsync
    /// align`; needs the `pocketsphinx` build feature). Batch mode aligns an `X.txt` of text
    /// beside `X.wav` the same way.
    #[arg(long, value_name = "TEXT", conflicts_with = "text_file")]
    text: Option<String>,
    /// Instead of a phoneme file: a UTF-8 file holding the text the WAV speaks.
    #[arg(long, value_name = "FILE")]
    text_file: Option<PathBuf>,
    /// Phoneme file format: aligners' (textgrid, pocketsphinx, tsv) or TTS services' timing
    /// events (polly speech marks, azure viseme events, elevenlabs character alignments,
    /// words: word timestamps); auto detects it from the content.
    #[arg(long, value_name = "FORMAT", default_value = "auto",
          value_parser = ["auto", "textgrid", "pocketsphinx", "polly", "tsv", "azure", "elevenlabs", "words"])]
    phoneme_format: String,
    /// TextGrid tier holding the phones (name or 1-based index); default: the phone tier.
    #[arg(long, value_name = "NAME")]
    tier: Option<String>,
    /// Phoneme alphabet.
    #[arg(long, default_value = "auto", value_parser = ["auto", "arpabet", "sampa", "ipa"])]
    alphabet: String,
    /// What an unknown phoneme symbol (or, for word timings, a word without a pronunciation)
    /// does: fail, or read it as rest (with a warning).
    #[arg(long, default_value = "error", value_parser = ["error", "rest"])]
    unknown: String,
    /// Rig: a preset (paper, arkit, oculus, vrm, rhubarb) or a JSON retarget table.
    #[arg(long, value_name = "RIG", default_value = "arkit")]
    rig: String,
    /// Output frames per second.
    #[arg(long, default_value_t = 60.0)]
    fps: f64,
    /// Voice profile that seeds the running statistics.
    #[arg(long, default_value = "auto", value_parser = ["auto", "male", "female", "child"])]
    voice: String,
    /// Influence coefficients for fast speech, any subset of `vv=0.8,vc=0.4,cc=0.2,cv=0.4`.
    #[arg(long, value_name = "PAIRS")]
    influence: Option<String>,
    /// When the influence coefficients apply: where speech is fast, everywhere, or never.
    #[arg(long, default_value = "auto", value_parser = ["auto", "always", "never"])]
    fast_speech: String,
    /// Statistics for the expressive weights: running (live-capable) or whole-clip (the paper).
    #[arg(long, default_value = "running", value_parser = ["running", "clip"])]
    stats: String,
    /// Output file (single WAV): OUT.csv or OUT.json, by extension.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// Also draw the viseme curves as a PNG: to the path given, or (without one) beside the
    /// output with a `.png` extension; in batch mode, `OUT/X.png` for each file.
    #[arg(long, value_name = "OUT.png", num_args = 0..=1)]
    plot: Option<Option<PathBuf>>,
    /// Also write a self-contained browser preview (audio embedded, nothing loaded from the
    /// network): a player, the curves, and a 2D mouth in sync with playback. To the path
    /// given, or (without one) beside the output with a `.html` extension; in batch mode,
    /// `OUT/X.html` for each file.
    #[arg(long, value_name = "OUT.html", num_args = 0..=1)]
    html: Option<Option<PathBuf>>,
    /// Batch mode: the folder for the outputs (`OUT/X.csv` or `OUT/X.json`).
    #[arg(long, value_name = "OUT")]
    out_dir: Option<PathBuf>,
    /// Batch mode: output format.
    #[arg(long, value_parser = ["csv", "json"])]
    format: Option<String>,
    /// Batch mode: parallel jobs (default: one per core).
    #[arg(short, long, value_name = "N")]
    jobs: Option<usize>,
}

/// Everything a bake needs besides its files; shared by single and batch mode.
struct Job {
    options: BakeOptions,
    parse: ParseOptions,
    format: PhonemeFormat,
    rig: Rig,
    /// The rig table's file, when `--rig` named one (an input: never overwritten).
    rig_file: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum OutFormat {
    Csv,
    Json,
}

/// Runs the subcommand; the exit status is 0, 1 (batch: some files failed) or 2.
pub fn run(args: &BakeArgs) -> Result<ExitCode, CliError> {
    let job = job(args)?;
    if args.input.is_dir() || is_list(&args.input) {
        return batch(args, &job);
    }
    if args.out_dir.is_some() || args.format.is_some() || args.jobs.is_some() {
        return Err(CliError::plain(
            "--out-dir, --format and --jobs are for batch mode (a directory or a LIST.txt)",
        ));
    }
    let phonemes = match (&args.phonemes, text_arg(args.text.as_ref(), args.text_file.as_ref())?) {
        (Some(p), _) => Phonemes::File(p.clone()),
        (None, Some((text, origin))) => Phonemes::Text { text, origin },
        (None, None) => {
            return Err(CliError::plain(
                "--phonemes FILE (or --text, --text-file) is required with a single WAV file (or give a directory)",
            ))
        }
    };
    let phonemes = &phonemes;
    let plot = match &args.plot {
        None => None,
        Some(Some(p)) => Some(p.clone()),
        Some(None) => match &args.output {
            Some(out) => Some(out.with_extension("png")),
            None => return Err(CliError::plain("--plot without a path needs -o OUT")),
        },
    };
    let html = match &args.html {
        None => None,
        Some(Some(p)) => Some(p.clone()),
        Some(None) => match &args.output {
            Some(out) => Some(out.with_extension("html")),
            None => return Err(CliError::plain("--html without a path needs -o OUT")),
        },
    };
    let out = match &args.output {
        Some(out) => Some((out, out_format(out)?)),
        None if plot.is_some() || html.is_some() => None,
        None => {
            return Err(CliError::plain(
                "give -o OUT.csv|OUT.json (and/or --plot OUT.png, --html OUT.html)",
            ))
        }
    };
    if let Some(p) = &plot {
        if !has_extension(p, "png") {
            return Err(CliError::at(p, "a plot must be written to a .png file"));
        }
    }
    if let Some(p) = &html {
        if !(has_extension(p, "html") || has_extension(p, "htm")) {
            return Err(CliError::at(p, "a preview must be written to a .html file"));
        }
    }
    let mut inputs = Inputs::default();
    inputs.add(&args.input);
    inputs.add(phonemes.path());
    if let Some(rig) = &job.rig_file {
        inputs.add(rig);
    }
    for out in out
        .iter()
        .map(|(o, _)| o.as_path())
        .chain(plot.as_deref())
        .chain(html.as_deref())
    {
        inputs.check_output(out)?;
    }
    if html.is_some() {
        check_html_size(&args.input)?;
    }
    let keep = plot.is_some() || html.is_some();
    let baked = bake_file(
        &args.input,
        phonemes,
        &job,
        out.map(|(o, f)| (o.as_path(), f)),
        keep,
    )?;
    if baked.unknown_symbols > 0 {
        eprintln!(
            "lipsync: {}: warning: {} unknown phoneme symbol(s) read as rest",
            phonemes.path().display(),
            baked.unknown_symbols
        );
    }
    if let Some(p) = plot {
        write_plot(&baked, &p, &args.input)?;
    }
    if let Some(p) = html {
        write_html(&baked, &p, &args.input)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Refuses, before the bake, a WAV too large for `--html` to embed.
fn check_html_size(wav: &Path) -> Result<(), CliError> {
    match std::fs::metadata(wav) {
        Ok(m) if m.len() > MAX_HTML_WAV_BYTES => Err(CliError::at(
            wav,
            format!(
                "too large to embed in an HTML preview: {} bytes, over the limit of {} MiB \
                 (bake it without --html)",
                m.len(),
                MAX_HTML_WAV_BYTES >> 20
            ),
        )),
        _ => Ok(()),
    }
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

fn is_list(path: &Path) -> bool {
    has_extension(path, "txt") || has_extension(path, "list")
}

fn out_format(out: &Path) -> Result<OutFormat, CliError> {
    if has_extension(out, "csv") {
        Ok(OutFormat::Csv)
    } else if has_extension(out, "json") {
        Ok(OutFormat::Json)
    } else {
        Err(CliError::at(out, "output must end in .csv or .json"))
    }
}

/// Checks and builds every option once, before any file is read.
fn job(args: &BakeArgs) -> Result<Job, CliError> {
    let mut options = BakeOptions::default();
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 1000.0) {
        return Err(CliError::plain(format!(
            "--fps {} must be within (0, 1000]",
            args.fps
        )));
    }
    options.fps = args.fps;
    options.alphabet = match args.alphabet.as_str() {
        "auto" => None,
        name => Some(
            Alphabet::from_name(name).ok_or_else(|| CliError::plain(format!("unknown alphabet '{name}'")))?,
        ),
    };
    options.unknown = match args.unknown.as_str() {
        "rest" => UnknownPolicy::Rest,
        _ => UnknownPolicy::Error,
    };
    options.stats = match args.stats.as_str() {
        "clip" => StatsSource::Clip,
        _ => StatsSource::Running,
    };
    options.analyzer.stats.voice = VoiceProfile::from_name(&args.voice)
        .ok_or_else(|| CliError::plain(format!("unknown voice '{}'", args.voice)))?;
    let co = &mut options.model.coarticulation;
    if let Some(text) = &args.influence {
        co.influence = Influence::parse(text).map_err(|e| CliError::plain(format!("--influence: {e}")))?;
    }
    co.fast_speech = match args.fast_speech.as_str() {
        "always" => FastSpeech::Always,
        "never" => FastSpeech::Never,
        _ => FastSpeech::Auto,
    };
    options
        .model
        .validate()
        .map_err(|e| CliError::plain(e.to_string()))?;
    let format = PhonemeFormat::from_name(&args.phoneme_format)
        .ok_or_else(|| CliError::plain(format!("unknown phoneme format '{}'", args.phoneme_format)))?;
    if matches!(
        format,
        PhonemeFormat::Azure | PhonemeFormat::ElevenLabs | PhonemeFormat::Words
    ) && !matches!(options.alphabet, None | Some(Alphabet::Arpabet))
    {
        return Err(CliError::plain(format!(
            "--phoneme-format {} gives ARPAbet phonemes: leave --alphabet auto (or arpabet)",
            format.name()
        )));
    }
    let parse = ParseOptions {
        tier: args.tier.clone(),
        pronouncer: pronouncer(),
        unpronounced: options.unknown,
        ..ParseOptions::default()
    };
    let (rig, rig_file) = load_rig(&args.rig)?;
    Ok(Job {
        options,
        parse,
        format,
        rig,
        rig_file,
    })
}

/// The pronouncer that turns the words of `--phoneme-format elevenlabs|words` into phonemes.
///
/// The library's built-in grapheme-to-phoneme ([`lipsync::g2p::Pronouncer::builtin`]), which
/// loads its dictionary on the first word; warns once when there is no dictionary and every
/// word is read by letter-to-sound rules.
fn pronouncer() -> Option<lipsync::formats::SharedPronouncer> {
    Some(lipsync::formats::SharedPronouncer::new(CliPronouncer(
        std::sync::Once::new(),
    )))
}

struct CliPronouncer(std::sync::Once);

impl lipsync::formats::Pronounce for CliPronouncer {
    fn pronounce_token(&self, token: &str) -> Vec<String> {
        let (pronouncer, dictionary) = lipsync::g2p::Pronouncer::builtin();
        self.0.call_once(|| {
            if let Err(e) = dictionary {
                eprintln!("lipsync: warning: {e}; words are read by letter-to-sound rules only (set LIPSYNC_CMUDICT)");
            }
        });
        pronouncer.pronounce_token(token)
    }
}

/// A bake's failure: the bake's own (mapped to the file at fault afterwards) or the CLI's.
enum Fail {
    Bake(BakeError),
    Cli(CliError),
}

impl From<BakeError> for Fail {
    fn from(e: BakeError) -> Self {
        Fail::Bake(e)
    }
}

impl From<CliError> for Fail {
    fn from(e: CliError) -> Self {
        Fail::Cli(e)
    }
}

/// Reads, parses and bakes one WAV with its phoneme file, streaming the WAV (twice for
/// `--stats clip`) and the frames into `out`; errors name the file at fault. The frames are
/// also kept, and returned, when `keep` is set (for a plot or a preview): only then does
/// memory grow with the clip's length.
fn bake_file(
    wav: &Path,
    phonemes: &Phonemes,
    job: &Job,
    out: Option<(&Path, OutFormat)>,
    keep: bool,
) -> Result<Baked, CliError> {
    let stream = WavStream::open(wav).map_err(|e| CliError::plain(e.to_string()))?;
    if stream.declared_frames() == 0 {
        return Err(CliError::at(wav, "the WAV file holds no audio samples"));
    }
    let rate = stream.sample_rate();
    let track = match phonemes {
        Phonemes::File(p) => {
            parse_phoneme_file(p, job.format, &job.parse).map_err(|e| CliError::plain(e.to_string()))?
        }
        Phonemes::Text { text, origin } => track_for_text(wav, text, origin)?,
    };
    let phonemes = phonemes.path();
    for w in &track.unpronounced {
        // `--unknown rest`: the word's span is rest; say so, as for an unknown symbol.
        eprintln!(
            "lipsync: {}:{}: warning: no pronunciation for {:?}, read as rest ({:.3}–{:.3} s)",
            phonemes.display(),
            w.line,
            w.word,
            w.start_s,
            w.end_s
        );
    }
    if track.items.iter().all(|i| i.label.is_silence()) {
        // Valid, but almost certainly not what was meant: the mouth will stay at rest.
        eprintln!(
            "lipsync: {}: warning: no phonemes (the output is all rest)",
            phonemes.display()
        );
    }
    let mut opened = Some(stream);
    let mut buf = vec![0.0f32; BLOCK];
    let mut clip = |feed: &mut dyn FnMut(&[f32]) -> Result<(), Fail>| -> Result<(), Fail> {
        let mut stream = match opened.take() {
            Some(s) => s,
            None => WavStream::open(wav).map_err(|e| CliError::plain(e.to_string()))?,
        };
        loop {
            let n = stream
                .read_mono(&mut buf)
                .map_err(|e| CliError::plain(e.to_string()))?;
            if n == 0 {
                return Ok(());
            }
            feed(&buf[..n])?;
        }
    };
    let (mut frames, mut sources) = (Vec::new(), Vec::<[f32; SOURCE_COUNT]>::new());
    let mut run = |mut writer: Option<&mut FrameWriter<'_>>| {
        bake_streaming(
            rate,
            &mut clip,
            &track,
            &job.rig,
            &job.options,
            |frame: BakedFrame<'_>| -> Result<(), Fail> {
                if let Some(w) = writer.as_deref_mut() {
                    w.frame(&frame)?;
                }
                if keep {
                    frames.push(frame.weights.to_vec());
                    sources.push(*frame.sources);
                }
                Ok(())
            },
        )
        .map_err(|e| match e {
            Fail::Cli(e) => e,
            Fail::Bake(BakeError::Phoneme(p)) => {
                CliError::at(phonemes, format!("{p}{}", symbol_time(&track, p.position())))
            }
            Fail::Bake(BakeError::Analyzer(a)) => CliError::at(wav, a.to_string()),
            Fail::Bake(other) => CliError::plain(other.to_string()),
        })
    };
    let summary: BakeSummary = match out {
        Some((path, format)) => {
            let mut summary = None;
            write_atomically(path, |w| {
                let mut writer = FrameWriter::new(w, path, format, &job.rig, job.options.fps)?;
                summary = Some(run(Some(&mut writer))?);
                writer.finish()
            })?;
            summary.ok_or_else(|| CliError::plain("the bake produced nothing"))?
        }
        None => run(None)?,
    };
    Ok(Baked::from_summary(summary, frames, sources))
}

/// ", at START–END s" for the `position`-th phoneme symbol of the track (0-based).
fn symbol_time(track: &PhonemeTrack, position: usize) -> String {
    track
        .items
        .iter()
        .filter(|i| matches!(i.label, Label::Phoneme { .. }))
        .nth(position)
        .map(|i| format!(", at {:.3}–{:.3} s", i.start_s, i.end_s))
        .unwrap_or_default()
}

/// What a bake takes its phonemes from: a timing file, or text to align to the WAV.
enum Phonemes {
    File(PathBuf),
    /// The text, and where it came from (a file, or `--text`) for messages.
    Text {
        text: String,
        origin: PathBuf,
    },
}

impl Phonemes {
    /// The file the phonemes come from (or `--text`).
    fn path(&self) -> &Path {
        match self {
            Phonemes::File(p) => p,
            Phonemes::Text { origin, .. } => origin,
        }
    }
}
