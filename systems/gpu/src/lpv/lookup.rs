//! The indirect lookup and HDR composition on the GPU (`lookup.wgsl`), the mirror of
//! `eyelight_lpv::lookup`: per pixel of the camera G-buffer, the indirect irradiance `E` from
//! the propagated cascades, and the reflected luminance `ρ·E/π` (cd/m²) added to the direct
//! frame and kept alone in [`LpvLookupPass::indirect`].
//!
//! The cascades' accumulators are copied into one buffer each time they change (the
//! propagation writes them packed: one `vec4` per cascade, cell and colour, so a trilinear
//! corner is three 16-byte loads instead of twelve scalar ones from planes `N³` apart). Tolerance against the CPU: the same f32 expressions in the same order; a
//! device may fuse multiply-adds, so values agree to a few ulps of the largest term
//! (`tests/gi.rs` states the bound). [`LpvLookupPass::encode_compose_half`] looks up a
//! quarter of the pixels and upsamples by the G-buffer (off by default; docs/gpu-speed.md).

use super::LpvPropagationPass;
use super::MAX_CASCADES;
use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{
    compute_pipeline, layouts, shader, storage_entry, texture_entry, texture_entry_dim,
    uniform_entry,
};
use crate::direct::DirectRenderer;
use bytemuck::{Pod, Zeroable};
use eyelight_lpv::{Cascade, LookupOptions};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

/// The lookup shader (with the G-buffer position reconstruction, `direct::POSITION_SHADER`).
pub const LOOKUP_SHADER: &str = concat!(
    include_str!("lookup.wgsl"),
    include_str!("../direct/position.wgsl")
);

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct GridUniform {
    info: [u32; 4],
    blend: [f32; 4],
    cascades: [[f32; 4]; MAX_CASCADES],
    active: [u32; 4],
}

/// The lookup and composition pass for cascades of one resolution and count.
pub struct LpvLookupPass {
    n: u32,
    count: usize,
    grid: wgpu::Buffer,
    volumes: wgpu::Buffer,
    points_layout: wgpu::BindGroupLayout,
    points_pipeline: wgpu::ComputePipeline,
    compose_layout: wgpu::BindGroupLayout,
    compose_pipeline: wgpu::ComputePipeline,
    indirect: wgpu::Buffer,
    size: (u32, u32),
    /// Bit k: cascade k is looked up (set by [`Self::encode_volumes_active`]).
    active: AtomicU32,
    /// The half-resolution lookup's texture and pipelines, made on first use.
    half: OnceLock<Half>,
    /// A copy of the finest cascade's geometry volume (`4·(N+1)³` f32), for the visibility of
    /// the corner cells (`lookup.wgsl`, `eyelight_lpv::visibility`).
    gv0: wgpu::Buffer,
    /// 1: the copy holds geometry and the visibility is on (set by
    /// [`Self::encode_volumes_active`]).
    occlusion: AtomicU32,
}

/// The half-resolution lookup (`lookup_half`, `compose_half` in `lookup.wgsl`): the
/// irradiance at the pixels (2i, 2j) in a `⌈w/2⌉ × ⌈h/2⌉` texture, written by the first
/// pipeline, read by the second.
struct Half {
    write: wgpu::BindGroup,
    read: wgpu::BindGroup,
    lookup: wgpu::ComputePipeline,
    compose: wgpu::ComputePipeline,
}

impl LpvLookupPass {
    /// Buffers and pipelines for `count` cascades of `n³` cells and `width × height` frames.
    pub fn new(
        ctx: &GpuContext,
        n: u32,
        count: usize,
        width: u32,
        height: u32,
    ) -> Result<LpvLookupPass, GpuError> {
        let bytes = 12 * (n as u64).pow(3) * 4 * count as u64;
        if n < 2
            || count == 0
            || count > MAX_CASCADES
            || bytes > ctx.device.limits().max_storage_buffer_binding_size
        {
            return Err(GpuError::Unsupported(format!(
                "an LPV lookup over {count} cascades of {n}³ cells (2..=128 cells per axis, \
                 1..={MAX_CASCADES} cascades, within the storage-binding limit)"
            )));
        }
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            use wgpu::ShaderStages as S;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let module = shader(d, "lpv/lookup.wgsl", LOOKUP_SHADER);
            let (points_layout, pl) = layouts(
                d,
                "lpv lookup points",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    storage_entry(2, S::COMPUTE, true),
                    storage_entry(3, S::COMPUTE, false),
                    storage_entry(12, S::COMPUTE, true),
                ],
            );
            let float = wgpu::TextureSampleType::Float { filterable: false };
            let (compose_layout, cl) = layouts(
                d,
                "lpv compose",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    uniform_entry(4, S::COMPUTE),
                    texture_entry(5, wgpu::TextureSampleType::Depth),
                    texture_entry(6, float),
                    texture_entry(7, float),
                    texture_entry(8, wgpu::TextureSampleType::Uint),
                    storage_entry(9, S::COMPUTE, false),
                    storage_entry(10, S::COMPUTE, false),
                    storage_entry(11, S::COMPUTE, false),
                    storage_entry(12, S::COMPUTE, true),
                ],
            );
            LpvLookupPass {
                active: AtomicU32::new((1u32 << count) - 1),
                half: OnceLock::new(),
                gv0: buf(
                    "lpv lookup geometry volume",
                    16 * (n as u64 + 1).pow(3),
                    U::STORAGE | U::COPY_DST,
                ),
                occlusion: AtomicU32::new(0),
                n,
                count,
                grid: buf(
                    "lpv lookup grid",
                    std::mem::size_of::<GridUniform>() as u64,
                    U::UNIFORM | U::COPY_DST,
                ),
                volumes: buf("lpv lookup volumes", bytes, U::STORAGE | U::COPY_DST),
                points_pipeline: compute_pipeline(d, "lpv lookup", &pl, &module, "lookup_points"),
                compose_pipeline: compute_pipeline(d, "lpv compose", &cl, &module, "compose"),
                points_layout,
                compose_layout,
                indirect: buf(
                    "lpv indirect",
                    width as u64 * height as u64 * 12,
                    U::STORAGE | U::COPY_SRC | U::COPY_DST,
                ),
                size: (width, height),
            }
        })
    }

    /// Records the copy of `lpv`'s (packed) accumulators into the lookup's volume buffer and writes the
    /// grid of `cascades` (call after each propagation, or when the cascades move).
    pub fn encode_volumes(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        lpv: &LpvPropagationPass,
        cascades: &[Cascade],
        options: &LookupOptions,
    ) -> Result<(), GpuError> {
        self.encode_volumes_active(ctx, enc, lpv, cascades, options, None)
    }

    /// As [`Self::encode_volumes`], the lookups from now on sampling only the cascades marked
    /// in `active` (all when `None`): exact for a cascade nothing was injected into (its
    /// volume is zero, so it adds `w·max(0, 0) = 0`), as
    /// [`LpvPropagationPass::encode_active`] leaves it. Saves a third of the lookup per
    /// empty cascade of three. Errors when `active` has the wrong length.
    pub fn encode_volumes_active(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        lpv: &LpvPropagationPass,
        cascades: &[Cascade],
        options: &LookupOptions,
        active: Option<&[bool]>,
    ) -> Result<(), GpuError> {
        if active.is_some_and(|a| a.len() != self.count) {
            return Err(GpuError::Unsupported(format!(
                "an activity mask of {} cascades for a lookup of {}",
                active.map_or(0, |a| a.len()),
                self.count
            )));
        }
        let on = |k: usize| active.is_none_or(|a| a[k]);
        let mask = (0..self.count)
            .filter(|&k| on(k))
            .fold(0, |m, k| m | 1 << k);
        self.active.store(mask, Ordering::Relaxed);
        let occlusion = options.occlusion && lpv.has_geometry(0);
        self.occlusion.store(occlusion as u32, Ordering::Relaxed);
        if occlusion {
            let gv = lpv.geometry_buffer(0).ok_or_else(|| {
                GpuError::Unsupported("the propagation pass has no cascade 0".into())
            })?;
            if gv.size() != self.gv0.size() {
                return Err(GpuError::Unsupported(format!(
                    "a geometry volume of {} bytes for a lookup of {}",
                    gv.size(),
                    self.gv0.size()
                )));
            }
            enc.copy_buffer_to_buffer(gv, 0, &self.gv0, 0, self.gv0.size());
        }
        self.write_grid(ctx, cascades, options, 0)?;
        let len = 12 * (self.n as u64).pow(3) * 4;
        for k in 0..self.count {
            let acc = lpv.accumulator(k).ok_or_else(|| {
                GpuError::Unsupported(format!("the propagation pass has no cascade {k}"))
            })?;
            if acc.size() != len {
                return Err(GpuError::Unsupported(format!(
                    "propagation cascade {k} holds {} bytes, the lookup expects {len}",
                    acc.size()
                )));
            }
            if on(k) {
                enc.copy_buffer_to_buffer(acc, 0, &self.volumes, k as u64 * len, len);
            }
        }
        Ok(())
    }

    fn write_grid(
        &self,
        ctx: &GpuContext,
        cascades: &[Cascade],
        options: &LookupOptions,
        points: u32,
    ) -> Result<(), GpuError> {
        if cascades.len() != self.count || cascades.iter().any(|c| c.resolution != self.n) {
            return Err(GpuError::Unsupported(format!(
                "an LPV lookup over {} cascades of {}³ given {} cascades",
                self.count,
                self.n,
                cascades.len()
            )));
        }
        let mut g = GridUniform {
            info: [self.n, self.count as u32, options.dampen as u32, points],
            blend: [
                cascades[0].blend_cells,
                cascades[0].camera.x,
                cascades[0].camera.y,
                cascades[0].camera.z,
            ],
            cascades: [[0.0; 4]; MAX_CASCADES],
            active: [
                self.active.load(Ordering::Relaxed),
                self.occlusion.load(Ordering::Relaxed) & options.occlusion as u32,
                0,
                0,
            ],
        };
        for (k, c) in cascades.iter().enumerate() {
            let o = c.origin_cell.as_vec3();
            g.cascades[k] = [o.x, o.y, o.z, c.cell_size];
        }
        ctx.queue
            .write_buffer(&self.grid, 0, bytemuck::bytes_of(&g));
        Ok(())
    }

    /// Looks up the irradiance (lx per colour) at `points` `(p, n)` from the volumes last
    /// copied by [`Self::encode_volumes`] (submitted first): the GPU counterpart of
    /// `eyelight_lpv::indirect_irradiance`, for tests. Writes the grid, so encode the volumes
    /// again before composing a frame with other cascades.
    pub fn lookup_points(
        &self,
        ctx: &GpuContext,
        cascades: &[Cascade],
        options: &LookupOptions,
        points: &[([f32; 3], [f32; 3])],
    ) -> Result<Vec<[f32; 3]>, GpuError> {
        if points.is_empty() {
            return Ok(Vec::new());
        }
        self.write_grid(ctx, cascades, options, points.len() as u32)?;
        let d = &ctx.device;
        let data: Vec<[f32; 4]> = points
            .iter()
            .flat_map(|(p, n)| [[p[0], p[1], p[2], 0.0], [n[0], n[1], n[2], 0.0]])
            .collect();
        let input = wgpu::util::DeviceExt::create_buffer_init(
            d,
            &wgpu::util::BufferInitDescriptor {
                label: Some("lookup points"),
                contents: bytemuck::cast_slice(&data),
                usage: wgpu::BufferUsages::STORAGE,
            },
        );
        let nan = vec![f32::NAN; 3 * points.len()];
        let out = wgpu::util::DeviceExt::create_buffer_init(
            d,
            &wgpu::util::BufferInitDescriptor {
                label: Some("lookup out"),
                contents: bytemuck::cast_slice(&nan),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            },
        );
        let entries: Vec<wgpu::BindGroupEntry> = [
            (0, &self.grid),
            (1, &self.volumes),
            (2, &input),
            (3, &out),
            (12, &self.gv0),
        ]
        .into_iter()
        .map(|(binding, b)| wgpu::BindGroupEntry {
            binding,
            resource: b.as_entire_binding(),
        })
        .collect();
        let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv lookup points"),
            layout: &self.points_layout,
            entries: &entries,
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("lpv lookup points"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.points_pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups((points.len() as u32).div_ceil(64), 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        let bytes = ctx.read_buffer(&out, out.size())?;
        let v: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// The bind group of the composition over `direct`'s G-buffer and HDR frame.
    pub fn bind(
        &self,
        ctx: &GpuContext,
        direct: &DirectRenderer,
    ) -> Result<wgpu::BindGroup, GpuError> {
        if direct.size() != self.size {
            return Err(GpuError::Unsupported(format!(
                "an LPV composition for {:?} frames bound to a {:?} renderer",
                self.size,
                direct.size()
            )));
        }
        let g = direct.gbuffer();
        let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
        Ok(ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lpv compose"),
            layout: &self.compose_layout,
            entries: &[
                entry(0, self.grid.as_entire_binding()),
                entry(1, self.volumes.as_entire_binding()),
                entry(4, g.view.as_entire_binding()),
                entry(5, wgpu::BindingResource::TextureView(g.depth)),
                entry(6, wgpu::BindingResource::TextureView(g.normal)),
                entry(7, wgpu::BindingResource::TextureView(g.albedo)),
                entry(8, wgpu::BindingResource::TextureView(g.material)),
                entry(9, direct.hdr().as_entire_binding()),
                entry(10, self.indirect.as_entire_binding()),
                entry(11, direct.irradiance().as_entire_binding()),
                entry(12, self.gv0.as_entire_binding()),
            ],
        }))
    }

    /// The composition pipeline and its layout, for views other than the camera's (the eye's
    /// cube map, `crate::illuminant`).
    pub(crate) fn compose_pipeline(&self) -> (&wgpu::ComputePipeline, &wgpu::BindGroupLayout) {
        (&self.compose_pipeline, &self.compose_layout)
    }

    /// The grid uniform and the volumes of the last [`Self::encode_volumes`].
    pub(crate) fn grid_and_volumes(&self) -> (&wgpu::Buffer, &wgpu::Buffer) {
        (&self.grid, &self.volumes)
    }

    /// The copy of the finest cascade's geometry volume the composition reads (binding 12).
    pub(crate) fn fine_geometry(&self) -> &wgpu::Buffer {
        &self.gv0
    }

    /// Records the composition: after `direct`'s frame, adds `ρ·E/π` per pixel to its HDR
    /// frame and writes it alone to [`Self::indirect`].
    pub fn encode_compose(&self, enc: &mut wgpu::CommandEncoder, group: &wgpu::BindGroup) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv compose"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.compose_pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(self.size.0.div_ceil(8), self.size.1.div_ceil(8), 1);
    }

    /// As [`Self::encode_compose`], with the lookup at half resolution: the irradiance is
    /// looked up at the pixels `(2i, 2j)` (a quarter of them) and every other pixel takes the
    /// mean of its nearest looked-up neighbours on the same surface (normal within 18°, point
    /// within a quarter of the finest cell of its tangent plane), or its own lookup where
    /// none is (`lookup.wgsl`). The looked-up pixels get the full-resolution values exactly.
    pub fn encode_compose_half(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
    ) {
        let half = self.half.get_or_init(|| self.make_half(ctx));
        let (w, h) = ((self.size.0).div_ceil(2), (self.size.1).div_ceil(2));
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv compose (half-resolution lookup)"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&half.lookup);
        pass.set_bind_group(0, group, &[]);
        pass.set_bind_group(1, &half.write, &[]);
        pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        pass.set_pipeline(&half.compose);
        pass.set_bind_group(1, &half.read, &[]);
        pass.dispatch_workgroups(self.size.0.div_ceil(8), self.size.1.div_ceil(8), 1);
    }

    fn make_half(&self, ctx: &GpuContext) -> Half {
        let d = &ctx.device;
        let texture = d.create_texture(&wgpu::TextureDescriptor {
            label: Some("lpv half-resolution irradiance"),
            size: wgpu::Extent3d {
                width: self.size.0.div_ceil(2),
                height: self.size.1.div_ceil(2),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let write_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv half write"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: wgpu::TextureFormat::Rgba32Float,
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                count: None,
            }],
        });
        let read_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("lpv half read"),
            entries: &[texture_entry_dim(
                1,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2,
            )],
        });
        let group = |layout: &wgpu::BindGroupLayout, binding| {
            d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("lpv half"),
                layout,
                entries: &[wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            })
        };
        let module = shader(d, "lpv/lookup.wgsl (half)", LOOKUP_SHADER);
        let pipeline = |second: &wgpu::BindGroupLayout, entry: &str| {
            let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("lpv half"),
                bind_group_layouts: &[Some(&self.compose_layout), Some(second)],
                immediate_size: 0,
            });
            compute_pipeline(d, "lpv half", &layout, &module, entry)
        };
        Half {
            write: group(&write_layout, 0),
            read: group(&read_layout, 1),
            lookup: pipeline(&write_layout, "lookup_half"),
            compose: pipeline(&read_layout, "compose_half"),
        }
    }

    /// The indirect term of the last composed frame: `3·w·h` f32, cd/m², row-major
    /// (`STORAGE | COPY_SRC | COPY_DST`).
    pub fn indirect(&self) -> &wgpu::Buffer {
        &self.indirect
    }
}
