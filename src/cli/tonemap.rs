//! `eyelight tonemap IN OUT --op NAME [options]`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::builder::TypedValueParser;
use clap::Args;

use eyelight_hdr::{
    read_image, write_image, Calibration, ExrPrecision, HdrImage, PngDepth, ReadOptions,
    WriteOptions, DEFAULT_MAX_PIXELS,
};
use eyelight_tonemap::{
    build, Calibrate, ColorOptions, Frame, Gamut, OperatorOptions, Pipeline, PipelineOptions,
    OPERATORS,
};

#[derive(Debug, Args)]
pub struct TonemapArgs {
    /// Input image (OpenEXR, Radiance .hdr, PNG, JPEG).
    pub input: PathBuf,
    /// Output image: `.exr` holds linear display-referred RGB (f32), `.png`
    /// the same sRGB-encoded, `.hdr` RGBE.
    pub output: PathBuf,
    /// Operator (the option groups below say which operators read each
    /// option; `--help` ends with every operator's options and defaults).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(OPERATORS))]
    pub op: String,
    /// Multiplier taking input values to cd/m².
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Exposure compensation in EV: the input is multiplied by 2^EV.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f64,
    /// Automatic calibration: `off`, `auto` (relative images get their
    /// log-average set to 100 cd/m², absolute ones are left alone), or a
    /// target log-average in cd/m².
    #[arg(long, default_value = "off")]
    pub calibrate: String,
    /// Saturation s of C_d = L_d·(C_w/L_w)^s, in [0, 1].
    #[arg(long, default_value_t = 1.0)]
    pub saturation: f32,
    /// How display values outside [0, 1] are brought in.
    #[arg(long, value_enum, default_value_t = Gamut::Desaturate)]
    pub gamut: Gamut,
    /// PNG bit depth, 8 or 16 (default 8; `.png` outputs only).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(["8", "16"]).map(|s: String| s.parse::<u8>().unwrap_or(8)))]
    pub depth: Option<u8>,
    /// Write EXR as f16 instead of f32 (`.exr` outputs only).
    #[arg(long)]
    pub half: bool,
    /// Refuse input images that declare more pixels than this.
    #[arg(long, default_value_t = DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// Run the tone mapping (statistics and operator, without reading
    /// and writing) this many times and print to stderr the median and
    /// fastest wall time in ms and the adaptation luminances (cone, rod,
    /// cd/m²) the operator saw; the output is that of the last run (every
    /// run gives the same bits). A second line gives the time to read the
    /// input and to write the output, and the whole command's time in the
    /// process, ms.
    #[arg(long, value_name = "RUNS")]
    pub timing: Option<usize>,
    /// Tone map on the GPU (wgpu; Mesa lavapipe where there is no GPU)
    /// through the visual system's passes, which match the CPU pipeline:
    /// the global operators (reinhard, naka-rushton, mesopic, pattanaik,
    /// hable, aces, agx, pbr-neutral) to within 1e-4 of the display value,
    /// the local ones (reinhard-local, durand, ledda) to within 1e-3; RGB
    /// inputs, `--calibrate off` or an absolute image.
    #[arg(long)]
    pub gpu: bool,
    #[command(flatten)]
    pub options: OperatorOptions,
}

/// A command line that asks for something the command would not do (an
/// option that does not apply): one error line, exit status 2 (as clap's
/// own usage errors), nothing read or written.
pub(crate) fn refuse(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

/// Whether `path` has the extension `ext` (ASCII case-insensitive).
pub(crate) fn has_extension(path: &std::path::Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

fn parse_calibrate(s: &str, input: &HdrImage) -> anyhow::Result<Calibrate> {
    Ok(match s {
        "off" => Calibrate::Off,
        "auto" => match input.calibration {
            Calibration::Absolute => Calibrate::Off,
            _ => Calibrate::LogAverage(100.0),
        },
        v => match v.parse::<f64>() {
            Ok(t) if t.is_finite() && t > 0.0 => Calibrate::LogAverage(t),
            _ => anyhow::bail!("--calibrate '{v}': use off, auto or a positive cd/m² value"),
        },
    })
}

pub fn run(args: &TonemapArgs) -> anyhow::Result<ExitCode> {
    let params = match args.options.resolve(&args.op) {
        Ok(p) => p,
        Err(e) => return Ok(refuse(e)),
    };
    if args.gpu && !eyelight_gpu_visual::GPU_OPERATORS.contains(&args.op.as_str()) {
        return Ok(refuse(format!(
            "--gpu does not apply to --op {}: the GPU passes have {}",
            args.op,
            eyelight_gpu_visual::GPU_OPERATORS.join(", ")
        )));
    }
    if args.depth.is_some() && !has_extension(&args.output, "png") {
        return Ok(refuse(format!(
            "--depth does not apply to {}: only PNG outputs have a bit depth",
            args.output.display()
        )));
    }
    if args.half && !has_extension(&args.output, "exr") {
        return Ok(refuse(format!(
            "--half does not apply to {}: only EXR outputs are written as f16",
            args.output.display()
        )));
    }
    if !(0.0..=1.0).contains(&args.saturation) {
        anyhow::bail!("--saturation {} is outside [0, 1]", args.saturation);
    }
    if !(args.scale.is_finite() && args.scale > 0.0) {
        anyhow::bail!("--scale {} is not a positive number", args.scale);
    }
    if !args.exposure.is_finite() {
        anyhow::bail!("--exposure {} is not a number", args.exposure);
    }
    let opts = ReadOptions {
        max_pixels: args.max_pixels,
        ..ReadOptions::default()
    };
    let whole = Instant::now();
    eyelight_hdr::check_output(&args.output)?;
    let read = Instant::now();
    let img = read_image(&args.input, &opts)?;
    let read_ms = read.elapsed().as_secs_f64() * 1e3;
    let options = PipelineOptions {
        scale: args.scale,
        exposure: args.exposure,
        calibrate: parse_calibrate(&args.calibrate, &img)?,
        color: ColorOptions {
            saturation: args.saturation,
            gamut: args.gamut,
        },
        ..PipelineOptions::default()
    };
    let out = if args.gpu {
        match gpu_map(args, &img, params, options)? {
            Ok(out) => out,
            Err(code) => return Ok(code),
        }
    } else {
        cpu_map(args, &img, &params, options)?
    };
    let mut display = HdrImage::from_pixels(img.width, img.height, out);
    display.calibration = Calibration::Display;
    display.alpha = img.alpha;
    let wopts = WriteOptions {
        exr: if args.half {
            ExrPrecision::Half
        } else {
            ExrPrecision::Float
        },
        png: if args.depth == Some(16) {
            PngDepth::Sixteen
        } else {
            PngDepth::Eight
        },
    };
    let write = Instant::now();
    write_image(&args.output, &display, wopts)?;
    if args.timing.is_some() {
        // The I/O floor of the command beside the operator's time: the
        // whole minus read, write and the runs is the command's own
        // overhead (checks, buffers, the GPU device with --gpu).
        eprintln!(
            "timing: io read_ms {read_ms:.3} write_ms {:.3} whole_ms {:.3}",
            write.elapsed().as_secs_f64() * 1e3,
            whole.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Prints the `--timing` line: median and fastest of `ms`.
fn print_timing(args: &TonemapArgs, img: &HdrImage, ms: &mut [f64], cone: f64, rod: f64) {
    let runs = ms.len();
    ms.sort_by(f64::total_cmp);
    eprintln!(
        "timing: op {} {}x{} runs {runs} median_ms {:.3} min_ms {:.3} cone_cd_m2 {cone:.6e} rod_cd_m2 {rod:.6e}{}",
        args.op,
        img.width,
        img.height,
        ms[runs / 2],
        ms[0],
        if args.gpu { " (GPU, with setup and read-back)" } else { "" }
    );
}

/// The CPU pipeline (the specification).
fn cpu_map(
    args: &TonemapArgs,
    img: &HdrImage,
    params: &eyelight_tonemap::OperatorParams,
    options: PipelineOptions,
) -> anyhow::Result<Vec<[f32; 3]>> {
    let operator = build(&args.op, params)?;
    let mut pipeline = Pipeline::new(operator, options);
    let frame = Frame::new(img.width as usize, img.height as usize, &img.pixels)
        .context("image size does not match its pixels")?;
    let mut out = vec![[0.0f32; 3]; img.pixels.len()];
    let runs = args.timing.unwrap_or(1).max(1);
    let mut ms = Vec::with_capacity(runs);
    let mut ctx = None;
    for _ in 0..runs {
        let t = Instant::now();
        // Premultiplied colour is mapped as its straight colour and
        // premultiplied again (Pipeline::run_premultiplied).
        ctx = Some(match &img.alpha {
            Some(alpha) => pipeline.run_premultiplied(&frame, alpha, None, &mut out),
            None => pipeline.run(&frame, None, &mut out),
        });
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    if let (Some(_), Some(ctx)) = (args.timing, ctx) {
        print_timing(args, img, &mut ms, ctx.adaptation.cone, ctx.adaptation.rod);
    }
    Ok(out)
}

/// The GPU passes (`eyelight_gpu_visual::map_image`); `Err(code)`: refused.
fn gpu_map(
    args: &TonemapArgs,
    img: &HdrImage,
    params: eyelight_tonemap::OperatorParams,
    options: PipelineOptions,
) -> anyhow::Result<Result<Vec<[f32; 3]>, ExitCode>> {
    if options.calibrate != Calibrate::Off {
        return Ok(Err(refuse(format!(
            "--gpu does not apply to --calibrate {} on a relative image: give --scale or --exposure",
            args.calibrate
        ))));
    }
    let gpu = eyelight_gpu_visual::GpuContext::new()?;
    let settings = eyelight_gpu_visual::VisualSettings {
        operator: args.op.clone(),
        params,
        pipeline: options,
        adaptation: None,
        white_balance: None,
        encoding: eyelight_gpu_visual::DisplayEncoding::Linear,
        target_format: None,
    };
    let runs = args.timing.unwrap_or(1).max(1);
    let mut ms = Vec::with_capacity(runs);
    let mut result = None;
    for _ in 0..runs {
        let t = Instant::now();
        // Premultiplied colour, as on the CPU (`Pipeline::run_premultiplied`):
        // the passes map the straight colour, which is premultiplied again.
        let straight = img.alpha.as_ref().map(|_| img.unpremultiplied());
        let (mut out, state) = eyelight_gpu_visual::map_image(
            &gpu,
            img.width,
            img.height,
            straight.as_deref().unwrap_or(&img.pixels),
            settings.clone(),
        )?;
        if let Some(alpha) = &img.alpha {
            eyelight_tonemap::premultiply(&mut out, alpha);
        }
        result = Some((out, state));
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let Some((out, state)) = result else {
        anyhow::bail!("no run");
    };
    if args.timing.is_some() {
        let a = &state.adaptation;
        print_timing(args, img, &mut ms, a.cone, a.rod);
    }
    Ok(Ok(out))
}
