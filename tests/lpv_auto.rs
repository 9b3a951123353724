//! `--lpv auto` / `gi: Auto` (`eyelight::lpv_auto`): on a hand-written front
//! the choice is the one worked out by hand from the budget rule (cheapest
//! front member with HDR relative MSE ≤ E_best + f·(E_off − E_best), ties by
//! error then name); a missing or malformed front is refused in one line
//! naming the file; `eyelight render --lpv auto` states its choice; a
//! scenario with `gi: Auto` loads, resolves against the committed front and
//! runs a few ticks, writing the choice into the run's `lpv_auto.txt`.

mod common;

use std::path::{Path, PathBuf};

use eyelight::lpv_auto::{choose, front_path_for_scene, parse_front, read_front};

const HEADER: &str = "config,tick,time_ms,time_min_ms,cpu_propagate_ms,hdr_rel_mse,hdr_mean_rel,indirect_rel_mse,indirect_mean_rel,delta_e76,reference_rse,reference_mse_floor,front";

fn row(config: &str, tick: u64, time: f64, err: f64) -> String {
    format!("{config},{tick},{time},{time},1.0,{err:e},0.1,0.5,0.5,2.0,1e-4,1e-6,false")
}

/// Two ticks; the means are: off (4, 4e-4), g16c1i4 (20, 1.2e-4),
/// g16c2i4 (36, 1e-4), g32c1i4 (98, 0.8e-4), g32c3i8 (200, 0.9e-4:
/// dominated by g32c1i4), g32c2i4 (98, 0.8e-4: a tie with g32c1i4).
fn hand_front() -> String {
    let mut s = String::from(HEADER);
    s.push('\n');
    for (c, t, e) in [
        ("off", [3.0, 5.0], [3e-4, 5e-4]),
        ("g16c1i4", [10.0, 30.0], [1.0e-4, 1.4e-4]),
        ("g16c2i4", [36.0, 36.0], [0.5e-4, 1.5e-4]),
        ("g32c1i4", [90.0, 106.0], [0.8e-4, 0.8e-4]),
        ("g32c2i4", [98.0, 98.0], [0.8e-4, 0.8e-4]),
        ("g32c3i8", [200.0, 200.0], [0.9e-4, 0.9e-4]),
    ] {
        for k in 0..2 {
            s.push_str(&row(c, [0, 240][k], t[k], e[k]));
            s.push('\n');
        }
    }
    s
}

fn name(c: &eyelight::lpv_auto::Choice, i: usize) -> &str {
    &c.front.configs[i].config.name
}

#[test]
fn the_choice_on_a_hand_written_front_is_the_one_worked_out_by_hand() {
    let front = parse_front(Path::new("hand.csv"), &hand_front()).unwrap();
    assert_eq!(front.ticks, vec![0, 240]);
    let on: Vec<&str> = front
        .front
        .iter()
        .map(|&i| front.configs[i].config.name.as_str())
        .collect();
    // By time; the tie g32c1i4/g32c2i4 (same means) both stay, by name.
    assert_eq!(on, ["off", "g16c1i4", "g16c2i4", "g32c1i4", "g32c2i4"]);

    // f = 0.1: E_max = 0.8e-4 + 0.1·(4e-4 − 0.8e-4) = 1.12e-4; g16c1i4
    // (1.2e-4) is above it, g16c2i4 (1.0e-4) within.
    let c = choose(front.clone(), 0.1).unwrap();
    assert!((c.max_error - 1.12e-4).abs() < 1e-12, "{}", c.max_error);
    assert!((c.off_error - 4e-4).abs() < 1e-15 && (c.best_error - 0.8e-4).abs() < 1e-15);
    assert_eq!(c.config().name, "g16c2i4");
    assert_eq!(name(&c, c.rejected.unwrap()), "g16c1i4");
    assert_eq!(name(&c, c.best), "g32c1i4");
    let text = c.explain();
    assert!(
        text.contains("g16c2i4, 36.00 ms") && text.contains("g16c1i4, 20.00 ms"),
        "{text}"
    );
    assert!(text.contains("1.1200e-4"), "{text}");
    let g = c.config().gi.unwrap();
    assert_eq!(
        (
            g.config.resolution,
            g.config.cascades,
            g.propagation.iterations
        ),
        (16, 2, 4)
    );

    // f = 0.2: E_max = 1.44e-4 admits g16c1i4 (1.2e-4), rejects off.
    let c = choose(front.clone(), 0.2).unwrap();
    assert_eq!(c.config().name, "g16c1i4");
    assert_eq!(name(&c, c.rejected.unwrap()), "off");
    // f = 0: the most accurate; of the tie g32c1i4/g32c2i4 (98 ms, 0.8e-4)
    // the first by name.
    let c = choose(front.clone(), 0.0).unwrap();
    assert_eq!(c.config().name, "g32c1i4");
    assert_eq!(name(&c, c.rejected.unwrap()), "g16c2i4");
    // f = 1: anything as good as gi off, so off itself, nothing cheaper.
    let c = choose(front.clone(), 1.0).unwrap();
    assert_eq!(c.config().name, "off");
    assert!(c.config().gi.is_none() && c.rejected.is_none());
    assert!(c.explain().contains("nothing on the front is cheaper"));
    for bad in [-0.1, 1.5, f64::NAN] {
        let e = choose(front.clone(), bad).unwrap_err().to_string();
        assert!(e.contains("--lpv-budget") && e.lines().count() == 1, "{e}");
    }
}

#[test]
fn a_front_where_gi_off_is_best_chooses_off() {
    // E_off < every LPV error: max(E_off − E_best, 0) = 0 and off wins.
    let s = format!(
        "{HEADER}\n{}\n{}\n",
        row("off", 0, 5.0, 1e-3),
        row("g16c1i4", 0, 20.0, 2e-3)
    );
    let c = choose(parse_front(Path::new("x.csv"), &s).unwrap(), 0.1).unwrap();
    assert_eq!(c.config().name, "off");
    assert_eq!(c.max_error, 1e-3);
}

#[test]
fn a_missing_or_malformed_front_is_refused_in_one_line_naming_the_file() {
    let p = Path::new("fronts/bad.csv");
    let good = hand_front();
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "empty"),
        (
            good.replace("hdr_rel_mse", "hdr_mse"),
            "no column 'hdr_rel_mse'",
        ),
        (
            good.replacen("1e-4,0.1", "abc,0.1", 1),
            "is not a finite number",
        ),
        (
            good.replacen("1e-4,0.1", "-1e-4,0.1", 1),
            "is not a finite number",
        ),
        (
            good.replacen("1e-4,0.1", "inf,0.1", 1),
            "is not a finite number",
        ),
        (
            good.replacen("g16c1i4", "g17c1i4", 1),
            "the grid must be even",
        ),
        (
            good.replacen("g16c1i4,240", "g16c1i4,480", 1),
            "the same ticks",
        ),
        (good.replacen("g16c1i4,240", "g16c1i4,0", 1), "a second row"),
        (good.replace("off,", "g16c3i4,"), "no 'off' row"),
        (format!("{HEADER}\n"), "no configuration rows"),
        (format!("{HEADER}\noff,0,1\n"), "3 fields"),
    ];
    for (text, what) in cases {
        let e = format!("{:#}", parse_front(p, &text).unwrap_err());
        assert!(e.starts_with("fronts/bad.csv: "), "{e}");
        assert!(e.contains(what), "{what}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    let missing = Path::new("no/such/front.csv");
    let e = format!("{:#}", read_front(missing, "x.gltf").unwrap_err());
    assert!(
        e.starts_with("no/such/front.csv: no measured front")
            && e.contains("eyelight sweep x.gltf"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[test]
fn the_committed_fronts_are_found_by_scene_and_parse() {
    for scene in ["cornell", "corridor"] {
        let path = front_path_for_scene(&repo(&format!("assets/scenes/{scene}.gltf")));
        assert!(
            path.ends_with(format!("assets/sweeps/{scene}.csv")),
            "{}",
            path.display()
        );
        let f = read_front(&path, scene).unwrap();
        // The default sweep: 22 configurations, off among them.
        assert_eq!(f.configs.len(), 22, "{scene}");
        assert!(choose(f, 0.1).is_ok());
    }
}

#[test]
fn render_with_lpv_auto_states_its_choice_and_refuses_a_missing_front() {
    let out = common::tmp("lpv_auto", "cornell_auto.exr");
    let scene = repo("assets/scenes/cornell.gltf");
    let o = common::eyelight(&[
        "render",
        scene.to_str().unwrap(),
        out.to_str().unwrap(),
        "--size",
        "32x24",
        "--lpv",
        "auto",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let front = read_front(&front_path_for_scene(&scene), "cornell").unwrap();
    let want = choose(front, 0.1).unwrap();
    assert!(stdout.contains("budget: HDR relative MSE ≤"), "{stdout}");
    assert!(
        stdout.contains(&format!("chosen: {},", want.config().name))
            && stdout.contains(&format!("(--lpv auto: {})", want.config().name)),
        "{stdout}"
    );
    assert!(out.exists());

    let missing = common::tmp("lpv_auto", "none.csv");
    let o = common::eyelight(&[
        "render",
        scene.to_str().unwrap(),
        common::tmp("lpv_auto", "never.exr").to_str().unwrap(),
        "--size",
        "32x24",
        "--lpv",
        "auto",
        "--lpv-front",
        missing.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains(missing.to_str().unwrap()) && e.contains("no measured front"),
        "{e}"
    );
    assert!(!common::tmp("lpv_auto", "never.exr").exists());

    let msg = common::refused(
        "lpv_auto",
        "render",
        &scene,
        "both.exr",
        &["--lpv", "auto", "--lpv-cells", "16"],
    );
    assert!(msg.contains("--lpv-cells"), "{msg}");
}

#[test]
fn a_scenario_with_gi_auto_parses_resolves_and_runs_a_few_ticks() {
    let dir = common::tmp("lpv_auto", "scenario");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("auto.ron");
    let scene = repo("assets/scenes/cornell.gltf");
    std::fs::write(
        &scenario,
        format!(
            "(scene: {:?}, duration: 1.0, step_ns: 100000000, resolution: (32, 24),\n stages: (renderer: (gi: Auto, lpv_budget: 0.1)))",
            scene.to_str().unwrap()
        ),
    )
    .unwrap();
    let (mut s, _) = eyelight::world::load(&scenario).unwrap();
    assert_eq!(s.stages.renderer.gi, eyelight::scene::scenario::Gi::Auto);
    let c = eyelight::lpv_auto::resolve_scenario(&scenario, &mut s)
        .unwrap()
        .unwrap();
    let r = &s.stages.renderer;
    match &c.config().gi {
        Some(g) => {
            assert_eq!(r.gi, eyelight::scene::scenario::Gi::Lpv);
            assert_eq!(
                (r.grid, r.cascades, r.iterations, r.occlusion, r.dampening),
                (
                    g.config.resolution,
                    g.config.cascades,
                    g.propagation.iterations,
                    g.propagation.occlusion,
                    g.lookup.dampen
                )
            );
        }
        None => assert_eq!(r.gi, eyelight::scene::scenario::Gi::Off),
    }

    let out = dir.join("run");
    let o = common::eyelight(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--ticks",
        "3",
        "--size",
        "32x24",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("lpv_auto.txt")).unwrap();
    assert!(
        report.contains(&format!("chosen: {},", c.config().name)),
        "{report}"
    );
    assert!(stdout.contains(report.trim()), "{stdout}");
    let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    assert_eq!(stats.lines().count(), 4, "{stats}");

    // A budget without Auto is refused when the scenario loads.
    std::fs::write(
        &scenario,
        format!(
            "(scene: {:?}, duration: 1.0, stages: (renderer: (gi: Lpv, lpv_budget: 0.1)))",
            scene.to_str().unwrap()
        ),
    )
    .unwrap();
    let e = format!("{:#}", eyelight::world::load(&scenario).unwrap_err());
    assert!(e.contains("lpv_budget") && e.lines().count() == 1, "{e}");
}
