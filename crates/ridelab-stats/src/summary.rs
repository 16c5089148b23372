//! Summary statistics of one indicator over the samples.
//!
//! # Definitions
//!
//! Non-finite values (NaN, `±∞` — e.g. the indicators of a diverged run) are left out and
//! counted ([`Summary::non_finite`]); every statistic is over the `n` finite values
//! `x₁ … x_n`, and NaN when it is undefined (`n = 0`; the standard deviation for `n < 2`).
//!
//! - mean `x̄ = c + (1/n)·Σ(x_i − c)` with `c = x₁` (the shift makes a constant slice's
//!   mean exact and reduces rounding; mathematically `x̄ = (1/n)·Σx_i`);
//! - sample standard deviation `s = √(Σ(x_i − x̄)² / (n − 1))` (two passes);
//! - `min`, `max`;
//! - quantiles by **Hyndman & Fan's definition 7** (Hyndman, R. J. & Fan, Y. (1996), "Sample
//!   quantiles in statistical packages", *The American Statistician* 50(4), 361–365), the
//!   default of R's `quantile` and NumPy's `percentile` (`method = "linear"`): with the
//!   order statistics `x_(1) ≤ … ≤ x_(n)`,
//!
//!   ```text
//!   h = (n − 1)·p + 1,   Q(p) = x_(⌊h⌋) + (h − ⌊h⌋)·(x_(⌊h⌋+1) − x_(⌊h⌋)),   p ∈ [0, 1],
//!   ```
//!
//!   linear interpolation between the order statistics at positions `(k − 1)/(n − 1)`;
//!   `Q(0) = min`, `Q(1) = max`, and e.g. for `[1, 2, 3, 4]`: `Q(0.05) = 1.15`,
//!   `Q(0.5) = 2.5`, `Q(0.95) = 3.85`.

/// Count, moments, extremes and quantiles p5, p50, p95 of the finite values of a slice
/// (module docs), in the values' unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Number of finite values `n` the statistics are over.
    pub count: usize,
    /// Number of values left out for being NaN or infinite.
    pub non_finite: usize,
    /// Mean `x̄`.
    pub mean: f64,
    /// Sample standard deviation `s` (divisor `n − 1`; NaN for `n < 2`).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// 5 % quantile (type 7).
    pub p5: f64,
    /// Median (type 7).
    pub p50: f64,
    /// 95 % quantile (type 7).
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// The summary of the finite values of `x` (module docs).
    pub fn of(x: &[f64]) -> Self {
        let sorted = finite_sorted(x);
        let n = sorted.len();
        let non_finite = x.len() - n;
        if n == 0 {
            return Self {
                count: 0,
                non_finite,
                mean: f64::NAN,
                std: f64::NAN,
                min: f64::NAN,
                p5: f64::NAN,
                p50: f64::NAN,
                p95: f64::NAN,
                max: f64::NAN,
            };
        }
        // the moments over the values in their original order (the sum's rounding then
        // matches what a caller summing the slice in order would see)
        let finite: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
        let (mean, std) = mean_std(&finite);
        Self {
            count: n,
            non_finite,
            mean,
            std,
            min: sorted[0],
            p5: quantile_sorted(&sorted, 0.05),
            p50: quantile_sorted(&sorted, 0.5),
            p95: quantile_sorted(&sorted, 0.95),
            max: sorted[n - 1],
        }
    }
}

/// The finite values of `x`, ascending.
fn finite_sorted(x: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Mean (shifted by the first value) and sample standard deviation of finite values;
/// NaN for what is undefined.
pub(crate) fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = shifted_mean(x.iter().copied(), x[0], n);
    if n < 2 {
        return (mean, f64::NAN);
    }
    let ss: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1) as f64).sqrt())
}

/// `c + (1/n)·Σ(x_i − c)` over `n` values.
pub(crate) fn shifted_mean(x: impl Iterator<Item = f64>, c: f64, n: usize) -> f64 {
    let s: f64 = x.map(|v| v - c).sum();
    c + s / n as f64
}

/// The type-7 quantile `Q(p)` of values sorted ascending (module docs). NaN if `sorted` is
/// empty or `p ∉ [0, 1]`. The slice must be sorted and finite (checked in debug builds).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    debug_assert!(sorted.windows(2).all(|w| w[0] <= w[1]), "not sorted");
    let n = sorted.len();
    if n == 0 || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    // 0-based: h − 1 = (n − 1)·p
    let h = (n - 1) as f64 * p;
    let j = h.floor() as usize;
    if j + 1 >= n {
        return sorted[n - 1];
    }
    let g = h - j as f64;
    let (lo, hi) = (sorted[j], sorted[j + 1]);
    if g == 0.0 || lo == hi {
        lo
    } else {
        lo + g * (hi - lo)
    }
}

/// The type-7 quantile `Q(p)` of the finite values of `x` (any order); NaN if there are
/// none or `p ∉ [0, 1]`.
pub fn quantile(x: &[f64], p: f64) -> f64 {
    quantile_sorted(&finite_sorted(x), p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn one_to_four_by_hand() {
        // h − 1 = 3p: p5 → 0.15 → 1 + 0.15·1; p50 → 1.5 → 2.5; p95 → 2.85 → 3 + 0.85·1
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!((s.count, s.non_finite), (4, 0));
        assert!(close(s.p5, 1.15), "{}", s.p5);
        assert!(close(s.p50, 2.5));
        assert!(close(s.p95, 3.85), "{}", s.p95);
        assert_eq!((s.min, s.max), (1.0, 4.0));
        assert_eq!(s.mean, 2.5);
        // Σ(x − 2.5)² = 5, s = √(5/3)
        assert!(close(s.std, (5.0_f64 / 3.0).sqrt()));
    }

    #[test]
    fn eight_values_by_hand() {
        // [2,4,4,4,5,5,7,9]: mean 5, Σ(x − 5)² = 32, s = √(32/7);
        // h − 1 = 7p: p5 → 0.35 → 2 + 0.35·2 = 2.7; p50 → 3.5 → 4 + 0.5·1 = 4.5;
        // p95 → 6.65 → 7 + 0.65·2 = 8.3
        let s = Summary::of(&[5.0, 9.0, 2.0, 4.0, 4.0, 7.0, 4.0, 5.0]);
        assert_eq!(s.mean, 5.0);
        assert!(close(s.std, (32.0_f64 / 7.0).sqrt()));
        assert!(close(s.p5, 2.7), "{}", s.p5);
        assert!(close(s.p50, 4.5));
        assert!(close(s.p95, 8.3), "{}", s.p95);
    }

    #[test]
    fn one_to_ten_as_numpy() {
        // numpy.percentile(range(1, 11), [5, 50, 95]) = [1.45, 5.5, 9.55]
        let x: Vec<f64> = (1..=10).map(f64::from).collect();
        let s = Summary::of(&x);
        assert!(close(s.p5, 1.45) && close(s.p50, 5.5) && close(s.p95, 9.55));
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 10.0);
        // p = 1/9 lands on the second order statistic
        assert!(close(quantile(&x, 1.0 / 9.0), 2.0));
        assert!(quantile(&x, 1.5).is_nan());
        assert!(quantile(&x, -0.1).is_nan());
    }

    #[test]
    fn non_finite_values_are_left_out_and_counted() {
        let x = [
            f64::NAN,
            4.0,
            f64::INFINITY,
            1.0,
            2.0,
            f64::NEG_INFINITY,
            3.0,
        ];
        let s = Summary::of(&x);
        assert_eq!((s.count, s.non_finite), (4, 3));
        let clean = Summary::of(&[4.0, 1.0, 2.0, 3.0]);
        assert_eq!(Summary { non_finite: 0, ..s }, clean);
    }

    #[test]
    fn degenerate_slices() {
        let e = Summary::of(&[]);
        assert_eq!((e.count, e.non_finite), (0, 0));
        assert!(e.mean.is_nan() && e.std.is_nan() && e.p50.is_nan() && e.min.is_nan());
        let all_nan = Summary::of(&[f64::NAN, f64::NAN]);
        assert_eq!((all_nan.count, all_nan.non_finite), (0, 2));
        let one = Summary::of(&[7.5]);
        assert_eq!(
            (one.mean, one.min, one.p5, one.p50, one.p95, one.max),
            (7.5, 7.5, 7.5, 7.5, 7.5, 7.5)
        );
        assert!(one.std.is_nan());
        // a constant slice: exact mean, zero spread, every quantile the value
        let c = Summary::of(&[0.1; 1000]);
        assert_eq!((c.mean, c.std, c.p5, c.p95), (0.1, 0.0, 0.1, 0.1));
    }
}
