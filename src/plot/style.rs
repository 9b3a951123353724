//! The one look of every plot: the font, its sizes, the colours, the
//! margins. A plot module that draws anything takes its style from here.

use plotters::style::{FontStyle, RGBColor};

use super::Rgb;

/// The family name the committed font is registered under; SVG text names
/// it too, so that a browser without the font falls back to its own sans.
pub const FONT: &str = "sans-serif";

/// DejaVu Sans 2.37 (`assets/fonts/`, the Bitstream Vera licence): the
/// font is part of the program, never looked up on the system.
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Text sizes, pixels (the font's size as plotters takes it: the line
/// height; the em is about `size / 1.24`).
pub const TITLE_PX: u32 = 22;
pub const AXIS_LABEL_PX: u32 = 17;
pub const TICK_PX: u32 = 15;
pub const LEGEND_PX: u32 = 15;
pub const NOTE_PX: u32 = 14;

/// Ink, background, grid and the frame of a legend.
pub const INK: Rgb = [34, 34, 34];
pub const PAPER: Rgb = [255, 255, 255];
pub const GRID: Rgb = [214, 214, 214];
pub const GRID_FINE: Rgb = [238, 238, 238];
pub const MUTED: Rgb = [120, 120, 120];

/// Line width of a series, pixels; dashes on and off.
pub const LINE_PX: u32 = 2;
pub const DASH_ON_PX: u32 = 8;
pub const DASH_OFF_PX: u32 = 5;

/// Outer margin and the gap between the plot and its legend, pixels.
pub const MARGIN_PX: u32 = 14;
pub const LEGEND_GAP_PX: u32 = 18;
/// The legend's swatch (a line or a mark) before each label.
pub const SWATCH_PX: u32 = 34;

/// Okabe & Ito's colour-blind-safe palette (Okabe & Ito 2008, "Color
/// Universal Design"), black last.
pub const PALETTE: [Rgb; 8] = [
    [230, 159, 0],
    [86, 180, 233],
    [0, 158, 115],
    [213, 94, 0],
    [0, 114, 178],
    [204, 121, 167],
    [240, 228, 66],
    [0, 0, 0],
];

/// The colours of quantities that recur across plots.
pub const STIMULUS: Rgb = [140, 140, 140];
pub const CONE: Rgb = PALETTE[0];
pub const ROD: Rgb = PALETTE[4];
pub const THRESHOLD: Rgb = PALETTE[3];
pub const EVENT: Rgb = PALETTE[2];
pub const CUT: Rgb = PALETTE[5];
pub const BAND: Rgb = [236, 240, 226];

pub fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Register the font with plotters (once per process; later calls do
/// nothing).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font (a test draws with it).
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}
