//! Durand & Dorsey 2002, "Fast bilateral filtering for the display of
//! high-dynamic-range images" (SIGGRAPH).
//!
//! In log10 luminance `I = log10 L_w` (log10: the paper's contrast is a
//! ratio of luminances):
//! - base `B = bilateral(I)` with `σ_s` (default 2% of the larger image
//!   side, pixels) and `σ_r` (default 0.4, log10 units), by
//!   [`crate::filter::bilateral::BilateralGrid`]; detail `D = I − B`;
//! - the base is compressed to a target contrast `c` (a luminance ratio,
//!   default 5 as in the paper): `k = log10(c)/(max B − min B)`,
//!   and `log10 L_d = k·(B − max B) + D`, so the brightest base maps to 1;
//!   a constant base (max = min) gives `k = 1` (nothing to compress);
//! - the observer's state: an eye adapted to `A` (`ctx.adaptation.cone`)
//!   other than the frame's log-average `L̄` sees the frame through a
//!   sensitivity `L̄/A`, applied before compression against the frame's
//!   own anchor: `log10 L_d = k·(B − max B) + D + log10(L̄/A)`. Statically
//!   `A = L̄` and the term is exactly 0; a dark-adapted eye (A < L̄) sees the
//!   frame brighter, up to burning out, and the term fades as the temporal
//!   model adapts;
//! - `L_d` clamped to [0, 1], colour by [`crate::color::restore_color`].
//!
//! Pixels with `L_w` not finite or below `f32::MIN_POSITIVE` (zero,
//! negative, denormal: flushed, as the statistics flush them) are black and take no part in the
//! filter (holes of the bilateral filter).
//!
//! Against pfstools' `pfstmo_durand02` (Debian 2.2.0; `tools/peers.py`,
//! BENCHMARKS.md): it works in natural log, so the same filter and target
//! are `-r 0.4·ln 10 = 0.921` and `-c ln 5 = 1.609` (its `-c 5` is a base
//! range of 5 ln units, 148:1); `-g` turns off its colour correction
//! (`s = 1` here). With those it is 26-27 dB (linear) from this operator,
//! at 25-30× its speed. What remains is its own: its intensity is
//! `(20R + 40G + B)/61`, not Y; its base range is the 1st to 99.5th
//! percentile of the base (the 99.5th maps to 1), not min to max; and its
//! bilateral filter is Durand's piecewise-linear approximation with FFT
//! blurs (circular at the borders, range kernel `exp(−d²/σ_r²)`, the
//! spatial Gaussian set in the frequency domain). Evaluating this
//! operator's formula with pfstmo's intensity, log base and percentile rule
//! around OpenCV's exact bilateral filter gives only 29 dB against pfstmo,
//! so its filter approximation is the main term; OpenCV's bilateral inside
//! this operator's own formula is 39 dB from it.

use rayon::prelude::*;

use crate::color::{restore_color, ColorOptions};
use crate::filter::bilateral::BilateralGrid;
use crate::frame::{Frame, FrameContext};
use crate::ToneMapper;

const CHUNK: usize = 1 << 14;

/// Parameters of the Durand-Dorsey operator.
#[derive(Clone, Debug, PartialEq)]
pub struct DurandParams {
    /// Target contrast `c` of the base layer, a luminance ratio (> 1;
    /// default 5, the paper's).
    pub contrast: f32,
    /// Spatial σ_s of the bilateral filter as a fraction of the larger
    /// image side (> 0; default 0.02, the paper's 2 %), so one setting fits
    /// every resolution; at least 0.5 px after scaling.
    pub sigma_spatial: f32,
    /// Range σ_r of the bilateral filter, log10 luminance (> 0; default
    /// 0.4, the paper's).
    pub sigma_range: f32,
}

impl Default for DurandParams {
    fn default() -> Self {
        DurandParams {
            contrast: 5.0,
            sigma_spatial: 0.02,
            sigma_range: 0.4,
        }
    }
}

/// The Durand-Dorsey operator, with its scratch buffers.
#[derive(Clone, Debug, Default)]
pub struct Durand {
    pub params: DurandParams,
    grid: BilateralGrid,
    log: Vec<f32>,
    base: Vec<f32>,
}

impl Durand {
    pub fn new(params: DurandParams) -> Self {
        Durand {
            params,
            ..Default::default()
        }
    }

    /// σ_s in pixels for a `w × h` frame: `sigma_spatial·max(w, h)`, at
    /// least 0.5 px (an invalid `sigma_spatial` falls back to 0.02).
    pub fn sigma_s(&self, w: usize, h: usize) -> f32 {
        let f = match self.params.sigma_spatial {
            s if s.is_finite() && s > 0.0 => s,
            _ => 0.02,
        };
        (f * w.max(h) as f32).max(0.5)
    }
}

impl ToneMapper for Durand {
    fn name(&self) -> &'static str {
        "durand"
    }

    fn map(&mut self, frame: &Frame, ctx: &FrameContext, out: &mut [[f32; 3]]) {
        assert_eq!(out.len(), frame.pixels.len(), "output size");
        if frame.pixels.is_empty() {
            return;
        }
        let (w, h) = (frame.width, frame.height);
        self.log.clear();
        self.log.extend(frame.pixels.iter().map(|&c| {
            let lw = eyelight_color::luminance_f32(c);
            if (f32::MIN_POSITIVE..=f32::MAX).contains(&lw) {
                lw.log10()
            } else {
                f32::NAN
            }
        }));
        self.base.resize(self.log.len(), 0.0);
        let ss = self.sigma_s(w, h);
        let sr = if self.params.sigma_range.is_finite() && self.params.sigma_range > 0.0 {
            self.params.sigma_range
        } else {
            0.4
        };
        self.grid.filter(&self.log, w, h, ss, sr, &mut self.base);
        let (lo, hi) = self
            .base
            .iter()
            .zip(&self.log)
            .filter(|(_, l)| l.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), (&v, _)| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            out.fill([0.0; 3]);
            return;
        }
        let c = if self.params.contrast.is_finite() && self.params.contrast > 1.0 {
            self.params.contrast
        } else {
            5.0
        };
        let k = if hi > lo { c.log10() / (hi - lo) } else { 1.0 };
        let (la, a) = (ctx.stats.log_average, ctx.adaptation.cone);
        let shift = if la > 0.0 && a > 0.0 && la.is_finite() && a.is_finite() {
            (la.log10() - a.log10()) as f32
        } else {
            0.0
        };
        let color: ColorOptions = ctx.color;
        out.par_chunks_mut(CHUNK)
            .zip(frame.pixels.par_chunks(CHUNK))
            .zip(self.log.par_chunks(CHUNK).zip(self.base.par_chunks(CHUNK)))
            .for_each(|((dst, src), (logs, bases))| {
                for (((d, &px), &i), &b) in dst.iter_mut().zip(src).zip(logs).zip(bases) {
                    *d = if i.is_finite() {
                        let ld = 10f32.powf(k * (b - hi) + (i - b) + shift);
                        let ld = if ld > 1.0 {
                            1.0
                        } else if ld > 0.0 {
                            ld
                        } else {
                            0.0
                        };
                        restore_color(px, eyelight_color::luminance_f32(px), ld, &color)
                    } else {
                        [0.0; 3]
                    };
                }
            });
    }
}
