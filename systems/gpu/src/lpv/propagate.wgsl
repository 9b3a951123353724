// One light-propagation step of one cascade, as a gather (Kaplanyan & Dachsbacher, "Cascaded
// Light Propagation Volumes for Real-Time Indirect Illumination", I3D 2010, §5.2-5.3): every
// invocation owns one destination cell, reads its six axial neighbours in the fixed order
// +x, −x, +y, −y, +z, −z, sends each neighbour's light through the destination's five faces
// (front and four sides, exact solid angles) and writes the cell's 12 coefficients to `dst`
// and adds them to `acc`. No atomics, no shared memory: the same bits on every rerun.
//
// The 30 face transmittances per cell depend only on the geometry volume, so they are computed
// once per propagation (`transmittances`, into `trans`) and each occluded step reads 5 per
// neighbour instead of interpolating 16 geometry-volume values. The step keeps its 12 sums in
// three vec4 registers (one per colour) with a fixed coefficient permutation per axis, so no
// local array is indexed at run time (on lavapipe such an array lives in memory).
//
// Buffers (flat f32, x fastest, the layout of eyelight-lpv's `ShVolume` / `GeometryVolume`):
// light volume index (4·colour + coefficient)·N³ + (z·N + y)·N + x; geometry volume
// coefficient·M³ + (z·M + y)·M + x with M = N + 1, cell (x, y, z) centred on light-cell corner
// (x, y, z). SH order (c₀, −c₁y, c₁z, −c₁x).
//
// The per-neighbour constants (`transfers`) come from the Rust side, computed with the same
// f32 expressions as the CPU specification, so only the order of evaluation on the device (and
// any fused multiply-add it forms) can differ from it.

struct Params {
    // Cells per axis, N.
    n: u32,
    // 1: clamp each face's source intensity at 0 (the paper's max(0, ·)).
    clamp: u32,
    // 1: attenuate by the geometry volume's face transmittance (every step, the first included).
    occlusion: u32,
    _pad: u32,
}

// Per neighbour: `idx` = stored coefficient indices (A, B, C) holding the gradient along the
// neighbour's axis a and the axes (a+1) mod 3, (a+2) mod 3; k0 = (front_a, side_a, side_b,
// side_c) source evaluation factors; k1 = (out0_f, out0_s, out_a, out_b), k2.x = out_c the
// re-emission factors (Δω/π times the clamped-cosine lobe coefficients).
struct Transfer {
    idx: vec4<u32>,
    k0: vec4<f32>,
    k1: vec4<f32>,
    k2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> transfers: array<Transfer, 6>;
@group(0) @binding(2) var<storage, read> src: array<f32>;
@group(0) @binding(3) var<storage, read_write> dst: array<f32>;
@group(0) @binding(4) var<storage, read_write> acc: array<f32>;
@group(0) @binding(5) var<storage, read> gv: array<f32>;
// Face transmittances: neighbour nb, face f of cell c at (5·nb + f)·N³ + c (1 where the
// source lies outside the grid; never read there).
@group(0) @binding(6) var<storage, read_write> trans: array<f32>;

// c₀ = 1/(2√π), rounded once to f32 (eyelight-lpv's SH_C0).
const SH_C0: f32 = 0.2820948;

// Light travels from source x − d to destination x, in this order.
const NEIGHBOURS = array<vec3<i32>, 6>(
    vec3<i32>(1, 0, 0),
    vec3<i32>(-1, 0, 0),
    vec3<i32>(0, 1, 0),
    vec3<i32>(0, -1, 0),
    vec3<i32>(0, 0, 1),
    vec3<i32>(0, 0, -1),
);
const AXES = array<u32, 6>(0u, 0u, 1u, 1u, 2u, 2u);

// The blocking SH coefficient `coeff` interpolated at the centre of the lower face along
// `axis` of light cell `cell`: the mean of the four GV cells at the face's corners, summed
// in the order (0,0), (1,0), (0,1), (1,1) over the axes (axis+1, axis+2) mod 3.
fn face_blocking(axis: u32, cell: vec3<u32>, coeff: u32) -> f32 {
    let m = params.n + 1u;
    let strides = vec3<u32>(1u, m, m * m);
    let ob = strides[(axis + 1u) % 3u];
    let oc = strides[(axis + 2u) % 3u];
    let c = coeff * m * m * m + (cell.z * m + cell.y) * m + cell.x;
    return 0.25 * (((gv[c] + gv[c + ob]) + gv[c + oc]) + gv[c + ob + oc]);
}

// Face transmittance 1 − clamp(c₀·b₀ + |c₁·g·ω_f|, 0, 1): the two-sided blocking potential.
fn transmit(c: f32, v: f32) -> f32 {
    return 1.0 - min(max(c + abs(v), 0.0), 1.0);
}

// The source of destination `gid` along neighbour `nb`, or -1 outside the grid (the CPU's
// zero padding).
fn source(nb: u32, gid: vec3<u32>) -> vec3<i32> {
    let n = i32(params.n);
    let s = vec3<i32>(gid) - NEIGHBOURS[nb];
    if any(s < vec3<i32>(0)) || any(s >= vec3<i32>(n)) {
        return vec3<i32>(-1);
    }
    return s;
}

// Once per propagation: the five face transmittances of every (cell, neighbour).
@compute @workgroup_size(8, 8, 1)
fn transmittances(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let n3 = n * n * n;
    let cell = (gid.z * n + gid.y) * n + gid.x;
    for (var nb = 0u; nb < 6u; nb++) {
        let s = source(nb, gid);
        var t = array<f32, 5>(1.0, 1.0, 1.0, 1.0, 1.0);
        if s.x >= 0 {
            let su = vec3<u32>(s);
            let k = transfers[nb];
            let idx = k.idx;
            let a = AXES[nb];
            // The shared face: the destination's lower face for +a, the source's for −a.
            var fc = gid;
            if NEIGHBOURS[nb][a] < 0 {
                fc = su;
            }
            let c = SH_C0 * face_blocking(a, fc, 0u);
            let ba = face_blocking(a, fc, idx.x);
            let vf = k.k0.x * ba;
            let vs = k.k0.y * ba;
            let tb = k.k0.z * face_blocking(a, fc, idx.y);
            let tc = k.k0.w * face_blocking(a, fc, idx.z);
            t[0] = transmit(c, vf);
            t[1] = transmit(c, vs + tb);
            t[2] = transmit(c, vs - tb);
            t[3] = transmit(c, vs + tc);
            t[4] = transmit(c, vs - tc);
        }
        for (var f = 0u; f < 5u; f++) {
            trans[(5u * nb + f) * n3 + cell] = t[f];
        }
    }
}

// What neighbour `nb` sends into the destination, per colour in the order (a₀, A, B, C)
// (A, B, C: the stored coefficients of the gradient along the neighbour's axis a and the
// axes (a+1) mod 3, (a+2) mod 3).
struct Gather {
    r: vec4<f32>,
    g: vec4<f32>,
    b: vec4<f32>,
}

// The source's four coefficients of colour `colour` at cell `si`, permuted to (a₀, A, B, C).
fn load(colour: u32, si: u32, n3: u32, axis: u32) -> vec4<f32> {
    let p = 4u * colour * n3 + si;
    let s = vec4<f32>(src[p], src[p + n3], src[p + 2u * n3], src[p + 3u * n3]);
    // SH order (c₀, −c₁y, c₁z, −c₁x): the gradient along x is stored coefficient 3, y 1, z 2.
    switch axis {
        case 0u: { return s.xwyz; }
        case 1u: { return s; }
        default: { return s.xzwy; }
    }
}

// The inverse permutation of `load`: (a₀, A, B, C) back to the stored order.
fn store_order(v: vec4<f32>, axis: u32) -> vec4<f32> {
    switch axis {
        case 0u: { return v.xzwy; }
        case 1u: { return v; }
        default: { return v.xwyz; }
    }
}

// The five faces of one colour: source coefficients `s` (a₀, A, B, C), transmittances `t`,
// re-emitted as (a₀, A, B, C) increments.
fn faces(k: Transfer, s: vec4<f32>, t0: f32, t1: f32, t2: f32, t3: f32, t4: f32) -> vec4<f32> {
    let a0 = SH_C0 * s.x;
    let ga = s.y;
    let tb = k.k0.z * s.z;
    let tc = k.k0.w * s.w;
    let base = a0 + k.k0.y * ga;
    var pf = a0 + k.k0.x * ga;
    var ppb = base + tb;
    var pmb = base - tb;
    var ppc = base + tc;
    var pmc = base - tc;
    if params.clamp != 0u {
        pf = max(pf, 0.0);
        ppb = max(ppb, 0.0);
        pmb = max(pmb, 0.0);
        ppc = max(ppc, 0.0);
        pmc = max(pmc, 0.0);
    }
    pf *= t0;
    ppb *= t1;
    pmb *= t2;
    ppc *= t3;
    pmc *= t4;
    return vec4<f32>(
        k.k1.x * pf + k.k1.y * ((ppb + pmb) + (ppc + pmc)),
        k.k1.z * pf,
        k.k1.w * (ppb - pmb),
        k.k2.x * (ppc - pmc),
    );
}

// Neighbour `nb`'s contribution to destination `gid` (cell index `cell`), in the stored
// coefficient order; zero when its source lies outside the grid.
fn gather(nb: u32, gid: vec3<u32>, cell: u32, n3: u32) -> Gather {
    var o = Gather(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let s = source(nb, gid);
    if s.x < 0 {
        return o;
    }
    let n = params.n;
    let su = vec3<u32>(s);
    let si = (su.z * n + su.y) * n + su.x;
    let k = transfers[nb];
    let axis = AXES[nb];
    var t = array<f32, 5>(1.0, 1.0, 1.0, 1.0, 1.0);
    if params.occlusion != 0u {
        let tb = 5u * nb * n3 + cell;
        t[0] = trans[tb];
        t[1] = trans[tb + n3];
        t[2] = trans[tb + 2u * n3];
        t[3] = trans[tb + 3u * n3];
        t[4] = trans[tb + 4u * n3];
    }
    o.r = store_order(faces(k, load(0u, si, n3, axis), t[0], t[1], t[2], t[3], t[4]), axis);
    o.g = store_order(faces(k, load(1u, si, n3, axis), t[0], t[1], t[2], t[3], t[4]), axis);
    o.b = store_order(faces(k, load(2u, si, n3, axis), t[0], t[1], t[2], t[3], t[4]), axis);
    return o;
}

// One colour's four coefficients (stored order) into `dst` and added to `acc`, from plane
// index `j` on.
fn write(j: u32, n3: u32, v: vec4<f32>) {
    dst[j] = v.x;
    dst[j + n3] = v.y;
    dst[j + 2u * n3] = v.z;
    dst[j + 3u * n3] = v.w;
    acc[j] = acc[j] + v.x;
    acc[j + n3] = acc[j + n3] + v.y;
    acc[j + 2u * n3] = acc[j + 2u * n3] + v.z;
    acc[j + 3u * n3] = acc[j + 3u * n3] + v.w;
}

@compute @workgroup_size(8, 8, 1)
fn propagate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let n3 = n * n * n;
    let cell = (gid.z * n + gid.y) * n + gid.x;
    var r = vec4<f32>(0.0);
    var g = vec4<f32>(0.0);
    var b = vec4<f32>(0.0);
    // The fixed neighbour order of the specification, written out so that each neighbour's
    // constants fold; each coefficient gets one add per neighbour.
    let o0 = gather(0u, gid, cell, n3);
    r += o0.r;
    g += o0.g;
    b += o0.b;
    let o1 = gather(1u, gid, cell, n3);
    r += o1.r;
    g += o1.g;
    b += o1.b;
    let o2 = gather(2u, gid, cell, n3);
    r += o2.r;
    g += o2.g;
    b += o2.b;
    let o3 = gather(3u, gid, cell, n3);
    r += o3.r;
    g += o3.g;
    b += o3.b;
    let o4 = gather(4u, gid, cell, n3);
    r += o4.r;
    g += o4.g;
    b += o4.b;
    let o5 = gather(5u, gid, cell, n3);
    r += o5.r;
    g += o5.g;
    b += o5.b;
    write(4u * 0u * n3 + cell, n3, r);
    write(4u * 1u * n3 + cell, n3, g);
    write(4u * 2u * n3 + cell, n3, b);
}
