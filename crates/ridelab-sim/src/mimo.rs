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
//! x_{k+1} = Φ·x_k + Σ_m Γ_m·ū_{m,k} + w_k                     exact (Φ = e^{A·Ts}, Γ_m = ∫e^{As}ds·b_m)
//! ```
//!
//! The exogenous inputs are integrated exactly once per scenario ([`crate::excitation`]),
//! as for the quarter car; the comfort filter (ISO 2631-1 `Wk`) is an exact augmentation
//! of the plant by the filter driven by one output row ([`crate::augment`] for one
//! command). The loop is the scalar reference of any plant; the quarter car's lane
//! kernels ([`crate::Simulator`]) are its specialisation for `N = 4, 5`, `M = 1`.
//!
//! **Sensors** (§9) for `P` signals laid out in position–velocity pairs (`s_{2j}` a
//! position, `s_{2j+1}` its rate: a quarter car's `[ys, ẏs, yus, ẏus]`, a half car's two
//! corners `[zbf, żbf, zf, żf, zbr, żbr, zr, żr]`): `m_i = Q_i(s_i + σ_i·n_i)`, with `P`
//! standard normal draws per sample from [`ridelab_model::random::Rng`] (the sensors'
//! seed, stream 0) in signal order, sample after sample; with differenced velocities
//! `m_{2j+1,k} = (m_{2j,k} − m_{2j,k−1})/Ts` for `k ≥ 1`, 0 at `k = 0`. For `P = 4` this
//! is exactly [`crate::Sensors`]' sequence.

// Matrix loops index several arrays by one index: clearest as index loops.
#![allow(clippy::needless_range_loop)]

use ridelab_control::mimo::MultiController;
use ridelab_model::random::Rng;
use ridelab_model::{Channel, MimoOutputRow, MimoPlant, Signal};

use crate::augment::LinearFilter;
use crate::chain::{CommandPath, PathLanes};
use crate::discrete::{step_matrices, Matrix};
use crate::excitation::{Excitation, Input};
use crate::linalg::mv;
use crate::sensors::{quantize, Velocity};
use crate::{Diverged, SimError, DIVERGENCE_LIMIT, MAX_SAMPLES};

/// The sensors of `P` signals (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MimoSensors<const P: usize> {
    /// Noise standard deviations `σ_i` (the signal's unit), ≥ 0.
    pub noise: [f64; P],
    /// Quantisation steps `q_i` (the signal's unit), ≥ 0; 0: none.
    pub quantization: [f64; P],
    /// Where the velocities (odd signals) come from.
    pub velocity: Velocity,
    /// Seed of the noise.
    pub seed: u64,
}

impl<const P: usize> MimoSensors<P> {
    /// Exact measurements.
    pub const IDEAL: Self = Self {
        noise: [0.0; P],
        quantization: [0.0; P],
        velocity: Velocity::Measured,
        seed: 1,
    };

    /// The quarter car's settings repeated for each of the `P/4` corners (`P` a multiple
    /// of 4).
    pub fn per_corner(s: &crate::Sensors) -> Self {
        debug_assert_eq!(P % 4, 0);
        Self {
            noise: core::array::from_fn(|i| s.noise[i % 4]),
            quantization: core::array::from_fn(|i| s.quantization[i % 4]),
            velocity: s.velocity,
            seed: s.seed,
        }
    }

    fn is_ideal(&self) -> bool {
        self.noise == [0.0; P]
            && self.quantization == [0.0; P]
            && self.velocity == Velocity::Measured
    }

    /// The scaled noise `σ_i·n_{i,k}` of `n` samples (empty if every `σ_i` is 0).
    fn noise_samples(&self, n: usize) -> Vec<[f64; P]> {
        if self.noise == [0.0; P] {
            return Vec::new();
        }
        let mut rng = Rng::new(self.seed, 0);
        (0..n)
            .map(|_| {
                let z: [f64; P] = core::array::from_fn(|_| rng.normal());
                core::array::from_fn(|i| self.noise[i] * z[i])
            })
            .collect()
    }
}

/// The loop's settings beyond the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MimoConfig<const P: usize> {
    /// Saturation, rate limit and delay, the same for every command.
    pub path: CommandPath,
    /// What the controller measures.
    pub sensors: MimoSensors<P>,
    /// The comfort filter and the output row it weights (`None`: `a_w` is not computed).
    pub comfort: Option<(LinearFilter<8>, usize)>,
}

/// The Wk filter's discrete update, driven by one output row.
#[derive(Clone, Debug)]
struct FilterStage<const N: usize, const M: usize> {
    phi_zz: [[f64; 8]; 8],
    phi_zx: [[f64; 8]; N],
    gamma: [[f64; 8]; M],
    c: [f64; 8],
    forcing: Vec<[f64; 8]>,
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
    sensors: MimoSensors<P>,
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
                let out = outputs
                    .get(row)
                    .ok_or_else(|| SimError::Actuator(format!("no output row {row} to weight")))?;
                Some(match N {
                    4 => filter_stage::<N, M, 12>(plant, out, &f, signals, ts, n),
                    5 => filter_stage::<N, M, 13>(plant, out, &f, signals, ts, n),
                    8 => filter_stage::<N, M, 16>(plant, out, &f, signals, ts, n),
                    10 => filter_stage::<N, M, 18>(plant, out, &f, signals, ts, n),
                    14 => filter_stage::<N, M, 22>(plant, out, &f, signals, ts, n),
                    18 => filter_stage::<N, M, 26>(plant, out, &f, signals, ts, n),
                    _ => {
                        return Err(SimError::Actuator(format!(
                            "the comfort filter is not instantiated for a plant of {N} states"
                        )))
                    }
                })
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
    /// norm above [`DIVERGENCE_LIMIT`]) or a command is not finite.
    pub fn run<C: MultiController<P, M>>(&self, controller: &mut C) -> Result<MimoTrace, Diverged> {
        let n = self.n;
        let mut tr = MimoTrace {
            t: Vec::with_capacity(n),
            x: vec![Vec::with_capacity(n); N],
            w: vec![Vec::with_capacity(n); self.inputs.len()],
            u: vec![Vec::with_capacity(n); M],
            u_cmd: vec![Vec::with_capacity(n); M],
            y: vec![Vec::with_capacity(n); self.outputs.len()],
            meas: vec![Vec::with_capacity(n); P],
            a_w: Vec::with_capacity(if self.filter.is_some() { n } else { 0 }),
        };
        controller.reset();
        let ideal_path = self.path.is_ideal();
        let ideal_sensors = self.sensors.is_ideal();
        let mut path = PathLanes::<M>::new(self.path, self.ts);
        let mut prev_pos = [0.0; P];
        let mut x = self.x0;
        let mut z = [0.0; 8];
        for k in 0..n {
            let t = k as f64 * self.ts;
            let w: Vec<f64> = self.inputs.iter().map(|s| s[k]).collect();
            let mut meas = [0.0; P];
            for (mi, row) in meas.iter_mut().zip(&self.measure) {
                *mi = dot(row, &x);
            }
            if !ideal_sensors {
                meas = self.sense(k, &meas, &mut prev_pos);
            }
            let u_cmd = controller.commands(&meas, self.ts);
            if u_cmd.iter().any(|c| !c.is_finite()) {
                return Err(Diverged { sample: k, time: t });
            }
            let u = if ideal_path {
                u_cmd
            } else {
                path.apply(&u_cmd)
            };
            tr.t.push(t);
            for i in 0..N {
                tr.x[i].push(x[i]);
            }
            for (c, v) in w.iter().enumerate() {
                tr.w[c].push(*v);
            }
            for j in 0..M {
                tr.u[j].push(u[j]);
                tr.u_cmd[j].push(u_cmd[j]);
            }
            for (r, row) in self.outputs.iter().enumerate() {
                tr.y[r].push(row.evaluate(&x, &u, &w));
            }
            for i in 0..P {
                tr.meas[i].push(meas[i]);
            }
            if let Some(f) = &self.filter {
                tr.a_w.push(dot(&f.c, &z));
            }
            if k + 1 == n {
                break;
            }
            if let Some(f) = &self.filter {
                let wz = &f.forcing[k];
                let mut next = [0.0; 8];
                for i in 0..8 {
                    let mut s = wz[i];
                    for j in 0..M {
                        s += f.gamma[j][i] * u[j];
                    }
                    for j in 0..8 {
                        s += f.phi_zz[i][j] * z[j];
                    }
                    for j in 0..N {
                        s += f.phi_zx[j][i] * x[j];
                    }
                    next[i] = s;
                }
                z = next;
            }
            let mut next = [0.0; N];
            for i in 0..N {
                let mut s = self.forcing[k][i];
                for j in 0..N {
                    s = self.phi[i][j].mul_add(x[j], s);
                }
                for j in 0..M {
                    s = self.gamma[j][i].mul_add(u[j], s);
                }
                next[i] = s;
            }
            let r2 = next.iter().fold(0.0, |a, v| v.mul_add(*v, a));
            // NaN compares false: a non-finite state diverged too
            let in_range = r2 <= DIVERGENCE_LIMIT * DIVERGENCE_LIMIT;
            if !in_range {
                return Err(Diverged {
                    sample: k + 1,
                    time: (k + 1) as f64 * self.ts,
                });
            }
            x = next;
        }
        Ok(tr)
    }

    /// §9 on the true signals `s` at sample `k`.
    fn sense(&self, k: usize, s: &[f64; P], prev_pos: &mut [f64; P]) -> [f64; P] {
        let sn = &self.sensors;
        let mut m = [0.0; P];
        for i in 0..P {
            let noise = self.noise.get(k).map_or(0.0, |w| w[i]);
            m[i] = quantize(s[i] + noise, sn.quantization[i]);
        }
        if sn.velocity == Velocity::Difference {
            for v in (1..P).step_by(2) {
                let pos = m[v - 1];
                m[v] = if k == 0 {
                    0.0
                } else {
                    (pos - prev_pos[v - 1]) / self.ts
                };
                prev_pos[v - 1] = pos;
            }
        }
        m
    }
}

fn dot<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    let mut s = 0.0;
    for i in 0..K {
        s += a[i] * b[i];
    }
    s
}

/// The filter driven by `output` of `plant`, augmented and discretised (`NM = N + 8`).
fn filter_stage<const N: usize, const M: usize, const NM: usize>(
    plant: &MimoPlant<N, M>,
    output: &MimoOutputRow<N, M>,
    filter: &LinearFilter<8>,
    signals: &[&dyn Signal],
    ts: f64,
    n: usize,
) -> FilterStage<N, M> {
    assert_eq!(NM, N + 8, "the augmented system has N + 8 states");
    let mut a: Matrix<NM> = [[0.0; NM]; NM];
    for i in 0..N {
        a[i][..N].copy_from_slice(&plant.a[i]);
    }
    for i in 0..8 {
        for j in 0..N {
            a[N + i][j] = filter.b[i] * output.state[j];
        }
        a[N + i][N..].copy_from_slice(&filter.a[i]);
    }
    let widen = |top: &[f64; N], low: &dyn Fn(usize) -> f64| -> [f64; NM] {
        core::array::from_fn(|i| if i < N { top[i] } else { low(i - N) })
    };
    let m = step_matrices(&a, ts);
    let gamma: [[f64; NM]; M] = core::array::from_fn(|c| {
        let b = widen(&plant.commands[c], &|i| filter.b[i] * output.command[c]);
        mv(&m.j0, &b)
    });
    let inputs: Vec<Input<'_, NM>> = plant
        .inputs
        .iter()
        .zip(signals)
        .zip(&output.inputs)
        .map(|((ch, &signal), &f)| Input {
            signal,
            channel: Channel {
                value: widen(&ch.value, &|i| filter.b[i] * f),
                rate: widen(&ch.rate, &|_| 0.0),
            },
        })
        .collect();
    let exc = Excitation::new(&a, &inputs, ts, n);
    FilterStage {
        phi_zz: core::array::from_fn(|i| core::array::from_fn(|j| m.phi[N + i][N + j])),
        phi_zx: core::array::from_fn(|j| core::array::from_fn(|i| m.phi[N + i][j])),
        gamma: core::array::from_fn(|c| core::array::from_fn(|i| gamma[c][N + i])),
        c: filter.c,
        forcing: exc
            .forcing
            .iter()
            .map(|w| core::array::from_fn(|i| w[N + i]))
            .collect(),
    }
}
