//! `eyelight merge OUT.exr PART... [--indirect FILE] [--variance FILE]`
//! (or `eyelight merge --partial OUT.part PART...`):
//! joins partial reference renders (`eyelight reference … --samples A..B`)
//! into the frame one run of all the samples gives, byte for byte: each
//! part holds exact integer sums ([`eyelight_reference::accum`]), which add
//! in any order. The parts, in any order, must be of one frame (scene
//! digest, frame, size, bounces, emitters, seed, jitter, spp, eyelight
//! version) and cover `0..spp` without a gap or an overlap; with
//! `--partial`, any contiguous range, written as one partial render (a step
//! of a tree of merges: 64 parts as 8 merges of 8, then one of 8).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use clap::Args;

use crate::cli::reference::write_frames;
use crate::partial::{read, read_header, Header};
use eyelight_reference::Accumulation;

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The output: .exr (linear Rec.709, cd/m²) or .hdr.
    pub out: PathBuf,
    /// The partial renders, in any order.
    #[arg(required = true, num_args = 1..)]
    pub parts: Vec<PathBuf>,
    /// Also write the indirect term alone here.
    #[arg(long, value_name = "FILE")]
    pub indirect: Option<PathBuf>,
    /// Also write the variance of each pixel's mean, (cd/m²)², here.
    #[arg(long, value_name = "FILE")]
    pub variance: Option<PathBuf>,
    /// Write OUT as a partial render of the samples the parts hold (a
    /// contiguous range, not necessarily all): one step of a tree of merges.
    #[arg(long, conflicts_with_all = ["indirect", "variance"])]
    pub partial: bool,
}

/// The parts at `paths` joined, with the first part's header (its range
/// widened to the parts'). Refused, in one line, when a part cannot be read,
/// is of another frame, overlaps another, or the parts leave a gap — within
/// `0..spp` when `whole`, else between their first and last sample.
pub fn merge_parts(paths: &[PathBuf], whole: bool) -> anyhow::Result<(Header, Accumulation)> {
    // Every header (and file length) first; the sums, one part at a time,
    // once the parts are known to fit together.
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        parts.push((p, read_header(p)?));
    }
    let Some((p0, h0)) = parts.first() else {
        bail!("no partial render to merge");
    };
    let (p0, h0) = ((*p0).clone(), h0.clone());
    for (p, h) in &parts[1..] {
        if let Some((what, mine, theirs)) = h0.difference(h) {
            bail!(
                "{}: another render than {}: its {what} is {theirs}, not {mine}",
                p.display(),
                p0.display()
            );
        }
    }
    parts.sort_by_key(|(_, h)| (h.first, h.end));
    let start = if whole { 0 } else { parts[0].1.first };
    let mut next = start;
    for (i, (p, h)) in parts.iter().enumerate() {
        if h.first < next {
            let (q, g) = &parts[i - 1];
            bail!(
                "{}: samples {}..{} overlap {}'s {}..{}",
                p.display(),
                h.first,
                h.end,
                q.display(),
                g.first,
                g.end
            );
        }
        if h.first > next {
            bail!(
                "samples {next}..{} of {} are missing: no part holds them (the parts start at {})",
                h.first,
                h0.spp,
                p.display()
            );
        }
        next = h.end;
    }
    if whole && next < h0.spp {
        bail!(
            "samples {next}..{} of {} are missing: no part holds them",
            h0.spp,
            h0.spp
        );
    }
    let mut acc: Option<Accumulation> = None;
    for (p, h) in parts {
        let (again, a) = read(p)?;
        if again != h {
            bail!("{}: changed while being merged", p.display());
        }
        match &mut acc {
            None => acc = Some(a),
            Some(acc) => acc
                .absorb(&a)
                .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?,
        }
    }
    let Some(acc) = acc else {
        bail!("no partial render to merge");
    };
    let header = Header {
        first: start,
        end: next,
        ..h0
    };
    Ok((header, acc))
}

pub fn run(args: &MergeArgs) -> anyhow::Result<ExitCode> {
    // Every output's folder before the parts are read.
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
    let (h, acc) = merge_parts(&args.parts, !args.partial)?;
    let (w, hgt) = (acc.width(), acc.height());
    if args.partial {
        eyelight_hdr::write_atomic(&args.out, &crate::partial::encode(&h, &acc))?;
        println!(
            "{}: {w}×{hgt}, {}, samples {}..{} of {} from {} part(s); wrote {} (a partial render)",
            h.input,
            h.frame,
            h.first,
            h.end,
            h.spp,
            args.parts.len(),
            args.out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let outputs = write_frames(
        &acc,
        (w, hgt),
        &args.out,
        args.indirect.as_deref(),
        args.variance.as_deref(),
    )?;
    let noise = acc.noise();
    println!(
        "{}: {w}×{hgt}, {}, {} spp from {} part(s); mean {:.4} cd/m², its relative standard error {:.2e}, \
         median pixel relative standard error {:.3}; wrote {}",
        h.input,
        h.frame,
        acc.samples(),
        args.parts.len(),
        noise.mean_luminance,
        noise.frame_relative_error,
        noise.median_pixel_relative_error,
        outputs.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
