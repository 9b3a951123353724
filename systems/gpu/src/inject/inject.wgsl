// LPV injection on the GPU, the mirror of `eyelight_lpv::inject` (the CPU specification):
// VPLs from texel records into the light volumes, and surfels into the geometry volumes.
// Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
// Illumination" (I3D 2010), §5.1 and §5.3.
//
// Determinism without float atomics: every contribution is rounded to a fixed-point integer,
// `q = round(x · scale)`, and added with an i32 atomic. Integer addition is associative, so
// the sums are the same bits in any order; an add that would leave the i32 range is counted
// in the overflow counter (and its cell is then wrong), as is a contribution of more than
// 2^31 units. The resolve kernels turn the sums back into f32 (`q / scale`) and clear the
// accumulators for the next batch.
//
// Texel record (`eyelight_lpv::RsmTexel`): position xyz, normal xyz, flux rgb, area; 10 f32.
// Counters (u32): 0..8 VPLs injected per cascade, 8 VPLs rejected, 9 VPLs outside every
// cascade interior, 10 VPL overflows, 11..19 surfels injected per cascade, 19 surfels rejected
// (counted once per cascade, as the CPU's per-cascade call does), 20..28 surfels outside per
// cascade, 28 geometry overflows.

struct Frame {
    // x: N (cells per axis), y: cascades, z, w: unused.
    info: vec4<u32>,
    // x: blend cells, y: VPL scale, z: geometry scale, w: unused.
    scales: vec4<f32>,
    // xyz: the camera the cascades were snapped around (m, unsnapped); w: unused.
    camera: vec4<f32>,
    // Per cascade: origin cell xyz (as f32, exact below 2^24), cell size (m).
    cascades: array<vec4<f32>, 8>,
}

// x: first record, y: record count, z: cascade (resolve / merge), w: unused.
struct Batch {
    info: vec4<u32>,
}

const INV_PI: f32 = 0.318309886;
const COSINE_LOBE_C0: f32 = 0.886226950;
const COSINE_LOBE_C1: f32 = 1.023326700;
const I32_LIMIT: f32 = 2147483520.0;
const BLOCKING_GAIN: f32 = 1.33333333;

@group(0) @binding(0) var<uniform> batch: Batch;
@group(0) @binding(1) var<uniform> frame: Frame;
@group(0) @binding(2) var<storage, read> records: array<f32>;
@group(0) @binding(3) var<storage, read_write> acc: array<atomic<i32>>;
@group(0) @binding(4) var<storage, read_write> counters: array<atomic<u32>, 32>;
@group(0) @binding(5) var<storage, read_write> out: array<f32>;

fn finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn finite3(v: vec3<f32>) -> bool {
    return finite(v.x) && finite(v.y) && finite(v.z);
}

// Adds round(x · scale) to acc[i]; counts an overflow in counter `c`.
fn add_fixed(i: u32, x: f32, scale: f32, c: u32) {
    let y = round(x * scale);
    if (!(abs(y) <= I32_LIMIT)) {
        atomicAdd(&counters[c], 1u);
        return;
    }
    let q = i32(y);
    if (q == 0) {
        return;
    }
    let old = atomicAdd(&acc[i], q);
    if ((q > 0 && old > 2147483647 - q) || (q < 0 && old < -2147483647 - 1 - q)) {
        atomicAdd(&counters[c], 1u);
    }
}

struct Texel {
    p: vec3<f32>,
    n: vec3<f32>,
    flux: vec3<f32>,
    area: f32,
    // Whether position, normal and area are valid (the surfel part).
    surfel_ok: bool,
}

fn read_texel(r: u32) -> Texel {
    let b = 10u * r;
    var t: Texel;
    t.p = vec3<f32>(records[b], records[b + 1u], records[b + 2u]);
    let n = vec3<f32>(records[b + 3u], records[b + 4u], records[b + 5u]);
    t.flux = vec3<f32>(records[b + 6u], records[b + 7u], records[b + 8u]);
    t.area = records[b + 9u];
    let len = sqrt(dot(n, n));
    t.n = n / len;
    t.surfel_ok = finite3(n) && finite(len) && len >= 0.5 && len <= 2.0 && finite3(t.p)
        && finite(t.area) && t.area >= 0.0;
    return t;
}

fn grid_coords(k: u32, p: vec3<f32>) -> vec3<f32> {
    let c = frame.cascades[k];
    return p / c.w - c.xyz;
}

// `Cascade::reach`: ‖p − camera‖∞ in cells of cascade k.
fn reach(k: u32, p: vec3<f32>) -> f32 {
    let d = abs(p - frame.camera.xyz);
    return max(max(d.x, d.y), d.z) / frame.cascades[k].w;
}

// `Cascade::full_reach`: N/2 − 3/2 − blend cells.
fn full_reach() -> f32 {
    return f32(frame.info.x) / 2.0 - 1.5 - frame.scales.x;
}

// The cascade's share of what the finer ones left (`eyelight_lpv::inject` `shares`):
// `Cascade::injection_weight` for all but the coarsest, `Cascade::is_interior` for it.
fn take(k: u32, p: vec3<f32>) -> f32 {
    let d = reach(k, p);
    if (!finite(d)) {
        return 0.0;
    }
    let b = frame.scales.x;
    if (k + 1u == frame.info.y) {
        return select(0.0, 1.0, d <= full_reach());
    }
    let inner = full_reach() - b;
    if (b <= 0.0) {
        return select(0.0, 1.0, d <= inner);
    }
    return clamp((inner + b - d) / b, 0.0, 1.0);
}

@compute @workgroup_size(64, 1, 1)
fn inject_vpls(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= batch.info.y) {
        return;
    }
    let t = read_texel(batch.info.x + id.x);
    let flux_ok = finite3(t.flux) && all(t.flux >= vec3<f32>(0.0));
    if (!(t.surfel_ok && flux_ok)) {
        atomicAdd(&counters[8], 1u);
        return;
    }
    let cascades = frame.info.y;
    let n = frame.info.x;
    // The finest cascade whose cell edge is at least the texel's footprint.
    let f = sqrt(t.area);
    var start = cascades - 1u;
    for (var k = 0u; k < cascades; k++) {
        if (frame.cascades[k].w >= f) {
            start = k;
            break;
        }
    }
    let lobe = vec4<f32>(
        COSINE_LOBE_C0,
        -COSINE_LOBE_C1 * t.n.y,
        COSINE_LOBE_C1 * t.n.z,
        -COSINE_LOBE_C1 * t.n.x,
    );
    let n3 = n * n * n;
    let scale = frame.scales.y;
    let fn_ = f32(n);
    var first = 0xffffffffu;
    var rest = 1.0;
    for (var k = start; k < cascades; k++) {
        let w = take(k, t.p);
        var share = rest * w;
        if (w >= 1.0) {
            share = rest;
        }
        if (share > 0.0) {
            let s = frame.cascades[k].w;
            let q = t.p + t.n * (0.5 * s);
            let u = grid_coords(k, q);
            if (all(u >= vec3<f32>(0.0)) && all(u < vec3<f32>(fn_))) {
                let c = vec3<u32>(floor(u));
                let cell = (c.z * n + c.y) * n + c.x;
                if (first == 0xffffffffu) {
                    first = k;
                }
                let base = k * 12u * n3 + cell;
                for (var colour = 0u; colour < 3u; colour++) {
                    let kk = share * t.flux[colour] * INV_PI;
                    for (var i = 0u; i < 4u; i++) {
                        add_fixed(base + (4u * colour + i) * n3, lobe[i] * kk, scale, 10u);
                    }
                }
            }
        }
        rest -= share;
        if (rest <= 0.0) {
            break;
        }
    }
    if (first == 0xffffffffu) {
        atomicAdd(&counters[9], 1u);
        return;
    }
    atomicAdd(&counters[first], 1u);
}

// Cascade `batch.info.z`'s light volume from the accumulator; clears it.
@compute @workgroup_size(64, 1, 1)
fn resolve_vpls(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = frame.info.x;
    let len = 12u * n * n * n;
    if (id.x >= len) {
        return;
    }
    let i = batch.info.z * len + id.x;
    let q = atomicExchange(&acc[i], 0);
    out[id.x] = f32(q) / frame.scales.y;
}

@compute @workgroup_size(64, 1, 1)
fn inject_geometry(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= batch.info.y) {
        return;
    }
    let t = read_texel(batch.info.x + id.x);
    let cascades = frame.info.y;
    if (!t.surfel_ok) {
        atomicAdd(&counters[19], cascades);
        return;
    }
    let m = frame.info.x + 1u;
    let m3 = m * m * m;
    let fm = f32(m);
    let lobe = vec4<f32>(
        COSINE_LOBE_C0,
        -COSINE_LOBE_C1 * t.n.y,
        COSINE_LOBE_C1 * t.n.z,
        -COSINE_LOBE_C1 * t.n.x,
    );
    let scale = frame.scales.z;
    for (var k = 0u; k < cascades; k++) {
        let u = grid_coords(k, t.p) + 0.5;
        if (!(min(min(u.x, u.y), u.z) >= 0.0 && max(max(u.x, u.y), u.z) < fm)) {
            atomicAdd(&counters[20u + k], 1u);
            continue;
        }
        let c = vec3<u32>(floor(u));
        let cell = (c.z * m + c.y) * m + c.x;
        let s = frame.cascades[k].w;
        // `eyelight_lpv::inject::BLOCKING_GAIN` (4/3) times A/s².
        let w = BLOCKING_GAIN * t.area / (s * s);
        let base = k * 4u * m3 + cell;
        for (var i = 0u; i < 4u; i++) {
            add_fixed(base + i * m3, lobe[i] * w, scale, 28u);
        }
        atomicAdd(&counters[11u + k], 1u);
    }
}

// Merges one view's geometry volume of cascade `batch.info.z` into `out` (the cascade's
// merged volume): per cell the view with the largest a₀ wins, ties to the earlier view
// (`eyelight_lpv::inject_geometry`); clears the view's accumulator.
@compute @workgroup_size(64, 1, 1)
fn merge_geometry(@builtin(global_invocation_id) id: vec3<u32>) {
    let m = frame.info.x + 1u;
    let m3 = m * m * m;
    if (id.x >= m3) {
        return;
    }
    let base = batch.info.z * 4u * m3 + id.x;
    var cand: vec4<f32>;
    for (var i = 0u; i < 4u; i++) {
        cand[i] = f32(atomicExchange(&acc[base + i * m3], 0)) / frame.scales.z;
    }
    if (cand.x > out[id.x]) {
        for (var i = 0u; i < 4u; i++) {
            out[id.x + i * m3] = cand[i];
        }
    }
}
