//! The real-rig variant of the study: the paper's comparison rerun on
//! `scenarios/quanser-rig.toml` (first-order actuator, force limit, one-sample delay,
//! quantised encoders with differenced velocities; docs/model.md §8–§9), with the
//! paper's gains and with the gains tuned on the ideal loop — what remains of the
//! chattering reduction once the loop is the one a bench test has.
//!
//! The rig scenario is embedded (the file of the repository at build time), so that
//! `reproduce` runs anywhere; its cases are written as `scenarios/rig-<case>.toml`.

use std::time::Instant;

use ridelab_sim::Indicators;

use super::{Case, Gains};
use crate::scenario::{ControllerSpec, Scenario};
use crate::simulate::{self, Run};

/// `scenarios/quanser-rig.toml` as built into the binary.
pub const RIG_TOML: &str = include_str!("../../../../scenarios/quanser-rig.toml");

/// The name the rig scenario is read under (its path in the repository).
pub const RIG_FILE: &str = "scenarios/quanser-rig.toml";

/// The rig scenario.
pub fn rig_scenario() -> Scenario {
    Scenario::parse(RIG_TOML, RIG_FILE, None).expect("the embedded rig scenario is valid")
}

/// One case on the rig.
#[derive(Clone, Debug)]
pub struct RigCase {
    /// The case's id in the main study (`passive`, `smc-paper`, …); its scenario file is
    /// `scenarios/rig-<id>.toml`.
    pub id: &'static str,
    /// Which gains.
    pub gains: Gains,
    /// The run on the rig (trace and indicators, ISO 2631 comfort included).
    pub run: Run,
}

/// The comparison on the rig.
#[derive(Clone, Debug)]
pub struct Rig {
    /// The rig scenario.
    pub scenario: Scenario,
    /// The study's five cases on the rig, in the study's order.
    pub cases: Vec<RigCase>,
    /// Wall time (s).
    pub seconds: f64,
}

impl Rig {
    /// The case with this id.
    ///
    /// # Panics
    /// On an id that is not a case of the study.
    pub fn case(&self, id: &str) -> &RigCase {
        self.cases
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no rig case {id}"))
    }

    /// The indicators of case `id`.
    pub fn indicators(&self, id: &str) -> &Indicators {
        &self.case(id).run.indicators
    }

    /// `1 − CI_HOSMC/CI_SMC` on the rig with the paper's (`tuned = false`) or the tuned
    /// gains.
    pub fn ci_reduction(&self, tuned: bool) -> f64 {
        let (s, h) = if tuned {
            ("smc-tuned", "hosmc-tuned")
        } else {
            ("smc-paper", "hosmc-paper")
        };
        1.0 - self.indicators(h).ci / self.indicators(s).ci
    }
}

/// Run the study's cases (their controllers) on the rig.
pub fn run_cases(cases: &[Case]) -> anyhow::Result<Rig> {
    let t0 = Instant::now();
    let scenario = rig_scenario();
    let sim = scenario.simulator_with(true)?;
    let cases = cases
        .iter()
        .map(|c| {
            let spec: ControllerSpec = c.run.controller;
            Ok(RigCase {
                id: c.id,
                gains: c.gains,
                run: simulate::run_with(&scenario, &sim, &spec)
                    .map_err(|e| e.context(format!("the rig, case {}", c.id)))?,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Rig {
        scenario,
        cases,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_rig_is_the_repository_file() {
        let s = rig_scenario();
        let file = Scenario::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/quanser-rig.toml"
        )))
        .unwrap();
        assert_eq!(s, file);
        assert_eq!(s.actuator().delay_samples, 1);
    }
}
