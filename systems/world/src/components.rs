//! The entities of the world: the camera, the scene's lights and its
//! objects, each with a stable id.

use bevy_ecs::prelude::Component;
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{Camera, Light};

/// An id that names an entity the same way in every run: kind in the high
/// 32 bits (1 camera, 2 light, 3 object), the index in the scene (lights in
/// the scene's order, objects in `ObjectIndex` order) in the low 32 bits.
/// Entity ids of bevy are not part of any output or digest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Component)]
pub struct StableId(pub u64);

impl StableId {
    pub const CAMERA: StableId = StableId(1 << 32);
    pub fn light(index: usize) -> StableId {
        StableId((2 << 32) | index as u64)
    }
    pub fn object(index: usize) -> StableId {
        StableId((3 << 32) | index as u64)
    }
}

/// The camera, as the scenario's path sets it at the current tick.
#[derive(Clone, Debug, PartialEq, Component)]
pub struct CameraState(pub Camera);

/// A scene light, sampled at the current tick (intensity 0 while off).
#[derive(Clone, Debug, PartialEq, Component)]
pub struct LightState {
    /// Index in the scene's lights.
    pub index: usize,
    pub light: Light,
}

/// An object of the scene and its pose at the current tick.
#[derive(Clone, Debug, PartialEq, Component)]
pub struct ObjectState {
    /// Index in `ObjectIndex` order (the renderer's object slots).
    pub index: usize,
    pub name: String,
    pub pose: ObjectPose,
}
