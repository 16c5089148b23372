//! DTLZ1–DTLZ4 (Deb, Thiele, Laumanns & Zitzler 2005, "Scalable test problems for
//! evolutionary multiobjective optimization", in *Evolutionary Multiobjective
//! Optimization*, Springer), `M` objectives, `n = M + k − 1` variables in `[0, 1]`,
//! `x = (x₁ … x_{M−1}, x_M)` with the last `k` variables `x_M` (`k = 5` for DTLZ1, 10 for
//! DTLZ2–4 by default).
//!
//! ```text
//! DTLZ1: g = 100 [k + Σ_{xᵢ∈x_M} ((xᵢ − ½)² − cos(20π(xᵢ − ½)))]
//!        f₁ = ½ (1+g) x₁ ⋯ x_{M−1},   fⱼ = ½ (1+g) x₁ ⋯ x_{M−j} (1 − x_{M−j+1}),
//!        f_M = ½ (1+g)(1 − x₁).        Front: Σ fⱼ = ½, fⱼ ≥ 0.
//! DTLZ2: g = Σ_{xᵢ∈x_M} (xᵢ − ½)²,  θᵢ = xᵢ π/2,
//!        f₁ = (1+g) cos θ₁ ⋯ cos θ_{M−1},  fⱼ = (1+g) cos θ₁ ⋯ cos θ_{M−j} sin θ_{M−j+1},
//!        f_M = (1+g) sin θ₁.               Front: Σ fⱼ² = 1, fⱼ ≥ 0.
//! DTLZ3: DTLZ2 with DTLZ1's g (3^k − 1 local fronts).      Front as DTLZ2.
//! DTLZ4: DTLZ2 with θᵢ = xᵢ^α π/2, α = 100 (biased density). Front as DTLZ2.
//! ```
//!
//! Fronts are sampled with Das–Dennis directions `w` ([`crate::refdirs`]): `w/2` for
//! DTLZ1 and `w/‖w‖` for DTLZ2–4.

use crate::refdirs::{das_dennis, das_dennis_count};
use crate::{ElementwiseProblem, Evaluation};
use libm::{cos, pow, sin};
use std::f64::consts::PI;

/// Which DTLZ problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DtlzKind {
    /// Linear front, multimodal `g`.
    Dtlz1,
    /// Spherical front.
    Dtlz2,
    /// Spherical front, multimodal `g`.
    Dtlz3,
    /// Spherical front, biased density (`α = 100`).
    Dtlz4,
}

impl DtlzKind {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            DtlzKind::Dtlz1 => "dtlz1",
            DtlzKind::Dtlz2 => "dtlz2",
            DtlzKind::Dtlz3 => "dtlz3",
            DtlzKind::Dtlz4 => "dtlz4",
        }
    }

    pub(crate) fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "dtlz1" => DtlzKind::Dtlz1,
            "dtlz2" => DtlzKind::Dtlz2,
            "dtlz3" => DtlzKind::Dtlz3,
            "dtlz4" => DtlzKind::Dtlz4,
            _ => return None,
        })
    }

    /// The standard `k` (5 for DTLZ1, 10 otherwise).
    pub fn standard_k(self) -> usize {
        if self == DtlzKind::Dtlz1 {
            5
        } else {
            10
        }
    }
}

/// A DTLZ problem instance.
#[derive(Debug, Clone)]
pub struct Dtlz {
    /// Which problem.
    pub kind: DtlzKind,
    n_obj: usize,
    bounds: Vec<(f64, f64)>,
}

impl Dtlz {
    /// `M = n_obj ≥ 2` objectives with the standard `k`.
    pub fn new(kind: DtlzKind, n_obj: usize) -> Self {
        Self::with_k(kind, n_obj, kind.standard_k())
    }

    /// `M = n_obj` objectives and `k ≥ 1` distance variables (`n = M + k − 1`).
    pub fn with_k(kind: DtlzKind, n_obj: usize, k: usize) -> Self {
        let n_obj = n_obj.max(2);
        Dtlz {
            kind,
            n_obj,
            bounds: vec![(0.0, 1.0); n_obj + k.max(1) - 1],
        }
    }

    /// Points on the true front from the Das–Dennis directions with the smallest number of
    /// partitions giving at least `n_points` of them.
    pub fn pareto_front(&self, n_points: usize) -> Vec<Vec<f64>> {
        let m = self.n_obj;
        let mut p = 1;
        while das_dennis_count(p, m) < n_points {
            p += 1;
        }
        das_dennis(p, m)
            .into_iter()
            .map(|w| match self.kind {
                DtlzKind::Dtlz1 => w.into_iter().map(|v| 0.5 * v).collect(),
                _ => {
                    let n = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                    w.into_iter().map(|v| v / n).collect()
                }
            })
            .collect()
    }
}

impl ElementwiseProblem for Dtlz {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn n_obj(&self) -> usize {
        self.n_obj
    }
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
        let m = self.n_obj;
        let (pos, dist) = x.split_at(m - 1);
        let g = match self.kind {
            DtlzKind::Dtlz1 | DtlzKind::Dtlz3 => {
                100.0
                    * (dist.len() as f64
                        + dist
                            .iter()
                            .map(|v| (v - 0.5) * (v - 0.5) - cos(20.0 * PI * (v - 0.5)))
                            .sum::<f64>())
            }
            DtlzKind::Dtlz2 | DtlzKind::Dtlz4 => dist.iter().map(|v| (v - 0.5) * (v - 0.5)).sum(),
        };
        let f = &mut out.objectives;
        if self.kind == DtlzKind::Dtlz1 {
            for (j, fj) in f.iter_mut().enumerate() {
                // fⱼ (0-based j) = ½(1+g) Π_{i < M−1−j} xᵢ · (1 − x_{M−1−j} if j > 0)
                let mut v = 0.5 * (1.0 + g);
                v *= pos[..m - 1 - j].iter().product::<f64>();
                if j > 0 {
                    v *= 1.0 - pos[m - 1 - j];
                }
                *fj = v;
            }
            return;
        }
        let alpha = if self.kind == DtlzKind::Dtlz4 {
            100.0
        } else {
            1.0
        };
        let theta: Vec<f64> = pos.iter().map(|&v| pow(v, alpha) * PI / 2.0).collect();
        for (j, fj) in f.iter_mut().enumerate() {
            let mut v = 1.0 + g;
            v *= theta[..m - 1 - j].iter().map(|&t| cos(t)).product::<f64>();
            if j > 0 {
                v *= sin(theta[m - 1 - j]);
            }
            *fj = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{uniform, Rng};

    #[test]
    fn optimal_solutions_lie_on_the_front() {
        let mut rng = Rng::seed_from_u64(2);
        for kind in [
            DtlzKind::Dtlz1,
            DtlzKind::Dtlz2,
            DtlzKind::Dtlz3,
            DtlzKind::Dtlz4,
        ] {
            for m in [2, 3, 5] {
                let p = Dtlz::new(kind, m);
                for _ in 0..20 {
                    let mut x: Vec<f64> = vec![0.5; p.bounds().len()];
                    x[..m - 1].iter_mut().for_each(|v| *v = uniform(&mut rng));
                    let mut e = Evaluation::unset(m, 0);
                    p.evaluate_one(&x, &mut e);
                    let f = e.objectives;
                    assert!(f.iter().all(|&v| v >= 0.0));
                    let s = match kind {
                        DtlzKind::Dtlz1 => f.iter().sum::<f64>() - 0.5,
                        _ => f.iter().map(|v| v * v).sum::<f64>() - 1.0,
                    };
                    assert!(s.abs() < 1e-12, "{kind:?} m={m}: {f:?}");
                }
            }
        }
    }

    #[test]
    fn sampled_fronts_lie_on_the_front() {
        let f = Dtlz::new(DtlzKind::Dtlz2, 3).pareto_front(91);
        assert_eq!(f.len(), 91);
        assert!(f
            .iter()
            .all(|v| (v.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-12));
        let f = Dtlz::new(DtlzKind::Dtlz1, 5).pareto_front(200);
        assert_eq!(f.len(), 210);
        assert!(f
            .iter()
            .all(|v| (v.iter().sum::<f64>() - 0.5).abs() < 1e-12));
    }

    #[test]
    fn known_dtlz1_value() {
        // x = 0.5 everywhere: g = 100 (k + k·(0 − 1)) = 0 -> f = ½ (½, ½), (1 − ½)…
        let p = Dtlz::new(DtlzKind::Dtlz1, 3);
        let mut e = Evaluation::unset(3, 0);
        p.evaluate_one(&[0.5; 7], &mut e);
        assert_eq!(e.objectives, vec![0.125, 0.125, 0.25]);
    }
}
