//! A point light in free space against the analytic irradiance `E(r) = Φ / (4π·r²)`.
//!
//! One cascade of 32³ cells of 1 m around a point source of flux Φ injected as a
//! [`FluxSource`] at a cell centre, propagated, and looked up at cell centres facing the
//! source, along an axis, a face diagonal and a space diagonal. The table of `E_lpv / E` by
//! distance is printed for 8 iterations (the default) and for 24.
//!
//! What the table shows (the project's 2-core VM, 2026-12-15; the numbers are the same on any
//! machine): with the default 8 iterations the axis stays within 30 % of `1/r²` out to 3 cells
//! (0.98, 1.22, 0.75), then falls far faster (0.42 at 4 cells, 0.11 at 5). More iterations do
//! not converge to `1/r²`: with 24 the near field is overestimated up to 1.7× (light that has
//! turned sideways lingers near the source and is accumulated again) and the far field still
//! falls faster. That is the method, not a defect of this implementation (`reference.rs`
//! checks the step against the paper's formula): every step re-emits the flux through each
//! face as a cosine lobe along that face's normal, and a lobe sends 58 % of its flux into the
//! four lateral neighbours, so directions decorrelate within a few cells and transport is
//! closer to diffusion than to straight rays; diagonals are reached late (city-block steps).
//! The bound asserted is therefore the band where the method is meant to be used — near-field
//! indirect light, within a few cells of the emitting surface, default iterations: the axis
//! from 1 to 3 cells within [0.7, 1.3]. Everywhere, what must hold is asserted too: no light
//! beyond reach, irradiance falling with distance, the dampening factor exactly 1 facing the
//! light.

use eyelight_lpv::{
    lookup, FluxSource, LookupOptions, Lpv, LpvConfig, LpvInputs, PropagationOptions,
};
use glam::Vec3;
use std::f64::consts::PI;

const FLUX: f32 = 1000.0;

fn run(iterations: u32) -> Lpv {
    let config = LpvConfig {
        resolution: 32,
        cascades: 1,
        finest_cell_size: 1.0,
        blend_cells: 0.0,
    };
    let sources = [FluxSource {
        position: [0.5, 0.5, 0.5],
        flux: [FLUX; 3],
    }];
    let inputs = LpvInputs {
        camera: Vec3::new(0.2, 0.9, 0.4),
        sources: &sources,
        ..LpvInputs::default()
    };
    let options = PropagationOptions {
        iterations,
        ..PropagationOptions::default()
    };
    let lpv = Lpv::build(&config, &options, &inputs).expect("valid");
    assert_eq!(lpv.source_report.injected, vec![1]);
    lpv
}

/// `E_lpv / E_true` at `k` steps along `dir` (a sum of axes), normal facing the source.
fn ratio(lpv: &Lpv, dir: Vec3, k: u32) -> (f64, f32) {
    let src = Vec3::splat(0.5);
    let p = src + dir * k as f32;
    let r = (dir * k as f32).length() as f64;
    let n = -dir.normalize();
    let options = LookupOptions {
        dampen: false,
        ..LookupOptions::default()
    };
    let e = lpv.irradiance(p, n, &options).expect("matching")[0] as f64;
    let truth = FLUX as f64 / (4.0 * PI * r * r);
    let damp = lookup::dampening(&lpv.cascades[0], &lpv.volumes[0], p, n);
    (e / truth, damp)
}

#[test]
fn a_point_light_against_the_inverse_square_law() {
    let dirs = [
        ("axis (1,0,0)", Vec3::X),
        ("face diag (1,1,0)", Vec3::new(1.0, 1.0, 0.0)),
        ("space diag (1,1,1)", Vec3::ONE),
    ];
    for iterations in [8u32, 24] {
        let lpv = run(iterations);
        println!("\n{iterations} iterations: E_lpv / E_true by steps k along each direction");
        print!("{:>4}", "k");
        for (name, _) in dirs {
            print!("  {name:>20}");
        }
        println!();
        for k in 1..=14u32 {
            print!("{k:>4}");
            for (_, d) in dirs {
                let reach = k * (d.x + d.y + d.z) as u32;
                let (q, _) = ratio(&lpv, d, k);
                if reach > iterations {
                    // Beyond the reach of the iterations nothing has arrived.
                    assert_eq!(q, 0.0, "k {k} {d:?}");
                    print!("  {:>20}", "(out of reach)");
                } else {
                    print!("  {q:>20.3}");
                }
            }
            println!();
        }
    }
}

#[test]
fn along_the_axis_the_near_field_is_within_30_percent_with_the_default_iterations() {
    let lpv = run(PropagationOptions::default().iterations);
    let ratios: Vec<f64> = (1..=3).map(|k| ratio(&lpv, Vec3::X, k).0).collect();
    println!("8 iterations, axis k = 1..=3: E_lpv/E = {ratios:.3?}");
    assert!(ratios.iter().all(|q| (0.7..1.3).contains(q)), "{ratios:?}");
}

#[test]
fn irradiance_falls_with_distance_and_is_not_dampened_facing_the_light() {
    let lpv = run(24);
    for d in [Vec3::X, Vec3::NEG_Y, Vec3::new(1.0, 1.0, 0.0), Vec3::ONE] {
        let mut last = f32::MAX;
        for k in 1..=7u32 {
            let p = Vec3::splat(0.5) + d * k as f32;
            let n = -d.normalize();
            let e = lpv
                .irradiance(
                    p,
                    n,
                    &LookupOptions {
                        dampen: false,
                        ..LookupOptions::default()
                    },
                )
                .unwrap()[0];
            let damped = lpv
                .irradiance(
                    p,
                    n,
                    &LookupOptions {
                        dampen: true,
                        ..LookupOptions::default()
                    },
                )
                .unwrap()[0];
            assert!(e < last, "{d:?} k {k}: {e} after {last}");
            assert_eq!(
                e.to_bits(),
                damped.to_bits(),
                "{d:?} k {k}: dampened in free space"
            );
            assert_eq!(ratio(&lpv, d, k).1, 1.0);
            last = e;
        }
    }
}
