//! Double-double arithmetic: a value as the unevaluated sum `hi + lo` of two `f64`s
//! with `|lo| <= ulp(hi) / 2`, about 106 bits of precision. Used where `f64` cannot
//! decide: the exact Dubins fallback of [`crate::dubins`].
//!
//! The building blocks are the error-free transformations (Knuth's two-sum and the
//! fused multiply-add two-product); addition, multiplication, division and square
//! root follow the classic algorithms (Dekker 1971; Bailey's QD library), each with a
//! relative error of a few units of 2^-106. `sin_cos` reduces its argument by π/2
//! held in three `f64`s and sums the Taylor series in double-double.

use std::ops::{Add, Mul, Neg, Sub};

/// `hi + lo`, with `|lo| <= ulp(hi) / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dd {
    pub(crate) hi: f64,
    pub(crate) lo: f64,
}

/// `a + b` exactly, as `s + e` with `s = fl(a + b)`.
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a + b` exactly when `|a| >= |b|`.
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// `a * b` exactly, as `p + e` with `p = fl(a * b)` (no overflow or underflow).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub(crate) const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub(crate) const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    /// An `f64`, exactly.
    #[inline]
    pub(crate) fn new(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// `a + b` exactly.
    #[inline]
    pub(crate) fn sum(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_sum(a, b);
        Dd { hi, lo }
    }

    /// `a * b` exactly.
    #[inline]
    pub(crate) fn product(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_prod(a, b);
        Dd { hi, lo }
    }

    /// The nearest `f64`.
    #[inline]
    pub(crate) fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    pub(crate) fn is_finite(self) -> bool {
        self.hi.is_finite() && self.lo.is_finite()
    }

    /// `self * f`, for an `f64` factor.
    #[inline]
    pub(crate) fn scale(self, f: f64) -> Dd {
        let (p, e) = two_prod(self.hi, f);
        let (hi, lo) = quick_two_sum(p, e + self.lo * f);
        Dd { hi, lo }
    }

    /// `self / other`.
    pub(crate) fn div(self, other: Dd) -> Dd {
        let q1 = self.hi / other.hi;
        let r = self - other.scale(q1);
        let q2 = r.hi / other.hi;
        let r = r - other.scale(q2);
        let q3 = r.hi / other.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::new(q3)
    }

    /// The square root (zero for zero; NaN below zero).
    pub(crate) fn sqrt(self) -> Dd {
        if self.hi <= 0.0 {
            return if self.hi == 0.0 { Dd::ZERO } else { Dd::new(f64::NAN) };
        }
        // One Newton step from the f64 root doubles its 53 bits.
        let s = self.hi.sqrt();
        let r = self - Dd::product(s, s);
        let (hi, lo) = quick_two_sum(s, r.hi / (2.0 * s));
        Dd { hi, lo }
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, o: Dd) -> Dd {
        // The accurate ("IEEE") addition: both parts summed without loss.
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, o: Dd) -> Dd {
        self + (-o)
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd { hi: -self.hi, lo: -self.lo }
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let (hi, lo) = quick_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi));
        Dd { hi, lo }
    }
}

/// π/2 as the sum of three `f64`s (to about 160 bits).
const PIO2: [f64; 3] = [std::f64::consts::FRAC_PI_2, 6.123233995736766e-17, -1.4973849048591698e-33];

/// Arguments up to this size are reduced in double-double; above it, `sin_cos`
/// falls back to `f64` (the reduction's multiple of π/2 no longer fits the scheme).
pub(crate) const SIN_COS_MAX: f64 = 1.0e15;

/// `1/n!` for `n = 1..=29`, each as the double-double nearest to it.
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const INV_FACTORIAL: [Dd; 29] = [
    Dd { hi: 1.0, lo: 0.0 },                                        // 1/1!
    Dd { hi: 0.5, lo: 0.0 },                                        // 1/2!
    Dd { hi: 0.16666666666666666, lo: 9.25185853854297e-18 },       // 1/3!
    Dd { hi: 0.041666666666666664, lo: 2.3129646346357427e-18 },    // 1/4!
    Dd { hi: 0.008333333333333333, lo: 1.1564823173178714e-19 },    // 1/5!
    Dd { hi: 0.001388888888888889, lo: -5.300543954373577e-20 },    // 1/6!
    Dd { hi: 0.0001984126984126984, lo: 1.7209558293420705e-22 },   // 1/7!
    Dd { hi: 2.48015873015873e-05, lo: 2.1511947866775882e-23 },    // 1/8!
    Dd { hi: 2.7557319223985893e-06, lo: -1.858393274046472e-22 },  // 1/9!
    Dd { hi: 2.755731922398589e-07, lo: 2.3767714622250297e-23 },   // 1/10!
    Dd { hi: 2.505210838544172e-08, lo: -1.448814070935912e-24 },   // 1/11!
    Dd { hi: 2.08767569878681e-09, lo: -1.20734505911326e-25 },     // 1/12!
    Dd { hi: 1.6059043836821613e-10, lo: 1.2585294588752098e-26 },  // 1/13!
    Dd { hi: 1.1470745597729725e-11, lo: 2.0655512752830745e-28 },  // 1/14!
    Dd { hi: 7.647163731819816e-13, lo: 7.03872877733453e-30 },     // 1/15!
    Dd { hi: 4.779477332387385e-14, lo: 4.399205485834081e-31 },    // 1/16!
    Dd { hi: 2.8114572543455206e-15, lo: 1.6508842730861433e-31 },  // 1/17!
    Dd { hi: 1.5619206968586225e-16, lo: 1.1910679660273754e-32 },  // 1/18!
    Dd { hi: 8.22063524662433e-18, lo: 2.2141894119604265e-34 },    // 1/19!
    Dd { hi: 4.110317623312165e-19, lo: 1.4412973378659527e-36 },   // 1/20!
    Dd { hi: 1.9572941063391263e-20, lo: -1.3643503830087908e-36 }, // 1/21!
    Dd { hi: 8.896791392450574e-22, lo: -7.911402614872376e-38 },   // 1/22!
    Dd { hi: 3.868170170630684e-23, lo: -8.843177655482344e-40 },   // 1/23!
    Dd { hi: 1.6117375710961184e-24, lo: -3.6846573564509766e-41 }, // 1/24!
    Dd { hi: 6.446950284384474e-26, lo: -1.9330404233703465e-42 },  // 1/25!
    Dd { hi: 2.4795962632247976e-27, lo: -1.2953730964765229e-43 }, // 1/26!
    Dd { hi: 9.183689863795546e-29, lo: 1.4303150396787322e-45 },   // 1/27!
    Dd { hi: 3.279889237069838e-30, lo: 1.5117542744029879e-46 },   // 1/28!
    Dd { hi: 1.1309962886447716e-31, lo: 1.0498015412959506e-47 },  // 1/29!
];

/// `(sin x, cos x)` in double-double for `|x| <= SIN_COS_MAX`: the argument reduced by
/// the nearest multiple `k` of π/2 (each `k · PIO2[i]` an exact product), then the
/// Taylor polynomials of both on `|t| <= π/4` to degree 29 and 28 by Horner's rule
/// (the first term left out is below 2^-110 of the result). Larger arguments get the
/// `f64` values.
pub(crate) fn sin_cos(x: Dd) -> (Dd, Dd) {
    if x.hi.is_nan() || x.hi.abs() > SIN_COS_MAX {
        let (s, c) = x.hi.sin_cos();
        return (Dd::new(s), Dd::new(c));
    }
    let k = (x.hi / PIO2[0]).round();
    let t = x - Dd::product(k, PIO2[0]) - Dd::product(k, PIO2[1]) - Dd::new(k * PIO2[2]);
    let t2 = -(t * t);
    // sin t = t (1 - t²/3! + t⁴/5! - ...), cos t = 1 - t²/2! + t⁴/4! - ...: in -t².
    let (mut sin, mut cos) = (INV_FACTORIAL[28], INV_FACTORIAL[27]);
    for j in (0..14).rev() {
        sin = sin * t2 + INV_FACTORIAL[2 * j];
        cos = cos * t2 + if j == 0 { Dd::ONE } else { INV_FACTORIAL[2 * j - 1] };
    }
    let sin = sin * t;
    match (k as i64).rem_euclid(4) {
        0 => (sin, cos),
        1 => (cos, -sin),
        2 => (-sin, -cos),
        _ => (-cos, sin),
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    #[test]
    fn products_and_sums_are_exact() {
        let a = 1.0 + f64::EPSILON;
        let p = Dd::product(a, a);
        // (1 + e)^2 = 1 + 2e + e^2: the e^2 survives in lo.
        assert_eq!(p.hi, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(p.lo, f64::EPSILON * f64::EPSILON);
        let s = Dd::sum(1.0, 1e-30);
        assert_eq!((s.hi, s.lo), (1.0, 1e-30));
    }

    #[test]
    fn division_and_root_invert_multiplication() {
        let x = Dd::sum(2.0, 1e-20);
        let r = x.sqrt();
        let back = r * r - x;
        assert!(back.hi.abs() < 1e-31, "{back:?}");
        let q = Dd::ONE.div(Dd::new(3.0));
        let back = q.scale(3.0) - Dd::ONE;
        assert!(back.hi.abs() < 1e-31, "{back:?}");
    }

    #[test]
    fn sin_cos_is_accurate_far_below_f64() {
        // sin^2 + cos^2 = 1 to double-double precision, over many quadrants.
        for i in -400..400 {
            let x = Dd::new(f64::from(i) * 0.37 + 1e-3);
            let (s, c) = sin_cos(x);
            let one = s * s + c * c - Dd::ONE;
            assert!(one.hi.abs() < 1e-30, "x = {}: {one:?}", x.hi);
            let (fs, fc) = x.hi.sin_cos();
            assert!((s.to_f64() - fs).abs() <= 2.0 * f64::EPSILON && (c.to_f64() - fc).abs() <= 2.0 * f64::EPSILON);
        }
        // cos(fl(π/2)) is the gap between π/2 and its f64: 6.123233995736766e-17.
        let (s, c) = sin_cos(Dd::new(std::f64::consts::FRAC_PI_2));
        assert_eq!(s.to_f64(), 1.0);
        assert!((c.hi - 6.123233995736766e-17).abs() < 1e-32);
        // sin of a tiny argument is the argument.
        let (s, c) = sin_cos(Dd::new(1e-20));
        assert_eq!((s.hi, c.hi), (1e-20, 1.0));
    }
}
