//! Contract: the display curves (hable, aces in both fits, agx, pbr-neutral),
//! naka-rushton and mesopic turn any frame into finite display values in
//! [0, 1], keep black black and map NaN/±∞ pixels to black, give the same
//! bits for any thread count, are monotone in scene luminance and move
//! little when a parameter moves little.
//!
//! Why: these operators run on every frame of a walkthrough, driven by an
//! adaptation state that sweeps many decades; a NaN, a non-monotone step or
//! a jump in a parameter shows as flicker or a broken image. The hard cases
//! are all black, invalid pixels, 1×1, a constant image, 1e-6 to 1e8
//! cd/m², a few pixels ×1e20.

use eyelight_hdr::{luminance_stats, StatsOptions};
use eyelight_tonemap::curves::{AcesFit, HableConstants};
use eyelight_tonemap::*;
use proptest::prelude::*;

/// Every operator of this file, with its default parameters (and the ACES
/// variant).
fn operators() -> Vec<Box<dyn ToneMapper>> {
    let p = OperatorParams::default();
    let mut v: Vec<Box<dyn ToneMapper>> = ["hable", "aces", "agx", "pbr-neutral"]
        .iter()
        .chain(&["naka-rushton", "mesopic"])
        .map(|n| build(n, &p).unwrap())
        .collect();
    v.push(Box::new(Aces::new(AcesParams {
        fit: AcesFit::Narkowicz,
        ..Default::default()
    })));
    v
}

/// How far AgX may fall on the grey axis. Its published inset's rows sum
/// to 1 only within 1.4e-4 (Wrensch 2023's constants), so the three
/// channels of a grey reach the encoding's upper clamp at inputs up to
/// 1.4e-4 apart, and between them the outset's negative off-diagonal
/// terms lower the red output: the published operator itself, in f64,
/// dips by 3.48e-6 there ([`published_agx_dips_at_the_upper_clamp`]).
/// The f32 operator is allowed that plus the 1e-6 of the others.
const AGX_GREY_DIP: f32 = 4.5e-6;

/// AgX in f64 from the published constants (inset, log2 encoding over
/// `agx_ev_range`, the sigmoid polynomial, the inverse inset, the 2.2
/// power) for a grey of linear value `x`.
fn published_agx_grey(x: f64) -> [f64; 3] {
    let (lo, hi) = eyelight_tonemap::curves::agx_ev_range();
    let inset = eyelight_tonemap::curves::AGX_INSET;
    let outset = inset.inverse().unwrap();
    let p = |e: f64| {
        eyelight_tonemap::curves::AGX_POLYNOMIAL
            .iter()
            .rev()
            .fold(0.0, |acc, &k| acc * e + k)
    };
    let v = inset.apply([x; 3]);
    let s = v.map(|c| p((c.log2().clamp(lo, hi) - lo) / (hi - lo)));
    outset.apply(s).map(|c| c.max(0.0).powf(2.2))
}

/// The published AgX is not monotone on the grey axis by a few 1e-6 at its
/// upper clamp (see [`AGX_GREY_DIP`]): the largest fall of each channel
/// over 2·10⁵ log-spaced greys within 0.01 EV of the clamp.
#[test]
fn published_agx_dips_at_the_upper_clamp() {
    let (_, hi) = eyelight_tonemap::curves::agx_ev_range();
    let mut best = [f64::NEG_INFINITY; 3];
    let mut dip = [0.0f64; 3];
    let n = 200_000;
    for i in 0..=n {
        let x = (hi - 0.01 + 0.02 * i as f64 / n as f64).exp2();
        let y = published_agx_grey(x);
        for k in 0..3 {
            best[k] = best[k].max(y[k]);
            dip[k] = dip[k].max(best[k] - y[k]);
        }
    }
    assert!(dip[0] > 3.0e-6 && dip[0] < 3.6e-6, "red dip {dip:?}");
    assert!(
        dip[1] < 2e-7 && dip[2] < 2e-7,
        "green and blue dips {dip:?}"
    );
    assert!((dip[0] as f32) + 1e-6 <= AGX_GREY_DIP);
}

/// A context for `px` from its own statistics (`static_adaptation`),
/// with the scotopic log-average computed as the pipeline would.
fn context(px: &[[f32; 3]]) -> FrameContext {
    let s = luminance_stats(px, StatsOptions::default());
    let mut stats = FrameStats::from_luminance(&s);
    let (sum, n) = px
        .iter()
        .map(|p| eyelight_color::scotopic(p.map(f64::from)))
        .filter(|v| v.is_finite())
        .fold((0.0, 0u32), |(s, n), v| (s + (stats.delta + v).ln(), n + 1));
    stats.scotopic_log_average = Some(if n == 0 {
        stats.delta
    } else {
        (sum / n as f64).exp()
    });
    let adaptation = static_adaptation(&stats);
    FrameContext {
        stats,
        adaptation,
        color: ColorOptions::default(),
    }
}

fn context_at(cone: f64) -> FrameContext {
    let s = luminance_stats(&[[cone as f32; 3]], StatsOptions::default());
    FrameContext {
        stats: FrameStats::from_luminance(&s),
        adaptation: AdaptationLuminance {
            cone,
            rod: 0.843 * cone,
        },
        color: ColorOptions::default(),
    }
}

fn map(
    op: &mut dyn ToneMapper,
    w: usize,
    h: usize,
    px: &[[f32; 3]],
    c: &FrameContext,
) -> Vec<[f32; 3]> {
    let mut out = vec![[f32::NAN; 3]; px.len()];
    op.map(&Frame::new(w, h, px).unwrap(), c, &mut out);
    out
}

fn ramp(n: usize, lo: f32, hi: f32) -> Vec<[f32; 3]> {
    (0..n)
        .map(|i| {
            let t = i as f32 / (n.max(2) - 1) as f32;
            let v = 10f32.powf(lo + (hi - lo) * t);
            [v, 0.6 * v, 0.3 * v]
        })
        .collect()
}

/// (case, width, height, pixels).
fn hard_inputs() -> Vec<(&'static str, usize, usize, Vec<[f32; 3]>)> {
    let mut suns = ramp(40 * 30, -1.0, 3.0);
    for p in suns.iter_mut().step_by(97) {
        *p = p.map(|v| v * 1e20);
    }
    let mut specials = ramp(24 * 24, -6.0, 8.0);
    let odd = [
        [f32::NAN, 1.0, 1.0],
        [1.0, f32::INFINITY, 1.0],
        [1.0, 1.0, f32::NEG_INFINITY],
        [f32::INFINITY; 3],
        [-1.0, -2.0, -3.0],
        [-0.5, 3.0, 3.0],
        [4.0, -10.0, 0.1],
        [1e-40, 1e-41, 1e-39],
        [0.0, 0.0, 0.0],
        [f32::MAX; 3],
        [f32::MAX, 0.0, 0.0],
        [1e-38, 0.0, 5.0],
    ];
    for (i, o) in odd.iter().enumerate() {
        specials[i * 41] = *o;
    }
    vec![
        ("all black", 8, 8, vec![[0.0; 3]; 64]),
        ("1×1", 1, 1, vec![[3.0, 2.0, 1.0]]),
        ("1×1 black", 1, 1, vec![[0.0; 3]]),
        ("constant", 10, 5, vec![[0.18; 3]; 50]),
        ("1e-6 to 1e8", 100, 10, ramp(1000, -6.0, 8.0)),
        ("suns ×1e20", 40, 30, suns),
        ("specials", 24, 24, specials),
        (
            "only invalid",
            2,
            1,
            vec![[f32::NAN; 3], [f32::NEG_INFINITY; 3]],
        ),
        (
            "denormals",
            3,
            1,
            vec![[1e-40; 3], [1e-45, 0.0, 0.0], [0.0; 3]],
        ),
        ("night", 30, 30, ramp(900, -6.0, -2.0)),
    ]
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn check_display(name: &str, case: &str, px: &[[f32; 3]], out: &[[f32; 3]]) {
    for (i, (s, d)) in px.iter().zip(out).enumerate() {
        assert!(
            d.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{name} on {case}: pixel {i} {s:?} → {d:?}"
        );
        if *s == [0.0; 3] {
            assert_eq!(*d, [0.0; 3], "{name} on {case}: black must stay black");
        }
        if s.iter().any(|v| !v.is_finite()) {
            assert_eq!(*d, [0.0; 3], "{name} on {case}: {s:?} must map to black");
        }
    }
}

#[test]
fn hard_inputs_give_finite_display_values_and_black_stays_black() {
    for mut op in operators() {
        for (case, w, h, px) in hard_inputs() {
            let name = op.name();
            let out = map(op.as_mut(), w, h, &px, &context(&px));
            check_display(name, case, &px, &out);
            // And at extreme adaptation states a walkthrough may feed.
            for la in [1e-9, 1e-3, 1.0, 1e6, 1e12] {
                let out = map(op.as_mut(), w, h, &px, &context_at(la));
                check_display(name, case, &px, &out);
            }
        }
    }
}

#[test]
fn hard_inputs_through_the_pipeline_with_and_without_calibration() {
    let p = OperatorParams::default();
    for name in [
        "hable",
        "aces",
        "agx",
        "pbr-neutral",
        "naka-rushton",
        "mesopic",
    ] {
        for calibrate in [
            Calibrate::Off,
            Calibrate::LogAverage(100.0),
            Calibrate::LogAverage(0.05),
        ] {
            let mut pipe = Pipeline::new(
                build(name, &p).unwrap(),
                PipelineOptions {
                    calibrate,
                    ..Default::default()
                },
            );
            for (case, w, h, px) in hard_inputs() {
                let mut out = vec![[f32::NAN; 3]; px.len()];
                let ctx = pipe.run(&Frame::new(w, h, &px).unwrap(), None, &mut out);
                check_display(name, case, &px, &out);
                assert_eq!(
                    ctx.stats.scotopic_log_average.is_some(),
                    name == "mesopic",
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn the_same_bits_for_any_thread_count() {
    let (_, w, h, px) = hard_inputs().swap_remove(6);
    let c = context(&px);
    for mut op in operators() {
        let one = in_pool(1, || map(op.as_mut(), w, h, &px, &c));
        let three = in_pool(3, || map(op.as_mut(), w, h, &px, &c));
        let same = one
            .iter()
            .flatten()
            .zip(three.iter().flatten())
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{}", op.name());
    }
}

#[test]
fn a_constant_image_maps_to_one_constant_colour() {
    let px = vec![[0.4f32, 0.3, 0.2]; 12];
    for mut op in operators() {
        let out = map(op.as_mut(), 4, 3, &px, &context(&px));
        assert!(out.iter().all(|o| *o == out[0]), "{}", op.name());
        assert!(
            out[0].iter().all(|&v| v > 0.0),
            "{}: {:?}",
            op.name(),
            out[0]
        );
    }
}

#[test]
fn hable_gdc_constants_also_reach_white_at_w() {
    let mut op = Hable::new(HableParams {
        constants: HableConstants::Gdc,
        ..Default::default()
    });
    // Scene value whose biased exposed value is W: W·L_a/(key·bias).
    let la = 40.0;
    let v = (11.2 * la / (0.18 * 2.0)) as f32;
    let out = map(&mut op, 1, 1, &[[v; 3]], &context_at(la));
    assert!(out[0].iter().all(|&c| (c - 1.0).abs() < 1e-6), "{out:?}");
}

/// Operators with one continuous parameter set from `t` (a relative
/// perturbation factor, 1 = default), for the continuity property.
fn perturbed(which: usize, t: f64) -> Box<dyn ToneMapper> {
    let nr = NakaRushtonParams::default();
    match which {
        0 => Box::new(Hable::new(HableParams {
            key: 0.18 * t,
            ..Default::default()
        })),
        1 => Box::new(Hable::new(HableParams {
            exposure_bias: 2.0 * t,
            ..Default::default()
        })),
        2 => Box::new(Hable::new(HableParams {
            white: 11.2 * t,
            ..Default::default()
        })),
        3 => Box::new(Aces::new(AcesParams {
            key: 0.18 * t,
            ..Default::default()
        })),
        4 => Box::new(Aces::new(AcesParams {
            key: 0.18 * t,
            fit: AcesFit::Narkowicz,
        })),
        5 => Box::new(Agx::new(AgxParams { key: 0.18 * t })),
        6 => Box::new(PbrNeutral::new(PbrNeutralParams { key: 0.18 * t })),
        7 => Box::new(NakaRushton::new(NakaRushtonParams {
            alpha: nr.alpha * t,
            ..nr
        })),
        8 => Box::new(NakaRushton::new(NakaRushtonParams {
            beta: nr.beta * t,
            ..nr
        })),
        9 => Box::new(NakaRushton::new(NakaRushtonParams { n: nr.n * t, ..nr })),
        10 => Box::new(NakaRushton::new(NakaRushtonParams {
            display_max: 100.0 * t,
            ..nr
        })),
        11 => Box::new(NakaRushton::new(NakaRushtonParams {
            display_mean: 25.0 * t,
            ..nr
        })),
        12 => Box::new(NakaRushton::new(NakaRushtonParams {
            display_m: 0.73 * t,
            ..nr
        })),
        13 => Box::new(Mesopic::new(
            MesopicParams {
                rod_beta: 5.83 * t,
                ..Default::default()
            },
            nr,
        )),
        14 => Box::new(Mesopic::new(
            MesopicParams {
                blue_shift: (0.5 * t).min(1.0),
                ..Default::default()
            },
            nr,
        )),
        15 => Box::new(Mesopic::new(
            MesopicParams::default(),
            NakaRushtonParams {
                beta: nr.beta * t,
                ..nr
            },
        )),
        _ => Box::new(Mesopic::new(
            MesopicParams::default(),
            NakaRushtonParams { n: nr.n * t, ..nr },
        )),
    }
}
const PERTURBED: usize = 17;

fn log_value() -> impl Strategy<Value = f64> {
    (-6.0f64..8.0).prop_map(|e| 10f64.powf(e))
}

fn colour() -> impl Strategy<Value = [f32; 3]> {
    (0.05f32..1.0, 0.05f32..1.0, 0.05f32..1.0).prop_map(|(r, g, b)| [r, g, b])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Greys: every channel is non-decreasing in scene luminance, for every
    /// operator, at any adaptation.
    #[test]
    fn every_operator_is_monotone_on_the_grey_axis(
        la in log_value(), lo in log_value(), f in 1.0f64..100.0
    ) {
        let hi = lo * f;
        let c = context_at(la);
        for mut op in operators() {
            let out = map(op.as_mut(), 2, 1, &[[lo as f32; 3], [hi as f32; 3]], &c);
            let slack = if op.name() == "agx" { AGX_GREY_DIP } else { 1e-6 };
            for k in 0..3 {
                prop_assert!(out[0][k] <= out[1][k] + slack,
                    "{}: {lo} → {:?}, {hi} → {:?}", op.name(), out[0], out[1]);
            }
        }
    }

    /// Coloured pixels scaled up: per-channel curves stay monotone in every
    /// channel; luminance operators in display luminance.
    #[test]
    fn curves_and_luminance_operators_are_monotone_for_colours(
        la in log_value(), c in colour(), lo in log_value(), f in 1.0f64..100.0
    ) {
        let ctx = context_at(la);
        let a = c.map(|v| v * lo as f32);
        let b = c.map(|v| v * (lo * f) as f32);
        let per_channel: [Box<dyn ToneMapper>; 2] = [
            Box::new(Hable::default()),
            Box::new(Aces::new(AcesParams { fit: AcesFit::Narkowicz, ..Default::default() })),
        ];
        for mut op in per_channel {
            let out = map(op.as_mut(), 2, 1, &[a, b], &ctx);
            for k in 0..3 {
                prop_assert!(out[0][k] <= out[1][k] + 1e-6, "{}: {out:?}", op.name());
            }
        }
        let luminance: [Box<dyn ToneMapper>; 2] =
            [Box::new(NakaRushton::default()), Box::new(Mesopic::default())];
        for mut op in luminance {
            let out = map(op.as_mut(), 2, 1, &[a, b], &ctx);
            let (ya, yb) = (eyelight_color::luminance_f32(out[0]), eyelight_color::luminance_f32(out[1]));
            prop_assert!(ya <= yb + 1e-6, "{}: {out:?}", op.name());
        }
    }

    /// A relative change of 1e-5 in any parameter, or in the adaptation
    /// luminance, moves no output channel by more than 1e-3.
    #[test]
    fn a_small_parameter_change_gives_a_small_output_change(
        which in 0..PERTURBED, la in log_value(), c in colour(), s in log_value(),
        sign in prop::bool::ANY,
    ) {
        let t = if sign { 1.0 + 1e-5 } else { 1.0 - 1e-5 };
        let px = [c.map(|v| v * s as f32)];
        let ctx = context_at(la);
        let a = map(perturbed(which, 1.0).as_mut(), 1, 1, &px, &ctx)[0];
        let b = map(perturbed(which, t).as_mut(), 1, 1, &px, &ctx)[0];
        let ctx2 = context_at(la * t);
        let d = map(perturbed(which, 1.0).as_mut(), 1, 1, &px, &ctx2)[0];
        for k in 0..3 {
            prop_assert!((a[k] - b[k]).abs() < 1e-3, "param {which}: {a:?} vs {b:?}");
            prop_assert!((a[k] - d[k]).abs() < 1e-3, "adaptation {which}: {a:?} vs {d:?}");
        }
    }
}

/// The operator options: defaults equal to the `Default` impls documented
/// in the code, each shared flag setting its operator's own parameter, and
/// invalid values refused.
#[test]
fn operator_options_set_the_documented_parameters() {
    use eyelight_tonemap::OperatorOptions;
    assert_eq!(
        OperatorOptions::default().resolve("hable").unwrap(),
        OperatorParams::default()
    );
    let with = |pairs: &[(&str, &str)]| {
        pairs.iter().fold(OperatorOptions::default(), |o, (f, v)| {
            o.with(f, v).unwrap()
        })
    };
    let p = with(&[("white", "4"), ("constants", "gdc")])
        .resolve("hable")
        .unwrap();
    assert_eq!(p.hable.white, 4.0);
    assert_eq!(p.hable.constants, HableConstants::Gdc);
    let p = with(&[("fit", "narkowicz")]).resolve("aces").unwrap();
    assert_eq!(p.aces.fit, AcesFit::Narkowicz);
    let key = with(&[("key", "0.1")]);
    assert_eq!(key.resolve("agx").unwrap().agx.key, 0.1);
    assert_eq!(key.resolve("pbr-neutral").unwrap().pbr_neutral.key, 0.1);
    let p = with(&[("exponent", "1"), ("display-white", "250")])
        .resolve("naka-rushton")
        .unwrap();
    assert_eq!((p.naka_rushton.n, p.naka_rushton.display_max), (1.0, 250.0));
    let p = with(&[("blue-shift", "0.5"), ("beta-rod", "2")])
        .resolve("mesopic")
        .unwrap();
    assert_eq!((p.mesopic.blue_shift, p.mesopic.rod_beta), (0.5, 2.0));
    for (flag, bad, op) in [
        ("beta", "0", "naka-rushton"),
        ("white", "inf", "hable"),
        ("blue-shift", "1.5", "mesopic"),
        ("fit", "filmic", "aces"),
    ] {
        assert!(with(&[(flag, bad)]).resolve(op).is_err(), "--{flag} {bad}");
    }
}
