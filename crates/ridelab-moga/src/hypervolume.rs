//! Exact hypervolume in any number of objectives.
//!
//! For a set `A ⊂ ℝᵐ` of minimised objective vectors and a reference point `r`,
//!
//! ```text
//! HV(A; r) = λ( ⋃_{a ∈ A, a < r} [a₁, r₁] × … × [aₘ, rₘ] )
//! ```
//!
//! the Lebesgue measure of the region dominated by `A` and bounded by `r`. Points with any
//! `aᵢ ≥ rᵢ` enclose nothing and are ignored; dominated and duplicate points are removed
//! first.
//!
//! # Algorithm
//!
//! The WFG algorithm (While, Bradstreet & Barone 2012, "A fast way of calculating exact
//! hypervolumes", IEEE TEVC 16(1)): `HV(A) = Σₖ exclhv(aₖ, {aₖ₊₁, …})`, with the exclusive
//! hypervolume `exclhv(p, S) = inclhv(p) − HV(nondom(limitset(S, p)))` and
//! `limitset(S, p) = { max(p, s) : s ∈ S }` (component-wise). Points are sorted by the last
//! objective, worst first, so every limit-set point shares `p`'s last coordinate and the
//! recursion drops one dimension (their §III-B):
//! `exclhv(p, S) = (rₘ − pₘ) · [inclhv₍ₘ₋₁₎(p) − HV₍ₘ₋₁₎(nondom(limitset(S, p)))]`.
//!
//! Base cases: `m = 2` by a sweep (`O(n log n)`), `m = 3` by a sweep over the third
//! objective maintaining the 2-D staircase (`O(n²)`, exact).
//!
//! Cost, measured in release mode on this project's 2-core machine (crate README): for
//! mutually non-dominated points, about 0.01 ms for 100 points in 2–3 objectives, 0.2 ms in
//! 4, 1.1 ms in 5 (3.8 ms for 200 points). It grows quickly beyond: NSGA-III's converged
//! DTLZ2 fronts take about 8 ms a generation in 6 objectives (128 points), 150 ms in 7
//! (212 points), 26 s for the first two generations of 100 points in 40.
//!
//! # Monte Carlo estimate
//!
//! [`hypervolume_estimate`] draws `N` points `z` uniformly in the box `B = [ℓ, r]`, `ℓ` the
//! component-wise minimum of the (valid) points, and counts those dominated by some point
//! of `A` (`aᵢ ≤ zᵢ` for all `i`): `HV ≈ λ(B) · count / N`. The sample comes from ChaCha8
//! seeded with a fixed `seed` (never the run's generator), so the estimate is a
//! deterministic function of `A`; its relative standard error is `√((1 − q)/(q N))` for
//! the dominated fraction `q` of `B` (below 1 % for `N = 20 000` once `q ≥ 1/3`). Cost
//! `O(N · |A| · m)` at worst, independent of the dimension otherwise.

/// Exact hypervolume of `points` with respect to `reference` (see the module docs).
/// Every point must have `reference.len()` coordinates; non-finite points are ignored.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let terms = HypervolumeTerms::new(points, reference);
    terms.total(&[terms.strided(0, 1)])
}

/// [`hypervolume`] as a sum of independent terms, so that several threads can share one
/// computation: WFG's top level `HV(A) = Σₖ exclhv(aₖ, {aₖ₊₁, …})` (module docs), one term
/// per point in four or more objectives (a single term in fewer, or for one point).
///
/// [`Self::total`] adds the terms in the order of `k`, whatever the split, so the value is
/// bit for bit that of [`hypervolume`] for any number of parts.
#[derive(Debug, Clone)]
pub struct HypervolumeTerms {
    /// The valid non-dominated points, row-major; sorted worst last objective first when
    /// there is more than one term.
    pts: Vec<f64>,
    n: usize,
    reference: Vec<f64>,
}

impl HypervolumeTerms {
    /// The terms of `hypervolume(points, reference)`: the valid points filtered to the
    /// non-dominated ones (and sorted by the last objective in four or more objectives).
    pub fn new(points: &[Vec<f64>], reference: &[f64]) -> Self {
        let d = reference.len();
        let mut pts = Vec::with_capacity(points.len() * d);
        for p in points {
            assert_eq!(p.len(), d, "point and reference point differ in dimension");
            if p.iter().zip(reference).all(|(a, r)| a.is_finite() && a < r) {
                pts.extend_from_slice(p);
            }
        }
        let mut terms = HypervolumeTerms {
            pts,
            n: 0,
            reference: reference.to_vec(),
        };
        if d == 0 {
            terms.pts.clear();
            return terms;
        }
        let mut lv = Level::default();
        terms.n = nondominated(&mut terms.pts, d, &mut lv);
        if terms.len() > 1 {
            // worst last objective first (see `hv_rec`)
            sort_rows(&mut terms.pts, terms.n, d, |p| -p[d - 1], &mut lv);
        }
        terms
    }

    /// The number of terms: the number of points in four or more objectives, else one
    /// (none without points).
    pub fn len(&self) -> usize {
        match (self.n, self.reference.len()) {
            (0, _) | (_, 0) => 0,
            (n, d) if n > 1 && d >= 4 => n,
            _ => 1,
        }
    }

    /// Whether there is no term (no valid point): the hypervolume is 0.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Terms `first`, `first + stride`, `first + 2·stride`, … (`stride ≥ 1`).
    pub fn strided(&self, first: usize, stride: usize) -> Vec<f64> {
        assert!(stride >= 1, "a stride of at least 1");
        if self.is_empty() {
            return vec![];
        }
        let d = self.reference.len();
        let mut scratch: Vec<Level> = (0..d).map(|_| Level::default()).collect();
        let (n, r) = (self.n, self.reference.as_slice());
        if self.len() == 1 {
            return if first == 0 {
                let mut pts = self.pts.clone();
                vec![hv_rec(&mut pts, n, d, r, &mut scratch[1..])]
            } else {
                vec![]
            };
        }
        // the terms of `hv_rec`'s top level (m ≥ 4)
        let mut ls = Vec::new();
        (first..self.len())
            .step_by(stride)
            .map(|k| exclusive_term(&self.pts, k, n, d, r, &mut ls, &mut scratch[1..]))
            .collect()
    }

    /// The hypervolume from `parts[j] = self.strided(j, parts.len())` for every `j`: the
    /// terms added in the order of `k`.
    pub fn total(&self, parts: &[Vec<f64>]) -> f64 {
        let s = parts.len();
        let mut total = 0.0;
        for k in 0..self.len() {
            total += parts[k % s][k / s];
        }
        total
    }
}

/// Monte Carlo estimate of [`hypervolume`] from `samples` points drawn in the box between
/// the points' component-wise minimum and `reference` (module docs), with a generator
/// seeded from `seed`. Deterministic; 0 when no point is finite and below the reference.
pub fn hypervolume_estimate(
    points: &[Vec<f64>],
    reference: &[f64],
    samples: usize,
    seed: u64,
) -> f64 {
    let d = reference.len();
    let mut valid: Vec<&[f64]> = points
        .iter()
        .map(|p| {
            assert_eq!(p.len(), d, "point and reference point differ in dimension");
            p.as_slice()
        })
        .filter(|p| p.iter().zip(reference).all(|(a, r)| a.is_finite() && a < r))
        .collect();
    if d == 0 || valid.is_empty() || samples == 0 {
        return 0.0;
    }
    // points with small coordinates dominate most of the box: try them first
    valid.sort_by(|a, b| {
        let (sa, sb): (f64, f64) = (a.iter().sum(), b.iter().sum());
        sa.total_cmp(&sb)
    });
    let mut lower = reference.to_vec();
    for p in &valid {
        for (l, v) in lower.iter_mut().zip(p.iter()) {
            *l = l.min(*v);
        }
    }
    let span: Vec<f64> = reference.iter().zip(&lower).map(|(r, l)| r - l).collect();
    let volume: f64 = span.iter().product();
    let mut rng = crate::rng::Rng::seed_from_u64(seed);
    let mut z = vec![0.0; d];
    let mut count = 0usize;
    for _ in 0..samples {
        for i in 0..d {
            z[i] = lower[i] + crate::rng::uniform(&mut rng) * span[i];
        }
        if valid
            .iter()
            .any(|p| p.iter().zip(&z).all(|(a, zi)| a <= zi))
        {
            count += 1;
        }
    }
    volume * count as f64 / samples as f64
}

/// Reusable buffers of one recursion depth.
#[derive(Default)]
struct Level {
    ls: Vec<f64>,
    keys: Vec<(u64, u32)>,
    tmp: Vec<f64>,
    stair: Vec<(f64, f64)>,
}

fn hv_rec(pts: &mut Vec<f64>, n: usize, d: usize, r: &[f64], scratch: &mut [Level]) -> f64 {
    match (n, d) {
        (0, _) => 0.0,
        (1, _) => inclhv(&pts[..d], r),
        (_, 1) => r[0] - pts.iter().copied().fold(f64::INFINITY, f64::min),
        (_, 2) => hv2(pts, n, r, &mut scratch[0]),
        (_, 3) => hv3(pts, n, r, &mut scratch[0]),
        _ => {
            // worst last objective first
            sort_rows(pts, n, d, |p| -p[d - 1], &mut scratch[0]);
            let mut total = 0.0;
            let mut ls = std::mem::take(&mut scratch[0].ls);
            for k in 0..n {
                total += exclusive_term(pts, k, n, d, r, &mut ls, scratch);
            }
            scratch[0].ls = ls;
            total
        }
    }
}

/// `(rₘ − pₘ) · [inclhv₍ₘ₋₁₎(p) − HV₍ₘ₋₁₎(nondom(limitset({pₖ₊₁, …}, p)))]` for `p = pₖ`
/// of `n` points sorted worst last objective first (module docs), `ls` a buffer and
/// `scratch` one level per remaining dimension.
fn exclusive_term(
    pts: &[f64],
    k: usize,
    n: usize,
    d: usize,
    r: &[f64],
    ls: &mut Vec<f64>,
    scratch: &mut [Level],
) -> f64 {
    let (here, deeper) = scratch.split_first_mut().expect("one level per dimension");
    let dm = d - 1;
    let rm = &r[..dm];
    let pk = &pts[k * d..(k + 1) * d];
    ls.clear();
    for j in (k + 1)..n {
        let pj = &pts[j * d..j * d + dm];
        ls.extend(pk[..dm].iter().zip(pj).map(|(a, b)| a.max(*b)));
    }
    let m = nondominated(ls, dm, here);
    let ex = inclhv(&pk[..dm], rm) - hv_rec(ls, m, dm, rm, deeper);
    (r[dm] - pk[dm]) * ex
}

#[inline]
fn inclhv(p: &[f64], r: &[f64]) -> f64 {
    p.iter().zip(r).map(|(a, b)| b - a).product()
}

/// Sort the `n` rows of a row-major matrix by increasing `key` (in `total_cmp`'s order,
/// ties by position).
fn sort_rows(pts: &mut Vec<f64>, n: usize, d: usize, key: impl Fn(&[f64]) -> f64, lv: &mut Level) {
    crate::dominance::sort_keyed(
        &mut lv.keys,
        (0..n).map(|i| (key(&pts[i * d..(i + 1) * d]), i as u32)),
    );
    lv.tmp.clear();
    for &(_, i) in &lv.keys {
        let i = i as usize;
        lv.tmp.extend_from_slice(&pts[i * d..(i + 1) * d]);
    }
    std::mem::swap(pts, &mut lv.tmp);
}

/// Keep the non-dominated, distinct rows (moved to the front, the rest truncated); returns
/// how many. Rows are ordered by their coordinate sum, which strictly increases along
/// dominance, so a row can only be dominated by (or equal to) an earlier kept one.
fn nondominated(pts: &mut Vec<f64>, d: usize, lv: &mut Level) -> usize {
    let n = pts.len() / d;
    if n <= 1 {
        return n;
    }
    sort_rows(pts, n, d, |p| p.iter().sum(), lv);
    // the row lengths of WFG's recursion for up to five objectives as constants, so
    // that the compiler compares a row's coordinates side by side
    let kept = match d {
        2 => keep_nondominated(pts, 2),
        3 => keep_nondominated(pts, 3),
        4 => keep_nondominated(pts, 4),
        _ => keep_nondominated(pts, d),
    };
    pts.truncate(kept * d);
    kept
}

/// [`nondominated`]'s filter of rows of length `d` sorted by coordinate sum: the rows
/// that no earlier kept one is at most in every coordinate, moved to the front; returns
/// how many.
#[inline(always)]
fn keep_nondominated(pts: &mut [f64], d: usize) -> usize {
    let n = pts.len() / d;
    let mut kept = 0;
    for i in 0..n {
        let (front, rest) = pts.split_at(i * d);
        let b = &rest[..d];
        let dominated = front[..kept * d].chunks_exact(d).any(|a| {
            // every coordinate, without a branch per coordinate (whether one is smaller
            // is as good as random: branches on it are mispredicted)
            a.iter().zip(b).fold(true, |all, (x, y)| all & (x <= y))
        });
        if !dominated {
            if kept != i {
                pts.copy_within(i * d..(i + 1) * d, kept * d);
            }
            kept += 1;
        }
    }
    kept
}

/// 2-D hypervolume of non-dominated points (sweep over the first objective).
fn hv2(pts: &mut Vec<f64>, n: usize, r: &[f64], lv: &mut Level) -> f64 {
    sort_rows(pts, n, 2, |p| p[0], lv);
    let mut area = 0.0;
    let mut y_prev = r[1];
    for i in 0..n {
        let (x, y) = (pts[2 * i], pts[2 * i + 1]);
        if y < y_prev {
            area += (r[0] - x) * (y_prev - y);
            y_prev = y;
        }
    }
    area
}

/// 3-D hypervolume: sweep the third objective upwards, keeping the 2-D staircase of the
/// points seen so far (sorted by `x` ascending, `y` strictly descending) and its area.
fn hv3(pts: &mut Vec<f64>, n: usize, r: &[f64], lv: &mut Level) -> f64 {
    sort_rows(pts, n, 3, |p| p[2], lv);
    let stair = &mut lv.stair;
    stair.clear();
    let mut volume = 0.0;
    let mut area = 0.0;
    for i in 0..n {
        let (x, y) = (pts[3 * i], pts[3 * i + 1]);
        // insert (x, y) unless dominated by the staircase
        let pos = stair.partition_point(|&(sx, _)| sx <= x);
        let dominated = pos > 0 && stair[pos - 1].1 <= y;
        if !dominated {
            // remove the points it dominates: from pos on, those with y >= this y
            let mut end = pos;
            while end < stair.len() && stair[end].1 >= y {
                end += 1;
            }
            // a point at pos-1 with equal x but larger y is dominated too
            let start = if pos > 0 && stair[pos - 1].0 == x {
                pos - 1
            } else {
                pos
            };
            stair.splice(start..end, std::iter::once((x, y)));
            area = 0.0;
            let mut y_prev = r[1];
            for &(sx, sy) in stair.iter() {
                area += (r[0] - sx) * (y_prev - sy);
                y_prev = sy;
            }
        }
        let z_next = if i + 1 < n {
            pts[3 * (i + 1) + 2]
        } else {
            r[2]
        };
        volume += area * (z_next - pts[3 * i + 2]);
    }
    volume
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{uniform, Rng};

    /// Inclusion–exclusion over all non-empty subsets (exact; for ≤ ~14 points).
    fn inclusion_exclusion(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let n = points.len();
        let mut total = 0.0;
        for mask in 1u32..(1 << n) {
            let mut corner = vec![f64::NEG_INFINITY; r.len()];
            for (i, p) in points.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    for (c, v) in corner.iter_mut().zip(p) {
                        *c = c.max(*v);
                    }
                }
            }
            let vol: f64 = corner
                .iter()
                .zip(r)
                .map(|(c, rv)| (rv - c).max(0.0))
                .product();
            total += if mask.count_ones() % 2 == 1 {
                vol
            } else {
                -vol
            };
        }
        total
    }

    /// Count the unit cells of the grid `{0..g}ᵈ` dominated by integer points (exact).
    fn grid_count(points: &[Vec<f64>], g: usize, d: usize) -> f64 {
        let cells = g.pow(d as u32);
        let mut count = 0usize;
        let mut c = vec![0.0; d];
        for idx in 0..cells {
            let mut k = idx;
            for v in c.iter_mut() {
                *v = (k % g) as f64;
                k /= g;
            }
            if points.iter().any(|p| p.iter().zip(&c).all(|(a, b)| a <= b)) {
                count += 1;
            }
        }
        count as f64
    }

    fn random_front(rng: &mut Rng, n: usize, d: usize) -> Vec<Vec<f64>> {
        // points near the simplex, so most are mutually non-dominated
        (0..n)
            .map(|_| {
                let mut p: Vec<f64> = (0..d).map(|_| uniform(rng) + 1e-3).collect();
                let s: f64 = p.iter().sum();
                let scale = 0.8 + 0.4 * uniform(rng);
                p.iter_mut().for_each(|v| *v *= scale / s);
                p
            })
            .collect()
    }

    #[test]
    fn against_inclusion_exclusion_2_to_6_objectives() {
        let mut rng = Rng::seed_from_u64(11);
        for d in 2..=6 {
            for trial in 0..20 {
                let n = 1 + trial % 12;
                let pts = if trial % 2 == 0 {
                    random_front(&mut rng, n, d)
                } else {
                    (0..n)
                        .map(|_| (0..d).map(|_| uniform(&mut rng)).collect())
                        .collect()
                };
                let r = vec![1.1; d];
                let exact = inclusion_exclusion(&pts, &r);
                let hv = hypervolume(&pts, &r);
                assert!(
                    (hv - exact).abs() <= 1e-12 * exact.max(1.0),
                    "d={d} n={n}: {hv} vs {exact}"
                );
            }
        }
    }

    /// The terms split over any number of parts add up to [`hypervolume`] bit for bit,
    /// and to the inclusion–exclusion value (exact) to rounding.
    #[test]
    fn terms_in_any_split_give_the_same_bits() {
        let mut rng = Rng::seed_from_u64(23);
        for d in 0..=6 {
            for n in [0, 1, 2, 5, 11] {
                let mut pts = random_front(&mut rng, n, d);
                // a dominated point, a duplicate and one beyond the reference
                if n > 1 {
                    pts.push(pts[0].iter().map(|v| v + 0.01).collect());
                    pts.push(pts[1].clone());
                    pts.push(vec![2.0; d]);
                }
                // every generated point below the reference (they are at most 1.2)
                let r = vec![1.3; d];
                let whole = hypervolume(&pts, &r);
                let terms = HypervolumeTerms::new(&pts, &r);
                assert_eq!(terms.is_empty(), n == 0 || d == 0, "d={d} n={n}");
                // one term per non-dominated point from four objectives on, else one
                match (n, d) {
                    (0, _) | (_, 0) => assert_eq!(terms.len(), 0),
                    (1, _) | (_, 1..=3) => assert_eq!(terms.len(), 1, "d={d} n={n}"),
                    _ => assert!((2..=n).contains(&terms.len()), "d={d} n={n}"),
                }
                for parts in [1, 2, 3, 7, 20] {
                    let split: Vec<Vec<f64>> =
                        (0..parts).map(|j| terms.strided(j, parts)).collect();
                    let hv = terms.total(&split);
                    assert_eq!(hv.to_bits(), whole.to_bits(), "d={d} n={n} parts={parts}");
                }
                if d > 0 && n > 0 {
                    let exact = inclusion_exclusion(&pts[..n], &r);
                    assert!(
                        (whole - exact).abs() <= 1e-12 * exact.max(1.0),
                        "d={d} n={n}"
                    );
                } else {
                    assert_eq!(whole, 0.0);
                }
            }
        }
    }

    #[test]
    fn against_grid_count_with_ties_and_many_points() {
        let mut rng = Rng::seed_from_u64(5);
        for (d, g, n) in [(2, 20, 60), (3, 9, 50), (4, 6, 40), (5, 5, 40)] {
            for _ in 0..5 {
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        (0..d)
                            .map(|_| crate::rng::below(&mut rng, g) as f64)
                            .collect()
                    })
                    .collect();
                let hv = hypervolume(&pts, &vec![g as f64; d]);
                assert_eq!(hv, grid_count(&pts, g, d), "d={d}");
            }
        }
    }

    #[test]
    fn estimate_agrees_with_the_exact_value_and_is_deterministic() {
        let mut rng = Rng::seed_from_u64(8);
        for d in [2, 3, 5, 7] {
            let pts = random_front(&mut rng, 60, d);
            let r = vec![1.1; d];
            let exact = hypervolume(&pts, &r);
            let est = hypervolume_estimate(&pts, &r, 20_000, 3);
            // 20 000 samples: a relative standard error of about 1 % or less here
            assert!(
                (est - exact).abs() <= 0.04 * exact,
                "d={d}: {est} vs {exact}"
            );
            assert_eq!(est, hypervolume_estimate(&pts, &r, 20_000, 3));
        }
        assert_eq!(
            hypervolume_estimate(&[vec![2.0, 0.0]], &[1.0, 1.0], 100, 1),
            0.0
        );
        assert_eq!(hypervolume_estimate(&[], &[1.0, 1.0], 100, 1), 0.0);
        // one point: the box is exactly its dominated region
        assert_eq!(
            hypervolume_estimate(&[vec![0.5, 0.25]], &[1.0, 1.0], 100, 1),
            0.375
        );
    }

    #[test]
    fn known_values() {
        // a single box
        assert_eq!(
            hypervolume(&[vec![0.0, 0.5, 0.25]], &[1.0, 1.0, 1.0]),
            0.375
        );
        // 2-D staircase on the line f1 + f2 = 1, points i/n: HV(r = 1,1) = (n−1)/(2n)
        let n = 10;
        let pts: Vec<Vec<f64>> = (0..=n)
            .map(|i| vec![i as f64 / n as f64, 1.0 - i as f64 / n as f64])
            .collect();
        assert!(
            (hypervolume(&pts, &[1.0, 1.0]) - (n as f64 - 1.0) / (2.0 * n as f64)).abs() < 1e-15
        );
        // points outside the reference box are ignored
        assert_eq!(
            hypervolume(&[vec![2.0, 0.0], vec![0.5, 0.5]], &[1.0, 1.0]),
            0.25
        );
        // the d points with one coordinate 0 and the others 1/2, r = 1: d boxes of volume
        // 2^−(d−1) whose every intersection is the cube [1/2, 1]^d, so by inclusion–exclusion
        // HV = d·2^−(d−1) + (1 − d)·2^−d = (d + 1)/2^d.
        for d in 2..=6 {
            let pts: Vec<Vec<f64>> = (0..d)
                .map(|i| (0..d).map(|j| if i == j { 0.0 } else { 0.5 }).collect())
                .collect();
            let closed = (d as f64 + 1.0) / 2f64.powi(d as i32);
            assert!(
                (hypervolume(&pts, &vec![1.0; d]) - closed).abs() < 1e-15,
                "d={d}"
            );
        }
    }

    #[test]
    fn linear_and_spherical_fronts_approach_analytic_values() {
        // Dense Das–Dennis samples of the simplex Σf = 1 (r = 1): HV → 1 − 1/m!
        // and of the unit sphere (r = 1): HV → 1 − π/6 for m = 3.
        let dirs = crate::refdirs::das_dennis(40, 3);
        let hv_lin = hypervolume(&dirs, &[1.0; 3]);
        assert!(
            hv_lin < 1.0 - 1.0 / 6.0 && hv_lin > 1.0 - 1.0 / 6.0 - 0.03,
            "{hv_lin}"
        );
        let sphere: Vec<Vec<f64>> = dirs
            .iter()
            .map(|w| {
                let n = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                w.iter().map(|v| v / n).collect()
            })
            .collect();
        let hv_sph = hypervolume(&sphere, &[1.0; 3]);
        let exact = 1.0 - std::f64::consts::PI / 6.0;
        assert!(hv_sph < exact && hv_sph > exact - 0.03, "{hv_sph}");
        let dirs5 = crate::refdirs::das_dennis(8, 5);
        let hv5 = hypervolume(&dirs5, &[1.0; 5]);
        assert!(
            hv5 < 1.0 - 1.0 / 120.0 && hv5 > 1.0 - 1.0 / 120.0 - 0.1,
            "{hv5}"
        );
    }
}
