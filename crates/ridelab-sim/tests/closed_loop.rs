//! The closed loop against an independent implementation of SPEC §1–5.
//!
//! Everything here is written again from the SPEC, sharing no code with the crates
//! under test except the data types: the plant's equations of motion, the bump road,
//! the disturbance, the three control laws and the indicator formulas. The plant is
//! integrated with classical RK4 at `Ts/64` between samples (the command held), whose
//! global error (≈ (ω·h)⁴ with ω ≈ 60 rad/s, h = 1.6e-5 s) is ≈ 1e-14 relative — far
//! below the 1e-6 the SPEC asks of the simulator, so the two must agree to that and
//! produce the same switching sequence: `psi3` must match exactly.

use ridelab_control::{AnyController, NominalModel, Passive, Smc, SuperTwisting, Switching};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{Indicators, Simulator};

const MS: f64 = 2.45;
const MUS: f64 = 1.0;
const KS: f64 = 900.0;
const BS: f64 = 7.5;
const KT: f64 = 2500.0;
const BT: f64 = 5.0;

#[derive(Clone, Copy)]
enum Law {
    Passive,
    Smc { k: f64, layer: Option<f64> },
    Sta { k1: f64, k2: f64 },
}

fn road(t: f64) -> (f64, f64) {
    // default bump: h = 0.02, t0 = 1, L = 0.25
    let (h, t0, l) = (0.02, 1.0, 0.25);
    if (t0..t0 + l).contains(&t) {
        let w = 2.0 * std::f64::consts::PI / l;
        (
            h / 2.0 * (1.0 - (w * (t - t0)).cos()),
            h / 2.0 * w * (w * (t - t0)).sin(),
        )
    } else {
        (0.0, 0.0)
    }
}

fn dist(t: f64) -> f64 {
    (2.0 * std::f64::consts::PI * t).sin()
}

fn deriv(x: [f64; 4], u: f64, t: f64) -> [f64; 4] {
    let (y0, y0d) = road(t);
    let f = u + dist(t);
    let susp = BS * (x[1] - x[3]) + KS * (x[0] - x[2]);
    [
        x[1],
        (-susp + f) / MS,
        x[3],
        (susp - BT * (x[3] - y0d) - KT * (x[2] - y0) - f) / MUS,
    ]
}

fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

struct Reference {
    ys: Vec<f64>,
    yus: Vec<f64>,
    y0: Vec<f64>,
    u: Vec<f64>,
    acc: Vec<f64>,
    udot: Vec<f64>,
}

fn reference(law: Law, alpha: f64, ts: f64, n: usize) -> Reference {
    let sub = 64;
    let h = ts / sub as f64;
    let mut x = [0.0; 4];
    let mut v = 0.0;
    let mut r = Reference {
        ys: vec![],
        yus: vec![],
        y0: vec![],
        u: vec![],
        acc: vec![],
        udot: vec![],
    };
    for k in 0..n {
        let t = k as f64 * ts;
        let sigma = -alpha * x[0] - x[1];
        let f = -(BS * (x[1] - x[3]) + KS * (x[0] - x[2])) / MS;
        let phi = -alpha * x[1] - f;
        let u = match law {
            Law::Passive => 0.0,
            Law::Smc { k, layer } => {
                let s = match layer {
                    None => sgn(sigma),
                    Some(e) => (sigma / e).clamp(-1.0, 1.0),
                };
                MS * phi + MS * k * s
            }
            Law::Sta { k1, k2 } => {
                let u = MS * phi + MS * k1 * sigma.abs().sqrt() * sgn(sigma) - MS * v;
                v -= k2 * sgn(sigma) * ts;
                u
            }
        };
        r.ys.push(x[0]);
        r.yus.push(x[2]);
        r.y0.push(road(t).0);
        r.acc
            .push((-BS * (x[1] - x[3]) - KS * (x[0] - x[2]) + u + dist(t)) / MS);
        r.udot
            .push(if k == 0 { 0.0 } else { (u - r.u[k - 1]) / ts });
        r.u.push(u);
        for j in 0..sub {
            let s = t + j as f64 * h;
            let k1 = deriv(x, u, s);
            let a = |c: f64, k: &[f64; 4]| std::array::from_fn::<f64, 4, _>(|i| x[i] + c * k[i]);
            let k2 = deriv(a(h / 2.0, &k1), u, s + h / 2.0);
            let k3 = deriv(a(h / 2.0, &k2), u, s + h / 2.0);
            let k4 = deriv(a(h, &k3), u, s + h);
            for i in 0..4 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    r
}

/// The paper car on the paper road with the paper disturbance.
fn paper_sim(ts: f64, duration: f64) -> (QuarterCar, Simulator) {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let road = Road::Bump(Bump::paper());
    (
        car,
        Simulator::new(car, &road, &Disturbance::paper(), ts, duration).unwrap(),
    )
}

fn rms(z: &[f64]) -> f64 {
    (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt()
}

fn dev(z: &[f64]) -> f64 {
    let m = z.iter().map(|v| v.abs()).sum::<f64>() / z.len() as f64;
    z.iter().map(|v| (v - m).abs()).sum::<f64>() / z.len() as f64
}

fn compare(law: Law, c: AnyController, tol: f64) {
    let (ts, dur, alpha) = (1e-3, 10.0, 10.0);
    let (car, sim) = paper_sim(ts, dur);
    let tr = sim.trace(&mut { c }).unwrap();
    let got = Indicators::from_trace(&tr, &car);
    let r = reference(law, alpha, ts, sim.samples());
    let tire: Vec<f64> = r.yus.iter().zip(&r.y0).map(|(a, b)| KT * (a - b)).collect();
    let psi3 = r.acc.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as u64;
    let want = [
        ("rci", got.rci, rms(&r.acc)),
        ("rhi", got.rhi, rms(&tire)),
        ("cei", got.cei, rms(&r.u)),
        ("ci", got.ci, rms(&r.udot)),
        ("psi1", got.psi1, r.ys.iter().map(|v| v.abs()).sum()),
        ("psi4", got.psi4, dev(&r.u)),
        ("psi5", got.psi5, dev(&r.acc)),
    ];
    for (name, g, w) in want {
        let rel = if w == 0.0 {
            g.abs()
        } else {
            (g - w).abs() / w.abs()
        };
        println!("{name}: {g:.15e} vs {w:.15e} (rel {rel:.1e})");
        assert!(rel <= tol, "{name}: {g} vs {w}, relative {rel:e} > {tol:e}");
    }
    assert_eq!(got.psi3, psi3, "psi3");
}

#[test]
fn passive_matches_independent_rk4() {
    compare(Law::Passive, AnyController::Passive(Passive), 1e-9);
}

#[test]
fn smc_matches_independent_rk4() {
    let m = NominalModel::PAPER;
    let c = Smc::new(m, 10.0, 0.55, Switching::Sign).unwrap();
    compare(
        Law::Smc {
            k: 0.55,
            layer: None,
        },
        AnyController::Smc(c),
        1e-8,
    );
}

#[test]
fn smc_with_boundary_layer_matches_independent_rk4() {
    let m = NominalModel::PAPER;
    let c = Smc::new(
        m,
        10.0,
        2.0,
        Switching::Saturation {
            boundary_layer: 0.01,
        },
    )
    .unwrap();
    compare(
        Law::Smc {
            k: 2.0,
            layer: Some(0.01),
        },
        AnyController::Smc(c),
        1e-8,
    );
}

#[test]
fn super_twisting_matches_independent_rk4() {
    let m = NominalModel::PAPER;
    let c = SuperTwisting::new(m, 10.0, 1.43, 9.69).unwrap();
    compare(
        Law::Sta { k1: 1.43, k2: 9.69 },
        AnyController::SuperTwisting(c),
        1e-8,
    );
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
            Indicators::from_trace(&tr, &car),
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
