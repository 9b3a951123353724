//! The bridge from the engine's frame inputs to the CPU path tracer
//! (`eyelight-reference`): the same scene, lights and object poses the
//! renderer gets, with the poses applied to the triangles on the CPU.

use eyelight_reference::{Options, Reference, ReferenceError};
use eyelight_scene::{Scenario, Scene};

use crate::renderer::{pose_matrix, FrameInputs, ObjectIndex, StandIns};

/// `scene` with each object moved by its pose in `inputs` (positions by the
/// pose matrix, normals by its rotation, which is all a pose holds), and the
/// emission of a stand-in's object scaled by its light's dimmer
/// ([`StandIns`]).
pub fn posed_scene(scene: &Scene, inputs: &FrameInputs) -> Scene {
    let index = ObjectIndex::of(scene);
    let mut out = scene.clone();
    // A stand-in's emission follows its light, as in the GPU renderer.
    let mut scales = Vec::new();
    StandIns::of(scene).scales_into(inputs, &mut scales);
    for (m, s) in out.materials.iter_mut().zip(scales) {
        for (e, s) in m.emission.iter_mut().zip(s) {
            *e *= s;
        }
    }
    for mesh in &mut out.meshes {
        let Some(i) = index.names.iter().position(|n| *n == mesh.object) else {
            continue;
        };
        let Some(pose) = inputs.objects.get(i) else {
            continue;
        };
        let m = pose_matrix(pose, index.pivots[i]);
        for p in &mut mesh.positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut mesh.normals {
            *n = (pose.rotation * *n).normalize_or_zero();
        }
    }
    out
}

/// The frame inputs of `scenario` at tick `tick`, sampled as the world
/// samples them (camera path, light tracks with lights that are off left
/// out, object tracks). `None` past the scenario's last tick.
pub fn inputs_at(scenario: &Scenario, scene: &Scene, tick: u64) -> Option<FrameInputs> {
    if tick >= scenario.ticks() {
        return None;
    }
    let t = scenario.clock().time_ns(tick)?;
    let index = ObjectIndex::of(scene);
    Some(FrameInputs {
        camera: scenario.camera_at(t, scene),
        lights: scenario
            .lights_at(t, scene)
            .into_iter()
            .filter(|l| l.intensity > 0.0)
            .collect(),
        objects: index
            .names
            .iter()
            .map(|n| scenario.object_at(t, n))
            .collect(),
        // The path tracer has no cascades; a renderer given these inputs
        // snaps its own around the camera.
        cascades: Vec::new(),
        illuminants: Default::default(),
    })
}

/// A reference render of the frame `inputs` describe (no sample taken yet).
pub fn reference_of(
    scene: &Scene,
    inputs: &FrameInputs,
    width: u32,
    height: u32,
    options: Options,
) -> Result<Reference, ReferenceError> {
    let posed = posed_scene(scene, inputs);
    Reference::new(
        &posed,
        &inputs.lights,
        &inputs.camera,
        width,
        height,
        options,
    )
}

/// FNV-1a 64 of the frame the path tracer gets: the posed scene (triangles,
/// materials, textures), the lights and the camera, through their `Debug`
/// text (every float in its shortest round-trip form, so two frames have
/// one digest only if their values are equal). Partial renders of one frame
/// carry it (the command line's partial files).
pub fn scene_digest(scene: &Scene, inputs: &FrameInputs) -> u64 {
    use std::fmt::Write as _;
    let posed = posed_scene(scene, inputs);
    let mut f = crate::digest::Fnv1a64::default();
    let _ = write!(f, "{posed:?}{:?}{:?}", inputs.lights, inputs.camera);
    f.finish()
}
