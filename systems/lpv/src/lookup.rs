//! The lookup: the indirect irradiance at a surface point from the propagated cascades.
//!
//! Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
//! Illumination" (I3D 2010), §5.4 and §6:
//!
//! 1. **Trilinear** interpolation of each cell's SH at `p`, between the eight nearest cell
//!    centres, clamped to the edge (outside the box of cell centres the nearest face, edge or
//!    corner value holds), summed in the fixed corner order `x` fastest then `y` then `z`.
//! 2. **Irradiance**: the cell's intensity over its cross-section is a radiance,
//!    `L(ω) = I(ω)/s²`, so `E(n) = max(0, a·cosLobe(−n)) / s²` per colour.
//! 3. **Dampening** of light bleeding through thin geometry. Trilinear interpolation reads
//!    cells behind a thin wall, whose light arrives at the wall's back. The paper dampens with
//!    the directional derivative of the intensity along the normal; this crate's form of it:
//!    let `I_in(x) = Σ_colours max(0, a(x)·Y(−n))` be the interpolated intensity travelling
//!    toward the surface; light that really comes from in front decreases along its way
//!    (`∂I_in/∂n ≥ 0`: larger in front), light that leaked from behind grows behind the
//!    surface. With the central difference over one cell,
//!    `E ← E · min(1, I_in(p + ½·s·n) / I_in(p − ½·s·n))` (1 when the value behind is 0).
//!    In free space with the light in front the factor is exactly 1.
//! 4. **Cascades**: each VPL lives in one cascade ([`crate::inject`]), so the indirect term is
//!    the sum over cascades of the irradiance times the cascade's weight at `p`
//!    ([`Cascade::weight`]: 1 inside, fading to 0 over `blend_cells` at the border, where a
//!    cascade's light would otherwise stop at a hard edge). Selecting one cascade instead would
//!    drop the light of the VPLs that the others hold.
//! 5. **Visibility of the corner cells** ([`crate::visibility`]): in every cascade, each
//!    corner's trilinear weight is multiplied by the transmittance of the finest cascade's
//!    geometry volume from the receiver to the corner cell's centre, so a cell whose centre
//!    lies beyond a wall (the sunlit outside of a room) does not light the room
//!    ([`indirect_irradiance_occluded`]; without a geometry volume, or with
//!    `occlusion: false`, the plain trilinear lookup).

use glam::Vec3;

use crate::error::LpvError;
use crate::grid::Cascade;
use crate::sh::{self, Sh4};
use crate::visibility::Occluder;
use crate::volume::{GeometryVolume, ShVolume};

/// How to look up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LookupOptions {
    /// Dampen light bleeding through thin geometry (module documentation, step 3); default true.
    pub dampen: bool,
    /// Weight every cascade's corner cells by their visibility through the finest cascade's
    /// geometry volume (module documentation, step 5); default true.
    pub occlusion: bool,
}

impl Default for LookupOptions {
    fn default() -> Self {
        Self {
            dampen: true,
            occlusion: true,
        }
    }
}

/// The trilinearly interpolated SH of each colour at world point `p` (m), clamped to the edge.
/// A non-finite `p` gives zeros.
pub fn sample(cascade: &Cascade, volume: &ShVolume, p: Vec3) -> [Sh4; 3] {
    sample_visible(cascade, volume, p, None)
}

/// [`sample`] with each corner's weight `w_c` multiplied by its visibility from `from` (an
/// [`Occluder`] and the receiver's start point, [`Occluder::start`]), `1 − w₀(p)·(1 − T_c)`
/// with `w₀` the finest cascade's lookup weight ([`Cascade::weight`]: the test fades out with
/// the finest cascade, whose geometry volume ends a few cells beyond), not renormalised (see
/// [`crate::visibility`]); with `None`, [`sample`].
pub fn sample_visible(
    cascade: &Cascade,
    volume: &ShVolume,
    p: Vec3,
    from: Option<(&Occluder, Vec3)>,
) -> [Sh4; 3] {
    let n = cascade.resolution as usize;
    let u = cascade.grid_coords(p) - 0.5;
    if !u.is_finite() {
        return [[0.0; 4]; 3];
    }
    let hi = (n - 1) as f32;
    let u = u.clamp(Vec3::ZERO, Vec3::splat(hi));
    let f0 = u.floor();
    let i0 = [
        (f0.x as usize).min(n.saturating_sub(2)),
        (f0.y as usize).min(n.saturating_sub(2)),
        (f0.z as usize).min(n.saturating_sub(2)),
    ];
    let fr = [u.x - i0[0] as f32, u.y - i0[1] as f32, u.z - i0[2] as f32];
    let mut out = [[0.0f32; 4]; 3];
    let steps = from.map_or(0, |(occ, _)| occ.samples(cascade.cell_size));
    let fade = from.map_or(0.0, |(occ, _)| occ.fine.weight(p));
    for corner in 0..8usize {
        let d = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let mut w = 1.0f32;
        let mut cell = [0u32; 3];
        for a in 0..3 {
            w *= if d[a] == 1 { fr[a] } else { 1.0 - fr[a] };
            cell[a] = (i0[a] + d[a]).min(n - 1) as u32;
        }
        if let Some((occ, start)) = from {
            let t = occ.transmittance(start, cascade.cell_center(cell), steps);
            w *= 1.0 - fade * (1.0 - t);
        }
        let idx = cascade.cell_index(cell);
        for (colour, o) in out.iter_mut().enumerate() {
            *o = sh::add(*o, sh::scale(volume.cell(colour, idx), w));
        }
    }
    out
}

fn incoming_intensity(cascade: &Cascade, volume: &ShVolume, p: Vec3, n: Vec3) -> f32 {
    let y = sh::basis(-n);
    sample(cascade, volume, p)
        .iter()
        .map(|a| sh::dot(*a, y).max(0.0))
        .sum()
}

/// The dampening factor at `p` with unit normal `n` (module documentation, step 3), in [0, 1].
pub fn dampening(cascade: &Cascade, volume: &ShVolume, p: Vec3, n: Vec3) -> f32 {
    let h = n * (0.5 * cascade.cell_size);
    let front = incoming_intensity(cascade, volume, p + h, n);
    let back = incoming_intensity(cascade, volume, p - h, n);
    if back > front {
        front / back
    } else {
        1.0
    }
}

/// Irradiance per colour (lx when the volume holds cd) from one cascade at `p` on a surface
/// with unit normal `n`: `max(0, a·cosLobe(−n)) / s²`, dampened when asked. Not weighted.
pub fn cascade_irradiance(
    cascade: &Cascade,
    volume: &ShVolume,
    p: Vec3,
    n: Vec3,
    options: &LookupOptions,
) -> [f32; 3] {
    cascade_irradiance_visible(cascade, volume, p, n, options, None)
}

/// [`cascade_irradiance`] with the corner cells weighted by their visibility through
/// `occluder` ([`sample_visible`]; the dampening's two samples stay plain trilinear).
pub fn cascade_irradiance_visible(
    cascade: &Cascade,
    volume: &ShVolume,
    p: Vec3,
    n: Vec3,
    options: &LookupOptions,
    occluder: Option<&Occluder>,
) -> [f32; 3] {
    let inv_area = 1.0 / (cascade.cell_size * cascade.cell_size);
    let from = occluder.map(|o| (o, o.start(p, n)));
    let a = sample_visible(cascade, volume, p, from);
    let damp = if options.dampen {
        dampening(cascade, volume, p, n)
    } else {
        1.0
    };
    a.map(|c| sh::irradiance(c, n) * inv_area * damp)
}

/// The indirect irradiance per colour at `p` with unit normal `n`: `Σ_k w_k(p)·E_k(p, n)` over
/// the cascades, finest first (cascades of weight 0 are not read). Errors when `volumes` do not
/// match `cascades`.
pub fn indirect_irradiance(
    cascades: &[Cascade],
    volumes: &[ShVolume],
    p: Vec3,
    n: Vec3,
    options: &LookupOptions,
) -> Result<[f32; 3], LpvError> {
    indirect_irradiance_occluded(cascades, volumes, None, p, n, options)
}

/// [`indirect_irradiance`] with `fine_geometry`, the finest cascade's geometry volume: with it
/// and `options.occlusion`, every cascade is looked up with its corner cells
/// weighted by their visibility through it (module documentation, step 5). Errors when
/// `volumes` do not match `cascades` or the geometry volume does not match the finest cascade.
pub fn indirect_irradiance_occluded(
    cascades: &[Cascade],
    volumes: &[ShVolume],
    fine_geometry: Option<&GeometryVolume>,
    p: Vec3,
    n: Vec3,
    options: &LookupOptions,
) -> Result<[f32; 3], LpvError> {
    if fine_geometry.is_some_and(|g| {
        cascades
            .first()
            .is_none_or(|c| c.resolution != g.resolution())
    }) {
        return Err(LpvError::Mismatch(
            "indirect_irradiance_occluded: the geometry volume does not match the finest cascade"
                .into(),
        ));
    }
    let occluder = match (fine_geometry, options.occlusion) {
        (Some(gv), true) if !gv.is_empty() => Some(Occluder {
            fine: &cascades[0],
            gv,
        }),
        _ => None,
    };
    if cascades.len() != volumes.len()
        || cascades
            .iter()
            .zip(volumes)
            .any(|(c, v)| c.resolution != v.resolution())
    {
        return Err(LpvError::Mismatch(format!(
            "indirect_irradiance: {} cascades but {} volumes (or their sizes differ)",
            cascades.len(),
            volumes.len()
        )));
    }
    let mut out = [0.0f32; 3];
    for (c, v) in cascades.iter().zip(volumes) {
        let w = c.weight(p);
        if w == 0.0 {
            continue;
        }
        let e = cascade_irradiance_visible(c, v, p, n, options, occluder.as_ref());
        for (o, e) in out.iter_mut().zip(e) {
            *o += w * e;
        }
    }
    Ok(out)
}

/// The indirect irradiance per colour at the eye over the hemisphere around the view direction
/// (lx when the volumes hold cd): the surfaces' lookup ([`indirect_irradiance`], cascade blend
/// and dampening included) at `eye` for a surface whose unit normal is `forward` — the LPV form
/// of the eye-centred estimate of Gruson, Ribardière & Cozot ("Eye-centred color adaptation in
/// global illumination", Computer Graphics Forum 32(7), Pacific Graphics 2013), whose eye
/// adapts to `E = ∫ L(ω) cos θ dω` over the hemisphere it faces. `forward` is normalised here;
/// a zero or non-finite one is an error.
pub fn eye_irradiance(
    cascades: &[Cascade],
    volumes: &[ShVolume],
    eye: Vec3,
    forward: Vec3,
    options: &LookupOptions,
) -> Result<[f32; 3], LpvError> {
    let n = forward.normalize_or_zero();
    if n == Vec3::ZERO || !n.is_finite() {
        return Err(LpvError::Mismatch(format!(
            "eye_irradiance: view direction {forward} has no direction"
        )));
    }
    indirect_irradiance(cascades, volumes, eye, n, options)
}

#[cfg(test)]
mod eye_tests {
    use super::*;
    use crate::grid::LpvConfig;

    /// A volume holding one colour's SH `a` in every cell, the others zero.
    fn uniform(resolution: u32, a: Sh4) -> ShVolume {
        let mut v = ShVolume::new(resolution);
        for cell in 0..(resolution as usize).pow(3) {
            v.add_to_cell(0, cell, a);
        }
        v
    }

    #[test]
    fn eye_irradiance_is_the_cosine_lobe_of_the_light_coming_toward_the_eye() {
        // One cascade of uniform SH: 10 × the SH projection of a direction travelling −z
        // (light arriving from +z). For the eye facing +z the band-0/1 cosine convolution of
        // that delta is the band-0/1 reconstruction of max(n·ω, 0) at its peak, 1/4 + 1/2 =
        // 3/4 (Ramamoorthi & Hanrahan, SIGGRAPH 2001: Â₀ = π, Â₁ = 2π/3), so E = 7.5 / s²;
        // facing −z it is 1/4 − 1/2 < 0, clamped to 0. Uniform cells: no dampening, weight 1.
        let config = LpvConfig {
            cascades: 1,
            ..LpvConfig::default()
        };
        let cascades = config.cascades_around(Vec3::ZERO).unwrap();
        let a = sh::basis(Vec3::NEG_Z).map(|c| 10.0 * c);
        let volumes = vec![uniform(cascades[0].resolution, a)];
        let options = LookupOptions::default();
        let s = cascades[0].cell_size;
        let by_hand = 7.5 / (s * s);
        let e = eye_irradiance(&cascades, &volumes, Vec3::ZERO, Vec3::Z * 3.0, &options).unwrap();
        assert!(
            (e[0] - by_hand).abs() <= 1e-6 * by_hand,
            "{e:?} vs {by_hand}"
        );
        assert_eq!((e[1], e[2]), (0.0, 0.0));
        let away = eye_irradiance(&cascades, &volumes, Vec3::ZERO, Vec3::NEG_Z, &options).unwrap();
        assert_eq!(away, [0.0; 3]);
        assert!(eye_irradiance(&cascades, &volumes, Vec3::ZERO, Vec3::ZERO, &options).is_err());
    }
}
