//! Contract: work split over processes joins to the bytes of one process.
//!
//! - `eyelight reference … --samples A..B` parts of one frame, merged by
//!   `eyelight merge` in any order, give the very bytes of the frame, its
//!   indirect term and its variance that one `eyelight reference` run of all
//!   the samples writes; a gap, an overlap or a part of another render
//!   (another seed) is refused in one line and nothing is written; a tree
//!   of merges (`merge --partial` of two parts, then the whole) gives the
//!   same bytes.
//! - `eyelight sweep … --shard I/N` shards of a scenario sweep (2
//!   configurations × 2 ticks over 3 shards, so a shard holds items of
//!   several configurations and ticks and one shard none of one of them),
//!   merged by `eyelight sweep --merge`, give the bytes of sweep.csv,
//!   sweep.md and sweep.png of the unsharded run. Both runs read their
//!   times from the sweep's fixed clock (the wall clock differs between any
//!   two runs, sharded or not); every other number is measured. A missing
//!   shard is refused.

mod common;

use std::path::{Path, PathBuf};

use clap::Parser;
use eyelight::cli::sweep::{run_with, Clock};
use eyelight::cli::{Cli, Command};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn reference(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "reference",
        "assets/scenes/cornell.gltf",
        s(out),
        "--size",
        "16x12",
        "--spp",
        "8",
        "--bounces",
        "full",
    ];
    args.extend_from_slice(extra);
    common::eyelight(&args)
}

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn refused(o: &std::process::Output, cause: &str) {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.starts_with("error: ") && err.contains(cause), "{err}");
}

#[test]
fn reference_parts_in_any_order_merge_to_the_bytes_of_one_run() {
    let t = |n: &str| common::tmp("shards", n);
    let (full, ind, var) = (t("full.exr"), t("full-ind.exr"), t("full-var.exr"));
    ok(&reference(
        &full,
        &["--indirect", s(&ind), "--variance", s(&var)],
    ));
    let part = |a: &str, name: &str, extra: &[&str]| {
        let p = t(name);
        let mut args = vec!["--samples", a];
        args.extend_from_slice(extra);
        ok(&reference(&p, &args));
        p
    };
    let p58 = part("5..8", "p58.part", &[]);
    let p02 = part("0..2", "p02.part", &[]);
    let p25 = part("2..5", "p25.part", &[]);
    let (m, mind, mvar) = (t("merged.exr"), t("merged-ind.exr"), t("merged-var.exr"));
    ok(&common::eyelight(&[
        "merge",
        s(&m),
        s(&p58),
        s(&p02),
        s(&p25),
        "--indirect",
        s(&mind),
        "--variance",
        s(&mvar),
    ]));
    // A tree of merges: 2..5 and 0..2 into one part, then with 5..8.
    let (p05m, tree) = (t("p05m.part"), t("tree.exr"));
    ok(&common::eyelight(&[
        "merge",
        "--partial",
        s(&p05m),
        s(&p25),
        s(&p02),
    ]));
    ok(&common::eyelight(&["merge", s(&tree), s(&p58), s(&p05m)]));
    for (a, b) in [(&full, &m), (&ind, &mind), (&var, &mvar), (&full, &tree)] {
        let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        assert!(x == y, "{} and {} differ", a.display(), b.display());
    }
    // The frame is lit and its variance non-zero: the bytes compared are a
    // render, not an empty frame.
    let img = eyelight_hdr::read_image(&m, &Default::default()).unwrap();
    assert!(img.pixels.iter().flatten().any(|&v| v > 0.0));
    let v = eyelight_hdr::read_image(&mvar, &Default::default()).unwrap();
    assert!(v.pixels.iter().flatten().any(|&v| v > 0.0));
    // Fewer samples are another frame: the comparison can fail.
    let half = t("half.exr");
    ok(&common::eyelight(&[
        "reference",
        "assets/scenes/cornell.gltf",
        s(&half),
        "--size",
        "16x12",
        "--spp",
        "5",
        "--bounces",
        "full",
    ]));
    assert_ne!(std::fs::read(&half).unwrap(), std::fs::read(&full).unwrap());

    // Refusals: one line, nothing written.
    let out = t("refused.exr");
    let merge = |parts: &[&PathBuf]| {
        let mut args = vec!["merge", s(&out)];
        args.extend(parts.iter().map(|p| s(p)));
        common::eyelight(&args)
    };
    refused(&merge(&[&p02, &p58]), "samples 2..5 of 8 are missing");
    refused(&merge(&[&p02, &p25]), "samples 5..8 of 8 are missing");
    let p05 = part("0..5", "p05.part", &[]);
    refused(&merge(&[&p05, &p25, &p58]), "overlap");
    let seed2 = part("2..5", "seed2.part", &["--seed", "2"]);
    refused(&merge(&[&p02, &seed2, &p58]), "its seed is 2, not 1");
    assert!(!out.exists());
}

fn sweep(args: &[&str]) {
    let mut argv = vec!["eyelight", "sweep"];
    argv.extend_from_slice(args);
    let Command::Sweep(a) = Cli::try_parse_from(argv).unwrap().command else {
        panic!("not a sweep");
    };
    let code = run_with(&a, Clock::Fixed).unwrap();
    assert_eq!(code, std::process::ExitCode::SUCCESS);
}

#[test]
fn sweep_shards_merge_to_the_bytes_of_the_unsharded_sweep() {
    let base = [
        "assets/scenarios/cornell.ron",
        "--ticks",
        "0,20",
        "--configs",
        "off,g16c1i4",
        "--size",
        "24x16",
        "--spp",
        "2",
        "--repeats",
        "1",
    ];
    let dir = |n: &str| common::tmp("shards", n);
    let one = dir("sweep-one");
    let mut args = base.to_vec();
    args.extend(["--out", s(&one)]);
    sweep(&args);
    let shards: Vec<PathBuf> = (0..3).map(|i| dir(&format!("sweep-shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        let shard = format!("{i}/3");
        let mut args = base.to_vec();
        args.extend(["--out", s(d), "--shard", &shard]);
        sweep(&args);
    }
    let merged = dir("sweep-merged");
    // Folders in another order than the shards'.
    sweep(&[
        "--merge",
        s(&shards[2]),
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&merged),
    ]);
    for f in ["sweep.csv", "sweep.md", "sweep.png"] {
        let (a, b) = (
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs");
    }
    let csv = std::fs::read_to_string(one.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.lines().any(|l| l.starts_with("g16c1i4,20,")), "{csv}");
    // A shard left out.
    let mut argv = vec!["eyelight", "sweep", "--merge", s(&shards[0]), s(&shards[2])];
    let out = dir("sweep-refused");
    argv.extend(["--out", s(&out)]);
    let Command::Sweep(a) = Cli::try_parse_from(argv).unwrap().command else {
        panic!("not a sweep");
    };
    let e = run_with(&a, Clock::Fixed).unwrap_err().to_string();
    assert!(e.contains("shard(s) 1/3"), "{e}");
}
