// The world position of a pixel of the camera's G-buffer from its depth, one function for
// every pass that reads that G-buffer (the direct shading, the LPV composition, the camera
// surfels): appended to each such pass's source when its pipeline is created.
//
// Pixel centre (x + ½, y + ½) of a w × h view in normalised device coordinates:
// ndc = (2 (x + ½) / w − 1, 1 − 2 (y + ½) / h). The distance along the forward axis from the
// depth of the projection, depth = far (z − near) / ((far − near) z), is
// z = far · near / (far − depth (far − near)); the point is eye + z · ray, with the ray through
// the pixel centre ray = forward + ndc.x · right + ndc.y · up (right and up scaled by the
// tangents of the half fields of view): exact to the depth buffer's precision, no matrix
// inverse.

struct GbufferPoint {
    // World position (m).
    p: vec3<f32>,
    // Distance along the forward axis (m).
    z: f32,
    // The ray through the pixel centre, forward + ndc.x · right + ndc.y · up (not normalised).
    ray: vec3<f32>,
}

// `eye`: position (xyz) and far plane (w, m); `forward`: unit view direction (xyz) and near
// plane (w, m); `right`, `up`: the view's axes scaled by the half fields of view's tangents;
// `size`: the view in pixels; `px`: the pixel; `depth`: its G-buffer depth in [0, 1].
fn gbuffer_point(
    eye: vec4<f32>,
    forward: vec4<f32>,
    right: vec3<f32>,
    up: vec3<f32>,
    size: vec2<u32>,
    px: vec2<u32>,
    depth: f32,
) -> GbufferPoint {
    let ndc = vec2<f32>(
        (f32(px.x) + 0.5) / f32(size.x) * 2.0 - 1.0,
        1.0 - (f32(px.y) + 0.5) / f32(size.y) * 2.0,
    );
    let near = forward.w;
    let far = eye.w;
    let z = far * near / (far - depth * (far - near));
    let ray = forward.xyz + ndc.x * right + ndc.y * up;
    return GbufferPoint(eye.xyz + z * ray, z, ray);
}
