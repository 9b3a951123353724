//! `eyelight adapt --stimulus "0:100,30:0.01,1800:0.01" --model ledda --hz 60 --out DIR`:
//! a temporal adaptation model under a piecewise-constant luminance, without
//! images.
//!
//! Writes (atomically) `DIR/state.csv`, one row per recorded tick:
//!
//! | column | meaning |
//! |---|---|
//! | `time_s` | tick time, s (`tick·step`, step = round(10⁹/hz) ns, printed exactly) |
//! | `stimulus_cd_m2` | the luminance of the schedule at that time (a uniform D65 field) |
//! | `cone_cd_m2` | cone adaptation luminance (what the tone mapper reads) |
//! | `rod_scotopic_cd_m2` | rod adaptation luminance, scotopic cd/m² |
//! | `bleach_cone`, `bleach_rod` | unbleached pigment fraction (the model's own, or the steady state at the adaptation) |
//! | `exposure_ev100` | the exposure the state asks for, `log2(8·cone)` (the engine model's state) |
//! | `threshold_cd_m2` | detection threshold of a white test, cd/m² (min of the two branches) |
//! | `threshold_cone_cd_m2`, `threshold_rod_cd_m2` | its cone and rod branches |
//!
//! and `DIR/adaptation.png` with `DIR/adaptation.svg`: luminance on a log
//! axis against time (stimulus, cone and rod adaptation, threshold).
//!
//! Bounds: the run may have at most [`MAX_TICKS`] ticks and `state.csv` at
//! most [`MAX_ROWS`] rows (about 130 bytes each); a longer run is refused
//! with one line saying which `--every` (or `--hz`) fits. The samples are
//! streamed into the CSV text and only the ≤ 4000 the plot draws are kept,
//! so memory is bounded by the CSV.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use eyelight_adapt::simulate::{recorded_ticks, HZ_RANGE};
use eyelight_adapt::{simulate_each, step_ns, ModelKind, Sample, Schedule, MODELS};

/// The adaptation plot of recorded samples (`crate::plot::samples_plot`).
pub use crate::plot::samples_plot;
use crate::plot::Plot;

#[derive(Debug, Args)]
pub struct AdaptArgs {
    /// Luminance steps TIME:LUMINANCE (seconds:cd/m²), comma-separated, the
    /// first at 0, piecewise constant; the last time is the end.
    #[arg(long, allow_hyphen_values = true)]
    pub stimulus: String,
    /// Adaptation model.
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(MODELS))]
    pub model: String,
    /// Ticks per second of the fixed-timestep simulation.
    #[arg(long, default_value_t = 60.0)]
    pub hz: f64,
    /// Output directory (created if missing) for state.csv and adaptation.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Write every N-th tick to state.csv (the last tick always).
    #[arg(long, default_value_t = 1)]
    pub every: u64,
    /// Simulate until this time, s, instead of the last stimulus time.
    #[arg(long)]
    pub duration: Option<f64>,
}

/// The most ticks one run may simulate (about a minute on one core).
pub const MAX_TICKS: u64 = 1_000_000_000;

/// The most rows `state.csv` may have (about 130 MB).
pub const MAX_ROWS: u64 = 1_000_000;

/// Points of the plot's lines: the recorded samples are thinned to about this.
const PLOT_POINTS: u64 = 4000;

/// The header of `state.csv` (module doc).
pub const STATE_CSV_HEADER: &str = "time_s,stimulus_cd_m2,cone_cd_m2,rod_scotopic_cd_m2,bleach_cone,bleach_rod,exposure_ev100,threshold_cd_m2,threshold_cone_cd_m2,threshold_rod_cd_m2";

/// One `state.csv` row (no newline): the time printed exactly from integer
/// nanoseconds, then the stimulus and the readout.
pub fn state_csv_row(sample: &Sample) -> String {
    let r = &sample.readout;
    format!(
        "{}.{:09},{:e},{:.9e},{:.9e},{:.9e},{:.9e},{:.6},{:.6e},{:.6e},{:.6e}",
        sample.t_ns / 1_000_000_000,
        sample.t_ns % 1_000_000_000,
        sample.stimulus,
        r.cone,
        r.rod,
        r.bleach_cone,
        r.bleach_rod,
        r.exposure,
        r.threshold,
        r.threshold_cone,
        r.threshold_rod
    )
}

/// The plot of a run: log10 luminance against time (minutes beyond 10 min).
pub fn adaptation_plot(model: &str, schedule: &Schedule, samples: &[Sample]) -> Plot {
    let end = samples.last().map_or(0, |s| s.t_ns);
    // The stimulus as exact steps.
    let mut stim = Vec::new();
    let steps = schedule.steps();
    for (i, &(t, l)) in steps.iter().enumerate() {
        let next = steps.get(i + 1).map_or(end, |s| s.0).min(end);
        if t > end {
            break;
        }
        stim.push((t, l));
        stim.push((next, l));
    }
    if steps.last().is_some_and(|s| s.0 < end) {
        stim.push((end, steps[steps.len() - 1].1));
    }
    samples_plot(&format!("eyelight adapt --model {model}"), &stim, samples)
}

fn write(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    eyelight_hdr::write_atomic(path, bytes)?;
    Ok(())
}

pub fn run(args: &AdaptArgs) -> anyhow::Result<ExitCode> {
    let schedule =
        Schedule::parse(&args.stimulus).map_err(|e| anyhow::anyhow!("--stimulus: {e}"))?;
    let kind: ModelKind = args.model.parse()?;
    let step = step_ns(args.hz).with_context(|| {
        format!(
            "--hz {}: must be a number of ticks per second in [{:e}, {:e}]",
            args.hz, HZ_RANGE.0, HZ_RANGE.1
        )
    })?;
    let end = match args.duration {
        None => None,
        Some(d) if d.is_finite() && d > 0.0 && d <= eyelight_adapt::schedule::MAX_SECONDS => {
            Some((d * 1e9).round() as u64)
        }
        Some(d) => anyhow::bail!("--duration {d}: must be a number of seconds in (0, 1e7]"),
    };
    if end.unwrap_or(schedule.end_ns()) == 0 {
        anyhow::bail!(
            "--stimulus: it ends at its last time, 0 s; add an end (e.g. 0:100,60:100) or give --duration"
        );
    }
    if args.every == 0 {
        anyhow::bail!("--every 0: must be at least 1");
    }
    let end_ns = end.unwrap_or(schedule.end_ns());
    let ticks = end_ns / step;
    if ticks > MAX_TICKS {
        anyhow::bail!(
            "--hz {}: a run of {} s has {ticks} ticks, more than {MAX_TICKS}; lower --hz or shorten the run",
            args.hz,
            end_ns as f64 * 1e-9
        );
    }
    let rows = recorded_ticks(end_ns, step, args.every);
    if rows > MAX_ROWS {
        anyhow::bail!(
            "--every {}: a run of {} s at --hz {} gives {rows} rows of state.csv, more than {MAX_ROWS}; use --every {} or more",
            args.every,
            end_ns as f64 * 1e-9,
            args.hz,
            ticks.div_ceil(MAX_ROWS - 2)
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the directory", args.out.display()))?;
    let stride = rows.div_ceil(PLOT_POINTS).max(1);
    let mut text = format!("{STATE_CSV_HEADER}\n");
    let mut picked = Vec::new();
    let mut last = None;
    let mut n = 0u64;
    simulate_each(kind, &schedule, step, args.every, end, |sample| {
        let _ = writeln!(text, "{}", state_csv_row(&sample));
        if n.is_multiple_of(stride) {
            picked.push(sample);
        }
        last = Some(sample);
        n += 1;
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|e| match e {});
    if let Some(l) = last.filter(|l| picked.last() != Some(l)) {
        picked.push(l);
    }
    let csv = args.out.join("state.csv");
    write(&csv, text.as_bytes())?;
    let png = args.out.join("adaptation.png");
    adaptation_plot(kind.name(), &schedule, &picked).write_png(&png)?;
    println!("{}: {n} rows; {}", csv.display(), png.display());
    Ok(ExitCode::SUCCESS)
}
