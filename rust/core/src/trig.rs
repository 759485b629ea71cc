//! Sine and cosine in plain IEEE arithmetic (add, sub, mul; no library call, no branch), for the
//! moving load's contact geometry (docs/physics.md §6).
//!
//! The scalar path evaluates [`sin_cos`] one value at a time; the lane kernel evaluates
//! [`sin_cos_row`], the same operations in the same order on eight values, which the compiler turns
//! into vector instructions. Rust never fuses a multiply and an add on its own, so both give the
//! same bits, on every instruction set: that is the point of this module (the C library's `sin` has
//! no vector form with its bits).
//!
//! The method: x is reduced to r in [−π, π] by the nearest multiple of 2π (2π in two parts, so that
//! k·2π is exact for |x| < 10⁶ rad), then sin and cos of r/2 (|r/2| ≤ π/2) come from their Taylor
//! series to the 21st and 22nd power (the first term left out is below 2·10⁻¹⁸), and the double-angle
//! formulas give sin r = 2 sin(r/2) cos(r/2), cos r = 1 − 2 sin²(r/2). Absolute error a few units in
//! the last place of 1; a non-finite x gives NaN.

use crate::lanes::{Row, LANES};

/// 2π to 32 bits: k·TWO_PI_HI is exact for |k| < 2²¹.
const TWO_PI_HI: f64 = 6.283_185_306_936_502_5;
/// 2π − TWO_PI_HI.
const TWO_PI_LO: f64 = 2.430_840_202_602_477e-10;
const INV_TWO_PI: f64 = 0.159_154_943_091_895_35;
/// 1.5·2⁵²: adding and subtracting it rounds a value below 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// 1/k! for the series of sin (odd k) and cos (even k), k = 2..=22.
const INV_FACTORIAL: [f64; 21] = [
    0.5,
    0.166_666_666_666_666_66,
    0.041_666_666_666_666_664,
    0.008_333_333_333_333_333,
    0.001_388_888_888_888_889,
    0.000_198_412_698_412_698_4,
    2.480_158_730_158_73e-5,
    2.755_731_922_398_589_3e-6,
    2.755_731_922_398_589e-7,
    2.505_210_838_544_172e-8,
    2.087_675_698_786_81e-9,
    1.605_904_383_682_161_3e-10,
    1.147_074_559_772_972_5e-11,
    7.647_163_731_819_816e-13,
    4.779_477_332_387_385e-14,
    2.811_457_254_345_520_6e-15,
    1.561_920_696_858_622_5e-16,
    8.220_635_246_624_33e-18,
    4.110_317_623_312_165e-19,
    1.957_294_106_339_126_3e-20,
    8.896_791_392_450_574e-22,
];

/// The coefficient of h^k in the series (k = 2..=22), its sign included.
#[inline(always)]
fn term(k: usize) -> f64 {
    let c = INV_FACTORIAL[k - 2];
    // sin: h − h³/3! + h⁵/5! …; cos: 1 − h²/2! + h⁴/4! …
    if (k / 2) % 2 == 1 {
        -c
    } else {
        c
    }
}

/// x − 2πk with k the nearest integer to x/2π: an angle in [−π, π] (to rounding).
#[inline(always)]
pub fn reduce(x: f64) -> f64 {
    let k = (x * INV_TWO_PI + ROUNDER) - ROUNDER;
    (x - k * TWO_PI_HI) - k * TWO_PI_LO
}

/// (sin x, cos x).
///
/// ```
/// use tyre_ring_core::trig::sin_cos;
/// for x in [0.0, 0.3, -2.0, 3.1, 40.0, -1234.5] {
///     let (s, c) = sin_cos(x);
///     assert!((s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15);
/// }
/// ```
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let h = 0.5 * reduce(x);
    let u = h * h;
    let mut c = term(22);
    let mut k = 20;
    while k >= 2 {
        c = c * u + term(k);
        k -= 2;
    }
    let sin_h = half_sin(h, u);
    let cos_h = 1.0 + u * c;
    (2.0 * sin_h * cos_h, 1.0 - 2.0 * (sin_h * sin_h))
}

/// cos x, the bits of [`sin_cos`]`(x).1` with half the work (cos x = 1 − 2 sin²(x/2)).
///
/// ```
/// use tyre_ring_core::trig::{cos, sin_cos};
/// assert_eq!(cos(2.5).to_bits(), sin_cos(2.5).1.to_bits());
/// ```
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    let h = 0.5 * reduce(x);
    let sin_h = half_sin(h, h * h);
    1.0 - 2.0 * (sin_h * sin_h)
}

/// sin h for |h| ≤ π/2, u = h²: Horner from the highest power, h·(1 + u·(−1/3! + u·(1/5! + …))).
#[inline(always)]
fn half_sin(h: f64, u: f64) -> f64 {
    let mut s = term(21);
    let mut k = 19;
    while k >= 3 {
        s = s * u + term(k);
        k -= 2;
    }
    h + h * (u * s)
}

/// [`sin_cos`] of each lane: the same operations, so the same bits as eight scalar calls.
#[inline(always)]
pub fn sin_cos_row(x: &Row) -> (Row, Row) {
    let mut s = [0.0; LANES];
    let mut c = [0.0; LANES];
    for l in 0..LANES {
        (s[l], c[l]) = sin_cos(x[l]);
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_library_to_a_few_ulp() {
        let mut worst = 0.0f64;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.37e-3;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 2e-15, "worst {worst:e}");
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for i in -1000..=1000 {
            let x = i as f64 * 0.0137;
            assert_eq!(cos(x).to_bits(), sin_cos(x).1.to_bits());
        }
    }

    #[test]
    fn the_row_gives_the_scalar_bits() {
        let x: Row = std::array::from_fn(|l| (l as f64 - 3.5) * 7.77);
        let (s, c) = sin_cos_row(&x);
        for l in 0..LANES {
            let (sl, cl) = sin_cos(x[l]);
            assert_eq!(
                (s[l].to_bits(), c[l].to_bits()),
                (sl.to_bits(), cl.to_bits())
            );
        }
    }
}
