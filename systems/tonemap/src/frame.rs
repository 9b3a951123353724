//! What an operator receives each frame: the pixels, their statistics
//! ([`FrameStats`], from `eyelight-image`) and the observer's adaptation
//! state ([`AdaptationLuminance`], from `eyelight-eye`).

pub use eyelight_eye::AdaptationLuminance;
pub use eyelight_image::FrameStats;

/// A frame of scene-referred linear working-space RGB (Rec.709 primaries,
/// D65), in cd/m² once calibrated. Row-major, top row first.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    pub width: usize,
    pub height: usize,
    pub pixels: &'a [[f32; 3]],
}

impl<'a> Frame<'a> {
    /// A frame over `pixels`; `None` when the length is not `width·height`.
    pub fn new(width: usize, height: usize, pixels: &'a [[f32; 3]]) -> Option<Frame<'a>> {
        (width.checked_mul(height) == Some(pixels.len())).then_some(Frame {
            width,
            height,
            pixels,
        })
    }
}

/// The adaptation state of a still frame: its own log-averages of photopic
/// and scotopic luminance (the scotopic one, when the statistics hold it;
/// else the photopic one times the D65 ratio `V/Y`,
/// [`eyelight_eye::d65_scotopic_ratio`]), as Reinhard et al. 2002 define the
/// key of a photograph. A still image's unit is not known to be cd/m², so
/// the absolute threshold of visibility that the walkthrough's adapting
/// luminance ([`eyelight_image::LuminanceStats::adapting`]) uses does not
/// apply here. The temporal models of the adaptation crate supply the state
/// per tick instead (from the adapting luminance), so that every operator
/// follows the eye's state.
pub fn static_adaptation(stats: &FrameStats) -> AdaptationLuminance {
    AdaptationLuminance::from_log_averages(stats.log_average, stats.scotopic_log_average)
}

/// Everything an operator reads besides the pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameContext {
    pub stats: FrameStats,
    pub adaptation: AdaptationLuminance,
    pub color: crate::ColorOptions,
}
