//! The quarter car run in the loop of any shape (`MimoSimulator<N, 1, 4>`: its
//! `MimoPlant` and output rows, the state measured, its laws as controllers of four
//! signals and one command) against the quarter car's own loop (`Simulator`), an
//! independent implementation of the same digital loop (docs/model.md §3, §8–§10): the
//! states, the commands, the measurements and `a_w` agree bit for bit (the same
//! discretisation, state step, laws, sensors, command path and filter update), and the
//! recorded outputs, which the quarter car's loop forms by hand (`ÿs` from the equation
//! of motion) and the loop of any shape from the output map, within `5e-13` of the
//! largest magnitude (observed ≤ 5.1e-14, on `ÿs`: the two sums differ in their rounding
//! only).

use ridelab_control::lanes::{SkyhookLanes, SmcLanes, SuperTwistingLanes};
use ridelab_control::mimo::MultiController;
use ridelab_control::{
    AnyController, Controller, NominalModel, Passive, Skyhook, Smc, SuperTwisting, Switching,
};
use ridelab_model::road::Bump;
use ridelab_model::{
    ActuatorModel, Disturbance, MimoOutputRow, MimoPlant, QuarterCar, QuarterCarParams,
    QuarterCarPlant, Road, Signal,
};
use ridelab_sim::mimo::{MimoConfig, MimoSimulator, MimoTrace};
use ridelab_sim::{CommandPath, LinearFilter, LoopConfig, Sensors, Simulator, Trace, Velocity};

const TS: f64 = 1e-3;
const SAMPLES: usize = 3001;

/// Both loops of one configuration.
struct Pair<const N: usize> {
    quarter: Simulator,
    mimo: MimoSimulator<N, 1, 4>,
}

fn pair<const N: usize>(config: &LoopConfig) -> Pair<N> {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::paper();
    let quarter = Simulator::with_signals(car, &road, &d, TS, SAMPLES, config).unwrap();
    let plant = QuarterCarPlant::new(car, config.actuator).unwrap();
    assert_eq!(plant.states(), N);
    let linear: MimoPlant<N, 1> = plant.linear::<N>().unwrap().into();
    let outputs: Vec<MimoOutputRow<N, 1>> = plant
        .output_matrices::<N>()
        .into_iter()
        .map(Into::into)
        .collect();
    // the measured signals are the first four states
    let measure: [[f64; N]; 4] =
        core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    let signals: [&dyn Signal; 2] = [&road, &d];
    let mimo = MimoSimulator::new(
        &linear,
        |w| plant.rest_state::<N>(w[0]),
        &signals,
        outputs,
        measure,
        &MimoConfig {
            path: config.path,
            sensors: config.sensors,
            comfort: config.comfort.map(|f| (f, 0)),
        },
        TS,
        SAMPLES,
    )
    .unwrap();
    Pair { quarter, mimo }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The two runs of one controller agree (see the module docs).
fn agree(q: &Trace, m: &MimoTrace, what: &str) {
    assert_eq!(q.len(), m.t.len(), "{what}");
    for (i, col) in [&q.ys, &q.ys_dot, &q.yus, &q.yus_dot]
        .into_iter()
        .enumerate()
    {
        assert_eq!(bits(col), bits(&m.x[i]), "{what}: state {i}");
    }
    if m.x.len() == 5 {
        assert_eq!(bits(&q.f_act), bits(&m.x[4]), "{what}: actuator force");
    }
    assert_eq!(bits(&q.u), bits(&m.u[0]), "{what}: u");
    assert_eq!(bits(&q.u_cmd), bits(&m.u_cmd[0]), "{what}: u_cmd");
    for (i, col) in [&q.ys_meas, &q.ys_dot_meas, &q.yus_meas, &q.yus_dot_meas]
        .into_iter()
        .enumerate()
    {
        assert_eq!(bits(col), bits(&m.meas[i]), "{what}: measurement {i}");
    }
    assert_eq!(bits(&q.y0), bits(&m.w[0]), "{what}: road");
    assert_eq!(bits(&q.d), bits(&m.w[1]), "{what}: disturbance");
    if !m.a_w.is_empty() {
        assert_eq!(bits(&q.a_w), bits(&m.a_w), "{what}: a_w");
    }
    // the output rows: ÿs, ys − yus, kt(yus − y0)
    let kt = QuarterCarParams::PAPER.tire_stiffness;
    let travel: Vec<f64> = q.suspension_travel();
    let tire: Vec<f64> = q.tire_deflection().iter().map(|v| kt * v).collect();
    for (r, want) in [&q.ys_ddot, &travel, &tire].into_iter().enumerate() {
        let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let worst = want
            .iter()
            .zip(&m.y[r])
            .fold(0.0f64, |a, (w, g)| a.max((w - g).abs()));
        assert!(
            worst <= 5e-13 * scale,
            "{what}: row {r}: {worst:e} of {scale:e}"
        );
    }
}

/// Every law and bank on both loops of `config`.
fn check<const N: usize>(config: &LoopConfig, what: &str) {
    let p = pair::<N>(config);
    let m = NominalModel::PAPER;
    let laws: [AnyController; 6] = [
        AnyController::Passive(Passive),
        AnyController::Smc(Smc::new(m, 10.0, 0.55, Switching::Sign).unwrap()),
        AnyController::Smc(
            Smc::new(
                m,
                10.0,
                0.55,
                Switching::Saturation {
                    boundary_layer: 0.01,
                },
            )
            .unwrap(),
        ),
        AnyController::SuperTwisting(SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap()),
        AnyController::Skyhook(Skyhook::new(60.0, 5.0).unwrap()),
        AnyController::Lqr(ridelab_control::Lqr::new([100.0, 20.0, -300.0, 1.0]).unwrap()),
    ];
    for law in laws {
        let what = format!("{what}, {law:?}");
        let q = p.quarter.trace(&mut { law }).unwrap();
        let mm = p.mimo.run(&mut { law }).unwrap();
        agree(&q, &mm, &what);
    }
    // banks, packed and through their lane arrays, against the quarter car's lanes
    let st: [SuperTwisting; 4] =
        core::array::from_fn(|l| SuperTwisting::new(m, 10.0, 1.0 + l as f64, 9.69).unwrap());
    let sm: [Smc; 4] =
        core::array::from_fn(|l| Smc::new(m, 5.0 + l as f64, 0.55, Switching::Sign).unwrap());
    let sk: [Skyhook; 4] = core::array::from_fn(|l| Skyhook::new(20.0 * l as f64, 1.0).unwrap());
    let st_bank = SuperTwistingLanes::new(&st).unwrap();
    let sm_bank = SmcLanes::new(&sm).unwrap();
    let sk_bank = SkyhookLanes::new(&sk);
    let mut packed: [MimoTrace; 4] = Default::default();
    for (l, r) in p.mimo.run_packed(&st_bank, &mut packed).iter().enumerate() {
        r.unwrap();
        agree(
            &p.quarter.trace(&mut { st[l] }).unwrap(),
            &packed[l],
            &format!("{what}, hosmc bank {l}"),
        );
    }
    for (l, tr) in p.mimo.traces(&mut { sm_bank }).into_iter().enumerate() {
        agree(
            &p.quarter.trace(&mut { sm[l] }).unwrap(),
            &tr.unwrap(),
            &format!("{what}, smc bank {l}"),
        );
    }
    for (l, r) in p.mimo.run_packed(&sk_bank, &mut packed).iter().enumerate() {
        r.unwrap();
        agree(
            &p.quarter.trace(&mut { sk[l] }).unwrap(),
            &packed[l],
            &format!("{what}, skyhook bank {l}"),
        );
    }
}

#[test]
fn the_ideal_loop_and_the_comfort_filter() {
    check::<4>(&LoopConfig::default(), "ideal");
    check::<4>(
        &LoopConfig {
            comfort: Some(LinearFilter::iso2631_wk()),
            ..LoopConfig::default()
        },
        "comfort",
    );
}

#[test]
fn sensors_limits_delay_and_a_first_order_actuator() {
    let sensors = Sensors::new(
        [2e-5, 1e-3, 0.0, 4e-3],
        [1e-5, 0.0, 2e-5, 1e-3],
        Velocity::Measured,
        11,
    )
    .unwrap();
    check::<4>(
        &LoopConfig {
            sensors,
            path: CommandPath::new(20.0, 4000.0, 2).unwrap(),
            ..LoopConfig::default()
        },
        "noise, limits",
    );
    let encoders = Sensors::new(
        [1e-5, 0.0, 1e-5, 0.0],
        [0.00094, 0.0, 0.00094, 0.0],
        Velocity::Difference,
        3,
    )
    .unwrap();
    check::<5>(
        &LoopConfig {
            actuator: ActuatorModel::FirstOrder {
                time_constant: 0.005,
            },
            sensors: encoders,
            path: CommandPath::new(39.0, f64::INFINITY, 1).unwrap(),
            damper: None,
            sensing: None,
            comfort: Some(LinearFilter::iso2631_wk()),
        },
        "encoders, first order",
    );
}

#[test]
fn the_quarter_cars_laws_are_controllers_of_four_signals() {
    // the zero reference: the bits of step with Measurement::regulate
    let mut a = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let mut b = a;
    for k in 0..50 {
        let x = [0.01 * (k as f64).sin(), -0.2, 0.003 * k as f64, 0.1];
        let want = Controller::step(&mut a, &ridelab_control::Measurement::regulate(x), TS);
        assert_eq!(b.commands(&x, TS)[0].to_bits(), want.to_bits());
    }
}
