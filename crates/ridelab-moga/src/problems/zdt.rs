//! ZDT1–4 and ZDT6 (Zitzler, Deb & Thiele 2000, "Comparison of multiobjective evolutionary
//! algorithms: empirical results", Evol. Comput. 8(2)), two objectives.
//!
//! With `n` variables, `f₁`, `g`, `h` and `f₂ = g · h(f₁, g)`:
//!
//! | problem | bounds | `f₁` | `g` | `h` | Pareto front (`g = 1`) |
//! |---|---|---|---|---|---|
//! | ZDT1 | `[0,1]ⁿ` | `x₁` | `1 + 9 Σᵢ₌₂ⁿ xᵢ/(n−1)` | `1 − √(f₁/g)` | `f₂ = 1 − √f₁`, `f₁ ∈ [0,1]` |
//! | ZDT2 | `[0,1]ⁿ` | `x₁` | as ZDT1 | `1 − (f₁/g)²` | `f₂ = 1 − f₁²` |
//! | ZDT3 | `[0,1]ⁿ` | `x₁` | as ZDT1 | `1 − √(f₁/g) − (f₁/g) sin(10π f₁)` | `f₂ = 1 − √f₁ − f₁ sin(10π f₁)` on five disjoint intervals of `f₁` |
//! | ZDT4 | `x₁∈[0,1]`, `[−5,5]ⁿ⁻¹` | `x₁` | `1 + 10(n−1) + Σᵢ₌₂ⁿ (xᵢ² − 10 cos 4πxᵢ)` | `1 − √(f₁/g)` | as ZDT1 |
//! | ZDT6 | `[0,1]ⁿ` | `1 − e^{−4x₁} sin⁶(6πx₁)` | `1 + 9 (Σᵢ₌₂ⁿ xᵢ/(n−1))^{1/4}` | `1 − (f₁/g)²` | `f₂ = 1 − f₁²`, `f₁ ∈ [0.2807753191, 1]` |
//!
//! Standard `n`: 30 (ZDT1–3), 10 (ZDT4, ZDT6). ZDT3's front intervals are those of pymoo.

use crate::{ElementwiseProblem, Evaluation};
use libm::{cos, exp, pow, sin};
use std::f64::consts::PI;

/// Which ZDT problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZdtKind {
    /// Convex front.
    Zdt1,
    /// Concave front.
    Zdt2,
    /// Disconnected front.
    Zdt3,
    /// Multimodal (21⁹ local fronts).
    Zdt4,
    /// Non-uniform, biased search space.
    Zdt6,
}

impl ZdtKind {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ZdtKind::Zdt1 => "zdt1",
            ZdtKind::Zdt2 => "zdt2",
            ZdtKind::Zdt3 => "zdt3",
            ZdtKind::Zdt4 => "zdt4",
            ZdtKind::Zdt6 => "zdt6",
        }
    }

    pub(crate) fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "zdt1" => ZdtKind::Zdt1,
            "zdt2" => ZdtKind::Zdt2,
            "zdt3" => ZdtKind::Zdt3,
            "zdt4" => ZdtKind::Zdt4,
            "zdt6" => ZdtKind::Zdt6,
            _ => return None,
        })
    }

    /// The standard number of variables.
    pub fn standard_n_var(self) -> usize {
        match self {
            ZdtKind::Zdt4 | ZdtKind::Zdt6 => 10,
            _ => 30,
        }
    }
}

/// The intervals of `f₁` on which ZDT3's front lies (pymoo).
const ZDT3_REGIONS: [(f64, f64); 5] = [
    (0.0, 0.0830015349),
    (0.1822287280, 0.2577623634),
    (0.4093136748, 0.4538821041),
    (0.6183967944, 0.6525117038),
    (0.8233317983, 0.8518328654),
];

/// A ZDT problem instance.
#[derive(Debug, Clone)]
pub struct Zdt {
    /// Which problem.
    pub kind: ZdtKind,
    bounds: Vec<(f64, f64)>,
}

impl Zdt {
    /// The problem with its standard number of variables.
    pub fn new(kind: ZdtKind) -> Self {
        Self::with_n_var(kind, kind.standard_n_var())
    }

    /// The problem with `n ≥ 2` variables.
    pub fn with_n_var(kind: ZdtKind, n: usize) -> Self {
        let n = n.max(2);
        let mut bounds = vec![(0.0, 1.0); n];
        if kind == ZdtKind::Zdt4 {
            bounds[1..].iter_mut().for_each(|b| *b = (-5.0, 5.0));
        }
        Zdt { kind, bounds }
    }

    /// `n_points` points on the true front, evenly spaced in `f₁` (for ZDT3, split evenly
    /// over its five intervals, less the few interval ends that are dominated).
    pub fn pareto_front(&self, n_points: usize) -> Vec<Vec<f64>> {
        let n = n_points.max(2);
        let lin = |a: f64, b: f64, k: usize| -> Vec<f64> {
            (0..k)
                .map(|i| a + (b - a) * i as f64 / (k - 1).max(1) as f64)
                .collect()
        };
        match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt4 => lin(0.0, 1.0, n)
                .into_iter()
                .map(|f| vec![f, 1.0 - f.sqrt()])
                .collect(),
            ZdtKind::Zdt2 => lin(0.0, 1.0, n)
                .into_iter()
                .map(|f| vec![f, 1.0 - f * f])
                .collect(),
            ZdtKind::Zdt6 => lin(0.2807753191, 1.0, n)
                .into_iter()
                .map(|f| vec![f, 1.0 - f * f])
                .collect(),
            ZdtKind::Zdt3 => {
                let per = (n / ZDT3_REGIONS.len()).max(2);
                let pts: Vec<Vec<f64>> = ZDT3_REGIONS
                    .iter()
                    .flat_map(|&(a, b)| lin(a, b, per))
                    .map(|f| vec![f, 1.0 - f.sqrt() - f * sin(10.0 * PI * f)])
                    .collect();
                // the intervals' ends are given to 10 digits: drop the few points they leave
                // dominated by ~1e-10
                crate::dominance::non_dominated(&pts)
                    .into_iter()
                    .map(|i| pts[i].clone())
                    .collect()
            }
        }
    }
}

impl ElementwiseProblem for Zdt {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn n_obj(&self) -> usize {
        2
    }
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
        let n = x.len();
        let tail = &x[1..];
        let (f1, g) = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt2 | ZdtKind::Zdt3 => {
                (x[0], 1.0 + 9.0 * tail.iter().sum::<f64>() / (n - 1) as f64)
            }
            ZdtKind::Zdt4 => (
                x[0],
                1.0 + 10.0 * (n - 1) as f64
                    + tail
                        .iter()
                        .map(|v| v * v - 10.0 * cos(4.0 * PI * v))
                        .sum::<f64>(),
            ),
            ZdtKind::Zdt6 => (
                {
                    let s = sin(6.0 * PI * x[0]);
                    let s2 = s * s;
                    1.0 - exp(-4.0 * x[0]) * (s2 * s2 * s2) // sin⁶ without powi
                },
                1.0 + 9.0 * pow(tail.iter().sum::<f64>() / (n - 1) as f64, 0.25),
            ),
        };
        let r = f1 / g;
        let h = match self.kind {
            ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - r.sqrt(),
            ZdtKind::Zdt2 | ZdtKind::Zdt6 => 1.0 - r * r,
            ZdtKind::Zdt3 => 1.0 - r.sqrt() - r * sin(10.0 * PI * f1),
        };
        out.objectives[0] = f1;
        out.objectives[1] = g * h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dominance::non_dominated;

    fn eval(p: &Zdt, x: &[f64]) -> Vec<f64> {
        let mut e = Evaluation::unset(2, 0);
        p.evaluate_one(x, &mut e);
        e.objectives
    }

    #[test]
    fn optimal_solutions_lie_on_the_front() {
        for kind in [
            ZdtKind::Zdt1,
            ZdtKind::Zdt2,
            ZdtKind::Zdt3,
            ZdtKind::Zdt4,
            ZdtKind::Zdt6,
        ] {
            let p = Zdt::new(kind);
            for &x1 in &[0.0, 0.3, 0.7, 1.0] {
                let mut x = vec![0.0; p.bounds().len()];
                x[0] = x1;
                let f = eval(&p, &x);
                let expect = match kind {
                    ZdtKind::Zdt1 | ZdtKind::Zdt4 => 1.0 - f[0].sqrt(),
                    ZdtKind::Zdt2 | ZdtKind::Zdt6 => 1.0 - f[0] * f[0],
                    ZdtKind::Zdt3 => 1.0 - f[0].sqrt() - f[0] * (10.0 * PI * f[0]).sin(),
                };
                assert!((f[1] - expect).abs() < 1e-12, "{kind:?}");
            }
        }
    }

    #[test]
    fn sampled_fronts_are_non_dominated() {
        for kind in [ZdtKind::Zdt1, ZdtKind::Zdt2, ZdtKind::Zdt3, ZdtKind::Zdt6] {
            let f = Zdt::new(kind).pareto_front(200);
            assert_eq!(non_dominated(&f).len(), f.len(), "{kind:?}");
        }
    }
}
