//! Tone mapping on the GPU: the mirror of `eyelight_tonemap`'s global
//! operators, its colour options and the white-balance matrix, writing
//! display-referred pixels (linear or sRGB-encoded).
//!
//! The CPU stays the specification; the device evaluates what the CPU
//! computed for the frame:
//!
//! - `naka-rushton`: the CPU operator's own per-frame table — the gain
//!   `L_d/L_w` of `NakaRushtonCurve::gain_f64` at the nodes of
//!   `eyelight_tonemap::lut` (128 segments per octave, the f32 bit pattern
//!   `>> 16`) over the frame's `[min_positive, max]` luminance, the very
//!   values the CPU's `LogLut` holds — uploaded each frame (a few hundred
//!   to at most 254·128 + 2 f32) and interpolated linearly in the low bits as
//!   `LogLut::get` does; `L_d = min(g·L_w, 1)`.
//! - `reinhard`: the gain `a/L̄·(1 + L/L_white²)/(1 + L)` (Reinhard et al.
//!   2002, eq. 4) with the scale and white the CPU's `Reinhard::curve`
//!   computes from the statistics and the adaptation luminance.
//! - `mesopic`: the CPU operator's three per-frame tables (the cone
//!   response `mes·R_c(Y)`, the rod response `(1 − mes)·R_r(V_s)`, the
//!   display power law `a·u^(1/m)`; `Mesopic::map`'s functions, ranges and
//!   nodes) uploaded each frame, with the exact f32 functions where a value
//!   falls outside a table (as on the CPU), then the CPU's mix of the cone
//!   colour and the tinted rod grey. It reads the scotopic log-average,
//!   which the host's white-balance pass computes on the device.
//! - Reinhard and Naka-Rushton then restore colour, `C_d = L_d·(C_w/L_w)^s` (Schlick 1994), and
//!   apply the gamut rule of `eyelight_tonemap::color`.
//! - Display curves (`hable`, `aces` both fits, `agx`, `pbr-neutral`): the
//!   published closed forms in WGSL (Hable 2010; Hill's fit of ACES RRT+ODT
//!   and Narkowicz 2016; AgX after Wrensch 2023; Khronos PBR Neutral 2024)
//!   with the constants the CPU's own curve structs compute for the frame
//!   (`HableCurve`, `AgxCurve`, the ACES matrices, the exposure `key/L_a` of
//!   `eyelight_tonemap::curves::exposure`) and `map_rgb`'s hard-input rules.
//!   AgX is evaluated exactly (`log2`, `pow`); the CPU default reads tables
//!   within about 1e-5 of that.
//!
//! - `pattanaik` (Pattanaik et al. 2000, static): likewise the CPU's three
//!   tables (cone term, rod term, display inverse) and its f32 per-pixel
//!   constants, then the appearance map, the cone share and the colour
//!   exponent as `pattanaik`'s pixel model and `receptor_color` compute them.
//!
//! - The local operators `reinhard-local`, `durand` and `ledda`: their own
//!   passes ([`super::local`]) write each pixel's display luminance and cone
//!   share; this pass then restores colour from them as the CPU operators do
//!   (`restore_color`; for `ledda` `receptor_color`, the cone share in
//!   colour and the rest grey) and applies the gamut rule and the encoding.
//!
//! Per frame: two uniform writes (≤ 208 bytes), one table upload for
//! Naka-Rushton, two dispatches (and a local operator's own). Nothing is allocated after
//! [`ToneMapPass::new`] and [`GpuOperator::new`] (the table is sized for
//! the whole f32 range once).

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::stats::MAX_PIXELS;
use bytemuck::{Pod, Zeroable};
use eyelight_color::Mat3f;
use eyelight_eye::response::{response, N, R_MAX};
use eyelight_tonemap::curves::{
    exposure, AcesFit, AgxCurve, Hable, ACES_HILL_INPUT, ACES_HILL_OUTPUT,
};
use eyelight_tonemap::mesopic::{MesopicFrame, SCOTOPIC_PER_PHOTOPIC_MAX};
use eyelight_tonemap::naka_rushton::NakaRushtonCurve;
use eyelight_tonemap::pattanaik::PattanaikCurve;
use eyelight_tonemap::photographic::Photographic;
use eyelight_tonemap::{
    FrameContext, Gamut, Mesopic, NakaRushton, OperatorParams, Pattanaik, Reinhard,
};

use super::Slot;

/// The shader of the tone mapping pass.
pub const SHADER: &str = include_str!("tonemap.wgsl");
/// The shader of the white-balance and scale pass.
pub const PREPARE_SHADER: &str = include_str!("prepare.wgsl");

/// Segments per octave of the luminance table, as `eyelight_tonemap::lut`.
const SHIFT: u32 = 16;
/// Nodes of a table over the whole normal f32 range.
pub const MAX_LUT: usize = 254 * 128 + 2;

/// How display values are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DisplayEncoding {
    /// Display-referred linear RGB in [0, 1] (what the CPU operators return).
    #[default]
    Linear,
    /// The sRGB transfer function (IEC 61966-2-1) applied to it.
    Srgb,
}

/// The operators the GPU runs, by their command-line names.
pub const GPU_OPERATORS: &[&str] = &[
    "reinhard",
    "naka-rushton",
    "mesopic",
    "pattanaik",
    "hable",
    "aces",
    "agx",
    "pbr-neutral",
    "photographic",
    "reinhard-local",
    "durand",
    "ledda",
];

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Reinhard,
    NakaRushton,
    Mesopic,
    Pattanaik,
    Hable,
    Aces(AcesFit),
    Agx,
    PbrNeutral,
    Photographic,
    /// A local operator: its display luminance (and cone share) comes from
    /// its own passes; mode 10 restores colour, mode 11 the receptor colour.
    Local {
        receptor: bool,
    },
}

/// A tone-mapping operator as the GPU runs it: the CPU operator (for the
/// tables and the constants) and how the device evaluates it.
pub struct GpuOperator {
    name: &'static str,
    kind: Kind,
    params: OperatorParams,
    lut: Vec<f32>,
}

impl std::fmt::Debug for GpuOperator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuOperator")
            .field("name", &self.name)
            .finish()
    }
}

impl GpuOperator {
    /// The operator `name` ([`GPU_OPERATORS`]) with `params`; an error for an
    /// unknown name, an invalid parameter or an operator the GPU does not run.
    pub fn new(name: &str, params: &OperatorParams) -> Result<GpuOperator, GpuError> {
        // The CPU registry validates the name and the parameters.
        let cpu = eyelight_tonemap::build(name, params)
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        let kind = match cpu.name() {
            "reinhard" => Kind::Reinhard,
            "naka-rushton" => Kind::NakaRushton,
            "mesopic" => Kind::Mesopic,
            "pattanaik" => Kind::Pattanaik,
            "hable" => Kind::Hable,
            "aces" => Kind::Aces(params.aces.fit),
            "agx" => Kind::Agx,
            "pbr-neutral" => Kind::PbrNeutral,
            "photographic" => Kind::Photographic,
            "reinhard-local" | "durand" => Kind::Local { receptor: false },
            "ledda" => Kind::Local { receptor: true },
            other => {
                return Err(GpuError::Unsupported(format!(
                    "tone mapping operator '{other}' does not run on the GPU yet (GPU: {})",
                    GPU_OPERATORS.join(", ")
                )))
            }
        };
        let n = if kind == Kind::NakaRushton {
            MAX_LUT
        } else {
            0
        };
        Ok(GpuOperator {
            name: cpu.name(),
            kind,
            params: params.clone(),
            lut: Vec::with_capacity(n),
        })
    }

    /// The operator's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Whether the operator reads the scotopic log-average (mesopic,
    /// pattanaik, ledda, photographic: `ToneMapper::needs_scotopic`).
    pub fn needs_scotopic(&self) -> bool {
        matches!(
            self.kind,
            Kind::Mesopic | Kind::Pattanaik | Kind::Photographic | Kind::Local { receptor: true }
        )
    }

    /// Whether the operator is a local one (its passes are
    /// [`super::local::LocalPass`], recorded before [`ToneMapPass::encode_map`]).
    pub fn is_local(&self) -> bool {
        matches!(self.kind, Kind::Local { .. })
    }

    /// Pattanaik's three tables (`pattanaik::Tables::build`: the cone and
    /// rod terms `B·R(I)` and the display inverse `σ_d·u^(1/n)`, the same
    /// functions, ranges and nodes), and its f32 per-pixel constants:
    /// `[σ_c, σ_r, B_c, B_r]`, `[1/B_c, k, b, σ_d]`, `[zero, 1/range,
    /// colour slope, n]`.
    fn build_pattanaik(
        &mut self,
        c: &PattanaikCurve,
        ctx: &FrameContext,
    ) -> ([[u32; 3]; 3], [[f32; 4]; 3]) {
        let n = N;
        let r_max = R_MAX as f32;
        // `inverse_response_f32(b.max(0), σ_d)`, the CPU's f32 expression.
        let rz = (c.b.max(0.0) as f32).clamp(0.0, r_max);
        let zero = c.sigma_display as f32 * (rz / (1.0 - rz)).powf((1.0 / n) as f32);
        let inv_range = (1.0 / (c.display_white - c.display_zero).max(f64::MIN_POSITIVE)) as f32;
        let (lo, hi) = (ctx.stats.min_positive, ctx.stats.max);
        self.lut.clear();
        let cone = tabulate(&mut self.lut, lo, hi, |y| {
            c.bleach_cone * response(y, c.sigma_cone)
        });
        let rod = tabulate(&mut self.lut, lo / 256.0, hi * 5.0, |v| {
            c.bleach_rod * response(v, c.sigma_rod)
        });
        let white = zero as f64 + 1.0 / inv_range as f64;
        let i_lo = 2f64.powi(-32) * (white - zero as f64);
        let u = |i: f64| (i / c.sigma_display).powf(n);
        let display = tabulate(&mut self.lut, u(i_lo), u(2.0 * white), |u| {
            c.sigma_display * u.powf(1.0 / n)
        });
        let k = [
            [
                c.sigma_cone as f32,
                c.sigma_rod as f32,
                c.bleach_cone as f32,
                c.bleach_rod as f32,
            ],
            [
                (1.0 / c.bleach_cone) as f32,
                c.k as f32,
                c.b as f32,
                c.sigma_display as f32,
            ],
            [zero, inv_range, c.color_slope as u32 as f32, n as f32],
        ];
        ([cone, rod, display], k)
    }

    /// The three tables of `Mesopic::map` (cone, rod, display: the same
    /// functions, ranges and nodes) one after the other in the table
    /// buffer, and their (base bits, offset, length).
    fn build_mesopic(&mut self, f: &MesopicFrame, ctx: &FrameContext) -> [[u32; 3]; 3] {
        let (lo, hi) = (ctx.stats.min_positive, ctx.stats.max);
        let (a, inv_m) = (f.display.mean_over_max, f.display.inv_m);
        self.lut.clear();
        let cone = tabulate(&mut self.lut, lo, hi, |y| f.mes * f.cone.eval(y));
        let rod = tabulate(
            &mut self.lut,
            lo / 256.0,
            hi * SCOTOPIC_PER_PHOTOPIC_MAX,
            |v| (1.0 - f.mes) * f.rod.eval(v),
        );
        let display = tabulate(
            &mut self.lut,
            (2f64.powi(-32) / a).powf(1.0 / inv_m),
            (2.0 / a).powf(1.0 / inv_m),
            |u| a * u.powf(inv_m),
        );
        [cone, rod, display]
    }

    /// The CPU operator's table of the gain over the frame's luminance
    /// range (`NakaRushton::map`'s `LogLut::build`, the same nodes and
    /// values); returns the bit pattern of the first node, or `None` for an
    /// empty range (no positive pixel: nothing reads the table).
    fn build_lut(&mut self, ctx: &FrameContext) -> Option<u32> {
        let op = NakaRushton::new(self.params.naka_rushton.clone());
        let c = NakaRushtonCurve::new(op.response(ctx), op.display());
        let (lo, hi) = (ctx.stats.min_positive, ctx.stats.max);
        self.lut.clear();
        if lo.is_nan() || hi.is_nan() {
            return None;
        }
        let lo = (lo as f32).max(f32::MIN_POSITIVE);
        let hi = (hi as f32).min(f32::MAX);
        if lo > hi {
            return None;
        }
        let first = lo.to_bits() >> SHIFT;
        let last = (hi.to_bits() >> SHIFT) + 1;
        self.lut
            .extend((first..=last).map(|s| c.gain_f64(node(s << SHIFT)) as f32));
        Some(first << SHIFT)
    }
}

/// Appends `LogLut::build(lo, hi, f)`'s values to `out`; returns (the bits
/// of the first node, the offset in `out`, the length; 0 when empty).
fn tabulate(out: &mut Vec<f32>, lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> [u32; 3] {
    let off = out.len() as u32;
    if lo.is_nan() || hi.is_nan() {
        return [0, off, 0];
    }
    let lo = (lo as f32).max(f32::MIN_POSITIVE);
    let hi = (hi as f32).min(f32::MAX);
    if lo > hi {
        return [0, off, 0];
    }
    let first = lo.to_bits() >> SHIFT;
    let last = (hi.to_bits() >> SHIFT) + 1;
    out.extend((first..=last).map(|s| f(node(s << SHIFT)) as f32));
    [first << SHIFT, off, out.len() as u32 - off]
}

/// The f64 value of the f32 whose bits are `bits` (a positive normal, or
/// `2^128` for the end of the last octave), as `eyelight_tonemap::lut`.
fn node(bits: u32) -> f64 {
    let e = (bits >> 23) as i32;
    let m = (bits & 0x7f_ffff) as f64;
    2f64.powi(e - 127) * (1.0 + m / (1u32 << 23) as f64)
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct PrepareParams {
    pixels: u32,
    balance: u32,
    scale_on: u32,
    _pad: u32,
    k: f32,
    _pad1: [f32; 3],
    m: [[f32; 4]; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MapParams {
    pixels: u32,
    mode: u32,
    gamut: u32,
    encoding: u32,
    saturation: f32,
    k: f32,
    lut_base: u32,
    lut_len: u32,
    weights: [f32; 4],
    m_in: [[f32; 4]; 3],
    m_out: [[f32; 4]; 3],
    c0: [f32; 4],
    c1: [f32; 4],
    c2: [f32; 4],
    c3: [f32; 4],
    // Mesopic tables: (base bits, offset, length) of cone, rod, display.
    tables: [[u32; 4]; 3],
}

fn rows(m: &Mat3f) -> [[f32; 4]; 3] {
    m.0.map(|r| [r[0], r[1], r[2], 0.0])
}

/// The prepare (white balance, scale) and tone-mapping passes for frames
/// of up to `capacity` pixels; buffers hold `3·capacity` f32, pixel `i`'s
/// channel `c` at `3·i + c`.
pub struct ToneMapPass {
    capacity: u32,
    prepare_params: wgpu::Buffer,
    map_params: wgpu::Buffer,
    lut: wgpu::Buffer,
    /// Bound in place of a local operator's output when there is none.
    no_local: wgpu::Buffer,
    prepare_layout: wgpu::BindGroupLayout,
    map_layout: wgpu::BindGroupLayout,
    prepare: wgpu::ComputePipeline,
    map: wgpu::ComputePipeline,
}

/// Workgroups of 256 for `n` pixels, as a 2-D grid within the 65535 limit.
pub(crate) fn grid(n: u32) -> (u32, u32) {
    let groups = n.div_ceil(256).max(1);
    let x = groups.min(65535);
    (x, groups.div_ceil(x))
}

impl ToneMapPass {
    /// Pipelines and buffers for frames of up to `capacity` pixels.
    pub fn new(ctx: &GpuContext, capacity: u32) -> Result<ToneMapPass, GpuError> {
        let limit = ctx.device.limits().max_storage_buffer_binding_size;
        if capacity == 0 || capacity > MAX_PIXELS || capacity as u64 * 12 > limit {
            return Err(GpuError::Unsupported(format!(
                "a tone-mapping pass for {capacity} pixels: the limit is {} pixels on this device",
                (limit / 12).min(MAX_PIXELS as u64)
            )));
        }
        let d = &ctx.device;
        ctx.checked(|| {
            use wgpu::BufferUsages as U;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let prepare_params = buf(
                "prepare params",
                std::mem::size_of::<PrepareParams>() as u64,
                U::UNIFORM | U::COPY_DST,
            );
            let map_params = buf(
                "tonemap params",
                std::mem::size_of::<MapParams>() as u64,
                U::UNIFORM | U::COPY_DST,
            );
            let lut = buf(
                "tonemap lut",
                3 * MAX_LUT as u64 * 4,
                U::STORAGE | U::COPY_DST,
            );
            let no_local = buf("tonemap no local output", 16, U::STORAGE);
            let prepare_layout =
                super::layout(d, "prepare", &[Slot::Read, Slot::Uniform, Slot::Write]);
            let map_layout = super::layout(
                d,
                "tonemap",
                &[
                    Slot::Read,
                    Slot::Uniform,
                    Slot::Write,
                    Slot::Read,
                    Slot::Read,
                ],
            );
            let module = |label, src: &str| {
                d.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                })
            };
            let pl = |layout| {
                d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: None,
                    bind_group_layouts: &[Some(layout)],
                    immediate_size: 0,
                })
            };
            let prepare = super::compute_pipeline(
                d,
                &pl(&prepare_layout),
                &module("prepare.wgsl", PREPARE_SHADER),
                "prepare",
            );
            let map = super::compute_pipeline(
                d,
                &pl(&map_layout),
                &module("tonemap.wgsl", SHADER),
                "map",
            );
            ToneMapPass {
                capacity,
                prepare_params,
                map_params,
                lut,
                no_local,
                prepare_layout,
                map_layout,
                prepare,
                map,
            }
        })
    }

    /// A bind group of the prepare pass from `src` to `work` (made once).
    pub fn bind_prepare(
        &self,
        ctx: &GpuContext,
        src: &wgpu::Buffer,
        work: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        super::bind_buffers(
            &ctx.device,
            &self.prepare_layout,
            "prepare",
            &[src, &self.prepare_params, work],
        )
    }

    /// A bind group of the tone-mapping pass from `work` to `out` (made once).
    pub fn bind_map(
        &self,
        ctx: &GpuContext,
        work: &wgpu::Buffer,
        out: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        self.bind_map_local(ctx, work, out, None)
    }

    /// [`ToneMapPass::bind_map`] that also reads a local operator's output
    /// (`(L_d, cone share)` per pixel, [`super::local::LocalPass::output`]).
    pub fn bind_map_local(
        &self,
        ctx: &GpuContext,
        work: &wgpu::Buffer,
        out: &wgpu::Buffer,
        local: Option<&wgpu::Buffer>,
    ) -> wgpu::BindGroup {
        super::bind_buffers(
            &ctx.device,
            &self.map_layout,
            "tonemap",
            &[
                work,
                &self.map_params,
                out,
                &self.lut,
                local.unwrap_or(&self.no_local),
            ],
        )
    }

    fn check(&self, pixels: u32) -> Result<(), GpuError> {
        if pixels == 0 || pixels > self.capacity {
            return Err(GpuError::Unsupported(format!(
                "a frame of {pixels} pixels in a tone-mapping pass built for 1..={}",
                self.capacity
            )));
        }
        Ok(())
    }

    /// Records `work = k·(M·src)` ([`ToneMapPass::bind_prepare`]'s
    /// buffers): the white-balance matrix `M` (`None` or the identity:
    /// skipped) and the input scale `k` (1: skipped), the order and the
    /// skips of the CPU (`eyelight_whitebalance::apply`, then the
    /// pipeline's scale).
    pub fn encode_prepare(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
        pixels: u32,
        balance: Option<&Mat3f>,
        k: f32,
    ) -> Result<(), GpuError> {
        self.check(pixels)?;
        if !(k.is_finite() && k > 0.0) {
            return Err(GpuError::Unsupported(format!(
                "the input scale must be finite and > 0, not {k}"
            )));
        }
        let m = balance.filter(|m| !m.is_identity());
        let p = PrepareParams {
            pixels,
            balance: m.is_some() as u32,
            scale_on: (k != 1.0) as u32,
            _pad: 0,
            k,
            _pad1: [0.0; 3],
            m: m.map(rows).unwrap_or([[0.0; 4]; 3]),
        };
        ctx.queue
            .write_buffer(&self.prepare_params, 0, bytemuck::bytes_of(&p));
        let (x, y) = grid(pixels);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("prepare"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, group, &[]);
        pass.set_pipeline(&self.prepare);
        pass.dispatch_workgroups(x, y, 1);
        Ok(())
    }

    /// Records the tone mapping of `pixels` pixels
    /// ([`ToneMapPass::bind_map`]'s buffers) by `op` at the frame context
    /// `ctx` (statistics of the prepared frame, the adaptation state, the
    /// colour options), writing display values in `encoding`.
    // The pass's inputs are all distinct per-frame values; a struct would
    // only rename them.
    #[allow(clippy::too_many_arguments)]
    pub fn encode_map(
        &self,
        gpu: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
        pixels: u32,
        op: &mut GpuOperator,
        ctx: &FrameContext,
        encoding: DisplayEncoding,
    ) -> Result<(), GpuError> {
        self.check(pixels)?;
        let w = eyelight_color::luminance::REC709_LUMINANCE;
        let mut p = MapParams {
            pixels,
            mode: 0,
            gamut: match ctx.color.gamut {
                Gamut::Desaturate => 0,
                Gamut::Clip => 1,
                Gamut::None => 2,
            },
            encoding: (encoding == DisplayEncoding::Srgb) as u32,
            saturation: ctx.color.saturation,
            k: 1.0,
            lut_base: 0,
            lut_len: 0,
            weights: [w[0] as f32, w[1] as f32, w[2] as f32, 0.0],
            m_in: [[0.0; 4]; 3],
            m_out: [[0.0; 4]; 3],
            c0: [0.0; 4],
            c1: [0.0; 4],
            c2: [0.0; 4],
            c3: [0.0; 4],
            tables: [[0; 4]; 3],
        };
        match op.kind {
            Kind::Reinhard => {
                let c = Reinhard::new(op.params.reinhard.clone())
                    .curve(&ctx.stats, ctx.adaptation.cone);
                p.mode = 6;
                p.c0 = [
                    c.scale as f32,
                    (1.0 / (c.white * c.white)) as f32,
                    c.white.is_finite() as u32 as f32,
                    0.0,
                ];
            }
            Kind::NakaRushton => {
                if let Some(base) = op.build_lut(ctx) {
                    p.lut_base = base;
                    p.lut_len = op.lut.len() as u32;
                    gpu.queue
                        .write_buffer(&self.lut, 0, bytemuck::cast_slice(&op.lut));
                } else {
                    p.mode = 7; // every pixel is black
                }
            }
            Kind::Mesopic => {
                let m = Mesopic::new(op.params.mesopic.clone(), op.params.naka_rushton.clone());
                let f = m.frame(ctx);
                let t = op.build_mesopic(&f, ctx);
                p.mode = 8;
                for (dst, src) in p.tables.iter_mut().zip(t) {
                    *dst = [src[0], src[1], src[2], 0];
                }
                let (cone, rod, d) = (f.cone.to_f32(), f.rod.to_f32(), f.display.to_f32());
                p.c0 = [cone.sigma, cone.n, f.mes as f32, (1.0 - f.mes) as f32];
                p.c1 = [rod.sigma, rod.n, d.mean_over_max, d.inv_m];
                p.c2 = [f.tint[0] as f32, f.tint[1] as f32, f.tint[2] as f32, 0.0];
                let ws = eyelight_color::luminance::REC709_SCOTOPIC;
                p.c3 = [ws[0] as f32, ws[1] as f32, ws[2] as f32, 0.0];
                if !op.lut.is_empty() {
                    gpu.queue
                        .write_buffer(&self.lut, 0, bytemuck::cast_slice(&op.lut));
                }
            }
            Kind::Pattanaik => {
                let curve = Pattanaik::new(op.params.pattanaik.clone()).curve(ctx);
                let (t, k) = op.build_pattanaik(&curve, ctx);
                p.mode = 9;
                for (dst, src) in p.tables.iter_mut().zip(t) {
                    *dst = [src[0], src[1], src[2], 0];
                }
                [p.c0, p.c1, p.c2] = k;
                let ws = eyelight_color::luminance::REC709_SCOTOPIC;
                p.c3 = [ws[0] as f32, ws[1] as f32, ws[2] as f32, 0.0];
                if !op.lut.is_empty() {
                    gpu.queue
                        .write_buffer(&self.lut, 0, bytemuck::cast_slice(&op.lut));
                }
            }
            Kind::Hable => {
                let h = Hable::new(op.params.hable.clone()).curve(ctx);
                p.mode = 1;
                p.k = h.scale;
                p.c0 = [h.scale, h.a, h.cb, h.de];
                p.c1 = [h.b, h.df, h.g0, h.white];
                p.c2 = [h.f_white, 0.0, 0.0, 0.0];
            }
            Kind::Aces(fit) => {
                p.k = exposure(op.params.aces.key, ctx) as f32;
                p.mode = match fit {
                    AcesFit::Hill => 2,
                    AcesFit::Narkowicz => 3,
                };
                p.m_in = rows(&ACES_HILL_INPUT.to_f32());
                p.m_out = rows(&ACES_HILL_OUTPUT.to_f32());
            }
            Kind::Agx => {
                let c = AgxCurve::new(exposure(op.params.agx.key, ctx));
                p.mode = 4;
                p.k = c.scale;
                p.m_in = rows(&c.inset);
                p.m_out = rows(&c.outset);
                p.c0 = [c.ev_min, c.ev_max, c.inv_range, 0.0];
                p.c1 = [c.poly[0], c.poly[1], c.poly[2], c.poly[3]];
                p.c2 = [c.poly[4], c.poly[5], c.poly[6], 0.0];
            }
            Kind::PbrNeutral => {
                p.mode = 5;
                p.k = exposure(op.params.pbr_neutral.key, ctx) as f32;
            }
            Kind::Photographic => {
                // The CPU's per-frame constants, rounded to f32 as its map does.
                let f = Photographic::new(op.params.photographic.clone()).frame(ctx);
                p.mode = 12;
                p.c0 = [
                    f.cone_scale as f32,
                    f.rod_scale as f32,
                    f.inv_white2 as f32,
                    f.mes as f32,
                ];
                p.c1 = [
                    f.tint[0] as f32,
                    f.tint[1] as f32,
                    f.tint[2] as f32,
                    (1.0 - f.mes) as f32,
                ];
                let ws = eyelight_color::luminance::REC709_SCOTOPIC;
                p.c3 = [ws[0] as f32, ws[1] as f32, ws[2] as f32, 0.0];
            }
            Kind::Local { receptor } => {
                p.mode = if receptor { 11 } else { 10 };
            }
        }
        gpu.queue
            .write_buffer(&self.map_params, 0, bytemuck::bytes_of(&p));
        let (x, y) = grid(pixels);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tonemap"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, group, &[]);
        pass.set_pipeline(&self.map);
        pass.dispatch_workgroups(x, y, 1);
        Ok(())
    }
}
