//! Contract: `eyelight balance` writes the image corrected by the printed
//! matrix (grey world of the output is the target white), `--print` reports
//! the estimate as xy, CCT and XYZ plus the matrix, an image without a usable
//! white is written unchanged with one warning line, and bad arguments or
//! inputs give one `error:` line and a non-zero exit. Every estimator option
//! changes the output of every estimator that reads it; one that would not
//! be read (an option of another estimator, any estimator option with an
//! explicit illuminant, `--surround` without `--degree auto`, `--half` for a
//! PNG) is refused with exit status 2 and nothing written; `--help` ends
//! with the same estimator × option × default table as docs/commands/balance.md. `--gpu`
//! gives the CPU's output to within 1e-5 of each pixel's largest channel
//! for every estimator and option, and the same printed estimate.

mod common;

use eyelight_hdr::{read_image, write_image, HdrImage, ReadOptions, WriteOptions};
use eyelight_whitebalance::{estimate, EstimateOptions, Estimator, ImageView, Scratch};

fn grey_world_xy(img: &HdrImage) -> (f64, f64) {
    let v = ImageView::new(img.width as usize, img.height as usize, &img.pixels).unwrap();
    let e = estimate(
        &v,
        &Estimator::GreyWorld,
        &EstimateOptions::default(),
        &mut Scratch::default(),
    )
    .unwrap();
    (e.xy.x, e.xy.y)
}

#[test]
fn grey_world_balance_makes_the_output_mean_the_target_white() {
    let input = common::shared("Desk.exr");
    for (target, want) in [("d65", (0.3127, 0.3290)), ("d50", (0.3457, 0.3585))] {
        let out = common::tmp("cli-balance", &format!("desk-{target}.exr"));
        let o = common::eyelight(&[
            "balance",
            input.to_str().unwrap(),
            out.to_str().unwrap(),
            "--estimator",
            "grey-world",
            "--target",
            target,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // The mean is linear, so the output's mean has the target's
        // chromaticity, up to f32 rounding and the few pixels whose sign
        // (and so whose exclusion) the matrix changes.
        let got = grey_world_xy(&read_image(&out, &ReadOptions::default()).unwrap());
        assert!(
            (got.0 - want.0).abs() < 1e-4 && (got.1 - want.1).abs() < 1e-4,
            "{target}: {got:?}"
        );
    }
}

#[test]
fn print_reports_estimate_cct_xyz_and_matrix() {
    let input = common::shared("Desk.exr");
    let out = common::tmp("cli-balance", "p.exr");
    let o = common::eyelight(&[
        "balance",
        input.to_str().unwrap(),
        out.to_str().unwrap(),
        "--cct",
        "2856",
        "--print",
        "--two-step",
        "--degree",
        "0.8",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = |key: &str| {
        text.lines()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("no '{key}' in\n{text}"))
            .to_string()
    };
    let xy: Vec<f64> = line("white xy:")
        .split_whitespace()
        .skip(2)
        .map(|v| v.parse().unwrap())
        .collect();
    let want = eyelight_color::cct_to_xy(2856.0).unwrap();
    assert!(
        (xy[0] - want.x).abs() < 1e-6 && (xy[1] - want.y).abs() < 1e-6,
        "{xy:?}"
    );
    let cct: f64 = line("white CCT (McCamy):")
        .split_whitespace()
        .nth(3)
        .unwrap()
        .parse()
        .unwrap();
    // McCamy's cubic against Kang's Planckian fit: within 15 K here.
    assert!((cct - 2856.0).abs() < 15.0, "{cct}");
    assert!(line("white XYZ:").contains(" 1.000000 "));
    assert!(line("adaptation:").contains("cat16, two-step, D = 0.800000"));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip_while(|l| !l.starts_with("matrix"))
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.len() == 3));
    // The printed matrix is the one applied.
    let src = read_image(&input, &ReadOptions::default()).unwrap();
    let dst = read_image(&out, &ReadOptions::default()).unwrap();
    let p = src.pixels[1234];
    for (row, &got) in rows.iter().zip(&dst.pixels[1234]) {
        let want: f64 = (0..3).map(|k| row[k] * p[k] as f64).sum();
        assert!((got as f64 - want).abs() < 1e-5 * want.abs().max(1.0));
    }
}

#[test]
fn an_image_without_a_white_is_written_unchanged_with_one_warning() {
    for (name, v) in [("nan", f32::NAN), ("inf", f32::INFINITY), ("black", 0.0)] {
        let input = common::tmp("cli-balance", &format!("{name}.exr"));
        write_image(
            &input,
            &HdrImage::filled(8, 4, [v; 3]),
            WriteOptions::default(),
        )
        .unwrap();
        let out = common::tmp("cli-balance", &format!("{name}-out.exr"));
        let o = common::eyelight(&[
            "balance",
            input.to_str().unwrap(),
            out.to_str().unwrap(),
            "--target",
            "d50",
        ]);
        assert!(o.status.success(), "{name}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("warning: ") && err.contains("identity") && err.lines().count() == 1,
            "{err}"
        );
        let got = read_image(&out, &ReadOptions::default()).unwrap();
        assert!(
            got.pixels
                .iter()
                .flatten()
                .all(|p| p.to_bits() == v.to_bits()),
            "{name}"
        );
    }
}

#[test]
fn bad_arguments_and_inputs_are_one_clear_error() {
    let input = common::shared("Desk.exr");
    let i = input.to_str().unwrap();
    let out = common::tmp("cli-balance", "x.png");
    let o = out.to_str().unwrap();
    for args in [
        vec!["--cat", "nope"],
        vec!["--target", "d75"],
        vec!["--illuminant", "0.3"],
        vec!["--illuminant-xyz", "1,0,1"],
        vec!["--cct", "500"],
        vec!["--degree", "2"],
        vec!["--estimator", "shades-of-grey", "--p", "0.5"],
        vec!["--clip", "0"],
    ] {
        let mut a = vec!["balance", i, o];
        a.extend(&args);
        let e = common::eyelight(&a);
        assert_eq!(e.status.code(), Some(1), "{args:?}");
        let msg = String::from_utf8_lossy(&e.stderr);
        assert!(
            msg.starts_with("error: ") && msg.lines().count() == 1,
            "{args:?}: {msg}"
        );
    }
    // Two sources for the white at once, or an unknown estimator: clap's usage error.
    let e = common::eyelight(&["balance", i, o, "--cct", "3000", "--illuminant", "0.3,0.3"]);
    assert_eq!(e.status.code(), Some(2));
    let e = common::eyelight(&["balance", i, o, "--estimator", "nope"]);
    assert_eq!(e.status.code(), Some(2));
    let damaged = common::shared("damaged/memory_DOS_2.1");
    let e = common::eyelight(&["balance", damaged.to_str().unwrap(), o]);
    assert_eq!(e.status.code(), Some(1));
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        msg.starts_with("error: ") && msg.contains("memory_DOS_2.1") && msg.lines().count() == 1,
        "{msg}"
    );
}

#[test]
fn png_output_is_written() {
    let out = common::tmp("cli-balance", "desk.png");
    let o = common::eyelight(&[
        "balance",
        common::shared("Desk.exr").to_str().unwrap(),
        out.to_str().unwrap(),
        "--estimator",
        "grey-edge",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = read_image(&out, &ReadOptions::default()).unwrap();
    assert_eq!(img.calibration, eyelight_hdr::Calibration::Display);
}

/// A 24×16 synthetic scene under a warm light: coloured patches with a
/// few bright ones and edges, so every estimator sees something different.
fn synthetic_scene() -> std::path::PathBuf {
    let (w, h) = (24u32, 16u32);
    let light = [1.2f32, 1.0, 0.6];
    let patches = [
        [0.8f32, 0.2, 0.1],
        [0.2, 0.7, 0.2],
        [0.1, 0.2, 0.9],
        [0.9, 0.9, 0.2],
        [0.5, 0.5, 0.5],
        [3.0, 2.5, 2.0],
    ];
    let px = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let p = patches[((x / 4) + 2 * (y / 4)) as usize % patches.len()];
            let shade = 1.0 + 0.1 * ((x * 7 + y * 3) % 5) as f32;
            [0, 1, 2].map(|k| p[k] * light[k] * shade)
        })
        .collect();
    let path = common::tmp("cli-balance", "synthetic.exr");
    write_image(
        &path,
        &HdrImage::from_pixels(w, h, px),
        WriteOptions::default(),
    )
    .unwrap();
    path
}

fn balanced(input: &std::path::Path, name: &str, extra: &[&str]) -> Vec<[f32; 3]> {
    common::pixels_of("cli-balance", "balance", input, name, extra)
}

#[test]
fn every_estimator_option_changes_the_output_of_every_estimator_that_reads_it() {
    let input = synthetic_scene();
    let mut pairs = 0;
    for (flag, readers) in eyelight::cli::balance::ESTIMATOR_OPTIONS {
        let other = match *flag {
            "p" => "2",
            "sigma" => "3",
            "percentile" => "90",
            "downsample" => "2",
            f => panic!("no test value for --{f}"),
        };
        for (est, default) in *readers {
            let base = balanced(&input, &format!("{est}.exr"), &["--estimator", est]);
            let got = balanced(
                &input,
                &format!("{est}-{flag}.exr"),
                &["--estimator", est, &format!("--{flag}"), other],
            );
            assert_ne!(got, base, "--estimator {est} --{flag} {other}");
            // The table's default is the one the estimator uses.
            let same = balanced(
                &input,
                &format!("{est}-{flag}-default.exr"),
                &[
                    "--estimator",
                    est,
                    &format!("--{flag}"),
                    &default.to_string(),
                ],
            );
            assert_eq!(same, base, "--estimator {est} --{flag} {default}");
            pairs += 1;
        }
    }
    assert_eq!(pairs, 11);
    // (--downsample 2 changed grey edge's output above.) A factor outside
    // 1, 2, 4, 8 is one error line naming the option, and nothing is written.
    let out = common::tmp("cli-balance", "ge-3.exr");
    let o = common::eyelight(&[
        "balance",
        input.to_str().unwrap(),
        out.to_str().unwrap(),
        "--estimator",
        "grey-edge",
        "--downsample",
        "3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && !out.exists(), "{err}");
    assert!(
        err.lines().count() == 1 && err.contains("--downsample 3") && err.contains("1, 2, 4 or 8"),
        "{err}"
    );
}

/// Run `balance` expecting a refusal: exit status 2, one line, no output.
fn refused(input: &std::path::Path, name: &str, extra: &[&str]) -> String {
    common::refused("cli-balance", "balance", input, name, extra)
}

#[test]
fn an_option_that_would_not_be_read_is_refused_and_nothing_is_written() {
    let input = synthetic_scene();
    assert_eq!(
        refused(&input, "n1.exr", &["--estimator", "grey-world", "--p", "6"]),
        "error: --p does not apply to --estimator grey-world (it is read by: shades-of-grey, general-grey-world, grey-edge, grey-edge-2)\n"
    );
    assert_eq!(
        refused(&input, "n2.exr", &["--estimator", "white-patch", "--sigma", "1"]),
        "error: --sigma does not apply to --estimator white-patch (it is read by: general-grey-world, grey-edge, grey-edge-2)\n"
    );
    // The default estimator is shades-of-grey: it has no σ.
    assert_eq!(
        refused(&input, "n3.exr", &["--sigma", "1"]),
        "error: --sigma does not apply to --estimator shades-of-grey (the default) (it is read by: general-grey-world, grey-edge, grey-edge-2)\n"
    );
    assert_eq!(
        refused(&input, "n4.exr", &["--illuminant", "0.31,0.33", "--percentile", "99"]),
        "error: --percentile does not apply with --illuminant: the illuminant is given, no estimator runs\n"
    );
    assert_eq!(
        refused(&input, "n5.exr", &["--cct", "3000", "--clip", "none"]),
        "error: --clip does not apply with --cct: the illuminant is given, no estimator runs\n"
    );
    assert_eq!(
        refused(&input, "n6.exr", &["--surround", "dim"]),
        "error: --surround does not apply to --degree 1: only --degree auto reads it\n"
    );
    refused(&input, "n7.png", &["--half"]);
    assert_eq!(
        refused(&input, "n8.exr", &["--estimator", "grey-world", "--downsample", "2"]),
        "error: --downsample does not apply to --estimator grey-world (it is read by: general-grey-world, grey-edge, grey-edge-2)\n"
    );
    // Every (option, estimator that does not read it) pair.
    for (flag, readers) in eyelight::cli::balance::ESTIMATOR_OPTIONS {
        let names: Vec<&str> = readers.iter().map(|r| r.0).collect();
        for est in eyelight_whitebalance::ESTIMATORS {
            if names.contains(&est) {
                continue;
            }
            let msg = refused(
                &input,
                &format!("no-{est}-{flag}.exr"),
                &["--estimator", est, &format!("--{flag}"), "2"],
            );
            assert_eq!(
                msg,
                format!(
                    "error: --{flag} does not apply to --estimator {est} (it is read by: {})\n",
                    names.join(", ")
                )
            );
        }
    }
    // What does apply still runs.
    balanced(&input, "ok.exr", &["--degree", "auto", "--surround", "dim"]);
    balanced(&input, "ok2.exr", &["--illuminant", "0.31,0.33", "--half"]);
}

#[test]
fn long_help_ends_with_the_readme_estimator_table() {
    let help = common::eyelight(&["balance", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let from_help = common::table_after(&help, "Estimator options and their defaults");
    assert!(
        from_help.contains("| white-patch | `--percentile` | 99.5 |"),
        "{help}"
    );
    assert!(
        from_help.contains("| grey-edge | `--sigma` | 1 |"),
        "{help}"
    );
    let readme = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/commands/balance.md"
    ))
    .unwrap();
    assert_eq!(
        common::table_after(&readme, "<!-- balance-options -->"),
        from_help
    );
}

/// The largest difference of `a` and `b`, per pixel relative to the
/// pixel's largest channel.
fn worst_relative(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            let m = p.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-30) as f64;
            (0..3)
                .map(|c| (p[c] as f64 - q[c] as f64).abs() / m)
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn gpu_gives_the_cpu_output_for_every_estimator_and_option() {
    // `--gpu` against the CPU command (the specification), on a
    // photograph (point-sampled by 3 to keep the test fast) and the
    // synthetic scene: every estimator, the degree of adaptation from the
    // image's log-average, an explicit illuminant (only the matrix runs on
    // the device), and a saturation clip.
    let desk = read_image(&common::shared("Desk.exr"), &ReadOptions::default()).unwrap();
    let (w, h) = (desk.width / 3, desk.height / 3);
    let px = (0..w * h)
        .map(|i| desk.pixels[((i / w) * 3 * desk.width + (i % w) * 3) as usize])
        .collect();
    let photo = common::tmp("cli-balance", "desk-small.exr");
    write_image(
        &photo,
        &HdrImage::from_pixels(w, h, px),
        WriteOptions::default(),
    )
    .unwrap();
    let scene = synthetic_scene();
    let mut cases: Vec<Vec<&str>> = eyelight_whitebalance::ESTIMATORS
        .iter()
        .map(|e| vec!["--estimator", e])
        .collect();
    cases.push(vec!["--estimator", "grey-edge", "--degree", "auto"]);
    cases.push(vec![
        "--estimator",
        "grey-edge-2",
        "--sigma",
        "2.5",
        "--p",
        "3",
    ]);
    cases.push(vec!["--estimator", "general-grey-world", "--clip", "2"]);
    cases.push(vec!["--estimator", "grey-edge", "--downsample", "2"]);
    cases.push(vec!["--estimator", "grey-edge-2", "--downsample", "4"]);
    cases.push(vec!["--illuminant", "0.4,0.4", "--cat", "bradford"]);
    let mut k = 0;
    for input in [&photo, &scene] {
        for case in &cases {
            let cpu = balanced(input, &format!("gpu-cpu-{k}.exr"), case);
            let mut g = case.clone();
            g.push("--gpu");
            let gpu = balanced(input, &format!("gpu-gpu-{k}.exr"), &g);
            let worst = worst_relative(&cpu, &gpu);
            eprintln!("{case:?}: worst relative difference {worst:.2e}");
            assert!(worst <= 1e-5, "{case:?}: {worst:e}");
            k += 1;
        }
    }
    // The printed estimate agrees to its printed digits (or one in the last).
    let print = |extra: &[&str]| {
        let out = common::tmp("cli-balance", "gpu-print.exr");
        let mut args = vec![
            "balance",
            photo.to_str().unwrap(),
            out.to_str().unwrap(),
            "--estimator",
            "grey-edge",
            "--print",
        ];
        args.extend(extra);
        let o = common::eyelight(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let xy: Vec<f64> = text
            .lines()
            .find(|l| l.starts_with("white xy:"))
            .unwrap()
            .split_whitespace()
            .skip(2)
            .map(|v| v.parse().unwrap())
            .collect();
        let used = text
            .lines()
            .find(|l| l.starts_with("pixels used:"))
            .unwrap()
            .to_string();
        (xy, used)
    };
    let (cpu, gpu) = (print(&[]), print(&["--gpu"]));
    assert_eq!(cpu.1, gpu.1);
    for c in 0..2 {
        assert!((cpu.0[c] - gpu.0[c]).abs() <= 1.5e-6, "{cpu:?} vs {gpu:?}");
    }
}
