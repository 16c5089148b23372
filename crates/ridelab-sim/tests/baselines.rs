//! The baselines against truth: sky-hook in the sampled loop converges to the continuous
//! car with a damper from the body to the sky (a linear system, integrated here by RK4
//! from its equations), at first order in `Ts`; zero sky-hook gains are the passive car.

use ridelab_control::{Passive, Skyhook};
use ridelab_model::road::Bump;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::Simulator;

/// The paper's bump and disturbance.
fn inputs(t: f64) -> (f64, f64, f64) {
    let (h, t0, len) = (0.02, 1.0, 0.25);
    let (y0, v0) = if (t0..t0 + len).contains(&t) {
        let w = 2.0 * std::f64::consts::PI / len;
        (
            h / 2.0 * (1.0 - (w * (t - t0)).cos()),
            h / 2.0 * w * (w * (t - t0)).sin(),
        )
    } else {
        (0.0, 0.0)
    };
    (y0, v0, (2.0 * std::f64::consts::PI * t).sin())
}

/// RK4 at `h` of the car with the continuous force `−c_sky·ẏs + c_ground·ẏus` between
/// the masses; states at every `every`-th step.
fn continuous_skyhook(
    p: &QuarterCarParams,
    (c_sky, c_ground): (f64, f64),
    h: f64,
    steps: usize,
    every: usize,
) -> Vec<[f64; 4]> {
    let f = |t: f64, x: &[f64; 4]| -> [f64; 4] {
        let (y0, v0, d) = inputs(t);
        let fs = p.suspension_damping * (x[1] - x[3]) + p.suspension_stiffness * (x[0] - x[2]);
        let ft = p.tire_damping * (x[3] - v0) + p.tire_stiffness * (x[2] - y0);
        let force = -c_sky * x[1] + c_ground * x[3] + d;
        [
            x[1],
            (-fs + force) / p.sprung_mass,
            x[3],
            (fs - ft - force) / p.unsprung_mass,
        ]
    };
    let mut x = [0.0; 4];
    let mut out = vec![x];
    for k in 0..steps {
        let t = k as f64 * h;
        let add = |a: &[f64; 4], b: &[f64; 4], s: f64| -> [f64; 4] {
            std::array::from_fn(|i| a[i] + s * b[i])
        };
        let k1 = f(t, &x);
        let k2 = f(t + h / 2.0, &add(&x, &k1, h / 2.0));
        let k3 = f(t + h / 2.0, &add(&x, &k2, h / 2.0));
        let k4 = f(t + h, &add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if (k + 1) % every == 0 {
            out.push(x);
        }
    }
    out
}

#[test]
fn skyhook_converges_to_the_sky_damper_at_first_order() {
    let p = QuarterCarParams::PAPER;
    let car = QuarterCar::new(p).unwrap();
    let gains = (60.0, 10.0);
    let dur = 3.0;
    // the continuous reference at 1 ms instants, RK4 at 10 µs (its error ~1e-12 here)
    let reference = continuous_skyhook(&p, gains, 1e-5, 300_000, 100);
    let mut errors = Vec::new();
    for ts in [1e-3, 1e-4] {
        let sim = Simulator::new(
            car,
            &Road::Bump(Bump::paper()),
            &Disturbance::paper(),
            ts,
            dur,
        )
        .unwrap();
        let tr = sim
            .trace(&mut Skyhook::new(gains.0, gains.1).unwrap())
            .unwrap();
        let stride = (1e-3 / ts).round() as usize;
        let scale = reference.iter().map(|x| x[0].abs()).fold(0.0, f64::max);
        let err = reference
            .iter()
            .enumerate()
            .map(|(j, x)| (tr.ys[j * stride] - x[0]).abs())
            .fold(0.0, f64::max);
        errors.push(err / scale);
    }
    // the held velocity feedback lags by Ts/2 on average: O(Ts); observed 4.25e-3 at
    // 1 ms and 4.26e-4 at 0.1 ms (of max |ys|), a ratio of 9.97
    assert!(errors[1] < 1e-3, "{errors:?}");
    let ratio = errors[0] / errors[1];
    assert!(
        (8.0..12.5).contains(&ratio),
        "first order: {errors:?}, ratio {ratio}"
    );
}

#[test]
fn zero_skyhook_gains_are_the_passive_car_bit_for_bit() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let sim = Simulator::new(
        car,
        &Road::Bump(Bump::paper()),
        &Disturbance::paper(),
        1e-3,
        10.0,
    )
    .unwrap();
    let a = sim.trace(&mut Skyhook::new(0.0, 0.0).unwrap()).unwrap();
    let b = sim.trace(&mut Passive).unwrap();
    for (x, y) in [
        (&a.ys, &b.ys),
        (&a.yus, &b.yus),
        (&a.u, &b.u),
        (&a.ys_ddot, &b.ys_ddot),
    ] {
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}
