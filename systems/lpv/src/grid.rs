//! Cascade grids: sizes, snapping to the camera, world ↔ cell coordinates, lookup weights.
//!
//! Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
//! Illumination" (I3D 2010), §6: nested grids of the same resolution around the camera, each
//! coarser level with twice the cell size, each moved only in whole cells of its own size so
//! that the discretisation of a static scene does not change while the camera moves (a grid
//! that follows the camera continuously makes the indirect light swim).
//!
//! Level 0 is the finest. A cascade's cells are the world-aligned cubes
//! `[i·s, (i+1)·s)³` for integer `i`; the cascade holds the `N³` of them starting at
//! `origin_cell = floor(camera / s) − N/2`. Because `s_{k+1} = 2·s_k`, every boundary of a coarse
//! cell is also a boundary of a fine cell, so a camera move that stays inside its finest cell
//! moves no cascade at all.

use glam::{IVec3, Vec3};

use crate::error::LpvError;

/// Largest `|camera / cell size|` accepted (2²⁴: beyond it f32 cannot hold every cell index).
const MAX_CELL_COORD: f32 = 16_777_216.0;

/// Smallest finest cell [`LpvConfig::fitted_cell_size`] gives: 2⁻⁹ m (about 2 mm, within the
/// validated range's 10⁻³ m).
pub const FITTED_MIN_CELL: f32 = 1.0 / 512.0;
/// Largest finest cell [`LpvConfig::fitted_cell_size`] gives: 64 m (the 3 default cascades
/// then hold a scene 3 km across).
pub const FITTED_MAX_CELL: f32 = 64.0;

/// Sizes of the cascade set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpvConfig {
    /// Cells per axis of every cascade; default 32 (the paper's 32³). Range 2..=128, even.
    pub resolution: u32,
    /// Number of cascades; default 3 (the paper's Crytek Sponza setup). Range 1..=8.
    pub cascades: u32,
    /// Edge of a finest-level cell in metres; default 0.25 m. Level `k` has `s·2^k`. With 32
    /// cells the finest cascade spans 8 m (the camera ±4 m: a room) and the third 32 m (an
    /// atrium the size of Crytek Sponza's), and 8 iterations carry light 2 m in the finest
    /// level and 8 m in the coarsest. Range: finite, 1e-3..=1e3 m.
    pub finest_cell_size: f32,
    /// Width of the band, in cells of the cascade concerned, over which a cascade's lookup
    /// weight fades from 1 inside to 0 at the centres of its outermost cells; default 2.
    /// Range 0..=resolution/4.
    pub blend_cells: f32,
}

impl Default for LpvConfig {
    fn default() -> Self {
        Self {
            resolution: 32,
            cascades: 3,
            finest_cell_size: 0.25,
            blend_cells: 2.0,
        }
    }
}

impl LpvConfig {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), LpvError> {
        if !(2..=128).contains(&self.resolution) || !self.resolution.is_multiple_of(2) {
            return Err(LpvError::InvalidConfig {
                parameter: "resolution",
                reason: format!("must be even and in 2..=128, got {}", self.resolution),
            });
        }
        if !(1..=8).contains(&self.cascades) {
            return Err(LpvError::InvalidConfig {
                parameter: "cascades",
                reason: format!("must be in 1..=8, got {}", self.cascades),
            });
        }
        let s = self.finest_cell_size;
        if !(s.is_finite() && (1e-3..=1e3).contains(&s)) {
            return Err(LpvError::InvalidConfig {
                parameter: "finest_cell_size",
                reason: format!("must be finite and in 0.001..=1000 m, got {s}"),
            });
        }
        let b = self.blend_cells;
        if !(b.is_finite() && b >= 0.0 && b <= self.resolution as f32 / 4.0) {
            return Err(LpvError::InvalidConfig {
                parameter: "blend_cells",
                reason: format!(
                    "must be finite and in 0..={} (resolution / 4), got {b}",
                    self.resolution / 4
                ),
            });
        }
        Ok(())
    }

    /// The finest cell size fitted to a scene whose geometry lies in the box `lo..=hi` (m),
    /// seen from `camera` (m): the smallest power of two of metres (2⁻⁹..=2⁶ m) with which
    /// the coarsest cascade's interior — where VPLs are injected, [`Cascade::is_interior`] —
    /// holds the whole box wherever the camera sits inside its finest cell,
    ///
    /// ```text
    /// R = max over axes of max(hi − camera, camera − lo, 0)     (farthest geometry, Chebyshev)
    /// s = 2^⌈log₂(R / ((N/2 − 3/2 − b) · 2^(C−1)))⌉
    /// ```
    ///
    /// (`N` cells per axis, `C` cascades, `b` blend cells; the camera sits in grid cell `N/2`,
    /// so the interior reaches at least `N/2 − 3/2 − b` cells of the coarsest level from it
    /// on every side). Why this rule: a VPL outside every cascade's interior is dropped, so a
    /// cell too small for the scene loses light (a 0.55 m box seen from 0.8 m in front
    /// needs `R = 1.36 m`); a cell larger than needed spreads the light of the geometry near
    /// the camera — the finest cascade, which covers what the camera sees closest — over
    /// fewer cells than the scene allows (a fixed 0.25 m cell puts two cells across a 0.55 m
    /// box). Rounding up to a power of two keeps every cell boundary on a binary grid of the
    /// world (the same cells for every scene of a similar size) and errs on the side of
    /// coverage. A box of zero extent (or a camera on it) gives the smallest size. Errors on
    /// an invalid configuration or non-finite inputs.
    pub fn fitted_cell_size(&self, lo: Vec3, hi: Vec3, camera: Vec3) -> Result<f32, LpvError> {
        self.validate()?;
        if !(lo.is_finite() && hi.is_finite() && camera.is_finite()) {
            return Err(LpvError::InvalidCamera {
                position: camera.to_array(),
                reason: "the camera or the scene bounds are not finite",
            });
        }
        let reach = (hi - camera).max(camera - lo).max(Vec3::ZERO).max_element();
        let cells = self.resolution as f32 / 2.0 - 1.5 - self.blend_cells;
        let coarsest = (1u32 << (self.cascades - 1)) as f32;
        let need = reach / (cells.max(0.5) * coarsest);
        let mut s = FITTED_MIN_CELL;
        while s < need && s < FITTED_MAX_CELL {
            s *= 2.0;
        }
        Ok(s)
    }

    /// [`Self::fitted_cell_size`], made finer where the camera stands in a smaller space: with
    /// `surroundings` = `R` the reach of that space (m; the farthest of the nearest surfaces
    /// around the camera, `eyelight_world::probe::surroundings`), the coarsest cascade's
    /// interior, `(N/2 − 3/2 − b)·2^(C−1)` finest cells from the camera, is made to hold `2R`
    /// (so the cascade below it holds the space itself):
    ///
    /// ```text
    /// s_near = 2^⌈log₂(2R / ((N/2 − 3/2 − b) · 2^(C−1)))⌉,   s = min(s_scene, s_near)
    /// ```
    ///
    /// Why: the whole-scene rule alone sizes the cells of a closed room by its sunlit
    /// surroundings (a 4 m room on a 60 m lawn gets 1 m cells, four across the room, and the
    /// outside's light flows through its walls). VPLs beyond the coarsest cascade are dropped
    /// (counted in the frame report), which is what a closed room wants and what an open place
    /// (no surroundings: `None`) never gets. Errors as [`Self::fitted_cell_size`].
    pub fn fitted_cell_size_near(
        &self,
        lo: Vec3,
        hi: Vec3,
        camera: Vec3,
        surroundings: Option<f32>,
    ) -> Result<f32, LpvError> {
        let whole = self.fitted_cell_size(lo, hi, camera)?;
        let Some(near) = surroundings.filter(|d| d.is_finite() && *d > 0.0) else {
            return Ok(whole);
        };
        let cells = (self.resolution as f32 / 2.0 - 1.5 - self.blend_cells).max(0.5);
        let coarsest = (1u32 << (self.cascades - 1)) as f32;
        let need = 2.0 * near / (cells * coarsest);
        let mut s = FITTED_MIN_CELL;
        while s < need && s < FITTED_MAX_CELL {
            s *= 2.0;
        }
        Ok(s.min(whole))
    }

    /// This configuration with [`Self::fitted_cell_size`] as its finest cell size.
    pub fn fitted(self, lo: Vec3, hi: Vec3, camera: Vec3) -> Result<LpvConfig, LpvError> {
        Ok(LpvConfig {
            finest_cell_size: self.fitted_cell_size(lo, hi, camera)?,
            ..self
        })
    }

    /// Cell size of level `level` in metres: `finest_cell_size · 2^level` (exact in f32).
    pub fn cell_size(&self, level: u32) -> f32 {
        self.finest_cell_size * (1u32 << level) as f32
    }

    /// The cascades snapped around `camera` (metres, world space), finest first.
    pub fn cascades_around(&self, camera: Vec3) -> Result<Vec<Cascade>, LpvError> {
        self.validate()?;
        (0..self.cascades)
            .map(|level| Cascade::around(camera, level, self.cell_size(level), self))
            .collect()
    }
}

/// One snapped grid of the cascade set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cascade {
    /// 0 for the finest level.
    pub level: u32,
    /// Cell edge in metres.
    pub cell_size: f32,
    /// Cells per axis.
    pub resolution: u32,
    /// World cell index of the cell at grid index (0, 0, 0); its corner is at
    /// `origin_cell · cell_size` metres.
    pub origin_cell: IVec3,
    /// Lookup fade width in cells (see [`LpvConfig::blend_cells`]).
    pub blend_cells: f32,
    /// The camera the cascade was snapped around, m, unsnapped: the centre of the blending
    /// regions ([`Cascade::weight`], [`Cascade::injection_weight`]).
    pub camera: Vec3,
}

impl Cascade {
    /// The cascade of `level` snapped around `camera`: `origin_cell = floor(camera / s) − N/2`
    /// per axis, so the camera's cell is grid cell `N/2`.
    pub fn around(
        camera: Vec3,
        level: u32,
        cell_size: f32,
        config: &LpvConfig,
    ) -> Result<Cascade, LpvError> {
        let position = camera.to_array();
        if !camera.is_finite() {
            return Err(LpvError::InvalidCamera {
                position,
                reason: "not finite",
            });
        }
        let c = camera / cell_size;
        if c.abs().max_element() >= MAX_CELL_COORD {
            return Err(LpvError::InvalidCamera {
                position,
                reason: "farther than 2^24 cells from the world origin",
            });
        }
        let half = (config.resolution / 2) as i32;
        let origin_cell = c.floor().as_ivec3() - IVec3::splat(half);
        Ok(Cascade {
            level,
            cell_size,
            resolution: config.resolution,
            origin_cell,
            blend_cells: config.blend_cells,
            camera,
        })
    }

    /// Number of cells, `N³`.
    pub fn cell_count(&self) -> usize {
        let n = self.resolution as usize;
        n * n * n
    }

    /// World position of the grid's minimum corner in metres.
    pub fn origin(&self) -> Vec3 {
        self.origin_cell.as_vec3() * self.cell_size
    }

    /// Continuous grid coordinates of a world point, in cells: `p / s − origin_cell` (cell
    /// `(i, j, k)` covers `[i, i+1) × [j, j+1) × [k, k+1)`, its centre at `+0.5`).
    pub fn grid_coords(&self, p: Vec3) -> Vec3 {
        p / self.cell_size - self.origin_cell.as_vec3()
    }

    /// The grid cell containing `p`, or `None` outside the grid (or for a non-finite `p`).
    pub fn cell_of(&self, p: Vec3) -> Option<[u32; 3]> {
        let u = self.grid_coords(p);
        let n = self.resolution as f32;
        if !(u.is_finite() && u.min_element() >= 0.0 && u.max_element() < n) {
            return None;
        }
        let f = u.floor();
        Some([f.x as u32, f.y as u32, f.z as u32])
    }

    /// Linear index of grid cell `(x, y, z)`: `(z·N + y)·N + x` (x fastest).
    pub fn cell_index(&self, cell: [u32; 3]) -> usize {
        let n = self.resolution as usize;
        (cell[2] as usize * n + cell[1] as usize) * n + cell[0] as usize
    }

    /// World position of the centre of grid cell `cell`, in metres.
    pub fn cell_center(&self, cell: [u32; 3]) -> Vec3 {
        (self.origin_cell.as_vec3()
            + Vec3::new(cell[0] as f32, cell[1] as f32, cell[2] as f32)
            + 0.5)
            * self.cell_size
    }

    /// Distance in cells from `p` to the border of the region where trilinear interpolation
    /// has all eight neighbours (the box of the outermost cell centres, `[0.5, N − 0.5]³` in
    /// grid coordinates); negative outside it. Meaningless for a non-finite `p` (the callers
    /// below test that first: a min over components would skip a NaN).
    pub fn inset(&self, p: Vec3) -> f32 {
        let u = self.grid_coords(p);
        let hi = self.resolution as f32 - 0.5;
        let lo = (u - 0.5).min_element();
        let up = (Vec3::splat(hi) - u).min_element();
        lo.min(up)
    }

    /// Distance from the camera to `p` in cells of this cascade, along the axis where it is
    /// largest: `‖p − camera‖∞ / s` (NaN for a non-finite `p`).
    pub fn reach(&self, p: Vec3) -> f32 {
        (p - self.camera).abs().max_element() / self.cell_size
    }

    /// Reach (cells) up to which a lookup reads this cascade at full weight:
    /// `N/2 − 3/2 − blend_cells`. The camera lies in grid cell `N/2` (offset `f ∈ [0, 1)`
    /// within it), so a point within `N/2 − 3/2` cells of it lies inside the box of cell
    /// centres on every axis: the whole blending region is inside the grid wherever the
    /// camera sits in its cell.
    pub fn full_reach(&self) -> f32 {
        self.resolution as f32 / 2.0 - 1.5 - self.blend_cells
    }

    /// The weight of this cascade in a lookup at `p`: 1 within [`Self::full_reach`] cells of
    /// the camera, falling linearly to 0 over the next `blend_cells` cells
    /// (`clamp((full_reach + b − reach(p)) / b, 0, 1)`; a step at `full_reach` when `b` is 0;
    /// 0 for a non-finite `p`). The indirect term sums every cascade's irradiance times its
    /// weight (see [`crate::lookup`]).
    ///
    /// The weight is centred on the camera itself, not on the snapped grid (Kaplanyan &
    /// Dachsbacher 2010, §6 fade at the snapped grid's border): the grid moves in whole cells,
    /// so a border-centred fade jumps by `1/b` when the camera crosses a cell boundary, and
    /// the indirect light with it (7 % in the `motion` test for a 1 mm step across a 0.125 m
    /// cell); centred on the camera it moves by the step alone.
    pub fn weight(&self, p: Vec3) -> f32 {
        self.fade(p, self.full_reach())
    }

    /// The share of a VPL at `p` that this cascade takes of what the finer cascades left
    /// (see [`crate::inject_vpls`]): 1 within `full_reach − blend_cells` cells of the camera,
    /// falling linearly to 0 at [`Self::full_reach`] — the band where the lookup still reads
    /// this cascade at full weight, so a VPL shared with the next coarser cascade is seen
    /// whole. Centred on the camera for the reason [`Self::weight`] gives.
    pub fn injection_weight(&self, p: Vec3) -> f32 {
        self.fade(p, self.full_reach() - self.blend_cells)
    }

    /// `clamp((inner + b − reach(p)) / b, 0, 1)`, a step at `inner` for `b = 0`; 0 for a
    /// non-finite `p`.
    fn fade(&self, p: Vec3, inner: f32) -> f32 {
        // (A min or max over components skips a NaN: test the point itself.)
        if !p.is_finite() {
            return 0.0;
        }
        let d = self.reach(p);
        let b = self.blend_cells;
        if b <= 0.0 {
            return if d <= inner { 1.0 } else { 0.0 };
        }
        ((inner + b - d) / b).clamp(0.0, 1.0)
    }

    /// Whether `p` lies within [`Self::full_reach`] cells of the camera, where the lookup
    /// reads this cascade at full weight: where the coarsest cascade takes VPLs (the finer
    /// ones hand theirs on by [`Self::injection_weight`]).
    pub fn is_interior(&self, p: Vec3) -> bool {
        p.is_finite() && self.reach(p) <= self.full_reach()
    }
}
