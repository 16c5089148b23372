//! `hosmc`: super-twisting sliding mode control with equivalent control (eqs. 35–37),
//! `ū = ms·φ + ms·k1·|σ|^½·sign σ − ms·v`, `v_{k+1} = v_k − k2·sign(σ_k)·Ts`
//! (docs/model.md §4). Stability: `k1 > 2Δ` and `k2 > k1·Δ²/(8(k1 − 2Δ))`, `Δ = D/ms`.
//! `anti_windup = true` conditions the integrator on `[actuator] force_limit`
//! (the conditioned super-twisting algorithm, docs/model.md §4).

use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::{stability, AnyController, ParamError, Stability, SuperTwisting};
use ridelab_controller::params::{self, RidelabParams};
use serde::Deserialize;

use super::{BankRun, ControllerKind, KeyValue, Kind, LawModel, ReferenceSpec};
use crate::output::{finite, Margins};
use crate::scenario::raw::{self, K1Unit, K2Unit, Num, PerSecond, Unit};
use crate::scenario::spec::{non_negative, positive, ActuatorSpec};
use crate::scenario::tunable::TunedParameter;

/// Why `anti_windup = true` needs a force limit.
const NEEDS_LIMIT: &str = "conditions the integrator on [actuator] force_limit, which is not set (inf); set force_limit (N) or remove anti_windup";

/// Default `α` (1/s) of `smc` and `hosmc`.
pub const DEFAULT_ALPHA: f64 = 10.0;

/// `hosmc`'s parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HosmcSpec {
    /// Sliding-surface slope `α` (1/s), > 0.
    pub alpha: f64,
    /// Gain `k1` (m^½/s^1.5), ≥ 0.
    pub k1: f64,
    /// Gain `k2` (m/s³), ≥ 0.
    pub k2: f64,
    /// Whether the integrator is conditioned on the actuator's force limit (anti-windup).
    pub anti_windup: bool,
    /// The reference the law tracks.
    pub reference: ReferenceSpec,
}

impl Default for HosmcSpec {
    /// The paper's Table 1 gains.
    fn default() -> Self {
        <Self as Kind>::defaults()
    }
}

/// `[controller]` keys of `kind = "hosmc"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct Raw {
    alpha: Option<Num<PerSecond>>,
    k1: Option<Num<K1Unit>>,
    k2: Option<Num<K2Unit>>,
    anti_windup: Option<raw::Flag>,
    reference: Option<raw::Choice<raw::ReferenceNames>>,
    reference_damping_ratio: Option<Num<raw::Ratio>>,
}

impl Kind for HosmcSpec {
    const KIND: ControllerKind = ControllerKind::Hosmc;
    const NAME: &'static str = "hosmc";
    const LABEL: &'static str = "HOSMC";
    const USES_MODEL: bool = true;
    const SLIDING: bool = true;
    const TUNED: &'static [TunedParameter] = &[
        TunedParameter::gain("k1", raw::K1Unit::NAME, 10.0),
        TunedParameter::gain("k2", raw::K2Unit::NAME, 50.0),
        TunedParameter::ALPHA,
    ];
    const CONSTRAINTS: usize = 2;
    const STABILITY_UNITS: &'static [(&'static str, &'static str)] = &[
        // compared with 2Δ (m/s²) as the paper writes it: see docs/assumptions.md
        ("stability.k1_minus_2delta", "m^0.5/s^1.5"),
        ("stability.k2_bound", "m/s^3"),
        ("stability.k2_minus_k2_bound", "m/s^3"),
    ];
    type Raw = Raw;
    type Law = SuperTwisting;
    type Bank<const L: usize> = SuperTwistingLanes<L>;

    fn defaults() -> Self {
        Self {
            alpha: DEFAULT_ALPHA,
            k1: 1.43,
            k2: 9.69,
            anti_windup: false,
            reference: ReferenceSpec::Zero,
        }
    }
    fn from_raw(r: Raw, d: Self) -> Result<Self, (&'static str, String)> {
        Ok(Self {
            alpha: r.alpha.map_or(d.alpha, |n| n.0),
            k1: r.k1.map_or(d.k1, |n| n.0),
            k2: r.k2.map_or(d.k2, |n| n.0),
            anti_windup: r.anti_windup.map_or(d.anti_windup, |f| f.0),
            reference: ReferenceSpec::from_raw(r.reference, r.reference_damping_ratio)?,
        })
    }
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        vec![
            ("alpha", self.alpha, raw::PerSecond::NAME),
            ("k1", self.k1, raw::K1Unit::NAME),
            ("k2", self.k2, raw::K2Unit::NAME),
        ]
    }
    /// The gains, then `anti_windup = true` where it is on (the plain law writes nothing
    /// more, so the paper's files stay as they are).
    fn keys(&self) -> Vec<(&'static str, KeyValue)> {
        let mut keys = super::numeric_keys(self.parameters());
        if self.anti_windup {
            keys.push(("anti_windup", KeyValue::Flag(true)));
        }
        self.reference.keys(&mut keys);
        keys
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        positive::<raw::PerSecond>("alpha", self.alpha)?;
        non_negative::<raw::K1Unit>("k1", self.k1)?;
        non_negative::<raw::K2Unit>("k2", self.k2)?;
        self.reference.check()
    }
    fn set(&mut self, name: &str, value: f64) {
        match name {
            "k1" => self.k1 = value,
            "k2" => self.k2 = value,
            "alpha" => self.alpha = value,
            other => debug_assert!(false, "hosmc tunes no {other}"),
        }
    }
    /// `g1 = 2Δ − k1`, `g2 = k1Δ²/(8(k1 − 2Δ)) − k2` (0 while `k1 ≤ 2Δ`).
    fn constraints(&self, d: f64) -> Vec<f64> {
        let g2 = if self.k1 > 2.0 * d {
            stability::super_twisting_k2_bound(self.k1, d) - self.k2
        } else {
            0.0
        };
        vec![2.0 * d - self.k1, g2]
    }
    fn stability(&self, delta: f64) -> Option<Stability> {
        Some(stability::super_twisting(self.k1, self.k2, delta))
    }
    fn margins(&self, s: &Stability) -> Option<Margins> {
        let bound = if s.margin_1 > 0.0 {
            stability::super_twisting_k2_bound(self.k1, s.delta)
        } else {
            f64::NAN
        };
        Some(Margins::SuperTwisting {
            k1_minus_2delta: finite(s.margin_1),
            k2_bound: finite(bound),
            k2_minus_k2_bound: finite(s.margin_2),
        })
    }
    /// The band of docs/model.md §13: `2ρ·Ts² + (ρ·Ts/k1)²`, `ρ = k2 + 2π·f_d·Δ`.
    fn sliding_band(&self, delta: f64, disturbance_hz: f64, ts: f64) -> Option<f64> {
        let rate = self.k2 + 2.0 * std::f64::consts::PI * disturbance_hz * delta;
        Some(2.0 * rate * ts * ts + (rate * ts / self.k1.max(f64::MIN_POSITIVE)).powi(2))
    }
    fn alpha(&self) -> Option<f64> {
        Some(self.alpha)
    }
    fn reference(&self) -> ReferenceSpec {
        self.reference
    }
    /// The defaults with the scenario's `α` and `anti_windup`.
    fn tuning_base(
        current: &super::ControllerSpec,
        _car: &ridelab_model::QuarterCarParams,
    ) -> Self {
        let d = Self::defaults();
        Self {
            alpha: current.alpha().unwrap_or(d.alpha),
            anti_windup: current
                .as_kind::<Self>()
                .map_or(d.anti_windup, |c| c.anti_windup),
            reference: current.reference(),
            ..d
        }
    }
    fn check_with(&self, actuator: &ActuatorSpec) -> Result<(), (&'static str, String)> {
        if self.anti_windup && !actuator.force_limit.is_finite() {
            return Err(("anti_windup", NEEDS_LIMIT.into()));
        }
        Ok(())
    }
    fn law(&self, on: &LawModel<'_>) -> Result<SuperTwisting, String> {
        let mut law = SuperTwisting::new(on.model, self.alpha, self.k1, self.k2)
            .map_err(|e| e.to_string())?;
        if let Some(model) = self.reference.model(on)? {
            law = law.with_reference_model(model);
        }
        if !self.anti_windup {
            return Ok(law);
        }
        if !on.force_limit.is_finite() {
            return Err(format!("anti_windup: {NEEDS_LIMIT}"));
        }
        law.with_anti_windup(on.force_limit)
            .map_err(|e| e.to_string())
    }
    fn any(law: SuperTwisting) -> AnyController {
        AnyController::SuperTwisting(law)
    }
    fn of_any(c: &AnyController) -> Option<SuperTwisting> {
        match c {
            AnyController::SuperTwisting(s) => Some(*s),
            _ => None,
        }
    }
    fn bank<const L: usize>(
        laws: &[SuperTwisting; L],
    ) -> Result<SuperTwistingLanes<L>, ParamError> {
        SuperTwistingLanes::new(laws)
    }
    /// The conditioned law's bank for `anti_windup = true`.
    fn with_bank<const L: usize, R: BankRun<L, SuperTwisting>>(&self, run: R) -> R::Out {
        if let ReferenceSpec::Skyhook { .. } = self.reference {
            // a law with a reference model runs as scalar laws in lanes (§17)
            run.with_scalar_lanes()
        } else if self.anti_windup {
            run.with(SuperTwistingLanes::<L, true>::conditioned)
        } else {
            run.with(Self::bank::<L>)
        }
    }
    fn export(&self, p: &mut RidelabParams) {
        p.kind = params::RIDELAB_KIND_HOSMC;
        (p.alpha, p.k1, p.k2) = (self.alpha, self.k1, self.k2);
    }
    fn exportable(&self) -> Result<(), String> {
        super::reference_exportable(&self.reference)?;
        if self.anti_windup {
            return Err(
                "the C library and the FMU carry the plain super-twisting law; \
                        export of anti_windup = true is not supported yet"
                    .into(),
            );
        }
        Ok(())
    }
}
