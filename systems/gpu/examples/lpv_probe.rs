use eyelight_gpu::{GpuContext, LpvPropagationPass, PassTimer, Stage};
use eyelight_lpv::synthetic::scatter;
use eyelight_lpv::{LpvConfig, PropagationOptions, Propagator};
use glam::Vec3;

fn main() {
    let cascades = LpvConfig::default()
        .cascades_around(Vec3::new(0.3, 1.7, -2.1))
        .unwrap();
    let (volumes, geometry) = scatter(&cascades, Vec3::ZERO, 30.0, 60_000).unwrap();
    let ctx = GpuContext::new().unwrap();
    let res: Vec<u32> = volumes.iter().map(|v| v.resolution()).collect();
    let t = std::time::Instant::now();
    let mut pass = LpvPropagationPass::new(&ctx, &res).unwrap();
    ctx.wait().unwrap();
    println!("new: {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    pass.upload(&ctx, &volumes, Some(&geometry)).unwrap();
    let timer = PassTimer::new(&ctx).unwrap();
    let mut cpu = Propagator::new();
    let reps = 5;
    let list: Vec<u32> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    for iters in list {
        let options = PropagationOptions { iterations: iters, ..Default::default() };
        let mut v: Vec<f64> = (0..reps)
            .map(|_| {
                let mut enc = ctx.device.create_command_encoder(&Default::default());
                timer.begin(&mut enc);
                pass.encode(&ctx, &mut enc, &options).unwrap();
                timer.mark(&mut enc, Stage::Propagation);
                timer.resolve(&mut enc);
                ctx.queue.submit([enc.finish()]);
                timer.read(&ctx).unwrap().propagation_ns as f64 * 1e-6
            })
            .collect();
        v.sort_by(f64::total_cmp);
        let mut c: Vec<f64> = (0..reps)
            .map(|_| {
                let t = std::time::Instant::now();
                cpu.propagate(&volumes, Some(&geometry), &options).unwrap();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        c.sort_by(f64::total_cmp);
        println!("iters {iters}: gpu {:.1} ms (min {:.1}), cpu {:.1} ms (min {:.1})", v[reps / 2], v[0], c[reps / 2], c[0]);
    }
    println!("load {}", std::fs::read_to_string("/proc/loadavg").unwrap());
}
