// The emitter mask and the render-based illuminant estimate over the camera
// G-buffer (after Wilkie & Weidlich, "A robust illumination estimate for
// chromatic adaptation in rendered images", EGSR 2009: the light as the lit
// surfaces in view receive it, free of their own colour).
//
// classify: one invocation per 32 pixels (pixels 32 j .. 32 j + 31 in
// row-major order, in order), one mask word each: bit b set when pixel
// 32 j + b shows a light source — a surface whose material emits (any
// emission channel > 0) or, where no surface is, a sky of non-zero
// luminance. For the estimate, each pixel that sees a surface that does not
// emit, with irradiance before albedo E (lx, RGB) of luminance
// Y(E) = 0.2126 R + 0.7152 G + 0.0722 B > 0 (lit), adds (Y(E)·E, Y(E)) and
// one to its invocation's sums; the 64 invocations of a workgroup combine
// theirs in a fixed tree (strides 32, 16, …, 1) into one partial per
// workgroup. finish: one invocation adds the partials in index order. The
// estimate is Σ Y(E)·E / Σ Y(E): the irradiance of the lit surfaces,
// weighted by how lit they are. Fixed order throughout: the same bits on
// every run.

struct Params {
    // width, height, flags (1: mask, 2: surface irradiance), mask words.
    info: vec4<u32>,
    // RGB sky luminance (cd/m²); w unused.
    sky: vec4<f32>,
    // x: partials (workgroups of classify).
    counts: vec4<u32>,
}

struct Material {
    albedo: vec3<f32>,
    texture: u32,
    emission: vec4<f32>,
}

struct Partial {
    // Σ Y(E)·E (RGB), Σ Y(E).
    sum: vec4<f32>,
    // x: lit surface pixels.
    count: vec4<u32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var g_material: texture_2d<u32>;
@group(0) @binding(3) var<storage, read> irradiance: array<f32>;
@group(0) @binding(4) var<storage, read_write> mask: array<u32>;
@group(0) @binding(5) var<storage, read_write> partials: array<Partial>;
@group(0) @binding(6) var<storage, read_write> result: array<Partial>;

var<workgroup> sums: array<vec4<f32>, 64>;
var<workgroup> lit: array<u32, 64>;

fn luminance(e: vec3<f32>) -> f32 {
    return 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b;
}

@compute @workgroup_size(64, 1, 1)
fn classify(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let w = params.info.x;
    let n = w * params.info.y;
    let flags = params.info.z;
    let word = gid.x;
    var s = vec4<f32>(0.0);
    var c = 0u;
    if (word < params.info.w) {
        var bits = 0u;
        let sky = any(params.sky.rgb > vec3<f32>(0.0));
        for (var b = 0u; b < 32u; b++) {
            let i = word * 32u + b;
            if (i >= n) {
                break;
            }
            let m = textureLoad(g_material, vec2<i32>(i32(i % w), i32(i / w)), 0).x;
            var emits = sky;
            if (m > 0u) {
                emits = any(materials[m - 1u].emission.rgb > vec3<f32>(0.0));
            }
            if (emits) {
                bits |= 1u << b;
            } else if (m > 0u && (flags & 2u) != 0u) {
                let e = vec3<f32>(irradiance[3u * i], irradiance[3u * i + 1u], irradiance[3u * i + 2u]);
                let y = luminance(e);
                if (y > 0.0) {
                    s += vec4<f32>(e * y, y);
                    c += 1u;
                }
            }
        }
        if ((flags & 1u) != 0u) {
            mask[word] = bits;
        }
    }
    sums[li] = s;
    lit[li] = c;
    workgroupBarrier();
    for (var stride = 32u; stride > 0u; stride = stride >> 1u) {
        if (li < stride) {
            sums[li] = sums[li] + sums[li + stride];
            lit[li] = lit[li] + lit[li + stride];
        }
        workgroupBarrier();
    }
    if (li == 0u && (flags & 2u) != 0u) {
        partials[wid.x] = Partial(sums[0], vec4<u32>(lit[0], 0u, 0u, 0u));
    }
}

@compute @workgroup_size(1, 1, 1)
fn finish() {
    var s = vec4<f32>(0.0);
    var c = 0u;
    for (var k = 0u; k < params.counts.x; k++) {
        s += partials[k].sum;
        c += partials[k].count.x;
    }
    result[0] = Partial(s, vec4<u32>(c, 0u, 0u, 0u));
}
