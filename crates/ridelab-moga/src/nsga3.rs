//! NSGA-III (Deb & Jain 2014, "An evolutionary many-objective optimization algorithm using
//! reference-point-based nondominated sorting approach, Part I", IEEE TEVC 18(4)), following
//! pymoo's `ReferenceDirectionSurvival`.
//!
//! Mating: binary tournaments decided by constraint violation, else at random (Deb & Jain
//! §IV-E; pymoo's `comp_by_cv_then_random`); SBX (default `η = 30`, `p = 1`) and PM
//! (`η = 20`). Survival of `N` from the merged `2N` (feasible members; infeasible ones
//! follow in increasing violation as in NSGA-II):
//!
//! 1. **Sort** into fronts until at least `N` are ranked: `S = F₁ ∪ … ∪ F_l`.
//! 2. **Normalise** (§IV-C, with pymoo's updates kept across generations):
//!    * ideal `z*` = component-wise minimum of everything seen so far; worst `z^w` = the
//!      maximum;
//!    * extreme points: for each axis `i`, among `F₁` and the previous extremes, the member
//!      minimising `ASF(f; i) = maxⱼ (fⱼ − zⱼ*)/wᵢⱼ` with `wᵢᵢ = 1`, `wᵢⱼ = 10⁶` (values
//!      `< 10⁻³` above the ideal count as 0);
//!    * intercepts `a` from the hyperplane through the extremes: solve
//!      `(E − z*) b = 1`, `aᵢ = 1/bᵢ`, nadir `zⁿ = z* + a` capped at `z^w`. If the system is
//!      singular, the residual is off or some `aᵢ ≤ 10⁻⁶`, the nadir falls back to the
//!      worst of `F₁`; any axis with `zⁿᵢ − zᵢ* ≤ 10⁻⁶` uses the worst of `S`. (pymoo
//!      passes these two fallbacks in swapped order; the paper's order is used here.)
//!    * `f̃ = (f − z*)/(zⁿ − z*)` (a zero denominator becomes `10⁻¹²`).
//! 3. **Associate** (§IV-D): each member of `S` to the reference direction `w` of least
//!    perpendicular distance `d⊥(f̃, w) = ‖f̃ − (f̃·w / ‖w‖²) w‖`.
//! 4. **Niche** (§IV-E, Algorithm 4): with niche counts `ρ` from `F₁ … F_{l−1}`, repeatedly
//!    take the directions of least `ρ` that still have candidates in `F_l` (in random
//!    order); a direction with `ρ = 0` takes its candidate of least `d⊥`, otherwise a random
//!    one; `ρ += 1`, until `N` are chosen.

use crate::algorithm::Individual;
use crate::decision::solve;
use crate::dominance::sort_flat;
use crate::nsga2::feasibility_first;
use crate::rng::{permutation, shuffle, Rng};
use serde::{Deserialize, Serialize};

/// NSGA-III's normalisation memory, carried from generation to generation (and in
/// checkpoints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HyperplaneNormalization {
    /// Ideal point `z*` seen so far.
    #[serde(with = "crate::exact::vec")]
    pub ideal: Vec<f64>,
    /// Worst point `z^w` seen so far.
    #[serde(with = "crate::exact::vec")]
    pub worst: Vec<f64>,
    /// Current extreme points (one per objective), once known.
    #[serde(with = "crate::exact::opt_vecvec")]
    pub extremes: Option<Vec<Vec<f64>>>,
    /// Nadir estimate of the last survival.
    #[serde(with = "crate::exact::vec")]
    pub nadir: Vec<f64>,
}

impl HyperplaneNormalization {
    fn new(m: usize) -> Self {
        HyperplaneNormalization {
            ideal: vec![f64::INFINITY; m],
            worst: vec![f64::NEG_INFINITY; m],
            extremes: None,
            nadir: vec![f64::NAN; m],
        }
    }

    /// Update with the objective vectors `f` (row-major, `m` columns) whose first front is
    /// `nds`; sets `nadir`.
    pub(crate) fn update(&mut self, f: &[f64], m: usize, nds: &[usize]) {
        let n = f.len() / m;
        for i in 0..n {
            for j in 0..m {
                let v = f[i * m + j];
                self.ideal[j] = self.ideal[j].min(v);
                self.worst[j] = self.worst[j].max(v);
            }
        }
        // extreme points among the previous extremes and the first front
        let mut cand: Vec<&[f64]> = self.extremes.iter().flatten().map(Vec::as_slice).collect();
        cand.extend(nds.iter().map(|&i| &f[i * m..(i + 1) * m]));
        let extremes: Vec<Vec<f64>> = (0..m)
            .map(|ax| {
                let mut best = (f64::INFINITY, 0);
                for (k, p) in cand.iter().enumerate() {
                    let asf = (0..m)
                        .map(|j| {
                            let mut d = p[j] - self.ideal[j];
                            if d < 1e-3 {
                                d = 0.0;
                            }
                            if j == ax {
                                d
                            } else {
                                d * 1e6
                            }
                        })
                        .fold(f64::NEG_INFINITY, f64::max);
                    if asf < best.0 {
                        best = (asf, k);
                    }
                }
                cand[best.1].to_vec()
            })
            .collect();
        let mut worst_front = vec![f64::NEG_INFINITY; m];
        for &i in nds {
            for j in 0..m {
                worst_front[j] = worst_front[j].max(f[i * m + j]);
            }
        }
        let mut worst_pop = vec![f64::NEG_INFINITY; m];
        for i in 0..n {
            for j in 0..m {
                worst_pop[j] = worst_pop[j].max(f[i * m + j]);
            }
        }
        let shifted: Vec<Vec<f64>> = extremes
            .iter()
            .map(|e| e.iter().zip(&self.ideal).map(|(a, b)| a - b).collect())
            .collect();
        let mut nadir = match solve(shifted, vec![1.0; m]) {
            Some(b) if b.iter().all(|&v| 1.0 / v > 1e-6) => {
                let mut nad: Vec<f64> = (0..m).map(|j| self.ideal[j] + 1.0 / b[j]).collect();
                for j in 0..m {
                    if nad[j] > self.worst[j] {
                        nad[j] = self.worst[j];
                    }
                }
                nad
            }
            _ => worst_front,
        };
        for j in 0..m {
            if nadir[j] - self.ideal[j] <= 1e-6 {
                nadir[j] = worst_pop[j];
            }
        }
        self.extremes = Some(extremes);
        self.nadir = nadir;
    }
}

/// Associate each row of `f` (row-major, `m` columns) to its nearest reference direction
/// after normalising by `ideal` and `nadir`: returns `(niche, perpendicular distance)`.
pub fn associate(
    f: &[f64],
    m: usize,
    ref_dirs: &[Vec<f64>],
    ideal: &[f64],
    nadir: &[f64],
) -> (Vec<usize>, Vec<f64>) {
    let n = f.len() / m;
    let denom: Vec<f64> = (0..m)
        .map(|j| {
            let d = nadir[j] - ideal[j];
            if d == 0.0 {
                1e-12
            } else {
                d
            }
        })
        .collect();
    let norms2: Vec<f64> = ref_dirs
        .iter()
        .map(|w| w.iter().map(|v| v * v).sum())
        .collect();
    let mut niche = vec![0; n];
    let mut dist = vec![0.0; n];
    let mut p = vec![0.0; m];
    for i in 0..n {
        for j in 0..m {
            p[j] = (f[i * m + j] - ideal[j]) / denom[j];
        }
        let pp: f64 = p.iter().map(|v| v * v).sum();
        let mut best = (f64::INFINITY, 0);
        for (k, w) in ref_dirs.iter().enumerate() {
            let dot: f64 = p.iter().zip(w).map(|(a, b)| a * b).sum();
            // ‖p − (p·w/‖w‖²) w‖² = ‖p‖² − (p·w)²/‖w‖²
            let d2 = (pp - dot * dot / norms2[k]).max(0.0);
            if d2 < best.0 {
                best = (d2, k);
            }
        }
        niche[i] = best.1;
        dist[i] = best.0.sqrt();
    }
    (niche, dist)
}

/// Deb & Jain's niching (module docs, step 4): choose `n_remaining` of the candidates
/// (given by their `niche` and `dist`) with niche counts `count` from the members already
/// kept. Returns indices into the candidates, in the order chosen.
pub fn niching(
    rng: &mut Rng,
    n_remaining: usize,
    count: &mut [usize],
    niche: &[usize],
    dist: &[f64],
) -> Vec<usize> {
    let mut available = vec![true; niche.len()];
    let mut out = Vec::with_capacity(n_remaining);
    while out.len() < n_remaining {
        let n_select = n_remaining - out.len();
        let mut niches: Vec<usize> = (0..niche.len())
            .filter(|&i| available[i])
            .map(|i| niche[i])
            .collect();
        if niches.is_empty() {
            break;
        }
        niches.sort_unstable();
        niches.dedup();
        let min = niches.iter().map(|&k| count[k]).min().unwrap_or(0);
        let least: Vec<usize> = niches.into_iter().filter(|&k| count[k] == min).collect();
        let perm = permutation(rng, least.len());
        for &pi in perm.iter().take(n_select) {
            let k = least[pi];
            let mut members: Vec<usize> = (0..niche.len())
                .filter(|&i| available[i] && niche[i] == k)
                .collect();
            shuffle(rng, &mut members);
            let pick = if count[k] == 0 {
                let mut best = members[0];
                for &i in &members[1..] {
                    if dist[i] < dist[best] {
                        best = i;
                    }
                }
                best
            } else {
                members[0]
            };
            available[pick] = false;
            out.push(pick);
            count[k] += 1;
        }
    }
    out
}

/// Select `n` survivors of `merged` (module docs); sets `rank` (front index) and
/// `crowding` (the perpendicular distance to the member's reference direction).
pub(crate) fn survive(
    rng: &mut Rng,
    merged: Vec<Individual>,
    n: usize,
    m: usize,
    ref_dirs: &[Vec<f64>],
    norm: &mut Option<HyperplaneNormalization>,
) -> Vec<Individual> {
    feasibility_first(merged, n, |merged, feasible, flat, k| {
        let fronts = sort_flat(flat, m, feasible.len(), k);
        let hn = norm.get_or_insert_with(|| HyperplaneNormalization::new(m));
        hn.update(flat, m, &fronts[0]);
        // the ranked members S, in front order
        let s: Vec<usize> = fronts.iter().flatten().copied().collect();
        let s_flat: Vec<f64> = s
            .iter()
            .flat_map(|&i| flat[i * m..(i + 1) * m].iter().copied())
            .collect();
        let (niche, dist) = associate(&s_flat, m, ref_dirs, &hn.ideal, &hn.nadir);
        let mut pos = 0;
        for (r, front) in fronts.iter().enumerate() {
            for &i in front {
                let g = feasible[i];
                merged[g].rank = r;
                merged[g].crowding = dist[pos];
                pos += 1;
            }
        }
        if s.len() <= k {
            return (s.iter().map(|&i| feasible[i]).collect(), fronts.len());
        }
        let n_before = s.len() - fronts[fronts.len() - 1].len();
        let mut count = vec![0usize; ref_dirs.len()];
        for &c in &niche[..n_before] {
            count[c] += 1;
        }
        let mut chosen: Vec<usize> = s[..n_before].iter().map(|&i| feasible[i]).collect();
        let picks = niching(
            rng,
            k - n_before,
            &mut count,
            &niche[n_before..],
            &dist[n_before..],
        );
        chosen.extend(picks.into_iter().map(|p| feasible[s[n_before + p]]));
        (chosen, fronts.len())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn association_hand_made() {
        let dirs = vec![vec![1.0, 0.0], vec![0.5, 0.5], vec![0.0, 1.0]];
        // already normalised (ideal 0, nadir 1)
        let f = [0.9, 0.1, 0.4, 0.5, 0.0, 2.0, 0.3, 0.3];
        let (niche, dist) = associate(&f, 2, &dirs, &[0.0, 0.0], &[1.0, 1.0]);
        assert_eq!(niche, vec![0, 1, 2, 1]);
        assert!((dist[0] - 0.1).abs() < 1e-12);
        assert!((dist[1] - 0.1 / 2f64.sqrt()).abs() < 1e-12);
        assert!(dist[2].abs() < 1e-12 && dist[3].abs() < 1e-12);
        // normalisation by ideal/nadir: (2, 30) with ideal (1, 10), nadir (3, 50) -> (0.5, 0.5)
        let (niche, dist) = associate(&[2.0, 30.0], 2, &dirs, &[1.0, 10.0], &[3.0, 50.0]);
        assert_eq!(niche, vec![1]);
        assert!(dist[0].abs() < 1e-12);
    }

    #[test]
    fn niching_fills_empty_niches_with_nearest_first() {
        let mut rng = Rng::seed_from_u64(4);
        // candidates: two in niche 0 (dist 0.3, 0.1), one in niche 1, two in niche 2
        let niche = [0, 0, 1, 2, 2];
        let dist = [0.3, 0.1, 0.2, 0.05, 0.5];
        // niche 1 already has a member: the empty niches 0 and 2 are served first, by nearest
        let mut count = vec![0, 1, 0];
        let picks = niching(&mut rng, 2, &mut count, &niche, &dist);
        let mut sorted = picks.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, vec![1, 3]);
        assert_eq!(count, vec![1, 1, 1]);
        // all counts now 1: the next three come one per niche
        let mut count = vec![0, 1, 0];
        let picks = niching(&mut rng, 5, &mut count, &niche, &dist);
        assert_eq!(picks.len(), 5);
        assert_eq!(count, vec![2, 2, 2]);
        let mut first3: Vec<usize> = picks[..2].to_vec();
        first3.sort_unstable();
        assert_eq!(first3, vec![1, 3]);
        // third pick: niches 0, 1, 2 all at count 1 -> each gets one in this round
        let mut round: Vec<usize> = picks[2..].iter().map(|&p| niche[p]).collect();
        round.sort_unstable();
        assert_eq!(round, vec![0, 1, 2]);
    }

    #[test]
    fn normalisation_recovers_intercepts_of_a_linear_front() {
        // points on f1/2 + f2/4 + f3/8 = 1 (shifted by ideal 1): intercepts 2, 4, 8
        let mut f = Vec::new();
        for w in crate::refdirs::das_dennis(4, 3) {
            f.extend([1.0 + 2.0 * w[0], 1.0 + 4.0 * w[1], 1.0 + 8.0 * w[2]]);
        }
        let n = f.len() / 3;
        let mut hn = HyperplaneNormalization::new(3);
        hn.update(&f, 3, &(0..n).collect::<Vec<_>>());
        assert_eq!(hn.ideal, vec![1.0, 1.0, 1.0]);
        for (a, b) in hn.nadir.iter().zip([3.0, 5.0, 9.0]) {
            assert!((a - b).abs() < 1e-12, "{:?}", hn.nadir);
        }
        // a degenerate front (all on one point) falls back without panicking
        let mut hn = HyperplaneNormalization::new(2);
        hn.update(&[1.0, 1.0, 1.0, 1.0], 2, &[0, 1]);
        assert!(hn.nadir.iter().all(|v| v.is_finite()));
    }
}
