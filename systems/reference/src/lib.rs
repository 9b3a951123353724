//! A CPU path tracer over eyelight's scene model: the ground truth the LPV
//! renderer is measured against.
//!
//! It reads the very triangles, diffuse materials (albedo factor and
//! texture, emission in cd/m²) and punctual lights (cd, lx) the GPU
//! renderer reads, and returns radiance in cd/m², linear Rec.709 — the
//! units of the renderer's HDR frames — so a frame of one can be
//! subtracted from a frame of the other.
//!
//! - [`bvh`]: a binned-SAH bounding-volume hierarchy;
//! - [`trace`]: the path estimator (next-event estimation of punctual
//!   lights, cosine-weighted bounces, one bounce or Russian roulette) and
//!   its split into direct and indirect terms;
//! - [`render`]: progressive per-pixel accumulation with the variance of
//!   each pixel's mean, bit-identical for any thread count;
//! - [`accum`]: the exact fixed-point sums, which add in any order;
//! - [`eye`]: illuminant estimates for white balance: the irradiance at
//!   the eye (eye-centred) and the mean of a view with neutral materials;
//! - [`light`]: the photometric illuminance of a punctual light.
//!
//! Sines, cosines and tangents come from `libm` (square roots are exact
//! IEEE operations), so a render's bits do not depend on the platform's
//! maths library.

pub mod accum;
pub mod bvh;
pub mod eye;
pub mod geometry;
pub mod light;
pub mod render;
pub mod rng;
pub mod trace;

pub use accum::{Accumulation, AccumulationError};
pub use eye::{eye_irradiance, neutral_view_estimate, EyeIrradiance, NeutralView};
pub use render::{Noise, Options, Reference, ReferenceError, MAX_PIXELS};
pub use trace::{Bounces, Emitters};
