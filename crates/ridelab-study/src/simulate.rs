//! `ridelab simulate`: one closed-loop run of a scenario, its trace and indicators.

use ridelab_sim::{IndicatorRecorder, Indicators, Recorder, Trace};
use serde::Serialize;

use crate::output::{self, Entries, IndicatorValues, Provenance, StabilityDocument};
use crate::scenario::controller::KeyValue;
use crate::scenario::{ControllerSpec, InputError, LqrSpec, Scenario};
use crate::units::{Unit, Units, LQR_GAIN};
use crate::warnings::{self, RunChecks, Warning};

/// The result of one run.
#[derive(Clone, Debug)]
pub struct Run {
    /// The controller that ran.
    pub controller: ControllerSpec,
    /// Every sample.
    pub trace: Trace,
    /// The indicators.
    pub indicators: Indicators,
    /// What the run's warnings check ([`warnings::run`]).
    pub checks: RunChecks,
}

/// What a run leaves besides its samples ([`stream`]).
#[derive(Clone, Debug)]
pub struct Streamed {
    /// The indicators.
    pub indicators: Indicators,
    /// What the run's warnings check ([`warnings::run`]).
    pub checks: RunChecks,
}

/// Simulate `scenario` with `spec`.
pub fn run(scenario: &Scenario, spec: &ControllerSpec) -> anyhow::Result<Run> {
    let sim = scenario.simulator_with(true)?;
    run_with(scenario, &sim, spec)
}

/// Simulate with a prepared simulator of `scenario`, keeping every sample.
pub fn run_with(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> anyhow::Result<Run> {
    let mut trace = sim.empty_trace();
    let Streamed { indicators, checks } = stream(scenario, sim, spec, &mut trace)?;
    Ok(Run {
        controller: *spec,
        trace,
        indicators,
        checks,
    })
}

/// Simulate with a prepared simulator of `scenario`, handing every sample to `samples`
/// as it is computed (a trace written as the run goes, or nothing: `&mut ()`). The
/// indicators and the warnings' checks are gathered on the way, so that a run keeps no
/// more than the indicators' state: `16 B` per sample for the two-pass mean magnitude
/// deviations ψ4 and ψ5 (docs/model.md §5) and the MTVV window of the comfort filter's
/// `a_w` (§10), with the simulator's inputs generated in blocks for a long run.
pub fn stream<R: Recorder>(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
    samples: &mut R,
) -> anyhow::Result<Streamed> {
    scenario.require_quarter_car("the quarter car's simulation (and Python's simulate)")?;
    let mut c = scenario.build_controller(spec)?;
    let mut indicators = indicator_recorder(sim);
    let mut checks = RunChecks::new(scenario, spec);
    sim.run(&mut c, &mut (&mut indicators, (&mut checks, samples)))
        .map_err(|e| diverged(scenario, spec, e))?;
    Ok(Streamed {
        indicators: indicators.finish(),
        checks,
    })
}

/// The recorder of the indicators of a run on `sim` (the comfort indicators when it
/// has the comfort filter).
fn indicator_recorder(sim: &ridelab_sim::Simulator) -> IndicatorRecorder {
    let rec = IndicatorRecorder::new(sim.car());
    if sim.has_comfort_filter() {
        rec.with_comfort(sim.sample_time())
    } else {
        rec
    }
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
/// goes (no trace, no warnings' checks: what `robustness` needs). The same bits as
/// [`run_with`]'s.
pub fn indicators_with(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> anyhow::Result<Indicators> {
    let mut c = scenario.build_controller(spec)?;
    let mut rec = indicator_recorder(sim);
    sim.run(&mut c, &mut rec)
        .map_err(|e| diverged(scenario, spec, e))?;
    Ok(rec.finish())
}

/// The gains of a controller: name → value in its unit, in the order of
/// [`ControllerSpec::parameters`] (units: [`crate::units::Units::gains`]).
pub type Gains = Entries<&'static str, f64>;

/// The gains of `spec`.
pub fn gains(spec: &ControllerSpec) -> Gains {
    spec.parameters()
        .into_iter()
        .map(|(k, v, _)| (k, v))
        .collect()
}

/// `indicators.json` of a quarter-car run ([`indicators_document`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IndicatorsDocument {
    /// What produced it.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The controller's kind.
    pub controller: &'static str,
    /// Its gains.
    pub gains: Gains,
    /// For `lqr`: `K` of `c = −K·m` (N/m, N·s/m, N/m, N·s/m), docs/model.md §12.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lqr_gain: Option<[f64; 4]>,
    /// Samples of the run.
    pub samples: usize,
    /// Sample time `Ts` (s).
    pub sample_time: f64,
    /// Duration (s).
    pub duration: f64,
    /// The indicators, at the top level.
    #[serde(flatten)]
    pub indicators: IndicatorValues,
    /// ISO 2631-1 Annex C reactions of `aw_rms`.
    pub comfort_reactions: Vec<&'static str>,
    /// The stability conditions (`None`: the kind has none).
    pub stability: Option<StabilityDocument>,
    /// What ridelab's checks found.
    pub warnings: Vec<Warning>,
    /// The unit of every numeric key.
    pub units: Units,
}

/// `indicators.json` for a run of `spec` of `samples` samples: what produced it ([`Provenance`]), the controller and
/// its gains, the sampling, the indicators at the top level, the comfort reactions, the
/// stability conditions with named margins, the `warnings` and the `units` of every
/// numeric key.
pub fn indicators_document(
    scenario: &Scenario,
    spec: &ControllerSpec,
    indicators: &Indicators,
    samples: usize,
    warnings: &[Warning],
) -> anyhow::Result<IndicatorsDocument> {
    let lqr_gain = lqr_gain(scenario, spec);
    let mut units = Units::new();
    units.gains(spec);
    units.extend([("samples", "-"), ("sample_time", "s"), ("duration", "s")]);
    units.indicators("", &Indicators::NAMES);
    units.stability(spec);
    if lqr_gain.is_some() {
        units.insert("lqr_gain", Unit::Each(LQR_GAIN.map(String::from).to_vec()));
    }
    Ok(IndicatorsDocument {
        provenance: Provenance::of(scenario)?,
        controller: spec.kind().name(),
        gains: gains(spec),
        lqr_gain,
        samples,
        sample_time: scenario.sample_time(),
        duration: scenario.duration(),
        indicators: IndicatorValues(*indicators),
        comfort_reactions: output::comfort_reaction_list(indicators.comfort.aw_rms),
        stability: output::stability_document(
            spec,
            &scenario.stability(spec),
            scenario.tuning().disturbance_bound(),
        ),
        warnings: warnings.to_vec(),
        units,
    })
}

/// The LQR gain `K` that an `lqr` controller runs with (`None` for other kinds).
pub fn lqr_gain(scenario: &Scenario, spec: &ControllerSpec) -> Option<[f64; 4]> {
    spec.as_kind::<LqrSpec>()
        .and_then(|_| scenario.lqr_gain(spec).ok())
}

/// The gains of `spec` as one line: `key = value unit, …` (with the switching function of
/// an SMC, and for `lqr` the gain `K` designed from the weights).
pub fn gains_line(scenario: &Scenario, spec: &ControllerSpec) -> String {
    let mut parts: Vec<String> = spec
        .keys()
        .into_iter()
        .map(|(k, v)| match v {
            KeyValue::Num(v, unit) => format!("{k} = {v} {unit}"),
            KeyValue::Text(t) => format!("{k} = {t}"),
            KeyValue::Flag(b) => format!("{k} = {b}"),
        })
        .collect();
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
