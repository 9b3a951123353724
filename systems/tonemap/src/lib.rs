//! Static tone mapping for eyelight: operators that turn a frame of scene
//! luminances (cd/m², linear Rec.709, D65) into display-referred linear RGB
//! in [0, 1] (the filters the local ones need are `eyelight-image`'s).
//!
//! Every operator implements [`ToneMapper`] and reads its adaptation state
//! from a [`FrameContext`], so a walkthrough can drive it from the temporal
//! adaptation models instead of the frame's own statistics. [`Pipeline`]
//! adds what every operator shares — input scale, exposure, automatic
//! calibration, statistics, colour and gamut — and owns the scratch
//! buffers, so per-frame use allocates nothing after the first frame.
//!
//! Contract: luminance is working-space `Y`; the log-average is
//! `exp(mean(ln(δ + L)))` over finite pixels, δ = 1e-6; luminance operators
//! restore colour by `C_d = L_d·(C_w/L_w)^s` ([`color`]); black stays black.

pub mod color;
pub mod curves;
pub mod durand;
pub mod frame;
pub mod global;
pub mod ledda;
pub mod lut;
pub mod mesopic;
pub mod naka_rushton;
pub mod options;
pub mod params;
pub mod pattanaik;
pub mod photographic;
pub mod pipeline;
mod receptor;
pub mod registry;
pub mod reinhard;
pub mod reinhard_local;
#[cfg(test)]
mod test_support;

/// The Gaussian and bilateral filters of the local operators (they live in
/// `eyelight-image`, shared with white balance).
pub use eyelight_image::filter;

pub use color::{ColorOptions, Gamut};
pub use curves::{
    Aces, AcesParams, Agx, AgxParams, Hable, HableParams, PbrNeutral, PbrNeutralParams,
};
pub use frame::{static_adaptation, AdaptationLuminance, Frame, FrameContext, FrameStats};
pub use ledda::{Ledda, LeddaParams};
pub use mesopic::{Mesopic, MesopicParams};
pub use naka_rushton::{NakaRushton, NakaRushtonParams};
pub use options::{OperatorOptions, OptionError, OPTIONS};
pub use params::InvalidParameter;
pub use pattanaik::{Pattanaik, PattanaikParams};
pub use photographic::{Photographic, PhotographicParams};
pub use pipeline::{premultiply, straight_colour, Calibrate, Pipeline, PipelineOptions};
pub use registry::{build, BuildError, OperatorParams, UnknownOperator, OPERATORS};
pub use reinhard::{Reinhard, ReinhardParams};

/// A tone-mapping operator.
///
/// `map` is called once per frame with the same `self`: an operator keeps
/// its scratch buffers between calls, so steady-state use allocates
/// nothing. Output is display-referred linear RGB (no transfer function),
/// one pixel per input pixel, every value finite and in [0, 1] unless the
/// colour options say [`Gamut::None`].
pub trait ToneMapper: Send {
    /// The operator's name on the command line.
    fn name(&self) -> &'static str;

    /// Whether the operator reads [`FrameStats::scotopic_log_average`]
    /// (the pipeline computes it only then).
    fn needs_scotopic(&self) -> bool {
        false
    }

    /// Map `frame` into `out` (same length).
    fn map(&mut self, frame: &Frame, ctx: &FrameContext, out: &mut [[f32; 3]]);
}
