//! The display model of a walkthrough: the photographic curve of Reinhard
//! et al. 2002 driven by the eye's temporal adaptation state, with the key
//! of adaptation of Krawczyk, Myszkowski & Seidel 2005 and a mesopic blend
//! of cone and rod vision (rods achromatic).
//!
//! Per pixel, with `L_a,c` and `L_a,r` the cone and rod adaptation
//! luminances (`ctx.adaptation`: a temporal model's state in a walkthrough,
//! the frame's adapting luminances for a still image):
//!
//! - key of adaptation (Krawczyk et al. 2005, "Perceptual effects in
//!   real-time tone mapping", SCCG, after their lightness-perception
//!   operator): `a = 1.03 − 2/(2 + log10(L_a,c + 1))` — 0.03 at 10⁻³ cd/m²,
//!   0.10 at 0.4, 0.53 at 100, 0.65 at 2·10³ cd/m²: a dim scene adapted to
//!   still looks dim, a bright one bright, and the grey the eye is adapted
//!   to always lands on the curve's shoulder-free part;
//! - cones on photopic `Y`, rods on scotopic `V` ([`eyelight_color::scotopic`]),
//!   each scaled by its own adaptation, `x_c = a·Y/L_a,c`,
//!   `x_r = a·V/L_a,r`, and shown by Reinhard's curve
//!   `R(x) = x·(1 + x/x_w²)/(1 + x)` (`x_w = ∞`: `x/(1 + x)`), clamped to 1;
//! - mesopic blend `mes` of the adaptation ([`crate::mesopic::mesopic_factor`]:
//!   0 below 0.01 cd/m², 1 above 3.98 cd/m²): display luminance
//!   `L_d = mes·R(x_c) + (1 − mes)·R(x_r)`; colour
//!   `C_d = mes·R(x_c)·(C/Y)^s + (1 − mes)·R(x_r)·t_rod` with `t_rod` the
//!   rod tint of [`crate::mesopic::rod_tint`] (grey by default): colour
//!   fades as the rods take over. The colour options' gamut rule applies
//!   around `L_d`.
//!
//! Because the scale follows the adaptation, a scene the eye has adapted to
//! keeps its detail: with `x_w = ∞` a surface clips (8-bit code 255 in
//! sRGB, `R ≥ 0.99555`) only above `x = 223`, i.e. `223/a` times the
//! adaptation luminance (8.4 EV above it in daylight, `a = 0.65`), and turns
//! black (code 0, `R < 1.52·10⁻⁴`) only below `1.52·10⁻⁴/a` times it (12 EV
//! below in daylight, 7.6 EV at 10⁻³ cd/m²); a transient shows — a frame 10⁴ times
//! brighter than the state is white, one 10⁴ times darker is black — until
//! the state follows. (Naka-Rushton with the display observer, by
//! contrast, saturates a surface at `k` times the adaptation when
//! `k ≥ (L_d,max/L_d,mean)^(m/n)·β·I_A^(α−1)`, i.e. a factor of 2.2 at
//! 2·10³ cd/m²: docs/display.md.)
//!
//! Choices: the key formula and the rod tint are Krawczyk's; the blend of
//! the two receptor outputs (not of the two luminances) and its weight are
//! those of [`crate::mesopic::Mesopic`]. A pixel with `Y ≤ 0` (or denormal,
//! or not finite) maps to black.

use eyelight_color::{luminance::REC709_SCOTOPIC, luminance_f32};

use crate::color::{restore_color, ColorOptions, Gamut};
use crate::curves::map_pixels;
use crate::frame::{Frame, FrameContext};
use crate::mesopic::{mesopic_factor, mix_rods, rod_tint};
use crate::params::InvalidParameter;
use crate::ToneMapper;

/// Parameters of [`Photographic`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhotographicParams {
    /// A fixed key `a` (> 0) instead of the key of adaptation (`None`, the
    /// default: [`key_of_adaptation`]).
    pub key: Option<f64>,
    /// Reinhard's `x_w`, the scaled luminance shown as white (> 0; default
    /// ∞: nothing burns out before the curve's asymptote).
    pub white: f64,
    /// Blue shift of rod vision, strength in [0, 1] (0: grey rods), as
    /// [`crate::mesopic::MesopicParams::blue_shift`].
    pub blue_shift: f64,
}

impl Default for PhotographicParams {
    fn default() -> Self {
        PhotographicParams {
            key: None,
            white: f64::INFINITY,
            blue_shift: 0.0,
        }
    }
}

impl PhotographicParams {
    /// Every parameter inside its range, or the first that is not.
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        let bad = |name: &'static str, value: f64, range: &'static str| InvalidParameter {
            operator: "photographic",
            name,
            value: value.to_string(),
            range,
        };
        if let Some(k) = self.key {
            if !(k.is_finite() && k > 0.0) {
                return Err(bad("key", k, "a finite number > 0"));
            }
        }
        if self.white.is_nan() || self.white <= 0.0 {
            return Err(bad("white", self.white, "a number > 0 or inf"));
        }
        if !(0.0..=1.0).contains(&self.blue_shift) {
            return Err(bad("blue_shift", self.blue_shift, "a number in [0, 1]"));
        }
        Ok(())
    }
}

/// Krawczyk et al. 2005's key of adaptation,
/// `a = 1.03 − 2/(2 + log10(L_a + 1))`, for an adaptation luminance in
/// cd/m² (a value that is not finite and ≥ 0 is taken as 0, giving 0.03).
pub fn key_of_adaptation(la: f64) -> f64 {
    let la = if la.is_finite() && la >= 0.0 { la } else { 0.0 };
    1.03 - 2.0 / (2.0 + (la + 1.0).log10())
}

/// The operator (module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Photographic {
    pub params: PhotographicParams,
}

/// One frame's constants, f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotographicFrame {
    /// The key `a`.
    pub key: f64,
    /// `a/L_a,c` and `a/L_a,r`.
    pub cone_scale: f64,
    pub rod_scale: f64,
    /// `1/x_w²` (0 for `x_w = ∞`).
    pub inv_white2: f64,
    /// The mesopic weight of the cones.
    pub mes: f64,
    pub tint: [f64; 3],
}

/// Reinhard's curve `x·(1 + x·iw2)/(1 + x)`, clamped to [0, 1]; 1 for an
/// `x` too large for the formula in f32.
#[inline]
pub fn curve(x: f32, inv_white2: f32) -> f32 {
    if x.is_nan() {
        return 0.0;
    }
    if x >= 1e18 {
        return 1.0;
    }
    (x * (1.0 + x * inv_white2) / (1.0 + x)).clamp(0.0, 1.0)
}

impl Photographic {
    pub fn new(params: PhotographicParams) -> Photographic {
        Photographic { params }
    }

    /// The constants of a frame seen at `ctx`'s adaptation.
    pub fn frame(&self, ctx: &FrameContext) -> PhotographicFrame {
        let floor = ctx.stats.delta.max(f64::MIN_POSITIVE);
        let sane = |l: f64| if l.is_finite() && l > 0.0 { l } else { floor };
        let (lc, lr) = (sane(ctx.adaptation.cone), sane(ctx.adaptation.rod));
        let key = match self.params.key {
            Some(k) if k.is_finite() && k > 0.0 => k,
            _ => key_of_adaptation(lc),
        };
        let w = self.params.white;
        PhotographicFrame {
            key,
            cone_scale: key / lc,
            rod_scale: key / lr,
            inv_white2: if w > 0.0 && w.is_finite() {
                1.0 / (w * w)
            } else {
                0.0
            },
            mes: mesopic_factor(lc),
            tint: rod_tint(self.params.blue_shift),
        }
    }
}

impl ToneMapper for Photographic {
    fn name(&self) -> &'static str {
        "photographic"
    }

    fn needs_scotopic(&self) -> bool {
        true
    }

    fn map(&mut self, frame: &Frame, ctx: &FrameContext, out: &mut [[f32; 3]]) {
        let f = self.frame(ctx);
        let (cs, rs) = (f.cone_scale as f32, f.rod_scale as f32);
        let iw2 = f.inv_white2 as f32;
        let mes = f.mes as f32;
        let rod_w = (1.0 - f.mes) as f32;
        let tint = f.tint.map(|c| c as f32);
        let ws = REC709_SCOTOPIC.map(|w| w as f32);
        let gamut = ctx.color.gamut;
        let cone_opts = ColorOptions {
            saturation: ctx.color.saturation,
            gamut: Gamut::None,
        };
        map_pixels(frame, out, |c| {
            let y = luminance_f32(c);
            if !(f32::MIN_POSITIVE..=f32::MAX).contains(&y) {
                return [0.0; 3];
            }
            let vs = (ws[0] * c[0] + ws[1] * c[1] + ws[2] * c[2]).max(0.0);
            let fc = curve(cs * y, iw2);
            let fr = if rod_w > 0.0 {
                curve(rs * vs, iw2)
            } else {
                0.0
            };
            let ld = (mes * fc + rod_w * fr).min(1.0);
            if ld.is_nan() || ld <= 0.0 {
                return [0.0; 3];
            }
            let cc = if mes > 0.0 && fc > 0.0 {
                restore_color(c, y, fc, &cone_opts)
            } else {
                [0.0; 3]
            };
            mix_rods(cc, fr * rod_w, mes, tint, ld, gamut)
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::naka_rushton::NakaRushton;
    use crate::test_support::{context, hostile_pixels};

    fn run(op: &mut dyn ToneMapper, px: &[[f32; 3]], cone: f64, rod: f64) -> Vec<[f32; 3]> {
        let ctx = context(cone, rod);
        let mut out = vec![[f32::NAN; 3]; px.len()];
        op.map(&Frame::new(px.len(), 1, px).unwrap(), &ctx, &mut out);
        out
    }

    /// sRGB code of a linear value (IEC 61966-2-1).
    fn code(v: f32) -> u8 {
        eyelight_color::transfer::quantize_u8(eyelight_color::transfer::srgb_encode_fast(v))
    }

    #[test]
    fn the_key_of_adaptation_is_krawczyks() {
        // a = 1.03 − 2/(2 + log10(L + 1)), by hand.
        assert!((key_of_adaptation(0.0) - 0.03).abs() < 1e-12);
        assert!((key_of_adaptation(99.0) - (1.03 - 0.5)).abs() < 1e-12);
        assert!((key_of_adaptation(9999.0) - (1.03 - 2.0 / 6.0)).abs() < 1e-12);
        assert_eq!(key_of_adaptation(f64::NAN), key_of_adaptation(0.0));
    }

    #[test]
    fn an_adapted_grey_shows_at_key_over_one_plus_key_at_every_level() {
        // D65 grey at the adaptation luminance, rods adapted to its
        // scotopic luminance: x_c = x_r = a, so L_d = a/(1 + a) whatever
        // the mesopic weight.
        let mut op = Photographic::default();
        for la in [1e-3, 0.4, 100.0, 2.1e3, 3e4] {
            let rod = la * eyelight_eye::d65_scotopic_ratio();
            let out = run(&mut op, &[[la as f32; 3]], la, rod);
            let a = key_of_adaptation(la);
            let want = a / (1.0 + a);
            for ch in out[0] {
                assert!(
                    (ch as f64 - want).abs() < 2e-5,
                    "{la}: {:?} vs {want}",
                    out[0]
                );
            }
        }
    }

    #[test]
    fn once_adapted_to_daylight_four_times_the_state_keeps_texture_where_naka_rushton_clips() {
        // Adapted to 2.1·10³ cd/m² (the courtyard's cone state): surfaces
        // from 1/8 to 8 times the state (sunlit walls are about 4 times).
        let la = 2.1e3;
        let rod = la * eyelight_eye::d65_scotopic_ratio();
        let px: Vec<[f32; 3]> = [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|k| [(k * la) as f32; 3])
            .collect();
        let out = run(&mut Photographic::default(), &px, la, rod);
        let codes: Vec<u8> = out.iter().map(|p| code(p[1])).collect();
        for w in codes.windows(2) {
            assert!(w[1] > w[0] + 5, "no detail: {codes:?}");
        }
        assert!(*codes.last().unwrap() < 254, "{codes:?}");
        // Naka-Rushton with the display observer at the same state clips
        // everything from 4 times the state (docs/display.md: a surface at
        // k·I_A saturates for k ≥ 4·5.83·I_A^−0.31 = 2.2 here).
        let nr = run(&mut NakaRushton::default(), &px, la, rod);
        let nr_codes: Vec<u8> = nr.iter().map(|p| code(p[1])).collect();
        assert!(nr_codes[5..].iter().all(|&c| c == 255), "{nr_codes:?}");
    }

    #[test]
    fn transients_show_glare_when_dark_adapted_and_black_after_the_light_goes_out() {
        let mut op = Photographic::default();
        let r = eyelight_eye::d65_scotopic_ratio();
        // The corridor's eye (0.4 cd/m²) looks at a 9·10³ cd/m² wall: white.
        let glare = run(&mut op, &[[9e3; 3]], 0.4, 0.4 * r);
        assert!(glare[0].iter().all(|&c| code(c) == 255), "{:?}", glare[0]);
        // Adapted to a lamp-lit room (30 cd/m²), the lamp goes out and the
        // room is at 0.003 cd/m²: black at first ...
        let dark = run(&mut op, &[[3e-3; 3]], 30.0, 30.0 * r);
        assert!(dark[0].iter().all(|&c| code(c) <= 1), "{:?}", dark[0]);
        // ... and once the eye has followed, visible again (grey, rods).
        let seen = run(&mut op, &[[3e-3; 3]], 3e-3, 3e-3 * r);
        assert!(seen[0].iter().all(|&c| code(c) >= 30), "{:?}", seen[0]);
    }

    #[test]
    fn rods_are_achromatic_and_cones_keep_colour() {
        let red = [[0.8f32, 0.1, 0.1]];
        let y = luminance_f32(red[0]) as f64;
        let v = eyelight_color::scotopic([0.8, 0.1, 0.1]);
        let mut op = Photographic::default();
        // Scotopic (mes = 0): grey.
        let night = run(
            &mut op,
            &[[red[0][0] * 1e-3, red[0][1] * 1e-3, red[0][2] * 1e-3]],
            1e-3 * y,
            1e-3 * v,
        );
        let n = night[0];
        assert!(
            n[0] > 0.0 && (n[0] - n[1]).abs() < 1e-6 && (n[1] - n[2]).abs() < 1e-6,
            "{n:?}"
        );
        // Photopic: the red stays red.
        let day = run(&mut op, &red, y * 100.0, v * 100.0);
        assert!(day[0][0] > 2.0 * day[0][1], "{:?}", day[0]);
    }

    #[test]
    fn hostile_pixels_map_into_the_display_range() {
        let px = hostile_pixels();
        for (cone, rod) in [(1e-3, 1e-3), (1.0, 0.8), (1e4, 8e3), (f64::NAN, 0.0)] {
            let out = run(&mut Photographic::default(), &px, cone, rod);
            for p in &out {
                assert!(
                    p.iter().all(|c| c.is_finite() && (0.0..=1.0).contains(c)),
                    "{p:?}"
                );
            }
        }
    }

    #[test]
    fn parameters_outside_their_range_are_refused() {
        let bad = [
            PhotographicParams {
                key: Some(0.0),
                ..Default::default()
            },
            PhotographicParams {
                white: 0.0,
                ..Default::default()
            },
            PhotographicParams {
                blue_shift: 1.5,
                ..Default::default()
            },
        ];
        for p in bad {
            assert!(p.validate().is_err(), "{p:?}");
        }
        assert!(PhotographicParams::default().validate().is_ok());
    }
}
