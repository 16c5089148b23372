//! Controller design for ridelab: computations done once per scenario, before a
//! simulation, with dense linear algebra (nalgebra) — unlike `ridelab-control`, whose
//! laws run every sample without allocating.
//!
//! - [`zoh()`]: exact zero-order-hold discretisation `Φ = e^{A·Ts}`,
//!   `Γ = ∫₀^Ts e^{A·s} ds·B` by one Van Loan block exponential.
//! - [`dare()`] / [`dare_with`]: the stabilising solution of the discrete algebraic Riccati
//!   equation with cross term,
//!   `P = ΦᵀPΦ − (ΦᵀPΓ + N)(R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ) + Q`, and the gain
//!   `K = (R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ)`, for `n` states and `m` inputs, by the
//!   structure-preserving doubling algorithm, with the residual, definiteness and
//!   closed-loop stability checked (module [`mod@dare`]).
//! - [`quarter_car_gain`]: the discrete LQR gain `K` of the nominal quarter car for the
//!   cost `Σ zᵀWz + r·c²`, `z = [ÿs, ys − yus, yus, ẏs]` (module [`quarter_car`]), for
//!   the law `c = −K·m` of `ridelab_control::Lqr`.
//! - [`half_car_gain`]: the same design for the nominal half car (docs/model.md §14): two
//!   inputs, `z = [z̈, θ̈, zbf − zf, zbr − zr, zf, zr, ż]`, `K` 2×8 (module [`half_car`]).
//! - [`steady_state_kalman`]: the steady-state Kalman filter of the quarter car in the
//!   road-relative frame, designed on the signals a car measures
//!   ([`quarter_car_estimator_model`]: accelerometers, velocities, suspension travel; the
//!   road rate as white noise, `Qd` by Van Loan), for `ridelab_control::Kalman`
//!   (docs/model.md §16, module [`kalman`]).
//! - [`skyhook_reference`]: `Φr`, `Γr` of the sky-hook reference body (docs/model.md §17).
//!
//! All quantities are SI: m, s, kg, N, N/m, N·s/m.
#![warn(missing_docs)]

pub mod dare;
pub mod half_car;
pub mod kalman;
pub mod quarter_car;
pub mod reference_model;
pub mod zoh;

pub use dare::{dare, dare_with, DareOptions, DareSolution};
pub use half_car::{
    half_car_gain, half_car_gain_with, HalfCarLqrDesign, HalfCarLqrProblem, HalfCarLqrWeights,
};
pub use kalman::{
    quarter_car_estimator_model, road_velocity_intensity, steady_state_kalman, CarSignal,
    EstimatorModel, KalmanArrays, KalmanDesign, KalmanError,
};
pub use quarter_car::{
    quarter_car_gain, quarter_car_gain_with, LqrDesign, LqrWeights, QuarterCarLqrProblem,
};
pub use reference_model::{skyhook_reference, ReferenceModelError, SkyhookReferenceDesign};
pub use zoh::zoh;

use ridelab_model::ModelError;

/// Why a discretisation or an LQR design was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// A cost weight is negative, NaN or infinite.
    #[error("LQR weight `{name}` = {value} must be a finite number >= 0")]
    InvalidWeight {
        /// The weight's name (`q_acceleration`, `q_travel`, `q_tire`, `q_velocity`, `r`;
        /// for the half car also `q_pitch_acceleration`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// `r = 0` and `q_acceleration = 0`: the command costs nothing.
    #[error(
        "the LQR weights give no solution: with r = 0 and q_acceleration = 0 the input \
         weight R = q_acceleration/ms² + r is 0, so the command costs nothing; \
         make r > 0, or q_acceleration > 0 when r = 0"
    )]
    NoInputWeight,
    /// Half car: `r = 0` and `q_acceleration = 0` or `q_pitch_acceleration = 0`: some
    /// combination of the two commands costs nothing.
    #[error(
        "the half-car LQR weights give no solution: with r = 0 the input weight \
         R = DᵀWD is positive definite only if q_acceleration > 0 and \
         q_pitch_acceleration > 0 (the heave acceleration sees the sum of the two \
         commands, the pitch acceleration their moment), otherwise a combination of the \
         commands costs nothing; make r > 0, or both acceleration weights > 0 when r = 0"
    )]
    HalfCarNoInputWeight,
    /// The nominal vehicle's parameters are not physical.
    #[error("LQR design model: {0}")]
    Vehicle(#[from] ModelError),
    /// The sample period is not finite and positive.
    #[error("sample time Ts = {0} s must be a finite number > 0")]
    InvalidSampleTime(f64),
    /// A matrix has the wrong shape.
    #[error("matrix dimensions: {0}")]
    Dimensions(String),
    /// A matrix holds NaN or infinity.
    #[error("{0} holds a NaN or infinite entry")]
    NotFinite(&'static str),
    /// The exponent of a matrix exponential is too large to take (its norm estimates
    /// would overflow).
    #[error(
        "{name} is too large for the matrix exponential (‖·‖₁ = {norm:e}, at most 1e30): \
         the model's rates times Ts are not those of a car"
    )]
    ExponentTooLarge {
        /// The matrix.
        name: &'static str,
        /// Its norm `‖·‖₁`.
        norm: f64,
    },
    /// `Q` or `R` is not symmetric.
    #[error("{0} must be symmetric")]
    NotSymmetric(&'static str),
    /// A solver option is out of range.
    #[error("DARE options: {0}")]
    Options(&'static str),
    /// `R` (or `R + ΓᵀPΓ`) is not positive definite.
    #[error(
        "the weights give no LQR solution: the input weight R is not positive definite \
         (r must be > 0; for the quarter car R = q_acceleration/ms² + r)"
    )]
    InputWeightNotPositiveDefinite,
    /// The cost is indefinite: `Q − N·R⁻¹·Nᵀ` has a negative eigenvalue.
    #[error(
        "the weights give no LQR solution: the cost is not positive semidefinite \
         (Q − N·R⁻¹·Nᵀ has the eigenvalue {min_eigenvalue:e}); the weights must make \
         [[Q, N], [Nᵀ, R]] positive semidefinite"
    )]
    CostNotPositiveSemidefinite {
        /// Smallest eigenvalue of `Q − N·R⁻¹·Nᵀ`.
        min_eigenvalue: f64,
    },
    /// The doubling iteration overflowed (or met a singular matrix).
    #[error(
        "the weights give no stabilising solution: the Riccati iteration diverged \
         (non-finite values after {iterations} doubling steps): an unstable mode that \
         is weighted in the cost cannot be moved by the input; check that (Φ, Γ) is \
         stabilisable"
    )]
    Diverged {
        /// Doubling steps taken.
        iterations: usize,
    },
    /// The doubling iteration did not converge in the allowed steps.
    #[error(
        "the weights give no stabilising solution: the Riccati iteration did not \
         converge in {iterations} doubling steps (last relative change {change:e}); \
         check that every unstable or marginally stable mode is weighted in the cost \
         (detectability) and can be moved by the input (stabilisability), or allow more \
         iterations"
    )]
    NoConvergence {
        /// Doubling steps taken.
        iterations: usize,
        /// Last relative change `‖H_{k+1} − H_k‖_F/‖H_{k+1}‖_F`.
        change: f64,
    },
    /// The solution does not satisfy the DARE closely enough.
    #[error(
        "the Riccati solution is inaccurate: relative residual {residual:e} > \
         {tolerance:e}; the problem is badly conditioned (check the scaling of the \
         weights and of the model)"
    )]
    Residual {
        /// Relative residual reached.
        residual: f64,
        /// Largest accepted.
        tolerance: f64,
    },
    /// `P` is not symmetric positive semidefinite.
    #[error(
        "the weights give no stabilising solution: the Riccati solution is not \
         symmetric positive semidefinite (smallest eigenvalue {min_eigenvalue:e}, \
         relative asymmetry {asymmetry:e}); the weights must make the cost positive \
         semidefinite"
    )]
    NotPositiveSemidefinite {
        /// Smallest eigenvalue of `P`.
        min_eigenvalue: f64,
        /// Relative asymmetry of the last update of `P` before symmetrising.
        asymmetry: f64,
    },
    /// The closed loop `Φ − Γ·K` has an eigenvalue on or outside the unit circle.
    #[error(
        "the weights give no stabilising solution: the closed loop Φ − ΓK has spectral \
         radius {spectral_radius} (must be < 1); an unstable or marginally stable mode \
         is not weighted in the cost: check that every such mode is seen by the weights \
         (detectability: e.g. q_travel, q_tire > 0 for an undamped car) and can be moved \
         by the input (stabilisability)"
    )]
    NotStabilising {
        /// Largest modulus of the closed-loop eigenvalues.
        spectral_radius: f64,
    },
    /// An eigenvalue computation (Schur or symmetric QR) did not converge.
    #[error("an eigenvalue computation did not converge")]
    Eigenvalues,
}
