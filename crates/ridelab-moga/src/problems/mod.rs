//! Benchmark problems with analytic Pareto fronts: ZDT (Zitzler, Deb & Thiele 2000) and
//! DTLZ (Deb, Thiele, Laumanns & Zitzler 2005).
//!
//! Each is an [`ElementwiseProblem`] (so also a sequential [`crate::Problem`], and parallel
//! through [`crate::Parallel`]) with a method returning a sample of its true Pareto front,
//! used with [`crate::igd`] to test convergence. [`by_name`] looks one up for a CLI.

mod dtlz;
mod zdt;

pub use dtlz::{Dtlz, DtlzKind};
pub use zdt::{Zdt, ZdtKind};

use crate::{ElementwiseProblem, Evaluation, MogaError};

/// One of the benchmark problems, chosen at run time (e.g. by [`by_name`]).
#[derive(Debug, Clone)]
pub enum TestProblem {
    /// A ZDT problem (two objectives).
    Zdt(Zdt),
    /// A DTLZ problem (any number of objectives ≥ 2).
    Dtlz(Dtlz),
}

impl TestProblem {
    /// The problem's name in lower case (`"zdt1"`, `"dtlz2"`, …).
    pub fn name(&self) -> &'static str {
        match self {
            TestProblem::Zdt(p) => p.kind.name(),
            TestProblem::Dtlz(p) => p.kind.name(),
        }
    }

    /// About `n_points` points sampled on the true Pareto front (see each problem).
    pub fn pareto_front(&self, n_points: usize) -> Vec<Vec<f64>> {
        match self {
            TestProblem::Zdt(p) => p.pareto_front(n_points),
            TestProblem::Dtlz(p) => p.pareto_front(n_points),
        }
    }
}

impl ElementwiseProblem for TestProblem {
    fn bounds(&self) -> &[(f64, f64)] {
        match self {
            TestProblem::Zdt(p) => p.bounds(),
            TestProblem::Dtlz(p) => p.bounds(),
        }
    }
    fn n_obj(&self) -> usize {
        match self {
            TestProblem::Zdt(p) => p.n_obj(),
            TestProblem::Dtlz(p) => p.n_obj(),
        }
    }
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
        match self {
            TestProblem::Zdt(p) => p.evaluate_one(x, out),
            TestProblem::Dtlz(p) => p.evaluate_one(x, out),
        }
    }
}

/// Look a benchmark up by name (case-insensitive): `zdt1`, `zdt2`, `zdt3`, `zdt4`, `zdt6`
/// with their standard number of variables (30, 30, 30, 10, 10), or `dtlz1` … `dtlz4`
/// with `n_obj` objectives and the standard `n = M + k − 1` variables (`k = 5` for DTLZ1,
/// 10 otherwise). `n_obj` is ignored for ZDT (always 2) and must be ≥ 2 for DTLZ.
pub fn by_name(name: &str, n_obj: usize) -> Result<TestProblem, MogaError> {
    let lower = name.to_ascii_lowercase();
    if let Some(kind) = ZdtKind::from_name(&lower) {
        return Ok(TestProblem::Zdt(Zdt::new(kind)));
    }
    if let Some(kind) = DtlzKind::from_name(&lower) {
        if n_obj < 2 {
            return Err(MogaError::InvalidProblem(format!(
                "{lower} needs at least 2 objectives, got {n_obj}"
            )));
        }
        return Ok(TestProblem::Dtlz(Dtlz::new(kind, n_obj)));
    }
    Err(MogaError::UnknownProblem(name.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_by_name() {
        let p = by_name("ZDT1", 3).unwrap();
        assert_eq!((p.name(), p.bounds().len(), p.n_obj()), ("zdt1", 30, 2));
        let p = by_name("dtlz2", 5).unwrap();
        assert_eq!((p.name(), p.bounds().len(), p.n_obj()), ("dtlz2", 14, 5));
        assert_eq!(by_name("dtlz1", 3).unwrap().bounds().len(), 7);
        assert_eq!(by_name("zdt4", 2).unwrap().bounds().len(), 10);
        assert!(matches!(
            by_name("zdt5", 2),
            Err(MogaError::UnknownProblem(_))
        ));
        assert!(by_name("dtlz3", 1).is_err());
    }
}
