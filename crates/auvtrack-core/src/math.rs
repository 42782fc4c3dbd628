//! Elementary functions and the small helpers the spec defines (wrap, sign,
//! sinc, sat).
//!
//! The transcendental functions (sin, cos, tan, asin, atan2, exp, log) come from
//! the pure-Rust [`libm`] crate (musl's algorithms, errors below one ulp)
//! with or without the `std` feature. Why not the platform's: the numbers
//! are then the same on every platform and C library, and on the paper run
//! they are also cheaper than glibc's, whose calls go through the PLT and
//! save and restore the rounding mode (measured with callgrind on
//! `examples/paper_run adrc`; the counts are in the book's performance
//! chapter). `sqrt` and `floor` are exact
//! operations, identical from either source; with `std` they are the `f64`
//! methods (one instruction for `sqrt`).

pub use libm::{asin, atan, atan2, cos, exp, log, sin, tan, tanh};

/// (sin x, cos x) in one call.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(feature = "std")]
mod exact {
    /// `f64::sqrt` (correctly rounded, as IEEE 754 requires).
    #[inline]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    /// `f64::floor`.
    #[inline]
    pub fn floor(x: f64) -> f64 {
        x.floor()
    }
}

#[cfg(not(feature = "std"))]
mod exact {
    pub use libm::{floor, sqrt};
}

pub use exact::{floor, sqrt};

use core::f64::consts::PI;

/// Wrap an angle with `((a + π) mod 2π) − π` and a floor-based modulo
/// (docs/model.md §1; the same as NumPy's `%`). The result lies in [−π, π): the
/// spec's prose says (−π, π], which differs only at the single point π; the
/// formula is what the reference run used, so the formula wins.
#[inline]
pub fn wrap(a: f64) -> f64 {
    let two_pi = 2.0 * PI;
    let s = a + PI;
    // Most angles are already in range: then floor(s / 2π) = 0 and the
    // formula is exactly s − π, without the floor (a library call on
    // baseline x86-64).
    if (0.0..two_pi).contains(&s) {
        return s - PI;
    }
    s - two_pi * floor(s / two_pi) - PI
}

/// Largest |δ| for which [`small_angle_sin_cos`] answers.
pub const SMALL_ANGLE: f64 = 1.0 / 16.0;

/// (sin δ, cos δ) for a small increment |δ| ≤ [`SMALL_ANGLE`] from the
/// Taylor series (to δ⁹ and δ⁸), or `None` for a larger or non-finite δ.
///
/// Why: the RK4 stages move θ and ψ by a few milliradians, so their sines
/// follow from those of the step's start by angle addition with this
/// increment, which costs a dozen multiplications instead of two libm
/// calls. For |δ| ≤ 1/16 the first omitted terms are below δ¹¹/11! ≈ 4e-21
/// and δ¹⁰/10! ≈ 3e-19, far under one ulp of the results; the Horner sums
/// round to within an ulp of the exact values.
#[inline]
pub fn small_angle_sin_cos(d: f64) -> Option<(f64, f64)> {
    // One comparison, which NaN fails too.
    if !matches!(
        d.abs().partial_cmp(&SMALL_ANGLE),
        Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
    ) {
        return None;
    }
    // Horner in δ² with the coefficients ±1/n! (multiplications, not
    // divisions: a division costs several times a multiplication).
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const S9: f64 = 1.0 / 362_880.0;
    const C2: f64 = -1.0 / 2.0;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40_320.0;
    let d2 = d * d;
    let sin = d + d * d2 * (S3 + d2 * (S5 + d2 * (S7 + d2 * S9)));
    let cos = 1.0 + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * C8)));
    Some((sin, cos))
}

/// `sign` with `sign(0) = 0` (docs/model.md §9), and 0 for NaN.
///
/// `fhan` calls it seven times per TD update: the unit magnitude given the
/// sign bit of `x` (a bit operation) unless `x` is ±0 or NaN, which give +0.
#[inline]
pub fn sign(x: f64) -> f64 {
    if x == 0.0 || x.is_nan() {
        0.0
    } else {
        1.0f64.copysign(x)
    }
}

/// `sin(x)/x` with the value 1 for |x| < 1e-8 (docs/model.md §13, steps 4–5).
#[inline]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { sin(x) / x }
}

/// Unit saturation `max(−1, min(1, x))` (docs/model.md §14 boundary layer).
#[inline]
pub fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loop takes sin θ for the logged D from the attitude's
    /// `sin_cos`, where it used `sin`: the two must agree bit for bit,
    /// also between sincos's tiny-argument bound 2⁻²⁷·√2 and sin's 2⁻²⁶
    /// (sincos evaluates its kernel there, sin returns x, and the kernel's
    /// x³/6 is below half an ulp of x), and past π/4 where both reduce
    /// the argument.
    #[test]
    fn sin_cos_gives_the_bits_of_sin() {
        let tiny = (-30..=-24).map(|e| 2f64.powi(e) * 1.1);
        let grid = (-4000..=4000).map(|i| f64::from(i) * 0.00173);
        for x in tiny.clone().chain(tiny.map(|x| -x)).chain(grid) {
            assert_eq!(sin_cos(x).0.to_bits(), sin(x).to_bits(), "x = {x:e}");
        }
        assert_eq!(sin_cos(-0.0).0.to_bits(), sin(-0.0).to_bits());
    }

    #[test]
    fn wrap_maps_into_half_open_interval() {
        assert_eq!(wrap(0.0), 0.0);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-15);
        assert!(
            (wrap(PI) + PI).abs() < 1e-15,
            "π maps to −π like NumPy's floor-mod"
        );
        for k in -5..=5 {
            let a = 0.3 + 2.0 * PI * f64::from(k);
            assert!((wrap(a) - 0.3).abs() < 1e-12);
        }
        // The in-range shortcut is the formula, bit for bit.
        let formula = |a: f64| {
            let s = a + PI;
            s - 2.0 * PI * floor(s / (2.0 * PI)) - PI
        };
        for i in -4000..=4000 {
            let a = f64::from(i) * 1e-3 * PI;
            assert_eq!(wrap(a).to_bits(), formula(a).to_bits(), "a = {a}");
        }
    }

    #[test]
    fn sinc_is_continuous_at_zero() {
        assert_eq!(sinc(0.0), 1.0);
        assert!((sinc(1e-7) - 1.0).abs() < 1e-14);
        assert!((sinc(PI)).abs() < 1e-15);
    }

    #[test]
    fn small_angle_series_matches_libm_to_an_ulp() {
        for i in -1000..=1000 {
            let d = SMALL_ANGLE * f64::from(i) / 1000.0;
            let (s, c) = small_angle_sin_cos(d).unwrap();
            let (es, ec) = sin_cos(d);
            assert!((s - es).abs() <= 2.0 * f64::EPSILON * es.abs(), "sin {d}");
            assert!((c - ec).abs() <= 2.0 * f64::EPSILON, "cos {d}");
        }
        assert_eq!(small_angle_sin_cos(0.0), Some((0.0, 1.0)));
        assert_eq!(small_angle_sin_cos(SMALL_ANGLE * 1.01), None);
        assert_eq!(small_angle_sin_cos(f64::NAN), None);
    }

    #[test]
    fn sign_and_sat() {
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-0.0), 0.0);
        assert_eq!(sign(-2.0), -1.0);
        assert_eq!(sign(3e-300), 1.0);
        assert_eq!(sign(f64::NAN), 0.0);
        // The values, bit for bit: +0 for both zeros and NaN, ±1 otherwise.
        for (x, expected) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (f64::NAN, 0.0),
            (-f64::NAN, 0.0),
            (f64::INFINITY, 1.0),
            (f64::NEG_INFINITY, -1.0),
            (-5e-324, -1.0),
            (5e-324, 1.0),
            (-1e300, -1.0),
        ] {
            assert_eq!(sign(x).to_bits(), f64::to_bits(expected), "sign({x:e})");
        }
        // Any bit pattern: the definition, 1 above 0, −1 below, else +0.
        let mut bits: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..100_000 {
            bits = bits.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let x = f64::from_bits(bits);
            let definition = if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            };
            assert_eq!(sign(x).to_bits(), f64::to_bits(definition), "sign({x:e})");
        }
        assert_eq!(sat(3.0), 1.0);
        assert_eq!(sat(-0.25), -0.25);
    }
}
