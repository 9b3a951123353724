// Tone mapping of a linear Rec.709 frame, mirroring `eyelight_tonemap`
// (the CPU specification; see tonemap.rs for what is tabulated where).
//
// `map`: one display pixel per work pixel, by operator mode:
//   0 naka-rushton: the gain L_d / L_w from the CPU operator's own
//     per-frame table (eyelight_tonemap::lut nodes), 6 reinhard: its gain
//     with the CPU's scale and white, 7 no positive pixel (all black); then
//     colour by C_d = L_d (C_w / L_w)^s and the gamut rule
//     (eyelight_tonemap::color); 8 mesopic: the CPU operator's three
//     per-frame tables (cone, rod, display), exact functions outside them;
//   9 pattanaik: likewise, with its appearance map and receptor colour;
//   10 reinhard-local, durand: L_d from the operator's own passes
//     (`local`, local/*.wgsl), then the colour as for 6;
//   11 ledda: L_d and the cone share from its passes, the receptor colour;
//   12 photographic: Reinhard's curve on the cone and rod scales of the
//     adaptation state, mesopic blend, rods achromatic (eyelight_tonemap::
//     photographic, the CPU's f32 expressions);
//   1 Hable, 2 ACES (Hill), 3 ACES (Narkowicz), 4 AgX, 5 PBR Neutral: the
//     published RGB curves with the constants the CPU computed this frame
//     (eyelight_tonemap::curves::map_rgb's hard-input rules);
// then the display encoding (0 linear, 1 sRGB, IEC 61966-2-1).

const MIN_NORMAL_BITS: u32 = 0x00800000u;
const INF_BITS: u32 = 0x7f800000u;
const X_MAX: f32 = 1e6;
const SHIFT: u32 = 16u; // 23 - SEGMENT_BITS (7)
const MASK: u32 = 0xffffu;

struct Map {
    pixels: u32,
    mode: u32,
    gamut: u32,
    encoding: u32,
    saturation: f32,
    k: f32,
    lut_base: u32,
    lut_len: u32,
    // Luminance weights (x, y, z).
    weights: vec4<f32>,
    m_in: array<vec4<f32>, 3>,
    m_out: array<vec4<f32>, 3>,
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
    c3: vec4<f32>,
    // Mesopic tables: (base bits, offset, length, -) of cone, rod, display.
    tables: array<vec4<u32>, 3>,
}

@group(0) @binding(0) var<storage, read> inp: array<f32>;
@group(0) @binding(1) var<uniform> mp: Map;
@group(0) @binding(2) var<storage, read_write> outp: array<f32>;
@group(0) @binding(3) var<storage, read> lut: array<f32>;
// A local operator's (L_d, cone share) per pixel (modes 10, 11).
@group(0) @binding(4) var<storage, read> local: array<vec2<f32>>;

fn finite(v: f32) -> bool {
    return (bitcast<u32>(v) & 0x7fffffffu) < INF_BITS;
}

fn normal_positive(v: f32) -> bool {
    let b = bitcast<u32>(v);
    return b >= MIN_NORMAL_BITS && b < INF_BITS;
}

fn unit(v: f32) -> f32 {
    // [0, 1] with NaN -> 0, as the CPU's clamp01 / unit.
    if (!finite(v) && !(v > 0.0)) {
        return 0.0;
    }
    if (v > 1.0) {
        return 1.0;
    }
    if (v > 0.0) {
        return v;
    }
    return 0.0;
}

fn lut_eval(x: f32) -> f32 {
    let off = bitcast<u32>(x) - mp.lut_base;
    let i = off >> SHIFT;
    if (bitcast<u32>(x) < mp.lut_base) {
        return lut[0];
    }
    if (i + 1u >= mp.lut_len) {
        return lut[mp.lut_len - 1u];
    }
    let a = lut[i];
    let b = lut[i + 1u];
    let t = f32(off & MASK) * (1.0 / 65536.0);
    return a + t * (b - a);
}

// A mesopic table (eyelight_tonemap::lut): (value, 1) inside it, (0, 0)
// outside (the caller evaluates the exact function, as the CPU does).
fn table(x: f32, t: vec4<u32>) -> vec2<f32> {
    let bits = bitcast<u32>(x);
    let off = bits - t.x;
    let i = off >> SHIFT;
    if (bits < t.x || t.z < 2u || i + 1u >= t.z) {
        return vec2<f32>(0.0, 0.0);
    }
    let a = lut[t.y + i];
    let b = lut[t.y + i + 1u];
    let f = f32(off & MASK) * (1.0 / 65536.0);
    return vec2<f32>(a + f * (b - a), 1.0);
}

fn naka_rushton(i: f32, sigma: f32, n: f32) -> f32 {
    if (!(i > 0.0)) {
        return 0.0;
    }
    return 1.0 / (1.0 + pow(sigma / i, n));
}

const V_MAX: f32 = 0.99999994;

fn mesopic_op(c: vec3<f32>) -> vec3<f32> {
    let w = mp.weights;
    let y = w.x * c.x + w.y * c.y + w.z * c.z;
    if (!normal_positive(y)) {
        return vec3<f32>(0.0);
    }
    let ws = mp.c3;
    let vs = max(ws.x * c.x + ws.y * c.y + ws.z * c.z, 0.0);
    let mes = mp.c0.z;
    let rod_w = mp.c0.w;
    var tc = table(y, mp.tables[0]);
    if (tc.y == 0.0) {
        tc.x = mes * naka_rushton(y, mp.c0.x, mp.c0.y);
    }
    var tr = table(vs, mp.tables[1]);
    if (tr.y == 0.0) {
        tr.x = rod_w * naka_rushton(vs, mp.c1.x, mp.c1.y);
    }
    let v = clamp(tc.x + tr.x, 0.0, V_MAX);
    let u = v / (1.0 - v);
    var td = table(u, mp.tables[2]);
    if (td.y == 0.0) {
        td.x = mp.c1.z * pow(u, mp.c1.w);
    }
    let ld = min(td.x, 1.0);
    if (!(ld > 0.0)) {
        return vec3<f32>(0.0);
    }
    // The cone colour, C_d = L_d (C_w / Y)^s without the gamut rule, mixed
    // with the rod grey in the tint of Cao et al. (eyelight_tonemap::mesopic).
    let inv = 1.0 / y;
    var cc: vec3<f32>;
    if (mp.saturation == 1.0) {
        cc = vec3<f32>(ld * c.x * inv, ld * c.y * inv, ld * c.z * inv);
    } else {
        let s = mp.saturation;
        cc = ld * vec3<f32>(spow(c.x * inv, s), spow(c.y * inv, s), spow(c.z * inv, s));
    }
    let gray = ld * rod_w;
    let mixed = mes * cc + gray * mp.c2.xyz;
    if (!(finite(mixed.x) && finite(mixed.y) && finite(mixed.z))) {
        return vec3<f32>(unit(ld));
    }
    // The CPU's map_pixels clamps every channel to [0, 1], any gamut rule.
    let o = into_gamut(mixed, ld);
    return vec3<f32>(unit(o.x), unit(o.y), unit(o.z));
}

// Reinhard's curve x (1 + x / x_w^2) / (1 + x) in [0, 1]: 0 for NaN, 1 for
// x >= 1e18 (eyelight_tonemap::photographic::curve).
fn photographic_curve(x: f32, iw2: f32) -> f32 {
    if (!(x == x)) {
        return 0.0;
    }
    if (x >= 1e18) {
        return 1.0;
    }
    return clamp(x * (1.0 + x * iw2) / (1.0 + x), 0.0, 1.0);
}

// c0 = (a / L_a,c, a / L_a,r, 1 / x_w^2, mes), c1 = (rod tint, 1 - mes),
// c3 = scotopic weights.
fn photographic_op(c: vec3<f32>) -> vec3<f32> {
    let w = mp.weights;
    let y = w.x * c.x + w.y * c.y + w.z * c.z;
    if (!normal_positive(y)) {
        return vec3<f32>(0.0);
    }
    let ws = mp.c3;
    let vs = max(ws.x * c.x + ws.y * c.y + ws.z * c.z, 0.0);
    let mes = mp.c0.w;
    let rod_w = mp.c1.w;
    let iw2 = mp.c0.z;
    let fc = photographic_curve(mp.c0.x * y, iw2);
    var fr = 0.0;
    if (rod_w > 0.0) {
        fr = photographic_curve(mp.c0.y * vs, iw2);
    }
    let ld = min(mes * fc + rod_w * fr, 1.0);
    if (!(ld > 0.0)) {
        return vec3<f32>(0.0);
    }
    // The cone colour, restore_color(c, Y, fc) without a gamut rule.
    var cc = vec3<f32>(0.0);
    if (mes > 0.0 && fc > 0.0) {
        let inv = 1.0 / y;
        if (mp.saturation == 1.0) {
            cc = vec3<f32>(fc * c.x * inv, fc * c.y * inv, fc * c.z * inv);
        } else {
            let s = mp.saturation;
            cc = fc * vec3<f32>(spow(c.x * inv, s), spow(c.y * inv, s), spow(c.z * inv, s));
        }
    }
    let mixed = mes * cc + (fr * rod_w) * mp.c1.xyz;
    if (!(finite(mixed.x) && finite(mixed.y) && finite(mixed.z))) {
        return vec3<f32>(unit(ld));
    }
    let o = into_gamut(mixed, ld);
    return vec3<f32>(unit(o.x), unit(o.y), unit(o.z));
}

fn pattanaik_op(c: vec3<f32>) -> vec3<f32> {
    let w = mp.weights;
    let y = w.x * c.x + w.y * c.y + w.z * c.z;
    if (!normal_positive(y)) {
        return vec3<f32>(0.0);
    }
    let ws = mp.c3;
    let sv = ws.x * c.x + ws.y * c.y + ws.z * c.z;
    var v = 0.0;
    if (sv > 0.0) {
        v = sv;
    }
    let n = mp.c2.w;
    var tc = table(y, mp.tables[0]);
    if (tc.y == 0.0) {
        tc.x = mp.c0.z / (1.0 + pow(mp.c0.x / y, n));
    }
    var tr = table(v, mp.tables[1]);
    if (tr.y == 0.0) {
        tr.x = 0.0;
        if (v > 0.0) {
            tr.x = mp.c0.w / (1.0 + pow(mp.c0.y / v, n));
        }
    }
    let rc = tc.x;
    let ra = rc + tr.x;
    let r = clamp(mp.c1.y * ra + mp.c1.z, 0.0, V_MAX);
    let u = r / (1.0 - r);
    var ti = table(u, mp.tables[2]);
    if (ti.y == 0.0) {
        ti.x = mp.c1.w * pow(u, 1.0 / n);
    }
    var ld = (ti.x - mp.c2.x) * mp.c2.y;
    var cone_share = 1.0;
    if (ra > 0.0) {
        cone_share = rc / ra;
    }
    var sat = 1.0;
    if (mp.c2.z != 0.0) {
        let scene = mp.c1.y * rc * (1.0 - rc * mp.c1.x);
        let display = r * (1.0 - r);
        sat = 0.0;
        if (display > 0.0) {
            sat = clamp(scene / display, 0.0, 1.0);
        }
    }
    // receptor_color: the cone part in colour, the rest grey.
    if (ld > 1.0) {
        ld = 1.0;
    } else if (!(ld > 0.0)) {
        return vec3<f32>(0.0);
    }
    let lc = ld * cone_share;
    var cone = vec3<f32>(0.0);
    if (lc > 0.0) {
        let inv = 1.0 / y;
        let s = mp.saturation * sat;
        if (s == 1.0) {
            cone = vec3<f32>(lc * c.x * inv, lc * c.y * inv, lc * c.z * inv);
        } else {
            cone = lc * vec3<f32>(spow(c.x * inv, s), spow(c.y * inv, s), spow(c.z * inv, s));
        }
    }
    let grey = ld * (1.0 - cone_share);
    return into_gamut(cone + vec3<f32>(grey), ld);
}

fn spow(r: f32, s: f32) -> f32 {
    if (r >= 0.0) {
        return pow(r, s);
    }
    return -pow(-r, s);
}

fn into_gamut(c: vec3<f32>, ld: f32) -> vec3<f32> {
    if (mp.gamut == 2u) {
        return c;
    }
    if (mp.gamut == 1u) {
        return vec3<f32>(unit(c.x), unit(c.y), unit(c.z));
    }
    let g = clamp(ld, 0.0, 1.0);
    if (!(finite(c.x) && finite(c.y) && finite(c.z))) {
        return vec3<f32>(g);
    }
    var t = 1.0;
    for (var j = 0u; j < 3u; j++) {
        let v = c[j];
        if (v > 1.0) {
            t = min(t, (1.0 - g) / (v - g));
        } else if (v < 0.0) {
            t = min(t, g / (g - v));
        }
    }
    if (t >= 1.0) {
        return c;
    }
    t = max(t, 0.0);
    return clamp(vec3<f32>(g) + t * (c - vec3<f32>(g)), vec3<f32>(0.0), vec3<f32>(1.0));
}

// receptor_color (eyelight_tonemap::receptor): the cone share of L_d in
// colour (C / Y)^s, the rest grey, then the gamut rule.
fn receptor_color(c: vec3<f32>, y: f32, ld0: f32, cone_share: f32, s: f32) -> vec3<f32> {
    var ld = ld0;
    if (ld > 1.0) {
        ld = 1.0;
    } else if (!(ld > 0.0)) {
        return vec3<f32>(0.0);
    }
    let lc = ld * cone_share;
    var cone = vec3<f32>(0.0);
    if (lc > 0.0 && normal_positive(y)) {
        let inv = 1.0 / y;
        if (s == 1.0) {
            cone = vec3<f32>(lc * c.x * inv, lc * c.y * inv, lc * c.z * inv);
        } else {
            cone = lc * vec3<f32>(spow(c.x * inv, s), spow(c.y * inv, s), spow(c.z * inv, s));
        }
    }
    let grey = ld * (1.0 - cone_share);
    return into_gamut(cone + vec3<f32>(grey), ld);
}

fn luminance_op(c: vec3<f32>, i: u32) -> vec3<f32> {
    let w = mp.weights;
    let lw = w.x * c.x + w.y * c.y + w.z * c.z;
    if (mp.mode == 11u) {
        if (!normal_positive(lw)) {
            return vec3<f32>(0.0);
        }
        let l = local[i];
        return receptor_color(c, lw, l.x, l.y, mp.saturation);
    }
    if (!normal_positive(lw)) {
        return vec3<f32>(0.0);
    }
    var g = 0.0;
    if (mp.mode == 10u) {
        // L_d comes from the operator's passes (below), not from a gain.
        g = 0.0;
    } else if (mp.mode == 6u) {
        let scale = mp.c0.x;
        if (mp.c0.z != 0.0) {
            let l = scale * lw;
            g = scale * (1.0 + l * mp.c0.y) / (1.0 + l);
        } else {
            g = scale / (1.0 + scale * lw);
        }
    } else if (mp.mode == 7u) {
        return vec3<f32>(0.0);
    } else {
        g = lut_eval(lw);
    }
    var ld = unit(g * lw);
    if (mp.mode == 10u) {
        // Already in [0, 1] (reinhard_local.wgsl, durand.wgsl).
        ld = local[i].x;
    }
    if (!(ld > 0.0)) {
        return vec3<f32>(0.0);
    }
    let inv = 1.0 / lw;
    var o: vec3<f32>;
    if (mp.saturation == 1.0) {
        o = vec3<f32>(ld * c.x * inv, ld * c.y * inv, ld * c.z * inv);
    } else {
        let s = mp.saturation;
        o = ld * vec3<f32>(spow(c.x * inv, s), spow(c.y * inv, s), spow(c.z * inv, s));
    }
    return into_gamut(o, ld);
}

fn apply3(m: array<vec4<f32>, 3>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        m[0].x * v.x + m[0].y * v.y + m[0].z * v.z,
        m[1].x * v.x + m[1].y * v.y + m[1].z * v.z,
        m[2].x * v.x + m[2].y * v.y + m[2].z * v.z);
}

fn hable_f(x: f32) -> f32 {
    // c0 = (scale, a, cb, de), c1 = (b, df, g0, white), c2.x = f(white).
    let a = mp.c0.y;
    return (x * (a * x + mp.c0.z) + mp.c0.w) / (x * (a * x + mp.c1.x) + mp.c1.y) - mp.c1.z;
}

fn hable(x: vec3<f32>) -> vec3<f32> {
    let wt = mp.c1.w;
    return vec3<f32>(hable_f(min(x.x, wt)), hable_f(min(x.y, wt)), hable_f(min(x.z, wt)))
        / mp.c2.x;
}

fn aces_hill_fit(v: f32) -> f32 {
    return (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.432951) + 0.238081);
}

fn aces_narkowicz(x: f32) -> f32 {
    return (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
}

fn agx_channel(c: f32) -> f32 {
    // c0 = (ev_min, ev_max, inv_range), c1 = poly 0..3, c2 = poly 4..6.
    var l = mp.c0.x;
    if (c > 0.0) {
        l = log2(c);
    }
    let e = (clamp(l, mp.c0.x, mp.c0.y) - mp.c0.x) * mp.c0.z;
    let p0 = mp.c1;
    let p1 = mp.c2;
    return p0.x + e * (p0.y + e * (p0.z + e * (p0.w + e * (p1.x + e * (p1.y + e * p1.z)))));
}

fn gamma22(c: f32) -> f32 {
    if (c > 0.0) {
        return pow(c, 2.2);
    }
    return 0.0;
}

fn agx(x: vec3<f32>) -> vec3<f32> {
    let v = apply3(mp.m_in, x);
    let s = vec3<f32>(agx_channel(v.x), agx_channel(v.y), agx_channel(v.z));
    let o = apply3(mp.m_out, s);
    return vec3<f32>(gamma22(o.x), gamma22(o.y), gamma22(o.z));
}

fn pbr_neutral(c0: vec3<f32>) -> vec3<f32> {
    let start = 0.76;
    let d = 0.24;
    let d2 = 0.0576;
    let desat = 0.15;
    let x = min(min(c0.x, c0.y), c0.z);
    var offset = 0.04;
    if (x < 0.08) {
        offset = x - 6.25 * x * x;
    }
    let c = c0 - vec3<f32>(offset);
    let peak = max(max(c.x, c.y), c.z);
    if (peak < start) {
        return c;
    }
    let new_peak = 1.0 - d2 / (peak + d - start);
    let r = new_peak / peak;
    let g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0);
    return c * r * (1.0 - g) + vec3<f32>(new_peak * g);
}

fn channel_in(v: f32, k: f32) -> f32 {
    if (normal_positive(v)) {
        return min(v * k, X_MAX);
    }
    return 0.0;
}

fn rgb_op(c: vec3<f32>) -> vec3<f32> {
    if (!(finite(c.x) && finite(c.y) && finite(c.z))) {
        return vec3<f32>(0.0);
    }
    let k = mp.k;
    let x = vec3<f32>(channel_in(c.x, k), channel_in(c.y, k), channel_in(c.z, k));
    if (x.x == 0.0 && x.y == 0.0 && x.z == 0.0) {
        return vec3<f32>(0.0);
    }
    var o: vec3<f32>;
    switch (mp.mode) {
        case 1u: {
            o = hable(x);
        }
        case 2u: {
            let v = apply3(mp.m_in, x);
            o = apply3(mp.m_out, vec3<f32>(aces_hill_fit(v.x), aces_hill_fit(v.y), aces_hill_fit(v.z)));
        }
        case 3u: {
            o = vec3<f32>(aces_narkowicz(x.x), aces_narkowicz(x.y), aces_narkowicz(x.z));
        }
        case 4u: {
            o = agx(x);
        }
        default: {
            o = pbr_neutral(x);
        }
    }
    return vec3<f32>(unit(o.x), unit(o.y), unit(o.z));
}

fn srgb(v: f32) -> f32 {
    if (v <= 0.0031308) {
        return 12.92 * v;
    }
    return 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

@compute @workgroup_size(256)
fn map(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i >= mp.pixels) {
        return;
    }
    let c = vec3<f32>(inp[3u * i], inp[3u * i + 1u], inp[3u * i + 2u]);
    var o: vec3<f32>;
    if (mp.mode == 8u) {
        o = mesopic_op(c);
    } else if (mp.mode == 9u) {
        o = pattanaik_op(c);
    } else if (mp.mode == 12u) {
        o = photographic_op(c);
    } else if (mp.mode == 0u || mp.mode >= 6u) {
        o = luminance_op(c, i);
    } else {
        o = rgb_op(c);
    }
    if (mp.encoding == 1u) {
        o = vec3<f32>(srgb(o.x), srgb(o.y), srgb(o.z));
    }
    outp[3u * i] = o.x;
    outp[3u * i + 1u] = o.y;
    outp[3u * i + 2u] = o.z;
}
