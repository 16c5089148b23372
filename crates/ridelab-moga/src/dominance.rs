//! Pareto dominance, Deb's constraint-domination and non-dominated sorting.
//!
//! For minimised objective vectors `a, b ∈ ℝᵐ`, `a` **dominates** `b` (`a ≺ b`) when
//! `aᵢ ≤ bᵢ` for all `i` and `aᵢ < bᵢ` for some `i`.
//!
//! **Constraint-domination** (Deb 2000, "An efficient constraint handling method for
//! genetic algorithms", CMAME 186; Deb et al. 2002, NSGA-II, §VI): with violations
//! `CV(a)`, `CV(b)` (see [`crate::problem`]), `a` constraint-dominates `b` when
//!
//! 1. `a` is feasible (`CV(a) = 0`) and `b` is not, or
//! 2. both are infeasible and `CV(a) < CV(b)`, or
//! 3. both are feasible and `a ≺ b`.
//!
//! [`constrained_dominates`] is the one place this rule is written; survival and
//! tournaments in the algorithms use it (or its front structure, below).
//!
//! **Non-dominated sorting** partitions a set into fronts `F₁, F₂, …`: `F₁` holds the
//! members no other member dominates, `F₂` those dominated only by members of `F₁`, etc.
//! [`non_dominated_sort`] is Deb et al.'s fast non-dominated sort (2002, §III-A), its
//! fronts peeled by domination counts; the dominance relation itself comes from sorting
//! each objective and intersecting bit sets (`O(m·N log N + m·N²/64)` word operations
//! instead of `O(m·N²)` comparisons; see `sort_flat`). Under constraint-domination the fronts are the feasible members' fronts
//! followed by the infeasible members grouped by equal `CV` in increasing `CV`
//! ([`constrained_non_dominated_sort`]). Within a front indices are increasing.

use std::cmp::Ordering;

/// `a ≺ b`: `a` is no worse in every objective and better in at least one.
#[inline]
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    compare(a, b) == Dominance::First
}

/// Outcome of comparing two objective vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dominance {
    /// The first dominates the second.
    First,
    /// The second dominates the first.
    Second,
    /// Neither dominates (or they are equal).
    Neither,
}

/// Compare two objective vectors by Pareto dominance in one pass.
#[inline]
pub fn compare(a: &[f64], b: &[f64]) -> Dominance {
    let (mut a_better, mut b_better) = (false, false);
    for (x, y) in a.iter().zip(b) {
        if x < y {
            a_better = true;
        } else if y < x {
            b_better = true;
        }
        if a_better && b_better {
            return Dominance::Neither;
        }
    }
    match (a_better, b_better) {
        (true, false) => Dominance::First,
        (false, true) => Dominance::Second,
        _ => Dominance::Neither,
    }
}

/// Deb's constraint-domination: does `(fa, cva)` constraint-dominate `(fb, cvb)`?
/// `cv` is the total violation (`0` = feasible).
#[inline]
pub fn constrained_dominates(fa: &[f64], cva: f64, fb: &[f64], cvb: f64) -> bool {
    constrained_compare(fa, cva, fb, cvb) == Dominance::First
}

/// Deb's constraint-domination as a three-way comparison.
#[inline]
pub fn constrained_compare(fa: &[f64], cva: f64, fb: &[f64], cvb: f64) -> Dominance {
    match (cva > 0.0, cvb > 0.0) {
        (false, false) => compare(fa, fb),
        (false, true) => Dominance::First,
        (true, false) => Dominance::Second,
        (true, true) => match cva.partial_cmp(&cvb) {
            Some(Ordering::Less) => Dominance::First,
            Some(Ordering::Greater) => Dominance::Second,
            _ => Dominance::Neither,
        },
    }
}

/// Fast non-dominated sort of `f` (each entry one objective vector, all the same length).
/// Returns the fronts, best first, each listing indices into `f` in increasing order.
pub fn non_dominated_sort(f: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let m = f.first().map_or(0, Vec::len);
    let flat: Vec<f64> = f.iter().flat_map(|v| v.iter().copied()).collect();
    sort_flat(&flat, m, f.len(), usize::MAX)
}

/// Non-dominated sort under constraint-domination: the feasible members' fronts, then the
/// infeasible members grouped by equal violation in increasing violation.
pub fn constrained_non_dominated_sort(f: &[Vec<f64>], cv: &[f64]) -> Vec<Vec<usize>> {
    let feasible: Vec<usize> = (0..f.len()).filter(|&i| cv[i] <= 0.0).collect();
    let m = f.first().map_or(0, Vec::len);
    let flat: Vec<f64> = feasible
        .iter()
        .flat_map(|&i| f[i].iter().copied())
        .collect();
    let mut fronts: Vec<Vec<usize>> = sort_flat(&flat, m, feasible.len(), usize::MAX)
        .into_iter()
        .map(|fr| fr.into_iter().map(|k| feasible[k]).collect())
        .collect();
    fronts.extend(infeasible_groups(cv));
    fronts
}

/// Infeasible indices sorted by violation (stable), grouped by equal violation.
pub(crate) fn infeasible_groups(cv: &[f64]) -> Vec<Vec<usize>> {
    let mut inf: Vec<usize> = (0..cv.len()).filter(|&i| cv[i] > 0.0).collect();
    inf.sort_by(|&a, &b| cv[a].total_cmp(&cv[b]));
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for i in inf {
        match groups.last_mut() {
            Some(g) if cv[g[0]] == cv[i] => g.push(i),
            _ => groups.push(vec![i]),
        }
    }
    groups
}

/// Fast non-dominated sort on a row-major `n × m` matrix, stopping once the fronts found
/// hold at least `n_stop` members (pass `usize::MAX` for all fronts).
///
/// The dominance relation comes from bit sets instead of `n²/2` pairwise comparisons:
/// with `Wₖ(i) = { j : fₖ(j) ≥ fₖ(i) }` (a suffix of the members sorted by objective
/// `k`) and `W(i) = ⋂ₖ Wₖ(i)`, `i ≺ j` exactly when `j ∈ W(i)` and `i ∉ W(j)` (no worse
/// everywhere, and not equal everywhere). A `NaN` compares equal to anything, as in
/// [`compare`] (it is in every `Wₖ`, and its own `Wₖ` is everything). Cost
/// `O(m·n log n + m·n²/64 + |≺|)`, against `O(m·n²)` comparisons.
pub(crate) fn sort_flat(f: &[f64], m: usize, n: usize, n_stop: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return Vec::new();
    }
    let words = n.div_ceil(64);
    let bit = |set: &[u64], j: usize| set[j / 64] >> (j % 64) & 1 == 1;
    // weakly[i·words..] = W(i), built objective by objective from every member
    let all: Vec<u64> = (0..words)
        .map(|w| match n - w * 64 {
            64.. => u64::MAX,
            r => (1 << r) - 1,
        })
        .collect();
    let mut weakly: Vec<u64> = (0..n).flat_map(|_| all.iter().copied()).collect();
    let mut suffix = vec![0u64; (n + 1) * words];
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut keyed: Vec<(u64, u32)> = Vec::with_capacity(n);
    for k in 0..m {
        let value = |j: usize| f[j * m + k];
        // equal values are found as runs below, so their order among themselves does
        // not matter
        sort_keyed(
            &mut keyed,
            (0..n)
                .filter(|&j| !value(j).is_nan())
                .map(|j| (value(j), j as u32)),
        );
        order.clear();
        order.extend(keyed.iter().map(|&(_, j)| j as usize));
        // suffix[p] = the members at sorted positions ≥ p, and those with a NaN
        let (sets, last) = suffix.split_at_mut(order.len() * words);
        last[..words].fill(0);
        for j in (0..n).filter(|&j| value(j).is_nan()) {
            last[j / 64] |= 1 << (j % 64);
        }
        for p in (0..order.len()).rev() {
            let (here, after) = sets[p * words..].split_at_mut(words);
            let after = if p + 1 < order.len() {
                &after[..words]
            } else {
                &last[..words]
            };
            here.copy_from_slice(after);
            here[order[p] / 64] |= 1 << (order[p] % 64);
        }
        // each member's Wₖ starts at the first of its run of equal values (−0 = +0)
        let mut start = 0;
        for p in 0..order.len() {
            if value(order[p]) != value(order[start]) {
                start = p;
            }
            let i = order[p];
            let w = &mut weakly[i * words..(i + 1) * words];
            for (a, b) in w
                .iter_mut()
                .zip(&suffix[start * words..(start + 1) * words])
            {
                *a &= b;
            }
        }
    }
    // i ≺ j: j ∈ W(i) and i ∉ W(j); the members i dominates are
    // dominated[starts[i]..starts[i + 1]] (one list for all, not one allocation each)
    let mut dominated: Vec<u32> = Vec::new();
    let mut starts: Vec<usize> = Vec::with_capacity(n + 1);
    let mut count = vec![0u32; n]; // number of members dominating i
    for i in 0..n {
        starts.push(dominated.len());
        let wi = &weakly[i * words..(i + 1) * words];
        for (w, &word) in wi.iter().enumerate() {
            let mut rest = word;
            while rest != 0 {
                let j = w * 64 + rest.trailing_zeros() as usize;
                rest &= rest - 1;
                if j != i && !bit(&weakly[j * words..(j + 1) * words], i) {
                    dominated.push(j as u32);
                    count[j] += 1;
                }
            }
        }
    }
    starts.push(dominated.len());
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
    let mut ranked = 0;
    while !current.is_empty() {
        ranked += current.len();
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominated[starts[i]..starts[i + 1]] {
                let j = j as usize;
                count[j] -= 1;
                if count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(std::mem::replace(&mut current, next));
        if ranked >= n_stop {
            break;
        }
    }
    fronts
}

/// `keyed` refilled with `(total_order_key(v), tag)` for every `(v, tag)` of `values`
/// and sorted: the tags in [`f64::total_cmp`]'s order of their values, ties by tag. The
/// engine's sorts by value go through it: integer pairs side by side compare much
/// faster than two strided `f64`s transformed at each comparison.
pub(crate) fn sort_keyed(keyed: &mut Vec<(u64, u32)>, values: impl Iterator<Item = (f64, u32)>) {
    keyed.clear();
    keyed.extend(values.map(|(v, tag)| (total_order_key(v), tag)));
    keyed.sort_unstable();
}

/// `x`'s place in [`f64::total_cmp`]'s order, as an unsigned integer.
#[inline]
pub(crate) fn total_order_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// Indices of the non-dominated members of `f` (the first front), in increasing order.
pub fn non_dominated(f: &[Vec<f64>]) -> Vec<usize> {
    (0..f.len())
        .filter(|&i| !(0..f.len()).any(|j| j != i && dominates(&f[j], &f[i])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The textbook O(N²)-per-front peel with any "dominates" relation.
    fn naive(n: usize, dom: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
        let mut left: Vec<usize> = (0..n).collect();
        let mut fronts = Vec::new();
        while !left.is_empty() {
            let front: Vec<usize> = left
                .iter()
                .copied()
                .filter(|&i| !left.iter().any(|&j| j != i && dom(j, i)))
                .collect();
            left.retain(|i| !front.contains(i));
            fronts.push(front);
        }
        fronts
    }

    /// Deb et al.'s fast non-dominated sort as published (2002, §III-A): every pair
    /// compared with [`dominates`], then fronts peeled by domination counts.
    fn deb(f: &[Vec<f64>]) -> Vec<Vec<usize>> {
        let n = f.len();
        let better: Vec<Vec<usize>> = (0..n)
            .map(|i| (0..n).filter(|&j| dominates(&f[i], &f[j])).collect())
            .collect();
        let mut count: Vec<usize> = (0..n)
            .map(|j| (0..n).filter(|&i| dominates(&f[i], &f[j])).count())
            .collect();
        let mut fronts = Vec::new();
        let mut current: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
        while !current.is_empty() {
            let mut next = Vec::new();
            for &i in &current {
                for &j in &better[i] {
                    count[j] -= 1;
                    if count[j] == 0 {
                        next.push(j);
                    }
                }
            }
            next.sort_unstable();
            fronts.push(std::mem::replace(&mut current, next));
        }
        fronts
    }

    fn points(max_n: usize, max_m: usize) -> impl Strategy<Value = Vec<Vec<f64>>> {
        (1..=max_m).prop_flat_map(move |m| {
            // small integer grid => many ties and duplicates, the hard cases
            prop::collection::vec(
                prop::collection::vec((0u8..6).prop_map(f64::from), m),
                0..max_n,
            )
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn fast_sort_equals_naive(f in points(60, 5)) {
            let fast = non_dominated_sort(&f);
            let slow = naive(f.len(), |a, b| dominates(&f[a], &f[b]));
            prop_assert_eq!(&fast, &slow);
            if let Some(first) = fast.first() {
                prop_assert_eq!(first, &non_dominated(&f));
            }
        }

        /// More than one 64-bit word of members, NaN (equal to anything) and −0 = +0.
        #[test]
        fn fast_sort_equals_naive_beyond_64_members_with_nan_and_signed_zeros(
            f in (1usize..=4).prop_flat_map(|m| prop::collection::vec(
                prop::collection::vec(
                    (0u8..8).prop_map(|v| match v {
                        0 => f64::NAN,
                        1 => -0.0,
                        2 => 0.0,
                        v => f64::from(v),
                    }),
                    m,
                ),
                60..150,
            ))
        ) {
            // with NaN, dominance is not transitive and may have cycles, which the
            // naive peel never gets past: compare with Deb's counting peel instead
            prop_assert_eq!(non_dominated_sort(&f), deb(&f));
        }

        #[test]
        fn constrained_sort_equals_naive(
            f in points(40, 4),
            cvs in prop::collection::vec(prop_oneof![Just(0.0), Just(0.0), Just(1.0), Just(2.5), Just(f64::INFINITY)], 40)
        ) {
            let cv = &cvs[..f.len()];
            let fast = constrained_non_dominated_sort(&f, cv);
            let slow = naive(f.len(), |a, b| constrained_dominates(&f[a], cv[a], &f[b], cv[b]));
            prop_assert_eq!(fast, slow);
        }

        #[test]
        fn early_stop_is_a_prefix(f in points(60, 3), stop in 1usize..60) {
            let m = f.first().map_or(0, Vec::len);
            let flat: Vec<f64> = f.iter().flatten().copied().collect();
            let all = sort_flat(&flat, m, f.len(), usize::MAX);
            let part = sort_flat(&flat, m, f.len(), stop);
            prop_assert_eq!(&all[..part.len()], &part[..]);
            let covered: usize = part.iter().map(Vec::len).sum();
            prop_assert!(covered >= stop.min(f.len()));
        }
    }

    /// The integer keys order every kind of value as `total_cmp` does, equal keys only
    /// for the same bits.
    #[test]
    fn total_order_keys_follow_total_cmp() {
        let values = [
            -f64::NAN,
            f64::NEG_INFINITY,
            -f64::MAX,
            -1.5,
            -f64::MIN_POSITIVE,
            -5e-324,
            -0.0,
            0.0,
            5e-324,
            f64::MIN_POSITIVE,
            1.0,
            1.0 + f64::EPSILON,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for a in values {
            for b in values {
                assert_eq!(
                    total_order_key(a).cmp(&total_order_key(b)),
                    a.total_cmp(&b),
                    "{a:?} against {b:?}"
                );
            }
        }
    }

    #[test]
    fn hand_made_fronts() {
        let f = vec![
            vec![1.0, 4.0],
            vec![2.0, 2.0],
            vec![4.0, 1.0],
            vec![3.0, 3.0],
            vec![2.0, 2.0],
            vec![5.0, 5.0],
        ];
        assert_eq!(
            non_dominated_sort(&f),
            vec![vec![0, 1, 2, 4], vec![3], vec![5]]
        );
        let cv = [0.0, 1.0, 0.0, 0.0, f64::INFINITY, 1.0];
        assert_eq!(
            constrained_non_dominated_sort(&f, &cv),
            vec![vec![0, 2, 3], vec![1, 5], vec![4]]
        );
    }

    #[test]
    fn constraint_domination_rules() {
        let (a, b) = ([1.0, 1.0], [2.0, 2.0]);
        assert!(constrained_dominates(&a, 0.0, &b, 0.0));
        assert!(!constrained_dominates(&b, 0.0, &a, 0.0));
        assert!(constrained_dominates(&b, 0.0, &a, 0.1)); // feasible beats infeasible
        assert!(constrained_dominates(&b, 0.1, &a, 0.2)); // smaller violation wins
        assert!(!constrained_dominates(&a, 0.2, &b, 0.2));
        assert!(constrained_dominates(&a, 5.0, &b, f64::INFINITY));
    }
}
