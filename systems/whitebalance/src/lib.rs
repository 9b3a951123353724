//! White balance for eyelight: estimate the colour of the light in an image
//! ([`estimate`]) and adapt the image from that white to a target white with
//! one 3×3 matrix ([`correction`]).
//!
//! # Colour-space contract
//!
//! Input and output pixels are linear working-space RGB (Rec.709 primaries,
//! D65 white, `[f32; 3]` row-major, as [`eyelight_image::HdrImage`] holds
//! them). An estimate is reported as linear RGB, CIE XYZ and xy, normalised
//! to luminance `Y = 1`. The correction is
//! `M = RGB←XYZ · M_cat(estimate → target) · XYZ←RGB`, built in f64 and
//! applied in f32 ([`eyelight_color::Mat3::to_f32`]), so a GPU pass gets the
//! same coefficients.
//!
//! # Per-frame use
//!
//! Estimators and matrix construction are pure functions of their inputs:
//! no global state, no per-call setup beyond the [`Scratch`] buffers a caller
//! keeps between frames. A temporal white balance smooths
//! [`Estimate::xy`] over time and calls [`correction::correction`] each tick (it
//! must never interpolate matrices). Every reduction cuts the pixels into
//! fixed chunks of [`eyelight_image::CHUNK`] pixels, reduces each chunk
//! in pixel order and combines the chunks in chunk order, so an estimate has
//! the same bits for any rayon thread count.
//!
//! # Scene-linear HDR versus display-referred images
//!
//! The estimators assume the image formation model of the Minkowski
//! framework: each pixel is reflectance × illuminant, so the illuminant acts
//! as (approximately) a diagonal scaling of linear RGB. That holds for
//! **scene-linear HDR** frames (a render in cd/m², a merged photograph):
//! estimate there, before tone mapping, and the correction is a von Kries
//! adaptation of scene light. Light sources in view break the model (they are
//! the illuminant, not a surface lit by it): pass them as the exclusion mask
//! (a renderer knows its emitters), or clip very bright values with
//! [`EstimateOptions::clip`].
//!
//! A **display-referred** image (after tone mapping, or an sRGB PNG/JPEG,
//! decoded to linear by `eyelight-hdr`) has been through a compressive
//! curve: with a per-luminance curve (`C_d = L_d·C_w/L_w`) chromaticities
//! survive and the estimators still work on the linear values; with a
//! per-channel curve, or where channels clipped at 1, highlights are
//! desaturated towards white and the bright end no longer carries the
//! illuminant's colour. There, set `clip` just below 1 (the CLI does:
//! `1 − 0.5/255` for display images) so clipped pixels are excluded, and
//! expect white patch to be the estimator most affected. The correction of a
//! display image can push values above 1; an 8-bit output clips them.

pub mod correction;
pub mod estimate;
pub mod filter;
mod reduce;
pub mod temporal;

pub use correction::{apply, apply_into, correction, Correction, Degree, Target};
pub use estimate::{
    block_weights, check_downsample, estimate, Estimate, EstimateOptions, Estimator, ImageView,
    Scratch, DOWNSAMPLE_FACTORS, ESTIMATORS,
};
pub use temporal::{TemporalParams, WhiteBalanceState};

/// Why a white balance fell back to the identity correction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// No pixel passed the exclusions (all NaN, infinite, negative,
    /// saturated or masked, or the image is smaller than the filter needs).
    NoUsablePixels,
    /// Every usable value is 0 (an all-black frame): no colour to estimate.
    NoSignal,
    /// A channel of the estimate is 0 (below 1e-6 of the largest): the
    /// image holds no light of that colour, so the correction would be
    /// unbounded.
    Degenerate,
    /// The white has a non-positive cone response in the chosen CAT, so no
    /// von Kries gain exists.
    Unadaptable,
}

impl std::fmt::Display for Fallback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Fallback::NoUsablePixels => {
                "no usable pixels (all NaN, infinite, negative, saturated or masked)"
            }
            Fallback::NoSignal => "no signal (every usable pixel is black)",
            Fallback::Degenerate => "degenerate white (a channel of the estimate is 0)",
            Fallback::Unadaptable => "the white has a non-positive cone response in this transform",
        })
    }
}

/// What a caller did wrong: every variant names the bad parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WbError {
    #[error("{0} = {1} is outside {2}")]
    Parameter(&'static str, f64, &'static str),
    #[error("image is {width}×{height} but holds {pixels} pixels")]
    Size {
        width: usize,
        height: usize,
        pixels: usize,
    },
    #[error("exclusion mask holds {mask} values for {pixels} pixels")]
    Mask { mask: usize, pixels: usize },
    #[error("unknown estimator '{0}' (use one of {names})", names = ESTIMATORS.join(", "))]
    UnknownEstimator(String),
    #[error(transparent)]
    Color(#[from] eyelight_color::ColorError),
}
