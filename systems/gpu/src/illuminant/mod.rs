//! Illuminant evidence for white balance in the 3D context, computed on the GPU from a frame
//! the direct and indirect passes have just encoded; each part is recorded only when asked for
//! ([`Parts`]) and read back as a few numbers (the mask as one bit per pixel).
//!
//! - **Emitter mask**: per pixel, whether it shows a light source: a surface whose material
//!   emits (any emission channel > 0, as the frame's material table holds it: a lamp dimmed to
//!   off stops counting), or, where no surface is, a sky of non-zero luminance (a sky is a
//!   light source too; a black sky, or none, shows nothing and is not in the mask). Image
//!   statistics leave these pixels out: their colour is a light's, not a reflection of one.
//! - **Surface irradiance**, after Wilkie & Weidlich, "A robust illumination estimate for
//!   chromatic adaptation in rendered images" (EGSR 2009): the light the visible surfaces
//!   receive, before their albedo colours it — each pixel's irradiance `E` (lx, RGB: the
//!   shading's direct `E` plus the LPV's indirect `E`, [`DirectRenderer::irradiance`]) —
//!   reduced to `Σ Y(E)·E / Σ Y(E)` over the pixels that see a non-emissive surface with
//!   `Y(E) > 0`, `Y` the Rec.709 luminance. The weight `Y(E)` makes lit surfaces count in
//!   proportion to how lit they are (a sunlit wall outweighs the shadowed corner); unlit
//!   surfaces, sky and emitters are left out (`surface.wgsl`).
//! - **Eye-centred**, after Gruson, Ribardière & Cozot, "Eye-centred color adaptation in
//!   global illumination" (Computer Graphics Forum 32(7), Pacific Graphics 2013): the
//!   irradiance at the eye over the hemisphere around the view direction `v`,
//!   `E = ∫ L(ω) cos θ dω`, in two forms, each plus the punctual lights' direct illuminance at
//!   the eye `Σ I·max(0, cos θ)/d²`, shadowed by their shadow maps as the shading does
//!   (`shade.wgsl`'s `eye_direct`; a punctual light is a delta in direction that no rendered
//!   view shows):
//!   - *LPV*: the LPV's SH irradiance at the eye for a surface facing `v` — the surfaces' own
//!     lookup and cascade blend (`lookup.wgsl`'s `eye_lpv`, the mirror of
//!     `eyelight_lpv::eye_irradiance`). One invocation: nearly free.
//!   - *Cube*: a view-aligned cube map of `N²` texels per face rendered at the eye with the
//!     frame's own G-buffer, shading (shadow maps) and LPV composition, reduced with each
//!     texel's exact projected solid angle ([`cube`]). The emission of a material a punctual
//!     light stands in for is taken out of its texels: that lamp reaches the eye as its
//!     punctual light.
//!
//! Determinism: every sum has a fixed order (sequential runs, fixed trees, partials added in
//! index order); reruns give the same bits. Nothing is allocated per frame on the device.

pub mod cube;

use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{
    compute_pipeline, layouts, shader, storage_entry, texture_entry, texture_entry_dim,
    uniform_entry,
};
use crate::direct::{DirectRenderer, SceneBuffers, SHADE_SHADER};
use crate::frame::Camera;
use crate::gi::GiPasses;
use crate::lpv::LOOKUP_SHADER;
use bytemuck::{Pod, Zeroable};
use cube::EyeCube;

pub use cube::{texel_weights, CUBE_SHADER, DEFAULT_CUBE_SIZE};

/// The surface-estimate and mask shader.
pub const SURFACE_SHADER: &str = include_str!("surface.wgsl");

/// Which parts of the evidence a frame computes (all off by default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Parts {
    pub emitter_mask: bool,
    pub surface_irradiance: bool,
    pub eye_lpv: bool,
    pub eye_cube: bool,
}

impl Parts {
    /// Whether any part is asked for.
    pub fn any(&self) -> bool {
        self.emitter_mask || self.surface_irradiance || self.eye_lpv || self.eye_cube
    }
}

/// The render-based estimate of one frame (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceIrradiance {
    /// `Σ Y(E)·E / Σ Y(E)`, lx per channel (linear Rec.709); zeros when no pixel is lit.
    pub mean: [f64; 3],
    /// Pixels that entered the sum (non-emissive surfaces with `Y(E) > 0`).
    pub lit_pixels: u32,
    /// `Σ Y(E)` over them, lx·pixels.
    pub weight: f64,
}

/// The evidence of one frame; each part `None` (empty) unless asked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evidence {
    /// Row-major, top row first: whether each pixel shows a light source.
    pub emitter_mask: Vec<bool>,
    pub surface: Option<SurfaceIrradiance>,
    /// The punctual lights' shadowed illuminance at the eye, lx (with either eye part).
    pub eye_direct: Option<[f64; 3]>,
    /// The LPV's irradiance at the eye for a surface facing the view direction, lx.
    pub eye_lpv_indirect: Option<[f64; 3]>,
    /// The cube map's irradiance at the eye, lx, without the punctual part.
    pub eye_cube_rendered: Option<[f64; 3]>,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct SurfaceParams {
    info: [u32; 4],
    sky: [f32; 4],
    counts: [u32; 4],
}

/// Byte offsets of the parts in the results buffer (storage bindings start 256-byte aligned).
const SURFACE_AT: u64 = 0;
const EYE_DIRECT_AT: u64 = 256;
const EYE_LPV_AT: u64 = 512;
const EYE_CUBE_AT: u64 = 768;
const RESULTS_BYTES: u64 = 1024;

/// The evidence passes for one scene, frame size and renderer.
pub struct IlluminantPass {
    size: (u32, u32),
    words: u32,
    groups: u32,
    params: wgpu::Buffer,
    mask: wgpu::Buffer,
    mask_readback: wgpu::Buffer,
    results: wgpu::Buffer,
    results_readback: wgpu::Buffer,
    classify: wgpu::ComputePipeline,
    finish: wgpu::ComputePipeline,
    surface_group: wgpu::BindGroup,
    eye_direct: wgpu::ComputePipeline,
    eye_direct_group: wgpu::BindGroup,
    eye_lpv: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    cube: EyeCube,
    sentinel: [f32; (RESULTS_BYTES / 4) as usize],
    last: Parts,
}

impl IlluminantPass {
    /// Passes over `direct`'s frames of `scene`, with `gi`'s indirect light when the frame has
    /// it, and an eye cube map of `cube_size²` texels per face (a multiple of 8, e.g.
    /// [`DEFAULT_CUBE_SIZE`]).
    pub fn new(
        ctx: &GpuContext,
        direct: &DirectRenderer,
        scene: &SceneBuffers,
        gi: Option<&GiPasses>,
        cube_size: u32,
    ) -> Result<IlluminantPass, GpuError> {
        let (w, h) = direct.size();
        let pixels = w as u64 * h as u64;
        let words = pixels.div_ceil(32) as u32;
        let groups = words.div_ceil(64);
        let d = &ctx.device;
        let lookup = gi.map(|g| g.lookup());
        let (results, results_readback, mask, mask_readback, params, partials) = {
            use wgpu::BufferUsages as U;
            let buf = |label, size: u64, usage| {
                d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: size.max(16),
                    usage,
                    mapped_at_creation: false,
                })
            };
            (
                buf(
                    "illuminant results",
                    RESULTS_BYTES,
                    U::STORAGE | U::COPY_SRC | U::COPY_DST,
                ),
                buf(
                    "illuminant results readback",
                    RESULTS_BYTES,
                    U::MAP_READ | U::COPY_DST,
                ),
                buf("emitter mask", words as u64 * 4, U::STORAGE | U::COPY_SRC),
                buf(
                    "emitter mask readback",
                    words as u64 * 4,
                    U::MAP_READ | U::COPY_DST,
                ),
                buf(
                    "illuminant params",
                    std::mem::size_of::<SurfaceParams>() as u64,
                    U::UNIFORM | U::COPY_DST,
                ),
                buf("illuminant partials", groups as u64 * 32, U::STORAGE),
            )
        };
        let cube = EyeCube::new(
            ctx,
            cube_size,
            direct,
            scene,
            lookup,
            (&results, EYE_CUBE_AT),
        )?;
        ctx.checked(|| {
            use wgpu::ShaderStages as S;
            let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
            let slice = |offset, size| {
                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &results,
                    offset,
                    size: std::num::NonZeroU64::new(size),
                })
            };
            let g = direct.gbuffer();

            let module = shader(d, "illuminant/surface.wgsl", SURFACE_SHADER);
            let (surface_layout, layout) = layouts(
                d,
                "illuminant surface",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    texture_entry(2, wgpu::TextureSampleType::Uint),
                    storage_entry(3, S::COMPUTE, true),
                    storage_entry(4, S::COMPUTE, false),
                    storage_entry(5, S::COMPUTE, false),
                    storage_entry(6, S::COMPUTE, false),
                ],
            );
            let classify = compute_pipeline(d, "illuminant classify", &layout, &module, "classify");
            let finish = compute_pipeline(d, "illuminant finish", &layout, &module, "finish");
            let surface_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("illuminant surface"),
                layout: &surface_layout,
                entries: &[
                    entry(0, params.as_entire_binding()),
                    entry(1, scene.materials.as_entire_binding()),
                    entry(2, wgpu::BindingResource::TextureView(g.material)),
                    entry(3, direct.irradiance().as_entire_binding()),
                    entry(4, mask.as_entire_binding()),
                    entry(5, partials.as_entire_binding()),
                    entry(6, slice(SURFACE_AT, 32)),
                ],
            });

            let module = shader(d, "direct/shade.wgsl (eye_direct)", SHADE_SHADER);
            let (eye_layout, layout) = layouts(
                d,
                "illuminant eye direct",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(2, S::COMPUTE, true),
                    texture_entry_dim(
                        8,
                        wgpu::TextureSampleType::Depth,
                        wgpu::TextureViewDimension::D2Array,
                    ),
                    storage_entry(9, S::COMPUTE, true),
                    storage_entry(10, S::COMPUTE, true),
                    storage_entry(12, S::COMPUTE, false),
                ],
            );
            let eye_direct =
                compute_pipeline(d, "illuminant eye direct", &layout, &module, "eye_direct");
            let (lights, shadow_array, shadow_views, shadow_params) = direct.light_bindings();
            let eye_direct_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("illuminant eye direct"),
                layout: &eye_layout,
                entries: &[
                    entry(0, g.view.as_entire_binding()),
                    entry(2, lights.as_entire_binding()),
                    entry(8, wgpu::BindingResource::TextureView(shadow_array)),
                    entry(9, shadow_views.as_entire_binding()),
                    entry(10, shadow_params.as_entire_binding()),
                    entry(12, slice(EYE_DIRECT_AT, 16)),
                ],
            });

            let eye_lpv = lookup.map(|lookup| {
                let module = shader(d, "lpv/lookup.wgsl (eye_lpv)", LOOKUP_SHADER);
                let (lpv_layout, layout) = layouts(
                    d,
                    "illuminant eye lpv",
                    &[
                        uniform_entry(0, S::COMPUTE),
                        storage_entry(1, S::COMPUTE, true),
                        storage_entry(3, S::COMPUTE, false),
                        uniform_entry(4, S::COMPUTE),
                    ],
                );
                let pipeline =
                    compute_pipeline(d, "illuminant eye lpv", &layout, &module, "eye_lpv");
                let (grid, volumes) = lookup.grid_and_volumes();
                let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("illuminant eye lpv"),
                    layout: &lpv_layout,
                    entries: &[
                        entry(0, grid.as_entire_binding()),
                        entry(1, volumes.as_entire_binding()),
                        entry(3, slice(EYE_LPV_AT, 16)),
                        entry(4, g.view.as_entire_binding()),
                    ],
                });
                (pipeline, group)
            });
            IlluminantPass {
                size: (w, h),
                words,
                groups,
                params,
                mask,
                mask_readback,
                results,
                results_readback,
                classify,
                finish,
                surface_group,
                eye_direct,
                eye_direct_group,
                eye_lpv,
                cube,
                sentinel: [f32::NAN; (RESULTS_BYTES / 4) as usize],
                last: Parts::default(),
            }
        })
    }

    /// Texels per side of each face of the eye cube map.
    pub fn cube_size(&self) -> u32 {
        self.cube.size()
    }

    /// Records the `parts` of the frame `direct` (and `gi`, the same passes this pass was made
    /// with) encoded into `enc` for `camera` under `lights` lights, and the copies of their
    /// results; returns the compute and raster passes recorded (0 when nothing is asked).
    /// The surface irradiance needs the frame encoded with
    /// [`DirectRenderer::set_irradiance_output`] on; the LPV eye estimate needs indirect
    /// light.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        direct: &DirectRenderer,
        scene: &SceneBuffers,
        gi: Option<&GiPasses>,
        camera: &Camera,
        lights: u32,
        parts: Parts,
    ) -> Result<u32, GpuError> {
        self.last = parts;
        if !parts.any() {
            return Ok(0);
        }
        if direct.size() != self.size {
            return Err(GpuError::Unsupported(format!(
                "illuminant passes for {:?} frames given a {:?} renderer",
                self.size,
                direct.size()
            )));
        }
        if parts.surface_irradiance && !direct.irradiance_output() {
            return Err(GpuError::Unsupported(
                "the surface irradiance of a frame encoded without the irradiance output".into(),
            ));
        }
        if parts.eye_lpv && (self.eye_lpv.is_none() || gi.is_none()) {
            return Err(GpuError::Unsupported(
                "the LPV eye irradiance of a frame without indirect light".into(),
            ));
        }
        ctx.queue
            .write_buffer(&self.results, 0, bytemuck::cast_slice(&self.sentinel));
        let mut passes = 0;
        if parts.emitter_mask || parts.surface_irradiance {
            let sky = direct.sky();
            let flags = parts.emitter_mask as u32 | (parts.surface_irradiance as u32) << 1;
            let p = SurfaceParams {
                info: [self.size.0, self.size.1, flags, self.words],
                sky: [sky[0], sky[1], sky[2], 0.0],
                counts: [self.groups, 0, 0, 0],
            };
            ctx.queue
                .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("illuminant classify"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.classify);
            pass.set_bind_group(0, &self.surface_group, &[]);
            pass.dispatch_workgroups(self.groups, 1, 1);
            passes += 1;
            drop(pass);
            if parts.surface_irradiance {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("illuminant finish"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.finish);
                pass.set_bind_group(0, &self.surface_group, &[]);
                pass.dispatch_workgroups(1, 1, 1);
                passes += 1;
            }
        }
        if parts.eye_lpv || parts.eye_cube {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("illuminant eye"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.eye_direct);
            pass.set_bind_group(0, &self.eye_direct_group, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            passes += 1;
            if parts.eye_lpv {
                if let Some((pipeline, group)) = &self.eye_lpv {
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, group, &[]);
                    pass.dispatch_workgroups(1, 1, 1);
                    passes += 1;
                }
            }
        }
        if parts.eye_cube {
            let lookup = gi.map(|g| g.lookup());
            passes += self
                .cube
                .encode(ctx, enc, direct, scene, lookup, camera, lights);
        }
        enc.copy_buffer_to_buffer(&self.results, 0, &self.results_readback, 0, RESULTS_BYTES);
        if parts.emitter_mask {
            enc.copy_buffer_to_buffer(&self.mask, 0, &self.mask_readback, 0, self.mask.size());
        }
        Ok(passes)
    }

    /// Reads the parts the last [`Self::encode`] recorded, after its encoder was submitted
    /// (waits for the GPU). A part the GPU left unwritten is an error, never a value.
    pub fn read(&self, ctx: &GpuContext) -> Result<Evidence, GpuError> {
        let parts = self.last;
        let mut out = Evidence::default();
        if !parts.any() {
            return Ok(out);
        }
        let bytes = ctx.read_mapped(&self.results_readback, RESULTS_BYTES)?;
        let f = |at: u64| -> Result<[f64; 3], GpuError> {
            let v: [f32; 4] = bytemuck::pod_read_unaligned(&bytes[at as usize..at as usize + 16]);
            if v[..3].iter().all(|x| x.is_finite()) {
                Ok([v[0] as f64, v[1] as f64, v[2] as f64])
            } else {
                Err(GpuError::Readback(format!(
                    "illuminant result at byte {at} not written or not finite: {v:?}"
                )))
            }
        };
        if parts.surface_irradiance {
            let sum: [f32; 4] = bytemuck::pod_read_unaligned(&bytes[..16]);
            let count: [u32; 4] = bytemuck::pod_read_unaligned(&bytes[16..32]);
            if !sum.iter().all(|x| x.is_finite()) {
                return Err(GpuError::Readback(format!(
                    "surface irradiance not written or not finite: {sum:?}"
                )));
            }
            let weight = sum[3] as f64;
            let mean = if weight > 0.0 {
                [0, 1, 2].map(|c| sum[c] as f64 / weight)
            } else {
                [0.0; 3]
            };
            out.surface = Some(SurfaceIrradiance {
                mean,
                lit_pixels: count[0],
                weight,
            });
        }
        if parts.eye_lpv || parts.eye_cube {
            out.eye_direct = Some(f(EYE_DIRECT_AT)?);
        }
        if parts.eye_lpv {
            out.eye_lpv_indirect = Some(f(EYE_LPV_AT)?);
        }
        if parts.eye_cube {
            out.eye_cube_rendered = Some(f(EYE_CUBE_AT)?);
        }
        if parts.emitter_mask {
            let words = ctx.read_mapped(&self.mask_readback, self.mask.size())?;
            let words: &[u32] = bytemuck::cast_slice(&words);
            let n = self.size.0 as usize * self.size.1 as usize;
            out.emitter_mask = (0..n).map(|i| words[i / 32] >> (i % 32) & 1 == 1).collect();
        }
        Ok(out)
    }
}
