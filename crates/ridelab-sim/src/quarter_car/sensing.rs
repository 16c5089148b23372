//! A car's sensors and its state estimator in the quarter car's loop (docs/model.md §16).
//!
//! Instead of the state, the controller's sensors read `P ≤ 5` of the signals a car can
//! measure ([`CarSignal`]), each with the noise and quantisation of §9, and a steady-state
//! Kalman filter ([`Kalman`]) turns them into the estimate `x̂_k` of the road-relative
//! state `e = [ys − y0, ẏs, yus − y0, ẏus]` that the law reads in place of its
//! measurement:
//!
//! ```text
//! s_{i,k} = signal_i(x(t_k), F(t_k⁻), y0(t_k), ẏ0(t_k))        the true signals
//! m_{i,k} = Q_i(s_{i,k} + σ_i·n_{i,k})                          §9, per signal
//! x̂_k    = Kalman(m_k, ū_{k−1})                                 §16
//! c_k    = law(x̂_k)
//! ```
//!
//! The accelerations are read just before the sample instant, under the force of the
//! previous interval: `F(t_k⁻) = ū_{k−1} + d(t_k)` with the ideal actuator (`ū_{−1} = 0`),
//! `f_a(t_k) + d(t_k)` with the first-order one (§8). The filter is told the command the
//! plant received, `ū_k` after the limits, the delay and a semi-active damper's map.
//!
//! The noise: five standard normal draws per sample from stream 0 of the sensors' seed
//! (§9), the first `P` for the signals in their order, so that adding a signal at the end
//! leaves the others' noise alone.

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_control::{Kalman, ParamError};
use ridelab_model::{CarSignal, QuarterCar};

use crate::sensors::{SensorError, SensorLanes, Sensors, Velocity};

/// The most signals the sensors of a car read (every [`CarSignal`] once).
pub const MAX_SIGNALS: usize = CarSignal::ALL.len();

/// The sensors of a car and the estimator on them (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarSensing {
    /// The signals read, the first `count` entries.
    signals: [CarSignal; MAX_SIGNALS],
    count: usize,
    /// Noise and quantisation per signal (zero beyond `count`).
    sensors: Sensors<MAX_SIGNALS>,
    /// The filter, its signals beyond `count` with zero rows of `C`, `D` and columns of
    /// the gain: they read 0, predict 0 and move nothing.
    estimator: Kalman<4, MAX_SIGNALS>,
}

/// Why a car's sensors or its estimator were rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensingError {
    /// No signal, or more than [`MAX_SIGNALS`], or one twice.
    #[error("the sensors read 1 to {MAX_SIGNALS} different signals, got {0:?}")]
    Signals(Vec<CarSignal>),
    /// An array's length is not the number of signals.
    #[error("{what} has {given} entries for {signals} signals")]
    Length {
        /// `noise`, `quantization`, `C`, `D` or the gain.
        what: &'static str,
        /// Its length.
        given: usize,
        /// The number of signals.
        signals: usize,
    },
    /// A noise level or a quantisation step.
    #[error(transparent)]
    Sensors(#[from] SensorError),
    /// The filter's matrices.
    #[error("the estimator: {0}")]
    Estimator(ParamError),
}

/// The filter's matrices for `P` signals: `Φ`, `Γ`, the rows of `C` and the entries of
/// `D` per signal, and the gain's column per signal (`L = [l_1 … l_P]`, 4×P) —
/// `ridelab_design::steady_state_kalman`'s design.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatorMatrices {
    /// `Φ` (row-major).
    pub phi: [[f64; 4]; 4],
    /// `Γ` (per N).
    pub gamma: [f64; 4],
    /// Row `j` of `C`: signal `j` per state.
    pub c: Vec<[f64; 4]>,
    /// `D_j`: signal `j` per N of the previous command.
    pub d: Vec<f64>,
    /// Column `j` of the gain: the states per unit of signal `j`'s innovation.
    pub gain: Vec<[f64; 4]>,
}

impl CarSensing {
    /// The sensors reading `signals` with noise standard deviations `noise` and
    /// quantisation steps `quantization` (one per signal, the signal's unit, ≥ 0), the
    /// noise drawn with `seed`, and the estimator `estimator` designed for them.
    pub fn new(
        signals: &[CarSignal],
        noise: &[f64],
        quantization: &[f64],
        seed: u64,
        estimator: &EstimatorMatrices,
    ) -> Result<Self, SensingError> {
        let p = signals.len();
        let twice = signals
            .iter()
            .enumerate()
            .any(|(i, s)| signals[..i].contains(s));
        if p == 0 || p > MAX_SIGNALS || twice {
            return Err(SensingError::Signals(signals.to_vec()));
        }
        let lengths = [
            ("noise", noise.len()),
            ("quantization", quantization.len()),
            ("the estimator's C", estimator.c.len()),
            ("the estimator's D", estimator.d.len()),
            ("the estimator's gain", estimator.gain.len()),
        ];
        if let Some((what, given)) = lengths.into_iter().find(|(_, n)| *n != p) {
            return Err(SensingError::Length {
                what,
                given,
                signals: p,
            });
        }
        let padded = |v: &[f64]| core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0));
        let sensors = Sensors::new(
            padded(noise),
            padded(quantization),
            Velocity::Measured,
            seed,
        )?;
        let c = core::array::from_fn(|j| estimator.c.get(j).copied().unwrap_or([0.0; 4]));
        let d = padded(&estimator.d);
        let gain = core::array::from_fn(|i| {
            core::array::from_fn(|j| estimator.gain.get(j).map_or(0.0, |g| g[i]))
        });
        let estimator = Kalman::new(estimator.phi, estimator.gamma, c, d, gain)
            .map_err(SensingError::Estimator)?;
        Ok(Self {
            signals: core::array::from_fn(|i| signals.get(i).copied().unwrap_or(signals[0])),
            count: p,
            sensors,
            estimator,
        })
    }

    /// The signals read, in order.
    pub fn signals(&self) -> &[CarSignal] {
        &self.signals[..self.count]
    }

    /// The sensors' settings, padded to [`MAX_SIGNALS`] with noiseless entries.
    pub fn sensors(&self) -> &Sensors<MAX_SIGNALS> {
        &self.sensors
    }
}

/// The per-run state of [`CarSensing`] for `L` lanes: the sensors, one filter per lane
/// (each lane's commands differ), the last measurement for the record.
pub(crate) struct SensingLanes<'s, const L: usize> {
    sensing: &'s CarSensing,
    sensors: SensorLanes<'s, MAX_SIGNALS, L>,
    filters: [Kalman<4, MAX_SIGNALS>; L],
    /// `m_k` of the last [`Self::estimate`], `[signal][lane]`.
    pub(crate) measured: [[f64; L]; MAX_SIGNALS],
}

impl<'s, const L: usize> SensingLanes<'s, L> {
    /// Fresh filters; the noise is given per sample to [`Self::estimate`].
    pub(crate) fn new(sensing: &'s CarSensing, ts: f64) -> Self {
        let mut filter = sensing.estimator;
        filter.reset();
        Self {
            sensing,
            sensors: SensorLanes::new(&sensing.sensors, &[], ts),
            filters: [filter; L],
            measured: [[0.0; L]; MAX_SIGNALS],
        }
    }

    /// `x̂_k` of every lane (`[state][lane]`) from the true state `x` at sample `k`, the
    /// force between the masses just before `t_k` (`force`, N, the disturbance
    /// included), the road's height `y0` (m) and rate `y0_rate` (m/s), and the sensors'
    /// scaled noise of sample `k` (`None`: none; [`Sensors::noise_samples`] of the
    /// sensing's sensors).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn estimate(
        &mut self,
        k: usize,
        car: &QuarterCar,
        x: &[[f64; L]; 4],
        force: &[f64; L],
        y0: f64,
        y0_rate: f64,
        noise: Option<&[f64; MAX_SIGNALS]>,
    ) -> [[f64; L]; 4] {
        let mut truth = [[0.0; L]; MAX_SIGNALS];
        for (j, s) in self.sensing.signals().iter().enumerate() {
            for l in 0..L {
                let xl = [x[0][l], x[1][l], x[2][l], x[3][l]];
                truth[j][l] = s.value(car, &xl, force[l], y0, y0_rate);
            }
        }
        self.measured = self.sensors.measure_with(k, &truth, noise);
        let mut estimate = [[0.0; L]; 4];
        for l in 0..L {
            let y = core::array::from_fn(|j| self.measured[j][l]);
            let e = self.filters[l].update(&y);
            for i in 0..4 {
                estimate[i][l] = e[i];
            }
        }
        estimate
    }

    /// Tell each lane's filter the command `u` its plant receives on `[t_k, t_{k+1})`.
    #[inline]
    pub(crate) fn applied(&mut self, u: &[f64; L]) {
        for l in 0..L {
            self.filters[l].set_command(u[l]);
        }
    }
}
