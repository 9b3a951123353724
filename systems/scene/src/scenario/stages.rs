//! The settings of every stage after the scene: renderer (LPV), adaptation,
//! tone mapping, white balance. Read by the engine; named by the CLI names
//! of the existing commands (`eyelight adapt --model`, `eyelight tonemap
//! --op`, `eyelight balance --estimator`), and checked against the lists
//! below, the one place this crate keeps them (a test pins them to the
//! lists of `eyelight-adapt`, `eyelight-tonemap` and
//! `eyelight-whitebalance`).

use std::fmt;

use serde::{Deserialize, Serialize};

/// Adaptation models (`eyelight adapt --model`).
pub const ADAPTATION_MODELS: &[&str] = &["exponential", "krawczyk", "pattanaik", "ledda", "engine"];
/// Tone-mapping operators (`eyelight tonemap --op`).
pub const TONEMAP_OPERATORS: &[&str] = &[
    "reinhard",
    "reinhard-local",
    "durand",
    "naka-rushton",
    "mesopic",
    "photographic",
    "pattanaik",
    "ledda",
    "hable",
    "aces",
    "agx",
    "pbr-neutral",
];
/// Image-space illuminant estimators (`eyelight balance --estimator`).
pub const WHITE_BALANCE_ESTIMATORS: &[&str] = &[
    "grey-world",
    "white-patch",
    "shades-of-grey",
    "general-grey-world",
    "grey-edge",
    "grey-edge-2",
];
/// Illuminant estimators from the renderer's own evidence (white balance in
/// the 3D context): the irradiance at the eye over the hemisphere it faces
/// from the LPV (`eye-lpv`) or a cube map rendered at the eye (`eye-cube`),
/// after Gruson, Ribardière & Cozot (Pacific Graphics 2013), and the
/// irradiance before albedo over the visible lit surfaces
/// (`surface-irradiance`), after Wilkie & Weidlich (EGSR 2009).
pub const RENDER_ESTIMATORS: &[&str] = &["eye-lpv", "eye-cube", "surface-irradiance"];
/// Every estimator a scenario may name: [`WHITE_BALANCE_ESTIMATORS`], then
/// [`RENDER_ESTIMATORS`].
pub const ESTIMATORS: &[&str] = &[
    "grey-world",
    "white-patch",
    "shades-of-grey",
    "general-grey-world",
    "grey-edge",
    "grey-edge-2",
    "eye-lpv",
    "eye-cube",
    "surface-irradiance",
];
/// The orders of white balance and luminance measurement: `balance-then-tonemap`
/// (the adaptation stimulus from the frame as rendered, the white balance
/// applied before the operator) and `integrated` (the illuminant estimated,
/// the frame chromatically adapted, and the luminance that the temporal
/// adaptation and the operator see measured on the adapted frame).
pub const WHITE_BALANCE_ORDERS: &[&str] = &["balance-then-tonemap", "integrated"];

macro_rules! name_type {
    ($(#[$doc:meta])* $name:ident, $list:ident, $what:literal, $default:literal) => {
        $(#[$doc])*
        #[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(try_from = "String", into = "String")]
        pub struct $name(String);

        impl $name {
            /// The name, if it is one of the list.
            pub fn new(name: &str) -> Result<$name, String> {
                if $list.contains(&name) {
                    Ok($name(name.to_string()))
                } else {
                    Err(format!(
                        concat!($what, ": unknown name '{}' (known: {})"),
                        super::shown(name),
                        $list.join(", ")
                    ))
                }
            }

            pub fn as_str(&self) -> &str {
                &self.0
            }
        }

        impl Default for $name {
            fn default() -> $name {
                $name($default.to_string())
            }
        }

        impl TryFrom<String> for $name {
            type Error = String;
            fn try_from(s: String) -> Result<$name, String> {
                $name::new(&s)
            }
        }

        impl From<$name> for String {
            fn from(n: $name) -> String {
                n.0
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(&self.0)
            }
        }
    };
}

name_type!(
    /// An adaptation model's name; default `ledda` (the model whose dark
    /// adaptation keeps the classic landmarks: cone plateau, rod-cone
    /// break, 30-40 min to full adaptation).
    ModelName, ADAPTATION_MODELS, "model", "ledda"
);
name_type!(
    /// A tone-mapping operator's name; default `naka-rushton` (a receptor
    /// response that reads the adaptation state).
    OperatorName, TONEMAP_OPERATORS, "operator", "naka-rushton"
);
name_type!(
    /// An illuminant estimator's name, one of [`ESTIMATORS`]; default
    /// `shades-of-grey` (as `eyelight balance`).
    EstimatorName, ESTIMATORS, "estimator", "shades-of-grey"
);
name_type!(
    /// The order of white balance and luminance measurement, one of
    /// [`WHITE_BALANCE_ORDERS`]; default `balance-then-tonemap`.
    OrderName, WHITE_BALANCE_ORDERS, "order", "balance-then-tonemap"
);

impl EstimatorName {
    /// Whether the estimator reads the renderer's evidence
    /// ([`RENDER_ESTIMATORS`]) rather than the frame's pixels.
    pub fn is_render_based(&self) -> bool {
        RENDER_ESTIMATORS.contains(&self.as_str())
    }
}

impl OrderName {
    /// Whether the order is `integrated`.
    pub fn is_integrated(&self) -> bool {
        self.as_str() == "integrated"
    }
}

/// Global illumination of the renderer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Gi {
    /// Direct light only.
    Off,
    /// Direct light plus cascaded light propagation volumes (Kaplanyan &
    /// Dachsbacher 2010).
    #[default]
    Lpv,
    /// The cheapest LPV configuration (or `Off`) on the scene's measured
    /// speed-against-error front within an error budget (`lpv_budget`);
    /// `cascades`, `grid`, `iterations`, `occlusion` and `dampening` are
    /// then replaced by the chosen configuration's. The engine resolves it
    /// before rendering (the root crate's `lpv_auto` module).
    Auto,
}

/// Renderer and LPV settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RendererSettings {
    /// Global illumination; default `Lpv`.
    pub gi: Gi,
    /// Number of LPV cascades, 1-8; default 3.
    pub cascades: u32,
    /// Cells per cascade side, even, 4-128; default 32 (32³ cells per cascade).
    pub grid: u32,
    /// Propagation iterations per cascade, 0-64; default 8.
    pub iterations: u32,
    /// Occlusion by the geometry volume during propagation; default on.
    pub occlusion: bool,
    /// Dampening of light bleeding through thin geometry; default on.
    pub dampening: bool,
    /// Reflective-shadow-map side per light view, texels, 16-1024; default 64.
    pub rsm_size: u32,
    /// With `gi: Auto`: the share of the error reduction the most accurate
    /// measured configuration achieves over `gi: Off` that the choice may
    /// give up, 0..=1; `None` (the default) is the engine's default, 0.1
    /// (the root crate's `lpv_auto` module gives the rule). Only with `Auto`.
    pub lpv_budget: Option<f64>,
}

impl Default for RendererSettings {
    fn default() -> RendererSettings {
        RendererSettings {
            gi: Gi::Lpv,
            cascades: 3,
            grid: 32,
            iterations: 8,
            occlusion: true,
            dampening: true,
            rsm_size: 64,
            lpv_budget: None,
        }
    }
}

impl RendererSettings {
    /// The out-of-range setting, as `(field, message)`.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let range = |field: &'static str, v: u32, lo: u32, hi: u32| {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err((field, format!("{field}: {v} is not in {lo}..={hi}")))
            }
        };
        range("cascades", self.cascades, 1, 8)?;
        range("grid", self.grid, 4, 128)?;
        if !self.grid.is_multiple_of(2) {
            return Err((
                "grid",
                format!(
                    "grid: {} is odd (cascades have an even number of cells per side)",
                    self.grid
                ),
            ));
        }
        range("iterations", self.iterations, 0, 64)?;
        range("rsm_size", self.rsm_size, 16, 1024)?;
        // A setting nothing reads is refused, not ignored: `Off` renders no
        // LPV, `Auto` replaces the LPV's shape with its choice.
        let d = RendererSettings::default();
        let shape = [
            ("cascades", self.cascades != d.cascades),
            ("grid", self.grid != d.grid),
            ("iterations", self.iterations != d.iterations),
            ("occlusion", self.occlusion != d.occlusion),
            ("dampening", self.dampening != d.dampening),
        ];
        for (field, changed) in shape {
            match self.gi {
                Gi::Off if changed => {
                    return Err((field, format!("{field}: applies to gi: Lpv or Auto only")))
                }
                Gi::Auto if changed => {
                    return Err((
                        field,
                        format!("{field}: gi: Auto chooses it (set gi: Lpv to give it)"),
                    ))
                }
                _ => {}
            }
        }
        if self.gi == Gi::Off && self.rsm_size != d.rsm_size {
            return Err((
                "rsm_size",
                "rsm_size: applies to gi: Lpv or Auto only".to_owned(),
            ));
        }
        match (self.lpv_budget, self.gi) {
            (None, _) => Ok(()),
            (Some(_), Gi::Off | Gi::Lpv) => Err((
                "lpv_budget",
                "lpv_budget: applies to gi: Auto only".to_owned(),
            )),
            (Some(b), Gi::Auto) if (0.0..=1.0).contains(&b) => Ok(()),
            (Some(b), Gi::Auto) => Err(("lpv_budget", format!("lpv_budget: {b} is not in 0..=1"))),
        }
    }
}

/// Temporal adaptation settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptationSettings {
    /// The model (`eyelight adapt --model`); default `ledda`.
    pub model: ModelName,
}

/// Tone-mapping settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TonemapSettings {
    /// The operator (`eyelight tonemap --op`); default `naka-rushton`.
    pub operator: OperatorName,
    /// Exposure compensation, EV (a factor 2^EV on the frame), −20..=20;
    /// default 0.
    pub exposure_ev: f64,
}

impl Default for TonemapSettings {
    fn default() -> TonemapSettings {
        TonemapSettings {
            operator: OperatorName::default(),
            exposure_ev: 0.0,
        }
    }
}

/// White-balance settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WhiteBalanceSettings {
    /// The illuminant estimator (one of [`ESTIMATORS`]: those of `eyelight
    /// balance --estimator`, or one of [`RENDER_ESTIMATORS`]), or `None` for
    /// no white balance; default `Some("shades-of-grey")`.
    pub estimator: Option<EstimatorName>,
    /// Whether an image-space estimator leaves out the pixels the
    /// renderer's emitter mask marks (a lamp's own colour is not the colour
    /// of the light on the scene); default `true`. The renderer-based
    /// estimators read no pixels and ignore it.
    pub mask_emitters: bool,
    /// Downsampling factor of the filtered image-space estimators
    /// (`general-grey-world`, `grey-edge`, `grey-edge-2`): they filter the
    /// frame of `k × k` box means (`eyelight balance --downsample`); 1, 2,
    /// 4 or 8, default 1 (the full frame). Any other estimator with a
    /// factor other than 1 is refused when the world is built.
    pub downsample: u32,
    /// The order of white balance and luminance measurement (one of
    /// [`WHITE_BALANCE_ORDERS`]); default `balance-then-tonemap`.
    pub order: OrderName,
}

impl Default for WhiteBalanceSettings {
    fn default() -> WhiteBalanceSettings {
        WhiteBalanceSettings {
            estimator: Some(EstimatorName::default()),
            mask_emitters: true,
            downsample: 1,
            order: OrderName::default(),
        }
    }
}

/// Every stage's settings; each part defaults as documented on it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Stages {
    pub renderer: RendererSettings,
    pub adaptation: AdaptationSettings,
    pub tonemap: TonemapSettings,
    pub white_balance: WhiteBalanceSettings,
}
