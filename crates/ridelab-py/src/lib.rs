//! `ridelab` for Python: the compiled part of the module (`ridelab._ridelab`).
//!
//! Conversion only: every number comes from the `ridelab` crate (scenario files, the
//! simulator, the tuning problem and the tune command's result files), and this crate
//! turns its values into Python objects and numpy arrays. The Python side
//! (`python/ridelab/`) adds the pymoo problem and the Dask helpers, and the type stubs.
//!
//! | Python | Rust |
//! |---|---|
//! | `Scenario.from_toml`, `.from_dict`, `.paper`, `.replace`, `.to_toml`, `.to_dict` | `ridelab_study::Scenario::{load_with, parse_with, paper, to_toml}` with `--set` overrides |
//! | `simulate` → `Run` | `ridelab_study::simulate::{run, indicators_document}` |
//! | `Evaluator`, `evaluate` | `ridelab_study::tune::TuningProblem` (`ridelab_moga::Problem::evaluate`) |
//! | `tune` → `TuneResult` | `ridelab_study::tune::{Budget::resolve, tune_in_memory, results}` |
//! | `robustness` → `RobustnessResult`, `frequency` | `ridelab_study::robustness::Study`, `ridelab_study::frequency::response` |
//!
//! Bad input raises `ScenarioError` (a `ValueError`) with the message the CLI prints
//! after `error: `; a failed run (a diverged simulation) raises `SimulationError` (a
//! `RuntimeError`).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

mod evaluate;
mod robustness;
mod run;
mod scenario;
mod tune;

pyo3::create_exception!(
    ridelab,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "Bad input: a scenario, a key, a value or an argument that ridelab refuses. The message \
     is the one `ridelab` prints after `error: ` (it names the file or `<dict>`, the table \
     and the key)."
);

pyo3::create_exception!(
    ridelab,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A run that failed on valid input, e.g. a simulation that diverged (docs/model.md §3); \
     the message is the CLI's, with its `caused by:` lines."
);

pyo3::create_exception!(
    ridelab,
    RidelabWarning,
    pyo3::exceptions::PyUserWarning,
    "What ridelab accepts but that cannot be what was meant (README's warnings table): a \
     wheel that leaves the road, travel of metres, gains sized for another car, samples \
     that are all the nominal plant. The message starts with the warning's code \
     (`wheel_leaves_road: …`) and ends with what to check; the same warnings stay in the \
     results (`indicators[\"warnings\"]`). Filter them with the `warnings` module."
);

/// Emit `warnings` as [`RidelabWarning`]s (`CODE: message (check: …)`), at the caller's
/// line.
fn emit_warnings(py: Python<'_>, warnings: &[ridelab_study::warnings::Warning]) -> PyResult<()> {
    let category = py.get_type::<RidelabWarning>();
    for w in warnings {
        let text = format!("{}: {} (check: {})", w.code, w.message, w.check);
        let text =
            std::ffi::CString::new(text.replace('\0', " ")).expect("no NUL left in the message");
        PyErr::warn(py, category.as_any(), &text, 1)?;
    }
    Ok(())
}

/// The CLI's message for `e`: the error, then one `  caused by: …` line per cause.
pub(crate) fn message(e: &anyhow::Error) -> String {
    let mut s = e.to_string();
    for cause in e.chain().skip(1) {
        s.push_str("\n  caused by: ");
        s.push_str(&cause.to_string());
    }
    s
}

/// `ScenarioError` for bad input (the CLI's exit status 2), else `SimulationError`.
pub(crate) fn py_err(e: anyhow::Error) -> PyErr {
    if ridelab_study::simulate::is_input_error(&e) {
        ScenarioError::new_err(message(&e))
    } else {
        SimulationError::new_err(message(&e))
    }
}

/// `ScenarioError` with the message of `e`.
/// Make the numpy array `a` read-only (anything else is left as it is): results are
/// immutable, so an array handed out twice cannot be changed behind the other's back.
pub(crate) fn freeze(a: &Bound<'_, PyAny>) -> PyResult<()> {
    if a.hasattr("setflags")? {
        let kw = PyDict::new(a.py());
        kw.set_item("write", false)?;
        a.call_method("setflags", (), Some(&kw))?;
    }
    Ok(())
}

/// [`freeze`] every value of `d`.
pub(crate) fn freeze_values(d: &Bound<'_, PyDict>) -> PyResult<()> {
    for (_, v) in d.iter() {
        freeze(&v)?;
    }
    Ok(())
}

/// A fresh deep copy of a stored JSON-like result (dicts, lists, numbers, strings), so
/// that changing what a getter returned does not change the result.
pub(crate) fn fresh<'py>(py: Python<'py>, v: &Py<PyAny>) -> PyResult<Bound<'py, PyAny>> {
    py.import("copy")?.call_method1("deepcopy", (v.bind(py),))
}

pub(crate) fn input_err(e: ridelab_study::InputError) -> PyErr {
    ScenarioError::new_err(e.0)
}

/// An error of `Scenario.replace` (the CLI's `--set` underneath) in Python's words: the
/// changed scenario is "(with replace)", a bad entry is `replace: KEY=VALUE: …`.
pub(crate) fn replace_err(e: ridelab_study::InputError) -> PyErr {
    let m =
        e.0.replace(" (with --unset and --set)", " (with replace)")
            .replace(" (with --set)", " (with replace)")
            .replace(
                "expected TABLE.KEY=VALUE, e.g. controller.k=0.8",
                "expected a key \"TABLE.KEY\" (e.g. {\"controller.k\": 0.8}) or a table's dict \
             (e.g. {\"controller\": {\"k\": 0.8}})",
            );
    ScenarioError::new_err(match m.strip_prefix("--set ") {
        Some(rest) => format!("replace: {rest}"),
        None => m,
    })
}

/// An error of the tuning budget's arguments in Python's words (`pop`, `gen`,
/// `algorithm`, `seed` for the CLI's `--pop`, `--gen`, `--algorithm`, `--seed`).
pub(crate) fn budget_err(e: ridelab_study::InputError) -> PyErr {
    let mut m = e.0;
    for flag in ["pop", "gen", "algorithm", "seed"] {
        m = m.replace(&format!("--{flag}"), flag);
    }
    ScenarioError::new_err(m)
}

/// A seed argument: an integer from 0 to 2⁶⁴ − 1.
pub(crate) fn seed_arg(v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    match v.filter(|v| !v.is_none()) {
        None => Ok(None),
        Some(v) => v.extract::<u64>().map(Some).map_err(|_| {
            ScenarioError::new_err(format!(
                "seed: expected an integer from 0 to 18446744073709551615, found {}",
                v.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        }),
    }
}

/// A JSON value (an `indicators.json` or `compromise.json` document) as Python objects.
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            // serde_json holds no non-finite number
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A TOML value as Python objects (a datetime as its text).
pub(crate) fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use toml::Value;
    Ok(match v {
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(x) => PyFloat::new(py, *x).into_any(),
        Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Table(t) => toml_table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a Python dict.
pub(crate) fn toml_table_to_py<'py>(
    py: Python<'py>,
    t: &toml::Table,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in t {
        d.set_item(k, toml_to_py(py, x)?)?;
    }
    Ok(d)
}

/// `v`, or when it is a numpy array whose data is not aligned for its type (as an array
/// unpickled from a byte buffer can be: Dask's transfers) an aligned copy: Rust reads a
/// numpy array's memory in place, which needs the alignment.
pub(crate) fn aligned<'py>(v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let numpy = v.py().import("numpy")?;
    if v.is_instance(&numpy.getattr("ndarray")?)?
        && !v.getattr("flags")?.getattr("aligned")?.extract::<bool>()?
    {
        return v.call_method0("copy");
    }
    Ok(v.clone())
}

/// The `progress=` of a long call: `None`/`False` (none), a callable `progress(done,
/// total)`, or `True` for a progress bar (`ridelab._progress.Bar`: tqdm's, a widget in a
/// notebook), closed when the call ends, however it ends.
pub(crate) struct Progress {
    callable: Option<Py<PyAny>>,
    bar: bool,
}

impl Progress {
    /// Read `progress=` of a call whose callable is `signature` (for the message); the
    /// bar says `desc` and counts `unit`s.
    pub(crate) fn new(
        py: Python<'_>,
        v: Option<&Bound<'_, PyAny>>,
        signature: &str,
        desc: &str,
        unit: &str,
    ) -> PyResult<Self> {
        let none = Self {
            callable: None,
            bar: false,
        };
        let Some(v) = v.filter(|v| !v.is_none()) else {
            return Ok(none);
        };
        if let Ok(b) = v.cast::<PyBool>() {
            if !b.is_true() {
                return Ok(none);
            }
            let bar = py
                .import("ridelab._progress")?
                .getattr("Bar")?
                .call1((desc, unit))?;
            return Ok(Self {
                callable: Some(bar.unbind()),
                bar: true,
            });
        }
        if !v.is_callable() {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "progress: expected a callable {signature}, True for a progress bar, or None"
            )));
        }
        Ok(Self {
            callable: Some(v.clone().unbind()),
            bar: false,
        })
    }

    /// Report `done` of `total`.
    pub(crate) fn call(&self, py: Python<'_>, done: u64, total: u64) -> PyResult<()> {
        if let Some(f) = &self.callable {
            f.call1(py, (done, total))?;
        }
        Ok(())
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let (true, Some(bar)) = (self.bar, &self.callable) {
            Python::attach(|py| {
                if let Err(e) = bar.call_method0(py, "close") {
                    e.write_unraisable(py, None);
                }
            });
        }
    }
}

/// A Python value as TOML: bool, int, float, str, a list or tuple (or anything with
/// `tolist()`, e.g. a numpy array) and a dict with str keys; numpy scalars through
/// `__index__` or `__float__`. `at` names the value in the error.
pub(crate) fn py_to_toml(v: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    use toml::Value;
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Boolean(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(Value::Integer).map_err(|_| {
            ScenarioError::new_err(format!(
                "{at}: the integer {v} is out of range (an integer within ±9.2e18)"
            ))
        });
    }
    if let Ok(x) = v.cast::<PyFloat>() {
        return Ok(Value::Float(x.value()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(Value::Table(py_dict_to_toml(d, at)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .enumerate()
            .map(|(i, x)| py_to_toml(&x?, &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    if v.hasattr("tolist")? {
        let plain = v.call_method0("tolist")?;
        if !plain.is(v) {
            return py_to_toml(&plain, at);
        }
    }
    if v.hasattr("__index__")? {
        if let Ok(i) = v.call_method0("__index__").and_then(|i| i.extract::<i64>()) {
            return Ok(Value::Integer(i));
        }
    }
    if v.hasattr("__float__")? {
        return Ok(Value::Float(v.extract::<f64>()?));
    }
    Err(ScenarioError::new_err(format!(
        "{at}: a {} has no TOML form; expected a number, a string, a bool, a list or a dict",
        v.get_type().name()?
    )))
}

/// A Python dict (str keys) as a TOML table.
pub(crate) fn py_dict_to_toml(d: &Bound<'_, PyDict>, at: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, x) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            ScenarioError::new_err(format!(
                "{at}: the keys of a table must be strings, found {k}"
            ))
        })?;
        let here = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        t.insert(key, py_to_toml(&x, &here)?);
    }
    Ok(t)
}

/// The number of threads of ``threads=``: all cores when Python gives none, at most the
/// machine's cores, 0 an error — as the CLI's `--threads`
/// ([`ridelab_study::progress::thread_count`]).
pub(crate) fn threads_or_all(threads: Option<i64>) -> PyResult<usize> {
    let threads = match threads {
        Some(n) if n < 0 => {
            return Err(ScenarioError::new_err(format!(
                "threads: expected a number of threads ≥ 1 (None for every core), found {n}"
            )))
        }
        Some(n) => Some(usize::try_from(n).unwrap_or(usize::MAX)),
        None => None,
    };
    ridelab_study::progress::thread_count(threads, "threads").map_err(input_err)
}

/// A list of names (`objectives`, `controllers`): a list or tuple of str, or one str.
pub(crate) fn names_arg(
    value: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Option<Vec<String>>> {
    let Some(v) = value.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if let Ok(one) = v.extract::<String>() {
        return Ok(Some(vec![one]));
    }
    v.extract::<Vec<String>>().map(Some).map_err(|_| {
        ScenarioError::new_err(format!(
            "{what}: expected a list of names (or one name), found {}",
            v.get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })
}

/// ridelab: design and tune active suspension controllers (docs/model.md).
///
/// Scenarios, one simulation, batch evaluation of candidates on all threads (the GIL
/// released) and the tune command, over the same Rust core as the `ridelab` binary.
#[pymodule]
fn _ridelab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // load NumPy's C API now, not inside the first call (a Ctrl-C there left the capsule
    // half-read and every later array call panicking)
    let _ = numpy::PyArray1::<f64>::zeros(py, 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("RidelabWarning", py.get_type::<RidelabWarning>())?;
    m.add(
        "INDICATOR_NAMES",
        PyTuple::new(py, ridelab_study::scenario::INDICATOR_NAMES)?,
    )?;
    m.add(
        "TRACE_COLUMNS",
        PyTuple::new(
            py,
            ridelab_study::output::TRACE_COLUMNS
                .iter()
                .map(|(name, unit)| (*name, *unit)),
        )?,
    )?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<evaluate::Evaluator>()?;
    m.add_class::<evaluate::Evaluation>()?;
    m.add_class::<tune::TuneResult>()?;
    m.add_class::<robustness::RobustnessResult>()?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(tune::tune, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::robustness, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::frequency, m)?)?;
    Ok(())
}
