//! Sufficient stability (reaching) conditions of the paper's Lyapunov analyses.
//!
//! With a disturbance force bound `D` (N) on the sprung mass `ms` (kg), the disturbance
//! on the sliding dynamics is bounded by `Δ = D/ms` (m/s²). Then
//!
//! - SMC (after eq. 9): `k > Δ`;
//! - super-twisting (after eq. 29): `k1 > 2Δ` and `k2 > k1·Δ²/(8(k1 − 2Δ))`.
//!
//! These are sufficient conditions of the paper's proofs, not necessary ones.

/// The result of checking a controller's gains against its stability conditions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// `Δ = D/ms` (m/s²).
    pub delta: f64,
    /// Whether every condition holds.
    pub satisfied: bool,
    /// Margin of the first condition: `k − Δ` (SMC) or `k1 − 2Δ` (super-twisting).
    pub margin_1: f64,
    /// Margin of the second condition `k2 − k1Δ²/(8(k1 − 2Δ))` (super-twisting; `k2`
    /// itself when `Δ = 0`, where the bound is 0; NaN for SMC, which has no second
    /// condition). When `k1 ≤ 2Δ` the bound is meaningless and the margin is `−∞`.
    pub margin_2: f64,
}

/// `Δ = D/ms` (m/s²) for a disturbance force bound `D` (N) and sprung mass `ms` (kg).
#[inline]
pub fn delta(disturbance_bound: f64, sprung_mass: f64) -> f64 {
    disturbance_bound / sprung_mass
}

/// SMC: `k > Δ`.
pub fn smc(k: f64, delta: f64) -> Stability {
    let margin_1 = k - delta;
    Stability {
        delta,
        satisfied: margin_1 > 0.0,
        margin_1,
        margin_2: f64::NAN,
    }
}

/// The lower bound on `k2`, `k1·Δ²/(8(k1 − 2Δ))` (m/s³), valid when `k1 > 2Δ`.
pub fn super_twisting_k2_bound(k1: f64, delta: f64) -> f64 {
    k1 * delta * delta / (8.0 * (k1 - 2.0 * delta))
}

/// Super-twisting: `k1 > 2Δ` and `k2 > k1·Δ²/(8(k1 − 2Δ))`.
pub fn super_twisting(k1: f64, k2: f64, delta: f64) -> Stability {
    let margin_1 = k1 - 2.0 * delta;
    let margin_2 = if margin_1 > 0.0 {
        k2 - super_twisting_k2_bound(k1, delta)
    } else {
        f64::NEG_INFINITY
    };
    Stability {
        delta,
        satisfied: margin_1 > 0.0 && margin_2 > 0.0,
        margin_1,
        margin_2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_gains_for_the_paper_disturbance() {
        // D = 1 N, ms = 2.45 kg: Δ = 0.408163... m/s².
        let d = delta(1.0, 2.45);
        assert!((d - 1.0 / 2.45).abs() < 1e-16);
        // SMC k = 0.55 > 0.408: satisfied.
        let s = smc(0.55, d);
        assert!(s.satisfied);
        assert!((s.margin_1 - (0.55 - 1.0 / 2.45)).abs() < 1e-15);
        // HOSMC k1 = 1.43 > 0.816; bound = 1.43·Δ²/(8(1.43 − 2Δ)) = 0.048526...
        let h = super_twisting(1.43, 9.69, d);
        assert!(h.satisfied);
        let bound = 1.43 * d * d / (8.0 * (1.43 - 2.0 * d));
        assert!((h.margin_2 - (9.69 - bound)).abs() < 1e-14);
        assert!((bound - 0.048_526).abs() < 1e-6);
    }

    #[test]
    fn violated_conditions() {
        let d = 1.0;
        assert!(!smc(1.0, d).satisfied);
        let h = super_twisting(2.0, 100.0, d);
        assert!(!h.satisfied);
        assert_eq!(h.margin_2, f64::NEG_INFINITY);
        // k1 = 3 > 2: bound = 3/(8·1) = 0.375
        assert!(!super_twisting(3.0, 0.3, d).satisfied);
        assert!(super_twisting(3.0, 0.4, d).satisfied);
        // No disturbance: any positive k1 works.
        assert!(super_twisting(0.1, 0.0, 0.0).margin_2 == 0.0);
    }
}
