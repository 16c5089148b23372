//! The one-sample Kolmogorov–Smirnov test against a continuous CDF.
//!
//! # Statistic
//!
//! For values `x₁ … x_n` with order statistics `x_(1) ≤ … ≤ x_(n)` and a continuous CDF
//! `F`, the largest distance between the empirical CDF and `F`:
//!
//! ```text
//! D⁺ = max_i ( i/n − F(x_(i)) ),   D⁻ = max_i ( F(x_(i)) − (i − 1)/n ),   D_n = max(D⁺, D⁻).
//! ```
//!
//! # p-value
//!
//! Under the hypothesis that the `x_i` are independent draws from `F`, `√n·D_n` tends in
//! distribution to Kolmogorov's `K` (Kolmogorov, A. N. (1933), "Sulla determinazione
//! empirica di una legge di distribuzione", *Giornale dell'Istituto Italiano degli
//! Attuari* 4, 83–91; Smirnov, N. (1948), "Table for estimating the goodness of fit of
//! empirical distributions", *Ann. Math. Statist.* 19, 279–281). The reported p-value is
//! the **asymptotic** one, `p = Q_K(√n·D_n)` with the survival function
//!
//! ```text
//! Q_K(λ) = P(K > λ) = 2·Σ_{k≥1} (−1)^{k−1}·e^{−2k²λ²}                       (λ ≥ 1.18)
//!        = 1 − (√(2π)/λ)·Σ_{k≥1} e^{−(2k−1)²π²/(8λ²)}                        (λ < 1.18)
//! ```
//!
//! (the two series are equal, by Jacobi's theta transformation; each is summed where it
//! converges fast — at most 4 terms for 1e-16 — and the second avoids the first's slow
//! alternating convergence for small `λ`; Marsaglia, G., Tsang, W. W. & Wang, J. (2003),
//! "Evaluating Kolmogorov's distribution", *J. Stat. Softw.* 8(18)). Critical
//! values: `Q_K(1.2238) = 0.10`, `Q_K(1.3581) = 0.05`, `Q_K(1.6276) = 0.01`,
//! `Q_K(1.9495) = 0.001`.
//!
//! The asymptotic p-value is for large `n`: for finite `n`, `√n·D_n` is stochastically
//! smaller than `K` (Stephens' correction multiplies it by `1 + 0.12/√n + 0.11/n`), so the
//! test is slightly conservative — at `n = 10⁴` by a factor 1.0012 on `λ`. The exact
//! finite-`n` distribution is Marsaglia, Tsang & Wang's matrix algorithm, not implemented
//! here. The CDF must be fully specified (parameters estimated from the same data make
//! the test very conservative: that is Lilliefors' test, not this one).

use core::f64::consts::PI;

use crate::special::normal_cdf;
use crate::StatsError;

/// The result of a Kolmogorov–Smirnov test (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KsTest {
    /// Number of values `n`.
    pub n: usize,
    /// `D_n = max(D⁺, D⁻)`.
    pub statistic: f64,
    /// `D⁺ = max_i (i/n − F(x_(i)))`.
    pub d_plus: f64,
    /// `D⁻ = max_i (F(x_(i)) − (i − 1)/n)`.
    pub d_minus: f64,
    /// The asymptotic p-value `Q_K(√n·D_n)`.
    pub p_value: f64,
}

impl KsTest {
    /// Whether the hypothesis is rejected at level `alpha` (`p_value < alpha`).
    pub fn rejects(&self, alpha: f64) -> bool {
        self.p_value < alpha
    }
}

/// Kolmogorov's survival function `Q_K(λ) = P(K > λ)` (module docs); `1` for `λ ≤ 0`.
pub fn kolmogorov_sf(lambda: f64) -> f64 {
    if lambda.is_nan() {
        return f64::NAN;
    }
    if lambda <= 0.0 {
        return 1.0;
    }
    if lambda < 1.18 {
        let w = -PI * PI / (8.0 * lambda * lambda);
        let mut sum = 0.0;
        for k in 1..=20 {
            let m = (2 * k - 1) as f64;
            let term = (w * m * m).exp();
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        (1.0 - (2.0 * PI).sqrt() / lambda * sum).clamp(0.0, 1.0)
    } else {
        let w = -2.0 * lambda * lambda;
        let mut sum = 0.0;
        let mut sign = 1.0;
        for k in 1..=20 {
            let kf = k as f64;
            let term = (w * kf * kf).exp();
            sum += sign * term;
            sign = -sign;
            if term <= 1e-17 * sum {
                break;
            }
        }
        (2.0 * sum).clamp(0.0, 1.0)
    }
}

/// The one-sample Kolmogorov–Smirnov test of the values `x` (finite, at least one)
/// against the continuous CDF `cdf` (module docs). Fails on an empty slice, a non-finite
/// value, or a CDF value outside `[0, 1]`.
pub fn ks_test(x: &[f64], cdf: impl Fn(f64) -> f64) -> Result<KsTest, StatsError> {
    if x.is_empty() {
        return Err(StatsError::Empty);
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFiniteValue {
            index,
            value: x[index],
        });
    }
    let mut sorted = x.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let nf = n as f64;
    let (mut d_plus, mut d_minus) = (0.0_f64, 0.0_f64);
    for (i, &v) in sorted.iter().enumerate() {
        let f = cdf(v);
        if !(0.0..=1.0).contains(&f) {
            return Err(StatsError::BadCdf { x: v, value: f });
        }
        d_plus = d_plus.max((i + 1) as f64 / nf - f);
        d_minus = d_minus.max(f - i as f64 / nf);
    }
    let statistic = d_plus.max(d_minus);
    Ok(KsTest {
        n,
        statistic,
        d_plus,
        d_minus,
        p_value: kolmogorov_sf(nf.sqrt() * statistic),
    })
}

/// [`ks_test`] against the uniform distribution on `[low, high]`, `low < high` finite.
pub fn ks_uniform(x: &[f64], low: f64, high: f64) -> Result<KsTest, StatsError> {
    let d = crate::Distribution::uniform(low, high)?;
    ks_test(x, |v| d.cdf(v))
}

/// [`ks_test`] against the (untruncated) normal `N(mean, std²)`, `std > 0` finite. For
/// values from [`crate::Distribution::Normal`], whose draws `≤ 0` are drawn again, test
/// against `Distribution::cdf` instead unless `mean ≫ std`.
pub fn ks_normal(x: &[f64], mean: f64, std: f64) -> Result<KsTest, StatsError> {
    crate::Distribution::normal(mean, std)?;
    if std == 0.0 {
        return Err(StatsError::ZeroStd);
    }
    ks_test(x, |v| normal_cdf((v - mean) / std))
}

#[cfg(test)]
// reference values are written as their source printed them (beyond f64's 17 digits)
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use crate::Distribution;
    use ridelab_model::random::Rng;

    #[test]
    fn kolmogorov_sf_against_reference() {
        // mpmath, 40 digits, the alternating series summed to convergence
        let cases = [
            (0.2, 0.999_999_999_999_494_959_27),
            (0.5, 0.963_945_243_664_875_094_39),
            (0.8, 0.544_142_411_574_198_149),
            (1.0, 0.269_999_671_677_354_521_2),
            (1.18, 0.123_453_809_429_765_677_71),
            (1.5, 0.022_217_962_616_525_128_721),
            (2.5, 7.453_306_344_157_341_600_1e-6),
            (3.0, 3.045_995_948_942_525_687_2e-8),
        ];
        for (l, want) in cases {
            let got = kolmogorov_sf(l);
            assert!(
                ((got - want) / want).abs() < 1e-13,
                "Q({l}) = {got:e}, want {want:e}"
            );
        }
        assert_eq!(kolmogorov_sf(0.0), 1.0);
        assert_eq!(kolmogorov_sf(-1.0), 1.0);
        assert_eq!(kolmogorov_sf(0.05), 1.0);
        assert_eq!(kolmogorov_sf(40.0), 0.0);
        // the two branches meet at 1.18
        let below = kolmogorov_sf(1.18 - 1e-12);
        assert!((below - kolmogorov_sf(1.18)).abs() < 1e-12);
        // decreasing
        let mut last = 1.0;
        for i in 1..400 {
            let q = kolmogorov_sf(i as f64 * 0.01);
            assert!(q <= last, "at {}", i as f64 * 0.01);
            last = q;
        }
    }

    #[test]
    fn p_values_at_tabulated_critical_values() {
        // Smirnov (1948)'s table as usually printed: √n·D = 1.22, 1.36, 1.63 for 10 %, 5 %,
        // 1 %; to 4 digits 1.2238, 1.3581, 1.6276, 1.9495 (10, 5, 1, 0.1 %)
        let rounded = [(1.224, 0.10), (1.358, 0.05), (1.628, 0.01), (1.949, 0.001)];
        for (l, p) in rounded {
            // 3-decimal λ: p within 0.25 % of the level (Q' ≈ −0.4 at 1.36, so ±5e-4 in λ
            // moves p by ±2e-4 — at most 0.2 % of 0.10 … 0.001 with its smaller slope)
            let q = kolmogorov_sf(l);
            assert!((q / p - 1.0).abs() < 4e-3, "Q({l}) = {q}, level {p}");
        }
        // the critical values to 17 digits (mpmath findroot)
        let exact = [
            (1.223_847_870_217_082_4, 0.10),
            (1.358_098_639_322_550_6, 0.05),
            (1.480_206_857_424_922_7, 0.025),
            (1.627_623_611_518_950_3, 0.01),
            (1.949_474_603_504_375_3, 0.001),
        ];
        for (l, p) in exact {
            let q = kolmogorov_sf(l);
            assert!((q / p - 1.0).abs() < 1e-13, "Q({l}) = {q}, level {p}");
        }
    }

    #[test]
    fn statistic_by_hand() {
        // x = [0.1, 0.4, 0.7] against U(0, 1): D⁺ = max(1/3 − 0.1, 2/3 − 0.4, 1 − 0.7) = 0.3,
        // D⁻ = max(0.1, 0.4 − 1/3, 0.7 − 2/3) = 0.1
        let t = ks_uniform(&[0.7, 0.1, 0.4], 0.0, 1.0).unwrap();
        assert_eq!(t.n, 3);
        assert!((t.d_plus - 0.3).abs() < 1e-15);
        assert!((t.d_minus - 0.1).abs() < 1e-15);
        assert!((t.statistic - 0.3).abs() < 1e-15);
        assert_eq!(t.p_value, kolmogorov_sf(3.0_f64.sqrt() * t.statistic));
        // one value at the median: D = ½
        let one = ks_normal(&[5.0], 5.0, 2.0).unwrap();
        assert_eq!(one.statistic, 0.5);
    }

    #[test]
    fn refusals() {
        assert_eq!(ks_uniform(&[], 0.0, 1.0), Err(StatsError::Empty));
        assert!(matches!(
            ks_uniform(&[0.5, f64::NAN], 0.0, 1.0),
            Err(StatsError::NonFiniteValue { index: 1, .. })
        ));
        assert_eq!(
            ks_test(&[0.5], |_| 1.5),
            Err(StatsError::BadCdf { x: 0.5, value: 1.5 })
        );
        assert!(ks_test(&[0.5], |_| f64::NAN).is_err());
        assert!(ks_normal(&[0.5], 0.0, 0.0).is_err());
        assert!(ks_uniform(&[0.5], 1.0, 0.0).is_err());
    }

    /// Draws through `Distribution::draw` pass at the 1 % level (fixed seeds: a fixed
    /// outcome; a correct generator fails a given seed with probability 1 %).
    #[test]
    fn draws_pass_at_one_percent() {
        let n = 10_000;
        let u = Distribution::uniform(2.0, 3.2).unwrap();
        let mut g = Rng::new(1, 1);
        let x: Vec<f64> = (0..n).map(|_| u.draw(&mut g).unwrap()).collect();
        let t = ks_uniform(&x, 2.0, 3.2).unwrap();
        assert!(!t.rejects(0.01), "uniform: {t:?}");

        // mean 900, std 45: P(draw ≤ 0) = Φ(−20) = 2.8e-89, the truncation is invisible
        let d = Distribution::normal(900.0, 45.0).unwrap();
        let mut g = Rng::new(1, 2);
        let y: Vec<f64> = (0..n).map(|_| d.draw(&mut g).unwrap()).collect();
        let t = ks_normal(&y, 900.0, 45.0).unwrap();
        assert!(!t.rejects(0.01), "normal: {t:?}");
        let t2 = ks_test(&y, |v| d.cdf(v)).unwrap();
        assert!((t2.statistic - t.statistic).abs() < 1e-15);
    }

    #[test]
    fn wrong_cdfs_are_rejected() {
        let n = 10_000;
        let d = Distribution::normal(900.0, 45.0).unwrap();
        let mut g = Rng::new(1, 2);
        let y: Vec<f64> = (0..n).map(|_| d.draw(&mut g).unwrap()).collect();
        // shifted by 0.1σ: D ≈ φ(0)·0.1 = 0.04, √n·D ≈ 4, p ~ 1e-14
        let t = ks_normal(&y, 904.5, 45.0).unwrap();
        assert!(t.rejects(0.01) && t.p_value < 1e-8, "shifted: {t:?}");
        // 10 % too wide
        let t = ks_normal(&y, 900.0, 49.5).unwrap();
        assert!(t.rejects(0.01), "wide: {t:?}");
        // a uniform tested against a slightly wrong range (2 % too long)
        let u = Distribution::uniform(0.0, 1.0).unwrap();
        let mut g = Rng::new(1, 1);
        let x: Vec<f64> = (0..n).map(|_| u.draw(&mut g).unwrap()).collect();
        let t = ks_uniform(&x, 0.0, 1.02).unwrap();
        assert!(t.rejects(0.01), "range: {t:?}");
    }

    #[test]
    fn p_values_of_true_hypotheses_are_uniform() {
        // 400 tests of n = 2000 uniform draws: p-values ~ U(0, 1) asymptotically (at
        // n = 2000 Stephens' factor on λ is 1.003, so the conservatism is small), so their
        // own KS test against U(0, 1) should not reject at 1 %, and the count below 5 % is
        // ~ Binomial(400, ≤ 0.05): mean ≤ 20, std 4.4, bound 35 at 3.4 std
        let mut p = Vec::new();
        for rep in 0..400 {
            let mut g = Rng::new(99, rep);
            let x: Vec<f64> = (0..2000).map(|_| g.uniform()).collect();
            p.push(ks_uniform(&x, 0.0, 1.0).unwrap().p_value);
        }
        let below = p.iter().filter(|&&v| v < 0.05).count();
        assert!(below <= 35, "{below} of 400 below 5 %");
        let t = ks_uniform(&p, 0.0, 1.0).unwrap();
        assert!(!t.rejects(0.01), "{t:?}");
    }
}
