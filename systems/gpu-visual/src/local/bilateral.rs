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
//! Determinism: the grid is filled without float atomics — one thread per
//! grid column (spatial cell) owns that column's range cells and adds the
//! pixels that reach it in the CPU's row-then-column order; the only atomics are integer maxima of order-preserving
//! keys for the frame's finite range (exact whatever the order).
//!
//! The frame-dependent part of the geometry (the range origin, cell and
//! depth) is computed on the device from that range, and the grid passes
//! are dispatched indirectly over the cells in use; the grid buffers are
//! sized once for the deepest grid the CPU could make at this frame size
//! for a source of a bounded span (log10 of f32 values: [`LOG10_F32_SPAN`];
//! never more than `MAX_GRID_CELLS` cells, 128 MiB per buffer).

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
    args_layout: wgpu::BindGroupLayout,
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
            &[Write, Write, Write, Write, Write, Write, Read, Uniform],
        );
        let args_layout = super::super::layout(d, "bilateral dispatch", &[Write]);
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("bilateral"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pl_geo = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("bilateral geometry"),
            bind_group_layouts: &[Some(&layout), Some(&args_layout)],
            immediate_size: 0,
        });
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bilateral.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let p = |e| compute_pipeline(d, &pl, &module, e);
        BilateralPipelines {
            range: p("range"),
            geometry: compute_pipeline(d, &pl_geo, &module, "geometry"),
            splat: p("splat"),
            blur_x: p("blur_x"),
            blur_y: p("blur_y"),
            blur_z: p("blur_z"),
            slice: p("slice"),
            exact: p("exact"),
            identity: p("identity"),
            layout,
            args_layout,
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
    /// The deepest grid a source of the given span can need (≤ max_depth).
    alloc_depth: usize,
    cell_s: f32,
}

impl Plan {
    /// The CPU's choices for a `w × h` image and σ_s, σ_r, for a source
    /// whose finite values span at most `max_span` (its units): the grid is
    /// allocated only as deep as such a span can make it, which changes
    /// nothing in the CPU's geometry.
    pub(crate) fn new(w: usize, h: usize, sigma_s: f32, sigma_r: f32, max_span: f32) -> Plan {
        let none = Plan {
            method: Method::Identity,
            gw: 0,
            gh: 0,
            max_depth: 0,
            alloc_depth: 0,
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
        // span/cell_r + 2 cells, the CPU's depth before any widening.
        let deepest = (max_span as f64 / (sigma_r / k) as f64).ceil() as usize + 3;
        Plan {
            method: Method::Grid,
            gw,
            gh,
            max_depth,
            alloc_depth: deepest.min(max_depth),
            cell_s,
        }
    }

    /// Grid cells of the deepest grid (0 without a grid).
    pub(crate) fn cells(&self) -> usize {
        if self.method == Method::Grid {
            self.gw * self.gh * self.alloc_depth
        } else {
            0
        }
    }
}

/// What a filter is: a `w × h` image, σ_s (pixels), σ_r (the source's
/// units) and the largest span of the source's finite values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FilterSpec {
    pub w: usize,
    pub h: usize,
    pub sigma_s: f32,
    pub sigma_r: f32,
    pub max_span: f32,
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

/// The largest span of `log10` of f32 values, denormals included
/// (`log10(f32::MAX) − log10(1e-45)` < 84): the sources of the operators'
/// filters are such logs.
pub(crate) const LOG10_F32_SPAN: f32 = 84.0;

/// One bilateral filter of a fixed `w × h` image with fixed σ_s, σ_r.
pub(crate) struct Bilateral {
    plan: Plan,
    w: u32,
    h: u32,
    args: wgpu::Buffer,
    group: wgpu::BindGroup,
    args_group: wgpu::BindGroup,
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
        spec: FilterSpec,
        b: FilterBuffers,
    ) -> Result<Bilateral, GpuError> {
        let FilterSpec {
            w,
            h,
            sigma_s,
            sigma_r,
            max_span,
        } = spec;
        let plan = Plan::new(w, h, sigma_s, sigma_r, max_span);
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
                b.src, b.dst, b.grid_a, b.grid_b, &geo, b.keys, &coef, &fixed,
            ],
        );
        let args_group = bind_buffers(d, &p.args_layout, "bilateral dispatch", &[&args]);
        Ok(Bilateral {
            plan,
            w: w as u32,
            h: h as u32,
            args,
            group,
            args_group,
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
                let (rx, ry) = crate::tonemap::grid(self.w * self.h);
                pass.set_pipeline(&p.range);
                pass.dispatch_workgroups(rx, ry, 1);
                pass.set_pipeline(&p.geometry);
                pass.set_bind_group(1, &self.args_group, &[]);
                pass.dispatch_workgroups(1, 1, 1);
                let columns = (self.plan.gw * self.plan.gh) as u32;
                let groups = columns.div_ceil(64);
                let x = groups.min(65535);
                pass.set_pipeline(&p.splat);
                pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
                for stage in [&p.blur_x, &p.blur_y, &p.blur_z] {
                    pass.set_pipeline(stage);
                    pass.dispatch_workgroups_indirect(&self.args, 0);
                }
                pass.set_pipeline(&p.slice);
                pass.dispatch_workgroups(gx, gy, 1);
            }
        }
    }
}
