//! Contract: a reference render is bit-identical for any thread count and
//! any split of its samples into passes, and for any split of its sample
//! range into renders whose exact sums are joined afterwards; and the BVH finds exactly the hits
//! a brute-force loop over every triangle finds.

mod common;

use std::path::Path;

use eyelight_reference::bvh::Bvh;
use eyelight_reference::geometry::{intersect, Triangle};
use eyelight_reference::rng::Rng;
use eyelight_reference::{Bounces, Options, Reference};
use eyelight_scene::{load_gltf, LoadOptions, Scene};
use glam::{Vec2, Vec3};

fn cornell() -> Scene {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/cornell.gltf");
    load_gltf(&p, &LoadOptions::default()).unwrap().scene
}

fn render(scene: &Scene, threads: usize, passes: &[u32]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut r = Reference::new(
            scene,
            &scene.lights,
            &scene.cameras[0],
            32,
            24,
            Options {
                bounces: Bounces::Full,
                ..Options::default()
            },
        )
        .unwrap();
        for &k in passes {
            r.add_samples(k);
        }
        (r.mean(), r.variance())
    })
}

fn bits(v: &[[f32; 3]]) -> Vec<u32> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

#[test]
fn the_same_bits_for_one_and_three_threads_and_any_split_into_passes() {
    let scene = cornell();
    let (a, va) = render(&scene, 1, &[4]);
    let (b, vb) = render(&scene, 3, &[1, 3]);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&va), bits(&vb));
    assert!(a.iter().flatten().any(|&x| x > 0.0), "the box is lit");
}

fn random_triangles(n: usize, rng: &mut Rng) -> Vec<Triangle> {
    let mut p = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0 - 5.0;
    (0..n)
        .map(|i| {
            let c = p();
            let e = [p() * 0.2, p() * 0.2];
            Triangle {
                p: [c, c + e[0], c + e[1]],
                n: [Vec3::Y; 3],
                uv: [Vec2::ZERO; 3],
                material: 0,
                mesh: i as u32,
                object: i as u32,
            }
        })
        .collect()
}

#[test]
fn the_bvh_finds_the_hits_brute_force_finds() {
    let mut rng = Rng::for_sample(7, 0, 0);
    let tris = random_triangles(2000, &mut rng);
    let bvh = Bvh::new(tris.clone());
    let mut hits = 0;
    for _ in 0..3000 {
        let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 14.0 - 7.0;
        let d = (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0)
            .normalize_or(Vec3::X);
        let brute = tris
            .iter()
            .enumerate()
            .filter_map(|(i, t)| intersect(t, o, d, 0.0, f32::INFINITY).map(|h| (h.0, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let got = bvh.closest(o, d, 0.0, f32::INFINITY);
        match (brute, got) {
            (None, None) => {}
            (Some((t, _)), Some(h)) => {
                hits += 1;
                assert_eq!(t, h.t);
                let idx = bvh.input_index(&h) as usize;
                assert_eq!(
                    intersect(&tris[idx], o, d, 0.0, f32::INFINITY).unwrap().0,
                    t
                );
            }
            other => panic!("brute force and BVH disagree: {other:?}"),
        }
        assert_eq!(bvh.occluded(o, d, 0.0, f32::INFINITY), brute.is_some());
        if let Some((t, _)) = brute {
            assert!(!bvh.occluded(o, d, 0.0, t * 0.999));
        }
    }
    assert!(hits > 300, "only {hits} rays hit something");
}

#[test]
fn sample_ranges_rendered_apart_and_absorbed_are_the_bits_of_one_run() {
    let scene = cornell();
    let new = || {
        Reference::new(
            &scene,
            &scene.lights,
            &scene.cameras[0],
            20,
            14,
            Options {
                bounces: Bounces::Full,
                ..Options::default()
            },
        )
        .unwrap()
    };
    let mut one = new();
    one.add_samples(7);
    let part = |first: u32, n: u32| {
        let mut r = new();
        r.start_at(first);
        r.add_samples(n);
        r.accumulation().clone()
    };
    // Joined out of order: 4..7, then 0..1 before it, then 1..4 between.
    let mut acc = part(4, 3);
    acc.absorb(&part(0, 1)).unwrap_err();
    let mut acc2 = part(1, 3);
    acc2.absorb(&acc).unwrap();
    acc2.absorb(&part(0, 1)).unwrap();
    assert_eq!((acc2.first(), acc2.samples()), (0, 7));
    assert_eq!(bits(&acc2.mean()), bits(&one.mean()));
    assert_eq!(bits(&acc2.variance()), bits(&one.variance()));
    assert_eq!(bits(&acc2.indirect()), bits(&one.indirect()));
    // The parts alone are other frames (the test can fail).
    assert_ne!(bits(&part(0, 1).mean()), bits(&one.mean()));
    // An overlap is refused.
    let mut a = part(0, 4);
    assert!(a.absorb(&part(2, 4)).is_err());
}
