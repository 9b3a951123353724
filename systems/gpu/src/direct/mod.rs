//! Direct lighting: a G-buffer raster pass and a deferred shading compute
//! pass that writes the HDR frame in cd/m² (see `shade.wgsl` for the
//! photometric formulas and their sources).
//!
//! Shadows: every light gets a shadow map while layers last (a point light
//! six, one per cube face; spot and directional lights one each), rendered
//! each frame into one depth array texture; lights past the budget are
//! unshadowed and counted in [`FrameReport::unshadowed`]. Not modelled here:
//! indirect light (the LPV passes add it); surfaces are two-sided Lambertian
//! reflectors with a constant albedo per material.
//!
//! Per frame: one uniform write, writes of the light and shadow tables, one
//! depth pass per shadow layer in use, one G-buffer pass, one dispatch. The frame stays on the device in
//! [`DirectRenderer::hdr`] (the CPU image layout, ready for
//! [`eyelight_gpu_core::LuminanceStatsPass`]-style passes) until read back.

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::frame::{Camera, Light, LightKind, SceneData, NO_OBJECT, NO_SHADOW};
use crate::light_views::{
    directional_cascades, perspective_from, reach, spot_half_angle, CUBE_FACES,
};
use crate::timing::{PassTimer, PassTimes, Stage};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use wgpu::util::DeviceExt;

pub mod pipeline;

use pipeline::{
    compute_pipeline, draw_scene, layouts, raster_pipeline, shader, storage_entry, texture_entry,
    texture_entry_dim, uniform_entry, RasterDesc, VertexInputs, DEPTH_FORMAT,
};

/// The G-buffer shader source.
pub const GBUFFER_SHADER: &str = include_str!("gbuffer.wgsl");
/// The G-buffer position reconstruction every pass reading the camera's G-buffer shares,
/// appended to its source ([`SHADE_SHADER`], `lpv::LOOKUP_SHADER`, `rsm::CAMERA_SHADER`).
pub const POSITION_SHADER: &str = include_str!("position.wgsl");
/// The shading shader source (with [`POSITION_SHADER`]).
pub const SHADE_SHADER: &str = concat!(include_str!("shade.wgsl"), include_str!("position.wgsl"));
/// The most lights one frame may have.
pub const MAX_LIGHTS: usize = 256;
/// The shadow shader source.
pub const SHADOW_SHADER: &str = include_str!("shadow.wgsl");

const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// f32 albedo: exact material values (the G-buffer stays within 28 of the
/// 32 bytes per pixel WebGPU guarantees for colour targets).
const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
const MATERIAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// The G-buffer pipeline and its bind group layout (view uniform, objects, materials, texture
/// table, texels, sRGB table). The reflective shadow maps render through the same pipeline
/// from each light's view ([`crate::rsm`]): normal facing the viewpoint, albedo, material.
pub(crate) fn gbuffer_pipeline(d: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::RenderPipeline) {
    use wgpu::ShaderStages as S;
    let (group, layout) = layouts(
        d,
        "gbuffer",
        &[
            uniform_entry(0, S::VERTEX_FRAGMENT),
            storage_entry(1, S::VERTEX, true),
            storage_entry(2, S::FRAGMENT, true),
            storage_entry(3, S::FRAGMENT, true),
            storage_entry(4, S::FRAGMENT, true),
            storage_entry(5, S::FRAGMENT, true),
        ],
    );
    let module = shader(d, "gbuffer.wgsl", GBUFFER_SHADER);
    let pipeline = raster_pipeline(
        d,
        &RasterDesc {
            label: "gbuffer",
            layout: &layout,
            module: &module,
            vertex_entry: "vs_main",
            inputs: VertexInputs::All,
            fragment: Some(("fs_main", &GBUFFER_FORMATS)),
            depth_bias: (0, 0.0),
        },
    );
    (group, pipeline)
}

/// Colour targets of the G-buffer: normal, albedo, material + 1.
pub(crate) const GBUFFER_FORMATS: [wgpu::TextureFormat; 3] =
    [NORMAL_FORMAT, ALBEDO_FORMAT, MATERIAL_FORMAT];

/// The G-buffer's view uniform (`gbuffer.wgsl`'s `View`).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct ViewUniform {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub forward: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    pub size: [u32; 4],
    /// RGB sky luminance (cd/m²) seen where no surface is; w: 1 to write
    /// each pixel's irradiance before albedo ([`DirectRenderer::irradiance`]),
    /// 0 not to.
    pub sky: [f32; 4],
}

/// A scene's geometry and materials on the device.
pub struct SceneBuffers {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) index_count: u32,
    pub(crate) objects: wgpu::Buffer,
    pub(crate) materials: wgpu::Buffer,
    pub(crate) textures: wgpu::Buffer,
    pub(crate) texels: wgpu::Buffer,
    pub(crate) srgb: wgpu::Buffer,
    object_count: usize,
    material_count: usize,
    /// World-space bounds of the geometry as uploaded (min, max), m.
    bounds: (Vec3, Vec3),
}

impl SceneBuffers {
    /// Uploads `scene`, checking that every index, material and object
    /// reference is in range (a bad reference is an error, not a GPU fault).
    pub fn new(ctx: &GpuContext, scene: &SceneData) -> Result<SceneBuffers, GpuError> {
        let bad = |what: String| Err(GpuError::Unsupported(what));
        if scene.indices.is_empty() || !scene.indices.len().is_multiple_of(3) {
            return bad(format!(
                "a triangle list of {} indices (a positive multiple of 3 is needed)",
                scene.indices.len()
            ));
        }
        if scene.materials.is_empty() || scene.objects.is_empty() {
            return bad("a scene without materials or objects".into());
        }
        let nv = scene.vertices.len();
        if let Some(i) = scene.indices.iter().find(|&&i| i as usize >= nv) {
            return bad(format!("index {i} past the {nv} vertices"));
        }
        for (k, v) in scene.vertices.iter().enumerate() {
            if v.material as usize >= scene.materials.len()
                || v.object as usize >= scene.objects.len()
            {
                return bad(format!(
                    "vertex {k} names material {} of {} / object {} of {}",
                    v.material,
                    scene.materials.len(),
                    v.object,
                    scene.objects.len()
                ));
            }
        }
        for (k, m) in scene.materials.iter().enumerate() {
            if m.texture != crate::frame::NO_TEXTURE && m.texture as usize >= scene.textures.len() {
                return bad(format!(
                    "material {k} names texture {} of {}",
                    m.texture,
                    scene.textures.len()
                ));
            }
        }
        // Texture table (offset, width, height, 0) and packed texels.
        let mut table: Vec<[u32; 4]> = Vec::with_capacity(scene.textures.len().max(1));
        let mut texels: Vec<u32> = Vec::new();
        for (k, t) in scene.textures.iter().enumerate() {
            let n = t.width as usize * t.height as usize;
            if n == 0 || t.rgba8.len() != 4 * n {
                return bad(format!(
                    "texture {k}: {}×{} with {} bytes (4 per texel needed)",
                    t.width,
                    t.height,
                    t.rgba8.len()
                ));
            }
            table.push([texels.len() as u32, t.width, t.height, 0]);
            texels.extend(
                t.rgba8
                    .chunks_exact(4)
                    .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
        }
        if table.is_empty() {
            table.push([0; 4]);
        }
        if texels.is_empty() {
            texels.push(0);
        }
        if texels.len() as u64 * 4 > ctx.device.limits().max_storage_buffer_binding_size {
            return bad(format!(
                "{} MiB of textures (at most {} MiB on this device)",
                (texels.len() * 4) >> 20,
                ctx.device.limits().max_storage_buffer_binding_size >> 20
            ));
        }
        let srgb: Vec<f32> = (0..=255u8).map(eyelight_color::srgb_decode_u8).collect();
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for v in &scene.vertices {
            let m = Mat4::from_cols_array_2d(&scene.objects[v.object as usize].model);
            let p = m.transform_point3(Vec3::from(v.position));
            if !p.is_finite() {
                return bad(format!(
                    "vertex {:?} is not finite in world space",
                    v.position
                ));
            }
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let d = &ctx.device;
        ctx.checked(|| {
            let init = |label, contents: &[u8], usage| {
                d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
            };
            use wgpu::BufferUsages as U;
            SceneBuffers {
                vertices: init("vertices", bytemuck::cast_slice(&scene.vertices), U::VERTEX),
                indices: init("indices", bytemuck::cast_slice(&scene.indices), U::INDEX),
                index_count: scene.indices.len() as u32,
                objects: init(
                    "objects",
                    bytemuck::cast_slice(&scene.objects),
                    U::STORAGE | U::COPY_DST,
                ),
                materials: init(
                    "materials",
                    bytemuck::cast_slice(&scene.materials),
                    U::STORAGE | U::COPY_DST,
                ),
                textures: init("textures", bytemuck::cast_slice(&table), U::STORAGE),
                texels: init("texels", bytemuck::cast_slice(&texels), U::STORAGE),
                srgb: init("srgb", bytemuck::cast_slice(&srgb), U::STORAGE),
                object_count: scene.objects.len(),
                material_count: scene.materials.len(),
                bounds: (lo, hi),
            }
        })
    }

    /// World-space bounds (min, max) of the geometry as uploaded, m.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bounds
    }

    /// Replaces the object transforms (animated objects), same count.
    /// Replace the material table (same length as uploaded): a stand-in's
    /// emission that follows its light's dimmer.
    pub fn update_materials(
        &self,
        ctx: &GpuContext,
        materials: &[crate::frame::Material],
    ) -> Result<(), GpuError> {
        if materials.len() != self.material_count {
            return Err(GpuError::Unsupported(format!(
                "{} materials for a scene of {}",
                materials.len(),
                self.material_count
            )));
        }
        ctx.queue
            .write_buffer(&self.materials, 0, bytemuck::cast_slice(materials));
        Ok(())
    }

    pub fn update_objects(
        &self,
        ctx: &GpuContext,
        objects: &[crate::frame::ObjectTransform],
    ) -> Result<(), GpuError> {
        if objects.len() != self.object_count {
            return Err(GpuError::Unsupported(format!(
                "{} object transforms for a scene of {}",
                objects.len(),
                self.object_count
            )));
        }
        ctx.queue
            .write_buffer(&self.objects, 0, bytemuck::cast_slice(objects));
        Ok(())
    }
}

/// Shadow-map budget of a [`DirectRenderer`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Texels per side of each map, default 1024.
    pub size: u32,
    /// Layers in the depth array, default 24 (four point lights, or any mix
    /// of six layers per point light and one per other light).
    pub layers: u32,
    /// Margin around the scene's bounds covered by directional shadow maps,
    /// m (room for animated objects), default 1.
    pub margin: f32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            size: 1024,
            layers: 24,
            margin: 1.0,
        }
    }
}

/// What one frame did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameReport {
    /// Shadow-map layers rendered.
    pub shadow_layers: u32,
    /// Lights without a shadow map (budget exhausted).
    pub unshadowed: u32,
    /// Reflective-shadow-map layers rendered (0 without indirect light or when skipped).
    pub rsm_layers: u32,
    /// Lights without an RSM (budget exhausted): they add no indirect light (on a frame
    /// that skips injection and propagation, those of the volumes it reuses).
    pub without_rsm: u32,
    /// Injections + propagations run this frame (0 or 1).
    pub lpv_runs: u32,
    /// Injections + propagations skipped because nothing they read changed (0 or 1).
    pub lpv_skips: u32,
    /// Cascades not propagated because nothing was injected into them.
    pub lpv_empty_cascades: u32,
    /// VPLs injected over all cascades.
    pub vpls: u32,
    /// Valid VPLs outside every cascade's interior.
    pub vpl_outside: u32,
    /// Fixed-point overflows of the light-volume injection (0 unless a bound was wrong).
    pub vpl_overflow: u32,
    /// Fixed-point overflows of the geometry-volume injection.
    pub geometry_overflow: u32,
    /// Passes recorded for illuminant evidence (`crate::illuminant`): 0 when the frame asked
    /// for none.
    pub illuminant_passes: u32,
    /// GPU time per stage from timestamp queries (filled by [`crate::GiPasses::finish`];
    /// unmeasured without timestamps or without indirect light: see
    /// [`DirectRenderer::pass_times`]).
    pub gpu: PassTimes,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShadowParams {
    texel: f32,
    perspective: f32,
    size: f32,
    /// The object the layer's light sits inside (not drawn into its map),
    /// or `NO_OBJECT`.
    skip_object: u32,
    /// The layer to look in when a point falls outside this one's map (the
    /// next, wider cascade of a directional light), or `NO_SHADOW`.
    next: u32,
    _pad: [u32; 3],
}

/// The direct-lighting renderer for frames of one size.
pub struct DirectRenderer {
    /// Sky luminance (cd/m², RGB) where no surface is ([`DirectRenderer::set_sky`]).
    sky: [f32; 3],
    width: u32,
    height: u32,
    shadow: ShadowSettings,
    shadow_views: wgpu::Buffer,
    shadow_params: wgpu::Buffer,
    shadow_array: wgpu::TextureView,
    shadow_layers: Vec<wgpu::TextureView>,
    shadow_pipeline: wgpu::RenderPipeline,
    shadow_layout: wgpu::BindGroupLayout,
    light_table: Vec<Light>,
    view_table: Vec<[[f32; 4]; 4]>,
    param_table: Vec<ShadowParams>,
    view: wgpu::Buffer,
    lights: wgpu::Buffer,
    hdr: wgpu::Buffer,
    /// The irradiance before albedo per pixel (`3·w·h` f32, lx), written only
    /// while [`DirectRenderer::set_irradiance_output`] is on.
    irradiance: wgpu::Buffer,
    irradiance_on: bool,
    /// `MAP_READ` copy of `hdr` for [`DirectRenderer::render`], kept from
    /// frame to frame.
    readback: wgpu::Buffer,
    depth: wgpu::TextureView,
    normal: wgpu::TextureView,
    albedo: wgpu::TextureView,
    material: wgpu::TextureView,
    gbuffer_pipeline: wgpu::RenderPipeline,
    gbuffer_layout: wgpu::BindGroupLayout,
    shade_pipeline: wgpu::ComputePipeline,
    shade_layout: wgpu::BindGroupLayout,
    /// Per-stage GPU timestamps, when the device has them (shared with the frame's
    /// [`crate::GiPasses`]).
    timer: Option<PassTimer>,
}

impl DirectRenderer {
    /// The sky's luminance, cd/m² per channel (linear Rec.709), written
    /// where a pixel sees no surface (default black).
    pub fn set_sky(&mut self, rgb: [f32; 3]) {
        self.sky = rgb;
    }

    /// The sky's luminance, cd/m² per channel.
    pub fn sky(&self) -> [f32; 3] {
        self.sky
    }

    /// Whether the frames encoded from now on write each pixel's
    /// irradiance before albedo into [`Self::irradiance`] (the shading's
    /// direct E, plus the LPV composition's indirect E): off by default, so
    /// that a frame nobody asks it of does not pay its `12·w·h` bytes of
    /// writes.
    pub fn set_irradiance_output(&mut self, on: bool) {
        self.irradiance_on = on;
    }

    /// Whether [`Self::set_irradiance_output`] is on.
    pub fn irradiance_output(&self) -> bool {
        self.irradiance_on
    }

    /// The irradiance before albedo of the last frame encoded with
    /// [`Self::set_irradiance_output`] on: `3·w·h` f32, lx, row-major, 0
    /// where no surface is.
    pub fn irradiance(&self) -> &wgpu::Buffer {
        &self.irradiance
    }

    /// The frame's stage timer (`None` without timestamp queries), for passes encoded after
    /// this renderer's.
    pub fn timer(&self) -> Option<&PassTimer> {
        self.timer.as_ref()
    }

    /// The GPU times of the last frame submitted with [`Self::submit_with_readback`] or
    /// [`Self::render`] (waits for the GPU; unmeasured without timestamp queries or once
    /// read).
    pub fn pass_times(&self, ctx: &GpuContext) -> Result<PassTimes, GpuError> {
        match &self.timer {
            Some(t) => t.read(ctx),
            None => Ok(PassTimes::default()),
        }
    }

    /// Pipelines, G-buffer and output for `width × height` frames, with the
    /// default shadow budget.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<DirectRenderer, GpuError> {
        Self::with_shadows(ctx, width, height, ShadowSettings::default())
    }

    /// As [`DirectRenderer::new`], with a shadow budget.
    pub fn with_shadows(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        shadow: ShadowSettings,
    ) -> Result<DirectRenderer, GpuError> {
        let max = ctx.device.limits().max_texture_dimension_2d;
        let max_layers = ctx.device.limits().max_texture_array_layers;
        if shadow.size == 0
            || shadow.size > max
            || shadow.layers == 0
            || shadow.layers > max_layers
            || !(shadow.margin >= 0.0 && shadow.margin.is_finite())
        {
            return Err(GpuError::Unsupported(format!(
                "shadow maps of {0}×{0} in {1} layers with margin {2} m (at most {max} texels \
                 per side and {max_layers} layers on this device; margin ≥ 0)",
                shadow.size, shadow.layers, shadow.margin
            )));
        }
        let out_bytes = width as u64 * height as u64 * 12;
        if width == 0
            || height == 0
            || width > max
            || height > max
            || out_bytes > ctx.device.limits().max_storage_buffer_binding_size
        {
            return Err(GpuError::Unsupported(format!(
                "a {width}×{height} frame (at most {max} per side and {} MiB of output on this device)",
                ctx.device.limits().max_storage_buffer_binding_size >> 20
            )));
        }
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            use wgpu::ShaderStages as S;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let view = buf(
                "view",
                std::mem::size_of::<ViewUniform>() as u64,
                U::UNIFORM | U::COPY_DST,
            );
            let lights = buf(
                "lights",
                (MAX_LIGHTS * std::mem::size_of::<Light>()) as u64,
                U::STORAGE | U::COPY_DST,
            );
            let hdr = buf("hdr", out_bytes, U::STORAGE | U::COPY_SRC);
            let irradiance = buf("irradiance", out_bytes, U::STORAGE | U::COPY_SRC);
            let readback = buf("hdr readback", out_bytes, U::MAP_READ | U::COPY_DST);
            let target = |label, format| {
                d.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
            };
            let depth = target("depth", DEPTH_FORMAT);
            let normal = target("normal", NORMAL_FORMAT);
            let albedo = target("albedo", ALBEDO_FORMAT);
            let material = target("material", MATERIAL_FORMAT);

            let shadow_tex = d.create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow maps"),
                size: wgpu::Extent3d {
                    width: shadow.size,
                    height: shadow.size,
                    depth_or_array_layers: shadow.layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let shadow_array = shadow_tex.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            });
            let shadow_layers = (0..shadow.layers)
                .map(|l| {
                    shadow_tex.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: l,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect();
            let shadow_views = buf(
                "shadow views",
                shadow.layers as u64 * 64,
                U::STORAGE | U::COPY_DST,
            );
            let shadow_params = buf(
                "shadow params",
                shadow.layers as u64 * std::mem::size_of::<ShadowParams>() as u64,
                U::STORAGE | U::COPY_DST,
            );
            let (shadow_layout, layout) = layouts(
                d,
                "shadow",
                &[
                    storage_entry(0, S::VERTEX, true),
                    storage_entry(1, S::VERTEX, true),
                    storage_entry(2, S::VERTEX, true),
                ],
            );
            let module = shader(d, "shadow.wgsl", SHADOW_SHADER);
            let shadow_pipeline = raster_pipeline(
                d,
                &RasterDesc {
                    label: "shadow",
                    layout: &layout,
                    module: &module,
                    vertex_entry: "vs_shadow",
                    inputs: VertexInputs::PositionObject,
                    fragment: None,
                    depth_bias: (2, 2.0),
                },
            );

            let (gbuffer_layout, gbuffer_pipeline) = gbuffer_pipeline(d);

            let (shade_layout, layout) = layouts(
                d,
                "shade",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    storage_entry(2, S::COMPUTE, true),
                    texture_entry(3, wgpu::TextureSampleType::Depth),
                    texture_entry(4, wgpu::TextureSampleType::Float { filterable: false }),
                    texture_entry(5, wgpu::TextureSampleType::Float { filterable: false }),
                    texture_entry(6, wgpu::TextureSampleType::Uint),
                    storage_entry(7, S::COMPUTE, false),
                    texture_entry_dim(
                        8,
                        wgpu::TextureSampleType::Depth,
                        wgpu::TextureViewDimension::D2Array,
                    ),
                    storage_entry(9, S::COMPUTE, true),
                    storage_entry(10, S::COMPUTE, true),
                    storage_entry(11, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "shade.wgsl", SHADE_SHADER);
            let shade_pipeline = compute_pipeline(d, "shade", &layout, &module, "shade");
            DirectRenderer {
                sky: [0.0; 3],
                width,
                height,
                shadow,
                shadow_views,
                shadow_params,
                shadow_array,
                shadow_layers,
                shadow_pipeline,
                shadow_layout,
                light_table: Vec::with_capacity(MAX_LIGHTS),
                view_table: Vec::with_capacity(shadow.layers as usize),
                param_table: Vec::with_capacity(shadow.layers as usize),
                view,
                lights,
                hdr,
                irradiance,
                irradiance_on: false,
                readback,
                depth,
                normal,
                albedo,
                material,
                gbuffer_pipeline,
                gbuffer_layout,
                shade_pipeline,
                shade_layout,
                timer: PassTimer::new(ctx),
            }
        })
    }

    /// The camera G-buffer (depth, normal, albedo, material + 1) and the view uniform buffer
    /// of the last encoded frame, for the passes that read it (camera surfels, the indirect
    /// lookup).
    pub(crate) fn gbuffer(&self) -> GBufferViews<'_> {
        GBufferViews {
            depth: &self.depth,
            normal: &self.normal,
            albedo: &self.albedo,
            material: &self.material,
            view: &self.view,
        }
    }

    /// Frame size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The HDR frame on the device: `3·w·h` f32, cd/m², row-major, top row
    /// first.
    pub fn hdr(&self) -> &wgpu::Buffer {
        &self.hdr
    }

    /// Bind groups tying `scene` to this renderer's passes; make them once
    /// per scene and reuse them every frame.
    pub fn bind(&self, ctx: &GpuContext, scene: &SceneBuffers) -> SceneBinding {
        let d = &ctx.device;
        let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
        SceneBinding {
            shadow: d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow"),
                layout: &self.shadow_layout,
                entries: &[
                    entry(0, self.shadow_views.as_entire_binding()),
                    entry(1, scene.objects.as_entire_binding()),
                    entry(2, self.shadow_params.as_entire_binding()),
                ],
            }),
            gbuffer: d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("gbuffer"),
                layout: &self.gbuffer_layout,
                entries: &[
                    entry(0, self.view.as_entire_binding()),
                    entry(1, scene.objects.as_entire_binding()),
                    entry(2, scene.materials.as_entire_binding()),
                    entry(3, scene.textures.as_entire_binding()),
                    entry(4, scene.texels.as_entire_binding()),
                    entry(5, scene.srgb.as_entire_binding()),
                ],
            }),
            shade: d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shade"),
                layout: &self.shade_layout,
                entries: &[
                    entry(0, self.view.as_entire_binding()),
                    entry(1, scene.materials.as_entire_binding()),
                    entry(2, self.lights.as_entire_binding()),
                    entry(3, wgpu::BindingResource::TextureView(&self.depth)),
                    entry(4, wgpu::BindingResource::TextureView(&self.normal)),
                    entry(5, wgpu::BindingResource::TextureView(&self.albedo)),
                    entry(6, wgpu::BindingResource::TextureView(&self.material)),
                    entry(7, self.hdr.as_entire_binding()),
                    entry(8, wgpu::BindingResource::TextureView(&self.shadow_array)),
                    entry(9, self.shadow_views.as_entire_binding()),
                    entry(10, self.shadow_params.as_entire_binding()),
                    entry(11, self.irradiance.as_entire_binding()),
                ],
            }),
        }
    }

    /// The shading pipeline and its layout, for views other than the
    /// camera's (the eye's cube map, `crate::illuminant`).
    pub(crate) fn shade_pipeline(&self) -> (&wgpu::ComputePipeline, &wgpu::BindGroupLayout) {
        (&self.shade_pipeline, &self.shade_layout)
    }

    /// The G-buffer pipeline and its layout.
    pub(crate) fn gbuffer_pipeline(&self) -> (&wgpu::RenderPipeline, &wgpu::BindGroupLayout) {
        (&self.gbuffer_pipeline, &self.gbuffer_layout)
    }

    /// The light table, the shadow-map array and its per-layer views and
    /// parameters, as the shading reads them (`shade.wgsl` bindings 2, 8, 9,
    /// 10), filled by each [`Self::encode`].
    pub(crate) fn light_bindings(
        &self,
    ) -> (
        &wgpu::Buffer,
        &wgpu::TextureView,
        &wgpu::Buffer,
        &wgpu::Buffer,
    ) {
        (
            &self.lights,
            &self.shadow_array,
            &self.shadow_views,
            &self.shadow_params,
        )
    }

    /// Assigns shadow layers to `lights` in order and computes each layer's
    /// view; fills the light, view and parameter tables.
    fn plan_shadows(&mut self, scene: &SceneBuffers, lights: &[Light], eye: Vec3) -> FrameReport {
        let mut report = FrameReport::default();
        self.light_table.clear();
        self.view_table.clear();
        self.param_table.clear();
        let size = self.shadow.size as f32;
        let (lo, hi) = scene.bounds;
        let centre = 0.5 * (lo + hi);
        let radius = 0.5 * (hi - lo).length() + self.shadow.margin;
        let margin = self.shadow.margin;
        for (i, l) in lights.iter().enumerate() {
            let mut l = *l;
            let need = match l.kind() {
                Some(LightKind::Point) => 6,
                _ => 1,
            };
            if self.view_table.len() + need > self.shadow.layers as usize {
                l.shadow_layer = NO_SHADOW;
                report.unshadowed += 1;
                self.light_table.push(l);
                continue;
            }
            l.shadow_layer = self.view_table.len() as u32;
            let pos = Vec3::from(l.position);
            let dir = Vec3::from(l.direction).normalize_or(Vec3::NEG_Y);
            match l.kind() {
                Some(LightKind::Directional) => {
                    // Cascades when the layers allow, finest first, each
                    // pointing at the next; a light that gets one layer
                    // keeps the single whole-scene map.
                    // The spare layers: what the lights after this one need
                    // at least stays theirs.
                    let later: usize = lights[i + 1..]
                        .iter()
                        .map(|m| match m.kind() {
                            Some(LightKind::Point) => 6,
                            _ => 1,
                        })
                        .sum();
                    let room = (self.shadow.layers as usize - self.view_table.len())
                        .saturating_sub(later)
                        .max(1);
                    let views = directional_cascades(dir, (centre, radius), eye, size, room);
                    let first = self.view_table.len() as u32;
                    for (k, (view, half)) in views.iter().enumerate() {
                        self.view_table.push(view.to_cols_array_2d());
                        self.param_table.push(ShadowParams {
                            texel: 2.0 * half / size,
                            perspective: 0.0,
                            size,
                            skip_object: l.inside_object,
                            next: if k + 1 < views.len() {
                                first + k as u32 + 1
                            } else {
                                NO_SHADOW
                            },
                            _pad: [0; 3],
                        });
                    }
                }
                Some(LightKind::Spot) => {
                    let tan = spot_half_angle(l.cos_outer).tan() * (1.0 + 4.0 / size);
                    let far = reach(pos, (lo, hi), margin).max(0.1);
                    let cam = perspective_from(pos, dir, tan, far);
                    self.view_table
                        .push(cam.view_projection(1.0).to_cols_array_2d());
                    self.param_table.push(ShadowParams {
                        texel: 2.0 * tan / size,
                        perspective: 1.0,
                        size,
                        skip_object: l.inside_object,
                        next: NO_SHADOW,
                        _pad: [0; 3],
                    });
                }
                _ => {
                    // Cube faces +x, −x, +y, −y, +z, −z, a little wider than
                    // 90° so that PCF near a face's edge stays in its map.
                    let tan = 1.0 + 4.0 / size;
                    let far = reach(pos, (lo, hi), margin).max(0.1);
                    for forward in CUBE_FACES {
                        let cam = perspective_from(pos, forward, tan, far);
                        self.view_table
                            .push(cam.view_projection(1.0).to_cols_array_2d());
                        self.param_table.push(ShadowParams {
                            texel: 2.0 * tan / size,
                            perspective: 1.0,
                            size,
                            skip_object: l.inside_object,
                            next: NO_SHADOW,
                            _pad: [0; 3],
                        });
                    }
                }
            }
            self.light_table.push(l);
        }
        report.shadow_layers = self.view_table.len() as u32;
        report
    }

    /// Records one frame of `scene` seen by `camera` under `lights` into
    /// `enc` (at most [`MAX_LIGHTS`]; the tables and view are written
    /// through the queue, so they take effect at the next submit).
    pub fn encode(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        scene: &SceneBuffers,
        binding: &SceneBinding,
        camera: &Camera,
        lights: &[Light],
    ) -> Result<FrameReport, GpuError> {
        if lights.len() > MAX_LIGHTS {
            return Err(GpuError::Unsupported(format!(
                "{} lights (at most {MAX_LIGHTS})",
                lights.len()
            )));
        }
        if let Some(k) = lights.iter().position(|l| l.kind().is_none()) {
            return Err(GpuError::Unsupported(format!(
                "light {k} has kind {}, not 0 (point), 1 (spot) or 2 (directional)",
                lights[k].kind
            )));
        }
        let report = self.plan_shadows(scene, lights, camera.position);
        if let Some(t) = &self.timer {
            t.begin(enc);
        }
        let aspect = self.width as f32 / self.height as f32;
        let vp = camera.view_projection(aspect);
        let (f, s, u) = camera.basis();
        let t = (0.5 * camera.fov_y).tan();
        let uniform = ViewUniform {
            view_proj: vp.to_cols_array_2d(),
            eye: camera.position.extend(camera.far).into(),
            forward: f.extend(camera.near).into(),
            right: (s * t * aspect).extend(0.0).into(),
            up: (u * t).extend(0.0).into(),
            size: [self.width, self.height, lights.len() as u32, NO_OBJECT],
            sky: [
                self.sky[0],
                self.sky[1],
                self.sky[2],
                if self.irradiance_on { 1.0 } else { 0.0 },
            ],
        };
        ctx.queue
            .write_buffer(&self.view, 0, bytemuck::bytes_of(&uniform));
        if !lights.is_empty() {
            ctx.queue
                .write_buffer(&self.lights, 0, bytemuck::cast_slice(&self.light_table));
        }
        if !self.view_table.is_empty() {
            ctx.queue.write_buffer(
                &self.shadow_views,
                0,
                bytemuck::cast_slice(&self.view_table),
            );
            ctx.queue.write_buffer(
                &self.shadow_params,
                0,
                bytemuck::cast_slice(&self.param_table),
            );
        }
        for layer in 0..report.shadow_layers {
            draw_scene(
                enc,
                "shadow",
                &self.shadow_pipeline,
                &binding.shadow,
                &[],
                &self.shadow_layers[layer as usize],
                &scene.vertices,
                &scene.indices,
                scene.index_count,
                layer..layer + 1,
            );
        }
        draw_scene(
            enc,
            "gbuffer",
            &self.gbuffer_pipeline,
            &binding.gbuffer,
            &[&self.normal, &self.albedo, &self.material],
            &self.depth,
            &scene.vertices,
            &scene.indices,
            scene.index_count,
            0..1,
        );
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("shade"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.shade_pipeline);
            pass.set_bind_group(0, &binding.shade, &[]);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        }
        if let Some(t) = &self.timer {
            t.mark(enc, Stage::Direct);
        }
        Ok(report)
    }

    /// Records the copy of the HDR frame into the readback buffer and submits `enc`; then
    /// [`Self::read_frame`] reads it.
    pub fn submit_with_readback(&self, ctx: &GpuContext, mut enc: wgpu::CommandEncoder) {
        let size = self.width as u64 * self.height as u64 * 12;
        enc.copy_buffer_to_buffer(&self.hdr, 0, &self.readback, 0, size);
        if let Some(t) = &self.timer {
            t.resolve(&mut enc);
        }
        ctx.queue.submit([enc.finish()]);
    }

    /// Reads the frame copied by [`Self::submit_with_readback`] (waits for the GPU).
    pub fn read_frame(&self, ctx: &GpuContext) -> Result<Vec<[f32; 3]>, GpuError> {
        let size = self.width as u64 * self.height as u64 * 12;
        let bytes = ctx.read_mapped(&self.readback, size)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Renders one frame and reads it back (row-major RGB, cd/m²), with
    /// what it did.
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &SceneBuffers,
        binding: &SceneBinding,
        camera: &Camera,
        lights: &[Light],
    ) -> Result<(Vec<[f32; 3]>, FrameReport), GpuError> {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        let report =
            ctx.checked(|| self.encode(ctx, &mut enc, scene, binding, camera, lights))??;
        let size = self.width as u64 * self.height as u64 * 12;
        enc.copy_buffer_to_buffer(&self.hdr, 0, &self.readback, 0, size);
        if let Some(t) = &self.timer {
            t.resolve(&mut enc);
        }
        ctx.queue.submit([enc.finish()]);
        let bytes = ctx.read_mapped(&self.readback, size)?;
        Ok((bytemuck::pod_collect_to_vec(&bytes), report))
    }
}

/// A scene's bind groups for one [`DirectRenderer`].
pub struct SceneBinding {
    shadow: wgpu::BindGroup,
    gbuffer: wgpu::BindGroup,
    shade: wgpu::BindGroup,
}

/// Borrowed views of a [`DirectRenderer`]'s G-buffer.
pub(crate) struct GBufferViews<'a> {
    pub depth: &'a wgpu::TextureView,
    pub normal: &'a wgpu::TextureView,
    pub albedo: &'a wgpu::TextureView,
    pub material: &'a wgpu::TextureView,
    pub view: &'a wgpu::Buffer,
}
