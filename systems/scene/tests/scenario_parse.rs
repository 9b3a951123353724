//! Scenario files: every committed scenario reads and fits its scene, and a
//! bad scenario gives one error naming the file, line, column and field.
//! The stage names a scenario may use are the CLI's own lists.

use std::path::{Path, PathBuf};

use eyelight_scene::scenario::{
    Scenario, ScenarioError, ADAPTATION_MODELS, DEFAULT_STEP_NS, ESTIMATORS, RENDER_ESTIMATORS,
    TONEMAP_OPERATORS, WHITE_BALANCE_ESTIMATORS,
};
use eyelight_scene::{load_gltf, LoadOptions};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios")
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, Path::new("walk.ron"))
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match parse(text) {
        Ok(_) => panic!("parsed a bad scenario:\n{text}"),
        Err(ScenarioError::Parse {
            line,
            column,
            message,
            file,
        }) => {
            assert_eq!(file, Path::new("walk.ron"));
            (line, column, message)
        }
        Err(ScenarioError::Invalid {
            line,
            column,
            field,
            message,
            ..
        }) => (line, column, format!("{field}: {message}")),
        Err(e) => panic!("unexpected error {e}"),
    }
}

const MINIMAL: &str = "(\n    scene: \"s.gltf\",\n    duration: 2.0,\n)\n";

#[test]
fn every_committed_scenario_reads_and_fits_its_scene() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(scenarios()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            names.push(path);
        }
    }
    names.sort();
    assert_eq!(names.len(), 6, "one scenario per scene: {names:?}");
    for path in names {
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let scene_path = s.scene_path(&path);
        let scene = load_gltf(&scene_path, &LoadOptions::default())
            .unwrap()
            .scene;
        s.check_scene(&scene, &path).unwrap();
        assert!(!s.description.is_empty());
        let secs = s.duration.as_secs_f64();
        assert!((3.0..=90.0).contains(&secs), "{}: {secs} s", path.display());
        // The camera is somewhere inside the scene's bounds all along.
        let b = scene.bounds().unwrap();
        for tick in (0..s.ticks()).step_by(30) {
            let t = s.clock().time_ns(tick).unwrap();
            let cam = s.camera_at(t, &scene);
            let p = cam.position;
            assert!(
                p.cmpge(b.min - 1.0).all() && p.cmple(b.max + 1.0).all(),
                "{}: camera at {p} leaves the scene at tick {tick}",
                path.display()
            );
        }
    }
}

#[test]
fn defaults_are_documented_values() {
    let s = parse(MINIMAL).unwrap();
    assert_eq!(s.step_ns.0, DEFAULT_STEP_NS);
    assert_eq!(DEFAULT_STEP_NS, (1e9f64 / 60.0).round() as u64);
    assert_eq!((s.resolution.width, s.resolution.height), (960, 540));
    assert_eq!(s.stages.adaptation.model.as_str(), "ledda");
    assert_eq!(s.stages.tonemap.operator.as_str(), "naka-rushton");
    assert_eq!(s.stages.renderer.grid, 32);
    assert_eq!(s.stages.renderer.cascades, 3);
    assert_eq!(s.stages.renderer.iterations, 8);
    // 2 s at 16 666 667 ns: ticks 0..=119 (tick 120 would be at 2.00000004 s).
    assert_eq!(s.ticks(), 120);
}

#[test]
fn an_unknown_field_names_itself_and_its_place() {
    let text = "(\n    scene: \"s.gltf\",\n    duration: 2.0,\n    durashun: 3.0,\n)\n";
    let (line, col, msg) = parse_err(text);
    assert_eq!((line, col), (4, 5), "{msg}");
    assert!(msg.contains("durashun"), "{msg}");
    let e = parse(text).unwrap_err().to_string();
    assert!(e.starts_with("walk.ron:4:5: "), "{e}");
}

#[test]
fn an_unknown_field_deep_inside_is_found() {
    let text = "(\n    scene: \"s.gltf\",\n    duration: 2.0,\n    stages: (\n        tonemap: (opertor: \"aces\"),\n    ),\n)\n";
    let (line, col, msg) = parse_err(text);
    assert_eq!((line, col), (5, 19), "{msg}");
    assert!(
        msg.contains("opertor") && msg.contains("TonemapSettings"),
        "{msg}"
    );
}

#[test]
fn an_unknown_stage_name_lists_the_known_ones() {
    let text = "(\n    scene: \"s.gltf\",\n    duration: 2.0,\n    stages: (tonemap: (operator: \"filmic\")),\n)\n";
    let (line, _, msg) = parse_err(text);
    assert_eq!(line, 4);
    assert!(msg.contains("operator: unknown name 'filmic'"), "{msg}");
    assert!(msg.contains("reinhard-local"), "{msg}");
    let text = "(scene: \"s.gltf\", duration: 2.0, stages: (adaptation: (model: \"eye\")))";
    assert!(parse_err(text).2.contains("model: unknown name 'eye'"));
    let text =
        "(scene: \"s.gltf\", duration: 2.0, stages: (white_balance: (estimator: \"max-rgb\")))";
    assert!(parse_err(text)
        .2
        .contains("estimator: unknown name 'max-rgb'"));
}

#[test]
fn keys_out_of_order_bad_times_and_bad_values_are_errors_with_positions() {
    let text = "(\n  scene: \"s.gltf\",\n  duration: 9.0,\n  lights: [(light: \"lamp\", dimmer: [\n    (t: 2.0, value: 1.0),\n    (t: 1.0, value: 0.5),\n  ])],\n)\n";
    let (line, _, msg) = parse_err(text);
    assert_eq!(line, 7, "{msg}");
    assert!(
        msg.contains("key 1 at 1 s comes before key 0 at 2 s"),
        "{msg}"
    );

    let text = "(scene: \"s.gltf\",\n duration: -1.0)";
    let (line, _, msg) = parse_err(text);
    assert_eq!(line, 2);
    assert!(msg.contains("negative"), "{msg}");

    let text = "(scene: \"s.gltf\", duration: 1.0,\n camera: (keys: [(t: 0.0, position: (0, 1, 0), aim: YawPitch(0.0, 95.0))]))";
    let (line, _, msg) = parse_err(text);
    assert_eq!(line, 2);
    assert!(msg.contains("pitch 95° is beyond"), "{msg}");

    let text = "(scene: \"s.gltf\", duration: 1.0,\n lights: [(light: \"l\", dimmer: [(t: 0.0, value: 1.0, interp: Spline)])])";
    assert!(parse_err(text).2.contains("Spline is for positions"));

    let text = "(scene: \"s.gltf\", duration: 1.0, lights: [(light: \"l\", color: [(t: 0.0, value: Kelvin(900.0))])])";
    assert!(parse_err(text).2.contains("900"));

    let text = "(scene: \"s.gltf\", duration: 1.0, resolution: (0, 10))";
    assert!(parse_err(text).2.contains("resolution"));

    let text = "(scene: \"s.gltf\", duration: 1.0, step_ns: 0)";
    assert!(parse_err(text).2.contains("step_ns"));
}

#[test]
fn cross_field_errors_point_at_the_field() {
    let text = "(\n    scene: \"s.gltf\",\n    duration: 0.0,\n)\n";
    let (line, col, msg) = parse_err(text);
    assert_eq!((line, col), (3, 5));
    assert!(msg.starts_with("duration: "), "{msg}");

    let text = "(\n    scene: \"s.gltf\",\n    duration: 1.0,\n    stages: (renderer: (\n        grid: 1000)),\n)\n";
    let (line, col, msg) = parse_err(text);
    assert_eq!((line, col), (5, 9));
    assert!(msg.starts_with("grid: "), "{msg}");
}

#[test]
fn two_tracks_for_one_light_are_refused() {
    let text = "(scene: \"s.gltf\", duration: 1.0,\n lights: [(light: \"a\"), (light: \"a\")])";
    let (line, _, msg) = parse_err(text);
    assert_eq!(line, 2);
    assert!(msg.contains("two tracks for light 'a'"), "{msg}");
}

#[test]
fn missing_and_syntax_errors_are_located() {
    let (line, _, msg) = parse_err("(\n    scene: \"s.gltf\",\n)");
    assert!(msg.contains("duration"), "{msg}");
    assert!(line >= 1);
    let (line, col, _) = parse_err("(\n    scene: \"s.gltf\",\n    duration: 2.0,,\n)");
    assert_eq!(line, 3);
    assert!(col > 10);
}

#[test]
fn a_track_for_a_missing_light_names_it_and_the_known_ones() {
    let path = scenarios().join("bedroom.ron");
    let s = Scenario::load(&path).unwrap();
    let mut scene = load_gltf(&s.scene_path(&path), &LoadOptions::default())
        .unwrap()
        .scene;
    scene.lights.retain(|l| l.name != "lamp");
    let e = s.check_scene(&scene, &path).unwrap_err().to_string();
    assert!(
        e.contains("lights: the scene has no light named 'lamp' (it has: moon)"),
        "{e}"
    );
}

#[test]
fn stage_names_are_the_commands_lists() {
    assert_eq!(ADAPTATION_MODELS, eyelight_adapt::MODELS);
    assert_eq!(TONEMAP_OPERATORS, eyelight_tonemap::OPERATORS);
    assert_eq!(
        WHITE_BALANCE_ESTIMATORS,
        &eyelight_whitebalance::ESTIMATORS[..]
    );
    // A scenario may name every image-space estimator and every
    // renderer-based one, nothing else.
    let both: Vec<&str> = WHITE_BALANCE_ESTIMATORS
        .iter()
        .chain(RENDER_ESTIMATORS)
        .copied()
        .collect();
    assert_eq!(ESTIMATORS, &both[..]);
}

#[test]
fn white_balance_settings_default_for_old_files_and_read_every_new_field() {
    // A file of before the 3D estimators: the defaults of the new fields.
    let s = parse(
        "(scene: \"s.gltf\", duration: 2.0, stages: (white_balance: (estimator: \"grey-world\")))",
    )
    .unwrap();
    let wb = &s.stages.white_balance;
    assert_eq!(wb.estimator.as_ref().unwrap().as_str(), "grey-world");
    assert!(wb.mask_emitters);
    assert_eq!(wb.downsample, 1);
    assert_eq!(wb.order.as_str(), "balance-then-tonemap");
    assert!(!wb.order.is_integrated());
    // Every estimator name reads; the renderer-based ones say so.
    for name in ESTIMATORS {
        let text = format!(
            "(scene: \"s.gltf\", duration: 2.0, stages: (white_balance: (estimator: \"{name}\", mask_emitters: false, downsample: 4, order: \"integrated\")))"
        );
        let s = parse(&text).unwrap();
        let wb = &s.stages.white_balance;
        let e = wb.estimator.as_ref().unwrap();
        assert_eq!(e.as_str(), *name);
        assert_eq!(e.is_render_based(), RENDER_ESTIMATORS.contains(name));
        assert!(!wb.mask_emitters);
        assert_eq!(wb.downsample, 4);
        assert!(wb.order.is_integrated());
    }
    // A bad order, a bad switch and an unknown field: one line naming the
    // file and the field.
    let text =
        "(scene: \"s.gltf\", duration: 2.0,\n stages: (white_balance: (order: \"tonemap-first\")))";
    let e = parse(text).unwrap_err().to_string();
    assert!(e.starts_with("walk.ron:2:"), "{e}");
    assert!(e.contains("order: unknown name 'tonemap-first'"), "{e}");
    assert!(e.contains("balance-then-tonemap, integrated"), "{e}");
    assert!(!e.contains('\n'), "{e}");
    let text = "(scene: \"s.gltf\", duration: 2.0, stages: (white_balance: (mask_emitters: 1)))";
    let e = parse(text).unwrap_err().to_string();
    assert!(e.starts_with("walk.ron:1:"), "{e}");
    assert!(e.contains("bool"), "{e}");
    let text = "(scene: \"s.gltf\", duration: 2.0, stages: (white_balance: (mask: true)))";
    let e = parse(text).unwrap_err().to_string();
    assert!(e.contains("mask"), "{e}");
    assert!(e.contains("mask_emitters"), "{e}");
}
