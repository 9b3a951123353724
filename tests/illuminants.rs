//! Contract: `GpuRenderer` makes the illuminant evidence a frame asks for
//! (`FrameInputs::illuminants`), only that, and without changing the picture, on whatever
//! adapter the environment selects (lavapipe in CI; no adapter is a failure):
//!
//! - a frame that asks for nothing records no evidence pass (`FrameReport::illuminant_passes`
//!   is 0) and carries none; a frame that asks for every part carries every part, and its
//!   pixels are the same bits as without;
//! - the emitter mask agrees with the CPU path tracer's (`eyelight_reference::eye::
//!   emitter_mask`, five rays per pixel, conservative at an emitter's edge) on the scenario
//!   frame where the camera sees the lamp: each GPU-masked surface pixel is in the CPU mask
//!   and the CPU mask has no more pixels than the GPU's plus its edge pixels;
//! - the two eye-centred estimates agree in colour with each other within 10° on the
//!   orange room (the LPV's L1 SH and the cube map see the same light);
//! - the LPV eye estimate without indirect light is refused with an error naming it;
//! - reruns give the same bits.

use std::path::PathBuf;

use anyhow::{Context, Result};
use eyelight::reference::{inputs_at, posed_scene};
use eyelight::renderer::{FrameIlluminants, FrameInputs, GpuRenderer, IlluminantRequest, Renderer};
use eyelight_reference::eye::emitter_mask;
use eyelight_reference::trace::Tracer;
use eyelight_reference::{Bounces, Emitters};
use eyelight_scene::Scene;

const W: u32 = 96;
const H: u32 = 54;
/// The mask test's frame size: twice the others', for more lamp pixels.
const MASK_W: u32 = 192;
const MASK_H: u32 = 108;

const EVERYTHING: IlluminantRequest = IlluminantRequest {
    eye_lpv: true,
    eye_cube: true,
    surface_irradiance: true,
    emitter_mask: true,
};

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn the_gpu_renderer_makes_the_evidence_asked_for_and_only_that() -> Result<()> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/orange_room.ron");
    let (scenario, scene) = eyelight::world::load(&path)?;
    let mut r = GpuRenderer::new(&scene, W, H)?;
    let tick = scenario.ticks() / 10;
    let mut inputs = inputs_at(&scenario, &scene, tick).context("tick")?;
    let plain = r.render(&inputs)?;
    assert_eq!(plain.report.illuminant_passes, 0);
    assert_eq!(plain.illuminants, FrameIlluminants::default());

    inputs.illuminants = EVERYTHING;
    let with = r.render(&inputs)?;
    assert!(with.report.illuminant_passes > 0);
    let bits = |p: &[[f32; 3]]| p.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&plain.pixels),
        bits(&with.pixels),
        "evidence changed the picture"
    );
    let ev = &with.illuminants;
    let lpv = ev.eye_lpv.context("eye_lpv")?;
    let cube = ev.eye_cube.context("eye_cube")?;
    let surface = ev.surface_irradiance.context("surface_irradiance")?;
    assert_eq!(ev.emitter_mask.len(), (W * H) as usize);
    eprintln!("orange room tick {tick}: eye LPV {lpv:?}, eye cube {cube:?}, surface {surface:?}");
    for v in [lpv, cube, surface] {
        assert!(v.iter().all(|x| x.is_finite() && *x > 0.0), "{v:?}");
    }
    let between = angle(lpv, cube);
    eprintln!("eye LPV vs eye cube: {between:.2}°");
    assert!(between < 10.0, "{between}°");

    // Reruns: the same bits.
    let again = r.render(&inputs)?;
    assert_eq!(format!("{:?}", again.illuminants), format!("{ev:?}"));

    // One part alone: only it.
    inputs.illuminants = IlluminantRequest {
        emitter_mask: true,
        ..IlluminantRequest::default()
    };
    let mask_only = r.render(&inputs)?;
    let m = &mask_only.illuminants;
    assert!(m.eye_lpv.is_none() && m.eye_cube.is_none() && m.surface_irradiance.is_none());
    assert_eq!(m.emitter_mask, ev.emitter_mask);
    Ok(())
}

#[test]
fn the_emitter_mask_agrees_with_the_path_tracers() -> Result<()> {
    // The sky-less scenarios with lamps; the frame (of eight ticks each) that shows the most
    // emitter pixels, at twice the other tests' size.
    const W: u32 = MASK_W;
    const H: u32 = MASK_H;
    let mut best: Option<(usize, Scene, FrameInputs, Vec<bool>)> = None;
    for name in ["orange_room", "bedroom"] {
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenarios/{name}.ron"));
        let (scenario, scene) = eyelight::world::load(&path)?;
        let mut r = GpuRenderer::with_gi(&scene, W, H, None)?;
        for k in 0..8 {
            let tick = scenario.ticks() * k / 8;
            let mut inputs = inputs_at(&scenario, &scene, tick).context("tick")?;
            inputs.illuminants = IlluminantRequest {
                emitter_mask: true,
                ..IlluminantRequest::default()
            };
            let gpu = r.render(&inputs)?.illuminants.emitter_mask;
            let count = gpu.iter().filter(|&&m| m).count();
            if best.as_ref().is_none_or(|(c, ..)| count > *c) {
                best = Some((count, scene.clone(), inputs, gpu));
            }
        }
    }
    let (count, scene, inputs, gpu) = best.context("frames")?;
    assert!(count > 20, "no frame sees a lamp ({count} pixels)");
    let posed = posed_scene(&scene, &inputs);
    let tracer = Tracer::new(&posed, &inputs.lights, Bounces::One, Emitters::StandIns);
    let cpu = emitter_mask(&tracer, &inputs.camera, W, H)?;
    let sky = scene.sky.is_some_and(|s| s.iter().any(|&c| c > 0.0));
    let mut gpu_only = 0;
    let mut cpu_only = 0;
    let mut edge = 0;
    for y in 0..H as usize {
        for x in 0..W as usize {
            let i = y * W as usize + x;
            let near = |dx: isize, dy: isize| {
                let (a, b) = (x as isize + dx, y as isize + dy);
                a >= 0
                    && b >= 0
                    && a < W as isize
                    && b < H as isize
                    && gpu[b as usize * W as usize + a as usize]
            };
            let on_edge = !gpu[i] && (near(-1, 0) || near(1, 0) || near(0, -1) || near(0, 1));
            edge += on_edge as usize;
            gpu_only += (gpu[i] && !cpu[i]) as usize;
            cpu_only += (cpu[i] && !gpu[i] && !on_edge) as usize;
        }
    }
    eprintln!(
        "emitter mask: {count} GPU pixels, {} CPU pixels; {gpu_only} GPU only, {cpu_only} CPU only away from the GPU mask's edge ({edge} edge pixels); sky {sky}",
        cpu.iter().filter(|&&m| m).count()
    );
    assert!(
        !sky,
        "the orange room has no sky: its mask is the lamp alone"
    );
    assert_eq!(gpu_only, 0);
    assert_eq!(cpu_only, 0);
    Ok(())
}

#[test]
fn the_lpv_eye_estimate_without_indirect_light_is_refused() -> Result<()> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/orange_room.ron");
    let (scenario, scene) = eyelight::world::load(&path)?;
    let mut r = GpuRenderer::with_gi(&scene, W, H, None)?;
    let mut inputs = inputs_at(&scenario, &scene, 0).context("tick")?;
    inputs.illuminants = IlluminantRequest {
        eye_lpv: true,
        ..IlluminantRequest::default()
    };
    let err = r.render(&inputs).expect_err("eye_lpv without gi");
    assert!(err.to_string().contains("eye_lpv"), "{err}");
    // The cube map needs no LPV: the frame's own (direct) shading.
    inputs.illuminants = IlluminantRequest {
        eye_cube: true,
        ..IlluminantRequest::default()
    };
    assert!(r.render(&inputs)?.illuminants.eye_cube.is_some());
    Ok(())
}
