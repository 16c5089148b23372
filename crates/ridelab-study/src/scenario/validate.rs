//! The raw tables ([`super::raw`]) checked once into a [`Scenario`]: defaults filled in,
//! ranges checked, keys that do not apply to the chosen kind refused.
//!
//! One rule for every table with a `kind` (road, disturbance, controller, actuator) and
//! for `[uncertainty]`'s draws: a key that the chosen kind does not read is an error that
//! names the kinds that would, e.g. `[controller] k1 is a parameter of kind "hosmc", not
//! of "smc"`. Every message names the file, the table and the key.

use std::fmt;
use std::path::Path;

use ridelab_model::road::{IsoClass, IsoSettings};
use ridelab_model::{
    CarSignal, Disturbance, HalfCar, HalfCarParams, ModelError, QuarterCar, QuarterCarParams, Road,
};

use super::controller::{self, ControllerKind, ControllerSpec};
use super::raw::{self, Num, RawScenario, Unit};
use super::road::{self, CsvError, RoadSpec};
use super::spec::{
    self, ActuatorKind, ActuatorSpec, CarSensorSpec, Distribution, Domain, EstimatorSpec,
    FrequencySpec, ParamKey, SensorSpec, TuningSpec, UncertaintySpec, VelocitySource,
    INDICATOR_NAMES, PAPER_OBJECTIVES,
};
use super::tunable::{kinds_phrase, tuned_parameter};
use super::{HalfCarSpec, InputError, Nominal, Scenario};

/// Messages about one table of one file.
struct Ctx<'a> {
    file: &'a str,
    table: &'a str,
}

impl Ctx<'_> {
    fn err(&self, key: &str, what: impl fmt::Display) -> InputError {
        InputError(format!("{}: [{}] {key}: {what}", self.file, self.table))
    }

    fn table_err(&self, what: impl fmt::Display) -> InputError {
        InputError(format!("{}: [{}]: {what}", self.file, self.table))
    }

    /// A check's `(key, what)` as an error of this table.
    fn check(&self, r: Result<(), (&'static str, String)>) -> Result<(), InputError> {
        r.map_err(|(key, what)| self.err(key, what))
    }

    fn finite<U: Unit>(
        &self,
        key: &'static str,
        v: Option<Num<U>>,
        d: f64,
    ) -> Result<f64, InputError> {
        let x = v.map_or(d, |n| n.0);
        self.check(spec::finite::<U>(key, x)).map(|_| x)
    }

    fn positive<U: Unit>(
        &self,
        key: &'static str,
        v: Option<Num<U>>,
        d: f64,
    ) -> Result<f64, InputError> {
        let x = v.map_or(d, |n| n.0);
        self.check(spec::positive::<U>(key, x)).map(|_| x)
    }

    fn non_negative<U: Unit>(
        &self,
        key: &'static str,
        v: Option<Num<U>>,
        d: f64,
    ) -> Result<f64, InputError> {
        let x = v.map_or(d, |n| n.0);
        self.check(spec::non_negative::<U>(key, x)).map(|_| x)
    }

    /// Every key `given` must be one that `kind` reads, per `owners`.
    fn applies(
        &self,
        kind: &str,
        given: &[&str],
        owners: &[(&str, &[&str])],
    ) -> Result<(), InputError> {
        for key in given {
            let kinds = owners
                .iter()
                .find(|(k, _)| k == key)
                .map_or(&[][..], |(_, o)| *o);
            if !kinds.contains(&kind) {
                return Err(self.not_of(key, kinds, kind));
            }
        }
        Ok(())
    }

    fn not_of(&self, key: &str, kinds: &[&str], kind: &str) -> InputError {
        InputError(format!(
            "{}: [{}] {key} is a parameter of {}, not of \"{kind}\"; remove it (on the command line: --unset {}.{key}) or choose that kind",
            self.file,
            self.table,
            kinds_phrase(kinds),
            self.table
        ))
    }
}

/// `kinds "smc", "hosmc" and "lqr"`: the kinds whose law reads a model of the car.
fn model_users() -> String {
    let users: Vec<&str> = ControllerKind::ALL
        .iter()
        .filter(|k| k.uses_model())
        .map(|k| k.name())
        .collect();
    kinds_phrase(&users)
}

/// Validate a raw scenario; `dir` resolves a csv road's relative path.
pub(super) fn scenario(
    raw: RawScenario,
    file: &str,
    dir: Option<&Path>,
) -> Result<Scenario, InputError> {
    let ctx = |table| Ctx { file, table };
    let model = raw
        .vehicle
        .as_ref()
        .and_then(|v| v.model)
        .map_or("quarter_car", |c| c.0);
    let mut raw_controller = raw.controller.unwrap_or_default();
    let mut raw_road = raw.road.unwrap_or_default();
    let mut half_nominal_given = false;
    let (vehicle, half) = if model == "half_car" {
        let vctx = ctx("vehicle");
        let rv = raw
            .vehicle
            .as_ref()
            .expect("the model was given in [vehicle]");
        only_model_keys(&vctx, &rv.quarter_keys(), "quarter car", "half_car")?;
        let car = half_car(&vctx, rv, &HalfCarParams::DEFAULT)?;
        half_nominal_given = raw_controller.nominal.is_some();
        let nominal = match raw_controller.nominal.take() {
            None => car,
            Some(n) => {
                let nctx = ctx("controller.nominal");
                if n.model.is_some() {
                    return Err(nctx.err(
                        "model",
                        "the controller's model is the [vehicle]'s; remove the key",
                    ));
                }
                only_model_keys(&nctx, &n.quarter_keys(), "quarter car", "half_car")?;
                if n.sprung_mass.is_none() && n.half_keys().is_empty() {
                    car
                } else {
                    half_car(&nctx, &n, &car)?
                }
            }
        };
        let q_pitch_acceleration = Ctx {
            file,
            table: "controller",
        }
        .non_negative(
            "q_pitch_acceleration",
            raw_controller.q_pitch_acceleration,
            1.0,
        )?;
        let speed = ctx("road").positive("speed", raw_road.speed, DEFAULT_SPEED)?;
        if raw_road.kind.map_or("bump", |c| c.0) != "iso8608" {
            // the car's speed, read here for every road kind
            raw_road.speed = None;
        }
        (
            QuarterCarParams::PAPER,
            Some(HalfCarSpec {
                car,
                nominal,
                speed,
                q_pitch_acceleration,
            }),
        )
    } else {
        if let Some(rv) = &raw.vehicle {
            only_model_keys(&ctx("vehicle"), &rv.half_keys(), "half car", "quarter_car")?;
        }
        if let Some(n) = &raw_controller.nominal {
            let nctx = ctx("controller.nominal");
            only_model_keys(&nctx, &n.half_keys(), "half car", "quarter_car")?;
            if n.model.is_some() {
                return Err(nctx.err(
                    "model",
                    "the controller's model is the [vehicle]'s; remove the key",
                ));
            }
        }
        if raw_controller.q_pitch_acceleration.is_some() {
            return Err(ctx("controller").err(
                "q_pitch_acceleration",
                "applies to the half car's LQR ([vehicle] model = \"half_car\"); remove it",
            ));
        }
        (
            vehicle(&ctx("vehicle"), raw.vehicle, &QuarterCarParams::PAPER)?,
            None,
        )
    };
    let road = road(&ctx("road"), raw_road, dir)?;
    let disturbance = disturbance(&ctx("disturbance"), raw.disturbance.unwrap_or_default())?;
    let (controller, nominal) = controller(file, raw_controller, &vehicle)?;
    if half_nominal_given && !controller.kind().uses_model() {
        return Err(ctx("controller.nominal").table_err(format!(
            "the controller's model is read by {}, not by \"{}\"; remove the table or choose one of those kinds",
            model_users(),
            controller.kind().name()
        )));
    }
    let actuator = actuator(&ctx("actuator"), raw.actuator.unwrap_or_default())?;
    if half.is_some() && controller.reference() != controller::ReferenceSpec::Zero {
        return Err(ctx("controller").err(
            "reference",
            "\"skyhook\" is the quarter car's so far; the half car's corners track x1r = 0",
        ));
    }
    if half.is_some() && matches!(actuator.kind, ActuatorKind::SemiActive { .. }) {
        return Err(ctx("actuator").err(
            "kind",
            "\"semi_active\" is a damper of the quarter car so far; the half car's \
             actuators are \"ideal\" or \"first_order\"",
        ));
    }
    ctx("actuator").check(actuator.check_with_damping(vehicle.suspension_damping))?;
    ctx("controller").check(controller.check_with(&actuator))?;
    let (sensors, car_sensors) = sensors(&ctx("sensors"), raw.sensors.unwrap_or_default())?;
    if half.is_some() && car_sensors.is_some() {
        return Err(ctx("sensors").err(
            "signals",
            "a car's signals and their estimator are the quarter car's so far; the half car's \
             controllers read the corners' states",
        ));
    }
    let estimator = estimator(
        &ctx("estimator"),
        raw.estimator,
        car_sensors.as_ref(),
        road.road(),
    )?;
    let (duration, sample_time) =
        simulation(&ctx("simulation"), raw.simulation.unwrap_or_default())?;
    check_delay(&ctx("actuator"), &actuator, duration, sample_time)?;
    let names: &[&'static str] = match half {
        Some(_) => &crate::half_car::HalfCarIndicators::NAMES,
        None => INDICATOR_NAMES,
    };
    let tuning = tuning(file, raw.tuning.unwrap_or_default(), &disturbance, names)?;
    let uncertainty = uncertainty(
        file,
        raw.uncertainty.unwrap_or_default(),
        &actuator,
        &disturbance,
        half.is_some(),
    )?;
    let frequency = frequency(&ctx("frequency"), raw.frequency.unwrap_or_default())?;
    let mut s = Scenario {
        source: None,
        // named so in the messages of what it builds (the estimator's design below);
        // the readers then set where it came from
        text_name: Some(file.to_string()),
        vehicle,
        half,
        road,
        disturbance,
        controller,
        nominal,
        actuator,
        sensors,
        car_sensors,
        estimator,
        sensing: None,
        duration,
        sample_time,
        tuning,
        uncertainty,
        frequency,
        compare: Default::default(),
    };
    // the estimator's design can fail (signals that do not see the state): before any run
    s.sensing = s.design_sensing()?;
    Ok(s)
}

/// The half car's default speed `V` (m/s), docs/model.md §14.
pub const DEFAULT_SPEED: f64 = 20.0;

/// `given` keys of the other car's model are errors that name them.
fn only_model_keys(ctx: &Ctx, given: &[&str], other: &str, model: &str) -> Result<(), InputError> {
    match given.first() {
        None => Ok(()),
        Some(key) => Err(ctx.err(
            key,
            format!("is a key of the {other}, not of model = \"{model}\" (docs/model.md §1, §14)"),
        )),
    }
}

/// The half car's parameters of `[vehicle]` (or `[controller.nominal]`), each key given
/// else `base`'s, checked: masses, the inertia, the distances and the stiffnesses > 0,
/// the dampings ≥ 0, all finite.
fn half_car(
    ctx: &Ctx,
    r: &raw::RawVehicle,
    base: &HalfCarParams,
) -> Result<HalfCarParams, InputError> {
    let b = base;
    let p = HalfCarParams {
        sprung_mass: ctx.positive("sprung_mass", r.sprung_mass, b.sprung_mass)?,
        pitch_inertia: ctx.positive("pitch_inertia", r.pitch_inertia, b.pitch_inertia)?,
        front_distance: ctx.positive("front_distance", r.front_distance, b.front_distance)?,
        rear_distance: ctx.positive("rear_distance", r.rear_distance, b.rear_distance)?,
        front_suspension_stiffness: ctx.positive(
            "front_suspension_stiffness",
            r.front_suspension_stiffness,
            b.front_suspension_stiffness,
        )?,
        rear_suspension_stiffness: ctx.positive(
            "rear_suspension_stiffness",
            r.rear_suspension_stiffness,
            b.rear_suspension_stiffness,
        )?,
        front_suspension_damping: ctx.non_negative(
            "front_suspension_damping",
            r.front_suspension_damping,
            b.front_suspension_damping,
        )?,
        rear_suspension_damping: ctx.non_negative(
            "rear_suspension_damping",
            r.rear_suspension_damping,
            b.rear_suspension_damping,
        )?,
        front_unsprung_mass: ctx.positive(
            "front_unsprung_mass",
            r.front_unsprung_mass,
            b.front_unsprung_mass,
        )?,
        rear_unsprung_mass: ctx.positive(
            "rear_unsprung_mass",
            r.rear_unsprung_mass,
            b.rear_unsprung_mass,
        )?,
        front_tire_stiffness: ctx.positive(
            "front_tire_stiffness",
            r.front_tire_stiffness,
            b.front_tire_stiffness,
        )?,
        rear_tire_stiffness: ctx.positive(
            "rear_tire_stiffness",
            r.rear_tire_stiffness,
            b.rear_tire_stiffness,
        )?,
        front_tire_damping: ctx.non_negative(
            "front_tire_damping",
            r.front_tire_damping,
            b.front_tire_damping,
        )?,
        rear_tire_damping: ctx.non_negative(
            "rear_tire_damping",
            r.rear_tire_damping,
            b.rear_tire_damping,
        )?,
    };
    // each in range, they may still make equations of motion that overflow
    HalfCar::new(p).map_err(|e| match e {
        ModelError::Overflow(key) => ctx.err(key, OVERFLOW),
        e => ctx.table_err(e),
    })?;
    Ok(p)
}

/// The message of a car whose equations overflow, after `[TABLE] MASS: `.
const OVERFLOW: &str = "the car's equations of motion overflow: a stiffness, damping or lever arm \
                        divided by it is not a finite number (it is too small for them, or they \
                        too large)";

/// The first vehicle parameter out of range: masses and the tire stiffness > 0 (a tire
/// without stiffness carries no load: no car), the others ≥ 0, all finite.
pub(super) fn check_vehicle(p: &QuarterCarParams) -> Result<(), (&'static str, String)> {
    spec::positive::<raw::Kg>("sprung_mass", p.sprung_mass)?;
    spec::positive::<raw::Kg>("unsprung_mass", p.unsprung_mass)?;
    spec::non_negative::<raw::NPerM>("suspension_stiffness", p.suspension_stiffness)?;
    spec::non_negative::<raw::NsPerM>("suspension_damping", p.suspension_damping)?;
    spec::positive::<raw::NPerM>("tire_stiffness", p.tire_stiffness)?;
    spec::non_negative::<raw::NsPerM>("tire_damping", p.tire_damping)?;
    // each in range, they may still make equations of motion that overflow
    match QuarterCar::new(*p) {
        Ok(_) => Ok(()),
        Err(ModelError::Overflow(key)) => Err((key, OVERFLOW.to_string())),
        Err(e) => Err(("sprung_mass", e.to_string())),
    }
}

fn raw_vehicle_values(v: &raw::RawVehicle) -> Nominal {
    let n = |x: &Option<Num<raw::Kg>>| x.map(|n| n.0);
    let s = |x: &Option<Num<raw::NPerM>>| x.map(|n| n.0);
    let d = |x: &Option<Num<raw::NsPerM>>| x.map(|n| n.0);
    Nominal([
        n(&v.sprung_mass),
        n(&v.unsprung_mass),
        s(&v.suspension_stiffness),
        d(&v.suspension_damping),
        s(&v.tire_stiffness),
        d(&v.tire_damping),
    ])
}

fn vehicle(
    ctx: &Ctx,
    raw: Option<raw::RawVehicle>,
    base: &QuarterCarParams,
) -> Result<QuarterCarParams, InputError> {
    let p = raw
        .map_or(Nominal::default(), |r| raw_vehicle_values(&r))
        .apply(base);
    ctx.check(check_vehicle(&p))?;
    Ok(p)
}

fn road(ctx: &Ctx, r: raw::RawRoad, dir: Option<&Path>) -> Result<RoadSpec, InputError> {
    let kind = r.kind.map_or("bump", |c| c.0);
    ctx.applies(kind, &r.given(), road::KEY_OWNERS)?;
    let model = |e: ridelab_model::ModelError| ctx.table_err(e);
    Ok(match kind {
        "flat" => RoadSpec::from(Road::Flat),
        "bump" => {
            let height = ctx.finite("height", r.height, 0.02)?;
            let start = ctx.non_negative("start", r.start, 1.0)?;
            let length = ctx.positive("length", r.length, 0.25)?;
            RoadSpec::bump(height, start, length).map_err(model)?
        }
        "sine" => {
            let amplitude = ctx.finite("amplitude", r.amplitude, 0.01)?;
            let frequency = ctx.non_negative("frequency", r.frequency, 1.0)?;
            RoadSpec::sine(amplitude, frequency).map_err(model)?
        }
        "step" => {
            let height = ctx.finite("height", r.height, 0.02)?;
            let start = ctx.non_negative("start", r.start, 1.0)?;
            RoadSpec::step(height, start).map_err(model)?
        }
        "csv" => {
            let Some(raw::Text(path)) = r.path else {
                return Err(ctx.err(
                    "path",
                    "missing; expected a path to a CSV file (relative to the scenario's folder)",
                ));
            };
            RoadSpec::csv(&path, dir).map_err(|e| match e {
                CsvError::Read { file, why } => ctx.err(
                    "path",
                    format!("cannot read the road file {}: {why}", file.display()),
                ),
                CsvError::Content { file, why } => InputError(format!(
                    "{}: {why} (road file named by [road] path in {})",
                    file.display(),
                    ctx.file
                )),
            })?
        }
        "table" => {
            let knots = |key: &'static str, v: Option<raw::NumList>, what: &str| {
                v.map(|l| l.0).ok_or_else(|| {
                    ctx.err(
                        key,
                        format!(
                            "missing; expected an array of the knots' {what}, as many as in \
                             the other of time_s and height_m"
                        ),
                    )
                })
            };
            let times = knots("time_s", r.time_s, "times (s), strictly increasing")?;
            let heights = knots("height_m", r.height_m, "heights (m)")?;
            if times.len() != heights.len() {
                return Err(ctx.err(
                    "height_m",
                    format!(
                        "has {} heights for the {} times of time_s; expected one per time",
                        heights.len(),
                        times.len()
                    ),
                ));
            }
            RoadSpec::table(times, heights).map_err(|e| match e {
                ridelab_model::ModelError::Table(why) => ctx.err(
                    "time_s",
                    format!("{why} (the knots time_s[j], height_m[j] as rows j = 1, 2, …)"),
                ),
                e => model(e),
            })?
        }
        "iso8608" => {
            let d = IsoSettings::default();
            let class = r
                .class
                .map_or(Some(d.class), |c| IsoClass::parse(c.0))
                .expect("the names of raw::IsoClasses parse");
            let settings = IsoSettings {
                class,
                speed: ctx.positive("speed", r.speed, d.speed)?,
                seed: r.seed.map_or(d.seed, |i| i.0 as u64),
                harmonics: r.harmonics.map_or(d.harmonics, |i| i.0 as usize),
                min_spatial_frequency: ctx.positive(
                    "min_spatial_frequency",
                    r.min_spatial_frequency,
                    d.min_spatial_frequency,
                )?,
                max_spatial_frequency: ctx.positive(
                    "max_spatial_frequency",
                    r.max_spatial_frequency,
                    d.max_spatial_frequency,
                )?,
            };
            if settings.max_spatial_frequency <= settings.min_spatial_frequency {
                return Err(ctx.err(
                    "max_spatial_frequency",
                    "expected a number > min_spatial_frequency",
                ));
            }
            if settings.harmonics > 100_000 {
                return Err(ctx.err("harmonics", "expected at most 100000"));
            }
            RoadSpec::iso8608(settings).map_err(model)?
        }
        other => unreachable!("raw::RoadKinds has no {other}"),
    })
}

/// Which keys of `[disturbance]` each kind takes.
const DISTURBANCE_OWNERS: &[(&str, &[&str])] =
    &[("amplitude", &["sine"]), ("frequency", &["sine"])];

fn disturbance(ctx: &Ctx, r: raw::RawDisturbance) -> Result<Disturbance, InputError> {
    let kind = r.kind.map_or("sine", |c| c.0);
    ctx.applies(kind, &r.given(), DISTURBANCE_OWNERS)?;
    match kind {
        "none" => Ok(Disturbance::None),
        "sine" => {
            let amplitude = ctx.finite("amplitude", r.amplitude, 1.0)?;
            let frequency = ctx.non_negative("frequency", r.frequency, 1.0)?;
            Disturbance::sine(amplitude, frequency).map_err(|e| ctx.table_err(e))
        }
        other => unreachable!("raw::DisturbanceKinds has no {other}"),
    }
}

fn controller(
    file: &str,
    r: raw::RawController,
    vehicle: &QuarterCarParams,
) -> Result<(ControllerSpec, Nominal), InputError> {
    let ctx = Ctx {
        file,
        table: "controller",
    };
    let kind = ControllerKind::parse(r.kind.map_or("hosmc", |c| c.0))
        .expect("the names of raw::ControllerKinds parse");
    if r.nominal.is_some() && !kind.uses_model() {
        return Err(Ctx {
            file,
            table: "controller.nominal",
        }
        .table_err(format!(
            "the controller's model is read by {}, not by \"{}\"; remove the table or choose one of those kinds",
            model_users(),
            kind.name()
        )));
    }
    // a key of another kind names that kind; a key of none is unknown
    let owners = controller::key_owners();
    for key in r.given() {
        match owners.iter().find(|(k, _)| *k == key) {
            Some((_, kinds)) if kinds.contains(&kind.name()) => {}
            Some((_, kinds)) => return Err(ctx.not_of(key, kinds, kind.name())),
            None => {
                let mut expected: Vec<&str> = vec!["kind"];
                expected.extend(owners.iter().map(|(k, _)| *k));
                return Err(ctx.table_err(format!(
                    "unknown key `{key}`; expected one of: {}",
                    expected.join(", ")
                )));
            }
        }
    }
    let spec = kind.read(file, r.keys, vehicle).map_err(|e| match e {
        controller::ReadError::Input(e) => e,
        controller::ReadError::Value(key, what) => ctx.err(key, what),
    })?;
    ctx.check(spec.check())?;
    let nominal = match r.nominal {
        None => Nominal::default(),
        Some(n) => {
            let nctx = Ctx {
                file,
                table: "controller.nominal",
            };
            let n = raw_vehicle_values(&n);
            nctx.check(check_vehicle(&n.apply(vehicle)))?;
            n
        }
    };
    Ok((spec, nominal))
}

fn actuator(ctx: &Ctx, r: raw::RawActuator) -> Result<ActuatorSpec, InputError> {
    let kind = r.kind.map_or("ideal", |c| c.0);
    let given: Vec<&str> = [
        ("time_constant", r.time_constant.is_some()),
        ("damping_min", r.damping_min.is_some()),
        ("damping_max", r.damping_max.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, g)| g.then_some(k))
    .collect();
    ctx.applies(
        kind,
        &given,
        &[
            ("time_constant", &["first_order"]),
            ("damping_min", &["semi_active"]),
            ("damping_max", &["semi_active"]),
        ],
    )?;
    let d = ActuatorSpec::IDEAL;
    let needed = |key: &str, n: Option<raw::Num<raw::NsPerM>>| {
        n.map(|n| n.0).ok_or_else(|| {
            ctx.err(
                key,
                "is needed by kind = \"semi_active\": the damper's range of coefficients \
                 (N·s/m), which contains [vehicle] suspension_damping (docs/model.md §8.5)",
            )
        })
    };
    let a = ActuatorSpec {
        kind: match kind {
            "ideal" => ActuatorKind::Ideal,
            "first_order" => ActuatorKind::FirstOrder {
                time_constant: r
                    .time_constant
                    .map_or(ActuatorSpec::DEFAULT_TIME_CONSTANT, |n| n.0),
            },
            "semi_active" => ActuatorKind::SemiActive {
                damping_min: needed("damping_min", r.damping_min)?,
                damping_max: needed("damping_max", r.damping_max)?,
            },
            other => unreachable!("raw::ActuatorKinds has no {other}"),
        },
        force_limit: r.force_limit.map_or(d.force_limit, |n| n.0),
        rate_limit: r.rate_limit.map_or(d.rate_limit, |n| n.0),
        delay_samples: r.delay_samples.map_or(0, |i| i.0 as usize),
    };
    ctx.check(a.check())?;
    Ok(a)
}

/// The names `[sensors] signals` takes: the state's (today's loop), then a car's.
const STATE_SIGNALS: [&str; 4] = ["ys", "ys_dot", "yus", "yus_dot"];

fn sensors(
    ctx: &Ctx,
    r: raw::RawSensors,
) -> Result<(SensorSpec, Option<CarSensorSpec>), InputError> {
    let d = SensorSpec::IDEAL;
    let velocity = match r.velocity.map_or("measured", |c| c.0) {
        "measured" => VelocitySource::Measured,
        "difference" => VelocitySource::Difference,
        other => unreachable!("raw::VelocityNames has no {other}"),
    };
    let seed = r.seed.map_or(d.seed, |i| i.0 as u64);
    let names = r.signals.map(|l| l.0);
    let state = names
        .as_ref()
        .is_none_or(|n| n.iter().map(String::as_str).eq(STATE_SIGNALS));
    if state {
        let four = |key: &str, v: Option<raw::NumList>| -> Result<[f64; 4], InputError> {
            match v {
                None => Ok([0.0; 4]),
                Some(raw::NumList(v)) => v.as_slice().try_into().map_err(|_| {
                    ctx.err(
                        key,
                        format!(
                            "expected an array of 4 numbers ({}), found an array of {}",
                            raw::StateUnits::NAME,
                            v.len()
                        ),
                    )
                }),
            }
        };
        let s = SensorSpec {
            noise: four("noise", r.noise)?,
            quantization: four("quantization", r.quantization)?,
            velocity,
            seed,
        };
        ctx.check(s.check())?;
        return Ok((s, None));
    }
    let names = names.unwrap_or_default();
    let mut signals = Vec::new();
    for name in &names {
        let signal = CarSignal::parse(name).ok_or_else(|| {
            let why = if STATE_SIGNALS.contains(&name.as_str()) {
                format!(
                    "\"{name}\" is an absolute position, which a car cannot measure: the \
                     estimator works over the road; a car's signals are {}, or the four \
                     states [\"ys\", \"ys_dot\", \"yus\", \"yus_dot\"] alone (docs/model.md §16)",
                    car_signal_names()
                )
            } else {
                format!(
                    "unknown signal \"{name}\"; expected {} (docs/model.md §16)",
                    car_signal_names()
                )
            };
            ctx.err("signals", why)
        })?;
        if signals.contains(&signal) {
            return Err(ctx.err("signals", format!("\"{name}\" is listed twice")));
        }
        signals.push(signal);
    }
    if signals.is_empty() {
        return Err(ctx.err(
            "signals",
            format!("expected at least one of {}", car_signal_names()),
        ));
    }
    if velocity == VelocitySource::Difference {
        return Err(ctx.err(
            "velocity",
            "\"difference\" differences the state's measured positions; with a car's signals \
             the velocities are the estimator's: remove it",
        ));
    }
    let units = signal_units(&signals);
    let per_signal = |key: &str, v: Option<raw::NumList>| -> Result<Vec<f64>, InputError> {
        let v = v.map_or_else(|| vec![0.0; signals.len()], |l| l.0);
        if v.len() != signals.len() {
            return Err(ctx.err(
                key,
                format!(
                    "expected an array of {} numbers, one per signal ({units}), found an array of {}",
                    signals.len(),
                    v.len()
                ),
            ));
        }
        if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            return Err(ctx.err(
                key,
                format!("expected finite numbers >= 0 ({units}), found {x}"),
            ));
        }
        Ok(v)
    };
    let car = CarSensorSpec {
        noise: per_signal("noise", r.noise)?,
        quantization: per_signal("quantization", r.quantization)?,
        signals,
    };
    Ok((
        SensorSpec {
            seed,
            ..SensorSpec::IDEAL
        },
        Some(car),
    ))
}

/// `"ys_dot", "yus_dot", …`: the names of a car's signals.
fn car_signal_names() -> String {
    CarSignal::ALL
        .iter()
        .map(|s| format!("\"{}\"", s.name()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `m/s², m` for `[ys_ddot, suspension_travel]`.
fn signal_units(signals: &[CarSignal]) -> String {
    signals
        .iter()
        .map(|s| s.unit())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `[estimator]` on the sensors `car` (required with them, refused without), the road
/// intensity by default from an ISO 8608 `road`.
fn estimator(
    ctx: &Ctx,
    r: Option<raw::RawEstimator>,
    car: Option<&CarSensorSpec>,
    road: &Road,
) -> Result<Option<EstimatorSpec>, InputError> {
    let kind = r.as_ref().and_then(|r| r.kind).map_or("none", |c| c.0);
    let car = match (kind, car) {
        ("none", None) => {
            if let Some(r) = &r {
                let given = [
                    ("road_intensity", r.road_intensity.is_some()),
                    ("noise", r.noise.is_some()),
                ];
                if let Some((key, _)) = given.iter().find(|(_, g)| *g) {
                    return Err(ctx.err(
                        key,
                        "is a key of kind = \"kalman\", not of \"none\"; remove it or choose that kind",
                    ));
                }
            }
            return Ok(None);
        }
        ("none", Some(car)) => {
            return Err(ctx.table_err(format!(
                "[sensors] signals = [{}] are not the state the laws read: add [estimator] \
                 kind = \"kalman\" to estimate it (docs/model.md §16)",
                car.signals
                    .iter()
                    .map(|s| format!("\"{}\"", s.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            )))
        }
        ("kalman", None) => {
            return Err(ctx.err(
                "kind",
                "\"kalman\" estimates the state from a car's signals: list them in [sensors] \
                 signals (e.g. [\"ys_ddot\", \"suspension_travel\"]); with the state measured \
                 the laws need no estimator",
            ))
        }
        ("kalman", Some(car)) => car,
        (other, _) => unreachable!("raw::EstimatorKinds has no {other}"),
    };
    let r = r.unwrap_or_default();
    let road_intensity = match (r.road_intensity, road) {
        (Some(w), _) => w.0,
        (None, Road::Iso8608(iso)) => {
            let s = iso.settings();
            ridelab_design::road_velocity_intensity(s.class.gd_n0(), s.speed)
        }
        (None, _) => {
            return Err(ctx.err(
                "road_intensity",
                "is needed unless [road] kind = \"iso8608\" (whose class and speed give it): \
                 the intensity W (m²/s) of the white road rate the filter assumes, e.g. \
                 1.0e-3 for class C at 20 m/s (docs/model.md §16)",
            ))
        }
    };
    ctx.check(spec::positive::<raw::RoadIntensity>(
        "road_intensity",
        road_intensity,
    ))?;
    let units = signal_units(&car.signals);
    let given_noise = r.noise.is_some();
    let noise = match r.noise {
        Some(raw::NumList(v)) => {
            if v.len() != car.signals.len() {
                return Err(ctx.err(
                    "noise",
                    format!(
                        "expected an array of {} numbers, one per signal of [sensors] signals ({units}), found an array of {}",
                        car.signals.len(),
                        v.len()
                    ),
                ));
            }
            v
        }
        None => car.noise.clone(),
    };
    if let Some((i, x)) = noise
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x > 0.0))
    {
        let whence = if given_noise {
            "".to_string()
        } else {
            " (the sensors' own, [sensors] noise)".to_string()
        };
        return Err(ctx.err(
            "noise",
            format!(
                "the filter needs each signal's noise > 0: {} has {x}{whence}; give the sensors' \
                 real noise in [sensors] noise, or the filter's in [estimator] noise ({units})",
                car.signals[i].name()
            ),
        ));
    }
    Ok(Some(EstimatorSpec {
        road_intensity,
        noise,
    }))
}

fn simulation(ctx: &Ctx, r: raw::RawSimulation) -> Result<(f64, f64), InputError> {
    let duration = ctx.positive("duration", r.duration, 10.0)?;
    let sample_time = ctx.positive("sample_time", r.sample_time, 1e-3)?;
    check_sampling(ctx, duration, sample_time)?;
    Ok((duration, sample_time))
}

/// A delay of at least the run's samples: no command ever reaches the car.
fn check_delay(
    ctx: &Ctx,
    a: &ActuatorSpec,
    duration: f64,
    sample_time: f64,
) -> Result<(), InputError> {
    let samples = ridelab_sim::sample_count(duration, sample_time).unwrap_or(usize::MAX);
    if a.delay_samples >= samples {
        return Err(ctx.err(
            "delay_samples",
            format!(
                "expected fewer samples than the run has ({samples}: [simulation] duration / sample_time), found {}: no command would reach the car",
                a.delay_samples
            ),
        ));
    }
    Ok(())
}

fn check_sampling(ctx: &Ctx, duration: f64, sample_time: f64) -> Result<(), InputError> {
    ridelab_sim::sample_count(duration, sample_time)
        .map(|_| ())
        .map_err(|e| {
            let key = match e {
                ridelab_sim::SimError::SampleTime(_) => "sample_time",
                _ => "duration",
            };
            ctx.err(key, e)
        })
}

/// `sample_time` for an existing scenario (same messages as a file's).
pub(super) fn sample_time(file: &str, duration: f64, sample_time: f64) -> Result<(), InputError> {
    let ctx = Ctx {
        file,
        table: "simulation",
    };
    ctx.check(spec::positive::<raw::Second>("sample_time", sample_time))?;
    check_sampling(&ctx, duration, sample_time)
}

fn indicator_name(
    ctx: &Ctx,
    names: &[&'static str],
    key: &str,
    name: &str,
) -> Result<&'static str, InputError> {
    names.iter().find(|n| **n == name).copied().ok_or_else(|| {
        ctx.err(
            key,
            format!(
                "unknown indicator \"{name}\"; expected one of: {}",
                names.join(", ")
            ),
        )
    })
}

/// `[tuning]`; `known`: the indicators of the scenario's car (docs/model.md §5, §14).
fn tuning(
    file: &str,
    r: raw::RawTuning,
    disturbance: &Disturbance,
    known: &[&'static str],
) -> Result<TuningSpec, InputError> {
    let ctx = Ctx {
        file,
        table: "tuning",
    };
    let objectives = match r.objectives {
        None => PAPER_OBJECTIVES.to_vec(),
        Some(raw::Objectives::Preset(p)) => match p.as_str() {
            "paper" => PAPER_OBJECTIVES.to_vec(),
            "comfort" => spec::COMFORT_OBJECTIVES.to_vec(),
            _ => {
                return Err(ctx.err(
                    "objectives",
                    format!(
                        "unknown preset \"{p}\"; expected \"paper\" (psi1 … psi5), \"comfort\" ({}) or an array of indicator names",
                        spec::COMFORT_OBJECTIVES.join(", ")
                    ),
                ))
            }
        },
        Some(raw::Objectives::List(names)) => {
            if names.is_empty() {
                return Err(ctx.err("objectives", "expected at least one indicator to minimise"));
            }
            let mut out: Vec<&'static str> = Vec::new();
            for n in &names {
                let n = indicator_name(&ctx, known, "objectives", n)?;
                if out.contains(&n) {
                    return Err(ctx.err("objectives", format!("\"{n}\" is listed twice")));
                }
                out.push(n);
            }
            out
        }
    };
    let cctx = Ctx {
        file,
        table: "tuning.constraints",
    };
    let mut constraints = Vec::new();
    for (name, bound) in r.constraints.unwrap_or_default() {
        let name = known.iter().find(|n| **n == name).copied().ok_or_else(|| {
            cctx.table_err(format!(
                "unknown key `{name}`; expected one of: {}",
                known.join(", ")
            ))
        })?;
        cctx.check(spec::finite::<raw::IndicatorUnit>(name, bound.0))?;
        constraints.push((name, bound.0));
    }
    constraints.sort_by_key(|(n, _)| known.iter().position(|m| m == n));
    let (bounds, kind_bounds) = tuning_bounds(file, r.bounds.unwrap_or_default().0)?;
    Ok(TuningSpec {
        population: r.population.map(|i| i.0 as usize),
        generations: r.generations.map_or(100, |i| i.0 as usize),
        seed: r.seed.map_or(1, |i| i.0 as u64),
        stability_constraint: r.stability_constraint.is_some_and(|f| f.0),
        disturbance_bound: ctx.non_negative(
            "disturbance_bound",
            r.disturbance_bound,
            disturbance.bound(),
        )?,
        algorithm: r.algorithm.map_or("nsga2", |c| c.0),
        objectives,
        constraints,
        bounds,
        kind_bounds,
    })
}

/// `[tuning.bounds]`: `name = [lower, upper]` for a parameter some kind tunes (read by every
/// kind that tunes it), and `[tuning.bounds.KIND]` tables read by that kind only. Both are
/// checked against the tunable kinds here, before anything runs.
#[allow(clippy::type_complexity)]
fn tuning_bounds(
    file: &str,
    table: toml::Table,
) -> Result<
    (
        Vec<(&'static str, (f64, f64))>,
        Vec<(ControllerKind, &'static str, (f64, f64))>,
    ),
    InputError,
> {
    let bctx = Ctx {
        file,
        table: "tuning.bounds",
    };
    let read = |ctx: &Ctx, p: &super::TunedParameter, value| {
        let path: Vec<&str> = ctx.table.split('.').chain([p.name]).collect();
        let [lo, hi] = raw::read_seed_at(raw::Pair(p.unit), value, file, &path)?;
        p.check_bounds((lo, hi)).map_err(|e| ctx.err(p.name, e))?;
        Ok::<_, InputError>((lo, hi))
    };
    let mut bounds = Vec::new();
    let mut kind_bounds = Vec::new();
    for (key, value) in table {
        if let Some(tunable) = super::tunable::tunable_kinds().find(|t| t.kind().name() == key) {
            let kind = tunable.kind();
            let table_name = format!("tuning.bounds.{key}");
            let raw::Table(entries) = raw::read_at(value, file, &["tuning", "bounds", &key])?;
            let kctx = Ctx {
                file,
                table: &table_name,
            };
            for (name, value) in entries {
                let Some(p) = tunable.parameters().iter().find(|p| p.name == name) else {
                    let own: Vec<&str> = tunable.parameters().iter().map(|p| p.name).collect();
                    if tuned_parameter(&name).is_none() {
                        return Err(kctx.table_err(format!(
                            "unknown key `{name}`; expected one of: {}",
                            own.join(", ")
                        )));
                    }
                    return Err(kctx.err(
                        &name,
                        format!(
                            "is not a parameter that {key} tunes; expected one of: {}",
                            own.join(", ")
                        ),
                    ));
                };
                kind_bounds.push((kind, p.name, read(&kctx, p, value)?));
            }
        } else if let Some(p) = tuned_parameter(&key) {
            bounds.push((p.name, read(&bctx, &p, value)?));
        } else {
            let mut expected: Vec<&str> = Vec::new();
            for t in super::tunable::tunable_kinds() {
                for p in t.parameters() {
                    if !expected.contains(&p.name) {
                        expected.push(p.name);
                    }
                }
            }
            expected.extend(super::tunable::tunable_kinds().map(|t| t.kind().name()));
            return Err(bctx.table_err(format!(
                "unknown key `{key}`; expected one of: {}",
                expected.join(", ")
            )));
        }
    }
    let order = |name: &str| {
        super::tunable::tunable_kinds()
            .flat_map(|t| t.parameters().iter())
            .position(|p| p.name == name)
    };
    bounds.sort_by_key(|(name, _)| order(name));
    kind_bounds.sort_by_key(|(kind, name, _)| {
        (
            ControllerKind::ALL.iter().position(|k| k == kind),
            order(name),
        )
    });
    Ok((bounds, kind_bounds))
}

fn distribution(
    ctx: &Ctx,
    key: &'static str,
    p: ParamKey,
    uniform: Option<[f64; 2]>,
    normal: Option<[f64; 2]>,
) -> Result<Distribution, InputError> {
    let unit = p.unit();
    let d = match (uniform, normal) {
        (Some(_), Some(_)) => {
            return Err(ctx.err(key, "give one of uniform and normal, not both"));
        }
        (None, None) => return Err(ctx.err(
            key,
            "expected { uniform = [low, high] } or { normal = [mean, std] }, found an empty table",
        )),
        (Some([low, high]), None) => {
            if !(low.is_finite() && high.is_finite() && low < high) {
                return Err(ctx.err(
                    key,
                    format!("uniform: expected [low, high] with finite low < high ({unit}), found [{low}, {high}]"),
                ));
            }
            match p.domain() {
                Domain::Positive if low <= 0.0 => {
                    return Err(ctx.err(
                        key,
                        format!("uniform: the low end must be > 0 ({unit}), found {low}"),
                    ))
                }
                Domain::NonNegative if low < 0.0 => {
                    return Err(ctx.err(
                        key,
                        format!("uniform: the low end must be >= 0 ({unit}), found {low}"),
                    ))
                }
                _ => {}
            }
            Distribution::Uniform { low, high }
        }
        (None, Some([mean, std])) => {
            if !(mean.is_finite() && std.is_finite() && std >= 0.0) {
                return Err(ctx.err(
                    key,
                    format!("normal: expected [mean, std] finite with std >= 0 ({unit}), found [{mean}, {std}]"),
                ));
            }
            if p.domain() != Domain::Any && mean <= 0.0 {
                return Err(ctx.err(
                    key,
                    format!("normal: the mean must be > 0 ({unit}; a draw <= 0 is drawn again), found {mean}"),
                ));
            }
            Distribution::Normal { mean, std }
        }
    };
    Ok(d)
}

/// `[uncertainty]`; `half`: the scenario is a half car (its `[vehicle]` keys, §14).
fn uncertainty(
    file: &str,
    r: raw::RawUncertainty,
    actuator: &ActuatorSpec,
    disturbance: &Disturbance,
    half: bool,
) -> Result<UncertaintySpec, InputError> {
    /// `(uniform, normal)` as written.
    type Given = (Option<[f64; 2]>, Option<[f64; 2]>);
    fn pair<U: Unit>(d: &raw::RawDistribution<U>) -> Given {
        (d.uniform.map(|n| n.0), d.normal.map(|n| n.0))
    }
    let mut given: Vec<(ParamKey, Given)> = Vec::new();
    if let Some(v) = &r.vehicle {
        let keys = [
            (ParamKey::SprungMass, v.sprung_mass.as_ref().map(pair)),
            (ParamKey::UnsprungMass, v.unsprung_mass.as_ref().map(pair)),
            (
                ParamKey::SuspensionStiffness,
                v.suspension_stiffness.as_ref().map(pair),
            ),
            (
                ParamKey::SuspensionDamping,
                v.suspension_damping.as_ref().map(pair),
            ),
            (ParamKey::TireStiffness, v.tire_stiffness.as_ref().map(pair)),
            (ParamKey::TireDamping, v.tire_damping.as_ref().map(pair)),
            (ParamKey::PitchInertia, v.pitch_inertia.as_ref().map(pair)),
            (ParamKey::FrontDistance, v.front_distance.as_ref().map(pair)),
            (ParamKey::RearDistance, v.rear_distance.as_ref().map(pair)),
            (
                ParamKey::FrontSuspensionStiffness,
                v.front_suspension_stiffness.as_ref().map(pair),
            ),
            (
                ParamKey::RearSuspensionStiffness,
                v.rear_suspension_stiffness.as_ref().map(pair),
            ),
            (
                ParamKey::FrontSuspensionDamping,
                v.front_suspension_damping.as_ref().map(pair),
            ),
            (
                ParamKey::RearSuspensionDamping,
                v.rear_suspension_damping.as_ref().map(pair),
            ),
            (
                ParamKey::FrontUnsprungMass,
                v.front_unsprung_mass.as_ref().map(pair),
            ),
            (
                ParamKey::RearUnsprungMass,
                v.rear_unsprung_mass.as_ref().map(pair),
            ),
            (
                ParamKey::FrontTireStiffness,
                v.front_tire_stiffness.as_ref().map(pair),
            ),
            (
                ParamKey::RearTireStiffness,
                v.rear_tire_stiffness.as_ref().map(pair),
            ),
            (
                ParamKey::FrontTireDamping,
                v.front_tire_damping.as_ref().map(pair),
            ),
            (
                ParamKey::RearTireDamping,
                v.rear_tire_damping.as_ref().map(pair),
            ),
        ];
        // the other car's keys are errors that name them
        let vctx = Ctx {
            file,
            table: "uncertainty.vehicle",
        };
        for (k, d) in &keys {
            let (other, model) = match half {
                true if !k.of_half_car() => ("quarter car", "half_car"),
                false if !k.of_quarter_car() => ("half car", "quarter_car"),
                _ => continue,
            };
            if d.is_some() {
                only_model_keys(&vctx, &[k.parts().1], other, model)?;
            }
        }
        given.extend(keys.into_iter().filter_map(|(k, d)| d.map(|d| (k, d))));
    }
    if let Some(a) = &r.actuator {
        if let Some(d) = &a.time_constant {
            let ctx = Ctx {
                file,
                table: "uncertainty.actuator",
            };
            if !matches!(actuator.kind, ActuatorKind::FirstOrder { .. }) {
                return Err(ctx.not_of("time_constant", &["first_order"], actuator.kind_name()));
            }
            given.push((ParamKey::ActuatorTimeConstant, pair(d)));
        }
    }
    if let Some(d) = &r.disturbance {
        let ctx = Ctx {
            file,
            table: "uncertainty.disturbance",
        };
        let keys = [
            (
                ParamKey::DisturbanceAmplitude,
                d.amplitude.as_ref().map(pair),
            ),
            (
                ParamKey::DisturbanceFrequency,
                d.frequency.as_ref().map(pair),
            ),
        ];
        for (k, d) in keys {
            if let Some(d) = d {
                if let Disturbance::None = disturbance {
                    return Err(ctx.not_of(k.parts().1, &["sine"], "none"));
                }
                given.push((k, d));
            }
        }
    }
    let mut parameters = Vec::new();
    for p in ParamKey::ALL {
        if let Some((_, (u, n))) = given.iter().find(|(k, _)| *k == p) {
            let table = match p.parts().0 {
                "vehicle" => "uncertainty.vehicle",
                "actuator" => "uncertainty.actuator",
                _ => "uncertainty.disturbance",
            };
            let ctx = Ctx { file, table };
            parameters.push((p, distribution(&ctx, p.parts().1, p, *u, *n)?));
        }
    }
    Ok(UncertaintySpec {
        samples: r.samples.map_or(1000, |i| i.0 as usize),
        seed: r.seed.map_or(1, |i| i.0 as u64),
        parameters,
    })
}

fn frequency(ctx: &Ctx, r: raw::RawFrequency) -> Result<FrequencySpec, InputError> {
    let d = FrequencySpec::default();
    let min = ctx.positive("min", r.min, d.min)?;
    let max = ctx.positive("max", r.max, d.max)?;
    if max <= min {
        return Err(ctx.err(
            "max",
            format!("expected a number > min ({min} Hz), found {max}"),
        ));
    }
    Ok(FrequencySpec {
        amplitude: ctx.positive("amplitude", r.amplitude, d.amplitude)?,
        min,
        max,
        points: r.points.map_or(d.points, |i| i.0 as usize),
        keep_disturbance: r.keep_disturbance.map_or(d.keep_disturbance, |f| f.0),
    })
}
