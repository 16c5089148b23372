//! The discrete LQR gain of the nominal quarter car, designed once per scenario.
//!
//! # Plant
//!
//! The nominal quarter car `ẋ = A·x + b·ū` with `x = [ys, ẏs, yus, ẏus]` (m, m/s, m,
//! m/s) and the actuator command `ū` (N) only: no road, no disturbance, an ideal
//! actuator (`A`, `b` of [`ridelab_model::QuarterCar::linear_model`]). It is
//! discretised exactly with a zero-order hold at the controller's sample period `Ts`
//! ([`crate::zoh()`]): `x_{k+1} = Φ·x_k + Γ·c_k`, `Φ = e^{A·Ts}`,
//! `Γ = ∫₀^Ts e^{A·s} ds·b`.
//!
//! # Cost
//!
//! ```text
//! J = Σ_k  z_kᵀ·W·z_k + r·c_k²,       z = C·x + D·c
//! z = [ ÿs, ys − yus, yus, ẏs ],      ÿs = (−ks·x1 − bs·x2 + ks·x3 + bs·x4 + c)/ms
//! W = diag(q_acceleration, q_travel, q_tire, q_velocity)
//! ```
//!
//! so, with `C`'s first row the second row of `A` and `D = [1/ms, 0, 0, 0]ᵀ`,
//!
//! ```text
//! Q = CᵀWC,     N = CᵀWD,     R = DᵀWD + r = q_acceleration/ms² + r
//! ```
//!
//! and `K` is the gain of [`crate::dare()`] for `(Φ, Γ, Q, R, N)`: `c_k = −K·x_k`.
//!
//! *Reading.* This is the per-sample discrete cost: `Q`, `N` and `R` are used directly
//! with `Φ` and `Γ`, as written, evaluated at the sample instants. It is **not** the
//! sampled equivalent of a continuous cost `∫ zᵀWz + r·c² dt` (which would integrate
//! the state's motion over each hold interval and scale with `Ts`). Hence `K` depends on
//! `Ts` through `Φ`, `Γ` only, and the weights are relative: multiplying all five by
//! one factor leaves `K` unchanged.
//!
//! *`r = 0`.* Allowed when `q_acceleration > 0`: the input weight is then
//! `R = q_acceleration/ms² > 0`, because the command enters the cost through the body
//! acceleration. With `q_acceleration = 0` and `r = 0` the command is free, `R = 0`, and
//! the design is refused ([`LqrError::NoInputWeight`]).
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ms, mus` | sprung, unsprung mass | kg |
//! | `ks, kt` | suspension, tire stiffness | N/m |
//! | `bs, bt` | suspension, tire damping | N·s/m |
//! | `Ts` | sample period | s |
//! | `c` | command `ū` | N |
//! | `q_acceleration` | weight on `ÿs²` | cost·s⁴/m² |
//! | `q_travel` | weight on `(ys − yus)²` | cost/m² |
//! | `q_tire` | weight on `yus²` (the wheel's absolute position) | cost/m² |
//! | `q_velocity` | weight on `ẏs²` | cost·s²/m² |
//! | `r` | weight on `c²` | cost/N² |
//! | `K` | gain `[K_ys, K_ẏs, K_yus, K_ẏus]` | N/m, N·s/m, N/m, N·s/m |
//! | `P` | Riccati solution | cost per state unit² |
//!
//! The cost is dimensionless ("cost" above); only the weights' ratios matter.

use nalgebra::DMatrix;
use ridelab_model::{QuarterCar, QuarterCarParams};

use crate::{dare_with, zoh, DareOptions, DareSolution, LqrError};

/// Weights of the quarter-car LQR cost (see the module docs); all finite and `≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrWeights {
    /// Weight on the sprung acceleration `ÿs²` (cost·s⁴/m²). Default 1.
    pub q_acceleration: f64,
    /// Weight on the suspension travel `(ys − yus)²` (cost/m²). Default `1e4`.
    pub q_travel: f64,
    /// Weight on the unsprung displacement `yus²` (cost/m²), the tire-deflection proxy
    /// on a flat road. Default `2.5e4`.
    pub q_tire: f64,
    /// Weight on the sprung velocity `ẏs²` (cost·s²/m²). Default 0.
    pub q_velocity: f64,
    /// Weight on the command `c²` (cost/N²). Default `1e-2`. May be 0 only if
    /// `q_acceleration > 0`.
    pub r: f64,
}

impl Default for LqrWeights {
    fn default() -> Self {
        Self {
            q_acceleration: 1.0,
            q_travel: 1e4,
            q_tire: 2.5e4,
            q_velocity: 0.0,
            r: 1e-2,
        }
    }
}

impl LqrWeights {
    /// Check every weight (finite, `≥ 0`, named in the error) and that the input weight
    /// `R = q_acceleration/ms² + r` can be positive (`r > 0` or `q_acceleration > 0`).
    pub fn validate(&self) -> Result<(), LqrError> {
        for (name, value) in [
            ("q_acceleration", self.q_acceleration),
            ("q_travel", self.q_travel),
            ("q_tire", self.q_tire),
            ("q_velocity", self.q_velocity),
            ("r", self.r),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(LqrError::InvalidWeight { name, value });
            }
        }
        if self.r == 0.0 && self.q_acceleration == 0.0 {
            return Err(LqrError::NoInputWeight);
        }
        Ok(())
    }
}

/// The discrete LQR problem of the quarter car: the matrices of [`crate::dare()`].
#[derive(Clone, Debug, PartialEq)]
pub struct QuarterCarLqrProblem {
    /// `Φ = e^{A·Ts}` (4×4, –).
    pub phi: DMatrix<f64>,
    /// `Γ = ∫₀^Ts e^{A·s} ds·b` (4×1; m/N, m/(N·s), m/N, m/(N·s)).
    pub gamma: DMatrix<f64>,
    /// `Q = CᵀWC` (4×4).
    pub q: DMatrix<f64>,
    /// `R = DᵀWD + r` (1×1, cost/N²).
    pub r: DMatrix<f64>,
    /// `N = CᵀWD` (4×1).
    pub n: DMatrix<f64>,
}

impl QuarterCarLqrProblem {
    /// Build the problem for the nominal `vehicle`, the `weights` and the sample period
    /// `sample_time` (s, finite, > 0); every input is validated here.
    pub fn new(
        vehicle: &QuarterCarParams,
        weights: &LqrWeights,
        sample_time: f64,
    ) -> Result<Self, LqrError> {
        weights.validate()?;
        let car = QuarterCar::new(*vehicle)?;
        let lm = car.linear_model();
        let a = DMatrix::from_fn(4, 4, |i, j| lm.a[i][j]);
        let b = DMatrix::from_fn(4, 1, |i, _| lm.b_force[i]);
        let (phi, gamma) = zoh(&a, &b, sample_time)?;
        // z = C·x + D·c = [ÿs, ys − yus, yus, ẏs]
        let mut c = DMatrix::<f64>::zeros(4, 4);
        for j in 0..4 {
            c[(0, j)] = lm.a[1][j];
        }
        c[(1, 0)] = 1.0;
        c[(1, 2)] = -1.0;
        c[(2, 2)] = 1.0;
        c[(3, 1)] = 1.0;
        let mut d = DMatrix::<f64>::zeros(4, 1);
        d[(0, 0)] = lm.b_force[1];
        let w = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[
            weights.q_acceleration,
            weights.q_travel,
            weights.q_tire,
            weights.q_velocity,
        ]));
        let q = c.transpose() * &w * &c;
        let n = c.transpose() * &w * &d;
        let r = d.transpose() * &w * &d + DMatrix::from_element(1, 1, weights.r);
        Ok(Self {
            phi,
            gamma,
            q,
            r,
            n,
        })
    }

    /// Solve the DARE with `options`.
    pub fn solve(&self, options: &DareOptions) -> Result<DareSolution, LqrError> {
        dare_with(&self.phi, &self.gamma, &self.q, &self.r, &self.n, options)
    }
}

/// The LQR design for one scenario: the gain for `c = −K·m` and how good it is.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrDesign {
    /// `K = [K_ys (N/m), K_ẏs (N·s/m), K_yus (N/m), K_ẏus (N·s/m)]`, for `c = −K·m`.
    pub gain: [f64; 4],
    /// The Riccati solution `P`, row-major (cost per state unit², symmetric).
    pub riccati: [[f64; 4]; 4],
    /// Relative Riccati residual (–).
    pub residual: f64,
    /// Spectral radius of the closed loop `Φ − Γ·K` (–), `< 1`.
    pub closed_loop_spectral_radius: f64,
    /// Doubling steps the solver took.
    pub iterations: usize,
}

/// The discrete LQR gain of the nominal quarter car `vehicle` for `weights` at sample
/// period `sample_time` (s), with the default [`DareOptions`]. See the module docs.
pub fn quarter_car_gain(
    vehicle: &QuarterCarParams,
    weights: &LqrWeights,
    sample_time: f64,
) -> Result<LqrDesign, LqrError> {
    quarter_car_gain_with(vehicle, weights, sample_time, &DareOptions::default())
}

/// [`quarter_car_gain`] with explicit solver settings.
pub fn quarter_car_gain_with(
    vehicle: &QuarterCarParams,
    weights: &LqrWeights,
    sample_time: f64,
    options: &DareOptions,
) -> Result<LqrDesign, LqrError> {
    let s = QuarterCarLqrProblem::new(vehicle, weights, sample_time)?.solve(options)?;
    Ok(LqrDesign {
        gain: core::array::from_fn(|j| s.gain[(0, j)]),
        riccati: core::array::from_fn(|i| core::array::from_fn(|j| s.p[(i, j)])),
        residual: s.residual,
        closed_loop_spectral_radius: s.closed_loop_spectral_radius,
        iterations: s.iterations,
    })
}
