// The scene's surface samples (`eyelight_lpv::surface`, fixed in object space) moved by their
// objects' transforms into texel records (`eyelight_lpv::RsmTexel`: position xyz, normal
// xyz, flux rgb, area; 10 f32) for the geometry volumes and, for emissive materials flagged
// for injection (emission.w = 1), as VPLs. One invocation per sample.
//
// Position p' = M·p; normal n' = normalize(N·n) with N the inverse transpose of M; the area
// is kept (object poses are rigid: a rotation and a translation). Flux of an emissive
// Lambertian piece of luminance Le (cd/m²) and area A: Φ = π · Le · A (lm), the same as the
// camera surfels' without their view-dependent grazing clamp.
//
// Sample record (12 f32): position xyz, area, normal xyz, object (u32 bits), material (u32
// bits), three unused.

struct Object {
    model: mat4x4<f32>,
    normal: mat4x4<f32>,
}

struct Material {
    albedo: vec3<f32>,
    texture: u32,
    emission: vec4<f32>,
}

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<storage, read> samples: array<f32>;
@group(0) @binding(1) var<storage, read> objects: array<Object>;
@group(0) @binding(2) var<storage, read> materials: array<Material>;
@group(0) @binding(3) var<storage, read_write> texels: array<f32>;

@compute @workgroup_size(64, 1, 1)
fn move_samples(@builtin(global_invocation_id) id: vec3<u32>) {
    let count = arrayLength(&samples) / 12u;
    if (id.x >= count) {
        return;
    }
    let b = 12u * id.x;
    let p = vec3<f32>(samples[b], samples[b + 1u], samples[b + 2u]);
    let area = samples[b + 3u];
    let n = vec3<f32>(samples[b + 4u], samples[b + 5u], samples[b + 6u]);
    let o = objects[bitcast<u32>(samples[b + 7u])];
    let mat = materials[bitcast<u32>(samples[b + 8u])];
    let q = (o.model * vec4<f32>(p, 1.0)).xyz;
    let m = normalize((o.normal * vec4<f32>(n, 0.0)).xyz);
    var flux = vec3<f32>(0.0);
    if (mat.emission.w > 0.5) {
        flux = PI * mat.emission.rgb * area;
    }
    let t = 10u * id.x;
    texels[t] = q.x;
    texels[t + 1u] = q.y;
    texels[t + 2u] = q.z;
    texels[t + 3u] = m.x;
    texels[t + 4u] = m.y;
    texels[t + 5u] = m.z;
    texels[t + 6u] = flux.r;
    texels[t + 7u] = flux.g;
    texels[t + 8u] = flux.b;
    texels[t + 9u] = area;
}
