//! What every operator shares: input scale, exposure, calibration,
//! statistics and the adaptation state, around one [`ToneMapper`].

use eyelight_color::{math::ln, scotopic};
use eyelight_image::{luminance_stats, StatsOptions};
use rayon::prelude::*;

use crate::frame::{static_adaptation, AdaptationLuminance, Frame, FrameContext, FrameStats};
use crate::{ColorOptions, ToneMapper};

/// Automatic calibration of an image whose values are not cd/m².
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Calibrate {
    /// Use the values as they are (after `scale` and exposure).
    Off,
    /// Scale the frame so that its log-average luminance becomes `target`
    /// cd/m² (default 100 cd/m², a lit interior).
    ///
    /// eyelight's rule, not a published one: the seed's calibration
    /// equations (3-6) could not be read from any source available to this
    /// project. Absolute physiology (rods, bleaching, mesopic vision) needs
    /// some absolute level, and the log-average is the statistic every
    /// operator adapts to.
    LogAverage(f64),
}

/// Options of the pipeline (units and defaults on each field).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineOptions {
    /// Multiplier taking input values to cd/m²; default 1.
    pub scale: f64,
    /// Exposure compensation in EV (stops): the input is multiplied by
    /// `2^exposure`; default 0.
    pub exposure: f64,
    /// Automatic calibration; default off. When on it sets the absolute
    /// level itself (`scale` is not used) and `exposure` compensates on top.
    pub calibrate: Calibrate,
    /// `δ` of the log-average; default 1e-6.
    pub delta: f64,
    /// Colour and gamut options handed to the operator.
    pub color: ColorOptions,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            scale: 1.0,
            exposure: 0.0,
            calibrate: Calibrate::Off,
            delta: eyelight_image::stats::DEFAULT_DELTA,
            color: ColorOptions::default(),
        }
    }
}

/// One operator with its shared steps and scratch buffer.
pub struct Pipeline {
    pub options: PipelineOptions,
    operator: Box<dyn ToneMapper>,
    scaled: Vec<[f32; 3]>,
    /// [`Pipeline::run_premultiplied`]: the straight colour of the frame.
    straight: Vec<[f32; 3]>,
}

/// The factor a premultiplied pixel of coverage `a` was multiplied by: `a`
/// where `a > 0` and finite, else 1 (pure emission, `A ≤ 0`, has no
/// straight colour and keeps its stored RGB) — the rule of
/// `HdrImage::unpremultiplied` and of the PNG writer, so that dividing
/// and multiplying back round-trip.
#[inline]
fn coverage(a: f32) -> f32 {
    if a > 0.0 && a.is_finite() {
        a
    } else {
        1.0
    }
}

/// The straight colour `C/A` of premultiplied pixels into `out` (cleared
/// first), with the coverage rule of [`Pipeline::run_premultiplied`]: the
/// first step of that method, for a host that maps the straight colour
/// elsewhere (the GPU passes).
///
/// # Panics
/// When `alpha` is not one value per pixel.
pub fn straight_colour(pixels: &[[f32; 3]], alpha: &[f32], out: &mut Vec<[f32; 3]>) {
    assert_eq!(alpha.len(), pixels.len(), "alpha size");
    out.clear();
    out.extend(pixels.iter().zip(alpha).map(|(p, &a)| {
        let k = coverage(a);
        [p[0] / k, p[1] / k, p[2] / k]
    }));
}

/// Premultiplies mapped straight colour again, `T·A` with the coverage
/// rule of [`Pipeline::run_premultiplied`] (`A ≤ 0` or non-finite: kept as
/// mapped): the last step of that method, for a host that maps the
/// straight colour elsewhere (the GPU passes) and must give the same
/// result.
///
/// # Panics
/// When `alpha` is not one value per pixel.
pub fn premultiply(pixels: &mut [[f32; 3]], alpha: &[f32]) {
    assert_eq!(alpha.len(), pixels.len(), "alpha size");
    for (o, &a) in pixels.iter_mut().zip(alpha) {
        let k = coverage(a);
        *o = [o[0] * k, o[1] * k, o[2] * k];
    }
}

/// Log-average scotopic luminance `exp(mean(ln(δ + V)))` over finite pixels
/// ([`eyelight_color::scotopic`]), in fixed chunks combined in order: the
/// same bits for any thread count; `δ` when no pixel is finite.
pub fn scotopic_log_average(px: &[[f32; 3]], delta: f64) -> f64 {
    scotopic_means(
        px,
        delta,
        eyelight_image::stats::scotopic_visibility_threshold(),
    )
    .log_average
}

/// The two scotopic statistics of a frame, one pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScotopicMeans {
    /// `exp(mean(ln(δ + V)))` over pixels whose `V` is finite; `δ` when none.
    pub log_average: f64,
    /// The rods' adapting luminance, the rule of
    /// [`eyelight_image::LuminanceStats::adapting`] on scotopic luminance:
    /// `exp(mean(ln V))` over the pixels with `V ≥ visibility` (compared
    /// in f32), the log-average when none.
    pub adapting: f64,
}

/// [`ScotopicMeans`] of `px`: `visibility` in scotopic cd/m² (the rods'
/// absolute threshold, `eyelight_image::stats::scotopic_visibility_threshold`,
/// for the world and the tools).
pub fn scotopic_means(px: &[[f32; 3]], delta: f64, visibility: f64) -> ScotopicMeans {
    let floor = visibility as f32;
    // Fixed chunks, combined in order: the same bits for any thread count.
    let parts: Vec<(f64, u64, f64, u64)> = px
        .par_chunks(eyelight_image::stats::CHUNK)
        .map(|c| {
            let (mut sum, mut n, mut vis, mut nv) = (0.0, 0u64, 0.0, 0u64);
            for p in c {
                let v = scotopic([p[0] as f64, p[1] as f64, p[2] as f64]);
                if v.is_finite() {
                    sum += ln(delta + v);
                    n += 1;
                    if v as f32 >= floor {
                        vis += ln(v);
                        nv += 1;
                    }
                }
            }
            (sum, n, vis, nv)
        })
        .collect();
    let (sum, n, vis, nv) = parts
        .iter()
        .fold((0.0, 0, 0.0, 0), |(s, k, a, b), &(c, d, e, f)| {
            (s + c, k + d, a + e, b + f)
        });
    let log_average = if n == 0 {
        delta
    } else {
        libm::exp(sum / n as f64)
    };
    ScotopicMeans {
        log_average,
        adapting: eyelight_image::stats::adapting_luminance(nv, vis, log_average),
    }
}

impl Pipeline {
    pub fn new(operator: Box<dyn ToneMapper>, options: PipelineOptions) -> Pipeline {
        Pipeline {
            options,
            operator,
            scaled: Vec::new(),
            straight: Vec::new(),
        }
    }

    /// The operator's name.
    pub fn name(&self) -> &'static str {
        self.operator.name()
    }

    /// The context the operator would see for `frame` (statistics after
    /// scaling; adaptation from `adaptation` or from the frame), and the
    /// total input multiplier.
    fn prepare(
        &mut self,
        frame: &Frame,
        adaptation: Option<AdaptationLuminance>,
    ) -> (FrameContext, f64) {
        let o = self.options;
        let mut k = o.scale * o.exposure.exp2();
        let stats_opts = StatsOptions::with_delta(o.delta);
        if let Calibrate::LogAverage(target) = o.calibrate {
            // Calibration sets the absolute level (superseding `scale`);
            // exposure compensates on top of it. One extra statistics pass,
            // only when calibrating.
            let la = luminance_stats(frame.pixels, stats_opts).log_average;
            if la > o.delta * 10.0 && target > 0.0 && target.is_finite() {
                k = target / la * o.exposure.exp2();
            }
        }
        if !(k.is_finite() && k > 0.0) {
            k = 1.0;
        }
        let mut stats = None;
        if k != 1.0 {
            let kf = k as f32;
            self.scaled.clear();
            self.scaled.extend(
                frame
                    .pixels
                    .iter()
                    .map(|p| [p[0] * kf, p[1] * kf, p[2] * kf]),
            );
            stats = Some(luminance_stats(&self.scaled, stats_opts));
        }
        let stats = stats.unwrap_or_else(|| luminance_stats(frame.pixels, stats_opts));
        let mut fs = FrameStats::from_luminance(&stats);
        if self.operator.needs_scotopic() {
            let px: &[[f32; 3]] = if k != 1.0 { &self.scaled } else { frame.pixels };
            let m = scotopic_means(
                px,
                o.delta,
                eyelight_image::stats::scotopic_visibility_threshold(),
            );
            fs.scotopic_log_average = Some(m.log_average);
            fs.scotopic_adapting = Some(m.adapting);
        }
        let adaptation = adaptation.unwrap_or_else(|| static_adaptation(&fs));
        (
            FrameContext {
                stats: fs,
                adaptation,
                color: o.color,
            },
            k,
        )
    }

    /// Tone map `frame` into `out`; the adaptation state is the frame's own
    /// unless `adaptation` is given (a temporal model's). Returns the
    /// context the operator saw.
    pub fn run(
        &mut self,
        frame: &Frame,
        adaptation: Option<AdaptationLuminance>,
        out: &mut [[f32; 3]],
    ) -> FrameContext {
        let (ctx, k) = self.prepare(frame, adaptation);
        let scaled = std::mem::take(&mut self.scaled);
        if k != 1.0 {
            let f = Frame {
                pixels: &scaled,
                ..*frame
            };
            self.operator.map(&f, &ctx, out);
        } else {
            self.operator.map(frame, &ctx, out);
        }
        self.scaled = scaled;
        ctx
    }

    /// [`Pipeline::run`] for premultiplied colour with coverage `alpha` (an
    /// OpenEXR image with alpha): the operator maps the straight colour
    /// `C/A` — the colour of the surface, so a curve applied to a
    /// semi-transparent edge neither brightens it (a compressive curve
    /// lifts the darker premultiplied value) nor clips it — and the result is
    /// premultiplied again, `T(C/A)·A`. Pixels with `A ≤ 0` or a
    /// non-finite `A` are mapped as stored ([`coverage`]). The statistics
    /// and the adaptation are those of the straight colour.
    ///
    /// # Panics
    /// When `alpha` or `out` is not one value per pixel.
    pub fn run_premultiplied(
        &mut self,
        frame: &Frame,
        alpha: &[f32],
        adaptation: Option<AdaptationLuminance>,
        out: &mut [[f32; 3]],
    ) -> FrameContext {
        assert_eq!(alpha.len(), frame.pixels.len(), "alpha size");
        let mut straight = std::mem::take(&mut self.straight);
        straight_colour(frame.pixels, alpha, &mut straight);
        let f = Frame {
            pixels: &straight,
            ..*frame
        };
        let ctx = self.run(&f, adaptation, out);
        self.straight = straight;
        premultiply(out, alpha);
        ctx
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Reinhard;

    #[test]
    fn a_semi_transparent_edge_is_mapped_as_its_surface_and_premultiplied_again() {
        // A grey surface of 50 cd/m² with an anti-aliased edge: coverage 1,
        // 0.5 and 0.1, stored premultiplied (the EXR convention), and a
        // pure-emission pixel (A = 0). Global Reinhard, L/(1 + L), at a fixed
        // adaptation so that the expected values are closed form.
        let surface = 50.0f32;
        let alpha = [1.0f32, 0.5, 0.1, 0.0];
        let px: Vec<[f32; 3]> = alpha
            .iter()
            .map(|&a| {
                let v = if a > 0.0 { surface * a } else { 7.0 };
                [v; 3]
            })
            .collect();
        let frame = Frame::new(4, 1, &px).unwrap();
        let a = AdaptationLuminance {
            cone: 0.18 * 50.0,
            rod: 0.18 * 50.0,
        };
        let mut p = Pipeline::new(Box::new(Reinhard::default()), PipelineOptions::default());
        let mut out = vec![[0.0; 3]; 4];
        p.run_premultiplied(&frame, &alpha, Some(a), &mut out);
        // Key 0.18 at L_a = 9: the surface's scaled luminance is 1, so it
        // displays at 1/(1 + 1) = 0.5 wherever it is, times its coverage.
        for (o, &k) in out.iter().zip(&alpha[..3]) {
            let want = 0.5 * k;
            assert!(o.iter().all(|&c| (c - want).abs() < 1e-5), "A {k}: {o:?}");
        }
        // Emission keeps its stored value: scaled 7/50, 0.14/1.14.
        let want = 0.14 / 1.14;
        assert!(
            out[3].iter().all(|&c| (c - want).abs() < 1e-5),
            "{:?}",
            out[3]
        );
        // Mapping the premultiplied values instead lifts the edge: at
        // A = 0.1 it shows 0.1/1.1 = 0.0909, not 0.05 (1.8× too bright).
        let mut direct = vec![[0.0; 3]; 4];
        p.run(&frame, Some(a), &mut direct);
        assert!((direct[2][0] - 0.1 / 1.1).abs() < 1e-5, "{:?}", direct[2]);
        assert!(direct[2][0] > 1.5 * out[2][0]);
    }

    fn context(options: PipelineOptions, px: &[[f32; 3]]) -> FrameContext {
        let mut p = Pipeline::new(Box::new(Reinhard::default()), options);
        let frame = Frame::new(px.len(), 1, px).unwrap();
        let mut out = vec![[0.0; 3]; px.len()];
        p.run(&frame, None, &mut out)
    }

    #[test]
    fn calibration_sets_the_level_and_exposure_compensates_on_top() {
        let px: Vec<[f32; 3]> = (1..200).map(|i| [i as f32 * 0.01; 3]).collect();
        let base = context(PipelineOptions::default(), &px).stats.log_average;
        let scaled = PipelineOptions {
            scale: 4.0,
            exposure: 1.0,
            ..Default::default()
        };
        let s = context(scaled, &px).stats.log_average;
        assert!((s / base - 8.0).abs() < 1e-4, "{s} vs {base}");
        for (scale, ev, want) in [
            (1.0, 0.0, 100.0),
            (7.0, 0.0, 100.0),
            (1.0, 1.0, 200.0),
            (3.0, -2.0, 25.0),
        ] {
            let o = PipelineOptions {
                scale,
                exposure: ev,
                calibrate: Calibrate::LogAverage(100.0),
                ..Default::default()
            };
            let la = context(o, &px).stats.log_average;
            assert!(
                (la / want - 1.0).abs() < 1e-4,
                "scale {scale}, {ev} EV: {la}"
            );
        }
    }
}
