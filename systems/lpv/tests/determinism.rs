//! Determinism: a static scene gives the same bits tick after tick, and the same bits on a
//! rayon pool of 1 thread and of 2 threads (the gather computes every cell in one task from
//! its sources in a fixed order; injection sums in input order). A committed FNV-1a digest of
//! the volumes pins the arithmetic itself, so an accidental change to any formula or summation
//! order shows up here (and tells the GPU crate its reference moved).

mod common;

use common::{digest, inputs, Scene};
use eyelight_lpv::{Lpv, LpvConfig, PropagationOptions};
use glam::Vec3;

fn build(scene: &Scene) -> Lpv {
    let views = scene.views();
    Lpv::build(
        &LpvConfig::default(),
        &PropagationOptions::default(),
        &inputs(scene, &views, Vec3::new(0.3, 1.6, 0.55)),
    )
    .expect("valid inputs")
}

fn digest_of(lpv: &Lpv) -> u64 {
    digest(lpv.volumes.iter().flat_map(|v| v.as_slice()))
}

#[test]
fn a_static_scene_gives_the_same_bits_tick_after_tick() {
    let scene = Scene::new();
    let first = build(&scene);
    for _ in 0..3 {
        assert_eq!(build(&scene), first);
    }
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let scene = Scene::new();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
            .install(|| build(&scene))
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(digest_of(&one), digest_of(&two));
    assert_eq!(one, two);
}

#[test]
fn the_volumes_match_the_committed_digest() {
    let lpv = build(&Scene::new());
    let d = digest_of(&lpv);
    println!("digest {d:#018x}, report {:?}", lpv.vpl_report);
    // The finest cascade takes a VPL whole within 10.5 cells (2.625 m, ‖p − camera‖∞) of the
    // camera (0.3, 1.6, 0.55) and hands it on to the next over the following 2 cells
    // (`Cascade::injection_weight`); the report counts a VPL in the first cascade it entered:
    // the floor texels beyond 2.625 m along x or z start one level up.
    assert_eq!(lpv.vpl_report.injected, vec![3248, 352, 0]);
    assert_eq!(d, GOLDEN);
}

/// Recorded on the project's 2-core VM (x86-64), 2026-12-21; IEEE f32 arithmetic without FMA
/// contraction and no transcendental on this path, so any conforming platform gives it.
/// Re-minted when the cascade blending moved from the snapped grid's border to the camera
/// itself (VPLs are now shared between two cascades over a band) and the blocking potential
/// got its gain 4/3 (`BLOCKING_GAIN`); 0xcc77_e753_1ac9_3584 before. Re-minted when the
/// propagation's first step became occluded too (`eyelight_lpv::propagate`);
/// 0x2e8c_91f4_d2e8_7b49 before.
const GOLDEN: u64 = 0x875f_6160_1b91_43e4;

#[test]
fn a_reused_propagator_gives_the_bits_of_a_fresh_propagation() {
    use eyelight_lpv::{inject_geometry, inject_vpls, propagate, Propagator, ShVolume};
    let scene = Scene::new();
    let config = LpvConfig::default();
    let mut reused = Propagator::new();
    // Three frames with different cameras (so different content per cascade), occlusion on,
    // off and on again: buffers left by one call must not leak into the next.
    for (camera, occlusion) in [
        (Vec3::new(0.3, 1.6, 0.55), true),
        (Vec3::new(-2.0, 1.0, 1.0), false),
        (Vec3::new(1.1, 0.4, -0.9), true),
    ] {
        let cascades = config.cascades_around(camera).unwrap();
        let mut injected: Vec<ShVolume> = cascades
            .iter()
            .map(|c| ShVolume::new(c.resolution))
            .collect();
        inject_vpls(&cascades, &mut injected, &scene.texels).unwrap();
        let views = scene.views();
        let geometry: Vec<_> = cascades
            .iter()
            .map(|c| inject_geometry(c, &views).0)
            .collect();
        let options = PropagationOptions {
            occlusion,
            ..PropagationOptions::default()
        };
        let fresh = propagate(&injected, Some(&geometry), &options).unwrap();
        let again = reused
            .propagate(&injected, Some(&geometry), &options)
            .unwrap();
        assert_eq!(fresh.as_slice(), again, "{camera:?} {occlusion}");
    }
}
