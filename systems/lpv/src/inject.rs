//! Inputs as plain data (what a GPU pass reads from its textures), and their injection into
//! the light volumes and the geometry volumes.
//!
//! **Units.** The renderer works photometrically: light sources in lm / cd, HDR frames in
//! cd/m². The chain through this crate is
//!
//! ```text
//! RSM texel flux Φ [lm]  = ρ · E_direct [lx] · A [m²]          (reflected flux of the texel)
//! VPL intensity I(ω) [cd] = (Φ/π) · max(n·ω, 0)                (a Lambertian emitter)
//! cell radiance L(ω) [cd/m²] = I(ω) / s²                       (intensity over the cell face)
//! irradiance E(n) [lx]    = ∫ L(ω) max(−n·ω, 0) dω
//! reflected luminance [cd/m²] = ρ · E / π                       (the renderer's diffuse term)
//! ```
//!
//! Nothing in the crate depends on the photometric choice: radiometric inputs (W) give W/sr,
//! W/(m²·sr) and W/m² in the same places.
//!
//! **Bad input** is never a panic and never silently substituted: a texel or surfel with a
//! non-finite field, a negative flux or area, or a normal whose length is outside
//! `[0.5, 2]` is skipped and counted in the report's `rejected`; normals within that range are
//! normalised. A VPL outside every cascade is skipped and counted in `outside`.

use glam::Vec3;

use crate::error::LpvError;
use crate::grid::Cascade;
use crate::sh::{self, Sh4};
use crate::volume::{GeometryVolume, ShVolume};

/// One texel of a reflective shadow map (Dachsbacher & Stamminger, "Reflective Shadow Maps",
/// I3D 2005): a surface point lit directly, as a virtual point light. 40 bytes, `repr(C)`, no
/// padding: a WGSL `struct { position: array<f32,3>, normal: array<f32,3>, flux:
/// array<f32,3>, area: f32 }` mirrors it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct RsmTexel {
    /// World position of the surface point, m.
    pub position: [f32; 3],
    /// Unit surface normal (world space).
    pub normal: [f32; 3],
    /// Reflected flux per colour (linear Rec.709), lm: albedo × direct illuminance × `area`.
    pub flux: [f32; 3],
    /// Surface area the texel stands for, m² (e.g. [`perspective_texel_area`]); it picks the
    /// cascade and, as a [`Surfel`], the blocking potential.
    pub area: f32,
}

impl RsmTexel {
    /// The texel as a geometry surfel (position, normal, area).
    pub fn surfel(&self) -> Surfel {
        Surfel {
            position: self.position,
            normal: self.normal,
            area: self.area,
        }
    }
}

/// A surface sample for the geometry volume (from an RSM or the camera's G-buffer). 28 bytes,
/// `repr(C)`, no padding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct Surfel {
    /// World position, m.
    pub position: [f32; 3],
    /// Unit surface normal.
    pub normal: [f32; 3],
    /// Area, m².
    pub area: f32,
}

/// An isotropic point source of flux (a point light in free space, or an emitter sampled as
/// points): intensity `Φ/(4π)` in every direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct FluxSource {
    /// World position, m.
    pub position: [f32; 3],
    /// Flux per colour, lm.
    pub flux: [f32; 3],
}

/// What an injection did with its inputs.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct InjectReport {
    /// Inputs injected into each cascade, finest first.
    pub injected: Vec<u64>,
    /// Inputs skipped as invalid (non-finite field, negative flux or area, degenerate normal).
    pub rejected: u64,
    /// Valid inputs outside every cascade (for VPLs: outside every cascade's interior).
    pub outside: u64,
}

/// Area in m² of the surface seen by one texel of a `width × height` perspective view with full
/// fields of view `fov_x`, `fov_y` (radians) at view depth `z` (m):
/// `A = 4·z²·tan(fov_x/2)·tan(fov_y/2) / (W·H)` (Kaplanyan & Dachsbacher 2010, §5.3), the
/// footprint perpendicular to the view direction.
pub fn perspective_texel_area(z: f32, fov_x: f32, fov_y: f32, width: u32, height: u32) -> f32 {
    let tx = libm::tanf(0.5 * fov_x);
    let ty = libm::tanf(0.5 * fov_y);
    4.0 * z * z * tx * ty / (width as f32 * height as f32)
}

/// Area in m² of one texel of a `width × height` orthographic view covering
/// `extent_x × extent_y` metres (a directional light's RSM): `extent_x·extent_y / (W·H)`.
pub fn orthographic_texel_area(extent_x: f32, extent_y: f32, width: u32, height: u32) -> f32 {
    extent_x * extent_y / (width as f32 * height as f32)
}

/// A unit normal from a stored one, or `None` when it is not finite or its length is outside
/// `[0.5, 2]` (a normal that far from unit is a broken texel, not a rounding error).
fn unit_normal(n: [f32; 3]) -> Option<Vec3> {
    let v = Vec3::from_array(n);
    let len = v.length();
    if !(len.is_finite() && (0.5..=2.0).contains(&len)) {
        return None;
    }
    Some(v / len)
}

fn valid_rgb(v: [f32; 3]) -> bool {
    v.iter().all(|c| c.is_finite() && *c >= 0.0)
}

fn valid_point(v: [f32; 3]) -> bool {
    v.iter().all(|c| c.is_finite())
}

fn valid_area(a: f32) -> bool {
    a.is_finite() && a >= 0.0
}

fn check_volumes(what: &str, cascades: &[Cascade], volumes: &[ShVolume]) -> Result<(), LpvError> {
    let ok = cascades.len() == volumes.len()
        && cascades
            .iter()
            .zip(volumes)
            .all(|(c, v)| c.resolution == v.resolution());
    if ok {
        Ok(())
    } else {
        Err(LpvError::Mismatch(format!(
            "{what}: {} cascades but {} volumes (or their resolutions differ)",
            cascades.len(),
            volumes.len()
        )))
    }
}

/// The level a VPL of surface area `area` starts looking from: the finest cascade whose cell
/// edge is at least the texel's footprint `√area` (Kaplanyan & Dachsbacher 2010, §6: a VPL
/// goes into one cascade chosen by its size, so no flux is counted twice), or the coarsest.
fn footprint_level(cascades: &[Cascade], area: f32) -> usize {
    let f = area.sqrt();
    cascades
        .iter()
        .position(|c| c.cell_size >= f)
        .unwrap_or(cascades.len().saturating_sub(1))
}

/// The cascades a VPL or source at `p` goes into, from level `start` on, and the share of its
/// flux each takes: each cascade takes [`Cascade::injection_weight`]`(p)` of what the finer
/// ones left, the coarsest whatever is left while `p` is in its interior
/// ([`Cascade::is_interior`]), so the shares sum to 1 (or to 0: the point is outside). Calls
/// `f(level, share)` for each share > 0, finest first.
fn shares(cascades: &[Cascade], start: usize, p: Vec3, mut f: impl FnMut(usize, f32)) {
    let mut rest = 1.0f32;
    let last = cascades.len().saturating_sub(1);
    for (k, c) in cascades.iter().enumerate().skip(start) {
        let w = if k == last {
            if c.is_interior(p) {
                1.0
            } else {
                0.0
            }
        } else {
            c.injection_weight(p)
        };
        let share = if w >= 1.0 { rest } else { rest * w };
        if share > 0.0 {
            f(k, share);
        }
        rest -= share;
        if rest <= 0.0 {
            return;
        }
    }
}

/// Injects RSM texels as VPLs (Kaplanyan & Dachsbacher 2010, §5.1). Each valid texel starts
/// at its footprint level ([`RsmTexel::area`]) and is shared between that cascade and the
/// coarser ones by their injection weights around the camera ([`Cascade::injection_weight`]:
/// the whole VPL goes into the first cascade while it is well inside it, and is handed on to
/// the next coarser one gradually over a band of `blend_cells` cells, so that a camera move
/// moves the hand-over by as much and no more). In cascade `k` its share `w` goes into the
/// cell of the shifted point `p + 0.5·s_k·n` (half a cell of that cascade along the normal,
/// so the VPL does not light the surface it sits on through its own cell), as
/// `w·(Φ/π)·cosLobe(n)` per colour. The shares sum to 1, so the flux injected is the flux
/// given; a VPL outside the coarsest cascade's interior is dropped.
///
/// The report counts each VPL once, in the first cascade it went into. Texels are added in
/// slice order, so each cell's sum has a fixed order (a GPU pass that bins texels by cell and
/// sums each bin in texel order reproduces it bit for bit).
///
/// Errors when `volumes` do not match `cascades` (count or resolution).
pub fn inject_vpls(
    cascades: &[Cascade],
    volumes: &mut [ShVolume],
    texels: &[RsmTexel],
) -> Result<InjectReport, LpvError> {
    check_volumes("inject_vpls", cascades, volumes)?;
    let mut report = InjectReport {
        injected: vec![0; cascades.len()],
        ..InjectReport::default()
    };
    let inv_pi = std::f32::consts::FRAC_1_PI;
    for t in texels {
        let normal = unit_normal(t.normal);
        let (Some(n), true, true, true) = (
            normal,
            valid_point(t.position),
            valid_rgb(t.flux),
            valid_area(t.area),
        ) else {
            report.rejected += 1;
            continue;
        };
        let p = Vec3::from_array(t.position);
        let start = footprint_level(cascades, t.area);
        let lobe = sh::cosine_lobe(n);
        let mut first = None;
        shares(cascades, start, p, |k, share| {
            let c = &cascades[k];
            let q = p + n * (0.5 * c.cell_size);
            let Some(cell) = c.cell_of(q).map(|cell| c.cell_index(cell)) else {
                return;
            };
            for (colour, &phi) in t.flux.iter().enumerate() {
                volumes[k].add_to_cell(colour, cell, sh::scale(lobe, share * phi * inv_pi));
            }
            first.get_or_insert(k);
        });
        match first {
            Some(k) => report.injected[k] += 1,
            None => report.outside += 1,
        }
    }
    Ok(report)
}

/// Injects isotropic flux sources: each valid source is shared between the cascades as a VPL
/// is ([`inject_vpls`], from the finest), each share `w` as `a₀ = w·Φ/(4π)·√(4π) = w·Φ/√(4π)`
/// per colour in the cell holding it (intensity `Φ/(4π)` cd in every direction; no shift, a
/// point source has no surface). Sources are added in slice order. Errors when `volumes` do
/// not match `cascades`.
pub fn inject_flux_sources(
    cascades: &[Cascade],
    volumes: &mut [ShVolume],
    sources: &[FluxSource],
) -> Result<InjectReport, LpvError> {
    check_volumes("inject_flux_sources", cascades, volumes)?;
    let mut report = InjectReport {
        injected: vec![0; cascades.len()],
        ..InjectReport::default()
    };
    for s in sources {
        if !(valid_point(s.position) && valid_rgb(s.flux)) {
            report.rejected += 1;
            continue;
        }
        let p = Vec3::from_array(s.position);
        let mut first = None;
        shares(cascades, 0, p, |k, share| {
            let c = &cascades[k];
            let Some(cell) = c.cell_of(p).map(|cell| c.cell_index(cell)) else {
                return;
            };
            for (colour, &phi) in s.flux.iter().enumerate() {
                volumes[k].add_to_cell(colour, cell, [share * phi / sh::SQRT_4PI, 0.0, 0.0, 0.0]);
            }
            first.get_or_insert(k);
        });
        match first {
            Some(k) => report.injected[k] += 1,
            None => report.outside += 1,
        }
    }
    Ok(report)
}

/// The blocking potential of one surfel in a cell of edge `s`: `B(ω) = (A/s²)·max(n·ω, 0)`,
/// projected as `g·(A/s²)·cosLobe(n)` (Kaplanyan & Dachsbacher 2010, §5.3: the fraction of the
/// cell's cross-section the surfel covers, seen along ω), with the gain `g` =
/// [`BLOCKING_GAIN`].
pub fn blocking_potential(n: Vec3, area: f32, cell_size: f32) -> Sh4 {
    sh::scale(
        sh::cosine_lobe(n),
        BLOCKING_GAIN * area / (cell_size * cell_size),
    )
}

/// Gain of the blocking potential, 4/3. The L1 projection of a clamped cosine lobe peaks at
/// 0.75 (the two-sided evaluation `c₀·b₀ + |c₁·g·ω|` of a surface covering a whole face along
/// its normal is `0.25 + 0.5`, [`mod@crate::propagate`]), so without a gain an opaque wall keeps
/// a quarter of the light at every crossing and a sunlit roof lights the closed room under
/// it (the `leaks` test: 2.5 % of the light above the roof reaches the room, 0.46 % with the
/// gain). `4/3` makes such a wall block all the light crossing it along its normal and
/// `1 − (4/3)(0.25 + 0.5·2/√5) = 0.07` of it through the side faces; a surface covering less
/// of the face blocks proportionally less. A deliberate departure from the paper's `g = 1`.
pub const BLOCKING_GAIN: f32 = 4.0 / 3.0;

/// Builds the geometry volume of `cascade` from several views' surfels (the lights' RSMs and
/// the camera's G-buffer), without counting a surface twice.
///
/// Each surfel goes into the GV cell whose centre (a light-volume cell corner) is nearest:
/// `round(p/s − origin_cell)` per axis, in `0..=N`. Each view is first accumulated into its own
/// volume: one view sees each surface point at most once (its depth test keeps the nearest),
/// so a per-view sum counts nothing twice. Two views may see the same surface, so their volumes
/// are not added: per GV cell the merged value is that of the view with the largest `a₀` (the
/// largest covered area, the view that sees most of the cell's surfaces; ties go to the
/// earlier view). The cost of the rule: a cell where two views see *different* surfaces keeps
/// only one view's; the propagation's two-sided evaluation ([`mod@crate::propagate`]) means a wall
/// seen from the light on one side and from the camera on the other still blocks both ways.
///
/// Returns the volume and a report whose `injected` has one entry per view.
pub fn inject_geometry(cascade: &Cascade, views: &[&[Surfel]]) -> (GeometryVolume, InjectReport) {
    let n = cascade.resolution;
    let mut merged = GeometryVolume::new(n);
    let mut report = InjectReport {
        injected: vec![0; views.len()],
        ..InjectReport::default()
    };
    let mut view_gv = GeometryVolume::new(n);
    let m = n as f32;
    for (v, surfels) in views.iter().enumerate() {
        view_gv.clear();
        for s in surfels.iter() {
            let normal = unit_normal(s.normal);
            let (Some(nrm), true, true) = (normal, valid_point(s.position), valid_area(s.area))
            else {
                report.rejected += 1;
                continue;
            };
            let u = cascade.grid_coords(Vec3::from_array(s.position)) + 0.5;
            if !(u.min_element() >= 0.0 && u.max_element() < m + 1.0) {
                report.outside += 1;
                continue;
            }
            let f = u.floor();
            let cell = view_gv.cell_index(f.x as usize, f.y as usize, f.z as usize);
            view_gv.add_to_cell(cell, blocking_potential(nrm, s.area, cascade.cell_size));
            report.injected[v] += 1;
        }
        for cell in 0..merged.plane_len() {
            let cand = view_gv.cell(cell);
            if cand[0] > merged.cell(cell)[0] {
                merged.set_cell(cell, cand);
            }
        }
    }
    (merged, report)
}
