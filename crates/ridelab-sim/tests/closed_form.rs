//! The passive quarter car against closed-form solutions (docs/model.md §3 accuracy).
//!
//! The reference is computed independently of the simulator: on each smooth piece of
//! the input, `x(t) = x_p(t) + e^{A(t−t_b)}·(x(t_b) − x_p(t_b))`, where the particular
//! solution `x_p` is a phasor `Re((iωI − A)⁻¹·U·e^{iωt})` for every sinusoid and a
//! polynomial `P0 + P1·t` for the constant/linear part, and `e^{At}` is nalgebra's Padé
//! exponential evaluated at each time directly (no stepping). The criterion of docs/model.md §3 is
//! `max_k |x_i(t_k) − x_i^exact(t_k)| ≤ 1e-6·max_k |x_i^exact|`; we require 3e-12, about
//! 10× the largest error observed (3.1e-13).

use nalgebra::{Complex, Matrix4, Vector4};
use ridelab_control::Passive;
use ridelab_model::road::{Bump, Table};
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::Simulator;

type C = Complex<f64>;

struct Plant {
    a: Matrix4<f64>,
    b: Vector4<f64>,
    ey: Vector4<f64>,
    ev: Vector4<f64>,
}

fn plant(p: &QuarterCarParams) -> Plant {
    let (ms, mus, ks, bs, kt, bt) = (
        p.sprung_mass,
        p.unsprung_mass,
        p.suspension_stiffness,
        p.suspension_damping,
        p.tire_stiffness,
        p.tire_damping,
    );
    // Written out from the equations of motion of docs/model.md §1, not taken from the crate.
    Plant {
        a: Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0,
            -ks / ms,
            -bs / ms,
            ks / ms,
            bs / ms,
            0.0,
            0.0,
            0.0,
            1.0,
            ks / mus,
            bs / mus,
            -(ks + kt) / mus,
            -(bs + bt) / mus,
        ),
        b: Vector4::new(0.0, 1.0 / ms, 0.0, -1.0 / mus),
        ey: Vector4::new(0.0, 0.0, 0.0, kt / mus),
        ev: Vector4::new(0.0, 0.0, 0.0, bt / mus),
    }
}

/// `Re((iωI − A)⁻¹·U·e^{iω(t − t_ref)})`.
#[derive(Clone)]
struct Phasor {
    z: nalgebra::Vector4<C>,
    omega: f64,
    t_ref: f64,
}

impl Phasor {
    fn new(pl: &Plant, u: nalgebra::Vector4<C>, omega: f64, t_ref: f64) -> Self {
        let m: Matrix4<C> = Matrix4::identity() * C::new(0.0, omega) - pl.a.map(|v| C::new(v, 0.0));
        let z = m.lu().solve(&u).expect("iω is not an eigenvalue");
        Self { z, omega, t_ref }
    }
    fn at(&self, t: f64) -> Vector4<f64> {
        let e = C::from_polar(1.0, self.omega * (t - self.t_ref));
        (self.z * e).map(|c| c.re)
    }
}

/// Particular solution on one piece: phasors + polynomial `p0 + p1·t`.
#[derive(Clone, Default)]
struct Particular {
    phasors: Vec<Phasor>,
    p0: Vector4<f64>,
    p1: Vector4<f64>,
}

impl Particular {
    fn at(&self, t: f64) -> Vector4<f64> {
        self.phasors.iter().map(|p| p.at(t)).sum::<Vector4<f64>>() + self.p0 + self.p1 * t
    }
}

/// Polynomial particular solution for the input `f(t) = c0 + c1·t` (4-vectors):
/// `A·p1 + c1 = 0`, `p1 = A·p0 + c0`.
fn polynomial(pl: &Plant, c0: Vector4<f64>, c1: Vector4<f64>) -> (Vector4<f64>, Vector4<f64>) {
    let inv = pl.a.try_inverse().expect("A is invertible");
    let p1 = -inv * c1;
    let p0 = inv * (p1 - c0);
    (p0, p1)
}

/// Disturbance `D sin(ωt)`: U = −i·D·b.
fn disturbance_phasor(pl: &Plant, amp: f64, freq: f64) -> Phasor {
    let w = 2.0 * std::f64::consts::PI * freq;
    Phasor::new(pl, pl.b.map(|v| C::new(0.0, -amp * v)), w, 0.0)
}

/// Exact states at `t_k` for consecutive pieces `[t_b, t_{b+1})` with particular solutions.
fn exact(
    pl: &Plant,
    pieces: &[(f64, Particular)],
    x0: Vector4<f64>,
    ts: f64,
    n: usize,
) -> Vec<Vector4<f64>> {
    // state at each piece start
    let mut starts = vec![x0];
    for w in pieces.windows(2) {
        let (tb, ref p) = w[0];
        let te = w[1].0;
        let xb = starts.last().unwrap();
        let x = p.at(te) + (pl.a * (te - tb)).exp() * (xb - p.at(tb));
        starts.push(x);
    }
    (0..n)
        .map(|k| {
            let t = k as f64 * ts;
            let j = pieces.iter().rposition(|(tb, _)| *tb <= t).unwrap();
            let (tb, ref p) = pieces[j];
            p.at(t) + (pl.a * (t - tb)).exp() * (starts[j] - p.at(tb))
        })
        .collect()
}

fn max_relative_error(sim: &Simulator, reference: &[Vector4<f64>]) -> [f64; 4] {
    let tr = sim.trace(&mut Passive).unwrap();
    let cols = [&tr.ys, &tr.ys_dot, &tr.yus, &tr.yus_dot];
    let mut out = [0.0; 4];
    for i in 0..4 {
        let scale = reference.iter().fold(0.0f64, |m, x| m.max(x[i].abs()));
        let err = reference
            .iter()
            .zip(cols[i])
            .fold(0.0f64, |m, (x, s)| m.max((x[i] - s).abs()));
        out[i] = err / scale;
    }
    out
}

/// Observed ≤ 3.1e-13 in every case (release, x86-64); the bound is 10× that, so that
/// a loss of digits fails (docs/model.md §3 asks for 1e-6 and aims at 1e-8).
fn check(errors: [f64; 4], what: &str) {
    println!("{what}: max relative state errors {errors:?}");
    for (i, e) in errors.iter().enumerate() {
        assert!(
            *e <= 3e-12,
            "{what}: state {i} relative error {e:e} > 3e-12"
        );
    }
}

fn bump_pieces(pl: &Plant, h: f64, t0: f64, len: f64, d: (f64, f64)) -> Vec<(f64, Particular)> {
    let dist = disturbance_phasor(pl, d.0, d.1);
    let none = Particular {
        phasors: vec![dist.clone()],
        ..Default::default()
    };
    // y0 = h/2 − h/2 cos(ω(t − t0)), ẏ0 = h/2·ω·sin(ω(t − t0))
    let w = 2.0 * std::f64::consts::PI / len;
    let (p0, p1) = polynomial(pl, pl.ey * (h / 2.0), Vector4::zeros());
    // −h/2 cos(ωτ) → U = −h/2·e_y ; h/2·ω·sin(ωτ) = Re(−i·h/2·ω·e^{iωτ}) → U = −i·h/2·ω·e_v
    let u = pl.ey.map(|v| C::new(-h / 2.0 * v, 0.0)) + pl.ev.map(|v| C::new(0.0, -h / 2.0 * w * v));
    let on = Particular {
        phasors: vec![dist, Phasor::new(pl, u, w, t0)],
        p0,
        p1,
    };
    vec![(0.0, none.clone()), (t0, on), (t0 + len, none)]
}

#[test]
fn passive_on_the_paper_bump() {
    let p = QuarterCarParams::PAPER;
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (ts, dur) = (1e-3, 10.0);
    let sim = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        ts,
        dur,
    )
    .unwrap();
    let reference = exact(
        &pl,
        &bump_pieces(&pl, 0.02, 1.0, 0.25, (1.0, 1.0)),
        Vector4::zeros(),
        ts,
        sim.samples(),
    );
    check(max_relative_error(&sim, &reference), "paper bump");
}

#[test]
fn passive_on_a_bump_between_samples_with_coarse_sampling() {
    // Bump ends fall strictly inside sample intervals: the simulator must split them.
    let p = QuarterCarParams {
        sprung_mass: 300.0,
        unsprung_mass: 40.0,
        suspension_stiffness: 20e3,
        suspension_damping: 1.5e3,
        tire_stiffness: 180e3,
        tire_damping: 100.0,
    };
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (ts, dur) = (5e-3, 4.0);
    let (h, t0, len) = (0.05, 0.50237, 0.1313);
    let road = Road::Bump(Bump::new(h, t0, len).unwrap());
    let dist = Disturbance::sine(80.0, 2.7).unwrap();
    let sim = Simulator::new(car, &road, &dist, ts, dur).unwrap();
    let reference = exact(
        &pl,
        &bump_pieces(&pl, h, t0, len, (80.0, 2.7)),
        Vector4::zeros(),
        ts,
        sim.samples(),
    );
    check(max_relative_error(&sim, &reference), "bump between samples");
}

#[test]
fn passive_on_a_sine_road() {
    let p = QuarterCarParams::PAPER;
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (a, f) = (0.01, 3.0);
    let (ts, dur) = (2e-3, 6.0);
    let sim = Simulator::new(
        car,
        &Road::sine(a, f).unwrap(),
        &Disturbance::sine(0.5, 1.3).unwrap(),
        ts,
        dur,
    )
    .unwrap();
    // y0 = a sin ωt = Re(−i a e^{iωt}); ẏ0 = aω cos ωt = Re(aω e^{iωt})
    let w = 2.0 * std::f64::consts::PI * f;
    let u = pl.ey.map(|v| C::new(0.0, -a * v)) + pl.ev.map(|v| C::new(a * w * v, 0.0));
    let part = Particular {
        phasors: vec![
            Phasor::new(&pl, u, w, 0.0),
            disturbance_phasor(&pl, 0.5, 1.3),
        ],
        ..Default::default()
    };
    let reference = exact(&pl, &[(0.0, part)], Vector4::zeros(), ts, sim.samples());
    check(max_relative_error(&sim, &reference), "sine road");
}

#[test]
fn passive_on_a_table_road_with_knots_between_samples() {
    let p = QuarterCarParams::PAPER;
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (ts, dur) = (1e-3, 3.0);
    let knots = [
        (0.2003, 0.0),
        (0.45071, 0.03),
        (0.7, 0.03),
        (0.90009, -0.01),
    ];
    let table = Table::new(
        knots.iter().map(|k| k.0).collect(),
        knots.iter().map(|k| k.1).collect(),
    )
    .unwrap();
    let sim = Simulator::new(car, &Road::Table(table), &Disturbance::None, ts, dur).unwrap();
    let mut pieces = vec![(0.0, Particular::default())];
    for w in knots.windows(2) {
        let ((ta, ya), (tb, yb)) = (w[0], w[1]);
        let c1 = (yb - ya) / (tb - ta);
        // y0 = ya + c1(t − ta), ẏ0 = c1 → f = e_y(ya − c1·ta) + e_v·c1 + e_y·c1·t
        let (p0, p1) = polynomial(&pl, pl.ey * (ya - c1 * ta) + pl.ev * c1, pl.ey * c1);
        pieces.push((
            ta,
            Particular {
                phasors: vec![],
                p0,
                p1,
            },
        ));
    }
    let (p0, p1) = polynomial(&pl, pl.ey * knots[3].1, Vector4::zeros());
    pieces.push((
        knots[3].0,
        Particular {
            phasors: vec![],
            p0,
            p1,
        },
    ));
    let reference = exact(&pl, &pieces, Vector4::zeros(), ts, sim.samples());
    check(max_relative_error(&sim, &reference), "table road");
}

#[test]
fn step_road_settles_both_masses_at_the_step_height() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let h = 0.02;
    let sim = Simulator::new(
        car,
        &Road::step(h, 1.0).unwrap(),
        &Disturbance::None,
        1e-3,
        40.0,
    )
    .unwrap();
    let tr = sim.trace(&mut Passive).unwrap();
    let last = tr.len() - 1;
    // slowest decay rate of the paper car is ≈ 1.4 1/s: after 39 s, e^{−55} ≈ 1e−24
    assert!((tr.ys[last] - h).abs() < 1e-12 * h, "ys = {}", tr.ys[last]);
    assert!(
        (tr.yus[last] - h).abs() < 1e-12 * h,
        "yus = {}",
        tr.yus[last]
    );
    assert!(tr.ys_dot[last].abs() < 1e-12 && tr.yus_dot[last].abs() < 1e-12);
    assert_eq!(tr.y0[1000], h, "the step at a sample instant is on it");
    assert_eq!(tr.y0[999], 0.0);
}

#[test]
fn flat_road_without_disturbance_keeps_the_state_exactly_zero() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let sim = Simulator::new(car, &Road::Flat, &Disturbance::None, 1e-3, 5.0).unwrap();
    for c in [ridelab_control::AnyController::Passive(Passive)] {
        let tr = sim.trace(&mut { c }).unwrap();
        for col in [&tr.ys, &tr.ys_dot, &tr.yus, &tr.yus_dot, &tr.u, &tr.ys_ddot] {
            assert!(col.iter().all(|v| *v == 0.0));
        }
    }
}

#[test]
fn a_breakpoint_within_tolerance_of_a_sample_counts_as_on_it() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let ts = 1e-3;
    // a step 1e-13 s after t = 1 s (within 1e-9·Ts): sampled value at t = 1 s is the step's
    let sim = Simulator::new(
        car,
        &Road::step(0.02, 1.0 + 1e-13).unwrap(),
        &Disturbance::None,
        ts,
        2.0,
    )
    .unwrap();
    assert_eq!(sim.road()[1000], 0.02);
    assert_eq!(sim.road()[999], 0.0);
    // and the trajectory equals that of a step exactly at 1 s (no spurious split)
    let exact = Simulator::new(
        car,
        &Road::step(0.02, 1.0).unwrap(),
        &Disturbance::None,
        ts,
        2.0,
    )
    .unwrap();
    assert_eq!(
        sim.trace(&mut Passive).unwrap(),
        exact.trace(&mut Passive).unwrap()
    );
}

#[test]
fn passive_on_an_iso8608_road() {
    use ridelab_model::road::{Iso8608, IsoSettings};
    // 40 cosines (a dense spectrum) with the disturbance: exercises the phase rotation
    let settings = IsoSettings {
        harmonics: 40,
        seed: 3,
        ..IsoSettings::default()
    };
    let iso = Iso8608::new(settings).unwrap();
    let p = QuarterCarParams::PAPER;
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (ts, dur) = (1e-3, 3.0);
    let sim = Simulator::new(
        car,
        &Road::Iso8608(iso.clone()),
        &Disturbance::paper(),
        ts,
        dur,
    )
    .unwrap();
    // y0 = Σ a cos ωt + b sin ωt = Re((a − i b) e^{iωt}); ẏ0 = Re(iω(a − i b) e^{iωt})
    let mut phasors = vec![disturbance_phasor(&pl, 1.0, 1.0)];
    for h in iso.harmonics() {
        let z = C::new(h.cos, -h.sin);
        let u = pl.ey.map(|v| z * v) + pl.ev.map(|v| z * C::new(0.0, h.omega) * v);
        phasors.push(Phasor::new(&pl, u, h.omega, 0.0));
    }
    let part = Particular {
        phasors,
        ..Default::default()
    };
    let y00: f64 = iso.harmonics().iter().map(|h| h.cos).sum();
    let reference = exact(
        &pl,
        &[(0.0, part)],
        Vector4::new(y00, 0.0, y00, 0.0),
        ts,
        sim.samples(),
    );
    check(max_relative_error(&sim, &reference), "iso8608 road");
    // sampled heights agree with the road's own formula
    let road = Road::Iso8608(iso);
    for (k, y) in sim.road().iter().enumerate() {
        let t = k as f64 * ts;
        assert!(
            (y - ridelab_model::Signal::value(&road, t)).abs() < 1e-14,
            "k = {k}"
        );
    }
}

#[test]
fn passive_on_a_step_between_samples() {
    let p = QuarterCarParams::PAPER;
    let pl = plant(&p);
    let car = QuarterCar::new(p).unwrap();
    let (h, t0, ts) = (0.03, 0.5003, 1e-3);
    let sim = Simulator::new(
        car,
        &Road::step(h, t0).unwrap(),
        &Disturbance::paper(),
        ts,
        3.0,
    )
    .unwrap();
    let dist = disturbance_phasor(&pl, 1.0, 1.0);
    let (p0, p1) = polynomial(&pl, pl.ey * h, Vector4::zeros());
    let pieces = vec![
        (
            0.0,
            Particular {
                phasors: vec![dist.clone()],
                ..Default::default()
            },
        ),
        (
            t0,
            Particular {
                phasors: vec![dist],
                p0,
                p1,
            },
        ),
    ];
    let reference = exact(&pl, &pieces, Vector4::zeros(), ts, sim.samples());
    check(max_relative_error(&sim, &reference), "step between samples");
}
