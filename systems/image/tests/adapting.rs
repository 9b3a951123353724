//! Contract: the adapting luminance (`LuminanceStats::adapting`, what the
//! eye adapts to) cannot be fooled by empty pixels, a small very bright
//! region or a uniform frame: pixels below the threshold of visibility
//! (void, black) do not move it whatever their share; a region covering a
//! fraction `f` of the visible field moves `log2` of it by `f` times its
//! log2-ratio to the rest, never more; a frame of one luminance meters as
//! that luminance; and it agrees with a naive f64 computation.
//!
//! Why: the walkthrough's eye follows this number; with the plain
//! log-average a frame that is a quarter void (the Cornell box seen wider
//! than it is) metered 10⁻² cd/m² while its median pixel was 3.6 cd/m².

use eyelight_color::luminance_f32;
use eyelight_image::stats::*;

fn stats(px: &[[f32; 3]]) -> LuminanceStats {
    luminance_stats(px, StatsOptions::default())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

/// A frame of varied visible content: a ramp of greys and colours from
/// 0.05 to 500 cd/m².
fn content(n: usize) -> Vec<[f32; 3]> {
    (0..n)
        .map(|i| {
            let t = i as f32 / n as f32;
            let l = 0.05 * 10f32.powf(4.0 * t);
            match i % 3 {
                0 => [l; 3],
                1 => [1.4 * l, 0.9 * l, 0.6 * l],
                _ => [0.5 * l, 1.0 * l, 1.6 * l],
            }
        })
        .collect()
}

#[test]
fn the_threshold_is_the_rods_absolute_threshold_of_ferwerda_1996() {
    // 10^−2.86 scotopic cd/m², over V/Y = 0.843 of D65 white.
    assert!(rel(scotopic_visibility_threshold(), 1.3804e-3) < 1e-4);
    assert!(rel(visibility_threshold(), 1.3804e-3 / 0.8434) < 2e-3);
}

#[test]
fn a_uniform_frame_meters_as_its_luminance() {
    for l in [2e-3f32, 0.04, 1.0, 37.0, 2.1e3, 1e5, 3e8] {
        let s = stats(&vec![[l; 3]; 5000]);
        assert_eq!(s.visible, 5000);
        // Y of a grey is the f32 sum of the weights times l: within 1e-6.
        assert!(rel(s.adapting, l as f64) < 1e-6, "{l}: {}", s.adapting);
    }
    // Below the threshold nothing is visible: the frame's log-average (the
    // eye in the dark), still its luminance up to δ.
    let s = stats(&vec![[1e-4; 3]; 5000]);
    assert_eq!(s.visible, 0);
    assert!(
        rel(s.adapting, 1e-4 + DEFAULT_DELTA) < 1e-6,
        "{}",
        s.adapting
    );
}

#[test]
fn empty_and_black_pixels_do_not_drag_it_whatever_their_share() {
    let c = content(30_000);
    let base = stats(&c).adapting;
    for void in [0.05, 0.25, 0.5, 0.9] {
        let n = (c.len() as f64 * void / (1.0 - void)) as usize;
        let mut px = c.clone();
        // Void (exactly 0) and sub-threshold black, interleaved.
        px.extend((0..n).map(|i| if i % 2 == 0 { [0.0; 3] } else { [1e-4; 3] }));
        let s = stats(&px);
        assert_eq!(s.visible, c.len() as u64);
        assert!(
            rel(s.adapting, base) < 1e-9,
            "{void}: {} vs {base}",
            s.adapting
        );
        // The plain log-average is dragged, by more than a stop from a
        // quarter void on.
        assert!(
            s.log_average < base / if void >= 0.25 { 2.0 } else { 1.01 },
            "{void}: log-average {}",
            s.log_average
        );
    }
}

#[test]
fn a_small_bright_region_moves_it_by_its_share_and_no_more() {
    // A 100 cd/m² field; a sun disc of 1.6·10⁹ cd/m² covering f of it.
    let n = 100_000usize;
    for f in [0.0005, 0.005, 0.02, 0.1] {
        let k = (n as f64 * f) as usize;
        let mut px = vec![[100.0f32; 3]; n];
        for p in px.iter_mut().take(k) {
            *p = [1.6e9; 3];
        }
        let s = stats(&px);
        let share = k as f64 / n as f64;
        let moved = (s.adapting / 100.0).log2();
        let allowed = share * (1.6e9f64 / 100.0).log2();
        assert!(
            moved <= allowed + 1e-9 && moved >= allowed - 1e-6,
            "{f}: moved {moved} EV, share allows {allowed}"
        );
    }
    // With 10 % of the field black besides, the share is of the visible
    // field: the same.
    let mut px = vec![[100.0f32; 3]; 90_000];
    px.extend(vec![[1.6e9f32; 3]; 1_000]);
    let a = stats(&px).adapting;
    px.extend(vec![[0.0f32; 3]; 9_000]);
    assert!(rel(stats(&px).adapting, a) < 1e-9);
}

#[test]
fn it_matches_a_naive_f64_sum_over_the_visible_pixels() {
    let mut px = content(70_001); // two chunks, the second partial
    px.extend(vec![[0.0; 3]; 5000]);
    px.extend(vec![[1e-3; 3]; 5000]);
    px.push([f32::NAN, 1.0, 1.0]);
    let floor = visibility_threshold() as f32;
    let ys: Vec<f64> = px
        .iter()
        .map(|&p| luminance_f32(p))
        .filter(|y| y.is_finite() && *y >= floor)
        .map(|y| y as f64)
        .collect();
    let naive = (ys.iter().map(|y| y.ln()).sum::<f64>() / ys.len() as f64).exp();
    let s = stats(&px);
    assert_eq!(s.visible, ys.len() as u64);
    assert!(rel(s.adapting, naive) < 1e-10, "{} vs {naive}", s.adapting);
    // A custom threshold is honoured.
    let o = StatsOptions {
        visibility: 10.0,
        ..StatsOptions::default()
    };
    let s10 = luminance_stats(&px, o);
    let n10 = ys.iter().filter(|&&y| y >= 10.0).count() as u64;
    assert_eq!(s10.visible, n10);
}
