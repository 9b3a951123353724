//! Contract: the walkthrough's white balance follows the estimator its
//! scenario names, with the evidence the renderer gives.
//!
//! - The frame inputs request exactly the evidence the estimator reads
//!   (emitter mask for a masked image-space estimator, one irradiance for a
//!   renderer-based one, nothing otherwise), and the eye's estimate is the
//!   chromaticity of that evidence (checked against the published Rec.709 →
//!   XYZ matrix of IEC 61966-2-1), which the displayed white then follows.
//! - Pixels the emitter mask marks do not change a masked estimate (grey
//!   world of the rest, computed by hand); unmasked, they do.
//! - The integrated order equals the default under a neutral (D65) light,
//!   where the correction is the identity, and differs under a coloured one,
//!   where adaptation meters the white-balanced frame (a peer computation of
//!   that frame's log-average).
//! - A renderer that lacks requested evidence fails the tick with one line
//!   naming the part (the flat renderer for `eye-lpv`).
//! - Every estimator and order gives the same bits on a second run.
//! - `white_balance.downsample` is read by the filtered estimators (a
//!   grey-edge walkthrough at k = 2 runs and replays bit for bit); with any
//!   other estimator, or a factor outside 1, 2, 4, 8, building the world
//!   fails with one line naming it.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use anyhow::Result;
use eyelight::renderer::{FrameIlluminants, FrameInputs, HdrFrame, IlluminantRequest, Renderer};
use eyelight::world::flat::FlatRenderer;
use eyelight::world::{TickRecord, Walkthrough};
use eyelight_scene::scenario::{Scenario, ESTIMATORS, WHITE_BALANCE_ORDERS};
use eyelight_scene::{load_gltf, LoadOptions, Scene};

const W: u32 = 8;
const H: u32 = 4;

/// A renderer of known evidence. The frame: columns 0-3 a white surface
/// (albedo 0.8), columns 4-7 a red one (0.6, 0.1, 0.1), lit by `light`
/// (RGB, cd/m² of a perfect white) with a vertical ramp; the top row's
/// columns 6-7 see an emitter of colour `emitter` (cd/m²), which the mask
/// marks. The irradiances are given as is, and switch to `later` from call
/// `switch_at` on.
#[derive(Clone)]
struct Evidence {
    light: [f32; 3],
    emitter: [f32; 3],
    eye_lpv: [f64; 3],
    eye_cube: [f64; 3],
    surface: [f64; 3],
    later: Option<(usize, [f64; 3])>,
    /// Leave out every irradiance (a renderer that cannot make them and,
    /// wrongly, does not say so).
    withhold: bool,
    /// Frames rendered by this renderer.
    frames: usize,
    /// Every request, shared with the test.
    calls: Rc<RefCell<Vec<IlluminantRequest>>>,
}

impl Evidence {
    fn new(light: [f32; 3]) -> Evidence {
        Evidence {
            light,
            emitter: [0.0, 0.0, 400.0],
            eye_lpv: [1.0, 0.5, 0.25],
            eye_cube: [0.3, 0.6, 1.0],
            surface: [0.5, 1.0, 0.4],
            later: None,
            withhold: false,
            frames: 0,
            calls: Rc::default(),
        }
    }

    fn pixels(&self) -> Vec<[f32; 3]> {
        let mut px = Vec::new();
        for y in 0..H {
            let ramp = 0.5 + y as f32 / (H - 1) as f32;
            for x in 0..W {
                let p = if y == 0 && x >= 6 {
                    self.emitter
                } else if x < 4 {
                    [0, 1, 2].map(|c| 0.8 * self.light[c] * ramp)
                } else {
                    let a = [0.6, 0.1, 0.1];
                    [0, 1, 2].map(|c| a[c] * self.light[c] * ramp)
                };
                px.push(p);
            }
        }
        px
    }

    fn mask() -> Vec<bool> {
        (0..W * H).map(|i| i / W == 0 && i % W >= 6).collect()
    }
}

impl Renderer for Evidence {
    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame> {
        let req = inputs.illuminants;
        self.calls.borrow_mut().push(req);
        self.frames += 1;
        let n = self.frames;
        let switch = |v: [f64; 3]| match self.later {
            Some((at, l)) if n > at => l,
            _ => v,
        };
        let give = |asked: bool, v: [f64; 3]| (asked && !self.withhold).then(|| switch(v));
        Ok(HdrFrame {
            width: W,
            height: H,
            pixels: self.pixels(),
            report: Default::default(),
            illuminants: FrameIlluminants {
                eye_lpv: give(req.eye_lpv, self.eye_lpv),
                eye_cube: give(req.eye_cube, self.eye_cube),
                surface_irradiance: give(req.surface_irradiance, self.surface),
                emitter_mask: if req.emitter_mask {
                    Evidence::mask()
                } else {
                    Vec::new()
                },
            },
        })
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scene() -> Scene {
    load_gltf(
        &root().join("assets/scenes/orange_room.gltf"),
        &LoadOptions::default(),
    )
    .unwrap()
    .scene
}

fn scenario(wb: &str, duration: f64) -> Scenario {
    let text = format!(
        "(scene: \"orange_room.gltf\", duration: {duration}, resolution: ({W}, {H}), \
         stages: (tonemap: (operator: \"reinhard\"), white_balance: ({wb})))"
    );
    Scenario::parse(&text, Path::new("wb.ron")).unwrap()
}

fn run(wb: &str, duration: f64, r: Box<dyn Renderer>) -> Vec<(TickRecord, Vec<[u8; 3]>)> {
    let sc = scenario(wb, duration);
    let ticks = sc.ticks();
    let mut w = Walkthrough::new(sc, scene(), r).unwrap();
    (0..ticks)
        .map(|_| {
            let r = w.step().unwrap();
            (r, w.displayed().pixels.clone())
        })
        .collect()
}

/// CIE 1931 xy of linear Rec.709 RGB with the matrix of IEC 61966-2-1
/// (four decimals, as published).
fn xy_709(c: [f64; 3]) -> [f64; 2] {
    let x = 0.4124 * c[0] + 0.3576 * c[1] + 0.1805 * c[2];
    let y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let z = 0.0193 * c[0] + 0.1192 * c[1] + 0.9505 * c[2];
    [x / (x + y + z), y / (x + y + z)]
}

fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
    (a[0] - b[0]).abs() < tol && (a[1] - b[1]).abs() < tol
}

#[test]
fn the_request_is_what_the_estimator_reads() {
    let cases: [(&str, IlluminantRequest); 6] = [
        ("estimator: None", IlluminantRequest::default()),
        (
            "estimator: \"grey-world\"",
            IlluminantRequest {
                emitter_mask: true,
                ..Default::default()
            },
        ),
        (
            "estimator: \"grey-edge\", mask_emitters: false",
            IlluminantRequest::default(),
        ),
        (
            "estimator: \"eye-lpv\"",
            IlluminantRequest {
                eye_lpv: true,
                ..Default::default()
            },
        ),
        (
            "estimator: \"eye-cube\"",
            IlluminantRequest {
                eye_cube: true,
                ..Default::default()
            },
        ),
        (
            "estimator: \"surface-irradiance\"",
            IlluminantRequest {
                surface_irradiance: true,
                ..Default::default()
            },
        ),
    ];
    for (wb, want) in cases {
        let r = Evidence::new([1.0, 0.7, 0.4]);
        let calls = r.calls.clone();
        let rows = run(wb, 0.05, Box::new(r));
        let calls = calls.borrow();
        assert_eq!(calls.len(), rows.len(), "{wb}");
        assert!(calls.iter().all(|c| *c == want), "{wb}: {:?}", calls[0]);
    }
}

#[test]
fn the_eye_follows_the_renderer_based_estimate_it_names() {
    let r = Evidence::new([1.0, 0.7, 0.4]);
    for (name, rgb) in [
        ("eye-lpv", r.eye_lpv),
        ("eye-cube", r.eye_cube),
        ("surface-irradiance", r.surface),
    ] {
        let rows = run(&format!("estimator: \"{name}\""), 0.05, Box::new(r.clone()));
        let want = xy_709(rgb);
        for (t, _) in &rows {
            assert!(
                close(t.measurement.white_estimate, want, 2e-4),
                "{name}: estimate {:?}, want {want:?}",
                t.measurement.white_estimate
            );
        }
        // The first tick adapts completely to the estimate.
        assert!(close(rows[0].0.eye.white, want, 2e-4), "{name}");
    }
    // A change of the eye irradiance: the displayed white moves towards the
    // new one, tick by tick, and the estimate is the new one at once.
    let mut r = r.clone();
    let (from, to) = (r.eye_lpv, [0.4, 0.6, 1.0]);
    r.later = Some((10, to));
    let rows = run("estimator: \"eye-lpv\"", 1.0, Box::new(r));
    let (a, b) = (xy_709(from), xy_709(to));
    let dist = |p: [f64; 2]| ((p[0] - b[0]).powi(2) + (p[1] - b[1]).powi(2)).sqrt();
    assert!(close(rows[9].0.eye.white, a, 2e-4));
    assert!(close(rows[10].0.measurement.white_estimate, b, 2e-4));
    // At most the temporal state's rate limit (0.1 xy per second, its
    // documented default) per tick.
    let dt = 1.0 / 60.0;
    for w in rows[10..].windows(2) {
        let (p, q) = (w[0].0.eye.white, w[1].0.eye.white);
        assert!(dist(q) < dist(p));
        let step = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
        assert!(step <= 0.1 * dt * (1.0 + 1e-3), "{step}");
    }
    assert!(dist(a) - dist(rows.last().unwrap().0.eye.white) > 0.05);
}

#[test]
fn masked_pixels_do_not_change_a_masked_estimate() {
    let light = [1.0f32, 0.7, 0.4];
    let run_with = |emitter: [f32; 3], wb: &str| {
        let mut r = Evidence::new(light);
        r.emitter = emitter;
        run(wb, 0.05, Box::new(r))[0].0.measurement.white_estimate
    };
    let masked = "estimator: \"grey-world\"";
    let blue = run_with([0.0, 0.0, 400.0], masked);
    let green = run_with([0.0, 400.0, 0.0], masked);
    assert_eq!(blue.map(f64::to_bits), green.map(f64::to_bits));
    // Grey world of the unmasked pixels, by hand.
    let r = Evidence::new(light);
    let mask = Evidence::mask();
    let mut sum = [0f64; 3];
    let mut n = 0.0;
    for (p, m) in r.pixels().iter().zip(&mask) {
        if !m {
            for c in 0..3 {
                sum[c] += p[c] as f64;
            }
            n += 1.0;
        }
    }
    let want = xy_709(sum.map(|s| s / n));
    assert!(close(blue, want, 2e-4), "{blue:?} vs {want:?}");
    // Unmasked, the emitter's colour pulls the estimate.
    let unmasked = "estimator: \"grey-world\", mask_emitters: false";
    let blue_u = run_with([0.0, 0.0, 400.0], unmasked);
    let green_u = run_with([0.0, 400.0, 0.0], unmasked);
    assert!(!close(blue_u, green_u, 0.01), "{blue_u:?} {green_u:?}");
    assert!(!close(blue_u, want, 0.01));
}

#[test]
fn the_integrated_order_differs_only_under_a_coloured_light() {
    let orders = |light: [f32; 3], eye: [f64; 3]| {
        let mut r = Evidence::new(light);
        r.eye_lpv = eye;
        let a = run("estimator: \"eye-lpv\"", 0.1, Box::new(r.clone()));
        let b = run(
            "estimator: \"eye-lpv\", order: \"integrated\"",
            0.1,
            Box::new(r.clone()),
        );
        (r, a, b)
    };
    // Neutral: Rec.709 (1, 1, 1) is D65, the correction is the identity.
    let (_, a, b) = orders([1.0; 3], [2.0; 3]);
    for ((ra, pa), (rb, pb)) in a.iter().zip(&b) {
        let (la, lb) = (ra.measurement.log_average, rb.measurement.log_average);
        assert!((la / lb - 1.0).abs() < 1e-6, "{la} vs {lb}");
        assert!((ra.eye.cone / rb.eye.cone - 1.0).abs() < 1e-6);
        assert_eq!(pa, pb);
    }
    // Orange light, estimated as such: the integrated order meters the
    // balanced frame.
    let light = [1.0f32, 0.55, 0.2];
    let (r, a, b) = orders(light, light.map(f64::from));
    let (ra, rb) = (&a[0].0, &b[0].0);
    let balanced = {
        use eyelight_whitebalance::{apply, correction, Estimate};
        let est = Estimate::from_rgb(light.map(f64::from), 1, 1);
        let d65 = eyelight_color::white::D65.to_xyz().unwrap();
        let c = correction(&est, d65, &eyelight_color::ChromaticAdaptation::default());
        let mut px = r.pixels();
        apply(&c.matrix_f32, &mut px);
        px
    };
    let peer = eyelight_hdr::luminance_stats(&balanced, Default::default()).log_average;
    let raw = eyelight_hdr::luminance_stats(&r.pixels(), Default::default()).log_average;
    assert!(
        (ra.measurement.log_average / raw - 1.0).abs() < 1e-9,
        "the default order meters the frame as rendered"
    );
    assert!(
        (rb.measurement.log_average / peer - 1.0).abs() < 1e-5,
        "{} vs {peer}",
        rb.measurement.log_average
    );
    assert!(
        (peer / raw - 1.0).abs() > 0.01,
        "the correction moves the log-average: {peer} vs {raw}"
    );
    assert!((ra.eye.cone / rb.eye.cone - 1.0).abs() > 0.01);
    assert_ne!(a[0].1, b[0].1, "the display frames differ");
    // The white balance itself is the same in both orders.
    assert_eq!(ra.eye.white, rb.eye.white);
}

#[test]
fn missing_evidence_fails_with_one_line_naming_it() {
    let sc = scenario("estimator: \"eye-lpv\"", 0.05);
    let mut w = Walkthrough::new(
        sc,
        scene(),
        Box::new(FlatRenderer {
            width: W,
            height: H,
        }),
    )
    .unwrap();
    let e = format!("{:#}", w.step().unwrap_err());
    assert!(e.contains("eye_lpv"), "{e}");
    assert!(!e.contains('\n'), "{e}");
    let mut r = Evidence::new([1.0; 3]);
    r.withhold = true;
    let sc = scenario("estimator: \"surface-irradiance\"", 0.05);
    let mut w = Walkthrough::new(sc, scene(), Box::new(r)).unwrap();
    let e = format!("{:#}", w.step().unwrap_err());
    assert!(e.contains("no surface_irradiance irradiance"), "{e}");
    // The flat renderer's emitter mask (it draws no emitters) is all
    // false: masking changes nothing there.
    let flat = || {
        Box::new(FlatRenderer {
            width: W,
            height: H,
        })
    };
    let a = run("estimator: \"shades-of-grey\"", 0.2, flat());
    let b = run(
        "estimator: \"shades-of-grey\", mask_emitters: false",
        0.2,
        flat(),
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0.digests, y.0.digests);
    }
}

#[test]
fn every_estimator_and_order_replays_bit_for_bit() {
    for name in ESTIMATORS {
        for order in WHITE_BALANCE_ORDERS {
            let wb = format!("estimator: \"{name}\", order: \"{order}\"");
            let mut r = Evidence::new([1.0, 0.6, 0.3]);
            r.later = Some((5, [0.5, 0.8, 1.0]));
            let a = run(&wb, 0.25, Box::new(r.clone()));
            let b = run(&wb, 0.25, Box::new(r));
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.0.digests, y.0.digests, "{wb}");
                assert_eq!(
                    x.0.measurement.white_estimate.map(f64::to_bits),
                    y.0.measurement.white_estimate.map(f64::to_bits),
                    "{wb}"
                );
                assert_eq!(x.1, y.1, "{wb}");
            }
        }
    }
}

#[test]
fn downsample_is_read_by_the_filtered_estimators_only() {
    let wb = "estimator: \"grey-edge\", downsample: 2";
    let a = run(wb, 0.1, Box::new(Evidence::new([1.0, 0.6, 0.3])));
    let b = run(wb, 0.1, Box::new(Evidence::new([1.0, 0.6, 0.3])));
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0.digests, y.0.digests);
    }
    for (wb, want) in [
        (
            "estimator: \"grey-world\", downsample: 2",
            "white_balance.downsample = 2 does not apply to estimator grey-world",
        ),
        (
            "estimator: \"eye-lpv\", downsample: 4",
            "does not apply to estimator eye-lpv",
        ),
        (
            "estimator: \"grey-edge\", downsample: 3",
            "downsample = 3 is outside",
        ),
    ] {
        let e = Walkthrough::new(
            scenario(wb, 0.05),
            scene(),
            Box::new(Evidence::new([1.0; 3])),
        )
        .err()
        .map(|e| format!("{e:#}"))
        .unwrap_or_default();
        assert!(e.contains(want) && !e.contains('\n'), "{wb}: {e}");
    }
}
