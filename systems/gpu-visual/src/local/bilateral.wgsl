// Bilateral filter of a scalar image with holes (non-finite samples),
// mirroring eyelight_image::filter::bilateral (the CPU specification):
// below sigma_s = 2 px the exact filter windowed at 3 sigma_s, above it the
// bilateral grid (Chen, Paris & Durand 2007) with cells of sigma/2.
//
// Grid passes, one dispatch each, every value a fixed-order sum (no
// atomics on floats):
//   range    finite min/max of the image: a workgroup tree, then one
//            integer atomicMax per workgroup on order-preserving keys of the
//            f32 values (exact and order-independent);
//   geometry one thread: the range cells (cell_r, depth gd, widened as the
//            CPU widens them), the range kernel, the indirect dispatch size;
//   splat    one thread per grid column (x, y cell) adds, rows then columns
//            ascending (the CPU's order), the trilinear weights of the
//            pixels that reach it into the column's range cells: no cell
//            is written by two threads;
//   blur_x, blur_y, blur_z  separable Gaussian of the grid;
//   slice    trilinear num/den per pixel, back in image units.

const INF_BITS: u32 = 0x7f800000u;
// Range kernel taps at most (radius <= 7).
const KR_MAX: u32 = 15u;
const MAX_RANGE_CELLS: u32 = 1024u;

struct Fixed {
    w: u32,
    h: u32,
    gw: u32,
    gh: u32,
    max_depth: u32,
    // Spatial grid kernel radius (its taps are coef[0..2ks]); exact path: the
    // window radius (its weights are coef[0..=r]).
    ks: u32,
    // 0 grid, 1 exact, 2 identity.
    mode: u32,
    // Which min/max slot pair of `mm` this filter uses.
    slot: u32,
    cell_s: f32,
    sigma_r: f32,
    // Samples per sigma (2).
    k: f32,
    // 1 / (2 sigma_r^2) of the exact filter.
    inv_r: f32,
}

struct Geo {
    gd: u32,
    // 1: no finite sample.
    empty: u32,
    kr: u32,
    _pad: u32,
    cell_r: f32,
    r0: f32,
    r1: f32,
    _pad1: f32,
    kernel_r: array<f32, 16>,
}

@group(0) @binding(0) var<storage, read_write> src: array<f32>;
@group(0) @binding(1) var<storage, read_write> dst: array<f32>;
@group(0) @binding(2) var<storage, read_write> grid_a: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read_write> grid_b: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> geo: Geo;
@group(0) @binding(5) var<storage, read_write> mm: array<atomic<u32>, 8>;
@group(0) @binding(6) var<storage, read> coef: array<f32>;
@group(0) @binding(7) var<uniform> fx: Fixed;
// The indirect dispatch of the grid passes: its own group, bound only to
// the geometry pass (a buffer cannot be storage and indirect in one pass).
@group(1) @binding(0) var<storage, read_write> args: array<u32, 3>;

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < INF_BITS;
}

// Order-preserving key of a finite f32 (larger value, larger key; > 0).
fn key(v: f32) -> u32 {
    let b = bitcast<u32>(v);
    if ((b & 0x80000000u) != 0u) {
        return ~b;
    }
    return b | 0x80000000u;
}

fn unkey(k: u32) -> f32 {
    if ((k & 0x80000000u) != 0u) {
        return bitcast<f32>(k & 0x7fffffffu);
    }
    return bitcast<f32>(~k);
}

var<workgroup> lo_keys: array<u32, 256>;
var<workgroup> hi_keys: array<u32, 256>;

// Finite min/max of src: slot 2s holds max(~key) (the minimum), slot
// 2s + 1 max(key); both 0 when nothing is finite.
@compute @workgroup_size(256)
fn range(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    var lo = 0u;
    var hi = 0u;
    if (i < fx.w * fx.h) {
        let v = src[i];
        if (finite(v)) {
            lo = ~key(v);
            hi = key(v);
        }
    }
    lo_keys[li] = lo;
    hi_keys[li] = hi;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s >>= 1u) {
        if (li < s) {
            lo_keys[li] = max(lo_keys[li], lo_keys[li + s]);
            hi_keys[li] = max(hi_keys[li], hi_keys[li + s]);
        }
        workgroupBarrier();
    }
    if (li == 0u && hi_keys[0] != 0u) {
        atomicMax(&mm[2u * fx.slot], lo_keys[0]);
        atomicMax(&mm[2u * fx.slot + 1u], hi_keys[0]);
    }
}

// The frame's range geometry (BilateralGrid::filter), the range kernel
// (grid sigma sqrt(k^2 - 1/3) cells, window 3 sigma) and the indirect
// dispatch of the grid passes.
@compute @workgroup_size(1)
fn geometry() {
    let lo_k = atomicLoad(&mm[2u * fx.slot]);
    let hi_k = atomicLoad(&mm[2u * fx.slot + 1u]);
    args[1] = 1u;
    args[2] = 1u;
    if (hi_k == 0u) {
        geo.empty = 1u;
        geo.gd = 0u;
        args[0] = 0u;
        return;
    }
    geo.empty = 0u;
    let lo = unkey(~lo_k);
    let hi = unkey(hi_k);
    let span = hi - lo;
    var cell_r = fx.sigma_r / fx.k;
    let md = fx.max_depth;
    if (span / cell_r + 2.0 > f32(md)) {
        cell_r = span / f32(md - 2u) * (1.0 + 1e-6);
        if (!(finite(cell_r) && cell_r > 0.0)) {
            cell_r = 3.4028235e38;
        }
    }
    let gd = min(u32(span / cell_r) + 2u, md);
    geo.gd = gd;
    geo.cell_r = cell_r;
    geo.r0 = lo;
    geo.r1 = hi;
    let kk = fx.sigma_r / cell_r;
    let sigma = sqrt(max(kk * kk - 1.0 / 3.0, 0.25));
    let r = min(u32(max(ceil(3.0 * sigma), 1.0)), 7u);
    geo.kr = r;
    let inv = 1.0 / (2.0 * sigma * sigma);
    var sum = 0.0;
    for (var t = 0u; t <= 2u * r; t++) {
        let d = f32(t) - f32(r);
        let wt = exp(-d * d * inv);
        geo.kernel_r[t] = wt;
        sum += wt;
    }
    for (var t = 0u; t <= 2u * r; t++) {
        geo.kernel_r[t] = geo.kernel_r[t] / sum;
    }
    let cells = fx.gw * fx.gh * gd;
    let groups = (cells + 255u) / 256u;
    let x = min(groups, 65535u);
    args[0] = x;
    args[1] = (groups + x - 1u) / x;
}

fn cell_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * 256u;
}

// (zi, fz, z) of a finite sample: range_coord of the CPU.
struct Range {
    zi: u32,
    fz: f32,
    z: f32,
}

fn range_coord(v: f32) -> Range {
    let z = max((v - geo.r0) / geo.cell_r, 0.0);
    let zi = min(u32(z), geo.gd - 2u);
    return Range(zi, clamp(z - f32(zi), 0.0, 1.0), z);
}

fn range_value(z: f32) -> f32 {
    return clamp(geo.r0 + max(z, 0.0) * geo.cell_r, geo.r0, geo.r1);
}

// One thread per grid column (i, j): it owns the column's gd cells, zeroes
// them and adds the trilinear weights of every pixel that reaches the
// column, rows then columns ascending: each cell receives the CPU's
// contributions in the CPU's order, and no two threads write one cell.
@compute @workgroup_size(64)
fn splat(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let ij = gid.x + gid.y * nwg.x * 64u;
    if (ij >= fx.gw * fx.gh || geo.empty != 0u) {
        return;
    }
    let gd = geo.gd;
    let i = ij % fx.gw;
    let j = ij / fx.gw;
    let col = ij * gd;
    for (var z = 0u; z < gd; z++) {
        grid_a[col + z] = vec2<f32>(0.0);
    }
    let cs = fx.cell_s;
    let y_lo = u32(max(floor((f32(j) - 1.0) * cs), 0.0));
    let y_hi = min(u32(ceil((f32(j) + 1.0) * cs)), fx.h - 1u);
    let x_lo = u32(max(floor((f32(i) - 1.0) * cs) - 1.0, 0.0));
    let x_hi = min(u32(ceil((f32(i) + 1.0) * cs)) + 1u, fx.w - 1u);
    for (var y = y_lo; y <= y_hi; y++) {
        let gy = f32(y) / cs;
        let wy = 1.0 - abs(gy - f32(j));
        if (wy <= 0.0) {
            continue;
        }
        for (var x = x_lo; x <= x_hi; x++) {
            let v = src[y * fx.w + x];
            if (!finite(v)) {
                continue;
            }
            let gx = f32(x) / cs;
            let ii = u32(gx);
            let fxx = gx - f32(ii);
            var wx: f32;
            if (ii == i) {
                wx = 1.0 - fxx;
            } else if (ii + 1u == i) {
                wx = fxx;
            } else {
                continue;
            }
            let rc = range_coord(v);
            let w0 = wy * wx * (1.0 - rc.fz);
            let w1 = wy * wx * rc.fz;
            grid_a[col + rc.zi] += vec2<f32>(w0 * rc.z, w0);
            grid_a[col + rc.zi + 1u] += vec2<f32>(w1 * rc.z, w1);
        }
    }
}

// grid_a -> grid_b along x.
@compute @workgroup_size(256)
fn blur_x(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = cell_index(gid, nwg);
    let gd = geo.gd;
    if (c >= fx.gw * fx.gh * gd) {
        return;
    }
    let z = c % gd;
    let ij = c / gd;
    let i = ij % fx.gw;
    let j = ij / fx.gw;
    let r = fx.ks;
    let t0 = select(0u, i - r, i >= r);
    let t1 = min(i + r, fx.gw - 1u);
    var acc = vec2<f32>(0.0);
    for (var t = t0; t <= t1; t++) {
        acc += coef[t + r - i] * grid_a[(j * fx.gw + t) * gd + z];
    }
    grid_b[c] = acc;
}

// grid_b -> grid_a along y.
@compute @workgroup_size(256)
fn blur_y(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = cell_index(gid, nwg);
    let gd = geo.gd;
    if (c >= fx.gw * fx.gh * gd) {
        return;
    }
    let z = c % gd;
    let ij = c / gd;
    let i = ij % fx.gw;
    let j = ij / fx.gw;
    let r = fx.ks;
    let t0 = select(0u, j - r, j >= r);
    let t1 = min(j + r, fx.gh - 1u);
    var acc = vec2<f32>(0.0);
    for (var t = t0; t <= t1; t++) {
        acc += coef[t + r - j] * grid_b[(t * fx.gw + i) * gd + z];
    }
    grid_a[c] = acc;
}

// grid_a -> grid_b along the range axis.
@compute @workgroup_size(256)
fn blur_z(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = cell_index(gid, nwg);
    let gd = geo.gd;
    if (c >= fx.gw * fx.gh * gd) {
        return;
    }
    let z = c % gd;
    let base = c - z;
    let r = geo.kr;
    let t0 = select(0u, z - r, z >= r);
    let t1 = min(z + r, gd - 1u);
    var acc = vec2<f32>(0.0);
    for (var t = t0; t <= t1; t++) {
        acc += geo.kernel_r[t + r - z] * grid_a[base + t];
    }
    grid_b[c] = acc;
}

fn gidx(i: u32, j: u32, z: u32) -> u32 {
    return (j * fx.gw + i) * geo.gd + z;
}

// Trilinear slice of grid_b at every pixel (16 x 16 workgroups).
@compute @workgroup_size(16, 16)
fn slice(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= fx.w || g.y >= fx.h) {
        return;
    }
    let p = g.y * fx.w + g.x;
    if (geo.empty != 0u) {
        dst[p] = 0.0;
        return;
    }
    let v = src[p];
    let gy = f32(g.y) / fx.cell_s;
    let j = u32(gy);
    let fy = gy - f32(j);
    let gx = f32(g.x) / fx.cell_s;
    let i = u32(gx);
    let fxx = gx - f32(i);
    let ci = array<u32, 4>(i, i + 1u, i, i + 1u);
    let cj = array<u32, 4>(j, j, j + 1u, j + 1u);
    let cw = array<f32, 4>((1.0 - fxx) * (1.0 - fy), fxx * (1.0 - fy), (1.0 - fxx) * fy, fxx * fy);
    var num = 0.0;
    var den = 0.0;
    if (finite(v)) {
        let rc = range_coord(v);
        for (var k = 0u; k < 4u; k++) {
            let b = gidx(ci[k], cj[k], rc.zi);
            let a = grid_b[b];
            let c = grid_b[b + 1u];
            num += cw[k] * ((1.0 - rc.fz) * a.x + rc.fz * c.x);
            den += cw[k] * ((1.0 - rc.fz) * a.y + rc.fz * c.y);
        }
        if (den > 1e-30) {
            dst[p] = range_value(num / den);
        } else {
            dst[p] = v;
        }
    } else {
        for (var k = 0u; k < 4u; k++) {
            let b = gidx(ci[k], cj[k], 0u);
            for (var z = 0u; z < geo.gd; z++) {
                let c = grid_b[b + z];
                num += cw[k] * c.x;
                den += cw[k] * c.y;
            }
        }
        if (den > 1e-30) {
            dst[p] = range_value(num / den);
        } else {
            dst[p] = 0.0;
        }
    }
}

// The exact filter (bilateral_exact) windowed at r = ceil(3 sigma_s):
// spatial weights coef[0..=r], range weight exp(-(dv)^2 inv_r); f32 sums
// in the CPU's order (rows, then columns, ascending).
@compute @workgroup_size(16, 16)
fn exact(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= fx.w || g.y >= fx.h) {
        return;
    }
    let r = fx.ks;
    let x = g.x;
    let y = g.y;
    let y0 = select(0u, y - r, y >= r);
    let y1 = min(y + r, fx.h - 1u);
    let x0 = select(0u, x - r, x >= r);
    let x1 = min(x + r, fx.w - 1u);
    let c = src[y * fx.w + x];
    let fin = finite(c);
    var num = 0.0;
    var den = 0.0;
    for (var qy = y0; qy <= y1; qy++) {
        let wy = coef[max(qy, y) - min(qy, y)];
        for (var qx = x0; qx <= x1; qx++) {
            let v = src[qy * fx.w + qx];
            if (!finite(v)) {
                continue;
            }
            var wt = wy * coef[max(qx, x) - min(qx, x)];
            if (fin) {
                let dv = v - c;
                wt *= exp(-dv * dv * fx.inv_r);
            }
            num += wt * v;
            den += wt;
        }
    }
    var o = 0.0;
    if (den > 0.0) {
        o = num / den;
    } else if (fin) {
        o = c;
    }
    dst[y * fx.w + x] = o;
}

// sigma_s or sigma_r not finite and > 0: the identity, holes 0.
@compute @workgroup_size(16, 16)
fn identity(@builtin(global_invocation_id) g: vec3<u32>) {
    if (g.x >= fx.w || g.y >= fx.h) {
        return;
    }
    let p = g.y * fx.w + g.x;
    let v = src[p];
    dst[p] = select(0.0, v, finite(v));
}
