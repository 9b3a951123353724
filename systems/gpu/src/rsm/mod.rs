//! Reflective shadow maps and camera surfels: the inputs of the LPV injection, as texel
//! records in the layout of `eyelight_lpv::RsmTexel` (10 f32: position, normal, flux, area).
//!
//! Dachsbacher & Stamminger, "Reflective Shadow Maps" (I3D 2005); Kaplanyan & Dachsbacher,
//! "Cascaded Light Propagation Volumes" (I3D 2010), §5.1. Each light gets an RSM while layers
//! last (a point light six 90° cube faces that tile its sphere of directions exactly, a spot
//! light one perspective view of its outer cone — at most 2·1.45 rad wide —, a directional
//! light one orthographic view over the scene's bounds); lights past the budget inject nothing
//! and are counted in [`RsmReport::without_rsm`]. The layers render through the G-buffer
//! pipeline of [`crate::direct`] (normal facing the light, albedo), and `pack.wgsl` turns them
//! into texels (its header gives the flux and area formulas).
//!
//! **Snapping.** A directional light's view is moved only in whole finest-cascade cells in the
//! plane across the light (its centre is the scene's centre rounded to multiples of the cell
//! size along the view's right and up axes) and its texel edge is the view's width over R, so
//! its texels sample the same surface points frame after frame: the injected light does not
//! shimmer. Point and spot views sit at the light; they move only when the light does.
//!
//! **Camera surfels** (`camera.wgsl`): the camera G-buffer, one texel per block of
//! `camera_step²` pixels, for the geometry volume (the camera sees occluders no light sees)
//! and, for emissive materials flagged for it ([`crate::Material::emission`]`[3] = 1`), as
//! VPLs of flux `π·L·A`: emissive surfaces light the scene indirectly where the camera sees
//! them.

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{
    compute_pipeline, layouts, shader, storage_entry, texture_entry, texture_entry_dim,
    uniform_entry, DEPTH_FORMAT,
};
use crate::direct::{gbuffer_pipeline, DirectRenderer, SceneBuffers, ViewUniform, GBUFFER_FORMATS};
use crate::frame::{Camera, Light, LightKind};
use crate::light_views::{
    orthographic, perspective_from, reach, spot_half_angle, up_for, CUBE_FACES,
};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// The RSM packing shader.
pub const PACK_SHADER: &str = include_str!("pack.wgsl");
/// The camera-surfel shader (with the G-buffer position reconstruction,
/// `direct::POSITION_SHADER`).
pub const CAMERA_SHADER: &str = concat!(
    include_str!("camera.wgsl"),
    include_str!("../direct/position.wgsl")
);

/// f32 per texel record (`eyelight_lpv::RsmTexel`).
pub const TEXEL_FLOATS: usize = 10;

/// Budget of an [`RsmPass`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RsmSettings {
    /// Texels per side of each RSM layer; default 64 (4096 VPLs per view).
    pub size: u32,
    /// Layers (views) in all; default 24 (four point lights, or six views per point light and
    /// one per other light).
    pub layers: u32,
    /// Pixels per side of a camera-surfel block; default 4.
    pub camera_step: u32,
    /// Margin around the scene's bounds covered by a directional light's view, m; default 1.
    pub margin: f32,
}

impl Default for RsmSettings {
    fn default() -> Self {
        RsmSettings {
            size: 64,
            layers: 24,
            camera_step: 4,
            margin: 1.0,
        }
    }
}

/// One RSM view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RsmView {
    /// Index of its light in the frame's light list.
    pub light: usize,
    /// World → clip.
    pub view_proj: Mat4,
    /// The viewpoint (the light, or a point behind the scene for a directional light), m.
    pub eye: Vec3,
    /// Unit view axis.
    pub forward: Vec3,
    /// `tan(fov/2)` of a perspective view; 0 for an orthographic one.
    pub tan_half: f32,
    /// Texel size: on the unit image plane (perspective), or in metres (orthographic).
    pub texel: f32,
}

/// What the RSM pass did in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RsmReport {
    /// RSM layers rendered.
    pub layers: u32,
    /// Lights without an RSM (budget exhausted): they inject no indirect light.
    pub without_rsm: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LayerParams {
    inv_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    forward: [f32; 4],
    info: [u32; 4],
}

/// The box the RSMs cover: the scene's bounds `(lo, hi)` clipped to the coarsest cascade's
/// grid, outside which no VPL is injected. A directional light's orthographic RSM spreads
/// its `size²` texels over this box, so a large scene around a small cascade (a room's
/// sunlit surroundings) does not leave the room a handful of VPLs. The scene's bounds when
/// there is no cascade or the two do not overlap.
pub fn rsm_bounds((lo, hi): (Vec3, Vec3), cascades: &[eyelight_lpv::Cascade]) -> (Vec3, Vec3) {
    let Some(c) = cascades
        .iter()
        .max_by(|a, b| a.cell_size.total_cmp(&b.cell_size))
    else {
        return (lo, hi);
    };
    let o = c.origin();
    let g = (
        lo.max(o),
        hi.min(o + Vec3::splat(c.cell_size * c.resolution as f32)),
    );
    if g.0.cmplt(g.1).all() {
        g
    } else {
        (lo, hi)
    }
}

/// Stride of the per-layer view uniforms (the 256-byte uniform offset alignment).
const VIEW_STRIDE: u64 = 256;

/// The views of each light, in light order: `(first view, view count)` per light (count 0 for
/// a light past the budget) and the views. `bounds` are the scene's (min, max), m; `snap` the
/// finest cascade's cell size, m.
pub fn plan_views(
    lights: &[Light],
    bounds: (Vec3, Vec3),
    settings: &RsmSettings,
    snap: f32,
) -> (Vec<(u32, u32)>, Vec<RsmView>) {
    let (lo, hi) = bounds;
    let centre = 0.5 * (lo + hi);
    let r = settings.size as f32;
    let mut ranges = Vec::with_capacity(lights.len());
    let mut views: Vec<RsmView> = Vec::new();
    for (k, l) in lights.iter().enumerate() {
        let need = match l.kind() {
            Some(LightKind::Point) => 6,
            _ => 1,
        };
        if views.len() + need > settings.layers as usize {
            ranges.push((views.len() as u32, 0));
            continue;
        }
        ranges.push((views.len() as u32, need as u32));
        let pos = Vec3::from(l.position);
        let dir = Vec3::from(l.direction).normalize_or(Vec3::NEG_Y);
        let perspective = |forward: Vec3, tan: f32| {
            let far = reach(pos, bounds, settings.margin).max(0.1);
            let cam = perspective_from(pos, forward, tan, far);
            RsmView {
                light: k,
                view_proj: cam.view_projection(1.0),
                eye: pos,
                forward,
                tan_half: tan,
                texel: 2.0 * tan / r,
            }
        };
        match l.kind() {
            Some(LightKind::Directional) => {
                let radius = 0.5 * (hi - lo).length() + settings.margin;
                let probe = Camera {
                    position: Vec3::ZERO,
                    forward: dir,
                    up: up_for(dir),
                    fov_y: 1.0,
                    near: 0.05,
                    far: 1.0,
                };
                let (f, s, u) = probe.basis();
                let snapped = |axis: Vec3| (centre.dot(axis) / snap).round() * snap;
                let c = s * snapped(s) + u * snapped(u) + f * centre.dot(f);
                // Half-width in whole cells, plus one cell for the snapping offset.
                let half = ((radius / snap).ceil() + 1.0) * snap;
                let depth = radius + half;
                let cam = Camera {
                    position: c - f * (depth + 0.1),
                    forward: f,
                    up: up_for(dir),
                    fov_y: 1.0,
                    near: 0.05,
                    far: 2.0 * depth + 0.2,
                };
                views.push(RsmView {
                    light: k,
                    view_proj: orthographic(&cam, half),
                    eye: cam.position,
                    forward: f,
                    tan_half: 0.0,
                    texel: 2.0 * half / r,
                });
            }
            Some(LightKind::Spot) => {
                views.push(perspective(dir, spot_half_angle(l.cos_outer).tan()));
            }
            _ => {
                for forward in CUBE_FACES {
                    views.push(perspective(forward, 1.0));
                }
            }
        }
    }
    (ranges, views)
}

/// Layer textures of the RSMs (array textures, one view per layer for rendering).
struct LayerTargets {
    depth: wgpu::TextureView,
    normal: wgpu::TextureView,
    albedo: wgpu::TextureView,
    per_layer: Vec<[wgpu::TextureView; 4]>,
}

/// The RSM pass and the camera-surfel pass.
pub struct RsmPass {
    settings: RsmSettings,
    targets: LayerTargets,
    raster_layout: wgpu::BindGroupLayout,
    raster_pipeline: wgpu::RenderPipeline,
    view_uniforms: wgpu::Buffer,
    pack_layout: wgpu::BindGroupLayout,
    pack_pipeline: wgpu::ComputePipeline,
    layer_params: wgpu::Buffer,
    lights: wgpu::Buffer,
    texels: wgpu::Buffer,
    camera_layout: wgpu::BindGroupLayout,
    camera_pipeline: wgpu::ComputePipeline,
    camera_params: wgpu::Buffer,
    camera_texels: wgpu::Buffer,
    camera_blocks: (u32, u32),
    ranges: Vec<(u32, u32)>,
    views: Vec<RsmView>,
}

/// A scene's bind groups for one [`RsmPass`] and [`DirectRenderer`].
pub struct RsmBinding {
    raster: Vec<wgpu::BindGroup>,
    pack: wgpu::BindGroup,
    camera: wgpu::BindGroup,
}

impl RsmPass {
    /// Targets, pipelines and texel buffers for `settings`, with camera surfels for
    /// `width × height` frames.
    pub fn new(
        ctx: &GpuContext,
        settings: RsmSettings,
        width: u32,
        height: u32,
    ) -> Result<RsmPass, GpuError> {
        let limits = ctx.device.limits();
        let texel_bytes = settings.size as u64
            * settings.size as u64
            * settings.layers as u64
            * TEXEL_FLOATS as u64
            * 4;
        if settings.size == 0
            || settings.size > limits.max_texture_dimension_2d
            || settings.layers == 0
            || settings.layers > limits.max_texture_array_layers
            || settings.camera_step == 0
            || !(settings.margin >= 0.0 && settings.margin.is_finite())
            || texel_bytes > limits.max_storage_buffer_binding_size
        {
            return Err(GpuError::Unsupported(format!(
                "reflective shadow maps of {0}×{0} in {1} layers, camera step {2}, margin {3} m \
                 (sizes ≥ 1 within the device's texture and storage limits, margin ≥ 0)",
                settings.size, settings.layers, settings.camera_step, settings.margin
            )));
        }
        let camera_blocks = (
            width.div_ceil(settings.camera_step),
            height.div_ceil(settings.camera_step),
        );
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            use wgpu::ShaderStages as S;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let array = |label, format| {
                d.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: settings.size,
                        height: settings.size,
                        depth_or_array_layers: settings.layers,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
            };
            let depth_t = array("rsm depth", DEPTH_FORMAT);
            let colour: Vec<wgpu::Texture> = GBUFFER_FORMATS
                .iter()
                .map(|&f| array("rsm colour", f))
                .collect();
            let whole = |t: &wgpu::Texture| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..Default::default()
                })
            };
            let layer = |t: &wgpu::Texture, l: u32| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: l,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            };
            let targets = LayerTargets {
                depth: whole(&depth_t),
                normal: whole(&colour[0]),
                albedo: whole(&colour[1]),
                per_layer: (0..settings.layers)
                    .map(|l| {
                        [
                            layer(&depth_t, l),
                            layer(&colour[0], l),
                            layer(&colour[1], l),
                            layer(&colour[2], l),
                        ]
                    })
                    .collect(),
            };
            let (raster_layout, raster_pipeline) = gbuffer_pipeline(d);
            let view_uniforms = buf(
                "rsm views",
                settings.layers as u64 * VIEW_STRIDE,
                U::UNIFORM | U::COPY_DST,
            );
            let float = wgpu::TextureSampleType::Float { filterable: false };
            let (pack_layout, layout) = layouts(
                d,
                "rsm pack",
                &[
                    storage_entry(0, S::COMPUTE, true),
                    storage_entry(1, S::COMPUTE, true),
                    texture_entry_dim(
                        2,
                        wgpu::TextureSampleType::Depth,
                        wgpu::TextureViewDimension::D2Array,
                    ),
                    texture_entry_dim(3, float, wgpu::TextureViewDimension::D2Array),
                    texture_entry_dim(4, float, wgpu::TextureViewDimension::D2Array),
                    storage_entry(5, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "rsm/pack.wgsl", PACK_SHADER);
            let pack_pipeline = compute_pipeline(d, "rsm pack", &layout, &module, "pack");
            let layer_params = buf(
                "rsm layer params",
                settings.layers as u64 * std::mem::size_of::<LayerParams>() as u64,
                U::STORAGE | U::COPY_DST,
            );
            let lights = buf(
                "rsm lights",
                (crate::direct::MAX_LIGHTS * std::mem::size_of::<Light>()) as u64,
                U::STORAGE | U::COPY_DST,
            );
            let rw = U::STORAGE | U::COPY_SRC | U::COPY_DST;
            let texels = buf("rsm texels", texel_bytes, rw);
            let (camera_layout, layout) = layouts(
                d,
                "camera surfels",
                &[
                    uniform_entry(0, S::COMPUTE),
                    uniform_entry(1, S::COMPUTE),
                    storage_entry(2, S::COMPUTE, true),
                    texture_entry(3, wgpu::TextureSampleType::Depth),
                    texture_entry(4, float),
                    texture_entry(5, wgpu::TextureSampleType::Uint),
                    storage_entry(6, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "rsm/camera.wgsl", CAMERA_SHADER);
            let camera_pipeline =
                compute_pipeline(d, "camera surfels", &layout, &module, "camera_surfels");
            let camera_params = buf("camera surfel params", 16, U::UNIFORM | U::COPY_DST);
            ctx.queue.write_buffer(
                &camera_params,
                0,
                bytemuck::cast_slice(&[settings.camera_step, camera_blocks.0, camera_blocks.1, 0]),
            );
            let camera_texels = buf(
                "camera texels",
                camera_blocks.0 as u64 * camera_blocks.1 as u64 * TEXEL_FLOATS as u64 * 4,
                rw,
            );
            RsmPass {
                settings,
                targets,
                raster_layout,
                raster_pipeline,
                view_uniforms,
                pack_layout,
                pack_pipeline,
                layer_params,
                lights,
                texels,
                camera_layout,
                camera_pipeline,
                camera_params,
                camera_texels,
                camera_blocks,
                ranges: Vec::new(),
                views: Vec::new(),
            }
        })
    }

    /// The pass's budget.
    pub fn settings(&self) -> RsmSettings {
        self.settings
    }

    /// Bind groups tying `scene` and `direct`'s G-buffer to this pass; make them once per
    /// scene.
    pub fn bind(
        &self,
        ctx: &GpuContext,
        scene: &SceneBuffers,
        direct: &DirectRenderer,
    ) -> RsmBinding {
        let d = &ctx.device;
        let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
        let raster = (0..self.settings.layers)
            .map(|l| {
                d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("rsm raster"),
                    layout: &self.raster_layout,
                    entries: &[
                        entry(
                            0,
                            wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &self.view_uniforms,
                                offset: l as u64 * VIEW_STRIDE,
                                size: wgpu::BufferSize::new(
                                    std::mem::size_of::<ViewUniform>() as u64
                                ),
                            }),
                        ),
                        entry(1, scene.objects.as_entire_binding()),
                        entry(2, scene.materials.as_entire_binding()),
                        entry(3, scene.textures.as_entire_binding()),
                        entry(4, scene.texels.as_entire_binding()),
                        entry(5, scene.srgb.as_entire_binding()),
                    ],
                })
            })
            .collect();
        let pack = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("rsm pack"),
            layout: &self.pack_layout,
            entries: &[
                entry(0, self.layer_params.as_entire_binding()),
                entry(1, self.lights.as_entire_binding()),
                entry(2, wgpu::BindingResource::TextureView(&self.targets.depth)),
                entry(3, wgpu::BindingResource::TextureView(&self.targets.normal)),
                entry(4, wgpu::BindingResource::TextureView(&self.targets.albedo)),
                entry(5, self.texels.as_entire_binding()),
            ],
        });
        let g = direct.gbuffer();
        let camera = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera surfels"),
            layout: &self.camera_layout,
            entries: &[
                entry(0, g.view.as_entire_binding()),
                entry(1, self.camera_params.as_entire_binding()),
                entry(2, scene.materials.as_entire_binding()),
                entry(3, wgpu::BindingResource::TextureView(g.depth)),
                entry(4, wgpu::BindingResource::TextureView(g.normal)),
                entry(5, wgpu::BindingResource::TextureView(g.material)),
                entry(6, self.camera_texels.as_entire_binding()),
            ],
        });
        RsmBinding {
            raster,
            pack,
            camera,
        }
    }

    /// Plans the views of `lights` (see [`plan_views`]) over `bounds` (the part of the scene
    /// whose VPLs can be injected: [`rsm_bounds`]) and records the RSM layers and their
    /// packing into [`Self::texels`] (`enc` must be submitted after the queue writes this
    /// makes, as for [`DirectRenderer::encode`]). Light `k`'s texels are
    /// [`Self::light_ranges`]`[k]` layers of `size²` records each.
    #[allow(clippy::too_many_arguments)]
    pub fn encode_rsm(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        scene: &SceneBuffers,
        binding: &RsmBinding,
        lights: &[Light],
        bounds: (Vec3, Vec3),
        snap: f32,
    ) -> Result<RsmReport, GpuError> {
        if lights.len() > crate::direct::MAX_LIGHTS {
            return Err(GpuError::Unsupported(format!(
                "{} lights (at most {})",
                lights.len(),
                crate::direct::MAX_LIGHTS
            )));
        }
        let (ranges, views) = plan_views(lights, bounds, &self.settings, snap);
        self.ranges = ranges;
        self.views = views;
        let report = RsmReport {
            layers: self.views.len() as u32,
            without_rsm: self.ranges.iter().filter(|r| r.1 == 0).count() as u32,
        };
        if self.views.is_empty() {
            return Ok(report);
        }
        ctx.queue
            .write_buffer(&self.lights, 0, bytemuck::cast_slice(lights));
        let mut params = Vec::with_capacity(self.views.len());
        for (l, v) in self.views.iter().enumerate() {
            let u = ViewUniform {
                view_proj: v.view_proj.to_cols_array_2d(),
                eye: v.eye.extend(0.0).into(),
                forward: v.forward.extend(0.0).into(),
                right: [0.0; 4],
                up: [0.0; 4],
                size: [
                    self.settings.size,
                    self.settings.size,
                    0,
                    lights[v.light].inside_object,
                ],
                sky: [0.0; 4],
            };
            ctx.queue.write_buffer(
                &self.view_uniforms,
                l as u64 * VIEW_STRIDE,
                bytemuck::bytes_of(&u),
            );
            params.push(LayerParams {
                inv_view_proj: v.view_proj.inverse().to_cols_array_2d(),
                eye: v.eye.extend(v.tan_half).into(),
                forward: v.forward.extend(v.texel).into(),
                info: [v.light as u32, self.settings.size, 0, 0],
            });
        }
        ctx.queue
            .write_buffer(&self.layer_params, 0, bytemuck::cast_slice(&params));
        for l in 0..self.views.len() {
            let t = &self.targets.per_layer[l];
            crate::direct::pipeline::draw_scene(
                enc,
                "rsm",
                &self.raster_pipeline,
                &binding.raster[l],
                &[&t[1], &t[2], &t[3]],
                &t[0],
                &scene.vertices,
                &scene.indices,
                scene.index_count,
                0..1,
            );
        }
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("rsm pack"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pack_pipeline);
        pass.set_bind_group(0, &binding.pack, &[]);
        let g = self.settings.size.div_ceil(8);
        pass.dispatch_workgroups(g, g, self.views.len() as u32);
        Ok(report)
    }

    /// Records the camera surfels from the G-buffer that `direct` encoded earlier in `enc`.
    pub fn encode_camera(&self, enc: &mut wgpu::CommandEncoder, binding: &RsmBinding) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("camera surfels"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.camera_pipeline);
        pass.set_bind_group(0, &binding.camera, &[]);
        pass.dispatch_workgroups(
            self.camera_blocks.0.div_ceil(8),
            self.camera_blocks.1.div_ceil(8),
            1,
        );
    }

    /// The RSM texel records of the last [`Self::encode_rsm`]: `layers · size²` records of
    /// [`TEXEL_FLOATS`] f32, layer by layer, row by row (`STORAGE | COPY_SRC | COPY_DST`).
    pub fn texels(&self) -> &wgpu::Buffer {
        &self.texels
    }

    /// Records of the RSM layers in use (`layers · size²`).
    pub fn texel_count(&self) -> u32 {
        self.views.len() as u32 * self.settings.size * self.settings.size
    }

    /// The camera-surfel records, `blocks.0 · blocks.1` of [`TEXEL_FLOATS`] f32, row by row.
    pub fn camera_texels(&self) -> &wgpu::Buffer {
        &self.camera_texels
    }

    /// Camera-surfel blocks per row and column.
    pub fn camera_blocks(&self) -> (u32, u32) {
        self.camera_blocks
    }

    /// `(first layer, layer count)` of each light of the last [`Self::encode_rsm`].
    pub fn light_ranges(&self) -> &[(u32, u32)] {
        &self.ranges
    }

    /// The views of the last [`Self::encode_rsm`].
    pub fn views(&self) -> &[RsmView] {
        &self.views
    }
}
