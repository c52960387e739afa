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

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use super::{is_silence_marker, json_error, truncate, FormatError, Label, PhonemeTrack, TimedLabel};

/// Parses one or more utterance objects.
///
/// The JSON is read as a stream of events straight into the intervals (no JSON tree is
/// built), so memory is the text plus the intervals: a 68 MB alignment takes a small multiple
/// of its size, not the twenty-odd times a `serde_json::Value` tree costs.
///
/// # Errors
///
/// Invalid JSON (with serde's line and column), a value that is not an object, a missing or
/// non-numeric `b`/`d`, a negative `d`, a non-string `t`, a non-array `w`, or a word without
/// phones. Messages name the JSON path (`w[1].w[0].d`) and the line where the problem is.
pub fn parse(text: &str) -> Result<PhonemeTrack, FormatError> {
    let mut items = Vec::new();
    let stream = serde_json::Deserializer::from_str(text).into_iter::<Utterance>();
    for utterance in stream {
        let utterance = utterance.map_err(|e| json_error(&e, 0))?;
        items.extend(utterance.items);
    }
    Ok(PhonemeTrack::from_items(items))
}

/// Where in an utterance a value is, for messages (`w[1].w[0].d`); built only on an error.
#[derive(Clone, Copy)]
enum At {
    Utterance,
    Word(usize),
    Phone(usize, usize),
}

impl At {
    /// The path of key `k` inside this object (`"b"`, `"w[2].b"`).
    fn key(self, k: &str) -> String {
        match self {
            At::Utterance => k.to_string(),
            other => format!("{other}.{k}"),
        }
    }
}

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            At::Utterance => f.write_str("utterance"),
            At::Word(w) => write!(f, "w[{w}]"),
            At::Phone(w, p) => write!(f, "w[{w}].w[{p}]"),
        }
    }
}

/// How a value that has the wrong type looks, for messages (like the 40-character excerpt of
/// the old tree-based reader, without building the tree).
fn looks(unexp: de::Unexpected<'_>) -> String {
    match unexp {
        de::Unexpected::Str(s) => format!("{:?}", truncate(s, 38)),
        de::Unexpected::Map => "{…}".into(),
        de::Unexpected::Seq => "[…]".into(),
        de::Unexpected::Unit => "null".into(),
        de::Unexpected::Bool(b) => b.to_string(),
        de::Unexpected::Float(x) => x.to_string(),
        de::Unexpected::Unsigned(x) => x.to_string(),
        de::Unexpected::Signed(x) => x.to_string(),
        other => other.to_string(),
    }
}

/// Implements the `visit_*` methods for the JSON types a visitor does not accept, each
/// reporting `$msg(self, found)`.
macro_rules! refuse_others {
    ($($method:ident($($arg:ident: $ty:ty)?) => $unexp:expr;)*) => {
        $(
            fn $method<E: de::Error>(self, $($arg: $ty)?) -> Result<Self::Value, E> {
                Err(E::custom(self.refuse(looks($unexp))))
            }
        )*
    };
}

/// A finite number at `path`.
struct Num {
    at: At,
    key: &'static str,
}

impl Num {
    fn refuse(&self, found: String) -> String {
        format!("\"{}\" is not a number: {found}", self.at.key(self.key))
    }
}

impl<'de> DeserializeSeed<'de> for Num {
    type Value = f64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<f64, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Num {
    type Value = f64;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number")
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<f64, E> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(E::custom(format!("\"{}\" is not finite", self.at.key(self.key))))
        }
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> Result<f64, E> {
        Ok(x as f64)
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> Result<f64, E> {
        Ok(x as f64)
    }
    refuse_others! {
        visit_str(s: &str) => de::Unexpected::Str(s);
        visit_bool(b: bool) => de::Unexpected::Bool(b);
        visit_unit() => de::Unexpected::Unit;
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<f64, A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Map))))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<f64, A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Seq))))
    }
}

/// A string at `path`.
struct Text {
    at: At,
}

impl Text {
    fn refuse(&self, found: String) -> String {
        format!("\"{}\" is not a string: {found}", self.at.key("t"))
    }
}

impl<'de> DeserializeSeed<'de> for Text {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Text {
    type Value = String;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a string")
    }
    fn visit_str<E: de::Error>(self, s: &str) -> Result<String, E> {
        Ok(s.to_string())
    }
    refuse_others! {
        visit_f64(x: f64) => de::Unexpected::Float(x);
        visit_u64(x: u64) => de::Unexpected::Unsigned(x);
        visit_i64(x: i64) => de::Unexpected::Signed(x);
        visit_bool(b: bool) => de::Unexpected::Bool(b);
        visit_unit() => de::Unexpected::Unit;
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<String, A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Map))))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<String, A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Seq))))
    }
}

/// An object's `b`, `d` and `t`, with its `w` handed to `children`.
#[derive(Default)]
struct Segment {
    b: Option<f64>,
    d: Option<f64>,
    t: Option<String>,
}

impl Segment {
    /// `(start, end, text)`, or the message for a missing or negative field.
    fn check(self, at: At) -> Result<(f64, f64, String), String> {
        let b = self.b.ok_or_else(|| format!("missing \"{}\"", at.key("b")))?;
        let d = self.d.ok_or_else(|| format!("missing \"{}\"", at.key("d")))?;
        if d < 0.0 {
            return Err(format!("\"{}\" is negative: {d}", at.key("d")));
        }
        Ok((b, b + d, self.t.unwrap_or_default()))
    }
}

/// Reads an object's keys: `b`, `d`, `t` into the segment, `w` through `w`, the rest skipped.
fn read_object<'de, A, W>(mut map: A, at: At, mut w: W) -> Result<Segment, A::Error>
where
    A: MapAccess<'de>,
    W: FnMut(&mut A) -> Result<(), A::Error>,
{
    let mut seg = Segment::default();
    while let Some(key) = map.next_key::<Key>()? {
        match key {
            Key::B => seg.b = Some(map.next_value_seed(Num { at, key: "b" })?),
            Key::D => seg.d = Some(map.next_value_seed(Num { at, key: "d" })?),
            Key::T => seg.t = Some(map.next_value_seed(Text { at })?),
            Key::W => w(&mut map)?,
            Key::Other => {
                map.next_value::<IgnoredAny>()?;
            }
        }
    }
    Ok(seg)
}

/// An object key, read without allocating.
enum Key {
    B,
    D,
    T,
    W,
    Other,
}

impl<'de> de::Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a key")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Key, E> {
                Ok(match s {
                    "b" => Key::B,
                    "d" => Key::D,
                    "t" => Key::T,
                    "w" => Key::W,
                    _ => Key::Other,
                })
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

/// One utterance's intervals.
struct Utterance {
    items: Vec<TimedLabel>,
}

impl<'de> de::Deserialize<'de> for Utterance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UtteranceVisitor)
    }
}

struct UtteranceVisitor;

impl UtteranceVisitor {
    fn refuse(&self, found: String) -> String {
        format!("utterance: expected a JSON object, found {found}")
    }
}

impl<'de> Visitor<'de> for UtteranceVisitor {
    type Value = Utterance;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an utterance object")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Utterance, A::Error> {
        let mut items = Vec::new();
        let seg = read_object(map, At::Utterance, |m| {
            m.next_value_seed(List {
                kind: ListKind::Words,
                items: &mut items,
            })
        })?;
        seg.check(At::Utterance).map_err(de::Error::custom)?;
        Ok(Utterance { items })
    }
    refuse_others! {
        visit_str(s: &str) => de::Unexpected::Str(s);
        visit_f64(x: f64) => de::Unexpected::Float(x);
        visit_u64(x: u64) => de::Unexpected::Unsigned(x);
        visit_i64(x: i64) => de::Unexpected::Signed(x);
        visit_bool(b: bool) => de::Unexpected::Bool(b);
        visit_unit() => de::Unexpected::Unit;
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Utterance, A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Seq))))
    }
}

#[derive(Clone, Copy)]
enum ListKind {
    /// An utterance's words.
    Words,
    /// Word `w`'s phones.
    Phones(usize),
}

/// A `w` array: words (each pushed as its phones or a silence) or phones (pushed as they are).
struct List<'a> {
    kind: ListKind,
    items: &'a mut Vec<TimedLabel>,
}

impl List<'_> {
    fn refuse(&self, found: String) -> String {
        let path = match self.kind {
            ListKind::Words => "w".to_string(),
            ListKind::Phones(w) => format!("w[{w}].w"),
        };
        format!("\"{path}\" is not an array: {found}")
    }
}

impl<'de> DeserializeSeed<'de> for List<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for List<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array")
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Ok(()) // `"w": null` is no children
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut i = 0;
        loop {
            let at = match self.kind {
                ListKind::Words => At::Word(i),
                ListKind::Phones(w) => At::Phone(w, i),
            };
            let seed = Element {
                at,
                items: &mut *self.items,
            };
            if seq.next_element_seed(seed)?.is_none() {
                return Ok(());
            }
            i += 1;
        }
    }
    refuse_others! {
        visit_str(s: &str) => de::Unexpected::Str(s);
        visit_f64(x: f64) => de::Unexpected::Float(x);
        visit_u64(x: u64) => de::Unexpected::Unsigned(x);
        visit_i64(x: i64) => de::Unexpected::Signed(x);
        visit_bool(b: bool) => de::Unexpected::Bool(b);
    }
    fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Map))))
    }
}

/// One word (`At::Word`) or phone (`At::Phone`) object.
struct Element<'a> {
    at: At,
    items: &'a mut Vec<TimedLabel>,
}

impl Element<'_> {
    fn refuse(&self, found: String) -> String {
        format!("{}: expected a JSON object, found {found}", self.at)
    }
}

impl<'de> DeserializeSeed<'de> for Element<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Element<'_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an object")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<(), A::Error> {
        match self.at {
            At::Word(wi) => {
                // The word's phones go straight into the track; the word itself decides after
                // its last key whether it may have none.
                let before = self.items.len();
                let seg = read_object(map, self.at, |m| {
                    m.next_value_seed(List {
                        kind: ListKind::Phones(wi),
                        items: &mut *self.items,
                    })
                })?;
                let (b, e, t) = seg.check(self.at).map_err(de::Error::custom)?;
                if self.items.len() == before {
                    if !is_silence_marker(&t) {
                        return Err(de::Error::custom(format!(
                            "{}: word {:?} has no phones (run pocketsphinx with -phone_align yes)",
                            self.at,
                            truncate(&t, 30)
                        )));
                    }
                    if self.items.len() >= super::MAX_PHONEME_INTERVALS {
                        return Err(de::Error::custom(super::too_many_intervals()));
                    }
                    self.items.push(TimedLabel {
                        start_s: b,
                        end_s: e,
                        label: Label::Silence,
                    });
                }
                Ok(())
            }
            at => {
                // A phone; its own `w` (from `-state_align`) is skipped.
                let seg = read_object(map, at, |m| m.next_value::<IgnoredAny>().map(|_| ()))?;
                let (b, e, t) = seg.check(at).map_err(de::Error::custom)?;
                if self.items.len() >= super::MAX_PHONEME_INTERVALS {
                    return Err(de::Error::custom(super::too_many_intervals()));
                }
                self.items.push(TimedLabel {
                    start_s: b,
                    end_s: e,
                    label: Label::from_symbol(&t, None),
                });
                Ok(())
            }
        }
    }
    refuse_others! {
        visit_str(s: &str) => de::Unexpected::Str(s);
        visit_f64(x: f64) => de::Unexpected::Float(x);
        visit_u64(x: u64) => de::Unexpected::Unsigned(x);
        visit_i64(x: i64) => de::Unexpected::Signed(x);
        visit_bool(b: bool) => de::Unexpected::Bool(b);
        visit_unit() => de::Unexpected::Unit;
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(self.refuse(looks(de::Unexpected::Seq))))
    }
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
