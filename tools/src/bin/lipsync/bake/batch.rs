//! Batch mode: every WAV of a directory or a list file, each with the phoneme file (or text)
//! found beside it, baked in parallel into `--out-dir`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::output::{write_html, write_plot};
use super::{bake_file, has_extension, is_list, BakeArgs, Job, OutFormat, Phonemes};
use crate::align::{batch_text, is_text_file};
use crate::files::{read_bounded, Inputs, MAX_SMALL_FILE_BYTES};
use crate::CliError;

/// Phoneme files looked for beside each WAV in batch mode, in this order.
const PHONEME_EXTENSIONS: [&str; 6] = ["TextGrid", "json", "tsv", "csv", "marks", "txt"];

/// The WAV files of a directory (sorted) or of a list file.
fn batch_inputs(input: &Path) -> Result<Vec<PathBuf>, CliError> {
    if input.is_dir() {
        let entries =
            std::fs::read_dir(input).map_err(|e| CliError::at(input, format!("cannot read: {e}")))?;
        let mut wavs: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file() && has_extension(p, "wav"))
            .collect();
        wavs.sort();
        if wavs.is_empty() {
            return Err(CliError::at(input, "no .wav files in this directory"));
        }
        return Ok(wavs);
    }
    let bytes = read_bounded(input, MAX_SMALL_FILE_BYTES)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        CliError::at(
            input,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    let base = input.parent().unwrap_or(Path::new(""));
    let wavs: Vec<PathBuf> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| base.join(l))
        .collect();
    if wavs.is_empty() {
        return Err(CliError::at(input, "the list names no WAV files"));
    }
    Ok(wavs)
}

/// The phonemes of `X.wav` in batch mode: its phoneme file, or an `X.txt` of text to align.
fn phonemes_for(wav: &Path) -> Result<Phonemes, CliError> {
    let file = phoneme_file_for(wav)?;
    if has_extension(&file, "txt") && is_text_file(&file) {
        return Ok(Phonemes::Text {
            text: batch_text(&file)?,
            origin: file,
        });
    }
    Ok(Phonemes::File(file))
}

/// `X.TextGrid`, `X.json`, `X.tsv`, `X.csv`, `X.marks` or `X.txt` beside `X.wav`.
fn phoneme_file_for(wav: &Path) -> Result<PathBuf, CliError> {
    PHONEME_EXTENSIONS
        .iter()
        .map(|ext| wav.with_extension(ext))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            CliError::at(
                wav,
                format!(
                    "no phoneme file beside it (looked for {})",
                    PHONEME_EXTENSIONS
                        .iter()
                        .map(|e| format!(".{e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
}

pub(super) fn batch(args: &BakeArgs, job: &Job) -> Result<ExitCode, CliError> {
    if args.phonemes.is_some() || args.output.is_some() || args.text.is_some() || args.text_file.is_some() {
        return Err(CliError::plain(
            "batch mode finds each phoneme file by name and writes to --out-dir: \
             drop --phonemes, --text, --text-file and -o",
        ));
    }
    if let Some(Some(p)) = &args.plot {
        return Err(CliError::at(
            p,
            "batch mode takes --plot without a path (it writes OUT/X.png)",
        ));
    }
    if let Some(Some(p)) = &args.html {
        return Err(CliError::at(
            p,
            "batch mode takes --html without a path (it writes OUT/X.html)",
        ));
    }
    let out_dir = args
        .out_dir
        .as_ref()
        .ok_or_else(|| CliError::plain("batch mode needs --out-dir OUT"))?;
    let format = match args.format.as_deref() {
        Some("json") => OutFormat::Json,
        _ => OutFormat::Csv,
    };
    let wavs = batch_inputs(&args.input)?;
    std::fs::create_dir_all(out_dir).map_err(|e| CliError::at(out_dir, format!("cannot create: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .map_err(|e| CliError::plain(format!("cannot start worker threads: {e}")))?;

    // Two inputs with one stem would write one output: the later ones fail.
    let mut seen = std::collections::HashMap::new();
    let stems: Vec<Result<String, CliError>> = wavs
        .iter()
        .map(|w| {
            let stem = w
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .ok_or_else(|| CliError::at(w, "no file name"))?;
            match seen.insert(stem.clone(), w.clone()) {
                Some(first) => Err(CliError::at(
                    w,
                    format!("same name as {}: both would write {stem}.*", first.display()),
                )),
                None => Ok(stem),
            }
        })
        .collect();

    // No output may be an input of the run (`--out-dir` the input folder, `a.csv` the
    // phonemes of `a.wav`): refused before anything is written.
    let mut inputs = Inputs::default();
    if is_list(&args.input) {
        inputs.add(&args.input);
    }
    if let Some(rig) = &job.rig_file {
        inputs.add(rig);
    }
    for wav in &wavs {
        inputs.add(wav);
        if let Ok(p) = phoneme_file_for(wav) {
            inputs.add(&p);
        }
    }
    let ext = match format {
        OutFormat::Csv => "csv",
        OutFormat::Json => "json",
    };
    let plot = args.plot.is_some();
    let html = args.html.is_some();
    for stem in stems.iter().flatten() {
        inputs.check_output(&out_dir.join(format!("{stem}.{ext}")))?;
        if plot {
            inputs.check_output(&out_dir.join(format!("{stem}.png")))?;
        }
        if html {
            inputs.check_output(&out_dir.join(format!("{stem}.html")))?;
        }
    }

    let bar = ProgressBar::with_draw_target(Some(wavs.len() as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} files, {elapsed} (ETA {eta}) {wide_msg}")
    {
        bar.set_style(style);
    }
    let failed = AtomicUsize::new(0);
    let results: Vec<Result<(), CliError>> = pool.install(|| {
        wavs.par_iter()
            .zip(stems.par_iter())
            .map(|(wav, stem)| {
                let result = stem.as_ref().map_err(clone_err).and_then(|stem| {
                    let phonemes = phonemes_for(wav)?;
                    let out = out_dir.join(format!("{stem}.{ext}"));
                    let baked = bake_file(wav, &phonemes, job, Some((&out, format)), plot || html)?;
                    if plot {
                        write_plot(&baked, &out_dir.join(format!("{stem}.png")), wav)?;
                    }
                    if html {
                        write_html(&baked, &out_dir.join(format!("{stem}.html")), wav)?;
                    }
                    Ok(())
                });
                if result.is_err() {
                    failed.fetch_add(1, Ordering::Relaxed);
                }
                bar.set_message(
                    wav.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                );
                bar.inc(1);
                result
            })
            .collect()
    });
    bar.finish_and_clear();
    let failed = failed.into_inner();
    eprintln!(
        "baked {} of {} files ({failed} failed)",
        wavs.len() - failed,
        wavs.len()
    );
    for e in results.iter().filter_map(|r| r.as_ref().err()) {
        eprintln!("lipsync: {}", e.to_string().replace('\n', " "));
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn clone_err(e: &CliError) -> CliError {
    CliError::plain(e.to_string())
}
