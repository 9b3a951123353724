//! The rules against hand-computed cases: the exponential model's
//! closed form `ln A ← ln G + (ln A − ln G)·exp(−dt/τ)` (τ = 0.5 s
//! brightening, 2 s darkening, `eyelight_adapt::exponential`), and whites
//! of the CIE tables (D65 0.3127, 0.3290; A 0.44758, 0.40745).

use super::*;
use eyelight_color::white;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

fn eye() -> Observer {
    Observer::new(
        Some(ModelKind::Exponential),
        Some(TemporalParams::default()),
    )
}

/// An estimate of `xy` that did not fall back.
fn estimate(xy: eyelight_color::Xy) -> Estimate {
    Estimate::from_xy(xy).unwrap()
}

/// The estimator's fallback for a black frame (the white is D65).
fn fallback() -> Estimate {
    let e = Estimate::from_rgb([0.0; 3], 0, 16);
    assert!(e.fallback.is_some());
    e
}

#[test]
fn the_first_tick_starts_adapted_to_the_stimulus_whatever_dt_and_cut_say() {
    for tick in [Tick::step(10.0), Tick::step(0.0), Tick::cut()] {
        let mut o = eye();
        assert!(o.adaptation().is_none(), "no state before the first tick");
        let a = o.adapt(&Stimulus::uniform(100.0), tick).unwrap();
        let ad = a.adaptation();
        assert!(close(ad.cone, 100.0, 1e-12), "{tick:?}: cone {}", ad.cone);
        // Rods: the scotopic stimulus of D65 white, 0.843·L (Stimulus::uniform).
        let rod = 100.0 * eyelight_adapt::d65_scotopic_ratio();
        assert!(close(ad.rod, rod, 1e-12), "{tick:?}: rod {}", ad.rod);
    }
}

#[test]
fn a_step_follows_the_models_closed_form() {
    let mut o = eye();
    o.adapt(&Stimulus::uniform(100.0), Tick::step(1.0 / 60.0));
    // Brightening 100 → 10⁴ cd/m² over one τ = 0.5 s:
    // A = 10⁴ · (100/10⁴)^(1/e) = 10^(4 − 2/e).
    let cone = o
        .adapt(&Stimulus::uniform(1e4), Tick::step(0.5))
        .unwrap()
        .adaptation()
        .cone;
    let want = 10f64.powf(4.0 - 2.0 / std::f64::consts::E);
    assert!(close(cone, want, 1e-9), "{cone} against {want}");
    // Darkening from there to 1 cd/m² over one τ = 2 s: A = 1 · want^(1/e).
    let cone = o
        .adapt(&Stimulus::uniform(1.0), Tick::step(2.0))
        .unwrap()
        .adaptation()
        .cone;
    let want = want.powf(1.0 / std::f64::consts::E);
    assert!(close(cone, want, 1e-9), "{cone} against {want}");
}

#[test]
fn a_cut_snaps_to_the_new_stimulus() {
    let mut o = eye();
    o.adapt(&Stimulus::uniform(1e4), Tick::step(0.1));
    let cone = o
        .adapt(&Stimulus::uniform(0.01), Tick { dt: 0.1, cut: true })
        .unwrap()
        .adaptation()
        .cone;
    assert!(close(cone, 0.01, 1e-12), "{cone}");
    // Without the cut the same tick moves only a little of the way
    // (darkening, τ = 2 s: 0.01 · 10⁶^exp(−0.05) ≈ 5.2·10³ cd/m²).
    let mut o = eye();
    o.adapt(&Stimulus::uniform(1e4), Tick::step(0.1));
    let cone = o
        .adapt(&Stimulus::uniform(0.01), Tick::step(0.1))
        .unwrap()
        .adaptation()
        .cone;
    let want = 0.01 * 1e6f64.powf((-0.05f64).exp());
    assert!(close(cone, want, 1e-9), "{cone} against {want}");
}

#[test]
fn the_first_white_is_the_estimate_or_d65_when_the_estimator_fell_back() {
    let mut o = eye();
    let w = o.balance(&estimate(white::A), Tick::step(1.0)).unwrap();
    let xy = w.white();
    assert!(
        (xy.x - 0.44758).abs() < 1e-9 && (xy.y - 0.40745).abs() < 1e-9,
        "{xy:?}"
    );
    let mut o = eye();
    let xy = o.balance(&fallback(), Tick::step(1.0)).unwrap().white();
    assert!(
        (xy.x - 0.3127).abs() < 1e-9 && (xy.y - 0.3290).abs() < 1e-9,
        "{xy:?}"
    );
}

#[test]
fn a_cut_resets_the_white_and_a_fallback_holds_it() {
    let mut o = eye();
    o.balance(&estimate(white::A), Tick::step(0.0));
    // A cut to D65: the white snaps there (no slew limit at a cut).
    let xy = o
        .balance(&estimate(white::D65), Tick::cut())
        .unwrap()
        .white();
    assert!(
        (xy.x - 0.3127).abs() < 1e-9 && (xy.y - 0.3290).abs() < 1e-9,
        "{xy:?}"
    );
    // A cut or a step on a fallback estimate keeps the adapted white.
    let mut o = eye();
    o.balance(&estimate(white::A), Tick::step(0.0));
    for tick in [Tick::cut(), Tick::step(1.0)] {
        let xy = o.balance(&fallback(), tick).unwrap().white();
        assert!((xy.x - 0.44758).abs() < 1e-9, "{tick:?}: {xy:?}");
    }
    // Without a cut, one 1/60 s step towards D65 moves at most the slew
    // limit, 0.1 per second of xy: 1/600.
    let mut o = eye();
    o.balance(&estimate(white::A), Tick::step(0.0));
    let xy = o
        .balance(&estimate(white::D65), Tick::step(1.0 / 60.0))
        .unwrap()
        .white();
    let moved = ((xy.x - 0.44758).powi(2) + (xy.y - 0.40745).powi(2)).sqrt();
    assert!(moved > 0.0 && moved <= 1.0 / 600.0 + 1e-12, "{moved}");
}

#[test]
fn a_step_without_a_slew_limit_and_a_zero_half_life_lands_on_the_estimate() {
    // gain = 1 − exp(−dt·ln2/h) → 1 as h → 0: the fast component is the
    // estimate, and with all the weight on it so is the white.
    let p = TemporalParams {
        fast_share: 1.0,
        fast_half_life: 0.0,
        max_rate: f64::INFINITY,
        ..TemporalParams::default()
    };
    let mut o = Observer::new(None, Some(p));
    o.balance(&estimate(white::D65), Tick::step(0.0));
    let xy = o
        .balance(&estimate(white::A), Tick::step(0.01))
        .unwrap()
        .white();
    assert!(
        (xy.x - 0.44758).abs() < 1e-9 && (xy.y - 0.40745).abs() < 1e-9,
        "{xy:?}"
    );
    // dt = 0 changes nothing.
    let xy = o
        .balance(&estimate(white::D65), Tick::step(0.0))
        .unwrap()
        .white();
    assert!((xy.x - 0.44758).abs() < 1e-9, "{xy:?}");
}

#[test]
fn without_a_model_or_a_white_balance_there_is_no_state() {
    let mut o = Observer::new(None, None);
    assert!(o.adapt(&Stimulus::uniform(10.0), Tick::step(0.1)).is_none());
    assert!(o.balance(&estimate(white::A), Tick::step(0.1)).is_none());
    assert!(o.state_bits().is_empty());
    let mut px = [[0.5f32, 0.25, 0.125]];
    assert!(!o.correct_to_d65(&mut px));
    assert_eq!(px, [[0.5, 0.25, 0.125]], "no correction before a white");
}

#[test]
fn the_display_step_takes_the_adapted_white_to_neutral() {
    // Adapted to illuminant A, the white of A (linear Rec.709 at Y = 1)
    // is shown as D65 white, R = G = B = 1 (complete von Kries adaptation).
    let mut o = eye();
    o.balance(&estimate(white::A), Tick::step(0.0));
    let rgb = estimate(white::A).rgb;
    let mut px = [rgb.map(|v| v as f32)];
    assert!(o.correct_to_d65(&mut px));
    for c in px[0] {
        assert!((c - 1.0).abs() < 1e-4, "{:?}", px[0]);
    }
}

#[test]
fn the_display_step_refuses_a_frame_that_is_not_its_size() {
    let o = eye();
    let mut p = Pipeline::new(
        eyelight_tonemap::build("reinhard", &Default::default()).unwrap(),
        Default::default(),
    );
    let mut px = vec![[1.0f32; 3]; 6];
    let mut out = vec![[0.0f32; 3]; 6];
    assert!(o.display(&mut p, (4, 2), &mut px, None, &mut out).is_none());
    assert!(o
        .display(&mut p, (3, 2), &mut px, None, &mut out[..5])
        .is_none());
    assert_eq!(out, vec![[0.0f32; 3]; 6], "nothing written");
    assert!(o.display(&mut p, (3, 2), &mut px, None, &mut out).is_some());
}

#[test]
fn the_digest_bits_are_the_models_then_the_whites() {
    let mut o = eye();
    o.adapt(&Stimulus::uniform(100.0), Tick::step(0.0));
    o.balance(&estimate(white::A), Tick::step(0.0));
    let bits = o.state_bits();
    // The exponential state is (ln A_c, ln A_r); the white's is 8 floats.
    assert_eq!(bits.len(), 2 + 8);
    assert!(close(f64::from_bits(bits[0]), 100f64.ln(), 1e-12));
}
