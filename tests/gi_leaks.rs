//! Light does not leak through walls, through the GPU renderer, against Mitsuba 3: the outside
//! bench's closed rooms lit by the sun only through a window (`benches/outside_gi`, zero-
//! thickness and 0.25 m walls on a sunlit lawn), rendered by `GpuRenderer` at the defaults
//! (cells fitted as `eyelight render` fits them) and compared with the committed one-bounce
//! references by the bench's block error (`benches/outside_gi/bench.py`: luminance averaged
//! over 4×4 blocks, mean of `|A − R| / (R + ε)` with `ε` = 1 % of the reference's mean block,
//! the unit scale fitted once on the direct frames: `Σ Y_ref,direct / Σ Y_off`).
//!
//! The bench measured 9.75 (thin walls) and 3.15 (thick walls) while the sunlit lawn's light
//! crossed the walls (before the lookup's visibility of corner cells and the occluded first
//! propagation step, docs/gi.md), and 5.58 and 1.46 after; no GI gives 3.45 and 0.607. The
//! bounds sit between: they fail on the leak, not on noise.

use std::path::PathBuf;

use eyelight::renderer::{FrameInputs, GpuRenderer, Renderer};
use eyelight_hdr::{read_image, ReadOptions};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions};

fn bench() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/outside_gi")
}

fn luminance(p: &[f32; 3]) -> f64 {
    0.2126390059 * p[0] as f64 + 0.7151686788 * p[1] as f64 + 0.0721923154 * p[2] as f64
}

fn reference(name: &str, kind: &str) -> (u32, u32, Vec<f64>) {
    let path = bench().join("reference").join(format!("{name}_{kind}.exr"));
    let img = read_image(&path, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (
        img.width,
        img.height,
        img.pixels.iter().map(luminance).collect(),
    )
}

/// The bench's block error of `a` against `r` (`w × h` luminance frames).
fn block_error(a: &[f64], r: &[f64], w: usize, h: usize) -> f64 {
    const B: usize = 4;
    let (bw, bh) = (w / B, h / B);
    let mean = |f: &[f64], bx: usize, by: usize| {
        let mut s = 0.0;
        for y in by * B..(by + 1) * B {
            for x in bx * B..(bx + 1) * B {
                s += f[y * w + x];
            }
        }
        s / (B * B) as f64
    };
    let blocks = |f: &[f64]| -> Vec<f64> {
        (0..bh)
            .flat_map(|by| (0..bw).map(move |bx| (bx, by)))
            .map(|(bx, by)| mean(f, bx, by))
            .collect()
    };
    let (ba, br) = (blocks(a), blocks(r));
    let eps = 0.01 * br.iter().sum::<f64>() / br.len() as f64;
    ba.iter()
        .zip(&br)
        .map(|(a, r)| (a - r).abs() / (r + eps))
        .sum::<f64>()
        / br.len() as f64
}

/// (no GI, LPV) block errors against the one-bounce reference.
fn errors(name: &str) -> (f64, f64) {
    let (w, h, direct) = reference(name, "direct");
    let (_, _, one) = reference(name, "one");
    let scene = load_gltf(
        &bench().join("scenes").join(format!("{name}.gltf")),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene;
    let frame = |mut r: GpuRenderer| -> Vec<f64> {
        let input = FrameInputs {
            camera: scene.cameras[0].clone(),
            lights: scene.lights.clone(),
            objects: vec![ObjectPose::IDENTITY; r.objects().names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        r.render(&input)
            .unwrap()
            .pixels
            .iter()
            .map(luminance)
            .collect()
    };
    let off = frame(GpuRenderer::with_gi(&scene, w, h, None).unwrap());
    let lpv = frame(GpuRenderer::new(&scene, w, h).unwrap());
    let scale = direct.iter().sum::<f64>() / off.iter().sum::<f64>().max(1e-30);
    let scaled = |f: Vec<f64>| -> Vec<f64> { f.into_iter().map(|v| v * scale).collect() };
    let (w, h) = (w as usize, h as usize);
    (
        block_error(&scaled(off), &one, w, h),
        block_error(&scaled(lpv), &one, w, h),
    )
}

#[test]
fn the_sunlit_lawn_does_not_light_the_closed_window_rooms() {
    for (name, bound) in [("window_room_thick", 2.3), ("window_room_thin", 7.5)] {
        let (off, lpv) = errors(name);
        println!(
            "{name}: block error against one bounce, no GI {off:.3}, LPV {lpv:.3} (bound {bound})"
        );
        assert!(off.is_finite() && lpv.is_finite());
        assert!(lpv <= bound, "{name}: LPV {lpv:.3} > {bound}");
    }
}
