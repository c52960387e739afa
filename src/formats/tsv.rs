//! Delimited phoneme timings: `start_s<TAB>end_s<TAB>phoneme[<TAB>stress]`.
//!
//! - Each line is split on tabs if it has one, else on commas, else on runs of whitespace;
//!   fields are trimmed.
//! - Blank lines and lines starting with `#` are skipped.
//! - The first non-comment line is a header (and skipped) when its first field is a word
//!   (letters, no digits), e.g. `start_s,end_s,phoneme,stress`.
//! - Times are seconds, finite, with `end_s ≥ start_s`.
//! - The optional stress is an integer 0–9 (ARPAbet: 0 none, 1 primary, 2 secondary); an empty
//!   stress field means none.
//! - An empty phoneme or a silence filler (`sil`, `sp`, …) is [`Label::Silence`].
//!
//! Thread safety: plain functions over borrowed text; any thread.

use super::{truncate, FormatError, Label, PhonemeTrack, TimedLabel};

/// Parses delimited timings.
///
/// # Errors
///
/// With the line number: wrong column count, non-numeric or non-finite time, `end < start`,
/// invalid stress.
pub fn parse(text: &str) -> Result<PhonemeTrack, FormatError> {
    let mut items = Vec::new();
    let mut seen_data = false;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim_end_matches('\r');
        let content = line.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = if line.contains('\t') {
            line.split('\t').map(str::trim).collect()
        } else if content.contains(',') {
            content.split(',').map(str::trim).collect()
        } else {
            content.split_whitespace().collect()
        };
        let first_data = !seen_data;
        seen_data = true;
        if first_data && fields.first().is_some_and(|f| is_header_field(f)) {
            continue; // header
        }
        // A trailing empty stress column ("0.1\t0.2\tAH\t") is three columns.
        let n = match fields.as_slice() {
            [_, _, _, ""] => 3,
            f => f.len(),
        };
        if !(3..=4).contains(&n) {
            return Err(FormatError::syntax(
                line_no,
                format!(
                    "expected 3 or 4 columns (start_s, end_s, phoneme[, stress]), found {}",
                    fields.len()
                ),
            ));
        }
        let start_s = time(fields[0], "start_s", line_no)?;
        let end_s = time(fields[1], "end_s", line_no)?;
        if end_s < start_s {
            return Err(FormatError::syntax(
                line_no,
                format!("end_s {end_s} is before start_s {start_s}"),
            ));
        }
        let stress = match fields.get(3) {
            Some(s) if n == 4 => Some(stress(s, line_no)?),
            _ => None,
        };
        if items.len() >= super::MAX_PHONEME_INTERVALS {
            return Err(FormatError::syntax(line_no, super::too_many_intervals()));
        }
        items.push(TimedLabel {
            start_s,
            end_s,
            label: Label::from_symbol(fields[2], stress),
        });
    }
    Ok(PhonemeTrack::from_items(items))
}

/// A header's first field: letters, no digits (`start_s`, `begin`), so a typo such as `O.1`
/// in the first data line is still reported rather than skipped.
fn is_header_field(f: &str) -> bool {
    f.parse::<f64>().is_err()
        && f.bytes().any(|b| b.is_ascii_alphabetic())
        && !f.bytes().any(|b| b.is_ascii_digit())
}

fn time(field: &str, what: &str, line: usize) -> Result<f64, FormatError> {
    match field.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(FormatError::syntax(
            line,
            format!("{what} is not finite: {}", truncate(field, 40)),
        )),
        Err(_) => Err(FormatError::syntax(
            line,
            format!("{what} is not a number: {:?}", truncate(field, 40)),
        )),
    }
}

fn stress(field: &str, line: usize) -> Result<u8, FormatError> {
    match field.parse::<u8>() {
        Ok(s) if s <= 9 => Ok(s),
        _ => Err(FormatError::syntax(
            line,
            format!("stress must be an integer 0-9, found {:?}", truncate(field, 40)),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabs_commas_header_comments() {
        let t = parse("start_s,end_s,phoneme\n# c\n\n0,0.1,HH\n0.1,0.2,AH,1\n").unwrap();
        assert_eq!(t.items.len(), 2);
        assert_eq!(
            t.items[1].label,
            Label::Phoneme {
                symbol: "AH".into(),
                stress: Some(1)
            }
        );
        let t = parse("0\t0.1\t\n0.1\t0.2\tə\t\n").unwrap();
        assert_eq!(t.items[0].label, Label::Silence);
        assert_eq!(
            t.items[1].label,
            Label::Phoneme {
                symbol: "ə".into(),
                stress: None
            }
        );
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("0\t0.1\tA\n0.2\t0.1\tB\n").unwrap_err();
        assert_eq!(e.line(), Some(2));
        assert!(e.message().contains("before"), "{e}");
        assert!(parse("0\t1\n").unwrap_err().message().contains("columns"));
        assert!(parse("0\tinf\tA\n").unwrap_err().message().contains("finite"));
        assert!(parse("0\t1\tA\n0\tx\tA")
            .unwrap_err()
            .message()
            .contains("number"));
        assert!(parse("0\t1\tA\tz").unwrap_err().message().contains("stress"));
    }
}
