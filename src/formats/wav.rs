//! WAV files through `hound`: 8/16/24/32-bit integer PCM and 32-bit float.
//!
//! Integer samples are normalised to [-1, 1) by dividing by 2^(bits−1); float samples are
//! taken as they are (non-finite values become 0). A file whose header declares more data than
//! it holds (truncated download, crashed recorder, lying header) is an error naming both
//! counts, never a silent truncation or a panic; memory is reserved from the file's real size,
//! not the header's claim.
//!
//! Thread safety: plain data and functions; any thread. File I/O: keep off the audio thread.

use std::path::Path;

use super::{FormatError, FormatErrorKind};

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

fn wav_err(path: &Path, msg: impl Into<String>) -> FormatError {
    FormatError::new(FormatErrorKind::Wav, None, msg).with_path(path)
}

/// Reads a WAV file.
///
/// # Errors
///
/// The error names the file and says which problem: missing or unreadable
/// ([`FormatErrorKind::Io`]), empty, not a WAV (no RIFF/WAVE header), unsupported encoding
/// (ADPCM, µ-law, > 32 bits), truncated header, or data shorter than the header declares
/// ([`FormatErrorKind::Wav`]).
pub fn read_wav(path: impl AsRef<Path>) -> Result<Audio, FormatError> {
    let path = path.as_ref();
    let meta = std::fs::metadata(path).map_err(|e| {
        FormatError::new(FormatErrorKind::Io, None, format!("cannot read: {e}")).with_path(path)
    })?;
    if meta.is_dir() {
        return Err(
            FormatError::new(FormatErrorKind::Io, None, "is a directory, not a WAV file").with_path(path),
        );
    }
    if meta.len() == 0 {
        return Err(wav_err(path, "empty file, not a WAV"));
    }
    let reader = hound::WavReader::open(path).map_err(|e| match e {
        // hound reports a short header as `Other("Failed to read enough bytes.")`.
        hound::Error::IoError(io)
            if io.kind() == std::io::ErrorKind::UnexpectedEof || io.to_string().contains("enough bytes") =>
        {
            wav_err(path, "truncated WAV header")
        }
        hound::Error::IoError(io) => {
            FormatError::new(FormatErrorKind::Io, None, format!("cannot read: {io}")).with_path(path)
        }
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
    let declared = reader.len() as usize;
    let bytes_per_sample = usize::from(spec.bits_per_sample.div_ceil(8).max(1));
    // Reserve from what the file can hold, not from what the header claims.
    let cap = declared.min(meta.len() as usize / bytes_per_sample);
    let mut samples = Vec::with_capacity(cap);
    let truncated = |got: usize| {
        wav_err(
            path,
            format!("truncated: the header declares {declared} samples but the file ends after {got}"),
        )
    };
    match spec.sample_format {
        hound::SampleFormat::Float => {
            if spec.bits_per_sample != 32 {
                return Err(wav_err(path, "float WAV must be 32-bit"));
            }
            for s in reader.into_samples::<f32>() {
                match s {
                    Ok(x) => samples.push(if x.is_finite() { x } else { 0.0 }),
                    Err(hound::Error::IoError(_)) => return Err(truncated(samples.len())),
                    Err(e) => return Err(wav_err(path, format!("bad sample data: {e}"))),
                }
            }
        }
        hound::SampleFormat::Int => {
            if spec.bits_per_sample == 0 || spec.bits_per_sample > 32 {
                return Err(wav_err(
                    path,
                    format!("unsupported {}-bit integer WAV", spec.bits_per_sample),
                ));
            }
            let scale = 1.0 / (1u64 << (spec.bits_per_sample - 1)) as f64;
            for s in reader.into_samples::<i32>() {
                match s {
                    Ok(x) => samples.push((f64::from(x) * scale) as f32),
                    Err(hound::Error::IoError(_)) => return Err(truncated(samples.len())),
                    Err(e) => return Err(wav_err(path, format!("bad sample data: {e}"))),
                }
            }
        }
    }
    Ok(Audio {
        sample_rate: spec.sample_rate,
        channels: spec.channels,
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
        return Err(wav_err(path, "sample rate is 0"));
    }
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let io = |e: hound::Error| {
        FormatError::new(FormatErrorKind::Io, None, format!("cannot write: {e}")).with_path(path)
    };
    let mut w = hound::WavWriter::create(path, spec).map_err(io)?;
    for &x in samples {
        let x = if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) };
        w.write_sample((x * 32767.0).round() as i16).map_err(io)?;
    }
    w.finalize().map_err(io)
}
