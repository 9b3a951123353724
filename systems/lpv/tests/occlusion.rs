//! The geometry volume and its use (Kaplanyan & Dachsbacher, I3D 2010, §5.3-5.4): occlusion
//! on the first step too, which a VPL's own surface does not darken; a wall of blocking surfels attenuates the light that crosses
//! it, by the same factor from either side (the crate's two-sided evaluation, see
//! `propagate`); an empty geometry volume changes no bit; views merge without counting a
//! surface twice (the rule of `inject_geometry`); and the lookup's dampening removes light that
//! reaches a surface from behind it.
//!
//! A measured limit worth knowing: the L1 projection of the blocking lobe peaks at 0.75, not
//! 1, so without a gain an opaque wall (blocking area = cell cross-section) transmits 26 % of
//! the light behind it in this setup; the crate's blocking gain 4/3
//! (`eyelight_lpv::inject::BLOCKING_GAIN`) brings the peak to 1 (the test prints the share).

use eyelight_lpv::{
    inject_flux_sources, inject_geometry, inject_vpls, lookup, propagate, sh, Cascade, FluxSource,
    GeometryVolume, LookupOptions, LpvConfig, PropagationOptions, RsmTexel, ShVolume, Surfel,
};
use glam::Vec3;

const N: u32 = 16;

/// One cascade of 16³ cells of 1 m whose grid coordinates equal world coordinates.
fn cascade() -> Cascade {
    let config = LpvConfig {
        resolution: N,
        cascades: 1,
        finest_cell_size: 1.0,
        blend_cells: 0.0,
    };
    let c = config.cascades_around(Vec3::splat(8.5)).unwrap()[0];
    assert_eq!(c.origin_cell, glam::IVec3::ZERO);
    c
}

/// A wall in the plane x = 8 (GV corner plane), one surfel of 1 m² per GV cell, normal +x.
fn wall() -> Vec<Surfel> {
    let mut out = Vec::new();
    for y in 0..=N {
        for z in 0..=N {
            out.push(Surfel {
                position: [8.0, y as f32, z as f32],
                normal: [1.0, 0.0, 0.0],
                area: 1.0,
            });
        }
    }
    out
}

fn source_at(c: &Cascade, p: [f32; 3]) -> Vec<ShVolume> {
    let mut v = vec![ShVolume::new(N)];
    let r = inject_flux_sources(
        std::slice::from_ref(c),
        &mut v,
        &[FluxSource {
            position: p,
            flux: [100.0; 3],
        }],
    )
    .unwrap();
    assert_eq!(r.injected, vec![1]);
    v
}

fn irradiance(c: &Cascade, v: &ShVolume, p: Vec3, n: Vec3) -> f32 {
    lookup::cascade_irradiance(
        c,
        v,
        p,
        n,
        &LookupOptions {
            dampen: false,
            ..LookupOptions::default()
        },
    )[0]
}

#[test]
fn the_first_step_is_occluded_but_not_by_a_vpls_own_surface() {
    let c = cascade();
    let (gv, _) = inject_geometry(&c, &[&wall()]);
    let g = std::slice::from_ref(&gv);
    let step = |v: &[ShVolume], g: Option<&[GeometryVolume]>| {
        propagate(
            v,
            g,
            &PropagationOptions {
                iterations: 1,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let a0 = |v: &ShVolume, cell: [u32; 3]| v.cell(0, c.cell_index(cell))[0];
    // A source in the cell before the wall (x = 8): one step carries light into the cell
    // beyond only through the wall, which now blocks it (the paper's unoccluded first step
    // carried a whole cell's worth through every wall).
    let v = source_at(&c, [7.5, 8.5, 8.5]);
    let (free, walled) = (step(&v, None), step(&v, Some(g)));
    let through = a0(&walled[0], [8, 8, 8]) / a0(&free[0], [8, 8, 8]);
    // A VPL on the wall's −x face, injected half a cell along its normal into cell 7: its
    // own surface lies in the plane of that cell's back face, so its forward light (cell 6)
    // is not blocked at all and its total is barely touched.
    let mut vpl = vec![ShVolume::new(N)];
    inject_vpls(
        std::slice::from_ref(&c),
        &mut vpl,
        &[RsmTexel {
            position: [8.0, 8.5, 8.5],
            normal: [-1.0, 0.0, 0.0],
            flux: [100.0; 3],
            area: 1.0,
        }],
    )
    .unwrap();
    let (vfree, vwalled) = (step(&vpl, None), step(&vpl, Some(g)));
    let forward = a0(&vwalled[0], [6, 8, 8]) / a0(&vfree[0], [6, 8, 8]);
    let total = vwalled[0].total_flux()[0] / vfree[0].total_flux()[0];
    println!(
        "first step: through the wall {through:.4} of free space; a VPL on the wall: forward \
         {forward:.6}, total {total:.4}"
    );
    assert!(through < 0.1, "{through}");
    assert_eq!(forward, 1.0);
    assert!(total > 0.9, "{total}");
}

#[test]
fn an_empty_geometry_volume_changes_no_bit() {
    let c = cascade();
    let v = source_at(&c, [5.5, 8.5, 8.5]);
    let empty = [GeometryVolume::new(N)];
    let o = PropagationOptions::default();
    assert_eq!(
        propagate(&v, Some(&empty), &o).unwrap(),
        propagate(&v, None, &o).unwrap()
    );
}

#[test]
fn a_wall_attenuates_light_from_either_side_alike() {
    let c = cascade();
    let (gv, report) = inject_geometry(&c, &[&wall()]);
    assert_eq!(report.injected, vec![(N as u64 + 1).pow(2)]);
    let gv = [gv];
    let o = PropagationOptions::default();
    let mut ratios = Vec::new();
    for (src, probe, n) in [
        ([5.5, 8.5, 8.5], Vec3::new(10.5, 8.5, 8.5), Vec3::NEG_X),
        ([10.5, 8.5, 8.5], Vec3::new(5.5, 8.5, 8.5), Vec3::X),
    ] {
        let v = source_at(&c, src);
        let free = propagate(&v, None, &o).unwrap();
        let walled = propagate(&v, Some(&gv), &o).unwrap();
        let behind = irradiance(&c, &walled[0], probe, n) / irradiance(&c, &free[0], probe, n);
        // On the source's own side the wall (which reflects nothing) changes little.
        let front_probe = Vec3::from_array(src) + Vec3::Y;
        let front = irradiance(&c, &walled[0], front_probe, Vec3::NEG_Y)
            / irradiance(&c, &free[0], front_probe, Vec3::NEG_Y);
        println!("source {src:?}: behind the wall {behind:.4} of free space, beside the source {front:.4}");
        assert!(behind < 0.5, "{behind}");
        assert!(front > 0.97, "{front}");
        ratios.push(behind);
    }
    assert!((ratios[0] / ratios[1] - 1.0).abs() < 1e-4, "{ratios:?}");
}

#[test]
fn views_merge_without_counting_a_surface_twice() {
    let c = cascade();
    let w = wall();
    let (one, _) = inject_geometry(&c, &[&w]);
    let (twice, report) = inject_geometry(&c, &[&w, &w]);
    assert_eq!(one, twice);
    assert_eq!(report.injected, vec![w.len() as u64; 2]);

    let s = |x: f32, area: f32| Surfel {
        position: [x, 4.0, 4.0],
        normal: [0.0, 1.0, 0.0],
        area,
    };
    // Different cells: both views' surfaces are kept.
    let (gv, _) = inject_geometry(&c, &[&[s(2.0, 0.5)], &[s(6.0, 0.25)]]);
    let at = |x: usize| gv.cell(gv.cell_index(x, 4, 4));
    let g = eyelight_lpv::inject::BLOCKING_GAIN;
    let lobe = |a: f32| sh::scale(sh::cosine_lobe(Vec3::Y), g * a / 1.0);
    assert_eq!(at(2), lobe(0.5));
    assert_eq!(at(6), lobe(0.25));
    // The same cell: the view that covers more wins (either order), no sum.
    for views in [
        [&[s(2.0, 0.5)][..], &[s(2.1, 0.75)][..]],
        [&[s(2.1, 0.75)], &[s(2.0, 0.5)]],
    ] {
        let (gv, _) = inject_geometry(&c, &views);
        assert_eq!(gv.cell(gv.cell_index(2, 4, 4)), lobe(0.75));
    }
}

#[test]
fn light_reaching_a_surface_from_behind_is_dampened() {
    let c = cascade();
    // A VPL lobe travelling −x in cell x = 7, just behind a surface at x = 8 facing +x.
    let mut v = vec![ShVolume::new(N)];
    let cell = c.cell_index([7, 8, 8]);
    for colour in 0..3 {
        v[0].add_to_cell(colour, cell, sh::scale(sh::cosine_lobe(Vec3::NEG_X), 10.0));
    }
    let lit = propagate(&v, None, &PropagationOptions::default()).unwrap();
    let p = Vec3::new(8.0, 8.5, 8.5);
    let raw = lookup::cascade_irradiance(
        &c,
        &lit[0],
        p,
        Vec3::X,
        &LookupOptions {
            dampen: false,
            ..LookupOptions::default()
        },
    );
    let damped = lookup::cascade_irradiance(&c, &lit[0], p, Vec3::X, &LookupOptions::default());
    println!(
        "leak through the surface: {:.4} lx raw, {:.4} lx dampened",
        raw[0], damped[0]
    );
    assert!(raw[0] > 1.0);
    assert!(damped[0] < 0.1 * raw[0]);
    // Facing the other way (the side the light is on) nothing is dampened.
    let f = lookup::dampening(&c, &lit[0], Vec3::new(7.0, 8.5, 8.5), Vec3::NEG_X);
    assert_eq!(f, 1.0);
}
