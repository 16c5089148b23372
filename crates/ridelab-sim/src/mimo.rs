//! The digital loop of a plant of any shape (docs/model.md §3, §8, §9, §14): `N` states,
//! `M` held commands, exogenous inputs (roads, the disturbance), `P` measured signals, and
//! the recorded outputs of its output map.
//!
//! ```text
//! ẋ = A·x + Σ_m b_m·ū_m + Σ_c (e_c·w_c(t) + r_c·ẇ_c(t))      the plant (ridelab_model::MimoPlant)
//! y = C·x + D·ū + F·w                                         every recorded signal
//! s_k = S·x(t_k)                                              the measured signals, true values
//! m_k = sensors(s_k)                                          noise, quantisation, differences (§9)
//! c_k = controller(m_k),  ū_k = path(c_k)                     per command: limits and delay (§8)
//! u̇_k = (ū_k − ū_{k−1})·(1/Ts),  u̇_0 = 0                      the control rate per command (§5)
//! x_{k+1} = Φ·x_k + Σ_m Γ_m·ū_{m,k} + w_k                     exact (Φ = e^{A·Ts}, Γ_m = ∫e^{As}ds·b_m)
//! ```
//!
//! The exogenous inputs are integrated exactly once per scenario ([`crate::excitation`]),
//! as for the quarter car; the comfort filter (ISO 2631-1 `Wk`) is an exact augmentation
//! of the plant by the filter driven by one output row (the lower block rows of the
//! augmented discretisation, [`crate::augment`]), `z_{k+1} = w_{z,k} + Σ_m Γ_{z,m}·ū_m +
//! Φ_zz·z_k + Φ_zx·x_k`, `a_w = c_f·z` (sums left to right from `+0`, unfused). The state
//! step is the fused form of the quarter car's kernel (`step_row`): per row `i`,
//! `fma(Γ_{M−1,i}, ū_{M−1}, … fma(Γ_{0,i}, ū_0, fma(Φ_{i,N−1}, x_{N−1}, … fma(Φ_{i0}, x_0,
//! w_i))))`. Outputs and measured signals are `0 + Σ c·v` in the order states, commands,
//! inputs, unfused — the bits of [`ridelab_model::MimoOutputRow::evaluate`] (terms whose
//! coefficient is zero are left out where that is exact, see `nonzero`).
//!
//! **Lanes.** [`MimoSimulator::run_lanes`] advances `L` controllers ([`MultiLanes`]) in
//! lockstep on the same plant, inputs and sensor noise, and streams every sample to a
//! [`MimoLaneRecorder`]. The lanes are held in SIMD vectors (the crate's `simd` types: eight per
//! AVX-512 register, four per AVX2 register, one per `f64` otherwise), several side by
//! side, every formula written once over [`Real`] so that each lane gets the IEEE
//! operations the scalar loop performs; the sensors, the command path and a bank that is
//! not packed work on per-lane arrays stored from the vectors. [`MimoSimulator::run_packed`]
//! also packs the controllers' law ([`PackedMultiLanes`]). It is the one implementation of
//! the loop: [`MimoSimulator::run_with`] is its one-lane instance with a scalar
//! [`MimoRecorder`], and [`MimoSimulator::run`] that with the [`MimoTrace`] recorder — so
//! each lane of a bank is bit for bit the run of its controller alone.
//!
//! **Divergence.** A lane diverges at sample `k` when its command `c_k` is not finite
//! (that sample is its last, marked dead), or at `k + 1` when the state it steps to has a
//! Euclidean norm above [`crate::DIVERGENCE_LIMIT`] (or NaN).
//!
//! **Sensors** (§9): [`Sensors`] of `P` signals (position–velocity pairs), the same
//! stage and the same draws as the quarter car's (`P = 4`).

// Matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_control::mimo::{MultiController, MultiLanes, PackedMultiLanes};
use ridelab_control::Real;
use ridelab_model::{MimoOutputRow, MimoPlant, Signal};

use crate::augment::{FilterStage, LinearFilter};
use crate::chain::{CommandPath, PathLanes};
use crate::discrete::{step_matrices, Matrix};
use crate::excitation::{Excitation, Input};
use crate::linalg::mv;
use crate::sensors::{SensorLanes, Sensors};
use crate::simd::Vector;
use crate::{Diverged, SimError, MAX_SAMPLES};

/// The loop's settings beyond the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MimoConfig<const P: usize> {
    /// Saturation, rate limit and delay, the same for every command.
    pub path: CommandPath,
    /// What the controller measures.
    pub sensors: Sensors<P>,
    /// The comfort filter and the output row it weights (`None`: `a_w` is not computed).
    pub comfort: Option<(LinearFilter<8>, usize)>,
}

/// One recorded run: every sample's time, state, inputs, commands, outputs and
/// measurements, column by column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MimoTrace {
    /// `t_k` (s).
    pub t: Vec<f64>,
    /// `x[i][k]`: state `i` at `t_k`.
    pub x: Vec<Vec<f64>>,
    /// `w[c][k]`: exogenous input `c` at `t_k`.
    pub w: Vec<Vec<f64>>,
    /// `u[m][k]`: command `m` held on `[t_k, t_{k+1})` (N), after the limits and delay.
    pub u: Vec<Vec<f64>>,
    /// `u_cmd[m][k]`: the controller's output `c_k` (N).
    pub u_cmd: Vec<Vec<f64>>,
    /// `y[r][k]`: output row `r` at `t_k`, with the commands just applied.
    pub y: Vec<Vec<f64>>,
    /// `meas[i][k]`: what the controller measured.
    pub meas: Vec<Vec<f64>>,
    /// `a_w(t_k)` (m/s²); empty without the comfort filter.
    pub a_w: Vec<f64>,
}

/// The size of a run, given to a recorder before its first sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MimoLayout {
    /// Samples `n`.
    pub samples: usize,
    /// Exogenous inputs (the length of every sample's `w`).
    pub inputs: usize,
    /// Output rows (the length of every sample's `y`).
    pub outputs: usize,
    /// Whether `a_w` is computed.
    pub comfort: bool,
}

/// Everything known at one sample instant `t_k` of one loop, handed to a [`MimoRecorder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MimoSample<'a, const N: usize, const M: usize, const P: usize> {
    /// Sample index `k`.
    pub k: usize,
    /// `t_k = k·Ts` (s).
    pub t: f64,
    /// The state `x(t_k)`.
    pub x: &'a [f64; N],
    /// The exogenous inputs `w(t_k)`, in the plant's input order.
    pub w: &'a [f64],
    /// The commands `ū_k` held on `[t_k, t_{k+1})` (N), after the limits and delay.
    pub u: &'a [f64; M],
    /// The controller's outputs `c_k` (N).
    pub u_cmd: &'a [f64; M],
    /// The control rates `u̇_k = (ū_k − ū_{k−1})·(1/Ts)`, `u̇_0 = 0` (N/s).
    pub u_dot: &'a [f64; M],
    /// The output rows `y(t_k)`, with the commands just applied.
    pub y: &'a [f64],
    /// What the controller measured, `m_k`.
    pub meas: &'a [f64; P],
    /// `a_w(t_k)` (m/s²), if the comfort filter is on.
    pub a_w: Option<f64>,
}

/// Receives every sample of one loop (an observer; `()` records nothing).
pub trait MimoRecorder<const N: usize, const M: usize, const P: usize> {
    /// Called once before the first sample.
    fn start(&mut self, _layout: &MimoLayout) {}
    /// Called for every sample, in order.
    fn record(&mut self, sample: &MimoSample<'_, N, M, P>);
}

impl<const N: usize, const M: usize, const P: usize> MimoRecorder<N, M, P> for () {
    #[inline]
    fn record(&mut self, _: &MimoSample<'_, N, M, P>) {}
}

/// The samples of `L` lockstep loops at one instant `t_k` (see [`MimoSample`]; arrays are
/// indexed by component then lane: `x[i][l]` is state `i` of lane `l`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MimoLaneSample<'a, const N: usize, const M: usize, const P: usize, const L: usize> {
    /// Sample index `k`.
    pub k: usize,
    /// `t_k = k·Ts` (s).
    pub t: f64,
    /// The states.
    pub x: &'a [[f64; L]; N],
    /// The exogenous inputs, shared by the lanes.
    pub w: &'a [f64],
    /// The held commands `ū_k` (N).
    pub u: &'a [[f64; L]; M],
    /// The controllers' outputs `c_k` (N).
    pub u_cmd: &'a [[f64; L]; M],
    /// The control rates `u̇_k` (N/s).
    pub u_dot: &'a [[f64; L]; M],
    /// The output rows, `y[r][l]`.
    pub y: &'a [[f64; L]],
    /// The measurements, `meas[i][l]`.
    pub meas: &'a [[f64; L]; P],
    /// `a_w(t_k)` (m/s²) of every lane, if the comfort filter is on.
    pub a_w: Option<&'a [f64; L]>,
    /// Lanes still in the physical range; the values of the others are meaningless.
    pub alive: &'a [bool; L],
}

/// Receives every sample of `L` lockstep loops. Any array `[R; L]` of [`MimoRecorder`]s
/// is one (lane `l` to `R[l]`, dead lanes skipped).
///
/// A run's working state is a value, [`MimoLaneRecorder::Run`], that the loop holds as a
/// local between [`MimoLaneRecorder::start`] and [`MimoLaneRecorder::finish`], so that
/// running sums can stay in registers (as [`crate::LaneRecorder`]).
pub trait MimoLaneRecorder<const N: usize, const M: usize, const P: usize, const L: usize> {
    /// What one run accumulates.
    type Run;
    /// Called once before the first sample.
    fn start(&mut self, layout: &MimoLayout) -> Self::Run;
    /// Called for every sample, in order.
    fn record(&mut self, run: &mut Self::Run, sample: &MimoLaneSample<'_, N, M, P, L>);
    /// Called once after the last sample with what the run accumulated.
    fn finish(&mut self, run: Self::Run);
}

impl<R: MimoRecorder<N, M, P>, const N: usize, const M: usize, const P: usize, const L: usize>
    MimoLaneRecorder<N, M, P, L> for [R; L]
{
    /// One lane's output rows.
    type Run = Vec<f64>;

    fn start(&mut self, layout: &MimoLayout) -> Vec<f64> {
        self.iter_mut().for_each(|r| r.start(layout));
        vec![0.0; layout.outputs]
    }

    #[inline]
    fn record(&mut self, y: &mut Vec<f64>, s: &MimoLaneSample<'_, N, M, P, L>) {
        for (l, r) in self.iter_mut().enumerate() {
            if !s.alive[l] {
                continue;
            }
            let x: [f64; N] = core::array::from_fn(|i| s.x[i][l]);
            let u: [f64; M] = core::array::from_fn(|j| s.u[j][l]);
            let u_cmd: [f64; M] = core::array::from_fn(|j| s.u_cmd[j][l]);
            let u_dot: [f64; M] = core::array::from_fn(|j| s.u_dot[j][l]);
            let meas: [f64; P] = core::array::from_fn(|i| s.meas[i][l]);
            for (yr, row) in y.iter_mut().zip(s.y) {
                *yr = row[l];
            }
            r.record(&MimoSample {
                k: s.k,
                t: s.t,
                x: &x,
                w: s.w,
                u: &u,
                u_cmd: &u_cmd,
                u_dot: &u_dot,
                y,
                meas: &meas,
                a_w: s.a_w.map(|a| a[l]),
            });
        }
    }

    fn finish(&mut self, _: Vec<f64>) {}
}

impl<const N: usize, const M: usize, const P: usize> MimoRecorder<N, M, P> for MimoTrace {
    fn start(&mut self, layout: &MimoLayout) {
        let n = layout.samples;
        let columns = |count: usize| vec![Vec::with_capacity(n); count];
        *self = MimoTrace {
            t: Vec::with_capacity(n),
            x: columns(N),
            w: columns(layout.inputs),
            u: columns(M),
            u_cmd: columns(M),
            y: columns(layout.outputs),
            meas: columns(P),
            a_w: Vec::with_capacity(if layout.comfort { n } else { 0 }),
        };
    }

    #[inline]
    fn record(&mut self, s: &MimoSample<'_, N, M, P>) {
        self.t.push(s.t);
        for (c, v) in self.x.iter_mut().zip(s.x) {
            c.push(*v);
        }
        for (c, v) in self.w.iter_mut().zip(s.w) {
            c.push(*v);
        }
        for j in 0..M {
            self.u[j].push(s.u[j]);
            self.u_cmd[j].push(s.u_cmd[j]);
        }
        for (c, v) in self.y.iter_mut().zip(s.y) {
            c.push(*v);
        }
        for (c, v) in self.meas.iter_mut().zip(s.meas) {
            c.push(*v);
        }
        if let Some(a) = s.a_w {
            self.a_w.push(a);
        }
    }
}

/// A scenario of a plant of `N` states and `M` commands measured by `P` signals, ready to
/// run: the plant discretised, the inputs integrated.
#[derive(Clone, Debug)]
pub struct MimoSimulator<const N: usize, const M: usize, const P: usize> {
    ts: f64,
    n: usize,
    phi: Matrix<N>,
    gamma: [[f64; N]; M],
    x0: [f64; N],
    forcing: Vec<[f64; N]>,
    inputs: Vec<Vec<f64>>,
    outputs: Vec<MimoOutputRow<N, M>>,
    measure: [[f64; N]; P],
    path: CommandPath,
    sensors: Sensors<P>,
    noise: Vec<[f64; P]>,
    filter: Option<FilterStage<N, M>>,
}

impl<const N: usize, const M: usize, const P: usize> MimoSimulator<N, M, P> {
    /// Discretise `plant` driven by `signals` (one per input channel, in its order) at
    /// `ts` (s) for `n` samples, starting from `x0(w(0))` (the state at rest on the inputs'
    /// initial values), recording `outputs`, measuring `S·x` (`measure`, rows: signals).
    ///
    /// The comfort filter needs `N + 8` to be one of the sizes the crate instantiates
    /// (the quarter, the half and the full car's: `N` = 4, 5, 8, 10, 14, 18).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        plant: &MimoPlant<N, M>,
        x0: impl FnOnce(&[f64]) -> [f64; N],
        signals: &[&dyn Signal],
        outputs: Vec<MimoOutputRow<N, M>>,
        measure: [[f64; N]; P],
        config: &MimoConfig<P>,
        ts: f64,
        n: usize,
    ) -> Result<Self, SimError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(SimError::SampleTime(ts));
        }
        if n == 0 || n as f64 > MAX_SAMPLES + 1.0 {
            return Err(SimError::TooManySamples(n as f64));
        }
        assert_eq!(
            signals.len(),
            plant.inputs.len(),
            "one signal per input channel"
        );
        let m = step_matrices(&plant.a, ts);
        let gamma = core::array::from_fn(|c| mv(&m.j0, &plant.commands[c]));
        let inputs: Vec<Input<'_, N>> = plant
            .inputs
            .iter()
            .zip(signals)
            .map(|(c, &signal)| Input {
                signal,
                channel: *c,
            })
            .collect();
        let exc = Excitation::new(&plant.a, &inputs, ts, n);
        let w0: Vec<f64> = exc.samples.iter().map(|s| s[0]).collect();
        let filter = match config.comfort {
            None => None,
            Some((f, row)) => {
                let out = outputs.get(row).ok_or_else(|| {
                    SimError::Comfort(format!(
                        "no output row {row} to weight (the plant has {})",
                        outputs.len()
                    ))
                })?;
                Some(FilterStage::new(plant, out, &f, signals, ts, n)?)
            }
        };
        Ok(Self {
            ts,
            n,
            phi: m.phi,
            gamma,
            x0: x0(&w0),
            forcing: exc.forcing,
            inputs: exc.samples,
            outputs,
            measure,
            path: config.path,
            sensors: config.sensors,
            noise: config.sensors.noise_samples(n),
            filter,
        })
    }

    /// Sample time `Ts` (s).
    pub fn sample_time(&self) -> f64 {
        self.ts
    }

    /// Number of samples `n`.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// `inputs()[c][k]`: exogenous input `c` at `t_k`.
    pub fn inputs(&self) -> &[Vec<f64>] {
        &self.inputs
    }

    /// Whether `a_w` is computed.
    pub fn has_comfort_filter(&self) -> bool {
        self.filter.is_some()
    }

    /// Run the closed loop with `controller` (reset first) and record every sample.
    /// Stops with [`Diverged`] when the state leaves the physical range (its Euclidean
    /// norm above [`crate::DIVERGENCE_LIMIT`]) or a command is not finite.
    pub fn run<C: MultiController<P, M>>(&self, controller: &mut C) -> Result<MimoTrace, Diverged> {
        let mut tr = MimoTrace::default();
        self.run_with(controller, &mut tr)?;
        Ok(tr)
    }

    /// Run the closed loop with `controller` (reset first), handing every sample to
    /// `recorder` (nothing is stored unless the recorder stores it). Stops with
    /// [`Diverged`] as [`Self::run`] does. The one-lane instance of [`Self::run_lanes`].
    pub fn run_with<C: MultiController<P, M>, R: MimoRecorder<N, M, P>>(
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

    /// Run `L` independent closed loops in lockstep — the one implementation of the loop.
    /// Lane `l` is controlled by lane `l` of `controllers` (reset first): an array of
    /// [`MultiController`]s or a structure-of-arrays bank
    /// ([`ridelab_control::mimo::PerCorner`] of the quarter car's banks,
    /// [`ridelab_control::mimo::StateFeedbackLanes`]). The lanes share the plant, the
    /// inputs and the sensor noise; each lane gives bit for bit what [`Self::run_with`]
    /// gives for its controller alone. A lane that diverges is reported (with the sample
    /// [`Self::run`] reports) and its samples are marked dead from then on (their values
    /// are meaningless); the others go on, and the loop stops when none is left.
    pub fn run_lanes<
        const L: usize,
        C: MultiLanes<P, M, L>,
        R: MimoLaneRecorder<N, M, P, L> + ?Sized,
    >(
        &self,
        controllers: &mut C,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        controllers.reset();
        self.dispatch(Arrays(controllers), recorder)
    }

    /// [`Self::run_lanes`] with the bank's law packed in SIMD vectors
    /// ([`PackedMultiLanes`]): the same results, bit for bit, several lanes per
    /// instruction. The bank itself is not changed (its lanes run from their reset state).
    pub fn run_packed<
        const L: usize,
        C: PackedMultiLanes<P, M, L>,
        R: MimoLaneRecorder<N, M, P, L> + ?Sized,
    >(
        &self,
        controllers: &C,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.dispatch(Packed(controllers), recorder)
    }

    /// One result per lane of [`Self::run_lanes`] with a [`MimoTrace`] recorder per lane:
    /// lane `l` is what [`Self::run`] gives for lane `l`'s controller, bit for bit.
    pub fn traces<const L: usize, C: MultiLanes<P, M, L>>(
        &self,
        controllers: &mut C,
    ) -> [Result<MimoTrace, Diverged>; L] {
        let mut traces: [MimoTrace; L] = core::array::from_fn(|_| MimoTrace::default());
        let results = self.run_lanes(controllers, &mut traces);
        let mut traces = traces.into_iter();
        results.map(|r| {
            let tr = traces.next().unwrap_or_default();
            r.map(|()| tr)
        })
    }

    /// The kernel for the processor: `L` lanes as `G` vectors of eight (AVX-512) or four
    /// (AVX2 with FMA) lanes when `L` is such a multiple, else one lane per `f64` (compiled
    /// for AVX2 and FMA when present, so that the fused multiply-adds are instructions).
    /// Every variant performs the same IEEE operations on every lane: the same bits.
    fn dispatch<const L: usize, B: Bank<P, M, L>, R: MimoLaneRecorder<N, M, P, L> + ?Sized>(
        &self,
        bank: B,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        #[cfg(target_arch = "x86_64")]
        {
            use crate::simd::{F64x4, F64x8};
            if L.is_multiple_of(8) && std::is_x86_feature_detected!("avx512f") {
                // SAFETY (each call): the processor supports AVX-512F, checked just above.
                match L / 8 {
                    1 => return unsafe { self.kernel_avx512::<F64x8, 1, L, B, R>(bank, recorder) },
                    2 => return unsafe { self.kernel_avx512::<F64x8, 2, L, B, R>(bank, recorder) },
                    _ => {}
                }
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                // SAFETY (each call): the processor supports AVX2 and FMA, checked just above.
                return unsafe {
                    match (L.is_multiple_of(4), L / 4) {
                        (true, 1) => self.kernel_avx2::<F64x4, 1, L, B, R>(bank, recorder),
                        (true, 2) => self.kernel_avx2::<F64x4, 2, L, B, R>(bank, recorder),
                        (true, 4) => self.kernel_avx2::<F64x4, 4, L, B, R>(bank, recorder),
                        _ => self.kernel_avx2::<f64, L, L, B, R>(bank, recorder),
                    }
                };
            }
        }
        self.kernel::<f64, L, L, B, R>(bank, recorder)
    }

    /// [`Self::kernel`] compiled for AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn kernel_avx512<
        V: Vector,
        const G: usize,
        const L: usize,
        B: Bank<P, M, L>,
        R: MimoLaneRecorder<N, M, P, L> + ?Sized,
    >(
        &self,
        bank: B,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.kernel::<V, G, L, B, R>(bank, recorder)
    }

    /// [`Self::kernel`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn kernel_avx2<
        V: Vector,
        const G: usize,
        const L: usize,
        B: Bank<P, M, L>,
        R: MimoLaneRecorder<N, M, P, L> + ?Sized,
    >(
        &self,
        bank: B,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        self.kernel::<V, G, L, B, R>(bank, recorder)
    }

    /// The loop on `L = G·W` lanes held in `G` vectors `V` of `W` lanes. The per-lane
    /// arrays of the sample handed to the recorder are stored from the vectors; the
    /// sensors and the command path (when not ideal) and a bank that is not packed work on
    /// those arrays, and their results are loaded back.
    #[inline(always)]
    fn kernel<
        V: Vector,
        const G: usize,
        const L: usize,
        B: Bank<P, M, L>,
        R: MimoLaneRecorder<N, M, P, L> + ?Sized,
    >(
        &self,
        mut bank: B,
        recorder: &mut R,
    ) -> [Result<(), Diverged>; L] {
        assert_eq!(G * V::W, L, "the vectors hold the lanes");
        let n = self.n;
        let at = |g: usize| g * V::W;
        // reciprocal: a multiplication in the loop instead of a division (≤ 1 ulp apart)
        let inv_ts = V::splat(1.0 / self.ts);
        let lim2 = crate::DIVERGENCE_LIMIT * crate::DIVERGENCE_LIMIT;
        let ideal_path = self.path.is_ideal();
        let ideal_sensors = self.sensors.is_ideal();
        let mut law = bank.law::<V, G>();
        let mut phi = [[V::splat(0.0); N]; N];
        let mut gamma = [[V::splat(0.0); M]; N];
        for i in 0..N {
            for j in 0..N {
                phi[i][j] = V::splat(self.phi[i][j]);
            }
            for j in 0..M {
                gamma[i][j] = V::splat(self.gamma[j][i]);
            }
        }
        let mut x = [[V::splat(0.0); N]; G];
        for xg in x.iter_mut() {
            for i in 0..N {
                xg[i] = V::splat(self.x0[i]);
            }
        }
        let mut z = [[V::splat(0.0); 8]; G];
        let mut u_prev = [[V::splat(0.0); M]; G];
        // the coefficients of the measured signals and the output rows, in vectors
        // (S's nonzero entries `(i, j, S_ij)`, row by row)
        let sensed: Vec<(usize, usize, V)> = (0..P)
            .flat_map(|i| {
                nonzero(&self.measure[i])
                    .into_iter()
                    .map(move |(j, c)| (i, j, c))
            })
            .map(|(i, j, c)| (i, j, V::splat(c)))
            .collect();
        let rows: Vec<Row<V>> = (self.outputs.iter())
            .map(|r| Row::new(r, self.inputs.len()))
            .collect();
        let mut sensors = SensorLanes::<P, L>::new(&self.sensors, &self.noise, self.ts);
        let mut paths: [PathLanes<L>; M] =
            core::array::from_fn(|_| PathLanes::new(self.path, self.ts));
        // the sample's per-lane arrays
        let mut xs = [[0.0; L]; N];
        let mut ms = [[0.0; L]; P];
        let mut ucs = [[0.0; L]; M];
        let mut us = [[0.0; L]; M];
        let mut uds = [[0.0; L]; M];
        let mut ys = vec![[0.0; L]; self.outputs.len()];
        let mut aws = [0.0; L];
        let mut w = vec![0.0; self.inputs.len()];
        let mut alive = [true; L];
        // vectors with a dead lane, whose state is zeroed after every step
        let mut dead = [false; G];
        let mut result = [Ok(()); L];
        let mut run = recorder.start(&MimoLayout {
            samples: n,
            inputs: self.inputs.len(),
            outputs: self.outputs.len(),
            comfort: self.filter.is_some(),
        });
        for k in 0..n {
            let t = k as f64 * self.ts;
            for (wc, s) in w.iter_mut().zip(&self.inputs) {
                *wc = s[k];
            }

            // what the controllers measure
            let mut meas = [[V::splat(0.0); P]; G];
            measured(&sensed, &x, &mut meas);
            for g in 0..G {
                for i in 0..P {
                    meas[g][i].store(&mut ms[i][at(g)..]);
                }
            }
            if !ideal_sensors {
                ms = sensors.measure(k, &ms);
                for g in 0..G {
                    for i in 0..P {
                        meas[g][i] = V::load(&ms[i][at(g)..]);
                    }
                }
            }
            // their commands, and the commands held
            let u_cmd = law.commands(&meas, &ms, self.ts);
            let mut u = u_cmd;
            for g in 0..G {
                for j in 0..M {
                    u_cmd[g][j].store(&mut ucs[j][at(g)..]);
                }
            }
            if !ideal_path {
                for j in 0..M {
                    us[j] = paths[j].apply(&ucs[j]);
                    for g in 0..G {
                        u[g][j] = V::load(&us[j][at(g)..]);
                    }
                }
            }
            for g in 0..G {
                // a non-finite command ends its lane at this sample
                let mut flags = V::splat(0.0);
                for j in 0..M {
                    flags = u_cmd[g][j].flag_unless_finite(flags);
                }
                if flags.any_nonzero() {
                    let mut f = [0.0; 16];
                    flags.store(&mut f);
                    for (l, fl) in f.iter().enumerate().take(V::W) {
                        if *fl != 0.0 && alive[at(g) + l] {
                            alive[at(g) + l] = false;
                            result[at(g) + l] = Err(Diverged { sample: k, time: t });
                        }
                    }
                }
                for i in 0..N {
                    x[g][i].store(&mut xs[i][at(g)..]);
                }
                for j in 0..M {
                    let r = crate::rate_of(k, u[g][j], u_prev[g][j], inv_ts);
                    r.store(&mut uds[j][at(g)..]);
                }
                u_prev[g] = u[g];
                if let Some(f) = &self.filter {
                    f.output(&z[g]).store(&mut aws[at(g)..]);
                }
            }
            // the output rows, the vectors side by side (their sums are chains of
            // dependent additions: independent chains overlap)
            for (yr, row) in ys.iter_mut().zip(&rows) {
                let y = row.eval(&x, &u, &w);
                for g in 0..G {
                    y[g].store(&mut yr[at(g)..]);
                }
            }
            recorder.record(
                &mut run,
                &MimoLaneSample {
                    k,
                    t,
                    x: &xs,
                    w: &w,
                    u: if ideal_path { &ucs } else { &us },
                    u_cmd: &ucs,
                    u_dot: &uds,
                    y: &ys,
                    meas: &ms,
                    a_w: self.filter.is_some().then_some(&aws),
                    alive: &alive,
                },
            );
            if k + 1 == n || !alive.contains(&true) {
                break;
            }
            let forcing = &self.forcing[k];
            for g in 0..G {
                if let Some(f) = &self.filter {
                    z[g] = f.advance(k, &z[g], &x[g], &u[g]);
                }
                // a loop, not `array::from_fn`, whose closure is not always inlined (then
                // it runs outside the caller's instruction set)
                let mut next = [V::splat(0.0); N];
                for i in 0..N {
                    next[i] =
                        crate::step_row(&phi[i], &gamma[i], V::splat(forcing[i]), &x[g], &u[g]);
                }
                // a state out of the physical range (or NaN) ends its lane at k + 1
                let flags = crate::norm2(&next).flag_unless_at_most(lim2, V::splat(0.0));
                if flags.any_nonzero() || dead[g] {
                    let mut f = [0.0; 16];
                    flags.store(&mut f);
                    for (l, fl) in f.iter().enumerate().take(V::W) {
                        if *fl != 0.0 && alive[at(g) + l] {
                            alive[at(g) + l] = false;
                            result[at(g) + l] = Err(Diverged {
                                sample: k + 1,
                                time: (k + 1) as f64 * self.ts,
                            });
                        }
                    }
                    dead[g] = (0..V::W).any(|l| !alive[at(g) + l]);
                    // dead lanes start from zero, so that they stay finite
                    for v in next.iter_mut().chain(z[g].iter_mut()) {
                        let mut lanes = [0.0; 16];
                        v.store(&mut lanes);
                        for (l, c) in lanes.iter_mut().enumerate().take(V::W) {
                            if !alive[at(g) + l] {
                                *c = 0.0;
                            }
                        }
                        *v = V::load(&lanes);
                    }
                }
                x[g] = next;
            }
            if !alive.contains(&true) {
                break;
            }
        }
        recorder.finish(run);
        result
    }
}

/// A bank of `L` lanes as the kernel drives it: through its lane arrays ([`Arrays`]) or
/// packed in the kernel's vectors ([`Packed`]).
trait Bank<const P: usize, const M: usize, const L: usize> {
    /// The law on `G` vectors `V` of lanes, from the lanes' reset state.
    fn law<V: Vector, const G: usize>(&mut self) -> impl Law<V, G, P, M, L>;
}

/// The commands of `G` vectors of lanes.
trait Law<V, const G: usize, const P: usize, const M: usize, const L: usize> {
    /// The commands from the measurements, given both as vectors `m` and as the per-lane
    /// arrays `arrays` they were loaded from (or stored to).
    fn commands(&mut self, m: &[[V; P]; G], arrays: &[[f64; L]; P], dt: f64) -> [[V; M]; G];
}

/// A [`MultiLanes`] bank, driven through its lane arrays (reset by the caller).
struct Arrays<'c, C>(&'c mut C);

impl<C: MultiLanes<P, M, L>, const P: usize, const M: usize, const L: usize> Bank<P, M, L>
    for Arrays<'_, C>
{
    fn law<V: Vector, const G: usize>(&mut self) -> impl Law<V, G, P, M, L> {
        Arrays(&mut *self.0)
    }
}

impl<
        V: Vector,
        C: MultiLanes<P, M, L>,
        const G: usize,
        const P: usize,
        const M: usize,
        const L: usize,
    > Law<V, G, P, M, L> for Arrays<'_, C>
{
    #[inline(always)]
    fn commands(&mut self, _: &[[V; P]; G], arrays: &[[f64; L]; P], dt: f64) -> [[V; M]; G] {
        let c = self.0.commands(arrays, dt);
        let mut u = [[V::splat(0.0); M]; G];
        for g in 0..G {
            for j in 0..M {
                u[g][j] = V::load(&c[j][g * V::W..]);
            }
        }
        u
    }
}

/// A [`PackedMultiLanes`] bank, its law packed in the kernel's vectors.
struct Packed<'c, C>(&'c C);

/// The packed states of a bank's vectors.
struct PackedLaw<
    C: PackedMultiLanes<P, M, L>,
    V: Vector,
    const G: usize,
    const P: usize,
    const M: usize,
    const L: usize,
>([C::Packed<V>; G]);

impl<C: PackedMultiLanes<P, M, L>, const P: usize, const M: usize, const L: usize> Bank<P, M, L>
    for Packed<'_, C>
{
    fn law<V: Vector, const G: usize>(&mut self) -> impl Law<V, G, P, M, L> {
        let mut p = [self.0.pack(|_| V::splat(0.0)); G];
        for (g, pg) in p.iter_mut().enumerate() {
            *pg = self.0.pack(|a: &[f64; L]| V::load(&a[g * V::W..]));
        }
        PackedLaw::<C, V, G, P, M, L>(p)
    }
}

impl<
        C: PackedMultiLanes<P, M, L>,
        V: Vector,
        const G: usize,
        const P: usize,
        const M: usize,
        const L: usize,
    > Law<V, G, P, M, L> for PackedLaw<C, V, G, P, M, L>
{
    #[inline(always)]
    fn commands(&mut self, m: &[[V; P]; G], _: &[[f64; L]; P], dt: f64) -> [[V; M]; G] {
        let mut u = [[V::splat(0.0); M]; G];
        for g in 0..G {
            u[g] = C::packed_commands(&mut self.0[g], &m[g], dt);
        }
        u
    }
}

/// An output row `y = c·x + D·ū + F·w` in the kernel: its nonzero coefficients
/// (`nonzero`), those of the state and the commands repeated across the lanes.
struct Row<V> {
    state: Vec<(usize, V)>,
    command: Vec<(usize, V)>,
    inputs: Vec<(usize, f64)>,
}

impl<V: Real> Row<V> {
    /// The row `r` of a plant with `channels` inputs.
    fn new<const N: usize, const M: usize>(r: &MimoOutputRow<N, M>, channels: usize) -> Self {
        let splat = |v: &[f64]| -> Vec<(usize, V)> {
            (nonzero(v).into_iter())
                .map(|(j, c)| (j, V::splat(c)))
                .collect()
        };
        Self {
            state: splat(&r.state),
            command: splat(&r.command),
            inputs: nonzero(&r.inputs[..r.inputs.len().min(channels)]),
        }
    }

    /// `y = 0 + Σ c·x + Σ d·ū + Σ f·w` of `G` vectors of lanes side by side, the terms in
    /// the order of [`MimoOutputRow::evaluate`] without those whose coefficient is zero.
    #[inline(always)]
    fn eval<const N: usize, const M: usize, const G: usize>(
        &self,
        x: &[[V; N]; G],
        u: &[[V; M]; G],
        w: &[f64],
    ) -> [V; G] {
        let mut s = [V::splat(0.0); G];
        for &(j, c) in &self.state {
            for g in 0..G {
                s[g] = s[g] + c * x[g][j];
            }
        }
        for &(j, d) in &self.command {
            for g in 0..G {
                s[g] = s[g] + d * u[g][j];
            }
        }
        for &(i, f) in &self.inputs {
            let p = V::splat(f * w[i]);
            for g in 0..G {
                s[g] = s[g] + p;
            }
        }
        s
    }
}

/// The measured signals `m_i = 0 + Σ_j S_ij·x_j` of `G` vectors of lanes (`m` zero on
/// entry) from `S`'s nonzero entries `(i, j, S_ij)` in row order ([`nonzero`]).
#[inline(always)]
fn measured<V: Real, const N: usize, const P: usize, const G: usize>(
    sensed: &[(usize, usize, V)],
    x: &[[V; N]; G],
    m: &mut [[V; P]; G],
) {
    for &(i, j, c) in sensed {
        for g in 0..G {
            m[g][i] = m[g][i] + c * x[g][j];
        }
    }
}

/// The nonzero coefficients `(index, c)` of `v`, in order. Where they multiply finite
/// values in a sum that starts at `+0` (the measured signals and the output rows: the
/// states, the commands of a lane still alive and the inputs are finite), the others may
/// be left out: a zero coefficient adds `±0`, which leaves
/// unchanged every sum that is not `−0`, and such a sum never is (in round-to-nearest only
/// `−0 + −0` is `−0`).
fn nonzero(v: &[f64]) -> Vec<(usize, f64)> {
    v.iter()
        .copied()
        .enumerate()
        .filter(|&(_, c)| c != 0.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ridelab_model::random::Rng;

    /// Values with zeros of both signs, tiny and large magnitudes, and cancellations.
    fn values(seed: u64, count: usize) -> Vec<f64> {
        let mut rng = Rng::new(seed, 3);
        (0..count)
            .map(|i| match i % 7 {
                0 => 0.0,
                1 => -0.0,
                2 => 1e-300 * rng.normal(),
                3 => 1e12 * rng.normal(),
                _ => rng.normal(),
            })
            .collect()
    }

    #[test]
    fn rows_without_zero_terms_are_evaluate_bit_for_bit() {
        for seed in 0..2000 {
            let v = values(seed, 8 + 2 + 3 + 8 + 2 + 3);
            let mut row = MimoOutputRow::<8, 2> {
                name: "y",
                state: core::array::from_fn(|j| v[j]),
                command: [v[8], v[9]],
                inputs: v[10..13].to_vec(),
            };
            if seed % 3 == 0 {
                // a row whose every term is a zero: the sum must stay +0
                row.state = [0.0, -0.0, 0.0, 0.0, -0.0, 0.0, 0.0, 0.0];
            }
            let x: [f64; 8] = core::array::from_fn(|j| v[13 + j]);
            let u = [v[21], v[22]];
            let w = &v[23..26];
            let want = row.evaluate(&x, &u, w);
            let got = Row::<f64>::new(&row, w.len()).eval(&[x], &[u], w)[0];
            assert_eq!(got.to_bits(), want.to_bits(), "seed {seed}");
            // a measured signal: the state terms alone, the zero ones left out
            let dense = MimoOutputRow::<8, 0> {
                name: "m",
                state: row.state,
                command: [],
                inputs: vec![],
            }
            .evaluate(&x, &[], &[]);
            let sensed: Vec<(usize, usize, f64)> = nonzero(&row.state)
                .into_iter()
                .map(|(j, c)| (0, j, c))
                .collect();
            let mut m = [[0.0; 1]; 1];
            measured(&sensed, &[x], &mut m);
            assert_eq!(m[0][0].to_bits(), dense.to_bits(), "seed {seed}");
        }
    }
}
