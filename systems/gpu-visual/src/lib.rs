//! The visual system on the GPU: white-balance estimates, the white-balance
//! matrix, tone mapping and display encoding as wgpu compute passes, driven
//! by the same adaptation and white-balance state as the CPU crates
//! (`eyelight-tonemap`, `eyelight-whitebalance`, `eyelight-adapt`), which
//! stay the specification. The device, buffers, pipeline helpers and
//! luminance statistics come from `eyelight-gpu-core`; the crate does not
//! depend on the GI renderer (`eyelight-gpu`), so a host with its own
//! renderer takes the visual system alone.
//!
//! - [`whitebalance`]: every illuminant estimator of
//!   `eyelight-whitebalance` as deterministic reductions
//!   ([`WhiteBalancePass`]); [`wb_filter`]: the Gaussian and derivative
//!   filters of the filtered ones.
//! - [`tonemap`]: the global operators and the colour options
//!   ([`ToneMapPass`]).
//! - [`balance`]: white balance of a still image ([`StillBalance`]).
//! - [`local`]: the local operators (`reinhard-local`, `durand`, `ledda`)
//!   with the device Gaussian and bilateral filters ([`LocalPass`]).
//! - [`host`]: the per-frame API a host engine calls ([`VisualSystem`]),
//!   and [`map_image`] for a still image.
//! - `ecs` (cargo feature `ecs`): bevy_ecs resources and systems a host
//!   adds to its own schedule.

pub mod balance;
#[cfg(feature = "ecs")]
pub mod ecs;
pub mod host;
pub mod local;
pub mod tonemap;
pub mod wb_filter;
pub mod whitebalance;

/// The device and statistics of the core crate, by the path the passes name them.
pub(crate) use eyelight_gpu_core::{context, stats};
pub use eyelight_gpu_core::{GpuContext, GpuError, GpuLuminanceStats, LuminanceStatsPass};
/// The wgpu this crate is built on (for callers that encode its passes).
pub use wgpu;

pub use balance::StillBalance;
/// The adaptation models a host picks from (`eyelight-adapt`).
pub use eyelight_adapt::ModelKind;
/// The white-balance estimators and targets a host picks from.
pub use eyelight_whitebalance::{Estimator, Target};
pub use host::{
    map_image, Metered, Metering, VisualSettings, VisualState, VisualSystem, WhiteBalanceSettings,
};
pub use local::{LocalPass, LOCAL_OPERATORS};
pub use tonemap::{DisplayEncoding, GpuOperator, ToneMapPass, GPU_OPERATORS};
pub use whitebalance::WhiteBalancePass;

/// What a binding of a compute pass holds.
#[derive(Clone, Copy)]
pub(crate) enum Slot {
    Read,
    Write,
    Uniform,
}

/// A bind-group layout of buffers at bindings `0..slots.len()`, seen by
/// the compute stage.
pub(crate) fn layout(d: &wgpu::Device, label: &str, slots: &[Slot]) -> wgpu::BindGroupLayout {
    layout_for(d, label, slots, wgpu::ShaderStages::COMPUTE)
}

/// [`layout`] for the given stages (only the stages that read them: a GL
/// adapter may allow few or no storage buffers in a fragment shader).
pub(crate) fn layout_for(
    d: &wgpu::Device,
    label: &str,
    slots: &[Slot],
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = slots
        .iter()
        .enumerate()
        .map(|(i, s)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: match s {
                    Slot::Read => wgpu::BufferBindingType::Storage { read_only: true },
                    Slot::Write => wgpu::BufferBindingType::Storage { read_only: false },
                    Slot::Uniform => wgpu::BufferBindingType::Uniform,
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    })
}

/// A compute pipeline of `entry` in `module`, labelled with its entry
/// point ([`eyelight_gpu_core::pipeline::compute_pipeline`]).
pub(crate) fn compute_pipeline(
    d: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> wgpu::ComputePipeline {
    eyelight_gpu_core::pipeline::compute_pipeline(d, entry, layout, module, entry)
}

/// The compute pipeline of `entry` in the WGSL `source` (module label
/// `name`) over the one bind-group layout `layout`.
pub(crate) fn pipeline_from_source(
    d: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    name: &str,
    source: &str,
    entry: &str,
) -> wgpu::ComputePipeline {
    let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(entry),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let module = eyelight_gpu_core::pipeline::shader(d, name, source);
    compute_pipeline(d, &pl, &module, entry)
}

/// A bind group of whole buffers at bindings `0..buffers.len()`
/// ([`eyelight_gpu_core::pipeline::buffer_group`]).
pub(crate) fn bind_buffers(
    d: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    eyelight_gpu_core::pipeline::buffer_group(d, label, layout, buffers)
}

/// The little-endian u32 at word `i` of read-back bytes.
pub(crate) fn word(bytes: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([
        bytes[4 * i],
        bytes[4 * i + 1],
        bytes[4 * i + 2],
        bytes[4 * i + 3],
    ])
}

/// Every WGSL source of the crate, by file name, for validation.
pub const SHADERS: &[(&str, &str)] = &[
    ("dark.wgsl", host::DARK_SHADER),
    ("load.wgsl", host::LOAD_SHADER),
    ("local/bilateral.wgsl", local::bilateral::SHADER),
    ("local/durand.wgsl", local::durand::SHADER),
    ("local/gaussian.wgsl", local::gaussian::SHADER),
    ("local/ledda.wgsl", local::ledda::SHADER),
    ("local/reinhard_local.wgsl", local::reinhard_local::SHADER),
    ("mask.wgsl", host::MASK_SHADER),
    ("prepare.wgsl", tonemap::PREPARE_SHADER),
    ("present.wgsl", host::PRESENT_SHADER),
    ("tonemap.wgsl", tonemap::SHADER),
    ("wb_filter.wgsl", wb_filter::SHADER),
    ("whitebalance.wgsl", whitebalance::SHADER),
];
