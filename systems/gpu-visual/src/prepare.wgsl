// `prepare`: work = k * (M * c), the white-balance matrix M (skipped when
// it is the identity, as `eyelight_whitebalance::apply` skips it, so that an
// infinite channel does not become NaN through 0 * inf) and the input scale
// k (skipped when 1, as the CPU pipeline skips it), in the CPU's order
// (balance the scene, then scale it for the tone mapper).

struct Prepare {
    pixels: u32,
    balance: u32,
    scale_on: u32,
    _pad: u32,
    k: f32,
    _pad1: f32,
    _pad2: f32,
    _pad3: f32,
    m: array<vec4<f32>, 3>,
}

@group(0) @binding(0) var<storage, read> src: array<f32>;
@group(0) @binding(1) var<uniform> pp: Prepare;
@group(0) @binding(2) var<storage, read_write> work: array<f32>;

@compute @workgroup_size(256)
fn prepare(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i >= pp.pixels) {
        return;
    }
    var c = vec3<f32>(src[3u * i], src[3u * i + 1u], src[3u * i + 2u]);
    if (pp.balance != 0u) {
        c = vec3<f32>(
            pp.m[0].x * c.x + pp.m[0].y * c.y + pp.m[0].z * c.z,
            pp.m[1].x * c.x + pp.m[1].y * c.y + pp.m[1].z * c.z,
            pp.m[2].x * c.x + pp.m[2].y * c.y + pp.m[2].z * c.z);
    }
    if (pp.scale_on != 0u) {
        c = c * pp.k;
    }
    work[3u * i] = c.x;
    work[3u * i + 1u] = c.y;
    work[3u * i + 2u] = c.z;
}

