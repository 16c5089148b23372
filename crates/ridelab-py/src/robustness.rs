//! `ridelab.robustness` and `ridelab.frequency`: the CLI's `robustness` (docs/model.md
//! §11) and `frequency` (§13) commands in memory.

use ridelab_sim::comfort::Comfort;
use ridelab_sim::Indicators;
use ridelab_study::frequency as freq;
use ridelab_study::half_car::HalfCarIndicators;
use ridelab_study::progress::Counter;
use ridelab_study::robustness::{SampleResult, Study};
use ridelab_study::scenario::ControllerKind;
use ridelab_study::tune::Evaluated;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyRange, PyRangeMethods};

use crate::scenario::Scenario;
use crate::tune::table_dict;
use crate::{input_err, json_to_py, py_err, threads_or_all, ScenarioError};

/// A pickled row of a robustness result: the sample's index, its drawn values and, per
/// controller, its indicators in [`Indicators::NAMES`] order (`None`: diverged).
type Row = (usize, Vec<f64>, Vec<Option<Vec<f64>>>);

/// The controllers of a list of names (`None`: the scenario's controller).
/// Robustness samples between two checks for Ctrl-C (a few milliseconds each).
const SAMPLES_PER_CHECK: usize = 64;

fn kinds(controllers: Option<Vec<String>>) -> PyResult<Option<Vec<ControllerKind>>> {
    controllers
        .map(|c| freq::kinds_named(&c, "controllers"))
        .transpose()
        .map_err(input_err)
}

/// Indicators from their values in [`Indicators::NAMES`] order (the inverse of
/// [`Indicators::named`]); `None` unless there is one value per name.
fn indicators_from(v: &[f64]) -> Option<Indicators> {
    if v.len() != Indicators::NAMES.len() {
        return None;
    }
    let get = |name: &str| {
        let i = Indicators::NAMES
            .iter()
            .position(|n| *n == name)
            .expect("an indicator name");
        v[i]
    };
    Some(Indicators {
        rci: get("rci"),
        rhi: get("rhi"),
        cei: get("cei"),
        ci: get("ci"),
        psi1: get("psi1"),
        psi2: get("psi2"),
        psi3: get("psi3") as u64,
        psi4: get("psi4"),
        psi5: get("psi5"),
        max_suspension_travel: get("max_suspension_travel"),
        rms_suspension_travel: get("rms_suspension_travel"),
        max_tire_force_ratio: get("max_tire_force_ratio"),
        max_abs_u: get("max_abs_u"),
        max_abs_ys_ddot: get("max_abs_ys_ddot"),
        comfort: Comfort {
            aw_rms: get("aw_rms"),
            vdv: get("vdv"),
            mtvv: get("mtvv"),
            crest_factor: get("crest_factor"),
        },
    })
}

/// Samples `a … b−1` of ``samples`` (an int n for 0 … n−1, a range with step 1, or None
/// for `[uncertainty] samples`).
fn sample_range(
    scenario: &Scenario,
    samples: Option<&Bound<'_, PyAny>>,
) -> PyResult<(usize, usize)> {
    let Some(s) = samples else {
        return Ok((0, scenario.inner.uncertainty().samples()));
    };
    if let Ok(r) = s.cast::<PyRange>() {
        let (a, b, step) = (r.start()?, r.stop()?, r.step()?);
        if step != 1 || a < 0 || b <= a {
            return Err(ScenarioError::new_err(format!(
                "samples: expected range(a, b) with 0 <= a < b and step 1, found range({a}, {b}, {step})"
            )));
        }
        return Ok((a as usize, b as usize));
    }
    let n: usize = s.extract().map_err(|_| {
        ScenarioError::new_err("samples: expected a number of samples or range(a, b)")
    })?;
    Ok((0, n))
}

/// A robustness study's rows (docs/model.md §11): ``ridelab robustness`` in memory, for
/// samples ``start … stop−1``.
///
/// ``samples``: ``samples.csv`` as a dict of arrays, one row per (sample, controller),
/// sample-major — ``sample``, ``controller`` (str), the drawn values under their
/// ``table.key`` names, every indicator (NaN where the run diverged or the value was not
/// computed), ``diverged`` (bool). ``summary``: ``summary.json`` of these rows as a dict
/// (computed when first read: quantiles, paired bootstrap differences, the worst
/// samples). ``samples_csv`` and ``summary_json`` are the files' text. Results of
/// adjacent ranges join with ``RobustnessResult.concat`` into the result of the whole
/// range, bit for bit.
#[pyclass(module = "ridelab", frozen)]
pub struct RobustnessResult {
    scenario: Scenario,
    kinds: Vec<ControllerKind>,
    seed: Option<u64>,
    start: usize,
    stop: usize,
    results: Vec<SampleResult>,
}

impl RobustnessResult {
    fn study(&self) -> PyResult<Study> {
        Study::new(&self.scenario.inner, &self.kinds, self.seed).map_err(input_err)
    }
}

#[pymethods]
impl RobustnessResult {
    /// The first sample's index.
    #[getter]
    fn start(&self) -> usize {
        self.start
    }

    /// One past the last sample's index.
    #[getter]
    fn stop(&self) -> usize {
        self.stop
    }

    /// The controllers, in the rows' order within a sample.
    #[getter]
    fn controllers(&self) -> Vec<&'static str> {
        self.kinds.iter().map(|k| k.name()).collect()
    }

    /// ``samples.csv`` of these rows, exactly as ``ridelab robustness`` writes it.
    #[getter]
    fn samples_csv(&self) -> PyResult<String> {
        let mut w = Vec::new();
        self.study()?
            .write_csv(&mut w, &self.results)
            .map_err(|e| ScenarioError::new_err(e.to_string()))?;
        Ok(String::from_utf8(w).expect("the csv is UTF-8"))
    }

    /// ``samples.csv`` as a dict of numpy arrays (``controller`` an array of str).
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_dict(py, &self.study()?.table(&self.results))
    }

    /// ``summary.json`` of these rows as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let study = self.study()?;
        let v = py
            .detach(|| anyhow::Ok(serde_json::to_value(study.summary(&self.results)?)?))
            .map_err(py_err)?;
        json_to_py(py, &v)
    }

    /// ``summary.json`` of these rows, as the CLI writes it.
    #[getter]
    fn summary_json(&self, py: Python<'_>) -> PyResult<String> {
        let study = self.study()?;
        let v = py.detach(|| study.summary(&self.results)).map_err(py_err)?;
        Ok(
            serde_json::to_string_pretty(&v).map_err(|e| ScenarioError::new_err(e.to_string()))?
                + "\n",
        )
    }

    /// ``samples`` as a ``pandas.DataFrame`` indexed by ``(controller, sample)`` — a row
    /// per controller and plant, a column per drawn parameter and indicator (and
    /// ``diverged``) — with each column's unit in ``df.attrs["units"]``
    /// (``df.reset_index()`` gives ``samples.csv``'s flat table); needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = self.samples(py)?;
        let units = PyDict::new(py);
        for k in self.study()?.keys() {
            units.set_item(k.name(), ridelab_study::units::file_unit(k.unit()))?;
        }
        for (name, _) in d.iter() {
            let name: String = name.extract()?;
            if let Some(u) = ridelab_study::units::indicator_unit(&name) {
                units.set_item(&name, ridelab_study::units::file_unit(u))?;
            }
        }
        units.set_item("diverged", "-")?;
        let df = py
            .import("pandas")?
            .getattr("DataFrame")?
            .call1((d,))?
            .call_method1("set_index", (vec!["controller", "sample"],))?;
        df.getattr("attrs")?.set_item("units", units)?;
        Ok(df)
    }

    /// The result of adjacent ranges of one study, in order: the same as one run over
    /// their union.
    #[staticmethod]
    fn concat(parts: Vec<PyRef<'_, RobustnessResult>>) -> PyResult<Self> {
        let Some(first) = parts.first() else {
            return Err(ScenarioError::new_err(
                "concat: expected at least one result",
            ));
        };
        let mut results = Vec::new();
        let mut stop = first.start;
        for p in &parts {
            if p.scenario.inner != first.scenario.inner
                || p.kinds != first.kinds
                || p.seed != first.seed
            {
                return Err(ScenarioError::new_err(
                    "concat: the parts are of different studies (scenario, controllers or seed)",
                ));
            }
            if p.start != stop {
                return Err(ScenarioError::new_err(format!(
                    "concat: expected a part starting at sample {stop}, found range({}, {})",
                    p.start, p.stop
                )));
            }
            stop = p.stop;
            results.extend(p.results.iter().cloned());
        }
        Ok(Self {
            scenario: first.scenario.clone(),
            kinds: first.kinds.clone(),
            seed: first.seed,
            start: first.start,
            stop,
            results,
        })
    }

    fn __len__(&self) -> usize {
        self.stop - self.start
    }

    fn __repr__(&self) -> String {
        format!(
            "<RobustnessResult: samples range({}, {}) × {:?}>",
            self.start,
            self.stop,
            self.controllers()
        )
    }

    /// Pickling (for Dask): the study and every row's values.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let me = slf.get();
        let rows: Vec<Row> = me
            .results
            .iter()
            .map(|r| {
                let runs = r.runs.iter().map(|i| i.map(|i| i.values())).collect();
                (r.index, r.values.clone(), runs)
            })
            .collect();
        let restore = py
            .import("ridelab._ridelab")?
            .getattr("RobustnessResult")?
            .getattr("_restore")?;
        let args = (
            Bound::new(py, me.scenario.clone())?,
            me.controllers(),
            me.seed,
            me.start,
            me.stop,
            rows,
        );
        (restore, args).into_pyobject(py).map(|t| t.into_any())
    }

    /// Rebuild a pickled result (see ``__reduce__``).
    #[staticmethod]
    fn _restore(
        scenario: PyRef<'_, Scenario>,
        controllers: Vec<String>,
        seed: Option<u64>,
        start: usize,
        stop: usize,
        rows: Vec<Row>,
    ) -> PyResult<Self> {
        let kinds = kinds(Some(controllers))?.unwrap_or_default();
        let half = scenario.inner.half_car().is_some();
        let names = match half {
            true => HalfCarIndicators::NAMES.len(),
            false => Indicators::NAMES.len(),
        };
        let keys = Study::new(&scenario.inner, &kinds, seed)
            .map_err(input_err)?
            .keys()
            .len();
        if stop < start || rows.len() != stop - start {
            return Err(ScenarioError::new_err(format!(
                "RobustnessResult: expected {} rows for samples range({start}, {stop}), found {}",
                stop.saturating_sub(start),
                rows.len()
            )));
        }
        let mut results = Vec::with_capacity(rows.len());
        for (j, (index, values, runs)) in rows.into_iter().enumerate() {
            let bad = |what: String| {
                ScenarioError::new_err(format!(
                    "RobustnessResult: row {j} (sample {index}): {what}"
                ))
            };
            if index != start + j {
                return Err(bad(format!("expected sample {}", start + j)));
            }
            if values.len() != keys {
                return Err(bad(format!(
                    "expected {keys} drawn values, found {}",
                    values.len()
                )));
            }
            if runs.len() != kinds.len() {
                return Err(bad(format!(
                    "expected a run per controller ({}), found {}",
                    kinds.len(),
                    runs.len()
                )));
            }
            let runs = runs
                .iter()
                .map(|r| match r.as_deref() {
                    None => Ok(None),
                    Some(v) => match half {
                        true => HalfCarIndicators::from_values(v).map(Evaluated::Half),
                        false => indicators_from(v).map(Evaluated::Quarter),
                    }
                    .map(Some)
                    .ok_or_else(|| {
                        bad(format!(
                            "expected {} indicator values per run, found {}",
                            names,
                            v.len()
                        ))
                    }),
                })
                .collect::<PyResult<Vec<_>>>()?;
            results.push(SampleResult {
                index,
                values,
                runs,
            });
        }
        Ok(Self {
            scenario: scenario.clone(),
            kinds,
            seed,
            start,
            stop,
            results,
        })
    }
}

/// Every controller on a population of plants drawn from ``[uncertainty]``
/// (docs/model.md §11): ``ridelab robustness`` in memory.
///
/// ``samples`` is a number n (samples 0 … n−1; default ``[uncertainty] samples``) or
/// ``range(a, b)``: the draws of sample i depend only on the seed and i, so
/// ``robustness(s, range(a, b))`` gives exactly rows a … b−1 of the full run and ranges
/// compose (``RobustnessResult.concat``, ``ridelab.dask.robustness``). ``controllers``:
/// kinds to compare on the same plants, e.g. ``["passive", "hosmc"]`` (each with the
/// scenario's gains if it is the scenario's kind, else its defaults; default the
/// scenario's controller). ``seed`` replaces ``[uncertainty] seed``. ``threads`` defaults
/// to all cores; the result does not depend on it. ``progress(done, total)`` is called
/// after each stretch of samples (and at the end, ``done == total``); ``progress=True``
/// draws a tqdm progress bar instead (a widget in a notebook). The GIL is released
/// while it runs; Ctrl-C stops it within a stretch.
#[pyfunction]
#[pyo3(signature = (scenario, samples=None, *, controllers=None, seed=None, threads=None, progress=None))]
pub fn robustness(
    py: Python<'_>,
    scenario: &Scenario,
    samples: Option<&Bound<'_, PyAny>>,
    controllers: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    threads: Option<i64>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<RobustnessResult> {
    let seed = crate::seed_arg(seed)?;
    let progress = crate::Progress::new(
        py,
        progress,
        "progress(done, total)",
        "robustness",
        "sample",
    )?;
    let kinds = kinds(crate::names_arg(controllers, "controllers")?)?
        .unwrap_or_else(|| vec![scenario.inner.controller().kind()]);
    let study = Study::new(&scenario.inner, &kinds, seed).map_err(input_err)?;
    let (start, stop) = sample_range(scenario, samples)?;
    if stop == start {
        return Err(ScenarioError::new_err(
            "samples: expected at least 1 sample",
        ));
    }
    let threads = threads_or_all(threads)?;
    let mut warnings = ridelab_study::warnings::scenario(&scenario.inner);
    if study.keys().is_empty() {
        warnings.push(ridelab_study::warnings::nominal_samples(&scenario.inner));
    }
    crate::emit_warnings(py, &warnings)?;
    // samples in stretches, checking for Ctrl-C between them (each sample's row depends on
    // its index only, so the stretches do not change the rows)
    let counter = Counter::new(&(), "robustness", stop - start);
    let mut results = Vec::with_capacity(stop - start);
    for first in (start..stop).step_by(SAMPLES_PER_CHECK) {
        let last = (first + SAMPLES_PER_CHECK).min(stop);
        let part = py
            .detach(|| study.run(first..last, threads, &counter))
            .map_err(py_err)?;
        results.extend(part);
        py.check_signals()?;
        progress.call(py, (last - start) as u64, (stop - start) as u64)?;
    }
    Ok(RobustnessResult {
        scenario: scenario.clone(),
        kinds,
        seed,
        start,
        stop,
        results,
    })
}

/// The closed loop's response to sine roads (docs/model.md §13): ``ridelab frequency``
/// in memory.
///
/// For each controller (``controllers``, as for ``robustness``; default the scenario's)
/// a dict of arrays with the columns of ``frequency.csv``: ``frequency_hz``, then the
/// first-harmonic gains ``ys`` (–), ``ys_ddot`` (1/s²), ``suspension_travel`` (–),
/// ``tire_force`` (N/m), ``u`` (N/m), and for the passive car the exact magnitudes
/// ``*_exact``; for the half car (docs/model.md §14) ``z``, ``z_ddot``, ``travel_front``,
/// ``tire_force_front``, ``u_front``, ``theta_ddot``, ``travel_rear``,
/// ``tire_force_rear``, ``u_rear``. Returns ``{kind: columns}`` in the controllers' order. ``threads``
/// defaults to all cores; the result does not depend on it.
#[pyfunction]
#[pyo3(signature = (scenario, *, controllers=None, threads=None))]
pub fn frequency<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    controllers: Option<&Bound<'py, PyAny>>,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &scenario.inner;
    let kinds = kinds(crate::names_arg(controllers, "controllers")?)?
        .unwrap_or_else(|| vec![s.controller().kind()]);
    let threads = threads_or_all(threads)?;
    // every controller is checked before the first run (an input error)
    let specs: Vec<_> = kinds.iter().map(|&k| freq::spec_for(s, k)).collect();
    for spec in &specs {
        s.check_controller(spec).map_err(input_err)?;
    }
    let responses = py
        .detach(|| freq::responses(s, &kinds, threads, &()))
        .map_err(py_err)?;
    let out = PyDict::new(py);
    for (k, r) in kinds.iter().zip(&responses) {
        out.set_item(k.name(), table_dict(py, &r.table())?)?;
    }
    Ok(out)
}
