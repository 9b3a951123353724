//! Contract: the walkthrough's visual system on the GPU (`VisualPath::Gpu`:
//! `eyelight-gpu-visual` on the renderer's device, reading its frame
//! buffer, through the one observer) gives what the CPU path — the
//! specification — gives for the same frames:
//!
//! - per tick, the adaptation state (cone and rod luminances) within 1e-4
//!   relative and the displayed white within 1e-5 in x and y: the GPU
//!   statistics are f32 reductions combined in f64, within 1e-5 of the
//!   CPU's (systems/gpu-core/tests/stats.rs), and the models are the same
//!   CPU code stepped on them;
//! - the display frames within 1 code of 8 bits per channel: the GPU
//!   operators are within 1e-4 of the CPU's display values
//!   (systems/gpu-visual/tests/visual.rs), a third of a code where the sRGB
//!   curve is steepest, and a state within 1e-4 moves a display value by
//!   less than that;
//! - the metering rule of docs/display.md on both: the adapting luminance
//!   is the log-average over the pixels at or above the threshold of
//!   visibility, computed here from the HDR frame itself, so the empty
//!   pixels around the Cornell box (over a quarter of a 160×90 frame) do
//!   not drag it toward δ;
//! - the same simulation digests (the scripted state does not see the eye).
//!
//! The GPU renderer runs through lavapipe in CI; a missing adapter fails the
//! test, never skips it.

use std::path::PathBuf;

use eyelight::renderer::{scenario_gi, GpuRenderer};
use eyelight::world::visual::VisualPath;
use eyelight::world::{load, Walkthrough};

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios")
        .join(name)
}

fn walk(name: &str, (w, h): (u32, u32), path: VisualPath) -> Walkthrough {
    let (mut sc, scene) = load(&scenario(name)).unwrap();
    sc.resolution.width = w;
    sc.resolution.height = h;
    let gi = scenario_gi(&sc, &scene).unwrap();
    let r = GpuRenderer::with_gi(&scene, w, h, gi).unwrap();
    let mut walk = Walkthrough::with_visual(sc, scene, Box::new(r), path).unwrap();
    // Both paths read every frame back, so the test can compare them.
    walk.set_read_back(true);
    walk
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// `exp(mean ln Y)` over the pixels with `Y` at or above the threshold of
/// visibility (docs/display.md), in f64 from the frame's pixels.
fn visible_log_average(px: &[[f32; 3]]) -> (f64, usize) {
    let t = eyelight_hdr::stats::visibility_threshold();
    let (mut sum, mut n) = (0.0f64, 0usize);
    for p in px {
        let y = 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
        if y >= t {
            sum += y.ln();
            n += 1;
        }
    }
    ((sum / n as f64).exp(), n)
}

/// `empty`: the frame has pixels that see nothing (below the threshold of
/// visibility), which the metering rule leaves out.
fn parity(name: &str, ticks: u64, empty: bool) {
    let size = (160, 90);
    let mut cpu = walk(name, size, VisualPath::Cpu);
    let mut gpu = walk(name, size, VisualPath::Gpu);
    assert_eq!(cpu.eye().path(), VisualPath::Cpu);
    assert_eq!(gpu.eye().path(), VisualPath::Gpu);
    let mut worst = (0.0f64, 0u8);
    for tick in 0..ticks {
        let a = cpu.step().unwrap();
        let b = gpu.step().unwrap();
        let what = format!("{name}, tick {tick}");
        assert_eq!(a.digests.simulation, b.digests.simulation, "{what}");
        let frame = cpu.rendered().unwrap().pixels.clone();
        // The metering rule, against the frame itself.
        let (want, visible) = visible_log_average(&frame);
        assert!(visible > 0, "{what}: nothing visible");
        if empty {
            // Over a tenth of the frame sees nothing: counted as δ they would
            // pull the log-average well below the adapting luminance.
            assert!(visible * 10 < frame.len() * 9, "{what}: {visible} visible");
            assert!(
                a.measurement.log_average * 4.0 < want,
                "{what}: log-average {} vs adapting {want}",
                a.measurement.log_average
            );
        }
        for (path, m) in [("cpu", &a.measurement), ("gpu", &b.measurement)] {
            assert!(
                rel(m.adapting, want) < 1e-4,
                "{what}: {path} adapting {} vs {want} over {visible} of {} pixels",
                m.adapting,
                frame.len()
            );
        }
        let (ea, eb) = (a.eye, b.eye);
        let state = rel(ea.cone, eb.cone).max(rel(ea.rod, eb.rod));
        assert!(state < 1e-4, "{what}: cpu {ea:?} vs gpu {eb:?}");
        for k in 0..2 {
            assert!(
                (ea.white[k] - eb.white[k]).abs() < 1e-5,
                "{what}: white {:?} vs {:?}",
                ea.white,
                eb.white
            );
        }
        let (da, db) = (&cpu.displayed().pixels, &gpu.displayed().pixels);
        assert_eq!(da.len(), db.len(), "{what}");
        let codes = da
            .iter()
            .zip(db)
            .flat_map(|(p, q)| (0..3).map(move |c| p[c].abs_diff(q[c])))
            .max()
            .unwrap_or(0);
        assert!(codes <= 1, "{what}: display frames {codes} codes apart");
        worst = (worst.0.max(state), worst.1.max(codes));
    }
    eprintln!(
        "{name}: {ticks} ticks at 160x90, worst adaptation state {:.2e} relative, display {} code(s)",
        worst.0, worst.1
    );
}

#[test]
fn cornell_on_the_gpu_visual_system_matches_the_cpu() {
    // Exponential adaptation, reinhard, shades of grey without the emitter;
    // over a quarter of the frame sees nothing.
    parity("cornell.ron", 6, true);
}

#[test]
fn cloister_on_the_gpu_visual_system_matches_the_cpu() {
    // The default walkthrough's stages: Ledda adaptation, the photographic
    // display model (cones and rods), shades of grey without the emitters.
    parity("cloister.ron", 6, false);
}

#[test]
fn the_gpu_path_needs_a_gpu_renderer_and_says_so() {
    let (sc, scene) = load(&scenario("cornell.ron")).unwrap();
    let r = eyelight::world::flat::FlatRenderer {
        width: 8,
        height: 8,
    };
    let e = Walkthrough::with_visual(sc, scene, Box::new(r), VisualPath::Gpu)
        .err()
        .expect("the flat renderer has no device");
    assert!(format!("{e:#}").contains("renderer on the GPU"), "{e:#}");
}
