//! Scenario files (docs/model.md §7): TOML, every field defaulted to the paper scenario, read
//! once into a validated [`Scenario`].
//!
//! Reading is strict: an unknown key, a wrong type, a non-finite or non-physical value
//! is an [`InputError`] naming the file, the table, the key and what was expected.
//!
//! ```toml
//! [vehicle]      # sprung_mass (kg), unsprung_mass (kg), suspension_stiffness (N/m),
//!                # suspension_damping (N·s/m), tire_stiffness (N/m), tire_damping (N·s/m)
//! [road]         # kind = "bump" (height m, start s, length s) | "flat" | "sine" (amplitude m,
//!                # frequency Hz) | "step" (height m, start s) | "csv" (path) | "iso8608"
//!                # (class, speed m/s, seed, harmonics, min/max_spatial_frequency cycle/m)
//! [disturbance]  # kind = "sine" | "none", amplitude (N), frequency (Hz)
//! [controller]   # kind = "passive" | "smc" | "hosmc", alpha (1/s), k, k1, k2,
//!                # switching = "sign" | "sat" | "sigmoid", boundary_layer (m/s)
//! [simulation]   # duration (s), sample_time (s)
//! [tuning]       # population, generations, seed, stability_constraint, disturbance_bound (N),
//!                # algorithm = "nsga2" | "nsga3", [tuning.bounds] k, k1, k2, alpha = [lo, hi]
//! ```

use std::fmt;
use std::path::{Path, PathBuf};

use ridelab_control::{
    stability, AnyController, NominalModel, Passive, Smc, Stability, SuperTwisting, Switching,
};
use ridelab_model::road::{Bump, Iso8608, IsoClass, IsoSettings, Table};
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::Simulator;
use toml::Value;

/// Bad input: the message names the file, the key and what was expected.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Controller kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// `ū = 0`.
    Passive,
    /// First-order SMC.
    Smc,
    /// Super-twisting SMC with equivalent control.
    Hosmc,
}

impl ControllerKind {
    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Smc => "smc",
            Self::Hosmc => "hosmc",
        }
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "passive" => Some(Self::Passive),
            "smc" => Some(Self::Smc),
            "hosmc" => Some(Self::Hosmc),
            _ => None,
        }
    }
}

/// The `[controller]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// Sliding-surface slope `α` (1/s).
    pub alpha: f64,
    /// SMC gain `k` (m/s²).
    pub k: f64,
    /// Super-twisting gain `k1`.
    pub k1: f64,
    /// Super-twisting gain `k2` (m/s³).
    pub k2: f64,
    /// SMC switching function.
    pub switching: Switching,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self {
            kind: ControllerKind::Hosmc,
            alpha: 10.0,
            k: 0.55,
            k1: 1.43,
            k2: 9.69,
            switching: Switching::Sign,
        }
    }
}

/// Default boundary layer `ε` (m/s) of the `sat` and `sigmoid` switching functions.
pub const DEFAULT_BOUNDARY_LAYER: f64 = 0.01;

/// The road as written in the file (for printing the resolved scenario).
#[derive(Clone, Debug, PartialEq)]
pub enum RoadSpec {
    /// `kind = "flat"`.
    Flat,
    /// `kind = "bump"`.
    Bump {
        /// m
        height: f64,
        /// s
        start: f64,
        /// s
        length: f64,
    },
    /// `kind = "sine"`.
    Sine {
        /// m
        amplitude: f64,
        /// Hz
        frequency: f64,
    },
    /// `kind = "step"`.
    Step {
        /// m
        height: f64,
        /// s
        start: f64,
    },
    /// `kind = "csv"`, `path` as written and as resolved.
    Csv {
        /// As written in the file.
        path: String,
        /// Resolved against the scenario's folder.
        resolved: PathBuf,
    },
    /// `kind = "iso8608"`.
    Iso8608(IsoSettings),
}

/// The `[tuning]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct TuningSpec {
    /// Population size (`None`: the algorithm's default, 100 for NSGA-II).
    pub population: Option<usize>,
    /// Number of generations.
    pub generations: usize,
    /// RNG seed.
    pub seed: u64,
    /// Whether the stability conditions of docs/model.md §4 are constraints.
    pub stability_constraint: bool,
    /// Disturbance force bound `D` (N) for the stability conditions.
    pub disturbance_bound: f64,
    /// `"nsga2"`, `"nsga3"` or `"gamultiobj"`.
    pub algorithm: String,
    /// Bounds of `k` (SMC).
    pub k: (f64, f64),
    /// Bounds of `k1` (HOSMC).
    pub k1: (f64, f64),
    /// Bounds of `k2` (HOSMC).
    pub k2: (f64, f64),
    /// Bounds of `α` when it is a decision variable.
    pub alpha: Option<(f64, f64)>,
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Where it came from (`None`: the embedded paper scenario).
    pub source: Option<PathBuf>,
    /// Plant parameters.
    pub vehicle: QuarterCarParams,
    /// The road as specified.
    pub road_spec: RoadSpec,
    /// The road.
    pub road: Road,
    /// The disturbance.
    pub disturbance: Disturbance,
    /// The controller.
    pub controller: ControllerSpec,
    /// Duration (s).
    pub duration: f64,
    /// Sample time `Ts` (s).
    pub sample_time: f64,
    /// Tuning settings.
    pub tuning: TuningSpec,
}

/// A TOML table being read: tracks which keys were used, so that leftovers are errors.
struct Reader<'a> {
    file: &'a str,
    table: String,
    map: toml::Table,
}

impl<'a> Reader<'a> {
    fn new(file: &'a str, table: &str, value: Option<Value>) -> Result<Self, InputError> {
        let map = match value {
            None => toml::Table::new(),
            Some(Value::Table(t)) => t,
            Some(other) => {
                return Err(InputError(format!(
                    "{file}: `{table}` must be a table, found {}",
                    type_name(&other)
                )))
            }
        };
        Ok(Self {
            file,
            table: table.to_string(),
            map,
        })
    }

    fn err(&self, key: &str, what: impl fmt::Display) -> InputError {
        InputError(format!("{}: [{}] {key}: {what}", self.file, self.table))
    }

    fn table_err(&self, what: impl fmt::Display) -> InputError {
        InputError(format!("{}: [{}]: {what}", self.file, self.table))
    }

    fn take(&mut self, key: &str) -> Option<Value> {
        self.map.remove(key)
    }

    fn number(&mut self, key: &str, default: f64, unit: &str) -> Result<f64, InputError> {
        match self.take(key) {
            None => Ok(default),
            Some(v) => {
                let x = match v {
                    Value::Float(x) => x,
                    Value::Integer(i) => i as f64,
                    other => {
                        return Err(self.err(
                            key,
                            format!("expected a number ({unit}), found {}", type_name(&other)),
                        ))
                    }
                };
                if !x.is_finite() {
                    return Err(
                        self.err(key, format!("expected a finite number ({unit}), found {x}"))
                    );
                }
                Ok(x)
            }
        }
    }

    fn positive(&mut self, key: &str, default: f64, unit: &str) -> Result<f64, InputError> {
        let x = self.number(key, default, unit)?;
        if x <= 0.0 {
            return Err(self.err(key, format!("expected a number > 0 ({unit}), found {x}")));
        }
        Ok(x)
    }

    fn non_negative(&mut self, key: &str, default: f64, unit: &str) -> Result<f64, InputError> {
        let x = self.number(key, default, unit)?;
        if x < 0.0 {
            return Err(self.err(key, format!("expected a number >= 0 ({unit}), found {x}")));
        }
        Ok(x)
    }

    fn integer(&mut self, key: &str, default: u64, min: u64) -> Result<u64, InputError> {
        match self.take(key) {
            None => Ok(default),
            Some(Value::Integer(i)) if i >= min as i64 => Ok(i as u64),
            Some(Value::Integer(i)) => {
                Err(self.err(key, format!("expected an integer >= {min}, found {i}")))
            }
            Some(other) => Err(self.err(
                key,
                format!("expected an integer >= {min}, found {}", type_name(&other)),
            )),
        }
    }

    fn boolean(&mut self, key: &str, default: bool) -> Result<bool, InputError> {
        match self.take(key) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(b),
            Some(other) => Err(self.err(
                key,
                format!("expected true or false, found {}", type_name(&other)),
            )),
        }
    }

    fn string(
        &mut self,
        key: &str,
        default: Option<&str>,
        expected: &str,
    ) -> Result<String, InputError> {
        match self.take(key) {
            None => match default {
                Some(d) => Ok(d.to_string()),
                None => Err(self.err(key, format!("missing; expected {expected}"))),
            },
            Some(Value::String(s)) => Ok(s),
            Some(other) => Err(self.err(
                key,
                format!("expected {expected}, found {}", type_name(&other)),
            )),
        }
    }

    fn choice(&mut self, key: &str, default: &str, allowed: &[&str]) -> Result<String, InputError> {
        let expected = allowed
            .iter()
            .map(|a| format!("\"{a}\""))
            .collect::<Vec<_>>()
            .join(" | ");
        let s = self.string(key, Some(default), &expected)?;
        if !allowed.contains(&s.as_str()) {
            return Err(self.err(key, format!("expected {expected}, found \"{s}\"")));
        }
        Ok(s)
    }

    fn range(
        &mut self,
        key: &str,
        default: Option<(f64, f64)>,
    ) -> Result<Option<(f64, f64)>, InputError> {
        let Some(v) = self.take(key) else {
            return Ok(default);
        };
        let bad = |r: &Self| r.err(key, "expected [lower, upper] with finite lower < upper");
        let Value::Array(a) = v else {
            return Err(bad(self));
        };
        let nums: Vec<f64> = a
            .iter()
            .filter_map(|x| match x {
                Value::Float(f) => Some(*f),
                Value::Integer(i) => Some(*i as f64),
                _ => None,
            })
            .collect();
        if nums.len() != 2
            || a.len() != 2
            || !nums.iter().all(|x| x.is_finite())
            || nums[0] >= nums[1]
        {
            return Err(bad(self));
        }
        Ok(Some((nums[0], nums[1])))
    }

    /// Every key must have been used.
    fn finish(&self, allowed: &[&str]) -> Result<(), InputError> {
        if let Some(key) = self.map.keys().next() {
            let hint = if allowed.is_empty() {
                "this table takes no keys".to_string()
            } else {
                format!("expected one of: {}", allowed.join(", "))
            };
            return Err(InputError(format!(
                "{}: [{}]: unknown key `{key}`; {hint}",
                self.file, self.table
            )));
        }
        Ok(())
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a datetime",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

const TABLES: &[&str] = &[
    "vehicle",
    "road",
    "disturbance",
    "controller",
    "simulation",
    "tuning",
];

fn parse_toml(text: &str, file: &str) -> Result<toml::Table, InputError> {
    text.parse()
        .map_err(|e: toml::de::Error| InputError(format!("{file}: invalid TOML: {e}")))
}

/// Apply one `--set table.key=VALUE` to the raw scenario table.
fn apply_override(root: &mut toml::Table, o: &str) -> Result<(), InputError> {
    let bad = |why: &str| InputError(format!("--set {o}: {why}"));
    let (path, value) = o
        .split_once('=')
        .ok_or_else(|| bad("expected TABLE.KEY=VALUE, e.g. controller.k=0.8"))?;
    let keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    if keys.len() < 2 || keys.iter().any(|k| k.is_empty()) {
        return Err(bad("expected TABLE.KEY=VALUE, e.g. controller.k=0.8"));
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(value.to_string()));
    let mut table = root;
    for k in &keys[..keys.len() - 1] {
        let entry = table
            .entry(k.to_string())
            .or_insert_with(|| Value::Table(toml::Table::new()));
        table = match entry {
            Value::Table(t) => t,
            _ => return Err(bad(&format!("`{k}` is not a table"))),
        };
    }
    table.insert(keys[keys.len() - 1].to_string(), parsed);
    Ok(())
}

impl Scenario {
    /// The embedded paper scenario (docs/model.md §2): an empty file.
    pub fn paper() -> Self {
        Self::parse("", "<embedded paper scenario>", None).expect("the empty scenario is valid")
    }

    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        Self::load_with(Some(path), &[])
    }

    /// Load `path`, or the paper scenario if `None`.
    pub fn load_or_paper(path: Option<&Path>) -> Result<Self, InputError> {
        Self::load_with(path, &[])
    }

    /// Load `path` (or the paper scenario if `None`) with `overrides`, each
    /// `table.key=VALUE` (`VALUE` in TOML syntax; a bare word is taken as a string), applied
    /// before validation, so they are checked like the file's own keys.
    pub fn load_with(path: Option<&Path>, overrides: &[String]) -> Result<Self, InputError> {
        let (text, name, dir) = match path {
            Some(p) => {
                let name = p.display().to_string();
                let text = std::fs::read_to_string(p).map_err(|e| {
                    InputError(format!("{name}: cannot read the scenario file: {e}"))
                })?;
                (
                    text,
                    name,
                    Some(p.parent().map(Path::to_path_buf).unwrap_or_default()),
                )
            }
            None => (String::new(), "<embedded paper scenario>".to_string(), None),
        };
        let mut root = parse_toml(&text, &name)?;
        let name = if overrides.is_empty() {
            name
        } else {
            format!("{name} (with --set)")
        };
        for o in overrides {
            apply_override(&mut root, o)?;
        }
        let mut s = Self::from_table(root, &name, dir.as_deref())?;
        s.source = path.map(Path::to_path_buf);
        Ok(s)
    }

    /// Parse scenario text; `dir` resolves a csv road's relative path.
    pub fn parse(text: &str, file: &str, dir: Option<&Path>) -> Result<Self, InputError> {
        Self::from_table(parse_toml(text, file)?, file, dir)
    }

    /// Validate a parsed scenario table.
    fn from_table(
        mut root: toml::Table,
        file: &str,
        dir: Option<&Path>,
    ) -> Result<Self, InputError> {
        if let Some(key) = root.keys().find(|k| !TABLES.contains(&k.as_str())) {
            return Err(InputError(format!(
                "{file}: unknown top-level key `{key}`; expected the tables {}",
                TABLES
                    .iter()
                    .map(|t| format!("[{t}]"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }

        // [vehicle]
        let mut r = Reader::new(file, "vehicle", root.remove("vehicle"))?;
        let p = QuarterCarParams::PAPER;
        let vehicle = QuarterCarParams {
            sprung_mass: r.positive("sprung_mass", p.sprung_mass, "kg")?,
            unsprung_mass: r.positive("unsprung_mass", p.unsprung_mass, "kg")?,
            suspension_stiffness: r.non_negative(
                "suspension_stiffness",
                p.suspension_stiffness,
                "N/m",
            )?,
            suspension_damping: r.non_negative(
                "suspension_damping",
                p.suspension_damping,
                "N·s/m",
            )?,
            tire_stiffness: r.non_negative("tire_stiffness", p.tire_stiffness, "N/m")?,
            tire_damping: r.non_negative("tire_damping", p.tire_damping, "N·s/m")?,
        };
        r.finish(&[
            "sprung_mass",
            "unsprung_mass",
            "suspension_stiffness",
            "suspension_damping",
            "tire_stiffness",
            "tire_damping",
        ])?;

        // [road]
        let mut r = Reader::new(file, "road", root.remove("road"))?;
        let kind = r.choice(
            "kind",
            "bump",
            &["flat", "bump", "sine", "step", "csv", "iso8608"],
        )?;
        let model_err = |r: &Reader, e: ridelab_model::ModelError| r.table_err(e);
        let (road_spec, road) = match kind.as_str() {
            "flat" => {
                r.finish(&["kind"])?;
                (RoadSpec::Flat, Road::Flat)
            }
            "bump" => {
                let height = r.number("height", 0.02, "m")?;
                let start = r.non_negative("start", 1.0, "s")?;
                let length = r.positive("length", 0.25, "s")?;
                r.finish(&["kind", "height", "start", "length"])?;
                let b = Bump::new(height, start, length).map_err(|e| model_err(&r, e))?;
                (
                    RoadSpec::Bump {
                        height,
                        start,
                        length,
                    },
                    Road::Bump(b),
                )
            }
            "sine" => {
                let amplitude = r.number("amplitude", 0.01, "m")?;
                let frequency = r.non_negative("frequency", 1.0, "Hz")?;
                r.finish(&["kind", "amplitude", "frequency"])?;
                let road = Road::sine(amplitude, frequency).map_err(|e| model_err(&r, e))?;
                (
                    RoadSpec::Sine {
                        amplitude,
                        frequency,
                    },
                    road,
                )
            }
            "step" => {
                let height = r.number("height", 0.02, "m")?;
                let start = r.non_negative("start", 1.0, "s")?;
                r.finish(&["kind", "height", "start"])?;
                let road = Road::step(height, start).map_err(|e| model_err(&r, e))?;
                (RoadSpec::Step { height, start }, road)
            }
            "csv" => {
                let path = r.string(
                    "path",
                    None,
                    "a path to a CSV file (relative to the scenario's folder)",
                )?;
                r.finish(&["kind", "path"])?;
                let resolved = match dir {
                    Some(d) => d.join(&path),
                    None => PathBuf::from(&path),
                };
                let text = std::fs::read_to_string(&resolved).map_err(|e| {
                    r.err(
                        "path",
                        format!("cannot read the road file {}: {e}", resolved.display()),
                    )
                })?;
                let table = Table::parse_csv(&text).map_err(|e| {
                    InputError(format!(
                        "{}: {e} (road file named by [road] path in {file})",
                        resolved.display()
                    ))
                })?;
                (RoadSpec::Csv { path, resolved }, Road::Table(table))
            }
            "iso8608" => {
                let d = IsoSettings::default();
                let class_s = r.choice("class", "C", &["A", "B", "C", "D", "E", "F", "G", "H"])?;
                let settings = IsoSettings {
                    class: IsoClass::parse(&class_s).expect("validated"),
                    speed: r.positive("speed", d.speed, "m/s")?,
                    seed: r.integer("seed", d.seed, 0)?,
                    harmonics: r.integer("harmonics", d.harmonics as u64, 1)? as usize,
                    min_spatial_frequency: r.positive(
                        "min_spatial_frequency",
                        d.min_spatial_frequency,
                        "cycle/m",
                    )?,
                    max_spatial_frequency: r.positive(
                        "max_spatial_frequency",
                        d.max_spatial_frequency,
                        "cycle/m",
                    )?,
                };
                if settings.max_spatial_frequency <= settings.min_spatial_frequency {
                    return Err(r.err(
                        "max_spatial_frequency",
                        "expected a number > min_spatial_frequency",
                    ));
                }
                if settings.harmonics > 100_000 {
                    return Err(r.err("harmonics", "expected at most 100000"));
                }
                r.finish(&[
                    "kind",
                    "class",
                    "speed",
                    "seed",
                    "harmonics",
                    "min_spatial_frequency",
                    "max_spatial_frequency",
                ])?;
                let road = Iso8608::new(settings).map_err(|e| model_err(&r, e))?;
                (RoadSpec::Iso8608(settings), Road::Iso8608(road))
            }
            _ => unreachable!("validated by choice"),
        };

        // [disturbance]
        let mut r = Reader::new(file, "disturbance", root.remove("disturbance"))?;
        let kind = r.choice("kind", "sine", &["sine", "none"])?;
        let disturbance = if kind == "none" {
            r.finish(&["kind"])?;
            Disturbance::None
        } else {
            let amplitude = r.number("amplitude", 1.0, "N")?;
            let frequency = r.non_negative("frequency", 1.0, "Hz")?;
            r.finish(&["kind", "amplitude", "frequency"])?;
            Disturbance::sine(amplitude, frequency).map_err(|e| r.table_err(e))?
        };

        // [controller]
        let mut r = Reader::new(file, "controller", root.remove("controller"))?;
        let d = ControllerSpec::default();
        let kind = r.choice("kind", d.kind.name(), &["passive", "smc", "hosmc"])?;
        let alpha = r.positive("alpha", d.alpha, "1/s")?;
        let k = r.non_negative("k", d.k, "m/s²")?;
        let k1 = r.non_negative("k1", d.k1, "m^½/s^1.5")?;
        let k2 = r.non_negative("k2", d.k2, "m/s³")?;
        let sw = r.choice("switching", "sign", &["sign", "sat", "sigmoid"])?;
        let has_layer = r.map.contains_key("boundary_layer");
        let boundary_layer = r.positive("boundary_layer", DEFAULT_BOUNDARY_LAYER, "m/s")?;
        if has_layer && sw == "sign" {
            return Err(r.err(
                "boundary_layer",
                "only applies with switching = \"sat\" or \"sigmoid\"; remove it or choose one of those",
            ));
        }
        r.finish(&[
            "kind",
            "alpha",
            "k",
            "k1",
            "k2",
            "switching",
            "boundary_layer",
        ])?;
        let switching = match sw.as_str() {
            "sign" => Switching::Sign,
            "sat" => Switching::Saturation { boundary_layer },
            _ => Switching::Sigmoid { boundary_layer },
        };
        let controller = ControllerSpec {
            kind: ControllerKind::parse(&kind).expect("validated"),
            alpha,
            k,
            k1,
            k2,
            switching,
        };

        // [simulation]
        let mut r = Reader::new(file, "simulation", root.remove("simulation"))?;
        let duration = r.positive("duration", 10.0, "s")?;
        let sample_time = r.positive("sample_time", 1e-3, "s")?;
        if let Err(e) = ridelab_sim::sample_count(duration, sample_time) {
            let key = match e {
                ridelab_sim::SimError::SampleTime(_) => "sample_time",
                _ => "duration",
            };
            return Err(r.err(key, e));
        }
        r.finish(&["duration", "sample_time"])?;

        // [tuning]
        let mut r = Reader::new(file, "tuning", root.remove("tuning"))?;
        let population = match r.map.contains_key("population") {
            true => Some(r.integer("population", 100, 4)? as usize),
            false => None,
        };
        let generations = r.integer("generations", 100, 1)? as usize;
        let seed = r.integer("seed", 1, 0)?;
        let stability_constraint = r.boolean("stability_constraint", false)?;
        let disturbance_bound = r.non_negative("disturbance_bound", disturbance.bound(), "N")?;
        let algorithm = r.choice("algorithm", "nsga2", &["nsga2", "nsga3", "gamultiobj"])?;
        let bounds = r.take("bounds");
        r.finish(&[
            "population",
            "generations",
            "seed",
            "stability_constraint",
            "disturbance_bound",
            "algorithm",
            "bounds",
        ])?;
        let mut b = Reader::new(file, "tuning.bounds", bounds)?;
        let kb = b.range("k", Some((0.0, 5.0)))?.expect("default");
        let k1b = b.range("k1", Some((0.0, 10.0)))?.expect("default");
        let k2b = b.range("k2", Some((0.0, 50.0)))?.expect("default");
        let alphab = b.range("alpha", None)?;
        if let Some((lo, _)) = alphab {
            if lo <= 0.0 {
                return Err(b.err("alpha", "the lower bound must be > 0 (α > 0 for stability)"));
            }
        }
        for (key, (lo, _)) in [("k", kb), ("k1", k1b), ("k2", k2b)] {
            if lo < 0.0 {
                return Err(b.err(key, "the lower bound must be >= 0"));
            }
        }
        b.finish(&["k", "k1", "k2", "alpha"])?;
        let tuning = TuningSpec {
            population,
            generations,
            seed,
            stability_constraint,
            disturbance_bound,
            algorithm,
            k: kb,
            k1: k1b,
            k2: k2b,
            alpha: alphab,
        };

        Ok(Self {
            source: None,
            vehicle,
            road_spec,
            road,
            disturbance,
            controller,
            duration,
            sample_time,
            tuning,
        })
    }

    /// The plant.
    pub fn car(&self) -> QuarterCar {
        QuarterCar::new(self.vehicle).expect("validated on load")
    }

    /// The controller's nominal model (the plant's own parameters).
    pub fn nominal_model(&self) -> NominalModel {
        NominalModel {
            sprung_mass: self.vehicle.sprung_mass,
            suspension_stiffness: self.vehicle.suspension_stiffness,
            suspension_damping: self.vehicle.suspension_damping,
        }
    }

    /// The simulator for this scenario (discretisation and inputs prepared once),
    /// without the ISO 2631 comfort filter (the comfort indicators read NaN).
    pub fn simulator(&self) -> Simulator {
        self.simulator_with(false)
    }

    /// The simulator, with the ISO 2631-1 `Wk` filter of the sprung acceleration when
    /// `comfort` (for `a_w` and the comfort indicators; costs about twice the plain loop).
    pub fn simulator_with(&self, comfort: bool) -> Simulator {
        let config = ridelab_sim::LoopConfig {
            comfort: comfort.then(ridelab_sim::LinearFilter::iso2631_wk),
            ..Default::default()
        };
        Simulator::build(
            self.car(),
            &self.road,
            &self.disturbance,
            self.sample_time,
            self.duration,
            &config,
        )
        .expect("validated on load")
    }

    /// Build a controller from `spec` on this scenario's plant.
    pub fn build_controller(&self, spec: &ControllerSpec) -> Result<AnyController, InputError> {
        let m = self.nominal_model();
        let c = match spec.kind {
            ControllerKind::Passive => Ok(AnyController::Passive(Passive)),
            ControllerKind::Smc => {
                Smc::new(m, spec.alpha, spec.k, spec.switching).map(AnyController::Smc)
            }
            ControllerKind::Hosmc => SuperTwisting::new(m, spec.alpha, spec.k1, spec.k2)
                .map(AnyController::SuperTwisting),
        };
        c.map_err(|e| InputError(format!("[controller]: {e}")))
    }

    /// The stability conditions of docs/model.md §4 for `spec` with the tuning's disturbance bound
    /// (`None` for the passive car).
    pub fn stability(&self, spec: &ControllerSpec) -> Option<Stability> {
        let delta = stability::delta(self.tuning.disturbance_bound, self.vehicle.sprung_mass);
        match spec.kind {
            ControllerKind::Passive => None,
            ControllerKind::Smc => Some(stability::smc(spec.k, delta)),
            ControllerKind::Hosmc => Some(stability::super_twisting(spec.k1, spec.k2, delta)),
        }
    }

    /// The scenario with every default filled in, as TOML.
    pub fn to_toml(&self) -> String {
        use toml::map::Map;
        let mut root = Map::new();
        let t = |pairs: Vec<(&str, Value)>| -> Value {
            Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
        };
        let f = Value::Float;
        let s = |x: &str| Value::String(x.to_string());
        let v = &self.vehicle;
        root.insert(
            "vehicle".into(),
            t(vec![
                ("sprung_mass", f(v.sprung_mass)),
                ("unsprung_mass", f(v.unsprung_mass)),
                ("suspension_stiffness", f(v.suspension_stiffness)),
                ("suspension_damping", f(v.suspension_damping)),
                ("tire_stiffness", f(v.tire_stiffness)),
                ("tire_damping", f(v.tire_damping)),
            ]),
        );
        let road = match &self.road_spec {
            RoadSpec::Flat => vec![("kind", s("flat"))],
            RoadSpec::Bump {
                height,
                start,
                length,
            } => vec![
                ("kind", s("bump")),
                ("height", f(*height)),
                ("start", f(*start)),
                ("length", f(*length)),
            ],
            RoadSpec::Sine {
                amplitude,
                frequency,
            } => vec![
                ("kind", s("sine")),
                ("amplitude", f(*amplitude)),
                ("frequency", f(*frequency)),
            ],
            RoadSpec::Step { height, start } => {
                vec![
                    ("kind", s("step")),
                    ("height", f(*height)),
                    ("start", f(*start)),
                ]
            }
            RoadSpec::Csv { path, .. } => vec![("kind", s("csv")), ("path", s(path))],
            RoadSpec::Iso8608(i) => vec![
                ("kind", s("iso8608")),
                ("class", s(&format!("{:?}", i.class))),
                ("speed", f(i.speed)),
                ("seed", Value::Integer(i.seed as i64)),
                ("harmonics", Value::Integer(i.harmonics as i64)),
                ("min_spatial_frequency", f(i.min_spatial_frequency)),
                ("max_spatial_frequency", f(i.max_spatial_frequency)),
            ],
        };
        root.insert("road".into(), t(road));
        let dist = match self.disturbance {
            Disturbance::None => vec![("kind", s("none"))],
            Disturbance::Sine {
                amplitude,
                frequency,
                ..
            } => vec![
                ("kind", s("sine")),
                ("amplitude", f(amplitude)),
                ("frequency", f(frequency)),
            ],
        };
        root.insert("disturbance".into(), t(dist));
        let c = &self.controller;
        let mut ctl = vec![
            ("kind", s(c.kind.name())),
            ("alpha", f(c.alpha)),
            ("k", f(c.k)),
            ("k1", f(c.k1)),
            ("k2", f(c.k2)),
        ];
        match c.switching {
            Switching::Sign => ctl.push(("switching", s("sign"))),
            Switching::Saturation { boundary_layer } => {
                ctl.push(("switching", s("sat")));
                ctl.push(("boundary_layer", f(boundary_layer)));
            }
            Switching::Sigmoid { boundary_layer } => {
                ctl.push(("switching", s("sigmoid")));
                ctl.push(("boundary_layer", f(boundary_layer)));
            }
        }
        root.insert("controller".into(), t(ctl));
        root.insert(
            "simulation".into(),
            t(vec![
                ("duration", f(self.duration)),
                ("sample_time", f(self.sample_time)),
            ]),
        );
        let tu = &self.tuning;
        let range = |(a, b): (f64, f64)| Value::Array(vec![f(a), f(b)]);
        let mut bounds = vec![
            ("k", range(tu.k)),
            ("k1", range(tu.k1)),
            ("k2", range(tu.k2)),
        ];
        if let Some(a) = tu.alpha {
            bounds.push(("alpha", range(a)));
        }
        let mut tuning = vec![];
        if let Some(p) = tu.population {
            tuning.push(("population", Value::Integer(p as i64)));
        }
        root.insert(
            "tuning".into(),
            t(vec![
                ("generations", Value::Integer(tu.generations as i64)),
                ("seed", Value::Integer(tu.seed as i64)),
                ("algorithm", s(&tu.algorithm)),
                (
                    "stability_constraint",
                    Value::Boolean(tu.stability_constraint),
                ),
                ("disturbance_bound", f(tu.disturbance_bound)),
                ("bounds", t(bounds)),
            ]
            .into_iter()
            .chain(tuning)
            .collect()),
        );
        toml::to_string(&Value::Table(root)).expect("a TOML table serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        Scenario::parse(text, "s.toml", None).unwrap_err().0
    }

    #[test]
    fn empty_file_is_the_paper_scenario() {
        let s = Scenario::parse("", "s.toml", None).unwrap();
        assert_eq!(s.vehicle, QuarterCarParams::PAPER);
        assert_eq!(s.road, Road::Bump(Bump::paper()));
        assert_eq!(s.disturbance, Disturbance::paper());
        assert_eq!(s.controller, ControllerSpec::default());
        assert_eq!((s.duration, s.sample_time), (10.0, 1e-3));
        assert_eq!(s.tuning.disturbance_bound, 1.0);
    }

    #[test]
    fn resolved_scenario_round_trips() {
        let s = Scenario::parse(
            "[road]\nkind = \"sine\"\namplitude = 0.03\n[controller]\nkind = \"smc\"\nswitching = \"sat\"\n",
            "s.toml",
            None,
        )
        .unwrap();
        let again = Scenario::parse(&s.to_toml(), "resolved.toml", None).unwrap();
        assert_eq!(again.road, s.road);
        assert_eq!(again.controller, s.controller);
        assert_eq!(again.tuning, s.tuning);
        assert_eq!(again.vehicle, s.vehicle);
    }

    #[test]
    fn overrides_are_validated_like_the_file() {
        let s = Scenario::load_with(
            None,
            &[
                "controller.kind=smc".into(),
                "controller.k = 0.8".into(),
                "simulation.sample_time=2e-3".into(),
                "tuning.bounds.k=[0, 2]".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.controller.kind, ControllerKind::Smc);
        assert_eq!(s.controller.k, 0.8);
        assert_eq!(s.sample_time, 2e-3);
        assert_eq!(s.tuning.k, (0.0, 2.0));
        let e = Scenario::load_with(None, &["controller.gain=1".into()])
            .unwrap_err()
            .0;
        assert!(
            e.contains("(with --set)") && e.contains("unknown key `gain`"),
            "{e}"
        );
        let e = Scenario::load_with(None, &["vehicle.sprung_mass=-1".into()])
            .unwrap_err()
            .0;
        assert!(
            e.contains("[vehicle] sprung_mass") && e.contains("> 0"),
            "{e}"
        );
        let e = Scenario::load_with(None, &["k=1".into()]).unwrap_err().0;
        assert!(e.contains("TABLE.KEY=VALUE"), "{e}");
        let e = Scenario::load_with(None, &["controller.k".into()])
            .unwrap_err()
            .0;
        assert!(e.contains("TABLE.KEY=VALUE"), "{e}");
    }

    #[test]
    fn errors_name_file_table_key_and_expectation() {
        let e = err("[road]\nheigth = 0.1\n");
        assert!(
            e.contains("s.toml") && e.contains("[road]") && e.contains("`heigth`"),
            "{e}"
        );
        assert!(e.contains("height"), "{e}");
        let e = err("[vehicle]\nsprung_mass = 0\n");
        assert!(
            e.contains("[vehicle] sprung_mass") && e.contains("> 0"),
            "{e}"
        );
        let e = err("[vehicle]\nsprung_mass = \"heavy\"\n");
        assert!(e.contains("expected a number (kg), found a string"), "{e}");
        let e = err("[simulation]\nsample_time = nan\n");
        assert!(e.contains("sample_time") && e.contains("finite"), "{e}");
        let e = err("[simulation]\nduration = 1.0005\n");
        assert!(
            e.contains("[simulation] duration") && e.contains("multiple"),
            "{e}"
        );
        let e = err("[controller]\nkind = \"pid\"\n");
        assert!(e.contains("\"passive\" | \"smc\" | \"hosmc\""), "{e}");
        let e = err("[wheels]\n");
        assert!(e.contains("unknown top-level key `wheels`"), "{e}");
        let e = err("[controller]\nboundary_layer = 0.1\n");
        assert!(e.contains("only applies"), "{e}");
        let e = err("[tuning.bounds]\nk = [5, 1]\n");
        assert!(e.contains("[tuning.bounds] k"), "{e}");
        let e = err("road = 3\n");
        assert!(e.contains("`road` must be a table"), "{e}");
        let e = err("[road\n");
        assert!(e.contains("invalid TOML"), "{e}");
    }
}
