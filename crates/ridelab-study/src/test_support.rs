//! Helpers of the unit tests.

use ridelab_moga::problems::{Zdt, ZdtKind};
use ridelab_moga::{Algorithm, Executor, Individual, RunResult, Termination};

/// A finished run (one generation of ZDT1, for its bookkeeping) whose final
/// non-dominated set is `pareto`.
pub fn run_result(pareto: Vec<Individual>) -> RunResult {
    let zdt = Zdt::new(ZdtKind::Zdt1);
    let mut r = Executor::new(&zdt, Algorithm::nsga2())
        .termination(Termination::generations(1))
        .run()
        .expect("one generation of ZDT1 runs");
    r.pareto = pareto;
    r
}

/// A feasible member with decision variables `x` and objectives `objectives`.
pub fn member(x: &[f64], objectives: &[f64]) -> Individual {
    Individual {
        x: x.to_vec(),
        objectives: objectives.to_vec(),
        constraints: vec![],
        violation: 0.0,
        rank: 0,
        crowding: 0.0,
    }
}
