//! `eyelight sequence <FRAMES>... --hz F --model M --op OP [--balance EST] --out DIR`:
//! an HDR image sequence seen by an adapting eye.
//!
//! Frame `i` is shown at tick `i` (`t = i·step`, step = round(10⁹/hz) ns).
//! Per frame, in this order:
//! 1. the scene frame is scaled to cd/m² by one factor for the whole run
//!    (`--scale`, `--exposure`, and `--calibrate` computed from the first
//!    frame only: calibrating each frame would cancel the very changes of
//!    light the eye adapts to);
//! 2. its statistics give the stimulus (photopic and scotopic log-averages,
//!    histogram metering 10-90 %), and the adaptation model advances by one
//!    tick to it (the first frame starts adapted; `--cut-at` frames snap);
//! 3. with `--balance`, the illuminant estimated on the scene frame drives
//!    the temporal white balance ([`eyelight_whitebalance::WhiteBalanceState`]),
//!    whose correction (adapted white → D65) is applied to the scene frame —
//!    before tone mapping, where the estimators' model (reflectance × light)
//!    holds;
//! 4. the operator tone maps the frame with the model's adaptation state.
//!
//! Writes `DIR/frame_NNNNN.png` (and `.exr` with `--exr`), `DIR/state.csv`
//! (the columns of `eyelight adapt`, then `frame`, `file`, `wb_x`, `wb_y`:
//! the adapted white's chromaticity, empty without `--balance`) and
//! `DIR/adaptation.png`; every file atomically.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use eyelight_adapt::simulate::HZ_RANGE;
use eyelight_adapt::step_ns;
use eyelight_adapt::{Adapter, ModelKind, PercentileFilter, Sample, Stimulus, MODELS};
use eyelight_hdr::{
    luminance_stats, read_image, write_image, Calibration, HdrImage, ReadOptions, StatsOptions,
    WriteOptions,
};
use eyelight_observer::{Observer, Tick};
use eyelight_tonemap::pipeline::scotopic_means;
use eyelight_tonemap::{
    build, Calibrate, ColorOptions, Gamut, OperatorOptions, Pipeline, PipelineOptions, OPERATORS,
};
use eyelight_whitebalance::{
    estimate, EstimateOptions, Estimator, ImageView, Scratch, TemporalParams, ESTIMATORS,
};

use super::adapt::{samples_plot, state_csv_row, STATE_CSV_HEADER};

/// The most frames one run may have (at 60 Hz, about 4.6 hours).
pub const MAX_FRAMES: u64 = 1_000_000;

#[derive(Debug, Args)]
pub struct SequenceArgs {
    /// Frames in order: `PATH`, or `PATH@N` to hold that image for N frames.
    #[arg(required = true)]
    pub frames: Vec<String>,
    /// Frames (ticks) per second.
    #[arg(long, default_value_t = 60.0)]
    pub hz: f64,
    /// Adaptation model.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(MODELS))]
    pub model: String,
    /// Tone-mapping operator (its options: `eyelight tonemap --help`; an
    /// option the operator does not read is an error).
    #[arg(long = "op", value_parser = clap::builder::PossibleValuesParser::new(OPERATORS))]
    pub op: String,
    /// Temporal white balance with this illuminant estimator.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(ESTIMATORS))]
    pub balance: Option<String>,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Multiplier taking input values to cd/m².
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Exposure compensation in EV.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f64,
    /// `off`, `auto` (a relative first frame gets its log-average set to 100
    /// cd/m²) or a target log-average in cd/m², from the first frame.
    #[arg(long, default_value = "off")]
    pub calibrate: String,
    /// Saturation s of C_d = L_d·(C_w/L_w)^s.
    #[arg(long, default_value_t = 1.0)]
    pub saturation: f32,
    /// Gamut handling of display values.
    #[arg(long, value_enum, default_value_t = Gamut::Desaturate)]
    pub gamut: Gamut,
    /// Frame indices (0-based, comma-separated) where a camera cut happens:
    /// adaptation and white balance snap to the new frame.
    #[arg(long, value_delimiter = ',')]
    pub cut_at: Vec<u64>,
    /// Also write each display frame as linear EXR.
    #[arg(long)]
    pub exr: bool,
    /// Run the per-frame passes on the GPU (wgpu; Mesa lavapipe where there
    /// is no GPU) through the visual system: statistics, white-balance
    /// estimate and matrix, tone mapping; the adaptation models stay on the
    /// CPU (per-frame scalars). The same frames to within 1e-4 of the
    /// display value: the GPU operators (`eyelight tonemap --help`), every
    /// model, RGB frames of one size.
    #[arg(long)]
    pub gpu: bool,
    #[command(flatten)]
    pub options: OperatorOptions,
}

/// `PATH` or `PATH@N`.
fn parse_frame(arg: &str) -> anyhow::Result<(PathBuf, u64)> {
    if let Some((path, n)) = arg.rsplit_once('@') {
        if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) {
            let n: u64 = n
                .parse()
                .with_context(|| format!("frame '{arg}': count too large"))?;
            if n == 0 {
                anyhow::bail!("frame '{arg}': hold count must be at least 1");
            }
            return Ok((PathBuf::from(path), n));
        }
    }
    Ok((PathBuf::from(arg), 1))
}

fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    eyelight_hdr::write_atomic(path, text.as_bytes())?;
    Ok(())
}

pub fn run(args: &SequenceArgs) -> anyhow::Result<ExitCode> {
    // Before anything is read or written: an option the operator does not
    // read is refused.
    let params = match args.options.resolve(&args.op) {
        Ok(p) => p,
        Err(e) => return Ok(super::tonemap::refuse(e)),
    };
    let kind: ModelKind = args.model.parse()?;
    if args.gpu && !eyelight_gpu_visual::GPU_OPERATORS.contains(&args.op.as_str()) {
        return Ok(super::tonemap::refuse(format!(
            "--gpu does not apply to --op {}: the GPU passes have {}",
            args.op,
            eyelight_gpu_visual::GPU_OPERATORS.join(", ")
        )));
    }
    let step = step_ns(args.hz).with_context(|| {
        format!(
            "--hz {}: must be a number of ticks per second in [{:e}, {:e}]",
            args.hz, HZ_RANGE.0, HZ_RANGE.1
        )
    })?;
    if !(0.0..=1.0).contains(&args.saturation) {
        anyhow::bail!("--saturation {} is outside [0, 1]", args.saturation);
    }
    if !(args.scale.is_finite() && args.scale > 0.0 && args.exposure.is_finite()) {
        anyhow::bail!("--scale must be positive and --exposure finite");
    }
    let plan: Vec<(PathBuf, u64)> = args
        .frames
        .iter()
        .map(|f| parse_frame(f))
        .collect::<anyhow::Result<_>>()?;
    let total: u64 = plan
        .iter()
        .map(|p| p.1)
        .try_fold(0u64, |a, n| a.checked_add(n))
        .unwrap_or(u64::MAX);
    if total > MAX_FRAMES {
        anyhow::bail!("{total} frames: at most {MAX_FRAMES} per run");
    }
    if let Some(i) = args.cut_at.iter().find(|&&i| i >= total) {
        return Ok(super::tonemap::refuse(format!(
            "--cut-at {i}: the run's frames are 0 to {}, so no cut would happen",
            total.saturating_sub(1)
        )));
    }
    // Frame k is at k·step ns: the whole run must fit the longest schedule.
    let max_ns = (eyelight_adapt::schedule::MAX_SECONDS * 1e9) as u64;
    if total.checked_mul(step).is_none_or(|t| t > max_ns) {
        anyhow::bail!(
            "--hz {}: {total} frames would last {:e} s, more than the {:e} s a run may last",
            args.hz,
            total as f64 * step as f64 * 1e-9,
            eyelight_adapt::schedule::MAX_SECONDS
        );
    }
    // Decode each distinct file once (held frames share it).
    let mut images: HashMap<PathBuf, HdrImage> = HashMap::new();
    for (path, _) in &plan {
        if !images.contains_key(path) {
            let img = read_image(path, &ReadOptions::default())?;
            images.insert(path.clone(), img);
        }
    }
    if args.gpu {
        let (p0, first) = (&plan[0].0, &images[&plan[0].0]);
        for (path, _) in &plan {
            let img = &images[path];
            if (img.width, img.height) != (first.width, first.height) {
                anyhow::bail!(
                    "{}: --gpu needs frames of one size: this one is {}×{}, {} is {}×{}",
                    path.display(),
                    img.width,
                    img.height,
                    p0.display(),
                    first.width,
                    first.height
                );
            }
        }
    }
    let estimator = match &args.balance {
        Some(name) => Some(Estimator::from_name(name, None, None, None)?),
        None => None,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the directory", args.out.display()))?;

    // One input factor for the whole run.
    let first = &images[&plan[0].0];
    let mut k = args.scale * args.exposure.exp2();
    let target = match args.calibrate.as_str() {
        "off" => None,
        "auto" => (first.calibration != Calibration::Absolute).then_some(100.0),
        v => match v.parse::<f64>() {
            Ok(t) if t.is_finite() && t > 0.0 => Some(t),
            _ => anyhow::bail!("--calibrate '{v}': use off, auto or a positive cd/m² value"),
        },
    };
    if let Some(t) = target {
        // As the pipeline: calibration sets the level, exposure compensates on top.
        let la = luminance_stats(&first.pixels, StatsOptions::default()).log_average;
        if la > 1e-5 {
            k = t / la * args.exposure.exp2();
        }
    }
    let kf = k as f32;

    let pipeline_options = PipelineOptions {
        color: ColorOptions {
            saturation: args.saturation,
            gamut: args.gamut,
        },
        calibrate: Calibrate::Off,
        ..PipelineOptions::default()
    };
    let mut pipeline = Pipeline::new(build(&args.op, &params)?, pipeline_options);
    let mut gpu = match args.gpu {
        true => Some(GpuSequence::new(
            first,
            eyelight_gpu_visual::VisualSettings {
                operator: args.op.clone(),
                params: params.clone(),
                pipeline: pipeline_options,
                adaptation: None,
                white_balance: estimator.map(|e| eyelight_gpu_visual::WhiteBalanceSettings {
                    estimator: e,
                    temporal: Some(TemporalParams::default()),
                    ..Default::default()
                }),
                encoding: eyelight_gpu_visual::DisplayEncoding::Linear,
                target_format: None,
            },
        )?),
        false => None,
    };
    let mut wb_scratch = Scratch::default();
    let dt = step as f64 * 1e-9;
    // The eye's rules (first frame adapted, a cut snaps) are the world's:
    // with `--gpu` the white balance is the visual system's own observer.
    let mut observer = Observer::new(
        Some(kind),
        estimator
            .as_ref()
            .filter(|_| gpu.is_none())
            .map(|_| TemporalParams::default()),
    );
    let mut csv = format!("{STATE_CSV_HEADER},frame,file,wb_x,wb_y\n");
    let mut samples = Vec::with_capacity(total as usize);
    let mut stimulus_line = Vec::with_capacity(total as usize);
    let mut scene: Vec<[f32; 3]> = Vec::new();
    // The stored (premultiplied) colour of a frame with alpha.
    let mut stored: Vec<[f32; 3]> = Vec::new();
    let mut display: Vec<[f32; 3]> = Vec::new();
    let mut index: u64 = 0;
    for (path, hold) in &plan {
        let img = &images[path];
        for _ in 0..*hold {
            scene.clear();
            scene.extend(img.pixels.iter().map(|p| [p[0] * kf, p[1] * kf, p[2] * kf]));
            // Premultiplied colour is seen as its straight colour `C/A`, as
            // `eyelight tonemap` sees it (`Pipeline::run_premultiplied`): the
            // statistics, the white estimate and the display are the
            // straight colour's, and the display is premultiplied again.
            if let Some(alpha) = &img.alpha {
                std::mem::swap(&mut scene, &mut stored);
                eyelight_tonemap::straight_colour(&stored, alpha, &mut scene);
            }
            let stim = match &mut gpu {
                Some(g) => g.stimulus(&scene)?,
                None => {
                    let stats = luminance_stats(&scene, StatsOptions::default());
                    let scot = scotopic_means(
                        &scene,
                        stats.delta,
                        eyelight_hdr::stats::scotopic_visibility_threshold(),
                    );
                    Stimulus::from_luminance_stats(
                        &stats,
                        Some(scot.adapting),
                        PercentileFilter::default(),
                    )
                }
            };
            let tick = Tick {
                dt,
                cut: args.cut_at.contains(&index),
            };
            let a = *observer
                .adapt(&stim, tick)
                .expect("the observer has a model");
            let mut wb_xy = None;
            if let Some(g) = &mut gpu {
                let (mut d, white) = g.frame(tick, &a)?;
                if let Some(alpha) = &img.alpha {
                    eyelight_tonemap::premultiply(&mut d, alpha);
                }
                display = d;
                wb_xy = white;
            } else {
                if let Some(est) = &estimator {
                    let view = ImageView::new(img.width as usize, img.height as usize, &scene)?;
                    let e = estimate(&view, est, &EstimateOptions::default(), &mut wb_scratch)?;
                    wb_xy = observer.balance(&e, tick).map(|w| w.white());
                }
                display.resize(scene.len(), [0.0; 3]);
                observer
                    .display(
                        &mut pipeline,
                        (img.width as usize, img.height as usize),
                        &mut scene,
                        None,
                        &mut display,
                    )
                    .context("image size does not match its pixels")?;
                // Premultiplied again: the frame is the result over black.
                if let Some(alpha) = &img.alpha {
                    eyelight_tonemap::premultiply(&mut display, alpha);
                }
            }
            let mut out =
                HdrImage::from_pixels(img.width, img.height, std::mem::take(&mut display));
            out.calibration = Calibration::Display;
            let name = format!("frame_{index:05}");
            write_image(
                &args.out.join(format!("{name}.png")),
                &out,
                WriteOptions::default(),
            )?;
            if args.exr {
                write_image(
                    &args.out.join(format!("{name}.exr")),
                    &out,
                    WriteOptions::default(),
                )?;
            }
            display = out.pixels;
            let sample = Sample {
                t_ns: index * step,
                stimulus: stim.photopic,
                readout: a.readout(),
            };
            let (wx, wy) = wb_xy.map_or((String::new(), String::new()), |w| {
                (format!("{:.6}", w.x), format!("{:.6}", w.y))
            });
            let _ = writeln!(
                csv,
                "{},{index},{},{wx},{wy}",
                state_csv_row(&sample),
                path.display()
            );
            stimulus_line.push((sample.t_ns, stim.photopic));
            stimulus_line.push(((index + 1) * step, stim.photopic));
            samples.push(sample);
            index += 1;
        }
    }
    write_text(&args.out.join("state.csv"), &csv)?;
    let title = format!(
        "EYELIGHT SEQUENCE --MODEL {} --OP {}",
        kind.name().to_uppercase(),
        args.op.to_uppercase()
    );
    samples_plot(&title, &stimulus_line, &samples).write_png(&args.out.join("adaptation.png"))?;
    println!(
        "{}: {index} frames, state.csv, adaptation.png",
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `--gpu`: the visual system on the device, with the statistics of the
/// unbalanced scene the stimulus is made of (as on the CPU, the models
/// adapt to the scene, not to the balanced frame).
struct GpuSequence {
    ctx: eyelight_gpu_visual::GpuContext,
    visual: eyelight_gpu_visual::VisualSystem,
    stats: eyelight_gpu_visual::LuminanceStatsPass,
    wb: eyelight_gpu_visual::WhiteBalancePass,
    scotopic_group: eyelight_gpu_visual::wgpu::BindGroup,
    pixels: u32,
}

impl GpuSequence {
    fn new(
        first: &HdrImage,
        settings: eyelight_gpu_visual::VisualSettings,
    ) -> anyhow::Result<GpuSequence> {
        let ctx = eyelight_gpu_visual::GpuContext::new()?;
        let (w, h) = (first.width, first.height);
        let visual =
            eyelight_gpu_visual::VisualSystem::new(&ctx.device, &ctx.queue, w, h, settings)?;
        let pixels = w * h;
        let stats = eyelight_gpu_visual::LuminanceStatsPass::new(&ctx, pixels)?;
        let mut wb = eyelight_gpu_visual::WhiteBalancePass::new(&ctx, pixels)?;
        let scotopic_group = wb.bind(&ctx, stats.input());
        Ok(GpuSequence {
            ctx,
            visual,
            stats,
            wb,
            scotopic_group,
            pixels,
        })
    }

    /// The stimulus of the scene frame from the GPU statistics (δ of
    /// `StatsOptions::default()`), the scotopic log-average and the log
    /// histogram read back for the metering, made as on the CPU. Also
    /// uploads the scene as the visual system's next input.
    fn stimulus(&mut self, scene: &[[f32; 3]]) -> anyhow::Result<Stimulus> {
        let delta = StatsOptions::default().delta;
        let s = self.stats.run(&self.ctx, scene, delta)?;
        let stats = s.with_histogram(self.stats.read_histogram(&self.ctx)?);
        let (_, scot) =
            self.wb
                .scotopic_means(&self.ctx, &self.scotopic_group, self.pixels, delta)?;
        self.visual.upload(scene)?;
        Ok(Stimulus::from_luminance_stats(
            &stats,
            Some(scot),
            PercentileFilter::default(),
        ))
    }

    /// One frame of the visual system with the CPU model's adaptation:
    /// the display pixels (linear) and the adapted white. The visual
    /// system's white balance follows the same rules as the CPU's
    /// (`eyelight_observer::Observer`: a cut resets it to the frame's
    /// estimate, `VisualSystem::cut`).
    fn frame(
        &mut self,
        tick: Tick,
        a: &Adapter,
    ) -> anyhow::Result<(Vec<[f32; 3]>, Option<eyelight_color::Xy>)> {
        if tick.cut {
            self.visual.cut();
        }
        self.visual.measure(tick.dt)?;
        self.visual.adapt_with(a.adaptation(), Some(a.readout()))?;
        let white = self.visual.present(None)?.white;
        Ok((self.visual.read_display()?, white))
    }
}
