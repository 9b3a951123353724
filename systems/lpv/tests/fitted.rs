//! The finest cell fitted to a scene (`LpvConfig::fitted_cell_size`) and the scene's surface
//! samples (`eyelight_lpv::surface`), each checked against what it promises, by code other
//! than its own: the grid's interior test for the fit, the triangle's area and plane for the
//! samples.

use eyelight_lpv::surface::{sample_count, sample_triangles};
use eyelight_lpv::{inject_geometry, Cascade, LpvConfig, Surfel};
use glam::Vec3;

/// The eight corners of the box `lo..=hi`.
fn corners(lo: Vec3, hi: Vec3) -> Vec<Vec3> {
    (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect()
}

fn coarsest_holds(config: &LpvConfig, lo: Vec3, hi: Vec3, camera: Vec3) -> bool {
    let c: Vec<Cascade> = config.cascades_around(camera).unwrap();
    let last = c.last().unwrap();
    corners(lo, hi).iter().all(|&p| last.is_interior(p))
}

#[test]
fn the_fitted_cell_holds_the_scene_in_the_coarsest_interior_and_half_of_it_does_not() {
    // (box min, box max, camera): a 0.55 m Cornell box seen from 0.8 m in front of it (the
    // committed scene's camera), a 4 × 2.8 × 4.5 m bedroom seen from inside, a 10 × 12 × 24 m
    // atrium seen from one end, a 50 m courtyard seen from a corner.
    let cases = [
        (
            Vec3::ZERO,
            Vec3::new(0.556, 0.549, 0.559),
            Vec3::new(0.278, 0.273, -0.8),
            0.03125,
        ),
        (
            Vec3::new(-2.0, -0.1, -3.5),
            Vec3::new(2.0, 2.7, 1.0),
            Vec3::new(-1.3, 1.5, -0.3),
            0.125,
        ),
        (
            Vec3::new(-5.0, -3.4, -12.0),
            Vec3::new(5.0, 9.0, 12.0),
            Vec3::new(0.5, 1.7, 11.0),
            0.5,
        ),
        (
            Vec3::new(-25.0, 0.0, -25.0),
            Vec3::new(25.0, 8.0, 25.0),
            Vec3::new(-24.0, 1.7, -24.0),
            1.0,
        ),
    ];
    let base = LpvConfig::default();
    for (lo, hi, camera, want) in cases {
        let s = base.fitted_cell_size(lo, hi, camera).unwrap();
        // R / ((N/2 − 3/2 − b)·2^(C−1)) rounded up to a power of two, by hand above.
        assert_eq!(s, want, "{lo} {hi} {camera}");
        let fitted = base.fitted(lo, hi, camera).unwrap();
        // Wherever the camera sits in its finest cell, the whole box is in the coarsest
        // cascade's interior (where VPLs go).
        for f in [0.0, 0.01, 0.5, 0.99] {
            let cell = (camera / s).floor() * s;
            let cam = cell + Vec3::new(f, 1.0 - f, f) * s * 0.999;
            assert!(coarsest_holds(&fitted, lo, hi, cam), "{s} m at {cam}");
        }
        // Half the cell is too small: some corner falls outside.
        let half = LpvConfig {
            finest_cell_size: 0.5 * s,
            ..base
        };
        assert!(
            !coarsest_holds(&half, lo, hi, camera),
            "{s} m: half holds it"
        );
    }
}

#[test]
fn the_fit_refuses_non_finite_inputs_and_stays_in_range() {
    let c = LpvConfig::default();
    assert!(c
        .fitted_cell_size(Vec3::ZERO, Vec3::ONE, Vec3::splat(f32::NAN))
        .is_err());
    // A point scene under the camera: the smallest cell, a valid configuration.
    let s = c
        .fitted_cell_size(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)
        .unwrap();
    assert_eq!(s, eyelight_lpv::grid::FITTED_MIN_CELL);
    assert!(c
        .fitted(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)
        .unwrap()
        .validate()
        .is_ok());
    let far = c
        .fitted_cell_size(Vec3::splat(-1e6), Vec3::splat(1e6), Vec3::ZERO)
        .unwrap();
    assert_eq!(far, eyelight_lpv::grid::FITTED_MAX_CELL);
}

fn triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    0.5 * (b - a).cross(c - a).length()
}

#[test]
fn surface_samples_cover_each_triangle_with_pieces_no_wider_than_the_spacing() {
    let tris = [
        [
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 2.0),
        ],
        [
            Vec3::new(0.3, 1.0, -0.2),
            Vec3::new(0.31, 1.7, 0.4),
            Vec3::new(-0.5, 1.2, 0.1),
        ],
        // Degenerate: collinear.
        [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)],
    ];
    let spacing = 0.1;
    let s = sample_triangles(&tris, spacing);
    assert_eq!(s.degenerate, 1);
    for (t, &[a, b, c]) in tris.iter().enumerate().take(2) {
        let mine: Vec<&Surfel> = s
            .surfels
            .iter()
            .zip(&s.triangle)
            .filter(|(_, &k)| k as usize == t)
            .map(|(x, _)| x)
            .collect();
        assert_eq!(mine.len() as u32, sample_count(a, b, c, spacing));
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        let k = (mine.len() as f32).sqrt();
        assert_eq!(k * k, mine.len() as f32, "k² pieces");
        assert!(
            longest / k <= spacing + 1e-6,
            "pieces {} m wide",
            longest / k
        );
        let total: f64 = mine.iter().map(|x| x.area as f64).sum();
        let want = triangle_area(a, b, c);
        assert!((total / want - 1.0).abs() < 1e-5, "{total} vs {want}");
        let n = (b - a).cross(c - a).normalize();
        for x in &mine {
            let p = Vec3::from(x.position);
            // In the triangle's plane, inside it (barycentric coordinates ≥ 0), with its normal.
            assert!((p - a).dot(n).abs() < 1e-5);
            let (v0, v1, v2) = (b - a, c - a, p - a);
            let d00 = v0.dot(v0);
            let d01 = v0.dot(v1);
            let d11 = v1.dot(v1);
            let d20 = v2.dot(v0);
            let d21 = v2.dot(v1);
            let den = d00 * d11 - d01 * d01;
            let v = (d11 * d20 - d01 * d21) / den;
            let w = (d00 * d21 - d01 * d20) / den;
            assert!(v > 0.0 && w > 0.0 && v + w < 1.0, "{p} outside");
            assert!((Vec3::from(x.normal) - n).length() < 1e-6);
        }
    }
}

#[test]
fn a_wall_of_surface_samples_blocks_as_its_area_says_wherever_the_camera_stands() {
    // A 2 × 2 m wall at x = 0.4 as two triangles, sampled at half of a 0.25 m cell: its
    // geometry volume holds the wall's area over s² times the blocking gain 4/3 and the
    // same bits for two camera positions in one cell — nothing in it depends on the view.
    let a = Vec3::new(0.4, -1.0, -1.0);
    let b = Vec3::new(0.4, 1.0, -1.0);
    let c = Vec3::new(0.4, 1.0, 1.0);
    let d = Vec3::new(0.4, -1.0, 1.0);
    let s = sample_triangles(&[[a, b, c], [a, c, d]], 0.125);
    let config = LpvConfig::default();
    let gv = |cam: Vec3| {
        let cascades = config.cascades_around(cam).unwrap();
        let views: [&[Surfel]; 1] = [&s.surfels];
        inject_geometry(&cascades[0], &views).0
    };
    let g0 = gv(Vec3::new(0.01, 0.02, 0.03));
    let g1 = gv(Vec3::new(0.24, 0.2, 0.11));
    assert_eq!(g0.as_slice(), g1.as_slice());
    // a₀ of a cosine lobe of weight g·A/s² is (√π/2)·g·A/s²; summed over the cells, the
    // wall's 4 m² (g = 4/3, `BLOCKING_GAIN`).
    let sum: f64 = g0.as_slice()[..g0.plane_len()]
        .iter()
        .map(|&v| v as f64)
        .sum();
    let want = (std::f64::consts::PI.sqrt() / 2.0) * (4.0 / 3.0) * 4.0 / (0.25 * 0.25);
    assert!((sum / want - 1.0).abs() < 1e-4, "{sum} vs {want}");
}

#[test]
fn a_closed_room_on_a_wide_lawn_gets_cells_for_the_room() {
    // The default grid: 32 cells, 3 cascades, blend 2: the finest interior reaches
    // 32/2 − 3/2 − 2 = 12.5 cells from the camera.
    let base = LpvConfig::default();
    let cells = base.resolution as f32 / 2.0 - 1.5 - base.blend_cells;
    assert_eq!(cells, 12.5);
    // A 60 m lawn: the whole-scene rule needs 30 m / (12.5 · 4) = 0.6 m → 1 m.
    let (lo, hi, eye) = (
        Vec3::new(-30.0, -0.1, -30.0),
        Vec3::new(30.0, 2.7, 30.0),
        Vec3::new(0.0, 1.6, 0.0),
    );
    assert_eq!(base.fitted_cell_size(lo, hi, eye).unwrap(), 1.0);
    // Standing in a room that reaches 5 m: 2·5 / (12.5 · 4) = 0.2 → 0.25 m, and the coarsest
    // cascade's interior (12.5 · 4 · s from the camera) then holds 10 m, half of it not.
    let s = base.fitted_cell_size_near(lo, hi, eye, Some(5.0)).unwrap();
    assert_eq!(s, 0.25);
    assert!(cells * 4.0 * s >= 10.0 && cells * 4.0 * s / 2.0 < 10.0);
    // In the open (no surroundings), or surroundings wider than the scene: the whole-scene
    // cell.
    assert_eq!(base.fitted_cell_size_near(lo, hi, eye, None).unwrap(), 1.0);
    assert_eq!(
        base.fitted_cell_size_near(lo, hi, eye, Some(500.0))
            .unwrap(),
        1.0
    );
}
