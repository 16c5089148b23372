//! Closed loops against an independent implementation of docs/model.md §1–§5: the paper
//! scenario with each controller, then other vehicles, roads with breakpoints between
//! samples, other gains, switching functions and sample times. The reference is written from docs/model.md alone — equations of motion,
//! roads, disturbance, control laws, indicators — and integrates with classical RK4 at
//! `Ts/64`, never stepping across a breakpoint (a substep that would is split there).
//! Indicators must agree to about 10× the error observed for each case (3e-12 to 1.5e-9
//! relative, see `check`; docs/model.md §3 asks the simulator for 1e-6 on states) and
//! `psi3` exactly.

use ridelab_control::{AnyController, NominalModel, Smc, SuperTwisting, Switching};
use ridelab_model::road::Table;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{Indicators, Simulator};

#[derive(Clone, Copy)]
enum Law {
    Passive,
    Smc { k: f64, s: Switching },
    Sta { k1: f64, k2: f64 },
}

#[derive(Clone)]
enum RoadCase {
    Bump { h: f64, t0: f64, len: f64 },
    Step { h: f64, t0: f64 },
    Sine { a: f64, f: f64 },
    Table(Vec<(f64, f64)>),
}

impl RoadCase {
    /// (y0, ẏ0) at t, right-continuous.
    fn at(&self, t: f64) -> (f64, f64) {
        self.on_piece(t, t)
    }

    /// (y0, ẏ0) at `t` by the formula of the piece that contains `inside` (so that an
    /// integration step ending at a breakpoint uses its own side's formula there).
    fn on_piece(&self, t: f64, inside: f64) -> (f64, f64) {
        match self {
            RoadCase::Bump { h, t0, len } => {
                if (*t0..t0 + len).contains(&inside) {
                    let w = 2.0 * std::f64::consts::PI / len;
                    (
                        h / 2.0 * (1.0 - (w * (t - t0)).cos()),
                        h / 2.0 * w * (w * (t - t0)).sin(),
                    )
                } else {
                    (0.0, 0.0)
                }
            }
            RoadCase::Step { h, t0 } => (if inside >= *t0 { *h } else { 0.0 }, 0.0),
            RoadCase::Sine { a, f } => {
                let w = 2.0 * std::f64::consts::PI * f;
                (a * (w * t).sin(), a * w * (w * t).cos())
            }
            RoadCase::Table(k) => {
                if inside < k[0].0 {
                    return (k[0].1, 0.0);
                }
                for w in k.windows(2) {
                    let ((ta, ya), (tb, yb)) = (w[0], w[1]);
                    if inside >= ta && inside < tb {
                        let s = (yb - ya) / (tb - ta);
                        return (ya + s * (t - ta), s);
                    }
                }
                (k[k.len() - 1].1, 0.0)
            }
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        match self {
            RoadCase::Bump { t0, len, .. } => vec![*t0, t0 + len],
            RoadCase::Step { t0, .. } => vec![*t0],
            RoadCase::Sine { .. } => vec![],
            RoadCase::Table(k) => k.iter().map(|p| p.0).collect(),
        }
    }
    fn model(&self) -> Road {
        match self {
            RoadCase::Bump { h, t0, len } => {
                Road::Bump(ridelab_model::road::Bump::new(*h, *t0, *len).unwrap())
            }
            RoadCase::Step { h, t0 } => Road::step(*h, *t0).unwrap(),
            RoadCase::Sine { a, f } => Road::sine(*a, *f).unwrap(),
            RoadCase::Table(k) => Road::Table(
                Table::new(
                    k.iter().map(|p| p.0).collect(),
                    k.iter().map(|p| p.1).collect(),
                )
                .unwrap(),
            ),
        }
    }
}

struct Case {
    p: QuarterCarParams,
    road: RoadCase,
    dist: (f64, f64),
    law: Law,
    alpha: f64,
    ts: f64,
    duration: f64,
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

struct Out {
    ys: Vec<f64>,
    tire: Vec<f64>,
    u: Vec<f64>,
    acc: Vec<f64>,
    udot: Vec<f64>,
}

fn reference(c: &Case) -> Out {
    let p = &c.p;
    let (ms, mus, ks, bs, kt, bt) = (
        p.sprung_mass,
        p.unsprung_mass,
        p.suspension_stiffness,
        p.suspension_damping,
        p.tire_stiffness,
        p.tire_damping,
    );
    let dist = |t: f64| c.dist.0 * (2.0 * std::f64::consts::PI * c.dist.1 * t).sin();
    let deriv = |x: [f64; 4], u: f64, t: f64, inside: f64| {
        let (y0, y0d) = c.road.on_piece(t, inside);
        let f = u + dist(t);
        let susp = bs * (x[1] - x[3]) + ks * (x[0] - x[2]);
        [
            x[1],
            (-susp + f) / ms,
            x[3],
            (susp - bt * (x[3] - y0d) - kt * (x[2] - y0) - f) / mus,
        ]
    };
    // one RK4 step on [t, t + h] inside a single piece of the road (`mid` is inside it)
    let rk4 = |x: [f64; 4], u: f64, t: f64, h: f64, mid: f64| {
        let k1 = deriv(x, u, t, mid);
        let a = |c: f64, k: &[f64; 4]| std::array::from_fn::<f64, 4, _>(|i| x[i] + c * k[i]);
        let k2 = deriv(a(h / 2.0, &k1), u, t + h / 2.0, mid);
        let k3 = deriv(a(h / 2.0, &k2), u, t + h / 2.0, mid);
        let k4 = deriv(a(h, &k3), u, t + h, mid);
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    let n = (c.duration / c.ts).round() as usize + 1;
    let y00 = c.road.at(0.0).0;
    let mut x = [y00, 0.0, y00, 0.0];
    let mut v = 0.0;
    let bps = c.road.breakpoints();
    let mut o = Out {
        ys: vec![],
        tire: vec![],
        u: vec![],
        acc: vec![],
        udot: vec![],
    };
    for k in 0..n {
        let t = k as f64 * c.ts;
        let sigma = -c.alpha * x[0] - x[1];
        let f = -(bs * (x[1] - x[3]) + ks * (x[0] - x[2])) / ms;
        let phi = -c.alpha * x[1] - f;
        let u = match c.law {
            Law::Passive => 0.0,
            Law::Smc { k, s } => {
                let sw = match s {
                    Switching::Sign => sgn(sigma),
                    Switching::Saturation { boundary_layer } => {
                        (sigma / boundary_layer).clamp(-1.0, 1.0)
                    }
                    Switching::Sigmoid { boundary_layer } => sigma / (sigma.abs() + boundary_layer),
                };
                ms * phi + ms * k * sw
            }
            Law::Sta { k1, k2 } => {
                let u = ms * phi + ms * k1 * sigma.abs().sqrt() * sgn(sigma) - ms * v;
                v -= k2 * sgn(sigma) * c.ts;
                u
            }
        };
        o.ys.push(x[0]);
        o.tire.push(kt * (x[2] - c.road.at(t).0));
        o.acc
            .push((-bs * (x[1] - x[3]) - ks * (x[0] - x[2]) + u + dist(t)) / ms);
        o.udot
            .push(if k == 0 { 0.0 } else { (u - o.u[k - 1]) / c.ts });
        o.u.push(u);
        // 64 substeps, each split at any breakpoint inside it
        let h = c.ts / 64.0;
        for j in 0..64 {
            let (a, b) = (t + j as f64 * h, t + (j + 1) as f64 * h);
            let mut cuts = vec![a];
            cuts.extend(bps.iter().copied().filter(|&bp| bp > a && bp < b));
            cuts.push(b);
            for w in cuts.windows(2) {
                x = rk4(x, u, w[0], w[1] - w[0], 0.5 * (w[0] + w[1]));
            }
        }
    }
    o
}

fn rms(z: &[f64]) -> f64 {
    (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt()
}

fn dev(z: &[f64]) -> f64 {
    let m = z.iter().map(|v| v.abs()).sum::<f64>() / z.len() as f64;
    z.iter().map(|v| (v - m).abs()).sum::<f64>() / z.len() as f64
}

/// `tol` is about 10× the largest relative error observed for the case (release build,
/// x86-64), so that a loss of digits fails: the same switching sequence gives ~1e-13, a
/// case with a near-tie of the sign function at a sample (a step between samples with
/// SMC, Ts = 10 ms with super-twisting) loses a few digits more.
fn check(name: &str, c: &Case, tol: f64) {
    let car = QuarterCar::new(c.p).unwrap();
    let d = Disturbance::sine(c.dist.0, c.dist.1).unwrap();
    let sim = Simulator::new(car, &c.road.model(), &d, c.ts, c.duration).unwrap();
    let m = NominalModel {
        sprung_mass: c.p.sprung_mass,
        suspension_stiffness: c.p.suspension_stiffness,
        suspension_damping: c.p.suspension_damping,
    };
    let ctrl = match c.law {
        Law::Passive => AnyController::Passive(ridelab_control::Passive),
        Law::Smc { k, s } => AnyController::Smc(Smc::new(m, c.alpha, k, s).unwrap()),
        Law::Sta { k1, k2 } => {
            AnyController::SuperTwisting(SuperTwisting::new(m, c.alpha, k1, k2).unwrap())
        }
    };
    let got = Indicators::from_trace(&sim.trace(&mut { ctrl }).unwrap(), &car, None);
    let r = reference(c);
    let psi3 = r.acc.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as u64;
    for (what, g, w) in [
        ("rci", got.rci, rms(&r.acc)),
        ("rhi", got.rhi, rms(&r.tire)),
        ("cei", got.cei, rms(&r.u)),
        ("ci", got.ci, rms(&r.udot)),
        ("psi1", got.psi1, r.ys.iter().map(|v| v.abs()).sum()),
        ("psi4", got.psi4, dev(&r.u)),
        ("psi5", got.psi5, dev(&r.acc)),
    ] {
        let rel = if w == 0.0 {
            g.abs()
        } else {
            (g - w).abs() / w.abs()
        };
        println!("{name} {what}: {g:.12e} vs {w:.12e} (rel {rel:.1e})");
        assert!(
            rel <= tol,
            "{name} {what}: {g} vs {w} (rel {rel:e} > {tol:e})"
        );
    }
    assert_eq!(got.psi3, psi3, "{name}: psi3");
}

/// The paper scenario (docs/model.md §2) with `law`.
fn paper(law: Law) -> Case {
    Case {
        p: QuarterCarParams::PAPER,
        road: RoadCase::Bump {
            h: 0.02,
            t0: 1.0,
            len: 0.25,
        },
        dist: (1.0, 1.0),
        law,
        alpha: 10.0,
        ts: 1e-3,
        duration: 10.0,
    }
}

#[test]
fn paper_scenario_passive() {
    check("paper/passive", &paper(Law::Passive), 3e-12);
}

#[test]
fn paper_scenario_smc() {
    check(
        "paper/smc",
        &paper(Law::Smc {
            k: 0.55,
            s: Switching::Sign,
        }),
        5e-12,
    );
}

#[test]
fn paper_scenario_smc_with_a_boundary_layer() {
    check(
        "paper/smc-sat",
        &paper(Law::Smc {
            k: 2.0,
            s: Switching::Saturation {
                boundary_layer: 0.01,
            },
        }),
        5e-12,
    );
}

#[test]
fn paper_scenario_super_twisting() {
    check(
        "paper/hosmc",
        &paper(Law::Sta { k1: 1.43, k2: 9.69 }),
        5e-12,
    );
}

#[test]
fn heavy_car_on_a_sine_road_with_super_twisting() {
    check(
        "heavy/sine/hosmc",
        &Case {
            p: QuarterCarParams {
                sprung_mass: 300.0,
                unsprung_mass: 40.0,
                suspension_stiffness: 20e3,
                suspension_damping: 1.5e3,
                tire_stiffness: 180e3,
                tire_damping: 100.0,
            },
            road: RoadCase::Sine { a: 0.02, f: 1.5 },
            dist: (200.0, 2.0),
            law: Law::Sta { k1: 3.0, k2: 20.0 },
            alpha: 8.0,
            ts: 2e-3,
            duration: 5.0,
        },
        4e-11,
    );
}

#[test]
fn passive_step_between_samples() {
    check(
        "paper/step/passive",
        &Case {
            p: QuarterCarParams::PAPER,
            road: RoadCase::Step {
                h: 0.03,
                t0: 0.5003,
            },
            dist: (0.0, 1.0),
            law: Law::Passive,
            alpha: 10.0,
            ts: 1e-3,
            duration: 3.0,
        },
        3e-12,
    );
}

#[test]
fn step_between_samples_with_sign_smc() {
    check(
        "paper/step/smc",
        &Case {
            p: QuarterCarParams::PAPER,
            road: RoadCase::Step {
                h: 0.03,
                t0: 0.5003,
            },
            dist: (0.0, 1.0),
            law: Law::Smc {
                k: 1.0,
                s: Switching::Sign,
            },
            alpha: 10.0,
            ts: 1e-3,
            duration: 3.0,
        },
        4e-10,
    );
}

#[test]
fn table_road_with_sigmoid_smc_at_half_a_millisecond() {
    check(
        "paper/table/smc-sigmoid",
        &Case {
            p: QuarterCarParams::PAPER,
            road: RoadCase::Table(vec![
                (0.2001, 0.0),
                (0.33017, 0.025),
                (0.9, 0.025),
                (1.10003, -0.01),
            ]),
            dist: (0.5, 3.0),
            law: Law::Smc {
                k: 2.0,
                s: Switching::Sigmoid {
                    boundary_layer: 0.02,
                },
            },
            alpha: 12.0,
            ts: 5e-4,
            duration: 2.0,
        },
        3e-12,
    );
}

#[test]
fn coarse_sampling_super_twisting_on_a_sine_road() {
    check(
        "paper/sine/hosmc-10ms",
        &Case {
            p: QuarterCarParams::PAPER,
            road: RoadCase::Sine { a: 0.01, f: 0.7 },
            dist: (1.0, 1.0),
            law: Law::Sta { k1: 1.43, k2: 9.69 },
            alpha: 10.0,
            ts: 1e-2,
            duration: 10.0,
        },
        1.5e-9,
    );
}
