//! The walkthrough engine: a deterministic bevy_ecs world advanced one fixed
//! tick at a time by a single-threaded schedule.
//!
//! Systems, in this order (a chain; ambiguity detection is an error):
//! advance clock → animate → snap LPV cascades → extract frame inputs →
//! render → measure the illuminant → advance white balance → measure the
//! luminance → advance adaptation → display → digest (the white balance
//! comes first so that, in the integrated order, adaptation can meter the
//! balanced frame; in the default order the two are independent). Writing outputs is done by the caller after each tick
//! (`eyelight run`), from the resources the tick leaves.
//!
//! [`Walkthrough::save_state`] and [`Walkthrough::restore_state`] carry the
//! world across a snapshot ([`snapshot`]).
//!
//! The eye's steps (measure to display) run on the CPU from the frame read
//! back ([`Walkthrough::new`]) or on the GPU renderer's device from its frame
//! buffer ([`Walkthrough::with_visual`] with `VisualPath::Gpu`), through the
//! same observer; the simulation digest does not depend on the path, the
//! world digest (the eye's state floats) does.

pub mod clock;
pub mod components;
pub mod digest;
pub mod flat;
pub mod lpv_auto;
pub mod probe;
pub mod reference;
pub mod renderer;
pub mod resources;
pub mod snapshot;
pub mod state;
pub mod systems;
pub mod visual;

use std::path::Path;

use anyhow::{Context, Result};
use bevy_ecs::schedule::{IntoScheduleConfigs, Schedule};
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings};
use bevy_ecs::world::World;
use eyelight_scene::scenario::{ObjectPose, Scenario};
use eyelight_scene::{load_gltf, LoadOptions, Scene};

use crate::renderer::{ObjectIndex, Renderer};
use clock::SimClock;
use components::{CameraState, LightState, ObjectState, StableId};
use resources::*;
use snapshot::{Dec, Enc};
use visual::{Eye, EyeReadout, Measurement, VisualPath};

/// The schedule of one tick, in the order above, with ambiguity detection
/// set to error (`initialize` then refuses any pair of conflicting systems
/// without an order).
pub fn schedule() -> Schedule {
    let mut s = Schedule::default();
    s.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..ScheduleBuildSettings::default()
    });
    s.add_systems(
        (
            systems::advance_clock,
            systems::animate,
            systems::snap_cascades,
            systems::extract_inputs,
            systems::render,
            systems::measure,
            systems::advance_white_balance,
            systems::measure_luminance,
            systems::advance_adaptation,
            systems::display,
            systems::digest,
        )
            .chain(),
    );
    s
}

/// A scenario and its scene, loaded and checked.
pub fn load(scenario_file: &Path) -> Result<(Scenario, Scene)> {
    let scenario = Scenario::load(scenario_file)?;
    let scene_file = scenario.scene_path(scenario_file);
    let loaded = load_gltf(
        &scene_file,
        &LoadOptions {
            require_camera: scenario.camera.keys.is_empty(),
            ..LoadOptions::default()
        },
    )
    .with_context(|| format!("{}: its scene", scenario_file.display()))?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", scene_file.display());
    }
    scenario.check_scene(&loaded.scene, scenario_file)?;
    Ok((scenario, loaded.scene))
}

/// Why `scenario`'s visual stages cannot run on the GPU with the CPU's
/// results (`None`: they can; `visual::Eye::gpu_unsupported`); an error for
/// stages the eye refuses on either path.
pub fn gpu_unsupported(scenario: &Scenario) -> Result<Option<String>> {
    let st = &scenario.stages;
    let eye = Eye::new(
        st.adaptation.model.as_str(),
        st.tonemap.operator.as_str(),
        st.tonemap.exposure_ev,
        &st.white_balance,
    )?;
    if !scenario.changes.is_empty() {
        // Switches of the operator, the estimator and frozen adaptation
        // (`eyelight view`'s recorded keys) run on the CPU path's eye.
        return Ok(Some(
            "the scenario's changes switch the eye, which the CPU path does".into(),
        ));
    }
    Ok(eye.gpu_unsupported())
}

/// What one tick leaves for the caller.
#[derive(Clone, Debug)]
pub struct TickRecord {
    pub tick: u64,
    pub t_ns: u64,
    pub cut: bool,
    pub measurement: Measurement,
    pub eye: EyeReadout,
    pub timings: Timings,
    pub digests: Digests,
}

/// The world of one walkthrough and its schedule.
pub struct Walkthrough {
    pub world: World,
    schedule: Schedule,
}

impl Walkthrough {
    /// A world for `scenario` over `scene`, rendered by `renderer`, with
    /// the visual system on the CPU (the specification).
    pub fn new(
        scenario: Scenario,
        scene: Scene,
        renderer: Box<dyn Renderer>,
    ) -> Result<Walkthrough> {
        Walkthrough::with_visual(scenario, scene, renderer, VisualPath::Cpu)
    }

    /// [`Walkthrough::new`] with the visual system on `path`: on
    /// [`VisualPath::Gpu`], the GPU visual system on the renderer's device
    /// reads the renderer's frame buffer (an error for a renderer without
    /// one, or an eye the GPU cannot run: `visual::Eye::gpu_unsupported`),
    /// and the frames are read back only when [`Walkthrough::set_read_back`]
    /// asks.
    pub fn with_visual(
        scenario: Scenario,
        scene: Scene,
        mut renderer: Box<dyn Renderer>,
        path: VisualPath,
    ) -> Result<Walkthrough> {
        let st = &scenario.stages;
        let mut eye = Eye::new(
            st.adaptation.model.as_str(),
            st.tonemap.operator.as_str(),
            st.tonemap.exposure_ev,
            &st.white_balance,
        )?;
        if path == VisualPath::Gpu {
            let frame = renderer
                .device_frame()
                .context("the GPU visual system needs a renderer on the GPU")?;
            eye.use_gpu(&frame)?;
            renderer.set_read_back(false);
        }
        let request = WhiteBalanceRequest(eye.request());
        let mut world = World::new();
        world.spawn((StableId::CAMERA, CameraState(scenario.camera_at(0, &scene))));
        for (i, l) in scene.lights.iter().enumerate() {
            world.spawn((
                StableId::light(i),
                LightState {
                    index: i,
                    light: l.clone(),
                },
            ));
        }
        let objects = ObjectIndex::of(&scene);
        for (i, name) in objects.names.iter().enumerate() {
            world.spawn((
                StableId::object(i),
                ObjectState {
                    index: i,
                    name: name.clone(),
                    pose: ObjectPose::IDENTITY,
                },
            ));
        }
        world.insert_resource(SimClock::new(scenario.clock()));
        // The cascades the renderer expects: the scenario's renderer settings,
        // fitted to the scene as the camera sees it at tick 0.
        world.insert_resource(systems::SnappedCascades {
            config: crate::renderer::scenario_gi(&scenario, &scene)?
                .map(|g| g.config)
                .unwrap_or_default(),
            cascades: Vec::new(),
        });
        world.insert_resource(Script {
            scenario,
            scene,
            objects,
        });
        world.insert_resource(CutNow::default());
        world.insert_resource(request);
        world.insert_resource(Inputs::default());
        world.insert_resource(Rendered::default());
        world.insert_resource(Measured::default());
        world.insert_resource(Displayed::default());
        world.insert_resource(Timings::default());
        world.insert_resource(Digests::default());
        world.insert_resource(TickError::default());
        world.insert_non_send(RendererSlot(renderer));
        world.insert_non_send(EyeSlot(eye));
        let mut schedule = schedule();
        schedule
            .initialize(&mut world)
            .map_err(|e| anyhow::anyhow!("the world's schedule: {e}"))?;
        Ok(Walkthrough { world, schedule })
    }

    /// Run one tick; the first call runs tick 0.
    pub fn step(&mut self) -> Result<TickRecord> {
        self.apply_switches()?;
        self.schedule.run(&mut self.world);
        if let Some(e) = self.world.resource_mut::<TickError>().0.take() {
            let tick = self.world.resource::<SimClock>().tick;
            return Err(e.context(format!("tick {tick}")));
        }
        let clock = *self.world.resource::<SimClock>();
        let measurement = self
            .world
            .resource::<Measured>()
            .0
            .clone()
            .context("the tick measured no frame")?;
        Ok(TickRecord {
            tick: clock.tick,
            t_ns: clock.t_ns(),
            cut: self.world.resource::<CutNow>().0,
            measurement,
            eye: self.world.non_send::<EyeSlot>().0.readout(),
            timings: *self.world.resource::<Timings>(),
            digests: *self.world.resource::<Digests>(),
        })
    }

    /// Set the scenario's switches at the coming tick's time
    /// ([`Scenario::switches_at`]: its `changes`) on the renderer and the
    /// eye, before the tick runs. A pure function of the time, so a resumed
    /// run needs nothing from the snapshot for it; a scenario without
    /// changes is left as it is.
    fn apply_switches(&mut self) -> Result<()> {
        let clock = *self.world.resource::<SimClock>();
        let script = self.world.resource::<Script>();
        if script.scenario.changes.is_empty() {
            return Ok(());
        }
        let tick = if clock.started { clock.tick + 1 } else { 0 };
        let s = script
            .scenario
            .switches_at(tick.saturating_mul(clock.clock.step_ns));
        self.world
            .non_send_mut::<RendererSlot>()
            .0
            .set_indirect(s.gi);
        let mut eye = self.world.non_send_mut::<EyeSlot>();
        let e = &mut eye.0;
        e.set_operator(&s.operator).context("changes")?;
        if let Some(name) = &s.estimator {
            e.set_estimator(name).context("changes")?;
        }
        e.set_frozen(s.freeze_adaptation).context("changes")?;
        let request = e.request();
        self.world.resource_mut::<WhiteBalanceRequest>().0 = request;
        Ok(())
    }

    /// Whether the next ticks read the HDR frame back to the CPU
    /// ([`Walkthrough::rendered`]'s pixels): always on the CPU path, which
    /// meters them; on the GPU path only when asked (a frame to write; the
    /// other ticks' frames stay on the device and their pixels are empty).
    pub fn set_read_back(&mut self, read: bool) {
        let gpu = self.eye().path() == VisualPath::Gpu;
        self.world
            .non_send_mut::<RendererSlot>()
            .0
            .set_read_back(read || !gpu);
    }

    /// The display frame of the last tick.
    pub fn displayed(&self) -> &Displayed {
        self.world.resource::<Displayed>()
    }

    /// The HDR frame of the last tick.
    pub fn rendered(&self) -> Option<&crate::renderer::HdrFrame> {
        self.world.resource::<Rendered>().0.as_ref()
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.world.resource::<Script>().scenario
    }

    /// The eye (adaptation, white balance, tone mapping).
    pub fn eye(&self) -> &Eye {
        &self.world.non_send::<EyeSlot>().0
    }

    /// Write the world's state after the last tick to a snapshot: the clock,
    /// the digests (the chain the next tick continues), every entity's
    /// state by stable id (every float the simulation digest covers) and
    /// the eye's temporal state. Everything else of the world is either the
    /// scenario and its scene (read again on resume) or recomputed by the
    /// next tick before anything reads it (frame inputs, the frames, the
    /// measurement, the cut flag). The renderer keeps no state across ticks
    /// that changes a frame.
    pub fn save_state(&mut self, e: &mut Enc) {
        let clock = *self.world.resource::<SimClock>();
        e.u64(clock.tick)
            .u64(clock.clock.step_ns)
            .u8(clock.started as u8);
        let d = *self.world.resource::<Digests>();
        e.u64(d.simulation).u64(d.world);
        // The entities in stable-id order, each as `state` describes it.
        let mut cams: Vec<_> = self
            .world
            .query::<(&StableId, &CameraState)>()
            .iter(&self.world)
            .map(|(id, c)| (*id, c.0.clone()))
            .collect();
        cams.sort_by_key(|c| c.0);
        e.u64(cams.len() as u64);
        for (id, c) in &mut cams {
            e.u64(id.0);
            state::camera(e, c).expect("writing cannot fail");
        }
        let mut lights: Vec<_> = self
            .world
            .query::<(&StableId, &LightState)>()
            .iter(&self.world)
            .map(|(id, l)| (*id, l.light.clone()))
            .collect();
        lights.sort_by_key(|l| l.0);
        e.u64(lights.len() as u64);
        for (id, l) in &mut lights {
            e.u64(id.0);
            state::light(e, id.0, l).expect("writing cannot fail");
        }
        let mut objects: Vec<_> = self
            .world
            .query::<(&StableId, &ObjectState)>()
            .iter(&self.world)
            .map(|(id, o)| (*id, o.pose))
            .collect();
        objects.sort_by_key(|o| o.0);
        e.u64(objects.len() as u64);
        for (id, p) in &mut objects {
            e.u64(id.0);
            state::object(e, p).expect("writing cannot fail");
        }
        self.eye().save(e);
    }

    /// Restore what [`Walkthrough::save_state`] wrote into this world (made
    /// by [`Walkthrough::new`] for the same scenario and scene); the next
    /// [`Walkthrough::step`] then runs the tick after the snapshot's. An
    /// error says which field does not fit this world.
    pub fn restore_state(&mut self, d: &mut Dec) -> Result<()> {
        let tick = d.u64("tick")?;
        let step_ns = d.u64("step")?;
        let started = d.bool("started flag")?;
        let mut clock = self.world.resource_mut::<SimClock>();
        if step_ns != clock.clock.step_ns {
            anyhow::bail!(
                "its step is {step_ns} ns, the scenario's {} ns",
                clock.clock.step_ns
            );
        }
        clock.tick = tick;
        clock.started = started;
        let digests = Digests {
            simulation: d.u64("simulation digest")?,
            world: d.u64("world digest")?,
        };
        *self.world.resource_mut::<Digests>() = digests;

        // Each record is read over the entity of its id, as `state` describes it; the
        // world changes only once every record has been read.
        let n = d.count(8, "cameras")?;
        let mut q = self.world.query::<(&StableId, &mut CameraState)>();
        let have: Vec<(StableId, eyelight_scene::Camera)> = q
            .iter(&self.world)
            .map(|(id, c)| (*id, c.0.clone()))
            .collect();
        if have.len() != n {
            anyhow::bail!("it has {n} cameras, the world {}", have.len());
        }
        let mut cams = Vec::with_capacity(n);
        for _ in 0..n {
            let id = StableId(d.u64("camera id")?);
            let Some((_, c)) = have.iter().find(|h| h.0 == id) else {
                anyhow::bail!("it has no camera {:#x}", id.0);
            };
            let mut c = c.clone();
            state::camera(d, &mut c)?;
            cams.push((id, c));
        }

        let n = d.count(8, "lights")?;
        let mut q = self.world.query::<(&StableId, &mut LightState)>();
        let have: Vec<(StableId, eyelight_scene::Light)> = q
            .iter(&self.world)
            .map(|(id, l)| (*id, l.light.clone()))
            .collect();
        if have.len() != n {
            anyhow::bail!("it has {n} lights, the scene {}", have.len());
        }
        let mut lights = Vec::with_capacity(n);
        for _ in 0..n {
            let id = StableId(d.u64("light id")?);
            let Some((_, scene)) = have.iter().find(|h| h.0 == id) else {
                anyhow::bail!("it has no light {:#x}", id.0);
            };
            let mut l = scene.clone();
            state::light(d, id.0, &mut l)?;
            if std::mem::discriminant(&l.kind) != std::mem::discriminant(&scene.kind) {
                anyhow::bail!("its light {:#x} is of another kind than the scene's", id.0);
            }
            lights.push((id, l));
        }

        let n = d.count(8, "objects")?;
        let mut q = self.world.query::<(&StableId, &mut ObjectState)>();
        let have: Vec<(StableId, ObjectPose)> =
            q.iter(&self.world).map(|(id, o)| (*id, o.pose)).collect();
        if have.len() != n {
            anyhow::bail!("it has {n} objects, the scene {}", have.len());
        }
        let mut objects = Vec::with_capacity(n);
        for _ in 0..n {
            let id = StableId(d.u64("object id")?);
            let Some((_, p)) = have.iter().find(|h| h.0 == id) else {
                anyhow::bail!("it has no object {:#x}", id.0);
            };
            let mut p = *p;
            state::object(d, &mut p)?;
            objects.push((id, p));
        }

        let mut q = self.world.query::<(&StableId, &mut CameraState)>();
        for (id, mut c) in q.iter_mut(&mut self.world) {
            if let Some((_, s)) = cams.iter().find(|s| s.0 == *id) {
                c.0 = s.clone();
            }
        }
        let mut q = self.world.query::<(&StableId, &mut LightState)>();
        for (id, mut l) in q.iter_mut(&mut self.world) {
            if let Some((_, s)) = lights.iter().find(|s| s.0 == *id) {
                l.light = s.clone();
            }
        }
        let mut q = self.world.query::<(&StableId, &mut ObjectState)>();
        for (id, mut o) in q.iter_mut(&mut self.world) {
            if let Some((_, s)) = objects.iter().find(|s| s.0 == *id) {
                o.pose = *s;
            }
        }
        self.world.non_send_mut::<EyeSlot>().0.restore(d)
    }
}
