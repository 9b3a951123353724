//! The luminance statistics of a 1920×1080 frame: the CPU specification
//! (rayon over the machine's cores) beside the GPU pass, with and without the
//! upload of the frame (a host renders into the pass's input buffer and
//! skips it). Run: `cargo bench -p eyelight-gpu --bench stats`.

use criterion::{criterion_group, criterion_main, Criterion};
use eyelight_gpu_core::{GpuContext, LuminanceStatsPass};
use eyelight_hdr::{luminance_stats, StatsOptions};

fn frame() -> Vec<[f32; 3]> {
    let (w, h) = (1920usize, 1080usize);
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            let l = 10f32.powf(4.0 * x - 1.0) * (0.5 + y);
            [l, 0.9 * l, 0.7 * l]
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let px = frame();
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.describe());
    let pass = LuminanceStatsPass::new(&ctx, px.len() as u32).unwrap();
    let n = px.len() as u32;
    let mut g = c.benchmark_group("luminance stats 1080p");
    g.sample_size(20);
    g.bench_function("cpu", |b| {
        b.iter(|| luminance_stats(&px, StatsOptions::default()))
    });
    g.bench_function("gpu upload+passes+readback", |b| {
        b.iter(|| pass.run(&ctx, &px, 1e-6).unwrap())
    });
    pass.upload(&ctx, &px).unwrap();
    g.bench_function("gpu passes+readback", |b| {
        b.iter(|| {
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            pass.encode(&ctx, &mut enc, n, 1e-6).unwrap();
            ctx.queue.submit([enc.finish()]);
            pass.read(&ctx, n, 1e-6).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
