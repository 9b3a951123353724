//! Contract: the downsampled filtered estimators (`EstimateOptions::
//! downsample = k`) are the full-frame estimators run on the frame of
//! `k × k` box means — a peer frame this test builds itself (means in f64,
//! partial border blocks averaging the pixels they hold) — with a block
//! that holds a NaN excluded as a NaN pixel is at k = 1; k = 1 is the full
//! frame; the result has the same bits for any thread count; a factor
//! outside 1, 2, 4, 8 is refused naming the parameter.
//!
//! Why: the GPU mirror and the command line read these rules; a box mean
//! that drops the border or lets a NaN into a block's mean changes every
//! downsampled estimate.

use eyelight_whitebalance::{estimate, Estimate, EstimateOptions, Estimator, ImageView, Scratch};

const W: usize = 257;
const H: usize = 161;

/// A coloured texture with edges and curvature in every channel.
fn texture() -> Vec<[f32; 3]> {
    (0..W * H)
        .map(|i| {
            let (x, y) = ((i % W) as f32, (i / W) as f32);
            let t = 0.5 + 0.45 * (0.37 * x).sin() * (0.23 * y).cos();
            let s = 0.5 + 0.4 * (0.11 * x + 0.19 * y).sin();
            [t, 0.6 * t * s + 0.1, 0.3 * s + 0.2 * t]
        })
        .collect()
}

/// The `k × k` box means of `px` (f64 sums, partial blocks over the pixels
/// inside), NaN where a block holds a non-finite pixel.
fn box_means(px: &[[f32; 3]], k: usize) -> (Vec<[f32; 3]>, usize, usize) {
    let (w, h) = (W.div_ceil(k), H.div_ceil(k));
    let mut out = Vec::with_capacity(w * h);
    for by in 0..h {
        for bx in 0..w {
            let (mut s, mut n, mut bad) = ([0.0f64; 3], 0.0, false);
            for y in by * k..((by + 1) * k).min(H) {
                for x in bx * k..((bx + 1) * k).min(W) {
                    let p = px[y * W + x];
                    bad |= p.iter().any(|v| !v.is_finite());
                    for c in 0..3 {
                        s[c] += p[c] as f64;
                    }
                    n += 1.0;
                }
            }
            out.push(if bad {
                [f32::NAN; 3]
            } else {
                s.map(|v| (v / n) as f32)
            });
        }
    }
    (out, w, h)
}

fn run(px: &[[f32; 3]], w: usize, h: usize, est: &Estimator, k: u32) -> Estimate {
    let view = ImageView::new(w, h, px).unwrap();
    let opts = EstimateOptions {
        downsample: k,
        ..EstimateOptions::default()
    };
    estimate(&view, est, &opts, &mut Scratch::default()).unwrap()
}

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot: f64 = (0..3).map(|c| a[c] * b[c]).sum();
    let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn filtered() -> [Estimator; 3] {
    let all = Estimator::all_defaults();
    [all[3], all[4], all[5]]
}

#[test]
fn a_downsampled_estimate_is_the_estimate_of_the_box_means() {
    let mut px = texture();
    px[30 * W + 40] = [f32::NAN, 0.5, 0.5];
    for k in [2usize, 4, 8] {
        let (small, w, h) = box_means(&px, k);
        for est in filtered() {
            let down = run(&px, W, H, &est, k as u32);
            let peer = run(&small, w, h, &est, 1);
            assert_eq!(down.fallback, None, "{} k = {k}", est.name());
            assert_eq!(down.total, (w * h) as u64);
            assert_eq!(down.used, peer.used, "{} k = {k}", est.name());
            let a = angle(down.rgb, peer.rgb);
            assert!(a < 1e-3, "{} k = {k}: {a}°", est.name());
        }
    }
}

#[test]
fn factor_one_is_the_full_frame_and_unfiltered_estimators_ignore_k() {
    let px = texture();
    for est in Estimator::all_defaults() {
        let full = run(&px, W, H, &est, 1);
        assert_eq!(full.total, (W * H) as u64);
        if matches!(
            est,
            Estimator::GreyWorld | Estimator::WhitePatch { .. } | Estimator::ShadesOfGrey { .. }
        ) {
            assert_eq!(run(&px, W, H, &est, 4), full, "{}", est.name());
        } else {
            assert_ne!(run(&px, W, H, &est, 4).rgb, full.rgb, "{}", est.name());
        }
    }
}

#[test]
fn same_bits_for_any_thread_count() {
    let px = texture();
    let est = filtered()[1];
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| run(&px, W, H, &est, 4));
    let b = three.install(|| run(&px, W, H, &est, 4));
    assert_eq!(a, b);
}

#[test]
fn other_factors_are_refused_naming_the_parameter() {
    let px = texture();
    let view = ImageView::new(W, H, &px).unwrap();
    for k in [0u32, 3, 16] {
        let opts = EstimateOptions {
            downsample: k,
            ..EstimateOptions::default()
        };
        let err = estimate(&view, &filtered()[0], &opts, &mut Scratch::default()).unwrap_err();
        assert!(err.to_string().contains("downsample"), "{err}");
    }
}
