//! Illuminant estimation in the Minkowski framework (van de Weijer, Gevers &
//! Gijsenij 2007, "Edge-based color constancy", IEEE TIP 16(9)).
//!
//! The light colour `e` is estimated per channel `c` as a Minkowski mean of
//! the `n`-th order spatial derivative of the image blurred by a Gaussian of
//! `σ` pixels:
//!
//! `e_c ∝ (Σ_i |∂ⁿ f_c^σ(i)|^p)^(1/p)`
//!
//! | estimator | n | p | σ (px) | source |
//! |---|---|---|---|---|
//! | grey world | 0 | 1 | 0 | Buchsbaum 1980 |
//! | white patch (robust) | 0 | ∞ as a percentile, default 99.5 | 0 | Land & McCann 1971; percentile: Funt & Shi 2010 |
//! | shades of grey | 0 | 6 | 0 | Finlayson & Trezzi 2004 |
//! | general grey world | 0 | 6 | 2 | van de Weijer et al. 2007 |
//! | grey edge | 1 | 6 | 1 | van de Weijer et al. 2007 |
//! | second-order grey edge | 2 | 6 | 1 | van de Weijer et al. 2007 |
//!
//! The defaults of p and σ for the filtered estimators are this crate's
//! choices (the paper tunes them per data set); `p = 6` follows Finlayson &
//! Trezzi's best shades-of-grey norm.
//!
//! Excluded pixels: any channel NaN, infinite or negative; any channel
//! `≥ clip` (saturated); pixels of the caller's exclusion mask (emitters).
//! With `σ > 0` or `n > 0` the image is filtered first: NaN, infinite,
//! saturated and masked pixels are set to 0 and the set of them is dilated
//! by the filter's reach (`⌈4σ⌉ + n` pixels, the support of the shared
//! Gaussian, [`eyelight_image::filter::gaussian`]; for derivatives the
//! outer `⌈4σ⌉ + 1` pixels of the image too, where the Gaussian's
//! renormalised border would read as an edge), so neither a clipped highlight nor an emitter leaks into
//! its neighbours' values; negative channels (noise around black,
//! out-of-gamut colours) are clamped to 0 for the filter and exclude only
//! their own pixel — dilating them would discard every dark, noisy region.
//!
//! Downsampling ([`EstimateOptions::downsample`] `= k`, default 1: the full
//! frame): the filtered estimators may run on a `⌈W/k⌉ × ⌈H/k⌉` frame of
//! `k × k` box means, made before the filter stage (σ is then in
//! downsampled pixels: σ = 1 at k = 2 spans two frame pixels). Rules, in
//! this fixed order per block (row-major over its pixels):
//!
//! - a block holding any hard-excluded pixel (NaN, infinite, saturated,
//!   masked) is hard-excluded (value 0, dilated as above): such a pixel's
//!   value is unknown or not lit by the scene's light, and at k = 1 it
//!   already discards its neighbours within the filter's reach, so a mean
//!   of the block's other pixels would keep exactly the values the full
//!   frame rule throws away;
//! - otherwise the value is `Σ_i max(v_i, 0)·(1/n)` over the block's `n`
//!   pixels inside the frame, summed in f32 (each term is scaled first, so
//!   no sum of finite values overflows; for the `k × k` interior blocks
//!   `1/n` is a power of two, exact); a block with a negative channel
//!   anywhere excludes itself only, as a negative pixel does at k = 1;
//! - partial blocks at the right and bottom border average the pixels they
//!   hold (`n = kx·ky < k²`), so every frame pixel is read once.
//!
//! [`Estimate::used`] and [`Estimate::total`] then count downsampled
//! pixels. The unfiltered estimators (`n = 0, σ = 0`: sums over every
//! pixel, which a box mean would only approximate) ignore `k`.

use eyelight_color::luminance::REC709_LUMINANCE;
use eyelight_color::{white, Primaries, Vec3, Xy};

use eyelight_image::filter::gaussian::{fir_radius, GaussianBlur};
use eyelight_image::CHUNK;
use rayon::prelude::*;

use crate::filter::{self, MAX_SIGMA};
use crate::reduce::{self, Usable};
use crate::{Fallback, WbError};

/// Estimator names as the command line spells them.
pub const ESTIMATORS: [&str; 6] = [
    "grey-world",
    "white-patch",
    "shades-of-grey",
    "general-grey-world",
    "grey-edge",
    "grey-edge-2",
];

/// Default percentile of the robust white patch, %: the brightest 0.5 % of
/// each channel is ignored (a few hot pixels or specular glints move the
/// maximum, not the 99.5th percentile).
pub const DEFAULT_PERCENTILE: f64 = 99.5;
/// Default Minkowski norm `p` of shades of grey and the filtered estimators.
pub const DEFAULT_P: f64 = 6.0;
/// Default `σ` of general grey world, pixels.
pub const DEFAULT_SIGMA_GREY_WORLD: f64 = 2.0;
/// Default `σ` of the grey-edge estimators, pixels.
pub const DEFAULT_SIGMA_EDGE: f64 = 1.0;
/// Largest accepted `p` (beyond it the mean is the maximum to f32 precision).
pub const MAX_P: f64 = 64.0;

/// An illuminant estimator of the Minkowski framework.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Estimator {
    /// `n = 0, p = 1, σ = 0`: the mean of each channel.
    GreyWorld,
    /// `n = 0, p = ∞`, robust: the `percentile`-th percentile (%, in
    /// (0, 100], default [`DEFAULT_PERCENTILE`]) of each channel.
    WhitePatch { percentile: f64 },
    /// `n = 0, σ = 0`, norm `p ≥ 1` (default 6).
    ShadesOfGrey { p: f64 },
    /// `n = 0`, norm `p`, Gaussian pre-blur of `sigma > 0` pixels
    /// (defaults 6 and 2).
    GeneralGreyWorld { p: f64, sigma: f64 },
    /// First-order grey edge: `n = 1`, norm `p`, Gaussian `sigma ≥ 0`
    /// pixels (defaults 6 and 1).
    GreyEdge { p: f64, sigma: f64 },
    /// Second-order grey edge: `n = 2` (Hessian norm), norm `p`, `sigma`
    /// (defaults 6 and 1).
    GreyEdge2 { p: f64, sigma: f64 },
}

impl Default for Estimator {
    /// Shades of grey with `p = 6`: one pass, no filter, and in the
    /// published evaluations about as accurate as the filtered estimators.
    fn default() -> Self {
        Estimator::ShadesOfGrey { p: DEFAULT_P }
    }
}

/// The norm of a Minkowski estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Norm {
    Power(f64),
    Percentile(f64),
}

impl Estimator {
    /// The estimator `name` (one of [`ESTIMATORS`]) with parameters given
    /// where `Some`, the defaults otherwise. Parameters an estimator does not
    /// have are ignored.
    pub fn from_name(
        name: &str,
        p: Option<f64>,
        sigma: Option<f64>,
        percentile: Option<f64>,
    ) -> Result<Estimator, WbError> {
        let p = p.unwrap_or(DEFAULT_P);
        let e = match name {
            "grey-world" | "gray-world" => Estimator::GreyWorld,
            "white-patch" => Estimator::WhitePatch {
                percentile: percentile.unwrap_or(DEFAULT_PERCENTILE),
            },
            "shades-of-grey" | "shades-of-gray" => Estimator::ShadesOfGrey { p },
            "general-grey-world" | "general-gray-world" => Estimator::GeneralGreyWorld {
                p,
                sigma: sigma.unwrap_or(DEFAULT_SIGMA_GREY_WORLD),
            },
            "grey-edge" | "gray-edge" => Estimator::GreyEdge {
                p,
                sigma: sigma.unwrap_or(DEFAULT_SIGMA_EDGE),
            },
            "grey-edge-2" | "gray-edge-2" => Estimator::GreyEdge2 {
                p,
                sigma: sigma.unwrap_or(DEFAULT_SIGMA_EDGE),
            },
            _ => return Err(WbError::UnknownEstimator(name.to_owned())),
        };
        e.validate()?;
        Ok(e)
    }

    /// Every estimator with its default parameters, in [`ESTIMATORS`] order.
    pub fn all_defaults() -> [Estimator; 6] {
        ESTIMATORS.map(|n| Estimator::from_name(n, None, None, None).expect("defaults are valid"))
    }

    /// The command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Estimator::GreyWorld => ESTIMATORS[0],
            Estimator::WhitePatch { .. } => ESTIMATORS[1],
            Estimator::ShadesOfGrey { .. } => ESTIMATORS[2],
            Estimator::GeneralGreyWorld { .. } => ESTIMATORS[3],
            Estimator::GreyEdge { .. } => ESTIMATORS[4],
            Estimator::GreyEdge2 { .. } => ESTIMATORS[5],
        }
    }

    /// `(n, norm, σ)` of the framework.
    fn framework(&self) -> (u8, Norm, f64) {
        match *self {
            Estimator::GreyWorld => (0, Norm::Power(1.0), 0.0),
            Estimator::WhitePatch { percentile } => (0, Norm::Percentile(percentile), 0.0),
            Estimator::ShadesOfGrey { p } => (0, Norm::Power(p), 0.0),
            Estimator::GeneralGreyWorld { p, sigma } => (0, Norm::Power(p), sigma),
            Estimator::GreyEdge { p, sigma } => (1, Norm::Power(p), sigma),
            Estimator::GreyEdge2 { p, sigma } => (2, Norm::Power(p), sigma),
        }
    }

    /// The framework's parameters in words, e.g. `n = 1, p = 6, σ = 1 px`.
    pub fn describe(&self) -> String {
        let (n, norm, sigma) = self.framework();
        let norm = match norm {
            Norm::Power(p) => format!("p = {p}"),
            Norm::Percentile(q) => format!("p = ∞ (percentile {q})"),
        };
        format!("n = {n}, {norm}, σ = {sigma} px")
    }

    /// Check the parameters: `p ∈ [1, 64]`, `σ ∈ [0, 32]` px (`> 0` for
    /// general grey world), percentile in (0, 100].
    pub fn validate(&self) -> Result<(), WbError> {
        let (_, norm, sigma) = self.framework();
        match norm {
            Norm::Power(p) if !(1.0..=MAX_P).contains(&p) => {
                return Err(WbError::Parameter("p", p, "[1, 64]"))
            }
            Norm::Percentile(q) if !(q > 0.0 && q <= 100.0) => {
                return Err(WbError::Parameter("percentile", q, "(0, 100]"))
            }
            _ => {}
        }
        if !(0.0..=MAX_SIGMA).contains(&sigma) {
            return Err(WbError::Parameter("sigma", sigma, "[0, 32] pixels"));
        }
        if matches!(self, Estimator::GeneralGreyWorld { .. }) && sigma == 0.0 {
            return Err(WbError::Parameter(
                "sigma",
                sigma,
                "(0, 32] pixels for general grey world (σ = 0 is shades of grey)",
            ));
        }
        Ok(())
    }
}

/// Accepted downsampling factors of the filtered estimators.
pub const DOWNSAMPLE_FACTORS: [u32; 4] = [1, 2, 4, 8];

/// Options shared by every estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimateOptions {
    /// Saturation level: a pixel with any channel `≥ clip` is excluded.
    /// Default `+∞` (nothing is clipped: scene-linear HDR has no fixed
    /// white); use just below 1 for display-referred images.
    pub clip: f32,
    /// Downsampling factor `k` of the filtered estimators (one of
    /// [`DOWNSAMPLE_FACTORS`]; default 1, the full frame): `k × k` box
    /// means before the filter stage, by the rules of the module doc.
    /// Ignored by the unfiltered estimators.
    pub downsample: u32,
}

impl Default for EstimateOptions {
    fn default() -> Self {
        EstimateOptions {
            clip: f32::INFINITY,
            downsample: 1,
        }
    }
}

impl EstimateOptions {
    /// Check `clip ∈ (0, ∞]` and `downsample ∈` [`DOWNSAMPLE_FACTORS`].
    pub fn validate(&self) -> Result<(), WbError> {
        if self.clip.is_nan() || self.clip <= 0.0 {
            return Err(WbError::Parameter("clip", self.clip as f64, "(0, ∞]"));
        }
        check_downsample(self.downsample)
    }
}

/// Check a downsampling factor: one of [`DOWNSAMPLE_FACTORS`].
pub fn check_downsample(k: u32) -> Result<(), WbError> {
    if DOWNSAMPLE_FACTORS.contains(&k) {
        Ok(())
    } else {
        Err(WbError::Parameter("downsample", k as f64, "1, 2, 4 or 8"))
    }
}

/// The `1/n` weights of a block of the `k`-downsampled `width × height`
/// frame, indexed by `[right partial][bottom partial]`: `1/k²` inside,
/// `1/(kx·k)`, `1/(k·ky)`, `1/(kx·ky)` for the partial blocks at the right
/// and bottom border (`kx = width − k·⌊(width−1)/k⌋`, `ky` likewise). One
/// f32 division each, so the GPU mirror uploads the same bits.
pub fn block_weights(width: usize, height: usize, k: usize) -> [[f32; 2]; 2] {
    let kx = width - k * ((width.max(1) - 1) / k);
    let ky = height - k * ((height.max(1) - 1) / k);
    let w = |a: usize, b: usize| 1.0f32 / (a * b) as f32;
    [[w(k, k), w(k, ky)], [w(kx, k), w(kx, ky)]]
}

/// An image to estimate from: `width × height` linear working-space pixels,
/// row-major, and an optional exclusion mask (`true` = ignore this pixel,
/// e.g. a light source), one value per pixel.
#[derive(Clone, Copy, Debug)]
pub struct ImageView<'a> {
    pub width: usize,
    pub height: usize,
    pub pixels: &'a [[f32; 3]],
    pub exclude: Option<&'a [bool]>,
}

impl<'a> ImageView<'a> {
    /// A view of `pixels`; errors when the length is not `width·height`.
    pub fn new(width: usize, height: usize, pixels: &'a [[f32; 3]]) -> Result<Self, WbError> {
        if width.checked_mul(height) != Some(pixels.len()) {
            return Err(WbError::Size {
                width,
                height,
                pixels: pixels.len(),
            });
        }
        Ok(ImageView {
            width,
            height,
            pixels,
            exclude: None,
        })
    }

    /// The same view with an exclusion mask (one `bool` per pixel).
    pub fn with_exclusion(mut self, mask: &'a [bool]) -> Result<Self, WbError> {
        if mask.len() != self.pixels.len() {
            return Err(WbError::Mask {
                mask: mask.len(),
                pixels: self.pixels.len(),
            });
        }
        self.exclude = Some(mask);
        Ok(self)
    }
}

/// Buffers the filtered estimators reuse between calls (three images and
/// two masks at most); keep one per frame stream so steady-state estimation
/// allocates only the small per-chunk partial results.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    clean: Vec<[f32; 3]>,
    tmp: Vec<[f32; 3]>,
    negative: Vec<u8>,
    blurred: Vec<[f32; 3]>,
    mask: Vec<u8>,
    mask_tmp: Vec<u8>,
    gauss: GaussianBlur,
}

/// An illuminant estimate: the colour of the light, normalised to `Y = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Linear working-space RGB of the white, `Y = 1`.
    pub rgb: Vec3,
    /// CIE XYZ of the white, `Y = 1`.
    pub xyz: Vec3,
    /// CIE 1931 chromaticity of the white.
    pub xy: Xy,
    /// Pixels that contributed (downsampled pixels when the filter ran on
    /// a downsampled frame, [`EstimateOptions::downsample`]).
    pub used: u64,
    /// Pixels in the image (or in its downsampled frame, likewise).
    pub total: u64,
    /// `Some` when the image held no usable estimate: the white is then D65
    /// (the working white) and [`crate::correction::correction`] gives the
    /// identity.
    pub fallback: Option<Fallback>,
}

impl Estimate {
    /// An explicit illuminant given as XYZ (any luminance > 0).
    pub fn from_xyz(xyz: Vec3) -> Result<Estimate, WbError> {
        let xyz = eyelight_color::normalize_luminance(xyz)?;
        let xy = Xy::from_xyz(xyz)?;
        let rgb = Primaries::REC709.xyz_to_rgb()?.apply(xyz);
        Ok(Estimate {
            rgb,
            xyz,
            xy,
            used: 0,
            total: 0,
            fallback: None,
        })
    }

    /// An explicit illuminant given as a chromaticity.
    pub fn from_xy(xy: Xy) -> Result<Estimate, WbError> {
        Estimate::from_xyz(xy.to_xyz()?)
    }

    /// An explicit illuminant given as a correlated colour temperature, K
    /// (Planckian below 4000 K, CIE daylight above: [`eyelight_color::cct_to_xy`]).
    pub fn from_cct(kelvin: f64) -> Result<Estimate, WbError> {
        Estimate::from_xy(eyelight_color::cct_to_xy(kelvin)?)
    }

    /// An estimate from linear working-space RGB of the light (any scale),
    /// with the fallbacks of the module doc: no usable pixels, no signal, or
    /// a channel below 1e-6 of the largest.
    pub fn from_rgb(rgb: [f64; 3], used: u64, total: u64) -> Estimate {
        let fallback = if used == 0 {
            Some(Fallback::NoUsablePixels)
        } else {
            let max = rgb[0].max(rgb[1]).max(rgb[2]);
            if !(rgb.iter().all(|v| v.is_finite()) && max > 0.0) {
                Some(Fallback::NoSignal)
            } else if rgb.iter().any(|&v| v <= 1e-6 * max) {
                Some(Fallback::Degenerate)
            } else {
                None
            }
        };
        if let Some(f) = fallback {
            let mut e = Estimate::from_xy(white::D65).expect("D65 is a valid white");
            (e.used, e.total, e.fallback) = (used, total, Some(f));
            return e;
        }
        let w = REC709_LUMINANCE;
        let y = w[0] * rgb[0] + w[1] * rgb[1] + w[2] * rgb[2];
        let rgb = rgb.map(|v| v / y);
        let xyz = Primaries::REC709
            .rgb_to_xyz()
            .expect("Rec.709 is valid")
            .apply(rgb);
        let xy = Xy::from_xyz(xyz).expect("positive RGB has a chromaticity");
        Estimate {
            rgb,
            xyz,
            xy,
            used,
            total,
            fallback: None,
        }
    }
}

/// Estimate the illuminant of `image` with `estimator` (see the module doc
/// for the formula and the exclusions). Parallel on the current rayon pool;
/// the result has the same bits for any thread count. Never panics on
/// pixel values: an image without usable content gives an estimate with
/// [`Estimate::fallback`] set. Errors only for invalid parameters.
pub fn estimate(
    image: &ImageView,
    estimator: &Estimator,
    opts: &EstimateOptions,
    scratch: &mut Scratch,
) -> Result<Estimate, WbError> {
    estimator.validate()?;
    opts.validate()?;
    let (n, norm, sigma) = estimator.framework();
    let total = image.pixels.len() as u64;
    let reduce = |values: &[[f32; 3]], usable: Usable| match norm {
        Norm::Power(p) => reduce::power_mean(values, usable, p),
        Norm::Percentile(q) => reduce::percentile(values, usable, q),
    };
    if n == 0 && sigma == 0.0 {
        let usable = Usable::Raw {
            clip: opts.clip,
            exclude: image.exclude,
        };
        let (e, used) = reduce(image.pixels, usable);
        return Ok(Estimate::from_rgb(e, used, total));
    }
    let Scratch {
        clean,
        tmp,
        negative,
        blurred,
        mask,
        mask_tmp,
        gauss,
    } = scratch;
    let k = opts.downsample as usize;
    let (w, h) = (image.width.div_ceil(k), image.height.div_ceil(k));
    let n_px = w * h;
    let total = n_px as u64;
    clean.resize(n_px, [0.0; 3]);
    mask.resize(n_px, 0);
    negative.resize(n_px, 0);
    // Hard exclusions (NaN, ±Inf, saturated, masked) are zeroed and later
    // dilated; negative channels (noise around black, out-of-gamut colour)
    // are clamped to 0 for the filter and exclude only their own pixel.
    let hard = |i: usize, p: [f32; 3]| {
        !p.iter().all(|&c| c < opts.clip && c.is_finite()) || image.exclude.is_some_and(|m| m[i])
    };
    let weights = block_weights(image.width, image.height, k);
    let iw = image.width;
    // One block (one pixel at k = 1) per output, rows in parallel; each
    // value one fixed sequence of f32 operations.
    clean
        .par_chunks_mut(w.max(1))
        .zip(mask.par_chunks_mut(w.max(1)))
        .zip(negative.par_chunks_mut(w.max(1)))
        .enumerate()
        .for_each(|(by, ((c, m), neg))| {
            let y0 = by * k;
            let y1 = (y0 + k).min(image.height);
            for bx in 0..w {
                let x0 = bx * k;
                let x1 = (x0 + k).min(iw);
                if k == 1 {
                    let i = y0 * iw + x0;
                    let p = image.pixels[i];
                    let bad = hard(i, p);
                    c[bx] = if bad { [0.0; 3] } else { p.map(|v| v.max(0.0)) };
                    m[bx] = u8::from(bad);
                    neg[bx] = u8::from(p.iter().any(|&v| v < 0.0));
                    continue;
                }
                let r = weights[usize::from(x1 - x0 < k)][usize::from(y1 - y0 < k)];
                let (mut acc, mut bad, mut below) = ([0.0f32; 3], false, false);
                for y in y0..y1 {
                    for x in x0..x1 {
                        let i = y * iw + x;
                        let p = image.pixels[i];
                        bad |= hard(i, p);
                        below |= p.iter().any(|&v| v < 0.0);
                        for (a, v) in acc.iter_mut().zip(p) {
                            *a += v.max(0.0) * r;
                        }
                    }
                }
                c[bx] = if bad { [0.0; 3] } else { acc };
                m[bx] = u8::from(bad);
                neg[bx] = u8::from(below);
            }
        });
    let radius = fir_radius(sigma as f32);
    let reach = radius + n as usize;
    // Derivatives skip the pixels whose blur met the image border (its
    // renormalised weights differ there, which would read as an edge) and
    // the outermost pixel the differences need.
    let border = if n > 0 { radius + 1 } else { 0 };
    filter::dilate(mask, w, reach, border, mask_tmp);
    mask.par_chunks_mut(CHUNK)
        .zip(negative.par_chunks(CHUNK))
        .for_each(|(m, neg)| {
            for (mi, &ng) in m.iter_mut().zip(neg) {
                *mi |= ng;
            }
        });
    let values: &[[f32; 3]] = if sigma > 0.0 {
        blurred.resize(n_px, [0.0; 3]);
        gauss.blur_rgb_fir(clean, w, h, sigma as f32, blurred);
        &blurred[..]
    } else {
        clean
    };
    let values = if n > 0 {
        filter::derivative_magnitude(values, w, n, tmp);
        &tmp[..]
    } else {
        values
    };
    let (e, used) = reduce(values, Usable::Mask(mask));
    Ok(Estimate::from_rgb(e, used, total))
}
