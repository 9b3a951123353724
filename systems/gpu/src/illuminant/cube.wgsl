// The irradiance at the eye from its cube map (eye-centred colour
// adaptation, Gruson, Ribardière & Cozot, Pacific Graphics 2013):
// E = ∫_Ω L(ω) cos θ dω over the hemisphere around the view direction,
// as Σ_texels L_t · W_t with W_t the texel's exact projected solid angle
// ∫_texel max(0, cos θ) dω (closed form, computed on the CPU once; see
// `cube.rs`). L_t is the shaded luminance of the face texel (cd/m²: direct
// plus indirect reflected light, emission, sky); the emission of a material
// a punctual light stands in for (emission > 0, w = 0) is taken out, as that
// lamp's light reaches the eye as its punctual light (added on the CPU from
// `eye_direct`), not twice. 64 invocations each sum a fixed run of texels in
// order; a fixed tree (strides 32, …, 1) combines them.

struct Params {
    // x: texels per face side (N), y: texels in all (6 N²), z: texels per invocation.
    info: vec4<u32>,
}

struct Material {
    albedo: vec3<f32>,
    texture: u32,
    emission: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var faces_material: texture_2d_array<u32>;
// The six faces' luminance, face k's texel t at 3 (k N² + t) + channel.
@group(0) @binding(3) var<storage, read> faces: array<f32>;
@group(0) @binding(4) var<storage, read> weights: array<f32>;
@group(0) @binding(5) var<storage, read_write> out: array<vec4<f32>>;

var<workgroup> sums: array<vec3<f32>, 64>;

@compute @workgroup_size(64, 1, 1)
fn reduce(@builtin(local_invocation_index) li: u32) {
    let n = params.info.x;
    let n2 = n * n;
    var s = vec3<f32>(0.0);
    for (var j = 0u; j < params.info.z; j++) {
        let t = li * params.info.z + j;
        if (t >= params.info.y) {
            break;
        }
        let w = weights[t];
        if (w == 0.0) {
            continue;
        }
        let face = t / n2;
        let texel = t % n2;
        var l = vec3<f32>(faces[3u * t], faces[3u * t + 1u], faces[3u * t + 2u]);
        let m = textureLoad(faces_material, vec2<i32>(i32(texel % n), i32(texel / n)), i32(face), 0).x;
        if (m > 0u) {
            let e = materials[m - 1u].emission;
            if (e.w < 0.5) {
                l = l - e.rgb;
            }
        }
        s += l * w;
    }
    sums[li] = s;
    workgroupBarrier();
    for (var stride = 32u; stride > 0u; stride = stride >> 1u) {
        if (li < stride) {
            sums[li] = sums[li] + sums[li + stride];
        }
        workgroupBarrier();
    }
    if (li == 0u) {
        out[0] = vec4<f32>(sums[0], 1.0);
    }
}
