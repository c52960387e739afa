//! `lipsync bake --html`: the preview page is self-contained (the WAV embedded byte for byte,
//! nothing from the network), and in headless Chromium its mouth is shut at the midpoint of
//! every bilabial, open at every open vowel, at the teeth for f/v, and narrower for rounded
//! vowels than for spread ones: read back from the page's state through `--dump-dom`.
//!
//! Needs Chromium (Debian package `chromium`; another binary through `LIPSYNC_CHROMIUM`). The
//! test fails, naming the package, when it is missing.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn data(name: &str) -> PathBuf {
    lipsync_testkit::harness::root()
        .join("tests/data/speech")
        .join(name)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lipsync-html-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// One TSV row: start, end, phoneme.
struct Phone {
    start: f64,
    end: f64,
    label: String,
}

impl Phone {
    fn mid(&self) -> f64 {
        0.5 * (self.start + self.end)
    }
    /// The middle of the first half: where a diphthong or r-coloured vowel shows its first part.
    fn first_half_mid(&self) -> f64 {
        self.start + 0.25 * (self.end - self.start)
    }
    fn dur(&self) -> f64 {
        self.end - self.start
    }
}

fn read_tsv(path: &Path) -> Vec<Phone> {
    std::fs::read_to_string(path)
        .expect("tsv")
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Phone {
                start: f[0].trim().parse().expect("start"),
                end: f[1].trim().parse().expect("end"),
                label: f[2].trim().to_string(),
            }
        })
        .collect()
}

/// Open monophthongs (midpoint) and phones that start open (midpoint of the first half).
const OPEN: [&str; 7] = ["ɑː", "ɑ", "æ", "ʌ", "a", "aː", "ɒ"];
const OPEN_FIRST: [&str; 4] = ["aɪ", "aʊ", "ɑːɹ", "ɑɹ"];
const BILABIAL: [&str; 3] = ["p", "b", "m"];
const LABIODENTAL: [&str; 2] = ["f", "v"];
const ROUNDED: [&str; 5] = ["ɔː", "ɔ", "oː", "uː", "u"];
const SPREAD: [&str; 3] = ["ɪ", "iː", "eɪ"];

fn chromium() -> String {
    std::env::var("LIPSYNC_CHROMIUM").unwrap_or_else(|_| "chromium".to_string())
}

/// Loads `url` in headless Chromium and returns the DOM after the scripts ran.
fn dump_dom(url: &str, profile: &Path) -> String {
    let bin = chromium();
    let mut child = Command::new(&bin)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--mute-audio",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run `{bin}` ({e}): this test needs headless Chromium, Debian package \
                 `chromium` (apt-get install chromium), or set LIPSYNC_CHROMIUM to a Chromium binary"
            )
        });
    // Read stdout on a thread so a large DOM cannot block the child; kill it after 90 s.
    let mut stdout = child.stdout.take().expect("stdout");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).map(|_| s)
    });
    let deadline = Instant::now() + Duration::from_secs(90);
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for chromium") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("`{bin} --headless --dump-dom {url}` did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let dom = reader.join().expect("reader thread").expect("chromium output");
    assert!(status.success(), "`{bin}` failed ({status}) on {url}");
    dom
}

/// The JSON text of `<pre id="ID" …>…</pre>` in a dumped DOM (HTML-unescaped).
fn pre_json(dom: &str, id: &str) -> Value {
    let open = format!("<pre id=\"{id}\"");
    let at = dom.find(&open).unwrap_or_else(|| {
        panic!(
            "no <pre id={id}> in the page's DOM:\n{}",
            &dom[..dom.len().min(2000)]
        )
    });
    let body = &dom[at..];
    let start = body.find('>').expect("tag end") + 1;
    let end = body.find("</pre>").expect("</pre>");
    let text = body[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("bad JSON in <pre id={id}> ({e}): {text}"))
}

fn num(state: &Value, key: &str) -> f64 {
    state[key]
        .as_f64()
        .unwrap_or_else(|| panic!("state has no number {key}: {state}"))
}

/// Standard base64 decoding (the page's audio), for comparing with the WAV file.
fn unbase64(text: &str) -> Vec<u8> {
    let value = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {}", char::from(c)),
        }
    };
    let bytes = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut n = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            n |= value(c) << (18 - 6 * k);
        }
        for k in 0..chunk.len().saturating_sub(1) {
            out.push((n >> (16 - 8 * k)) as u8);
        }
    }
    out
}

#[test]
fn preview_page_is_self_contained_and_its_mouth_follows_the_visemes() {
    let dir = temp_dir("preview");
    let (wav, tsv) = (data("male_normal.wav"), data("male_normal.tsv"));
    let page = dir.join("male_normal.html");
    let out = Command::new(env!("CARGO_BIN_EXE_lipsync"))
        .arg("bake")
        .arg(&wav)
        .arg("--phonemes")
        .arg(&tsv)
        .arg("--html")
        .arg(&page)
        .output()
        .expect("run lipsync");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    // Self-contained: the WAV byte for byte, and no address outside the page.
    let html = std::fs::read_to_string(&page).expect("page");
    let marker = "data:audio/wav;base64,";
    let at = html.find(marker).expect("an embedded WAV") + marker.len();
    let len = html[at..].find('"').expect("end of the data URL");
    assert_eq!(
        unbase64(&html[at..at + len]),
        std::fs::read(&wav).expect("wav"),
        "the embedded audio is not the WAV file"
    );
    for remote in [
        "http:",
        "https:",
        "//cdn",
        "@import",
        "fetch(",
        "XMLHttpRequest",
        "<link",
    ] {
        assert!(
            !html.contains(remote),
            "the page refers to something outside it: {remote}"
        );
    }

    let phones = read_tsv(&tsv);
    let longest = |set: &[&str]| {
        phones
            .iter()
            .filter(|p| set.contains(&p.label.as_str()))
            .max_by(|a, b| a.dur().total_cmp(&b.dur()))
            .expect("a phone of the set")
    };
    let url = |query: &str| format!("file://{}?{query}", page.display());
    let profile = dir.join("profile");

    // `?seek=` at the middle of the longest bilabial: the lips are shut.
    let b = longest(&BILABIAL);
    let state = pre_json(
        &dump_dom(&url(&format!("seek={:.4}", b.mid())), &profile),
        "state",
    );
    assert!((num(&state, "time") - b.mid()).abs() < 1e-3, "{state}");
    assert_eq!(
        state["closed"],
        Value::Bool(true),
        "/{}/ at {:.3} s: {state}",
        b.label,
        b.mid()
    );
    assert!(num(&state, "opening") < 0.02, "{state}");
    assert_eq!(state["dominant"], "MMM", "{state}");
    assert_eq!(state["phoneme"].as_str(), Some(b.label.as_str()), "{state}");

    // ... and at the middle of the longest open vowel: open.
    let v = longest(&OPEN);
    let state = pre_json(
        &dump_dom(&url(&format!("seek={:.4}", v.mid())), &profile),
        "state",
    );
    assert!((num(&state, "time") - v.mid()).abs() < 1e-3, "{state}");
    assert_eq!(
        state["closed"],
        Value::Bool(false),
        "/{}/ at {:.3} s: {state}",
        v.label,
        v.mid()
    );
    assert!(
        num(&state, "opening") > 0.4,
        "/{}/ at {:.3} s: {state}",
        v.label,
        v.mid()
    );

    // Every phone of each class in one load, through `?probe=`.
    let mut probes: Vec<(&str, &Phone, f64)> = Vec::new();
    for p in &phones {
        let l = p.label.as_str();
        if BILABIAL.contains(&l) {
            probes.push(("bilabial", p, p.mid()));
        } else if OPEN.contains(&l) {
            probes.push(("open", p, p.mid()));
        } else if OPEN_FIRST.contains(&l) {
            probes.push(("open", p, p.first_half_mid()));
        } else if LABIODENTAL.contains(&l) {
            probes.push(("labiodental", p, p.mid()));
        } else if ROUNDED.contains(&l) {
            probes.push(("rounded", p, p.mid()));
        } else if SPREAD.contains(&l) {
            probes.push(("spread", p, p.mid()));
        }
    }
    let times: Vec<String> = probes.iter().map(|(_, _, t)| format!("{t:.4}")).collect();
    let states = pre_json(
        &dump_dom(&url(&format!("probe={}", times.join(","))), &profile),
        "probe",
    );
    let states = states.as_array().expect("an array of states");
    assert_eq!(states.len(), probes.len());
    let mut counts = std::collections::BTreeMap::new();
    for ((class, p, t), s) in probes.iter().zip(states) {
        *counts.entry(*class).or_insert(0) += 1;
        let at = format!("{class} /{}/ at {t:.3} s: {s}", p.label);
        assert!((num(s, "time") - t).abs() < 1e-3, "{at}");
        match *class {
            "bilabial" => {
                assert_eq!(s["closed"], Value::Bool(true), "{at}");
                assert!(num(s, "opening") < 0.02, "{at}");
            }
            "open" => {
                assert_eq!(s["closed"], Value::Bool(false), "{at}");
                assert!(num(s, "opening") > 0.25, "{at}");
            }
            "labiodental" => assert!(num(s, "contact") > 0.5, "{at}"),
            "rounded" => assert!(num(s, "width") < 0.95, "{at}"),
            _ => assert!(num(s, "width") > 1.0, "{at}"),
        }
    }
    for class in ["bilabial", "open", "labiodental", "rounded", "spread"] {
        assert!(
            counts.get(class).copied().unwrap_or(0) > 0,
            "no {class} phone in the clip"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn html_needs_an_html_path() {
    let dir = temp_dir("ext");
    let out = Command::new(env!("CARGO_BIN_EXE_lipsync"))
        .arg("bake")
        .arg(data("male_normal.wav"))
        .arg("--phonemes")
        .arg(data("male_normal.tsv"))
        .arg("--html")
        .arg(dir.join("preview.png"))
        .output()
        .expect("run lipsync");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("preview.png") && err.contains(".html"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
