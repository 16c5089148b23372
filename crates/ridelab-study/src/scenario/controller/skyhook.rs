//! `skyhook`: sky-hook and ground-hook damping, `c = −c_sky·ẏs + c_ground·ẏus` on the
//! measured velocities (docs/model.md §12), or with `replace_passive = true` in place of
//! the passive damper, `c = −c_sky·ẏs + c_ground·ẏus + bs·(ẏs − ẏus)` (Karnopp's clipped
//! sky-hook on a semi-active damper, §8.5). No stability conditions.

use ridelab_control::lanes::SkyhookLanes;
use ridelab_control::{AnyController, ParamError, Skyhook};
use ridelab_controller::params::{self, RidelabParams};
use ridelab_model::QuarterCarParams;
use serde::Deserialize;

use super::{ControllerKind, KeyValue, Kind, LawModel};
use crate::scenario::raw::{self, NsPerM, Num, Unit};
use crate::scenario::spec::non_negative;
use crate::scenario::tunable::TunedParameter;

/// `skyhook`'s parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyhookSpec {
    /// Sky-hook damping `c_sky` (N·s/m), ≥ 0.
    pub c_sky: f64,
    /// Ground-hook damping `c_ground` (N·s/m), ≥ 0.
    pub c_ground: f64,
    /// Whether the law's force replaces the passive damper's (gives `bs·(ẏs − ẏus)` back,
    /// `bs` of the controller's model).
    pub replace_passive: bool,
}

/// `[controller]` keys of `kind = "skyhook"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct Raw {
    c_sky: Option<Num<NsPerM>>,
    c_ground: Option<Num<NsPerM>>,
    replace_passive: Option<raw::Flag>,
}

impl Kind for SkyhookSpec {
    const KIND: ControllerKind = ControllerKind::Skyhook;
    const NAME: &'static str = "skyhook";
    const LABEL: &'static str = "sky-hook";
    const USES_MODEL: bool = false;
    const TUNED: &'static [TunedParameter] = &[
        TunedParameter::gain("c_sky", raw::NsPerM::NAME, 2000.0),
        TunedParameter::gain("c_ground", raw::NsPerM::NAME, 2000.0),
    ];
    type Raw = Raw;
    type Law = Skyhook;
    type Bank<const L: usize> = SkyhookLanes<L>;

    fn defaults() -> Self {
        Self {
            c_sky: 60.0,
            c_ground: 0.0,
            replace_passive: false,
        }
    }
    fn from_raw(r: Raw, d: Self) -> Result<Self, (&'static str, String)> {
        Ok(Self {
            c_sky: r.c_sky.map_or(d.c_sky, |n| n.0),
            c_ground: r.c_ground.map_or(d.c_ground, |n| n.0),
            replace_passive: r.replace_passive.map_or(d.replace_passive, |f| f.0),
        })
    }
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        vec![
            ("c_sky", self.c_sky, raw::NsPerM::NAME),
            ("c_ground", self.c_ground, raw::NsPerM::NAME),
        ]
    }
    /// The dampings, then `replace_passive = true` where it is on.
    fn keys(&self) -> Vec<(&'static str, KeyValue)> {
        let mut keys = super::numeric_keys(self.parameters());
        if self.replace_passive {
            keys.push(("replace_passive", KeyValue::Flag(true)));
        }
        keys
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        non_negative::<raw::NsPerM>("c_sky", self.c_sky)?;
        non_negative::<raw::NsPerM>("c_ground", self.c_ground)
    }
    fn set(&mut self, name: &str, value: f64) {
        match name {
            "c_sky" => self.c_sky = value,
            "c_ground" => self.c_ground = value,
            other => debug_assert!(false, "skyhook tunes no {other}"),
        }
    }
    /// Both dampings scale with the body's critical damping `2·√(ks·ms)`: the rig's 60 N·s/m
    /// is 0.64 of it (the bound 2000 N·s/m, 21 times).
    fn car_scale(_name: &str, car: &QuarterCarParams) -> Option<f64> {
        let rig = QuarterCarParams::PAPER;
        Some(
            (car.suspension_stiffness * car.sprung_mass).sqrt()
                / (rig.suspension_stiffness * rig.sprung_mass).sqrt(),
        )
    }
    /// `max(c_sky, c_ground) / (2·√(ks·ms))`.
    fn feedback_scale(
        &self,
        car: &QuarterCarParams,
        _nominal: &QuarterCarParams,
        _ts: f64,
    ) -> Option<f64> {
        let (_, critical) = super::suspension_scale(car)?;
        Some(self.c_sky.max(self.c_ground) / critical)
    }
    fn law(&self, m: &LawModel<'_>) -> Result<Skyhook, String> {
        if self.replace_passive {
            Skyhook::replacing(self.c_sky, self.c_ground, m.model.suspension_damping)
        } else {
            Skyhook::new(self.c_sky, self.c_ground)
        }
        .map_err(|e| e.to_string())
    }
    fn any(law: Skyhook) -> AnyController {
        AnyController::Skyhook(law)
    }
    fn of_any(c: &AnyController) -> Option<Skyhook> {
        match c {
            AnyController::Skyhook(s) => Some(*s),
            _ => None,
        }
    }
    fn bank<const L: usize>(laws: &[Skyhook; L]) -> Result<SkyhookLanes<L>, ParamError> {
        Ok(SkyhookLanes::new(laws))
    }
    fn export(&self, p: &mut RidelabParams) {
        p.kind = params::RIDELAB_KIND_SKYHOOK;
        (p.c_sky, p.c_ground) = (self.c_sky, self.c_ground);
    }
    fn exportable(&self) -> Result<(), String> {
        if self.replace_passive {
            return Err("the C library and the FMU carry the plain sky-hook law; \
                        export of replace_passive = true is not supported yet"
                .into());
        }
        Ok(())
    }
}
