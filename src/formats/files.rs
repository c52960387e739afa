//! Opening input files: regular files only, of bounded size, read without aborting on a
//! lack of memory.

use std::path::Path;

use super::FormatError;

/// What a path names, for messages: `"a directory"`, `"a FIFO"`, ….
fn file_type_name(t: std::fs::FileType) -> &'static str {
    if t.is_dir() {
        return "a directory";
    }
    if t.is_symlink() {
        return "a symbolic link";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

pub(super) fn io_error(path: &Path, what: &str, e: &std::io::Error) -> FormatError {
    FormatError::Io {
        path: Some(path.to_path_buf()),
        message: format!("cannot {what}: {e}"),
    }
}

/// Opens `path` for reading if it is a regular file (symbolic links followed) of at most
/// `max_bytes`, and returns it with its length.
///
/// The type and size are checked on the path's metadata *before* opening, so a FIFO, a device
/// (`/dev/zero`, `/dev/urandom`), a socket or a directory is refused without being opened and
/// cannot block or stream forever; they are checked again on the opened file, in case the
/// path was replaced in between. Callers read at most `max_bytes` (the file may still grow).
///
/// # Errors
///
/// [`FormatError::Io`] (missing, permission), [`FormatError::NotAFile`],
/// [`FormatError::TooLarge`], each naming `path`.
pub fn open_regular_file(path: &Path, max_bytes: u64) -> Result<(std::fs::File, u64), FormatError> {
    let check = |meta: &std::fs::Metadata| {
        if !meta.is_file() {
            return Err(FormatError::NotAFile {
                path: Some(path.to_path_buf()),
                found: file_type_name(meta.file_type()),
            });
        }
        if meta.len() > max_bytes {
            return Err(FormatError::TooLarge {
                path: Some(path.to_path_buf()),
                len: meta.len(),
                max: max_bytes,
            });
        }
        Ok(meta.len())
    };
    let meta = std::fs::metadata(path).map_err(|e| io_error(path, "read", &e))?;
    check(&meta)?;
    let file = std::fs::File::open(path).map_err(|e| io_error(path, "read", &e))?;
    let meta = file.metadata().map_err(|e| io_error(path, "read", &e))?;
    let len = check(&meta)?;
    Ok((file, len))
}

/// Reads a whole regular file of at most `max_bytes` (see [`open_regular_file`]). The buffer
/// is reserved fallibly, so a file too big for the memory available is an error, not an abort.
///
/// # Errors
///
/// As [`open_regular_file`]; [`FormatError::TooLarge`] also when the file grows past
/// `max_bytes` while it is read, [`FormatError::Io`] when memory or a read fails.
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, FormatError> {
    use std::io::Read;
    let (file, len) = open_regular_file(path, max_bytes)?;
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(len).unwrap_or(usize::MAX).saturating_add(1))
        .map_err(|_| FormatError::Io {
            path: Some(path.to_path_buf()),
            message: format!("cannot read: not enough memory for {len} bytes"),
        })?;
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| io_error(path, "read", &e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(FormatError::TooLarge {
            path: Some(path.to_path_buf()),
            len: bytes.len() as u64,
            max: max_bytes,
        });
    }
    Ok(bytes)
}
