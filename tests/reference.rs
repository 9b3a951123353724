//! Contract: on every committed scene, the path tracer's direct term and
//! the GPU renderer's direct light (`--gi off`) are the same frame up to
//! how each finds shadows (exact rays against 3×3-filtered shadow maps):
//! the frames' mean luminances agree within 2 %, and at most 6 % of the
//! lit pixels differ by more than 5 % — the penumbra and silhouette pixels
//! (4.0 % in the atrium, whose sun's orthographic shadow map spans the whole
//! scene; under 3 % elsewhere).
//! Both sample each pixel at its centre; the reference's direct term is
//! then exact (next-event estimation of punctual lights, no randomness).
//! The figures per scene are printed (`--nocapture`).
//!
//! And `eyelight reference`: it writes the frame, its indirect term and its
//! variance (indirect ≤ total, variance ≥ 0, the indirect term of the
//! Cornell box non-zero); an option that does not apply to the input is
//! refused with exit status 2 and nothing written; a tick past a
//! scenario's end is one error line.
//!
//! And `eyelight sweep`: a tiny sweep of the Cornell box writes sweep.csv
//! (its header, one row per configuration), sweep.png and sweep.md; `gi
//! off` has the indirect relative MSE of a black indirect term, exactly 1,
//! and a larger one than the default LPV (which adds the light the walls
//! bounce onto each other); the front the CSV marks is non-empty and no
//! configuration of the CSV dominates one on it; `--ticks` with a glTF file
//! is refused with exit status 2.

mod common;

use std::path::Path;

use eyelight::reference::reference_of;
use eyelight::renderer::{FrameInputs, GpuRenderer, ObjectIndex, Renderer};
use eyelight_reference::Options;
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions, Scene};

const W: u32 = 96;
const H: u32 = 64;

fn luminance(p: &[f32; 3]) -> f64 {
    0.2126390059 * p[0] as f64 + 0.7151686788 * p[1] as f64 + 0.0721923154 * p[2] as f64
}

/// The GPU renderer's frame of `inputs` and the path tracer's direct term
/// of the same frame (one sample at each pixel centre).
fn gpu_and_reference_direct(
    gpu: &mut GpuRenderer,
    scene: &Scene,
    inputs: &FrameInputs,
) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    let g = gpu.render(inputs).unwrap().pixels;
    let options = Options {
        jitter: false,
        ..Options::default()
    };
    let mut r = reference_of(scene, inputs, W, H, options).unwrap();
    r.add_samples(1);
    (g, r.direct())
}

#[test]
fn the_reference_direct_term_matches_the_gpu_direct_light_on_every_scene() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "gltf"))
        .collect();
    names.sort();
    assert!(names.len() >= 5, "{names:?}");
    let mut failures = Vec::new();
    for path in names {
        let scene = load_gltf(&path, &LoadOptions::default()).unwrap().scene;
        let inputs = FrameInputs {
            camera: scene.cameras[0].clone(),
            lights: scene.lights.clone(),
            objects: vec![ObjectPose::IDENTITY; ObjectIndex::of(&scene).names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        let mut gpu = GpuRenderer::with_gi(&scene, W, H, None).unwrap();
        let (g, c) = gpu_and_reference_direct(&mut gpu, &scene, &inputs);
        let (mg, mc) = (
            g.iter().map(luminance).sum::<f64>() / g.len() as f64,
            c.iter().map(luminance).sum::<f64>() / c.len() as f64,
        );
        let lit: Vec<(f64, f64)> = g
            .iter()
            .zip(&c)
            .map(|(a, b)| (luminance(a), luminance(b)))
            .filter(|&(a, b)| a.max(b) > 1e-3 * mc)
            .collect();
        let off = lit
            .iter()
            .filter(|&&(a, b)| (a - b).abs() > 0.05 * a.max(b))
            .count() as f64
            / lit.len() as f64;
        let mean_rel = (mg - mc).abs() / mc;
        println!(
            "{}: mean luminance GPU {mg:.4} cd/m², reference {mc:.4} ({:+.2} %); {:.2} % of {} lit pixels differ by more than 5 %",
            path.file_name().unwrap().to_string_lossy(),
            100.0 * (mg - mc) / mc,
            100.0 * off,
            lit.len()
        );
        let name = path.display().to_string();
        failures
            .extend((mc.is_nan() || mc <= 0.0).then(|| format!("{name}: the reference is black")));
        failures.extend((mean_rel >= 0.02).then(|| {
            format!(
                "{name}: mean luminance differs by {:.2} %",
                100.0 * mean_rel
            )
        }));
        failures.extend((off >= 0.06).then(|| {
            format!(
                "{name}: {:.2} % of lit pixels differ by more than 5 %",
                100.0 * off
            )
        }));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn eyelight_reference_writes_the_frame_its_indirect_term_and_variance() {
    let out = common::tmp("reference", "cornell.exr");
    let ind = common::tmp("reference", "cornell_indirect.exr");
    let var = common::tmp("reference", "cornell_variance.exr");
    let o = common::eyelight(&[
        "reference",
        "assets/scenes/cornell.gltf",
        out.to_str().unwrap(),
        "--size",
        "24x24",
        "--spp",
        "8",
        "--indirect",
        ind.to_str().unwrap(),
        "--variance",
        var.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &Path| {
        eyelight_hdr::read_image(p, &eyelight_hdr::ReadOptions::default())
            .unwrap()
            .pixels
    };
    let (t, i, v) = (read(&out), read(&ind), read(&var));
    assert_eq!(t.len(), 24 * 24);
    for ((t, i), v) in t.iter().zip(&i).zip(&v) {
        for c in 0..3 {
            assert!(
                i[c] >= 0.0 && i[c] <= t[c] * (1.0 + 1e-6) + 1e-6,
                "{t:?} {i:?}"
            );
            assert!(v[c] >= 0.0);
        }
    }
    assert!(
        i.iter().any(|p| p[0] > 0.0),
        "the box's walls light each other"
    );
}

#[test]
fn an_option_that_does_not_apply_is_refused_with_exit_status_2() {
    let out = common::tmp("reference", "refused.exr");
    let o = common::eyelight(&[
        "reference",
        "assets/scenarios/cornell.ron",
        out.to_str().unwrap(),
        "--camera",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr).trim(),
        "error: assets/scenarios/cornell.ron: --camera applies to a glTF file, not to a scenario (its camera is its camera path)"
    );
    let o = common::eyelight(&[
        "reference",
        "assets/scenes/cornell.gltf",
        out.to_str().unwrap(),
        "--tick",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    let o = common::eyelight(&[
        "reference",
        "assets/scenarios/cornell.ron",
        out.to_str().unwrap(),
        "--tick",
        "100000000",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.contains("--tick 100000000 but the scenario has"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists());
}

#[test]
fn eyelight_sweep_writes_the_table_the_plot_and_the_front() {
    let dir = common::tmp("reference", "sweep");
    let o = common::eyelight(&[
        "sweep",
        "assets/scenes/cornell.gltf",
        "--size",
        "32x24",
        "--spp",
        "16",
        "--configs",
        "off,g32c3i8,g16c1i4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "config,tick,time_ms,time_min_ms,cpu_propagate_ms,hdr_rel_mse,hdr_mean_rel,indirect_rel_mse,indirect_mean_rel,delta_e76,reference_rse,reference_mse_floor,front"
    );
    struct Row {
        config: String,
        time: f64,
        hdr_mse: f64,
        ind_mse: f64,
        front: bool,
    }
    let rows: Vec<Row> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 13, "{l}");
            Row {
                config: f[0].into(),
                time: f[3].parse().unwrap(),
                hdr_mse: f[5].parse().unwrap(),
                ind_mse: f[7].parse().unwrap(),
                front: f[12].parse().unwrap(),
            }
        })
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r.config.as_str()).collect();
    assert_eq!(names, ["off", "g32c3i8", "g16c1i4"]);
    let (off, lpv) = (&rows[0], &rows[1]);
    assert!((off.ind_mse - 1.0).abs() < 1e-6, "{}", off.ind_mse);
    assert!(
        lpv.ind_mse < off.ind_mse,
        "the LPV's indirect relative MSE {} is not below gi off's {}",
        lpv.ind_mse,
        off.ind_mse
    );
    assert!(rows.iter().any(|r| r.front), "{csv}");
    for a in rows.iter().filter(|r| r.front) {
        for b in &rows {
            let dominates = b.time <= a.time
                && b.hdr_mse <= a.hdr_mse
                && (b.time < a.time || b.hdr_mse < a.hdr_mse);
            assert!(
                !dominates,
                "{} on the front is dominated by {}",
                a.config, b.config
            );
        }
    }
    let png = std::fs::read(dir.join("sweep.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let md = std::fs::read_to_string(dir.join("sweep.md")).unwrap();
    for r in rows.iter().filter(|r| r.front) {
        assert!(md.contains(&format!("| {} |", r.config)), "{md}");
    }

    let o = common::eyelight(&[
        "sweep",
        "assets/scenes/cornell.gltf",
        "--ticks",
        "0",
        "--out",
        dir.join("refused").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.join("refused").exists());
}

#[test]
fn a_stand_in_glows_with_its_light_and_goes_dark_when_it_is_off() {
    // The bedroom's lamp stands in for its shade: at half intensity the
    // shade shows half its luminance, switched off (not among the frame's
    // lights) none, turned to another colour that colour — in the GPU
    // renderer and the path tracer alike.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/bedroom.gltf");
    let scene = load_gltf(&path, &LoadOptions::default()).unwrap().scene;
    let lamp = scene
        .lights
        .iter()
        .position(|l| l.stands_in_for.is_some())
        .expect("the bedroom's lamp stands in for its shade");
    let shade = scene.lights[lamp].stands_in_for.clone().unwrap();
    let emission = scene
        .meshes
        .iter()
        .find(|m| m.object == shade)
        .map(|m| scene.materials[m.material].emission)
        .unwrap();
    let glow = luminance(&emission);
    assert!(glow > 0.0);
    // The lamp turned to another colour (its channels reversed): the shade
    // shows its emission times the light's new over its old colour.
    let base = scene.lights[lamp].color;
    let turned = [base[2], base[1], base[0]];
    let tinted = luminance(&[0, 1, 2].map(|c| emission[c] * turned[c] / base[c]));
    let mut gpu = GpuRenderer::with_gi(&scene, W, H, None).unwrap();
    let brightest = |frame: &[[f32; 3]]| frame.iter().map(luminance).fold(0.0, f64::max);
    for (factor, lights) in [
        (1.0, scene.lights.clone()),
        (0.5, {
            let mut l = scene.lights.clone();
            l[lamp].intensity *= 0.5;
            l
        }),
        (0.0, {
            let mut l = scene.lights.clone();
            l.remove(lamp);
            l
        }),
        (tinted / glow, {
            let mut l = scene.lights.clone();
            l[lamp].color = turned;
            l
        }),
    ] {
        let inputs = FrameInputs {
            camera: scene.cameras[0].clone(),
            lights,
            objects: vec![ObjectPose::IDENTITY; ObjectIndex::of(&scene).names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        let (g, c) = gpu_and_reference_direct(&mut gpu, &scene, &inputs);
        for (name, frame) in [("GPU", &g), ("reference", &c)] {
            let top = brightest(frame);
            if factor > 0.0 {
                let want = factor * glow;
                assert!(
                    (top - want).abs() < 1e-3 * want,
                    "{name} at {factor}: {top} vs {want}"
                );
            } else {
                assert!(
                    top < 1e-3 * glow,
                    "{name}, lamp off: the shade still glows at {top}"
                );
            }
        }
    }
}
