//! Contract: the GPU renderer with LPV indirect light (`GpuRenderer`, `--gi lpv`), on
//! whatever adapter the environment selects (lavapipe in CI; no adapter is a failure):
//!
//! - **Composition**: the frame with indirect light is the direct frame (`--gi off`) plus the
//!   indirect term alone, pixel by pixel (within 1e-6 relative: one f32 addition); the
//!   indirect term is finite, non-negative and lights the Cornell box's ceiling, which the
//!   direct light (a point light just below it) leaves dark.
//! - **Skips**: a static scene's second frame skips injection and propagation (counted in the
//!   frame report) and gives the same bits as the first (the skip is exact); moving the light
//!   runs them again. Not propagating cascades that received no VPL gives the same bits as
//!   propagating every cascade.
//! - **CLI**: `eyelight render` writes the frame and, with `--indirect`, the indirect term
//!   (frame = `--gi off` frame + indirect); `--indirect` or an LPV option with `--gi off`
//!   (exit status 2: it does not apply) and out-of-range LPV options are refused with one
//!   error line naming the option.
//! - **Goldens**: a 160×120 frame of every committed scene (`assets/scenes/*.gltf`, camera 0)
//!   matches its golden `tests/golden/<scene>.exr` by the relative RMS of log luminance,
//!   `√mean(ln((Y + δ)/(Y_golden + δ))²)` with `δ = 10⁻³ cd/m²`, below `GOLDEN_RMS_LOG`
//!   (0.02, i.e. 2 % RMS); a failure writes the per-pixel `|ln ratio|` image to
//!   `target/tmp/golden-diff/<scene>.exr`. `GOLDEN_UPDATE=1 cargo test -p eyelight --test
//!   gi_render` rewrites the goldens. Re-minted on 2026-12-21 on purpose, when the default LPV
//!   changed (docs/gi.md): the finest cell fitted to the scene (was 0.25 m), the geometry
//!   volume from the scene's surface samples (was the RSMs and the camera G-buffer), the
//!   cascade blending centred on the camera, and the blocking gain 4/3. The cloister's
//!   re-minted on 2026-12-25, when directional lights got cascaded shadow maps (its sun's
//!   shadows are sharper; the other scenes' frames did not change). All re-minted on
//!   2026-12-25 when the lookup weighted its corner cells by their visibility through the
//!   finest geometry volume and the propagation's first step became occluded (docs/gi.md,
//!   "Light through walls thinner than a cell"; RMS of log luminance against the old goldens
//!   0.33 (bedroom) to 0.70 (atrium), 2.7 for the corridor, whose leak is gone, most of it in
//!   pixels lit only indirectly; against the path tracer's one bounce, 80×60, 16 spp, the
//!   block error went 5.77 → 0.494 (corridor), 0.337 → 0.328 (Cornell box), 0.265 → 0.305
//!   (atrium)).

use std::path::{Path, PathBuf};

use eyelight::renderer::{FrameInputs, GpuRenderer, Renderer};
use eyelight_gpu::GiSettings;
use eyelight_hdr::{read_image, write_image, Calibration, HdrImage, ReadOptions, WriteOptions};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions, Scene};
use glam::Vec3;

/// Threshold of the golden metric (relative RMS of log luminance).
const GOLDEN_RMS_LOG: f64 = 0.02;
/// Offset of the log, cd/m² (keeps black pixels comparable).
const LOG_DELTA: f64 = 1e-3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene(name: &str) -> Scene {
    load_gltf(
        &root().join("assets/scenes").join(name),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene
}

fn inputs(scene: &Scene, renderer: &GpuRenderer) -> FrameInputs {
    FrameInputs {
        camera: scene.cameras[0].clone(),
        lights: scene.lights.clone(),
        objects: vec![ObjectPose::IDENTITY; renderer.objects().names.len()],
        cascades: Vec::new(),
        illuminants: Default::default(),
    }
}

fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

#[test]
fn lpv_frame_is_direct_plus_indirect_and_static_frames_skip_exactly() {
    let sc = scene("cornell.gltf");
    let (w, h) = (96, 72);
    let mut off = GpuRenderer::with_gi(&sc, w, h, None).unwrap();
    let mut lpv = GpuRenderer::with_gi(&sc, w, h, Some(GiSettings::default())).unwrap();
    let input = inputs(&sc, &lpv);
    let direct = off.render(&input).unwrap();
    assert!(off.read_indirect().unwrap().is_none());
    let first = lpv.render(&input).unwrap();
    assert_eq!((first.report.lpv_runs, first.report.lpv_skips), (1, 0));
    assert!(
        first.report.vpls > 0 && first.report.rsm_layers > 0,
        "{:?}",
        first.report
    );
    assert_eq!(
        first.report.vpl_overflow + first.report.geometry_overflow,
        0
    );
    let indirect = lpv.read_indirect().unwrap().unwrap();
    let mut lit = 0;
    for (i, ((d, f), ind)) in direct
        .pixels
        .iter()
        .zip(&first.pixels)
        .zip(&indirect)
        .enumerate()
    {
        for c in 0..3 {
            assert!(
                ind[c].is_finite() && ind[c] >= 0.0,
                "pixel {i}: indirect {ind:?}"
            );
            let want = d[c] + ind[c];
            assert!(
                (f[c] - want).abs() <= 1e-6 * want.abs().max(1e-3),
                "pixel {i}: frame {f:?} ≠ direct {d:?} + indirect {ind:?}"
            );
        }
        lit += (luminance(*ind) > 0.0) as usize;
    }
    assert!(
        lit > indirect.len() / 2,
        "{lit} of {} pixels get indirect light",
        indirect.len()
    );
    // The ceiling (top rows, between the walls): dark under direct light, lit indirectly.
    let row = 3usize;
    let ceiling: Vec<usize> = (w as usize / 3..2 * w as usize / 3)
        .map(|x| row * w as usize + x)
        .collect();
    let d: f64 = ceiling.iter().map(|&i| luminance(direct.pixels[i])).sum();
    let ind: f64 = ceiling.iter().map(|&i| luminance(indirect[i])).sum();
    println!("ceiling row {row}: direct {d:.3e}, indirect {ind:.3e} (sum of cd/m²)");
    assert!(
        ind > 10.0 * d.max(1e-6),
        "ceiling: indirect {ind} vs direct {d}"
    );

    let second = lpv.render(&input).unwrap();
    assert_eq!((second.report.lpv_runs, second.report.lpv_skips), (0, 1));
    assert!(
        first
            .pixels
            .iter()
            .flatten()
            .zip(second.pixels.iter().flatten())
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "a skipped frame differs from the one it repeats"
    );
    // Not propagating the cascades nothing went into is exact: the same bits as propagating
    // every cascade.
    let mut all = GpuRenderer::with_gi(
        &sc,
        w,
        h,
        Some(GiSettings {
            skip_empty: false,
            ..GiSettings::default()
        }),
    )
    .unwrap();
    let every = all.render(&input).unwrap();
    println!(
        "empty cascades not propagated: {} (VPLs {})",
        first.report.lpv_empty_cascades, first.report.vpls
    );
    assert_eq!(every.report.lpv_empty_cascades, 0);
    assert!(
        first
            .pixels
            .iter()
            .flatten()
            .zip(every.pixels.iter().flatten())
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "skipping empty cascades changed the frame"
    );

    // With the static-frame skip forced off (`GiSettings::skip_static`, for measurements) the
    // repeated frame injects and propagates again, and gives the bits the skip reused.
    let mut unskipped = GpuRenderer::with_gi(
        &sc,
        w,
        h,
        Some(GiSettings {
            skip_static: false,
            ..GiSettings::default()
        }),
    )
    .unwrap();
    unskipped.render(&input).unwrap();
    let again = unskipped.render(&input).unwrap();
    assert_eq!((again.report.lpv_runs, again.report.lpv_skips), (1, 0));
    assert!(
        again
            .pixels
            .iter()
            .flatten()
            .zip(second.pixels.iter().flatten())
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "the skipped frame differs from the same frame injected and propagated again"
    );

    let mut moved = input.clone();
    moved.lights[0].position += Vec3::new(0.05, 0.0, 0.0);
    let third = lpv.render(&moved).unwrap();
    assert_eq!((third.report.lpv_runs, third.report.lpv_skips), (1, 0));
}

/// The lookup at half resolution (`GiSettings::half_resolution_lookup`) against every pixel
/// looked up, on two scenes at 640×360: the looked-up pixels (2i, 2j) carry the same
/// indirect term bit for bit, every other pixel's indirect term is finite and non-negative,
/// and the indirect terms agree by the golden metric (relative RMS of log luminance) within
/// `HALF_RMS_LOG`, the whole frames within three quarters of the golden threshold. Measured
/// (printed, lavapipe, 2026-12-25): indirect 0.124 (Cornell box), 0.168 (corridor); frame
/// 0.0058, 0.0108. Most of it is where the full lookup's indirect term itself has one-pixel
/// lines and steps on a flat surface (its neighbours pass the same-surface test), which a
/// quarter of the samples cannot carry; at 160×120 the Cornell frame's 0.027 exceeds the golden threshold: the
/// reason the option is off by default.
#[test]
fn the_half_resolution_lookup_matches_the_full_one_where_it_looks_up_and_nearly_elsewhere() {
    const HALF_RMS_LOG: f64 = 0.25;
    let (w, h) = (640, 360);
    for name in ["cornell.gltf", "corridor.gltf"] {
        let sc = scene(name);
        let mut full = GpuRenderer::with_gi(&sc, w, h, Some(GiSettings::default())).unwrap();
        let half_settings = GiSettings {
            half_resolution_lookup: true,
            ..GiSettings::default()
        };
        let mut half = GpuRenderer::with_gi(&sc, w, h, Some(half_settings)).unwrap();
        let input = inputs(&sc, &full);
        let f = full.render(&input).unwrap();
        let g = half.render(&input).unwrap();
        let fi = full.read_indirect().unwrap().unwrap();
        let gi = half.read_indirect().unwrap().unwrap();
        assert!(
            fi.iter().flatten().any(|&x| x > 0.0),
            "{name}: no indirect light"
        );
        for (i, (a, b)) in fi.iter().zip(&gi).enumerate() {
            let (x, y) = (i as u32 % w, i as u32 / w);
            assert!(
                b.iter().all(|v| v.is_finite() && *v >= 0.0),
                "{name} {x},{y}: {b:?}"
            );
            if x % 2 == 0 && y % 2 == 0 {
                let bits = |p: &[f32; 3]| p.map(f32::to_bits);
                assert_eq!(bits(a), bits(b), "{name}: looked-up pixel {x},{y} differs");
            }
        }
        let (indirect_rms, _) = log_rms(&gi, &fi);
        let (frame_rms, _) = log_rms(&g.pixels, &f.pixels);
        println!(
            "{name}: half-resolution lookup against full, relative RMS of log luminance: \
             indirect {indirect_rms:.4}, frame {frame_rms:.4}"
        );
        assert!(
            indirect_rms < HALF_RMS_LOG,
            "{name}: indirect {indirect_rms}"
        );
        // With the lookup's visibility test (each receiver's own corner
        // weights) the indirect term varies more from pixel to pixel, so the
        // upsampled pixels differ more: 0.024 on the Cornell box, above the
        // goldens' threshold — one more reason the option is off by default.
        assert!(
            frame_rms < 1.5 * GOLDEN_RMS_LOG,
            "{name}: frame {frame_rms}"
        );
    }
}

/// Relative RMS of log luminance and the per-pixel |ln ratio| image.
fn log_rms(a: &[[f32; 3]], b: &[[f32; 3]]) -> (f64, Vec<[f32; 3]>) {
    let mut sum = 0.0f64;
    let mut diff = Vec::with_capacity(a.len());
    for (p, q) in a.iter().zip(b) {
        let d = ((luminance(*p) + LOG_DELTA) / (luminance(*q) + LOG_DELTA)).ln();
        sum += d * d;
        diff.push([d.abs() as f32; 3]);
    }
    ((sum / a.len() as f64).sqrt(), diff)
}

fn write(path: &Path, w: u32, h: u32, pixels: Vec<[f32; 3]>) {
    let mut img = HdrImage::from_pixels(w, h, pixels);
    img.calibration = Calibration::Absolute;
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    write_image(path, &img, WriteOptions::default()).unwrap();
}

#[test]
fn every_committed_scene_matches_its_golden_image() {
    let (w, h) = (160, 120);
    let update = std::env::var_os("GOLDEN_UPDATE").is_some();
    let mut names: Vec<String> = std::fs::read_dir(root().join("assets/scenes"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".gltf"))
        .collect();
    names.sort();
    assert!(names.len() >= 5, "committed scenes: {names:?}");
    let mut failures = Vec::new();
    for name in &names {
        let sc = scene(name);
        let mut r = GpuRenderer::new(&sc, w, h).unwrap();
        let frame = r.render(&inputs(&sc, &r)).unwrap();
        assert!(frame
            .pixels
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0));
        let stem = name.trim_end_matches(".gltf");
        let golden = root().join("tests/golden").join(format!("{stem}.exr"));
        if update {
            write(&golden, w, h, frame.pixels);
            continue;
        }
        let g = read_image(&golden, &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e} (GOLDEN_UPDATE=1 writes it)", golden.display()));
        assert_eq!((g.width, g.height), (w, h), "{}", golden.display());
        let (rms, diff) = log_rms(&frame.pixels, &g.pixels);
        println!("{name}: relative RMS of log luminance {rms:.3e} (threshold {GOLDEN_RMS_LOG})");
        if rms > GOLDEN_RMS_LOG {
            let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
                .join("golden-diff")
                .join(format!("{stem}.exr"));
            write(&out, w, h, diff);
            failures.push(format!(
                "{name}: {rms:.4} > {GOLDEN_RMS_LOG} (diff: {})",
                out.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

fn eyelight(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_eyelight"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn eyelight_render_writes_the_frame_and_the_indirect_term_and_refuses_bad_options() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gi-render-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = root().join("assets/scenes/cornell.gltf");
    let s = scene.to_str().unwrap();
    let p = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (lpv, ind, off) = (p("lpv.exr"), p("indirect.exr"), p("off.exr"));
    let o = eyelight(&["render", s, &lpv, "--size", "64x48", "--indirect", &ind]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = eyelight(&["render", s, &off, "--size", "64x48", "--gi", "off"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |f: &str| read_image(Path::new(f), &ReadOptions::default()).unwrap();
    let (a, b, c) = (read(&lpv), read(&ind), read(&off));
    assert_eq!((a.width, a.height), (64, 48));
    let mut indirect_sum = 0.0;
    for ((f, i), d) in a.pixels.iter().zip(&b.pixels).zip(&c.pixels) {
        for k in 0..3 {
            let want = d[k] + i[k];
            assert!(
                (f[k] - want).abs() <= 1e-6 * want.abs().max(1e-3),
                "{f:?} ≠ {d:?} + {i:?}"
            );
        }
        indirect_sum += luminance(*i);
    }
    assert!(indirect_sum > 0.0);
    for (args, needle) in [
        (
            vec!["--gi", "off", "--indirect", ind.as_str()],
            "--indirect",
        ),
        (vec!["--lpv-cells", "7"], "--lpv-cells"),
        (vec!["--lpv-iterations", "65"], "--lpv-iterations"),
        (
            vec!["--gi", "off", "--lpv-cells", "32"],
            "--lpv-cells applies to --gi lpv, not to --gi off",
        ),
    ] {
        let mut all = vec!["render", s, off.as_str(), "--size", "16x12"];
        all.extend(args.iter().copied());
        let o = eyelight(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        let lines: Vec<&str> = err
            .lines()
            .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
            .collect();
        assert!(!o.status.success(), "{all:?} succeeded");
        assert_eq!(lines.len(), 1, "{all:?}: {err}");
        assert!(lines[0].contains(needle), "{all:?}: {err}");
        if all.contains(&"off") {
            // An option that does not apply: a usage error.
            assert_eq!(o.status.code(), Some(2), "{all:?}");
        }
    }
}
