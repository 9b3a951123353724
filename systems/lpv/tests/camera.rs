//! Cascade snapping (Kaplanyan & Dachsbacher, I3D 2010, §6): a camera move that stays inside
//! the camera's finest cell moves no cascade grid, so every cell stays on the same world cube;
//! a move across a cell boundary moves each affected cascade by exactly one of its own cells.
//! A grid that followed the camera continuously would fail the first test (its cells would
//! slide over the scene and the light would swim). The blending between cascades follows the
//! camera itself (`Cascade::weight`), so the light changes with a sub-cell move only as much as
//! the move: `motion.rs` measures it.

mod common;

use common::{digest, inputs, probes, Scene};
use eyelight_lpv::{LookupOptions, Lpv, LpvConfig, PropagationOptions};
use glam::{IVec3, Vec3};

fn frame(scene: &Scene, camera: Vec3) -> (Lpv, Vec<[f32; 3]>) {
    let views = scene.views();
    let lpv = Lpv::build(
        &LpvConfig::default(),
        &PropagationOptions::default(),
        &inputs(scene, &views, camera),
    )
    .expect("valid inputs");
    let e = probes()
        .iter()
        .map(|(p, n)| lpv.irradiance(*p, *n, &LookupOptions::default()).unwrap())
        .collect();
    (lpv, e)
}

#[test]
fn a_sub_cell_camera_move_leaves_every_grid_in_place() {
    let scene = Scene::new();
    // The finest cell is 0.25 m; (0.3, 1.6, 0.55) lies in the cell [0.25, 0.5) × [1.5, 1.75) ×
    // [0.5, 0.75).
    let base = Vec3::new(0.3, 1.6, 0.55);
    let (lpv0, e0) = frame(&scene, base);
    assert!(
        e0.iter().any(|e| e[0] > 0.0),
        "the scene must light the probes"
    );
    for delta in [
        Vec3::new(0.19, 0.0, 0.0),
        Vec3::new(-0.04, 0.14, 0.19),
        Vec3::new(0.1, -0.09, -0.04),
    ] {
        let (lpv, e) = frame(&scene, base + delta);
        for (a, b) in lpv.cascades.iter().zip(&lpv0.cascades) {
            assert_eq!(a.origin_cell, b.origin_cell, "{delta:?}");
        }
        // The blending moves with the camera: the light may change, by little.
        let (num, den) = e.iter().zip(&e0).fold((0.0f64, 0.0f64), |(n, d), (a, b)| {
            (n + (a[0] - b[0]).abs() as f64, d + b[0] as f64)
        });
        assert!(num / den < 0.05, "{delta:?}: {}", num / den);
        let _ = digest(lpv.volumes[0].as_slice());
    }
}

#[test]
fn crossing_a_cell_moves_each_cascade_by_one_of_its_own_cells() {
    let config = LpvConfig::default();
    let a = config.cascades_around(Vec3::new(0.49, 1.6, 0.55)).unwrap();
    // 0.51 crosses the 0.5 boundary: a fine (0.25) and a middle (0.5) cell boundary, not a
    // coarse (1.0) one.
    let b = config.cascades_around(Vec3::new(0.51, 1.6, 0.55)).unwrap();
    assert_eq!(b[0].origin_cell - a[0].origin_cell, IVec3::X);
    assert_eq!(b[1].origin_cell - a[1].origin_cell, IVec3::X);
    assert_eq!(b[2].origin_cell, a[2].origin_cell);
    for c in &b {
        assert_eq!(c.cell_size, 0.25 * (1u32 << c.level) as f32);
        // The camera sits in grid cell N/2.
        let cam = c.cell_of(Vec3::new(0.51, 1.6, 0.55)).unwrap();
        assert_eq!(cam, [16, 16, 16]);
    }
}
