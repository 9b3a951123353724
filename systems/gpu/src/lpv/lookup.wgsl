// The indirect lookup from the propagated cascades, the mirror of `eyelight_lpv::lookup` (the
// CPU specification): trilinear interpolation of each cascade's SH between the eight nearest
// cell centres (clamped to the edge, corners in the order x fastest, then y, then z), the
// irradiance E(n) = max(0, a · cosLobe(−n)) / s² per colour, dampening of light that bleeds
// through thin geometry (E · min(1, I_in(p + ½ s n) / I_in(p − ½ s n))), and the sum over
// cascades weighted by each cascade's fade at its border (Kaplanyan & Dachsbacher, I3D 2010,
// §5.4 and §6). The composition adds the reflected luminance of a Lambertian surface,
// L = ρ E / π (cd/m² for E in lx), to the direct frame.

struct Grid {
    // x: N, y: cascades, z: 1 to dampen, w: point count (lookup_points) or 0.
    info: vec4<u32>,
    // x: blend cells; yzw: the camera the cascades were snapped around (m, unsnapped).
    blend: vec4<f32>,
    // Per cascade: origin cell xyz (as f32), cell size (m).
    cascades: array<vec4<f32>, 8>,
    // x: bit k set = cascade k holds light (an empty one adds exactly 0 and is not sampled).
    // y: 1 = weight every cascade's corners by their visibility through `gv0`.
    lit: vec4<u32>,
}

struct View {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    size: vec4<u32>,
    // RGB sky luminance; w = 1: add each pixel's indirect irradiance to
    // `surface_e` (white balance asked for it).
    sky: vec4<f32>,
}

const SH_C0: f32 = 0.2820948;
const SH_C1: f32 = 0.48860252;
const COSINE_LOBE_C0: f32 = 0.88622695;
const COSINE_LOBE_C1: f32 = 1.0233267;
const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> grid: Grid;
// Every cascade's accumulated light volume, packed (the last step of `propagate.wgsl`): the SH of colour c of cell
// `cell` of cascade k at 3 · (k · N³ + cell) + c.
@group(0) @binding(1) var<storage, read> volumes: array<vec4<f32>>;
// lookup_points: (p, 0), (n, 0) per point; out: 3 f32 per point.
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;
// compose: the camera view and G-buffer; the direct frame (added to) and the indirect term.
@group(0) @binding(4) var<uniform> view: View;
@group(0) @binding(5) var g_depth: texture_depth_2d;
@group(0) @binding(6) var g_normal: texture_2d<f32>;
@group(0) @binding(7) var g_albedo: texture_2d<f32>;
@group(0) @binding(8) var g_material: texture_2d<u32>;
@group(0) @binding(9) var<storage, read_write> hdr: array<f32>;
@group(0) @binding(10) var<storage, read_write> indirect: array<f32>;
// The irradiance before albedo per pixel (3 f32 at 3 i, lx): the shading's
// direct E, to which compose adds the indirect E when view.sky.w = 1.
@group(0) @binding(11) var<storage, read_write> surface_e: array<f32>;
// The finest cascade's geometry volume (coefficient·M³ + (z·M + y)·M + x, M = N + 1, cell
// centred on light-cell corner (x, y, z)): the visibility of the corner cells (below).
@group(0) @binding(12) var<storage, read> gv0: array<f32>;

fn finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn finite3(v: vec3<f32>) -> bool {
    return finite(v.x) && finite(v.y) && finite(v.z);
}

fn grid_coords(k: u32, p: vec3<f32>) -> vec3<f32> {
    let c = grid.cascades[k];
    return p / c.w - c.xyz;
}

// One SH per colour (named, not an array: a run-time index would put it in memory).
struct Sh3 {
    r: vec4<f32>,
    g: vec4<f32>,
    b: vec4<f32>,
}

fn sample(k: u32, p: vec3<f32>) -> Sh3 {
    var o = Sh3(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let n = grid.info.x;
    let u0 = grid_coords(k, p) - 0.5;
    if (!finite3(u0)) {
        return o;
    }
    let hi = f32(n - 1u);
    let u = clamp(u0, vec3<f32>(0.0), vec3<f32>(hi));
    let f0 = floor(u);
    let i0 = min(vec3<u32>(f0), vec3<u32>(max(n, 2u) - 2u));
    let fr = u - vec3<f32>(i0);
    let n3 = n * n * n;
    let base = k * n3;
    for (var corner = 0u; corner < 8u; corner++) {
        let d = vec3<u32>(corner & 1u, (corner >> 1u) & 1u, (corner >> 2u) & 1u);
        var w = 1.0;
        w *= select(1.0 - fr.x, fr.x, d.x == 1u);
        w *= select(1.0 - fr.y, fr.y, d.y == 1u);
        w *= select(1.0 - fr.z, fr.z, d.z == 1u);
        let cell3 = min(i0 + d, vec3<u32>(n - 1u));
        let cell = (cell3.z * n + cell3.y) * n + cell3.x;
        let b = 3u * (base + cell);
        o.r = o.r + volumes[b] * w;
        o.g = o.g + volumes[b + 1u] * w;
        o.b = o.b + volumes[b + 2u] * w;
    }
    return o;
}

// Visibility of a corner cell, the mirror of `eyelight_lpv::visibility::Occluder::transmittance`:
// the product over `steps` evenly spaced samples from a (included) to c (excluded) of
// 1 − clamp(c₀·b₀ + |c₁·b⃗·ω|, 0, 1), with ω = (c − a)/‖c − a‖ and b the finest geometry volume
// trilinear at the sample (GV cells outside the volume count as empty).
fn gv_at(v: vec3<f32>) -> vec4<f32> {
    let m = i32(grid.info.x) + 1;
    let plane = u32(m * m * m);
    let f0 = floor(v);
    let fr = v - f0;
    let i0 = vec3<i32>(f0);
    var b = vec4<f32>(0.0);
    for (var corner = 0u; corner < 8u; corner++) {
        let d = vec3<u32>(corner & 1u, (corner >> 1u) & 1u, (corner >> 2u) & 1u);
        var w = 1.0;
        w *= select(1.0 - fr.x, fr.x, d.x == 1u);
        w *= select(1.0 - fr.y, fr.y, d.y == 1u);
        w *= select(1.0 - fr.z, fr.z, d.z == 1u);
        let c = i0 + vec3<i32>(d);
        if (any(c < vec3<i32>(0)) || any(c >= vec3<i32>(m))) {
            continue;
        }
        let cell = u32((c.z * m + c.y) * m + c.x);
        b += w * vec4<f32>(gv0[cell], gv0[cell + plane], gv0[cell + 2u * plane], gv0[cell + 3u * plane]);
    }
    return b;
}

fn transmittance(a: vec3<f32>, c: vec3<f32>, steps: u32) -> f32 {
    let va = grid_coords(0u, a);
    let d = grid_coords(0u, c) - va;
    let w = c - a;
    let len = length(w);
    if (!(finite3(va) && finite3(d) && len > 0.0 && finite(len))) {
        return 1.0;
    }
    let dir = w / len;
    let y = vec4<f32>(SH_C0, -SH_C1 * dir.y, SH_C1 * dir.z, -SH_C1 * dir.x);
    let mf = f32(grid.info.x);
    var t = 1.0;
    for (var i = 0u; i < steps; i++) {
        let v = va + d * (f32(i) / f32(steps));
        if (!(min(min(v.x, v.y), v.z) > -1.0 && max(max(v.x, v.y), v.z) < mf + 1.0)) {
            continue;
        }
        let b = gv_at(v);
        let l1 = b.y * y.y + b.z * y.z + b.w * y.w;
        t *= 1.0 - clamp(b.x * y.x + abs(l1), 0.0, 1.0);
    }
    return t;
}

// `sample` with each corner's weight times its visibility from `start`, 1 − w₀(p)·(1 − T)
// (not renormalised): `eyelight_lpv::sample_visible`.
fn sample_visible(k: u32, p: vec3<f32>, start: vec3<f32>) -> Sh3 {
    var o = Sh3(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let n = grid.info.x;
    let u0 = grid_coords(k, p) - 0.5;
    if (!finite3(u0)) {
        return o;
    }
    let hi = f32(n - 1u);
    let u = clamp(u0, vec3<f32>(0.0), vec3<f32>(hi));
    let f0 = floor(u);
    let i0 = min(vec3<u32>(f0), vec3<u32>(max(n, 2u) - 2u));
    let fr = u - vec3<f32>(i0);
    let base = k * n * n * n;
    let c = grid.cascades[k];
    // `Occluder::samples`: K = 2·s_k/s₀ + 1.
    let steps = u32(2.0 * (c.w / grid.cascades[0].w)) + 1u;
    // The test fades out with the finest cascade (whose geometry volume ends at its border).
    let fade = weight(0u, p);
    for (var corner = 0u; corner < 8u; corner++) {
        let d = vec3<u32>(corner & 1u, (corner >> 1u) & 1u, (corner >> 2u) & 1u);
        var w = 1.0;
        w *= select(1.0 - fr.x, fr.x, d.x == 1u);
        w *= select(1.0 - fr.y, fr.y, d.y == 1u);
        w *= select(1.0 - fr.z, fr.z, d.z == 1u);
        let cell3 = min(i0 + d, vec3<u32>(n - 1u));
        let centre = (c.xyz + vec3<f32>(cell3) + 0.5) * c.w;
        w *= 1.0 - fade * (1.0 - transmittance(start, centre, steps));
        let cell = (cell3.z * n + cell3.y) * n + cell3.x;
        let b = 3u * (base + cell);
        o.r = o.r + volumes[b] * w;
        o.g = o.g + volumes[b + 1u] * w;
        o.b = o.b + volumes[b + 2u] * w;
    }
    return o;
}

fn sh_dot(a: vec4<f32>, b: vec4<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}

fn incoming(k: u32, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let m = -n;
    let y = vec4<f32>(SH_C0, -SH_C1 * m.y, SH_C1 * m.z, -SH_C1 * m.x);
    let a = sample(k, p);
    var s = 0.0;
    s += max(sh_dot(a.r, y), 0.0);
    s += max(sh_dot(a.g, y), 0.0);
    s += max(sh_dot(a.b, y), 0.0);
    return s;
}

// `Cascade::weight`: 1 within N/2 − 3/2 − b cells (‖p − camera‖∞) of the camera, falling
// linearly to 0 over the next b cells.
fn weight(k: u32, p: vec3<f32>) -> f32 {
    if (!finite3(p)) {
        return 0.0;
    }
    let q = abs(p - grid.blend.yzw);
    let d = max(max(q.x, q.y), q.z) / grid.cascades[k].w;
    if (!finite(d)) {
        return 0.0;
    }
    let b = grid.blend.x;
    let inner = f32(grid.info.x) / 2.0 - 1.5 - b;
    if (b <= 0.0) {
        return select(0.0, 1.0, d <= inner);
    }
    return clamp((inner + b - d) / b, 0.0, 1.0);
}

// The irradiance of cascade k at p with unit normal n from its interpolated SH `a`, lx,
// dampened when asked (not weighted).
fn cascade_e(k: u32, p: vec3<f32>, n: vec3<f32>, a: Sh3) -> vec3<f32> {
    let m = -n;
    let lobe = vec4<f32>(COSINE_LOBE_C0, -COSINE_LOBE_C1 * m.y, COSINE_LOBE_C1 * m.z, -COSINE_LOBE_C1 * m.x);
    let s = grid.cascades[k].w;
    let inv_area = 1.0 / (s * s);
    var damp = 1.0;
    if (grid.info.z == 1u) {
        let h = n * (0.5 * s);
        let front = incoming(k, p + h, n);
        let back = incoming(k, p - h, n);
        if (back > front) {
            damp = front / back;
        }
    }
    return vec3<f32>(
        max(sh_dot(a.r, lobe), 0.0),
        max(sh_dot(a.g, lobe), 0.0),
        max(sh_dot(a.b, lobe), 0.0),
    ) * inv_area * damp;
}

// Indirect irradiance per colour at p with unit normal n, lx; every cascade looked up with the
// visibility of its corners from p + ½ s₀ n (`Occluder::start`) when grid.lit.y = 1.
fn irradiance(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var e = vec3<f32>(0.0);
    let start = p + n * (0.5 * grid.cascades[0].w);
    for (var k = 0u; k < grid.info.y; k++) {
        if (((grid.lit.x >> k) & 1u) == 0u) {
            continue;
        }
        let w = weight(k, p);
        if (w == 0.0) {
            continue;
        }
        var a: Sh3;
        if (grid.lit.y == 1u) {
            a = sample_visible(k, p, start);
        } else {
            a = sample(k, p);
        }
        e += w * cascade_e(k, p, n, a);
    }
    return e;
}

// `irradiance` without the visibility of the corner cells (the eye's estimate, whose CPU
// specification `eye_irradiance` has no geometry volume).
fn irradiance_plain(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    var e = vec3<f32>(0.0);
    for (var k = 0u; k < grid.info.y; k++) {
        if (((grid.lit.x >> k) & 1u) == 0u) {
            continue;
        }
        let w = weight(k, p);
        if (w == 0.0) {
            continue;
        }
        e += w * cascade_e(k, p, n, sample(k, p));
    }
    return e;
}

@compute @workgroup_size(64, 1, 1)
fn lookup_points(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= grid.info.w) {
        return;
    }
    let e = irradiance(points[2u * id.x].xyz, points[2u * id.x + 1u].xyz);
    out[3u * id.x] = e.r;
    out[3u * id.x + 1u] = e.g;
    out[3u * id.x + 2u] = e.b;
}

// Pixel `px`'s indirect radiance `albedo·E/π` from its irradiance `e` (black where `lit` is
// false: no surface) into `indirect` and added to `hdr`; the irradiance added to `surface_e`
// when the frame asks for it (`view.sky.w`).
fn store_indirect(px: vec2<u32>, lit: bool, e: vec3<f32>) {
    let i = px.y * view.size.x + px.x;
    var l = vec3<f32>(0.0);
    if (lit) {
        let albedo = textureLoad(g_albedo, vec2<i32>(px), 0).rgb;
        l = albedo * e / PI;
        if (view.sky.w > 0.5) {
            surface_e[3u * i] += e.r;
            surface_e[3u * i + 1u] += e.g;
            surface_e[3u * i + 2u] += e.b;
        }
    }
    indirect[3u * i] = l.r;
    indirect[3u * i + 1u] = l.g;
    indirect[3u * i + 2u] = l.b;
    hdr[3u * i] += l.r;
    hdr[3u * i + 1u] += l.g;
    hdr[3u * i + 2u] += l.b;
}

@compute @workgroup_size(8, 8, 1)
fn compose(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= view.size.x || id.y >= view.size.y) {
        return;
    }
    let s = surface(id.xy);
    var e = vec3<f32>(0.0);
    if (s.p.w > 0.0) {
        e = irradiance(s.p.xyz, s.n);
    }
    store_indirect(id.xy, s.p.w > 0.0, e);
}

// The indirect irradiance at the eye over the hemisphere around the view
// direction (lx, RGB): the surfaces' own lookup (cascade blend, dampening)
// at p = the eye position for a surface whose normal is the view direction,
// the LPV form of the eye-centred estimate of Gruson, Ribardière & Cozot
// (Pacific Graphics 2013); the mirror of `eyelight_lpv::eye_irradiance`.
@compute @workgroup_size(1, 1, 1)
fn eye_lpv() {
    let e = irradiance_plain(view.eye.xyz, view.forward.xyz);
    out[0] = e.r;
    out[1] = e.g;
    out[2] = e.b;
}

// The lookup at half resolution with a depth- and normal-aware upsample (joint bilateral
// upsampling, Kopf, Cohen, Lischinski & Uyttendaele, SIGGRAPH 2007, with the G-buffer as the
// guide): `lookup_half` evaluates E at the pixels (2i, 2j) only; `compose_half` gives every
// other pixel the bilinear mean of its two or four nearest evaluated neighbours, each weighted
// by whether it lies on the pixel's surface — its normal within `HALF_NORMAL` (cosine) of the
// pixel's and its point within `HALF_PLANE` of the finest cell size from the pixel's tangent
// plane — and evaluates E itself where no neighbour qualifies (edges, thin objects). An
// evaluated pixel keeps its own E: the same bits as the full-resolution composition there.
@group(1) @binding(0) var half_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(1) var half_in: texture_2d<f32>;

const HALF_NORMAL: f32 = 0.95;
const HALF_PLANE: f32 = 0.25;

// Pixel `px`'s world point and unit normal, or w = 0 where it holds no surface.
struct Surface {
    p: vec4<f32>,
    n: vec3<f32>,
}

fn surface(px: vec2<u32>) -> Surface {
    let q = vec2<i32>(px);
    if textureLoad(g_material, q, 0).x == 0u {
        return Surface(vec4<f32>(0.0), vec3<f32>(0.0));
    }
    let depth = textureLoad(g_depth, q, 0);
    let p = gbuffer_point(
        view.eye, view.forward, view.right.xyz, view.up.xyz, view.size.xy, px, depth,
    ).p;
    return Surface(vec4<f32>(p, 1.0), normalize(textureLoad(g_normal, q, 0).xyz));
}

@compute @workgroup_size(8, 8, 1)
fn lookup_half(@builtin(global_invocation_id) id: vec3<u32>) {
    let px = 2u * id.xy;
    if (px.x >= view.size.x || px.y >= view.size.y) {
        return;
    }
    let s = surface(px);
    var e = vec3<f32>(0.0);
    if (s.p.w > 0.0) {
        e = irradiance(s.p.xyz, s.n);
    }
    textureStore(half_out, vec2<i32>(id.xy), vec4<f32>(e, 1.0));
}

// The weight of evaluated pixel `(2i, 2j)` = `c` for the pixel at surface `s`: 1 on the same
// surface, 0 off it.
fn half_weight(s: Surface, c: vec2<u32>) -> f32 {
    let o = surface(2u * c);
    if (o.p.w == 0.0) {
        return 0.0;
    }
    let plane = abs(dot(s.n, o.p.xyz - s.p.xyz));
    let on = dot(s.n, o.n) >= HALF_NORMAL && plane <= HALF_PLANE * grid.cascades[0].w;
    return select(0.0, 1.0, on);
}

@compute @workgroup_size(8, 8, 1)
fn compose_half(@builtin(global_invocation_id) id: vec3<u32>) {
    let w = view.size.x;
    let h = view.size.y;
    if (id.x >= w || id.y >= h) {
        return;
    }
    let s = surface(id.xy);
    var e = vec3<f32>(0.0);
    if (s.p.w > 0.0) {
        let c0 = id.xy / 2u;
        let odd = id.xy % 2u;
        if (odd.x == 0u && odd.y == 0u) {
            e = textureLoad(half_in, vec2<i32>(c0), 0).rgb;
        } else {
            // The evaluated neighbours: (2i, 2j) below and (2i + 2, 2j + 2) above on the odd
            // axes, each at half a step (bilinear weight ½ per odd axis).
            let last = (view.size.xy - 1u) / 2u;
            let c1 = min(c0 + odd, last);
            var sum = vec3<f32>(0.0);
            var total = 0.0;
            for (var k = 0u; k < 4u; k++) {
                let pick = vec2<u32>(k & 1u, k >> 1u);
                if (any(pick > odd)) {
                    continue;
                }
                let c = select(c0, c1, pick == vec2<u32>(1u));
                let wk = half_weight(s, c);
                sum += wk * textureLoad(half_in, vec2<i32>(c), 0).rgb;
                total += wk;
            }
            if (total > 0.0) {
                e = sum / total;
            } else {
                e = irradiance(s.p.xyz, s.n);
            }
        }
    }
    store_indirect(id.xy, s.p.w > 0.0, e);
}
