//! Contract: `eyelight run` on a short stretch of a scenario, through the
//! GPU renderer (lavapipe in CI; a missing adapter fails the test, never
//! skips it), writes the display and HDR frames it names, `stats.csv` with
//! one row per tick, `timings.csv`, `contact.png`, `adaptation.png` and
//! the animated `preview.png`, and a summary that
//! names every output; its simulation digests equal those of the same ticks
//! with the test renderer. Bad arguments fail with one clear line.

mod common;

use eyelight::world::flat::FlatRenderer;
use eyelight::world::{load, Walkthrough};

fn corridor() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/corridor.ron")
}

#[test]
fn run_writes_every_output_and_matches_the_simulation_digests() {
    let out = common::tmp("cli-run", "out");
    let o = common::eyelight(&[
        "run",
        corridor().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--ticks",
        "4",
        "--every",
        "2",
        "--size",
        "48x27",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "frame_00000.png",
        "frame_00000.exr",
        "frame_00002.png",
        "frame_00002.exr",
        "frame_00003.png",
        "frame_00003.exr",
        "stats.csv",
        "timings.csv",
        "contact.png",
        "adaptation.png",
        "preview.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(
        !out.join("frame_00001.png").exists(),
        "--every 2 wrote tick 1"
    );
    for name in [
        "stats.csv",
        "timings.csv",
        "contact.png",
        "adaptation.png",
        "preview.png",
        "frame_NNNNN.png",
    ] {
        assert!(
            stdout.contains(name),
            "summary does not name {name}: {stdout}"
        );
    }
    let img = image::open(out.join("frame_00002.png")).unwrap();
    assert_eq!((img.width(), img.height()), (48, 27));
    let hdr = eyelight_hdr::read_image(&out.join("frame_00002.exr"), &Default::default()).unwrap();
    assert_eq!((hdr.width, hdr.height), (48, 27));
    let lit = hdr.pixels.iter().filter(|p| p[1] > 0.0).count();
    assert!(lit > 0, "the HDR frame is black");

    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "header and 4 rows");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|h| *h == "sim_digest").unwrap();
    // The VPLs of the volumes each tick looked up: the corridor's lamp and sun reach them.
    let vpls = header.iter().position(|h| *h == "vpls").unwrap();
    for l in &lines[1..] {
        let v: u64 = l.split(',').nth(vpls).unwrap().parse().unwrap();
        assert!(v > 0, "no VPL in {l}");
    }
    let gpu: Vec<String> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(col).unwrap().to_string())
        .collect();

    let (mut sc, scene) = load(&corridor()).unwrap();
    sc.resolution.width = 48;
    sc.resolution.height = 27;
    let mut w = Walkthrough::new(
        sc,
        scene,
        Box::new(FlatRenderer {
            width: 48,
            height: 27,
        }),
    )
    .unwrap();
    let flat: Vec<String> = (0..4)
        .map(|_| format!("{:016x}", w.step().unwrap().digests.simulation))
        .collect();
    assert_eq!(gpu, flat);
}

#[test]
fn bad_arguments_fail_with_one_line() {
    let out = common::tmp("cli-run", "bad");
    let o = common::eyelight(&[
        "run",
        corridor().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--every",
        "0",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--every 0"));
    let o = common::eyelight(&[
        "run",
        "no/such/scenario.ron",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/scenario.ron"));
}

#[test]
fn stats_csv_names_what_the_renderer_skipped() {
    // The Cornell box (0.55 m) lies inside the finest of the scenario's three
    // cascades (the finest spans 8 m): nothing is injected into the two
    // coarser ones, and the renderer does not propagate them.
    let out = common::tmp("cli-run", "skips");
    let scenario =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/cornell.ron");
    let o = common::eyelight(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--ticks",
        "3",
        "--size",
        "32x18",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    let header: Vec<&str> = stats.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "skipped").unwrap();
    let rows: Vec<&str> = stats.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    for row in rows {
        let skipped = row.split(',').nth(col).unwrap();
        assert!(skipped.split(';').any(|s| s == "empty_cascades:2"), "{row}");
    }
}
