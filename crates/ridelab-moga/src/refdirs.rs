//! Reference directions on the unit simplex for NSGA-III and for sampling fronts.
//!
//! **Das–Dennis** (Das & Dennis 1998, "Normal-boundary intersection", SIAM J. Optim. 8)
//! with `p` partitions in `m` objectives: every `w = k / p` with `k ∈ ℕᵐ`, `Σ kᵢ = p`.
//! There are `H = C(p + m − 1, m − 1)` of them.
//!
//! **Two layers** (Deb & Jain 2014, §V-A): for many objectives a boundary layer with `p₁`
//! partitions plus an inside layer with `p₂` partitions shrunk towards the centroid,
//! `w' = (w + 1/m) / 2`.
//!
//! **Defaults** ([`default_partitions`]; Deb & Jain 2014, Table I, where it gives a value):
//!
//! | m | layers (p₁, p₂) | H |
//! |---|---|---|
//! | 1 | 1 | 1 |
//! | 2 | 99 | 100 |
//! | 3 | 12 | 91 |
//! | 4 | 8 | 165 |
//! | 5 | 6 | 210 |
//! | 6 | 4 | 126 |
//! | 7 | 4 | 210 |
//! | 8–10 | (3, 2) | 156 (m=8), 275 (m=10) |
//! | ≥ 11 | (2, 1) | 135 (m=15) |

/// The number of Das–Dennis directions with `p` partitions in `m` objectives, `C(p+m−1, m−1)`.
pub fn das_dennis_count(p: usize, m: usize) -> usize {
    if m == 0 {
        return 0;
    }
    let (n, k) = (p + m - 1, m - 1);
    let mut c: u128 = 1;
    for i in 0..k {
        c = c * (n - i) as u128 / (i + 1) as u128;
    }
    c as usize
}

/// Das–Dennis directions with `p` partitions in `m ≥ 1` objectives, in lexicographic order
/// of the first component descending (`[1,0,…]` first).
pub fn das_dennis(p: usize, m: usize) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(das_dennis_count(p, m));
    if m == 0 {
        return out;
    }
    if p == 0 {
        out.push(vec![1.0 / m as f64; m]);
        return out;
    }
    let mut k = vec![0usize; m];
    fn rec(i: usize, left: usize, p: usize, k: &mut Vec<usize>, out: &mut Vec<Vec<f64>>) {
        let m = k.len();
        if i == m - 1 {
            k[i] = left;
            out.push(k.iter().map(|&v| v as f64 / p as f64).collect());
            return;
        }
        for v in (0..=left).rev() {
            k[i] = v;
            rec(i + 1, left - v, p, k, out);
        }
    }
    rec(0, p, p, &mut k, &mut out);
    out
}

/// Two-layer directions: `das_dennis(outer, m)` then `das_dennis(inner, m)` shrunk halfway
/// towards the centroid (Deb & Jain 2014).
pub fn two_layer(outer: usize, inner: usize, m: usize) -> Vec<Vec<f64>> {
    let mut out = das_dennis(outer, m);
    let c = 1.0 / m as f64;
    out.extend(
        das_dennis(inner, m)
            .into_iter()
            .map(|w| w.into_iter().map(|v| 0.5 * (v + c)).collect()),
    );
    out
}

/// The default layer partitions `(p₁, p₂)` for `m` objectives (table in the module docs;
/// `p₂ = 0` means a single layer).
pub fn default_partitions(m: usize) -> (usize, usize) {
    match m {
        0 | 1 => (1, 0),
        2 => (99, 0),
        3 => (12, 0),
        4 => (8, 0),
        5 => (6, 0),
        6 | 7 => (4, 0),
        8..=10 => (3, 2),
        _ => (2, 1),
    }
}

/// The default reference directions for `m` objectives.
pub fn default_ref_dirs(m: usize) -> Vec<Vec<f64>> {
    match default_partitions(m) {
        (p, 0) => das_dennis(p, m),
        (p1, p2) => two_layer(p1, p2, m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_deb_and_jain() {
        assert_eq!(das_dennis(12, 3).len(), 91);
        assert_eq!(das_dennis(6, 5).len(), 210);
        assert_eq!(das_dennis_count(12, 3), 91);
        assert_eq!(das_dennis_count(6, 5), 210);
        assert_eq!(default_ref_dirs(8).len(), 156);
        assert_eq!(default_ref_dirs(10).len(), 275);
        assert_eq!(default_ref_dirs(15).len(), 135);
        assert_eq!(default_ref_dirs(2).len(), 100);
    }

    #[test]
    fn directions_on_simplex_and_distinct() {
        for (p, m) in [(4, 2), (5, 3), (3, 4), (6, 5)] {
            let d = das_dennis(p, m);
            assert_eq!(d.len(), das_dennis_count(p, m));
            for w in &d {
                assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                assert!(w.iter().all(|&v| v >= 0.0));
            }
            for i in 0..d.len() {
                for j in 0..i {
                    assert_ne!(d[i], d[j]);
                }
            }
        }
        assert_eq!(
            das_dennis(2, 2),
            vec![vec![1.0, 0.0], vec![0.5, 0.5], vec![0.0, 1.0]]
        );
    }
}
