//! Edge-preserving smoothing of a scalar image: the bilateral filter
//! (Tomasi & Manduchi 1998), exactly and by the bilateral grid
//! (Chen, Paris & Durand 2007, "Real-time edge-aware image processing with
//! the bilateral grid", SIGGRAPH; the signal-processing view of Paris &
//! Durand 2006/2009, "A fast approximation of the bilateral filter").
//!
//! Definition (both implementations):
//!
//! `BF[I](p) = Σ_q G_σs(‖p − q‖)·G_σr(I_p − I_q)·I_q / Σ_q G_σs(‖p − q‖)·G_σr(I_p − I_q)`
//!
//! with `G_σ(x) = exp(−x²/(2σ²))`; `σ_s` in pixels, `σ_r` in the units of
//! the image (for tone mapping: log10 or ln luminance). The sum runs over
//! the pixels inside the image only: at the border the weights are
//! renormalised over what exists (no padding, no mirroring).
//!
//! Holes: a non-finite sample (NaN, ±∞) has no weight. Its own output is the
//! spatial-only Gaussian average of the finite samples around it (0 when
//! there are none), so the output is always finite.
//!
//! Degenerate parameters: `σ_s` or `σ_r` not finite and positive gives the
//! identity (holes become 0).

use rayon::prelude::*;

/// Samples per σ along each grid axis (the cell is `σ/2`): 2 gives about
/// 46-50 dB PSNR against [`bilateral_exact`] on real log-luminance images
/// (the tests pin ≥ 40 dB).
pub const DEFAULT_SAMPLES_PER_SIGMA: f32 = 2.0;

/// Below this `σ_s` (pixels) the grid cell would be smaller than a pixel:
/// [`BilateralGrid::filter`] runs [`bilateral_exact`] instead (at most
/// 13×13 taps per pixel there).
pub const EXACT_BELOW_SIGMA_S: f32 = 2.0;

/// The largest grid, in cells (2 f32 each), and the most range cells:
/// beyond either the range cell is widened (less accurate; bounded memory,
/// at most 128 MiB). 1024 range cells at `σ_r/2` hold 512 σ_r: 205 decades
/// of log10 luminance at σ_r = 0.4.
pub const MAX_GRID_CELLS: usize = 1 << 24;
pub const MAX_RANGE_CELLS: usize = 1024;

/// Truncation of every Gaussian window, in σ.
const WINDOW_SIGMAS: f32 = 3.0;

/// Bilateral filter by the bilateral grid, with its buffers kept between
/// calls (steady-state use allocates nothing once the grid has reached its
/// largest size).
///
/// Method: every finite pixel `(x, y, I)` is splatted with trilinear
/// weights into a 3-D grid of homogeneous pairs `(w·z, w)` (`z` the range
/// coordinate in cells) with cells of
/// `σ_s/k` pixels and `σ_r/k` range units (`k` =
/// [`samples_per_sigma`](Self::samples_per_sigma)); the grid is blurred by
/// a separable Gaussian of `√(k² − 1/3)` cells per axis (linear splatting
/// and linear slicing each add a variance of 1/6 cell², so the total is
/// exactly `k` cells, i.e. σ); the output is the trilinear slice
/// `num/den` (back in src units) at `(x/c_s, y/c_s, I/c_r)`. Grid boundaries are zero (no
/// samples outside the image), which is the exact filter's renormalisation.
///
/// Every output value is a fixed-order sum: the result does not depend on
/// the number of rayon threads.
#[derive(Clone, Debug)]
pub struct BilateralGrid {
    /// Grid samples per σ on each axis; default
    /// [`DEFAULT_SAMPLES_PER_SIGMA`]. Larger is more accurate and slower
    /// (the grid grows with its cube).
    pub samples_per_sigma: f32,
    grid: Vec<[f32; 2]>,
    tmp: Vec<[f32; 2]>,
    kernel_s: Vec<f32>,
    kernel_r: Vec<f32>,
}

impl Default for BilateralGrid {
    fn default() -> Self {
        Self::new()
    }
}

/// Grid geometry of one call.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    /// Grid size: x, y, range.
    gw: usize,
    gh: usize,
    gd: usize,
    /// Pixels per spatial cell, range units per range cell.
    cell_s: f32,
    cell_r: f32,
    /// Range origin and end (the smallest and largest finite sample).
    r0: f32,
    r1: f32,
}

impl Geometry {
    #[inline]
    fn idx(&self, i: usize, j: usize, z: usize) -> usize {
        (j * self.gw + i) * self.gd + z
    }
}

impl BilateralGrid {
    /// A grid with the default sampling and no buffers yet.
    pub fn new() -> Self {
        BilateralGrid {
            samples_per_sigma: DEFAULT_SAMPLES_PER_SIGMA,
            grid: Vec::new(),
            tmp: Vec::new(),
            kernel_s: Vec::new(),
            kernel_r: Vec::new(),
        }
    }

    /// Bilateral filter of `src` (row-major, `width·height`) into `dst`
    /// (module doc for the definition, borders and holes). `σ_s` in pixels,
    /// `σ_r` in the units of `src`.
    ///
    /// # Panics
    /// When `src` or `dst` is not `width·height` long.
    pub fn filter(
        &mut self,
        src: &[f32],
        width: usize,
        height: usize,
        sigma_s: f32,
        sigma_r: f32,
        dst: &mut [f32],
    ) {
        check_sizes(src, width, height, dst);
        if src.is_empty() {
            return;
        }
        if !(sigma_s.is_finite() && sigma_s > 0.0 && sigma_r.is_finite() && sigma_r > 0.0) {
            identity(src, dst);
            return;
        }
        if sigma_s < EXACT_BELOW_SIGMA_S {
            bilateral_exact(src, width, height, sigma_s, sigma_r, dst);
            return;
        }
        let k = if self.samples_per_sigma.is_finite() && self.samples_per_sigma >= 1.0 {
            self.samples_per_sigma
        } else {
            DEFAULT_SAMPLES_PER_SIGMA
        };
        let (lo, hi) = finite_range(src);
        if lo > hi {
            // Nothing finite: every pixel is a hole with no neighbours.
            dst.fill(0.0);
            return;
        }
        // Spatial cell σ_s/k, widened when the grid's plane alone would
        // pass a third of the cell budget (8K frames at σ_s ≈ 2 px).
        let min_cell = ((width * height) as f64 * 3.0 / MAX_GRID_CELLS as f64).sqrt() as f32;
        let cell_s = (sigma_s / k).max(min_cell);
        let gw = ((width - 1) as f32 / cell_s) as usize + 2;
        let gh = ((height - 1) as f32 / cell_s) as usize + 2;
        let mut cell_r = sigma_r / k;
        // f64: the span of two extreme f32 values overflows f32.
        let span = hi as f64 - lo as f64;
        let max_depth = (MAX_GRID_CELLS / (gw * gh)).clamp(3, MAX_RANGE_CELLS);
        if span / cell_r as f64 + 2.0 > max_depth as f64 {
            cell_r = (span / (max_depth - 2) as f64 * (1.0 + 1e-6)) as f32;
            if !(cell_r.is_finite() && cell_r > 0.0) {
                cell_r = f32::MAX;
            }
        }
        let gd = ((span / cell_r as f64) as usize + 2).min(max_depth);
        let geo = Geometry {
            gw,
            gh,
            gd,
            cell_s,
            cell_r,
            r0: lo,
            r1: hi,
        };
        let n = gw * gh * gd;
        self.grid.clear();
        self.grid.resize(n, [0.0; 2]);
        self.tmp.clear();
        self.tmp.resize(n, [0.0; 2]);

        splat(src, width, height, &geo, &mut self.grid);

        // Grid blur of √(k² − 1/3) cells per axis (type doc), k = σ/cell on
        // each axis (below 2 only where a cell was widened).
        let grid_sigma = |k: f32| (k * k - 1.0 / 3.0).max(0.25).sqrt();
        gaussian_kernel(grid_sigma(sigma_s / cell_s), &mut self.kernel_s);
        gaussian_kernel(grid_sigma(sigma_r / cell_r), &mut self.kernel_r);
        blur_x(&self.grid, &mut self.tmp, &geo, &self.kernel_s);
        blur_y(&self.tmp, &mut self.grid, &geo, &self.kernel_s);
        blur_z(&self.grid, &mut self.tmp, &geo, &self.kernel_r);

        slice(src, width, &geo, &self.tmp, dst);
    }
}

fn check_sizes(src: &[f32], width: usize, height: usize, dst: &[f32]) {
    let n = width.checked_mul(height).expect("image size overflows");
    assert_eq!(src.len(), n, "bilateral: src is not width·height");
    assert_eq!(dst.len(), n, "bilateral: dst is not width·height");
}

fn identity(src: &[f32], dst: &mut [f32]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = if s.is_finite() { s } else { 0.0 };
    }
}

/// Smallest and largest finite value (`(∞, −∞)` when none), in a fixed order.
fn finite_range(src: &[f32]) -> (f32, f32) {
    src.par_chunks(1 << 16)
        .map(|c| {
            c.iter()
                .filter(|v| v.is_finite())
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                })
        })
        .reduce(
            || (f32::INFINITY, f32::NEG_INFINITY),
            |(a, b), (c, d)| (a.min(c), b.max(d)),
        )
}

/// `exp(−t²/(2σ²))` for `t = −r..=r`, `r = ⌈3σ⌉`, normalised to sum 1 (the
/// grid's blur kernel; public for the GPU mirror).
pub fn gaussian_kernel(sigma: f32, out: &mut Vec<f32>) {
    let r = (WINDOW_SIGMAS * sigma).ceil().max(1.0) as usize;
    out.clear();
    let inv = 1.0 / (2.0 * sigma as f64 * sigma as f64);
    let mut sum = 0.0f64;
    for t in 0..=2 * r {
        let d = t as f64 - r as f64;
        let w = (-d * d * inv).exp();
        sum += w;
        out.push(w as f32);
    }
    for w in out.iter_mut() {
        *w = (*w as f64 / sum) as f32;
    }
}

/// Range cell and fraction of a finite sample (`zi ≤ gd − 2`, `fz ∈ [0, 1]`)
/// and its range coordinate in cells. The grid accumulates that coordinate
/// rather than the value: it is bounded by the grid depth, so no sum can
/// overflow f32 even for samples near ±f32::MAX.
#[inline]
fn range_coord(v: f32, geo: &Geometry) -> (usize, f32, f32) {
    let z = ((v as f64 - geo.r0 as f64) / geo.cell_r as f64).max(0.0);
    let zi = (z as usize).min(geo.gd - 2);
    (zi, ((z - zi as f64) as f32).clamp(0.0, 1.0), z as f32)
}

/// A value of the grid's range axis (cells from `r0`) back in src units,
/// inside the finite range of the image.
#[inline]
fn range_value(z: f32, geo: &Geometry) -> f32 {
    let v = geo.r0 as f64 + z.max(0.0) as f64 * geo.cell_r as f64;
    (v as f32).clamp(geo.r0, geo.r1)
}

/// Trilinear splat, one task per grid row `j`: it gathers the pixel rows
/// whose linear weight reaches `j`, in increasing order.
fn splat(src: &[f32], width: usize, height: usize, geo: &Geometry, grid: &mut [[f32; 2]]) {
    let row = geo.gw * geo.gd;
    grid.par_chunks_mut(row).enumerate().for_each(|(j, g)| {
        let y_lo = (((j as f32 - 1.0) * geo.cell_s).floor().max(0.0)) as usize;
        let y_hi = ((((j as f32 + 1.0) * geo.cell_s).ceil()) as usize).min(height - 1);
        for y in y_lo..=y_hi {
            let gy = y as f32 / geo.cell_s;
            let wy = 1.0 - (gy - j as f32).abs();
            if wy <= 0.0 {
                continue;
            }
            for (x, &v) in src[y * width..(y + 1) * width].iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let gx = x as f32 / geo.cell_s;
                let i = gx as usize;
                let fx = gx - i as f32;
                let (zi, fz, u) = range_coord(v, geo);
                for (ii, wx) in [(i, 1.0 - fx), (i + 1, fx)] {
                    let base = ii * geo.gd + zi;
                    let w0 = wy * wx * (1.0 - fz);
                    let w1 = wy * wx * fz;
                    g[base][0] += w0 * u;
                    g[base][1] += w0;
                    g[base + 1][0] += w1 * u;
                    g[base + 1][1] += w1;
                }
            }
        }
    });
}

fn blur_x(src: &[[f32; 2]], dst: &mut [[f32; 2]], geo: &Geometry, k: &[f32]) {
    let r = k.len() / 2;
    let row = geo.gw * geo.gd;
    dst.par_chunks_mut(row).enumerate().for_each(|(j, d)| {
        let s = &src[j * row..(j + 1) * row];
        for i in 0..geo.gw {
            let t0 = i.saturating_sub(r);
            let t1 = (i + r).min(geo.gw - 1);
            let out = &mut d[i * geo.gd..(i + 1) * geo.gd];
            out.fill([0.0; 2]);
            for t in t0..=t1 {
                let w = k[t + r - i];
                let inp = &s[t * geo.gd..(t + 1) * geo.gd];
                for (o, v) in out.iter_mut().zip(inp) {
                    o[0] += w * v[0];
                    o[1] += w * v[1];
                }
            }
        }
    });
}

fn blur_y(src: &[[f32; 2]], dst: &mut [[f32; 2]], geo: &Geometry, k: &[f32]) {
    let r = k.len() / 2;
    let row = geo.gw * geo.gd;
    dst.par_chunks_mut(row).enumerate().for_each(|(j, d)| {
        d.fill([0.0; 2]);
        let t0 = j.saturating_sub(r);
        let t1 = (j + r).min(geo.gh - 1);
        for t in t0..=t1 {
            let w = k[t + r - j];
            let inp = &src[t * row..(t + 1) * row];
            for (o, v) in d.iter_mut().zip(inp) {
                o[0] += w * v[0];
                o[1] += w * v[1];
            }
        }
    });
}

fn blur_z(src: &[[f32; 2]], dst: &mut [[f32; 2]], geo: &Geometry, k: &[f32]) {
    let r = k.len() / 2;
    let gd = geo.gd;
    dst.par_chunks_mut(geo.gw * gd)
        .zip(src.par_chunks(geo.gw * gd))
        .for_each(|(d, s)| {
            for (dc, sc) in d.chunks_exact_mut(gd).zip(s.chunks_exact(gd)) {
                for (z, o) in dc.iter_mut().enumerate() {
                    let t0 = z.saturating_sub(r);
                    let t1 = (z + r).min(gd - 1);
                    let mut acc = [0.0f32; 2];
                    for (t, v) in sc.iter().enumerate().take(t1 + 1).skip(t0) {
                        let w = k[t + r - z];
                        acc[0] += w * v[0];
                        acc[1] += w * v[1];
                    }
                    *o = acc;
                }
            }
        });
}

/// Trilinear slice `num/den` at every pixel, parallel over rows.
fn slice(src: &[f32], width: usize, geo: &Geometry, grid: &[[f32; 2]], dst: &mut [f32]) {
    dst.par_chunks_mut(width)
        .zip(src.par_chunks(width))
        .enumerate()
        .for_each(|(y, (d, s))| {
            let gy = y as f32 / geo.cell_s;
            let j = gy as usize;
            let fy = gy - j as f32;
            for (x, (o, &v)) in d.iter_mut().zip(s).enumerate() {
                let gx = x as f32 / geo.cell_s;
                let i = gx as usize;
                let fx = gx - i as f32;
                let corners = [
                    (i, j, (1.0 - fx) * (1.0 - fy)),
                    (i + 1, j, fx * (1.0 - fy)),
                    (i, j + 1, (1.0 - fx) * fy),
                    (i + 1, j + 1, fx * fy),
                ];
                let mut num = 0.0f32;
                let mut den = 0.0f32;
                if v.is_finite() {
                    let (zi, fz, _) = range_coord(v, geo);
                    for (ci, cj, w) in corners {
                        let b = geo.idx(ci, cj, zi);
                        let a = grid[b];
                        let c = grid[b + 1];
                        num += w * ((1.0 - fz) * a[0] + fz * c[0]);
                        den += w * ((1.0 - fz) * a[1] + fz * c[1]);
                    }
                    // A finite sample always has its own weight in the grid;
                    // only an underflow leaves nothing, and then the pixel
                    // is its own best estimate.
                    *o = if den > 1e-30 {
                        range_value(num / den, geo)
                    } else {
                        v
                    };
                } else {
                    for (ci, cj, w) in corners {
                        let b = geo.idx(ci, cj, 0);
                        for c in &grid[b..b + geo.gd] {
                            num += w * c[0];
                            den += w * c[1];
                        }
                    }
                    *o = if den > 1e-30 {
                        range_value(num / den, geo)
                    } else {
                        0.0
                    };
                }
            }
        });
}

/// The bilateral filter by brute force (module doc), windowed at `3σ_s`
/// (a `(2⌈3σ_s⌉ + 1)²` square): the reference [`BilateralGrid`] is
/// measured against. Parallel over rows; `O(N·σ_s²)`.
///
/// # Panics
/// When `src` or `dst` is not `width·height` long.
pub fn bilateral_exact(
    src: &[f32],
    width: usize,
    height: usize,
    sigma_s: f32,
    sigma_r: f32,
    dst: &mut [f32],
) {
    check_sizes(src, width, height, dst);
    if src.is_empty() {
        return;
    }
    if !(sigma_s.is_finite() && sigma_s > 0.0 && sigma_r.is_finite() && sigma_r > 0.0) {
        identity(src, dst);
        return;
    }
    let r = (WINDOW_SIGMAS * sigma_s).ceil() as usize;
    let inv_s = 1.0 / (2.0 * sigma_s as f64 * sigma_s as f64);
    let spatial: Vec<f32> = (0..=r)
        .map(|d: usize| (-((d * d) as f64) * inv_s).exp() as f32)
        .collect();
    let inv_r = 1.0 / (2.0 * sigma_r as f64 * sigma_r as f64);
    dst.par_chunks_mut(width).enumerate().for_each(|(y, d)| {
        let y0 = y.saturating_sub(r);
        let y1 = (y + r).min(height - 1);
        for (x, o) in d.iter_mut().enumerate() {
            let x0 = x.saturating_sub(r);
            let x1 = (x + r).min(width - 1);
            let c = src[y * width + x];
            let finite = c.is_finite();
            let mut num = 0.0f64;
            let mut den = 0.0f64;
            for qy in y0..=y1 {
                let wy = spatial[qy.abs_diff(y)];
                for qx in x0..=x1 {
                    let v = src[qy * width + qx];
                    if !v.is_finite() {
                        continue;
                    }
                    let mut w = (wy * spatial[qx.abs_diff(x)]) as f64;
                    if finite {
                        let dv = v as f64 - c as f64;
                        w *= (-dv * dv * inv_r).exp();
                    }
                    num += w * v as f64;
                    den += w;
                }
            }
            *o = if den > 0.0 {
                (num / den) as f32
            } else if finite {
                c
            } else {
                0.0
            };
        }
    });
}
