//! Deterministic luminance statistics of an HDR frame on the GPU.
//!
//! The GPU mirror of `eyelight_hdr::stats::luminance_stats` (the CPU
//! specification): the same pixel classes (NaN, ±Inf, negative and denormal
//! flushed to 0, out of gamut), the same chunks of [`CHUNK`] pixels, the
//! same log histogram of 128 bins per octave (bit pattern >> 16) and the same
//! percentile rule (rank `p/100·(n − 1)`, interpolated in its bin, clamped
//! to `[min, max]`). What differs, and the tolerance it implies:
//!
//! - Sums of logarithms are f32 in a fixed tree (per thread in pixel order,
//!   then a binary tree over 256 threads, then chunks in order) where the CPU
//!   sums in f64; the GPU's `log` has the Vulkan precision (3 ulp). The
//!   log-average agrees to about 1e-5 relative on 1080p frames.
//! - `Y = w·rgb` may be contracted to fused multiply-adds, so `Y` can differ
//!   by an ulp; a pixel within an ulp of a bin edge can change bins.
//! - Subnormal results may be flushed to zero by a device (lavapipe keeps
//!   them); such pixels are then counted as zero, not as denormal.
//!
//! The adapting field (`eyelight_image::LuminanceStats::adapting`, the
//! luminance the eye adapts to): the pass counts the pixels at or above the
//! default visibility threshold (`eyelight_image::stats::visibility_threshold`,
//! compared in f32 as on the CPU) and sums their `ln Y` in the same f32 tree;
//! [`GpuLuminanceStats::adapting`] is made from them by the CPU's own
//! `eyelight_image::stats::adapting_luminance`.
//!
//! Reruns on the same adapter and driver give the same bits: no float
//! atomics, only u32 histogram atomics and fixed-order reductions. Counts
//! are u32 on the device: frames are limited to [`MAX_PIXELS`].
//!
//! Per frame: one 64-byte uniform write, one upload of the pixels (or a
//! frame already on the device, see [`LuminanceStatsPass::input`]), two
//! dispatches, one clear and a 96-byte read-back. Nothing is allocated after
//! [`LuminanceStatsPass::new`].

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use eyelight_color::math::ln;

/// Pixels per workgroup chunk (the CPU specification's chunk).
pub const CHUNK: u32 = 1 << 16;
/// Number of histogram bins (exponents 1..=254 × 128 sub-bins).
pub const HIST_BINS: u32 = 254 * 128;
/// Largest frame: 2²⁴ pixels (counts and ranks stay exact in f32 on the
/// device), e.g. 4096 × 4096.
pub const MAX_PIXELS: u32 = 1 << 24;
/// The percentiles every frame reports.
pub const PERCENTILES: [f32; 7] = [1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0];

/// The visibility threshold of the adapting field, f32 (the CPU's default).
fn visibility() -> f32 {
    eyelight_image::StatsOptions::default().visibility_f32()
}

/// The shader source, validated by the crate's naga test.
pub const SHADER: &str = include_str!("luminance.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    pixels: u32,
    chunks: u32,
    n_percentiles: u32,
    visibility: f32,
    weights: [f32; 4],
    percentiles: [f32; 8],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable, Debug)]
struct Summary {
    nan: u32,
    inf: u32,
    negative: u32,
    denormal: u32,
    zero: u32,
    out_of_gamut: u32,
    positive: u32,
    chunks: u32,
    min: f32,
    max: f32,
    min_positive: f32,
    sum_ln: f32,
    percentiles: [f32; 8],
    visible: u32,
    sum_ln_visible: f32,
    _pad: [u32; 2],
}

const SUMMARY_BYTES: u64 = std::mem::size_of::<Summary>() as u64;
const PARTIAL_BYTES: u64 = 48;

/// What the GPU pass reports for one frame; the fields mean what the
/// same-named fields of the CPU's `LuminanceStats` mean.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuLuminanceStats {
    pub pixels: u64,
    pub finite: u64,
    pub nan: u64,
    pub inf: u64,
    pub negative: u64,
    pub denormal: u64,
    pub zero: u64,
    pub out_of_gamut: u64,
    pub min: f64,
    pub max: f64,
    pub min_positive: f64,
    /// `exp(mean(ln(δ + L)))` over finite pixels; `δ` when there are none.
    pub log_average: f64,
    pub delta: f64,
    /// Pixels at or above the visibility threshold.
    pub visible: u64,
    /// The adapting luminance: `exp(mean(ln L))` over the visible pixels,
    /// the log-average when none is.
    pub adapting: f64,
    /// The visibility threshold (cd/m², f32-rounded).
    pub visibility: f64,
    /// The values of [`PERCENTILES`], in that order.
    pub percentiles: [f64; 7],
}

impl GpuLuminanceStats {
    /// The CPU's `LuminanceStats` of the same frame: these numbers and the
    /// `histogram` from [`LuminanceStatsPass::read_histogram`] (what
    /// `eyelight_adapt::meter` reads).
    pub fn with_histogram(&self, histogram: Vec<u64>) -> eyelight_image::LuminanceStats {
        eyelight_image::LuminanceStats {
            pixels: self.pixels,
            finite: self.finite,
            nan: self.nan,
            inf: self.inf,
            negative: self.negative,
            denormal: self.denormal,
            zero: self.zero,
            out_of_gamut: self.out_of_gamut,
            min: self.min,
            max: self.max,
            min_positive: self.min_positive,
            log_average: self.log_average,
            delta: self.delta,
            visible: self.visible,
            adapting: self.adapting,
            visibility: self.visibility,
            histogram,
        }
    }
}

/// The luminance-statistics pass, with every buffer it needs for frames of
/// up to `capacity` pixels.
pub struct LuminanceStatsPass {
    capacity: u32,
    input: wgpu::Buffer,
    params: wgpu::Buffer,
    histogram: wgpu::Buffer,
    summary: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    reduce: wgpu::ComputePipeline,
    summarize: wgpu::ComputePipeline,
}

/// The luminance weights of the working space rounded to f32, as the CPU's
/// `luminance_f32` applies them.
fn weights() -> [f32; 3] {
    let w = eyelight_color::luminance::REC709_LUMINANCE;
    [w[0] as f32, w[1] as f32, w[2] as f32]
}

impl LuminanceStatsPass {
    /// Builds the pipelines and buffers for frames of up to `capacity`
    /// pixels (at most [`MAX_PIXELS`], and within the device's storage
    /// binding limit).
    pub fn new(ctx: &GpuContext, capacity: u32) -> Result<LuminanceStatsPass, GpuError> {
        let limit = ctx.device.limits().max_storage_buffer_binding_size;
        let input_bytes = capacity as u64 * 12;
        if capacity == 0 || capacity > MAX_PIXELS || input_bytes > limit {
            return Err(GpuError::Unsupported(format!(
                "a statistics pass for {capacity} pixels: the limit is {} pixels on this device",
                (limit / 12).min(MAX_PIXELS as u64)
            )));
        }
        let chunks = capacity.div_ceil(CHUNK);
        let d = &ctx.device;
        ctx.checked(|| {
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            use wgpu::BufferUsages as U;
            let input = buf("stats input", input_bytes, U::STORAGE | U::COPY_DST);
            let params = buf(
                "stats params",
                std::mem::size_of::<Params>() as u64,
                U::UNIFORM | U::COPY_DST,
            );
            let partials = buf("stats partials", chunks as u64 * PARTIAL_BYTES, U::STORAGE);
            let histogram = buf(
                "stats histogram",
                HIST_BINS as u64 * 4,
                U::STORAGE | U::COPY_DST | U::COPY_SRC,
            );
            let summary = buf(
                "stats summary",
                SUMMARY_BYTES,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            );
            let readback = buf("stats readback", SUMMARY_BYTES, U::MAP_READ | U::COPY_DST);
            let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("luminance.wgsl"),
                source: wgpu::ShaderSource::Wgsl(SHADER.into()),
            });
            let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty,
                count: None,
            };
            let storage = |read_only| wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("stats"),
                entries: &[
                    entry(0, storage(true)),
                    entry(
                        1,
                        wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                    ),
                    entry(2, storage(false)),
                    entry(3, storage(false)),
                    entry(4, storage(false)),
                ],
            });
            let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("stats"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = |entry: &str| {
                d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let reduce = pipeline("reduce_chunks");
            let summarize = pipeline("summarize");
            let entries = [&input, &params, &partials, &histogram, &summary];
            let entries: Vec<wgpu::BindGroupEntry> = entries
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("stats"),
                layout: &layout,
                entries: &entries,
            });
            LuminanceStatsPass {
                capacity,
                input,
                params,
                histogram,
                summary,
                readback,
                bind_group,
                reduce,
                summarize,
            }
        })
    }

    /// The device buffer the pass reads: `3·capacity` f32, pixel `i`'s
    /// channel `c` at `3·i + c` (the CPU image layout). A host that renders
    /// into it (or copies into it) skips [`LuminanceStatsPass::upload`].
    pub fn input(&self) -> &wgpu::Buffer {
        &self.input
    }

    /// Writes `pixels` into the input buffer.
    pub fn upload(&self, ctx: &GpuContext, pixels: &[[f32; 3]]) -> Result<(), GpuError> {
        self.check_len(pixels.len())?;
        ctx.queue
            .write_buffer(&self.input, 0, bytemuck::cast_slice(pixels));
        Ok(())
    }

    fn check_len(&self, n: usize) -> Result<(), GpuError> {
        if n == 0 || n > self.capacity as usize {
            return Err(GpuError::Unsupported(format!(
                "a frame of {n} pixels in a statistics pass built for 1..={}",
                self.capacity
            )));
        }
        Ok(())
    }

    /// Records the statistics of the first `pixels` pixels of the input
    /// buffer into `enc`, with the log-average's `δ` (> 0, finite; the
    /// device adds it in f32, zeros contribute `ln δ` in f64 on the CPU).
    pub fn encode(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        pixels: u32,
        delta: f64,
    ) -> Result<(), GpuError> {
        self.check_len(pixels as usize)?;
        if !(delta.is_finite() && delta > 0.0 && (delta as f32) > 0.0) {
            return Err(GpuError::Unsupported(format!(
                "the log-average's delta must be finite and > 0, not {delta}"
            )));
        }
        let w = weights();
        let mut p = [0.0f32; 8];
        p[..7].copy_from_slice(&PERCENTILES);
        let params = Params {
            pixels,
            chunks: pixels.div_ceil(CHUNK),
            n_percentiles: PERCENTILES.len() as u32,
            visibility: visibility(),
            weights: [w[0], w[1], w[2], delta as f32],
            percentiles: p,
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        // A sentinel (all bits set: NaN floats, u32::MAX counts) so that a
        // summary the shader failed to write cannot pass for a result.
        ctx.queue
            .write_buffer(&self.summary, 0, &[0xFF; SUMMARY_BYTES as usize]);
        enc.clear_buffer(&self.histogram, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("luminance stats"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_pipeline(&self.reduce);
            pass.dispatch_workgroups(params.chunks, 1, 1);
            pass.set_pipeline(&self.summarize);
            pass.dispatch_workgroups(1, 1, 1);
        }
        enc.copy_buffer_to_buffer(&self.summary, 0, &self.readback, 0, SUMMARY_BYTES);
        Ok(())
    }

    /// Waits for the last [`LuminanceStatsPass::encode`]d frame and reads
    /// its statistics back.
    pub fn read(
        &self,
        ctx: &GpuContext,
        pixels: u32,
        delta: f64,
    ) -> Result<GpuLuminanceStats, GpuError> {
        let bytes = ctx.read_mapped(&self.readback, SUMMARY_BYTES)?;
        let s: Summary = bytemuck::pod_read_unaligned(&bytes);
        if s.chunks != pixels.div_ceil(CHUNK) {
            return Err(GpuError::Reported(format!(
                "the statistics summary was not written (chunks {} for {pixels} pixels)",
                s.chunks
            )));
        }
        let (nan, inf) = (s.nan as u64, s.inf as u64);
        let finite = pixels as u64 - nan - inf;
        let log_average = if finite > 0 {
            let sum = s.sum_ln as f64 + s.zero as f64 * ln(delta);
            libm::exp(sum / finite as f64)
        } else {
            delta
        };
        let mut percentiles = [0.0; 7];
        for (o, &v) in percentiles.iter_mut().zip(&s.percentiles) {
            *o = v as f64;
        }
        Ok(GpuLuminanceStats {
            pixels: pixels as u64,
            finite,
            nan,
            inf,
            negative: s.negative as u64,
            denormal: s.denormal as u64,
            zero: s.zero as u64,
            out_of_gamut: s.out_of_gamut as u64,
            min: s.min as f64,
            max: s.max as f64,
            min_positive: s.min_positive as f64,
            log_average,
            delta,
            visible: s.visible as u64,
            adapting: eyelight_image::stats::adapting_luminance(
                s.visible as u64,
                s.sum_ln_visible as f64,
                log_average,
            ),
            visibility: visibility() as f64,
            percentiles,
        })
    }

    /// Waits for the last [`LuminanceStatsPass::encode`]d frame and reads
    /// its whole log histogram back ([`HIST_BINS`] counts of positive
    /// luminances, `eyelight_image::stats::hist_bin`'s bins; 127 KB, through
    /// a staging buffer made per call): for tools that meter the histogram
    /// on the CPU ([`GpuLuminanceStats::with_histogram`]), not for a
    /// real-time frame.
    pub fn read_histogram(&self, ctx: &GpuContext) -> Result<Vec<u64>, GpuError> {
        let bytes = ctx.read_buffer(&self.histogram, HIST_BINS as u64 * 4)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64)
            .collect())
    }

    /// Uploads `pixels`, runs the pass and reads the result back.
    pub fn run(
        &self,
        ctx: &GpuContext,
        pixels: &[[f32; 3]],
        delta: f64,
    ) -> Result<GpuLuminanceStats, GpuError> {
        self.upload(ctx, pixels)?;
        let n = pixels.len() as u32;
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.encode(ctx, &mut enc, n, delta)?;
        ctx.queue.submit([enc.finish()]);
        self.read(ctx, n, delta)
    }
}
