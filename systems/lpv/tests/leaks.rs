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
