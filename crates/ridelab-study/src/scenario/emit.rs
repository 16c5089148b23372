//! [`Scenario::to_toml`]: the resolved scenario as TOML, every default written out, the
//! unit of each number in a comment. Only the keys the chosen kinds read are written, so
//! the text reads back to an equal scenario.
//!
//! Two tables are not resolved, because their resolution depends on something else:
//! `[controller.nominal]` lists only the keys given (the others follow `[vehicle]`, and
//! writing them would pin them), and `[tuning.bounds]` only the bounds given (the defaults
//! depend on the kind tuned; those of the scenario's own kind are written as a comment).

use ridelab_model::{Disturbance, Road};

use super::controller::KeyValue;
use super::raw::{self, Unit};
use super::spec::{ActuatorKind, Distribution};
use super::{Scenario, VEHICLE_KEYS};

/// A TOML float: shortest round-trip digits, exponent for very large or small magnitudes.
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn floats(xs: &[f64]) -> String {
    format!(
        "[{}]",
        xs.iter().map(|x| float(*x)).collect::<Vec<_>>().join(", ")
    )
}

/// The text, and the prefix of the table names written (`compare.cases.NAME.` for a
/// case's tables).
#[derive(Default)]
struct Writer(String, String);

impl Writer {
    fn table(&mut self, name: &str) {
        if !self.0.is_empty() {
            self.0.push('\n');
        }
        self.0 += &format!("[{}{name}]\n", self.1);
    }
    fn key(&mut self, key: &str, value: String, comment: &str) {
        let line = format!("{key} = {value}");
        if comment.is_empty() {
            self.0 += &format!("{line}\n");
        } else {
            self.0 += &format!("{line:<36} # {comment}\n");
        }
    }
    fn num(&mut self, key: &str, x: f64, unit: &str) {
        self.key(key, float(x), unit);
    }
    fn int(&mut self, key: &str, i: impl std::fmt::Display) {
        self.key(key, i.to_string(), "");
    }
    fn text(&mut self, key: &str, s: &str) {
        self.key(key, string(s), "");
    }
    fn comment(&mut self, text: &str) {
        self.0 += &format!("# {text}\n");
    }
}

/// The half car's keys of `[vehicle]` or `[controller.nominal]` (docs/model.md §14).
fn half_car_keys(w: &mut Writer, p: &ridelab_model::HalfCarParams) {
    let (kg, n_m, ns_m, m) = (
        raw::Kg::NAME,
        raw::NPerM::NAME,
        raw::NsPerM::NAME,
        raw::Metre::NAME,
    );
    for (key, x, unit) in [
        ("sprung_mass", p.sprung_mass, kg),
        ("pitch_inertia", p.pitch_inertia, raw::KgM2::NAME),
        ("front_distance", p.front_distance, m),
        ("rear_distance", p.rear_distance, m),
        (
            "front_suspension_stiffness",
            p.front_suspension_stiffness,
            n_m,
        ),
        (
            "rear_suspension_stiffness",
            p.rear_suspension_stiffness,
            n_m,
        ),
        ("front_suspension_damping", p.front_suspension_damping, ns_m),
        ("rear_suspension_damping", p.rear_suspension_damping, ns_m),
        ("front_unsprung_mass", p.front_unsprung_mass, kg),
        ("rear_unsprung_mass", p.rear_unsprung_mass, kg),
        ("front_tire_stiffness", p.front_tire_stiffness, n_m),
        ("rear_tire_stiffness", p.rear_tire_stiffness, n_m),
        ("front_tire_damping", p.front_tire_damping, ns_m),
        ("rear_tire_damping", p.rear_tire_damping, ns_m),
    ] {
        w.num(key, x, unit);
    }
}

/// The units of [`VEHICLE_KEYS`].
const VEHICLE_UNITS: [&str; 6] = [
    raw::Kg::NAME,
    raw::Kg::NAME,
    raw::NPerM::NAME,
    raw::NsPerM::NAME,
    raw::NPerM::NAME,
    raw::NsPerM::NAME,
];

pub(super) fn to_toml(s: &Scenario) -> String {
    let mut w = Writer::default();
    let v = super::vehicle_values(&s.vehicle);
    w.table("vehicle");
    match &s.half {
        None => {
            for ((key, x), unit) in VEHICLE_KEYS.iter().zip(v).zip(VEHICLE_UNITS) {
                w.num(key, x, unit);
            }
        }
        Some(h) => {
            w.text("model", "half_car");
            half_car_keys(&mut w, &h.car);
        }
    }

    w.table("road");
    w.text("kind", s.road.kind());
    match s.road.road() {
        Road::Flat => {}
        Road::Bump(b) => {
            let (height, start, length) = b.params();
            w.num("height", height, raw::Metre::NAME);
            w.num("start", start, raw::Second::NAME);
            w.num("length", length, raw::Second::NAME);
        }
        Road::Sine {
            amplitude,
            frequency,
            ..
        } => {
            w.num("amplitude", *amplitude, raw::Metre::NAME);
            w.num("frequency", *frequency, raw::Hertz::NAME);
        }
        Road::Step { height, start } => {
            w.num("height", *height, raw::Metre::NAME);
            w.num("start", *start, raw::Second::NAME);
        }
        Road::Table(t) => match s.road.csv_source() {
            Some(c) => w.key(
                "path",
                string(&c.path),
                &format!(
                    "{} knots, read from {}",
                    t.times().len(),
                    c.resolved.display()
                ),
            ),
            None => {
                w.key("time_s", floats(t.times()), raw::Second::NAME);
                w.key("height_m", floats(t.heights()), raw::Metre::NAME);
            }
        },
        Road::Iso8608(r) => {
            let i = r.settings();
            w.text("class", &format!("{:?}", i.class));
            w.num("speed", i.speed, raw::MPerS::NAME);
            w.int("seed", i.seed);
            w.int("harmonics", i.harmonics);
            w.num(
                "min_spatial_frequency",
                i.min_spatial_frequency,
                raw::CyclePerM::NAME,
            );
            w.num(
                "max_spatial_frequency",
                i.max_spatial_frequency,
                raw::CyclePerM::NAME,
            );
        }
    }

    if let Some(h) = &s.half {
        if !matches!(s.road.road(), Road::Iso8608(_)) {
            w.num("speed", h.speed, raw::MPerS::NAME);
        }
    }

    w.table("disturbance");
    match s.disturbance {
        Disturbance::None => w.text("kind", "none"),
        Disturbance::Sine {
            amplitude,
            frequency,
            ..
        } => {
            w.text("kind", "sine");
            w.num("amplitude", amplitude, raw::Newton::NAME);
            w.num("frequency", frequency, raw::Hertz::NAME);
        }
    }

    controller_tables(&mut w, s);
    actuator_table(&mut w, s);
    sensors_table(&mut w, s);
    estimator_table(&mut w, s, false);

    w.table("simulation");
    w.num("duration", s.duration, raw::Second::NAME);
    w.num("sample_time", s.sample_time, raw::Second::NAME);

    w.table("tuning");
    let t = &s.tuning;
    match t.population {
        Some(p) => w.int("population", p),
        None => w.comment("population: the algorithm's default (100 for nsga2 and gamultiobj)"),
    }
    w.int("generations", t.generations);
    w.int("seed", t.seed);
    w.text("algorithm", t.algorithm);
    w.key(
        "stability_constraint",
        t.stability_constraint.to_string(),
        "",
    );
    w.num("disturbance_bound", t.disturbance_bound, raw::Newton::NAME);
    w.key(
        "objectives",
        format!(
            "[{}]",
            t.objectives
                .iter()
                .map(|o| string(o))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        "",
    );
    w.table("tuning.bounds");
    if let Some(tun) = s.controller.kind().tunable() {
        let defaults: Vec<String> = tun
            .parameters()
            .iter()
            .filter(|p| !t.bounds_for(tun.kind()).iter().any(|(n, _)| *n == p.name))
            .filter_map(|p| {
                tun.default_bounds(p, &s.vehicle)
                    .map(|(lo, hi)| format!("{} = {}", p.name, floats(&[lo, hi])))
            })
            .collect();
        if !defaults.is_empty() {
            w.comment(&format!(
                "defaults when tuning {}: {}",
                tun.kind().name(),
                defaults.join(", ")
            ));
        }
    }
    for (name, (lo, hi)) in &t.bounds {
        let unit = super::tunable::tuned_parameter(name).map_or("", |p| p.unit);
        w.key(name, floats(&[*lo, *hi]), unit);
    }
    for tun in super::tunable::tunable_kinds() {
        let kind = tun.kind();
        let own: Vec<_> = t
            .kind_bounds
            .iter()
            .filter(|(k, _, _)| *k == kind)
            .collect();
        if own.is_empty() {
            continue;
        }
        w.table(&format!("tuning.bounds.{}", kind.name()));
        for (_, name, (lo, hi)) in own {
            let unit = super::tunable::tuned_parameter(name).map_or("", |p| p.unit);
            w.key(name, floats(&[*lo, *hi]), unit);
        }
    }
    if !t.constraints.is_empty() {
        w.table("tuning.constraints");
        for (name, bound) in &t.constraints {
            w.num(name, *bound, "upper bound, in the indicator's unit");
        }
    }

    w.table("uncertainty");
    let u = &s.uncertainty;
    w.int("samples", u.samples);
    w.int("seed", u.seed);
    for table in ["vehicle", "actuator", "disturbance"] {
        let draws: Vec<_> = u
            .parameters
            .iter()
            .filter(|(k, _)| k.parts().0 == table)
            .collect();
        if draws.is_empty() {
            continue;
        }
        w.table(&format!("uncertainty.{table}"));
        for (k, d) in draws {
            let value = match d {
                Distribution::Uniform { low, high } => {
                    format!("{{ uniform = {} }}", floats(&[*low, *high]))
                }
                Distribution::Normal { mean, std } => {
                    format!("{{ normal = {} }}", floats(&[*mean, *std]))
                }
            };
            w.key(k.parts().1, value, k.unit());
        }
    }

    w.table("frequency");
    let f = &s.frequency;
    w.num("amplitude", f.amplitude, raw::Metre::NAME);
    w.num("min", f.min, raw::Hertz::NAME);
    w.num("max", f.max, raw::Hertz::NAME);
    w.int("points", f.points);
    w.key("keep_disturbance", f.keep_disturbance.to_string(), "");
    compare_tables(&mut w, s);
    w.0
}

/// `[estimator]`: the filter of a car's signals; with `always`, also `kind = "none"`
/// when there is none (a case that replaces the table says so).
fn estimator_table(w: &mut Writer, s: &Scenario, always: bool) {
    match (&s.car_sensors, &s.estimator) {
        (Some(car), Some(est)) => {
            w.table("estimator");
            w.text("kind", "kalman");
            w.num(
                "road_intensity",
                est.road_intensity,
                raw::RoadIntensity::NAME,
            );
            w.key("noise", floats(&est.noise), &signal_units(car));
        }
        _ if always => {
            w.table("estimator");
            w.text("kind", "none");
        }
        _ => {}
    }
}

fn signal_units(car: &super::spec::CarSensorSpec) -> String {
    let units: Vec<&str> = car.signals.iter().map(|g| g.unit()).collect();
    units.join(", ")
}

/// `[controller]` and `[controller.nominal]`.
fn controller_tables(w: &mut Writer, s: &Scenario) {
    w.table("controller");
    w.text("kind", s.controller.kind().name());
    for (key, value) in s.controller.keys() {
        match value {
            KeyValue::Num(x, unit) => w.num(key, x, unit),
            KeyValue::Text(t) => w.text(key, t),
            KeyValue::Flag(b) => w.key(key, b.to_string(), ""),
        }
    }
    let v = super::vehicle_values(&s.vehicle);
    let overrides = s.nominal_overrides();
    if let Some(h) = &s.half {
        if s.controller.kind() == super::ControllerKind::Lqr {
            w.num(
                "q_pitch_acceleration",
                h.q_pitch_acceleration,
                raw::PerPitchAcc2::NAME,
            );
        }
        if s.controller.kind().uses_model() {
            if h.nominal == h.car {
                w.comment("the controller's model: [vehicle] (no [controller.nominal])");
            } else {
                w.table("controller.nominal");
                half_car_keys(w, &h.nominal);
            }
        }
    } else if s.controller.kind().uses_model() {
        if overrides.is_empty() {
            w.comment("the controller's model: [vehicle] (no [controller.nominal])");
        } else {
            w.table("controller.nominal");
            w.comment("the controller's model; keys not given follow [vehicle]");
            for (i, key) in VEHICLE_KEYS.iter().enumerate() {
                match overrides.iter().find(|(k, _)| k == key) {
                    Some((_, x)) => w.num(key, *x, VEHICLE_UNITS[i]),
                    None => w.comment(&format!("{key} follows [vehicle]: {}", float(v[i]))),
                }
            }
        }
    }
}

/// `[actuator]`.
fn actuator_table(w: &mut Writer, s: &Scenario) {
    w.table("actuator");
    let a = &s.actuator;
    w.text("kind", a.kind_name());
    match a.kind {
        ActuatorKind::Ideal => {}
        ActuatorKind::FirstOrder { time_constant } => {
            w.num("time_constant", time_constant, raw::Second::NAME);
        }
        ActuatorKind::SemiActive {
            damping_min,
            damping_max,
        } => {
            w.num("damping_min", damping_min, raw::NsPerM::NAME);
            w.num("damping_max", damping_max, raw::NsPerM::NAME);
        }
    }
    w.num("force_limit", a.force_limit, raw::Newton::NAME);
    w.num("rate_limit", a.rate_limit, raw::NPerS::NAME);
    w.int("delay_samples", a.delay_samples);
}

/// `[sensors]`.
fn sensors_table(w: &mut Writer, s: &Scenario) {
    w.table("sensors");
    let se = &s.sensors;
    match &s.car_sensors {
        Some(car) => {
            let names: Vec<String> = car
                .signals
                .iter()
                .map(|g| format!("\"{}\"", g.name()))
                .collect();
            let units = signal_units(car);
            w.key("signals", format!("[{}]", names.join(", ")), "");
            w.key("noise", floats(&car.noise), &units);
            w.key("quantization", floats(&car.quantization), &units);
            w.int("seed", se.seed);
        }
        None => {
            w.key("noise", floats(&se.noise), raw::StateUnits::NAME);
            w.key(
                "quantization",
                floats(&se.quantization),
                raw::StateUnits::NAME,
            );
            w.text("velocity", se.velocity.name());
            w.int("seed", se.seed);
        }
    }
}

/// `[compare]`: its list, and each case's tables as the case's scenario resolved them.
fn compare_tables(w: &mut Writer, s: &Scenario) {
    let c = &s.compare;
    if let Some(list) = &c.controllers {
        w.table("compare");
        let names: Vec<String> = list.iter().map(|n| string(n)).collect();
        w.key("controllers", format!("[{}]", names.join(", ")), "");
    }
    for case in &c.cases {
        w.1 = format!("compare.cases.{}.", case.name);
        for t in &case.tables {
            match *t {
                "controller" => controller_tables(w, &case.scenario),
                "actuator" => actuator_table(w, &case.scenario),
                "sensors" => sensors_table(w, &case.scenario),
                _ => estimator_table(w, &case.scenario, true),
            }
        }
        w.1.clear();
    }
}
