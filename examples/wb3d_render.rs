//! The GPU renderer's illuminant evidence on the scenario frames: its cost per part per frame
//! and how far the two eye-centred estimates are from each other and from the CPU path
//! tracer, for BENCHMARKS.md:
//!
//! ```text
//! cargo run --profile test --example wb3d_render -- [REPEATS] [EYE_SAMPLES]
//! ```
//!
//! (defaults 7 and 16384). Frames: the scenarios of `wb3d_eval` (orange_room, atrium,
//! cornell, bedroom, corridor), each at 10 %, 50 % and 90 % of the way through, rendered by
//! `GpuRenderer` at 320×180 (the walkthrough's default size) with the default LPV.
//!
//! - **Cost**: per part, the wall-clock time of its passes alone over a frame already on
//!   the device (the renderer's own passes, `eyelight_gpu::illuminant::IlluminantPass`, built
//!   as `GpuRenderer` builds them): encode, submit, wait and read its few numbers back;
//!   median of REPEATS runs after two warm-up runs, for each part and for the eye cube map at
//!   16², 32² (the default) and 64² texels per face; beside it, the frame itself (direct,
//!   LPV lookup and composition, readback; the repeated frame skips injection and
//!   propagation) and an empty submit-and-wait. Not included: the surface irradiance's
//!   per-pixel write in the shading and composition passes (12 bytes per pixel; too small
//!   against this machine's noise to time as a difference of frames).
//! - **Difference**: the recovery angular error (degrees between RGB vectors, linear
//!   Rec.709) between eye_lpv and eye_cube, and of each against the light reaching the eye
//!   by the path tracer, `eyelight_reference::eye_irradiance` with every bounce (Russian
//!   roulette), EYE_SAMPLES cosine-weighted directions, seed 2 (the truth of `wb3d_eval`).
//!   The surface irradiance's error against the same truth is listed beside them (it
//!   estimates the light the visible surfaces receive, not the light at the eye).
//!
//! Determinism: the first frame's evidence is rendered again by a fresh renderer and must
//! have the same bits.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use eyelight::reference::{inputs_at, posed_scene};
use eyelight::renderer::{
    emissive_flux_bound, gpu_camera, gpu_light, pose_matrix, scene_data, FrameIlluminants,
    FrameInputs, GpuRenderer, IlluminantRequest, ObjectIndex, Renderer,
};
use eyelight_gpu::frame::ObjectTransform;
use eyelight_gpu::illuminant::{IlluminantPass, Parts};
use eyelight_gpu::{
    Camera as GpuCamera, DirectRenderer, GiPasses, GiSettings, GpuContext, Light as GpuLight,
    SceneBinding, SceneBuffers,
};
use eyelight_reference::eye::eye_irradiance_with;
use eyelight_reference::trace::Tracer;
use eyelight_reference::{Bounces, Emitters};
use eyelight_scene::Scene;
use glam::Vec3;

const SIZE: (u32, u32) = (320, 180);
const SCENARIOS: [&str; 5] = ["orange_room", "atrium", "cornell", "bedroom", "corridor"];
const FRACTIONS: [f64; 3] = [0.1, 0.5, 0.9];
const CUBES: [u32; 3] = [16, 32, 64];

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    if na == 0.0 || nb == 0.0 {
        return f64::NAN;
    }
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn worst(v: &[f64]) -> f64 {
    v.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

/// Median wall-clock ms of `repeats` runs of `f` (after two warm-up runs).
fn time(repeats: u32, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    for _ in 0..2 {
        f()?;
    }
    let mut ms = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        f()?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(median(ms))
}

/// A frame's passes built as `GpuRenderer` builds them, with evidence passes for each cube
/// size, to time each part's passes alone.
struct Bench {
    ctx: GpuContext,
    direct: DirectRenderer,
    buffers: SceneBuffers,
    binding: SceneBinding,
    gi: GiPasses,
    passes: Vec<IlluminantPass>,
    lights: Vec<GpuLight>,
    camera: GpuCamera,
    transforms: Vec<ObjectTransform>,
}

impl Bench {
    fn new(scene: &Scene, inputs: &FrameInputs) -> Result<Bench> {
        let (w, h) = SIZE;
        let ctx = GpuContext::new()?;
        let objects = ObjectIndex::of(scene);
        let data = scene_data(scene, &objects);
        let buffers = SceneBuffers::new(&ctx, &data)?;
        let mut direct = DirectRenderer::new(&ctx, w, h)?;
        direct.set_sky(scene.sky.unwrap_or([0.0; 3]));
        let binding = direct.bind(&ctx, &buffers);
        let gi = GiPasses::new(
            &ctx,
            &direct,
            &buffers,
            GiSettings::default(),
            emissive_flux_bound(&data),
        )?;
        let passes = CUBES
            .iter()
            .map(|&n| IlluminantPass::new(&ctx, &direct, &buffers, Some(&gi), n))
            .collect::<Result<Vec<_>, _>>()?;
        let transforms: Vec<ObjectTransform> = inputs
            .objects
            .iter()
            .zip(&objects.pivots)
            .map(|(p, &pivot)| ObjectTransform::new(pose_matrix(p, pivot)))
            .collect();
        buffers.update_objects(&ctx, &transforms)?;
        let far = scene
            .bounds()
            .map_or(1000.0, |b| (4.0 * b.size().length()).max(100.0));
        Ok(Bench {
            lights: inputs
                .lights
                .iter()
                .map(|l| gpu_light(l, &objects))
                .collect(),
            camera: gpu_camera(&inputs.camera, far),
            ctx,
            direct,
            buffers,
            binding,
            gi,
            passes,
            transforms,
        })
    }

    /// The frame without evidence (direct, LPV, readback), with the irradiance output on so
    /// that the surface part can follow.
    fn frame(&mut self) -> Result<()> {
        let ctx = &self.ctx;
        self.direct.set_irradiance_output(true);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let mut report = self.direct.encode(
            ctx,
            &mut enc,
            &self.buffers,
            &self.binding,
            &self.camera,
            &self.lights,
        )?;
        let c = &self.camera;
        let cam: Vec<f32> = [
            c.position.to_array(),
            c.forward.to_array(),
            c.up.to_array(),
            [c.fov_y, c.near, c.far],
        ]
        .concat();
        let cascades = self.gi.settings().config.cascades_around(c.position)?;
        enc = self.gi.encode(
            ctx,
            enc,
            &self.buffers,
            &self.lights,
            &cascades,
            bytemuck::cast_slice(&self.transforms),
            bytemuck::cast_slice(&cam),
            &mut report,
        )?;
        self.direct.submit_with_readback(ctx, enc);
        self.direct.read_frame(ctx)?;
        self.gi.finish(ctx, &mut report)?;
        Ok(())
    }

    /// The passes of `parts` alone (pass `k`'s cube size) over the frame on the device.
    fn part(&mut self, k: usize, parts: Parts) -> Result<()> {
        let ctx = &self.ctx;
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        self.passes[k].encode(
            ctx,
            &mut enc,
            &self.direct,
            &self.buffers,
            Some(&self.gi),
            &self.camera,
            self.lights.len() as u32,
            parts,
        )?;
        ctx.queue.submit([enc.finish()]);
        self.passes[k].read(ctx)?;
        Ok(())
    }

    /// Costs (ms): the frame, an empty submit-and-wait, and each part's passes.
    fn costs(&mut self, repeats: u32) -> Result<(f64, f64, [f64; 6])> {
        let frame = time(repeats, || self.frame())?;
        let empty = time(repeats, || {
            let enc = self.ctx.device.create_command_encoder(&Default::default());
            self.ctx.queue.submit([enc.finish()]);
            Ok(self.ctx.wait()?)
        })?;
        let one = |f: fn(&mut Parts)| {
            let mut p = Parts::default();
            f(&mut p);
            p
        };
        let parts = [
            one(|p| p.emitter_mask = true),
            one(|p| p.surface_irradiance = true),
            one(|p| p.eye_lpv = true),
        ];
        let mut cost = [0.0; 6];
        for (k, p) in parts.into_iter().enumerate() {
            cost[k] = time(repeats, || self.part(1, p))?;
        }
        for k in 0..CUBES.len() {
            cost[3 + k] = time(repeats, || self.part(k, one(|p| p.eye_cube = true)))?;
        }
        Ok((frame, empty, cost))
    }
}

fn ask(f: impl Fn(&mut IlluminantRequest)) -> IlluminantRequest {
    let mut r = IlluminantRequest::default();
    f(&mut r);
    r
}

struct Frame {
    label: String,
    /// ms of each part's passes alone: mask, surface, eye_lpv, cube 16, 32, 64.
    cost: [f64; 6],
    /// ms of the frame without evidence, and of an empty submit-and-wait.
    base: f64,
    empty: f64,
    lpv: [f64; 3],
    cubes: [[f64; 3]; 3],
    surface: [f64; 3],
    truth: [f64; 3],
}

fn evaluate(scene: &Scene, inputs: &FrameInputs, repeats: u32, samples: u32) -> Result<Frame> {
    let (w, h) = SIZE;
    let (base, empty, cost) = Bench::new(scene, inputs)?.costs(repeats)?;
    let mut r = GpuRenderer::new(scene, w, h)?;
    let mut inputs = inputs.clone();
    inputs.illuminants = ask(|r| {
        r.eye_lpv = true;
        r.surface_irradiance = true;
    });
    let ev = r.render(&inputs)?.illuminants;
    let lpv = ev.eye_lpv.context("eye_lpv")?;
    let surface = ev.surface_irradiance.context("surface")?;
    let mut cubes = [[0.0; 3]; 3];
    for (k, &n) in CUBES.iter().enumerate() {
        r.set_eye_cube_size(n)?;
        inputs.illuminants = ask(|r| r.eye_cube = true);
        cubes[k] = r
            .render(&inputs)?
            .illuminants
            .eye_cube
            .context("eye_cube")?;
    }
    let posed = posed_scene(scene, &inputs);
    let full = Tracer::new(&posed, &inputs.lights, Bounces::Full, Emitters::StandIns);
    let eye = inputs.camera.position;
    let forward = inputs.camera.rotation.normalize() * Vec3::NEG_Z;
    let truth = eye_irradiance_with(&full, eye, forward, samples, 2)?.irradiance;
    Ok(Frame {
        label: String::new(),
        cost,
        base,
        empty,
        lpv,
        cubes,
        surface,
        truth,
    })
}

fn bits(e: &FrameIlluminants) -> Vec<u64> {
    [e.eye_lpv, e.eye_cube, e.surface_irradiance]
        .iter()
        .flatten()
        .flatten()
        .map(|x| x.to_bits())
        .chain(e.emitter_mask.iter().map(|&m| m as u64))
        .collect()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: u32, what: &str| -> Result<u32> {
        match args.get(i) {
            None => Ok(default),
            Some(s) => match s.parse::<u32>() {
                Ok(v) if v >= 1 => Ok(v),
                _ => bail!("{what} '{s}': must be a whole number ≥ 1"),
            },
        }
    };
    let repeats = parse(0, 7, "REPEATS")?;
    let samples = parse(1, 16384, "EYE_SAMPLES")?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut frames = Vec::new();
    let mut first: Option<(Scene, FrameInputs)> = None;
    let mut adapter = String::new();
    for name in SCENARIOS {
        let path = root.join(format!("assets/scenarios/{name}.ron"));
        let (scenario, scene) =
            eyelight::world::load(&path).with_context(|| format!("{}", path.display()))?;
        for f in FRACTIONS {
            let tick = (f * scenario.ticks() as f64) as u64;
            let inputs = inputs_at(&scenario, &scene, tick)
                .with_context(|| format!("{name}: tick {tick} is past the end"))?;
            let mut frame = evaluate(&scene, &inputs, repeats, samples)?;
            frame.label = format!("{name} tick {tick}");
            eprintln!(
                "{}: frame {:.1} ms, empty submit {:.2} ms, parts {:?} ms",
                frame.label, frame.base, frame.empty, frame.cost
            );
            if first.is_none() {
                adapter = GpuRenderer::new(&scene, 8, 8)?.adapter();
                first = Some((scene.clone(), inputs));
            }
            frames.push(frame);
        }
    }
    let (scene, mut inputs) = first.context("no frame")?;
    inputs.illuminants = IlluminantRequest {
        eye_lpv: true,
        eye_cube: true,
        surface_irradiance: true,
        emitter_mask: true,
    };
    let once = GpuRenderer::new(&scene, SIZE.0, SIZE.1)?.render(&inputs)?;
    let twice = GpuRenderer::new(&scene, SIZE.0, SIZE.1)?.render(&inputs)?;
    let identical = bits(&once.illuminants) == bits(&twice.illuminants);

    println!(
        "Adapter: {adapter}. {} frames ({} scenarios × {} ticks) at {}×{}, {repeats} timed renders each; truth: the path tracer's eye irradiance, every bounce, {samples} directions.\n",
        frames.len(),
        SCENARIOS.len(),
        FRACTIONS.len(),
        SIZE.0,
        SIZE.1
    );
    println!(
        "Cost per frame of each part's passes alone, submitted, waited for and read back (ms, median and worst over the frames; the frame itself without evidence: {:.1} ms median; an empty submit-and-wait: {:.2} ms):\n",
        median(frames.iter().map(|f| f.base).collect()),
        median(frames.iter().map(|f| f.empty).collect())
    );
    println!("| part | median ms | worst ms |");
    println!("|---|---:|---:|");
    let names = [
        "emitter mask",
        "surface irradiance",
        "eye_lpv",
        "eye_cube 6×16²",
        "eye_cube 6×32² (default)",
        "eye_cube 6×64²",
    ];
    for (k, name) in names.iter().enumerate() {
        let v: Vec<f64> = frames.iter().map(|f| f.cost[k]).collect();
        println!("| {name} | {:.2} | {:.2} |", median(v.clone()), worst(&v));
    }
    println!("\nRecovery angular error (degrees):\n");
    println!("| pair | median | worst |");
    println!("|---|---:|---:|");
    let mut rows: Vec<(String, Vec<f64>)> = vec![
        (
            "eye_lpv vs eye_cube 32²".into(),
            frames.iter().map(|f| angle(f.lpv, f.cubes[1])).collect(),
        ),
        (
            "eye_lpv vs path tracer".into(),
            frames.iter().map(|f| angle(f.lpv, f.truth)).collect(),
        ),
    ];
    for (k, n) in CUBES.iter().enumerate() {
        rows.push((
            format!("eye_cube {n}² vs path tracer"),
            frames.iter().map(|f| angle(f.cubes[k], f.truth)).collect(),
        ));
    }
    rows.push((
        "surface irradiance vs path tracer".into(),
        frames.iter().map(|f| angle(f.surface, f.truth)).collect(),
    ));
    for (name, v) in &rows {
        println!("| {name} | {:.2} | {:.2} |", median(v.clone()), worst(v));
    }
    println!("\nPer frame (degrees against the path tracer; lx of the truth's luminance):\n");
    println!("| frame | truth Y, lx | eye_lpv Y, lx | eye_cube 32² Y, lx | eye_lpv | eye_cube 32² | lpv vs cube | surface |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let y = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    for f in &frames {
        println!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {:.2} |",
            f.label,
            y(f.truth),
            y(f.lpv),
            y(f.cubes[1]),
            angle(f.lpv, f.truth),
            angle(f.cubes[1], f.truth),
            angle(f.lpv, f.cubes[1]),
            angle(f.surface, f.truth)
        );
    }
    println!(
        "\nBit-identical evidence from a fresh renderer (first frame, every part): {}",
        if identical { "yes" } else { "NO" }
    );
    if !identical {
        bail!("the evidence differs between two renderers");
    }
    Ok(())
}
