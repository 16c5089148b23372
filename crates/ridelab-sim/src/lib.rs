//! The digital control loop of ridelab (docs/model.md §3, §5, §8–§10): a linear plant
//! integrated exactly between samples, a controller sampled at `Ts` with a zero-order
//! hold, every sample recorded.
//!
//! ```text
//! t_k = k·Ts,  k = 0 … n−1,  n = duration/Ts + 1
//! ū_k = path(C(sensors(S·x(t_k))))                (controller, held on [t_k, t_{k+1}))
//! x_{k+1} = Φ·x_k + Σ_m Γ_m·ū_{m,k} + w_k         (exact: see `discrete`, `excitation`)
//! ```
//!
//! - [`discrete`]: `Φ = e^{A·Ts}`, `Γ = ∫e^{As}ds·b` and the input-response matrices.
//! - [`excitation`]: the exogenous inputs (roads, disturbance), sampled and integrated
//!   once per scenario.
//! - [`mimo`]: the loop of a plant of any shape (`N` states, `M` commands, `P` measured
//!   signals, the output map `y = C·x + D·ū + F·w`), scalar and in SIMD lane banks.
//! - [`sensors`], [`chain`], [`augment`]: the sensors of `P` signals, the command path
//!   per command, the comfort filter's exact augmentation — shared by both loops.
//! - [`quarter_car`]: the quarter car's own loop ([`Simulator`]), its recorded signals
//!   ([`Trace`]) and indicators ([`Indicators`], ψ1–ψ5), its fitness-only tuning kernel
//!   and frequency response; re-exported here.
//! - [`indicators`], [`comfort`]: statistics of recorded signals (rms, mean magnitude
//!   deviations) and the ISO 2631-1 comfort indicators.
#![warn(missing_docs)]
// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

pub mod augment;
pub mod chain;
pub mod comfort;
pub mod discrete;
pub mod excitation;
pub mod indicators;
pub mod linalg;
pub mod mimo;
pub mod quarter_car;
pub mod sensors;
mod simd;

pub use augment::{FilterStage, LinearFilter};
pub use chain::{CommandPath, CommandPathError, SemiActive, SemiActiveError};
pub use excitation::{Excitation, ExcitationPlan, Input};
pub use quarter_car::indicators::{
    ExtraSums, Fitness, FitnessSums, IndicatorLanes, IndicatorRecorder, Indicators,
};
pub use quarter_car::{
    frequency, sensing, trace, CarSensing, EstimatorMatrices, FitnessBuffers, LaneRecorder,
    LaneSample, LoopConfig, Recorder, Sample, SensingError, Simulator, Spares, Trace, MAX_SIGNALS,
};
pub use sensors::{SensorError, Sensors, Velocity};

/// The most sample intervals a run may have, `duration/Ts ≤ 10⁷` (so at most 10⁷ + 1
/// samples: 10 s at 1 µs). A run of that many samples keeps about 16 B per sample (the
/// indicators' two-pass state) when streamed, `ridelab simulate` without `--plot`; a
/// [`Trace`] of it takes about 2 GB in memory, and `trace.csv` about 4 GB.
pub const MAX_SAMPLES: f64 = 1e7;

/// A state whose Euclidean norm exceeds this (in SI units of its components: m, m/s,
/// and N for an actuator state) means the loop diverged; so does a non-finite command.
pub const DIVERGENCE_LIMIT: f64 = 1e6;

/// Why a simulation could not be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// `Ts` is not a positive finite number.
    #[error("sample_time must be a finite number > 0 s, got {0}")]
    SampleTime(f64),
    /// `duration` is not a positive finite number.
    #[error("duration must be a finite number > 0 s, got {0}")]
    Duration(f64),
    /// `duration` is not a whole multiple of `Ts`.
    #[error("duration {duration} s is not a whole multiple of sample_time {sample_time} s (to a relative 1e-9)")]
    NotMultiple {
        /// Duration (s).
        duration: f64,
        /// Sample time (s).
        sample_time: f64,
    },
    /// A reference of the wrong length.
    #[error("the reference has {given} samples, the run {samples}")]
    Reference {
        /// Samples given.
        given: usize,
        /// Samples of the run.
        samples: usize,
    },
    /// The actuator's parameters are invalid.
    #[error("[actuator] {0}")]
    Actuator(String),
    /// The sensors' settings do not go together.
    #[error("[sensors] {0}")]
    Sensors(String),
    /// An excitation plan that does not fit the plant (its inputs are not the plant's).
    #[error("excitation plan: {0}")]
    Plan(String),
    /// A comfort filter that cannot be attached to the plant.
    #[error("comfort filter: {0}")]
    Comfort(String),
    /// Too many samples for memory.
    #[error("duration/sample_time is {0}; at most 1e7 sample intervals are allowed (a longer sample_time or a shorter duration)")]
    TooManySamples(f64),
}

/// The loop left the physical range: a state or the command became non-finite or
/// exceeded [`DIVERGENCE_LIMIT`].
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the simulation diverged at sample {sample} (t = {time} s)")]
pub struct Diverged {
    /// The first sample at which the state or the command was out of range.
    pub sample: usize,
    /// Its time (s).
    pub time: f64,
}

/// The number of samples `n = duration/Ts + 1`, checking that `duration` is a whole
/// multiple of `Ts` to a relative `1e-9`.
pub fn sample_count(duration: f64, sample_time: f64) -> Result<usize, SimError> {
    if !(sample_time.is_finite() && sample_time > 0.0) {
        return Err(SimError::SampleTime(sample_time));
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::Duration(duration));
    }
    let ratio = duration / sample_time;
    if ratio > MAX_SAMPLES {
        return Err(SimError::TooManySamples(ratio));
    }
    let steps = ratio.round();
    if (ratio - steps).abs() > 1e-9 * ratio.max(1.0) || steps < 1.0 {
        return Err(SimError::NotMultiple {
            duration,
            sample_time,
        });
    }
    Ok(steps as usize + 1)
}

/// Row `i` of the state step `x_{k+1} = Φ·x_k + Σ_j Γ_j·ū_{j,k} + w_k` for any
/// [`ridelab_control::Real`]: `phi` = `Φi·`, `gamma[j]` = `Γ_{j,i}`, `w` = `wi`, the state
/// `x` and the commands `u`.
#[inline(always)]
pub(crate) fn step_row<V: ridelab_control::Real, const N: usize, const M: usize>(
    phi: &[V; N],
    gamma: &[V; M],
    w: V,
    x: &[V; N],
    u: &[V; M],
) -> V {
    let mut s = phi[0].mul_add(x[0], w);
    for j in 1..N {
        s = phi[j].mul_add(x[j], s);
    }
    for j in 0..M {
        s = gamma[j].mul_add(u[j], s);
    }
    s
}

/// The control rate `u̇_k = (ū_k − ū_{k−1})/Ts`, `u̇_0 = 0` (N/s), for any [`Real`]
/// (`inv_ts` = `1/Ts`: a multiplication instead of a division, at most 1 ulp apart) —
/// the one formula of it.
#[inline(always)]
pub(crate) fn rate_of<V: ridelab_control::Real>(k: usize, u: V, u_prev: V, inv_ts: V) -> V {
    if k == 0 {
        V::splat(0.0)
    } else {
        (u - u_prev) * inv_ts
    }
}

/// `|x|² = fma(x_N−1, x_N−1, … fma(x1, x1, x0·x0))` for any [`ridelab_control::Real`]:
/// the one formula of the divergence test.
#[inline(always)]
pub(crate) fn norm2<V: ridelab_control::Real, const N: usize>(x: &[V; N]) -> V {
    let mut r2 = x[0] * x[0];
    for v in x.iter().skip(1) {
        r2 = v.mul_add(*v, r2);
    }
    r2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_count_accepts_multiples_only() {
        assert_eq!(sample_count(10.0, 1e-3), Ok(10_001));
        assert_eq!(sample_count(10.0, 2e-2), Ok(501));
        assert_eq!(sample_count(0.3, 0.1), Ok(4));
        assert_eq!(sample_count(10.0, 1e-6), Ok(10_000_001));
        assert!(matches!(
            sample_count(10.0, 3e-3),
            Err(SimError::NotMultiple { .. })
        ));
        assert!(matches!(
            sample_count(1.0, 0.0),
            Err(SimError::SampleTime(_))
        ));
        assert!(matches!(
            sample_count(1.0, f64::NAN),
            Err(SimError::SampleTime(_))
        ));
        assert!(matches!(
            sample_count(-1.0, 1e-3),
            Err(SimError::Duration(_))
        ));
        assert!(matches!(
            sample_count(10.1, 1e-6),
            Err(SimError::TooManySamples(_))
        ));
    }
}
