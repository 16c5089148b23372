//! The semi-active damper of docs/model.md §8.5 in the closed loop: at every sample the
//! damper's whole force `−bs·v + ū` dissipates, it is the projection of the law's command
//! onto what the damper can give, and a zero command is the passive car bit for bit.

use ridelab_study::scenario::Scenario;
use ridelab_study::simulate;

mod common;

/// [`common::PASSENGER_CAR`] for 4 s with a damper set between 300 and 4000 N·s/m
/// (passive setting 1500).
const CAR: [&str; 2] = ["simulation.duration=4", "actuator.kind=\"semi_active\""];

fn scenario(extra: &[&str]) -> anyhow::Result<Scenario> {
    let sets: Vec<String> = common::PASSENGER_CAR
        .iter()
        .chain(&CAR)
        .chain(extra)
        .map(|s| s.to_string())
        .collect();
    Ok(Scenario::load_with(None, &sets)?)
}

fn semi_active(extra: &[&str]) -> Scenario {
    let mut sets = vec!["actuator.damping_min=300", "actuator.damping_max=4000"];
    sets.extend_from_slice(extra);
    scenario(&sets).unwrap()
}

/// Karnopp's clipped sky-hook (Karnopp, Crosby & Harwood 1974), from its definition: the
/// damper's whole force is the sky-hook force `−c_sky·ẏs` when that dissipates and is
/// within reach, else the nearest setting's (`c_min` when the sky-hook force would push).
fn karnopp(c_sky: f64, ys_dot: f64, v: f64, cmin: f64, cmax: f64) -> f64 {
    if ys_dot * v > 0.0 {
        -(c_sky * ys_dot / v).clamp(cmin, cmax) * v
    } else {
        -cmin * v
    }
}

#[test]
fn clipped_skyhook_dissipates_and_is_karnopps() {
    let (bs, cmin, cmax, c_sky) = (1500.0, 300.0, 4000.0, 3000.0);
    let s = semi_active(&[
        "controller.kind=\"skyhook\"",
        "controller.c_sky=3000",
        "controller.replace_passive=true",
    ]);
    let run = simulate::run(&s, s.controller()).unwrap();
    let tr = &run.trace;
    let (mut clipped, mut passed) = (0, 0);
    for k in 0..tr.len() {
        let v = tr.ys_dot[k] - tr.yus_dot[k];
        // the law (§12): the sky-hook force with the passive damper's given back
        let wanted = -c_sky * tr.ys_dot[k] + bs * v;
        let scale = c_sky * tr.ys_dot[k].abs() + bs * (tr.ys_dot[k].abs() + tr.yus_dot[k].abs());
        assert!(
            (tr.u_cmd[k] - wanted).abs() <= 4.0 * f64::EPSILON * scale,
            "k = {k}"
        );
        // the damper's whole force −c·v, c ∈ [c_min, c_max]: Karnopp's
        let whole = -bs * v + tr.u[k];
        let want = karnopp(c_sky, tr.ys_dot[k], v, cmin, cmax);
        // rounding of the law's form and of −bs·v + ū: a few ulps of the larger force
        let tol = 8.0 * f64::EPSILON * (scale + cmax * v.abs());
        assert!((whole - want).abs() <= tol, "k = {k}: {whole} vs {want}");
        assert!(whole * v <= tol * v.abs(), "k = {k}: the damper pushes");
        assert_eq!(tr.f_act[k], tr.u[k]);
        if tr.u[k] == tr.u_cmd[k] {
            passed += 1;
        } else {
            clipped += 1;
        }
    }
    // the road makes the damper clip often and pass the law's force often
    assert!(
        clipped > tr.len() / 10 && passed > tr.len() / 10,
        "{clipped} / {passed}"
    );
}

#[test]
fn every_law_is_clipped_to_a_dissipative_force() {
    // the added sky-hook and the sliding-mode laws, whose commands the damper clips
    for kind in ["skyhook", "smc", "hosmc", "lqr"] {
        let s = semi_active(&[&format!("controller.kind=\"{kind}\"")]);
        let run = simulate::run(&s, s.controller()).unwrap();
        let tr = &run.trace;
        for k in 0..tr.len() {
            let v = tr.ys_dot[k] - tr.yus_dot[k];
            let whole = -1500.0 * v + tr.u[k];
            let tol = 4.0 * f64::EPSILON * 4000.0 * v.abs();
            assert!(whole * v <= tol * v.abs(), "{kind} k = {k}");
            assert!(
                whole.abs() <= 4000.0 * v.abs() + tol && whole.abs() >= 300.0 * v.abs() - tol,
                "{kind} k = {k}"
            );
        }
    }
}

#[test]
fn a_zero_command_is_the_passive_car() {
    let semi = semi_active(&["controller.kind=\"passive\""]);
    let passive = scenario(&["actuator.kind=\"ideal\"", "controller.kind=\"passive\""]).unwrap();
    let a = simulate::run(&semi, semi.controller()).unwrap();
    let b = simulate::run(&passive, passive.controller()).unwrap();
    assert_eq!(a.trace.ys, b.trace.ys);
    assert_eq!(a.trace.yus_dot, b.trace.yus_dot);
    assert_eq!(a.indicators.rci.to_bits(), b.indicators.rci.to_bits());
}

#[test]
fn clipped_skyhook_beats_passive_comfort_on_the_car() {
    // Karnopp's point (1974): sky-hook damping, even clipped to what a damper can do,
    // lowers the body's acceleration against the passive damper (here by about a third)
    let sky = semi_active(&[
        "controller.kind=\"skyhook\"",
        "controller.c_sky=3000",
        "controller.replace_passive=true",
    ]);
    let passive = semi_active(&["controller.kind=\"passive\""]);
    let a = simulate::run(&sky, sky.controller()).unwrap();
    let p = simulate::run(&passive, passive.controller()).unwrap();
    assert!(
        a.indicators.comfort.aw_rms < 0.8 * p.indicators.comfort.aw_rms,
        "{} vs {}",
        a.indicators.comfort.aw_rms,
        p.indicators.comfort.aw_rms
    );
}

#[test]
fn bad_dampers_are_refused_with_the_key() {
    let err = |extra: &[&str]| scenario(extra).unwrap_err().to_string();
    let e = err(&["actuator.damping_max=4000"]);
    assert!(
        e.contains("[actuator] damping_min") && e.contains("needed"),
        "{e}"
    );
    let e = err(&["actuator.damping_min=1600", "actuator.damping_max=4000"]);
    assert!(
        e.contains("[actuator] damping_min") && e.contains("suspension_damping = 1500"),
        "{e}"
    );
    let e = err(&["actuator.damping_min=300", "actuator.damping_max=200"]);
    assert!(e.contains("[actuator] damping_max"), "{e}");
    let e = err(&[
        "actuator.damping_min=300",
        "actuator.damping_max=4000",
        "actuator.time_constant=0.01",
    ]);
    assert!(
        e.contains("time_constant") && e.contains("first_order"),
        "{e}"
    );
    let e = scenario(&["actuator.kind=\"ideal\"", "actuator.damping_min=300"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("damping_min") && e.contains("semi_active"),
        "{e}"
    );
}
