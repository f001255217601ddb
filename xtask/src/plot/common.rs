//! Shared drawing helpers: fonts, colours, axes, legends, bands and the
//! PNG + SVG writer.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Law, PlotError};

/// Size in pixels of every figure.
pub(crate) const SIZE: (u32, u32) = (1600, 1000);

/// Result of the drawing code, with the backend error as text.
pub(crate) type Drawn = Result<(), String>;

/// Converts any displayable error to the text of a [`Drawn`] error.
pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Font sizes in pixels for one figure layout.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fonts {
    pub(crate) title: f64,
    pub(crate) axis: f64,
    pub(crate) tick: f64,
    pub(crate) legend: f64,
    pub(crate) note: f64,
}

impl Fonts {
    /// Single-panel figures, meant to be printed one column wide.
    pub(crate) const SINGLE: Fonts = Fonts { title: 42.0, axis: 40.0, tick: 36.0, legend: 38.0, note: 30.0 };
    /// Multi-panel figures, meant to be printed two columns wide.
    pub(crate) const MULTI: Fonts = Fonts { title: 40.0, axis: 32.0, tick: 28.0, legend: 32.0, note: 27.0 };
}

/// The embedded sans-serif font at `size` pixels.
pub(crate) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font())
}

/// The bold variant of [`font`].
pub(crate) fn bold(size: f64) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size, FontStyle::Bold).into_font())
}

/// Fixed colour of each law (Okabe-Ito palette, distinguishable in colour-blind vision).
pub(crate) fn law_color(law: Law) -> RGBColor {
    match law {
        Law::NoAdaptation => RGBColor(90, 90, 90),
        Law::Euclidean => RGBColor(0, 114, 178),
        Law::ConstPullback => RGBColor(0, 158, 115),
        Law::Natural => RGBColor(213, 94, 0),
        Law::NaturalExactInverse => RGBColor(204, 121, 167),
        Law::NaturalRetraction => RGBColor(86, 180, 233),
    }
}

/// Marker shapes, one per law so that a grey-scale print stays legible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    /// A triangle pointing down.
    TriangleDown,
    /// A five-pointed star.
    Star,
}

/// Fixed marker of each law.
pub(crate) fn law_marker(law: Law) -> Marker {
    match law {
        Law::NoAdaptation => Marker::Square,
        Law::Euclidean => Marker::Triangle,
        Law::ConstPullback => Marker::Diamond,
        Law::Natural => Marker::Circle,
        Law::NaturalExactInverse => Marker::TriangleDown,
        Law::NaturalRetraction => Marker::Star,
    }
}

/// Vertices, in pixels relative to the marker centre, of a marker of
/// half-width `r`.
pub(crate) fn marker_points(marker: Marker, r: i32) -> Vec<(i32, i32)> {
    match marker {
        Marker::Circle => (0..20)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 20.0;
                ((f64::from(r) * a.cos()).round() as i32, (f64::from(r) * a.sin()).round() as i32)
            })
            .collect(),
        Marker::Square => {
            let s = r * 85 / 100;
            vec![(-s, -s), (s, -s), (s, s), (-s, s)]
        }
        Marker::Triangle => vec![(0, -r - 2), (r + 1, r * 3 / 4), (-r - 1, r * 3 / 4)],
        Marker::Diamond => vec![(0, -r - 2), (r, 0), (0, r + 2), (-r, 0)],
        Marker::TriangleDown => vec![(0, r + 2), (r + 1, -r * 3 / 4), (-r - 1, -r * 3 / 4)],
        Marker::Star => (0..10)
            .map(|k| {
                // Alternating outer and inner vertices, the first pointing up.
                let radius = if k % 2 == 0 { f64::from(r + 3) } else { 0.45 * f64::from(r + 3) };
                let a = f64::from(k) * std::f64::consts::PI / 5.0;
                ((radius * a.sin()).round() as i32, (-radius * a.cos()).round() as i32)
            })
            .collect(),
    }
}

/// How a legend entry's sample is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Sample {
    /// A solid line with a marker, over a light band.
    Line(Marker),
    /// A dashed line.
    Dashed,
    /// A hollow ring, as used for the paper's default gains.
    Ring,
    /// A cross, as used for diverged trials.
    Cross,
}

/// One entry of a figure legend.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) color: RGBColor,
    pub(crate) sample: Sample,
}

impl LegendEntry {
    /// The entry of a law, with the count of diverged trials if any.
    pub(crate) fn law(law: Law, diverged: usize) -> Self {
        let label =
            if diverged > 0 { format!("{} ({diverged} diverged)", law.label()) } else { law.label().to_owned() };
        LegendEntry { label, color: law_color(law), sample: Sample::Line(law_marker(law)) }
    }
}

const SAMPLE_WIDTH: i32 = 70;
const SAMPLE_GAP: i32 = 14;
const ENTRY_GAP: i32 = 40;

/// Lays the legend entries out in rows no wider than `width`; returns the
/// indices of each row and the row widths.
fn legend_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    size: f64,
) -> Result<Vec<(Vec<usize>, i32)>, String> {
    let width = area.dim_in_pixel().0 as i32 - 40;
    let style = font(size);
    let mut widths = Vec::with_capacity(entries.len());
    for entry in entries {
        let (text_w, _) = area.estimate_text_size(&entry.label, &style).map_err(err)?;
        widths.push(SAMPLE_WIDTH + SAMPLE_GAP + text_w as i32);
    }
    // The fewest rows of equal entry counts (the last may be shorter) that fit.
    for n_rows in 1..=entries.len().max(1) {
        let per_row = entries.len().div_ceil(n_rows).max(1);
        let rows: Vec<(Vec<usize>, i32)> = (0..entries.len())
            .collect::<Vec<_>>()
            .chunks(per_row)
            .map(|items| {
                let w = items.iter().map(|&i| widths[i]).sum::<i32>() + ENTRY_GAP * (items.len() as i32 - 1);
                (items.to_vec(), w)
            })
            .collect();
        if per_row == 1 || rows.iter().all(|(_, w)| *w <= width) {
            return Ok(rows);
        }
    }
    Ok(Vec::new())
}

/// Height in pixels of the legend strip for `entries`.
pub(crate) fn legend_height<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    size: f64,
) -> Result<u32, String> {
    Ok(legend_rows(area, entries, size)?.len() as u32 * (size * 1.45) as u32 + 10)
}

/// Draws the legend centred in `area`, one or more rows, outside the data.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    size: f64,
) -> Drawn {
    let rows = legend_rows(area, entries, size)?;
    let row_h = (size * 1.45) as i32;
    let area_w = area.dim_in_pixel().0 as i32;
    let style = font(size).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, (items, row_w)) in rows.iter().enumerate() {
        let y = 5 + row_h * r as i32 + row_h / 2;
        let mut x = (area_w - row_w) / 2;
        for &i in items {
            let e = &entries[i];
            draw_sample(area, e, (x, y))?;
            x += SAMPLE_WIDTH + SAMPLE_GAP;
            area.draw_text(&e.label, &style, (x, y)).map_err(err)?;
            let (text_w, _) = area.estimate_text_size(&e.label, &style).map_err(err)?;
            x += text_w as i32 + ENTRY_GAP;
        }
    }
    Ok(())
}

fn draw_sample<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, e: &LegendEntry, (x, y): (i32, i32)) -> Drawn {
    let mid = (x + SAMPLE_WIDTH / 2, y);
    match e.sample {
        Sample::Line(marker) => {
            area.draw(&Rectangle::new([(x, y - 12), (x + SAMPLE_WIDTH, y + 12)], e.color.mix(0.2).filled()))
                .map_err(err)?;
            area.draw(&PathElement::new(vec![(x, y), (x + SAMPLE_WIDTH, y)], e.color.stroke_width(5))).map_err(err)?;
            area.draw(&(EmptyElement::at(mid) + Polygon::new(marker_points(marker, 10), e.color.filled())))
                .map_err(err)?;
        }
        Sample::Dashed => {
            let mut x0 = x;
            while x0 < x + SAMPLE_WIDTH {
                let x1 = (x0 + 14).min(x + SAMPLE_WIDTH);
                area.draw(&PathElement::new(vec![(x0, y), (x1, y)], e.color.stroke_width(4))).map_err(err)?;
                x0 += 24;
            }
        }
        Sample::Ring => {
            area.draw(&Circle::new(mid, 14, e.color.stroke_width(4))).map_err(err)?;
        }
        Sample::Cross => {
            area.draw(&Cross::new(mid, 11, e.color.stroke_width(5))).map_err(err)?;
        }
    }
    Ok(())
}

/// Draws the title, legend and caption lines of a figure onto `root` (after
/// filling it white) and returns the area left for the panels.
pub(crate) fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fonts: Fonts,
    title: &str,
    legend: &[LegendEntry],
    caption: &[String],
) -> Result<DrawingArea<DB, Shift>, String> {
    root.fill(&WHITE).map_err(err)?;
    let width = root.dim_in_pixel().0 as i32;
    let title_h = (fonts.title * 1.6) as u32;
    let (title_area, rest) = root.split_vertically(title_h);
    title_area
        .draw_text(title, &bold(fonts.title).pos(Pos::new(HPos::Center, VPos::Center)), (width / 2, title_h as i32 / 2))
        .map_err(err)?;
    let legend_h = legend_height(&rest, legend, fonts.legend)?;
    let (legend_area, rest) = rest.split_vertically(legend_h);
    draw_legend(&legend_area, legend, fonts.legend)?;
    let line_h = (fonts.note * 1.35) as i32;
    let mut lines = Vec::new();
    for text in caption {
        lines.extend(wrap(&rest, text, &font(fonts.note), width - 60)?);
    }
    let caption = lines;
    let caption_h = line_h * caption.len() as i32 + 12;
    let body_h = rest.dim_in_pixel().1 as i32 - caption_h;
    let (body, caption_area) = rest.split_vertically(body_h);
    let grey = RGBColor(60, 60, 60);
    let style = font(fonts.note).color(&grey).pos(Pos::new(HPos::Center, VPos::Center));
    for (i, line) in caption.iter().enumerate() {
        caption_area.draw_text(line, &style, (width / 2, 4 + line_h * i as i32 + line_h / 2)).map_err(err)?;
    }
    Ok(body)
}

/// The letter of panel `index`: `a`, `b`, ... (wrapping after `z`).
pub(crate) fn panel_letter(index: usize) -> char {
    char::from(b'a' + (index % 26) as u8)
}

/// Draws a panel's header `text` in bold at the top of `area`, centred
/// `x_offset` pixels right of the middle (over the plot, not the y labels),
/// and returns the area below it.
pub(crate) fn panel_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fonts: Fonts,
    text: &str,
    x_offset: i32,
) -> Result<DrawingArea<DB, Shift>, String> {
    let header_h = (fonts.axis * 1.5) as u32;
    let (header, rest) = area.split_vertically(header_h);
    let w = header.dim_in_pixel().0 as i32;
    header
        .draw_text(
            text,
            &bold(fonts.axis).pos(Pos::new(HPos::Center, VPos::Center)),
            (w / 2 + x_offset, header_h as i32 / 2),
        )
        .map_err(err)?;
    Ok(rest)
}

/// Splits `text` at spaces (not at no-break spaces) into lines no wider than `max_width` pixels.
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle<'_>,
    max_width: i32,
) -> Result<Vec<String>, String> {
    let mut lines: Vec<String> = Vec::new();
    let mut current = String::new();
    // Split at ordinary spaces only: a no-break space (U+00A0) binds a value to its label.
    for word in text.split([' ', '\t', '\n']).filter(|w| !w.is_empty()) {
        let candidate = if current.is_empty() { word.to_owned() } else { format!("{current} {word}") };
        let (w, _) = area.estimate_text_size(&candidate, style).map_err(err)?;
        if w as i32 > max_width && !current.is_empty() {
            lines.push(std::mem::replace(&mut current, word.to_owned()));
        } else {
            current = candidate;
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    Ok(lines)
}

/// How many labels fit on a vertical axis `height` pixels tall.
pub(crate) fn labels_for_height(height: u32, fonts: Fonts) -> usize {
    (f64::from(height) / (fonts.tick * 1.6)).floor() as usize
}

/// A figure that can be drawn onto any plotters backend.
pub(crate) trait Figure {
    /// Draws the whole figure onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn;
}

/// Writes `figure` as `<stem>.png` and `<stem>.svg` and returns both paths.
pub(crate) fn save(figure: &impl Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let render_error = |path: &Path, message: String| PlotError::Render { path: path.to_owned(), message };
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        figure.draw(&root).and_then(|()| root.present().map_err(err)).map_err(|m| render_error(&png, m))?;
    }
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        figure.draw(&root).and_then(|()| root.present().map_err(err)).map_err(|m| render_error(&svg, m))?;
    }
    Ok(vec![png, svg])
}

/// Largest of `{1, 2, 5} x 10^k` not above `v` (`v > 0`).
pub(crate) fn nice_floor(v: f64) -> f64 {
    let e = v.log10().floor();
    let base = 10f64.powf(e);
    let m = v / base;
    let nice = if m >= 5.0 * (1.0 - 1e-12) {
        5.0
    } else if m >= 2.0 * (1.0 - 1e-12) {
        2.0
    } else {
        1.0
    };
    nice * base
}

/// Smallest of `{1, 2, 5} x 10^k` not below `v` (`v > 0`).
pub(crate) fn nice_ceil(v: f64) -> f64 {
    let e = v.log10().floor();
    let base = 10f64.powf(e);
    let m = v / base;
    let nice = if m <= 1.0 + 1e-12 {
        1.0
    } else if m <= 2.0 + 1e-12 {
        2.0
    } else if m <= 5.0 + 1e-12 {
        5.0
    } else {
        10.0
    };
    nice * base
}

/// Bounds of a logarithmic axis holding the positive finite `values`,
/// padded by a factor 1.25 and rounded outwards to `{1, 2, 5} x 10^k`.
/// Non-positive and non-finite values are ignored; with none left the
/// axis is `[0.1, 10]`.
pub(crate) fn log_bounds(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values {
        if v.is_finite() && v > 0.0 {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if hi <= 0.0 {
        return (0.1, 10.0);
    }
    let (lo, hi) = (nice_floor(lo / 1.25), nice_ceil(hi * 1.25));
    if hi / lo < 10.0 {
        // Keep at least one decade so that there are labelled ticks.
        let mid = (lo * hi).sqrt();
        (nice_floor(mid / 3.3), nice_ceil(mid * 3.3))
    } else {
        (lo, hi)
    }
}

/// Labelled (major) and grid-only (minor) ticks of a logarithmic axis on
/// `[lo, hi]` with at most about `max_labels` labels: `1, 2, 5 x 10^k` if
/// they fit, else `1, 3 x 10^k`, else powers of ten, else every `k`-th
/// power of ten. Minor ticks
/// are the other multiples of a power of ten (up to seven decades).
pub(crate) fn log_ticks(lo: f64, hi: f64, max_labels: usize) -> (Vec<f64>, Vec<f64>) {
    let decades = (hi / lo).log10();
    let max_labels = max_labels.max(2) as f64;
    let (mantissas, step): (&[f64], i32) = if 3.0 * decades + 1.0 <= max_labels + 1e-9 {
        (&[1.0, 2.0, 5.0], 1)
    } else if 2.0 * decades + 1.0 <= max_labels + 1e-9 {
        (&[1.0, 3.0], 1)
    } else {
        (&[1.0], ((decades.round() + 1.0) / max_labels).ceil().max(1.0) as i32)
    };
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let mut major = Vec::new();
    let mut minor = Vec::new();
    for e in e0..=e1 {
        let base = 10f64.powi(e);
        for m in 1..10 {
            let v = f64::from(m) * base;
            if !inside(v) {
                continue;
            }
            if mantissas.contains(&f64::from(m)) && e.rem_euclid(step) == 0 {
                major.push(v);
            } else if decades <= 7.01 || m == 1 {
                minor.push(v);
            }
        }
    }
    (major, minor)
}

/// At most `max_ticks` + 1 nicely spaced ticks (step `1, 2, 2.5 or 5 x 10^k`) on `[lo, hi]`.
pub(crate) fn linear_ticks(lo: f64, hi: f64, max_ticks: usize) -> Vec<f64> {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 {
        return vec![lo];
    }
    let raw = span / max_ticks.max(1) as f64;
    let e = raw.log10().floor() as i32;
    let base = 10f64.powi(e);
    let m = [1.0, 2.0, 2.5, 5.0, 10.0].into_iter().find(|m| m * base >= raw * (1.0 - 1e-9)).unwrap_or(10.0);
    let step = m * base;
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    // k * m * 10^e, computed so that e.g. 0.3 comes out as the nearest double.
    let value = |k: i64| if e < 0 { k as f64 * m / 10f64.powi(-e) } else { k as f64 * m * base };
    (first..=last).map(value).collect()
}

/// Formats a tick value compactly: `0.05`, `12`, `10⁻⁵`, `5×10⁻⁵`.
pub(crate) fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".to_owned();
    }
    if !v.is_finite() {
        return v.to_string();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        // Up to four significant digits, trailing zeros removed.
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s };
        return s;
    }
    fmt_sci(v)
}

/// Formats a value in powers of ten: `10⁻⁵`, `5×10⁻⁵`, `1` as `10⁰`.
pub(crate) fn fmt_sci(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return fmt_tick(v);
    }
    let e = (v.abs().log10() + 1e-9).floor() as i32;
    let m = v / 10f64.powi(e);
    let exponent = superscript(e);
    let m_rounded = (m * 1000.0).round() / 1000.0;
    if (m_rounded - 1.0).abs() < 1e-9 {
        format!("10{exponent}")
    } else if (m_rounded + 1.0).abs() < 1e-9 {
        format!("-10{exponent}")
    } else {
        format!("{}×10{exponent}", fmt_tick(m_rounded))
    }
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// Formats a parameter value for titles and captions (`0.4`, `5e-5`).
pub(crate) fn fmt_value(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e4) { format!("{v:e}") } else { v.to_string() }
}

/// A linear or logarithmic axis over `[lo, hi]` with explicit major
/// (labelled) and minor (grid-only) ticks.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
    major: Vec<f64>,
    minor: Vec<f64>,
    /// Label every tick in powers of ten (for axes spanning many decades).
    sci: bool,
    /// Category names at given positions (replace the numeric labels there).
    names: Vec<(f64, String)>,
}

impl Axis {
    /// The lower and upper bounds.
    pub(crate) fn bounds(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// The tick label of `v` on this axis.
    pub(crate) fn label(&self, v: f64) -> String {
        if let Some((_, name)) = self.names.iter().find(|(x, _)| (x - v).abs() < 1e-9) {
            return name.clone();
        }
        if self.sci { fmt_sci(v) } else { fmt_tick(v) }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b, v) = if self.log { (self.lo.ln(), self.hi.ln(), value.ln()) } else { (self.lo, self.hi, *value) };
        let t = if v.is_nan() { 0.0 } else { ((v - a) / (b - a)).clamp(-4.0, 5.0) };
        limit.0 + (t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() { self.minor.clone() } else { self.major.clone() }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// A chart with [`Axis`] coordinates on both sides.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// A linear axis with explicit ticks (those outside `[lo, hi]` are dropped).
pub(crate) fn lin_axis(lo: f64, hi: f64, ticks: Vec<f64>) -> Axis {
    let major = ticks.into_iter().filter(|t| *t >= lo - 1e-12 && *t <= hi + 1e-12).collect();
    Axis { lo, hi, log: false, major, minor: Vec::new(), sci: false, names: Vec::new() }
}

/// A linear axis whose only ticks are named categories at given positions.
pub(crate) fn named_axis(lo: f64, hi: f64, names: Vec<(f64, String)>) -> Axis {
    let major = names.iter().map(|(x, _)| *x).collect();
    Axis { lo, hi, log: false, major, minor: Vec::new(), sci: false, names }
}

/// A logarithmic axis over `[lo, hi]` with the ticks of [`log_ticks`].
/// Beyond about four decades the labels are powers of ten only, written
/// `10ᵏ` (no `3×10ᵏ` in between).
pub(crate) fn log_axis(lo: f64, hi: f64, max_labels: usize) -> Axis {
    let decades = (hi / lo).log10();
    let sci = decades > 4.01;
    let max_labels = if sci { max_labels.min(decades.floor() as usize + 1) } else { max_labels };
    let (major, minor) = log_ticks(lo, hi, max_labels);
    Axis { lo, hi, log: true, major, minor, sci, names: Vec::new() }
}

/// Draws the grid, ticks and axis descriptions of `chart`.
pub(crate) fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    fonts: Fonts,
    x_desc: &str,
    y_desc: &str,
) -> Drawn {
    let (x_axis, y_axis) = (chart.as_coord_spec().x_spec().clone(), chart.as_coord_spec().y_spec().clone());
    let x_fmt = move |v: &f64| x_axis.label(*v);
    let y_fmt = move |v: &f64| y_axis.label(*v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(fonts.tick))
        .axis_desc_style(font(fonts.axis))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(BLACK.mix(0.18).stroke_width(1))
        .light_line_style(BLACK.mix(0.06).stroke_width(1))
        .axis_style(BLACK.stroke_width(2))
        .set_all_tick_mark_size(8)
        .draw()
        .map_err(err)
}

/// One point of a series: its x and the lower, middle and upper y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BandPoint {
    pub(crate) x: f64,
    pub(crate) lo: f64,
    pub(crate) mid: f64,
    pub(crate) hi: f64,
}

/// Clamps `v` into the y range of `chart` (so that off-scale values are
/// drawn at the edge instead of outside the plotting area).
pub(crate) fn clamp_y<DB: DrawingBackend>(chart: &Chart<'_, DB>, v: f64) -> f64 {
    let (lo, hi) = chart.as_coord_spec().y_spec().bounds();
    if v.is_nan() { lo } else { v.clamp(lo, hi) }
}

/// Draws a series as a light band `lo..hi`, a line through `mid` and
/// markers (every point if `marker_every` is 1, every k-th otherwise; none
/// if 0). Points must be sorted by x; a single point gets an error bar.
pub(crate) fn draw_band_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: &[BandPoint],
    color: RGBColor,
    marker: Marker,
    marker_every: usize,
    line_width: u32,
) -> Drawn {
    let c = |v: f64| clamp_y(chart, v);
    let band: Vec<(f64, f64)> =
        points.iter().map(|p| (p.x, c(p.lo))).chain(points.iter().rev().map(|p| (p.x, c(p.hi)))).collect();
    let mids: Vec<(f64, f64)> = points.iter().map(|p| (p.x, c(p.mid))).collect();
    if points.len() >= 2 {
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.18).filled()))).map_err(err)?;
        chart.draw_series(LineSeries::new(mids.clone(), color.stroke_width(line_width))).map_err(err)?;
    } else if let Some(p) = points.first() {
        // An error bar: a vertical segment with short caps.
        let (lo, hi) = ((p.x, c(p.lo)), (p.x, c(p.hi)));
        let style = color.stroke_width(3);
        chart.draw_series(std::iter::once(PathElement::new(vec![lo, hi], style))).map_err(err)?;
        chart
            .draw_series([lo, hi].map(|at| EmptyElement::at(at) + PathElement::new(vec![(-12, 0), (12, 0)], style)))
            .map_err(err)?;
    }
    if marker_every > 0 {
        let shape = marker_points(marker, 9 + line_width as i32);
        chart
            .draw_series(
                mids.iter()
                    .step_by(marker_every)
                    .map(|&m| EmptyElement::at(m) + Polygon::new(shape.clone(), color.filled())),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// Like [`draw_band_series`] for points that may be missing: each run of
/// present points is drawn separately, so a missing point leaves a gap.
pub(crate) fn draw_band_runs<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: &[Option<BandPoint>],
    color: RGBColor,
    marker: Marker,
    line_width: u32,
) -> Drawn {
    for run in points.split(Option::is_none) {
        let run: Vec<BandPoint> = run.iter().flatten().copied().collect();
        if !run.is_empty() {
            draw_band_series(chart, &run, color, marker, 1, line_width)?;
        }
    }
    Ok(())
}

/// Shortest segment, in pixels, of a polyline drawn by [`draw_line`].
///
/// The bitmap backend strokes a polyline wider than one pixel as a single
/// polygon with mitred joins at integer pixel coordinates, so a dense time
/// series (several samples per pixel) comes out jagged, with spikes at the
/// rounding kinks and holes where the outline crosses itself.
const MIN_SEGMENT_PX: i32 = 3;

/// Draws a plain polyline (points sorted by x), clamped to the y range and
/// thinned to segments of at least [`MIN_SEGMENT_PX`] pixels.
pub(crate) fn draw_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: &[(f64, f64)],
    style: ShapeStyle,
) -> Drawn {
    let pts: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x, clamp_y(chart, y))).collect();
    let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
    let pts: Vec<(f64, f64)> = thin(&pixels, MIN_SEGMENT_PX).into_iter().map(|i| pts[i]).collect();
    chart.draw_series(LineSeries::new(pts, style)).map_err(err)?;
    Ok(())
}

/// Indices of the points of a pixel polyline to keep so that consecutive
/// kept points are at least `min_px` apart; the first and last points are
/// always kept (the last replaces a kept point closer than `min_px`).
pub(crate) fn thin(pixels: &[(i32, i32)], min_px: i32) -> Vec<usize> {
    let far = |a: (i32, i32), b: (i32, i32)| {
        let (dx, dy) = (i64::from(a.0 - b.0), i64::from(a.1 - b.1));
        dx * dx + dy * dy >= i64::from(min_px) * i64::from(min_px)
    };
    let mut kept: Vec<usize> = Vec::new();
    for (i, &p) in pixels.iter().enumerate() {
        match kept.last() {
            None => kept.push(i),
            Some(&j) if far(pixels[j], p) => kept.push(i),
            Some(_) if i + 1 == pixels.len() => {
                if kept.len() > 1 {
                    kept.pop();
                }
                kept.push(i);
            }
            Some(_) => {}
        }
    }
    kept
}

/// A divergence mark: `count` diverged trials of `law` at abscissa `x`,
/// drawn as a cross and the count at the top edge of a chart.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mark {
    pub(crate) x: f64,
    pub(crate) count: usize,
    pub(crate) law: Law,
}

/// Distance in pixels from the top of the plotting area to the first row of marks.
const MARK_TOP: i32 = 22;
/// Marks closer than this horizontally (in pixels) are stacked.
const MARK_WIDTH: i32 = 46;

fn mark_step(fonts: Fonts) -> i32 {
    (fonts.note * 1.25).round() as i32
}

/// The number of rows the marks may take: one per law with a mark.
pub(crate) fn mark_rows(marks: &[Mark]) -> usize {
    marks.iter().map(|m| m.law).collect::<BTreeSet<Law>>().len()
}

/// Pixels below the top of the plotting area taken by `rows` rows of marks.
pub(crate) fn marks_height(rows: usize, fonts: Fonts) -> f64 {
    if rows == 0 { 0.0 } else { f64::from(MARK_TOP + mark_step(fonts) * (rows as i32 - 1) + 30) }
}

/// Clearance in pixels between a value drawn with a marker and the edge of
/// the plotting area.
pub(crate) const MARKER_PX: f64 = 18.0;

/// Bounds of a logarithmic axis for `values` drawn with markers: the
/// [`log_bounds`], widened (to `{1, 2, 5} x 10^k`) so that the positive
/// finite values stay at least `top_px` pixels below the top and
/// `bottom_px` pixels above the bottom of a plotting area `height` pixels tall.
pub(crate) fn log_bounds_px(values: &[f64], top_px: f64, bottom_px: f64, height: f64) -> (f64, f64) {
    let (mut y0, mut y1) = log_bounds(values.iter().copied());
    let positive = values.iter().copied().filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = positive.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if hi <= 0.0 || height <= 0.0 {
        return (y0, y1);
    }
    let (ft, fb) = ((top_px / height).clamp(0.0, 0.45), (bottom_px / height).clamp(0.0, 0.3));
    // Widening one end shrinks the other end's margin in pixels: iterate.
    for _ in 0..8 {
        let span = (y1 / y0).ln();
        let (top_ok, bottom_ok) = ((y1 / hi).ln() >= ft * span * 0.999, (lo / y0).ln() >= fb * span * 0.999);
        if top_ok && bottom_ok {
            break;
        }
        // The span that fits both margins exactly, at least the current one.
        let need = ((hi / lo).ln() / (1.0 - ft - fb)).max(span);
        if !top_ok {
            y1 = nice_ceil((hi.ln() + ft * need).exp() * (1.0 + 1e-9));
        }
        if !bottom_ok {
            y0 = nice_floor((lo.ln() - fb * need).exp() * (1.0 - 1e-9));
        }
    }
    (y0, y1)
}

/// Draws `marks` at the top edge of `chart`: a cross in the law's colour and
/// the count. A mark within [`MARK_WIDTH`] pixels of an earlier one goes one
/// row lower (at most [`mark_rows`] rows).
pub(crate) fn draw_marks<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, marks: &[Mark], fonts: Fonts) -> Drawn {
    let (_, top) = chart.as_coord_spec().y_spec().bounds();
    let rows = mark_rows(marks).max(1);
    let mut placed: Vec<(i32, usize)> = Vec::new();
    for m in marks.iter().filter(|m| m.count > 0) {
        let px = chart.backend_coord(&(m.x, top)).0;
        let row = (0..rows)
            .find(|r| !placed.iter().any(|&(x, pr)| pr == *r && (x - px).abs() < MARK_WIDTH))
            .unwrap_or(rows - 1);
        placed.push((px, row));
        let color = law_color(m.law);
        let dy = MARK_TOP + mark_step(fonts) * row as i32;
        let style = font(fonts.note).color(&color).pos(Pos::new(HPos::Left, VPos::Center));
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((m.x, top))
                    + Cross::new((0, dy), 10, color.stroke_width(4))
                    + Text::new(m.count.to_string(), (14, dy), style),
            ))
            .map_err(err)?;
    }
    Ok(())
}

/// The legend entry explaining the divergence marks.
pub(crate) fn marks_legend() -> LegendEntry {
    LegendEntry { label: "diverged (count)".to_owned(), color: RGBColor(40, 40, 40), sample: Sample::Cross }
}

/// Reduces a long time series to at most about `2 * buckets` points while
/// keeping its envelope: each bucket of consecutive samples contributes its
/// minimum and maximum, in time order. Non-finite values are dropped first.
pub(crate) fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> = points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    if buckets == 0 || finite.len() <= 2 * buckets {
        return finite;
    }
    let per = finite.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in finite.chunks(per) {
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let (a, b) = if imin <= imax { (imin, imax) } else { (imax, imin) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// Fails with [`PlotError::Inconsistent`] if `values` holds more than one
/// distinct value: the figure would otherwise pool different settings.
pub(crate) fn expect_single(
    path: &Path,
    what: &str,
    context: &str,
    values: impl IntoIterator<Item = String>,
) -> Result<(), PlotError> {
    let distinct: BTreeSet<String> = values.into_iter().collect();
    if distinct.len() > 1 {
        let list: Vec<String> = distinct.into_iter().map(|v| format!("`{v}`")).collect();
        return Err(PlotError::Inconsistent {
            path: path.to_owned(),
            message: format!(
                "{context} has rows with several values of `{what}` ({}); this figure expects a single one",
                list.join(", ")
            ),
        });
    }
    Ok(())
}

/// Sort key of a finite non-negative float (its bits order like the value).
pub(crate) fn key(v: f64) -> u64 {
    (v + 0.0).to_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_rounding() {
        assert_eq!(nice_floor(0.37), 0.2);
        assert_eq!(nice_floor(7.0), 5.0);
        assert_eq!(nice_floor(1.0), 1.0);
        assert_eq!(nice_ceil(0.37), 0.5);
        assert_eq!(nice_ceil(7.0), 10.0);
        assert_eq!(nice_ceil(2.0), 2.0);
        assert!((nice_ceil(1.3e-5) - 2e-5).abs() < 1e-18);
    }

    #[test]
    fn log_bounds_cover_and_pad() {
        let (lo, hi) = log_bounds([0.3, 12.0, f64::NAN, 0.0, -1.0, f64::INFINITY]);
        assert_eq!((lo, hi), (0.2, 20.0));
        let (lo, hi) = log_bounds([1.0, 1.5]);
        assert!(hi / lo >= 10.0 && lo <= 1.0 && hi >= 1.5, "{lo} {hi}");
        assert_eq!(log_bounds([]), (0.1, 10.0));
    }

    #[test]
    fn log_ticks_by_span() {
        let (major, minor) = log_ticks(0.1, 10.0, 10);
        assert_eq!(major, vec![0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0]);
        assert_eq!(minor.len(), 18 - 7 + 1);
        assert!(minor.iter().all(|m| !major.contains(m)));
        let (major, _) = log_ticks(0.1, 10.0, 4);
        assert_eq!(major, vec![0.1, 1.0, 10.0]);
        let (major, _) = log_ticks(1e-6, 10.0, 10);
        assert_eq!(major.len(), 8);
        let (major, minor) = log_ticks(1e-6, 1e3, 5);
        assert_eq!(major.len(), 5); // every other power of ten
        assert_eq!(minor.len(), 5); // the other powers of ten
    }

    #[test]
    fn wide_log_axes_label_powers_of_ten_only() {
        let axis = log_axis(0.01, 200.0, 10);
        assert_eq!(axis.major, vec![0.01, 0.1, 1.0, 10.0, 100.0]);
        assert_eq!(axis.label(100.0), "10²");
        let axis = log_axis(0.1, 100.0, 7);
        assert_eq!(axis.label(0.3), "0.3");
        assert!(axis.major.iter().any(|v| (v - 0.3).abs() < 1e-12), "{:?}", axis.major);
    }

    #[test]
    fn linear_ticks_are_nice() {
        assert_eq!(linear_ticks(0.0, 100.0, 5), vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0]);
        assert_eq!(linear_ticks(0.02, 0.43, 9), vec![0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]);
        assert_eq!(linear_ticks(0.02, 0.43, 5), vec![0.1, 0.2, 0.3, 0.4]);
        assert_eq!(linear_ticks(1.0, 1.0, 5), vec![1.0]);
    }

    #[test]
    fn tick_labels() {
        for (v, s) in [
            (0.0, "0"),
            (0.05, "0.05"),
            (0.1, "0.1"),
            (1.0, "1"),
            (12.0, "12"),
            (2.5, "2.5"),
            (1000.0, "1000"),
            (1e-5, "10⁻⁵"),
            (5e-5, "5×10⁻⁵"),
            (1e5, "10⁵"),
            (0.001, "0.001"),
        ] {
            assert_eq!(fmt_tick(v), s, "{v}");
        }
        assert_eq!(fmt_sci(1.0), "10⁰");
        assert_eq!(fmt_sci(0.01), "10⁻²");
        assert_eq!(fmt_sci(100.0), "10²");
        assert_eq!(fmt_sci(5e-5), "5×10⁻⁵");
        assert_eq!(fmt_value(5e-5), "5e-5");
        assert_eq!(fmt_value(0.4), "0.4");
    }

    #[test]
    fn log_bounds_leave_room_for_markers_and_marks() {
        let values = [0.62, 3.0, 29.0];
        let (y0, y1) = log_bounds_px(&values, 0.0, 0.0, 200.0);
        assert_eq!((y0, y1), log_bounds(values));
        let (y0, y1) = log_bounds_px(&values, 60.0, 18.0, 200.0);
        let span = (y1 / y0).ln();
        assert!((y1 / 29.0).ln() / span >= 0.3 * 0.999, "{y0} {y1}");
        assert!((0.62 / y0).ln() / span >= 0.09 * 0.999, "{y0} {y1}");
        assert!(y0 <= 0.5 && y1 >= 50.0);
        // Nothing positive: the default axis.
        assert_eq!(log_bounds_px(&[0.0, f64::NAN], 60.0, 18.0, 200.0), (0.1, 10.0));
    }

    #[test]
    fn thinning_keeps_long_segments_and_the_ends() {
        // Sub-pixel steps along x are merged into segments of >= 3 px.
        let pixels: Vec<(i32, i32)> = (0..10).map(|x| (x, 5)).collect();
        assert_eq!(thin(&pixels, 3), vec![0, 3, 6, 9]);
        // A deep dip spanning one pixel column is kept.
        let dip = [(0, 0), (1, 0), (1, 40), (2, 0), (3, 0)];
        assert_eq!(thin(&dip, 3), vec![0, 2, 4]);
        // The last point replaces a kept point that is too close.
        assert_eq!(thin(&[(0, 0), (5, 0), (6, 0)], 3), vec![0, 2]);
        assert_eq!(thin(&[(0, 0), (1, 0)], 3), vec![0, 1]);
        assert_eq!(thin(&[(0, 0)], 3), vec![0]);
        assert!(thin(&[], 3).is_empty());
    }

    #[test]
    fn decimation_keeps_extremes() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|i| (f64::from(i), f64::from(i % 97))).collect();
        let d = decimate(&pts, 100);
        assert!(d.len() <= 202 && d.len() >= 100);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(d.iter().map(|p| p.1).fold(f64::NAN, f64::max), 96.0);
        assert_eq!(d.iter().map(|p| p.1).fold(f64::NAN, f64::min), 0.0);
        let short = [(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)];
        assert_eq!(decimate(&short, 100), vec![(0.0, 1.0), (2.0, 3.0)]);
    }
}
