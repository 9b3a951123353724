//! Cascaded light propagation volumes on the CPU: the specification that eyelight's GPU
//! renderer is tested against.
//!
//! Kaplanyan & Dachsbacher, "Cascaded Light Propagation Volumes for Real-Time Indirect
//! Illumination" (I3D 2010), and Kaplanyan, "Light Propagation Volumes in CryEngine 3"
//! (SIGGRAPH 2009 course "Advances in Real-Time Rendering"). One frame:
//!
//! 1. [`LpvConfig::cascades_around`] snaps the cascades to the camera ([`grid`]).
//! 2. [`inject_vpls`] / [`inject_flux_sources`] put the reflective-shadow-map texels and point
//!    sources into one cascade each; [`inject_geometry`] builds each cascade's geometry volume
//!    from the RSMs and the camera's G-buffer ([`inject`]).
//! 3. [`propagate()`] runs the iterations and returns the accumulated volumes ([`mod@propagate`]).
//! 4. [`indirect_irradiance`] reads the irradiance at a surface point ([`lookup`]); with the
//!    finest geometry volume, [`indirect_irradiance_occluded`] weights the cells it reads by
//!    their visibility ([`visibility`]), as [`Lpv::irradiance`] does.
//!
//! [`Lpv::build`] does all four for plain inputs. Everything is deterministic and the same bits
//! for any thread count (rayon over fixed z-slabs of a gather, sums in input order), and uses
//! no transcendental function on the frame path (only `+ − × /`, `sqrt`, `floor`).
//!
//! # Buffers a GPU pass mirrors
//!
//! Every buffer is a flat `array<f32>` with x fastest ([`volume`]):
//!
//! | buffer | length | index |
//! |---|---|---|
//! | light volume [`ShVolume`] (per cascade) | `12·N³` | `(4·colour + coefficient)·N³ + (z·N + y)·N + x` |
//! | geometry volume [`GeometryVolume`] | `4·(N+1)³` | `coefficient·(N+1)³ + (z·(N+1) + y)·(N+1) + x`, cell centred on light-cell corner `(x, y, z)` |
//! | [`RsmTexel`] | 10 f32 | position xyz, normal xyz, flux rgb, area |
//! | [`Surfel`] | 7 f32 | position xyz, normal xyz, area |
//!
//! SH coefficients are in the order `(Y₀, Y₁, Y₂, Y₃) = (c₀, −c₁y, c₁z, −c₁x)`, orthonormal
//! ([`sh`]); colours are linear Rec.709 R, G, B; light volumes hold radiant intensity in cd
//! (lm/sr) per cell; geometry volumes a dimensionless blocking potential. Propagation works on
//! an internal copy padded with one layer of zero cells on every side; its inputs and outputs
//! are the layouts above.

pub mod error;
pub mod grid;
pub mod inject;
pub mod lookup;
pub mod propagate;
pub mod sh;
pub mod surface;
pub mod synthetic;
pub mod visibility;
pub mod volume;

pub use error::LpvError;
pub use grid::{Cascade, LpvConfig};
pub use inject::{
    blocking_potential, inject_flux_sources, inject_geometry, inject_vpls, orthographic_texel_area,
    perspective_texel_area, FluxSource, InjectReport, RsmTexel, Surfel,
};
pub use lookup::{
    cascade_irradiance, eye_irradiance, indirect_irradiance, indirect_irradiance_occluded, sample,
    LookupOptions,
};
pub use propagate::{propagate, propagate_step, FaceBlocking, PropagationOptions, Propagator};
pub use surface::{sample_triangles, SurfaceSamples};
pub use volume::{GeometryVolume, ShVolume};

use glam::Vec3;

/// The plain inputs of one frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct LpvInputs<'a> {
    /// Camera position in metres (the cascades snap around it).
    pub camera: Vec3,
    /// Every light's RSM texels, in a fixed order (light by light, row by row).
    pub vpls: &'a [RsmTexel],
    /// Isotropic point sources of flux.
    pub sources: &'a [FluxSource],
    /// Surfels of each view for the geometry volumes (each light's RSM, the camera's
    /// G-buffer), in a fixed order; empty for no occlusion.
    pub geometry_views: &'a [&'a [Surfel]],
}

/// One frame's propagated cascades.
#[derive(Debug, Clone, PartialEq)]
pub struct Lpv {
    /// The cascades, finest first.
    pub cascades: Vec<Cascade>,
    /// The accumulated light volume of each cascade.
    pub volumes: Vec<ShVolume>,
    /// What the VPL injection did.
    pub vpl_report: InjectReport,
    /// What the point-source injection did.
    pub source_report: InjectReport,
    /// The finest cascade's geometry volume, when occlusion was on and there was geometry
    /// (the lookup's visibility of coarse cells, [`indirect_irradiance_occluded`]).
    pub fine_geometry: Option<GeometryVolume>,
}

impl Lpv {
    /// Snaps, injects, builds the geometry volumes and propagates.
    pub fn build(
        config: &LpvConfig,
        options: &PropagationOptions,
        inputs: &LpvInputs,
    ) -> Result<Lpv, LpvError> {
        options.validate()?;
        let cascades = config.cascades_around(inputs.camera)?;
        let mut injected: Vec<ShVolume> = cascades
            .iter()
            .map(|c| ShVolume::new(c.resolution))
            .collect();
        let vpl_report = inject_vpls(&cascades, &mut injected, inputs.vpls)?;
        let source_report = inject_flux_sources(&cascades, &mut injected, inputs.sources)?;
        let geometry: Option<Vec<GeometryVolume>> =
            (options.occlusion && !inputs.geometry_views.is_empty()).then(|| {
                cascades
                    .iter()
                    .map(|c| inject_geometry(c, inputs.geometry_views).0)
                    .collect()
            });
        let volumes = propagate(&injected, geometry.as_deref(), options)?;
        Ok(Lpv {
            cascades,
            volumes,
            vpl_report,
            source_report,
            fine_geometry: geometry.and_then(|g| g.into_iter().next()),
        })
    }

    /// The indirect irradiance per colour at `p` (m) on a surface with unit normal `n` (lx for
    /// lm inputs). Errors only when the public fields were changed so that the volumes no
    /// longer match the cascades.
    pub fn irradiance(
        &self,
        p: Vec3,
        n: Vec3,
        options: &LookupOptions,
    ) -> Result<[f32; 3], LpvError> {
        indirect_irradiance_occluded(
            &self.cascades,
            &self.volumes,
            self.fine_geometry.as_ref(),
            p,
            n,
            options,
        )
    }
}
