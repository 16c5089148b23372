//! `ridelab frequency`: the closed loop's response to sine roads (docs/model.md §13).
//!
//! For every frequency of `[frequency]`'s grid, one run of the scenario's loop (vehicle,
//! actuator, limits, delay, sensors, controller) on the road `a·sin(2πf t)`, the
//! disturbance off unless `keep_disturbance`; the first-harmonic gain of `ys`, `ÿs`, the
//! suspension travel, the dynamic tire force and `ū` over the measured window
//! ([`ridelab_sim::frequency`]). The runs are independent and spread over the threads;
//! the files do not depend on the thread count.
//!
//! Files: `frequency.csv` (the first controller: the scenario's, or the first of
//! `--controllers`), `frequency-<kind>.csv` for every controller of `--controllers`, and
//! `frequency.svg` (gains of body acceleration, suspension travel and tire force,
//! log–log, every controller overlaid). For the passive car the csv also has the exact
//! magnitudes of the continuous transfer functions (`*_exact`).
//!
//! The half car ([`crate::half_car::frequency`]) measures the signals of
//! [`crate::half_car::frequency::SIGNALS`] the same way, the rear wheel on the road a
//! wheelbase later.

use std::io::Write;

use anyhow::Context;
use ridelab_model::{Disturbance, QuarterCarPlant};
use ridelab_sim::frequency::{measure, passive_response, SIGNALS};

use crate::progress::{self, Counter};
use crate::scenario::{ControllerKind, ControllerSpec, InputError, Scenario};
use crate::table::{Column, Table};

/// The measured response of one controller.
#[derive(Clone, Debug)]
pub struct Response {
    /// The controller.
    pub spec: ControllerSpec,
    /// Frequencies (Hz).
    pub frequencies: Vec<f64>,
    /// The measured signals, as named in `frequency.csv`: the quarter car's
    /// [`ridelab_sim::frequency::SIGNALS`] or the half car's
    /// [`crate::half_car::frequency::SIGNALS`].
    pub signals: &'static [&'static str],
    /// Gains per frequency, one per signal (units: see the signals).
    pub gains: Vec<Vec<f64>>,
    /// For the passive car: the exact `|H|` per frequency and signal (`None` for a signal
    /// without one, the commands).
    pub exact: Option<Vec<Vec<Option<f64>>>>,
}

/// The controller of `kind` on `scenario`: the scenario's own when it is of that kind,
/// else the kind's defaults on the scenario's car (docs/model.md §4, §12).
pub fn spec_for(scenario: &Scenario, kind: ControllerKind) -> ControllerSpec {
    if scenario.controller().kind() == kind {
        *scenario.controller()
    } else {
        kind.defaults_for(scenario.vehicle())
    }
}

/// Parse `--controllers a,b,c` (names as in `[controller] kind`).
pub fn parse_kinds(list: &str) -> Result<Vec<ControllerKind>, InputError> {
    let names: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    kinds_named(&names, "--controllers")
}

/// The controllers named `names` (as in `[controller] kind`), each once; `what` names the
/// argument in the error (`--controllers`, or a Python argument's name).
pub fn kinds_named<S: AsRef<str>>(
    names: &[S],
    what: &str,
) -> Result<Vec<ControllerKind>, InputError> {
    let mut out = Vec::new();
    for name in names.iter().map(AsRef::as_ref) {
        let k = ControllerKind::parse(name).ok_or_else(|| {
            InputError(format!(
                "{what}: unknown controller `{name}`; expected a list of {}",
                ControllerKind::names().join(", ")
            ))
        })?;
        if out.contains(&k) {
            return Err(InputError(format!("{what}: `{name}` is listed twice")));
        }
        out.push(k);
    }
    if out.is_empty() {
        return Err(InputError(format!(
            "{what}: expected at least one controller"
        )));
    }
    Ok(out)
}

/// Measure the response of `spec` on `scenario` on `threads` threads.
pub fn response(
    scenario: &Scenario,
    spec: &ControllerSpec,
    threads: usize,
    counter: &Counter,
) -> anyhow::Result<Response> {
    if scenario.half_car().is_some() {
        return half_car_response(scenario, spec, threads, counter);
    }
    let fs = scenario.frequency();
    let frequencies = fs.frequencies();
    let config = scenario.loop_config(false)?;
    let car = scenario.car();
    let disturbance = if fs.keep_disturbance() {
        *scenario.disturbance()
    } else {
        Disturbance::None
    };
    let controller = scenario.build_controller(spec)?;
    let ts = scenario.sample_time();
    let a = fs.amplitude();
    let results = progress::parallel_map(frequencies.len(), threads, counter, |j| {
        measure(
            car,
            &config,
            &disturbance,
            &mut { controller },
            (a, frequencies[j]),
            ts,
        )
    });
    let mut gains = Vec::with_capacity(results.len());
    for (r, f) in results.into_iter().zip(&frequencies) {
        gains.push(
            r.with_context(|| format!("{} at {f} Hz", spec.kind().name()))?
                .to_vec(),
        );
    }
    let exact = (spec.kind() == ControllerKind::Passive && !fs.keep_disturbance()).then(|| {
        let plant = QuarterCarPlant::new(car, config.actuator).expect("validated actuator");
        frequencies
            .iter()
            .map(|&f| {
                let e = passive_response(&plant, f);
                // the command has no transfer function (0 for the passive car)
                (0..SIGNALS.len()).map(|i| e.get(i).copied()).collect()
            })
            .collect()
    });
    Ok(Response {
        spec: *spec,
        frequencies,
        signals: &SIGNALS,
        gains,
        exact,
    })
}

/// [`response`] for the half car (docs/model.md §13, §14).
fn half_car_response(
    scenario: &Scenario,
    spec: &ControllerSpec,
    threads: usize,
    counter: &Counter,
) -> anyhow::Result<Response> {
    use crate::half_car::{self, frequency as hf};
    let fs = scenario.frequency();
    let frequencies = fs.frequencies();
    let setup = half_car::setup(scenario)?;
    let disturbance = if fs.keep_disturbance() {
        *scenario.disturbance()
    } else {
        Disturbance::None
    };
    let a = fs.amplitude();
    let file = scenario.file_name();
    let results = progress::parallel_map(frequencies.len(), threads, counter, |j| {
        hf::measure(&setup, &disturbance, spec, (a, frequencies[j]))
    });
    let mut gains = Vec::with_capacity(results.len());
    for (r, f) in results.into_iter().zip(&frequencies) {
        gains.push(r.with_context(|| format!("{file}: {} at {f} Hz", spec.kind().name()))?);
    }
    let exact = match spec.kind() == ControllerKind::Passive && !fs.keep_disturbance() {
        false => None,
        true => {
            let plant = hf::plant(&setup).map_err(|e| InputError(format!("{file}: {e}")))?;
            let speed = scenario.half_car().map_or(f64::NAN, |h| h.speed);
            let e: Result<Vec<_>, _> = frequencies
                .iter()
                .map(|&f| hf::passive_response(&plant, speed, f))
                .collect();
            Some(e.map_err(|e| InputError(format!("{file}: {e}")))?)
        }
    };
    Ok(Response {
        spec: *spec,
        frequencies,
        signals: &hf::SIGNALS,
        gains,
        exact,
    })
}

/// `frequency.csv` of one response ([`Response::table`]).
pub fn write_csv(w: &mut dyn Write, r: &Response) -> std::io::Result<()> {
    r.table().write_csv(w)
}

impl Response {
    /// The columns of `frequency.csv`: `frequency_hz`, the gains of [`Response::signals`],
    /// and for the passive car the exact magnitudes (`*_exact`) of those that have one.
    pub fn table(&self) -> Table {
        let mut t = Table::new();
        t.push("frequency_hz", Column::Real(self.frequencies.clone()));
        for (c, name) in self.signals.iter().enumerate() {
            t.push(
                *name,
                Column::Real(self.gains.iter().map(|g| g[c]).collect()),
            );
        }
        if let Some(e) = &self.exact {
            for (c, name) in self.signals.iter().enumerate() {
                if e.iter().all(|v| v[c].is_some()) {
                    t.push(
                        format!("{name}_exact"),
                        Column::Real(e.iter().map(|v| v[c].unwrap_or(f64::NAN)).collect()),
                    );
                }
            }
        }
        t
    }

    /// The index of signal `name` in [`Response::signals`].
    pub fn signal(&self, name: &str) -> Option<usize> {
        self.signals.iter().position(|s| *s == name)
    }
}

/// The responses of every controller of `kinds` on `scenario` (each with the scenario's
/// gains if it is the scenario's kind, else its defaults: [`spec_for`]), in that order,
/// on `threads` threads; every controller is checked before the first run.
pub fn responses(
    scenario: &Scenario,
    kinds: &[ControllerKind],
    threads: usize,
    progress: &dyn crate::Progress,
) -> anyhow::Result<Vec<Response>> {
    let specs: Vec<ControllerSpec> = kinds.iter().map(|&k| spec_for(scenario, k)).collect();
    for s in &specs {
        scenario.check_controller(s)?;
    }
    let counter = Counter::new(
        progress,
        "frequency",
        scenario.frequency().points() * specs.len(),
    );
    specs
        .iter()
        .map(|s| response(scenario, s, threads, &counter))
        .collect()
}
