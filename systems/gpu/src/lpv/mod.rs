//! Light propagation volumes on the GPU: the propagation of every cascade's injected light
//! volume, the mirror of `eyelight_lpv::propagate` (the CPU specification).
//!
//! Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
//! Illumination" (I3D 2010), §5.2-5.3: `L₀` is the injected volume, `Lᵢ = step(Lᵢ₋₁)` in two
//! ping-pong buffers, the result the accumulator `Σ_{i=0..N} Lᵢ`. A step is a gather
//! (`propagate.wgsl`): one invocation per destination cell reads its six axial neighbours in
//! the fixed order `+x, −x, +y, −y, +z, −z` through five faces each (`Δω_front = 0.4006697`
//! sr, `Δω_side = 0.4234314` sr), clamps each face's source intensity at 0 when asked, and from
//! on every step (the first included) attenuates it by the face transmittance
//! `1 − clamp(c₀·b₀ + |c₁·g_b·ω_f|, 0, 1)` of the geometry volume interpolated at the shared
//! face. No atomics: reruns on one adapter give the same bits.
//!
//! What differs from the CPU, and the tolerance it implies: the device may contract `a·b + c`
//! into fused multiply-adds and orders nothing else differently (the neighbour, face and sum
//! order are the specification's), so cells agree to about an ulp of the volume's largest
//! value after 8 steps: at most 1.6·10⁻⁷ of it on lavapipe over the test configurations (the
//! project's 2-core VM, 2026-12-15, `cargo test -p eyelight-gpu --test lpv_propagation --
//! --nocapture` prints each), against the test's bound of 10⁻⁶.
//!
//! Buffers are the specification's flat layouts (`eyelight_lpv` crate documentation): an
//! injected light volume is `12·N³` f32, a geometry volume `4·(N+1)³` f32. The GPU injection
//! (`crate::inject`) writes them in place ([`LpvPropagationPass::injected_buffer`],
//! [`LpvPropagationPass::geometry_buffer`]); [`LpvPropagationPass::upload`] copies volumes
//! injected on the CPU (`eyelight_lpv::inject_*`) instead. The accumulator is packed for the
//! lookup (one `vec4` per cell and colour, [`LpvPropagationPass::accumulator`]); [`lookup`]
//! reads it per pixel.
//!
//! Laid out for lavapipe, where the "GPU" is the CPU's SIMD lanes (8 × f32 on the project's
//! VM): a storage-buffer load or store of a varying address is a loop over the lanes with a
//! bounds branch per component, a texel fetch one gathered 16-byte load per lane, a texel
//! store four lane loops. So the steps keep the light in 3D `rgba32float` textures padded with
//! zero cells (no bounds tests), evaluate the 30 face transmittances from the 8 geometry
//! texels at each cell's corners (no stored table: its fetches would be as many, plus 32 store
//! loops per cell), and write the running sum every second step (`propagate.wgsl`).
//! Per call of [`LpvPropagationPass::encode`]: one 16-byte uniform write per cascade; per
//! cascade one seed dispatch (`prepare.wgsl`: the injected volume into the first step's
//! texture, four cells per invocation as `vec4` loads), with occlusion one dispatch copying the
//! geometry volume into its texture, and `iterations` dispatches of `⌈N/8⌉² · N` workgroups of
//! 8 × 8, each step a pipeline variant (occluded or not; light only, light and sum, or the last
//! step writing the accumulator). A cell fetches 18 light texels (and 8 geometry texels when
//! occluded, 6 more when it keeps the sum) and stores 3 (6).
//!
//! Measured on lavapipe beside the CPU specification in the same process (`cargo run
//! --profile test -p eyelight-gpu --example lpv_ratio`, BENCHMARKS.md): the storage-buffer
//! version of the same step (planar buffers, a stored transmittance table) took 6.4× the CPU
//! specification's time, this one about 1.6×. Tried and dropped: one invocation per column of
//! cells walking z (the lower neighbour, the cell and the geometry texels at its lower corners
//! carried between cells: 19 fetches per cell instead of 26, but slower, the carried state
//! spills), the clamp as a pipeline constant (no difference). Nothing is allocated after
//! [`LpvPropagationPass::new`].

pub mod lookup;

pub use lookup::{LpvLookupPass, LOOKUP_SHADER};

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::direct::pipeline::{
    compute_pipeline, layouts, shader, storage_entry, texture_entry_dim, uniform_entry,
};
use bytemuck::{Pod, Zeroable};
use eyelight_lpv::propagate::{
    FRONT_SOLID_ANGLE, NEIGHBOURS, SIDE_AXIAL, SIDE_LATERAL, SIDE_SOLID_ANGLE,
};
use eyelight_lpv::sh::{gradient_index, COSINE_LOBE_C0, COSINE_LOBE_C1, SH_C1};
use eyelight_lpv::{GeometryVolume, PropagationOptions, ShVolume};

/// The propagation shader.
pub const PROPAGATE_SHADER: &str = include_str!("propagate.wgsl");

/// The once-per-propagation copies of the injected and geometry volumes into textures.
pub const PREPARE_SHADER: &str = include_str!("prepare.wgsl");

/// Largest cells per axis a cascade may have (`12·N³` f32 = 96 MiB at 128).
pub const MAX_RESOLUTION: u32 = 128;
/// Most cascades the injection and the lookup handle (their shaders' fixed-size cascade
/// tables).
pub const MAX_CASCADES: usize = 8;

/// Workgroup size of the propagation kernel in x and y (one z-slice row block per group).
const GROUP: u32 = 8;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Params {
    n: u32,
    clamp: u32,
    /// 1: the seed also writes the accumulator (`prepare.wgsl`).
    seed_acc: u32,
    _pad: u32,
}

/// One neighbour's transfer constants, as the shader's `Transfer` struct.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable, Debug, PartialEq)]
struct Transfer {
    idx: [u32; 4],
    k0: [f32; 4],
    k1: [f32; 4],
    k2: [f32; 4],
}

/// The six neighbours' constants, with the same f32 expressions as the CPU specification's
/// (private) per-neighbour table, so the device multiplies by the same numbers.
fn transfers() -> [Transfer; 6] {
    std::array::from_fn(|nb| {
        let (_, a, sigma) = NEIGHBOURS[nb];
        let b = (a + 1) % 3;
        let c = (a + 2) % 3;
        let (ia, sa) = gradient_index(a);
        let (ib, sb) = gradient_index(b);
        let (ic, sc) = gradient_index(c);
        let inv_pi = std::f32::consts::FRAC_1_PI;
        let kf = FRONT_SOLID_ANGLE * inv_pi;
        let ks = SIDE_SOLID_ANGLE * inv_pi;
        Transfer {
            idx: [ia as u32, ib as u32, ic as u32, 0],
            k0: [
                SH_C1 * sigma * sa,
                SH_C1 * SIDE_AXIAL * sigma * sa,
                SH_C1 * SIDE_LATERAL * sb,
                SH_C1 * SIDE_LATERAL * sc,
            ],
            k1: [
                COSINE_LOBE_C0 * kf,
                COSINE_LOBE_C0 * ks,
                COSINE_LOBE_C1 * kf * sigma * sa,
                COSINE_LOBE_C1 * ks * sb,
            ],
            k2: [COSINE_LOBE_C1 * ks * sc, 0.0, 0.0, 0.0],
        }
    })
}

/// The device buffers of one cascade.
struct Cascade {
    n: u32,
    injected: wgpu::Buffer,
    /// The steps' light volumes, ping-pong, and the sums of every second step (padded,
    /// `propagate.wgsl`).
    light: [wgpu::Texture; 2],
    sums: [wgpu::Texture; 2],
    /// The accumulated volume, packed: colour `c` of cell `i` at `vec4` `3·i + c`.
    acc: wgpu::Buffer,
    gv: wgpu::Buffer,
    params: wgpu::Buffer,
    /// The seed and geometry-texture dispatches.
    prepare: wgpu::BindGroup,
    /// Steps: `steps[from][sum]` reads `light[from]`, writes `light[1 − from]`; `sum` 0
    /// reads the zero texture and writes `sums[0]`, 1 reads `sums[0]` and writes `sums[1]`,
    /// 2 reads `sums[1]` and writes `sums[0]`.
    steps: [[wgpu::BindGroup; 3]; 2],
    /// Whether the uploaded geometry volume blocks anything.
    has_geometry: bool,
}

/// Propagation of a fixed set of cascades on the GPU, its buffers kept from one call to the
/// next (like `eyelight_lpv::Propagator`).
pub struct LpvPropagationPass {
    cascades: Vec<Cascade>,
    /// The step's variants, `steps[occlude][kind]` (`propagate.wgsl`'s `OCCLUDE` and `KIND`).
    steps: [[wgpu::ComputePipeline; 4]; 2],
    /// The injected volume into the first step's texture and the accumulator, for even and
    /// odd resolutions.
    seed_pipeline: wgpu::ComputePipeline,
    seed_odd_pipeline: wgpu::ComputePipeline,
    /// The geometry volume into its texture.
    geometry_pipeline: wgpu::ComputePipeline,
}

/// A 3D `rgba32float` texture of `w × h × d` texels that the passes read and write.
fn volume_texture(d: &wgpu::Device, label: &str, w: u32, h: u32, depth: u32) -> wgpu::Texture {
    d.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: depth,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Which variant step `i` (1-based) of `iterations` runs and which bind group it takes:
/// `(kind, from, sum)` as `propagate.wgsl`'s `KIND` and [`Cascade::steps`]. Odd steps keep
/// the sum (`S_i = (S_{i−2} + L_{i−1}) + L_i`, alternating between the two sum textures, the
/// first reading the zero texture), even steps only the light; the last step writes the sum
/// into the accumulator.
fn step_variant(i: u32, iterations: u32) -> (usize, usize, usize) {
    let from = ((i - 1) % 2) as usize;
    let last = i == iterations;
    // The sum texture odd step i writes: 0 for steps 1, 5, 9, …, 1 for 3, 7, 11, ….
    let writes = |j: u32| ((j - 1) / 2 % 2) as usize;
    // The group that reads sum texture `t` (none before step 1).
    let reading = |t: usize| 1 + t;
    if i % 2 == 1 {
        let sum = if i == 1 { 0 } else { reading(1 - writes(i)) };
        (if last { 2 } else { 1 }, from, sum)
    } else if last {
        (3, from, reading(writes(i - 1)))
    } else {
        (0, from, 1)
    }
}

impl LpvPropagationPass {
    /// Buffers and pipeline for cascades of `resolutions` cells per axis, finest first.
    /// Errors on an empty list, a resolution outside `1..=`[`MAX_RESOLUTION`], or one whose
    /// buffers exceed the device's storage-binding or 3D-texture limits.
    pub fn new(ctx: &GpuContext, resolutions: &[u32]) -> Result<LpvPropagationPass, GpuError> {
        if resolutions.is_empty() {
            return Err(GpuError::Unsupported(
                "an LPV propagation pass with no cascade".into(),
            ));
        }
        let limits = ctx.device.limits();
        let limit = limits.max_storage_buffer_binding_size;
        let tex = limits.max_texture_dimension_3d;
        for &n in resolutions {
            let bytes = 12 * (n as u64).pow(3) * 4;
            if n == 0 || n > MAX_RESOLUTION || bytes > limit || 3 * (n + 2) > tex {
                return Err(GpuError::Unsupported(format!(
                    "an LPV cascade of {n}³ cells: resolution must be in 1..={MAX_RESOLUTION}, \
                     12·N³ f32 within this device's {limit}-byte storage binding limit and \
                     3·(N + 2) texels within its 3D texture limit of {tex}"
                )));
            }
        }
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::ShaderStages as S;
            let step_module = shader(d, "lpv/propagate.wgsl", PROPAGATE_SHADER);
            let prepare_module = shader(d, "lpv/prepare.wgsl", PREPARE_SHADER);
            let sampled = |binding| {
                texture_entry_dim(
                    binding,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D3,
                )
            };
            let written = |binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: S::COMPUTE,
                ty: wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: wgpu::TextureFormat::Rgba32Float,
                    view_dimension: wgpu::TextureViewDimension::D3,
                },
                count: None,
            };
            let (step_layout, sl) = layouts(
                d,
                "lpv propagate",
                &[
                    uniform_entry(0, S::COMPUTE),
                    uniform_entry(1, S::COMPUTE),
                    sampled(2),
                    sampled(3),
                    sampled(4),
                    written(5),
                    written(6),
                    storage_entry(7, S::COMPUTE, false),
                ],
            );
            let (prepare_layout, pl) = layouts(
                d,
                "lpv prepare",
                &[
                    uniform_entry(0, S::COMPUTE),
                    storage_entry(1, S::COMPUTE, true),
                    storage_entry(2, S::COMPUTE, true),
                    written(3),
                    storage_entry(4, S::COMPUTE, false),
                    written(5),
                ],
            );
            use wgpu::BufferUsages as U;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let table = transfers();
            let transfer = buf(
                "lpv transfers",
                std::mem::size_of_val(&table) as u64,
                U::UNIFORM | U::COPY_DST,
            );
            ctx.queue
                .write_buffer(&transfer, 0, bytemuck::cast_slice(&table));
            let cascades = resolutions
                .iter()
                .map(|&n| {
                    let bytes = 12 * (n as u64).pow(3) * 4;
                    let gv_bytes = 4 * (n as u64 + 1).pow(3) * 4;
                    let rw = U::STORAGE | U::COPY_SRC | U::COPY_DST;
                    let injected = buf("lpv injected", bytes, rw);
                    let acc = buf("lpv accumulator", bytes, rw);
                    let gv = buf("lpv geometry volume", gv_bytes, rw);
                    let p = n + 2;
                    let padded = |label| volume_texture(d, label, p, p, 3 * p);
                    let light = [0, 1].map(|_| padded("lpv light"));
                    let sums = [0, 1].map(|_| padded("lpv sum"));
                    let zero = padded("lpv zero");
                    let gv_texture = volume_texture(d, "lpv geometry", n + 1, n + 1, n + 1);
                    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
                    let light_views = light.each_ref().map(view);
                    let sum_views = sums.each_ref().map(view);
                    let zero_view = view(&zero);
                    let gv_view = view(&gv_texture);
                    let params = buf("lpv params", 16, U::UNIFORM | U::COPY_DST);
                    let group = |label, layout, resources: Vec<wgpu::BindingResource>| {
                        let entries: Vec<wgpu::BindGroupEntry> = resources
                            .into_iter()
                            .enumerate()
                            .map(|(i, resource)| wgpu::BindGroupEntry {
                                binding: i as u32,
                                resource,
                            })
                            .collect();
                        d.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some(label),
                            layout,
                            entries: &entries,
                        })
                    };
                    use wgpu::BindingResource::TextureView as T;
                    let prepare = group(
                        "lpv prepare",
                        &prepare_layout,
                        vec![
                            params.as_entire_binding(),
                            injected.as_entire_binding(),
                            gv.as_entire_binding(),
                            T(&light_views[0]),
                            acc.as_entire_binding(),
                            T(&gv_view),
                        ],
                    );
                    // (read, written) sum textures of `Cascade::steps`' second index.
                    let sum_pairs = [
                        (&zero_view, &sum_views[0]),
                        (&sum_views[0], &sum_views[1]),
                        (&sum_views[1], &sum_views[0]),
                    ];
                    let steps = [0, 1].map(|from| {
                        sum_pairs.map(|(sum_in, sum_out)| {
                            group(
                                "lpv propagate",
                                &step_layout,
                                vec![
                                    params.as_entire_binding(),
                                    transfer.as_entire_binding(),
                                    T(&light_views[from]),
                                    T(sum_in),
                                    T(&gv_view),
                                    T(&light_views[1 - from]),
                                    T(sum_out),
                                    acc.as_entire_binding(),
                                ],
                            )
                        })
                    });
                    Cascade {
                        n,
                        injected,
                        light,
                        sums,
                        acc,
                        gv,
                        params,
                        prepare,
                        steps,
                        has_geometry: false,
                    }
                })
                .collect::<Vec<_>>();
            // A fresh geometry buffer is zero (wgpu clears new buffers and textures, so the
            // light and sum textures' padding and the zero texture are zero and stay so: no
            // pass writes them).
            let step = |occlude: bool, kind: u32| {
                d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("lpv propagate"),
                    layout: Some(&sl),
                    module: &step_module,
                    entry_point: Some("propagate"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &[("OCCLUDE", occlude as u32 as f64), ("KIND", kind as f64)],
                        ..Default::default()
                    },
                    cache: None,
                })
            };
            LpvPropagationPass {
                cascades,
                steps: [false, true].map(|o| [0, 1, 2, 3].map(|k| step(o, k))),
                seed_pipeline: compute_pipeline(d, "lpv seed", &pl, &prepare_module, "seed"),
                seed_odd_pipeline: compute_pipeline(
                    d,
                    "lpv seed (odd N)",
                    &pl,
                    &prepare_module,
                    "seed_odd",
                ),
                geometry_pipeline: compute_pipeline(
                    d,
                    "lpv geometry texture",
                    &pl,
                    &prepare_module,
                    "geometry_texture",
                ),
            }
        })
    }

    /// Cells per axis of each cascade, finest first.
    pub fn resolutions(&self) -> Vec<u32> {
        self.cascades.iter().map(|c| c.n).collect()
    }

    /// Copies the injected volumes (one per cascade, in order) and, when given, their geometry
    /// volumes (an empty one blocks nothing) to the device. Without `geometry` the previous
    /// geometry volumes are kept but not used. Errors on a count or size mismatch.
    pub fn upload(
        &mut self,
        ctx: &GpuContext,
        injected: &[ShVolume],
        geometry: Option<&[GeometryVolume]>,
    ) -> Result<(), GpuError> {
        let sizes = |r: Vec<u32>| r == self.resolutions();
        if !sizes(injected.iter().map(|v| v.resolution()).collect())
            || geometry.is_some_and(|g| !sizes(g.iter().map(|v| v.resolution()).collect()))
        {
            return Err(GpuError::Unsupported(format!(
                "LPV upload: the pass holds cascades {:?}, got light volumes {:?}{}",
                self.resolutions(),
                injected.iter().map(|v| v.resolution()).collect::<Vec<_>>(),
                geometry
                    .map(|g| format!(
                        " and geometry volumes {:?}",
                        g.iter().map(|v| v.resolution()).collect::<Vec<_>>()
                    ))
                    .unwrap_or_default()
            )));
        }
        for (i, (c, v)) in self.cascades.iter_mut().zip(injected).enumerate() {
            ctx.queue
                .write_buffer(&c.injected, 0, bytemuck::cast_slice(v.as_slice()));
            c.has_geometry = false;
            if let Some(g) = geometry {
                c.has_geometry = !g[i].is_empty();
                ctx.queue
                    .write_buffer(&c.gv, 0, bytemuck::cast_slice(g[i].as_slice()));
            }
        }
        Ok(())
    }

    /// Records the propagation of every cascade's uploaded volume into `enc`: the injected
    /// volume is copied into the first ping-pong buffer and the accumulator, then
    /// `options.iterations` steps run per cascade (occlusion on every step, when
    /// `options.occlusion` and the cascade's geometry volume blocks anything). The
    /// accumulated volumes are then in [`Self::accumulator`]. Errors on an iteration count
    /// outside `0..=64`.
    pub fn encode(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        options: &PropagationOptions,
    ) -> Result<(), GpuError> {
        self.encode_active(ctx, enc, options, None)
    }

    /// As [`Self::encode`], propagating only the cascades marked in `active` (all when
    /// `None`); an inactive cascade's accumulator is its injected volume. Exact for a cascade
    /// whose injected volume is all zero (nothing was injected into it): its propagation would
    /// give zeros. Errors when `active` has the wrong length.
    pub fn encode_active(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        options: &PropagationOptions,
        active: Option<&[bool]>,
    ) -> Result<(), GpuError> {
        if active.is_some_and(|a| a.len() != self.cascades.len()) {
            return Err(GpuError::Unsupported(format!(
                "an activity mask of {} cascades for a pass of {}",
                active.map_or(0, |a| a.len()),
                self.cascades.len()
            )));
        }
        let on = |k: usize| active.is_none_or(|a| a[k]);
        options
            .validate()
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        for (k, c) in self.cascades.iter().enumerate() {
            let params = Params {
                n: c.n,
                clamp: options.clamp as u32,
                seed_acc: (!on(k) || options.iterations == 0) as u32,
                _pad: 0,
            };
            ctx.queue
                .write_buffer(&c.params, 0, bytemuck::bytes_of(&params));
        }
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv propagate"),
            timestamp_writes: None,
        });
        let dispatch = |pass: &mut wgpu::ComputePass, n: u32| {
            let g = n.div_ceil(GROUP);
            pass.dispatch_workgroups(g, g, n);
        };
        // Every cascade's injected volume into its first step's texture and its accumulator
        // (the result of a cascade that does not propagate).
        for c in &self.cascades {
            let n3 = c.n.pow(3);
            let (pipeline, invocations) = if c.n % 2 == 0 {
                (&self.seed_pipeline, n3 / 4)
            } else {
                (&self.seed_odd_pipeline, n3)
            };
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &c.prepare, &[]);
            pass.dispatch_workgroups(invocations.div_ceil(64), 1, 1);
        }
        let occluded = |k: usize| {
            on(k) && options.occlusion && self.cascades[k].has_geometry && options.iterations > 0
        };
        // The geometry volumes into their textures, for the cascades whose later steps are
        // occluded.
        pass.set_pipeline(&self.geometry_pipeline);
        for (k, c) in self.cascades.iter().enumerate() {
            if occluded(k) {
                pass.set_bind_group(0, &c.prepare, &[]);
                dispatch(&mut pass, c.n + 1);
            }
        }
        // Each dispatch is its own synchronisation scope: step i + 1 sees step i's writes.
        for i in 1..=options.iterations {
            let (kind, from, sum) = step_variant(i, options.iterations);
            for (k, c) in self.cascades.iter().enumerate() {
                if !on(k) {
                    continue;
                }
                // Every step is occluded, the first included (eyelight_lpv::propagate).
                let occlude = occluded(k);
                pass.set_pipeline(&self.steps[occlude as usize][kind]);
                pass.set_bind_group(0, &c.steps[from][sum], &[]);
                dispatch(&mut pass, c.n);
            }
        }
        Ok(())
    }

    /// The accumulator of cascade `cascade`, packed: `12·N³` f32 as one `vec4` per cell and
    /// colour, colour `c` of cell `(z·N + y)·N + x` at `vec4` `3·cell + c` (the lookup's
    /// layout; [`Self::read_accumulated`] returns the specification's), `STORAGE | COPY_SRC |
    /// COPY_DST`, for the passes that read the indirect light.
    pub fn accumulator(&self, cascade: usize) -> Option<&wgpu::Buffer> {
        self.cascades.get(cascade).map(|c| &c.acc)
    }

    /// Uploads, propagates and reads back: the GPU counterpart of `eyelight_lpv::propagate`,
    /// returning the accumulated volumes, finest first.
    pub fn propagate(
        &mut self,
        ctx: &GpuContext,
        injected: &[ShVolume],
        geometry: Option<&[GeometryVolume]>,
        options: &PropagationOptions,
    ) -> Result<Vec<ShVolume>, GpuError> {
        self.upload(ctx, injected, geometry)?;
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("lpv propagate"),
            });
        ctx.checked(|| self.encode(ctx, &mut enc, options))??;
        ctx.queue.submit([enc.finish()]);
        self.read_accumulated(ctx)
    }

    /// The injected light volume of cascade `cascade` (`12·N³` f32, `STORAGE | COPY_SRC |
    /// COPY_DST`): what [`Self::encode`] propagates, written by [`Self::upload`] or by the GPU
    /// injection (`crate::inject`).
    pub fn injected_buffer(&self, cascade: usize) -> Option<&wgpu::Buffer> {
        self.cascades.get(cascade).map(|c| &c.injected)
    }

    /// The geometry volume of cascade `cascade` (`4·(N+1)³` f32, `STORAGE | COPY_SRC |
    /// COPY_DST`).
    pub fn geometry_buffer(&self, cascade: usize) -> Option<&wgpu::Buffer> {
        self.cascades.get(cascade).map(|c| &c.gv)
    }

    /// Whether cascade `cascade`'s geometry volume is in use and blocks anything (false for a
    /// cascade that does not exist).
    pub fn has_geometry(&self, cascade: usize) -> bool {
        self.cascades.get(cascade).is_some_and(|c| c.has_geometry)
    }

    /// Whether [`Self::encode`] applies the geometry volumes (set after the GPU injection
    /// wrote them; an all-zero volume blocks nothing and gives the same bits).
    pub fn set_geometry(&mut self, has_geometry: bool) {
        for c in &mut self.cascades {
            c.has_geometry = has_geometry;
        }
    }

    /// Reads every cascade's injected light volume back (waits for the GPU).
    pub fn read_injected(&self, ctx: &GpuContext) -> Result<Vec<ShVolume>, GpuError> {
        self.cascades
            .iter()
            .map(|c| {
                let bytes = ctx.read_buffer(&c.injected, c.injected.size())?;
                let mut v = ShVolume::new(c.n);
                v.as_mut_slice()
                    .copy_from_slice(bytemuck::cast_slice::<u8, f32>(&bytes));
                Ok(v)
            })
            .collect()
    }

    /// Reads every cascade's geometry volume back as flat `4·(N+1)³` f32 (waits for the GPU).
    pub fn read_geometry(&self, ctx: &GpuContext) -> Result<Vec<Vec<f32>>, GpuError> {
        self.cascades
            .iter()
            .map(|c| {
                let bytes = ctx.read_buffer(&c.gv, c.gv.size())?;
                Ok(bytemuck::pod_collect_to_vec(&bytes))
            })
            .collect()
    }

    /// Fills every cascade's injected and geometry buffers with `value` (a sentinel for
    /// tests of the passes that write them).
    pub fn fill_inputs(&self, ctx: &GpuContext, value: f32) {
        for c in &self.cascades {
            for b in [&c.injected, &c.gv] {
                let words = vec![value; (b.size() / 4) as usize];
                ctx.queue.write_buffer(b, 0, bytemuck::cast_slice(&words));
            }
        }
    }

    /// Reads every cascade's accumulator back (waits for the GPU).
    pub fn read_accumulated(&self, ctx: &GpuContext) -> Result<Vec<ShVolume>, GpuError> {
        self.cascades
            .iter()
            .map(|c| {
                let bytes = ctx.read_buffer(&c.acc, c.acc.size())?;
                let packed: &[f32] = bytemuck::cast_slice(&bytes);
                let n3 = (c.n as usize).pow(3);
                let mut v = ShVolume::new(c.n);
                // Packed `(cell, colour, coefficient)` to planar `(colour, coefficient, cell)`.
                for (plane, dst) in v.as_mut_slice().chunks_exact_mut(n3).enumerate() {
                    for (cell, d) in dst.iter_mut().enumerate() {
                        *d = packed[12 * cell + plane];
                    }
                }
                Ok(v)
            })
            .collect()
    }

    /// Fills every cascade's accumulator and the interior of its light and sum textures with
    /// `value` (a sentinel such as NaN, so that a cell the pass fails to write shows in a
    /// test; the light textures' zero padding is kept).
    pub fn fill(&self, ctx: &GpuContext, value: f32) {
        for c in &self.cascades {
            let words = vec![value; (c.acc.size() / 4) as usize];
            ctx.queue
                .write_buffer(&c.acc, 0, bytemuck::cast_slice(&words));
            let n = c.n;
            // One colour slab: N³ texels of 4 f32, the first `12·N³ / 3` words.
            let slab = &words[..(4 * n.pow(3)) as usize];
            for colour in 0..3 {
                let write = |t: &wgpu::Texture, origin: wgpu::Origin3d| {
                    ctx.queue.write_texture(
                        wgpu::TexelCopyTextureInfo {
                            texture: t,
                            mip_level: 0,
                            origin,
                            aspect: wgpu::TextureAspect::All,
                        },
                        bytemuck::cast_slice(slab),
                        wgpu::TexelCopyBufferLayout {
                            offset: 0,
                            bytes_per_row: Some(16 * n),
                            rows_per_image: Some(n),
                        },
                        wgpu::Extent3d {
                            width: n,
                            height: n,
                            depth_or_array_layers: n,
                        },
                    )
                };
                for t in c.light.iter().chain(&c.sums) {
                    let z = 1 + colour * (n + 2);
                    write(t, wgpu::Origin3d { x: 1, y: 1, z });
                }
            }
        }
    }
}
