//! The digital control loop of ridelab (SPEC §3, §5): the quarter car integrated exactly
//! between samples, a controller sampled at `Ts` with a zero-order hold, every sample
//! recorded, and the paper's indicators computed from the record.
//!
//! ```text
//! t_k = k·Ts,  k = 0 … n−1,  n = duration/Ts + 1
//! ū_k = C(x(t_k))                                 (controller, held on [t_k, t_{k+1}))
//! x_{k+1} = Φ·x_k + Γ·ū_k + w_k                   (exact: see `discrete`, `excitation`)
//! ```
//!
//! - [`discrete`]: `Φ = e^{A·Ts}`, `Γ = ∫e^{As}ds·b` and the input-response matrices.
//! - [`excitation`]: road and disturbance, sampled and integrated once per scenario.
//! - [`Simulator`]: the loop, generic over the [`Controller`] and the [`Recorder`].
//! - [`trace`]: the recorded signals; [`indicators`]: RCI, RHI, CEI, CI and ψ1–ψ5.
#![warn(missing_docs)]

pub mod discrete;
pub mod excitation;
pub mod indicators;
pub mod linalg;
pub mod trace;

use ridelab_control::{Controller, Measurement, Signals};
use ridelab_model::{Disturbance, QuarterCar, Road, Signal};

pub use excitation::Excitation;
pub use indicators::{IndicatorRecorder, Indicators};
pub use trace::Trace;

/// A state component beyond this magnitude (m or m/s) means the loop diverged.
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
    /// Too many samples for memory.
    #[error("duration/sample_time gives {0} samples; at most 1e8 are allowed")]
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
    if ratio > 1e8 {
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

/// Everything known at one sample instant `t_k`, handed to a [`Recorder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Sample index `k`.
    pub k: usize,
    /// `t_k = k·Ts` (s).
    pub t: f64,
    /// State `x(t_k) = [ys, ẏs, yus, ẏus]` (m, m/s, m, m/s).
    pub x: [f64; 4],
    /// Road height `y0(t_k)` (m).
    pub y0: f64,
    /// Command `ū_k` (N), held on `[t_k, t_{k+1})`.
    pub u: f64,
    /// Disturbance force `d(t_k)` (N).
    pub d: f64,
    /// Sprung acceleration `ÿs_k = [−bs(x2−x4) − ks(x1−x3) + ū_k + d_k]/ms` (m/s²).
    pub ys_ddot: f64,
    /// Control rate `u̇_k = (ū_k − ū_{k−1})/Ts`, `u̇_0 = 0` (N/s).
    pub u_dot: f64,
    /// The controller's internal signals.
    pub signals: Signals,
}

/// Receives every sample of a run (an observer; `()` records nothing).
pub trait Recorder {
    /// Called once before the first sample with the number of samples `n`.
    fn start(&mut self, _n: usize) {}
    /// Called for every sample, in order.
    fn record(&mut self, sample: &Sample);
}

impl Recorder for () {
    #[inline]
    fn record(&mut self, _: &Sample) {}
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    fn start(&mut self, n: usize) {
        self.0.start(n);
        self.1.start(n);
    }
    #[inline]
    fn record(&mut self, s: &Sample) {
        self.0.record(s);
        self.1.record(s);
    }
}

/// A scenario ready to run: the plant discretised and the inputs integrated.
#[derive(Clone, Debug)]
pub struct Simulator {
    car: QuarterCar,
    ts: f64,
    n: usize,
    phi: [[f64; 4]; 4],
    gamma: [f64; 4],
    x0: [f64; 4],
    excitation: Excitation,
}

impl Simulator {
    /// Prepare `car` on `road` with `disturbance`, sampled every `sample_time` (s) for
    /// `duration` (s). The initial state is the static equilibrium on the road's initial
    /// height, `x(0) = [y0(0), 0, y0(0), 0]`.
    pub fn new(
        car: QuarterCar,
        road: &Road,
        disturbance: &Disturbance,
        sample_time: f64,
        duration: f64,
    ) -> Result<Self, SimError> {
        let n = sample_count(duration, sample_time)?;
        Ok(Self::with_signals(car, road, disturbance, sample_time, n))
    }

    /// Like [`Simulator::new`] for any road and disturbance signals and `n` samples.
    pub fn with_signals(
        car: QuarterCar,
        road: &dyn Signal,
        disturbance: &dyn Signal,
        sample_time: f64,
        n: usize,
    ) -> Self {
        let lm = car.linear_model();
        let m = discrete::step_matrices(&lm.a, sample_time);
        let gamma = linalg::mv4(&m.j0, &lm.b_force);
        let excitation = Excitation::new(&lm, road, disturbance, sample_time, n);
        let y00 = excitation.road[0];
        Self {
            car,
            ts: sample_time,
            n,
            phi: m.phi,
            gamma,
            x0: [y00, 0.0, y00, 0.0],
            excitation,
        }
    }

    /// The plant.
    pub fn car(&self) -> &QuarterCar {
        &self.car
    }

    /// Sample time `Ts` (s).
    pub fn sample_time(&self) -> f64 {
        self.ts
    }

    /// Number of samples `n`.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The sampled and integrated inputs.
    pub fn excitation(&self) -> &Excitation {
        &self.excitation
    }

    /// Run the closed loop with `controller` (reset first), handing every sample to
    /// `recorder`. Stops early with [`Diverged`] if the loop leaves the physical range.
    pub fn run<C: Controller, R: Recorder>(
        &self,
        controller: &mut C,
        recorder: &mut R,
    ) -> Result<(), Diverged> {
        let [r] = self.run_lanes(
            core::array::from_mut(controller),
            core::array::from_mut(recorder),
        );
        r
    }

    /// Run `L` independent closed loops in lockstep, lane `l` with `controllers[l]` and
    /// `recorders[l]` — the same as `L` calls of [`Simulator::run`], bit for bit, but
    /// faster: the lanes' dependency chains (command → state → command) interleave, so
    /// the processor overlaps them. A lane that diverges stops recording; the others
    /// go on.
    pub fn run_lanes<C: Controller, R: Recorder, const L: usize>(
        &self,
        controllers: &mut [C; L],
        recorders: &mut [R; L],
    ) -> [Result<(), Diverged>; L] {
        let p = self.car.params();
        let (ks, bs) = (p.suspension_stiffness, p.suspension_damping);
        // reciprocals: multiplications in the loop instead of divisions (≤ 1 ulp apart)
        let (inv_ms, inv_ts) = (1.0 / p.sprung_mass, 1.0 / self.ts);
        let exc = &self.excitation;
        let mut result = [Ok(()); L];
        let mut x = [self.x0; L];
        let mut u = [0.0; L];
        let mut u_prev = [0.0; L];
        for l in 0..L {
            controllers[l].reset();
            recorders[l].start(self.n);
        }
        for k in 0..self.n {
            let t = k as f64 * self.ts;
            let d = exc.disturbance[k];
            let y0 = exc.road[k];
            for l in 0..L {
                if result[l].is_err() {
                    continue;
                }
                let xl = x[l];
                let ul = controllers[l].step(&Measurement::regulate(xl), self.ts);
                if !ul.is_finite() {
                    result[l] = Err(Diverged { sample: k, time: t });
                    continue;
                }
                let ys_ddot = (-bs * (xl[1] - xl[3]) - ks * (xl[0] - xl[2]) + ul + d) * inv_ms;
                let u_dot = if k == 0 {
                    0.0
                } else {
                    (ul - u_prev[l]) * inv_ts
                };
                recorders[l].record(&Sample {
                    k,
                    t,
                    x: xl,
                    y0,
                    u: ul,
                    d,
                    ys_ddot,
                    u_dot,
                    signals: controllers[l].signals(),
                });
                u_prev[l] = ul;
                u[l] = ul;
            }
            if k + 1 == self.n {
                break;
            }
            let w = &exc.forcing[k];
            for l in 0..L {
                let xl = x[l];
                let mut next = [0.0; 4];
                for (i, xi) in next.iter_mut().enumerate() {
                    let r = &self.phi[i];
                    *xi = r[0] * xl[0]
                        + r[1] * xl[1]
                        + r[2] * xl[2]
                        + r[3] * xl[3]
                        + self.gamma[i] * u[l]
                        + w[i];
                }
                if result[l].is_ok() && !next.iter().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
                    result[l] = Err(Diverged {
                        sample: k + 1,
                        time: (k + 1) as f64 * self.ts,
                    });
                }
                x[l] = if result[l].is_ok() { next } else { [0.0; 4] };
            }
        }
        result
    }

    /// Run and return the full trace.
    pub fn trace<C: Controller>(&self, controller: &mut C) -> Result<Trace, Diverged> {
        let mut tr = Trace::default();
        self.run(controller, &mut tr)?;
        Ok(tr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_count_accepts_multiples_only() {
        assert_eq!(sample_count(10.0, 1e-3), Ok(10_001));
        assert_eq!(sample_count(10.0, 2e-2), Ok(501));
        assert_eq!(sample_count(0.3, 0.1), Ok(4));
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
            sample_count(1e6, 1e-6),
            Err(SimError::TooManySamples(_))
        ));
    }
}
