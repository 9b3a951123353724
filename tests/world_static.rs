//! Contract: a static scene (no camera keys, no tracks: the scene camera
//! and lights hold) gives identical display frames tick after tick with the
//! test renderer, for every adaptation model: the eye starts adapted to the
//! first frame and a constant stimulus keeps it there.

use eyelight::world::flat::FlatRenderer;
use eyelight::world::Walkthrough;
use eyelight_scene::scenario::Scenario;
use eyelight_scene::{load_gltf, LoadOptions};

#[test]
fn a_static_scene_gives_identical_display_frames() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene_file = root.join("assets/scenes/cornell.gltf");
    let scene = load_gltf(&scene_file, &LoadOptions::default())
        .unwrap()
        .scene;
    // Every model of `eyelight_adapt::MODELS`, each with an operator that reads it.
    for &model in eyelight_adapt::MODELS {
        let op = match model {
            "ledda" | "pattanaik" => "naka-rushton",
            _ => "reinhard",
        };
        let text = format!(
            "(scene: {:?}, duration: 2.0, resolution: (16, 9), \
             stages: (adaptation: (model: {model:?}), tonemap: (operator: {op:?})))",
            scene_file.display().to_string()
        );
        let sc = Scenario::parse(&text, std::path::Path::new("static.ron")).unwrap();
        let ticks = sc.ticks();
        // Default step 16 666 667 ns (1/60 s rounded): floor(2 s / step) + 1.
        assert_eq!(ticks, 2_000_000_000 / 16_666_667 + 1);
        let mut w = Walkthrough::new(
            sc,
            scene.clone(),
            Box::new(FlatRenderer {
                width: 16,
                height: 9,
            }),
        )
        .unwrap();
        w.step().unwrap();
        let first = w.displayed().clone();
        assert_eq!(first.pixels.len(), 16 * 9);
        // Not a black or white frame: the ramp shows.
        assert_ne!(first.pixels[0], first.pixels[16 * 8], "{model}: no ramp");
        for _ in 1..ticks {
            let r = w.step().unwrap();
            assert_eq!(w.displayed(), &first, "{model}: tick {} differs", r.tick);
        }
    }
}
