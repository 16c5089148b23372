//! `ridelab robustness`: every controller on the same population of plants
//! (docs/model.md §11).
//!
//! Sample `i` is one plant: the parameters of `[uncertainty]` drawn from generator stream
//! `i + 1` of `[uncertainty] seed` ([`ridelab_stats::draw_sample`]), in the canonical order
//! of [`ParamKey::ALL`], replacing the scenario's values ([`Scenario::with_parameter`]:
//! the controller keeps its gains and its nominal model). The draws of sample `i` depend
//! only on the seed and `i`, so any range of samples can be computed on its own (shards)
//! and gives exactly those rows of the full run. Every controller runs on the same plants
//! (common random numbers), so the differences between controllers are paired.
//!
//! Files:
//! - `samples.csv`: one row per (sample, controller), sample-major: `controller`,
//!   `sample`, the drawn values under their `table.key` names, every numeric
//!   indicator under its `indicators.json` name (empty when the run diverged), `diverged`.
//! - `summary.json`: per controller and indicator the mean, sample standard deviation,
//!   min, p5, p50, p95 (Hyndman & Fan type 7), max and the count of diverged runs; per pair
//!   of controllers and indicator the mean paired difference `a − b` with its 95 %
//!   percentile-bootstrap interval (2000 resamples, the seed's bootstrap stream; the
//!   Student-t interval beside it as a check) and how many samples each is the better
//!   (smaller) on; the worst sample of each controller by `rci` and by `aw_rms`.
//! - `robustness.svg`: the distribution of the headline indicators per controller (box:
//!   p5–p95, line: p50, whiskers: min–max).
//!
//! The half car (docs/model.md §14) draws its own `[vehicle]` keys and records its own
//! indicators (those of `indicators.json` for the half car).
//! - with `--write-scenario I`: `sample-I.toml`, sample `I` as a scenario (with the first
//!   controller) that `ridelab simulate` replays bit for bit.

use std::io::Write;
use std::ops::Range;

use ridelab_sim::Indicators;
use ridelab_stats::{paired_difference, BootstrapOptions, Summary};
use serde::Serialize;

use crate::frequency::spec_for;
use crate::half_car::{self, HalfCarError, HalfCarIndicators};
use crate::output::{finite, Entries};
use crate::progress::{self, Counter};
use crate::scenario::{ControllerKind, ControllerSpec, Distribution, Domain, InputError, ParamKey};
use crate::table::{Column, Table};
use crate::tune::Evaluated;
use crate::units::{self, Units};
use crate::{simulate, Scenario};

/// The samples whose plants run side by side in one bank's lanes (a quarter car's
/// fitness-only loop on plants of their own: [`Study::run`]).
pub const BATCH: usize = 8;

/// The indicators drawn in `robustness.svg`.
pub const HEADLINE: [&str; 6] = ["rci", "aw_rms", "rhi", "cei", "ci", "max_suspension_travel"];

/// One plant and the indicators of every controller on it.
#[derive(Clone, Debug)]
pub struct SampleResult {
    /// Sample index `i`.
    pub index: usize,
    /// The drawn values, in the order of [`Study::keys`].
    pub values: Vec<f64>,
    /// Per controller: its indicators, or `None` if its loop diverged.
    pub runs: Vec<Option<Evaluated>>,
}

/// A robustness study: the base scenario, the controllers and the drawn parameters.
pub struct Study {
    base: Scenario,
    specs: Vec<ControllerSpec>,
    keys: Vec<ParamKey>,
    dists: Vec<ridelab_stats::Distribution>,
    seed: u64,
    /// Whether every sample has the base scenario's road, disturbance and sampling (a
    /// quarter car whose drawn parameters are all its vehicle's or actuator's).
    shared_inputs: bool,
    /// Their plan, which every sample shares, made when the first sample is run (`None`:
    /// not shared, or a run too long to precompute).
    plan: std::sync::OnceLock<Option<ridelab_sim::ExcitationPlan>>,
}

impl Study {
    /// The study of `kinds` (each with the scenario's gains if it is the scenario's kind,
    /// else its defaults) on `scenario`'s `[uncertainty]`, with `seed` instead of
    /// `[uncertainty] seed` when given.
    pub fn new(
        scenario: &Scenario,
        kinds: &[ControllerKind],
        seed: Option<u64>,
    ) -> Result<Self, InputError> {
        let u = scenario.uncertainty();
        let mut keys = Vec::new();
        let mut dists = Vec::new();
        for (k, d) in u.parameters() {
            let bad = |e: ridelab_stats::StatsError| {
                InputError(format!(
                    "{}: [uncertainty.{}] {}: {e}",
                    scenario.file_name(),
                    k.parts().0,
                    k.parts().1
                ))
            };
            let dist = match (*d, k.domain()) {
                (Distribution::Uniform { low, high }, _) => {
                    ridelab_stats::Distribution::uniform(low, high)
                }
                (Distribution::Normal { mean, std }, Domain::Any) => {
                    ridelab_stats::Distribution::normal_any_sign(mean, std)
                }
                (Distribution::Normal { mean, std }, _) => {
                    ridelab_stats::Distribution::normal(mean, std)
                }
            }
            .map_err(bad)?;
            keys.push(*k);
            dists.push(dist);
        }
        let specs: Vec<ControllerSpec> = kinds.iter().map(|&k| spec_for(scenario, k)).collect();
        for s in &specs {
            scenario.check_controller(s)?;
        }
        let shared_inputs = scenario.half_car().is_none()
            && keys
                .iter()
                .all(|k| k.parts().0 == "vehicle" || k.parts().0 == "actuator");
        Ok(Self {
            base: scenario.clone(),
            specs,
            keys,
            dists,
            seed: seed.unwrap_or(u.seed()),
            shared_inputs,
            plan: std::sync::OnceLock::new(),
        })
    }

    /// The drawn parameters.
    pub fn keys(&self) -> &[ParamKey] {
        &self.keys
    }

    /// The controllers.
    pub fn specs(&self) -> &[ControllerSpec] {
        &self.specs
    }

    /// The seed of the draws.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The indicators recorded per run: the quarter car's or the half car's.
    pub fn indicator_names(&self) -> &'static [&'static str] {
        match self.base.half_car() {
            Some(_) => &HalfCarIndicators::NAMES,
            None => &Indicators::NAMES,
        }
    }

    /// The drawn values of sample `i`.
    pub fn draw(&self, i: usize) -> Result<Vec<f64>, InputError> {
        ridelab_stats::draw_sample(self.seed, i as u64, &self.dists).map_err(|e| {
            InputError(format!(
                "{}: [uncertainty] sample {i}: {e}",
                self.base.file_name()
            ))
        })
    }

    /// Sample `i` as a scenario with controller `spec` (which keeps its gains and its
    /// nominal model: the undrawn vehicle where `[controller.nominal]` is silent).
    pub fn sample_scenario(&self, i: usize, spec: &ControllerSpec) -> Result<Scenario, InputError> {
        self.scenario_with(&self.draw(i)?, spec)
    }

    fn scenario_with(&self, values: &[f64], spec: &ControllerSpec) -> Result<Scenario, InputError> {
        let mut s = self.base.with_controller(*spec)?;
        for (k, v) in self.keys.iter().zip(values) {
            s = s.with_parameter(*k, *v)?;
        }
        Ok(s)
    }

    /// The plan of the inputs that every sample shares, if they do.
    fn plan(&self) -> Option<&ridelab_sim::ExcitationPlan> {
        self.plan
            .get_or_init(|| {
                self.shared_inputs
                    .then(|| self.base.excitation_plan())
                    .flatten()
            })
            .as_ref()
    }

    /// Run every controller on sample `i` (one simulator: the plant is the same).
    pub fn run_sample(&self, i: usize) -> anyhow::Result<SampleResult> {
        let values = self.draw(i)?;
        if self.base.half_car().is_some() {
            return self.run_half_car_sample(i, values);
        }
        let sim = self
            .scenario_with(&values, &self.specs[0])?
            .simulator_planned(true, self.plan())?;
        let mut runs = Vec::with_capacity(self.specs.len());
        for spec in &self.specs {
            let s = self.scenario_with(&values, spec)?;
            let run = simulate::indicators_with(&s, &sim, spec);
            runs.push(match run {
                Ok(i) => Some(Evaluated::Quarter(i)),
                Err(e) if simulate::is_input_error(&e) => {
                    return Err(e.context(format!("sample {i}")))
                }
                Err(_) => None,
            });
        }
        Ok(SampleResult {
            index: i,
            values,
            runs,
        })
    }

    /// [`Self::run_sample`] on the half car: one discretised plant for every controller.
    fn run_half_car_sample(&self, i: usize, values: Vec<f64>) -> anyhow::Result<SampleResult> {
        let s = self.scenario_with(&values, &self.specs[0])?;
        let sim = half_car::prepare(&s, true)?;
        let mut runs = Vec::with_capacity(self.specs.len());
        for spec in &self.specs {
            runs.push(match sim.run(spec) {
                Ok(r) => Some(Evaluated::Half(r.indicators)),
                Err(HalfCarError::Diverged(_)) => None,
                Err(e) => {
                    return Err(
                        InputError(format!("{}: sample {i}: {e}", self.base.file_name())).into(),
                    )
                }
            });
        }
        Ok(SampleResult {
            index: i,
            values,
            runs,
        })
    }

    /// Samples `range` on `threads` threads, in index order: in batches of [`BATCH`]
    /// consecutive samples, whose plants a quarter car's fitness-only loop runs side by
    /// side, one per lane ([`simulate::packed_on_plants`]: each sample's result bit for
    /// bit that of [`Self::run_sample`]).
    pub fn run(
        &self,
        range: Range<usize>,
        threads: usize,
        counter: &Counter,
    ) -> anyhow::Result<Vec<SampleResult>> {
        let batch = |b: usize| {
            let lo = range.start + b * BATCH;
            lo..(lo + BATCH).min(range.end)
        };
        let batches = range.len().div_ceil(BATCH);
        let weight = |b: usize| batch(b).len();
        let mut out = Vec::with_capacity(range.len());
        for r in progress::parallel_map_weighted(batches, threads, (counter, weight), |b| {
            self.run_batch(batch(b))
        }) {
            out.extend(r?);
        }
        Ok(out)
    }

    /// Samples `range` (at most [`BATCH`]): a whole batch of a quarter car whose inputs
    /// every sample shares, each controller's laws in the lanes of one bank on the
    /// batch's plants; any other, and any lane that is not run so (its loop diverged,
    /// or it is not one the fitness-only loop covers), sample by sample.
    fn run_batch(&self, range: Range<usize>) -> anyhow::Result<Vec<SampleResult>> {
        if range.len() != BATCH || self.plan().is_none() {
            return range.map(|i| self.run_sample(i)).collect();
        }
        let values: Vec<Vec<f64>> = range
            .clone()
            .map(|i| self.draw(i))
            .collect::<Result<_, _>>()?;
        thread_local! {
            // the inputs of this thread's last batch, for the next one's
            static SPARES: std::cell::RefCell<ridelab_sim::Spares> = Default::default();
        }
        let plan = self.plan().expect("checked above");
        let mut sims = Vec::with_capacity(BATCH);
        SPARES.with_borrow_mut(|spares| {
            for v in &values {
                sims.push(
                    self.scenario_with(v, &self.specs[0])?
                        .simulator_reusing(true, plan, spares)?,
                );
            }
            Ok::<_, anyhow::Error>(())
        })?;
        let sim_refs: [&ridelab_sim::Simulator; BATCH] = core::array::from_fn(|l| &sims[l]);
        let mut runs: Vec<Vec<Option<Evaluated>>> = (0..BATCH)
            .map(|_| Vec::with_capacity(self.specs.len()))
            .collect();
        for spec in &self.specs {
            let scenarios = values
                .iter()
                .map(|v| self.scenario_with(v, spec))
                .collect::<Result<Vec<_>, _>>()?;
            let refs: [&Scenario; BATCH] = core::array::from_fn(|l| &scenarios[l]);
            let packed = if spec.check().is_ok() {
                simulate::packed_on_plants(&refs, &sim_refs, spec)
            } else {
                None
            };
            for (l, (i, s)) in range.clone().zip(&scenarios).enumerate() {
                let run = match packed.as_ref().and_then(|p| p[l]) {
                    Some(ind) => Ok(ind),
                    None => simulate::indicators_with(s, &sims[l], spec),
                };
                runs[l].push(match run {
                    Ok(ind) => Some(Evaluated::Quarter(ind)),
                    Err(e) if simulate::is_input_error(&e) => {
                        return Err(e.context(format!("sample {i}")))
                    }
                    Err(_) => None,
                });
            }
        }
        SPARES.with_borrow_mut(|spares| sims.into_iter().for_each(|s| s.recycle(spares)));
        Ok(values
            .into_iter()
            .zip(runs)
            .zip(range)
            .map(|((values, runs), index)| SampleResult {
                index,
                values,
                runs,
            })
            .collect())
    }

    /// [`Self::run`] handing the results to `sink` in index order, `chunk` samples at a
    /// time (the CLI: [`CHUNK`]), instead of keeping them: what a study of many plants
    /// keeps is what `sink` keeps (the CLI: the rows of `samples.csv` written as they
    /// come, and the [`Columns`] of the summary). The same results as [`Self::run`],
    /// whatever the threads and the chunks. The first error (of a sample, or of `sink`)
    /// stops the study.
    pub fn run_chunks(
        &self,
        range: Range<usize>,
        (threads, chunk): (usize, usize),
        counter: &Counter,
        mut sink: impl FnMut(&[SampleResult]) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let mut start = range.start;
        while start < range.end {
            let end = range.end.min(start.saturating_add(chunk.max(1)));
            sink(&self.run(start..end, threads, counter)?)?;
            start = end;
        }
        Ok(())
    }

    /// `samples.csv` of `results`.
    pub fn write_csv(&self, w: &mut dyn Write, results: &[SampleResult]) -> std::io::Result<()> {
        self.table(results).write_csv(w)
    }

    /// The rows of `samples.csv` for `results`, after the header when `header`: the
    /// file of [`Self::write_csv`] written in pieces (chunks of [`Self::run_chunks`]).
    pub fn write_csv_rows(
        &self,
        w: &mut dyn Write,
        results: &[SampleResult],
        header: bool,
    ) -> std::io::Result<()> {
        self.table(results).write_csv_rows(w, header)
    }

    /// `samples.csv` as a [`Table`]: one row per (sample, controller), sample-major.
    pub fn table(&self, results: &[SampleResult]) -> Table {
        let rows = || {
            results
                .iter()
                .flat_map(|r| self.specs.iter().zip(&r.runs).map(move |(s, i)| (r, s, i)))
        };
        let mut t = Table::new();
        t.push(
            "controller",
            Column::Text(
                rows()
                    .map(|(_, s, _)| s.kind().name().to_string())
                    .collect(),
            ),
        );
        t.push(
            "sample",
            Column::Count(rows().map(|(r, _, _)| r.index as u64).collect()),
        );
        for (k, key) in self.keys.iter().enumerate() {
            t.push(
                key.name(),
                Column::Real(rows().map(|(r, _, _)| r.values[k]).collect()),
            );
        }
        for name in self.indicator_names() {
            let column = if *name == "psi3" {
                Column::MaybeCount(
                    rows()
                        .map(|(_, _, i)| i.as_ref().map(Evaluated::psi3))
                        .collect(),
                )
            } else {
                // a value not computed (NaN) is a missing field, as a diverged run's
                Column::MaybeReal(
                    rows()
                        .map(|(_, _, i)| {
                            i.as_ref().and_then(|i| i.get(name)).filter(|v| !v.is_nan())
                        })
                        .collect(),
                )
            };
            t.push(*name, column);
        }
        t.push(
            "diverged",
            Column::Flag(rows().map(|(_, _, i)| i.is_none()).collect()),
        );
        t
    }

    /// `summary.json` of `results`.
    pub fn summary(&self, results: &[SampleResult]) -> anyhow::Result<RobustnessSummary> {
        self.summary_of(&Columns::of(self, results))
    }

    /// `summary.json` of the results held in `columns`, read an indicator at a time (the
    /// values of every controller for it: a spilled study's memory, [`Columns::spill_to`]).
    pub fn summary_of(&self, columns: &Columns) -> anyhow::Result<RobustnessSummary> {
        let names = self.indicator_names();
        let specs = self.specs.len();
        let options = BootstrapOptions {
            seed: self.seed,
            ..BootstrapOptions::default()
        };
        // per controller, per indicator; per pair (a < b in order), per indicator
        let mut indicators: Vec<Vec<(&'static str, IndicatorSummary)>> = vec![vec![]; specs];
        let mut worst = vec![
            Worst {
                rci: None,
                aw_rms: None
            };
            specs
        ];
        let mut differences: Vec<Vec<(&'static str, PairDifference)>> = vec![];
        for name in names {
            let cols = (0..specs)
                .map(|c| columns.column(c, name))
                .collect::<std::io::Result<Vec<_>>>()
                .map_err(|e| {
                    anyhow::anyhow!("robustness: cannot read back the spilled results: {e}")
                })?;
            for (c, col) in cols.iter().enumerate() {
                let s = Summary::of(col);
                indicators[c].push((name, IndicatorSummary::of(&s, columns.diverged(c))));
                let w = || {
                    col.iter()
                        .enumerate()
                        .filter(|p| p.1.is_finite())
                        .max_by(|a, b| a.1.total_cmp(b.1))
                        .map(|(j, &value)| WorstSample {
                            sample: columns.index(j),
                            value,
                        })
                };
                match *name {
                    "rci" => worst[c].rci = w(),
                    "aw_rms" => worst[c].aw_rms = w(),
                    _ => {}
                }
            }
            let mut pair = 0;
            for a in 0..specs {
                for b in a + 1..specs {
                    let v = match paired_difference(&cols[a], &cols[b], &options) {
                        Ok(d) => PairDifference::Found {
                            mean: finite(d.mean),
                            std: finite(d.std),
                            ci95_bootstrap: [finite(d.bootstrap.low), finite(d.bootstrap.high)],
                            ci95_t: [finite(d.t_interval.low), finite(d.t_interval.high)],
                            n: d.n,
                            excluded: d.excluded,
                            a_better: d.a_better,
                            b_better: d.b_better,
                            ties: d.ties,
                        },
                        Err(e) => PairDifference::Error {
                            error: e.to_string(),
                        },
                    };
                    if differences.len() == pair {
                        differences.push(vec![]);
                    }
                    differences[pair].push((name, v));
                    pair += 1;
                }
            }
        }
        let mut controllers = Entries::default();
        for (c, (spec, indicators)) in self.specs.iter().zip(indicators).enumerate() {
            controllers.0.push((
                spec.kind().name(),
                ControllerSummary {
                    gains: simulate::gains(spec),
                    diverged: columns.diverged(c),
                    indicators: Entries(indicators),
                    worst: worst[c],
                },
            ));
        }
        let mut pairs = Vec::new();
        let mut differences = differences.into_iter();
        for a in 0..specs {
            for b in a + 1..specs {
                pairs.push(PairSummary {
                    a: self.specs[a].kind().name(),
                    b: self.specs[b].kind().name(),
                    difference: "a - b (smaller is better for every indicator)",
                    indicators: Entries(differences.next().unwrap_or_default()),
                });
            }
        }
        // units: every indicator (per controller, per statistic, and per paired difference,
        // which has its indicator's unit), and each drawn parameter
        let mut units = Units::new();
        units.indicators("indicators.", self.indicator_names());
        units.extend(self.keys.iter().map(|k| {
            (
                format!("parameters.{}", k.name()),
                units::file_unit(k.unit()),
            )
        }));
        Ok(RobustnessSummary {
            units_note: "controllers.<kind>.indicators.<name>.{mean,std,min,p5,p50,p95,max} and pairs[].indicators.<name>.{mean,std,ci95_*} are in the unit of indicators.<name>; counts are plain numbers",
            units,
            samples: columns.len(),
            seed: self.seed,
            parameters: self
                .keys
                .iter()
                .zip(&self.dists)
                .map(|(k, d)| DrawnParameter {
                    name: k.name(),
                    unit: k.unit(),
                    distribution: DistributionDoc::of(d),
                })
                .collect(),
            quantiles: "Hyndman & Fan type 7 (linear between order statistics), over the runs that did not diverge",
            interval: "95 % percentile bootstrap of the mean paired difference, 2000 resamples; ci95_t is the Student-t interval, a check",
            controllers,
            pairs,
        })
    }
}

/// The samples a streamed study hands to its sink at a time ([`Study::run_chunks`]).
pub const CHUNK: usize = 1024;

/// The samples the CLI's [`Columns`] hold in memory before they spill to a file
/// ([`Columns::spill_to`]): 16 chunks, about 2.4 MB a controller of the quarter car's
/// 18 indicators.
pub const SPILL_AFTER: usize = 16 * CHUNK;

/// What `summary.json` and `robustness.svg` read of a study's results: per controller
/// and indicator the value of every sample (NaN: diverged, or not computed), 8 bytes a
/// value, and each sample's index — without the drawn values and the per-run records of
/// [`SampleResult`], so that a study of many plants keeps a fraction of its results
/// ([`Study::run_chunks`]). Held in memory, or, past a number of samples, in a file
/// ([`Self::spill_to`]): then the memory the study's results take does not grow with the
/// samples beyond one indicator's values of every controller while the summary reads
/// it. (The indices are kept as runs of consecutive ones: one run for a study's range.)
#[derive(Debug)]
pub struct Columns {
    names: &'static [&'static str],
    /// The samples' indices in order, as runs `(first, count)` of consecutive ones.
    indices: Vec<(usize, usize)>,
    /// Samples held.
    len: usize,
    /// `values[c][j][s]`: controller `c`, indicator `names[j]`, `s`-th sample held in
    /// memory.
    values: Vec<Vec<Vec<f64>>>,
    diverged: Vec<usize>,
    spill: Option<Spill>,
}

/// Where [`Columns`] spill: an unnamed file (removed by the system when closed, so that
/// none is left behind) that takes the samples in memory as a block once there are
/// `after` of them. A block of `m` samples is every controller's every indicator, `m`
/// values each, `(c, j)` major, little-endian.
#[derive(Debug)]
struct Spill {
    dir: std::path::PathBuf,
    after: usize,
    file: Option<std::fs::File>,
    /// Each block's offset in the file (bytes) and samples.
    blocks: Vec<(u64, usize)>,
    end: u64,
}

impl Columns {
    /// No samples yet, for the controllers and indicators of `study`.
    pub fn new(study: &Study) -> Self {
        let names = study.indicator_names();
        let controllers = study.specs().len();
        Self {
            names,
            indices: Vec::new(),
            len: 0,
            values: vec![vec![Vec::new(); names.len()]; controllers],
            diverged: vec![0; controllers],
            spill: None,
        }
    }

    /// The columns of `results`.
    pub fn of(study: &Study, results: &[SampleResult]) -> Self {
        let mut c = Self::new(study);
        c.extend(results)
            .expect("columns held in memory do not write");
        c
    }

    /// Keep the values in an unnamed file in `dir` whenever `after` samples (at least 1)
    /// are held in memory: the memory then stays at most `after` samples' values. The
    /// same columns, the same summary.
    pub fn spill_to(mut self, dir: &std::path::Path, after: usize) -> Self {
        self.spill = Some(Spill {
            dir: dir.to_path_buf(),
            after: after.max(1),
            file: None,
            blocks: Vec::new(),
            end: 0,
        });
        self
    }

    /// Add `results` (each with a run per controller of the study), in order. An error:
    /// the spill file could not be made or written.
    pub fn extend(&mut self, results: &[SampleResult]) -> std::io::Result<()> {
        for r in results {
            match self.indices.last_mut() {
                Some((first, count)) if first.checked_add(*count) == Some(r.index) => *count += 1,
                _ => self.indices.push((r.index, 1)),
            }
            self.len += 1;
            for (c, run) in r.runs.iter().enumerate() {
                self.diverged[c] += usize::from(run.is_none());
                for (j, name) in self.names.iter().enumerate() {
                    self.values[c][j].push(run.and_then(|i| i.get(name)).unwrap_or(f64::NAN));
                }
            }
        }
        let held = self
            .values
            .first()
            .and_then(|v| v.first())
            .map_or(0, Vec::len);
        match &mut self.spill {
            Some(spill) if held >= spill.after => spill.write(&mut self.values),
            _ => Ok(()),
        }
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The index of the `s`-th sample held (`s < len`).
    fn index(&self, mut s: usize) -> usize {
        for &(first, count) in &self.indices {
            if s < count {
                return first + s;
            }
            s -= count;
        }
        unreachable!("sample {s} beyond the columns")
    }

    /// Whether no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The values of indicator `name` of controller `c`, sample by sample (NaN if the run
    /// diverged or the value is not computed; empty for a name the study does not
    /// record); an error: the spill file could not be read.
    pub fn column(&self, c: usize, name: &str) -> std::io::Result<std::borrow::Cow<'_, [f64]>> {
        let Some(j) = self.names.iter().position(|n| *n == name) else {
            return Ok(std::borrow::Cow::Borrowed(&[]));
        };
        let held = &self.values[c][j];
        let spilled = match &self.spill {
            Some(s) if !s.blocks.is_empty() => s,
            _ => return Ok(std::borrow::Cow::Borrowed(held)),
        };
        let mut out = Vec::with_capacity(self.len());
        spilled.read(c * self.names.len() + j, &mut out)?;
        out.extend_from_slice(held);
        Ok(std::borrow::Cow::Owned(out))
    }

    /// The runs of controller `c` that diverged.
    pub fn diverged(&self, c: usize) -> usize {
        self.diverged[c]
    }
}

impl Spill {
    /// Move the values in memory to the end of the file, as one block.
    fn write(&mut self, values: &mut [Vec<Vec<f64>>]) -> std::io::Result<()> {
        use std::io::{Seek, SeekFrom};
        let m = values.first().and_then(|v| v.first()).map_or(0, Vec::len);
        if m == 0 {
            return Ok(());
        }
        let file = match &mut self.file {
            Some(f) => f,
            None => self.file.insert(tempfile::tempfile_in(&self.dir)?),
        };
        file.seek(SeekFrom::Start(self.end))?;
        let mut w = std::io::BufWriter::new(&mut *file);
        for column in values.iter_mut().flatten() {
            for v in column.iter() {
                w.write_all(&v.to_le_bytes())?;
            }
            column.clear();
        }
        w.flush()?;
        self.blocks.push((self.end, m));
        self.end += (m * values.iter().map(Vec::len).sum::<usize>() * 8) as u64;
        Ok(())
    }

    /// Column `k` (`c·J + j`) of every block, in order, onto `out`.
    fn read(&self, k: usize, out: &mut Vec<f64>) -> std::io::Result<()> {
        use std::io::{Read, Seek, SeekFrom};
        let Some(file) = &self.file else {
            return Ok(());
        };
        let mut bytes = Vec::new();
        for &(offset, m) in &self.blocks {
            bytes.resize(m * 8, 0);
            // (through `&File`: the cursor moves, and `write` seeks to the end first)
            let mut f = file;
            f.seek(SeekFrom::Start(offset + (k * m * 8) as u64))?;
            f.read_exact(&mut bytes)?;
            out.extend(
                bytes
                    .chunks_exact(8)
                    .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))),
            );
        }
        Ok(())
    }
}

/// `summary.json` of a robustness study (see the module docs); a statistic that is not a
/// number (no run, or only diverged ones) is `None`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessSummary {
    /// How the statistics take their indicator's unit.
    pub units_note: &'static str,
    /// The unit of every indicator and drawn parameter.
    pub units: Units,
    /// Plants drawn.
    pub samples: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// The drawn parameters.
    pub parameters: Vec<DrawnParameter>,
    /// How the quantiles are computed.
    pub quantiles: &'static str,
    /// How the intervals are computed.
    pub interval: &'static str,
    /// Per controller (kind → its summary), in the study's order.
    pub controllers: Entries<&'static str, ControllerSummary>,
    /// Per pair of controllers `a` before `b` in the study's order.
    pub pairs: Vec<PairSummary>,
}

/// A parameter drawn from `[uncertainty]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DrawnParameter {
    /// Its `table.key` name.
    pub name: String,
    /// Its unit.
    pub unit: &'static str,
    /// Its distribution, as `[uncertainty]` spells it.
    pub distribution: DistributionDoc,
}

/// A distribution as `[uncertainty]` spells it: `{"uniform": [low, high]}` or
/// `{"normal": [mean, std]}` (truncated to positive values or not by the parameter,
/// docs/model.md §11), in the parameter's unit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DistributionDoc {
    /// `[low, high]`.
    Uniform([f64; 2]),
    /// `[mean, std]`.
    Normal([f64; 2]),
}

impl DistributionDoc {
    /// The spelling of `d`.
    pub fn of(d: &ridelab_stats::Distribution) -> Self {
        use ridelab_stats::Distribution as D;
        match *d {
            D::Uniform { low, high } => Self::Uniform([low, high]),
            D::Normal { mean, std } | D::NormalAnySign { mean, std } => Self::Normal([mean, std]),
        }
    }
}

/// One controller over every plant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Its gains.
    pub gains: simulate::Gains,
    /// Runs that diverged.
    pub diverged: usize,
    /// Per indicator its statistics.
    pub indicators: Entries<&'static str, IndicatorSummary>,
    /// The worst plants.
    pub worst: Worst,
}

/// The spread of one indicator over the runs that did not diverge (in its unit; `None`
/// where not a number): the figures `summary.json` and `compare`'s `results.json` give.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation.
    pub std: Option<f64>,
    /// Minimum.
    pub min: Option<f64>,
    /// 5th percentile.
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Maximum.
    pub max: Option<f64>,
}

impl Spread {
    /// The spread of the summary `s`.
    pub fn of(s: &Summary) -> Self {
        Self {
            mean: finite(s.mean),
            std: finite(s.std),
            min: finite(s.min),
            p5: finite(s.p5),
            p50: finite(s.p50),
            p95: finite(s.p95),
            max: finite(s.max),
        }
    }
}

/// The statistics of one indicator over the runs that did not diverge (in its unit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IndicatorSummary {
    /// Finite values.
    pub count: usize,
    /// Their spread.
    #[serde(flatten)]
    pub spread: Spread,
    /// Runs that diverged.
    pub diverged: usize,
}

impl IndicatorSummary {
    fn of(s: &Summary, diverged: usize) -> Self {
        Self {
            count: s.count,
            spread: Spread::of(s),
            diverged,
        }
    }
}

/// The worst plant of a controller by `rci` and by `aw_rms` (`None`: no finite value).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// By `rci`.
    pub rci: Option<WorstSample>,
    /// By `aw_rms`.
    pub aw_rms: Option<WorstSample>,
}

/// A sample and its value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorstSample {
    /// Sample index `i`.
    pub sample: usize,
    /// The indicator's value.
    pub value: f64,
}

/// Two controllers compared on the same plants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairSummary {
    /// The first.
    pub a: &'static str,
    /// The second.
    pub b: &'static str,
    /// What the differences are.
    pub difference: &'static str,
    /// Per indicator the paired difference.
    pub indicators: Entries<&'static str, PairDifference>,
}

/// The paired difference `a − b` of one indicator ([`paired_difference`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PairDifference {
    /// Its statistics.
    Found {
        /// Mean difference.
        mean: Option<f64>,
        /// Its sample standard deviation.
        std: Option<f64>,
        /// 95 % percentile-bootstrap interval of the mean.
        ci95_bootstrap: [Option<f64>; 2],
        /// 95 % Student-t interval of the mean.
        ci95_t: [Option<f64>; 2],
        /// Pairs used.
        n: usize,
        /// Pairs left out (a diverged run).
        excluded: usize,
        /// Pairs where `a` is the smaller.
        a_better: usize,
        /// Pairs where `b` is.
        b_better: usize,
        /// Equal pairs.
        ties: usize,
    },
    /// Why there is none.
    Error {
        /// The reason.
        error: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Counter;

    const SCENARIO: &str = r#"
[simulation]
duration = 0.3

[uncertainty]
seed = 5

[uncertainty.vehicle]
sprung_mass = { uniform = [2.0, 3.0] }
tire_stiffness = { normal = [2500.0, 100.0] }
"#;

    /// Samples run in batches, their plants side by side in one bank's lanes, give each
    /// sample bit for bit what it gives alone (`run_sample`): on the ideal loop and the
    /// Quanser rig's (lag, delay, encoders, the comfort filter), with every packed kind
    /// and the passive car, whole batches and a partial one; and a study that draws the
    /// disturbance (no shared inputs) the same.
    #[test]
    fn batches_give_each_samples_own_result() {
        let rig = "[actuator]\nkind = \"first_order\"\ntime_constant = 0.005\n\
                   force_limit = 39.0\ndelay_samples = 1\n\
                   [sensors]\nquantization = [0.00094, 0.0, 0.00094, 0.0]\n\
                   velocity = \"difference\"\n";
        let drawn = "[uncertainty.disturbance]\namplitude = { uniform = [0.5, 1.5] }\n";
        let kinds = [
            ControllerKind::Hosmc,
            ControllerKind::Smc,
            ControllerKind::Skyhook,
            ControllerKind::Lqr,
            ControllerKind::Passive,
        ];
        for (what, extra) in [("ideal", ""), ("rig", rig), ("drawn disturbance", drawn)] {
            let text = format!("{SCENARIO}{extra}");
            let s = Scenario::parse_with(&text, "u.toml", None, &[]).unwrap();
            let study = Study::new(&s, &kinds, None).unwrap();
            assert_eq!(
                study.plan().is_some(),
                what != "drawn disturbance",
                "{what}"
            );
            let n = 2 * BATCH + 3;
            let got = study.run(0..n, 2, &Counter::new(&(), "", n)).unwrap();
            assert_eq!(got.len(), n);
            for (i, g) in got.iter().enumerate() {
                let want = study.run_sample(i).unwrap();
                assert_eq!(g.index, i);
                assert_eq!(format!("{g:?}"), format!("{want:?}"), "{what}: sample {i}");
            }
        }
    }

    /// A study streamed in chunks writes the file and the summary of the study run at
    /// once, whatever the chunk and the threads: the rows are those of the whole table
    /// and the columns those of the whole results.
    #[test]
    fn chunks_give_the_whole_studys_files() {
        let s = Scenario::parse_with(SCENARIO, "u.toml", None, &[]).unwrap();
        let kinds = [ControllerKind::Hosmc, ControllerKind::Passive];
        let study = Study::new(&s, &kinds, None).unwrap();
        let n = 7;
        let whole = study.run(0..n, 1, &Counter::new(&(), "", n)).unwrap();
        let mut csv = Vec::new();
        study.write_csv(&mut csv, &whole).unwrap();
        let summary = study.summary(&whole).unwrap();
        for (threads, chunk) in [(1, 1), (2, 3), (2, 7), (1, 100)] {
            let mut out = Vec::new();
            let mut columns = Columns::new(&study);
            let mut chunks = 0;
            study
                .run_chunks(0..n, (threads, chunk), &Counter::new(&(), "", n), |c| {
                    assert!(c.len() <= chunk);
                    study.write_csv_rows(&mut out, c, columns.is_empty())?;
                    columns.extend(c)?;
                    chunks += 1;
                    Ok(())
                })
                .unwrap();
            assert_eq!(chunks, n.div_ceil(chunk), "chunk {chunk}");
            assert_eq!(
                String::from_utf8(out).unwrap(),
                String::from_utf8(csv.clone()).unwrap()
            );
            assert_eq!(columns.len(), n);
            assert_eq!(study.summary_of(&columns).unwrap(), summary);
        }
        // a column is its indicator's values in sample order; an unknown name has none
        let columns = Columns::of(&study, &whole);
        let rci: Vec<f64> = whole
            .iter()
            .map(|r| r.runs[0].unwrap().get("rci").unwrap())
            .collect();
        assert_eq!(&*columns.column(0, "rci").unwrap(), &rci[..]);
        assert!(columns.column(0, "no_such_indicator").unwrap().is_empty());
    }

    /// Columns that spill to a file, every `after` samples, are the columns held in
    /// memory: the same values in sample order, the same summary (bit for bit), with
    /// blocks of every size against the chunks (a block of one sample, blocks that end
    /// within a chunk, a rest left in memory, no block at all).
    #[test]
    fn spilled_columns_are_the_columns_in_memory() {
        let s = Scenario::parse_with(SCENARIO, "u.toml", None, &[]).unwrap();
        let kinds = [ControllerKind::Hosmc, ControllerKind::Passive];
        let study = Study::new(&s, &kinds, None).unwrap();
        let n = 7;
        let whole = study.run(0..n, 2, &Counter::new(&(), "", n)).unwrap();
        let held = Columns::of(&study, &whole);
        let summary = study.summary_of(&held).unwrap();
        let dir = tempfile::tempdir().unwrap();
        for (after, chunk) in [(1, 1), (1, 3), (2, 3), (4, 3), (7, 2), (8, 3)] {
            let mut columns = Columns::new(&study).spill_to(dir.path(), after);
            for c in whole.chunks(chunk) {
                columns.extend(c).unwrap();
            }
            let spilled = columns.spill.as_ref().unwrap().blocks.len();
            assert_eq!(spilled > 0, after <= n, "after {after}");
            for c in 0..kinds.len() {
                for name in study.indicator_names() {
                    let (a, b) = (
                        columns.column(c, name).unwrap(),
                        held.column(c, name).unwrap(),
                    );
                    assert_eq!(a.len(), n);
                    // NaN (a diverged run, a value not computed) included
                    assert!(a
                        .iter()
                        .zip(b.iter())
                        .all(|(x, y)| x.to_bits() == y.to_bits()));
                }
            }
            assert_eq!(
                study.summary_of(&columns).unwrap(),
                summary,
                "after {after}"
            );
        }
        // samples out of order (shards gathered so): the worst plant is named by its
        // own index, found in the runs of the indices
        let mut shuffled = whole[4..].to_vec();
        shuffled.extend_from_slice(&whole[..4]);
        let columns = Columns::of(&study, &shuffled);
        let worst = study.summary_of(&columns).unwrap().controllers.0[0]
            .1
            .worst
            .rci;
        let expected = whole
            .iter()
            .filter_map(|r| r.runs[0].and_then(|e| e.get("rci")).map(|v| (r.index, v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert_eq!(worst.map(|w| (w.sample, w.value)), Some(expected));
        assert_eq!(columns.indices, [(4, 3), (0, 4)]);
        // the spill file has no name: nothing is left in the folder
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    /// The sink's error stops the study and is the study's error.
    #[test]
    fn a_sinks_error_stops_the_study() {
        let s = Scenario::parse_with(SCENARIO, "u.toml", None, &[]).unwrap();
        let study = Study::new(&s, &[ControllerKind::Passive], None).unwrap();
        let mut calls = 0;
        let e = study
            .run_chunks(0..5, (1, 2), &Counter::new(&(), "", 5), |_| {
                calls += 1;
                anyhow::bail!("disk full")
            })
            .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert_eq!(calls, 1);
    }
}
