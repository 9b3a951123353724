// One light-propagation step of one cascade, as a gather (Kaplanyan & Dachsbacher, "Cascaded
// Light Propagation Volumes for Real-Time Indirect Illumination", I3D 2010, §5.2-5.3): every
// invocation owns one destination cell, reads its six axial neighbours in the fixed order
// +x, −x, +y, −y, +z, −z, sends each neighbour's light through the destination's five faces
// (front and four sides, exact solid angles) and writes the cell's 12 coefficients to `dst`.
// No atomics, no shared memory: the same bits on every rerun.
//
// Layout for lavapipe (the crate documentation of `lpv` gives the measurements): the light
// volumes are 3D `rgba32float` textures, one texel per (cell, colour) holding the colour's four
// SH coefficients (c₀, −c₁y, c₁z, −c₁x), colour c in z-slab c, padded by one zero cell on
// every side ((N+2)³ texels per slab). A texel fetch is one gathered 16-byte load per lane,
// where a storage-buffer load is a per-lane loop with a bounds branch, and a texel store costs
// four such loops; so the six sources need no bounds test (outside the grid a source is 0 and
// sends exactly +0, the CPU's zero padding), the sum is written every second step only, and
// the 30 face transmittances are evaluated from the 8 geometry-volume texels at the cell's
// corners in every occluded step (the same f32 expressions as the CPU's once-per-propagation
// table, so the same values; 8 fetches where a stored table would be 8 fetches too, without
// its 32 store loops per cell).
//
// The sum `Σ Lᵢ` (the accumulator) is kept every second step: step i odd writes
// `(S_{i−2} + L_{i−1}) + L_i` (its own cell of the source is `L_{i−1}`; `S_{−1}` is zero), the
// last step writes the sum into the packed accumulator buffer `acc`: the CPU's sequential
// order `((L₀ + L₁) + L₂) + …`.
//
// The per-neighbour constants (`transfers`) come from the Rust side, computed with the same
// f32 expressions as the CPU specification, so only the order of evaluation on the device (and
// any fused multiply-add it forms) can differ from it.

// 1: attenuate by the face transmittances (every step, the first included).
override OCCLUDE: bool = false;
// 0: write the light only. 1: also the sum (acc_in + own source) + light to `acc_out`.
// 2: the last step, (acc_in + own source) + light into `acc`. 3: the last step, acc_in + light
// into `acc`.
override KIND: u32 = 0u;

struct Params {
    // Cells per axis, N.
    n: u32,
    // 1: clamp each face's source intensity at 0 (the paper's max(0, ·)).
    clamp: u32,
    _pad0: u32,
    _pad1: u32,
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
// The previous step's light: cell (x, y, z) of colour c at (x+1, y+1, c·(N+2) + z+1).
@group(0) @binding(2) var src: texture_3d<f32>;
// The sum so far, in the same layout (an all-zero texture before the first sum).
@group(0) @binding(3) var acc_in: texture_3d<f32>;
// The geometry volume: GV cell (x, y, z), at light-cell corner (x, y, z), one texel of its
// four SH coefficients.
@group(0) @binding(4) var gv: texture_3d<f32>;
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

// The blocking SH coefficients interpolated at the centre of a face: the mean of the GV cells
// at its four corners, `o` the corner at the face's origin, `b` and `c` the corners one cell
// along the axes (a+1) mod 3 and (a+2) mod 3, `bc` along both, summed in that order.
fn face(o: vec4<f32>, b: vec4<f32>, c: vec4<f32>, bc: vec4<f32>) -> vec4<f32> {
    return 0.25 * (((o + b) + c) + bc);
}

// Face transmittance 1 − clamp(c₀·b₀ + |c₁·g·ω_f|, 0, 1): the two-sided blocking potential.
fn transmit(c: f32, v: f32) -> f32 {
    return 1.0 - min(max(c + abs(v), 0.0), 1.0);
}

// Neighbour `nb`'s five transmittances from the blocking `f` at its shared face.
fn transmittances(nb: u32, f: vec4<f32>) -> Faces {
    let k = transfers[nb];
    let g = permute(f, AXES[nb]);
    let c = SH_C0 * g.x;
    let vf = k.k0.x * g.y;
    let vs = k.k0.y * g.y;
    let tb = k.k0.z * g.z;
    let tc = k.k0.w * g.w;
    return Faces(
        transmit(c, vf),
        vec4<f32>(transmit(c, vs + tb), transmit(c, vs - tb), transmit(c, vs + tc), transmit(c, vs - tc)),
    );
}

fn open_faces() -> Faces {
    return Faces(1.0, vec4<f32>(1.0));
}

@compute @workgroup_size(8, 8, 1)
fn propagate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let c = vec3<i32>(gid);
    var t0 = open_faces();
    var t1 = open_faces();
    var t2 = open_faces();
    var t3 = open_faces();
    var t4 = open_faces();
    var t5 = open_faces();
    if OCCLUDE {
        // The GV cells at the cell's corners c + (i, j, k), named gijk.
        let g000 = textureLoad(gv, c, 0);
        let g100 = textureLoad(gv, c + vec3<i32>(1, 0, 0), 0);
        let g010 = textureLoad(gv, c + vec3<i32>(0, 1, 0), 0);
        let g110 = textureLoad(gv, c + vec3<i32>(1, 1, 0), 0);
        let g001 = textureLoad(gv, c + vec3<i32>(0, 0, 1), 0);
        let g101 = textureLoad(gv, c + vec3<i32>(1, 0, 1), 0);
        let g011 = textureLoad(gv, c + vec3<i32>(0, 1, 1), 0);
        let g111 = textureLoad(gv, c + vec3<i32>(1, 1, 1), 0);
        // Light moving along +a crosses the cell's lower face along a, along −a its upper face
        // (the source's lower one); the corners in the order (a+1, a+2).
        t0 = transmittances(0u, face(g000, g010, g001, g011));
        t1 = transmittances(1u, face(g100, g110, g101, g111));
        t2 = transmittances(2u, face(g000, g001, g100, g101));
        t3 = transmittances(3u, face(g010, g011, g110, g111));
        t4 = transmittances(4u, face(g000, g100, g010, g110));
        t5 = transmittances(5u, face(g001, g101, g011, g111));
    }
    let p = c + vec3<i32>(1);
    var r = vec4<f32>(0.0);
    var g = vec4<f32>(0.0);
    var b = vec4<f32>(0.0);
    // The fixed neighbour order of the specification, written out so that each neighbour's
    // constants fold; each coefficient gets one add per neighbour.
    let o0 = gather(0u, p, t0);
    r += o0.r;
    g += o0.g;
    b += o0.b;
    let o1 = gather(1u, p, t1);
    r += o1.r;
    g += o1.g;
    b += o1.b;
    let o2 = gather(2u, p, t2);
    r += o2.r;
    g += o2.g;
    b += o2.b;
    let o3 = gather(3u, p, t3);
    r += o3.r;
    g += o3.g;
    b += o3.b;
    let o4 = gather(4u, p, t4);
    r += o4.r;
    g += o4.g;
    b += o4.b;
    let o5 = gather(5u, p, t5);
    r += o5.r;
    g += o5.g;
    b += o5.b;
    let slab = vec3<i32>(0, 0, i32(n) + 2);
    if KIND < 2u {
        textureStore(dst, p, r);
        textureStore(dst, p + slab, g);
        textureStore(dst, p + 2 * slab, b);
    }
    if KIND == 0u {
        return;
    }
    var sr = textureLoad(acc_in, p, 0);
    var sg = textureLoad(acc_in, p + slab, 0);
    var sb = textureLoad(acc_in, p + 2 * slab, 0);
    if KIND != 3u {
        sr += textureLoad(src, p, 0);
        sg += textureLoad(src, p + slab, 0);
        sb += textureLoad(src, p + 2 * slab, 0);
    }
    sr += r;
    sg += g;
    sb += b;
    if KIND == 1u {
        textureStore(acc_out, p, sr);
        textureStore(acc_out, p + slab, sg);
        textureStore(acc_out, p + 2 * slab, sb);
    } else {
        let cell = (gid.z * n + gid.y) * n + gid.x;
        acc[3u * cell] = sr;
        acc[3u * cell + 1u] = sg;
        acc[3u * cell + 2u] = sb;
    }
}
