//! Writing a bake: frames as CSV or JSON while they come, the plot and the preview page.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use lipsync::bake::{Baked, BakedFrame};
use lipsync::rig::Rig;
use lipsync_tools::html::preview_html;
use lipsync_tools::plot::plot_visemes;

use super::{check_html_size, OutFormat};
use crate::files::{read_bounded, write_atomically, write_error, MAX_HTML_WAV_BYTES};
use crate::CliError;

/// A weight as short text: `0` for zero, else 4 decimals without trailing zeros.
fn push_weight(s: &mut String, w: f32) {
    let w = if w.is_finite() { w } else { 0.0 };
    if w == 0.0 {
        s.push('0');
        return;
    }
    let start = s.len();
    let _ = write!(s, "{w:.4}");
    let trimmed = s[start..].trim_end_matches('0').trim_end_matches('.').len();
    s.truncate(start + trimmed);
    if s.len() == start || &s[start..] == "-0" {
        s.truncate(start);
        s.push('0');
    }
}

/// Writes baked frames as they come. CSV: `time_s,<channel>,…`, one row per frame, frame `i`
/// at `i / fps`, channel names quoted as RFC 4180 asks (a custom rig may name a channel
/// `jaw, open` or `say "ah"`). JSON: `{"fps": …, "channels": […], "frames": [[…], …]}`.
pub(super) enum FrameWriter<'w> {
    Csv {
        w: Box<csv::Writer<&'w mut std::io::BufWriter<std::fs::File>>>,
        out: &'w Path,
        field: String,
    },
    Json {
        w: &'w mut std::io::BufWriter<std::fs::File>,
        out: &'w Path,
        line: String,
    },
}

impl<'w> FrameWriter<'w> {
    pub(super) fn new(
        w: &'w mut std::io::BufWriter<std::fs::File>,
        out: &'w Path,
        format: OutFormat,
        rig: &Rig,
        fps: f64,
    ) -> Result<Self, CliError> {
        match format {
            OutFormat::Csv => {
                let mut w = csv::Writer::from_writer(w);
                w.write_record(std::iter::once("time_s").chain(rig.channels().iter().map(String::as_str)))
                    .map_err(csv_error(out))?;
                Ok(FrameWriter::Csv {
                    w: Box::new(w),
                    out,
                    field: String::new(),
                })
            }
            OutFormat::Json => {
                let channels = serde_json::to_string(rig.channels())
                    .map_err(|e| CliError::plain(format!("cannot encode JSON: {e}")))?;
                write!(w, "{{\"fps\":{fps},\"channels\":{channels},\"frames\":[")
                    .map_err(write_error(out))?;
                Ok(FrameWriter::Json {
                    w,
                    out,
                    line: String::new(),
                })
            }
        }
    }

    pub(super) fn frame(&mut self, frame: &BakedFrame<'_>) -> Result<(), CliError> {
        match self {
            FrameWriter::Csv { w, out, field } => {
                field.clear();
                let _ = write!(field, "{:.6}", frame.time_s);
                w.write_field(&*field).map_err(csv_error(out))?;
                for &weight in frame.weights {
                    field.clear();
                    push_weight(field, weight);
                    w.write_field(&*field).map_err(csv_error(out))?;
                }
                w.write_record(None::<&[u8]>).map_err(csv_error(out))
            }
            FrameWriter::Json { w, out, line } => {
                line.clear();
                if frame.index > 0 {
                    line.push(',');
                }
                line.push_str("\n[");
                for (k, &weight) in frame.weights.iter().enumerate() {
                    if k > 0 {
                        line.push(',');
                    }
                    push_weight(line, weight);
                }
                line.push(']');
                w.write_all(line.as_bytes()).map_err(write_error(out))
            }
        }
    }

    pub(super) fn finish(self) -> Result<(), CliError> {
        match self {
            FrameWriter::Csv { mut w, out, .. } => w.flush().map_err(write_error(out)),
            FrameWriter::Json { w, out, .. } => w.write_all(b"\n]}\n").map_err(write_error(out)),
        }
    }
}

fn csv_error(out: &Path) -> impl Fn(csv::Error) -> CliError + '_ {
    move |e| CliError::at(out, format!("cannot write CSV: {e}"))
}

pub(super) fn write_plot(baked: &Baked, png: &Path, wav: &Path) -> Result<(), CliError> {
    let name = wav
        .file_name()
        .map_or_else(|| wav.display().to_string(), |n| n.to_string_lossy().into_owned());
    plot_visemes(baked, png, &format!("{name}: viseme curves")).map_err(|e| CliError::at(png, e.to_string()))
}

/// The preview page of one baked WAV, with the WAV file's bytes embedded as its audio (at
/// most [`MAX_HTML_WAV_BYTES`]).
pub(super) fn write_html(baked: &Baked, page: &Path, wav: &Path) -> Result<(), CliError> {
    check_html_size(wav)?;
    let bytes = read_bounded(wav, MAX_HTML_WAV_BYTES)?;
    let name = wav
        .file_name()
        .map_or_else(|| wav.display().to_string(), |n| n.to_string_lossy().into_owned());
    let text = preview_html(baked, &bytes, &name);
    write_atomically(page, |w| w.write_all(text.as_bytes()).map_err(write_error(page)))
}

#[cfg(test)]
mod tests {
    use super::push_weight;

    #[test]
    fn weights_are_short() {
        let mut s = String::new();
        for w in [0.0, 1.0, 0.5, 0.12345, 0.00001, -0.0, f32::NAN] {
            push_weight(&mut s, w);
            s.push(' ');
        }
        assert_eq!(s, "0 1 0.5 0.1235 0 0 0 ");
    }
}
