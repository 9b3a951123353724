//! Image-space illuminant estimates on the GPU: every estimator of
//! `eyelight_whitebalance::estimate` (the CPU specification), grey world,
//! shades of grey, white patch and the filtered ones (general grey world,
//! grey edge, second-order grey edge).
//!
//! Minkowski framework (van de Weijer, Gevers & Gijsenij 2007, "Edge-based
//! color constancy", IEEE TIP 16(9), eq. 8): `e_c ∝ (mean_i |∂ⁿ f_c^σ(i)|^p)^(1/p)`
//! over the usable pixels. Unfiltered (`n = 0`, `σ = 0`): usable = every
//! channel finite, `≥ 0` and `< clip`; `p = 1` is grey world (Buchsbaum
//! 1980), `p = 6` shades of grey (Finlayson & Trezzi 2004), and white patch
//! takes a per-channel percentile (default 99.5; Land & McCann 1971, Funt &
//! Shi 2010) instead of `p = ∞`. Filtered (`σ > 0` or `n > 0`): the frame
//! goes through the CPU's filter stage first ([`super::wb_filter`]: exclusions,
//! their dilation by the filter's reach, Gaussian FIR of σ pixels,
//! central-difference gradient (`n = 1`) or Hessian norm (`n = 2`)), then
//! the same power mean reads the filtered values. With
//! `EstimateOptions::downsample = k > 1` the filter stage runs on the CPU's
//! frame of `k × k` box means (its rules for excluded pixels and partial
//! border blocks; σ in downsampled pixels), and `used`/`total` count
//! downsampled pixels, as on the CPU.
//!
//! What runs where, and the tolerance it implies:
//!
//! - Power means: per chunk of [`CHUNK`](crate::stats::CHUNK) pixels the
//!   device finds the usable count and the per-channel maximum `m`, then
//!   sums `(f/m)^p` in f32 (for `p = 1` too, where the CPU sums raw values
//!   in f64: an f32 sum of them could overflow) (per thread in pixel order, a
//!   fixed binary tree over 256 threads). The chunk results (48 bytes each)
//!   come back and are combined on the CPU in chunk order in f64, exactly as
//!   the CPU specification combines its chunks. The CPU sums each chunk in
//!   f64: the estimates agree to about 1e-6 relative (tests: 2e-5).
//! - White patch: a coarse histogram of the exponent field and the
//!   per-channel maximum (u32 atomics: exact), read back (3 KB); the CPU
//!   picks the octave of the rank `⌊q/100·(n − 1)⌋` as the specification
//!   does; a fine histogram of 1024 bins inside that octave (exact), read
//!   back (12 KB); the CPU interpolates in f64 by the specification's rule.
//!   Counts are exact, so the estimate has the CPU's bits.
//! - Filters: the kernel and its border renormalisation are the CPU's
//!   (computed on the CPU, uploaded); each filtered value is the CPU's
//!   expression in the CPU's order, but a device may fuse a multiply and an
//!   add (one rounding fewer), so values differ by an ulp or so, and a
//!   pixel whose derivative squares to just about `f32::MAX` could overflow
//!   on one side only (and drop out of the used count there). Tests:
//!   chromaticity within 0.01° of the CPU's (the angle between the RGB
//!   estimates; at most 4e-6° on lavapipe at k = 1, 2 and 4), used counts
//!   within 0.01 % (equal on every test frame on lavapipe, ×1e20 bands
//!   included).
//!
//! Reruns give the same bits (fixed-order trees, integer atomics). The
//! filter stage's buffers (two frames of f32 RGB, two u32 masks) are made
//! once, by [`WhiteBalancePass::enable_filters`] (or at the first filtered
//! estimate); nothing else is allocated on the device after
//! [`WhiteBalancePass::new`]; the read-backs go through staging buffers the
//! pass keeps.

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::stats::{CHUNK, MAX_PIXELS};
use bytemuck::{Pod, Zeroable};
use eyelight_whitebalance::{Estimate, EstimateOptions, Estimator};

use super::wb_filter::WbFilter;
use super::{word, Slot};

/// The shader source, validated by the crate's naga test.
pub const SHADER: &str = include_str!("whitebalance.wgsl");

const FINE_BITS: u32 = 10;
const FINE: usize = 1 << FINE_BITS;
const FINE_SHIFT: u32 = 23 - FINE_BITS;
const PARTIAL_BYTES: u64 = 48;
const COARSE_WORDS: u64 = 3 * 256 + 3 + 1;
const FINE_WORDS: u64 = 3 * FINE as u64;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    pixels: u32,
    chunks: u32,
    power_kind: u32,
    power_int: u32,
    power: f32,
    clip: f32,
    _pad: [u32; 2],
    octave: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Partial {
    n: u32,
    /// `scotopic_chunks`: the pixels of the rods' adapting field.
    visible: u32,
    _pad: [u32; 2],
    max: [f32; 4],
    sum: [f32; 4],
}

/// The estimators this pass runs: all of `eyelight_whitebalance`'s.
pub fn supported(e: &Estimator) -> bool {
    matches!(
        e,
        Estimator::GreyWorld
            | Estimator::ShadesOfGrey { .. }
            | Estimator::WhitePatch { .. }
            | Estimator::GeneralGreyWorld { .. }
            | Estimator::GreyEdge { .. }
            | Estimator::GreyEdge2 { .. }
    )
}

/// Whether `e` reads the filter stage (`σ > 0` or `n > 0`).
pub fn filtered(e: &Estimator) -> bool {
    matches!(
        e,
        Estimator::GeneralGreyWorld { .. }
            | Estimator::GreyEdge { .. }
            | Estimator::GreyEdge2 { .. }
    )
}

/// An input buffer this pass was bound over, with the filter stage's bind
/// group over it once the filters are on.
struct Input {
    buffer: wgpu::Buffer,
    group: wgpu::BindGroup,
    filter: Option<wgpu::BindGroup>,
}

/// The white-balance estimate pass for frames of up to `capacity` pixels,
/// reading the same pixel layout as [`crate::LuminanceStatsPass`]
/// (`3·capacity` f32, pixel `i`'s channel `c` at `3·i + c`).
pub struct WhiteBalancePass {
    capacity: u32,
    params: wgpu::Buffer,
    partials: wgpu::Buffer,
    coarse: wgpu::Buffer,
    fine: wgpu::Buffer,
    readback: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    power: wgpu::ComputePipeline,
    coarse_pass: wgpu::ComputePipeline,
    scotopic: wgpu::ComputePipeline,
    fine_pass: wgpu::ComputePipeline,
    /// Host-side scratch for the chunk results (sized once).
    parts: Vec<Partial>,
    /// The filter stage and this pass's bind group over its output.
    filter: Option<(WbFilter, wgpu::BindGroup)>,
    inputs: Vec<Input>,
}

impl WhiteBalancePass {
    /// Pipelines and buffers for frames of up to `capacity` pixels.
    pub fn new(ctx: &GpuContext, capacity: u32) -> Result<WhiteBalancePass, GpuError> {
        let limit = ctx.device.limits().max_storage_buffer_binding_size;
        if capacity == 0 || capacity > MAX_PIXELS || capacity as u64 * 12 > limit {
            return Err(GpuError::Unsupported(format!(
                "a white-balance pass for {capacity} pixels: the limit is {} pixels on this device",
                (limit / 12).min(MAX_PIXELS as u64)
            )));
        }
        let chunks = capacity.div_ceil(CHUNK);
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let params = buf(
                "wb params",
                std::mem::size_of::<Params>() as u64,
                U::UNIFORM | U::COPY_DST,
            );
            let partials = buf(
                "wb partials",
                chunks as u64 * PARTIAL_BYTES,
                U::STORAGE | U::COPY_SRC,
            );
            let coarse = buf(
                "wb coarse",
                COARSE_WORDS * 4,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            );
            let fine = buf(
                "wb fine",
                FINE_WORDS * 4,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            );
            let rb = (chunks as u64 * PARTIAL_BYTES)
                .max(COARSE_WORDS * 4)
                .max(FINE_WORDS * 4);
            let readback = buf("wb readback", rb, U::MAP_READ | U::COPY_DST);
            let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("whitebalance.wgsl"),
                source: wgpu::ShaderSource::Wgsl(SHADER.into()),
            });
            let layout = super::layout(
                d,
                "wb",
                &[
                    Slot::Read,
                    Slot::Uniform,
                    Slot::Write,
                    Slot::Write,
                    Slot::Write,
                ],
            );
            let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("wb"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = |entry: &str| super::compute_pipeline(d, &pl, &module, entry);
            WhiteBalancePass {
                capacity,
                params,
                partials,
                coarse,
                fine,
                readback,
                power: pipeline("power_chunks"),
                coarse_pass: pipeline("coarse_histogram"),
                scotopic: pipeline("scotopic_chunks"),
                fine_pass: pipeline("fine_histogram"),
                layout,
                parts: vec![Partial::zeroed(); chunks as usize],
                filter: None,
                inputs: Vec::new(),
            }
        })
    }

    fn group_over(&self, ctx: &GpuContext, input: &wgpu::Buffer) -> wgpu::BindGroup {
        let entries = [
            input,
            &self.params,
            &self.partials,
            &self.coarse,
            &self.fine,
        ];
        super::bind_buffers(&ctx.device, &self.layout, "wb", &entries)
    }

    /// A bind group of this pass over `input` (the host keeps it; made once
    /// per input buffer, not per frame: binding the same buffer again
    /// replaces its group).
    pub fn bind(&mut self, ctx: &GpuContext, input: &wgpu::Buffer) -> wgpu::BindGroup {
        let group = self.group_over(ctx, input);
        let filter = self.filter.as_ref().map(|(f, _)| f.bind(ctx, input));
        self.inputs.retain(|i| &i.buffer != input);
        self.inputs.push(Input {
            buffer: input.clone(),
            group: group.clone(),
            filter,
        });
        group
    }

    /// Makes the filter stage of the filtered estimators (device buffers of
    /// 32 bytes per pixel of capacity: two RGB f32 frames, two u32
    /// masks), once; the first filtered estimate does it otherwise.
    pub fn enable_filters(&mut self, ctx: &GpuContext) -> Result<(), GpuError> {
        if self.filter.is_some() {
            return Ok(());
        }
        let f = WbFilter::new(ctx, self.capacity)?;
        let out_group = self.group_over(ctx, f.output());
        for i in &mut self.inputs {
            i.filter = Some(f.bind(ctx, &i.buffer));
        }
        self.filter = Some((f, out_group));
        Ok(())
    }

    fn write_params(&self, ctx: &GpuContext, pixels: u32, power: f64, clip: f32, octave: [u32; 3]) {
        let (kind, int) = if power == 1.0 {
            (0, 1)
        } else if power.fract() == 0.0 && power <= 64.0 {
            (1, power as u32)
        } else {
            (2, 0)
        };
        let p = Params {
            pixels,
            chunks: pixels.div_ceil(CHUNK),
            power_kind: kind,
            power_int: int,
            power: power as f32,
            clip,
            _pad: [0; 2],
            octave: [octave[0], octave[1], octave[2], 0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    fn dispatch(
        &self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        pipeline: &wgpu::ComputePipeline,
        groups: u32,
        copy: Option<(&wgpu::Buffer, u64)>,
    ) -> Result<Vec<u8>, GpuError> {
        let enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.dispatch_after(ctx, enc, group, pipeline, groups, copy)
    }

    /// [`Self::dispatch`] appended to the commands already in `enc`.
    fn dispatch_after(
        &self,
        ctx: &GpuContext,
        mut enc: wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
        pipeline: &wgpu::ComputePipeline,
        groups: u32,
        copy: Option<(&wgpu::Buffer, u64)>,
    ) -> Result<Vec<u8>, GpuError> {
        if copy.is_some_and(|(b, _)| std::ptr::eq(b, &self.coarse)) {
            enc.clear_buffer(&self.coarse, 0, None);
        }
        if copy.is_some_and(|(b, _)| std::ptr::eq(b, &self.fine)) {
            enc.clear_buffer(&self.fine, 0, None);
        }
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("white balance"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, group, &[]);
            pass.set_pipeline(pipeline);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        let (src, size) = copy.unwrap_or((&self.partials, 0));
        enc.copy_buffer_to_buffer(src, 0, &self.readback, 0, size);
        ctx.queue.submit([enc.finish()]);
        ctx.read_mapped(&self.readback, size)
    }

    /// The estimate of the `width × height` frame (row-major, the first
    /// `width·height` pixels) of the buffer `group` was bound over
    /// ([`WhiteBalancePass::bind`]) by `estimator` (any of the [`supported`]
    /// ones), excluding channels `≥ opts.clip` (`f32::INFINITY`: none), the
    /// filtered ones on the frame of `opts.downsample`² box means (the CPU's
    /// rules, [`super::wb_filter`]). Waits for the device.
    pub fn estimate(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        (width, height): (u32, u32),
        estimator: &Estimator,
        opts: &EstimateOptions,
    ) -> Result<Estimate, GpuError> {
        let clip = opts.clip;
        let k = opts.downsample;
        eyelight_whitebalance::check_downsample(k)
            .map_err(|e| GpuError::Unsupported(format!("white balance: {e}")))?;
        let pixels = width.checked_mul(height).unwrap_or(0);
        if pixels == 0 || pixels > self.capacity {
            return Err(GpuError::Unsupported(format!(
                "a frame of {pixels} pixels in a white-balance pass built for 1..={}",
                self.capacity
            )));
        }
        estimator
            .validate()
            .map_err(|e| GpuError::Unsupported(format!("white balance: {e}")))?;
        if clip.is_nan() || clip <= 0.0 {
            return Err(GpuError::Unsupported(format!(
                "white balance: clip = {clip} is outside (0, ∞]"
            )));
        }
        let mut total = pixels as u64;
        let (rgb, used) = match *estimator {
            Estimator::GreyWorld => self.power_mean(ctx, group, pixels, 1.0, clip)?,
            Estimator::ShadesOfGrey { p } => self.power_mean(ctx, group, pixels, p, clip)?,
            Estimator::WhitePatch { percentile } => {
                self.percentile(ctx, group, pixels, percentile, clip)?
            }
            Estimator::GeneralGreyWorld { p, sigma } => {
                total = (width.div_ceil(k) * height.div_ceil(k)) as u64;
                self.filtered(ctx, group, (width, height), (0, sigma), p, clip, k)?
            }
            Estimator::GreyEdge { p, sigma } => {
                total = (width.div_ceil(k) * height.div_ceil(k)) as u64;
                self.filtered(ctx, group, (width, height), (1, sigma), p, clip, k)?
            }
            Estimator::GreyEdge2 { p, sigma } => {
                total = (width.div_ceil(k) * height.div_ceil(k)) as u64;
                self.filtered(ctx, group, (width, height), (2, sigma), p, clip, k)?
            }
        };
        Ok(Estimate::from_rgb(rgb, used, total))
    }

    /// The scotopic log-average `exp(mean(ln(δ + V)))` over the pixels
    /// whose `V` is finite (`V`: CIE 1951 scotopic luminance of the f64
    /// channels, negative values and `−∞` as 0), the mirror of
    /// `eyelight_tonemap::pipeline::scotopic_log_average`: chunk sums in f32
    /// on the device (a fixed tree), combined in chunk order in f64; `δ`
    /// when no pixel is finite. Waits for the device.
    pub fn scotopic_log_average(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        pixels: u32,
        delta: f64,
    ) -> Result<f64, GpuError> {
        Ok(self.scotopic_means(ctx, group, pixels, delta)?.0)
    }

    /// The scotopic log-average ([`Self::scotopic_log_average`]) and the
    /// rods' adapting luminance of the same pass, the mirror of
    /// `eyelight_tonemap::pipeline::scotopic_means` at the default scotopic
    /// visibility threshold (`eyelight_image::stats::scotopic_visibility_threshold`):
    /// `exp(mean(ln V))` over the pixels with `V ≥` the threshold, the
    /// log-average when none. Waits for the device.
    pub fn scotopic_means(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        pixels: u32,
        delta: f64,
    ) -> Result<(f64, f64), GpuError> {
        if pixels == 0 || pixels > self.capacity {
            return Err(GpuError::Unsupported(format!(
                "a frame of {pixels} pixels in a white-balance pass built for 1..={}",
                self.capacity
            )));
        }
        let ws = eyelight_color::luminance::REC709_SCOTOPIC;
        let p = Params {
            pixels,
            chunks: pixels.div_ceil(CHUNK),
            power_kind: 0,
            power_int: 0,
            power: delta as f32,
            clip: eyelight_image::stats::scotopic_visibility_threshold() as f32,
            _pad: [0; 2],
            octave: [
                (ws[0] as f32).to_bits(),
                (ws[1] as f32).to_bits(),
                (ws[2] as f32).to_bits(),
                0,
            ],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let chunks = pixels.div_ceil(CHUNK);
        let bytes = self.dispatch(
            ctx,
            group,
            &self.scotopic,
            chunks,
            Some((&self.partials, chunks as u64 * PARTIAL_BYTES)),
        )?;
        let (mut sum, mut n, mut vis, mut nv) = (0.0f64, 0u64, 0.0f64, 0u64);
        for c in bytes.chunks_exact(PARTIAL_BYTES as usize) {
            let q: Partial = bytemuck::pod_read_unaligned(c);
            sum += q.sum[0] as f64;
            n += q.n as u64;
            vis += q.sum[1] as f64;
            nv += q.visible as u64;
        }
        let log_average = if n == 0 {
            delta
        } else {
            libm::exp(sum / n as f64)
        };
        Ok((
            log_average,
            eyelight_image::stats::adapting_luminance(nv, vis, log_average),
        ))
    }

    /// `reduce::power_mean` of the CPU: chunk results from the device,
    /// combined in chunk order in f64.
    fn power_mean(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        pixels: u32,
        p: f64,
        clip: f32,
    ) -> Result<([f64; 3], u64), GpuError> {
        self.write_params(ctx, pixels, p, clip, [0; 3]);
        let chunks = pixels.div_ceil(CHUNK);
        let bytes = self.dispatch(
            ctx,
            group,
            &self.power,
            chunks,
            Some((&self.partials, chunks as u64 * PARTIAL_BYTES)),
        )?;
        Ok(self.combine(&bytes, chunks, p))
    }

    /// The filtered estimators: the filter stage of the input `group` was
    /// bound over, then the power mean of its output (usable = finite: the
    /// filter writes NaN at the excluded pixels; no clip, as the CPU's
    /// `Usable::Mask`), in one submission; `factor`: the downsampling factor.
    #[allow(clippy::too_many_arguments)]
    fn filtered(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        size: (u32, u32),
        (n, sigma): (u8, f64),
        p: f64,
        clip: f32,
        factor: u32,
    ) -> Result<([f64; 3], u64), GpuError> {
        self.enable_filters(ctx)?;
        let Some(k) = self.inputs.iter().position(|i| &i.group == group) else {
            return Err(GpuError::Unsupported(
                "white balance: a bind group this pass did not make".into(),
            ));
        };
        let pixels = size.0.div_ceil(factor) * size.1.div_ceil(factor);
        self.write_params(ctx, pixels, p, f32::INFINITY, [0; 3]);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        let (filter, out_group) = self.filter.as_mut().expect("enabled above");
        let input = self.inputs[k].filter.as_ref().expect("bound when enabled");
        filter.encode(ctx, &mut enc, input, size, (n, sigma), clip, factor)?;
        let out_group = out_group.clone();
        let chunks = pixels.div_ceil(CHUNK);
        let bytes = self.dispatch_after(
            ctx,
            enc,
            &out_group,
            &self.power,
            chunks,
            Some((&self.partials, chunks as u64 * PARTIAL_BYTES)),
        )?;
        Ok(self.combine(&bytes, chunks, p))
    }

    /// The chunk results in `bytes` combined in chunk order in f64, as the
    /// CPU's `power_mean` combines its chunks.
    fn combine(&mut self, bytes: &[u8], chunks: u32, p: f64) -> ([f64; 3], u64) {
        let parts = &mut self.parts[..chunks as usize];
        for (dst, src) in parts
            .iter_mut()
            .zip(bytes.chunks_exact(PARTIAL_BYTES as usize))
        {
            *dst = bytemuck::pod_read_unaligned(src);
        }
        let n: u64 = parts.iter().map(|q| q.n as u64).sum();
        let mut out = [0.0; 3];
        if n == 0 {
            return (out, 0);
        }
        let pow = |x: f64| {
            if p == 1.0 {
                x
            } else if p.fract() == 0.0 && p <= 64.0 {
                let (mut base, mut acc, mut k) = (x, 1.0, p as u32);
                while k > 0 {
                    if k & 1 == 1 {
                        acc *= base;
                    }
                    base *= base;
                    k >>= 1;
                }
                acc
            } else {
                libm::pow(x, p)
            }
        };
        for (c, o) in out.iter_mut().enumerate() {
            let big = parts.iter().fold(0.0f32, |a, q| a.max(q.max[c])) as f64;
            if big <= 0.0 {
                continue;
            }
            let mut total = 0.0f64;
            for q in parts.iter() {
                if q.max[c] > 0.0 {
                    total += pow(q.max[c] as f64 / big) * q.sum[c] as f64;
                }
            }
            let mean = total / n as f64;
            *o = big
                * if p == 1.0 {
                    mean
                } else {
                    libm::pow(mean, 1.0 / p)
                };
        }
        (out, n)
    }

    /// `reduce::percentile` of the CPU over device histograms.
    fn percentile(
        &mut self,
        ctx: &GpuContext,
        group: &wgpu::BindGroup,
        pixels: u32,
        q: f64,
        clip: f32,
    ) -> Result<([f64; 3], u64), GpuError> {
        let groups = pixels.div_ceil(256).min(1024);
        self.write_params(ctx, pixels, 1.0, clip, [0; 3]);
        let bytes = self.dispatch(
            ctx,
            group,
            &self.coarse_pass,
            groups,
            Some((&self.coarse, COARSE_WORDS * 4)),
        )?;
        let coarse = |i: usize| word(&bytes, i);
        let n = coarse(771) as u64;
        if n == 0 {
            return Ok(([0.0; 3], 0));
        }
        let max = [0, 1, 2].map(|c| f32::from_bits(coarse(768 + c)) as f64);
        let rank = ((q / 100.0) * (n - 1) as f64).floor() as u64;
        let mut octave = [0u32; 3];
        let mut below = [0u64; 3];
        for c in 0..3 {
            let mut acc = 0u64;
            for e in 0..256 {
                let count = coarse(c * 256 + e) as u64;
                if rank < acc + count {
                    octave[c] = e as u32;
                    break;
                }
                acc += count;
            }
            below[c] = acc;
        }
        self.write_params(ctx, pixels, 1.0, clip, octave);
        let bytes = self.dispatch(
            ctx,
            group,
            &self.fine_pass,
            groups,
            Some((&self.fine, FINE_WORDS * 4)),
        )?;
        let mut out = [0.0; 3];
        for c in 0..3 {
            let mut acc = below[c];
            for f in 0..FINE {
                let count = word(&bytes, c * FINE + f) as u64;
                if count > 0 && rank < acc + count {
                    let lo = f32::from_bits((octave[c] << 23) | ((f as u32) << FINE_SHIFT)) as f64;
                    let hi =
                        f32::from_bits((octave[c] << 23) | ((f as u32 + 1) << FINE_SHIFT)) as f64;
                    let t = ((rank - acc) as f64 + 0.5) / count as f64;
                    out[c] = (lo + (hi - lo) * t).min(max[c]);
                    break;
                }
                acc += count;
            }
        }
        Ok((out, n))
    }
}
