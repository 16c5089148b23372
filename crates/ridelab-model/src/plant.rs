//! The plant as the simulator sees it: a linear state-space model of `N` states with one
//! held command, exogenous inputs with their own input vectors, and the outputs that are
//! recorded (docs/model.md §1, §5, §8).
//!
//! ```text
//! ẋ = A·x + b·ū + Σ_c (e_c·w_c(t) + r_c·ẇ_c(t))       x ∈ ℝᴺ, ū the held command (N)
//! y = C·x + D·ū + F·w                                  the recorded outputs
//! ```
//!
//! Every exogenous input `w_c` (the road height, the disturbance force; the half car's
//! rear road is a second road channel) is a [`Channel`]: the vector its value enters
//! through and the vector its rate enters through (a road acts through the tire's
//! stiffness on `y0` and its damping on `ẏ0`).
//!
//! The quarter car is one instance in two sizes ([`QuarterCarPlant`]):
//!
//! | actuator | `N` | state | the force on the masses `F` |
//! |---|---|---|---|
//! | ideal | 4 | `[ys, ẏs, yus, ẏus]` | `ū + d` |
//! | first order, `τ·ḟa = ū − fa` | 5 | `[ys, ẏs, yus, ẏus, fa]` | `fa + d` |
//!
//! (docs/model.md §8.5: the actuator force is a fifth continuous state, integrated exactly
//! with the other four.) Its outputs are the sprung acceleration `ÿs = (−[bs(ẏs − ẏus) +
//! ks(ys − yus)] + f + d)/ms` with `f = ū` (ideal) or `f = fa` (first order), the suspension
//! travel `ys − yus` and the dynamic tire force `kt(yus − y0)`; [`QuarterCarPlant::outputs`]
//! evaluates them, and [`QuarterCarPlant::output_matrices`] gives the same map as
//! `(C, D, F)` rows for analysis (exact augmentation by a filter, transfer functions).
//!
//! The general shape is [`MimoPlant`]: `N` states and `M` held commands, each command with
//! its own input vector (the columns of `B`), the same exogenous [`Channel`]s, and output
//! rows [`MimoOutputRow`] with one `D` entry per command:
//!
//! ```text
//! ẋ = A·x + B·ū + Σ_c (e_c·w_c(t) + r_c·ẇ_c(t))       ū ∈ ℝᴹ the held commands (N)
//! y = C·x + D·ū + F·w
//! ```
//!
//! The quarter car's [`LinearPlant`] and [`OutputRow`] are its `M = 1` instance (`From`
//! converts them); the half car ([`crate::half_car::HalfCarPlant`]) is `M = 2`.

use alloc::vec::Vec;

use crate::{positive, ModelError, QuarterCar};

/// How one exogenous input `w(t)` enters a plant of `N` states: `value·w + rate·ẇ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel<const N: usize> {
    /// Input vector of the signal's value (state units per signal unit per second).
    pub value: [f64; N],
    /// Input vector of the signal's rate.
    pub rate: [f64; N],
}

/// A linear time-invariant plant `ẋ = A·x + b·ū + Σ_c (value_c·w_c + rate_c·ẇ_c)`.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearPlant<const N: usize> {
    /// State matrix `A` (1/s, 1/s² entries), row-major.
    pub a: [[f64; N]; N],
    /// Input vector of the held command `ū` (N): state units per N per second.
    pub command: [f64; N],
    /// The exogenous inputs, in the order the simulator is given their signals.
    pub inputs: Vec<Channel<N>>,
}

/// A linear time-invariant plant with `N` states and `M` held commands — the general
/// shape of which [`LinearPlant`] is the instance `M = 1` (`From` converts it):
///
/// ```text
/// ẋ = A·x + Σ_j commands_j·ū_j + Σ_c (value_c·w_c + rate_c·ẇ_c)
/// ```
///
/// The half car is `M = 2` (front, rear; [`crate::half_car`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MimoPlant<const N: usize, const M: usize> {
    /// State matrix `A` (1/s, 1/s² entries), row-major.
    pub a: [[f64; N]; N],
    /// One input vector per held command `ū_j` (N): state units per N per second. These
    /// are the columns of the `N×M` command matrix `B`.
    pub commands: [[f64; N]; M],
    /// The exogenous inputs, in the order the simulator is given their signals.
    pub inputs: Vec<Channel<N>>,
}

impl<const N: usize, const M: usize> MimoPlant<N, M> {
    /// `ẋ = A·x + B·ū + Σ_c (value_c·w_c + rate_c·ẇ_c)` for the state `x`, the held
    /// commands `u` (N), and the exogenous inputs' values `w` and rates `w_rate`, one each
    /// per channel in [`Self::inputs`]' order (a missing entry counts as 0).
    pub fn derivative(&self, x: &[f64; N], u: &[f64; M], w: &[f64], w_rate: &[f64]) -> [f64; N] {
        core::array::from_fn(|i| {
            let mut s = 0.0;
            for (a, xj) in self.a[i].iter().zip(x) {
                s += a * xj;
            }
            for (b, uj) in self.commands.iter().zip(u) {
                s += b[i] * uj;
            }
            for (c, ch) in self.inputs.iter().enumerate() {
                s += ch.value[i] * w.get(c).copied().unwrap_or(0.0)
                    + ch.rate[i] * w_rate.get(c).copied().unwrap_or(0.0);
            }
            s
        })
    }
}

impl<const N: usize> From<LinearPlant<N>> for MimoPlant<N, 1> {
    fn from(p: LinearPlant<N>) -> Self {
        Self {
            a: p.a,
            commands: [p.command],
            inputs: p.inputs,
        }
    }
}

/// The actuator between the held command `ū` and the force on the masses
/// (docs/model.md §8.5).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ActuatorModel {
    /// The force is the held command: `f_a(t) = ū_k`.
    #[default]
    Ideal,
    /// `τ·ḟ_a = ū(t) − f_a`, `f_a(0) = 0`: a first-order lag with time constant `τ` (s).
    FirstOrder {
        /// Time constant `τ` (s), > 0.
        time_constant: f64,
    },
}

impl ActuatorModel {
    /// The number of plant states the actuator adds (0 or 1).
    pub fn states(&self) -> usize {
        match self {
            Self::Ideal => 0,
            Self::FirstOrder { .. } => 1,
        }
    }
}

/// One row of an output map `y = c·x + d·ū + f·w` (units of the output per unit of each).
#[derive(Clone, Debug, PartialEq)]
pub struct OutputRow<const N: usize> {
    /// Output name as in the trace.
    pub name: &'static str,
    /// `c`: per state.
    pub state: [f64; N],
    /// `d`: per N of held command.
    pub command: f64,
    /// `f`: per unit of each exogenous input, in the plant's input order.
    pub inputs: Vec<f64>,
}

/// One row of an output map `y = c·x + D·ū + f·w` of a plant with `M` commands — the
/// general shape of which [`OutputRow`] is the instance `M = 1` (`From` converts it).
#[derive(Clone, Debug, PartialEq)]
pub struct MimoOutputRow<const N: usize, const M: usize> {
    /// Output name as in the trace.
    pub name: &'static str,
    /// `c`: per state.
    pub state: [f64; N],
    /// `D`'s row: per N of each held command.
    pub command: [f64; M],
    /// `f`: per unit of each exogenous input, in the plant's input order.
    pub inputs: Vec<f64>,
}

impl<const N: usize, const M: usize> MimoOutputRow<N, M> {
    /// `y = c·x + D·ū + f·w` for the state `x`, the held commands `u` (N) and the
    /// exogenous inputs' values `w` (in the plant's input order; a missing entry counts
    /// as 0), in the output's unit.
    pub fn evaluate(&self, x: &[f64; N], u: &[f64; M], w: &[f64]) -> f64 {
        let mut s = 0.0;
        for (c, xi) in self.state.iter().zip(x) {
            s += c * xi;
        }
        for (d, ui) in self.command.iter().zip(u) {
            s += d * ui;
        }
        for (f, wi) in self.inputs.iter().zip(w) {
            s += f * wi;
        }
        s
    }
}

impl<const N: usize> From<OutputRow<N>> for MimoOutputRow<N, 1> {
    fn from(r: OutputRow<N>) -> Self {
        Self {
            name: r.name,
            state: r.state,
            command: [r.command],
            inputs: r.inputs,
        }
    }
}

/// The recorded outputs of the quarter car at one instant, for `L` lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCarOutputs<const L: usize> {
    /// Sprung acceleration `ÿs` (m/s²).
    pub ys_ddot: [f64; L],
    /// The actuator force `f_a` acting at this instant (N): `ū_k` for the ideal actuator.
    pub force: [f64; L],
}

/// The quarter car with its actuator, as a plant of `N = 4 + actuator states` states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCarPlant {
    car: QuarterCar,
    actuator: ActuatorModel,
    inv_ms: f64,
}

/// Index of the road input among the quarter car's exogenous inputs.
pub const ROAD: usize = 0;
/// Index of the disturbance force among the quarter car's exogenous inputs.
pub const DISTURBANCE: usize = 1;

impl QuarterCarPlant {
    /// The car driven through `actuator` (a time constant must be finite and > 0).
    pub fn new(car: QuarterCar, actuator: ActuatorModel) -> Result<Self, ModelError> {
        if let ActuatorModel::FirstOrder { time_constant } = actuator {
            positive("time_constant", time_constant)?;
        }
        Ok(Self {
            car,
            actuator,
            inv_ms: 1.0 / car.params().sprung_mass,
        })
    }

    /// `1/ms` (1/kg), as the loop uses it.
    pub fn inv_sprung_mass(&self) -> f64 {
        self.inv_ms
    }

    /// The car.
    pub fn car(&self) -> &QuarterCar {
        &self.car
    }

    /// The actuator.
    pub fn actuator(&self) -> ActuatorModel {
        self.actuator
    }

    /// The number of states `N` (4 or 5).
    pub fn states(&self) -> usize {
        4 + self.actuator.states()
    }

    /// The state-space model with `N` states; `None` if `N` is not [`Self::states`].
    /// Inputs: `[road (y0, ẏ0), disturbance d]` ([`ROAD`], [`DISTURBANCE`]).
    pub fn linear<const N: usize>(&self) -> Option<LinearPlant<N>> {
        if N != self.states() {
            return None;
        }
        let lm = self.car.linear_model();
        let mut a = [[0.0; N]; N];
        let widen = |v: &[f64; 4]| -> [f64; N] {
            core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0))
        };
        for (row, src) in a.iter_mut().zip(&lm.a) {
            row[..4].copy_from_slice(src);
        }
        let force = widen(&lm.b_force);
        let command = match self.actuator {
            ActuatorModel::Ideal => force,
            ActuatorModel::FirstOrder { time_constant } => {
                // the lag's state drives the masses like the ideal force did
                for (row, b) in a.iter_mut().zip(&lm.b_force) {
                    row[4] = *b;
                }
                a[4][4] = -1.0 / time_constant;
                core::array::from_fn(|i| if i == 4 { 1.0 / time_constant } else { 0.0 })
            }
        };
        Some(LinearPlant {
            a,
            command,
            inputs: alloc::vec![
                Channel {
                    value: widen(&lm.e_height),
                    rate: widen(&lm.e_rate),
                },
                Channel {
                    value: force,
                    rate: [0.0; N],
                },
            ],
        })
    }

    /// The state at rest on a road of height `y0` (m): `[y0, 0, y0, 0 (, 0)]`.
    pub fn rest_state<const N: usize>(&self, y0: f64) -> [f64; N] {
        core::array::from_fn(|i| if i == 0 || i == 2 { y0 } else { 0.0 })
    }

    /// The outputs at one instant for `L` lanes: states `x[i][l]`, held commands `u`
    /// (N) and the disturbance force `d` (N). `ÿs = (−[bs(x2 − x4) + ks(x1 − x3)] + f +
    /// d)·(1/ms)` — the one formula of the sprung acceleration.
    #[inline(always)]
    pub fn outputs<const N: usize, const L: usize>(
        &self,
        x: &[[f64; L]; N],
        u: &[f64; L],
        d: f64,
    ) -> QuarterCarOutputs<L> {
        let force: [f64; L] = if N > 4 { x[4] } else { *u };
        let mut ys_ddot = [0.0; L];
        for l in 0..L {
            ys_ddot[l] = self.car.sprung_acceleration_inv(
                [x[0][l], x[1][l], x[2][l], x[3][l]],
                force[l],
                d,
                self.inv_ms,
            );
        }
        QuarterCarOutputs { ys_ddot, force }
    }

    /// The recorded outputs as rows `y = c·x + d·ū + f·[y0, d]`: `ys_ddot` (m/s²),
    /// `suspension_travel` (m), `tire_force` (N, dynamic). They equal [`Self::outputs`]
    /// up to rounding (tested).
    pub fn output_matrices<const N: usize>(&self) -> [OutputRow<N>; 3] {
        let p = self.car.params();
        let (ms, ks, bs, kt) = (
            p.sprung_mass,
            p.suspension_stiffness,
            p.suspension_damping,
            p.tire_stiffness,
        );
        let mut acc = [0.0; N];
        acc[..4].copy_from_slice(&[-ks / ms, -bs / ms, ks / ms, bs / ms]);
        let command = match self.actuator {
            ActuatorModel::Ideal => 1.0 / ms,
            ActuatorModel::FirstOrder { .. } => {
                acc[4] = 1.0 / ms;
                0.0
            }
        };
        let row = |name, f: &dyn Fn(usize) -> f64, command, inputs| OutputRow {
            name,
            state: core::array::from_fn(f),
            command,
            inputs,
        };
        [
            row("ys_ddot", &|i| acc[i], command, alloc::vec![0.0, 1.0 / ms]),
            row(
                "suspension_travel",
                &|i| [1.0, 0.0, -1.0, 0.0].get(i).copied().unwrap_or(0.0),
                0.0,
                alloc::vec![0.0, 0.0],
            ),
            row(
                "tire_force",
                &|i| if i == 2 { kt } else { 0.0 },
                0.0,
                alloc::vec![-kt, 0.0],
            ),
        ]
    }
}

impl From<QuarterCar> for QuarterCarPlant {
    fn from(car: QuarterCar) -> Self {
        Self::new(car, ActuatorModel::Ideal).expect("the ideal actuator has no parameters")
    }
}

impl<const N0: usize, const M: usize> MimoPlant<N0, M> {
    /// This plant with `actuator` on each of its `M` commands, as a plant of `N` states
    /// (docs/model.md §8.5): the ideal actuator gives the plant itself (`N = N0`); a
    /// first-order one appends one lag state per command (`N = N0 + M`, lag `j` at index
    /// `N0 + j`), which drives the states as command `j` did, `τ·ḟa_j = ū_j − fa_j`,
    /// `fa_j(0) = 0`. The exogenous inputs enter as before (the disturbance still adds to
    /// the force directly). `None` if `N` is not that size.
    pub fn with_actuator<const N: usize>(
        &self,
        actuator: ActuatorModel,
    ) -> Option<MimoPlant<N, M>> {
        if N != N0 + M * actuator.states() {
            return None;
        }
        let widen = |v: &[f64; N0]| -> [f64; N] {
            core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0))
        };
        let mut a = [[0.0; N]; N];
        for (row, src) in a.iter_mut().zip(&self.a) {
            row[..N0].copy_from_slice(src);
        }
        let commands = match actuator {
            ActuatorModel::Ideal => core::array::from_fn(|j| widen(&self.commands[j])),
            ActuatorModel::FirstOrder { time_constant } => {
                for j in 0..M {
                    let lag = N0 + j;
                    for (i, row) in a.iter_mut().enumerate().take(N0) {
                        row[lag] = self.commands[j][i];
                    }
                    a[lag][lag] = -1.0 / time_constant;
                }
                core::array::from_fn(|j| {
                    core::array::from_fn(|i| {
                        if i == N0 + j {
                            1.0 / time_constant
                        } else {
                            0.0
                        }
                    })
                })
            }
        };
        Some(MimoPlant {
            a,
            commands,
            inputs: self
                .inputs
                .iter()
                .map(|c| Channel {
                    value: widen(&c.value),
                    rate: widen(&c.rate),
                })
                .collect(),
        })
    }
}

impl<const N0: usize, const M: usize> MimoOutputRow<N0, M> {
    /// This row of the plant [`MimoPlant::with_actuator`] makes: with a first-order
    /// actuator the force acting now is the lag state, so each command's coefficient moves
    /// onto its lag (`D` becomes 0); with the ideal one the row is unchanged. `None` if `N`
    /// is not the plant's size.
    pub fn with_actuator<const N: usize>(
        &self,
        actuator: ActuatorModel,
    ) -> Option<MimoOutputRow<N, M>> {
        if N != N0 + M * actuator.states() {
            return None;
        }
        let mut state: [f64; N] =
            core::array::from_fn(|i| self.state.get(i).copied().unwrap_or(0.0));
        let command = match actuator {
            ActuatorModel::Ideal => self.command,
            ActuatorModel::FirstOrder { .. } => {
                state[N0..N0 + M].copy_from_slice(&self.command);
                [0.0; M]
            }
        };
        Some(MimoOutputRow {
            name: self.name,
            state,
            command,
            inputs: self.inputs.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::QuarterCarParams;

    fn derivative<const N: usize>(
        p: &LinearPlant<N>,
        x: &[f64; N],
        u: f64,
        w: [f64; 3],
    ) -> [f64; N] {
        // w = [y0, ẏ0, d]
        core::array::from_fn(|i| {
            let mut s = p.command[i] * u
                + p.inputs[ROAD].value[i] * w[0]
                + p.inputs[ROAD].rate[i] * w[1]
                + p.inputs[DISTURBANCE].value[i] * w[2];
            for (a, xj) in p.a[i].iter().zip(x) {
                s += a * xj;
            }
            s
        })
    }

    /// The quarter car as the `M = 1` instance of the general plant: the same derivative
    /// (to rounding, 1e-12 relative: the same products summed in another order) and the
    /// same output rows.
    #[test]
    fn quarter_car_is_the_single_command_mimo_plant() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let tau = 0.005;
        let p =
            QuarterCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: tau }).unwrap();
        let lp = p.linear::<5>().unwrap();
        let mp = MimoPlant::from(lp.clone());
        let x = [0.01, -0.3, 0.004, 0.7, 3.0];
        let (u, y0, v0, d) = (1.2, 0.002, -0.05, 0.5);
        let want = derivative(&lp, &x, u, [y0, v0, d]);
        let got = mp.derivative(&x, &[u], &[y0, d], &[v0, 0.0]);
        for i in 0..5 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "row {i}"
            );
        }
        for row in p.output_matrices::<5>() {
            let mr = MimoOutputRow::from(row.clone());
            let direct = (0..5).map(|i| row.state[i] * x[i]).sum::<f64>()
                + row.command * u
                + row.inputs[0] * y0
                + row.inputs[1] * d;
            let via = mr.evaluate(&x, &[u], &[y0, d]);
            assert!((via - direct).abs() <= 1e-12 * direct.abs().max(1.0));
            assert_eq!(mr.name, row.name);
        }
    }

    #[test]
    fn ideal_plant_is_the_quarter_car() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let p = QuarterCarPlant::from(car);
        assert!(p.linear::<5>().is_none());
        let lp = p.linear::<4>().unwrap();
        let x = [0.01, -0.3, 0.004, 0.7];
        let (u, y0, v0, d) = (1.2, 0.002, -0.05, 0.5);
        let got = derivative(&lp, &x, u, [y0, v0, d]);
        let want = car.derivative(&x, u + d, y0, v0);
        for i in 0..4 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "row {i}"
            );
        }
    }

    #[test]
    fn first_order_actuator_adds_a_lag_state() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let tau = 0.005;
        let p =
            QuarterCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: tau }).unwrap();
        let lp = p.linear::<5>().unwrap();
        let x = [0.01, -0.3, 0.004, 0.7, 3.0];
        let (u, y0, v0, d) = (1.2, 0.002, -0.05, 0.5);
        let got = derivative(&lp, &x, u, [y0, v0, d]);
        // the masses feel fa + d; the lag: ḟa = (u − fa)/τ
        let want = car.derivative(&[x[0], x[1], x[2], x[3]], x[4] + d, y0, v0);
        for i in 0..4 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "row {i}"
            );
        }
        assert!((got[4] - (u - x[4]) / tau).abs() < 1e-9);
        assert!(
            QuarterCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: 0.0 }).is_err()
        );
    }

    #[test]
    fn output_rows_equal_the_output_function() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        for act in [
            ActuatorModel::Ideal,
            ActuatorModel::FirstOrder {
                time_constant: 0.01,
            },
        ] {
            let p = QuarterCarPlant::new(car, act).unwrap();
            let x5 = [0.01, -0.3, 0.004, 0.7, 3.0];
            let (u, y0, d) = (1.2, 0.002, 0.5);
            let check = |acc: f64, rows: &[f64; 3]| {
                let o = acc;
                assert!(
                    (o - rows[0]).abs() < 1e-13 * o.abs().max(1.0),
                    "{o} {}",
                    rows[0]
                );
            };
            match act {
                ActuatorModel::Ideal => {
                    let x: [[f64; 1]; 4] = core::array::from_fn(|i| [x5[i]]);
                    let o = p.outputs(&x, &[u], d);
                    let r = p.output_matrices::<4>();
                    let ev = |row: &OutputRow<4>| {
                        (0..4).map(|i| row.state[i] * x5[i]).sum::<f64>()
                            + row.command * u
                            + row.inputs[0] * y0
                            + row.inputs[1] * d
                    };
                    check(o.ys_ddot[0], &[ev(&r[0]), 0.0, 0.0]);
                    assert!((ev(&r[1]) - (x5[0] - x5[2])).abs() < 1e-16);
                    assert!((ev(&r[2]) - 2500.0 * (x5[2] - y0)).abs() < 1e-12);
                    assert_eq!(o.force, [u]);
                }
                ActuatorModel::FirstOrder { .. } => {
                    let x: [[f64; 1]; 5] = core::array::from_fn(|i| [x5[i]]);
                    let o = p.outputs(&x, &[u], d);
                    let r = p.output_matrices::<5>();
                    let ev = (0..5).map(|i| r[0].state[i] * x5[i]).sum::<f64>()
                        + r[0].command * u
                        + r[0].inputs[1] * d;
                    check(o.ys_ddot[0], &[ev, 0.0, 0.0]);
                    assert_eq!(o.force, [3.0]);
                }
            }
        }
    }
}
