//! Contract: the illuminant evidence of `eyelight_gpu::illuminant` gives, per part, the answer
//! known from outside the code under test —
//! - surface irradiance: on a plane under one point light, `Σ Y(E)·E / Σ Y(E)` of the closed
//!   form `E = I cos θ / d²` at each pixel's CPU ray hit (1e-3 relative), with sky pixels left
//!   out; with the LPV on, the same of the closed-form direct `E` plus the indirect `E` read
//!   from the frame's indirect term (`π·L/ρ`), to 0.5 %;
//! - emitter mask: the pixels whose CPU ray first hits the emissive quad, plus the sky pixels
//!   when the sky is non-black (exact, away from edges);
//! - eye, punctual part: `Σ I cos θ / d²` at the eye (zero behind, zero when an occluder is in
//!   the way);
//! - eye, LPV part: the CPU lookup `eyelight_lpv::eye_irradiance` of the same propagated
//!   volumes (1e-5 of its value);
//! - eye, cube map: `π·Le` inside a closed box of uniform emission `Le` (1e-4 relative), 0
//!   when that emission is a stand-in lamp's (its punctual light counts instead); its texel
//!   weights sum to `π` and match a quadrature.
//!
//! Also: no part asked → no pass recorded, and the picture is the same bits with or without
//! evidence; reruns give identical bits. Needs an adapter (lavapipe in CI): none is a failure.

use eyelight_gpu::frame::ObjectTransform;
use eyelight_gpu::illuminant::{texel_weights, Evidence, IlluminantPass, Parts};
use eyelight_gpu::{
    Camera, DirectRenderer, FrameReport, GiPasses, GiSettings, GpuContext, Light, Material,
    SceneBuffers, SceneData, Vertex,
};
use eyelight_lpv::{eye_irradiance, LpvConfig};
use glam::{Mat4, Vec3};

const W: u32 = 96;
const H: u32 = 64;

fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e}"))
}

/// A rectangle in the plane of axis `normal_axis` (0 x, 1 y, 2 z) at `level`, spanning
/// `lo..hi` in the other two axes (in order), of `material`.
fn rect(
    data: &mut SceneData,
    normal_axis: usize,
    level: f32,
    lo: [f32; 2],
    hi: [f32; 2],
    material: u32,
) {
    let (a, b) = match normal_axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let base = data.vertices.len() as u32;
    let mut normal = [0.0; 3];
    normal[normal_axis] = 1.0;
    for (u, v) in [
        (lo[0], lo[1]),
        (hi[0], lo[1]),
        (hi[0], hi[1]),
        (lo[0], hi[1]),
    ] {
        let mut p = [0.0; 3];
        p[normal_axis] = level;
        p[a] = u;
        p[b] = v;
        data.vertices.push(Vertex {
            position: p,
            normal,
            uv: [0.0, 0.0],
            material,
            object: 0,
        });
    }
    data.indices
        .extend([0, 1, 2, 0, 2, 3].iter().map(|&i| base + i));
}

fn scene(materials: Vec<Material>) -> SceneData {
    SceneData {
        materials,
        objects: vec![ObjectTransform::new(Mat4::IDENTITY)],
        ..SceneData::default()
    }
}

fn camera() -> Camera {
    let eye = Vec3::new(0.3, 2.0, 5.0);
    Camera {
        position: eye,
        forward: (Vec3::new(0.0, 0.0, -2.0) - eye).normalize(),
        up: Vec3::Y,
        fov_y: 0.9,
        near: 0.05,
        far: 100.0,
    }
}

/// The unit ray through pixel (x, y)'s centre, as the shading forms it.
fn ray(cam: &Camera, x: u32, y: u32) -> Vec3 {
    let (f, s, u) = cam.basis();
    let t = (0.5 * cam.fov_y).tan();
    let nx = (x as f32 + 0.5) / W as f32 * 2.0 - 1.0;
    let ny = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
    (f + s * nx * t * (W as f32 / H as f32) + u * ny * t).normalize()
}

/// Where a ray from `o` along `d` meets the horizontal rectangle `|x| ≤ hx, z in lo..hi` at
/// height `level`: (distance, distance of the hit from the rectangle's border).
fn hit_rect(o: Vec3, d: Vec3, level: f32, lo: [f32; 2], hi: [f32; 2]) -> Option<(f32, f32)> {
    if d.y.abs() < 1e-9 {
        return None;
    }
    let t = (level - o.y) / d.y;
    if t <= 0.0 {
        return None;
    }
    let p = o + d * t;
    let margin = (p.x - lo[0])
        .min(hi[0] - p.x)
        .min(p.z - lo[1])
        .min(hi[1] - p.z);
    (margin >= 0.0).then_some((t, margin))
}

struct Rig {
    ctx: GpuContext,
    direct: DirectRenderer,
    buffers: SceneBuffers,
    binding: eyelight_gpu::SceneBinding,
    gi: Option<GiPasses>,
    pass: IlluminantPass,
}

fn gi_settings() -> GiSettings {
    GiSettings {
        // 16 cells: the blending centred on the camera holds 5.5 cells of the coarsest
        // cascade around it (N/2 − 3/2 − b), the floor and the wall the tests light.
        config: LpvConfig {
            resolution: 16,
            cascades: 3,
            finest_cell_size: 0.25,
            blend_cells: 1.0,
        },
        ..GiSettings::default()
    }
}

impl Rig {
    fn new(data: &SceneData, sky: [f32; 3], gi: bool, cube: u32) -> Rig {
        let ctx = ctx();
        let mut direct = DirectRenderer::new(&ctx, W, H).unwrap();
        direct.set_sky(sky);
        let buffers = SceneBuffers::new(&ctx, data).unwrap();
        let binding = direct.bind(&ctx, &buffers);
        let gi = gi.then(|| GiPasses::new(&ctx, &direct, &buffers, gi_settings(), 0.0).unwrap());
        let pass = IlluminantPass::new(&ctx, &direct, &buffers, gi.as_ref(), cube).unwrap();
        Rig {
            ctx,
            direct,
            buffers,
            binding,
            gi,
            pass,
        }
    }

    /// One frame with the evidence `parts`: the picture, the evidence, the report.
    fn frame(
        &mut self,
        cam: &Camera,
        lights: &[Light],
        parts: Parts,
    ) -> (Vec<[f32; 3]>, Evidence, FrameReport) {
        let ctx = &self.ctx;
        self.direct.set_irradiance_output(parts.surface_irradiance);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let mut report = self
            .direct
            .encode(ctx, &mut enc, &self.buffers, &self.binding, cam, lights)
            .unwrap();
        if let Some(gi) = &mut self.gi {
            let cascades = gi.settings().config.cascades_around(cam.position).unwrap();
            let transforms = [ObjectTransform::new(Mat4::IDENTITY)];
            let cam_bytes: Vec<f32> = [
                cam.position.to_array(),
                cam.forward.to_array(),
                cam.up.to_array(),
                [cam.fov_y, cam.near, cam.far],
            ]
            .concat();
            enc = gi
                .encode(
                    ctx,
                    enc,
                    &self.buffers,
                    lights,
                    &cascades,
                    bytemuck::cast_slice(&transforms),
                    bytemuck::cast_slice(&cam_bytes),
                    &mut report,
                )
                .unwrap();
        }
        report.illuminant_passes = self
            .pass
            .encode(
                ctx,
                &mut enc,
                &self.direct,
                &self.buffers,
                self.gi.as_ref(),
                cam,
                lights.len() as u32,
                parts,
            )
            .unwrap();
        self.direct.submit_with_readback(ctx, enc);
        let pixels = self.direct.read_frame(ctx).unwrap();
        if let Some(gi) = &mut self.gi {
            gi.finish(ctx, &mut report).unwrap();
        }
        (pixels, self.pass.read(ctx).unwrap(), report)
    }
}

const ALL: Parts = Parts {
    emitter_mask: true,
    surface_irradiance: true,
    eye_lpv: false,
    eye_cube: true,
};

fn luminance(e: [f64; 3]) -> f64 {
    0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]
}

#[test]
fn surface_irradiance_of_a_plane_under_a_point_light_is_the_lit_weighted_i_cos_over_d2() {
    let half = 6.0;
    let mut data = scene(vec![Material::new([0.6, 0.5, 0.4], [0.0; 3])]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    let light = Vec3::new(1.0, 2.5, -1.0);
    let i = Vec3::new(80.0, 60.0, 30.0);
    let mut rig = Rig::new(&data, [0.2, 0.3, 0.5], false, 8);
    let cam = camera();
    let (_, ev, report) = rig.frame(&cam, &[Light::point(light, i)], ALL);
    let mut sum = [0.0f64; 4];
    let mut plane = 0u32;
    let mut sky = 0u32;
    let mut mismatched = 0;
    for y in 0..H {
        for x in 0..W {
            let d = ray(&cam, x, y);
            let masked = ev.emitter_mask[(y * W + x) as usize];
            match hit_rect(cam.position, d, 0.0, [-half, -half], [half, half]) {
                Some((t, margin)) => {
                    let p = cam.position + d * t;
                    let to = light - p;
                    let e = i * (to.y / to.length()) / to.length_squared();
                    let e = [e.x as f64, e.y as f64, e.z as f64];
                    let w = luminance(e);
                    for c in 0..3 {
                        sum[c] += w * e[c];
                    }
                    sum[3] += w;
                    plane += 1;
                    if margin > 1e-2 && masked {
                        mismatched += 1;
                    }
                }
                None => {
                    sky += 1;
                    mismatched += !masked as u32;
                }
            }
        }
    }
    assert!(
        plane > W * H / 3 && sky > W * 4,
        "{plane} plane and {sky} sky pixels"
    );
    assert_eq!(
        mismatched, 0,
        "sky pixels outside the mask or plane pixels in it"
    );
    let s = ev.surface.expect("surface irradiance");
    let want = [0, 1, 2].map(|c| sum[c] / sum[3]);
    eprintln!(
        "surface irradiance {:?} lx over {} pixels, closed form {want:?} over {plane}",
        s.mean, s.lit_pixels
    );
    for (c, (got, want)) in s.mean.iter().zip(want).enumerate() {
        assert!(
            (got - want).abs() <= 1e-3 * want,
            "channel {c}: {got} vs {want}"
        );
    }
    // The plane's far edge can fall either side of a pixel centre.
    assert!(
        s.lit_pixels.abs_diff(plane) <= W,
        "{} vs {plane}",
        s.lit_pixels
    );
    assert!(report.illuminant_passes > 0);
}

#[test]
fn emitter_mask_is_the_emissive_quad_and_a_non_black_sky() {
    let half = 6.0;
    let mut data = scene(vec![
        Material::new([0.5; 3], [0.0; 3]),
        Material::new([0.5; 3], [5.0, 4.0, 3.0]),
    ]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    let (lo, hi) = ([-0.77, -1.31], [0.93, 0.42]);
    rect(&mut data, 1, 0.4, lo, hi, 1);
    let lights = [Light::point(Vec3::new(0.0, 3.0, 0.0), Vec3::splat(50.0))];
    let cam = camera();
    for sky in [[0.0; 3], [0.1, 0.2, 0.4]] {
        let mut rig = Rig::new(&data, sky, false, 8);
        let parts = Parts {
            emitter_mask: true,
            ..Parts::default()
        };
        let (_, ev, _) = rig.frame(&cam, &lights, parts);
        assert!(ev.surface.is_none() && ev.eye_direct.is_none());
        assert_eq!(ev.emitter_mask.len(), (W * H) as usize);
        let (mut emitters, mut skipped) = (0, 0);
        for y in 0..H {
            for x in 0..W {
                let d = ray(&cam, x, y);
                let got = ev.emitter_mask[(y * W + x) as usize];
                let quad = hit_rect(cam.position, d, 0.4, lo, hi);
                let floor = hit_rect(cam.position, d, 0.0, [-half, -half], [half, half]);
                let near_edge = quad.is_some_and(|q| q.1 < 1e-2)
                    || (quad.is_none() && floor.is_some_and(|f| f.1 < 1e-2));
                let want = match (quad, floor) {
                    (Some(_), _) => true,
                    (None, Some(_)) => false,
                    (None, None) => sky != [0.0; 3],
                };
                // A ray passing within 1 cm of the quad's border may be rasterised either way.
                let grazing = quad.is_none() && {
                    let t = (0.4 - cam.position.y) / d.y;
                    let p = cam.position + d * t;
                    t > 0.0
                        && p.x > lo[0] - 1e-2
                        && p.x < hi[0] + 1e-2
                        && p.z > lo[1] - 1e-2
                        && p.z < hi[1] + 1e-2
                };
                if near_edge || grazing {
                    skipped += 1;
                    continue;
                }
                emitters += want as u32;
                assert_eq!(got, want, "sky {sky:?}: pixel {x},{y}");
            }
        }
        eprintln!("sky {sky:?}: {emitters} emitter pixels, {skipped} at edges not compared");
        assert!(emitters > 100 && skipped < 200, "{emitters} / {skipped}");
    }
}

#[test]
fn eye_direct_is_i_cos_over_d2_at_the_eye_and_shadowed() {
    let half = 6.0;
    let mut data = scene(vec![Material::new([0.5; 3], [0.0; 3])]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    let cam = camera();
    let f = cam.forward;
    // In front, off axis; behind the eye (no light); a directional light from ahead.
    let front = Light::point(
        cam.position + 2.0 * f + Vec3::new(0.5, 0.8, 0.0),
        Vec3::new(40.0, 30.0, 20.0),
    );
    let behind = Light::point(cam.position - 1.5 * f, Vec3::splat(100.0));
    let sun = Light::directional(Vec3::new(0.2, -0.3, 1.0), Vec3::new(3.0, 2.0, 1.0));
    let lights = [front, behind, sun];
    let mut want = Vec3::ZERO;
    let to = Vec3::from(front.position) - cam.position;
    want += Vec3::from(front.intensity) * (f.dot(to.normalize()) / to.length_squared());
    want += Vec3::from(sun.intensity) * f.dot(-Vec3::from(sun.direction)).max(0.0);
    let mut rig = Rig::new(&data, [0.0; 3], false, 8);
    let parts = Parts {
        eye_cube: true,
        ..Parts::default()
    };
    let (_, ev, _) = rig.frame(&cam, &lights, parts);
    let got = ev.eye_direct.unwrap();
    eprintln!("eye direct {got:?}, closed form {want}");
    for c in 0..3 {
        assert!(
            (got[c] - want[c] as f64).abs() <= 1e-4 * want[c] as f64,
            "{got:?} vs {want}"
        );
    }
    // A wall between the front light and the eye: only the sun remains.
    let mid = cam.position + 1.0 * f;
    let mut walled = data.clone();
    rect(
        &mut walled,
        2,
        mid.z,
        [mid.x - 1.5, mid.y - 1.5],
        [mid.x + 1.5, mid.y + 1.5],
        0,
    );
    let mut rig = Rig::new(&walled, [0.0; 3], false, 8);
    let (_, ev, _) = rig.frame(&cam, &[front], parts);
    let got = ev.eye_direct.unwrap();
    assert_eq!(got, [0.0; 3], "the wall shadows the eye");
}

#[test]
fn eye_lpv_is_the_cpu_lookup_of_the_propagated_volumes_at_the_eye() {
    let half = 3.0;
    let mut data = scene(vec![Material::new([0.8, 0.6, 0.4], [0.0; 3])]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    let cam = Camera {
        position: Vec3::new(0.2, 1.2, 0.9),
        forward: Vec3::new(0.1, -1.0, -0.3).normalize(),
        ..camera()
    };
    let lights = [Light::point(
        Vec3::new(-0.5, 2.0, 0.0),
        Vec3::new(200.0, 180.0, 150.0),
    )];
    let mut rig = Rig::new(&data, [0.0; 3], true, 8);
    let parts = Parts {
        eye_lpv: true,
        ..Parts::default()
    };
    let (_, ev, report) = rig.frame(&cam, &lights, parts);
    assert!(report.vpls > 0, "{report:?}");
    let gi = rig.gi.as_ref().unwrap();
    let volumes = gi.read_volumes(&rig.ctx).unwrap();
    let cascades = gi.settings().config.cascades_around(cam.position).unwrap();
    let cpu = eye_irradiance(
        &cascades,
        &volumes,
        cam.position,
        cam.forward,
        &gi.settings().lookup,
    )
    .unwrap();
    let got = ev.eye_lpv_indirect.unwrap();
    eprintln!("eye LPV {got:?}, CPU lookup {cpu:?}");
    let scale = cpu.iter().fold(0.0f32, |m, &v| m.max(v)) as f64;
    assert!(scale > 1e-3, "the floor's bounce reaches the eye: {cpu:?}");
    for c in 0..3 {
        assert!(
            (got[c] - cpu[c] as f64).abs() <= 1e-5 * scale,
            "{got:?} vs {cpu:?}"
        );
    }
    // The floor is orange: so is the light bouncing to the eye.
    assert!(got[0] > got[1] && got[1] > got[2], "{got:?}");
}

/// A closed box `[-1, 1] × [0, 2] × [-1.5, 1.5]` of emission `le`, albedo 0.
fn emitting_box(le: [f32; 3]) -> SceneData {
    // emission[3] = 1: an emitter no punctual light stands in for (its light is its own).
    let mut m = Material::new([0.0; 3], le);
    m.emission[3] = 1.0;
    let mut data = scene(vec![m]);
    rect(&mut data, 0, -1.0, [0.0, -1.5], [2.0, 1.5], 0);
    rect(&mut data, 0, 1.0, [0.0, -1.5], [2.0, 1.5], 0);
    rect(&mut data, 1, 0.0, [-1.0, -1.5], [1.0, 1.5], 0);
    rect(&mut data, 1, 2.0, [-1.0, -1.5], [1.0, 1.5], 0);
    rect(&mut data, 2, -1.5, [-1.0, 0.0], [1.0, 2.0], 0);
    rect(&mut data, 2, 1.5, [-1.0, 0.0], [1.0, 2.0], 0);
    data
}

#[test]
fn eye_cube_in_a_uniformly_emitting_closed_box_is_pi_le() {
    let le = [2.0f32, 3.0, 4.0];
    let data = emitting_box(le);
    let cam = Camera {
        position: Vec3::new(0.3, 0.8, 0.4),
        forward: Vec3::new(0.4, 0.3, -1.0).normalize(),
        ..camera()
    };
    for n in [16, 32] {
        let mut rig = Rig::new(&data, [0.0; 3], false, n);
        let parts = Parts {
            eye_cube: true,
            ..Parts::default()
        };
        let (_, ev, _) = rig.frame(&cam, &[], parts);
        let got = ev.eye_cube_rendered.unwrap();
        eprintln!(
            "eye cube {n}²: {got:?} lx, π·Le = {:?}",
            le.map(|l| std::f64::consts::PI * l as f64)
        );
        assert_eq!(ev.eye_direct, Some([0.0; 3]));
        for c in 0..3 {
            let want = std::f64::consts::PI * le[c] as f64;
            assert!((got[c] - want).abs() <= 1e-4 * want, "{n}²: {got:?}");
        }
    }
}

#[test]
fn cube_texel_weights_are_projected_solid_angles_summing_to_pi() {
    for n in [8u32, 32] {
        let w = texel_weights(n);
        let total: f64 = w.iter().sum();
        assert!((total - std::f64::consts::PI).abs() < 1e-12, "{n}: {total}");
        assert!(w.iter().all(|&x| x >= 0.0));
        // The back face and the back halves of the side faces weigh nothing.
        let face = (n * n) as usize;
        assert!(w[face..2 * face].iter().all(|&x| x == 0.0));
    }
    // One texel of the forward face and one of the right face against a midpoint quadrature
    // of max(0, cos θ) dω = max(0, d·v) / r⁴ dx dy on the face.
    let n = 8u32;
    let w = texel_weights(n);
    let quad = |face_dir: Vec3, right: Vec3, up: Vec3, i: u32, j: u32| {
        let m = 400;
        let mut s = 0.0f64;
        let h = 2.0 / n as f64 / m as f64;
        for a in 0..m {
            for b in 0..m {
                let x = -1.0 + 2.0 * i as f64 / n as f64 + (a as f64 + 0.5) * h;
                let y = 1.0 - 2.0 * j as f64 / n as f64 - (b as f64 + 0.5) * h;
                let d = face_dir.as_dvec3() + right.as_dvec3() * x + up.as_dvec3() * y;
                let r2 = d.length_squared();
                let cos = (d.z / r2.sqrt()).max(0.0);
                s += cos / (r2 * r2.sqrt()) * h * h;
            }
        }
        s
    };
    // The forward face (v = +z with up +y: right = +z × +y = −x) and the right face (−x).
    let (i, j) = (2, 5);
    let front = quad(Vec3::Z, Vec3::NEG_X, Vec3::Y, i, j);
    assert!(
        (w[(j * n + i) as usize] - front).abs() < 1e-6 * front,
        "{} vs {front}",
        w[(j * n + i) as usize]
    );
    let face = (n * n) as usize;
    let right_face_dir = Vec3::Z.cross(Vec3::Y).normalize();
    let right_right = right_face_dir.cross(Vec3::Y).normalize();
    let (i, j) = (1, 3);
    let side = quad(right_face_dir, right_right, Vec3::Y, i, j);
    let got = w[2 * face + (j * n + i) as usize];
    assert!(side > 0.0 || got == 0.0);
    assert!(
        (got - side).abs() < 1e-6 * side.max(1e-9),
        "{got} vs {side}"
    );
}

#[test]
fn no_part_asked_records_no_pass_and_evidence_leaves_the_picture_alone() {
    let half = 6.0;
    let mut data = scene(vec![
        Material::new([0.6, 0.5, 0.4], [0.0; 3]),
        Material::new([0.5; 3], [5.0, 4.0, 3.0]),
    ]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    rect(&mut data, 1, 0.4, [-0.5, -0.5], [0.5, 0.5], 1);
    let cam = camera();
    let lights = [Light::point(Vec3::new(1.0, 2.5, -1.0), Vec3::splat(60.0))];
    let mut rig = Rig::new(&data, [0.1, 0.2, 0.3], true, 16);
    let (plain, none, report) = rig.frame(&cam, &lights, Parts::default());
    assert_eq!(report.illuminant_passes, 0);
    assert_eq!(none, Evidence::default());
    let every = Parts {
        eye_lpv: true,
        ..ALL
    };
    let (with, ev, report) = rig.frame(&cam, &lights, every);
    assert!(report.illuminant_passes > 0);
    let bits = |p: &[[f32; 3]]| {
        p.iter()
            .flatten()
            .map(|v| v.to_bits())
            .collect::<Vec<u32>>()
    };
    assert_eq!(bits(&plain), bits(&with), "evidence changed the picture");
    // Reruns, and a fresh rig, give the same bits.
    let (_, again, _) = rig.frame(&cam, &lights, every);
    let mut fresh = Rig::new(&data, [0.1, 0.2, 0.3], true, 16);
    let (_, third, _) = fresh.frame(&cam, &lights, every);
    for other in [&again, &third] {
        assert_eq!(format!("{ev:?}"), format!("{other:?}"));
        let b = |e: &Evidence| {
            let s = e.surface.unwrap();
            let mut v: Vec<u64> = s.mean.iter().map(|x| x.to_bits()).collect();
            for part in [e.eye_direct, e.eye_lpv_indirect, e.eye_cube_rendered] {
                v.extend(part.unwrap().iter().map(|x| x.to_bits()));
            }
            v
        };
        assert_eq!(b(&ev), b(other));
        assert_eq!(ev.emitter_mask, other.emitter_mask);
    }
}

#[test]
fn eye_cube_leaves_out_the_emission_of_a_lamp_a_punctual_light_stands_in_for() {
    // The same box, its emission flagged as a stand-in's (w = 0): the lamp reaches the eye as
    // its punctual light, so the cube counts only the reflected light (albedo 0: none).
    let mut data = emitting_box([2.0, 3.0, 4.0]);
    data.materials[0].emission[3] = 0.0;
    let cam = Camera {
        position: Vec3::new(0.3, 0.8, 0.4),
        ..camera()
    };
    let mut rig = Rig::new(&data, [0.0; 3], false, 16);
    let parts = Parts {
        eye_cube: true,
        ..Parts::default()
    };
    let (_, ev, _) = rig.frame(&cam, &[], parts);
    assert_eq!(ev.eye_cube_rendered, Some([0.0; 3]));
}

#[test]
fn surface_irradiance_with_indirect_light_adds_the_lpv_irradiance_of_each_pixel() {
    // A floor and a wall under a point light with the LPV on: each pixel's irradiance is the
    // closed-form direct E plus the indirect E the composition found, recovered from the
    // frame's indirect term L = ρ·E/π (constant albedo ρ).
    let half = 3.0;
    let rho = [0.8f32, 0.6, 0.4];
    let mut data = scene(vec![Material::new(rho, [0.0; 3])]);
    rect(&mut data, 1, 0.0, [-half, -1.0], [half, half], 0);
    rect(&mut data, 2, -1.0, [-half, 0.0], [half, 2.0], 0);
    let light = Vec3::new(0.4, 1.5, -0.5);
    let i = Vec3::new(90.0, 80.0, 60.0);
    let cam = Camera {
        position: Vec3::new(0.2, 2.0, 2.5),
        forward: (Vec3::new(0.0, 0.3, -0.8) - Vec3::new(0.2, 2.0, 2.5)).normalize(),
        ..camera()
    };
    let mut rig = Rig::new(&data, [0.0; 3], true, 8);
    let parts = Parts {
        surface_irradiance: true,
        ..Parts::default()
    };
    let (_, ev, report) = rig.frame(&cam, &[Light::point(light, i)], parts);
    assert!(report.vpls > 0);
    let gi = rig.gi.as_ref().unwrap();
    let bytes = rig
        .ctx
        .read_buffer(gi.indirect(), gi.indirect().size())
        .unwrap();
    let indirect: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
    // Σ Y(E)·E and Σ Y(E) with and without the indirect term.
    let (mut full, mut direct_only) = ([0.0f64; 4], [0.0f64; 4]);
    let mut skipped = 0;
    for y in 0..H {
        for x in 0..W {
            let d = ray(&cam, x, y);
            let o = cam.position;
            let floor = hit_rect(o, d, 0.0, [-half, -1.0], [half, half]);
            // The wall z = −1 (x across, y up), facing +z.
            let wall = (d.z < 0.0)
                .then(|| {
                    let t = (-1.0 - o.z) / d.z;
                    let p = o + d * t;
                    let margin = (p.x + half).min(half - p.x).min(p.y).min(2.0 - p.y);
                    (margin >= 0.0).then_some((t, margin))
                })
                .flatten();
            let (t, margin, n) = match (floor, wall) {
                (Some(f), Some(w)) if w.0 < f.0 => (w.0, w.1, Vec3::Z),
                (Some(f), _) => (f.0, f.1, Vec3::Y),
                (None, Some(w)) => (w.0, w.1, Vec3::Z),
                (None, None) => continue,
            };
            if margin < 0.02 {
                skipped += 1;
                continue;
            }
            let p = o + d * t;
            let to = light - p;
            let e_d = i * (n.dot(to) / to.length()).max(0.0) / to.length_squared();
            let k = 3 * (y * W + x) as usize;
            let e_i =
                [0, 1, 2].map(|c| std::f64::consts::PI * indirect[k + c] as f64 / rho[c] as f64);
            let e_d = [e_d.x as f64, e_d.y as f64, e_d.z as f64];
            for (sum, e) in [
                (&mut full, [0, 1, 2].map(|c| e_d[c] + e_i[c])),
                (&mut direct_only, e_d),
            ] {
                let w = luminance(e);
                for c in 0..3 {
                    sum[c] += w * e[c];
                }
                sum[3] += w;
            }
        }
    }
    let mean = |s: [f64; 4]| [0, 1, 2].map(|c| s[c] / s[3]);
    let (want, without) = (mean(full), mean(direct_only));
    let s = ev.surface.unwrap();
    eprintln!(
        "surface irradiance with LPV {:?}; by pixel: direct + indirect {want:?}, direct alone \
         {without:?} ({skipped} edge pixels left out)",
        s.mean
    );
    assert!(skipped < 300, "{skipped}");
    for c in 0..3 {
        // The indirect term matters here (≥ 2 % of the estimate) and is matched to 0.5 %.
        assert!(
            (want[c] - without[c]).abs() >= 0.02 * want[c],
            "{want:?} vs {without:?}"
        );
        assert!(
            (s.mean[c] - want[c]).abs() <= 0.005 * want[c],
            "{:?} vs {want:?}",
            s.mean
        );
    }
}

/// The frame report's per-stage GPU times (`eyelight_gpu::timing`): measured exactly when the
/// device has timestamps between passes; a frame that injects and propagates times every
/// stage it ran; a repeated frame, which skips RSMs, injection and propagation (the
/// renderer's static-frame skip), reports exactly 0 for those stages and still times its
/// direct light and lookup.
#[test]
fn frame_report_carries_per_stage_gpu_times_and_zero_for_skipped_stages() {
    let half = 3.0;
    let mut data = scene(vec![Material::new([0.8, 0.6, 0.4], [0.0; 3])]);
    rect(&mut data, 1, 0.0, [-half, -half], [half, half], 0);
    let cam = Camera {
        position: Vec3::new(0.2, 1.2, 0.9),
        forward: Vec3::new(0.1, -1.0, -0.3).normalize(),
        ..camera()
    };
    let lights = [Light::point(
        Vec3::new(-0.5, 2.0, 0.0),
        Vec3::new(200.0, 180.0, 150.0),
    )];
    let mut rig = Rig::new(&data, [0.0; 3], true, 8);
    let timed = rig.ctx.device.features().contains(
        eyelight_gpu::wgpu::Features::TIMESTAMP_QUERY
            | eyelight_gpu::wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS,
    );
    let (_, _, first) = rig.frame(&cam, &lights, Parts::default());
    let (_, _, second) = rig.frame(&cam, &lights, Parts::default());
    assert_eq!(first.gpu.measured, timed, "{:?}", first.gpu);
    assert_eq!(second.gpu.measured, timed, "{:?}", second.gpu);
    assert_eq!((first.lpv_runs, second.lpv_skips), (1, 1));
    if !timed {
        // Lavapipe, CI's adapter, has timestamps between passes: in CI their absence is a
        // failure, never a pass with the timing part left out.
        assert!(
            std::env::var_os("CI").is_none(),
            "the adapter has no timestamp queries between passes (CI runs lavapipe, which has them)"
        );
        assert_eq!(first.gpu.total_ns(), 0);
        return;
    }
    let g = first.gpu;
    assert!(g.direct_ns > 0 && g.rsm_ns > 0, "{g:?}");
    assert!(g.injection_ns + g.propagation_ns + g.lookup_ns > 0, "{g:?}");
    let s = second.gpu;
    assert_eq!(
        (s.rsm_ns, s.injection_ns, s.propagation_ns),
        (0, 0, 0),
        "{s:?}"
    );
    assert!(s.direct_ns > 0, "{s:?}");
    assert_eq!(s.total_ns(), s.direct_ns + s.lookup_ns);
}
