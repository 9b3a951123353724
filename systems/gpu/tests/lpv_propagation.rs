//! Contract: the GPU LPV propagation (`LpvPropagationPass`) equals the CPU specification
//! (`eyelight_lpv::propagate`) on injected configurations — a point source and a cosine lobe
//! in one 14³ cascade (not a multiple of the 8 × 8 workgroup), random VPLs injected into
//! the default 3 × 32³ cascades, a wall of blocking surfels in the geometry volume — with and
//! without the clamp, with and without occlusion: every accumulated coefficient within
//! `TOLERANCE` × the largest |value| of its cascade. The output buffers are pre-filled with NaN,
//! so an unwritten cell fails; zero iterations return the injected volume bit for bit; reruns
//! give identical bits. Runs on whatever adapter the environment selects (lavapipe in CI); no
//! adapter is a failure, not a skip.

use eyelight_gpu::{GpuContext, LpvPropagationPass};
use eyelight_lpv::{
    inject_flux_sources, inject_geometry, inject_vpls, propagate, sh, Cascade, FluxSource,
    GeometryVolume, LpvConfig, PropagationOptions, RsmTexel, ShVolume, Surfel,
};
use glam::Vec3;

/// Bound on `max |gpu − cpu| / max |cpu|` per cascade: the device may fuse multiply-adds
/// (one rounding less per `a·b + c`), nothing else differs. Measured on lavapipe: see the
/// printed errors (`cargo test -p eyelight-gpu --test lpv_propagation -- --nocapture`).
const TOLERANCE: f64 = 1e-6;

fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e}"))
}

/// Largest |gpu − cpu| relative to the cascade's largest |cpu|; panics on a non-finite GPU
/// value (an unwritten NaN sentinel).
fn relative_error(name: &str, cpu: &ShVolume, gpu: &ShVolume) -> f64 {
    let scale = cpu
        .as_slice()
        .iter()
        .fold(0.0f64, |m, &v| m.max((v as f64).abs()));
    assert!(scale > 0.0, "{name}: the CPU volume is all zero");
    let mut worst = 0.0f64;
    for (i, (&c, &g)) in cpu.as_slice().iter().zip(gpu.as_slice()).enumerate() {
        assert!(g.is_finite(), "{name}: GPU value {i} is {g} (unwritten?)");
        worst = worst.max((c as f64 - g as f64).abs());
    }
    worst / scale
}

/// Runs both sides and checks every cascade; returns the GPU result.
fn check(
    name: &str,
    ctx: &GpuContext,
    injected: &[ShVolume],
    geometry: Option<&[GeometryVolume]>,
    options: &PropagationOptions,
) -> Vec<ShVolume> {
    let cpu = propagate(injected, geometry, options).unwrap();
    let res: Vec<u32> = injected.iter().map(|v| v.resolution()).collect();
    let mut pass = LpvPropagationPass::new(ctx, &res).unwrap();
    pass.fill(ctx, f32::NAN);
    let gpu = pass.propagate(ctx, injected, geometry, options).unwrap();
    for (k, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        let e = relative_error(name, c, g);
        println!(
            "{name} cascade {k} ({}³): max |gpu − cpu| / max |cpu| = {e:.3e}",
            c.resolution()
        );
        assert!(
            e <= TOLERANCE,
            "{name} cascade {k}: relative error {e:.3e} > {TOLERANCE:e}"
        );
    }
    gpu
}

fn options(iterations: u32, clamp: bool, occlusion: bool) -> PropagationOptions {
    PropagationOptions {
        iterations,
        clamp,
        occlusion,
    }
}

/// One cascade of `n`³ cells of 1 m whose grid coordinates equal world coordinates.
fn unit_cascade(n: u32) -> Cascade {
    let config = LpvConfig {
        resolution: n,
        cascades: 1,
        finest_cell_size: 1.0,
        blend_cells: 0.0,
    };
    let c = config
        .cascades_around(Vec3::splat(n as f32 / 2.0 + 0.5))
        .unwrap()[0];
    assert_eq!(c.origin_cell, glam::IVec3::ZERO);
    c
}

/// An isotropic point source and a cosine lobe in a 14³ volume (not a multiple of the 8-wide workgroup).
fn point_and_lobe() -> Vec<ShVolume> {
    let c = unit_cascade(14);
    let mut v = vec![ShVolume::new(14)];
    let sources = [FluxSource {
        position: [6.5, 6.5, 6.5],
        flux: [1000.0, 500.0, 250.0],
    }];
    inject_flux_sources(&[c], &mut v, &sources).unwrap();
    let lobe = sh::cosine_lobe(Vec3::new(0.3, -0.5, 0.8).normalize());
    v[0].add_to_cell(1, c.cell_index([2, 9, 4]), sh::scale(lobe, 300.0));
    v
}

/// Xorshift in [0, 1).
fn rng(seed: u64) -> impl FnMut() -> f32 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// 5000 random VPLs injected into the default cascades (3 × 32³) and random surfels in their
/// geometry volumes.
fn random_vpls() -> (Vec<ShVolume>, Vec<GeometryVolume>) {
    let cascades = LpvConfig::default()
        .cascades_around(Vec3::new(0.3, 1.7, -2.1))
        .unwrap();
    let mut next = rng(0x2545_f491_4f6c_dd1d);
    let mut texels = Vec::new();
    let mut surfels = Vec::new();
    for _ in 0..5000 {
        let p = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 30.0;
        let n = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::Y);
        texels.push(RsmTexel {
            position: p.to_array(),
            normal: n.to_array(),
            flux: [next(), next(), next()],
            area: 0.01 + next() * 0.2,
        });
        surfels.push(Surfel {
            position: p.to_array(),
            normal: n.to_array(),
            area: 0.05,
        });
    }
    let mut volumes: Vec<ShVolume> = cascades
        .iter()
        .map(|c| ShVolume::new(c.resolution))
        .collect();
    let report = inject_vpls(&cascades, &mut volumes, &texels).unwrap();
    assert!(report.injected.iter().all(|&k| k > 0), "{report:?}");
    let views: [&[Surfel]; 1] = [&surfels];
    let geometry = cascades
        .iter()
        .map(|c| inject_geometry(c, &views).0)
        .collect();
    (volumes, geometry)
}

/// Random light and blocking in one `n`³ volume of any size (the CPU injection wants an even
/// cascade, the propagation does not): a cosine lobe of random direction and flux in one light
/// cell of ten per colour, a clamped-cosine blocking lobe of random direction and strength
/// (up to a whole cell's worth) in one GV cell of five.
fn random_volume(n: u32) -> (Vec<ShVolume>, Vec<GeometryVolume>) {
    let mut next = rng(0x9e37_79b9_7f4a_7c15);
    let mut dir = || Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::Y);
    let mut v = ShVolume::new(n);
    let mut g = GeometryVolume::new(n);
    let mut pick = rng(0x2545_f491_4f6c_dd1d);
    for cell in 0..(n as usize).pow(3) {
        for colour in 0..3 {
            if pick() < 0.1 {
                v.add_to_cell(
                    colour,
                    cell,
                    sh::scale(sh::cosine_lobe(dir()), 100.0 * pick()),
                );
            }
        }
    }
    for cell in 0..g.plane_len() {
        if pick() < 0.2 {
            g.add_to_cell(cell, sh::scale(sh::cosine_lobe(dir()), pick()));
        }
    }
    assert!(!g.is_empty());
    (vec![v], vec![g])
}

/// A source at x = 4.5 and an opaque wall in the GV plane x = 8 of a 16³ cascade.
fn wall() -> (Vec<ShVolume>, Vec<GeometryVolume>) {
    let c = unit_cascade(16);
    let mut v = vec![ShVolume::new(16)];
    let sources = [FluxSource {
        position: [4.5, 8.5, 8.5],
        flux: [1000.0, 1000.0, 1000.0],
    }];
    inject_flux_sources(&[c], &mut v, &sources).unwrap();
    let mut surfels = Vec::new();
    for y in 0..=16 {
        for z in 0..=16 {
            surfels.push(Surfel {
                position: [8.0, y as f32, z as f32],
                normal: [1.0, 0.0, 0.0],
                area: 1.0,
            });
        }
    }
    let views: [&[Surfel]; 1] = [&surfels];
    let (gv, _) = inject_geometry(&c, &views);
    assert!(!gv.is_empty());
    (v, vec![gv])
}

#[test]
fn point_source_and_lobe_match_the_cpu() {
    let ctx = ctx();
    let v = point_and_lobe();
    for clamp in [true, false] {
        let gpu = check(
            &format!("point+lobe clamp={clamp}"),
            &ctx,
            &v,
            None,
            &options(8, clamp, false),
        );
        // Light has travelled: a cell 6 cells from the source is lit.
        let lit = gpu[0].cell(0, unit_cascade(14).cell_index([6, 6, 6 + 6]))[0];
        assert!(lit > 0.0, "no light 6 cells from the source");
    }
}

#[test]
fn zero_iterations_return_the_injected_volume() {
    let ctx = ctx();
    let v = point_and_lobe();
    let mut pass = LpvPropagationPass::new(&ctx, &[14]).unwrap();
    pass.fill(&ctx, f32::NAN);
    let gpu = pass
        .propagate(&ctx, &v, None, &options(0, true, true))
        .unwrap();
    assert_eq!(gpu[0].as_slice(), v[0].as_slice());
}

#[test]
fn random_vpls_match_the_cpu_with_and_without_occlusion() {
    let ctx = ctx();
    let (v, g) = random_vpls();
    check(
        "vpls clamp+occlusion",
        &ctx,
        &v,
        Some(&g),
        &options(8, true, true),
    );
    check(
        "vpls linear+occlusion",
        &ctx,
        &v,
        Some(&g),
        &options(8, false, true),
    );
    check("vpls clamp", &ctx, &v, Some(&g), &options(8, true, false));
}

/// The pass keeps the running sum every second step and writes it in the last one, so every
/// iteration count (odd and even, one, two) is checked, here in an odd-sized volume (13³: the
/// seed's one-cell-per-invocation variant, partial workgroups on every axis) with random
/// occluders; and zero iterations give the injected volume bit for bit at this size too.
#[test]
fn every_iteration_count_in_an_odd_cascade_matches_the_cpu() {
    let ctx = ctx();
    let (v, g) = random_volume(13);
    for iterations in 1..=9 {
        check(
            &format!("13³ clamp+occlusion, {iterations} iterations"),
            &ctx,
            &v,
            Some(&g),
            &options(iterations, true, true),
        );
    }
    check(
        "13³ linear, 5 iterations",
        &ctx,
        &v,
        None,
        &options(5, false, false),
    );
    let mut pass = LpvPropagationPass::new(&ctx, &[13]).unwrap();
    pass.fill(&ctx, f32::NAN);
    let gpu = pass
        .propagate(&ctx, &v, Some(&g), &options(0, true, true))
        .unwrap();
    assert_eq!(gpu[0].as_slice(), v[0].as_slice());
}

#[test]
fn a_wall_blocks_on_the_gpu_as_on_the_cpu() {
    let ctx = ctx();
    let (v, g) = wall();
    let occluded = check(
        "wall clamp+occlusion",
        &ctx,
        &v,
        Some(&g),
        &options(8, true, true),
    );
    let free = check("wall clamp", &ctx, &v, None, &options(8, true, false));
    // Behind the wall (x = 10) the occluded result is darker than the free one: the GPU's
    // geometry volume is used, not ignored.
    let cell = unit_cascade(16).cell_index([10, 8, 8]);
    let (o, f) = (occluded[0].cell(0, cell)[0], free[0].cell(0, cell)[0]);
    println!("behind the wall: occluded {o}, free {f}");
    assert!(o > 0.0 && o < 0.5 * f, "occluded {o}, free {f}");
}

#[test]
fn reruns_give_identical_bits() {
    let ctx = ctx();
    let (v, g) = random_vpls();
    let res: Vec<u32> = v.iter().map(|v| v.resolution()).collect();
    let mut pass = LpvPropagationPass::new(&ctx, &res).unwrap();
    let o = options(8, true, true);
    let first = pass.propagate(&ctx, &v, Some(&g), &o).unwrap();
    pass.fill(&ctx, f32::NAN);
    let second = pass.propagate(&ctx, &v, Some(&g), &o).unwrap();
    let mut fresh = LpvPropagationPass::new(&ctx, &res).unwrap();
    let third = fresh.propagate(&ctx, &v, Some(&g), &o).unwrap();
    for k in 0..v.len() {
        let bits = |x: &ShVolume| x.as_slice().iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&first[k]),
            bits(&second[k]),
            "cascade {k}: rerun differs"
        );
        assert_eq!(
            bits(&first[k]),
            bits(&third[k]),
            "cascade {k}: new pass differs"
        );
    }
}

#[test]
fn mismatched_inputs_are_errors() {
    let ctx = ctx();
    assert!(LpvPropagationPass::new(&ctx, &[]).is_err());
    assert!(LpvPropagationPass::new(&ctx, &[0]).is_err());
    let mut pass = LpvPropagationPass::new(&ctx, &[8]).unwrap();
    let e = pass
        .propagate(&ctx, &[ShVolume::new(9)], None, &options(1, true, true))
        .unwrap_err();
    assert!(e.to_string().contains("[8]"), "{e}");
    let e = pass
        .propagate(&ctx, &[ShVolume::new(8)], None, &options(65, true, true))
        .unwrap_err();
    assert!(e.to_string().contains("iterations"), "{e}");
}
