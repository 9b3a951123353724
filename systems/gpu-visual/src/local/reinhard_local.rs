//! `reinhard-local` on the device (`reinhard_local.wgsl`): Reinhard et
//! al. 2002, "Photographic tone reproduction for digital images"
//! (SIGGRAPH), §3.2, as `eyelight_tonemap::reinhard_local` computes it —
//! scaled luminance `L = (a/L̄)·L_w`, the centre blurs `V1(s_i)` with
//! `σ = s_i/4` for the scales `ReinhardLocalParams::scale_set` gives
//! (default `s = 1.6^i`, `i = 0..8`; only `s_0..s_{n−1}` are blurred), the
//! first scale with `|V1_i − V1_{i+1}| > ε·(2^φ·a/s_i² + V1_i)` (ε = 0.05,
//! φ = 8), else `s_{n−1}`, and `L_d = L/(1 + V1(s_m))` in [0, 1].
//!
//! The blurs run one after the other into two alternating level buffers
//! (the selection needs only `V1_i` and `V1_{i+1}`), so memory is four
//! images of `w·h` f32 plus the recursive blur's scratch, whatever `n`.
//! The key `a` and the scale `a/L̄` come from the CPU's
//! `Reinhard::curve` at the frame's statistics and the adaptation state,
//! as the CPU operator takes them.

use bytemuck::{Pod, Zeroable};
use eyelight_tonemap::reinhard::{Reinhard, ReinhardParams, White};
use eyelight_tonemap::reinhard_local::ReinhardLocalParams;
use eyelight_tonemap::FrameContext;
use wgpu::util::DeviceExt;

use super::gaussian::{scratch_len, Blur, BlurBuffers, BlurPipelines};
use super::{luminance_weights, module, pipeline_layout, storage, uniform};
use crate::context::{GpuContext, GpuError};
use crate::{bind_buffers, compute_pipeline, layout, Slot};

/// The shader of the scale selection.
pub const SHADER: &str = include_str!("reinhard_local.wgsl");

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameParams {
    pixels: u32,
    _pad: u32,
    scale: f32,
    two_phi_a: f32,
    eps: f32,
    _pad1: f32,
    w: [f32; 3],
    _pad2: [f32; 3],
}

pub(crate) struct ReinhardLocalGpu {
    params: ReinhardLocalParams,
    pixels: u32,
    frame: wgpu::Buffer,
    blur: BlurPipelines,
    blurs: Vec<Blur>,
    /// Per scale `i`: V1 = level `i mod 2`, V2 = level `(i + 1) mod 2`, `s_i`.
    groups: Vec<wgpu::BindGroup>,
    luminance: wgpu::ComputePipeline,
    choose: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
}

impl ReinhardLocalGpu {
    pub(crate) fn new(
        gpu: &GpuContext,
        params: &ReinhardLocalParams,
        w: usize,
        h: usize,
        work: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> Result<ReinhardLocalGpu, GpuError> {
        let scales = params
            .scale_set()
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        let n = scales.len() - 1;
        let d = &gpu.device;
        let pixels = w * h;
        let lum = storage(gpu, "reinhard-local luminance", pixels)?;
        let levels = [
            storage(gpu, "reinhard-local level 0", pixels)?,
            storage(gpu, "reinhard-local level 1", pixels)?,
        ];
        let sel = storage(gpu, "reinhard-local chosen V1", pixels)?;
        let done = storage(gpu, "reinhard-local chosen", pixels)?;
        let tmp = storage(gpu, "reinhard-local blur pass", pixels)?;
        let scratch_n = scales[..n]
            .iter()
            .map(|&s| scratch_len(w, h, s / 4.0))
            .max()
            .unwrap_or(1);
        let scratch = storage(gpu, "reinhard-local blur lines", scratch_n)?;
        let blur = BlurPipelines::new(d);
        let blurs = (0..n)
            .map(|i| {
                Blur::new(
                    d,
                    &blur,
                    w,
                    h,
                    scales[i] / 4.0,
                    BlurBuffers {
                        src: &lum,
                        dst: &levels[i % 2],
                        tmp: &tmp,
                        scratch: &scratch,
                    },
                )
            })
            .collect();
        let frame = uniform(
            gpu,
            "reinhard-local frame",
            std::mem::size_of::<FrameParams>() as u64,
        );
        use Slot::*;
        let l = layout(
            d,
            "reinhard-local",
            &[
                Read, Write, Read, Read, Write, Write, Write, Uniform, Uniform,
            ],
        );
        let groups = (0..n)
            .map(|i| {
                let words: [u32; 4] = [scales[i].to_bits(), (i == 0) as u32, 0, 0];
                let scale = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("reinhard-local scale"),
                    contents: bytemuck::cast_slice(&words),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                bind_buffers(
                    d,
                    &l,
                    "reinhard-local",
                    &[
                        work,
                        &lum,
                        &levels[i % 2],
                        &levels[(i + 1) % 2],
                        &sel,
                        &done,
                        out,
                        &frame,
                        &scale,
                    ],
                )
            })
            .collect();
        let pl = pipeline_layout(d, &l);
        let m = module(d, "reinhard_local.wgsl", SHADER);
        Ok(ReinhardLocalGpu {
            params: params.clone(),
            pixels: pixels as u32,
            frame,
            blur,
            blurs,
            groups,
            luminance: compute_pipeline(d, &pl, &m, "luminance"),
            choose: compute_pipeline(d, &pl, &m, "choose"),
            finish: compute_pipeline(d, &pl, &m, "finish"),
        })
    }

    pub(crate) fn encode(
        &self,
        gpu: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        ctx: &FrameContext,
    ) {
        // The CPU operator's key and scale (ReinhardLocal::key_and_scale).
        let c = Reinhard::new(ReinhardParams {
            key: self.params.key,
            white: White::Infinite,
        })
        .curve(&ctx.stats, ctx.adaptation.cone);
        let p = FrameParams {
            pixels: self.pixels,
            _pad: 0,
            scale: c.scale as f32,
            two_phi_a: self.params.phi.exp2() * c.key as f32,
            eps: self.params.epsilon,
            _pad1: 0.0,
            w: luminance_weights(),
            _pad2: [0.0; 3],
        };
        gpu.queue
            .write_buffer(&self.frame, 0, bytemuck::bytes_of(&p));
        let (gx, gy) = crate::tonemap::grid(self.pixels);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("reinhard-local"),
            timestamp_writes: None,
        });
        let n = self.blurs.len();
        pass.set_bind_group(0, &self.groups[0], &[]);
        pass.set_pipeline(&self.luminance);
        pass.dispatch_workgroups(gx, gy, 1);
        self.blurs[0].encode(&self.blur, &mut pass);
        for i in 0..n {
            if i + 1 < n {
                self.blurs[i + 1].encode(&self.blur, &mut pass);
                pass.set_bind_group(0, &self.groups[i], &[]);
                pass.set_pipeline(&self.choose);
            } else {
                pass.set_bind_group(0, &self.groups[i], &[]);
                pass.set_pipeline(&self.finish);
            }
            pass.dispatch_workgroups(gx, gy, 1);
        }
    }
}
