//! The error metrics of a rendered frame against its reference (HDR relative MSE, mean
//! relative error, the display frame's mean CIE76 ΔE*ab under a fixed photographic curve) and
//! the Pareto front of speed against error, which `eyelight sweep` reports and the automatic
//! choice ([`crate::lpv_auto::choose`]) reads. The formulas and their sources are in the
//! documentation of `eyelight sweep` (`src/cli/sweep.rs`).

use eyelight_tonemap::reinhard::ReinhardCurve;

/// Rec.709 luminance (`eyelight_color::luminance`, in f64).
pub fn luminance(p: &[f32; 3]) -> f64 {
    eyelight_color::luminance(p.map(f64::from))
}

/// Relative MSE and mean relative error of `l` against `r` (module docs).
pub fn errors(l: &[[f32; 3]], r: &[[f32; 3]]) -> (f64, f64) {
    let (mut num, mut den, mut mean_r) = (0.0, 0.0, 0.0);
    for (a, b) in l.iter().zip(r) {
        let (ya, yb) = (luminance(a), luminance(b));
        num += (ya - yb) * (ya - yb);
        den += yb * yb;
        mean_r += yb;
    }
    let n = r.len().max(1) as f64;
    mean_r /= n;
    let floor = (1e-3 * mean_r).max(f64::MIN_POSITIVE);
    let mut rel = 0.0;
    for (a, b) in l.iter().zip(r) {
        let (ya, yb) = (luminance(a), luminance(b));
        rel += (ya - yb).abs() / yb.max(floor);
    }
    let rel_mse = if den > 0.0 {
        num / den
    } else if num > 0.0 {
        f64::INFINITY
    } else {
        0.0
    };
    (rel_mse, rel / n)
}

/// The display frame (linear sRGB in [0, 1]) of `hdr` under the fixed
/// photographic curve `curve` (module docs).
fn display(hdr: &[[f32; 3]], curve: &ReinhardCurve) -> Vec<[f64; 3]> {
    hdr.iter()
        .map(|p| {
            let y = luminance(p);
            let gain = if y > 0.0 { curve.eval(y) / y } else { 0.0 };
            p.map(|c| (c as f64 * gain).clamp(0.0, 1.0))
        })
        .collect()
}

/// CIELAB (CIE 15:2004) of linear Rec.709 `c`, through `m`, the project's
/// one Rec.709 → XYZ matrix ([`rec709_to_xyz`]); white: RGB = 1 (D65, Y = 1).
fn lab(m: &eyelight_color::Mat3, c: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = m.apply(c);
    let [xn, yn, zn] = m.apply([1.0; 3]);
    let f = |t: f64| {
        let d: f64 = 6.0 / 29.0;
        if t > d * d * d {
            t.cbrt()
        } else {
            t / (3.0 * d * d) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(x / xn), f(y / yn), f(z / zn));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// `eyelight_color`'s Rec.709 → XYZ matrix.
fn rec709_to_xyz() -> eyelight_color::Mat3 {
    eyelight_color::Primaries::REC709
        .rgb_to_xyz()
        .expect("Rec.709 primaries are not degenerate")
}

/// The fixed tone curve for a frame whose reference is `reference`.
pub fn curve_of(reference: &[[f32; 3]]) -> ReinhardCurve {
    let n = reference.len().max(1) as f64;
    let log_avg = (reference
        .iter()
        .map(|p| (1e-4 + luminance(p).max(0.0)).ln())
        .sum::<f64>()
        / n)
        .exp();
    ReinhardCurve {
        key: 0.18,
        scale: 0.18 / log_avg,
        white: f64::INFINITY,
    }
}

/// Mean CIE76 ΔE*ab of the display frames of `l` and `r` under `curve`.
pub fn delta_e(l: &[[f32; 3]], r: &[[f32; 3]], curve: &ReinhardCurve) -> f64 {
    let m = rec709_to_xyz();
    let (dl, dr) = (display(l, curve), display(r, curve));
    let sum: f64 = dl
        .iter()
        .zip(&dr)
        .map(|(a, b)| {
            let (a, b) = (lab(&m, *a), lab(&m, *b));
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .sum();
    sum / dr.len().max(1) as f64
}

/// The indices of `points` (time, error) on the Pareto front: no other point
/// is ≤ in both and < in one. In input order.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let (t, e) = points[i];
            !points
                .iter()
                .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_holds_exactly_the_undominated_points() {
        let p = [(1.0, 5.0), (2.0, 3.0), (2.0, 4.0), (3.0, 3.0), (4.0, 1.0)];
        assert_eq!(pareto_front(&p), vec![0, 1, 4]);
    }

    #[test]
    fn errors_of_a_frame_twice_the_reference() {
        let r = vec![[1.0f32, 1.0, 1.0], [2.0, 2.0, 2.0]];
        let l: Vec<[f32; 3]> = r.iter().map(|p| p.map(|c| 2.0 * c)).collect();
        let (mse, rel) = errors(&l, &r);
        assert!((mse - 1.0).abs() < 1e-6 && (rel - 1.0).abs() < 1e-6);
        // CIELAB of white is (100, 0, 0).
        let w = lab(&rec709_to_xyz(), [1.0, 1.0, 1.0]);
        assert!(
            (w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-3 && w[2].abs() < 1e-3,
            "{w:?}"
        );
    }
}
