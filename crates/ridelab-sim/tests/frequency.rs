//! Frequency response (docs/model.md §13) against truth: the passive car's sampled gains
//! against its continuous transfer functions, the resonances where the eigenvalues put
//! them, and the invariant points that no force acting between the masses can move.

use nalgebra::Matrix4;
use ridelab_control::{AnyController, Lqr, Passive, Skyhook};
use ridelab_model::{Disturbance, QuarterCar, QuarterCarParams, QuarterCarPlant};
use ridelab_sim::frequency::{grid, measure, passive_response};
use ridelab_sim::LoopConfig;

fn car(p: QuarterCarParams) -> QuarterCar {
    QuarterCar::new(p).unwrap()
}

#[test]
fn passive_sampled_gains_equal_the_transfer_functions() {
    // The plant is integrated exactly, so the only differences are the definition's:
    // leakage of a window of N_m·Ts·f ≈ M periods and what is left of the start-up
    // transient after N_s samples (the body mode decays at 0.835 1/s, e^{−0.835·5} =
    // 1.5 % of the start-up transient is left after 5 s). Observed: ≤ 3.5e-3 relative,
    // the largest at the body resonance (2.7 Hz).
    let c = car(QuarterCarParams::PAPER);
    let plant = QuarterCarPlant::from(c);
    for f in grid(0.5, 20.0, 12) {
        let g = measure(
            c,
            &LoopConfig::default(),
            &Disturbance::None,
            &mut Passive,
            (0.005, f),
            1e-3,
        )
        .unwrap();
        let exact = passive_response(&plant, f);
        for i in 0..4 {
            let rel = (g[i] - exact[i]).abs() / exact[i];
            let tol = 1e-2;
            assert!(
                rel < tol,
                "{f} Hz signal {i}: {} vs {} ({rel:e})",
                g[i],
                exact[i]
            );
        }
        assert_eq!(g[4], 0.0, "the passive command is 0");
    }
}

#[test]
fn resonances_where_the_eigenvalues_put_them() {
    // |ys/y0| peaks near the body mode and |kt(yus − y0)/y0| near the wheel-hop mode; the
    // eigenvalues' damped frequencies |Im λ|/2π of the paper car are ≈ 2.6 and ≈ 9.4 Hz
    let c = car(QuarterCarParams::PAPER);
    let a = c.linear_model().a;
    let m = Matrix4::from_fn(|i, j| a[i][j]);
    let mut f_modes: Vec<f64> = m
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| l.im / (2.0 * std::f64::consts::PI))
        .collect();
    f_modes.sort_by(f64::total_cmp);
    assert_eq!(f_modes.len(), 2);
    assert!((f_modes[0] - 2.6).abs() < 0.1, "{f_modes:?}");
    assert!((f_modes[1] - 9.4).abs() < 0.15, "{f_modes:?}");
    let plant = QuarterCarPlant::from(c);
    let fine = grid(0.5, 20.0, 4000);
    let peak = |sig: usize, lo: f64, hi: f64| {
        fine.iter()
            .copied()
            .filter(|f| (lo..hi).contains(f))
            .max_by(|x, y| {
                passive_response(&plant, *x)[sig].total_cmp(&passive_response(&plant, *y)[sig])
            })
            .unwrap()
    };
    // lightly damped modes: the peak is within 2 % of the damped frequency
    let body = peak(0, 1.0, 5.0);
    // the wheel-hop peak of the body acceleration (that of the tire force sits higher,
    // at 9.65 Hz, where kt·y0 takes over)
    let wheel = peak(1, 6.0, 15.0);
    assert!(
        (body / f_modes[0] - 1.0).abs() < 0.02,
        "body peak {body} vs {}",
        f_modes[0]
    );
    assert!(
        (wheel / f_modes[1] - 1.0).abs() < 0.02,
        "wheel peak {wheel} vs {}",
        f_modes[1]
    );
}

#[test]
fn invariant_points_with_no_tire_damping() {
    // With bt = 0, ms·ÿs + mus·ÿus + kt·yus = kt·y0 whatever force acts between the
    // masses. At ω² = kt/mus the wheel term cancels: |ÿs/y0| = kt/ms; at
    // ω² = kt/(ms + mus): |(ys − yus)/y0| = (ms + mus)/ms.
    let p = QuarterCarParams {
        tire_damping: 0.0,
        ..QuarterCarParams::PAPER
    };
    let c = car(p);
    let f_acc = (p.tire_stiffness / p.unsprung_mass).sqrt() / (2.0 * std::f64::consts::PI);
    let f_travel = (p.tire_stiffness / (p.sprung_mass + p.unsprung_mass)).sqrt()
        / (2.0 * std::f64::consts::PI);
    assert!((f_acc - 7.958).abs() < 1e-3);
    let want_acc = p.tire_stiffness / p.sprung_mass;
    let want_travel = (p.sprung_mass + p.unsprung_mass) / p.sprung_mass;
    let plant = QuarterCarPlant::from(c);
    assert!((passive_response(&plant, f_acc)[1] / want_acc - 1.0).abs() < 1e-12);
    assert!((passive_response(&plant, f_travel)[2] / want_travel - 1.0).abs() < 1e-12);
    // Linear controllers in the sampled loop. The recorded ÿs_k is the right limit at
    // t_k (the command just applied, docs/model.md §5), which leads the continuous
    // signal by half a sample where the held force steps: an O(ω·Ts) bias on the
    // acceleration point. So: a first-order convergence in Ts to the invariant value
    // (error ratio ≈ 10 from Ts = 1 ms to 0.1 ms), and the travel point (positions,
    // continuous) within 1e-3 already at 1 ms.
    let lqr = |ts| {
        AnyController::Lqr(
            Lqr::new(
                ridelab_design::quarter_car_gain(&p, &Default::default(), ts)
                    .unwrap()
                    .gain,
            )
            .unwrap(),
        )
    };
    let controllers = |ts| {
        [
            ("passive", AnyController::Passive(Passive)),
            (
                "skyhook",
                AnyController::Skyhook(Skyhook::new(60.0, 0.0).unwrap()),
            ),
            (
                "skyhook+ground",
                AnyController::Skyhook(Skyhook::new(200.0, 30.0).unwrap()),
            ),
            ("lqr", lqr(ts)),
        ]
    };
    let cfg = LoopConfig::default();
    let err = |c0: AnyController, f: f64, sig: usize, want: f64, ts: f64| {
        let g = measure(c, &cfg, &Disturbance::None, &mut { c0 }, (0.005, f), ts).unwrap();
        (g[sig] / want - 1.0).abs()
    };
    for ((who, coarse), (_, fine)) in controllers(1e-3).into_iter().zip(controllers(1e-4)) {
        let e1 = err(coarse, f_acc, 1, want_acc, 1e-3);
        let e2 = err(fine, f_acc, 1, want_acc, 1e-4);
        let et = err(coarse, f_travel, 2, want_travel, 1e-3);
        // observed at 0.1 ms: 1.4e-5 (passive) to 4.0e-3 (LQR); ratios 9.8–12
        assert!(e2 < 6e-3, "{who}: acceleration point at 0.1 ms: {e2:e}");
        if who != "passive" {
            assert!(e1 / e2 > 5.0, "{who}: first order in Ts: {e1:e} → {e2:e}");
        }
        assert!(et < 1e-3, "{who}: travel point: {et:e}");
    }
    // and away from the invariant point the controllers do differ
    let f = 2.0;
    let a = measure(c, &cfg, &Disturbance::None, &mut Passive, (0.005, f), 1e-3).unwrap();
    let b = measure(
        c,
        &cfg,
        &Disturbance::None,
        &mut { controllers(1e-3)[1].1 },
        (0.005, f),
        1e-3,
    )
    .unwrap();
    assert!((a[1] / b[1] - 1.0).abs() > 0.1);
}
