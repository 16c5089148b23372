//! The half-car LQR design (docs/model.md §14) against independent computations.
//!
//! Truth used here:
//! - the cost matrices from `C`, `D`, `W` written out by hand from §14's formulas;
//! - the DARE itself: its residual computed here, and the closed loop's eigenvalues;
//! - an independent method: the Riccati difference equation iterated from `P = Q` to
//!   convergence (no cross-term removal, no doubling);
//! - symmetry: a car symmetric front/rear has gains mirrored under the front↔rear map;
//! - exact reduction: a symmetric car with `I = ms·a²` (decoupled, docs/model.md §14) is, in
//!   heave/pitch modal coordinates, two independent quarter cars, so its half-car gain is
//!   assembled from two `quarter_car_gain` designs.

use nalgebra::{DMatrix, DVector, Schur};
use ridelab_design::{
    half_car_gain, quarter_car_gain, zoh, HalfCarLqrProblem, HalfCarLqrWeights, LqrError,
    LqrWeights,
};
use ridelab_model::{HalfCarParams, ModelError, QuarterCarParams};

const TS: f64 = 1e-3;

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    Schur::try_new(a.clone(), f64::EPSILON, 100_000)
        .expect("the Schur iteration converges")
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// `A` (8×8) and `B` (8×2) of §14 written out by hand: `Ff`, `Fr` as rows over
/// `x = [z, ż, θ, θ̇, zf, żf, zr, żr]`, then `ms·z̈ = Ff + Fr`, `I·θ̈ = a·Ff − b·Fr`,
/// `mi·z̈i = −Fi − kti·zi − bti·żi`.
fn hand_model(p: &HalfCarParams) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = (p.front_distance, p.rear_distance);
    let (kf, kr, cf, cr) = (
        p.front_suspension_stiffness,
        p.rear_suspension_stiffness,
        p.front_suspension_damping,
        p.rear_suspension_damping,
    );
    let ff = [-kf, -cf, -kf * a, -cf * a, kf, cf, 0.0, 0.0];
    let fr = [-kr, -cr, kr * b, cr * b, 0.0, 0.0, kr, cr];
    let mut am = DMatrix::zeros(8, 8);
    let mut bm = DMatrix::zeros(8, 2);
    for (pos, vel) in [(0, 1), (2, 3), (4, 5), (6, 7)] {
        am[(pos, vel)] = 1.0;
    }
    for j in 0..8 {
        am[(1, j)] = (ff[j] + fr[j]) / p.sprung_mass;
        am[(3, j)] = (a * ff[j] - b * fr[j]) / p.pitch_inertia;
        am[(5, j)] = -ff[j] / p.front_unsprung_mass;
        am[(7, j)] = -fr[j] / p.rear_unsprung_mass;
    }
    am[(5, 4)] -= p.front_tire_stiffness / p.front_unsprung_mass;
    am[(5, 5)] -= p.front_tire_damping / p.front_unsprung_mass;
    am[(7, 6)] -= p.rear_tire_stiffness / p.rear_unsprung_mass;
    am[(7, 7)] -= p.rear_tire_damping / p.rear_unsprung_mass;
    bm[(1, 0)] = 1.0 / p.sprung_mass;
    bm[(1, 1)] = 1.0 / p.sprung_mass;
    bm[(3, 0)] = a / p.pitch_inertia;
    bm[(3, 1)] = -b / p.pitch_inertia;
    bm[(5, 0)] = -1.0 / p.front_unsprung_mass;
    bm[(7, 1)] = -1.0 / p.rear_unsprung_mass;
    (am, bm)
}

/// `Q`, `N`, `R` of §14 from `C`, `D`, `W` written out: `z = [z̈, θ̈, zbf − zf, zbr − zr,
/// zf, zr, ż]`.
fn hand_cost(
    p: &HalfCarParams,
    w: &HalfCarLqrWeights,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (am, bm) = hand_model(p);
    let (a, b) = (p.front_distance, p.rear_distance);
    let mut c = DMatrix::zeros(7, 8);
    let mut d = DMatrix::zeros(7, 2);
    for j in 0..8 {
        c[(0, j)] = am[(1, j)];
        c[(1, j)] = am[(3, j)];
    }
    for j in 0..2 {
        d[(0, j)] = bm[(1, j)];
        d[(1, j)] = bm[(3, j)];
    }
    c[(2, 0)] = 1.0;
    c[(2, 2)] = a;
    c[(2, 4)] = -1.0;
    c[(3, 0)] = 1.0;
    c[(3, 2)] = -b;
    c[(3, 6)] = -1.0;
    c[(4, 4)] = 1.0;
    c[(5, 6)] = 1.0;
    c[(6, 1)] = 1.0;
    let q = &w.base;
    let wm = DMatrix::from_diagonal(&DVector::from_row_slice(&[
        q.q_acceleration,
        w.q_pitch_acceleration,
        q.q_travel,
        q.q_travel,
        q.q_tire,
        q.q_tire,
        q.q_velocity,
    ]));
    (
        c.transpose() * &wm * &c,
        c.transpose() * &wm * &d,
        d.transpose() * &wm * &d + DMatrix::identity(2, 2) * q.r,
    )
}

/// The Riccati difference equation
/// `P_{j+1} = ΦᵀP_jΦ − (ΦᵀP_jΓ + N)(R + ΓᵀP_jΓ)⁻¹(ΓᵀP_jΦ + Nᵀ) + Q` from `P_0 = Q`, until
/// the relative change is below `1e-15` (or 10⁶ steps); returns `(P, K, steps)`.
fn riccati_iteration(pr: &HalfCarLqrProblem) -> (DMatrix<f64>, DMatrix<f64>, usize) {
    let (phi, gamma, q, r, n) = (&pr.phi, &pr.gamma, &pr.q, &pr.r, &pr.n);
    let gain = |p: &DMatrix<f64>| {
        let s = r + gamma.transpose() * p * gamma;
        s.try_inverse().unwrap() * (gamma.transpose() * p * phi + n.transpose())
    };
    let mut p = q.clone();
    for step in 1..=1_000_000 {
        let l = phi.transpose() * &p * gamma + n;
        let next = phi.transpose() * &p * phi - &l * gain(&p) + q;
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).norm();
        let size = next.norm();
        p = next;
        if change <= 1e-15 * size {
            let k = gain(&p);
            return (p, k, step);
        }
    }
    panic!("the Riccati iteration did not converge");
}

fn gain_matrix(k: &[[f64; 8]; 2]) -> DMatrix<f64> {
    DMatrix::from_fn(2, 8, |i, j| k[i][j])
}

/// The problem's matrices are the stated ones: `Φ`, `Γ` the ZOH of `A`, `B` written out
/// by hand (and `Φ` also `e^{A·Ts}` by nalgebra's own exponential: 1e-12 relative, two
/// Padé evaluations), `Q = CᵀWC`, `N = CᵀWD`, `R = DᵀWD + r·I₂` from `C`, `D`, `W` written
/// out (1e-13 relative: the same products in another order).
#[test]
fn problem_matrices_are_the_stated_cost() {
    for p in [HalfCarParams::DEFAULT, asymmetric()] {
        let w = HalfCarLqrWeights {
            base: LqrWeights {
                q_velocity: 30.0,
                ..LqrWeights::default()
            },
            q_pitch_acceleration: 2.5,
        };
        let pr = HalfCarLqrProblem::new(&p, &w, TS).unwrap();
        let (am, bm) = hand_model(&p);
        let (phi, gamma) = zoh(&am, &bm, TS).unwrap();
        assert!(rel(&pr.phi, &phi) < 1e-13);
        assert!(rel(&pr.gamma, &gamma) < 1e-13);
        assert!(rel(&pr.phi, &(&am * TS).exp()) < 1e-12);
        let (q, n, r) = hand_cost(&p, &w);
        assert!(rel(&pr.q, &q) < 1e-13, "Q");
        assert!(rel(&pr.n, &n) < 1e-13, "N");
        assert!(rel(&pr.r, &r) < 1e-13, "R");
        assert_eq!((pr.gamma.nrows(), pr.gamma.ncols()), (8, 2));
    }
}

/// A general car with every damping non-zero and `a ≠ b`.
fn asymmetric() -> HalfCarParams {
    HalfCarParams {
        sprung_mass: 731.0,
        pitch_inertia: 1187.0,
        front_distance: 1.21,
        rear_distance: 1.63,
        front_suspension_stiffness: 17_300.0,
        rear_suspension_stiffness: 23_900.0,
        front_suspension_damping: 1_130.0,
        rear_suspension_damping: 870.0,
        front_unsprung_mass: 38.0,
        rear_unsprung_mass: 47.0,
        front_tire_stiffness: 190_000.0,
        rear_tire_stiffness: 215_000.0,
        front_tire_damping: 110.0,
        rear_tire_damping: 90.0,
    }
}

/// The default design satisfies the DARE (residual computed here,
/// `‖ΦᵀPΦ − L·S⁻¹·Lᵀ + Q − P‖_F ≤ 1e-9·‖P‖_F`, `L = ΦᵀPΓ + N`, `S = R + ΓᵀPΓ`), `P` is
/// symmetric positive semidefinite, and the closed loop `Φ − ΓK` (eigenvalues computed
/// here) has spectral radius `< 1` and equal to the design's report (1e-12: the same
/// Schur form of the same matrix).
#[test]
fn default_gain_satisfies_the_dare_and_stabilises() {
    for p in [HalfCarParams::DEFAULT, asymmetric()] {
        let w = HalfCarLqrWeights::default();
        let design = half_car_gain(&p, &w, TS).unwrap();
        let pr = HalfCarLqrProblem::new(&p, &w, TS).unwrap();
        let pm = DMatrix::from_fn(8, 8, |i, j| design.riccati[i][j]);
        let k = gain_matrix(&design.gain);
        let (phi, gamma) = (&pr.phi, &pr.gamma);
        let l = phi.transpose() * &pm * gamma + &pr.n;
        let s = &pr.r + gamma.transpose() * &pm * gamma;
        let res = phi.transpose() * &pm * phi
            - &l * s.clone().try_inverse().unwrap() * l.transpose()
            + &pr.q
            - &pm;
        assert!(
            res.norm() <= 1e-9 * pm.norm(),
            "residual {:e}",
            res.norm() / pm.norm()
        );
        assert!(design.residual <= 1e-9);
        assert!((&pm - pm.transpose()).norm() <= 1e-12 * pm.norm());
        let eig = nalgebra::SymmetricEigen::new(pm.clone()).eigenvalues;
        assert!(eig.min() >= -1e-10 * eig.max());
        // K is the gain of that P
        let k_of_p = s.try_inverse().unwrap() * l.transpose();
        assert!(rel(&k, &k_of_p) < 1e-10);
        let rho = spectral_radius(&(phi - gamma * &k));
        assert!(rho < 1.0, "closed-loop spectral radius {rho}");
        assert!((rho - design.closed_loop_spectral_radius).abs() < 1e-12);
        // the open loop is stable too, but the design moves it
        assert!(spectral_radius(phi) < 1.0);
        assert!(k.amax() > 1.0);
    }
}

/// `K` against the Riccati difference equation iterated from `P = Q` to a relative change
/// of 1e-15 per step (about 10⁴ steps). With the closed-loop radius `ρ ≈ 0.9988` at
/// `Ts = 1 ms` the iterate's remaining error is about the last change over `1 − ρ² ≈
/// 2.4e-3`, i.e. `≈ 4e-13`, and the rounding accumulated over the steps is of the same
/// order, so `P` and `K` must agree to 1e-10 relative (observed: 2e-12).
#[test]
fn gain_matches_the_riccati_difference_iteration() {
    for (p, w) in [
        (HalfCarParams::DEFAULT, HalfCarLqrWeights::default()),
        (
            asymmetric(),
            HalfCarLqrWeights {
                base: LqrWeights {
                    q_acceleration: 2.0,
                    q_travel: 3e4,
                    q_tire: 1e5,
                    q_velocity: 50.0,
                    r: 3e-3,
                },
                q_pitch_acceleration: 4.0,
            },
        ),
    ] {
        let design = half_car_gain(&p, &w, TS).unwrap();
        let pr = HalfCarLqrProblem::new(&p, &w, TS).unwrap();
        let (p_it, k_it, _steps) = riccati_iteration(&pr);
        let pm = DMatrix::from_fn(8, 8, |i, j| design.riccati[i][j]);
        let k = gain_matrix(&design.gain);
        assert!(rel(&pm, &p_it) < 1e-10, "P: {:e}", rel(&pm, &p_it));
        assert!(rel(&k, &k_it) < 1e-10, "K: {:e}", rel(&k, &k_it));
    }
}

/// The front↔rear mirror `S`: `z → z`, `θ → −θ`, `zf ↔ zr` (and the rates alike).
fn mirror() -> DMatrix<f64> {
    let mut s = DMatrix::zeros(8, 8);
    s[(0, 0)] = 1.0;
    s[(1, 1)] = 1.0;
    s[(2, 2)] = -1.0;
    s[(3, 3)] = -1.0;
    s[(4, 6)] = 1.0;
    s[(5, 7)] = 1.0;
    s[(6, 4)] = 1.0;
    s[(7, 5)] = 1.0;
    s
}

/// A car symmetric front/rear (`a = b`, equal axles; `I` free, here coupled): the mirror
/// maps the plant onto itself with the commands swapped and leaves the cost unchanged, so
/// the unique stabilising `P` is mirror-invariant and the front row of `K` is the rear
/// row with the state mirrored, `K_f = K_r·S`. Tolerance 1e-11 relative to `‖K‖`: the
/// doubling's rounding, which does not respect the symmetry (observed: 3e-14). The asymmetric default car's rows are not mirrored (> 1 %).
#[test]
fn symmetric_car_has_mirrored_gains() {
    let mut p = HalfCarParams::DEFAULT;
    p.front_distance = 1.4;
    p.rear_distance = 1.4;
    p.rear_suspension_stiffness = p.front_suspension_stiffness;
    p.rear_suspension_damping = p.front_suspension_damping;
    p.rear_unsprung_mass = p.front_unsprung_mass;
    p.rear_tire_stiffness = p.front_tire_stiffness;
    p.front_tire_damping = 25.0;
    p.rear_tire_damping = 25.0;
    let s = mirror();
    let w = HalfCarLqrWeights {
        base: LqrWeights {
            q_velocity: 40.0,
            ..LqrWeights::default()
        },
        q_pitch_acceleration: 3.0,
    };
    let design = half_car_gain(&p, &w, TS).unwrap();
    let k = gain_matrix(&design.gain);
    let front = k.row(0).into_owned();
    let rear_mirrored = k.row(1) * &s;
    assert!(
        (&front - &rear_mirrored).norm() <= 1e-11 * k.norm(),
        "{:e}",
        (&front - &rear_mirrored).norm() / k.norm()
    );
    let pm = DMatrix::from_fn(8, 8, |i, j| design.riccati[i][j]);
    assert!(rel(&(s.transpose() * &pm * &s), &pm) < 1e-11);
    let k = gain_matrix(&half_car_gain(&HalfCarParams::DEFAULT, &w, TS).unwrap().gain);
    assert!((k.row(0) - k.row(1) * &s).norm() > 1e-2 * k.norm());
}

/// Exact reduction of a symmetric decoupled car (`a = b`, equal axles, `I = ms·a²`) to two
/// quarter cars. In modal coordinates `sb = z`, `pb = a·θ` (heave and pitch of the corners),
/// `ws = (zf + zr)/2`, `wp = (zf − zr)/2`, commands `us = (cf + cr)/2`, `up = (cf − cr)/2`,
/// each mode is the corner quarter car (mass `ms/2`) driven by its own command, and the
/// cost splits as
///
/// ```text
/// heave: q_acceleration·s̈b² + 2q_travel·δs² + 2q_tire·ws² + q_velocity·ṡb² + 2r·us²
/// pitch: (q_pitch_acceleration/a²)·p̈b² + 2q_travel·δp² + 2q_tire·wp² + 2r·up²
/// ```
///
/// (`δf² + δr² = 2δs² + 2δp²`, `cf² + cr² = 2us² + 2up²`). The ZOH commutes with the
/// constant change of coordinates and the stabilising DARE solution is unique, so
/// `cf = us + up`, `cr = us − up` with `us = −Ks·[z, ż, ws, ẇs]`, `up = −Kp·[aθ, aθ̇, wp,
/// ẇp]` from two `quarter_car_gain` designs. Tolerance 1e-10 relative to `‖K‖`: three
/// doubling solutions, each accurate to ~1e-12 (observed: 2e-13).
#[test]
fn decoupled_symmetric_car_is_two_modal_quarter_car_designs() {
    let mut p = HalfCarParams::DEFAULT;
    let a = 1.35;
    p.front_distance = a;
    p.rear_distance = a;
    p.pitch_inertia = p.sprung_mass * a * a;
    p.rear_suspension_stiffness = p.front_suspension_stiffness;
    p.rear_suspension_damping = p.front_suspension_damping;
    p.rear_unsprung_mass = p.front_unsprung_mass;
    p.rear_tire_stiffness = p.front_tire_stiffness;
    p.front_tire_damping = 40.0;
    p.rear_tire_damping = 40.0;
    let w = HalfCarLqrWeights {
        base: LqrWeights {
            q_velocity: 20.0,
            ..LqrWeights::default()
        },
        q_pitch_acceleration: 2.0,
    };
    let corner = QuarterCarParams {
        sprung_mass: p.sprung_mass / 2.0,
        unsprung_mass: p.front_unsprung_mass,
        suspension_stiffness: p.front_suspension_stiffness,
        suspension_damping: p.front_suspension_damping,
        tire_stiffness: p.front_tire_stiffness,
        tire_damping: p.front_tire_damping,
    };
    let b = &w.base;
    let heave = LqrWeights {
        q_acceleration: b.q_acceleration,
        q_travel: 2.0 * b.q_travel,
        q_tire: 2.0 * b.q_tire,
        q_velocity: b.q_velocity,
        r: 2.0 * b.r,
    };
    let pitch = LqrWeights {
        q_acceleration: w.q_pitch_acceleration / (a * a),
        q_travel: 2.0 * b.q_travel,
        q_tire: 2.0 * b.q_tire,
        q_velocity: 0.0,
        r: 2.0 * b.r,
    };
    let ks = quarter_car_gain(&corner, &heave, TS).unwrap().gain;
    let kp = quarter_car_gain(&corner, &pitch, TS).unwrap().gain;
    let front = [
        ks[0],
        ks[1],
        a * kp[0],
        a * kp[1],
        (ks[2] + kp[2]) / 2.0,
        (ks[3] + kp[3]) / 2.0,
        (ks[2] - kp[2]) / 2.0,
        (ks[3] - kp[3]) / 2.0,
    ];
    let rear = [
        ks[0],
        ks[1],
        -a * kp[0],
        -a * kp[1],
        (ks[2] - kp[2]) / 2.0,
        (ks[3] - kp[3]) / 2.0,
        (ks[2] + kp[2]) / 2.0,
        (ks[3] + kp[3]) / 2.0,
    ];
    let want = gain_matrix(&[front, rear]);
    let got = gain_matrix(&half_car_gain(&p, &w, TS).unwrap().gain);
    assert!(rel(&got, &want) < 1e-10, "{:e}", rel(&got, &want));
}

/// `r = 0` is allowed when both acceleration weights are positive (`R = DᵀWD` positive
/// definite) and gives a stabilising gain; refused otherwise with the half car's reason.
#[test]
fn r_zero_needs_both_acceleration_weights() {
    let p = HalfCarParams::DEFAULT;
    let with = |qa: f64, qp: f64| HalfCarLqrWeights {
        base: LqrWeights {
            q_acceleration: qa,
            r: 0.0,
            ..LqrWeights::default()
        },
        q_pitch_acceleration: qp,
    };
    let d = half_car_gain(&p, &with(1.0, 1.0), TS).unwrap();
    assert!(d.closed_loop_spectral_radius < 1.0);
    for (qa, qp) in [(0.0, 1.0), (1.0, 0.0), (0.0, 0.0)] {
        assert_eq!(
            half_car_gain(&p, &with(qa, qp), TS),
            Err(LqrError::HalfCarNoInputWeight)
        );
    }
    let msg = LqrError::HalfCarNoInputWeight.to_string();
    assert!(msg.contains("q_pitch_acceleration") && msg.contains("r > 0"));
}

/// Bad weights, sample times and vehicles are refused, by name.
#[test]
fn bad_inputs_are_refused_by_name() {
    let p = HalfCarParams::DEFAULT;
    let good = HalfCarLqrWeights::default();
    assert_eq!(good.q_pitch_acceleration, 1.0);
    assert_eq!(good.base, LqrWeights::default());
    assert_eq!(HalfCarLqrWeights::from(LqrWeights::default()), good);
    for v in [-1.0, f64::NAN, f64::INFINITY] {
        let w = HalfCarLqrWeights {
            q_pitch_acceleration: v,
            ..good
        };
        assert!(matches!(
            half_car_gain(&p, &w, TS),
            Err(LqrError::InvalidWeight {
                name: "q_pitch_acceleration",
                ..
            })
        ));
    }
    type Field = fn(&mut LqrWeights) -> &mut f64;
    let fields: [(&str, Field); 5] = [
        ("q_acceleration", |w| &mut w.q_acceleration),
        ("q_travel", |w| &mut w.q_travel),
        ("q_tire", |w| &mut w.q_tire),
        ("q_velocity", |w| &mut w.q_velocity),
        ("r", |w| &mut w.r),
    ];
    for (name, field) in fields {
        let mut w = good;
        *field(&mut w.base) = -0.5;
        assert_eq!(
            half_car_gain(&p, &w, TS),
            Err(LqrError::InvalidWeight { name, value: -0.5 })
        );
    }
    assert_eq!(
        half_car_gain(&p, &good, 0.0),
        Err(LqrError::InvalidSampleTime(0.0))
    );
    let mut bad = p;
    bad.pitch_inertia = 0.0;
    assert_eq!(
        half_car_gain(&bad, &good, TS),
        Err(LqrError::Vehicle(ModelError::NotPositive("pitch_inertia")))
    );
}
