//! Contract: `eyelight info` reads every real image in `assets/hdr`,
//! reports each damaged file in one error line and goes on to the next,
//! exits non-zero when any file failed, never panics, and stays inside a
//! 3 GiB address space while doing so.
//!
//! Why: this is the command a user runs first on their files;
//! docs/commands/info.md documents its JSON.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn files(dir: &std::path::Path, ext: Option<&str>) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && ext.is_none_or(|x| p.extension().is_some_and(|e| e == x)))
        .collect();
    v.sort();
    v
}

/// Run `eyelight ARGS` under `ulimit -v` (KiB) so that an allocation bomb
/// fails the test instead of the machine.
fn run_limited(args: &[String]) -> std::process::Output {
    let exe = env!("CARGO_BIN_EXE_eyelight");
    Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 3145728; exec \"$0\" \"$@\"")
        .arg(exe)
        .args(args)
        .output()
        .expect("run eyelight")
}

#[test]
fn info_reads_every_shared_image_and_refuses_subsampled_chroma() {
    let exrs = files(&common::shared_hdr(), Some("exr"));
    assert!(exrs.len() >= 14);
    let mut args = vec!["info".to_string(), "--json".to_string()];
    args.extend(exrs.iter().map(|p| p.display().to_string()));
    let out = run_limited(&args);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "two files are refused: {stderr}"
    );
    let lines: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    assert_eq!(lines.len(), exrs.len());
    for v in &lines {
        let file = v["file"].as_str().unwrap();
        let subsampled = file.ends_with("MtTamNorth.exr") || file.ends_with("StarField.exr");
        assert_eq!(v["ok"].as_bool(), Some(!subsampled), "{v}");
        if subsampled {
            assert!(v["error"].as_str().unwrap().contains("subsampled"));
        } else {
            let lum = &v["luminance"];
            assert!(lum["log_average"].as_f64().unwrap() > 0.0, "{v}");
            assert!(lum["p50"].as_f64().unwrap() <= lum["p99"].as_f64().unwrap());
            assert_eq!(
                v["counts"]["pixels"].as_u64().unwrap(),
                v["width"].as_u64().unwrap() * v["height"].as_u64().unwrap()
            );
        }
    }
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("error: ")).count(),
        2,
        "{stderr}"
    );
}

#[test]
fn info_reports_every_damaged_file_and_never_crashes() {
    let damaged = files(&common::shared_hdr().join("damaged"), None);
    assert!(damaged.len() > 50);
    let mut args = vec!["info".to_string()];
    args.extend(damaged.iter().map(|p| p.display().to_string()));
    let out = run_limited(&args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), damaged.len(), "one line per file:\n{stderr}");
    for (line, path) in errors.iter().zip(&damaged) {
        assert!(line.contains(&path.display().to_string()), "{line}");
    }
}

#[test]
fn info_text_report_names_format_colour_space_and_statistics() {
    let tree = common::shared_hdr().join("Tree.exr");
    let out = run_limited(&["info".into(), tree.display().to_string()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "928×906 OpenEXR",
        "PIZ",
        "→ Rec.709 D65",
        "absolute (cd/m²)",
        "log-average",
        "p99=",
        "stops",
    ] {
        assert!(text.contains(needle), "missing '{needle}' in:\n{text}");
    }
}

#[test]
fn a_missing_file_is_one_error_and_the_rest_still_run() {
    let desk = common::shared_hdr().join("Desk.exr");
    let out = run_limited(&[
        "info".into(),
        "/nonexistent/x.exr".into(),
        desk.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.starts_with("error: /nonexistent/x.exr: "),
        "{stderr}"
    );
    assert!(String::from_utf8(out.stdout).unwrap().contains("644×874"));
}
