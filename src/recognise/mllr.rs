//! The check of an MLLR transform ([`super::RecogniserConfig::mllr`]) against the model before
//! the library reads it: PocketSphinx's `ps_mllr_read` takes the classes, streams and stream
//! lengths the file declares and its transform indexes the model's means with them, so a file
//! made for another model would read or write past its arrays.

use std::path::Path;

/// The streams and their lengths of an s3 means file (`gauden_param_read`'s header: a text
/// header up to `endhdr`, the byte-order magic, then the codebook, stream and density counts
/// and each stream's length as 32-bit integers).
fn means_streams(bytes: &[u8]) -> Option<Vec<i32>> {
    const END: &[u8] = b"endhdr\n";
    let end = bytes.windows(END.len()).position(|w| w == END)? + END.len();
    let word = |i: usize| -> Option<[u8; 4]> { bytes.get(end + 4 * i..end + 4 * i + 4)?.try_into().ok() };
    let magic = word(0)?;
    let swap = match u32::from_le_bytes(magic) {
        0x1122_3344 => false,
        0x4433_2211 => true,
        _ => return None,
    };
    let int = |i: usize| {
        word(i).map(|w| {
            if swap {
                i32::from_be_bytes(w)
            } else {
                i32::from_le_bytes(w)
            }
        })
    };
    let n_feat = int(2)?;
    if !(1..=64).contains(&n_feat) {
        return None;
    }
    (0..n_feat as usize).map(|f| int(4 + f)).collect()
}

/// Whether the transform at `path` fits the model whose means are at `means`: one class, the
/// model's streams and their lengths, then for each stream the matrix, the shift and the
/// variance scales, every value finite (the scales positive), and nothing after them. A model
/// whose means cannot be opened is left to the decoder to report (as a missing model).
pub(super) fn check(path: &Path, means: &Path) -> Result<(), String> {
    let text = std::fs::read(path).map_err(|e| format!("cannot be read ({e})"))?;
    let text = String::from_utf8(text).map_err(|_| "is not text".to_string())?;
    let Ok(means_bytes) = std::fs::read(means) else {
        return Ok(());
    };
    let streams = means_streams(&means_bytes)
        .ok_or_else(|| format!("the model's means ({}) have no readable header", means.display()))?;
    let mut tokens = text.split_ascii_whitespace();
    let mut int = |what: &str| -> Result<i64, String> {
        tokens
            .next()
            .and_then(|t| t.parse::<i64>().ok())
            .ok_or_else(|| format!("has no {what}"))
    };
    let classes = int("class count")?;
    if classes != 1 {
        return Err(format!(
            "has {classes} classes; the library applies one (sphinxtrain's mllr_solve without -cb2mllrfn writes one)"
        ));
    }
    let n_feat = int("stream count")?;
    if n_feat != streams.len() as i64 {
        return Err(format!("has {n_feat} streams; the model has {}", streams.len()));
    }
    let mut tokens = text.split_ascii_whitespace().skip(2);
    for (f, &len) in streams.iter().enumerate() {
        let declared = tokens.next().and_then(|t| t.parse::<i64>().ok());
        if declared != Some(i64::from(len)) {
            return Err(format!(
                "stream {f} has length {}; the model's has {len}",
                declared.map_or("none".into(), |d| d.to_string())
            ));
        }
        let len = len as usize;
        for i in 0..len * len + 2 * len {
            let v = tokens
                .next()
                .and_then(|t| t.parse::<f32>().ok())
                .ok_or_else(|| format!("stream {f} ends early (value {i} of {})", len * len + 2 * len))?;
            let scale = i >= len * len + len;
            if !v.is_finite() || (scale && v <= 0.0) {
                return Err(format!("stream {f} holds a bad value ({v})"));
            }
        }
    }
    if tokens.next().is_some() {
        return Err("holds more than one class's values".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn means(streams: &[i32]) -> Vec<u8> {
        let mut b = b"s3\nversion 1.0\nendhdr\n".to_vec();
        b.extend(0x1122_3344u32.to_le_bytes());
        for v in [42, streams.len() as i32, 128] {
            b.extend(v.to_le_bytes());
        }
        for v in streams {
            b.extend(v.to_le_bytes());
        }
        b
    }

    fn transform(classes: usize, streams: &[usize], scale: f32) -> String {
        let mut t = format!("{classes}\n{}\n", streams.len());
        for &n in streams {
            t += &format!("{n}\n");
            for _ in 0..classes {
                for i in 0..n {
                    for j in 0..n {
                        t += if i == j { "1.0 " } else { "0.0 " };
                    }
                    t += "\n";
                }
                t += &"0.0 ".repeat(n);
                t += "\n";
                t += &format!("{scale} ").repeat(n);
                t += "\n";
            }
        }
        t
    }

    fn check_of(t: &str, m: &[u8]) -> Result<(), String> {
        let dir = std::env::temp_dir().join(format!("lipsync-mllr-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (tp, mp) = (
            dir.join(format!("t{}", t.len())),
            dir.join(format!("m{}", t.len())),
        );
        std::fs::write(&tp, t).unwrap();
        std::fs::write(&mp, m).unwrap();
        let r = check(&tp, &mp);
        let _ = std::fs::remove_file(tp);
        let _ = std::fs::remove_file(mp);
        r
    }

    #[test]
    fn a_transform_must_fit_the_models_streams() {
        let m = means(&[13, 13, 13]);
        assert_eq!(means_streams(&m), Some(vec![13, 13, 13]));
        assert_eq!(check_of(&transform(1, &[13, 13, 13], 1.0), &m), Ok(()));
        assert!(check_of(&transform(1, &[13, 13], 1.0), &m)
            .unwrap_err()
            .contains("2 streams"));
        assert!(check_of(&transform(1, &[39], 1.0), &means(&[39])).is_ok());
        assert!(check_of(&transform(1, &[13, 13, 12], 1.0), &m)
            .unwrap_err()
            .contains("length 12"));
        assert!(check_of(&transform(2, &[13, 13, 13], 1.0), &m)
            .unwrap_err()
            .contains("2 classes"));
        assert!(check_of(&transform(1, &[13, 13, 13], 0.0), &m)
            .unwrap_err()
            .contains("bad value"));
        let t = transform(1, &[13, 13, 13], 1.0);
        assert!(check_of(&t[..t.len() - 20], &m)
            .unwrap_err()
            .contains("ends early"));
        assert!(check_of(&(t.clone() + " 1.0"), &m)
            .unwrap_err()
            .contains("more than one"));
        assert!(check_of(&t.replacen("1.0", "nan", 1), &m)
            .unwrap_err()
            .contains("bad value"));
        assert!(check_of("", &m).unwrap_err().contains("class count"));
        assert!(check_of(&t, b"not a means file")
            .unwrap_err()
            .contains("no readable header"));
    }
}
