//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002, "A fast and elitist multiobjective
//! genetic algorithm: NSGA-II", IEEE TEVC 6(2)).
//!
//! Each generation: binary tournaments pick parents, SBX and polynomial mutation make
//! `N` offspring ([`crate::operators`]); parents and offspring (`2N`) are merged and `N`
//! survive by **rank and crowding**:
//!
//! 1. feasible members are sorted into non-dominated fronts `F₁, F₂, …`
//!    ([`crate::dominance`]) and whole fronts are taken while they fit;
//! 2. from the first front that does not fit, the members with the largest crowding
//!    distance are taken (ties broken at random);
//! 3. if fewer than `N` members are feasible, the infeasible ones follow in increasing
//!    constraint violation (Deb's constraint-domination; equal violations keep their order).
//!
//! **Crowding distance** (Deb et al. 2002, §III-B, scaled as pymoo): within one front of
//! `n` members, with the members sorted by objective `j`, `f_j^min`, `f_j^max` the front's
//! range in `j`,
//!
//! ```text
//! d(i) = (1/m) Σⱼ (f_j[next(i)] − f_j[prev(i)]) / (f_j^max − f_j^min)
//! ```
//!
//! with `d = +∞` for each objective's two boundary members; an objective with zero range
//! contributes 0 (even at the boundary); a front of `n ≤ 2` is all `+∞`; a member whose
//! objective vector repeats an earlier member's gets 0 (pymoo's duplicate filter).
//!
//! **Tournament** (binary, each member entered twice per `N` draws via random
//! permutations, as pymoo): the lower violation wins if either is infeasible; else the
//! dominating one (pymoo's default; or the lower rank, [`Tournament::RankAndCrowding`]);
//! else the larger crowding distance; else a fair coin.
//!
//! **Controlled elitism** ([`Nsga2Survival::ControlledElitism`], the MATLAB `gamultiobj`
//! preset): like rank and crowding, but at most `⌈φ N⌉` survivors come from the first
//! front (`φ` = Pareto fraction, 0.35 in `gamultiobj`), chosen by crowding; the remaining
//! places go to the following fronts in order (Deb & Goel 2001, "Controlled elitist
//! non-dominated sorting genetic algorithms for better convergence", EMO), and only if
//! those run out does the first front fill them.

use crate::algorithm::Individual;
use crate::dominance::{compare, infeasible_groups, sort_flat, sort_keyed, Dominance};
use crate::rng::{shuffle, Rng};
use std::cmp::Ordering;

/// How NSGA-II chooses survivors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Nsga2Survival {
    /// Deb et al.'s rank and crowding (the default).
    RankAndCrowding,
    /// First front capped at `⌈pareto_fraction · N⌉` (see the module docs).
    ControlledElitism {
        /// Fraction `φ ∈ (0, 1]` of the population allowed on the first front.
        pareto_fraction: f64,
    },
}

/// Crowding distance of the members of one front, given as objective vectors.
pub fn crowding_distance(front: &[&[f64]]) -> Vec<f64> {
    let n = front.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = front[0].len();
    // duplicates (equal objective vectors) after their first occurrence get 0
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| lex(front[a], front[b]).then(a.cmp(&b)));
    let mut unique = Vec::with_capacity(n);
    for (k, &i) in order.iter().enumerate() {
        if k == 0 || front[order[k - 1]] != front[i] {
            unique.push(i);
        }
    }
    unique.sort_unstable();
    let u = unique.len();
    let mut cd = vec![0.0; n];
    if u <= 2 {
        for &i in &unique {
            cd[i] = f64::INFINITY;
        }
        return cd;
    }
    let mut idx: Vec<usize> = (0..u).collect();
    let mut before: Vec<usize> = Vec::with_capacity(u);
    let mut keyed: Vec<(u64, u32)> = Vec::with_capacity(u);
    let mut acc = vec![0.0; u];
    for j in 0..m {
        // a stable sort of `idx` by objective j (ties keep their order from the previous
        // objective's sort): by value, ties by position in `idx`
        sort_keyed(
            &mut keyed,
            idx.iter()
                .enumerate()
                .map(|(p, &a)| (front[unique[a]][j], p as u32)),
        );
        std::mem::swap(&mut idx, &mut before);
        idx.clear();
        idx.extend(keyed.iter().map(|&(_, p)| before[p as usize]));
        let lo = front[unique[idx[0]]][j];
        let hi = front[unique[idx[u - 1]]][j];
        let range = hi - lo;
        if range <= 0.0 {
            continue;
        }
        acc[idx[0]] = f64::INFINITY;
        acc[idx[u - 1]] = f64::INFINITY;
        for k in 1..u - 1 {
            let gap = front[unique[idx[k + 1]]][j] - front[unique[idx[k - 1]]][j];
            acc[idx[k]] += gap / range;
        }
    }
    for (k, &i) in unique.iter().enumerate() {
        cd[i] = acc[k] / m as f64;
    }
    cd
}

fn lex(a: &[f64], b: &[f64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            Ordering::Equal => continue,
            o => return o,
        }
    }
    Ordering::Equal
}

/// Indices of `front` by decreasing crowding, ties in random order.
fn by_crowding(rng: &mut Rng, front: &[usize], crowd: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..front.len()).collect();
    shuffle(rng, &mut order);
    order.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]));
    order.into_iter().map(|k| front[k]).collect()
}

/// The feasibility-first frame shared by NSGA-II and NSGA-III (Deb 2000): `choose` gets
/// the population, the indices of its feasible members, their objectives (row-major) and
/// `k = min(n, #feasible)`; it returns the `k` chosen (indices into the population) and the
/// number of fronts it ranked. Infeasible members then fill the remaining places by
/// increasing violation, and get ranks after the feasible fronts.
pub(crate) fn feasibility_first(
    mut merged: Vec<Individual>,
    n: usize,
    choose: impl FnOnce(&mut [Individual], &[usize], &[f64], usize) -> (Vec<usize>, usize),
) -> Vec<Individual> {
    let feasible: Vec<usize> = (0..merged.len())
        .filter(|&i| merged[i].violation <= 0.0)
        .collect();
    let cv: Vec<f64> = merged.iter().map(|i| i.violation).collect();
    let (mut chosen, n_fronts) = if feasible.is_empty() {
        (Vec::with_capacity(n), 0)
    } else {
        let flat: Vec<f64> = feasible
            .iter()
            .flat_map(|&i| merged[i].objectives.iter().copied())
            .collect();
        choose(&mut merged, &feasible, &flat, n.min(feasible.len()))
    };
    for (g, group) in infeasible_groups(&cv).into_iter().enumerate() {
        for i in group {
            merged[i].rank = n_fronts + g;
            merged[i].crowding = 0.0;
            if chosen.len() < n {
                chosen.push(i);
            }
        }
    }
    take_in_order(merged, &chosen)
}

/// Select `n` survivors of `merged` (module docs); sets `rank` and `crowding`.
pub(crate) fn survive(
    rng: &mut Rng,
    merged: Vec<Individual>,
    n: usize,
    n_obj: usize,
    survival: Nsga2Survival,
) -> Vec<Individual> {
    feasibility_first(merged, n, |merged, feasible, flat, k| {
        let stop = match survival {
            Nsga2Survival::RankAndCrowding => k,
            Nsga2Survival::ControlledElitism { .. } => usize::MAX,
        };
        let fronts: Vec<Vec<usize>> = sort_flat(flat, n_obj, feasible.len(), stop)
            .into_iter()
            .map(|f| f.into_iter().map(|j| feasible[j]).collect())
            .collect();
        let mut ordered_fronts = Vec::with_capacity(fronts.len());
        for (r, front) in fronts.iter().enumerate() {
            let objs: Vec<&[f64]> = front
                .iter()
                .map(|&i| merged[i].objectives.as_slice())
                .collect();
            let crowd = crowding_distance(&objs);
            for (&i, &c) in front.iter().zip(&crowd) {
                merged[i].rank = r;
                merged[i].crowding = c;
            }
            ordered_fronts.push(by_crowding(rng, front, &crowd));
        }
        let mut chosen = Vec::with_capacity(n);
        match survival {
            Nsga2Survival::RankAndCrowding => {
                for f in &ordered_fronts {
                    let take = (k - chosen.len()).min(f.len());
                    chosen.extend_from_slice(&f[..take]);
                    if chosen.len() == k {
                        break;
                    }
                }
            }
            Nsga2Survival::ControlledElitism { pareto_fraction } => {
                let cap = ((pareto_fraction * n as f64).ceil() as usize).clamp(1, k);
                let first = &ordered_fronts[0];
                let from_first = cap.min(first.len());
                chosen.extend_from_slice(&first[..from_first]);
                for f in &ordered_fronts[1..] {
                    let take = (k - chosen.len()).min(f.len());
                    chosen.extend_from_slice(&f[..take]);
                }
                let take = k - chosen.len();
                chosen.extend_from_slice(&first[from_first..from_first + take]);
            }
        }
        (chosen, fronts.len())
    })
}

/// Move the members at `chosen` out of `v`, in that order.
pub(crate) fn take_in_order(v: Vec<Individual>, chosen: &[usize]) -> Vec<Individual> {
    let mut slots: Vec<Option<Individual>> = v.into_iter().map(Some).collect();
    chosen
        .iter()
        .map(|&i| slots[i].take().expect("each member chosen once"))
        .collect()
}

/// How NSGA-II's binary tournament compares two feasible members (an infeasible one
/// always loses to a feasible one, and two infeasible ones compare by violation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Tournament {
    /// Pareto dominance, then crowding distance (pymoo's `comp_by_dom_and_crowding`, the
    /// default).
    DominanceAndCrowding,
    /// Rank, then crowding distance (Deb et al. 2002's crowded-comparison operator).
    RankAndCrowding,
}

/// NSGA-II binary tournament: `Some(true)` if `a` wins, `Some(false)` if `b`, `None` on a tie.
pub(crate) fn tournament(a: &Individual, b: &Individual, mode: Tournament) -> Option<bool> {
    if a.violation > 0.0 || b.violation > 0.0 {
        return match a.violation.total_cmp(&b.violation) {
            Ordering::Less => Some(true),
            Ordering::Greater => Some(false),
            Ordering::Equal => None,
        };
    }
    match mode {
        Tournament::RankAndCrowding if a.rank != b.rank => return Some(a.rank < b.rank),
        Tournament::DominanceAndCrowding => match compare(&a.objectives, &b.objectives) {
            Dominance::First => return Some(true),
            Dominance::Second => return Some(false),
            Dominance::Neither => {}
        },
        _ => {}
    }
    match a.crowding.total_cmp(&b.crowding) {
        Ordering::Greater => Some(true),
        Ordering::Less => Some(false),
        Ordering::Equal => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cd(f: &[Vec<f64>]) -> Vec<f64> {
        crowding_distance(&f.iter().map(Vec::as_slice).collect::<Vec<_>>())
    }

    /// Members equal in one objective keep, in its sort, the order of the previous
    /// objective's sort (one stable sort after the other), which decides who gets
    /// which gap: P2 before P1 in f2 because f1(P2) < f1(P1).
    #[test]
    fn crowding_ties_keep_the_previous_objective_order() {
        let f = vec![
            vec![0.0, 5.0],
            vec![2.0, 2.0],
            vec![1.0, 2.0],
            vec![3.0, 0.0],
            vec![4.0, 9.0],
        ];
        // f1 order P0 P2 P1 P3 P4 (range 4), f2 order P3 P2 P1 P0 P4 (range 9): P0 is
        // f1's lowest, P3 f2's lowest, P4 the highest in both
        let d = cd(&f);
        for boundary in [0, 3, 4] {
            assert_eq!(d[boundary], f64::INFINITY);
        }
        assert!((d[1] - ((3.0 - 1.0) / 4.0 + (5.0 - 2.0) / 9.0) / 2.0).abs() < 1e-15);
        assert!((d[2] - ((2.0 - 0.0) / 4.0 + (2.0 - 0.0) / 9.0) / 2.0).abs() < 1e-15);
    }

    #[test]
    fn crowding_hand_made() {
        // front on a line: f1 = 0, 1, 3, 6 ; f2 = 6, 3, 1, 0 ; ranges 6 and 6
        let f = vec![
            vec![0.0, 6.0],
            vec![1.0, 3.0],
            vec![3.0, 1.0],
            vec![6.0, 0.0],
        ];
        let d = cd(&f);
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[3], f64::INFINITY);
        // member 1: (3 − 0)/6 + (6 − 1)/6, halved
        assert!((d[1] - (3.0 / 6.0 + 5.0 / 6.0) / 2.0).abs() < 1e-15);
        // member 2: (6 − 1)/6 + (3 − 0)/6, halved
        assert!((d[2] - (5.0 / 6.0 + 3.0 / 6.0) / 2.0).abs() < 1e-15);
        // small fronts are all infinite
        assert_eq!(cd(&f[..2]), vec![f64::INFINITY; 2]);
        // duplicates get 0 after their first occurrence
        let g = vec![
            vec![0.0, 2.0],
            vec![1.0, 1.0],
            vec![1.0, 1.0],
            vec![2.0, 0.0],
        ];
        let d = cd(&g);
        assert_eq!(d[2], 0.0);
        assert!((d[1] - 1.0).abs() < 1e-15);
        // a zero-range objective contributes nothing, even at the boundary
        let h = vec![vec![0.0, 5.0], vec![1.0, 5.0], vec![3.0, 5.0]];
        let d = cd(&h);
        assert_eq!(d[0], f64::INFINITY);
        assert!((d[1] - 0.5).abs() < 1e-15); // ((3 − 0)/3 + 0)/2
    }

    fn ind(f: &[f64], cv: f64) -> Individual {
        Individual {
            x: vec![0.0],
            objectives: f.to_vec(),
            constraints: vec![],
            violation: cv,
            rank: 0,
            crowding: 0.0,
        }
    }

    #[test]
    fn survival_takes_fronts_then_crowding_then_least_violation() {
        let mut rng = Rng::seed_from_u64(1);
        let merged = vec![
            ind(&[3.0, 3.0], 0.0), // 0: front 2
            ind(&[0.0, 4.0], 0.0), // 1: front 1
            ind(&[4.0, 0.0], 0.0), // 2: front 1
            ind(&[1.0, 1.5], 0.0), // 3: front 1
            ind(&[1.5, 1.0], 0.0), // 4: front 1
            ind(&[0.0, 0.0], 2.0), // 5: infeasible
            ind(&[0.0, 0.0], 1.0), // 6: infeasible, less
            ind(&[5.0, 5.0], 0.0), // 7: front 3
        ];
        let s = survive(
            &mut rng,
            merged.clone(),
            6,
            2,
            Nsga2Survival::RankAndCrowding,
        );
        let objs: Vec<Vec<f64>> = s.iter().map(|i| i.objectives.clone()).collect();
        assert!(objs[..4].contains(&vec![0.0, 4.0]) && objs[..4].contains(&vec![1.0, 1.5]));
        assert_eq!(objs[4], vec![3.0, 3.0]);
        assert_eq!(objs[5], vec![5.0, 5.0]);
        assert_eq!(s[4].rank, 1);
        // with only 2 places, the two boundary members (crowding ∞) survive first
        let s = survive(
            &mut rng,
            merged.clone(),
            2,
            2,
            Nsga2Survival::RankAndCrowding,
        );
        let mut firsts: Vec<Vec<f64>> = s.iter().map(|i| i.objectives.clone()).collect();
        firsts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        assert_eq!(firsts, vec![vec![0.0, 4.0], vec![4.0, 0.0]]);
        // 7 places: all 6 feasible, then the least-violating infeasible
        let s = survive(
            &mut rng,
            merged.clone(),
            7,
            2,
            Nsga2Survival::RankAndCrowding,
        );
        assert_eq!(s[6].violation, 1.0);
        // 4 places: rank and crowding takes the whole first front, while controlled elitism
        // with φ = 0.35 takes ⌈1.4⌉ = 2 from it and one from each following front
        let s = survive(
            &mut rng,
            merged.clone(),
            4,
            2,
            Nsga2Survival::RankAndCrowding,
        );
        assert!(s.iter().all(|i| i.rank == 0));
        let s = survive(
            &mut rng,
            merged,
            4,
            2,
            Nsga2Survival::ControlledElitism {
                pareto_fraction: 0.35,
            },
        );
        let ranks: Vec<usize> = s.iter().map(|i| i.rank).collect();
        assert_eq!(ranks, vec![0, 0, 1, 2]);
    }

    #[test]
    fn tournament_rules() {
        let mut a = ind(&[0.0], 0.0);
        let mut b = ind(&[0.0], 0.5);
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), Some(true));
        a.violation = 1.0;
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), Some(false));
        b.violation = 1.0;
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), None);
        let (mut a, mut b) = (ind(&[0.0], 0.0), ind(&[0.0], 0.0));
        b.rank = 1;
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), Some(true));
        b.rank = 0;
        b.crowding = 2.0;
        a.crowding = f64::INFINITY;
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), Some(true));
        // by dominance, a non-dominating pair of different ranks goes to crowding
        let (mut a, mut b) = (ind(&[0.0, 1.0], 0.0), ind(&[1.0, 0.0], 0.0));
        b.rank = 1;
        b.crowding = 1.0;
        assert_eq!(
            tournament(&a, &b, Tournament::DominanceAndCrowding),
            Some(false)
        );
        assert_eq!(tournament(&a, &b, Tournament::RankAndCrowding), Some(true));
        a.objectives = vec![2.0, 2.0];
        assert_eq!(
            tournament(&a, &b, Tournament::DominanceAndCrowding),
            Some(false)
        );
    }
}
