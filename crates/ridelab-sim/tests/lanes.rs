//! Lockstep lanes, structure-of-arrays banks and the SIMD kernels give, lane by lane,
//! bit for bit what the scalar loop gives (the scalar loop itself is checked against an
//! independent implementation in `closed_loop_cases.rs` and closed forms in
//! `closed_form.rs`).

use ridelab_control::{NominalModel, Smc, SuperTwisting, Switching};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{Indicators, Simulator};

/// The paper car on the paper road with the paper disturbance.
fn paper_sim(ts: f64, duration: f64) -> (QuarterCar, Simulator) {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    (
        car,
        Simulator::new(car, &road, &Disturbance::paper(), ts, duration).unwrap(),
    )
}

#[test]
fn lanes_equal_separate_runs_bit_for_bit() {
    let (_, sim) = paper_sim(1e-3, 3.0);
    let m = NominalModel::PAPER;
    let cs = [
        SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap(),
        SuperTwisting::new(m, 10.0, 4.0, 30.0).unwrap(),
        SuperTwisting::new(m, 3.0, 0.1, 0.5).unwrap(),
    ];
    let mut lanes = cs;
    let mut traces: [ridelab_sim::Trace; 3] = Default::default();
    let r = sim.run_lanes(&mut lanes, &mut traces);
    assert!(r.iter().all(|r| r.is_ok()));
    for (c, lane) in cs.iter().zip(&traces) {
        let alone = sim.trace(&mut { *c }).unwrap();
        assert_eq!(&alone, lane);
    }
}

#[test]
fn a_diverging_lane_is_reported_and_does_not_disturb_the_others() {
    // Ts = 20 ms with α = 1000 1/s: the discrete equivalent control overshoots and blows up
    let (_, sim) = paper_sim(2e-2, 10.0);
    let m = NominalModel::PAPER;
    let good = Smc::new(m, 10.0, 0.55, Switching::Sign).unwrap();
    let bad = Smc::new(m, 1000.0, 0.55, Switching::Sign).unwrap();
    let mut lanes = [good, bad];
    let mut traces: [ridelab_sim::Trace; 2] = Default::default();
    let r = sim.run_lanes(&mut lanes, &mut traces);
    assert!(r[0].is_ok());
    let e = r[1].unwrap_err();
    assert!(e.sample > 0 && e.sample < sim.samples(), "{e:?}");
    assert_eq!(traces[0], sim.trace(&mut { good }).unwrap());
    assert!(sim.trace(&mut { bad }).is_err());
}

#[test]
fn structure_of_arrays_banks_give_the_scalar_indicators_bit_for_bit() {
    use ridelab_control::lanes::{SmcLanes, SuperTwistingLanes};
    use ridelab_sim::{IndicatorLanes, IndicatorRecorder};
    let (car, sim) = paper_sim(1e-3, 3.0);
    let m = NominalModel::PAPER;
    let st = [
        SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap(),
        SuperTwisting::new(m, 10.0, 4.0, 30.0).unwrap(),
        SuperTwisting::new(m, 3.0, 0.1, 0.5).unwrap(),
        SuperTwisting::new(m, 25.0, 9.0, 45.0).unwrap(),
    ];
    let mut bank = SuperTwistingLanes::new(&st).unwrap();
    let mut rec = IndicatorLanes::<4>::new(&car);
    assert!(sim.run_lanes(&mut bank, &mut rec).iter().all(|r| r.is_ok()));
    for (l, c) in st.iter().enumerate() {
        let mut one = IndicatorRecorder::new(&car);
        sim.run(&mut { *c }, &mut one).unwrap();
        assert_eq!(rec.lane(l), one.finish(), "lane {l}");
    }
    let sm: [Smc; 2] = [
        Smc::new(m, 10.0, 0.55, Switching::Sign).unwrap(),
        Smc::new(m, 7.0, 3.0, Switching::Sign).unwrap(),
    ];
    let mut bank = SmcLanes::new(&sm).unwrap();
    let mut rec = IndicatorLanes::<2>::new(&car);
    assert!(sim.run_lanes(&mut bank, &mut rec).iter().all(|r| r.is_ok()));
    for (l, c) in sm.iter().enumerate() {
        let tr = sim.trace(&mut { *c }).unwrap();
        assert_eq!(
            rec.lane(l),
            Indicators::from_trace(&tr, &car, None),
            "smc lane {l}"
        );
    }
}

#[test]
fn eight_lanes_give_the_scalar_indicators_bit_for_bit() {
    // 8 lanes take the AVX-512 path where the processor has it, else AVX2, else portable
    use ridelab_control::lanes::SuperTwistingLanes;
    use ridelab_sim::{IndicatorLanes, IndicatorRecorder};
    let (car, sim) = paper_sim(1e-3, 2.0);
    let m = NominalModel::PAPER;
    let st: [SuperTwisting; 8] = std::array::from_fn(|l| {
        SuperTwisting::new(m, 5.0 + l as f64, 0.3 * l as f64, 6.0 * l as f64).unwrap()
    });
    let mut bank = SuperTwistingLanes::new(&st).unwrap();
    let mut rec = IndicatorLanes::<8>::new(&car);
    assert!(sim.run_lanes(&mut bank, &mut rec).iter().all(|r| r.is_ok()));
    for (l, c) in st.iter().enumerate() {
        let mut one = IndicatorRecorder::new(&car);
        sim.run(&mut { *c }, &mut one).unwrap();
        assert_eq!(rec.lane(l), one.finish(), "lane {l}");
    }
}

/// The conditioned super-twisting law (anti-windup) runs in the packed kernels with the
/// scalar law's bits, saturated or not.
#[test]
fn eight_anti_windup_lanes_give_the_scalar_indicators_bit_for_bit() {
    use ridelab_control::lanes::SuperTwistingLanes;
    use ridelab_sim::{IndicatorLanes, IndicatorRecorder};
    let (car, sim) = paper_sim(1e-3, 2.0);
    let m = NominalModel::PAPER;
    let st: [SuperTwisting; 8] = std::array::from_fn(|l| {
        SuperTwisting::new(m, 5.0 + l as f64, 0.3 * l as f64, 6.0 * l as f64)
            .unwrap()
            .with_anti_windup(0.5)
            .unwrap()
    });
    let mut bank = SuperTwistingLanes::conditioned(&st).unwrap();
    let mut rec = IndicatorLanes::<8>::new(&car);
    assert!(sim.run_lanes(&mut bank, &mut rec).iter().all(|r| r.is_ok()));
    for (l, c) in st.iter().enumerate() {
        let mut one = IndicatorRecorder::new(&car);
        sim.run(&mut { *c }, &mut one).unwrap();
        assert_eq!(rec.lane(l), one.finish(), "lane {l}");
    }
    // the limit acts: the plain law gives other indicators where it saturates
    let plain = SuperTwisting::new(m, 12.0, 2.1, 42.0).unwrap();
    let (mut a, mut b) = (IndicatorRecorder::new(&car), IndicatorRecorder::new(&car));
    sim.run(&mut { plain }, &mut a).unwrap();
    sim.run(&mut plain.with_anti_windup(0.5).unwrap(), &mut b)
        .unwrap();
    assert_ne!(a.finish(), b.finish());
    // one law per bank type
    let mixed = [st[0], SuperTwisting::new(m, 5.0, 0.3, 6.0).unwrap()];
    assert!(SuperTwistingLanes::conditioned(&mixed).is_err());
    assert!(SuperTwistingLanes::new(&mixed).is_err());
    assert!(SuperTwistingLanes::<8>::new(&st).is_err());
}
