//! The half car against truth (docs/model.md §14).
//!
//! **Decoupling.** With `pitch_inertia = ms·a·b` the body's mass matrix in corner
//! coordinates is diagonal, so the half car is exactly two quarter cars — front with the
//! sprung mass `ms·b/(a+b)` on the road `y0`, rear with `ms·a/(a+b)` on `y0(t − τ)` — each
//! with its own axle's spring, damper, wheel and tire and the disturbance on its axle. The
//! half car's loop (`ridelab_sim::mimo`, 8 or 10 states, two commands) and the quarter
//! car's lane kernel (4 or 5 states) are independent implementations of the same exact
//! discretisation, so their corner trajectories must agree to rounding. Observed: at most
//! a few 1e-13 of each signal's largest magnitude; the tests fail at 1e-10 (the switching
//! laws carry a rounding difference across sign changes of σ, which the continuous-valued
//! ones do not).

use ridelab_control::{AnyController, NominalModel, Passive, Skyhook, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{
    ActuatorModel, Delayed, Disturbance, HalfCarParams, QuarterCar, QuarterCarParams, Road,
};
use ridelab_sim::{CommandPath, LoopConfig, Sensors, Simulator, Trace};
use ridelab_study::half_car::{self, HalfCarSetup};
use ridelab_study::scenario::{ControllerSpec, HosmcSpec, LqrSpec, PassiveSpec, SkyhookSpec};

const TS: f64 = 1e-3;
const N: usize = 3001;

fn decoupled() -> HalfCarParams {
    let p = HalfCarParams::DEFAULT;
    HalfCarParams {
        pitch_inertia: p.sprung_mass * p.front_distance * p.rear_distance,
        front_tire_damping: 30.0,
        rear_tire_damping: 50.0,
        ..p
    }
}

fn setup(p: HalfCarParams, actuator: ActuatorModel) -> HalfCarSetup {
    HalfCarSetup {
        car: p,
        nominal: p,
        actuator,
        path: CommandPath::IDEAL,
        sensors: Sensors::default(),
        speed: 20.0,
        q_pitch_acceleration: 1.0,
        sample_time: TS,
        samples: N,
    }
}

/// The two corners as quarter cars.
fn corners(p: &HalfCarParams) -> [QuarterCarParams; 2] {
    let l = p.front_distance + p.rear_distance;
    [
        QuarterCarParams {
            sprung_mass: p.sprung_mass * p.rear_distance / l,
            unsprung_mass: p.front_unsprung_mass,
            suspension_stiffness: p.front_suspension_stiffness,
            suspension_damping: p.front_suspension_damping,
            tire_stiffness: p.front_tire_stiffness,
            tire_damping: p.front_tire_damping,
        },
        QuarterCarParams {
            sprung_mass: p.sprung_mass * p.front_distance / l,
            unsprung_mass: p.rear_unsprung_mass,
            suspension_stiffness: p.rear_suspension_stiffness,
            suspension_damping: p.rear_suspension_damping,
            tire_stiffness: p.rear_tire_stiffness,
            tire_damping: p.rear_tire_damping,
        },
    ]
}

fn quarter(
    q: QuarterCarParams,
    road: &dyn ridelab_model::Signal,
    d: &Disturbance,
    actuator: ActuatorModel,
    controller: AnyController,
) -> Trace {
    let config = LoopConfig {
        actuator,
        ..LoopConfig::default()
    };
    let sim =
        Simulator::with_signals(QuarterCar::new(q).unwrap(), road, d, TS, N, &config).unwrap();
    sim.trace(&mut { controller }).unwrap()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn check(spec: ControllerSpec, controllers: [AnyController; 2], actuator: ActuatorModel, tol: f64) {
    let p = decoupled();
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::paper();
    let s = setup(p, actuator);
    let run = half_car::run(&s, &road, &d, &spec, false).unwrap();
    let tau = (p.front_distance + p.rear_distance) / s.speed;
    let rear_road = Delayed::new(&road, tau).unwrap();
    let q = corners(&p);
    let front = quarter(q[0], &road, &d, actuator, controllers[0]);
    let rear = quarter(q[1], &rear_road, &d, actuator, controllers[1]);
    let tr = &run.trace;
    let (a, b) = (p.front_distance, p.rear_distance);
    let zbf: Vec<f64> = (0..N).map(|k| tr.x[0][k] + a * tr.x[2][k]).collect();
    let zbr: Vec<f64> = (0..N).map(|k| tr.x[0][k] - b * tr.x[2][k]).collect();
    let cases: [(&str, &[f64], &[f64]); 8] = [
        ("zbf", &zbf, &front.ys),
        ("zf", &tr.x[4], &front.yus),
        ("zf_dot", &tr.x[5], &front.yus_dot),
        ("u_front", &tr.u[0], &front.u),
        ("zbr", &zbr, &rear.ys),
        ("zr", &tr.x[6], &rear.yus),
        ("zr_dot", &tr.x[7], &rear.yus_dot),
        ("u_rear", &tr.u[1], &rear.u),
    ];
    for (name, got, want) in cases {
        let e = max_rel(got, want);
        assert!(
            e <= tol,
            "{spec:?} {actuator:?}: {name} differs by {e:e} of its largest value"
        );
        if std::env::var_os("RIDELAB_PRINT").is_some() {
            eprintln!("{spec:?} {actuator:?}: {name} {e:e}");
        }
    }
    // the rear road is the front one a wheelbase later
    assert_eq!(tr.w[1][140 + 1000], tr.w[0][1000]);
}

fn nominal(q: &QuarterCarParams) -> NominalModel {
    NominalModel {
        sprung_mass: q.sprung_mass,
        suspension_stiffness: q.suspension_stiffness,
        suspension_damping: q.suspension_damping,
    }
}

#[test]
fn decoupled_half_car_is_two_quarter_cars_passive_and_skyhook() {
    for act in [
        ActuatorModel::Ideal,
        ActuatorModel::FirstOrder {
            time_constant: 0.01,
        },
    ] {
        check(
            ControllerSpec::Passive(PassiveSpec),
            [AnyController::Passive(Passive); 2],
            act,
            1e-10,
        );
        let sky = Skyhook::new(2000.0, 300.0).unwrap();
        check(
            ControllerSpec::Skyhook(SkyhookSpec {
                c_sky: 2000.0,
                c_ground: 300.0,
                replace_passive: false,
            }),
            [AnyController::Skyhook(sky); 2],
            act,
            1e-10,
        );
    }
}

#[test]
fn decoupled_half_car_is_two_quarter_cars_super_twisting() {
    let q = corners(&decoupled());
    let (alpha, k1, k2) = (10.0, 1.43, 9.69);
    let laws = q.map(|c| {
        AnyController::SuperTwisting(SuperTwisting::new(nominal(&c), alpha, k1, k2).unwrap())
    });
    check(
        ControllerSpec::Hosmc(HosmcSpec {
            alpha,
            k1,
            k2,
            ..HosmcSpec::default()
        }),
        laws,
        ActuatorModel::Ideal,
        1e-10,
    );
}

#[test]
fn indicators_follow_their_definitions() {
    let p = HalfCarParams::DEFAULT;
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::paper();
    let run = half_car::run(
        &setup(p, ActuatorModel::Ideal),
        &road,
        &d,
        &ControllerSpec::Passive(PassiveSpec),
        true,
    )
    .unwrap();
    let tr = &run.trace;
    let i = run.indicators;
    let n = N as f64;
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    // z̈ and θ̈ from the corner forces, written out (§14)
    let (a, b) = (p.front_distance, p.rear_distance);
    let mut acc = vec![0.0; N];
    let mut pitch = vec![0.0; N];
    for k in 0..N {
        let x = |j: usize| tr.x[j][k];
        let f = |zb: f64, zbd: f64, zw: f64, zwd: f64, ks: f64, bs: f64, u: f64| {
            -ks * (zb - zw) - bs * (zbd - zwd) + u + tr.w[2][k]
        };
        let ff = f(
            x(0) + a * x(2),
            x(1) + a * x(3),
            x(4),
            x(5),
            p.front_suspension_stiffness,
            p.front_suspension_damping,
            tr.u[0][k],
        );
        let fr = f(
            x(0) - b * x(2),
            x(1) - b * x(3),
            x(6),
            x(7),
            p.rear_suspension_stiffness,
            p.rear_suspension_damping,
            tr.u[1][k],
        );
        acc[k] = (ff + fr) / p.sprung_mass;
        pitch[k] = (a * ff - b * fr) / p.pitch_inertia;
    }
    assert!((i.rci - rms(&acc)).abs() <= 1e-12 * i.rci);
    assert!((i.pitch_rci - rms(&pitch)).abs() <= 1e-12 * i.pitch_rci);
    let tire_f: Vec<f64> = (0..N)
        .map(|k| p.front_tire_stiffness * (tr.x[4][k] - tr.w[0][k]))
        .collect();
    let tire_r: Vec<f64> = (0..N)
        .map(|k| p.rear_tire_stiffness * (tr.x[6][k] - tr.w[1][k]))
        .collect();
    assert!((i.rhi_front - rms(&tire_f)).abs() <= 1e-12 * i.rhi_front);
    assert!((i.rhi_rear - rms(&tire_r)).abs() <= 1e-12 * i.rhi_rear);
    assert!(
        (i.rhi - ((i.rhi_front.powi(2) + i.rhi_rear.powi(2)) / 2.0).sqrt()).abs() <= 1e-15 * i.rhi
    );
    // passive: no command
    assert_eq!((i.cei, i.ci, i.psi2, i.psi4), (0.0, 0.0, 0.0, 0.0));
    let psi1: f64 = tr.x[0].iter().map(|z| z.abs()).sum();
    assert_eq!(i.psi1, psi1);
    let crossings = acc.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as u64;
    assert!(
        (i.psi3 as i64 - crossings as i64).abs() <= 1,
        "{} vs {crossings}",
        i.psi3
    );
    assert!(i.aw_rms > 0.0 && i.aw_rms < i.rci);
    let travel_f = (0..N)
        .map(|k| (tr.x[0][k] + a * tr.x[2][k] - tr.x[4][k]).abs())
        .fold(0.0f64, f64::max);
    assert!((i.max_suspension_travel_front - travel_f).abs() <= 1e-15);
    assert_eq!(
        i.max_suspension_travel,
        i.max_suspension_travel_front
            .max(i.max_suspension_travel_rear)
    );
}

#[test]
fn lqr_runs_on_the_whole_car_and_beats_passive_on_comfort() {
    let p = HalfCarParams::DEFAULT;
    let road = Road::Bump(Bump::paper());
    let d = Disturbance::None;
    let s = setup(p, ActuatorModel::Ideal);
    let lqr = ControllerSpec::Lqr(LqrSpec {
        q_acceleration: 1.0,
        q_travel: 1e4,
        q_tire: 2.5e4,
        q_velocity: 0.0,
        r: 1e-6,
    });
    let run = half_car::run(&s, &road, &d, &lqr, false).unwrap();
    let passive =
        half_car::run(&s, &road, &d, &ControllerSpec::Passive(PassiveSpec), false).unwrap();
    let k = run.lqr_gain.expect("the gain is reported");
    // c = −K·x at every sample (the state recovered exactly from ideal corners)
    for j in [0, 1500, 2999] {
        for (m, row) in k.iter().enumerate() {
            let c: f64 = -row
                .iter()
                .enumerate()
                .map(|(i, g)| g * run.trace.x[i][j])
                .sum::<f64>();
            let scale = row
                .iter()
                .enumerate()
                .map(|(i, g)| (g * run.trace.x[i][j]).abs())
                .sum::<f64>();
            assert!((run.trace.u[m][j] - c).abs() <= 1e-12 * scale.max(1e-30));
        }
    }
    assert!(run.indicators.rci < passive.indicators.rci);
}

/// The run warnings of a half car (docs/model.md §14): a wheel leaves the road exactly
/// when its axle's dynamic tire force exceeds the axle's static load, and a force limit
/// that holds the commands most of the time is named.
#[test]
fn half_car_run_warnings_follow_their_definitions() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/half-car.toml");
    let codes = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s =
            ridelab_study::Scenario::load_with(Some(std::path::Path::new(file)), &sets).unwrap();
        let run = half_car::simulate(&s).unwrap();
        let w = ridelab_study::warnings::half_car_run(&s, &run);
        // the definition, computed here from the trace and the model
        let h = s.half_car().unwrap();
        let corners = ridelab_model::HalfCar::new(h.car)
            .unwrap()
            .corner_quarter_cars();
        let lifts: Vec<bool> = ["tire_force_front", "tire_force_rear"]
            .iter()
            .zip(corners)
            .map(|(name, p)| {
                let r = half_car::OUTPUTS.iter().position(|o| o == name).unwrap();
                let load = (p.sprung_mass + p.unsprung_mass) * ridelab_model::GRAVITY;
                run.trace.y[r].iter().any(|f| f.abs() > load)
            })
            .collect();
        let lifted: Vec<bool> = [" front ", " rear "]
            .iter()
            .map(|axle| {
                w.iter().any(|x| {
                    x.code == "wheel_leaves_road"
                        && x.message.contains(&format!("tire force{axle}"))
                })
            })
            .collect();
        assert_eq!(lifted, lifts, "{sets:?}");
        let mut codes: Vec<&str> = w.iter().map(|x| x.code).collect();
        codes.dedup();
        (codes, lifts)
    };
    // the shipped car on a 2 cm bump: nothing to say
    let (c, lifts) = codes(&[]);
    assert!(c.is_empty(), "{c:?}");
    assert_eq!(lifts, [false, false]);
    // a 20 cm bump at 20 m/s lifts both wheels
    let (c, lifts) = codes(&["road.height=0.2"]);
    assert_eq!(lifts, [true, true]);
    assert!(c.contains(&"wheel_leaves_road"), "{c:?}");
    // a stiff sky-hook behind a 1 mN force limit: its commands exceed the limit on most
    // samples (the body moves from the disturbance's first sample)
    let (c, _) = codes(&["actuator.force_limit=1e-3", "controller.c_sky=1e5"]);
    assert!(c.contains(&"force_saturated"), "{c:?}");
}
