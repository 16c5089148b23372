//! `gains_for_another_car` (crate::warnings): a controller's feedback against the car's own
//! suspension — the figures quoted in the warnings table, computed from their definition.

use ridelab_study::scenario::{ControllerSpec, Scenario};
use ridelab_study::warnings;

const CAR: [&str; 5] = [
    "vehicle.sprung_mass=400",
    "vehicle.unsprung_mass=40",
    "vehicle.suspension_stiffness=20000",
    "vehicle.tire_stiffness=180000",
    "vehicle.suspension_damping=1500",
];

fn scenario(sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load_with(None, &sets).unwrap()
}

fn scale(s: &Scenario) -> f64 {
    s.controller()
        .feedback_scale(s.vehicle(), &s.nominal_vehicle(), s.sample_time())
        .unwrap()
}

fn fires(s: &Scenario) -> bool {
    warnings::scenario(s)
        .iter()
        .any(|w| w.code == "gains_for_another_car")
}

#[test]
fn default_gains_on_the_rig_and_on_a_car() {
    // sky-hook: c_sky / (2·√(ks·ms)) = 60 / (2·√(900·2.45)) on the rig
    let rig = scenario(&["controller.kind=skyhook"]);
    let want = 60.0 / (2.0 * (900.0f64 * 2.45).sqrt());
    assert!((scale(&rig) - want).abs() < 1e-15 && (want - 0.639).abs() < 1e-3);
    assert!(!fires(&rig));
    // on the car the defaults scale with it (docs/model.md §12): the same share of the
    // car's critical damping, c_sky = 60·√(20000·400/(900·2.45)) N·s/m
    let mut car_sky = CAR.to_vec();
    car_sky.push("controller.kind=skyhook");
    let car = scenario(&car_sky);
    let ControllerSpec::Skyhook(sky) = *car.controller() else {
        unreachable!()
    };
    let c = 60.0 * (20000.0f64 * 400.0 / (900.0 * 2.45)).sqrt();
    assert!((sky.c_sky - c).abs() < 1e-9 * c, "{}", sky.c_sky);
    assert!((scale(&car) - want).abs() < 1e-12, "{}", scale(&car));
    assert!(!fires(&car));
    // rig-sized gains written out on the car are what the warning is for
    car_sky.push("controller.c_sky=60");
    let small = scenario(&car_sky);
    let want = 60.0 / (2.0 * (20000.0f64 * 400.0).sqrt());
    assert!((scale(&small) - want).abs() < 1e-15 && (want - 0.0106).abs() < 1e-4);
    assert!(fires(&small));
    // LQR: the default weights' K (as the run reports it) on the rig, then on the car
    let lqr_scale = |s: &Scenario| {
        let k = s.lqr_gain(s.controller()).unwrap();
        let v = s.vehicle();
        let critical = 2.0 * (v.suspension_stiffness * v.sprung_mass).sqrt();
        (k[0].abs().max(k[2].abs()) / v.suspension_stiffness)
            .max(k[1].abs().max(k[3].abs()) / critical)
    };
    let rig = scenario(&["controller.kind=lqr"]);
    assert_eq!(scale(&rig), lqr_scale(&rig));
    assert!((scale(&rig) - 0.82).abs() < 0.01, "{}", scale(&rig));
    assert!(!fires(&rig));
    // the car's scaled weights give a controller of the car's size; the rig's weights
    // written out give one of the rig's (passive in effect)
    let mut car_lqr = CAR.to_vec();
    car_lqr.push("controller.kind=lqr");
    let car = scenario(&car_lqr);
    assert_eq!(scale(&car), lqr_scale(&car));
    assert!(scale(&car) > 0.05 && !fires(&car), "{}", scale(&car));
    car_lqr.extend([
        "controller.q_travel=1e4",
        "controller.q_tire=2.5e4",
        "controller.r=1e-2",
    ]);
    let rig_sized = scenario(&car_lqr);
    assert!(
        (scale(&rig_sized) - 0.0014).abs() < 1e-4,
        "{}",
        scale(&rig_sized)
    );
    assert!(fires(&rig_sized));
    // a sky-hook sized for a car on the rig dwarfs the rig's suspension
    let big = scenario(&["controller.kind=skyhook", "controller.c_sky=20000"]);
    assert!(scale(&big) > 100.0 && fires(&big));
    // SMC and HOSMC gains are per unit of mass: no scale
    let smc = scenario(&["controller.kind=smc"]);
    assert!(smc
        .controller()
        .feedback_scale(smc.vehicle(), &smc.nominal_vehicle(), 1e-3)
        .is_none());
}

#[test]
fn defaults_and_bounds_scale_by_the_stated_rule() {
    use ridelab_study::scenario::{ControllerKind, Kind, LqrSpec};
    let car = ridelab_model::QuarterCarParams {
        sprung_mass: 400.0,
        unsprung_mass: 40.0,
        suspension_stiffness: 20000.0,
        suspension_damping: 1500.0,
        tire_stiffness: 180000.0,
        tire_damping: 0.0,
    };
    let rig = ridelab_model::QuarterCarParams::PAPER;
    // on the rig every factor is exactly 1: the paper's defaults
    for kind in ControllerKind::ALL {
        assert_eq!(kind.defaults_for(&rig), kind.defaults(), "{}", kind.name());
    }
    // LQR on the car, from the rule's definition
    let ControllerSpec::Lqr(w) = ControllerKind::Lqr.defaults_for(&car) else {
        unreachable!()
    };
    let d = <LqrSpec as Kind>::defaults();
    let sq = |x: f64| x * x;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert_eq!(w.q_acceleration, d.q_acceleration);
    assert!(close(
        w.q_travel,
        d.q_travel * sq((20000.0 / 400.0) / (900.0 / 2.45))
    ));
    assert!(close(
        w.q_tire,
        d.q_tire * sq((180000.0 / 400.0) / (2500.0 / 2.45))
    ));
    assert!(close(w.r, d.r * sq(2.45 / 400.0)));
    assert_eq!(w.q_velocity, 0.0);
    // the default bounds scale alike
    let t = ControllerKind::Skyhook.tunable().unwrap();
    let f = (20000.0f64 * 400.0 / (900.0 * 2.45)).sqrt();
    let b = t.default_bounds(&t.parameters()[0], &car).unwrap();
    assert!(b.0 == 0.0 && close(b.1, 2000.0 * f), "{b:?}");
    // a car without a spring keeps the rig's sky-hook defaults (no factor of 0)
    let soft = ridelab_model::QuarterCarParams {
        suspension_stiffness: 0.0,
        ..car
    };
    assert_eq!(
        ControllerKind::Skyhook.defaults_for(&soft),
        ControllerKind::Skyhook.defaults()
    );
}

#[test]
fn no_shipped_scenario_warns() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load_with(Some(&path), &[]).unwrap();
            assert!(!fires(&s), "{}", path.display());
        }
    }
}
