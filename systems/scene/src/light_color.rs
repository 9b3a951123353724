//! Light colour: linear Rec.709 RGB or a correlated colour temperature,
//! always brought to unit luminance.
//!
//! A light's photometric quantity (cd, lx) already says how much light it
//! gives; its colour says only which light. So every colour is divided by
//! its luminance `Y = 0.212639 R + 0.715169 G + 0.072192 B` (the Rec.709
//! row of `eyelight-color`), and the colour times the intensity has exactly
//! the stated luminous intensity or illuminance.

use eyelight_color::{cct_to_xy, luminance, Primaries};
use serde::{Deserialize, Serialize};

/// A light's colour as written in a scenario (and used by the builders).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LightColor {
    /// Linear Rec.709 RGB; its magnitude is ignored (unit luminance).
    Rgb(f64, f64, f64),
    /// Correlated colour temperature in kelvin, 1667-25000 K: the
    /// Planckian locus below 4000 K and the CIE daylight locus from 4000 K
    /// (`eyelight_color::cct_to_xy`), so the colour steps by Δuv ≈ 0.003 at
    /// 4000 K.
    Kelvin(f64),
}

/// Why a colour has no unit-luminance form.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ColorError {
    #[error("colour ({0}, {1}, {2}) has no positive luminance")]
    NoLuminance(f64, f64, f64),
    /// The message includes the colour error's text and returns no
    /// `source()` (a message is whole; its cause is printed once).
    #[error("colour temperature: {0}")]
    Temperature(eyelight_color::ColorError),
}

impl From<eyelight_color::ColorError> for ColorError {
    fn from(e: eyelight_color::ColorError) -> ColorError {
        ColorError::Temperature(e)
    }
}

impl LightColor {
    /// Linear Rec.709 RGB at unit luminance.
    ///
    /// RGB: negative or non-finite components are errors; the colour is
    /// divided by its luminance. Kelvin: xy from `cct_to_xy`, XYZ at `Y = 1`,
    /// then Rec.709's XYZ→RGB; a component that falls outside the Rec.709
    /// gamut (slightly negative blue below about 1900 K) is clipped to 0 and
    /// the result brought back to unit luminance.
    pub fn unit_rgb(self) -> Result<[f64; 3], ColorError> {
        match self {
            LightColor::Rgb(r, g, b) => unit_luminance([r, g, b]),
            LightColor::Kelvin(t) => {
                let xyz = cct_to_xy(t)?.to_xyz()?;
                let m = Primaries::REC709.xyz_to_rgb()?;
                let rgb = m.apply(xyz).map(|c| c.max(0.0));
                unit_luminance(rgb)
            }
        }
    }
}

/// `rgb / Y(rgb)`; an error for negative, non-finite or zero-luminance input.
pub fn unit_luminance(rgb: [f64; 3]) -> Result<[f64; 3], ColorError> {
    let [r, g, b] = rgb;
    let y = luminance(rgb);
    if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) || !y.is_finite() || y <= 0.0 {
        return Err(ColorError::NoLuminance(r, g, b));
    }
    Ok([r / y, g / y, b / y])
}

/// Convert an f64 colour to the f32 the scene model stores.
pub fn to_f32(c: [f64; 3]) -> [f32; 3] {
    c.map(|v| v as f32)
}
