// `dark`: counts the pixels the display shows black where the eye could
// see: the input's luminance (Rec.709 weights) at or above the threshold,
// every display channel below `display_max` (the display buffer's value of
// the first code that is not black). An integer atomic: the same count in
// any order.

struct Params {
    pixels: u32,
    threshold: f32,
    display_max: f32,
    _pad: u32,
    weights: vec4<f32>,
}

@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> inp: array<f32>;
@group(0) @binding(2) var<storage, read> disp: array<f32>;
@group(0) @binding(3) var<storage, read_write> count: array<atomic<u32>>;

@compute @workgroup_size(256)
fn dark(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i >= p.pixels) {
        return;
    }
    let w = p.weights;
    let y = w.x * inp[3u * i] + w.y * inp[3u * i + 1u] + w.z * inp[3u * i + 2u];
    let m = p.display_max;
    if (y >= p.threshold && disp[3u * i] < m && disp[3u * i + 1u] < m && disp[3u * i + 2u] < m) {
        atomicAdd(&count[0], 1u);
    }
}
