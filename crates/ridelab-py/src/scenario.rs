//! `ridelab.Scenario`: a validated scenario (docs/model.md §7) and where it came from, so
//! that `replace` is the CLI's `--set` on the same source.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::{input_err, py_dict_to_toml, py_to_toml, toml_table_to_py, ScenarioError};

/// The name of a scenario built from a dict, in messages and as its `source`.
const DICT: &str = "<dict>";

/// Where a scenario's text came from.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Origin {
    /// The embedded paper scenario (an empty file).
    Paper,
    /// Text read from a file (`name` its path, `dir` its folder) or written from a dict
    /// (`name` is `<dict>`).
    Text {
        text: String,
        name: String,
        dir: Option<PathBuf>,
    },
}

/// A validated ridelab scenario (docs/model.md §7): the vehicle, road, disturbance,
/// controller, actuator, sensors, sampling, tuning and uncertainty tables, every key
/// defaulted to the paper scenario (§2).
///
/// Build one with ``Scenario.paper()``, ``Scenario.from_toml(path)`` or
/// ``Scenario.from_dict(d)``; ``replace({"controller.k1": 2.0})`` gives a changed copy,
/// checked like the CLI's ``--set``. Bad input raises ``ScenarioError`` with the CLI's
/// message. Scenarios are immutable, compare equal when they describe the same runs, and
/// pickle (for Dask) as their source text and overrides.
#[pyclass(module = "ridelab", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) inner: ridelab_study::Scenario,
    origin: Origin,
    /// `TABLE.KEY=VALUE` overrides applied to the origin, in order.
    overrides: Vec<String>,
}

impl Scenario {
    fn build(origin: Origin, overrides: Vec<String>) -> Result<Self, ridelab_study::InputError> {
        let inner = match &origin {
            Origin::Paper => ridelab_study::Scenario::load_with(None, &overrides)?,
            // text from a dict
            Origin::Text { text, name, dir } if name == DICT => {
                ridelab_study::Scenario::parse_with(text, name, dir.as_deref(), &overrides)?
            }
            // text read from the file `name`
            Origin::Text { text, name, .. } => {
                ridelab_study::Scenario::parse_file(text, Path::new(name), &overrides)?
            }
        };
        Ok(Self {
            inner,
            origin,
            overrides,
        })
    }

    /// The same source with more `TABLE.KEY=VALUE` overrides (as repeated `--set`).
    pub(crate) fn with_overrides(
        &self,
        more: &[String],
    ) -> Result<Self, ridelab_study::InputError> {
        let mut overrides = self.overrides.clone();
        overrides.extend_from_slice(more);
        Self::build(self.origin.clone(), overrides)
    }
}

/// `TABLE.KEY=VALUE` for `key` and a Python value, in TOML syntax (the CLI's `--set`).
pub(crate) fn override_string(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let v = py_to_toml(value, key)?;
    Ok(format!("{key}={v}"))
}

/// `replace`'s changes as `TABLE.KEY=VALUE` overrides, in order: a dict under a key is
/// that table's keys (`{"controller": {"k": 0.8}}` is `controller.k=0.8`).
fn flatten_changes(
    changes: &Bound<'_, PyDict>,
    prefix: &str,
    out: &mut Vec<String>,
) -> PyResult<()> {
    for (k, v) in changes.iter() {
        let key = format!("{prefix}{}", k.extract::<String>()?);
        match v.cast::<PyDict>() {
            Ok(table) => flatten_changes(table, &format!("{key}."), out)?,
            Err(_) => out.push(override_string(&key, &v)?),
        }
    }
    Ok(())
}

#[pymethods]
impl Scenario {
    /// The embedded paper scenario (docs/model.md §2): the default bump over 10 s, the
    /// 1 N, 1 Hz disturbance, the super-twisting controller with the paper's gains
    /// (k1 = 1.43, k2 = 9.69), Ts = 1 ms. The same as an empty file.
    #[staticmethod]
    fn paper() -> Self {
        Self::build(Origin::Paper, vec![]).expect("the paper scenario is valid")
    }

    /// Read and validate a scenario file (TOML, docs/model.md §7), as ``ridelab simulate
    /// PATH`` does; a csv road's path is relative to the file's folder.
    ///
    /// Raises ScenarioError with the CLI's message (it names the file, the table and the
    /// key) for an unreadable file or bad content.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let Ok(text) = std::fs::read_to_string(&path) else {
            // the CLI's message for an unreadable file
            return Err(match ridelab_study::Scenario::load(&path) {
                Err(e) => input_err(e),
                Ok(_) => ScenarioError::new_err(format!(
                    "{}: cannot read the scenario file",
                    path.display()
                )),
            });
        };
        let origin = Origin::Text {
            text,
            name: path.display().to_string(),
            // as `Scenario::load_with`: the folder of the path as given
            dir: Some(path.parent().map(Path::to_path_buf).unwrap_or_default()),
        };
        Self::build(origin, vec![]).map_err(input_err)
    }

    /// A scenario from a dict of tables, as a TOML file would hold them, e.g.
    /// ``{"controller": {"kind": "smc", "k": 0.8}, "simulation": {"duration": 5.0}}``;
    /// missing tables and keys take the paper's defaults. Messages name the source
    /// ``<dict>``; a csv road's relative path is taken from the working directory of this
    /// call, once: the scenario and its copies (``replace``, pickles) keep reading that file
    /// when the working directory changes.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table = py_dict_to_toml(d, "")?;
        let text =
            toml::to_string(&table).map_err(|e| ScenarioError::new_err(format!("<dict>: {e}")))?;
        let dir = std::env::current_dir().map_err(|e| {
            ScenarioError::new_err(format!("<dict>: cannot read the working directory: {e}"))
        })?;
        let origin = Origin::Text {
            text,
            name: DICT.into(),
            dir: Some(dir),
        };
        Self::build(origin, vec![]).map_err(input_err)
    }

    /// A copy with keys replaced, ``{"TABLE.KEY": value, ...}``, applied in order after
    /// the earlier replacements and checked like the file's own keys: the CLI's
    /// ``--set TABLE.KEY=VALUE`` (values written in TOML syntax from Python's bool, int,
    /// float, str, list and dict). E.g. ``s.replace({"controller.kind": "smc",
    /// "controller.k": 0.8})``; a table's dict is its keys, ``{"controller": {"kind":
    /// "smc", "k": 0.8}}`` the same.
    fn replace(&self, changes: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut more = Vec::new();
        flatten_changes(changes, "", &mut more)?;
        self.with_overrides(&more).map_err(crate::replace_err)
    }

    /// The scenario with every default filled in, as TOML that reads back to an equal
    /// scenario (units in comments): what ``ridelab check`` prints.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The resolved scenario as a dict of tables (``to_toml()`` read back):
    /// ``Scenario.from_dict(s.to_dict()) == s``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t: toml::Table = self
            .inner
            .to_toml()
            .parse()
            .map_err(|e| ScenarioError::new_err(format!("to_toml: {e}")))?;
        toml_table_to_py(py, &t)
    }

    /// The file it was read from, ``"<dict>"``, or None for the paper scenario.
    #[getter]
    fn source(&self) -> Option<String> {
        match self.inner.source() {
            Some(p) => Some(p.display().to_string()),
            // text from a dict: its name, `<dict>`
            None => self.inner.text_name().map(str::to_string),
        }
    }

    /// The ``TABLE.KEY=VALUE`` overrides applied to the source, in order.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// The controller's kind: passive, smc, hosmc, skyhook or lqr (docs/model.md §4, §12).
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.controller().kind().name()
    }

    /// The controller's parameters, ``{name: value}`` in their units (docs/model.md §4).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let gains = ridelab_study::simulate::gains(self.inner.controller());
        let gains = serde_json::to_value(gains).expect("gains serialise to JSON");
        crate::json_to_py(py, &gains)
    }

    /// Sample time Ts (s), docs/model.md §3.
    #[getter]
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }

    /// Duration (s), docs/model.md §3.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// Number of samples n = duration/Ts + 1.
    #[getter]
    fn samples(&self) -> usize {
        (self.inner.duration() / self.inner.sample_time()).round() as usize + 1
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Scenario>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.inner.to_toml().hash(&mut h);
        h.finish()
    }

    fn __repr__(&self) -> String {
        let src = match &self.origin {
            Origin::Paper => "Scenario.paper()".to_string(),
            Origin::Text { name, .. } if name == DICT => "Scenario.from_dict(...)".into(),
            Origin::Text { name, .. } => format!("Scenario.from_toml({name:?})"),
        };
        let mut s = src;
        if !self.overrides.is_empty() {
            s += &format!(".replace({:?})", self.overrides);
        }
        format!(
            "<{s}: {} on {} s at Ts = {} s>",
            self.controller(),
            self.inner.duration(),
            self.inner.sample_time()
        )
    }

    /// Pickling: the source text and the overrides (a csv road is read again from its
    /// path where the scenario is unpickled).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let (text, name, dir) = match &me.origin {
            Origin::Paper => (None, None, None),
            Origin::Text { text, name, dir } => (
                Some(text.clone()),
                Some(name.clone()),
                dir.as_ref().map(|d| d.display().to_string()),
            ),
        };
        let restore = py
            .import("ridelab._ridelab")?
            .getattr("Scenario")?
            .getattr("_restore")?;
        let args = (text, name, dir, me.overrides.clone()).into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    /// Rebuild a pickled scenario (see ``__reduce__``).
    #[staticmethod]
    fn _restore(
        text: Option<String>,
        name: Option<String>,
        dir: Option<String>,
        overrides: Vec<String>,
    ) -> PyResult<Self> {
        let origin = match (text, name) {
            (Some(text), Some(name)) => Origin::Text {
                text,
                name,
                dir: dir.map(PathBuf::from),
            },
            _ => Origin::Paper,
        };
        Self::build(origin, overrides).map_err(input_err)
    }
}
