//! The half car's frequency response (docs/model.md §13, §14) against truth.
//!
//! - **Decoupled exact response.** With `pitch_inertia = ms·a·b` the half car is two
//!   quarter cars (tests/half_car.rs), so the magnitude of each axle's travel and tire
//!   force per metre of road is the corner quarter car's transfer function — the rear's
//!   delay changes only the phase. The half car's exact response (its 8-state model, the
//!   rear road delayed in the frequency domain) and the quarter car's
//!   (`ridelab_sim::frequency::passive_response`, 4 states) are independent computations;
//!   observed agreement 7.5e-14 relative at worst, the test fails at 1e-10.
//! - **Sampled against exact.** The passive half car's sampled gains (the loop, §13's
//!   window) against its exact response: the definition's leakage and left-over start-up
//!   transient, as for the quarter car (observed ≤ 3.3e-4 relative on this grid; the test
//!   allows 1e-2, the quarter car's tolerance for the same definition).
//! - **Wheelbase filter.** The heave acceleration of the centre of gravity for a
//!   symmetric car (`a = b`, equal axles) vanishes where the axles are excited in
//!   opposition, `f = V/(2(a + b))`, and the pitch acceleration where they are in phase,
//!   `f = V/(a + b)`: the exact response there is 0 to rounding (observed ≤ 1.8e-15 of
//!   the response at 1.3 times that frequency; the test fails above 1e-9).

use ridelab_model::{ActuatorModel, Disturbance, HalfCarParams, QuarterCar, QuarterCarPlant};
use ridelab_sim::frequency::{grid, passive_response as quarter_response};
use ridelab_sim::{CommandPath, Sensors};
use ridelab_study::half_car::frequency::{self, SIGNALS};
use ridelab_study::half_car::HalfCarSetup;
use ridelab_study::scenario::{ControllerSpec, PassiveSpec};

fn setup(p: HalfCarParams, speed: f64) -> HalfCarSetup {
    HalfCarSetup {
        car: p,
        nominal: p,
        actuator: ActuatorModel::Ideal,
        path: CommandPath::IDEAL,
        sensors: Sensors::default(),
        speed,
        q_pitch_acceleration: 1.0,
        sample_time: 1e-3,
        samples: 2,
    }
}

fn index(name: &str) -> usize {
    SIGNALS.iter().position(|s| *s == name).unwrap()
}

#[test]
fn decoupled_axles_respond_as_their_corner_quarter_cars() {
    let base = HalfCarParams::DEFAULT;
    let p = HalfCarParams {
        pitch_inertia: base.sprung_mass * base.front_distance * base.rear_distance,
        front_tire_damping: 30.0,
        rear_tire_damping: 50.0,
        ..base
    };
    let l = p.front_distance + p.rear_distance;
    let corner = |front: bool| ridelab_model::QuarterCarParams {
        sprung_mass: p.sprung_mass
            * if front {
                p.rear_distance
            } else {
                p.front_distance
            }
            / l,
        unsprung_mass: if front {
            p.front_unsprung_mass
        } else {
            p.rear_unsprung_mass
        },
        suspension_stiffness: if front {
            p.front_suspension_stiffness
        } else {
            p.rear_suspension_stiffness
        },
        suspension_damping: if front {
            p.front_suspension_damping
        } else {
            p.rear_suspension_damping
        },
        tire_stiffness: if front {
            p.front_tire_stiffness
        } else {
            p.rear_tire_stiffness
        },
        tire_damping: if front {
            p.front_tire_damping
        } else {
            p.rear_tire_damping
        },
    };
    let plant = frequency::plant(&setup(p, 20.0)).unwrap();
    for f in grid(0.5, 20.0, 25) {
        let h = frequency::passive_response(&plant, 20.0, f).unwrap();
        for (front, travel, tire) in [
            (true, "travel_front", "tire_force_front"),
            (false, "travel_rear", "tire_force_rear"),
        ] {
            let q = quarter_response(
                &QuarterCarPlant::from(QuarterCar::new(corner(front)).unwrap()),
                f,
            );
            // the quarter car's [ys, ys_ddot, travel, tire force]
            for (name, want) in [(travel, q[2]), (tire, q[3])] {
                let got = h[index(name)].unwrap();
                let rel = (got - want).abs() / want;
                assert!(rel < 1e-10, "{name} at {f} Hz: {got} vs {want} ({rel:e})");
            }
        }
        assert!(h[index("u_front")].is_none() && h[index("u_rear")].is_none());
    }
}

#[test]
fn sampled_passive_gains_equal_the_exact_response() {
    let s = setup(HalfCarParams::DEFAULT, 20.0);
    let plant = frequency::plant(&s).unwrap();
    for f in grid(0.5, 20.0, 8) {
        let g = frequency::measure(
            &s,
            &Disturbance::None,
            &ControllerSpec::Passive(PassiveSpec),
            (0.005, f),
        )
        .unwrap();
        let h = frequency::passive_response(&plant, 20.0, f).unwrap();
        for (i, name) in SIGNALS.iter().enumerate() {
            match h[i] {
                Some(want) => {
                    let rel = (g[i] - want).abs() / want;
                    assert!(rel < 1e-2, "{name} at {f} Hz: {} vs {want} ({rel:e})", g[i]);
                }
                None => assert_eq!(g[i], 0.0, "{name}: the passive command is 0"),
            }
        }
    }
}

#[test]
fn the_wheelbase_filter_cancels_heave_and_pitch_where_the_axles_are_in_opposition_or_in_phase() {
    let base = HalfCarParams::DEFAULT;
    let p = HalfCarParams {
        front_distance: 1.4,
        rear_distance: 1.4,
        rear_suspension_stiffness: base.front_suspension_stiffness,
        rear_suspension_damping: base.front_suspension_damping,
        rear_unsprung_mass: base.front_unsprung_mass,
        rear_tire_stiffness: base.front_tire_stiffness,
        ..base
    };
    let speed = 20.0;
    let plant = frequency::plant(&setup(p, speed)).unwrap();
    let l = 2.8;
    // in opposition: no heave; in phase: no pitch — against the response a little away
    let opposite = speed / (2.0 * l);
    let in_phase = speed / l;
    let at = |f: f64, name: &str| {
        frequency::passive_response(&plant, speed, f).unwrap()[index(name)].unwrap()
    };
    assert!(at(opposite, "z_ddot") < 1e-9 * at(1.3 * opposite, "z_ddot"));
    assert!(at(in_phase, "theta_ddot") < 1e-9 * at(1.3 * in_phase, "theta_ddot"));
    // and the other motion is not cancelled there
    assert!(at(opposite, "theta_ddot") > 1e-3 * at(1.3 * opposite, "theta_ddot"));
}
