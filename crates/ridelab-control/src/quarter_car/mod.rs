//! The quarter car's (and each corner's) laws: sliding mode and baseline controllers of
//! the measurement `[ys, ẏs, yus, ẏus]` and one command.
//!
//! # The control problem (paper eqs. 1–2, 10–11, 31–32)
//!
//! The sprung-mass channel of the quarter car is a perturbed double integrator
//!
//! ```text
//! ẋ1 = x2
//! ẋ2 = f(x) + g·ū + d̄,     f = −[bs(x2 − x4) + ks(x1 − x3)] / ms,   g = 1/ms
//! ```
//!
//! with `x = [ys, ẏs, yus, ẏus]` (m, m/s, m, m/s), the actuator command `ū` (N) and a
//! bounded disturbance `d̄ = d/ms` (m/s²) from a disturbance force `d` (N).
//!
//! Sliding variable (eq. 12), with the reference `x1r` (m) and its derivatives:
//!
//! ```text
//! σ = α(x1r − x1) + (ẋ1r − x2)                                   [m/s]
//! φ = α(ẋ1r − x2) + ẍ1r − f                                       [m/s²]   (eq. 14)
//! ```
//!
//! so that `σ̇ = φ − g·ū − d̄` (eq. 13). Every controller here cancels `φ` with the
//! *equivalent control* `ū_eq = ms·φ` (eqs. 7, 18, 35) and adds a switching part:
//!
//! | controller | command `ū` (N) | paper |
//! |---|---|---|
//! | [`Passive`] | `0` | — |
//! | [`Smc`] | `ms·φ + ms·k·s(σ)` | eqs. 7–8 |
//! | [`SuperTwisting`] | `ms·φ + ms·k1·\|σ\|^½·sign σ − ms·v`, `v̇ = −k2·sign σ` | eqs. 19–21, 35–37 |
//! | [`Skyhook`] | `−c_sky·ẏs + c_ground·ẏus` | baseline (Karnopp) |
//! | [`Lqr`] | `−K·x` (`Lqr<4>`: on the measured state) | baseline (discrete LQR gain) |
//!
//! where `s` is `sign` or one of the boundary-layer approximations of [`Switching`].
//! The closed loop on the sliding variable is then `σ̇ = −k·s(σ) − d̄` (SMC) and the
//! super-twisting algorithm `σ̇ = −k1|σ|^½ sign σ + v − d̄`, `v̇ = −k2 sign σ` (HOSMC).
//! The two baselines are static feedback of the measured state, without a sliding
//! variable: the sky-hook (and ground-hook) damper, and linear state feedback with a gain
//! from a discrete LQR design (computed elsewhere, in `ridelab-design`).
//!
//! # Digital implementation
//!
//! Controllers are sampled: [`Controller::step`] is called at `t_k = k·Ts` with the
//! measured state and returns the command held on `[t_k, t_{k+1})`. The super-twisting
//! integral state is advanced by forward Euler, `v_{k+1} = v_k − k2·sign(σ_k)·Ts`, so the
//! command at `t_k` uses `v_k` (docs/model.md §4). `sign(0) = 0`.
//!
//! # Stability conditions
//!
//! With `Δ = D/ms` (m/s²) for a disturbance force bound `D` (N): SMC reaches the sliding
//! surface if `k > Δ` (after eq. 9); the super-twisting controller if `k1 > 2Δ` and
//! `k2 > k1·Δ²/(8(k1 − 2Δ))` (after eq. 29). See [`stability`].
//!
//! All quantities are SI: m, s, kg, N, N/m, N·s/m.

pub mod lanes;
pub mod stability;

pub(crate) mod hosmc;
pub(crate) mod skyhook;
pub(crate) mod smc;

pub use hosmc::SuperTwisting;
pub(crate) use skyhook::feedback_signals;
pub use skyhook::Skyhook;
pub use smc::{Smc, Switching};
pub use stability::Stability;

use crate::{check_non_negative, check_positive, Lqr, ParamError, Real};

/// The sprung-mass reference trajectory at a sample instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reference {
    /// Reference sprung displacement `x1r` (m).
    pub position: f64,
    /// Its rate `ẋ1r` (m/s).
    pub velocity: f64,
    /// Its second derivative `ẍ1r` (m/s²).
    pub acceleration: f64,
}

/// What the controller reads at a sample instant: the plant state and the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Quarter-car state `[ys, ẏs, yus, ẏus]` (m, m/s, m, m/s).
    pub state: [f64; 4],
    /// Reference for the sprung mass.
    pub reference: Reference,
}

impl Measurement {
    /// A measurement of `state` with the zero reference `x1r = ẋ1r = ẍ1r = 0`.
    pub const fn regulate(state: [f64; 4]) -> Self {
        Self {
            state,
            reference: Reference {
                position: 0.0,
                velocity: 0.0,
                acceleration: 0.0,
            },
        }
    }
}

/// The controller's nominal model of the sprung-mass channel, used by the equivalent
/// control `ū_eq = ms·φ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NominalModel {
    /// Sprung mass `ms` (kg), > 0.
    pub sprung_mass: f64,
    /// Suspension stiffness `ks` (N/m).
    pub suspension_stiffness: f64,
    /// Suspension damping `bs` (N·s/m).
    pub suspension_damping: f64,
}

impl NominalModel {
    /// The paper's (Quanser rig) values: `ms = 2.45 kg`, `ks = 900 N/m`, `bs = 7.5 N·s/m`.
    pub const PAPER: Self = Self {
        sprung_mass: 2.45,
        suspension_stiffness: 900.0,
        suspension_damping: 7.5,
    };

    /// The drift `f = −[bs(x2 − x4) + ks(x1 − x3)]/ms` (m/s²) of eq. 32.
    #[inline]
    pub fn drift(&self, x: &[f64; 4]) -> f64 {
        -(self.suspension_damping * (x[1] - x[3]) + self.suspension_stiffness * (x[0] - x[2]))
            / self.sprung_mass
    }
}

/// Sliding variable `σ = α(x1r − x1) + (ẋ1r − x2)` (m/s, eq. 12) for slope `alpha`
/// (1/s), evaluated as one fused multiply-add, `fma(α, x1r − x1, ẋ1r − x2)`: one
/// rounding fewer, and four cycles fewer on the loop's critical path (state → `σ` →
/// command → state).
#[inline(always)]
pub fn sliding_variable(alpha: f64, m: &Measurement) -> f64 {
    sliding_variable_of(alpha, &m.state, &m.reference)
}

/// [`sliding_variable`] for any [`Real`] (one lane per vector lane).
#[inline(always)]
pub fn sliding_variable_of<V: Real>(alpha: V, x: &[V; 4], r: &Reference) -> V {
    alpha.mul_add(V::splat(r.position) - x[0], V::splat(r.velocity) - x[1])
}

/// Sliding variable `σ` (m/s, eq. 12) and `φ` (m/s², eq. 14) for slope `alpha` (1/s).
#[inline]
pub fn sliding_terms(model: &NominalModel, alpha: f64, m: &Measurement) -> (f64, f64) {
    let x = &m.state;
    let r = &m.reference;
    let sigma = sliding_variable(alpha, m);
    let phi = alpha * (r.velocity - x[1]) + r.acceleration - model.drift(x);
    (sigma, phi)
}

/// Sliding variable `σ` (m/s) and the equivalent control `ū_eq = ms·φ` (N), the latter
/// computed as `ms·(α(ẋ1r − x2) + ẍ1r) + bs(x2 − x4) + ks(x1 − x3)` — the same quantity
/// without the division by `ms` that `φ` carries and the multiplication that undoes it
/// (cheaper, and one rounding fewer).
#[inline]
pub fn sliding_and_equivalent(model: &NominalModel, alpha: f64, m: &Measurement) -> (f64, f64) {
    sliding_and_equivalent_of(model, alpha, &m.state, &m.reference)
}

/// [`sliding_and_equivalent`] for any [`Real`].
#[inline(always)]
pub fn sliding_and_equivalent_of<V: Real>(
    model: &NominalModel,
    alpha: V,
    x: &[V; 4],
    r: &Reference,
) -> (V, V) {
    let (sigma, equivalent, _) = sliding_equivalent_and_suspension_of(model, alpha, x, r);
    (sigma, equivalent)
}

/// [`sliding_and_equivalent_of`] and the nominal suspension force it contains,
/// `bs(x2 − x4) + ks(x1 − x3)` (N): `(σ, ū_eq, suspension)`.
#[inline(always)]
pub fn sliding_equivalent_and_suspension_of<V: Real>(
    model: &NominalModel,
    alpha: V,
    x: &[V; 4],
    r: &Reference,
) -> (V, V, V) {
    let sigma = sliding_variable_of(alpha, x, r);
    let suspension = V::splat(model.suspension_damping) * (x[1] - x[3])
        + V::splat(model.suspension_stiffness) * (x[0] - x[2]);
    let equivalent = V::splat(model.sprung_mass)
        * (alpha * (V::splat(r.velocity) - x[1]) + V::splat(r.acceleration))
        + suspension;
    (sigma, equivalent, suspension)
}

/// Internal signals of the last [`Controller::step`], for plots and diagnostics.
///
/// `command = equivalent + switching`. The static feedback laws ([`Skyhook`], [`Lqr`])
/// have no sliding variable and no equivalent control: they report `sigma = integral =
/// equivalent = 0` and `switching = command`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signals {
    /// Sliding variable `σ` (m/s).
    pub sigma: f64,
    /// Super-twisting integral state `v` used in this step (m/s²); 0 for other controllers.
    pub integral: f64,
    /// Equivalent control `ms·φ` (N).
    pub equivalent: f64,
    /// Switching (discontinuous) part of the command (N).
    pub switching: f64,
    /// Total command `ū` (N).
    pub command: f64,
}

/// A digital controller: called once per sample, returns the command to hold.
pub trait Controller {
    /// Compute the command `ū_k` (N) from the measurement at `t_k`; `dt` (s) is the
    /// sample period `Ts` over which the command will be held. Never fails.
    fn step(&mut self, measurement: &Measurement, dt: f64) -> f64;
    /// Return to the initial state (integral states zero).
    fn reset(&mut self);
    /// Internal signals of the last step (all zero before the first step).
    fn signals(&self) -> Signals;
}

/// The passive suspension: `ū = 0`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Passive;

impl Controller for Passive {
    #[inline]
    fn step(&mut self, _: &Measurement, _: f64) -> f64 {
        0.0
    }
    fn reset(&mut self) {}
    fn signals(&self) -> Signals {
        Signals::default()
    }
}

/// Any of the crate's controllers, dispatched by `match` (no allocation, no vtable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyController {
    /// See [`Passive`].
    Passive(Passive),
    /// See [`Smc`].
    Smc(Smc),
    /// See [`SuperTwisting`].
    SuperTwisting(SuperTwisting),
    /// See [`Skyhook`].
    Skyhook(Skyhook),
    /// See [`Lqr`] (the quarter car's: four states).
    Lqr(Lqr<4>),
}

impl Controller for AnyController {
    #[inline]
    fn step(&mut self, m: &Measurement, dt: f64) -> f64 {
        match self {
            Self::Passive(c) => c.step(m, dt),
            Self::Smc(c) => c.step(m, dt),
            Self::SuperTwisting(c) => c.step(m, dt),
            Self::Skyhook(c) => c.step(m, dt),
            Self::Lqr(c) => c.step(m, dt),
        }
    }
    fn reset(&mut self) {
        match self {
            Self::Passive(c) => c.reset(),
            Self::Smc(c) => c.reset(),
            Self::SuperTwisting(c) => c.reset(),
            Self::Skyhook(c) => c.reset(),
            Self::Lqr(c) => c.reset(),
        }
    }
    fn signals(&self) -> Signals {
        match self {
            Self::Passive(c) => c.signals(),
            Self::Smc(c) => c.signals(),
            Self::SuperTwisting(c) => c.signals(),
            Self::Skyhook(c) => c.signals(),
            Self::Lqr(c) => c.signals(),
        }
    }
}

pub(crate) fn check_model(m: &NominalModel) -> Result<(), ParamError> {
    check_positive("sprung_mass", m.sprung_mass)?;
    check_non_negative("suspension_stiffness", m.suspension_stiffness)?;
    check_non_negative("suspension_damping", m.suspension_damping)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliding_terms_match_hand_computation() {
        // x = [0.01, -0.2, 0.003, 0.1], alpha = 10, zero reference, paper model:
        // sigma = 10(0 - 0.01) + (0 + 0.2) = 0.1
        // f = -[7.5(-0.3) + 900(0.007)]/2.45 = -(−2.25 + 6.3)/2.45 = -4.05/2.45
        // phi = 10(0 + 0.2) - f = 2 + 4.05/2.45
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        let (s, p) = sliding_terms(&NominalModel::PAPER, 10.0, &m);
        assert!((s - 0.1).abs() < 1e-15);
        assert!((p - (2.0 + 4.05 / 2.45)).abs() < 1e-13);
        let (s2, eq) = sliding_and_equivalent(&NominalModel::PAPER, 10.0, &m);
        assert_eq!(s2, s);
        assert!((eq - 2.45 * p).abs() < 1e-13);
    }

    #[test]
    fn any_controller_dispatches_to_the_baselines() {
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        let mut sky = Skyhook::new(60.0, 15.0).unwrap();
        let mut lqr = Lqr::new([100.0, -20.0, 3000.0, 0.5]).unwrap();
        let mut any_sky = AnyController::Skyhook(sky);
        let mut any_lqr = AnyController::Lqr(lqr);
        assert_eq!(any_sky.step(&m, 1e-3), sky.step(&m, 1e-3));
        assert_eq!(any_lqr.step(&m, 1e-3), lqr.step(&m, 1e-3));
        assert_eq!(any_sky.signals(), sky.signals());
        assert_eq!(any_lqr.signals(), lqr.signals());
        any_sky.reset();
        any_lqr.reset();
        assert_eq!(any_sky.signals(), Signals::default());
        assert_eq!(any_lqr.signals(), Signals::default());
    }

    #[test]
    fn passive_is_zero() {
        let mut c = Passive;
        assert_eq!(
            c.step(&Measurement::regulate([1.0, 2.0, 3.0, 4.0]), 1e-3),
            0.0
        );
        assert_eq!(c.signals(), Signals::default());
    }
}
