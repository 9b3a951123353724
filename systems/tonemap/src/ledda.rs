//! A Ledda-style local rod and cone model after Ledda, Santos and Chalmers
//! 2004, "A local model of eye adaptation for high dynamic range images"
//! (Afrigraph 2004): the structure of that paper (seed eqs. 20-25) with
//! constants chosen here, because Ledda's own β for rods and cones could not
//! be found in the paper or any source available to this project. Every
//! constant below says where it comes from.
//!
//! # Model
//!
//! 1. *Local adaptation.* Cones adapt to the bilateral-filtered photopic
//!    luminance `Y`, rods to the bilateral-filtered scotopic luminance `V`
//!    ([`eyelight_color::scotopic`], linear form), each filtered as
//!    `F = BF[log10(δ + L)]` ([`crate::filter::BilateralGrid`]; `σ_s` a
//!    fraction of the larger image side, `σ_r` in log10 units; `δ` the
//!    statistics' δ, 10⁻⁶ by default).
//! 2. *Spatial and temporal adaptation combined.* The eye's global state
//!    [`FrameContext::adaptation`] (`A_c`, `A_r`: the temporal models' per
//!    tick, the frame's log-averages for a still) sets the operating point;
//!    the filtered map only modulates it around the frame's log-average
//!    `L̄` (photopic and scotopic, same δ):
//!    `A_local = A_global·(10^F / L̄)^γ`, with the locality `γ ∈ [0, 1]`
//!    (default 1). So a uniform frame, or `γ = 0`, gives exactly the global
//!    model at `A_global`; a still image with `A_global = L̄` and `γ = 1`
//!    gives the plain local model `A_local = 10^F`; and in a walkthrough a
//!    dark-adapted eye entering a bright room sees the whole room too
//!    bright, with its local contrasts shaped by the map.
//! 3. *Receptors.* A Naka-Rushton response per receptor class,
//!    `R = Iⁿ/(Iⁿ + σⁿ)` with `σ = β·A_local^α` (seed eq. 2 after Xie &
//!    Stockham 1989): cones on `Y` with `β_c`, rods on `V` with `β_r`.
//! 4. *Mesopic weighting.* `m = smoothstep((log10 A_c,local + 2)/2.6)`,
//!    i.e. rods only below 0.01 cd/m², cones only above 10^0.6 = 3.98 cd/m²
//!    (seed eqs. 15-18); `R = m·R_c + (1 − m)·R_r`.
//! 5. *Reverse (display) model.* The display observer is a photopic eye
//!    adapted to `L_da` (default 25 cd/m²): `σ_d = β_c·L_da^α`,
//!    `I_d = σ_d·(R/(1 − R))^(1/n)` (R clamped below 1), and
//!    `L_d = I_d / L_dw` (display white, default 125 cd/m²), clamped to 1.
//!    In photopic vision this is `I_d = Y·(L_da/A_c,local)^α`: the local
//!    adaptation alone compresses (the base is mapped with the exponent
//!    `1 − α·γ`), the global state sets how bright the scene looks.
//! 6. *Colour.* Cones see colour, rods do not: the cone share `m·R_c/R` of
//!    the display luminance keeps the pixel's colour (`(C/Y)^s`), the rest is
//!    grey; then the gamut rule.
//!
//! # Constants and their provenance
//!
//! - `n = 0.73` ([`eyelight_eye::N`]): the receptor exponent of Hunt's
//!   model as used by Pattanaik et al. 2000, which the seed's model shares.
//! - `α = 0.69`: Xie & Stockham 1989 (via the seed, eq. 2).
//! - `β_c = 5.83`: the upper end of Xie & Stockham's 2.0-5.83 range. For
//!   photopic pixels it cancels (scene and display use it alike); it sets
//!   where rod and cone responses meet in the mesopic blend and how close
//!   bright pixels come to the response ceiling.
//! - `β_r = β_c·σ_r(L_m)/σ_c(L_m) ≈ 0.585` ([`default_rod_beta`]): the ratio
//!   of rod to cone half-saturation of Hunt's functions
//!   ([`eyelight_eye::rod_sigma`], [`eyelight_eye::cone_sigma`]) at
//!   the middle of the mesopic blend, `L_m = 10^(−0.7) ≈ 0.2 cd/m²`, where
//!   both receptor classes are weighted equally: the rods are about 10×
//!   more sensitive there, as in Hunt's physiology.
//! - The mesopic limits −2 and 0.6 (log10 cd/m²): the seed model's blend
//!   (eqs. 15-18), [`eyelight_eye::mesopic`].
//! - `L_da = 25 cd/m²`, `L_dw = 5·L_da`: Pattanaik 2000's display observer,
//!   shared so the two receptor operators render the same display.
//! - `σ_s = 2 %` of the larger image side and `σ_r = 0.4` log10: Durand &
//!   Dorsey 2002's bilateral parameters ("Fast bilateral filtering for the
//!   display of high-dynamic-range images", SIGGRAPH 2002), for lack of
//!   Ledda's.

use eyelight_color::luminance_f32;
use rayon::prelude::*;

use crate::filter::BilateralGrid;
use crate::frame::{Frame, FrameContext};
use crate::params::{check_positive, InvalidParameter};
use crate::receptor::{receptor_color, scotopic_f32};
use crate::ToneMapper;
use eyelight_eye::mesopic::mesopic_weight_f32;
use eyelight_eye::response::N;
use eyelight_eye::{cone_sigma, d65_scotopic_ratio, rod_sigma, sane_adaptation, ADAPTATION_RANGE};

/// Exponent of `σ = β·A^α`, Xie & Stockham 1989.
pub const ALPHA: f64 = 0.69;

/// Cone `β`, the upper end of Xie & Stockham's range (module doc).
pub const BETA_CONE: f64 = 5.83;

/// The adaptation at which rods and cones weigh equally, log10 cd/m².
pub const MESOPIC_MID_LOG: f64 = -0.7;

/// The largest response the reverse model accepts: `1 − 2⁻²⁴`.
const R_MAX: f32 = 1.0 - f32::EPSILON / 2.0;

/// Rows per parallel task.
const ROWS_PER_TASK: usize = 16;

/// The rod `β` that gives Hunt's rod/cone half-saturation ratio at the
/// middle of the mesopic blend: `β_c·σ_r(L_m)/σ_c(L_m)`,
/// `L_m = 10^(−0.7) cd/m²` (≈ 0.1003·β_c).
pub fn default_rod_beta(beta_cone: f64) -> f64 {
    let lm = 10f64.powf(MESOPIC_MID_LOG);
    beta_cone * rod_sigma(lm) / cone_sigma(lm)
}

pub use eyelight_eye::mesopic_weight;

/// Parameters of the Ledda-style operator.
#[derive(Clone, Debug, PartialEq)]
pub struct LeddaParams {
    /// Ledda: locality γ in [0, 1] of A_local = A_global·(L_filtered/L̄)^γ (0: global adaptation only).
    pub locality: f64,
    /// Ledda: bilateral σ_s as a fraction of the larger image side (Durand & Dorsey 2002: 0.02).
    pub sigma_spatial: f64,
    /// Ledda: bilateral σ_r in log10 luminance (Durand & Dorsey 2002: 0.4).
    pub sigma_range: f64,
    /// Ledda: cone β of σ = β·A^0.69 (Xie & Stockham 1989 range 2.0-5.83).
    pub beta_cone: f64,
    /// Ledda: rod β (default: β_cone·σ_rod/σ_cone of Hunt's functions at 0.2 cd/m², ≈ 0.1·β_cone).
    pub beta_rod: Option<f64>,
    /// Ledda: adaptation luminance of the display observer, cd/m².
    pub display_adaptation: f64,
    /// Ledda: display white (output 1), cd/m².
    pub display_white: f64,
}

impl LeddaParams {
    /// Every parameter inside its range, or the first that is not:
    /// `locality` in [0, 1]; the others finite and > 0 (`beta_rod` when
    /// given).
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        if !(0.0..=1.0).contains(&self.locality) {
            return Err(InvalidParameter {
                operator: "ledda",
                name: "locality",
                value: self.locality.to_string(),
                range: "a number in [0, 1]",
            });
        }
        for (name, v) in [
            ("sigma_spatial", self.sigma_spatial),
            ("sigma_range", self.sigma_range),
            ("beta_cone", self.beta_cone),
            ("beta_rod", self.beta_rod.unwrap_or(1.0)),
            ("display_adaptation", self.display_adaptation),
            ("display_white", self.display_white),
        ] {
            check_positive("ledda", name, v)?;
        }
        Ok(())
    }
}

impl Default for LeddaParams {
    fn default() -> Self {
        LeddaParams {
            locality: 1.0,
            sigma_spatial: 0.02,
            sigma_range: 0.4,
            beta_cone: BETA_CONE,
            beta_rod: None,
            display_adaptation: 25.0,
            display_white: 125.0,
        }
    }
}

/// The frame-independent constants of the model (f64), with the f64
/// reference evaluation at a given adaptation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeddaCurve {
    pub beta_cone: f64,
    pub beta_rod: f64,
    /// Display half-saturation `β_c·L_da^α`, cd/m².
    pub sigma_display: f64,
    /// Display white, cd/m².
    pub display_white: f64,
}

impl LeddaCurve {
    pub fn new(p: &LeddaParams) -> LeddaCurve {
        let positive = |v: f64, d: f64| if v > 0.0 && v.is_finite() { v } else { d };
        let beta_cone = positive(p.beta_cone, BETA_CONE);
        let beta_rod = positive(p.beta_rod.unwrap_or(f64::NAN), default_rod_beta(beta_cone));
        let lda = sane_adaptation(positive(p.display_adaptation, 25.0));
        LeddaCurve {
            beta_cone,
            beta_rod,
            sigma_display: beta_cone * lda.powf(ALPHA),
            display_white: positive(p.display_white, 125.0),
        }
    }

    /// Display luminance in [0, 1] of a pixel (`y` photopic, `v` scotopic,
    /// cd/m²) for cones adapted to `a_cone` and rods to `a_rod` (f64
    /// reference of the frame loop; with the global state it is the model
    /// without spatial modulation).
    pub fn display_luminance(&self, y: f64, v: f64, a_cone: f64, a_rod: f64) -> f64 {
        let ac = sane_adaptation(a_cone);
        let ar = sane_adaptation(a_rod);
        let resp = |i: f64, sigma: f64| {
            if i > 0.0 {
                1.0 / (1.0 + (sigma / i).powf(N))
            } else {
                0.0
            }
        };
        let rc = resp(y, self.beta_cone * ac.powf(ALPHA));
        let rr = resp(v, self.beta_rod * ar.powf(ALPHA));
        let m = mesopic_weight(ac.log10());
        let r = (m * rc + (1.0 - m) * rr).clamp(0.0, R_MAX as f64);
        (self.sigma_display * (r / (1.0 - r)).powf(1.0 / N) / self.display_white).min(1.0)
    }
}

/// The Ledda-style local operator, with its scratch buffers.
#[derive(Clone, Debug, Default)]
pub struct Ledda {
    pub params: LeddaParams,
    grid: BilateralGrid,
    log_cone: Vec<f32>,
    log_rod: Vec<f32>,
    filtered_cone: Vec<f32>,
    filtered_rod: Vec<f32>,
}

/// Per-frame f32 constants of the pixel loop.
#[derive(Clone, Copy, Debug)]
struct PixelConstants {
    /// `log10 A_global − γ·log10 L̄` for cones and rods: `log10 A_local = offset + γ·F`.
    offset_cone: f32,
    offset_rod: f32,
    gamma: f32,
    log_beta_cone: f32,
    log_beta_rod: f32,
    sigma_display: f32,
    inv_white: f32,
}

#[inline]
fn exp10(x: f32) -> f32 {
    (x * std::f32::consts::LN_10).exp()
}

impl PixelConstants {
    /// `(L_d, cone share)` of a pixel with `y > 0`, `v ≥ 0` and filtered
    /// log luminances `fc`, `fr`.
    #[inline]
    fn pixel(&self, y: f32, v: f32, fc: f32, fr: f32) -> (f32, f32) {
        const NF: f32 = N as f32;
        const AF: f32 = ALPHA as f32;
        let lo = ADAPTATION_RANGE.0.log10() as f32;
        let hi = ADAPTATION_RANGE.1.log10() as f32;
        let lac = (self.offset_cone + self.gamma * fc).clamp(lo, hi);
        let lar = (self.offset_rod + self.gamma * fr).clamp(lo, hi);
        // (σ/I)ⁿ = 10^(n·(log10 β + α·log10 A − log10 I)); a tiny I gives ∞, R = 0.
        let rc = 1.0 / (1.0 + exp10(NF * (self.log_beta_cone + AF * lac - y.log10())));
        let rr = if v > 0.0 {
            1.0 / (1.0 + exp10(NF * (self.log_beta_rod + AF * lar - v.log10())))
        } else {
            0.0
        };
        let m = mesopic_weight_f32(lac);
        let cone = m * rc;
        let r = (cone + (1.0 - m) * rr).clamp(0.0, R_MAX);
        let ld = self.sigma_display * (r / (1.0 - r)).powf(1.0 / NF) * self.inv_white;
        let share = if r > 0.0 { (cone / r).min(1.0) } else { 1.0 };
        (ld, share)
    }
}

impl Ledda {
    pub fn new(params: LeddaParams) -> Ledda {
        Ledda {
            params,
            ..Default::default()
        }
    }

    /// The frame-independent constants.
    pub fn curve(&self) -> LeddaCurve {
        LeddaCurve::new(&self.params)
    }

    /// Fill the log-luminance images `log10(δ + L)` (cones on `Y`, rods on
    /// `V`); a non-finite pixel is a hole (NaN: no weight in the filter).
    fn log_images(&mut self, frame: &Frame, delta: f32) {
        let n = frame.pixels.len();
        self.log_cone.resize(n, 0.0);
        self.log_rod.resize(n, 0.0);
        self.filtered_cone.resize(n, 0.0);
        self.filtered_rod.resize(n, 0.0);
        let w = frame.width.max(1) * ROWS_PER_TASK;
        self.log_cone
            .par_chunks_mut(w)
            .zip(self.log_rod.par_chunks_mut(w))
            .zip(frame.pixels.par_chunks(w))
            .for_each(|((lc, lr), src)| {
                for ((c, r), &p) in lc.iter_mut().zip(lr.iter_mut()).zip(src) {
                    let y = luminance_f32(p);
                    if y.is_finite() {
                        *c = (delta + y.max(0.0)).log10();
                        *r = (delta + scotopic_f32(p)).log10();
                    } else {
                        *c = f32::NAN;
                        *r = f32::NAN;
                    }
                }
            });
    }
}

impl ToneMapper for Ledda {
    fn name(&self) -> &'static str {
        "ledda"
    }

    /// The rods' operating point and normaliser are scotopic log-averages.
    fn needs_scotopic(&self) -> bool {
        true
    }

    fn map(&mut self, frame: &Frame, ctx: &FrameContext, out: &mut [[f32; 3]]) {
        assert_eq!(out.len(), frame.pixels.len(), "output size");
        if frame.pixels.is_empty() {
            return;
        }
        let curve = self.curve();
        let p = &self.params;
        let gamma = if p.locality.is_finite() {
            p.locality.clamp(0.0, 1.0)
        } else {
            1.0
        };
        let delta = ctx.stats.delta.clamp(f64::MIN_POSITIVE, 1.0);
        let (wf, hf) = (frame.width, frame.height);
        if gamma > 0.0 {
            let sigma_s = (p.sigma_spatial * wf.max(hf) as f64) as f32;
            let sigma_r = p.sigma_range as f32;
            self.log_images(frame, delta as f32);
            self.grid.filter(
                &self.log_cone,
                wf,
                hf,
                sigma_s,
                sigma_r,
                &mut self.filtered_cone,
            );
            self.grid.filter(
                &self.log_rod,
                wf,
                hf,
                sigma_s,
                sigma_r,
                &mut self.filtered_rod,
            );
        } else {
            // No spatial modulation: F is never read with weight.
            self.filtered_cone.clear();
            self.filtered_cone.resize(frame.pixels.len(), 0.0);
            self.filtered_rod.clear();
            self.filtered_rod.resize(frame.pixels.len(), 0.0);
        }
        // Normalisers: the frame's adapting luminances (the log-averages
        // over its visible pixels), so that over the visible field F/mean
        // averages 1 and the void does not shift the local adaptation.
        let mean_cone = sane_adaptation(ctx.stats.adapting);
        let mean_rod = sane_adaptation(
            ctx.stats
                .scotopic_adapting
                .unwrap_or(ctx.stats.adapting * d65_scotopic_ratio()),
        );
        let pc = PixelConstants {
            offset_cone: (sane_adaptation(ctx.adaptation.cone).log10() - gamma * mean_cone.log10())
                as f32,
            offset_rod: (sane_adaptation(ctx.adaptation.rod).log10() - gamma * mean_rod.log10())
                as f32,
            gamma: gamma as f32,
            log_beta_cone: curve.beta_cone.log10() as f32,
            log_beta_rod: curve.beta_rod.log10() as f32,
            sigma_display: curve.sigma_display as f32,
            inv_white: (1.0 / curve.display_white) as f32,
        };
        let color = ctx.color;
        let w = wf.max(1) * ROWS_PER_TASK;
        out.par_chunks_mut(w)
            .zip(frame.pixels.par_chunks(w))
            .zip(self.filtered_cone.par_chunks(w))
            .zip(self.filtered_rod.par_chunks(w))
            .for_each(|(((dst, src), fc), fr)| {
                for (((d, &c), &fc), &fr) in dst.iter_mut().zip(src).zip(fc).zip(fr) {
                    let y = luminance_f32(c);
                    // Denormal luminances are flushed to black, as the statistics flush them.
                    *d = if (f32::MIN_POSITIVE..=f32::MAX).contains(&y) {
                        let (ld, share) = pc.pixel(y, scotopic_f32(c), fc, fr);
                        receptor_color(c, y, ld, share, 1.0, &color)
                    } else {
                        [0.0; 3]
                    };
                }
            });
    }
}

#[cfg(test)]
mod tests {
    //! Contract: a uniform frame (or locality 0) gives exactly the global
    //! model at the eye's state; the local map compresses large-scale
    //! contrast but not across edges; hostile input stays finite, in [0, 1]
    //! and black; results do not depend on the thread count or on what the
    //! scratch buffers held before.
    use super::*;
    use crate::frame::AdaptationLuminance;
    use crate::test_support::{context, hostile_pixels, map_with};
    use crate::{Pipeline, PipelineOptions};

    fn run(
        op: Ledda,
        w: usize,
        h: usize,
        px: &[[f32; 3]],
        adaptation: Option<AdaptationLuminance>,
    ) -> Vec<[f32; 3]> {
        let mut p = Pipeline::new(Box::new(op), PipelineOptions::default());
        let mut out = vec![[f32::NAN; 3]; px.len()];
        p.run(&Frame::new(w, h, px).unwrap(), adaptation, &mut out);
        out
    }

    fn split_image(w: usize, h: usize, dark: f32, bright: f32) -> Vec<[f32; 3]> {
        (0..w * h)
            .map(|i| {
                if i % w < w / 2 {
                    [dark; 3]
                } else {
                    [bright; 3]
                }
            })
            .collect()
    }

    #[test]
    fn rod_beta_follows_hunts_ratio_at_the_mesopic_middle() {
        assert!((default_rod_beta(BETA_CONE) - 0.5850299813783629).abs() < 1e-9);
        assert!((default_rod_beta(1.0) - 0.10034819577673464).abs() < 1e-9);
    }

    #[test]
    fn mesopic_weight_spans_0_01_to_3_98_cd_m2() {
        assert_eq!(mesopic_weight(-2.5), 0.0);
        assert_eq!(mesopic_weight(-2.0), 0.0);
        assert!((mesopic_weight(MESOPIC_MID_LOG) - 0.5).abs() < 1e-12);
        assert_eq!(mesopic_weight(0.6), 1.0);
        assert_eq!(mesopic_weight(3.0), 1.0);
        let mut last = 0.0;
        for i in 0..=100 {
            let m = mesopic_weight(-2.0 + 2.6 * i as f64 / 100.0);
            assert!(m >= last);
            last = m;
        }
    }

    #[test]
    fn response_is_half_at_sigma() {
        // R = 0.5 where Y = σ_c = β_c·A^α, with the mesopic weight 1.
        let c = LeddaCurve::new(&LeddaParams::default());
        let a: f64 = 100.0;
        let sigma = BETA_CONE * a.powf(ALPHA);
        let want = c.sigma_display / c.display_white; // R = 0.5 → I_d = σ_d
        assert!((c.display_luminance(sigma, 0.0, a, a) - want).abs() < 1e-12);
    }

    #[test]
    fn uniform_image_gives_the_global_adaptation_alone() {
        let curve = LeddaCurve::new(&LeddaParams::default());
        for l in [1e-4f32, 0.05, 1.0, 300.0, 1e5] {
            for colour in [[1.0f32, 1.0, 1.0], [0.8, 0.3, 0.1]] {
                let px = vec![colour.map(|c| c * l); 120 * 90];
                // An eye adapted elsewhere: 3× brighter than the frame.
                let a = AdaptationLuminance {
                    cone: 3.0 * l as f64,
                    rod: 2.0 * l as f64,
                };
                let out = run(Ledda::default(), 120, 90, &px, Some(a));
                let y = eyelight_color::luminance_f32(px[0]) as f64;
                let v = scotopic_f32(px[0]) as f64;
                let want = curve.display_luminance(y, v, a.cone, a.rod);
                for o in &out {
                    let got = eyelight_color::luminance_f32(*o) as f64;
                    assert!(
                        (got - want).abs() < 1e-4 + 1e-4 * want,
                        "L {l}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn locality_zero_is_the_global_model_pixel_by_pixel() {
        let (w, h) = (130, 70);
        let px: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let t = i as f32 * 0.013;
                let l = 10f32.powf(4.0 * (t.sin() + (t * 0.07).cos()) * 0.5);
                [l, l, l]
            })
            .collect();
        let op = Ledda::new(LeddaParams {
            locality: 0.0,
            ..Default::default()
        });
        let a = AdaptationLuminance {
            cone: 2.0,
            rod: 1.5,
        };
        let out = run(op, w, h, &px, Some(a));
        let curve = LeddaCurve::new(&LeddaParams::default());
        for (o, p) in out.iter().zip(&px) {
            let y = eyelight_color::luminance_f32(*p) as f64;
            let want = curve.display_luminance(y, scotopic_f32(*p) as f64, a.cone, a.rod);
            let got = eyelight_color::luminance_f32(*o) as f64;
            assert!(
                (got - want).abs() < 2e-4 + 2e-4 * want,
                "{y}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn local_adaptation_compresses_regions_but_not_across_edges() {
        let (w, h) = (160, 80);
        let px = split_image(w, h, 10.0, 1000.0);
        let local = run(Ledda::default(), w, h, &px, None);
        let global = run(
            Ledda::new(LeddaParams {
                locality: 0.0,
                ..Default::default()
            }),
            w,
            h,
            &px,
            None,
        );
        let at = |img: &[[f32; 3]], x: usize| img[40 * w + x][1];
        // Global: 100:1 on screen (the bright half clips); local: ≈ 100^0.31.
        assert!(at(&global, 120) / at(&global, 20) > 30.0);
        let ratio = at(&local, 120) / at(&local, 20);
        assert!(ratio > 2.0 && ratio < 8.0, "{ratio}");
        assert!(at(&local, 120) < 1.0);
        // The dark pixel next to the edge is adapted like the far one.
        let near = at(&local, w / 2 - 1);
        assert!((near / at(&local, 20) - 1.0).abs() < 0.05, "{near}");
    }

    #[test]
    fn rods_see_no_colour_and_cones_do() {
        let red = |l: f32| vec![[0.8 * l, 0.1 * l, 0.1 * l]; 9];
        let night = run(Ledda::default(), 3, 3, &red(1e-3), None);
        let p = night[4];
        assert!(p[0] > 0.0 && (p[0] - p[1]).abs() < 0.02 * p[0], "{p:?}");
        let day = run(Ledda::default(), 3, 3, &red(200.0), None);
        assert!(day[4][0] > 3.0 * day[4][1], "{:?}", day[4]);
    }

    #[test]
    fn hostile_pixels_and_adaptations_give_finite_display_values() {
        let mut px = hostile_pixels();
        let w = 9;
        px.truncate(px.len() / w * w);
        let h = px.len() / w;
        for local in [0.0, 0.5, 1.0, f64::NAN] {
            let mut op = Ledda::new(LeddaParams {
                locality: local,
                ..Default::default()
            });
            for a in [1e-9, 1e-3, 1.0, 1e4, 1e9, 0.0, f64::NAN, f64::INFINITY] {
                let out = map_with(&mut op, w, h, &px, &context(a, a * 0.843));
                for (o, p) in out.iter().zip(&px) {
                    assert!(
                        o.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
                        "A {a}: {p:?} → {o:?}"
                    );
                }
                assert_eq!(out[0], [0.0; 3], "black stays black");
                assert_eq!(out[5], [0.0; 3], "negative luminance is black");
            }
            // Through the pipeline too (its own statistics of the mess).
            let out = run(op.clone(), w, h, &px, None);
            assert!(out
                .iter()
                .flatten()
                .all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
        }
    }

    #[test]
    fn one_pixel_and_all_black_frames() {
        let out = run(Ledda::default(), 1, 1, &[[5.0, 4.0, 3.0]], None);
        assert!(out[0].iter().all(|v| *v > 0.0 && *v <= 1.0), "{out:?}");
        let out = run(Ledda::default(), 4, 3, &[[0.0; 3]; 12], None);
        assert!(out.iter().all(|p| *p == [0.0; 3]));
        let mut op = Ledda::default();
        let empty: [[f32; 3]; 0] = [];
        op.map(
            &Frame::new(0, 0, &empty).unwrap(),
            &context(1.0, 1.0),
            &mut [],
        );
    }

    #[test]
    fn same_bits_for_one_and_several_threads_and_after_other_frames() {
        let (w, h) = (150, 100);
        let px: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                let l =
                    if x > 70.0 { 500.0 } else { 0.2 } * (1.0 + 0.5 * (x * 0.3 + y * 0.2).sin());
                [l * 0.9, l, l * 1.2]
            })
            .collect();
        let other = split_image(37, 23, 1e-3, 1e3);
        let ctx = context(3.0, 2.0);
        let bits = |v: Vec<[f32; 3]>| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        let pool = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let one = pool(1).install(|| map_with(&mut Ledda::default(), w, h, &px, &ctx));
        let mut reused = Ledda::default();
        let three = pool(3).install(|| {
            map_with(&mut reused, 37, 23, &other, &ctx);
            map_with(&mut reused, w, h, &px, &ctx)
        });
        assert_eq!(bits(one), bits(three));
    }

    #[test]
    fn operator_options_set_ledda_and_pattanaik() {
        let o = crate::OperatorOptions::default()
            .with("beta-rod", "0.3")
            .and_then(|o| o.with("locality", "0.5"))
            .unwrap();
        let p = o.resolve("ledda").unwrap();
        assert_eq!(p.ledda.beta_rod, Some(0.3));
        assert_eq!(p.ledda.locality, 0.5);
        let o = crate::OperatorOptions::default()
            .with("color-slope", "false")
            .unwrap();
        let p = o.resolve("pattanaik").unwrap();
        assert!(!p.pattanaik.color_slope);
        assert_eq!(p.pattanaik.display_adaptation, 25.0);
        assert_eq!(
            crate::OperatorOptions::default().resolve("ledda").unwrap(),
            crate::OperatorParams::default()
        );
    }
}
