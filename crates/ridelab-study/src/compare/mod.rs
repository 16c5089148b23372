//! `ridelab compare`: which controller for this scenario, tuned how, and how sure.
//!
//! 1. **Cases.** Every entry of `--controllers` (default: the scenario's `[compare]
//!    controllers`): a controller kind with its scenario gains — the scenario's own
//!    `[controller]` for its kind, the kind's defaults for the others
//!    ([`crate::frequency::spec_for`]) — or a case of `[compare.cases]`, the scenario
//!    with its own controller, actuator, sensors or estimator (docs/model.md §18). With
//!    `--tune`, each tunable one (`smc`, `hosmc`, `skyhook`, `lqr`) is also tuned on the
//!    scenario's `[tuning]` — the same objectives, constraints, algorithm and budget for
//!    all ([`TuningProblem`]), on its own loop — and its front's compromise
//!    (docs/model.md §6) is the case `<id>-tuned`.
//! 2. **Runs.** Every case through [`simulate::run_with`] (the function behind `ridelab
//!    simulate`, ISO 2631 comfort on) and its frequency response (docs/model.md §13,
//!    [`crate::frequency::response`]); with `--samples N`, every case on the same `N`
//!    plants drawn from `[uncertainty]` ([`crate::robustness::Study`]: sample `i` depends
//!    only on the seed and `i`, so the cases' differences are paired).
//! 3. **Fronts.** The tuned fronts share one objective space: each front's hypervolume
//!    under one normalisation (ideal and nadir of the union of the fronts, reference
//!    point 1.1), and the coverage `C(A, B)` — the fraction of `B`'s members weakly
//!    dominated by a member of `A` (Zitzler & Thiele 1999).
//! 4. **Files.** `report.html` (self-contained), `report.md` and its SVG figures,
//!    `results.json` (every number of the report at full precision), `front-<kind>.csv`,
//!    `frequency-<case>.csv`, and `scenarios/<case>.toml`, which `ridelab simulate`
//!    re-runs to the report's numbers. Every file is written atomically.
//!
//! The results depend on the scenario, the controllers, the budget and the seeds only,
//! not on the number of threads.

use std::path::PathBuf;
use std::time::Instant;

use ridelab_moga::{decision, Executor, HvNormalization, Problem, RunResult, Termination};
use ridelab_sim::Simulator;
use serde::Serialize;

use crate::format::secs;
use crate::frequency::{self, Response};
use crate::half_car::{self, HalfCarRun, HalfCarSim};
use crate::labels::{controller_label, gains_text};
use crate::output;
use crate::progress::{self, Counter, GenerationObserver, Progress};
use crate::robustness;
use crate::scenario::{ControllerKind, ControllerSpec, InputError, Scenario};
use crate::simulate::{self, Run};
use crate::table::{Column, Table};
use crate::tune::{self, Evaluated, TuningProblem};

/// The indicators of the robustness tables and figures.
pub const ROBUST_INDICATORS: [&str; 5] = ["aw_rms", "rci", "rhi", "ci", "max_suspension_travel"];

/// The controllers compared by default.
pub const DEFAULT_CONTROLLERS: &str = "passive,skyhook,lqr,smc,hosmc";

/// `ridelab compare` arguments.
// the help texts name scenario tables in brackets, `[tuning]`, which are not doc links
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Clone, Debug)]
pub struct Args {
    /// Scenario file (TOML); without it, the embedded paper scenario.
    pub scenario: Option<PathBuf>,
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// The controllers to compare, each with its scenario gains, and the scenario's
    /// `[compare.cases]` by name [default: the scenario's `[compare] controllers`, else
    /// passive,skyhook,lqr,smc,hosmc and the scenario's cases].
    pub controllers: Option<String>,
    /// Also tune every tunable controller (smc, hosmc, skyhook, lqr) on the scenario's
    /// [tuning] objectives, constraints and budget.
    pub tune: bool,
    /// Population of each tuning [default: [tuning] population, else the algorithm's].
    pub pop: Option<usize>,
    /// Generations of each tuning [default: [tuning] generations].
    pub gen: Option<u64>,
    /// Seed of every tuning [default: [tuning] seed].
    pub seed: Option<u64>,
    /// Also run every case on N plants drawn from [uncertainty] (docs/model.md §11).
    pub samples: Option<usize>,
    /// Threads; the results do not depend on it [default: all cores].
    pub threads: Option<usize>,
    /// Remove a scenario key (repeatable), before the `set`s, as for simulate.
    pub unset: Vec<String>,
    /// Override a scenario key (repeatable), as for simulate.
    pub set: Vec<String>,
}

/// Validated settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The scenario file (`None`: the embedded paper scenario).
    pub scenario_file: Option<PathBuf>,
    /// `--unset` keys.
    pub unset: Vec<String>,
    /// `--set` overrides.
    pub set: Vec<String>,
    /// Output folder.
    pub out: PathBuf,
    /// The cases, in the order given.
    pub choices: Vec<Choice>,
    /// Whether they are not the scenario's default list (the command line names them).
    pub listed: bool,
    /// Whether to tune.
    pub tune: bool,
    /// The tuning algorithm (`[tuning] algorithm`).
    pub algorithm: String,
    /// Population of each tuning (`None`: the algorithm's default).
    pub population: Option<usize>,
    /// Generations of each tuning.
    pub generations: u64,
    /// Seed of each tuning.
    pub seed: u64,
    /// Plants of the robustness study (`None`: none).
    pub samples: Option<usize>,
    /// Threads.
    pub threads: usize,
}

impl Settings {
    /// Check the arguments once against `scenario`.
    pub fn from_args(a: &Args, scenario: &Scenario) -> Result<Self, InputError> {
        let default = default_list(scenario);
        let choices = match &a.controllers {
            Some(list) => parse_choices(list, scenario)?,
            None => parse_choices(&default, scenario)?,
        };
        let listed = ids(&choices) != default;
        let t = scenario.tuning();
        let population = a.pop.or(t.population());
        if let Some(n) = population {
            if !(4..=tune::MAX_POPULATION).contains(&n) {
                return Err(InputError(format!(
                    "--pop (or [tuning] population): expected 4 to {}, found {n}",
                    tune::MAX_POPULATION
                )));
            }
        }
        let generations = a.gen.unwrap_or(t.generations() as u64);
        if generations == 0 {
            return Err(InputError("--gen: expected at least 1 generation".into()));
        }
        if a.tune && !choices.iter().any(|c| c.kind(scenario).tunable().is_some()) {
            return Err(InputError(
                "--tune: none of --controllers has gains to tune (smc, hosmc, skyhook or lqr)"
                    .into(),
            ));
        }
        if let Some(n) = a.samples {
            if n == 0 {
                return Err(InputError("--samples: expected at least 1 plant".into()));
            }
            if scenario.uncertainty().parameters().is_empty() {
                return Err(InputError(format!(
                    "--samples: {} has no [uncertainty] distributions to draw plants from (docs/model.md §11)",
                    scenario.file_name()
                )));
            }
        }
        if a.threads == Some(0) {
            return Err(InputError(
                "--threads: expected at least 1 thread, found 0".into(),
            ));
        }
        // the algorithm's name and each kind's bounds are checked now, not after the
        // first simulations
        tune::algorithm(t.algorithm(), population)?;
        if a.tune {
            for c in &choices {
                let kind = c.kind(scenario);
                if kind.tunable().is_some() {
                    TuningProblem::check_bounds(c.scenario(scenario), kind)?;
                }
            }
        }
        Ok(Self {
            scenario_file: a.scenario.clone(),
            unset: a.unset.clone(),
            set: a.set.clone(),
            out: a.out.clone(),
            choices,
            listed,
            tune: a.tune,
            algorithm: t.algorithm().to_string(),
            population,
            generations,
            seed: a.seed.unwrap_or(t.seed()),
            samples: a.samples,
            threads: progress::threads(a.threads)?,
        })
    }

    /// The command line that reproduces these results (threads left out: they do not
    /// change them).
    pub fn command_line(&self) -> String {
        let mut s = String::from("ridelab compare");
        if let Some(p) = &self.scenario_file {
            s += &format!(" {}", shell_word(&p.display().to_string()));
        }
        s += &format!(" --out {}", shell_word(&self.out.display().to_string()));
        if self.listed {
            s += &format!(" --controllers {}", shell_word(&ids(&self.choices)));
        }
        if self.tune {
            s += " --tune";
            if let Some(p) = self.population {
                s += &format!(" --pop {p}");
            }
            s += &format!(" --gen {} --seed {}", self.generations, self.seed);
        }
        if let Some(n) = self.samples {
            s += &format!(" --samples {n}");
        }
        for o in &self.unset {
            s += &format!(" --unset {}", shell_word(o));
        }
        for o in &self.set {
            s += &format!(" --set {}", shell_word(o));
        }
        s
    }
}

/// A case of `--controllers`: a controller kind on the scenario, or a case of its
/// `[compare.cases]` (docs/model.md §18).
#[derive(Clone, Debug, PartialEq)]
pub enum Choice {
    /// The kind, with the scenario's gains for its kind, else the kind's defaults.
    Kind(ControllerKind),
    /// The case of this name.
    Named(String),
}

impl Choice {
    /// The case's id: the kind's name, or the case's.
    pub fn id(&self) -> &str {
        match self {
            Self::Kind(k) => k.name(),
            Self::Named(n) => n,
        }
    }

    /// The scenario it runs on: `base`, or the case's.
    pub fn scenario<'a>(&self, base: &'a Scenario) -> &'a Scenario {
        match self {
            Self::Kind(_) => base,
            Self::Named(n) => base.compare().case(n).map_or(base, |c| &*c.scenario),
        }
    }

    /// Its controller with its gains.
    pub fn spec(&self, base: &Scenario) -> ControllerSpec {
        match self {
            Self::Kind(k) => frequency::spec_for(base, *k),
            Self::Named(_) => *self.scenario(base).controller(),
        }
    }

    /// Its controller's kind.
    pub fn kind(&self, base: &Scenario) -> ControllerKind {
        self.spec(base).kind()
    }
}

/// `a,b,c`.
fn ids(choices: &[Choice]) -> String {
    choices.iter().map(Choice::id).collect::<Vec<_>>().join(",")
}

/// The scenario's default `--controllers`: its `[compare] controllers`, else the five
/// kinds and then its cases.
pub fn default_list(scenario: &Scenario) -> String {
    let c = scenario.compare();
    match &c.controllers {
        Some(list) => list.join(","),
        None => std::iter::once(DEFAULT_CONTROLLERS)
            .chain(c.cases.iter().map(|x| x.name.as_str()))
            .collect::<Vec<_>>()
            .join(","),
    }
}

/// The entries of `list` (comma-separated kinds and case names), each once.
pub fn parse_choices(list: &str, scenario: &Scenario) -> Result<Vec<Choice>, InputError> {
    let cases = &scenario.compare().cases;
    let mut out: Vec<Choice> = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let c = match ControllerKind::parse(name) {
            Some(k) => Choice::Kind(k),
            None if cases.iter().any(|c| c.name == name) => Choice::Named(name.to_string()),
            None => {
                return Err(InputError(format!(
                    "--controllers: unknown controller `{name}`; expected a list of {} or of the scenario's [compare.cases]{}",
                    ControllerKind::names().join(", "),
                    crate::scenario::cases::case_list(cases)
                )))
            }
        };
        if out.contains(&c) {
            return Err(InputError(format!(
                "--controllers: `{name}` is listed twice"
            )));
        }
        out.push(c);
    }
    if out.is_empty() {
        return Err(InputError(
            "--controllers: expected at least one controller".into(),
        ));
    }
    Ok(out)
}

fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+:=@%,".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// One compared case.
#[derive(Clone, Debug)]
pub struct Case {
    /// `<id>` (scenario gains) or `<id>-tuned`, with `<id>` a kind or a case's name
    /// ([`Choice::id`]); also its scenario file's name.
    pub id: String,
    /// The case of `[compare.cases]` it is (or the tuning of), if it is one.
    pub named: Option<String>,
    /// Whether its gains are a tuning's compromise.
    pub tuned: bool,
    /// Its scenario, with the controller that ran (no `[compare]`).
    pub scenario: Scenario,
    /// The run (trace and indicators).
    pub run: CaseRun,
    /// Its frequency response.
    pub response: Response,
    /// What ridelab's checks found in its run ([`crate::warnings::run`]).
    pub warnings: Vec<crate::warnings::Warning>,
}

/// A case's run, on the scenario's car.
#[derive(Clone, Debug)]
pub enum CaseRun {
    /// The quarter car's (docs/model.md §5, §10).
    Quarter(Box<Run>),
    /// The half car's (docs/model.md §14).
    Half {
        /// The controller that ran (the same gains on both axles).
        controller: ControllerSpec,
        /// Its trace, indicators and, for the LQR, its gain.
        run: Box<HalfCarRun>,
    },
}

impl CaseRun {
    /// The controller that ran.
    pub fn controller(&self) -> &ControllerSpec {
        match self {
            Self::Quarter(r) => &r.controller,
            Self::Half { controller, .. } => controller,
        }
    }

    /// The indicators.
    pub fn indicators(&self) -> Evaluated {
        match self {
            Self::Quarter(r) => Evaluated::Quarter(r.indicators),
            Self::Half { run, .. } => Evaluated::Half(run.indicators),
        }
    }

    /// Indicator `name`, if it is one of the car's.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.indicators().get(name)
    }

    /// The quarter car's run, if this is one.
    pub fn quarter(&self) -> Option<&Run> {
        match self {
            Self::Quarter(r) => Some(r),
            Self::Half { .. } => None,
        }
    }

    /// The half car's run, if this is one.
    pub fn half(&self) -> Option<&HalfCarRun> {
        match self {
            Self::Quarter(_) => None,
            Self::Half { run, .. } => Some(run),
        }
    }
}

impl Case {
    /// The controller's kind.
    pub fn kind(&self) -> ControllerKind {
        self.run.controller().kind()
    }

    /// `LQR` or `LQR (tuned)`; a case of `[compare.cases]` with its name,
    /// `sky-hook [semi-active]`.
    pub fn label(&self) -> String {
        let name = case_label(self.kind(), self.choice_id());
        if self.tuned {
            format!("{name} (tuned)")
        } else {
            name
        }
    }

    /// The id of the case it is or was tuned from ([`Choice::id`]).
    pub fn choice_id(&self) -> &str {
        self.id
            .strip_suffix("-tuned")
            .filter(|_| self.tuned)
            .unwrap_or(&self.id)
    }
}

/// The label of the case `id` of controller `kind`: `LQR`, or with a `[compare.cases]`
/// case's name, `sky-hook [semi-active]`.
pub fn case_label(kind: ControllerKind, id: &str) -> String {
    let name = controller_label(kind);
    if id == kind.name() {
        name.to_string()
    } else {
        format!("{name} [{id}]")
    }
}

/// One controller's tuning.
pub struct Tuning {
    /// The id of the case tuned ([`Choice::id`]).
    pub case: String,
    /// The kind tuned.
    pub kind: ControllerKind,
    /// The problem (objective names, bounds, variables).
    pub problem: TuningProblem,
    /// The optimiser's result.
    pub result: RunResult,
    /// Index of the compromise in `result.pareto`.
    pub compromise: usize,
    /// The compromise's controller.
    pub tuned: ControllerSpec,
    /// Hypervolume of the final front under the common normalisation of all fronts.
    pub hypervolume: f64,
    /// Wall time (s), and the part spent simulating candidates (s).
    pub seconds: f64,
    /// See [`Self::seconds`].
    pub evaluation_seconds: f64,
}

impl Tuning {
    /// Its case's label ([`case_label`]).
    pub fn label(&self) -> String {
        case_label(self.kind, &self.case)
    }
}

/// A tuning whose final population has no feasible member (every candidate breaks a
/// stability condition or a `[tuning.constraints]` bound): no tuned case for its kind.
pub struct FailedTuning {
    /// The id of the case tuned ([`Choice::id`]).
    pub case: String,
    /// The kind tuned.
    pub kind: ControllerKind,
    /// The problem (its constraints' names and bounds).
    pub problem: TuningProblem,
    /// The final population's least-violating member (smallest total violation `CV`,
    /// the first of equals).
    pub least_violating: ridelab_moga::Individual,
    /// Its controller.
    pub spec: ControllerSpec,
    /// Wall time (s).
    pub seconds: f64,
}

impl FailedTuning {
    /// Its case's label ([`case_label`]).
    pub fn label(&self) -> String {
        case_label(self.kind, &self.case)
    }

    /// Each constraint the least-violating member breaks: its name, its value `g` (`≤ 0`
    /// is met) and, for an indicator's bound, the bound.
    pub fn broken(&self) -> Vec<(String, f64, Option<f64>)> {
        self.problem
            .constraint_names()
            .into_iter()
            .zip(&self.least_violating.constraints)
            .filter(|(_, g)| **g > 0.0)
            .map(|((name, bound), g)| (name, *g, bound))
            .collect()
    }
}

/// The tuned fronts in one objective space.
pub struct Fronts {
    /// The objective names (as in `[tuning] objectives`).
    pub objectives: Vec<String>,
    /// The common normalisation.
    pub normalization: HvNormalization,
    /// `coverage[a][b]` = C(A, B), in the order of [`Study::tunings`].
    pub coverage: Vec<Vec<f64>>,
}

/// The robustness study of every case on the same plants.
pub struct Robust {
    /// The drawn parameters' names (`table.key`) and units.
    pub parameters: Vec<(String, &'static str)>,
    /// The seed of the draws.
    pub seed: u64,
    /// Per case (in [`Study::cases`] order), per sample: its indicators, `None` if the
    /// loop diverged.
    pub runs: Vec<Vec<Option<Evaluated>>>,
    /// The drawn values of every sample.
    pub values: Vec<Vec<f64>>,
}

impl Robust {
    /// Indicator `name` of case `c` over the samples (NaN where it diverged).
    pub fn column(&self, c: usize, name: &str) -> Vec<f64> {
        self.runs[c]
            .iter()
            .map(|r| r.and_then(|i| i.get(name)).unwrap_or(f64::NAN))
            .collect()
    }

    /// Samples of case `c` whose loop diverged.
    pub fn diverged(&self, c: usize) -> usize {
        self.runs[c].iter().filter(|r| r.is_none()).count()
    }
}

/// Wall time of each part (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Simulating the cases with their scenario gains.
    pub simulate: f64,
    /// All tunings (each also in [`Tuning::seconds`]).
    pub tune: f64,
    /// Simulating the tuned cases.
    pub simulate_tuned: f64,
    /// The frequency responses.
    pub frequency: f64,
    /// The robustness study.
    pub robustness: f64,
    /// The figures.
    pub figures: f64,
    /// Everything before the files are written.
    pub total: f64,
}

/// Everything the report shows.
pub struct Study {
    /// The settings.
    pub settings: Settings,
    /// The scenario.
    pub scenario: Scenario,
    /// The cases: the scenario-gain ones in `--controllers` order, then the tuned ones.
    pub cases: Vec<Case>,
    /// The tunings, in `--controllers` order.
    pub tunings: Vec<Tuning>,
    /// The tunings that found no feasible gains, in `--controllers` order.
    pub failed: Vec<FailedTuning>,
    /// The fronts compared (with `--tune`).
    pub fronts: Option<Fronts>,
    /// The robustness study (with `--samples`).
    pub robust: Option<Robust>,
    /// Wall times.
    pub timings: Timings,
}

impl Study {
    /// The case with this id.
    pub fn case(&self, id: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.id == id)
    }

    /// The population of the tunings as run (`--pop`, `[tuning] population` or the
    /// algorithm's default); 0 without tunings.
    pub fn population(&self) -> usize {
        self.tunings
            .first()
            .map_or(0, |t| t.result.population.len())
    }

    /// The tuning of the case `id` ([`Choice::id`]).
    pub fn tuning(&self, id: &str) -> Option<&Tuning> {
        self.tunings.iter().find(|t| t.case == id)
    }
}

/// Coverage `C(A, B)`: the fraction of `b`'s points weakly dominated (`≤` in every
/// objective) by a point of `a` (1 for an empty `b`).
pub fn coverage(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    if b.is_empty() {
        return 1.0;
    }
    let covered = b
        .iter()
        .filter(|q| {
            a.iter()
                .any(|p| p.iter().zip(q.iter()).all(|(x, y)| x <= y))
        })
        .count();
    covered as f64 / b.len() as f64
}

/// The scenario of a case: its loop (the base's, or a `[compare.cases]` case's) with the
/// case's controller, without `[compare]`.
fn case_scenario(base: &Scenario, spec: &ControllerSpec, id: &str) -> Result<Scenario, InputError> {
    base.without_compare().with_controller(*spec).map_err(|e| {
        InputError(format!(
            "compare: case {id}: {e}; leave the controller out with --controllers"
        ))
    })
}

/// The scenario's car, prepared once for every case (ISO 2631 comfort on).
enum Engine {
    Quarter(Box<Simulator>),
    Half(Box<HalfCarSim>),
}

impl Engine {
    fn prepare(scenario: &Scenario) -> anyhow::Result<Self> {
        Ok(match scenario.half_car() {
            None => Self::Quarter(Box::new(scenario.simulator_with(true)?)),
            Some(_) => Self::Half(Box::new(half_car::prepare(scenario, true)?)),
        })
    }
}

/// What every case's run shares: the scenario's prepared car (and each named case's), the
/// threads and the progress observer.
struct CaseRunner<'a> {
    base: &'a Scenario,
    engine: &'a Engine,
    /// The prepared car of each `[compare.cases]` case run, by name.
    named: Vec<(String, Engine)>,
    threads: usize,
    progress: &'a dyn Progress,
}

impl CaseRunner<'_> {
    /// The loop of `choice` and its prepared car (prepared on first use).
    fn engine(&mut self, choice: &Choice) -> anyhow::Result<(&Scenario, &Engine)> {
        let Choice::Named(name) = choice else {
            return Ok((self.base, self.engine));
        };
        let scenario = choice.scenario(self.base);
        let i = match self.named.iter().position(|(n, _)| n == name) {
            Some(i) => i,
            None => {
                let e = Engine::prepare(scenario).map_err(|e| e.context(format!("case {name}")))?;
                self.named.push((name.clone(), e));
                self.named.len() - 1
            }
        };
        Ok((scenario, &self.named[i].1))
    }
}

/// Simulate `spec` as case `id` of `choice` and measure its frequency response (its time
/// added to `freq_seconds`).
fn run_case(
    r: &mut CaseRunner,
    choice: &Choice,
    spec: &ControllerSpec,
    tuned: bool,
    freq_seconds: &mut f64,
) -> anyhow::Result<Case> {
    let (threads, progress) = (r.threads, r.progress);
    let id = if tuned {
        format!("{}-tuned", choice.id())
    } else {
        choice.id().to_string()
    };
    let id = id.as_str();
    let (base, engine) = r.engine(choice)?;
    let scenario = case_scenario(base, spec, id)?;
    let (run, warnings) = match engine {
        Engine::Quarter(sim) => {
            let run = simulate::run_with(&scenario, sim, spec)
                .map_err(|e| e.context(format!("case {id}")))?;
            let w = crate::warnings::run(&scenario, &run.checks, &run.indicators);
            (CaseRun::Quarter(Box::new(run)), w)
        }
        Engine::Half(sim) => {
            let run = sim.run(spec).map_err(|e| {
                anyhow::anyhow!(
                    "case {id}: {}: the half car with {}: {e}",
                    base.file_name(),
                    spec.kind().name()
                )
            })?;
            // the scenario's own checks; the run checks are the quarter car's
            let w = crate::warnings::scenario(&scenario);
            (
                CaseRun::Half {
                    controller: *spec,
                    run: Box::new(run),
                },
                w,
            )
        }
    };
    let t0 = Instant::now();
    let counter = Counter::new(
        progress,
        &format!("frequency response of {id}"),
        base.frequency().frequencies().len(),
    );
    let response = frequency::response(&scenario, spec, threads, &counter)?;
    *freq_seconds += t0.elapsed().as_secs_f64();
    Ok(Case {
        id: id.to_string(),
        named: match choice {
            Choice::Named(n) => Some(n.clone()),
            Choice::Kind(_) => None,
        },
        tuned,
        scenario,
        warnings,
        run,
        response,
    })
}

/// Tune the case `case` (of controller `kind` on `scenario`, its loop) with the settings'
/// budget: its tuning, or, when no member of the final population is feasible, its
/// least-violating candidate.
fn tune_case(
    scenario: &Scenario,
    case: &str,
    kind: ControllerKind,
    st: &Settings,
    progress: &dyn Progress,
) -> anyhow::Result<Result<Tuning, FailedTuning>> {
    let start = Instant::now();
    let problem = TuningProblem::new(scenario, kind, st.threads)?;
    let mut obs = GenerationObserver::new(progress, st.generations);
    let result = Executor::new(&problem, tune::algorithm(&st.algorithm, st.population)?)
        .seed(st.seed)
        .termination(Termination::generations(st.generations))
        .observer(&mut obs)
        .run()
        .map_err(|e| InputError(format!("tune {case}: {e}")))?;
    drop(obs);
    let objs = result.pareto_objectives();
    let Some(compromise) = decision::compromise(&objs) else {
        let least = result
            .population
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.violation.total_cmp(&b.1.violation).then(a.0.cmp(&b.0)))
            .map(|(_, m)| m.clone())
            .ok_or_else(|| anyhow::anyhow!("tuning {case}: an empty population"))?;
        return Ok(Err(FailedTuning {
            case: case.to_string(),
            kind,
            spec: problem.spec(&least.x),
            problem,
            least_violating: least,
            seconds: start.elapsed().as_secs_f64(),
        }));
    };
    let tuned = problem.spec(&result.pareto[compromise].x);
    Ok(Ok(Tuning {
        case: case.to_string(),
        kind,
        evaluation_seconds: result.evaluation_time.as_secs_f64(),
        problem,
        result,
        compromise,
        tuned,
        hypervolume: f64::NAN,
        seconds: start.elapsed().as_secs_f64(),
    }))
}

/// Run the whole comparison (no files written), telling `progress` what it does.
pub fn run_study(
    settings: &Settings,
    scenario: Scenario,
    progress: &dyn Progress,
) -> anyhow::Result<Study> {
    let start = Instant::now();
    let st = settings;
    let mut timings = Timings::default();
    let engine = Engine::prepare(&scenario)?;
    progress.note(&format!(
        "simulating {} with their scenario gains and measuring their frequency responses ({} frequencies)…",
        st.choices.iter().map(Choice::id).collect::<Vec<_>>().join(", "),
        scenario.frequency().frequencies().len()
    ));
    let t0 = Instant::now();
    let mut freq = 0.0;
    let mut cases = Vec::new();
    let mut runner = CaseRunner {
        base: &scenario,
        engine: &engine,
        named: Vec::new(),
        threads: st.threads,
        progress,
    };
    for choice in &st.choices {
        let spec = choice.spec(&scenario);
        cases.push(run_case(&mut runner, choice, &spec, false, &mut freq)?);
    }
    timings.simulate = t0.elapsed().as_secs_f64() - freq;
    progress.note(&format!("  {} s", secs(t0.elapsed().as_secs_f64())));

    let mut tunings = Vec::new();
    let mut failed = Vec::new();
    if st.tune {
        let t0 = Instant::now();
        for choice in &st.choices {
            let kind = choice.kind(&scenario);
            if kind.tunable().is_none() {
                continue;
            }
            progress.note(&format!(
                "tuning {} on {}: {}, population {} × {} generations, seed {}, {} thread(s)…",
                choice.id(),
                scenario.tuning().objectives().join(", "),
                st.algorithm,
                st.population.map_or_else(
                    || match st.algorithm.as_str() {
                        "nsga2" | "gamultiobj" => "100 (the default)".to_string(),
                        _ => "the default".to_string(),
                    },
                    |p| p.to_string()
                ),
                st.generations,
                st.seed,
                st.threads
            ));
            match tune_case(choice.scenario(&scenario), choice.id(), kind, st, progress)? {
                Ok(t) => {
                    progress.note(&format!(
                        "  {} s ({} simulations); compromise {}",
                        secs(t.seconds),
                        t.result.evaluations,
                        gains_text(&t.tuned)
                    ));
                    tunings.push(t);
                }
                Err(f) => {
                    progress.note(&format!(
                        "  {} s: no feasible gains (every member of the final population breaks a stability condition or a [tuning.constraints] bound); the least-violating candidate, {} (total violation {}), is in the report, and {} gets no tuned case",
                        secs(f.seconds),
                        gains_text(&f.spec),
                        f.least_violating.violation,
                        choice.id()
                    ));
                    failed.push(f);
                }
            }
        }
        timings.tune = t0.elapsed().as_secs_f64();
        progress.note("simulating the tuned controllers…");
        let t0 = Instant::now();
        let f0 = freq;
        for t in &tunings {
            let choice = st
                .choices
                .iter()
                .find(|c| c.id() == t.case)
                .ok_or_else(|| anyhow::anyhow!("tuning {}: not a case", t.case))?;
            cases.push(run_case(&mut runner, choice, &t.tuned, true, &mut freq)?);
        }
        timings.simulate_tuned = t0.elapsed().as_secs_f64() - (freq - f0);
    }
    timings.frequency = freq;
    let fronts = (!tunings.is_empty()).then(|| compare_fronts(&mut tunings));

    let robust = match st.samples {
        None => None,
        Some(n) => {
            progress.note(&format!(
                "robustness: {} case(s) on the same {n} plants drawn from [uncertainty]…",
                cases.len()
            ));
            let t0 = Instant::now();
            let r = robustness_study(&cases, n, st.threads, progress)?;
            timings.robustness = t0.elapsed().as_secs_f64();
            progress.note(&format!("  {} s", secs(timings.robustness)));
            Some(r)
        }
    };
    timings.total = start.elapsed().as_secs_f64();
    Ok(Study {
        settings: st.clone(),
        scenario,
        cases,
        tunings,
        failed,
        fronts,
        robust,
        timings,
    })
}

/// The common normalisation, each front's hypervolume under it, and the coverage matrix.
fn compare_fronts(tunings: &mut [Tuning]) -> Fronts {
    let fronts: Vec<Vec<Vec<f64>>> = tunings
        .iter()
        .map(|t| t.result.pareto_objectives())
        .collect();
    let all: Vec<&[f64]> = fronts.iter().flatten().map(Vec::as_slice).collect();
    let normalization = HvNormalization::from_front(&all);
    for (t, f) in tunings.iter_mut().zip(&fronts) {
        let refs: Vec<&[f64]> = f.iter().map(Vec::as_slice).collect();
        t.hypervolume = normalization.hypervolume(&refs);
    }
    let coverage = fronts
        .iter()
        .map(|a| fronts.iter().map(|b| coverage(a, b)).collect())
        .collect();
    Fronts {
        objectives: tunings[0].problem.obj_names(),
        normalization,
        coverage,
    }
}

/// Every case on the same `n` plants: one [`robustness::Study`] per case (a study draws
/// sample `i` from the seed and `i` alone, so the plants are the same in each).
fn robustness_study(
    cases: &[Case],
    n: usize,
    threads: usize,
    progress: &dyn Progress,
) -> anyhow::Result<Robust> {
    let mut runs = Vec::new();
    let mut values = Vec::new();
    let mut parameters = Vec::new();
    let mut seed = 0;
    for c in cases {
        let study = robustness::Study::new(&c.scenario, &[c.kind()], None)?;
        let counter = Counter::new(progress, &format!("robustness of {}", c.id), n);
        let results = study.run(0..n, threads, &counter)?;
        if values.is_empty() {
            values = results.iter().map(|r| r.values.clone()).collect();
            parameters = study.keys().iter().map(|k| (k.name(), k.unit())).collect();
            seed = study.seed();
        }
        runs.push(results.into_iter().map(|r| r.runs[0]).collect());
    }
    Ok(Robust {
        parameters,
        seed,
        runs,
        values,
    })
}

/// `results.json`: every number of the report at full precision ([`results`]).
#[derive(Serialize)]
pub struct Results<'a> {
    /// The command line that reproduces it.
    pub command: String,
    /// The ridelab that wrote it.
    pub ridelab_version: &'static str,
    /// The scenario's name.
    pub scenario: String,
    /// The `--unset` keys.
    pub unset: &'a [String],
    /// The `--set` overrides.
    pub set: &'a [String],
    /// The cases compared (`--controllers`): kinds and `[compare.cases]` names.
    pub controllers: Vec<&'a str>,
    /// Whether they were tuned.
    pub tune: bool,
    /// The tuning algorithm.
    pub algorithm: &'a str,
    /// The tunings' population (0 without tunings).
    pub population: usize,
    /// The tunings' generations.
    pub generations: u64,
    /// The tunings' seed.
    pub seed: u64,
    /// The plants of the robustness study.
    pub samples: Option<usize>,
    /// Threads.
    pub threads: usize,
    /// `Ts` (s).
    pub sample_time: f64,
    /// The run's duration (s).
    pub duration: f64,
    /// Every case.
    pub cases: Vec<CaseResult<'a>>,
    /// Every tuning with a feasible front.
    pub tunings: Vec<TuningResult<'a>>,
    /// The fronts in one objective space.
    pub fronts: Option<FrontsResult<'a>>,
    /// The robustness study.
    pub robustness: Option<RobustResult<'a>>,
    /// Wall times (s).
    pub timings_s: Timings,
    /// The tunings without feasible gains (absent when there are none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failed_tunings: Vec<FailedResult<'a>>,
}

/// A case in `results.json`.
#[derive(Serialize)]
pub struct CaseResult<'a> {
    /// See [`Case::id`].
    pub id: &'a str,
    /// See [`Case::label`].
    pub label: String,
    /// The controller's kind.
    pub controller: &'static str,
    /// Whether its gains are a tuning's compromise.
    pub tuned: bool,
    /// Its gains.
    pub gains: simulate::Gains,
    /// Its indicators and the ISO 2631-1 comfort reactions of its `aw_rms`.
    pub indicators: CaseIndicators,
    /// Its stability conditions (docs/model.md §4), if its kind has any.
    pub stability: Option<output::StabilityCheck>,
    /// Its scenario file, in the output folder.
    pub scenario_file: String,
    /// What ridelab's checks found.
    pub warnings: &'a [crate::warnings::Warning],
    /// Its frequency response's file.
    pub frequency_file: String,
    /// The half car's LQR gain `K` (rows front, rear).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lqr_gain: Option<half_car::LqrGain>,
}

/// A case's indicators (either car's) and the comfort reactions of its `aw_rms`.
#[derive(Serialize)]
pub struct CaseIndicators {
    /// The indicators.
    #[serde(flatten)]
    pub values: Evaluated,
    /// ISO 2631-1 Annex C.
    pub comfort_reactions: Vec<&'static str>,
}

/// A tuning in `results.json`.
#[derive(Serialize)]
pub struct TuningResult<'a> {
    /// The case tuned (a kind's name, or a `[compare.cases]` case's).
    pub case: &'a str,
    /// The kind tuned.
    pub controller: &'static str,
    /// The decision variables.
    pub variables: Vec<String>,
    /// Their bounds.
    pub bounds: &'a [(f64, f64)],
    /// The objectives.
    pub objectives: Vec<String>,
    /// Members of the final front.
    pub front_size: usize,
    /// Candidates evaluated.
    pub evaluations: u64,
    /// Generations run.
    pub generations: u64,
    /// Hypervolume under the common normalisation.
    pub hypervolume_common: f64,
    /// The tuning's own last hypervolume.
    pub hypervolume_own_last: Option<f64>,
    /// The compromise's index in the front.
    pub compromise_index: usize,
    /// Its decision vector.
    pub compromise_x: &'a [f64],
    /// Its objectives.
    pub compromise_objectives: &'a [f64],
    /// The front's file.
    pub front_file: String,
    /// Wall time (s).
    pub seconds: f64,
    /// Of which simulating candidates (s).
    pub evaluation_seconds: f64,
}

/// The fronts in `results.json`.
#[derive(Serialize)]
pub struct FrontsResult<'a> {
    /// The objectives.
    pub objectives: &'a [String],
    /// The common normalisation.
    pub normalization: NormalizationResult<'a>,
    /// The coverage matrix.
    pub coverage: CoverageResult<'a>,
}

/// The common normalisation of the fronts.
#[derive(Serialize)]
pub struct NormalizationResult<'a> {
    /// Ideal point.
    pub ideal: &'a [f64],
    /// Nadir point.
    pub nadir: &'a [f64],
    /// Reference point in each normalised objective.
    pub reference: f64,
}

/// `C(A, B)` of every pair of fronts.
#[derive(Serialize)]
pub struct CoverageResult<'a> {
    /// What the matrix holds.
    pub definition: &'static str,
    /// The cases tuned, in the order of the rows and columns.
    pub order: Vec<&'a str>,
    /// `matrix[a][b]` = C(A, B).
    pub matrix: Vec<Vec<f64>>,
}

/// The robustness study in `results.json`.
#[derive(Serialize)]
pub struct RobustResult<'a> {
    /// Plants drawn.
    pub samples: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// The drawn parameters.
    pub parameters: Vec<ParameterResult<'a>>,
    /// How the quantiles are computed.
    pub quantiles: &'static str,
    /// Per case.
    pub cases: Vec<RobustCase<'a>>,
}

/// A drawn parameter.
#[derive(Serialize)]
pub struct ParameterResult<'a> {
    /// `table.key`.
    pub name: &'a str,
    /// Its unit.
    pub unit: &'static str,
}

/// A case over the drawn plants.
#[derive(Serialize)]
pub struct RobustCase<'a> {
    /// The case.
    pub id: &'a str,
    /// Plants on which its loop diverged.
    pub diverged: usize,
    /// The statistics of each indicator of [`ROBUST_INDICATORS`].
    pub indicators: output::Entries<&'static str, crate::robustness::Spread>,
}

/// A tuning without feasible gains in `results.json`.
#[derive(Serialize)]
pub struct FailedResult<'a> {
    /// The case tuned.
    pub case: &'a str,
    /// The kind.
    pub controller: &'static str,
    /// The decision variables.
    pub variables: Vec<String>,
    /// Its least-violating candidate.
    pub least_violating: LeastViolating<'a>,
}

/// The least-violating candidate of a tuning without feasible gains.
#[derive(Serialize)]
pub struct LeastViolating<'a> {
    /// Its decision vector.
    pub x: &'a [f64],
    /// Its gains.
    pub gains: simulate::Gains,
    /// Its objectives.
    pub objectives: Vec<Option<f64>>,
    /// Its total violation `CV`.
    pub violation: Option<f64>,
    /// The constraints it breaks.
    pub broken: Vec<Broken>,
}

/// A broken constraint: `g > 0`, and the bound of an indicator's.
#[derive(Serialize)]
pub struct Broken {
    /// The constraint.
    pub constraint: String,
    /// Its value `g` (`≤ 0` is met).
    pub g: Option<f64>,
    /// The indicator's bound.
    pub bound: Option<f64>,
}

/// `results.json` of `study`.
pub fn results(study: &Study) -> Results<'_> {
    let st = &study.settings;
    let s = &study.scenario;
    let fin = output::finite;
    let cases = study
        .cases
        .iter()
        .map(|c| {
            let values = c.run.indicators();
            CaseResult {
                id: &c.id,
                label: c.label(),
                controller: c.kind().name(),
                tuned: c.tuned,
                gains: simulate::gains(c.run.controller()),
                indicators: CaseIndicators {
                    comfort_reactions: output::comfort_reaction_list(
                        values.get("aw_rms").unwrap_or(f64::NAN),
                    ),
                    values,
                },
                stability: s
                    .stability(c.run.controller())
                    .map(|x| output::StabilityCheck::of(&x, s.tuning().disturbance_bound())),
                scenario_file: format!("scenarios/{}.toml", c.id),
                warnings: &c.warnings,
                frequency_file: format!("frequency-{}.csv", c.id),
                lqr_gain: c.run.half().and_then(|r| r.lqr_gain),
            }
        })
        .collect();
    let tunings = study
        .tunings
        .iter()
        .map(|t| {
            let r = &t.result;
            TuningResult {
                case: &t.case,
                controller: t.kind.name(),
                variables: t.problem.var_names(),
                bounds: t.problem.bounds(),
                objectives: t.problem.obj_names(),
                front_size: r.pareto.len(),
                evaluations: r.evaluations,
                generations: r.generations,
                hypervolume_common: t.hypervolume,
                hypervolume_own_last: r.history.last().and_then(|h| h.hypervolume),
                compromise_index: t.compromise,
                compromise_x: &r.pareto[t.compromise].x,
                compromise_objectives: &r.pareto[t.compromise].objectives,
                front_file: format!("front-{}.csv", t.case),
                seconds: t.seconds,
                evaluation_seconds: t.evaluation_seconds,
            }
        })
        .collect();
    let fronts = study.fronts.as_ref().map(|f| FrontsResult {
        objectives: &f.objectives,
        normalization: NormalizationResult {
            ideal: &f.normalization.ideal,
            nadir: &f.normalization.nadir,
            reference: HvNormalization::REFERENCE,
        },
        coverage: CoverageResult {
            definition: "coverage[a][b] = C(A, B): the fraction of B's members weakly dominated by a member of A",
            order: study.tunings.iter().map(|t| t.case.as_str()).collect(),
            matrix: f.coverage.clone(),
        },
    });
    let robustness = study.robust.as_ref().map(|r| RobustResult {
        samples: r.values.len(),
        seed: r.seed,
        parameters: r
            .parameters
            .iter()
            .map(|(name, unit)| ParameterResult { name, unit })
            .collect(),
        quantiles: "Hyndman & Fan type 7, over the runs that did not diverge",
        cases: study
            .cases
            .iter()
            .enumerate()
            .map(|(c, case)| RobustCase {
                id: &case.id,
                diverged: r.diverged(c),
                indicators: output::Entries(
                    ROBUST_INDICATORS
                        .iter()
                        .map(|name| {
                            let sm = ridelab_stats::Summary::of(&r.column(c, name));
                            (*name, crate::robustness::Spread::of(&sm))
                        })
                        .collect(),
                ),
            })
            .collect(),
    });
    let failed_tunings = study
        .failed
        .iter()
        .map(|f| {
            let m = &f.least_violating;
            FailedResult {
                case: &f.case,
                controller: f.kind.name(),
                variables: f.problem.var_names(),
                least_violating: LeastViolating {
                    x: &m.x,
                    gains: simulate::gains(&f.spec),
                    objectives: m.objectives.iter().map(|v| fin(*v)).collect(),
                    violation: fin(m.violation),
                    broken: f
                        .broken()
                        .into_iter()
                        .map(|(constraint, g, bound)| Broken {
                            constraint,
                            g: fin(g),
                            bound,
                        })
                        .collect(),
                },
            }
        })
        .collect();
    Results {
        command: st.command_line(),
        ridelab_version: env!("CARGO_PKG_VERSION"),
        scenario: s.file_name(),
        unset: &st.unset,
        set: &st.set,
        controllers: st.choices.iter().map(Choice::id).collect(),
        tune: st.tune,
        algorithm: &st.algorithm,
        population: study.population(),
        generations: st.generations,
        seed: st.seed,
        samples: st.samples,
        threads: st.threads,
        sample_time: s.sample_time(),
        duration: s.duration(),
        cases,
        tunings,
        fronts,
        robustness,
        timings_s: study.timings,
        failed_tunings,
    }
}

/// `front-<kind>.csv`: a tuning's final non-dominated set, one row per member in the
/// optimiser's order. Columns: `id` (the row's 0-based number, a count), the decision
/// variables ([`Problem::var_names`], reals in their units, e.g. `k` (m/s²) for smc,
/// `c_sky`, `c_ground` (N·s/m) for skyhook, `log10_q_*`, `log10_r` (log10 of the LQR
/// weights) for lqr), the objectives ([`Problem::obj_names`]: the scenario's
/// `[tuning] objectives`, each in its indicator's unit, e.g. `psi1` (m), `psi2` (N/s),
/// `psi4` (N), `psi5` (m/s²); every objective a real, so the count `psi3` too, as in
/// `17.0`), and the flag `compromise` (the member [`Tuning::compromise`]).
pub fn front_table(t: &Tuning) -> Table {
    let members = &t.result.pareto;
    let mut table = Table::new();
    table.push("id", Column::Count((0..members.len() as u64).collect()));
    for (i, name) in t.problem.var_names().into_iter().enumerate() {
        table.push(name, Column::Real(members.iter().map(|m| m.x[i]).collect()));
    }
    for (j, name) in t.problem.obj_names().into_iter().enumerate() {
        table.push(
            name,
            Column::Real(members.iter().map(|m| m.objectives[j]).collect()),
        );
    }
    table.push(
        "compromise",
        Column::Flag((0..members.len()).map(|i| i == t.compromise).collect()),
    );
    table
}

/// `s` as a TOML basic string.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// The data files (everything but the report itself) as `(path in the output folder,
/// contents)`, in the order they are written; a csv road file goes into `scenarios/`
/// beside the case files, which name it there.
pub fn data_files(study: &Study) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> anyhow::Result<()> {
        files.push((name.to_string(), bytes.to_vec()));
        Ok(())
    };
    put(
        "results.json",
        (serde_json::to_string_pretty(&results(study))? + "\n").as_bytes(),
    )?;
    for t in &study.tunings {
        put(
            &format!("front-{}.csv", t.case),
            front_table(t).to_csv().as_bytes(),
        )?;
    }
    for c in &study.cases {
        put(
            &format!("frequency-{}.csv", c.id),
            c.response.table().to_csv().as_bytes(),
        )?;
    }
    // a csv road goes beside the scenario files, which name it by its file name
    let road = match study.scenario.road_spec().csv_source() {
        Some(src) => {
            let name = src
                .resolved
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "road.csv".into());
            let bytes = std::fs::read(&src.resolved).map_err(|e| {
                anyhow::anyhow!("{}: cannot read the road file: {e}", src.resolved.display())
            })?;
            put(&format!("scenarios/{name}"), &bytes)?;
            Some((src.path.clone(), name))
        }
        None => None,
    };
    for c in &study.cases {
        let mut toml = c.scenario.to_toml();
        if let Some((given, name)) = &road {
            toml = toml.replacen(
                &format!("path = {}", toml_string(given)),
                &format!("path = {}", toml_string(name)),
                1,
            );
        }
        let how = if c.tuned {
            "the compromise of its tuning"
        } else {
            "its scenario gains"
        };
        let text = format!(
            "# ridelab compare: the case `{}` ({}, {how}) of the report.\n# `ridelab simulate {}.toml --out DIR` gives the report's numbers.\n{}",
            c.id,
            c.label(),
            c.id,
            toml
        );
        put(&format!("scenarios/{}.toml", c.id), text.as_bytes())?;
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_counts_weakly_dominated_members() {
        let a = vec![vec![1.0, 1.0]];
        let b = vec![vec![1.0, 2.0], vec![0.5, 3.0], vec![1.0, 1.0]];
        assert_eq!(coverage(&a, &b), 2.0 / 3.0);
        assert_eq!(coverage(&b, &a), 1.0);
        assert_eq!(coverage(&a, &[]), 1.0);
    }

    #[test]
    fn front_table_has_the_id_the_gains_the_objectives_and_the_compromise() {
        use crate::test_support::{member, run_result};
        let kind = ControllerKind::Smc;
        let members = vec![
            member(&[0.5], &[1.0, 2.0, 3.0, 4.0, 5.0]),
            member(&[1.5], &[0.25, 2000.5, 17.0, 30.0, 0.125]),
        ];
        let t = Tuning {
            case: kind.name().into(),
            kind,
            problem: TuningProblem::new(&Scenario::paper(), kind, 1).unwrap(),
            result: run_result(members),
            compromise: 1,
            tuned: ControllerSpec::default_for(kind),
            hypervolume: 0.0,
            seconds: 0.0,
            evaluation_seconds: 0.0,
        };
        let csv = front_table(&t).to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3, "{csv}");
        assert_eq!(lines[0], "id,k,psi1,psi2,psi3,psi4,psi5,compromise");
        // every objective a real in shortest round-trip form, psi3 too
        assert_eq!(lines[2], "1,1.5,0.25,2000.5,17.0,30.0,0.125,true");
    }

    #[test]
    fn settings_are_checked_once() {
        let s = Scenario::paper();
        let args = Args {
            scenario: None,
            out: PathBuf::from("out dir"),
            controllers: Some("lqr,smc".into()),
            tune: true,
            pop: Some(8),
            gen: Some(2),
            seed: Some(3),
            samples: None,
            threads: Some(1),
            unset: vec![],
            set: vec![],
        };
        let st = Settings::from_args(&args, &s).unwrap();
        assert_eq!(
            st.choices,
            [
                Choice::Kind(ControllerKind::Lqr),
                Choice::Kind(ControllerKind::Smc)
            ]
        );
        assert_eq!(
            st.command_line(),
            "ridelab compare --out 'out dir' --controllers lqr,smc --tune --pop 8 --gen 2 --seed 3"
        );
        let bad = |a: Args| Settings::from_args(&a, &s).unwrap_err().0;
        assert!(bad(Args {
            pop: Some(2),
            ..args.clone()
        })
        .contains("--pop"));
        assert!(bad(Args {
            controllers: Some("passive".into()),
            ..args.clone()
        })
        .contains("--tune"));
        assert!(bad(Args {
            samples: Some(4),
            ..args.clone()
        })
        .contains("[uncertainty]"));
        assert!(bad(Args {
            controllers: Some("smc,smc".into()),
            ..args.clone()
        })
        .contains("twice"));
        assert!(bad(Args {
            threads: Some(0),
            ..args
        })
        .contains("--threads"));
    }
}
