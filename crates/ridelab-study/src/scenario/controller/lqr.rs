//! `lqr`: discrete LQR state feedback `c = −K·m` on the nominal model (docs/model.md §12),
//! `K` the gain of the weights `W = diag(q_acceleration, q_travel, q_tire, q_velocity)` on
//! `z = [ÿs, ys − yus, yus, ẏs]` and `r` on the command, designed at the sample time (the
//! half car's: the 2 × 8 design on the whole car, with `q_pitch_acceleration`, §14).

use ridelab_control::lanes::LqrLanes;
use ridelab_control::{AnyController, Lqr, ParamError};
use ridelab_controller::params::{self, RidelabParams};
use ridelab_design::LqrWeights;
use ridelab_model::QuarterCarParams;
use serde::Deserialize;

use super::{ControllerKind, Kind, LawModel};
use crate::scenario::raw::{self, Num, PerAcc2, PerM2, PerN2, PerVel2, Unit};
use crate::scenario::spec::non_negative;
use crate::scenario::tunable::TunedParameter;

/// `lqr`'s weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrSpec {
    /// Weight of `ÿs` (1/(m/s²)²), ≥ 0.
    pub q_acceleration: f64,
    /// Weight of the suspension travel `ys − yus` (1/m²), ≥ 0.
    pub q_travel: f64,
    /// Weight of the wheel position `yus` (1/m²), ≥ 0.
    pub q_tire: f64,
    /// Weight of `ẏs` (1/(m/s)²), ≥ 0.
    pub q_velocity: f64,
    /// Weight of the command (1/N²), ≥ 0 (> 0 when `q_acceleration` = 0).
    pub r: f64,
}

/// `[controller]` keys of `kind = "lqr"` (the half car's `q_pitch_acceleration` is read
/// with the car, docs/model.md §14).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct Raw {
    q_acceleration: Option<Num<PerAcc2>>,
    q_travel: Option<Num<PerM2>>,
    q_tire: Option<Num<PerM2>>,
    q_velocity: Option<Num<PerVel2>>,
    r: Option<Num<PerN2>>,
}

impl LqrSpec {
    /// The weights for `ridelab-design`.
    pub fn weights(&self) -> LqrWeights {
        LqrWeights {
            q_acceleration: self.q_acceleration,
            q_travel: self.q_travel,
            q_tire: self.q_tire,
            q_velocity: self.q_velocity,
            r: self.r,
        }
    }

    /// The gain `K` (N/m, N·s/m, N/m, N·s/m) on the quarter car `vehicle` at sample time
    /// `ts` (s).
    pub fn gain(&self, vehicle: &QuarterCarParams, ts: f64) -> Result<[f64; 4], String> {
        ridelab_design::quarter_car_gain(vehicle, &self.weights(), ts)
            .map(|d| d.gain)
            .map_err(|e| e.to_string())
    }
}

impl Kind for LqrSpec {
    const KIND: ControllerKind = ControllerKind::Lqr;
    const NAME: &'static str = "lqr";
    const LABEL: &'static str = "LQR";
    const USES_MODEL: bool = true;
    /// On a log10 scale: each weight spans decades, and only their ratios matter
    /// (docs/model.md §12).
    const TUNED: &'static [TunedParameter] = &[
        TunedParameter::weight("q_acceleration", raw::PerAcc2::NAME, 1e-2, 1e2),
        TunedParameter::weight("q_travel", raw::PerM2::NAME, 1e2, 1e6),
        TunedParameter::weight("q_tire", raw::PerM2::NAME, 1e2, 1e6),
        TunedParameter::weight("q_velocity", raw::PerVel2::NAME, 1e-2, 1e4),
        TunedParameter::weight("r", raw::PerN2::NAME, 1e-4, 1.0),
    ];
    type Raw = Raw;
    type Law = Lqr<4>;
    type Bank<const L: usize> = LqrLanes<4, L>;

    fn defaults() -> Self {
        let w = LqrWeights::default();
        Self {
            q_acceleration: w.q_acceleration,
            q_travel: w.q_travel,
            q_tire: w.q_tire,
            q_velocity: w.q_velocity,
            r: w.r,
        }
    }
    fn from_raw(raw: Raw, d: Self) -> Result<Self, (&'static str, String)> {
        let or = |n: Option<f64>, d: f64| n.unwrap_or(d);
        Ok(Self {
            q_acceleration: or(raw.q_acceleration.map(|n| n.0), d.q_acceleration),
            q_travel: or(raw.q_travel.map(|n| n.0), d.q_travel),
            q_tire: or(raw.q_tire.map(|n| n.0), d.q_tire),
            q_velocity: or(raw.q_velocity.map(|n| n.0), d.q_velocity),
            r: or(raw.r.map(|n| n.0), d.r),
        })
    }
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        vec![
            ("q_acceleration", self.q_acceleration, raw::PerAcc2::NAME),
            ("q_travel", self.q_travel, raw::PerM2::NAME),
            ("q_tire", self.q_tire, raw::PerM2::NAME),
            ("q_velocity", self.q_velocity, raw::PerVel2::NAME),
            ("r", self.r, raw::PerN2::NAME),
        ]
    }
    /// The weights keep the cost's balance against `q_acceleration·ÿs²`: a weight on a
    /// quantity that a rate of the car turns into an acceleration scales with that rate
    /// squared (`q_travel` with `(ks/ms)²`, `q_tire` with `(kt/ms)²`, `q_velocity` with
    /// `(bs/ms)²`, relative to the rig's), and `r` with `(1/ms)²` (a force per unit of mass
    /// is an acceleration).
    fn car_scale(name: &str, car: &QuarterCarParams) -> Option<f64> {
        let rig = QuarterCarParams::PAPER;
        let (ms, rig_ms) = (car.sprung_mass, rig.sprung_mass);
        let rate = |x: f64, rig_x: f64| super::squared_ratio(x / ms, rig_x / rig_ms);
        match name {
            "q_travel" => Some(rate(car.suspension_stiffness, rig.suspension_stiffness)),
            "q_tire" => Some(rate(car.tire_stiffness, rig.tire_stiffness)),
            "q_velocity" => Some(rate(car.suspension_damping, rig.suspension_damping)),
            "r" => Some(super::squared_ratio(rig_ms, ms)),
            _ => None,
        }
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        non_negative::<raw::PerAcc2>("q_acceleration", self.q_acceleration)?;
        non_negative::<raw::PerM2>("q_travel", self.q_travel)?;
        non_negative::<raw::PerM2>("q_tire", self.q_tire)?;
        non_negative::<raw::PerVel2>("q_velocity", self.q_velocity)?;
        non_negative::<raw::PerN2>("r", self.r)?;
        if self.r == 0.0 && self.q_acceleration == 0.0 {
            return Err((
                "r",
                "expected a number > 0 (1/N²) when q_acceleration = 0 (the command must cost something), found 0".into(),
            ));
        }
        Ok(())
    }
    fn set(&mut self, name: &str, value: f64) {
        match name {
            "q_acceleration" => self.q_acceleration = value,
            "q_travel" => self.q_travel = value,
            "q_tire" => self.q_tire = value,
            "q_velocity" => self.q_velocity = value,
            "r" => self.r = value,
            other => debug_assert!(false, "lqr tunes no {other}"),
        }
    }
    fn whole_car_weights(&self) -> Option<LqrWeights> {
        Some(self.weights())
    }
    /// The design on the nominal quarter car; a corner of a larger car has none (the
    /// LQR is designed on the whole car).
    /// `max(|K_ys|, |K_yus|)/ks` and `max(|K_ẏs|, |K_ẏus|)/(2·√(ks·ms))`, the larger,
    /// for `K` designed on `nominal`.
    fn feedback_scale(
        &self,
        car: &QuarterCarParams,
        nominal: &QuarterCarParams,
        ts: f64,
    ) -> Option<f64> {
        let (ks, critical) = super::suspension_scale(car)?;
        let k = self.gain(nominal, ts).ok()?;
        let position = k[0].abs().max(k[2].abs()) / ks;
        let velocity = k[1].abs().max(k[3].abs()) / critical;
        Some(position.max(velocity))
    }
    fn law(&self, on: &LawModel<'_>) -> Result<Lqr<4>, String> {
        let (vehicle, ts) = on
            .quarter_car
            .ok_or("the LQR is designed on the whole car, not per corner")?;
        Lqr::new(self.gain(vehicle, ts)?).map_err(|e| e.to_string())
    }
    fn any(law: Lqr<4>) -> AnyController {
        AnyController::Lqr(law)
    }
    fn of_any(c: &AnyController) -> Option<Lqr<4>> {
        match c {
            AnyController::Lqr(l) => Some(*l),
            _ => None,
        }
    }
    fn bank<const L: usize>(laws: &[Lqr<4>; L]) -> Result<LqrLanes<4, L>, ParamError> {
        Ok(LqrLanes::new(laws))
    }
    /// The kind; the gain `K` is the design's, written by the export.
    fn export(&self, p: &mut RidelabParams) {
        p.kind = params::RIDELAB_KIND_LQR;
    }
}
