//! Plots drawn by `plotters`, as PNG (its bitmap backend, encoded by the
//! `image` crate) and SVG, in one style (`style`): line series (solid or
//! dashed), scatter marks with labels that never overlap (`labels`),
//! shaded x bands, vertical rules for events, linear or logarithmic axes
//! with units, and a legend beside the plot, never over the data. Text is
//! DejaVu Sans through ab_glyph, compiled in: the same data gives the same
//! bytes on every machine.

pub mod labels;
mod raster;
pub mod style;

use std::path::Path;

use anyhow::{anyhow, Context};
use eyelight_adapt::Sample;
use image::ImageEncoder;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use labels::Rect;
use style::{rgb, FONT};

/// An RGB colour, sRGB 8-bit.
pub type Rgb = [u8; 3];

/// How an axis maps its values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    #[default]
    Linear,
    /// Base 10; the range is widened to whole decades, values ≤ 0 are drawn
    /// at its bottom.
    Log,
}

/// One line of the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub color: Rgb,
    /// Dashed (8 px on, 5 px off) instead of solid.
    pub dashed: bool,
    /// Points in data units; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
}

/// A shaded range of x with a label at its top.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub x0: f64,
    pub x1: f64,
    pub color: Rgb,
    pub label: String,
}

/// Points drawn as filled circles (a scatter series), with no line between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Marks {
    pub label: String,
    pub color: Rgb,
    /// Radius of each circle, px.
    pub radius: i32,
    /// Points in data units; non-finite points are not drawn.
    pub points: Vec<(f64, f64)>,
    /// A label beside each point (none where shorter than `points`), placed
    /// where it overlaps nothing; one that finds no place is numbered and
    /// listed under the legend.
    pub labels: Vec<String>,
}

/// Vertical lines across the plot at the `xs` (events, cuts), one legend
/// entry for all.
#[derive(Clone, Debug, PartialEq)]
pub struct Rules {
    pub label: String,
    pub color: Rgb,
    pub xs: Vec<f64>,
}

/// A plot; ranges are taken from the data when not given.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub width: u32,
    pub height: u32,
    pub title: String,
    /// Axis labels, with their units.
    pub x_label: String,
    pub y_label: String,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    pub bands: Vec<Band>,
    pub marks: Vec<Marks>,
    pub rules: Vec<Rules>,
}

impl Plot {
    /// An empty 960×540 plot with linear axes.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Plot {
        Plot {
            width: 960,
            height: 540,
            title: title.to_owned(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            x_range: None,
            y_range: None,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            bands: Vec::new(),
            marks: Vec::new(),
            rules: Vec::new(),
        }
    }

    /// The plot's RGB8 pixels, row-major, top row first.
    pub fn pixels(&self) -> anyhow::Result<Vec<u8>> {
        let (w, h) = self.size();
        let k = raster::K as usize;
        let mut buf = vec![255u8; w as usize * h as usize * 3 * k * k];
        {
            let root = raster::Raster::new(&mut buf, (w, h)).into_drawing_area();
            draw(self, &root)?;
            root.present().map_err(|e| anyhow!("{e}"))?;
        }
        Ok(raster::downsample(&buf, (w, h)))
    }

    /// The plot as a PNG (8-bit RGB).
    pub fn png(&self) -> anyhow::Result<Vec<u8>> {
        let (w, h) = self.size();
        png_rgb8(w, h, &self.pixels()?)
    }

    /// The plot as an SVG document.
    pub fn svg(&self) -> anyhow::Result<String> {
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, self.size()).into_drawing_area();
            draw(self, &root)?;
            root.present().map_err(|e| anyhow!("{e}"))?;
        }
        Ok(s)
    }

    /// Writes the PNG to `png_path` and the SVG beside it (the same name,
    /// `.svg`), each atomically.
    pub fn write_png(&self, png_path: &Path) -> anyhow::Result<()> {
        let png = self
            .png()
            .with_context(|| format!("{}: drawing the plot", png_path.display()))?;
        eyelight_hdr::write_atomic(png_path, &png)?;
        let svg = self
            .svg()
            .with_context(|| format!("{}: drawing the plot", png_path.display()))?;
        eyelight_hdr::write_atomic(&png_path.with_extension("svg"), svg.as_bytes())?;
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        (self.width.max(320), self.height.max(200))
    }
}

/// A PNG of RGB8 `pixels`, `width × height`.
pub fn png_rgb8(width: u32, height: u32, pixels: &[u8]) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(pixels, width, height, image::ExtendedColorType::Rgb8)
        .context("encoding a PNG")?;
    Ok(out)
}

/// Text drawn onto RGB8 `pixels` (`width × height`) in the plots' font:
/// each `(x, y, text, colour)` with its top-left corner at `(x, y)`.
pub fn caption(
    pixels: &mut [u8],
    width: u32,
    height: u32,
    size_px: u32,
    texts: &[(i32, i32, &str, Rgb)],
) -> anyhow::Result<()> {
    style::register_font();
    let k = raster::K as usize;
    let mut big = vec![0u8; pixels.len() * k * k];
    // The picture at K× (nearest), the text drawn over it, filtered down.
    let (w, h) = (width as usize, height as usize);
    for y in 0..h * k {
        for x in 0..w * k {
            let (s, d) = (((y / k) * w + x / k) * 3, (y * w * k + x) * 3);
            big[d..d + 3].copy_from_slice(&pixels[s..s + 3]);
        }
    }
    let root = raster::Raster::new(&mut big, (width, height)).into_drawing_area();
    for &(x, y, t, c) in texts {
        let ts = text_style(size_px, c);
        root.draw_text(t, &ts, (x, y)).map_err(|e| anyhow!("{e}"))?;
    }
    root.present().map_err(|e| anyhow!("{e}"))?;
    drop(root);
    pixels.copy_from_slice(&raster::downsample(&big, (width, height)));
    Ok(())
}

/// A tick label: plain decimals from 10⁻³ to 10⁵ (at most 6 significant
/// digits, trailing zeros dropped), `1e-5`-style beyond.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() {
            String::new()
        } else {
            "0".into()
        };
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let digits = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn text_style(size: u32, color: Rgb) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, size).into_font(),
        color: rgb(color).to_backend_color(),
        pos: Pos::new(HPos::Left, VPos::Top),
    }
}

/// The finite range of `values` (of the positive ones on a log axis),
/// padded by 5 % on a linear axis, widened to whole decades on a log one.
fn auto_range(values: impl Iterator<Item = f64>, scale: Scale, pad: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    match scale {
        Scale::Linear => {
            if !lo.is_finite() {
                (0.0, 1.0)
            } else if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
                (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0))
            } else if pad {
                let p = 0.05 * (hi - lo);
                (lo - p, hi + p)
            } else {
                (lo, hi)
            }
        }
        Scale::Log => {
            if !lo.is_finite() {
                (0.1, 10.0)
            } else {
                decades(lo, hi)
            }
        }
    }
}

/// `[lo, hi]` widened to whole powers of ten (at least one decade).
fn decades(lo: f64, hi: f64) -> (f64, f64) {
    let a = lo.log10().floor();
    let b = hi.log10().ceil().max(a + 1.0);
    (10f64.powf(a), 10f64.powf(b))
}

/// The labelled and the fine ticks of a log axis over `[lo, hi]` (whole
/// decades): every decade labelled, with 2 and 5 × 10^k too when the axis
/// spans at most two decades; fine lines at every 1-9 × 10^k.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (a, b) = (lo.log10().round() as i32, hi.log10().round() as i32);
    let few = b - a <= 2;
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    for e in a..=b {
        let d = 10f64.powi(e);
        for m in 1..10 {
            let v = m as f64 * d;
            if v > hi * (1.0 + 1e-9) {
                break;
            }
            if m == 1 || (few && (m == 2 || m == 5)) {
                bold.push(v);
            }
            light.push(v);
        }
    }
    (bold, light)
}

fn log_axis(
    lo: f64,
    hi: f64,
) -> plotters::coord::combinators::WithKeyPoints<plotters::coord::combinators::LogCoord<f64>> {
    let (bold, light) = log_ticks(lo, hi);
    (lo..hi)
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

/// A legend entry's swatch.
enum Swatch {
    Line(Rgb, bool),
    Mark(Rgb, i32),
    Rule(Rgb),
    Text(String),
}

fn de<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing a plot: {e}")
}

fn draw<DB: DrawingBackend>(plot: &Plot, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
    style::register_font();
    root.fill(&rgb(style::PAPER)).map_err(de)?;
    let (w, _) = root.dim_in_pixel();
    // The legend's entries and its width (the widest label).
    let mut entries: Vec<(Swatch, String)> = Vec::new();
    // Bands carry their labels on the plot.
    for s in plot.series.iter().filter(|s| !s.label.is_empty()) {
        entries.push((Swatch::Line(s.color, s.dashed), s.label.clone()));
    }
    for m in plot.marks.iter().filter(|m| !m.label.is_empty()) {
        entries.push((Swatch::Mark(m.color, m.radius), m.label.clone()));
    }
    for r in plot.rules.iter().filter(|r| !r.xs.is_empty()) {
        entries.push((Swatch::Rule(r.color), r.label.clone()));
    }
    let legend_style = text_style(style::LEGEND_PX, style::INK);
    let text_w = |t: &str, s: &TextStyle| root.estimate_text_size(t, s).map(|d| d.0).unwrap_or(0);
    // Room for the numbered key of labels that find no place: the longest
    // mark label.
    let key_w = plot
        .marks
        .iter()
        .flat_map(|m| m.labels.iter())
        .map(|l| text_w(&format!("99  {l}"), &legend_style))
        .max()
        .unwrap_or(0);
    let legend_w = entries
        .iter()
        .map(|(_, l)| text_w(l, &legend_style) + style::SWATCH_PX + 10)
        .chain(std::iter::once(key_w))
        .max()
        .unwrap_or(0)
        .min(w / 2);
    let (area, side) = if legend_w > 0 {
        root.split_horizontally(w - legend_w - style::LEGEND_GAP_PX - style::MARGIN_PX)
    } else {
        root.split_horizontally(w)
    };
    // The title, top left.
    root.draw_text(
        &plot.title,
        &text_style(style::TITLE_PX, style::INK),
        (style::MARGIN_PX as i32, style::MARGIN_PX as i32),
    )
    .map_err(de)?;
    let all = || {
        plot.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(plot.marks.iter().flat_map(|m| m.points.iter().copied()))
    };
    let (x0, x1) = match (plot.x_range, plot.x_scale) {
        (Some((a, b)), Scale::Log) => decades(a.max(1e-300), b.max(a * 10.0)),
        (Some(r), _) => r,
        (None, s) => auto_range(
            all()
                .map(|p| p.0)
                .chain(plot.bands.iter().flat_map(|b| [b.x0, b.x1])),
            s,
            false,
        ),
    };
    let (y0, y1) = match (plot.y_range, plot.y_scale) {
        (Some((a, b)), Scale::Log) => decades(a.max(1e-300), b.max(a * 10.0)),
        (Some(r), _) => r,
        (None, s) => auto_range(all().map(|p| p.1), s, true),
    };
    let mut builder = ChartBuilder::on(&area);
    builder
        .margin_top(style::MARGIN_PX + style::TITLE_PX + 12)
        .margin_left(style::MARGIN_PX)
        .margin_right(style::MARGIN_PX)
        .margin_bottom(style::MARGIN_PX)
        .x_label_area_size(style::TICK_PX + style::AXIS_LABEL_PX + 24)
        .y_label_area_size(style::AXIS_LABEL_PX + 8 * style::TICK_PX / 2 + 20);
    let ranges = Ranges { x0, x1, y0, y1 };
    let key = match (plot.x_scale, plot.y_scale) {
        (Scale::Linear, Scale::Linear) => {
            let mut c = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(de)?;
            body(plot, &mut c, root, ranges)?
        }
        (Scale::Linear, Scale::Log) => {
            let mut c = builder
                .build_cartesian_2d(x0..x1, log_axis(y0, y1))
                .map_err(de)?;
            body(plot, &mut c, root, ranges)?
        }
        (Scale::Log, Scale::Linear) => {
            let mut c = builder
                .build_cartesian_2d(log_axis(x0, x1), y0..y1)
                .map_err(de)?;
            body(plot, &mut c, root, ranges)?
        }
        (Scale::Log, Scale::Log) => {
            let mut c = builder
                .build_cartesian_2d(log_axis(x0, x1), log_axis(y0, y1))
                .map_err(de)?;
            body(plot, &mut c, root, ranges)?
        }
    };
    if !key.is_empty() {
        entries.push((Swatch::Text("labels".into()), String::new()));
        for (n, l) in key {
            entries.push((Swatch::Text(n.to_string()), l));
        }
    }
    legend(&side, &entries, &legend_style)
}

#[derive(Clone, Copy)]
struct Ranges {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

/// The legend, down the side area from the plot's top.
fn legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    ts: &TextStyle,
) -> anyhow::Result<()> {
    let row = style::LEGEND_PX as i32 + 9;
    let mut y = (style::MARGIN_PX + style::TITLE_PX + 14) as i32;
    let sw = style::SWATCH_PX as i32;
    for (s, label) in entries {
        let mid = y + style::LEGEND_PX as i32 / 2;
        match s {
            Swatch::Line(c, dashed) => {
                let st = rgb(*c).stroke_width(style::LINE_PX);
                if *dashed {
                    for k in 0..3 {
                        let a = k * 13;
                        side.draw(&PathElement::new(
                            vec![(a, mid), ((a + 8).min(sw), mid)],
                            st,
                        ))
                        .map_err(de)?;
                    }
                } else {
                    side.draw(&PathElement::new(vec![(0, mid), (sw, mid)], st))
                        .map_err(de)?;
                }
            }
            Swatch::Mark(c, r) => {
                side.draw(&Circle::new((sw / 2, mid), *r, rgb(*c).filled()))
                    .map_err(de)?;
            }
            Swatch::Rule(c) => {
                side.draw(&PathElement::new(
                    vec![(sw / 2, y - 2), (sw / 2, y + row - 4)],
                    rgb(*c).stroke_width(style::LINE_PX),
                ))
                .map_err(de)?;
            }
            Swatch::Text(t) => {
                side.draw_text(t, ts, (0, y)).map_err(de)?;
            }
        }
        side.draw_text(label, ts, (sw + 10, y)).map_err(de)?;
        y += row;
    }
    Ok(())
}

/// The axes, bands, rules, series and marks; returns the numbered key of
/// the mark labels that found no place.
fn body<DB, X, Y>(
    plot: &Plot,
    chart: &mut ChartContext<DB, Cartesian2d<X, Y>>,
    root: &DrawingArea<DB, Shift>,
    r: Ranges,
) -> anyhow::Result<Vec<(usize, String)>>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let fmt = |v: &f64| tick_label(*v);
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .x_labels(9)
        .y_labels(8)
        .max_light_lines(4)
        .label_style(text_style(style::TICK_PX, style::INK))
        .axis_desc_style(text_style(style::AXIS_LABEL_PX, style::INK))
        .bold_line_style(rgb(style::GRID))
        .light_line_style(rgb(style::GRID_FINE))
        .axis_style(rgb(style::INK).stroke_width(1))
        .draw()
        .map_err(de)?;
    // Values outside the ranges are drawn at their edge.
    let (ylo, yhi) = (r.y0.min(r.y1), r.y0.max(r.y1));
    let (xlo, xhi) = (r.x0.min(r.x1), r.x0.max(r.x1));
    let clamp = |(x, y): (f64, f64)| -> (f64, f64) {
        let y = if plot.y_scale == Scale::Log && (y.is_nan() || y <= 0.0) {
            ylo
        } else {
            y
        };
        let x = if plot.x_scale == Scale::Log && (x.is_nan() || x <= 0.0) {
            xlo
        } else {
            x
        };
        (x.clamp(xlo, xhi), y.clamp(ylo, yhi))
    };
    let note = text_style(style::NOTE_PX, style::INK);
    let frame = {
        let (a, b) = (
            chart.backend_coord(&(xlo, yhi)),
            chart.backend_coord(&(xhi, ylo)),
        );
        Rect {
            x0: a.0.min(b.0),
            y0: a.1.min(b.1),
            x1: a.0.max(b.0),
            y1: a.1.max(b.1),
        }
    };
    // Bands, their labels at the top.
    let mut taken: Vec<Rect> = Vec::new();
    for b in &plot.bands {
        let (a, c) = (b.x0.max(xlo), b.x1.min(xhi));
        if c < a {
            continue;
        }
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, ylo), (c, yhi)],
                rgb(b.color).filled(),
            )))
            .map_err(de)?;
    }
    // Rules (one legend entry for each set).
    for rules in &plot.rules {
        for &x in rules
            .xs
            .iter()
            .filter(|x| x.is_finite() && (xlo..=xhi).contains(*x))
        {
            chart
                .draw_series(LineSeries::new(
                    [(x, ylo), (x, yhi)],
                    rgb(rules.color).stroke_width(1),
                ))
                .map_err(de)?;
        }
    }
    for s in &plot.series {
        let st = rgb(s.color).stroke_width(style::LINE_PX);
        for seg in s
            .points
            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
            .filter(|seg| !seg.is_empty())
        {
            let pts: Vec<(f64, f64)> = seg.iter().map(|&p| clamp(p)).collect();
            if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts,
                        style::DASH_ON_PX,
                        style::DASH_OFF_PX,
                        st,
                    ))
                    .map_err(de)?;
            } else {
                chart.draw_series(LineSeries::new(pts, st)).map_err(de)?;
            }
        }
    }
    for b in &plot.bands {
        if b.x1 < xlo || b.x0 > xhi {
            continue;
        }
        // At the band's top left, a line lower for each label it would
        // overlap.
        let (px, py) = chart.backend_coord(&(b.x0.max(xlo), yhi));
        let (tw, th) = root.estimate_text_size(&b.label, &note).map_err(de)?;
        let mut r = Rect::at(px + 4, py + 4, (tw, th));
        while taken.iter().any(|t| t.overlaps(&r)) && r.y1 < frame.y1 {
            r = Rect::at(r.x0, r.y0 + th as i32 + 3, (tw, th));
        }
        root.draw_text(&b.label, &note, (r.x0, r.y0)).map_err(de)?;
        taken.push(r);
    }
    // Marks and their labels.
    let mut pts_px = Vec::new();
    let mut wanted: Vec<(usize, usize, String)> = Vec::new();
    for (k, m) in plot.marks.iter().enumerate() {
        let visible: Vec<(usize, (f64, f64))> = m
            .points
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, p)| p.0.is_finite() && p.1.is_finite())
            .collect();
        chart
            .draw_series(
                visible
                    .iter()
                    .map(|&(_, p)| Circle::new(clamp(p), m.radius, rgb(m.color).filled())),
            )
            .map_err(de)?;
        for &(i, p) in &visible {
            pts_px.push(chart.backend_coord(&clamp(p)));
            if let Some(l) = m.labels.get(i) {
                wanted.push((k, pts_px.len() - 1, l.clone()));
            }
        }
    }
    let mut key = Vec::new();
    if !wanted.is_empty() {
        let mark = plot.marks.iter().map(|m| m.radius).max().unwrap_or(3);
        let sizes: Vec<(u32, u32)> = wanted
            .iter()
            .map(|(_, _, l)| root.estimate_text_size(l, &note).unwrap_or((0, 0)))
            .collect();
        let at: Vec<(i32, i32)> = wanted.iter().map(|w| pts_px[w.1]).collect();
        // Every mark is an obstacle, not only the labelled ones.
        let marks: Vec<Rect> = pts_px.iter().map(|&p| Rect::around(p, mark)).collect();
        let obstacles: Vec<Rect> = taken.iter().chain(&marks).copied().collect();
        let placed = labels::place(&at, &sizes, mark, frame, &obstacles);
        let mut numbered_at = Vec::new();
        let mut numbered = Vec::new();
        for (i, p) in placed.iter().enumerate() {
            match p {
                Some(r) => {
                    root.draw_text(&wanted[i].2, &note, (r.x0, r.y0))
                        .map_err(de)?;
                    taken.push(*r);
                }
                None => {
                    key.push((key.len() + 1, wanted[i].2.clone()));
                    numbered_at.push(at[i]);
                    numbered.push(key.len().to_string());
                }
            }
        }
        // The numbers themselves, placed the same way around everything
        // drawn so far.
        let sizes: Vec<(u32, u32)> = numbered
            .iter()
            .map(|l| root.estimate_text_size(l, &note).unwrap_or((0, 0)))
            .collect();
        let obstacles: Vec<Rect> = taken.iter().chain(&marks).copied().collect();
        let placed = labels::place(&numbered_at, &sizes, mark, frame, &obstacles);
        for (i, p) in placed.iter().enumerate() {
            if let Some(r) = p {
                root.draw_text(&numbered[i], &note, (r.x0, r.y0))
                    .map_err(de)?;
            }
        }
    }
    Ok(key)
}

/// Luminance against time of recorded `samples` on a log axis, cd/m², with
/// the stimulus drawn through the `(t_ns, cd/m²)` points `stimulus`
/// (minutes beyond 10 min, seconds below).
pub fn samples_plot(title: &str, stimulus: &[(u64, f64)], samples: &[Sample]) -> Plot {
    let end = samples.last().map_or(0, |s| s.t_ns);
    let (unit, label) = if end > 600_000_000_000 {
        (60e9, "time (min)")
    } else {
        (1e9, "time (s)")
    };
    let lg = |v: f64| v.max(1e-6);
    let stride = samples.len().div_ceil(4000).max(1);
    let picked: Vec<&Sample> = samples
        .iter()
        .step_by(stride)
        .chain(samples.last())
        .collect();
    let line = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        picked
            .iter()
            .map(|s| (s.t_ns as f64 / unit, lg(f(s))))
            .collect()
    };
    let stim: Vec<(f64, f64)> = stimulus
        .iter()
        .map(|&(t, l)| (t as f64 / unit, lg(l)))
        .collect();
    let mut p = Plot::new(title, label, "luminance (cd/m², log scale)");
    p.x_range = Some((0.0, (end as f64 / unit).max(1e-9)));
    p.y_scale = Scale::Log;
    p.series = vec![
        Series {
            label: "stimulus (cd/m²)".into(),
            color: style::STIMULUS,
            dashed: false,
            points: stim,
        },
        Series {
            label: "cone adaptation (cd/m²)".into(),
            color: style::CONE,
            dashed: false,
            points: line(&|s| s.readout.cone),
        },
        Series {
            label: "rod adaptation (scotopic cd/m²)".into(),
            color: style::ROD,
            dashed: false,
            points: line(&|s| s.readout.rod),
        },
        Series {
            label: "threshold (cd/m²)".into(),
            color: style::THRESHOLD,
            dashed: true,
            points: line(&|s| s.readout.threshold),
        },
    ];
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_decimals() {
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(1000.0), "1000");
        assert_eq!(tick_label(0.001), "0.001");
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(2.5e-7), "2.5e-7");
        assert_eq!(tick_label(1e6), "1e6");
        assert_eq!(tick_label(-12.25), "-12.25");
    }

    #[test]
    fn log_ticks_label_decades_and_more_on_short_axes() {
        let (bold, light) = log_ticks(0.01, 10.0);
        assert_eq!(bold.len(), 4);
        assert!((bold[1] - 0.1).abs() < 1e-12 && (bold[3] - 10.0).abs() < 1e-9);
        assert_eq!(light.len(), 28);
        let (bold, _) = log_ticks(1.0, 100.0);
        assert_eq!(bold, vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]);
    }

    #[test]
    fn a_single_point_gets_a_range_around_it() {
        assert_eq!(
            auto_range([0.0].into_iter(), Scale::Linear, true),
            (-0.5, 0.5)
        );
        assert_eq!(
            auto_range([4.0, 4.0].into_iter(), Scale::Linear, true),
            (2.0, 6.0)
        );
        assert_eq!(
            auto_range([-1.0, 5.0].into_iter(), Scale::Log, true),
            (1.0, 10.0)
        );
        let mut p = sine();
        p.series[0].points.truncate(1);
        assert_eq!(p.pixels().unwrap().len(), 320 * 200 * 3);
    }

    #[test]
    fn log_ranges_are_whole_decades() {
        assert_eq!(decades(0.03, 700.0), (0.01, 1000.0));
        let (a, b) = decades(2.0, 3.0);
        assert_eq!((a, b), (1.0, 10.0));
    }

    fn sine() -> Plot {
        let mut p = Plot::new("T", "x (s)", "y (m)");
        p.width = 320;
        p.height = 200;
        p.series.push(Series {
            label: "a".into(),
            color: [200, 0, 0],
            dashed: false,
            points: (0..50)
                .map(|i| (i as f64, (i as f64 * 0.3).sin()))
                .collect(),
        });
        p
    }

    #[test]
    fn the_same_plot_gives_the_same_bytes_and_draws_its_line() {
        let p = sine();
        let (a, b) = (p.pixels().unwrap(), p.pixels().unwrap());
        assert_eq!(a, b);
        assert_eq!(a.len(), 320 * 200 * 3);
        assert!(a.chunks(3).filter(|c| *c == [200, 0, 0]).count() > 100);
        // Text is anti-aliased: grey levels between the ink and the paper.
        assert!(a
            .chunks(3)
            .any(|c| c[0] == c[1] && c[1] == c[2] && c[0] > 60 && c[0] < 200));
        let svg = p.svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("x (s)") && svg.contains("#C80000"));
    }
}
