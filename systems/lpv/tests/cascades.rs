//! Cascade selection and blending, and where a VPL goes (Kaplanyan & Dachsbacher, I3D 2010,
//! §5.1 and §6): a cascade's lookup weight is 1 near the camera, falls linearly to 0 over
//! `blend_cells` cells and is 0 beyond; every VPL lands in exactly one cascade, so the flux
//! injected over all cascades is the flux given (`(Φ/π)·cosLobe` integrates to Φ); a VPL is
//! shifted half a cell of its cascade along its normal; the cascade picked follows the texel's
//! footprint; and the indirect term is continuous where the finest cascade fades out.

use eyelight_lpv::{
    inject_vpls, sh, FluxSource, LookupOptions, Lpv, LpvConfig, LpvInputs, PropagationOptions,
    RsmTexel, ShVolume,
};
use glam::Vec3;

#[test]
fn a_cascade_weight_fades_linearly_over_the_blend_band() {
    let c = LpvConfig::default().cascades_around(Vec3::ZERO).unwrap()[0];
    // Finest cascade: 0.25 m cells around the camera at the origin: weight 1 within
    // N/2 − 3/2 − 2 = 12.5 cells (3.125 m), 0 from 14.5 cells (3.625 m) on.
    let w = |x: f32| c.weight(Vec3::new(x, 0.1, 0.1));
    assert_eq!(w(0.0), 1.0);
    assert_eq!(w(-3.125), 1.0);
    assert!((w(-3.375) - 0.5).abs() < 1e-6);
    assert_eq!(w(-3.625), 0.0);
    assert_eq!(w(-3.9), 0.0);
    assert_eq!(w(3.625), 0.0);
    assert!((w(3.5) - 0.25).abs() < 1e-5);
    // The injection weight fades over the band inside it, 10.5 to 12.5 cells.
    let v = |x: f32| c.injection_weight(Vec3::new(x, 0.1, 0.1));
    assert_eq!(v(2.625), 1.0);
    assert!((v(2.875) - 0.5).abs() < 1e-6);
    assert_eq!(v(3.125), 0.0);
    assert_eq!(c.weight(Vec3::new(f32::NAN, 0.0, 0.0)), 0.0);
}

#[test]
fn every_vpl_lands_in_exactly_one_cascade_with_its_flux() {
    let config = LpvConfig::default();
    let cascades = config.cascades_around(Vec3::new(0.2, 1.0, -0.3)).unwrap();
    let mut volumes: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    // VPLs from the centre out to 14 m: they spread over all three cascades.
    let texels: Vec<RsmTexel> = (0..200)
        .map(|i| {
            let x = -14.0 + 0.14 * i as f32;
            RsmTexel {
                position: [x, 0.0, 0.3 * (i % 7) as f32],
                normal: [0.0, 1.0, 0.0],
                flux: [1.0, 2.0, 0.5],
                area: 0.001,
            }
        })
        .collect();
    let report = inject_vpls(&cascades, &mut volumes, &texels).unwrap();
    println!("{report:?}");
    assert!(report.injected.iter().all(|&n| n > 0), "{report:?}");
    assert_eq!(report.injected.iter().sum::<u64>() + report.outside, 200);
    let injected = report.injected.iter().sum::<u64>() as f64;
    for (colour, phi) in [1.0f64, 2.0, 0.5].iter().enumerate() {
        let total: f64 = volumes.iter().map(|v| v.total_flux()[colour]).sum();
        assert!(
            (total / (phi * injected) - 1.0).abs() < 1e-5,
            "{colour}: {total}"
        );
    }
}

#[test]
fn a_vpl_is_shifted_half_a_cell_along_its_normal() {
    let config = LpvConfig::default();
    let cascades = config.cascades_around(Vec3::ZERO).unwrap();
    let c = &cascades[0];
    // A texel 0.1 m below the boundary x = 0.5 m between two finest cells (0.25 m): facing +x
    // it lands in the cell beyond the boundary (0.4 + 0.125 = 0.525), facing −x in its own.
    for (normal, expect_x) in [([1.0, 0.0, 0.0], 0.5f32), ([-1.0, 0.0, 0.0], 0.25)] {
        let mut v: Vec<ShVolume> = cascades
            .iter()
            .map(|c| ShVolume::new(c.resolution))
            .collect();
        let t = RsmTexel {
            position: [0.4, 0.1, 0.1],
            normal,
            flux: [1.0; 3],
            area: 0.0001,
        };
        inject_vpls(&cascades, &mut v, &[t]).unwrap();
        let cell = c.cell_of(Vec3::new(expect_x + 0.01, 0.1, 0.1)).unwrap();
        let a = v[0].cell(0, c.cell_index(cell));
        let lobe = sh::scale(
            sh::cosine_lobe(Vec3::from_array(normal)),
            1.0 / std::f32::consts::PI,
        );
        assert_eq!(a, lobe, "{normal:?}");
    }
}

#[test]
fn the_cascade_follows_the_texel_footprint() {
    let config = LpvConfig::default();
    let cascades = config.cascades_around(Vec3::ZERO).unwrap();
    let at = |area: f32| {
        let mut v: Vec<ShVolume> = cascades
            .iter()
            .map(|c| ShVolume::new(c.resolution))
            .collect();
        let t = RsmTexel {
            position: [0.3, 0.2, 0.1],
            normal: [0.0, 1.0, 0.0],
            flux: [1.0; 3],
            area,
        };
        inject_vpls(&cascades, &mut v, &[t]).unwrap().injected
    };
    // Footprint √A against the cell sizes 0.25, 0.5, 1 m.
    assert_eq!(at(0.2 * 0.2), vec![1, 0, 0]);
    assert_eq!(at(0.4 * 0.4), vec![0, 1, 0]);
    assert_eq!(at(0.9 * 0.9), vec![0, 0, 1]);
    assert_eq!(at(3.0 * 3.0), vec![0, 0, 1]);
}

/// Irradiance along x through the finest cascade's border, 1 mm apart, from a point source
/// in the finest cascade 0.5 m inside its interior; the largest step between neighbours,
/// relative to the first value.
fn largest_step(blend_cells: f32) -> f32 {
    let config = LpvConfig {
        blend_cells,
        ..LpvConfig::default()
    };
    let sources = [FluxSource {
        position: [2.9, 0.1, 0.1],
        flux: [1000.0; 3],
    }];
    let lpv = Lpv::build(
        &config,
        &PropagationOptions::default(),
        &LpvInputs {
            sources: &sources,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(lpv.source_report.injected, vec![1, 0, 0]);
    let e = |x: f32| {
        lpv.irradiance(
            Vec3::new(x, 0.1, 0.1),
            Vec3::NEG_X,
            &LookupOptions::default(),
        )
        .unwrap()[0]
    };
    let first = e(3.3);
    (0..800)
        .map(|i| {
            let x = 3.3 + 0.001 * i as f32;
            (e(x + 0.001) - e(x)).abs() / first
        })
        .fold(0.0f32, f32::max)
}

#[test]
fn the_indirect_term_is_continuous_where_the_finest_cascade_fades_out() {
    let hard = largest_step(0.0);
    let blended = largest_step(2.0);
    println!("largest 1 mm step across the finest border: {hard:.4} with a hard edge, {blended:.4} blended over 2 cells");
    assert!(hard > 0.03, "{hard}");
    assert!(blended < 0.2 * hard, "{blended} vs {hard}");
}
