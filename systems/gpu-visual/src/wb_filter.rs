//! The spatial filters of the filtered illuminant estimators on the GPU
//! (general grey world, grey edge, second-order grey edge; van de Weijer,
//! Gevers & Gijsenij 2007, "Edge-based color constancy", IEEE TIP 16(9),
//! eq. 8 with `σ > 0` or `n > 0`): the mirror of the filter stage of
//! `eyelight_whitebalance::estimate`, step by step (`wb_filter.wgsl`):
//! exclusions and clamping, the dilation of the hard exclusions by the
//! filter's reach `⌈4σ⌉ + n` (and, for derivatives, the outer `⌈4σ⌉ + 1`
//! rows and columns), the separable Gaussian FIR of `eyelight-image` (the
//! CPU's sampled kernel and its border renormalisation, uploaded from the
//! CPU so both use the same weights), and the central-difference gradient
//! or Hessian norm. The result is a frame of filtered values with NaN at
//! the excluded pixels, which the power mean of
//! [`WhiteBalancePass`](super::WhiteBalancePass) reduces as it reduces
//! raw pixels (usable = finite).
//!
//! Downsampling (`EstimateOptions::downsample = k > 1`): a `downsample`
//! stage replaces `clean` and writes the `⌈W/k⌉ × ⌈H/k⌉` frame of box
//! means and its mask into the same buffers (it is never larger than the
//! frame), by the CPU's rules: a block with a hard-excluded pixel is hard
//! (0), otherwise `Σ max(v, 0)·(1/n)` over its pixels in row-major order in
//! f32, with the CPU's `1/n` weights
//! (`eyelight_whitebalance::block_weights`, uploaded); a negative channel
//! marks the block alone. The later stages then run on the small frame
//! (σ in its pixels). Nothing is allocated per frame.
//!
//! Device memory: two frames of `3·capacity` f32 and two masks of
//! `capacity` u32 (66 MB at 1920×1080), made once by
//! [`WbFilter::new`]; the kernel and renormalisation table (at most
//! 67 KB) are rewritten when σ changes.

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use eyelight_image::filter::gaussian::{fir_radius, gaussian_kernel};

use super::Slot;

/// The shader source, validated by the crate's naga test.
pub const SHADER: &str = include_str!("wb_filter.wgsl");

/// Largest FIR radius: `⌈4·32⌉` (σ ≤ 32 px, `eyelight_whitebalance`'s
/// `MAX_SIGMA`).
const MAX_RADIUS: usize = 128;
/// Floats of the taps buffer: the kernel and the `(r + 1)²` table.
const TAPS: usize = (2 * MAX_RADIUS + 1) + (MAX_RADIUS + 1) * (MAX_RADIUS + 1);

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FilterParams {
    width: u32,
    height: u32,
    radius: u32,
    order: u32,
    reach: u32,
    border: u32,
    clip: f32,
    /// Downsampling factor and the input frame's size (k = 1: the same).
    factor: u32,
    src_width: u32,
    src_height: u32,
    _pad: [u32; 2],
    /// `1/n` of the blocks: inside, bottom, right, corner.
    weights: [f32; 4],
}

/// Buffers and pipelines of the filter stage.
pub(crate) struct WbFilter {
    params: wgpu::Buffer,
    /// The filtered frame (NaN where excluded): the power mean's input.
    out: wgpu::Buffer,
    taps: wgpu::Buffer,
    group_layout: wgpu::BindGroupLayout,
    img_a: wgpu::Buffer,
    mask: wgpu::Buffer,
    mask_tmp: wgpu::Buffer,
    clean: wgpu::ComputePipeline,
    downsample: wgpu::ComputePipeline,
    dilate_rows: wgpu::ComputePipeline,
    dilate_cols: wgpu::ComputePipeline,
    blur_rows: wgpu::ComputePipeline,
    blur_cols: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    /// The σ (as f32 bits) whose kernel is on the device.
    sigma_bits: Option<u32>,
    /// Host scratch of the kernel and table (sized once).
    kernel: Vec<f32>,
    table: Vec<f32>,
}

impl WbFilter {
    /// Buffers for frames of up to `capacity` pixels (checked by the caller).
    pub(crate) fn new(ctx: &GpuContext, capacity: u32) -> Result<WbFilter, GpuError> {
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let frame = capacity as u64 * 12;
            let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("wb_filter.wgsl"),
                source: wgpu::ShaderSource::Wgsl(SHADER.into()),
            });
            let group_layout = super::layout(
                d,
                "wb filter",
                &[
                    Slot::Read,
                    Slot::Uniform,
                    Slot::Write,
                    Slot::Write,
                    Slot::Write,
                    Slot::Write,
                    Slot::Read,
                ],
            );
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("wb filter"),
                bind_group_layouts: &[Some(&group_layout)],
                immediate_size: 0,
            });
            let pipeline = |entry: &str| super::compute_pipeline(d, &pl, &module, entry);
            WbFilter {
                params: buf(
                    "wb filter params",
                    std::mem::size_of::<FilterParams>() as u64,
                    U::UNIFORM | U::COPY_DST,
                ),
                out: buf("wb filtered", frame, U::STORAGE),
                taps: buf("wb filter taps", TAPS as u64 * 4, U::STORAGE | U::COPY_DST),
                img_a: buf("wb filter a", frame, U::STORAGE),
                mask: buf("wb filter mask", capacity as u64 * 4, U::STORAGE),
                mask_tmp: buf("wb filter mask tmp", capacity as u64 * 4, U::STORAGE),
                clean: pipeline("clean"),
                downsample: pipeline("downsample"),
                dilate_rows: pipeline("dilate_rows"),
                dilate_cols: pipeline("dilate_cols"),
                blur_rows: pipeline("blur_rows"),
                blur_cols: pipeline("blur_cols"),
                finish: pipeline("finish"),
                group_layout,
                sigma_bits: None,
                kernel: Vec::with_capacity(2 * MAX_RADIUS + 1),
                table: Vec::with_capacity(TAPS),
            }
        })
    }

    /// The filtered frame the power mean reads.
    pub(crate) fn output(&self) -> &wgpu::Buffer {
        &self.out
    }

    /// A bind group of the filter over `input` (made once per input).
    pub(crate) fn bind(&self, ctx: &GpuContext, input: &wgpu::Buffer) -> wgpu::BindGroup {
        super::bind_buffers(
            &ctx.device,
            &self.group_layout,
            "wb filter",
            &[
                input,
                &self.params,
                &self.img_a,
                &self.out,
                &self.mask,
                &self.mask_tmp,
                &self.taps,
            ],
        )
    }

    /// Writes the kernel of σ and its renormalisation table when σ changed:
    /// `gaussian_kernel` and, per `(t0, t1)`, `1 / Σ k[t0..=t1]` summed in
    /// ascending order (the CPU's `fir_norm`).
    fn upload_kernel(&mut self, ctx: &GpuContext, sigma: f32) {
        if self.sigma_bits == Some(sigma.to_bits()) {
            return;
        }
        gaussian_kernel(sigma, &mut self.kernel);
        let r = self.kernel.len() / 2;
        self.table.clear();
        self.table.extend_from_slice(&self.kernel);
        for t0 in 0..=r {
            for t1 in r..=2 * r {
                let s: f32 = self.kernel[t0..=t1].iter().sum();
                self.table.push(1.0 / s);
            }
        }
        ctx.queue
            .write_buffer(&self.taps, 0, bytemuck::cast_slice(&self.table));
        self.sigma_bits = Some(sigma.to_bits());
    }

    /// Records the filter stage of a `width × height` frame for derivative
    /// order `n` (0, 1, 2), Gaussian σ pixels and saturation level `clip`
    /// into `enc`, from the input `group` was made for ([`WbFilter::bind`])
    /// into [`WbFilter::output`], on the frame of `k × k` box means
    /// (`⌈width/k⌉ × ⌈height/k⌉` values; `k` checked by the caller).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn encode(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
        (width, height): (u32, u32),
        (n, sigma): (u8, f64),
        clip: f32,
        k: u32,
    ) -> Result<(), GpuError> {
        let (src_width, src_height) = (width, height);
        let (width, height) = (width.div_ceil(k), height.div_ceil(k));
        let w = eyelight_whitebalance::block_weights(
            src_width as usize,
            src_height as usize,
            k as usize,
        );
        let radius = fir_radius(sigma as f32);
        if radius > MAX_RADIUS {
            return Err(GpuError::Unsupported(format!(
                "white balance: σ = {sigma} px is beyond the filter's {MAX_RADIUS}-pixel radius"
            )));
        }
        let blur = sigma > 0.0 && radius > 0;
        if blur {
            self.upload_kernel(ctx, sigma as f32);
        }
        let p = FilterParams {
            width,
            height,
            radius: if blur { radius as u32 } else { 0 },
            order: n as u32,
            reach: radius as u32 + n as u32,
            border: if n > 0 { radius as u32 + 1 } else { 0 },
            clip,
            factor: k,
            src_width,
            src_height,
            _pad: [0; 2],
            weights: [w[0][0], w[0][1], w[1][0], w[1][1]],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let (gx, gy) = (width.div_ceil(16), height.div_ceil(16));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("white-balance filter"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, group, &[]);
        let stages = [
            (&self.clean, k == 1),
            (&self.downsample, k > 1),
            (&self.dilate_rows, true),
            (&self.dilate_cols, true),
            (&self.blur_rows, blur),
            (&self.blur_cols, blur),
            (&self.finish, true),
        ];
        for (stage, on) in stages {
            if on {
                pass.set_pipeline(stage);
                pass.dispatch_workgroups(gx, gy, 1);
            }
        }
        Ok(())
    }
}
