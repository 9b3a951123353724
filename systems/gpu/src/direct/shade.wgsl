// Deferred direct lighting of Lambertian surfaces by punctual lights, in
// photometric units: a surface of albedo ρ under illuminance E (lux) has
// luminance L = ρ E / π (cd/m²); a point or spot light of intensity I (cd)
// at distance d gives E = I cos θ / d² (inverse-square law, Lambert's
// cosine law); a directional light of illuminance E⊥ gives E = E⊥ cos θ.
// Spot cones and the range cut-off follow the glTF KHR_lights_punctual
// specification (2018): angular factor ((cos α − cos θo)/(cos θi − cos θo))²
// clamped to [0, 1]; range window clamp(1 − (d/r)⁴, 0, 1). Emission (cd/m²)
// is added; shadows come from shadow maps (see `visibility`). Output: linear Rec.709 RGB in cd/m², pixel i channel c at
// 3 i + c (the CPU image layout), 0 where no surface is.

struct View {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    size: vec4<u32>,
    // RGB sky luminance (cd/m²) where no surface is; w = 1: also write each
    // pixel's irradiance before albedo to `irradiance` (white balance asked
    // for it), 0: do not.
    sky: vec4<f32>,
}

struct Material {
    albedo: vec3<f32>,
    texture: u32,
    emission: vec4<f32>,
}

struct Light {
    position: vec3<f32>,
    kind: u32,
    direction: vec3<f32>,
    range: f32,
    intensity: vec3<f32>,
    cos_outer: f32,
    cos_inner: f32,
    shadow_layer: u32,
    inside_object: u32,
    _pad1: f32,
}

// Per shadow layer: x = world size of a texel (directional) or of a texel
// per metre of distance (spot, point); y = 1 for a perspective view; z =
// the map's size in texels.
struct ShadowParams {
    texel: f32,
    perspective: f32,
    size: f32,
    skip_object: u32,
    // The layer to look in when a point falls outside this map (the next,
    // wider cascade of a directional light), or NO_SHADOW.
    next: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

const NO_SHADOW: u32 = 0xffffffffu;

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var<storage, read> lights: array<Light>;
@group(0) @binding(3) var g_depth: texture_depth_2d;
@group(0) @binding(4) var g_normal: texture_2d<f32>;
@group(0) @binding(5) var g_albedo: texture_2d<f32>;
@group(0) @binding(6) var g_material: texture_2d<u32>;
@group(0) @binding(7) var<storage, read_write> hdr: array<f32>;
@group(0) @binding(8) var shadow_map: texture_depth_2d_array;
@group(0) @binding(9) var<storage, read> shadow_views: array<mat4x4<f32>>;
@group(0) @binding(10) var<storage, read> shadow_params: array<ShadowParams>;
// The direct irradiance E (lx, RGB) per pixel, 3 f32 at 3 i (0 where no
// surface is), written only when view.sky.w = 1; the LPV composition adds
// the indirect irradiance to it.
@group(0) @binding(11) var<storage, read_write> irradiance: array<f32>;
// eye_direct's output: the direct illuminance at the eye (xyz, lx).
@group(0) @binding(12) var<storage, read_write> eye_out: array<vec4<f32>>;

// Fraction of light `l` reaching `p` (normal `n`) by its shadow map: 3×3
// percentage-closer filtering (Reeves, Salesin & Cook 1987) of depth
// comparisons, the position pushed 1.5 texels along the normal against
// self-shadowing ("normal offset"). A point light's cube face is the major
// axis of p − light; a directional light's cascade the finest that holds p.
// Outside the map's frustum: lit.
fn visibility(l: Light, p: vec3<f32>, n: vec3<f32>) -> f32 {
    if (l.shadow_layer == NO_SHADOW) {
        return 1.0;
    }
    var layer = l.shadow_layer;
    if (l.kind == 0u) {
        let d = p - l.position;
        let a = abs(d);
        if (a.x >= a.y && a.x >= a.z) {
            layer += select(1u, 0u, d.x > 0.0);
        } else if (a.y >= a.z) {
            layer += select(3u, 2u, d.y > 0.0);
        } else {
            layer += select(5u, 4u, d.z > 0.0);
        }
    }
    // A directional light's cascades, finest first: the first whose map
    // holds the point with the filter's margin; past the last, lit.
    var sp = shadow_params[layer];
    var ndc = vec3<f32>(0.0);
    var uv = vec2<f32>(0.0);
    loop {
        var scale = 1.0;
        if (sp.perspective > 0.5) {
            scale = length(p - l.position);
        }
        let q = shadow_views[layer] * vec4<f32>(p + n * (1.5 * sp.texel * scale), 1.0);
        if (q.w <= 0.0) {
            return 1.0;
        }
        ndc = q.xyz / q.w;
        uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
        let m = 2.0 / sp.size;
        let inside = all(uv >= vec2<f32>(m)) && all(uv <= vec2<f32>(1.0 - m)) && ndc.z <= 1.0;
        if (inside || sp.next == NO_SHADOW) {
            break;
        }
        layer = sp.next;
        sp = shadow_params[layer];
    }
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0) {
        return 1.0;
    }
    let size = i32(sp.size);
    let c = vec2<i32>(floor(uv * sp.size));
    var lit = 0.0;
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let t = clamp(c + vec2<i32>(dx, dy), vec2<i32>(0), vec2<i32>(size - 1));
            let stored = textureLoad(shadow_map, t, i32(layer), 0);
            lit += select(0.0, 1.0, ndc.z <= stored);
        }
    }
    return lit / 9.0;
}

// Illuminance (lux, RGB) at `p` with normal `n` from light `l`.
fn illuminance(l: Light, p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    if (l.kind == 2u) {
        return l.intensity * max(dot(n, -l.direction), 0.0);
    }
    let to_light = l.position - p;
    let d2 = dot(to_light, to_light);
    let wi = to_light * inverseSqrt(d2);
    var e = l.intensity * (max(dot(n, wi), 0.0) / d2);
    if (l.kind == 1u) {
        let cd = dot(l.direction, -wi);
        let t = clamp((cd - l.cos_outer) / max(l.cos_inner - l.cos_outer, 1e-4), 0.0, 1.0);
        e *= t * t;
    }
    if (l.range > 0.0) {
        let q = d2 / (l.range * l.range);
        e *= clamp(1.0 - q * q, 0.0, 1.0);
    }
    return e;
}

@compute @workgroup_size(8, 8, 1)
fn shade(@builtin(global_invocation_id) id: vec3<u32>) {
    let w = view.size.x;
    let h = view.size.y;
    if (id.x >= w || id.y >= h) {
        return;
    }
    let px = vec2<i32>(id.xy);
    let i = id.y * w + id.x;
    let m = textureLoad(g_material, px, 0).x;
    var out = view.sky.rgb;
    var irr = vec3<f32>(0.0);
    if (m > 0u) {
        let depth = textureLoad(g_depth, px, 0);
        // position.wgsl: from the depth along the ray, no matrix inverse.
        let p = gbuffer_point(
            view.eye, view.forward, view.right.xyz, view.up.xyz, view.size.xy, id.xy, depth,
        ).p;
        let n = normalize(textureLoad(g_normal, px, 0).xyz);
        let albedo = textureLoad(g_albedo, px, 0).rgb;
        var e = vec3<f32>(0.0);
        for (var k = 0u; k < view.size.z; k++) {
            let l = lights[k];
            let ek = illuminance(l, p, n);
            if (any(ek > vec3<f32>(0.0))) {
                e += ek * visibility(l, p, n);
            }
        }
        out = albedo * e / PI + materials[m - 1u].emission.rgb;
        irr = e;
    }
    if (view.sky.w > 0.5) {
        irradiance[3u * i] = irr.r;
        irradiance[3u * i + 1u] = irr.g;
        irradiance[3u * i + 2u] = irr.b;
    }
    hdr[3u * i] = out.r;
    hdr[3u * i + 1u] = out.g;
    hdr[3u * i + 2u] = out.b;
}

// The direct illuminance at the eye over the hemisphere around the view
// direction (lx, RGB): Σ_lights E(eye, n = forward) · visibility, the
// shading's own `illuminance` (I cos θ / d², θ from the view direction, zero
// behind; spot cone and range window) and shadow-map `visibility` (its
// normal offset along the view direction) — the punctual part of the
// eye-centred estimate of Gruson, Ribardière & Cozot (Pacific Graphics
// 2013). One invocation; lights summed in table order.
@compute @workgroup_size(1, 1, 1)
fn eye_direct() {
    let p = view.eye.xyz;
    let n = view.forward.xyz;
    var e = vec3<f32>(0.0);
    for (var k = 0u; k < view.size.z; k++) {
        let l = lights[k];
        let ek = illuminance(l, p, n);
        if (any(ek > vec3<f32>(0.0))) {
            e += ek * visibility(l, p, n);
        }
    }
    eye_out[0] = vec4<f32>(e, 1.0);
}
