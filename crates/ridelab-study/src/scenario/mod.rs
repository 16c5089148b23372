//! Scenario files (docs/model.md §7): TOML, every key defaulted to the paper scenario, read once
//! into a validated [`Scenario`].
//!
//! ```toml
//! [vehicle]      # sprung_mass (kg), unsprung_mass (kg), suspension_stiffness (N/m),
//!                # suspension_damping (N·s/m), tire_stiffness (N/m), tire_damping (N·s/m)
//! [road]         # kind = "bump" (height m, start s, length s) | "flat" | "sine" (amplitude m,
//!                # frequency Hz) | "step" (height m, start s) | "csv" (path) | "table"
//!                # (time_s s, height_m m: arrays of knots) | "iso8608" (class, speed m/s,
//!                # seed, harmonics, min/max_spatial_frequency cycle/m)
//! [disturbance]  # kind = "sine" (amplitude N, frequency Hz) | "none"
//! [controller]   # kind = "passive" | "smc" (alpha 1/s, k m/s², switching = "sign" | "sat" |
//!                # "sigmoid", boundary_layer m/s) | "hosmc" (alpha, k1, k2) | "skyhook"
//!                # (c_sky, c_ground N·s/m) | "lqr" (q_acceleration, q_travel, q_tire,
//!                # q_velocity, r)
//! [controller.nominal]  # the vehicle the controller believes in (smc, hosmc, lqr): keys of
//!                # [vehicle], each defaulting to [vehicle]'s
//! [actuator]     # kind = "ideal" | "first_order" (time_constant s) | "semi_active"
//!                # (damping_min, damping_max N·s/m), force_limit N,
//!                # rate_limit N/s, delay_samples
//! [sensors]      # noise, quantization = [ys m, ẏs m/s, yus m, ẏus m/s], velocity =
//!                # "measured" | "difference", seed
//! [simulation]   # duration (s), sample_time (s)
//! [tuning]       # population, generations, seed, stability_constraint, disturbance_bound (N),
//!                # algorithm = "nsga2" | "nsga3" | "gamultiobj", objectives = [indicators]
//! [tuning.bounds]       # PARAMETER = [lo, hi] for the tuned kind's parameters (see tunable)
//! [tuning.constraints]  # INDICATOR = upper bound
//! [uncertainty]  # samples, seed; [uncertainty.vehicle] (any vehicle key),
//!                # [uncertainty.actuator] (time_constant), [uncertainty.disturbance]
//!                # (amplitude, frequency): { uniform = [lo, hi] } | { normal = [mean, std] }
//! [frequency]    # amplitude (m), min (Hz), max (Hz), points, keep_disturbance
//! [compare]      # controllers = [kinds and case names]; [compare.cases.NAME] replaces
//!                # controller, actuator, sensors, estimator (docs/model.md §18)
//! ```
//!
//! Reading is strict: an unknown key, a wrong type, a non-finite or non-physical value, or
//! a key that the chosen `kind` does not read is an [`InputError`] naming the file, the
//! table, the key and what was expected (the command exits with status 2).
//!
//! | module | its one job |
//! |---|---|
//! | `raw` | the serde mirror of the file (types and units), `--set` on the TOML tree |
//! | `validate` | raw tables → validated types, defaults and every range rule |
//! | [`controller`] | the controller kinds and their parameters |
//! | [`tunable`] | decision vectors, default bounds and constraints of the tunable kinds |
//! | [`road`] | the road, stored once, and the csv road reader |
//! | [`spec`] | the other validated tables |
//! | `emit` | the resolved scenario as TOML ([`Scenario::to_toml`]) |
//! | [`cases`] | `[compare]`'s cases, each a scenario with its own loop |

use std::fmt;
use std::path::{Path, PathBuf};

use ridelab_control::{stability, AnyController, NominalModel, Stability};
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{
    CarSensing, CommandPath, EstimatorMatrices, LinearFilter, LoopConfig, SemiActive, Sensors,
    Simulator, Velocity,
};

pub mod cases;
pub mod controller;
mod emit;
mod raw;
pub mod road;
pub mod spec;
pub mod tunable;
mod validate;

pub use cases::{CompareSpec, NamedCase};
pub use controller::{
    ControllerKind, ControllerSpec, HosmcSpec, Kind, LqrSpec, PassiveSpec, ReferenceSpec,
    SkyhookSpec, SmcSpec, DEFAULT_BOUNDARY_LAYER,
};
pub use road::{CsvSource, RoadSpec};
pub use spec::{
    ActuatorKind, ActuatorSpec, CarSensorSpec, Distribution, Domain, EstimatorSpec, FrequencySpec,
    ParamKey, SensorSpec, TuningSpec, UncertaintySpec, VelocitySource, COMFORT_OBJECTIVES,
    INDICATOR_NAMES, PAPER_OBJECTIVES,
};
pub use tunable::{tunable_kinds, tunable_names, Scale, Tunable, TunedParameter, Variable};

/// Bad input: the message names the file, the key and what was expected.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// The keys of `[vehicle]` (and `[controller.nominal]`), in the table's order.
pub const VEHICLE_KEYS: [&str; 6] = [
    "sprung_mass",
    "unsprung_mass",
    "suspension_stiffness",
    "suspension_damping",
    "tire_stiffness",
    "tire_damping",
];

fn vehicle_values(p: &QuarterCarParams) -> [f64; 6] {
    [
        p.sprung_mass,
        p.unsprung_mass,
        p.suspension_stiffness,
        p.suspension_damping,
        p.tire_stiffness,
        p.tire_damping,
    ]
}

/// The keys of `[controller.nominal]` that were given, in [`VEHICLE_KEYS`] order; the
/// others follow `[vehicle]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Nominal([Option<f64>; 6]);

impl Nominal {
    fn apply(&self, base: &QuarterCarParams) -> QuarterCarParams {
        let b = vehicle_values(base);
        let v = |i: usize| self.0[i].unwrap_or(b[i]);
        QuarterCarParams {
            sprung_mass: v(0),
            unsprung_mass: v(1),
            suspension_stiffness: v(2),
            suspension_damping: v(3),
            tire_stiffness: v(4),
            tire_damping: v(5),
        }
    }
}

/// The half car of `[vehicle] model = "half_car"` (docs/model.md §14).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCarSpec {
    /// The plant, `[vehicle]`.
    pub car: ridelab_model::HalfCarParams,
    /// The controllers' model, `[controller.nominal]` over `[vehicle]`.
    pub nominal: ridelab_model::HalfCarParams,
    /// `[road] speed` `V` (m/s): the rear wheel sees the road `(a + b)/V` later.
    pub speed: f64,
    /// `[controller] q_pitch_acceleration` of the LQR (cost·s⁴/rad²).
    pub q_pitch_acceleration: f64,
}

/// A validated scenario. Built only by reading a file (or text) or by the `with_*`
/// constructors, each of which checks what it changes; the getters give the resolved
/// values.
#[derive(Clone, Debug)]
pub struct Scenario {
    source: Option<PathBuf>,
    /// The name of scenario text that was not read from a file (`Scenario.from_dict`'s
    /// `<dict>`), for messages.
    text_name: Option<String>,
    vehicle: QuarterCarParams,
    half: Option<HalfCarSpec>,
    road: RoadSpec,
    disturbance: Disturbance,
    controller: ControllerSpec,
    nominal: Nominal,
    actuator: ActuatorSpec,
    sensors: SensorSpec,
    /// A car's sensors in place of the state's (docs/model.md §16), with `estimator`.
    car_sensors: Option<CarSensorSpec>,
    estimator: Option<EstimatorSpec>,
    /// Their filter, designed once ([`Self::design_sensing`]): it depends on the signals,
    /// the nominal model and `Ts`, which a plant drawn for robustness does not change.
    sensing: Option<CarSensing>,
    duration: f64,
    sample_time: f64,
    tuning: TuningSpec,
    uncertainty: UncertaintySpec,
    frequency: FrequencySpec,
    /// `[compare]`'s list and cases (docs/model.md §18).
    compare: CompareSpec,
}

/// Two scenarios are equal when they describe the same runs; where they were read from
/// ([`Scenario::source`], [`Scenario::file_name`]) is not compared.
impl PartialEq for Scenario {
    fn eq(&self, o: &Self) -> bool {
        self.vehicle == o.vehicle
            && self.half == o.half
            && self.road == o.road
            && self.disturbance == o.disturbance
            && self.controller == o.controller
            && self.nominal == o.nominal
            && self.actuator == o.actuator
            && self.sensors == o.sensors
            && self.car_sensors == o.car_sensors
            && self.estimator == o.estimator
            && self.duration == o.duration
            && self.sample_time == o.sample_time
            && self.tuning == o.tuning
            && self.uncertainty == o.uncertainty
            && self.frequency == o.frequency
            && self.compare == o.compare
    }
}

const EMBEDDED: &str = "<embedded paper scenario>";

/// The command line's changes to a scenario: keys removed (`--unset`), then keys set
/// (`--set`).
#[derive(Clone, Copy)]
struct Changes<'a> {
    unset: &'a [String],
    set: &'a [String],
}

impl Scenario {
    /// The embedded paper scenario (docs/model.md §2): an empty file.
    pub fn paper() -> Self {
        Self::parse("", EMBEDDED, None).expect("the empty scenario is valid")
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
        Self::load_changed(path, &[], overrides)
    }

    /// As [`Self::load_with`], first removing the keys `unset` (each `table.key`, which the
    /// file or the embedded scenario must have: `--unset`), then applying `overrides`.
    pub fn load_changed(
        path: Option<&Path>,
        unset: &[String],
        overrides: &[String],
    ) -> Result<Self, InputError> {
        let changes = Changes {
            unset,
            set: overrides,
        };
        match path {
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| {
                    InputError(format!(
                        "{}: cannot read the scenario file: {e}",
                        p.display()
                    ))
                })?;
                Self::parse_file_changed(&text, p, changes)
            }
            None => Self::parse_changed("", EMBEDDED, None, changes),
        }
    }

    /// As [`Self::load_with`] for the text already read from the file `path` (the Python
    /// module's `Scenario.from_toml`, and its pickles): `path` is its [`Self::source`],
    /// and a csv road's relative path is taken from `path`'s folder as given.
    pub fn parse_file(text: &str, path: &Path, overrides: &[String]) -> Result<Self, InputError> {
        Self::parse_file_changed(
            text,
            path,
            Changes {
                unset: &[],
                set: overrides,
            },
        )
    }

    fn parse_file_changed(
        text: &str,
        path: &Path,
        changes: Changes<'_>,
    ) -> Result<Self, InputError> {
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut s = Self::parse_changed(text, &path.display().to_string(), Some(&dir), changes)?;
        s.source = Some(path.to_path_buf());
        s.text_name = None;
        // a [compare.cases] case comes from the same file (its inputs are the file's)
        for c in &mut s.compare.cases {
            c.scenario.source = s.source.clone();
        }
        Ok(s)
    }

    /// As [`Self::load_with`] for scenario text that did not come from a file (the Python
    /// module's `Scenario.from_dict`): `file` names it in messages, then and later
    /// ([`Self::file_name`]; it has no [`Self::source`], so no file is read or hashed in
    /// its name), and `dir` resolves a csv road's relative path.
    pub fn parse_with(
        text: &str,
        file: &str,
        dir: Option<&Path>,
        overrides: &[String],
    ) -> Result<Self, InputError> {
        Self::parse_changed(
            text,
            file,
            dir,
            Changes {
                unset: &[],
                set: overrides,
            },
        )
    }

    fn parse_changed(
        text: &str,
        file: &str,
        dir: Option<&Path>,
        changes: Changes<'_>,
    ) -> Result<Self, InputError> {
        let mut root = raw::parse_toml(text, file)?;
        let name = match (changes.unset.is_empty(), changes.set.is_empty()) {
            (true, true) => file.to_string(),
            (true, false) => format!("{file} (with --set)"),
            (false, true) => format!("{file} (with --unset)"),
            (false, false) => format!("{file} (with --unset and --set)"),
        };
        for o in changes.unset {
            raw::apply_unset(&mut root, o)?;
        }
        for o in changes.set {
            raw::apply_override(&mut root, o)?;
        }
        let mut s = Self::build(root, &name, dir)?;
        s.text_name = (file != EMBEDDED).then(|| file.to_string());
        Ok(s)
    }

    /// The tree `root` of `file` read, validated, and its `[compare]` cases built.
    fn build(root: toml::Table, file: &str, dir: Option<&Path>) -> Result<Self, InputError> {
        // the cases are built from the tree, after the scenario's own tables pass
        let tree = root.contains_key("compare").then(|| root.clone());
        let mut raw = raw::read(root, file)?;
        let compare = raw.compare.take();
        let mut s = validate::scenario(raw, file, dir)?;
        if let (Some(tree), Some(c)) = (tree, compare) {
            s.compare = cases::read(&tree, c, file, dir)?;
        }
        Ok(s)
    }

    /// Parse scenario text; `file` names it in messages, `dir` resolves a csv road's
    /// relative path.
    pub fn parse(text: &str, file: &str, dir: Option<&Path>) -> Result<Self, InputError> {
        Self::parse_with(text, file, dir, &[])
    }

    // -- getters ----------------------------------------------------------------------

    /// The file it was read from (`None`: the embedded paper scenario, or text).
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }

    /// The name of scenario text not read from a file (e.g. `<dict>`), if it is such.
    pub fn text_name(&self) -> Option<&str> {
        self.text_name.as_deref()
    }

    /// The plant's parameters, `[vehicle]`.
    pub fn vehicle(&self) -> &QuarterCarParams {
        &self.vehicle
    }

    /// The half car, when `[vehicle] model = "half_car"` (then the quarter-car getters,
    /// [`Self::vehicle`] and [`Self::car`], describe no plant of this scenario).
    pub fn half_car(&self) -> Option<&HalfCarSpec> {
        self.half.as_ref()
    }

    /// An error for `what` (a command or a function) when this scenario is a half car,
    /// which it does not take yet.
    pub fn require_quarter_car(&self, what: &str) -> Result<(), InputError> {
        match self.half {
            None => Ok(()),
            Some(_) => Err(InputError(format!(
                "{}: {what} takes the quarter car so far; the half car ([vehicle] model = \"half_car\") runs with simulate, check, tune, frequency, robustness and compare (docs/model.md §14)",
                self.file_name()
            ))),
        }
    }

    /// The plant.
    pub fn car(&self) -> QuarterCar {
        QuarterCar::new(self.vehicle).expect("[vehicle] is checked by every constructor")
    }

    /// `[road]` as specified (with the csv file it came from).
    pub fn road_spec(&self) -> &RoadSpec {
        &self.road
    }

    /// The road.
    pub fn road(&self) -> &Road {
        self.road.road()
    }

    /// The disturbance force.
    pub fn disturbance(&self) -> &Disturbance {
        &self.disturbance
    }

    /// The controller, `[controller]`.
    pub fn controller(&self) -> &ControllerSpec {
        &self.controller
    }

    /// The vehicle the controller believes in (docs/model.md §11): `[controller.nominal]`, each key
    /// not given there equal to `[vehicle]`'s.
    pub fn nominal_vehicle(&self) -> QuarterCarParams {
        self.nominal.apply(&self.vehicle)
    }

    /// The keys given in `[controller.nominal]`, `(key, value)` in [`VEHICLE_KEYS`] order.
    pub fn nominal_overrides(&self) -> Vec<(&'static str, f64)> {
        VEHICLE_KEYS
            .iter()
            .zip(self.nominal.0)
            .filter_map(|(k, v)| v.map(|v| (*k, v)))
            .collect()
    }

    /// The controllers' model of the sprung-mass channel (`ms`, `ks`, `bs` of
    /// [`Self::nominal_vehicle`]).
    pub fn nominal_model(&self) -> NominalModel {
        let n = self.nominal_vehicle();
        NominalModel {
            sprung_mass: n.sprung_mass,
            suspension_stiffness: n.suspension_stiffness,
            suspension_damping: n.suspension_damping,
        }
    }

    /// `[actuator]` (docs/model.md §8).
    pub fn actuator(&self) -> &ActuatorSpec {
        &self.actuator
    }

    /// `[sensors]` (docs/model.md §9).
    pub fn sensors(&self) -> &SensorSpec {
        &self.sensors
    }

    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Sample time `Ts` (s).
    pub fn sample_time(&self) -> f64 {
        self.sample_time
    }

    /// `[tuning]`.
    pub fn tuning(&self) -> &TuningSpec {
        &self.tuning
    }

    /// `[uncertainty]` (docs/model.md §11).
    pub fn uncertainty(&self) -> &UncertaintySpec {
        &self.uncertainty
    }

    /// `[compare]`: compare's default list and its cases (docs/model.md §18).
    pub fn compare(&self) -> &CompareSpec {
        &self.compare
    }

    /// `[frequency]` (docs/model.md §13).
    pub fn frequency(&self) -> &FrequencySpec {
        &self.frequency
    }

    /// The scenario's name in messages: its file, the name its text was given, or
    /// `<embedded paper scenario>`.
    pub fn file_name(&self) -> String {
        match (&self.source, &self.text_name) {
            (Some(p), _) => p.display().to_string(),
            (None, Some(n)) => n.clone(),
            (None, None) => EMBEDDED.to_string(),
        }
    }

    // -- constructors of changed scenarios --------------------------------------------

    /// The same scenario with another controller. A `[controller.nominal]` stays only
    /// with a kind that reads it; for another kind it is an error.
    pub fn with_controller(&self, spec: ControllerSpec) -> Result<Self, InputError> {
        spec.check()
            .map_err(|(k, what)| InputError(format!("[controller] {k}: {what}")))?;
        // a kind that uses no model (passive, skyhook) has no [controller.nominal]: the
        // one of the scenario is dropped with its controller (`compare` and `robustness`
        // put every kind on one scenario; a file that gives both is still refused)
        let nominal = if spec.kind().uses_model() {
            self.nominal
        } else {
            Nominal::default()
        };
        Ok(Self {
            controller: spec,
            nominal,
            ..self.clone()
        })
    }

    /// The same scenario without `[compare]` (a case's file, which `ridelab simulate`
    /// re-runs, has no cases of its own).
    pub fn without_compare(&self) -> Self {
        Self {
            compare: CompareSpec::default(),
            ..self.clone()
        }
    }

    /// The same scenario sampled every `sample_time` (s); `duration` must stay a whole
    /// multiple of it.
    pub fn with_sample_time(&self, sample_time: f64) -> Result<Self, InputError> {
        validate::sample_time(&self.file_name(), self.duration, sample_time)?;
        let mut s = Self {
            sample_time,
            ..self.clone()
        };
        s.sensing = s.design_sensing()?;
        Ok(s)
    }

    /// The same scenario with the stability conditions as tuning constraints (or not).
    pub fn with_stability_constraint(&self, on: bool) -> Self {
        let mut s = self.clone();
        s.tuning.stability_constraint = on;
        s
    }

    /// The same scenario on another road (e.g. a sine road of `ridelab frequency`).
    pub fn with_road(&self, road: RoadSpec) -> Self {
        Self {
            road,
            ..self.clone()
        }
    }

    /// The same scenario with another disturbance; `[uncertainty.disturbance]` draws need
    /// a sine. The tuning's disturbance bound stays as it was resolved.
    pub fn with_disturbance(&self, disturbance: Disturbance) -> Result<Self, InputError> {
        let draws = self.uncertainty.parameters.iter().any(|(k, _)| {
            matches!(
                k,
                ParamKey::DisturbanceAmplitude | ParamKey::DisturbanceFrequency
            )
        });
        if draws && disturbance == Disturbance::None {
            return Err(InputError(format!(
                "{}: [uncertainty.disturbance] draws the disturbance's parameters; it cannot be \"none\"",
                self.file_name()
            )));
        }
        Ok(Self {
            disturbance,
            ..self.clone()
        })
    }

    /// The same scenario with one plant parameter replaced (one draw of docs/model.md §11's
    /// population), checked like the file's key. The controller keeps its model: a vehicle
    /// key that `[controller.nominal]` did not give is pinned there at its old value, so
    /// that [`Self::to_toml`] of the result replays this plant with this controller.
    pub fn with_parameter(&self, key: ParamKey, value: f64) -> Result<Self, InputError> {
        let mut s = self.clone();
        let (table, name) = key.parts();
        let bad =
            |what: String| InputError(format!("{}: [{table}] {name}: {what}", self.file_name()));
        if let Some(h) = &mut s.half {
            if table == "vehicle" {
                if !key.of_half_car() {
                    return Err(bad(
                        "is a key of the quarter car, not of model = \"half_car\" (docs/model.md §1, §14)"
                            .into(),
                    ));
                }
                // the controller keeps its model: the undrawn car (or its nominal table)
                let p = &mut h.car;
                let field = match key {
                    ParamKey::SprungMass => &mut p.sprung_mass,
                    ParamKey::PitchInertia => &mut p.pitch_inertia,
                    ParamKey::FrontDistance => &mut p.front_distance,
                    ParamKey::RearDistance => &mut p.rear_distance,
                    ParamKey::FrontSuspensionStiffness => &mut p.front_suspension_stiffness,
                    ParamKey::RearSuspensionStiffness => &mut p.rear_suspension_stiffness,
                    ParamKey::FrontSuspensionDamping => &mut p.front_suspension_damping,
                    ParamKey::RearSuspensionDamping => &mut p.rear_suspension_damping,
                    ParamKey::FrontUnsprungMass => &mut p.front_unsprung_mass,
                    ParamKey::RearUnsprungMass => &mut p.rear_unsprung_mass,
                    ParamKey::FrontTireStiffness => &mut p.front_tire_stiffness,
                    ParamKey::RearTireStiffness => &mut p.rear_tire_stiffness,
                    ParamKey::FrontTireDamping => &mut p.front_tire_damping,
                    ParamKey::RearTireDamping => &mut p.rear_tire_damping,
                    _ => return Err(bad("is not a key of the half car".into())),
                };
                *field = value;
                ridelab_model::HalfCar::new(h.car).map_err(|e| bad(e.to_string()))?;
                return Ok(s);
            }
        } else if table == "vehicle" && !key.of_quarter_car() {
            return Err(bad(
                "is a key of the half car, not of model = \"quarter_car\" (docs/model.md §1, §14)"
                    .into(),
            ));
        }
        let vehicle_index = VEHICLE_KEYS.iter().position(|k| *k == name);
        match (key, vehicle_index) {
            (_, Some(i)) if table == "vehicle" => {
                let mut v = vehicle_values(&self.vehicle);
                if s.controller.kind().uses_model() && s.nominal.0[i].is_none() {
                    s.nominal.0[i] = Some(v[i]);
                }
                v[i] = value;
                s.vehicle = QuarterCarParams {
                    sprung_mass: v[0],
                    unsprung_mass: v[1],
                    suspension_stiffness: v[2],
                    suspension_damping: v[3],
                    tire_stiffness: v[4],
                    tire_damping: v[5],
                };
                validate::check_vehicle(&s.vehicle).map_err(|(_, w)| bad(w))?;
                s.actuator
                    .check_with_damping(s.vehicle.suspension_damping)
                    .map_err(|(_, w)| bad(w))?;
            }
            (ParamKey::ActuatorTimeConstant, _) => match s.actuator.kind {
                ActuatorKind::FirstOrder { .. } => {
                    s.actuator.kind = ActuatorKind::FirstOrder {
                        time_constant: value,
                    };
                    s.actuator.check().map_err(|(_, w)| bad(w))?;
                }
                ActuatorKind::Ideal | ActuatorKind::SemiActive { .. } => {
                    return Err(bad(format!(
                        "the actuator is \"{}\"; it has no time constant",
                        s.actuator.kind_name()
                    )))
                }
            },
            (ParamKey::DisturbanceAmplitude | ParamKey::DisturbanceFrequency, _) => {
                let Disturbance::Sine {
                    amplitude,
                    frequency,
                    ..
                } = s.disturbance
                else {
                    return Err(bad("the disturbance is \"none\"".into()));
                };
                let (a, f) = match key {
                    ParamKey::DisturbanceAmplitude => (value, frequency),
                    _ => (amplitude, value),
                };
                if key == ParamKey::DisturbanceFrequency {
                    spec::non_negative::<raw::Hertz>("frequency", f).map_err(|(_, w)| bad(w))?;
                }
                s.disturbance = Disturbance::sine(a, f).map_err(|e| bad(e.to_string()))?;
            }
            (k, _) => unreachable!("{k:?} is a vehicle key"),
        }
        Ok(s)
    }

    // -- what the scenario builds -----------------------------------------------------

    /// The simulator for this scenario (discretisation and inputs prepared once), without
    /// the ISO 2631 comfort filter (the comfort indicators read NaN).
    pub fn simulator(&self) -> Result<Simulator, InputError> {
        self.simulator_with(false)
    }

    /// The simulator in the loop of `[actuator]` and `[sensors]` (docs/model.md §8, §9),
    /// with the ISO 2631-1 `Wk` filter of the sprung acceleration when `comfort` (for
    /// `a_w` and the comfort indicators; about twice the cost of the plain loop).
    ///
    /// The one place that builds a [`Simulator`].
    pub fn simulator_with(&self, comfort: bool) -> Result<Simulator, InputError> {
        self.simulator_planned(comfort, None)
    }

    /// The plan of this scenario's road and disturbance for many vehicles
    /// ([`Simulator::plan`]; `None` where it would not be used).
    pub fn excitation_plan(&self) -> Option<ridelab_sim::ExcitationPlan> {
        let n = ridelab_sim::sample_count(self.duration, self.sample_time).ok()?;
        Simulator::plan(self.road(), &self.disturbance, self.sample_time, n)
    }

    /// [`Self::simulator_with`], its excitation from `plan` when given: the plan of this
    /// scenario's road, disturbance and sampling ([`Self::excitation_plan`], of a
    /// scenario that differs from this one at most in its vehicle and actuator).
    pub fn simulator_planned(
        &self,
        comfort: bool,
        plan: Option<&ridelab_sim::ExcitationPlan>,
    ) -> Result<Simulator, InputError> {
        let config = self.loop_config(comfort)?;
        match plan {
            Some(plan) => Simulator::with_plan(self.car(), plan, &config),
            None => Simulator::build(
                self.car(),
                self.road(),
                &self.disturbance,
                self.sample_time,
                self.duration,
                &config,
            ),
        }
        .map_err(|e| self.simulation_error(e))
    }

    /// [`Self::simulator_planned`] on `plan`, its inputs written into buffers of
    /// `spares` ([`Simulator::with_plan_reusing`]; the same simulator).
    pub fn simulator_reusing(
        &self,
        comfort: bool,
        plan: &ridelab_sim::ExcitationPlan,
        spares: &mut ridelab_sim::Spares,
    ) -> Result<Simulator, InputError> {
        let config = self.loop_config(comfort)?;
        Simulator::with_plan_reusing(self.car(), plan, &config, spares)
            .map_err(|e| self.simulation_error(e))
    }

    fn simulation_error(&self, e: ridelab_sim::SimError) -> InputError {
        InputError(format!("{}: [simulation]: {e}", self.file_name()))
    }

    /// The loop of `[actuator]` and `[sensors]` (docs/model.md §8, §9), with the
    /// ISO 2631-1 `Wk` filter when `comfort`.
    pub fn loop_config(&self, comfort: bool) -> Result<LoopConfig, InputError> {
        let a = &self.actuator;
        let bad = |table: &str, e: &dyn fmt::Display| {
            InputError(format!("{}: [{table}]: {e}", self.file_name()))
        };
        let se = &self.sensors;
        Ok(LoopConfig {
            actuator: match a.kind {
                ActuatorKind::Ideal | ActuatorKind::SemiActive { .. } => ActuatorModel::Ideal,
                ActuatorKind::FirstOrder { time_constant } => {
                    ActuatorModel::FirstOrder { time_constant }
                }
            },
            path: CommandPath::new(a.force_limit, a.rate_limit, a.delay_samples)
                .map_err(|e| bad("actuator", &e))?,
            damper: match a.kind {
                ActuatorKind::SemiActive {
                    damping_min,
                    damping_max,
                } => Some(
                    SemiActive::new(damping_min, damping_max, self.vehicle.suspension_damping)
                        .map_err(|e| bad("actuator", &e))?,
                ),
                _ => None,
            },
            sensors: Sensors::new(
                se.noise,
                se.quantization,
                match se.velocity {
                    VelocitySource::Measured => Velocity::Measured,
                    VelocitySource::Difference => Velocity::Difference,
                },
                se.seed,
            )
            .map_err(|e| bad("sensors", &e))?,
            sensing: self.sensing,
            comfort: comfort.then(LinearFilter::iso2631_wk),
        })
    }

    /// A car's sensors of `[sensors] signals` and the Kalman filter of `[estimator]` on
    /// them, designed on the controller's nominal model at this sample time
    /// (docs/model.md §16); `None` when the controller reads the state.
    pub fn car_sensing(&self) -> Option<&CarSensing> {
        self.sensing.as_ref()
    }

    /// [`Self::car_sensing`] designed: by every constructor that sets what it depends on.
    pub(super) fn design_sensing(&self) -> Result<Option<CarSensing>, InputError> {
        let (Some(car), Some(est)) = (&self.car_sensors, &self.estimator) else {
            return Ok(None);
        };
        let bad =
            |e: &dyn fmt::Display| InputError(format!("{}: [estimator]: {e}", self.file_name()));
        let design = self.estimator_design(car, est).map_err(|e| bad(&e))?;
        let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<[f64; 4]> {
            (0..m.nrows())
                .map(|j| core::array::from_fn(|i| m[(j, i)]))
                .collect()
        };
        let matrices = EstimatorMatrices {
            phi: core::array::from_fn(|i| core::array::from_fn(|j| design.phi[(i, j)])),
            gamma: core::array::from_fn(|i| design.gamma[(i, 0)]),
            c: rows(&design.c),
            d: design.d.iter().copied().collect(),
            gain: rows(&design.gain.transpose()),
        };
        CarSensing::new(
            &car.signals,
            &car.noise,
            &car.quantization,
            self.sensors.seed,
            &matrices,
        )
        .map(Some)
        .map_err(|e| bad(&e))
    }

    /// The steady-state Kalman filter of `[estimator]` (docs/model.md §16).
    fn estimator_design(
        &self,
        car: &CarSensorSpec,
        est: &EstimatorSpec,
    ) -> Result<ridelab_design::kalman::KalmanDesign, ridelab_design::kalman::KalmanError> {
        let nominal = QuarterCar::new(self.nominal_vehicle())
            .expect("[controller.nominal] is checked by every constructor");
        let model = ridelab_design::quarter_car_estimator_model(
            &nominal,
            &car.signals,
            &est.noise,
            est.road_intensity,
            self.sample_time,
        )?;
        ridelab_design::steady_state_kalman(&model)
    }

    /// The signals a car's sensors read and their noise and quantisation, when the
    /// controller runs on them (docs/model.md §16).
    pub fn car_sensors(&self) -> Option<&CarSensorSpec> {
        self.car_sensors.as_ref()
    }

    /// `[estimator]` (docs/model.md §16), with [`Self::car_sensors`].
    pub fn estimator(&self) -> Option<&EstimatorSpec> {
        self.estimator.as_ref()
    }

    /// Build the controller `spec` on this scenario's nominal model (for `lqr`: its gain
    /// designed on the nominal vehicle at this sample time, [`Self::lqr_gain`]).
    pub fn build_controller(&self, spec: &ControllerSpec) -> Result<AnyController, InputError> {
        spec.check().map_err(|(k, what)| {
            InputError(format!("{}: [controller] {k}: {what}", self.file_name()))
        })?;
        self.with_law_model(|on| spec.law(on))
            .map_err(|e| InputError(format!("{}: [controller]: {e}", self.file_name())))
    }

    /// `f` of what a quarter car's law is built on: the controller's nominal model, the
    /// nominal vehicle at this sample time (an LQR design), the actuator's force limit.
    pub fn with_law_model<R>(&self, f: impl FnOnce(&controller::LawModel<'_>) -> R) -> R {
        let vehicle = self.nominal_vehicle();
        f(&controller::LawModel {
            model: self.nominal_model(),
            quarter_car: Some((&vehicle, self.sample_time)),
            force_limit: self.actuator.force_limit,
        })
    }

    /// The LQR gain `K` (for `c = −K·m`: N/m, N·s/m, N/m, N·s/m) of an `lqr` `spec`:
    /// the discrete LQR design of docs/model.md §12 on [`Self::nominal_vehicle`] at
    /// [`Self::sample_time`]. Another kind is an error.
    pub fn lqr_gain(&self, spec: &ControllerSpec) -> Result<[f64; 4], InputError> {
        let Some(lqr) = spec.as_kind::<controller::LqrSpec>() else {
            return Err(InputError(format!(
                "kind \"{}\" has no LQR gain",
                spec.kind().name()
            )));
        };
        lqr.gain(&self.nominal_vehicle(), self.sample_time)
            .map_err(|e| InputError(format!("{}: [controller]: {e}", self.file_name())))
    }

    /// Whether `spec` can run on this scenario's car: its parameters, and the LQR design
    /// on the nominal model (the quarter car's [`Self::build_controller`], or the half
    /// car's laws per axle and its 2 × 8 design).
    pub fn check_controller(&self, spec: &ControllerSpec) -> Result<(), InputError> {
        match &self.half {
            None => self.build_controller(spec).map(|_| ()),
            Some(_) => {
                spec.check().map_err(|(k, what)| {
                    InputError(format!("{}: [controller] {k}: {what}", self.file_name()))
                })?;
                crate::half_car::check_controller(&crate::half_car::setup(self)?, spec)
                    .map_err(|e| InputError(format!("{}: {e}", self.file_name())))
            }
        }
    }

    /// The mass `ms` (kg) of `Δ = D/ms` in the stability conditions (docs/model.md §4): the
    /// quarter car's sprung mass; on the half car, where `d` acts on each axle, the
    /// lighter corner's share of the body (`ms·b/(a+b)` or `ms·a/(a+b)`, §14), whose
    /// conditions are then the stricter.
    pub fn disturbed_mass(&self) -> f64 {
        match &self.half {
            None => self.vehicle.sprung_mass,
            Some(h) => match ridelab_model::HalfCar::new(h.car) {
                Ok(car) => {
                    let [front, rear] = car.corner_masses();
                    front.min(rear)
                }
                // validated when read; NaN makes every condition fail rather than pass
                Err(_) => f64::NAN,
            },
        }
    }

    /// The stability conditions of docs/model.md §4 for `spec` with the tuning's disturbance bound
    /// (`None` for kinds without such conditions).
    pub fn stability(&self, spec: &ControllerSpec) -> Option<Stability> {
        // Δ = D/ms with the plant's mass: the disturbance acts on the real car
        let delta = stability::delta(self.tuning.disturbance_bound, self.disturbed_mass());
        spec.stability(delta)
    }

    /// The scenario with every default filled in, as TOML that reads back to an equal
    /// scenario (units in comments).
    pub fn to_toml(&self) -> String {
        emit::to_toml(self)
    }
}

#[cfg(test)]
mod tests;
