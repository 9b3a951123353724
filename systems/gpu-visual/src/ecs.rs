//! The visual system for hosts that use bevy_ecs (cargo feature `ecs`):
//! resources and systems a host adds to its own schedule.
//!
//! Behind a feature so that an engine that does not use bevy_ecs does not
//! compile it: the passes and [`VisualSystem`] are plain structs. The
//! systems follow the order of this project's world (`systems/world`: render →
//! measure → advance adaptation → display): [`measure`] (white balance and
//! statistics of the frame the host rendered), [`adapt`] (the adaptation
//! model, advanced by [`VisualDt`]), [`present`] (tone mapping and the draw
//! into [`VisualTarget`]). [`add_systems`] chains them into a schedule in
//! [`VisualSet`]; the host orders the set after its renderer.
//!
//! A failed step does not panic: the error is left in [`VisualHud::error`]
//! and the rest of the frame is skipped.

use bevy_ecs::prelude::*;

use crate::{VisualState, VisualSystem};

/// The visual system of the host's view.
#[derive(Resource)]
pub struct GpuVisual(pub VisualSystem);

/// The frame's time step in seconds (the host's fixed tick).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct VisualDt(pub f64);

/// The colour target the frame is drawn into (`None`: the display buffer
/// only). The host swaps the view each frame (a swap-chain texture).
#[derive(Resource, Default)]
pub struct VisualTarget(pub Option<wgpu::TextureView>);

/// What the last frame left for a HUD, and the last error.
#[derive(Resource, Default, Clone, Debug)]
pub struct VisualHud {
    pub state: Option<VisualState>,
    pub error: Option<String>,
}

/// The set of the three systems, for the host to order.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct VisualSet;

/// White balance and statistics of the host's frame.
pub fn measure(mut v: ResMut<GpuVisual>, dt: Res<VisualDt>, mut hud: ResMut<VisualHud>) {
    hud.error = v.0.measure(dt.0).err().map(|e| e.to_string());
}

/// The adaptation model, advanced by [`VisualDt`].
pub fn adapt(mut v: ResMut<GpuVisual>, dt: Res<VisualDt>, mut hud: ResMut<VisualHud>) {
    if hud.error.is_none() {
        hud.error = v.0.adapt(dt.0).err().map(|e| e.to_string());
    }
}

/// Tone mapping and the draw into [`VisualTarget`].
pub fn present(mut v: ResMut<GpuVisual>, target: Res<VisualTarget>, mut hud: ResMut<VisualHud>) {
    if hud.error.is_some() {
        return;
    }
    match v.0.present(target.0.as_ref()) {
        Ok(s) => hud.state = Some(s.clone()),
        Err(e) => hud.error = Some(e.to_string()),
    }
}

/// Adds [`measure`] → [`adapt`] → [`present`], chained, in [`VisualSet`].
pub fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems((measure, adapt, present).chain().in_set(VisualSet));
}
