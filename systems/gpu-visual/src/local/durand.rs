//! `durand` on the device (`durand.wgsl` around `bilateral.wgsl`): Durand
//! & Dorsey 2002, "Fast bilateral filtering for the display of
//! high-dynamic-range images" (SIGGRAPH), as `eyelight_tonemap::durand`
//! computes it — `I = log10 L_w`, base `B` = the bilateral filter of `I`
//! (σ_s = `Durand::sigma_s`, default 2 % of the larger side and at least
//! 0.5 px; σ_r default 0.4 log10 units), `k = log10(c)/(max B − min B)`
//! (c = 5), `log10 L_d = k·(B − max B) + (I − B) + log10(L̄/A)` clamped to
//! [0, 1]. The shift `log10(L̄/A)` is the CPU's, from the statistics and
//! the adaptation state.

use bytemuck::{Pod, Zeroable};
use eyelight_tonemap::durand::{Durand, DurandParams};
use eyelight_tonemap::FrameContext;

use super::bilateral::{
    Bilateral, BilateralPipelines, FilterBuffers, FilterSpec, Plan, LOG10_F32_SPAN,
};
use super::{grid_buffers, luminance_weights, module, pipeline_layout, storage, uniform};
use crate::context::{GpuContext, GpuError};
use crate::{bind_buffers, compute_pipeline, layout, Slot};

/// The shader of the log image and the compression.
pub const SHADER: &str = include_str!("durand.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    pixels: u32,
    nan: u32,
    log10_c: f32,
    shift: f32,
    w: [f32; 3],
    _pad: f32,
}

pub(crate) struct DurandGpu {
    log10_c: f32,
    pixels: u32,
    params: wgpu::Buffer,
    group: wgpu::BindGroup,
    bilateral_p: BilateralPipelines,
    bilateral: Bilateral,
    log_image: wgpu::ComputePipeline,
    base_range: wgpu::ComputePipeline,
    compress: wgpu::ComputePipeline,
}

impl DurandGpu {
    pub(crate) fn new(
        gpu: &GpuContext,
        params: &DurandParams,
        w: usize,
        h: usize,
        work: &wgpu::Buffer,
        keys: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> Result<DurandGpu, GpuError> {
        let d = &gpu.device;
        let pixels = w * h;
        // The CPU operator's σ_s, σ_r and contrast, with its fallbacks.
        let ss = Durand::new(params.clone()).sigma_s(w, h);
        let sr = if params.sigma_range.is_finite() && params.sigma_range > 0.0 {
            params.sigma_range
        } else {
            0.4
        };
        let c = if params.contrast.is_finite() && params.contrast > 1.0 {
            params.contrast
        } else {
            5.0
        };
        let logi = storage(gpu, "durand log luminance", pixels)?;
        let base = storage(gpu, "durand base", pixels)?;
        let (ga, gb) = grid_buffers(gpu, Plan::new(w, h, ss, sr, LOG10_F32_SPAN).cells())?;
        let bilateral_p = BilateralPipelines::new(d);
        let bilateral = Bilateral::new(
            d,
            &bilateral_p,
            FilterSpec {
                w,
                h,
                sigma_s: ss,
                sigma_r: sr,
                max_span: LOG10_F32_SPAN,
            },
            FilterBuffers {
                src: &logi,
                dst: &base,
                grid_a: &ga,
                grid_b: &gb,
                keys,
                slot: 0,
            },
        )?;
        let pbuf = uniform(gpu, "durand params", std::mem::size_of::<Params>() as u64);
        use Slot::*;
        let l = layout(d, "durand", &[Read, Write, Read, Write, Write, Uniform]);
        let group = bind_buffers(d, &l, "durand", &[work, &logi, &base, keys, out, &pbuf]);
        let pl = pipeline_layout(d, &l);
        let m = module(d, "durand.wgsl", SHADER);
        Ok(DurandGpu {
            log10_c: c.log10(),
            pixels: pixels as u32,
            params: pbuf,
            group,
            bilateral_p,
            bilateral,
            log_image: compute_pipeline(d, &pl, &m, "log_image"),
            base_range: compute_pipeline(d, &pl, &m, "base_range"),
            compress: compute_pipeline(d, &pl, &m, "compress"),
        })
    }

    pub(crate) fn encode(
        &self,
        gpu: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        ctx: &FrameContext,
    ) {
        let (la, a) = (ctx.stats.log_average, ctx.adaptation.cone);
        let shift = if la > 0.0 && a > 0.0 && la.is_finite() && a.is_finite() {
            (la.log10() - a.log10()) as f32
        } else {
            0.0
        };
        let p = Params {
            pixels: self.pixels,
            nan: f32::NAN.to_bits(),
            log10_c: self.log10_c,
            shift,
            w: luminance_weights(),
            _pad: 0.0,
        };
        gpu.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let (gx, gy) = crate::tonemap::grid(self.pixels);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("durand"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_pipeline(&self.log_image);
        pass.dispatch_workgroups(gx, gy, 1);
        self.bilateral.encode(&self.bilateral_p, &mut pass);
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_pipeline(&self.base_range);
        pass.dispatch_workgroups(gx, gy, 1);
        pass.set_pipeline(&self.compress);
        pass.dispatch_workgroups(gx, gy, 1);
    }
}
