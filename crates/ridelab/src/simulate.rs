//! `ridelab simulate`: one closed-loop run of a scenario, its trace and indicators.

use std::path::Path;

use ridelab_sim::{Indicators, Trace};
use serde_json::{json, Value};

use crate::output::{self, INDICATOR_UNITS};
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

/// What `simulate` writes besides `indicators.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// Write `trace.csv` with every `n`-th sample (`Some(1)`: every sample); `None`: no
    /// trace. The indicators always come from every sample.
    pub trace_every: Option<usize>,
    /// Write the standard figures of the run (`plots/*.svg`, [`crate::plot`]).
    pub plot: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            trace_every: Some(1),
            plot: false,
        }
    }
}

/// `ridelab simulate`: run and write `indicators.json` and `trace.csv` into `out`.
pub fn command(scenario: &Scenario, out: &Path) -> anyhow::Result<()> {
    command_with(scenario, out, &Options::default())
}

/// `ridelab simulate` with [`Options`].
pub fn command_with(scenario: &Scenario, out: &Path, options: &Options) -> anyhow::Result<()> {
    let dir = output::prepare_dir(out)?;
    let spec = *scenario.controller();
    let src = scenario
        .source()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the embedded paper scenario".into());
    let gains = gains_line(scenario, &spec);
    println!(
        "{}{} on {} ({} samples, Ts = {} s)",
        spec.kind().name(),
        if gains.is_empty() {
            String::new()
        } else {
            format!(" ({gains})")
        },
        src,
        ridelab_sim::sample_count(scenario.duration(), scenario.sample_time())
            .map_or_else(|_| "?".into(), |n| n.to_string()),
        scenario.sample_time()
    );
    let run = run(scenario, &spec)?;
    let warnings = warnings::run(scenario, &spec, &run.trace, &run.indicators);
    let doc = indicators_document(scenario, &run, &warnings)?;
    let mut written = vec![format!("{}/indicators.json", out.display())];
    match options.trace_every {
        Some(every) => {
            output::write_atomic_with(&dir.join("trace.csv"), |w| {
                output::write_trace_csv_every(
                    w,
                    &run.trace,
                    scenario.vehicle().tire_stiffness,
                    every,
                )
            })?;
            written.push(format!("{}/trace.csv", out.display()));
        }
        None => {
            // a trace of an earlier run would look like this one's
            let _ = std::fs::remove_file(dir.join("trace.csv"));
        }
    }
    if options.plot {
        let files = crate::plot::write_run(&dir.join("plots"), scenario, &run)?;
        written.push(format!("{}/plots/ ({})", out.display(), files.join(", ")));
    }
    output::write_atomic(
        &dir.join("indicators.json"),
        (serde_json::to_string_pretty(&doc)? + "\n").as_bytes(),
    )?;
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
    println!("wrote {}", written.join(", "));
    warnings::print(&warnings);
    Ok(())
}

/// Whether `err` is bad input (exit status 2) rather than a failure while running.
pub fn is_input_error(err: &anyhow::Error) -> bool {
    err.chain().any(|c| c.is::<InputError>())
}
