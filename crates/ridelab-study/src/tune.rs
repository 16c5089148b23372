//! `ridelab tune`: the paper's multi-objective tuning (docs/model.md §6) and the engine's test
//! problems.
//!
//! The tuning problem minimises `(ψ1, …, ψ5)` (eqs. 38–42) of one simulation of the
//! scenario over the controller's gains — `k` for SMC, `(k1, k2)` for super-twisting,
//! optionally `α` — inside the `[tuning.bounds]` box. With `stability_constraint` the
//! stability conditions of docs/model.md §4 are constraints `g ≤ 0`:
//!
//! ```text
//! SMC:             g1 = Δ − k
//! super-twisting:  g1 = 2Δ − k1,   g2 = k1Δ²/(8(k1 − 2Δ)) − k2   (g2 = 0 while k1 ≤ 2Δ)
//! ```
//!
//! with `Δ = D/ms`. A candidate whose simulation diverges gets non-finite objectives and
//! so is infeasible; it never stops the run.
//!
//! Candidates of a batch are simulated in lockstep lanes ([`ridelab_sim::Simulator::run_lanes`],
//! or the fitness-only [`ridelab_sim::Simulator::fitness_lanes`]) in banks that `threads`
//! threads share, each taking the next bank left ([`crate::workers`]); lanes give the
//! same bits as separate runs, so the front is identical for any thread count.

use std::path::{Path, PathBuf};

use ridelab_control::lanes::{Lanes, PackedLanes};
use ridelab_control::{stability, Controller, ParamError};
use ridelab_moga::{
    decision, problems, Algorithm, BackgroundCheckpointWriter, BesideJob, Checkpoint, Evaluation,
    Executor, Flow, GenerationView, Individual, Nsga2, Nsga3, Observer, Parallel, Problem,
    RunResult, Termination,
};
use ridelab_sim::{Fitness, FitnessBuffers, IndicatorLanes, Indicators, Simulator};
use serde::{Serialize, Serializer};
use serde_json::Value;

use crate::half_car::{self, HalfCarIndicators, HalfCarSim};
use crate::output::{self, Entries, IndicatorValues, Number, Provenance, StabilityDocument};
use crate::scenario::controller::{BankRun, KeyValue, KindVisitor, LawModel};
use crate::scenario::tunable::{self, Scale, Tunable, Variable};
use crate::scenario::{ControllerKind, ControllerSpec, InputError, Kind, Scenario, TuningSpec};
use crate::simulate;
use crate::table::{Column, Table};
use crate::units::{self, Unit, Units};
use crate::warnings::{self, Warning};
use crate::workers::{Jobs, Pool, Round};

/// Lanes simulated in lockstep per thread: two AVX-512 vectors side by side in the
/// fitness-only loop (docs/performance.md).
const LANES: usize = 16;

/// The width of the next bank for `left ≥ 1` candidates: [`LANES`] while there are as
/// many, then 8, 4, 2, 1.
fn bank_width(left: usize) -> usize {
    match left {
        LANES.. => LANES,
        8.. => 8,
        4.. => 4,
        2 | 3 => 2,
        _ => 1,
    }
}

/// What the fitness-only loop gives for a bank of `L` (`None`: not this loop).
type FastLanes<const L: usize> = Option<[Option<Indicators>; L]>;

/// The fitness-only loop on `bank`: only ψ1–ψ5 ([`Simulator::fitness_lanes`]), or with
/// `full` every indicator, the comfort ones with the simulator's comfort filter
/// ([`Simulator::indicator_lanes`]).
fn packed_lanes<B: PackedLanes<L>, const L: usize>(
    sim: &Simulator,
    bank: &B,
    buffers: &mut FitnessBuffers<L>,
    full: bool,
) -> FastLanes<L> {
    if full {
        sim.indicator_lanes(bank, buffers)
    } else {
        sim.fitness_lanes(bank, buffers)
            .map(|r| r.map(|f| f.map(|f| f.indicators())))
    }
}

/// An indicator as an objective or constraint.
#[derive(Clone, Copy)]
struct Measure {
    name: &'static str,
    /// The quarter car's getter (`None` on the half car, read by name).
    quarter: Option<fn(&Indicators) -> f64>,
}

impl Measure {
    /// Its value in `e`.
    #[inline]
    fn of(&self, e: &Evaluated) -> f64 {
        match (e, self.quarter) {
            (Evaluated::Quarter(i), Some(get)) => get(i),
            (e, _) => e.get(self.name).unwrap_or(f64::NAN),
        }
    }
}

/// A candidate's indicators, of the scenario's car.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Evaluated {
    /// The quarter car's (docs/model.md §5, §10).
    Quarter(Indicators),
    /// The half car's (docs/model.md §14).
    Half(HalfCarIndicators),
}

impl Evaluated {
    /// The indicator `name`, if it is one of this car's (`psi3` as a number).
    pub fn get(&self, name: &str) -> Option<f64> {
        match self {
            Self::Quarter(i) => i.get(name),
            Self::Half(i) => i.get(name),
        }
    }

    /// The sign changes `psi3` (a count).
    pub fn psi3(&self) -> u64 {
        match self {
            Self::Quarter(i) => i.psi3,
            Self::Half(i) => i.psi3,
        }
    }

    /// The values in the order of the car's names (`psi3` as a number).
    pub fn values(&self) -> Vec<f64> {
        match self {
            Self::Quarter(i) => i.named().iter().map(|p| p.1).collect(),
            Self::Half(i) => i.named().iter().map(|p| p.1).collect(),
        }
    }

    /// The quarter car's indicators, if these are.
    pub fn quarter(&self) -> Option<&Indicators> {
        match self {
            Self::Quarter(i) => Some(i),
            Self::Half(_) => None,
        }
    }
}

/// The indicators as `indicators.json` writes them: name → value in the car's order,
/// `null` where not finite, `psi3` an integer.
impl Serialize for Evaluated {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Quarter(i) => IndicatorValues(*i).serialize(s),
            Self::Half(i) => i.serialize(s),
        }
    }
}

/// The simulation a tuning evaluates its candidates on.
#[derive(Clone)]
enum Engine {
    /// The quarter car's lane kernels.
    Quarter(Box<Simulator>),
    /// The half car's loop.
    Half(Box<HalfCarSim>),
}

/// The tuning problem of docs/model.md §6 and §12 for one controller on one scenario.
pub struct TuningProblem {
    scenario: Scenario,
    engine: Engine,
    tunable: Tunable,
    /// The controller every candidate starts from (its untuned parameters).
    base: ControllerSpec,
    variables: Vec<Variable>,
    names: Vec<String>,
    bounds: Vec<(f64, f64)>,
    objectives: Vec<Measure>,
    /// `[tuning.constraints]`: `value − bound ≤ 0`.
    limits: Vec<(Measure, f64)>,
    constrained: bool,
    /// Whether the ISO 2631 comfort indicators are computed (an objective or constraint
    /// needs them; they double the cost of a run).
    comfort: bool,
    /// Whether every objective and constraint is one of ψ1–ψ5 (or `ci`), so that
    /// candidates run in the fitness-only loop ([`Simulator::fitness_lanes`]).
    fitness_only: bool,
    delta: f64,
    threads: usize,
    /// Recorders kept between batches (their buffers are large).
    recorders: std::sync::Mutex<Vec<Box<dyn std::any::Any + Send>>>,
    /// The threads beyond the calling one that share [`Problem::evaluate`]'s banks,
    /// started at its first call and kept for the whole run (see [`Pool`]).
    workers: std::sync::OnceLock<std::sync::Mutex<Pool<TuningProblem>>>,
}

/// One batch's evaluation as the jobs of a [`Round`]: its banks of candidates (whole
/// banks of [`LANES`], then the rest in the narrower banks of
/// [`TuningProblem::simulate_chunk`]) and then the engine's beside jobs. Each bank's
/// indicators are kept by bank, so they do not depend on the thread that ran it.
struct Batch {
    xs: Vec<Vec<f64>>,
    /// The fitness-only loop where it applies (tuning), or full indicators (reports).
    fast: bool,
    banks: Vec<std::ops::Range<usize>>,
    results: Vec<std::sync::Mutex<Vec<Option<Evaluated>>>>,
    beside: Vec<std::sync::Mutex<Option<BesideJob>>>,
}

impl Batch {
    /// The batch of `xs` in banks of at most `widest` lanes.
    fn new(xs: &[Vec<f64>], fast: bool, widest: usize, beside: Vec<BesideJob>) -> Self {
        let mut banks = Vec::new();
        let mut first = 0;
        while first < xs.len() {
            let width = bank_width((xs.len() - first).min(widest));
            banks.push(first..first + width);
            first += width;
        }
        Batch {
            xs: xs.to_vec(),
            fast,
            results: banks.iter().map(|_| Default::default()).collect(),
            banks,
            beside: beside
                .into_iter()
                .map(|j| std::sync::Mutex::new(Some(j)))
                .collect(),
        }
    }

    /// The indicators of every candidate, in order (once every job has run).
    fn indicators(&self) -> Vec<Option<Evaluated>> {
        self.results
            .iter()
            .flat_map(|r| std::mem::take(&mut *r.lock().unwrap_or_else(|e| e.into_inner())))
            .collect()
    }
}

impl Jobs<TuningProblem> for Batch {
    fn count(&self) -> usize {
        self.banks.len() + self.beside.len()
    }

    fn run(&self, job: usize, problem: &TuningProblem) {
        match self.banks.get(job) {
            Some(bank) => {
                let r = problem.simulate_chunk(&self.xs[bank.clone()], self.fast);
                *self.results[job].lock().unwrap_or_else(|e| e.into_inner()) = r;
            }
            None => {
                let beside = &self.beside[job - self.banks.len()];
                if let Some(j) = beside.lock().unwrap_or_else(|e| e.into_inner()).take() {
                    j();
                }
            }
        }
    }
}

impl TuningProblem {
    /// A copy for a worker thread ([`Pool`]): the same problem (scenario, simulator,
    /// controllers, so the same bits), with its own recorder pool and no workers of its
    /// own.
    fn worker_copy(&self) -> Self {
        Self {
            scenario: self.scenario.clone(),
            engine: self.engine.clone(),
            tunable: self.tunable,
            base: self.base,
            variables: self.variables.clone(),
            names: self.names.clone(),
            bounds: self.bounds.clone(),
            objectives: self.objectives.clone(),
            limits: self.limits.clone(),
            constrained: self.constrained,
            comfort: self.comfort,
            fitness_only: self.fitness_only,
            delta: self.delta,
            threads: 1,
            recorders: std::sync::Mutex::new(Vec::new()),
            workers: std::sync::OnceLock::new(),
        }
    }

    /// Whether the bounds a tuning of `kind` reads (`[tuning.bounds]` and
    /// `[tuning.bounds.KIND]`) are all that kind's parameters: an error that names the key
    /// and the table to move it to otherwise.
    pub fn check_bounds(scenario: &Scenario, kind: ControllerKind) -> Result<(), InputError> {
        match kind.tunable() {
            Some(t) => Self::variables_of(scenario, kind, t).map(|_| ()),
            None => Ok(()),
        }
    }

    fn variables_of(
        scenario: &Scenario,
        kind: ControllerKind,
        tunable: Tunable,
    ) -> Result<Vec<Variable>, InputError> {
        tunable
            .variables(&scenario.tuning().bounds_for(kind), scenario.vehicle())
            .map_err(|e| {
                InputError(format!(
                    "{}: [tuning.bounds] {e} (tuning {}; a bound for another kind goes in that kind's own table [tuning.bounds.KIND], which only its tuning reads)",
                    scenario.file_name(),
                    kind.name()
                ))
            })
    }

    /// The problem for `kind` on `scenario`, evaluated on `threads`: its decision
    /// variables ([`Tunable::variables`] with `[tuning.bounds]`), the objectives of
    /// `[tuning] objectives`, the stability conditions if `stability_constraint`, and the
    /// upper bounds of `[tuning.constraints]`.
    pub fn new(
        scenario: &Scenario,
        kind: ControllerKind,
        threads: usize,
    ) -> Result<Self, InputError> {
        let t = scenario.tuning();
        let file = scenario.file_name();
        let tunable = kind.tunable().ok_or_else(|| {
            InputError(format!(
                "--controller: kind \"{}\" has no gains to tune; expected {}",
                kind.name(),
                tunable::tunable_names()
            ))
        })?;
        let variables = Self::variables_of(scenario, kind, tunable)?;
        let base = kind.tuning_base(scenario.controller(), scenario.vehicle());
        // a controller the scenario cannot build at all is refused here, not per candidate
        scenario.build_controller(&base)?;
        if t.stability_constraint() && tunable.constraint_count() == 0 {
            return Err(InputError(format!(
                "{file}: [tuning] stability_constraint: the stability conditions (docs/model.md §4) are those of smc and hosmc; kind \"{}\" has none",
                kind.name()
            )));
        }
        let half = scenario.half_car().is_some();
        let measure = |table: &str, name: &'static str| {
            let known = match half {
                true => HalfCarIndicators::NAMES.contains(&name),
                false => Indicators::getter(name).is_some(),
            };
            match known {
                true => Ok(Measure {
                    name,
                    quarter: (!half).then(|| Indicators::getter(name)).flatten(),
                }),
                false => Err(InputError(format!(
                    "{file}: [{table}] {name}: not an indicator of this car"
                ))),
            }
        };
        let objectives = t
            .objectives()
            .iter()
            .map(|n| measure("tuning", n))
            .collect::<Result<Vec<_>, _>>()?;
        let limits = t
            .constraints()
            .iter()
            .map(|(n, b)| measure("tuning.constraints", n).map(|m| (m, *b)))
            .collect::<Result<Vec<_>, _>>()?;
        let comfort = t
            .objectives()
            .iter()
            .chain(t.constraints().iter().map(|(n, _)| n))
            .any(|n| Indicators::needs_comfort(n));
        let fitness_only = objectives
            .iter()
            .chain(limits.iter().map(|(m, _)| m))
            .all(|m| Fitness::covers(m.name));
        let engine = match half {
            false => Engine::Quarter(Box::new(scenario.simulator_with(comfort)?)),
            true => Engine::Half(Box::new(half_car::prepare(scenario, comfort)?)),
        };
        Ok(Self {
            engine,
            comfort,
            fitness_only,
            scenario: scenario.clone(),
            tunable,
            base,
            names: variables
                .iter()
                .map(|v| v.parameter.variable_name())
                .collect(),
            bounds: variables.iter().map(|v| v.bounds).collect(),
            variables,
            objectives,
            limits,
            constrained: t.stability_constraint(),
            delta: stability::delta(t.disturbance_bound(), scenario.disturbed_mass()),
            threads: crate::progress::at_most_cores(threads),
            recorders: std::sync::Mutex::new(Vec::new()),
            workers: std::sync::OnceLock::new(),
        })
    }

    /// The controller specification of decision vector `x`.
    pub fn spec(&self, x: &[f64]) -> ControllerSpec {
        self.tunable.build(self.base, &self.variables, x)
    }

    /// The decision vector of `spec` (of the tuned kind): the inverse of [`Self::spec`].
    pub fn decision_vector(&self, spec: &ControllerSpec) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| {
                let value = spec.parameter(v.parameter.name).unwrap_or(f64::NAN);
                match v.parameter.scale {
                    Scale::Linear => value,
                    Scale::Log10 => value.log10(),
                }
            })
            .collect()
    }

    /// The scenario being tuned on.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The decision variables, in the order of the decision vector.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The controller every candidate starts from: its untuned parameters are fixed.
    pub fn base(&self) -> &ControllerSpec {
        &self.base
    }

    /// Whether the ISO 2631 comfort indicators are computed for every candidate.
    pub fn computes_comfort(&self) -> bool {
        self.comfort
    }

    /// The names of this car's indicators, in order.
    pub fn indicator_names(&self) -> &'static [&'static str] {
        match self.engine {
            Engine::Quarter(_) => &Indicators::NAMES,
            Engine::Half(_) => &HalfCarIndicators::NAMES,
        }
    }

    /// The unit of indicator `name` of this car, as files write it ([`units::INDICATORS`];
    /// `-` if it is not one of this car's).
    pub fn indicator_unit(&self, name: &str) -> &'static str {
        units::indicators(self.indicator_names())
            .find(|i| i.key == name)
            .map_or("-", |i| i.unit)
    }

    /// The indicators written beside the objectives in `pareto.csv`: every indicator of
    /// docs/model.md §5 (and §10 when computed) that is not an objective, without `ci`
    /// when `psi2` is one (they are the same quantity, docs/model.md §5).
    pub fn extra_indicators(&self) -> Vec<&'static str> {
        let objectives = self.obj_names();
        let is_objective = |n: &str| objectives.iter().any(|o| o == n);
        let mut names = match self.engine {
            // the half car's, comfort last (docs/model.md §14)
            Engine::Half(_) => HalfCarIndicators::NAMES
                .iter()
                .copied()
                .filter(|n| !Indicators::needs_comfort(n) && !n.starts_with("psi"))
                .collect(),
            Engine::Quarter(_) => vec![
                "rci",
                "rhi",
                "cei",
                "ci",
                "max_suspension_travel",
                "rms_suspension_travel",
                "max_tire_force_ratio",
                "max_abs_u",
                "max_abs_ys_ddot",
            ],
        };
        if self.comfort {
            names.extend(["aw_rms", "vdv", "mtvv", "crest_factor"]);
        }
        names
            .into_iter()
            .filter(|n| {
                let duplicate = *n == "ci" && is_objective("psi2");
                !(is_objective(n) || duplicate)
            })
            .collect()
    }

    /// One line saying what is tuned and what is fixed: `k in [0, 5] m/s²; fixed: alpha =
    /// 10 1/s, switching = sign`.
    pub fn describe(&self) -> String {
        let tuned: Vec<String> = self
            .variables
            .iter()
            .map(|v| {
                let (lo, hi) = (v.value(v.bounds.0), v.value(v.bounds.1));
                let scale = match v.parameter.scale {
                    Scale::Linear => "",
                    Scale::Log10 => " (searched on a log10 scale)",
                };
                format!(
                    "{} in [{lo}, {hi}] {}{scale}",
                    v.parameter.name, v.parameter.unit
                )
            })
            .collect();
        let fixed: Vec<String> = self
            .base
            .keys()
            .into_iter()
            .filter(|(k, _)| !self.variables.iter().any(|v| v.parameter.name == *k))
            .map(|(k, v)| match v {
                KeyValue::Num(v, u) => format!("{k} = {v} {u}"),
                KeyValue::Text(t) => format!("{k} = {t}"),
                KeyValue::Flag(b) => format!("{k} = {b}"),
            })
            .collect();
        let mut s = tuned.join(", ");
        if !fixed.is_empty() {
            s += &format!("; fixed: {}", fixed.join(", "));
        }
        s
    }

    /// The objectives of indicators `i`, in the order of [`Problem::obj_names`].
    pub fn objectives_of(&self, i: &Evaluated) -> Vec<f64> {
        self.objectives.iter().map(|m| m.of(i)).collect()
    }

    /// What each constraint `g ≤ 0` of [`Problem::evaluate`] is, in order, with the bound
    /// for an indicator's upper bound: the stability conditions (`g1`, `g2`), then
    /// `[tuning.constraints]`.
    pub fn constraint_names(&self) -> Vec<(String, Option<f64>)> {
        let stability = if self.constrained {
            self.tunable.constraint_count()
        } else {
            0
        };
        (1..=stability)
            .map(|i| (format!("stability condition g{i}"), None))
            .chain(
                self.limits
                    .iter()
                    .map(|(m, b)| (m.name.to_string(), Some(*b))),
            )
            .collect()
    }

    fn constraints(&self, x: &[f64], indicators: Option<&Evaluated>) -> Vec<f64> {
        let mut g = if self.constrained {
            self.tunable.constraints(&self.spec(x), self.delta)
        } else {
            vec![]
        };
        for (m, bound) in &self.limits {
            // a diverged candidate violates every bound
            g.push(indicators.map_or(f64::INFINITY, |i| m.of(i) - bound));
        }
        g
    }

    /// Simulate a chunk of candidates in structure-of-arrays banks, `LANES` at a time
    /// and the remainder in banks of 8, 4, 2, 1: the indicators of each, or `None` if its
    /// gains are invalid or its loop diverged.
    fn simulate_chunk(&self, xs: &[Vec<f64>], fast: bool) -> Vec<Option<Evaluated>> {
        let sim = match &self.engine {
            Engine::Quarter(sim) => sim,
            Engine::Half(h) => {
                // a candidate whose gains are invalid or whose loop diverged is `None`
                let specs: Vec<ControllerSpec> = xs.iter().map(|x| self.spec(x)).collect();
                return h
                    .evaluate(&specs)
                    .into_iter()
                    .map(|i| i.map(Evaluated::Half))
                    .collect();
            }
        };
        let mut out = Vec::with_capacity(xs.len());
        let mut rest = xs;
        while !rest.is_empty() {
            let (bank, tail) = rest.split_at(bank_width(rest.len()));
            let indicators = match bank.len() {
                LANES => self.lanes::<LANES>(sim, bank, fast),
                8 => self.lanes::<8>(sim, bank, fast),
                4 => self.lanes::<4>(sim, bank, fast),
                2 => self.lanes::<2>(sim, bank, fast),
                _ => self.lanes::<1>(sim, bank, fast),
            };
            out.extend(indicators.into_iter().map(|i| i.map(Evaluated::Quarter)));
            rest = tail;
        }
        out
    }

    fn lanes<const L: usize>(
        &self,
        sim: &Simulator,
        xs: &[Vec<f64>],
        fast: bool,
    ) -> Vec<Option<Indicators>> {
        struct Bank<'a, const L: usize> {
            problem: &'a TuningProblem,
            sim: &'a Simulator,
            xs: &'a [Vec<f64>],
            fast: bool,
        }
        impl<const L: usize> KindVisitor for Bank<'_, L> {
            type Out = Vec<Option<Indicators>>;
            fn visit<K: Kind>(self) -> Self::Out {
                // the bank type of the candidates' law (one variant per tuning: what is
                // not tuned is the base's)
                struct Run<'a, 'b, K: Kind, const L: usize> {
                    visit: Bank<'a, L>,
                    on: LawModel<'b>,
                    _kind: std::marker::PhantomData<K>,
                }
                impl<K: Kind, const L: usize> BankRun<L, K::Law> for Run<'_, '_, K, L> {
                    type Out = Vec<Option<Indicators>>;
                    fn with<B: PackedLanes<L> + Clone>(
                        self,
                        bank: fn(&[K::Law; L]) -> Result<B, ParamError>,
                    ) -> Self::Out {
                        let on = self.on;
                        // a candidate whose law cannot be built (an LQR design without a
                        // stabilising solution) is infeasible, like a diverged loop
                        self.visit.problem.lanes_of::<L, K::Law, B, String>(
                            self.visit.sim,
                            self.visit.xs,
                            self.visit.fast,
                            |spec| {
                                let k =
                                    spec.as_kind::<K>().ok_or("a tuning builds its own kind")?;
                                k.law(&on)
                            },
                            bank,
                            packed_lanes,
                        )
                    }
                    fn with_scalar_lanes(self) -> Self::Out
                    where
                        K::Law: Controller + Clone,
                    {
                        let on = self.on;
                        self.visit
                            .problem
                            .lanes_of::<L, K::Law, [K::Law; L], String>(
                                self.visit.sim,
                                self.visit.xs,
                                self.visit.fast,
                                |spec| {
                                    let k = spec
                                        .as_kind::<K>()
                                        .ok_or("a tuning builds its own kind")?;
                                    k.law(&on)
                                },
                                |laws| Ok(*laws),
                                // no packed form: the recording loop
                                |_, _, _, _| None,
                            )
                    }
                }
                let Some(base) = self
                    .xs
                    .first()
                    .and_then(|x| self.problem.spec(x).as_kind::<K>())
                else {
                    return Vec::new();
                };
                let scenario = &self.problem.scenario;
                scenario.with_law_model(|&on| {
                    base.with_bank(Run::<K, L> {
                        visit: self,
                        on,
                        _kind: std::marker::PhantomData,
                    })
                })
            }
        }
        self.tunable.kind().visit(Bank::<L> {
            problem: self,
            sim,
            xs,
            fast,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn lanes_of<const L: usize, C: Copy, B: Lanes<L> + Clone, E>(
        &self,
        sim: &Simulator,
        xs: &[Vec<f64>],
        fast: bool,
        build: impl Fn(&ControllerSpec) -> Result<C, E>,
        bank: impl Fn(&[C; L]) -> Result<B, ParamError>,
        fitness: impl Fn(&Simulator, &B, &mut FitnessBuffers<L>, bool) -> FastLanes<L>,
    ) -> Vec<Option<Indicators>> {
        if xs.is_empty() {
            return vec![];
        }
        // the fitness-only loop, with the indicators beyond ψ1–ψ5 (and the comfort ones,
        // of a simulator with the comfort filter) when they are wanted: the same bits as
        // the recording loop's
        let full = !(fast && self.fitness_only);
        let mut buffers = self.pooled(FitnessBuffers::<L>::default);
        let out = self.banks_of(xs, &build, &bank, |b| {
            fitness(sim, b, buffers.as_mut(), full)
        });
        // the buffers go back to the pool either way (the recording loop reuses them)
        self.pool(buffers);
        if let Some(out) = out {
            return out;
        }
        let mut rec = self.pooled(|| {
            let rec = IndicatorLanes::<L>::new(sim.car());
            // a thread that ran the fitness loop records in its buffers
            let rec = match self.take_pooled::<FitnessBuffers<L>>() {
                Some(buffers) => rec.reusing(*buffers),
                None => rec,
            };
            match self.comfort {
                true => rec.with_comfort(sim.sample_time()),
                false => rec,
            }
        });
        let out = self.banks_of(xs, &build, &bank, |b| {
            let results = sim.run_lanes(b, rec.as_mut());
            let indicators = rec.all();
            Some(core::array::from_fn(|l| {
                results[l].is_ok().then_some(indicators[l])
            }))
        });
        self.pool(rec);
        out.expect("the recording loop covers every loop")
    }

    /// A value of type `T` from the pool (its buffers are reused, not allocated per
    /// call), or a new one.
    fn pooled<T: Send + 'static>(&self, new: impl FnOnce() -> T) -> Box<T> {
        self.take_pooled().unwrap_or_else(|| Box::new(new()))
    }

    /// The pool's value of type `T`, taken out of it, if there is one.
    fn take_pooled<T: Send + 'static>(&self) -> Option<Box<T>> {
        let pooled = self.recorders.lock().ok().and_then(|mut p| {
            let i = p.iter().position(|r| r.is::<T>())?;
            Some(p.swap_remove(i))
        });
        pooled.and_then(|r| r.downcast().ok())
    }

    fn pool<T: Send + 'static>(&self, value: Box<T>) {
        if let Ok(mut p) = self.recorders.lock() {
            p.push(value);
        }
    }

    /// Run `xs` in banks of `L` with `run` (`None`: it does not cover this loop): each
    /// candidate's indicators, or `None` if its gains are invalid or its loop diverged.
    fn banks_of<const L: usize, C: Copy, B: Lanes<L> + Clone, E>(
        &self,
        xs: &[Vec<f64>],
        build: &impl Fn(&ControllerSpec) -> Result<C, E>,
        bank: &impl Fn(&[C; L]) -> Result<B, ParamError>,
        mut run: impl FnMut(&mut B) -> Option<[Option<Indicators>; L]>,
    ) -> Option<Vec<Option<Indicators>>> {
        let mut out = Vec::with_capacity(xs.len());
        for xc in xs.chunks(L) {
            let built: Vec<Option<C>> = xc.iter().map(|x| build(&self.spec(x)).ok()).collect();
            // pad a short chunk with copies of its first valid controller
            let bank = built
                .iter()
                .flatten()
                .next()
                .copied()
                .map(|fill| {
                    std::array::from_fn(|l| built.get(l).copied().flatten().unwrap_or(fill))
                })
                .and_then(|cs: [C; L]| bank(&cs).ok());
            let Some(mut b) = bank else {
                // every candidate invalid (or, impossibly, lanes that disagree)
                out.extend(xc.iter().map(|_| None));
                continue;
            };
            let results = run(&mut b)?;
            for l in 0..xc.len() {
                out.push(results[l].filter(|_| built[l].is_some()));
            }
        }
        Some(out)
    }

    /// The objectives and constraints of `xs` from their simulations' indicators.
    fn fill(&self, xs: &[Vec<f64>], out: &mut [Evaluation], sims: Vec<Option<Evaluated>>) {
        for ((x, o), i) in xs.iter().zip(out.iter_mut()).zip(sims) {
            if let Some(i) = &i {
                for (slot, m) in o.objectives.iter_mut().zip(&self.objectives) {
                    *slot = m.of(i);
                }
            }
            o.constraints = self.constraints(x, i.as_ref());
        }
    }

    /// Full indicators of each `xs[i]` (for reports), simulated in lanes on the
    /// problem's threads (the tuning's workers, with their buffers); an error names the
    /// first candidate whose loop diverged.
    pub fn indicators_batch(&self, xs: &[Vec<f64>]) -> anyhow::Result<Vec<Indicators>> {
        self.evaluated_batch_after(xs, || ())
            .0?
            .into_iter()
            .map(|e| match e {
                Evaluated::Quarter(i) => Ok(i),
                Evaluated::Half(_) => Err(anyhow::anyhow!(
                    "{}: the half car's indicators are not the quarter car's (use evaluated_batch_after)",
                    self.scenario.file_name()
                )),
            })
            .collect()
    }

    /// [`Self::indicators_batch`], this thread first running `first` while the workers
    /// start on the batch (see [`Self::run_batch_after`]).
    pub fn evaluated_batch_after<R>(
        &self,
        xs: &[Vec<f64>],
        first: impl FnOnce() -> R,
    ) -> (anyhow::Result<Vec<Evaluated>>, R) {
        // with the comfort indicators, jobs of at most 8 lanes: a finer split of the work
        // between the threads, and the recording loop's fastest width (where it runs: the
        // half car, laws without a packed form, loops the fitness-only loop does not cover)
        let widest = if self.comfort { 8 } else { LANES };
        let batch = std::sync::Arc::new(Batch::new(xs, false, widest, vec![]));
        let value = self.run_batch_after(&batch, first);
        let indicators = batch
            .indicators()
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                r.ok_or_else(|| anyhow::anyhow!("candidate {:?}: the simulation diverged", xs[i]))
            })
            .collect();
        (indicators, value)
    }

    /// Run every job of `batch` on this thread and the problem's workers (started on
    /// first use), each thread taking the next job left.
    fn run_batch(&self, batch: &std::sync::Arc<Batch>) {
        self.run_batch_after(batch, || ());
    }

    /// [`Self::run_batch`], this thread first running `first` (work of the caller's that
    /// is not one of the batch's jobs: the workers take the batch's first jobs meanwhile,
    /// and this thread the ones left); returns what `first` gave.
    fn run_batch_after<R>(&self, batch: &std::sync::Arc<Batch>, first: impl FnOnce() -> R) -> R {
        if self.threads <= 1 || batch.count() <= 1 {
            let value = first();
            (0..batch.count()).for_each(|j| batch.run(j, self));
            return value;
        }
        let round = Round::new(batch.clone() as std::sync::Arc<dyn Jobs<TuningProblem>>);
        // no more threads than the jobs of a batch (the first one's: a tuning's batches
        // are its population), each worker holding a copy of the problem
        let threads = self.threads.min(batch.count());
        let pool = self.workers.get_or_init(|| {
            std::sync::Mutex::new(Pool::start(
                (1..threads).map(|_| self.worker_copy()).collect(),
            ))
        });
        // one call at a time uses the workers; a concurrent one (two threads of a caller
        // sharing the problem) starts threads of its own
        match pool.try_lock() {
            Ok(pool) => pool.run(&round, self, first),
            Err(_) => std::thread::scope(|s| {
                for _ in 1..threads {
                    crate::workers::simulation_thread()
                        .spawn_scoped(s, || round.work(self))
                        .expect("cannot start a simulation thread");
                }
                let value = first();
                round.work(self);
                value
            }),
        }
    }

    /// Full indicators of `x` (for reports).
    pub fn indicators(&self, x: &[f64]) -> anyhow::Result<Indicators> {
        match &self.engine {
            Engine::Quarter(sim) => {
                Ok(simulate::run_with(&self.scenario, sim, &self.spec(x))?.indicators)
            }
            Engine::Half(_) => Err(self
                .scenario
                .require_quarter_car("TuningProblem::indicators")
                .expect_err("a half car")
                .into()),
        }
    }

    /// Why each candidate of `xs` gives no objectives: its controller's error, else its
    /// loop's (a divergence), else `None` (an objective that is not a number). One
    /// simulator with the comfort filter serves them all.
    pub fn failures(&self, xs: &[Vec<f64>]) -> Result<Vec<Option<anyhow::Error>>, InputError> {
        let quarter = match &self.engine {
            Engine::Quarter(_) => Some(self.scenario.simulator_with(true)?),
            Engine::Half(_) => None,
        };
        Ok(xs
            .iter()
            .map(|x| {
                let spec = self.spec(x);
                if let Err(e) = self.scenario.check_controller(&spec) {
                    return Some(e.into());
                }
                match (&self.engine, &quarter) {
                    (_, Some(sim)) => simulate::run_with(&self.scenario, sim, &spec).err(),
                    (Engine::Half(h), None) => h
                        .run(&spec)
                        .err()
                        .map(|e| anyhow::anyhow!("{}: {e}", self.scenario.file_name())),
                    (Engine::Quarter(_), None) => None,
                }
            })
            .collect())
    }

    /// One traced run of `spec` (the compromise): the warnings about it and, for an
    /// LQR, its gain.
    fn traced(&self, spec: &ControllerSpec) -> anyhow::Result<(Vec<Warning>, Option<LqrGain>)> {
        match &self.engine {
            Engine::Quarter(sim) => {
                let run = simulate::run_with(&self.scenario, sim, spec)?;
                let warnings = warnings::run(&self.scenario, &run.checks, &run.indicators);
                let gain = simulate::lqr_gain(&self.scenario, spec).map(LqrGain::Quarter);
                Ok((warnings, gain))
            }
            Engine::Half(h) => {
                let run = h
                    .run(spec)
                    .map_err(|e| anyhow::anyhow!("{}: {e}", self.scenario.file_name()))?;
                Ok((vec![], run.lqr_gain.map(LqrGain::Half)))
            }
        }
    }
}

impl Problem for TuningProblem {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn n_obj(&self) -> usize {
        self.objectives.len()
    }
    fn n_constr(&self) -> usize {
        let stability = if self.constrained {
            self.tunable.constraint_count()
        } else {
            0
        };
        stability + self.limits.len()
    }
    fn evaluate(&self, xs: &[Vec<f64>], out: &mut [Evaluation]) {
        self.evaluate_beside(xs, out, vec![]);
    }
    /// The banks and the engine's jobs are shared by this thread and the workers, each
    /// taking the next one left ([`crate::workers`]).
    fn evaluate_beside(&self, xs: &[Vec<f64>], out: &mut [Evaluation], beside: Vec<BesideJob>) {
        let batch = std::sync::Arc::new(Batch::new(xs, true, LANES, beside));
        self.run_batch(&batch);
        self.fill(xs, out, batch.indicators());
    }
    fn var_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn obj_names(&self) -> Vec<String> {
        self.objectives.iter().map(|m| m.name.to_string()).collect()
    }
}

/// What to optimise.
pub enum Target {
    /// A controller on a scenario.
    Controller(Box<TuningProblem>),
    /// A benchmark with a known front.
    Test(Parallel<problems::TestProblem>),
}

impl Target {
    fn problem(&self) -> &dyn Problem {
        match self {
            Target::Controller(p) => p.as_ref(),
            Target::Test(p) => p,
        }
    }

    /// Number of objectives.
    pub fn n_obj(&self) -> usize {
        self.problem().n_obj()
    }
}

/// Validated settings of one `tune` run.
pub struct TuneSettings {
    /// What to optimise.
    pub target: Target,
    /// How to search and when to stop.
    pub search: Search,
    /// What is optimised, as `run.json` records it ([`Self::manifest`]).
    pub recorded_target: ManifestTarget,
    /// Output folder.
    pub out: PathBuf,
    /// Continue the interrupted run in `out`.
    pub resume: bool,
    /// Start afresh even if `out` holds an interrupted run (which is then discarded);
    /// without it such a folder is an error naming `--resume` and `--force`.
    pub force: bool,
    /// The least time between two checkpoint writes (`None`:
    /// [`BackgroundCheckpointWriter::DEFAULT_INTERVAL`]); it decides how much work an
    /// interruption loses, never the result.
    pub checkpoint_interval: Option<std::time::Duration>,
    /// Testing aid: stop (as if interrupted) after this generation, leaving the checkpoint.
    pub halt_after: Option<u64>,
    /// Once set (by the Ctrl-C handler), stop after the current generation with its
    /// checkpoint written: [`Outcome::Interrupted`].
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl TuneSettings {
    /// The arguments that must match on `--resume` (`run.json`).
    pub fn manifest(&self) -> Manifest<'_> {
        Manifest {
            target: &self.recorded_target,
            search: &self.search,
        }
    }
}

/// How a tuning searches and when it stops (the budget of [`Budget`] with the stopping
/// criteria), as `run.json` records it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Search {
    /// `nsga2`, `nsga3` or `gamultiobj`.
    pub algorithm: String,
    /// Population size (`None`: NSGA-III's default for its directions).
    pub population: Option<usize>,
    /// Generations.
    pub generations: u64,
    /// Also stop after this many evaluations.
    pub max_evaluations: Option<u64>,
    /// Also stop after this much wall time (s); the only criterion that depends on timing.
    pub max_time: Option<f64>,
    /// Also stop when the hypervolume gains at most `tol` (relative) over `window`
    /// generations.
    pub hv_stall: Option<(usize, f64)>,
    /// Seed.
    pub seed: u64,
}

impl Search {
    /// Its stopping rules: the generations, and any of the others given.
    pub fn termination(&self) -> Result<Termination, InputError> {
        let mut t = Termination::generations(self.generations);
        if let Some(n) = self.max_evaluations {
            t = t.max_evaluations(n);
        }
        if let Some(s) = self.max_time {
            t = t.max_time(max_time(s)?);
        }
        if let Some((w, tol)) = self.hv_stall {
            t = t.hv_stall(w, tol);
        }
        Ok(t)
    }
}

/// `run.json`: the arguments of a tuning that must match on `--resume` (but
/// [`RESUMABLE_CHANGES`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Manifest<'a> {
    /// What is optimised.
    pub target: &'a ManifestTarget,
    /// How.
    #[serde(flatten)]
    pub search: &'a Search,
}

/// What a tuning optimises, as [`Manifest`] records it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ManifestTarget {
    /// A test problem (`--problem`).
    Problem {
        /// Its name, lowercase.
        problem: String,
        /// Its number of objectives.
        objectives: usize,
    },
    /// A controller on a scenario.
    Controller {
        /// The controller's kind.
        controller: &'static str,
        /// The scenario ([`scenario_manifest`]).
        scenario: ScenarioManifest,
        /// The `--unset` keys, in order (left out when none).
        #[serde(skip_serializing_if = "Vec::is_empty")]
        unset: Vec<String>,
        /// The `--set` overrides, in order.
        set: Vec<String>,
        /// Whether the stability conditions are constraints.
        stability_constraint: bool,
    },
}

/// The scenario's part of [`Manifest`] ([`scenario_manifest`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenarioManifest {
    /// The file (`None` for the embedded scenario).
    pub path: Option<String>,
    /// [`output::scenario_fingerprint`].
    pub fingerprint: String,
    /// The resolved scenario (every key with its default filled in), in its order.
    pub resolved: Value,
    /// Every other file read (a csv road's) → `sha256:` and the SHA-256 of its content.
    pub inputs: Entries<String, String>,
}

/// The algorithm and budget of a run: the command line's values (`None`: not given) over
/// the scenario's `[tuning]`, checked. Shared by `ridelab tune` and the Python module.
#[derive(Clone, Debug, PartialEq)]
pub struct Budget {
    /// `nsga2`, `nsga3` or `gamultiobj` (checked by [`algorithm`]).
    pub algorithm: String,
    /// Population size (`None`: NSGA-III's default for its directions, else 100).
    pub population: Option<usize>,
    /// Generations (at least 1).
    pub generations: u64,
    /// Seed.
    pub seed: u64,
}

impl Budget {
    /// `--algorithm`, `--pop`, `--gen` and `--seed` over `tuning`.
    pub fn resolve(
        tuning: &TuningSpec,
        algorithm: Option<&str>,
        population: Option<usize>,
        generations: Option<u64>,
        seed: Option<u64>,
    ) -> Result<Self, InputError> {
        let population = population.or(tuning.population());
        if let Some(n) = population.filter(|&n| n > MAX_POPULATION) {
            return Err(InputError(format!(
                "population (--pop or [tuning] population): expected at most {MAX_POPULATION}, found {n}"
            )));
        }
        let generations = generations.unwrap_or(tuning.generations() as u64);
        if generations == 0 {
            return Err(InputError("--gen: expected at least 1 generation".into()));
        }
        Ok(Self {
            algorithm: algorithm.unwrap_or(tuning.algorithm()).to_string(),
            population,
            generations,
            seed: seed.unwrap_or(tuning.seed()),
        })
    }
}

/// Build the algorithm.
pub fn algorithm(name: &str, population: Option<usize>) -> Result<Algorithm, InputError> {
    Ok(match name {
        "nsga2" => Nsga2 {
            pop_size: population.unwrap_or(100),
            ..Nsga2::default()
        }
        .into(),
        "gamultiobj" => Nsga2 {
            pop_size: population.unwrap_or(100),
            ..Nsga2::gamultiobj()
        }
        .into(),
        "nsga3" => Nsga3 {
            pop_size: population,
            ..Nsga3::default()
        }
        .into(),
        other => {
            return Err(InputError(format!(
                "--algorithm: expected nsga2 | nsga3 | gamultiobj, found {other}"
            )))
        }
    })
}

/// Stops the run once the flag is set (Ctrl-C).
struct StopOn<'a>(Option<&'a std::sync::atomic::AtomicBool>);

impl Observer for StopOn<'_> {
    fn on_generation(&mut self, _: &GenerationView<'_>) -> Flow {
        match self.0 {
            Some(f) if f.load(std::sync::atomic::Ordering::SeqCst) => Flow::Stop,
            _ => Flow::Continue,
        }
    }
}

/// Stops the run after a given generation (the `--halt-after` testing aid).
struct HaltAfter(Option<u64>);

impl Observer for HaltAfter {
    fn on_generation(&mut self, v: &GenerationView<'_>) -> Flow {
        match self.0 {
            Some(g) if v.generation() >= g => Flow::Stop,
            _ => Flow::Continue,
        }
    }
}

/// Tune `kind` on `scenario` in memory (no files, no progress): the building block of
/// `reproduce`. Returns the problem (to re-simulate members) and the run's result.
pub fn tune_in_memory(
    scenario: &Scenario,
    kind: ControllerKind,
    algorithm_name: &str,
    population: Option<usize>,
    generations: u64,
    seed: u64,
    threads: usize,
) -> anyhow::Result<(TuningProblem, RunResult)> {
    let search = Search {
        algorithm: algorithm_name.to_string(),
        population,
        generations,
        max_evaluations: None,
        max_time: None,
        hv_stall: None,
        seed,
    };
    tune_search(scenario, kind, &search, threads, None)
}

/// As [`tune_in_memory`] with every stopping rule of `search`, each generation reported
/// to `observer` (which may stop the run).
pub fn tune_search(
    scenario: &Scenario,
    kind: ControllerKind,
    search: &Search,
    threads: usize,
    observer: Option<&mut dyn ridelab_moga::Observer>,
) -> anyhow::Result<(TuningProblem, RunResult)> {
    let problem = TuningProblem::new(scenario, kind, threads)?;
    let mut executor = Executor::new(&problem, algorithm(&search.algorithm, search.population)?)
        .seed(search.seed)
        .termination(search.termination()?);
    if let Some(o) = observer {
        executor = executor.observer(o);
    }
    let result = executor
        .run()
        .map_err(|e| InputError(format!("tune: {e}")))?;
    Ok((problem, result))
}

/// Keys of the resume manifest that may change on `--resume`: they say when to stop, not
/// how to search, so a finished run can be extended (`--gen 400` after 200).
pub const RESUMABLE_CHANGES: &[&str] = &["generations", "max_evaluations", "max_time", "hv_stall"];

/// The differences between the recorded manifest and the current one, one line each
/// (`field: recorded X, now Y`), ignoring [`RESUMABLE_CHANGES`].
pub fn manifest_differences(recorded: &Value, now: &Value) -> Vec<String> {
    fn long(s: &str) -> bool {
        s.chars().count() > 60
    }
    fn show(v: &Value) -> String {
        match v {
            Value::Null => "(absent)".into(),
            Value::String(s) if long(s) => format!("a text of {} characters", s.chars().count()),
            _ => v.to_string(),
        }
    }
    fn walk(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
        if path.ends_with(".inputs") {
            // file → SHA-256: name the file whose content changed
            let (x, y) = (a.as_object(), b.as_object());
            let mut files: Vec<&String> = x.iter().chain(y.iter()).flat_map(|m| m.keys()).collect();
            files.sort();
            files.dedup();
            for f in files {
                let (r, n) = (
                    x.and_then(|m| m.get(f.as_str())),
                    y.and_then(|m| m.get(f.as_str())),
                );
                match (r, n) {
                    (Some(r), Some(n)) if r != n => out.push(format!(
                        "{f}: the file's content changed since the run started (recorded {}, now {}); resuming would mix two problems",
                        r.as_str().unwrap_or_default(),
                        n.as_str().unwrap_or_default()
                    )),
                    (Some(_), None) => out.push(format!("{f}: read by the recorded run, not now")),
                    (None, Some(_)) => out.push(format!("{f}: read now, not by the recorded run")),
                    _ => {}
                }
            }
            return;
        }
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    if path.is_empty() && RESUMABLE_CHANGES.contains(&k.as_str()) {
                        continue;
                    }
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    let null = Value::Null;
                    walk(
                        &p,
                        x.get(k).unwrap_or(&null),
                        y.get(k).unwrap_or(&null),
                        out,
                    );
                }
            }
            _ if a == b => {}
            (Value::String(x), Value::String(y)) if long(x) || long(y) => out.push(format!(
                "{path}: differs from the recorded run's (recorded {}, now {})",
                show(a),
                show(b)
            )),
            _ => out.push(format!("{path}: recorded {}, now {}", show(a), show(b))),
        }
    }
    let mut out = Vec::new();
    walk("", recorded, now, &mut out);
    out
}

/// A finished run.
pub struct Finished {
    /// The result.
    pub result: RunResult,
    /// `--resume`: the generations the checkpoint had when this invocation started.
    pub resumed_at: Option<u64>,
    /// The warnings about the compromise (also in `compromise.json`).
    pub warnings: Vec<Warning>,
}

/// Outcome of [`run`].
pub enum Outcome {
    /// The run finished and its files were written.
    Finished(Box<Finished>),
    /// `--halt-after` stopped it; the checkpoint is in the output folder.
    Halted(u64),
    /// Ctrl-C stopped it after this generation; the checkpoint is in the output folder.
    Interrupted(u64),
}

/// Run the optimisation and write its files, reporting each generation to `progress`.
pub fn run(settings: &TuneSettings, progress: &dyn crate::Progress) -> anyhow::Result<Outcome> {
    let out = output::prepare_dir(&settings.out)?;
    let checkpoint_path = out.join("checkpoint.json");
    let manifest_path = out.join("run.json");
    let problem = settings.target.problem();
    let algorithm = algorithm(&settings.search.algorithm, settings.search.population)?;
    let termination = settings.search.termination()?;

    let manifest = output::value(&settings.manifest());
    let mut resumed_at = None;
    let mut executor = if settings.resume {
        let recorded: Value = std::fs::read_to_string(&manifest_path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .ok_or_else(|| {
                InputError(format!(
                    "--resume: {} holds no interrupted run (no readable run.json)",
                    out.display()
                ))
            })?;
        let differences = manifest_differences(&recorded, &manifest);
        if !differences.is_empty() {
            return Err(InputError(format!(
                "--resume: the arguments differ from those of the run in {} (only --gen, \
                 --max-evals, --max-time and --hv-stall may change):\n  {}",
                out.display(),
                differences.join("\n  ")
            ))
            .into());
        }
        let executor = if checkpoint_path.exists() {
            let cp = Checkpoint::load(&checkpoint_path)
                .map_err(|e| InputError(format!("--resume: {e}")))?; // e names the file
            resumed_at = Some(cp.generation);
            Executor::resume(problem, cp).map_err(|e| InputError(format!("--resume: {e}")))?
        } else {
            // stopped before its first checkpoint: nothing of it is kept but its
            // arguments, so the same run starts again from its seed
            resumed_at = Some(0);
            Executor::new(problem, algorithm).seed(settings.search.seed)
        };
        if recorded != manifest {
            // a longer (or shorter) budget: record it
            output::write_atomic(
                &manifest_path,
                (serde_json::to_string_pretty(&settings.manifest())? + "\n").as_bytes(),
            )?;
        }
        executor
    } else {
        if let Some(found) = interrupted_run(&out).filter(|_| !settings.force) {
            return Err(InputError(format!(
                "{}: holds an interrupted tuning ({found}): continue it with --resume, or \
                 discard it and start again with --force",
                out.display()
            ))
            .into());
        }
        for stale in [
            "pareto.csv",
            "compromise.json",
            COMPROMISE_SCENARIO,
            "history.csv",
            "checkpoint.json",
        ] {
            let _ = std::fs::remove_file(out.join(stale));
        }
        output::write_atomic(
            &manifest_path,
            (serde_json::to_string_pretty(&settings.manifest())? + "\n").as_bytes(),
        )?;
        Executor::new(problem, algorithm).seed(settings.search.seed)
    };
    // the history's hypervolume beside the next generation's simulations (the final
    // checkpoint, written below from the result, has every value)
    executor = executor.termination(termination).defer_hypervolume(true);

    let mut writer = BackgroundCheckpointWriter::with_interval(
        &checkpoint_path,
        settings
            .checkpoint_interval
            .unwrap_or(BackgroundCheckpointWriter::DEFAULT_INTERVAL),
    );
    let mut progress =
        crate::progress::GenerationObserver::new(progress, settings.search.generations);
    let mut halt = HaltAfter(settings.halt_after);
    let mut ctrl_c = StopOn(settings.interrupt.as_deref());
    let result = {
        let mut observers = ((&mut writer, (&mut halt, &mut ctrl_c)), &mut progress);
        executor.observer(&mut observers).run()
    };
    progress.close();
    let result = result.map_err(|e| InputError(format!("tune: {e}")))?;
    // the writer's last checkpoint is the final state (`Observer::on_finish`), with the
    // last generation's deferred hypervolume; a finished run computes its files while
    // the writer writes it
    let finish_checkpoint = |writer: BackgroundCheckpointWriter| {
        writer
            .finish()
            .map_err(|e| anyhow::Error::new(e).context("cannot write the checkpoint"))
    };
    if result.termination == ridelab_moga::TerminationReason::Observer {
        finish_checkpoint(writer)?;
        let interrupted = settings
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::SeqCst));
        return Ok(if interrupted {
            Outcome::Interrupted(result.generations)
        } else {
            Outcome::Halted(result.generations)
        });
    }
    let r = results(
        &settings.target,
        &settings.search.algorithm,
        settings.search.seed,
        &result,
    )?;
    finish_checkpoint(writer)?;
    write_results(&r, &out)?;
    Ok(Outcome::Finished(Box::new(Finished {
        result,
        resumed_at,
        warnings: r.compromise.warnings,
    })))
}

/// What makes `dir` hold an interrupted tuning, in words (`None`: it holds none): a
/// `run.json` without the `compromise.json` that a finished run writes (a fresh run
/// removes the old `compromise.json` before it records its `run.json`).
fn interrupted_run(dir: &Path) -> Option<String> {
    let (manifest, checkpoint) = (dir.join("run.json"), dir.join("checkpoint.json"));
    if !manifest.exists() || dir.join("compromise.json").exists() {
        return None;
    }
    Some(match Checkpoint::load(&checkpoint) {
        Ok(cp) => format!("checkpoint.json at generation {}", cp.generation),
        Err(_) if checkpoint.exists() => "an unreadable checkpoint.json".into(),
        Err(_) => "run.json of a run stopped before its first checkpoint".into(),
    })
}

/// `history.csv`: one row per generation.
fn history_table(result: &RunResult) -> Table {
    let h = &result.history;
    let mut t = Table::new();
    t.push(
        "generation",
        Column::Count(h.iter().map(|r| r.generation).collect()),
    );
    t.push(
        "evaluations",
        Column::Count(h.iter().map(|r| r.evaluations).collect()),
    );
    let count = |f: &dyn Fn(&ridelab_moga::GenerationRecord) -> usize| {
        Column::Count(h.iter().map(|r| f(r) as u64).collect())
    };
    t.push("front_size", count(&|r| r.front_size));
    t.push("n_feasible", count(&|r| r.n_feasible));
    t.push(
        "hypervolume",
        Column::MaybeReal(h.iter().map(|r| r.hypervolume).collect()),
    );
    t.push(
        "elapsed_s",
        Column::Real(h.iter().map(|r| r.elapsed_s).collect()),
    );
    t.push(
        "evaluation_s",
        Column::Real(h.iter().map(|r| r.evaluation_s).collect()),
    );
    t
}

/// Write `pareto.csv`, `history.csv` and `compromise.json` of [`results`], side by side
/// (each write waits mostly for the disk).
///
/// `pareto.csv`: `id` (the row's 0-based number, which `index` and `knee_index` of
/// `compromise.json` refer to), the decision variables, the objectives, then for a
/// controller [`TuningProblem::extra_indicators`] and `stable` (for kinds with stability
/// conditions), then the flags `compromise` and `knee`.
fn write_results(r: &Results, out: &Path) -> anyhow::Result<()> {
    let compromise = serde_json::to_string_pretty(&r.compromise)? + "\n";
    let (pareto, history) = (r.pareto.to_csv(), r.history.to_csv());
    let mut files = vec![
        ("pareto.csv", pareto.as_bytes()),
        ("history.csv", history.as_bytes()),
        ("compromise.json", compromise.as_bytes()),
    ];
    if let Some(text) = &r.scenario {
        files.push((COMPROMISE_SCENARIO, text.as_bytes()));
    }
    std::thread::scope(|s| {
        let writes: Vec<_> = files
            .iter()
            .map(|(name, bytes)| s.spawn(move || output::write_atomic(&out.join(name), bytes)))
            .collect();
        // the first error in the files' order
        writes
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect::<anyhow::Result<Vec<()>>>()
    })?;
    Ok(())
}

/// The file of [`Results::scenario`].
pub const COMPROMISE_SCENARIO: &str = "compromise.toml";

/// `compromise.toml`: `scenario` with the compromise's controller `spec`, every default
/// written out, a csv road named by its absolute path (the file is not beside the road).
fn compromise_scenario(scenario: &Scenario, spec: &ControllerSpec) -> anyhow::Result<String> {
    let s = scenario.with_controller(*spec)?;
    let mut text = s.to_toml();
    if let Some(src) = s.road_spec().csv_source() {
        let abs = std::fs::canonicalize(&src.resolved).map_err(|e| {
            anyhow::anyhow!("{}: cannot read the road file: {e}", src.resolved.display())
        })?;
        let quoted = |p: &str| toml::Value::String(p.to_string()).to_string();
        text = text.replacen(
            &format!("path = {}", quoted(&src.path)),
            &format!("path = {}", quoted(&abs.display().to_string())),
            1,
        );
    }
    Ok(format!(
        "# ridelab tune: {} with the gains of the compromise in compromise.json.\n\
         # `ridelab simulate compromise.toml --out DIR` gives its indicators; `ridelab export\n\
         # compromise.toml --out DIR` exports the controller.\n{text}",
        scenario.file_name()
    ))
}

/// What a finished run writes, in memory (the Python module's `TuneResult`).
pub struct Results {
    /// `pareto.csv`: the final non-dominated set (see [`results`]).
    pub pareto: Table,
    /// `history.csv`: per generation the evaluations, the front's size, the feasible
    /// members, the hypervolume (missing when not computed) and the times (s).
    pub history: Table,
    /// `compromise.json`, with the warnings about the compromise.
    pub compromise: Compromise,
    /// `compromise.toml`: the tuned scenario with the compromise's controller, which
    /// `ridelab simulate` re-runs to its indicators (`None`: no controller, or no
    /// compromise).
    pub scenario: Option<String>,
}

/// `compromise.json`: what was optimised and how, the run's size and end, the front's
/// hypervolumes, the compromise (docs/model.md §6) and the knee, and for a controller the
/// compromise's gains, indicators, stability check and warnings, with the units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compromise {
    /// What produced it and what was optimised.
    #[serde(flatten)]
    pub origin: Origin,
    /// `nsga2`, `nsga3` or `gamultiobj`.
    pub algorithm: String,
    /// Seed.
    pub seed: u64,
    /// Generations run.
    pub generations: u64,
    /// Evaluations.
    pub evaluations: u64,
    /// Why the run stopped.
    pub termination: String,
    /// Members of the final non-dominated set.
    pub front_size: usize,
    /// The final set's hypervolume (`None`: not computed; see [`summary`]).
    pub hypervolume: Option<f64>,
    /// The first generation's.
    pub hypervolume_first_generation: Option<f64>,
    /// The compromise's row of `pareto.csv` (`None`: no feasible member).
    pub index: Option<usize>,
    /// The knee's row.
    pub knee_index: Option<usize>,
    /// The compromise, when there is one.
    #[serde(flatten)]
    pub chosen: Option<Chosen>,
    /// For a test problem: the distances of the front to the known one.
    #[serde(flatten)]
    pub distances: Option<FrontDistances>,
    /// What ridelab's checks found in the compromise's run.
    pub warnings: Vec<Warning>,
    /// The unit of every numeric key.
    pub units: Units,
}

/// What a [`Compromise`] is about.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Origin {
    /// A controller on a scenario.
    Controller {
        /// The scenario.
        #[serde(flatten)]
        provenance: Provenance,
        /// The controller's kind.
        controller: &'static str,
    },
    /// A test problem.
    Problem {
        /// The version of ridelab.
        ridelab_version: &'static str,
        /// Its name.
        problem: String,
    },
}

/// The compromise member of the front.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Chosen {
    /// Its decision variables (in their units, or their log10 on a log scale).
    pub variables: Entries<String, f64>,
    /// Its objectives (`psi3` a count).
    pub objectives: Entries<String, Number>,
    /// For a controller: its controller.
    #[serde(flatten)]
    pub controller: Option<ChosenController>,
}

/// The controller of the compromise.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChosenController {
    /// Its gains.
    pub gains: simulate::Gains,
    /// For `lqr`: the gain designed from its weights.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lqr_gain: Option<LqrGain>,
    /// Every indicator of its run.
    pub indicators: Evaluated,
    /// Its stability check (`None`: the kind has none).
    pub stability: Option<StabilityDocument>,
}

/// The gain `K` an LQR runs with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LqrGain {
    /// The quarter car's `K` of `c = −K·m` ([`units::LQR_GAIN`]).
    Quarter([f64; 4]),
    /// The half car's `K` (rows front, rear; [`units::HALF_CAR_LQR_GAIN`]).
    Half([[f64; 8]; 2]),
}

/// The distances of a test problem's front to its known front.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FrontDistances {
    /// The inverted generational distance.
    pub igd: f64,
    /// IGD+.
    pub igd_plus: f64,
}

/// The files of a finished run of `target` by `algorithm` from `seed` (see
/// [`write_results`]).
pub fn results(
    target: &Target,
    algorithm: &str,
    seed: u64,
    result: &RunResult,
) -> anyhow::Result<Results> {
    let problem = target.problem();
    let members: &[Individual] = &result.pareto;
    let tp = match target {
        Target::Controller(p) => Some(p.as_ref()),
        Target::Test(_) => None,
    };
    let objs = result.pareto_objectives();
    let pick = decision::compromise(&objs);
    let knee = decision::knee(&objs);
    let extra = tp.map(|p| p.extra_indicators()).unwrap_or_default();
    let has_conditions = tp.is_some_and(|p| p.scenario().stability(p.base()).is_some());
    // the front's full indicators, and one traced run of the compromise for the warnings
    // about it, run meanwhile on this thread
    let (indicators, traced) = match tp {
        Some(p) => {
            let xs: Vec<Vec<f64>> = members.iter().map(|m| m.x.clone()).collect();
            let (indicators, traced) =
                p.evaluated_batch_after(&xs, || pick.map(|i| p.traced(&p.spec(&members[i].x))));
            (indicators?, traced)
        }
        None => (vec![], None),
    };
    let mut pareto = Table::new();
    pareto.push("id", Column::Count((0..members.len() as u64).collect()));
    for (i, name) in problem.var_names().into_iter().enumerate() {
        pareto.push(name, Column::Real(members.iter().map(|m| m.x[i]).collect()));
    }
    for (i, name) in problem.obj_names().into_iter().enumerate() {
        let values = members.iter().map(|m| m.objectives[i]);
        let column = match (tp, name.as_str()) {
            (Some(_), "psi3") => Column::Count(values.map(|v| v as u64).collect()), // a count
            _ => Column::Real(values.collect()),
        };
        pareto.push(name, column);
    }
    if let Some(p) = tp {
        for name in &extra {
            pareto.push(
                *name,
                Column::Real(
                    indicators
                        .iter()
                        .map(|i| i.get(name).unwrap_or(f64::NAN))
                        .collect(),
                ),
            );
        }
        if has_conditions {
            let stable = members.iter().map(|m| {
                p.scenario()
                    .stability(&p.spec(&m.x))
                    .is_some_and(|s| s.satisfied)
            });
            pareto.push("stable", Column::Flag(stable.collect()));
        }
    }
    let flag =
        |pick: Option<usize>| Column::Flag((0..members.len()).map(|j| pick == Some(j)).collect());
    pareto.push("compromise", flag(pick));
    pareto.push("knee", flag(knee));

    let hv: Vec<f64> = result
        .history
        .iter()
        .filter_map(|r| r.hypervolume)
        .collect();
    let origin = match target {
        Target::Controller(p) => Origin::Controller {
            provenance: Provenance::of(p.scenario())?,
            controller: p.base().kind().name(),
        },
        Target::Test(tp) => Origin::Problem {
            ridelab_version: env!("CARGO_PKG_VERSION"),
            problem: tp.inner.name().to_string(),
        },
    };
    let mut units = Units::new();
    units.extend([
        ("generations", "-"),
        ("evaluations", "-"),
        ("front_size", "-"),
        ("hypervolume", "-"),
        ("hypervolume_first_generation", "-"),
    ]);
    let var_unit = |i: usize| -> String {
        match tp {
            Some(p) => {
                let v = &p.variables()[i];
                match v.parameter.scale {
                    Scale::Linear => units::file_unit(v.parameter.unit),
                    Scale::Log10 => format!("log10({})", units::file_unit(v.parameter.unit)),
                }
            }
            None => "-".into(),
        }
    };
    let obj_unit = |name: &str| -> String {
        match tp {
            Some(p) => p.indicator_unit(name).to_string(),
            None => "-".into(),
        }
    };
    let mut warnings = vec![];
    let mut chosen = None;
    let mut scenario = None;
    if let Some(i) = pick {
        let m = &members[i];
        let variables: Entries<String, f64> =
            problem.var_names().into_iter().zip(m.x.clone()).collect();
        for (j, n) in problem.var_names().into_iter().enumerate() {
            units.insert(format!("variables.{n}"), var_unit(j));
        }
        let objectives: Entries<String, Number> = problem
            .obj_names()
            .into_iter()
            .zip(&m.objectives)
            .map(|(n, &v)| {
                let v = match (tp, n.as_str()) {
                    (Some(_), "psi3") => Number::Count(indicators[i].psi3()),
                    _ => Number::Real(v),
                };
                (n, v)
            })
            .collect();
        for n in problem.obj_names() {
            units.insert(format!("objectives.{n}"), obj_unit(&n));
        }
        let controller = match tp {
            Some(p) => {
                let spec = p.spec(&m.x);
                scenario = Some(compromise_scenario(p.scenario(), &spec)?);
                units.gains(&spec);
                let (run_warnings, lqr_gain) =
                    traced.expect("the compromise's run when there is a compromise")?;
                units.indicators("indicators.", p.indicator_names());
                units.stability(&spec);
                warnings = run_warnings;
                warnings.extend(gains_on_bounds(p, &m.x));
                Some(ChosenController {
                    gains: simulate::gains(&spec),
                    lqr_gain,
                    indicators: indicators[i],
                    stability: output::stability_document(
                        &spec,
                        &p.scenario().stability(&spec),
                        p.scenario().tuning().disturbance_bound(),
                    ),
                })
            }
            None => None,
        };
        chosen = Some(Chosen {
            variables,
            objectives,
            controller,
        });
    }
    let distances = match target {
        Target::Test(tp) => {
            let front = tp.inner.pareto_front(1000);
            units.extend([("igd", "-"), ("igd_plus", "-")]);
            Some(FrontDistances {
                igd: ridelab_moga::igd(&objs, &front),
                igd_plus: ridelab_moga::igd_plus(&objs, &front),
            })
        }
        Target::Controller(_) => None,
    };
    if let Some(ChosenController {
        lqr_gain: Some(k), ..
    }) = chosen.as_ref().and_then(|c| c.controller.as_ref())
    {
        units.insert(
            "lqr_gain",
            match k {
                LqrGain::Half(_) => Unit::from(units::HALF_CAR_LQR_GAIN),
                LqrGain::Quarter(_) => Unit::Each(units::LQR_GAIN.map(String::from).to_vec()),
            },
        );
    }
    Ok(Results {
        pareto,
        history: history_table(result),
        compromise: Compromise {
            origin,
            algorithm: algorithm.to_string(),
            seed,
            generations: result.generations,
            evaluations: result.evaluations,
            termination: result.termination.to_string(),
            front_size: members.len(),
            hypervolume: hv.last().copied(),
            hypervolume_first_generation: hv.first().copied(),
            index: pick,
            knee_index: knee,
            chosen,
            distances,
            warnings,
            units,
        },
        scenario,
    })
}

/// A `gain_on_bound` warning for each tuned parameter of `x` that lies on a bound of its
/// search interval (within 0.1 % of the interval's width).
fn gains_on_bounds(p: &TuningProblem, x: &[f64]) -> Vec<Warning> {
    p.variables()
        .iter()
        .zip(x)
        .filter(|(v, &x)| {
            let (lo, hi) = v.bounds;
            let tol = 1e-3 * (hi - lo);
            x - lo <= tol || hi - x <= tol
        })
        .map(|(v, &x)| {
            let (lo, hi) = v.bounds;
            Warning {
                code: "gain_on_bound",
                message: format!(
                    "the compromise's {} = {} {} lies on a bound of its search interval [{}, {}]: the best value may lie outside",
                    v.parameter.name,
                    v.value(x),
                    v.parameter.unit,
                    v.value(lo),
                    v.value(hi)
                ),
                check: format!("[tuning.bounds] {} = [lower, upper]", v.parameter.name),
            }
        })
        .collect()
}

/// The line printed before a run: what is optimised, with what.
pub fn header(settings: &TuneSettings) -> String {
    let what = match &settings.target {
        Target::Controller(p) => format!(
            "tuning {} on {}: {}",
            p.base().kind().name(),
            p.scenario().file_name(),
            p.describe()
        ),
        Target::Test(tp) => format!(
            "test problem {}: {} variables, {} objectives",
            tp.inner.name(),
            tp.bounds().len(),
            tp.n_obj()
        ),
    };
    format!(
        "{what}\n  {}, population {}, {} generations, seed {}{}\n",
        settings.search.algorithm,
        settings.search.population.map_or_else(
            || match settings.search.algorithm.as_str() {
                "nsga3" => "from the reference directions".into(),
                "nsga2" | "gamultiobj" => "100 (the default)".into(),
                _ => "the algorithm's default".into(),
            },
            |n| n.to_string(),
        ),
        settings.search.generations,
        settings.search.seed,
        if settings.resume { ", resumed" } else { "" }
    )
}

/// A short summary of a finished run, in plain words.
pub fn summary(settings: &TuneSettings, finished: &Finished) -> String {
    let result = &finished.result;
    let problem = settings.target.problem();
    let mut s = String::new();
    match finished.resumed_at {
        Some(g) if g >= result.generations => {
            s += &format!(
                "resumed a finished run: it already had {g} generations, so none were run now; the files were written again from its checkpoint\n"
            );
        }
        Some(0) => {
            s += &format!(
                "resumed a run stopped before its first checkpoint: ran it from its seed, generations 1 to {}\n",
                result.generations
            );
        }
        Some(g) => {
            s += &format!(
                "resumed at generation {g}: ran generations {} to {}\n",
                g + 1,
                result.generations
            );
        }
        None => {}
    }
    s += &format!(
        "{}: {} generations, {} evaluations; stopped: {}\n",
        settings.search.algorithm, result.generations, result.evaluations, result.termination
    );
    // times over the whole run (every session), from its history
    let wall = result.history.last().map_or(0.0, |r| r.elapsed_s);
    let simulating: f64 = result.history.iter().map(|r| r.evaluation_s).sum();
    let what = match settings.target {
        Target::Controller(_) => "simulating candidates",
        Target::Test(_) => "evaluating candidates",
    };
    s += &format!(
        "time: {wall:.3} s of wall time over the whole run, of which {simulating:.3} s ({:.1} %) {what}, the rest in the genetic algorithm and writing checkpoints\n",
        if wall > 0.0 { 100.0 * simulating / wall } else { 0.0 }
    );
    let hv: Vec<f64> = result
        .history
        .iter()
        .filter_map(|r| r.hypervolume)
        .collect();
    s += &format!("final non-dominated set: {} members\n", result.pareto.len());
    match (hv.first(), hv.last()) {
        (Some(&first), Some(&last)) => {
            let ratio = if first > 0.0 {
                format!(", {:.3} times generation 1's {first:.6}", last / first)
            } else {
                String::new()
            };
            s += &format!(
                "hypervolume of the final set: {last:.6}{ratio} (each objective scaled so that generation 1's non-dominated set spans 0 at its best to 1 at its worst, reference point 1.1: it measures this run's progress and is not comparable between runs)\n"
            );
        }
        _ => s += "hypervolume: none (no feasible member)\n",
    }
    if let Some(m) = result.compromise() {
        match &settings.target {
            Target::Controller(p) => {
                let spec = p.spec(&m.x);
                s += &format!(
                    "compromise: {} ({})\n",
                    spec.kind().name(),
                    simulate::gains_line(p.scenario(), &spec)
                );
            }
            Target::Test(_) => {
                let vars: Vec<String> = problem
                    .var_names()
                    .iter()
                    .zip(&m.x)
                    .map(|(n, v)| format!("{n} = {v:.6}"))
                    .collect();
                s += &format!("compromise: {}\n", vars.join(", "));
            }
        }
        let objs: Vec<String> = problem
            .obj_names()
            .iter()
            .zip(&m.objectives)
            .map(|(n, v)| match n.as_str() {
                "psi3" => format!("{n} = {v}"),
                _ => format!("{n} = {v:.6e}"),
            })
            .collect();
        s += &format!("  {}\n", objs.join(", "));
        if let Target::Controller(p) = &settings.target {
            if let Some(st) = p.scenario().stability(&p.spec(&m.x)) {
                s += &format!(
                    "  stability conditions (D = {} N): {}\n",
                    p.scenario().tuning().disturbance_bound(),
                    if st.satisfied { "met" } else { "NOT met" }
                );
            }
        }
    } else {
        s += "no feasible member: no candidate met the constraints\n";
        if let Target::Controller(p) = &settings.target {
            let best = result
                .population
                .iter()
                .filter(|i| i.violation.is_finite())
                .min_by(|a, b| a.violation.total_cmp(&b.violation));
            match best {
                Some(b) => {
                    let vars: Vec<String> = problem
                        .var_names()
                        .iter()
                        .zip(&b.x)
                        .map(|(n, v)| format!("{n} = {v:.6}"))
                        .collect();
                    s += &format!("  the least violating candidate ({}):\n", vars.join(", "));
                    for ((name, bound), g) in p.constraint_names().iter().zip(&b.constraints) {
                        match bound {
                            Some(bd) => {
                                s += &format!(
                                    "    {name} = {:.6e} against the bound {bd:e}{}\n",
                                    bd + g,
                                    if *g > 0.0 {
                                        format!(" (exceeded by {g:.3e})")
                                    } else {
                                        String::new()
                                    }
                                )
                            }
                            None if *g > 0.0 => s += &format!("    {name} violated by {g:.3e}\n"),
                            None => s += &format!("    {name} met\n"),
                        }
                    }
                    s += "  loosen [tuning.constraints] or widen [tuning.bounds]\n";
                }
                None => s += "  every candidate's simulation diverged\n",
            }
        }
    }
    s += &format!(
        "wrote {0}/pareto.csv, {0}/compromise.json, {0}/history.csv\n",
        settings.out.display()
    );
    s
}

/// Longest `--max-time`, s (about 3·10⁷ years; `Duration` holds up to 1.8·10¹⁹ s).
pub const MAX_TIME_S: f64 = 1e15;

/// `--max-time` as a duration: seconds in `(0, MAX_TIME_S]`, else an input error (no limit
/// is the option's absence).
pub fn max_time(seconds: f64) -> Result<std::time::Duration, InputError> {
    if seconds.is_finite() && seconds > 0.0 && seconds <= MAX_TIME_S {
        if let Ok(d) = std::time::Duration::try_from_secs_f64(seconds) {
            return Ok(d);
        }
    }
    Err(InputError(format!(
        "--max-time: expected seconds > 0 and at most {MAX_TIME_S:e}, found {seconds} \
         (omit --max-time for no time limit)"
    )))
}

/// Largest population (`--pop` or `[tuning] population`): memory stays small, while the
/// non-dominated sort's `O(M N²)` already takes minutes a generation at this size.
pub const MAX_POPULATION: usize = 100_000;

/// Most objectives of `--problem dtlz*` (the reference directions of Deb & Jain 2014 are
/// tabulated up to 15; NSGA-III's population grows as M² beyond).
pub const MAX_OBJECTIVES: usize = 15;

/// The test problem of `--problem`, with `--objectives` if given (DTLZ only; default 3).
pub fn test_problem(
    name: &str,
    objectives: Option<usize>,
    threads: usize,
) -> Result<Target, InputError> {
    let lookup = |m| {
        problems::by_name(name, m).map_err(|e| {
            InputError(format!(
                "--problem: {e}; expected zdt1 | zdt2 | zdt3 | zdt4 | zdt6 | dtlz1 | dtlz2 | dtlz3 | dtlz4"
            ))
        })
    };
    let m = objectives.unwrap_or(3);
    match (lookup(2)?, objectives) {
        (p @ problems::TestProblem::Zdt(_), Some(m)) if m != 2 => Err(InputError(format!(
            "--objectives {m}: {} has 2 objectives; --objectives applies to dtlz1..4",
            p.name()
        ))),
        (problems::TestProblem::Dtlz(_), _) if !(2..=MAX_OBJECTIVES).contains(&m) => {
            Err(InputError(format!(
                "--objectives: expected 2 to {MAX_OBJECTIVES} objectives, found {m}"
            )))
        }
        _ => Ok(Target::Test(Parallel::new(lookup(m)?, threads))),
    }
}

/// The scenario's part of the resume manifest: its file (`path`, `null` for the embedded
/// scenario), the resolved scenario (`resolved`, every key with its default filled in, as
/// `ridelab check` prints it) and its fingerprint, and `inputs`, every other file read (a
/// csv road's) with the SHA-256 of its content. What the run computes on is compared, not
/// how the file says it: a comment or a default written out does not block `--resume`, a
/// changed value is an error naming its key, an edited csv road one naming the file.
pub fn scenario_manifest(scenario: &Scenario) -> anyhow::Result<ScenarioManifest> {
    let source = scenario.source().map(|p| p.display().to_string());
    let inputs = output::input_files(scenario)?
        .into_iter()
        .filter(|(path, _)| Some(path) != source.as_ref())
        .map(|(path, sha)| (path, format!("sha256:{sha}")))
        .collect();
    let resolved: Value = anyhow::Context::context(
        toml::from_str(&scenario.to_toml()),
        "the resolved scenario does not read back as TOML",
    )?;
    Ok(ScenarioManifest {
        path: source,
        fingerprint: output::scenario_fingerprint(scenario),
        resolved,
        inputs,
    })
}
