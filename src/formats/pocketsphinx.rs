//! PocketSphinx 5 alignment JSON (`pocketsphinx -phone_align yes align audio.wav "text"`).
//!
//! One JSON object per utterance (several may follow each other, one per line):
//!
//! ```json
//! {"b":0.000,"d":1.028,"p":1.000,"t":"hello world","w":[
//!   {"b":0.000,"d":0.300,"p":1.000,"t":"hello","w":[{"b":0.000,"d":0.060,"p":1.000,"t":"HH"}, …]},
//!   {"b":0.690,"d":0.330,"p":1.000,"t":"<sil>","w":[{"b":0.690,"d":0.330,"p":1.000,"t":"SIL"}]}]}
//! ```
//!
//! `b` is the begin and `d` the duration, in seconds; `t` the text. Words are in the
//! utterance's `w`, phones in each word's `w` (a phone's own `w`, from `-state_align`, is
//! ignored). Fillers (`<sil>`, `(NULL)`, `[NOISE]`, `SIL`, `+BREATH+` …) are
//! [`Label::Silence`]; a filler word without phones is one silence interval. A real word
//! without phones means the alignment ran without `-phone_align yes`, which is an error.
//! Times are taken as written (absolute on the audio clock).
//!
//! Thread safety: plain functions over borrowed text; any thread.

use serde_json::{Map, Value};

use super::{
    is_silence_marker, json_error, json_number, short, truncate, FormatError, Label, PhonemeTrack, TimedLabel,
};

/// Parses one or more utterance objects.
///
/// # Errors
///
/// Invalid JSON (with serde's line and column), a value that is not an object, a missing or
/// non-numeric `b`/`d`, a negative `d`, a non-string `t`, a non-array `w`, or a word without
/// phones. Messages name the JSON path (`w[1].w[0].d`) and the utterance's first line.
pub fn parse(text: &str) -> Result<PhonemeTrack, FormatError> {
    let mut items = Vec::new();
    let mut stream = serde_json::Deserializer::from_str(text).into_iter::<Value>();
    // Line bookkeeping is incremental: `counted` bytes hold `line - 1` newlines.
    let (mut counted, mut line) = (0usize, 1usize);
    loop {
        let offset = stream.byte_offset();
        let value = match stream.next() {
            None => break,
            Some(Ok(v)) => v,
            Some(Err(e)) => return Err(json_error(&e, 0)),
        };
        // The value starts at the first non-blank byte after `offset`.
        let rest = text.get(offset..).unwrap_or("");
        let start = offset + (rest.len() - rest.trim_start().len());
        let skipped = text.as_bytes().get(counted..start).unwrap_or(&[]);
        line += skipped.iter().filter(|&&b| b == b'\n').count();
        counted = start.max(counted);
        let end = stream.byte_offset();
        utterance(&value, &mut items).map_err(|m| FormatError::syntax(line, m))?;
        let body = text.as_bytes().get(counted..end).unwrap_or(&[]);
        line += body.iter().filter(|&&b| b == b'\n').count();
        counted = end.max(counted);
    }
    Ok(PhonemeTrack::from_items(items))
}

fn object<'v>(v: &'v Value, path: &str) -> Result<&'v Map<String, Value>, String> {
    v.as_object().ok_or_else(|| {
        let at = if path.is_empty() { "utterance" } else { path };
        format!("{at}: expected a JSON object, found {}", short(v))
    })
}

fn segment(obj: &Map<String, Value>, path: &str) -> Result<(f64, f64, String), String> {
    let p = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    let b = json_number(obj.get("b"), &p("b"))?;
    let d = json_number(obj.get("d"), &p("d"))?;
    if d < 0.0 {
        return Err(format!("\"{}\" is negative: {d}", p("d")));
    }
    let t = match obj.get("t") {
        None => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => return Err(format!("\"{}\" is not a string: {}", p("t"), short(v))),
    };
    Ok((b, b + d, t))
}

fn children<'v>(obj: &'v Map<String, Value>, path: &str) -> Result<Option<&'v [Value]>, String> {
    match obj.get("w") {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Array(a)) => Ok(Some(a)),
        Some(v) => Err(format!(
            "\"{}\" is not an array: {}",
            if path.is_empty() {
                "w".to_string()
            } else {
                format!("{path}.w")
            },
            short(v)
        )),
    }
}

fn utterance(v: &Value, items: &mut Vec<TimedLabel>) -> Result<(), String> {
    let utt = object(v, "")?;
    segment(utt, "")?;
    let Some(words) = children(utt, "")? else {
        return Ok(());
    };
    for (wi, w) in words.iter().enumerate() {
        let wpath = format!("w[{wi}]");
        let word = object(w, &wpath)?;
        let (wb, we, wt) = segment(word, &wpath)?;
        match children(word, &wpath)? {
            Some(phones) if !phones.is_empty() => {
                for (pi, ph) in phones.iter().enumerate() {
                    let ppath = format!("{wpath}.w[{pi}]");
                    let (b, e, t) = segment(object(ph, &ppath)?, &ppath)?;
                    items.push(TimedLabel {
                        start_s: b,
                        end_s: e,
                        label: Label::from_symbol(&t, None),
                    });
                }
            }
            _ if is_silence_marker(&wt) => items.push(TimedLabel {
                start_s: wb,
                end_s: we,
                label: Label::Silence,
            }),
            _ => {
                return Err(format!(
                    "{wpath}: word {:?} has no phones (run pocketsphinx with -phone_align yes)",
                    truncate(&wt, 30)
                ))
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_utterances_and_fillers() {
        let text = r#"{"b":0,"d":0.3,"t":"a","w":[{"b":0,"d":0.1,"t":"<sil>"},{"b":0.1,"d":0.2,"t":"a","w":[{"b":0.1,"d":0.2,"t":"AH"}]}]}
{"b":1,"d":0.2,"t":"b","w":[{"b":1.0,"d":0.2,"t":"(NULL)"}]}"#;
        let t = parse(text).unwrap();
        assert_eq!(t.items.len(), 3);
        assert_eq!(t.items[0].label, Label::Silence);
        assert_eq!(t.items[2].label, Label::Silence);
        assert!((t.items[1].end_s - 0.3).abs() < 1e-12);
    }

    #[test]
    fn errors_name_path_and_line() {
        let text = "{\"b\":0,\"d\":1,\"w\":[]}\n{\"b\":0,\"d\":1,\"w\":[{\"b\":0,\"d\":\"x\",\"t\":\"hi\"}]}";
        let e = parse(text).unwrap_err();
        assert_eq!(e.line(), Some(2));
        assert!(e.message().contains("w[0].d"), "{e}");
        let e = parse("{\"b\":0,\"d\":1,\"w\":[{\"b\":0,\"d\":1,\"t\":\"hi\"}]}").unwrap_err();
        assert!(e.message().contains("phone_align"), "{e}");
        // Pretty-printed utterances: the error names the line the bad utterance starts on.
        let ok = "{\n \"b\": 0,\n \"d\": 1,\n \"w\": []\n}\n";
        let text = format!("{ok}{ok}\n{{\"b\":\"x\",\"d\":1}}");
        let e = parse(&text).unwrap_err();
        assert_eq!(e.line(), Some(12), "{e}");
        assert!(parse("[1,2]").is_err());
        assert!(parse("{\"b\":0,\"d\":1,\"w\":[").is_err());
    }
}
