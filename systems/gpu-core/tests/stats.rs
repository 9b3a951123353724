//! Contract: the GPU luminance statistics equal the CPU specification
//! (`eyelight_hdr::luminance_stats`) on real photographs and on hard inputs
//! (black, NaN/Inf, negative, denormal, ×1e20 outliers, a partial last
//! chunk): counts exactly, min/max to an ulp of Y, the log-average to 1e-5
//! relative, the adapting luminance (the log-average over the pixels at or
//! above the threshold of visibility) to 1e-5 relative and its pixel count
//! to 1e-4 of the pixels, the percentiles to 1e-5 relative (or exactly 0), the log
//! histogram read back to 1e-4 of the pixels and its engine metering
//! (`eyelight_adapt::meter`) to 1e-5 relative. Reruns give
//! identical bits. Runs on whatever adapter the environment selects (lavapipe
//! in CI); no adapter is a failure, not a skip.

use eyelight_gpu_core::stats::{GpuLuminanceStats, LuminanceStatsPass, PERCENTILES};
use eyelight_gpu_core::GpuContext;
use eyelight_hdr::{luminance_stats, read_image, LuminanceStats, ReadOptions, StatsOptions};
use std::path::Path;

fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn compare(name: &str, cpu: &LuminanceStats, gpu: &GpuLuminanceStats) {
    let counts = |s: &LuminanceStats| {
        [
            s.pixels,
            s.finite,
            s.nan,
            s.inf,
            s.negative,
            s.denormal,
            s.zero,
            s.out_of_gamut,
        ]
    };
    let g = [
        gpu.pixels,
        gpu.finite,
        gpu.nan,
        gpu.inf,
        gpu.negative,
        gpu.denormal,
        gpu.zero,
        gpu.out_of_gamut,
    ];
    assert_eq!(
        counts(cpu),
        g,
        "{name}: counts (pixels finite nan inf neg denorm zero oog)"
    );
    let worst_p = PERCENTILES
        .iter()
        .enumerate()
        .map(|(i, &p)| rel(cpu.percentile(p as f64), gpu.percentiles[i]))
        .fold(0.0, f64::max);
    eprintln!(
        "{name}: log-average rel. error {:.2e}, worst percentile rel. error {worst_p:.2e}",
        rel(cpu.log_average, gpu.log_average)
    );
    for (what, c, v, tol) in [
        ("min", cpu.min, gpu.min, 2e-7),
        ("max", cpu.max, gpu.max, 2e-7),
        ("min_positive", cpu.min_positive, gpu.min_positive, 2e-7),
        ("log_average", cpu.log_average, gpu.log_average, 1e-5),
        ("adapting", cpu.adapting, gpu.adapting, 1e-5),
    ] {
        assert!(rel(c, v) <= tol, "{name}: {what} cpu {c:e} gpu {v:e}");
    }
    // The adapting field: the same pixels, up to those whose Y lies within
    // an ulp of the visibility threshold.
    assert_eq!(cpu.visibility, gpu.visibility, "{name}: visibility");
    assert!(
        cpu.visible.abs_diff(gpu.visible) as f64 <= 1e-4 * cpu.pixels as f64,
        "{name}: visible cpu {} gpu {}",
        cpu.visible,
        gpu.visible
    );
    for (i, &p) in PERCENTILES.iter().enumerate() {
        let c = cpu.percentile(p as f64);
        let v = gpu.percentiles[i];
        assert!(rel(c, v) <= 1e-5, "{name}: p{p} cpu {c:e} gpu {v:e}");
    }
}

fn photo(name: &str) -> Vec<[f32; 3]> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/hdr")
        .join(name);
    read_image(&p, &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .pixels
}

#[test]
fn photographs_match_the_cpu_specification() {
    let ctx = ctx();
    let pass = LuminanceStatsPass::new(&ctx, 1 << 21).unwrap();
    for name in ["Desk.exr", "Tree.exr", "Garden.exr"] {
        let px = photo(name);
        let cpu = luminance_stats(&px, StatsOptions::default());
        let gpu = pass.run(&ctx, &px, 1e-6).unwrap();
        compare(name, &cpu, &gpu);
        // The log histogram read back: the CPU's counts, up to pixels whose
        // Y lies within an ulp of a bin edge; the engine metering of it.
        let hist = pass.read_histogram(&ctx).unwrap();
        assert_eq!(hist.len(), cpu.histogram.len());
        let moved: u64 = hist
            .iter()
            .zip(&cpu.histogram)
            .map(|(a, b)| a.abs_diff(*b))
            .sum();
        assert_eq!(hist.iter().sum::<u64>(), cpu.histogram.iter().sum::<u64>());
        let filter = eyelight_adapt::PercentileFilter::default();
        let (mc, mg) = (
            eyelight_adapt::stimulus::meter(&cpu, filter),
            eyelight_adapt::stimulus::meter(&gpu.with_histogram(hist), filter),
        );
        eprintln!(
            "{name}: histogram counts moved {moved}, metered rel. error {:.2e}",
            rel(mc, mg)
        );
        assert!(
            moved as f64 <= 1e-4 * px.len() as f64,
            "{name}: {moved} moved"
        );
        assert!(rel(mc, mg) <= 1e-5, "{name}: metered cpu {mc:e} gpu {mg:e}");
    }
}

#[test]
fn hard_inputs_match_and_stay_finite() {
    let ctx = ctx();
    let pass = LuminanceStatsPass::new(&ctx, 300_000).unwrap();
    let n = 200_003; // four chunks, the last one partial
    let mut px = vec![[0.0f32; 3]; n];
    // Black frame first.
    let cpu = luminance_stats(&px, StatsOptions::default());
    let gpu = pass.run(&ctx, &px, 1e-6).unwrap();
    compare("black", &cpu, &gpu);
    assert_eq!(gpu.log_average, cpu.log_average);
    // Then every class of pixel, spread over the chunks.
    let mut s = 12345u32;
    for (i, p) in px.iter_mut().enumerate() {
        s = s.wrapping_mul(1664525).wrapping_add(1013904223);
        let v = (s >> 8) as f32 / (1u32 << 24) as f32;
        *p = match i % 11 {
            0 => [f32::NAN, 1.0, 1.0],
            1 => [f32::INFINITY, 0.0, 0.0],
            2 => [-1.0, -2.0, -3.0],
            3 => [1e-40, 1e-40, 1e-40],
            4 => [1e20 * v, 1e20, 3e19],
            5 => [-0.5, 2.0, 0.1],
            6 => [0.0, 0.0, 0.0],
            7 => [f32::MAX, f32::MAX, f32::MAX],
            _ => [v * 100.0, v * 50.0, v * 10.0 + 1e-3],
        };
    }
    let cpu = luminance_stats(&px, StatsOptions::default());
    let gpu = pass.run(&ctx, &px, 1e-6).unwrap();
    assert!(gpu.log_average.is_finite() && gpu.percentiles.iter().all(|v| v.is_finite()));
    compare("hard", &cpu, &gpu);
}

#[test]
fn reruns_give_identical_bits() {
    let ctx = ctx();
    let px = photo("Desk.exr");
    let pass = LuminanceStatsPass::new(&ctx, px.len() as u32).unwrap();
    let a = pass.run(&ctx, &px, 1e-6).unwrap();
    let b = pass.run(&ctx, &px, 1e-6).unwrap();
    assert_eq!(a.log_average.to_bits(), b.log_average.to_bits());
    assert_eq!(a, b);
}

#[test]
fn oversized_frames_are_refused_with_a_clear_error() {
    let ctx = ctx();
    let pass = LuminanceStatsPass::new(&ctx, 1000).unwrap();
    let e = pass.run(&ctx, &vec![[1.0; 3]; 1001], 1e-6).unwrap_err();
    assert!(e.to_string().contains("1001 pixels"), "{e}");
    assert!(LuminanceStatsPass::new(&ctx, 0).is_err());
    assert!(LuminanceStatsPass::new(&ctx, u32::MAX).is_err());
    let e = pass.run(&ctx, &[[1.0; 3]; 10], f64::NAN).unwrap_err();
    assert!(e.to_string().contains("delta"), "{e}");
}
