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
//! **Inputs in blocks.** The per-sample inputs — road and disturbance samples, the
//! plant's and the comfort filter's forcing ([`crate::excitation`], [`crate::augment`]),
//! the sensors' noise and, with a car's sensors, their noise and the road's rate — are
//! precomputed at construction for runs of at most `STREAM_THRESHOLD` = 2¹⁶ samples
//! (tuning and robustness run one simulator thousands of times). A longer run keeps only
//! what generates them (the signals, owned through [`Signal::to_owned_signal`], the
//! discretised matrices, the noise seeds) and each run generates them block by block,
//! `STREAM_BLOCK` = 2¹² samples at a time, into buffers of one block: the simulator's
//! memory does not grow with the run's length. The generators are the ones that
//! precompute (one implementation, the random streams continuing across blocks), so
//! both give the same bits (tested, `stream_tests`). The methods that need the whole
//! run's inputs at once — [`Simulator::road`], [`Simulator::disturbance`] and the
//! fitness-only loop — compute them on their first call and keep them; a signal that
//! cannot be owned keeps the inputs precomputed. The reference of
//! [`Simulator::with_reference`] is the caller's per-sample vector, kept as given.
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
#[cfg(test)]
mod stream_tests;
pub mod trace;

use ridelab_control::lanes::Lanes;
use ridelab_control::{Controller, Reference, Signals};
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarPlant, Road, Signal};

use std::sync::{Arc, OnceLock};

use ridelab_model::plant::{DISTURBANCE, ROAD};
use ridelab_model::Channel;

use crate::augment::{FilterForcing, FilterForcingStream, FilterStage, LinearFilter};
use crate::chain::{CommandPath, PathLanes, SemiActive};
use crate::discrete::Matrix;
use crate::excitation::{ExcitationPlan, ExcitationStream, Input};
use crate::sensors::{NoiseStream, SensorLanes, Sensors};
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

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn start(&mut self, n: usize) {
        (**self).start(n);
    }
    #[inline]
    fn record(&mut self, s: &Sample) {
        (**self).record(s);
    }
}

/// `None` records nothing.
impl<R: Recorder> Recorder for Option<R> {
    fn start(&mut self, n: usize) {
        if let Some(r) = self {
            r.start(n);
        }
    }
    #[inline]
    fn record(&mut self, s: &Sample) {
        if let Some(r) = self {
            r.record(s);
        }
    }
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

/// Runs of more samples than this generate their per-sample inputs block by block
/// during each run (see the module docs); runs of at most this many precompute them.
pub(crate) const STREAM_THRESHOLD: usize = 1 << 16;

/// The block length (samples) of a run whose inputs are generated block by block.
pub(crate) const STREAM_BLOCK: usize = 1 << 12;

/// The per-sample inputs of the samples `k0 … k0 + len − 1` of a run (one block),
/// indexed from the block's first sample: of the whole run when precomputed.
#[derive(Clone, Debug, Default)]
struct Inputs<const N: usize> {
    /// `samples[ROAD]`: `y0(t_k)` (m); `samples[DISTURBANCE]`: `d(t_k)` (N).
    samples: Vec<Vec<f64>>,
    /// The plant's forcing `w_k` (one fewer in the run's last block: none for `k = n−1`).
    forcing: Vec<[f64; N]>,
    /// The comfort filter's forcing `w_{z,k}` (like `forcing`; empty without the filter).
    filter: Vec<[f64; 8]>,
    /// The state sensors' scaled noise (empty without noise).
    noise: Vec<[f64; 4]>,
    /// A car's sensors' scaled noise (empty without a car's sensors or their noise).
    car_noise: Vec<[f64; MAX_SIGNALS]>,
    /// `ẏ0(t_k)` (m/s), right-continuous (empty without a car's sensors).
    road_rate: Vec<f64>,
}

/// The input buffers of simulators that are done with, for the next ones to fill
/// instead of allocating their own ([`Simulator::recycle`],
/// [`Simulator::with_plan_reusing`]): a study of many plants, one after another on each
/// thread, then allocates its inputs' megabyte or so per plant once per thread rather
/// than once per plant (and the allocator does not hand the pages back and fault them
/// in again each time).
#[derive(Debug, Default)]
pub struct Spares {
    four: Vec<Inputs<4>>,
    five: Vec<Inputs<5>>,
}

impl Spares {
    /// The number of buffers kept.
    pub fn len(&self) -> usize {
        self.four.len() + self.five.len()
    }

    /// Whether none are kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The plant sizes whose inputs a [`Spares`] keeps.
trait SpareOf: Sized {
    fn spares(spares: &mut Spares) -> &mut Vec<Self>;
}

impl SpareOf for Inputs<4> {
    fn spares(spares: &mut Spares) -> &mut Vec<Self> {
        &mut spares.four
    }
}

impl SpareOf for Inputs<5> {
    fn spares(spares: &mut Spares) -> &mut Vec<Self> {
        &mut spares.five
    }
}

impl<const N: usize> Inputs<N> {
    fn clear(&mut self) {
        self.samples.resize_with(2, Vec::new);
        self.samples.iter_mut().for_each(Vec::clear);
        self.forcing.clear();
        self.filter.clear();
        self.noise.clear();
        self.car_noise.clear();
        self.road_rate.clear();
    }
}

/// The generator of a run's [`Inputs`], block after block: the excitation, the comfort
/// filter's forcing, the noises (their random streams continuing across blocks) and the
/// road's rate. The one implementation of the inputs, for precomputed runs (one block
/// of all the samples) and for runs that generate them block by block.
struct InputStream<'s, const N: usize> {
    excitation: ExcitationStream<'s, N>,
    filter: Option<Box<dyn FilterForcingStream + 's>>,
    noise: NoiseStream<4>,
    car_noise: Option<NoiseStream<MAX_SIGNALS>>,
    road: &'s dyn Signal,
    ts: f64,
    n: usize,
    k: usize,
}

impl<'s, const N: usize> InputStream<'s, N> {
    /// The inputs of `stage` on `signals` (road, disturbance) with the state `sensors`
    /// and a car's `sensing`, at `ts` (s) for `n` samples, at sample 0.
    fn new(
        stage: &'s Stage<N>,
        signals: [&'s dyn Signal; 2],
        sensors: &Sensors<4>,
        sensing: Option<&CarSensing>,
        ts: f64,
        n: usize,
    ) -> Self {
        let inputs: [Input<'s, N>; 2] = core::array::from_fn(|c| Input {
            signal: signals[c],
            channel: stage.channels[c],
        });
        Self {
            excitation: ExcitationStream::with_step(&stage.a, &stage.step, &inputs, ts, n),
            filter: stage
                .filter_forcing
                .as_ref()
                .map(|f| f.stream(&signals, ts, n)),
            noise: NoiseStream::new(sensors),
            car_noise: sensing.map(|s| NoiseStream::new(s.sensors())),
            road: signals[ROAD],
            ts,
            n,
            k: 0,
        }
    }

    /// The inputs of the next `len` samples (fewer at the run's end) into `out`, cleared
    /// first.
    fn fill(&mut self, out: &mut Inputs<N>, len: usize) {
        out.clear();
        let end = self.k.saturating_add(len).min(self.n);
        let len = end - self.k;
        self.excitation
            .fill(&mut out.samples, &mut out.forcing, len);
        if let Some(f) = &mut self.filter {
            f.fill(&mut out.filter, len);
        }
        self.fill_noise(out, end);
    }

    /// The inputs of the whole run into `out`, cleared first, with the excitation's
    /// (the samples, the plant's and the filter's forcing) from `plan` (made on this
    /// stream's signals, at its `ts` and `n`): the same bits as [`Self::fill`].
    fn fill_planned(
        &mut self,
        out: &mut Inputs<N>,
        plan: &ExcitationPlan,
        (stage, plant): (&Stage<N>, (&Matrix<N>, &discrete::StepMatrices<N>)),
    ) {
        assert_eq!(self.k, 0, "a plan gives the whole run");
        out.clear();
        for (c, samples) in out.samples.iter_mut().enumerate() {
            samples.extend_from_slice(plan.input_samples(c));
        }
        let (a, full) = plant;
        let poly = crate::excitation::PolyResponse::of_channels(full, &stage.channels);
        plan.forcing((a, &poly), &stage.channels, 0, &mut out.forcing);
        if let Some(f) = &stage.filter_forcing {
            f.planned(plan, &mut out.filter);
        }
        self.fill_noise(out, self.n);
    }

    /// The noises and the road's rate of the samples up to `end`.
    fn fill_noise(&mut self, out: &mut Inputs<N>, end: usize) {
        let len = end - self.k;
        self.noise.fill(&mut out.noise, len);
        if let Some(car) = &mut self.car_noise {
            car.fill(&mut out.car_noise, len);
            // ẏ0(t_k), the piece after a breakpoint within 1e-9·Ts of t_k (as for y0, §3)
            let (road, ts) = (self.road, self.ts);
            out.road_rate
                .extend((self.k..end).map(|k| road.rate(k as f64 * ts + 1e-9 * ts)));
        }
        self.k = end;
    }
}

/// The discretised plant of `N` states.
#[derive(Clone, Debug)]
struct Stage<const N: usize> {
    phi: [[f64; N]; N],
    gamma: [f64; N],
    x0: [f64; N],
    /// The continuous plant's `A` and its inputs' channels (road, disturbance), from
    /// which the forcing is generated.
    a: Matrix<N>,
    /// [`discrete::step_matrices`]`(a, Ts)`, of which `phi` and `gamma` are made.
    step: discrete::StepMatrices<N>,
    channels: [Channel<N>; 2],
    /// The comfort filter (its `forcing` empty: it is in [`Inputs::filter`]) and what
    /// generates its forcing.
    filter: Option<FilterStage<N, 1>>,
    filter_forcing: Option<Arc<dyn FilterForcing>>,
    /// The inputs of the whole run: set at construction for a precomputed run; for one
    /// generated block by block, only on demand by the methods that need them all at
    /// once ([`Simulator::whole`]).
    whole: OnceLock<Inputs<N>>,
}

/// The inputs of a run that generates them block by block: the signals, owned.
#[derive(Clone)]
struct Streamed {
    signals: [Arc<dyn Signal + Send + Sync>; 2],
    block: usize,
}

impl std::fmt::Debug for Streamed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Streamed")
            .field("block", &self.block)
            .finish_non_exhaustive()
    }
}

impl Streamed {
    fn signals(&self) -> [&dyn Signal; 2] {
        [&*self.signals[ROAD], &*self.signals[DISTURBANCE]]
    }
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
// one per simulator, matched once per run: the sizes' difference is not worth a box
#[allow(clippy::large_enum_variant)]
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
    kernel: Kernel,
    path: CommandPath,
    damper: Option<SemiActive>,
    sensors: Sensors<4>,
    sensing: Option<CarSensing>,
    /// `Some` for a run that generates its inputs block by block (more than
    /// [`STREAM_THRESHOLD`] samples); `None`: they are precomputed ([`Stage::whole`]).
    stream: Option<Streamed>,
    /// The sprung-mass reference per sample (empty: the zero reference of docs/model.md §4).
    reference: Vec<Reference>,
}

impl<const N: usize> Stage<N> {
    /// Φ and Γ with every coefficient repeated across `L` lanes, for [`StepLanes::advance`].
    fn lanes<const L: usize>(&self) -> StepLanes<N, 1, L> {
        StepLanes::new(&self.phi, &[self.gamma])
    }
    /// The discretised plant and comfort filter, without their inputs (`whole` unset) and
    /// with `x0` still to be set.
    fn new(plant: &QuarterCarPlant, comfort: Option<&LinearFilter<8>>, ts: f64) -> Self {
        let lp = plant.linear::<N>().expect("N is the plant's state count");
        let m = discrete::step_matrices(&lp.a, ts);
        let gamma = linalg::mv(&m.j0, &lp.command);
        let (filter, filter_forcing) = match comfort {
            Some(f) => {
                let acc = plant.output_matrices::<N>()[0].clone().into();
                let (stage, forcing) = FilterStage::streamed(&lp.clone().into(), &acc, f, ts)
                    .expect("the filter is instantiated for the quarter car's 4 and 5 states");
                (Some(stage), Some(forcing))
            }
            None => (None, None),
        };
        Self {
            phi: m.phi,
            gamma,
            x0: [0.0; N],
            a: lp.a,
            step: m,
            channels: [lp.inputs[ROAD], lp.inputs[DISTURBANCE]],
            filter,
            filter_forcing,
            whole: OnceLock::new(),
        }
    }

    /// Set the inputs up on `signals` for `n` samples: all of them precomputed
    /// (`block` `None`), else only the initial state's road height.
    fn prepare(
        &mut self,
        plant: &QuarterCarPlant,
        (signals, plan): ([&dyn Signal; 2], Option<&ExcitationPlan>),
        (sensors, sensing): (&Sensors<4>, Option<&CarSensing>),
        ts: f64,
        (n, precompute): (usize, bool),
        spare: Option<Inputs<N>>,
    ) {
        let mut inputs = spare.unwrap_or_default();
        inputs.clear();
        let len = if precompute { n } else { 1 };
        if precompute {
            inputs.samples.iter_mut().for_each(|v| v.reserve_exact(n));
            inputs.forcing.reserve_exact(n.saturating_sub(1));
            if self.filter.is_some() {
                inputs.filter.reserve_exact(n.saturating_sub(1));
            }
        }
        let mut stream = InputStream::new(self, signals, sensors, sensing, ts, n);
        match plan {
            Some(plan) if precompute => {
                stream.fill_planned(&mut inputs, plan, (self, (&self.a, &self.step)))
            }
            _ => stream.fill(&mut inputs, len),
        }
        drop(stream);
        self.x0 = plant.rest_state(inputs.samples[ROAD][0]);
        if precompute {
            self.whole = OnceLock::from(inputs);
        }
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
        Self::set_up(
            car,
            ([road, disturbance], None),
            sample_time,
            n,
            config,
            None,
        )
    }

    /// [`Self::with_signals`], the excitation from `plan` if there is one (made on
    /// `signals` at `sample_time` for `n` samples: [`Self::with_plan`]).
    fn set_up(
        car: QuarterCar,
        (signals, plan): ([&dyn Signal; 2], Option<&ExcitationPlan>),
        sample_time: f64,
        n: usize,
        config: &LoopConfig,
        spares: Option<&mut Spares>,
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
        let block = (n > STREAM_THRESHOLD).then_some(STREAM_BLOCK);
        Ok(Self::assemble(
            plant,
            (signals, plan),
            sample_time,
            n,
            config,
            (block, spares),
        ))
    }

    /// The [`ExcitationPlan`] of `road` and `disturbance` sampled every `sample_time` (s)
    /// for `n` samples, for [`Self::with_plan`]; `None` where a plan would not be used (a
    /// run of more than 2¹⁶ samples, whose inputs are generated during each run) or
    /// cannot be made (a signal that cannot be owned).
    pub fn plan(
        road: &dyn Signal,
        disturbance: &dyn Signal,
        sample_time: f64,
        n: usize,
    ) -> Option<ExcitationPlan> {
        if n > STREAM_THRESHOLD || n == 0 || !(sample_time.is_finite() && sample_time > 0.0) {
            return None;
        }
        ExcitationPlan::new(&[road, disturbance], sample_time, n)
    }

    /// [`Self::with_signals`] on the road and disturbance of `plan` (in that order), at
    /// its sample time and for its samples: the same simulator, its excitation summed
    /// from the plan's coefficients instead of generated afresh (for many plants on the
    /// same inputs: [`ExcitationPlan`]). A plan of more than the samples that are
    /// precomputed (2¹⁶) is not used: the inputs are then generated during each run.
    pub fn with_plan(
        car: QuarterCar,
        plan: &ExcitationPlan,
        config: &LoopConfig,
    ) -> Result<Self, SimError> {
        Self::planned(car, plan, config, None)
    }

    /// [`Self::with_plan`], its inputs written into buffers of `spares` where it keeps
    /// some of the plant's size (the same simulator, the same bits: only the memory is
    /// not fresh).
    pub fn with_plan_reusing(
        car: QuarterCar,
        plan: &ExcitationPlan,
        config: &LoopConfig,
        spares: &mut Spares,
    ) -> Result<Self, SimError> {
        Self::planned(car, plan, config, Some(spares))
    }

    /// Give this simulator's input buffers to `spares` (for
    /// [`Self::with_plan_reusing`]); the simulator is consumed.
    pub fn recycle(self, spares: &mut Spares) {
        match self.kernel {
            Kernel::Four(mut s) => s.whole.take().into_iter().for_each(|i| spares.four.push(i)),
            Kernel::Five(mut s) => s.whole.take().into_iter().for_each(|i| spares.five.push(i)),
        }
    }

    fn planned(
        car: QuarterCar,
        plan: &ExcitationPlan,
        config: &LoopConfig,
        spares: Option<&mut Spares>,
    ) -> Result<Self, SimError> {
        let [road, disturbance] = <[&dyn Signal; 2]>::try_from(plan.signals()).map_err(|_| {
            SimError::Plan(format!(
                "a quarter car has two inputs (road, disturbance), the plan {}",
                plan.signals().len()
            ))
        })?;
        let (ts, n) = (plan.sample_time(), plan.samples());
        Self::set_up(
            car,
            ([road, disturbance], Some(plan)),
            ts,
            n,
            config,
            spares,
        )
    }

    /// [`Self::with_signals`] of a valid setup, the inputs precomputed (`block` `None`) or
    /// generated block by block in blocks of `block` samples during each run (when the
    /// signals can be owned, [`Signal::to_owned_signal`]; else precomputed).
    pub(crate) fn assemble(
        plant: QuarterCarPlant,
        (signals, plan): ([&dyn Signal; 2], Option<&ExcitationPlan>),
        sample_time: f64,
        n: usize,
        config: &LoopConfig,
        (block, mut spares): (Option<usize>, Option<&mut Spares>),
    ) -> Self {
        let stream = block.and_then(|block| {
            let [road, disturbance] = signals.map(|s| s.to_owned_signal().map(Arc::from));
            Some(Streamed {
                signals: [road?, disturbance?],
                block: block.max(1),
            })
        });
        let comfort = config.comfort.as_ref();
        let setup = (&config.sensors, config.sensing.as_ref());
        let count = (n, stream.is_none());
        fn spare<I: SpareOf>(spares: &mut Option<&mut Spares>) -> Option<I> {
            spares.as_mut().and_then(|s| I::spares(s).pop())
        }
        let kernel = match plant.states() {
            4 => {
                let mut s = Stage::<4>::new(&plant, comfort, sample_time);
                let spare = spare(&mut spares);
                s.prepare(&plant, (signals, plan), setup, sample_time, count, spare);
                Kernel::Four(s)
            }
            _ => {
                let mut s = Stage::<5>::new(&plant, comfort, sample_time);
                let spare = spare(&mut spares);
                s.prepare(&plant, (signals, plan), setup, sample_time, count, spare);
                Kernel::Five(s)
            }
        };
        Self {
            plant,
            ts: sample_time,
            n,
            kernel,
            path: config.path,
            damper: config.damper,
            sensors: config.sensors,
            sensing: config.sensing,
            stream,
            reference: Vec::new(),
        }
    }

    /// The stage of `N` states (`None`: the plant has the other count).
    fn stage_of<const N: usize>(&self) -> Option<&Stage<N>> {
        let s: &dyn core::any::Any = match &self.kernel {
            Kernel::Four(s) => s,
            Kernel::Five(s) => s,
        };
        s.downcast_ref()
    }

    /// The generator of this simulator's inputs for `stage`, at sample 0 (on the owned
    /// signals: only for a simulator that generates its inputs block by block).
    fn input_stream<'s, const N: usize>(&'s self, stage: &'s Stage<N>) -> InputStream<'s, N> {
        let signals = self
            .stream
            .as_ref()
            .expect("a simulator without precomputed inputs owns its signals")
            .signals();
        let sensing = self.sensing.as_ref();
        InputStream::new(stage, signals, &self.sensors, sensing, self.ts, self.n)
    }

    /// The inputs of the whole run: precomputed, or (for a simulator that generates them
    /// block by block) computed on the first call and kept — for the methods that need
    /// them all at once: [`Self::road`], [`Self::disturbance`] and the fitness-only loop
    /// ([`Self::fitness_lanes`], [`Self::indicator_lanes`]).
    fn whole<'s, const N: usize>(&'s self, stage: &'s Stage<N>) -> &'s Inputs<N> {
        stage.whole.get_or_init(|| {
            let mut inputs = Inputs::default();
            self.input_stream(stage).fill(&mut inputs, self.n);
            inputs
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

    /// Whether the whole run's inputs are precomputed (a run of at most
    /// [`STREAM_THRESHOLD`] samples), rather than generated block by block during each
    /// run: the fitness-only loop ([`Self::indicator_lanes`]) needs them all at once, and
    /// on a simulator that streams them it computes and keeps them (`48 B` a sample and
    /// more).
    pub fn precomputes_inputs(&self) -> bool {
        self.stream.is_none()
    }

    /// Road heights `y0(t_k)` (m). (For a run of more than [`STREAM_THRESHOLD`]
    /// samples, whose inputs are generated block by block during a run, the first call
    /// computes the whole run's inputs and the simulator keeps them.)
    pub fn road(&self) -> &[f64] {
        self.input_samples(ROAD)
    }

    /// Disturbance forces `d(t_k)` (N) (see [`Self::road`] for long runs).
    pub fn disturbance(&self) -> &[f64] {
        self.input_samples(DISTURBANCE)
    }

    fn input_samples(&self, c: usize) -> &[f64] {
        match &self.kernel {
            Kernel::Four(s) => &self.whole(s).samples[c],
            Kernel::Five(s) => &self.whole(s).samples[c],
        }
    }

    /// The sensors of a car and their estimator, if the controller runs on them (§16).
    pub fn sensing(&self) -> Option<&CarSensing> {
        self.sensing.as_ref()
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
        let mut sensors = SensorLanes::<4, L>::new(&self.sensors, &[], self.ts);
        let mut sensing = self
            .sensing
            .as_ref()
            .map(|s| SensingLanes::<L>::new(s, self.ts));
        let mut path = PathLanes::<L>::new(self.path, self.ts);
        // the bank and the record live in locals during the run (see `LaneRecorder`)
        let step = stage.lanes::<L>();
        let mut bank = controllers.clone();
        bank.reset();
        let mut run = recorders.start(self.n);
        // The inputs: precomputed, one block of the whole run borrowed; else generated
        // block by block into buffers of one block, allocated once per run.
        let whole = stage.whole.get();
        let (block, mut generator) = match whole {
            Some(_) => (self.n, None),
            None => {
                let block = self.stream.as_ref().map_or(self.n, |s| s.block);
                (block, Some((self.input_stream(stage), Inputs::default())))
            }
        };
        let mut k0 = 0;
        while k0 < self.n {
            let len = block.min(self.n - k0);
            let inputs: &Inputs<N> = match (&mut generator, whole) {
                (Some((g, buffer)), _) => {
                    g.fill(buffer, len);
                    buffer
                }
                (None, Some(w)) => w,
                (None, None) => unreachable!("the inputs are precomputed or generated"),
            };
            let (road, disturbance) = (&inputs.samples[ROAD][..], &inputs.samples[DISTURBANCE][..]);
            let (forcing, filter_forcing) = (&inputs.forcing[..], &inputs.filter[..]);
            let (noise, car_noise) = (&inputs.noise[..], &inputs.car_noise[..]);
            let road_rate = &inputs.road_rate[..];
            // sample k = k0 + j
            for j in 0..len {
                let k = k0 + j;
                let t = k as f64 * self.ts;
                let d = disturbance[j];
                let meas: [[f64; L]; 4] = if let Some(car) = &mut sensing {
                    // the force between the masses just before t_k: the previous interval's
                    let mut force = if N > 4 { x[4] } else { u_prev };
                    for f in force.iter_mut() {
                        *f += d;
                    }
                    let x4 = [x[0], x[1], x[2], x[3]];
                    let car_noise = car_noise.get(j);
                    car.estimate(
                        k,
                        self.plant.car(),
                        &x4,
                        &force,
                        road[j],
                        road_rate[j],
                        car_noise,
                    )
                } else if ideal_sensors {
                    [x[0], x[1], x[2], x[3]]
                } else {
                    sensors.measure_with(k, &[x[0], x[1], x[2], x[3]], noise.get(j))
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
                        y0: road[j],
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
                    let (zl, xl) = (&z.map(LaneArray), &x.map(LaneArray));
                    let next = f.advance_with(&filter_forcing[j], zl, xl, &[LaneArray(u)]);
                    z = next.map(|v| v.0);
                }
                let mut next = step.advance(&forcing[j], &x, &[u]);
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
            k0 += len;
        }
        recorders.finish(run);
        *controllers = bank;
        result
    }

    /// Run and return the full trace.
    pub fn trace<C: Controller + Clone>(&self, controller: &mut C) -> Result<Trace, Diverged> {
        let mut tr = self.empty_trace();
        self.run(controller, &mut tr)?;
        Ok(tr)
    }

    /// A trace to record this simulator's runs into: no samples yet, and the car's
    /// measured signals named ([`Trace::car_signals`]).
    pub fn empty_trace(&self) -> Trace {
        Trace {
            car_signals: self.car_signals().to_vec(),
            ..Trace::default()
        }
    }

    /// A car's measured signals, in the order of [`Sample::car_meas`] (none without a
    /// car's sensors).
    pub fn car_signals(&self) -> &[ridelab_model::CarSignal] {
        self.sensing.as_ref().map_or(&[], |s| s.signals())
    }
}
