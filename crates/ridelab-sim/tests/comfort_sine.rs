//! The weighted r.m.s. acceleration of the passive quarter car on a sine road against its
//! transfer functions (docs/model.md §10), using the exact augmented reference of `wk_reference`.
//!
//! In steady state on `y0 = a·sin(2πf t)` (disturbance off) the sprung acceleration is
//! `a·|H_acc|·sin(2πf t + ∠H_acc)` and its weighted version
//! `a_w(t) = a·|G|·sin(2πf t + ∠G)` with `G = Wk(j2πf)·H_acc(j2πf)`, so
//!
//! ```text
//! aw_rms = |Wk(j2πf)|·|H_acc(j2πf)|·a/√2
//! ```
//!
//! Tolerance. The sampled rms is taken over the last `N_m` samples after `T_s = 40 s` of
//! settling, and the window is a whole number `M` of periods (`N_m·Ts·f = M`). Then
//! `(1/N_m)·Σ sin²(ωt_k + φ) = 1/2 − (1/2N_m)·Σ cos(2ωt_k + 2φ)` and the last sum, a
//! geometric series in `e^{j2ωTs}`, vanishes exactly when `2·f·Ts·N_m` is an integer and
//! `2·f·Ts` is not: sampling contributes nothing, even with a non-integer number of
//! samples per period (the 3 Hz case, 333⅓). What is left is the residual transient (the
//! slowest mode, the body's at 2.6 Hz with ζ ≈ 0.05, decays at 0.835 1/s: e^{−33} ≈ 3e-15
//! after 40 s; after 25 s it would still be ≈ 1e-9) and rounding (observed ≤ 2e-14), so
//! the test asks for 1e-11 relative instead of the 1e-3 that a window off by a fraction
//! of a period would need (its relative error is up to about `1/(4πM)`; checked below).

mod wk_reference;

use ridelab_control::Passive;
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, Road};
use ridelab_sim::comfort::aw_rms;
use ridelab_sim::{LinearFilter, LoopConfig, Simulator};
use std::f64::consts::{SQRT_2, TAU};
use wk_reference::{passive_sine_reference, road_to_acceleration, wk, Sine};

const SETTLE: f64 = 40.0;

fn car() -> QuarterCar {
    QuarterCar::new(QuarterCarParams::PAPER).unwrap()
}

/// `(a_w over the measured window, analytic aw_rms)` for `M` whole periods.
fn measured(f: f64, ts: f64, periods: f64, amplitude: f64) -> (Vec<f64>, f64) {
    let car = car();
    let n_s = (SETTLE / ts).ceil() as usize;
    let n_m = (periods / (f * ts)).round() as usize;
    assert!(
        ((n_m as f64) * ts * f - periods).abs() < 1e-9,
        "whole periods"
    );
    let road = Sine {
        amplitude,
        frequency: f,
    };
    let r = passive_sine_reference(&car, road, Sine::NONE, ts, n_s + n_m);
    let g = (wk(f) * road_to_acceleration(&car, f)).norm();
    (r.a_w[n_s..].to_vec(), g * amplitude / SQRT_2)
}

#[test]
fn aw_rms_of_a_sine_road_is_wk_times_h_acc() {
    let a = 0.005;
    let mut worst: f64 = 0.0;
    for (f, ts, periods) in [
        (0.5, 1e-3, 5.0),
        (1.0, 1e-3, 10.0),
        (3.0, 1e-3, 3.0),
        (3.35, 2e-3, 67.0),
        (8.0, 1e-3, 16.0),
        (12.5, 1e-3, 25.0),
        (20.0, 5e-4, 20.0),
    ] {
        let (aw, exact) = measured(f, ts, periods, a);
        let got = aw_rms(&aw);
        let rel = (got / exact - 1.0).abs();
        worst = worst.max(rel);
        assert!(
            rel < 1e-11,
            "{f} Hz: sampled {got} m/s², analytic {exact} m/s² ({rel:e})"
        );
    }
    eprintln!("aw_rms, worst relative error {worst:e}");
}

#[test]
fn a_w_follows_the_steady_state_phasor() {
    // Sample by sample after the settling: a_w(t_k) = a·Im(G·e^{jωt_k}), to 1e-11 of its
    // amplitude (G from the rational Wk, the reference from the state-space one).
    let (f, ts, a) = (2.37, 1e-3, 0.01);
    let car = car();
    let g = wk(f) * road_to_acceleration(&car, f);
    let n_s = (SETTLE / ts).ceil() as usize;
    let n = n_s + 10_000;
    let r = passive_sine_reference(
        &car,
        Sine {
            amplitude: a,
            frequency: f,
        },
        Sine::NONE,
        ts,
        n,
    );
    let mut worst: f64 = 0.0;
    for k in n_s..n {
        let t = k as f64 * ts;
        let exact = a * (g * nalgebra::Complex::from_polar(1.0, TAU * f * t)).im;
        worst = worst.max((r.a_w[k] - exact).abs());
    }
    assert!(worst < 1e-11 * a * g.norm(), "{worst:e}");
}

#[test]
fn a_window_off_by_part_of_a_period_needs_a_looser_tolerance() {
    // 10.25 periods at 1 Hz: the error is of order 1/(4πM) ≈ 8e-3, as the docs say.
    let (f, ts, a) = (1.0, 1e-3, 0.005);
    let car = car();
    let n_s = (SETTLE / ts).ceil() as usize;
    let n_m = 10_250;
    let road = Sine {
        amplitude: a,
        frequency: f,
    };
    let r = passive_sine_reference(&car, road, Sine::NONE, ts, n_s + n_m);
    let exact = (wk(f) * road_to_acceleration(&car, f)).norm() * a / SQRT_2;
    let rel = (aw_rms(&r.a_w[n_s..]) / exact - 1.0).abs();
    assert!(
        rel > 1e-4 && rel < 1.0 / (4.0 * std::f64::consts::PI * 10.0),
        "{rel:e}"
    );
}

#[test]
fn reference_plant_agrees_with_the_simulator() {
    // The reference's plant part against the simulator's exact discretisation (passive,
    // sine road and the paper's disturbance), to the 1e-8 that docs/model.md §3 aims at.
    let (ts, n) = (1e-3, 5001);
    let car = car();
    let road = Sine {
        amplitude: 0.01,
        frequency: 1.7,
    };
    let dist = Sine {
        amplitude: 1.0,
        frequency: 1.0,
    };
    let r = passive_sine_reference(&car, road, dist, ts, n);
    let config = LoopConfig {
        comfort: Some(LinearFilter::iso2631_wk()),
        ..Default::default()
    };
    let sim = Simulator::with_signals(
        car,
        &Road::sine(road.amplitude, road.frequency).unwrap(),
        &Disturbance::sine(dist.amplitude, dist.frequency).unwrap(),
        ts,
        n,
        &config,
    )
    .unwrap();
    let tr = sim.trace(&mut Passive).unwrap();
    // a_w of the simulator's exact augmentation against the reference's (the filter
    // driven by the continuous ÿs); observed 2.2e-12 relative
    let scale = r.a_w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = tr
        .a_w
        .iter()
        .zip(&r.a_w)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(err <= 5e-12 * scale, "a_w: {err:e} of {scale:e}");
    let cols = [&tr.ys, &tr.ys_dot, &tr.yus, &tr.yus_dot, &tr.ys_ddot];
    for (i, col) in cols.iter().enumerate() {
        let refv: Vec<f64> = if i < 4 {
            r.x.iter().map(|x| x[i]).collect()
        } else {
            r.ys_ddot.clone()
        };
        let scale = refv.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = col
            .iter()
            .zip(&refv)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err <= 1e-8 * scale, "signal {i}: {err:e} of {scale:e}");
    }
}

#[test]
fn simulator_aw_rms_at_steady_state_equals_the_analytic_value() {
    // The simulator's own a_w (exact augmentation) on a sine road, passive car, no
    // disturbance: after 40 s (the body mode decays at 0.835 1/s, e^{−33} ≈ 5e-15)
    // the rms over 10 s (whole periods at 3 Hz and 12.5 Hz) is |Wk|·|H_acc|·a/√2.
    let car = car();
    let (ts, a) = (1e-3, 0.005);
    for f in [3.0, 12.5] {
        let config = LoopConfig {
            comfort: Some(LinearFilter::iso2631_wk()),
            ..Default::default()
        };
        let sim = Simulator::build(
            car,
            &Road::sine(a, f).unwrap(),
            &Disturbance::None,
            ts,
            50.0,
            &config,
        )
        .unwrap();
        let tr = sim.trace(&mut Passive).unwrap();
        let exact = (wk(f) * road_to_acceleration(&car, f)).norm() * a / SQRT_2;
        let got = aw_rms(&tr.a_w[40_000..50_000]);
        // observed ≤ 1e-13 relative: transient residue and rounding
        assert!(
            (got / exact - 1.0).abs() < 1e-10,
            "{f} Hz: {got} vs {exact}"
        );
    }
}
