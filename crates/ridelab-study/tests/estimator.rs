//! A car's sensors and the Kalman filter in the closed loop (docs/model.md §16): the
//! signals are read as defined (the accelerometer under the previous interval's force),
//! the loop's estimate is the filter's formulas replayed on the recorded signals and
//! commands, LQR on the estimate (LQG) of an accelerometer and a travel sensor alone
//! improves the passenger car's comfort, and what cannot work is refused by name.

use ridelab_control::Kalman;
use ridelab_model::{CarSignal, QuarterCar};
use ridelab_study::scenario::Scenario;
use ridelab_study::simulate;

mod common;

/// [`common::PASSENGER_CAR`] for 4 s with a body accelerometer and a travel sensor.
const CAR: [&str; 3] = [
    "simulation.duration=4",
    "sensors.signals=[\"ys_ddot\", \"suspension_travel\"]",
    "estimator.kind=\"kalman\"",
];

/// The car, [`CAR`] and `extra`; a road kind in `extra` replaces the car's road.
fn scenario(extra: &[&str]) -> Result<Scenario, String> {
    let own_road = extra.iter().any(|s| s.starts_with("road.kind"));
    let sets: Vec<String> = common::PASSENGER_CAR
        .iter()
        .chain(&CAR)
        .filter(|s| !(own_road && s.starts_with("road.")))
        .chain(extra)
        .map(|s| s.to_string())
        .collect();
    Scenario::load_with(None, &sets).map_err(|e| e.to_string())
}

#[test]
fn signals_are_read_under_the_previous_force_and_the_estimate_is_the_filters() {
    // noiseless sensors (the filter assumes 0.05 m/s² and 0.5 mm): the readings are the
    // signals' definitions exactly
    let s = scenario(&[
        "estimator.noise=[0.05, 0.0005]",
        "controller.kind=\"lqr\"",
        "controller.r=1e-6",
        "controller.q_travel=3e3",
    ])
    .unwrap();
    let run = simulate::run(&s, s.controller()).unwrap();
    let tr = &run.trace;
    assert_eq!(
        tr.car_signals,
        [CarSignal::YsDdot, CarSignal::SuspensionTravel]
    );
    let car = QuarterCar::new(*s.vehicle()).unwrap();
    for k in 0..tr.len() {
        let x = [tr.ys[k], tr.ys_dot[k], tr.yus[k], tr.yus_dot[k]];
        let before = if k == 0 { 0.0 } else { tr.u[k - 1] };
        // the same function as the loop's, on the same values: the same bits
        assert_eq!(
            tr.car_meas[k][0],
            car.derivative(&x, before + tr.d[k], 0.0, 0.0)[1],
            "k = {k}"
        );
        assert_eq!(tr.car_meas[k][1], tr.ys[k] - tr.yus[k], "k = {k}");
    }
    // replay the filter of the same design on the record: the loop's estimates
    let model = ridelab_design::quarter_car_estimator_model(
        &car,
        &tr.car_signals,
        &[0.05, 0.0005],
        ridelab_design::road_velocity_intensity(256e-6, 20.0),
        s.sample_time(),
    )
    .unwrap();
    let design = ridelab_design::steady_state_kalman(&model).unwrap();
    let a = design.arrays::<2>().unwrap();
    let mut kf = Kalman::<4, 2>::new(a.phi, a.gamma, a.c, a.d, a.gain).unwrap();
    for k in 0..tr.len() {
        let e = kf.update(&[tr.car_meas[k][0], tr.car_meas[k][1]]);
        let got = [
            tr.ys_meas[k],
            tr.ys_dot_meas[k],
            tr.yus_meas[k],
            tr.yus_dot_meas[k],
        ];
        assert_eq!(got, e, "k = {k}");
        kf.set_command(tr.u[k]);
    }
    // and the estimate follows the road-relative state: its error is a small part of it
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0.0), |(s, n), x| (s + x * x, n + 1.0));
        (s / n).sqrt()
    };
    let skip = tr.len() / 4; // the filter's start from x̂ = 0
    let travel = rms(&mut (skip..tr.len()).map(|k| tr.ys[k] - tr.yus[k]));
    let travel_err =
        rms(&mut (skip..tr.len())
            .map(|k| (tr.ys_meas[k] - tr.yus_meas[k]) - (tr.ys[k] - tr.yus[k])));
    assert!(travel_err < 0.1 * travel, "{travel_err} vs {travel}");
    let vel = rms(&mut (skip..tr.len()).map(|k| tr.ys_dot[k]));
    let vel_err = rms(&mut (skip..tr.len()).map(|k| tr.ys_dot_meas[k] - tr.ys_dot[k]));
    assert!(vel_err < 0.3 * vel, "{vel_err} vs {vel}");
}

#[test]
fn lqg_on_an_accelerometer_and_a_travel_sensor_improves_comfort() {
    let noisy = ["sensors.noise=[0.05, 0.0005]", "simulation.duration=10"];
    let mut lqg = noisy.to_vec();
    lqg.extend([
        "controller.kind=\"lqr\"",
        "controller.r=1e-6",
        "controller.q_travel=3e3",
    ]);
    let s = scenario(&lqg).unwrap();
    let a = simulate::run(&s, s.controller()).unwrap();
    let mut passive = noisy.to_vec();
    passive.push("controller.kind=\"passive\"");
    let p = scenario(&passive).unwrap();
    let b = simulate::run(&p, p.controller()).unwrap();
    let (ia, ib) = (&a.indicators, &b.indicators);
    assert!(
        ia.comfort.aw_rms < 0.9 * ib.comfort.aw_rms,
        "aw_rms {} vs passive {}",
        ia.comfort.aw_rms,
        ib.comfort.aw_rms
    );
    assert!(
        ia.max_suspension_travel < 1.25 * ib.max_suspension_travel,
        "travel {} vs passive {}",
        ia.max_suspension_travel,
        ib.max_suspension_travel
    );
}

#[test]
fn what_a_car_cannot_run_is_refused_by_name() {
    let e = scenario(&["estimator.kind=\"none\""]).unwrap_err();
    assert!(e.contains("[estimator]") && e.contains("kalman"), "{e}");
    let e = scenario(&["sensors.signals=[\"ys\", \"suspension_travel\"]"]).unwrap_err();
    assert!(
        e.contains("[sensors] signals") && e.contains("absolute"),
        "{e}"
    );
    let e = scenario(&["sensors.signals=[\"ys_ddot\", \"ys_ddot\"]"]).unwrap_err();
    assert!(e.contains("twice"), "{e}");
    let e = scenario(&["sensors.noise=[0.05]"]).unwrap_err();
    assert!(
        e.contains("[sensors] noise") && e.contains("one per signal"),
        "{e}"
    );
    // the sensors' noise is the filter's by default: zero makes R singular
    let e = scenario(&[]).unwrap_err();
    assert!(e.contains("[estimator] noise") && e.contains("> 0"), "{e}");
    // without an ISO road the filter's road is not known
    let e = scenario(&["road.kind=\"bump\"", "sensors.noise=[0.05, 0.0005]"]).unwrap_err();
    assert!(e.contains("road_intensity"), "{e}");
    assert!(scenario(&[
        "road.kind=\"bump\"",
        "sensors.noise=[0.05, 0.0005]",
        "estimator.road_intensity=1e-3"
    ])
    .is_ok());
    let e = scenario(&["sensors.velocity=\"difference\""]).unwrap_err();
    assert!(e.contains("[sensors] velocity"), "{e}");
}

#[test]
fn the_state_signals_are_todays_loop() {
    // the four states listed explicitly are the default, bit for bit
    let sets = |extra: &str| -> Vec<String> {
        ["controller.kind=\"hosmc\"", extra]
            .iter()
            .filter(|s| !s.is_empty())
            .map(|s| s.to_string())
            .collect()
    };
    let a = Scenario::load_with(None, &sets("")).unwrap();
    let b = Scenario::load_with(
        None,
        &sets("sensors.signals=[\"ys\", \"ys_dot\", \"yus\", \"yus_dot\"]"),
    )
    .unwrap();
    assert_eq!(a, b);
    let e = Scenario::load_with(None, &sets("estimator.kind=\"kalman\"")).unwrap_err();
    assert!(e.to_string().contains("[sensors] signals"), "{e}");
}

#[test]
fn a_written_car_scenario_reads_back_the_same() {
    let s = scenario(&[
        "sensors.signals=[\"ys_ddot\", \"suspension_travel\", \"yus_ddot\"]",
        "sensors.noise=[0.05, 0.0005, 0.2]",
        "sensors.quantization=[0, 1e-4, 0]",
        "actuator.kind=\"semi_active\"",
        "actuator.damping_min=300",
        "actuator.damping_max=4000",
    ])
    .unwrap();
    let text = s.to_toml();
    let back = Scenario::parse(&text, "written.toml", None).unwrap();
    assert_eq!(back, s, "{text}");
    assert!(
        text.contains("[estimator]") && text.contains("road_intensity"),
        "{text}"
    );
}

#[test]
fn the_filter_is_designed_once_per_sample_time() {
    use ridelab_study::scenario::ParamKey;
    let s = scenario(&["sensors.noise=[0.05, 0.0005]"]).unwrap();
    let designed = *s.car_sensing().unwrap();
    // a drawn plant keeps the controller's model, so its filter
    let plant = s.with_parameter(ParamKey::SprungMass, 450.0).unwrap();
    assert_eq!(plant.car_sensing(), Some(&designed));
    assert_eq!(plant.loop_config(false).unwrap().sensing, Some(designed));
    // another sample time is another filter
    let slower = s.with_sample_time(2e-3).unwrap();
    assert!(slower.car_sensing().is_some_and(|c| *c != designed));
}
