//! Contract: `eyelight tonemap --op reinhard --key 0.18 --white max` writes
//! exactly the global formula (EXR: linear display RGB, f32), PNGs hold the
//! same values sRGB-encoded at 8 or 16 bits, and bad arguments or inputs
//! give one clear error line and a non-zero exit. Operator options: every
//! option changes the output of every operator that reads it (one flag per
//! concept: `--op reinhard-local --key 0.36` is not silently ignored, as it
//! was when its key was `--local-key`), an option the operator does not
//! read is refused with one line naming the operators that do, exit status
//! 2 and nothing written, and `--help` ends with the same operator × option
//! × default table as docs/commands/tonemap.md.

mod common;

use eyelight_color::{luminance_f32, srgb_encode};
use eyelight_hdr::{read_image, ReadOptions};

#[test]
fn reinhard_key_and_white_max_is_exactly_the_global_formula() {
    let input = common::shared("Desk.exr");
    let out = common::tmp("cli-tonemap", "desk.exr");
    let o = common::eyelight(&[
        "tonemap",
        input.to_str().unwrap(),
        out.to_str().unwrap(),
        "--op",
        "reinhard",
        "--key",
        "0.18",
        "--white",
        "max",
        "--gamut",
        "none",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let src = read_image(&input, &ReadOptions::default()).unwrap();
    let dst = read_image(&out, &ReadOptions::default()).unwrap();
    // The reference, in f64 from the input alone: log-average over finite pixels
    // with negatives and denormals flushed, δ = 1e-6 (a still image keeps
    // Reinhard et al. 2002's key statistic: docs/display.md).
    let ys: Vec<f64> = src
        .pixels
        .iter()
        .map(|&p| luminance_f32(p))
        .map(|y| if y < f32::MIN_POSITIVE { 0.0 } else { y as f64 })
        .collect();
    let lbar = (ys.iter().map(|y| (1e-6 + y).ln()).sum::<f64>() / ys.len() as f64).exp();
    let lmax = ys.iter().cloned().fold(0.0, f64::max);
    let (scale, white) = (0.18 / lbar, 0.18 / lbar * lmax);
    let mut worst: f64 = 0.0;
    for ((c, d), &lw) in src.pixels.iter().zip(&dst.pixels).zip(&ys) {
        if lw == 0.0 {
            assert_eq!(*d, [0.0; 3]);
            continue;
        }
        let l = scale * lw;
        let ld = l * (1.0 + l / (white * white)) / (1.0 + l);
        for k in 0..3 {
            let want = ld * c[k] as f64 / luminance_f32(*c) as f64;
            worst = worst.max((d[k] as f64 - want).abs() / want.abs().max(1e-4));
        }
    }
    assert!(worst < 1e-5, "worst relative error {worst:e}");
}

#[test]
fn png_holds_the_same_values_srgb_encoded() {
    let input = common::shared("Desk.exr");
    let exr = common::tmp("cli-tonemap", "d.exr");
    let png8 = common::tmp("cli-tonemap", "d8.png");
    let png16 = common::tmp("cli-tonemap", "d16.png");
    let i = input.to_str().unwrap();
    for (out, extra) in [(&exr, None), (&png8, None), (&png16, Some("16"))] {
        let mut args = vec!["tonemap", i, out.to_str().unwrap(), "--op", "reinhard"];
        if let Some(d) = extra {
            args.extend(["--depth", d]);
        }
        let o = common::eyelight(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let lin = read_image(&exr, &ReadOptions::default()).unwrap();
    for (png, steps) in [(&png8, 255.0), (&png16, 65535.0)] {
        let enc = read_image(png, &ReadOptions::default()).unwrap();
        for (a, b) in lin.pixels.iter().zip(&enc.pixels) {
            for k in 0..3 {
                let (ea, eb) = (srgb_encode(a[k] as f64), srgb_encode(b[k] as f64));
                assert!(
                    (ea - eb).abs() <= 0.5 / steps + 2e-6,
                    "{} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

#[test]
fn bad_arguments_and_inputs_are_one_clear_error() {
    let input = common::shared("Desk.exr");
    let i = input.to_str().unwrap();
    let out = common::tmp("cli-tonemap", "x.png");
    let o = out.to_str().unwrap();
    let e = common::eyelight(&["tonemap", i, o, "--op", "nope"]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("invalid value 'nope'"));
    let e = common::eyelight(&["tonemap", i, o, "--op", "reinhard", "--saturation", "2"]);
    assert_eq!(e.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&e.stderr).lines().count(), 1);
    let e = common::eyelight(&["tonemap", i, o, "--op", "reinhard", "--key", "-1"]);
    assert_ne!(e.status.code(), Some(0));
    let damaged = common::shared("damaged/memory_DOS_2.1");
    let e = common::eyelight(&["tonemap", damaged.to_str().unwrap(), o, "--op", "reinhard"]);
    assert_eq!(e.status.code(), Some(1));
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(
        msg.starts_with("error: ") && msg.contains("memory_DOS_2.1") && msg.lines().count() == 1,
        "{msg}"
    );
    let e = common::eyelight(&[
        "tonemap",
        i,
        common::tmp("cli-tonemap", "x.tiff").to_str().unwrap(),
        "--op",
        "reinhard",
    ]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("unknown output extension"));
}

#[test]
fn a_semi_transparent_edge_is_tone_mapped_as_its_surface() {
    // One grey surface of 50 cd/m² at coverage 1, 0.5 and 0.1, stored
    // premultiplied as OpenEXR does. Global Reinhard at the straight
    // colour's own log-average (50): scaled luminance 0.18, displayed at
    // 0.18/1.18, times the coverage — not (0.18·A)/(1 + 0.18·A), which
    // would show the edge brighter than its surface.
    use eyelight_hdr::{write_image, HdrImage, WriteOptions};
    let alpha = vec![1.0f32, 0.5, 0.1];
    let mut img = HdrImage::from_pixels(3, 1, alpha.iter().map(|&a| [50.0 * a; 3]).collect());
    img.alpha = Some(alpha.clone());
    let input = common::tmp("cli-tonemap", "edge.exr");
    write_image(&input, &img, WriteOptions::default()).unwrap();
    // The CPU pipeline and the GPU passes (`--gpu`), against the same
    // closed form.
    for gpu in [false, true] {
        let output = common::tmp("cli-tonemap", &format!("edge-out-{gpu}.exr"));
        let mut args = vec![
            "tonemap",
            input.to_str().unwrap(),
            output.to_str().unwrap(),
            "--op",
            "reinhard",
        ];
        if gpu {
            args.push("--gpu");
        }
        let o = common::eyelight(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = read_image(&output, &ReadOptions::default()).unwrap();
        assert_eq!(out.alpha.as_deref(), Some(&alpha[..]));
        let ld = 0.18 / 1.18;
        for (p, &a) in out.pixels.iter().zip(&alpha) {
            let want = ld * a as f64;
            assert!(
                p.iter().all(|&c| (c as f64 - want).abs() < 1e-4),
                "gpu {gpu}, A {a}: {p:?}, want {want}"
            );
        }
    }
}

/// A small synthetic frame: luminance from 1e-4 to 1e3 cd/m² along x (log
/// ramp, scotopic to photopic), a colour that changes along y, and a
/// checker of ±30 % for the local operators to see detail in.
fn synthetic_input() -> std::path::PathBuf {
    use eyelight_hdr::{write_image, HdrImage, WriteOptions};
    let (w, h) = (40u32, 24u32);
    let mut px = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let l = 10f32.powf(-4.0 + 7.0 * x as f32 / (w - 1) as f32);
            let c = if (x / 3 + y / 3) % 2 == 0 { 1.3 } else { 0.7 };
            let t = y as f32 / (h - 1) as f32;
            px.push([l * c * (0.6 + 0.8 * t), l * c, l * c * (1.4 - 0.8 * t)]);
        }
    }
    let path = common::tmp("cli-tonemap", "synthetic.exr");
    write_image(
        &path,
        &HdrImage::from_pixels(w, h, px),
        WriteOptions::default(),
    )
    .unwrap();
    path
}

/// [`synthetic_input`] stored premultiplied, with a coverage that runs from
/// 0 to 1 in steps along y.
fn synthetic_input_with_alpha() -> std::path::PathBuf {
    use eyelight_hdr::{read_image, write_image, ReadOptions, WriteOptions};
    let mut img = read_image(&synthetic_input(), &ReadOptions::default()).unwrap();
    let w = img.width;
    let alpha: Vec<f32> = (0..img.pixels.len() as u32)
        .map(|i| [0.0f32, 0.1, 0.5, 1.0][((i / w) / 6) as usize % 4])
        .collect();
    for (p, &a) in img.pixels.iter_mut().zip(&alpha) {
        if a > 0.0 {
            *p = p.map(|c| c * a);
        }
    }
    img.alpha = Some(alpha);
    let path = common::tmp("cli-tonemap", "synthetic-alpha.exr");
    write_image(&path, &img, WriteOptions::default()).unwrap();
    path
}

/// A value other than every reader's default, for each option (chosen
/// here, not taken from the table: the table's defaults are the library's).
fn other_value(flag: &str, op: &str) -> &'static str {
    match (flag, op) {
        ("key", _) => "0.5",
        ("white", "reinhard") => "2",
        ("white", _) => "4",
        ("display-adaptation", _) => "60",
        ("display-white", _) => "300",
        ("beta", _) => "2",
        ("beta-rod", "mesopic") => "0.5",
        ("beta-rod", _) => "5",
        ("alpha", _) => "0.5",
        ("exponent", _) => "1",
        ("display-exponent", _) => "1",
        ("sigma-spatial", _) => "0.2",
        ("sigma-range", _) => "2",
        ("phi", _) => "1",
        ("epsilon", _) => "0.5",
        ("scales", _) => "3",
        ("s-min", _) => "2",
        ("s-max", _) => "10",
        ("contrast", _) => "50",
        ("blue-shift", _) => "1",
        ("white-factor", _) => "2",
        ("black-factor", _) => "20",
        ("color-slope", _) => "false",
        ("locality", _) => "0",
        ("exposure-bias", _) => "1",
        ("constants", _) => "gdc",
        ("fit", _) => "narkowicz",
        _ => panic!("no test value for --{flag} (a new option needs one here)"),
    }
}

fn tonemap_pixels(input: &std::path::Path, name: &str, extra: &[&str]) -> Vec<[f32; 3]> {
    common::pixels_of("cli-tonemap", "tonemap", input, name, extra)
}

#[test]
fn every_option_changes_the_output_of_every_operator_that_reads_it() {
    let input = synthetic_input();
    let mut pairs = 0;
    for &op in eyelight_tonemap::OPERATORS {
        let base = tonemap_pixels(&input, &format!("{op}-base.exr"), &["--op", op]);
        for o in eyelight_tonemap::OPTIONS {
            if o.reader(op).is_none() {
                continue;
            }
            let flag = format!("--{}", o.flag);
            let v = other_value(o.flag, op);
            let got = tonemap_pixels(
                &input,
                &format!("{op}-{}.exr", o.flag),
                &["--op", op, &flag, v],
            );
            assert_ne!(got, base, "--op {op} {flag} {v} left the output unchanged");
            // The default the table shows is the one the operator uses
            // (ledda's rod β is shown derived, to 4 decimals).
            let shown = (o.reader(op).unwrap().default)(&Default::default());
            if !shown.contains(' ') {
                let same = tonemap_pixels(
                    &input,
                    &format!("{op}-{}-default.exr", o.flag),
                    &["--op", op, &flag, &shown],
                );
                assert_eq!(same, base, "--op {op} {flag} {shown} is not the default");
            }
            pairs += 1;
        }
    }
    // The 44 rows of the operator table (docs/commands/tonemap.md).
    assert_eq!(pairs, 44, "(option, operator) pairs");
}

#[test]
fn the_key_of_the_local_operator_is_the_key() {
    // The case of the report: `--key` reached only the global operator.
    let input = synthetic_input();
    let a = tonemap_pixels(&input, "local-a.exr", &["--op", "reinhard-local"]);
    let b = tonemap_pixels(
        &input,
        "local-b.exr",
        &["--op", "reinhard-local", "--key", "0.36"],
    );
    assert_ne!(a, b);
    let c = tonemap_pixels(
        &input,
        "local-c.exr",
        &["--op", "reinhard-local", "--key", "0.18"],
    );
    assert_eq!(a, c, "0.18 is the default key");
}

/// Run `tonemap` expecting a refusal: exit status 2, one line, no output file.
fn refused(input: &std::path::Path, name: &str, extra: &[&str]) -> String {
    common::refused("cli-tonemap", "tonemap", input, name, extra)
}

#[test]
fn an_option_the_operator_does_not_read_is_refused_and_nothing_is_written() {
    let input = synthetic_input();
    // The messages, literally.
    assert_eq!(
        refused(&input, "r1.exr", &["--op", "durand", "--key", "0.36"]),
        "error: --key does not apply to --op durand (it is read by: reinhard, reinhard-local, hable, aces, agx, pbr-neutral)\n"
    );
    // An explicit value equal to a reader's default is refused all the same.
    assert_eq!(
        refused(
            &input,
            "r2.exr",
            &["--op", "reinhard", "--sigma-range", "0.4"]
        ),
        "error: --sigma-range does not apply to --op reinhard (it is read by: durand, ledda)\n"
    );
    assert_eq!(
        refused(&input, "r3.exr", &["--op", "hable", "--display-white", "100"]),
        "error: --display-white does not apply to --op hable (it is read by: naka-rushton, mesopic, ledda)\n"
    );
    assert_eq!(
        refused(&input, "r4.exr", &["--op", "aces", "--white", "4"]),
        "error: --white does not apply to --op aces (it is read by: reinhard, hable)\n"
    );
    assert_eq!(
        refused(&input, "r5.exr", &["--op", "hable", "--key", "auto"]),
        "error: --key auto: hable: 'auto' is not a finite number > 0\n"
    );
    assert_eq!(
        refused(&input, "r6.exr", &["--op", "reinhard", "--depth", "16"]),
        format!(
            "error: --depth does not apply to {}: only PNG outputs have a bit depth\n",
            common::tmp("cli-tonemap", "r6.exr").display()
        )
    );
    refused(&input, "r7.png", &["--op", "reinhard", "--half"]);
    // Every (option, operator that does not read it) pair.
    let mut pairs = 0;
    for o in eyelight_tonemap::OPTIONS {
        let readers: Vec<&str> = o.readers.iter().map(|r| r.operator).collect();
        for &op in eyelight_tonemap::OPERATORS {
            if readers.contains(&op) {
                continue;
            }
            let flag = format!("--{}", o.flag);
            let v = other_value(o.flag, readers[0]);
            let msg = refused(
                &input,
                &format!("no-{op}-{}.exr", o.flag),
                &["--op", op, &flag, v],
            );
            assert_eq!(
                msg,
                format!(
                    "error: {flag} does not apply to --op {op} (it is read by: {})\n",
                    readers.join(", ")
                )
            );
            pairs += 1;
        }
    }
    assert!(pairs > 200, "{pairs}");
}

#[test]
fn the_old_prefixed_option_names_are_gone() {
    let input = synthetic_input();
    for (op, old) in [
        ("reinhard-local", "--local-key"),
        ("hable", "--hable-key"),
        ("durand", "--durand-sigma-s"),
        ("ledda", "--ledda-display-white"),
        ("naka-rushton", "--nr-display-max"),
    ] {
        let out = common::tmp("cli-tonemap", "old.exr");
        let e = common::eyelight(&[
            "tonemap",
            input.to_str().unwrap(),
            out.to_str().unwrap(),
            "--op",
            op,
            old,
            "1",
        ]);
        assert_eq!(e.status.code(), Some(2), "{old}");
        assert!(
            String::from_utf8_lossy(&e.stderr).contains("unexpected argument"),
            "{old}"
        );
        assert!(!out.exists());
    }
}

#[test]
fn long_help_ends_with_the_readme_table_and_short_help_is_one_line_per_option() {
    let help = common::eyelight(&["tonemap", "--help"]);
    assert!(help.status.success());
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let from_help = common::table_after(&help, "Operator options and their defaults");
    assert!(
        from_help.contains("| reinhard | `--key` | 0.18 |"),
        "{help}"
    );
    assert!(
        from_help.contains("| ledda | `--display-white` | 125 |"),
        "{help}"
    );
    let readme = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/commands/tonemap.md"
    ))
    .unwrap();
    assert_eq!(
        common::table_after(&readme, "<!-- tonemap-options -->"),
        from_help
    );
    let short = common::eyelight(&["tonemap", "-h"]);
    let short = String::from_utf8_lossy(&short.stdout).into_owned();
    assert!(
        !short.contains("| operator |"),
        "the table is in --help only"
    );
    for o in eyelight_tonemap::OPTIONS {
        let head = format!("--{} <{}>", o.flag, o.value_name);
        let lines: Vec<&str> = short
            .lines()
            .filter(|l| l.trim_start().starts_with(&head))
            .collect();
        assert_eq!(lines.len(), 1, "{head}");
        assert!(lines[0].contains(o.help), "{head}: one line with its help");
        assert!(short.contains(&format!("{}:", o.heading)), "{}", o.heading);
    }
}

#[test]
fn gpu_gives_the_cpu_display_values_for_every_operator() {
    // The GPU passes against the CPU pipeline (the specification), through
    // the command line: every GPU operator at its defaults, and one with
    // options and colour settings.
    let input = synthetic_input();
    let mut cases: Vec<Vec<&str>> = eyelight_gpu_visual::GPU_OPERATORS
        .iter()
        .map(|op| vec!["--op", op])
        .collect();
    cases.push(vec![
        "--op",
        "naka-rushton",
        "--exponent",
        "0.9",
        "--saturation",
        "0.6",
        "--exposure",
        "1.5",
    ]);
    // The same frame stored premultiplied with coverage from 0 (pure
    // emission, kept as stored) to 1: the straight colour is mapped and
    // premultiplied again on both paths.
    let with_alpha = synthetic_input_with_alpha();
    let inputs = [(&input, ""), (&with_alpha, "alpha-")];
    for ((k, case), (input, tag)) in cases
        .iter()
        .enumerate()
        .flat_map(|c| inputs.iter().map(move |i| (c, *i)))
    {
        let cpu = tonemap_pixels(input, &format!("gpu-cpu-{tag}{k}.exr"), case);
        let mut g = case.clone();
        g.push("--gpu");
        let gpu = tonemap_pixels(input, &format!("gpu-gpu-{tag}{k}.exr"), &g);
        let worst = cpu
            .iter()
            .zip(&gpu)
            .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
            .fold(0.0f32, f32::max);
        // The local operators' largest stated tolerance is 1e-3
        // (systems/gpu-visual/tests/visual_local.rs), the global ones' 1e-4.
        let local = eyelight_gpu_visual::LOCAL_OPERATORS.contains(&case[1]);
        let tol = if local { 1e-3 } else { 1e-4 };
        assert!(
            worst <= tol,
            "{tag}{case:?}: max abs display difference {worst}"
        );
    }
    // Every operator runs on the GPU (the walkthrough's display model
    // `photographic` included): nothing is left to refuse by name.
    let mut all = eyelight_gpu_visual::GPU_OPERATORS.to_vec();
    all.sort_unstable();
    let mut cpu: Vec<&str> = eyelight_tonemap::OPERATORS.to_vec();
    cpu.sort_unstable();
    assert_eq!(all, cpu);
}

#[test]
fn timing_prints_the_operator_and_the_io_of_the_command() {
    // `--timing`: one line for the runs of the operator, one for the read,
    // the write and the whole command, whose time holds the other three.
    let input = synthetic_input();
    let output = common::tmp("cli-tonemap", "timing-out.exr");
    let o = common::eyelight(&[
        "tonemap",
        input.to_str().unwrap(),
        output.to_str().unwrap(),
        "--op",
        "reinhard",
        "--timing",
        "3",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    let field = |line: &str, key: &str| -> f64 {
        let mut it = line.split_whitespace();
        it.position(|w| w == key).expect(key);
        it.next().unwrap().parse().unwrap()
    };
    let op = err
        .lines()
        .find(|l| l.starts_with("timing: op"))
        .expect("op line");
    let io = err
        .lines()
        .find(|l| l.starts_with("timing: io"))
        .expect("io line");
    let (runs_min, read, write, whole) = (
        field(op, "min_ms"),
        field(io, "read_ms"),
        field(io, "write_ms"),
        field(io, "whole_ms"),
    );
    assert!(read > 0.0 && write > 0.0 && runs_min > 0.0, "{err}");
    assert!(whole >= read + write + 3.0 * runs_min, "{err}");
}
