//! The real loop (docs/model.md §8–§9) against independent references: a first-order
//! actuator integrated by classical RK4 written here from the equations of motion, its
//! step response in closed form, the delay as a pure shift of a whole closed loop, and the
//! sensor stage's noise seen through the simulator.

use ridelab_control::{Controller, Measurement, NominalModel, Signals, SuperTwisting};
use ridelab_model::road::Bump;
use ridelab_model::{ActuatorModel, Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::{CommandPath, LoopConfig, Sensors, Simulator, Velocity};

/// An open-loop "controller" that plays a fixed command sequence.
#[derive(Clone)]
struct Sequence {
    c: Vec<f64>,
    k: usize,
}

impl Controller for Sequence {
    fn step(&mut self, _: &Measurement, _: f64) -> f64 {
        let v = self.c[self.k.min(self.c.len() - 1)];
        self.k += 1;
        v
    }
    fn reset(&mut self) {
        self.k = 0;
    }
    fn signals(&self) -> Signals {
        Signals::default()
    }
}

/// The paper's bump road and 1 N, 1 Hz disturbance, as formulas.
fn road(t: f64) -> (f64, f64) {
    let (h, t0, len) = (0.02, 1.0, 0.25);
    if (t0..t0 + len).contains(&t) {
        let w = 2.0 * std::f64::consts::PI / len;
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

/// RK4 of the quarter car with a first-order actuator `τ·ḟa = ū − fa`, the command
/// held per sample, `sub` substeps per sample (the bump's ends are on samples here).
fn rk4_first_order(
    p: &QuarterCarParams,
    tau: f64,
    u: &[f64],
    ts: f64,
    sub: usize,
) -> Vec<[f64; 5]> {
    let f = |t: f64, x: &[f64; 5], ub: f64| -> [f64; 5] {
        let (y0, v0) = road(t);
        let fs = p.suspension_damping * (x[1] - x[3]) + p.suspension_stiffness * (x[0] - x[2]);
        let ft = p.tire_damping * (x[3] - v0) + p.tire_stiffness * (x[2] - y0);
        let force = x[4] + dist(t);
        [
            x[1],
            (-fs + force) / p.sprung_mass,
            x[3],
            (fs - ft - force) / p.unsprung_mass,
            (ub - x[4]) / tau,
        ]
    };
    let h = ts / sub as f64;
    let mut x = [0.0; 5];
    let mut out = vec![x];
    for (k, &ub) in u.iter().enumerate().take(u.len() - 1) {
        for j in 0..sub {
            let t = k as f64 * ts + j as f64 * h;
            let add = |a: &[f64; 5], b: &[f64; 5], s: f64| -> [f64; 5] {
                std::array::from_fn(|i| a[i] + s * b[i])
            };
            let k1 = f(t, &x, ub);
            let k2 = f(t + h / 2.0, &add(&x, &k1, h / 2.0), ub);
            let k3 = f(t + h / 2.0, &add(&x, &k2, h / 2.0), ub);
            let k4 = f(t + h, &add(&x, &k3, h), ub);
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        out.push(x);
    }
    out
}

fn first_order(tau: f64) -> LoopConfig {
    LoopConfig {
        actuator: ActuatorModel::FirstOrder { time_constant: tau },
        ..Default::default()
    }
}

#[test]
fn first_order_actuator_against_rk4() {
    let p = QuarterCarParams::PAPER;
    let car = QuarterCar::new(p).unwrap();
    let (ts, dur, tau) = (1e-3, 3.0, 0.005);
    let n = 3001;
    // a command that steps, ramps and oscillates
    let u: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * ts;
            (if t >= 0.5 { 4.0 } else { 0.0 }) + 2.0 * (7.0 * t).sin() - t
        })
        .collect();
    let sim = Simulator::build(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        ts,
        dur,
        &first_order(tau),
    )
    .unwrap();
    let tr = sim.trace(&mut Sequence { c: u.clone(), k: 0 }).unwrap();
    // RK4 at Ts/64 = 1.6e-5 s: local error ~ (h/τ)^5 per step, global ~1e-10 relative
    let reference = rk4_first_order(&p, tau, &u, ts, 64);
    let cols = [&tr.ys, &tr.ys_dot, &tr.yus, &tr.yus_dot, &tr.f_act];
    for (i, col) in cols.iter().enumerate() {
        let scale = reference.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
        let err = col
            .iter()
            .zip(&reference)
            .map(|(a, x)| (a - x[i]).abs())
            .fold(0.0, f64::max);
        // observed ≤ 2.3e-13 relative (RK4's own error and rounding); the bound is about
        // 10× that, so that a loss of digits fails (docs/model.md §3 asks for 1e-6)
        assert!(
            err <= 3e-12 * scale,
            "state {i}: {:e} relative",
            err / scale
        );
    }
    // the command is applied as computed (no limits), and ÿs uses fa, not ū
    assert_eq!(tr.u, u);
    assert_eq!(tr.u_cmd, u);
    for k in [0, 700, 2000] {
        let x = [tr.ys[k], tr.ys_dot[k], tr.yus[k], tr.yus_dot[k]];
        let want = car.sprung_acceleration(&x, tr.f_act[k], tr.d[k]);
        assert!((tr.ys_ddot[k] - want).abs() <= 1e-12 * want.abs().max(1.0));
    }
}

#[test]
fn first_order_step_response_is_one_minus_exp() {
    // a step command of 3 N from t = 0: fa(t_k) = 3(1 − e^{−t_k/τ}) at every sample,
    // whatever the masses do (the lag's state does not depend on them)
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    for (ts, tau) in [(1e-3, 0.005), (2e-3, 0.02), (1e-4, 0.001)] {
        let sim = Simulator::build(
            car,
            &Road::Flat,
            &Disturbance::None,
            ts,
            0.2,
            &first_order(tau),
        )
        .unwrap();
        let tr = sim.trace(&mut Sequence { c: vec![3.0], k: 0 }).unwrap();
        for (k, fa) in tr.f_act.iter().enumerate() {
            let want = 3.0 * (1.0 - (-(k as f64) * ts / tau).exp());
            // the exponential's rounding through the squarings: ~1e-14 relative
            assert!(
                (fa - want).abs() <= 1e-13 * 3.0,
                "ts={ts} k={k}: {fa} vs {want}"
            );
        }
    }
}

/// A controller whose own output is delayed by `d` samples (zeros first): with an
/// undelayed command path, this is what a path delay of `d` must equal.
#[derive(Clone)]
struct SelfDelayed<C> {
    inner: C,
    buf: Vec<f64>,
    d: usize,
}

impl<C: Controller> Controller for SelfDelayed<C> {
    fn step(&mut self, m: &Measurement, dt: f64) -> f64 {
        self.buf.push(self.inner.step(m, dt));
        let k = self.buf.len() - 1;
        if k >= self.d {
            self.buf[k - self.d]
        } else {
            0.0
        }
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.buf.clear();
    }
    fn signals(&self) -> Signals {
        Signals::default()
    }
}

#[test]
fn a_path_delay_is_a_pure_shift_of_the_closed_loop() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let st = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    for d in [1, 3] {
        let delayed = LoopConfig {
            path: CommandPath::new(f64::INFINITY, f64::INFINITY, d).unwrap(),
            ..Default::default()
        };
        let a = Simulator::build(
            car,
            &Road::Bump(Bump::paper()),
            &Disturbance::paper(),
            1e-3,
            2.0,
            &delayed,
        )
        .unwrap()
        .trace(&mut { st })
        .unwrap();
        let b = Simulator::build(
            car,
            &Road::Bump(Bump::paper()),
            &Disturbance::paper(),
            1e-3,
            2.0,
            &LoopConfig::default(),
        )
        .unwrap()
        .trace(&mut SelfDelayed {
            inner: st,
            buf: vec![],
            d,
        })
        .unwrap();
        // the same arithmetic in both: bit for bit
        assert_eq!(a.ys, b.ys, "D={d}");
        assert_eq!(a.u, b.u);
        assert_eq!(a.ys_ddot, b.ys_ddot);
        // and ū is c shifted by exactly D samples
        for k in 0..a.u.len() {
            assert_eq!(a.u[k], if k < d { 0.0 } else { a.u_cmd[k - d] });
        }
    }
}

#[test]
fn saturation_holds_the_applied_command_within_the_limit() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let st = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let cfg = LoopConfig {
        path: CommandPath::new(0.5, 200.0, 0).unwrap(),
        ..Default::default()
    };
    let tr = Simulator::build(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        3.0,
        &cfg,
    )
    .unwrap()
    .trace(&mut { st })
    .unwrap();
    assert!(
        tr.u_cmd.iter().any(|c| c.abs() > 0.5),
        "the case must saturate"
    );
    let mut prev = 0.0;
    for (k, (&u, &c)) in tr.u.iter().zip(&tr.u_cmd).enumerate() {
        assert!(u.abs() <= 0.5, "k={k}");
        // rate: at most R·Ts = 0.2 N per sample (plus rounding of the bounds)
        assert!((u - prev).abs() <= 0.2 + 1e-15, "k={k}");
        // the hand rule: clamp(clamp(c, ±F), prev ± R·Ts)
        let want = c.clamp(-0.5, 0.5).clamp(prev - 0.2, prev + 0.2);
        assert_eq!(u, want, "k={k}");
        prev = u;
    }
}

#[test]
fn sensor_noise_through_the_simulator() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let sigma = [1e-4, 1e-3, 2e-4, 0.0];
    let sensors = Sensors::new(sigma, [0.0; 4], Velocity::Measured, 5).unwrap();
    let cfg = LoopConfig {
        sensors,
        ..Default::default()
    };
    let st = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let run = |cfg: &LoopConfig| {
        Simulator::build(
            car,
            &Road::Bump(Bump::paper()),
            &Disturbance::paper(),
            1e-3,
            10.0,
            cfg,
        )
        .unwrap()
        .trace(&mut { st })
        .unwrap()
    };
    let a = run(&cfg);
    assert_eq!(a, run(&cfg), "same seed, same bits");
    let other = run(&LoopConfig {
        sensors: Sensors { seed: 6, ..sensors },
        ..cfg
    });
    assert_ne!(a.ys_meas, other.ys_meas);
    // meas − true: mean within 5σ/√n, std within 5σ/√(2n) (n = 10 001 samples)
    let n = a.len() as f64;
    let cols = [
        (&a.ys_meas, &a.ys),
        (&a.ys_dot_meas, &a.ys_dot),
        (&a.yus_meas, &a.yus),
        (&a.yus_dot_meas, &a.yus_dot),
    ];
    for (i, (m, x)) in cols.iter().enumerate() {
        let e: Vec<f64> = m.iter().zip(x.iter()).map(|(m, x)| m - x).collect();
        if sigma[i] == 0.0 {
            assert!(e.iter().all(|v| *v == 0.0));
            continue;
        }
        let mean = e.iter().sum::<f64>() / n;
        let sd = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(mean.abs() < 5.0 * sigma[i] / n.sqrt(), "{i}: mean {mean}");
        assert!(
            (sd - sigma[i]).abs() < 5.0 * sigma[i] / (2.0 * n).sqrt(),
            "{i}: sd {sd}"
        );
    }
    // the controller saw the noise: its commands differ from the noiseless loop's
    let ideal = run(&LoopConfig::default());
    assert_ne!(a.u, ideal.u);
}

#[test]
fn ideal_config_equals_the_paper_loop_bit_for_bit() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let st = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let a = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        10.0,
    )
    .unwrap()
    .trace(&mut { st })
    .unwrap();
    // explicit ideal settings (infinite limits, zero delay, exact sensors)
    let cfg = LoopConfig {
        path: CommandPath::new(f64::INFINITY, f64::INFINITY, 0).unwrap(),
        sensors: Sensors::new([0.0; 4], [0.0; 4], Velocity::Measured, 99).unwrap(),
        ..Default::default()
    };
    let b = Simulator::build(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        10.0,
        &cfg,
    )
    .unwrap()
    .trace(&mut { st })
    .unwrap();
    assert_eq!(a, b);
    assert_eq!(a.u, a.u_cmd);
    assert_eq!(a.u, a.f_act);
    assert_eq!(a.ys, a.ys_meas);
}

#[test]
fn bad_sample_times_and_counts_are_errors_not_panics_or_hangs() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let cfg = LoopConfig::default();
    for ts in [f64::INFINITY, 0.0, -1.0, f64::NAN] {
        assert!(
            Simulator::with_signals(car, &Road::Flat, &Disturbance::None, ts, 10, &cfg).is_err()
        );
    }
    assert!(Simulator::with_signals(car, &Road::Flat, &Disturbance::None, 1e-3, 0, &cfg).is_err());
}

#[test]
fn a_reference_is_tracked_and_enters_psi1() {
    use ridelab_control::Reference;
    use ridelab_sim::{IndicatorRecorder, Trace};
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let st = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
    let base = Simulator::new(car, &Road::Flat, &Disturbance::None, 1e-3, 5.0).unwrap();
    let n = base.samples();
    // the zero reference given explicitly changes nothing, bit for bit
    let zero = base
        .clone()
        .with_reference(vec![Reference::default(); n])
        .unwrap();
    assert_eq!(
        base.trace(&mut { st }).unwrap(),
        zero.trace(&mut { st }).unwrap()
    );
    // a constant reference of 5 mm: σ = α(x1r − ys) − ẏs is driven to 0, so ys → x1r
    // (exponentially at α = 10 1/s once on the surface: after 5 s, e^{−40}); the
    // discrete super-twisting loop keeps |σ| within O(Ts) of it
    let r = Reference {
        position: 0.005,
        velocity: 0.0,
        acceleration: 0.0,
    };
    let sim = base.clone().with_reference(vec![r; n]).unwrap();
    let tr: Trace = sim.trace(&mut { st }).unwrap();
    let last = tr.ys[n - 1];
    assert!((last - 0.005).abs() < 1e-5, "ys(5 s) = {last}");
    let mut rec = IndicatorRecorder::new(&car);
    sim.run(&mut { st }, &mut rec).unwrap();
    let psi1: f64 = tr.ys.iter().map(|y| (0.005 - y).abs()).sum();
    assert_eq!(rec.finish().psi1, psi1);
    assert!(base.clone().with_reference(vec![r; n - 1]).is_err());
}
