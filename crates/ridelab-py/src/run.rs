//! `ridelab.simulate` and `ridelab.Run`: one closed-loop run, what `ridelab simulate`
//! writes (`indicators.json`, `trace.csv`).

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use ridelab_sim::Trace;
use ridelab_study::output::trace_columns;

use crate::scenario::Scenario;
use crate::{json_to_py, py_err, SimulationError};

/// Column `name` of `trace.csv` (docs/model.md §7), computed as the CLI's writer does.
fn trace_column(t: &Trace, kt: f64, name: &str) -> Option<Vec<f64>> {
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>();
    Some(match name {
        "t" => t.t.clone(),
        "ys" => t.ys.clone(),
        "ys_dot" => t.ys_dot.clone(),
        "yus" => t.yus.clone(),
        "yus_dot" => t.yus_dot.clone(),
        "y0" => t.y0.clone(),
        "u" => t.u.clone(),
        "d" => t.d.clone(),
        "ys_ddot" => t.ys_ddot.clone(),
        "u_dot" => t.u_dot.clone(),
        "suspension_travel" => diff(&t.ys, &t.yus),
        "tire_deflection" => diff(&t.yus, &t.y0),
        "tire_force" => t.yus.iter().zip(&t.y0).map(|(a, b)| kt * (a - b)).collect(),
        "sigma" => t.sigma.clone(),
        "v" => t.integral.clone(),
        "u_eq" => t.u_equivalent.clone(),
        "u_sw" => t.u_switching.clone(),
        "u_cmd" => t.u_cmd.clone(),
        "f_act" => t.f_act.clone(),
        "ys_meas" | "ys_hat" => t.ys_meas.clone(),
        "ys_dot_meas" | "ys_dot_hat" => t.ys_dot_meas.clone(),
        "yus_meas" | "yus_hat" => t.yus_meas.clone(),
        "yus_dot_meas" | "yus_dot_hat" => t.yus_dot_meas.clone(),
        "a_w" => t.a_w.clone(),
        other => {
            // a car's measured signal (docs/model.md §16)
            let signal = other.strip_suffix("_meas")?;
            let j = t.car_signals.iter().position(|s| s.name() == signal)?;
            t.car_meas.iter().map(|m| m[j]).collect()
        }
    })
}

/// One simulated run: what ``ridelab simulate`` writes.
///
/// ``indicators`` is ``indicators.json`` as a dict (docs/model.md §5, §10: rci, rhi,
/// cei, ci, psi1..psi5, the ISO 2631 comfort values, the controller, its gains, the
/// stability check, the warnings about the run, samples, sample_time, duration). ``trace`` is ``trace.csv`` as a dict
/// of 1-D float64 arrays, one per column in the file's order (t in s, ys, yus in m, u in
/// N, ys_ddot in m/s², …; ``ridelab.TRACE_COLUMNS`` lists names and units), bit for bit
/// the values of the file. A run is immutable: ``indicators`` is a fresh copy on each
/// access and the trace's arrays are read-only.
#[pyclass(module = "ridelab", frozen)]
pub struct Run {
    indicators: Py<PyDict>,
    trace: Py<PyDict>,
    /// `indicators.json` as the CLI writes it (its bytes, for `to_files`).
    indicators_json: String,
}

impl Run {
    /// A run of these results (`indicators.json`'s text), its arrays made read-only.
    fn new(py: Python<'_>, indicators_json: String, trace: Py<PyDict>) -> PyResult<Self> {
        crate::freeze_values(trace.bind(py))?;
        let value: serde_json::Value = serde_json::from_str(&indicators_json)
            .map_err(|e| SimulationError::new_err(format!("indicators.json: {e}")))?;
        let indicators = json_to_py(py, &value)?.cast_into::<PyDict>()?.unbind();
        Ok(Self {
            indicators,
            trace,
            indicators_json,
        })
    }
}

/// `indicators.json`'s text as `ridelab simulate` writes it.
fn document_text(doc: &impl serde::Serialize) -> anyhow::Result<String> {
    Ok(ridelab_study::output::json_document(doc)?)
}

#[pymethods]
impl Run {
    /// Pickling (for Dask): its indicators and trace.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let r = slf.get();
        let restore = py
            .import("ridelab._ridelab")?
            .getattr("Run")?
            .getattr("_restore")?;
        let args = (r.indicators_json.clone(), r.trace.clone_ref(py));
        (restore, args).into_pyobject(py).map(|t| t.into_any())
    }

    /// Rebuild a pickled run (see ``__reduce__``).
    #[staticmethod]
    fn _restore(py: Python<'_>, indicators_json: String, trace: Py<PyDict>) -> PyResult<Self> {
        Self::new(py, indicators_json, trace)
    }

    /// Write the files ``ridelab simulate --out DIR`` writes, byte for byte:
    /// ``DIR/indicators.json`` and ``DIR/trace.csv`` (``DIR`` is created if need be; each
    /// file is written whole or not at all). Returns the paths written.
    fn to_files(
        &self,
        py: Python<'_>,
        dir: std::path::PathBuf,
    ) -> PyResult<Vec<std::path::PathBuf>> {
        let trace = self.trace.bind(py);
        let mut names = Vec::with_capacity(trace.len());
        let mut arrays = Vec::with_capacity(trace.len());
        for (k, v) in trace.iter() {
            names.push(k.extract::<String>()?);
            arrays.push(crate::aligned(&v)?.extract::<numpy::PyReadonlyArray1<'_, f64>>()?);
        }
        let columns = arrays
            .iter()
            .map(|a| a.as_slice())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| SimulationError::new_err(format!("trace: {e}")))?;
        let (json, csv) = (dir.join("indicators.json"), dir.join("trace.csv"));
        let text = &self.indicators_json;
        py.detach(|| {
            std::fs::create_dir_all(&dir)
                .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
            ridelab_study::output::write_atomic_with(&csv, |w| {
                ridelab_study::output::write_columns_csv(w, &names, &columns)
            })?;
            ridelab_study::output::write_atomic(&json, text.as_bytes())
        })
        .map_err(py_err)?;
        Ok(vec![json, csv])
    }

    /// The figures of ``ridelab simulate --plot`` with matplotlib (``ridelab.plot.run``):
    /// one panel per signal over time; returns the ``matplotlib.figure.Figure``. Needs
    /// matplotlib.
    fn plot<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("ridelab.plot")?
            .getattr("run")?
            .call1((slf,))
    }

    /// ``indicators.json`` as a dict (a fresh copy).
    #[getter]
    fn indicators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::fresh(py, self.indicators.as_any())
    }

    /// ``trace.csv`` as a dict of read-only numpy arrays, in the file's column order.
    #[getter]
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.trace.bind(py).copy()
    }

    /// The trace as a ``pandas.DataFrame`` (columns as ``trace.csv``); needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("pandas")?
            .getattr("DataFrame")?
            .call1((self.trace.bind(py),))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let i = self.indicators.bind(py);
        let get = |k: &str| -> PyResult<String> {
            Ok(match i.get_item(k)? {
                Some(v) => v.repr()?.to_string(),
                None => "None".into(),
            })
        };
        Ok(format!(
            "<Run {}: {} samples, rci = {} m/s², rhi = {} N, cei = {} N, ci = {} N/s>",
            get("controller")?.trim_matches('\''),
            get("samples")?,
            get("rci")?,
            get("rhi")?,
            get("cei")?,
            get("ci")?
        ))
    }
}

/// Simulate the scenario's controller once (docs/model.md §3–§5): ``ridelab simulate``
/// in memory.
///
/// Returns a ``Run`` with ``indicators`` (``indicators.json``) and ``trace``
/// (``trace.csv`` as numpy arrays). The GIL is released while the loop runs. A run that
/// diverges raises ``SimulationError`` with the CLI's message.
#[pyfunction]
#[pyo3(signature = (scenario))]
pub fn simulate(py: Python<'_>, scenario: &Scenario) -> PyResult<Run> {
    let s = &scenario.inner;
    if s.half_car().is_some() {
        return simulate_half_car(py, s);
    }
    let spec = *s.controller();
    let (run, doc, warnings) = py
        .detach(|| {
            let run = ridelab_study::simulate::run(s, &spec)?;
            let warnings = ridelab_study::warnings::run(s, &run.checks, &run.indicators);
            let doc = ridelab_study::simulate::indicators_document(
                s,
                &spec,
                &run.indicators,
                run.trace.len(),
                &warnings,
            )?;
            anyhow::Ok((run, document_text(&doc)?, warnings))
        })
        .map_err(py_err)?;
    crate::emit_warnings(py, &warnings)?;
    let kt = s.vehicle().tire_stiffness;
    let trace = PyDict::new(py);
    for (name, _unit) in trace_columns(&run.trace) {
        let column = trace_column(&run.trace, kt, &name).ok_or_else(|| {
            SimulationError::new_err(format!(
                "trace.csv has a column {name} that this ridelab module does not know \
                 (rebuild the module from the same sources as the binary)"
            ))
        })?;
        trace.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Run::new(py, doc, trace.unbind())
}

/// The half car (docs/model.md §14): `indicators.json` as a dict and `trace.csv` as arrays
/// in its column order, as `ridelab simulate` writes them.
fn simulate_half_car(py: Python<'_>, s: &ridelab_study::Scenario) -> PyResult<Run> {
    use ridelab_study::half_car;
    let (table, doc, warnings) = py
        .detach(|| {
            let run = half_car::simulate(s)?;
            let warnings = ridelab_study::warnings::half_car_run(s, &run);
            let doc = document_text(&half_car::document(s, &run, &warnings)?)?;
            anyhow::Ok((half_car::trace_table(&run.trace), doc, warnings))
        })
        .map_err(py_err)?;
    crate::emit_warnings(py, &warnings)?;
    let trace = crate::tune::table_dict(py, &table)?;
    Run::new(py, doc, trace.unbind())
}
