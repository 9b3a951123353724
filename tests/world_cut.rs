//! Contract: the world drives the eye through a scenario's events. After the
//! bedroom lamp goes off the eye lags the darker frames (its cone adaptation
//! stays above the stimulus), and at a camera cut it snaps: the tick after
//! the cut is adapted to exactly that frame's log-average, as at tick 0.

use eyelight::world::flat::FlatRenderer;
use eyelight::world::Walkthrough;
use eyelight_scene::scenario::Scenario;
use eyelight_scene::{load_gltf, LoadOptions};

#[test]
fn a_light_switched_off_is_followed_slowly_and_a_cut_snaps() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene_file = root.join("assets/scenes/bedroom.gltf");
    let scene = load_gltf(&scene_file, &LoadOptions::default())
        .unwrap()
        .scene;
    let text = format!(
        "(scene: {:?}, duration: 2.0, resolution: (16, 9), cuts: [1.5], \
         lights: [(light: \"lamp\", events: [Off(0.5)])], \
         stages: (adaptation: (model: \"ledda\")))",
        scene_file.display().to_string()
    );
    let sc = Scenario::parse(&text, std::path::Path::new("cut.ron")).unwrap();
    let step = sc.clock().step_ns;
    let mut w = Walkthrough::new(
        sc,
        scene,
        Box::new(FlatRenderer {
            width: 16,
            height: 9,
        }),
    )
    .unwrap();
    let mut rows = Vec::new();
    for _ in 0..120 {
        rows.push(w.step().unwrap());
    }
    // Adapted: the cone level equals the frame's adapting luminance (to rounding).
    let adapted =
        |r: &eyelight::world::TickRecord| (r.eye.cone / r.measurement.adapting - 1.0).abs() < 1e-12;
    assert!(adapted(&rows[0]), "tick 0 starts adapted");
    // The lamp is off from the first tick at or after 0.5 s.
    let off = rows.iter().position(|r| r.t_ns >= 500_000_000).unwrap();
    assert!(rows[off].measurement.adapting < rows[off - 1].measurement.adapting);
    for r in &rows[off..] {
        if r.t_ns >= 1_500_000_000 {
            break;
        }
        assert!(
            r.eye.cone > r.measurement.adapting,
            "tick {}: the eye should still be light-adapted",
            r.tick
        );
    }
    // The cut: the first tick at or after 1.5 s.
    let cut = rows.iter().position(|r| r.cut).expect("a cut tick");
    assert_eq!(rows[cut].t_ns, 1_500_000_000_u64.div_ceil(step) * step);
    assert_eq!(rows.iter().filter(|r| r.cut).count(), 1);
    assert!(adapted(&rows[cut]), "the cut tick snaps");
    assert!(
        rows[cut - 1].eye.cone > 1.01 * rows[cut - 1].measurement.adapting,
        "the tick before the cut still lags"
    );
}
