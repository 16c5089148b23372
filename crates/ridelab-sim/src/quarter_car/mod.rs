//! The quarter car's own digital loop (docs/model.md §1, §3, §5, §8–§10): the plant
//! `[ys, ẏs, yus, ẏus]` (and the actuator force `fa` with a first-order actuator)
//! measured as `[ys, ẏs, yus, ẏus]`, one command, a sprung-mass reference, and every
//! sample recorded with the quarter car's signals: `ÿs` from its equation of motion
//! ([`ridelab_model::QuarterCarPlant::outputs`]), the controller's internal signals
//! (`σ`, `v`, equivalent and switching parts).
//!
//! ```text
//! ū_k = path(C(sensors(x(t_k)), x1r_k))            (controller, held on [t_k, t_{k+1}))
//! x_{k+1} = Φ·x_k + Γ·ū_k + w_k                   (the fused step of `crate::step_row`)
//! ```
//!
//! The loop of any shape ([`crate::mimo::MimoSimulator`]) runs the same plant to the same
//! bits of state, command, measurement and `a_w` (`tests/quarter_in_mimo.rs`); this one
//! is kept for what only the quarter car has — the reference, the laws' signals, `ÿs`
//! formed from the equation of motion (as the paper's indicators were computed: the
//! output map's row sums the same terms in another order, a few ulps apart), and the
//! fitness-only tuning kernel ([`Simulator::fitness_lanes`]) whose tricks (the law's suspension force
//! shared with `ÿs`) are the quarter car's.
//!
//! - [`Simulator`]: the loop, generic over the [`Controller`] (or a [`Lanes`] bank) and the
//!   [`Recorder`] ([`LaneRecorder`]).
//! - [`trace`]: the recorded signals; [`indicators`]: RCI, RHI, CEI, CI and ψ1–ψ5;
//!   [`frequency`]: the frequency response to sine roads.

// Lane loops index several arrays by the same lane: clearest as index loops.
#![allow(clippy::needless_range_loop)]

mod fitness;
pub mod frequency;
pub mod indicators;
pub mod sensing;
pub mod trace;

use ridelab_control::lanes::Lanes;
use ridelab_control::{Controller, Reference, Signals};
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarPlant, Road, Signal};

use crate::augment::{FilterStage, LinearFilter};
use crate::chain::{CommandPath, PathLanes, SemiActive};
use crate::excitation::{Excitation, Input};
use crate::sensors::{SensorLanes, Sensors};
use crate::simd::LaneArray;
use crate::{
    discrete, linalg, norm2, rate_of, sample_count, step_row, Diverged, SimError, DIVERGENCE_LIMIT,
    MAX_SAMPLES,
};
use sensing::SensingLanes;

pub use fitness::FitnessBuffers;
pub use sensing::{CarSensing, EstimatorMatrices, SensingError, MAX_SIGNALS};
pub use trace::Trace;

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
    /// Reference sprung displacement `x1r(t_k)` (m; 0 unless the simulator was given a
    /// reference).
    pub x1r: f64,
    /// Command `ū_k` (N), held on `[t_k, t_{k+1})`: the controller's output after the
    /// saturation, rate limit and delay (docs/model.md §8).
    pub u: f64,
    /// The controller's output `c_k` (N), before the limits and the delay.
    pub u_cmd: f64,
    /// The actuator force `f_a(t_k)` (N): `ū_k` for the ideal actuator.
    pub f_act: f64,
    /// Disturbance force `d(t_k)` (N).
    pub d: f64,
    /// Sprung acceleration `ÿs_k = [−bs(x2−x4) − ks(x1−x3) + f_k + d_k]/ms` (m/s²).
    pub ys_ddot: f64,
    /// Control rate `u̇_k = (ū_k − ū_{k−1})/Ts`, `u̇_0 = 0` (N/s).
    pub u_dot: f64,
    /// What the controller's law read: the measurement `m_k = [ys, ẏs, yus, ẏus]` (m,
    /// m/s) (docs/model.md §9), or with a car's sensors the estimate `x̂_k = [ys − y0, ẏs,
    /// yus − y0, ẏus]` (§16).
    pub meas: [f64; 4],
    /// With a car's sensors (§16), the measured signals in their order (their units),
    /// zeros beyond them; zeros without.
    pub car_meas: [f64; MAX_SIGNALS],
    /// ISO 2631-1 weighted sprung acceleration `a_w(t_k)` (m/s²); 0 when the simulator
    /// was built without the comfort filter.
    pub a_w: f64,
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
    /// Reference sprung displacement `x1r(t_k)` (m), shared by the lanes.
    pub x1r: f64,
    /// Disturbance force `d(t_k)` (N), shared by the lanes.
    pub d: f64,
    /// Commands `ū_k` (N), after the limits and the delay.
    pub u: [f64; L],
    /// The controllers' outputs `c_k` (N).
    pub u_cmd: [f64; L],
    /// Actuator forces `f_a(t_k)` (N).
    pub f_act: [f64; L],
    /// Sprung accelerations `ÿs_k` (m/s²).
    pub ys_ddot: [f64; L],
    /// Control rates `u̇_k` (N/s).
    pub u_dot: [f64; L],
    /// What the laws read (m, m/s), `meas[i][l]`: measurements, or estimates (§16).
    pub meas: [[f64; L]; 4],
    /// A car's measured signals, `car_meas[j][l]` (see [`Sample::car_meas`]).
    pub car_meas: [[f64; L]; MAX_SIGNALS],
    /// Weighted accelerations `a_w(t_k)` (m/s²); zeros without the comfort filter.
    pub a_w: [f64; L],
    /// Lanes still in the physical range; values of the others are meaningless.
    pub alive: [bool; L],
}

/// Receives every sample of `L` lockstep lanes. Any array `[R; L]` of [`Recorder`]s is
/// one (lane `l` to `R[l]`, diverged lanes skipped); [`indicators::IndicatorLanes`]
/// is a structure-of-arrays one.
///
/// A run's working state is a value, [`LaneRecorder::Run`], that the loop holds as a
/// local between [`LaneRecorder::start`] and [`LaneRecorder::finish`]: the compiler can
/// then keep running sums in registers instead of re-reading them from memory after
/// every store of a sample (which it must do for fields behind `&mut self`, since a
/// store through another pointer might have changed them).
pub trait LaneRecorder<const L: usize> {
    /// What one run accumulates.
    type Run;
    /// Called once before the first sample with the number of samples `n`.
    fn start(&mut self, n: usize) -> Self::Run;
    /// Called for every sample, in order; `controllers` gives each lane's signals.
    fn record<C: Lanes<L>>(&mut self, run: &mut Self::Run, sample: &LaneSample<L>, controllers: &C);
    /// Called once after the last sample with what the run accumulated.
    fn finish(&mut self, run: Self::Run);
}

impl<R: Recorder, const L: usize> LaneRecorder<L> for [R; L] {
    type Run = ();
    fn start(&mut self, n: usize) {
        self.iter_mut().for_each(|r| r.start(n));
    }
    #[inline]
    fn record<C: Lanes<L>>(&mut self, _: &mut (), s: &LaneSample<L>, controllers: &C) {
        for (l, r) in self.iter_mut().enumerate() {
            if s.alive[l] {
                r.record(&Sample {
                    k: s.k,
                    t: s.t,
                    x: [s.x[0][l], s.x[1][l], s.x[2][l], s.x[3][l]],
                    y0: s.y0,
                    x1r: s.x1r,
                    u: s.u[l],
                    u_cmd: s.u_cmd[l],
                    f_act: s.f_act[l],
                    d: s.d,
                    ys_ddot: s.ys_ddot[l],
                    u_dot: s.u_dot[l],
                    meas: [s.meas[0][l], s.meas[1][l], s.meas[2][l], s.meas[3][l]],
                    car_meas: core::array::from_fn(|j| s.car_meas[j][l]),
                    a_w: s.a_w[l],
                    signals: controllers.signals(l),
                });
            }
        }
    }
    fn finish(&mut self, _: ()) {}
}

/// The loop around the plant beyond the paper's ideal one (docs/model.md §8–§10). The
/// default is the ideal loop: exact measurements, the command applied as computed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopConfig {
    /// The actuator between the held command and the force.
    pub actuator: ActuatorModel,
    /// Saturation, rate limit and delay of the command.
    pub path: CommandPath,
    /// A semi-active damper in place of a force actuator (docs/model.md §8.5): the
    /// command, after the path, becomes the nearest force it can give; `actuator` is then
    /// [`ActuatorModel::Ideal`].
    pub damper: Option<SemiActive>,
    /// What the controller measures.
    pub sensors: Sensors<4>,
    /// The sensors of a car and the estimator on them (docs/model.md §16), in place of
    /// `sensors`, which must then be ideal.
    pub sensing: Option<CarSensing>,
    /// A filter of the continuous sprung acceleration whose output is recorded as `a_w`
    /// (the ISO 2631-1 `Wk` weighting); `None`: `a_w` is not computed (it reads 0).
    pub comfort: Option<LinearFilter<8>>,
}

/// A car's sensors with what a run reads: their noise and the road's rate per sample.
#[derive(Clone, Debug)]
struct Sensing {
    sensing: CarSensing,
    noise: Vec<[f64; MAX_SIGNALS]>,
    /// `ẏ0(t_k)` (m/s), right-continuous.
    road_rate: Vec<f64>,
}

/// The discretised plant of `N` states.
#[derive(Clone, Debug)]
struct Stage<const N: usize> {
    phi: [[f64; N]; N],
    gamma: [f64; N],
    x0: [f64; N],
    forcing: Vec<[f64; N]>,
    filter: Option<FilterStage<N, 1>>,
}

/// The state step of `L` lanes: Φ and Γ with each coefficient repeated across the lanes,
/// so that every operation takes whole lane arrays and the compiler makes the lanes, not
/// the state components, the vector dimension. (Stepping from `Stage`'s scalar Φ instead
/// gives the same bits but made the 8-lane recording bank 10–15 % slower:
/// `cargo bench -p ridelab-sim --bench simulate -- paper_scenario_soa`.)
pub(crate) struct StepLanes<const N: usize, const M: usize, const L: usize> {
    phi: [[[f64; L]; N]; N],
    /// `gamma[i][j]`: row `i` of `Γ_j`, the column of command `j`.
    gamma: [[[f64; L]; M]; N],
}

impl<const N: usize, const M: usize, const L: usize> StepLanes<N, M, L> {
    /// Φ and the columns `Γ_j` (`gamma[j]`) repeated across the lanes.
    pub(crate) fn new(phi: &[[f64; N]; N], gamma: &[[f64; N]; M]) -> Self {
        Self {
            phi: core::array::from_fn(|i| core::array::from_fn(|j| [phi[i][j]; L])),
            gamma: core::array::from_fn(|i| core::array::from_fn(|j| [gamma[j][i]; L])),
        }
    }

    /// `x_{k+1} = Φ·x_k + Σ_j Γ_j·ū_{j,k} + w_k` (the one formula of the step), per lane
    /// and row `i` as `fma(Γ_{M−1,i}, ū_{M−1}, … fma(Γ_{0,i}, ū_0, fma(Φi,N−1, x_N−1, …
    /// fma(Φi0, x0, wi))))`: fused multiply-adds (one rounding each, `N + M` operations a
    /// row), and the commands enter last, so that a single operation separates the last
    /// of them from the next state on the loop's critical path.
    #[inline(always)]
    pub(crate) fn advance(
        &self,
        w: &[f64; N],
        x: &[[f64; L]; N],
        u: &[[f64; L]; M],
    ) -> [[f64; L]; N] {
        let mut next = [[0.0; L]; N];
        for i in 0..N {
            let r = &self.phi[i];
            let g = &self.gamma[i];
            for l in 0..L {
                let mut row = [0.0; N];
                let mut column = [0.0; N];
                for j in 0..N {
                    row[j] = r[j][l];
                    column[j] = x[j][l];
                }
                let mut gamma = [0.0; M];
                let mut command = [0.0; M];
                for j in 0..M {
                    gamma[j] = g[j][l];
                    command[j] = u[j][l];
                }
                next[i][l] = step_row(&row, &gamma, w[i], &column, &command);
            }
        }
        next
    }
}

/// [`rate_of`] for `L` lanes.
#[inline(always)]
pub(crate) fn rate<const L: usize>(
    k: usize,
    u: &[f64; L],
    u_prev: &[f64; L],
    inv_ts: f64,
) -> [f64; L] {
    // a loop, not `array::from_fn`, whose closure is not always inlined (then it runs
    // outside the caller's instruction set)
    let mut r = [0.0; L];
    for l in 0..L {
        r[l] = rate_of(k, u[l], u_prev[l], inv_ts);
    }
    r
}

/// Whether each lane of `x` is in the physical range: `|x|² ≤ limit²` (Euclidean norm of
/// the whole state); false for NaN and ∞. A comparison per lane, so that it vectorises.
#[inline(always)]
pub(crate) fn in_range<const N: usize, const L: usize>(x: &[[f64; L]; N]) -> [bool; L] {
    let mut ok = [false; L];
    for l in 0..L {
        let mut column = [0.0; N];
        for i in 0..N {
            column[i] = x[i][l];
        }
        ok[l] = norm2(&column) <= DIVERGENCE_LIMIT * DIVERGENCE_LIMIT;
    }
    ok
}

/// The plant's size, a type-level fact inside: one monomorphised kernel per size.
#[derive(Clone, Debug)]
enum Kernel {
    /// Ideal actuator: `[ys, ẏs, yus, ẏus]`.
    Four(Stage<4>),
    /// First-order actuator: `[ys, ẏs, yus, ẏus, fa]`.
    Five(Stage<5>),
}

/// A scenario ready to run: the plant discretised and the inputs integrated.
#[derive(Clone, Debug)]
pub struct Simulator {
    plant: QuarterCarPlant,
    ts: f64,
    n: usize,
    road: Vec<f64>,
    disturbance: Vec<f64>,
    kernel: Kernel,
    path: CommandPath,
    damper: Option<SemiActive>,
    sensors: Sensors<4>,
    noise: Vec<[f64; 4]>,
    sensing: Option<Sensing>,
    /// The sprung-mass reference per sample (empty: the zero reference of docs/model.md §4).
    reference: Vec<Reference>,
}

impl<const N: usize> Stage<N> {
    /// Φ and Γ with every coefficient repeated across `L` lanes, for [`StepLanes::advance`].
    fn lanes<const L: usize>(&self) -> StepLanes<N, 1, L> {
        StepLanes::new(&self.phi, &[self.gamma])
    }
    fn new(
        plant: &QuarterCarPlant,
        signals: [&dyn Signal; 2],
        comfort: Option<&LinearFilter<8>>,
        ts: f64,
        n: usize,
    ) -> (Self, Vec<Vec<f64>>) {
        let lp = plant.linear::<N>().expect("N is the plant's state count");
        let m = discrete::step_matrices(&lp.a, ts);
        let gamma = linalg::mv(&m.j0, &lp.command);
        let inputs: Vec<Input<'_, N>> = lp
            .inputs
            .iter()
            .zip(signals)
            .map(|(c, signal)| Input {
                signal,
                channel: *c,
            })
            .collect();
        let exc = Excitation::new(&lp.a, &inputs, ts, n);
        let y00 = exc.samples[ridelab_model::plant::ROAD][0];
        let filter = comfort.map(|f| {
            let acc = plant.output_matrices::<N>()[0].clone().into();
            FilterStage::new(&lp.clone().into(), &acc, f, &signals, ts, n)
                .expect("the filter is instantiated for the quarter car's 4 and 5 states")
        });
        (
            Self {
                phi: m.phi,
                gamma,
                x0: plant.rest_state(y00),
                forcing: exc.forcing,
                filter,
            },
            exc.samples,
        )
    }
}

impl Simulator {
    /// Prepare `car` on `road` with `disturbance`, sampled every `sample_time` (s) for
    /// `duration` (s), in the ideal loop. The initial state is the static equilibrium on
    /// the road's initial height, `x(0) = [y0(0), 0, y0(0), 0]`.
    pub fn new(
        car: QuarterCar,
        road: &Road,
        disturbance: &Disturbance,
        sample_time: f64,
        duration: f64,
    ) -> Result<Self, SimError> {
        Self::build(
            car,
            road,
            disturbance,
            sample_time,
            duration,
            &LoopConfig::default(),
        )
    }

    /// Like [`Simulator::new`] in the loop `config` (actuator, limits, delay, sensors,
    /// comfort filter).
    pub fn build(
        car: QuarterCar,
        road: &dyn Signal,
        disturbance: &dyn Signal,
        sample_time: f64,
        duration: f64,
        config: &LoopConfig,
    ) -> Result<Self, SimError> {
        let n = sample_count(duration, sample_time)?;
        Self::with_signals(car, road, disturbance, sample_time, n, config)
    }

    /// Like [`Simulator::build`] for `n ≥ 1` samples.
    pub fn with_signals(
        car: QuarterCar,
        road: &dyn Signal,
        disturbance: &dyn Signal,
        sample_time: f64,
        n: usize,
        config: &LoopConfig,
    ) -> Result<Self, SimError> {
        if !(sample_time.is_finite() && sample_time > 0.0) {
            return Err(SimError::SampleTime(sample_time));
        }
        if n == 0 || n as f64 > MAX_SAMPLES + 1.0 {
            return Err(SimError::TooManySamples(n as f64));
        }
        if config.sensing.is_some() && !config.sensors.is_ideal() {
            return Err(SimError::Sensors(
                "a car's sensors replace the state's: [sensors] noise and quantization of the \
                 state must be zero"
                    .into(),
            ));
        }
        if config.damper.is_some() && config.actuator != ActuatorModel::Ideal {
            return Err(SimError::Actuator(
                "a semi-active damper gives its force directly: the actuator must be ideal".into(),
            ));
        }
        let plant = QuarterCarPlant::new(car, config.actuator)
            .map_err(|e| SimError::Actuator(e.to_string()))?;
        // ẏ0(t_k), the piece after a breakpoint within 1e-9·Ts of t_k (as for y0, §3)
        let road_rate: Vec<f64> = match config.sensing {
            Some(_) => (0..n)
                .map(|k| road.rate(k as f64 * sample_time + 1e-9 * sample_time))
                .collect(),
            None => Vec::new(),
        };
        let signals: [&dyn Signal; 2] = [road, disturbance];
        let comfort = config.comfort.as_ref();
        let (kernel, mut samples) = match plant.states() {
            4 => {
                let (s, x) = Stage::<4>::new(&plant, signals, comfort, sample_time, n);
                (Kernel::Four(s), x)
            }
            _ => {
                let (s, x) = Stage::<5>::new(&plant, signals, comfort, sample_time, n);
                (Kernel::Five(s), x)
            }
        };
        let disturbance = std::mem::take(&mut samples[ridelab_model::plant::DISTURBANCE]);
        let road = std::mem::take(&mut samples[ridelab_model::plant::ROAD]);
        Ok(Self {
            plant,
            ts: sample_time,
            n,
            road,
            disturbance,
            kernel,
            path: config.path,
            damper: config.damper,
            sensors: config.sensors,
            noise: config.sensors.noise_samples(n),
            sensing: config.sensing.map(|sensing| Sensing {
                noise: sensing.sensors().noise_samples(n),
                road_rate,
                sensing,
            }),
            reference: Vec::new(),
        })
    }

    /// The same simulator tracking `reference` (one entry per sample: `x1r`, `ẋ1r`, `ẍ1r`
    /// at `t_k`) instead of the zero reference; `ψ1` then sums `|x1r − ys|`.
    pub fn with_reference(mut self, reference: Vec<Reference>) -> Result<Self, SimError> {
        if reference.len() != self.n {
            return Err(SimError::Reference {
                given: reference.len(),
                samples: self.n,
            });
        }
        self.reference = reference;
        Ok(self)
    }

    /// The plant's vehicle.
    pub fn car(&self) -> &QuarterCar {
        self.plant.car()
    }

    /// The plant with its actuator.
    pub fn plant(&self) -> &QuarterCarPlant {
        &self.plant
    }

    /// Sample time `Ts` (s).
    pub fn sample_time(&self) -> f64 {
        self.ts
    }

    /// Number of samples `n`.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// Road heights `y0(t_k)` (m).
    pub fn road(&self) -> &[f64] {
        &self.road
    }

    /// Disturbance forces `d(t_k)` (N).
    pub fn disturbance(&self) -> &[f64] {
        &self.disturbance
    }

    /// The sensors of a car and their estimator, if the controller runs on them (§16).
    pub fn sensing(&self) -> Option<&CarSensing> {
        self.sensing.as_ref().map(|s| &s.sensing)
    }

    /// Whether `a_w` is computed.
    pub fn has_comfort_filter(&self) -> bool {
        match &self.kernel {
            Kernel::Four(s) => s.filter.is_some(),
            Kernel::Five(s) => s.filter.is_some(),
        }
    }

    /// Run the closed loop with `controller` (reset first), handing every sample to
    /// `recorder`. Stops early with [`Diverged`] if the loop leaves the physical range.
    pub fn run<C: Controller + Clone, R: Recorder>(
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
    /// lane gives bit for bit what [`Simulator::run`] gives for it alone; lanes share
    /// the road, the disturbance and the sensor noise. Advancing them together lets the
    /// processor overlap their dependency chains (command → state → command) and the
    /// compiler map them onto SIMD registers. A lane that diverges is reported and
    /// stops recording; the others go on.
    pub fn run_lanes<C: Lanes<L> + Clone, R: LaneRecorder<L> + ?Sized, const L: usize>(
        &self,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        match &self.kernel {
            Kernel::Four(s) => self.dispatch(s, controllers, recorders),
            Kernel::Five(s) => self.dispatch(s, controllers, recorders),
        }
    }

    fn dispatch<
        C: Lanes<L> + Clone,
        R: LaneRecorder<L> + ?Sized,
        const N: usize,
        const L: usize,
    >(
        &self,
        stage: &Stage<N>,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        #[cfg(target_arch = "x86_64")]
        if L >= 8 && std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor supports AVX-512F, checked just above.
            return unsafe { self.run_lanes_avx512(stage, controllers, recorders) };
        }
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the processor supports AVX2 and FMA, checked just above.
            return unsafe { self.run_lanes_avx2(stage, controllers, recorders) };
        }
        self.lanes_kernel(stage, controllers, recorders)
    }

    /// [`Self::lanes_kernel`] compiled for AVX-512, so that 8 lanes fill a 512-bit
    /// register (same bits, as for AVX2).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn run_lanes_avx512<
        C: Lanes<L> + Clone,
        R: LaneRecorder<L> + ?Sized,
        const N: usize,
        const L: usize,
    >(
        &self,
        stage: &Stage<N>,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.lanes_kernel(stage, controllers, recorders)
    }

    /// [`Self::lanes_kernel`] compiled for AVX2 and FMA, so that 4 lanes fill a 256-bit
    /// register and the fused multiply-adds the code asks for are single instructions
    /// (also for one lane: the portable build calls the C library's `fma` for them).
    /// The arithmetic is the same IEEE operations (no contraction beyond the explicit
    /// `mul_add`s): results are bit for bit those of the portable build.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_lanes_avx2<
        C: Lanes<L> + Clone,
        R: LaneRecorder<L> + ?Sized,
        const N: usize,
        const L: usize,
    >(
        &self,
        stage: &Stage<N>,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.lanes_kernel(stage, controllers, recorders)
    }

    #[inline(always)]
    fn lanes_kernel<
        C: Lanes<L> + Clone,
        R: LaneRecorder<L> + ?Sized,
        const N: usize,
        const L: usize,
    >(
        &self,
        stage: &Stage<N>,
        controllers: &mut C,
        recorders: &mut R,
    ) -> [Result<(), Diverged>; L] {
        // reciprocal: a multiplication in the loop instead of a division (≤ 1 ulp apart)
        let inv_ts = 1.0 / self.ts;
        let mut result = [Ok(()); L];
        let mut alive = [true; L];
        let mut x: [[f64; L]; N] = core::array::from_fn(|i| [stage.x0[i]; L]);
        let mut z = [[0.0; L]; 8];
        let mut u_prev = [0.0; L];
        let ideal_sensors = self.sensors.is_ideal();
        let ideal_path = self.path.is_ideal();
        let mut sensors = SensorLanes::<4, L>::new(&self.sensors, &self.noise, self.ts);
        let mut sensing = self
            .sensing
            .as_ref()
            .map(|s| SensingLanes::<L>::new(&s.sensing, &s.noise, self.ts));
        let mut path = PathLanes::<L>::new(self.path, self.ts);
        // the bank and the record live in locals during the run (see `LaneRecorder`)
        let step = stage.lanes::<L>();
        let mut bank = controllers.clone();
        bank.reset();
        let mut run = recorders.start(self.n);
        for k in 0..self.n {
            let t = k as f64 * self.ts;
            let d = self.disturbance[k];
            let meas: [[f64; L]; 4] = if let Some(car) = &mut sensing {
                // the force between the masses just before t_k: the previous interval's
                let mut force = if N > 4 { x[4] } else { u_prev };
                for f in force.iter_mut() {
                    *f += d;
                }
                let road_rate = self.sensing.as_ref().map_or(0.0, |s| s.road_rate[k]);
                let x4 = [x[0], x[1], x[2], x[3]];
                car.estimate(k, self.plant.car(), &x4, &force, self.road[k], road_rate)
            } else if ideal_sensors {
                [x[0], x[1], x[2], x[3]]
            } else {
                sensors.measure(k, &[x[0], x[1], x[2], x[3]])
            };
            let reference = self.reference.get(k).copied().unwrap_or_default();
            let u_cmd = bank.commands(&meas, &reference, self.ts);
            let mut u = if ideal_path {
                u_cmd
            } else {
                path.apply(&u_cmd)
            };
            if let Some(damper) = &self.damper {
                u = damper.apply(&u, &x[1], &x[3]);
            }
            if let Some(car) = &mut sensing {
                car.applied(&u);
            }
            let out = self.plant.outputs(&x, &u, d);
            let u_dot = rate(k, &u, &u_prev, inv_ts);
            let a_w: [f64; L] = match &stage.filter {
                Some(f) => f.output(&z.map(LaneArray)).0,
                None => [0.0; L],
            };
            // a comparison per lane that vectorises; the branch is
            // taken only when some lane went wrong
            let finite: [bool; L] = core::array::from_fn(|l| u_cmd[l].is_finite());
            if finite.contains(&false) {
                for l in 0..L {
                    if alive[l] && !finite[l] {
                        alive[l] = false;
                        result[l] = Err(Diverged { sample: k, time: t });
                    }
                }
            }
            recorders.record(
                &mut run,
                &LaneSample {
                    k,
                    t,
                    x: [x[0], x[1], x[2], x[3]],
                    y0: self.road[k],
                    x1r: reference.position,
                    d,
                    u,
                    u_cmd,
                    f_act: out.force,
                    ys_ddot: out.ys_ddot,
                    u_dot,
                    meas,
                    car_meas: sensing
                        .as_ref()
                        .map_or([[0.0; L]; MAX_SIGNALS], |c| c.measured),
                    a_w,
                    alive,
                },
                &bank,
            );
            u_prev = u;
            if k + 1 == self.n {
                break;
            }
            if let Some(f) = &stage.filter {
                let next = f.advance(k, &z.map(LaneArray), &x.map(LaneArray), &[LaneArray(u)]);
                z = next.map(|v| v.0);
            }
            let mut next = step.advance(&stage.forcing[k], &x, &[u]);
            let in_range = in_range(&next);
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
                        for row in z.iter_mut() {
                            row[l] = 0.0;
                        }
                    }
                }
            }
            x = next;
        }
        recorders.finish(run);
        *controllers = bank;
        result
    }

    /// Run and return the full trace.
    pub fn trace<C: Controller + Clone>(&self, controller: &mut C) -> Result<Trace, Diverged> {
        let mut tr = Trace {
            car_signals: self
                .sensing
                .as_ref()
                .map_or_else(Vec::new, |s| s.sensing.signals().to_vec()),
            ..Trace::default()
        };
        self.run(controller, &mut tr)?;
        Ok(tr)
    }
}
