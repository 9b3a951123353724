//! The resources of the world: what the scenario gives, and what each
//! system leaves for the next one within a tick.

use bevy_ecs::prelude::Resource;
use eyelight_scene::scenario::Scenario;
use eyelight_scene::Scene;

use super::visual::{Eye, Measurement};
use crate::renderer::{FrameInputs, HdrFrame, IlluminantRequest, ObjectIndex, Renderer};

/// The walkthrough's script and the scene it animates.
#[derive(Resource)]
pub struct Script {
    pub scenario: Scenario,
    pub scene: Scene,
    pub objects: ObjectIndex,
}

/// Whether the current tick is the first after a camera cut (the eye snaps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Resource)]
pub struct CutNow(pub bool);

/// The illuminant evidence every frame must carry: what the eye's
/// estimator reads (fixed for a walkthrough).
#[derive(Clone, Copy, Debug, Default, Resource)]
pub struct WhiteBalanceRequest(pub IlluminantRequest);

/// The frame inputs extracted this tick.
#[derive(Debug, Default, Resource)]
pub struct Inputs(pub Option<FrameInputs>);

/// The renderer (a non-send resource: GPU handles need not be `Send`).
pub struct RendererSlot(pub Box<dyn Renderer>);

/// The HDR frame rendered this tick.
#[derive(Debug, Default, Resource)]
pub struct Rendered(pub Option<HdrFrame>);

/// What the frame measured this tick.
#[derive(Debug, Default, Resource)]
pub struct Measured(pub Option<Measurement>);

/// The observer (a non-send resource: the tone mapper is a trait object).
pub struct EyeSlot(pub Eye);

/// The display frame of this tick: 8-bit sRGB, row-major.
#[derive(Clone, Debug, Default, PartialEq, Eq, Resource)]
pub struct Displayed {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 3]>,
}

/// Wall time of this tick's stages, seconds (reported, never digested).
#[derive(Clone, Copy, Debug, Default, PartialEq, Resource)]
pub struct Timings {
    pub render_s: f64,
    pub measure_s: f64,
    pub display_s: f64,
}

/// This tick's digests (see [`super::digest`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Resource)]
pub struct Digests {
    pub simulation: u64,
    pub world: u64,
}

/// The first error of this tick; later systems do nothing once it is set,
/// and [`super::Walkthrough::step`] returns it.
#[derive(Debug, Default, Resource)]
pub struct TickError(pub Option<anyhow::Error>);
