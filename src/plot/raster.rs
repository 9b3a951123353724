//! The PNG path: a plotters drawing backend that draws at `K`× the size
//! into a bitmap and box-filters it down (supersampling, so that lines and
//! marks are anti-aliased like the text), and lays out and draws text
//! itself with ab_glyph from the committed font: each glyph at its pen
//! position plus its own bounds (plotters' ab_glyph path drops the left
//! side bearing, which spaces letters unevenly).

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// Supersampling factor per axis.
pub const K: u32 = 3;

fn font() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    F.get_or_init(|| {
        // A test draws with it: the committed file is a valid font.
        FontRef::try_from_slice(super::style::FONT_BYTES).expect("the committed font parses")
    })
}

/// `text`'s pen positions (x of each glyph, pixels at `size`), its width
/// and its height (ascent − descent).
fn layout(text: &str, size: f32) -> (Vec<(ab_glyph::GlyphId, f32)>, f32, f32) {
    let f = font().as_scaled(PxScale::from(size));
    let mut x = 0.0;
    let mut prev = None;
    let mut out = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            x += f.kern(p, id);
        }
        out.push((id, x));
        x += f.h_advance(id);
        prev = Some(id);
    }
    (out, x, f.ascent() - f.descent())
}

/// A style with its stroke `k` times as wide.
struct Wide<'s, S>(&'s S, u32);

impl<S: BackendStyle> BackendStyle for Wide<'_, S> {
    fn color(&self) -> BackendColor {
        self.0.color()
    }
    fn stroke_width(&self) -> u32 {
        self.0.stroke_width() * self.1
    }
}

/// The backend: plotters sees `w × h`, the bitmap is `K·w × K·h`.
pub struct Raster<'a> {
    inner: BitMapBackend<'a>,
    size: (u32, u32),
}

impl<'a> Raster<'a> {
    /// Over `buf`, RGB8 of `K·w × K·h`.
    pub fn new(buf: &'a mut [u8], (w, h): (u32, u32)) -> Raster<'a> {
        Raster {
            inner: BitMapBackend::with_buffer(buf, (w * K, h * K)),
            size: (w, h),
        }
    }
}

/// A point's position in the bitmap: the centre of its `K × K` block.
fn up(p: BackendCoord) -> BackendCoord {
    let k = K as i32;
    (p.0 * k + k / 2, p.1 * k + k / 2)
}

/// `K·w × K·h` RGB8 box-filtered down to `w × h`.
pub fn downsample(big: &[u8], (w, h): (u32, u32)) -> Vec<u8> {
    let (w, h, k) = (w as usize, h as usize, K as usize);
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut s = 0u32;
                for dy in 0..k {
                    let row = (y * k + dy) * w * k;
                    for dx in 0..k {
                        s += big[(row + x * k + dx) * 3 + c] as u32;
                    }
                }
                let n = (k * k) as u32;
                out[(y * w + x) * 3 + c] = ((s + n / 2) / n) as u8;
            }
        }
    }
    out
}

type Error<'a> = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

impl<'a> DrawingBackend for Raster<'a> {
    type ErrorType = Error<'a>;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let k = K as i32;
        self.inner.draw_rect(
            (p.0 * k, p.1 * k),
            (p.0 * k + k - 1, p.1 * k + k - 1),
            &color,
            true,
        )
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let k = K as i32;
        if from.0 == to.0 || from.1 == to.1 {
            // Axis-aligned: a block of K·width pixels across.
            let w = (style.stroke_width().max(1) * K) as i32;
            let (a, b) = (up(from), up(to));
            let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
            let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
            let (x0, x1, y0, y1) = if from.1 == to.1 {
                (x0 - k / 2, x1 + k / 2, y0 - w / 2, y0 - w / 2 + w - 1)
            } else {
                (x0 - w / 2, x0 - w / 2 + w - 1, y0 - k / 2, y1 + k / 2)
            };
            return self
                .inner
                .draw_rect((x0, y0), (x1, y1), &style.color(), true);
        }
        self.inner.draw_line(up(from), up(to), &Wide(style, K))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        ul: BackendCoord,
        br: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let k = K as i32;
        if fill {
            self.inner.draw_rect(
                (ul.0 * k, ul.1 * k),
                (br.0 * k + k - 1, br.1 * k + k - 1),
                &style.color(),
                true,
            )
        } else {
            let (a, b) = (ul, br);
            for (p, q) in [
                (a, (b.0, a.1)),
                ((b.0, a.1), b),
                (b, (a.0, b.1)),
                ((a.0, b.1), a),
            ] {
                self.draw_line(p, q, style)?;
            }
            Ok(())
        }
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let pts: Vec<BackendCoord> = path.into_iter().map(up).collect();
        if style.stroke_width() <= 1 {
            // A K-wide polyline at K×.
            let v = plotters_backend::rasterizer::polygonize(&pts, K);
            return self.inner.fill_polygon(v, &style.color());
        }
        self.inner.draw_path(pts, &Wide(style, K))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner
            .draw_circle(up(center), radius * K, &Wide(style, K), fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let v: Vec<BackendCoord> = vert.into_iter().map(up).collect();
        self.inner.fill_polygon(v, &style.color())
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let k = K as f32;
        let size = style.size() as f32 * k;
        let (glyphs, width, height) = layout(text, size);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Right => -width,
            HPos::Center => -width / 2.0,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.0,
            VPos::Center => -height / 2.0,
            VPos::Bottom => -height,
        };
        let f = font().as_scaled(PxScale::from(size));
        let ascent = f.ascent();
        let trans = style.transform();
        let origin = (pos.0 * K as i32, pos.1 * K as i32);
        let mut dots = Vec::new();
        for (id, x) in glyphs {
            let g = id.with_scale_and_position(PxScale::from(size), ab_glyph::point(x, ascent));
            if let Some(o) = font().outline_glyph(g) {
                let b = o.px_bounds();
                o.draw(|gx, gy, cov| {
                    let px = (b.min.x + gx as f32 + dx).round() as i32;
                    let py = (b.min.y + gy as f32 + dy).round() as i32;
                    let (tx, ty) = trans.transform(px, py);
                    dots.push(((origin.0 + tx, origin.1 + ty), cov));
                });
            }
        }
        for (p, cov) in dots {
            if cov > 0.0 {
                self.inner.draw_pixel(
                    p,
                    BackendColor {
                        alpha: color.alpha * f64::from(cov.min(1.0)),
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (_, w, h) = layout(text, style.size() as f32);
        Ok((w.ceil() as u32, h.ceil() as u32))
    }
}
