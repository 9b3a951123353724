// Luminance statistics of a linear Rec.709 frame, mirroring the CPU
// specification `eyelight_hdr::stats::luminance_stats` (same pixel classes,
// same chunks of 65536 pixels, same histogram bins).
//
// Pass `reduce_chunks`: one workgroup of 256 threads per chunk. Thread t
// visits pixels chunk_start + t + 256 k (k = 0..255) in order, then the 256
// per-thread results are combined by a fixed binary tree. Integer counts and
// the histogram (u32 atomics) are exact in any order; min/max are exact; the
// f32 sum of logarithms has a fixed order, so reruns on one adapter give the
// same bits. Pass `summarize`: one workgroup sums the chunk results in chunk
// order and reads the percentiles off the histogram.
//
// The adapting field (`LuminanceStats::adapting` of the CPU): positive
// normal pixels with y >= params.visibility (f32, as on the CPU) are counted
// (`visible`) and their ln y summed (`sum_ln_visible`), in the same order as
// the log-average's sum.

const CHUNK: u32 = 65536u;
const WG: u32 = 256u;
// Bins: the f32 bit pattern >> 16, minus that of the smallest normal.
const FIRST_BIN: u32 = 128u;
const HIST_BINS: u32 = 32512u;
const BINS_PER_THREAD: u32 = 127u; // HIST_BINS / WG
const MIN_POSITIVE: f32 = 1.17549435e-38;

struct Params {
    pixels: u32,
    chunks: u32,
    n_percentiles: u32,
    visibility: f32,
    // Luminance weights (x, y, z), rounded to f32 as on the CPU; w = δ.
    weights: vec4<f32>,
    // Requested percentiles in [0, 100], up to 8.
    percentiles: array<vec4<f32>, 2>,
}

struct Partial {
    nan: u32,
    inf: u32,
    negative: u32,
    denormal: u32,
    zero: u32,
    out_of_gamut: u32,
    positive: u32,
    visible: u32,
    min_positive: f32,
    max_positive: f32,
    sum_ln: f32,
    sum_ln_visible: f32,
}

struct Summary {
    nan: u32,
    inf: u32,
    negative: u32,
    denormal: u32,
    zero: u32,
    out_of_gamut: u32,
    positive: u32,
    chunks: u32,
    min: f32,
    max: f32,
    min_positive: f32,
    sum_ln: f32,
    percentiles: array<vec4<f32>, 2>,
    visible: u32,
    sum_ln_visible: f32,
    _pad: vec2<u32>,
}

@group(0) @binding(0) var<storage, read> rgb: array<f32>;
@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read_write> partials: array<Partial>;
@group(0) @binding(3) var<storage, read_write> histogram: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> summary: Summary;

var<workgroup> s_count: array<array<u32, 8>, WG>;
var<workgroup> s_min: array<f32, WG>;
var<workgroup> s_max: array<f32, WG>;
var<workgroup> s_sum: array<f32, WG>;
var<workgroup> s_vsum: array<f32, WG>;

fn is_nan_bits(b: u32) -> bool {
    return (b & 0x7fffffffu) > 0x7f800000u;
}

@compute @workgroup_size(256)
fn reduce_chunks(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) t: u32) {
    let start = wg.x * CHUNK;
    let end = min(start + CHUNK, params.pixels);
    let w = params.weights;
    // nan, inf, negative, denormal, zero, out_of_gamut, positive, visible
    var n = array<u32, 8>(0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
    var min_p = bitcast<f32>(0x7f800000u);
    var max_p = -bitcast<f32>(0x7f800000u);
    var sum = 0.0;
    var vsum = 0.0;
    for (var k = 0u; k < CHUNK / WG; k++) {
        let i = start + t + k * WG;
        if (i >= end) {
            break;
        }
        let c = vec3<f32>(rgb[3u * i], rgb[3u * i + 1u], rgb[3u * i + 2u]);
        let y = w.x * c.x + w.y * c.y + w.z * c.z;
        let yb = bitcast<u32>(y);
        let neg_channel = c.x < 0.0 || c.y < 0.0 || c.z < 0.0;
        if (yb >= 0x00800000u && yb < 0x7f800000u) {
            // Positive, normal, finite (the sign bit set would exceed both).
            if (neg_channel) {
                n[5] += 1u;
            }
            n[6] += 1u;
            atomicAdd(&histogram[(yb >> 16u) - FIRST_BIN], 1u);
            min_p = min(min_p, y);
            max_p = max(max_p, y);
            sum += log(w.w + y);
            if (y >= params.visibility) {
                n[7] += 1u;
                vsum += log(y);
            }
        } else if (is_nan_bits(bitcast<u32>(c.x)) || is_nan_bits(bitcast<u32>(c.y))
            || is_nan_bits(bitcast<u32>(c.z))) {
            n[0] += 1u;
        } else if ((yb & 0x7fffffffu) >= 0x7f800000u) {
            // Y infinite or NaN with no NaN channel: an infinite channel.
            n[1] += 1u;
        } else {
            // Finite, below the smallest normal: flushed to 0.
            let negative = (yb & 0x80000000u) != 0u && (yb & 0x7fffffffu) != 0u;
            let denormal = (yb & 0x80000000u) == 0u && yb != 0u;
            if (negative) {
                n[2] += 1u;
            }
            if (denormal) {
                n[3] += 1u;
            }
            if (!negative && neg_channel) {
                n[5] += 1u;
            }
            // Zeros add ln δ each, in f64 on the CPU side (as in the
            // specification), not here.
            n[4] += 1u;
        }
    }
    s_count[t] = n;
    s_min[t] = min_p;
    s_max[t] = max_p;
    s_sum[t] = sum;
    s_vsum[t] = vsum;
    workgroupBarrier();
    for (var s = WG / 2u; s > 0u; s = s / 2u) {
        if (t < s) {
            for (var j = 0u; j < 8u; j++) {
                s_count[t][j] += s_count[t + s][j];
            }
            s_min[t] = min(s_min[t], s_min[t + s]);
            s_max[t] = max(s_max[t], s_max[t + s]);
            s_sum[t] = s_sum[t] + s_sum[t + s];
            s_vsum[t] = s_vsum[t] + s_vsum[t + s];
        }
        workgroupBarrier();
    }
    if (t == 0u) {
        let r = s_count[0];
        partials[wg.x] = Partial(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7],
            s_min[0], s_max[0], s_sum[0], s_vsum[0]);
    }
}

var<workgroup> s_bins: array<u32, WG>;
var<workgroup> s_below: array<u32, WG>;
var<workgroup> s_total: Partial;

@compute @workgroup_size(256)
fn summarize(@builtin(local_invocation_index) t: u32) {
    if (t == 0u) {
        var a = Partial(0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u,
            bitcast<f32>(0x7f800000u), -bitcast<f32>(0x7f800000u), 0.0, 0.0);
        for (var c = 0u; c < params.chunks; c++) {
            let p = partials[c];
            a.nan += p.nan;
            a.inf += p.inf;
            a.negative += p.negative;
            a.denormal += p.denormal;
            a.zero += p.zero;
            a.out_of_gamut += p.out_of_gamut;
            a.positive += p.positive;
            a.visible += p.visible;
            a.sum_ln_visible = a.sum_ln_visible + p.sum_ln_visible;
            a.min_positive = min(a.min_positive, p.min_positive);
            a.max_positive = max(a.max_positive, p.max_positive);
            a.sum_ln = a.sum_ln + p.sum_ln;
        }
        s_total = a;
    }
    var own = 0u;
    for (var j = 0u; j < BINS_PER_THREAD; j++) {
        own += atomicLoad(&histogram[t * BINS_PER_THREAD + j]);
    }
    s_bins[t] = own;
    workgroupBarrier();
    if (t == 0u) {
        var below = 0u;
        for (var j = 0u; j < WG; j++) {
            s_below[j] = below;
            below += s_bins[j];
        }
    }
    workgroupBarrier();
    let a = s_total;
    let finite = a.zero + a.positive;
    var lo = 0.0;
    var hi = 0.0;
    if (a.positive > 0u) {
        hi = a.max_positive;
        lo = a.min_positive;
    }
    if (a.zero > 0u) {
        lo = 0.0;
        hi = max(hi, 0.0);
    }
    if (t == 0u) {
        summary.nan = a.nan;
        summary.inf = a.inf;
        summary.negative = a.negative;
        summary.denormal = a.denormal;
        summary.zero = a.zero;
        summary.out_of_gamut = a.out_of_gamut;
        summary.positive = a.positive;
        summary.chunks = params.chunks;
        summary.min = lo;
        summary.max = hi;
        summary.min_positive = select(0.0, a.min_positive, a.positive > 0u);
        summary.sum_ln = a.sum_ln;
        summary.visible = a.visible;
        summary.sum_ln_visible = a.sum_ln_visible;
    }
    for (var i = 0u; i < params.n_percentiles; i++) {
        let p = clamp(params.percentiles[i / 4u][i % 4u], 0.0, 100.0);
        // The value of rank p/100 (n - 1), as on the CPU; special cases first,
        // written by thread 0 before the thread owning the rank's bin.
        let rank = p / 100.0 * f32(finite - 1u);
        let special = finite == 0u || p == 0.0 || p == 100.0 || rank < f32(a.zero)
            || rank >= f32(finite);
        if (t == 0u) {
            var v = hi;
            if (finite == 0u || rank < f32(a.zero)) {
                v = 0.0;
            }
            if (p == 0.0) {
                v = lo;
            }
            summary.percentiles[i / 4u][i % 4u] = v;
        }
        storageBarrier();
        workgroupBarrier();
        let first = f32(a.zero + s_below[t]);
        if (!special && rank >= first && rank < first + f32(s_bins[t])) {
            var below = first;
            for (var j = 0u; j < BINS_PER_THREAD; j++) {
                let b = t * BINS_PER_THREAD + j;
                let c = f32(atomicLoad(&histogram[b]));
                if (c > 0.0 && rank < below + c) {
                    let blo = bitcast<f32>((b + FIRST_BIN) << 16u);
                    let bhi = bitcast<f32>((b + FIRST_BIN + 1u) << 16u);
                    let f = min((rank - below + 0.5) / c, 1.0);
                    summary.percentiles[i / 4u][i % 4u] = clamp(blo + (bhi - blo) * f, lo, hi);
                    break;
                }
                below += c;
            }
        }
        storageBarrier();
        workgroupBarrier();
    }
}
