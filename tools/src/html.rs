//! A self-contained browser preview of a baked clip: one HTML page with the audio embedded
//! (a `data:audio/wav;base64,…` source), the viseme curves on a canvas with the phoneme
//! labels, a playhead that follows playback, click-and-drag scrubbing, and a 2D mouth (SVG
//! lips and teeth) driven by the baked source weights, interpolated between frames at the
//! current time.
//!
//! The page loads nothing: no fonts, scripts, styles or images from elsewhere, so it works
//! offline and from `file://`. Rendering does not depend on playback: the mouth and the
//! playhead follow `audio.currentTime` while playing and the last seek otherwise.
//!
//! # What the page exposes
//!
//! - `window.lipsyncState`: `{time, frame, opening, width, closed, contact, dominant,
//!   phoneme}`, updated on every render:
//!   - `opening`: 0 (lips together) – 1 (jaw wide: `AAA` at its apex with the neutral
//!     expressive weight 0.75), the strongest viseme weight × its jaw opening (the table of
//!     the model's `jaw` channel), times 1 − `MMM`;
//!   - `width`: the mouth's width relative to rest, below 1 rounded (UUU OHH SSH RRR), above 1
//!     spread (IEE EHH AAA SSS);
//!   - `closed`: `opening < 0.05`; `contact`: the lower lip at the upper teeth (`FFF`, 0–1);
//!   - `dominant`: the strongest viseme's name (`Rest` unless one is above 0.05);
//!   - `phoneme`: the label under the playhead (`""` in silence).
//! - `window.lipsyncSeek(t)`: sets `audio.currentTime` and renders synchronously, also
//!   without playback (headless browsers cannot play audio).
//! - The same state as JSON in `<pre id="state">`, so a headless `--dump-dom` can read it.
//! - The query `?seek=T` seeks to `T` seconds when the page loads; `?probe=T1,T2,…` seeks to
//!   each time in turn and writes the states, each with its `seek` time, as a JSON array into
//!   `<pre id="probe">` (for tests).
//!
//! Thread safety: [`preview_html`] is a pure function; call it from any thread. It allocates
//! (the page holds the whole WAV file): keep it off the audio thread.

use serde::Serialize;

use lipsync::bake::Baked;
use lipsync::rig::SOURCE_COUNT;
use lipsync::viseme::Viseme;

/// The colour of each viseme's curve (indexed like [`Viseme::ALL`]), as in [`crate::plot`].
const COLOURS: [&str; Viseme::COUNT] = [
    "#5a5a5a", // Rest
    "#d62728", // AAA
    "#ff7f0e", // AHH
    "#bcaa00", // EHH
    "#2ca02c", // IEE
    "#1f77b4", // OHH
    "#9467bd", // UUU
    "#8c8c8c", // Schwa
    "#8c564b", // MMM
    "#e377c2", // FFF
    "#17becf", // TH
    "#006e6e", // TTT
    "#1e1e8c", // SSS
    "#be00be", // SSH
    "#6e6e00", // GK
    "#fa7864", // L
    "#005a00", // N
    "#800000", // RRR
];

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> (18 - 6 * k) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Text for HTML content and attribute values.
fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `value` as JSON safe inside `<script>`: every `<` becomes `\u003c` (it only occurs in
/// strings), so no `</script>` or `<!--` can end or confuse the script.
fn script_json(value: &impl Serialize) -> String {
    serde_json::to_string(value)
        .unwrap_or_else(|_| "null".into())
        .replace('<', "\\u003c")
}

/// A weight rounded to 4 decimals for the page (the curves do not need more).
fn round4(w: f32) -> f64 {
    let w = if w.is_finite() { f64::from(w) } else { 0.0 };
    (w * 1e4).round() / 1e4
}

/// The page's data, read by its script as `DATA`.
#[derive(Serialize)]
struct PageData<'a> {
    fps: f64,
    duration: f64,
    /// Sources per frame in `sources` (`SOURCE_COUNT`).
    stride: usize,
    /// Viseme names, in `Viseme::ALL` order, and their curve colours.
    visemes: Vec<&'static str>,
    colours: &'static [&'static str],
    /// The source frames flattened, `stride` per frame.
    sources: Vec<f64>,
    /// `[start, end, label]` per phoneme (silences left out).
    phonemes: Vec<(f64, f64, &'a str)>,
}

fn page_data(baked: &Baked) -> PageData<'_> {
    PageData {
        fps: baked.fps,
        duration: baked.duration_s,
        stride: SOURCE_COUNT,
        visemes: Viseme::ALL.iter().map(|v| v.name()).collect(),
        colours: &COLOURS,
        sources: baked.sources.iter().flatten().map(|w| round4(*w)).collect(),
        phonemes: baked
            .units
            .iter()
            .zip(&baked.labels)
            .filter(|(u, l)| l.as_str() != "_" && u.start_s.is_finite() && u.end_s.is_finite())
            .map(|(u, l)| (u.start_s, u.end_s, l.as_str()))
            .collect(),
    }
}

/// The preview page of `baked` with `wav` (the WAV file's bytes, as read from disk) embedded
/// as its audio, titled `title`. See the [module documentation](self) for what the page
/// shows and exposes.
pub fn preview_html(baked: &Baked, wav: &[u8], title: &str) -> String {
    let data = script_json(&page_data(baked));
    let audio = base64(wav);
    let title = escape_html(title);
    let mut page = String::with_capacity(audio.len() + data.len() + TEMPLATE.len() + 256);
    for (i, part) in TEMPLATE.split("@@").enumerate() {
        match (i % 2, part) {
            (1, "TITLE") => page.push_str(&title),
            (1, "AUDIO") => page.push_str(&audio),
            (1, "DATA") => page.push_str(&data),
            (1, other) => {
                page.push_str("@@");
                page.push_str(other);
                page.push_str("@@");
            }
            _ => page.push_str(part),
        }
    }
    page
}

/// The page; `@@TITLE@@`, `@@AUDIO@@` and `@@DATA@@` are filled in by [`preview_html`].
const TEMPLATE: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; media-src data:; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'">
<title>@@TITLE@@ · lipsync preview</title>
<style>
  :root { --ink: #1d1f24; --muted: #6b7079; --line: #e3e5ea; --card: #ffffff; --bg: #f4f5f7; --accent: #2f6fdb; }
  * { box-sizing: border-box; }
  html, body { margin: 0; background: var(--bg); color: var(--ink);
    font: 14px/1.35 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", "Liberation Sans", sans-serif; }
  main { max-width: 1200px; margin: 0 auto; padding: 14px 18px 16px; }
  header { display: flex; align-items: baseline; gap: 12px; margin-bottom: 10px; }
  h1 { font-size: 17px; font-weight: 600; margin: 0; white-space: nowrap; overflow: hidden; text-overflow: ellipsis; }
  header .hint { color: var(--muted); font-size: 12.5px; margin-left: auto; white-space: nowrap; }
  .card { background: var(--card); border: 1px solid var(--line); border-radius: 10px; }
  .top { display: grid; grid-template-columns: 300px 1fr; gap: 12px; margin-bottom: 12px; }
  .mouthcard { overflow: hidden; background: #fbf6f2; }
  #mouth { display: block; width: 100%; height: 200px; }
  .readout { padding: 12px 16px; display: grid; grid-template-columns: auto 1fr; gap: 6px 16px; align-content: start; }
  .big { grid-column: 1 / -1; display: flex; align-items: baseline; gap: 18px; margin-bottom: 4px; }
  .big .t { font-variant-numeric: tabular-nums; font-size: 26px; font-weight: 600; }
  .big .ph { font-size: 26px; min-width: 2.5em; }
  .big .vis { font-size: 15px; color: var(--muted); }
  .k { color: var(--muted); font-size: 12.5px; align-self: center; }
  .bar { position: relative; height: 10px; background: #eef0f3; border-radius: 5px; align-self: center; overflow: hidden; }
  .bar > i { position: absolute; left: 0; top: 0; bottom: 0; width: 0; border-radius: 5px; background: var(--accent); }
  .bar.mid > i { background: #7a56c8; }
  .bar.mid::after { content: ""; position: absolute; left: 50%; top: -2px; bottom: -2px; width: 1px; background: #b9bdc6; }
  .controls { grid-column: 1 / -1; display: flex; align-items: center; gap: 10px; margin-top: 8px; }
  audio { flex: 1; height: 34px; min-width: 0; }
  .curves { padding: 6px 8px 4px; }
  #curves { display: block; width: 100%; height: 300px; cursor: col-resize; touch-action: none; }
  #state { display: none; }
</style>
</head>
<body>
<main>
  <header>
    <h1>@@TITLE@@</h1>
    <span class="hint">click or drag the curves to scrub · space plays and pauses</span>
  </header>
  <div class="top">
    <div class="card mouthcard">
      <svg id="mouth" viewBox="0 0 300 200" aria-label="mouth">
        <defs>
          <clipPath id="inside"><path id="insideClip"/></clipPath>
          <linearGradient id="lipUp" x1="0" y1="0" x2="0" y2="1">
            <stop offset="0" stop-color="#c4626b"/><stop offset="1" stop-color="#a8434f"/>
          </linearGradient>
          <linearGradient id="lipLo" x1="0" y1="0" x2="0" y2="1">
            <stop offset="0" stop-color="#b84f5b"/><stop offset="1" stop-color="#cf727a"/>
          </linearGradient>
        </defs>
        <path id="face" fill="#f1cbb4"/>
        <path d="M 126 34 Q 133 44 142 41 Q 150 46 158 41 Q 167 44 174 34" fill="none" stroke="#c99079" stroke-width="2" stroke-linecap="round"/>
        <path id="chin" fill="none" stroke="#dcae95" stroke-width="1.5" stroke-linecap="round"/>
        <path id="interior" fill="#3b1016"/>
        <g clip-path="url(#inside)">
          <ellipse id="tongue" fill="#c9545f"/>
          <rect id="teethUp" fill="#fbfaf5" rx="3"/>
          <rect id="teethLo" fill="#efede4" rx="3"/>
        </g>
        <path id="lowerLip" fill="url(#lipLo)" stroke="#8f3642" stroke-width="1"/>
        <rect id="teethContact" fill="#fbfaf5" stroke="#d8d4c8" stroke-width="0.8" rx="3"/>
        <path id="upperLip" fill="url(#lipUp)" stroke="#8f3642" stroke-width="1"/>
        <path id="seam" fill="none" stroke="#6d2430" stroke-width="1.6" stroke-linecap="round"/>
      </svg>
    </div>
    <div class="card readout">
      <div class="big"><span class="t" id="tText">0.000 s</span><span class="ph" id="phText"></span><span class="vis" id="visText"></span></div>
      <span class="k">opening</span><div class="bar"><i id="openBar"></i></div>
      <span class="k">rounded · spread</span><div class="bar mid"><i id="widthBar"></i></div>
      <span class="k">lip–teeth (FFF)</span><div class="bar"><i id="fffBar"></i></div>
      <span class="k">lips shut (MMM)</span><div class="bar"><i id="mmmBar"></i></div>
      <div class="controls">
        <audio id="audio" controls preload="auto" src="data:audio/wav;base64,@@AUDIO@@"></audio>
      </div>
    </div>
  </div>
  <div class="card curves"><canvas id="curves"></canvas></div>
  <pre id="state"></pre>
</main>
<script>
"use strict";
(function () {
  const DATA = @@DATA@@;
  const V = DATA.visemes, S = DATA.stride, NF = Math.floor(DATA.sources.length / S);
  const idx = Object.fromEntries(V.map((n, i) => [n, i]));
  // How far each viseme opens the jaw (as the model's jaw channel), spreads and rounds the lips.
  const OPEN = { AAA: 1, AHH: 0.8, EHH: 0.55, IEE: 0.3, OHH: 0.6, UUU: 0.3, Schwa: 0.4, MMM: 0, FFF: 0.1,
    TH: 0.2, TTT: 0.2, SSS: 0.1, SSH: 0.15, GK: 0.25, L: 0.25, N: 0.2, RRR: 0.25 };
  const SPREAD = { IEE: 1, EHH: 0.55, AAA: 0.4, SSS: 0.5, TH: 0.25, TTT: 0.2, N: 0.15, L: 0.15 };
  const ROUND = { UUU: 1, OHH: 0.75, SSH: 0.6, RRR: 0.45 };
  const audio = document.getElementById("audio");
  const $ = (id) => document.getElementById(id);

  // The source weights at time t, linearly interpolated between frames.
  function weightsAt(t) {
    const f = Math.min(Math.max(t * DATA.fps, 0), NF - 1);
    const i = Math.floor(f), j = Math.min(i + 1, NF - 1), a = f - i, w = new Array(S);
    for (let k = 0; k < S; k++) w[k] = DATA.sources[i * S + k] * (1 - a) + DATA.sources[j * S + k] * a;
    return w;
  }
  function weighted(w, table) {
    let m = 0;
    for (const n in table) m = Math.max(m, w[idx[n]] * table[n]);
    return m;
  }
  function phonemeAt(t) {
    for (const p of DATA.phonemes) if (t >= p[0] && t < p[1]) return p[2];
    return "";
  }
  function mouthAt(t) {
    const w = weightsAt(t);
    const mmm = w[idx.MMM], fff = w[idx.FFF];
    // 1 = AAA at its apex with the neutral expressive weight (0.75); louder speech saturates.
    const opening = Math.min(1, weighted(w, OPEN) / 0.75) * (1 - mmm);
    const spread = weighted(w, SPREAD), round = weighted(w, ROUND);
    const width = 1 + 0.22 * spread - 0.4 * round;
    let dominant = "Rest", best = 0.05;
    for (let k = 1; k < V.length; k++) if (w[k] > best) { best = w[k]; dominant = V[k]; }
    return { w, mmm, fff, opening, width, round, dominant };
  }

  // ---- the mouth (SVG) ----
  const f1 = (x) => x.toFixed(1);
  function drawMouth(m) {
    const cx = 150, cy = 88;
    const hw = 64 * m.width;                       // half width at the corners
    const g = 40 * m.opening;                      // half of the lips' gap at the centre
    const press = 1 - 0.22 * m.mmm;                // lips press thinner when shut
    const tu = 15 * press * (1 + 0.25 * m.round), tl = 17 * press * (1 + 0.25 * m.round);
    const cs = 0.42 + 0.25 * m.round;              // rounder inner contour when rounded
    const lo = g * (1 - 0.75 * m.fff);             // the lower lip rises to the teeth for FFF
    const k = 4 / 3;
    const upInner = `C ${f1(cx + hw * cs)} ${f1(cy - k * g)} ${f1(cx - hw * cs)} ${f1(cy - k * g)} ${f1(cx - hw)} ${cy}`;
    const loInner = `C ${f1(cx - hw * cs)} ${f1(cy + k * lo)} ${f1(cx + hw * cs)} ${f1(cy + k * lo)} ${f1(cx + hw)} ${cy}`;
    const L = `M ${f1(cx - hw)} ${cy}`;
    $("upperLip").setAttribute("d", `${L} C ${f1(cx - hw * 0.62)} ${f1(cy - g - tu * 0.95)} ${f1(cx - hw * 0.3)} ${f1(cy - g - tu * 1.25)} ${cx} ${f1(cy - g - tu * 0.78)}` +
      ` C ${f1(cx + hw * 0.3)} ${f1(cy - g - tu * 1.25)} ${f1(cx + hw * 0.62)} ${f1(cy - g - tu * 0.95)} ${f1(cx + hw)} ${cy} ${upInner} Z`);
    $("lowerLip").setAttribute("d", `${L} ${loInner} C ${f1(cx + hw * 0.55)} ${f1(cy + k * (lo + tl))} ${f1(cx - hw * 0.55)} ${f1(cy + k * (lo + tl))} ${f1(cx - hw)} ${cy} Z`);
    const inside = `M ${f1(cx + hw)} ${cy} ${upInner} ${loInner} Z`;
    $("interior").setAttribute("d", inside);
    $("insideClip").setAttribute("d", inside);
    $("seam").setAttribute("d", m.opening < 0.04 && m.fff < 0.3 ? `${L} C ${f1(cx - hw * 0.4)} ${cy + 1.5} ${f1(cx + hw * 0.4)} ${cy + 1.5} ${f1(cx + hw)} ${cy}` : "");
    const jaw = 14 * m.opening;
    $("face").setAttribute("d", `M 20 0 L 280 0 L 280 70 C 280 ${f1(150 + jaw)} 215 ${f1(192 + jaw)} 150 ${f1(192 + jaw)} C 85 ${f1(192 + jaw)} 20 ${f1(150 + jaw)} 20 70 Z`);
    $("chin").setAttribute("d", `M 128 ${f1(162 + jaw)} Q 150 ${f1(170 + jaw)} 172 ${f1(162 + jaw)}`);
    const tw = hw * 1.0, th = 5 + 5 * m.opening;
    const tUp = $("teethUp");
    tUp.setAttribute("x", f1(cx - tw / 2)); tUp.setAttribute("width", f1(tw));
    tUp.setAttribute("y", f1(cy - g - 4)); tUp.setAttribute("height", f1(th + 4));
    const tLo = $("teethLo");
    tLo.setAttribute("x", f1(cx - tw * 0.45)); tLo.setAttribute("width", f1(tw * 0.9));
    tLo.setAttribute("y", f1(cy + lo - th * 0.55)); tLo.setAttribute("height", f1(th + 4));
    const tg = $("tongue");
    tg.setAttribute("cx", cx); tg.setAttribute("cy", f1(cy + lo + 6)); tg.setAttribute("rx", f1(hw * 0.6)); tg.setAttribute("ry", f1(6 + 10 * m.opening));
    // FFF: the upper teeth rest on the lower lip.
    const tc = $("teethContact");
    tc.setAttribute("x", f1(cx - tw * 0.42)); tc.setAttribute("width", f1(tw * 0.84));
    tc.setAttribute("y", f1(cy - 2)); tc.setAttribute("height", f1(5 + 3 * m.fff));
    tc.setAttribute("opacity", m.fff > 0.05 ? Math.min(1, m.fff * 1.4).toFixed(2) : "0");
  }

  // ---- the curves (canvas) ----
  const canvas = $("curves"), ctx = canvas.getContext("2d");
  const shown = [];
  for (let v = 1; v < V.length; v++) {
    let mx = 0;
    for (let i = 0; i < NF; i++) mx = Math.max(mx, DATA.sources[i * S + v]);
    if (mx > 0.01) shown.push(v);
  }
  const FONT = 'system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", "Liberation Sans", sans-serif';
  let layer = null, box = null;
  function layout() {
    const dpr = window.devicePixelRatio || 1, r = canvas.getBoundingClientRect();
    const W = Math.max(300, Math.round(r.width)), H = Math.max(150, Math.round(r.height));
    canvas.width = Math.round(W * dpr); canvas.height = Math.round(H * dpr);
    const legendW = 74 * Math.max(1, Math.ceil(shown.length / Math.max(1, Math.floor((H - 60) / 17))));
    box = { W, H, dpr, left: 40, right: W - legendW - 10, top: 46, bottom: H - 30 };
    layer = document.createElement("canvas");
    layer.width = canvas.width; layer.height = canvas.height;
    drawStatic(layer.getContext("2d"));
  }
  const xOf = (t) => box.left + (t / DATA.duration) * (box.right - box.left);
  const yOf = (w) => box.bottom - w * (box.bottom - box.top);
  function drawStatic(c) {
    const { W, H, dpr, left, right, top, bottom } = box;
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
    c.lineWidth = 1;
    // Phoneme spans, alternately shaded, and their labels in two staggered rows.
    const rowEnd = [-1e9, -1e9];
    c.font = `13px ${FONT}`; c.textAlign = "center"; c.textBaseline = "middle";
    DATA.phonemes.forEach((p, n) => {
      const x0 = xOf(p[0]), x1 = xOf(p[1]);
      if (n % 2 === 0) { c.fillStyle = "#f6f7fa"; c.fillRect(x0, top, x1 - x0, bottom - top); }
      c.strokeStyle = "#e4e6ee";
      c.beginPath(); c.moveTo(x0 + 0.5, top); c.lineTo(x0 + 0.5, bottom); c.stroke();
      const mid = (x0 + x1) / 2, half = c.measureText(p[2]).width / 2 + 3;
      const row = mid - half > rowEnd[0] ? 0 : mid - half > rowEnd[1] ? 1 : -1;
      if (row < 0) return;
      rowEnd[row] = mid + half;
      c.fillStyle = "#2b2e35";
      c.fillText(p[2], mid, top - 26 + 14 * row);
    });
    // Grid and axes.
    c.font = `11.5px ${FONT}`; c.fillStyle = "#6b7079"; c.strokeStyle = "#eceef2";
    c.textAlign = "right";
    for (let y = 0; y <= 1.0001; y += 0.25) {
      const yy = Math.round(yOf(y)) + 0.5;
      c.beginPath(); c.moveTo(left, yy); c.lineTo(right, yy); c.stroke();
      c.fillText(y.toFixed(2).replace(/0$/, ""), left - 6, yy);
    }
    const span = DATA.duration, px = right - left;
    const step = [0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 5, 10, 20, 30, 60].find((s) => px / (span / s) >= 60) || 120;
    c.textAlign = "center"; c.textBaseline = "top";
    for (let t = 0; t <= span + 1e-9; t += step) {
      const xx = Math.round(xOf(t)) + 0.5;
      c.strokeStyle = "#9aa0aa"; c.beginPath(); c.moveTo(xx, bottom); c.lineTo(xx, bottom + 4); c.stroke();
      c.fillText(t.toFixed(step < 0.1 ? 2 : step < 1 ? (step === 0.25 ? 2 : 1) : 0), xx, bottom + 7);
    }
    c.textAlign = "right"; c.fillText("s", right, bottom + 7);
    c.strokeStyle = "#9aa0aa";
    c.beginPath(); c.moveTo(left + 0.5, top); c.lineTo(left + 0.5, bottom + 0.5); c.lineTo(right, bottom + 0.5); c.stroke();
    // The curves, each only where it is above zero.
    c.lineWidth = 2; c.lineJoin = "round";
    for (const v of shown) {
      c.strokeStyle = DATA.colours[v];
      c.beginPath();
      let pen = false;
      for (let i = 0; i < NF; i++) {
        const w = DATA.sources[i * S + v], wn = i + 1 < NF ? DATA.sources[(i + 1) * S + v] : 0;
        const wp = i > 0 ? DATA.sources[(i - 1) * S + v] : 0;
        if (w <= 0 && wn <= 0 && wp <= 0) { pen = false; continue; }
        const x = xOf(i / DATA.fps), y = yOf(w);
        if (pen) c.lineTo(x, y); else { c.moveTo(x, y); pen = true; }
      }
      c.stroke();
    }
    // Legend.
    c.font = `12px ${FONT}`; c.textAlign = "left"; c.textBaseline = "middle";
    const perCol = Math.max(1, Math.floor((H - 60) / 17));
    shown.forEach((v, n) => {
      const x = right + 18 + 74 * Math.floor(n / perCol), y = top + 4 + 17 * (n % perCol);
      c.strokeStyle = DATA.colours[v]; c.lineWidth = 3;
      c.beginPath(); c.moveTo(x, y); c.lineTo(x + 16, y); c.stroke();
      c.fillStyle = "#2b2e35"; c.fillText(V[v], x + 21, y);
    });
  }
  function drawCurves(t) {
    if (!layer) layout();
    const { dpr, top, bottom } = box;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(layer, 0, 0);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const x = Math.round(xOf(Math.min(Math.max(t, 0), DATA.duration))) + 0.5;
    ctx.strokeStyle = "#d22"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x, top - 6); ctx.lineTo(x, bottom); ctx.stroke();
    ctx.fillStyle = "#d22";
    ctx.beginPath(); ctx.moveTo(x - 5, top - 12); ctx.lineTo(x + 5, top - 12); ctx.lineTo(x, top - 5); ctx.fill();
  }

  // ---- state, rendering, seeking ----
  let seekTime = 0;
  const currentTime = () => (audio.paused ? seekTime : audio.currentTime);
  function render() {
    const t = Math.min(Math.max(currentTime(), 0), DATA.duration);
    const m = mouthAt(t);
    drawMouth(m);
    drawCurves(t);
    const phoneme = phonemeAt(t);
    const state = {
      time: +t.toFixed(4), frame: Math.round(t * DATA.fps), opening: +m.opening.toFixed(4), width: +m.width.toFixed(4),
      closed: m.opening < 0.05, contact: +m.fff.toFixed(4), dominant: m.dominant, phoneme,
    };
    window.lipsyncState = state;
    $("state").textContent = JSON.stringify(state);
    $("tText").textContent = t.toFixed(3) + " s";
    $("phText").textContent = phoneme ? "/" + phoneme + "/" : "—";
    $("visText").textContent = "viseme " + m.dominant;
    $("openBar").style.width = (100 * m.opening).toFixed(1) + "%";
    const wd = Math.max(-1, Math.min(1, (m.width - 1) / 0.4));
    const wb = $("widthBar").style;
    wb.left = (50 + Math.min(0, wd) * 50).toFixed(1) + "%"; wb.width = (Math.abs(wd) * 50).toFixed(1) + "%";
    $("fffBar").style.width = (100 * m.fff).toFixed(1) + "%";
    $("mmmBar").style.width = (100 * m.mmm).toFixed(1) + "%";
    return state;
  }
  function seek(t) {
    t = Math.min(Math.max(Number(t) || 0, 0), DATA.duration);
    seekTime = t;
    try { audio.currentTime = t; } catch (e) { /* not seekable yet: the seek time still renders */ }
    return render();
  }
  window.lipsyncSeek = seek;

  let raf = 0;
  function loop() { render(); raf = audio.paused ? 0 : requestAnimationFrame(loop); }
  function kick() { if (!raf) raf = requestAnimationFrame(loop); }
  audio.addEventListener("play", kick);
  audio.addEventListener("pause", () => { seekTime = audio.currentTime; render(); });
  audio.addEventListener("ended", () => { seekTime = audio.currentTime; render(); });
  audio.addEventListener("seeked", () => { if (audio.paused) { seekTime = audio.currentTime; render(); } });
  document.addEventListener("keydown", (e) => {
    if (e.code !== "Space" || e.target !== document.body) return;
    e.preventDefault();
    if (audio.paused) audio.play().catch(() => {}); else audio.pause();
  });
  let dragging = false;
  const timeAtX = (clientX) => {
    const r = canvas.getBoundingClientRect();
    return ((clientX - r.left - box.left) / (box.right - box.left)) * DATA.duration;
  };
  canvas.addEventListener("pointerdown", (e) => { dragging = true; canvas.setPointerCapture(e.pointerId); seek(timeAtX(e.clientX)); });
  canvas.addEventListener("pointermove", (e) => { if (dragging) seek(timeAtX(e.clientX)); });
  canvas.addEventListener("pointerup", () => { dragging = false; });
  canvas.addEventListener("pointercancel", () => { dragging = false; });
  window.addEventListener("resize", () => { layer = null; render(); });

  const q = new URLSearchParams(location.search);
  if (q.has("probe")) {
    const states = q.get("probe").split(",").map((t) => Object.assign({ seek: parseFloat(t) }, seek(parseFloat(t))));
    const pre = document.createElement("pre");
    pre.id = "probe"; pre.hidden = true; pre.textContent = JSON.stringify(states);
    document.body.appendChild(pre);
  }
  seek(q.has("seek") ? parseFloat(q.get("seek")) : 0);
})();
</script>
</body>
</html>
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), expected);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }

    #[test]
    fn script_and_html_text_are_escaped() {
        let v = serde_json::json!(["</script><!--"]);
        assert!(!script_json(&v).contains('<'));
        assert_eq!(escape_html("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
