//! The fitness-only loop (`Simulator::fitness_lanes`) gives, lane by lane, bit for bit
//! the ψ1–ψ5 of the scalar recording loop, and the same divergence verdict — on every
//! path it takes: two AVX-512 vectors side by side (16 lanes), one (8), AVX2 (4), and
//! the portable scalar lanes (2, 1, 3); with the ideal and the first-order actuator, the
//! zero reference and a moving one, and every switching function. Its variant with the
//! indicators beyond ψ1–ψ5 (`Simulator::indicator_lanes`) gives every indicator of the
//! recording loop, bit for bit, on the same cases — and on realistic loops: sensors
//! (noise, quantisation, differenced velocities), the command path (saturation, rate
//! limit, delay) and the comfort filter's ISO 2631 indicators.

#[path = "common/quanser_rig.rs"]
mod rig;
use rig::quanser_rig;

use ridelab_control::lanes::{LqrLanes, PackedLanes, SkyhookLanes, SmcLanes, SuperTwistingLanes};
use ridelab_control::{
    Controller, Lqr, NominalModel, Reference, Skyhook, Smc, SuperTwisting, Switching,
};
use ridelab_model::road::Bump;
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{
    CommandPath, FitnessBuffers, IndicatorRecorder, LinearFilter, LoopConfig, SemiActive, Sensors,
    Simulator, Velocity,
};

fn sim(ts: f64, duration: f64, actuator: ActuatorModel) -> (QuarterCar, Simulator) {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let config = LoopConfig {
        actuator,
        ..LoopConfig::default()
    };
    let road = Road::Bump(Bump::paper());
    let s = Simulator::build(car, &road, &Disturbance::paper(), ts, duration, &config).unwrap();
    (car, s)
}

/// The fitness loop on `bank` against one scalar run per controller of `cs`.
fn check<B: PackedLanes<L>, C: Controller + Clone, const L: usize>(
    sim: &Simulator,
    car: &QuarterCar,
    bank: &B,
    cs: &[C; L],
    what: &str,
) {
    let mut buffers = FitnessBuffers::default();
    let fast = sim
        .fitness_lanes(bank, &mut buffers)
        .expect("the ideal loop");
    // twice with the same buffers: nothing of the first run leaks into the second
    assert_eq!(sim.fitness_lanes(bank, &mut buffers).unwrap(), fast);
    let full = sim
        .indicator_lanes(bank, &mut buffers)
        .expect("a loop the fitness loop covers");
    // again: the comfort accumulators start afresh
    let again = sim.indicator_lanes(bank, &mut buffers).unwrap();
    assert_eq!(
        format!("{again:?}"),
        format!("{full:?}"),
        "{what}: a second run"
    );
    for (l, c) in cs.iter().enumerate() {
        let mut one = IndicatorRecorder::new(car);
        if sim.has_comfort_filter() {
            one = one.with_comfort(sim.sample_time());
        }
        match sim.run(&mut c.clone(), &mut one) {
            Ok(()) => {
                let i = one.finish();
                let f = fast[l].unwrap_or_else(|| panic!("{what} lane {l}: diverged"));
                let got = [f.psi1, f.psi2, f.psi3 as f64, f.psi4, f.psi5];
                assert_eq!(got, i.objectives(), "{what} lane {l}");
                assert_eq!(f.indicators().ci, i.ci);
                // every field, bit for bit (the Debug form writes each f64 exactly and
                // the comfort NaNs alike)
                let all = full[l].unwrap_or_else(|| panic!("{what} lane {l}: diverged"));
                assert_eq!(format!("{all:?}"), format!("{i:?}"), "{what} lane {l}");
            }
            Err(_) => {
                assert!(fast[l].is_none(), "{what} lane {l}: should diverge");
                assert!(full[l].is_none(), "{what} lane {l}: should diverge");
            }
        }
    }
}

fn super_twisting<const L: usize>() -> [SuperTwisting; L] {
    let m = NominalModel::PAPER;
    std::array::from_fn(|l| {
        let l = l as f64;
        SuperTwisting::new(m, 4.0 + 1.5 * l, 0.25 * l, 3.0 * l).unwrap()
    })
}

#[test]
fn super_twisting_lanes_on_every_path() {
    for actuator in [
        ActuatorModel::Ideal,
        ActuatorModel::FirstOrder {
            time_constant: 0.004,
        },
    ] {
        let (car, s) = sim(1e-3, 2.0, actuator);
        let c16 = super_twisting::<16>();
        check(
            &s,
            &car,
            &SuperTwistingLanes::new(&c16).unwrap(),
            &c16,
            "16",
        );
        let c8 = super_twisting::<8>();
        check(&s, &car, &SuperTwistingLanes::new(&c8).unwrap(), &c8, "8");
        let c4 = super_twisting::<4>();
        check(&s, &car, &SuperTwistingLanes::new(&c4).unwrap(), &c4, "4");
        let c3 = super_twisting::<3>();
        check(&s, &car, &SuperTwistingLanes::new(&c3).unwrap(), &c3, "3");
        let c1 = super_twisting::<1>();
        check(&s, &car, &SuperTwistingLanes::new(&c1).unwrap(), &c1, "1");
    }
}

#[test]
fn a_nominal_model_other_than_the_plant_is_simulated_alike() {
    // the loop shares the law's suspension force with ÿs only when the nominal bs and ks
    // are the plant's: here one, then the other, then the mass alone differ (the mass
    // does not enter that force, so that last case shares it)
    let (car, s) = sim(1e-3, 2.0, ActuatorModel::Ideal);
    let p = NominalModel::PAPER;
    for (what, m) in [
        (
            "ks",
            NominalModel {
                suspension_stiffness: 990.0,
                ..p
            },
        ),
        (
            "bs",
            NominalModel {
                suspension_damping: 6.0,
                ..p
            },
        ),
        (
            "ms",
            NominalModel {
                sprung_mass: 2.6,
                ..p
            },
        ),
    ] {
        let cs: [SuperTwisting; 16] = std::array::from_fn(|l| {
            SuperTwisting::new(m, 4.0 + l as f64, 0.3 * l as f64, 2.0 * l as f64).unwrap()
        });
        check(&s, &car, &SuperTwistingLanes::new(&cs).unwrap(), &cs, what);
        let cs: [Smc; 8] = std::array::from_fn(|l| {
            Smc::new(m, 5.0 + l as f64, 0.1 * l as f64, Switching::Sign).unwrap()
        });
        check(&s, &car, &SmcLanes::new(&cs).unwrap(), &cs, what);
    }
}

#[test]
fn smc_lanes_with_every_switching_function() {
    let (car, s) = sim(1e-3, 2.0, ActuatorModel::Ideal);
    let m = NominalModel::PAPER;
    for switching in [
        Switching::Sign,
        Switching::Saturation {
            boundary_layer: 0.01,
        },
        Switching::Sigmoid {
            boundary_layer: 0.02,
        },
    ] {
        let cs: [Smc; 16] = std::array::from_fn(|l| {
            Smc::new(m, 5.0 + l as f64, 0.4 * l as f64, switching).unwrap()
        });
        check(&s, &car, &SmcLanes::new(&cs).unwrap(), &cs, "smc 16");
        let c2 = [cs[3], cs[9]];
        check(&s, &car, &SmcLanes::new(&c2).unwrap(), &c2, "smc 2");
    }
}

#[test]
fn a_moving_reference_is_tracked_alike() {
    let (car, base) = sim(1e-3, 1.0, ActuatorModel::Ideal);
    let reference: Vec<Reference> = (0..base.samples())
        .map(|k| {
            let w = 2.0 * std::f64::consts::PI * 1.5;
            let t = k as f64 * 1e-3;
            Reference {
                position: 0.004 * (w * t).sin(),
                velocity: 0.004 * w * (w * t).cos(),
                acceleration: -0.004 * w * w * (w * t).sin(),
            }
        })
        .collect();
    let s = base.with_reference(reference).unwrap();
    let cs = super_twisting::<16>();
    check(
        &s,
        &car,
        &SuperTwistingLanes::new(&cs).unwrap(),
        &cs,
        "tracking",
    );
}

#[test]
fn diverging_lanes_are_found_without_disturbing_the_others() {
    // Ts = 20 ms with α = 1000 1/s: the discrete equivalent control blows up
    let (car, s) = sim(2e-2, 10.0, ActuatorModel::Ideal);
    let m = NominalModel::PAPER;
    let cs: [Smc; 16] = std::array::from_fn(|l| {
        let alpha = if l % 3 == 1 { 1000.0 } else { 10.0 };
        Smc::new(m, alpha, 0.55, Switching::Sign).unwrap()
    });
    let mut buffers = FitnessBuffers::default();
    let fast = s
        .fitness_lanes(&SmcLanes::new(&cs).unwrap(), &mut buffers)
        .unwrap();
    assert_eq!(fast.iter().filter(|f| f.is_none()).count(), 5);
    check(&s, &car, &SmcLanes::new(&cs).unwrap(), &cs, "diverging");
}

#[test]
fn the_verdict_holds_at_every_stage_of_a_blow_up() {
    // the same unstable lanes stopped after 0.1 s … 10 s: their state grows about 8×
    // a step (Ts = 20 ms), leaves the range at 0.18 s and overflows after about 7 s, so
    // the runs end before, beyond the range with a finite state, and with ±∞ or NaN
    let m = NominalModel::PAPER;
    let cs: [Smc; 8] = std::array::from_fn(|l| {
        let alpha = if l % 2 == 1 { 1000.0 } else { 10.0 };
        Smc::new(m, alpha, 0.55, Switching::Sign).unwrap()
    });
    let mut diverged = vec![];
    for duration in [0.1, 0.2, 0.4, 1.0, 2.0, 6.0, 7.0, 8.0, 10.0] {
        let (car, s) = sim(2e-2, duration, ActuatorModel::Ideal);
        check(&s, &car, &SmcLanes::new(&cs).unwrap(), &cs, "blow-up");
        let fast = s
            .fitness_lanes(&SmcLanes::new(&cs).unwrap(), &mut FitnessBuffers::default())
            .unwrap();
        diverged.push(fast.iter().filter(|f| f.is_none()).count());
    }
    // the stages are all there: none diverged yet at first, all four at the end
    assert_eq!(diverged.first(), Some(&0), "{diverged:?}");
    assert_eq!(diverged.last(), Some(&4), "{diverged:?}");
}

#[test]
fn a_semi_active_damper_is_declined() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let bs = car.params().suspension_damping;
    let config = LoopConfig {
        damper: Some(SemiActive::new(0.5 * bs, 4.0 * bs, bs).unwrap()),
        ..LoopConfig::default()
    };
    let road = Road::Bump(Bump::paper());
    let s = Simulator::build(car, &road, &Disturbance::paper(), 1e-3, 1.0, &config).unwrap();
    let cs = super_twisting::<8>();
    let bank = SuperTwistingLanes::new(&cs).unwrap();
    assert!(s
        .fitness_lanes(&bank, &mut FitnessBuffers::default())
        .is_none());
    assert!(s
        .indicator_lanes(&bank, &mut FitnessBuffers::default())
        .is_none());
}

/// The realistic loops of the check below: the Quanser rig's (encoders of 0.94 mm,
/// differenced velocities, a 39 N actuator of 5 ms lag, one sample of delay, the comfort
/// filter), noisy measured sensors with a rate limit and a delay of three samples, a
/// saturation that binds most of the time, and the comfort filter alone.
fn realistic_loops() -> Vec<(&'static str, LoopConfig)> {
    let wk = Some(LinearFilter::iso2631_wk());
    vec![
        ("rig", quanser_rig(true)),
        (
            "noise, rate limit, delay 3",
            LoopConfig {
                path: CommandPath::new(f64::INFINITY, 2000.0, 3).unwrap(),
                sensors: Sensors::new(
                    [2e-4, 5e-3, 1e-4, 2e-3],
                    [1e-4, 0.0, 0.0, 1e-3],
                    Velocity::Measured,
                    7,
                )
                .unwrap(),
                comfort: wk,
                ..LoopConfig::default()
            },
        ),
        (
            "saturated",
            LoopConfig {
                path: CommandPath::new(2.0, f64::INFINITY, 0).unwrap(),
                ..LoopConfig::default()
            },
        ),
        (
            "comfort filter",
            LoopConfig {
                actuator: ActuatorModel::FirstOrder {
                    time_constant: 0.004,
                },
                comfort: wk,
                ..LoopConfig::default()
            },
        ),
    ]
}

#[test]
fn realistic_loops_are_the_recording_loops_bit_for_bit() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    for (what, config) in realistic_loops() {
        let s = Simulator::build(car, &road, &Disturbance::paper(), 1e-3, 2.0, &config).unwrap();
        let c16 = super_twisting::<16>();
        let b16 = SuperTwistingLanes::new(&c16).unwrap();
        check(&s, &car, &b16, &c16, what);
        let c4 = super_twisting::<4>();
        check(&s, &car, &SuperTwistingLanes::new(&c4).unwrap(), &c4, what);
        let c3 = super_twisting::<3>();
        check(&s, &car, &SuperTwistingLanes::new(&c3).unwrap(), &c3, what);
        let m = NominalModel::PAPER;
        let smc: [Smc; 8] = std::array::from_fn(|l| {
            Smc::new(m, 5.0 + l as f64, 0.4 * l as f64, Switching::Sign).unwrap()
        });
        check(&s, &car, &SmcLanes::new(&smc).unwrap(), &smc, what);
        let lqr: [Lqr<4>; 8] = std::array::from_fn(|l| {
            let l = l as f64;
            Lqr::new([40.0 + 10.0 * l, 30.0 + l, -20.0 * l, -2.0]).unwrap()
        });
        check(&s, &car, &LqrLanes::new(&lqr), &lqr, what);
        // the conditioned law (anti-windup) against the path's saturation, where it has one
        let limit = config.path.force_limit;
        if limit.is_finite() {
            let aw = c16.map(|c| c.with_anti_windup(limit).unwrap());
            let bank = SuperTwistingLanes::conditioned(&aw).unwrap();
            check(&s, &car, &bank, &aw, what);
        }
        // the comfort indicators are there, and only with the filter
        let got = s
            .indicator_lanes(&b16, &mut FitnessBuffers::default())
            .unwrap();
        let aw = got[0].expect("a stable lane").comfort.aw_rms;
        assert_eq!(aw.is_finite(), config.comfort.is_some(), "{what}: {aw}");
    }
}

#[test]
fn realistic_loops_that_diverge_are_found() {
    // Ts = 20 ms with α = 1000 1/s (as above) behind each realistic loop's parts
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    let m = NominalModel::PAPER;
    let cs: [Smc; 16] = std::array::from_fn(|l| {
        let alpha = if l % 3 == 1 { 1000.0 } else { 10.0 };
        Smc::new(m, alpha, 0.55, Switching::Sign).unwrap()
    });
    let mut diverged = 0;
    for (what, config) in realistic_loops() {
        for duration in [0.3, 10.0] {
            let s = Simulator::build(car, &road, &Disturbance::paper(), 2e-2, duration, &config)
                .unwrap();
            let bank = SmcLanes::new(&cs).unwrap();
            check(&s, &car, &bank, &cs, what);
            let f = s.fitness_lanes(&bank, &mut FitnessBuffers::default());
            diverged += f.unwrap().iter().filter(|f| f.is_none()).count();
        }
    }
    // some loops diverged (the check saw both verdicts)
    assert!(diverged > 0);
}

#[test]
fn skyhook_and_lqr_lanes() {
    let (car, s) = sim(1e-3, 2.0, ActuatorModel::Ideal);
    let sky: [Skyhook; 16] =
        std::array::from_fn(|l| Skyhook::new(10.0 * l as f64, 3.0 * (l % 5) as f64).unwrap());
    check(&s, &car, &SkyhookLanes::new(&sky), &sky, "skyhook 16");
    let sky4 = [sky[0], sky[3], sky[8], sky[15]];
    check(&s, &car, &SkyhookLanes::new(&sky4), &sky4, "skyhook 4");
    let lqr: [Lqr<4>; 8] = std::array::from_fn(|l| {
        let l = l as f64;
        Lqr::new([40.0 + 10.0 * l, 30.0 + l, -20.0 * l, -2.0]).unwrap()
    });
    check(&s, &car, &LqrLanes::new(&lqr), &lqr, "lqr 8");
}

/// Lanes on plants of their own (`Simulator::indicator_plants`, robustness's batches)
/// give each lane bit for bit the indicators of its plant run alone
/// (`indicator_lanes` with one lane): on the ideal loop (4 states) and every realistic
/// loop (5 states with the lag; the comfort filter's own Φ_zz, Φ_zx, Γ_z per plant),
/// with 16 lanes (two AVX-512 vectors, four AVX2), 8 and 3 (scalar lanes), each plant's
/// masses, stiffnesses and damping drawn apart, sharing one `ExcitationPlan`; and
/// simulators that differ in more than their plant are declined.
#[test]
fn lanes_on_plants_of_their_own_are_each_plant_alone() {
    let road = Road::Bump(Bump::paper());
    let dist = Disturbance::paper();
    let (ts, duration) = (1e-3, 2.0);
    let n = ridelab_sim::sample_count(duration, ts).unwrap();
    let plan = Simulator::plan(&road, &dist, ts, n).unwrap();
    let car = |l: usize| {
        let f = l as f64 / 16.0;
        let mut p = QuarterCarParams::PAPER;
        p.sprung_mass *= 0.8 + 0.4 * f;
        p.unsprung_mass *= 1.1 - 0.2 * f;
        p.suspension_stiffness *= 1.1 - 0.2 * f;
        p.suspension_damping *= 0.7 + 0.6 * f;
        p.tire_stiffness *= 0.9 + 0.2 * f;
        QuarterCar::new(p).unwrap()
    };
    fn run<const L: usize>(sims: &[Simulator], what: &str) {
        let laws = super_twisting::<L>();
        let refs: [&Simulator; L] = std::array::from_fn(|l| &sims[l]);
        let bank = SuperTwistingLanes::new(&laws).unwrap();
        let got = Simulator::indicator_plants(&refs, &bank, &mut FitnessBuffers::default())
            .expect("a loop the fitness-only loop covers");
        for l in 0..L {
            let one = SuperTwistingLanes::new(&[laws[l]]).unwrap();
            let [want] = sims[l]
                .indicator_lanes(&one, &mut FitnessBuffers::default())
                .unwrap();
            let want = want.expect("a stable plant");
            let got = got[l].expect("a stable plant");
            assert_eq!(
                format!("{got:?}"),
                format!("{want:?}"),
                "{what}, {L} lanes: lane {l}"
            );
        }
    }
    let mut loops = vec![("ideal", LoopConfig::default())];
    loops.extend(realistic_loops());
    for (what, config) in loops {
        let sims: Vec<Simulator> = (0..16)
            .map(|l| Simulator::with_plan(car(l), &plan, &config).unwrap())
            .collect();
        run::<16>(&sims, what);
        run::<8>(&sims[3..], what);
        run::<3>(&sims[5..], what);
    }
    // another road is declined
    let config = quanser_rig(true);
    let a = Simulator::with_plan(car(0), &plan, &config).unwrap();
    let other = Road::Bump(Bump::new(0.01, 0.5, 0.25).unwrap());
    let b = Simulator::build(car(1), &other, &dist, ts, duration, &config).unwrap();
    let bank = SuperTwistingLanes::new(&super_twisting::<2>()).unwrap();
    let got = Simulator::indicator_plants(&[&a, &b], &bank, &mut FitnessBuffers::default());
    assert!(got.is_none(), "two roads in one bank");
}
