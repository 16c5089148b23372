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

/// The indicators of `spec` on a prepared simulator of `scenario` (no trace, no
/// warnings' checks: what `robustness` needs). The same bits as [`run_with`]'s: from the
/// fitness-only loop of one lane where it covers the loop
/// ([`ridelab_sim::Simulator::indicator_lanes`]), else recorded as the run goes. A run
/// that diverges is run again in the recording loop, for its error.
pub fn indicators_with(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> anyhow::Result<Indicators> {
    if spec.check().is_ok() {
        if let Some(i) = packed_indicators(scenario, sim, spec) {
            return Ok(i);
        }
    }
    recorded_indicators(scenario, sim, spec)
}

/// [`indicators_with`] in the recording loop.
fn recorded_indicators(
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

/// The indicators of a valid `spec` on `sim` from the fitness-only loop of one lane
/// (its buffers one per thread), or `None`: the law cannot be built, the loop is one
/// that it does not cover (a car's sensors, a semi-active damper, a law with a
/// reference model, inputs generated block by block during the run) or it diverged.
fn packed_indicators(
    scenario: &Scenario,
    sim: &ridelab_sim::Simulator,
    spec: &ControllerSpec,
) -> Option<Indicators> {
    packed_on_plants(&[scenario], &[sim], spec)?[0]
}

/// The indicators of a valid `spec` on `L` plants at once, lane `l` on `sims[l]` with
/// the law of `scenarios[l]` ([`ridelab_sim::Simulator::indicator_plants`]: bit for bit
/// each run alone), or `None` where [`packed_indicators`] would be `None` for any of
/// them; a lane whose loop diverged is `None`. (One lane: the loop of one simulator,
/// [`ridelab_sim::Simulator::indicator_lanes`].)
pub(crate) fn packed_on_plants<const L: usize>(
    scenarios: &[&Scenario; L],
    sims: &[&ridelab_sim::Simulator; L],
    spec: &ControllerSpec,
) -> Option<[Option<Indicators>; L]> {
    use ridelab_control::lanes::PackedLanes;
    use ridelab_control::{Controller, ParamError};
    use ridelab_sim::{FitnessBuffers, Simulator};

    use crate::scenario::controller::{BankRun, Kind, SpecVisitor};

    thread_local! {
        static ONE: std::cell::RefCell<FitnessBuffers<1>> = Default::default();
        static EIGHT: std::cell::RefCell<FitnessBuffers<8>> = Default::default();
    }
    struct Lanes<'a, C, const L: usize> {
        sims: &'a [&'a Simulator; L],
        laws: [C; L],
    }
    impl<C: Copy, const L: usize> BankRun<L, C> for Lanes<'_, C, L> {
        type Out = Option<[Option<Indicators>; L]>;
        fn with<B: PackedLanes<L> + Clone>(
            self,
            bank: fn(&[C; L]) -> Result<B, ParamError>,
        ) -> Self::Out {
            let bank = bank(&self.laws).ok()?;
            // the thread's buffers for the lane counts that are run (one plant, a batch of
            // robustness's), fresh ones for another
            let any: &mut dyn FnMut(&mut dyn std::any::Any) -> Self::Out = &mut |b| {
                let b = b.downcast_mut::<FitnessBuffers<L>>()?;
                match L {
                    1 => self.sims[0].indicator_lanes(&bank, b),
                    _ => Simulator::indicator_plants(self.sims, &bank, b),
                }
            };
            match L {
                1 => ONE.with_borrow_mut(|b| any(b)),
                8 => EIGHT.with_borrow_mut(|b| any(b)),
                _ => any(&mut FitnessBuffers::<L>::default()),
            }
        }
        fn with_scalar_lanes(self) -> Self::Out
        where
            C: Controller + Clone,
        {
            None
        }
    }
    struct Law<'a, const L: usize> {
        scenarios: &'a [&'a Scenario; L],
        sims: &'a [&'a Simulator; L],
    }
    impl<const L: usize> SpecVisitor for Law<'_, L> {
        type Out = Option<[Option<Indicators>; L]>;
        fn visit<K: Kind>(self, spec: &K) -> Self::Out {
            let mut laws = Vec::with_capacity(L);
            for s in self.scenarios {
                laws.push(s.with_law_model(|on| spec.law(on)).ok()?);
            }
            let laws: [K::Law; L] = laws.try_into().ok()?;
            spec.with_bank(Lanes {
                sims: self.sims,
                laws,
            })
        }
    }
    if !sims.iter().all(|s| s.precomputes_inputs()) {
        // (the fitness-only loop would compute and keep the whole run's inputs)
        return None;
    }
    spec.visit(Law { scenarios, sims })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ControllerKind;

    /// The indicators' bits (NaN, where one is not computed, equals NaN).
    fn bits(i: &Indicators) -> Vec<u64> {
        i.named().iter().map(|(_, v)| v.to_bits()).collect()
    }

    /// On every shipped quarter-car scenario (2 s of it), with and without the comfort
    /// filter, for its own controller and every kind's defaults on its car:
    /// [`indicators_with`] is the recording loop's result bit for bit, and a divergence
    /// the same error. The fitness-only loop must have run in most cases, and declined
    /// the loops it does not cover (a car's sensors, the semi-active damper).
    #[test]
    fn indicators_are_the_recording_loops_bit_for_bit() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let (mut packed, mut declined, mut diverged) = (0, 0, 0);
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        for p in &paths {
            let s = Scenario::load_with(Some(p), &["simulation.duration=2".into()]).unwrap();
            if s.half_car().is_some() {
                continue;
            }
            let car = s.nominal_vehicle();
            let mut specs = vec![*s.controller()];
            specs.extend(
                ControllerKind::names()
                    .into_iter()
                    .map(|n| ControllerKind::parse(n).unwrap().defaults_for(&car)),
            );
            // gains far beyond the sampled loop's stability: a divergence
            specs.push(ControllerKind::Hosmc.defaults_for(&car).with("k1", 1e9));
            for comfort in [false, true] {
                let sim = s.simulator_with(comfort).unwrap();
                for spec in &specs {
                    let what = format!("{} {} comfort {comfort}", p.display(), spec.kind().name());
                    let fast = packed_indicators(&s, &sim, spec);
                    let got = indicators_with(&s, &sim, spec);
                    match recorded_indicators(&s, &sim, spec) {
                        Ok(want) => {
                            assert_eq!(bits(&got.unwrap()), bits(&want), "{what}");
                            match fast {
                                Some(f) => {
                                    assert_eq!(bits(&f), bits(&want), "{what}");
                                    packed += 1;
                                }
                                None => declined += 1,
                            }
                        }
                        Err(e) => {
                            let got = got.expect_err(&what);
                            assert_eq!(format!("{got:#}"), format!("{e:#}"), "{what}");
                            assert!(fast.is_none(), "{what}");
                            diverged += 1;
                        }
                    }
                }
            }
            if p.ends_with("car.toml") || p.ends_with("car-semi-active.toml") {
                let sim = s.simulator_with(true).unwrap();
                assert!(
                    packed_indicators(&s, &sim, s.controller()).is_none(),
                    "{p:?}"
                );
            }
        }
        assert!(packed >= 100, "{packed} runs in the fitness-only loop");
        assert!(declined >= 10, "{declined} runs declined");
        assert!(diverged >= 10, "{diverged} runs diverged");
    }
}
