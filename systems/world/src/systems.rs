//! The systems of one tick, in the schedule's order (see [`super::schedule`]).

use std::time::Instant;

use bevy_ecs::prelude::*;

use super::clock::SimClock;
use super::components::{CameraState, LightState, ObjectState, StableId};
use super::digest::Fnv1a64;
use super::resources::*;
use super::state;
use super::visual;
use crate::renderer::FrameInputs;

/// 1. Advance the clock by one tick and note whether a cut lies in
///    `(t_prev, t]`.
pub fn advance_clock(mut clock: ResMut<SimClock>, script: Res<Script>, mut cut: ResMut<CutNow>) {
    clock.advance();
    cut.0 = clock
        .prev_t_ns()
        .is_some_and(|p| script.scenario.cut_between(p, clock.t_ns()));
}

/// 2. Animate: camera path, light tracks and events, object tracks, sampled
///    at the tick's time by the scenario.
pub fn animate(
    clock: Res<SimClock>,
    script: Res<Script>,
    mut camera: Query<&mut CameraState>,
    mut lights: Query<&mut LightState>,
    mut objects: Query<&mut ObjectState>,
) {
    let t = clock.t_ns();
    let s = &script.scenario;
    for mut c in &mut camera {
        c.0 = s.camera_at(t, &script.scene);
    }
    let sampled = s.lights_at(t, &script.scene);
    for mut l in &mut lights {
        if let Some(v) = sampled.get(l.index) {
            l.light = v.clone();
        }
    }
    for mut o in &mut objects {
        o.pose = s.object_at(t, &o.name);
    }
}

/// The LPV cascades of the tick, snapped around the camera by
/// [`snap_cascades`] with `config` (the scenario's `stages.renderer`, as the
/// renderer reads it: `crate::renderer::gi_settings_of`).
#[derive(Debug, Default, Resource)]
pub struct SnappedCascades {
    pub config: eyelight_lpv::LpvConfig,
    pub cascades: Vec<eyelight_lpv::Cascade>,
}

/// 2b. Snap the LPV cascades around the animated camera (Kaplanyan &
///     Dachsbacher 2010, §6: each level moves in whole cells of its own
///     size, `eyelight_lpv::LpvConfig::cascades_around`).
pub fn snap_cascades(
    camera: Query<&CameraState>,
    mut snapped: ResMut<SnappedCascades>,
    mut err: ResMut<TickError>,
) {
    let Some(cam) = camera.iter().next() else {
        return;
    };
    match snapped.config.cascades_around(cam.0.position) {
        Ok(c) => snapped.cascades = c,
        Err(e) => {
            err.0
                .get_or_insert_with(|| anyhow::anyhow!("snapping the LPV cascades: {e}"));
        }
    }
}

/// 3. Extract the frame inputs: plain data, in stable-id order; lights that
///    are off (intensity 0) are left out; the illuminant evidence requested
///    is what the eye's estimator reads ([`visual::Eye::request`]).
pub fn extract_inputs(
    snapped: Res<SnappedCascades>,
    request: Res<WhiteBalanceRequest>,
    camera: Query<&CameraState>,
    lights: Query<(&StableId, &LightState)>,
    objects: Query<(&StableId, &ObjectState)>,
    mut inputs: ResMut<Inputs>,
    mut err: ResMut<TickError>,
) {
    let Some(cam) = camera.iter().next() else {
        err.0
            .get_or_insert_with(|| anyhow::anyhow!("the world has no camera"));
        return;
    };
    let mut ls: Vec<_> = lights.iter().collect();
    ls.sort_by_key(|(id, _)| **id);
    let mut os: Vec<_> = objects.iter().collect();
    os.sort_by_key(|(id, _)| **id);
    inputs.0 = Some(FrameInputs {
        camera: cam.0.clone(),
        lights: ls
            .into_iter()
            .filter(|(_, l)| l.light.intensity > 0.0)
            .map(|(_, l)| l.light.clone())
            .collect(),
        objects: os.into_iter().map(|(_, o)| o.pose).collect(),
        cascades: snapped.cascades.clone(),
        illuminants: request.0,
    });
}

/// 4. Render the HDR frame (cd/m²) through the renderer resource.
pub fn render(
    inputs: Res<Inputs>,
    mut renderer: NonSendMut<RendererSlot>,
    mut out: ResMut<Rendered>,
    mut timings: ResMut<Timings>,
    mut err: ResMut<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    let Some(inputs) = &inputs.0 else { return };
    let t0 = Instant::now();
    match renderer.0.render(inputs) {
        Ok(f) => out.0 = Some(f),
        Err(e) => err.0 = Some(e.context("render")),
    }
    timings.render_s = t0.elapsed().as_secs_f64();
}

/// 5. Measure the frame's illuminant (on the GPU path, the whole
///    measurement and the white balance's step: `visual::measure_at`).
pub fn measure(
    clock: Res<SimClock>,
    cut: Res<CutNow>,
    frame: Res<Rendered>,
    mut eye: NonSendMut<EyeSlot>,
    mut out: ResMut<Measured>,
    mut timings: ResMut<Timings>,
    mut err: ResMut<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    let Some(f) = &frame.0 else { return };
    let t0 = Instant::now();
    match visual::measure_at(&mut eye.0, f, clock.dt_s(), cut.0) {
        Ok(m) => out.0 = Some(m),
        Err(e) => err.0 = Some(e.context("measure")),
    }
    timings.measure_s = t0.elapsed().as_secs_f64();
}

/// 6. Advance the temporal white balance one tick to the measured white.
pub fn advance_white_balance(
    clock: Res<SimClock>,
    cut: Res<CutNow>,
    m: Res<Measured>,
    mut eye: NonSendMut<EyeSlot>,
    err: Res<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    if let Some(m) = &m.0 {
        eye.0.balance(m, clock.dt_s(), cut.0);
    }
}

/// 7. Measure the frame's luminance statistics and the adaptation stimulus
///    (of the white-balanced frame in the integrated order).
pub fn measure_luminance(
    frame: Res<Rendered>,
    mut eye: NonSendMut<EyeSlot>,
    mut out: ResMut<Measured>,
    mut timings: ResMut<Timings>,
    mut err: ResMut<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    let (Some(f), Some(m)) = (&frame.0, &mut out.0) else {
        return;
    };
    let t0 = Instant::now();
    if let Err(e) = visual::measure_luminance(&mut eye.0, f, m) {
        err.0 = Some(e.context("measure"));
    }
    timings.measure_s += t0.elapsed().as_secs_f64();
}

/// 8. Advance adaptation one tick to the measured stimulus.
pub fn advance_adaptation(
    clock: Res<SimClock>,
    cut: Res<CutNow>,
    m: Res<Measured>,
    mut eye: NonSendMut<EyeSlot>,
    mut err: ResMut<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    if let Some(m) = &m.0 {
        if let Err(e) = eye.0.adapt(m, clock.dt_s(), cut.0) {
            err.0 = Some(e.context("adapt"));
        }
    }
}

/// 9. Display: white balance and tone mapping with the adapted state, to an
///    8-bit sRGB frame.
pub fn display(
    frame: Res<Rendered>,
    mut eye: NonSendMut<EyeSlot>,
    mut out: ResMut<Displayed>,
    mut timings: ResMut<Timings>,
    mut err: ResMut<TickError>,
) {
    if err.0.is_some() {
        return;
    }
    let Some(f) = &frame.0 else { return };
    let t0 = Instant::now();
    match eye.0.display(f.width, f.height, &f.pixels) {
        Ok(px) => {
            *out = Displayed {
                width: f.width,
                height: f.height,
                pixels: px,
            }
        }
        Err(e) => err.0 = Some(e.context("display")),
    }
    timings.display_s = t0.elapsed().as_secs_f64();
}

/// 10. Digest the simulation state and the world state (see [`super::digest`]).
pub fn digest(
    clock: Res<SimClock>,
    camera: Query<(&StableId, &CameraState)>,
    lights: Query<(&StableId, &LightState)>,
    objects: Query<(&StableId, &ObjectState)>,
    eye: NonSend<EyeSlot>,
    mut out: ResMut<Digests>,
) {
    let prev = *out;
    let mut h = Fnv1a64::default();
    h.word(prev.simulation)
        .word(clock.tick)
        .word(clock.t_ns())
        .word(clock.clock.step_ns);
    // The entities in stable-id order, each as `state` describes it (as a snapshot saves it).
    let mut cams: Vec<_> = camera.iter().collect();
    cams.sort_by_key(|(id, _)| **id);
    for (id, c) in cams {
        h.word(id.0);
        state::camera(&mut h, &mut c.0.clone()).expect("digesting cannot fail");
    }
    let mut ls: Vec<_> = lights.iter().collect();
    ls.sort_by_key(|(id, _)| **id);
    for (id, l) in ls {
        h.word(id.0);
        state::light(&mut h, id.0, &mut l.light.clone()).expect("digesting cannot fail");
    }
    let mut os: Vec<_> = objects.iter().collect();
    os.sort_by_key(|(id, _)| **id);
    for (id, o) in os {
        h.word(id.0);
        let mut pose = o.pose;
        state::object(&mut h, &mut pose).expect("digesting cannot fail");
    }
    let simulation = h.finish();
    let mut h = Fnv1a64::default();
    h.word(prev.world).word(simulation);
    for b in eye.0.state_bits() {
        h.word(b);
    }
    *out = Digests {
        simulation,
        world: h.finish(),
    };
}
