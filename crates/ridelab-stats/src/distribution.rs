//! Distributions of uncertain plant parameters and the seeded draws of one sample.
//!
//! # Draws
//!
//! With `U ∈ [0, 1)` and `Z ~ N(0, 1)` the next uniform and standard normal of
//! [`Rng`] (`U = (x >> 11)·2⁻⁵³`, `Z` by Box–Muller; see `ridelab_model::random`):
//!
//! | distribution | one draw | raw values used |
//! |---|---|---|
//! | `Uniform { low, high }`, `low < high` | `X = low + (high − low)·U ∈ [low, high)` | one 64-bit output |
//! | `Normal { mean, std }`, `std ≥ 0` | `X = mean + std·Z`, drawn again while `X ≤ 0` | one normal per try |
//! | `NormalAnySign { mean, std }`, `std ≥ 0` | `X = mean + std·Z` | one normal |
//!
//! The normal is for physical parameters that must be positive (masses, stiffnesses):
//! a draw `≤ 0` is rejected and drawn again from the same generator (SPEC §11 of the
//! project), so the values follow the normal **truncated to `(0, ∞)`**, with CDF
//!
//! ```text
//! F(x) = (Φ((x − μ)/σ) − Φ(−μ/σ)) / Φ(μ/σ)   for x > 0,   F(x) = 0 for x ≤ 0,
//! ```
//!
//! ([`Distribution::cdf`]); its mean exceeds `μ` by `σ·φ(μ/σ)/Φ(μ/σ)` — negligible for
//! `μ ≥ 4σ` (≤ 1.4e-4·σ), 0.29·σ at `μ = σ`. One try is accepted with probability
//! `p = Φ(μ/σ)` ([`Distribution::acceptance_probability`]); after [`MAX_REDRAWS`] rejected
//! tries the draw fails with [`StatsError::NoPositiveMass`]. For `μ > 0` (`p > ½`) that has
//! probability `< 2⁻¹⁰⁰⁰`: it happens only to a distribution with essentially no positive
//! mass, e.g. `μ ≤ 0` with `σ = 0` (always), or `μ = −3σ` (`p = 1.3e-3`, 26 % of draws
//! fail) — which a caller may reject beforehand with `acceptance_probability`.
//! `std = 0` gives `X = mean` exactly (a zero-spread distribution reproduces the nominal
//! value bit for bit) and still consumes one normal per draw.
//! The uniform is not truncated: a `low ≤ 0` can give values `≤ 0`, for parameters
//! that may be zero or negative. `NormalAnySign` is the plain normal, for a parameter of
//! either sign (e.g. a disturbance amplitude), where drawing again would be wrong.
//!
//! # Samples
//!
//! Sample `i` of seed `s` uses its own generator, `Rng::new(s, i + 1)` ([`sample_stream`]),
//! and draws the parameters one after another in the order given ([`draw_sample`]). So the
//! values of sample `i` depend only on `(s, i)` and on the list of distributions: any
//! subset of samples, in any order, on any thread, gives the same values as the full run.
//! Changing, adding or reordering one distribution changes the values of those after it
//! (they share the generator); callers should keep a canonical parameter order.

use ridelab_model::random::Rng;

use crate::special::normal_cdf;
use crate::StatsError;

/// The stream of the sensor noise of a simulation (ridelab-sim's `Rng::new(seed, 0)`).
pub const NOISE_STREAM: u64 = 0;

/// The stream of the bootstrap resampling ([`crate::paired`]): the last one, `2⁶⁴ − 1`.
pub const BOOTSTRAP_STREAM: u64 = u64::MAX;

/// The largest sample index: sample `i` uses stream `i + 1`, and streams `0` and
/// `2⁶⁴ − 1` are taken ([`NOISE_STREAM`], [`BOOTSTRAP_STREAM`]).
pub const MAX_SAMPLE_INDEX: u64 = u64::MAX - 2;

/// The number of tries of a normal draw before it fails (see the module docs).
pub const MAX_REDRAWS: usize = 1000;

/// The generator stream of uncertainty sample `index`: `index + 1` (`None` beyond
/// [`MAX_SAMPLE_INDEX`]).
pub fn sample_stream(index: u64) -> Option<u64> {
    if index <= MAX_SAMPLE_INDEX {
        Some(index + 1)
    } else {
        None
    }
}

/// The distribution of one uncertain parameter, in the parameter's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on `[low, high)`, `low < high`, both finite.
    Uniform {
        /// Lower end (the parameter's unit).
        low: f64,
        /// Upper end (the parameter's unit).
        high: f64,
    },
    /// Normal `N(mean, std²)` truncated to `(0, ∞)` by drawing again (module docs);
    /// `mean` finite, `std ≥ 0` finite.
    Normal {
        /// Mean `μ` of the untruncated normal (the parameter's unit).
        mean: f64,
        /// Standard deviation `σ ≥ 0` of the untruncated normal (the parameter's unit).
        std: f64,
    },
    /// Normal `N(mean, std²)` without truncation, for a parameter of either sign;
    /// `mean` finite, `std ≥ 0` finite.
    NormalAnySign {
        /// Mean `μ` (the parameter's unit).
        mean: f64,
        /// Standard deviation `σ ≥ 0` (the parameter's unit).
        std: f64,
    },
}

fn finite(name: &'static str, value: f64) -> Result<f64, StatsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(StatsError::NotFinite { name, value })
    }
}

impl Distribution {
    /// A checked uniform distribution on `[low, high)`.
    pub fn uniform(low: f64, high: f64) -> Result<Self, StatsError> {
        let d = Self::Uniform { low, high };
        d.validate()?;
        Ok(d)
    }

    /// A checked normal distribution (truncated to `(0, ∞)` by drawing again).
    pub fn normal(mean: f64, std: f64) -> Result<Self, StatsError> {
        let d = Self::Normal { mean, std };
        d.validate()?;
        Ok(d)
    }

    /// A checked normal distribution of either sign (no truncation).
    pub fn normal_any_sign(mean: f64, std: f64) -> Result<Self, StatsError> {
        let d = Self::NormalAnySign { mean, std };
        d.validate()?;
        Ok(d)
    }

    /// Checks the parameters: `low < high`, both finite; `mean` finite, `std ≥ 0` finite.
    /// [`Self::draw`] checks too, so a distribution built from its public fields cannot
    /// draw nonsense.
    pub fn validate(&self) -> Result<(), StatsError> {
        match *self {
            Self::Uniform { low, high } => {
                finite("low", low)?;
                finite("high", high)?;
                if low < high {
                    Ok(())
                } else {
                    Err(StatsError::EmptyRange { low, high })
                }
            }
            Self::Normal { mean, std } | Self::NormalAnySign { mean, std } => {
                finite("mean", mean)?;
                finite("std", std)?;
                if std >= 0.0 {
                    Ok(())
                } else {
                    Err(StatsError::NegativeStd(std))
                }
            }
        }
    }

    /// The probability that one try is accepted: 1 for the uniform and `NormalAnySign`,
    /// `Φ(μ/σ)` for the normal (`1` or `0` for `σ = 0` as `μ > 0` or not). The expected
    /// number of tries of a draw is its inverse.
    pub fn acceptance_probability(&self) -> f64 {
        match *self {
            Self::Uniform { .. } | Self::NormalAnySign { .. } => 1.0,
            Self::Normal { mean, std } => {
                if std == 0.0 {
                    if mean > 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    normal_cdf(mean / std)
                }
            }
        }
    }

    /// One value (see the module docs for the formulas and the generator use).
    pub fn draw(&self, rng: &mut Rng) -> Result<f64, StatsError> {
        self.validate()?;
        match *self {
            Self::Uniform { low, high } => Ok(low + (high - low) * rng.uniform()),
            Self::NormalAnySign { mean, std } => Ok(mean + std * rng.normal()),
            Self::Normal { mean, std } => {
                for _ in 0..MAX_REDRAWS {
                    let x = mean + std * rng.normal();
                    if x > 0.0 {
                        return Ok(x);
                    }
                }
                Err(StatsError::NoPositiveMass {
                    mean,
                    std,
                    tries: MAX_REDRAWS,
                    positive_mass: self.acceptance_probability(),
                })
            }
        }
    }

    /// The CDF `P(X ≤ x)` of the values [`Self::draw`] gives: the uniform's
    /// `clamp((x − low)/(high − low), 0, 1)`, the normal's truncated to `(0, ∞)` (module
    /// docs), `NormalAnySign`'s `Φ((x − μ)/σ)` (a step at `μ` for `σ = 0`). NaN for a
    /// normal without positive mass (`acceptance_probability() = 0`) and for `x` NaN.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Self::Uniform { low, high } => ((x - low) / (high - low)).clamp(0.0, 1.0),
            Self::NormalAnySign { mean, std } => {
                if x.is_nan() {
                    f64::NAN
                } else if std == 0.0 {
                    if x >= mean {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    normal_cdf((x - mean) / std)
                }
            }
            Self::Normal { mean, std } => {
                let mass = self.acceptance_probability();
                if mass == 0.0 || x.is_nan() {
                    return f64::NAN;
                }
                if x <= 0.0 {
                    return 0.0;
                }
                if std == 0.0 {
                    return if x >= mean { 1.0 } else { 0.0 };
                }
                let z = (x - mean) / std;
                if z < 0.0 {
                    // (Φ(z) − Φ(−μ/σ)) / Φ(μ/σ): both terms small, no cancellation with 1
                    ((normal_cdf(z) - normal_cdf(-mean / std)) / mass).max(0.0)
                } else {
                    // 1 − Φ(−z)/Φ(μ/σ): the upper tail directly
                    (1.0 - normal_cdf(-z) / mass).clamp(0.0, 1.0)
                }
            }
        }
    }
}

/// The parameter values of uncertainty sample `index` for seed `seed`: generator
/// `Rng::new(seed, index + 1)`, the distributions drawn in the order given (module docs).
/// Fails if a distribution is invalid or a normal finds no positive value
/// ([`StatsError::Draw`] naming the sample and the parameter's position), or if `index`
/// is beyond [`MAX_SAMPLE_INDEX`].
pub fn draw_sample(seed: u64, index: u64, params: &[Distribution]) -> Result<Vec<f64>, StatsError> {
    let stream = sample_stream(index).ok_or(StatsError::SampleIndex(index))?;
    let wrap = |parameter: usize, e: StatsError| StatsError::Draw {
        sample: index,
        parameter,
        source: Box::new(e),
    };
    // validate all first, so that an invalid list fails the same way for every sample
    for (k, d) in params.iter().enumerate() {
        d.validate().map_err(|e| wrap(k, e))?;
    }
    let mut rng = Rng::new(seed, stream);
    params
        .iter()
        .enumerate()
        .map(|(k, d)| d.draw(&mut rng).map_err(|e| wrap(k, e)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ks::ks_test;

    fn params() -> Vec<Distribution> {
        vec![
            Distribution::uniform(2.0, 3.2).unwrap(),
            Distribution::normal(900.0, 45.0).unwrap(),
            Distribution::normal(0.005, 0.002).unwrap(),
            Distribution::uniform(-1.0, 1.0).unwrap(),
        ]
    }

    #[test]
    fn validation() {
        assert!(Distribution::uniform(1.0, 1.0).is_err());
        assert!(Distribution::uniform(2.0, 1.0).is_err());
        assert!(Distribution::uniform(f64::NAN, 1.0).is_err());
        assert!(Distribution::uniform(0.0, f64::INFINITY).is_err());
        assert!(Distribution::uniform(-1.0, 1.0).is_ok());
        assert!(Distribution::normal(1.0, -1e-9).is_err());
        assert!(Distribution::normal(f64::NAN, 1.0).is_err());
        assert!(Distribution::normal(1.0, f64::INFINITY).is_err());
        assert!(Distribution::normal(1.0, 0.0).is_ok());
        assert!(Distribution::normal_any_sign(-1.0, 0.0).is_ok());
        assert!(Distribution::normal_any_sign(0.0, -1.0).is_err());
        assert!(Distribution::normal_any_sign(f64::INFINITY, 1.0).is_err());
        // fields built by hand are checked when drawing
        let bad = Distribution::Uniform {
            low: 3.0,
            high: 1.0,
        };
        assert_eq!(
            bad.draw(&mut Rng::new(1, 1)),
            Err(StatsError::EmptyRange {
                low: 3.0,
                high: 1.0
            })
        );
    }

    #[test]
    fn values_in_range_and_positive() {
        let mut rng = Rng::new(3, 1);
        let u = Distribution::uniform(2.0, 3.2).unwrap();
        // mean 0.002, std 0.002: 16 % of tries are ≤ 0 and drawn again
        let n = Distribution::normal(0.002, 0.002).unwrap();
        for _ in 0..10_000 {
            let x = u.draw(&mut rng).unwrap();
            assert!((2.0..3.2).contains(&x));
            assert!(n.draw(&mut rng).unwrap() > 0.0);
        }
    }

    #[test]
    fn zero_spread_is_the_mean_exactly() {
        let d = Distribution::normal(2.45, 0.0).unwrap();
        let mut rng = Rng::new(9, 4);
        for _ in 0..100 {
            assert_eq!(d.draw(&mut rng).unwrap(), 2.45);
        }
    }

    #[test]
    fn no_positive_mass_is_an_error_naming_the_parameter() {
        let list = [
            Distribution::uniform(1.0, 2.0).unwrap(),
            Distribution::normal(-10.0, 1.0).unwrap(),
        ];
        let err = draw_sample(1, 7, &list).unwrap_err();
        match &err {
            StatsError::Draw {
                sample: 7,
                parameter: 1,
                source,
            } => assert!(matches!(
                **source,
                StatsError::NoPositiveMass {
                    tries: MAX_REDRAWS,
                    ..
                }
            )),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            err.to_string(),
            "sample 7, parameter 1 (0-based, in the order given)"
        );
        let zero = Distribution::normal(0.0, 0.0).unwrap();
        assert_eq!(zero.acceptance_probability(), 0.0);
        assert!(zero.draw(&mut Rng::new(1, 1)).is_err());
        // an invalid list fails before drawing, the same for every sample
        let bad = [Distribution::Normal {
            mean: 1.0,
            std: -1.0,
        }];
        assert!(matches!(
            draw_sample(1, 0, &bad),
            Err(StatsError::Draw { parameter: 0, .. })
        ));
    }

    #[test]
    fn sample_values_depend_only_on_seed_and_index() {
        let p = params();
        let full: Vec<Vec<f64>> = (0..200).map(|i| draw_sample(42, i, &p).unwrap()).collect();
        // any subset, in any order, gives the same values
        for &i in &[199_u64, 0, 57, 3, 120, 57] {
            assert_eq!(draw_sample(42, i, &p).unwrap(), full[i as usize]);
        }
        // different indices differ in every parameter
        for (i, si) in full.iter().enumerate() {
            for (j, sj) in full[..i].iter().enumerate() {
                for (k, (x, y)) in si.iter().zip(sj).enumerate() {
                    assert_ne!(x, y, "samples {i}, {j}, parameter {k}");
                }
            }
        }
        // and so do different seeds
        assert_ne!(draw_sample(43, 0, &p).unwrap()[0], full[0][0]);
        // the stream is index + 1: sample 0 is not the sensor noise's stream 0
        let mut noise = Rng::new(42, NOISE_STREAM);
        assert_ne!(p[0].draw(&mut noise).unwrap(), full[0][0]);
        let mut s0 = Rng::new(42, 1);
        assert_eq!(p[0].draw(&mut s0).unwrap(), full[0][0]);
    }

    #[test]
    fn the_last_indices() {
        let p = params();
        assert_eq!(sample_stream(0), Some(1));
        assert_eq!(sample_stream(MAX_SAMPLE_INDEX), Some(u64::MAX - 1));
        assert_eq!(sample_stream(MAX_SAMPLE_INDEX + 1), None);
        assert!(draw_sample(1, MAX_SAMPLE_INDEX, &p).is_ok());
        assert_eq!(
            draw_sample(1, u64::MAX, &p),
            Err(StatsError::SampleIndex(u64::MAX))
        );
    }

    #[test]
    fn one_parameter_across_samples_passes_ks() {
        // what `robustness` uses: the first value of 10 000 samples, each its own stream
        let p = params();
        let (mut m, mut k) = (Vec::new(), Vec::new());
        for i in 0..10_000 {
            let v = draw_sample(1, i, &p).unwrap();
            m.push(v[0]);
            k.push(v[1]);
        }
        let tm = ks_test(&m, |x| p[0].cdf(x)).unwrap();
        let tk = ks_test(&k, |x| p[1].cdf(x)).unwrap();
        assert!(tm.p_value > 0.01, "{tm:?}");
        assert!(tk.p_value > 0.01, "{tk:?}");
    }

    #[test]
    fn truncated_normal_draws_follow_the_truncated_cdf() {
        // mean = σ: 16 % of tries rejected; the draws follow F, not Φ
        let d = Distribution::normal(1.0, 1.0).unwrap();
        let mut rng = Rng::new(5, 77);
        let x: Vec<f64> = (0..10_000).map(|_| d.draw(&mut rng).unwrap()).collect();
        let t = ks_test(&x, |v| d.cdf(v)).unwrap();
        assert!(t.p_value > 0.01, "{t:?}");
        let plain = ks_test(&x, |v| normal_cdf(v - 1.0)).unwrap();
        assert!(plain.p_value < 1e-6, "{plain:?}");
    }

    #[test]
    fn any_sign_normal_is_not_truncated() {
        // mean −5, std 2: 0.6 % of the values are > 0, the rest negative, none drawn again
        let d = Distribution::normal_any_sign(-5.0, 2.0).unwrap();
        assert_eq!(d.acceptance_probability(), 1.0);
        let mut rng = Rng::new(8, 1);
        let mut twin = rng;
        let x: Vec<f64> = (0..10_000).map(|_| d.draw(&mut rng).unwrap()).collect();
        // one normal per draw: the same values as mean + std·Z by hand
        for &v in &x[..100] {
            assert_eq!(v, -5.0 + 2.0 * twin.normal());
        }
        assert!(x.iter().filter(|&&v| v < 0.0).count() > 9_900);
        let t = ks_test(&x, |v| d.cdf(v)).unwrap();
        assert!(t.p_value > 0.01, "{t:?}");
        assert!((d.cdf(-3.0) - normal_cdf(1.0)).abs() < 1e-15);
        let c = Distribution::normal_any_sign(-1.5, 0.0).unwrap();
        assert_eq!(c.draw(&mut rng).unwrap(), -1.5);
        assert_eq!((c.cdf(-1.6), c.cdf(-1.5)), (0.0, 1.0));
    }

    #[test]
    fn cdf_shapes() {
        let u = Distribution::uniform(2.0, 4.0).unwrap();
        assert_eq!(u.cdf(1.0), 0.0);
        assert_eq!(u.cdf(3.0), 0.5);
        assert_eq!(u.cdf(5.0), 1.0);
        let n = Distribution::normal(900.0, 45.0).unwrap();
        assert!((n.cdf(900.0) - 0.5).abs() < 1e-15);
        assert!((n.cdf(945.0) - normal_cdf(1.0)).abs() < 1e-15);
        assert_eq!(n.cdf(-1.0), 0.0);
        // truncated at 0 with μ = 0: the half-normal, F(x) = 2Φ(x/σ) − 1
        let h = Distribution::normal(0.0, 2.0).unwrap();
        assert!((h.cdf(2.0) - (2.0 * normal_cdf(1.0) - 1.0)).abs() < 1e-15);
        let c = Distribution::normal(3.0, 0.0).unwrap();
        assert_eq!((c.cdf(2.9), c.cdf(3.0)), (0.0, 1.0));
    }
}
