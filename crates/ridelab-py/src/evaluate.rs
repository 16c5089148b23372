//! `ridelab.evaluate` and `ridelab.Evaluator`: a batch of candidate gains simulated in
//! lanes on all threads, the GIL released — `ridelab_study::tune::TuningProblem`, the problem
//! `ridelab tune` optimises (docs/model.md §6, §12).

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use ridelab_moga::Problem;
use ridelab_study::tune::TuningProblem;

use crate::scenario::{override_string, Scenario};
use crate::{input_err, message, threads_or_all, ScenarioError};

/// Candidates of one controller's parameters on one scenario, evaluated in batches:
/// the tuning problem of ``ridelab tune`` (docs/model.md §6, §12), reusable across calls.
///
/// ``names`` are the decision variables of the scenario's controller kind, with or
/// without the ``controller.`` prefix: ``k`` (and ``alpha``) for smc, ``k1``, ``k2`` (and
/// ``alpha``) for hosmc, ``c_sky``, ``c_ground`` for skyhook, ``log10_q_acceleration``,
/// ``log10_q_travel``, ``log10_q_tire``, ``log10_q_velocity``, ``log10_r`` for lqr (the
/// weights' base-10 logarithms, as ``ridelab tune`` searches them). A variable not named
/// keeps the scenario's value. Values are in the parameters' units (docs/model.md §4).
///
/// ``objectives`` (default: the scenario's ``[tuning] objectives``, psi1..psi5) are
/// indicator names (``ridelab.INDICATOR_NAMES``); ``constraints`` maps indicator names to
/// upper bounds (``[tuning.constraints]``, g = value − bound ≤ 0);
/// ``stability_constraint`` adds the stability conditions of docs/model.md §4 as
/// constraints (default: the scenario's ``[tuning] stability_constraint``). ``threads``
/// defaults to all cores; results do not depend on it.
#[pyclass(module = "ridelab", frozen)]
pub struct Evaluator {
    problem: TuningProblem,
    /// The scenario with its objectives and constraints written in (the problem's).
    scenario: Scenario,
    names: Vec<String>,
    /// The problem's variable index of each name.
    columns: Vec<usize>,
    /// The full decision vector of the scenario's controller (the unnamed variables).
    fill: Vec<f64>,
    objective_names: Vec<String>,
    constraint_names: Vec<String>,
    /// What it was built from, `(scenario, names, objectives, constraints,
    /// stability_constraint, threads)`, for pickling (`None` where built by `evaluate`).
    args: Option<Py<pyo3::types::PyTuple>>,
}

/// Candidates per stretch of work between two checks for Ctrl-C: about 0.1 s of the
/// paper's loop on one core (a multiple of the lane count).
const CHUNK: usize = 4096;

/// What an evaluation gives for each candidate (row).
///
/// ``f``: the objectives, m × p (NaN rows for candidates that could not be simulated).
/// ``g``: the constraints g ≤ 0, m × q (``constraint_names``; q = 0 without constraints).
/// ``ok``: whether each candidate was simulated (its gains valid, its loop not diverged).
/// ``feasible``: ``ok`` and every g ≤ 0. ``reasons``: for each row that is not ok, the
/// message the CLI gives for that controller (invalid gains, divergence), else None.
/// Immutable: the arrays are read-only, ``reasons`` a fresh list on each access.
#[pyclass(module = "ridelab", frozen)]
pub struct Evaluation {
    f: Py<PyAny>,
    g: Py<PyAny>,
    ok: Py<PyAny>,
    feasible: Py<PyAny>,
    reasons: Py<PyList>,
    objective_names: Vec<String>,
    constraint_names: Vec<String>,
}

impl Evaluation {
    /// The evaluation with its arrays made read-only.
    fn frozen(self, py: Python<'_>) -> PyResult<Self> {
        for a in [&self.f, &self.g, &self.ok, &self.feasible] {
            crate::freeze(a.bind(py))?;
        }
        Ok(self)
    }
}

#[pymethods]
impl Evaluation {
    /// Pickling (for Dask): its arrays and names.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let e = slf.get();
        let restore = py
            .import("ridelab._ridelab")?
            .getattr("Evaluation")?
            .getattr("_restore")?;
        let args = (
            e.f.clone_ref(py),
            e.g.clone_ref(py),
            e.ok.clone_ref(py),
            e.feasible.clone_ref(py),
            e.reasons.clone_ref(py),
            e.objective_names.clone(),
            e.constraint_names.clone(),
        );
        (restore, args).into_pyobject(py).map(|t| t.into_any())
    }

    /// Rebuild a pickled evaluation (see ``__reduce__``).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _restore(
        py: Python<'_>,
        f: Py<PyAny>,
        g: Py<PyAny>,
        ok: Py<PyAny>,
        feasible: Py<PyAny>,
        reasons: Py<PyList>,
        objective_names: Vec<String>,
        constraint_names: Vec<String>,
    ) -> PyResult<Self> {
        Self {
            f,
            g,
            ok,
            feasible,
            reasons,
            objective_names,
            constraint_names,
        }
        .frozen(py)
    }

    /// The objectives, m × p (read-only).
    #[getter]
    fn f(&self, py: Python<'_>) -> Py<PyAny> {
        self.f.clone_ref(py)
    }

    /// The constraints g ≤ 0, m × q (read-only).
    #[getter]
    fn g(&self, py: Python<'_>) -> Py<PyAny> {
        self.g.clone_ref(py)
    }

    /// Whether each candidate was simulated (read-only).
    #[getter]
    fn ok(&self, py: Python<'_>) -> Py<PyAny> {
        self.ok.clone_ref(py)
    }

    /// ``ok`` and every g ≤ 0 (read-only).
    #[getter]
    fn feasible(&self, py: Python<'_>) -> Py<PyAny> {
        self.feasible.clone_ref(py)
    }

    /// Each row's reason it could not be simulated, or None (a fresh list).
    #[getter]
    fn reasons<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.reasons.bind(py).iter())
    }

    /// The objectives' names.
    #[getter]
    fn objective_names(&self) -> Vec<String> {
        self.objective_names.clone()
    }

    /// The constraints' names.
    #[getter]
    fn constraint_names(&self) -> Vec<String> {
        self.constraint_names.clone()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let n = self.reasons.bind(py).len();
        let ok: usize = self.ok.bind(py).call_method0("sum")?.extract()?;
        Ok(format!(
            "<Evaluation of {n} candidates: {ok} simulated; objectives {:?}, constraints {:?}>",
            self.objective_names, self.constraint_names
        ))
    }
}

impl Evaluator {
    /// The candidates of `values`: an m × n array, or one candidate as a 1-D array of n.
    fn decision_vectors(&self, values: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
        let values = &crate::aligned(values)?;
        let v: numpy::ndarray::Array2<f64> =
            if let Ok(a) = values.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() {
                a.as_array().to_owned()
            } else if let Ok(a) = values.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
                let row = a.as_array().to_owned();
                let n = row.len();
                row.into_shape_with_order((1, n))
                    .expect("a row of n is a 1 × n array")
            } else {
                return Err(ScenarioError::new_err(format!(
                    "values: expected an m × {} array of numbers (one row per candidate, one \
                     column per name {:?}) or one candidate as a 1-D array, found {}",
                    self.names.len(),
                    self.names,
                    values.get_type().name()?
                )));
            };
        if v.ncols() != self.names.len() {
            return Err(ScenarioError::new_err(format!(
                "values: expected an m × {} array (one column per name {:?}), found shape {:?}",
                self.names.len(),
                self.names,
                v.shape()
            )));
        }
        Ok(v.rows()
            .into_iter()
            .map(|row| {
                let mut x = self.fill.clone();
                for (&c, &value) in self.columns.iter().zip(row) {
                    x[c] = value;
                }
                x
            })
            .collect())
    }

    /// Evaluate with the GIL released: objectives and constraints per candidate.
    /// Evaluate with the GIL released, [`CHUNK`] candidates at a time, checking for
    /// Ctrl-C (and any other signal handler) between chunks: an interrupted call raises
    /// ``KeyboardInterrupt`` within one chunk. Each candidate's result does not depend on
    /// the chunks (lanes give each lane its own run's bits).
    fn run(&self, py: Python<'_>, xs: &[Vec<f64>]) -> PyResult<Vec<ridelab_moga::Evaluation>> {
        let p = &self.problem;
        let mut out: Vec<ridelab_moga::Evaluation> = (0..xs.len())
            .map(|_| ridelab_moga::Evaluation::unset(p.n_obj(), p.n_constr()))
            .collect();
        for (x, o) in xs.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
            py.detach(|| p.evaluate(x, o));
            py.check_signals()?;
        }
        Ok(out)
    }

    fn objectives_array<'py>(
        &self,
        py: Python<'py>,
        out: &[ridelab_moga::Evaluation],
    ) -> Bound<'py, PyAny> {
        let n = self.problem.n_obj();
        let flat: Vec<f64> = out
            .iter()
            .flat_map(|e| e.objectives.iter().copied())
            .collect();
        Array2::from_shape_vec((out.len(), n), flat)
            .expect("every evaluation has n_obj objectives")
            .into_pyarray(py)
            .into_any()
    }
}

#[pymethods]
impl Evaluator {
    #[new]
    #[pyo3(signature = (scenario, names, objectives=None, constraints=None, stability_constraint=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        names: Vec<String>,
        objectives: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyDict>>,
        stability_constraint: Option<bool>,
        threads: Option<i64>,
    ) -> PyResult<Self> {
        let args = (
            Bound::new(py, scenario.clone())?,
            names.clone(),
            objectives.map(|o| o.clone().unbind()),
            constraints.map(|c| c.clone().unbind()),
            stability_constraint,
            threads,
        )
            .into_pyobject(py)?
            .unbind();
        let objectives = crate::names_arg(objectives, "objectives")?;
        let mut e = Self::build(
            py,
            scenario,
            names,
            objectives,
            constraints,
            stability_constraint,
            threads,
        )?;
        e.args = Some(args);
        Ok(e)
    }

    /// Pickling (for Dask): built again from its arguments on unpickling.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let args = slf.get().args.as_ref().ok_or_else(|| {
            crate::SimulationError::new_err("this Evaluator has no constructor arguments to pickle")
        })?;
        (py.get_type::<Self>(), args.clone_ref(py))
            .into_pyobject(py)
            .map(|t| t.into_any())
    }

    /// Objectives of each candidate: an m × p float64 array, one row per row of
    /// ``values`` (m × len(names)); NaN rows for candidates that could not be simulated.
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        values: Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let xs = self.decision_vectors(&values)?;
        let out = self.run(py, &xs)?;
        Ok(self.objectives_array(py, &out))
    }

    /// Objectives, constraints and, for rows that could not be simulated, the reason:
    /// an ``Evaluation``.
    fn evaluate<'py>(&self, py: Python<'py>, values: Bound<'py, PyAny>) -> PyResult<Evaluation> {
        let xs = self.decision_vectors(&values)?;
        let out = self.run(py, &xs)?;
        let q = self.problem.n_constr();
        let ok: Vec<bool> = out
            .iter()
            .map(|e| e.objectives.iter().all(|v| v.is_finite()))
            .collect();
        // the Rust engine's feasibility: finite everything, every g <= 0
        let feasible: Vec<bool> = out.iter().map(|e| e.violation() == 0.0).collect();
        let failed: Vec<usize> = (0..xs.len()).filter(|&i| !ok[i]).collect();
        let reasons: Vec<Option<String>> = if failed.is_empty() {
            vec![None; xs.len()]
        } else {
            py.detach(|| {
                let rows: Vec<Vec<f64>> = failed.iter().map(|&i| xs[i].clone()).collect();
                let why = self.problem.failures(&rows)?;
                let mut r = vec![None; xs.len()];
                for (&i, e) in failed.iter().zip(why) {
                    r[i] = Some(match e {
                        Some(e) => message(&e),
                        None => "an objective is not a number".into(),
                    });
                }
                Ok::<_, ridelab_study::InputError>(r)
            })
            .map_err(input_err)?
        };
        let g_flat: Vec<f64> = out
            .iter()
            .flat_map(|e| e.constraints.iter().copied())
            .collect();
        let g = Array2::from_shape_vec((xs.len(), q), g_flat)
            .expect("every evaluation has n_constr constraints")
            .into_pyarray(py);
        Evaluation {
            f: self.objectives_array(py, &out).unbind(),
            g: g.into_any().unbind(),
            ok: PyArray1::from_vec(py, ok).into_any().unbind(),
            feasible: PyArray1::from_vec(py, feasible).into_any().unbind(),
            reasons: PyList::new(py, reasons)?.unbind(),
            objective_names: self.objective_names.clone(),
            constraint_names: self.constraint_names.clone(),
        }
        .frozen(py)
    }

    /// The decision variables as given (without the ``controller.`` prefix).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Every decision variable of the controller kind, in ``ridelab tune``'s order.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.problem.var_names()
    }

    /// The objectives' names (columns of ``f``).
    #[getter]
    fn objective_names(&self) -> Vec<String> {
        self.objective_names.clone()
    }

    /// The constraints' names (columns of ``g``): ``stability_g1``, ``stability_g2`` (docs/
    /// model.md §6) when the stability conditions are constraints, then the bounded
    /// indicators.
    #[getter]
    fn constraint_names(&self) -> Vec<String> {
        self.constraint_names.clone()
    }

    /// The ``[tuning.bounds]`` box of the named variables (in their decision units), as
    /// ``ridelab tune`` searches it: a list of (lower, upper).
    #[getter]
    fn bounds(&self) -> Vec<(f64, f64)> {
        let b = self.problem.bounds();
        self.columns.iter().map(|&c| b[c]).collect()
    }

    /// The scenario with the evaluator's objectives, constraints and stability
    /// constraint written in: ``Evaluator(e.scenario, e.names)`` evaluates the same.
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// ``Evaluator(hosmc on FILE: [k1, k2] -> [psi1, …], constraints [...])``.
    fn __repr__(&self) -> String {
        let s = self.problem.scenario();
        let constraints = if self.constraint_names.is_empty() {
            String::new()
        } else {
            format!(", constraints [{}]", self.constraint_names.join(", "))
        };
        format!(
            "Evaluator({} on {}: [{}] -> [{}]{constraints})",
            s.controller().kind().name(),
            s.file_name(),
            self.names.join(", "),
            self.objective_names.join(", "),
        )
    }
}

impl Evaluator {
    #[allow(clippy::too_many_arguments)]
    fn build(
        py: Python<'_>,
        scenario: &Scenario,
        names: Vec<String>,
        objectives: Option<Vec<String>>,
        constraints: Option<&Bound<'_, PyDict>>,
        stability_constraint: Option<bool>,
        threads: Option<i64>,
    ) -> PyResult<Self> {
        let kind = scenario.inner.controller().kind();
        let tunable = kind.tunable().ok_or_else(|| {
            ScenarioError::new_err(format!(
                "{}: [controller] kind \"{}\" has no parameters to evaluate; expected smc, hosmc, skyhook or lqr",
                scenario.inner.file_name(),
                kind.name()
            ))
        })?;
        let known: Vec<String> = tunable
            .parameters()
            .iter()
            .map(|p| p.variable_name())
            .collect();
        let mut plain: Vec<String> = Vec::with_capacity(names.len());
        for n in &names {
            let v = n.strip_prefix("controller.").unwrap_or(n).to_string();
            if !known.contains(&v) {
                return Err(ScenarioError::new_err(format!(
                    "names: {n} is not a decision variable of kind \"{}\"; expected {}",
                    kind.name(),
                    known.join(", ")
                )));
            }
            if plain.contains(&v) {
                return Err(ScenarioError::new_err(format!("names: {n} is given twice")));
            }
            plain.push(v);
        }
        let mut more = Vec::new();
        if let Some(o) = objectives {
            more.push(override_string(
                "tuning.objectives",
                &PyList::new(py, o)?.into_any(),
            )?);
        }
        if let Some(c) = constraints {
            for (k, v) in c.iter() {
                let k: String = k.extract()?;
                more.push(override_string(&format!("tuning.constraints.{k}"), &v)?);
            }
        }
        // an optional variable (alpha) is one only when it has bounds; evaluation does
        // not read them, so any valid box will do
        for p in tunable.parameters() {
            let named = plain.iter().any(|n| *n == p.variable_name());
            if named
                && p.default_bounds.is_none()
                && scenario.inner.tuning().bound(p.name).is_none()
            {
                more.push(format!("tuning.bounds.{}=[1e-300, 1e300]", p.name));
            }
        }
        if let Some(on) = stability_constraint {
            more.push(format!("tuning.stability_constraint={on}"));
        }
        let written = if more.is_empty() {
            scenario.clone()
        } else {
            scenario.with_overrides(&more).map_err(crate::replace_err)?
        };
        let s = written.inner.clone();
        let problem = TuningProblem::new(&s, kind, threads_or_all(threads)?).map_err(input_err)?;
        let vars = problem.var_names();
        let columns = plain
            .iter()
            .map(|n| {
                vars.iter()
                    .position(|v| v == n)
                    .expect("a named variable is a variable")
            })
            .collect();
        let fill = problem.decision_vector(s.controller());
        let mut constraint_names: Vec<String> = Vec::new();
        if s.tuning().stability_constraint() {
            constraint_names
                .extend((1..=tunable.constraint_count()).map(|i| format!("stability_g{i}")));
        }
        constraint_names.extend(s.tuning().constraints().iter().map(|(n, _)| n.to_string()));
        Ok(Self {
            objective_names: problem.obj_names(),
            constraint_names,
            problem,
            scenario: written,
            names: plain,
            columns,
            fill,
            args: None,
        })
    }
}

/// Evaluate candidates on a scenario: the objectives of each row of ``values``.
///
/// ``values`` is m × len(names) (the parameters ``names``, e.g. ``["controller.k1",
/// "controller.k2"]`` for the scenario's hosmc controller; see ``Evaluator`` for the names
/// of every kind). Every candidate is one simulation of the scenario with those gains
/// (docs/model.md §3–§5), simulated in lockstep lanes on ``threads`` threads (default all
/// cores) with the GIL released: the same bits as ``ridelab simulate`` with ``--set``
/// those gains, for any number of threads. ``objectives`` defaults to the scenario's
/// ``[tuning] objectives`` (psi1..psi5, docs/model.md §5).
///
/// Returns an m × p float64 array; a row is NaN when its candidate could not be
/// simulated (gains the controller refuses, or a loop that diverged, docs/model.md §3).
/// With ``reasons=True`` returns ``(array, reasons)``, ``reasons[i]`` the CLI's message
/// for row i or None. ``scenario`` may also be a sequence of k scenarios (a grid built
/// with ``replace``, as ``ridelab.dask.evaluate`` takes), each evaluated on every row:
/// then a k × m × p array (and k lists of reasons). ``Evaluator(...).evaluate(values)``
/// also gives constraints.
#[pyfunction]
#[pyo3(signature = (scenario, names, values, objectives=None, *, threads=None, reasons=false))]
pub fn evaluate<'py>(
    py: Python<'py>,
    scenario: Bound<'py, PyAny>,
    names: Vec<String>,
    values: Bound<'py, PyAny>,
    objectives: Option<Bound<'py, PyAny>>,
    threads: Option<i64>,
    reasons: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let objectives = crate::names_arg(objectives.as_ref(), "objectives")?;
    let one = |s: &Scenario| -> PyResult<(Bound<'py, PyAny>, Py<PyAny>)> {
        let e = Evaluator::build(
            py,
            s,
            names.clone(),
            objectives.clone(),
            None,
            None,
            threads,
        )?;
        if reasons {
            let r = e.evaluate(py, values.clone())?;
            Ok((r.f.into_bound(py), r.reasons.into()))
        } else {
            Ok((e.__call__(py, values.clone())?, py.None()))
        }
    };
    if let Ok(s) = scenario.cast::<Scenario>() {
        let (f, why) = one(&s.get().clone())?;
        return Ok(if reasons {
            (f, why).into_pyobject(py)?.into_any()
        } else {
            f
        });
    }
    let expected = || {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "scenario: expected a Scenario or a sequence of Scenarios, found {}",
            scenario
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    };
    if scenario.is_instance_of::<pyo3::types::PyString>() {
        return Err(expected());
    }
    let items = scenario.try_iter().map_err(|_| expected())?;
    let mut fs = Vec::new();
    let mut whys = Vec::new();
    for (i, item) in items.enumerate() {
        let item = item?;
        let s = item.cast::<Scenario>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "scenario[{i}]: expected a Scenario, found {}",
                item.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        let (f, why) = one(&s.get().clone())?;
        fs.push(f);
        whys.push(why);
    }
    if fs.is_empty() {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "scenario: expected at least one Scenario",
        ));
    }
    let stacked = py
        .import("numpy")?
        .call_method1("stack", (PyList::new(py, fs)?,))?;
    Ok(if reasons {
        (stacked, PyList::new(py, whys)?)
            .into_pyobject(py)?
            .into_any()
    } else {
        stacked
    })
}
