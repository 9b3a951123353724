//! `eyelight reference SCENE.gltf|SCENARIO.ron OUT.exr [--tick N] [--spp K]
//! [--bounces one|full] [--size WxH] [--camera N] [--indirect FILE]
//! [--variance FILE]`: the CPU path tracer's render of one frame, in the
//! renderer's units (linear Rec.709, cd/m²), with its own noise reported.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli::render::parse_size;
use crate::cli::tonemap::refuse;
use crate::reference::{inputs_at, reference_of};
use crate::renderer::{FrameInputs, ObjectIndex};
use eyelight_hdr::{write_image, Calibration, HdrImage, WriteOptions};
use eyelight_reference::{Bounces, Emitters, Options};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions, Scene};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BouncesArg {
    /// Direct light and exactly one indirect bounce (what the LPV models).
    One,
    /// Every bounce (Russian roulette from the fourth surface).
    Full,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EmittersArg {
    /// A punctual light that stands in for an emissive object lights the
    /// scene; the object is seen but lights nothing (as the renderer does).
    StandIns,
    /// Emissive surfaces light the scene; their stand-in lights are off.
    Surfaces,
}

#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// A glTF scene (.gltf, .glb) or a scenario (.ron).
    pub input: PathBuf,
    /// The output: .exr (linear Rec.709, cd/m²) or .hdr.
    pub out: PathBuf,
    /// The scenario's tick to render (scenarios only; default 0).
    #[arg(long)]
    pub tick: Option<u64>,
    /// Samples per pixel.
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: u32,
    /// Indirect bounces.
    #[arg(long, value_enum, default_value_t = BouncesArg::One)]
    pub bounces: BouncesArg,
    /// Which emitters light the scene.
    #[arg(long, value_enum, default_value_t = EmittersArg::StandIns)]
    pub emitters: EmittersArg,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x180", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Which camera of a glTF file (glTF only; default 0, the first).
    #[arg(long)]
    pub camera: Option<usize>,
    /// Also write the indirect term alone here.
    #[arg(long, value_name = "FILE")]
    pub indirect: Option<PathBuf>,
    /// Also write the variance of each pixel's mean, (cd/m²)², here.
    #[arg(long, value_name = "FILE")]
    pub variance: Option<PathBuf>,
    /// Seed of the random streams (each sample of each pixel has its own).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Render only samples A..B of the --spp and write OUT as a partial
    /// render (any name; `eyelight merge` joins the parts into the frame).
    #[arg(long, value_name = "A..B", value_parser = crate::partial::parse_range)]
    pub samples: Option<(u32, u32)>,
}

/// Whether `p` names a scenario (`.ron`) rather than a glTF scene.
pub(crate) fn is_scenario(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}

/// The scene and the frame inputs the arguments name.
fn frame(args: &ReferenceArgs) -> anyhow::Result<(Scene, FrameInputs, String)> {
    if is_scenario(&args.input) {
        let (scenario, scene) = crate::world::load(&args.input)?;
        let tick = args.tick.unwrap_or(0);
        let Some(inputs) = inputs_at(&scenario, &scene, tick) else {
            bail!(
                "{}: --tick {tick} but the scenario has {} ticks (0..{})",
                args.input.display(),
                scenario.ticks(),
                scenario.ticks()
            );
        };
        Ok((scene, inputs, format!("tick {tick}")))
    } else {
        let loaded = load_gltf(&args.input, &LoadOptions::default())?;
        for w in &loaded.warnings {
            eprintln!("warning: {}: {w}", args.input.display());
        }
        let scene = loaded.scene;
        let n = args.camera.unwrap_or(0);
        let Some(camera) = scene.cameras.get(n) else {
            bail!(
                "{}: --camera {n} but the file has {} camera(s)",
                args.input.display(),
                scene.cameras.len()
            );
        };
        let inputs = FrameInputs {
            camera: camera.clone(),
            lights: scene.lights.clone(),
            objects: vec![ObjectPose::IDENTITY; ObjectIndex::of(&scene).names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        Ok((scene, inputs, format!("camera {n}")))
    }
}

/// Writes `acc`'s mean frame to `out` and, where asked, its indirect term and
/// the variance of its mean; returns the paths written, in that order. What
/// `eyelight reference` and `eyelight merge` write from their sums.
pub(crate) fn write_frames(
    acc: &eyelight_reference::Accumulation,
    (w, h): (u32, u32),
    out: &Path,
    indirect: Option<&Path>,
    variance: Option<&Path>,
) -> anyhow::Result<Vec<String>> {
    write(out, w, h, acc.mean())?;
    let mut outputs = vec![out.display().to_string()];
    if let Some(p) = indirect {
        write(p, w, h, acc.indirect())?;
        outputs.push(p.display().to_string());
    }
    if let Some(p) = variance {
        write(p, w, h, acc.variance())?;
        outputs.push(p.display().to_string());
    }
    Ok(outputs)
}

pub(crate) fn write(path: &Path, w: u32, h: u32, pixels: Vec<[f32; 3]>) -> anyhow::Result<()> {
    let mut img = HdrImage::from_pixels(w, h, pixels);
    img.calibration = Calibration::Absolute;
    Ok(write_image(path, &img, WriteOptions::default())?)
}

pub fn run(args: &ReferenceArgs) -> anyhow::Result<ExitCode> {
    let scenario = is_scenario(&args.input);
    if scenario && args.camera.is_some() {
        return Ok(refuse(format_args!(
            "{}: --camera applies to a glTF file, not to a scenario (its camera is its camera path)",
            args.input.display()
        )));
    }
    if !scenario && args.tick.is_some() {
        return Ok(refuse(format_args!(
            "{}: --tick applies to a scenario (.ron), not to a glTF file (one frame)",
            args.input.display()
        )));
    }
    if let Some((a, b)) = args.samples {
        if args.indirect.is_some() || args.variance.is_some() {
            return Ok(refuse(format_args!(
                "{}: --samples writes a partial render; --indirect and --variance are written by eyelight merge",
                args.out.display()
            )));
        }
        if b > args.spp {
            return Ok(refuse(format_args!(
                "--samples {a}..{b}: past the render's --spp {}",
                args.spp
            )));
        }
    }
    let (scene, inputs, which) = frame(args)?;
    // Every output's folder before the trace: a bad one costs nothing and no
    // output is written when another would fail.
    for out in [
        Some(&args.out),
        args.indirect.as_ref(),
        args.variance.as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        eyelight_hdr::check_output(out)?;
    }
    let (w, h) = args.size;
    let options = Options {
        bounces: match args.bounces {
            BouncesArg::One => Bounces::One,
            BouncesArg::Full => Bounces::Full,
        },
        emitters: match args.emitters {
            EmittersArg::StandIns => Emitters::StandIns,
            EmittersArg::Surfaces => Emitters::Surfaces,
        },
        seed: args.seed,
        jitter: true,
    };
    let t0 = Instant::now();
    let mut r = reference_of(&scene, &inputs, w, h, options)
        .with_context(|| format!("{}", args.input.display()))?;
    let (first, end) = args.samples.unwrap_or((0, args.spp));
    r.start_at(first);
    let bar = ProgressBar::new((end - first) as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} spp, {eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // Passes of 8 samples: the same bits as one pass (see Reference).
    while r.samples() < end - first {
        let k = (end - first - r.samples()).min(8);
        r.add_samples(k);
        bar.set_position(r.samples() as u64);
    }
    bar.finish_and_clear();
    let took = t0.elapsed().as_secs_f64();
    if args.samples.is_some() {
        let header = crate::partial::Header {
            eyelight: env!("CARGO_PKG_VERSION").to_owned(),
            input: args.input.display().to_string(),
            frame: which.clone(),
            width: w,
            height: h,
            bounces: format!("{:?}", args.bounces).to_lowercase(),
            emitters: format!("{:?}", args.emitters).to_lowercase(),
            seed: args.seed,
            jitter: options.jitter,
            spp: args.spp,
            first,
            end,
            scene: format!("{:016x}", crate::reference::scene_digest(&scene, &inputs)),
        };
        let bytes = crate::partial::encode(&header, r.accumulation());
        eyelight_hdr::write_atomic(&args.out, &bytes)?;
        println!(
            "{}: {w}×{h}, {which}, samples {first}..{end} of {}; {took:.1} s ({:.2} Msamples/s); wrote {} (a partial render: eyelight merge)",
            args.input.display(),
            args.spp,
            (w as f64 * h as f64 * (end - first) as f64) / took.max(1e-9) / 1e6,
            args.out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let outputs = write_frames(
        r.accumulation(),
        (w, h),
        &args.out,
        args.indirect.as_deref(),
        args.variance.as_deref(),
    )?;
    let noise = r.noise();
    println!(
        "{}: {w}×{h}, {which}, {} spp, {}, {} triangles, {} lights; {:.1} s \
         ({:.2} Msamples/s); mean {:.4} cd/m², its relative standard error {:.2e}, \
         median pixel relative standard error {:.3}; wrote {}",
        args.input.display(),
        r.samples(),
        match args.bounces {
            BouncesArg::One => "one indirect bounce",
            BouncesArg::Full => "every bounce",
        },
        scene.triangle_count(),
        inputs.lights.len(),
        took,
        (w as f64 * h as f64 * r.samples() as f64) / took.max(1e-9) / 1e6,
        noise.mean_luminance,
        noise.frame_relative_error,
        noise.median_pixel_relative_error,
        outputs.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
