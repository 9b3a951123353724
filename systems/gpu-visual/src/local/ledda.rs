//! `ledda` on the device (`ledda.wgsl` around `bilateral.wgsl`): the
//! Ledda-style local rod and cone model of `eyelight_tonemap::ledda` (after
//! Ledda, Santos & Chalmers 2004, "A local model of eye adaptation for high
//! dynamic range images", Afrigraph) — the log images `log10(δ + Y)` and
//! `log10(δ + V)` bilateral-filtered (σ_s a fraction of the larger side,
//! default 2 %, σ_r default 0.4 log10), `log10 A_local = log10 A_global +
//! γ·(F − log10 L̄)` clamped to [1e-12, 1e12] cd/m², Naka-Rushton responses
//! `R = 1/(1 + (β·A^α/I)^n)` (α = 0.69, n = 0.73), the mesopic blend
//! (smoothstep over log10 A in [−2, 0.6]) and the display observer's
//! inverse `σ_d·(R/(1 − R))^(1/n)/L_dw`. Every per-frame constant is the
//! CPU's (`Ledda::map`'s `PixelConstants`), from the statistics (δ, the
//! photopic and scotopic log-averages) and the adaptation state.

use bytemuck::{Pod, Zeroable};
use eyelight_eye::mesopic::MESOPIC_LOG_RANGE;
use eyelight_eye::response::N;
use eyelight_eye::{d65_scotopic_ratio, sane_adaptation, ADAPTATION_RANGE};
use eyelight_tonemap::ledda::{LeddaCurve, LeddaParams, ALPHA};
use eyelight_tonemap::FrameContext;

use super::bilateral::{
    Bilateral, BilateralPipelines, FilterBuffers, FilterSpec, Plan, LOG10_F32_SPAN,
};
use super::{grid_buffers, luminance_weights, module, pipeline_layout, storage, uniform};
use crate::context::{GpuContext, GpuError};
use crate::{bind_buffers, compute_pipeline, layout, Slot};

/// The shader of the log images and the receptor model.
pub const SHADER: &str = include_str!("ledda.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    pixels: u32,
    nan: u32,
    local_on: u32,
    _pad: u32,
    delta: f32,
    offset_cone: f32,
    offset_rod: f32,
    gamma: f32,
    log_beta_cone: f32,
    log_beta_rod: f32,
    sigma_display: f32,
    inv_white: f32,
    n: f32,
    alpha: f32,
    a_lo: f32,
    a_hi: f32,
    m_lo: f32,
    m_hi: f32,
    _pad1: [f32; 2],
    wy: [f32; 4],
    ws: [f32; 4],
}

pub(crate) struct LeddaGpu {
    params: LeddaParams,
    gamma: f64,
    pixels: u32,
    uniform: wgpu::Buffer,
    group: wgpu::BindGroup,
    bilateral_p: BilateralPipelines,
    /// Cones and rods, `None` at locality 0 (no spatial modulation).
    filters: Option<[Bilateral; 2]>,
    log_images: wgpu::ComputePipeline,
    respond: wgpu::ComputePipeline,
}

impl LeddaGpu {
    pub(crate) fn new(
        gpu: &GpuContext,
        params: &LeddaParams,
        w: usize,
        h: usize,
        work: &wgpu::Buffer,
        keys: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> Result<LeddaGpu, GpuError> {
        params
            .validate()
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        let d = &gpu.device;
        let pixels = w * h;
        let gamma = if params.locality.is_finite() {
            params.locality.clamp(0.0, 1.0)
        } else {
            1.0
        };
        let sigma_s = (params.sigma_spatial * w.max(h) as f64) as f32;
        let sigma_r = params.sigma_range as f32;
        let local = gamma > 0.0;
        let n = if local { pixels } else { 1 };
        let log_cone = storage(gpu, "ledda log cone", n)?;
        let log_rod = storage(gpu, "ledda log rod", n)?;
        let f_cone = storage(gpu, "ledda filtered cone", n)?;
        let f_rod = storage(gpu, "ledda filtered rod", n)?;
        let bilateral_p = BilateralPipelines::new(d);
        let filters = if local {
            let (ga, gb) = grid_buffers(
                gpu,
                Plan::new(w, h, sigma_s, sigma_r, LOG10_F32_SPAN).cells(),
            )?;
            let f = |src, dst, slot| {
                Bilateral::new(
                    d,
                    &bilateral_p,
                    FilterSpec {
                        w,
                        h,
                        sigma_s,
                        sigma_r,
                        max_span: LOG10_F32_SPAN,
                    },
                    FilterBuffers {
                        src,
                        dst,
                        grid_a: &ga,
                        grid_b: &gb,
                        keys,
                        slot,
                    },
                )
            };
            Some([f(&log_cone, &f_cone, 0)?, f(&log_rod, &f_rod, 2)?])
        } else {
            None
        };
        let ubuf = uniform(gpu, "ledda params", std::mem::size_of::<Params>() as u64);
        use Slot::*;
        let l = layout(
            d,
            "ledda",
            &[Read, Write, Write, Read, Read, Write, Uniform],
        );
        let group = bind_buffers(
            d,
            &l,
            "ledda",
            &[work, &log_cone, &log_rod, &f_cone, &f_rod, out, &ubuf],
        );
        let pl = pipeline_layout(d, &l);
        let m = module(d, "ledda.wgsl", SHADER);
        Ok(LeddaGpu {
            params: params.clone(),
            gamma,
            pixels: pixels as u32,
            uniform: ubuf,
            group,
            bilateral_p,
            filters,
            log_images: compute_pipeline(d, &pl, &m, "log_images"),
            respond: compute_pipeline(d, &pl, &m, "respond"),
        })
    }

    pub(crate) fn encode(
        &self,
        gpu: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        ctx: &FrameContext,
    ) {
        // Ledda::map's per-frame constants.
        let curve = LeddaCurve::new(&self.params);
        let gamma = self.gamma;
        let delta = ctx.stats.delta.clamp(f64::MIN_POSITIVE, 1.0);
        let mean_cone = sane_adaptation(ctx.stats.adapting);
        let mean_rod = sane_adaptation(
            ctx.stats
                .scotopic_adapting
                .unwrap_or(ctx.stats.adapting * d65_scotopic_ratio()),
        );
        let ws = eyelight_color::luminance::REC709_SCOTOPIC.map(|w| w as f32);
        let wy = luminance_weights();
        let p = Params {
            pixels: self.pixels,
            nan: f32::NAN.to_bits(),
            local_on: self.filters.is_some() as u32,
            _pad: 0,
            delta: delta as f32,
            offset_cone: (sane_adaptation(ctx.adaptation.cone).log10() - gamma * mean_cone.log10())
                as f32,
            offset_rod: (sane_adaptation(ctx.adaptation.rod).log10() - gamma * mean_rod.log10())
                as f32,
            gamma: gamma as f32,
            log_beta_cone: curve.beta_cone.log10() as f32,
            log_beta_rod: curve.beta_rod.log10() as f32,
            sigma_display: curve.sigma_display as f32,
            inv_white: (1.0 / curve.display_white) as f32,
            n: N as f32,
            alpha: ALPHA as f32,
            a_lo: ADAPTATION_RANGE.0.log10() as f32,
            a_hi: ADAPTATION_RANGE.1.log10() as f32,
            m_lo: MESOPIC_LOG_RANGE.0 as f32,
            m_hi: MESOPIC_LOG_RANGE.1 as f32,
            _pad1: [0.0; 2],
            wy: [wy[0], wy[1], wy[2], 0.0],
            ws: [ws[0], ws[1], ws[2], 0.0],
        };
        gpu.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&p));
        let (gx, gy) = crate::tonemap::grid(self.pixels);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("ledda"),
            timestamp_writes: None,
        });
        if let Some(filters) = &self.filters {
            pass.set_bind_group(0, &self.group, &[]);
            pass.set_pipeline(&self.log_images);
            pass.dispatch_workgroups(gx, gy, 1);
            for f in filters {
                f.encode(&self.bilateral_p, &mut pass);
            }
        }
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_pipeline(&self.respond);
        pass.dispatch_workgroups(gx, gy, 1);
    }
}
