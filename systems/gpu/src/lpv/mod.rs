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
//! Buffers are the specification's flat layouts (`eyelight_lpv` crate documentation): a light
//! volume is `12·N³` f32, a geometry volume `4·(N+1)³` f32. The GPU injection (`crate::inject`)
//! writes them in place ([`LpvPropagationPass::injected_buffer`],
//! [`LpvPropagationPass::geometry_buffer`]); [`LpvPropagationPass::upload`] copies volumes
//! injected on the CPU (`eyelight_lpv::inject_*`) instead. [`lookup`] reads the accumulated
//! volumes back out per pixel.
//!
//! Per call of [`LpvPropagationPass::encode`]: two 16-byte uniform writes per cascade, two
//! buffer copies per cascade, with occlusion one dispatch per cascade that computes the 30
//! face transmittances of every cell once (`30·N³` f32, as the CPU specification does; the
//! same expressions, so the same bits as evaluating them in every step), and `iterations`
//! dispatches per cascade of `⌈N/8⌉² · N` workgroups of 8 × 8 (at least the 8-lane SIMD width
//! of lavapipe in x). A step reads 72 source floats and, occluded, 30 transmittances per cell
//! (96 geometry-volume floats before), and keeps its 12 sums in three `vec4` registers.
//! Nothing is allocated after [`LpvPropagationPass::new`].

pub mod lookup;

pub use lookup::{LpvLookupPass, LOOKUP_SHADER};

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};
use eyelight_lpv::propagate::{
    FRONT_SOLID_ANGLE, NEIGHBOURS, SIDE_AXIAL, SIDE_LATERAL, SIDE_SOLID_ANGLE,
};
use eyelight_lpv::sh::{gradient_index, COSINE_LOBE_C0, COSINE_LOBE_C1, SH_C1};
use eyelight_lpv::{GeometryVolume, PropagationOptions, ShVolume};

/// The propagation shader.
pub const PROPAGATE_SHADER: &str = include_str!("propagate.wgsl");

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
    occlusion: u32,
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
    ping: wgpu::Buffer,
    pong: wgpu::Buffer,
    acc: wgpu::Buffer,
    gv: wgpu::Buffer,
    params_first: wgpu::Buffer,
    params_rest: wgpu::Buffer,
    /// Bind groups: first step (injected copy → pong), later steps pong → ping
    /// and ping → pong.
    first: wgpu::BindGroup,
    from_pong: wgpu::BindGroup,
    from_ping: wgpu::BindGroup,
    /// Whether the uploaded geometry volume blocks anything.
    has_geometry: bool,
}

/// Propagation of a fixed set of cascades on the GPU, its buffers kept from one call to the
/// next (like `eyelight_lpv::Propagator`).
pub struct LpvPropagationPass {
    cascades: Vec<Cascade>,
    pipeline: wgpu::ComputePipeline,
    /// The once-per-propagation face transmittances (`transmittances` entry point).
    transmit_pipeline: wgpu::ComputePipeline,
}

impl LpvPropagationPass {
    /// Buffers and pipeline for cascades of `resolutions` cells per axis, finest first.
    /// Errors on an empty list, a resolution outside `1..=`[`MAX_RESOLUTION`], or one whose
    /// buffers exceed the device's storage-binding limit.
    pub fn new(ctx: &GpuContext, resolutions: &[u32]) -> Result<LpvPropagationPass, GpuError> {
        if resolutions.is_empty() {
            return Err(GpuError::Unsupported(
                "an LPV propagation pass with no cascade".into(),
            ));
        }
        let limit = ctx.device.limits().max_storage_buffer_binding_size;
        for &n in resolutions {
            let bytes = 12 * (n as u64).pow(3) * 4;
            if n == 0 || n > MAX_RESOLUTION || bytes > limit {
                return Err(GpuError::Unsupported(format!(
                    "an LPV cascade of {n}³ cells: resolution must be in 1..={MAX_RESOLUTION} \
                     and 12·N³ f32 within this device's {limit}-byte storage binding limit"
                )));
            }
        }
        let d = &ctx.device;
        ctx.checked(|| {
            let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("lpv/propagate.wgsl"),
                source: wgpu::ShaderSource::Wgsl(PROPAGATE_SHADER.into()),
            });
            let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty,
                count: None,
            };
            let uniform = wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            let storage = |read_only| wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("lpv propagate"),
                entries: &[
                    entry(0, uniform),
                    entry(1, uniform),
                    entry(2, storage(true)),
                    entry(3, storage(false)),
                    entry(4, storage(false)),
                    entry(5, storage(true)),
                    entry(6, storage(false)),
                ],
            });
            let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("lpv propagate"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let make = |entry: &str| {
                d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("lpv propagate"),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let pipeline = make("propagate");
            let transmit_pipeline = make("transmittances");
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
                    let ping = buf("lpv ping", bytes, rw);
                    let pong = buf("lpv pong", bytes, rw);
                    let acc = buf("lpv accumulator", bytes, rw);
                    let gv = buf("lpv geometry volume", gv_bytes, rw);
                    let trans = buf(
                        "lpv face transmittances",
                        30 * (n as u64).pow(3) * 4,
                        U::STORAGE,
                    );
                    let params = || buf("lpv params", 16, U::UNIFORM | U::COPY_DST);
                    let (params_first, params_rest) = (params(), params());
                    let group = |p: &wgpu::Buffer, s: &wgpu::Buffer, t: &wgpu::Buffer| {
                        let res = [p, &transfer, s, t, &acc, &gv, &trans];
                        let entries: Vec<wgpu::BindGroupEntry> = res
                            .iter()
                            .enumerate()
                            .map(|(i, b)| wgpu::BindGroupEntry {
                                binding: i as u32,
                                resource: b.as_entire_binding(),
                            })
                            .collect();
                        d.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("lpv propagate"),
                            layout: &layout,
                            entries: &entries,
                        })
                    };
                    Cascade {
                        n,
                        first: group(&params_first, &ping, &pong),
                        from_pong: group(&params_rest, &pong, &ping),
                        from_ping: group(&params_rest, &ping, &pong),
                        injected,
                        ping,
                        pong,
                        acc,
                        gv,
                        params_first,
                        params_rest,
                        has_geometry: false,
                    }
                })
                .collect::<Vec<_>>();
            // A fresh geometry buffer is zero (wgpu clears new buffers): no blocking until
            // `upload` gives one.
            LpvPropagationPass {
                cascades,
                pipeline,
                transmit_pipeline,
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
        for c in &self.cascades {
            let params = |occlusion: bool| Params {
                n: c.n,
                clamp: options.clamp as u32,
                occlusion: occlusion as u32,
                _pad: 0,
            };
            let occ = options.occlusion && c.has_geometry;
            ctx.queue
                .write_buffer(&c.params_first, 0, bytemuck::bytes_of(&params(occ)));
            ctx.queue
                .write_buffer(&c.params_rest, 0, bytemuck::bytes_of(&params(occ)));
            let bytes = c.injected.size();
            enc.copy_buffer_to_buffer(&c.injected, 0, &c.ping, 0, bytes);
            enc.copy_buffer_to_buffer(&c.injected, 0, &c.acc, 0, bytes);
        }
        if options.iterations == 0 || !(0..self.cascades.len()).any(on) {
            return Ok(());
        }
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("lpv propagate"),
            timestamp_writes: None,
        });
        // The face transmittances, once per propagation, for the cascades whose later steps
        // are occluded (every step reads them, the first included: eyelight_lpv::propagate).
        if options.occlusion && options.iterations > 0 {
            pass.set_pipeline(&self.transmit_pipeline);
            for (k, c) in self.cascades.iter().enumerate() {
                if on(k) && c.has_geometry {
                    pass.set_bind_group(0, &c.from_pong, &[]);
                    let g = c.n.div_ceil(GROUP);
                    pass.dispatch_workgroups(g, g, c.n);
                }
            }
        }
        pass.set_pipeline(&self.pipeline);
        // Each dispatch is its own synchronisation scope: step i + 1 sees step i's writes.
        for it in 0..options.iterations {
            for (k, c) in self.cascades.iter().enumerate() {
                if !on(k) {
                    continue;
                }
                let group = match it {
                    0 => &c.first,
                    i if i % 2 == 1 => &c.from_pong,
                    _ => &c.from_ping,
                };
                pass.set_bind_group(0, group, &[]);
                let g = c.n.div_ceil(GROUP);
                pass.dispatch_workgroups(g, g, c.n);
            }
        }
        Ok(())
    }

    /// The accumulator of cascade `cascade` (`12·N³` f32 in the specification's layout,
    /// `STORAGE | COPY_SRC | COPY_DST`), for the passes that read the indirect light.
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
                let mut v = ShVolume::new(c.n);
                v.as_mut_slice()
                    .copy_from_slice(bytemuck::cast_slice::<u8, f32>(&bytes));
                Ok(v)
            })
            .collect()
    }

    /// Fills every cascade's accumulator and ping-pong buffers with `value` (a sentinel such
    /// as NaN, so that a cell the pass fails to write shows in a test).
    pub fn fill(&self, ctx: &GpuContext, value: f32) {
        for c in &self.cascades {
            let words = vec![value; (c.acc.size() / 4) as usize];
            for b in [&c.acc, &c.ping, &c.pong] {
                ctx.queue.write_buffer(b, 0, bytemuck::cast_slice(&words));
            }
        }
    }
}
