//! Scenarios: a walkthrough written in RON — which scene, how long, the
//! tick, the output size, the camera path, what happens to lights and
//! objects, the camera cuts, and the settings of every later stage.
//!
//! Reading is strict: unknown fields are errors, every value is checked as
//! it is read, and an error names the file, line, column and field
//! (`walk.ron:12:19: camera key 3: pitch 95° is beyond ±89.9°`). Times are
//! written in seconds and held as integer nanoseconds ([`Seconds`]); every
//! sampling function takes the time in integer nanoseconds and is a pure
//! function of it, so a 60 Hz and a 120 Hz clock get the same pose at the
//! same time, bit for bit.

pub mod camera;
pub mod changes;
pub mod lights;
pub mod objects;
pub mod stages;
pub mod time;
pub mod track;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use camera::{Aim, CameraKey, CameraKeys, CameraPath, CameraPose};
pub use changes::{StageChange, StageSwitches};
pub use lights::{Dimmer, LightTrack, Switch, Switches};
pub use objects::{ObjectPose, ObjectTrack};
pub use stages::{
    AdaptationSettings, EstimatorName, Gi, ModelName, OperatorName, OrderName, RendererSettings,
    Stages, TonemapSettings, WhiteBalanceSettings, ADAPTATION_MODELS, ESTIMATORS,
    RENDER_ESTIMATORS, TONEMAP_OPERATORS, WHITE_BALANCE_ESTIMATORS, WHITE_BALANCE_ORDERS,
};
pub use time::{step_for_hz, Clock, Seconds, StepNs, DEFAULT_STEP_NS, MAX_TIME_NS, NS_PER_S};
pub use track::{Animate, Interp, Key, Keys, MAX_KEYS};

use crate::model::{Camera, Light, Scene};

/// Largest scenario file, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;
/// Most ticks one scenario may have (`duration / step + 1`): at 60 Hz,
/// about 46 hours.
pub const MAX_TICKS: u64 = 10_000_000;
/// Largest output side, pixels.
pub const MAX_SIDE: u32 = 16384;

/// A scenario, as read from RON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The glTF scene, relative to the scenario file's folder.
    pub scene: PathBuf,
    /// What a viewer should notice (free text, shown in reports).
    #[serde(default)]
    pub description: String,
    /// Length of the walkthrough, seconds (> 0, at most 86 400).
    pub duration: Seconds,
    /// The tick, integer ns; default 16 666 667 (1/60 s, see
    /// [`DEFAULT_STEP_NS`] for the rounding).
    #[serde(default)]
    pub step_ns: StepNs,
    /// Output size (width, height), pixels; default (960, 540).
    #[serde(default)]
    pub resolution: Resolution,
    #[serde(default)]
    pub camera: CameraPath,
    /// Times of camera cuts, seconds: adaptation and white balance snap to
    /// the first frame at or after each (see [`Scenario::cut_between`]).
    #[serde(default)]
    pub cuts: Cuts,
    #[serde(default)]
    pub lights: Vec<LightTrack>,
    #[serde(default)]
    pub objects: Vec<ObjectTrack>,
    #[serde(default)]
    pub stages: Stages,
    /// Changes of the stages' switches in time order (`eyelight view`'s
    /// keys; see [`changes`]); none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<StageChange>,
}

/// Output size in pixels, each side 1-16384.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "(u32, u32)", into = "(u32, u32)")]
pub struct Resolution {
    pub width: u32,
    pub height: u32,
}

impl Default for Resolution {
    fn default() -> Resolution {
        Resolution {
            width: 960,
            height: 540,
        }
    }
}

impl TryFrom<(u32, u32)> for Resolution {
    type Error = String;
    fn try_from((width, height): (u32, u32)) -> Result<Resolution, String> {
        if (1..=MAX_SIDE).contains(&width) && (1..=MAX_SIDE).contains(&height) {
            Ok(Resolution { width, height })
        } else {
            Err(format!(
                "resolution: {width}×{height} has a side outside 1..={MAX_SIDE}"
            ))
        }
    }
}

impl From<Resolution> for (u32, u32) {
    fn from(r: Resolution) -> (u32, u32) {
        (r.width, r.height)
    }
}

/// Cut times in time order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Seconds>", into = "Vec<Seconds>")]
pub struct Cuts(Vec<Seconds>);

impl TryFrom<Vec<Seconds>> for Cuts {
    type Error = String;
    fn try_from(v: Vec<Seconds>) -> Result<Cuts, String> {
        track::check_keys(&v, |s| *s, |_| Interp::Step, false).map_err(|e| format!("cuts: {e}"))?;
        Ok(Cuts(v))
    }
}

impl From<Cuts> for Vec<Seconds> {
    fn from(c: Cuts) -> Vec<Seconds> {
        c.0
    }
}

impl Cuts {
    pub fn new(v: Vec<Seconds>) -> Result<Cuts, String> {
        Cuts::try_from(v)
    }
    pub fn times(&self) -> &[Seconds] {
        &self.0
    }
}

/// A scenario that could not be read or does not fit its scene.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The OS refused the file. The message includes `error`'s text and
    /// returns no `source()` (a message is whole; its cause is printed once).
    #[error("{file}: {error}")]
    Io {
        file: PathBuf,
        error: std::io::Error,
    },
    #[error("{file}: {size} bytes is more than the {limit} bytes a scenario may have")]
    TooLarge {
        file: PathBuf,
        size: u64,
        limit: u64,
    },
    /// A syntax error, an unknown or missing field, or a value out of range.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A value that is fine alone but not with another (`field` names it).
    #[error("{file}:{line}:{column}: {field}: {message}")]
    Invalid {
        file: PathBuf,
        line: usize,
        column: usize,
        field: String,
        message: String,
    },
    /// A track names a light or object the scene lacks.
    #[error("{file}: {field}: the scene has no {kind} named '{}' (it has: {})", .name.escape_debug(), .known.escape_debug())]
    Unbound {
        file: PathBuf,
        field: &'static str,
        kind: &'static str,
        name: String,
        known: String,
    },
}

/// A name from the file as an error message shows it: control characters
/// escaped (a message stays on one line) and cut after 40 characters (a
/// damaged file's "name" can be the rest of the file).
pub(crate) fn shown(name: &str) -> String {
    const MOST: usize = 40;
    let mut out: String = name
        .chars()
        .take(MOST)
        .collect::<String>()
        .escape_debug()
        .to_string();
    if name.chars().nth(MOST).is_some() {
        out.push('…');
    }
    out
}

/// The RON options scenarios are read and written with: `Some(x)` may be
/// written as plain `x`.
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

impl Scenario {
    /// Read a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let io = |error| ScenarioError::Io {
            file: path.into(),
            error,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge {
                file: path.into(),
                size,
                limit: MAX_SCENARIO_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        Scenario::parse(&text, path)
    }

    /// Parse scenario text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge {
                file: file.into(),
                size: text.len() as u64,
                limit: MAX_SCENARIO_BYTES,
            });
        }
        let scenario: Scenario =
            ron_options()
                .from_str(text)
                .map_err(|e| ScenarioError::Parse {
                    file: file.into(),
                    line: e.span.start.line,
                    column: e.span.start.col,
                    message: e.code.to_string(),
                })?;
        scenario.check(text, file)?;
        Ok(scenario)
    }

    /// The scenario as RON text (reads back equal).
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new().struct_names(false);
        ron_options()
            .to_string_pretty(self, config)
            .expect("scenario types serialise")
    }

    /// Cross-field checks; errors point at the field's first appearance.
    fn check(&self, text: &str, file: &Path) -> Result<(), ScenarioError> {
        let invalid = |field: &str, message: String| {
            let (line, column) = locate(text, field);
            ScenarioError::Invalid {
                file: file.into(),
                line,
                column,
                field: field.to_string(),
                message,
            }
        };
        if self.duration.ns() == 0 {
            return Err(invalid("duration", "must be longer than 0 s".into()));
        }
        let ticks = self.clock().ticks_in(self.duration.ns());
        if ticks > MAX_TICKS {
            return Err(invalid(
                "duration",
                format!(
                    "{ticks} ticks of {} ns, more than {MAX_TICKS}",
                    self.step_ns.0
                ),
            ));
        }
        if let Some(f) = self.camera.fov_y_deg {
            if !(f > 0.0 && f < 180.0) {
                return Err(invalid("fov_y_deg", format!("{f}° is not in (0, 180)")));
            }
        }
        self.stages
            .renderer
            .check()
            .map_err(|(field, m)| invalid(field, m))?;
        let ev = self.stages.tonemap.exposure_ev;
        if ev.is_nan() || ev.abs() > 20.0 {
            return Err(invalid(
                "exposure_ev",
                format!("{ev} EV is not in −20..=20"),
            ));
        }
        for track in &self.lights {
            track.check().map_err(|(field, m)| invalid(field, m))?;
        }
        for (i, t) in self.lights.iter().enumerate() {
            if self.lights[..i].iter().any(|u| u.light == t.light) {
                return Err(invalid(
                    "light",
                    format!(
                        "two tracks for light '{}' (merge them)",
                        t.light.escape_debug()
                    ),
                ));
            }
        }
        for (i, c) in self.changes.iter().enumerate() {
            if c.is_empty() {
                return Err(invalid("changes", format!("change {i} changes nothing")));
            }
            if i > 0 && c.t < self.changes[i - 1].t {
                return Err(invalid(
                    "changes",
                    format!("change {i} comes before change {} (keep time order)", i - 1),
                ));
            }
            if c.gi == Some(true) && self.stages.renderer.gi == Gi::Off {
                return Err(invalid(
                    "changes",
                    format!("change {i} turns indirect light on; the renderer has gi: Off"),
                ));
            }
            if c.estimator.is_some() && self.stages.white_balance.estimator.is_none() {
                return Err(invalid(
                    "changes",
                    format!("change {i} changes the estimator of a scenario without white balance"),
                ));
            }
        }
        for (i, t) in self.objects.iter().enumerate() {
            if self.objects[..i].iter().any(|u| u.object == t.object) {
                return Err(invalid(
                    "object",
                    format!(
                        "two tracks for object '{}' (merge them)",
                        t.object.escape_debug()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The scenario's clock.
    pub fn clock(&self) -> Clock {
        Clock {
            step_ns: self.step_ns.0,
        }
    }

    /// Ticks of the walkthrough: 0 to `duration` in steps.
    pub fn ticks(&self) -> u64 {
        self.clock().ticks_in(self.duration.ns())
    }

    /// The scene file, resolved against the scenario's folder.
    pub fn scene_path(&self, scenario_file: &Path) -> PathBuf {
        scenario_file
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.scene)
    }

    /// Check that every light and object a track names is in `scene`, and
    /// that the scene camera exists where the path needs one.
    pub fn check_scene(&self, scene: &Scene, file: &Path) -> Result<(), ScenarioError> {
        for track in &self.lights {
            if scene.light_index(&track.light).is_none() {
                return Err(ScenarioError::Unbound {
                    file: file.into(),
                    field: "lights",
                    kind: "light",
                    name: track.light.clone(),
                    known: scene
                        .lights
                        .iter()
                        .map(|l| l.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
        for track in &self.lights {
            // A track part the light's kind does not use is refused.
            let Some(light) = scene.light_index(&track.light).map(|i| &scene.lights[i]) else {
                continue;
            };
            let unused = match light.kind {
                crate::model::LightKind::Point if !track.direction.is_empty() => Some("direction"),
                crate::model::LightKind::Directional if !track.position.is_empty() => {
                    Some("position")
                }
                _ => None,
            };
            if let Some(field) = unused {
                // The field's place in the file as it is on disk (the
                // scene is checked after the text was parsed).
                let text = std::fs::read_to_string(file).unwrap_or_default();
                let (line, column) = locate(&text, field);
                return Err(ScenarioError::Invalid {
                    file: file.into(),
                    line,
                    column,
                    field: field.to_owned(),
                    message: format!(
                        "light '{}' is a {} light: it has no {field}",
                        shown(&track.light),
                        match light.kind {
                            crate::model::LightKind::Point => "point",
                            _ => "directional",
                        }
                    ),
                });
            }
        }
        for track in &self.objects {
            if !scene.has_object(&track.object) {
                let mut names: Vec<&str> = scene.meshes.iter().map(|m| m.object.as_str()).collect();
                names.dedup();
                return Err(ScenarioError::Unbound {
                    file: file.into(),
                    field: "objects",
                    kind: "object",
                    name: track.object.clone(),
                    known: names.join(", "),
                });
            }
        }
        // Without keys the path is the scene camera's; with keys a scene
        // camera other than the default supplies the near and far planes,
        // so it must exist too.
        if scene.cameras.get(self.camera.scene_camera).is_none()
            && (self.camera.keys.is_empty() || self.camera.scene_camera != 0)
        {
            return Err(ScenarioError::Unbound {
                file: file.into(),
                field: "camera",
                kind: "camera",
                name: format!("#{}", self.camera.scene_camera),
                known: scene
                    .cameras
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        Ok(())
    }

    /// The camera at `t_ns`: the path's pose (or the scene camera's without
    /// keys), the path's field of view (or the scene camera's), the aspect
    /// of the resolution, the scene camera's near and far planes (0.01 m
    /// and infinite without a scene camera).
    pub fn camera_at(&self, t_ns: u64, scene: &Scene) -> Camera {
        let base = scene
            .cameras
            .get(self.camera.scene_camera)
            .cloned()
            .unwrap_or(Camera {
                name: "scenario".into(),
                position: glam::Vec3::ZERO,
                rotation: glam::Quat::IDENTITY,
                yfov: 60f32.to_radians(),
                aspect: None,
                znear: 0.01,
                zfar: None,
            });
        let mut cam = base;
        if let Some(pose) = self.camera.sample(t_ns) {
            cam.position = pose.position;
            cam.rotation = pose.rotation;
        }
        if let Some(f) = self.camera.fov_y_deg {
            cam.yfov = f.to_radians() as f32;
        }
        cam.aspect = Some(self.resolution.width as f32 / self.resolution.height as f32);
        cam
    }

    /// Every scene light at `t_ns`, in the scene's order: a light with a
    /// track is sampled from it, the others are as loaded.
    pub fn lights_at(&self, t_ns: u64, scene: &Scene) -> Vec<Light> {
        scene
            .lights
            .iter()
            .map(|l| match self.lights.iter().find(|t| t.light == l.name) {
                Some(track) => track.sample(t_ns, l),
                None => l.clone(),
            })
            .collect()
    }

    /// The pose of object `name` at `t_ns` (identity without a track).
    pub fn object_at(&self, t_ns: u64, name: &str) -> ObjectPose {
        self.objects
            .iter()
            .find(|o| o.object == name)
            .map(|o| o.sample(t_ns))
            .unwrap_or(ObjectPose::IDENTITY)
    }

    /// Whether a cut lies in `(t_prev_ns, t_ns]`: the frame at `t_ns` is the
    /// first after a cut and the eye snaps to it.
    pub fn cut_between(&self, t_prev_ns: u64, t_ns: u64) -> bool {
        let cuts = &self.cuts.0;
        let first_after = cuts.partition_point(|c| c.ns() <= t_prev_ns);
        cuts.get(first_after).is_some_and(|c| c.ns() <= t_ns)
    }
}

/// Line and column (1-based) of the first `field:` in `text`, or (1, 1).
fn locate(text: &str, field: &str) -> (usize, usize) {
    for (i, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(pos) = line[from..].find(field) {
            let at = from + pos;
            let before_ok = line[..at]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let rest = line[at + field.len()..].trim_start();
            if before_ok && rest.starts_with(':') {
                return (i + 1, line[..at].chars().count() + 1);
            }
            from = at + field.len();
        }
    }
    (1, 1)
}
