//! First-order sliding mode control (paper eqs. 7–8).
//!
//! ```text
//! ū = ms·φ + ms·k·s(σ)                                            [N]
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `k` | switching gain (reaching rate) | m/s² |
//! | `α` | sliding-surface slope | 1/s |
//! | `ε` | boundary layer of `sat`/`sigmoid` | m/s |
//!
//! The switching function `s` is `sign` (the paper's), or one of the continuous
//! approximations the paper's §I cites as chattering remedies: `sat(σ/ε)` (boundary
//! layer) or the sigmoid-like `σ/(|σ| + ε)`.

use super::check_model;
use crate::reference_model::{advance, tracked};
use crate::SkyhookReference;
use crate::{
    check_non_negative, check_positive, Controller, Measurement, NominalModel, ParamError, Real,
    Reference, Signals,
};

/// The switching function `s(σ)` of the first-order SMC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching {
    /// `sign(σ)`, with `sign(0) = 0`.
    Sign,
    /// `clamp(σ/ε, −1, 1)` with boundary layer `ε` (m/s) > 0.
    Saturation {
        /// Boundary layer `ε` (m/s).
        boundary_layer: f64,
    },
    /// `σ/(|σ| + ε)` with `ε` (m/s) > 0.
    Sigmoid {
        /// Boundary layer `ε` (m/s).
        boundary_layer: f64,
    },
}

impl Switching {
    /// Evaluate `s(σ)` (dimensionless, in `[−1, 1]`).
    #[inline]
    pub fn eval(&self, sigma: f64) -> f64 {
        self.eval_of(sigma)
    }

    /// [`Switching::eval`] for any [`Real`].
    #[inline(always)]
    pub fn eval_of<V: Real>(&self, sigma: V) -> V {
        match *self {
            Self::Sign => sigma.sign(),
            Self::Saturation { boundary_layer } => (sigma / V::splat(boundary_layer)).clamp_unit(),
            Self::Sigmoid { boundary_layer } => sigma / (sigma.abs() + V::splat(boundary_layer)),
        }
    }
}

/// First-order sliding mode controller with equivalent control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smc {
    model: NominalModel,
    alpha: f64,
    k: f64,
    switching: Switching,
    /// The reference body it tracks (docs/model.md §17), if any.
    reference_model: Option<SkyhookReference>,
    last: Signals,
}

impl Smc {
    /// A controller with slope `alpha` (1/s, > 0), gain `k` (m/s², ≥ 0) and switching
    /// function `switching`; parameters are checked here so that `step` never fails.
    pub fn new(
        model: NominalModel,
        alpha: f64,
        k: f64,
        switching: Switching,
    ) -> Result<Self, ParamError> {
        check_model(&model)?;
        check_positive("alpha", alpha)?;
        check_non_negative("k", k)?;
        match switching {
            Switching::Sign => {}
            Switching::Saturation { boundary_layer } | Switching::Sigmoid { boundary_layer } => {
                check_positive("boundary_layer", boundary_layer)?
            }
        }
        Ok(Self {
            model,
            alpha,
            k,
            switching,
            reference_model: None,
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

    /// The switching gain `k` (m/s²).
    pub fn gain(&self) -> f64 {
        self.k
    }
}

/// One sample of the SMC law (eqs. 7–8) with switching function `s`: returns
/// `(σ, ū_eq, ū_sw)`. The one implementation of the law, shared by [`Smc`] and
/// [`crate::lanes::SmcLanes`] (which passes `s` with its variant known, so that the
/// lane loop vectorises).
#[inline(always)]
pub(crate) fn law(
    model: &NominalModel,
    s: impl Fn(f64) -> f64,
    (alpha, k): (f64, f64),
    m: &Measurement,
) -> (f64, f64, f64) {
    law_of(model, s, (alpha, k), &m.state, &m.reference)
}

/// [`law`] for any [`Real`].
#[inline(always)]
pub fn law_of<V: Real>(
    model: &NominalModel,
    s: impl Fn(V) -> V,
    (alpha, k): (V, V),
    x: &[V; 4],
    r: &Reference,
) -> (V, V, V) {
    let (sigma, equivalent) = crate::sliding_and_equivalent_of(model, alpha, x, r);
    (sigma, equivalent, switching_part(model, k, s(sigma)))
}

/// The switching part `ms·k·s` (N) of the law for the switching function's value `s`.
#[inline(always)]
pub fn switching_part<V: Real>(model: &NominalModel, k: V, s: V) -> V {
    V::splat(model.sprung_mass) * k * s
}

impl Smc {
    pub(crate) fn parts(&self) -> (NominalModel, Switching, f64, f64) {
        (self.model, self.switching, self.alpha, self.k)
    }
}

impl Controller for Smc {
    #[inline]
    fn step(&mut self, m: &Measurement, _dt: f64) -> f64 {
        let m = &tracked(&self.reference_model, m);
        let (sigma, equivalent, switching) = law(
            &self.model,
            |x| self.switching.eval(x),
            (self.alpha, self.k),
            m,
        );
        advance(&mut self.reference_model, m);
        let command = equivalent + switching;
        self.last = Signals {
            sigma,
            integral: 0.0,
            equivalent,
            switching,
            command,
        };
        command
    }

    fn reset(&mut self) {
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
    fn switching_functions() {
        let sat = Switching::Saturation {
            boundary_layer: 0.1,
        };
        assert_eq!(sat.eval(0.05), 0.5);
        assert_eq!(sat.eval(0.5), 1.0);
        assert_eq!(sat.eval(-0.5), -1.0);
        let sig = Switching::Sigmoid {
            boundary_layer: 0.1,
        };
        assert!((sig.eval(0.1) - 0.5).abs() < 1e-15);
        assert!((sig.eval(-0.3) + 0.75).abs() < 1e-15);
        assert_eq!(Switching::Sign.eval(0.0), 0.0);
    }

    #[test]
    fn command_is_equivalent_plus_switching() {
        let mut c = Smc::new(NominalModel::PAPER, 10.0, 0.55, Switching::Sign).unwrap();
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        let u = c.step(&m, 1e-3);
        // sigma = 0.1 > 0, phi = 2 + 4.05/2.45 (see lib tests)
        let expect = 2.45 * (2.0 + 4.05 / 2.45) + 2.45 * 0.55;
        assert!((u - expect).abs() < 1e-12);
        let s = c.signals();
        assert_eq!(s.command, u);
        assert!((s.equivalent + s.switching - u).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters() {
        let m = NominalModel::PAPER;
        assert_eq!(
            Smc::new(m, 0.0, 1.0, Switching::Sign),
            Err(ParamError::NotPositive("alpha"))
        );
        assert_eq!(
            Smc::new(m, 1.0, -1.0, Switching::Sign),
            Err(ParamError::Negative("k"))
        );
        assert_eq!(
            Smc::new(m, 1.0, f64::NAN, Switching::Sign),
            Err(ParamError::NotFinite("k"))
        );
        assert_eq!(
            Smc::new(
                m,
                1.0,
                1.0,
                Switching::Sigmoid {
                    boundary_layer: 0.0
                }
            ),
            Err(ParamError::NotPositive("boundary_layer"))
        );
    }
}
