// Reinhard et al. 2002, local photographic operator ("dodging and
// burning"), mirroring eyelight_tonemap::reinhard_local (the CPU
// specification): scaled luminance, the centre blurs V1(s_i) (gaussian.wgsl),
// the first scale whose activity |V1_i - V1_{i+1}| > eps (2^phi a / s_i^2 +
// V1_i) passes (the last when none does), L_d = L / (1 + V1(s_m)) in [0, 1].
// Output: (L_d, cone share 1) per pixel for the colour pass of tonemap.wgsl.

const INF_BITS: u32 = 0x7f800000u;
const MIN_NORMAL_BITS: u32 = 0x00800000u;
const L_MAX: f32 = 1e30;

struct Frame {
    pixels: u32,
    _pad: u32,
    // a / L-bar.
    scale: f32,
    // 2^phi a.
    two_phi_a: f32,
    eps: f32,
    _pad1: f32,
    // Luminance weights.
    wx: f32,
    wy: f32,
    wz: f32,
    _pad2: f32,
    _pad3: f32,
    _pad4: f32,
}

struct Scale {
    s: f32,
    // 1 at the first scale (nothing chosen yet).
    first: u32,
    _pad: vec2<u32>,
}

@group(0) @binding(0) var<storage, read> work: array<f32>;
@group(0) @binding(1) var<storage, read_write> lum: array<f32>;
@group(0) @binding(2) var<storage, read> v1s: array<f32>;
@group(0) @binding(3) var<storage, read> v2s: array<f32>;
@group(0) @binding(4) var<storage, read_write> sel: array<f32>;
@group(0) @binding(5) var<storage, read_write> done: array<u32>;
@group(0) @binding(6) var<storage, read_write> outp: array<vec2<f32>>;
@group(0) @binding(7) var<uniform> fp: Frame;
@group(0) @binding(8) var<uniform> sp: Scale;

fn index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * 256u;
}

// min(k L_w, L_MAX), 0 where L_w is not a finite number >= the smallest
// normal f32.
@compute @workgroup_size(256)
fn luminance(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= fp.pixels) {
        return;
    }
    let lw = fp.wx * work[3u * i] + fp.wy * work[3u * i + 1u] + fp.wz * work[3u * i + 2u];
    let b = bitcast<u32>(lw);
    var l = 0.0;
    if (b >= MIN_NORMAL_BITS && b < INF_BITS) {
        l = min(fp.scale * lw, L_MAX);
    }
    lum[i] = l;
}

// One candidate scale s_i (i < n - 1): V1 = v1s, V2 = v2s.
@compute @workgroup_size(256)
fn choose(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= fp.pixels) {
        return;
    }
    var o = 0.0;
    var d = 0u;
    if (sp.first == 0u) {
        o = sel[i];
        d = done[i];
    }
    let v1 = v1s[i];
    let v2 = v2s[i];
    let c = fp.two_phi_a / (sp.s * sp.s);
    if (d == 0u && abs(v1 - v2) > fp.eps * (c + v1)) {
        o = v1;
        d = 1u;
    }
    sel[i] = o;
    done[i] = d;
}

// The last scale s_{n-1} (v1s) for the pixels still open, then L_d.
@compute @workgroup_size(256)
fn finish(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= fp.pixels) {
        return;
    }
    var v1 = v1s[i];
    if (sp.first == 0u && done[i] != 0u) {
        v1 = sel[i];
    }
    let l = lum[i];
    let ld = l / (1.0 + max(v1, 0.0));
    var o = 0.0;
    if (l <= 0.0) {
        o = 0.0;
    } else if (ld > 1.0) {
        o = 1.0;
    } else if (ld > 0.0) {
        o = ld;
    }
    outp[i] = vec2<f32>(o, 1.0);
}
