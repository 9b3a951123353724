// `load`: an HDR texture (Rgba16Float or Rgba32Float, read as f32) into the
// pixel buffer the passes read (3 f32 per pixel, row-major, top row first).

struct Size {
    width: u32,
    height: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var hdr: texture_2d<f32>;
@group(0) @binding(1) var<uniform> size: Size;
@group(0) @binding(2) var<storage, read_write> pixels: array<f32>;

@compute @workgroup_size(16, 16)
fn load(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= size.width || gid.y >= size.height) {
        return;
    }
    let c = textureLoad(hdr, vec2<i32>(gid.xy), 0);
    let i = gid.y * size.width + gid.x;
    pixels[3u * i] = c.r;
    pixels[3u * i + 1u] = c.g;
    pixels[3u * i + 2u] = c.b;
}

