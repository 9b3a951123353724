// Gaussian blur of a scalar image, mirroring eyelight_image::filter::gaussian
// (the CPU specification): zero extension renormalised per position
// ("normalised convolution"); below sigma = 4 px the sampled FIR (taps
// 4 sigma), from 4 px the Young & van Vliet 1995 recursive filter, columns
// first then rows, each line padded by ceil(4 sigma) zeros at its end. Every
// output is the CPU's ordered sum; no atomics.
//
// coef: FIR: the kernel (2r + 1 taps), then nx (w), then ny (h);
//       recursive: nx (w), then ny (h).

struct Blur {
    w: u32,
    h: u32,
    // FIR radius r; recursive: the padding.
    r: u32,
    pad: u32,
    // B, b1/b0, b2/b0, b3/b0 of the recursive filter.
    c: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> src: array<f32>;
@group(0) @binding(1) var<storage, read_write> dst: array<f32>;
@group(0) @binding(2) var<storage, read_write> tmp: array<f32>;
@group(0) @binding(3) var<storage, read_write> scratch: array<f32>;
@group(0) @binding(4) var<storage, read> coef: array<f32>;
@group(0) @binding(5) var<uniform> bp: Blur;

@compute @workgroup_size(16, 16)
fn copy(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= bp.w || g.y >= bp.h) {
        return;
    }
    let i = g.y * bp.w + g.x;
    dst[i] = src[i];
}

// Horizontal FIR: tmp = nx[x] * sum_t k[t] src[x + t - r] over the taps
// inside the row, t ascending.
@compute @workgroup_size(16, 16)
fn fir_x(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= bp.w || g.y >= bp.h) {
        return;
    }
    let r = bp.r;
    let x = g.x;
    let row = g.y * bp.w;
    var a = 0.0;
    for (var t = 0u; t <= 2u * r; t++) {
        let q = x + t;
        if (q >= r && q - r < bp.w) {
            a += coef[t] * src[row + q - r];
        }
    }
    tmp[row + x] = a * coef[2u * r + 1u + x];
}

// Vertical FIR of tmp: dst = ny[y] * sum_t k[t] tmp[y + t - r].
@compute @workgroup_size(16, 16)
fn fir_y(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= bp.w || g.y >= bp.h) {
        return;
    }
    let r = bp.r;
    let y = g.y;
    var a = 0.0;
    for (var t = 0u; t <= 2u * r; t++) {
        let q = y + t;
        if (q >= r && q - r < bp.h) {
            a += coef[t] * tmp[(q - r) * bp.w + g.x];
        }
    }
    dst[y * bp.w + g.x] = a * coef[2u * r + 1u + bp.w + y];
}

// Recursive filter down one column x: causal over h + pad rows (zeros past
// the image) into scratch, anti-causal back up, times ny[y], into tmp.
@compute @workgroup_size(64)
fn yvv_cols(@builtin(global_invocation_id) g: vec3<u32>) {
    let x = g.x;
    if (x >= bp.w) {
        return;
    }
    let w = bp.w;
    let n = bp.h + bp.pad;
    var s1 = 0.0;
    var s2 = 0.0;
    var s3 = 0.0;
    for (var y = 0u; y < n; y++) {
        var v = 0.0;
        if (y < bp.h) {
            v = src[y * w + x];
        }
        let o = bp.c.x * v + bp.c.y * s1 + bp.c.z * s2 + bp.c.w * s3;
        s3 = s2;
        s2 = s1;
        s1 = o;
        scratch[y * w + x] = o;
    }
    s1 = 0.0;
    s2 = 0.0;
    s3 = 0.0;
    for (var k = 0u; k < n; k++) {
        let y = n - 1u - k;
        let v = scratch[y * w + x];
        let o = bp.c.x * v + bp.c.y * s1 + bp.c.z * s2 + bp.c.w * s3;
        s3 = s2;
        s2 = s1;
        s1 = o;
        if (y < bp.h) {
            tmp[y * w + x] = o * coef[w + y];
        }
    }
}

// Recursive filter along one row y of tmp (w + pad, zeros past the image),
// times nx[x], into dst.
@compute @workgroup_size(64)
fn yvv_rows(@builtin(global_invocation_id) g: vec3<u32>) {
    let y = g.x;
    if (y >= bp.h) {
        return;
    }
    let w = bp.w;
    let n = w + bp.pad;
    let base = y * n;
    var s1 = 0.0;
    var s2 = 0.0;
    var s3 = 0.0;
    for (var x = 0u; x < n; x++) {
        var v = 0.0;
        if (x < w) {
            v = tmp[y * w + x];
        }
        let o = bp.c.x * v + bp.c.y * s1 + bp.c.z * s2 + bp.c.w * s3;
        s3 = s2;
        s2 = s1;
        s1 = o;
        scratch[base + x] = o;
    }
    s1 = 0.0;
    s2 = 0.0;
    s3 = 0.0;
    for (var k = 0u; k < n; k++) {
        let x = n - 1u - k;
        let v = scratch[base + x];
        let o = bp.c.x * v + bp.c.y * s1 + bp.c.z * s2 + bp.c.w * s3;
        s3 = s2;
        s2 = s1;
        s1 = o;
        if (x < w) {
            dst[y * w + x] = o * coef[x];
        }
    }
}
