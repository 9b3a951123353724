//! LPV injection on the GPU: texel records (reflective-shadow-map texels and camera surfels,
//! [`crate::rsm`]) into each cascade's light volume and geometry volume, the mirror of
//! `eyelight_lpv::inject_vpls` and `eyelight_lpv::inject_geometry` (the CPU specification;
//! `inject.wgsl` gives the rules).
//!
//! **Fixed point, no float atomics.** Each contribution is rounded to an integer number of
//! units and summed with i32 atomics, so a sum is the same bits in any order and a rerun on
//! any adapter gives the same volumes:
//!
//! * light volumes: one unit is `F / 2³⁰` cd, with `F = flux_bound / 2` and `flux_bound` the
//!   caller's bound on the total flux of the injected records per colour (lm). A cell's
//!   coefficient is at most `Σ Φ / π · √(π/3) ≈ 0.326 · Σ Φ` in magnitude, within the range
//!   `±2³¹` units `= ±flux_bound`; one record's rounding error is at most `F / 2³¹`
//!   (`2.3·10⁻¹⁰ · flux_bound`).
//! * geometry volumes: one unit is `2⁻²⁴` of the dimensionless blocking potential, range
//!   `±128` (a cell's `A/s²` summed over one view's surfels is a few at most).
//!
//! An add that leaves the i32 range is counted in [`InjectCounts::vpl_overflow`] /
//! [`InjectCounts::geometry_overflow`] (the frame report shows it); the sums are then wrong in
//! that cell, never silently clamped.
//!
//! **Views.** Each geometry batch is one view (a light's RSM, the camera): it is accumulated
//! alone and merged into the cascade's geometry volume by the largest-`a₀` rule, views in
//! batch order, so no surface counts twice.
//!
//! Tolerance against the CPU: the cell choice uses the specification's f32 expressions (a
//! device may fuse `p + n·s/2` into one rounding, which moves a record lying within an ulp of
//! a cell boundary); the sums differ from the CPU's f32 sums in texel order by the rounding
//! of each term and the CPU's own accumulation error (`tests/inject.rs` states the bound).

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{compute_pipeline, layouts, shader, storage_entry, uniform_entry};
use crate::lpv::LpvPropagationPass;
use bytemuck::{Pod, Zeroable};
use eyelight_lpv::Cascade;

pub mod samples;

/// The injection shader.
pub const INJECT_SHADER: &str = include_str!("inject.wgsl");

/// Most cascades the injection handles (the volumes' own limit, [`crate::lpv::MAX_CASCADES`]).
pub use crate::lpv::MAX_CASCADES;
/// Most batches (texel ranges) per frame.
pub const MAX_BATCHES: usize = 32;
/// Units per blocking-potential unit in the geometry accumulators.
pub const GEOMETRY_SCALE: f32 = 16_777_216.0;
/// `2³⁰`: units of the light-volume accumulators per `flux_bound / 2`.
pub const VPL_UNITS: f32 = 1_073_741_824.0;

const COUNTERS: usize = 32;
const GROUP: u32 = 64;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    info: [u32; 4],
    scales: [f32; 4],
    camera: [f32; 4],
    cascades: [[f32; 4]; MAX_CASCADES],
}

/// One range of texel records to inject.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Batch {
    /// Index of the record buffer in the binding's sources.
    pub source: usize,
    /// First record and record count.
    pub first: u32,
    pub count: u32,
    /// Inject the records as VPLs.
    pub vpls: bool,
    /// Inject the records as one geometry view.
    pub geometry: bool,
}

/// What an injection did (from the device's counters).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct InjectCounts {
    /// VPLs injected per cascade, finest first.
    pub vpls: Vec<u32>,
    /// Records rejected as VPLs (empty texels, invalid fields).
    pub vpl_rejected: u32,
    /// Valid VPLs outside every cascade's interior.
    pub vpl_outside: u32,
    /// Light-volume fixed-point overflows (0 unless `flux_bound` was too small).
    pub vpl_overflow: u32,
    /// Surfels injected per cascade.
    pub surfels: Vec<u32>,
    /// Surfels rejected, summed over cascades (as the CPU counts them per cascade).
    pub surfel_rejected: u32,
    /// Surfels outside each cascade's geometry volume.
    pub surfel_outside: Vec<u32>,
    /// Geometry-volume fixed-point overflows.
    pub geometry_overflow: u32,
}

/// The injection pass for cascades of one resolution and count.
pub struct LpvInjectPass {
    n: u32,
    cascades: usize,
    frame: wgpu::Buffer,
    counters: wgpu::Buffer,
    readback: wgpu::Buffer,
    vpl_acc: wgpu::Buffer,
    gv_acc: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    inject_vpls: wgpu::ComputePipeline,
    resolve_vpls: wgpu::ComputePipeline,
    inject_geometry: wgpu::ComputePipeline,
    merge_geometry: wgpu::ComputePipeline,
    batch_params: Vec<wgpu::Buffer>,
    cascade_params: Vec<wgpu::Buffer>,
}

/// Bind groups tying record buffers and a propagation pass to an [`LpvInjectPass`].
pub struct InjectBinding {
    /// Per source, per batch slot: (VPL group, geometry group).
    batches: Vec<Vec<(wgpu::BindGroup, wgpu::BindGroup)>>,
    /// Per cascade: (resolve group, merge group).
    cascades: Vec<(wgpu::BindGroup, wgpu::BindGroup)>,
    /// The propagation pass's geometry buffers (cleared before each injection).
    geometry: Vec<wgpu::Buffer>,
}

impl LpvInjectPass {
    /// Accumulators and pipelines for `cascades` cascades of `n³` cells.
    pub fn new(ctx: &GpuContext, n: u32, cascades: usize) -> Result<LpvInjectPass, GpuError> {
        let limit = ctx.device.limits().max_storage_buffer_binding_size;
        let vpl_bytes = 12 * (n as u64).pow(3) * 4 * cascades as u64;
        if n == 0
            || n > crate::lpv::MAX_RESOLUTION
            || cascades == 0
            || cascades > MAX_CASCADES
            || vpl_bytes > limit
        {
            return Err(GpuError::Unsupported(format!(
                "LPV injection into {cascades} cascades of {n}³ cells (1..={MAX_CASCADES} \
                 cascades of 1..={} cells per axis within the storage-binding limit)",
                crate::lpv::MAX_RESOLUTION
            )));
        }
        let gv_bytes = 4 * (n as u64 + 1).pow(3) * 4 * cascades as u64;
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            use wgpu::ShaderStages as S;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let (layout, pipeline_layout) = layouts(
                d,
                "lpv inject",
                &[
                    uniform_entry(0, S::COMPUTE),
                    uniform_entry(1, S::COMPUTE),
                    storage_entry(2, S::COMPUTE, true),
                    storage_entry(3, S::COMPUTE, false),
                    storage_entry(4, S::COMPUTE, false),
                    storage_entry(5, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "inject/inject.wgsl", INJECT_SHADER);
            let pipe = |e| compute_pipeline(d, e, &pipeline_layout, &module, e);
            let params = || buf("lpv inject batch", 16, U::UNIFORM | U::COPY_DST);
            let cascade_params: Vec<wgpu::Buffer> = (0..cascades)
                .map(|k| {
                    let b = params();
                    ctx.queue
                        .write_buffer(&b, 0, bytemuck::cast_slice(&[0u32, 0, k as u32, 0]));
                    b
                })
                .collect();
            // A fresh buffer is zero (wgpu clears new buffers): the accumulators start empty
            // and every resolve / merge leaves them empty again.
            LpvInjectPass {
                n,
                cascades,
                frame: buf(
                    "lpv inject frame",
                    std::mem::size_of::<FrameUniform>() as u64,
                    U::UNIFORM | U::COPY_DST,
                ),
                counters: buf(
                    "lpv inject counters",
                    COUNTERS as u64 * 4,
                    U::STORAGE | U::COPY_SRC | U::COPY_DST,
                ),
                readback: buf(
                    "lpv inject counters readback",
                    COUNTERS as u64 * 4,
                    U::MAP_READ | U::COPY_DST,
                ),
                vpl_acc: buf("lpv vpl accumulator", vpl_bytes, U::STORAGE),
                gv_acc: buf("lpv geometry accumulator", gv_bytes, U::STORAGE),
                inject_vpls: pipe("inject_vpls"),
                resolve_vpls: pipe("resolve_vpls"),
                inject_geometry: pipe("inject_geometry"),
                merge_geometry: pipe("merge_geometry"),
                layout,
                batch_params: (0..MAX_BATCHES).map(|_| params()).collect(),
                cascade_params,
            }
        })
    }

    /// Bind groups for the record buffers `sources` and the propagation pass `lpv` (its
    /// injected and geometry buffers receive the results). Errors when `lpv`'s cascades do
    /// not match this pass.
    pub fn bind(
        &self,
        ctx: &GpuContext,
        sources: &[&wgpu::Buffer],
        lpv: &LpvPropagationPass,
    ) -> Result<InjectBinding, GpuError> {
        let res = lpv.resolutions();
        if res.len() != self.cascades || res.iter().any(|&r| r != self.n) {
            return Err(GpuError::Unsupported(format!(
                "LPV injection for {} cascades of {}³ bound to a propagation pass of {res:?}",
                self.cascades, self.n
            )));
        }
        let d = &ctx.device;
        let group = |params: &wgpu::Buffer,
                     records: &wgpu::Buffer,
                     acc: &wgpu::Buffer,
                     out: &wgpu::Buffer| {
            crate::direct::pipeline::buffer_group(
                d,
                "lpv inject",
                &self.layout,
                &[params, &self.frame, records, acc, &self.counters, out],
            )
        };
        let any_out = lpv.injected_buffer(0).expect("checked above");
        let batches = sources
            .iter()
            .map(|src| {
                self.batch_params
                    .iter()
                    .map(|p| {
                        (
                            group(p, src, &self.vpl_acc, any_out),
                            group(p, src, &self.gv_acc, any_out),
                        )
                    })
                    .collect()
            })
            .collect();
        let first = sources.first().copied().unwrap_or(any_out);
        let cascades = (0..self.cascades)
            .map(|k| {
                let p = &self.cascade_params[k];
                (
                    group(
                        p,
                        first,
                        &self.vpl_acc,
                        lpv.injected_buffer(k).expect("k < count"),
                    ),
                    group(
                        p,
                        first,
                        &self.gv_acc,
                        lpv.geometry_buffer(k).expect("k < count"),
                    ),
                )
            })
            .collect();
        let geometry = (0..self.cascades)
            .map(|k| lpv.geometry_buffer(k).expect("k < count").clone())
            .collect();
        Ok(InjectBinding {
            batches,
            cascades,
            geometry,
        })
    }

    /// Records the injection of `batches` into `enc`: every VPL batch into the light volumes,
    /// every geometry batch as one view into the geometry volumes, both written to the bound
    /// propagation pass (its previous injected volumes and geometry are replaced; with no
    /// geometry batch the geometry volumes are cleared). `flux_bound` (lm, > 0) bounds the
    /// total flux per colour of the VPL records (module documentation). Errors on a cascade
    /// set that does not match, too many batches, a batch naming a missing source, or a bad
    /// bound.
    pub fn encode(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        binding: &InjectBinding,
        cascades: &[Cascade],
        batches: &[Batch],
        flux_bound: f32,
    ) -> Result<(), GpuError> {
        if cascades.len() != self.cascades || cascades.iter().any(|c| c.resolution != self.n) {
            return Err(GpuError::Unsupported(format!(
                "LPV injection for {} cascades of {}³ given {} cascades",
                self.cascades,
                self.n,
                cascades.len()
            )));
        }
        if batches.len() > MAX_BATCHES {
            return Err(GpuError::Unsupported(format!(
                "{} injection batches (at most {MAX_BATCHES})",
                batches.len()
            )));
        }
        if let Some(b) = batches.iter().find(|b| b.source >= binding.batches.len()) {
            return Err(GpuError::Unsupported(format!(
                "an injection batch names record buffer {} of {}",
                b.source,
                binding.batches.len()
            )));
        }
        if !(flux_bound.is_finite() && flux_bound > 0.0) {
            return Err(GpuError::Unsupported(format!(
                "an injection flux bound of {flux_bound} lm (finite and > 0 needed)"
            )));
        }
        let mut frame = FrameUniform {
            info: [self.n, self.cascades as u32, 0, 0],
            scales: [
                cascades[0].blend_cells,
                VPL_UNITS / (0.5 * flux_bound),
                GEOMETRY_SCALE,
                0.0,
            ],
            camera: cascades[0].camera.extend(0.0).to_array(),
            cascades: [[0.0; 4]; MAX_CASCADES],
        };
        for (k, c) in cascades.iter().enumerate() {
            let o = c.origin_cell.as_vec3();
            frame.cascades[k] = [o.x, o.y, o.z, c.cell_size];
        }
        ctx.queue
            .write_buffer(&self.frame, 0, bytemuck::bytes_of(&frame));
        for (b, p) in batches.iter().zip(&self.batch_params) {
            ctx.queue
                .write_buffer(p, 0, bytemuck::cast_slice(&[b.first, b.count, 0, 0]));
        }
        enc.clear_buffer(&self.counters, 0, None);
        let n3 = self.n.pow(3);
        let m3 = (self.n + 1).pow(3);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv inject"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.inject_vpls);
        for (s, b) in batches.iter().enumerate() {
            if b.vpls && b.count > 0 {
                pass.set_bind_group(0, &binding.batches[b.source][s].0, &[]);
                pass.dispatch_workgroups(b.count.div_ceil(GROUP), 1, 1);
            }
        }
        pass.set_pipeline(&self.resolve_vpls);
        for (resolve, _) in &binding.cascades {
            pass.set_bind_group(0, resolve, &[]);
            pass.dispatch_workgroups((12 * n3).div_ceil(GROUP), 1, 1);
        }
        drop(pass);
        // The merged geometry volumes start empty; a view replaces a cell only where its a₀
        // is larger.
        for gv in &binding.geometry {
            enc.clear_buffer(gv, 0, None);
        }
        self.encode_geometry(enc, binding, batches, m3);
        Ok(())
    }

    fn encode_geometry(
        &self,
        enc: &mut wgpu::CommandEncoder,
        binding: &InjectBinding,
        batches: &[Batch],
        m3: u32,
    ) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv inject geometry"),
            timestamp_writes: None,
        });
        for (s, b) in batches.iter().enumerate() {
            if !b.geometry {
                continue;
            }
            pass.set_pipeline(&self.inject_geometry);
            if b.count > 0 {
                pass.set_bind_group(0, &binding.batches[b.source][s].1, &[]);
                pass.dispatch_workgroups(b.count.div_ceil(GROUP), 1, 1);
            }
            pass.set_pipeline(&self.merge_geometry);
            for (_, merge) in &binding.cascades {
                pass.set_bind_group(0, merge, &[]);
                pass.dispatch_workgroups(m3.div_ceil(GROUP), 1, 1);
            }
        }
    }

    /// Records the copy of the counters for [`Self::read_counts`] (after [`Self::encode`]).
    pub fn encode_counts_copy(&self, enc: &mut wgpu::CommandEncoder) {
        enc.copy_buffer_to_buffer(&self.counters, 0, &self.readback, 0, COUNTERS as u64 * 4);
    }

    /// Reads the counters copied by [`Self::encode_counts_copy`] (waits for the GPU).
    pub fn read_counts(&self, ctx: &GpuContext) -> Result<InjectCounts, GpuError> {
        let bytes = ctx.read_mapped(&self.readback, COUNTERS as u64 * 4)?;
        let c: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
        let k = self.cascades;
        Ok(InjectCounts {
            vpls: c[0..k].to_vec(),
            vpl_rejected: c[8],
            vpl_outside: c[9],
            vpl_overflow: c[10],
            surfels: c[11..11 + k].to_vec(),
            surfel_rejected: c[19],
            surfel_outside: c[20..20 + k].to_vec(),
            geometry_overflow: c[28],
        })
    }
}
