//! Any scenario written as RON reads back equal (proptest over generated
//! scenarios: tracks of every kind, switches, cuts, stage settings), so the
//! format loses nothing — in particular no nanosecond of any time.

use std::path::Path;

use eyelight_scene::scenario::*;
use eyelight_scene::LightColor;
use proptest::prelude::*;

fn secs() -> impl Strategy<Value = Seconds> {
    prop_oneof![0u64..=MAX_TIME_NS, 0u64..=60_000_000_000].prop_map(Seconds)
}

fn interp() -> impl Strategy<Value = Interp> {
    prop_oneof![
        Just(Interp::Step),
        Just(Interp::Linear),
        Just(Interp::Smooth),
        Just(Interp::Spline)
    ]
}

fn sorted_times(n: usize) -> impl Strategy<Value = Vec<Seconds>> {
    prop::collection::vec(secs(), 0..n).prop_map(|mut v| {
        v.sort();
        v
    })
}

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![-1e3f64..1e3, Just(0.0), Just(1.5)]
}

fn vec3_keys() -> impl Strategy<Value = Keys<[f64; 3]>> {
    sorted_times(5)
        .prop_flat_map(|ts| {
            let n = ts.len();
            (
                Just(ts),
                prop::collection::vec(([num(), num(), num()], interp()), n),
            )
        })
        .prop_map(|(ts, vs)| {
            Keys::new(
                ts.into_iter()
                    .zip(vs)
                    .map(|(t, (value, interp))| Key { t, value, interp })
                    .collect(),
            )
            .unwrap()
        })
}

fn plain_interp() -> impl Strategy<Value = Interp> {
    prop_oneof![
        Just(Interp::Step),
        Just(Interp::Linear),
        Just(Interp::Smooth)
    ]
}

fn light_track() -> impl Strategy<Value = LightTrack> {
    let dimmer = sorted_times(4).prop_flat_map(|ts| {
        let n = ts.len();
        (
            Just(ts),
            prop::collection::vec((0.0f64..100.0, plain_interp()), n),
        )
    });
    let color = sorted_times(4).prop_flat_map(|ts| {
        let n = ts.len();
        let c = prop_oneof![
            (1667.0f64..25000.0).prop_map(LightColor::Kelvin),
            (0.01f64..1.0, 0.01f64..1.0, 0.01f64..1.0)
                .prop_map(|(r, g, b)| LightColor::Rgb(r, g, b)),
        ];
        (Just(ts), prop::collection::vec((c, plain_interp()), n))
    });
    let events = sorted_times(4).prop_flat_map(|ts| {
        let n = ts.len();
        (Just(ts), prop::collection::vec(any::<bool>(), n))
    });
    (
        "[a-z_]{1,8}",
        any::<bool>(),
        events,
        dimmer,
        color,
        vec3_keys(),
    )
        .prop_map(
            |(light, on, (et, eo), (dt, dv), (ct, cv), position)| LightTrack {
                light,
                on,
                events: Switches::new(
                    et.into_iter()
                        .zip(eo)
                        .map(|(t, on)| if on { Switch::On(t) } else { Switch::Off(t) })
                        .collect(),
                )
                .unwrap(),
                dimmer: Dimmer::try_from(
                    Keys::new(
                        dt.into_iter()
                            .zip(dv)
                            .map(|(t, (value, interp))| Key { t, value, interp })
                            .collect(),
                    )
                    .unwrap(),
                )
                .unwrap(),
                color: Keys::new(
                    ct.into_iter()
                        .zip(cv)
                        .map(|(t, (value, interp))| Key { t, value, interp })
                        .collect(),
                )
                .unwrap(),
                position,
                direction: Keys::default(),
            },
        )
}

fn camera() -> impl Strategy<Value = CameraPath> {
    let keys = sorted_times(5).prop_flat_map(|ts| {
        let n = ts.len();
        (
            Just(ts),
            any::<bool>(),
            prop::collection::vec(([num(), num(), num()], num(), -89.0f64..89.0, interp()), n),
        )
    });
    (0usize..3, prop::option::of(1.0f64..170.0), keys).prop_map(
        |(scene_camera, fov_y_deg, (ts, look, vs))| {
            let keys = ts
                .into_iter()
                .zip(vs)
                .map(|(t, (position, yaw, pitch, interp))| CameraKey {
                    t,
                    position,
                    aim: if look {
                        Aim::LookAt([position[0] + 1.0, position[1], position[2] - 2.0])
                    } else {
                        Aim::YawPitch(yaw, pitch)
                    },
                    interp,
                })
                .collect();
            CameraPath {
                scene_camera,
                fov_y_deg,
                keys: CameraKeys::new(keys).unwrap(),
            }
        },
    )
}

fn stages() -> impl Strategy<Value = Stages> {
    (
        0..ADAPTATION_MODELS.len(),
        0..TONEMAP_OPERATORS.len(),
        (
            prop::option::of(0..ESTIMATORS.len()),
            any::<bool>(),
            0..WHITE_BALANCE_ORDERS.len(),
        ),
        -20.0f64..20.0,
        (
            any::<bool>(),
            1u32..=8,
            (2u32..=64).prop_map(|h| 2 * h),
            0u32..=64,
            any::<bool>(),
            any::<bool>(),
            16u32..=1024,
        ),
        prop::sample::select(vec![1u32, 2, 4, 8]),
    )
        .prop_map(
            |(
                m,
                o,
                (e, mask_emitters, order),
                ev,
                (gi, cascades, grid, iterations, occlusion, dampening, rsm_size),
                downsample,
            )| {
                // Without an LPV its shape keeps the defaults (a setting
                // nothing reads is refused).
                let d = RendererSettings::default();
                let pick = |v: u32, default: u32| if gi { v } else { default };
                let flag = |v: bool, default: bool| if gi { v } else { default };
                Stages {
                    renderer: RendererSettings {
                        gi: if gi { Gi::Lpv } else { Gi::Off },
                        cascades: pick(cascades, d.cascades),
                        grid: pick(grid, d.grid),
                        iterations: pick(iterations, d.iterations),
                        occlusion: flag(occlusion, d.occlusion),
                        dampening: flag(dampening, d.dampening),
                        rsm_size: pick(rsm_size, d.rsm_size),
                        lpv_budget: None,
                    },
                    adaptation: AdaptationSettings {
                        model: ModelName::new(ADAPTATION_MODELS[m]).unwrap(),
                    },
                    tonemap: TonemapSettings {
                        operator: OperatorName::new(TONEMAP_OPERATORS[o]).unwrap(),
                        exposure_ev: ev,
                    },
                    white_balance: WhiteBalanceSettings {
                        estimator: e.map(|i| EstimatorName::new(ESTIMATORS[i]).unwrap()),
                        mask_emitters,
                        downsample,
                        order: OrderName::new(WHITE_BALANCE_ORDERS[order]).unwrap(),
                    },
                }
            },
        )
}

fn scenario() -> impl Strategy<Value = Scenario> {
    (
        "[a-z/._]{1,20}",
        "[ -~]{0,40}",
        1_000_000u64..=600_000_000_000,
        prop_oneof![Just(DEFAULT_STEP_NS), 1_000_000u64..=100_000_000],
        (1u32..=4096, 1u32..=4096),
        camera(),
        sorted_times(4),
        prop::collection::vec(light_track(), 0..3),
        prop::collection::vec(("[a-z]{1,6}", vec3_keys(), vec3_keys()), 0..3),
        stages(),
    )
        .prop_map(
            |(
                scene,
                description,
                duration,
                step,
                (w, h),
                camera,
                cuts,
                lights,
                objects,
                stages,
            )| Scenario {
                scene: scene.into(),
                description,
                duration: Seconds(duration),
                step_ns: StepNs::try_from(step).unwrap(),
                resolution: Resolution::try_from((w, h)).unwrap(),
                camera,
                cuts: Cuts::new(cuts).unwrap(),
                // One track per light and per object: names made unique.
                lights: lights
                    .into_iter()
                    .enumerate()
                    .map(|(i, t)| LightTrack {
                        light: format!("{i}{}", t.light),
                        ..t
                    })
                    .collect(),
                objects: objects
                    .into_iter()
                    .enumerate()
                    .map(|(i, (object, translation, rotation))| ObjectTrack {
                        object: format!("{i}{object}"),
                        translation,
                        rotation,
                    })
                    .collect(),
                stages,
                changes: Vec::new(),
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn scenarios_round_trip_through_ron(s in scenario()) {
        let text = s.to_ron();
        let back = Scenario::parse(&text, Path::new("gen.ron"))
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back, s);
    }
}

#[test]
fn a_committed_scenario_round_trips() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/atrium.ron");
    let s = Scenario::load(&path).unwrap();
    assert_eq!(Scenario::parse(&s.to_ron(), &path).unwrap(), s);
}
