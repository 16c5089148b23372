//! `ridelab reproduce`: the paper's study end to end, on the embedded paper scenario
//! (docs/model.md §2).
//!
//! 1. **Tuning** (docs/model.md §6, paper §3.2): SMC over `k ∈ [0, 5]` and super-twisting HOSMC
//!    over `(k1, k2) ∈ [0, 10] × [0, 50]`, minimising `(ψ1, …, ψ5)` (eqs. 38–42) with
//!    NSGA-II; each front's compromise member gives the *tuned* gains. The paper's gains
//!    are evaluated on the same objectives and placed against the front.
//! 2. **Simulation**: the passive car, SMC and HOSMC with the paper's Table 1 gains
//!    (`k = 0.55`; `k1 = 1.43`, `k2 = 9.69`) and with the tuned gains, each through
//!    [`simulate::run_with`] — the very function behind `ridelab simulate`.
//! 3. **The real rig** ([`rig`]): the same five cases on the embedded
//!    `scenarios/quanser-rig.toml` (first-order actuator, force limit, one-sample delay,
//!    quantised encoders with differenced velocities; docs/model.md §8–§9).
//! 4. **The sampling study** the paper lacks: CI (`rms(u̇)`, eq. 46) of SMC and HOSMC,
//!    and their ratio, for every `Ts` of [`SAMPLE_TIMES`], with both sets of gains.
//! 5. **The seed study**: both tunings again with [`Budget::extra_seeds`] more seeds;
//!    their fronts' hypervolumes under one common normalisation show whether the fronts
//!    agree (in quality: equal hypervolumes do not make equal fronts), their compromises
//!    how sharply the tuned gains are determined.
//! 6. **The report** (the private modules `figures` and `text`, on the report builder
//!    [`ridelab_report`]): `report.html`, `report.md` and its figures, and the data
//!    behind them (`results.json`, CSV files, one scenario file per case).
//!
//! The budget: [`Budget::DEFAULT`] (population 100 × 200 generations, 4 more seeds)
//! is meant to give converged fronts — the report's convergence figure and seed table
//! show whether the hypervolume still grows and how far the five seeds' fronts differ;
//! [`Budget::QUICK`] is a smoke test whose fronts are not converged. The seed fixes the results for any number of threads (docs/model.md §6).

use std::path::{Path, PathBuf};
use std::time::Instant;

use ridelab_moga::dominance::dominates;
use ridelab_moga::{decision, GenerationRecord, HvNormalization, Problem, RunResult};
use ridelab_sim::Indicators;
use serde::Serialize;

pub mod rig;

pub use crate::format::{secs, short, sig};
pub use crate::labels::{controller_label, gains_text};
use crate::output::{self, IndicatorValues, StabilityCheck};
use crate::progress::Progress;
use crate::scenario::{ControllerKind, ControllerSpec, InputError, PassiveSpec, Scenario};
use crate::simulate::{self, Run};
use crate::table::{Column, Table};
use crate::tune::{self, TuningProblem};
use crate::warnings::Warning;

/// The sample times of the sampling study (s); 10 s is a whole multiple of each.
pub const SAMPLE_TIMES: [f64; 8] = [1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2];

/// The chattering reduction of HOSMC relative to SMC that the paper reports (§IV, from
/// its Fig. 9): "approximately % 64".
pub const PAPER_CI_REDUCTION: f64 = 0.64;

/// The algorithm of both tunings.
pub const ALGORITHM: &str = "nsga2";

/// `ridelab reproduce` arguments.
#[derive(Clone, Debug)]
pub struct Args {
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// Smoke-test budget (population 20 × 8 generations): fronts NOT converged.
    pub quick: bool,
    /// Population of each tuning [default: 100; 20 with --quick].
    pub pop: Option<usize>,
    /// Generations of each tuning [default: 200; 8 with --quick].
    pub gen: Option<u64>,
    /// Seed of both tunings (ChaCha8).
    pub seed: u64,
    /// Evaluation threads; the results do not depend on it [default: all cores].
    pub threads: Option<usize>,
}

/// The tuning budget of each controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Population size.
    pub population: usize,
    /// Generations (the first is the initial population).
    pub generations: u64,
    /// Seeds after the main one with which the seed study tunes again.
    pub extra_seeds: u64,
}

impl Budget {
    /// The documented default: converged fronts (module docs); the run prints its own
    /// wall time per phase.
    pub const DEFAULT: Budget = Budget {
        population: 100,
        generations: 200,
        extra_seeds: 4,
    };
    /// `--quick`: a smoke test, fronts not converged.
    pub const QUICK: Budget = Budget {
        population: 20,
        generations: 8,
        extra_seeds: 1,
    };
}

/// Validated settings.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Output folder.
    pub out: PathBuf,
    /// Whether `--quick` was given.
    pub quick: bool,
    /// The budget of each tuning.
    pub budget: Budget,
    /// Seed of both tunings.
    pub seed: u64,
    /// Evaluation threads.
    pub threads: usize,
}

impl Settings {
    /// Check the arguments once.
    pub fn from_args(a: &Args) -> Result<Self, InputError> {
        let base = if a.quick {
            Budget::QUICK
        } else {
            Budget::DEFAULT
        };
        let budget = Budget {
            population: a.pop.unwrap_or(base.population),
            generations: a.gen.unwrap_or(base.generations),
            ..base
        };
        if budget.population < 4 {
            return Err(InputError(format!(
                "--pop: expected a population of at least 4, found {}",
                budget.population
            )));
        }
        if budget.generations < 1 {
            return Err(InputError(
                "--gen: expected at least 1 generation, found 0".into(),
            ));
        }
        let threads = crate::progress::threads(a.threads)?;
        Ok(Self {
            out: a.out.clone(),
            quick: a.quick,
            budget,
            seed: a.seed,
            threads,
        })
    }

    /// Whether the budget is the default one (the report's fronts are then converged).
    pub fn is_default_budget(&self) -> bool {
        self.budget == Budget::DEFAULT
    }

    /// The command line that reproduces these results (the thread count does not
    /// change them, so it is left out).
    pub fn command_line(&self) -> String {
        let mut s = format!("ridelab reproduce --out {}", shell_word(&self.out));
        if self.quick {
            s += " --quick";
        }
        let base = if self.quick {
            Budget::QUICK
        } else {
            Budget::DEFAULT
        };
        if self.budget.population != base.population {
            s += &format!(" --pop {}", self.budget.population);
        }
        if self.budget.generations != base.generations {
            s += &format!(" --gen {}", self.budget.generations);
        }
        if self.seed != 1 {
            s += &format!(" --seed {}", self.seed);
        }
        s
    }
}

fn shell_word(p: &Path) -> String {
    let s = p.display().to_string();
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+:=@%".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// Which gains a case uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gains {
    /// No controller (the passive car).
    None,
    /// The paper's Table 1.
    Paper,
    /// The compromise of this run's tuning.
    Tuned,
}

/// One simulated case of the study.
#[derive(Clone, Debug)]
pub struct Case {
    /// `passive`, `smc-paper`, `hosmc-paper`, `smc-tuned` or `hosmc-tuned` (also the
    /// name of its scenario file).
    pub id: &'static str,
    /// Which gains.
    pub gains: Gains,
    /// The run (trace and indicators).
    pub run: Run,
}

impl Case {
    /// A label for tables and legends, e.g. `SMC (paper)`.
    pub fn label(&self) -> String {
        let name = controller_label(self.run.controller.kind());
        match self.gains {
            Gains::None => name.to_string(),
            Gains::Paper => format!("{name} (paper)"),
            Gains::Tuned => format!("{name} (tuned)"),
        }
    }
}

/// The paper's Table 1 gains for `kind` (`α` is the 10 1/s of docs/model.md §4).
pub fn paper_spec(kind: ControllerKind) -> ControllerSpec {
    ControllerSpec::default_for(kind)
}

/// One controller's tuning.
pub struct TuningOutcome {
    /// `smc` or `hosmc`.
    pub kind: ControllerKind,
    /// The problem (to re-evaluate members).
    pub problem: TuningProblem,
    /// The optimiser's result (final non-dominated set, history).
    pub result: RunResult,
    /// Index of the compromise (docs/model.md §6) in `result.pareto`.
    pub compromise: usize,
    /// The compromise's controller.
    pub tuned: ControllerSpec,
    /// The paper's gains.
    pub paper: ControllerSpec,
    /// `(ψ1, …, ψ5)` of the paper's gains on the same scenario.
    pub paper_objectives: Vec<f64>,
    /// How many members of the final set dominate the paper's gains.
    pub paper_dominated_by: usize,
    /// Distance to the ideal point in the front's normalised objectives (the docs/model.md §6
    /// measure) of the compromise and of the paper's gains (which may lie outside the
    /// front's range, so its coordinates may leave `[0, 1]`).
    pub distance_compromise: f64,
    /// See [`Self::distance_compromise`].
    pub distance_paper: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// CI and RCI of one controller at one sample time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SampledRun {
    /// `rms(u̇)` (N/s).
    pub ci: f64,
    /// `rms(ÿs)` (m/s²).
    pub rci: f64,
    /// `rms(ū)` (N).
    pub cei: f64,
}

impl From<&Indicators> for SampledRun {
    fn from(i: &Indicators) -> Self {
        Self {
            ci: i.ci,
            rci: i.rci,
            cei: i.cei,
        }
    }
}

/// One row of the sampling study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplingRow {
    /// Sample time `Ts` (s).
    pub sample_time: f64,
    /// SMC with the paper's gain.
    pub smc_paper: SampledRun,
    /// HOSMC with the paper's gains.
    pub hosmc_paper: SampledRun,
    /// SMC with the tuned gain.
    pub smc_tuned: SampledRun,
    /// HOSMC with the tuned gains.
    pub hosmc_tuned: SampledRun,
}

impl SamplingRow {
    /// `CI_HOSMC / CI_SMC` with the paper's gains.
    pub fn ratio_paper(&self) -> f64 {
        self.hosmc_paper.ci / self.smc_paper.ci
    }
    /// `CI_HOSMC / CI_SMC` with the tuned gains.
    pub fn ratio_tuned(&self) -> f64 {
        self.hosmc_tuned.ci / self.smc_tuned.ci
    }
}

/// One tuning's outcome with one seed, for the seed study.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedTuning {
    /// The compromise's controller.
    pub tuned: ControllerSpec,
    /// Its indicators on the paper scenario.
    pub indicators: Indicators,
    /// The final non-dominated set's objectives.
    pub front: Vec<Vec<f64>>,
    /// Hypervolume of `front` with every seed's fronts of this controller normalised
    /// alike (by the ideal and nadir of their union; reference point 1.1), so that the
    /// seeds compare.
    pub hypervolume: f64,
}

/// Both tunings with one seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SeedRow {
    /// The seed.
    pub seed: u64,
    /// SMC.
    pub smc: SeedTuning,
    /// HOSMC.
    pub hosmc: SeedTuning,
}

impl SeedTuning {
    fn of(t: &TuningOutcome) -> anyhow::Result<Self> {
        let x = &t.result.pareto[t.compromise].x;
        Ok(Self {
            tuned: t.tuned,
            indicators: t.problem.indicators(x)?,
            front: t.result.pareto_objectives(),
            hypervolume: f64::NAN,
        })
    }
}

/// Fill in [`SeedTuning::hypervolume`] for the tunings of one controller.
fn common_hypervolume(tunings: &mut [&mut SeedTuning]) {
    let all: Vec<&[f64]> = tunings
        .iter()
        .flat_map(|t| t.front.iter().map(Vec::as_slice))
        .collect();
    if all.is_empty() {
        return;
    }
    let n = HvNormalization::from_front(&all);
    for t in tunings.iter_mut() {
        let f: Vec<&[f64]> = t.front.iter().map(Vec::as_slice).collect();
        t.hypervolume = n.hypervolume(&f);
    }
}

/// Wall time of each part (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Tuning SMC.
    pub tune_smc: f64,
    /// Tuning HOSMC.
    pub tune_hosmc: f64,
    /// The five simulations of the main comparison.
    pub simulate: f64,
    /// The sampling study.
    pub sampling: f64,
    /// The five cases on the rig.
    pub rig: f64,
    /// The tunings with the other seeds.
    pub seeds: f64,
    /// Rendering the figures.
    pub figures: f64,
    /// Everything before the report's files are written.
    pub total: f64,
}

/// Everything the report shows.
pub struct Study {
    /// The settings it ran with.
    pub settings: Settings,
    /// The paper scenario.
    pub scenario: Scenario,
    /// SMC's tuning.
    pub smc: TuningOutcome,
    /// HOSMC's tuning.
    pub hosmc: TuningOutcome,
    /// `passive`, `smc-paper`, `hosmc-paper`, `smc-tuned`, `hosmc-tuned`, in this order.
    pub cases: Vec<Case>,
    /// The sampling study, one row per [`SAMPLE_TIMES`] entry.
    pub sampling: Vec<SamplingRow>,
    /// The same five cases on the real rig's loop (`scenarios/quanser-rig.toml`).
    pub rig: rig::Rig,
    /// The tunings repeated with other seeds (the first row is the main run's).
    pub seeds: Vec<SeedRow>,
    /// Wall times.
    pub timings: Timings,
}

impl Study {
    /// The case with this id.
    pub fn case(&self, id: &str) -> &Case {
        self.cases
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no case {id}"))
    }

    /// The tuning of `kind`.
    pub fn tuning(&self, kind: ControllerKind) -> &TuningOutcome {
        match kind {
            ControllerKind::Smc => &self.smc,
            ControllerKind::Hosmc => &self.hosmc,
            ControllerKind::Passive | ControllerKind::Skyhook | ControllerKind::Lqr => {
                panic!("the study tunes smc and hosmc only, not {}", kind.name())
            }
        }
    }
}

/// Tune `kind` on `scenario` and evaluate the paper's gains on the same problem.
pub fn tune_controller(
    scenario: &Scenario,
    kind: ControllerKind,
    settings: &Settings,
) -> anyhow::Result<TuningOutcome> {
    let start = Instant::now();
    let (problem, result) = tune::tune_in_memory(
        scenario,
        kind,
        ALGORITHM,
        Some(settings.budget.population),
        settings.budget.generations,
        settings.seed,
        settings.threads,
    )?;
    let objs = result.pareto_objectives();
    let compromise = decision::compromise(&objs)
        .ok_or_else(|| anyhow::anyhow!("tuning {}: no feasible member", kind.name()))?;
    let tuned = problem.spec(&result.pareto[compromise].x);
    let paper = paper_spec(kind);
    let x_paper = problem.decision_vector(&paper);
    let paper_objectives = problem.indicators(&x_paper)?.objectives().to_vec();
    let paper_dominated_by = objs
        .iter()
        .filter(|f| dominates(f, &paper_objectives))
        .count();
    let distance = |f: &[f64]| {
        normalise(&objs, f)
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
    };
    Ok(TuningOutcome {
        kind,
        distance_compromise: distance(&objs[compromise]),
        distance_paper: distance(&paper_objectives),
        problem,
        result,
        compromise,
        tuned,
        paper,
        paper_objectives,
        paper_dominated_by,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// `f` in the objectives of `front` normalised by the front's own `[ideal, nadir]`, as
/// docs/model.md §6's compromise measures them (an objective with zero range gives 0); `f` may be
/// a point outside the front, whose coordinates may then leave `[0, 1]`.
pub fn normalise(front: &[Vec<f64>], f: &[f64]) -> Vec<f64> {
    if front.is_empty() {
        return vec![0.0; f.len()];
    }
    let refs: Vec<&[f64]> = front.iter().map(Vec::as_slice).collect();
    let n = HvNormalization::from_front(&refs);
    f.iter()
        .enumerate()
        .map(|(i, &v)| {
            let r = n.nadir[i] - n.ideal[i];
            if r > 0.0 {
                (v - n.ideal[i]) / r
            } else {
                0.0
            }
        })
        .collect()
}

/// The sampling study: SMC and HOSMC with both sets of gains at every [`SAMPLE_TIMES`].
pub fn sampling_study(
    scenario: &Scenario,
    smc_tuned: &ControllerSpec,
    hosmc_tuned: &ControllerSpec,
) -> anyhow::Result<Vec<SamplingRow>> {
    SAMPLE_TIMES
        .iter()
        .map(|&ts| {
            let s = scenario
                .with_sample_time(ts)
                .map_err(|e| anyhow::anyhow!("Ts = {ts} s: {e}"))?;
            let sim = s.simulator()?;
            let run = |spec: &ControllerSpec| -> anyhow::Result<SampledRun> {
                let r = simulate::run_with(&s, &sim, spec)
                    .map_err(|e| e.context(format!("sampling study, Ts = {ts} s")))?;
                Ok(SampledRun::from(&r.indicators))
            };
            Ok(SamplingRow {
                sample_time: ts,
                smc_paper: run(&paper_spec(ControllerKind::Smc))?,
                hosmc_paper: run(&paper_spec(ControllerKind::Hosmc))?,
                smc_tuned: run(smc_tuned)?,
                hosmc_tuned: run(hosmc_tuned)?,
            })
        })
        .collect()
}

/// Run the whole study (no files written), telling `progress` what it does.
pub fn run_study(settings: &Settings, progress: &dyn Progress) -> anyhow::Result<Study> {
    let start = Instant::now();
    let scenario = Scenario::paper();
    let b = settings.budget;
    let mut timings = Timings::default();
    let mut tuned = Vec::new();
    for (kind, vars) in [
        (ControllerKind::Smc, "k"),
        (ControllerKind::Hosmc, "k1, k2"),
    ] {
        progress.note(&format!(
            "tuning {} ({vars}): {ALGORITHM}, population {} × {} generations, seed {}, {} thread(s)…",
            controller_label(kind),
            b.population,
            b.generations,
            settings.seed,
            settings.threads
        ));
        let t = tune_controller(&scenario, kind, settings)?;
        progress.note(&format!(
            "  {} s; compromise {}",
            secs(t.seconds),
            gains_text(&t.tuned)
        ));
        tuned.push(t);
    }
    let hosmc = tuned.pop().expect("two tunings");
    let smc = tuned.pop().expect("two tunings");
    timings.tune_smc = smc.seconds;
    timings.tune_hosmc = hosmc.seconds;

    progress.note("simulating passive, SMC and HOSMC with the paper's and the tuned gains…");
    let t0 = Instant::now();
    let sim = scenario.simulator_with(true)?;
    let specs: [(&'static str, Gains, ControllerSpec); 5] = [
        ("passive", Gains::None, ControllerSpec::Passive(PassiveSpec)),
        ("smc-paper", Gains::Paper, smc.paper),
        ("hosmc-paper", Gains::Paper, hosmc.paper),
        ("smc-tuned", Gains::Tuned, smc.tuned),
        ("hosmc-tuned", Gains::Tuned, hosmc.tuned),
    ];
    let cases = specs
        .iter()
        .map(|(id, gains, spec)| {
            Ok(Case {
                id,
                gains: *gains,
                run: simulate::run_with(&scenario, &sim, spec)?,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    timings.simulate = t0.elapsed().as_secs_f64();
    progress.note(&format!("  {} s", secs(timings.simulate)));

    progress.note(&format!(
        "the same five cases on the rig ({}: actuator lag, force limit, delay, quantised encoders)…",
        rig::RIG_FILE
    ));
    let rig = rig::run_cases(&cases)?;
    timings.rig = rig.seconds;
    progress.note(&format!("  {} s", secs(timings.rig)));

    progress.note(&format!(
        "sampling study: CI at {} sample times from {} s to {} s…",
        SAMPLE_TIMES.len(),
        SAMPLE_TIMES[0],
        SAMPLE_TIMES[SAMPLE_TIMES.len() - 1]
    ));
    let t0 = Instant::now();
    let sampling = sampling_study(&scenario, &smc.tuned, &hosmc.tuned)?;
    timings.sampling = t0.elapsed().as_secs_f64();
    progress.note(&format!("  {} s", secs(timings.sampling)));

    progress.note(&format!(
        "seed study: both tunings again with seeds {}…",
        (1..=settings.budget.extra_seeds)
            .map(|i| (settings.seed + i).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let t0 = Instant::now();
    let mut seeds = vec![SeedRow {
        seed: settings.seed,
        smc: SeedTuning::of(&smc)?,
        hosmc: SeedTuning::of(&hosmc)?,
    }];
    for i in 1..=settings.budget.extra_seeds {
        let other = Settings {
            seed: settings.seed.wrapping_add(i),
            ..settings.clone()
        };
        let row = SeedRow {
            seed: other.seed,
            smc: SeedTuning::of(&tune_controller(&scenario, ControllerKind::Smc, &other)?)?,
            hosmc: SeedTuning::of(&tune_controller(&scenario, ControllerKind::Hosmc, &other)?)?,
        };
        progress.note(&format!(
            "  seed {}: SMC {}; HOSMC {}",
            row.seed,
            gains_text(&row.smc.tuned),
            gains_text(&row.hosmc.tuned)
        ));
        seeds.push(row);
    }
    common_hypervolume(&mut seeds.iter_mut().map(|r| &mut r.smc).collect::<Vec<_>>());
    common_hypervolume(&mut seeds.iter_mut().map(|r| &mut r.hosmc).collect::<Vec<_>>());
    timings.seeds = t0.elapsed().as_secs_f64();
    progress.note(&format!("  {} s", secs(timings.seeds)));
    timings.total = start.elapsed().as_secs_f64();
    Ok(Study {
        settings: settings.clone(),
        scenario,
        smc,
        hosmc,
        cases,
        sampling,
        rig,
        seeds,
        timings,
    })
}

/// The warnings of a run on scenario `s` ([`crate::warnings::run`], as `simulate` gives
/// them).
pub fn warnings_of(s: &Scenario, run: &Run) -> Vec<crate::warnings::Warning> {
    crate::warnings::run(s, &run.checks, &run.indicators)
}

/// `results.json`: every number of the report, at full precision.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Results {
    /// The command line that reproduces it.
    pub command: String,
    /// The version of ridelab.
    pub ridelab_version: &'static str,
    /// Whether `--quick` was given.
    pub quick: bool,
    /// The algorithm of both tunings.
    pub algorithm: &'static str,
    /// Population of each tuning.
    pub population: usize,
    /// Generations of each tuning.
    pub generations: u64,
    /// Seed of both tunings.
    pub seed: u64,
    /// Evaluation threads.
    pub threads: usize,
    /// Sample time `Ts` (s) of the paper scenario.
    pub sample_time: f64,
    /// Its duration (s).
    pub duration: f64,
    /// [`PAPER_CI_REDUCTION`].
    pub paper_ci_reduction: f64,
    /// The five cases.
    pub cases: Vec<CaseResult>,
    /// Both tunings.
    pub tuning: Tunings,
    /// One row per [`SAMPLE_TIMES`] entry.
    pub sampling_study: Vec<SamplingResult>,
    /// The five cases on the rig.
    pub rig: RigResult,
    /// The tunings with each seed.
    pub seed_study: Vec<SeedResult>,
    /// [`Timings`] (s).
    pub timings_s: Timings,
}

/// One case of [`Results`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    /// [`Case::id`].
    pub id: &'static str,
    /// [`Case::label`].
    pub label: String,
    /// The controller's kind.
    pub controller: &'static str,
    /// Its gains.
    pub gains: simulate::Gains,
    /// Its indicators.
    pub indicators: IndicatorValues,
    /// Its stability check (`None`: the kind has none).
    pub stability: Option<StabilityCheck>,
    /// The case's scenario file in the output folder.
    pub scenario_file: String,
    /// What ridelab's checks found in its run.
    pub warnings: Vec<Warning>,
}

/// Both tunings of [`Results`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tunings {
    /// SMC's.
    pub smc: TuningResult,
    /// HOSMC's.
    pub hosmc: TuningResult,
}

/// One tuning of [`Results`] ([`TuningOutcome`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuningResult {
    /// The controller's kind.
    pub controller: &'static str,
    /// The decision variables.
    pub variables: Vec<String>,
    /// Their bounds.
    pub bounds: Vec<(f64, f64)>,
    /// Members of the final set.
    pub front_size: usize,
    /// Evaluations.
    pub evaluations: u64,
    /// Generations.
    pub generations: u64,
    /// The final set's hypervolume (`None`: not computed).
    pub hypervolume: Option<f64>,
    /// [`TuningOutcome::compromise`].
    pub compromise_index: usize,
    /// The compromise's decision variables.
    pub compromise_x: Vec<f64>,
    /// Its objectives.
    pub compromise_objectives: Vec<f64>,
    /// [`TuningOutcome::paper_objectives`].
    pub paper_objectives: Vec<f64>,
    /// [`TuningOutcome::paper_dominated_by`].
    pub paper_dominated_by: usize,
    /// [`TuningOutcome::distance_compromise`].
    pub distance_to_ideal_compromise: f64,
    /// [`TuningOutcome::distance_paper`].
    pub distance_to_ideal_paper: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// One row of the sampling study in [`Results`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SamplingResult {
    /// Sample time `Ts` (s).
    pub sample_time: f64,
    /// SMC with the paper's gain.
    pub smc_paper: SampledRun,
    /// HOSMC with the paper's gains.
    pub hosmc_paper: SampledRun,
    /// SMC with the tuned gain.
    pub smc_tuned: SampledRun,
    /// HOSMC with the tuned gains.
    pub hosmc_tuned: SampledRun,
    /// [`SamplingRow::ratio_paper`].
    pub ci_ratio_paper: f64,
    /// [`SamplingRow::ratio_tuned`].
    pub ci_ratio_tuned: f64,
}

/// The rig's part of [`Results`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RigResult {
    /// [`rig::RIG_FILE`].
    pub scenario: &'static str,
    /// The five cases on the rig.
    pub cases: Vec<RigCaseResult>,
    /// [`rig::Rig::ci_reduction`] with the paper's gains.
    pub ci_reduction_paper: f64,
    /// And with the tuned gains.
    pub ci_reduction_tuned: f64,
}

/// One case on the rig in [`Results`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RigCaseResult {
    /// [`rig::RigCase::id`].
    pub id: &'static str,
    /// The controller's kind.
    pub controller: &'static str,
    /// Its gains.
    pub gains: simulate::Gains,
    /// Its indicators.
    pub indicators: IndicatorValues,
    /// ISO 2631-1 Annex C reactions of its `aw_rms`.
    pub comfort_reactions: Vec<&'static str>,
    /// The case's scenario file in the output folder.
    pub scenario_file: String,
    /// What ridelab's checks found in its run.
    pub warnings: Vec<Warning>,
}

/// One seed of the seed study in [`Results`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// SMC's tuning.
    pub smc: SeedTuningResult,
    /// HOSMC's.
    pub hosmc: SeedTuningResult,
}

/// One tuning of the seed study in [`Results`] ([`SeedTuning`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedTuningResult {
    /// The compromise's gains.
    pub gains: simulate::Gains,
    /// Its indicators.
    pub indicators: IndicatorValues,
    /// [`SeedTuning::hypervolume`].
    pub hypervolume_common: f64,
}

impl From<&SeedTuning> for SeedTuningResult {
    fn from(t: &SeedTuning) -> Self {
        Self {
            gains: simulate::gains(&t.tuned),
            indicators: IndicatorValues(t.indicators),
            hypervolume_common: t.hypervolume,
        }
    }
}

impl From<&TuningOutcome> for TuningResult {
    fn from(t: &TuningOutcome) -> Self {
        let r = &t.result;
        Self {
            controller: t.kind.name(),
            variables: t.problem.var_names(),
            bounds: t.problem.bounds().to_vec(),
            front_size: r.pareto.len(),
            evaluations: r.evaluations,
            generations: r.generations,
            hypervolume: r.history.last().and_then(|h| h.hypervolume),
            compromise_index: t.compromise,
            compromise_x: r.pareto[t.compromise].x.clone(),
            compromise_objectives: r.pareto[t.compromise].objectives.clone(),
            paper_objectives: t.paper_objectives.clone(),
            paper_dominated_by: t.paper_dominated_by,
            distance_to_ideal_compromise: t.distance_compromise,
            distance_to_ideal_paper: t.distance_paper,
            seconds: t.seconds,
        }
    }
}

/// `results.json` of `study`.
pub fn results(study: &Study) -> Results {
    let s = &study.settings;
    let cases = study
        .cases
        .iter()
        .map(|c| CaseResult {
            id: c.id,
            label: c.label(),
            controller: c.run.controller.kind().name(),
            gains: simulate::gains(&c.run.controller),
            indicators: IndicatorValues(c.run.indicators),
            stability: study
                .scenario
                .stability(&c.run.controller)
                .map(|st| StabilityCheck::of(&st, study.scenario.tuning().disturbance_bound())),
            scenario_file: format!("scenarios/{}.toml", c.id),
            warnings: warnings_of(&study.scenario, &c.run),
        })
        .collect();
    let sampling_study = study
        .sampling
        .iter()
        .map(|row| SamplingResult {
            sample_time: row.sample_time,
            smc_paper: row.smc_paper,
            hosmc_paper: row.hosmc_paper,
            smc_tuned: row.smc_tuned,
            hosmc_tuned: row.hosmc_tuned,
            ci_ratio_paper: row.ratio_paper(),
            ci_ratio_tuned: row.ratio_tuned(),
        })
        .collect();
    let rig = RigResult {
        scenario: rig::RIG_FILE,
        cases: study
            .rig
            .cases
            .iter()
            .map(|c| RigCaseResult {
                id: c.id,
                controller: c.run.controller.kind().name(),
                gains: simulate::gains(&c.run.controller),
                indicators: IndicatorValues(c.run.indicators),
                comfort_reactions: output::comfort_reaction_list(c.run.indicators.comfort.aw_rms),
                scenario_file: format!("scenarios/rig-{}.toml", c.id),
                warnings: warnings_of(&study.rig.scenario, &c.run),
            })
            .collect(),
        ci_reduction_paper: study.rig.ci_reduction(false),
        ci_reduction_tuned: study.rig.ci_reduction(true),
    };
    let seed_study = study
        .seeds
        .iter()
        .map(|r| SeedResult {
            seed: r.seed,
            smc: (&r.smc).into(),
            hosmc: (&r.hosmc).into(),
        })
        .collect();
    Results {
        command: s.command_line(),
        ridelab_version: env!("CARGO_PKG_VERSION"),
        quick: s.quick,
        algorithm: ALGORITHM,
        population: s.budget.population,
        generations: s.budget.generations,
        seed: s.seed,
        threads: s.threads,
        sample_time: study.scenario.sample_time(),
        duration: study.scenario.duration(),
        paper_ci_reduction: PAPER_CI_REDUCTION,
        cases,
        tuning: Tunings {
            smc: (&study.smc).into(),
            hosmc: (&study.hosmc).into(),
        },
        sampling_study,
        rig,
        seed_study,
        timings_s: study.timings,
    }
}

/// `pareto-<controller>.csv`: the final non-dominated set of the tuning of `t.kind`, one
/// row per member in the optimiser's order. Columns: the decision variables
/// ([`Problem::var_names`], reals in their units: `k` (m/s²) for smc; `k1` (m^½/s^1.5),
/// `k2` (m/s³) for hosmc; `alpha` (1/s) when tuned), the objectives
/// ([`Problem::obj_names`], docs/model.md §5: `psi1` (m), `psi2` (N/s), `psi3` (a
/// count), `psi4` (N), `psi5` (m/s²)), and the flag `compromise` (the member
/// [`TuningOutcome::compromise`], the report's tuned gains).
pub fn pareto_table(t: &TuningOutcome) -> Table {
    let members = &t.result.pareto;
    let mut table = Table::new();
    for (i, name) in t.problem.var_names().into_iter().enumerate() {
        table.push(name, Column::Real(members.iter().map(|m| m.x[i]).collect()));
    }
    for (j, name) in t.problem.obj_names().into_iter().enumerate() {
        let values = members.iter().map(|m| m.objectives[j]);
        let column = if name == "psi3" {
            Column::Count(values.map(|v| v as u64).collect()) // a count
        } else {
            Column::Real(values.collect())
        };
        table.push(name, column);
    }
    table.push(
        "compromise",
        Column::Flag((0..members.len()).map(|i| i == t.compromise).collect()),
    );
    table
}

/// `history-<controller>.csv`: one row per generation of a tuning (`records`, the
/// tuning's [`RunResult::history`]). Columns: `generation` (1 = the initial population)
/// and `evaluations` (candidates evaluated so far), counts; `front_size`, the count of
/// members of the population's feasible non-dominated set; `hypervolume` of that set
/// (dimensionless, in the normalised objectives; empty where not computed); `elapsed_s`,
/// the wall time since the start of the run (s).
pub fn history_table(records: &[GenerationRecord]) -> Table {
    let mut t = Table::new();
    let count = |f: fn(&GenerationRecord) -> u64| Column::Count(records.iter().map(f).collect());
    t.push("generation", count(|r| r.generation));
    t.push("evaluations", count(|r| r.evaluations));
    t.push("front_size", count(|r| r.front_size as u64));
    t.push(
        "hypervolume",
        Column::MaybeReal(records.iter().map(|r| r.hypervolume).collect()),
    );
    t.push(
        "elapsed_s",
        Column::Real(records.iter().map(|r| r.elapsed_s).collect()),
    );
    t
}

/// `sampling.csv`: the sampling study, one row per sample time (`rows`, see
/// [`sampling_study`]); every column real. Columns: `sample_time_s`, the sample time
/// `Ts` (s); `ci_smc_paper`, `ci_hosmc_paper` (N/s), the chattering `rms(u̇)` of SMC and
/// HOSMC with the paper's gains, and `ci_ratio_paper`, `CI_HOSMC / CI_SMC`
/// (dimensionless); `ci_smc_tuned`, `ci_hosmc_tuned` (N/s) and `ci_ratio_tuned` the same
/// with the tuned gains; `rci_smc_paper`, `rci_hosmc_paper`, `rci_smc_tuned`,
/// `rci_hosmc_tuned`, the ride comfort `rms(ÿs)` (m/s²) of the four.
pub fn sampling_table(rows: &[SamplingRow]) -> Table {
    let mut t = Table::new();
    let mut put = |name: &str, f: fn(&SamplingRow) -> f64| {
        t.push(name, Column::Real(rows.iter().map(f).collect()));
    };
    put("sample_time_s", |r| r.sample_time);
    put("ci_smc_paper", |r| r.smc_paper.ci);
    put("ci_hosmc_paper", |r| r.hosmc_paper.ci);
    put("ci_ratio_paper", SamplingRow::ratio_paper);
    put("ci_smc_tuned", |r| r.smc_tuned.ci);
    put("ci_hosmc_tuned", |r| r.hosmc_tuned.ci);
    put("ci_ratio_tuned", SamplingRow::ratio_tuned);
    put("rci_smc_paper", |r| r.smc_paper.rci);
    put("rci_hosmc_paper", |r| r.hosmc_paper.rci);
    put("rci_smc_tuned", |r| r.smc_tuned.rci);
    put("rci_hosmc_tuned", |r| r.hosmc_tuned.rci);
    t
}

/// The data files (everything but the report itself) as `(path in the output folder,
/// contents)`, in the order they are written; `scenarios/` holds a replayable scenario
/// per case.
pub fn data_files(study: &Study) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut put = |name: &str, text: String| -> anyhow::Result<()> {
        files.push((name.to_string(), text.into_bytes()));
        Ok(())
    };
    put(
        "results.json",
        serde_json::to_string_pretty(&results(study))? + "\n",
    )?;
    for t in [&study.smc, &study.hosmc] {
        put(
            &format!("pareto-{}.csv", t.kind.name()),
            pareto_table(t).to_csv(),
        )?;
        put(
            &format!("history-{}.csv", t.kind.name()),
            history_table(&t.result.history).to_csv(),
        )?;
    }
    put("sampling.csv", sampling_table(&study.sampling).to_csv())?;
    for c in &study.cases {
        let s = study.scenario.with_controller(c.run.controller)?;
        let text = format!(
            "# ridelab reproduce: the case `{}` ({}) of the report.\n# `ridelab simulate {}.toml --out DIR` gives the report's numbers.\n{}",
            c.id,
            c.label(),
            c.id,
            s.to_toml()
        );
        put(&format!("scenarios/{}.toml", c.id), text)?;
    }
    for c in &study.rig.cases {
        let s = study.rig.scenario.with_controller(c.run.controller)?;
        let text = format!(
            "# ridelab reproduce: the case `{}` on the rig ({}) of the report's section on the real rig.\n# `ridelab simulate rig-{}.toml --out DIR` gives the report's numbers.\n{}",
            c.id,
            rig::RIG_FILE,
            c.id,
            s.to_toml()
        );
        put(&format!("scenarios/rig-{}.toml", c.id), text)?;
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_names_what_changes_the_results() {
        let a = Args {
            out: PathBuf::from("my report"),
            quick: true,
            pop: None,
            gen: Some(3),
            seed: 7,
            threads: Some(1),
        };
        let s = Settings::from_args(&a).unwrap();
        assert_eq!(
            s.budget,
            Budget {
                population: 20,
                generations: 3,
                extra_seeds: 1
            }
        );
        assert_eq!(
            s.command_line(),
            "ridelab reproduce --out 'my report' --quick --gen 3 --seed 7"
        );
        let bad = Args {
            threads: Some(0),
            ..a.clone()
        };
        assert!(Settings::from_args(&bad)
            .unwrap_err()
            .0
            .contains("--threads"));
        let bad = Args { pop: Some(2), ..a };
        assert!(Settings::from_args(&bad).unwrap_err().0.contains("--pop"));
    }

    #[test]
    fn pareto_table_has_the_gains_the_objectives_and_the_compromise() {
        use crate::test_support::{member, run_result};
        let kind = ControllerKind::Smc;
        let members = vec![
            member(&[0.5], &[1.0, 2.0, 3.0, 4.0, 5.0]),
            member(&[1.5], &[0.25, 2000.5, 17.0, 30.0, 0.125]),
        ];
        let t = TuningOutcome {
            kind,
            problem: TuningProblem::new(&Scenario::paper(), kind, 1).unwrap(),
            result: run_result(members),
            compromise: 1,
            tuned: paper_spec(kind),
            paper: paper_spec(kind),
            paper_objectives: vec![],
            paper_dominated_by: 0,
            distance_compromise: 0.0,
            distance_paper: 0.0,
            seconds: 0.0,
        };
        let csv = pareto_table(&t).to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3, "{csv}");
        assert_eq!(lines[0], "k,psi1,psi2,psi3,psi4,psi5,compromise");
        // psi3 a count (no `.0`), the other numbers reals in shortest round-trip form
        assert_eq!(lines[2], "1.5,0.25,2000.5,17,30.0,0.125,true");
    }

    #[test]
    fn history_table_has_one_row_per_generation() {
        let record =
            |generation, evaluations, front_size, hypervolume, elapsed_s| GenerationRecord {
                generation,
                evaluations,
                front_size,
                n_feasible: 99,
                hypervolume,
                elapsed_s,
                evaluation_s: 0.5,
            };
        let csv = history_table(&[
            record(1, 20, 3, None, 0.5),
            record(2, 40, 7, Some(0.75), 1.25),
        ])
        .to_csv();
        assert_eq!(
            csv,
            "generation,evaluations,front_size,hypervolume,elapsed_s\n\
             1,20,3,,0.5\n\
             2,40,7,0.75,1.25\n"
        );
    }

    #[test]
    fn sampling_table_has_the_ratios() {
        let run = |ci, rci| SampledRun { ci, rci, cei: 9.0 };
        let row = SamplingRow {
            sample_time: 1e-3,
            smc_paper: run(4.0, 0.1),
            hosmc_paper: run(1.0, 0.2),
            smc_tuned: run(2.0, 0.3),
            hosmc_tuned: run(3.0, 0.4),
        };
        assert_eq!(
            sampling_table(&[row]).to_csv(),
            "sample_time_s,ci_smc_paper,ci_hosmc_paper,ci_ratio_paper,ci_smc_tuned,ci_hosmc_tuned,ci_ratio_tuned,rci_smc_paper,rci_hosmc_paper,rci_smc_tuned,rci_hosmc_tuned\n\
             0.001,4.0,1.0,0.25,2.0,3.0,1.5,0.1,0.2,0.3,0.4\n"
        );
    }

    #[test]
    fn sampling_study_contains_the_independent_check() {
        // An independent check (issue 4) measured, at Ts = 1 ms with the paper's gains,
        // CI ≈ 1958 N/s for SMC and 44.3 N/s for HOSMC.
        let s = Scenario::paper();
        let rows = sampling_study(
            &s,
            &paper_spec(ControllerKind::Smc),
            &paper_spec(ControllerKind::Hosmc),
        )
        .unwrap();
        let r = rows.iter().find(|r| r.sample_time == 1e-3).unwrap();
        assert!((r.smc_paper.ci - 1958.0).abs() < 1.0, "{}", r.smc_paper.ci);
        assert!(
            (r.hosmc_paper.ci - 44.3).abs() < 0.1,
            "{}",
            r.hosmc_paper.ci
        );
        assert_eq!(r.smc_paper, r.smc_tuned);
        // the case at the scenario's own Ts equals a plain simulation
        let plain = simulate::run(&s, &paper_spec(ControllerKind::Hosmc)).unwrap();
        assert_eq!(r.hosmc_paper.ci, plain.indicators.ci);
    }
}
