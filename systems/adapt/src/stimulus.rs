//! What a frame shows the eye: the stimulus of the adaptation models.
//!
//! Cones adapt to photopic luminance `Y`, rods to scotopic luminance `V`
//! ([`eyelight_color::scotopic`]); both as the frame's adapting luminance,
//! the log-average `exp(mean(ln L))` (Reinhard et al. 2002, eq. 1) over the
//! pixels at or above the threshold of visibility
//! ([`eyelight_image::LuminanceStats::adapting`]: pixels no eye can see —
//! the void, a black sky — are not part of the field the eye adapts to),
//! the statistic the static operators adapt to, so a model's fixed point
//! reproduces the static tone mapping. Engine auto exposure meters
//! differently: the log-mean of the histogram of the same visible pixels
//! between two percentiles ([`PercentileFilter`], 10-90 % by default).

use eyelight_color::math::ln;
use eyelight_image::stats::bin_range;
use eyelight_image::{FrameStats, LuminanceStats};

use crate::{d65_scotopic_ratio, sane_luminance};

/// The luminance statistics one frame gives the adaptation models (all
/// brought into [`crate::LUMINANCE_RANGE`] by the models).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stimulus {
    /// Photopic adapting luminance of the frame, cd/m² (the cones' stimulus).
    pub photopic: f64,
    /// Scotopic adapting luminance, scotopic cd/m² (the rods' stimulus).
    pub scotopic: f64,
    /// Histogram-metered luminance for engine auto exposure, cd/m²: the
    /// log-mean of the pixels between the filter's percentiles
    /// ([`meter`]); the photopic log-average when no histogram was seen.
    pub metered: f64,
}

impl Stimulus {
    /// A uniform field of D65 white at `l` cd/m²: scotopic `0.843·l`, metered
    /// `l` (what `eyelight adapt` feeds the models).
    pub fn uniform(l: f64) -> Stimulus {
        Stimulus {
            photopic: l,
            scotopic: l * d65_scotopic_ratio(),
            metered: l,
        }
    }

    /// The stimulus of a frame from its full statistics: the photopic
    /// adapting luminance ([`LuminanceStats::adapting`]), the scotopic one
    /// (`scotopic`: the same rule on scotopic luminance, e.g.
    /// `eyelight_tonemap::pipeline::scotopic_means`; or `0.843·photopic`
    /// when not computed, as [`eyelight_eye::AdaptationLuminance::from_log_averages`] does),
    /// and the histogram metered through `filter`.
    pub fn from_luminance_stats(
        stats: &LuminanceStats,
        scotopic: Option<f64>,
        filter: PercentileFilter,
    ) -> Stimulus {
        Stimulus {
            photopic: stats.adapting,
            scotopic: scotopic.unwrap_or(stats.adapting * d65_scotopic_ratio()),
            metered: meter(stats, filter),
        }
    }

    /// The stimulus from the summary an operator saw
    /// (`FrameContext::stats` of `eyelight-tonemap`): no histogram, so the
    /// metered value is the photopic adapting luminance.
    pub fn from_frame_stats(stats: &FrameStats) -> Stimulus {
        Stimulus {
            photopic: stats.adapting,
            scotopic: stats
                .scotopic_adapting
                .unwrap_or(stats.adapting * d65_scotopic_ratio()),
            metered: stats.adapting,
        }
    }

    /// The same stimulus with every luminance inside [`crate::LUMINANCE_RANGE`].
    pub fn sanitized(&self) -> Stimulus {
        Stimulus {
            photopic: sane_luminance(self.photopic),
            scotopic: sane_luminance(self.scotopic),
            metered: sane_luminance(self.metered),
        }
    }
}

/// The part of the histogram engine metering averages: pixels ranked between
/// `low` and `high` (fractions of the finite pixels). Default 0.10-0.90, the
/// filter of Unreal's, Unity's and Bevy's histogram auto exposure
/// (their documented defaults): the darkest and brightest tenth (sky, lamps, shadows)
/// cannot pull the exposure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PercentileFilter {
    /// Lower rank fraction in [0, 1], default 0.10.
    pub low: f64,
    /// Upper rank fraction in [0, 1], default 0.90.
    pub high: f64,
}

impl Default for PercentileFilter {
    fn default() -> Self {
        PercentileFilter {
            low: 0.10,
            high: 0.90,
        }
    }
}

/// Histogram metering: `exp` of the mean `ln L` over the visible pixels
/// ranked between `filter.low·n` and `filter.high·n`, `n` the visible
/// pixels (those of the adapting field, [`LuminanceStats::adapting`]; here
/// decided per histogram bin: a bin counts when its upper end exceeds the
/// visibility threshold, so the cut is within one bin, ≤ 0.78 %, of the
/// per-pixel one), each bin taken at its geometric centre (a bin is at most
/// 1/128 of its lower edge wide, so the centre is within 0.39 % of any
/// value in it) and cut fractionally at the window's ends. Sums in f64 in
/// bin order (deterministic). A filter that is NaN, reversed or empty falls
/// back to the rank of the median; no visible pixel gives the adapting
/// luminance (the log-average then).
pub fn meter(stats: &LuminanceStats, filter: PercentileFilter) -> f64 {
    let floor = stats.visibility as f32;
    let first = stats
        .histogram
        .iter()
        .enumerate()
        .position(|(b, _)| bin_range(b).1 > floor)
        .unwrap_or(stats.histogram.len());
    let visible: u64 = stats.histogram[first..].iter().sum();
    if visible == 0 {
        return stats.adapting;
    }
    let n = visible as f64;
    let clamp = |v: f64, d: f64| if v.is_nan() { d } else { v.clamp(0.0, 1.0) };
    let (mut lo, mut hi) = (clamp(filter.low, 0.5), clamp(filter.high, 0.5));
    if hi <= lo {
        // An empty window: one pixel's worth around the middle of it.
        let mid = 0.5 * (lo + hi);
        lo = (mid - 0.5 / n).max(0.0);
        hi = (mid + 0.5 / n).min(1.0);
    }
    let (r0, r1) = (lo * n, hi * n);
    let mut weight = 0.0;
    let mut sum = 0.0;
    let mut below = 0.0;
    for (bin, &c) in stats.histogram.iter().enumerate().skip(first) {
        if below >= r1 {
            break;
        }
        if c == 0 {
            continue;
        }
        let (a, b) = bin_range(bin);
        let count = c as f64;
        let (x0, x1) = (r0.max(below), r1.min(below + count));
        if x1 > x0 {
            weight += x1 - x0;
            sum += (x1 - x0) * 0.5 * (ln(a as f64) + ln(b as f64));
        }
        below += count;
    }
    if weight > 0.0 {
        libm::exp(sum / weight)
    } else {
        stats.adapting
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelight_image::{luminance_stats, StatsOptions};

    #[test]
    fn the_visibility_threshold_is_the_eyes_absolute_threshold() {
        // The statistics' threshold of visibility is the floor of the rods'
        // TVI the eye model uses, and a dark-adapted eye's detection
        // threshold (Ferwerda 1996: rods see first).
        assert_eq!(
            eyelight_image::stats::ROD_ABSOLUTE_THRESHOLD_LOG10,
            eyelight_eye::threshold::ROD_FLOOR_LOG
        );
        let (t, _, _) = eyelight_eye::threshold::threshold(1e-9, 1e-9, 1.0, 1.0);
        let v = eyelight_image::stats::visibility_threshold();
        assert!((t / v - 1.0).abs() < 1e-9, "{t} vs {v}");
    }

    #[test]
    fn void_pixels_do_not_enter_the_stimulus() {
        // A quarter of the frame void: the stimulus is that of the rest,
        // photopic, metered and (from the scotopic statistics) scotopic.
        let mut px = vec![[4.0f32; 3]; 750];
        let rest = Stimulus::from_luminance_stats(
            &luminance_stats(&px, StatsOptions::default()),
            None,
            PercentileFilter::default(),
        );
        px.extend(vec![[0.0f32; 3]; 250]);
        let s = Stimulus::from_luminance_stats(
            &luminance_stats(&px, StatsOptions::default()),
            None,
            PercentileFilter::default(),
        );
        assert!((s.photopic / 4.0 - 1.0).abs() < 1e-9, "{s:?}");
        assert!((s.metered / 4.0 - 1.0).abs() < 0.004, "{s:?}");
        assert_eq!(s, rest);
    }

    #[test]
    fn metering_ignores_the_brightest_and_darkest_tenth() {
        // Of the visible pixels, 80 % at 10 cd/m², 10 % shadows at 0.1 and
        // 10 % lamps at 10⁶; 300 black pixels besides, not part of the
        // adapting field (below the threshold of visibility).
        let mut px = vec![[10.0f32; 3]; 800];
        px.extend(vec![[0.1f32; 3]; 100]);
        px.extend(vec![[0.0f32; 3]; 300]);
        px.extend(vec![[1e6f32; 3]; 100]);
        let stats = luminance_stats(&px, StatsOptions::default());
        assert_eq!(stats.visible, 1000);
        let m = meter(&stats, PercentileFilter::default());
        assert!((m / 10.0 - 1.0).abs() < 0.004, "{m}");
        // The log-average is pulled by the lamps; the meter is not.
        assert!((stats.log_average / 10.0 - 1.0).abs() > 0.1);
        // No finite pixel: δ.
        let nan = luminance_stats(&[[f32::NAN; 3]; 4], StatsOptions::default());
        assert_eq!(meter(&nan, PercentileFilter::default()), nan.delta);
        // A reversed filter meters around its middle rank.
        let r = meter(
            &stats,
            PercentileFilter {
                low: 0.6,
                high: 0.4,
            },
        );
        assert!((r / 10.0 - 1.0).abs() < 0.004, "{r}");
    }
}
