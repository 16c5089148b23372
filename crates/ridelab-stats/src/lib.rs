//! Statistics for robustness studies (`ridelab robustness`): a population of plants drawn
//! from parameter distributions, every controller run on the same plants, and the results
//! summarised and compared pairwise.
//!
//! - [`distribution`]: [`Distribution`] (uniform; normal with draws `≤ 0` drawn again, for
//!   positive parameters; plain normal, for parameters of either sign) and
//!   [`draw_sample`], the values of sample `i` from generator stream `i + 1` of the seed,
//!   so that any subset of samples can be drawn on its own.
//! - [`summary`]: [`Summary`] — count, mean, sample standard deviation, min, max and the
//!   quantiles p5, p50, p95 (Hyndman & Fan type 7) over the finite values.
//! - [`paired`]: [`paired_difference`] — the mean of `a[i] − b[i]` over common samples with
//!   a seeded percentile-bootstrap interval (reported) and a Student-t interval (check), and
//!   how often `a` is the better one.
//! - [`ks`]: the one-sample Kolmogorov–Smirnov test with its asymptotic p-value.
//! - [`special`]: `erfc`, `Φ`, `ln Γ`, the incomplete beta function, Student's t.
//!
//! # Generator streams
//!
//! All randomness comes from [`ridelab_model::random::Rng`] (xoshiro256\*\* seeded through
//! SplitMix64 by `(seed, stream)`). For one user seed the streams are
//!
//! | stream | use |
//! |---|---|
//! | `0` ([`NOISE_STREAM`]) | sensor noise of a simulation (`ridelab-sim`) |
//! | `i + 1`, `0 ≤ i ≤` [`MAX_SAMPLE_INDEX`] | parameters of uncertainty sample `i` ([`sample_stream`]) |
//! | `2⁶⁴ − 1` ([`BOOTSTRAP_STREAM`]) | bootstrap resampling ([`paired`]) |
//!
//! Values are `f64` in the units of the quantity they describe (SI throughout ridelab);
//! probabilities and quantile levels are fractions in `[0, 1]`.
//!
//! # Example
//!
//! ```
//! use ridelab_stats::{draw_sample, paired_difference, BootstrapOptions, Distribution, Summary};
//!
//! // sprung mass (kg) and suspension stiffness (N/m) of 200 plants, seed 7
//! let params = [Distribution::uniform(2.0, 3.2)?, Distribution::normal(900.0, 45.0)?];
//! let plants = (0..200)
//!     .map(|i| draw_sample(7, i, &params))
//!     .collect::<Result<Vec<_>, _>>()?;
//! // sample 57 alone (another shard, another thread) is the same plant
//! assert_eq!(draw_sample(7, 57, &params)?, plants[57]);
//!
//! // an indicator (m/s²) of two controllers on the same plants
//! let a: Vec<f64> = plants.iter().map(|p| 0.2 * p[1] / p[0] / 1000.0).collect();
//! let b: Vec<f64> = plants.iter().map(|p| 0.25 * p[1] / p[0] / 1000.0).collect();
//! let s = Summary::of(&a);
//! assert!(s.p5 <= s.p50 && s.p50 <= s.p95);
//! let d = paired_difference(&a, &b, &BootstrapOptions { seed: 7, ..Default::default() })?;
//! assert_eq!((d.a_better, d.n), (200, 200)); // a better on 200 of 200
//! assert!(d.bootstrap.high < 0.0 && d.t_interval.high < 0.0);
//! # Ok::<(), ridelab_stats::StatsError>(())
//! ```
#![warn(missing_docs)]

pub mod distribution;
pub mod ks;
pub mod paired;
pub mod special;
pub mod summary;

pub use distribution::{
    draw_sample, sample_stream, Distribution, BOOTSTRAP_STREAM, MAX_REDRAWS, MAX_SAMPLE_INDEX,
    NOISE_STREAM,
};
pub use ks::{kolmogorov_sf, ks_normal, ks_test, ks_uniform, KsTest};
pub use paired::{
    bootstrap_mean_interval, paired_difference, t_interval, BootstrapOptions, Interval,
    PairedDifference,
};
pub use summary::{quantile, quantile_sorted, Summary};

/// Why a statistic could not be computed or a distribution was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// A distribution parameter is NaN or infinite.
    #[error("`{name}` must be a finite number, got {value}")]
    NotFinite {
        /// The parameter (`low`, `high`, `mean`, `std`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A uniform distribution with `low ≥ high`.
    #[error("uniform distribution: `low` ({low}) must be < `high` ({high})")]
    EmptyRange {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// A normal distribution with `std < 0`.
    #[error("normal distribution: `std` ({0}) must be >= 0")]
    NegativeStd(f64),
    /// A test against a normal CDF with `std = 0` (not continuous).
    #[error("the normal CDF of a test needs std > 0")]
    ZeroStd,
    /// A normal distribution gave no value `> 0` in [`MAX_REDRAWS`] draws.
    #[error(
        "normal distribution (mean {mean}, std {std}): no draw > 0 in {tries} tries \
         (P(draw > 0) = {positive_mass:e}); the parameter must be positive"
    )]
    NoPositiveMass {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        std: f64,
        /// Draws made.
        tries: usize,
        /// The probability of a draw `> 0`, `Φ(mean/std)`.
        positive_mass: f64,
    },
    /// Drawing parameter `parameter` (0-based, in the order given) of a sample failed.
    #[error("sample {sample}, parameter {parameter} (0-based, in the order given)")]
    Draw {
        /// The sample index.
        sample: u64,
        /// The parameter's position in the list.
        parameter: usize,
        /// Why.
        #[source]
        source: Box<StatsError>,
    },
    /// A sample index beyond [`MAX_SAMPLE_INDEX`].
    #[error("sample index {0} is beyond the largest, {MAX_SAMPLE_INDEX}")]
    SampleIndex(u64),
    /// Paired statistics of slices of different lengths.
    #[error("paired differences need the same samples: {0} values against {1}")]
    LengthMismatch(usize, usize),
    /// A confidence level outside `(0, 1)`.
    #[error("the confidence level must be in (0, 1), got {0}")]
    Level(f64),
    /// A bootstrap with no resamples.
    #[error("the bootstrap needs at least one resample")]
    NoResamples,
    /// A statistic of no values.
    #[error("no values")]
    Empty,
    /// A non-finite value where only finite values are allowed.
    #[error("value {index} is not finite ({value})")]
    NonFiniteValue {
        /// Its position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A CDF gave a value outside `[0, 1]` (or NaN).
    #[error("the CDF is {value} at x = {x}, outside [0, 1]")]
    BadCdf {
        /// Where.
        x: f64,
        /// What it returned.
        value: f64,
    },
}
