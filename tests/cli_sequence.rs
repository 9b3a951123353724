//! Contract: `eyelight sequence` runs frames through adaptation, white
//! balance and tone mapping tick by tick: the adaptation follows a change
//! of light over time (not at once), a camera cut snaps it, the run replays
//! byte for byte, and bad frames or arguments are one clear error line. The
//! operator options are `eyelight tonemap`'s: one that the operator reads
//! changes the frames, one it does not read is refused (exit status 2,
//! nothing written, not even the output folder). `--gpu` gives the CPU's
//! frames to within 1e-4 of the display value and its state.csv to its
//! printed digits (1e-5 relative), every model (engine's histogram
//! metering included), and refuses an operator the GPU passes lack in one
//! line.

mod common;

fn shared_str(name: &str) -> String {
    common::shared(name).display().to_string()
}

use std::path::PathBuf;

/// (cone adaptation, stimulus, wb_x) of every row.
fn rows(dir: &std::path::Path) -> Vec<(f64, f64, String)> {
    let csv = std::fs::read_to_string(dir.join("state.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (c, s, w) = (col("cone_cd_m2"), col("stimulus_cd_m2"), col("wb_x"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[c].parse().unwrap(),
                f[s].parse().unwrap(),
                f[w].to_string(),
            )
        })
        .collect()
}

#[test]
fn adaptation_follows_a_change_of_light_over_time_and_replays_exactly() {
    let (garden, desk) = (shared_str("Garden.exr"), shared_str("Desk.exr"));
    let runs: Vec<PathBuf> = ["a", "b"]
        .iter()
        .map(|n| common::tmp("cli-sequence", n))
        .collect();
    for dir in &runs {
        let o = common::eyelight(&[
            "sequence",
            &format!("{desk}@4"),
            &format!("{garden}@8"),
            "--hz",
            "10",
            "--model",
            "exponential",
            "--op",
            "reinhard",
            "--balance",
            "grey-world",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let r = rows(&runs[0]);
    assert_eq!(r.len(), 12);
    assert!(runs[0].join("frame_00011.png").is_file() && runs[0].join("adaptation.png").is_file());
    // Adapted to Desk for the first four frames, then moving toward Garden, monotonically, not at once.
    let (desk_l, garden_l) = (r[0].1, r[4].1);
    assert!(((r[3].0 - desk_l) / desk_l).abs() < 1e-6);
    let toward_garden: Vec<f64> = r[4..].iter().map(|x| x.0).collect();
    let up = garden_l > desk_l;
    for w in toward_garden.windows(2) {
        assert!(
            if up { w[1] >= w[0] } else { w[1] <= w[0] },
            "{toward_garden:?}"
        );
    }
    assert!(
        ((toward_garden[0] - garden_l) / garden_l).abs() > 0.05,
        "not instant"
    );
    assert!(
        r.iter()
            .all(|x| !x.2.is_empty() && x.2.parse::<f64>().is_ok()),
        "white-balance columns"
    );
    // Twin runs are byte-identical.
    for f in ["state.csv", "frame_00007.png", "adaptation.png"] {
        assert_eq!(
            std::fs::read(runs[0].join(f)).unwrap(),
            std::fs::read(runs[1].join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn a_camera_cut_snaps_the_adaptation() {
    let (garden, desk) = (shared_str("Garden.exr"), shared_str("Desk.exr"));
    let dir = common::tmp("cli-sequence", "cut");
    let o = common::eyelight(&[
        "sequence",
        &format!("{desk}@2"),
        &format!("{garden}@2"),
        "--hz",
        "10",
        "--model",
        "ledda",
        "--op",
        "reinhard",
        "--cut-at",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&dir);
    assert!(((r[2].0 - r[2].1) / r[2].1).abs() < 1e-6, "{:?}", r[2]);
    assert!(r.iter().all(|x| x.2.is_empty()));
}

#[test]
fn bad_frames_and_arguments_are_one_clear_error() {
    let dir = common::tmp("cli-sequence", "bad");
    let d = dir.to_str().unwrap();
    for (frames, needle) in [
        ("/nonexistent/x.exr", "/nonexistent/x.exr"),
        (&*format!("{}@0", shared_str("Desk.exr")), "at least 1"),
        (&*shared_str("damaged/memory_DOS_2.1"), "memory_DOS_2.1"),
    ] {
        let o = common::eyelight(&[
            "sequence", frames, "--model", "engine", "--op", "reinhard", "--out", d,
        ]);
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(needle) && err.lines().count() == 1,
            "{err}"
        );
    }
}

#[test]
fn a_tick_rate_whose_frames_outlast_the_longest_run_is_refused() {
    // 1e-7 Hz is a tick of 10⁷ s: three frames would overflow no counter
    // but last 3·10⁷ s; a smaller rate has no tick at all.
    let dir = common::tmp("cli-sequence", "tiny-hz");
    let desk = shared_str("Desk.exr");
    for (hz, needle) in [("1e-7", "more than the 1e7 s"), ("1e-300", "[1e-7, 1e9]")] {
        let o = common::eyelight(&[
            "sequence",
            &format!("{desk}@3"),
            "--hz",
            hz,
            "--model",
            "ledda",
            "--op",
            "reinhard",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{hz}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{hz}: {err}");
        assert!(err.contains(needle), "{hz}: {err}");
    }
}

/// A 16×8 synthetic frame (a luminance ramp from 0.01 to 1000 cd/m²), written once.
fn small_frame() -> String {
    use eyelight_hdr::{write_image, HdrImage, WriteOptions};
    let px = (0..16 * 8)
        .map(|i| [10f32.powf(-2.0 + 5.0 * (i % 16) as f32 / 15.0); 3])
        .collect();
    let path = common::tmp("cli-sequence", "ramp.exr");
    write_image(
        &path,
        &HdrImage::from_pixels(16, 8, px),
        WriteOptions::default(),
    )
    .unwrap();
    path.display().to_string()
}

fn run_sequence(frame: &str, dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sequence",
        frame,
        "--model",
        "exponential",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend(extra);
    common::eyelight(&args)
}

#[test]
fn operator_options_apply_to_the_frames_and_an_inapplicable_one_is_refused() {
    let frame = small_frame();
    let [a, b, c] = ["opt-a", "opt-b", "opt-c"].map(|n| common::tmp("cli-sequence", n));
    let o = run_sequence(&frame, &a, &["--op", "reinhard-local"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run_sequence(&frame, &b, &["--op", "reinhard-local", "--key", "0.36"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = |d: &std::path::Path| std::fs::read(d.join("frame_00000.png")).unwrap();
    assert_ne!(png(&a), png(&b), "--key reaches reinhard-local");
    let e = run_sequence(&frame, &c, &["--op", "durand", "--key", "0.36"]);
    assert_eq!(e.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&e.stderr),
        "error: --key does not apply to --op durand (it is read by: reinhard, reinhard-local, hable, aces, agx, pbr-neutral)\n"
    );
    let e = run_sequence(&frame, &c, &["--op", "naka-rushton", "--locality", "0.5"]);
    assert_eq!(e.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&e.stderr),
        "error: --locality does not apply to --op naka-rushton (it is read by: ledda)\n"
    );
    let e = run_sequence(&frame, &c, &["--op", "reinhard", "--cut-at", "1"]);
    assert_eq!(e.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&e.stderr),
        "error: --cut-at 1: the run's frames are 0 to 0, so no cut would happen\n"
    );
    assert!(!c.exists(), "nothing written");
}

#[test]
fn input_options_share_the_names_of_tonemap() {
    // `--seq-scale` and the other `--seq-` names are gone: `--scale`,
    // `--exposure`, `--calibrate`, `--saturation`, `--gamut` as in `tonemap`.
    let frame = small_frame();
    let [a, b] = ["in-a", "in-b"].map(|n| common::tmp("cli-sequence", n));
    let stimulus = |dir: &std::path::Path, extra: &[&str]| -> f64 {
        let mut args = vec!["--op", "reinhard"];
        args.extend(extra);
        let o = run_sequence(&frame, dir, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(dir.join("state.csv")).unwrap();
        csv.lines()
            .nth(1)
            .unwrap()
            .split(',')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap()
    };
    // Two stops down and twice the scale: half the stimulus.
    let plain = stimulus(&a, &[]);
    let moved = stimulus(&a, &["--exposure", "-2", "--scale", "2"]);
    assert!((moved / plain - 0.5).abs() < 1e-4, "{moved} vs {plain}");
    let e = run_sequence(&frame, &b, &["--op", "reinhard", "--seq-scale", "2"]);
    assert_eq!(e.status.code(), Some(2));
    assert!(!b.exists());
}

/// A `w × h` synthetic frame of coloured patches with edges under the light
/// `light` (RGB, cd/m² scale), written once as `name`.
fn lit_frame(name: &str, light: [f32; 3]) -> String {
    use eyelight_hdr::{write_image, HdrImage, WriteOptions};
    let (w, h) = (48u32, 32u32);
    let patches = [
        [0.8f32, 0.2, 0.1],
        [0.2, 0.7, 0.2],
        [0.1, 0.2, 0.9],
        [0.9, 0.9, 0.2],
        [0.5, 0.5, 0.5],
        [3.0, 2.5, 2.0],
        [0.02, 0.03, 0.02],
    ];
    let px = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let p = patches[((x / 6) + 3 * (y / 6)) as usize % patches.len()];
            let shade = 1.0 + 0.1 * ((x * 7 + y * 3) % 5) as f32;
            [0, 1, 2].map(|k| p[k] * light[k] * shade)
        })
        .collect();
    let path = common::tmp("cli-sequence", name);
    write_image(
        &path,
        &HdrImage::from_pixels(w, h, px),
        WriteOptions::default(),
    )
    .unwrap();
    path.display().to_string()
}

/// The numbers of every row of `state.csv` but the file column.
fn state_numbers(dir: &std::path::Path) -> Vec<Vec<f64>> {
    let csv = std::fs::read_to_string(dir.join("state.csv")).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').filter_map(|f| f.parse().ok()).collect())
        .collect()
}

#[test]
fn gpu_gives_the_cpu_frames_and_state_and_refuses_what_it_lacks() {
    // `--gpu` against the CPU command (the specification): a warm dim
    // frame, then a cool bright one, with a cut; temporal white balance by
    // a filtered and an unfiltered estimator; operators that read the
    // scotopic log-average and the per-frame tables; the engine model's
    // histogram metering of the GPU histogram.
    let warm = lit_frame("warm.exr", [12.0, 9.0, 4.0]);
    let cool = lit_frame("cool.exr", [300.0, 400.0, 600.0]);
    let cases: [&[&str]; 4] = [
        &[
            "--op",
            "reinhard",
            "--model",
            "exponential",
            "--balance",
            "grey-edge",
        ],
        &[
            "--op",
            "mesopic",
            "--model",
            "pattanaik",
            "--balance",
            "white-patch",
        ],
        &["--op", "agx", "--model", "krawczyk", "--cut-at", "4"],
        &[
            "--op",
            "hable",
            "--model",
            "engine",
            "--balance",
            "grey-world",
        ],
    ];
    for (k, case) in cases.iter().enumerate() {
        let [cpu, gpu] =
            ["cpu", "gpu"].map(|n| common::tmp("cli-sequence", &format!("gpu-{n}-{k}")));
        for (dir, gpu_flag) in [(&cpu, false), (&gpu, true)] {
            let mut args = vec![
                "sequence",
                &warm,
                "--hz",
                "10",
                "--exr",
                "--out",
                dir.to_str().unwrap(),
            ];
            let held = format!("{cool}@5");
            args.insert(2, &held);
            args.extend(*case);
            if gpu_flag {
                args.push("--gpu");
            }
            let o = common::eyelight(&args);
            assert!(
                o.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        let (a, b) = (state_numbers(&cpu), state_numbers(&gpu));
        assert_eq!(a.len(), 6);
        for (ra, rb) in a.iter().zip(&b) {
            assert_eq!(ra.len(), rb.len(), "{case:?}: {ra:?} vs {rb:?}");
            for (x, y) in ra.iter().zip(rb) {
                // CSV values are printed to 6 decimals or 7 significant digits.
                let tol = 1e-5 * x.abs().max(y.abs()) + 2e-6;
                assert!((x - y).abs() <= tol, "{case:?}: {ra:?} vs {rb:?}");
            }
        }
        for f in 0..6 {
            let name = format!("frame_{f:05}.exr");
            let read = |d: &std::path::Path| {
                eyelight_hdr::read_image(&d.join(&name), &eyelight_hdr::ReadOptions::default())
                    .unwrap()
                    .pixels
            };
            let worst = read(&cpu)
                .iter()
                .zip(&read(&gpu))
                .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
                .fold(0.0f32, f32::max);
            eprintln!("{case:?} {name}: max abs display difference {worst:.2e}");
            assert!(
                worst <= 1e-4,
                "{case:?} {name}: max abs display difference {worst}"
            );
        }
    }
    // Every operator has GPU passes (systems/gpu-visual/tests/visual.rs checks
    // GPU_OPERATORS against OPERATORS), so no operator is refused by name;
    // what the GPU path refuses is frames it cannot map.
    let dir = common::tmp("cli-sequence", "gpu-refused");
    // Frames of two sizes: one error line naming the frame.
    let e = common::eyelight(&[
        "sequence",
        &warm,
        &small_frame(),
        "--op",
        "reinhard",
        "--model",
        "exponential",
        "--out",
        dir.to_str().unwrap(),
        "--gpu",
    ]);
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(!e.status.success() && msg.lines().count() == 1, "{msg}");
    assert!(
        msg.contains("ramp.exr") && msg.contains("one size"),
        "{msg}"
    );
}

/// [`lit_frame`] stored premultiplied with a coverage that runs from 0
/// (pure emission: the stored RGB is kept) through edges to 1.
fn lit_frame_with_alpha(name: &str, light: [f32; 3]) -> String {
    use eyelight_hdr::{read_image, write_image, ReadOptions, WriteOptions};
    let plain = lit_frame(&format!("plain-{name}"), light);
    let mut img = read_image(std::path::Path::new(&plain), &ReadOptions::default()).unwrap();
    let w = img.width;
    let alpha: Vec<f32> = (0..img.pixels.len() as u32)
        .map(|i| [0.0f32, 0.1, 0.5, 1.0, 1.0, 1.0][((i % w) / 8) as usize % 6])
        .collect();
    for (p, &a) in img.pixels.iter_mut().zip(&alpha) {
        if a > 0.0 {
            *p = p.map(|c| c * a);
        }
    }
    img.alpha = Some(alpha);
    let path = common::tmp("cli-sequence", name);
    write_image(&path, &img, WriteOptions::default()).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn gpu_maps_frames_with_alpha_as_the_cpu_does() {
    // Premultiplied frames: the CPU maps the straight colour and
    // premultiplies again (Pipeline::run_premultiplied); `--gpu` must give
    // the same frames and state, a global and a local operator, with a
    // temporal white balance.
    let warm = lit_frame_with_alpha("warm-alpha.exr", [12.0, 9.0, 4.0]);
    let cool = lit_frame_with_alpha("cool-alpha.exr", [300.0, 400.0, 600.0]);
    let held = format!("{cool}@3");
    for (k, op) in ["reinhard", "reinhard-local"].iter().enumerate() {
        let [cpu, gpu] =
            ["cpu", "gpu"].map(|n| common::tmp("cli-sequence", &format!("alpha-{n}-{k}")));
        for (dir, gpu_flag) in [(&cpu, false), (&gpu, true)] {
            let mut args = vec![
                "sequence",
                &warm,
                &held,
                "--hz",
                "10",
                "--exr",
                "--op",
                op,
                "--model",
                "exponential",
                "--balance",
                "grey-world",
                "--out",
                dir.to_str().unwrap(),
            ];
            if gpu_flag {
                args.push("--gpu");
            }
            let o = common::eyelight(&args);
            assert!(
                o.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        let (a, b) = (state_numbers(&cpu), state_numbers(&gpu));
        assert_eq!(a.len(), 4);
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                let tol = 1e-5 * x.abs().max(y.abs()) + 2e-6;
                assert!((x - y).abs() <= tol, "{op}: {ra:?} vs {rb:?}");
            }
        }
        // The GPU visual system's stated tolerances: 1e-4 for the global
        // operators, 1e-3 for the local ones (systems/gpu-visual/tests).
        let tol = if k == 0 { 1e-4 } else { 1e-3 };
        for f in 0..4 {
            let name = format!("frame_{f:05}.exr");
            let read = |d: &std::path::Path| {
                eyelight_hdr::read_image(&d.join(&name), &eyelight_hdr::ReadOptions::default())
                    .unwrap()
            };
            let (c, g) = (read(&cpu), read(&gpu));
            let worst = c
                .pixels
                .iter()
                .zip(&g.pixels)
                .flat_map(|(p, q)| (0..3).map(move |i| (p[i] - q[i]).abs()))
                .fold(0.0f32, f32::max);
            assert!(
                worst <= tol,
                "{op} {name}: max abs display difference {worst}"
            );
        }
    }
}

#[test]
fn a_frame_with_alpha_is_metered_as_its_surface() {
    // One grey surface of 50 cd/m² stored premultiplied at coverage 1, 0.5
    // and 0.1 (rows): its straight colour is 50 cd/m² everywhere, so the
    // stimulus is 50 cd/m² (not the coverage-weighted 26.7), on the CPU
    // and with `--gpu`; the display is premultiplied by it again.
    use eyelight_hdr::{write_image, HdrImage, WriteOptions};
    let (w, h) = (12u32, 9u32);
    let alpha: Vec<f32> = (0..w * h)
        .map(|i| [1.0, 0.5, 0.1][(i / w / 3) as usize])
        .collect();
    let mut img = HdrImage::from_pixels(w, h, alpha.iter().map(|&a| [50.0 * a; 3]).collect());
    img.alpha = Some(alpha.clone());
    let input = common::tmp("cli-sequence", "surface-alpha.exr");
    write_image(&input, &img, WriteOptions::default()).unwrap();
    for gpu in [false, true] {
        let dir = common::tmp("cli-sequence", &format!("surface-alpha-{gpu}"));
        let mut args = vec![
            "sequence",
            input.to_str().unwrap(),
            "--hz",
            "10",
            "--exr",
            "--op",
            "reinhard",
            "--model",
            "exponential",
            "--out",
            dir.to_str().unwrap(),
        ];
        if gpu {
            args.push("--gpu");
        }
        let o = common::eyelight(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows = state_numbers(&dir);
        let stimulus = rows[0][1];
        assert!(
            (stimulus - 50.0).abs() < 50.0 * 1e-4,
            "gpu {gpu}: stimulus {stimulus}"
        );
        let out = eyelight_hdr::read_image(
            &dir.join("frame_00000.exr"),
            &eyelight_hdr::ReadOptions::default(),
        )
        .unwrap();
        // The frames are the result over black: no alpha channel, the
        // surface's one display value times its coverage.
        assert!(out.alpha.is_none(), "gpu {gpu}");
        let full = out.pixels[0][1];
        for (p, &a) in out.pixels.iter().zip(&alpha) {
            assert!((p[1] - full * a).abs() < 1e-5, "gpu {gpu}, A {a}: {p:?}");
        }
    }
}
