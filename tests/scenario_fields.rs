//! Contract: every field of a scenario is either read or refused — none is
//! silently ignored. The test walks every field name the scenario format
//! writes (`Scenario::to_ron` of a scenario that sets them all) and, for
//! each, changes it in the text and checks that either loading or building
//! the world refuses it with one line naming it, or what the world does
//! changes: what the renderer is asked for (camera, lights, objects, LPV
//! cascades, illuminant evidence), the LPV settings it is built with, the
//! frame size, the ticks, the cuts, the eye's state and the display frames.
//!
//! Why: a scenario said `resolution: (960, 540)` and `eyelight run`
//! rendered 320×180 because a default replaced it; the format must not
//! promise what the engine does not do.

use std::cell::RefCell;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use anyhow::{Context, Result};
use eyelight::renderer::{gi_settings_of, FrameInputs, HdrFrame, Renderer};
use eyelight::world::flat::FlatRenderer;
use eyelight::world::Walkthrough;
use eyelight_scene::scenario::Scenario;
use eyelight_scene::{load_gltf, LoadOptions};

/// A scenario that sets every field, on the corridor scene (a point light,
/// two directional lights, objects, a camera).
const BASE: &str = r#"(
    scene: "../scenes/corridor.gltf",
    description: "every field",
    duration: 1.0,
    step_ns: 100000000,
    resolution: (12, 8),
    camera: (
        scene_camera: 0,
        fov_y_deg: 50.0,
        keys: [
            (t: 0.0, position: (0.0, 1.6, -1.0), aim: YawPitch(0.0, -2.0), interp: Smooth),
            (t: 1.0, position: (0.0, 1.6, -4.0), aim: YawPitch(5.0, 0.0), interp: Linear),
        ],
    ),
    cuts: [0.5],
    lights: [
        (
            light: "corridor_lamp",
            on: true,
            events: [Off(0.3), On(0.6)],
            dimmer: [(t: 0.0, value: 1.0, interp: Linear), (t: 1.0, value: 0.5, interp: Linear)],
            color: [(t: 0.0, value: Kelvin(5000.0), interp: Step)],
            position: [(t: 0.0, value: (0.0, 2.5, -2.0), interp: Linear)],
        ),
        (
            light: "sun",
            direction: [(t: 0.0, value: (-0.5, -0.8, 0.3), interp: Linear)],
        ),
    ],
    objects: [
        (
            object: "planters",
            translation: [(t: 0.0, value: (0.0, 0.0, 0.0), interp: Linear), (t: 1.0, value: (0.0, 0.1, 0.0), interp: Linear)],
            rotation: [(t: 0.0, value: (0.0, 0.0, 0.0), interp: Linear), (t: 1.0, value: (0.0, 10.0, 0.0), interp: Linear)],
        ),
    ],
    stages: (
        renderer: (gi: Lpv, cascades: 2, grid: 16, iterations: 4, occlusion: false, dampening: false, rsm_size: 32, lpv_budget: None),
        adaptation: (model: "exponential"),
        tonemap: (operator: "photographic", exposure_ev: 0.5),
        white_balance: (estimator: "grey-world", mask_emitters: true, downsample: 1, order: "balance-then-tonemap"),
    ),
    changes: [
        (t: 0.3, gi: false, operator: "agx"),
        (t: 0.5, freeze_adaptation: true),
    ],
)"#;

/// The renderer of the test: the flat test renderer's frame times a colour
/// pattern (so that the white-balance estimators see edges), with an
/// emitter in column 0 that the emitter mask marks when asked; it logs
/// every request.
struct Probe {
    flat: FlatRenderer,
    log: Rc<RefCell<String>>,
}

impl Renderer for Probe {
    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame> {
        let _ = writeln!(self.log.borrow_mut(), "{inputs:?}");
        let mut f = self.flat.render(inputs)?;
        let w = f.width as usize;
        for (i, p) in f.pixels.iter_mut().enumerate() {
            let (x, y) = (i % w, i / w);
            let tint = match (x + 2 * y) % 3 {
                0 => [1.0, 0.4, 0.3],
                1 => [0.3, 1.0, 0.5],
                _ => [0.6, 0.5, 1.2],
            };
            *p = [p[0] * tint[0], p[1] * tint[1], p[2] * tint[2]];
            if x == 0 {
                *p = [300.0, 200.0, 40.0];
            }
        }
        if inputs.illuminants.emitter_mask {
            f.illuminants.emitter_mask = (0..f.pixels.len()).map(|i| i % w == 0).collect();
        }
        Ok(f)
    }
}

/// Where the scenario text pretends to live (its scene resolves from here).
fn file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fields.ron")
}

/// Everything the engine does with a scenario text, as one string; or the
/// error that refused it.
fn fingerprint(text: &str) -> Result<String> {
    let file = file();
    let sc = Scenario::parse(text, &file)?;
    let scene = load_gltf(
        &sc.scene_path(&file),
        &LoadOptions {
            require_camera: sc.camera.keys.is_empty(),
            ..LoadOptions::default()
        },
    )
    .context("its scene")?
    .scene;
    sc.check_scene(&scene, &file)?;
    let mut fp = format!(
        "{}\n{} ticks, {:?}\n{:?}\n",
        sc.description,
        sc.ticks(),
        sc.clock(),
        gi_settings_of(&sc.stages.renderer)
    );
    let (w, h) = (sc.resolution.width, sc.resolution.height);
    let log = Rc::new(RefCell::new(String::new()));
    let probe = Probe {
        flat: FlatRenderer {
            width: w,
            height: h,
        },
        log: log.clone(),
    };
    let ticks = sc.ticks();
    let mut walk = Walkthrough::new(sc, scene, Box::new(probe))?;
    for _ in 0..ticks {
        let r = walk.step()?;
        let d = walk.displayed();
        let _ = writeln!(
            fp,
            "{} {} {:016x} {:016x} {:?} {:?} {:?} {}×{} {:?}",
            r.tick,
            r.cut,
            r.digests.simulation,
            r.digests.world,
            r.eye,
            r.measurement.white_estimate,
            r.measurement.adapting,
            d.width,
            d.height,
            d.pixels
        );
    }
    fp.push_str(&log.borrow());
    Ok(fp)
}

/// What a change of one field must do.
enum Expect {
    /// Change what the engine does.
    Read,
    /// Be refused with an error whose text contains this.
    Refused(&'static str),
}

/// Every field name with one change of it (`from` → `to` in [`BASE`], the
/// first occurrence) and what it must do.
const CHANGES: &[(&str, &str, &str, Expect)] = &[
    ("scene", "corridor.gltf", "missing.gltf", Expect::Refused("missing.gltf")),
    ("description", "every field", "another", Expect::Read),
    ("duration", "duration: 1.0", "duration: 0.8", Expect::Read),
    ("step_ns", "100000000", "50000000", Expect::Read),
    ("resolution", "(12, 8)", "(16, 8)", Expect::Read),
    ("camera", "    camera: (\n        scene_camera: 0,\n        fov_y_deg: 50.0,\n", "    camera: (\n", Expect::Read),
    ("scene_camera", "scene_camera: 0", "scene_camera: 1", Expect::Refused("camera")),
    ("fov_y_deg", "fov_y_deg: 50.0", "fov_y_deg: 70.0", Expect::Read),
    ("keys", "(t: 1.0, position: (0.0, 1.6, -4.0)", "(t: 1.0, position: (0.0, 1.6, -5.0)", Expect::Read),
    ("t", "(t: 1.0, position", "(t: 0.9, position", Expect::Read),
    ("position", "(0.0, 1.6, -4.0)", "(0.5, 1.6, -4.0)", Expect::Read),
    ("aim", "YawPitch(0.0, -2.0)", "YawPitch(20.0, -2.0)", Expect::Read),
    ("interp", "interp: Smooth", "interp: Linear", Expect::Read),
    ("cuts", "cuts: [0.5]", "cuts: [0.4]", Expect::Read),
    ("lights", "light: \"sun\"", "light: \"moon\"", Expect::Refused("moon")),
    ("light", "light: \"corridor_lamp\"", "light: \"sky\"", Expect::Refused("sky")),
    ("on", "on: true", "on: false", Expect::Read),
    ("events", "Off(0.3)", "Off(0.2)", Expect::Read),
    ("dimmer", "value: 0.5", "value: 0.25", Expect::Read),
    ("value", "value: 1.0, interp", "value: 0.7, interp", Expect::Read),
    ("color", "Kelvin(5000.0)", "Kelvin(3000.0)", Expect::Read),
    ("direction", "(-0.5, -0.8, 0.3)", "(-0.2, -0.8, 0.3)", Expect::Read),
    ("objects", "object: \"planters\"", "object: \"fountain\"", Expect::Refused("fountain")),
    ("object", "object: \"planters\"", "object: \"court_walls\"", Expect::Read),
    ("translation", "(0.0, 0.1, 0.0)", "(0.0, 0.3, 0.0)", Expect::Read),
    ("rotation", "(0.0, 10.0, 0.0)", "(0.0, 30.0, 0.0)", Expect::Read),
    ("stages", "adaptation: (model: \"exponential\")", "adaptation: (model: \"exponential\"), extra: ()", Expect::Refused("extra")),
    ("renderer", "(gi: Lpv, cascades: 2, grid: 16, iterations: 4, occlusion: false, dampening: false, rsm_size: 32, lpv_budget: None)", "()", Expect::Read),
    ("gi", "gi: Lpv, cascades: 2, grid: 16, iterations: 4, occlusion: false, dampening: false, rsm_size: 32", "gi: Off", Expect::Read),
    ("cascades", "cascades: 2", "cascades: 3", Expect::Read),
    ("grid", "grid: 16", "grid: 8", Expect::Read),
    ("iterations", "iterations: 4", "iterations: 2", Expect::Read),
    ("occlusion", "occlusion: false", "occlusion: true", Expect::Read),
    ("dampening", "dampening: false", "dampening: true", Expect::Read),
    ("rsm_size", "rsm_size: 32", "rsm_size: 64", Expect::Read),
    ("lpv_budget", "lpv_budget: None", "lpv_budget: 0.2", Expect::Refused("lpv_budget")),
    ("adaptation", "adaptation: (model: \"exponential\")", "adaptation: ()", Expect::Read),
    ("model", "model: \"exponential\"", "model: \"krawczyk\"", Expect::Read),
    ("tonemap", "tonemap: (operator: \"photographic\", exposure_ev: 0.5)", "tonemap: ()", Expect::Read),
    ("operator", "\"photographic\"", "\"reinhard\"", Expect::Read),
    ("exposure_ev", "exposure_ev: 0.5", "exposure_ev: 1.0", Expect::Read),
    ("white_balance", "white_balance: (estimator: \"grey-world\", mask_emitters: true, downsample: 1, order: \"balance-then-tonemap\")", "white_balance: ()", Expect::Read),
    ("estimator", "\"grey-world\"", "\"white-patch\"", Expect::Read),
    ("mask_emitters", "mask_emitters: true", "mask_emitters: false", Expect::Read),
    // Read by the filtered estimators (tests/world_white_balance.rs runs
    // grey-edge at k = 2); a factor outside 1, 2, 4, 8 is refused.
    ("downsample", "downsample: 1", "downsample: 3", Expect::Refused("downsample")),
    ("order", "\"balance-then-tonemap\"", "\"integrated\"", Expect::Read),
    ("changes", "(t: 0.3, gi: false, operator: \"agx\")", "(t: 0.4, gi: false, operator: \"agx\")", Expect::Read),
    ("freeze_adaptation", "freeze_adaptation: true", "freeze_adaptation: false", Expect::Read),
];

#[test]
fn every_field_of_a_scenario_is_read_or_refused() {
    // The names the format writes: every `name:` of the serialised form.
    let sc = Scenario::parse(BASE, &file()).unwrap();
    let ron = sc.to_ron();
    let mut names = BTreeSet::new();
    for (i, _) in ron.match_indices(':') {
        let head = &ron[..i];
        let name: String = head
            .chars()
            .rev()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        if !name.is_empty() && !name.starts_with(|c: char| c.is_ascii_digit()) {
            names.insert(name);
        }
    }
    let listed: BTreeSet<String> = CHANGES.iter().map(|c| c.0.to_owned()).collect();
    let unlisted: Vec<&String> = names.difference(&listed).collect();
    assert!(unlisted.is_empty(), "fields without a change: {unlisted:?}");
    let base = fingerprint(BASE).unwrap_or_else(|e| panic!("{e:#}"));
    for (field, from, to, expect) in CHANGES {
        assert!(BASE.contains(from), "{field}: '{from}' is not in the base");
        let text = BASE.replacen(from, to, 1);
        let got = fingerprint(&text);
        match (expect, got) {
            (Expect::Read, Ok(fp)) => assert!(fp != base, "{field}: changing it changed nothing"),
            (Expect::Read, Err(e)) => panic!("{field}: refused: {e:#}"),
            (Expect::Refused(needle), Err(e)) => {
                let msg = format!("{e:#}");
                assert!(
                    msg.contains(needle),
                    "{field}: refused without naming '{needle}': {msg}"
                );
                assert!(!msg.contains('\n'), "{field}: more than one line: {msg}");
            }
            (Expect::Refused(needle), Ok(_)) => {
                panic!("{field}: not refused (expected '{needle}')")
            }
        }
    }
}

#[test]
fn settings_nothing_reads_are_refused() {
    // Each: a value that is fine alone, in a combination where nothing
    // would read it.
    let cases: &[(&str, &str, &str)] = &[
        ("gi: Lpv, cascades: 2", "gi: Off, cascades: 2", "cascades"),
        ("gi: Lpv, cascades: 2", "gi: Auto, cascades: 2", "cascades"),
        (
            "gi: Lpv, cascades: 2, grid: 16, iterations: 4, occlusion: false, dampening: false, rsm_size: 32",
            "gi: Off, rsm_size: 32",
            "rsm_size",
        ),
        ("light: \"sun\",\n            direction", "light: \"sun\",\n            position: [(t: 0.0, value: (1.0, 2.0, 3.0))],\n            direction", "position"),
        ("position: [(t: 0.0, value: (0.0, 2.5, -2.0), interp: Linear)],", "direction: [(t: 0.0, value: (0.0, -1.0, 0.0))],", "direction"),
        ("estimator: \"grey-world\", mask_emitters: true, downsample: 1, order: \"balance-then-tonemap\"", "estimator: None, order: \"integrated\"", "order"),
        ("estimator: \"grey-world\", mask_emitters: true", "estimator: \"eye-lpv\", mask_emitters: false", "mask_emitters"),
        (
            "estimator: \"grey-world\", mask_emitters: true, downsample: 1",
            "estimator: \"grey-world\", mask_emitters: true, downsample: 2",
            "downsample",
        ),
    ];
    for (from, to, needle) in cases {
        assert!(BASE.contains(from), "'{from}' is not in the base");
        let text = BASE.replacen(from, to, 1);
        match fingerprint(&text) {
            Ok(_) => panic!("{needle}: '{to}' was not refused"),
            Err(e) => {
                let msg = format!("{e:#}");
                assert!(msg.contains(needle), "{needle}: {msg}");
            }
        }
    }
}
