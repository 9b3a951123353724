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
    // 1: the seed also writes the accumulator (a cascade that does not propagate).
    seed_acc: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// The planar volumes as vec4: four consecutive floats of one coefficient plane.
@group(0) @binding(1) var<storage, read> injected: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> geometry: array<f32>;
@group(0) @binding(3) var light: texture_storage_3d<rgba32float, write>;
@group(0) @binding(4) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(5) var gv: texture_storage_3d<rgba32float, write>;

// Cell index `cell`'s texel in the padded light texture, colour `k`.
fn texel(cell: u32, k: u32) -> vec3<i32> {
    let n = params.n;
    let x = cell % n;
    let y = (cell / n) % n;
    let z = cell / (n * n) + k * (n + 2u);
    return vec3<i32>(vec3<u32>(x, y, z) + vec3<u32>(1u));
}

// Four consecutive cells 4j … 4j + 3 per invocation (N even, so N³ is a multiple of 4 and
// every plane starts on a vec4): 12 vec4 loads for 4 cells, where one cell per invocation
// needs 12 scalar loads.
@compute @workgroup_size(64, 1, 1)
fn seed(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    let q = n * n * n / 4u;
    let j = gid.x;
    if j >= q {
        return;
    }
    for (var k = 0u; k < 3u; k++) {
        // Coefficient planes 4k … 4k + 3 at cells 4j … 4j + 3; transposed, one vec4 per cell.
        let c0 = injected[4u * k * q + j];
        let c1 = injected[(4u * k + 1u) * q + j];
        let c2 = injected[(4u * k + 2u) * q + j];
        let c3 = injected[(4u * k + 3u) * q + j];
        let v = array<vec4<f32>, 4>(
            vec4<f32>(c0.x, c1.x, c2.x, c3.x),
            vec4<f32>(c0.y, c1.y, c2.y, c3.y),
            vec4<f32>(c0.z, c1.z, c2.z, c3.z),
            vec4<f32>(c0.w, c1.w, c2.w, c3.w),
        );
        for (var i = 0u; i < 4u; i++) {
            let cell = 4u * j + i;
            textureStore(light, texel(cell, k), v[i]);
            if params.seed_acc != 0u {
                acc[3u * cell + k] = v[i];
            }
        }
    }
}

// The same for odd N, one cell per invocation.
@compute @workgroup_size(64, 1, 1)
fn seed_odd(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = params.n;
    let n3 = n * n * n;
    let cell = gid.x;
    if cell >= n3 {
        return;
    }
    for (var k = 0u; k < 3u; k++) {
        var v = vec4<f32>(0.0);
        for (var c = 0u; c < 4u; c++) {
            let i = (4u * k + c) * n3 + cell;
            v[c] = injected[i / 4u][i % 4u];
        }
        textureStore(light, texel(cell, k), v);
        if params.seed_acc != 0u {
            acc[3u * cell + k] = v;
        }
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
