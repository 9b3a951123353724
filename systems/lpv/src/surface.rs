//! Surface samples of a scene's triangles in world (or object) space: geometry-volume surfels
//! that no view chooses, so the geometry volume does not change while the camera moves.
//!
//! Kaplanyan & Dachsbacher 2010, §5.3 fill the geometry volume from the surfels that the RSMs
//! and the camera's G-buffer happen to see. Those change with every camera move: a 1 mm step
//! picks other G-buffer texels, with other areas (their footprint grows with the view depth
//! squared), and a texel near a geometry-volume cell boundary lands in the other cell; the
//! occlusion, and with it the indirect term, then moves with the camera. The samples here
//! depend on the triangles and on a spacing only, so for a static scene the geometry volume
//! of a cascade holds the same bits wherever the camera is (the cascades move in whole
//! cells, and a sample's cell is a world cell); they also hold the surfaces no view sees (the
//! back of a wall, a roof seen from inside).
//!
//! **Sampling.** A triangle `(a, b, c)` of area `A` whose longest edge is `L` is cut into `k²`
//! congruent triangles by `k = ⌈L / spacing⌉` divisions of each edge (capped at
//! [`MAX_DIVISIONS`]); each piece is one sample at its centroid with area `A / k²` and the
//! triangle's unit normal `(b − a) × (c − a) / |…|`. The samples' areas sum to `A` exactly in
//! real arithmetic, and no sample stands for a piece larger than `spacing` across, so with a
//! spacing of half the finest cell each surface that crosses a cell is cut into pieces
//! smaller than the cell and binned where it lies. A degenerate triangle (zero area, or
//! non-finite) gives no sample and is counted.

use glam::Vec3;

use crate::inject::Surfel;

/// Most divisions per edge of one triangle (`MAX_DIVISIONS²` samples at most).
pub const MAX_DIVISIONS: u32 = 256;

/// The samples of a triangle list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceSamples {
    /// One surfel per sample, triangle by triangle, in each triangle the pieces row by row.
    pub surfels: Vec<Surfel>,
    /// For each surfel, the index of its triangle in the input.
    pub triangle: Vec<u32>,
    /// Triangles that gave no sample (zero area or a non-finite vertex).
    pub degenerate: u64,
}

/// How many samples [`sample_triangles`] makes of the triangle `(a, b, c)` with `spacing`
/// (0 for a degenerate one): `k²` with `k = ⌈longest edge / spacing⌉` in `1..=MAX_DIVISIONS`.
pub fn sample_count(a: Vec3, b: Vec3, c: Vec3, spacing: f32) -> u32 {
    divisions(a, b, c, spacing).map_or(0, |k| k * k)
}

fn divisions(a: Vec3, b: Vec3, c: Vec3, spacing: f32) -> Option<u32> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    let n = (b - a).cross(c - a);
    if !(n.length_squared() > 0.0 && n.is_finite()) {
        return None;
    }
    let l = (b - a).length().max((c - b).length()).max((a - c).length());
    let k = if spacing > 0.0 && spacing.is_finite() {
        (l / spacing).ceil().clamp(1.0, MAX_DIVISIONS as f32) as u32
    } else {
        1
    };
    Some(k)
}

/// The samples of `triangles` (each three vertices, m) at `spacing` (m; see the module
/// documentation). Deterministic: the same inputs give the same samples in the same order.
pub fn sample_triangles(triangles: &[[Vec3; 3]], spacing: f32) -> SurfaceSamples {
    let mut out = SurfaceSamples::default();
    for (t, &[a, b, c]) in triangles.iter().enumerate() {
        let Some(k) = divisions(a, b, c, spacing) else {
            out.degenerate += 1;
            continue;
        };
        let cross = (b - a).cross(c - a);
        let normal = cross.normalize();
        let area = 0.5 * cross.length() / (k * k) as f32;
        let (u, v) = ((b - a) / k as f32, (c - a) / k as f32);
        // Piece (i, j) with i + j < k: the upright triangle at a + i·u + j·v (centroid at
        // barycentric offsets (i + 1/3, j + 1/3)) and, when i + j < k − 1, the inverted one
        // beside it (centroid (i + 2/3, j + 2/3)).
        for j in 0..k {
            for i in 0..k - j {
                let mut push = |fi: f32, fj: f32| {
                    out.surfels.push(Surfel {
                        position: (a + u * fi + v * fj).to_array(),
                        normal: normal.to_array(),
                        area,
                    });
                    out.triangle.push(t as u32);
                };
                push(i as f32 + 1.0 / 3.0, j as f32 + 1.0 / 3.0);
                if i + j + 1 < k {
                    push(i as f32 + 2.0 / 3.0, j as f32 + 2.0 / 3.0);
                }
            }
        }
    }
    out
}
