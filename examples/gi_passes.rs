//! Per-pass wall-clock times of the GPU renderer with LPV indirect light, beside the CPU
//! specification of the same stages, for BENCHMARKS.md:
//!
//! ```text
//! cargo run --release --example gi_passes -- [SCENE.gltf] [WxH ...] [--half-lookup]
//! ```
//!
//! (default: assets/scenes/cornell.gltf at 1280x720 and 1920x1080; `--half-lookup`: the
//! lookup at half resolution with its depth- and normal-aware upsample,
//! `GiSettings::half_resolution_lookup`). Each GPU stage is encoded
//! alone, submitted and waited for, so a wall time includes one submit and one wait; beside it,
//! where the adapter has timestamp queries, the stage's GPU time (`eyelight_gpu::timing`: the
//! timestamps around the stage's commands, without the submit and the wait). The median of
//! 7 frames after 2 warm-up frames is printed as a markdown table, with the machine's load
//! average. The CPU columns run the
//! specification (`eyelight_lpv`) on the GPU's own RSM texels: VPL injection and the
//! propagation of the default 3 × 32³ cascades, 8 iterations, with the geometry volume.

use std::time::Instant;

use anyhow::{Context, Result};
use eyelight::renderer::{emissive_flux_bound, gpu_camera, gpu_light, scene_data, ObjectIndex};
use eyelight_gpu::inject::Batch;
use eyelight_gpu::Stage;
use eyelight_gpu::{
    DirectRenderer, GiSettings, GpuContext, LpvInjectPass, LpvLookupPass, LpvPropagationPass,
    RsmPass, SceneBuffers,
};
use eyelight_lpv::{inject_geometry, inject_vpls, propagate, RsmTexel, ShVolume, Surfel};
use eyelight_scene::{load_gltf, LoadOptions};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_path = args
        .iter()
        .find(|a| a.ends_with(".gltf") || a.ends_with(".glb"))
        .cloned()
        .unwrap_or_else(|| "assets/scenes/cornell.gltf".into());
    let mut sizes: Vec<(u32, u32)> = args
        .iter()
        .filter_map(|a| eyelight::renderer::parse_size(a).ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![(1280, 720), (1920, 1080)];
    }
    // The lookup at half resolution (`GiSettings::half_resolution_lookup`).
    let half = args.iter().any(|a| a == "--half-lookup");
    let scene = load_gltf(std::path::Path::new(&scene_path), &LoadOptions::default())
        .with_context(|| scene_path.clone())?
        .scene;
    let ctx = GpuContext::new()?;
    println!("scene {scene_path}, adapter {}", ctx.describe());
    if half {
        println!("the lookup at half resolution (--half-lookup)");
    }
    let objects = ObjectIndex::of(&scene);
    let data = scene_data(&scene, &objects);
    let buffers = SceneBuffers::new(&ctx, &data)?;
    let lights: Vec<_> = scene
        .lights
        .iter()
        .map(|l| gpu_light(l, &objects))
        .collect();
    let far = scene
        .bounds()
        .map_or(1000.0, |b| (4.0 * b.size().length()).max(100.0));
    let camera = gpu_camera(&scene.cameras[0], far);
    let settings = GiSettings::default();
    let config = settings.config;
    let cascades = config.cascades_around(camera.position)?;
    let n = config.resolution;
    let k = config.cascades as usize;
    let stages = [
        "direct (shadow maps, G-buffer, shading)",
        "RSMs (raster + pack)",
        "camera surfels",
        "injection (VPLs + geometry)",
        "propagation (3 × 32³ × 8)",
        "lookup + composition",
        "frame readback",
    ];
    let mut rows: Vec<Vec<String>> = stages.iter().map(|s| vec![s.to_string()]).collect();
    let mut totals = Vec::new();
    let mut cpu_propagation = 0.0;
    let mut looked_up = 0;
    // The stage each timed closure closes (the readback is wall clock only).
    let marks = [
        Stage::Direct,
        Stage::Rsm,
        Stage::Rsm,
        Stage::Injection,
        Stage::Propagation,
        Stage::Lookup,
    ];
    for &(w, h) in &sizes {
        let mut direct = DirectRenderer::new(&ctx, w, h)?;
        let dbind = direct.bind(&ctx, &buffers);
        let mut rsm = RsmPass::new(&ctx, settings.rsm, w, h)?;
        let rbind = rsm.bind(&ctx, &buffers, &direct);
        let inject = LpvInjectPass::new(&ctx, n, k)?;
        let mut lpv = LpvPropagationPass::new(&ctx, &vec![n; k])?;
        let lookup = LpvLookupPass::new(&ctx, n, k, w, h)?;
        let ibind = inject.bind(&ctx, &[rsm.texels(), rsm.camera_texels()], &lpv)?;
        let compose = lookup.bind(&ctx, &direct)?;
        let emissive = emissive_flux_bound(&data);
        let mut times: Vec<Vec<f64>> = vec![Vec::new(); stages.len()];
        let mut gpu_times: Vec<Vec<f64>> = vec![Vec::new(); stages.len() - 1];
        let timer = direct.timer().cloned();
        for frame in 0..9 {
            let mut t = Vec::with_capacity(stages.len());
            let mut g = Vec::with_capacity(stages.len());
            let mut stage = 0usize;
            let mut run = |f: &mut dyn FnMut(
                &mut eyelight_gpu::wgpu::CommandEncoder,
            ) -> Result<()>|
             -> Result<()> {
                let t0 = Instant::now();
                let mut enc = ctx.device.create_command_encoder(&Default::default());
                // The first stage (direct) starts the frame's timestamps itself; each later
                // one opens with a gap mark, so the idle device between submits counts nowhere.
                if let (Some(tm), true) = (&timer, stage > 0) {
                    tm.mark(&mut enc, Stage::Gap);
                }
                f(&mut enc)?;
                if let (Some(tm), true) = (&timer, stage > 0) {
                    tm.mark(&mut enc, marks[stage]);
                }
                stage += 1;
                ctx.queue.submit([enc.finish()]);
                ctx.wait()?;
                t.push(t0.elapsed().as_secs_f64() * 1e3);
                Ok(())
            };
            run(&mut |enc| {
                direct.encode(&ctx, enc, &buffers, &dbind, &camera, &lights)?;
                Ok(())
            })?;
            run(&mut |enc| {
                let bounds = eyelight_gpu::rsm::rsm_bounds(buffers.bounds(), &cascades);
                rsm.encode_rsm(
                    &ctx,
                    enc,
                    &buffers,
                    &rbind,
                    &lights,
                    bounds,
                    cascades[0].cell_size,
                )?;
                Ok(())
            })?;
            run(&mut |enc| {
                rsm.encode_camera(enc, &rbind);
                Ok(())
            })?;
            let texels = settings.rsm.size * settings.rsm.size;
            let mut batches: Vec<Batch> = rsm
                .light_ranges()
                .iter()
                .filter(|r| r.1 > 0)
                .map(|&(first, layers)| Batch {
                    source: 0,
                    first: first * texels,
                    count: layers * texels,
                    vpls: true,
                    geometry: true,
                })
                .collect();
            let (bw, bh) = rsm.camera_blocks();
            batches.push(Batch {
                source: 1,
                first: 0,
                count: bw * bh,
                vpls: emissive > 0.0,
                geometry: true,
            });
            let bound: f32 = lights
                .iter()
                .map(|l| 24.0 * l.intensity.iter().fold(0.0f32, |m, &v| m.max(v)))
                .sum::<f32>()
                + emissive
                + 1e-6;
            run(&mut |enc| {
                inject.encode(&ctx, enc, &ibind, &cascades, &batches, bound)?;
                inject.encode_counts_copy(enc);
                Ok(())
            })?;
            // As the renderer does: the lookup samples only the cascades that received VPLs
            // (exact; the propagation below still runs all of them, as the CPU one does).
            let active: Vec<bool> = inject
                .read_counts(&ctx)?
                .vpls
                .iter()
                .map(|&v| v > 0)
                .collect();
            looked_up = active.iter().filter(|&&a| a).count();
            lpv.set_geometry(true);
            run(&mut |enc| {
                lpv.encode(&ctx, enc, &settings.propagation)?;
                Ok(())
            })?;
            run(&mut |enc| {
                lookup.encode_volumes_active(
                    &ctx,
                    enc,
                    &lpv,
                    &cascades,
                    &settings.lookup,
                    Some(&active),
                )?;
                if half {
                    lookup.encode_compose_half(&ctx, enc, &compose);
                } else {
                    lookup.encode_compose(enc, &compose);
                }
                Ok(())
            })?;
            let t0 = Instant::now();
            let enc = ctx.device.create_command_encoder(&Default::default());
            direct.submit_with_readback(&ctx, enc);
            direct.read_frame(&ctx)?;
            t.push(t0.elapsed().as_secs_f64() * 1e3);
            let p = direct.pass_times(&ctx)?;
            if p.measured {
                // The RSM row and the camera-surfel row share one stage in the timer.
                let ms = |ns: u64| ns as f64 * 1e-6;
                g.extend([
                    ms(p.direct_ns),
                    f64::NAN,
                    ms(p.rsm_ns),
                    ms(p.injection_ns),
                    ms(p.propagation_ns),
                    ms(p.lookup_ns),
                ]);
            }
            if frame >= 2 {
                for (s, v) in t.into_iter().enumerate() {
                    times[s].push(v);
                }
                for (s, v) in g.into_iter().enumerate() {
                    gpu_times[s].push(v);
                }
            }
        }
        let mut total = 0.0;
        for (s, v) in times.into_iter().enumerate() {
            let m = median(v);
            total += m;
            rows[s].push(format!("{m:.1}"));
        }
        totals.push(format!("{total:.1}"));
        let mut gpu_total = 0.0;
        for (s, row) in rows.iter_mut().enumerate() {
            let cell = match gpu_times.get(s) {
                Some(v) if !v.is_empty() && !v[0].is_nan() => {
                    let m = median(v.clone());
                    gpu_total += m;
                    format!("{m:.1}")
                }
                // RSMs and camera surfels: one timed stage, in the surfels' row.
                Some(v) if !v.is_empty() => "(below)".into(),
                _ => "–".into(),
            };
            row.push(cell);
        }
        totals.push(if timer.is_some() {
            format!("{gpu_total:.1}")
        } else {
            "–".into()
        });
        if (w, h) == sizes[0] {
            // CPU specification of the same stages on the GPU's RSM texels.
            let count = rsm.texel_count() as u64;
            let bytes = ctx.read_buffer(rsm.texels(), count * 40)?;
            let f: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
            let texels: Vec<RsmTexel> = f
                .chunks_exact(10)
                .map(|c| RsmTexel {
                    position: [c[0], c[1], c[2]],
                    normal: [c[3], c[4], c[5]],
                    flux: [c[6], c[7], c[8]],
                    area: c[9],
                })
                .collect();
            let surfels: Vec<Surfel> = texels.iter().map(|t| t.surfel()).collect();
            let mut ti = Vec::new();
            let mut tp = Vec::new();
            for _ in 0..5 {
                let t0 = Instant::now();
                let mut vols: Vec<ShVolume> = cascades.iter().map(|_| ShVolume::new(n)).collect();
                inject_vpls(&cascades, &mut vols, &texels)?;
                let gv: Vec<_> = cascades
                    .iter()
                    .map(|c| inject_geometry(c, &[&surfels]).0)
                    .collect();
                ti.push(t0.elapsed().as_secs_f64() * 1e3);
                let t1 = Instant::now();
                propagate(&vols, Some(&gv), &settings.propagation)?;
                tp.push(t1.elapsed().as_secs_f64() * 1e3);
            }
            cpu_propagation = median(tp.clone());
            println!(
                "CPU specification ({} RSM texels): injection (VPLs + geometry) {:.1} ms, \
                 propagation {:.1} ms",
                texels.len(),
                median(ti),
                median(tp)
            );
        }
    }
    let header: Vec<String> = sizes
        .iter()
        .map(|(w, h)| format!("{w}×{h} wall (ms) | {w}×{h} GPU (ms)"))
        .collect();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average (1, 5, 15 min): {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!("the lookup samples {looked_up} of {k} cascades (the others received no VPL)");
    if let Some(gpu) = rows[4].get(2).and_then(|c| c.parse::<f64>().ok()) {
        println!(
            "propagation, GPU time / CPU specification ({}×{}): {:.2}",
            sizes[0].0,
            sizes[0].1,
            gpu / cpu_propagation
        );
    }
    println!("\n| pass | {} |", header.join(" | "));
    println!("|---|{}", "---:|---:|".repeat(sizes.len()));
    for r in rows {
        println!("| {} |", r.join(" | "));
    }
    println!("| **total** | {} |", totals.join(" | "));
    Ok(())
}
