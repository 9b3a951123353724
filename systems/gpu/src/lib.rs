//! The GI renderer of eyelight on the GPU through wgpu: deferred direct lighting and cascaded
//! light propagation volumes into an HDR frame in cd/m². The device, buffers, pipeline helpers
//! and luminance statistics come from `eyelight-gpu-core`; the visual system on the GPU is
//! `eyelight-gpu-visual`, which does not depend on this crate.
//!
//! Every pass has a CPU specification in another crate and is tested against
//! it with a stated tolerance; shaders sit next to the Rust that loads them
//! and are validated by naga in an ordinary CPU test.
//!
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
//! - [`timing`]: per-stage GPU times of a frame from timestamp queries.

pub mod direct;
pub mod frame;
pub mod gi;
pub mod illuminant;
pub mod inject;
pub(crate) mod light_views;
pub mod lpv;
pub mod rsm;
pub mod timing;

pub use direct::{DirectRenderer, FrameReport, SceneBinding, SceneBuffers, ShadowSettings};
/// The device and buffers of the core crate, by the path the passes name them.
pub(crate) use eyelight_gpu_core::context;
pub use eyelight_gpu_core::{GpuContext, GpuError};
pub use frame::{Camera, Light, Material, ObjectTransform, SceneData, TextureData, Vertex};
pub use gi::{GiPasses, GiSettings};
pub use illuminant::IlluminantPass;
pub use inject::{Batch, InjectCounts, LpvInjectPass};
pub use lpv::{LpvLookupPass, LpvPropagationPass};
pub use rsm::{RsmPass, RsmReport, RsmSettings};
pub use timing::{PassTimer, PassTimes, Stage};
/// The wgpu this crate is built on (for callers that encode its passes).
pub use wgpu;

/// Every WGSL source of the crate, by file name, as the device receives it (a pass that reads
/// the camera's G-buffer with `direct/position.wgsl` appended), for validation.
pub const SHADERS: &[(&str, &str)] = &[
    ("direct/gbuffer.wgsl", direct::GBUFFER_SHADER),
    ("direct/position.wgsl", direct::POSITION_SHADER),
    ("direct/shade.wgsl", direct::SHADE_SHADER),
    ("direct/shadow.wgsl", direct::SHADOW_SHADER),
    ("illuminant/cube.wgsl", illuminant::CUBE_SHADER),
    ("illuminant/surface.wgsl", illuminant::SURFACE_SHADER),
    ("inject/inject.wgsl", inject::INJECT_SHADER),
    ("inject/samples.wgsl", inject::samples::SAMPLES_SHADER),
    ("lpv/lookup.wgsl", lpv::LOOKUP_SHADER),
    ("lpv/prepare.wgsl", lpv::PREPARE_SHADER),
    ("lpv/propagate.wgsl", lpv::PROPAGATE_SHADER),
    ("rsm/camera.wgsl", rsm::CAMERA_SHADER),
    ("rsm/pack.wgsl", rsm::PACK_SHADER),
];
