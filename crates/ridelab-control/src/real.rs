//! The numbers the control laws are written for: `f64`, or several lanes of a bank packed
//! in one SIMD register (the simulator's vector types implement [`Real`] too).
//!
//! A law written once over [`Real`] gives, lane for lane, the same bits in every
//! representation, provided each method is the same IEEE 754 operation: `+ − × ÷` and
//! [`Real::sqrt`] correctly rounded, [`Real::mul_add`] one rounding, and the
//! comparisons of [`Real::sign`] and [`Real::clamp_unit`] as spelled out below.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real number, or a vector of them operated on lane by lane.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// `|x|`.
    fn abs(self) -> Self;
    /// `√x`, correctly rounded.
    fn sqrt(self) -> Self;
    /// `self·b + c` with one rounding.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `1` where `x > 0`, `−1` where `x < 0`, else `0` (also for NaN).
    fn sign(self) -> Self;
    /// `−1` where `x < −1`, `1` where `x > 1`, else `x` (NaN stays NaN): `f64::clamp(x, −1, 1)`.
    fn clamp_unit(self) -> Self;
    /// `−l` where `x < −l`, `l` where `x > l`, else `x`, for `l = limit > 0` (NaN stays
    /// NaN): `f64::clamp(x, −l, l)`, the actuator's saturation.
    fn clamp_sym(self, limit: Self) -> Self;
    /// `count + 1` where `x < 0`, else `count` (also for NaN): counts, exact up to 2⁵³.
    fn count_negative(self, count: Self) -> Self;
    /// The running maximum: `running` where `running > x`, else `x` — so a NaN `x`
    /// gives NaN, and a NaN `running` gives `x` (the operand order of x86's `maxpd`).
    fn peak(self, running: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        crate::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        crate::mul_add(self, b, c)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        crate::sign(self)
    }
    #[inline(always)]
    fn clamp_unit(self) -> Self {
        self.clamp(-1.0, 1.0)
    }
    #[inline(always)]
    fn clamp_sym(self, limit: Self) -> Self {
        if self < -limit {
            -limit
        } else if self > limit {
            limit
        } else {
            self
        }
    }
    #[inline(always)]
    fn count_negative(self, count: Self) -> Self {
        if self < 0.0 {
            count + 1.0
        } else {
            count
        }
    }
    #[inline(always)]
    fn peak(self, running: Self) -> Self {
        if running > self {
            running
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_is_the_scalar_operations() {
        assert_eq!(Real::sign(-0.5), -1.0);
        assert_eq!(Real::sign(0.0), 0.0);
        assert_eq!(Real::sign(f64::NAN), 0.0);
        assert_eq!(2.0f64.clamp_unit(), 1.0);
        assert_eq!((-3.0f64).clamp_unit(), -1.0);
        assert!(f64::NAN.clamp_unit().is_nan());
        assert_eq!((-1e-300f64).count_negative(2.0), 3.0);
        assert_eq!((-0.0f64).count_negative(2.0), 2.0);
        assert_eq!(f64::NAN.count_negative(2.0), 2.0);
        assert_eq!(1.0f64.peak(2.0), 2.0);
        assert_eq!(3.0f64.peak(2.0), 3.0);
        assert!(f64::NAN.peak(2.0).is_nan());
        assert_eq!(1.0f64.peak(f64::NAN), 1.0);
        // one rounding: 0.1·10 − 1 is exactly 2^-54·… ≠ 0 with fma, 0 without
        assert_ne!(Real::mul_add(0.1, 10.0, -1.0), 0.1 * 10.0 - 1.0);
    }
}
