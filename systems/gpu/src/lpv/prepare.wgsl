// Once per propagation, before the steps of `propagate.wgsl`: the injected light volume copied
// from the specification's planar buffer into the step's textures (`seed`), and the 30 face
// transmittances of every cell from the geometry volume (`transmittances`).
//
// Buffers (flat f32, x fastest, the layout of eyelight-lpv's `ShVolume` / `GeometryVolume`):
// light volume index (4·colour + coefficient)·N³ + (z·N + y)·N + x; geometry volume
// coefficient·M³ + (z·M + y)·M + x with M = N + 1, cell (x, y, z) centred on light-cell corner
// (x, y, z). SH order (c₀, −c₁y, c₁z, −c₁x). Textures: `propagate.wgsl`.

struct Params {
    n: u32,
    clamp: u32,
    occlusion: u32,
    _pad: u32,
}

struct Transfer {
    idx: vec4<u32>,
    k0: vec4<f32>,
    k1: vec4<f32>,
    k2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> transfers: array<Transfer, 6>;
@group(0) @binding(2) var<storage, read> injected: array<f32>;
@group(0) @binding(3) var<storage, read> gv: array<f32>;
// The first step's source (padded) and sum, and the packed accumulator (the result when no
// step runs).
@group(0) @binding(4) var light: texture_storage_3d<rgba32float, write>;
@group(0) @binding(5) var sum: texture_storage_3d<rgba32float, write>;
@group(0) @binding(6) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(7) var trans: texture_storage_3d<rgba32float, write>;

// c₀ = 1/(2√π), rounded once to f32 (eyelight-lpv's SH_C0).
const SH_C0: f32 = 0.2820948;

const NEIGHBOURS = array<vec3<i32>, 6>(
    vec3<i32>(1, 0, 0),
    vec3<i32>(-1, 0, 0),
    vec3<i32>(0, 1, 0),
    vec3<i32>(0, -1, 0),
    vec3<i32>(0, 0, 1),
    vec3<i32>(0, 0, -1),
);
const AXES = array<u32, 6>(0u, 0u, 1u, 1u, 2u, 2u);

@compute @workgroup_size(8, 8, 1)
fn seed(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let n3 = n * n * n;
    let cell = (gid.z * n + gid.y) * n + gid.x;
    let c = vec3<i32>(gid);
    let slab = i32(n) + 2;
    for (var k = 0u; k < 3u; k++) {
        let p = 4u * k * n3 + cell;
        let v = vec4<f32>(injected[p], injected[p + n3], injected[p + 2u * n3], injected[p + 3u * n3]);
        textureStore(light, c + vec3<i32>(1, 1, 1 + i32(k) * slab), v);
        textureStore(sum, c + vec3<i32>(0, 0, i32(k * n)), v);
        acc[3u * cell + k] = v;
    }
}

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

// Neighbour `nb`'s five face transmittances at destination `gid` (front, +b, −b, +c, −c);
// 1 where the source lies outside the grid (never used there: the source is zero).
fn faces(nb: u32, gid: vec3<u32>) -> array<f32, 5> {
    let n = i32(params.n);
    let s = vec3<i32>(gid) - NEIGHBOURS[nb];
    if any(s < vec3<i32>(0)) || any(s >= vec3<i32>(n)) {
        return array<f32, 5>(1.0, 1.0, 1.0, 1.0, 1.0);
    }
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
    return array<f32, 5>(
        transmit(c, vf),
        transmit(c, vs + tb),
        transmit(c, vs - tb),
        transmit(c, vs + tc),
        transmit(c, vs - tc),
    );
}

@compute @workgroup_size(8, 8, 1)
fn transmittances(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let c = vec3<i32>(gid);
    let m = i32(n);
    let f0 = faces(0u, gid);
    let f1 = faces(1u, gid);
    let f2 = faces(2u, gid);
    let f3 = faces(3u, gid);
    let f4 = faces(4u, gid);
    let f5 = faces(5u, gid);
    textureStore(trans, c, vec4<f32>(f0[1], f0[2], f0[3], f0[4]));
    textureStore(trans, c + vec3<i32>(0, 0, m), vec4<f32>(f1[1], f1[2], f1[3], f1[4]));
    textureStore(trans, c + vec3<i32>(0, 0, 2 * m), vec4<f32>(f2[1], f2[2], f2[3], f2[4]));
    textureStore(trans, c + vec3<i32>(0, 0, 3 * m), vec4<f32>(f3[1], f3[2], f3[3], f3[4]));
    textureStore(trans, c + vec3<i32>(0, 0, 4 * m), vec4<f32>(f4[1], f4[2], f4[3], f4[4]));
    textureStore(trans, c + vec3<i32>(0, 0, 5 * m), vec4<f32>(f5[1], f5[2], f5[3], f5[4]));
    textureStore(trans, c + vec3<i32>(0, 0, 6 * m), vec4<f32>(f0[0], f1[0], f2[0], f3[0]));
    textureStore(trans, c + vec3<i32>(0, 0, 7 * m), vec4<f32>(f4[0], f5[0], 1.0, 1.0));
}
