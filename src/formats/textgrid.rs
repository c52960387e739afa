//! Praat TextGrid, long and short text forms.
//!
//! Both forms are read the way Praat reads them: as a stream of values (numbers, quoted
//! strings, `<exists>`/`<absent>` flags) in a fixed order, skipping everything else — the
//! long form's `xmin =` labels, `item [1]:` headers (text in brackets is skipped) and `!`
//! comments. So `xmin = 0` and a bare `0` line mean the same. Quoted strings may span lines;
//! `""` inside a string is one `"`.
//!
//! The phone tier is, unless [`super::ParseOptions::tier`] names one: the first interval tier
//! named `phones`, `phone`, `phonemes`, `phoneme` or `MAU` (MAUS), case-insensitively; else
//! the first whose name ends in ` - phones` (MFA with several speakers). MFA and
//! `pocketsphinx_to_textgrid` both write `phones`. Empty intervals and fillers become
//! [`Label::Silence`] (see [`super::is_silence_marker`]); they are kept, not dropped.
//!
//! UTF-16 files are decoded by [`super::decode_text`] before they reach [`parse`].
//!
//! Thread safety: plain functions over borrowed text; any thread.

use super::{truncate, FormatError, FormatErrorKind, Label, PhonemeTrack, TimedLabel};

/// One value of the Praat text stream, with the line it started on.
#[derive(Debug)]
enum Tok {
    Num(f64),
    Str(String),
    Flag(bool),
}

struct Lexer<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Self {
        Lexer {
            chars: text.chars().peekable(),
            line: 1,
        }
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.chars.next();
        if c == Some('\n') {
            self.line += 1;
        }
        c
    }

    /// The next value and its line, `None` at the end.
    fn next_tok(&mut self) -> Result<Option<(Tok, usize)>, FormatError> {
        loop {
            let Some(&c) = self.chars.peek() else {
                return Ok(None);
            };
            let line = self.line;
            match c {
                '"' => {
                    self.bump();
                    let mut s = String::new();
                    loop {
                        match self.bump() {
                            None => {
                                return Err(FormatError::syntax(
                                    line,
                                    "unterminated string (missing closing quote)",
                                ))
                            }
                            Some('"') => {
                                if self.chars.peek() == Some(&'"') {
                                    self.bump();
                                    s.push('"');
                                } else {
                                    return Ok(Some((Tok::Str(s), line)));
                                }
                            }
                            Some(ch) => s.push(ch),
                        }
                    }
                }
                '!' => {
                    while let Some(ch) = self.bump() {
                        if ch == '\n' {
                            break;
                        }
                    }
                }
                '[' => {
                    while let Some(ch) = self.bump() {
                        if ch == ']' {
                            break;
                        }
                    }
                }
                '<' => {
                    self.bump();
                    let mut word = String::new();
                    while let Some(&ch) = self.chars.peek() {
                        self.bump();
                        if ch == '>' {
                            break;
                        }
                        if word.len() > 16 || ch == '\n' {
                            return Err(FormatError::syntax(line, "unterminated <flag>"));
                        }
                        word.push(ch);
                    }
                    return match word.as_str() {
                        "exists" => Ok(Some((Tok::Flag(true), line))),
                        "absent" => Ok(Some((Tok::Flag(false), line))),
                        w => Err(FormatError::syntax(
                            line,
                            format!("unknown flag <{}>", truncate(w, 20)),
                        )),
                    };
                }
                c if c.is_ascii_digit() || c == '-' || c == '+' || c == '.' => {
                    let mut s = String::new();
                    while let Some(&ch) = self.chars.peek() {
                        if ch.is_ascii_alphanumeric() || matches!(ch, '-' | '+' | '.') {
                            s.push(ch);
                            self.bump();
                        } else {
                            break;
                        }
                    }
                    return match s.parse::<f64>() {
                        Ok(x) => Ok(Some((Tok::Num(x), line))),
                        Err(_) => Err(FormatError::syntax(
                            line,
                            format!("malformed number {:?}", truncate(&s, 40)),
                        )),
                    };
                }
                _ => {
                    self.bump();
                }
            }
        }
    }
}

struct Reader<'a> {
    lex: Lexer<'a>,
}

impl Reader<'_> {
    fn next(&mut self, what: &str) -> Result<(Tok, usize), FormatError> {
        match self.lex.next_tok()? {
            Some(tok) => Ok(tok),
            None => Err(FormatError::syntax(
                self.lex.line,
                format!("file ends early: expected {what} (truncated TextGrid?)"),
            )),
        }
    }

    fn num(&mut self, what: &str) -> Result<(f64, usize), FormatError> {
        match self.next(what)? {
            (Tok::Num(x), l) if x.is_finite() => Ok((x, l)),
            (Tok::Num(_), l) => Err(FormatError::syntax(l, format!("{what} is not finite"))),
            (t, l) => Err(FormatError::syntax(
                l,
                format!("expected {what} (a number), found {}", describe(&t)),
            )),
        }
    }

    fn count(&mut self, what: &str) -> Result<usize, FormatError> {
        let (x, l) = self.num(what)?;
        if x < 0.0 || x.fract() != 0.0 || x > 1e9 {
            return Err(FormatError::syntax(
                l,
                format!("{what} must be a whole number, found {x}"),
            ));
        }
        Ok(x as usize)
    }

    fn string(&mut self, what: &str) -> Result<(String, usize), FormatError> {
        match self.next(what)? {
            (Tok::Str(s), l) => Ok((s, l)),
            (t, l) => Err(FormatError::syntax(
                l,
                format!("expected {what} (a quoted string), found {}", describe(&t)),
            )),
        }
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(x) => format!("number {x}"),
        Tok::Str(s) => format!("string {:?}", truncate(s, 30)),
        Tok::Flag(true) => "<exists>".into(),
        Tok::Flag(false) => "<absent>".into(),
    }
}

/// An interval or point tier as read.
struct Tier {
    name: String,
    interval: bool,
    /// (xmin, xmax, text); xmax = xmin for points.
    items: Vec<(f64, f64, String)>,
}

fn read_tiers(text: &str) -> Result<Vec<Tier>, FormatError> {
    let head = text.trim_start();
    if head.starts_with("File type = \"ooBinaryFile\"") {
        return Err(FormatError::syntax(
            1,
            "binary TextGrid is not supported; save it as a text file in Praat",
        ));
    }
    let mut r = Reader {
        lex: Lexer::new(text),
    };
    let (file_type, l) = r
        .string("File type \"ooTextFile\"")
        .map_err(|_| FormatError::syntax(1, "not a TextGrid: missing File type = \"ooTextFile\""))?;
    if file_type != "ooTextFile" {
        return Err(FormatError::syntax(
            l,
            format!("not a text TextGrid: File type is {:?}", truncate(&file_type, 30)),
        ));
    }
    let (class, l) = r.string("Object class \"TextGrid\"")?;
    if !class.starts_with("TextGrid") {
        return Err(FormatError::syntax(
            l,
            format!(
                "Object class is {:?}, expected \"TextGrid\"",
                truncate(&class, 30)
            ),
        ));
    }
    r.num("xmin")?;
    r.num("xmax")?;
    let n_tiers = match r.next("tiers? <exists> or the tier count")? {
        (Tok::Flag(false), _) => 0,
        (Tok::Flag(true), _) => r.count("size (tier count)")?,
        (Tok::Num(x), _) if x >= 0.0 && x.fract() == 0.0 && x <= 1e9 => x as usize,
        (t, l) => {
            return Err(FormatError::syntax(
                l,
                format!("expected the tier count, found {}", describe(&t)),
            ))
        }
    };
    let mut tiers = Vec::new();
    for ti in 1..=n_tiers {
        let (class, l) = r.string(&format!("tier {ti} class"))?;
        let interval = match class.as_str() {
            "IntervalTier" => true,
            "TextTier" => false,
            other => {
                return Err(FormatError::syntax(
                    l,
                    format!(
                        "tier {ti}: unknown class {:?} (expected \"IntervalTier\" or \"TextTier\")",
                        truncate(other, 30)
                    ),
                ))
            }
        };
        let (name, _) = r.string(&format!("tier {ti} name"))?;
        r.num(&format!("tier {ti} xmin"))?;
        r.num(&format!("tier {ti} xmax"))?;
        let n = r.count(&format!("tier {ti} size"))?;
        // Do not trust the declared size for allocation.
        let mut items = Vec::with_capacity(n.min(4096));
        for k in 1..=n {
            if interval {
                let (xmin, l) = r.num(&format!("tier {ti} interval {k} xmin"))?;
                let (xmax, _) = r.num(&format!("tier {ti} interval {k} xmax"))?;
                let (text, _) = r.string(&format!("tier {ti} interval {k} text"))?;
                if xmax < xmin {
                    return Err(FormatError::syntax(
                        l,
                        format!("tier {ti} interval {k}: xmax {xmax} is before xmin {xmin}"),
                    ));
                }
                if items.len() >= super::MAX_PHONEME_INTERVALS {
                    return Err(FormatError::syntax(l, super::too_many_intervals()));
                }
                items.push((xmin, xmax, text));
            } else {
                let (t, l) = r.num(&format!("tier {ti} point {k} time"))?;
                if items.len() >= super::MAX_PHONEME_INTERVALS {
                    return Err(FormatError::syntax(l, super::too_many_intervals()));
                }
                let (mark, _) = r.string(&format!("tier {ti} point {k} mark"))?;
                items.push((t, t, mark));
            }
        }
        tiers.push(Tier {
            name,
            interval,
            items,
        });
    }
    if let Some((t, l)) = r.lex.next_tok()? {
        return Err(FormatError::syntax(
            l,
            format!(
                "unexpected {} after the last of {n_tiers} tiers (wrong tier or interval count?)",
                describe(&t)
            ),
        ));
    }
    Ok(tiers)
}

const DEFAULT_TIER_NAMES: [&str; 5] = ["phones", "phone", "phonemes", "phoneme", "MAU"];

fn pick_tier<'t>(tiers: &'t [Tier], wanted: Option<&str>) -> Result<&'t Tier, FormatError> {
    let found = match wanted {
        Some(w) => tiers
            .iter()
            .find(|t| t.name == w)
            .or_else(|| tiers.iter().find(|t| t.name.eq_ignore_ascii_case(w.trim())))
            .or_else(|| {
                let idx: usize = w.trim().trim_start_matches('#').parse().ok()?;
                tiers.get(idx.checked_sub(1)?)
            }),
        None => DEFAULT_TIER_NAMES
            .iter()
            .find_map(|n| {
                tiers
                    .iter()
                    .find(|t| t.interval && t.name.trim().eq_ignore_ascii_case(n))
            })
            .or_else(|| {
                tiers
                    .iter()
                    .find(|t| t.interval && t.name.trim().to_ascii_lowercase().ends_with(" - phones"))
            }),
    };
    match found {
        Some(t) if !t.interval => Err(FormatError::new(
            FormatErrorKind::NoPhoneTier,
            None,
            format!(
                "tier {:?} is a point tier (TextTier); phones need an interval tier",
                t.name
            ),
        )),
        Some(t) => Ok(t),
        None => {
            let names: Vec<String> = tiers.iter().map(|t| format!("{:?}", t.name)).collect();
            let present = if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            };
            let asked = match wanted {
                Some(w) => format!("no tier named {w:?} (nor with that 1-based index)"),
                None => "no phone tier (looked for \"phones\", \"phone\", \"phonemes\", \
                         \"phoneme\", \"MAU\", \"<speaker> - phones\"; choose one with the \
                         tier option)"
                    .to_string(),
            };
            Err(FormatError::new(
                FormatErrorKind::NoPhoneTier,
                None,
                format!("{asked}; tiers present: {present}"),
            ))
        }
    }
}

/// Parses a TextGrid (long or short text form) and returns its phone tier.
///
/// `tier` overrides the tier choice (see [`super::ParseOptions::tier`]).
///
/// # Errors
///
/// Malformed or truncated text (with the line), a binary TextGrid, or no phone tier (the
/// message lists the tiers present).
pub fn parse(text: &str, tier: Option<&str>) -> Result<PhonemeTrack, FormatError> {
    let tiers = read_tiers(text)?;
    let t = pick_tier(&tiers, tier)?;
    let items = t
        .items
        .iter()
        .map(|(a, b, s)| TimedLabel {
            start_s: *a,
            end_s: *b,
            label: Label::from_symbol(s, None),
        })
        .collect();
    Ok(PhonemeTrack::from_items(items))
}

/// The names of all tiers in a TextGrid, in file order (for a CLI's `--tier` help).
///
/// # Errors
///
/// As [`parse`], minus the tier choice.
pub fn tier_names(text: &str) -> Result<Vec<String>, FormatError> {
    Ok(read_tiers(text)?.into_iter().map(|t| t.name).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHORT: &str = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n0.3\n\
        <exists>\n1\n\"IntervalTier\"\n\"phones\"\n0\n0.3\n2\n0\n0.1\n\"\"\n0.1\n0.3\n\"a\"\"b\"\n";

    #[test]
    fn short_form_with_escaped_quote() {
        let t = parse(SHORT, None).unwrap();
        assert_eq!(t.items.len(), 2);
        assert_eq!(t.items[0].label, Label::Silence);
        assert_eq!(
            t.items[1].label,
            Label::Phoneme {
                symbol: "a\"b".into(),
                stress: None
            }
        );
    }

    #[test]
    fn truncated_and_wrong_counts() {
        let cut = &SHORT[..SHORT.len() - 12];
        let e = parse(cut, None).unwrap_err();
        assert!(e.message().contains("ends early"), "{e}");
        let extra = format!("{SHORT}0.3\n0.4\n\"x\"\n");
        assert!(parse(&extra, None).is_err());
        let e = parse(SHORT, Some("words")).unwrap_err();
        assert!(e.message().contains("\"phones\""), "{e}");
        assert_eq!(e.kind(), FormatErrorKind::NoPhoneTier);
        assert!(parse(SHORT, Some("#1")).is_ok());
    }
}
