//! The bilateral filter of `eyelight_image::filter::bilateral` on the
//! device (`bilateral.wgsl`): the exact filter below σ_s = 2 px
//! (`EXACT_BELOW_SIGMA_S`), else the bilateral grid (Chen, Paris & Durand
//! 2007, "Real-time edge-aware image processing with the bilateral grid",
//! SIGGRAPH) with the CPU's cells (σ/2 on each axis, the spatial cell
//! widened for very large frames, the range cell widened beyond
//! `MAX_RANGE_CELLS` or the cell budget), kernels, border rule (weights
//! renormalised over what exists) and holes (non-finite samples have no
//! weight; their own output is the spatial average around them).
//!
//! Determinism: the grid is filled by a gather (one thread per cell sums
//! the pixels that reach it, in the CPU's row-then-column order), not by
//! float atomics; the only atomics are integer maxima of order-preserving
//! keys for the frame's finite range (exact whatever the order).
//!
//! The frame-dependent part of the geometry (the range origin, cell and
//! depth) is computed on the device from that range, and the grid passes
//! are dispatched indirectly over the cells in use; the grid buffers are
//! sized once for the deepest grid the CPU would make at this frame size
//! (at most `MAX_GRID_CELLS` cells, 128 MiB per buffer).

use eyelight_image::filter::bilateral::{
    gaussian_kernel, DEFAULT_SAMPLES_PER_SIGMA, EXACT_BELOW_SIGMA_S, MAX_GRID_CELLS,
    MAX_RANGE_CELLS,
};
use wgpu::util::DeviceExt;

use super::super::{bind_buffers, compute_pipeline, layout, Slot};
use crate::context::GpuError;

/// The shader of the bilateral passes.
pub const SHADER: &str = include_str!("bilateral.wgsl");

/// Floats of the range kernel the geometry pass may write (radius ≤ 7).
const GEO_WORDS: u64 = 8 + 16;

/// The bilateral pipelines, shared by the filters of an operator.
pub(crate) struct BilateralPipelines {
    layout: wgpu::BindGroupLayout,
    range: wgpu::ComputePipeline,
    geometry: wgpu::ComputePipeline,
    splat: wgpu::ComputePipeline,
    blur_x: wgpu::ComputePipeline,
    blur_y: wgpu::ComputePipeline,
    blur_z: wgpu::ComputePipeline,
    slice: wgpu::ComputePipeline,
    exact: wgpu::ComputePipeline,
    identity: wgpu::ComputePipeline,
}

impl BilateralPipelines {
    pub(crate) fn new(d: &wgpu::Device) -> BilateralPipelines {
        use Slot::*;
        let layout = layout(
            d,
            "bilateral",
            &[Write, Write, Write, Write, Write, Write, Write, Read, Uniform],
        );
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("bilateral"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bilateral.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let p = |e| compute_pipeline(d, &pl, &module, e);
        BilateralPipelines {
            range: p("range"),
            geometry: p("geometry"),
            splat: p("splat"),
            blur_x: p("blur_x"),
            blur_y: p("blur_y"),
            blur_z: p("blur_z"),
            slice: p("slice"),
            exact: p("exact"),
            identity: p("identity"),
            layout,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    Identity,
    Exact,
    Grid,
}

/// The frame-size-dependent geometry of `BilateralGrid::filter` (the range
/// part is the device's, per frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plan {
    method: Method,
    gw: usize,
    gh: usize,
    max_depth: usize,
    cell_s: f32,
}

impl Plan {
    /// The CPU's choices for a `w × h` image and σ_s, σ_r.
    pub(crate) fn new(w: usize, h: usize, sigma_s: f32, sigma_r: f32) -> Plan {
        let none = Plan {
            method: Method::Identity,
            gw: 0,
            gh: 0,
            max_depth: 0,
            cell_s: 1.0,
        };
        if !(sigma_s.is_finite() && sigma_s > 0.0 && sigma_r.is_finite() && sigma_r > 0.0) {
            return none;
        }
        if sigma_s < EXACT_BELOW_SIGMA_S {
            return Plan {
                method: Method::Exact,
                ..none
            };
        }
        let k = DEFAULT_SAMPLES_PER_SIGMA;
        let min_cell = ((w * h) as f64 * 3.0 / MAX_GRID_CELLS as f64).sqrt() as f32;
        let cell_s = (sigma_s / k).max(min_cell);
        let gw = ((w - 1) as f32 / cell_s) as usize + 2;
        let gh = ((h - 1) as f32 / cell_s) as usize + 2;
        let max_depth = (MAX_GRID_CELLS / (gw * gh)).clamp(3, MAX_RANGE_CELLS);
        Plan {
            method: Method::Grid,
            gw,
            gh,
            max_depth,
            cell_s,
        }
    }

    /// Grid cells of the deepest grid (0 without a grid).
    pub(crate) fn cells(&self) -> usize {
        if self.method == Method::Grid {
            self.gw * self.gh * self.max_depth
        } else {
            0
        }
    }
}

/// The buffers of a filter: source and destination (`w·h` f32), the two
/// grid buffers (`2·cells` f32 each, shared by the filters of an operator,
/// used one after the other), the min/max keys (8 u32, shared; cleared
/// by the caller each frame) and which pair of them this filter uses.
pub(crate) struct FilterBuffers<'a> {
    pub src: &'a wgpu::Buffer,
    pub dst: &'a wgpu::Buffer,
    pub grid_a: &'a wgpu::Buffer,
    pub grid_b: &'a wgpu::Buffer,
    pub keys: &'a wgpu::Buffer,
    pub slot: u32,
}

/// One bilateral filter of a fixed `w × h` image with fixed σ_s, σ_r.
pub(crate) struct Bilateral {
    plan: Plan,
    w: u32,
    h: u32,
    args: wgpu::Buffer,
    group: wgpu::BindGroup,
}

/// A device buffer of `bytes` (at least 16) with `usage`.
pub(crate) fn buffer(
    d: &wgpu::Device,
    label: &str,
    bytes: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    d.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16).next_multiple_of(4),
        usage,
        mapped_at_creation: false,
    })
}

impl Bilateral {
    pub(crate) fn new(
        d: &wgpu::Device,
        p: &BilateralPipelines,
        w: usize,
        h: usize,
        sigma_s: f32,
        sigma_r: f32,
        b: FilterBuffers,
    ) -> Result<Bilateral, GpuError> {
        let plan = Plan::new(w, h, sigma_s, sigma_r);
        let k = DEFAULT_SAMPLES_PER_SIGMA;
        let mut coef = Vec::new();
        let mut ks = 0usize;
        match plan.method {
            Method::Identity => coef.push(0.0),
            Method::Exact => {
                // bilateral_exact's window and spatial weights.
                let r = (3.0 * sigma_s).ceil() as usize;
                let inv_s = 1.0 / (2.0 * sigma_s as f64 * sigma_s as f64);
                coef.extend((0..=r).map(|t| (-((t * t) as f64) * inv_s).exp() as f32));
                ks = r;
            }
            Method::Grid => {
                let grid_sigma = |k: f32| (k * k - 1.0 / 3.0).max(0.25).sqrt();
                gaussian_kernel(grid_sigma(sigma_s / plan.cell_s), &mut coef);
                ks = coef.len() / 2;
            }
        }
        if plan.method == Method::Exact && (2 * ks + 1).pow(2) > 1 << 16 {
            return Err(GpuError::Unsupported(format!(
                "a bilateral window of {ks} px radius"
            )));
        }
        let coef = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bilateral coefficients"),
            contents: bytemuck::cast_slice(&coef),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let inv_r = (1.0 / (2.0 * sigma_r as f64 * sigma_r as f64)) as f32;
        let words: [u32; 12] = [
            w as u32,
            h as u32,
            plan.gw as u32,
            plan.gh as u32,
            plan.max_depth as u32,
            ks as u32,
            match plan.method {
                Method::Grid => 0,
                Method::Exact => 1,
                Method::Identity => 2,
            },
            b.slot,
            plan.cell_s.to_bits(),
            sigma_r.to_bits(),
            k.to_bits(),
            inv_r.to_bits(),
        ];
        let fixed = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bilateral fixed"),
            contents: bytemuck::cast_slice(&words),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        use wgpu::BufferUsages as U;
        let geo = buffer(d, "bilateral geometry", GEO_WORDS * 4, U::STORAGE);
        let args = buffer(d, "bilateral dispatch", 12, U::STORAGE | U::INDIRECT);
        let group = bind_buffers(
            d,
            &p.layout,
            "bilateral",
            &[
                b.src, b.dst, b.grid_a, b.grid_b, &geo, b.keys, &args, &coef, &fixed,
            ],
        );
        Ok(Bilateral {
            plan,
            w: w as u32,
            h: h as u32,
            args,
            group,
        })
    }

    /// Records the filter (its min/max keys cleared beforehand).
    pub(crate) fn encode(&self, p: &BilateralPipelines, pass: &mut wgpu::ComputePass) {
        pass.set_bind_group(0, &self.group, &[]);
        let (gx, gy) = (self.w.div_ceil(16), self.h.div_ceil(16));
        match self.plan.method {
            Method::Identity => {
                pass.set_pipeline(&p.identity);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            Method::Exact => {
                pass.set_pipeline(&p.exact);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            Method::Grid => {
                let (rx, ry) = crate::visual::tonemap::grid(self.w * self.h);
                pass.set_pipeline(&p.range);
                pass.dispatch_workgroups(rx, ry, 1);
                pass.set_pipeline(&p.geometry);
                pass.dispatch_workgroups(1, 1, 1);
                for stage in [&p.splat, &p.blur_x, &p.blur_y, &p.blur_z] {
                    pass.set_pipeline(stage);
                    pass.dispatch_workgroups_indirect(&self.args, 0);
                }
                pass.set_pipeline(&p.slice);
                pass.dispatch_workgroups(gx, gy, 1);
            }
        }
    }
}
