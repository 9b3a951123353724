//! LPV propagation of 3 cascades × 32³ cells × 8 iterations (clamp + occlusion, the default)
//! on the GPU pass beside the CPU specification (`eyelight_lpv::Propagator`, rayon over the
//! machine's cores) in the same run: the GPU with upload and read-back, and the dispatches
//! alone (encode, submit, wait). Beside criterion's wall clock it prints, where the adapter has
//! timestamp queries, the propagation's GPU time (median of 10, `eyelight_gpu::timing`), its
//! ratio to the CPU specification's median wall time in the same run, and the accuracy that
//! speed comes with: the largest |GPU − CPU| over the largest |CPU| per cascade.
//! Run: `cargo bench -p eyelight-gpu --bench lpv`.

use criterion::{criterion_group, criterion_main, Criterion};
use eyelight_gpu::{GpuContext, LpvPropagationPass, PassTimer, Stage};
use eyelight_lpv::synthetic::scatter;
use eyelight_lpv::{GeometryVolume, LpvConfig, PropagationOptions, Propagator, ShVolume};
use glam::Vec3;

/// The shared synthetic scene (`eyelight_lpv::synthetic`): 60 000 VPLs and surfels through a
/// 30 m cube, every cascade reached.
fn scene() -> (Vec<ShVolume>, Vec<GeometryVolume>) {
    let cascades = LpvConfig::default()
        .cascades_around(Vec3::new(0.3, 1.7, -2.1))
        .unwrap();
    scatter(&cascades, Vec3::ZERO, 30.0, 60_000).unwrap()
}

fn bench(c: &mut Criterion) {
    let (volumes, geometry) = scene();
    let options = PropagationOptions::default();
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.describe());
    let res: Vec<u32> = volumes.iter().map(|v| v.resolution()).collect();
    let mut pass = LpvPropagationPass::new(&ctx, &res).unwrap();
    let mut group = c.benchmark_group("lpv_propagate_3x32^3x8");
    group.sample_size(10);
    let mut cpu = Propagator::new();
    group.bench_function("cpu", |b| {
        b.iter(|| {
            cpu.propagate(&volumes, Some(&geometry), &options)
                .unwrap()
                .len()
        })
    });
    group.bench_function("gpu upload+propagate+readback", |b| {
        b.iter(|| {
            pass.propagate(&ctx, &volumes, Some(&geometry), &options)
                .unwrap()
                .len()
        })
    });
    pass.upload(&ctx, &volumes, Some(&geometry)).unwrap();
    group.bench_function("gpu propagate", |b| {
        b.iter(|| {
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            pass.encode(&ctx, &mut enc, &options).unwrap();
            ctx.queue.submit([enc.finish()]);
            ctx.wait().unwrap();
        })
    });
    group.finish();

    // Accuracy and GPU time beside the criterion figures, in the same run.
    let want = cpu.propagate(&volumes, Some(&geometry), &options).unwrap();
    let got = pass
        .propagate(&ctx, &volumes, Some(&geometry), &options)
        .unwrap();
    for (k, (c, g)) in want.iter().zip(&got).enumerate() {
        let scale = c
            .as_slice()
            .iter()
            .fold(0.0f64, |m, &v| m.max(v.abs() as f64));
        let worst = c
            .as_slice()
            .iter()
            .zip(g.as_slice())
            .fold(0.0f64, |m, (&a, &b)| m.max((a as f64 - b as f64).abs()));
        eprintln!(
            "cascade {k}: max |gpu − cpu| / max |cpu| = {:.3e}",
            worst / scale
        );
    }
    let mut cpu_ms: Vec<f64> = (0..10)
        .map(|_| {
            let t = std::time::Instant::now();
            cpu.propagate(&volumes, Some(&geometry), &options).unwrap();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    cpu_ms.sort_by(f64::total_cmp);
    let Some(timer) = PassTimer::new(&ctx) else {
        eprintln!("no timestamp queries on this adapter: wall clock only");
        return;
    };
    pass.upload(&ctx, &volumes, Some(&geometry)).unwrap();
    let mut gpu_ms: Vec<f64> = (0..10)
        .map(|_| {
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            timer.begin(&mut enc);
            pass.encode(&ctx, &mut enc, &options).unwrap();
            timer.mark(&mut enc, Stage::Propagation);
            timer.resolve(&mut enc);
            ctx.queue.submit([enc.finish()]);
            timer.read(&ctx).unwrap().propagation_ns as f64 * 1e-6
        })
        .collect();
    gpu_ms.sort_by(f64::total_cmp);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!(
        "propagation: GPU {:.1} ms (timestamps, median of 10), CPU specification {:.1} ms \
         (median of 10): GPU / CPU = {:.2}; load average {}",
        gpu_ms[5],
        cpu_ms[5],
        gpu_ms[5] / cpu_ms[5],
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
