//! Per-pass times of the visual system on a 1920×1080 frame: each GPU pass
//! (white-balance estimate by every estimator, balance + scale, luminance
//! statistics, tone mapping; a local operator with its own blur or
//! bilateral passes) and the whole per-frame call, beside the CPU crates doing the
//! same work (`eyelight_whitebalance::estimate`, `eyelight_tonemap::Pipeline`)
//! in the same run. GPU times include the submit and the wait (lavapipe has
//! no timestamp queries); the passes' inputs stay on the device.
//! Run: `cargo bench -p eyelight-gpu --bench visual` (or, without a
//! release build of the dependencies, `cargo test -p eyelight-gpu --bench
//! visual -- --bench`: the test profile, opt-level 2).

use criterion::{criterion_group, criterion_main, Criterion};
use eyelight_gpu_visual::whitebalance::WhiteBalancePass;
use eyelight_gpu_visual::{GpuContext, LuminanceStatsPass, VisualSettings, VisualSystem};
use eyelight_gpu_visual::{GpuOperator, LocalPass, ToneMapPass};
use eyelight_tonemap::{build, Frame, FrameContext, OperatorParams, Pipeline, PipelineOptions};
use eyelight_whitebalance::{estimate, EstimateOptions, Estimator, ImageView, Scratch};

const W: usize = 1920;
const H: usize = 1080;

fn frame() -> Vec<[f32; 3]> {
    (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f32 / W as f32, (i / W) as f32 / H as f32);
            let l = 10f32.powf(4.0 * x - 1.0) * (0.5 + y);
            [l, 0.9 * l, 0.7 * l]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let px = frame();
    let n = px.len() as u32;
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.describe());
    let mut g = c.benchmark_group("visual 1080p");
    g.sample_size(10)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));

    // White balance: every estimator at its defaults (the filtered ones:
    // general grey world σ = 2, grey edge and grey edge 2 σ = 1, p = 6).
    let view = ImageView::new(W, H, &px).unwrap();
    let mut scratch = Scratch::default();
    for e in Estimator::all_defaults() {
        g.bench_function(format!("cpu wb {}", e.name()), |b| {
            b.iter(|| estimate(&view, &e, &EstimateOptions::default(), &mut scratch).unwrap())
        });
    }
    // Grey edge (σ = 1 in downsampled pixels) on the frame of k × k box means.
    let edge = Estimator::from_name("grey-edge", None, None, None).unwrap();
    let down = |k| EstimateOptions {
        downsample: k,
        ..EstimateOptions::default()
    };
    for k in [2, 4] {
        g.bench_function(format!("cpu wb grey-edge downsample {k}"), |b| {
            b.iter(|| estimate(&view, &edge, &down(k), &mut scratch).unwrap())
        });
    }
    let mut wb = WhiteBalancePass::new(&ctx, n).unwrap();
    let input = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: n as u64 * 12,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&input, 0, bytemuck::cast_slice(&px));
    let group = wb.bind(&ctx, &input);
    for e in Estimator::all_defaults() {
        g.bench_function(format!("gpu wb {}", e.name()), |b| {
            b.iter(|| {
                wb.estimate(
                    &ctx,
                    &group,
                    (W as u32, H as u32),
                    &e,
                    &EstimateOptions::default(),
                )
                .unwrap()
            })
        });
    }
    for k in [2, 4] {
        g.bench_function(format!("gpu wb grey-edge downsample {k}"), |b| {
            b.iter(|| {
                wb.estimate(&ctx, &group, (W as u32, H as u32), &edge, &down(k))
                    .unwrap()
            })
        });
    }

    // Tone mapping: the CPU pipeline (statistics + operator) and the GPU passes.
    let stats = LuminanceStatsPass::new(&ctx, n).unwrap();
    let tm = ToneMapPass::new(&ctx, n).unwrap();
    let out = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: n as u64 * 12,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let prep = tm.bind_prepare(&ctx, &input, stats.input());
    let map = tm.bind_map(&ctx, stats.input(), &out);
    let m = eyelight_color::Mat3([[1.1, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.9]]).to_f32();
    let submit = |f: &dyn Fn(&mut wgpu::CommandEncoder)| {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        f(&mut enc);
        ctx.queue.submit([enc.finish()]);
        ctx.wait().unwrap();
    };
    g.bench_function("gpu balance+scale", |b| {
        b.iter(|| {
            submit(&|enc| {
                tm.encode_prepare(&ctx, enc, &prep, n, Some(&m), 2.0)
                    .unwrap()
            })
        })
    });
    g.bench_function("gpu luminance stats", |b| {
        b.iter(|| {
            submit(&|enc| stats.encode(&ctx, enc, n, 1e-6).unwrap());
            stats.read(&ctx, n, 1e-6).unwrap()
        })
    });
    // The prepared frame (unbalanced, unscaled) and its statistics, made
    // here so that a filtered run (`-- --bench durand`) has them too.
    submit(&|enc| {
        tm.encode_prepare(&ctx, enc, &prep, n, None, 1.0).unwrap();
        stats.encode(&ctx, enc, n, 1e-6).unwrap();
    });
    let s = stats.read(&ctx, n, 1e-6).unwrap();
    let fs = eyelight_gpu_visual::host::frame_stats(&s);
    let fctx = FrameContext {
        adaptation: eyelight_tonemap::static_adaptation(&fs),
        stats: fs,
        color: Default::default(),
    };
    let params = OperatorParams::default();
    let mut out_cpu = vec![[0.0f32; 3]; px.len()];
    let f = Frame::new(W, H, &px).unwrap();
    for name in eyelight_gpu_visual::GPU_OPERATORS {
        let mut p = Pipeline::new(build(name, &params).unwrap(), PipelineOptions::default());
        g.bench_function(format!("cpu pipeline {name}"), |b| {
            b.iter(|| p.run(&f, None, &mut out_cpu))
        });
        let mut op = GpuOperator::new(name, &params).unwrap();
        // A local operator's own passes (blurs, bilateral filters) run
        // before the tone-mapping pass, which reads their output.
        let mut local = op.is_local().then(|| {
            LocalPass::new(&ctx, name, &params, W as u32, H as u32, stats.input()).unwrap()
        });
        let local_map = local
            .as_ref()
            .map(|l| tm.bind_map_local(&ctx, stats.input(), &out, Some(l.output())));
        g.bench_function(format!("gpu tonemap {name}"), |b| {
            b.iter(|| {
                let mut enc = ctx.device.create_command_encoder(&Default::default());
                if let Some(l) = &mut local {
                    l.encode(&ctx, &mut enc, &fctx);
                }
                let group = local_map.as_ref().unwrap_or(&map);
                tm.encode_map(&ctx, &mut enc, group, n, &mut op, &fctx, Default::default())
                    .unwrap();
                ctx.queue.submit([enc.finish()]);
                ctx.wait().unwrap();
            })
        });
    }

    // The whole per-frame call: shades-of-grey white balance, Pattanaik
    // adaptation, Reinhard.
    let settings = VisualSettings {
        white_balance: Some(Default::default()),
        adaptation: Some(eyelight_gpu_visual::ModelKind::Pattanaik),
        ..Default::default()
    };
    let mut v = VisualSystem::new(&ctx.device, &ctx.queue, W as u32, H as u32, settings).unwrap();
    v.upload(&px).unwrap();
    g.bench_function(
        "gpu whole frame (wb + stats + adaptation + reinhard)",
        |b| {
            b.iter(|| {
                v.frame(1.0 / 60.0, None).unwrap();
                ctx.wait().unwrap();
            })
        },
    );
    // The same with the filtered grey-edge estimate (σ = 1, p = 6).
    let settings = VisualSettings {
        white_balance: Some(eyelight_gpu_visual::WhiteBalanceSettings {
            estimator: Estimator::GreyEdge { p: 6.0, sigma: 1.0 },
            ..Default::default()
        }),
        adaptation: Some(eyelight_gpu_visual::ModelKind::Pattanaik),
        ..Default::default()
    };
    let mut v = VisualSystem::new(&ctx.device, &ctx.queue, W as u32, H as u32, settings).unwrap();
    v.upload(&px).unwrap();
    g.bench_function(
        "gpu whole frame (grey-edge wb + stats + adaptation + reinhard)",
        |b| {
            b.iter(|| {
                v.frame(1.0 / 60.0, None).unwrap();
                ctx.wait().unwrap();
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
