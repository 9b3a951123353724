// The Ledda-style local rod and cone model (Ledda, Santos & Chalmers 2004
// structure), mirroring eyelight_tonemap::ledda (the CPU specification):
// log images log10(delta + Y) and log10(delta + V) (holes where Y is not
// finite), each bilateral-filtered (bilateral.wgsl), then per pixel
// log10 A_local = offset + gamma F clamped to the adaptation range,
// Naka-Rushton responses of cones and rods, the mesopic blend, the display
// observer's inverse. Output: (L_d, cone share) per pixel for the receptor
// colour of tonemap.wgsl.

const INF_BITS: u32 = 0x7f800000u;
const MIN_NORMAL_BITS: u32 = 0x00800000u;
const LOG10_2: f32 = 0.30102999566;
const LN_10: f32 = 2.30258509299;
const R_MAX: f32 = 0.99999994;

struct Params {
    pixels: u32,
    nan: u32,
    // 1: the filtered maps are read (gamma > 0).
    local_on: u32,
    _pad: u32,
    delta: f32,
    offset_cone: f32,
    offset_rod: f32,
    gamma: f32,
    log_beta_cone: f32,
    log_beta_rod: f32,
    sigma_display: f32,
    inv_white: f32,
    // Receptor exponent n, alpha of sigma = beta A^alpha.
    n: f32,
    alpha: f32,
    // Adaptation range, log10 cd/m^2.
    a_lo: f32,
    a_hi: f32,
    // Mesopic blend, log10 cd/m^2.
    m_lo: f32,
    m_hi: f32,
    _pad1: vec2<f32>,
    // Photopic and scotopic weights.
    wy: vec4<f32>,
    ws: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> work: array<f32>;
@group(0) @binding(1) var<storage, read_write> log_cone: array<f32>;
@group(0) @binding(2) var<storage, read_write> log_rod: array<f32>;
@group(0) @binding(3) var<storage, read> f_cone: array<f32>;
@group(0) @binding(4) var<storage, read> f_rod: array<f32>;
@group(0) @binding(5) var<storage, read_write> outp: array<vec2<f32>>;
@group(0) @binding(6) var<uniform> lp: Params;

fn index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * 256u;
}

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < INF_BITS;
}

fn log10(v: f32) -> f32 {
    return log2(v) * LOG10_2;
}

fn exp10(x: f32) -> f32 {
    return exp(x * LN_10);
}

fn pixel_y(c: vec3<f32>) -> f32 {
    return lp.wy.x * c.x + lp.wy.y * c.y + lp.wy.z * c.z;
}

fn pixel_v(c: vec3<f32>) -> f32 {
    let v = lp.ws.x * c.x + lp.ws.y * c.y + lp.ws.z * c.z;
    if (v > 0.0) {
        return v;
    }
    return 0.0;
}

@compute @workgroup_size(256)
fn log_images(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= lp.pixels) {
        return;
    }
    let c = vec3<f32>(work[3u * i], work[3u * i + 1u], work[3u * i + 2u]);
    let y = pixel_y(c);
    if (finite(y)) {
        log_cone[i] = log10(lp.delta + max(y, 0.0));
        log_rod[i] = log10(lp.delta + pixel_v(c));
    } else {
        log_cone[i] = bitcast<f32>(lp.nan);
        log_rod[i] = bitcast<f32>(lp.nan);
    }
}

fn mesopic_weight(l: f32) -> f32 {
    let t = clamp((l - lp.m_lo) / (lp.m_hi - lp.m_lo), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

@compute @workgroup_size(256)
fn respond(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = index(gid, nwg);
    if (i >= lp.pixels) {
        return;
    }
    let c = vec3<f32>(work[3u * i], work[3u * i + 1u], work[3u * i + 2u]);
    let y = pixel_y(c);
    let b = bitcast<u32>(y);
    if (!(b >= MIN_NORMAL_BITS && b < INF_BITS)) {
        outp[i] = vec2<f32>(0.0, 1.0);
        return;
    }
    let v = pixel_v(c);
    var fc = 0.0;
    var fr = 0.0;
    if (lp.local_on != 0u) {
        fc = f_cone[i];
        fr = f_rod[i];
    }
    let lac = clamp(lp.offset_cone + lp.gamma * fc, lp.a_lo, lp.a_hi);
    let lar = clamp(lp.offset_rod + lp.gamma * fr, lp.a_lo, lp.a_hi);
    let rc = 1.0 / (1.0 + exp10(lp.n * (lp.log_beta_cone + lp.alpha * lac - log10(y))));
    var rr = 0.0;
    if (v > 0.0) {
        rr = 1.0 / (1.0 + exp10(lp.n * (lp.log_beta_rod + lp.alpha * lar - log10(v))));
    }
    let m = mesopic_weight(lac);
    let cone = m * rc;
    let r = clamp(cone + (1.0 - m) * rr, 0.0, R_MAX);
    let ld = lp.sigma_display * pow(r / (1.0 - r), 1.0 / lp.n) * lp.inv_white;
    var share = 1.0;
    if (r > 0.0) {
        share = min(cone / r, 1.0);
    }
    outp[i] = vec2<f32>(ld, share);
}
