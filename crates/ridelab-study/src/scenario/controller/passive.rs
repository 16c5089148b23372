//! `passive`: `ū = 0` — the car with its springs and dampers only.

use ridelab_control::lanes::PassiveLanes;
use ridelab_control::{AnyController, ParamError, Passive};
use ridelab_controller::params::{self, RidelabParams};
use serde::Deserialize;

use super::{ControllerKind, Kind, LawModel};

/// `passive`: no parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassiveSpec;

/// `[controller]` of `kind = "passive"`: no keys.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table")]
pub struct Raw {}

impl Kind for PassiveSpec {
    const KIND: ControllerKind = ControllerKind::Passive;
    const NAME: &'static str = "passive";
    const LABEL: &'static str = "passive";
    const USES_MODEL: bool = false;
    type Raw = Raw;
    type Law = Passive;
    type Bank<const L: usize> = PassiveLanes<L>;

    fn defaults() -> Self {
        Self
    }
    fn from_raw(_: Raw, defaults: Self) -> Result<Self, (&'static str, String)> {
        Ok(defaults)
    }
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        vec![]
    }
    fn check(&self) -> Result<(), (&'static str, String)> {
        Ok(())
    }
    fn law(&self, _: &LawModel<'_>) -> Result<Passive, String> {
        Ok(Passive)
    }
    fn any(law: Passive) -> AnyController {
        AnyController::Passive(law)
    }
    fn of_any(c: &AnyController) -> Option<Passive> {
        match c {
            AnyController::Passive(p) => Some(*p),
            _ => None,
        }
    }
    fn bank<const L: usize>(laws: &[Passive; L]) -> Result<PassiveLanes<L>, ParamError> {
        Ok(PassiveLanes::new(laws))
    }
    fn export(&self, p: &mut RidelabParams) {
        p.kind = params::RIDELAB_KIND_PASSIVE;
    }
}
