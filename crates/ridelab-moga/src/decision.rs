//! Picking one member of a front (multi-criteria decision making).
//!
//! All functions take the members' objective vectors (minimised) in their output order and
//! return an index into them (`None` for an empty set). Normalisation is by the set's own
//! ideal `zᵢ* = minₖ fᵢ(k)` and nadir `zᵢⁿ = maxₖ fᵢ(k)`:
//! `f̃ᵢ = (fᵢ − zᵢ*) / (zᵢⁿ − zᵢ*)`, and an objective with zero range gives `f̃ᵢ = 0`.
//!
//! * [`compromise`] (docs/model.md §6): `argminₖ ‖f̃(k)‖₂`, the member closest to the ideal point;
//!   ties go to the first member.
//! * [`knee`]: the member farthest below the hyperplane through the front's `m` extreme
//!   points (Das 1999, "On characterizing the knee of the Pareto curve", Struct. Optim. 18;
//!   Deb & Gupta 2011): the extreme point of objective `i` minimises the achievement
//!   function `maxⱼ f̃ⱼ / wᵢⱼ` with `wᵢᵢ = 1`, `wᵢⱼ = 10⁻⁶` (as NSGA-III's normalisation);
//!   the plane `a · f̃ = 1` through them is solved by Gaussian elimination; if it is
//!   degenerate (singular, or some `aᵢ ≤ 0`) the plane `Σ f̃ᵢ = 1` is used. The knee
//!   maximises `(1 − a · f̃) / ‖a‖`; ties go to the first member.
//! * [`pseudo_weights`] (Deb 2001, *Multi-objective optimization using evolutionary
//!   algorithms*, §8.3; pymoo's `PseudoWeights`):
//!   `wᵢ(k) = [(zᵢⁿ − fᵢ(k)) / (zᵢⁿ − zᵢ*)] / Σⱼ [(zⱼⁿ − fⱼ(k)) / (zⱼⁿ − zⱼ*)]`
//!   (zero-range objectives contribute 0; a member whose terms are all 0 gets equal
//!   weights `1/m`), and [`select_by_weights`] returns `argminₖ ‖w(k) − w_target‖₂`.

fn ideal_nadir(f: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let m = f[0].len();
    let mut lo = vec![f64::INFINITY; m];
    let mut hi = vec![f64::NEG_INFINITY; m];
    for v in f {
        for i in 0..m {
            lo[i] = lo[i].min(v[i]);
            hi[i] = hi[i].max(v[i]);
        }
    }
    (lo, hi)
}

/// `f` normalised by its own ideal and nadir (zero range → 0).
pub fn normalize(f: &[Vec<f64>]) -> Vec<Vec<f64>> {
    if f.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = ideal_nadir(f);
    f.iter()
        .map(|v| {
            v.iter()
                .enumerate()
                .map(|(i, &x)| {
                    if hi[i] > lo[i] {
                        (x - lo[i]) / (hi[i] - lo[i])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

fn argmin_first(values: impl Iterator<Item = f64>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, v) in values.enumerate() {
        let better = match best {
            None => true,
            Some((_, b)) => v < b,
        };
        if better {
            best = Some((i, v));
        }
    }
    best.map(|(i, _)| i)
}

/// The compromise of docs/model.md §6: the member closest (Euclidean) to the ideal point in normalised
/// objectives; ties go to the first member.
pub fn compromise(f: &[Vec<f64>]) -> Option<usize> {
    argmin_first(
        normalize(f)
            .iter()
            .map(|v| v.iter().map(|x| x * x).sum::<f64>()),
    )
}

/// Knee point: farthest below the hyperplane through the extreme points (module docs).
pub fn knee(f: &[Vec<f64>]) -> Option<usize> {
    if f.is_empty() {
        return None;
    }
    let n = normalize(f);
    let m = n[0].len();
    let extremes: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            let k = argmin_first(n.iter().map(|v| {
                (0..m)
                    .map(|j| if i == j { v[j] } else { v[j] / 1e-6 })
                    .fold(f64::NEG_INFINITY, f64::max)
            }))
            .unwrap_or(0);
            n[k].clone()
        })
        .collect();
    let a = match solve(extremes, vec![1.0; m]) {
        Some(a) if a.iter().all(|&x| x > 1e-12 && x.is_finite()) => a,
        _ => vec![1.0; m],
    };
    let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    // maximise (1 − a·f̃)/‖a‖  ⇔  minimise a·f̃ / ‖a‖
    argmin_first(
        n.iter()
            .map(|v| v.iter().zip(&a).map(|(x, w)| x * w).sum::<f64>() / norm),
    )
}

/// Pseudo-weights of every member (module docs); each row sums to 1.
pub fn pseudo_weights(f: &[Vec<f64>]) -> Vec<Vec<f64>> {
    if f.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = ideal_nadir(f);
    let m = lo.len();
    f.iter()
        .map(|v| {
            let t: Vec<f64> = (0..m)
                .map(|i| {
                    if hi[i] > lo[i] {
                        (hi[i] - v[i]) / (hi[i] - lo[i])
                    } else {
                        0.0
                    }
                })
                .collect();
            let s: f64 = t.iter().sum();
            if s > 0.0 {
                t.iter().map(|x| x / s).collect()
            } else {
                vec![1.0 / m as f64; m]
            }
        })
        .collect()
}

/// The member whose pseudo-weight vector is closest (Euclidean) to `weights`; ties go to
/// the first member. `weights` should have one entry per objective and sum to 1.
pub fn select_by_weights(f: &[Vec<f64>], weights: &[f64]) -> Option<usize> {
    argmin_first(pseudo_weights(f).iter().map(|w| {
        w.iter()
            .zip(weights)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    }))
}

/// Solve `A x = b` by Gaussian elimination with partial pivoting; `None` if singular or the
/// residual check fails (relative 1e-6).
pub(crate) fn solve(a: Vec<Vec<f64>>, b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let (a0, b0) = (a.clone(), b.clone());
    let mut a = a;
    let mut b = b;
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].is_nan() || a[p][c].abs() <= 1e-14 {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in (c + 1)..n {
            let factor = a[r][c] / a[c][c];
            if factor != 0.0 {
                for k in c..n {
                    a[r][k] -= factor * a[c][k];
                }
                b[r] -= factor * b[c];
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = ((r + 1)..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    let ok = a0.iter().zip(&b0).all(|(row, bi)| {
        let ax: f64 = row.iter().zip(&x).map(|(u, v)| u * v).sum();
        (ax - bi).abs() <= 1e-6 * (1.0 + bi.abs())
    });
    (ok && x.iter().all(|v| v.is_finite())).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compromise_on_hand_made_sets() {
        // normalised: (0,1), (0.25,0.25), (1,0): the middle one is closest to the ideal
        let f = vec![vec![0.0, 10.0], vec![1.0, 4.0], vec![4.0, 2.0]];
        assert_eq!(compromise(&f), Some(1));
        // a zero-range objective contributes nothing: decided by f1 alone, tie → first
        let g = vec![vec![3.0, 7.0], vec![1.0, 7.0], vec![1.0, 7.0]];
        assert_eq!(compromise(&g), Some(1));
        // an exact tie between two members goes to the first in order
        let h = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        assert_eq!(compromise(&h), Some(0));
        assert_eq!(compromise(&[]), None);
        assert_eq!(compromise(&[vec![5.0, 5.0]]), Some(0));
    }

    #[test]
    fn knee_on_hand_made_sets() {
        // a convex front with a pronounced knee at (1,1)
        let f = vec![
            vec![0.0, 10.0],
            vec![0.5, 4.0],
            vec![1.0, 1.0],
            vec![4.0, 0.5],
            vec![10.0, 0.0],
        ];
        assert_eq!(knee(&f), Some(2));
        // 3 objectives: the extremes are the unit vectors, the bulge member is the knee
        let g = vec![
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.4, 0.4, 0.4],
            vec![0.2, 0.2, 0.2],
        ];
        assert_eq!(knee(&g), Some(4));
    }

    #[test]
    fn pseudo_weights_hand_computed() {
        let f = vec![vec![0.0, 1.0], vec![0.25, 0.75], vec![1.0, 0.0]];
        let w = pseudo_weights(&f);
        assert_eq!(w[0], vec![1.0, 0.0]);
        assert_eq!(w[1], vec![0.75, 0.25]);
        assert_eq!(w[2], vec![0.0, 1.0]);
        assert_eq!(select_by_weights(&f, &[0.7, 0.3]), Some(1));
        assert_eq!(select_by_weights(&f, &[0.1, 0.9]), Some(2));
        // a member worst in everything gets equal weights
        assert_eq!(
            pseudo_weights(&[vec![1.0, 1.0], vec![0.0, 0.0]])[0],
            vec![0.5, 0.5]
        );
    }

    #[test]
    fn solve_small_system() {
        let x = solve(vec![vec![2.0, 1.0], vec![1.0, 3.0]], vec![3.0, 5.0]).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-12 && (x[1] - 1.4).abs() < 1e-12);
        assert!(solve(vec![vec![1.0, 2.0], vec![2.0, 4.0]], vec![1.0, 1.0]).is_none());
    }
}
