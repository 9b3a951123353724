//! Stability under camera motion, through the CPU specification: a camera step of 1 mm changes
//! the indirect irradiance at fixed surface points by at most 1 %, and a step of 1 cm by at most
//! 3 %, measured as the mean relative change
//!
//! ```text
//! Δ = Σ_p |Y₁(p) − Y₀(p)| / Σ_p Y₀(p)
//! ```
//!
//! over surface probes `p` (points on the room's walls, floor and ceiling, each with its
//! normal), `Y` the luminance of the irradiance (Rec.709 weights). The scene: a 3 × 2.5 × 4 m
//! room as triangles, its geometry volume from the triangles' surface samples
//! (`eyelight_lpv::surface`, no view), lit by VPLs of a spot pool on the floor; the cells
//! fitted to it (`LpvConfig::fitted`). The base positions put the camera just before a
//! finest-cell boundary on each axis (the step crosses it, and the cascades move by one cell:
//! the worst case) and in the middle of a cell.

use eyelight_lpv::{
    sample_triangles, LookupOptions, Lpv, LpvConfig, LpvInputs, PropagationOptions, RsmTexel,
    Surfel,
};
use glam::Vec3;

const LO: Vec3 = Vec3::new(-1.5, 0.0, -2.0);
const HI: Vec3 = Vec3::new(1.5, 2.5, 2.0);

/// The room's six faces as triangles (two per face).
fn room() -> Vec<[Vec3; 3]> {
    let (l, h) = (LO, HI);
    let quad = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| [[a, b, c], [a, c, d]];
    let mut t = Vec::new();
    t.extend(quad(
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(h.x, l.y, l.z),
        Vec3::new(h.x, l.y, h.z),
        Vec3::new(l.x, l.y, h.z),
    ));
    t.extend(quad(
        Vec3::new(l.x, h.y, l.z),
        Vec3::new(l.x, h.y, h.z),
        Vec3::new(h.x, h.y, h.z),
        Vec3::new(h.x, h.y, l.z),
    ));
    t.extend(quad(
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(l.x, l.y, h.z),
        Vec3::new(l.x, h.y, h.z),
        Vec3::new(l.x, h.y, l.z),
    ));
    t.extend(quad(
        Vec3::new(h.x, l.y, l.z),
        Vec3::new(h.x, h.y, l.z),
        Vec3::new(h.x, h.y, h.z),
        Vec3::new(h.x, l.y, h.z),
    ));
    t.extend(quad(
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(l.x, h.y, l.z),
        Vec3::new(h.x, h.y, l.z),
        Vec3::new(h.x, l.y, l.z),
    ));
    t.extend(quad(
        Vec3::new(l.x, l.y, h.z),
        Vec3::new(h.x, l.y, h.z),
        Vec3::new(h.x, h.y, h.z),
        Vec3::new(l.x, h.y, h.z),
    ));
    t
}

/// A spot's pool of light on the floor as RSM texels (5 cm, flux falling off from (0.4, 0,
/// −0.5)), plus a lit patch of the +x wall.
fn vpls() -> Vec<RsmTexel> {
    let mut out = Vec::new();
    for i in 0..60 {
        for j in 0..80 {
            let x = LO.x + (i as f32 + 0.5) * 0.05;
            let z = LO.z + (j as f32 + 0.5) * 0.05;
            let r2 = (x - 0.4).powi(2) + (z + 0.5).powi(2);
            let w = 40.0 / (1.0 + 4.0 * r2);
            out.push(RsmTexel {
                position: [x, 0.0, z],
                normal: [0.0, 1.0, 0.0],
                flux: [0.8 * w * 0.0025, 0.5 * w * 0.0025, 0.3 * w * 0.0025],
                area: 0.0025,
            });
        }
    }
    for i in 0..20 {
        for j in 0..20 {
            out.push(RsmTexel {
                position: [HI.x, 0.5 + i as f32 * 0.05, -1.0 + j as f32 * 0.05],
                normal: [-1.0, 0.0, 0.0],
                flux: [0.01, 0.02, 0.01],
                area: 0.0025,
            });
        }
    }
    out
}

/// Probes on every face, 2 cm inside the room, facing into it.
fn probes() -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    let e = 0.02;
    for i in 0..9 {
        for j in 0..9 {
            let (u, v) = ((i as f32 + 0.5) / 9.0, (j as f32 + 0.5) / 9.0);
            let x = LO.x + u * (HI.x - LO.x);
            let y = LO.y + u * (HI.y - LO.y);
            let z = LO.z + v * (HI.z - LO.z);
            let yv = LO.y + v * (HI.y - LO.y);
            out.push((Vec3::new(x, LO.y + e, z), Vec3::Y));
            out.push((Vec3::new(x, HI.y - e, z), Vec3::NEG_Y));
            out.push((Vec3::new(LO.x + e, y, z), Vec3::X));
            out.push((Vec3::new(HI.x - e, y, z), Vec3::NEG_X));
            out.push((Vec3::new(x, yv, LO.z + e), Vec3::Z));
            out.push((Vec3::new(x, yv, HI.z - e), Vec3::NEG_Z));
        }
    }
    out
}

fn luminance(e: [f32; 3]) -> f64 {
    0.2126 * e[0] as f64 + 0.7152 * e[1] as f64 + 0.0722 * e[2] as f64
}

struct Setup {
    config: LpvConfig,
    texels: Vec<RsmTexel>,
    surfels: Vec<Surfel>,
    probes: Vec<(Vec3, Vec3)>,
}

impl Setup {
    fn new(camera: Vec3) -> Setup {
        let config = LpvConfig::default().fitted(LO, HI, camera).unwrap();
        let surfels = sample_triangles(&room(), 0.5 * config.finest_cell_size).surfels;
        Setup {
            config,
            texels: vpls(),
            surfels,
            probes: probes(),
        }
    }

    fn frame(&self, camera: Vec3) -> Vec<f64> {
        let views: [&[Surfel]; 1] = [&self.surfels];
        let lpv = Lpv::build(
            &self.config,
            &PropagationOptions::default(),
            &LpvInputs {
                camera,
                vpls: &self.texels,
                sources: &[],
                geometry_views: &views,
            },
        )
        .unwrap();
        self.probes
            .iter()
            .map(|(p, n)| luminance(lpv.irradiance(*p, *n, &LookupOptions::default()).unwrap()))
            .collect()
    }
}

fn change(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    let den: f64 = a.iter().sum();
    num / den
}

#[test]
fn a_camera_step_of_1_mm_or_1_cm_barely_changes_the_indirect_light_on_the_walls() {
    let start = Vec3::new(0.3, 1.6, 1.2);
    let setup = Setup::new(start);
    let s = setup.config.finest_cell_size;
    // Just before a boundary of the finest cell on every axis (0.4 mm before it), and in the
    // middle of a cell.
    let edge = ((start / s).floor() + 1.0) * s - Vec3::splat(0.0004);
    let middle = ((start / s).floor() + 0.5) * s;
    let mut worst = [0.0f64; 2];
    for base in [edge, middle] {
        let e0 = setup.frame(base);
        assert!(e0.iter().sum::<f64>() > 0.0);
        for (k, step) in [0.001f32, 0.01].into_iter().enumerate() {
            for dir in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE.normalize()] {
                let d = change(&e0, &setup.frame(base + dir * step));
                println!("cell {s} m, base {base}, step {step} m along {dir}: Δ = {d:.4}");
                worst[k] = worst[k].max(d);
            }
        }
    }
    println!("worst: 1 mm {:.4}, 1 cm {:.4}", worst[0], worst[1]);
    assert!(worst[0] <= 0.01, "1 mm: {:.4}", worst[0]);
    assert!(worst[1] <= 0.03, "1 cm: {:.4}", worst[1]);
}
