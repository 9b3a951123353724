//! `eyelight render SCENE.gltf OUT.exr [--size WxH] [--camera N] [--gi off|lpv]
//! [--indirect FILE] [LPV options | --lpv auto [--lpv-budget F] [--lpv-front
//! FILE]]`: one frame of any glTF 2.0 file with
//! `KHR_lights_punctual` lights, seen from its camera N, rendered on the GPU
//! (direct light with shadow maps, plus by default the indirect light of
//! cascaded light propagation volumes) to a linear EXR in cd/m² (written
//! atomically); `--indirect` also writes the indirect term alone. How a user
//! checks the renderer on their own scene. `--lpv auto` takes the
//! configuration from the scene's measured front (`crate::lpv_auto`) and
//! prints the budget and why it chose it.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};

/// The frame-size grammar of every command (`crate::renderer::parse_size`).
pub use crate::renderer::parse_size;
use crate::renderer::{FrameInputs, GpuRenderer, Renderer};
use eyelight_gpu::GiSettings;
use eyelight_hdr::{write_image, Calibration, HdrImage, WriteOptions};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions};

/// Global illumination of `eyelight render`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GiMode {
    /// Direct light only (punctual lights with shadows, plus emission).
    Off,
    /// Direct light plus the indirect light of cascaded light propagation
    /// volumes (Kaplanyan & Dachsbacher 2010).
    Lpv,
}

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene: .gltf or .glb with KHR_lights_punctual lights.
    pub scene: PathBuf,
    /// The output: .exr (linear Rec.709, cd/m²) or .hdr.
    pub out: PathBuf,
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Which camera of the file (0 = the first).
    #[arg(long, default_value_t = 0)]
    pub camera: usize,
    /// Global illumination.
    #[arg(long, value_enum, default_value_t = GiMode::Lpv)]
    pub gi: GiMode,
    /// Also write the indirect term alone (cd/m², .exr or .hdr); needs
    /// `--gi lpv`.
    #[arg(long)]
    pub indirect: Option<PathBuf>,
    /// LPV: cells per axis of each cascade (even, 2..=128; default 32).
    #[arg(long)]
    pub lpv_cells: Option<u32>,
    /// LPV: number of cascades (1..=8; default 3).
    #[arg(long)]
    pub lpv_cascades: Option<u32>,
    /// LPV: edge of a finest-cascade cell, m (default: fitted to the scene
    /// and the camera, the smallest power of two of metres whose coarsest
    /// cascade holds the whole scene; see docs/gi.md).
    #[arg(long)]
    pub lpv_cell_size: Option<f32>,
    /// LPV: propagation iterations (0..=64; default 8).
    #[arg(long)]
    pub lpv_iterations: Option<u32>,
    /// LPV: reflective-shadow-map texels per side (1..=1024; default 64).
    #[arg(long)]
    pub rsm_size: Option<u32>,
    /// `auto`: the cheapest configuration (possibly `gi off`) on the
    /// scene's measured speed-against-error front within the error budget
    /// (`--lpv-budget`); the front is `DIR/../sweeps/<scene>.csv` for a
    /// scene `DIR/<scene>.gltf`, as `eyelight sweep` writes it, or
    /// `--lpv-front`. Replaces `--gi` and the other LPV options.
    #[arg(long, value_enum, value_name = "auto")]
    pub lpv: Option<LpvMode>,
    /// With `--lpv auto`: the share f (0..=1) of the error reduction of the
    /// most accurate measured configuration over `gi off` that may be given
    /// up: HDR relative MSE ≤ E_best + f·(E_off − E_best) [default: 0.1].
    #[arg(long, value_name = "F", requires = "lpv")]
    pub lpv_budget: Option<f64>,
    /// With `--lpv auto`: the front to choose from (a sweep.csv of
    /// `eyelight sweep`) instead of the scene's.
    #[arg(long, value_name = "FILE", requires = "lpv")]
    pub lpv_front: Option<PathBuf>,
}

/// `--lpv` modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LpvMode {
    /// Chosen from the scene's measured front (`crate::lpv_auto`).
    Auto,
}

impl RenderArgs {
    /// The LPV options given on the command line, by flag.
    fn lpv_flags_given(&self) -> Vec<&'static str> {
        [
            ("--lpv-cells", self.lpv_cells.is_some()),
            ("--lpv-cascades", self.lpv_cascades.is_some()),
            ("--lpv-cell-size", self.lpv_cell_size.is_some()),
            ("--lpv-iterations", self.lpv_iterations.is_some()),
            ("--rsm-size", self.rsm_size.is_some()),
            ("--indirect", self.indirect.is_some()),
        ]
        .into_iter()
        .filter_map(|(f, given)| given.then_some(f))
        .collect()
    }

    /// The LPV settings of the arguments, or `None` for `--gi off`.
    pub fn gi_settings(&self) -> Option<GiSettings> {
        match self.gi {
            GiMode::Off => None,
            GiMode::Lpv => {
                let mut s = GiSettings::default();
                if let Some(n) = self.lpv_cells {
                    s.config.resolution = n;
                }
                if let Some(n) = self.lpv_cascades {
                    s.config.cascades = n;
                }
                if let Some(v) = self.lpv_cell_size {
                    s.config.finest_cell_size = v;
                }
                s.config.blend_cells = s.config.blend_cells.min(s.config.resolution as f32 / 4.0);
                if let Some(n) = self.lpv_iterations {
                    s.propagation.iterations = n;
                }
                if let Some(n) = self.rsm_size {
                    s.rsm.size = n;
                }
                Some(s)
            }
        }
    }
}

pub fn run(args: &RenderArgs) -> anyhow::Result<ExitCode> {
    if args.lpv.is_some() {
        let mut given = args.lpv_flags_given();
        given.retain(|f| *f != "--indirect");
        if args.gi != GiMode::Lpv {
            given.insert(0, "--gi");
        }
        if let Some(flag) = given.first() {
            return Ok(crate::cli::tonemap::refuse(format_args!(
                "{flag} names a configuration, --lpv auto chooses one: give one or the other"
            )));
        }
    }
    if args.gi == GiMode::Off {
        if let Some(flag) = args.lpv_flags_given().first() {
            return Ok(crate::cli::tonemap::refuse(format_args!(
                "{flag} applies to --gi lpv, not to --gi off (direct light only)"
            )));
        }
    }
    let loaded = load_gltf(&args.scene, &LoadOptions::default())?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", args.scene.display());
    }
    let scene = loaded.scene;
    let Some(camera) = scene.cameras.get(args.camera) else {
        bail!(
            "{}: --camera {} but the file has {} camera(s)",
            args.scene.display(),
            args.camera,
            scene.cameras.len()
        );
    };
    let mut gi = args.gi_settings();
    let mut auto_note = String::new();
    if args.lpv == Some(LpvMode::Auto) {
        let path = args
            .lpv_front
            .clone()
            .unwrap_or_else(|| crate::lpv_auto::front_path_for_scene(&args.scene));
        let front = crate::lpv_auto::read_front(&path, &args.scene.display().to_string())?;
        let choice = crate::lpv_auto::choose(
            front,
            args.lpv_budget.unwrap_or(crate::lpv_auto::DEFAULT_BUDGET),
        )?;
        println!("{}", choice.explain());
        gi = choice.config().gi;
        auto_note = format!(" (--lpv auto: {})", choice.config().name);
        if gi.is_none() && args.indirect.is_some() {
            bail!("--indirect: --lpv auto chose gi off, which has no indirect term");
        }
    }
    if let Some(g) = &gi {
        if let Err(e) = g.config.validate().and(g.propagation.validate()) {
            let flag = match &e {
                eyelight_lpv::LpvError::InvalidConfig { parameter, .. } => match *parameter {
                    "resolution" => "--lpv-cells",
                    "cascades" => "--lpv-cascades",
                    "finest_cell_size" => "--lpv-cell-size",
                    "iterations" => "--lpv-iterations",
                    _ => "LPV options",
                },
                _ => "LPV options",
            };
            bail!("{flag}: {e}");
        }
        if g.rsm.size == 0 || g.rsm.size > 1024 {
            bail!("--rsm-size {}: must be in 1..=1024", g.rsm.size);
        }
    }
    // Every output's folder before the device: a bad one costs nothing and
    // no output is written when another would fail.
    for out in std::iter::once(&args.out).chain(&args.indirect) {
        eyelight_hdr::check_output(out)?;
    }
    // Validated first, so that a bad option is named as such; the fit only picks the cell.
    if args.lpv_cell_size.is_none() {
        gi = crate::renderer::fit_to_scene(gi, &scene, camera.position)?;
    }
    let (w, h) = args.size;
    let t0 = Instant::now();
    let mut renderer = GpuRenderer::with_gi(&scene, w, h, gi)
        .with_context(|| format!("{}: cannot set up the renderer", args.scene.display()))?;
    let setup = t0.elapsed();
    let inputs = FrameInputs {
        camera: camera.clone(),
        lights: scene.lights.clone(),
        objects: vec![ObjectPose::IDENTITY; renderer.objects().names.len()],
        cascades: Vec::new(),
        illuminants: Default::default(),
    };
    let t1 = Instant::now();
    let frame = renderer.render(&inputs)?;
    let took = t1.elapsed();
    let mut img = HdrImage::from_pixels(frame.width, frame.height, frame.pixels);
    img.calibration = Calibration::Absolute;
    write_image(&args.out, &img, WriteOptions::default())?;
    if let Some(path) = &args.indirect {
        let pixels = renderer
            .read_indirect()?
            .context("the renderer has no indirect term")?;
        let mut ind = HdrImage::from_pixels(frame.width, frame.height, pixels);
        ind.calibration = Calibration::Absolute;
        write_image(path, &ind, WriteOptions::default())?;
    }
    if let Some(warn) = crate::renderer::vpl_warning(&frame.report) {
        eprintln!("warning: {}: {warn}", args.scene.display());
    }
    let cell = gi.map_or(String::new(), |g| {
        format!(", finest LPV cell {} m", g.config.finest_cell_size)
    });
    println!(
        "{}: {w}×{h}, {} triangles, {} lights ({} shadow layers, {} unshadowed; {} RSM layers, \
         {} VPLs, {} outside the cascades, {} overflows{cell}), camera {}; setup {:.0} ms, \
         frame {:.0} ms on {}{auto_note}",
        args.out.display(),
        scene.triangle_count(),
        scene.lights.len(),
        frame.report.shadow_layers,
        frame.report.unshadowed,
        frame.report.rsm_layers,
        frame.report.vpls,
        frame.report.vpl_outside,
        frame.report.vpl_overflow + frame.report.geometry_overflow,
        args.camera,
        setup.as_secs_f64() * 1e3,
        took.as_secs_f64() * 1e3,
        renderer.adapter()
    );
    let gpu = &frame.report.gpu;
    if gpu.measured {
        let stages: Vec<String> = gpu
            .stages_ms()
            .iter()
            .map(|(name, ms)| format!("{name} {ms:.1}"))
            .collect();
        println!(
            "GPU time per pass (timestamp queries, ms; the first frame includes shader \
             compilation): {}; total {:.1}",
            stages.join(", "),
            gpu.total_ns() as f64 * 1e-6
        );
    }
    Ok(ExitCode::SUCCESS)
}
