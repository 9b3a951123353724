//! Contract: the local tone-mapping operators on the GPU
//! (`eyelight_gpu_visual::local`: `reinhard-local`, `durand`, `ledda`)
//! match `eyelight_tonemap::Pipeline`, the specification, on the committed
//! photographs (point-sampled down to at most 256 px a side) and on hard
//! inputs (black, NaN/±Inf, negative, denormal, ×1e20 outliers):
//!
//! - PSNR ≥ 60 dB and a maximum absolute display error per operator
//!   ([`max_abs`]: reinhard-local 1e-4, durand 1e-3, ledda 5e-4, about ten
//!   times what lavapipe gives) for every operator, parameter variant and
//!   colour option, static and with an adaptation state other than the
//!   frame's own (the figures are printed; `--gamut none` keeps values above
//!   1, whose absolute error counts too);
//!   the frames cover the recursive and FIR Gaussians, the bilateral grid
//!   (with range cells widened past the grid's depth, σ_r = 0.01) and the
//!   exact bilateral filter (frames under 100 px a side), one pixel and one
//!   row;
//! - hard inputs stay finite and in [0, 1]; black stays exactly black;
//! - reruns give the same bits.
//!
//! Runs on the adapter the environment selects (lavapipe in CI); no adapter
//! is a failure, not a skip.

use eyelight_gpu_visual::{map_image, VisualSettings, VisualSystem};
use eyelight_tonemap::reinhard::Key;
use eyelight_tonemap::{ColorOptions, Gamut, OperatorParams, PipelineOptions};

mod common;
use common::*;

/// Every class of hostile pixel, spread over a frame of `n` pixels, with
/// smooth positive pixels between them.
fn hard(n: usize) -> Vec<[f32; 3]> {
    let mut s = 12345u32;
    (0..n)
        .map(|i| {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            let v = (s >> 8) as f32 / (1u32 << 24) as f32;
            match i % 12 {
                0 => [f32::NAN, 1.0, 1.0],
                1 => [f32::INFINITY, 0.0, 0.0],
                2 => [-1.0, -2.0, -3.0],
                3 => [1e-40, 1e-40, 1e-40],
                4 => [1e20 * v, 1e20, 3e19],
                5 => [-0.5, 2.0, 0.1],
                6 => [0.0, 0.0, 0.0],
                7 => [f32::NEG_INFINITY, 1.0, 1.0],
                8 => [-0.0, 0.5, 0.2],
                9 => [1e-39, 3.0, 1e-38],
                _ => [v * 100.0, v * 50.0, v * 10.0 + 1e-3],
            }
        })
        .collect()
}

const PSNR_MIN: f64 = 60.0;

/// The largest absolute display difference allowed for an operator
/// (lavapipe, 2026-12-15: 4.9e-6, 1.3e-4 — on a `--gamut none` value of
/// 5.4e4 — and 2.0e-5): f32 filters against the CPU's, whose bilateral
/// grid keeps its range coordinate in f64; an 8-bit step is 3.9e-3.
fn max_abs(name: &str) -> f64 {
    match name {
        "reinhard-local" => 1e-4,
        "durand" => 1e-3,
        _ => 5e-4,
    }
}

/// (label, operator, params): the three operators and variants of their
/// modes (automatic key, other scales; locality 0.5 and 0; other σ).
fn operators() -> Vec<(String, &'static str, OperatorParams)> {
    let mut v = vec![
        (
            "reinhard-local".to_string(),
            "reinhard-local",
            OperatorParams::default(),
        ),
        ("durand".to_string(), "durand", OperatorParams::default()),
        ("ledda".to_string(), "ledda", OperatorParams::default()),
    ];
    let mut p = OperatorParams::default();
    p.reinhard_local.key = Key::Auto;
    p.reinhard_local.scales = 5;
    p.reinhard_local.s_max = 80.0;
    v.push((
        "reinhard-local auto key, 5 scales to 80 px".into(),
        "reinhard-local",
        p,
    ));
    let mut p = OperatorParams::default();
    p.durand.contrast = 20.0;
    p.durand.sigma_spatial = 0.05;
    v.push(("durand c 20, σ_s 5 %".into(), "durand", p));
    // σ_r = 0.01: the hard frame's log luminances span about 21 decades
    // (1e-2 to 7e19 cd/m²), about 4300 range cells of σ_r/2, more than the
    // 1024 the grid may have, so the range cell is
    // widened (on the device, from the frame's range) and the range kernel
    // has fewer than 2 samples per σ.
    let mut p = OperatorParams::default();
    p.durand.sigma_range = 0.01;
    v.push(("durand σ_r 0.01 (widened range cells)".into(), "durand", p));
    let mut p = OperatorParams::default();
    p.ledda.locality = 0.5;
    v.push(("ledda locality 0.5".into(), "ledda", p));
    let mut p = OperatorParams::default();
    p.ledda.locality = 0.0;
    v.push(("ledda locality 0".into(), "ledda", p));
    v
}

fn frames() -> Vec<(String, usize, usize, Vec<[f32; 3]>)> {
    let mut frames: Vec<(String, usize, usize, Vec<[f32; 3]>)> = Vec::new();
    for (name, max) in [
        ("Desk.exr", 256),
        ("Garden.exr", 160),
        ("MtTamWest.exr", 200),
        // Under 100 px: σ_s = 2 % < 2 px, the exact bilateral filter.
        ("StillLife.exr", 90),
    ] {
        let (w, h, px) = photo_at_most(name, max);
        frames.push((format!("{name} {w}×{h}"), w, h, px));
    }
    frames.push(("hard 240×100".into(), 240, 100, hard(24_000)));
    frames.push(("hard 36×20".into(), 36, 20, hard(720)));
    // One pixel, and one row (every filter's border on both sides at once).
    frames.push(("hard 1×1".into(), 1, 1, vec![[5.0, 4.0, 3.0]]));
    frames.push(("hard 13×1".into(), 13, 1, hard(13)));
    frames
}

#[test]
fn the_local_operators_match_the_cpu_pipeline() {
    let ctx = ctx();
    let colors = [
        ColorOptions::default(),
        ColorOptions {
            saturation: 0.6,
            gamut: Gamut::Clip,
        },
        ColorOptions {
            saturation: 1.0,
            gamut: Gamut::None,
        },
    ];
    let frames = frames();
    for (k, (label, name, params)) in operators().into_iter().enumerate() {
        let variant = k >= 3;
        let mut worst = (f64::INFINITY, 0.0f64);
        for (fname, w, h, px) in &frames {
            let is_hard = fname.starts_with("hard");
            // Each case is a system of its own (shader builds are slow on
            // lavapipe): the colour options on the first photograph and the
            // hard frames; the variants on the first photograph and the
            // larger hard frame.
            let first = fname.starts_with("Desk");
            if variant && !(first || fname.starts_with("hard 240")) {
                continue;
            }
            let n_colors = if !variant && (is_hard || first) { 3 } else { 1 };
            for (ci, color) in colors.iter().enumerate().take(n_colors) {
                let options = PipelineOptions {
                    scale: if is_hard { 1.0 } else { 3.0 },
                    exposure: if ci == 1 { -1.0 } else { 0.0 },
                    color: *color,
                    ..Default::default()
                };
                let cpu = cpu_map(name, &params, options, *w, *h, px, None);
                let (gpu, _) = map_image(
                    &ctx,
                    *w as u32,
                    *h as u32,
                    px,
                    settings(name, &params, options),
                )
                .unwrap_or_else(|e| panic!("{label}: {e}"));
                let (psnr, max) = error(&cpu, &gpu);
                worst = (worst.0.min(psnr), worst.1.max(max));
                let what = format!("{label} on {fname}, colour {ci}");
                assert!(
                    psnr >= PSNR_MIN && max <= max_abs(name),
                    "{what}: {psnr:.1} dB, max {max:.2e}"
                );
                assert!(gpu.iter().flatten().all(|v| v.is_finite()), "{what}");
                if color.gamut != Gamut::None {
                    assert!(
                        gpu.iter().flatten().all(|v| (0.0..=1.0).contains(v)),
                        "{what}: out of [0, 1]"
                    );
                }
                for (i, p) in px.iter().enumerate() {
                    if *p == [0.0; 3] {
                        assert_eq!(gpu[i], [0.0; 3], "{what}: black pixel {i}");
                    }
                }
            }
        }
        eprintln!(
            "{label}: worst PSNR {:.1} dB, worst max abs error {:.2e}",
            worst.0, worst.1
        );
    }
}

#[test]
fn an_adapted_eye_gives_the_cpu_result_at_the_same_state() {
    // Frame 1 dark, frame 2 ten times brighter: the temporal model's state
    // at frame 2 is far from the frame's own log-average, so every per-frame
    // constant that reads it (durand's shift, ledda's offsets,
    // reinhard-local's scale) is exercised; the CPU maps the same frame at
    // the state the GPU system reports.
    let ctx = ctx();
    let (w, h, px) = photo_at_most("Garden.exr", 160);
    let bright: Vec<[f32; 3]> = px.iter().map(|p| p.map(|v| v * 2.0)).collect();
    for name in ["reinhard-local", "durand", "ledda"] {
        let params = OperatorParams::default();
        let s = VisualSettings {
            adaptation: Some(eyelight_gpu_visual::ModelKind::Exponential),
            ..settings(name, &params, PipelineOptions::default())
        };
        let mut v = VisualSystem::new(&ctx.device, &ctx.queue, w as u32, h as u32, s).unwrap();
        v.upload(&px).unwrap();
        v.frame(1.0 / 30.0, None).unwrap();
        v.upload(&bright).unwrap();
        let a = v.frame(1.0 / 30.0, None).unwrap().adaptation;
        let gpu = v.read_display().unwrap();
        let cpu = cpu_map(
            name,
            &params,
            PipelineOptions::default(),
            w,
            h,
            &bright,
            Some(a),
        );
        let (psnr, max) = error(&cpu, &gpu);
        eprintln!(
            "{name} adapted to {:.3} cd/m²: {psnr:.1} dB, max {max:.2e}",
            a.cone
        );
        assert!(
            psnr >= PSNR_MIN && max <= max_abs(name),
            "{name}: {psnr:.1} dB, max {max:.2e}"
        );
        // Not a burnt-out frame: most values are inside (0, 0.99).
        let inside = gpu
            .iter()
            .flatten()
            .filter(|v| **v > 0.0 && **v < 0.99)
            .count();
        assert!(2 * inside > 3 * gpu.len(), "{name}: {inside} values inside");
        // The eye has not caught up: this is not the static result.
        let still = cpu_map(
            name,
            &params,
            PipelineOptions::default(),
            w,
            h,
            &bright,
            None,
        );
        assert!(
            error(&still, &gpu).0 < psnr,
            "{name}: the state made no difference"
        );
    }
}

#[test]
fn reruns_give_the_same_bits() {
    let ctx = ctx();
    let (w, h, px) = photo_at_most("Desk.exr", 200);
    let bits = |v: &[[f32; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    for name in ["reinhard-local", "durand", "ledda"] {
        let s = settings(name, &OperatorParams::default(), PipelineOptions::default());
        let mut v = VisualSystem::new(&ctx.device, &ctx.queue, w as u32, h as u32, s).unwrap();
        v.upload(&px).unwrap();
        v.frame(0.0, None).unwrap();
        let first = v.read_display().unwrap();
        // Another frame in between, then the first again: same bits (no
        // state left in the min/max keys or the grid).
        let other: Vec<[f32; 3]> = px.iter().map(|p| p.map(|c| c * 0.01 + 1e3)).collect();
        v.upload(&other).unwrap();
        v.frame(0.0, None).unwrap();
        v.upload(&px).unwrap();
        v.frame(0.0, None).unwrap();
        assert_eq!(bits(&first), bits(&v.read_display().unwrap()), "{name}");
        let (again, _) = map_image(
            &ctx,
            w as u32,
            h as u32,
            &px,
            settings(name, &OperatorParams::default(), PipelineOptions::default()),
        )
        .unwrap();
        assert_eq!(bits(&first), bits(&again), "{name}: a new system");
    }
}
