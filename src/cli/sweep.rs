//! `eyelight sweep SCENE.gltf|SCENARIO.ron [--ticks LIST] [--out DIR]
//! [--size WxH] [--spp N] [--configs LIST] [--full] [--repeats N]
//! [--jitter] [--shard I/N]` (and `eyelight sweep --merge DIR... [--out
//! DIR]`): LPV configurations against the CPU path tracer's ground truth,
//! speed against error. A shard runs every N-th work item (configuration ×
//! tick) and writes its rows; the merge writes from all shards' rows what
//! one process writes ([`finish`], `crate::cli::sweep_shard`).
//!
//! Each frame's reference is rendered once (`eyelight-reference`, direct
//! light and exactly one indirect bounce — what the LPV models —, stand-in
//! emitters, seed 1) and its own noise reported: the relative standard
//! error of its mean luminance, and its share of the HDR relative MSE,
//! `Σ Var Ŷ_R / Σ Y_R²` (the expected squared error of a noisy reference is
//! the true one plus the reference's variance), the floor under which no
//! configuration can be told apart from another. Its samples are at the
//! pixel centres, where the GPU samples, unless `--jitter`: an antialiased
//! reference makes every edge an error of every configuration alike (on
//! the Cornell box at 160×90 it raises the HDR relative MSE of all
//! configurations to about 0.11, hiding their differences of 10⁻⁴:
//! `eyelight sweep assets/scenes/cornell.gltf --jitter --configs
//! off,g32c3i8,g16c1i4`, lavapipe, the project's 2-core VM, 2026-12-15).
//!
//! Each configuration is a [`GpuRenderer::with_gi`] at the frame size; its
//! time per frame is the wall clock of [`Renderer::render`] (encode,
//! submit, wait for the GPU, read the frame back) over 3 renders
//! (`--repeats`) after one warm-up render, each a full frame (the renderer
//! skips the LPV passes of a frame equal to the previous one; the renders
//! alternate with a copy whose first light is one ulp brighter, and a
//! skipped timed frame is an error): their minimum (what the frame costs
//! when it gets the cores) and their median (with the machine's
//! contention). Its errors against the reference `R`, on the
//! luminance `Y = 0.2126 R + 0.7152 G + 0.0722 B` (Rec.709) of the HDR frame
//! `L` and of the indirect term alone (`GpuRenderer::read_indirect`
//! against `Reference::indirect`; zero for `gi off`):
//!
//! - relative MSE `Σ (Y_L − Y_R)² / Σ Y_R²` over the pixels;
//! - mean relative error `mean |Y_L − Y_R| / max(Y_R, 10⁻³·mean Y_R)` (the
//!   floor keeps black pixels from dominating);
//! - perceptual error of the display frame, a documented alternative to
//!   HDR-FLIP: both frames tone-mapped by the same fixed global operator,
//!   Reinhard et al. 2002's photographic `L_d = L/(1 + L)`, `L = (0.18/L̄)·Y`
//!   with `L̄ = exp(mean ln(10⁻⁴ + Y_R))` the reference's log-average
//!   (cd/m²), applied as a gain on RGB and clipped to [0, 1]; then the mean
//!   CIE76 colour difference `ΔE*ab = ‖Lab_L − Lab_R‖` (CIE 15:2004,
//!   CIELAB from linear sRGB through the IEC 61966-2-1 matrix, D65 white).
//!
//! The Pareto front is taken on (minimum time per frame, HDR relative
//! MSE; each the mean over the ticks) — the minimum, because on a machine
//! shared with other work the median moves by tens of percent between
//! runs —: the
//! configurations no other is both at least as fast and at least as
//! accurate as, and strictly better in one.
//!
//! The default set (22 configurations) varies one axis at a time around
//! the renderer's default (32³ cells, 3 cascades, 8 iterations, occlusion
//! and dampening on) plus the product grid 16/32 × cascades 1/2/3 ×
//! iterations 4/8/16, and `gi off`; `--full` runs the whole product with
//! occlusion and dampening on/off (72) and `gi off`. Each LPV row also has
//! the CPU specification's propagation time for its grid
//! ([`cpu_propagation_ms`]). Not varied: the RSM size.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args;

use crate::cli::reference::is_scenario;
use crate::cli::render::parse_size;
use crate::cli::tonemap::refuse;
use crate::lpv_auto::config::{default_configs, full_configs, Config};
use crate::lpv_auto::metrics::{curve_of, delta_e, errors, luminance, pareto_front};
use crate::reference::{inputs_at, reference_of};
use crate::renderer::{FrameInputs, GpuRenderer, ObjectIndex, Renderer};
use eyelight_gpu::GiSettings;
use eyelight_reference::{Bounces, Emitters, Options};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions, Scene};
use eyelight_tonemap::reinhard::ReinhardCurve;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A glTF scene (.gltf, .glb; its first camera) or a scenario (.ron).
    #[arg(required_unless_present = "merge")]
    pub input: Option<PathBuf>,
    /// The scenario's ticks, comma-separated (scenarios only; default 0).
    #[arg(long, value_name = "LIST")]
    pub ticks: Option<String>,
    /// The folder for sweep.csv, sweep.png and sweep.md.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "160x90", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Samples per pixel of the reference.
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: u32,
    /// The configurations, comma-separated: `off` or `gGcCiI` (grid G,
    /// C cascades, I iterations) with `-noocc` (occlusion off) and/or
    /// `-nodamp` (dampening off), e.g. `off,g32c3i8,g16c1i4-noocc`.
    /// Default: the 22 of the module's set.
    #[arg(long, value_name = "LIST", conflicts_with = "full")]
    pub configs: Option<String>,
    /// Timed renders per configuration and frame (after one warm-up), each
    /// a full frame; their minimum (the front's time) and median are reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeats: u32,
    /// Jitter the reference's samples over each pixel (an antialiased
    /// reference; the GPU frame samples pixel centres, so edges then count
    /// as error in every configuration alike). Default: pixel centres.
    #[arg(long)]
    pub jitter: bool,
    /// Run the full product (grid 16/32 × cascades 1/2/3 × iterations
    /// 4/8/16 × occlusion × dampening: 72) and `gi off`.
    #[arg(long)]
    pub full: bool,
    /// Run only work items k (configuration × tick, in the CSV's row order)
    /// with k mod N = I, I in 0..N, and write their rows to
    /// OUT/shard-I-of-N.csv for --merge.
    #[arg(long, value_name = "I/N", value_parser = crate::cli::sweep_shard::parse_shard, conflicts_with = "merge")]
    pub shard: Option<(u32, u32)>,
    /// Join the shards in these folders (every shard-I-of-N.csv of one
    /// sweep) into --out's sweep.csv, sweep.md and sweep.png: the bytes of
    /// the unsharded run given the same measurements.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with = "input")]
    pub merge: Vec<PathBuf>,
}

/// The CPU specification's propagation time (`eyelight_lpv::Propagator`,
/// rayon over this machine's cores; median of `repeats` runs after one
/// warm-up, ms) for `gi`'s cascades, iterations and occlusion around
/// `camera`. Its cost depends on the grid, not on the light, so the volumes
/// are injected with the shared synthetic scatter
/// (`eyelight_lpv::synthetic::scatter`): 4096 VPLs and surfels through the
/// coarsest cascade's cube, not the scene's RSM.
pub fn cpu_propagation_ms(
    gi: &GiSettings,
    camera: glam::Vec3,
    repeats: u32,
) -> anyhow::Result<f64> {
    let cascades = gi.config.cascades_around(camera)?;
    let span = gi.config.cell_size(gi.config.cascades - 1) * gi.config.resolution as f32;
    let (volumes, geometry) = eyelight_lpv::synthetic::scatter(&cascades, camera, span, 4096)?;
    let geo = gi.propagation.occlusion.then_some(geometry.as_slice());
    let mut p = eyelight_lpv::Propagator::new();
    p.propagate(&volumes, geo, &gi.propagation)?;
    let mut times = Vec::with_capacity(repeats as usize);
    for _ in 0..repeats {
        let t0 = Instant::now();
        let n = p.propagate(&volumes, geo, &gi.propagation)?.len();
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(n);
    }
    Ok(median(times))
}

/// One row of sweep.csv.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub config: String,
    pub tick: u64,
    /// Median wall clock of the timed renders.
    pub time_ms: f64,
    /// Their minimum: what the frame costs when it gets the cores.
    pub time_min_ms: f64,
    /// The CPU specification's propagation time (NaN for `gi off`).
    pub cpu_propagate_ms: f64,
    pub hdr_rel_mse: f64,
    pub hdr_mean_rel: f64,
    pub indirect_rel_mse: f64,
    pub indirect_mean_rel: f64,
    pub delta_e: f64,
    pub reference_rse: f64,
    /// The reference noise's share of `hdr_rel_mse`.
    pub reference_mse_floor: f64,
}

/// A configuration's means over the ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub config: String,
    pub time_ms: f64,
    pub time_min_ms: f64,
    pub cpu_propagate_ms: f64,
    pub hdr_rel_mse: f64,
    pub hdr_mean_rel: f64,
    pub indirect_rel_mse: f64,
    pub indirect_mean_rel: f64,
    pub delta_e: f64,
}

/// The median (the mean of the middle two for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `inputs` with the first light's intensity (or, without lights, the
/// camera's x) one ulp larger: a frame the renderer does not skip.
fn nudged(inputs: &FrameInputs) -> FrameInputs {
    let mut out = inputs.clone();
    let up = |v: f32| f32::from_bits(v.to_bits() + 1);
    match out.lights.first_mut() {
        Some(l) if l.intensity.is_finite() && l.intensity > 0.0 => l.intensity = up(l.intensity),
        _ => {
            let x = out.camera.position.x;
            out.camera.position.x = if x > 0.0 && x.is_finite() {
                up(x)
            } else if x == 0.0 {
                f32::from_bits(1)
            } else {
                f32::from_bits(x.to_bits() - 1)
            };
        }
    }
    out
}

/// The scene and the frames (tick, inputs) the arguments name.
fn frames(args: &SweepArgs, input: &Path) -> anyhow::Result<(Scene, Vec<(u64, FrameInputs)>)> {
    if is_scenario(input) {
        let (scenario, scene) = crate::world::load(input)?;
        let list = args.ticks.as_deref().unwrap_or("0");
        let mut out = Vec::new();
        for t in list.split(',') {
            let tick: u64 = t.trim().parse().map_err(|_| {
                anyhow::anyhow!("--ticks: '{}' is not a tick (a whole number)", t.trim())
            })?;
            let Some(inputs) = inputs_at(&scenario, &scene, tick) else {
                bail!(
                    "{}: --ticks {tick} but the scenario has {} ticks (0..{})",
                    input.display(),
                    scenario.ticks(),
                    scenario.ticks()
                );
            };
            out.push((tick, inputs));
        }
        Ok((scene, out))
    } else {
        let loaded = load_gltf(input, &LoadOptions::default())?;
        for w in &loaded.warnings {
            eprintln!("warning: {}: {w}", input.display());
        }
        let scene = loaded.scene;
        let Some(camera) = scene.cameras.first() else {
            bail!("{}: the file has no camera", input.display());
        };
        let inputs = FrameInputs {
            camera: camera.clone(),
            lights: scene.lights.clone(),
            objects: vec![ObjectPose::IDENTITY; ObjectIndex::of(&scene).names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        Ok((scene, vec![(0, inputs)]))
    }
}

fn csv(rows: &[Row], front: &[String]) -> String {
    let mut s = String::from(
        "config,tick,time_ms,time_min_ms,cpu_propagate_ms,hdr_rel_mse,hdr_mean_rel,indirect_rel_mse,indirect_mean_rel,delta_e76,reference_rse,reference_mse_floor,front\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{:.4},{:.4},{:.4},{:.6e},{:.6e},{:.6e},{:.6e},{:.4},{:.4e},{:.4e},{}",
            r.config,
            r.tick,
            r.time_ms,
            r.time_min_ms,
            r.cpu_propagate_ms,
            r.hdr_rel_mse,
            r.hdr_mean_rel,
            r.indirect_rel_mse,
            r.indirect_mean_rel,
            r.delta_e,
            r.reference_rse,
            r.reference_mse_floor,
            front.contains(&r.config)
        );
    }
    s
}

/// Where the sweep's times come from: the wall clock, or (for tests of
/// the sharding, which compare outputs byte for byte) a fixed function of
/// the work item, `1 + item + repeat/4` ms per render and `10 + item` ms of
/// CPU propagation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clock {
    Wall,
    Fixed,
}

/// The configurations the arguments name.
fn configs_of(args: &SweepArgs) -> anyhow::Result<Vec<Config>> {
    Ok(match (&args.configs, args.full) {
        (Some(list), _) => {
            let mut v: Vec<Config> = Vec::new();
            for s in list.split(',') {
                let c = Config::parse(s).map_err(|e| anyhow::anyhow!("--configs: {e}"))?;
                if !v.iter().any(|o| o.name == c.name) {
                    v.push(c);
                }
            }
            v
        }
        (None, true) => full_configs(),
        (None, false) => default_configs(),
    })
}

pub fn run(args: &SweepArgs) -> anyhow::Result<ExitCode> {
    run_with(args, Clock::Wall)
}

/// [`run`] with the times from `clock`.
pub fn run_with(args: &SweepArgs, clock: Clock) -> anyhow::Result<ExitCode> {
    if !args.merge.is_empty() {
        let (settings, adapter, rows) = crate::cli::sweep_shard::merge(&args.merge)?;
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
        println!("merged {} folder(s): {} rows", args.merge.len(), rows.len());
        finish(&settings, &adapter, &rows, &args.out)?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(input) = &args.input else {
        bail!("sweep: name a scene or scenario, or --merge the folders of its shards");
    };
    if !is_scenario(input) && args.ticks.is_some() {
        return Ok(refuse(format_args!(
            "{}: --ticks applies to a scenario (.ron), not to a glTF file (one frame)",
            input.display()
        )));
    }
    let configs = configs_of(args)?;
    let (scene, frames) = frames(args, input)?;
    // The output folder before the references and the device: a bad one is
    // refused in a moment, not after the sweep.
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let (shard, shards) = args.shard.unwrap_or((0, 1));
    let mut digest = crate::partial::Fnv::default();
    for (_, f) in &frames {
        digest.bytes(&crate::reference::scene_digest(&scene, f).to_le_bytes());
    }
    let settings = Settings {
        input: input.display().to_string(),
        size: args.size,
        spp: args.spp,
        jitter: args.jitter,
        repeats: args.repeats,
        configs: configs.iter().map(|c| c.name.clone()).collect(),
        ticks: frames.iter().map(|f| f.0).collect(),
        scene: format!("{:016x}", digest.finish()),
    };
    let t = frames.len();
    let items: Vec<usize> = (0..configs.len() * t)
        .filter(|k| k % shards as usize == shard as usize)
        .collect();
    let (adapter, rows) = run_items(args, input, &scene, &frames, &configs, &items, clock)?;
    if args.shard.is_some() {
        let path = args
            .out
            .join(crate::cli::sweep_shard::file_name(shard, shards));
        let text = crate::cli::sweep_shard::encode(&settings, (shard, shards), &adapter, &rows);
        eyelight_hdr::write_atomic(&path, text.as_bytes())?;
        println!(
            "shard {shard}/{shards}: {} of {} work items; wrote {} (eyelight sweep --merge)",
            rows.len(),
            configs.len() * t,
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let rows: Vec<Row> = rows.into_iter().map(|(_, r)| r).collect();
    finish(&settings, &adapter, &rows, &args.out)?;
    Ok(ExitCode::SUCCESS)
}

/// What a sweep's outputs depend on besides its rows (and what its shards
/// must agree on).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Settings {
    /// The input as given.
    pub input: String,
    pub size: (u32, u32),
    pub spp: u32,
    pub jitter: bool,
    pub repeats: u32,
    /// The configurations' names, in order.
    pub configs: Vec<String>,
    pub ticks: Vec<u64>,
    /// FNV-1a 64 of the frames' scene digests
    /// ([`crate::reference::scene_digest`]), hex.
    pub scene: String,
}

/// The rows of work items `items` (item `k`: configuration `k / T`, frame
/// `k % T` of the `T` frames), each with its item, and the adapter.
fn run_items(
    args: &SweepArgs,
    input: &Path,
    scene: &Scene,
    frames: &[(u64, FrameInputs)],
    configs: &[Config],
    items: &[usize],
    clock: Clock,
) -> anyhow::Result<(String, Vec<(usize, Row)>)> {
    let (w, h) = args.size;
    let t = frames.len();
    // The references of the frames the items need, once per frame.
    let mut refs: Vec<Option<RefFrame>> = (0..t).map(|_| None).collect();
    for (j, (tick, inputs)) in frames.iter().enumerate() {
        if !items.iter().any(|k| k % t == j) {
            continue;
        }
        let t0 = Instant::now();
        let mut r = reference_of(
            scene,
            inputs,
            w,
            h,
            Options {
                bounces: Bounces::One,
                emitters: Emitters::StandIns,
                seed: 1,
                jitter: args.jitter,
            },
        )
        .with_context(|| format!("{}", input.display()))?;
        while r.samples() < args.spp {
            r.add_samples((args.spp - r.samples()).min(8));
        }
        let noise = r.noise();
        println!(
            "reference, tick {tick}: {w}×{h}, {} spp, one indirect bounce, {:.1} s; mean {:.4} cd/m², its relative standard error {:.2e}",
            r.samples(),
            t0.elapsed().as_secs_f64(),
            noise.mean_luminance,
            noise.frame_relative_error
        );
        let mean = r.mean();
        // E[Σ(L − R̂)²] = Σ(L − R)² + Σ Var R̂: the noise's share of a relative
        // MSE, with Var Y ≈ the luminance-weighted channel variances (exact
        // for equal, fully correlated channel noise).
        let var: f64 = r.variance().iter().map(luminance).sum();
        let sq: f64 = mean.iter().map(|p| luminance(p).powi(2)).sum();
        let mse_floor = if sq > 0.0 { var / sq } else { 0.0 };
        println!("  its noise's share of the HDR relative MSE: {mse_floor:.2e}");
        refs[j] = Some(RefFrame {
            curve: curve_of(&mean),
            mean,
            indirect: r.indirect(),
            rse: noise.frame_relative_error,
            mse_floor,
        });
    }
    let mut rows = Vec::new();
    let mut adapter = String::new();
    // Every configuration's finest cell is fitted to the scene as the first
    // frame's camera sees it (`crate::renderer::fit_to_scene`), as `eyelight
    // render` and the walkthrough fit theirs.
    let start = frames
        .first()
        .map_or(glam::Vec3::ZERO, |(_, f)| f.camera.position);
    for (ci, c) in configs.iter().enumerate() {
        let mine: Vec<usize> = items.iter().copied().filter(|k| k / t == ci).collect();
        if mine.is_empty() {
            continue;
        }
        let gi = crate::renderer::fit_to_scene(c.gi, scene, start)?;
        let mut gpu = GpuRenderer::with_gi(scene, w, h, gi)
            .with_context(|| format!("{}: configuration {}", input.display(), c.name))?;
        adapter = gpu.adapter();
        for &k in &mine {
            let (tick, inputs) = &frames[k % t];
            let Some(rf) = refs[k % t].as_ref() else {
                bail!("work item {k}: its reference was not rendered");
            };
            // The renderer skips injection and propagation when a frame's
            // inputs equal the previous frame's; the timed renders alternate
            // between the frame and a copy nudged by one ulp so that each
            // is a full frame, the last being the frame itself.
            let nudged = nudged(inputs);
            let n = args.repeats as usize;
            let pick = |i: usize| {
                if (n - 1 - i).is_multiple_of(2) {
                    inputs
                } else {
                    &nudged
                }
            };
            gpu.render(if n.is_multiple_of(2) { inputs } else { &nudged })?;
            let mut times = vec![0.0; n];
            let mut frame = None;
            for (i, t) in times.iter_mut().enumerate() {
                let t0 = Instant::now();
                let f = gpu.render(pick(i))?;
                *t = match clock {
                    Clock::Wall => t0.elapsed().as_secs_f64() * 1e3,
                    Clock::Fixed => 1.0 + k as f64 + i as f64 * 0.25,
                };
                if f.report.lpv_skips != 0 {
                    bail!(
                        "configuration {}: the renderer skipped a timed frame's LPV passes",
                        c.name
                    );
                }
                frame = Some(f);
            }
            let pixels = frame.map(|f| f.pixels).unwrap_or_default();
            let indirect = gpu
                .read_indirect()?
                .unwrap_or_else(|| vec![[0.0; 3]; pixels.len()]);
            let (hdr_rel_mse, hdr_mean_rel) = errors(&pixels, &rf.mean);
            let (indirect_rel_mse, indirect_mean_rel) = errors(&indirect, &rf.indirect);
            rows.push((
                k,
                Row {
                    config: c.name.clone(),
                    tick: *tick,
                    time_min_ms: times.iter().copied().fold(f64::INFINITY, f64::min),
                    time_ms: median(times),
                    cpu_propagate_ms: f64::NAN,
                    hdr_rel_mse,
                    hdr_mean_rel,
                    indirect_rel_mse,
                    indirect_mean_rel,
                    delta_e: delta_e(&pixels, &rf.mean, &rf.curve),
                    reference_rse: rf.rse,
                    reference_mse_floor: rf.mse_floor,
                },
            ));
        }
    }
    // The CPU specification's times after every GPU render, so that its
    // threads do not compete with lavapipe's.
    for (k, row) in rows.iter_mut() {
        if let Some(gi) = &configs[*k / t].gi {
            row.cpu_propagate_ms = match clock {
                Clock::Wall => {
                    cpu_propagation_ms(gi, frames[*k % t].1.camera.position, args.repeats)?
                }
                Clock::Fixed => 10.0 + *k as f64,
            };
        }
    }
    Ok((adapter, rows))
}

/// Write sweep.csv, sweep.png and sweep.md into `out` from the rows of
/// every work item in order (configuration-major): one function of its
/// inputs, so a merge of shards writes what one process writes.
pub fn finish(settings: &Settings, adapter: &str, rows: &[Row], out: &Path) -> anyhow::Result<()> {
    let t = settings.ticks.len().max(1);
    if rows.len() != settings.configs.len() * settings.ticks.len() {
        bail!(
            "{} rows for {} configurations × {} ticks",
            rows.len(),
            settings.configs.len(),
            settings.ticks.len()
        );
    }
    // Each frame's reference noise, from the first configuration's rows.
    let rses: Vec<f64> = rows.iter().take(t).map(|r| r.reference_rse).collect();
    let floors: Vec<f64> = rows.iter().take(t).map(|r| r.reference_mse_floor).collect();
    let mut summaries = Vec::new();
    for (ci, name) in settings.configs.iter().enumerate() {
        let mine = &rows[ci * t..(ci + 1) * t];
        let n = mine.len().max(1) as f64;
        let mean = |f: fn(&Row) -> f64| mine.iter().map(f).sum::<f64>() / n;
        let s = Summary {
            config: name.clone(),
            time_ms: mean(|r| r.time_ms),
            time_min_ms: mean(|r| r.time_min_ms),
            cpu_propagate_ms: mean(|r| r.cpu_propagate_ms),
            hdr_rel_mse: mean(|r| r.hdr_rel_mse),
            hdr_mean_rel: mean(|r| r.hdr_mean_rel),
            indirect_rel_mse: mean(|r| r.indirect_rel_mse),
            indirect_mean_rel: mean(|r| r.indirect_mean_rel),
            delta_e: mean(|r| r.delta_e),
        };
        println!(
            "{:<20} {:>9.2} ms/frame min, {:>9.2} median (CPU propagation {:>7} ms)  HDR rel MSE {:.3e}  mean rel {:.3}  indirect rel MSE {:.3e}  mean rel {:.3}  ΔE76 {:.2}",
            s.config,
            s.time_min_ms,
            s.time_ms,
            if s.cpu_propagate_ms.is_finite() {
                format!("{:.2}", s.cpu_propagate_ms)
            } else {
                "-".into()
            },
            s.hdr_rel_mse,
            s.hdr_mean_rel,
            s.indirect_rel_mse,
            s.indirect_mean_rel,
            s.delta_e
        );
        summaries.push(s);
    }
    let points: Vec<(f64, f64)> = summaries
        .iter()
        .map(|s| (s.time_min_ms, s.hdr_rel_mse))
        .collect();
    let front_idx = pareto_front(&points);
    let front: Vec<String> = front_idx
        .iter()
        .map(|&i| summaries[i].config.clone())
        .collect();
    let csv_path = out.join("sweep.csv");
    eyelight_hdr::write_atomic(&csv_path, csv(rows, &front).as_bytes())?;
    let png_path = out.join("sweep.png");
    write_plot(
        &png_path,
        Path::new(&settings.input),
        &summaries,
        &front_idx,
        &floors,
    )?;
    let md_path = out.join("sweep.md");
    let md = markdown(settings, &rses, &floors, &summaries, &front_idx, adapter);
    eyelight_hdr::write_atomic(&md_path, md.as_bytes())?;
    println!(
        "front: {}; wrote {}, {}, {}",
        front.join(", "),
        csv_path.display(),
        png_path.display(),
        md_path.display()
    );
    Ok(())
}

/// A frame's reference: its mean and indirect term (cd/m²), the tone curve
/// both frames are displayed with, its frame relative standard error, and
/// the part of a relative MSE its own noise contributes.
struct RefFrame {
    mean: Vec<[f32; 3]>,
    indirect: Vec<[f32; 3]>,
    curve: ReinhardCurve,
    rse: f64,
    mse_floor: f64,
}

fn write_plot(
    path: &Path,
    input: &Path,
    summaries: &[Summary],
    front: &[usize],
    floors: &[f64],
) -> anyhow::Result<()> {
    let points: Vec<(String, f64, f64)> = summaries
        .iter()
        .map(|s| (s.config.clone(), s.time_min_ms, s.hdr_rel_mse))
        .collect();
    // The reference's own noise's share of the relative MSE.
    let floor = floors.iter().sum::<f64>() / floors.len().max(1) as f64;
    let name = input.file_name().unwrap_or_default().to_string_lossy();
    let plot = crate::report::sweep::front_plot(&name, &points, front, floor);
    plot.write_png(path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let rows: Vec<crate::report::sweep::SweepRow> = summaries
        .iter()
        .enumerate()
        .map(|(i, s)| crate::report::sweep::SweepRow {
            config: s.config.clone(),
            front: front.contains(&i),
            time_min_ms: s.time_min_ms,
            cells: vec![
                format!("{:.2}", s.time_min_ms),
                format!("{:.2}", s.time_ms),
                format!("{:.3e}", s.hdr_rel_mse),
                format!("{:.4}", s.hdr_mean_rel),
                format!("{:.3e}", s.indirect_rel_mse),
                format!("{:.4}", s.indirect_mean_rel),
                format!("{:.3}", s.delta_e),
            ],
        })
        .collect();
    crate::report::sweep::write(
        dir,
        &format!("eyelight sweep {name}"),
        &format!(
            "{} configurations against the path tracer's reference (its noise's share of the \
             HDR relative MSE {floor:.2e}); means over the ticks, the front on the minimum \
             time and the HDR relative MSE.",
            summaries.len()
        ),
        (plot.width, plot.height),
        &[
            "ms/frame, min",
            "ms/frame, median",
            "HDR rel. MSE",
            "HDR mean rel. err.",
            "indirect rel. MSE",
            "indirect mean rel. err.",
            "mean ΔE*ab (CIE76)",
        ],
        &rows,
    )
}

fn markdown(
    settings: &Settings,
    rses: &[f64],
    floors: &[f64],
    summaries: &[Summary],
    front: &[usize],
    adapter: &str,
) -> String {
    let ticks: Vec<String> = settings.ticks.iter().map(|t| t.to_string()).collect();
    let rse: Vec<String> = rses.iter().map(|r| format!("{r:.2e}")).collect();
    let floor: Vec<String> = floors.iter().map(|r| format!("{r:.2e}")).collect();
    let mut s = format!(
        "Pareto front of `eyelight sweep {}` ({}×{}, tick(s) {}; reference {} spp, one bounce, \
         its relative standard error {}, its noise's share of the HDR relative MSE {}; adapter {adapter}). \
         Means over the ticks; the front is on the minimum time and the HDR relative MSE.\n\n\
         | configuration | ms/frame, min | ms/frame, median | CPU propagation, ms | HDR rel. MSE | HDR mean rel. err. | indirect rel. MSE | indirect mean rel. err. | mean ΔE*ab (CIE76) |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        settings.input,
        settings.size.0,
        settings.size.1,
        ticks.join(", "),
        settings.spp,
        rse.join(", "),
        floor.join(", ")
    );
    let mut idx = front.to_vec();
    idx.sort_by(|&a, &b| {
        summaries[a]
            .time_min_ms
            .total_cmp(&summaries[b].time_min_ms)
    });
    for i in idx {
        let m = &summaries[i];
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {} | {:.3e} | {:.3} | {:.3e} | {:.3} | {:.2} |",
            m.config,
            m.time_min_ms,
            m.time_ms,
            if m.cpu_propagate_ms.is_finite() {
                format!("{:.2}", m.cpu_propagate_ms)
            } else {
                "–".into()
            },
            m.hdr_rel_mse,
            m.hdr_mean_rel,
            m.indirect_rel_mse,
            m.indirect_mean_rel,
            m.delta_e
        );
    }
    s
}
