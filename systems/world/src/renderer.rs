//! The renderer the engine drives: plain frame inputs in, an HDR frame in
//! cd/m² out, behind the [`Renderer`] trait (the GPU renderer in the
//! walkthrough and in `eyelight render`; a test may supply its own).
//!
//! [`GpuRenderer`] uploads a scene model (`eyelight-scene`) once and renders
//! each frame with `eyelight-gpu`'s direct lighting and shadow maps and, by
//! default, the indirect light of cascaded light propagation volumes
//! (`eyelight_gpu::gi`: RSMs, injection, propagation, lookup), composed into
//! one HDR frame in cd/m². Emissive surfaces: a punctual light that stands in
//! for one (the scene's `stands_in_for`) lights the scene directly and
//! through its RSM, and the surface only shows its luminance; an emissive
//! surface no light stands in for is injected as VPLs where the camera sees
//! it (the camera surfels), so no light counts twice. Pixels that see no
//! surface show the scene's sky luminance (black without one); the sky lights
//! the scene only through a light that stands in for it.
//!
//! A frame may also carry illuminant evidence for white balance in the 3D
//! context ([`FrameIlluminants`]: emitter mask, surface irradiance, the
//! irradiance at the eye from the LPV and from a cube map), made on the GPU by
//! `eyelight_gpu::illuminant` when [`FrameInputs::illuminants`] asks for it
//! and only then; its passes are set up at the first frame that asks.

use anyhow::{bail, Context, Result};
use eyelight_gpu::frame::{Light as GpuLight, ObjectTransform, TextureData, NO_TEXTURE};
use eyelight_gpu::illuminant::{Evidence, IlluminantPass, Parts, DEFAULT_CUBE_SIZE};
use eyelight_gpu::{
    Camera as GpuCamera, DirectRenderer, FrameReport, GiPasses, GiSettings, GpuContext, Material,
    SceneBinding, SceneBuffers, SceneData, ShadowSettings, Vertex,
};
use eyelight_lpv::Cascade;
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{Camera, Light, LightKind, Scene};
use glam::{Mat4, Vec3};

/// What a renderer needs for one frame: plain data sampled by the world.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameInputs {
    pub camera: Camera,
    /// The lights that are on, with their sampled pose, colour and
    /// intensity.
    pub lights: Vec<Light>,
    /// The pose of each object of the scene, in [`ObjectIndex`] order.
    pub objects: Vec<ObjectPose>,
    /// The LPV cascades snapped around the camera (`eyelight_lpv::LpvConfig::cascades_around`),
    /// finest first; empty: the renderer snaps them itself.
    pub cascades: Vec<Cascade>,
    /// Which illuminant evidence the frame must carry besides its pixels
    /// ([`HdrFrame::illuminants`]); each part costs GPU work, so the world
    /// asks only for what the scenario's white balance reads.
    pub illuminants: IlluminantRequest,
}

/// Which parts of [`FrameIlluminants`] a frame must carry (all off by
/// default). A renderer that cannot make a requested part fails the frame
/// with an error naming it; it never leaves it out silently.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IlluminantRequest {
    /// [`FrameIlluminants::eye_lpv`].
    pub eye_lpv: bool,
    /// [`FrameIlluminants::eye_cube`].
    pub eye_cube: bool,
    /// [`FrameIlluminants::surface_irradiance`].
    pub surface_irradiance: bool,
    /// [`FrameIlluminants::emitter_mask`].
    pub emitter_mask: bool,
}

impl IlluminantRequest {
    /// Whether anything is requested.
    pub fn any(&self) -> bool {
        self.eye_lpv || self.eye_cube || self.surface_irradiance || self.emitter_mask
    }
}

/// Illuminant evidence that only a renderer has, for white balance in the
/// 3D context; each part is `None` (empty) unless
/// [`FrameInputs::illuminants`] requested it. Colours are linear Rec.709.
///
/// The GPU renderer computes each part on the GPU (`eyelight_gpu::illuminant`
/// holds the formulas and their sources) and only when asked: a frame that
/// asks for nothing records no extra pass ([`FrameReport::illuminant_passes`]
/// is 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameIlluminants {
    /// The irradiance at the eye over the hemisphere around the view
    /// direction (lx per channel), from the LPV's spherical harmonics at
    /// the eye position plus the direct light reaching the eye (Gruson,
    /// Ribardière & Cozot, Pacific Graphics 2013): the LPV lookup the
    /// surfaces use, at the eye, for a surface facing the view direction,
    /// plus `Σ I·max(0, cos θ)/d²` over the punctual lights, shadowed. The
    /// GPU renderer without indirect light cannot make it (an error).
    pub eye_lpv: Option<[f64; 3]>,
    /// The same irradiance from a small cube map rendered at the eye
    /// (6 × N² texels, N = 32 unless [`GpuRenderer::set_eye_cube_size`]
    /// says otherwise; view-aligned; the frame's own direct and indirect
    /// shading; exact texel solid angles), plus the same punctual part. The
    /// emission of a lamp's object is left out of the cube's texels: the
    /// lamp reaches the eye as its punctual stand-in.
    pub eye_cube: Option<[f64; 3]>,
    /// The irradiance before albedo (direct plus indirect, lx) averaged
    /// over the visible lit surfaces (after Wilkie & Weidlich, EGSR 2009):
    /// `Σ Y(E)·E / Σ Y(E)` over the pixels that see a non-emissive surface
    /// with irradiance luminance `Y(E) > 0`, so each surface counts as much
    /// as it is lit; sky, emitters and unlit surfaces are left out. Zeros
    /// when no pixel is lit.
    pub surface_irradiance: Option<[f64; 3]>,
    /// Per pixel (row-major, the frame's size): whether the pixel shows a
    /// light source — an emissive surface (as the frame's materials emit:
    /// a lamp switched off is not one) or, where no surface is, a sky of
    /// non-zero luminance; empty unless requested.
    pub emitter_mask: Vec<bool>,
}

/// An HDR frame: linear Rec.709, cd/m², row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrFrame {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
    /// What the renderer did (shadow layers, lights left unshadowed).
    pub report: FrameReport,
    /// The illuminant evidence [`FrameInputs::illuminants`] requested.
    pub illuminants: FrameIlluminants,
}

/// Renders frames of one scene at one size.
pub trait Renderer {
    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame>;

    /// Indirect light on or off for the next frames (a scenario's `changes`;
    /// `eyelight view`'s key). A renderer without indirect light ignores it.
    fn set_indirect(&mut self, _on: bool) {}

    /// The device a GPU renderer renders on and the buffer each frame ends
    /// in (`None`, the default: the frames exist only as
    /// [`HdrFrame::pixels`]).
    fn device_frame(&self) -> Option<DeviceFrame<'_>> {
        None
    }

    /// Whether the next [`Renderer::render`] reads its frame back into
    /// [`HdrFrame::pixels`] (the default, and what a renderer without a
    /// [`Renderer::device_frame`] always does); `false`: the pixels may be
    /// left empty, the frame staying on the device.
    fn set_read_back(&mut self, _read: bool) {}
}

/// A frame on the device ([`Renderer::device_frame`]): the renderer's own
/// device and queue, and its HDR frame buffer (3 f32 per pixel, linear
/// Rec.709 in cd/m², row-major, top row first; `COPY_SRC` usage), valid
/// after each [`Renderer::render`] until the next.
pub struct DeviceFrame<'a> {
    /// The frame's width and height in pixels.
    pub size: (u32, u32),
    pub device: &'a eyelight_gpu::wgpu::Device,
    pub queue: &'a eyelight_gpu::wgpu::Queue,
    pub hdr: &'a eyelight_gpu::wgpu::Buffer,
}

/// The objects of a scene (distinct [`eyelight_scene::Mesh::object`] names,
/// in order of first appearance) and their pivots.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectIndex {
    pub names: Vec<String>,
    pub pivots: Vec<Vec3>,
}

impl ObjectIndex {
    pub fn of(scene: &Scene) -> ObjectIndex {
        let mut idx = ObjectIndex {
            names: Vec::new(),
            pivots: Vec::new(),
        };
        for m in &scene.meshes {
            if !idx.names.contains(&m.object) {
                idx.names.push(m.object.clone());
                idx.pivots.push(m.pivot);
            }
        }
        idx
    }

    fn position(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or(0)
    }
}

/// The emissive objects that lights stand in for, as a table built once
/// per scene: each such light's name, its colour × intensity in the scene,
/// and the materials of its object.
///
/// A stand-in object's emission follows its light's dimmer and colour: each
/// frame, the materials of the object are scaled per channel by the light's
/// colour × intensity now over the same in the scene (0 when the light is
/// off, i.e. not among the frame's lights), and every other material by 1.
/// A lamp switched off stops glowing; one turned from 2000 K to 6500 K
/// glows white.
#[derive(Clone, Debug, PartialEq)]
pub struct StandIns {
    lights: Vec<(String, [f32; 3], Vec<usize>)>,
    materials: usize,
}

impl StandIns {
    pub fn of(scene: &Scene) -> StandIns {
        let rgb = |l: &Light| l.color.map(|c| c * l.intensity);
        let lights = scene
            .lights
            .iter()
            .filter_map(|l| {
                let object = l.stands_in_for.as_deref()?;
                let mut materials: Vec<usize> = scene
                    .meshes
                    .iter()
                    .filter(|m| m.object == object && m.material < scene.materials.len())
                    .map(|m| m.material)
                    .collect();
                materials.dedup();
                Some((l.name.clone(), rgb(l), materials))
            })
            .collect();
        StandIns {
            lights,
            materials: scene.materials.len(),
        }
    }

    /// The emission scale of every material in the frame `inputs`
    /// describe, written into `scales` (resized to the material count).
    pub fn scales_into(&self, inputs: &FrameInputs, scales: &mut Vec<[f32; 3]>) {
        scales.clear();
        scales.resize(self.materials, [1.0; 3]);
        for (name, base, materials) in &self.lights {
            let now = inputs
                .lights
                .iter()
                .find(|l| l.name == *name)
                .map_or([0.0; 3], |l| l.color.map(|c| c * l.intensity));
            let scale = [0, 1, 2].map(|c| {
                if base[c] > 0.0 {
                    (now[c] / base[c]).max(0.0)
                } else {
                    0.0
                }
            });
            for &m in materials {
                scales[m] = scale;
            }
        }
    }
}

/// The scene model as the GPU passes read it (identity object transforms).
/// An emissive material is flagged for injection as VPLs (`emission[3] = 1`)
/// unless a mesh using it belongs to an object a light stands in for.
pub fn scene_data(scene: &Scene, objects: &ObjectIndex) -> SceneData {
    let mut data = SceneData {
        materials: scene
            .materials
            .iter()
            .map(|m| Material {
                texture: m.albedo_texture.map_or(NO_TEXTURE, |t| t as u32),
                ..Material::new(m.albedo, m.emission)
            })
            .collect(),
        textures: scene
            .textures
            .iter()
            .map(|t| TextureData {
                width: t.width,
                height: t.height,
                rgba8: t.rgba8.clone(),
            })
            .collect(),
        objects: vec![ObjectTransform::new(Mat4::IDENTITY); objects.names.len().max(1)],
        ..SceneData::default()
    };
    for m in &scene.meshes {
        let base = data.vertices.len() as u32;
        let object = objects.position(&m.object) as u32;
        for i in 0..m.positions.len() {
            data.vertices.push(Vertex {
                position: m.positions[i].into(),
                normal: m.normals[i].into(),
                uv: m.uvs[i].into(),
                material: m.material as u32,
                object,
            });
        }
        data.indices.extend(m.indices.iter().map(|&i| base + i));
    }
    let stood_in: Vec<&str> = scene
        .lights
        .iter()
        .filter_map(|l| l.stands_in_for.as_deref())
        .collect();
    for (k, mat) in data.materials.iter_mut().enumerate() {
        let emits = mat.emission[..3].iter().any(|&e| e > 0.0);
        let covered = scene
            .meshes
            .iter()
            .any(|m| m.material == k && stood_in.contains(&m.object.as_str()));
        mat.emission[3] = if emits && !covered { 1.0 } else { 0.0 };
    }
    data
}

/// A bound on the flux (lm per colour) the flagged emissive surfaces of
/// `data` can inject as camera surfels: `5·π·L·A` summed over their triangles
/// (`π·L·A` from a Lambertian emitter of luminance L and area A; 5 for the
/// grazing-angle clamp of the camera surfels' area).
pub fn emissive_flux_bound(data: &SceneData) -> f32 {
    let mut sum = 0.0f64;
    for t in data.indices.chunks_exact(3) {
        let v = |i: u32| data.vertices[i as usize];
        let m = data.materials[v(t[0]).material as usize];
        if m.emission[3] < 0.5 {
            continue;
        }
        let p = |i: u32| Vec3::from(v(i).position);
        let area = 0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length() as f64;
        let peak = m.emission[..3].iter().fold(0.0f32, |a, &e| a.max(e)) as f64;
        sum += 5.0 * std::f64::consts::PI * peak * area;
    }
    sum as f32
}

/// A scene light as the shaders read it: colour (unit luminance) times
/// intensity (cd, or lx for directional lights).
/// The GPU light of a scene light; `objects` tells which object a stand-in
/// light sits inside (it casts no shadow of that light).
pub fn gpu_light(l: &Light, objects: &ObjectIndex) -> GpuLight {
    let i = Vec3::from(l.color) * l.intensity;
    let mut g = match l.kind {
        LightKind::Point => GpuLight::point(l.position, i),
        LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => GpuLight::spot(
            l.position,
            l.direction,
            i,
            inner_cone_angle,
            outer_cone_angle,
        ),
        LightKind::Directional => GpuLight::directional(l.direction, i),
    };
    g.range = l.range.unwrap_or(0.0);
    g.inside_object = l
        .stands_in_for
        .as_deref()
        .and_then(|o| objects.names.iter().position(|n| n == o))
        .map_or(eyelight_gpu::frame::NO_OBJECT, |i| i as u32);
    g
}

/// The GPU camera of a scene camera; an infinite far plane becomes
/// `far_default` metres.
pub fn gpu_camera(c: &Camera, far_default: f32) -> GpuCamera {
    GpuCamera {
        position: c.position,
        forward: c.forward(),
        up: c.rotation * Vec3::Y,
        fov_y: c.yfov,
        near: c.znear,
        far: c.zfar.unwrap_or(far_default),
    }
}

/// The model matrix of an object pose about `pivot`:
/// `p ↦ pivot + R (p − pivot) + t`.
pub fn pose_matrix(pose: &ObjectPose, pivot: Vec3) -> Mat4 {
    Mat4::from_translation(pivot + pose.translation)
        * Mat4::from_quat(pose.rotation)
        * Mat4::from_translation(-pivot)
}

/// The GPU renderer (direct lighting with shadow maps, and LPV indirect light
/// unless made without).
pub struct GpuRenderer {
    ctx: GpuContext,
    direct: DirectRenderer,
    gi: Option<GiPasses>,
    buffers: SceneBuffers,
    binding: SceneBinding,
    objects: ObjectIndex,
    far: f32,
    transforms: Vec<ObjectTransform>,
    lights: Vec<GpuLight>,
    /// The stand-ins, the materials as uploaded, the emission scales last
    /// applied, and the buffers a frame computes them into (kept: no
    /// allocation per frame).
    stand_ins: StandIns,
    materials: Vec<Material>,
    scales: Vec<[f32; 3]>,
    next_scales: Vec<[f32; 3]>,
    scaled: Vec<Material>,
    /// The illuminant-evidence passes, made at the first frame that asks
    /// for evidence (a walkthrough that never does pays nothing).
    illuminants: Option<IlluminantPass>,
    /// Texels per side of each face of the eye cube map.
    cube_size: u32,
    /// Whether the frames get the LPV's indirect light ([`Renderer::set_indirect`]).
    indirect: bool,
    /// Whether frames are read back to [`HdrFrame::pixels`]
    /// ([`Renderer::set_read_back`]).
    read_back: bool,
}

impl GpuRenderer {
    /// A device (see `eyelight_gpu_core::context` for how one is chosen), the
    /// scene uploaded, passes for `width × height` frames, with the default
    /// LPV indirect light fitted to the scene as its first camera sees it
    /// ([`fit_to_scene`]).
    pub fn new(scene: &Scene, width: u32, height: u32) -> Result<GpuRenderer> {
        let camera = scene.cameras.first().map_or(Vec3::ZERO, |c| c.position);
        let gi = fit_to_scene(Some(GiSettings::default()), scene, camera)?;
        Self::with_gi(scene, width, height, gi)
    }

    /// As [`GpuRenderer::new`], with indirect light of `gi` (`None`: direct
    /// light only).
    pub fn with_gi(
        scene: &Scene,
        width: u32,
        height: u32,
        gi: Option<GiSettings>,
    ) -> Result<GpuRenderer> {
        Self::with_shadows(scene, width, height, gi, ShadowSettings::default())
    }

    /// As [`GpuRenderer::with_gi`], with the shadow-map budget `shadows`
    /// (default: 24 layers of 1024²; `examples/skip_rules.rs` raises it to
    /// measure what the budget's rule costs).
    pub fn with_shadows(
        scene: &Scene,
        width: u32,
        height: u32,
        gi: Option<GiSettings>,
        shadows: ShadowSettings,
    ) -> Result<GpuRenderer> {
        Self::on_context(GpuContext::new()?, scene, width, height, gi, shadows)
    }

    /// As [`GpuRenderer::with_shadows`], on the device of `ctx` (one whose
    /// instance also presents a window: `GpuContext::with_instance`).
    pub fn on_context(
        ctx: GpuContext,
        scene: &Scene,
        width: u32,
        height: u32,
        gi: Option<GiSettings>,
        shadows: ShadowSettings,
    ) -> Result<GpuRenderer> {
        let sky = scene.sky.unwrap_or([0.0; 3]);
        let objects = ObjectIndex::of(scene);
        let data = scene_data(scene, &objects);
        if data.indices.is_empty() {
            bail!("the scene has no triangles to render");
        }
        let buffers = SceneBuffers::new(&ctx, &data).context("uploading the scene")?;
        let mut direct = DirectRenderer::with_shadows(&ctx, width, height, shadows)?;
        direct.set_sky(sky);
        let binding = direct.bind(&ctx, &buffers);
        let gi = match gi {
            Some(settings) => {
                let mut passes = GiPasses::new(
                    &ctx,
                    &direct,
                    &buffers,
                    settings,
                    emissive_flux_bound(&data),
                )
                .context("setting up the LPV passes")?;
                if settings.surface_samples {
                    passes
                        .set_surface_samples(&ctx, &buffers, &data)
                        .context("sampling the scene's surfaces for the LPV")?;
                }
                Some(passes)
            }
            None => None,
        };
        let far = scene
            .bounds()
            .map_or(1000.0, |b| (4.0 * b.size().length()).max(100.0));
        Ok(GpuRenderer {
            ctx,
            direct,
            gi,
            buffers,
            binding,
            far,
            transforms: Vec::with_capacity(objects.names.len()),
            lights: Vec::new(),
            objects,
            scales: vec![[1.0; 3]; data.materials.len()],
            materials: data.materials,
            stand_ins: StandIns::of(scene),
            next_scales: Vec::new(),
            scaled: Vec::new(),
            illuminants: None,
            cube_size: DEFAULT_CUBE_SIZE,
            indirect: true,
            read_back: true,
        })
    }

    /// Texels per side of each face of the eye cube map
    /// ([`FrameIlluminants::eye_cube`]), default 32; a multiple of 8 in
    /// 8..=1024. Takes effect at the next frame that asks for evidence.
    pub fn set_eye_cube_size(&mut self, n: u32) -> Result<()> {
        if n < 8 || !n.is_multiple_of(8) || n > 1024 {
            bail!("eye cube size {n}: must be a multiple of 8 in 8..=1024");
        }
        if n != self.cube_size {
            self.cube_size = n;
            self.illuminants = None;
        }
        Ok(())
    }

    /// The adapter, for reports.
    pub fn adapter(&self) -> String {
        self.ctx.describe()
    }

    /// The indirect term of the last frame alone (row-major RGB, cd/m²), or
    /// `None` without indirect light. Waits for the GPU.
    pub fn read_indirect(&self) -> Result<Option<Vec<[f32; 3]>>> {
        let Some(gi) = &self.gi else {
            return Ok(None);
        };
        let bytes = self.ctx.read_buffer(gi.indirect(), gi.indirect().size())?;
        let f: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(Some(
            f.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        ))
    }

    /// The objects in the order [`FrameInputs::objects`] lists them.
    pub fn objects(&self) -> &ObjectIndex {
        &self.objects
    }
}

impl Renderer for GpuRenderer {
    fn set_indirect(&mut self, on: bool) {
        self.indirect = on;
    }

    fn device_frame(&self) -> Option<DeviceFrame<'_>> {
        Some(DeviceFrame {
            size: self.direct.size(),
            device: &self.ctx.device,
            queue: &self.ctx.queue,
            hdr: self.direct.hdr(),
        })
    }

    fn set_read_back(&mut self, read: bool) {
        self.read_back = read;
    }

    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame> {
        let request = inputs.illuminants;
        let parts = Parts {
            emitter_mask: request.emitter_mask,
            surface_irradiance: request.surface_irradiance,
            eye_lpv: request.eye_lpv,
            eye_cube: request.eye_cube,
        };
        if parts.eye_lpv && self.gi.is_none() {
            bail!(
                "the eye-centred LPV illuminant (eye_lpv) needs indirect light; this renderer \
                 has none (gi off)"
            );
        }
        if parts.any() && self.illuminants.is_none() {
            self.illuminants = Some(
                IlluminantPass::new(
                    &self.ctx,
                    &self.direct,
                    &self.buffers,
                    self.gi.as_ref(),
                    self.cube_size,
                )
                .context("setting up the illuminant-evidence passes")?,
            );
        }
        self.direct.set_irradiance_output(parts.surface_irradiance);
        if !inputs.objects.is_empty() {
            if inputs.objects.len() != self.objects.names.len() {
                bail!(
                    "{} object poses for a scene of {} objects",
                    inputs.objects.len(),
                    self.objects.names.len()
                );
            }
            self.transforms.clear();
            for (pose, &pivot) in inputs.objects.iter().zip(&self.objects.pivots) {
                self.transforms
                    .push(ObjectTransform::new(pose_matrix(pose, pivot)));
            }
            self.buffers.update_objects(&self.ctx, &self.transforms)?;
        }
        self.stand_ins.scales_into(inputs, &mut self.next_scales);
        if self.next_scales != self.scales {
            self.scaled.clear();
            self.scaled
                .extend(self.materials.iter().zip(&self.next_scales).map(|(m, s)| {
                    let mut m = *m;
                    for (e, s) in m.emission.iter_mut().zip(s) {
                        *e *= s;
                    }
                    m
                }));
            self.buffers.update_materials(&self.ctx, &self.scaled)?;
            std::mem::swap(&mut self.scales, &mut self.next_scales);
        }
        self.lights.clear();
        let objects = &self.objects;
        self.lights
            .extend(inputs.lights.iter().map(|l| gpu_light(l, objects)));
        let camera = gpu_camera(&inputs.camera, self.far);
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        let mut report = self.ctx.checked(|| {
            self.direct.encode(
                &self.ctx,
                &mut enc,
                &self.buffers,
                &self.binding,
                &camera,
                &self.lights,
            )
        })??;
        let indirect = self.indirect;
        if let Some(gi) = self.gi.as_mut().filter(|_| indirect) {
            let config = gi.settings().config;
            let cascades = if inputs.cascades.is_empty() {
                config.cascades_around(camera.position)?
            } else {
                let ok = inputs.cascades.len() == config.cascades as usize
                    && inputs.cascades.iter().enumerate().all(|(k, c)| {
                        c.resolution == config.resolution
                            && c.cell_size == config.cell_size(k as u32)
                    });
                if !ok {
                    bail!(
                        "the frame's {} cascades do not match the renderer's {} of {}³ cells",
                        inputs.cascades.len(),
                        config.cascades,
                        config.resolution
                    );
                }
                inputs.cascades.clone()
            };
            let cam_bytes: Vec<f32> = [
                camera.position.to_array(),
                camera.forward.to_array(),
                camera.up.to_array(),
                [camera.fov_y, camera.near, camera.far],
            ]
            .concat();
            enc = self.ctx.checked(|| {
                gi.encode(
                    &self.ctx,
                    enc,
                    &self.buffers,
                    &self.lights,
                    &cascades,
                    bytemuck::cast_slice(&self.transforms),
                    bytemuck::cast_slice(&cam_bytes),
                    &mut report,
                )
            })??;
        }
        if let Some(pass) = &mut self.illuminants {
            report.illuminant_passes = self.ctx.checked(|| {
                pass.encode(
                    &self.ctx,
                    &mut enc,
                    &self.direct,
                    &self.buffers,
                    self.gi.as_ref(),
                    &camera,
                    self.lights.len() as u32,
                    parts,
                )
            })??;
        }
        // The copy to the read-back buffer is recorded either way (a copy on
        // the device); only a frame that is read back waits for it and maps it.
        self.direct.submit_with_readback(&self.ctx, enc);
        let pixels = if self.read_back {
            self.direct.read_frame(&self.ctx)?
        } else {
            Vec::new()
        };
        if let Some(gi) = self.gi.as_mut().filter(|_| indirect) {
            gi.finish(&self.ctx, &mut report)?;
        }
        let evidence = match &self.illuminants {
            Some(pass) if parts.any() => pass.read(&self.ctx)?,
            _ => Evidence::default(),
        };
        let (width, height) = self.direct.size();
        Ok(HdrFrame {
            width,
            height,
            pixels,
            report,
            illuminants: frame_illuminants(evidence),
        })
    }
}

/// The frame's evidence from the GPU's parts: each eye estimate is its
/// rendered (LPV or cube) irradiance plus the punctual lights' direct
/// illuminance at the eye.
fn frame_illuminants(e: Evidence) -> FrameIlluminants {
    let plus = |a: Option<[f64; 3]>| {
        a.zip(e.eye_direct)
            .map(|(a, d)| [a[0] + d[0], a[1] + d[1], a[2] + d[2]])
    };
    FrameIlluminants {
        eye_lpv: plus(e.eye_lpv_indirect),
        eye_cube: plus(e.eye_cube_rendered),
        surface_irradiance: e.surface.map(|s| s.mean),
        emitter_mask: e.emitter_mask,
    }
}

/// The one-line warning of a frame whose lights had VPLs and none reached
/// the light propagation volumes (every one outside every cascade's
/// interior: cells too small for the scene, or a camera far from it), so
/// its indirect term is zero: `None` when some VPL was injected, the frame
/// had no indirect light, or no VPL was dropped.
pub fn vpl_warning(report: &FrameReport) -> Option<String> {
    let ran = report.lpv_runs + report.lpv_skips > 0;
    (ran && report.vpls == 0 && report.vpl_outside > 0).then(|| {
        format!(
            "no VPL reached the light propagation volumes ({} outside every cascade's \
             interior): the indirect term is zero; larger cells (--lpv-cell-size) or more \
             cascades hold the scene",
            report.vpl_outside
        )
    })
}

/// `gi` with its finest LPV cell fitted to `scene` seen from `camera` (m):
/// `eyelight_lpv::LpvConfig::fitted_cell_size_near` over the scene's bounds
/// and the camera's surroundings ([`crate::probe::surroundings`]; the
/// rules and why are there). `None` stays `None`; a scene without geometry
/// keeps the configured size. What `eyelight render` (unless
/// `--lpv-cell-size` is given), the sweep and [`GpuRenderer::new`] use, so
/// they agree on the cascades; a walkthrough uses [`fit_to_walk`].
pub fn fit_to_scene(
    gi: Option<GiSettings>,
    scene: &Scene,
    camera: Vec3,
) -> Result<Option<GiSettings>> {
    fit_to_walk(gi, scene, camera, &[camera])
}

/// `gi` fitted to a walk through `scene` that starts at `start` and passes
/// `cameras` (m): the whole-scene cell from `start`
/// (`LpvConfig::fitted_cell_size`), made finer only when every camera of the
/// walk stands in surroundings that need finer cells, to the cell the most
/// open of them needs (one fixed cell serves the whole walk, so it is the
/// one the walk's widest place needs; a walk that comes into the open keeps
/// the whole-scene cell).
pub fn fit_to_walk(
    gi: Option<GiSettings>,
    scene: &Scene,
    start: Vec3,
    cameras: &[Vec3],
) -> Result<Option<GiSettings>> {
    let (Some(mut g), Some(b)) = (gi, scene.bounds()) else {
        return Ok(gi);
    };
    let whole = g
        .config
        .fitted_cell_size(b.min, b.max, start)
        .context("fitting the LPV cells to the scene")?;
    let bvh = eyelight_reference::bvh::Bvh::new(eyelight_reference::geometry::triangles(scene));
    let mut s = 0.0f32;
    for &c in cameras {
        let near = crate::probe::surroundings(&bvh, c);
        let sc = g
            .config
            .fitted_cell_size_near(b.min, b.max, start, near)
            .context("fitting the LPV cells to the scene")?;
        s = s.max(sc);
    }
    g.config.finest_cell_size = if cameras.is_empty() {
        whole
    } else {
        s.min(whole)
    };
    Ok(Some(g))
}

/// Most camera positions of a walkthrough [`scenario_gi`] probes (evenly
/// spaced ticks).
const WALK_PROBES: u64 = 256;

/// The GPU renderer settings of a walkthrough: the scenario's
/// `stages.renderer` ([`gi_settings_of`]) with the cells fitted to `scene`
/// along the walk ([`fit_to_walk`]: from the camera at tick 0, and at up to
/// [`WALK_PROBES`] evenly spaced ticks) — one derivation for `eyelight run`,
/// the world's cascade snapping and the tests, so the renderer and the
/// world agree on the cascades.
pub fn scenario_gi(
    scenario: &eyelight_scene::scenario::Scenario,
    scene: &Scene,
) -> Result<Option<GiSettings>> {
    let start = scenario.camera_at(0, scene).position;
    let ticks = scenario.ticks();
    let step = scenario.clock().step_ns;
    let n = ticks.clamp(1, WALK_PROBES);
    let cameras: Vec<Vec3> = (0..=n)
        .map(|k| {
            let tick = k * ticks / n;
            scenario.camera_at(tick * step, scene).position
        })
        .collect();
    fit_to_walk(
        gi_settings_of(&scenario.stages.renderer),
        scene,
        start,
        &cameras,
    )
}

/// The renderer settings of a scenario's `stages.renderer` (`None` for
/// `gi: Off`): cascades, cells per side, propagation iterations, occlusion,
/// bleeding dampening and RSM size; the rest keep [`GiSettings`]' defaults.
/// `gi: Auto` is resolved before (`crate::lpv_auto::resolve_scenario`
/// replaces it by `Lpv` or `Off`); unresolved, its fields are read as for
/// `Lpv`.
pub fn gi_settings_of(r: &eyelight_scene::scenario::RendererSettings) -> Option<GiSettings> {
    if r.gi == eyelight_scene::scenario::Gi::Off {
        return None;
    }
    let mut s = GiSettings::default();
    s.config.resolution = r.grid;
    s.config.cascades = r.cascades;
    s.config.blend_cells = s.config.blend_cells.min(r.grid as f32 / 4.0);
    s.propagation.iterations = r.iterations;
    s.propagation.occlusion = r.occlusion;
    s.lookup.dampen = r.dampening;
    s.rsm.size = r.rsm_size;
    Some(s)
}

/// A frame size `WIDTHxHEIGHT` (also `×` or `X`), each 1..=16384: the grammar of every
/// command's `--size` and of the examples' size arguments; the error says what is wrong.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT (e.g. 1280x720)"))?;
    let p = |v: &str| -> Result<u32, String> {
        match v.trim().parse::<u32>() {
            Ok(n) if (1..=16384).contains(&n) => Ok(n),
            _ => Err(format!("'{v}' in '{s}' is not a size of 1 to 16384 pixels")),
        }
    };
    Ok((p(w)?, p(h)?))
}
