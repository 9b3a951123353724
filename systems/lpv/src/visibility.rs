//! Receiver-side visibility of a coarse cascade's cells through the finest cascade's geometry
//! volume: the lookup's answer to light that leaks through walls thinner than a coarse cell.
//!
//! A coarse cascade (cells of 0.5-2 m around a room of a few metres) cannot hold a wall: its
//! cells straddle the walls and the roof, so the light of the sunlit outside sits in cells
//! whose centres lie outside the room, and the trilinear lookup inside reads them. The finest
//! cascade's geometry volume resolves the walls (its cells are no wider than the finest cell,
//! and the surface samples fill it, `crate::surface`), so each coarse corner cell the lookup
//! reads is weighted by how much of the straight path from the receiver to the cell's centre
//! that volume lets through — the corner-visibility weighting of irradiance probes (Majercik
//! et al., "Dynamic Diffuse Global Illumination with Ray-Traced Irradiance Probes", JCGT 8(2),
//! 2019, §4: probes behind a wall get no weight, the others are renormalised), with the
//! geometry volume's fuzzy occlusion (Kaplanyan & Dachsbacher, I3D 2010, §5.3) in place of a
//! ray cast (but not renormalised, see below):
//!
//! ```text
//! a = p + ½·s₀·n                                (start half a finest cell off the surface, m)
//! v(t) = g₀(a) + t·(g₀(c) − g₀(a)),             g₀(x) = x/s₀ − origin₀  (GV coordinates:
//!                                                GV cell centres at whole numbers)
//! K = 2·s_k/s₀ + 1 samples for a cascade of cell s_k, t = i/K, i = 0..K−1 (at most half a
//!     GV cell apart on any path to a corner)
//! T(p, c) = Π over the samples of (1 − clamp(c₀·b₀ + |c₁·b⃗·ω|, 0, 1)),  b = GV(v(t)) trilinear
//! ```
//!
//! with `ω = (c − a)/‖c − a‖` and `b` the blocking SH interpolated between the eight nearest
//! GV cells (the propagation's two-sided evaluation, `crate::propagate`; cells outside the
//! volume count as empty). Trilinear and a fixed count keep `T` continuous in the receiver's
//! position: the nearest GV cell and a count that followed the path's length (the first
//! version) made a 1 mm camera step change the indirect term of the outside bench's courtyard
//! by 14 % and of the thin-walled window room by 29 % (`bench.py --motion`; 0.10 % and 0.30 %
//! without the test), since every receiver's paths jumped between cells. The finest
//! geometry volume ends at the finest grid's border, which moves by a whole cell as the camera
//! crosses a cell boundary; so the lookup fades the test out with the finest cascade's own
//! weight, `w_c·(1 − w₀(p)·(1 − T))` (without the fade a 1 mm step across a boundary changed
//! the `motion` test's room by 15 %). The weights of the eight corners become
//! `w_c·(1 − w₀·(1 − T_c))`, not renormalised. Renormalising them by `Σ w_c·T_c`, as DDGI
//! does, was measured and is worse here: the visible corner cells of a coarse cascade inside a
//! closed room hold light that leaked in through its propagation, and renormalising gives
//! them the weight of the occluded ones (outside bench, `window_room_thin`, LPV against one
//! bounce: 9.75 before, 10.88 renormalised, 6.07 not, with the first version's nearest-cell
//! samples; docs/gi.md). In free space `T = 1` and the lookup is the plain trilinear one. A corner behind the receiver's own
//! surface lies beyond that surface's GV cell, so the same test drops it (the receiver-side
//! test). The lookup applies it to every cascade, the finest included (whose corners beyond a
//! zero-thickness wall hold the light of the other side).

use glam::Vec3;

use crate::grid::Cascade;
use crate::sh;
use crate::volume::GeometryVolume;

/// The finest cascade and its geometry volume, and where a receiver's paths start.
#[derive(Debug, Clone, Copy)]
pub struct Occluder<'a> {
    /// The finest cascade (its grid places the geometry volume).
    pub fine: &'a Cascade,
    /// Its geometry volume.
    pub gv: &'a GeometryVolume,
}

impl Occluder<'_> {
    /// The start of the receiver's paths: `p + ½·s₀·n` (m). Measured on the outside bench
    /// with the first, nearest-cell version of the test (LPV against one bounce, thin / thick
    /// window room / two rooms and a door): `s₀` 4.21 / 0.648 / 0.758, `½·s₀` 3.49 / 0.591 /
    /// 0.755, `¼·s₀` 3.39 / 0.594 / 0.788, `0` 3.40 / 0.593 / 0.784; `½·s₀` hurts the scene
    /// with an opening least.
    pub fn start(&self, p: Vec3, n: Vec3) -> Vec3 {
        p + n * (0.5 * self.fine.cell_size)
    }

    /// The number of samples on a path to a corner of a cascade of cell `cell_size`:
    /// `K = 2·s/s₀ + 1`, so that they lie at most half a finest cell apart on any path to one
    /// of the eight corners (`‖Δu‖∞ ≤ s/s₀ + ½`). Fixed per cascade: a count that followed
    /// the path's length would jump, and the transmittance with it, as the receiver moves.
    pub fn samples(&self, cell_size: f32) -> u32 {
        (2.0 * (cell_size / self.fine.cell_size)) as u32 + 1
    }

    /// The geometry volume's blocking SH at GV coordinates `v` (`g₀(x)`, GV cell centres at
    /// whole numbers), trilinear between the eight nearest GV cells, those outside the volume
    /// counting as empty; corners summed x fastest, then y, then z.
    pub fn blocking_at(&self, v: Vec3) -> [f32; 4] {
        let m = self.gv.resolution() as i64 + 1;
        let f0 = v.floor();
        let fr = v - f0;
        let i0 = [f0.x as i64, f0.y as i64, f0.z as i64];
        let mut b = [0.0f32; 4];
        for corner in 0..8usize {
            let d = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let mut w = 1.0f32;
            let mut cell = [0i64; 3];
            for a in 0..3 {
                w *= if d[a] == 1 { fr[a] } else { 1.0 - fr[a] };
                cell[a] = i0[a] + d[a] as i64;
            }
            if cell.iter().any(|&c| c < 0 || c >= m) {
                continue;
            }
            let g = self.gv.cell(self.gv.cell_index(
                cell[0] as usize,
                cell[1] as usize,
                cell[2] as usize,
            ));
            for (o, g) in b.iter_mut().zip(g) {
                *o += w * g;
            }
        }
        b
    }

    /// The transmittance `T(a, c)` of the module documentation over `steps` samples
    /// ([`Self::samples`]), in [0, 1], from the start point `a` to the world point `c` (a
    /// corner cell's centre). Non-finite input gives 1.
    pub fn transmittance(&self, a: Vec3, c: Vec3, steps: u32) -> f32 {
        let va = self.fine.grid_coords(a);
        let d = self.fine.grid_coords(c) - va;
        let w = c - a;
        let len = w.length();
        if !(va.is_finite() && d.is_finite() && len > 0.0 && len.is_finite()) {
            return 1.0;
        }
        let dir = w / len;
        let y = sh::basis(dir);
        let m = self.gv.resolution() as f32;
        let mut t = 1.0f32;
        for i in 0..steps {
            let v = va + d * (i as f32 / steps as f32);
            if !(v.min_element() > -1.0 && v.max_element() < m + 1.0) {
                continue;
            }
            let b = self.blocking_at(v);
            let l1 = b[1] * y[1] + b[2] * y[2] + b[3] * y[3];
            t *= 1.0 - (b[0] * y[0] + l1.abs()).clamp(0.0, 1.0);
        }
        t
    }
}
