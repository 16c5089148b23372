//! Quality indicators against a reference front: IGD and IGD+.
//!
//! For an approximation `A` and a reference set `Z` (a sample of the true front), both of
//! minimised objective vectors:
//!
//! ```text
//! IGD(A, Z)  = (1/|Z|) Σ_{z∈Z} min_{a∈A} ‖a − z‖₂                 (Coello & Reyes Sierra 2004)
//! IGD+(A, Z) = (1/|Z|) Σ_{z∈Z} min_{a∈A} √Σᵢ max(aᵢ − zᵢ, 0)²      (Ishibuchi et al. 2015, EMO, eq. 7)
//! ```
//!
//! IGD+ is weakly Pareto compliant; IGD is not. Both are `+∞` for an empty `A`.
//! The exact hypervolume is in [`crate::hypervolume()`](fn@crate::hypervolume).

/// Inverted generational distance of `approx` to the reference front `reference`.
pub fn igd(approx: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    mean_min(approx, reference, |a, z| {
        a.iter().zip(z).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()
    })
}

/// IGD+ (Ishibuchi et al. 2015) of `approx` to `reference`.
pub fn igd_plus(approx: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    mean_min(approx, reference, |a, z| {
        a.iter()
            .zip(z)
            .map(|(x, y)| (x - y).max(0.0))
            .map(|d| d * d)
            .sum::<f64>()
    })
}

fn mean_min(
    approx: &[Vec<f64>],
    reference: &[Vec<f64>],
    d2: impl Fn(&[f64], &[f64]) -> f64,
) -> f64 {
    if approx.is_empty() {
        return f64::INFINITY;
    }
    if reference.is_empty() {
        return 0.0;
    }
    let total: f64 = reference
        .iter()
        .map(|z| {
            approx
                .iter()
                .map(|a| d2(a, z))
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .sum();
    total / reference.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed() {
        let z = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        assert_eq!(igd(&z, &z), 0.0);
        let a = vec![vec![0.0, 2.0]];
        // distances: to (0,1) = 1; to (1,0) = √5
        assert!((igd(&a, &z) - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
        // IGD+: to (0,1): max(0,0), max(1,0) -> 1; to (1,0): max(-1,0)=0, max(2,0)=2 -> 2
        assert!((igd_plus(&a, &z) - 1.5).abs() < 1e-15);
        // a point better than the reference costs nothing in IGD+
        assert_eq!(igd_plus(&[vec![-1.0, -1.0]], &z), 0.0);
        assert_eq!(igd(&[], &z), f64::INFINITY);
    }
}
