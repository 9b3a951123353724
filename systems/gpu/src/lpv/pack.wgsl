// Repacks one cascade's accumulated light volume from the specification's planar layout
// (coefficient plane (4·colour + i)·N³ + cell, the CPU's `ShVolume`) into the lookup's packed
// layout: one vec4 per (cascade, cell, colour) at 3·(k·N³ + cell) + colour, so that a
// trilinear corner is three 16-byte loads instead of twelve scalar ones. A copy: the same bits.

struct Pack {
    // x: N, y: cascade k.
    info: vec4<u32>,
}

@group(0) @binding(0) var<uniform> pack: Pack;
@group(0) @binding(1) var<storage, read> planar: array<f32>;
@group(0) @binding(2) var<storage, read_write> packed: array<vec4<f32>>;

@compute @workgroup_size(64, 1, 1)
fn pack_volume(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = pack.info.x;
    let n3 = n * n * n;
    let cell = id.x;
    if cell >= n3 {
        return;
    }
    let base = 3u * (pack.info.y * n3 + cell);
    for (var c = 0u; c < 3u; c++) {
        let p = 4u * c * n3 + cell;
        packed[base + c] = vec4<f32>(planar[p], planar[p + n3], planar[p + 2u * n3], planar[p + 3u * n3]);
    }
}
