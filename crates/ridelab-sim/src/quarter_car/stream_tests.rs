//! A run whose inputs are generated block by block gives bit for bit the samples of the
//! same run with the inputs precomputed (module docs): small blocks, so that the tests
//! cover many blocks quickly, blocks that do not divide `n`, and breakpoints exactly on
//! block boundaries.

use ridelab_control::lanes::SuperTwistingLanes;
use ridelab_control::{NominalModel, SuperTwisting};
use ridelab_model::road::{Bump, Iso8608, IsoSettings, Table};
use ridelab_model::{
    ActuatorModel, CarSignal, Disturbance, QuarterCar, QuarterCarParams, QuarterCarPlant, Road,
    Signal,
};

use super::{
    CarSensing, EstimatorMatrices, FitnessBuffers, Kernel, LoopConfig, Recorder, Sample, Simulator,
    STREAM_BLOCK, STREAM_THRESHOLD,
};
use crate::augment::LinearFilter;
use crate::sensors::{Sensors, Velocity};
use crate::SimError;

const TS: f64 = 1e-3;

/// Every sample of a run, kept.
#[derive(Default)]
struct Keep(Vec<Sample>);

impl Recorder for Keep {
    fn record(&mut self, s: &Sample) {
        self.0.push(*s);
    }
}

/// Every field's bits (`Debug` of `f64` is its shortest round trip, `-0` and `NaN`
/// included).
fn bits(samples: &[Sample]) -> Vec<String> {
    samples.iter().map(|s| format!("{s:?}")).collect()
}

fn car() -> QuarterCar {
    QuarterCar::new(QuarterCarParams::PAPER).unwrap()
}

fn simulator(
    road: &dyn Signal,
    dist: &dyn Signal,
    n: usize,
    config: &LoopConfig,
    block: Option<usize>,
) -> Simulator {
    let plant = QuarterCarPlant::new(car(), config.actuator).unwrap();
    let sim = Simulator::assemble(plant, ([road, dist], None), TS, n, config, (block, None));
    assert_eq!(sim.stream.is_some(), block.is_some(), "the mode asked for");
    sim
}

fn whole_is_set(sim: &Simulator) -> bool {
    match &sim.kernel {
        Kernel::Four(s) => s.whole.get().is_some(),
        Kernel::Five(s) => s.whole.get().is_some(),
    }
}

fn controllers<const L: usize>() -> [SuperTwisting; L] {
    core::array::from_fn(|l| {
        let l = l as f64;
        SuperTwisting::new(NominalModel::PAPER, 10.0 + l, 1.43 + 0.1 * l, 9.69).unwrap()
    })
}

/// One lane and four lanes of the precomputed run and of the runs in blocks of each of
/// `blocks` samples: the same samples, bit for bit; a streamed simulator run twice gives
/// the same again, and keeps no whole-run inputs.
fn same_bits(what: &str, road: &dyn Signal, dist: &dyn Signal, n: usize, config: &LoopConfig) {
    same_bits_in(what, road, dist, n, config, &[1, 97, 250, 1000]);
}

fn same_bits_in(
    what: &str,
    road: &dyn Signal,
    dist: &dyn Signal,
    n: usize,
    config: &LoopConfig,
    blocks: &[usize],
) {
    let pre = simulator(road, dist, n, config, None);
    let [mut one] = controllers::<1>();
    let mut want = Keep::default();
    pre.run(&mut one, &mut want).unwrap();
    assert_eq!(want.0.len(), n, "{what}: the whole run");
    let want = bits(&want.0);
    let mut bank = controllers::<4>();
    let mut want4: [Keep; 4] = Default::default();
    let r = pre.run_lanes(&mut bank, &mut want4);
    assert!(r.iter().all(Result::is_ok), "{what}");
    let want4 = want4.map(|k| bits(&k.0));
    for &block in blocks {
        let sim = simulator(road, dist, n, config, Some(block));
        for pass in 0..2 {
            let [mut one] = controllers::<1>();
            let mut got = Keep::default();
            sim.run(&mut one, &mut got).unwrap();
            let got = bits(&got.0);
            assert_eq!(got.len(), n, "{what}, block {block}");
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g, w, "{what}, block {block}, pass {pass}: sample {k}");
            }
        }
        let mut bank = controllers::<4>();
        let mut got4: [Keep; 4] = Default::default();
        let r = sim.run_lanes(&mut bank, &mut got4);
        assert!(r.iter().all(Result::is_ok), "{what}");
        for (l, (g, w)) in got4.iter().zip(&want4).enumerate() {
            assert!(bits(&g.0) == *w, "{what}, block {block}: lane {l} of 4");
        }
        assert!(!whole_is_set(&sim), "{what}: no whole-run inputs kept");
    }
}

fn noisy() -> Sensors<4> {
    Sensors::new(
        [2e-4, 3e-3, 1e-4, 2e-3],
        [1e-4, 0.0, 0.0, 1e-3],
        Velocity::Measured,
        7,
    )
    .unwrap()
}

fn lag() -> ActuatorModel {
    ActuatorModel::FirstOrder {
        time_constant: 0.004,
    }
}

/// Knots inside sample intervals and on samples 400 and 700 (block boundaries for
/// blocks of 50 and 100).
fn table_road() -> Road {
    let knots = [
        (0.2003, 0.0),
        (0.4, 0.02),
        (0.45071, 0.03),
        (0.7, 0.03),
        (0.90009, -0.01),
        (1.1005, 0.0),
    ];
    Road::Table(
        Table::new(
            knots.iter().map(|k| k.0).collect(),
            knots.iter().map(|k| k.1).collect(),
        )
        .unwrap(),
    )
}

fn iso_road() -> Road {
    Road::Iso8608(
        Iso8608::new(IsoSettings {
            harmonics: 60,
            seed: 3,
            ..IsoSettings::default()
        })
        .unwrap(),
    )
}

#[test]
fn paper_bump_with_the_sine_disturbance() {
    // the bump's ends at samples 1000 and 1250: on block boundaries of 250 and 1000
    // (and 1); 97 divides neither n nor them
    let road = Road::Bump(Bump::paper());
    same_bits(
        "paper bump",
        &road,
        &Disturbance::paper(),
        3001,
        &LoopConfig::default(),
    );
}

#[test]
fn iso8608_road_of_many_harmonics() {
    // phases rotate across block boundaries (re-anchored every 64 intervals)
    let road = iso_road();
    let config = LoopConfig::default();
    same_bits_in(
        "iso",
        &road,
        &Disturbance::paper(),
        2003,
        &config,
        &[63, 64, 100, 999],
    );
}

#[test]
fn tabulated_road_with_knots_inside_intervals_and_on_block_boundaries() {
    let road = table_road();
    let config = LoopConfig::default();
    same_bits_in(
        "table",
        &road,
        &Disturbance::None,
        1501,
        &config,
        &[50, 100, 333],
    );
}

#[test]
fn comfort_filter() {
    let config = LoopConfig {
        comfort: Some(LinearFilter::iso2631_wk()),
        ..LoopConfig::default()
    };
    same_bits(
        "comfort, bump",
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        2001,
        &config,
    );
    same_bits_in(
        "comfort, table",
        &table_road(),
        &Disturbance::None,
        1201,
        &config,
        &[100, 257],
    );
}

#[test]
fn sensor_noise_and_differenced_velocities() {
    let config = LoopConfig {
        sensors: noisy(),
        ..LoopConfig::default()
    };
    same_bits(
        "noise",
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        2001,
        &config,
    );
    let differenced = LoopConfig {
        sensors: Sensors::new([2e-4, 0.0, 1e-4, 0.0], [0.0; 4], Velocity::Difference, 3).unwrap(),
        ..LoopConfig::default()
    };
    let road = iso_road();
    same_bits_in(
        "difference",
        &road,
        &Disturbance::None,
        1501,
        &differenced,
        &[1, 200],
    );
}

#[test]
fn first_order_actuator_with_the_filter_and_noise() {
    let config = LoopConfig {
        actuator: lag(),
        sensors: noisy(),
        comfort: Some(LinearFilter::iso2631_wk()),
        ..LoopConfig::default()
    };
    same_bits(
        "lag, bump",
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        2001,
        &config,
    );
    same_bits_in(
        "lag, table",
        &table_road(),
        &Disturbance::paper(),
        1501,
        &config,
        &[100, 333],
    );
}

fn car_sensing() -> CarSensing {
    let signals = [
        CarSignal::YsDot,
        CarSignal::SuspensionTravel,
        CarSignal::YsDdot,
    ];
    let mut phi = [[0.0; 4]; 4];
    for (i, row) in phi.iter_mut().enumerate() {
        row[i] = 0.6;
    }
    let matrices = EstimatorMatrices {
        phi,
        gamma: [1e-7, 2e-5, -1e-7, 1e-5],
        c: vec![
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, -1.0, 0.0],
            [-50.0, -4.0, 50.0, 4.0],
        ],
        d: vec![0.0, 0.0, 1e-3],
        gain: vec![
            [0.0, 0.3, 0.0, 0.0],
            [0.3, 0.0, -0.1, 0.0],
            [0.0, 1e-3, 0.0, 0.0],
        ],
    };
    CarSensing::new(
        &signals,
        &[1e-3, 1e-4, 1e-2],
        &[0.0, 1e-5, 0.0],
        5,
        &matrices,
    )
    .unwrap()
}

#[test]
fn a_cars_sensors() {
    let config = LoopConfig {
        sensing: Some(car_sensing()),
        comfort: Some(LinearFilter::iso2631_wk()),
        ..LoopConfig::default()
    };
    let bump = Road::Bump(Bump::paper());
    same_bits(
        "car sensors, bump",
        &bump,
        &Disturbance::paper(),
        2001,
        &config,
    );
    let lagged = LoopConfig {
        actuator: lag(),
        ..config
    };
    same_bits_in(
        "car sensors, table",
        &table_road(),
        &Disturbance::paper(),
        1501,
        &lagged,
        &[50, 211],
    );
}

#[test]
fn whole_run_methods_compute_the_inputs_on_demand() {
    let road = table_road();
    let dist = Disturbance::paper();
    let config = LoopConfig::default();
    let pre = simulator(&road, &dist, 1501, &config, None);
    let sim = simulator(&road, &dist, 1501, &config, Some(128));
    let bank = SuperTwistingLanes::new(&controllers::<4>()).unwrap();
    let fitness = |s: &Simulator| {
        format!(
            "{:?}",
            s.fitness_lanes(&bank, &mut FitnessBuffers::default())
        )
    };
    let indicators = |s: &Simulator| {
        format!(
            "{:?}",
            s.indicator_lanes(&bank, &mut FitnessBuffers::default())
        )
    };
    assert_eq!(fitness(&sim), fitness(&pre));
    assert_eq!(indicators(&sim), indicators(&pre));
    assert_eq!(sim.road(), pre.road());
    assert_eq!(sim.disturbance(), pre.disturbance());
    assert_eq!(sim.road().len(), 1501);
    // kept once computed; the runs then read them, to the same bits
    assert!(whole_is_set(&sim));
    let [mut a] = controllers::<1>();
    let [mut b] = controllers::<1>();
    let (mut x, mut y) = (Keep::default(), Keep::default());
    sim.run(&mut a, &mut x).unwrap();
    pre.run(&mut b, &mut y).unwrap();
    assert_eq!(bits(&x.0), bits(&y.0));
}

#[test]
fn long_runs_generate_their_inputs_in_blocks_through_the_public_constructor() {
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    let config = LoopConfig {
        sensors: noisy(),
        comfort: Some(LinearFilter::iso2631_wk()),
        ..LoopConfig::default()
    };
    let at = |n: usize| Simulator::with_signals(car(), &road, &dist, TS, n, &config).unwrap();
    assert!(at(STREAM_THRESHOLD).stream.is_none());
    assert!(whole_is_set(&at(STREAM_THRESHOLD)));
    // a block length that does not divide n
    let n = STREAM_THRESHOLD + 1001;
    assert_ne!(n % STREAM_BLOCK, 0);
    let long = at(n);
    assert_eq!(long.stream.as_ref().map(|s| s.block), Some(STREAM_BLOCK));
    assert!(!whole_is_set(&long));
    let pre = simulator(&road, &dist, n, &config, None);
    let [mut a] = controllers::<1>();
    let [mut b] = controllers::<1>();
    let (mut x, mut y) = (Keep::default(), Keep::default());
    long.run(&mut a, &mut x).unwrap();
    pre.run(&mut b, &mut y).unwrap();
    assert_eq!(x.0.len(), n);
    assert!(bits(&x.0) == bits(&y.0), "streamed and precomputed differ");
    assert!(!whole_is_set(&long));
}

/// A simulator built on an [`ExcitationPlan`] has bit for bit the inputs of one that
/// generates them: the samples, the plant's forcing and the comfort filter's, on roads
/// whose breakpoints split intervals (a table's knots off the samples), lie on samples (the paper's bump) or do not exist (a sine, an ISO road of many
/// harmonics, re-anchored every 64 intervals); for the plant of 4 and of 5 states, with
/// and without the filter, and one plan for plants of several parameters.
#[test]
fn a_plan_gives_the_generators_bits() {
    use crate::excitation::ExcitationPlan;
    let roads: [(&str, &dyn Signal); 4] = [
        ("bump", &Road::Bump(Bump::paper())),
        ("table", &table_road()),
        ("sine", &Road::sine(0.01, 7.0).unwrap()),
        ("iso", &iso_road()),
    ];
    let configs = [
        LoopConfig::default(),
        LoopConfig {
            comfort: Some(LinearFilter::iso2631_wk()),
            ..LoopConfig::default()
        },
        LoopConfig {
            actuator: lag(),
            comfort: Some(LinearFilter::iso2631_wk()),
            sensors: noisy(),
            ..LoopConfig::default()
        },
    ];
    let n = 1501;
    let inputs = |sim: &Simulator| match &sim.kernel {
        Kernel::Four(s) => format!("{:?}", s.whole.get().expect("precomputed")),
        Kernel::Five(s) => format!("{:?}", s.whole.get().expect("precomputed")),
    };
    // one set of spare buffers through every road, loop and plant: a simulator on
    // recycled buffers (last filled with another plant's, another loop's or another
    // road's inputs) has the bits of one on fresh buffers
    let mut spares = crate::Spares::default();
    for (what, road) in roads {
        let dist = Disturbance::paper();
        let plan = ExcitationPlan::new(&[road, &dist], TS, n).expect("owned signals");
        for (c, config) in configs.iter().enumerate() {
            for scale in [1.0, 0.8, 1.25] {
                let mut p = QuarterCarParams::PAPER;
                p.sprung_mass *= scale;
                p.suspension_stiffness /= scale;
                let car = QuarterCar::new(p).unwrap();
                let want = Simulator::with_signals(car, road, &dist, TS, n, config).unwrap();
                let got = Simulator::with_plan(car, &plan, config).unwrap();
                assert!(
                    inputs(&got) == inputs(&want),
                    "{what}, config {c}, scale {scale}"
                );
                assert_eq!(got.road(), want.road());
                let reused = Simulator::with_plan_reusing(car, &plan, config, &mut spares).unwrap();
                assert!(
                    inputs(&reused) == inputs(&want),
                    "{what}, config {c}, scale {scale}: reused buffers"
                );
                reused.recycle(&mut spares);
                assert!(spares.len() <= 2, "one buffer per plant size comes back");
            }
        }
    }
}

#[test]
fn a_plan_of_other_inputs_is_a_plan_error() {
    use crate::excitation::ExcitationPlan;
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    for signals in [vec![&road as &dyn Signal], vec![&road, &dist, &road]] {
        let plan = ExcitationPlan::new(&signals, TS, 11).expect("owned signals");
        let err = Simulator::with_plan(car, &plan, &LoopConfig::default()).unwrap_err();
        match &err {
            SimError::Plan(m) => {
                let given = signals.len().to_string();
                assert!(m.contains("two inputs") && m.contains(&given), "{err}")
            }
            other => panic!("expected a plan error, got {other:?}"),
        }
        assert!(err.to_string().starts_with("excitation plan: "), "{err}");
    }
}
