//! The executor: owns the generation loop, counts generations and evaluations, records the
//! history, calls the observer and decides termination (argmin's design).
//!
//! ```text
//! generation 1:  sample N → evaluate → survive → record → observe
//! while no termination criterion holds:
//!     mate → evaluate offspring → survive(parents ∪ offspring) → record → observe
//! ```
//!
//! # Termination
//!
//! Checked after every generation, in this order; the first that holds is reported as the
//! [`TerminationReason`]: generations `≥ max_generations`; evaluations `≥ max_evaluations`
//! (so the last generation may overshoot by less than one generation's offspring, as
//! pymoo); elapsed wall time `≥ max_time`; **hypervolume stall**: with the per-generation
//! hypervolumes `h₁, h₂, …` and a window `w`, stop once more than `w` are known and
//! `max(h_{g−w+1..g}) ≤ (1 + tol) · max(h_{1..g−w})` — no relative gain above `tol` over the
//! last `w` generations; the observer asking to stop ([`Flow::Stop`]). A generation whose
//! mating yields no new candidate at all ends the run ([`TerminationReason::NoOffspring`]).
//!
//! # Per-generation hypervolume
//!
//! [`HypervolumeSetting::Normalized`] (the default): at the first generation with a feasible
//! member, the feasible non-dominated set's ideal `z*` and nadir `zⁿ` are frozen
//! ([`HvNormalization`], stored in checkpoints); every generation's feasible
//! non-dominated set is mapped to `f̃ = (f − z*)/(zⁿ − z*)` (a zero range divides by 1) and
//! its exact hypervolume taken with the reference point `(1.1, …, 1.1)`. The values are
//! therefore comparable across generations (not across runs).
//! [`HypervolumeSetting::Reference`] uses raw objectives and a given reference point;
//! [`HypervolumeSetting::Off`] skips it (the stall criterion then cannot be used).
//!
//! The exact hypervolume's cost grows steeply with the number of objectives `m` (about
//! 8 ms a generation in 6 objectives, 150 ms in 7, seconds beyond: see
//! [`crate::hypervolume`](mod@crate::hypervolume)), so the history holds the exact value for
//! `m ≤` [`HypervolumeSetting::EXACT_MAX_OBJECTIVES`] (6) and above that a Monte Carlo
//! estimate ([`crate::hypervolume_estimate`]) from
//! [`HypervolumeSetting::ESTIMATE_SAMPLES`] (20 000) points drawn with the fixed seed
//! [`HypervolumeSetting::ESTIMATE_SEED`] — a deterministic function of the front (the
//! run's generator is not touched, so the search is the same either way), with a relative
//! standard error of about 1 %: good for a convergence curve and a coarse stall criterion
//! (`tol ≳ 0.01`), not for comparing close fronts (use [`crate::hypervolume()`] on the result).
//!
//! # Determinism
//!
//! All random draws come from one [`crate::Rng`] (ChaCha8) seeded from the `u64` seed and
//! used only on the calling thread; the problem sees whole batches and must return results
//! by index. Elapsed time is measured and recorded but never influences the search except
//! through `max_time`. Hence equal seeds give bit-identical populations for any thread
//! count, and a run resumed from a checkpoint equals the uninterrupted run.

use crate::algorithm::{sample, Algorithm, Individual};
use crate::checkpoint::{Checkpoint, ProblemSignature, FORMAT};
use crate::hypervolume::{hypervolume, HypervolumeTerms};
use crate::problem::{validate, BesideJob, Evaluation, Problem};
use crate::rng::Rng;
use crate::MogaError;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// When to stop. At least one of generations, evaluations or time must be set.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Termination {
    /// Stop after this many generations (generation 1 = the initial population).
    pub max_generations: Option<u64>,
    /// Stop once this many candidates have been evaluated.
    pub max_evaluations: Option<u64>,
    /// Stop once this much wall time has elapsed (across resumptions).
    pub max_time: Option<Duration>,
    /// Stop when the hypervolume stalls (see the module docs).
    pub hv_stall: Option<HvStall>,
}

/// Hypervolume-stall criterion: relative gain `≤ tol` over `window` generations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HvStall {
    /// Number of generations `w ≥ 1`.
    pub window: usize,
    /// Relative tolerance `tol ≥ 0`.
    pub tol: f64,
}

impl Termination {
    /// Stop after `n` generations.
    pub fn generations(n: u64) -> Self {
        Termination {
            max_generations: Some(n),
            ..Default::default()
        }
    }
    /// Also stop after `n` evaluations.
    pub fn max_evaluations(mut self, n: u64) -> Self {
        self.max_evaluations = Some(n);
        self
    }
    /// Also stop after wall time `t`.
    pub fn max_time(mut self, t: Duration) -> Self {
        self.max_time = Some(t);
        self
    }
    /// Also stop when the hypervolume gains at most `tol` (relative) over `window` generations.
    pub fn hv_stall(mut self, window: usize, tol: f64) -> Self {
        self.hv_stall = Some(HvStall { window, tol });
        self
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TerminationReason {
    /// `max_generations` reached.
    MaxGenerations,
    /// `max_evaluations` reached.
    MaxEvaluations,
    /// `max_time` reached.
    MaxTime,
    /// The hypervolume stalled.
    HypervolumeStall,
    /// The observer returned [`Flow::Stop`].
    Observer,
    /// Mating produced no candidate that is not already in the population (every child
    /// was a duplicate, 100 rounds in a row: the search space is exhausted, e.g. all
    /// bounds fixed). The last generation is the final one.
    NoOffspring,
}

impl std::fmt::Display for TerminationReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TerminationReason::MaxGenerations => "maximum generations reached",
            TerminationReason::MaxEvaluations => "maximum evaluations reached",
            TerminationReason::MaxTime => "maximum time reached",
            TerminationReason::HypervolumeStall => "hypervolume stalled",
            TerminationReason::Observer => "stopped by observer",
            TerminationReason::NoOffspring => "no new offspring could be produced",
        })
    }
}

/// How the per-generation hypervolume is computed (module docs).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum HypervolumeSetting {
    /// Not computed (`None` in the history).
    Off,
    /// Normalised by the first feasible front, reference point 1.1 (the default).
    #[default]
    Normalized,
    /// Raw objectives with this reference point.
    Reference(#[serde(with = "crate::exact::vec")] Vec<f64>),
}

impl HypervolumeSetting {
    /// The per-generation hypervolume is exact up to this many objectives, a Monte Carlo
    /// estimate above (module docs).
    pub const EXACT_MAX_OBJECTIVES: usize = 6;
    /// Sample size of the per-generation estimate.
    pub const ESTIMATE_SAMPLES: usize = 20_000;
    /// Seed of the per-generation estimate's sample (the same every generation).
    pub const ESTIMATE_SEED: u64 = 1;

    /// Whether the per-generation hypervolume of a problem with `n_obj` objectives is exact
    /// (else estimated; module docs).
    pub fn is_exact_for(n_obj: usize) -> bool {
        n_obj <= Self::EXACT_MAX_OBJECTIVES
    }
}

/// The per-generation hypervolume of `pts` for reference `r`: exact or estimated by the
/// number of objectives (module docs).
fn generation_hypervolume(pts: &[Vec<f64>], r: &[f64]) -> f64 {
    if HypervolumeSetting::is_exact_for(r.len()) {
        hypervolume(pts, r)
    } else {
        crate::hypervolume::hypervolume_estimate(
            pts,
            r,
            HypervolumeSetting::ESTIMATE_SAMPLES,
            HypervolumeSetting::ESTIMATE_SEED,
        )
    }
}

/// The frozen normalisation of [`HypervolumeSetting::Normalized`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HvNormalization {
    /// Ideal point `z*` of the first feasible non-dominated set.
    #[serde(with = "crate::exact::vec")]
    pub ideal: Vec<f64>,
    /// Nadir point `zⁿ` of the same set.
    #[serde(with = "crate::exact::vec")]
    pub nadir: Vec<f64>,
}

impl HvNormalization {
    /// The reference point in normalised coordinates (1.1 in each).
    pub const REFERENCE: f64 = 1.1;

    /// Ideal and nadir of a non-empty set of objective vectors.
    pub fn from_front(front: &[&[f64]]) -> Self {
        let m = front[0].len();
        let mut ideal = vec![f64::INFINITY; m];
        let mut nadir = vec![f64::NEG_INFINITY; m];
        for f in front {
            for j in 0..m {
                ideal[j] = ideal[j].min(f[j]);
                nadir[j] = nadir[j].max(f[j]);
            }
        }
        HvNormalization { ideal, nadir }
    }

    /// `f` in normalised coordinates (a zero range divides by 1).
    pub fn normalize(&self, f: &[f64]) -> Vec<f64> {
        f.iter()
            .zip(self.ideal.iter().zip(&self.nadir))
            .map(|(v, (lo, hi))| {
                let r = hi - lo;
                (v - lo) / if r > 0.0 { r } else { 1.0 }
            })
            .collect()
    }

    /// Exact hypervolume of `front` in normalised coordinates with reference point 1.1.
    pub fn hypervolume(&self, front: &[&[f64]]) -> f64 {
        let pts: Vec<Vec<f64>> = front.iter().map(|f| self.normalize(f)).collect();
        hypervolume(&pts, &vec![Self::REFERENCE; self.ideal.len()])
    }
}

/// One row of the run's history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// Generation number (1 = the initial population).
    pub generation: u64,
    /// Evaluations so far.
    pub evaluations: u64,
    /// Size of the feasible non-dominated set of the population.
    pub front_size: usize,
    /// Number of feasible members of the population.
    pub n_feasible: usize,
    /// Hypervolume of the feasible non-dominated set (module docs), if computed: exact up
    /// to [`HypervolumeSetting::EXACT_MAX_OBJECTIVES`] objectives, estimated above.
    pub hypervolume: Option<f64>,
    /// Wall time since the start of the run (across resumptions), s.
    pub elapsed_s: f64,
    /// Wall time spent in [`Problem::evaluate`] in this generation, s.
    pub evaluation_s: f64,
}

impl GenerationRecord {
    /// Column names of [`Self::csv_row`]:
    /// `generation,evaluations,front_size,n_feasible,hypervolume,elapsed_s,evaluation_s`.
    pub const CSV_HEADER: &'static str =
        "generation,evaluations,front_size,n_feasible,hypervolume,elapsed_s,evaluation_s";

    /// The record as one CSV line (no newline); a missing hypervolume is an empty field,
    /// floats in Rust's shortest round-trip form.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{},{}",
            self.generation,
            self.evaluations,
            self.front_size,
            self.n_feasible,
            self.hypervolume.map(|h| h.to_string()).unwrap_or_default(),
            self.elapsed_s,
            self.evaluation_s
        )
    }
}

/// Whether the run should go on, as answered by an [`Observer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop after this generation ([`TerminationReason::Observer`]).
    Stop,
}

/// Watches the run after every generation: progress bars, history files, checkpoints.
/// Every method has a no-op default, and `()` is the "no observer" value.
pub trait Observer {
    /// Called after each generation (including the first) with a view of the state.
    fn on_generation(&mut self, _view: &GenerationView<'_>) -> Flow {
        Flow::Continue
    }
    /// Called once when the run ends (for any reason), with the final state: the one
    /// [`RunResult::checkpoint`] holds (with a deferred hypervolume filled in).
    fn on_finish(&mut self, _state: &Checkpoint) {}
}

impl Observer for () {}

/// Forward to the referenced observer.
impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_generation(&mut self, view: &GenerationView<'_>) -> Flow {
        (**self).on_generation(view)
    }
    fn on_finish(&mut self, state: &Checkpoint) {
        (**self).on_finish(state)
    }
}

/// Two observers, both called in order; stops if either asks to.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_generation(&mut self, view: &GenerationView<'_>) -> Flow {
        let a = self.0.on_generation(view);
        let b = self.1.on_generation(view);
        if a == Flow::Stop || b == Flow::Stop {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
    fn on_finish(&mut self, state: &Checkpoint) {
        self.0.on_finish(state);
        self.1.on_finish(state);
    }
}

/// What an observer sees after a generation.
pub struct GenerationView<'a> {
    state: &'a Checkpoint,
    front: &'a [usize],
    record: &'a GenerationRecord,
}

impl<'a> GenerationView<'a> {
    /// Generation number (1 = initial population).
    pub fn generation(&self) -> u64 {
        self.state.generation
    }
    /// Evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.state.evaluations
    }
    /// The current population.
    pub fn population(&self) -> &'a [Individual] {
        &self.state.population
    }
    /// Indices into [`Self::population`] of the feasible non-dominated members.
    pub fn front_indices(&self) -> &'a [usize] {
        self.front
    }
    /// The feasible non-dominated members.
    pub fn front(&self) -> impl Iterator<Item = &'a Individual> + 'a {
        let pop = &self.state.population;
        self.front.iter().map(move |&i| &pop[i])
    }
    /// This generation's history row (hypervolume, elapsed, …).
    pub fn record(&self) -> &'a GenerationRecord {
        self.record
    }
    /// Hypervolume of the front, if computed.
    pub fn hypervolume(&self) -> Option<f64> {
        self.record.hypervolume
    }
    /// Wall time since the start of the run (across resumptions).
    pub fn elapsed(&self) -> Duration {
        seconds(self.record.elapsed_s)
    }
    /// The whole history so far (this generation last).
    pub fn history(&self) -> &'a [GenerationRecord] {
        &self.state.history
    }
    /// A checkpoint of the state after this generation (a copy; cheap for small
    /// populations). Save it with [`Checkpoint::save`].
    pub fn checkpoint(&self) -> Checkpoint {
        self.state.clone()
    }
    /// The state itself, borrowed (e.g. to save without copying).
    pub fn state(&self) -> &'a Checkpoint {
        self.state
    }
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The feasible non-dominated members of the final population, in population order
    /// (empty if no member is feasible: see [`Self::population`], sorted by violation).
    pub pareto: Vec<Individual>,
    /// The final population.
    pub population: Vec<Individual>,
    /// Why the run ended.
    pub termination: TerminationReason,
    /// Generations run (1 = only the initial population).
    pub generations: u64,
    /// Candidates evaluated.
    pub evaluations: u64,
    /// One row per generation.
    pub history: Vec<GenerationRecord>,
    /// Wall time (across resumptions).
    pub elapsed: Duration,
    /// Wall time spent in [`Problem::evaluate`] (this session only).
    pub evaluation_time: Duration,
    /// The final state: pass to [`Executor::resume`] to continue with a larger budget.
    pub checkpoint: Checkpoint,
}

impl RunResult {
    /// Objective vectors of [`Self::pareto`].
    pub fn pareto_objectives(&self) -> Vec<Vec<f64>> {
        self.pareto.iter().map(|i| i.objectives.clone()).collect()
    }
    /// The compromise member (docs/model.md §6) of [`Self::pareto`] ([`crate::decision::compromise`]).
    pub fn compromise(&self) -> Option<&Individual> {
        crate::decision::compromise(&self.pareto_objectives()).map(|i| &self.pareto[i])
    }
}

/// Runs an [`Algorithm`] on a [`Problem`]; see the crate docs for an example.
pub struct Executor<'a> {
    problem: &'a dyn Problem,
    algorithm: Algorithm,
    seed: u64,
    termination: Termination,
    hypervolume: HypervolumeSetting,
    observer: Option<&'a mut dyn Observer>,
    start: Option<Checkpoint>,
    defer_hypervolume: bool,
}

impl<'a> Executor<'a> {
    /// A fresh run of `algorithm` on `problem` with seed 0, 100 generations, normalised
    /// hypervolume and no observer.
    pub fn new(problem: &'a dyn Problem, algorithm: impl Into<Algorithm>) -> Self {
        Executor {
            problem,
            algorithm: algorithm.into(),
            seed: 0,
            termination: Termination::generations(100),
            hypervolume: HypervolumeSetting::default(),
            observer: None,
            start: None,
            defer_hypervolume: false,
        }
    }

    /// Continue the run saved in `checkpoint` (algorithm, seed, hypervolume setting, RNG,
    /// population and history come from it). Fails if the problem's dimensions or bounds
    /// differ from the checkpoint's. Set the termination again (e.g. a larger
    /// `max_generations`).
    pub fn resume(problem: &'a dyn Problem, checkpoint: Checkpoint) -> Result<Self, MogaError> {
        if checkpoint.format != FORMAT {
            return Err(MogaError::CheckpointMismatch(format!(
                "format {} (this version reads {FORMAT})",
                checkpoint.format
            )));
        }
        let e = checkpoint.elapsed_s;
        if !(e.is_finite() && e >= 0.0 && Duration::try_from_secs_f64(e).is_ok()) {
            return Err(MogaError::CheckpointMismatch(format!(
                "elapsed time {e} s is not a duration"
            )));
        }
        let sig = ProblemSignature::of(problem);
        if sig != checkpoint.problem {
            return Err(MogaError::CheckpointMismatch(format!(
                "problem has {} variables, {} objectives, {} constraints and bounds {:?}; \
                 the checkpoint {}, {}, {} and {:?}",
                sig.n_var,
                sig.n_obj,
                sig.n_constr,
                sig.bounds,
                checkpoint.problem.n_var,
                checkpoint.problem.n_obj,
                checkpoint.problem.n_constr,
                checkpoint.problem.bounds
            )));
        }
        Ok(Executor {
            problem,
            algorithm: checkpoint.algorithm.clone(),
            seed: checkpoint.seed,
            termination: Termination::generations(100),
            hypervolume: checkpoint.hypervolume.clone(),
            observer: None,
            start: Some(checkpoint),
            defer_hypervolume: false,
        })
    }

    /// Seed of the ChaCha8 generator (ignored when resuming).
    pub fn seed(mut self, seed: u64) -> Self {
        if self.start.is_none() {
            self.seed = seed;
        }
        self
    }

    /// When to stop (default: 100 generations).
    pub fn termination(mut self, t: Termination) -> Self {
        self.termination = t;
        self
    }

    /// Per-generation hypervolume (ignored when resuming: the checkpoint's setting holds).
    pub fn hypervolume(mut self, h: HypervolumeSetting) -> Self {
        if self.start.is_none() {
            self.hypervolume = h;
        }
        self
    }

    /// Compute each generation's history hypervolume while the next generation is
    /// evaluated ([`Problem::evaluate_beside`]) instead of before the observer is called:
    /// observers then see it one generation late (`None` in the record they are handed,
    /// filled in before the next call), the run's result and final checkpoint have them
    /// all. Without effect when a hypervolume-stall criterion needs the values at once.
    pub fn defer_hypervolume(mut self, on: bool) -> Self {
        self.defer_hypervolume = on;
        self
    }

    /// Observe every generation.
    pub fn observer(mut self, o: &'a mut dyn Observer) -> Self {
        self.observer = Some(o);
        self
    }

    /// Run to termination.
    pub fn run(self) -> Result<RunResult, MogaError> {
        let Executor {
            problem,
            algorithm,
            seed,
            termination,
            hypervolume,
            observer,
            start,
            defer_hypervolume,
        } = self;
        validate(problem)?;
        let defer = defer_hypervolume && termination.hv_stall.is_none();
        let (n_obj, n_constr) = (problem.n_obj(), problem.n_constr());
        let prep = algorithm.prepare(n_obj)?;
        check_termination(&termination, &hypervolume, n_obj)?;
        let mut unit = ();
        let observer: &mut dyn Observer = match observer {
            Some(o) => o,
            None => &mut unit,
        };
        let bounds = problem.bounds().to_vec();
        let t0 = Instant::now();
        let mut eval_total = Duration::ZERO;
        let mut stop_requested = false;

        let (mut state, base) = match start {
            Some(mut cp) => {
                // a checkpoint saved by a deferring run may lack its last hypervolume
                if cp.history.last().is_some_and(|r| r.hypervolume.is_none()) {
                    let hv = history_hypervolume(&mut cp).map(|job| job.compute());
                    if let Some(last) = cp.history.last_mut() {
                        last.hypervolume = hv;
                    }
                }
                let base = cp.elapsed_s;
                (cp, base)
            }
            None => {
                let mut rng = Rng::seed_from_u64(seed);
                let xs = sample(&mut rng, &bounds, prep.pop_size);
                let te = Instant::now();
                let pop = evaluate(problem, xs, n_obj, n_constr, vec![])?;
                let dt = te.elapsed();
                eval_total += dt;
                let mut state = Checkpoint {
                    format: FORMAT,
                    algorithm: algorithm.clone(),
                    seed,
                    hypervolume: hypervolume.clone(),
                    problem: ProblemSignature::of(problem),
                    generation: 1,
                    evaluations: pop.len() as u64,
                    population: Vec::new(),
                    rng,
                    nsga3_normalization: None,
                    hv_normalization: None,
                    history: Vec::new(),
                    elapsed_s: 0.0,
                };
                state.population = algorithm.survive(
                    &prep,
                    &mut state.rng,
                    pop,
                    n_obj,
                    &mut state.nsga3_normalization,
                );
                stop_requested = after_generation(&mut state, observer, t0, 0.0, dt, defer);
                (state, 0.0)
            }
        };

        let reason = loop {
            let elapsed = seconds(base).saturating_add(t0.elapsed());
            if let Some(r) = should_stop(&termination, &state, elapsed, stop_requested) {
                break r;
            }
            let xs = algorithm.mate(&prep, &mut state.rng, &bounds, &state.population);
            if xs.is_empty() {
                break TerminationReason::NoOffspring;
            }
            let te = Instant::now();
            // the last generation's hypervolume, if deferred, beside these evaluations
            let job = if defer {
                pending_hypervolume(&mut state)
            } else {
                None
            };
            let (beside, hv) = match job.map(HvJob::split) {
                Some((jobs, value)) => (jobs, Some(value)),
                None => (vec![], None),
            };
            let off = evaluate(problem, xs, n_obj, n_constr, beside)?;
            if let (Some(hv), Some(last)) = (hv, state.history.last_mut()) {
                last.hypervolume = Some(hv());
            }
            let dt = te.elapsed();
            eval_total += dt;
            state.evaluations += off.len() as u64;
            let mut merged = std::mem::take(&mut state.population);
            merged.extend(off);
            state.population = algorithm.survive(
                &prep,
                &mut state.rng,
                merged,
                n_obj,
                &mut state.nsga3_normalization,
            );
            state.generation += 1;
            stop_requested = after_generation(&mut state, observer, t0, base, dt, defer);
        };
        if defer {
            if let Some(job) = pending_hypervolume(&mut state) {
                let hv = job.compute();
                if let Some(last) = state.history.last_mut() {
                    last.hypervolume = Some(hv);
                }
            }
        }
        state.elapsed_s = base + t0.elapsed().as_secs_f64();
        observer.on_finish(&state);
        let front = front_indices(&state.population);
        Ok(RunResult {
            pareto: front.iter().map(|&i| state.population[i].clone()).collect(),
            population: state.population.clone(),
            termination: reason,
            generations: state.generation,
            evaluations: state.evaluations,
            history: state.history.clone(),
            elapsed: seconds(state.elapsed_s),
            evaluation_time: eval_total,
            checkpoint: state,
        })
    }
}

/// `s` seconds as a duration, saturating (negative or NaN: zero; too large: `Duration::MAX`),
/// so that no stored time can panic.
fn seconds(s: f64) -> Duration {
    if s.is_nan() || s <= 0.0 {
        Duration::ZERO
    } else {
        Duration::try_from_secs_f64(s).unwrap_or(Duration::MAX)
    }
}

fn check_termination(
    t: &Termination,
    hv: &HypervolumeSetting,
    n_obj: usize,
) -> Result<(), MogaError> {
    let bad = |s: &str| Err(MogaError::InvalidConfig(s.to_string()));
    if t.max_generations.is_none() && t.max_evaluations.is_none() && t.max_time.is_none() {
        return bad("termination needs max_generations, max_evaluations or max_time");
    }
    if let Some(s) = t.hv_stall {
        if *hv == HypervolumeSetting::Off {
            return bad("the hypervolume-stall criterion needs the hypervolume (it is Off)");
        }
        if s.window == 0 || s.tol.is_nan() || s.tol < 0.0 {
            return bad("hypervolume stall needs window >= 1 and tol >= 0");
        }
    }
    if let HypervolumeSetting::Reference(r) = hv {
        if r.len() != n_obj || r.iter().any(|v| !v.is_finite()) {
            return bad("hypervolume reference point must have one finite entry per objective");
        }
    }
    Ok(())
}

fn should_stop(
    t: &Termination,
    s: &Checkpoint,
    elapsed: Duration,
    observer_stop: bool,
) -> Option<TerminationReason> {
    if t.max_generations.is_some_and(|g| s.generation >= g) {
        return Some(TerminationReason::MaxGenerations);
    }
    if t.max_evaluations.is_some_and(|e| s.evaluations >= e) {
        return Some(TerminationReason::MaxEvaluations);
    }
    if t.max_time.is_some_and(|m| elapsed >= m) {
        return Some(TerminationReason::MaxTime);
    }
    if let Some(HvStall { window, tol }) = t.hv_stall {
        let hv: Vec<f64> = s.history.iter().filter_map(|r| r.hypervolume).collect();
        if hv.len() > window {
            let (before, recent) = hv.split_at(hv.len() - window);
            let best_before = before.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let best_recent = recent.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if best_recent <= best_before + tol * best_before.abs() {
                return Some(TerminationReason::HypervolumeStall);
            }
        }
    }
    if observer_stop {
        return Some(TerminationReason::Observer);
    }
    None
}

/// Indices of the feasible members of rank 0.
fn front_indices(pop: &[Individual]) -> Vec<usize> {
    (0..pop.len())
        .filter(|&i| pop[i].is_feasible() && pop[i].rank == 0)
        .collect()
}

/// Record the generation, call the observer; returns whether it asked to stop.
fn after_generation(
    state: &mut Checkpoint,
    observer: &mut dyn Observer,
    t0: Instant,
    base: f64,
    dt: Duration,
    defer: bool,
) -> bool {
    let front = front_indices(&state.population);
    // a deferred hypervolume is filled in by `pending_hypervolume`'s job
    let hv = if defer {
        if let HypervolumeSetting::Normalized = state.hypervolume {
            normalization(state, &front);
        }
        None
    } else {
        history_hypervolume(state).map(|job| job.compute())
    };
    let elapsed = base + t0.elapsed().as_secs_f64();
    state.elapsed_s = elapsed;
    state.history.push(GenerationRecord {
        generation: state.generation,
        evaluations: state.evaluations,
        front_size: front.len(),
        n_feasible: state.population.iter().filter(|i| i.is_feasible()).count(),
        hypervolume: hv,
        elapsed_s: elapsed,
        evaluation_s: dt.as_secs_f64(),
    });
    let history_len = state.history.len();
    let record = state.history[history_len - 1].clone();
    let view = GenerationView {
        state,
        front: &front,
        record: &record,
    };
    observer.on_generation(&view) == Flow::Stop
}

/// Generation 1's normalisation, set once there is a feasible front.
fn normalization(state: &mut Checkpoint, front: &[usize]) {
    if state.hv_normalization.is_none() && !front.is_empty() {
        let objs: Vec<&[f64]> = front
            .iter()
            .map(|&i| state.population[i].objectives.as_slice())
            .collect();
        state.hv_normalization = Some(HvNormalization::from_front(&objs));
    }
}

/// The history hypervolume of the current population, to be computed: the points and
/// the reference point, in the coordinates of the setting.
struct HvJob {
    pts: Vec<Vec<f64>>,
    reference: Vec<f64>,
}

impl HvJob {
    /// At most this many beside jobs per hypervolume ([`HvJob::split`]).
    const PARTS: usize = 8;

    fn compute(&self) -> f64 {
        generation_hypervolume(&self.pts, &self.reference)
    }

    /// The computation as beside jobs ([`Problem::evaluate_beside`]) and what gives the
    /// value once they ran: the exact hypervolume as up to [`Self::PARTS`] interleaved
    /// slices of its terms ([`HypervolumeTerms`], the same bits as [`Self::compute`] for
    /// any number of parts), an estimate as one job. The terms' set-up (the filter of
    /// dominated points, the sort) is left to the first part that runs, so that it too
    /// runs beside the simulations instead of before them; a part that starts while
    /// another sets the terms up waits for it. A job the problem did not run is run by
    /// the result.
    fn split(self) -> (Vec<BesideJob>, impl FnOnce() -> f64) {
        type Slots = Arc<Mutex<Vec<Option<Vec<f64>>>>>;
        let exact = HypervolumeSetting::is_exact_for(self.reference.len());
        // at most one term per point, so never more parts than points
        let parts = if exact {
            self.pts.len().clamp(1, Self::PARTS)
        } else {
            1
        };
        let terms: Arc<OnceLock<HypervolumeTerms>> = Arc::new(OnceLock::new());
        let slots: Slots = Arc::new(Mutex::new(vec![None; parts]));
        let job = Arc::new(self);
        let part = {
            let (terms, job) = (terms.clone(), job.clone());
            move |j: usize| {
                if exact {
                    terms
                        .get_or_init(|| HypervolumeTerms::new(&job.pts, &job.reference))
                        .strided(j, parts)
                } else {
                    vec![job.compute()]
                }
            }
        };
        let jobs = (0..parts)
            .map(|j| {
                let (part, slots) = (part.clone(), slots.clone());
                Box::new(move || {
                    let v = part(j);
                    slots.lock().unwrap_or_else(|e| e.into_inner())[j] = Some(v);
                }) as BesideJob
            })
            .collect();
        let value = move || {
            let mut done = slots.lock().unwrap_or_else(|e| e.into_inner());
            let parts: Vec<Vec<f64>> = (0..parts)
                .map(|j| done[j].take().unwrap_or_else(|| part(j)))
                .collect();
            match terms.get() {
                Some(t) => t.total(&parts),
                None => parts[0][0],
            }
        };
        (jobs, value)
    }
}

/// The job for the current population's history hypervolume (`None`: not computed —
/// the setting is off, or no feasible member has set the normalisation yet).
fn history_hypervolume(state: &mut Checkpoint) -> Option<HvJob> {
    let front = front_indices(&state.population);
    let objectives = |state: &Checkpoint| -> Vec<Vec<f64>> {
        front
            .iter()
            .map(|&i| state.population[i].objectives.clone())
            .collect()
    };
    match &state.hypervolume {
        HypervolumeSetting::Off => None,
        HypervolumeSetting::Reference(r) => Some(HvJob {
            pts: objectives(state),
            reference: r.clone(),
        }),
        HypervolumeSetting::Normalized => {
            normalization(state, &front);
            let n = state.hv_normalization.as_ref()?;
            Some(HvJob {
                pts: objectives(state).iter().map(|f| n.normalize(f)).collect(),
                reference: vec![HvNormalization::REFERENCE; n.ideal.len()],
            })
        }
    }
}

/// The deferred job of the last generation, if its record still lacks the value.
fn pending_hypervolume(state: &mut Checkpoint) -> Option<HvJob> {
    if state.history.last()?.hypervolume.is_some() {
        return None;
    }
    history_hypervolume(state)
}

/// Evaluate a batch and wrap it into individuals.
fn evaluate(
    problem: &dyn Problem,
    xs: Vec<Vec<f64>>,
    n_obj: usize,
    n_constr: usize,
    beside: Vec<BesideJob>,
) -> Result<Vec<Individual>, MogaError> {
    let mut out = vec![Evaluation::unset(n_obj, n_constr); xs.len()];
    problem.evaluate_beside(&xs, &mut out, beside);
    xs.into_iter()
        .zip(out)
        .enumerate()
        .map(|(index, (x, e))| {
            if e.objectives.len() != n_obj || e.constraints.len() != n_constr {
                return Err(MogaError::EvaluationShape {
                    index,
                    got_obj: e.objectives.len(),
                    got_constr: e.constraints.len(),
                    n_obj,
                    n_constr,
                });
            }
            let violation = e.violation();
            Ok(Individual {
                x,
                objectives: e.objectives,
                constraints: e.constraints,
                violation,
                rank: 0,
                crowding: 0.0,
            })
        })
        .collect()
}
