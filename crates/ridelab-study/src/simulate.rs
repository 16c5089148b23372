//! `ridelab simulate`: one closed-loop run of a scenario, its trace and indicators.

use ridelab_sim::{Indicators, Trace};
use serde_json::{json, Value};

use crate::output;
use crate::scenario::{ControllerSpec, InputError, Scenario};
use crate::warnings::{self, Warning};

/// The result of one run.
#[derive(Clone, Debug)]
pub struct Run {
    /// The controller that ran.
    pub controller: ControllerSpec,
    /// Every sample.
    pub trace: Trace,
    /// The indicators.
    pub indicators: Indicators,
}

/// Simulate `scenario` with `spec`.
pub fn run(scenario: &Scenario, spec: &ControllerSpec) -> anyhow::Result<Run> {
    let sim = scenario.simulator_with(true)?;
    run_with(scenario, &sim, spec)
}

/// Simulate with a prepared simulator of `scenario`.
pub fn run_with(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> anyhow::Result<Run> {
    scenario.require_quarter_car("the quarter car's simulation (and Python's simulate)")?;
    let mut c = scenario.build_controller(spec)?;
    let trace = match sim.trace(&mut c) {
        Ok(t) => t,
        Err(e) => {
            let note = warnings::diverged_note(scenario, spec)
                .map(|n| format!("; {n}"))
                .unwrap_or_default();
            return Err(
                anyhow::Error::new(e).context(format!("{} controller{note}", spec.kind().name()))
            );
        }
    };
    let comfort = sim.has_comfort_filter().then_some(sim.sample_time());
    let indicators = Indicators::from_trace(&trace, sim.car(), comfort);
    Ok(Run {
        controller: *spec,
        trace,
        indicators,
    })
}

/// The error of a run of `spec` that diverged: names the controller, and when the
/// stability conditions were met says that they do not cover the sampled loop
/// ([`warnings::diverged_note`]).
fn diverged(scenario: &Scenario, spec: &ControllerSpec, e: ridelab_sim::Diverged) -> anyhow::Error {
    let note = warnings::diverged_note(scenario, spec)
        .map(|n| format!("; {n}"))
        .unwrap_or_default();
    anyhow::Error::new(e).context(format!("{} controller{note}", spec.kind().name()))
}

/// The indicators of `spec` on a prepared simulator of `scenario`, recorded as the run
/// goes (no trace: what `robustness` needs). The same bits as [`run_with`]'s.
pub fn indicators_with(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> anyhow::Result<Indicators> {
    let mut c = scenario.build_controller(spec)?;
    let mut rec = ridelab_sim::IndicatorRecorder::new(sim.car());
    if sim.has_comfort_filter() {
        rec = rec.with_comfort(sim.sample_time());
    }
    sim.run(&mut c, &mut rec)
        .map_err(|e| diverged(scenario, spec, e))?;
    Ok(rec.finish())
}

/// The gains of `spec` as JSON.
pub fn gains_json(spec: &ControllerSpec) -> Value {
    Value::Object(
        spec.parameters()
            .into_iter()
            .map(|(k, v, _)| (k.to_string(), json!(v)))
            .collect(),
    )
}

/// `indicators.json` for a run: what produced it ([`output::provenance`]), the
/// controller and its gains, the sampling, the indicators at the top level, the comfort
/// reactions, the stability conditions with named margins, the `warnings` and the
/// `units` of every numeric key.
pub fn indicators_document(
    scenario: &Scenario,
    run: &Run,
    warnings: &[Warning],
) -> anyhow::Result<Value> {
    let mut m = output::provenance(scenario)?;
    m.insert("controller".into(), json!(run.controller.kind().name()));
    m.insert("gains".into(), gains_json(&run.controller));
    let mut units = output::gain_units(&run.controller);
    if let Some(k) = lqr_gain(scenario, &run.controller) {
        // K of `c = −K·m` (N/m, N·s/m, N/m, N·s/m), docs/model.md §12
        m.insert("lqr_gain".into(), json!(k));
    }
    m.insert("samples".into(), json!(run.trace.len()));
    m.insert("sample_time".into(), json!(scenario.sample_time()));
    m.insert("duration".into(), json!(scenario.duration()));
    m.extend(output::indicators_json(&run.indicators));
    m.insert(
        "comfort_reactions".into(),
        output::comfort_reactions(run.indicators.comfort.aw_rms),
    );
    m.insert(
        "stability".into(),
        output::stability_document(
            &run.controller,
            &scenario.stability(&run.controller),
            scenario.tuning().disturbance_bound(),
        ),
    );
    m.insert("warnings".into(), warnings::to_json(warnings));
    units.extend([
        ("samples".to_string(), "-".to_string()),
        ("sample_time".into(), "s".into()),
        ("duration".into(), "s".into()),
    ]);
    units.extend(output::indicator_units(""));
    units.extend(output::stability_units(&run.controller));
    let mut u = output::units_object(units);
    if m.contains_key("lqr_gain") {
        u["lqr_gain"] = json!(output::LQR_GAIN_UNITS);
    }
    m.insert("units".into(), u);
    Ok(Value::Object(m))
}

/// The LQR gain `K` that an `lqr` controller runs with (`None` for other kinds).
pub fn lqr_gain(scenario: &Scenario, spec: &ControllerSpec) -> Option<[f64; 4]> {
    match spec {
        ControllerSpec::Lqr { .. } => scenario.lqr_gain(spec).ok(),
        _ => None,
    }
}

/// The gains of `spec` as one line: `key = value unit, …` (with the switching function of
/// an SMC, and for `lqr` the gain `K` designed from the weights).
pub fn gains_line(scenario: &Scenario, spec: &ControllerSpec) -> String {
    let mut parts: Vec<String> = spec
        .parameters()
        .iter()
        .map(|(k, v, unit)| format!("{k} = {v} {unit}"))
        .collect();
    if let ControllerSpec::Smc { switching, .. } = spec {
        parts.push(match switching {
            ridelab_control::Switching::Sign => "switching = sign".to_string(),
            ridelab_control::Switching::Saturation { boundary_layer } => {
                format!("switching = sat, boundary_layer = {boundary_layer} m/s")
            }
            ridelab_control::Switching::Sigmoid { boundary_layer } => {
                format!("switching = sigmoid, boundary_layer = {boundary_layer} m/s")
            }
        });
    }
    if let Some(k) = lqr_gain(scenario, spec) {
        parts.push(format!(
            "K = [{} N/m, {} N·s/m, {} N/m, {} N·s/m] for c = −K·m",
            k[0], k[1], k[2], k[3]
        ));
    }
    parts.join(", ")
}

/// Whether `err` is bad input (exit status 2) rather than a failure while running.
pub fn is_input_error(err: &anyhow::Error) -> bool {
    err.chain().any(|c| c.is::<InputError>())
}
