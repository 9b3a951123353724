//! The GPU core of eyelight through wgpu, shared by the GI renderer
//! (`eyelight-gpu`) and the GPU visual system (`eyelight-gpu-visual`), each
//! of which a host can take without the other.
//!
//! - [`context`]: the device, chosen from `WGPU_BACKEND` /
//!   `WGPU_ADAPTER_NAME`; no adapter is an error naming the package to
//!   install, never a skip; buffers and read-back.
//! - [`pipeline`]: bind-group-layout entries, shader modules, one-group
//!   layouts, whole-buffer bind groups and compute pipelines, so that each
//!   pass states only what differs.
//! - [`stats`]: deterministic luminance statistics (counts, min/max,
//!   log-average, histogram percentiles), the mirror of
//!   `eyelight_hdr::stats`.

pub mod context;
pub mod pipeline;
pub mod stats;

pub use context::{GpuContext, GpuError};
pub use stats::{GpuLuminanceStats, LuminanceStatsPass};
/// The wgpu this crate is built on (for callers that encode its passes).
pub use wgpu;

/// Every WGSL source of the crate, by file name, for validation.
pub const SHADERS: &[(&str, &str)] = &[
    ("stats/luminance.wgsl", stats::SHADER),
    ("blit.wgsl", BLIT_WGSL),
];

/// A render pipeline's shader that draws a frame texture over a whole surface with one
/// triangle covering clip space (`vs`, `fs`; binding 0 the texture, 1 its sampler): how a
/// host shows frames in a window (`eyelight view`).
pub const BLIT_WGSL: &str = include_str!("blit.wgsl");
