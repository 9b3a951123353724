//! Light does not leak through a closed wall, through the CPU specification: a closed
//! 4 × 3 × 4 m room of zero-thickness walls (one triangle per side of each face, seen from
//! both sides) whose sunlit roof carries VPLs on its outside, as a sun's RSM makes them. Inside,
//! the exact indirect light is zero (nothing inside is lit); the test bounds what the LPV puts
//! there against what it puts at the same distance outside, above the roof:
//!
//! ```text
//! leak = Σ_inside E(p) / Σ_outside E(p)        (luminance of the irradiance, probes facing the roof)
//! ```
//!
//! The geometry volume is the room's surface samples (`eyelight_lpv::surface`).

use eyelight_lpv::{
    sample_triangles, LookupOptions, Lpv, LpvConfig, LpvInputs, PropagationOptions, RsmTexel,
    Surfel,
};
use glam::Vec3;

const LO: Vec3 = Vec3::new(-2.0, 0.0, -2.0);
const HI: Vec3 = Vec3::new(2.0, 3.0, 2.0);

fn room() -> Vec<[Vec3; 3]> {
    let (l, h) = (LO, HI);
    let c = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { h.x } else { l.x },
            if y { h.y } else { l.y },
            if z { h.z } else { l.z },
        )
    };
    let mut t = Vec::new();
    let mut quad = |a: Vec3, b: Vec3, cc: Vec3, d: Vec3| {
        t.push([a, b, cc]);
        t.push([a, cc, d]);
    };
    quad(
        c(false, false, false),
        c(true, false, false),
        c(true, false, true),
        c(false, false, true),
    );
    quad(
        c(false, true, false),
        c(false, true, true),
        c(true, true, true),
        c(true, true, false),
    );
    quad(
        c(false, false, false),
        c(false, false, true),
        c(false, true, true),
        c(false, true, false),
    );
    quad(
        c(true, false, false),
        c(true, true, false),
        c(true, true, true),
        c(true, false, true),
    );
    quad(
        c(false, false, false),
        c(false, true, false),
        c(true, true, false),
        c(true, false, false),
    );
    quad(
        c(false, false, true),
        c(true, false, true),
        c(true, true, true),
        c(false, true, true),
    );
    t
}

/// The roof's outside under a sun of 10⁵ lx (albedo 0.5), 5 cm texels, normal up.
fn roof_vpls() -> Vec<RsmTexel> {
    let mut out = Vec::new();
    let a = 0.05f32 * 0.05;
    for i in 0..80 {
        for j in 0..80 {
            let phi = 0.5 * 1e5 * a;
            out.push(RsmTexel {
                position: [
                    LO.x + (i as f32 + 0.5) * 0.05,
                    HI.y,
                    LO.z + (j as f32 + 0.5) * 0.05,
                ],
                normal: [0.0, 1.0, 0.0],
                flux: [phi; 3],
                area: a,
            });
        }
    }
    out
}

fn luminance(e: [f32; 3]) -> f64 {
    0.2126 * e[0] as f64 + 0.7152 * e[1] as f64 + 0.0722 * e[2] as f64
}

#[test]
fn a_sunlit_roof_does_not_light_the_closed_room_under_it() {
    let camera = Vec3::new(0.3, 1.6, 0.4);
    let config = LpvConfig::default()
        .fitted(LO - 1.0, HI + 1.0, camera)
        .unwrap();
    let surfels = sample_triangles(&room(), 0.5 * config.finest_cell_size).surfels;
    let texels = roof_vpls();
    let views: [&[Surfel]; 1] = [&surfels];
    let lpv = Lpv::build(
        &config,
        &PropagationOptions::default(),
        &LpvInputs {
            camera,
            vpls: &texels,
            sources: &[],
            geometry_views: &views,
        },
    )
    .unwrap();
    let (mut inside, mut outside) = (0.0, 0.0);
    for i in 0..7 {
        for j in 0..7 {
            let (x, z) = (-1.5 + 0.5 * i as f32, -1.5 + 0.5 * j as f32);
            for d in [0.3f32, 0.6, 1.0] {
                let o = LookupOptions::default();
                inside += luminance(
                    lpv.irradiance(Vec3::new(x, HI.y - d, z), Vec3::Y, &o)
                        .unwrap(),
                );
                outside += luminance(
                    lpv.irradiance(Vec3::new(x, HI.y + d, z), Vec3::NEG_Y, &o)
                        .unwrap(),
                );
            }
        }
    }
    let leak = inside / outside;
    println!(
        "cell {} m: inside {inside:.4e}, outside {outside:.4e}, leak {leak:.4}",
        config.finest_cell_size
    );
    assert!(outside > 0.0);
    assert!(leak <= 0.02, "leak {leak:.4}");
}

/// A sunlit lawn around the room and its roof, as a sun's RSM over a wide scene makes them:
/// texels 0.4 m across (wider than the finest cell, so they go into the coarser cascades,
/// whose cells straddle the walls), normal up, under 10⁵ lx at albedo 0.5.
fn lawn_and_roof_vpls() -> Vec<RsmTexel> {
    let mut out = Vec::new();
    let t = 0.4f32;
    let a = t * t;
    let phi = 0.5 * 1e5 * a;
    for i in 0..60 {
        for j in 0..60 {
            let (x, z) = (-12.0 + (i as f32 + 0.5) * t, -12.0 + (j as f32 + 0.5) * t);
            let inside = x > LO.x && x < HI.x && z > LO.z && z < HI.z;
            out.push(RsmTexel {
                position: [x, if inside { HI.y } else { 0.0 }, z],
                normal: [0.0, 1.0, 0.0],
                flux: [phi; 3],
                area: a,
            });
        }
    }
    out
}

/// The irradiance's luminance summed over probes inside the room (a 7 × 7 grid at 0.3, 1 and
/// 2 m above the floor, facing up, and on the four walls' inner faces at mid-height facing
/// in), and over the same probes' mirror images 1 m outside each wall (facing the wall) —
/// lit by the lawn at a few metres, the scale of the light that leaks.
fn inside_and_outside(lpv: &Lpv, options: &LookupOptions) -> (f64, f64) {
    let (mut inside, mut outside) = (0.0, 0.0);
    for i in 0..7 {
        for j in 0..7 {
            let (x, z) = (-1.5 + 0.5 * i as f32, -1.5 + 0.5 * j as f32);
            for y in [0.3f32, 1.0, 2.0] {
                inside += luminance(
                    lpv.irradiance(Vec3::new(x, y, z), Vec3::Y, options)
                        .unwrap(),
                );
            }
        }
    }
    for k in 0..7 {
        let s = -1.5 + 0.5 * k as f32;
        for y in [0.5f32, 1.5, 2.5] {
            for (p, n) in [
                (Vec3::new(LO.x + 0.05, y, s), Vec3::X),
                (Vec3::new(HI.x - 0.05, y, s), Vec3::NEG_X),
                (Vec3::new(s, y, LO.z + 0.05), Vec3::Z),
                (Vec3::new(s, y, HI.z - 0.05), Vec3::NEG_Z),
            ] {
                inside += luminance(lpv.irradiance(p, n, options).unwrap());
                let q = p - n * 1.1;
                outside += luminance(lpv.irradiance(q, n, options).unwrap());
            }
        }
    }
    (inside, outside)
}

#[test]
fn a_sunlit_lawn_does_not_light_the_closed_room_through_the_coarse_cascades() {
    // The camera inside, cells fitted as on a 25 m lawn with the room's near fit: 0.25 m, so
    // the two coarser cascades have 0.5 and 1 m cells around a 4 m room.
    let camera = Vec3::new(0.3, 1.6, 0.4);
    let config = LpvConfig {
        finest_cell_size: 0.25,
        ..LpvConfig::default()
    };
    let surfels = sample_triangles(&room(), 0.5 * config.finest_cell_size).surfels;
    let mut ground = Vec::new();
    for (x0, z0, x1, z1) in [
        (-12.0f32, -12.0f32, 12.0f32, LO.z),
        (-12.0, HI.z, 12.0, 12.0),
        (-12.0, LO.z, LO.x, HI.z),
        (HI.x, LO.z, 12.0, HI.z),
    ] {
        let (a, b, c, d) = (
            Vec3::new(x0, 0.0, z0),
            Vec3::new(x1, 0.0, z0),
            Vec3::new(x1, 0.0, z1),
            Vec3::new(x0, 0.0, z1),
        );
        ground.push([a, c, b]);
        ground.push([a, d, c]);
    }
    let ground = sample_triangles(&ground, 0.5 * config.finest_cell_size).surfels;
    let texels = lawn_and_roof_vpls();
    let views: [&[Surfel]; 2] = [&surfels, &ground];
    let lpv = Lpv::build(
        &config,
        &PropagationOptions::default(),
        &LpvInputs {
            camera,
            vpls: &texels,
            sources: &[],
            geometry_views: &views,
        },
    )
    .unwrap();
    assert_eq!(lpv.vpl_report.injected[0], 0, "{:?}", lpv.vpl_report);
    let plain = LookupOptions {
        occlusion: false,
        ..LookupOptions::default()
    };
    let (in0, out0) = inside_and_outside(&lpv, &plain);
    let (in1, out1) = inside_and_outside(&lpv, &LookupOptions::default());
    println!(
        "plain trilinear: inside {in0:.4e}, outside {out0:.4e}, leak {:.4}; \
         visibility-weighted: inside {in1:.4e}, outside {out1:.4e}, leak {:.4}",
        in0 / out0,
        in1 / out1
    );
    assert!(out1 > 0.0 && out0 > 0.0);
    // Before the first propagation step was occluded and without the visibility: 0.102 (the
    // leak this bounds); first step occluded, plain trilinear: 0.054; both: 0.036.
    assert!(in1 / out1 <= 0.05, "leak {:.4}", in1 / out1);
}
