//! Image files for eyelight: reading and writing OpenEXR, Radiance HDR, PNG
//! and JPEG into and out of the codec-free buffer of `eyelight-image`
//! ([`HdrImage`]). The buffer and the luminance statistics
//! ([`luminance_stats`]) are re-exported here so that code reading files
//! needs one crate.
//!
//! Every image read is converted to the working space: linear Rec.709
//! primaries, D65 white. EXR `chromaticities` and Radiance `PRIMARIES` are
//! honoured; EXR `whiteLuminance` makes values absolute (cd/m²). A damaged
//! or hostile file gives one [`HdrError`] line naming the file and the
//! problem, and never an allocation beyond the pixel budget.

mod error;
mod exr_guard;
mod exr_io;
mod io;
mod ldr;
mod radiance;

/// The buffer types, under the path the readers use.
mod image {
    pub use eyelight_image::{Calibration, HdrImage, SourceInfo};
}

pub use error::{HdrError, Problem, BYTES_PER_BUDGET_PIXEL, DEFAULT_MAX_PIXELS};
pub use exr_io::{ExrPrecision, MAX_EXPANSION};
pub use eyelight_image::stats;
pub use eyelight_image::{luminance_stats, LuminanceStats, StatsOptions};
pub use eyelight_image::{Calibration, HdrImage, SourceInfo};
pub use io::{
    check_output, decode_image, read_image, sniff, write_atomic, write_image, Format, WriteOptions,
};
pub use ldr::PngDepth;

use eyelight_color::Cat;

/// How a file whose white differs from D65 (an XYZ file's E, ACES's D60)
/// reaches the working space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WhiteHandling {
    /// Same XYZ in both spaces: the file's white keeps its colour (an XYZ
    /// file's white E shows slightly pink on a D65 display). This is what
    /// the numbers in the file mean, and what OpenEXR's own conversions do.
    #[default]
    Colorimetric,
    /// Map the file's white onto D65 by a complete von Kries adaptation.
    Adapt(Cat),
}

/// Options for reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadOptions {
    /// The most pixels an image may declare, default [`DEFAULT_MAX_PIXELS`].
    pub max_pixels: u64,
    /// Conversion of a non-D65 white, default colorimetric.
    pub white: WhiteHandling,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            max_pixels: DEFAULT_MAX_PIXELS,
            white: WhiteHandling::Colorimetric,
        }
    }
}
