//! Propagation: the light of every cell flows into its six axial neighbours, one cell per
//! iteration, written as a gather so that each destination cell is computed by one task from
//! its sources in a fixed order (no scatter, no atomics, the same bits for any thread count).
//!
//! Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
//! Illumination" (I3D 2010), §5.2. A destination cell receives from each neighbour source cell
//! (light travelling along `d`, the unit axis from source to destination) through the five
//! faces of the destination that do not face back to the source:
//!
//! * the front face (normal `d`), seen from the source centre under
//!   `Δω_front = 4·asin(1/10) = 0.4006696846 sr`, central direction `d`;
//! * four side faces (normals `±e_b`, `±e_c`), each under `Δω_side = 0.4234313544 sr`, central
//!   directions `(2·d ± e)/√5` (2/√5 along `d`, ±1/√5 sideways).
//!
//! The five faces subtend together exactly what the shared back face does, a unit square at
//! half a cell, `4·asin(1/2) = 2π/3`: every ray from the source centre that enters the
//! destination leaves through one of them. So `Δω_front + 4·Δω_side = 2π/3`; the side value
//! widely copied in ports, 0.4234413544, breaks this by 4·10⁻⁵ sr (a typo; see
//! the `solid_angles` test, which also integrates the faces directly).
//!
//! Per face, the flux `Φ_f = Δω_f · max(0, I_src(ω_f))` (the source's SH intensity evaluated in
//! the face's central direction) is re-emitted from the destination centre as a Lambertian
//! emitter facing the face: `a_dst += (Δω_f / π)·max(0, a_src·Y(ω_f))·cosLobe(n_f)`, whose
//! integral is `Φ_f`. Without the clamp the step is linear and conserves the total flux of
//! any distribution exactly (the 30 faces' `Δω_f·Y(ω_f)` sum to `(4π·c₀, 0, 0, 0)`); with it,
//! an isotropic cell still conserves flux, and a cosine lobe gains flux because the clamp
//! discards the negative back lobe that L1 adds to every evaluation: 13.82 % per step for a
//! lobe along an axis, 11.38-14.09 % over all orientations, 12.5 % on average (the `energy`
//! test derives these from the face geometry alone and checks the kernel against them).
//!
//! **Occlusion** (§5.3): the transmittance of face `f` is `1 − clamp(max(B(ω_f), B(−ω_f)), 0, 1)`,
//! with `B` the geometry volume's blocking potential interpolated at the centre of the face
//! shared by source and destination (the mean of its four corner GV cells). Evaluated as the
//! paper's formula reads, `B(ω)` alone: since `B` is projected from clamped cosine lobes around the surfels' normals
//! it then blocks only light travelling *out of* the captured side, and an RSM sees only a
//! surface's lit side. An opaque surfel's cross-section `A·|n·ω|` is even in `ω`, so the
//! crate takes the larger of the two evaluations, which reconstructs it as
//! `(A/s²)·(0.25 + 0.5·|n·ω|)`. L1 limits what a wall can block: a surface covering a whole
//! face peaks at 0.75, so each crossing keeps at least a quarter of the light (the `occlusion`
//! test measures 26 % behind a wall). The paper leaves the first iteration unoccluded, lest the
//! injected VPLs be shadowed by the very surfaces they sit on (§5.3); this crate occludes every
//! iteration. Its VPLs are injected half a cell along their normal ([`crate::inject_vpls`]),
//! so a VPL's own surface lies in the geometry-volume plane of its cell's back face: its light
//! leaving forward is not blocked by it, and light leaving sideways crosses faces that carry
//! half of it (two of their four corner GV cells). An unoccluded first step, on the other hand,
//! carries the light of every VPL next to a wall one whole cell through the wall: a cell of
//! 0.5-2 m into a room (the outside bench's window rooms, LPV against one bounce: 6.07 → 4.81
//! (thin walls) and 1.27 → 0.65 (thick) with the first step occluded; docs/gi.md).
//!
//! **Iterations.** `L₀` is the injected volume; `Lᵢ = step(Lᵢ₋₁)` in ping-pong buffers; the
//! result is the accumulator `Σ_{i=0..N} Lᵢ` (the injected light included, so a surface also
//! sees the VPLs of its own cell). Light travels at most `N` cells (city-block distance).
//!
//! **Implementation** (for speed on two cores; `reference.rs` checks it against a direct f64
//! transcription of the formula above): the volumes are copied into a layout padded with one
//! zero cell on every side, so each neighbour is a fixed lane offset and a whole z-slice is
//! one run of lanes (the pad lanes between its rows are computed and set back to zero); the
//! five faces of a neighbour fold into per-neighbour constants (10 coefficients each); an
//! unoccluded slice gathers all six neighbours lane by lane into four accumulators per colour
//! and stores once; the 30 face transmittances per cell are computed once per propagation and
//! an occluded slice gathers three neighbours at a time (store, then add: the same sums in the
//! same order); a slice whose transmittances are all exactly 1 takes the unoccluded path
//! (`x·1 = x`, so the same bits). Work is split into fixed (cascade, 4-slice z-slab) tasks, and
//! a [`Propagator`] keeps every buffer from one call to the next.

use rayon::prelude::*;

use crate::error::LpvError;
use crate::sh::{self, gradient_index, Sh4, COSINE_LOBE_C0, COSINE_LOBE_C1, SH_C0, SH_C1};
use crate::volume::{GeometryVolume, ShVolume, SH_PLANES};

/// Solid angle of the destination's front face seen from the source centre,
/// `4·asin(1/10)` sr (a unit square at 1.5 cells: `4·asin(a·b / √((a² + 4h²)(b² + 4h²)))`).
pub const FRONT_SOLID_ANGLE: f32 = 0.400_669_7;
/// Solid angle of one side face of the destination seen from the source centre,
/// `(2π/3 − 4·asin(1/10)) / 4 = 0.4234313544` sr.
pub const SIDE_SOLID_ANGLE: f32 = 0.423_431_36;
/// `2/√5`, the component along `d` of a side face's central direction.
pub const SIDE_AXIAL: f32 = 0.894_427_2;
/// `1/√5`, the sideways component of a side face's central direction.
pub const SIDE_LATERAL: f32 = 0.447_213_6;

/// Z-slices per parallel task. Fixed, so the split never depends on the thread count (and a
/// gather gives the same bits for any split anyway).
pub const SLAB_Z: usize = 4;

/// The six neighbour directions, in the fixed order the gather visits them: the direction
/// light travels from the source cell to the destination, `+x, −x, +y, −y, +z, −z`. The
/// source of destination `x` is `x − d`.
pub const NEIGHBOURS: [([i32; 3], usize, f32); 6] = [
    ([1, 0, 0], 0, 1.0),
    ([-1, 0, 0], 0, -1.0),
    ([0, 1, 0], 1, 1.0),
    ([0, -1, 0], 1, -1.0),
    ([0, 0, 1], 2, 1.0),
    ([0, 0, -1], 2, -1.0),
];

/// How to propagate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PropagationOptions {
    /// Number of propagation steps; default 8 (the paper's setting for 32³). Range 0..=64.
    pub iterations: u32,
    /// Clamp each face's source intensity at 0 (the paper's `max(0, ·)`); default true.
    pub clamp: bool,
    /// Attenuate by the geometry volume's transmittance on every step (the first included,
    /// module documentation); default true. Without geometry volumes it does nothing.
    pub occlusion: bool,
}

impl Default for PropagationOptions {
    fn default() -> Self {
        Self {
            iterations: 8,
            clamp: true,
            occlusion: true,
        }
    }
}

impl PropagationOptions {
    /// Checks the iteration count.
    pub fn validate(&self) -> Result<(), LpvError> {
        if self.iterations > 64 {
            return Err(LpvError::InvalidConfig {
                parameter: "iterations",
                reason: format!("must be in 0..=64, got {}", self.iterations),
            });
        }
        Ok(())
    }
}

/// The central direction of face `face` (0 front, 1 `+e_b`, 2 `−e_b`, 3 `+e_c`, 4 `−e_c`,
/// with `b = (a+1) mod 3`, `c = (a+2) mod 3` for the neighbour's axis `a`) of neighbour
/// `neighbour` (index into [`NEIGHBOURS`]), and that face's outward normal.
pub fn face_geometry(neighbour: usize, face: usize) -> ([f32; 3], [f32; 3]) {
    let (_, a, sigma) = NEIGHBOURS[neighbour];
    let mut dir = [0.0f32; 3];
    let mut normal = [0.0f32; 3];
    if face == 0 {
        dir[a] = sigma;
        normal[a] = sigma;
    } else {
        let axis = if face <= 2 { (a + 1) % 3 } else { (a + 2) % 3 };
        let s = if face % 2 == 1 { 1.0 } else { -1.0 };
        dir[a] = sigma * SIDE_AXIAL;
        dir[axis] = s * SIDE_LATERAL;
        normal[axis] = s;
    }
    (dir, normal)
}

/// Per-neighbour transfer coefficients, precomputed once: everything in the face loop that
/// does not depend on the cell. `A`, `B`, `C` are the stored SH coefficients holding the
/// gradient along the neighbour's axis `a` and the two others (see
/// [`crate::sh::gradient_index`]).
#[derive(Debug, Clone, Copy)]
struct Transfer {
    idx: [usize; 3],
    /// `s_front = c₀·a₀ + front_a·A`.
    front_a: f32,
    /// side faces: `c₀·a₀ + side_a·A ± side_b·B` and `… ± side_c·C`.
    side_a: f32,
    side_b: f32,
    side_c: f32,
    /// `a₀ += out0_f·p_front + out0_s·Σ p_side`.
    out0_f: f32,
    out0_s: f32,
    /// `A += out_a·p_front`, `B += out_b·(p₊b − p₋b)`, `C += out_c·(p₊c − p₋c)`.
    out_a: f32,
    out_b: f32,
    out_c: f32,
}

impl Transfer {
    fn new(neighbour: usize) -> Self {
        let (_, a, sigma) = NEIGHBOURS[neighbour];
        let b = (a + 1) % 3;
        let c = (a + 2) % 3;
        let (ia, sa) = gradient_index(a);
        let (ib, sb) = gradient_index(b);
        let (ic, sc) = gradient_index(c);
        let inv_pi = std::f32::consts::FRAC_1_PI;
        let kf = FRONT_SOLID_ANGLE * inv_pi;
        let ks = SIDE_SOLID_ANGLE * inv_pi;
        Transfer {
            idx: [ia, ib, ic],
            front_a: SH_C1 * sigma * sa,
            side_a: SH_C1 * SIDE_AXIAL * sigma * sa,
            side_b: SH_C1 * SIDE_LATERAL * sb,
            side_c: SH_C1 * SIDE_LATERAL * sc,
            out0_f: COSINE_LOBE_C0 * kf,
            out0_s: COSINE_LOBE_C0 * ks,
            out_a: COSINE_LOBE_C1 * kf * sigma * sa,
            out_b: COSINE_LOBE_C1 * ks * sb,
            out_c: COSINE_LOBE_C1 * ks * sc,
        }
    }
}

/// Lanes per axis in the internal padded layout: the grid with one layer of zero cells on
/// every side, so every neighbour of a real cell is a plain lane offset (pads read as zero
/// light and zero blocking) and no boundary test is left in the inner loop.
const fn pitch(n: usize) -> usize {
    n + 2
}

/// Length of one plane in the padded layout, `(N + 2)³`.
const fn padded_plane(n: usize) -> usize {
    pitch(n) * pitch(n) * pitch(n)
}

/// Padded lane of cell `(x, y, z)`.
const fn lane(n: usize, x: usize, y: usize, z: usize) -> usize {
    ((z + 1) * pitch(n) + y + 1) * pitch(n) + x + 1
}

/// Copies `planes` planes of `n³` (x fastest) into the padded layout.
fn pad(src: &[f32], planes: usize, n: usize) -> Vec<f32> {
    let mut out = vec![0.0f32; planes * padded_plane(n)];
    for p in 0..planes {
        for z in 0..n {
            for y in 0..n {
                let s = p * n * n * n + (z * n + y) * n;
                let d = p * padded_plane(n) + lane(n, 0, y, z);
                out[d..d + n].copy_from_slice(&src[s..s + n]);
            }
        }
    }
    out
}

/// Copies `planes` planes of `n³` into the real cells of an existing padded buffer (whose
/// padding is zero and stays so).
fn pad_into(src: &[f32], planes: usize, n: usize, out: &mut [f32]) {
    for p in 0..planes {
        for z in 0..n {
            for y in 0..n {
                let s = p * n * n * n + (z * n + y) * n;
                let d = p * padded_plane(n) + lane(n, 0, y, z);
                out[d..d + n].copy_from_slice(&src[s..s + n]);
            }
        }
    }
}

/// The inverse of [`pad`].
fn unpad(src: &[f32], planes: usize, n: usize, out: &mut [f32]) {
    for p in 0..planes {
        for z in 0..n {
            for y in 0..n {
                let d = p * n * n * n + (z * n + y) * n;
                let s = p * padded_plane(n) + lane(n, 0, y, z);
                out[d..d + n].copy_from_slice(&src[s..s + n]);
            }
        }
    }
}

/// The geometry volume's blocking potential interpolated at the centre of every light-cell
/// face (Kaplanyan & Dachsbacher 2010, §5.3): for axis `a` and cell `(x, y, z)`, the mean of
/// the four GV cells at the corners of the cell's *lower* face along `a`, summed left to
/// right in the order `(0,0), (1,0), (0,1), (1,1)` over the two other axes
/// `(b, c) = (a+1, a+2) mod 3`, times 0.25. The face a neighbour's light crosses is the destination's lower face for `+a` and
/// the source's lower face for `−a`. Built once per propagation: the geometry does not change
/// between iterations.
///
/// From it, the transmittance of face `f` (central direction `ω_f`) is
/// `T_f = 1 − clamp(c₀·b₀ + |c₁·g_b·ω_f|, 0, 1)`, the two-sided evaluation
/// `max(B(ω_f), B(−ω_f))` of the module documentation; [`FaceBlocking::transmittance`]
/// evaluates it for one face.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceBlocking {
    resolution: u32,
    /// 12 planes (`4·axis + coefficient`) in the internal padded layout.
    data: Vec<f32>,
}

impl FaceBlocking {
    /// Face averages of `gv`, in parallel over the 12 planes.
    pub fn from_geometry(gv: &GeometryVolume) -> Self {
        let mut fb = Self {
            resolution: gv.resolution(),
            data: vec![0.0f32; 12 * padded_plane(gv.resolution() as usize)],
        };
        fb.fill(gv);
        fb
    }

    /// Recomputes the face averages of `gv` in place (same resolution; only real cells are
    /// written, the padding stays zero).
    fn fill(&mut self, gv: &GeometryVolume) {
        let n = gv.resolution() as usize;
        let m = n + 1;
        let plane = padded_plane(n);
        let gv_plane = gv.plane_len();
        let g = gv.as_slice();
        self.data
            .par_chunks_mut(plane)
            .enumerate()
            .for_each(|(p, out)| {
                let (a, i) = (p / 4, p % 4);
                let stride = [1, m, m * m];
                let (ob, oc) = (stride[(a + 1) % 3], stride[(a + 2) % 3]);
                let gp = &g[i * gv_plane..(i + 1) * gv_plane];
                for z in 0..n {
                    for y in 0..n {
                        let row = (z * m + y) * m;
                        let dst = lane(n, 0, y, z);
                        for (x, o) in out[dst..dst + n].iter_mut().enumerate() {
                            let c = row + x;
                            *o = 0.25 * (((gp[c] + gp[c + ob]) + gp[c + oc]) + gp[c + ob + oc]);
                        }
                    }
                }
            });
    }

    /// Cells per axis of the light volume.
    pub fn resolution(&self) -> u32 {
        self.resolution
    }

    /// The interpolated blocking SH at the lower face along `axis` of cell `cell`.
    pub fn lower_face(&self, axis: usize, cell: [u32; 3]) -> Sh4 {
        let n = self.resolution as usize;
        let l = lane(n, cell[0] as usize, cell[1] as usize, cell[2] as usize);
        let plane = padded_plane(n);
        std::array::from_fn(|i| self.data[(4 * axis + i) * plane + l])
    }

    /// Transmittance of face `face` (see [`face_geometry`]) for light arriving from
    /// `neighbour` (index into [`NEIGHBOURS`]) at destination cell `cell`, or `None` when the
    /// source lies outside the grid.
    pub fn transmittance(&self, neighbour: usize, face: usize, cell: [u32; 3]) -> Option<f32> {
        let (d, a, _) = NEIGHBOURS[neighbour];
        let n = self.resolution as i32;
        let src: [i32; 3] = std::array::from_fn(|i| cell[i] as i32 - d[i]);
        if src.iter().any(|&v| v < 0 || v >= n) {
            return None;
        }
        let face_cell = if d[a] > 0 {
            cell
        } else {
            src.map(|v| v as u32)
        };
        let b = self.lower_face(a, face_cell);
        let y = sh::basis(glam::Vec3::from_array(face_geometry(neighbour, face).0));
        let l1 = b[1] * y[1] + b[2] * y[2] + b[3] * y[3];
        Some(1.0 - unit(b[0] * y[0] + l1.abs()))
    }
}

/// `max(x, 0)` as a plain comparison (one `maxps` per four lanes; the inputs are finite).
#[inline(always)]
fn positive(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// `clamp(x, 0, 1)` as plain comparisons.
#[inline(always)]
fn unit(x: f32) -> f32 {
    let x = if x > 0.0 { x } else { 0.0 };
    if x < 1.0 {
        x
    } else {
        1.0
    }
}

/// The five face transmittances of one neighbour over a lane range, from the face blocking
/// SH `b0, ba, bb, bc` (stored coefficients 0, `A`, `B`, `C`). Same evaluation as
/// [`FaceBlocking::transmittance`], arranged like the source evaluation of [`contribution`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn transmittance_lanes(
    k: &Transfer,
    b0: &[f32],
    ba: &[f32],
    bb: &[f32],
    bc: &[f32],
    t: &mut [f32],
    len: usize,
) {
    let (b0, ba, bb, bc) = (&b0[..len], &ba[..len], &bb[..len], &bc[..len]);
    let (t0, rest) = t.split_at_mut(len);
    let (t1, rest) = rest.split_at_mut(len);
    let (t2, rest) = rest.split_at_mut(len);
    let (t3, rest) = rest.split_at_mut(len);
    let t4 = &mut rest[..len];
    for i in 0..len {
        let c = SH_C0 * b0[i];
        let vf = k.front_a * ba[i];
        let vs = k.side_a * ba[i];
        let tb = k.side_b * bb[i];
        let tc = k.side_c * bc[i];
        t0[i] = 1.0 - unit(c + vf.abs());
        t1[i] = 1.0 - unit(c + (vs + tb).abs());
        t2[i] = 1.0 - unit(c + (vs - tb).abs());
        t3[i] = 1.0 - unit(c + (vs + tc).abs());
        t4[i] = 1.0 - unit(c + (vs - tc).abs());
    }
}

/// Lanes of one z-slice's run, from cell `(0, 0, z)` to `(N−1, N−1, z)` in the padded layout
/// (the pad lanes between its rows included).
const fn run_len(n: usize) -> usize {
    (n - 1) * pitch(n) + n
}

/// The 30 face transmittances of every cell, computed once per propagation from the face
/// blocking (the geometry does not change between iterations), and for each z-slice whether
/// any of them differs from 1. Layout per slice run: `((z·6 + neighbour)·5 + face)·L + i`,
/// `L` = [`run_len`], `i` the lane within the run (pad lanes hold 1).
#[derive(Debug, Clone)]
struct Transmittance {
    data: Vec<f32>,
    occluded_slices: Vec<bool>,
}

impl Transmittance {
    fn new(fb: &FaceBlocking) -> Self {
        let n = fb.resolution as usize;
        let mut t = Self {
            data: vec![1.0f32; 30 * run_len(n) * n],
            occluded_slices: vec![false; n],
        };
        t.fill(fb);
        t
    }

    /// Recomputes every value from `fb` in place (same resolution), in parallel over slices.
    fn fill(&mut self, fb: &FaceBlocking) {
        let n = fb.resolution as usize;
        let plane = padded_plane(n);
        let p = pitch(n);
        let l = run_len(n);
        let transfers: [Transfer; 6] = std::array::from_fn(Transfer::new);
        let b = fb.data.as_slice();
        self.data
            .par_chunks_mut(30 * l)
            .zip(self.occluded_slices.par_iter_mut())
            .enumerate()
            .for_each(|(z, (t, occ))| {
                let lo = lane(n, 0, 0, z);
                for (nb, k) in transfers.iter().enumerate() {
                    let (d, a, sigma) = NEIGHBOURS[nb];
                    let off = (d[0] + d[1] * p as i32 + d[2] * (p * p) as i32).unsigned_abs();
                    let flo = if sigma > 0.0 { lo } else { lo + off as usize };
                    let bp = |i: usize| &b[(4 * a + i) * plane + flo..][..l];
                    transmittance_lanes(
                        k,
                        bp(0),
                        bp(k.idx[0]),
                        bp(k.idx[1]),
                        bp(k.idx[2]),
                        &mut t[5 * l * nb..5 * l * (nb + 1)],
                        l,
                    );
                }
                *occ = t.iter().any(|&v| v != 1.0);
            });
    }
}

/// The source rows of one neighbour for one colour (stored coefficients 0, `A`, `B`, `C`).
struct NeighbourRows<'a> {
    s0: &'a [f32],
    sa: &'a [f32],
    sb: &'a [f32],
    sc: &'a [f32],
}

/// What one neighbour adds to destination lane `i` without occlusion, as (coefficient 0, `A`,
/// `B`, `C`): the five faces' `(Δω_f/π)·max(0, a·Y(ω_f))·cosLobe(n_f)` summed (the same
/// arithmetic, in the same order, as [`gather_half_occluded`] with every transmittance 1).
#[inline(always)]
fn contribution<const CLAMP: bool>(
    k: &Transfer,
    r: &NeighbourRows,
    i: usize,
) -> (f32, f32, f32, f32) {
    let a0 = SH_C0 * r.s0[i];
    let ga = r.sa[i];
    let tb = k.side_b * r.sb[i];
    let tc = k.side_c * r.sc[i];
    let base = a0 + k.side_a * ga;
    let mut pf = a0 + k.front_a * ga;
    let mut ppb = base + tb;
    let mut pmb = base - tb;
    let mut ppc = base + tc;
    let mut pmc = base - tc;
    if CLAMP {
        pf = positive(pf);
        ppb = positive(ppb);
        pmb = positive(pmb);
        ppc = positive(ppc);
        pmc = positive(pmc);
    }
    (
        k.out0_f * pf + k.out0_s * ((ppb + pmb) + (ppc + pmc)),
        k.out_a * pf,
        k.out_b * (ppb - pmb),
        k.out_c * (ppc - pmc),
    )
}

/// One destination row of one colour without occlusion: all six neighbours gathered lane by
/// lane into four accumulators and stored once. The neighbours are visited in [`NEIGHBOURS`] order; each
/// axis's (`A`, `B`, `C`) are the stored coefficients (3, 1, 2) for x, (1, 2, 3) for y and
/// (2, 3, 1) for z ([`crate::sh::gradient_index`]).
#[inline(always)]
fn gather_row<const CLAMP: bool>(k: &[Transfer; 6], r: &[NeighbourRows; 6], out: [&mut [f32]; 4]) {
    let [o0, o1, o2, o3] = out;
    let len = o0.len();
    let (o1, o2, o3) = (&mut o1[..len], &mut o2[..len], &mut o3[..len]);
    for i in 0..len {
        let (mut c0, mut c1, mut c2, mut c3) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
        for nb in 0..2 {
            let (d0, da, db, dc) = contribution::<CLAMP>(&k[nb], &r[nb], i);
            c0 += d0;
            c3 += da;
            c1 += db;
            c2 += dc;
        }
        for nb in 2..4 {
            let (d0, da, db, dc) = contribution::<CLAMP>(&k[nb], &r[nb], i);
            c0 += d0;
            c1 += da;
            c2 += db;
            c3 += dc;
        }
        for nb in 4..6 {
            let (d0, da, db, dc) = contribution::<CLAMP>(&k[nb], &r[nb], i);
            c0 += d0;
            c2 += da;
            c3 += db;
            c1 += dc;
        }
        o0[i] = c0;
        o1[i] = c1;
        o2[i] = c2;
        o3[i] = c3;
    }
}

/// Three neighbours `first..first + 3` of one colour with occlusion, gathered lane by lane
/// into four accumulators: stored when `STORE` (the first half), added to the run otherwise
/// (the second half), so the sums keep the order of [`gather_row`]. `t[j]` holds the five
/// face transmittance runs of neighbour `first + j`, face-major.
#[inline(always)]
fn gather_half_occluded<const CLAMP: bool, const STORE: bool>(
    k: &[Transfer; 6],
    first: usize,
    r: &[NeighbourRows; 6],
    t: [&[f32]; 3],
    out: [&mut [f32]; 4],
) {
    let [o0, o1, o2, o3] = out;
    let len = o0.len();
    let (o1, o2, o3) = (&mut o1[..len], &mut o2[..len], &mut o3[..len]);
    let tf = |j: usize, f: usize| &t[j][f * len..(f + 1) * len];
    let t0 = [tf(0, 0), tf(0, 1), tf(0, 2), tf(0, 3), tf(0, 4)];
    let t1 = [tf(1, 0), tf(1, 1), tf(1, 2), tf(1, 3), tf(1, 4)];
    let t2 = [tf(2, 0), tf(2, 1), tf(2, 2), tf(2, 3), tf(2, 4)];
    let tt = [t0, t1, t2];
    for i in 0..len {
        let (mut c0, mut c1, mut c2, mut c3) = if STORE {
            (0.0f32, 0.0f32, 0.0f32, 0.0f32)
        } else {
            (o0[i], o1[i], o2[i], o3[i])
        };
        for (j, tj) in tt.iter().enumerate() {
            let nb = first + j;
            let (kk, rr) = (&k[nb], &r[nb]);
            let a0 = SH_C0 * rr.s0[i];
            let ga = rr.sa[i];
            let tb = kk.side_b * rr.sb[i];
            let tc = kk.side_c * rr.sc[i];
            let base = a0 + kk.side_a * ga;
            let mut pf = a0 + kk.front_a * ga;
            let mut ppb = base + tb;
            let mut pmb = base - tb;
            let mut ppc = base + tc;
            let mut pmc = base - tc;
            if CLAMP {
                pf = positive(pf);
                ppb = positive(ppb);
                pmb = positive(pmb);
                ppc = positive(ppc);
                pmc = positive(pmc);
            }
            pf *= tj[0][i];
            ppb *= tj[1][i];
            pmb *= tj[2][i];
            ppc *= tj[3][i];
            pmc *= tj[4][i];
            let d0 = kk.out0_f * pf + kk.out0_s * ((ppb + pmb) + (ppc + pmc));
            let da = kk.out_a * pf;
            let db = kk.out_b * (ppb - pmb);
            let dc = kk.out_c * (ppc - pmc);
            c0 += d0;
            match NEIGHBOURS[nb].1 {
                0 => {
                    c3 += da;
                    c1 += db;
                    c2 += dc;
                }
                1 => {
                    c1 += da;
                    c2 += db;
                    c3 += dc;
                }
                _ => {
                    c2 += da;
                    c3 += db;
                    c1 += dc;
                }
            }
        }
        o0[i] = c0;
        o1[i] = c1;
        o2[i] = c2;
        o3[i] = c3;
    }
}

/// One destination slab of one step in the padded layout: `dst` holds the 12 plane slices of
/// the slab's z-slices (`SLAB_Z·P²` lanes each, starting at lane `base`), whose real cells are
/// overwritten; `acc`, when given, the same lanes of the accumulator, added to.
#[allow(clippy::too_many_arguments)]
fn step_slab<const CLAMP: bool, const OCC: bool>(
    n: usize,
    src: &[f32],
    trans: Option<&Transmittance>,
    transfers: &[Transfer; 6],
    base: usize,
    dst: &mut [&mut [f32]],
    acc: Option<&mut [&mut [f32]]>,
) {
    let p = pitch(n);
    let plane = padded_plane(n);
    let slab_z = dst[0].len() / (p * p);
    let offsets: [usize; 6] = std::array::from_fn(|nb| {
        let d = NEIGHBOURS[nb].0;
        (d[0] + d[1] * p as i32 + d[2] * (p * p) as i32).unsigned_abs() as usize
    });
    let mut acc = acc;
    let z_first = (base / (p * p)) - 1;
    let len = run_len(n);
    for z in z_first..z_first + slab_z {
        // The whole z-slice as one run of lanes, from cell (0, 0, z) to (N−1, N−1, z): the pad
        // lanes between its rows are computed too, then set back to zero.
        let lo = lane(n, 0, 0, z);
        let src_lo: [usize; 6] = std::array::from_fn(|nb| {
            if NEIGHBOURS[nb].2 > 0.0 {
                lo - offsets[nb]
            } else {
                lo + offsets[nb]
            }
        });
        let off = lo - base;
        // Faces without geometry transmit exactly 1 (x·1 = x): a slice where every face does
        // takes the unoccluded kernel, the same bits, faster.
        let tslice = match trans {
            Some(t) if OCC && t.occluded_slices[z] => Some(&t.data[30 * len * z..][..30 * len]),
            _ => None,
        };
        if let Some(ts) = tslice {
            for colour in 0..3 {
                let rows: [NeighbourRows; 6] = std::array::from_fn(|nb| {
                    let k = &transfers[nb];
                    let sp = |i: usize| &src[(4 * colour + i) * plane + src_lo[nb]..][..len];
                    NeighbourRows {
                        s0: sp(0),
                        sa: sp(k.idx[0]),
                        sb: sp(k.idx[1]),
                        sc: sp(k.idx[2]),
                    }
                });
                let tn = |nb: usize| &ts[5 * len * nb..5 * len * (nb + 1)];
                let [d0, d1, d2, d3] = &mut dst[4 * colour..4 * colour + 4] else {
                    unreachable!("four coefficient planes per colour")
                };
                gather_half_occluded::<CLAMP, true>(
                    transfers,
                    0,
                    &rows,
                    [tn(0), tn(1), tn(2)],
                    [
                        &mut d0[off..off + len],
                        &mut d1[off..off + len],
                        &mut d2[off..off + len],
                        &mut d3[off..off + len],
                    ],
                );
                gather_half_occluded::<CLAMP, false>(
                    transfers,
                    3,
                    &rows,
                    [tn(3), tn(4), tn(5)],
                    [
                        &mut d0[off..off + len],
                        &mut d1[off..off + len],
                        &mut d2[off..off + len],
                        &mut d3[off..off + len],
                    ],
                );
            }
        } else {
            for colour in 0..3 {
                let rows: [NeighbourRows; 6] = std::array::from_fn(|nb| {
                    let k = &transfers[nb];
                    let sp = |i: usize| &src[(4 * colour + i) * plane + src_lo[nb]..][..len];
                    NeighbourRows {
                        s0: sp(0),
                        sa: sp(k.idx[0]),
                        sb: sp(k.idx[1]),
                        sc: sp(k.idx[2]),
                    }
                });
                let [d0, d1, d2, d3] = &mut dst[4 * colour..4 * colour + 4] else {
                    unreachable!("four coefficient planes per colour")
                };
                let out = [
                    &mut d0[off..off + len],
                    &mut d1[off..off + len],
                    &mut d2[off..off + len],
                    &mut d3[off..off + len],
                ];
                gather_row::<CLAMP>(transfers, &rows, out);
            }
        }
        for d in dst.iter_mut() {
            for y in 0..n - 1 {
                let end = lane(n, n - 1, y, z) + 1 - base;
                d[end] = 0.0;
                d[end + 1] = 0.0;
            }
        }
        if let Some(acc) = acc.as_deref_mut() {
            for (a, d) in acc.iter_mut().zip(dst.iter()) {
                for (av, dv) in a[off..off + len].iter_mut().zip(&d[off..off + len]) {
                    *av += *dv;
                }
            }
        }
    }
}

/// Splits a 12-plane padded buffer into per-slab lists of 12 plane slices, each slab
/// `SLAB_Z` real z-slices (the pad slices before and after belong to no slab), with the lane
/// where the slab starts.
fn slabs(buf: &mut [f32], n: usize) -> Vec<(usize, Vec<&mut [f32]>)> {
    let p = pitch(n);
    let slab = SLAB_Z * p * p;
    let mut planes: Vec<_> = buf
        .chunks_exact_mut(padded_plane(n))
        .map(|pl| pl[p * p..p * p * (n + 1)].chunks_mut(slab))
        .collect();
    (0..n.div_ceil(SLAB_Z))
        .map(|s| {
            let lists = planes
                .iter_mut()
                .map(|it| it.next().expect("every plane has the same slabs"))
                .collect();
            (p * p + s * slab, lists)
        })
        .collect()
}

struct Job<'a> {
    cascade: usize,
    base: usize,
    dst: Vec<&'a mut [f32]>,
    acc: Option<Vec<&'a mut [f32]>>,
}

/// One step for several cascades at once (padded buffers), in parallel over the fixed
/// (cascade, z-slab) tasks.
fn step_all(
    res: &[usize],
    srcs: &[Vec<f32>],
    dsts: &mut [Vec<f32>],
    accs: Option<&mut [Vec<f32>]>,
    blocking: &[Option<&Transmittance>],
    clamp: bool,
) {
    let transfers: [Transfer; 6] = std::array::from_fn(Transfer::new);
    type Slabs<'b> = std::vec::IntoIter<(usize, Vec<&'b mut [f32]>)>;
    let mut acc_slabs: Vec<Option<Slabs>> = match accs {
        Some(accs) => accs
            .iter_mut()
            .zip(res)
            .map(|(a, &n)| Some(slabs(a, n).into_iter()))
            .collect(),
        None => res.iter().map(|_| None).collect(),
    };
    let mut jobs: Vec<Job> = Vec::new();
    for (ci, d) in dsts.iter_mut().enumerate() {
        let n = res[ci];
        for (base, dst) in slabs(d, n) {
            jobs.push(Job {
                cascade: ci,
                base,
                dst,
                acc: acc_slabs[ci]
                    .as_mut()
                    .and_then(|it| it.next())
                    .map(|(_, a)| a),
            });
        }
    }
    jobs.par_iter_mut().for_each(|job| {
        let n = res[job.cascade];
        let src = &srcs[job.cascade];
        let b = blocking[job.cascade];
        let acc = job.acc.as_deref_mut();
        let (base, dst) = (job.base, &mut job.dst);
        match (clamp, b.is_some()) {
            (true, true) => step_slab::<true, true>(n, src, b, &transfers, base, dst, acc),
            (true, false) => step_slab::<true, false>(n, src, None, &transfers, base, dst, acc),
            (false, true) => step_slab::<false, true>(n, src, b, &transfers, base, dst, acc),
            (false, false) => step_slab::<false, false>(n, src, None, &transfers, base, dst, acc),
        }
    });
}

/// One propagation step of one volume: `dst` is overwritten with the light `src` sends into
/// every cell in one iteration, attenuated by `occlusion` when given, clamped per face when
/// `clamp`. Errors when the sizes differ.
pub fn propagate_step(
    src: &ShVolume,
    dst: &mut ShVolume,
    occlusion: Option<&FaceBlocking>,
    clamp: bool,
) -> Result<(), LpvError> {
    let n = src.resolution();
    if dst.resolution() != n || occlusion.is_some_and(|t| t.resolution() != n) {
        return Err(LpvError::Mismatch(format!(
            "propagate_step: source {n}³, destination {}³{}",
            dst.resolution(),
            occlusion
                .map(|t| format!(", face blocking {}³", t.resolution()))
                .unwrap_or_default()
        )));
    }
    let n = n as usize;
    let s = pad(src.as_slice(), SH_PLANES, n);
    let mut d = vec![vec![0.0f32; SH_PLANES * padded_plane(n)]];
    let t = occlusion.map(Transmittance::new);
    step_all(&[n], &[s], &mut d, None, &[t.as_ref()], clamp);
    unpad(&d[0], SH_PLANES, n, dst.as_mut_slice());
    Ok(())
}

/// Propagates every cascade's injected volume `options.iterations` times and returns the
/// accumulated volumes `Σ_{i=0..N} Lᵢ`, finest first. `geometry`, when given, holds one
/// geometry volume per cascade; occlusion applies on every step, and an empty
/// geometry volume is skipped (it blocks nothing, so the result has the same bits). All
/// cascades step together, in parallel over fixed (cascade, z-slab) tasks. A renderer that
/// propagates every frame keeps a [`Propagator`] instead, which reuses its buffers.
pub fn propagate(
    injected: &[ShVolume],
    geometry: Option<&[GeometryVolume]>,
    options: &PropagationOptions,
) -> Result<Vec<ShVolume>, LpvError> {
    let mut p = Propagator::new();
    p.propagate(injected, geometry, options)?;
    Ok(std::mem::take(&mut p.out))
}

/// The buffers of [`propagate`], kept from one call to the next (as a GPU keeps its storage
/// buffers): a call with the same cascade sizes as the previous one allocates nothing and
/// touches no fresh memory page. The results are the same bits as [`propagate`]'s.
#[derive(Debug, Default)]
pub struct Propagator {
    res: Vec<usize>,
    src: Vec<Vec<f32>>,
    dst: Vec<Vec<f32>>,
    acc: Vec<Vec<f32>>,
    blocking: Vec<Option<(FaceBlocking, Transmittance)>>,
    out: Vec<ShVolume>,
}

impl Propagator {
    /// No buffers yet; the first call allocates them.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`propagate`] into the kept buffers; returns the accumulated volumes, finest first.
    pub fn propagate(
        &mut self,
        injected: &[ShVolume],
        geometry: Option<&[GeometryVolume]>,
        options: &PropagationOptions,
    ) -> Result<&[ShVolume], LpvError> {
        options.validate()?;
        if let Some(g) = geometry {
            let sizes_match = g.len() == injected.len()
                && g.iter()
                    .zip(injected)
                    .all(|(g, v)| g.resolution() == v.resolution());
            if !sizes_match {
                return Err(LpvError::Mismatch(format!(
                    "propagate: {} light volumes but {} geometry volumes (or their sizes differ)",
                    injected.len(),
                    g.len()
                )));
            }
        }
        let res: Vec<usize> = injected.iter().map(|v| v.resolution() as usize).collect();
        if res != self.res {
            let buffers = || -> Vec<Vec<f32>> {
                res.iter()
                    .map(|&n| vec![0.0f32; SH_PLANES * padded_plane(n)])
                    .collect()
            };
            self.src = buffers();
            self.dst = buffers();
            self.acc = buffers();
            self.blocking = res.iter().map(|_| None).collect();
            self.out = res.iter().map(|&n| ShVolume::new(n as u32)).collect();
            self.res = res.clone();
        }
        // Face blocking and transmittances of the cascades that have geometry.
        let mut active = vec![false; res.len()];
        if let (Some(g), true) = (geometry, options.occlusion) {
            for ((slot, gv), on) in self.blocking.iter_mut().zip(g).zip(active.iter_mut()) {
                if gv.is_empty() {
                    continue;
                }
                *on = true;
                match slot {
                    Some((fb, t)) => {
                        fb.fill(gv);
                        t.fill(fb);
                    }
                    None => {
                        let fb = FaceBlocking::from_geometry(gv);
                        let t = Transmittance::new(&fb);
                        *slot = Some((fb, t));
                    }
                }
            }
        }
        let trans: Vec<Option<&Transmittance>> = self
            .blocking
            .iter()
            .zip(&active)
            .map(|(b, &on)| b.as_ref().filter(|_| on).map(|(_, t)| t))
            .collect();
        for ((v, &n), (s, a)) in injected
            .iter()
            .zip(&res)
            .zip(self.src.iter_mut().zip(self.acc.iter_mut()))
        {
            pad_into(v.as_slice(), SH_PLANES, n, s);
            pad_into(v.as_slice(), SH_PLANES, n, a);
        }
        for _ in 0..options.iterations {
            step_all(
                &res,
                &self.src,
                &mut self.dst,
                Some(&mut self.acc),
                &trans,
                options.clamp,
            );
            std::mem::swap(&mut self.src, &mut self.dst);
        }
        for ((a, &n), v) in self.acc.iter().zip(&res).zip(self.out.iter_mut()) {
            unpad(a, SH_PLANES, n, v.as_mut_slice());
        }
        Ok(&self.out)
    }
}
