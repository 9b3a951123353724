//! `eyelight balance IN OUT [--estimator NAME | --illuminant x,y | --illuminant-xyz X,Y,Z |
//! --cct K] [--cat NAME] [--target …] [--degree D|auto] [--two-step] [--print] [--gpu]`.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{ArgGroup, Args};

use eyelight_color::{xy_to_cct_mccamy, AdaptationMode, Cat, ChromaticAdaptation, Surround, Xy};
use eyelight_hdr::{
    luminance_stats, read_image, write_image, Calibration, ExrPrecision, PngDepth, ReadOptions,
    StatsOptions, WriteOptions, DEFAULT_MAX_PIXELS,
};
use eyelight_whitebalance::correction::parse_list;
use eyelight_whitebalance::estimate::{
    DEFAULT_P, DEFAULT_PERCENTILE, DEFAULT_SIGMA_EDGE, DEFAULT_SIGMA_GREY_WORLD,
};
use eyelight_whitebalance::{
    apply, check_downsample, correction, estimate, Degree, Estimate, EstimateOptions, Estimator,
    ImageView, Scratch, Target, ESTIMATORS,
};

use super::tonemap::{has_extension, refuse};

/// The estimator used when none is named.
const DEFAULT_ESTIMATOR: &str = "shades-of-grey";

/// The estimators' own options: each flag (without `--`) with the
/// estimators that read it and their defaults (the constants
/// [`Estimator::from_name`] falls back to). The validation and the table
/// of the long help are both made from it.
pub const ESTIMATOR_OPTIONS: &[(&str, &[(&str, f64)])] = &[
    (
        "p",
        &[
            ("shades-of-grey", DEFAULT_P),
            ("general-grey-world", DEFAULT_P),
            ("grey-edge", DEFAULT_P),
            ("grey-edge-2", DEFAULT_P),
        ],
    ),
    (
        "sigma",
        &[
            ("general-grey-world", DEFAULT_SIGMA_GREY_WORLD),
            ("grey-edge", DEFAULT_SIGMA_EDGE),
            ("grey-edge-2", DEFAULT_SIGMA_EDGE),
        ],
    ),
    ("percentile", &[("white-patch", DEFAULT_PERCENTILE)]),
    (
        "downsample",
        &[
            ("general-grey-world", 1.0),
            ("grey-edge", 1.0),
            ("grey-edge-2", 1.0),
        ],
    ),
];

/// The estimator × option × default table (Markdown), estimators in
/// [`ESTIMATORS`] order.
pub fn estimator_table() -> String {
    let mut s = String::from("| estimator | option | default |\n|---|---|---|\n");
    for e in ESTIMATORS {
        let mut any = false;
        for (flag, readers) in ESTIMATOR_OPTIONS {
            if let Some((_, d)) = readers.iter().find(|(n, _)| *n == e) {
                s += &format!("| {e} | `--{flag}` | {d} |\n");
                any = true;
            }
        }
        if !any {
            s += &format!("| {e} | (none) | |\n");
        }
    }
    s
}

fn long_help() -> String {
    format!(
        "Estimator options and their defaults (an option the estimator does not read, \
         or any estimator option with --illuminant, --illuminant-xyz or --cct, is an error):\n\n{}",
        estimator_table()
    )
}

/// Saturation level used for display-referred inputs by `--clip auto`: a
/// channel that decoded from 255/255 (or within half a code of it).
const DISPLAY_CLIP: f32 = 1.0 - 0.5 / 255.0;

#[derive(Debug, Args)]
#[command(group(ArgGroup::new("white").args(["estimator", "illuminant", "illuminant_xyz", "cct"])))]
#[command(after_long_help = long_help())]
pub struct BalanceArgs {
    /// Input image (OpenEXR, Radiance .hdr, PNG, JPEG).
    pub input: PathBuf,
    /// Output image: `.exr` linear (f32), `.png` sRGB-encoded, `.hdr` RGBE.
    pub output: PathBuf,
    /// Illuminant estimator (default shades-of-grey, p = 6).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(ESTIMATORS))]
    pub estimator: Option<String>,
    /// The illuminant as a chromaticity `x,y` instead of an estimate.
    #[arg(long, value_name = "X,Y")]
    pub illuminant: Option<String>,
    /// The illuminant as tristimulus `X,Y,Z` (any luminance).
    #[arg(long, value_name = "X,Y,Z")]
    pub illuminant_xyz: Option<String>,
    /// The illuminant as a colour temperature in K (Planckian below 4000 K,
    /// daylight above).
    #[arg(long, value_name = "K")]
    pub cct: Option<f64>,
    /// Minkowski norm p (shades-of-grey, general-grey-world, grey-edge, grey-edge-2).
    #[arg(long, help_heading = "Estimator options")]
    pub p: Option<f64>,
    /// Gaussian σ in pixels (general-grey-world, grey-edge, grey-edge-2).
    #[arg(long, help_heading = "Estimator options")]
    pub sigma: Option<f64>,
    /// Percentile of white-patch, %.
    #[arg(long, help_heading = "Estimator options")]
    pub percentile: Option<f64>,
    /// Filter a frame of K×K box means instead of the full frame, K = 1, 2,
    /// 4 or 8 (general-grey-world, grey-edge, grey-edge-2; σ is then in
    /// downsampled pixels) [default: 1].
    #[arg(long, value_name = "K", help_heading = "Estimator options")]
    pub downsample: Option<u32>,
    /// Exclude pixels with a channel at or above this level: a number,
    /// `none`, or `auto` (1 − 0.5/255 for display-referred inputs, none for
    /// HDR) [default: auto; estimators only].
    #[arg(long, help_heading = "Estimator options")]
    pub clip: Option<String>,
    /// Chromatic adaptation transform (cat16, bradford, cat02, von-kries,
    /// sharp, fairchild, xyz-scaling).
    #[arg(long, default_value = "cat16")]
    pub cat: String,
    /// Target white: d65, d50, e, x,y or a temperature in K.
    #[arg(long, default_value = "d65")]
    pub target: String,
    /// Degree of adaptation in [0, 1], or `auto` (CIECAM02 from the image's
    /// log-average luminance in cd/m²).
    #[arg(long, default_value = "1")]
    pub degree: String,
    /// Surround for `--degree auto` (only): average (F = 1), dim (0.9),
    /// dark (0.8) [default: average].
    #[arg(long)]
    pub surround: Option<String>,
    /// Two-step adaptation through illuminant E (invertible for any D)
    /// instead of the one-step CIECAM02 form.
    #[arg(long)]
    pub two_step: bool,
    /// Print the estimate (xy, CCT, XYZ) and the matrix to stdout.
    #[arg(long)]
    pub print: bool,
    /// Write EXR as f16 instead of f32 (`.exr` outputs only).
    #[arg(long)]
    pub half: bool,
    /// Refuse input images that declare more pixels than this.
    #[arg(long, default_value_t = DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// Run the estimate, the log-average of `--degree auto` and the
    /// correction matrix's application on the GPU (wgpu; Mesa lavapipe
    /// where there is no GPU): every estimator and option, the same output
    /// to within 1e-5 relative of each value (the estimate agrees to about
    /// 1e-7; the matrix is made on the CPU).
    #[arg(long)]
    pub gpu: bool,
}

fn parse_surround(s: &str) -> anyhow::Result<Surround> {
    Ok(match s {
        "average" => Surround::Average,
        "dim" => Surround::Dim,
        "dark" => Surround::Dark,
        _ => anyhow::bail!("--surround '{s}': use average, dim or dark"),
    })
}

fn parse_degree(s: &str, surround: Surround) -> anyhow::Result<Degree> {
    if s == "auto" {
        return Ok(Degree::Auto(surround));
    }
    match s.parse::<f64>() {
        Ok(d) if (0.0..=1.0).contains(&d) => Ok(Degree::Fixed(d)),
        _ => anyhow::bail!("--degree '{s}': use a number in [0, 1] or auto"),
    }
}

/// The option given that this command line would not read, as the line
/// that refuses it: an estimator option its estimator does not have, an
/// estimator option with an explicit illuminant (no estimator runs), a
/// surround without `--degree auto`, f16 for an output that is not EXR.
fn inapplicable(args: &BalanceArgs) -> Option<String> {
    let given = [
        ("p", args.p.is_some()),
        ("sigma", args.sigma.is_some()),
        ("percentile", args.percentile.is_some()),
        ("downsample", args.downsample.is_some()),
        ("clip", args.clip.is_some()),
    ];
    let explicit = [
        ("illuminant", args.illuminant.is_some()),
        ("illuminant-xyz", args.illuminant_xyz.is_some()),
        ("cct", args.cct.is_some()),
    ]
    .into_iter()
    .find(|g| g.1)
    .map(|g| g.0);
    if let Some(white) = explicit {
        if let Some((flag, _)) = given.iter().find(|g| g.1) {
            return Some(format!(
                "--{flag} does not apply with --{white}: the illuminant is given, no estimator runs"
            ));
        }
    }
    let name = args.estimator.as_deref().unwrap_or(DEFAULT_ESTIMATOR);
    for (flag, readers) in ESTIMATOR_OPTIONS {
        let is_given = given.iter().any(|g| g.0 == *flag && g.1);
        if is_given && !readers.iter().any(|(n, _)| *n == name) {
            let names: Vec<&str> = readers.iter().map(|r| r.0).collect();
            let default = if args.estimator.is_none() {
                " (the default)"
            } else {
                ""
            };
            return Some(format!(
                "--{flag} does not apply to --estimator {name}{default} (it is read by: {})",
                names.join(", ")
            ));
        }
    }
    if args.surround.is_some() && args.degree != "auto" {
        return Some(format!(
            "--surround does not apply to --degree {}: only --degree auto reads it",
            args.degree
        ));
    }
    if args.half && !has_extension(&args.output, "exr") {
        return Some(format!(
            "--half does not apply to {}: only EXR outputs are written as f16",
            args.output.display()
        ));
    }
    None
}

pub fn run(args: &BalanceArgs) -> anyhow::Result<ExitCode> {
    if let Some(msg) = inapplicable(args) {
        return Ok(refuse(msg));
    }
    let cat: Cat = args
        .cat
        .parse()
        .map_err(|e| anyhow::anyhow!("--cat: {e}"))?;
    let target: Target = args
        .target
        .parse()
        .map_err(|e| anyhow::anyhow!("--target {e}"))?;
    let target_xyz = target.xyz()?;
    let degree = parse_degree(
        &args.degree,
        parse_surround(args.surround.as_deref().unwrap_or("average"))?,
    )?;
    let explicit = if let Some(s) = &args.illuminant {
        let v = parse_list::<2>(s)
            .ok_or_else(|| anyhow::anyhow!("--illuminant '{s}': use x,y (two numbers)"))?;
        Some(
            Estimate::from_xy(Xy::new(v[0], v[1]))
                .map_err(|e| anyhow::anyhow!("--illuminant '{s}': {e}"))?,
        )
    } else if let Some(s) = &args.illuminant_xyz {
        let v = parse_list::<3>(s)
            .ok_or_else(|| anyhow::anyhow!("--illuminant-xyz '{s}': use X,Y,Z (three numbers)"))?;
        Some(Estimate::from_xyz(v).map_err(|e| anyhow::anyhow!("--illuminant-xyz '{s}': {e}"))?)
    } else if let Some(k) = args.cct {
        Some(Estimate::from_cct(k).map_err(|e| anyhow::anyhow!("--cct {k}: {e}"))?)
    } else {
        None
    };
    let estimator = Estimator::from_name(
        args.estimator.as_deref().unwrap_or(DEFAULT_ESTIMATOR),
        args.p,
        args.sigma,
        args.percentile,
    )?;

    let opts = ReadOptions {
        max_pixels: args.max_pixels,
        ..ReadOptions::default()
    };
    eyelight_hdr::check_output(&args.output)?;
    let mut img = read_image(&args.input, &opts)?;
    let shown = args.input.display();
    let clip = match args.clip.as_deref().unwrap_or("auto") {
        "auto" if img.calibration == Calibration::Display => DISPLAY_CLIP,
        "auto" | "none" => f32::INFINITY,
        v => match v.parse::<f32>() {
            Ok(c) if c > 0.0 => c,
            _ => anyhow::bail!("--clip '{v}': use a positive number, auto or none"),
        },
    };

    let opts = EstimateOptions {
        clip,
        downsample: args.downsample.unwrap_or(1),
    };
    if let Err(e) = check_downsample(opts.downsample) {
        anyhow::bail!("--downsample {}: {e}", opts.downsample);
    }
    let mut gpu = match args.gpu {
        true => {
            let ctx = eyelight_gpu_visual::GpuContext::new()?;
            let still =
                eyelight_gpu_visual::StillBalance::new(&ctx, img.width, img.height, &img.pixels)
                    .with_context(|| format!("{shown}: --gpu"))?;
            Some((ctx, still))
        }
        false => None,
    };
    let (est, how) = match explicit {
        Some(e) => (e, "given".to_string()),
        None => {
            let e = match &mut gpu {
                Some((ctx, still)) => still.estimate(ctx, &estimator, &opts)?,
                None => {
                    let view =
                        ImageView::new(img.width as usize, img.height as usize, &img.pixels)?;
                    estimate(&view, &estimator, &opts, &mut Scratch::default())?
                }
            };
            let down = match opts.downsample {
                1 => String::new(),
                k => format!(", on {k}×{k} box means"),
            };
            (
                e,
                format!("{} ({}{down})", estimator.name(), estimator.describe()),
            )
        }
    };
    let la = match (&degree, &gpu) {
        (Degree::Auto(_), Some((ctx, still))) => {
            still.log_average(ctx, StatsOptions::default().delta)?
        }
        (Degree::Auto(_), None) => {
            luminance_stats(&img.pixels, StatsOptions::default()).log_average
        }
        _ => f64::NAN,
    };
    if matches!(degree, Degree::Auto(_)) && img.calibration != Calibration::Absolute {
        eprintln!(
            "warning: {shown}: image is not calibrated in cd/m²; --degree auto takes its values as cd/m²"
        );
    }
    let d = degree.resolve(la);
    let adaptation = ChromaticAdaptation {
        cat,
        degree: d,
        mode: if args.two_step {
            AdaptationMode::TwoStep
        } else {
            AdaptationMode::OneStep
        },
    };
    let corr = correction(&est, target_xyz, &adaptation);
    if let Some(reason) = corr.fallback {
        eprintln!(
            "warning: {shown}: {reason}; the image is written unchanged (identity correction)"
        );
    }
    if args.print {
        let mut out = std::io::stdout().lock();
        let cct = xy_to_cct_mccamy(est.xy)
            .map(|t| format!("{t:.0} K"))
            .unwrap_or_else(|| "undefined".into());
        writeln!(out, "estimate: {how}")?;
        if est.total > 0 {
            writeln!(out, "pixels used: {} of {}", est.used, est.total)?;
        }
        writeln!(out, "white xy: {:.6} {:.6}", est.xy.x, est.xy.y)?;
        writeln!(out, "white CCT (McCamy): {cct}")?;
        writeln!(
            out,
            "white XYZ: {:.6} {:.6} {:.6}",
            est.xyz[0], est.xyz[1], est.xyz[2]
        )?;
        let txy = target.xy()?;
        writeln!(out, "target: {} xy {:.6} {:.6}", args.target, txy.x, txy.y)?;
        writeln!(
            out,
            "adaptation: {}, {}, D = {d:.6}{}",
            cat,
            if args.two_step {
                "two-step"
            } else {
                "one-step"
            },
            if matches!(degree, Degree::Auto(_)) {
                format!(" (auto, L_A = {la:.4e} cd/m²)")
            } else {
                String::new()
            }
        )?;
        if let Some(reason) = corr.fallback {
            writeln!(out, "fallback: {reason}")?;
        }
        writeln!(out, "matrix (linear Rec.709 D65 → linear Rec.709 D65):")?;
        for r in corr.matrix.0 {
            writeln!(out, "  {:>12.8} {:>12.8} {:>12.8}", r[0], r[1], r[2])?;
        }
    }
    match &gpu {
        Some((ctx, still)) => img.pixels = still.apply(ctx, &corr.matrix_f32)?,
        None => apply(&corr.matrix_f32, &mut img.pixels),
    }
    let wopts = WriteOptions {
        exr: if args.half {
            ExrPrecision::Half
        } else {
            ExrPrecision::Float
        },
        png: PngDepth::Eight,
    };
    write_image(&args.output, &img, wopts)?;
    Ok(ExitCode::SUCCESS)
}
