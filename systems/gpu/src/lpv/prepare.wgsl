// Once per propagation, before the steps of `propagate.wgsl`: the injected light volume copied
// from the specification's planar buffer into the first step's source texture and into the
// packed accumulator (the result when no step runs), and the geometry volume into a texture of
// one texel per GV cell (`propagate.wgsl` gives the layouts).
//
// Buffers (flat f32, x fastest, the layout of eyelight-lpv's `ShVolume` / `GeometryVolume`):
// light volume index (4·colour + coefficient)·N³ + (z·N + y)·N + x; geometry volume
// coefficient·M³ + (z·M + y)·M + x with M = N + 1. A copy: the same bits.

struct Params {
    n: u32,
    clamp: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> injected: array<f32>;
@group(0) @binding(2) var<storage, read> geometry: array<f32>;
@group(0) @binding(3) var light: texture_storage_3d<rgba32float, write>;
@group(0) @binding(4) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(5) var gv: texture_storage_3d<rgba32float, write>;

@compute @workgroup_size(8, 8, 1)
fn seed(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    if gid.x >= n || gid.y >= n || gid.z >= n {
        return;
    }
    let n3 = n * n * n;
    let cell = (gid.z * n + gid.y) * n + gid.x;
    let p = vec3<i32>(gid) + vec3<i32>(1);
    let slab = i32(n) + 2;
    for (var k = 0u; k < 3u; k++) {
        let i = 4u * k * n3 + cell;
        let v = vec4<f32>(injected[i], injected[i + n3], injected[i + 2u * n3], injected[i + 3u * n3]);
        textureStore(light, p + vec3<i32>(0, 0, i32(k) * slab), v);
        acc[3u * cell + k] = v;
    }
}

@compute @workgroup_size(8, 8, 1)
fn geometry_texture(@builtin(global_invocation_id) gid: vec3<u32>) {
    let m = params.n + 1u;
    if gid.x >= m || gid.y >= m || gid.z >= m {
        return;
    }
    let m3 = m * m * m;
    let i = (gid.z * m + gid.y) * m + gid.x;
    let v = vec4<f32>(geometry[i], geometry[i + m3], geometry[i + 2u * m3], geometry[i + 3u * m3]);
    textureStore(gv, vec3<i32>(gid), v);
}
