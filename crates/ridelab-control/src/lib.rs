//! Controllers for active suspensions, `no_std` and allocation-free, so the same code
//! runs in a simulator and on a microcontroller.
//!
//! - [`quarter_car`]: the quarter car's (and each corner's) laws on the measurement
//!   `[ys, ẏs, yus, ẏus]` with one command — sliding mode (SMC, super-twisting), sky-hook,
//!   passive — and their lane banks; re-exported here.
//! - [`lqr`]: static state feedback `ū = −K·m` on `N` measured states ([`Lqr`]; the quarter
//!   car's is `Lqr<4>`), the one state-feedback formula.
//! - [`mimo`]: controllers of plants of any shape, `P` measured signals in and `M`
//!   commands out ([`mimo::MultiController`]), and their lane banks
//!   ([`mimo::MultiLanes`], [`mimo::PackedMultiLanes`]): the quarter car's laws per
//!   corner, state feedback through a state recovery.
//! - [`estimator`]: a steady-state Kalman filter of `N` states on `P` measured signals
//!   ([`Kalman`], current-estimate form), for laws that run on what a car measures.
//! - [`reference_model`]: a sky-hook body for the sliding-mode laws to track (docs/model.md §17).
//! - [`real`]: the numbers the laws are written for (`f64`, or lanes packed in SIMD
//!   registers), so that every lane of a bank gets the bits of the scalar law.
//!
//! All quantities are SI: m, s, kg, N, N/m, N·s/m.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod estimator;
pub mod lqr;
pub mod mimo;
pub mod quarter_car;
pub mod real;
pub mod reference_model;

pub use estimator::Kalman;
pub use lqr::Lqr;
pub use quarter_car::{
    lanes, sliding_and_equivalent, sliding_and_equivalent_of, sliding_equivalent_and_suspension_of,
    sliding_terms, sliding_variable, sliding_variable_of, stability, AnyController, Controller,
    Measurement, NominalModel, Passive, Reference, Signals, Skyhook, Smc, Stability, SuperTwisting,
    Switching,
};
pub use real::Real;
pub use reference_model::SkyhookReference;

/// Correctly rounded `√x` (IEEE 754): `std`'s intrinsic when available (it vectorises),
/// else `libm`'s; both give the same bits.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        std::primitive::f64::sqrt(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// `a·b + c` with one rounding (IEEE 754 fused multiply-add): `std`'s intrinsic when
/// available (one instruction on processors with FMA), else `libm`'s; both are correctly
/// rounded, so they give the same bits.
#[inline(always)]
pub fn mul_add(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        std::primitive::f64::mul_add(a, b, c)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::fma(a, b, c)
    }
}

/// `sign(x)` with `sign(0) = 0` (and `sign(NaN) = 0`).
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Why a controller's parameters were rejected by its constructor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError {
    /// A parameter is NaN or infinite.
    NotFinite(&'static str),
    /// Entry `.1` of the array parameter `.0` is NaN or infinite.
    NotFiniteEntry(&'static str, usize),
    /// A parameter that must be `> 0` is not.
    NotPositive(&'static str),
    /// A parameter that must be `>= 0` is negative.
    Negative(&'static str),
    /// Controllers gathered into lanes disagree on what they must share.
    LaneMismatch(&'static str),
}

impl core::fmt::Display for ParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotFinite(p) => write!(f, "`{p}` must be a finite number"),
            Self::NotFiniteEntry(p, i) => write!(f, "`{p}[{i}]` must be a finite number"),
            Self::NotPositive(p) => write!(f, "`{p}` must be > 0"),
            Self::Negative(p) => write!(f, "`{p}` must be >= 0"),
            Self::LaneMismatch(what) => write!(f, "lanes: {what}"),
        }
    }
}

#[cfg(feature = "std")]
extern crate std;
#[cfg(feature = "std")]
impl std::error::Error for ParamError {}

pub(crate) fn check_positive(name: &'static str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        Err(ParamError::NotFinite(name))
    } else if v <= 0.0 {
        Err(ParamError::NotPositive(name))
    } else {
        Ok(())
    }
}

pub(crate) fn check_non_negative(name: &'static str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        Err(ParamError::NotFinite(name))
    } else if v < 0.0 {
        Err(ParamError::Negative(name))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_is_zero_at_zero() {
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-0.0), 0.0);
        assert_eq!(sign(1e-300), 1.0);
        assert_eq!(sign(-1e-300), -1.0);
        assert_eq!(sign(f64::NAN), 0.0);
    }
}
