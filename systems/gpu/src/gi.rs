//! The indirect-light passes of one frame, in order: reflective shadow maps and camera surfels
//! ([`crate::rsm`]), injection ([`crate::inject`]), propagation ([`crate::lpv`]), lookup and
//! composition ([`crate::lpv::lookup`]) — Kaplanyan & Dachsbacher, "Cascaded Light
//! Propagation Volumes for Real-Time Indirect Illumination" (I3D 2010).
//!
//! **Skips** (with [`GiSettings::skip_static`]). Model only what changed: when the lights, the object transforms, the cascades
//! and (with camera surfels, which depend on the view) the camera are bit for bit those of
//! the previous frame, injection and propagation are skipped and the previous propagated
//! volumes are looked up again; the frame report counts each skip
//! ([`FrameReport::lpv_skips`]). The skip is exact: the skipped passes are deterministic, so
//! they would have produced the same bits (its error cost is zero; the root crate's `tests/gi_render.rs` checks
//! it).
//!
//! **Empty cascades** (with [`GiSettings::skip_empty`]): a cascade no VPL went into is not
//! propagated (its accumulator stays the all-zero injected volume, the exact result), counted
//! in [`FrameReport::lpv_empty_cascades`].
//!
//! **Emissive surfaces** light the scene as VPLs of the camera surfels (materials flagged
//! with `emission[3] = 1`; surfaces the camera does not see inject nothing); a punctual light
//! that stands in for an emitter lights it with shadows and its RSM bounces its light.

use crate::context::{GpuContext, GpuError};
use crate::direct::{DirectRenderer, FrameReport, SceneBuffers};
use crate::frame::Light;
use crate::frame::SceneData;
use crate::inject::samples::SurfaceSamplePass;
use crate::inject::{Batch, InjectBinding, InjectCounts, LpvInjectPass};
use crate::lpv::{LpvLookupPass, LpvPropagationPass};
use crate::rsm::{RsmBinding, RsmPass, RsmSettings};
use crate::timing::{PassTimer, Stage};
use eyelight_lpv::{Cascade, LookupOptions, LpvConfig, PropagationOptions};

/// How the indirect light is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GiSettings {
    /// Cascade sizes (default: 3 × 32³, finest cell 0.25 m).
    pub config: LpvConfig,
    /// Propagation (default: 8 iterations, clamp, occlusion).
    pub propagation: PropagationOptions,
    /// Lookup (default: dampening on).
    pub lookup: LookupOptions,
    /// RSM budget.
    pub rsm: RsmSettings,
    /// Use the camera's G-buffer as geometry and emitter samples (default true), unless
    /// surface samples replace it ([`GiPasses::set_surface_samples`]).
    pub camera_surfels: bool,
    /// Whether the renderer should give the passes the scene's surface samples
    /// ([`GiPasses::set_surface_samples`]: a geometry volume that does not move with the
    /// camera); default true. The passes themselves start without them: the caller that
    /// holds the scene's triangles calls that method.
    pub surface_samples: bool,
    /// Propagate only the cascades something was injected into (default true; exact: an
    /// empty cascade propagates to zeros). Costs one wait for the injection's counters.
    pub skip_empty: bool,
    /// Look the indirect light up at half resolution with a depth- and normal-aware upsample
    /// ([`LpvLookupPass::encode_compose_half`]; default false: every pixel looked up).
    pub half_resolution_lookup: bool,
    /// Skip injection and propagation of a frame whose inputs equal the previous frame's
    /// (default true; exact, module documentation). `false` only to measure what the skip
    /// saves (the root crate's `examples/skip_rules.rs`): there is no reason to turn it off.
    pub skip_static: bool,
}

impl Default for GiSettings {
    fn default() -> Self {
        GiSettings {
            config: LpvConfig::default(),
            propagation: PropagationOptions::default(),
            lookup: LookupOptions::default(),
            rsm: RsmSettings::default(),
            camera_surfels: true,
            surface_samples: true,
            skip_empty: true,
            half_resolution_lookup: false,
            skip_static: true,
        }
    }
}

/// The indirect-light passes for one scene and frame size.
pub struct GiPasses {
    settings: GiSettings,
    rsm: RsmPass,
    inject: LpvInjectPass,
    lpv: LpvPropagationPass,
    lookup: LpvLookupPass,
    rsm_binding: RsmBinding,
    inject_binding: InjectBinding,
    compose: wgpu::BindGroup,
    /// The inputs of the propagated volumes now on the device (empty: none yet).
    key: Vec<u8>,
    emissive_flux: f32,
    injected_now: bool,
    /// The injection's counts when read before the propagation (`skip_empty`).
    counts: Option<InjectCounts>,
    /// Lights without an RSM in the volumes now on the device (reported again by a skipped
    /// frame, whose indirect light they still lack).
    without_rsm: u32,
    /// VPLs injected and outside every cascade in the volumes now on the device.
    reused_vpls: (u32, u32),
    /// The scene's surface samples ([`Self::set_surface_samples`]), which then replace the
    /// RSMs and the camera surfels as the geometry views and the camera surfels as emitters.
    samples: Option<SurfaceSamplePass>,
    /// The direct renderer's stage timer (per-stage GPU times into the frame report).
    timer: Option<PassTimer>,
}

impl GiPasses {
    /// Passes for `scene` as `direct` renders it. `emissive_flux` bounds the flux (lm per
    /// colour) the camera surfels of flagged emissive materials can inject (e.g. `5·π·L·A`
    /// summed over those surfaces: `π·L·A` and the grazing-angle clamp of `camera.wgsl`).
    pub fn new(
        ctx: &GpuContext,
        direct: &DirectRenderer,
        scene: &SceneBuffers,
        settings: GiSettings,
        emissive_flux: f32,
    ) -> Result<GiPasses, GpuError> {
        settings
            .config
            .validate()
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        settings
            .propagation
            .validate()
            .map_err(|e| GpuError::Unsupported(e.to_string()))?;
        if !(emissive_flux.is_finite() && emissive_flux >= 0.0) {
            return Err(GpuError::Unsupported(format!(
                "an emissive flux bound of {emissive_flux} lm (finite and ≥ 0 needed)"
            )));
        }
        let (w, h) = direct.size();
        let n = settings.config.resolution;
        let count = settings.config.cascades as usize;
        let rsm = RsmPass::new(ctx, settings.rsm, w, h)?;
        let inject = LpvInjectPass::new(ctx, n, count)?;
        let lpv = LpvPropagationPass::new(ctx, &vec![n; count])?;
        let lookup = LpvLookupPass::new(ctx, n, count, w, h)?;
        let rsm_binding = rsm.bind(ctx, scene, direct);
        let inject_binding = inject.bind(ctx, &[rsm.texels(), rsm.camera_texels()], &lpv)?;
        let compose = lookup.bind(ctx, direct)?;
        Ok(GiPasses {
            settings,
            rsm,
            inject,
            lpv,
            lookup,
            rsm_binding,
            inject_binding,
            compose,
            key: Vec::new(),
            emissive_flux,
            injected_now: false,
            counts: None,
            without_rsm: 0,
            reused_vpls: (0, 0),
            samples: None,
            timer: direct.timer().cloned(),
        })
    }

    /// Samples the surfaces of `data` (the scene `scene` holds) in object space at half the
    /// finest cell ([`SurfaceSamplePass`]) and makes them, moved by the object transforms
    /// each frame, the only geometry view and the emitters' VPLs: the geometry volumes and the
    /// emissive light then no longer depend on the camera (nor on which surfaces a light's
    /// RSM sees), so a camera move within a cell changes no volume, and the RSMs and the
    /// camera surfels only bring the lights' bounced VPLs. Returns the spacing used, m.
    pub fn set_surface_samples(
        &mut self,
        ctx: &GpuContext,
        scene: &SceneBuffers,
        data: &SceneData,
    ) -> Result<f32, GpuError> {
        let spacing = 0.5 * self.settings.config.finest_cell_size;
        let samples = SurfaceSamplePass::new(ctx, scene, data, spacing)?;
        self.inject_binding = self.inject.bind(
            ctx,
            &[
                self.rsm.texels(),
                self.rsm.camera_texels(),
                samples.texels(),
            ],
            &self.lpv,
        )?;
        let used = samples.spacing();
        self.samples = Some(samples);
        self.key.clear();
        Ok(used)
    }

    /// The settings.
    pub fn settings(&self) -> &GiSettings {
        &self.settings
    }

    /// Records the indirect light of one frame into `enc`, after `direct`'s frame was encoded
    /// into it: unless nothing changed (module documentation), the RSMs, camera surfels,
    /// injection and propagation; then the lookup and the composition into the HDR frame.
    /// `objects` are the object transforms' bytes, `camera` the camera's (both only compared
    /// with the previous frame's). Fills the RSM and skip fields of `report`.
    ///
    /// With [`GiSettings::skip_empty`] the encoder is submitted after the injection (to read
    /// which cascades received anything) and a fresh one is returned; otherwise `enc` itself.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        ctx: &GpuContext,
        mut enc: wgpu::CommandEncoder,
        scene: &SceneBuffers,
        lights: &[Light],
        cascades: &[Cascade],
        objects: &[u8],
        camera: &[u8],
        report: &mut FrameReport,
    ) -> Result<wgpu::CommandEncoder, GpuError> {
        let mut key: Vec<u8> = Vec::with_capacity(256);
        key.extend_from_slice(bytemuck::cast_slice(lights));
        key.extend_from_slice(objects);
        for c in cascades {
            key.extend_from_slice(bytemuck::cast_slice(&c.origin_cell.to_array()));
            key.extend_from_slice(&c.cell_size.to_le_bytes());
            key.extend_from_slice(&c.resolution.to_le_bytes());
            // The blending follows the camera itself (`Cascade::weight`).
            key.extend_from_slice(bytemuck::cast_slice(&c.camera.to_array()));
        }
        let camera_view = self.settings.camera_surfels && self.samples.is_none();
        if camera_view {
            key.extend_from_slice(camera);
        }
        self.injected_now = false;
        if self.settings.skip_static && key == self.key {
            report.lpv_skips += 1;
            report.without_rsm = self.without_rsm;
        } else {
            let snap = cascades.first().map_or(0.25, |c| c.cell_size);
            let bounds = crate::rsm::rsm_bounds(scene.bounds(), cascades);
            let r = self.rsm.encode_rsm(
                ctx,
                &mut enc,
                scene,
                &self.rsm_binding,
                lights,
                bounds,
                snap,
            )?;
            report.rsm_layers = r.layers;
            report.without_rsm = r.without_rsm;
            self.without_rsm = r.without_rsm;
            let texels = self.settings.rsm.size * self.settings.rsm.size;
            let mut batches = Vec::new();
            let mut bound = self.emissive_flux;
            for (k, &(first, layers)) in self.rsm.light_ranges().iter().enumerate() {
                if layers == 0 {
                    continue;
                }
                batches.push(Batch {
                    source: 0,
                    first: first * texels,
                    count: layers * texels,
                    vpls: true,
                    geometry: self.samples.is_none(),
                });
                let l = &lights[k];
                let peak = l.intensity.iter().fold(0.0f32, |m, &v| m.max(v));
                for v in &self.rsm.views()[first as usize..(first + layers) as usize] {
                    // Σ Ω ≤ R²·δ² for a perspective view; the area R²·δ² for an
                    // orthographic one (albedo ≤ 1).
                    let side = v.texel * self.settings.rsm.size as f32;
                    bound += peak * side * side;
                }
            }
            if let Some(samples) = &self.samples {
                samples.encode(&mut enc);
                batches.push(Batch {
                    source: 2,
                    first: 0,
                    count: samples.count(),
                    vpls: self.emissive_flux > 0.0,
                    geometry: true,
                });
            } else if camera_view {
                self.rsm.encode_camera(&mut enc, &self.rsm_binding);
                let (bw, bh) = self.rsm.camera_blocks();
                batches.push(Batch {
                    source: 1,
                    first: 0,
                    count: bw * bh,
                    vpls: self.emissive_flux > 0.0,
                    geometry: true,
                });
            }
            self.mark(&mut enc, Stage::Rsm);
            self.inject.encode(
                ctx,
                &mut enc,
                &self.inject_binding,
                cascades,
                &batches,
                bound.max(1e-6),
            )?;
            self.inject.encode_counts_copy(&mut enc);
            self.mark(&mut enc, Stage::Injection);
            self.lpv.set_geometry(batches.iter().any(|b| b.geometry));
            let active = if self.settings.skip_empty {
                ctx.queue.submit([enc.finish()]);
                enc = ctx.device.create_command_encoder(&Default::default());
                self.mark(&mut enc, Stage::Gap);
                let c = self.inject.read_counts(ctx)?;
                let a: Vec<bool> = c.vpls.iter().map(|&v| v > 0).collect();
                report.lpv_empty_cascades = a.iter().filter(|&&x| !x).count() as u32;
                self.counts = Some(c);
                Some(a)
            } else {
                self.counts = None;
                None
            };
            self.lpv
                .encode_active(ctx, &mut enc, &self.settings.propagation, active.as_deref())?;
            self.mark(&mut enc, Stage::Propagation);
            self.lookup.encode_volumes_active(
                ctx,
                &mut enc,
                &self.lpv,
                cascades,
                &self.settings.lookup,
                active.as_deref(),
            )?;
            report.lpv_runs += 1;
            self.injected_now = true;
            self.key = key;
        }
        if self.settings.half_resolution_lookup {
            self.lookup
                .encode_compose_half(ctx, &mut enc, &self.compose);
        } else {
            self.lookup.encode_compose(&mut enc, &self.compose);
        }
        self.mark(&mut enc, Stage::Lookup);
        Ok(enc)
    }

    fn mark(&self, enc: &mut wgpu::CommandEncoder, stage: Stage) {
        if let Some(t) = &self.timer {
            t.mark(enc, stage);
        }
    }

    /// After the frame's submit: the stages' GPU times into `report.gpu` (with timestamp
    /// queries; the frame must have been submitted with
    /// [`DirectRenderer::submit_with_readback`]), and the injection's counts into `report` (VPLs, overflows), when
    /// this frame injected; on a frame that skipped injection, the VPL counts of the volumes
    /// it looks up again (so a report never shows 0 VPLs for volumes that hold some).
    pub fn finish(
        &mut self,
        ctx: &GpuContext,
        report: &mut FrameReport,
    ) -> Result<Option<InjectCounts>, GpuError> {
        if let Some(t) = &self.timer {
            report.gpu = t.read(ctx)?;
        }
        if !self.injected_now {
            (report.vpls, report.vpl_outside) = self.reused_vpls;
            return Ok(None);
        }
        let c = match &self.counts {
            Some(c) => c.clone(),
            None => self.inject.read_counts(ctx)?,
        };
        report.vpls = c.vpls.iter().sum();
        report.vpl_outside = c.vpl_outside;
        self.reused_vpls = (report.vpls, report.vpl_outside);
        report.vpl_overflow = c.vpl_overflow;
        report.geometry_overflow = c.geometry_overflow;
        Ok(Some(c))
    }

    /// The indirect term of the last frame (`3·w·h` f32, cd/m², row-major).
    pub fn indirect(&self) -> &wgpu::Buffer {
        self.lookup.indirect()
    }

    /// The lookup pass (its grid and volumes, its composition pipeline).
    pub(crate) fn lookup(&self) -> &LpvLookupPass {
        &self.lookup
    }

    /// The propagated volumes the lookup reads (one per cascade, finest first), read back:
    /// for tests of passes that look them up. Waits for the GPU.
    pub fn read_volumes(&self, ctx: &GpuContext) -> Result<Vec<eyelight_lpv::ShVolume>, GpuError> {
        self.lpv.read_accumulated(ctx)
    }

    /// Forgets the propagated volumes, so that the next frame injects and propagates.
    pub fn invalidate(&mut self) {
        self.key.clear();
    }
}
