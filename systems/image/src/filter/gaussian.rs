//! Gaussian blur of a scalar image, `G_σ(x) = exp(−x²/(2σ²))/(√(2π)·σ)`
//! per axis (separable), σ in pixels.
//!
//! Border: the image is extended by zeros and the result divided by the
//! blur of the all-ones image over the same support ("normalised
//! convolution"), i.e. the weights are renormalised over the pixels that
//! exist. A constant image stays exactly constant up to rounding, and
//! nothing from outside leaks in (no mirroring, no wrap-around).
//!
//! Two implementations, chosen by σ:
//! - σ < [`RECURSIVE_FROM_SIGMA`]: a direct FIR convolution with the
//!   sampled Gaussian truncated at `⌈4σ⌉` and normalised to sum 1
//!   ([`blur_exact`] is this for every σ: the reference).
//! - larger σ: the third-order recursive Gaussian of Young & van Vliet
//!   (1995, "Recursive implementation of the Gaussian filter", Signal
//!   Processing 44), a causal and an anti-causal IIR pass per axis whose
//!   cost does not depend on σ. Each line is extended by `⌈4σ⌉` zeros at
//!   both ends so the passes start from rest (the causal pass over the
//!   leading zeros stays exactly 0, so only the trailing ones are stored). Its impulse response is not an
//!   exact Gaussian: the tests pin its error against [`blur_exact`] (max
//!   abs error below 1% of the input range on a real image).
//!
//! Both are parallel over rows or columns and every output is one
//! fixed-order sum: results do not depend on the thread count. The loops
//! are laid out for the vector units: the FIR accumulates blocks of
//! outputs in registers; the recursive filter, sequential along a line,
//! runs many lines side by side as lanes: vertically on strips of columns
//! (read straight from the image, written strip-major), horizontally on
//! blocks of rows gathered from those strips into interleaved lines, so no
//! full-image transpose or padded copy is made.

use rayon::prelude::*;

/// From this σ (pixels) on, [`GaussianBlur`] uses the recursive filter.
pub const RECURSIVE_FROM_SIGMA: f32 = 4.0;

/// FIR truncation, in σ (tail mass 6e-5).
const FIR_SIGMAS: f32 = 4.0;

/// Columns per task of a vertical recursive pass (the lanes its
/// recursion runs on side by side).
const STRIP: usize = 64;

/// Rows per task of a horizontal recursive pass (its lanes).
const LANES: usize = 32;

/// Columns per tile of the gather and scatter of a horizontal recursive
/// pass.
const TILE: usize = 16;

/// Output rows per task of the FIR.
const BAND: usize = 64;

/// Outputs accumulated in registers by the FIR loops.
const BLOCK: usize = 32;

/// A Gaussian blur with its scratch buffers (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct GaussianBlur {
    /// Recursive: the vertical pass, strip-major (`STRIP` columns ×
    /// `height + pad` rows per strip).
    tmp: Vec<f32>,
    /// Recursive: per block of `LANES` rows, the rows interleaved
    /// (`(width + pad) × LANES`, lane = row).
    lanes: Vec<f32>,
    kernel: Vec<f32>,
    norm_x: Vec<f32>,
    norm_y: Vec<f32>,
    line: Vec<f32>,
    /// [`GaussianBlur::blur_rgb_fir`]: one channel in and out.
    plane_in: Vec<f32>,
    plane_out: Vec<f32>,
}

/// The support radius of the FIR for σ pixels: `⌈4σ⌉` (at least 1) for
/// σ ≥ 0.1, 0 below (where the blur is a copy). A pixel's blurred value
/// depends on the pixels within this distance only, per axis.
pub fn fir_radius(sigma: f32) -> usize {
    if sigma.is_finite() && sigma >= 0.1 {
        (FIR_SIGMAS * sigma).ceil().max(1.0) as usize
    } else {
        0
    }
}

/// The sampled Gaussian `exp(−t²/(2σ²))`, `t = −r..=r`, `r = ⌈4σ⌉`,
/// normalised to sum 1 (in f64, then rounded).
pub fn gaussian_kernel(sigma: f32, out: &mut Vec<f32>) {
    let r = (FIR_SIGMAS * sigma).ceil().max(1.0) as usize;
    out.clear();
    let inv = 1.0 / (2.0 * sigma as f64 * sigma as f64);
    let w: Vec<f64> = (0..=2 * r)
        .map(|t| {
            let d = t as f64 - r as f64;
            (-d * d * inv).exp()
        })
        .collect();
    let sum: f64 = w.iter().sum();
    out.extend(w.iter().map(|v| (v / sum) as f32));
}

fn check(src: &[f32], width: usize, height: usize, dst: &[f32]) {
    let n = width.checked_mul(height).expect("image size overflows");
    assert_eq!(src.len(), n, "gaussian: src is not width·height");
    assert_eq!(dst.len(), n, "gaussian: dst is not width·height");
}

/// Renormalisation of a zero-extended FIR at each position of a line of `n`
/// (`1/Σ` of the taps that fall inside the line; public for the GPU mirror).
pub fn fir_norm(k: &[f32], n: usize, out: &mut Vec<f32>) {
    let r = k.len() / 2;
    out.clear();
    out.extend((0..n).map(|i| {
        let t0 = r.saturating_sub(i);
        let t1 = (r + n - 1 - i).min(2 * r);
        let s: f32 = k[t0..=t1].iter().sum();
        1.0 / s
    }));
}

/// `d[x] = n[x]·Σ_t k[t]·p[x + t]` over a zero-padded line `p`
/// (`d.len() + k.len() − 1` long). The sum runs over `t` in order, so a
/// block of [`BLOCK`] outputs is accumulated in registers and every output
/// is the same ordered sum as in the scalar tail.
fn fir_line(p: &[f32], k: &[f32], norm: &[f32], d: &mut [f32]) {
    let n = d.len();
    let mut x = 0;
    while x + BLOCK <= n {
        let mut acc = [0.0f32; BLOCK];
        for (t, &w) in k.iter().enumerate() {
            let src: &[f32; BLOCK] = p[x + t..x + t + BLOCK].try_into().expect("block");
            for (a, &v) in acc.iter_mut().zip(src) {
                *a += w * v;
            }
        }
        for ((o, a), &s) in d[x..x + BLOCK].iter_mut().zip(acc).zip(&norm[x..]) {
            *o = a * s;
        }
        x += BLOCK;
    }
    for x in x..n {
        let mut a = 0.0f32;
        for (t, &w) in k.iter().enumerate() {
            a += w * p[x + t];
        }
        d[x] = a * norm[x];
    }
}

/// The separable FIR of `src` (`width × height`) into `dst`: horizontal
/// pass `k` renormalised by `nx`, then vertical pass `k` renormalised by
/// `ny` (zero extension, module doc). Parallel over bands of [`BAND`]
/// output rows; each task keeps the horizontal pass of its band and the
/// `r` rows either side in a buffer of its own, so the intermediate image
/// stays in cache instead of making a round trip through memory (the rows
/// either side are computed by both neighbouring bands, identically). Every
/// output is the same ordered sum whatever the split.
#[allow(clippy::too_many_arguments)]
fn fir_2d(
    src: &[f32],
    width: usize,
    height: usize,
    k: &[f32],
    nx: &[f32],
    ny: &[f32],
    dst: &mut [f32],
) {
    let r = k.len() / 2;
    dst.par_chunks_mut(width * BAND).enumerate().for_each_init(
        || (Vec::new(), Vec::new()),
        |(rows, line), (bi, d)| {
            let y0 = bi * BAND;
            let y1 = y0 + d.len() / width;
            let ya = y0.saturating_sub(r);
            let yb = (y1 + r).min(height);
            rows.resize((yb - ya) * width, 0.0);
            line.resize(width + 2 * r, 0.0);
            line[..r].fill(0.0);
            line[r + width..].fill(0.0);
            for (y, out) in (ya..yb).zip(rows.chunks_exact_mut(width)) {
                line[r..r + width].copy_from_slice(&src[y * width..(y + 1) * width]);
                fir_line(line, k, nx, out);
            }
            for (y, out) in (y0..y1).zip(d.chunks_exact_mut(width)) {
                fir_col(rows, width, height, ya, y, k, ny[y], out);
            }
        },
    );
}

/// Output row `y` of the vertical FIR from the horizontally filtered rows
/// `ya..` in `rows`: [`BLOCK`] columns at a time accumulated in registers
/// over the source rows `y − r..=y + r` that exist (the same ordered sum
/// per output as [`fir_line`]), times the renormalisation `n`.
#[allow(clippy::too_many_arguments)]
fn fir_col(
    rows: &[f32],
    width: usize,
    height: usize,
    ya: usize,
    y: usize,
    k: &[f32],
    n: f32,
    d: &mut [f32],
) {
    let r = k.len() / 2;
    let t0 = r.saturating_sub(y);
    let t1 = (r + height - 1 - y).min(2 * r);
    let taps = &k[t0..=t1];
    let row0 = (y + t0 - r - ya) * width;
    let mut x = 0;
    while x + BLOCK <= width {
        let mut acc = [0.0f32; BLOCK];
        for (t, &w) in taps.iter().enumerate() {
            let o = row0 + t * width + x;
            let s: &[f32; BLOCK] = rows[o..o + BLOCK].try_into().expect("block");
            for (a, &v) in acc.iter_mut().zip(s) {
                *a += w * v;
            }
        }
        for (o, a) in d[x..x + BLOCK].iter_mut().zip(acc) {
            *o = a * n;
        }
        x += BLOCK;
    }
    for x in x..width {
        let mut a = 0.0f32;
        for (t, &w) in taps.iter().enumerate() {
            a += w * rows[row0 + t * width + x];
        }
        d[x] = a * n;
    }
}

/// Young & van Vliet 1995 coefficients `(B, b1/b0, b2/b0, b3/b0)` for σ
/// (their eqs. 11b and 8c; σ ≥ 0.5; public for the GPU mirror).
pub fn yvv_coefficients(sigma: f64) -> (f32, f32, f32, f32) {
    let q = if sigma >= 2.5 {
        0.98711 * sigma - 0.96330
    } else {
        3.97156 - 4.14554 * (1.0 - 0.26891 * sigma).sqrt()
    };
    let q2 = q * q;
    let q3 = q2 * q;
    let b0 = 1.57825 + 2.44413 * q + 1.4281 * q2 + 0.422205 * q3;
    let b1 = 2.44413 * q + 2.85619 * q2 + 1.26661 * q3;
    let b2 = -(1.4281 * q2 + 1.26661 * q3);
    let b3 = 0.422205 * q3;
    let big_b = 1.0 - (b1 + b2 + b3) / b0;
    (
        big_b as f32,
        (b1 / b0) as f32,
        (b2 / b0) as f32,
        (b3 / b0) as f32,
    )
}

/// The recursive filter along one line held in `buf` (padded with `pad`
/// zeros at its end already), in place: causal then anti-causal pass.
fn yvv_line(buf: &mut [f32], c: (f32, f32, f32, f32)) {
    let (bb, b1, b2, b3) = c;
    let (mut w1, mut w2, mut w3) = (0.0f32, 0.0f32, 0.0f32);
    for v in buf.iter_mut() {
        let w = bb * *v + b1 * w1 + b2 * w2 + b3 * w3;
        w3 = w2;
        w2 = w1;
        w1 = w;
        *v = w;
    }
    let (mut y1, mut y2, mut y3) = (0.0f32, 0.0f32, 0.0f32);
    for v in buf.iter_mut().rev() {
        let y = bb * *v + b1 * y1 + b2 * y2 + b3 * y3;
        y3 = y2;
        y2 = y1;
        y1 = y;
        *v = y;
    }
}

/// Renormalisation of the recursive filter on a line of `n` (the filtered
/// ones line, inverted; public for the GPU mirror). `pad` zeros follow the
/// line, `line` is scratch.
pub fn yvv_norm(
    n: usize,
    pad: usize,
    c: (f32, f32, f32, f32),
    line: &mut Vec<f32>,
    out: &mut Vec<f32>,
) {
    line.clear();
    line.resize(n + pad, 0.0);
    line[..n].fill(1.0);
    yvv_line(line, c);
    out.clear();
    out.extend(line[..n].iter().map(|&v| 1.0 / v));
}

/// One step of the recursion on `lanes` independent lines side by side:
/// `w = B·v + b1·w1 + b2·w2 + b3·w3` per lane, the state shifted.
#[inline(always)]
fn yvv_step(
    v: &mut [f32],
    s1: &mut [f32],
    s2: &mut [f32],
    s3: &mut [f32],
    c: (f32, f32, f32, f32),
) {
    let (bb, b1, b2, b3) = c;
    for (((v, s1), s2), s3) in v.iter_mut().zip(s1).zip(s2).zip(s3) {
        let w = bb * *v + b1 * *s1 + b2 * *s2 + b3 * *s3;
        *s3 = *s2;
        *s2 = *s1;
        *s1 = w;
        *v = w;
    }
}

/// The recursive filter down every column of `src` (`width × height`),
/// normalised by `norm` per row, into the strip-major `out`: strips of
/// [`STRIP`] columns in parallel, each advancing row by row with the
/// columns as lanes (contiguous loads). Per strip `out` holds
/// `height + pad` rows of `STRIP` values (the trailing `pad` rows carry
/// the causal pass on into the zeros beyond the image; a leading pad would
/// stay exactly 0 and is skipped).
fn yvv_cols(
    src: &[f32],
    width: usize,
    height: usize,
    pad: usize,
    c: (f32, f32, f32, f32),
    norm: &[f32],
    out: &mut Vec<f32>,
) {
    let rows = height + pad;
    let strips = width.div_ceil(STRIP);
    // Every value a strip reads is written below first (lanes past the
    // image's last column are never read): no clearing needed.
    out.resize(strips * rows * STRIP, 0.0);
    out.par_chunks_mut(rows * STRIP)
        .enumerate()
        .for_each(|(si, buf)| {
            let x0 = si * STRIP;
            let sw = STRIP.min(width - x0);
            let (mut s1, mut s2, mut s3) = ([0.0f32; STRIP], [0.0f32; STRIP], [0.0f32; STRIP]);
            for (y, row) in buf.chunks_exact_mut(STRIP).enumerate() {
                let row = &mut row[..sw];
                if y < height {
                    row.copy_from_slice(&src[y * width + x0..y * width + x0 + sw]);
                } else {
                    row.fill(0.0);
                }
                yvv_step(row, &mut s1[..sw], &mut s2[..sw], &mut s3[..sw], c);
            }
            let (mut s1, mut s2, mut s3) = ([0.0f32; STRIP], [0.0f32; STRIP], [0.0f32; STRIP]);
            for (y, row) in buf.chunks_exact_mut(STRIP).enumerate().rev() {
                let row = &mut row[..sw];
                yvv_step(row, &mut s1[..sw], &mut s2[..sw], &mut s3[..sw], c);
                if y < height {
                    let n = norm[y];
                    for v in row.iter_mut() {
                        *v *= n;
                    }
                }
            }
        });
}

/// The recursive filter along every row of the strip-major `cols` (from
/// [`yvv_cols`]), normalised by `norm` per column, into `dst`: blocks of
/// [`LANES`] rows in parallel, each gathered into a line of interleaved
/// rows (`lanes`, `(width + pad) × LANES`) so the recursion runs on the
/// rows as lanes, then written back.
#[allow(clippy::too_many_arguments)]
fn yvv_rows(
    cols: &[f32],
    width: usize,
    height: usize,
    pad: usize,
    c: (f32, f32, f32, f32),
    norm: &[f32],
    lanes: &mut Vec<f32>,
    dst: &mut [f32],
) {
    let strip_len = (height + pad) * STRIP;
    let line = (width + pad) * LANES;
    lanes.resize(height.div_ceil(LANES) * line, 0.0);
    dst.par_chunks_mut(width * LANES)
        .zip(lanes.par_chunks_mut(line))
        .enumerate()
        .for_each(|(bi, (d, buf))| {
            let y0 = bi * LANES;
            let nr = d.len() / width;
            if nr < LANES {
                // Lanes past the image's last row: keep them at rest.
                buf.fill(0.0);
            } else {
                buf[width * LANES..].fill(0.0);
            }
            // Gather and scatter in tiles of TILE columns × the block's
            // rows, so both sides of each copy stay in L1.
            for (si, seg) in cols.chunks_exact(strip_len).enumerate() {
                let x0 = si * STRIP;
                let sw = STRIP.min(width - x0);
                for xb in (0..sw).step_by(TILE) {
                    let xe = (xb + TILE).min(sw);
                    for r in 0..nr {
                        let y = y0 + r;
                        let from = &seg[y * STRIP + xb..y * STRIP + xe];
                        for (i, &v) in from.iter().enumerate() {
                            buf[(x0 + xb + i) * LANES + r] = v;
                        }
                    }
                }
            }
            let mut st = [[0.0f32; LANES]; 3];
            for v in buf.chunks_exact_mut(LANES) {
                let [s1, s2, s3] = &mut st;
                yvv_step(v, s1, s2, s3, c);
            }
            let mut st = [[0.0f32; LANES]; 3];
            for v in buf.chunks_exact_mut(LANES).rev() {
                let [s1, s2, s3] = &mut st;
                yvv_step(v, s1, s2, s3, c);
            }
            for xb in (0..width).step_by(TILE) {
                let xe = (xb + TILE).min(width);
                for (r, out) in d.chunks_exact_mut(width).enumerate() {
                    for ((o, &n), v) in out[xb..xe]
                        .iter_mut()
                        .zip(&norm[xb..xe])
                        .zip(buf[xb * LANES..].chunks_exact(LANES))
                    {
                        *o = v[r] * n;
                    }
                }
            }
        });
}

impl GaussianBlur {
    pub fn new() -> Self {
        Self::default()
    }

    /// Blur `src` (`width × height`, row-major) by σ pixels into `dst`
    /// (module doc for method and border). σ not finite or ≤ 0, or below
    /// 0.1 (where the sampled kernel is a delta to f32 precision), copies.
    /// Non-finite input propagates: callers pass finite values.
    ///
    /// # Panics
    /// When `src` or `dst` is not `width·height` long.
    pub fn blur(&mut self, src: &[f32], width: usize, height: usize, sigma: f32, dst: &mut [f32]) {
        check(src, width, height, dst);
        if src.is_empty() {
            return;
        }
        if !(sigma.is_finite() && sigma >= 0.1) {
            dst.copy_from_slice(src);
            return;
        }
        if sigma < RECURSIVE_FROM_SIGMA {
            gaussian_kernel(sigma, &mut self.kernel);
            fir_norm(&self.kernel, width, &mut self.norm_x);
            fir_norm(&self.kernel, height, &mut self.norm_y);
            fir_2d(
                src,
                width,
                height,
                &self.kernel,
                &self.norm_x,
                &self.norm_y,
                dst,
            );
            return;
        }
        let c = yvv_coefficients(sigma as f64);
        let pad = (FIR_SIGMAS * sigma).ceil() as usize;
        yvv_norm(height, pad, c, &mut self.line, &mut self.norm_y);
        yvv_norm(width, pad, c, &mut self.line, &mut self.norm_x);
        yvv_cols(src, width, height, pad, c, &self.norm_y, &mut self.tmp);
        yvv_rows(
            &self.tmp,
            width,
            height,
            pad,
            c,
            &self.norm_x,
            &mut self.lanes,
            dst,
        );
    }
}

impl GaussianBlur {
    /// Blur an RGB image channel by channel with the FIR for every σ
    /// ([`blur_exact`]: finite support [`fir_radius`], the same border
    /// rule), reusing this blur's buffers. For callers that must know
    /// which pixels reach which (white balance dilates its exclusion mask
    /// by the radius).
    ///
    /// # Panics
    /// When `src` or `dst` is not `width·height` long.
    pub fn blur_rgb_fir(
        &mut self,
        src: &[[f32; 3]],
        width: usize,
        height: usize,
        sigma: f32,
        dst: &mut [[f32; 3]],
    ) {
        let n = src.len();
        assert!(
            width.checked_mul(height) == Some(n) && dst.len() == n,
            "image size"
        );
        if n == 0 {
            return;
        }
        if fir_radius(sigma) == 0 {
            dst.copy_from_slice(src);
            return;
        }
        gaussian_kernel(sigma, &mut self.kernel);
        fir_norm(&self.kernel, width, &mut self.norm_x);
        fir_norm(&self.kernel, height, &mut self.norm_y);
        self.plane_in.resize(n, 0.0);
        self.plane_out.resize(n, 0.0);
        for c in 0..3 {
            for (v, p) in self.plane_in.iter_mut().zip(src) {
                *v = p[c];
            }
            fir_2d(
                &self.plane_in,
                width,
                height,
                &self.kernel,
                &self.norm_x,
                &self.norm_y,
                &mut self.plane_out,
            );
            for (p, &v) in dst.iter_mut().zip(&self.plane_out) {
                p[c] = v;
            }
        }
    }
}

/// The reference blur: FIR with the sampled kernel truncated at `⌈4σ⌉`,
/// normalised, borders renormalised (module doc), for every σ ≥ 0.1.
///
/// # Panics
/// When `src` or `dst` is not `width·height` long.
pub fn blur_exact(src: &[f32], width: usize, height: usize, sigma: f32, dst: &mut [f32]) {
    check(src, width, height, dst);
    if src.is_empty() {
        return;
    }
    if !(sigma.is_finite() && sigma >= 0.1) {
        dst.copy_from_slice(src);
        return;
    }
    let mut k = Vec::new();
    gaussian_kernel(sigma, &mut k);
    let (mut nx, mut ny) = (Vec::new(), Vec::new());
    fir_norm(&k, width, &mut nx);
    fir_norm(&k, height, &mut ny);
    fir_2d(src, width, height, &k, &nx, &ny, dst);
}

#[cfg(test)]
mod tests {
    //! Contract: the RGB FIR is the scalar reference per channel, keeps a
    //! constant image constant at the border (renormalised weights), and
    //! reaches exactly `fir_radius` pixels.
    use super::*;

    #[test]
    fn rgb_fir_is_the_reference_per_channel_and_keeps_constants() {
        let (w, h) = (23usize, 17usize);
        let src: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let t = i as f32 * 0.37;
                [t.sin().abs(), (t * 0.3).cos().abs() * 5.0, (i % 7) as f32]
            })
            .collect();
        let mut g = GaussianBlur::new();
        let mut out = vec![[0.0; 3]; w * h];
        g.blur_rgb_fir(&src, w, h, 2.5, &mut out);
        for c in 0..3 {
            let plane: Vec<f32> = src.iter().map(|p| p[c]).collect();
            let mut want = vec![0.0; w * h];
            blur_exact(&plane, w, h, 2.5, &mut want);
            for (o, v) in out.iter().zip(&want) {
                assert_eq!(o[c].to_bits(), v.to_bits());
            }
        }
        let constant = vec![[0.25f32, 0.5, 1.0]; w * h];
        g.blur_rgb_fir(&constant, w, h, 6.0, &mut out);
        for p in &out {
            for c in 0..3 {
                assert!((p[c] - constant[0][c]).abs() < 1e-6, "{p:?}");
            }
        }
    }

    #[test]
    fn an_impulse_reaches_exactly_the_fir_radius() {
        let (w, h) = (41usize, 1usize);
        let mut src = vec![[0.0f32; 3]; w];
        src[20] = [1.0; 3];
        let sigma = 2.0;
        let r = fir_radius(sigma);
        assert_eq!(r, 8);
        let mut out = vec![[0.0; 3]; w];
        GaussianBlur::new().blur_rgb_fir(&src, w, h, sigma, &mut out);
        for (x, p) in out.iter().enumerate() {
            assert_eq!(p[0] > 0.0, x.abs_diff(20) <= r, "x = {x}: {p:?}");
        }
        assert_eq!(fir_radius(0.0), 0);
        assert_eq!(fir_radius(f32::NAN), 0);
    }
}
