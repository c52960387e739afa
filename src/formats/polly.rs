//! Amazon Polly speech marks: JSON lines such as
//! `{"time":125,"type":"viseme","value":"p"}`, `time` in milliseconds.
//!
//! Every non-blank line must be a JSON object with a string `type`. `viseme` marks become
//! [`Label::Viseme`] intervals; `word`, `sentence` and `ssml` marks (and any other type) are
//! validated as objects and otherwise ignored. A mark carries only its start: each viseme ends
//! where the next viseme begins, and the last one lasts
//! [`super::ParseOptions::polly_last_duration_s`].
//!
//! Polly's en-US viseme values map as follows ([`polly_viseme`]):
//!
//! | Polly | as in | viseme |
//! |---|---|---|
//! | `sil` | silence | [`Viseme::Rest`] |
//! | `p` | p b m | [`Viseme::Mmm`] |
//! | `t` | t d n | [`Viseme::Ttt`] |
//! | `S` | ʃ ʒ tʃ dʒ | [`Viseme::Ssh`] |
//! | `T` | θ ð | [`Viseme::Th`] |
//! | `f` | f v | [`Viseme::Fff`] |
//! | `k` | k g ŋ | [`Viseme::Gk`] |
//! | `i` | i ɪ | [`Viseme::Iee`] |
//! | `r` | ɹ | [`Viseme::Rrr`] |
//! | `s` | s z | [`Viseme::Sss`] |
//! | `u` | u ʊ w | [`Viseme::Uuu`] |
//! | `@` | ə | [`Viseme::Schwa`] |
//! | `a` | ɑ æ ʌ aɪ aʊ | [`Viseme::Ahh`] (Polly's `a` covers "cat", "cup" and "father"; AHH is the paper's open-mid shape, the safer middle) |
//! | `e` | e eɪ | [`Viseme::Ehh`] |
//! | `E` | ɛ ɜ | [`Viseme::Ehh`] |
//! | `o` | oʊ | [`Viseme::Ohh`] |
//! | `O` | ɔ ɔɪ | [`Viseme::Ohh`] |
//!
//! Values are case-sensitive (`s` and `S` differ). Marks are sorted by time before the ends
//! are assigned.
//!
//! Thread safety: plain functions over borrowed text; any thread.

use serde_json::Value;

use super::{json_error, json_number, short, truncate, FormatError, Label, PhonemeTrack, TimedLabel};
use crate::viseme::Viseme;

/// The viseme for a Polly en-US viseme value, `None` for an unknown value.
pub fn polly_viseme(value: &str) -> Option<Viseme> {
    Some(match value {
        "sil" => Viseme::Rest,
        "p" => Viseme::Mmm,
        "t" => Viseme::Ttt,
        "S" => Viseme::Ssh,
        "T" => Viseme::Th,
        "f" => Viseme::Fff,
        "k" => Viseme::Gk,
        "i" => Viseme::Iee,
        "r" => Viseme::Rrr,
        "s" => Viseme::Sss,
        "u" => Viseme::Uuu,
        "@" => Viseme::Schwa,
        "a" => Viseme::Ahh,
        "e" | "E" => Viseme::Ehh,
        "o" | "O" => Viseme::Ohh,
        _ => return None,
    })
}

/// Parses speech marks; `last_duration_s` is the last viseme's duration (negative or
/// non-finite values count as 0).
///
/// # Errors
///
/// With the line: a line that is not a JSON object, no string `type`, a viseme mark without a
/// finite non-negative `time` or with an unknown `value`.
pub fn parse(text: &str, last_duration_s: f64) -> Result<PhonemeTrack, FormatError> {
    let mut marks: Vec<(f64, Viseme)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        let v: Value = serde_json::from_str(line).map_err(|e| json_error(&e, i))?;
        let Value::Object(obj) = &v else {
            return Err(FormatError::syntax(
                line_no,
                format!("expected a speech-mark JSON object, found {}", short(&v)),
            ));
        };
        let kind = match obj.get("type") {
            Some(Value::String(s)) => s.as_str(),
            Some(other) => {
                return Err(FormatError::syntax(
                    line_no,
                    format!("\"type\" is not a string: {}", short(other)),
                ))
            }
            None => return Err(FormatError::syntax(line_no, "mark has no \"type\"")),
        };
        if kind != "viseme" {
            continue;
        }
        let ms = json_number(obj.get("time"), "time").map_err(|m| FormatError::syntax(line_no, m))?;
        if ms < 0.0 {
            return Err(FormatError::syntax(
                line_no,
                format!("\"time\" is negative: {ms}"),
            ));
        }
        let viseme = match obj.get("value") {
            Some(Value::String(s)) => polly_viseme(s).ok_or_else(|| {
                FormatError::syntax(
                    line_no,
                    format!(
                        "unknown Polly viseme {:?} (expected one of sil p t S T f k i r s u @ a e E o O)",
                        truncate(s, 20)
                    ),
                )
            })?,
            Some(other) => {
                return Err(FormatError::syntax(
                    line_no,
                    format!("\"value\" is not a string: {}", short(other)),
                ))
            }
            None => return Err(FormatError::syntax(line_no, "viseme mark has no \"value\"")),
        };
        if marks.len() >= super::MAX_PHONEME_INTERVALS {
            return Err(FormatError::syntax(line_no, super::too_many_intervals()));
        }
        marks.push((ms / 1000.0, viseme));
    }
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    let last = if last_duration_s.is_finite() {
        last_duration_s.max(0.0)
    } else {
        0.0
    };
    let items = marks
        .iter()
        .enumerate()
        .map(|(k, &(start_s, v))| TimedLabel {
            start_s,
            end_s: marks.get(k + 1).map_or(start_s + last, |n| n.0),
            label: Label::Viseme(v),
        })
        .collect();
    Ok(PhonemeTrack::from_items(items))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visemes_chain_and_others_are_skipped() {
        let text = r#"{"time":0,"type":"sentence","start":0,"end":5,"value":"Hi."}
{"time":0,"type":"word","start":0,"end":2,"value":"Hi"}
{"time":0,"type":"viseme","value":"k"}
{"time":120,"type":"viseme","value":"a"}
{"time":300,"type":"viseme","value":"sil"}"#;
        let t = parse(text, 0.1).unwrap();
        assert_eq!(t.items.len(), 3);
        assert_eq!(t.items[0].label, Label::Viseme(Viseme::Gk));
        assert!((t.items[0].end_s - 0.12).abs() < 1e-12);
        assert!((t.items[2].end_s - 0.4).abs() < 1e-12);
        assert!(t.items[2].label.is_silence());
    }

    #[test]
    fn errors() {
        let e = parse("{\"time\":0,\"type\":\"viseme\",\"value\":\"p\"}\n[1]", 0.1).unwrap_err();
        assert_eq!(e.line(), Some(2));
        let e = parse("{\"time\":0,\"type\":\"viseme\",\"value\":\"Q\"}", 0.1).unwrap_err();
        assert!(e.message().contains("unknown Polly viseme"), "{e}");
        let e = parse("\n{\"time\":-5,\"type\":\"viseme\",\"value\":\"p\"}", 0.1).unwrap_err();
        assert_eq!(e.line(), Some(2));
        let e = parse("{\"time\":0,\"value\":\"p\"}", 0.1).unwrap_err();
        assert!(e.message().contains("type"));
        let e = parse("{\"time\":0,\"type\":\"viseme\",", 0.1).unwrap_err();
        assert_eq!(e.line(), Some(1));
    }
}
