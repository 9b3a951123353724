//! A small deterministic line-plot rasterizer: axes with "nice" ticks and
//! labels, line series (solid or dashed), shaded x bands, a legend, and a
//! PNG. Integer and f64 arithmetic only, so the same data gives the same
//! bytes everywhere. Text uses a built-in 5×7 pixel font (upper case,
//! digits and a few signs; lower case is drawn as upper case).

use std::path::Path;

use anyhow::Context;
use eyelight_adapt::Sample;
use image::ImageEncoder;

/// An RGB colour, sRGB 8-bit.
pub type Rgb = [u8; 3];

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

/// A line plot; ranges are taken from the data when not given.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub width: u32,
    pub height: u32,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub series: Vec<Series>,
    pub bands: Vec<Band>,
}

/// Points drawn as filled squares (a scatter series), with no line between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Marks {
    pub label: String,
    pub color: Rgb,
    /// Half the side of each square, px.
    pub radius: i64,
    /// Points in data units; non-finite points are not drawn.
    pub points: Vec<(f64, f64)>,
    /// A label beside each point (none where shorter than `points`).
    pub labels: Vec<String>,
}

/// An RGB8 raster, row-major, top row first.
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

/// Glyph rows, 5 columns each ('#' set), for the characters the plots use.
fn glyph(c: char) -> [&'static str; 7] {
    match c.to_ascii_uppercase() {
        '0' => [
            ".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###.",
        ],
        '1' => [
            "..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        '2' => [
            ".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####",
        ],
        '3' => [
            "####.", "....#", "....#", ".###.", "....#", "....#", "####.",
        ],
        '4' => [
            "...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#.",
        ],
        '5' => [
            "#####", "#....", "####.", "....#", "....#", "#...#", ".###.",
        ],
        '6' => [
            "..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###.",
        ],
        '7' => [
            "#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#...",
        ],
        '8' => [
            ".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###.",
        ],
        '9' => [
            ".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##..",
        ],
        'A' => [
            ".###.", "#...#", "#...#", "#####", "#...#", "#...#", "#...#",
        ],
        'B' => [
            "####.", "#...#", "#...#", "####.", "#...#", "#...#", "####.",
        ],
        'C' => [
            ".###.", "#...#", "#....", "#....", "#....", "#...#", ".###.",
        ],
        'D' => [
            "####.", "#...#", "#...#", "#...#", "#...#", "#...#", "####.",
        ],
        'E' => [
            "#####", "#....", "#....", "####.", "#....", "#....", "#####",
        ],
        'F' => [
            "#####", "#....", "#....", "####.", "#....", "#....", "#....",
        ],
        'G' => [
            ".###.", "#...#", "#....", "#.###", "#...#", "#...#", ".####",
        ],
        'H' => [
            "#...#", "#...#", "#...#", "#####", "#...#", "#...#", "#...#",
        ],
        'I' => [
            ".###.", "..#..", "..#..", "..#..", "..#..", "..#..", ".###.",
        ],
        'J' => [
            "..###", "...#.", "...#.", "...#.", "...#.", "#..#.", ".##..",
        ],
        'K' => [
            "#...#", "#..#.", "#.#..", "##...", "#.#..", "#..#.", "#...#",
        ],
        'L' => [
            "#....", "#....", "#....", "#....", "#....", "#....", "#####",
        ],
        'M' => [
            "#...#", "##.##", "#.#.#", "#.#.#", "#...#", "#...#", "#...#",
        ],
        'N' => [
            "#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#",
        ],
        'O' => [
            ".###.", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.",
        ],
        'P' => [
            "####.", "#...#", "#...#", "####.", "#....", "#....", "#....",
        ],
        'Q' => [
            ".###.", "#...#", "#...#", "#...#", "#.#.#", "#..#.", ".##.#",
        ],
        'R' => [
            "####.", "#...#", "#...#", "####.", "#.#..", "#..#.", "#...#",
        ],
        'S' => [
            ".####", "#....", "#....", ".###.", "....#", "....#", "####.",
        ],
        'T' => [
            "#####", "..#..", "..#..", "..#..", "..#..", "..#..", "..#..",
        ],
        'U' => [
            "#...#", "#...#", "#...#", "#...#", "#...#", "#...#", ".###.",
        ],
        'V' => [
            "#...#", "#...#", "#...#", "#...#", "#...#", ".#.#.", "..#..",
        ],
        'W' => [
            "#...#", "#...#", "#...#", "#.#.#", "#.#.#", "#.#.#", ".#.#.",
        ],
        'X' => [
            "#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#",
        ],
        'Y' => [
            "#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#..",
        ],
        'Z' => [
            "#####", "....#", "...#.", "..#..", ".#...", "#....", "#####",
        ],
        '.' => [
            ".....", ".....", ".....", ".....", ".....", ".##..", ".##..",
        ],
        ',' => [
            ".....", ".....", ".....", ".....", ".##..", "..#..", ".#...",
        ],
        '-' => [
            ".....", ".....", ".....", "#####", ".....", ".....", ".....",
        ],
        '+' => [
            ".....", "..#..", "..#..", "#####", "..#..", "..#..", ".....",
        ],
        '=' => [
            ".....", ".....", "#####", ".....", "#####", ".....", ".....",
        ],
        ':' => [
            ".....", ".##..", ".##..", ".....", ".##..", ".##..", ".....",
        ],
        '(' => [
            "...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#.",
        ],
        ')' => [
            ".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#...",
        ],
        '/' => [
            ".....", "....#", "...#.", "..#..", ".#...", "#....", ".....",
        ],
        '%' => [
            "##...", "##..#", "...#.", "..#..", ".#...", "#..##", "...##",
        ],
        '>' => [
            ".#...", "..#..", "...#.", "....#", "...#.", "..#..", ".#...",
        ],
        '<' => [
            "...#.", "..#..", ".#...", "#....", ".#...", "..#..", "...#.",
        ],
        '~' => [
            ".....", ".....", ".#...", "#.#.#", "...#.", ".....", ".....",
        ],
        _ => [
            ".....", ".....", ".....", ".....", ".....", ".....", ".....",
        ],
    }
}

/// Text scale: each font pixel is `TEXT_SCALE`² screen pixels.
const TEXT_SCALE: i64 = 2;
/// Advance per character, screen pixels.
const ADVANCE: i64 = 6 * TEXT_SCALE;

impl Canvas {
    pub fn new(width: u32, height: u32, background: Rgb) -> Canvas {
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            pixels.extend_from_slice(&background);
        }
        Canvas {
            width,
            height,
            pixels,
        }
    }

    /// Set a pixel (outside: ignored).
    pub fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&c);
        }
    }

    pub fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    /// Text with its top-left corner at `(x, y)`.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb) {
        for (i, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for (col, b) in bits.bytes().enumerate() {
                    if b == b'#' {
                        let px = x + i as i64 * ADVANCE + col as i64 * TEXT_SCALE;
                        let py = y + row as i64 * TEXT_SCALE;
                        self.fill(px, py, px + TEXT_SCALE - 1, py + TEXT_SCALE - 1, c);
                    }
                }
            }
        }
    }

    /// Text rotated by 90° (reading bottom to top), its bottom-left at `(x, y)`.
    pub fn text_up(&mut self, x: i64, y: i64, s: &str, c: Rgb) {
        for (i, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for (col, b) in bits.bytes().enumerate() {
                    if b == b'#' {
                        let px = x + row as i64 * TEXT_SCALE;
                        let py = y - i as i64 * ADVANCE - col as i64 * TEXT_SCALE;
                        self.fill(px, py - TEXT_SCALE + 1, px + TEXT_SCALE - 1, py, c);
                    }
                }
            }
        }
    }

    /// A 2-px line from `a` to `b` (pixel units), sampled every 0.25 px;
    /// `dash` = Some(phase) draws 8 px on, 5 px off, continuing the phase.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb, dash: Option<&mut f64>) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        let n = ((len * 4.0).ceil() as i64).clamp(1, 1 << 20);
        let mut phase = dash;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let on = match phase.as_deref_mut() {
                Some(p) => {
                    if i > 0 {
                        *p += len / n as f64;
                    }
                    (*p % 13.0) < 8.0
                }
                None => true,
            };
            if on {
                let (x, y) = ((a.0 + dx * t).round() as i64, (a.1 + dy * t).round() as i64);
                self.fill(x, y, x + 1, y + 1, c);
            }
        }
    }

    /// The PNG of the canvas (8-bit RGB).
    pub fn png(&self) -> anyhow::Result<Vec<u8>> {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(
                &self.pixels,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .context("encoding the plot as PNG")?;
        Ok(out)
    }
}

/// Tick positions for `[lo, hi]`: multiples of 1, 2 or 5 × 10^k, about
/// `target` of them.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return vec![lo];
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powi(raw.log10().floor() as i32);
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label: as few decimals as the step needs.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_owned()
    } else {
        s
    }
}

fn data_range(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in points.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

impl Plot {
    /// Draw the plot.
    pub fn render(&self) -> Canvas {
        self.render_with_marks(&[])
    }

    /// Draw the plot with scatter series `marks` over its lines (their points
    /// count in the ranges taken from the data; they have legend entries too).
    pub fn render_with_marks(&self, marks: &[Marks]) -> Canvas {
        const WHITE: Rgb = [255, 255, 255];
        const INK: Rgb = [40, 40, 40];
        const GRID: Rgb = [226, 226, 226];
        let (w, h) = (self.width.max(200) as i64, self.height.max(150) as i64);
        let mut cv = Canvas::new(w as u32, h as u32, WHITE);
        let (left, right, top, bottom) = (110i64, w - 30, 50i64, h - 70);
        let (x0, x1) = self.x_range.unwrap_or_else(|| {
            data_range(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0))
                    .chain(marks.iter().flat_map(|m| m.points.iter().map(|p| p.0))),
            )
        });
        let (y0, y1) = self.y_range.unwrap_or_else(|| {
            let (a, b) = data_range(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1))
                    .chain(marks.iter().flat_map(|m| m.points.iter().map(|p| p.1))),
            );
            let pad = 0.05 * (b - a);
            (a - pad, b + pad)
        });
        let px = |x: f64| left as f64 + (x - x0) / (x1 - x0) * (right - left) as f64;
        let py = |y: f64| bottom as f64 - (y - y0) / (y1 - y0) * (bottom - top) as f64;
        // Bands, then the grid and the ticks.
        for b in &self.bands {
            let (a, c) = (
                px(b.x0.max(x0)).round() as i64,
                px(b.x1.min(x1)).round() as i64,
            );
            if c >= a {
                cv.fill(a, top, c, bottom, b.color);
                cv.text(a + 4, bottom - 22, &b.label, INK);
            }
        }
        let xt = nice_ticks(x0, x1, 8);
        let yt = nice_ticks(y0, y1, 6);
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for &t in &xt {
            let x = px(t).round() as i64;
            cv.fill(x, top, x, bottom, GRID);
            cv.fill(x, bottom, x, bottom + 6, INK);
            let label = tick_label(t, xstep);
            cv.text(
                x - label.len() as i64 * ADVANCE / 2,
                bottom + 12,
                &label,
                INK,
            );
        }
        for &t in &yt {
            let y = py(t).round() as i64;
            cv.fill(left, y, right, y, GRID);
            cv.fill(left - 6, y, left, y, INK);
            let label = tick_label(t, ystep);
            cv.text(left - 10 - label.len() as i64 * ADVANCE, y - 7, &label, INK);
        }
        cv.fill(left, top, left + 1, bottom, INK);
        cv.fill(left, bottom, right, bottom + 1, INK);
        // Series, clipped to the frame.
        for s in &self.series {
            let mut phase = 0.0;
            for pair in s.points.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
                    continue;
                }
                let clip = |v: f64, lo: f64, hi: f64| v.clamp(lo.min(hi), lo.max(hi));
                let pa = (
                    clip(px(a.0), left as f64, right as f64),
                    clip(py(a.1), top as f64, bottom as f64),
                );
                let pb = (
                    clip(px(b.0), left as f64, right as f64),
                    clip(py(b.1), top as f64, bottom as f64),
                );
                cv.line(pa, pb, s.color, s.dashed.then_some(&mut phase));
            }
        }
        for m in marks {
            for (k, &(x, y)) in m.points.iter().enumerate() {
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                let (cx, cy) = (px(x).round() as i64, py(y).round() as i64);
                if cx < left || cx > right || cy < top || cy > bottom {
                    continue;
                }
                cv.fill(
                    cx - m.radius,
                    cy - m.radius,
                    cx + m.radius,
                    cy + m.radius,
                    m.color,
                );
                if let Some(l) = m.labels.get(k) {
                    let dy = if k % 2 == 0 { -14 } else { 4 };
                    cv.text(cx + m.radius + 4, cy + dy, l, INK);
                }
            }
        }
        // Title, axis labels, legend.
        cv.text(left, 16, &self.title, INK);
        let xl = self.x_label.len() as i64 * ADVANCE;
        cv.text((left + right) / 2 - xl / 2, bottom + 40, &self.x_label, INK);
        let yl = self.y_label.len() as i64 * ADVANCE;
        cv.text_up(14, (top + bottom) / 2 + yl / 2, &self.y_label, INK);
        let lw = self
            .series
            .iter()
            .map(|s| s.label.len() as i64)
            .chain(marks.iter().map(|m| m.label.len() as i64))
            .max()
            .unwrap_or(0)
            * ADVANCE
            + 50;
        let (lx, mut ly) = (right - lw - 10, top + 10);
        cv.fill(
            lx - 8,
            ly - 8,
            right - 2,
            ly + 22 * (self.series.len() + marks.len()) as i64,
            WHITE,
        );
        for s in &self.series {
            let mut phase = 0.0;
            cv.line(
                (lx as f64, ly as f64 + 7.0),
                (lx as f64 + 34.0, ly as f64 + 7.0),
                s.color,
                s.dashed.then_some(&mut phase),
            );
            cv.text(lx + 42, ly, &s.label, INK);
            ly += 22;
        }
        for m in marks {
            cv.fill(
                lx + 17 - m.radius,
                ly + 7 - m.radius,
                lx + 17 + m.radius,
                ly + 7 + m.radius,
                m.color,
            );
            cv.text(lx + 42, ly, &m.label, INK);
            ly += 22;
        }
        cv
    }

    /// Render and write a PNG atomically.
    pub fn write_png(&self, path: &Path) -> anyhow::Result<()> {
        let bytes = self.render().png()?;
        eyelight_hdr::write_atomic(path, &bytes)?;
        Ok(())
    }
}

/// Log10 luminance against time of recorded `samples`, with the stimulus
/// drawn through the `(t_ns, cd/m²)` points `stimulus` (minutes beyond
/// 10 min, seconds below).
pub fn samples_plot(title: &str, stimulus: &[(u64, f64)], samples: &[Sample]) -> Plot {
    let end = samples.last().map_or(0, |s| s.t_ns);
    let (unit, label) = if end > 600_000_000_000 {
        (60e9, "TIME (MIN)")
    } else {
        (1e9, "TIME (S)")
    };
    let lg = |v: f64| v.max(1e-6).log10();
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
    Plot {
        width: 960,
        height: 540,
        title: title.to_string(),
        x_label: label.into(),
        y_label: "LOG10 LUMINANCE (CD/M2)".into(),
        x_range: Some((0.0, end as f64 / unit)),
        y_range: None,
        series: vec![
            Series {
                label: "STIMULUS".into(),
                color: [150, 150, 150],
                dashed: false,
                points: stim,
            },
            Series {
                label: "CONE ADAPTATION".into(),
                color: [230, 120, 0],
                dashed: false,
                points: line(&|s| s.readout.cone),
            },
            Series {
                label: "ROD ADAPTATION (SCOT.)".into(),
                color: [30, 90, 210],
                dashed: false,
                points: line(&|s| s.readout.rod),
            },
            Series {
                label: "THRESHOLD".into(),
                color: [200, 20, 40],
                dashed: true,
                points: line(&|s| s.readout.threshold),
            },
        ],
        bands: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_are_round_numbers_inside_the_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        assert_eq!(nice_ticks(-3.2, 1.1, 5), vec![-3.0, -2.0, -1.0, 0.0, 1.0]);
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(0.5, 0.5), "0.5");
    }

    #[test]
    fn the_same_plot_gives_the_same_bytes() {
        let p = Plot {
            width: 320,
            height: 200,
            title: "T".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: None,
            y_range: None,
            series: vec![Series {
                label: "a".into(),
                color: [200, 0, 0],
                dashed: true,
                points: (0..50)
                    .map(|i| (i as f64, (i as f64 * 0.3).sin()))
                    .collect(),
            }],
            bands: vec![],
        };
        let (a, b) = (p.render(), p.render());
        assert_eq!(a.pixels, b.pixels);
        assert!(a.pixels.chunks(3).any(|c| c == [200, 0, 0]));
    }
}
