//! `eyelight info`: what a file holds and how its luminance is distributed.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde_json::json;

use eyelight_color::Cat;
use eyelight_hdr::{
    luminance_stats, read_image, Calibration, HdrImage, LuminanceStats, ReadOptions, StatsOptions,
    WhiteHandling, DEFAULT_MAX_PIXELS,
};

/// Percentiles reported by `info`.
const PERCENTILES: [f64; 7] = [1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0];

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Image files (OpenEXR, Radiance .hdr, PNG, JPEG; told apart by content).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// One JSON object per file and line (JSON Lines) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Refuse images that declare more pixels than this.
    #[arg(long, default_value_t = DEFAULT_MAX_PIXELS)]
    pub max_pixels: u64,
    /// How a non-D65 file white reaches the working space: `colorimetric`
    /// (same XYZ) or a chromatic adaptation transform (bradford, cat16, …).
    #[arg(long, default_value = "colorimetric")]
    pub white: String,
    /// δ of the log-average exp(mean(ln(δ + L))).
    #[arg(long, default_value_t = eyelight_hdr::stats::DEFAULT_DELTA)]
    pub delta: f64,
}

/// Parse `--white`.
pub fn parse_white(s: &str) -> anyhow::Result<WhiteHandling> {
    if s.eq_ignore_ascii_case("colorimetric") {
        return Ok(WhiteHandling::Colorimetric);
    }
    let cat: Cat = s
        .parse()
        .map_err(|e| anyhow::anyhow!("--white: {e} (use colorimetric or a CAT name)"))?;
    Ok(WhiteHandling::Adapt(cat))
}

pub fn run(args: &InfoArgs) -> anyhow::Result<ExitCode> {
    let opts = ReadOptions {
        max_pixels: args.max_pixels,
        white: parse_white(&args.white)?,
    };
    let stats_opts = StatsOptions::with_delta(args.delta);
    let mut failed = 0usize;
    let stdout = std::io::stdout();
    for path in &args.files {
        let shown = path.display().to_string();
        match read_image(path, &opts) {
            Ok(img) => {
                let stats = luminance_stats(&img.pixels, stats_opts);
                let mut out = stdout.lock();
                if args.json {
                    writeln!(out, "{}", to_json(&shown, &img, &stats))?;
                } else {
                    write!(out, "{}", to_text(&shown, &img, &stats))?;
                }
            }
            Err(e) => {
                failed += 1;
                if args.json {
                    let line = json!({"file": shown, "ok": false, "error": e.to_string()});
                    writeln!(stdout.lock(), "{line}")?;
                }
                eprintln!("error: {e}");
            }
        }
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn calibration_name(c: Calibration) -> &'static str {
    match c {
        Calibration::Absolute => "absolute (cd/m²)",
        Calibration::Relative => "relative",
        Calibration::Display => "display-referred",
    }
}

fn fmt_bytes(n: u64) -> String {
    if n >= 1 << 20 {
        format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
    } else if n >= 1 << 10 {
        format!("{:.1} KiB", n as f64 / 1024.0)
    } else {
        format!("{n} B")
    }
}

/// The text report of one file.
pub fn to_text(file: &str, img: &HdrImage, s: &LuminanceStats) -> String {
    let src = &img.source;
    let pct: Vec<String> = PERCENTILES
        .iter()
        .map(|&p| format!("p{p}={:.4e}", s.percentile(p)))
        .collect();
    format!(
        "{file}\n  {}×{} {}, {} {} {}, {}, {}\n  colour: {}; calibration: {}; alpha: {}\n  \
         luminance: min {:.4e}, max {:.4e}, log-average {:.4e} (δ = {:e})\n  \
         percentiles: {}\n  dynamic range: {:.2} stops (p1-p99: {:.2} stops)\n  \
         pixels: {} finite of {}; NaN {}, Inf {}, negative {}, denormal {}, zero {}, out of gamut {}\n",
        img.width,
        img.height,
        src.format,
        src.channels,
        src.sample_type,
        src.compression,
        src.layout,
        fmt_bytes(src.file_bytes),
        src.color_space,
        calibration_name(img.calibration),
        if img.alpha.is_some() { "yes" } else { "no" },
        s.min,
        s.max,
        s.log_average,
        s.delta,
        pct.join(" "),
        s.dynamic_range_stops(),
        s.robust_range_stops(),
        s.finite,
        s.pixels,
        s.nan,
        s.inf,
        s.negative,
        s.denormal,
        s.zero,
        s.out_of_gamut,
    )
}

/// The JSON object of one file (schema in docs/commands/info.md).
pub fn to_json(file: &str, img: &HdrImage, s: &LuminanceStats) -> serde_json::Value {
    let src = &img.source;
    let mut lum = serde_json::Map::new();
    lum.insert("min".into(), json!(s.min));
    lum.insert("max".into(), json!(s.max));
    lum.insert("min_positive".into(), json!(s.min_positive));
    lum.insert("log_average".into(), json!(s.log_average));
    lum.insert("delta".into(), json!(s.delta));
    for p in PERCENTILES {
        lum.insert(format!("p{p}"), json!(s.percentile(p)));
    }
    lum.insert("dynamic_range_stops".into(), json!(s.dynamic_range_stops()));
    lum.insert("robust_range_stops".into(), json!(s.robust_range_stops()));
    json!({
        "file": file,
        "ok": true,
        "width": img.width,
        "height": img.height,
        "format": src.format,
        "channels": src.channels,
        "sample_type": src.sample_type,
        "compression": src.compression,
        "layout": src.layout,
        "color_space": src.color_space,
        "calibration": match img.calibration {
            Calibration::Absolute => "absolute",
            Calibration::Relative => "relative",
            Calibration::Display => "display",
        },
        "alpha": img.alpha.is_some(),
        "file_bytes": src.file_bytes,
        "luminance": lum,
        "counts": {
            "pixels": s.pixels,
            "finite": s.finite,
            "nan": s.nan,
            "inf": s.inf,
            "negative": s.negative,
            "denormal": s.denormal,
            "zero": s.zero,
            "out_of_gamut": s.out_of_gamut,
        },
    })
}
