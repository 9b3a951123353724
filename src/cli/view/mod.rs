//! `eyelight view [SCENARIO.ron | SCENE.gltf]`: a window onto the
//! walkthrough's world, walked with the keyboard and the mouse.
//!
//! The world is the one `eyelight run` steps (`crate::world`): fixed ticks
//! of the scenario's `step_ns`, its lights, events and object tracks
//! playing, the eye adapting. The viewer owns the camera: before each tick
//! it sets the scenario's camera path to one `YawPitch` key at the tick's
//! time (the walker's pose, [`script::Walker`]), so the world samples the
//! pose exactly, and it keeps every key. `--record` writes those keys (one
//! per tick, `interp: Step`) into a copy of the scenario: sampled at tick k,
//! a `Step` key list returns key k's values bit for bit, so `eyelight run`
//! of the recorded walk steps the same world (the same simulation digests).
//!
//! The tick clock: live, the wall time between frames is accumulated and
//! whole ticks run (none for a fast frame, several for a slow one, at most
//! [`MAX_CATCH_UP`]: a world slower than real time falls behind instead of
//! piling up); with `--input-script`, one tick per frame, the script's
//! events applied before their tick, so nothing depends on wall time.

pub mod hud;
pub mod script;
pub mod window;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Args;
use eyelight_hdr::write_atomic;
use eyelight_scene::scenario::stages::{TONEMAP_OPERATORS, WHITE_BALANCE_ESTIMATORS};
use eyelight_scene::scenario::{
    Aim, CameraKey, CameraKeys, EstimatorName, Gi, Interp, OperatorName, Scenario, Seconds,
    StageChange,
};
use eyelight_scene::{load_gltf, LoadOptions, Scene};

use super::render::parse_size;
use super::run::DEFAULT_SCENARIO;
use crate::world::resources::Script;
use crate::world::{self, TickRecord, Walkthrough};
use script::{Event, InputScript, Key, Walker};

/// Ticks one frame runs at most (live clock).
pub const MAX_CATCH_UP: u64 = 4;

/// How long a view of a bare glTF scene may be recorded, seconds.
const SCENE_DURATION_S: f64 = 3600.0;

#[derive(Debug, Args)]
#[command(after_help = "Keys: W A S D or the arrows move (1.4 m/s; Shift ×3), \
drag with the left mouse button to look (0.1°/px), F fly mode on/off (Space up, C down; \
walking keeps the eye height), H the HUD on/off, G indirect light (GI) on/off, O the next \
tone-mapping operator, B the next white-balance estimator, P freeze/unfreeze adaptation \
(G, O, B and P are recorded as the scenario's changes), Escape closes. The window shows the \
display frames of the scenario's fixed-timestep world; --record writes the walk as a \
scenario that `eyelight run` replays with the same per-tick simulation digests.")]
pub struct ViewArgs {
    /// A scenario (RON) or a glTF scene (.gltf; shown under the default
    /// stages, its first camera's pose to start from) [default:
    /// assets/scenarios/cloister.ron].
    pub input: Option<PathBuf>,
    /// Drive the view by a script of input events per tick (see
    /// docs/commands/view.md); the tick clock is then the script's: one
    /// tick per frame, no wall time.
    #[arg(long, value_name = "FILE")]
    pub input_script: Option<PathBuf>,
    /// Quit after N ticks [default: with --input-script, its last event's
    /// tick + 1; live, when the window is closed].
    #[arg(long, value_name = "N")]
    pub ticks: Option<u64>,
    /// Write the window's picture after tick N (the display frame, with the
    /// HUD if it is on) as an 8-bit sRGB PNG.
    #[arg(long, num_args = 2, value_names = ["N", "OUT.png"])]
    pub screenshot_at: Vec<String>,
    /// Write the walk as a scenario (a camera key per tick) when the view
    /// ends (also on close or a lost surface); `eyelight run FILE` replays it.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Frame size in pixels, WIDTHxHEIGHT [default: the scenario's].
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Start with the HUD shown.
    #[arg(long)]
    pub hud: bool,
    /// Keep the world's clock running while the window is minimised
    /// (default: a minimised window pauses it).
    #[arg(long)]
    pub tick_minimised: bool,
}

/// The live tick clock: wall time owed to the world, run as whole ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TickClock {
    /// Wall time not yet run as ticks, ns (less than a step after each
    /// [`TickClock::due`]).
    pub owed_ns: u64,
}

impl TickClock {
    /// The ticks due after `elapsed_ns` more wall time with ticks of
    /// `step_ns`: ⌊(owed + elapsed) / step⌋, the rest owed; more than
    /// [`MAX_CATCH_UP`] run as that many and the rest is dropped.
    pub fn due(&mut self, elapsed_ns: u64, step_ns: u64) -> u64 {
        let owed = self.owed_ns.saturating_add(elapsed_ns);
        let n = owed / step_ns.max(1);
        self.owed_ns = if n > MAX_CATCH_UP {
            0
        } else {
            owed - n * step_ns
        };
        n.min(MAX_CATCH_UP)
    }
}

/// What `--screenshot-at` asks for.
#[derive(Clone, Debug)]
pub struct Screenshot {
    pub tick: u64,
    pub path: PathBuf,
}

/// The walk so far: the world, the walker, the keys for the recording.
pub struct Session {
    pub walk: Walkthrough,
    /// The scenario as loaded (the recording's template).
    base: Scenario,
    /// The scene file, absolute (the recording names it so).
    scene_file: PathBuf,
    keys: Vec<CameraKey>,
    pub walker: Walker,
    step_ns: u64,
    /// The tick the next [`Session::tick`] runs.
    pub next_tick: u64,
    pub last: Option<TickRecord>,
}

impl Session {
    /// Run the next tick: `events` applied, the walker moved over the step
    /// before it, its pose the tick's camera key.
    pub fn tick(&mut self, events: impl IntoIterator<Item = Event>) -> Result<&TickRecord> {
        let t = self
            .next_tick
            .checked_mul(self.step_ns)
            .filter(|t| *t <= eyelight_scene::scenario::MAX_TIME_NS)
            .context("the walk is longer than a scenario may be")?;
        for e in events {
            if let Some(k) = self.walker.apply(e) {
                self.switch(k, t);
            }
        }
        if self.next_tick > 0 {
            self.walker.advance(self.step_ns as f64 * 1e-9);
        }
        let key = CameraKey {
            t: Seconds(t),
            position: self.walker.position,
            aim: Aim::YawPitch(self.walker.yaw_deg, self.walker.pitch_deg),
            interp: Interp::Step,
        };
        let keys = CameraKeys::new(vec![key.clone()]).map_err(|e| anyhow::anyhow!("{e}"))?;
        self.walk
            .world
            .resource_mut::<Script>()
            .scenario
            .camera
            .keys = keys;
        self.keys.push(key);
        let r = self.walk.step()?;
        println!(
            "tick {} sim_digest {:016x} world_digest {:016x}",
            r.tick, r.digests.simulation, r.digests.world
        );
        self.next_tick += 1;
        Ok(self.last.insert(r))
    }

    /// A switch key pressed before the tick at `t_ns`: a change of the
    /// scenario's switches from then on (in the world's scenario, so that
    /// the tick sees it, and in the recording's). Indirect light in a
    /// scenario with `gi: Off`, and the estimator of one without white
    /// balance, have nothing to switch: the key does nothing. The operator
    /// and estimator keys step through `eyelight tonemap --op`'s and
    /// `eyelight balance --estimator`'s lists in order (with
    /// `downsample` ≠ 1, the filtered estimators only).
    fn switch(&mut self, key: Key, t_ns: u64) {
        let now = self.walk.scenario().switches_at(t_ns);
        let next = |list: &[&'static str], current: Option<&str>| -> &'static str {
            let i = current.and_then(|c| list.iter().position(|n| *n == c));
            list[i.map_or(0, |i| (i + 1) % list.len())]
        };
        let mut c = StageChange {
            t: Seconds(t_ns),
            gi: None,
            operator: None,
            estimator: None,
            freeze_adaptation: None,
        };
        match key {
            Key::Gi if self.base.stages.renderer.gi != Gi::Off => c.gi = Some(!now.gi),
            Key::Operator => {
                c.operator = OperatorName::new(next(TONEMAP_OPERATORS, Some(&now.operator))).ok()
            }
            Key::Estimator if now.estimator.is_some() => {
                let filtered = ["general-grey-world", "grey-edge", "grey-edge-2"];
                let list: &[&'static str] = if self.base.stages.white_balance.downsample != 1 {
                    &filtered
                } else {
                    WHITE_BALANCE_ESTIMATORS
                };
                c.estimator = EstimatorName::new(next(list, now.estimator.as_deref())).ok();
            }
            Key::Freeze => c.freeze_adaptation = Some(!now.freeze_adaptation),
            _ => return,
        }
        if c.is_empty() {
            return;
        }
        let changes = &mut self
            .walk
            .world
            .resource_mut::<Script>()
            .into_inner()
            .scenario
            .changes;
        let at = changes.partition_point(|x| x.t <= c.t);
        changes.insert(at, c);
    }

    /// The walk so far as a scenario: the loaded one with the camera path
    /// replaced by the keys of every tick run, the duration ending at the
    /// last, the scene named by its absolute path.
    pub fn recorded(&self) -> Result<Scenario> {
        if self.keys.len() < 2 {
            bail!(
                "{} tick(s) ran: a scenario needs at least 2 (a duration > 0)",
                self.keys.len()
            );
        }
        let mut s = self.base.clone();
        s.scene = self.scene_file.clone();
        s.changes = self.walk.scenario().changes.clone();
        s.duration = Seconds(self.keys.last().map_or(0, |k| k.t.ns()));
        s.camera.keys = CameraKeys::new(self.keys.clone()).map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(s)
    }

    /// Write [`Session::recorded`] to `path` atomically, checked to read
    /// back equal.
    pub fn write_recording(&self, path: &Path) -> Result<()> {
        let s = self
            .recorded()
            .with_context(|| format!("{}", path.display()))?;
        let text = format!(
            "// A walk recorded by `eyelight view`: one camera key per tick.\n{}\n",
            s.to_ron()
        );
        let back = Scenario::parse(&text, path)?;
        if back != s {
            bail!("{}: the recording does not read back equal", path.display());
        }
        write_atomic(path, text.as_bytes())?;
        eprintln!("{}: {} ticks recorded", path.display(), self.keys.len());
        Ok(())
    }
}

/// A scenario for a bare glTF scene: the default stages, an hour long.
fn scene_scenario(file: &Path) -> Result<(Scenario, Scene)> {
    let name = file
        .file_name()
        .with_context(|| format!("{}: not a file path", file.display()))?;
    let text = format!(
        "(scene: {:?}, duration: {SCENE_DURATION_S})",
        name.to_string_lossy()
    );
    let scenario = Scenario::parse(&text, file)?;
    let loaded = load_gltf(file, &LoadOptions::default())?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", file.display());
    }
    Ok((scenario, loaded.scene))
}

fn parse_screenshot(args: &ViewArgs) -> Result<Option<Screenshot>> {
    match args.screenshot_at.as_slice() {
        [] => Ok(None),
        [n, path] => {
            let tick = n
                .parse()
                .map_err(|_| anyhow::anyhow!("--screenshot-at {n}: not a tick number"))?;
            Ok(Some(Screenshot {
                tick,
                path: PathBuf::from(path),
            }))
        }
        _ => bail!("--screenshot-at takes a tick and a file"),
    }
}

pub fn run(args: &ViewArgs) -> Result<ExitCode> {
    let file = args
        .input
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_SCENARIO));
    let gltf = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"));
    let (mut scenario, scene) = if gltf {
        scene_scenario(&file)?
    } else {
        world::load(&file)?
    };
    let script = match &args.input_script {
        Some(p) => Some(InputScript::load(p)?),
        None => None,
    };
    let shot = parse_screenshot(args)?;
    if args.ticks == Some(0) {
        bail!("--ticks 0: run at least one tick");
    }
    let ticks = args.ticks.or(script.as_ref().map(|s| s.last_tick() + 1));
    if let (Some(s), Some(n)) = (&shot, ticks) {
        if s.tick >= n {
            bail!(
                "--screenshot-at {}: the view runs ticks 0 to {}",
                s.tick,
                n - 1
            );
        }
    }
    // Outputs are checked before any work (a window, a device).
    for p in shot.iter().map(|s| &s.path).chain(args.record.iter()) {
        eyelight_hdr::check_output(p)?;
    }
    // `gi: Auto`: resolved from the scene's measured front, as `eyelight run`
    // does; the recording carries the resolved settings.
    if let Some(c) = crate::lpv_auto::resolve_scenario(&file, &mut scenario)? {
        eprintln!("{}", c.explain());
    }
    if let Some((w, h)) = args.size {
        scenario.resolution.width = w;
        scenario.resolution.height = h;
    }
    let scene_file = scenario.scene_path(&file);
    let scene_file = std::fs::canonicalize(&scene_file).unwrap_or(scene_file);
    let start = scenario.camera_at(0, &scene);
    let (yaw, pitch) = eyelight_scene::scenario::camera::yaw_pitch_of(
        (start.rotation.as_dquat() * glam::DVec3::NEG_Z).normalize_or_zero(),
    );
    // The scenario's first key as written where it has one (f64), else the
    // pose it samples to.
    let mut walker = match scenario.camera.keys.keys().first() {
        Some(k) if k.t.ns() == 0 => match k.aim {
            Aim::YawPitch(y, p) => Walker::new(k.position, y, p),
            Aim::LookAt(_) => Walker::new(k.position, yaw.to_degrees(), pitch.to_degrees()),
        },
        _ => Walker::new(
            start.position.as_dvec3().to_array(),
            yaw.to_degrees(),
            pitch.to_degrees(),
        ),
    };
    walker.hud = args.hud;
    let present = window::Options {
        file: file.clone(),
        ticks,
        screenshot: shot,
        record: args.record.clone(),
        tick_minimised: args.tick_minimised,
    };
    window::show(present, script, |ctx| {
        let gi = crate::renderer::scenario_gi(&scenario, &scene)?;
        if let Some(g) = &gi {
            g.config
                .validate()
                .and(g.propagation.validate())
                .with_context(|| format!("{}: stages.renderer", file.display()))?;
        }
        let (w, h) = (scenario.resolution.width, scenario.resolution.height);
        let r = crate::renderer::GpuRenderer::on_context(
            ctx,
            &scene,
            w,
            h,
            gi,
            eyelight_gpu::ShadowSettings::default(),
        )
        .with_context(|| format!("{}: cannot set up the renderer", file.display()))?;
        let step_ns = scenario.clock().step_ns;
        let base = scenario.clone();
        let walk = Walkthrough::new(scenario, scene, Box::new(r))?;
        Ok(Session {
            walk,
            base,
            scene_file,
            keys: Vec::new(),
            walker,
            step_ns,
            next_tick: 0,
            last: None,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_ticks_run_from_accumulated_wall_time() {
        let step = 16_666_667; // 60 Hz
        let mut c = TickClock::default();
        // A fast frame (5 ms) runs none; three of them make 15 ms, still none;
        // a fourth crosses one step.
        for _ in 0..3 {
            assert_eq!(c.due(5_000_000, step), 0);
        }
        assert_eq!(c.due(5_000_000, step), 1);
        assert_eq!(c.owed_ns, 20_000_000 - step);
        // A slow frame (60 ms) runs three ticks (50 000 001 ns), the rest owed.
        let mut c = TickClock::default();
        assert_eq!(c.due(60_000_000, step), 3);
        assert_eq!(c.owed_ns, 9_999_999);
        // A stall of a second runs MAX_CATCH_UP ticks and owes nothing.
        let mut c = TickClock::default();
        assert_eq!(c.due(1_000_000_000, step), MAX_CATCH_UP);
        assert_eq!(c.owed_ns, 0);
    }
}
