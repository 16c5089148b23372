//! The digital control loop of ridelab (docs/model.md §3, §5): the quarter car integrated exactly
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

use ridelab_control::lanes::Lanes;
use ridelab_control::{Controller, Signals};
use ridelab_model::{Disturbance, QuarterCar, Road, Signal};

pub use excitation::Excitation;
pub use indicators::{IndicatorLanes, IndicatorRecorder, Indicators};
pub use trace::Trace;

/// The most samples a run may have: 10⁷ (10 s at 1 µs). A trace of that many samples
/// takes 1.1 GB in memory and about 3 GB as CSV.
pub const MAX_SAMPLES: f64 = 1e7;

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
    #[error("duration/sample_time gives {0} samples; at most 1e7 are allowed (a longer sample_time or a shorter duration)")]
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

/// The samples of `L` lockstep lanes at one instant `t_k` (see [`Sample`]; arrays are
/// indexed by lane, `x[i][l]` is state component `i` of lane `l`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneSample<const L: usize> {
    /// Sample index `k`.
    pub k: usize,
    /// `t_k = k·Ts` (s).
    pub t: f64,
    /// States (m, m/s).
    pub x: [[f64; L]; 4],
    /// Road height `y0(t_k)` (m), shared by the lanes.
    pub y0: f64,
    /// Disturbance force `d(t_k)` (N), shared by the lanes.
    pub d: f64,
    /// Commands `ū_k` (N).
    pub u: [f64; L],
    /// Sprung accelerations `ÿs_k` (m/s²).
    pub ys_ddot: [f64; L],
    /// Control rates `u̇_k` (N/s).
    pub u_dot: [f64; L],
    /// Lanes still in the physical range; values of the others are meaningless.
    pub alive: [bool; L],
}

/// Receives every sample of `L` lockstep lanes. Any array `[R; L]` of [`Recorder`]s is
/// one (lane `l` to `R[l]`, diverged lanes skipped); [`indicators::IndicatorLanes`]
/// is a structure-of-arrays one.
pub trait LaneRecorder<const L: usize> {
    /// Called once before the first sample with the number of samples `n`.
    fn start(&mut self, n: usize);
    /// Called for every sample, in order; `controllers` gives each lane's signals.
    fn record<C: Lanes<L> + ?Sized>(&mut self, sample: &LaneSample<L>, controllers: &C);
}

impl<R: Recorder, const L: usize> LaneRecorder<L> for [R; L] {
    fn start(&mut self, n: usize) {
        self.iter_mut().for_each(|r| r.start(n));
    }
    #[inline]
    fn record<C: Lanes<L> + ?Sized>(&mut self, s: &LaneSample<L>, controllers: &C) {
        for (l, r) in self.iter_mut().enumerate() {
            if s.alive[l] {
                r.record(&Sample {
                    k: s.k,
                    t: s.t,
                    x: [s.x[0][l], s.x[1][l], s.x[2][l], s.x[3][l]],
                    y0: s.y0,
                    u: s.u[l],
                    d: s.d,
                    ys_ddot: s.ys_ddot[l],
                    u_dot: s.u_dot[l],
                    signals: controllers.signals(l),
                });
            }
        }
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

    /// Run `L` independent closed loops in lockstep — the one implementation of the
    /// loop. Lane `l` is controlled by lane `l` of `controllers` (an array of
    /// [`Controller`]s, or a structure-of-arrays bank such as
    /// [`ridelab_control::lanes::SuperTwistingLanes`]) and recorded by `recorders`. Each
    /// lane gives bit for bit what [`Simulator::run`] gives for it alone; lanes only
    /// share the road and the disturbance. Advancing them together lets the processor
    /// overlap their dependency chains (command → state → command) and the compiler map
    /// them onto SIMD registers. A lane that diverges is reported and stops recording;
    /// the others go on.
    pub fn run_lanes<C: Lanes<L> + ?Sized, R: LaneRecorder<L> + ?Sized, const L: usize>(
        &self,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        #[cfg(target_arch = "x86_64")]
        if L >= 8 && std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor supports AVX-512F, checked just above.
            return unsafe { self.run_lanes_avx512(controllers, recorders) };
        }
        #[cfg(target_arch = "x86_64")]
        if L > 1 && std::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.run_lanes_avx2(controllers, recorders) };
        }
        self.lanes_kernel(controllers, recorders)
    }

    /// [`Self::lanes_kernel`] compiled for AVX-512, so that 8 lanes fill a 512-bit
    /// register (same bits, as for AVX2).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_lanes_avx512<
        C: Lanes<L> + ?Sized,
        R: LaneRecorder<L> + ?Sized,
        const L: usize,
    >(
        &self,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.lanes_kernel(controllers, recorders)
    }

    /// [`Self::lanes_kernel`] compiled for AVX2, so that 4 lanes fill a 256-bit register.
    /// The arithmetic is the same IEEE operations (no FMA contraction): results are bit
    /// for bit those of the portable build.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_lanes_avx2<C: Lanes<L> + ?Sized, R: LaneRecorder<L> + ?Sized, const L: usize>(
        &self,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.lanes_kernel(controllers, recorders)
    }

    #[inline(always)]
    fn lanes_kernel<C: Lanes<L> + ?Sized, R: LaneRecorder<L> + ?Sized, const L: usize>(
        &self,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        let p = self.car.params();
        let (ks, bs) = (p.suspension_stiffness, p.suspension_damping);
        // reciprocals: multiplications in the loop instead of divisions (≤ 1 ulp apart)
        let (inv_ms, inv_ts) = (1.0 / p.sprung_mass, 1.0 / self.ts);
        let exc = &self.excitation;
        let mut result = [Ok(()); L];
        let mut alive = [true; L];
        let mut x: [[f64; L]; 4] = core::array::from_fn(|i| [self.x0[i]; L]);
        let mut u_prev = [0.0; L];
        controllers.reset();
        recorders.start(self.n);
        for k in 0..self.n {
            let t = k as f64 * self.ts;
            let d = exc.disturbance[k];
            let u = controllers.commands(&x, self.ts);
            let mut ys_ddot = [0.0; L];
            let mut u_dot = [0.0; L];
            for l in 0..L {
                let susp = bs * (x[1][l] - x[3][l]) + ks * (x[0][l] - x[2][l]);
                ys_ddot[l] = (-susp + u[l] + d) * inv_ms;
                u_dot[l] = if k == 0 {
                    0.0
                } else {
                    (u[l] - u_prev[l]) * inv_ts
                };
            }
            // a comparison per lane that vectorises; the branch is
            // taken only when some lane went wrong
            let finite: [bool; L] = core::array::from_fn(|l| u[l].is_finite());
            if finite.contains(&false) {
                for l in 0..L {
                    if alive[l] && !finite[l] {
                        alive[l] = false;
                        result[l] = Err(Diverged { sample: k, time: t });
                    }
                }
            }
            recorders.record(
                &LaneSample {
                    k,
                    t,
                    x,
                    y0: exc.road[k],
                    d,
                    u,
                    ys_ddot,
                    u_dot,
                    alive,
                },
                controllers,
            );
            u_prev = u;
            if k + 1 == self.n {
                break;
            }
            let w = &exc.forcing[k];
            let mut next = [[0.0; L]; 4];
            for (i, row) in next.iter_mut().enumerate() {
                let r = &self.phi[i];
                for l in 0..L {
                    row[l] = r[0] * x[0][l]
                        + r[1] * x[1][l]
                        + r[2] * x[2][l]
                        + r[3] * x[3][l]
                        + self.gamma[i] * u[l]
                        + w[i];
                }
            }
            // in range ⇔ |x|² ≤ limit²; false for NaN and ∞ (vectorises, as above)
            let in_range: [bool; L] = core::array::from_fn(|l| {
                let r2 = next[0][l] * next[0][l]
                    + next[1][l] * next[1][l]
                    + next[2][l] * next[2][l]
                    + next[3][l] * next[3][l];
                r2 <= DIVERGENCE_LIMIT * DIVERGENCE_LIMIT
            });
            if in_range.contains(&false) || alive.contains(&false) {
                for l in 0..L {
                    if alive[l] && !in_range[l] {
                        alive[l] = false;
                        result[l] = Err(Diverged {
                            sample: k + 1,
                            time: (k + 1) as f64 * self.ts,
                        });
                    }
                    if !alive[l] {
                        for row in next.iter_mut() {
                            row[l] = 0.0;
                        }
                    }
                }
            }
            x = next;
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
