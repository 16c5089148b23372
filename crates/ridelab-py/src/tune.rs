//! `ridelab.tune`: the tune command in memory, its files as Python objects.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ridelab_study::scenario::ControllerKind;
use ridelab_study::table::{Column, Table};
use ridelab_study::tune::{self as core, Budget, Target};

use crate::scenario::Scenario;
use crate::{json_to_py, py_err, threads_or_all, ScenarioError};

/// A table of a study's results as a dict of numpy arrays in its column order: reals as
/// float64 (NaN where missing), counts as int64 (float64 with NaN where a count may be
/// missing), flags as bool, names as str.
pub(crate) fn table_dict<'py>(py: Python<'py>, table: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let nan = f64::NAN;
    for (name, column) in &table.columns {
        match column {
            Column::Real(v) => d.set_item(name, PyArray1::from_slice(py, v))?,
            Column::MaybeReal(v) => d.set_item(
                name,
                PyArray1::from_vec(py, v.iter().map(|x| x.unwrap_or(nan)).collect()),
            )?,
            Column::Count(v) => d.set_item(
                name,
                PyArray1::from_vec(py, v.iter().map(|&c| c as i64).collect()),
            )?,
            Column::MaybeCount(v) => d.set_item(
                name,
                PyArray1::from_vec(py, v.iter().map(|c| c.map_or(nan, |c| c as f64)).collect()),
            )?,
            Column::Flag(v) => d.set_item(name, PyArray1::from_slice(py, v))?,
            Column::Text(v) => {
                let np = py.import("numpy")?;
                d.set_item(name, np.call_method1("array", (v.clone(),))?)?
            }
        }
    }
    Ok(d)
}

/// The result of ``tune``: what ``ridelab tune`` writes, in memory.
///
/// ``pareto``: ``pareto.csv`` as a dict of arrays, the final non-dominated set —
/// the decision variables (``variables``), the objectives (``objectives``, psi3 a
/// count), then rci, rhi, cei, ci, max_suspension_travel, max_tire_force_ratio,
/// max_abs_u and ``stable`` (bool). ``x`` and ``f`` are the decision variables and the
/// objectives as n × len(variables) and n × len(objectives) arrays. ``compromise``:
/// ``compromise.json`` as a dict (docs/model.md §6: the compromise's index, gains,
/// objectives, indicators, stability check, the knee's index, hypervolume, termination).
/// ``history``: ``history.csv`` as a dict of arrays (generation, evaluations, front_size,
/// n_feasible, hypervolume, elapsed_s, evaluation_s). ``pareto_csv``, ``history_csv`` and
/// ``compromise_json`` are the files' exact text. A result is immutable: its arrays are
/// read-only and ``compromise`` is a fresh copy on each access.
#[pyclass(module = "ridelab", frozen)]
pub struct TuneResult {
    variables: Vec<String>,
    objectives: Vec<String>,
    pareto: Py<PyDict>,
    x: Py<PyAny>,
    f: Py<PyAny>,
    compromise: Py<PyAny>,
    history: Py<PyDict>,
    pareto_csv: String,
    history_csv: String,
    compromise_json: String,
}

impl TuneResult {
    /// The result with its arrays made read-only.
    fn frozen(self, py: Python<'_>) -> PyResult<Self> {
        crate::freeze_values(self.pareto.bind(py))?;
        crate::freeze_values(self.history.bind(py))?;
        crate::freeze(self.x.bind(py))?;
        crate::freeze(self.f.bind(py))?;
        Ok(self)
    }
}

#[pymethods]
impl TuneResult {
    /// Pickling (for Dask): every field.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let t = slf.get();
        let restore = py
            .import("ridelab._ridelab")?
            .getattr("TuneResult")?
            .getattr("_restore")?;
        let args = (
            t.variables.clone(),
            t.objectives.clone(),
            t.pareto.clone_ref(py),
            t.x.clone_ref(py),
            t.f.clone_ref(py),
            t.compromise.clone_ref(py),
            t.history.clone_ref(py),
            t.pareto_csv.clone(),
            t.history_csv.clone(),
            t.compromise_json.clone(),
        );
        (restore, args).into_pyobject(py).map(|t| t.into_any())
    }

    /// Rebuild a pickled result (see ``__reduce__``).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _restore(
        py: Python<'_>,
        variables: Vec<String>,
        objectives: Vec<String>,
        pareto: Py<PyDict>,
        x: Py<PyAny>,
        f: Py<PyAny>,
        compromise: Py<PyAny>,
        history: Py<PyDict>,
        pareto_csv: String,
        history_csv: String,
        compromise_json: String,
    ) -> PyResult<Self> {
        Self {
            variables,
            objectives,
            pareto,
            x,
            f,
            compromise,
            history,
            pareto_csv,
            history_csv,
            compromise_json,
        }
        .frozen(py)
    }

    /// The decision variables' names.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.variables.clone()
    }

    /// The objectives' names.
    #[getter]
    fn objectives(&self) -> Vec<String> {
        self.objectives.clone()
    }

    /// ``pareto.csv`` as a dict of read-only arrays.
    #[getter]
    fn pareto<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.pareto.bind(py).copy()
    }

    /// The front's decision variables, n × len(variables) (read-only).
    #[getter]
    fn x(&self, py: Python<'_>) -> Py<PyAny> {
        self.x.clone_ref(py)
    }

    /// The front's objectives, n × len(objectives) (read-only).
    #[getter]
    fn f(&self, py: Python<'_>) -> Py<PyAny> {
        self.f.clone_ref(py)
    }

    /// ``compromise.json`` as a dict (a fresh copy).
    #[getter]
    fn compromise<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::fresh(py, &self.compromise)
    }

    /// ``history.csv`` as a dict of read-only arrays.
    #[getter]
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.history.bind(py).copy()
    }

    /// ``pareto.csv``'s text.
    #[getter]
    fn pareto_csv(&self) -> String {
        self.pareto_csv.clone()
    }

    /// ``history.csv``'s text.
    #[getter]
    fn history_csv(&self) -> String {
        self.history_csv.clone()
    }

    /// ``compromise.json``'s text.
    #[getter]
    fn compromise_json(&self) -> String {
        self.compromise_json.clone()
    }

    /// ``pareto.csv`` as a ``pandas.DataFrame``; needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("pandas")?
            .getattr("DataFrame")?
            .call1((self.pareto.bind(py),))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let c = self.compromise.bind(py);
        Ok(format!(
            "<TuneResult: {} members of {:?} over {:?}; compromise {}>",
            c.get_item("front_size")?,
            self.objectives,
            self.variables,
            c.get_item("variables")
                .map(|v| v.to_string())
                .unwrap_or_default()
        ))
    }
}

/// Each generation: Ctrl-C (and any other signal handler) and the `progress` callable,
/// with the GIL; the first error stops the run and is raised.
struct PyObserver {
    progress: crate::Progress,
    generations: u64,
    error: Option<PyErr>,
}

impl ridelab_moga::Observer for PyObserver {
    fn on_generation(&mut self, view: &ridelab_moga::GenerationView<'_>) -> ridelab_moga::Flow {
        let r = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            self.progress.call(py, view.generation(), self.generations)
        });
        match r {
            Ok(()) => ridelab_moga::Flow::Continue,
            Err(e) => {
                self.error = Some(e);
                ridelab_moga::Flow::Stop
            }
        }
    }
}

/// The `TABLE.KEY=VALUE` overrides of `tune`'s ``objectives``, ``constraints`` and
/// ``bounds`` (of `kind`'s parameters).
fn tuning_overrides(
    kind: ControllerKind,
    objectives: Option<&Bound<'_, PyAny>>,
    constraints: Option<&Bound<'_, PyDict>>,
    bounds: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<String>> {
    let mut out = Vec::new();
    if let Some(o) = objectives {
        if !o.is_instance_of::<pyo3::types::PyString>()
            && !o.is_instance_of::<pyo3::types::PyList>()
            && !o.is_instance_of::<pyo3::types::PyTuple>()
        {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "objectives: expected \"paper\", \"comfort\" or a list of indicator names, found {}",
                o.get_type().name()?
            )));
        }
        out.push(crate::scenario::override_string("tuning.objectives", o)?);
    }
    for (k, v) in constraints.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("constraints: expected {indicator: upper bound}")
        })?;
        out.push(crate::scenario::override_string(
            &format!("tuning.constraints.{name}"),
            &v,
        )?);
    }
    for (k, v) in bounds.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("bounds: expected {parameter: (lower, upper)}")
        })?;
        let pair: (f64, f64) = v.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "bounds[{name:?}]: expected (lower, upper), two numbers"
            ))
        })?;
        out.push(format!(
            "tuning.bounds.{}.{name}=[{:?}, {:?}]",
            kind.name(),
            pair.0,
            pair.1
        ));
    }
    Ok(out)
}

/// Tune a controller's parameters: ``ridelab tune`` in memory (docs/model.md §6, §12).
///
/// ``controller`` is smc, hosmc, skyhook or lqr (default: the scenario's kind); ``pop``,
/// ``gen``, ``seed`` and ``algorithm`` (nsga2, nsga3, gamultiobj) default to the
/// scenario's ``[tuning]`` (100, 100, 1, nsga2); ``threads`` to all cores (the result does
/// not depend on it); ``stability_constraint`` is ``--stability-constraint``.
/// ``objectives`` (``"paper"``, ``"comfort"`` or a list of indicator names),
/// ``constraints`` (``{indicator: upper bound}``, added to the scenario's) and ``bounds``
/// (``{parameter: (lower, upper)}`` of the tuned kind) change the scenario's ``[tuning]``
/// as its keys would; ``max_evals`` and ``max_time`` (s) also stop the run (``--max-evals``,
/// ``--max-time``). ``progress(generation, generations)`` is called after each generation;
/// ``progress=True`` draws a tqdm progress bar instead (a widget in a notebook).
/// The same arguments give the same front, compromise and history as ``ridelab tune`` bit
/// for bit (all but the wall times). The GIL is released while it runs; Ctrl-C stops it
/// within a generation with ``KeyboardInterrupt``.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, *, pop=None, gen=None, seed=None, threads=None, algorithm=None, stability_constraint=false, objectives=None, constraints=None, bounds=None, max_evals=None, max_time=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn tune(
    py: Python<'_>,
    scenario: &Scenario,
    controller: Option<&str>,
    pop: Option<i64>,
    gen: Option<i64>,
    seed: Option<Py<PyAny>>,
    threads: Option<i64>,
    algorithm: Option<&str>,
    stability_constraint: bool,
    objectives: Option<&Bound<'_, PyAny>>,
    constraints: Option<&Bound<'_, PyDict>>,
    bounds: Option<&Bound<'_, PyDict>>,
    max_evals: Option<u64>,
    max_time: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<TuneResult> {
    let expected = ridelab_study::scenario::tunable_names();
    let kind = match controller {
        None => scenario.inner.controller().kind(),
        Some(name) => ControllerKind::parse(name).ok_or_else(|| {
            ScenarioError::new_err(format!("controller: expected {expected}, found {name:?}"))
        })?,
    };
    if kind.tunable().is_none() {
        return Err(ScenarioError::new_err(format!(
            "controller: kind \"{}\" has no gains to tune; expected {expected}",
            kind.name()
        )));
    }
    let changes = tuning_overrides(kind, objectives, constraints, bounds)?;
    let mut s = if changes.is_empty() {
        scenario.inner.clone()
    } else {
        scenario
            .with_overrides(&changes)
            .map_err(|e| {
                ScenarioError::new_err(format!("tune(objectives, constraints, bounds): {}", e.0))
            })?
            .inner
    };
    if stability_constraint {
        s = s.with_stability_constraint(true);
    }
    if max_evals == Some(0) {
        return Err(ScenarioError::new_err(
            "max_evals: expected at least 1 evaluation",
        ));
    }
    if let Some(t) = max_time {
        core::max_time(t).map_err(|_| {
            ScenarioError::new_err(format!(
                "max_time: expected seconds > 0 and at most {:e}, found {t}",
                core::MAX_TIME_S
            ))
        })?;
    }
    if let Some(p) = pop.filter(|&p| p < 2) {
        return Err(ScenarioError::new_err(format!(
            "pop: expected a population of at least 2, found {p}"
        )));
    }
    if let Some(g) = gen.filter(|&g| g < 1) {
        return Err(ScenarioError::new_err(format!(
            "gen: expected at least 1 generation, found {g}"
        )));
    }
    let (pop, gen) = (pop.map(|p| p as usize), gen.map(|g| g as u64));
    let seed = crate::seed_arg(seed.as_ref().map(|v| v.bind(py)))?;
    let budget =
        Budget::resolve(s.tuning(), algorithm, pop, gen, seed).map_err(crate::budget_err)?;
    // the scenario's warnings, as `ridelab tune` prints them before it runs
    crate::emit_warnings(py, &ridelab_study::warnings::scenario(&s))?;
    let threads = threads_or_all(threads)?;
    let mut observer = PyObserver {
        progress: crate::Progress::new(
            py,
            progress.as_ref().map(|p| p.bind(py)),
            "progress(generation, generations)",
            "tune",
            "generation",
        )?,
        generations: budget.generations,
        error: None,
    };
    let search = core::Search {
        algorithm: budget.algorithm.clone(),
        population: budget.population,
        generations: budget.generations,
        max_evaluations: max_evals,
        max_time,
        hv_stall: None,
        seed: budget.seed,
    };
    let run = py.detach(|| core::tune_search(&s, kind, &search, threads, Some(&mut observer)));
    if let Some(e) = observer.error.take() {
        return Err(e);
    }
    // the algorithm's name is checked when the search starts
    let (problem, result) = run.map_err(|e| {
        if ridelab_study::simulate::is_input_error(&e) {
            crate::budget_err(ridelab_study::InputError(crate::message(&e)))
        } else {
            py_err(e)
        }
    })?;
    let (var_names, obj_names, files) = py
        .detach(|| {
            use ridelab_moga::Problem;
            let names = (problem.var_names(), problem.obj_names());
            let target = Target::Controller(Box::new(problem));
            let files = core::results(&target, &budget.algorithm, budget.seed, &result)?;
            anyhow::Ok((names.0, names.1, files))
        })
        .map_err(py_err)?;
    let pareto = table_dict(py, &files.pareto)?;
    let history = table_dict(py, &files.history)?;
    let np = py.import("numpy")?;
    let stack = |names: &[String]| -> PyResult<Py<PyAny>> {
        let cols = names
            .iter()
            .map(|n| pareto.get_item(n))
            .collect::<PyResult<Vec<_>>>()?;
        let columns = pyo3::types::PyList::new(py, cols)?;
        let a = np.call_method1("column_stack", (columns,))?;
        // an empty front still has its columns
        let a = a.call_method1("reshape", ((-1i64, names.len()),))?;
        Ok(a.unbind())
    };
    let x = stack(&var_names)?;
    let f = stack(&obj_names)?;
    let compromise_json = serde_json::to_string_pretty(&files.compromise)
        .map_err(|e| ScenarioError::new_err(e.to_string()))?
        + "\n";
    TuneResult {
        x,
        f,
        variables: var_names,
        objectives: obj_names,
        pareto: pareto.unbind(),
        compromise: json_to_py(
            py,
            &serde_json::to_value(&files.compromise)
                .map_err(|e| ScenarioError::new_err(e.to_string()))?,
        )?
        .unbind(),
        history: history.unbind(),
        pareto_csv: files.pareto.to_csv(),
        history_csv: files.history.to_csv(),
        compromise_json,
    }
    .frozen(py)
}
