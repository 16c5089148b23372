//! `ridelab simulate`: one closed-loop run of a scenario, its trace and indicators.

use std::path::Path;

use anyhow::Context;
use ridelab_sim::{Indicators, Trace};
use serde_json::{json, Value};

use crate::output::{self, INDICATOR_UNITS};
use crate::scenario::{ControllerSpec, InputError, Scenario};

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
    let mut c = scenario.build_controller(spec)?;
    let trace = sim
        .trace(&mut c)
        .with_context(|| format!("{} controller", spec.kind().name()))?;
    let comfort = sim.has_comfort_filter().then_some(sim.sample_time());
    let indicators = Indicators::from_trace(&trace, sim.car(), comfort);
    Ok(Run {
        controller: *spec,
        trace,
        indicators,
    })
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
        .with_context(|| format!("{} controller", spec.kind().name()))?;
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

/// `indicators.json` for a run.
pub fn indicators_document(scenario: &Scenario, run: &Run) -> Value {
    let mut m = output::indicators_json(&run.indicators);
    m.insert(
        "comfort_reactions".into(),
        output::comfort_reactions(run.indicators.comfort.aw_rms),
    );
    m.insert("controller".into(), json!(run.controller.kind().name()));
    m.insert("gains".into(), gains_json(&run.controller));
    if let Ok(k) = scenario.lqr_gain(&run.controller) {
        // K of `c = −K·m` (N/m, N·s/m, N/m, N·s/m), docs/model.md §12
        m.insert("lqr_gain".into(), json!(k));
    }
    m.insert(
        "stability".into(),
        output::stability_json(
            &scenario.stability(&run.controller),
            scenario.tuning().disturbance_bound(),
        ),
    );
    m.insert("samples".into(), json!(run.trace.len()));
    m.insert("sample_time".into(), json!(scenario.sample_time()));
    m.insert("duration".into(), json!(scenario.duration()));
    Value::Object(m)
}

/// A plain-text table of the indicators.
pub fn indicator_table(i: &Indicators) -> String {
    let doc = output::indicators_json(i);
    let mut s = String::new();
    for (key, unit, what) in INDICATOR_UNITS {
        let v = &doc[*key];
        let shown = match v.as_f64() {
            Some(x) if v.is_u64() => format!("{}", x as u64),
            Some(x) => format!("{x:.6e}"),
            None => "n/a".into(),
        };
        s.push_str(&format!("  {key:<22} {shown:>14} {unit:<6} {what}\n"));
    }
    s
}

/// `ridelab simulate`: run and write `indicators.json` and `trace.csv` into `out`.
pub fn command(scenario: &Scenario, out: &Path) -> anyhow::Result<()> {
    let dir = output::prepare_dir(out)?;
    let spec = *scenario.controller();
    let run = run(scenario, &spec)?;
    let doc = indicators_document(scenario, &run);
    output::write_atomic_with(&dir.join("trace.csv"), |w| {
        output::write_trace_csv(w, &run.trace, scenario.vehicle().tire_stiffness)
    })?;
    output::write_atomic(
        &dir.join("indicators.json"),
        (serde_json::to_string_pretty(&doc)? + "\n").as_bytes(),
    )?;
    let src = scenario
        .source()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the embedded paper scenario".into());
    let gains: Vec<String> = spec
        .parameters()
        .iter()
        .map(|(k, v, unit)| format!("{k} = {v} {unit}"))
        .collect();
    println!(
        "{}{} on {} ({} samples, Ts = {} s)",
        spec.kind().name(),
        if gains.is_empty() {
            String::new()
        } else {
            format!(" ({})", gains.join(", "))
        },
        src,
        run.trace.len(),
        scenario.sample_time()
    );
    print!("{}", indicator_table(&run.indicators));
    let bands: Vec<&str> =
        ridelab_model::iso2631::comfort_reactions(run.indicators.comfort.aw_rms).collect();
    println!(
        "  ISO 2631-1 comfort (Annex C) for aw_rms: {}",
        bands.join("; ")
    );
    if let Some(s) = scenario.stability(&spec) {
        println!(
            "  stability conditions (D = {} N, Δ = {:.6} m/s²): {}",
            scenario.tuning().disturbance_bound(),
            s.delta,
            if s.satisfied { "met" } else { "NOT met" }
        );
    }
    println!(
        "wrote {}/indicators.json and {}/trace.csv",
        out.display(),
        out.display()
    );
    Ok(())
}

/// Whether `err` is bad input (exit status 2) rather than a failure while running.
pub fn is_input_error(err: &anyhow::Error) -> bool {
    err.chain().any(|c| c.is::<InputError>())
}
