// The camera's G-buffer as surfels for the geometry volumes and, for emissive surfaces, as
// virtual point lights: one invocation per block of `step × step` pixels reads the block's
// centre pixel and writes the texel record of `eyelight_lpv::RsmTexel` (position xyz,
// normal xyz, flux rgb, area; 10 f32) at `10 · (y · ⌈W/step⌉ + x)`; a pixel without a surface
// is all zeros (rejected by the injection as a degenerate normal).
//
// Area, m²: the block's footprint perpendicular to the view at view depth z,
// `(2 tx / W)(2 ty / H) · z² · pixels` with tx, ty the tangents of the half fields of view
// (Kaplanyan & Dachsbacher 2010, §5.3; `eyelight_lpv::perspective_texel_area`).
// Flux, lm: an emissive Lambertian surface of luminance Le (cd/m²) emits Φ = π · Le · A over
// its area A; the surface area the block sees is the footprint over |n · v| (clamped at 0.2
// against grazing views). Only materials flagged for injection (emission.w = 1: no punctual
// light stands in for them) emit; others have zero flux.

struct View {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    size: vec4<u32>,
}

struct Material {
    albedo: vec3<f32>,
    texture: u32,
    emission: vec4<f32>,
}

// x: step (pixels per block side), y, z: blocks per row and column.
struct Params {
    info: vec4<u32>,
}

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> params: Params;
@group(0) @binding(2) var<storage, read> materials: array<Material>;
@group(0) @binding(3) var g_depth: texture_depth_2d;
@group(0) @binding(4) var g_normal: texture_2d<f32>;
@group(0) @binding(5) var g_material: texture_2d<u32>;
@group(0) @binding(6) var<storage, read_write> texels: array<f32>;

@compute @workgroup_size(8, 8, 1)
fn camera_surfels(@builtin(global_invocation_id) id: vec3<u32>) {
    let step = params.info.x;
    let bw = params.info.y;
    let bh = params.info.z;
    if (id.x >= bw || id.y >= bh) {
        return;
    }
    let w = view.size.x;
    let h = view.size.y;
    let base = 10u * (id.y * bw + id.x);
    let x0 = id.x * step;
    let y0 = id.y * step;
    let nx = min(step, w - x0);
    let ny = min(step, h - y0);
    let px = vec2<i32>(vec2<u32>(x0 + nx / 2u, y0 + ny / 2u));
    let m = textureLoad(g_material, px, 0).x;
    if (m == 0u) {
        for (var k = 0u; k < 10u; k++) {
            texels[base + k] = 0.0;
        }
        return;
    }
    let depth = textureLoad(g_depth, px, 0);
    // direct/position.wgsl: the shading's reconstruction of the block's centre pixel.
    let g = gbuffer_point(
        view.eye, view.forward, view.right.xyz, view.up.xyz, view.size.xy, vec2<u32>(px), depth,
    );
    let p = g.p;
    let z = g.z;
    let ray = g.ray;
    let n = normalize(textureLoad(g_normal, px, 0).xyz);
    let tx = length(view.right.xyz);
    let ty = length(view.up.xyz);
    let area = (2.0 * tx / f32(w)) * (2.0 * ty / f32(h)) * z * z * f32(nx * ny);
    let mat = materials[m - 1u];
    var flux = vec3<f32>(0.0);
    if (mat.emission.w > 0.5) {
        let c = max(abs(dot(n, normalize(ray))), 0.2);
        flux = PI * mat.emission.rgb * area / c;
    }
    texels[base] = p.x;
    texels[base + 1u] = p.y;
    texels[base + 2u] = p.z;
    texels[base + 3u] = n.x;
    texels[base + 4u] = n.y;
    texels[base + 5u] = n.z;
    texels[base + 6u] = flux.r;
    texels[base + 7u] = flux.g;
    texels[base + 8u] = flux.b;
    texels[base + 9u] = area;
}
