//! Deterministic luminance statistics of an image.
//!
//! One pass over the pixels gives counts of invalid values, min/max, the
//! log-average and a log histogram from which percentiles are read. The
//! result has the same bits for any thread count: pixels are cut into chunks
//! of a fixed size ([`CHUNK`]), each chunk is reduced sequentially, and the
//! chunk results are combined in chunk order. Integer counts are exact in any
//! order; the sum of logarithms is computed per chunk by [`LogSum`] (an
//! exact integer sum of exponents and a renormalised product of mantissas,
//! one multiplication per pixel) and the chunk sums are added in chunk order
//! in f64. A GPU reduction mirrors the chunking and is compared with a
//! stated tolerance.
//!
//! Pixel classes, decided on the channels and on `Y` (working-space
//! luminance, f32, [`eyelight_color::luminance_f32`]):
//! - NaN: any channel NaN. ±Inf: any channel infinite, or `Y` overflowing.
//!   Both are excluded from everything below ("finite" pixels are the rest).
//! - negative (`Y < 0`) and denormal (`0 < Y < f32::MIN_POSITIVE`): counted,
//!   then flushed to 0 and included as 0.
//! - out of gamut: finite, `Y ≥ 0`, some channel negative (counted only).
//!
//! The adapting field ([`LuminanceStats::adapting`], the luminance the eye
//! adapts to): the log-average over the *visible* pixels only, those with
//! `Y ≥` [`StatsOptions::visibility`] (default [`visibility_threshold`], the
//! absolute threshold of vision). A pixel below it sends the eye no light it
//! can detect at any state of adaptation — the void around an object, a
//! black sky, an unlit surface — so it is not part of the field the eye
//! adapts to, whatever share of the frame it covers: leaving it out (rather
//! than flooring it) keeps the adapting luminance the same when the frame is
//! cropped or widened onto more void. Over the visible pixels the statistic
//! is the log-average of Reinhard et al. 2002 (eq. 1) without `δ` (every
//! value is ≥ the threshold): a frame of one visible luminance meters as
//! that luminance, and a region covering a fraction `f` of the visible
//! field moves `ln` of the result by exactly `f` times its log-ratio to the
//! rest. A frame with no visible pixel meters as its log-average (the eye
//! in the dark).

use eyelight_color::luminance_f32;
use eyelight_color::math::ln;
use rayon::prelude::*;

/// Pixels per chunk of the reduction (fixed: it defines the summation order).
pub const CHUNK: usize = 1 << 16;

/// Default `δ` of the log-average `exp(mean(ln(δ + L)))`, cd/m² (or the
/// image's relative unit): small enough not to bias night scenes at
/// 1e-3 cd/m², large enough that an all-black frame averages to δ, not 0.
pub const DEFAULT_DELTA: f64 = 1e-6;

/// Histogram bins per octave: the top 7 mantissa bits of the f32 value.
pub const BINS_PER_OCTAVE: u32 = 128;
/// Number of histogram bins: every positive normal f32 has one
/// (exponents 1..=254, 128 sub-bins each).
pub const HIST_BINS: usize = 254 * BINS_PER_OCTAVE as usize;

/// The histogram bin of a positive normal luminance: its f32 bit pattern
/// shifted right by 16 (exponent and the 7 leading mantissa bits), minus the
/// first normal bin. Bin `k` of an octave `[2^e, 2^(e+1))` is
/// `[(128 + k)·2^e/128, (129 + k)·2^e/128)`, so its width is `1/(128 + k)`
/// of its lower end: at most 1/128 = 0.78 % (at the bottom of each octave),
/// 0.39 % at the top. Bins are monotonic in `y` and computed by the GPU with
/// `bitcast<u32>`.
#[inline]
pub fn hist_bin(y: f32) -> usize {
    debug_assert!(y >= f32::MIN_POSITIVE && y.is_finite());
    ((y.to_bits() >> 16) - (f32::MIN_POSITIVE.to_bits() >> 16)) as usize
}

/// The value range `[lo, hi)` of histogram bin `b`.
pub fn bin_range(b: usize) -> (f32, f32) {
    let base = f32::MIN_POSITIVE.to_bits() >> 16;
    let lo = f32::from_bits((b as u32 + base) << 16);
    let hi = f32::from_bits((b as u32 + base + 1) << 16);
    (lo, hi)
}

/// The rods' absolute threshold, log10 scotopic cd/m²: the floor of the
/// scotopic threshold-versus-intensity function of Ferwerda, Pattanaik,
/// Shirley & Greenberg 1996 ("A model of visual adaptation for realistic
/// image synthesis", SIGGRAPH), the dimmest light a fully dark-adapted eye
/// detects (the same constant as `eyelight_eye::threshold::ROD_FLOOR_LOG`,
/// which a test of `eyelight-adapt` checks).
pub const ROD_ABSOLUTE_THRESHOLD_LOG10: f64 = -2.86;

/// The threshold of visibility in scotopic cd/m²: `10^−2.86` = 1.38·10⁻³.
pub fn scotopic_visibility_threshold() -> f64 {
    libm::pow(10.0, ROD_ABSOLUTE_THRESHOLD_LOG10)
}

/// The threshold of visibility in photopic cd/m²: the rods' absolute
/// threshold of a D65 white, `10^−2.86 / (V/Y)` with `V/Y = 0.843` (the
/// CIE 1951 scotopic luminance of D65 white per photopic unit) = 1.64·10⁻³
/// cd/m². The cones' own floor (`10^−0.72` cd/m²) is higher: the rods see
/// first.
pub fn visibility_threshold() -> f64 {
    scotopic_visibility_threshold() / eyelight_color::scotopic([1.0, 1.0, 1.0])
}

/// Options of the statistics pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatsOptions {
    /// `δ` of the log-average, default [`DEFAULT_DELTA`].
    pub delta: f64,
    /// The visibility threshold of the adapting field, in the image's unit
    /// (cd/m² for an absolute frame); default [`visibility_threshold`]. A
    /// value that is not finite and > 0 is taken as the default.
    pub visibility: f64,
}

impl Default for StatsOptions {
    fn default() -> Self {
        StatsOptions {
            delta: DEFAULT_DELTA,
            visibility: visibility_threshold(),
        }
    }
}

impl StatsOptions {
    /// The default options with log-average `δ` = `delta`.
    pub fn with_delta(delta: f64) -> StatsOptions {
        StatsOptions {
            delta,
            ..StatsOptions::default()
        }
    }

    /// [`StatsOptions::visibility`], or its default when it is not finite
    /// and > 0; as f32, the precision both the CPU and the GPU compare in.
    pub fn visibility_f32(&self) -> f32 {
        let v = self.visibility as f32;
        if v.is_finite() && v > 0.0 {
            v
        } else {
            visibility_threshold() as f32
        }
    }
}

/// Luminance statistics of one image (see the module doc for the classes).
#[derive(Clone, Debug, PartialEq)]
pub struct LuminanceStats {
    /// All pixels.
    pub pixels: u64,
    /// Pixels that are neither NaN nor infinite: the population of every
    /// statistic below.
    pub finite: u64,
    pub nan: u64,
    pub inf: u64,
    /// `Y < 0` (flushed to 0).
    pub negative: u64,
    /// `0 < Y < f32::MIN_POSITIVE` (flushed to 0).
    pub denormal: u64,
    /// Exactly 0 after flushing (includes the negative and denormal ones).
    pub zero: u64,
    /// Finite, `Y ≥ 0`, a channel negative.
    pub out_of_gamut: u64,
    /// Smallest and largest (flushed) luminance; 0 when no pixel is finite.
    pub min: f64,
    pub max: f64,
    /// Smallest positive luminance; 0 when there is none.
    pub min_positive: f64,
    /// `exp(mean(ln(δ + L)))` over finite pixels; `δ` when there are none.
    pub log_average: f64,
    /// The `δ` used.
    pub delta: f64,
    /// Pixels of the adapting field: finite, `Y ≥` [`LuminanceStats::visibility`].
    pub visible: u64,
    /// The adapting luminance (module doc): `exp(mean(ln L))` over the
    /// visible pixels; [`LuminanceStats::log_average`] when none is.
    pub adapting: f64,
    /// The visibility threshold used (f32-rounded).
    pub visibility: f64,
    /// Counts per bin of positive luminances ([`hist_bin`]); zeros are
    /// counted in [`LuminanceStats::zero`].
    pub histogram: Vec<u64>,
}

#[derive(Clone)]
struct Partial {
    nan: u64,
    inf: u64,
    negative: u64,
    denormal: u64,
    zero: u64,
    out_of_gamut: u64,
    min: f32,
    max: f32,
    min_positive: f32,
    sum_ln: f64,
    visible: u64,
    sum_ln_visible: f64,
    hist: Vec<u32>,
}

impl Partial {
    fn new() -> Partial {
        Partial {
            nan: 0,
            inf: 0,
            negative: 0,
            denormal: 0,
            zero: 0,
            out_of_gamut: 0,
            min: f32::INFINITY,
            max: f32::NEG_INFINITY,
            min_positive: f32::INFINITY,
            sum_ln: 0.0,
            visible: 0,
            sum_ln_visible: 0.0,
            hist: vec![0; HIST_BINS],
        }
    }
}

/// Σ ln(vᵢ) over positive normal f64 values as an exact integer sum of
/// binary exponents plus the logarithm of a running product of mantissas.
///
/// `ln(Π vᵢ) = Σ eᵢ·ln 2 + ln(Π mᵢ)` with `vᵢ = mᵢ·2^eᵢ`, `mᵢ ∈ [1, 2)`: one
/// multiplication per value instead of a logarithm. The product is
/// renormalised (its exponent moved into the integer sum, exactly) every
/// 512 values, before it can overflow (2⁵¹² < f64::MAX). Rounding: one
/// relative ε per multiplication, so over a 65536-pixel chunk the sum is
/// off by at most 65536·ε ≈ 1.5·10⁻¹¹ in absolute terms — far below what
/// f32 pixels resolve — and the evaluation order is fixed.
struct LogSum {
    exponents: i64,
    product: f64,
    pending: u32,
}

impl LogSum {
    const MANTISSA: u64 = 0x000f_ffff_ffff_ffff;
    const ONE: u64 = 0x3ff0_0000_0000_0000;

    fn new() -> LogSum {
        LogSum {
            exponents: 0,
            product: 1.0,
            pending: 0,
        }
    }

    #[inline]
    fn split(v: f64) -> (i64, f64) {
        let bits = v.to_bits();
        (
            ((bits >> 52) & 0x7ff) as i64 - 1023,
            f64::from_bits((bits & Self::MANTISSA) | Self::ONE),
        )
    }

    /// Add `ln(v)` for a positive normal `v`.
    #[inline]
    fn add(&mut self, v: f64) {
        let (e, m) = Self::split(v);
        self.exponents += e;
        self.product *= m;
        self.pending += 1;
        if self.pending == 512 {
            let (e, m) = Self::split(self.product);
            self.exponents += e;
            self.product = m;
            self.pending = 0;
        }
    }

    fn total(&self) -> f64 {
        self.exponents as f64 * std::f64::consts::LN_2 + ln(self.product)
    }
}

fn reduce_chunk(px: &[[f32; 3]], delta: f64, visibility: f32) -> Partial {
    let mut p = Partial::new();
    let mut logs = LogSum::new();
    let mut visible = LogSum::new();
    for &c in px {
        // A finite Y implies finite channels (the weights are positive, so an
        // infinite channel gives ±∞ or NaN), so one test on Y selects the
        // common case; NaN fails every comparison.
        let y = luminance_f32(c);
        if (f32::MIN_POSITIVE..=f32::MAX).contains(&y) {
            if c[0] < 0.0 || c[1] < 0.0 || c[2] < 0.0 {
                p.out_of_gamut += 1;
            }
            p.hist[hist_bin(y)] += 1;
            p.min_positive = p.min_positive.min(y);
            p.max = p.max.max(y);
            logs.add(delta + y as f64);
            if y >= visibility {
                p.visible += 1;
                visible.add(y as f64);
            }
            continue;
        }
        if c[0].is_nan() || c[1].is_nan() || c[2].is_nan() {
            p.nan += 1;
        } else if !y.is_finite() {
            p.inf += 1;
        } else {
            // Finite, below the smallest normal: flushed to 0.
            if y < 0.0 {
                p.negative += 1;
            } else if y > 0.0 {
                p.denormal += 1;
            }
            if y >= 0.0 && (c[0] < 0.0 || c[1] < 0.0 || c[2] < 0.0) {
                p.out_of_gamut += 1;
            }
            p.zero += 1;
            p.min = 0.0;
            p.max = p.max.max(0.0);
        }
    }
    if p.zero == 0 {
        p.min = p.min_positive;
    }
    p.sum_ln = logs.total() + p.zero as f64 * ln(delta);
    p.sum_ln_visible = visible.total();
    p
}

/// Luminance statistics of `pixels` (linear working-space RGB).
///
/// Parallel over [`CHUNK`]-pixel chunks on the current rayon pool; the bits
/// of the result do not depend on the number of threads.
pub fn luminance_stats(pixels: &[[f32; 3]], opts: StatsOptions) -> LuminanceStats {
    let delta = if opts.delta.is_finite() && opts.delta > 0.0 {
        opts.delta
    } else {
        DEFAULT_DELTA
    };
    let visibility = opts.visibility_f32();
    let partials: Vec<Partial> = pixels
        .par_chunks(CHUNK)
        .map(|c| reduce_chunk(c, delta, visibility))
        .collect();
    let mut s = LuminanceStats {
        pixels: pixels.len() as u64,
        finite: 0,
        nan: 0,
        inf: 0,
        negative: 0,
        denormal: 0,
        zero: 0,
        out_of_gamut: 0,
        min: 0.0,
        max: 0.0,
        min_positive: 0.0,
        log_average: delta,
        delta,
        visible: 0,
        adapting: delta,
        visibility: visibility as f64,
        histogram: vec![0; HIST_BINS],
    };
    let (mut min, mut max, mut minp) = (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY);
    let mut sum_ln = 0.0f64;
    let mut sum_ln_visible = 0.0f64;
    for p in &partials {
        s.visible += p.visible;
        sum_ln_visible += p.sum_ln_visible;
        s.nan += p.nan;
        s.inf += p.inf;
        s.negative += p.negative;
        s.denormal += p.denormal;
        s.zero += p.zero;
        s.out_of_gamut += p.out_of_gamut;
        min = min.min(p.min);
        max = max.max(p.max);
        minp = minp.min(p.min_positive);
        sum_ln += p.sum_ln;
        for (t, &c) in s.histogram.iter_mut().zip(&p.hist) {
            *t += c as u64;
        }
    }
    s.finite = s.pixels - s.nan - s.inf;
    if s.finite > 0 {
        s.min = min as f64;
        s.max = max as f64;
        s.min_positive = if minp.is_finite() { minp as f64 } else { 0.0 };
        s.log_average = libm::exp(sum_ln / s.finite as f64);
    }
    s.adapting = adapting_luminance(s.visible, sum_ln_visible, s.log_average);
    s
}

/// The adapting luminance from its sums: `exp(Σ ln L / n)` over `n`
/// visible pixels, `log_average` when `n = 0` (shared with the GPU pass's
/// read-back, so both apply the one rule).
pub fn adapting_luminance(visible: u64, sum_ln_visible: f64, log_average: f64) -> f64 {
    if visible > 0 {
        libm::exp(sum_ln_visible / visible as f64)
    } else {
        log_average
    }
}

impl LuminanceStats {
    /// The `p`-th percentile (`p` in [0, 100]) of the finite (flushed)
    /// luminances, read from the histogram: the value of rank
    /// `p/100·(n − 1)`, interpolated linearly inside its bin and clamped to
    /// `[min, max]`. Exact for `p = 0` and `p = 100`; elsewhere within one
    /// bin (≤ 0.78 %, [`hist_bin`]) of the exact order statistic. 0 when no pixel is
    /// finite; NaN `p` is treated as 50.
    pub fn percentile(&self, p: f64) -> f64 {
        if self.finite == 0 {
            return 0.0;
        }
        let p = if p.is_nan() {
            50.0
        } else {
            p.clamp(0.0, 100.0)
        };
        if p == 0.0 {
            return self.min;
        }
        if p == 100.0 {
            return self.max;
        }
        let rank = p / 100.0 * (self.finite - 1) as f64;
        if rank < self.zero as f64 {
            return 0.0;
        }
        let mut below = self.zero as f64;
        for (b, &c) in self.histogram.iter().enumerate() {
            if c == 0 {
                continue;
            }
            if rank < below + c as f64 {
                let (lo, hi) = bin_range(b);
                let t = (rank - below + 0.5) / c as f64;
                let v = lo as f64 + (hi as f64 - lo as f64) * t.min(1.0);
                return v.clamp(self.min, self.max);
            }
            below += c as f64;
        }
        self.max
    }

    /// Dynamic range in stops: `log2(max / min_positive)`; 0 when there is no
    /// positive pixel.
    pub fn dynamic_range_stops(&self) -> f64 {
        if self.min_positive > 0.0 && self.max > 0.0 {
            (self.max / self.min_positive).log2()
        } else {
            0.0
        }
    }

    /// Dynamic range between the 1st and 99th percentiles, in stops: robust
    /// to a few hot or dead pixels. 0 when the 1st percentile is 0.
    pub fn robust_range_stops(&self) -> f64 {
        let (lo, hi) = (self.percentile(1.0), self.percentile(99.0));
        if lo > 0.0 && hi > 0.0 {
            (hi / lo).log2()
        } else {
            0.0
        }
    }
}

/// The summary of [`LuminanceStats`] that tone-mapping operators and the
/// adaptation models read each frame, plus the scotopic log-average when an
/// operator needs rods.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStats {
    /// Log-average photopic luminance `exp(mean(ln(δ + L)))`.
    pub log_average: f64,
    /// Smallest and largest finite luminance.
    pub min: f64,
    pub max: f64,
    /// 1st and 99th percentiles (Reinhard et al. 2002's robust Lmin/Lmax).
    pub p1: f64,
    pub p99: f64,
    /// Smallest positive luminance (0 when none).
    pub min_positive: f64,
    /// The δ of the log-average.
    pub delta: f64,
    /// Log-average scotopic luminance, when an operator asked for it.
    pub scotopic_log_average: Option<f64>,
    /// The adapting luminance ([`LuminanceStats::adapting`]): what a still
    /// frame adapts the eye to.
    pub adapting: f64,
    /// The scotopic adapting luminance (the same rule on scotopic
    /// luminance), when an operator asked for it.
    pub scotopic_adapting: Option<f64>,
}

impl FrameStats {
    /// The summary of full statistics (no scotopic log-average).
    pub fn from_luminance(s: &LuminanceStats) -> FrameStats {
        FrameStats {
            log_average: s.log_average,
            min: s.min,
            max: s.max,
            p1: s.percentile(1.0),
            p99: s.percentile(99.0),
            min_positive: s.min_positive,
            delta: s.delta,
            scotopic_log_average: None,
            adapting: s.adapting,
            scotopic_adapting: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_every_positive_normal_and_are_monotonic() {
        assert_eq!(hist_bin(f32::MIN_POSITIVE), 0);
        assert_eq!(hist_bin(f32::MAX), HIST_BINS - 1);
        let mut last = 0;
        let mut v = f32::MIN_POSITIVE;
        while v < 1e30 {
            let b = hist_bin(v);
            assert!(b >= last);
            let (lo, hi) = bin_range(b);
            assert!(lo <= v && v < hi, "{v} not in [{lo}, {hi})");
            last = b;
            v *= 1.37;
        }
    }

    #[test]
    fn classes_are_counted_and_flushed() {
        let px = [
            [f32::NAN, 0.0, 0.0],
            [f32::INFINITY, 1.0, 1.0],
            [f32::MAX, f32::MAX, f32::MAX], // the largest finite luminance
            [-1.0, -1.0, -1.0],
            [1e-39, 1e-39, 1e-39],
            [0.0, 0.0, 0.0],
            [-0.1, 1.0, 1.0],
            [2.0, 2.0, 2.0],
        ];
        let s = luminance_stats(&px, StatsOptions::default());
        assert_eq!((s.pixels, s.finite, s.nan, s.inf), (8, 6, 1, 1));
        assert_eq!(
            (s.negative, s.denormal, s.zero, s.out_of_gamut),
            (1, 1, 3, 1)
        );
        assert_eq!(s.min, 0.0);
        assert!(s.max > 3e38 && s.max.is_finite());
        assert!(s.min_positive > 0.76 && s.min_positive < 0.77); // the out-of-gamut pixel
    }
}
