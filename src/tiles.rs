//! Frames tiled into one picture (the run's contact sheet, side-by-side
//! comparisons): a grid of equal tiles, each scaled up by whole pixels
//! (nearest neighbour), with a caption line per tile in the plots' font.

use crate::plot::{self, Rgb};

/// The tiling of equal frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// A frame's size, pixels.
    pub width: u32,
    pub height: u32,
    /// Each frame pixel becomes `scale × scale` pixels (≥ 1).
    pub scale: u32,
    /// Tiles per row (≥ 1).
    pub columns: u32,
    /// Space around and between tiles, pixels.
    pub gap: u32,
    /// Height of the caption line, pixels (above each tile when
    /// `caption_above`, else below it).
    pub caption: u32,
    pub caption_above: bool,
    pub background: Rgb,
    pub ink: Rgb,
}

/// A tiled picture, RGB8, row-major.
pub struct Tiled {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl Tiled {
    pub fn png(&self) -> anyhow::Result<Vec<u8>> {
        plot::png_rgb8(self.width, self.height, &self.pixels)
    }
}

/// The frames (display pixels, `layout.width × layout.height` each, with
/// their captions) tiled by `layout`, row by row.
pub fn tile(layout: &Layout, frames: &[(String, &[[u8; 3]])]) -> anyhow::Result<Tiled> {
    let l = layout;
    let (s, cols) = (l.scale.max(1), l.columns.max(1));
    let (tw, th) = (l.width * s, l.height * s);
    let rows = (frames.len() as u32).div_ceil(cols).max(1);
    let cols = cols.min(frames.len().max(1) as u32);
    let width = cols * (tw + l.gap) + l.gap;
    let height = rows * (th + l.gap + l.caption) + l.gap;
    let mut pixels = Vec::with_capacity(width as usize * height as usize * 3);
    for _ in 0..width as usize * height as usize {
        pixels.extend_from_slice(&l.background);
    }
    let mut captions = Vec::new();
    for (i, (label, px)) in frames.iter().enumerate() {
        anyhow::ensure!(
            px.len() == (l.width * l.height) as usize,
            "tile {i}: {} pixels, not {}×{}",
            px.len(),
            l.width,
            l.height
        );
        let (col, row) = (i as u32 % cols, i as u32 / cols);
        let x0 = l.gap + col * (tw + l.gap);
        let top = l.gap + row * (th + l.gap + l.caption);
        let y0 = if l.caption_above {
            top + l.caption
        } else {
            top
        };
        for y in 0..th {
            for x in 0..tw {
                let c = px[((y / s) * l.width + x / s) as usize];
                let at = (((y0 + y) * width + x0 + x) * 3) as usize;
                pixels[at..at + 3].copy_from_slice(&c);
            }
        }
        let ty = if l.caption_above { top } else { y0 + th + 2 };
        captions.push((x0 as i32, ty as i32, label.as_str(), l.ink));
    }
    if l.caption > 0 {
        let size = (l.caption.saturating_sub(2)).clamp(8, plot::style::LEGEND_PX);
        plot::caption(&mut pixels, width, height, size, &captions)?;
    }
    Ok(Tiled {
        width,
        height,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_sit_in_their_grid_cells() {
        let red = [[255, 0, 0]; 6];
        let blue = [[0, 0, 255]; 6];
        let layout = Layout {
            width: 3,
            height: 2,
            scale: 2,
            columns: 2,
            gap: 1,
            caption: 0,
            caption_above: false,
            background: [9, 9, 9],
            ink: [255, 255, 255],
        };
        let t = tile(
            &layout,
            &[
                ("a".into(), &red[..]),
                ("b".into(), &blue[..]),
                ("c".into(), &red[..]),
            ],
        )
        .unwrap();
        // 2 columns of 6 px + 3 gaps; 2 rows of 4 px + 3 gaps.
        assert_eq!((t.width, t.height), (15, 11));
        let at = |x: u32, y: u32| {
            let i = ((y * t.width + x) * 3) as usize;
            [t.pixels[i], t.pixels[i + 1], t.pixels[i + 2]]
        };
        assert_eq!(at(0, 0), [9, 9, 9]);
        assert_eq!(at(1, 1), [255, 0, 0]);
        assert_eq!(at(6, 4), [255, 0, 0]);
        assert_eq!(at(8, 1), [0, 0, 255]);
        assert_eq!(at(1, 6), [255, 0, 0]);
        assert_eq!(at(8, 6), [9, 9, 9]);
    }
}
