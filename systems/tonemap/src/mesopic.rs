//! Rod and cone vision blended across the mesopic range (seed eqs. 15-18).
//!
//! Two Naka-Rushton paths ([`crate::naka_rushton`], the same code):
//! - cones on photopic luminance `Y`, `σ_c = L_a,cone^α·β`, adapted to
//!   `ctx.adaptation.cone`;
//! - rods on scotopic luminance `V_s` ([`eyelight_color::scotopic`]: the
//!   linear form `V_s = −0.702X + 1.039Y + 0.433Z` on CIE XYZ, clamped at 0),
//!   `σ_r = L_a,rod^α·β_rod`, adapted to `ctx.adaptation.rod` (scotopic
//!   units; the frame's scotopic log-average in static use, which is why
//!   [`Mesopic::needs_scotopic`](crate::ToneMapper::needs_scotopic) is true).
//!
//! Mesopic factor, from the photopic adaptation luminance `L_a`
//! (`ctx.adaptation.cone`):
//!
//! `mes = smoothstep(t)`, `t = clamp((log10 L_a + 2)/2.6, 0, 1)`,
//! `smoothstep(t) = t²(3 − 2t)`,
//!
//! 0 (scotopic, rods only) below 0.01 cd/m², 1 (photopic, cones only) above
//! 10^0.6 = 3.98 cd/m².
//!
//! Blend. The responses are blended, `V = mes·V_c + (1 − mes)·V_r`, then
//! shown by the Naka-Rushton display model (`L_d`, [`crate::naka_rushton::Display`]):
//! the signal the eye combines is neural, and one display model keeps the
//! result in [0, 1]. Rods are achromatic, so colour fades with `mes`:
//!
//! `C_d = mes·C_cone + (1 − mes)·L_d·t_rod`,
//!
//! `C_cone = L_d·(C_w/Y)^s` ([`restore_color`], saturation `s` from the
//! colour options) and `t_rod` the rod colour of unit luminance: grey
//! `(1, 1, 1)`, or, with the blue shift, `(1 − b)·grey + b·(1.05, 0.97, 1.27)/Y_rod`
//! (Krawczyk et al. 2005's night tint after Ferwerda 1996, normalised to
//! unit luminance, `Y_rod = 1.00868`); `b` is the blue-shift strength in
//! [0, 1], default 0 (off). The result goes through the colour options'
//! gamut rule, around `L_d`. With `s = 1` and a luminance-keeping gamut rule
//! the display luminance is exactly `L_d`.
//!
//! Choices and provenance:
//! - α, β, n and the display come from the Naka-Rushton parameters (the
//!   `--nr-*` options), shared with that operator.
//! - `β_rod` (default 5.83, the cone value): no published rod value of this
//!   σ form was found. With equal β, a neutral surface evokes nearly the
//!   same response in both paths (scene and adaptation both scale by
//!   `V_s/Y = 0.843` for D65, so `x_rod = 0.843^(1−α)·x_cone = 0.948·x_cone`):
//!   crossing the mesopic range changes colour, not the brightness of greys,
//!   while the scotopic weighting brightens blues and darkens reds (the
//!   Purkinje shift).
//! - A pixel with `Y ≤ 0` (or denormal, or not finite) maps to black even
//!   if its scotopic luminance is positive (an out-of-gamut input), as in
//!   every luminance operator.

use eyelight_color::{luminance::REC709_SCOTOPIC, luminance_f32};

use crate::color::{into_gamut, restore_color, ColorOptions, Gamut};
use crate::curves::map_pixels;
use crate::frame::{Frame, FrameContext};
use crate::lut::LogLut;
use crate::naka_rushton::{Display, NakaRushtonParams, Response, V_MAX};
use crate::params::{check_positive, positive_or, InvalidParameter};
use crate::ToneMapper;

/// The scotopic tint of Krawczyk et al. 2005 (after Ferwerda et al. 1996),
/// linear Rec.709, not normalised.
pub const ROD_TINT: [f64; 3] = [1.05, 0.97, 1.27];

/// Parameters of [`Mesopic`] (its cone path and display: [`NakaRushtonParams`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MesopicParams {
    /// Mesopic rods' β of σ_rod = L_a,rod^α·β_rod, scotopic cd/m² (> 0; default: the cone value).
    pub rod_beta: f64,
    /// Mesopic blue shift of rod vision toward (1.05, 0.97, 1.27), strength in [0, 1] (0: off, grey rods).
    pub blue_shift: f64,
}

impl MesopicParams {
    /// Every parameter inside its range (`rod_beta` finite and > 0,
    /// `blue_shift` in [0, 1]), or the first that is not.
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        check_positive("mesopic", "rod_beta", self.rod_beta)?;
        if !(0.0..=1.0).contains(&self.blue_shift) {
            return Err(InvalidParameter {
                operator: "mesopic",
                name: "blue_shift",
                value: self.blue_shift.to_string(),
                range: "a number in [0, 1]",
            });
        }
        Ok(())
    }
}

impl Default for MesopicParams {
    fn default() -> Self {
        MesopicParams {
            rod_beta: 5.83,
            blue_shift: 0.0,
        }
    }
}

/// `mes` of a photopic adaptation luminance (cd/m²), [`eyelight_eye::mesopic`].
pub use eyelight_eye::mesopic::mesopic_factor;

/// The mesopic mix of one pixel at display luminance `ld`: the cones'
/// colour `cc` weighted by the mesopic factor `mes`, plus the rods'
/// achromatic response `gray` (already weighted by `1 − mes`) in the rod
/// tint, brought into gamut at `ld`; grey `ld` when the colour overflowed
/// (a hugely out-of-gamut input). Shared by `mesopic` and `photographic`.
#[inline]
pub(crate) fn mix_rods(
    cc: [f32; 3],
    gray: f32,
    mes: f32,
    tint: [f32; 3],
    ld: f32,
    gamut: Gamut,
) -> [f32; 3] {
    let mixed = [
        mes * cc[0] + gray * tint[0],
        mes * cc[1] + gray * tint[1],
        mes * cc[2] + gray * tint[2],
    ];
    if mixed.iter().all(|v| v.is_finite()) {
        into_gamut(mixed, ld, gamut)
    } else {
        [ld; 3]
    }
}

/// The rod colour of unit luminance for a blue-shift strength `b` in [0, 1].
pub fn rod_tint(b: f64) -> [f64; 3] {
    let b = if b.is_nan() { 0.0 } else { b.clamp(0.0, 1.0) };
    let y = eyelight_color::luminance(ROD_TINT);
    ROD_TINT.map(|c| 1.0 + b * (c / y - 1.0))
}

/// The rod-cone operator (module doc). By default `map` runs the per-pixel
/// math from per-frame lookup tables (`Tables`: within 1e-4 of display
/// luminance, tested); `exact = true` evaluates the three `powf` per pixel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesopic {
    pub params: MesopicParams,
    /// Cone path and display (shared with the Naka-Rushton operator).
    pub naka_rushton: NakaRushtonParams,
    /// Evaluate the three `powf` per pixel instead of from the tables.
    pub exact: bool,
    tables: Tables,
}

/// The per-frame tables of [`Mesopic`]: its per-pixel math factorises into
/// 1D functions, `L_d = D(u)`, `u = V/(1 − V)`, `V = C(Y) + R(V_s)`, with
/// `C = mes·V_c` over the frame's `[min_positive, max]` photopic
/// luminance, `R = (1 − mes)·V_r` over `[min_positive/256, max·`
/// [`SCOTOPIC_PER_PHOTOPIC_MAX`]`]` scotopic luminance (every non-negative
/// RGB colour has `V_s ≤ 4.99·Y`; darker `V_s`, where `R` is 0 to f32
/// precision anyway, take the exact path) and the display power law
/// `D(u) = (L_d,mean/L_d,max)·u^(1/m)` over `D ∈ [2^−32, 2]`.
/// Error ([`crate::lut`]): `C` and `R` within 2e-6, `D` within 3.9e-6
/// relative, the response error amplified by `dL_d/dV ≤ 7`: ≤ 3e-5 of
/// display luminance; measured on real and hostile frames against 1e-4.
#[derive(Clone, Debug, Default, PartialEq)]
struct Tables {
    cone: LogLut,
    rod: LogLut,
    display: LogLut,
}

/// The largest `V_s/Y` of a non-negative Rec.709 colour (blue: 0.36/0.072 =
/// 4.99), rounded up; the top of the rod table's range.
pub const SCOTOPIC_PER_PHOTOPIC_MAX: f64 = 5.0;

/// One frame's constants of [`Mesopic`], f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MesopicFrame {
    pub cone: Response,
    pub rod: Response,
    pub display: Display,
    pub mes: f64,
    pub tint: [f64; 3],
}

impl Mesopic {
    pub fn new(params: MesopicParams, naka_rushton: NakaRushtonParams) -> Mesopic {
        Mesopic {
            params,
            naka_rushton,
            ..Default::default()
        }
    }

    /// The constants of a frame seen at `ctx`'s adaptation.
    pub fn frame(&self, ctx: &FrameContext) -> MesopicFrame {
        let p = self.naka_rushton.sanitized();
        let floor = ctx.stats.delta.max(f64::MIN_POSITIVE);
        let rod_beta = positive_or(self.params.rod_beta, p.beta);
        MesopicFrame {
            cone: Response::new(ctx.adaptation.cone, p.alpha, p.beta, p.n, floor),
            rod: Response::new(ctx.adaptation.rod, p.alpha, rod_beta, p.n, floor),
            display: Display::new(&p),
            mes: mesopic_factor(ctx.adaptation.cone),
            tint: rod_tint(self.params.blue_shift),
        }
    }
}

impl ToneMapper for Mesopic {
    fn name(&self) -> &'static str {
        "mesopic"
    }

    fn needs_scotopic(&self) -> bool {
        true
    }

    fn map(&mut self, frame: &Frame, ctx: &FrameContext, out: &mut [[f32; 3]]) {
        let f = self.frame(ctx);
        let cone = f.cone.to_f32();
        let rod = f.rod.to_f32();
        let display = f.display.to_f32();
        let mes = f.mes as f32;
        let rod_w = (1.0 - f.mes) as f32;
        let tint = f.tint.map(|c| c as f32);
        let ws = REC709_SCOTOPIC.map(|w| w as f32);
        let gamut = ctx.color.gamut;
        let cone_opts = ColorOptions {
            saturation: ctx.color.saturation,
            gamut: Gamut::None,
        };
        let finish = |c: [f32; 3], y: f32, ld: f32| -> [f32; 3] {
            let ld = ld.min(1.0);
            if ld.is_nan() || ld <= 0.0 {
                return [0.0; 3];
            }
            let cc = restore_color(c, y, ld, &cone_opts);
            mix_rods(cc, ld * rod_w, mes, tint, ld, gamut)
        };
        let scotopic = |c: [f32; 3]| (ws[0] * c[0] + ws[1] * c[1] + ws[2] * c[2]).max(0.0);
        let valid = |y: f32| (f32::MIN_POSITIVE..=f32::MAX).contains(&y);
        if self.exact {
            map_pixels(frame, out, |c| {
                let y = luminance_f32(c);
                if !valid(y) {
                    return [0.0; 3];
                }
                let v = mes * cone.eval(y) + rod_w * rod.eval(scotopic(c));
                finish(c, y, display.eval(v))
            });
            return;
        }
        let (lo, hi) = (ctx.stats.min_positive, ctx.stats.max);
        let t = &mut self.tables;
        t.cone.build(lo, hi, |y| f.mes * f.cone.eval(y));
        t.rod
            .build(lo / 256.0, hi * SCOTOPIC_PER_PHOTOPIC_MAX, |v| {
                (1.0 - f.mes) * f.rod.eval(v)
            });
        // D(u) = a·u^(1/m) ∈ [2^−32, 2] ⇔ u ∈ [(2^−32/a)^m, (2/a)^m].
        let (a, inv_m) = (f.display.mean_over_max, f.display.inv_m);
        t.display.build(
            (2f64.powi(-32) / a).powf(1.0 / inv_m),
            (2.0 / a).powf(1.0 / inv_m),
            |u| a * u.powf(inv_m),
        );
        let t = &self.tables;
        map_pixels(frame, out, |c| {
            let y = luminance_f32(c);
            if !valid(y) {
                return [0.0; 3];
            }
            let vs = scotopic(c);
            let v =
                t.cone.eval(y, |y| mes * cone.eval(y)) + t.rod.eval(vs, |v| rod_w * rod.eval(v));
            let v = v.clamp(0.0, V_MAX);
            let u = v / (1.0 - v);
            let ld = t
                .display
                .eval(u, |u| display.mean_over_max * u.powf(display.inv_m));
            finish(c, y, ld)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{AdaptationLuminance, FrameStats};
    use crate::naka_rushton::NakaRushton;

    fn ctx(cone: f64, rod: f64, color: ColorOptions) -> FrameContext {
        let s = eyelight_image::luminance_stats(&[[cone as f32; 3]], Default::default());
        FrameContext {
            stats: FrameStats::from_luminance(&s),
            adaptation: AdaptationLuminance { cone, rod },
            color,
        }
    }

    fn run(op: &mut dyn ToneMapper, px: &[[f32; 3]], c: &FrameContext) -> Vec<[f32; 3]> {
        let mut out = vec![[f32::NAN; 3]; px.len()];
        op.map(&Frame::new(px.len(), 1, px).unwrap(), c, &mut out);
        out
    }

    #[test]
    fn mesopic_factor_runs_from_0_at_001_to_1_at_398_cd_m2() {
        assert_eq!(mesopic_factor(0.01), 0.0);
        assert_eq!(mesopic_factor(1e-5), 0.0);
        assert!((mesopic_factor(10f64.powf(0.6)) - 1.0).abs() < 1e-12);
        assert_eq!(mesopic_factor(1e4), 1.0);
        // Midpoint of the log range: t = 1/2, smoothstep 1/2.
        assert!((mesopic_factor(10f64.powf(-0.7)) - 0.5).abs() < 1e-12);
        // t = 0.25: 0.0625·2.5 = 0.15625.
        assert!((mesopic_factor(10f64.powf(-2.0 + 0.65)) - 0.15625).abs() < 1e-12);
        assert_eq!(mesopic_factor(f64::NAN), 0.0);
        assert_eq!(mesopic_factor(0.0), 0.0);
        assert_eq!(mesopic_factor(f64::INFINITY), 1.0);
        let mut prev = 0.0;
        for i in 0..=400 {
            let m = mesopic_factor(10f64.powf(-3.0 + i as f64 * 0.01));
            assert!(m >= prev);
            prev = m;
        }
    }

    #[test]
    fn rod_tint_has_unit_luminance_and_the_published_ratios() {
        assert_eq!(rod_tint(0.0), [1.0; 3]);
        let t = rod_tint(1.0);
        assert!((eyelight_color::luminance(t) - 1.0).abs() < 1e-12);
        assert!((t[0] / t[2] - 1.05 / 1.27).abs() < 1e-12);
        assert!((t[1] / t[2] - 0.97 / 1.27).abs() < 1e-12);
        assert_eq!(rod_tint(f64::NAN), [1.0; 3]);
    }

    #[test]
    fn photopic_adaptation_gives_the_naka_rushton_operator() {
        let px = [
            [80.0, 60.0, 20.0],
            [5.0, 9.0, 30.0],
            [500.0, 500.0, 500.0],
            [0.0; 3],
        ];
        for color in [
            ColorOptions::default(),
            ColorOptions {
                saturation: 0.6,
                gamut: Gamut::Clip,
            },
        ] {
            let c = ctx(50.0, 42.0, color);
            let a = run(&mut Mesopic::default(), &px, &c);
            let b = run(&mut NakaRushton::default(), &px, &c);
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                assert!((x - y).abs() < 2e-5, "{a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn scotopic_vision_is_grey_and_brighter_for_blue_than_for_red() {
        let c = ctx(1e-3, 1e-3, ColorOptions::default());
        let px = [[0.0, 0.0, 2e-3], [2e-3, 0.0, 0.0], [1e-3, 1e-3, 1e-3]];
        let out = run(&mut Mesopic::default(), &px, &c);
        for o in &out {
            assert_eq!(o[0], o[1]);
            assert_eq!(o[1], o[2]);
        }
        // Pure red has no scotopic luminance (clamped at 0): black to rods.
        assert_eq!(out[1], [0.0; 3]);
        assert!(out[0][0] > 0.0);
    }

    #[test]
    fn blue_shift_tints_night_vision_and_keeps_its_luminance() {
        let c = ctx(1e-3, 1e-3, ColorOptions::default());
        let px = [[1e-3; 3]];
        let grey = run(&mut Mesopic::default(), &px, &c)[0];
        let mut shifted = Mesopic::default();
        shifted.params.blue_shift = 1.0;
        let blue = run(&mut shifted, &px, &c)[0];
        assert!(blue[2] > blue[0] && blue[0] > blue[1], "{blue:?}");
        let l = eyelight_color::luminance_f32(blue);
        assert!((l - grey[0]).abs() < 1e-6, "{l} vs {grey:?}");
    }

    #[test]
    fn mesopic_display_luminance_is_the_blended_response_shown() {
        // In the middle of the range, with s = 1 and desaturation, the
        // output luminance is L_d of V = mes·V_c + (1 − mes)·V_r.
        let la = 10f64.powf(-0.7);
        let c = ctx(la, 0.9 * la, ColorOptions::default());
        let op = Mesopic::default();
        let f = op.frame(&c);
        assert!((f.mes - 0.5).abs() < 1e-12);
        let px = [[0.3f32, 0.2, 0.1]];
        let y = eyelight_color::luminance([0.3, 0.2, 0.1]);
        let vs = eyelight_color::scotopic([0.3, 0.2, 0.1]);
        let v = f.mes * f.cone.eval(y) + (1.0 - f.mes) * f.rod.eval(vs);
        let want = f.display.eval(v);
        let out = run(&mut op.clone(), &px, &c)[0];
        let got = eyelight_color::luminance_f32(out) as f64;
        assert!(
            (got - want).abs() < 1e-5 * want.max(1e-3),
            "{got} vs {want}"
        );
    }

    #[test]
    fn mesopic_asks_for_scotopic_statistics() {
        assert!(Mesopic::default().needs_scotopic());
    }
}
