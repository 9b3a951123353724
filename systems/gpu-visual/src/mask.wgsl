// `mask`: the white-balance estimate's input, the host's pixels with NaN
// at the excluded ones (one bit per pixel, row-major): every estimator
// leaves a NaN pixel out (`eyelight_whitebalance::estimate`'s rule for an
// unusable pixel), as the CPU leaves out a pixel of its exclusion mask.

struct Size {
    width: u32,
    height: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> size: Size;
@group(0) @binding(1) var<storage, read> inp: array<f32>;
@group(0) @binding(2) var<storage, read> bits: array<u32>;
@group(0) @binding(3) var<storage, read_write> outp: array<f32>;

@compute @workgroup_size(256)
fn mask(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i >= size.width * size.height) {
        return;
    }
    let excluded = (bits[i / 32u] >> (i % 32u) & 1u) == 1u;
    let nan = bitcast<f32>(0x7fc00000u);
    for (var c = 0u; c < 3u; c++) {
        var v = inp[3u * i + c];
        if (excluded) {
            v = nan;
        }
        outp[3u * i + c] = v;
    }
}
