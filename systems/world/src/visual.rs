//! The eye of the walkthrough: every call into the visual-system crates
//! (`eyelight-adapt`, `eyelight-tonemap`, `eyelight-whitebalance`) lives in
//! this module, behind a narrow interface of plain numbers, so that the world
//! systems never name those crates' types.
//!
//! Per tick, as `eyelight sequence` does for an image sequence:
//! 1. [`measure`]: the illuminant estimate of the frame (see [`Eye::new`]
//!    for the estimators);
//! 2. [`Eye::balance`]: the temporal white balance advances to the estimate
//!    (first tick adapted to it, or to D65 when the estimator fell back);
//! 3. [`measure_luminance`]: the luminance statistics (photopic and scotopic
//!    adapting luminances — log-averages over the pixels at or above the
//!    threshold of visibility —, histogram metering 10-90 % of the same
//!    pixels) that give the adaptation stimulus — of the frame as rendered in the default order
//!    (`balance-then-tonemap`), of the frame after the white-balance
//!    correction in the `integrated` order;
//! 4. [`Eye::adapt`]: the adaptation model advances by one tick `dt` to the
//!    stimulus (the first tick starts adapted; a cut snaps);
//! 5. [`Eye::display`]: the white-balance correction (adapted white → D65)
//!    is applied to the scene frame, which the operator then tone maps with
//!    the adaptation state; the result is quantised to 8-bit sRGB.
//!
//! Where it runs ([`VisualPath`]). On the CPU (the specification) the
//! steps above read the frame's pixels. On the GPU ([`Eye::use_gpu`],
//! `eyelight run --visual gpu`) an `eyelight_gpu_visual::VisualSystem` on the
//! renderer's device reads the renderer's frame buffer: [`measure_at`] runs
//! steps 1-3 there (the estimate without the emitter mask, the temporal
//! white balance, the statistics of the frame the order meters), step 4
//! steps the same observer (the visual system's, which holds the eye's
//! state), step 5 tone maps on the device and reads back the display frame
//! and one count of the pixels crushed where the eye could see
//! ([`Eye::extremes`]); the HDR frame stays on the device. Both paths meter
//! by the same rule (the log-average over the pixels at or above the
//! threshold of visibility, `eyelight_image::stats`) and give the same state
//! within 1e-4 and the same display within 1 code (`tests/world_gpu_visual.rs`).
//!
//! The two orders. The default follows `eyelight sequence`: adaptation
//! meters the frame as rendered, and only the operator sees the balanced
//! frame. The `integrated` order is the one of a visual system that adapts
//! chromatically before it adapts in luminance (von Kries 1902; the cone
//! gains come first, as in CIECAM02's chromatic adaptation, Moroney et al.
//! 2002, before its luminance adaptation): estimate the illuminant, adapt
//! the frame to it, and let both the temporal adaptation and the operator
//! read the luminance of the adapted frame. Under a neutral (D65) light the
//! correction is the identity and the two orders agree; under a coloured
//! light the correction moves the luminance of coloured surfaces (a red
//! wall under orange light is darker once the orange is taken out), and the
//! orders differ.

use anyhow::{Context, Result};

use super::snapshot::{Dec, Enc};
use crate::renderer::{DeviceFrame, HdrFrame, IlluminantRequest};
use eyelight_scene::scenario::WhiteBalanceSettings;

use eyelight_adapt::{Adapter, ModelKind, PercentileFilter, Stimulus};
use eyelight_image::{luminance_stats, LuminanceStats, StatsOptions};
use eyelight_observer::{Observer, Tick};
use eyelight_tonemap::pipeline::scotopic_means;
use eyelight_tonemap::{build, Calibrate, OperatorParams, Pipeline, PipelineOptions};
use eyelight_whitebalance::{
    check_downsample, estimate, Estimate, EstimateOptions, Estimator, ImageView, Scratch,
    TemporalParams, WhiteBalanceState,
};

/// What one HDR frame measures: plain numbers for `stats.csv`, and the
/// stimulus and white estimate the eye follows.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// Photopic log-average luminance, cd/m² (Reinhard et al. 2002, eq. 1).
    pub log_average: f64,
    /// Scotopic log-average, scotopic cd/m².
    pub scotopic: f64,
    /// The adapting luminances the eye follows, photopic cd/m² and
    /// scotopic cd/m²: the log-averages over the pixels at or above the
    /// threshold of visibility (`eyelight_image::LuminanceStats::adapting`).
    pub adapting: f64,
    pub scotopic_adapting: f64,
    /// Luminance percentiles 1, 50 and 99 %, cd/m² (histogram bins).
    pub p01: f64,
    pub p50: f64,
    pub p99: f64,
    /// The estimated illuminant's chromaticity (CIE 1931 x, y); NaN
    /// without white balance.
    pub white_estimate: [f64; 2],
    /// `None` until [`measure_luminance`] ran.
    stimulus: Option<Stimulus>,
    estimate: Option<Estimate>,
}

/// The eye's state as `stats.csv` shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeReadout {
    /// Cone and rod adaptation luminances the tone mapper reads, cd/m².
    pub cone: f64,
    pub rod: f64,
    /// The displayed adapted white (CIE 1931 x, y).
    pub white: [f64; 2],
    /// The detection threshold of the state (a small white test, cd/m²;
    /// `eyelight_adapt::Readout::threshold`, Ferwerda et al. 1996's TVI).
    pub threshold: f64,
}

/// How much of a display frame lost its detail at either end of the code
/// range, as fractions of all its pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// Pixels at the top code: every channel ≥ [`CLIPPED_CODE`].
    pub clipped: f64,
    /// Pixels crushed to black where the eye could see: every channel ≤
    /// [`CRUSHED_CODE`] while the HDR pixel's luminance is at or above the
    /// eye's detection threshold at its current state.
    pub crushed: f64,
}

/// The lowest code of a clipped channel (8-bit sRGB).
pub const CLIPPED_CODE: u8 = 254;
/// The highest code of a crushed channel (8-bit sRGB).
pub const CRUSHED_CODE: u8 = 1;

/// [`Extremes`] of a display frame and the HDR frame it shows (same
/// length; pixel luminance `Y` of the working space) for an eye whose
/// detection threshold is `threshold` cd/m² (NaN: no pixel counts as
/// visible, so nothing is crushed). An empty frame has none of either.
pub fn extremes(display: &[[u8; 3]], hdr: &[[f32; 3]], threshold: f64) -> Extremes {
    let n = display.len().min(hdr.len());
    if n == 0 {
        return Extremes {
            clipped: 0.0,
            crushed: 0.0,
        };
    }
    let (mut clipped, mut crushed) = (0u64, 0u64);
    for (d, h) in display.iter().zip(hdr) {
        if d.iter().all(|&c| c >= CLIPPED_CODE) {
            clipped += 1;
        } else if d.iter().all(|&c| c <= CRUSHED_CODE)
            && eyelight_color::luminance_f32(*h) as f64 >= threshold
        {
            crushed += 1;
        }
    }
    Extremes {
        clipped: clipped as f64 / n as f64,
        crushed: crushed as f64 / n as f64,
    }
}

/// Where the eye's illuminant estimate comes from.
#[derive(Clone, Debug)]
enum Source {
    /// An image-space estimator on the frame's pixels (van de Weijer, Gevers
    /// & Gijsenij 2007), without the pixels of the renderer's emitter mask
    /// when `masked`.
    /// `downsample`: the factor of the filtered estimators' box means.
    Image {
        estimator: Estimator,
        masked: bool,
        downsample: u32,
    },
    /// The irradiance at the eye from the LPV (Gruson, Ribardière & Cozot,
    /// Pacific Graphics 2013): [`crate::renderer::FrameIlluminants::eye_lpv`].
    EyeLpv,
    /// The same from a cube map at the eye:
    /// [`crate::renderer::FrameIlluminants::eye_cube`].
    EyeCube,
    /// The irradiance before albedo over the lit surfaces (after Wilkie &
    /// Weidlich, EGSR 2009):
    /// [`crate::renderer::FrameIlluminants::surface_irradiance`].
    SurfaceIrradiance,
}

/// The illuminant estimate of an HDR frame with the estimator `eye` uses
/// (`None` without white balance); the luminance fields stay NaN until
/// [`measure_luminance`]. A renderer-based estimate is the chromaticity of
/// the renderer's RGB irradiance (`Estimate::from_rgb`: its fallbacks for
/// a black or one-channel irradiance apply). Errors: the frame's size does
/// not match its pixels, or the renderer left out evidence the estimator
/// reads (the world requested it: [`Eye::request`]).
pub fn measure(eye: &mut Eye, frame: &HdrFrame) -> Result<Measurement> {
    let (width, height, pixels) = (frame.width, frame.height, &frame.pixels[..]);
    let ev = &frame.illuminants;
    let evidence = |part: Option<[f64; 3]>, name: &str| {
        part.map(|rgb| Estimate::from_rgb(rgb, 1, 1))
            .with_context(|| format!("the renderer gave no {name} irradiance"))
    };
    let estimate = match &eye.source {
        Some(Source::Image {
            estimator,
            masked,
            downsample,
        }) => {
            let mut view = ImageView::new(width as usize, height as usize, pixels)
                .context("frame size does not match its pixels")?;
            if *masked {
                let mask = &ev.emitter_mask;
                if mask.len() != pixels.len() {
                    anyhow::bail!(
                        "the renderer's emitter mask has {} entries for {} pixels",
                        mask.len(),
                        pixels.len()
                    );
                }
                view = view
                    .with_exclusion(mask)
                    .context("the renderer's emitter mask")?;
            }
            Some(
                estimate(
                    &view,
                    estimator,
                    &EstimateOptions {
                        downsample: *downsample,
                        ..EstimateOptions::default()
                    },
                    &mut eye.scratch,
                )
                .context("illuminant estimate")?,
            )
        }
        Some(Source::EyeLpv) => Some(evidence(ev.eye_lpv, "eye_lpv")?),
        Some(Source::EyeCube) => Some(evidence(ev.eye_cube, "eye_cube")?),
        Some(Source::SurfaceIrradiance) => {
            Some(evidence(ev.surface_irradiance, "surface_irradiance")?)
        }
        None => None,
    };
    Ok(Measurement {
        log_average: f64::NAN,
        scotopic: f64::NAN,
        adapting: f64::NAN,
        scotopic_adapting: f64::NAN,
        p01: f64::NAN,
        p50: f64::NAN,
        p99: f64::NAN,
        white_estimate: estimate
            .as_ref()
            .map_or([f64::NAN; 2], |e| [e.xy.x, e.xy.y]),
        stimulus: None,
        estimate,
    })
}

/// [`measure`] and, on the GPU path, the whole measurement of the tick:
/// the GPU system's white-balance estimate and temporal step, and its
/// luminance statistics of the metered frame (the frame as rendered in the
/// default order, as balanced in the `integrated` order), from the
/// renderer's frame buffer; `dt_s` and `cut` are the tick's. On the CPU
/// path [`Eye::balance`] and [`measure_luminance`] follow.
pub fn measure_at(eye: &mut Eye, frame: &HdrFrame, dt_s: f64, cut: bool) -> Result<Measurement> {
    let Some(g) = &mut eye.gpu else {
        return measure(eye, frame);
    };
    let v = &mut g.visual;
    if g.masked {
        v.set_exclusion(Some(&frame.illuminants.emitter_mask))
            .map_err(gpu_err)
            .context("the renderer's emitter mask")?;
    }
    if cut {
        v.cut();
    }
    v.measure(dt_s).map_err(gpu_err)?;
    let m = v.metered().context("the GPU system measured nothing")?;
    let (scotopic, scotopic_adapting) = m.scotopic.unwrap_or((f64::NAN, f64::NAN));
    let p = &m.stats.percentiles;
    Ok(Measurement {
        log_average: m.stats.log_average,
        scotopic,
        adapting: m.stats.adapting,
        scotopic_adapting,
        p01: p[0],
        p50: p[3],
        p99: p[6],
        white_estimate: m
            .estimate
            .as_ref()
            .map_or([f64::NAN; 2], |e| [e.xy.x, e.xy.y]),
        stimulus: Some(m.stimulus),
        estimate: m.estimate,
    })
}

/// The luminance statistics of the frame `m` measured, and the stimulus
/// adaptation follows: of the frame as rendered, or in the `integrated`
/// order of the frame after the current white-balance correction (call
/// after [`Eye::balance`]).
pub fn measure_luminance(eye: &mut Eye, frame: &HdrFrame, m: &mut Measurement) -> Result<()> {
    if eye.gpu.is_some() {
        return Ok(()); // measured by `measure_at`
    }
    let pixels: &[[f32; 3]] = if eye.integrated && eye.correct_into_balanced(&frame.pixels)? {
        &eye.balanced
    } else {
        &frame.pixels
    };
    let stats: LuminanceStats = luminance_stats(pixels, StatsOptions::default());
    let scotopic = scotopic_means(
        pixels,
        stats.delta,
        eyelight_image::stats::scotopic_visibility_threshold(),
    );
    m.stimulus = Some(Stimulus::from_luminance_stats(
        &stats,
        Some(scotopic.adapting),
        PercentileFilter::default(),
    ));
    m.log_average = stats.log_average;
    m.scotopic = scotopic.log_average;
    m.adapting = stats.adapting;
    m.scotopic_adapting = scotopic.adapting;
    m.p01 = stats.percentile(1.0);
    m.p50 = stats.percentile(50.0);
    m.p99 = stats.percentile(99.0);
    Ok(())
}

/// Adaptation, white balance and tone mapping of one observer: the
/// per-tick rules are `eyelight_observer::Observer`'s, the ones
/// `eyelight sequence` and the GPU visual system follow.
pub struct Eye {
    kind: ModelKind,
    /// `None`: no white balance (the scenario's estimator is `None`).
    source: Option<Source>,
    /// The `integrated` order (see the module documentation).
    integrated: bool,
    scratch: Scratch,
    observer: Observer,
    pipeline: Pipeline,
    /// The scene frame after white balance (reused buffer).
    balanced: Vec<[f32; 3]>,
    display: Vec<[f32; 3]>,
    /// What it was made from (for [`Eye::set_operator`],
    /// [`Eye::set_estimator`]).
    made: Made,
    /// Adaptation frozen: [`Eye::adapt`] keeps the state.
    frozen: bool,
    /// The GPU visual system, when the eye runs there ([`Eye::use_gpu`]).
    gpu: Option<GpuEye>,
}

/// The names and settings an [`Eye`] was made from.
#[derive(Clone, Debug)]
struct Made {
    model: String,
    operator: String,
    exposure_ev: f64,
    wb: WhiteBalanceSettings,
}

/// Where the eye's visual system (metering, adaptation and white balance
/// steps, display) runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VisualPath {
    /// On the CPU, from the frame's pixels: the specification.
    Cpu,
    /// On the GPU renderer's device, from its frame buffer
    /// (`eyelight-gpu-visual`), through the same observer.
    Gpu,
}

/// The eye on the GPU: the visual system of `eyelight-gpu-visual` on the
/// renderer's device, reading the renderer's frame buffer; its observer is
/// the eye's state.
struct GpuEye {
    visual: eyelight_gpu_visual::VisualSystem,
    /// The estimate leaves out the renderer's emitter mask.
    masked: bool,
    /// The linear display value of the first code above [`CRUSHED_CODE`].
    black_max: f32,
    /// [`Extremes`] of the last display frame.
    extremes: Option<Extremes>,
}

/// The smallest linear display value whose 8-bit sRGB code
/// (`quantize_u8(srgb_encode_fast(v))`, the display step's) is above
/// `code`: a bisection over the f32 bits of [0, 1] (the code is monotone).
fn first_above(code: u8) -> f32 {
    use eyelight_color::transfer::{quantize_u8, srgb_encode_fast};
    let (mut lo, mut hi) = (0u32, 1f32.to_bits());
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if quantize_u8(srgb_encode_fast(f32::from_bits(mid))) > code {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    f32::from_bits(lo)
}

fn gpu_err(e: eyelight_gpu_visual::GpuError) -> anyhow::Error {
    anyhow::anyhow!("the GPU visual system: {e}")
}

impl Eye {
    /// An eye with adaptation model `model`, operator `operator` (default
    /// parameters) and the white balance `wb`, by their registry names (the
    /// scenario's `stages`); `exposure_ev` is the operator's exposure
    /// compensation (the frame times `2^EV` before tone mapping; adaptation
    /// follows the frame as rendered, or as balanced in the integrated
    /// order).
    ///
    /// The estimators: the image-space ones of `eyelight balance` with
    /// their default parameters (on the frame's pixels, without those the
    /// renderer's emitter mask marks when `wb.mask_emitters`), and the
    /// renderer-based `eye-lpv`, `eye-cube` and `surface-irradiance`, which
    /// read the frame's [`crate::renderer::FrameIlluminants`].
    pub fn new(
        model: &str,
        operator: &str,
        exposure_ev: f64,
        wb: &WhiteBalanceSettings,
    ) -> Result<Eye> {
        let kind: ModelKind = model
            .parse()
            .with_context(|| format!("adaptation model '{model}'"))?;
        let op = build(operator, &OperatorParams::default())
            .with_context(|| format!("tone-mapping operator '{operator}'"))?;
        let source = match wb.estimator.as_ref().map(|e| e.as_str()) {
            None => None,
            Some("eye-lpv") => Some(Source::EyeLpv),
            Some("eye-cube") => Some(Source::EyeCube),
            Some("surface-irradiance") => Some(Source::SurfaceIrradiance),
            Some(name) => Some(Source::Image {
                estimator: Estimator::from_name(name, None, None, None)
                    .with_context(|| format!("white-balance estimator '{name}'"))?,
                masked: wb.mask_emitters,
                downsample: wb.downsample,
            }),
        };
        check_downsample(wb.downsample).context("white_balance.downsample")?;
        let filtered = matches!(
            source,
            Some(Source::Image {
                estimator: Estimator::GeneralGreyWorld { .. }
                    | Estimator::GreyEdge { .. }
                    | Estimator::GreyEdge2 { .. },
                ..
            })
        );
        if wb.downsample != 1 && !filtered {
            anyhow::bail!(
                "white_balance.downsample = {} does not apply to estimator {}: only \
                 general-grey-world, grey-edge and grey-edge-2 read it",
                wb.downsample,
                wb.estimator.as_ref().map_or("none", |e| e.as_str())
            );
        }
        // A setting nothing reads is refused, not ignored.
        let d = WhiteBalanceSettings::default();
        let reads_pixels = matches!(source, Some(Source::Image { .. }));
        if wb.mask_emitters != d.mask_emitters && !reads_pixels {
            anyhow::bail!(
                "white_balance.mask_emitters = {} does not apply to estimator {}: only the \
                 image-space estimators read pixels",
                wb.mask_emitters,
                wb.estimator.as_ref().map_or("none", |e| e.as_str())
            );
        }
        if wb.order != d.order && source.is_none() {
            anyhow::bail!(
                "white_balance.order = {} does not apply without an estimator",
                wb.order.as_str()
            );
        }
        let observer = Observer::new(
            Some(kind),
            source.as_ref().map(|_| TemporalParams::default()),
        );
        Ok(Eye {
            kind,
            source,
            integrated: wb.order.is_integrated(),
            scratch: Scratch::default(),
            observer,
            pipeline: Pipeline::new(
                op,
                PipelineOptions {
                    calibrate: Calibrate::Off,
                    exposure: exposure_ev,
                    ..PipelineOptions::default()
                },
            ),
            balanced: Vec::new(),
            display: Vec::new(),
            made: Made {
                model: model.to_owned(),
                operator: operator.to_owned(),
                exposure_ev,
                wb: wb.clone(),
            },
            frozen: false,
            gpu: None,
        })
    }

    /// Tone map with operator `operator` (default parameters) from now on;
    /// the adaptation and white-balance states go on. Nothing changes when
    /// it is the operator already in use.
    pub fn set_operator(&mut self, operator: &str) -> Result<()> {
        if operator == self.made.operator {
            return Ok(());
        }
        if self.gpu.is_some() {
            anyhow::bail!("operator '{operator}': an eye on the GPU keeps its operator (--visual cpu switches)");
        }
        let m = &self.made;
        let fresh = Eye::new(&m.model, operator, m.exposure_ev, &m.wb)?;
        self.pipeline = fresh.pipeline;
        self.made.operator = operator.to_owned();
        Ok(())
    }

    /// Estimate the illuminant with `estimator` from now on (the rules of
    /// [`Eye::new`] for the scenario's other white-balance settings); the
    /// white balance's temporal state goes on. An eye without white balance
    /// cannot be given one, nor one with it lose it.
    pub fn set_estimator(&mut self, estimator: &str) -> Result<()> {
        let current = self.made.wb.estimator.as_ref().map(|e| e.as_str());
        if current == Some(estimator) {
            return Ok(());
        }
        if current.is_none() {
            anyhow::bail!("estimator '{estimator}': the eye has no white balance to change");
        }
        if self.gpu.is_some() {
            anyhow::bail!("estimator '{estimator}': an eye on the GPU keeps its estimator (--visual cpu switches)");
        }
        let mut wb = self.made.wb.clone();
        wb.estimator = Some(
            eyelight_scene::scenario::EstimatorName::new(estimator).map_err(anyhow::Error::msg)?,
        );
        let m = &self.made;
        let fresh = Eye::new(&m.model, &m.operator, m.exposure_ev, &wb)?;
        self.source = fresh.source;
        self.made.wb = wb;
        Ok(())
    }

    /// Freeze adaptation (its state holds at every [`Eye::adapt`]) or let it
    /// run again; an eye on the GPU cannot be frozen (its visual system
    /// adapts every frame it presents).
    pub fn set_frozen(&mut self, frozen: bool) -> Result<()> {
        if frozen && self.gpu.is_some() {
            anyhow::bail!(
                "freezing adaptation: an eye on the GPU adapts every frame (--visual cpu freezes)"
            );
        }
        self.frozen = frozen;
        Ok(())
    }

    /// Whether adaptation is frozen.
    pub fn frozen(&self) -> bool {
        self.frozen
    }

    /// Why this eye cannot run on the GPU with the CPU's results (`None`:
    /// it can): the GPU visual system meters without the CPU's histogram
    /// (the `engine` model reads it), runs the operators of
    /// `eyelight_gpu_visual::GPU_OPERATORS` and the image-space estimators,
    /// and scales before it meters in the integrated order.
    pub fn gpu_unsupported(&self) -> Option<String> {
        if self.kind == ModelKind::Engine {
            return Some(
                "the engine model meters the CPU's luminance histogram, which the GPU does not make"
                    .into(),
            );
        }
        if !eyelight_gpu_visual::GPU_OPERATORS.contains(&self.made.operator.as_str()) {
            return Some(format!(
                "operator '{}' does not run on the GPU",
                self.made.operator
            ));
        }
        match &self.source {
            Some(Source::Image { estimator, .. })
                if !eyelight_gpu_visual::whitebalance::supported(estimator) =>
            {
                return Some(format!(
                    "white-balance estimator '{}' does not run on the GPU",
                    estimator.name()
                ));
            }
            Some(Source::EyeLpv | Source::EyeCube | Source::SurfaceIrradiance) => {
                return Some(
                    "a renderer-based white-balance estimator runs on the CPU path only".into(),
                );
            }
            _ => {}
        }
        if self.integrated && self.made.exposure_ev != 0.0 {
            return Some(
                "the integrated order with an exposure: the GPU meters the exposed frame".into(),
            );
        }
        None
    }

    /// Runs the eye on the GPU visual system on `frame`'s device, reading
    /// its frame buffer (the renderer's, each tick; no HDR read-back),
    /// before the first tick. An error says why it cannot
    /// ([`Eye::gpu_unsupported`], or the device's refusal).
    pub fn use_gpu(&mut self, frame: &DeviceFrame<'_>) -> Result<()> {
        if let Some(why) = self.gpu_unsupported() {
            anyhow::bail!("the visual system cannot run on the GPU: {why}");
        }
        use eyelight_gpu_visual::{DisplayEncoding, Metering, VisualSettings, VisualSystem};
        let (masked, white_balance) = match &self.source {
            Some(Source::Image {
                estimator,
                masked,
                downsample,
            }) => (
                *masked,
                Some(eyelight_gpu_visual::WhiteBalanceSettings {
                    estimator: *estimator,
                    downsample: *downsample,
                    temporal: Some(TemporalParams::default()),
                    ..Default::default()
                }),
            ),
            _ => (false, None),
        };
        let settings = VisualSettings {
            operator: self.made.operator.clone(),
            params: OperatorParams::default(),
            pipeline: PipelineOptions {
                calibrate: Calibrate::Off,
                exposure: self.made.exposure_ev,
                ..PipelineOptions::default()
            },
            adaptation: Some(self.kind),
            white_balance,
            encoding: DisplayEncoding::Linear,
            target_format: None,
        };
        let (w, h) = frame.size;
        let mut visual =
            VisualSystem::new(frame.device, frame.queue, w, h, settings).map_err(gpu_err)?;
        visual.bind_buffer(frame.hdr).map_err(gpu_err)?;
        visual.set_metering(Metering {
            as_rendered: !self.integrated,
            scotopic: true,
        });
        self.gpu = Some(GpuEye {
            visual,
            masked,
            black_max: first_above(CRUSHED_CODE),
            extremes: None,
        });
        Ok(())
    }

    /// Where the eye runs.
    pub fn path(&self) -> VisualPath {
        if self.gpu.is_some() {
            VisualPath::Gpu
        } else {
            VisualPath::Cpu
        }
    }

    /// [`Extremes`] of the last display frame as the GPU counted them
    /// (`None` on the CPU path: [`extremes`] of the display and HDR frames).
    pub fn extremes(&self) -> Option<Extremes> {
        self.gpu.as_ref().and_then(|g| g.extremes)
    }

    /// The observer that holds the state: the GPU visual system's on the
    /// GPU path.
    fn obs(&self) -> &Observer {
        match &self.gpu {
            Some(g) => g.visual.observer(),
            None => &self.observer,
        }
    }

    /// Advance adaptation by `dt_s` seconds to the measured stimulus; the
    /// first call, or `cut`, adapts completely; frozen ([`Eye::set_frozen`]),
    /// the state holds.
    pub fn adapt(&mut self, m: &Measurement, dt_s: f64, cut: bool) -> Result<()> {
        if let Some(g) = &mut self.gpu {
            // The stimulus and the tick are those the GPU system measured.
            return g.visual.adapt(dt_s).map_err(gpu_err);
        }
        let Some(s) = &m.stimulus else { return Ok(()) };
        // Frozen: the state holds, once it has one.
        if self.frozen && self.observer.adapter().is_some() {
            return Ok(());
        }
        self.observer.adapt(s, Tick { dt: dt_s, cut });
        Ok(())
    }

    /// Advance the temporal white balance by `dt_s` seconds to the measured
    /// illuminant; the first call, or `cut`, adapts completely.
    pub fn balance(&mut self, m: &Measurement, dt_s: f64, cut: bool) {
        if self.gpu.is_some() {
            return; // the GPU system's measure balanced
        }
        let Some(e) = &m.estimate else { return };
        self.observer.balance(e, Tick { dt: dt_s, cut });
    }

    /// The display frame of an HDR frame with the current state: white
    /// balance, tone mapping, 8-bit sRGB (IEC 61966-2-1) codes, row-major.
    /// Before the first [`Eye::adapt`] the operator adapts to the frame.
    pub fn display(
        &mut self,
        width: u32,
        height: u32,
        pixels: &[[f32; 3]],
    ) -> Result<Vec<[u8; 3]>> {
        use eyelight_color::transfer::{quantize_u8, srgb_encode_fast};
        let threshold = self.readout().threshold;
        if let Some(g) = &mut self.gpu {
            g.visual.present(None).map_err(gpu_err)?;
            let display: Vec<[u8; 3]> = g
                .visual
                .read_display()
                .map_err(gpu_err)?
                .iter()
                .map(|p| p.map(|v| quantize_u8(srgb_encode_fast(v))))
                .collect();
            let n = display.len().max(1) as f64;
            let clipped = display
                .iter()
                .filter(|d| d.iter().all(|&c| c >= CLIPPED_CODE))
                .count();
            // The CPU counts a pixel as crushed only when it is not clipped;
            // a pixel below `black_max` in every channel never is.
            let crushed = g
                .visual
                .count_dark(threshold as f32, g.black_max)
                .map_err(gpu_err)?;
            g.extremes = Some(Extremes {
                clipped: clipped as f64 / n,
                crushed: crushed as f64 / n,
            });
            return Ok(display);
        }
        self.balanced.clear();
        self.balanced.extend_from_slice(pixels);
        self.display.resize(pixels.len(), [0.0; 3]);
        self.observer
            .display(
                &mut self.pipeline,
                (width as usize, height as usize),
                &mut self.balanced,
                None,
                &mut self.display,
            )
            .context("frame size does not match its pixels")?;
        Ok(self
            .display
            .iter()
            .map(|p| p.map(|v| quantize_u8(srgb_encode_fast(v))))
            .collect())
    }

    /// `pixels` after the current white-balance correction (adapted white
    /// → D65, the von Kries transform of `eyelight_color::ChromaticAdaptation`'s
    /// default CAT) in [`Eye`]'s kept buffer; `false` (buffer untouched)
    /// before the white balance has a state.
    fn correct_into_balanced(&mut self, pixels: &[[f32; 3]]) -> Result<bool> {
        if self.observer.white_state().is_none() {
            return Ok(false);
        }
        self.balanced.clear();
        self.balanced.extend_from_slice(pixels);
        Ok(self.observer.correct_to_d65(&mut self.balanced))
    }

    /// Whether the eye white-balances (the scenario names an estimator).
    pub fn balances(&self) -> bool {
        self.source.is_some()
    }

    /// The illuminant evidence the eye's estimator reads, for the frame
    /// inputs: the emitter mask for a masked image-space estimator, the
    /// one irradiance a renderer-based estimator reads, nothing else.
    pub fn request(&self) -> IlluminantRequest {
        let mut r = IlluminantRequest::default();
        match &self.source {
            None => {}
            Some(Source::Image { masked, .. }) => r.emitter_mask = *masked,
            Some(Source::EyeLpv) => r.eye_lpv = true,
            Some(Source::EyeCube) => r.eye_cube = true,
            Some(Source::SurfaceIrradiance) => r.surface_irradiance = true,
        }
        r
    }

    /// The readout for `stats.csv` (NaN before the first tick).
    pub fn readout(&self) -> EyeReadout {
        let (cone, rod, threshold) =
            self.obs()
                .adapter()
                .map_or((f64::NAN, f64::NAN, f64::NAN), |a| {
                    let ad = a.adaptation();
                    (ad.cone, ad.rod, a.readout().threshold)
                });
        let white = self
            .obs()
            .white_state()
            .map_or([f64::NAN; 2], |w| [w.white().x, w.white().y]);
        EyeReadout {
            cone,
            rod,
            white,
            threshold,
        }
    }

    /// The bits of the eye's state for the world digest: the adaptation
    /// model's state floats, then the white balance's (fast and slow cone
    /// responses, displayed adapted white x, y). The tone-mapping operators
    /// and the illuminant estimator keep no state from frame to frame (only
    /// scratch buffers), so these are the whole temporal state of the eye.
    pub fn state_bits(&self) -> Vec<u64> {
        self.obs().state_bits()
    }

    /// Write the eye's temporal state (see [`Eye::state_bits`]) to a
    /// snapshot.
    pub fn save(&self, e: &mut Enc) {
        match self.obs().adapter() {
            Some(a) => {
                let bits = a.state_bits();
                e.u8(1).u64(bits.len() as u64);
                for b in bits {
                    e.u64(b);
                }
            }
            None => {
                e.u8(0);
            }
        }
        match self.obs().white_state() {
            Some(w) => {
                e.u8(1);
                for b in w.state_bits() {
                    e.u64(b);
                }
            }
            None => {
                e.u8(0);
            }
        }
    }

    /// Read back what [`Eye::save`] wrote, for this eye's model.
    pub fn restore(&mut self, d: &mut Dec) -> Result<()> {
        let adapter = if d.bool("adaptation flag")? {
            let n = d.count(8, "adaptation state")?;
            let bits = (0..n)
                .map(|_| d.u64("adaptation state"))
                .collect::<Result<Vec<_>>>()?;
            Some(Adapter::from_state_bits(self.kind, &bits).with_context(|| {
                format!(
                    "its adaptation state has {n} floats, not a state of the {} model",
                    self.kind.name()
                )
            })?)
        } else {
            None
        };
        let white = if d.bool("white-balance flag")? {
            let mut bits = [0u64; 8];
            for b in &mut bits {
                *b = d.u64("white-balance state")?;
            }
            Some(
                WhiteBalanceState::from_state_bits(bits)
                    .context("its white-balance state is not a state")?,
            )
        } else {
            None
        };
        match &mut self.gpu {
            Some(g) => g.visual.observer_mut().set_state(adapter, white),
            None => self.observer.set_state(adapter, white),
        }
        Ok(())
    }
}

/// One point of the adaptation plot (opaque: the adaptation model's readout).
#[derive(Clone, Debug)]
pub struct PlotSample(pub eyelight_adapt::Sample);

impl Eye {
    /// The plot point of the current state at `t_ns` for measurement `m`
    /// (`None` before the first [`Eye::adapt`]).
    pub fn plot_sample(&self, t_ns: u64, m: &Measurement) -> Option<PlotSample> {
        let a = self.obs().adapter()?;
        Some(PlotSample(eyelight_adapt::Sample {
            t_ns,
            stimulus: m.stimulus.as_ref()?.photopic,
            readout: a.readout(),
        }))
    }
}

impl PlotSample {
    /// Write the sample to a snapshot (every float as its bits).
    pub fn save(&self, e: &mut Enc) {
        let s = &self.0;
        let r = &s.readout;
        e.u64(s.t_ns).f64(s.stimulus);
        for v in [
            r.cone,
            r.rod,
            r.bleach_cone,
            r.bleach_rod,
            r.exposure,
            r.threshold,
            r.threshold_cone,
            r.threshold_rod,
        ] {
            e.f64(v);
        }
    }

    /// Read back what [`PlotSample::save`] wrote.
    pub fn restore(d: &mut Dec) -> Result<PlotSample> {
        let t_ns = d.u64("plot time")?;
        let stimulus = d.f64("plot stimulus")?;
        let mut v = [0f64; 8];
        for x in &mut v {
            *x = d.f64("plot readout")?;
        }
        Ok(PlotSample(eyelight_adapt::Sample {
            t_ns,
            stimulus,
            readout: eyelight_adapt::Readout {
                cone: v[0],
                rod: v[1],
                bleach_cone: v[2],
                bleach_rod: v[3],
                exposure: v[4],
                threshold: v[5],
                threshold_cone: v[6],
                threshold_rod: v[7],
            },
        }))
    }
}
