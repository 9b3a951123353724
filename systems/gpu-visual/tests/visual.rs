//! Contract: the visual system on the GPU (`eyelight_gpu_visual::visual`) matches
//! the CPU crates, which are the specification, on the committed photographs
//! (downscaled to keep the test fast) and on hard inputs (black, NaN/±Inf,
//! negative, denormal, ×1e20 outliers):
//!
//! - white-balance estimates (grey world, shades of grey with integer and
//!   real p, white patch) equal `eyelight_whitebalance::estimate`: used
//!   counts exactly, RGB to 2e-5 relative (white patch: 1e-12; the
//!   filtered estimators: tests/whitebalance_filtered.rs); the
//!   scotopic log-average equals the pipeline's to 2e-5 relative;
//! - every GPU tone-mapping operator, alone and after the white-balance
//!   matrix, with the colour options, equals `eyelight_tonemap::Pipeline`
//!   with PSNR ≥ 90 dB and a maximum absolute display error ≤ 1e-4 (the
//!   figures are printed: 112 dB / 1.1e-5 for AgX, whose CPU default reads
//!   tables, ≥ 143 dB / ≤ 2.7e-6 for the others, mesopic and pattanaik
//!   included, on lavapipe; an 8-bit step
//!   is 3.9e-3, a 16-bit step 1.5e-5);
//! - hard inputs stay finite and in [0, 1], black stays exactly black;
//! - reruns give the same bits; the texture path gives the display buffer's
//!   values and the draw into an `Rgba16Float` target gives them rounded to
//!   half precision.
//!
//! Runs on the adapter the environment selects (lavapipe in CI); no adapter
//! is a failure, not a skip.

use eyelight_adapt::{Adapter, ModelKind, Stimulus};
use eyelight_gpu_visual::whitebalance::WhiteBalancePass;
use eyelight_gpu_visual::{
    map_image, Metering, VisualSettings, VisualSystem, WhiteBalanceSettings,
};
use eyelight_gpu_visual::{GPU_OPERATORS, LOCAL_OPERATORS};
use eyelight_tonemap::curves::AcesFit;
use eyelight_tonemap::reinhard::{Key, White};
use eyelight_tonemap::{ColorOptions, Gamut, OperatorParams, PipelineOptions};
use eyelight_whitebalance::{
    estimate, Estimate, EstimateOptions, Estimator, ImageView, Scratch, Target,
};

mod common;
use common::*;

const PHOTOS: [&str; 3] = ["Desk.exr", "Garden.exr", "MtTamWest.exr"];

/// Every class of hostile pixel, spread over a frame of `n` pixels.
fn hard(n: usize, negative_zero: bool) -> Vec<[f32; 3]> {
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
                7 => [f32::MAX, f32::MAX, f32::MAX],
                8 if negative_zero => [-0.0, 0.5, 0.2],
                9 => [1e-39, 3.0, 1e-38],
                _ => [v * 100.0, v * 50.0, v * 10.0 + 1e-3],
            }
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn compare_estimates(what: &str, cpu: &Estimate, gpu: &Estimate, tol: f64) {
    assert_eq!(cpu.used, gpu.used, "{what}: used");
    assert_eq!(cpu.total, gpu.total, "{what}: total");
    assert_eq!(cpu.fallback, gpu.fallback, "{what}: fallback");
    let worst = (0..3)
        .map(|c| rel(cpu.rgb[c], gpu.rgb[c]))
        .fold(0.0, f64::max);
    eprintln!("{what}: estimate rel. error {worst:.2e}");
    assert!(worst <= tol, "{what}: cpu {:?} gpu {:?}", cpu.rgb, gpu.rgb);
}

#[test]
fn white_balance_estimates_match_the_cpu() {
    let ctx = ctx();
    let estimators = [
        Estimator::GreyWorld,
        Estimator::ShadesOfGrey { p: 6.0 },
        Estimator::ShadesOfGrey { p: 2.5 },
        Estimator::WhitePatch { percentile: 99.5 },
        Estimator::WhitePatch { percentile: 50.0 },
    ];
    let mut frames: Vec<(String, usize, usize, Vec<[f32; 3]>)> = PHOTOS
        .iter()
        .map(|n| {
            let (w, h, px) = photo(n, 4);
            (n.to_string(), w, h, px)
        })
        .collect();
    // The CPU's white patch indexes its histogram by the raw exponent
    // field, so a -0.0 channel is left out of its hard frame.
    frames.push(("hard".into(), 200_003, 1, hard(200_003, false)));
    frames.push(("black".into(), 1000, 1, vec![[0.0; 3]; 1000]));
    let cap = frames.iter().map(|f| f.3.len()).max().unwrap() as u32;
    let mut pass = WhiteBalancePass::new(&ctx, cap).unwrap();
    let mut scratch = Scratch::default();
    for (name, w, h, px) in &frames {
        let buf = upload(&ctx, px);
        let group = pass.bind(&ctx, &buf);
        // The scotopic log-average and the rods' adapting luminance ride on
        // the same pass.
        let cpu = eyelight_tonemap::pipeline::scotopic_means(
            px,
            1e-6,
            eyelight_hdr::stats::scotopic_visibility_threshold(),
        );
        let (gpu, gpu_adapting) = pass
            .scotopic_means(&ctx, &group, px.len() as u32, 1e-6)
            .unwrap();
        eprintln!(
            "{name}: scotopic log-average rel. error {:.2e}, adapting {:.2e}",
            rel(cpu.log_average, gpu),
            rel(cpu.adapting, gpu_adapting)
        );
        assert!(
            rel(cpu.log_average, gpu) <= 2e-5,
            "{name}: scotopic cpu {:e} gpu {gpu:e}",
            cpu.log_average
        );
        assert!(
            rel(cpu.adapting, gpu_adapting) <= 2e-5,
            "{name}: scotopic adapting cpu {:e} gpu {gpu_adapting:e}",
            cpu.adapting
        );
        for e in &estimators {
            for clip in [f32::INFINITY, 50.0] {
                let view = ImageView::new(*w, *h, px).unwrap();
                let opts = EstimateOptions {
                    clip,
                    downsample: 1,
                };
                let cpu = estimate(&view, e, &opts, &mut scratch).unwrap();
                let size = (*w as u32, *h as u32);
                let gpu = pass.estimate(&ctx, &group, size, e, &opts).unwrap();
                let tol = if matches!(e, Estimator::WhitePatch { .. }) {
                    1e-12
                } else {
                    2e-5
                };
                compare_estimates(&format!("{name} {e:?} clip {clip}"), &cpu, &gpu, tol);
                let again = pass.estimate(&ctx, &group, size, e, &opts).unwrap();
                assert_eq!(
                    gpu.rgb.map(f64::to_bits),
                    again.rgb.map(f64::to_bits),
                    "{name} {e:?}: rerun"
                );
            }
        }
    }
}

/// (label, operator, params) for every GPU operator and the variants of
/// the ones with modes.
fn operators() -> Vec<(String, &'static str, OperatorParams)> {
    // The local operators have their own parity test (tests/visual_local.rs,
    // PSNR ≥ 60 dB: their filters sum in f32 where the CPU's bilateral
    // grid keeps some geometry in f64).
    let mut v: Vec<(String, &'static str, OperatorParams)> = GPU_OPERATORS
        .iter()
        .filter(|n| !LOCAL_OPERATORS.contains(n))
        .map(|n| (n.to_string(), *n, OperatorParams::default()))
        .collect();
    let mut p = OperatorParams::default();
    p.aces.fit = AcesFit::Narkowicz;
    v.push(("aces narkowicz".into(), "aces", p));
    let mut p = OperatorParams::default();
    p.reinhard.key = Key::Auto;
    p.reinhard.white = White::Max;
    v.push(("reinhard auto/max".into(), "reinhard", p));
    let mut p = OperatorParams::default();
    p.pattanaik.color_slope = !p.pattanaik.color_slope;
    v.push(("pattanaik other colour rule".into(), "pattanaik", p));
    let mut p = OperatorParams::default();
    p.mesopic.blue_shift = 0.5;
    v.push(("mesopic blue shift 0.5".into(), "mesopic", p));
    let mut p = OperatorParams::default();
    p.naka_rushton.n = 0.9;
    v.push(("naka-rushton n 0.9".into(), "naka-rushton", p));
    v
}

#[test]
fn every_gpu_operator_matches_the_cpu_pipeline() {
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
    let mut frames: Vec<(&str, usize, usize, Vec<[f32; 3]>)> = PHOTOS
        .iter()
        .map(|n| {
            let (w, h, px) = photo(n, 8);
            (*n, w, h, px)
        })
        .collect();
    frames.push(("hard", 300, 100, hard(30_000, true)));
    for (label, name, params) in operators() {
        let mut worst = (f64::INFINITY, 0.0f64);
        for (fname, w, h, px) in &frames {
            for (ci, color) in colors.iter().enumerate() {
                let options = PipelineOptions {
                    scale: if *fname == "hard" { 1.0 } else { 3.0 },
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
                .unwrap();
                let (psnr, max) = error(&cpu, &gpu);
                worst = (worst.0.min(psnr), worst.1.max(max));
                let what = format!("{label} on {fname}, colour {ci}");
                assert!(
                    psnr >= 90.0 && max <= 1e-4,
                    "{what}: {psnr:.1} dB, max {max:.2e}"
                );
                if color.gamut != Gamut::None
                    || !matches!(name, "reinhard" | "naka-rushton" | "pattanaik")
                {
                    assert!(
                        gpu.iter().flatten().all(|v| (0.0..=1.0).contains(v)),
                        "{what}: out of [0, 1]"
                    );
                }
                assert!(gpu.iter().flatten().all(|v| v.is_finite()), "{what}");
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
fn white_balance_then_tone_mapping_matches_the_cpu_and_reruns_are_identical() {
    let ctx = ctx();
    let (w, h, px) = photo("Desk.exr", 8);
    let params = OperatorParams::default();
    for est in [
        Estimator::GreyWorld,
        Estimator::ShadesOfGrey { p: 6.0 },
        Estimator::WhitePatch { percentile: 99.5 },
        Estimator::GreyEdge { p: 6.0, sigma: 1.0 },
    ] {
        let wb = WhiteBalanceSettings {
            estimator: est,
            temporal: None,
            ..Default::default()
        };
        // The CPU: estimate, correction to D65 by CAT16, apply, tone map.
        let view = ImageView::new(w, h, &px).unwrap();
        let e = estimate(
            &view,
            &est,
            &EstimateOptions::default(),
            &mut Scratch::default(),
        )
        .unwrap();
        let target = Target::D65.xyz().unwrap();
        let c = eyelight_whitebalance::correction(&e, target, &wb.cat);
        let mut balanced = px.clone();
        eyelight_whitebalance::apply(&c.matrix_f32, &mut balanced);
        for op in ["reinhard", "agx"] {
            let cpu = cpu_map(
                op,
                &params,
                PipelineOptions::default(),
                w,
                h,
                &balanced,
                None,
            );
            let s = VisualSettings {
                white_balance: Some(wb.clone()),
                ..settings(op, &params, PipelineOptions::default())
            };
            let (gpu, state) = map_image(&ctx, w as u32, h as u32, &px, s.clone()).unwrap();
            let m = state.balance.0;
            for r in 0..3 {
                for k in 0..3 {
                    assert!(
                        rel(m[r][k] as f64, c.matrix_f32.0[r][k] as f64) < 1e-5,
                        "{est:?}: matrix {m:?} vs {:?}",
                        c.matrix_f32.0
                    );
                }
            }
            let (psnr, max) = error(&cpu, &gpu);
            eprintln!("{est:?} + {op}: {psnr:.1} dB, max {max:.2e}");
            assert!(
                psnr >= 90.0 && max <= 1e-4,
                "{est:?} + {op}: {psnr:.1} dB, max {max:.2e}"
            );
            let (again, _) = map_image(&ctx, w as u32, h as u32, &px, s).unwrap();
            let bits = |v: &[[f32; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&gpu), bits(&again), "{est:?} + {op}: rerun");
        }
    }
}

#[test]
fn the_adaptation_model_runs_on_the_cpu_from_the_gpu_statistics() {
    // A frame that brightens by 10× at frame 3: the GPU system's adaptation
    // state follows the CPU model stepped on the CPU statistics.
    let ctx = ctx();
    let (w, h, px) = photo("Garden.exr", 8);
    let bright: Vec<[f32; 3]> = px.iter().map(|p| p.map(|v| v * 10.0)).collect();
    let s = VisualSettings {
        adaptation: Some(ModelKind::Pattanaik),
        ..Default::default()
    };
    let mut v = VisualSystem::new(&ctx.device, &ctx.queue, w as u32, h as u32, s).unwrap();
    let mut cpu: Option<Adapter> = None;
    let dt = 1.0 / 30.0;
    for f in 0..8 {
        let frame = if f < 3 { &px } else { &bright };
        v.upload(frame).unwrap();
        let state = v.frame(dt, None).unwrap().clone();
        let stats = eyelight_hdr::luminance_stats(frame, Default::default());
        let stim =
            Stimulus::from_frame_stats(&eyelight_tonemap::FrameStats::from_luminance(&stats));
        let a = match &cpu {
            Some(a) => a.step(&stim, dt),
            None => Adapter::new(ModelKind::Pattanaik, &stim),
        };
        let want = a.adaptation();
        cpu = Some(a);
        assert!(
            rel(want.cone, state.adaptation.cone) < 1e-4,
            "frame {f}: {want:?} vs {:?}",
            state.adaptation
        );
        assert_eq!(state.frame, f + 1);
    }
}

#[test]
fn a_texture_in_and_a_target_out_give_the_display_buffer() {
    let ctx = ctx();
    let (w, h, px) = photo("Desk.exr", 16);
    let (w32, h32) = (w as u32, h as u32);
    let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("hdr"),
        size: wgpu::Extent3d {
            width: w32,
            height: h32,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let rgba: Vec<f32> = px.iter().flat_map(|p| [p[0], p[1], p[2], 1.0]).collect();
    ctx.queue.write_texture(
        tex.as_image_copy(),
        bytemuck::cast_slice(&rgba),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(w32 * 16),
            rows_per_image: Some(h32),
        },
        tex.size(),
    );
    let target = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target"),
        size: tex.size(),
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // Half floats: renderable on every backend (GL cannot render to
        // Rgba32Float).
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let s = VisualSettings {
        adaptation: None,
        target_format: Some(wgpu::TextureFormat::Rgba16Float),
        ..Default::default()
    };
    let mut v = VisualSystem::new(&ctx.device, &ctx.queue, w32, h32, s.clone()).unwrap();
    v.bind_texture(&tex.create_view(&Default::default()))
        .unwrap();
    v.frame(0.0, Some(&target.create_view(&Default::default())))
        .unwrap();
    let display = v.read_display().unwrap();
    let (want, _) = map_image(&ctx, w32, h32, &px, s).unwrap();
    assert_eq!(display, want, "texture input vs uploaded pixels");
    // Read the target back (rows padded to 256 bytes).
    let row = (w32 * 8).div_ceil(256) * 256;
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (row * h32) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h32),
            },
        },
        tex.size(),
    );
    ctx.queue.submit([enc.finish()]);
    let bytes = ctx.read_buffer(&buf, (row * h32) as u64).unwrap();
    for y in 0..h {
        for x in 0..w {
            let o = y * row as usize + x * 8;
            let f = |k: usize| {
                half_to_f32(u16::from_le_bytes([bytes[o + 2 * k], bytes[o + 2 * k + 1]]))
            };
            let want = display[y * w + x];
            for (k, &want) in want.iter().enumerate() {
                // Conversion to half: within one step (2^-10 relative;
                // subnormal steps 2^-24), rounded or truncated.
                let d = (f(k) - want).abs();
                assert!(
                    d <= want.abs() * 9.8e-4 + 6e-8,
                    "target pixel ({x}, {y}) channel {k}: {} vs {want}",
                    f(k)
                );
            }
            assert_eq!(f(3), 1.0);
        }
    }
}

/// An IEEE half (binary16) as f32.
fn half_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let e = ((h >> 10) & 0x1f) as i32;
    let m = (h & 0x3ff) as f32;
    sign * match e {
        0 => m * 2f32.powi(-24),
        31 => f32::INFINITY,
        _ => (1.0 + m / 1024.0) * 2f32.powi(e - 15),
    }
}

#[test]
fn bad_settings_are_one_clear_error() {
    let ctx = ctx();
    let bad = |s: VisualSettings| {
        VisualSystem::new(&ctx.device, &ctx.queue, 4, 4, s)
            .err()
            .expect("refused")
            .to_string()
    };
    // Every operator of the CPU crate runs on the GPU, the walkthrough's
    // display model `photographic` included.
    let mut cpu: Vec<&str> = eyelight_tonemap::OPERATORS.to_vec();
    let mut gpu: Vec<&str> = GPU_OPERATORS.to_vec();
    cpu.sort_unstable();
    gpu.sort_unstable();
    assert_eq!(cpu, gpu);
    let mut params = OperatorParams::default();
    params.reinhard_local.scales = 0;
    let e = bad(VisualSettings {
        operator: "reinhard-local".into(),
        params,
        ..Default::default()
    });
    assert!(e.contains("reinhard-local") && e.contains("scales"), "{e}");
    let e = bad(VisualSettings {
        operator: "nope".into(),
        ..Default::default()
    });
    assert!(e.contains("unknown operator 'nope'"), "{e}");
    let e = bad(VisualSettings {
        white_balance: Some(WhiteBalanceSettings {
            estimator: Estimator::GreyEdge {
                p: 6.0,
                sigma: 40.0,
            },
            ..Default::default()
        }),
        ..Default::default()
    });
    assert!(e.contains("sigma"), "{e}");
    let e = bad(VisualSettings {
        pipeline: PipelineOptions {
            scale: f64::NAN,
            ..Default::default()
        },
        ..Default::default()
    });
    assert!(e.contains("scale"), "{e}");
    assert!(VisualSystem::new(&ctx.device, &ctx.queue, 0, 4, VisualSettings::default()).is_err());
}

#[test]
fn a_host_buffer_an_exclusion_mask_and_metering_as_rendered_follow_the_cpu() {
    // The walkthrough's use: the frame comes from a host's buffer, the
    // estimate leaves out a mask (a bright orange "lamp" block that would
    // tint it), adaptation meters the frame as given while the operator sees
    // the balanced one, and the dark count is that of the CPU's rule.
    let ctx = ctx();
    let (w, h, mut px) = photo("Desk.exr", 8);
    let mask: Vec<bool> = (0..px.len()).map(|i| i % w < w / 4).collect();
    for (p, &m) in px.iter_mut().zip(&mask) {
        if m {
            *p = [400.0, 150.0, 20.0];
        }
    }
    let est = Estimator::ShadesOfGrey { p: 6.0 };
    let s = VisualSettings {
        adaptation: Some(ModelKind::Exponential),
        white_balance: Some(WhiteBalanceSettings {
            estimator: est,
            ..Default::default()
        }),
        ..settings(
            "photographic",
            &OperatorParams::default(),
            Default::default(),
        )
    };
    let mut v = VisualSystem::new(&ctx.device, &ctx.queue, w as u32, h as u32, s).unwrap();
    let host = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("host frame"),
        size: (px.len() * 12) as u64,
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&host, 0, bytemuck::cast_slice(&px));
    v.bind_buffer(&host).unwrap();
    v.set_exclusion(Some(&mask)).unwrap();
    v.set_metering(Metering {
        as_rendered: true,
        scotopic: true,
    });
    v.measure(0.0).unwrap();
    let m = v.metered().unwrap().clone();
    // The CPU: the estimate without the masked pixels, the statistics of
    // the frame as given.
    let view = ImageView::new(w, h, &px)
        .unwrap()
        .with_exclusion(&mask)
        .unwrap();
    let want = estimate(
        &view,
        &est,
        &EstimateOptions::default(),
        &mut Scratch::default(),
    )
    .unwrap();
    let got = m.estimate.unwrap();
    compare_estimates("masked", &want, &got, 2e-5);
    assert_eq!(got.used, want.used);
    let unmasked = estimate(
        &ImageView::new(w, h, &px).unwrap(),
        &est,
        &EstimateOptions::default(),
        &mut Scratch::default(),
    )
    .unwrap();
    assert!(
        (unmasked.xy.x - want.xy.x).abs() > 0.01,
        "the mask matters: {unmasked:?} vs {want:?}"
    );
    let stats = eyelight_hdr::luminance_stats(&px, Default::default());
    assert!(rel(m.stats.adapting, stats.adapting) < 1e-5, "{m:?}");
    assert!(rel(m.stimulus.photopic, stats.adapting) < 1e-5);
    let sc = eyelight_tonemap::pipeline::scotopic_means(
        &px,
        stats.delta,
        eyelight_hdr::stats::scotopic_visibility_threshold(),
    );
    assert!(
        rel(m.stimulus.scotopic, sc.adapting) < 1e-5,
        "{m:?} vs {sc:?}"
    );
    v.adapt(0.0).unwrap();
    v.present(None).unwrap();
    let display = v.read_display().unwrap();
    // The dark count against the CPU's: input luminance at or above the
    // threshold, every display channel below the bound.
    for (threshold, bound) in [(0.0f32, 0.02f32), (1.0, 0.05), (f32::NAN, 1.0)] {
        let want = px
            .iter()
            .zip(&display)
            .filter(|(p, d)| {
                eyelight_color::luminance_f32(**p) >= threshold && d.iter().all(|&c| c < bound)
            })
            .count() as u64;
        let got = v.count_dark(threshold, bound).unwrap();
        assert_eq!(got, want, "threshold {threshold}, bound {bound}");
    }
}
