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
//!
//! # Anti-windup: the conditioned super-twisting algorithm
//!
//! When the actuator saturates the command at `±F` (N, docs/model.md §8), the integral
//! `v` of the plain law keeps integrating `−k2·sign(σ)` while the command cannot follow,
//! and winds up. [`SuperTwisting::with_anti_windup`] conditions it (the conditioning
//! technique of Hanus, applied to the super-twisting algorithm by Seeber and
//! Reichhartinger, Automatica 116, 2020): the integrator is driven by the *realisable*
//! sliding variable `σ̄`, the one for which the unsaturated law would have given the
//! saturated command `ū_s = clamp(ū, −F, F)`:
//!
//! ```text
//! ms·k1·|σ̄|^½·sign(σ̄) = ms·k1·|σ|^½·sign(σ) + (ū_s − ū)
//! v_{k+1} = v_k − k2·sign(σ̄_k)·Ts
//! ```
//!
//! so `sign(σ̄) = sign(ms·k1·|σ|^½·sign σ + ū_s − ū)`. Unsaturated (`ū_s = ū`) this is
//! `sign(σ)` for `k1 > 0`: the plain law, bit for bit. Saturated, the integrator moves
//! `v` toward the value at which the command leaves the limit, instead of away from it.
//! With `k1 = 0` the realisable error is 0 while unsaturated and `v` holds.

use super::check_model;
use crate::reference_model::{advance, tracked};
use crate::SkyhookReference;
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
    /// The force limit `F` (N) of the conditioned law; `None`: the plain law.
    limit: Option<f64>,
    /// The reference body it tracks (docs/model.md §17), if any.
    reference_model: Option<SkyhookReference>,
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
            limit: None,
            reference_model: None,
            v: 0.0,
            last: Signals::default(),
        })
    }

    /// The same law tracking the reference body `model` (docs/model.md §17) instead of
    /// the reference a measurement carries.
    pub fn with_reference_model(mut self, model: SkyhookReference) -> Self {
        self.reference_model = Some(model);
        self
    }

    /// The reference body it tracks, if any (its state is the one the next step uses).
    pub fn reference_model(&self) -> Option<&SkyhookReference> {
        self.reference_model.as_ref()
    }

    /// The same controller with the conditioned integrator (module docs) for the
    /// actuator's force limit `force_limit` (N, > 0, finite).
    pub fn with_anti_windup(mut self, force_limit: f64) -> Result<Self, ParamError> {
        check_positive("force_limit", force_limit)?;
        if !force_limit.is_finite() {
            return Err(ParamError::NotFinite("force_limit"));
        }
        self.limit = Some(force_limit);
        Ok(self)
    }

    /// The force limit `F` (N) of the conditioned integrator, if it has one.
    pub fn anti_windup(&self) -> Option<f64> {
        self.limit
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
    let c = command_of(model, (alpha, k1), *v, x, r);
    // (k2·s)·dt as s·(k2·dt): the same bits, s being −1, 0 or 1 and k2·dt ≥ 0 (a
    // product's rounding is symmetric), with k2·dt formed once per run, not per step
    *v = *v - c.sign * (k2 * V::splat(dt));
    (c.sigma, c.equivalent, c.switching, c.suspension)
}

/// One sample's command of the law, before the integrator moves.
struct Command<V> {
    sigma: V,
    sign: V,
    /// `ms·k1·sign(σ)` (N·s^½/m^½).
    gain: V,
    root: V,
    equivalent: V,
    switching: V,
    suspension: V,
}

#[inline(always)]
fn command_of<V: Real>(
    model: &NominalModel,
    (alpha, k1): (V, V),
    v: V,
    x: &[V; 4],
    r: &Reference,
) -> Command<V> {
    let (sigma, equivalent, suspension) =
        crate::sliding_equivalent_and_suspension_of(model, alpha, x, r);
    let sign = sigma.sign();
    let ms = V::splat(model.sprung_mass);
    let gain = ms * k1 * sign;
    let root = sigma.abs().sqrt();
    // ms·(k1·√|σ|·s − v) evaluated as fma(√|σ|, (ms·k1)·s, −ms·v): the factors that do
    // not wait for the square root are formed beside it (·s is exact: s ∈ {−1, 0, 1}),
    // so one operation, not four, follows it on the loop's critical path
    let switching = root.mul_add(gain, -(ms * v));
    Command {
        sigma,
        sign,
        gain,
        root,
        equivalent,
        switching,
        suspension,
    }
}

/// [`law_and_suspension_of`] with the conditioned integrator of the module docs for the
/// force limit `limit` (N): `(σ, ū_eq, ū_sw, suspension)`, advancing `v` by
/// `−k2·sign(σ̄)·Ts`.
#[inline(always)]
pub fn conditioned_law_of<V: Real>(
    model: &NominalModel,
    (alpha, k1, k2): (V, V, V),
    v: &mut V,
    x: &[V; 4],
    r: &Reference,
    dt: f64,
    limit: V,
) -> (V, V, V, V) {
    let c = command_of(model, (alpha, k1), *v, x, r);
    let command = c.equivalent + c.switching;
    // ms·k1·|σ|^½·sign σ plus what the saturation takes off the command (0 unsaturated)
    let excess = command.clamp_sym(limit) - command;
    let realisable = (c.root * c.gain + excess).sign();
    *v = *v - realisable * (k2 * V::splat(dt));
    (c.sigma, c.equivalent, c.switching, c.suspension)
}

impl SuperTwisting {
    pub(crate) fn parts(&self) -> (NominalModel, f64, f64, f64) {
        (self.model, self.alpha, self.k1, self.k2)
    }
}

impl Controller for SuperTwisting {
    #[inline]
    fn step(&mut self, m: &Measurement, dt: f64) -> f64 {
        let m = &tracked(&self.reference_model, m);
        let integral = self.v;
        let gains = (self.alpha, self.k1, self.k2);
        let (sigma, equivalent, switching) = match self.limit {
            None => law(&self.model, gains, &mut self.v, m, dt),
            Some(limit) => {
                let (s, e, w, _) = conditioned_law_of(
                    &self.model,
                    gains,
                    &mut self.v,
                    &m.state,
                    &m.reference,
                    dt,
                    limit,
                );
                (s, e, w)
            }
        };
        advance(&mut self.reference_model, m);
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
        if let Some(r) = &mut self.reference_model {
            r.reset();
        }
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

    /// Unsaturated, the conditioned law is the plain law, bit for bit.
    #[test]
    fn anti_windup_is_the_plain_law_while_unsaturated() {
        let plain = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let mut a = plain;
        let mut b = plain.with_anti_windup(1e6).unwrap();
        let mut x = [0.004, -0.02, 0.001, 0.3];
        for k in 0..2000 {
            // a deterministic wander through both signs of σ
            let t = k as f64 * 1e-3;
            x[0] = 0.01 * (7.0 * t).sin();
            x[1] = 0.07 * (7.0 * t).cos();
            x[2] = 0.002 * (40.0 * t).sin();
            x[3] = 0.08 * (40.0 * t).cos();
            let m = Measurement::regulate(x);
            assert_eq!(a.step(&m, 1e-3).to_bits(), b.step(&m, 1e-3).to_bits());
            assert_eq!(a.integral().to_bits(), b.integral().to_bits());
        }
    }

    /// Saturated, one step integrates `−k2·sign(σ̄)·Ts` with the realisable sign.
    #[test]
    fn a_saturated_step_unwinds_the_integral() {
        let (k1, k2, ts, f) = (1.43, 9.69, 1e-3, 39.0);
        let c = SuperTwisting::new(NominalModel::PAPER, 10.0, k1, k2).unwrap();
        let mut plain = c.with_integral(-100.0).unwrap();
        let mut cond = c
            .with_anti_windup(f)
            .unwrap()
            .with_integral(-100.0)
            .unwrap();
        // at rest with ys = yus = −0.01 m: σ = 0.1 m/s, ū_eq = 0, ū = 2.45·(k1·√0.1 + 100) ≫ F
        let m = Measurement::regulate([-0.01, 0.0, -0.01, 0.0]);
        let u = plain.step(&m, ts);
        assert_eq!(
            cond.step(&m, ts).to_bits(),
            u.to_bits(),
            "the command itself is the law's"
        );
        assert!(u > f);
        // σ > 0 winds the plain integral further down; σ̄ < 0 (2.45·k1·√0.1 + 39 − ū < 0)
        assert_eq!(plain.integral(), -100.0 - k2 * ts);
        assert_eq!(cond.integral(), -100.0 + k2 * ts);
    }

    /// Held saturated, the plain integral grows without bound; the conditioned one settles
    /// where its own part of the command sits at the limit: `|ū_eq − ms·v − F| ≤ ms·k2·Ts`.
    #[test]
    fn held_saturated_the_conditioned_integral_stays_at_the_limit() {
        let (k2, ts, f) = (9.69, 1e-3, 3.0);
        let c = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, k2).unwrap();
        let (mut plain, mut cond) = (c, c.with_anti_windup(f).unwrap());
        // a suspension compressed by 1 cm, body at rest: ū_eq = ks·0.01 = 9 N, σ = 0.1 m/s
        let m = Measurement::regulate([-0.01, 0.0, -0.02, 0.0]);
        let n = 10_000;
        for _ in 0..n {
            plain.step(&m, ts);
            cond.step(&m, ts);
            assert!(cond.signals().command > f, "held saturated");
        }
        assert!((plain.integral() + n as f64 * k2 * ts).abs() < 1e-9);
        let e = cond.signals().equivalent;
        let ms = NominalModel::PAPER.sprung_mass;
        assert!((e - ms * cond.integral() - f).abs() <= ms * k2 * ts * (1.0 + 1e-12));
    }
}
