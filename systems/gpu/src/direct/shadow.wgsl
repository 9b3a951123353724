// Shadow maps: depth only, one array layer per view. The layer's
// world → clip matrix is chosen by the instance index (the draw's first
// instance is the layer), so one bind group serves every layer.

struct Object {
    model: mat4x4<f32>,
    normal: mat4x4<f32>,
}

// Per layer: texel size, perspective flag, size, and the object the layer's
// light sits inside (the emissive object it stands in for), which is not
// drawn into the light's own map: the light would be shut in by it.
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

@group(0) @binding(0) var<storage, read> shadow_views: array<mat4x4<f32>>;
@group(0) @binding(1) var<storage, read> objects: array<Object>;
@group(0) @binding(2) var<storage, read> shadow_params: array<ShadowParams>;

@vertex
fn vs_shadow(
    @location(0) position: vec3<f32>,
    @location(4) object: u32,
    @builtin(instance_index) layer: u32,
) -> @builtin(position) vec4<f32> {
    if (object == shadow_params[layer].skip_object) {
        // Behind the near plane (z < 0): the triangle is clipped away.
        return vec4<f32>(0.0, 0.0, -2.0, 1.0);
    }
    let world = objects[object].model * vec4<f32>(position, 1.0);
    return shadow_views[layer] * world;
}
