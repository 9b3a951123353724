//! Exact per-pixel accumulation: every sample is added as a fixed-point
//! integer, so the sums of any set of samples are the same integers
//! whatever the order and the grouping of the additions — the samples of
//! one run, or of several runs over disjoint sample ranges added together
//! afterwards ([`Accumulation::absorb`]).
//!
//! A sample value `v` (cd/m², or its square, (cd/m²)²) is held as the
//! integer `round(v · 2⁹⁶)` (round half to even) in 192 bits (three 64-bit
//! limbs, least significant first): a resolution of 2⁻⁹⁶ ≈ 1.3·10⁻²⁹ and
//! room for 2²⁰ samples of up to 2⁷⁶. Each sample's radiance is clamped to
//! [0, [`MAX_SAMPLE`]] (2³⁸ ≈ 2.7·10¹¹ cd/m², 170 times the sun's disc;
//! NaN counts as 0) so that its square fits too. Floating-point addition is
//! not associative (Goldberg, "What every computer scientist should know
//! about floating-point arithmetic", ACM Computing Surveys 23(1), 1991,
//! §4.1), integer addition is.

use crate::render::Noise;

/// The largest sample radiance accumulated, cd/m² (2³⁸).
pub const MAX_SAMPLE: f64 = 274_877_906_944.0;

/// The most samples an accumulation holds (2²⁰: the limbs' headroom).
pub const MAX_SAMPLES: u32 = 1 << 20;

/// Limbs per fixed-point number.
pub const LIMBS: usize = 3;

/// Fixed-point numbers per pixel: the total radiance, its square, the
/// indirect term, its square, three channels each.
pub const PER_PIXEL: usize = 12;

/// A non-negative fixed-point number `n · 2⁻⁹⁶`, `n` in three limbs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fixed(pub [u64; LIMBS]);

impl Fixed {
    /// `round(v · 2⁹⁶)` for `v` in [0, 2⁷⁶] (anything else is clamped).
    pub fn of(v: f64) -> Fixed {
        if v.is_nan() || v <= 0.0 {
            return Fixed::default();
        }
        let v = v.min((1u128 << 76) as f64);
        let bits = v.to_bits();
        let raw_exp = ((bits >> 52) & 0x7ff) as i32;
        let frac = bits & ((1 << 52) - 1);
        // v = m · 2^e exactly.
        let (m, e) = if raw_exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1 << 52), raw_exp - 1075)
        };
        let s = e + 96;
        let mut out = [0u64; LIMBS];
        if s >= 0 {
            let (w, b) = ((s / 64) as usize, (s % 64) as u32);
            out[w] |= m << b;
            if b > 0 && w + 1 < LIMBS {
                out[w + 1] |= m >> (64 - b);
            }
        } else {
            let k = (-s) as u32;
            // m < 2⁵³: shifted right by 64 or more it is below one half.
            if k < 64 {
                let q = m >> k;
                let r = m & ((1u64 << k) - 1);
                let half = 1u64 << (k - 1);
                out[0] = q + u64::from(r > half || (r == half && q & 1 == 1));
            }
        }
        Fixed(out)
    }

    /// `self + other` (the callers' bounds keep it from overflowing; it
    /// wraps rather than panics if they were broken).
    pub fn add(&mut self, other: &Fixed) {
        let mut carry = false;
        for (a, b) in self.0.iter_mut().zip(other.0) {
            let (s1, c1) = a.overflowing_add(b);
            let (s2, c2) = s1.overflowing_add(u64::from(carry));
            *a = s2;
            carry = c1 || c2;
        }
    }

    /// The value as f64 (within a few ulps; the same bits for the same
    /// integer).
    pub fn to_f64(self) -> f64 {
        let [l0, l1, l2] = self.0;
        l2 as f64 * 4_294_967_296.0
            + (l1 as f64 * (1.0 / 4_294_967_296.0) + l0 as f64 * 2f64.powi(-96))
    }
}

/// Per-pixel sums: total radiance and its square, indirect and its square.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sums {
    pub total: [Fixed; 3],
    pub total2: [Fixed; 3],
    pub indirect: [Fixed; 3],
    pub indirect2: [Fixed; 3],
}

impl Sums {
    /// Add one sample's total and indirect radiance.
    pub fn add_sample(&mut self, total: [f32; 3], indirect: [f32; 3]) {
        let clamp = |v: f32| (v as f64).clamp(0.0, MAX_SAMPLE);
        for c in 0..3 {
            let (t, i) = (clamp(total[c]), clamp(indirect[c]));
            // Squares of f32 values are exact in f64 (24 + 24 < 53 bits).
            self.total[c].add(&Fixed::of(t));
            self.total2[c].add(&Fixed::of(t * t));
            self.indirect[c].add(&Fixed::of(i));
            self.indirect2[c].add(&Fixed::of(i * i));
        }
    }

    fn absorb(&mut self, o: &Sums) {
        let pairs = [
            (&mut self.total, &o.total),
            (&mut self.total2, &o.total2),
            (&mut self.indirect, &o.indirect),
            (&mut self.indirect2, &o.indirect2),
        ];
        for (a, b) in pairs {
            for (a, b) in a.iter_mut().zip(b) {
                a.add(b);
            }
        }
    }

    /// The twelve numbers in their stored order.
    fn numbers(&self) -> impl Iterator<Item = &Fixed> {
        self.total
            .iter()
            .chain(&self.total2)
            .chain(&self.indirect)
            .chain(&self.indirect2)
    }

    fn to_f64(a: &[Fixed; 3]) -> [f64; 3] {
        a.map(Fixed::to_f64)
    }
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum AccumulationError {
    #[error("frame size {0}x{1}: must match {2}x{3}")]
    Size(u32, u32, u32, u32),
    #[error("samples {0}..{1}: the samples must be contiguous with {2}..{3}")]
    NotContiguous(u32, u32, u32, u32),
    #[error("samples {0}..{1}: at most {MAX_SAMPLES} samples in all")]
    TooMany(u32, u32),
    #[error("{0} numbers for a {1}x{2} frame: {3} expected")]
    Length(usize, u32, u32, usize),
}

/// The sums of samples `first..first + samples` of every pixel of a frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Accumulation {
    width: u32,
    height: u32,
    first: u32,
    samples: u32,
    sums: Vec<Sums>,
}

impl Accumulation {
    /// No sample yet; the next one is sample `first`.
    pub fn new(width: u32, height: u32, first: u32) -> Accumulation {
        Accumulation {
            width,
            height,
            first,
            samples: 0,
            sums: vec![Sums::default(); width as usize * height as usize],
        }
    }

    /// From the limbs [`Accumulation::limbs`] gave (the pixels row-major,
    /// each pixel's twelve numbers, each number's limbs).
    pub fn from_limbs(
        width: u32,
        height: u32,
        first: u32,
        samples: u32,
        limbs: &[u64],
    ) -> Result<Accumulation, AccumulationError> {
        let pixels = width as usize * height as usize;
        let want = pixels * PER_PIXEL * LIMBS;
        if limbs.len() != want {
            return Err(AccumulationError::Length(limbs.len(), width, height, want));
        }
        if first as u64 + samples as u64 > MAX_SAMPLES as u64 {
            return Err(AccumulationError::TooMany(
                first,
                first.saturating_add(samples),
            ));
        }
        let mut numbers = limbs.chunks_exact(LIMBS).map(|l| Fixed([l[0], l[1], l[2]]));
        let mut three = || [0; 3].map(|_| numbers.next().unwrap_or_default());
        let sums = (0..pixels)
            .map(|_| Sums {
                total: three(),
                total2: three(),
                indirect: three(),
                indirect2: three(),
            })
            .collect();
        Ok(Accumulation {
            width,
            height,
            first,
            samples,
            sums,
        })
    }

    /// Every limb, in the order [`Accumulation::from_limbs`] reads.
    pub fn limbs(&self) -> impl Iterator<Item = u64> + '_ {
        self.sums.iter().flat_map(|s| s.numbers().flat_map(|f| f.0))
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The first sample index held.
    pub fn first(&self) -> u32 {
        self.first
    }

    /// How many samples per pixel are held.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The index after the last sample held.
    pub fn end(&self) -> u32 {
        self.first + self.samples
    }

    pub(crate) fn sums_mut(&mut self) -> &mut [Sums] {
        &mut self.sums
    }

    pub(crate) fn counted(&mut self, spp: u32) {
        self.samples += spp;
    }

    /// Add `other`'s samples, which must follow or precede this one's
    /// without a gap or an overlap. Exact: the result is the accumulation
    /// of one run over both ranges.
    pub fn absorb(&mut self, other: &Accumulation) -> Result<(), AccumulationError> {
        if (other.width, other.height) != (self.width, self.height) {
            return Err(AccumulationError::Size(
                other.width,
                other.height,
                self.width,
                self.height,
            ));
        }
        let first = if other.first == self.end() {
            self.first
        } else if other.end() == self.first {
            other.first
        } else {
            return Err(AccumulationError::NotContiguous(
                other.first,
                other.end(),
                self.first,
                self.end(),
            ));
        };
        for (a, b) in self.sums.iter_mut().zip(&other.sums) {
            a.absorb(b);
        }
        self.first = first;
        self.samples += other.samples;
        Ok(())
    }

    fn per_pixel(&self, f: impl Fn(&Sums, f64) -> [f64; 3]) -> Vec<[f32; 3]> {
        let n = self.samples.max(1) as f64;
        self.sums
            .iter()
            .map(|s| f(s, n).map(|v| v as f32))
            .collect()
    }

    /// The mean radiance per pixel, cd/m² (linear Rec.709), row-major, top
    /// row first.
    pub fn mean(&self) -> Vec<[f32; 3]> {
        self.per_pixel(|s, n| Sums::to_f64(&s.total).map(|v| v / n))
    }

    /// The indirect term alone.
    pub fn indirect(&self) -> Vec<[f32; 3]> {
        self.per_pixel(|s, n| Sums::to_f64(&s.indirect).map(|v| v / n))
    }

    /// The direct term: total minus indirect.
    pub fn direct(&self) -> Vec<[f32; 3]> {
        self.per_pixel(|s, n| {
            let (t, i) = (Sums::to_f64(&s.total), Sums::to_f64(&s.indirect));
            [0, 1, 2].map(|c| (t[c] - i[c]) / n)
        })
    }

    /// The variance of each pixel's mean, (cd/m²)².
    pub fn variance(&self) -> Vec<[f32; 3]> {
        self.per_pixel(|s, n| variance_of_mean(&s.total, &s.total2, n))
    }

    /// The variance of each pixel's indirect mean.
    pub fn indirect_variance(&self) -> Vec<[f32; 3]> {
        self.per_pixel(|s, n| variance_of_mean(&s.indirect, &s.indirect2, n))
    }

    /// The frame's own noise (see [`crate::Reference::noise`]).
    pub fn noise(&self) -> Noise {
        let n = self.samples.max(1) as f64;
        let lum = |v: [f64; 3]| 0.2126390059 * v[0] + 0.7151686788 * v[1] + 0.0721923154 * v[2];
        let mut mean = 0.0;
        let mut var = 0.0;
        let mut rel: Vec<f64> = Vec::new();
        for s in &self.sums {
            let m = lum(Sums::to_f64(&s.total).map(|v| v / n));
            // Var(Y) ≤ (Σ w_c σ_c)² (channels may correlate): the bound.
            let sd: f64 = {
                let v = variance_of_mean(&s.total, &s.total2, n);
                0.2126390059 * v[0].sqrt() + 0.7151686788 * v[1].sqrt() + 0.0721923154 * v[2].sqrt()
            };
            mean += m;
            var += sd * sd;
            if m > 0.0 {
                rel.push(sd / m);
            }
        }
        let pixels = self.sums.len() as f64;
        rel.sort_by(f64::total_cmp);
        Noise {
            frame_relative_error: if mean > 0.0 { var.sqrt() / mean } else { 0.0 },
            median_pixel_relative_error: rel.get(rel.len() / 2).copied().unwrap_or(0.0),
            mean_luminance: mean / pixels,
        }
    }
}

/// The unbiased sample variance over `n` samples divided by `n`, from the
/// sums of the values and of their squares (0 with fewer than two samples).
fn variance_of_mean(sum: &[Fixed; 3], sum2: &[Fixed; 3], n: f64) -> [f64; 3] {
    let (sum, sum2) = (Sums::to_f64(sum), Sums::to_f64(sum2));
    [0, 1, 2].map(|c| {
        if n < 2.0 {
            return 0.0;
        }
        let m = sum[c] / n;
        ((sum2[c] - n * m * m) / (n - 1.0)).max(0.0) / n
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_holds_powers_of_two_and_rounds_half_to_even() {
        assert_eq!(Fixed::of(1.0).0, [0, 1 << 32, 0]);
        assert_eq!(Fixed::of(2f64.powi(-96)).0, [1, 0, 0]);
        assert_eq!(Fixed::of(2f64.powi(70)).0, [0, 0, 1 << 38]);
        // 1.5 · 2⁻⁹⁶ rounds to 2, 2.5 · 2⁻⁹⁶ to 2, 0.5 · 2⁻⁹⁶ to 0.
        assert_eq!(Fixed::of(1.5 * 2f64.powi(-96)).0, [2, 0, 0]);
        assert_eq!(Fixed::of(2.5 * 2f64.powi(-96)).0, [2, 0, 0]);
        assert_eq!(Fixed::of(0.5 * 2f64.powi(-96)).0, [0, 0, 0]);
        assert_eq!(Fixed::of(f64::NAN).0, [0; 3]);
        assert_eq!(Fixed::of(-1.0).0, [0; 3]);
        for v in [0.1, 3.25e-7, 1234.5678, 6.02e20] {
            let back = Fixed::of(v).to_f64();
            assert!((back - v).abs() <= 4.0 * f64::EPSILON * v, "{v} → {back}");
        }
    }

    #[test]
    fn additions_carry_across_limbs_in_any_order() {
        let vals = [1e-20, 3.0e9, 0.7, 5e-3, 1e15, 2f64.powi(-60)];
        let sum = |order: &[usize]| {
            let mut a = Fixed::default();
            for &i in order {
                a.add(&Fixed::of(vals[i]));
            }
            a
        };
        assert_eq!(sum(&[0, 1, 2, 3, 4, 5]), sum(&[5, 3, 1, 4, 0, 2]));
        let mut a = Fixed([u64::MAX, u64::MAX, 0]);
        a.add(&Fixed([1, 0, 0]));
        assert_eq!(a.0, [0, 0, 1]);
    }
}
