//! `hosmc` with `anti_windup = true` (docs/model.md §4): the tuning's lanes give each
//! candidate's objectives with the bits of its own simulation, the scenario round-trips,
//! and the law needs a force limit.

use ridelab_moga::{Evaluation, Problem};
use ridelab_study::scenario::{ControllerKind, ControllerSpec, HosmcSpec, Scenario};
use ridelab_study::simulate;
use ridelab_study::tune::TuningProblem;

fn rig(sets: &[&str]) -> Result<Scenario, String> {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/quanser-rig.toml"
    );
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load_with(Some(std::path::Path::new(file)), &sets).map_err(|e| e.0)
}

#[test]
fn tuning_lanes_give_each_candidates_own_run() {
    // a 15 N limit saturates the rig's commands often, so the conditioning acts
    let s = rig(&[
        "controller.kind=hosmc",
        "controller.anti_windup=true",
        "actuator.force_limit=15",
        "simulation.duration=3",
    ])
    .unwrap();
    let p = TuningProblem::new(&s, ControllerKind::Hosmc, 2).unwrap();
    let xs: Vec<Vec<f64>> = (0..19)
        .map(|i| vec![0.5 + 0.5 * i as f64, 2.0 + 2.5 * i as f64])
        .collect();
    let mut out = vec![Evaluation::unset(p.n_obj(), p.n_constr()); xs.len()];
    p.evaluate(&xs, &mut out);
    let mut differs = 0;
    for (x, e) in xs.iter().zip(&out) {
        let spec = ControllerSpec::Hosmc(HosmcSpec {
            alpha: 10.0,
            k1: x[0],
            k2: x[1],
            anti_windup: true,
            ..HosmcSpec::default()
        });
        let run = simulate::run(&s, &spec).unwrap();
        let want = run.indicators.objectives();
        let got: Vec<u64> = e.objectives.iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want.map(f64::to_bits), "{x:?}");
        // the same gains without the conditioning
        let plain = ControllerSpec::Hosmc(HosmcSpec {
            anti_windup: false,
            ..spec.as_kind::<HosmcSpec>().unwrap()
        });
        differs += usize::from(simulate::run(&s, &plain).unwrap().indicators != run.indicators);
    }
    assert!(differs > 0, "the limit acts on some candidate");
}

#[test]
fn the_scenario_keeps_the_switch_and_needs_a_limit() {
    let s = rig(&["controller.kind=hosmc", "controller.anti_windup=true"]).unwrap();
    let text = s.to_toml();
    assert!(text.contains("anti_windup = true"), "{text}");
    let again = Scenario::parse(&text, "again.toml", None).unwrap();
    assert_eq!(again, s);
    // the plain law writes no key: the paper's files stay as they were
    let plain = rig(&["controller.kind=hosmc"]).unwrap();
    assert!(!plain.to_toml().contains("anti_windup"));
    let e = rig(&[
        "controller.kind=hosmc",
        "controller.anti_windup=true",
        "actuator.force_limit=inf",
    ])
    .unwrap_err();
    assert!(
        e.contains("[controller] anti_windup: conditions the integrator on [actuator] force_limit"),
        "{e}"
    );
    let e = rig(&["controller.kind=smc", "controller.anti_windup=true"]).unwrap_err();
    assert!(
        e.contains("anti_windup is a parameter of kind \"hosmc\""),
        "{e}"
    );
}
