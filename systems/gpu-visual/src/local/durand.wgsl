// Durand & Dorsey 2002, mirroring eyelight_tonemap::durand (the CPU
// specification): I = log10 L_w (a hole where L_w is not a finite number
// >= the smallest normal f32), base B = bilateral(I) (bilateral.wgsl),
// k = log10(c) / (max B - min B) over the finite pixels (1 for a constant
// base), log10 L_d = k (B - max B) + (I - B) + log10(L-bar / A), L_d in
// [0, 1]. Output: (L_d, cone share 1) per pixel for tonemap.wgsl's colour.

const INF_BITS: u32 = 0x7f800000u;
const MIN_NORMAL_BITS: u32 = 0x00800000u;
const LOG10_2: f32 = 0.30102999566;
const LOG2_10: f32 = 3.32192809489;

struct Params {
    pixels: u32,
    // A quiet NaN's bits (the holes), given at run time.
    nan: u32,
    log10_c: f32,
    shift: f32,
    wx: f32,
    wy: f32,
    wz: f32,
    _pad: f32,
}

@group(0) @binding(0) var<storage, read> work: array<f32>;
@group(0) @binding(1) var<storage, read_write> logi: array<f32>;
@group(0) @binding(2) var<storage, read> base: array<f32>;
@group(0) @binding(3) var<storage, read_write> keys: array<atomic<u32>, 8>;
@group(0) @binding(4) var<storage, read_write> outp: array<vec2<f32>>;
@group(0) @binding(5) var<uniform> dp: Params;

fn index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * 256u;
}

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < INF_BITS;
}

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

@compute @workgroup_size(256)
fn log_image(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= dp.pixels) {
        return;
    }
    let lw = dp.wx * work[3u * i] + dp.wy * work[3u * i + 1u] + dp.wz * work[3u * i + 2u];
    let b = bitcast<u32>(lw);
    if (b >= MIN_NORMAL_BITS && b < INF_BITS) {
        logi[i] = log2(lw) * LOG10_2;
    } else {
        logi[i] = bitcast<f32>(dp.nan);
    }
}

var<workgroup> lo_keys: array<u32, 256>;
var<workgroup> hi_keys: array<u32, 256>;

// Min/max of the base over the finite pixels into keys[2], keys[3]
// (bilateral.wgsl's keys: keys[2] = max(~key(min))).
@compute @workgroup_size(256)
fn base_range(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    var lo = 0u;
    var hi = 0u;
    if (i < dp.pixels && finite(logi[i])) {
        let v = base[i];
        lo = ~key(v);
        hi = key(v);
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
        atomicMax(&keys[2], lo_keys[0]);
        atomicMax(&keys[3], hi_keys[0]);
    }
}

@compute @workgroup_size(256)
fn compress(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= dp.pixels) {
        return;
    }
    let li = logi[i];
    let hk = atomicLoad(&keys[3]);
    if (!finite(li) || hk == 0u) {
        outp[i] = vec2<f32>(0.0, 1.0);
        return;
    }
    let lo = unkey(~atomicLoad(&keys[2]));
    let hi = unkey(hk);
    var k = 1.0;
    if (hi > lo) {
        k = dp.log10_c / (hi - lo);
    }
    let b = base[i];
    let ld = exp2((k * (b - hi) + (li - b) + dp.shift) * LOG2_10);
    var o = 0.0;
    if (ld > 1.0) {
        o = 1.0;
    } else if (ld > 0.0) {
        o = ld;
    }
    outp[i] = vec2<f32>(o, 1.0);
}
