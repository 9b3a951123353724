//! Contract: the filtered illuminant estimators on the GPU (general grey
//! world, grey edge, second-order grey edge; `WhiteBalancePass::estimate`)
//! equal the CPU specification `eyelight_whitebalance::estimate` on the
//! committed photographs (downscaled by point sampling) and on hard inputs
//! (black, NaN/±Inf, negative, denormal, ×1e20 outliers, `f32::MAX`, a
//! partial last chunk):
//!
//! - the same fallback, used counts within 0.01 % of the pixels (printed;
//!   equal on every frame here on lavapipe);
//! - chromaticity within 0.01° of the CPU's: the angle between the GPU and
//!   CPU white RGB vectors (printed; at most 4e-6° on lavapipe), and RGB to
//!   1e-5 relative;
//! - reruns give identical bits;
//! - all of it at the downsampling factors k = 1 (the full frame), 2 and 4
//!   (`EstimateOptions::downsample`: the CPU's k × k box means, its rules
//!   for excluded pixels and partial border blocks);
//! - the visual system with a grey-edge white balance reports the pass's
//!   estimate, at k = 1 and 2.
//!
//! Runs on the adapter the environment selects (lavapipe in CI); no adapter
//! is a failure, not a skip.

use eyelight_gpu_visual::whitebalance::WhiteBalancePass;
use eyelight_gpu_visual::{VisualSettings, VisualSystem, WhiteBalanceSettings};
use eyelight_whitebalance::{estimate, Estimate, EstimateOptions, Estimator, ImageView, Scratch};

mod common;
use common::*;

/// A photograph with every class of hostile pixel sprinkled over it (one
/// pixel in `every`; `f32::MAX` pixels only `with_max`: they dominate any
/// power mean), and a band of rows scaled by 1e20.
fn sprinkled(w: usize, h: usize, px: &[[f32; 3]], every: usize, with_max: bool) -> Vec<[f32; 3]> {
    let mut s = 12345u32;
    px.iter()
        .enumerate()
        .map(|(i, &p)| {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            let y = i / w;
            if y > h / 2 && y < h / 2 + 6 {
                return p.map(|c| c * 1e20);
            }
            if !(s >> 8).is_multiple_of(every as u32) {
                return p;
            }
            match (s >> 4) % 8 {
                0 => [f32::NAN, 1.0, 1.0],
                1 => [f32::INFINITY, 0.0, 0.0],
                2 => [-1.0, -2.0, -3.0],
                3 => [1e-40, 1e-40, 1e-40],
                4 => [1e20, 1e20, 3e19],
                5 => [-0.5, 2.0, 0.1],
                6 if with_max => [f32::MAX, f32::MAX, f32::MAX],
                6 => [3e19, 2e20, 1e20],
                _ => [f32::NEG_INFINITY, 1.0, 1.0],
            }
        })
        .collect()
}

/// The angle between two RGB whites, degrees.
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot: f64 = (0..3).map(|c| a[c] * b[c]).sum();
    let na = (0..3).map(|c| a[c] * a[c]).sum::<f64>().sqrt();
    let nb = (0..3).map(|c| b[c] * b[c]).sum::<f64>().sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn compare(what: &str, cpu: &Estimate, gpu: &Estimate) {
    assert_eq!(cpu.total, gpu.total, "{what}: total");
    assert_eq!(cpu.fallback, gpu.fallback, "{what}: fallback");
    let du = cpu.used.abs_diff(gpu.used);
    let a = angle(cpu.rgb, gpu.rgb);
    let worst = (0..3)
        .map(|c| (cpu.rgb[c] - gpu.rgb[c]).abs() / cpu.rgb[c].abs().max(gpu.rgb[c].abs()))
        .fold(0.0, f64::max);
    eprintln!(
        "{what}: used {} vs {} ({du} apart), angle {a:.2e}°, rgb rel. {worst:.2e}, fallback {:?}",
        cpu.used, gpu.used, cpu.fallback
    );
    assert!(
        du as f64 <= 1e-4 * cpu.total as f64,
        "{what}: used {} vs {}",
        cpu.used,
        gpu.used
    );
    assert!(
        a <= 0.01 && worst <= 1e-5,
        "{what}: cpu {:?} gpu {:?}",
        cpu.rgb,
        gpu.rgb
    );
}

const ESTIMATORS: [Estimator; 7] = [
    Estimator::GeneralGreyWorld { p: 6.0, sigma: 2.0 },
    Estimator::GeneralGreyWorld {
        p: 1.0,
        sigma: 0.05,
    },
    Estimator::GreyEdge { p: 6.0, sigma: 1.0 },
    Estimator::GreyEdge { p: 2.5, sigma: 0.0 },
    Estimator::GreyEdge { p: 1.0, sigma: 3.3 },
    Estimator::GreyEdge2 { p: 6.0, sigma: 1.0 },
    Estimator::GreyEdge2 {
        p: 13.0,
        sigma: 2.0,
    },
];

#[test]
fn filtered_estimates_match_the_cpu_and_rerun_bit_identically() {
    let ctx = ctx();
    let mut frames: Vec<(String, usize, usize, Vec<[f32; 3]>)> = Vec::new();
    for (name, step) in [("Desk.exr", 4), ("Garden.exr", 2), ("MtTamWest.exr", 4)] {
        let (w, h, px) = photo(name, step);
        frames.push((name.to_string(), w, h, px));
    }
    // Hard inputs: a photograph with hostile pixels sprinkled over it and a
    // ×1e20 band, larger than three 65536-pixel chunks (the last partial).
    let (w, h, px) = photo("Desk.exr", 2);
    frames.push(("hard".into(), w, h, sprinkled(w, h, &px, 997, false)));
    // Densely hostile: every pixel within the filter's reach of one.
    frames.push((
        "dense".into(),
        300,
        200,
        sprinkled(300, 200, &px[..60_000], 7, true),
    ));
    frames.push(("black".into(), 64, 48, vec![[0.0; 3]; 64 * 48]));
    // Denormal texture: every value below f32::MIN_POSITIVE.
    let denormal: Vec<[f32; 3]> = (0..80 * 60)
        .map(|i| {
            let v = ((i * 7919) % 1000) as f32 * 1e-42;
            [v, 0.5 * v, 0.25 * v]
        })
        .collect();
    frames.push(("denormal".into(), 80, 60, denormal));
    // Thin frames: a single row and a single column (every pixel is border
    // for the derivatives).
    frames.push(("row".into(), 500, 1, px[..500].to_vec()));
    frames.push(("column".into(), 1, 500, px[..500].to_vec()));
    let cap = frames.iter().map(|f| f.3.len()).max().unwrap() as u32;
    let mut pass = WhiteBalancePass::new(&ctx, cap).unwrap();
    let mut scratch = Scratch::default();
    for (name, w, h, px) in &frames {
        let buf = upload(&ctx, px);
        let group = pass.bind(&ctx, &buf);
        let size = (*w as u32, *h as u32);
        for e in &ESTIMATORS {
            for (clip, downsample) in [(f32::INFINITY, 1), (50.0, 1), (f32::INFINITY, 2), (50.0, 4)]
            {
                let view = ImageView::new(*w, *h, px).unwrap();
                let opts = EstimateOptions { clip, downsample };
                let cpu = estimate(&view, e, &opts, &mut scratch).unwrap();
                let gpu = pass.estimate(&ctx, &group, size, e, &opts).unwrap();
                let what = format!("{name} {e:?} clip {clip} k {downsample}");
                compare(&what, &cpu, &gpu);
                let again = pass.estimate(&ctx, &group, size, e, &opts).unwrap();
                assert_eq!(
                    (gpu.rgb.map(f64::to_bits), gpu.used),
                    (again.rgb.map(f64::to_bits), again.used),
                    "{what}: rerun"
                );
            }
        }
    }
}

#[test]
fn the_visual_system_runs_a_filtered_white_balance() {
    let ctx = ctx();
    let (w, h, px) = photo("Garden.exr", 4);
    let est = Estimator::GreyEdge2 { p: 6.0, sigma: 1.0 };
    let mut seen = Vec::new();
    for downsample in [1, 2] {
        let settings = VisualSettings {
            white_balance: Some(WhiteBalanceSettings {
                estimator: est,
                downsample,
                temporal: None,
                ..Default::default()
            }),
            ..Default::default()
        };
        let mut v =
            VisualSystem::new(&ctx.device, &ctx.queue, w as u32, h as u32, settings).unwrap();
        v.upload(&px).unwrap();
        let got = v
            .frame(0.0, None)
            .unwrap()
            .estimate
            .expect("white balance on");
        let view = ImageView::new(w, h, &px).unwrap();
        let opts = EstimateOptions {
            downsample,
            ..EstimateOptions::default()
        };
        let cpu = estimate(&view, &est, &opts, &mut Scratch::default()).unwrap();
        compare(
            &format!("visual system grey-edge-2 k {downsample}"),
            &cpu,
            &got,
        );
        seen.push(got.total);
    }
    // The setting reaches the pass: k = 2 filters a quarter of the pixels.
    assert_eq!(seen[1], ((w.div_ceil(2)) * (h.div_ceil(2))) as u64);
}
