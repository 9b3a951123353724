// A frame texture drawn (the window of `eyelight view`) over the whole surface by one
// triangle that covers clip space (vertices (-1, 1), (3, 1), (-1, -3)).

@group(0) @binding(0) var frame: texture_2d<f32>;
@group(0) @binding(1) var frame_sampler: sampler;

struct Varyings {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs(@builtin(vertex_index) i: u32) -> Varyings {
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    var v: Varyings;
    v.position = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    v.uv = vec2<f32>(x, y);
    return v;
}

@fragment
fn fs(v: Varyings) -> @location(0) vec4<f32> {
    return textureSample(frame, frame_sampler, v.uv);
}
