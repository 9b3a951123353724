//! The eye's cube map: six `N × N` faces at the eye, aligned with the view (forward, back,
//! right, left, up, down), rendered with the camera's own passes (G-buffer, direct shading
//! with the frame's shadow maps, LPV composition), and its reduction to the irradiance over the
//! hemisphere around the view direction (`cube.wgsl`).
//!
//! **Texel weights.** A face at unit distance with texel coordinates `(x, y) ∈ [−1, 1]²`
//! (direction `d = f + x·s + y·u`, `r² = 1 + x² + y²`) has `dω = dx dy / r³`. The weight of a
//! texel is its projected solid angle about the view direction `v`, `W = ∫ max(0, cos θ) dω`,
//! in closed form:
//!
//! - the face facing `v` (`cos θ = 1/r`): `∫∫ dx dy / (1 + x² + y²)²` = the corner sum of
//!   `G(x, y) = x/(2√(1+x²))·atan(y/√(1+x²)) + y/(2√(1+y²))·atan(x/√(1+y²))`;
//! - a side face, with `c` the texel coordinate along `v` and `b` the other (`cos θ = c/r`):
//!   `∫∫ c / (1 + b² + c²)² db dc = ½ (H(c₀) − H(c₁))` over `c ∈ [max(c₀, 0), c₁]`, with
//!   `H(c) = (atan(b₁/a) − atan(b₀/a))/a`, `a = √(1 + c²)`;
//! - the face behind: 0.
//!
//! Summed over the cube the weights give `π` (the cosine integral over a hemisphere); the
//! shading's texel value `L` at the texel centre stands for the texel (its only
//! discretisation). `N` is even (the side faces split at `c = 0` on a texel boundary) and a
//! multiple of 8 (each face's slice of the shared output buffer starts 256-byte aligned).

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{
    compute_pipeline, draw_scene, layouts, shader, storage_entry, texture_entry_dim, uniform_entry,
    DEPTH_FORMAT,
};
use crate::direct::{DirectRenderer, SceneBuffers, ViewUniform, GBUFFER_FORMATS};
use crate::frame::{Camera, NO_OBJECT};
use crate::lpv::LpvLookupPass;
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// The cube-reduction shader.
pub const CUBE_SHADER: &str = include_str!("cube.wgsl");

/// Texels per side of each face of the eye's cube map by default: 32 (6 × 32² = 6144 texels;
/// the texel at the centre of the forward face spans 3.6°).
pub const DEFAULT_CUBE_SIZE: u32 = 32;

/// The view-aligned faces as (forward, up) in the camera basis `(f, s, u)`: forward, back,
/// right, left, up, down.
fn face_axes(f: Vec3, s: Vec3, u: Vec3) -> [(Vec3, Vec3); 6] {
    [(f, u), (-f, u), (s, u), (-s, u), (u, -f), (-u, f)]
}

fn g_front(x: f64, y: f64) -> f64 {
    let ax = (1.0 + x * x).sqrt();
    let ay = (1.0 + y * y).sqrt();
    x / (2.0 * ax) * (y / ax).atan() + y / (2.0 * ay) * (x / ay).atan()
}

fn h_side(c: f64, b0: f64, b1: f64) -> f64 {
    let a = (1.0 + c * c).sqrt();
    ((b1 / a).atan() - (b0 / a).atan()) / a
}

/// The projected solid angle about `v` (sr) of each texel of the faces `face_axes` gives for
/// the basis `(f, s, u)` (`v = f`), face by face, rows top first, texel centres at
/// `x = (i + ½)·2/N − 1` to the right and `y = 1 − (j + ½)·2/N` up (module documentation).
/// Their sum is `π`.
pub fn texel_weights(n: u32) -> Vec<f64> {
    // The faces' orientation relative to the view is that of any right-handed camera basis:
    // take the one of a camera looking along +z with +y up.
    let (f, s, u) = Camera {
        position: Vec3::ZERO,
        forward: Vec3::Z,
        up: Vec3::Y,
        fov_y: 1.0,
        near: 0.1,
        far: 1.0,
    }
    .basis();
    let mut w = Vec::with_capacity(6 * (n * n) as usize);
    let edge = |k: u32| -1.0 + 2.0 * k as f64 / n as f64;
    for (forward, up) in face_axes(f, s, u) {
        let cam = Camera {
            position: Vec3::ZERO,
            forward,
            up,
            fov_y: std::f32::consts::FRAC_PI_2,
            near: 0.1,
            far: 1.0,
        };
        let (ff, fs, fu) = cam.basis();
        // Components of v along the face's forward, right and up (each −1, 0 or 1).
        let (af, as_, au) = (
            ff.dot(f).round() as i32,
            fs.dot(f).round() as i32,
            fu.dot(f).round() as i32,
        );
        for j in 0..n {
            // Rows top first: row j spans y from 1 − 2(j+1)/N to 1 − 2j/N.
            let (y0, y1) = (-edge(j + 1), -edge(j));
            for i in 0..n {
                let (x0, x1) = (edge(i), edge(i + 1));
                let weight = if af == 1 {
                    g_front(x1, y1) - g_front(x0, y1) - g_front(x1, y0) + g_front(x0, y0)
                } else if af == -1 {
                    0.0
                } else {
                    // c along v, b across.
                    let (c0, c1, b0, b1) = if as_ != 0 {
                        let (a, b) = (as_ as f64 * x0, as_ as f64 * x1);
                        (a.min(b), a.max(b), y0, y1)
                    } else {
                        let (a, b) = (au as f64 * y0, au as f64 * y1);
                        (a.min(b), a.max(b), x0, x1)
                    };
                    if c1 <= 0.0 {
                        0.0
                    } else {
                        let c0 = c0.max(0.0);
                        0.5 * (h_side(c0, b0, b1) - h_side(c1, b0, b1))
                    }
                };
                w.push(weight);
            }
        }
    }
    w
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CubeParams {
    info: [u32; 4],
}

/// The cube map's targets, views and bind groups, made once.
pub(crate) struct EyeCube {
    n: u32,
    views: Vec<wgpu::Buffer>,
    depth: Vec<wgpu::TextureView>,
    targets: Vec<[wgpu::TextureView; 3]>,
    gbuffer_groups: Vec<wgpu::BindGroup>,
    shade_groups: Vec<wgpu::BindGroup>,
    compose_groups: Vec<wgpu::BindGroup>,
    reduce_pipeline: wgpu::ComputePipeline,
    reduce_group: wgpu::BindGroup,
    uniforms: [ViewUniform; 6],
}

impl EyeCube {
    /// Resources for faces of `n × n` texels over `direct`'s passes (and `lookup`'s
    /// composition, when the frame has indirect light), writing the reduced irradiance into
    /// `out` (16 bytes at `offset`).
    pub(crate) fn new(
        ctx: &GpuContext,
        n: u32,
        direct: &DirectRenderer,
        scene: &SceneBuffers,
        lookup: Option<&LpvLookupPass>,
        out: (&wgpu::Buffer, u64),
    ) -> Result<EyeCube, GpuError> {
        if n < 8 || !n.is_multiple_of(8) || n > 1024 {
            return Err(GpuError::Unsupported(format!(
                "an eye cube map of {n}² texels per face (a multiple of 8 in 8..=1024 needed)"
            )));
        }
        let d = &ctx.device;
        let face_bytes = n as u64 * n as u64 * 12;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            let array = |label, format| {
                d.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: n,
                        height: n,
                        depth_or_array_layers: 6,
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
            let layer = |t: &wgpu::Texture, k: u32| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: k,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            };
            let depth_t = array("eye cube depth", DEPTH_FORMAT);
            let tex: Vec<wgpu::Texture> =
                ["eye cube normal", "eye cube albedo", "eye cube material"]
                    .iter()
                    .zip(GBUFFER_FORMATS)
                    .map(|(l, f)| array(l, f))
                    .collect();
            let depth: Vec<wgpu::TextureView> = (0..6).map(|k| layer(&depth_t, k)).collect();
            let targets: Vec<[wgpu::TextureView; 3]> = (0..6)
                .map(|k| [layer(&tex[0], k), layer(&tex[1], k), layer(&tex[2], k)])
                .collect();
            let material_array = tex[2].create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            });
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let views: Vec<wgpu::Buffer> = (0..6)
                .map(|_| {
                    buf(
                        "eye cube view",
                        std::mem::size_of::<ViewUniform>() as u64,
                        U::UNIFORM | U::COPY_DST,
                    )
                })
                .collect();
            let faces = buf("eye cube faces", 6 * face_bytes, U::STORAGE | U::COPY_SRC);
            let indirect = buf("eye cube indirect", 6 * face_bytes, U::STORAGE);
            // The shading's per-pixel irradiance output: never written for the cube (its views
            // keep the flag off), bound because the layout has it.
            let unused = buf("eye cube unused irradiance", 16, U::STORAGE);
            fn range(b: &wgpu::Buffer, k: u64, face_bytes: u64) -> wgpu::BindingResource<'_> {
                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: b,
                    offset: k * face_bytes,
                    size: std::num::NonZeroU64::new(face_bytes),
                })
            }
            let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
            let tv = wgpu::BindingResource::TextureView;
            let (_, gbuffer_layout) = direct.gbuffer_pipeline();
            let (_, shade_layout) = direct.shade_pipeline();
            let (lights, shadow_array, shadow_views, shadow_params) = direct.light_bindings();
            let mut gbuffer_groups = Vec::with_capacity(6);
            let mut shade_groups = Vec::with_capacity(6);
            let mut compose_groups = Vec::with_capacity(6);
            for k in 0..6usize {
                let [normal, albedo, material] = &targets[k];
                gbuffer_groups.push(d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("eye cube gbuffer"),
                    layout: gbuffer_layout,
                    entries: &[
                        entry(0, views[k].as_entire_binding()),
                        entry(1, scene.objects.as_entire_binding()),
                        entry(2, scene.materials.as_entire_binding()),
                        entry(3, scene.textures.as_entire_binding()),
                        entry(4, scene.texels.as_entire_binding()),
                        entry(5, scene.srgb.as_entire_binding()),
                    ],
                }));
                shade_groups.push(d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("eye cube shade"),
                    layout: shade_layout,
                    entries: &[
                        entry(0, views[k].as_entire_binding()),
                        entry(1, scene.materials.as_entire_binding()),
                        entry(2, lights.as_entire_binding()),
                        entry(3, tv(&depth[k])),
                        entry(4, tv(normal)),
                        entry(5, tv(albedo)),
                        entry(6, tv(material)),
                        entry(7, range(&faces, k as u64, face_bytes)),
                        entry(8, tv(shadow_array)),
                        entry(9, shadow_views.as_entire_binding()),
                        entry(10, shadow_params.as_entire_binding()),
                        entry(11, unused.as_entire_binding()),
                    ],
                }));
                if let Some(lookup) = lookup {
                    let (_, compose_layout) = lookup.compose_pipeline();
                    let (grid, volumes) = lookup.grid_and_volumes();
                    compose_groups.push(d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("eye cube compose"),
                        layout: compose_layout,
                        entries: &[
                            entry(0, grid.as_entire_binding()),
                            entry(1, volumes.as_entire_binding()),
                            entry(4, views[k].as_entire_binding()),
                            entry(5, tv(&depth[k])),
                            entry(6, tv(normal)),
                            entry(7, tv(albedo)),
                            entry(8, tv(material)),
                            entry(9, range(&faces, k as u64, face_bytes)),
                            entry(10, range(&indirect, k as u64, face_bytes)),
                            entry(11, unused.as_entire_binding()),
                            entry(12, lookup.fine_geometry().as_entire_binding()),
                        ],
                    }));
                }
            }
            let weights: Vec<f32> = texel_weights(n).iter().map(|&w| w as f32).collect();
            let weights = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("eye cube weights"),
                contents: bytemuck::cast_slice(&weights),
                usage: U::STORAGE,
            });
            let total = 6 * n * n;
            let params = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("eye cube params"),
                contents: bytemuck::bytes_of(&CubeParams {
                    info: [n, total, total.div_ceil(64), 0],
                }),
                usage: U::UNIFORM,
            });
            use wgpu::ShaderStages as S;
            let (reduce_layout, layout) = layouts(
                d,
                "eye cube reduce",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    texture_entry_dim(
                        2,
                        wgpu::TextureSampleType::Uint,
                        wgpu::TextureViewDimension::D2Array,
                    ),
                    storage_entry(3, S::COMPUTE, true),
                    storage_entry(4, S::COMPUTE, true),
                    storage_entry(5, S::COMPUTE, false),
                ],
            );
            let module = shader(d, "illuminant/cube.wgsl", CUBE_SHADER);
            let reduce_pipeline =
                compute_pipeline(d, "eye cube reduce", &layout, &module, "reduce");
            let reduce_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("eye cube reduce"),
                layout: &reduce_layout,
                entries: &[
                    entry(0, params.as_entire_binding()),
                    entry(1, scene.materials.as_entire_binding()),
                    entry(2, tv(&material_array)),
                    entry(3, faces.as_entire_binding()),
                    entry(4, weights.as_entire_binding()),
                    entry(
                        5,
                        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: out.0,
                            offset: out.1,
                            size: std::num::NonZeroU64::new(16),
                        }),
                    ),
                ],
            });
            EyeCube {
                n,
                views,
                depth,
                targets,
                gbuffer_groups,
                shade_groups,
                compose_groups,
                reduce_pipeline,
                reduce_group,
                uniforms: [ViewUniform::zeroed(); 6],
            }
        })
    }

    /// Texels per face side.
    pub(crate) fn size(&self) -> u32 {
        self.n
    }

    /// Records the six faces at `camera`'s eye (lit by the `lights` lights of the frame
    /// `direct` encoded, looked up in the cascades the frame's composition used when
    /// `with_gi`) and their reduction. Returns the passes recorded.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn encode(
        &mut self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        direct: &DirectRenderer,
        scene: &SceneBuffers,
        lookup: Option<&LpvLookupPass>,
        camera: &Camera,
        lights: u32,
    ) -> u32 {
        let (f, s, u) = camera.basis();
        let sky = direct.sky();
        let n = self.n;
        for (k, (forward, up)) in face_axes(f, s, u).into_iter().enumerate() {
            let face = Camera {
                position: camera.position,
                forward,
                up,
                fov_y: std::f32::consts::FRAC_PI_2,
                near: camera.near,
                far: camera.far,
            };
            let (ff, fs, fu) = face.basis();
            let t = (0.5 * face.fov_y).tan();
            self.uniforms[k] = ViewUniform {
                view_proj: face.view_projection(1.0).to_cols_array_2d(),
                eye: face.position.extend(face.far).into(),
                forward: ff.extend(face.near).into(),
                right: (fs * t).extend(0.0).into(),
                up: (fu * t).extend(0.0).into(),
                size: [n, n, lights, NO_OBJECT],
                sky: [sky[0], sky[1], sky[2], 0.0],
            };
            ctx.queue
                .write_buffer(&self.views[k], 0, bytemuck::bytes_of(&self.uniforms[k]));
        }
        let (gbuffer, _) = direct.gbuffer_pipeline();
        let (shade, _) = direct.shade_pipeline();
        let mut passes = 0;
        for k in 0..6 {
            let [normal, albedo, material] = &self.targets[k];
            draw_scene(
                enc,
                "eye cube gbuffer",
                gbuffer,
                &self.gbuffer_groups[k],
                &[normal, albedo, material],
                &self.depth[k],
                &scene.vertices,
                &scene.indices,
                scene.index_count,
                0..1,
            );
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("eye cube shade"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(shade);
                pass.set_bind_group(0, &self.shade_groups[k], &[]);
                pass.dispatch_workgroups(n.div_ceil(8), n.div_ceil(8), 1);
            }
            if let (Some(lookup), Some(group)) = (lookup, self.compose_groups.get(k)) {
                let (compose, _) = lookup.compose_pipeline();
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("eye cube compose"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(compose);
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(n.div_ceil(8), n.div_ceil(8), 1);
                passes += 1;
            }
            passes += 2;
        }
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("eye cube reduce"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.reduce_pipeline);
        pass.set_bind_group(0, &self.reduce_group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
        passes + 1
    }
}
