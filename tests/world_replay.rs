//! Contract: a walkthrough can be stopped and resumed without a trace, every
//! committed scenario runs, and the world's temporal behaviour has the
//! properties an observer relies on.
//!
//! - `eyelight run --snapshot-at k` then `--resume` from that snapshot in a
//!   fresh process writes the same bytes as the uninterrupted run: frames
//!   after k, `stats.csv` (digests included), `contact.png`,
//!   `adaptation.png`, `preview.png` (an APNG with one frame per preview
//!   tick). The scenario is chosen so that adaptation and white balance are
//!   both in motion at tick k: a snapshot that lost any of their state
//!   would show.
//! - A snapshot that is not one, is truncated or damaged, or belongs to
//!   another scenario fails with one line naming the file.
//! - Every scenario in `assets/scenarios/` runs a few ticks through the CLI.
//! - Property tests (proptest, generated camera paths, dimmer tracks, light
//!   switches and cuts over the Cornell box, the flat test renderer): see
//!   each property's comment.

mod common;

use std::path::{Path, PathBuf};

use eyelight::world::flat::FlatRenderer;
use eyelight::world::{TickRecord, Walkthrough};
use eyelight_scene::scenario::Scenario;
use eyelight_scene::{load_gltf, LoadOptions, Scene};
use proptest::prelude::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run_ok(args: &[&str]) -> String {
    let o = common::eyelight(args);
    assert!(
        o.status.success(),
        "eyelight {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The one error line of a failing run.
fn run_err(args: &[&str]) -> String {
    let o = common::eyelight(args);
    assert!(!o.status.success(), "eyelight {args:?} succeeded");
    let e = String::from_utf8_lossy(&o.stderr).trim().to_owned();
    assert_eq!(e.lines().count(), 1, "not one line: {e}");
    e
}

/// A scenario file in `dir` over the orange room: the lamp turns from
/// 6500 K to 2000 K at 0.1 s and dims to a tenth over 0.1-0.6 s, so at
/// 0.5 s the eye is adapting and the white balance drifting.
fn moving_scenario(dir: &Path) -> PathBuf {
    let scene = root().join("assets/scenes/orange_room.gltf");
    let text = format!(
        "(scene: {:?}, duration: 1.0, resolution: (24, 14), \
         lights: [(light: \"lamp\", \
           color: [(t: 0.0, value: Kelvin(6500.0), interp: Step), (t: 0.1, value: Kelvin(2000.0))], \
           dimmer: [(t: 0.1, value: 1.0), (t: 0.6, value: 0.1)])], \
         stages: (adaptation: (model: \"ledda\"), tonemap: (operator: \"reinhard\"), \
                  white_balance: (estimator: \"grey-world\")))",
        scene.display().to_string()
    );
    let f = dir.join("moving.ron");
    std::fs::write(&f, text).unwrap();
    f
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_snapshot_and_resume_equal_the_uninterrupted_run_byte_for_byte() {
    let base = common::tmp("replay", "snap");
    std::fs::create_dir_all(&base).unwrap();
    let sc = moving_scenario(&base);
    let (full, cut, resumed) = (base.join("full"), base.join("cut"), base.join("resumed"));
    let common_args = |out: &Path| -> Vec<String> {
        [
            sc.to_str().unwrap(),
            "--renderer",
            "flat",
            "--size",
            "24x14",
            "--every",
            "7",
            "--out",
            out.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let a: Vec<String> = common_args(&full);
    let mut args = vec!["run"];
    args.extend(a.iter().map(String::as_str));
    run_ok(&args);
    // The run with a snapshot after tick 30 (0.5 s) writes the same outputs.
    let b: Vec<String> = common_args(&cut);
    let mut args = vec!["run"];
    args.extend(b.iter().map(String::as_str));
    args.extend(["--snapshot-at", "30"]);
    let summary = run_ok(&args);
    let snap = cut.join("snapshot_00030.eyesnap");
    assert!(summary.contains("snapshot_00030.eyesnap"), "{summary}");
    // A fresh process resumes from the snapshot alone into an empty folder.
    let summary = run_ok(&[
        "run",
        "--resume",
        snap.to_str().unwrap(),
        "--out",
        resumed.to_str().unwrap(),
    ]);
    assert!(summary.contains("resumed at tick 31"), "{summary}");

    let got = files(&resumed);
    let want: Vec<String> = files(&full)
        .into_iter()
        .filter(|f| {
            f.strip_prefix("frame_")
                .and_then(|t| t[..5].parse::<u64>().ok())
                .is_none_or(|t| t > 30)
        })
        .collect();
    assert_eq!(got, want, "the resumed run's files");
    assert!(got.contains(&"frame_00035.exr".to_owned()));
    for f in &got {
        if [
            "timings.csv",
            "frame_times.png",
            "frame_times.svg",
            "report.html",
        ]
        .contains(&f.as_str())
        {
            continue; // wall times
        }
        let (x, y) = (
            std::fs::read(full.join(f)).unwrap(),
            std::fs::read(resumed.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs after the resume");
        let z = std::fs::read(cut.join(f)).unwrap();
        assert!(x == z, "{f} differs with a snapshot taken");
    }
    // stats.csv: one deterministic row per tick (no wall times), and the
    // state is in motion at the snapshot: the adaptation and the white
    // move from tick 30 to 31.
    let stats = std::fs::read_to_string(full.join("stats.csv")).unwrap();
    let rows: Vec<Vec<&str>> = stats.lines().map(|l| l.split(',').collect()).collect();
    // 1 s at 16 666 667 ns: ⌊10⁹ / step⌋ + 1 = 60 ticks.
    assert_eq!(rows.len(), 1 + 60);
    assert!(!rows[0].iter().any(|h| h.ends_with("_ms")), "{:?}", rows[0]);
    let col = |name: &str| rows[0].iter().position(|h| *h == name).unwrap();
    for c in ["cone_cd_m2", "white_x"] {
        assert_ne!(
            rows[31][col(c)],
            rows[32][col(c)],
            "{c} holds at the snapshot"
        );
    }
    let timings = std::fs::read_to_string(resumed.join("timings.csv")).unwrap();
    assert_eq!(timings.lines().count(), 1 + 60);

    // The preview is an APNG with a frame every 6 ticks (0, 6, …, 54),
    // shown 100 ms each, the first being the first display frame.
    let png = std::fs::read(full.join("preview.png")).unwrap();
    let mut dec = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let actl = dec.info().animation_control.unwrap();
    assert_eq!(actl.num_frames, 10);
    let fctl = dec.info().frame_control.unwrap();
    assert_eq!(fctl.delay_num as f64 / fctl.delay_den as f64, 0.1);
    let mut buf = vec![0; dec.output_buffer_size().unwrap()];
    dec.next_frame(&mut buf).unwrap();
    let first = image::open(full.join("frame_00000.png")).unwrap().to_rgb8();
    assert_eq!(buf, first.into_raw());
}

#[test]
fn a_bad_snapshot_fails_with_one_line_naming_it() {
    let base = common::tmp("replay", "bad");
    std::fs::create_dir_all(&base).unwrap();
    let sc = moving_scenario(&base);
    let out = base.join("a");
    run_ok(&[
        "run",
        sc.to_str().unwrap(),
        "--renderer",
        "flat",
        "--size",
        "8x5",
        "--ticks",
        "6",
        "--snapshot-at",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let snap = out.join("snapshot_00002.eyesnap");
    let bytes = std::fs::read(&snap).unwrap();
    let resume = |f: &Path| run_err(&["run", "--resume", f.to_str().unwrap()]);
    // Not a snapshot.
    let e = resume(&out.join("stats.csv"));
    assert!(
        e.contains("stats.csv") && e.contains("not an eyelight snapshot"),
        "{e}"
    );
    // Truncated.
    let t = base.join("truncated.eyesnap");
    std::fs::write(&t, &bytes[..bytes.len() / 2]).unwrap();
    let e = resume(&t);
    assert!(
        e.contains("truncated.eyesnap") && e.contains("truncated"),
        "{e}"
    );
    // Damaged.
    let mut d = bytes.clone();
    let at = d.len() - 3;
    d[at] ^= 0x40;
    let f = base.join("damaged.eyesnap");
    std::fs::write(&f, &d).unwrap();
    let e = resume(&f);
    assert!(
        e.contains("damaged.eyesnap") && e.contains("checksum"),
        "{e}"
    );
    // Of another scenario.
    let other = root().join("assets/scenarios/cornell.ron");
    let e = run_err(&[
        "run",
        other.to_str().unwrap(),
        "--resume",
        snap.to_str().unwrap(),
    ]);
    assert!(
        e.contains("snapshot_00002.eyesnap") && e.contains("made from"),
        "{e}"
    );
    // A snapshot tick outside the run.
    let e = run_err(&[
        "run",
        sc.to_str().unwrap(),
        "--renderer",
        "flat",
        "--ticks",
        "6",
        "--snapshot-at",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("--snapshot-at 9"), "{e}");
}

#[test]
fn every_committed_scenario_runs() {
    let dir = root().join("assets/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let f = entry.unwrap().path();
        if f.extension().is_none_or(|e| e != "ron") {
            continue;
        }
        let out = common::tmp("replay", &format!("scenario-{n}"));
        run_ok(&[
            "run",
            f.to_str().unwrap(),
            "--renderer",
            "flat",
            "--size",
            "16x9",
            "--ticks",
            "3",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stats = std::fs::read_to_string(out.join("stats.csv")).unwrap();
        assert_eq!(stats.lines().count(), 4, "{}", f.display());
        assert!(out.join("preview.png").is_file(), "{}", f.display());
        n += 1;
    }
    assert!(n >= 5, "only {n} scenarios in {}", dir.display());
}

// ---- properties over generated scenarios ---------------------------------

fn cornell() -> Scene {
    load_gltf(
        &root().join("assets/scenes/cornell.gltf"),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene
}

/// Run `text` (a scenario over the Cornell box) with the flat renderer at
/// 6×4: every tick's record and display frame.
fn run_text(text: &str, scene: &Scene) -> Vec<(TickRecord, Vec<[u8; 3]>)> {
    let sc = Scenario::parse(text, Path::new("generated.ron")).unwrap();
    let ticks = sc.ticks();
    let mut w = Walkthrough::new(
        sc,
        scene.clone(),
        Box::new(FlatRenderer {
            width: 6,
            height: 4,
        }),
    )
    .unwrap();
    (0..ticks)
        .map(|_| {
            let r = w.step().unwrap();
            (r, w.displayed().pixels.clone())
        })
        .collect()
}

const MODELS: [&str; 5] = ["exponential", "krawczyk", "pattanaik", "ledda", "engine"];

/// A camera key inside the box, 0.15-0.6 m from its ceiling light.
fn position() -> impl Strategy<Value = (f64, f64, f64)> {
    (0.1f64..0.45, 0.0f64..0.35, 0.0f64..0.5)
}

fn scene_path() -> String {
    root()
        .join("assets/scenes/cornell.gltf")
        .display()
        .to_string()
}

/// Scenario text: camera keys at 0, 0.5, 1 s (smooth), a dimmer track,
/// optional switches and cuts, a model; `step_ns` the tick.
fn text_of(
    keys: &[(f64, f64, f64)],
    dimmer: &[f64],
    switches: &str,
    cuts: &[f64],
    model: &str,
    step_ns: u64,
) -> String {
    let cam: Vec<String> = keys
        .iter()
        .enumerate()
        .map(|(i, p)| {
            format!(
                "(t: {}, position: ({}, {}, {}), aim: LookAt((0.278, 0.273, 0.28)), interp: Smooth)",
                i as f64 * 0.5,
                p.0,
                p.1,
                p.2 - 0.8
            )
        })
        .collect();
    let dim: Vec<String> = dimmer
        .iter()
        .enumerate()
        .map(|(i, v)| format!("(t: {}, value: {v}, interp: Smooth)", i as f64 * 0.5))
        .collect();
    let cuts: Vec<String> = cuts.iter().map(|c| c.to_string()).collect();
    format!(
        "(scene: {:?}, duration: 1.0, step_ns: {step_ns}, resolution: (6, 4), \
         camera: (keys: [{}]), cuts: [{}], \
         lights: [(light: \"ceiling_light\", events: [{switches}], dimmer: [{}])], \
         stages: (adaptation: (model: {model:?}), tonemap: (operator: \"reinhard\"), \
                  white_balance: (estimator: \"grey-world\")))",
        scene_path(),
        cam.join(", "),
        cuts.join(", "),
        dim.join(", ")
    )
}

/// The largest change of any display code from one tick to the next.
fn max_step(rows: &[(TickRecord, Vec<[u8; 3]>)]) -> u8 {
    rows.windows(2)
        .flat_map(|w| {
            w[0].1
                .iter()
                .zip(&w[1].1)
                .flat_map(|(a, b)| (0..3).map(move |c| a[c].abs_diff(b[c])))
        })
        .max()
        .unwrap_or(0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// A static scene (one camera key, a constant dimmer, no events):
    /// every tick displays the first tick's frame, for any model.
    #[test]
    fn a_static_scene_gives_identical_display_frames(
        p in position(), level in 0.05f64..2.0, m in 0usize..5,
    ) {
        let scene = cornell();
        let rows = run_text(&text_of(&[p], &[level], "", &[], MODELS[m], 16_666_667), &scene);
        for (r, px) in &rows[1..] {
            prop_assert_eq!(px, &rows[0].1, "tick {}", r.tick);
        }
    }

    /// A smooth change (smooth camera keys and dimmer, no switch, no cut)
    /// has a bounded display change per second: the largest per-tick change
    /// at 120 Hz is about half that at 60 Hz, as for any change whose rate
    /// is bounded, while a flicker (an alternation from frame to frame)
    /// would not shrink with the step. With the true changes `c₆₀ ≈ 2·c₁₂₀`
    /// and each displayed difference within one code of the true one
    /// (8-bit rounding), `m₁₂₀ ≤ (m₆₀ + 1)/2 + 1`. Cases whose largest
    /// 60 Hz step is under 4 codes are set aside (too small to tell). A cut
    /// snaps: the cut tick is adapted to its own frame, as tick 0 is (cone
    /// level = the frame's adapting luminance for the exponential model,
    /// whose fixed point that is).
    #[test]
    fn a_smooth_change_is_bounded_per_second_and_a_cut_snaps(
        keys in prop::collection::vec(position(), 3),
        dimmer in prop::collection::vec(0.01f64..5.0, 3),
        cut in 0.3f64..0.9,
    ) {
        let scene = cornell();
        let at = |step| run_text(&text_of(&keys, &dimmer, "", &[], "exponential", step), &scene);
        let (r60, r120) = (at(16_666_667), at(8_333_333));
        let (m60, m120) = (max_step(&r60), max_step(&r120));
        prop_assume!(m60 >= 4);
        prop_assert!(
            (m120 as f64) <= (m60 as f64 + 1.0) / 2.0 + 1.0,
            "largest step {m120} codes at 120 Hz, {m60} at 60 Hz"
        );
        let rows = run_text(&text_of(&keys, &dimmer, "", &[cut], "exponential", 16_666_667), &scene);
        let c = rows.iter().position(|(r, _)| r.cut).expect("a cut tick");
        let r = &rows[c].0;
        prop_assert!((r.eye.cone / r.measurement.adapting - 1.0).abs() < 1e-12);
        prop_assert!((rows[0].0.eye.cone / rows[0].0.measurement.adapting - 1.0).abs() < 1e-12);
    }

    /// 60 Hz and 120 Hz agree at equal times, within a tolerance derived
    /// from the model. The exponential model's step is the exact solution
    /// of `dx/dt = (g − x)/τ` (`x = ln A`, `g` the ln adapting luminance of the
    /// tick's frame, held over the step; `τ` 0.5 s brightening, 2 s
    /// darkening). A 60 Hz step is therefore two 120 Hz half-steps towards
    /// the same `g₆₀(k)` (the solution never crosses `g`, so the branch of
    /// `τ` holds), while the 120 Hz run steps towards `g₁₂₀(2k−1)`, then
    /// `g₁₂₀(2k)`. One step `x ← g + (x − g)·e^(−h/τ)` is non-decreasing in
    /// `x` and in `g` and moves with them (`f(x + c, g + c) = f(x, g) + c`),
    /// hence non-expansive in the largest difference: with both runs adapted
    /// to the same first frame, `|x₆₀(k) − x₁₂₀(2k)| ≤ max over j ≤ k of
    /// |g₆₀(j) − g₁₂₀(2j−1)| and |g₆₀(j) − g₁₂₀(2j)|`, the stimulus's own
    /// change over half a 60 Hz step (the clocks, 16 666 667 ns against
    /// 2 × 8 333 333 ns, drift 1 ns a tick, inside those differences; 1e-9
    /// covers rounding).
    #[test]
    fn sixty_and_one_twenty_hertz_agree_within_the_hold_error(
        keys in prop::collection::vec(position(), 3),
        dimmer in prop::collection::vec(0.05f64..2.0, 3),
    ) {
        let scene = cornell();
        let at = |step| run_text(&text_of(&keys, &dimmer, "", &[], "exponential", step), &scene);
        let (r60, r120) = (at(16_666_667), at(8_333_333));
        let g = |r: &TickRecord| r.measurement.adapting.ln();
        let mut tol: f64 = 0.0;
        for (k, (r, _)) in r60.iter().enumerate() {
            let Some((s, _)) = r120.get(2 * k) else { break };
            tol = tol.max((g(r) - g(s)).abs());
            if k > 0 {
                tol = tol.max((g(r) - g(&r120[2 * k - 1].0)).abs());
            }
            let d = (r.eye.cone.ln() - s.eye.cone.ln()).abs();
            prop_assert!(
                d <= tol + 1e-9,
                "t = {} s: |Δ ln A| = {d:.3e} > {tol:.3e}",
                r.t_ns as f64 * 1e-9
            );
        }
        prop_assert!(tol > 0.0, "the stimulus never changed");
    }

    /// The adaptation never overshoots the stimulus it follows: each tick
    /// moves the cone level from where it was towards the frame's
    /// adapting luminance and never past it, under generated switches,
    /// dimmer tracks and camera paths, for the models that follow it (the
    /// engine model follows the metered exposure instead).
    #[test]
    fn adaptation_never_overshoots_its_stimulus(
        keys in prop::collection::vec(position(), 3),
        dimmer in prop::collection::vec(0.05f64..2.0, 3),
        off in 0.1f64..0.5, on in 0.55f64..0.95, m in 0usize..4,
    ) {
        let scene = cornell();
        let switches = format!("Off({off}), On({on})");
        let rows = run_text(&text_of(&keys, &dimmer, &switches, &[], MODELS[m], 16_666_667), &scene);
        for w in rows.windows(2) {
            let (a, s, b) = (w[0].0.eye.cone, w[1].0.measurement.adapting, w[1].0.eye.cone);
            let (lo, hi) = (a.min(s), a.max(s));
            let slack = 1e-9 * hi;
            prop_assert!(
                b >= lo - slack && b <= hi + slack,
                "{} tick {}: cone {b} outside [{lo}, {hi}] (was {a}, stimulus {s})",
                MODELS[m], w[1].0.tick
            );
        }
    }
}
