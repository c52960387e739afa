//! WAV files through `hound`: 8/16/24/32-bit integer PCM and 32-bit float.
//!
//! Integer samples are normalised to [-1, 1) by dividing by 2^(bits−1); float samples are
//! taken as they are (non-finite values become 0). A file whose header declares more data than
//! it holds (truncated download, crashed recorder, lying header) is an error naming both
//! counts, never a silent truncation or a panic; memory is reserved from the file's real size,
//! not the header's claim.
//!
//! Thread safety: plain data and functions; any thread. File I/O: keep off the audio thread.

use std::path::{Path, PathBuf};

use super::FormatError;

/// Decoded audio.
#[derive(Clone, Debug, PartialEq)]
pub struct Audio {
    /// Sample rate, Hz (> 0).
    pub sample_rate: u32,
    /// Channels per frame (> 0).
    pub channels: u16,
    /// Interleaved samples, `frames() * channels` of them, nominally in [-1, 1].
    pub samples: Vec<f32>,
}

impl Audio {
    /// Number of frames (samples per channel).
    pub fn frames(&self) -> usize {
        self.samples.len() / usize::from(self.channels.max(1))
    }

    /// Duration in seconds.
    pub fn duration_s(&self) -> f64 {
        self.frames() as f64 / f64::from(self.sample_rate.max(1))
    }

    /// The channels averaged into one (a copy when already mono). Allocates.
    pub fn to_mono(&self) -> Vec<f32> {
        let ch = usize::from(self.channels.max(1));
        if ch == 1 {
            return self.samples.clone();
        }
        let scale = 1.0 / ch as f32;
        self.samples
            .chunks_exact(ch)
            .map(|f| f.iter().sum::<f32>() * scale)
            .collect()
    }
}

fn wav_err(path: Option<&Path>, msg: impl Into<String>) -> FormatError {
    FormatError::Wav {
        path: path.map(Path::to_path_buf),
        message: msg.into(),
    }
}

/// A WAV file read a block at a time: memory stays at the caller's block, whatever the
/// file's length.
///
/// [`WavStream::open`] checks the path (a regular file: a FIFO, a device such as `/dev/zero`
/// or a directory is refused without being opened) and the header; [`WavStream::read`] and
/// [`WavStream::read_mono`] then decode the samples in order. Data shorter than the header
/// declares is an error when the reads reach the end of the file (naming both counts), so a
/// caller that streams its output should only keep it once a read has returned 0.
///
/// Thread safety: `Send`; one thread reads it at a time. File I/O: keep off the audio thread.
pub struct WavStream<R: std::io::Read = std::io::BufReader<std::fs::File>> {
    reader: hound::WavReader<R>,
    path: Option<PathBuf>,
    spec: hound::WavSpec,
    /// Samples the header declares (all channels).
    declared: u64,
    /// Samples decoded so far (all channels).
    done: u64,
    /// Interleaved scratch for [`WavStream::read_mono`].
    scratch: Vec<f32>,
}

impl<R: std::io::Read> std::fmt::Debug for WavStream<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WavStream")
            .field("path", &self.path)
            .field("spec", &self.spec)
            .field("declared", &self.declared)
            .field("done", &self.done)
            .finish()
    }
}

impl WavStream {
    /// Opens a WAV file for streaming.
    ///
    /// # Errors
    ///
    /// As [`read_wav`], before any sample is decoded.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let (file, len) = super::open_regular_file(path, u64::MAX)?;
        if len == 0 {
            return Err(wav_err(Some(path), "empty file, not a WAV"));
        }
        WavStream::from_reader(std::io::BufReader::with_capacity(1 << 16, file), Some(path))
    }
}

impl<R: std::io::Read> WavStream<R> {
    /// Streams a WAV from any reader (a file already opened, bytes in memory); errors name
    /// `path` when given.
    ///
    /// # Errors
    ///
    /// A header hound cannot read, an unsupported encoding, a zero rate or channel count.
    pub fn from_reader(reader: R, path: Option<&Path>) -> Result<Self, FormatError> {
        let reader = hound::WavReader::new(reader).map_err(|e| match e {
            // hound reports a short header as `Other("Failed to read enough bytes.")`.
            hound::Error::IoError(io)
                if io.kind() == std::io::ErrorKind::UnexpectedEof
                    || io.to_string().contains("enough bytes") =>
            {
                wav_err(path, "truncated WAV header")
            }
            hound::Error::IoError(io) => FormatError::Io {
                path: path.map(Path::to_path_buf),
                message: format!("cannot read: {io}"),
            },
            hound::Error::FormatError(m) => wav_err(path, format!("not a valid WAV file: {m}")),
            hound::Error::Unsupported => wav_err(
                path,
                "unsupported WAV encoding (use PCM 8/16/24/32-bit or 32-bit float)",
            ),
            other => wav_err(path, format!("not a valid WAV file: {other}")),
        })?;
        let spec = reader.spec();
        if spec.sample_rate == 0 {
            return Err(wav_err(path, "sample rate is 0"));
        }
        if spec.channels == 0 {
            return Err(wav_err(path, "zero channels"));
        }
        match spec.sample_format {
            hound::SampleFormat::Float if spec.bits_per_sample != 32 => {
                return Err(wav_err(path, "float WAV must be 32-bit"));
            }
            hound::SampleFormat::Int if spec.bits_per_sample == 0 || spec.bits_per_sample > 32 => {
                return Err(wav_err(
                    path,
                    format!("unsupported {}-bit integer WAV", spec.bits_per_sample),
                ));
            }
            _ => {}
        }
        Ok(WavStream {
            declared: u64::from(reader.len()),
            reader,
            path: path.map(Path::to_path_buf),
            spec,
            done: 0,
            scratch: Vec::new(),
        })
    }

    /// Sample rate, Hz (> 0).
    pub fn sample_rate(&self) -> u32 {
        self.spec.sample_rate
    }

    /// Channels per frame (> 0).
    pub fn channels(&self) -> u16 {
        self.spec.channels
    }

    /// Bytes per sample in the file (1–4).
    pub fn bytes_per_sample(&self) -> usize {
        usize::from(self.spec.bits_per_sample.div_ceil(8).max(1))
    }

    /// Samples (all channels) the header declares; the file may hold fewer, which the reads
    /// report when they get there.
    pub fn declared_samples(&self) -> u64 {
        self.declared
    }

    /// Frames (samples per channel) the header declares.
    pub fn declared_frames(&self) -> u64 {
        self.declared / u64::from(self.spec.channels)
    }

    fn truncated(&self) -> FormatError {
        wav_err(
            self.path.as_deref(),
            format!(
                "truncated: the header declares {} samples but the file ends after {}",
                self.declared, self.done
            ),
        )
    }

    /// Decodes the next interleaved samples into `out` (whole frames only: a multiple of
    /// [`WavStream::channels`], so `out` must hold at least one frame), normalised as the
    /// module docs say. Returns how many were written; 0 once every declared sample is read.
    ///
    /// # Errors
    ///
    /// Data shorter than the header declares, or undecodable sample data.
    pub fn read(&mut self, out: &mut [f32]) -> Result<usize, FormatError> {
        let ch = usize::from(self.spec.channels);
        let want = out.len() / ch * ch;
        let mut n = 0;
        let mut failed = None;
        match self.spec.sample_format {
            hound::SampleFormat::Float => {
                let mut it = self.reader.samples::<f32>();
                while n < want {
                    match it.next() {
                        None => break,
                        Some(Ok(x)) => {
                            out[n] = if x.is_finite() { x } else { 0.0 };
                            n += 1;
                        }
                        Some(Err(e)) => {
                            failed = Some(e);
                            break;
                        }
                    }
                }
            }
            hound::SampleFormat::Int => {
                let scale = 1.0 / (1u64 << (self.spec.bits_per_sample - 1)) as f64;
                let mut it = self.reader.samples::<i32>();
                while n < want {
                    match it.next() {
                        None => break,
                        Some(Ok(x)) => {
                            out[n] = (f64::from(x) * scale) as f32;
                            n += 1;
                        }
                        Some(Err(e)) => {
                            failed = Some(e);
                            break;
                        }
                    }
                }
            }
        }
        if let Some(e) = failed {
            self.done += n as u64;
            return Err(self.sample_error(e));
        }
        self.done += n as u64;
        if n % ch != 0 {
            // A file that ends inside a frame is truncated too.
            return Err(self.truncated());
        }
        Ok(n)
    }

    fn sample_error(&self, e: hound::Error) -> FormatError {
        match e {
            hound::Error::IoError(_) => self.truncated(),
            e => wav_err(self.path.as_deref(), format!("bad sample data: {e}")),
        }
    }

    /// Decodes the next frames averaged to mono into `out` (up to `out.len()` frames).
    /// Returns how many were written; 0 at the end. Uses a scratch buffer of
    /// `out.len() × channels` samples, allocated on the first call (fallibly).
    ///
    /// # Errors
    ///
    /// As [`WavStream::read`], and [`FormatError::Io`] when the scratch buffer cannot be
    /// allocated.
    pub fn read_mono(&mut self, out: &mut [f32]) -> Result<usize, FormatError> {
        let ch = usize::from(self.spec.channels);
        if ch == 1 {
            return self.read(out);
        }
        let need = out.len().saturating_mul(ch);
        if self.scratch.len() < need {
            let mut scratch = std::mem::take(&mut self.scratch);
            scratch
                .try_reserve_exact(need - scratch.len())
                .map_err(|_| FormatError::Io {
                    path: self.path.clone(),
                    message: format!("cannot read: not enough memory for {need} samples"),
                })?;
            scratch.resize(need, 0.0);
            self.scratch = scratch;
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        let got = self.read(&mut scratch[..need]);
        let result = got.map(|got| {
            let scale = 1.0 / ch as f32;
            let frames = got / ch;
            for (o, f) in out.iter_mut().zip(scratch[..got].chunks_exact(ch)) {
                *o = f.iter().sum::<f32>() * scale;
            }
            frames
        });
        self.scratch = scratch;
        result
    }
}

/// Reads a whole WAV file into memory (interleaved). For long files prefer [`WavStream`],
/// whose memory does not grow with the file.
///
/// # Errors
///
/// The error names the file and says which problem: missing or unreadable
/// ([`FormatError::Io`]), not a regular file ([`FormatError::NotAFile`]: a directory, FIFO or
/// device), empty, not a WAV (no RIFF/WAVE header), unsupported encoding (ADPCM, µ-law,
/// more than 32 bits), truncated header, or data shorter than the header declares
/// ([`FormatError::Wav`]); [`FormatError::Io`] when the samples do not fit in memory.
pub fn read_wav(path: impl AsRef<Path>) -> Result<Audio, FormatError> {
    let path = path.as_ref();
    let file_len = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let mut stream = WavStream::open(path)?;
    // Reserve from what the file can hold, not from what the header claims.
    let cap = stream
        .declared_samples()
        .min(file_len / stream.bytes_per_sample() as u64);
    let cap = usize::try_from(cap).unwrap_or(usize::MAX);
    let mut samples: Vec<f32> = Vec::new();
    samples.try_reserve_exact(cap).map_err(|_| FormatError::Io {
        path: Some(path.to_path_buf()),
        message: format!("cannot read: not enough memory for {cap} samples"),
    })?;
    let block = usize::from(stream.channels()) * 4096;
    let mut buf = vec![0.0f32; block];
    loop {
        let n = stream.read(&mut buf)?;
        if n == 0 {
            break;
        }
        if samples.try_reserve(n).is_err() {
            return Err(FormatError::Io {
                path: Some(path.to_path_buf()),
                message: "cannot read: not enough memory for the samples".into(),
            });
        }
        samples.extend_from_slice(&buf[..n]);
    }
    Ok(Audio {
        sample_rate: stream.sample_rate(),
        channels: stream.channels(),
        samples,
    })
}

/// Writes mono 16-bit PCM: each sample clamped to [-1, 1] and scaled by 32767 (NaN → 0).
/// For tests and scripts.
///
/// # Errors
///
/// A rate of 0, or the file cannot be written (the error names it).
pub fn write_wav_mono_16(
    path: impl AsRef<Path>,
    sample_rate: u32,
    samples: &[f32],
) -> Result<(), FormatError> {
    let path = path.as_ref();
    if sample_rate == 0 {
        return Err(wav_err(Some(path), "sample rate is 0"));
    }
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let io = |e: hound::Error| FormatError::Io {
        path: Some(path.to_path_buf()),
        message: format!("cannot write: {e}"),
    };
    let mut w = hound::WavWriter::create(path, spec).map_err(io)?;
    for &x in samples {
        let x = if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) };
        w.write_sample((x * 32767.0).round() as i16).map_err(io)?;
    }
    w.finalize().map_err(io)
}
