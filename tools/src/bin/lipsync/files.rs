//! The CLI's file handling: every input is a regular file read within a size bound, no output
//! may be an input of the same run, and outputs appear only once complete.
//!
//! Bounds (README, "From the command line"): phoneme files
//! [`lipsync::formats::MAX_PHONEME_FILE_BYTES`] (256 MiB), rig tables and batch lists
//! [`MAX_SMALL_FILE_BYTES`] (16 MiB), WAVs embedded in an HTML preview [`MAX_HTML_WAV_BYTES`]
//! (64 MiB). WAVs are streamed, so their size is not bounded.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use lipsync::formats::read_regular_file;
use lipsync::rig::Rig;

use crate::CliError;

/// The largest rig table (`--rig MAP.json`) or batch list (`LIST.txt`) read: 16 MiB.
pub const MAX_SMALL_FILE_BYTES: u64 = lipsync::rig::MAX_RIG_FILE_BYTES;

/// The largest WAV `--html` embeds in its page: 64 MiB (about 35 minutes of 16 kHz 16-bit
/// mono). The bake itself takes WAVs of any size.
pub const MAX_HTML_WAV_BYTES: u64 = 64 << 20;

/// Reads a regular file of at most `max` bytes; the error is one line naming the file.
pub fn read_bounded(path: &Path, max: u64) -> Result<Vec<u8>, CliError> {
    read_regular_file(path, max).map_err(|e| CliError::plain(e.to_string()))
}

/// A preset name, or a JSON rig table read from a regular file of at most
/// [`MAX_SMALL_FILE_BYTES`]; with the file's path when it came from one.
pub fn load_rig(arg: &str) -> Result<(Rig, Option<PathBuf>), CliError> {
    if let Ok(rig) = Rig::preset(arg) {
        return Ok((rig, None));
    }
    let path = Path::new(arg);
    if std::fs::metadata(path).is_err() {
        // Not a file either: the runtime's message lists the presets.
        return Err(CliError::plain(Rig::from_preset_or_file(arg).err().map_or_else(
            || format!("{arg}: cannot load the rig"),
            |e| e.to_string(),
        )));
    }
    let bytes = read_bounded(path, MAX_SMALL_FILE_BYTES)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        CliError::at(
            path,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    let rig = Rig::from_json(&text).map_err(|e| {
        if e.at().is_empty() {
            CliError::at(path, e.message())
        } else {
            CliError::at(path, format!("{}: {}", e.at(), e.message()))
        }
    })?;
    Ok((rig, Some(path.to_path_buf())))
}

/// What identifies a file whatever the path: device and inode on Unix, the canonical path
/// elsewhere.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FileId(Identity);

#[cfg(unix)]
type Identity = (u64, u64);
#[cfg(not(unix))]
type Identity = PathBuf;

impl FileId {
    /// The file `path` resolves to (symbolic links followed), if it exists.
    pub fn of(path: &Path) -> Option<FileId> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            let meta = std::fs::metadata(path).ok()?;
            Some(FileId((meta.dev(), meta.ino())))
        }
        #[cfg(not(unix))]
        {
            std::fs::canonicalize(path).ok().map(FileId)
        }
    }
}

/// The inputs of one run, to check outputs against.
#[derive(Debug, Default)]
pub struct Inputs {
    files: Vec<(FileId, PathBuf)>,
}

impl Inputs {
    /// Records `path` (ignored when it does not exist: nothing to destroy).
    pub fn add(&mut self, path: &Path) {
        if let Some(id) = FileId::of(path) {
            self.files.push((id, path.to_path_buf()));
        }
    }

    /// Refuses an output that is (the same file as) an input: one line naming both.
    pub fn check_output(&self, out: &Path) -> Result<(), CliError> {
        let Some(id) = FileId::of(out) else {
            return Ok(());
        };
        match self.files.iter().find(|(i, _)| *i == id) {
            Some((_, input)) if input == out => Err(CliError::at(
                out,
                "is an input of this run: refusing to overwrite it",
            )),
            Some((_, input)) => Err(CliError::at(
                out,
                format!(
                    "is the same file as the input {}: refusing to overwrite it",
                    input.display()
                ),
            )),
            None => Ok(()),
        }
    }
}

/// Writes `out` through `body` into a temporary file beside it, renamed over `out` only when
/// `body` succeeds, so a failure (a WAV found truncated at its end, a full disk) leaves no
/// partial output and an existing file intact.
pub fn write_atomically<F>(out: &Path, body: F) -> Result<(), CliError>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<(), CliError>,
{
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = out.with_file_name(format!(".{name}.lipsync-{}.tmp", std::process::id()));
    let file = File::create(&tmp).map_err(|e| CliError::at(out, format!("cannot write: {e}")))?;
    let mut w = BufWriter::with_capacity(1 << 16, file);
    let result = body(&mut w).and_then(|()| w.flush().map_err(write_error(out)));
    drop(w);
    let result = result.and_then(|()| std::fs::rename(&tmp, out).map_err(write_error(out)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A write error as one line naming `out`.
pub fn write_error(out: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::at(out, format!("cannot write: {e}"))
}
