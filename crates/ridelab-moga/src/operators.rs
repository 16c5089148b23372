//! Variation operators for real variables in box bounds: simulated binary crossover
//! (SBX) and polynomial mutation (PM), as in pymoo 0.6 (`SBX`, `PM`).
//!
//! # SBX (Deb & Agrawal 1995; bounded form of Deb & Beyer 2001 as in NSGA-II's C code)
//!
//! A mating happens with probability `prob` (else the children copy the parents). Each
//! variable is then crossed with probability `prob_var` unless `|x₁ − x₂| ≤ 10⁻¹⁴` or its
//! bounds coincide. With `y₁ = min(x₁, x₂)`, `y₂ = max(x₁, x₂)`, `δ = y₂ − y₁`, one
//! uniform `u` and distribution index `η`:
//!
//! ```text
//! β  = 1 + 2 (y₁ − l) / δ        (for c₁;  β = 1 + 2 (u_b − y₂) / δ for c₂)
//! α  = 2 − β^−(η+1)
//! βq = (u α)^(1/(η+1))                 if u ≤ 1/α
//!    = (1 / (2 − u α))^(1/(η+1))       otherwise
//! c₁ = ½ (y₁ + y₂ − βq δ),   c₂ = ½ (y₁ + y₂ + βq δ)
//! ```
//!
//! then the two children's values are swapped with probability `prob_swap` (pymoo's
//! `prob_bin`, 0.5) and clipped to the bounds.
//!
//! # PM (Deb & Goyal 1996; the bounded variant of Deb & Deb 2014 as in pymoo)
//!
//! Each variable mutates with probability `prob_var` (default `1/n`). With
//! `δ₁ = (x − l)/(u_b − l)`, `δ₂ = (u_b − x)/(u_b − l)`, a uniform `r` and index `η`:
//!
//! ```text
//! r ≤ ½:  δq = [2r + (1 − 2r)(1 − δ₁)^(η+1)]^(1/(η+1)) − 1
//! r > ½:  δq = 1 − [2(1 − r) + 2(r − ½)(1 − δ₂)^(η+1)]^(1/(η+1))
//! x' = clip(x + δq (u_b − l), l, u_b)
//! ```
//!
//! Powers are taken with `libm::pow` (a pure-Rust port of musl's), not `f64::powf` (the
//! platform's C library), so the children are the same bits on every platform.

use crate::rng::{uniform, Rng};
use libm::pow;
use serde::{Deserialize, Serialize};

/// Simulated binary crossover settings (defaults = pymoo's `SBX()` for NSGA-II).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sbx {
    /// Distribution index `η` (default 15; larger = children closer to parents).
    pub eta: f64,
    /// Probability that a mating crosses at all (default 0.9).
    pub prob: f64,
    /// Per-variable crossing probability (default 0.5).
    pub prob_var: f64,
    /// Probability of swapping the two children's value of a crossed variable (default 0.5).
    pub prob_swap: f64,
}

impl Default for Sbx {
    fn default() -> Self {
        Sbx {
            eta: 15.0,
            prob: 0.9,
            prob_var: 0.5,
            prob_swap: 0.5,
        }
    }
}

/// Polynomial mutation settings (defaults = pymoo's `PM()`: `η = 20`, applied to an
/// offspring with probability 0.9, then to each variable with probability `1/n`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pm {
    /// Distribution index `η` (default 20).
    pub eta: f64,
    /// Probability that an offspring is mutated at all (default 0.9, as pymoo's `PM`).
    pub prob: f64,
    /// Per-variable mutation probability; `None` (default) means `1 / n_var`.
    pub prob_var: Option<f64>,
}

impl Default for Pm {
    fn default() -> Self {
        Pm {
            eta: 20.0,
            prob: 0.9,
            prob_var: None,
        }
    }
}

fn check_prob(name: &str, p: f64) -> Result<(), crate::MogaError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(crate::MogaError::InvalidConfig(format!(
            "{name} = {p} is not a probability in [0, 1]"
        )))
    }
}

fn check_eta(name: &str, eta: f64) -> Result<(), crate::MogaError> {
    if eta.is_finite() && eta >= 0.0 {
        Ok(())
    } else {
        Err(crate::MogaError::InvalidConfig(format!(
            "{name} = {eta}; need a finite value >= 0"
        )))
    }
}

impl Sbx {
    pub(crate) fn validate(&self) -> Result<(), crate::MogaError> {
        check_eta("SBX eta", self.eta)?;
        check_prob("SBX prob", self.prob)?;
        check_prob("SBX prob_var", self.prob_var)?;
        check_prob("SBX prob_swap", self.prob_swap)
    }

    /// Cross `p1` and `p2` into `c1`, `c2` (overwritten).
    pub(crate) fn cross(
        &self,
        rng: &mut Rng,
        bounds: &[(f64, f64)],
        p1: &[f64],
        p2: &[f64],
        c1: &mut Vec<f64>,
        c2: &mut Vec<f64>,
    ) {
        c1.clear();
        c1.extend_from_slice(p1);
        c2.clear();
        c2.extend_from_slice(p2);
        if uniform(rng) >= self.prob {
            return;
        }
        let e1 = 1.0 / (self.eta + 1.0);
        for (i, &(lo, hi)) in bounds.iter().enumerate() {
            if uniform(rng) >= self.prob_var {
                continue;
            }
            let (x1, x2) = (p1[i], p2[i]);
            if (x1 - x2).abs() <= 1e-14 || lo == hi {
                continue;
            }
            let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
            let delta = y2 - y1;
            let u = uniform(rng);
            let betaq = |beta: f64| {
                let alpha = 2.0 - pow(beta, -(self.eta + 1.0));
                if u <= 1.0 / alpha {
                    pow(u * alpha, e1)
                } else {
                    pow(1.0 / (2.0 - u * alpha), e1)
                }
            };
            let mut a = 0.5 * ((y1 + y2) - betaq(1.0 + 2.0 * (y1 - lo) / delta) * delta);
            let mut b = 0.5 * ((y1 + y2) + betaq(1.0 + 2.0 * (hi - y2) / delta) * delta);
            if uniform(rng) < self.prob_swap {
                std::mem::swap(&mut a, &mut b);
            }
            c1[i] = clip(a, lo, hi);
            c2[i] = clip(b, lo, hi);
        }
    }
}

impl Pm {
    pub(crate) fn validate(&self) -> Result<(), crate::MogaError> {
        check_eta("PM eta", self.eta)?;
        check_prob("PM prob", self.prob)?;
        if let Some(p) = self.prob_var {
            check_prob("PM prob_var", p)?;
        }
        Ok(())
    }

    /// Mutate `x` in place.
    pub(crate) fn mutate(&self, rng: &mut Rng, bounds: &[(f64, f64)], x: &mut [f64]) {
        if uniform(rng) >= self.prob {
            return;
        }
        let pv = self.prob_var.unwrap_or(1.0 / bounds.len() as f64);
        let e1 = 1.0 / (self.eta + 1.0);
        for (xi, &(lo, hi)) in x.iter_mut().zip(bounds) {
            if uniform(rng) >= pv || lo == hi {
                continue;
            }
            let span = hi - lo;
            let d1 = (*xi - lo) / span;
            let d2 = (hi - *xi) / span;
            let r = uniform(rng);
            let dq = if r <= 0.5 {
                let val = 2.0 * r + (1.0 - 2.0 * r) * pow(1.0 - d1, self.eta + 1.0);
                pow(val, e1) - 1.0
            } else {
                let val = 2.0 * (1.0 - r) + 2.0 * (r - 0.5) * pow(1.0 - d2, self.eta + 1.0);
                1.0 - pow(val, e1)
            };
            *xi = clip(*xi + dq * span, lo, hi);
        }
    }
}

#[inline]
fn clip(v: f64, lo: f64, hi: f64) -> f64 {
    if v < lo {
        lo
    } else if v > hi {
        hi
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbx_children_in_bounds_and_mean_preserving() {
        let mut rng = Rng::seed_from_u64(3);
        let b = vec![(0.0, 1.0); 4];
        let sbx = Sbx {
            prob: 1.0,
            prob_var: 1.0,
            prob_swap: 0.0,
            ..Sbx::default()
        };
        let (p1, p2) = ([0.2, 0.5, 0.9, 0.4], [0.3, 0.5, 0.1, 0.6]);
        let (mut c1, mut c2) = (Vec::new(), Vec::new());
        let mut spread = 0.0;
        for _ in 0..2000 {
            sbx.cross(&mut rng, &b, &p1, &p2, &mut c1, &mut c2);
            for i in 0..4 {
                assert!((0.0..=1.0).contains(&c1[i]) && (0.0..=1.0).contains(&c2[i]));
            }
            assert_eq!((c1[1], c2[1]), (0.5, 0.5)); // identical parents' variable untouched
            spread += (c2[0] - c1[0]).abs();
        }
        // children spread around the parents' distance (0.1) on average
        let mean = spread / 2000.0;
        assert!((0.05..0.2).contains(&mean), "{mean}");
    }

    #[test]
    fn pm_stays_in_bounds_and_respects_fixed_variables() {
        let mut rng = Rng::seed_from_u64(9);
        let b = [(0.0, 1.0), (2.0, 2.0), (-5.0, 5.0)];
        let pm = Pm {
            prob_var: Some(1.0),
            ..Pm::default()
        };
        let mut changed = 0;
        for _ in 0..1000 {
            let mut x = [1.0, 2.0, -5.0];
            pm.mutate(&mut rng, &b, &mut x);
            assert!((0.0..=1.0).contains(&x[0]) && x[1] == 2.0 && (-5.0..=5.0).contains(&x[2]));
            changed += usize::from(x[2] != -5.0);
        }
        assert!(changed > 400);
    }
}
