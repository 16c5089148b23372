//! The sliding-mode laws tracking the sky-hook reference body (docs/model.md §17) in the
//! closed loop: the loop's sliding variable is the one of the reference model replayed on
//! the recorded wheel velocity, a tuning's candidates get the objectives of their own
//! runs, and on a passenger car the reference-model HOSMC is no worse than passive.

use ridelab_moga::{Evaluation, Problem};
use ridelab_study::scenario::{ControllerKind, ControllerSpec, Scenario};
use ridelab_study::simulate;
use ridelab_study::tune::TuningProblem;

mod common;

fn scenario(extra: &[&str]) -> Scenario {
    let sets: Vec<String> = common::PASSENGER_CAR
        .iter()
        .chain(&["simulation.duration=10"])
        .chain(extra)
        .map(|s| s.to_string())
        .collect();
    Scenario::load_with(None, &sets).unwrap()
}

#[test]
fn the_loops_sliding_variable_is_the_replayed_models() {
    for kind in ["smc", "hosmc"] {
        let s = scenario(&[
            &format!("controller.kind=\"{kind}\""),
            "controller.reference=\"skyhook\"",
            "controller.reference_damping_ratio=0.3",
            "simulation.duration=2",
        ]);
        let run = simulate::run(&s, s.controller()).unwrap();
        let tr = &run.trace;
        let v = s.nominal_vehicle();
        let c_sky = 2.0 * 0.3 * (v.suspension_stiffness * v.sprung_mass).sqrt();
        let mut model = ridelab_design::skyhook_reference(
            v.sprung_mass,
            v.suspension_stiffness,
            v.suspension_damping,
            c_sky,
            s.sample_time(),
        )
        .unwrap()
        .model();
        let alpha = s.controller().alpha().unwrap();
        for k in 0..tr.len() {
            let m = [
                tr.ys_meas[k],
                tr.ys_dot_meas[k],
                tr.yus_meas[k],
                tr.yus_dot_meas[k],
            ];
            let r = model.reference(&m);
            let sigma = ridelab_control::sliding_variable(
                alpha,
                &ridelab_control::Measurement {
                    state: m,
                    reference: r,
                },
            );
            assert_eq!(tr.sigma[k], sigma, "{kind} k = {k}");
            model.advance(m[3]);
        }
        // the law keeps the body near the reference: |σ| far below the body's velocity
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak(&tr.sigma) < 0.2 * peak(&tr.ys_dot), "{kind}");
    }
}

#[test]
fn a_tunings_candidates_get_their_own_runs_objectives() {
    let s = scenario(&[
        "controller.kind=\"hosmc\"",
        "controller.reference=\"skyhook\"",
        "simulation.duration=1",
        "tuning.objectives=[\"aw_rms\", \"rhi\"]",
    ]);
    let p = TuningProblem::new(&s, ControllerKind::Hosmc, 2).unwrap();
    // candidates spread over the decision space (the reference is the scenario's)
    let xs: Vec<Vec<f64>> = (0..11)
        .map(|i| {
            let t = i as f64 / 10.0;
            let mut h = match *s.controller() {
                ControllerSpec::Hosmc(h) => h,
                _ => unreachable!(),
            };
            (h.k1, h.k2) = (0.5 + 8.0 * t, 1.0 + 40.0 * (1.0 - t));
            p.decision_vector(&ControllerSpec::Hosmc(h))
        })
        .collect();
    let mut out = vec![Evaluation::unset(p.n_obj(), p.n_constr()); xs.len()];
    p.evaluate(&xs, &mut out);
    for (x, e) in xs.iter().zip(&out) {
        let spec = p.spec(x);
        assert_eq!(spec.reference(), s.controller().reference());
        let run = simulate::run(&s, &spec).unwrap();
        assert_eq!(e.objectives[0], run.indicators.comfort.aw_rms, "{x:?}");
        assert_eq!(e.objectives[1], run.indicators.rhi, "{x:?}");
    }
}

#[test]
fn reference_model_hosmc_is_no_worse_than_passive_on_the_car() {
    let hosmc = scenario(&[
        "controller.kind=\"hosmc\"",
        "controller.reference=\"skyhook\"",
        "controller.reference_damping_ratio=0.3",
        "controller.alpha=5",
    ]);
    let passive = scenario(&["controller.kind=\"passive\""]);
    let a = simulate::run(&hosmc, hosmc.controller())
        .unwrap()
        .indicators;
    let p = simulate::run(&passive, passive.controller())
        .unwrap()
        .indicators;
    common::assert_no_worse_than_passive("HOSMC", &a, &p);
    // the paper's zero reference fights the road: the body's height over the ground is
    // held, the wheel lifts (tire force far beyond passive's)
    let zero = scenario(&["controller.kind=\"hosmc\""]);
    let z = simulate::run(&zero, zero.controller()).unwrap().indicators;
    assert!(z.rhi > 5.0 * p.rhi, "{} vs {}", z.rhi, p.rhi);
}

#[test]
fn the_reference_keys_are_checked_and_written() {
    let e = Scenario::load_with(
        None,
        &[
            "controller.kind=\"hosmc\"".into(),
            "controller.reference_damping_ratio=0.5".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("reference_damping_ratio") && e.contains("skyhook"),
        "{e}"
    );
    let e = Scenario::load_with(
        None,
        &[
            "controller.kind=\"skyhook\"".into(),
            "controller.reference=\"skyhook\"".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reference"), "{e}");
    let s = scenario(&[
        "controller.kind=\"smc\"",
        "controller.reference=\"skyhook\"",
        "controller.reference_damping_ratio=0.4",
    ]);
    let back = Scenario::parse(&s.to_toml(), "written.toml", None).unwrap();
    assert_eq!(back, s);
}
