// `vs` / `fs`: draw the display buffer (3 f32 per pixel) into the host's
// colour target with one full-screen triangle (pixel centres map one to
// one; the target must be the frame's size).

struct Size {
    width: u32,
    height: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> dsize: Size;
@group(0) @binding(1) var<storage, read> display: array<f32>;

@vertex
fn vs(@builtin(vertex_index) v: u32) -> @builtin(position) vec4<f32> {
    let x = f32((v << 1u) & 2u);
    let y = f32(v & 2u);
    return vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let x = min(u32(p.x), dsize.width - 1u);
    let y = min(u32(p.y), dsize.height - 1u);
    let i = y * dsize.width + x;
    return vec4<f32>(display[3u * i], display[3u * i + 1u], display[3u * i + 2u], 1.0);
}
