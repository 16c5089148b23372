//! Super-twisting (second-order) sliding mode control with equivalent control
//! (paper eqs. 18–21 and 35–37).
//!
//! ```text
//! ū   = ms·φ + ms·k1·|σ|^½·sign(σ) − ms·v                         [N]
//! v̇   = −k2·sign(σ)                                               [m/s³]
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `k1` | proportional super-twisting gain | m^½/s^(3/2) |
//! | `k2` | integral super-twisting gain | m/s³ |
//! | `v` | integral state | m/s² |
//! | `α` | sliding-surface slope | 1/s |
//!
//! Digital form (docs/model.md §4): at `t_k` the command uses `v_k`, then
//! `v_{k+1} = v_k − k2·sign(σ_k)·Ts` (forward Euler), `v_0 = 0`. The closed loop on the
//! sliding variable is the super-twisting algorithm of Levant (1993, 2003); sampled, its
//! steady accuracy is `|σ| = O(Ts²)` against `O(Ts)` for first-order SMC.

use super::check_model;
use crate::{
    check_non_negative, check_positive, Controller, Measurement, NominalModel, ParamError, Real,
    Reference, Signals,
};

/// Super-twisting sliding mode controller with equivalent control (the paper's HOSMC).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuperTwisting {
    model: NominalModel,
    alpha: f64,
    k1: f64,
    k2: f64,
    v: f64,
    last: Signals,
}

impl SuperTwisting {
    /// A controller with slope `alpha` (1/s, > 0) and gains `k1`, `k2` (≥ 0); checked
    /// here so that `step` never fails.
    pub fn new(model: NominalModel, alpha: f64, k1: f64, k2: f64) -> Result<Self, ParamError> {
        check_model(&model)?;
        check_positive("alpha", alpha)?;
        check_non_negative("k1", k1)?;
        check_non_negative("k2", k2)?;
        Ok(Self {
            model,
            alpha,
            k1,
            k2,
            v: 0.0,
            last: Signals::default(),
        })
    }

    /// The gains `(k1, k2)`.
    pub fn gains(&self) -> (f64, f64) {
        (self.k1, self.k2)
    }

    /// The integral state `v` (m/s²) that the next step will use.
    pub fn integral(&self) -> f64 {
        self.v
    }

    /// The same controller with the integral state `v` (m/s², finite) for its next step:
    /// to carry the state across a change of gains, or to restore a saved one (the
    /// recorded signals of the last step are not part of the state).
    pub fn with_integral(mut self, v: f64) -> Result<Self, ParamError> {
        if !v.is_finite() {
            return Err(ParamError::NotFinite("v"));
        }
        self.v = v;
        Ok(self)
    }
}

/// One sample of the super-twisting law (eqs. 35–37): returns `(σ, ū_eq, ū_sw)` for
/// the integral state `v = v_k` and advances it to `v_{k+1}`. The one implementation of
/// the law, shared by [`SuperTwisting`] and [`crate::lanes::SuperTwistingLanes`].
#[inline(always)]
pub(crate) fn law(
    model: &NominalModel,
    (alpha, k1, k2): (f64, f64, f64),
    v: &mut f64,
    m: &Measurement,
    dt: f64,
) -> (f64, f64, f64) {
    law_of(model, (alpha, k1, k2), v, &m.state, &m.reference, dt)
}

/// [`law`] for any [`Real`]: `(σ, ū_eq, ū_sw)` (m/s, N, N), advancing `v`.
#[inline(always)]
pub fn law_of<V: Real>(
    model: &NominalModel,
    gains: (V, V, V),
    v: &mut V,
    x: &[V; 4],
    r: &Reference,
    dt: f64,
) -> (V, V, V) {
    let (sigma, equivalent, switching, _) = law_and_suspension_of(model, gains, v, x, r, dt);
    (sigma, equivalent, switching)
}

/// [`law_of`] and the nominal suspension force its equivalent control contains (N):
/// `(σ, ū_eq, ū_sw, suspension)`.
#[inline(always)]
pub fn law_and_suspension_of<V: Real>(
    model: &NominalModel,
    (alpha, k1, k2): (V, V, V),
    v: &mut V,
    x: &[V; 4],
    r: &Reference,
    dt: f64,
) -> (V, V, V, V) {
    let (sigma, equivalent, suspension) =
        crate::sliding_equivalent_and_suspension_of(model, alpha, x, r);
    let s = sigma.sign();
    let ms = V::splat(model.sprung_mass);
    // ms·(k1·√|σ|·s − v) evaluated as fma(√|σ|, (ms·k1)·s, −ms·v): the factors that do
    // not wait for the square root are formed beside it (·s is exact: s ∈ {−1, 0, 1}),
    // so one operation, not four, follows it on the loop's critical path
    let switching = sigma.abs().sqrt().mul_add(ms * k1 * s, -(ms * *v));
    // (k2·s)·dt as s·(k2·dt): the same bits, s being −1, 0 or 1 and k2·dt ≥ 0 (a
    // product's rounding is symmetric), with k2·dt formed once per run, not per step
    *v = *v - s * (k2 * V::splat(dt));
    (sigma, equivalent, switching, suspension)
}

impl SuperTwisting {
    pub(crate) fn parts(&self) -> (NominalModel, f64, f64, f64) {
        (self.model, self.alpha, self.k1, self.k2)
    }
}

impl Controller for SuperTwisting {
    #[inline]
    fn step(&mut self, m: &Measurement, dt: f64) -> f64 {
        let integral = self.v;
        let (sigma, equivalent, switching) = law(
            &self.model,
            (self.alpha, self.k1, self.k2),
            &mut self.v,
            m,
            dt,
        );
        let command = equivalent + switching;
        self.last = Signals {
            sigma,
            integral,
            equivalent,
            switching,
            command,
        };
        command
    }

    fn reset(&mut self) {
        self.v = 0.0;
        self.last = Signals::default();
    }

    fn signals(&self) -> Signals {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_state_is_forward_euler_and_used_before_update() {
        let mut c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        // x1 = -0.01 (below reference), at rest: sigma = 10 * 0.01 = 0.1 > 0.
        let m = Measurement::regulate([-0.01, 0.0, -0.01, 0.0]);
        let u0 = c.step(&m, 1e-3);
        // f = 0 (no relative motion): phi = 0; v_0 = 0.
        assert!((u0 - 2.45 * 1.43 * 0.1f64.sqrt()).abs() < 1e-14);
        assert_eq!(c.signals().integral, 0.0);
        assert!((c.integral() + 9.69e-3).abs() < 1e-17);
        let u1 = c.step(&m, 1e-3);
        assert!((u1 - (u0 + 2.45 * 9.69e-3)).abs() < 1e-14);
        c.reset();
        assert_eq!(c.integral(), 0.0);
    }

    #[test]
    fn sigma_zero_holds_integral() {
        let mut c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.0, 5.0).unwrap();
        let u = c.step(&Measurement::regulate([0.0; 4]), 1e-3);
        assert_eq!(u, 0.0);
        assert_eq!(c.integral(), 0.0);
    }
}
