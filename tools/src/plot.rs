//! Viseme curves over time as a PNG, like the paper's Figure 5: one curve per viseme that
//! the clip uses, weight 0–1 against time, with the phoneme labels along the top.
//!
//! Pure Rust, no system library: lines through `plotters`' bitmap backend, text through
//! `ab_glyph` with an embedded DejaVu Sans (which covers the IPA symbols aligners print). The
//! text is laid out here rather than by `plotters`, whose `ab_glyph` path ignores each
//! glyph's side bearing (a "." lands inside the letter before it).
//!
//! Thread safety: [`plot_visemes`] may be called from any thread, also from several at once.
//! It allocates and writes a file: keep it off the audio thread.

use std::fmt;
use std::path::Path;
use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, ScaleFont};
use plotters::coord::Shift;
use plotters::prelude::*;

use lipsync::bake::Baked;
use lipsync::rig::SOURCE_COUNT;
use lipsync::viseme::Viseme;

/// Why a plot could not be written.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// The output path does not end in `.png`.
    NotPng,
    /// The clip has no duration to plot.
    Empty,
    /// Width or height is outside 200–8000 pixels.
    Size(u32, u32),
    /// The embedded font could not be loaded (a build problem, not an input problem).
    Font,
    /// Drawing or writing the PNG failed (the message says why, e.g. the folder is missing).
    Draw(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::NotPng => f.write_str("a plot must be written to a .png file"),
            PlotError::Empty => f.write_str("nothing to plot: the clip has no duration"),
            PlotError::Size(w, h) => write!(f, "plot size {w}×{h} must be within 200–8000 pixels"),
            PlotError::Font => f.write_str("cannot load the embedded font"),
            PlotError::Draw(m) => write!(f, "cannot write the plot: {m}"),
        }
    }
}

impl std::error::Error for PlotError {}

/// Plot size and what to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotOptions {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// A viseme gets a curve when its weight ever exceeds this.
    pub threshold: f32,
    /// Also draw `Rest` (which is `1 − max(others)`, so it mirrors the other curves).
    pub include_rest: bool,
}

impl Default for PlotOptions {
    /// 900 × 300, threshold 0.01, no `Rest`.
    fn default() -> Self {
        Self {
            width: 900,
            height: 300,
            threshold: 0.01,
            include_rest: false,
        }
    }
}

impl PlotOptions {
    /// The defaults with a width that grows with the clip: 900 px up to about 2.6 s, then
    /// 280 px per second, at most 2400 px.
    pub fn for_duration(duration_s: f64) -> Self {
        let width = (280.0 * duration_s + 160.0).clamp(900.0, 2400.0) as u32;
        Self {
            width,
            ..Self::default()
        }
    }
}

/// The colour of each viseme's curve (indexed like [`Viseme::ALL`]), fixed so that one viseme
/// looks the same in every plot.
const COLOURS: [RGBColor; Viseme::COUNT] = [
    RGBColor(90, 90, 90),    // Rest
    RGBColor(214, 39, 40),   // AAA
    RGBColor(255, 127, 14),  // AHH
    RGBColor(188, 170, 0),   // EHH
    RGBColor(44, 160, 44),   // IEE
    RGBColor(31, 119, 180),  // OHH
    RGBColor(148, 103, 189), // UUU
    RGBColor(140, 140, 140), // Schwa
    RGBColor(140, 86, 75),   // MMM
    RGBColor(227, 119, 194), // FFF
    RGBColor(23, 190, 207),  // TH
    RGBColor(0, 110, 110),   // TTT
    RGBColor(30, 30, 140),   // SSS
    RGBColor(190, 0, 190),   // SSH
    RGBColor(110, 110, 0),   // GK
    RGBColor(250, 120, 100), // L
    RGBColor(0, 90, 0),      // N
    RGBColor(128, 0, 0),     // RRR
];

const INK: RGBColor = RGBColor(25, 25, 25);

fn font() -> Result<&'static FontRef<'static>, PlotError> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(dejavu::sans::regular()).ok())
        .as_ref()
        .ok_or(PlotError::Font)
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> PlotError {
    // plotters nests "backend error: Drawing backend error: <the I/O or encoder error>".
    let text = e.to_string();
    let inner = text.strip_prefix("backend error: ").unwrap_or(&text);
    let inner = inner.strip_prefix("Drawing backend error: ").unwrap_or(inner);
    PlotError::Draw(clean_backend_message(inner))
}

/// plotters prints the bitmap backend's errors in `Debug` form
/// (`ImageError(IoError(Os { code: 2, kind: NotFound, message: "No such file or directory" }))`):
/// the operating system's message is the part worth a line.
fn clean_backend_message(text: &str) -> String {
    const KEY: &str = "message: \"";
    match text.find(KEY).map(|i| &text[i + KEY.len()..]) {
        Some(rest) => rest.split('"').next().unwrap_or(rest).to_string(),
        None => text.to_string(),
    }
}

/// Text drawn with ab_glyph, pixel by pixel with coverage as alpha.
struct Pen<'a, DB: DrawingBackend> {
    area: &'a DrawingArea<DB, Shift>,
    font: &'static FontRef<'static>,
}

impl<DB: DrawingBackend> Pen<'_, DB> {
    /// Advance width of `text` at `size` px.
    fn width(&self, text: &str, size: f32) -> f32 {
        let f = self.font.as_scaled(size);
        let mut x = 0.0;
        let mut prev = None;
        for c in text.chars() {
            let id = f.glyph_id(c);
            if let Some(p) = prev {
                x += f.kern(p, id);
            }
            x += f.h_advance(id);
            prev = Some(id);
        }
        x
    }

    /// Draws `text` with its horizontal anchor (`0` left, `0.5` centre, `1` right) and its
    /// vertical centre at `at`; `vertical` turns it 90° counter-clockwise (anchored alike,
    /// along the rotated baseline).
    fn text(
        &self,
        text: &str,
        at: (i32, i32),
        size: f32,
        colour: RGBColor,
        anchor: f32,
        vertical: bool,
    ) -> Result<(), PlotError> {
        let f = self.font.as_scaled(size);
        let start = -anchor * self.width(text, size);
        let baseline = 0.5 * (f.ascent() + f.descent());
        let mut pen = start;
        let mut prev = None;
        for c in text.chars() {
            let id = f.glyph_id(c);
            if let Some(p) = prev {
                pen += f.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(size, point(pen, baseline));
            pen += f.h_advance(id);
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            let mut result = Ok(());
            outline.draw(|gx, gy, cover| {
                if cover <= 0.0 || result.is_err() {
                    return;
                }
                let (lx, ly) = (b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32);
                let p = if vertical {
                    (at.0 + ly, at.1 - lx)
                } else {
                    (at.0 + lx, at.1 + ly)
                };
                result = self
                    .area
                    .draw_pixel(p, &colour.mix(f64::from(cover.min(1.0))))
                    .map_err(draw_err);
            });
            result?;
        }
        Ok(())
    }
}

/// The viseme curves sampled densely from the baked timeline (the same function the frames
/// sample), as `(times, per-viseme values)`.
fn sample_curves(baked: &Baked, points: usize) -> (Vec<f64>, Vec<Vec<f32>>) {
    let points = points.max(2);
    let step = baked.duration_s / (points - 1) as f64;
    let times: Vec<f64> = (0..points).map(|i| i as f64 * step).collect();
    let mut curves: Vec<Vec<f32>> = (0..Viseme::COUNT).map(|_| Vec::with_capacity(points)).collect();
    let mut buf = [0.0f32; SOURCE_COUNT];
    for &t in &times {
        baked.timeline.sample(t, &mut buf);
        for (curve, &w) in curves.iter_mut().zip(buf.iter()) {
            curve.push(w);
        }
    }
    (times, curves)
}

/// A "nice" tick step (1, 2 or 5 × 10ⁿ, or 0.25) giving at most `max_ticks` ticks over `span`.
fn tick_step(span: f64, max_ticks: usize) -> f64 {
    let raw = span / max_ticks.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * mag)
}

fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
            + usize::from((step / 10f64.powf(step.log10().floor()) - 2.5).abs() < 1e-9)
    };
    format!("{v:.decimals$}")
}

/// Draws the viseme curves of `baked` to the PNG file `path`, sized by
/// [`PlotOptions::for_duration`]: one curve per viseme whose weight ever exceeds 0.01 (not
/// `Rest`), a legend with the paper's names ([`Viseme::name`]), and the phoneme labels
/// ([`Baked::labels`]) along the top at the middle of each phoneme, between faint lines at
/// the phoneme boundaries; silences are unlabelled.
///
/// The curves are the baked timeline sampled at two points per pixel: the function that
/// [`Baked::sources`] samples once per frame.
///
/// # Errors
/// [`PlotError`]: the path does not end in `.png`, the clip is empty, or the file cannot be
/// written.
pub fn plot_visemes(baked: &Baked, path: &Path, title: &str) -> Result<(), PlotError> {
    plot_visemes_with(baked, path, title, &PlotOptions::for_duration(baked.duration_s))
}

/// [`plot_visemes`] with explicit [`PlotOptions`].
///
/// # Errors
/// As [`plot_visemes`], and [`PlotError::Size`] for a size outside 200–8000 pixels.
pub fn plot_visemes_with(
    baked: &Baked,
    path: &Path,
    title: &str,
    options: &PlotOptions,
) -> Result<(), PlotError> {
    let is_png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        return Err(PlotError::NotPng);
    }
    if !(baked.duration_s.is_finite() && baked.duration_s > 0.0) {
        return Err(PlotError::Empty);
    }
    let (w, h) = (options.width, options.height);
    if !((200..=8000).contains(&w) && (200..=8000).contains(&h)) {
        return Err(PlotError::Size(w, h));
    }
    let font = font()?;

    let (times, curves) = sample_curves(baked, 2 * w as usize);
    let shown: Vec<usize> = (0..Viseme::COUNT)
        .filter(|&v| options.include_rest || v != Viseme::Rest.index())
        .filter(|&v| curves[v].iter().any(|&x| x > options.threshold))
        .collect();
    let y_max = shown
        .iter()
        .flat_map(|&v| curves[v].iter().copied())
        .fold(1.0f32, f32::max) as f64;

    // Layout: the title, two rows of phoneme labels, the chart; the legend in columns on the
    // right, as many as the curves need.
    const PLOT_TOP: u32 = 50;
    const ENTRY_H: i32 = 15;
    const COLUMN_W: u32 = 64;
    let per_column = ((h as i32 - PLOT_TOP as i32 - 40) / ENTRY_H).max(1) as usize;
    let columns = shown.len().div_ceil(per_column).max(1) as u32;
    let legend_w = (COLUMN_W * columns + 8).min(w / 3);

    // The file is created first so that a missing folder or a read-only place is the
    // operating system's message, not the image encoder's nested one.
    std::fs::File::create(path).map_err(|e| PlotError::Draw(e.to_string()))?;
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    let (plot_area, legend_area) = root.split_horizontally(w - legend_w);
    let pen = Pen { area: &root, font };

    let chart = ChartBuilder::on(&plot_area)
        .margin_top(PLOT_TOP)
        .margin_left(4)
        .margin_right(14)
        .margin_bottom(2)
        .x_label_area_size(36)
        .y_label_area_size(46)
        .build_cartesian_2d(0.0..baked.duration_s, 0.0..y_max)
        .map_err(draw_err)?;
    let px = |t: f64, y: f64| chart.backend_coord(&(t, y));
    let (left, top) = px(0.0, y_max);
    let (right, bottom) = px(baked.duration_s, 0.0);
    let grid = RGBColor(228, 228, 228);
    let boundary = RGBColor(208, 208, 228);

    // Grid, ticks and tick labels.
    let x_step = tick_step(baked.duration_s, ((right - left) / 70).max(2) as usize);
    let mut lines: Vec<(Vec<(f64, f64)>, RGBColor)> = Vec::new();
    let mut ticks_x = Vec::new();
    let mut k = 0.0;
    while k * x_step <= baked.duration_s + 1e-9 {
        ticks_x.push(k * x_step);
        k += 1.0;
    }
    let y_step = 0.2;
    let ticks_y: Vec<f64> = (0..)
        .map(|i| f64::from(i) * y_step)
        .take_while(|&y| y <= y_max + 1e-9)
        .collect();
    for &t in &ticks_x {
        lines.push((vec![(t, 0.0), (t, y_max)], grid));
    }
    for &y in &ticks_y {
        lines.push((vec![(0.0, y), (baked.duration_s, y)], grid));
    }
    // Phoneme boundaries as faint verticals.
    for (unit, label) in baked.units.iter().zip(&baked.labels) {
        if label == "_" || !(unit.start_s.is_finite() && unit.end_s.is_finite()) {
            continue;
        }
        for t in [unit.start_s, unit.end_s] {
            if (0.0..=baked.duration_s).contains(&t) {
                lines.push((vec![(t, 0.0), (t, y_max)], boundary));
            }
        }
    }
    let plotting = chart.plotting_area();
    for (points, colour) in lines {
        plotting
            .draw(&PathElement::new(points, colour))
            .map_err(draw_err)?;
    }

    // Each curve only where it is above zero (with the zero on either side), so that the
    // visemes at rest do not pile up on the axis.
    for &v in &shown {
        let style = COLOURS[v].stroke_width(2);
        let curve = &curves[v];
        let mut i = 0;
        while i < curve.len() {
            if curve[i] <= 0.0 {
                i += 1;
                continue;
            }
            let from = i.saturating_sub(1);
            while i < curve.len() && curve[i] > 0.0 {
                i += 1;
            }
            let to = i.min(curve.len() - 1);
            let points: Vec<(f64, f64)> = (from..=to).map(|k| (times[k], f64::from(curve[k]))).collect();
            plotting
                .draw(&PathElement::new(points, style))
                .map_err(draw_err)?;
        }
    }

    // Axes over the curves, then the tick marks and labels.
    let axis = INK.stroke_width(1);
    root.draw(&PathElement::new(
        vec![(left, top), (left, bottom), (right, bottom)],
        axis,
    ))
    .map_err(draw_err)?;
    for &t in &ticks_x {
        let (x, _) = px(t, 0.0);
        root.draw(&PathElement::new(vec![(x, bottom), (x, bottom + 4)], axis))
            .map_err(draw_err)?;
        pen.text(&tick_label(t, x_step), (x, bottom + 12), 12.0, INK, 0.5, false)?;
    }
    for &y in &ticks_y {
        let (_, yy) = px(0.0, y);
        root.draw(&PathElement::new(vec![(left - 4, yy), (left, yy)], axis))
            .map_err(draw_err)?;
        pen.text(&format!("{y:.1}"), (left - 7, yy), 12.0, INK, 1.0, false)?;
    }
    pen.text(
        "time (s)",
        ((left + right) / 2, bottom + 28),
        12.0,
        INK,
        0.5,
        false,
    )?;
    pen.text("weight", (left - 36, (top + bottom) / 2), 12.0, INK, 0.5, true)?;
    pen.text(title, (left, 11), 14.0, INK, 0.0, false)?;

    // Phoneme labels above the plot, centred on each phoneme, in two staggered rows so that
    // neighbours do not collide; a label that fits in neither row is left out.
    let row_y = [top - 21, top - 8];
    let mut row_end = [i32::MIN; 2];
    for (unit, label) in baked.units.iter().zip(&baked.labels) {
        if label == "_" || !(unit.start_s.is_finite() && unit.end_s.is_finite()) {
            continue;
        }
        let mid = 0.5 * (unit.start_s + unit.end_s);
        if !(0.0..=baked.duration_s).contains(&mid) {
            continue;
        }
        let x = px(mid, y_max).0;
        let half = (pen.width(label, 13.0) / 2.0).ceil() as i32 + 2;
        let Some(row) = (0..2).find(|&r| x - half > row_end[r]) else {
            continue;
        };
        row_end[row] = x + half;
        pen.text(label, (x, row_y[row]), 13.0, INK, 0.5, false)?;
    }

    // Legend: a short line of each curve's colour and the paper's viseme name, in columns.
    let legend_pen = Pen {
        area: &legend_area,
        font,
    };
    for (i, &v) in shown.iter().enumerate() {
        let x = 4 + (COLUMN_W * (i / per_column) as u32) as i32;
        let y = top + 6 + ENTRY_H * (i % per_column) as i32;
        legend_area
            .draw(&PathElement::new(
                vec![(x, y), (x + 18, y)],
                COLOURS[v].stroke_width(3),
            ))
            .map_err(draw_err)?;
        legend_pen.text(Viseme::ALL[v].name(), (x + 23, y), 12.0, INK, 0.0, false)?;
    }

    root.present().map_err(draw_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_errors_are_one_clean_line() {
        let debug =
            r#"ImageError(IoError(Os { code: 2, kind: NotFound, message: "No such file or directory" }))"#;
        assert_eq!(clean_backend_message(debug), "No such file or directory");
        assert_eq!(clean_backend_message("plain"), "plain");
    }

    #[test]
    fn tick_steps_are_round() {
        assert_eq!(tick_step(1.5, 12), 0.2);
        assert_eq!(tick_step(3.7, 15), 0.25);
        assert_eq!(tick_step(60.0, 10), 10.0);
        assert_eq!(tick_label(0.25, 0.25), "0.25");
        assert_eq!(tick_label(0.4, 0.2), "0.4");
        assert_eq!(tick_label(20.0, 10.0), "20");
    }
}
