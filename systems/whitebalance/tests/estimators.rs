//! Contract: every estimator recovers the illuminant of an image that
//! satisfies its assumption (an achromatic texture under a coloured light),
//! the exclusions keep NaN, infinite, saturated and emissive pixels out,
//! and images without a usable white (NaN, ±Inf, all black, a single
//! colour channel, too small for the filter) give a fallback, never a
//! panic.
//!
//! Why: an estimator that mixes an emitter or a clipped highlight into its
//! sum, or turns a black frame into NaN, breaks every later frame of a
//! temporal white balance.

use eyelight_whitebalance::{
    correction, estimate, Estimate, EstimateOptions, Estimator, Fallback, ImageView, Scratch,
};
use proptest::prelude::*;

const W: usize = 97;
const H: usize = 61;

/// An achromatic texture (values 0.05-1, blobs and ramps, so it has edges
/// and second derivatives) under the light `e`.
fn grey_texture(e: [f32; 3]) -> Vec<[f32; 3]> {
    (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f32, (i / W) as f32);
            let t = 0.05
                + 0.45 * (1.0 + (0.37 * x).sin() * (0.23 * y).cos())
                + if (x as usize / 9 + y as usize / 7).is_multiple_of(2) {
                    0.0
                } else {
                    0.05
                };
            e.map(|c| c * t)
        })
        .collect()
}

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot: f64 = (0..3).map(|c| a[c] * b[c]).sum();
    let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn run(px: &[[f32; 3]], est: &Estimator, mask: Option<&[bool]>, clip: f32) -> Estimate {
    let mut v = ImageView::new(W, H, px).unwrap();
    if let Some(m) = mask {
        v = v.with_exclusion(m).unwrap();
    }
    estimate(
        &v,
        est,
        &EstimateOptions {
            clip,
            downsample: 1,
        },
        &mut Scratch::default(),
    )
    .unwrap()
}

const LIGHT: [f32; 3] = [1.0, 0.62, 0.31]; // a warm, 3000 K-like light

#[test]
fn every_estimator_recovers_the_light_of_an_achromatic_texture() {
    let px = grey_texture(LIGHT);
    for est in Estimator::all_defaults() {
        let e = run(&px, &est, None, f32::INFINITY);
        assert_eq!(e.fallback, None, "{}", est.name());
        let err = angle(e.rgb, LIGHT.map(|v| v as f64));
        // Power means are exact to f32 rounding; the percentile to 1/1024 octave.
        let tol = if est.name() == "white-patch" {
            0.05
        } else {
            1e-3
        };
        assert!(err < tol, "{}: {err}°", est.name());
        assert!((eyelight_color::luminance(e.rgb) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn invalid_saturated_and_masked_pixels_are_excluded() {
    let mut px = grey_texture(LIGHT);
    let mut mask = vec![false; px.len()];
    // An emitter: a saturated red lamp, 1000× brighter, masked.
    for y in 20..30 {
        for x in 40..52 {
            px[y * W + x] = [1000.0, 20.0, 5.0];
            mask[y * W + x] = true;
        }
    }
    // Isolated bad pixels and a clipped highlight.
    px[5] = [f32::NAN, 0.0, 0.0];
    px[W * 10 + 7] = [f32::INFINITY, 1.0, 1.0];
    px[W * 50 + 80] = [-0.002, 0.001, 0.0005]; // noise around black
    px[W * 40 + 10] = [9.0, 9.0, 3.0];
    for est in Estimator::all_defaults() {
        let e = run(&px, &est, Some(&mask), 5.0);
        let err = angle(e.rgb, LIGHT.map(|v| v as f64));
        // The negative pixel is clamped to 0 for the filters and excluded
        // itself but not dilated, so it tints its filtered neighbours a
        // little (by design: see the estimate module doc).
        let tol = if est.name() == "white-patch" {
            0.05
        } else {
            1e-2
        };
        assert!(err < tol, "{}: {err}°", est.name());
        assert!(e.used < e.total);
    }
    // Without the mask the lamp dominates a high-p estimate.
    let e = run(&px, &Estimator::default(), None, f32::INFINITY);
    assert!(angle(e.rgb, LIGHT.map(|v| v as f64)) > 5.0);
}

#[test]
fn images_without_a_white_fall_back_to_the_identity() {
    let cases: [(&str, [f32; 3], Fallback); 5] = [
        ("NaN", [f32::NAN; 3], Fallback::NoUsablePixels),
        ("+Inf", [f32::INFINITY; 3], Fallback::NoUsablePixels),
        (
            "-Inf",
            [f32::NEG_INFINITY, 0.0, 0.0],
            Fallback::NoUsablePixels,
        ),
        ("black", [0.0; 3], Fallback::NoSignal),
        ("pure red", [0.5, 0.0, 0.0], Fallback::Degenerate),
    ];
    for (what, p, want) in cases {
        let px = vec![p; W * H];
        for est in Estimator::all_defaults() {
            let e = run(&px, &est, None, f32::INFINITY);
            // A filtered estimator sees a black (zeroed) image where the
            // pixels are invalid, then finds no usable pixel.
            // A constant image has no edges at all: no signal for grey edge.
            let want = if est.name().starts_with("grey-edge") && want == Fallback::Degenerate {
                Fallback::NoSignal
            } else {
                want
            };
            assert_eq!(e.fallback, Some(want), "{what} {}", est.name());
            let d65 = eyelight_color::white::D65;
            assert!((e.xy.x - d65.x).abs() < 1e-12 && (e.xy.y - d65.y).abs() < 1e-12);
            let c = correction(
                &e,
                eyelight_color::white::D50.to_xyz().unwrap(),
                &Default::default(),
            );
            assert!(c.matrix_f32.is_identity(), "{what}");
        }
    }
}

#[test]
fn images_too_small_for_a_filter_fall_back() {
    let px = vec![[0.3f32, 0.2, 0.1]; 4];
    let v = ImageView::new(2, 2, &px).unwrap();
    let est = Estimator::GreyEdge { p: 6.0, sigma: 1.0 };
    let e = estimate(
        &v,
        &est,
        &EstimateOptions::default(),
        &mut Scratch::default(),
    )
    .unwrap();
    assert_eq!(e.fallback, Some(Fallback::NoUsablePixels));
    let empty = ImageView::new(0, 0, &[]).unwrap();
    for est in Estimator::all_defaults() {
        let e = estimate(
            &empty,
            &est,
            &EstimateOptions::default(),
            &mut Scratch::default(),
        )
        .unwrap();
        assert_eq!(e.fallback, Some(Fallback::NoUsablePixels));
    }
}

#[test]
fn bad_parameters_are_errors_naming_the_parameter() {
    for (name, p, s, q) in [
        ("shades-of-grey", Some(0.5), None, None),
        ("grey-edge", None, Some(-1.0), None),
        ("general-grey-world", None, Some(0.0), None),
        ("white-patch", None, None, Some(0.0)),
        ("white-patch", None, None, Some(f64::NAN)),
    ] {
        assert!(Estimator::from_name(name, p, s, q).is_err(), "{name}");
    }
    assert!(Estimator::from_name("nope", None, None, None).is_err());
    assert!(ImageView::new(3, 3, &[[0.0; 3]; 8]).is_err());
}

proptest! {
    #[test]
    fn arbitrary_pixels_never_panic(bits in prop::collection::vec(any::<u32>(), 3 * 16 * 9), which in 0usize..6) {
        let px: Vec<[f32; 3]> = bits.chunks(3).map(|c| c.iter().map(|&b| f32::from_bits(b)).collect::<Vec<_>>().try_into().unwrap()).collect();
        let v = ImageView::new(16, 9, &px).unwrap();
        let est = Estimator::all_defaults()[which];
        let e = estimate(&v, &est, &EstimateOptions::default(), &mut Scratch::default()).unwrap();
        prop_assert!(e.rgb.iter().all(|c| c.is_finite() && *c > 0.0));
        let c = correction(&e, eyelight_color::white::D65.to_xyz().unwrap(), &Default::default());
        prop_assert!(c.matrix.0.iter().flatten().all(|v| v.is_finite()));
    }
}
