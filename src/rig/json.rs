//! Custom rigs from JSON. The shape is documented on [`Rig::from_json`].

use serde_json::{Map, Value};

use super::{check_weight, Builder, Rig, RigError, Source};

const KEYS: [&str; 3] = ["name", "channels", "map"];

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn source_names() -> String {
    let names: Vec<&str> = Source::ALL.iter().map(|s| s.name()).collect();
    names.join(" ")
}

/// One `[channel, weight]` (or `{"channel": …, "weight": …}`) pair.
fn pair<'v>(v: &'v Value, at: &str) -> Result<(&'v str, f64), RigError> {
    let (ch, w, ch_at, w_at) = match v {
        Value::Array(a) if a.len() == 2 => (&a[0], &a[1], format!("{at}[0]"), format!("{at}[1]")),
        Value::Array(a) => {
            return Err(RigError::new(
                at,
                format!("expected a [channel, weight] pair, found an array of {}", a.len()),
            ))
        }
        Value::Object(o) => {
            if let Some(k) = o.keys().find(|k| *k != "channel" && *k != "weight") {
                return Err(RigError::new(
                    format!("{at}.{k}"),
                    "unknown key (expected \"channel\" and \"weight\")",
                ));
            }
            match (o.get("channel"), o.get("weight")) {
                (Some(c), Some(w)) => (c, w, format!("{at}.channel"), format!("{at}.weight")),
                _ => {
                    return Err(RigError::new(
                        at,
                        "a pair object needs both \"channel\" and \"weight\"",
                    ))
                }
            }
        }
        other => {
            return Err(RigError::new(
                at,
                format!("expected a [channel, weight] pair, found {}", kind(other)),
            ))
        }
    };
    let Value::String(ch) = ch else {
        return Err(RigError::new(
            ch_at,
            format!("channel must be a string, found {}", kind(ch)),
        ));
    };
    if ch.trim().is_empty() {
        return Err(RigError::new(ch_at, "empty channel name"));
    }
    let Some(w) = w.as_f64() else {
        return Err(RigError::new(
            w_at,
            format!("weight must be a number, found {}", kind(w)),
        ));
    };
    check_weight(&w_at, w)?;
    Ok((ch, w))
}

impl Rig {
    /// A custom rig from JSON:
    ///
    /// ```json
    /// {
    ///   "name": "my-rig",
    ///   "channels": ["jawOpen", "mouthClose", "mouthStretchLeft"],
    ///   "map": {
    ///     "AAA": [["jawOpen", 0.7], ["mouthStretchLeft", 0.2]],
    ///     "MMM": [{"channel": "mouthClose", "weight": 0.8}],
    ///     "jaw": [["jawOpen", 1.0]]
    ///   }
    /// }
    /// ```
    ///
    /// - `map` (required, non-empty): source name ([`Source::from_name`]: a viseme such as
    ///   `AAA` or `Schwa`, or `jaw`, `lip`; case-insensitive) → list of `[channel, weight]`
    ///   pairs or `{"channel", "weight"}` objects. Weights are numbers in [0, 1]. An empty list
    ///   is allowed (the source drives nothing). Sources not listed drive nothing.
    /// - `channels` (optional): the output channels and their order; channels listed but never
    ///   mapped stay 0, and a pair naming an unlisted channel is an error. Without it, the
    ///   channels are those the map names, ordered by source (in [`Source::ALL`] order), then
    ///   by position in that source's list.
    /// - `name` (optional): the rig's name, default `"custom"`.
    ///
    /// [`Rig::to_json`] writes this shape, so a preset can be dumped and edited.
    ///
    /// # Errors
    ///
    /// Invalid JSON (with line and column), an unknown top-level key, an unknown source, the
    /// same source twice (`"AAA"` and `"aaa"`), a pair that is not `[string, number]`, an empty
    /// or non-string channel, a weight not finite or outside [0, 1], a duplicate
    /// (source, channel) pair, a duplicate name in `channels`, a channel missing from
    /// `channels`, an empty `map`, or no channels at all. [`RigError::at`] names the JSON path,
    /// e.g. `map.AAA[1][1]`.
    pub fn from_json(text: &str) -> Result<Rig, RigError> {
        let root: Value = serde_json::from_str(text).map_err(|e| RigError::Json {
            at: format!("line {} column {}", e.line(), e.column()),
            message: e.to_string(),
        })?;
        let Value::Object(root) = root else {
            return Err(RigError::new(
                "",
                format!("expected a JSON object, found {}", kind(&root)),
            ));
        };
        if let Some(k) = root.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(RigError::new(
                k.as_str(),
                "unknown key (expected \"name\", \"channels\", \"map\")",
            ));
        }
        let name = match root.get("name") {
            None => "custom",
            Some(Value::String(s)) => s.as_str(),
            Some(v) => {
                return Err(RigError::new(
                    "name",
                    format!("must be a string, found {}", kind(v)),
                ))
            }
        };
        let listed = match root.get("channels") {
            None => None,
            Some(Value::Array(a)) => {
                let mut names = Vec::with_capacity(a.len());
                for (i, c) in a.iter().enumerate() {
                    match c {
                        Value::String(s) => names.push(s.clone()),
                        other => {
                            return Err(RigError::new(
                                format!("channels[{i}]"),
                                format!("channel must be a string, found {}", kind(other)),
                            ))
                        }
                    }
                }
                Some(names)
            }
            Some(v) => {
                return Err(RigError::new(
                    "channels",
                    format!("must be an array of strings, found {}", kind(v)),
                ))
            }
        };
        let map: &Map<String, Value> = match root.get("map") {
            Some(Value::Object(m)) => m,
            Some(v) => {
                return Err(RigError::new(
                    "map",
                    format!("must be an object (source → pairs), found {}", kind(v)),
                ))
            }
            None => return Err(RigError::new("map", "missing (source → pairs)")),
        };
        if map.is_empty() {
            return Err(RigError::new(
                "map",
                "is empty: map at least one source to a channel",
            ));
        }
        let mut rows: Vec<(Source, &str, &Vec<Value>)> = Vec::with_capacity(map.len());
        for (key, value) in map {
            let at = format!("map.{key}");
            let Some(source) = Source::from_name(key) else {
                return Err(RigError::new(
                    at,
                    format!("unknown source {key:?}; sources: {}", source_names()),
                ));
            };
            if let Some((_, other, _)) = rows.iter().find(|r| r.0 == source) {
                return Err(RigError::new(
                    at,
                    format!("source {source} is already mapped as {other:?}"),
                ));
            }
            let Value::Array(pairs) = value else {
                return Err(RigError::new(
                    at,
                    format!(
                        "expected a list of [channel, weight] pairs, found {}",
                        kind(value)
                    ),
                ));
            };
            rows.push((source, key.as_str(), pairs));
        }
        // A map whose every list is empty has nothing to apply, and `to_json` would write it as
        // `"map": {}`, which this function refuses: refuse it here too (found by fuzzing).
        // (Without listed channels the builder's own "no channels" error says it better.)
        if listed.as_ref().is_some_and(|l| !l.is_empty()) && rows.iter().all(|r| r.2.is_empty()) {
            return Err(RigError::new(
                "map",
                "no source maps to any channel (every list of pairs is empty)",
            ));
        }
        rows.sort_by_key(|r| r.0.index());
        let auto = listed.is_none();
        let mut b = Builder::new(name, listed.unwrap_or_default())?;
        for (source, key, pairs) in rows {
            for (k, p) in pairs.iter().enumerate() {
                let at = format!("map.{key}[{k}]");
                let (ch, w) = pair(p, &at)?;
                if auto && !b.has_channel(ch) {
                    b.push_channel(ch);
                }
                b.add(&at, source, ch, w as f32)?;
            }
        }
        b.finish()
    }

    /// This rig as JSON in the [`Rig::from_json`] shape (pretty-printed, `channels` included,
    /// weights rounded to 6 decimals). Allocates.
    pub fn to_json(&self) -> String {
        let mut map = Map::new();
        for e in &self.table {
            let list = map
                .entry(e.source.name().to_string())
                .or_insert_with(|| Value::Array(Vec::new()));
            if let Value::Array(list) = list {
                let w = (f64::from(e.weight) * 1e6).round() / 1e6;
                let ch = self.channels.get(e.channel).cloned().unwrap_or_default();
                list.push(serde_json::json!([ch, w]));
            }
        }
        let root = serde_json::json!({
            "name": self.name,
            "channels": self.channels,
            "map": map,
        });
        serde_json::to_string_pretty(&root).unwrap_or_default()
    }
}
