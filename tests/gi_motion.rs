//! Contract: the GPU renderer's indirect term holds still at fixed surfaces while the camera
//! moves in a static world. For a camera step of 1 mm the indirect term changes by at most
//! 1 %, and for 1 cm by at most 3 %, on two committed scenes (the Cornell box and the bedroom,
//! 64×48, camera 0, the default LPV fitted to the scene), in the mean relative change over the
//! pixels that see a lit surface in both frames:
//!
//! ```text
//! Δ = Σ_p |Y₁(p) − Y₀(p)| / Σ_p Y₀(p),   p with Y₀(p) > 0 and Y₁(p) > 0
//! ```
//!
//! `Y` the luminance of the indirect term alone (`GpuRenderer::read_indirect`). "At fixed
//! surfaces": the frame is rasterised from the unmoved camera, so every pixel sees the same
//! surface point in both frames, and the LPV passes get the cascades snapped around the moved
//! camera (`FrameInputs::cascades`) — with the geometry volume made of the scene's surface
//! samples these cascades (their grids and the camera their blending is centred on) are all
//! of the camera that the LPV passes read. Comparing the pixels of two rasterised views
//! instead would measure the image's own gradients: at 64×48 a 1 cm sideways step shifts the
//! Cornell box by about a pixel. Steps sideways (along the camera's right axis) and along the
//! view.

use std::path::PathBuf;

use eyelight::renderer::{fit_to_scene, FrameInputs, GpuRenderer, Renderer};
use eyelight_gpu::GiSettings;
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions, Scene};
use glam::Vec3;

fn scene(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes")
        .join(name);
    load_gltf(&path, &LoadOptions::default()).unwrap().scene
}

fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

fn indirect(r: &mut GpuRenderer, sc: &Scene, offset: Vec3) -> Vec<f64> {
    let camera = sc.cameras[0].clone();
    let gi = fit_to_scene(Some(GiSettings::default()), sc, camera.position)
        .unwrap()
        .unwrap();
    let cascades = gi.config.cascades_around(camera.position + offset).unwrap();
    let inputs = FrameInputs {
        camera,
        lights: sc.lights.clone(),
        objects: vec![ObjectPose::IDENTITY; r.objects().names.len()],
        cascades,
        illuminants: Default::default(),
    };
    r.render(&inputs).unwrap();
    r.read_indirect()
        .unwrap()
        .unwrap()
        .into_iter()
        .map(luminance)
        .collect()
}

fn change(a: &[f64], b: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        if *x > 0.0 && *y > 0.0 {
            num += (x - y).abs();
            den += x;
        }
    }
    num / den
}

#[test]
fn a_camera_step_of_1_mm_or_1_cm_barely_moves_the_indirect_light() {
    for name in ["cornell.gltf", "bedroom.gltf"] {
        let sc = scene(name);
        let mut r = GpuRenderer::new(&sc, 64, 48).unwrap();
        let base = indirect(&mut r, &sc, Vec3::ZERO);
        let lit = base.iter().filter(|&&y| y > 0.0).count();
        assert!(lit > base.len() / 4, "{name}: {lit} lit pixels");
        let cam = &sc.cameras[0];
        let right = cam.rotation * Vec3::X;
        let forward = cam.forward();
        for (step, limit) in [(0.001f32, 0.01), (0.01, 0.03)] {
            for dir in [right, forward] {
                let moved = indirect(&mut r, &sc, dir * step);
                let d = change(&base, &moved);
                println!("{name}: {step} m along {dir}: Δ = {d:.5} (limit {limit})");
                assert!(
                    d <= limit,
                    "{name}: {step} m along {dir}: Δ = {d:.4} > {limit}"
                );
            }
        }
    }
}
