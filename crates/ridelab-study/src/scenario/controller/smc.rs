//! `smc`: first-order sliding mode control with equivalent control (eqs. 7–8),
//! `ū = ms·φ + ms·k·s(σ)` on the surface `σ = ẋ1 + α·x1` (docs/model.md §4); the
//! switching function `s` is `sign` (the paper's), `sat` or `sigmoid` with a boundary
//! layer `ε`. Stability (docs/model.md §4): `k > Δ`, `Δ = D/ms`.

use ridelab_control::lanes::SmcLanes;
use ridelab_control::{stability, AnyController, ParamError, Smc, Stability, Switching};
use ridelab_controller::params::{self, RidelabParams};
use serde::Deserialize;

use super::{
    switching_name, BankRun, ControllerKind, KeyValue, Kind, LawModel, ReferenceSpec,
    DEFAULT_BOUNDARY_LAYER,
};
use crate::output::Margins;
use crate::scenario::raw::{self, Choice, MPerS, MPerS2, Num, PerSecond, SwitchingNames, Unit};
use crate::scenario::spec::{non_negative, positive};
use crate::scenario::tunable::TunedParameter;

/// `smc`'s parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcSpec {
    /// Sliding-surface slope `α` (1/s), > 0.
    pub alpha: f64,
    /// Gain `k` (m/s²), ≥ 0.
    pub k: f64,
    /// Switching function `s`.
    pub switching: Switching,
    /// The reference the law tracks.
    pub reference: ReferenceSpec,
}

/// `[controller]` keys of `kind = "smc"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct Raw {
    alpha: Option<Num<PerSecond>>,
    k: Option<Num<MPerS2>>,
    switching: Option<Choice<SwitchingNames>>,
    boundary_layer: Option<Num<MPerS>>,
    reference: Option<Choice<raw::ReferenceNames>>,
    reference_damping_ratio: Option<Num<raw::Ratio>>,
}

impl Kind for SmcSpec {
    const KIND: ControllerKind = ControllerKind::Smc;
    const NAME: &'static str = "smc";
    const LABEL: &'static str = "SMC";
    const USES_MODEL: bool = true;
    const SLIDING: bool = true;
    const TUNED: &'static [TunedParameter] = &[
        TunedParameter::gain("k", raw::MPerS2::NAME, 5.0),
        TunedParameter::ALPHA,
    ];
    const CONSTRAINTS: usize = 1;
    const STABILITY_UNITS: &'static [(&'static str, &'static str)] =
        &[("stability.k_minus_delta", "m/s^2")];
    type Raw = Raw;
    type Law = Smc;
    type Bank<const L: usize> = SmcLanes<L>;

    fn defaults() -> Self {
        Self {
            alpha: super::hosmc::DEFAULT_ALPHA,
            k: 0.55,
            switching: Switching::Sign,
            reference: ReferenceSpec::Zero,
        }
    }
    fn from_raw(r: Raw, d: Self) -> Result<Self, (&'static str, String)> {
        let sw = r.switching.map_or("sign", |c| c.0);
        if r.boundary_layer.is_some() && sw == "sign" {
            return Err((
                "boundary_layer",
                "only applies with switching = \"sat\" or \"sigmoid\", not with \"sign\"; remove it or choose one of those".into(),
            ));
        }
        let boundary_layer = r.boundary_layer.map_or(DEFAULT_BOUNDARY_LAYER, |n| n.0);
        Ok(Self {
            alpha: r.alpha.map_or(d.alpha, |n| n.0),
            k: r.k.map_or(d.k, |n| n.0),
            switching: match sw {
                "sat" => Switching::Saturation { boundary_layer },
                "sigmoid" => Switching::Sigmoid { boundary_layer },
                _ => Switching::Sign,
            },
            reference: ReferenceSpec::from_raw(r.reference, r.reference_damping_ratio)?,
        })
    }
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        vec![
            ("alpha", self.alpha, raw::PerSecond::NAME),
            ("k", self.k, raw::MPerS2::NAME),
        ]
    }
    fn keys(&self) -> Vec<(&'static str, KeyValue)> {
        let mut keys = super::numeric_keys(self.parameters());
        keys.push(("switching", KeyValue::Text(switching_name(&self.switching))));
        match self.switching {
            Switching::Sign => {}
            Switching::Saturation { boundary_layer } | Switching::Sigmoid { boundary_layer } => {
                keys.push((
                    "boundary_layer",
                    KeyValue::Num(boundary_layer, raw::MPerS::NAME),
                ));
            }
        }
        self.reference.keys(&mut keys);
        keys
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        positive::<raw::PerSecond>("alpha", self.alpha)?;
        non_negative::<raw::MPerS2>("k", self.k)?;
        self.reference.check()?;
        match self.switching {
            Switching::Sign => Ok(()),
            Switching::Saturation { boundary_layer } | Switching::Sigmoid { boundary_layer } => {
                positive::<raw::MPerS>("boundary_layer", boundary_layer)
            }
        }
    }
    fn set(&mut self, name: &str, value: f64) {
        match name {
            "k" => self.k = value,
            "alpha" => self.alpha = value,
            other => debug_assert!(false, "smc tunes no {other}"),
        }
    }
    fn constraints(&self, delta: f64) -> Vec<f64> {
        vec![delta - self.k]
    }
    fn stability(&self, delta: f64) -> Option<Stability> {
        Some(stability::smc(self.k, delta))
    }
    fn margins(&self, s: &Stability) -> Option<Margins> {
        Some(Margins::Smc {
            k_minus_delta: crate::output::finite(s.margin_1),
        })
    }
    /// The band of docs/model.md §13: `(k + Δ)·Ts` with `sign`, plus the boundary
    /// layer's share `ε·Δ/k` (`sat`) or `ε·Δ/(k − Δ)` (`sigmoid`).
    fn sliding_band(&self, delta: f64, _disturbance_hz: f64, ts: f64) -> Option<f64> {
        let k = self.k;
        let sample = (k + delta) * ts;
        Some(match self.switching {
            Switching::Sign => sample,
            Switching::Saturation { boundary_layer } => {
                boundary_layer * delta / k.max(f64::MIN_POSITIVE) + sample
            }
            Switching::Sigmoid { boundary_layer } => {
                boundary_layer * delta / (k - delta).max(f64::MIN_POSITIVE) + sample
            }
        })
    }
    fn alpha(&self) -> Option<f64> {
        Some(self.alpha)
    }
    fn reference(&self) -> ReferenceSpec {
        self.reference
    }
    /// The defaults with the scenario's `α` and, from an `smc`, its switching function.
    fn tuning_base(
        current: &super::ControllerSpec,
        _car: &ridelab_model::QuarterCarParams,
    ) -> Self {
        let d = Self::defaults();
        Self {
            alpha: current.alpha().unwrap_or(d.alpha),
            k: d.k,
            switching: current
                .as_kind::<Self>()
                .map_or(Switching::Sign, |s| s.switching),
            reference: current.reference(),
        }
    }
    fn law(&self, on: &LawModel<'_>) -> Result<Smc, String> {
        let law =
            Smc::new(on.model, self.alpha, self.k, self.switching).map_err(|e| e.to_string())?;
        Ok(match self.reference.model(on)? {
            Some(model) => law.with_reference_model(model),
            None => law,
        })
    }
    fn any(law: Smc) -> AnyController {
        AnyController::Smc(law)
    }
    fn of_any(c: &AnyController) -> Option<Smc> {
        match c {
            AnyController::Smc(s) => Some(*s),
            _ => None,
        }
    }
    fn bank<const L: usize>(laws: &[Smc; L]) -> Result<SmcLanes<L>, ParamError> {
        SmcLanes::new(laws)
    }
    /// A law with a reference model runs as scalar laws in lanes (docs/model.md §17).
    fn with_bank<const L: usize, R: BankRun<L, Smc>>(&self, run: R) -> R::Out {
        match self.reference {
            ReferenceSpec::Zero => run.with(Self::bank::<L>),
            ReferenceSpec::Skyhook { .. } => run.with_scalar_lanes(),
        }
    }
    fn exportable(&self) -> Result<(), String> {
        super::reference_exportable(&self.reference)
    }
    fn export(&self, p: &mut RidelabParams) {
        p.kind = params::RIDELAB_KIND_SMC;
        p.alpha = self.alpha;
        p.k = self.k;
        (p.switching, p.boundary_layer) = match self.switching {
            Switching::Sign => (params::RIDELAB_SWITCHING_SIGN, 0.0),
            Switching::Saturation { boundary_layer } => {
                (params::RIDELAB_SWITCHING_SAT, boundary_layer)
            }
            Switching::Sigmoid { boundary_layer } => {
                (params::RIDELAB_SWITCHING_SIGMOID, boundary_layer)
            }
        };
    }
}
