//! Command-line interface: one module per subcommand.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod adapt;
pub mod balance;
pub mod compare;
pub mod info;
pub mod merge;
pub mod reference;
pub mod render;
pub mod run;
pub mod scenes;
pub mod sequence;
pub mod sweep;
pub mod sweep_shard;
pub mod tonemap;
pub mod view;

/// eyelight: HDR frames as a human eye would see them.
#[derive(Debug, Parser)]
#[command(
    name = "eyelight",
    version,
    about,
    after_help = "With no arguments, eyelight runs the default walkthrough (eyelight run)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print format, colour space and luminance statistics of image files.
    Info(info::InfoArgs),
    /// Tone map an HDR image to a display image (.exr linear, .png sRGB).
    Tonemap(Box<tonemap::TonemapArgs>),
    /// Measure the difference of two images (PSNR, max and mean abs).
    Compare(compare::CompareArgs),
    /// Estimate the illuminant and white-balance an image (.exr linear, .png sRGB).
    Balance(Box<balance::BalanceArgs>),
    /// Simulate a temporal adaptation model under luminance steps (state.csv, adaptation.png).
    Adapt(adapt::AdaptArgs),
    /// Run an HDR image sequence through adaptation, white balance and tone mapping.
    Sequence(Box<sequence::SequenceArgs>),
    /// Render one frame of a glTF scene to a linear EXR in cd/m² (GPU).
    Render(render::RenderArgs),
    /// Render the CPU path tracer's reference of one frame (cd/m²) with its noise.
    Reference(Box<reference::ReferenceArgs>),
    /// Join partial references (reference --samples A..B) into the frame of one run, bit for bit.
    Merge(merge::MergeArgs),
    /// LPV configurations against the path tracer: speed against error (sweep.csv, sweep.png, sweep.md) (GPU).
    Sweep(Box<sweep::SweepArgs>),
    /// Run a scripted walkthrough: frames, stats.csv, contact sheet, adaptation plot, APNG preview; snapshot and resume (GPU).
    Run(Box<run::RunArgs>),
    /// Walk through a scenario in a window (keys, mouse, HUD); record the walk as a scenario (GPU, X11).
    View(Box<view::ViewArgs>),
    /// Write the procedural scenes as glTF to assets/scenes (or --check them).
    Scenes(scenes::ScenesArgs),
}

/// The line `eyelight` prints for an error that ends a command, without the
/// `error: ` prefix: the error's context layers, outermost first, then its
/// cause, joined by `": "` — each once.
///
/// The rule every error type of the workspace follows: **an error's message
/// is whole** — it includes its cause's text — **and the error returns no
/// `source()`** (thiserror: no field named `source`, no `#[source]`, no
/// `#[from]` outside `#[error(transparent)]`). What a caller was doing is
/// added with anyhow's `.context(...)`, a layer whose message says only
/// that. This printer walks the chain once (what anyhow's `{:#}` does), and
/// skips a layer whose text the line already ends with: a dependency's error
/// that both shows and returns its cause (`image::ImageError::Decoding`
/// does) is not printed twice. Line breaks inside a message become `"; "`,
/// so the error is one line. `tests/cli_errors.rs` checks every command's bad
/// inputs against this; docs/reliability.md lists what it covers.
pub fn error_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for layer in e.chain() {
        let text = one_line(&layer.to_string());
        if text.is_empty() || line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// A usage error of clap (an unknown option, a bad value, a missing
/// argument) as one line, like every other error of `eyelight`: clap's
/// message (`error: invalid value 'x' for '--op <OP>'`) with its possible
/// values and tips on the same line; what follows (the usage, "For more
/// information, try '--help'") is left out: `--help` gives it.
pub fn usage_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let kept: Vec<&str> = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect();
    kept.join(" ")
}

/// `s` on one line: trimmed, inner line breaks replaced by `"; "`.
fn one_line(s: &str) -> String {
    s.split(['\n', '\r'])
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Run a parsed command line; the exit code says whether every input worked.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Tonemap(args) => tonemap::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Balance(args) => balance::run(&args),
        Command::Adapt(args) => adapt::run(&args),
        Command::Sequence(args) => sequence::run(&args),
        Command::Scenes(args) => scenes::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Reference(args) => reference::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::View(args) => view::run(&args),
    }
}
