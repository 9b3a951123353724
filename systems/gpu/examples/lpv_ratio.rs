//! The GPU LPV propagation against the CPU specification in one process, for BENCHMARKS.md:
//!
//! ```text
//! cargo run --profile test -p eyelight-gpu --example lpv_ratio -- [ITERATIONS ...]
//! ```
//!
//! (default: 8). The scene of `cargo bench -p eyelight-gpu --bench lpv` (3 × 32³ cascades of
//! 60 000 synthetic VPLs and surfels, clamp and occlusion); per iteration count, `REPS` (default
//! 9) alternating pairs of one CPU propagation (`eyelight_lpv::Propagator`, rayon) and one GPU
//! propagation (timestamps around the pass). Printed: the medians and minima of both wall
//! times, the median of the per-pair ratios, and each side's CPU time (every thread of the
//! process, `/proc/self/task/*/schedstat`): on lavapipe the GPU's work runs on the same cores,
//! so CPU time compares the work of the two where other processes share the machine and wall
//! times wander. Also the time of 8 steps of three 4³ cascades: the fixed cost of the
//! dispatches.

use eyelight_gpu::{GpuContext, LpvPropagationPass, PassTimer, Stage};
use eyelight_lpv::synthetic::scatter;
use eyelight_lpv::{LpvConfig, PropagationOptions, Propagator, ShVolume};
use glam::Vec3;

/// CPU time of every thread of the process, ns.
fn cpu_ns() -> u64 {
    std::fs::read_dir("/proc/self/task")
        .map(|d| {
            d.filter_map(|e| std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok())
                .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
                .sum()
        })
        .unwrap_or(0)
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The pass's GPU time for one propagation, ms.
fn gpu_ms(
    ctx: &GpuContext,
    timer: &PassTimer,
    pass: &LpvPropagationPass,
    options: &PropagationOptions,
) -> f64 {
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    timer.begin(&mut enc);
    pass.encode(ctx, &mut enc, options).expect("encode");
    timer.mark(&mut enc, Stage::Propagation);
    timer.resolve(&mut enc);
    ctx.queue.submit([enc.finish()]);
    timer.read(ctx).expect("timestamps").propagation_ns as f64 * 1e-6
}

fn main() {
    let list: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("an iteration count"))
        .collect();
    let list = if list.is_empty() { vec![8] } else { list };
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(9)
        .max(1);
    let cascades = LpvConfig::default()
        .cascades_around(Vec3::new(0.3, 1.7, -2.1))
        .expect("default cascades");
    let (volumes, geometry) = scatter(&cascades, Vec3::ZERO, 30.0, 60_000).expect("scene");
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    println!("adapter: {}", ctx.describe());
    let Some(timer) = PassTimer::new(&ctx) else {
        println!("no timestamp queries on this adapter");
        return;
    };
    let res: Vec<u32> = volumes.iter().map(|v| v.resolution()).collect();
    let mut pass = LpvPropagationPass::new(&ctx, &res).expect("pass");
    pass.upload(&ctx, &volumes, Some(&geometry))
        .expect("upload");
    let mut small = LpvPropagationPass::new(&ctx, &[4, 4, 4]).expect("pass");
    small
        .upload(&ctx, &vec![ShVolume::new(4); 3], None)
        .expect("upload");
    let eight = PropagationOptions::default();
    let fixed = sorted(
        (0..reps)
            .map(|_| gpu_ms(&ctx, &timer, &small, &eight))
            .collect(),
    );
    println!(
        "3 × 4³ × 8 (the dispatches' fixed cost): GPU {:.2} ms (median)",
        fixed[reps / 2]
    );
    let mut cpu = Propagator::new();
    for iterations in list {
        let options = PropagationOptions {
            iterations,
            ..Default::default()
        };
        let (mut gw, mut cw, mut ratio, mut gc, mut cc) = (vec![], vec![], vec![], vec![], vec![]);
        for _ in 0..reps {
            let c0 = cpu_ns();
            let t = std::time::Instant::now();
            cpu.propagate(&volumes, Some(&geometry), &options)
                .expect("cpu");
            let cpu_wall = t.elapsed().as_secs_f64() * 1e3;
            let c1 = cpu_ns();
            let gpu = gpu_ms(&ctx, &timer, &pass, &options);
            let c2 = cpu_ns();
            gw.push(gpu);
            cw.push(cpu_wall);
            ratio.push(gpu / cpu_wall);
            cc.push((c1 - c0) as f64 * 1e-6);
            gc.push((c2 - c1) as f64 * 1e-6);
        }
        let [gw, cw, ratio, gc, cc] = [gw, cw, ratio, gc, cc].map(sorted);
        let m = reps / 2;
        println!(
            "3 × 32³ × {iterations}: GPU {:.1} ms (min {:.1}), CPU specification {:.1} ms \
             (min {:.1}); GPU / CPU: median of pairs {:.2}, of minima {:.2}; CPU time GPU \
             {:.1} ms, CPU specification {:.1} ms: {:.2}",
            gw[m],
            gw[0],
            cw[m],
            cw[0],
            ratio[m],
            gw[0] / cw[0],
            gc[m],
            cc[m],
            gc[m] / cc[m]
        );
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
}
