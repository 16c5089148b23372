//! The shipped passenger-car scenarios (`scenarios/car.toml`, `scenarios/car-semi-active.toml`)
//! do what their comments say: on what a car measures, an active law (LQG) and a
//! semi-active one (Karnopp's clipped sky-hook) ride at least 10 % better than the passive
//! car for at most 25 % more suspension travel, and the reference-model HOSMC is no worse
//! than passive on comfort and travel, with road holding within 10 %.

use std::path::Path;

mod common;

use ridelab_sim::Indicators;
use ridelab_study::scenario::{ControllerSpec, Kind, LqrSpec, PassiveSpec, Scenario};
use ridelab_study::simulate;

fn shipped(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    Scenario::load(&path).unwrap()
}

fn run(s: &Scenario, spec: &ControllerSpec) -> Indicators {
    simulate::run(s, spec).unwrap().indicators
}

/// `a` rides at least 10 % better than `passive` (`aw_rms`) with at most 25 % more
/// travel.
fn rides_better(what: &str, a: &Indicators, passive: &Indicators) {
    assert!(
        a.comfort.aw_rms <= 0.9 * passive.comfort.aw_rms,
        "{what}: aw_rms {} vs passive {}",
        a.comfort.aw_rms,
        passive.comfort.aw_rms
    );
    assert!(
        a.max_suspension_travel <= 1.25 * passive.max_suspension_travel,
        "{what}: travel {} vs passive {}",
        a.max_suspension_travel,
        passive.max_suspension_travel
    );
}

#[test]
fn on_the_car_lqg_rides_better_and_reference_hosmc_is_no_worse_than_passive() {
    let s = shipped("car.toml");
    assert!(s.car_sensors().is_some() && s.estimator().is_some());
    let passive = run(&s, &ControllerSpec::Passive(PassiveSpec));
    // LQR on the estimate from the accelerometer and the travel sensor alone
    let lqg = ControllerSpec::Lqr(LqrSpec {
        q_travel: 3e3,
        r: 1e-6,
        ..<LqrSpec as Kind>::defaults()
    });
    rides_better("LQG", &run(&s, &lqg), &passive);
    // the scenario's own controller: super-twisting on the sky-hook reference body
    let h = run(&s, s.controller());
    common::assert_no_worse_than_passive("HOSMC", &h, &passive);
}

#[test]
fn on_the_semi_active_car_clipped_skyhook_rides_better() {
    let s = shipped("car-semi-active.toml");
    let passive = run(&s, &ControllerSpec::Passive(PassiveSpec));
    let sky = run(&s, s.controller());
    rides_better("clipped sky-hook", &sky, &passive);
    // and the wheel stays on the road
    assert!(
        sky.max_tire_force_ratio < 1.0,
        "{}",
        sky.max_tire_force_ratio
    );
}

#[test]
fn the_cars_semi_active_case_is_the_shipped_semi_active_car() {
    // `ridelab compare scenarios/car.toml` runs the semi-active car in the same report
    // (docs/model.md §18); the standalone file must stay the same car, damper and law
    let car = shipped("car.toml");
    let case = car.compare().case("semi-active").unwrap();
    assert_eq!(case.tables, ["controller", "actuator"]);
    let alone = shipped("car-semi-active.toml");
    let s = &case.scenario;
    assert_eq!(s.vehicle(), alone.vehicle());
    assert_eq!(s.road_spec(), alone.road_spec());
    assert_eq!(s.controller(), alone.controller());
    assert_eq!(s.actuator(), alone.actuator());
    assert_eq!(s.sensors(), alone.sensors());
    assert_eq!(s.car_sensors(), alone.car_sensors());
    assert_eq!(s.estimator(), alone.estimator());
    assert_eq!(
        (s.duration(), s.sample_time()),
        (alone.duration(), alone.sample_time())
    );
    let listed = car.compare().controllers.clone().unwrap();
    assert_eq!(listed, ["passive", "semi-active", "lqr", "hosmc"]);
}
