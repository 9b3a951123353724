//! The local tone-mapping operators of `eyelight_tonemap` on the device:
//! `reinhard-local` (Reinhard et al. 2002, dodging and burning over
//! Gaussian centre-surround scales), `durand` (Durand & Dorsey 2002, the
//! bilateral base of log luminance compressed) and `ledda` (the Ledda-style
//! local rod and cone adaptation after Ledda, Santos & Chalmers 2004).
//!
//! Each mirrors its CPU operator step by step — the same scales, kernels,
//! grid geometry, border rules, hole rules and per-frame constants (those
//! computed on the CPU from the frame's statistics and the adaptation state,
//! exactly as the CPU operator computes them) — so that the CPU stays the
//! specification. The filters are the device versions of
//! `eyelight_image::filter` ([`gaussian`], [`bilateral`]).
//!
//! A pass writes, per pixel, the display luminance `L_d` and the cone share
//! of it (1 for the two luminance operators); the tone-mapping pass of
//! [`super::tonemap`] then restores colour from them (`restore_color`, or
//! `receptor_color` for `ledda`) with the colour options and the display
//! encoding, as for every other operator.
//!
//! Per frame: one uniform write of each operator's per-frame constants, a
//! clear of 32 bytes of min/max keys, and the dispatches; every buffer,
//! pipeline and bind group is made in [`LocalPass::new`]. Deterministic:
//! fixed-order sums only (separable convolutions, gathers), integer atomics
//! only for exact min/max.

pub mod bilateral;
pub mod durand;
pub mod gaussian;
pub mod ledda;
pub mod reinhard_local;

use crate::context::{GpuContext, GpuError};
use eyelight_tonemap::{FrameContext, OperatorParams};

/// The local operators the device runs, by their command-line names.
pub const LOCAL_OPERATORS: &[&str] = &["reinhard-local", "durand", "ledda"];

/// Whether `name` is one of [`LOCAL_OPERATORS`].
pub fn is_local(name: &str) -> bool {
    LOCAL_OPERATORS.contains(&name)
}

enum Operator {
    ReinhardLocal(reinhard_local::ReinhardLocalGpu),
    Durand(durand::DurandGpu),
    Ledda(ledda::LeddaGpu),
}

/// The device passes of one local operator for `width × height` frames.
pub struct LocalPass {
    op: Operator,
    keys: wgpu::Buffer,
    out: wgpu::Buffer,
}

impl std::fmt::Debug for LocalPass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LocalPass").finish_non_exhaustive()
    }
}

/// The luminance weights of `eyelight_color::luminance_f32`.
pub(crate) fn luminance_weights() -> [f32; 3] {
    eyelight_color::luminance::REC709_LUMINANCE.map(|w| w as f32)
}

/// `Unsupported` unless `bytes` fits one storage binding of the device.
pub(crate) fn fits(gpu: &GpuContext, what: &str, bytes: u64) -> Result<(), GpuError> {
    let limit = gpu.device.limits().max_storage_buffer_binding_size;
    if bytes > limit {
        return Err(GpuError::Unsupported(format!(
            "{what} needs {bytes} bytes in one storage buffer; this device allows {limit}"
        )));
    }
    Ok(())
}

/// A storage buffer of `floats` f32 (checked against the device limit).
pub(crate) fn storage(
    gpu: &GpuContext,
    label: &str,
    floats: usize,
) -> Result<wgpu::Buffer, GpuError> {
    let bytes = floats as u64 * 4;
    fits(gpu, label, bytes)?;
    Ok(bilateral::buffer(
        &gpu.device,
        label,
        bytes,
        wgpu::BufferUsages::STORAGE,
    ))
}

/// A uniform buffer of `bytes` that is written each frame.
pub(crate) fn uniform(gpu: &GpuContext, label: &str, bytes: u64) -> wgpu::Buffer {
    bilateral::buffer(
        &gpu.device,
        label,
        bytes,
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    )
}

/// The pipeline layout of one bind-group layout.
pub(crate) fn pipeline_layout(d: &wgpu::Device, l: &wgpu::BindGroupLayout) -> wgpu::PipelineLayout {
    d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(l)],
        immediate_size: 0,
    })
}

/// A shader module of WGSL source.
pub(crate) fn module(d: &wgpu::Device, label: &str, src: &str) -> wgpu::ShaderModule {
    d.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    })
}

/// The grid buffers of the bilateral filters of an operator (`cells`
/// grid cells, two f32 each; one 16-byte buffer each when there is no grid).
pub(crate) fn grid_buffers(
    gpu: &GpuContext,
    cells: usize,
) -> Result<(wgpu::Buffer, wgpu::Buffer), GpuError> {
    Ok((
        storage(gpu, "bilateral grid", 2 * cells)?,
        storage(gpu, "bilateral grid (blurred)", 2 * cells)?,
    ))
}

impl LocalPass {
    /// The passes of the local operator `name` ([`LOCAL_OPERATORS`]) with
    /// `params` for `width × height` frames read from `work` (3 f32 per
    /// pixel, the prepared frame in cd/m²). An error for another name, an
    /// invalid parameter, or a frame too large for the device's buffers.
    pub fn new(
        gpu: &GpuContext,
        name: &str,
        params: &OperatorParams,
        width: u32,
        height: u32,
        work: &wgpu::Buffer,
    ) -> Result<LocalPass, GpuError> {
        let (w, h) = (width as usize, height as usize);
        if w == 0 || h == 0 {
            return Err(GpuError::Unsupported(format!(
                "a local operator for a {width}×{height} frame"
            )));
        }
        let pixels = w * h;
        gpu.checked(|| -> Result<LocalPass, GpuError> {
            let keys = bilateral::buffer(
                &gpu.device,
                "local min/max keys",
                32,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            );
            let out = storage(gpu, "local display luminance", 2 * pixels)?;
            let op = match name {
                "reinhard-local" => Operator::ReinhardLocal(reinhard_local::ReinhardLocalGpu::new(
                    gpu,
                    &params.reinhard_local,
                    w,
                    h,
                    work,
                    &out,
                )?),
                "durand" => Operator::Durand(durand::DurandGpu::new(
                    gpu,
                    &params.durand,
                    w,
                    h,
                    work,
                    &keys,
                    &out,
                )?),
                "ledda" => Operator::Ledda(ledda::LeddaGpu::new(
                    gpu,
                    &params.ledda,
                    w,
                    h,
                    work,
                    &keys,
                    &out,
                )?),
                other => {
                    return Err(GpuError::Unsupported(format!(
                        "'{other}' is not a local operator ({})",
                        LOCAL_OPERATORS.join(", ")
                    )))
                }
            };
            Ok(LocalPass { op, keys, out })
        })?
    }

    /// The per-pixel result: `(L_d, cone share)`, 2 f32 per pixel.
    pub fn output(&self) -> &wgpu::Buffer {
        &self.out
    }

    /// Records the operator for the frame context `ctx` (statistics of
    /// the prepared frame, the adaptation state).
    pub fn encode(&mut self, gpu: &GpuContext, enc: &mut wgpu::CommandEncoder, ctx: &FrameContext) {
        enc.clear_buffer(&self.keys, 0, None);
        match &mut self.op {
            Operator::ReinhardLocal(o) => o.encode(gpu, enc, ctx),
            Operator::Durand(o) => o.encode(gpu, enc, ctx),
            Operator::Ledda(o) => o.encode(gpu, enc, ctx),
        }
    }
}
