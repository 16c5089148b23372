//! The physical world of ridelab: the quarter-car and half-car plants, road profiles and
//! disturbance forces. `no_std` (with `alloc` for tabulated roads), SI units throughout.
//!
//! - [`quarter_car`]: the plant of the paper's eqs. 30–34 as a linear state-space model.
//! - [`half_car`]: the pitch-plane half car (heave, pitch, two axles; docs/model.md §14).
//! - [`full_car`]: the full car (heave, pitch, roll, four corners; SPEC §16).
//! - [`plant`]: the plant as data — `N` states, `M` held commands, exogenous channels and
//!   output rows ([`MimoPlant`]; the quarter car's [`LinearPlant`] is `M = 1`).
//! - [`signal`]: the [`Signal`] trait shared by roads and disturbances — a scalar function
//!   of time that also tells its breakpoints and its closed form between them, so that a
//!   simulator can integrate the plant exactly; [`Delayed`], a signal seen a fixed time
//!   later (the half car's rear road).
//! - [`road`]: `flat`, `bump`, `sine`, `step`, tabulated (`csv`) and ISO 8608 random roads.
//! - [`disturbance`]: the sinusoidal disturbance force of the paper's §IV.
//! - [`car_signal`]: the signals a car can measure ([`CarSignal`]), for an estimator.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

extern crate alloc;

pub mod car_signal;
pub mod disturbance;
pub mod full_car;
pub mod half_car;
pub mod iso2631;
pub mod plant;
pub mod quarter_car;
pub mod random;
pub mod road;
pub mod signal;

pub use car_signal::CarSignal;
pub use disturbance::Disturbance;
pub use full_car::{FullCar, FullCarParams, FullCarPlant};
pub use half_car::{HalfCar, HalfCarParams, HalfCarPlant};
pub use plant::{ActuatorModel, Channel, LinearPlant, MimoOutputRow, MimoPlant, QuarterCarPlant};
pub use quarter_car::{LinearModel, QuarterCar, QuarterCarParams};
pub use road::Road;
pub use signal::{Delayed, Harmonic, Piece, Signal};

/// Standard gravity `g` (m/s²), used for static loads.
pub const GRAVITY: f64 = 9.806_65;

/// Why a model parameter was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter is NaN or infinite.
    #[error("`{0}` must be a finite number")]
    NotFinite(&'static str),
    /// A parameter that must be `> 0` is not.
    #[error("`{0}` must be > 0")]
    NotPositive(&'static str),
    /// A parameter that must be `>= 0` is negative.
    #[error("`{0}` must be >= 0")]
    Negative(&'static str),
    /// A tabulated road is malformed.
    #[error("{0}")]
    Table(alloc::string::String),
    /// The equations of motion overflow: a coefficient of the row of this mass (or
    /// inertia), a stiffness, damping or lever arm divided by it, is not a finite number.
    #[error(
        "the equations of motion overflow: a stiffness, damping or lever arm divided by \
         `{0}` is not a finite number (`{0}` too small for them, or they too large)"
    )]
    Overflow(&'static str),
}

pub(crate) fn positive(name: &'static str, v: f64) -> Result<f64, ModelError> {
    if !v.is_finite() {
        Err(ModelError::NotFinite(name))
    } else if v <= 0.0 {
        Err(ModelError::NotPositive(name))
    } else {
        Ok(v)
    }
}

pub(crate) fn non_negative(name: &'static str, v: f64) -> Result<f64, ModelError> {
    if !v.is_finite() {
        Err(ModelError::NotFinite(name))
    } else if v < 0.0 {
        Err(ModelError::Negative(name))
    } else {
        Ok(v)
    }
}

pub(crate) fn finite(name: &'static str, v: f64) -> Result<f64, ModelError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ModelError::NotFinite(name))
    }
}
