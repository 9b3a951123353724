//! Contract: shadow maps put the geometric umbra of an occluder in shadow
//! and leave the rest lit exactly. A square occluder hangs over a Lambertian
//! plane; for every pixel of the plane a CPU ray from the surface point to
//! the light (or against a directional light's travel) decides whether the
//! occluder blocks it. Pixels farther than a margin (a few shadow texels)
//! from the shadow's edge must be 0 in the umbra and ρE/π outside it (to
//! the tolerance of the unshadowed test); point (cube maps), spot and
//! directional lights. A light past the layer budget is reported
//! unshadowed. Needs an adapter (lavapipe in CI): none is a failure.

use eyelight_gpu::frame::ObjectTransform;
use eyelight_gpu::{
    Camera, DirectRenderer, GpuContext, Light, Material, SceneBuffers, SceneData, ShadowSettings,
    Vertex,
};
use glam::{Mat4, Vec3};
use std::f32::consts::PI;

const W: u32 = 128;
const H: u32 = 96;
const ALBEDO: f32 = 0.6;
/// The occluder: the square |x|, |z| ≤ OCC at height OCC_Y.
const OCC: f32 = 0.6;
const OCC_Y: f32 = 1.0;

/// Half-width of the plane, m, in the tests but the wide-ground one.
const GROUND: f32 = 8.0;

fn scene() -> SceneData {
    scene_on(GROUND)
}

/// The occluder over a plane `ground` m half-wide.
fn scene_on(ground: f32) -> SceneData {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for (y, half) in [(0.0f32, ground), (OCC_Y, OCC)] {
        let base = vertices.len() as u32;
        for (x, z) in [(-half, -half), (half, -half), (half, half), (-half, half)] {
            vertices.push(Vertex {
                position: [x, y, z],
                normal: [0.0, 1.0, 0.0],
                uv: [0.0; 2],
                material: 0,
                object: 0,
            });
        }
        indices.extend([0, 2, 1, 0, 3, 2].map(|i| base + i));
    }
    SceneData {
        vertices,
        indices,
        materials: vec![Material::new([ALBEDO; 3], [0.0; 3])],
        objects: vec![ObjectTransform::new(Mat4::IDENTITY)],
        textures: vec![],
    }
}

fn camera() -> Camera {
    Camera {
        position: Vec3::new(0.0, 6.0, 4.5),
        forward: (Vec3::new(0.0, 0.0, 0.3) - Vec3::new(0.0, 6.0, 4.5)).normalize(),
        up: Vec3::Y,
        fov_y: 0.8,
        near: 0.1,
        far: 50.0,
    }
}

/// The first surface the ray through pixel (x, y) meets: the occluder
/// (None: the test skips it) or the plane `ground` m half-wide (Some(point)).
fn plane_hit_on(cam: &Camera, x: u32, y: u32, ground: f32) -> Option<Vec3> {
    let (f, s, u) = cam.basis();
    let t = (0.5 * cam.fov_y).tan();
    let nx = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
    let ny = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
    let d = (f + s * nx * t * (W as f32 / H as f32) + u * ny * t).normalize();
    let at = |h: f32| cam.position + d * ((h - cam.position.y) / d.y);
    let o = at(OCC_Y);
    if o.x.abs() <= OCC && o.z.abs() <= OCC {
        return None;
    }
    let p = at(0.0);
    (p.x.abs() <= ground && p.z.abs() <= ground).then_some(p)
}

/// Signed distance (m, in the occluder's plane) of where the ray from `p`
/// towards the light crosses that plane, to the occluder's edge: negative
/// inside (blocked).
fn blocked_by(p: Vec3, towards_light: Vec3) -> f32 {
    let q = p + towards_light * ((OCC_Y - p.y) / towards_light.y);
    (q.x.abs() - OCC).max(q.z.abs() - OCC)
}

fn check(name: &str, light: Light, irradiance: impl Fn(Vec3) -> (Vec3, Vec3), margin: f32) {
    check_on(name, light, irradiance, margin, GROUND)
}

fn check_on(
    name: &str,
    light: Light,
    irradiance: impl Fn(Vec3) -> (Vec3, Vec3),
    margin: f32,
    ground: f32,
) {
    let plane_hit = |cam: &Camera, x: u32, y: u32| plane_hit_on(cam, x, y, ground);
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    let mut r = DirectRenderer::new(&ctx, W, H).unwrap();
    let buffers = SceneBuffers::new(&ctx, &scene_on(ground)).unwrap();
    let binding = r.bind(&ctx, &buffers);
    let (frame, report) = r
        .render(&ctx, &buffers, &binding, &camera(), &[light])
        .unwrap();
    assert_eq!(report.unshadowed, 0, "{name}");
    let cam = camera();
    // Tolerance as in the unshadowed test: 1e-3 relative + 1e-5 of the peak.
    let mut peak = 0.0f32;
    for y in 0..H {
        for x in 0..W {
            if let Some(p) = plane_hit(&cam, x, y) {
                peak = peak.max((ALBEDO * irradiance(p).0 / PI).max_element());
            }
        }
    }
    let (mut lit, mut dark) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let Some(p) = plane_hit(&cam, x, y) else {
                continue;
            };
            let (e, towards) = irradiance(p);
            let got = frame[(y * W + x) as usize];
            let s = blocked_by(p, towards);
            if s < -margin {
                dark += 1;
                assert_eq!(got, [0.0; 3], "{name}: pixel {x},{y} in the umbra is lit");
            } else if s > margin {
                lit += 1;
                let want = ALBEDO * e / PI;
                for c in 0..3 {
                    let tol = 1e-3 * want[c] + 1e-5 * peak;
                    assert!(
                        (got[c] - want[c]).abs() <= tol,
                        "{name}: pixel {x},{y} outside the shadow: {} cd/m², expected {}",
                        got[c],
                        want[c]
                    );
                }
            }
        }
    }
    eprintln!("{name}: {dark} pixels in the umbra, {lit} lit, checked");
    assert!(dark > 100 && lit > 1000, "{name}: {dark} dark, {lit} lit");
}

#[test]
fn a_point_light_casts_the_umbra_of_the_occluder() {
    let pos = Vec3::new(0.3, 2.5, -0.2);
    let i = Vec3::splat(200.0);
    let light = Light::point(pos, i);
    check(
        "point",
        light,
        |p| {
            let d = pos - p;
            (i * (d.y / d.length()) / d.length_squared(), d.normalize())
        },
        0.08,
    );
}

#[test]
fn a_spot_light_casts_the_umbra_of_the_occluder() {
    let pos = Vec3::new(-0.4, 3.0, 0.1);
    let axis = Vec3::new(0.1, -1.0, 0.05).normalize();
    let i = Vec3::splat(500.0);
    let light = Light::spot(pos, axis, i, 0.9, 1.0);
    check(
        "spot",
        light,
        |p| {
            let d = pos - p;
            let wi = d.normalize();
            let t =
                ((axis.dot(-wi) - 1.0f32.cos()) / (0.9f32.cos() - 1.0f32.cos())).clamp(0.0, 1.0);
            (i * wi.y / d.length_squared() * t * t, wi)
        },
        0.08,
    );
}

#[test]
fn a_directional_light_casts_the_umbra_of_the_occluder() {
    let dir = Vec3::new(0.4, -1.0, 0.3).normalize();
    let e = Vec3::splat(2000.0);
    check(
        "directional",
        Light::directional(dir, e),
        |_| (e * -dir.y, -dir),
        0.08,
    );
}

/// The sun over a 60 m plane: one map over the whole plane has 8.5 cm texels (1024 over
/// 2·42.4 m), and its 3 × 3 filter and 1.5-texel normal offset blur and move the umbra's edge
/// by ~15 cm; the cascade around the camera keeps it within 5 cm.
#[test]
fn the_sun_over_a_wide_ground_keeps_the_umbra_sharp() {
    let dir = Vec3::new(0.4, -1.0, 0.3).normalize();
    let e = Vec3::splat(2000.0);
    check_on(
        "directional, 60 m ground",
        Light::directional(dir, e),
        |_| (e * -dir.y, -dir),
        0.05,
        30.0,
    );
}

#[test]
fn lights_past_the_layer_budget_are_reported_unshadowed() {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    let settings = ShadowSettings {
        size: 256,
        layers: 7,
        margin: 1.0,
    };
    let mut r = DirectRenderer::with_shadows(&ctx, 32, 32, settings).unwrap();
    let buffers = SceneBuffers::new(&ctx, &scene()).unwrap();
    let binding = r.bind(&ctx, &buffers);
    let p = Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::splat(10.0));
    let d = Light::directional(Vec3::NEG_Y, Vec3::splat(10.0));
    // 6 + 1 layers fit; the second point light does not.
    let (_, report) = r
        .render(&ctx, &buffers, &binding, &camera(), &[p, d, p])
        .unwrap();
    assert_eq!((report.shadow_layers, report.unshadowed), (7, 1));
}
