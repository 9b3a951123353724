//! Contract: `eyelight view` runs for real in a window — under Xvfb
//! (`xvfb-run`, Debian package `xvfb`) with the GPU renderer (lavapipe in
//! CI) — driven by an input script, and what it records replays: the
//! per-tick simulation digests it prints equal `eyelight run`'s of the
//! recorded walk, tick for tick, and its screenshot at tick N equals
//! `eyelight run`'s display frame N within 1 code. The recorded camera keys
//! follow the documented walking speed (1.4 m/s) and mouse look (0.1°/px).
//! A missing `xvfb-run` or adapter fails the test, never skips it.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use eyelight::scene::scenario::{Aim, Scenario};

fn cloister() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/cloister.ron")
}

/// `eyelight ARGS` under a fresh Xvfb server.
fn under_xvfb(args: &[&str]) -> std::process::Output {
    Command::new("xvfb-run")
        .args([
            "-a",
            "-s",
            "-screen 0 800x600x24",
            env!("CARGO_BIN_EXE_eyelight"),
        ])
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("xvfb-run: {e}: install Debian's xvfb (apt-get install xvfb; .ci/run does)")
        })
}

/// `tick K sim_digest HEX` lines of the viewer's stdout.
fn printed_digests(stdout: &str) -> Vec<(u64, String)> {
    stdout
        .lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            match w.as_slice() {
                ["tick", k, "sim_digest", d, ..] => Some((k.parse().unwrap(), d.to_string())),
                _ => None,
            }
        })
        .collect()
}

/// The tick and sim_digest columns of a run's stats.csv.
fn run_digests(stats: &Path) -> Vec<(u64, String)> {
    let text = std::fs::read_to_string(stats).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "sim_digest").unwrap();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[col].to_string())
        })
        .collect()
}

/// A column of a run's stats.csv, as text.
fn column(stats: &Path, name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(stats).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(col).unwrap().to_string())
        .collect()
}

#[test]
fn a_scripted_walk_in_the_window_replays_through_run() {
    let script = common::tmp("cli-view", "walk.txt");
    // W held over the steps into ticks 1, 2 and 3 (released before tick
    // 4); then, at tick 4, a look 50 px right and 20 px up. P freezes
    // adaptation from tick 2, B changes the estimator from tick 3 (the
    // cloister's shades-of-grey → the next of `eyelight balance`'s list,
    // general-grey-world), G turns indirect light off from tick 4.
    std::fs::write(
        &script,
        "# forward, freeze, stop, look, no GI\n0 down W\n2 press P\n3 press B\n4 up W\n4 mouse 50 -20\n4 press g\n",
    )
    .unwrap();
    let walk = common::tmp("cli-view", "walk.ron");
    let shot = common::tmp("cli-view", "shot.png");
    let o = under_xvfb(&[
        "view",
        cloister().to_str().unwrap(),
        "--size",
        "64x36",
        "--input-script",
        script.to_str().unwrap(),
        "--ticks",
        "6",
        "--screenshot-at",
        "5",
        shot.to_str().unwrap(),
        "--record",
        walk.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "view failed: {}\n{stdout}",
        String::from_utf8_lossy(&o.stderr)
    );
    let live = printed_digests(&stdout);
    assert_eq!(
        live.iter().map(|d| d.0).collect::<Vec<_>>(),
        (0..6).collect::<Vec<_>>()
    );

    // The recording: a key per tick, 0.25 s apart (the cloister's tick),
    // moved 3 steps × 0.25 s × 1.4 m/s along −Z (yaw 0: the scenario
    // convention) at the start's height, turned 5° right and 2° up.
    let s = Scenario::load(&walk).unwrap();
    let keys = s.camera.keys.keys();
    assert_eq!(keys.len(), 6);
    assert_eq!(s.ticks(), 6);
    let (p0, p5) = (keys[0].position, keys[5].position);
    assert!(
        ((p5[2] - p0[2]) + 3.0 * 0.25 * 1.4).abs() < 1e-6,
        "{p0:?} → {p5:?}"
    );
    assert!((p5[0] - p0[0]).abs() < 1e-5 && p5[1] == p0[1]);
    let (Aim::YawPitch(y0, q0), Aim::YawPitch(y5, q5)) = (&keys[0].aim, &keys[5].aim) else {
        panic!("the recording's aim is not YawPitch");
    };
    assert!((y5 - y0 + 5.0).abs() < 1e-9 && (q5 - q0 - 2.0).abs() < 1e-9);

    // The switches, as changes at their ticks' times.
    let c = &s.changes;
    assert_eq!(c.len(), 3, "{c:?}");
    assert_eq!(
        (c[0].t.ns(), c[0].freeze_adaptation),
        (500_000_000, Some(true))
    );
    let estimator = c[1].estimator.as_ref().map(|e| e.as_str());
    assert_eq!(
        (c[1].t.ns(), estimator),
        (750_000_000, Some("general-grey-world"))
    );
    assert_eq!((c[2].t.ns(), c[2].gi), (1_000_000_000, Some(false)));

    // `eyelight run` of the recorded walk: the same digests, the same frame.
    let out = common::tmp("cli-view", "replay");
    let r = common::eyelight(&[
        "run",
        walk.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--every",
        "5",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(run_digests(&out.join("stats.csv")), live);
    // Frozen from tick 2: the cone adaptation luminance holds tick 1's value
    // while the walk goes on; without GI from tick 4, no VPL is looked up.
    let col = |name: &str| column(&out.join("stats.csv"), name);
    let cone = col("cone_cd_m2");
    assert!(
        cone[1] != cone[0],
        "adaptation did not run before the freeze: {cone:?}"
    );
    assert!(cone[2..].iter().all(|c| *c == cone[1]), "{cone:?}");
    let vpls = col("vpls");
    assert!(
        vpls[..4].iter().all(|v| v != "0") && vpls[4..] == ["0", "0"],
        "{vpls:?}"
    );
    let a = image::open(&shot).unwrap().to_rgb8();
    let b = image::open(out.join("frame_00005.png")).unwrap().to_rgb8();
    assert_eq!(a.dimensions(), (64, 36));
    assert_eq!(a.dimensions(), b.dimensions());
    let worst = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap();
    assert!(
        worst <= 1,
        "screenshot and replayed frame differ by {worst} codes"
    );
    // Not a blank frame: the crypt's lanterns show.
    assert!(
        a.as_raw().iter().any(|&c| c > 16),
        "the screenshot is black"
    );
}

/// Switching indirect light off by a change gives the frames of a renderer
/// made without it (the peer: `gi: Off`), bit for bit, and switching it on
/// again gives the LPV's frame back; frozen adaptation holds the state a
/// running one would have moved.
#[test]
fn changes_switch_indirect_light_like_a_renderer_without_it() {
    use eyelight::renderer::{scenario_gi, GpuRenderer};
    use eyelight::world::{load, Walkthrough};
    let (w, h) = (32, 18);
    let world = |edit: &dyn Fn(&mut Scenario)| {
        let (mut sc, scene) = load(&cloister()).unwrap();
        sc.resolution.width = w;
        sc.resolution.height = h;
        edit(&mut sc);
        let gi = scenario_gi(&sc, &scene).unwrap();
        let r = GpuRenderer::with_gi(&scene, w, h, gi).unwrap();
        Walkthrough::new(sc, scene, Box::new(r)).unwrap()
    };
    let change = |text: &str| -> Vec<eyelight::scene::scenario::StageChange> {
        let t = format!("(scene: \"x.gltf\", duration: 1.0, changes: {text})");
        Scenario::parse(&t, Path::new("changes.ron"))
            .unwrap()
            .changes
    };
    // Off at tick 1 (0.25 s), on again at tick 2.
    let switched_changes = change("[(t: 0.25, gi: false), (t: 0.5, gi: true)]");
    let mut switched = world(&|s| s.changes = switched_changes.clone());
    let mut without = world(&|s| s.stages.renderer.gi = eyelight::scene::scenario::Gi::Off);
    let mut with = world(&|_| {});
    let mut frames = Vec::new();
    for _ in 0..3 {
        switched.step().unwrap();
        without.step().unwrap();
        with.step().unwrap();
        let px = |w: &Walkthrough| w.rendered().unwrap().pixels.clone();
        frames.push((px(&switched), px(&without), px(&with)));
    }
    assert_ne!(
        frames[0].1, frames[0].2,
        "the LPV adds nothing to this view"
    );
    assert_eq!(frames[0].0, frames[0].2, "tick 0: GI on");
    assert_eq!(
        frames[1].0, frames[1].1,
        "tick 1: GI off is not the renderer without GI"
    );
    assert_eq!(frames[2].0, frames[2].2, "tick 2: GI on again");
}
