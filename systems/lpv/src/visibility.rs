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
//! u(t) = g₀(a) + t·(g₀(c) − g₀(a)) + ½,         g₀(x) = x/s₀ − origin₀  (GV coordinates)
//! K = max(1, ⌈2·‖g₀(c) − g₀(a)‖∞⌉) samples, t = i/K, i = 0..K−1 (at most half a GV cell
//!     apart along each axis, so an axis-aligned wall's one-cell slab that the path crosses by
//!     half a cell or more is never stepped over; one cell apart measured worse, below)
//! T(p, c) = Π over the distinct GV cells ⌊u(t)⌋ inside the volume of (1 − clamp(c₀·b₀ + |c₁·b⃗·ω|, 0, 1))
//! ```
//!
//! with `ω = (c − a)/‖c − a‖` and `b` the GV cell's blocking SH (the propagation's two-sided
//! evaluation, `crate::propagate`). Samples outside the finest volume block nothing. The
//! weights of the eight corners become `w_c·T_c`. Renormalising them by `Σ w_c·T_c`, as DDGI
//! does, was measured and is worse here: the visible corner cells of a coarse cascade inside a
//! closed room hold light that leaked in through its propagation, and renormalising gives
//! them the weight of the occluded ones (outside bench, `window_room_thin`, LPV against one
//! bounce: 9.75 before, 10.88 renormalised, 6.07 not, with samples one GV cell apart; half
//! a cell apart and the propagation's first step occluded: 4.21; docs/gi.md). In free space
//! `T = 1` and the lookup is the plain trilinear one. A corner behind the receiver's own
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
    /// (LPV against one bounce, thin / thick window room / two rooms and a door): `s₀` 4.21 /
    /// 0.648 / 0.758, `½·s₀` 3.49 / 0.591 / 0.755, `¼·s₀` 3.39 / 0.594 / 0.788, `0` 3.40 /
    /// 0.593 / 0.784; `½·s₀` hurts the scene with an opening least.
    pub fn start(&self, p: Vec3, n: Vec3) -> Vec3 {
        p + n * (0.5 * self.fine.cell_size)
    }

    /// The transmittance `T(a, c)` of the module documentation, in [0, 1], from the start
    /// point `a` to the world point `c` (a coarse cell's centre). Non-finite input gives 1.
    pub fn transmittance(&self, a: Vec3, c: Vec3) -> f32 {
        let ua = self.fine.grid_coords(a) + 0.5;
        let d = self.fine.grid_coords(c) + 0.5 - ua;
        let w = c - a;
        let len = w.length();
        if !(ua.is_finite() && d.is_finite() && len > 0.0 && len.is_finite()) {
            return 1.0;
        }
        let dir = w / len;
        let y = sh::basis(dir);
        let steps = (2.0 * d.abs().max_element()).ceil().max(1.0) as u32;
        let m = (self.gv.resolution() + 1) as f32;
        let mut t = 1.0f32;
        let mut prev = usize::MAX;
        for i in 0..steps {
            let u = ua + d * (i as f32 / steps as f32);
            if !(u.min_element() >= 0.0 && u.max_element() < m) {
                continue;
            }
            let f = u.floor();
            let cell = self.gv.cell_index(f.x as usize, f.y as usize, f.z as usize);
            if cell == prev {
                continue;
            }
            prev = cell;
            let b = self.gv.cell(cell);
            let l1 = b[1] * y[1] + b[2] * y[2] + b[3] * y[3];
            t *= 1.0 - (b[0] * y[0] + l1.abs()).clamp(0.0, 1.0);
            if t == 0.0 {
                break;
            }
        }
        t
    }
}
