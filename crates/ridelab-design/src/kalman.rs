//! A steady-state discrete Kalman filter for the quarter car, designed on the signals a
//! car can measure (docs/model.md §16), for the runtime estimator
//! `ridelab_control::Kalman`.
//!
//! # Frame
//!
//! A car cannot measure absolute positions, so the estimator works in the road-relative
//! frame
//!
//! ```text
//! e = [ys − y0, ẏs, yus − y0, ẏus]                                  (m, m/s, m, m/s)
//! ```
//!
//! `y0` the road height under the wheel. From the plant of docs/model.md §1
//! (`ms·ÿs = −bs(ẏs − ẏus) − ks(ys − yus) + F`,
//! `mus·ÿus = bs(ẏs − ẏus) + ks(ys − yus) − bt(ẏus − ẏ0) − kt(yus − y0) − F`):
//!
//! ```text
//! ė = A·e + b·F + E·ẏ0
//! A = the plant's A (QuarterCar::linear_model),   b = [0, 1/ms, 0, −1/mus]
//! E = [−1, 0, −1, bt/mus]
//! ```
//!
//! (`ys − yus = e1 − e3`, and `−kt·(yus − y0) = −kt·e3`: the road height drops out, only
//! its rate `ẏ0` drives `e`.) Every spring is relative in this frame, so with `ks > 0`,
//! `bs > 0` and `kt > 0` the matrix `A` is Hurwitz; with `kt = 0` it is not (the whole
//! car's height over the road is then a free integrator). `Φ` and `Γ` are those of the
//! absolute state `x = [ys, ẏs, yus, ẏus]` (the same `A`, `b`), so an LQR gain designed
//! on `x` with a flat road ([`crate::quarter_car_gain`]) applies to the estimate of `e`
//! as it is, `ū = −K·x̂` (its feedback on `yus` then acts on the tire deflection
//! `yus − y0`).
//!
//! # Road as noise
//!
//! The road rate `ẏ0` is continuous white noise of intensity `W` (m²/s):
//! `E[ẏ0(t)·ẏ0(s)] = W·δ(t − s)`. For an ISO 8608 road with waviness 2, the one-sided
//! spatial displacement PSD is `Gd(n) = Gd(n0)·(n/n0)⁻²` (m³, `n` in cycle/m,
//! `n0 = 0.1 cycle/m`). At speed `V` (m/s) the temporal frequency is `f = n·V` (Hz), and
//! the one-sided temporal PSD of the height is `G(f) = Gd(f/V)/V` (m²/Hz); that of the
//! rate is `(2πf)²·G(f) = (2π·n0)²·Gd(n0)·V` (m²/s²/Hz), flat: white. A two-sided PSD
//! `W` is a one-sided `2W`, so
//!
//! ```text
//! W = (2π·n0)²·Gd(n0)·V / 2 = 2π²·n0²·Gd(n0)·V                       [m²/s]
//! ```
//!
//! ([`road_velocity_intensity`]). Class C (`Gd(n0) = 256·10⁻⁶ m³`) at 20 m/s gives
//! `W = 1.01·10⁻³ m²/s`.
//!
//! # Discrete model
//!
//! With the command `ū_k` held on `[t_k, t_{k+1})`, `t_k = k·Ts`:
//!
//! ```text
//! e_{k+1} = Φ·e_k + Γ·ū_k + w_k
//! Φ = e^{A·Ts},   Γ = ∫₀^Ts e^{A·s} ds·b                    (crate::zoh)
//! w_k zero mean, E[w_k·w_jᵀ] = Qd·δ_kj,   Qd = W·∫₀^Ts e^{A·s}·E·Eᵀ·e^{Aᵀ·s} ds
//! ```
//!
//! `Qd` by Van Loan's method (C. Van Loan 1978, "Computing integrals involving the matrix
//! exponential", IEEE Trans. Autom. Control 23(3), 395–404, Theorem 1):
//!
//! ```text
//!       ⎡ −A  E·W·Eᵀ ⎤          ⎡ F11  F12 ⎤
//! exp ( ⎣  0    Aᵀ   ⎦ · Ts ) = ⎣  0   F22 ⎦ ,      Qd = F22ᵀ·F12
//! ```
//!
//! (`F22 = e^{Aᵀ·Ts}`), the exponential by nalgebra's scaling-and-squaring Padé
//! approximant, as in [`crate::zoh()`].
//!
//! # Measurements
//!
//! At `t_k` the estimator reads any subset of [`CarSignal`], in a given order:
//!
//! ```text
//! y_k = C·e_k + D·ū_{k−1} + v_k,        ū_{−1} = 0,  v_k white, E[v_k·v_kᵀ] = R = diag(σ_i²)
//! ```
//!
//! | signal | row of `C` | `D` | unit |
//! |---|---|---|---|
//! | `ys_dot` | `[0, 1, 0, 0]` | 0 | m/s |
//! | `yus_dot` | `[0, 0, 0, 1]` | 0 | m/s |
//! | `ys_ddot` | `[−ks, −bs, ks, bs]/ms` | `1/ms` | m/s² |
//! | `yus_ddot` | `[ks, bs, −(ks + kt), −(bs + bt)]/mus` | `−1/mus` | m/s² |
//! | `suspension_travel` | `[1, 0, −1, 0]` | 0 | m |
//!
//! The accelerometers are read just before the sample instant, under the force of the
//! previous hold interval `ū_{k−1}` — hence the feedthrough `D·ū_{k−1}`, known to the
//! filter.
//!
//! *The wheel accelerometer's road term.* The true wheel acceleration has one more term,
//! `bt·ẏ0(t_k)/mus`. The model above leaves it out: the filter treats it as if it were
//! part of `v_k`, but does not add its variance to `R` (a sample of continuous white
//! noise has no finite variance; a real road's rate is band-limited and its variance
//! depends on the band), nor its correlation with the process noise `w_{k−1}` (both
//! come from the same road). This is the simplest honest choice, and it is exact for
//! `bt = 0` (most passenger-car models). For `bt > 0` it can dominate the accelerometer:
//! for the paper's car (`bt/mus = 5 1/s`) on class C at 20 m/s, a road rate band-limited
//! at 2.83 cycle/m (57 Hz) has an r.m.s. of about 0.34 m/s, i.e. 1.7 m/s² on `ÿus`;
//! raise that signal's `σ` to include it, or leave `yus_ddot` out.
//!
//! Every `σ_i` must be `> 0` ([`KalmanError::InvalidNoise`]): a noise-free signal makes
//! `R` singular. The filter could still exist when `C·P⁻·Cᵀ + R` is positive definite,
//! but the Riccati solver ([`crate::dare()`]) removes the cross term with `R⁻¹`, and a
//! perfect sensor pins a combination of the states exactly, making `P⁻` singular;
//! ridelab refuses it instead and asks for the sensor's real noise.
//!
//! # Steady-state filter
//!
//! The prediction covariance `P⁻ = Cov(e_k − x̂⁻_k)` solves the filter DARE
//!
//! ```text
//! P⁻ = Φ·P⁻·Φᵀ − Φ·P⁻·Cᵀ·(C·P⁻·Cᵀ + R)⁻¹·C·P⁻·Φᵀ + Qd
//! ```
//!
//! solved by duality with [`crate::dare()`] (`Φ → Φᵀ`, `Γ → Cᵀ`, `Q → Qd`, `R → R`,
//! `N → 0`), whose checks (residual, definiteness, stability of `Φᵀ − Cᵀ·K`, i.e. of
//! the estimator) apply. Then
//!
//! ```text
//! L = P⁻·Cᵀ·(C·P⁻·Cᵀ + R)⁻¹          (4×p, the current-estimate gain)
//! P = (I − L·C)·P⁻ = P⁻ − L·(C·P⁻)  (the filtered covariance Cov(e_k − x̂_k))
//! ```
//!
//! for the predictor–corrector `x̂⁻_k = Φ·x̂_{k−1} + Γ·ū_{k−1}`,
//! `x̂_k = x̂⁻_k + L·(y_k − C·x̂⁻_k − D·ū_{k−1})`. The estimation error then evolves as
//! `e_{k+1} − x̂⁻_{k+1} = Φ·(I − L·C)·(e_k − x̂⁻_k) + …`: the estimator's eigenvalues are
//! those of `(I − L·C)·Φ` (the same as `Φ·(I − L·C)`), those of the dual DARE's closed
//! loop.
//!
//! A stabilising solution exists when `(C, Φ)` is detectable — every mode on or outside
//! the unit circle is seen by the signals. For `ks, bs, kt > 0` every mode is damped and
//! any signal set works (even `ys_dot` alone). With `kt = 0` the car's height over the
//! road is an integrator driven by the road that no signal of [`CarSignal`] sees; the
//! design is then refused with [`KalmanError::NotDetectable`].
//!
//! *A slow mode.* With accelerometers and the travel sensor only (no velocity signal),
//! the road-to-measurement map has a zero at `s = 0` (a constant road slope moves the
//! car up without any travel or acceleration), and the absolute velocities `ẏs`, `ẏus`,
//! the integral of the road rate, are seen only through the tire: one estimator
//! eigenvalue is close to 1, a time constant of ~20 s for the paper's car and ~45 s for
//! a passenger car (400/40 kg) at 1 ms on class C. The filter is still optimal for the
//! model; the velocity error then decays slowly after a start or a disturbance the
//! model does not have.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ms, mus` | sprung, unsprung mass | kg |
//! | `ks, kt` | suspension, tire stiffness | N/m |
//! | `bs, bt` | suspension, tire damping | N·s/m |
//! | `Ts` | sample period | s |
//! | `W` | intensity of the road rate | m²/s |
//! | `Gd(n0)` | ISO 8608 displacement PSD at `n0 = 0.1 cycle/m` | m³ |
//! | `V` | speed | m/s |
//! | `σ_i` | standard deviation of signal `i`'s noise | the signal's unit |
//! | `ū` | actuator command | N |

use core::f64::consts::PI;

use nalgebra::{Cholesky, Complex, DMatrix};
pub use ridelab_model::CarSignal;
use ridelab_model::QuarterCar;

use crate::{dare, zoh, LqrError};

/// The ISO 8608 reference spatial frequency `n0` (cycle/m).
pub const ISO_N0: f64 = 0.1;

/// Why an estimator model or a Kalman design was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KalmanError {
    /// No signal was given.
    #[error("the estimator needs at least one measured signal, got none")]
    NoSignals,
    /// A signal appears twice.
    #[error("signal `{0}` is given twice; each signal may be measured once")]
    DuplicateSignal(CarSignal),
    /// `noise` does not have one entry per signal.
    #[error("{noise} noise levels for {signals} signals: give one standard deviation per signal")]
    NoiseLength {
        /// Number of signals.
        signals: usize,
        /// Number of noise levels.
        noise: usize,
    },
    /// A noise level is not finite and `> 0`.
    #[error(
        "noise of `{signal}` = {value} {unit} must be a finite number > 0 (a noise-free \
         signal makes the measurement covariance R singular)",
        unit = signal.unit()
    )]
    InvalidNoise {
        /// The signal.
        signal: CarSignal,
        /// Its standard deviation.
        value: f64,
    },
    /// The road-rate intensity is not finite and `> 0`.
    #[error("road-rate intensity W = {0} m²/s must be a finite number > 0")]
    InvalidIntensity(f64),
    /// The sample period is not finite and `> 0`.
    #[error("sample time Ts = {0} s must be a finite number > 0")]
    InvalidSampleTime(f64),
    /// The signals do not observe the state: the filter DARE has no stabilising
    /// solution.
    #[error(
        "the signals [{signals}] do not observe the state: the filter Riccati equation \
         has no stabilising solution ({reason}); a mode of the car on or outside the \
         unit circle (e.g. the car's height over the road when the tire has no \
         stiffness) is driven by the road but seen by none of these signals"
    )]
    NotDetectable {
        /// The signals given, comma-separated.
        signals: String,
        /// What the Riccati solver found.
        reason: String,
    },
    /// A design array was asked for with the wrong number of signals.
    #[error("the design has {design} signals, the arrays were asked for {asked}")]
    SignalCount {
        /// Signals of the design.
        design: usize,
        /// `P` asked for.
        asked: usize,
    },
    /// The discretisation or the Riccati solver refused the problem for another reason.
    #[error("Kalman design (filter Riccati equation by duality): {0}")]
    Design(#[from] LqrError),
}

/// `W = 2π²·n0²·Gd(n0)·V` (m²/s): the intensity of the road rate `ẏ0` modelled as
/// continuous white noise, `E[ẏ0(t)·ẏ0(s)] = W·δ(t − s)`, for an ISO 8608 road of
/// waviness 2 with displacement PSD `gd_n0 = Gd(n0)` (m³, at `n0 = 0.1 cycle/m`; e.g.
/// `ridelab_model::road::IsoClass::gd_n0`) driven at `speed = V` (m/s).
///
/// Derivation: at speed `V` the one-sided temporal PSD of the height is
/// `Gd(f/V)/V = Gd(n0)·n0²·V/f²` (m²/Hz), so that of the rate, `(2πf)²` times it, is
/// `(2π·n0)²·Gd(n0)·V` (m²/s²/Hz) at every `f`; a one-sided PSD is twice the two-sided
/// intensity `W`. Inputs are not checked: a negative or NaN input gives an intensity
/// that [`quarter_car_estimator_model`] refuses.
pub fn road_velocity_intensity(gd_n0: f64, speed: f64) -> f64 {
    2.0 * PI * PI * ISO_N0 * ISO_N0 * gd_n0 * speed
}

/// The discrete model the Kalman filter is designed on (module docs):
/// `e_{k+1} = Φ·e_k + Γ·ū_k + w_k`, `y_k = C·e_k + D·ū_{k−1} + v_k`.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatorModel {
    /// The measured signals, in the order of the rows of `C`.
    pub signals: Vec<CarSignal>,
    /// `Φ = e^{A·Ts}` (4×4, –).
    pub phi: DMatrix<f64>,
    /// `Γ = ∫₀^Ts e^{A·s} ds·b` (4×1; m/N, m/(N·s), m/N, m/(N·s)).
    pub gamma: DMatrix<f64>,
    /// `C` (p×4; each row in the signal's unit per state unit).
    pub c: DMatrix<f64>,
    /// `D` (p×1; 1/kg for the accelerations, 0 otherwise), on `ū_{k−1}`.
    pub d: DMatrix<f64>,
    /// `Qd = W·∫₀^Ts e^{A·s}·E·Eᵀ·e^{Aᵀ·s} ds` (4×4, symmetric; products of the state
    /// units).
    pub qd: DMatrix<f64>,
    /// `R = diag(σ_i²)` (p×p; the signals' units squared).
    pub r: DMatrix<f64>,
    /// The sample period `Ts` (s).
    pub sample_time: f64,
}

/// The estimator model of `car` measured through `signals` (in this order) with noise
/// standard deviations `noise` (one per signal, in the signal's unit, finite and `> 0`),
/// the road rate of intensity `intensity = W` (m²/s, finite, `> 0`;
/// [`road_velocity_intensity`]) and the sample period `ts` (s, finite, `> 0`). See the
/// module docs.
pub fn quarter_car_estimator_model(
    car: &QuarterCar,
    signals: &[CarSignal],
    noise: &[f64],
    intensity: f64,
    ts: f64,
) -> Result<EstimatorModel, KalmanError> {
    if signals.is_empty() {
        return Err(KalmanError::NoSignals);
    }
    for (i, s) in signals.iter().enumerate() {
        if signals[..i].contains(s) {
            return Err(KalmanError::DuplicateSignal(*s));
        }
    }
    if noise.len() != signals.len() {
        return Err(KalmanError::NoiseLength {
            signals: signals.len(),
            noise: noise.len(),
        });
    }
    for (&signal, &value) in signals.iter().zip(noise) {
        if !value.is_finite() || value <= 0.0 {
            return Err(KalmanError::InvalidNoise { signal, value });
        }
    }
    if !intensity.is_finite() || intensity <= 0.0 {
        return Err(KalmanError::InvalidIntensity(intensity));
    }
    if !ts.is_finite() || ts <= 0.0 {
        return Err(KalmanError::InvalidSampleTime(ts));
    }
    let lm = car.linear_model();
    let p = car.params();
    let a = DMatrix::from_fn(4, 4, |i, j| lm.a[i][j]);
    let b = DMatrix::from_fn(4, 1, |i, _| lm.b_force[i]);
    let (phi, gamma) = zoh(&a, &b, ts)?;
    let e = DMatrix::from_column_slice(4, 1, &[-1.0, 0.0, -1.0, p.tire_damping / p.unsprung_mass]);
    let qd = van_loan_qd(&a, &(&e * e.transpose() * intensity), ts)?;
    let np = signals.len();
    let mut c = DMatrix::zeros(np, 4);
    let mut d = DMatrix::zeros(np, 1);
    for (i, s) in signals.iter().enumerate() {
        let (row, di) = s.output_row(car);
        for (j, v) in row.iter().enumerate() {
            c[(i, j)] = *v;
        }
        d[(i, 0)] = di;
    }
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        np,
        noise.iter().map(|s| s * s),
    ));
    Ok(EstimatorModel {
        signals: signals.to_vec(),
        phi,
        gamma,
        c,
        d,
        qd,
        r,
        sample_time: ts,
    })
}

/// `∫₀^Ts e^{A·s}·G·e^{Aᵀ·s} ds` for a symmetric `g = G` by Van Loan's block
/// exponential (module docs), symmetrised.
fn van_loan_qd(a: &DMatrix<f64>, g: &DMatrix<f64>, ts: f64) -> Result<DMatrix<f64>, LqrError> {
    let n = a.nrows();
    let mut block = DMatrix::<f64>::zeros(2 * n, 2 * n);
    block.view_mut((0, 0), (n, n)).copy_from(&(-a * ts));
    block.view_mut((0, n), (n, n)).copy_from(&(g * ts));
    block
        .view_mut((n, n), (n, n))
        .copy_from(&(a.transpose() * ts));
    let f = crate::dare::expm("the Van Loan block of Qd", &block)?;
    let f12 = f.view((0, n), (n, n));
    let f22 = f.view((n, n), (n, n));
    let qd = f22.transpose() * f12;
    let qd = (&qd + qd.transpose()) * 0.5;
    crate::dare::check_finite("Qd", &qd)?;
    Ok(qd)
}

/// The steady-state Kalman filter of an [`EstimatorModel`]: what the runtime estimator
/// `ridelab_control::Kalman` needs, and the covariances.
#[derive(Clone, Debug, PartialEq)]
pub struct KalmanDesign {
    /// The measured signals, in the order of the columns of `L` and rows of `C`.
    pub signals: Vec<CarSignal>,
    /// The current-estimate gain `L = P⁻·Cᵀ·(C·P⁻·Cᵀ + R)⁻¹` (4×p; state unit per
    /// signal unit).
    pub gain: DMatrix<f64>,
    /// The prediction covariance `P⁻ = Cov(e_k − x̂⁻_k)` (4×4, symmetric positive
    /// semidefinite; products of m, m/s).
    pub prior_covariance: DMatrix<f64>,
    /// The filtered covariance `P = (I − L·C)·P⁻ = Cov(e_k − x̂_k)` (4×4, symmetric).
    pub covariance: DMatrix<f64>,
    /// `Φ` of the model (4×4, –).
    pub phi: DMatrix<f64>,
    /// `Γ` of the model (4×1).
    pub gamma: DMatrix<f64>,
    /// `C` of the model (p×4).
    pub c: DMatrix<f64>,
    /// `D` of the model (p×1).
    pub d: DMatrix<f64>,
    /// Eigenvalues of the error dynamics `(I − L·C)·Φ` (–), all inside the unit circle.
    pub estimator_eigenvalues: Vec<Complex<f64>>,
    /// Largest modulus of [`KalmanDesign::estimator_eigenvalues`] (–), `< 1`.
    pub spectral_radius: f64,
    /// Relative residual of the filter DARE (–), see [`mod@crate::dare`].
    pub residual: f64,
    /// Doubling steps the Riccati solver took.
    pub iterations: usize,
}

/// The design as the fixed-size arrays of `ridelab_control::Kalman::<4, P>::new`
/// (`Kalman::new(a.phi, a.gamma, a.c, a.d, a.gain)`), row-major.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KalmanArrays<const P: usize> {
    /// `Φ` (4×4).
    pub phi: [[f64; 4]; 4],
    /// `Γ` (4).
    pub gamma: [f64; 4],
    /// `C` (P×4).
    pub c: [[f64; 4]; P],
    /// `D` (P).
    pub d: [f64; P],
    /// `L` (4×P).
    pub gain: [[f64; P]; 4],
}

impl KalmanDesign {
    /// The design as fixed-size arrays for `P` signals; refused if `P` is not the
    /// design's number of signals.
    pub fn arrays<const P: usize>(&self) -> Result<KalmanArrays<P>, KalmanError> {
        if self.signals.len() != P {
            return Err(KalmanError::SignalCount {
                design: self.signals.len(),
                asked: P,
            });
        }
        Ok(KalmanArrays {
            phi: core::array::from_fn(|i| core::array::from_fn(|j| self.phi[(i, j)])),
            gamma: core::array::from_fn(|i| self.gamma[(i, 0)]),
            c: core::array::from_fn(|i| core::array::from_fn(|j| self.c[(i, j)])),
            d: core::array::from_fn(|i| self.d[(i, 0)]),
            gain: core::array::from_fn(|i| core::array::from_fn(|j| self.gain[(i, j)])),
        })
    }
}

/// The steady-state (current-estimate) Kalman filter of `model`: `P⁻` from the filter
/// DARE solved by duality with [`crate::dare()`], `L = P⁻·Cᵀ·(C·P⁻·Cᵀ + R)⁻¹` and
/// `P = (I − L·C)·P⁻` (module docs).
///
/// `model` is normally the output of [`quarter_car_estimator_model`]; its fields are
/// public, so the shapes are checked again here (`Φ` 4×4, `Γ` 4×1, `C` p×4 with `p` the
/// number of signals, `D` p×1, `Qd` 4×4, `R` p×p; all finite, `Qd` and `R` symmetric).
///
/// Refused with [`KalmanError::NotDetectable`] when the Riccati solver finds no
/// stabilising solution (it diverges, does not converge, or its estimator is not
/// stable): the signals do not see an unstable or undamped mode.
pub fn steady_state_kalman(model: &EstimatorModel) -> Result<KalmanDesign, KalmanError> {
    let np = model.signals.len();
    for (name, m, rows, cols) in [
        ("Φ", &model.phi, 4, 4),
        ("Γ", &model.gamma, 4, 1),
        ("C", &model.c, np, 4),
        ("D", &model.d, np, 1),
    ] {
        if m.nrows() != rows || m.ncols() != cols {
            return Err(KalmanError::Design(LqrError::Dimensions(format!(
                "{name} must be {rows}×{cols} for {np} signals, got {}×{}",
                m.nrows(),
                m.ncols()
            ))));
        }
    }
    crate::dare::check_finite("Γ", &model.gamma)?;
    crate::dare::check_finite("D", &model.d)?;
    let n = model.phi.nrows();
    let phi_t = model.phi.transpose();
    let c_t = model.c.transpose();
    let sol = dare(&phi_t, &c_t, &model.qd, &model.r, &DMatrix::zeros(n, np)).map_err(|e| {
        let reason = match e {
            LqrError::Diverged { iterations } => {
                format!("the Riccati iteration diverged after {iterations} doubling steps")
            }
            LqrError::NoConvergence { iterations, .. } => {
                format!("the Riccati iteration did not converge in {iterations} doubling steps")
            }
            LqrError::NotStabilising { spectral_radius } => {
                format!("the estimator's spectral radius would be {spectral_radius}, not < 1")
            }
            other => return KalmanError::Design(other),
        };
        KalmanError::NotDetectable {
            signals: model
                .signals
                .iter()
                .map(|s| s.name())
                .collect::<Vec<_>>()
                .join(", "),
            reason,
        }
    })?;
    let p_prior = sol.p;
    let cp = &model.c * &p_prior; // C·P⁻, p×n
    let s = &cp * &c_t + &model.r;
    let s = (&s + s.transpose()) * 0.5;
    let s_chol = Cholesky::new(s).ok_or(LqrError::InputWeightNotPositiveDefinite)?;
    let gain = s_chol.solve(&cp).transpose(); // (S⁻¹·C·P⁻)ᵀ = P⁻·Cᵀ·S⁻¹, n×p
    let p_post = &p_prior - &gain * &cp;
    let covariance = (&p_post + p_post.transpose()) * 0.5;
    crate::dare::check_finite("L", &gain)?;
    Ok(KalmanDesign {
        signals: model.signals.clone(),
        gain,
        prior_covariance: p_prior,
        covariance,
        phi: model.phi.clone(),
        gamma: model.gamma.clone(),
        c: model.c.clone(),
        d: model.d.clone(),
        estimator_eigenvalues: sol.closed_loop_eigenvalues,
        spectral_radius: sol.closed_loop_spectral_radius,
        residual: sol.residual,
        iterations: sol.iterations,
    })
}
