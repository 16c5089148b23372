//! Paired differences between two controllers run on the same samples.
//!
//! Controllers `a` and `b` are run on the same plants (common random numbers), so an
//! indicator gives pairs `(a_i, b_i)` and the differences `d_i = a_i − b_i`. Indicators
//! are costs (smaller is better): `d_i < 0` means `a` did better on sample `i`.
//!
//! # Definitions
//!
//! Pairs with a non-finite member (a diverged run) are left out and counted
//! ([`PairedDifference::excluded`]); `d₁ … d_n` are the rest, in sample order.
//!
//! - mean difference `d̄` and sample standard deviation `s_d` as in [`crate::summary`];
//! - **percentile bootstrap** (Efron, B. & Tibshirani, R. J. (1993), *An Introduction to
//!   the Bootstrap*, Chapman & Hall, ch. 13): `B` resamples (default 2000), resample `r`
//!   draws `n` indices `j_{r,1} … j_{r,n}` uniformly from `{1 … n}` with replacement and
//!   gives `d̄*_r = (1/n)·Σ_k d_{j_{r,k}}`; the `1 − α` interval is
//!   `[Q*(α/2), Q*(1 − α/2)]`, `Q*` the type-7 quantile ([`crate::summary`]) of
//!   `d̄*_1 … d̄*_B`. The indices come from [`Rng`]`::new(seed, `[`BOOTSTRAP_STREAM`]`)`
//!   (stream `2⁶⁴ − 1`, apart from the noise's stream 0 and the samples' `i + 1`), resample
//!   after resample, each index by Lemire's multiply-and-reject method (Lemire, D. (2019),
//!   "Fast random integer generation in an interval", *ACM TOMACS* 29(1), 3): with
//!   `m = x·n` (128-bit product of a 64-bit output `x`), the index is `⌊m / 2⁶⁴⌋` unless
//!   `m mod 2⁶⁴ < (2⁶⁴ − n) mod n`, when `x` is drawn again — exactly uniform. So the
//!   interval is a deterministic function of `(d, seed, B, α)`; the same seed and `n` give
//!   the same resamples for every indicator and every pair of controllers. With `B = 2000`
//!   an endpoint's Monte Carlo error is about `√(0.025·0.975/B)/φ(1.96) ≈ 0.06` standard
//!   errors of `d̄` (normal case); Efron & Tibshirani (ch. 19) ask for `B` ≈ 1000–2000 for
//!   percentile intervals. Cost: `B·n` generator calls (2·10⁷ for `n = 10⁴`).
//! - **Student-t interval**, a check: `d̄ ± t_{1−α/2, n−1}·s_d/√n`
//!   ([`crate::special::student_t_quantile`]).
//!
//! Both are NaN for `n < 2`. The **bootstrap is the one to report**: the indicators are far
//! from normal (bounded below, skewed, heavy-tailed: maxima, peak travels, near-divergent
//! runs), and the percentile interval follows the skewness of `d̄`'s distribution instead of
//! forcing a symmetric one, needs no variance formula and respects monotone
//! transformations; the t-interval is exact only for normal `d`. For the `n` of a robustness
//! run (hundreds to thousands) the two agree closely when `d` is well behaved, so a large
//! gap between them flags a heavy tail. (For small `n` the percentile interval is slightly
//! too narrow, by about `√((n−1)/n)·z/t`.)
//!
//! "`a` better on `k` of `n`": [`PairedDifference::a_better`] counts `d_i < 0`,
//! [`PairedDifference::b_better`] `d_i > 0`, [`PairedDifference::ties`] `d_i = 0`.

use ridelab_model::random::Rng;

use crate::distribution::BOOTSTRAP_STREAM;
use crate::special::student_t_quantile;
use crate::summary::{mean_std, quantile_sorted, shifted_mean};
use crate::StatsError;

/// A confidence interval `[low, high]` (the unit of the statistic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Interval {
    const NAN: Self = Self {
        low: f64::NAN,
        high: f64::NAN,
    };

    /// `high − low`.
    pub fn width(&self) -> f64 {
        self.high - self.low
    }

    /// `low ≤ x ≤ high`.
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// Settings of the bootstrap (and the level of both intervals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BootstrapOptions {
    /// Number of resamples `B` ≥ 1 (default 2000).
    pub resamples: usize,
    /// Confidence level `1 − α ∈ (0, 1)` (default 0.95).
    pub level: f64,
    /// Seed of the resampling generator (stream [`BOOTSTRAP_STREAM`]); default 1, the
    /// default `[uncertainty] seed` — pass the run's seed.
    pub seed: u64,
}

impl Default for BootstrapOptions {
    fn default() -> Self {
        Self {
            resamples: 2000,
            level: 0.95,
            seed: 1,
        }
    }
}

impl BootstrapOptions {
    fn validate(&self) -> Result<(), StatsError> {
        if self.resamples == 0 {
            return Err(StatsError::NoResamples);
        }
        check_level(self.level)
    }
}

fn check_level(level: f64) -> Result<(), StatsError> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(StatsError::Level(level))
    }
}

fn check_finite(d: &[f64]) -> Result<(), StatsError> {
    match d.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(StatsError::NonFiniteValue {
            index,
            value: d[index],
        }),
        None => Ok(()),
    }
}

/// The paired comparison of controllers `a` and `b` on one indicator (module docs), in the
/// indicator's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairedDifference {
    /// Pairs used: both values finite.
    pub n: usize,
    /// Pairs left out because a value is NaN or infinite.
    pub excluded: usize,
    /// Mean difference `d̄` of `a − b`.
    pub mean: f64,
    /// Sample standard deviation `s_d` of `a − b` (NaN for `n < 2`).
    pub std: f64,
    /// Confidence level `1 − α` of both intervals.
    pub level: f64,
    /// The percentile-bootstrap interval of the mean difference — the reported one.
    pub bootstrap: Interval,
    /// The Student-t interval of the mean difference — a check.
    pub t_interval: Interval,
    /// Samples with `a < b` (`a` better).
    pub a_better: usize,
    /// Samples with `a > b` (`b` better).
    pub b_better: usize,
    /// Samples with `a = b`.
    pub ties: usize,
}

impl PairedDifference {
    /// `a_better / n` (NaN for `n = 0`).
    pub fn fraction_a_better(&self) -> f64 {
        self.a_better as f64 / self.n as f64
    }
}

/// Compares `a[i]` with `b[i]`, the same indicator of two controllers on the same samples
/// (module docs). Fails on different lengths or invalid options.
pub fn paired_difference(
    a: &[f64],
    b: &[f64],
    options: &BootstrapOptions,
) -> Result<PairedDifference, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch(a.len(), b.len()));
    }
    options.validate()?;
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| x - y)
        .collect();
    // a − b of finite values may still overflow to ±∞: keep it, it is a real difference,
    // but it makes the moments infinite — as it should
    let n = d.len();
    let (mean, std) = mean_std(&d);
    let (bootstrap, t) = if n >= 2 && d.iter().all(|v| v.is_finite()) {
        (
            bootstrap_mean_interval(&d, options)?,
            t_interval(&d, options.level)?,
        )
    } else {
        (Interval::NAN, Interval::NAN)
    };
    Ok(PairedDifference {
        n,
        excluded: a.len() - n,
        mean,
        std,
        level: options.level,
        bootstrap,
        t_interval: t,
        a_better: d.iter().filter(|&&v| v < 0.0).count(),
        b_better: d.iter().filter(|&&v| v > 0.0).count(),
        ties: d.iter().filter(|&&v| v == 0.0).count(),
    })
}

/// A uniform index in `0..n`, `n ≥ 1` (Lemire 2019, exactly uniform; module docs).
fn uniform_index(rng: &mut Rng, n: usize) -> usize {
    let n = n as u64;
    let mut m = u128::from(rng.next_u64()) * u128::from(n);
    if (m as u64) < n {
        let threshold = n.wrapping_neg() % n;
        while (m as u64) < threshold {
            m = u128::from(rng.next_u64()) * u128::from(n);
        }
    }
    (m >> 64) as usize
}

/// The percentile-bootstrap interval of the mean of the finite values `d` (module docs);
/// NaN for fewer than 2 values. Fails on a non-finite value or invalid options.
pub fn bootstrap_mean_interval(
    d: &[f64],
    options: &BootstrapOptions,
) -> Result<Interval, StatsError> {
    options.validate()?;
    check_finite(d)?;
    let n = d.len();
    if n < 2 {
        return Ok(Interval::NAN);
    }
    let mut rng = Rng::new(options.seed, BOOTSTRAP_STREAM);
    let c = d[0];
    let mut means: Vec<f64> = (0..options.resamples)
        .map(|_| shifted_mean((0..n).map(|_| d[uniform_index(&mut rng, n)]), c, n))
        .collect();
    means.sort_by(f64::total_cmp);
    let alpha = 1.0 - options.level;
    Ok(Interval {
        low: quantile_sorted(&means, 0.5 * alpha),
        high: quantile_sorted(&means, 1.0 - 0.5 * alpha),
    })
}

/// The Student-t interval `d̄ ± t_{1−α/2, n−1}·s_d/√n` of the mean of the finite values `d`
/// at `level = 1 − α`; NaN for fewer than 2 values. Fails on a non-finite value or a
/// level outside `(0, 1)`.
pub fn t_interval(d: &[f64], level: f64) -> Result<Interval, StatsError> {
    check_level(level)?;
    check_finite(d)?;
    let n = d.len();
    if n < 2 {
        return Ok(Interval::NAN);
    }
    let (mean, std) = mean_std(d);
    let t = student_t_quantile(1.0 - 0.5 * (1.0 - level), (n - 1) as f64);
    let half = t * std / (n as f64).sqrt();
    Ok(Interval {
        low: mean - half,
        high: mean + half,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_difference_gives_a_zero_width_interval_at_it() {
        let b: Vec<f64> = (0..300).map(|i| 0.5 + 0.25 * i as f64).collect();
        let a: Vec<f64> = b.iter().map(|v| v - 0.125).collect();
        let p = paired_difference(&a, &b, &BootstrapOptions::default()).unwrap();
        assert_eq!(p.mean, -0.125);
        assert_eq!(p.std, 0.0);
        assert_eq!(
            p.bootstrap,
            Interval {
                low: -0.125,
                high: -0.125
            }
        );
        assert_eq!(p.t_interval.width(), 0.0);
        assert!(p.t_interval.contains(-0.125));
        assert_eq!((p.a_better, p.b_better, p.ties, p.n), (300, 0, 0, 300));
        assert_eq!(p.fraction_a_better(), 1.0);
        // a value that is not a binary fraction: the shifted mean is still exact
        let d = vec![0.1; 257];
        let i = bootstrap_mean_interval(&d, &BootstrapOptions::default()).unwrap();
        assert_eq!((i.low, i.high), (0.1, 0.1));
    }

    #[test]
    fn counts_and_exclusions() {
        let a = [1.0, 2.0, 3.0, f64::NAN, 5.0, 6.0];
        let b = [2.0, 2.0, 1.0, 0.0, f64::INFINITY, 7.0];
        let p = paired_difference(&a, &b, &BootstrapOptions::default()).unwrap();
        // d = [−1, 0, 2, −1]
        assert_eq!((p.n, p.excluded), (4, 2));
        assert_eq!((p.a_better, p.b_better, p.ties), (2, 1, 1));
        assert_eq!(p.mean, 0.0);
        assert_eq!(p.fraction_a_better(), 0.5);
        assert_eq!(
            paired_difference(&a, &b[..5], &BootstrapOptions::default()),
            Err(StatsError::LengthMismatch(6, 5))
        );
        // one pair: no interval
        let one = paired_difference(&[1.0], &[3.0], &BootstrapOptions::default()).unwrap();
        assert_eq!((one.n, one.mean, one.a_better), (1, -2.0, 1));
        assert!(one.bootstrap.low.is_nan() && one.t_interval.high.is_nan());
    }

    #[test]
    fn options_are_checked() {
        let d = [1.0, 2.0, 3.0];
        let bad = |resamples, level| BootstrapOptions {
            resamples,
            level,
            seed: 1,
        };
        assert_eq!(
            bootstrap_mean_interval(&d, &bad(0, 0.95)),
            Err(StatsError::NoResamples)
        );
        for level in [0.0, 1.0, -0.5, f64::NAN] {
            assert!(bootstrap_mean_interval(&d, &bad(10, level)).is_err());
            assert!(t_interval(&d, level).is_err());
        }
        assert!(matches!(
            t_interval(&[1.0, f64::NAN], 0.9),
            Err(StatsError::NonFiniteValue { index: 1, .. })
        ));
        assert!(matches!(
            bootstrap_mean_interval(&[f64::INFINITY, 1.0], &BootstrapOptions::default()),
            Err(StatsError::NonFiniteValue { index: 0, .. })
        ));
    }

    #[test]
    fn bootstrap_is_deterministic_for_a_seed() {
        let mut g = Rng::new(11, 2);
        let d: Vec<f64> = (0..500).map(|_| g.normal().powi(2)).collect();
        let o = BootstrapOptions::default();
        let first = bootstrap_mean_interval(&d, &o).unwrap();
        assert_eq!(first, bootstrap_mean_interval(&d, &o).unwrap());
        let other = bootstrap_mean_interval(&d, &BootstrapOptions { seed: 2, ..o }).unwrap();
        assert_ne!(first, other);
        // the t-interval of χ²₁ data is symmetric, the bootstrap's leans right (skewness 2√2)
        let t = t_interval(&d, 0.95).unwrap();
        let mean = mean_std(&d).0;
        assert!((t.high - mean - (mean - t.low)).abs() < 1e-12);
        assert!(
            first.high - mean > mean - first.low,
            "{first:?} around {mean}"
        );
        // both near each other at n = 500
        assert!((first.width() / t.width() - 1.0).abs() < 0.15);
    }

    #[test]
    fn uniform_index_is_in_range_and_covers_it() {
        let mut g = Rng::new(1, BOOTSTRAP_STREAM);
        let mut seen = [0usize; 7];
        for _ in 0..7000 {
            seen[uniform_index(&mut g, 7)] += 1;
        }
        // each count ~ Binomial(7000, 1/7): mean 1000, std 29; bounds at 5 std
        assert!(seen.iter().all(|&c| (855..=1145).contains(&c)), "{seen:?}");
        assert_eq!(uniform_index(&mut g, 1), 0);
    }

    /// 200 repetitions of n = 40 draws of N(3, 2²): the 95 % intervals must cover 3 in
    /// 176 … 198 of them (88 % … 99 %). For an exact 95 % interval the count is
    /// Binomial(200, 0.95) (mean 190, std 3.1), outside that range with probability
    /// 2.6e-5 + 4.0e-4 = 4.3e-4; the percentile bootstrap's true coverage at n = 40 is
    /// about 94 % (module docs), still well inside (outside with probability 5e-4).
    #[test]
    fn coverage_on_normal_data() {
        let (mu, sigma, n, reps) = (3.0, 2.0, 40, 200);
        let (mut boot, mut t) = (0, 0);
        for rep in 0..reps {
            let mut g = Rng::new(2024, rep);
            let d: Vec<f64> = (0..n).map(|_| mu + sigma * g.normal()).collect();
            let o = BootstrapOptions {
                seed: rep,
                ..BootstrapOptions::default()
            };
            boot += usize::from(bootstrap_mean_interval(&d, &o).unwrap().contains(mu));
            t += usize::from(t_interval(&d, 0.95).unwrap().contains(mu));
        }
        assert!(
            (176..=198).contains(&boot),
            "bootstrap covered {boot} of {reps}"
        );
        assert!((176..=198).contains(&t), "t covered {t} of {reps}");
    }

    #[test]
    fn t_interval_by_hand() {
        // d = [1, 2, 3, 4]: mean 2.5, s = √(5/3), t_{0.975,3} = 3.182446305283710
        let i = t_interval(&[1.0, 2.0, 3.0, 4.0], 0.95).unwrap();
        let half = 3.182_446_305_283_709_6 * (5.0_f64 / 3.0).sqrt() / 2.0;
        assert!((i.low - (2.5 - half)).abs() < 1e-12);
        assert!((i.high - (2.5 + half)).abs() < 1e-12);
    }
}
