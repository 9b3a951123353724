//! The geometry of the views a light is seen from, shared by the shadow
//! maps (`direct`) and the reflective shadow maps (`rsm`): the up vector of
//! a view, the perspective view from a light's position, the orthographic
//! projection of a directional light, the six cube faces of a point light,
//! a spot's half-angle, and how far the scene reaches from a point.

use glam::{Mat4, Vec3, Vec4};

use crate::frame::Camera;

/// The six cube-face directions of a point light: +x, −x, +y, −y, +z, −z.
pub(crate) const CUBE_FACES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// +Y, or +Z for a view within about 8° of vertical.
pub(crate) fn up_for(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// The farthest the box `(lo, hi)` reaches from `p`, plus `margin`, m.
pub(crate) fn reach(p: Vec3, (lo, hi): (Vec3, Vec3), margin: f32) -> f32 {
    let far = (p - lo).abs().max((p - hi).abs());
    far.length() + margin
}

/// Most shadow cascades of a directional light ([`directional_cascades`]).
pub(crate) const DIRECTIONAL_CASCADES: usize = 3;
/// Smallest half-width of a directional light's finer cascade, m: finer
/// cascades stop before it (a scene of a few metres keeps one map).
pub(crate) const MIN_CASCADE_HALF: f32 = 2.0;

/// The orthographic views (`(view_proj, half-width m)`) of a directional light
/// shining along `dir` over a scene in the sphere `(centre, radius)` seen
/// from `eye`, finest first, at most `max` of them: cascaded shadow maps
/// (Engel, "Cascaded Shadow Maps", ShaderX⁵ 2006; Dimitrov, "Cascaded Shadow
/// Maps", NVIDIA 2007). The last view covers the whole sphere (the single map
/// of earlier versions); each finer one is a quarter as wide,
/// `half_k = radius / 4^(K−1−k)`, kept while `half_k ≥ MIN_CASCADE_HALF`,
/// and centred on the eye, snapped to its own texel grid in the light's view
/// plane (`size` texels per side) so that a moving eye does not make the
/// shadows' edges crawl. Every view's depth range covers the whole sphere
/// along `dir`, so casters outside a cascade still cast into it.
pub(crate) fn directional_cascades(
    dir: Vec3,
    (centre, radius): (Vec3, f32),
    eye: Vec3,
    size: f32,
    max: usize,
) -> Vec<(Mat4, f32)> {
    let up = up_for(dir);
    let right = dir.cross(up).normalize();
    let up = right.cross(dir);
    let mut halves = vec![radius];
    while halves.len() < max.min(DIRECTIONAL_CASCADES) {
        let h = halves[halves.len() - 1] / 4.0;
        if h < MIN_CASCADE_HALF {
            break;
        }
        halves.push(h);
    }
    halves.reverse();
    let last = halves.len() - 1;
    halves
        .into_iter()
        .enumerate()
        .map(|(k, half)| {
            let c = if k == last {
                centre
            } else {
                let texel = 2.0 * half / size;
                let snap = |v: f32| (v / texel).round() * texel;
                let e = eye - centre;
                centre + right * snap(e.dot(right)) + up * snap(e.dot(up))
            };
            // Along the light, from the sphere's front to its back.
            let c = c + dir * dir.dot(centre - c);
            let cam = Camera {
                position: c - dir * (radius + 0.1),
                forward: dir,
                up: up_for(dir),
                fov_y: 1.0,
                near: 0.05,
                far: 2.0 * radius + 0.2,
            };
            (orthographic(&cam, half), half)
        })
        .collect()
}

/// A spot light's half-angle from `cos_outer`, clamped to [0.01, 1.45] rad
/// (a perspective view no wider than 2·1.45 rad).
pub(crate) fn spot_half_angle(cos_outer: f32) -> f32 {
    cos_outer.clamp(-1.0, 1.0).acos().clamp(0.01, 1.45)
}

/// The square perspective view from `position` along `forward` with
/// `tan(fov/2) = tan`, out to `far` m (near: 10⁻⁴ far, at least 0.02 m).
pub(crate) fn perspective_from(position: Vec3, forward: Vec3, tan: f32, far: f32) -> Camera {
    Camera {
        position,
        forward,
        up: up_for(forward),
        fov_y: 2.0 * tan.atan(),
        near: (far * 1e-4).max(0.02),
        far,
    }
}

/// The orthographic projection of a square `2·half` m wide between the
/// camera's near and far planes (wgpu's depth in [0, 1]), times its view.
pub(crate) fn orthographic(cam: &Camera, half: f32) -> Mat4 {
    let (n, f) = (cam.near, cam.far);
    let ortho = Mat4::from_cols(
        Vec4::new(1.0 / half, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0 / half, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -1.0 / (f - n), 0.0),
        Vec4::new(0.0, 0.0, -n / (f - n), 1.0),
    );
    ortho * cam.view()
}
