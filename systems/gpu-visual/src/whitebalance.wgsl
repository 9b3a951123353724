// Image-space illuminant estimates of a linear Rec.709 frame, mirroring
// the reductions of `eyelight_whitebalance::estimate` (grey world, shades
// of grey, white patch; the filtered estimators run `power_chunks` on the
// output of wb_filter.wgsl, NaN where excluded) with the CPU's chunks of
// 65536 pixels.
//
// A pixel is usable when every channel c has 0 <= c < clip and c finite.
//
// `power_chunks` (grey world p = 1, shades of grey p > 1): one workgroup of
// 256 threads per chunk. Thread t visits pixels start + t + 256 k in order;
// per-thread results are combined by a fixed binary tree. The chunk's
// per-channel maximum m is found first, and the sum is of (c/m)^p (the
// CPU's overflow-safe form, here for p = 1 too: an f32 sum of raw values
// could overflow where the CPU's f64 one does not). Reruns give the same bits.
//
// `coarse_histogram` / `fine_histogram` (white patch): u32 atomics only,
// exact in any order. Coarse: the f32 exponent field (256 bins per
// channel) and the per-channel maximum (atomicMax on the bits of a
// non-negative finite value, which orders as the value). Fine: 1024 bins of
// the mantissa's top bits inside the octave the CPU chose from the coarse one.

const CHUNK: u32 = 65536u;
const WG: u32 = 256u;
const FINE_SHIFT: u32 = 13u; // 23 - 10

struct Params {
    pixels: u32,
    chunks: u32,
    // 0: p = 1; 1: integer p (repeated products); 2: real p (pow).
    power_kind: u32,
    power_int: u32,
    power: f32,
    clip: f32,
    _pad0: u32,
    _pad1: u32,
    // Octave (exponent field) per channel of the fine pass; w unused.
    octave: vec4<u32>,
}

struct Partial {
    n: u32,
    _pad: u32,
    _pad1: u32,
    _pad2: u32,
    max: vec4<f32>,
    sum: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> rgb: array<f32>;
@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read_write> partials: array<Partial>;
// 3 x 256 coarse bins, then 3 maxima (bits), then the usable count.
@group(0) @binding(3) var<storage, read_write> coarse: array<atomic<u32>>;
// 3 x 1024 fine bins.
@group(0) @binding(4) var<storage, read_write> fine: array<atomic<u32>>;

var<workgroup> s_n: array<u32, WG>;
var<workgroup> s_v: array<vec3<f32>, WG>;

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < 0x7f800000u;
}

fn usable(c: vec3<f32>) -> bool {
    let clip = params.clip;
    return finite(c.x) && finite(c.y) && finite(c.z)
        && c.x >= 0.0 && c.y >= 0.0 && c.z >= 0.0
        && c.x < clip && c.y < clip && c.z < clip;
}

fn pixel(i: u32) -> vec3<f32> {
    return vec3<f32>(rgb[3u * i], rgb[3u * i + 1u], rgb[3u * i + 2u]);
}

fn ipow(x: f32, n: u32) -> f32 {
    // Square-and-multiply in the CPU's order (reduce::Power::Int).
    var base = x;
    var acc = 1.0;
    var k = n;
    while (k > 0u) {
        if ((k & 1u) == 1u) {
            acc = acc * base;
        }
        base = base * base;
        k = k >> 1u;
    }
    return acc;
}

fn power(x: f32) -> f32 {
    if (params.power_kind == 1u) {
        return ipow(x, params.power_int);
    }
    if (x <= 0.0) {
        return 0.0;
    }
    return pow(x, params.power);
}

@compute @workgroup_size(256)
fn power_chunks(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32) {
    let start = wg.x * CHUNK;
    let end = min(start + CHUNK, params.pixels);
    var n = 0u;
    var m = vec3<f32>(0.0);
    for (var k = 0u; k < CHUNK / WG; k++) {
        let i = start + t + k * WG;
        if (i >= end) {
            break;
        }
        let c = pixel(i);
        if (usable(c)) {
            n += 1u;
            m = max(m, c);
        }
    }
    s_n[t] = n;
    s_v[t] = m;
    workgroupBarrier();
    for (var s = WG / 2u; s > 0u; s = s / 2u) {
        if (t < s) {
            s_n[t] += s_n[t + s];
            s_v[t] = max(s_v[t], s_v[t + s]);
        }
        workgroupBarrier();
    }
    let total = s_n[0];
    let cmax = s_v[0];
    workgroupBarrier();
    // c / m (a division, not c * (1 / m): 1 / m is subnormal for m near
    // f32::MAX and a device may flush it), so that f32 sums of huge values
    // cannot overflow; p = 1 included.
    let safe = select(vec3<f32>(1.0), cmax, cmax > vec3<f32>(0.0));
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < CHUNK / WG; k++) {
        let i = start + t + k * WG;
        if (i >= end) {
            break;
        }
        let c = pixel(i);
        if (usable(c)) {
            let x = min(c / safe, vec3<f32>(1.0));
            if (params.power_kind == 0u) {
                sum = sum + x;
            } else {
                sum = sum + vec3<f32>(power(x.x), power(x.y), power(x.z));
            }
        }
    }
    s_v[t] = sum;
    workgroupBarrier();
    for (var s = WG / 2u; s > 0u; s = s / 2u) {
        if (t < s) {
            s_v[t] = s_v[t] + s_v[t + s];
        }
        workgroupBarrier();
    }
    if (t == 0u) {
        partials[wg.x] = Partial(total, 0u, 0u, 0u, vec4<f32>(cmax, 0.0), vec4<f32>(s_v[0], 0.0));
    }
}

@compute @workgroup_size(256)
fn coarse_histogram(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let stride = nwg.x * WG;
    for (var i = gid.x; i < params.pixels; i += stride) {
        let c = pixel(i);
        if (usable(c)) {
            atomicAdd(&coarse[771u], 1u);
            for (var ch = 0u; ch < 3u; ch++) {
                // -0.0 is usable and counts as 0 (exponent field 0).
                let b = bitcast<u32>(c[ch]) & 0x7fffffffu;
                atomicAdd(&coarse[ch * 256u + (b >> 23u)], 1u);
                atomicMax(&coarse[768u + ch], b);
            }
        }
    }
}

@compute @workgroup_size(256)
fn fine_histogram(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let stride = nwg.x * WG;
    for (var i = gid.x; i < params.pixels; i += stride) {
        let c = pixel(i);
        if (usable(c)) {
            for (var ch = 0u; ch < 3u; ch++) {
                let b = bitcast<u32>(c[ch]) & 0x7fffffffu;
                if ((b >> 23u) == params.octave[ch]) {
                    atomicAdd(&fine[ch * 1024u + ((b >> FINE_SHIFT) & 1023u)], 1u);
                }
            }
        }
    }
}

// `scotopic_chunks`: the scotopic log-average's chunk sums, mirroring
// `eyelight_tonemap::pipeline::scotopic_log_average`: over pixels whose
// f64 V is finite, ln(delta + V), V = max(w_s . c, 0) (w_s: the
// CIE 1951 scotopic weights of Rec.709, in params.octave as f32 bits, delta
// in params.power). V is formed from c / 2 so that an f32 sum of huge
// channels cannot overflow where the CPU's f64 one does not:
// ln(delta + V) = ln 2 + ln(delta / 2 + V / 2).
// The rods' adapting field besides (`scotopic_means` of the CPU): pixels
// with V >= params.clip (the scotopic visibility threshold) are counted in
// the partial's second word and their ln V summed in sum.y.
@compute @workgroup_size(256)
fn scotopic_chunks(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32) {
    let start = wg.x * CHUNK;
    let end = min(start + CHUNK, params.pixels);
    let ws = vec3<f32>(bitcast<f32>(params.octave.x), bitcast<f32>(params.octave.y),
        bitcast<f32>(params.octave.z));
    let delta = params.power;
    var n = 0u;
    var sum = 0.0;
    var nv = 0u;
    var vsum = 0.0;
    for (var k = 0u; k < CHUNK / WG; k++) {
        let i = start + t + k * WG;
        if (i >= end) {
            break;
        }
        let c = pixel(i);
        // The CPU's f64 V of a pixel with infinite channels: NaN (excluded)
        // for a NaN channel, 0 * inf or +inf - inf; +inf (excluded); -inf
        // (counted as V = 0).
        var bad = false;
        var pos = false;
        var neg = false;
        for (var ch = 0u; ch < 3u; ch++) {
            let b = bitcast<u32>(c[ch]) & 0x7fffffffu;
            if (b > 0x7f800000u) {
                bad = true;
            } else if (b == 0x7f800000u) {
                if (ws[ch] == 0.0) {
                    bad = true;
                } else if ((ws[ch] > 0.0) == (c[ch] > 0.0)) {
                    pos = true;
                } else {
                    neg = true;
                }
            }
        }
        if (!bad && !pos) {
            var h = 0.0;
            if (!neg) {
                h = max(dot(ws, c * 0.5), 0.0);
            }
            n += 1u;
            sum += 0.6931472 + log(0.5 * delta + h);
            // h = V / 2: V >= floor as 2h >= floor (exact in f32).
            if (2.0 * h >= params.clip) {
                nv += 1u;
                vsum += 0.6931472 + log(h);
            }
        }
    }
    s_n[t] = n;
    s_v[t] = vec3<f32>(sum, vsum, f32(nv));
    workgroupBarrier();
    for (var s = WG / 2u; s > 0u; s = s / 2u) {
        if (t < s) {
            s_n[t] += s_n[t + s];
            s_v[t] = s_v[t] + s_v[t + s];
        }
        workgroupBarrier();
    }
    if (t == 0u) {
        partials[wg.x] = Partial(s_n[0], u32(s_v[0].z), 0u, 0u, vec4<f32>(0.0), vec4<f32>(s_v[0], 0.0));
    }
}
