//! `gains_for_another_car` (crate::warnings): a controller's feedback against the car's own
//! suspension — the figures quoted in the warnings table, computed from their definition.

use ridelab_study::scenario::Scenario;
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
    let mut car_sky = CAR.to_vec();
    car_sky.push("controller.kind=skyhook");
    let car = scenario(&car_sky);
    let want = 60.0 / (2.0 * (20000.0f64 * 400.0).sqrt());
    assert!((scale(&car) - want).abs() < 1e-15 && (want - 0.0106).abs() < 1e-4);
    assert!(fires(&car));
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
    let mut car_lqr = CAR.to_vec();
    car_lqr.push("controller.kind=lqr");
    let car = scenario(&car_lqr);
    assert_eq!(scale(&car), lqr_scale(&car));
    assert!((scale(&car) - 0.0014).abs() < 1e-4, "{}", scale(&car));
    assert!(fires(&car));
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
