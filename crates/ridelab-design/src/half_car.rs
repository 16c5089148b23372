//! The discrete LQR gain of the nominal half car (docs/model.md §14), designed once per
//! scenario: the quarter car's design ([`crate::quarter_car`]) with two inputs.
//!
//! # Plant
//!
//! The nominal half car `ẋ = A·x + B·ū` with `x = [z, ż, θ, θ̇, zf, żf, zr, żr]` (m, m/s,
//! rad, rad/s, m, m/s, m, m/s) and the two axle commands `ū = [ūf, ūr]` (N) only: no road,
//! no disturbance, ideal actuators (`A`, `B` of [`ridelab_model::HalfCar::linear_model`]).
//! It is discretised exactly with a zero-order hold at the controller's sample period
//! `Ts` ([`crate::zoh()`]): `x_{k+1} = Φ·x_k + Γ·c_k`, `Φ = e^{A·Ts}` (8×8),
//! `Γ = ∫₀^Ts e^{A·s} ds·B` (8×2).
//!
//! # Cost
//!
//! ```text
//! J = Σ_k  z_kᵀ·W·z_k + r·c_kᵀ·c_k,        z = C·x + D·c
//! z = [ z̈, θ̈, zbf − zf, zbr − zr, zf, zr, ż ]
//! W = diag(q_acceleration, q_pitch_acceleration, q_travel, q_travel, q_tire, q_tire, q_velocity)
//! ```
//!
//! with `z̈ = (Ff + Fr)/ms`, `θ̈ = (a·Ff − b·Fr)/I`, `Fi = −ksi(zbi − zi) − bsi(żbi − żi) +
//! ci`, `zbf = z + a·θ`, `zbr = z − b·θ` (the rows `z_ddot`, `theta_ddot`, `travel_front`,
//! `travel_rear` of [`ridelab_model::HalfCarPlant::output_matrices`]); so `C`'s first two
//! rows are the `ż` and `θ̇` rows of `A`, `D`'s are the same rows of `B`
//! (`[1/ms, 1/ms]` and `[a/I, −b/I]`), and
//!
//! ```text
//! Q = CᵀWC,     N = CᵀWD,     R = DᵀWD + r·I₂
//! ```
//!
//! and `K` (2×8, rows front, rear) is the gain of [`crate::dare()`] for `(Φ, Γ, Q, R, N)`:
//! `c_k = −K·x_k`. As for the quarter car the cost is the per-sample sum as written, not
//! the sampled equivalent of a continuous integral, and only the weights' ratios matter.
//!
//! *`r = 0`.* `DᵀWD = q_acceleration/ms²·[1 1; 1 1] + q_pitch_acceleration/I²·[a² −ab;
//! −ab b²]` is positive definite exactly when both acceleration weights are `> 0` (the
//! heave acceleration sees the sum of the commands, the pitch acceleration their moment,
//! and `[1, 1]`, `[a, −b]` are independent). So `r = 0` is allowed when
//! `q_acceleration > 0` and `q_pitch_acceleration > 0`, and refused otherwise
//! ([`LqrError::HalfCarNoInputWeight`]).
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ms`, `I` | body mass, pitch inertia | kg, kg·m² |
//! | `a`, `b` | centre of gravity to the front, rear axle | m |
//! | `ksi`, `bsi` | suspension stiffness, damping of axle `i` | N/m, N·s/m |
//! | `Ts` | sample period | s |
//! | `c = [cf, cr]` | commands `ū` | N |
//! | `q_acceleration` | weight on `z̈²` | cost·s⁴/m² |
//! | `q_pitch_acceleration` | weight on `θ̈²` | cost·s⁴/rad² |
//! | `q_travel` | weight on each `(zbi − zi)²` | cost/m² |
//! | `q_tire` | weight on each `zi²` (the wheel's absolute position) | cost/m² |
//! | `q_velocity` | weight on `ż²` | cost·s²/m² |
//! | `r` | weight on each `ci²` | cost/N² |
//! | `K` | gain, row `i` `[K_z, K_ż, K_θ, K_θ̇, K_zf, K_żf, K_zr, K_żr]` | N/m, N·s/m, N/rad, N·s/rad, N/m, N·s/m, N/m, N·s/m |
//! | `P` | Riccati solution | cost per state unit² |

use nalgebra::{DMatrix, DVector};
use ridelab_model::half_car::{ZF, ZR, Z_DOT};
use ridelab_model::{HalfCar, HalfCarParams, HalfCarPlant};

use crate::{dare_with, zoh, DareOptions, DareSolution, LqrError, LqrWeights};

/// Weights of the half-car LQR cost (see the module docs): the quarter car's five, each
/// axle's travel, tire and command weighted alike, plus the pitch acceleration's. All
/// finite and `≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCarLqrWeights {
    /// `q_acceleration` on `z̈²` (cost·s⁴/m²), `q_travel` on each `(zbi − zi)²`,
    /// `q_tire` on each `zi²` (cost/m²), `q_velocity` on `ż²` (cost·s²/m²) and `r` on
    /// each `ci²` (cost/N²); defaults as for the quarter car ([`LqrWeights::default`]).
    pub base: LqrWeights,
    /// Weight on the pitch acceleration `θ̈²` (cost·s⁴/rad²). Default 1.
    pub q_pitch_acceleration: f64,
}

impl Default for HalfCarLqrWeights {
    fn default() -> Self {
        LqrWeights::default().into()
    }
}

impl From<LqrWeights> for HalfCarLqrWeights {
    /// The quarter car's weights with the default `q_pitch_acceleration = 1`.
    fn from(base: LqrWeights) -> Self {
        Self {
            base,
            q_pitch_acceleration: 1.0,
        }
    }
}

impl HalfCarLqrWeights {
    /// Check every weight (finite, `≥ 0`, named in the error) and that the input weight
    /// `R = DᵀWD + r·I₂` can be positive definite: `r > 0`, or both
    /// `q_acceleration > 0` and `q_pitch_acceleration > 0`.
    pub fn validate(&self) -> Result<(), LqrError> {
        let w = &self.base;
        for (name, value) in [
            ("q_acceleration", w.q_acceleration),
            ("q_pitch_acceleration", self.q_pitch_acceleration),
            ("q_travel", w.q_travel),
            ("q_tire", w.q_tire),
            ("q_velocity", w.q_velocity),
            ("r", w.r),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(LqrError::InvalidWeight { name, value });
            }
        }
        if w.r == 0.0 && (w.q_acceleration == 0.0 || self.q_pitch_acceleration == 0.0) {
            return Err(LqrError::HalfCarNoInputWeight);
        }
        Ok(())
    }
}

/// The discrete LQR problem of the half car: the matrices of [`crate::dare()`].
#[derive(Clone, Debug, PartialEq)]
pub struct HalfCarLqrProblem {
    /// `Φ = e^{A·Ts}` (8×8, –).
    pub phi: DMatrix<f64>,
    /// `Γ = ∫₀^Ts e^{A·s} ds·B` (8×2; columns front, rear; state units per N).
    pub gamma: DMatrix<f64>,
    /// `Q = CᵀWC` (8×8).
    pub q: DMatrix<f64>,
    /// `R = DᵀWD + r·I₂` (2×2, cost/N²).
    pub r: DMatrix<f64>,
    /// `N = CᵀWD` (8×2).
    pub n: DMatrix<f64>,
}

impl HalfCarLqrProblem {
    /// Build the problem for the nominal `vehicle`, the `weights` and the sample period
    /// `sample_time` (s, finite, > 0); every input is validated here.
    pub fn new(
        vehicle: &HalfCarParams,
        weights: &HalfCarLqrWeights,
        sample_time: f64,
    ) -> Result<Self, LqrError> {
        weights.validate()?;
        let car = HalfCar::new(*vehicle)?;
        let lm = car.linear_model();
        let a = DMatrix::from_fn(8, 8, |i, j| lm.a[i][j]);
        let b = DMatrix::from_fn(8, 2, |i, j| lm.commands[j][i]);
        let (phi, gamma) = zoh(&a, &b, sample_time)?;
        // z = C·x + D·c = [z̈, θ̈, zbf − zf, zbr − zr, zf, zr, ż]: the first four are the
        // plant's recorded rows (ideal actuators: the commands in D), then three states
        let rows = HalfCarPlant::from(car)
            .output_matrices::<8>()
            .expect("an ideal half car has 8 states");
        let mut c = DMatrix::<f64>::zeros(7, 8);
        let mut d = DMatrix::<f64>::zeros(7, 2);
        for (i, row) in rows.iter().take(4).enumerate() {
            for j in 0..8 {
                c[(i, j)] = row.state[j];
            }
            for j in 0..2 {
                d[(i, j)] = row.command[j];
            }
        }
        c[(4, ZF)] = 1.0;
        c[(5, ZR)] = 1.0;
        c[(6, Z_DOT)] = 1.0;
        let base = &weights.base;
        let w = DMatrix::from_diagonal(&DVector::from_row_slice(&[
            base.q_acceleration,
            weights.q_pitch_acceleration,
            base.q_travel,
            base.q_travel,
            base.q_tire,
            base.q_tire,
            base.q_velocity,
        ]));
        let q = c.transpose() * &w * &c;
        let n = c.transpose() * &w * &d;
        let r = d.transpose() * &w * &d + DMatrix::<f64>::identity(2, 2) * base.r;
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

/// The half-car LQR design for one scenario: the gain for `c = −K·x` and how good it is.
#[derive(Clone, Debug, PartialEq)]
pub struct HalfCarLqrDesign {
    /// `K`, rows front and rear, each `[K_z (N/m), K_ż (N·s/m), K_θ (N/rad), K_θ̇
    /// (N·s/rad), K_zf (N/m), K_żf (N·s/m), K_zr (N/m), K_żr (N·s/m)]`, for `c = −K·x`.
    pub gain: [[f64; 8]; 2],
    /// The Riccati solution `P`, row-major (cost per state unit², symmetric).
    pub riccati: [[f64; 8]; 8],
    /// Relative Riccati residual (–).
    pub residual: f64,
    /// Spectral radius of the closed loop `Φ − Γ·K` (–), `< 1`.
    pub closed_loop_spectral_radius: f64,
    /// Doubling steps the solver took.
    pub iterations: usize,
}

/// The discrete LQR gain of the nominal half car `vehicle` for `weights` at sample period
/// `sample_time` (s), with the default [`DareOptions`]. See the module docs.
pub fn half_car_gain(
    vehicle: &HalfCarParams,
    weights: &HalfCarLqrWeights,
    sample_time: f64,
) -> Result<HalfCarLqrDesign, LqrError> {
    half_car_gain_with(vehicle, weights, sample_time, &DareOptions::default())
}

/// [`half_car_gain`] with explicit solver settings.
pub fn half_car_gain_with(
    vehicle: &HalfCarParams,
    weights: &HalfCarLqrWeights,
    sample_time: f64,
    options: &DareOptions,
) -> Result<HalfCarLqrDesign, LqrError> {
    let s = HalfCarLqrProblem::new(vehicle, weights, sample_time)?.solve(options)?;
    Ok(HalfCarLqrDesign {
        gain: core::array::from_fn(|i| core::array::from_fn(|j| s.gain[(i, j)])),
        riccati: core::array::from_fn(|i| core::array::from_fn(|j| s.p[(i, j)])),
        residual: s.residual,
        closed_loop_spectral_radius: s.closed_loop_spectral_radius,
        iterations: s.iterations,
    })
}
