// One light-propagation step of one cascade, as a gather (Kaplanyan & Dachsbacher, "Cascaded
// Light Propagation Volumes for Real-Time Indirect Illumination", I3D 2010, §5.2-5.3): every
// invocation owns one destination cell, reads its six axial neighbours in the fixed order
// +x, −x, +y, −y, +z, −z, sends each neighbour's light through the destination's five faces
// (front and four sides, exact solid angles), writes the cell's 12 coefficients to `dst` and
// the accumulated sum `acc_in + step` to `acc_out` (the last step: to the packed accumulator
// buffer `acc`). No atomics, no shared memory: the same bits on every rerun.
//
// Layout for lavapipe (the crate documentation of `lpv` gives the measurements): the light
// volumes are 3D `rgba32float` textures, one texel per (cell, colour) holding the colour's four
// SH coefficients (c₀, −c₁y, c₁z, −c₁x), colour c in z-slab c. A texel fetch is one gathered
// 16-byte load per lane, where a storage-buffer load is a per-lane loop with a bounds branch.
// `src` and `dst` are padded by one zero cell on every side ((N+2)³ per slab), so the six
// sources need no bounds test: outside the grid a source is 0 and sends exactly +0 (the CPU's
// zero padding). The 30 face transmittances per cell come from `prepare.wgsl` (computed once
// per propagation) as 8 texels: texel nb (0..5) holds neighbour nb's four side faces, texels
// 6 and 7 the six front faces.
//
// The per-neighbour constants (`transfers`) come from the Rust side, computed with the same
// f32 expressions as the CPU specification, so only the order of evaluation on the device (and
// any fused multiply-add it forms) can differ from it.

struct Params {
    // Cells per axis, N.
    n: u32,
    // 1: clamp each face's source intensity at 0 (the paper's max(0, ·)).
    clamp: u32,
    // 1: attenuate by the face transmittances (never on the first step).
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
// The previous step's light, padded: cell (x, y, z) of colour c at (x+1, y+1, c·(N+2) + z+1).
@group(0) @binding(2) var src: texture_3d<f32>;
// The sum so far: cell (x, y, z) of colour c at (x, y, c·N + z).
@group(0) @binding(3) var acc_in: texture_3d<f32>;
// Face transmittances of cell (x, y, z): texel j at (x, y, j·N + z).
@group(0) @binding(4) var trans: texture_3d<f32>;
@group(0) @binding(5) var dst: texture_storage_3d<rgba32float, write>;
@group(0) @binding(6) var acc_out: texture_storage_3d<rgba32float, write>;
// The last step's sum, packed: colour c of cell index (z·N + y)·N + x at 3·cell + c.
@group(0) @binding(7) var<storage, read_write> acc: array<vec4<f32>>;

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

// What neighbour `nb` sends into the destination, per colour in the stored order.
struct Gather {
    r: vec4<f32>,
    g: vec4<f32>,
    b: vec4<f32>,
}

// The five transmittances of one neighbour: front, then the sides +b, −b, +c, −c.
struct Faces {
    front: f32,
    sides: vec4<f32>,
}

// Stored order (c₀, −c₁y, c₁z, −c₁x) to (a₀, A, B, C) for the neighbour's axis: the gradient
// along x is stored coefficient 3, y 1, z 2.
fn permute(s: vec4<f32>, axis: u32) -> vec4<f32> {
    switch axis {
        case 0u: { return s.xwyz; }
        case 1u: { return s; }
        default: { return s.xzwy; }
    }
}

// The inverse permutation of `permute`: (a₀, A, B, C) back to the stored order.
fn store_order(v: vec4<f32>, axis: u32) -> vec4<f32> {
    switch axis {
        case 0u: { return v.xzwy; }
        case 1u: { return v; }
        default: { return v.xwyz; }
    }
}

// The five faces of one colour: source coefficients `s` (a₀, A, B, C), transmittances `t`,
// re-emitted as (a₀, A, B, C) increments.
fn faces(k: Transfer, s: vec4<f32>, t: Faces) -> vec4<f32> {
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
    pf *= t.front;
    ppb *= t.sides.x;
    pmb *= t.sides.y;
    ppc *= t.sides.z;
    pmc *= t.sides.w;
    return vec4<f32>(
        k.k1.x * pf + k.k1.y * ((ppb + pmb) + (ppc + pmc)),
        k.k1.z * pf,
        k.k1.w * (ppb - pmb),
        k.k2.x * (ppc - pmc),
    );
}

// Neighbour `nb`'s contribution to destination `p` (padded coordinates of the cell), in the
// stored coefficient order.
fn gather(nb: u32, p: vec3<i32>, t: Faces) -> Gather {
    let s = p - NEIGHBOURS[nb];
    let slab = i32(params.n) + 2;
    let k = transfers[nb];
    let axis = AXES[nb];
    let r = textureLoad(src, s, 0);
    let g = textureLoad(src, s + vec3<i32>(0, 0, slab), 0);
    let b = textureLoad(src, s + vec3<i32>(0, 0, 2 * slab), 0);
    return Gather(
        store_order(faces(k, permute(r, axis), t), axis),
        store_order(faces(k, permute(g, axis), t), axis),
        store_order(faces(k, permute(b, axis), t), axis),
    );
}

// One step at cell `c`: its new light and its new sum, per colour.
struct Step {
    r: vec4<f32>,
    g: vec4<f32>,
    b: vec4<f32>,
    ar: vec4<f32>,
    ag: vec4<f32>,
    ab: vec4<f32>,
}

fn step(c: vec3<i32>) -> Step {
    let n = i32(params.n);
    var s0 = vec4<f32>(1.0);
    var s1 = vec4<f32>(1.0);
    var s2 = vec4<f32>(1.0);
    var s3 = vec4<f32>(1.0);
    var s4 = vec4<f32>(1.0);
    var s5 = vec4<f32>(1.0);
    var fa = vec4<f32>(1.0);
    var fb = vec4<f32>(1.0);
    if params.occlusion != 0u {
        s0 = textureLoad(trans, c, 0);
        s1 = textureLoad(trans, c + vec3<i32>(0, 0, n), 0);
        s2 = textureLoad(trans, c + vec3<i32>(0, 0, 2 * n), 0);
        s3 = textureLoad(trans, c + vec3<i32>(0, 0, 3 * n), 0);
        s4 = textureLoad(trans, c + vec3<i32>(0, 0, 4 * n), 0);
        s5 = textureLoad(trans, c + vec3<i32>(0, 0, 5 * n), 0);
        fa = textureLoad(trans, c + vec3<i32>(0, 0, 6 * n), 0);
        fb = textureLoad(trans, c + vec3<i32>(0, 0, 7 * n), 0);
    }
    let p = c + vec3<i32>(1);
    var r = vec4<f32>(0.0);
    var g = vec4<f32>(0.0);
    var b = vec4<f32>(0.0);
    // The fixed neighbour order of the specification, written out so that each neighbour's
    // constants fold; each coefficient gets one add per neighbour.
    let o0 = gather(0u, p, Faces(fa.x, s0));
    r += o0.r;
    g += o0.g;
    b += o0.b;
    let o1 = gather(1u, p, Faces(fa.y, s1));
    r += o1.r;
    g += o1.g;
    b += o1.b;
    let o2 = gather(2u, p, Faces(fa.z, s2));
    r += o2.r;
    g += o2.g;
    b += o2.b;
    let o3 = gather(3u, p, Faces(fa.w, s3));
    r += o3.r;
    g += o3.g;
    b += o3.b;
    let o4 = gather(4u, p, Faces(fb.x, s4));
    r += o4.r;
    g += o4.g;
    b += o4.b;
    let o5 = gather(5u, p, Faces(fb.y, s5));
    r += o5.r;
    g += o5.g;
    b += o5.b;
    let ar = textureLoad(acc_in, c, 0);
    let ag = textureLoad(acc_in, c + vec3<i32>(0, 0, n), 0);
    let ab = textureLoad(acc_in, c + vec3<i32>(0, 0, 2 * n), 0);
    return Step(r, g, b, ar + r, ag + g, ab + b);
}

@compute @workgroup_size(8, 8, 1)
fn propagate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let c = vec3<i32>(gid);
    let s = step(c);
    let p = c + vec3<i32>(1);
    let slab = i32(n) + 2;
    textureStore(dst, p, s.r);
    textureStore(dst, p + vec3<i32>(0, 0, slab), s.g);
    textureStore(dst, p + vec3<i32>(0, 0, 2 * slab), s.b);
    let m = i32(n);
    textureStore(acc_out, c, s.ar);
    textureStore(acc_out, c + vec3<i32>(0, 0, m), s.ag);
    textureStore(acc_out, c + vec3<i32>(0, 0, 2 * m), s.ab);
}

// The last step: only the sum is kept, into the packed accumulator buffer.
@compute @workgroup_size(8, 8, 1)
fn propagate_last(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let s = step(vec3<i32>(gid));
    let cell = (gid.z * n + gid.y) * n + gid.x;
    acc[3u * cell] = s.ar;
    acc[3u * cell + 1u] = s.ag;
    acc[3u * cell + 2u] = s.ab;
}
