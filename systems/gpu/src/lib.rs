//! GPU passes of eyelight through wgpu.
//!
//! Every pass has a CPU specification in another crate and is tested against
//! it with a stated tolerance; shaders sit next to the Rust that loads them
//! and are validated by naga in an ordinary CPU test.
//!
//! - [`context`]: the device, chosen from `WGPU_BACKEND` /
//!   `WGPU_ADAPTER_NAME`; no adapter is an error naming the package to
//!   install, never a skip.
//! - [`frame`]: the plain data a frame is rendered from (vertices,
//!   materials, lights in photometric units, camera).
//! - [`direct`]: G-buffer and deferred direct lighting into an HDR frame in
//!   cd/m².
//! - [`lpv`]: light propagation volumes (propagation of the injected
//!   cascades, the mirror of `eyelight_lpv::propagate`; the lookup and HDR
//!   composition, the mirror of `eyelight_lpv::lookup`).
//! - [`rsm`]: reflective shadow maps per light and camera surfels, as texel records.
//! - [`inject`]: deterministic (fixed-point) VPL and geometry-volume injection, the mirror of
//!   `eyelight_lpv::inject`.
//! - [`gi`]: the indirect-light passes of a frame in order, with skips when nothing changed.
//! - [`illuminant`]: illuminant evidence for white balance in the 3D context (emitter mask,
//!   render-based surface irradiance, eye-centred irradiance from the LPV and from a cube map
//!   at the eye), computed on the GPU only when asked for.
//! - [`stats`]: deterministic luminance statistics (counts, min/max,
//!   log-average, histogram percentiles), the mirror of
//!   `eyelight_hdr::stats`.
//! - [`visual`]: the visual system on the GPU (white-balance estimates,
//!   white-balance matrix, tone mapping, display encoding), the mirror of
//!   `eyelight-whitebalance` and `eyelight-tonemap`, and a host-facing
//!   per-frame API.

pub mod context;
pub mod direct;
pub mod frame;
pub mod gi;
pub mod illuminant;
pub mod inject;
pub(crate) mod light_views;
pub mod lpv;
pub mod rsm;
pub mod stats;
pub mod visual;

pub use context::{GpuContext, GpuError};
pub use direct::{DirectRenderer, FrameReport, SceneBinding, SceneBuffers, ShadowSettings};
pub use frame::{Camera, Light, Material, ObjectTransform, SceneData, TextureData, Vertex};
pub use gi::{GiPasses, GiSettings};
pub use illuminant::IlluminantPass;
pub use inject::{Batch, InjectCounts, LpvInjectPass};
pub use lpv::{LpvLookupPass, LpvPropagationPass};
pub use rsm::{RsmPass, RsmReport, RsmSettings};
pub use stats::{GpuLuminanceStats, LuminanceStatsPass};
pub use visual::{
    map_image, DisplayEncoding, VisualSettings, VisualState, VisualSystem, WhiteBalanceSettings,
};
/// The wgpu this crate is built on (for callers that encode its passes).
pub use wgpu;

/// Every WGSL source of the crate, by file name, for validation.
pub const SHADERS: &[(&str, &str)] = &[
    ("direct/gbuffer.wgsl", direct::GBUFFER_SHADER),
    ("direct/shade.wgsl", direct::SHADE_SHADER),
    ("direct/shadow.wgsl", direct::SHADOW_SHADER),
    ("illuminant/cube.wgsl", illuminant::CUBE_SHADER),
    ("illuminant/surface.wgsl", illuminant::SURFACE_SHADER),
    ("inject/inject.wgsl", inject::INJECT_SHADER),
    ("inject/samples.wgsl", inject::samples::SAMPLES_SHADER),
    ("lpv/lookup.wgsl", lpv::LOOKUP_SHADER),
    ("lpv/propagate.wgsl", lpv::PROPAGATE_SHADER),
    ("rsm/camera.wgsl", rsm::CAMERA_SHADER),
    ("rsm/pack.wgsl", rsm::PACK_SHADER),
    ("stats/luminance.wgsl", stats::SHADER),
    ("visual/load.wgsl", visual::host::LOAD_SHADER),
    (
        "visual/local/bilateral.wgsl",
        visual::local::bilateral::SHADER,
    ),
    ("visual/local/durand.wgsl", visual::local::durand::SHADER),
    (
        "visual/local/gaussian.wgsl",
        visual::local::gaussian::SHADER,
    ),
    ("visual/local/ledda.wgsl", visual::local::ledda::SHADER),
    (
        "visual/local/reinhard_local.wgsl",
        visual::local::reinhard_local::SHADER,
    ),
    ("visual/prepare.wgsl", visual::tonemap::PREPARE_SHADER),
    ("visual/present.wgsl", visual::host::PRESENT_SHADER),
    ("visual/tonemap.wgsl", visual::tonemap::SHADER),
    ("visual/wb_filter.wgsl", visual::wb_filter::SHADER),
    ("visual/whitebalance.wgsl", visual::whitebalance::SHADER),
];
