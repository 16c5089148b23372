//! The DARE solver against known solutions, and the quarter-car LQR design against
//! independent computations.
//!
//! Truth used here:
//! - scalar DAREs in closed form (the positive root of a quadratic), with and without a
//!   cross term (derivation in [`scalar_dare_with_cross_term_matches_the_hand_derived_root`]);
//! - exact solutions of the DAREX benchmark collection: P. Benner, A. J. Laub,
//!   V. Mehrmann, "A collection of benchmark examples for the numerical solution of
//!   algebraic Riccati equations II: discrete-time case", Tech. Report SPC 95_23,
//!   TU Chemnitz-Zwickau, 1995 (examples 1, 5, 13, 15);
//! - an independent method: the Riccati difference equation iterated from `P = 0` to
//!   convergence ([`riccati_iteration`]), written from the DARE with its cross term
//!   directly (no cross-term removal, no doubling);
//! - the cost itself: `x_0ᵀ·P·x_0` against the sum `Σ zᵀWz + r·c²` along the simulated
//!   closed loop, with `z` computed from the model's own functions.

use nalgebra::{DMatrix, DVector};
use ridelab_design::{
    dare, dare_with, quarter_car_gain, quarter_car_gain_with, zoh, DareOptions, LqrError,
    LqrWeights, QuarterCarLqrProblem,
};
use ridelab_model::{QuarterCar, QuarterCarParams};

fn m(rows: usize, cols: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, data)
}

fn s(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

/// Positive root of `α·P² + β·P + γ = 0` with `γ < 0 < α` (one positive, one negative
/// root), in the cancellation-free form.
fn positive_root(alpha: f64, beta: f64, gamma: f64) -> f64 {
    let disc = (beta * beta - 4.0 * alpha * gamma).sqrt();
    if beta <= 0.0 {
        (-beta + disc) / (2.0 * alpha)
    } else {
        -2.0 * gamma / (beta + disc)
    }
}

/// The Riccati difference equation
/// `P_{j+1} = ΦᵀP_jΦ − (ΦᵀP_jΓ + N)(R + ΓᵀP_jΓ)⁻¹(ΓᵀP_jΦ + Nᵀ) + Q` from `P_0 = 0`,
/// until the relative change is below `1e-15` (or 10⁶ steps); returns `(P, K)`.
fn riccati_iteration(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let gain = |p: &DMatrix<f64>| {
        let s = r + gamma.transpose() * p * gamma;
        s.try_inverse().unwrap() * (gamma.transpose() * p * phi + n.transpose())
    };
    let mut p = DMatrix::zeros(phi.nrows(), phi.ncols());
    for _ in 0..1_000_000 {
        let l = phi.transpose() * &p * gamma + n;
        let next = phi.transpose() * &p * phi - &l * gain(&p) + q;
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).norm();
        let size = next.norm();
        p = next;
        if change <= 1e-15 * size {
            let k = gain(&p);
            return (p, k);
        }
    }
    panic!("the Riccati iteration did not converge");
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------- scalar, closed form

/// `x+ = a·x + b·u`, cost `q·x² + r·u²`: `P = a²P − a²b²P²/(r + b²P) + q`, i.e.
/// `b²P² + (r(1 − a²) − q·b²)·P − q·r = 0`; the stabilising solution is the positive
/// root, `K = a·b·P/(r + b²P)`. Tolerance `1e-13` relative: the solver reaches a few ulps
/// (its stopping change is `1e-12` and the convergence quadratic), the closed form is
/// cancellation-free.
#[test]
fn scalar_dare_matches_the_closed_form_root() {
    for &(a, b, q, r) in &[
        (0.5, 1.0, 1.0, 1.0),
        (1.2, 0.5, 2.0, 1.0),
        (-1.5, 2.0, 0.3, 4.0),
        (0.999, 1e-3, 1.0, 1e-2),
        (3.0, 1.0, 1e-4, 1e3),
    ] {
        let sol = dare(&s(a), &s(b), &s(q), &s(r), &s(0.0)).unwrap();
        let p = positive_root(b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let k = a * b * p / (r + b * b * p);
        let (ps, ks) = (sol.p[(0, 0)], sol.gain[(0, 0)]);
        assert!((ps - p).abs() <= 1e-13 * p, "a={a}: P {ps} vs {p}");
        assert!((ks - k).abs() <= 1e-13 * k.abs(), "a={a}: K {ks} vs {k}");
        assert!((sol.closed_loop_spectral_radius - (a - b * k).abs()).abs() <= 1e-14);
        assert!(sol.closed_loop_spectral_radius < 1.0);
        assert!(sol.residual <= 1e-15, "residual {}", sol.residual);
    }
}

/// With a cross term, cost `q·x² + 2n·x·u + r·u²` (`q·r > n²`): the DARE
/// `P = a²P − (a·b·P + n)²/(r + b²P) + q` multiplied out by `(r + b²P)`:
///
/// ```text
/// (P(1 − a²) − q)(r + b²P) + (a·b·P + n)² = 0
/// b²P² + (r(1 − a²) − q·b² + 2a·b·n)·P − (q·r − n²) = 0
/// ```
///
/// (the `P²` terms: `(1 − a²)b² + a²b² = b²`). The constant is negative, so the positive
/// root is the only PSD solution; `K = (a·b·P + n)/(r + b²P)`. The solver removes the
/// cross term first (`ã = a − b·n/r`, `q̃ = q − n²/r`), so this checks that step against
/// a derivation that does not. Tolerance `1e-13` relative, as above.
#[test]
fn scalar_dare_with_cross_term_matches_the_hand_derived_root() {
    for &(a, b, q, r, n) in &[
        (1.2, 0.5, 2.0, 1.0, 0.3),
        (1.2, 0.5, 2.0, 1.0, -0.3),
        (0.9, -2.0, 1.0, 0.5, 0.7),
        (-0.4, 1.0, 5.0, 0.2, -0.99),
    ] {
        assert!(q * r > n * n);
        let sol = dare(&s(a), &s(b), &s(q), &s(r), &s(n)).unwrap();
        let p = positive_root(
            b * b,
            r * (1.0 - a * a) - q * b * b + 2.0 * a * b * n,
            -(q * r - n * n),
        );
        let k = (a * b * p + n) / (r + b * b * p);
        let (ps, ks) = (sol.p[(0, 0)], sol.gain[(0, 0)]);
        assert!((ps - p).abs() <= 1e-13 * p, "n={n}: P {ps} vs {p}");
        assert!((ks - k).abs() <= 1e-13 * k.abs(), "n={n}: K {ks} vs {k}");
        assert!((a - b * k).abs() < 1.0);
        assert!((sol.closed_loop_spectral_radius - (a - b * k).abs()).abs() <= 1e-14);
    }
}

// ---------------------------------------------------------------- DAREX, exact solutions

/// DAREX example 1 (after Van Dooren 1981): `A = [[4, 3], [−4.5, −3.5]]` (eigenvalues 1
/// and −0.5: one on the unit circle), `B = [1, −1]ᵀ`, `Q = [[9, 6], [6, 4]]` (rank 1),
/// `R = 1`; exact `X = (1 + √5)/2 · Q`. Tolerance `1e-12` relative (Frobenius).
#[test]
fn darex_1_published_solution() {
    let a = m(2, 2, &[4.0, 3.0, -4.5, -3.5]);
    let b = m(2, 1, &[1.0, -1.0]);
    let q = m(2, 2, &[9.0, 6.0, 6.0, 4.0]);
    let sol = dare(&a, &b, &q, &s(1.0), &DMatrix::zeros(2, 1)).unwrap();
    let x = &q * ((1.0 + 5f64.sqrt()) / 2.0);
    assert!(rel(&sol.p, &x) <= 1e-12, "{}", sol.p);
    assert!(sol.residual <= 1e-14);
    let closed = &a - &b * &sol.gain;
    assert!(spectral_radius(&closed) < 1.0);
    assert!((spectral_radius(&closed) - sol.closed_loop_spectral_radius).abs() <= 1e-14);
}

/// DAREX example 5: `A = [[0, 1], [0, 0]]`, `B = [0, 1]ᵀ`, `Q = [[1, 2], [2, 4]]`,
/// `R = 1`; exact `X = [[1, 2], [2, 2 + √5]]`. Tolerance `1e-13` relative.
#[test]
fn darex_5_published_solution() {
    let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let q = m(2, 2, &[1.0, 2.0, 2.0, 4.0]);
    let sol = dare(&a, &b, &q, &s(1.0), &DMatrix::zeros(2, 1)).unwrap();
    let x = m(2, 2, &[1.0, 2.0, 2.0, 2.0 + 5f64.sqrt()]);
    assert!(rel(&sol.p, &x) <= 1e-13, "{}", sol.p);
}

/// DAREX example 13 (3 states, 3 inputs): `U = I − (2/3)·1·1ᵀ`, `A = U·diag(0, 1, 3)·U`,
/// `B = I`, `R = Q = d·I`; exact `X = d·U·diag(1, (1 + √5)/2, (9 + √85)/2)·U`. `d = 1`
/// and the benchmark's default `d = 10⁶` (a scaling test). Tolerance `1e-12` relative.
#[test]
fn darex_13_published_solution_three_inputs() {
    let u = DMatrix::<f64>::identity(3, 3) - DMatrix::from_element(3, 3, 2.0 / 3.0);
    let a = &u * DMatrix::from_diagonal(&DVector::from_row_slice(&[0.0, 1.0, 3.0])) * &u;
    let b = DMatrix::<f64>::identity(3, 3);
    for d in [1.0, 1e6] {
        let q = DMatrix::<f64>::identity(3, 3) * d;
        let sol = dare(&a, &b, &q, &q, &DMatrix::zeros(3, 3)).unwrap();
        let x =
            &u * DMatrix::from_diagonal(&DVector::from_row_slice(&[
                1.0,
                (1.0 + 5f64.sqrt()) / 2.0,
                (9.0 + 85f64.sqrt()) / 2.0,
            ])) * &u
                * d;
        assert!(rel(&sol.p, &x) <= 1e-12, "d = {d}: {}", sol.p);
        assert_eq!(sol.gain.shape(), (3, 3));
    }
}

/// DAREX example 15 (size `n`): the shift `A = superdiag(1)`, `B = e_n`, `Q = I`,
/// `R = 1`; exact `X = diag(1, 2, …, n)`. `n = 40` exercises the general size (the
/// iteration ends in about `log2 n` doublings, `A` being nilpotent). Tolerance `1e-13`.
#[test]
fn darex_15_published_solution_forty_states() {
    let n = 40;
    let a = DMatrix::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = DMatrix::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
    let sol = dare(
        &a,
        &b,
        &DMatrix::identity(n, n),
        &s(1.0),
        &DMatrix::zeros(n, 1),
    )
    .unwrap();
    let x = DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| (i + 1) as f64));
    assert!(rel(&sol.p, &x) <= 1e-13);
    assert!(sol.iterations <= 8, "{} iterations", sol.iterations);
}

/// DAREX example 10 (6 states, 2 inputs, cross term `S = CᵀD`, `R = I + DᵀD`): no
/// closed form; against the independent Riccati iteration. Tolerance `1e-11` relative:
/// both methods are accurate to ~1e-14, the iteration stops at a change of 1e-15.
#[test]
fn darex_10_cross_term_two_inputs_matches_riccati_iteration() {
    let shift = m(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let mut a = DMatrix::zeros(6, 6);
    a.view_mut((0, 0), (3, 3)).copy_from(&shift);
    a.view_mut((3, 3), (3, 3)).copy_from(&shift);
    let mut b = DMatrix::zeros(6, 2);
    b[(2, 0)] = 1.0;
    b[(5, 1)] = 1.0;
    let c = m(
        2,
        6,
        &[1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0],
    );
    let d = m(2, 2, &[1.0, 0.0, 1.0, 0.0]);
    let q = c.transpose() * &c;
    let r = DMatrix::identity(2, 2) + d.transpose() * &d;
    let n = c.transpose() * &d;
    let sol = dare(&a, &b, &q, &r, &n).unwrap();
    let (p, k) = riccati_iteration(&a, &b, &q, &r, &n);
    assert!(rel(&sol.p, &p) <= 1e-11, "{} vs {}", sol.p, p);
    assert!(rel(&sol.gain, &k) <= 1e-11);
    assert!(sol.residual <= 1e-14);
    assert!(spectral_radius(&(&a - &b * &sol.gain)) < 1.0);
}

// ---------------------------------------------------------------- quarter car

const TS: f64 = 1e-3;

/// The paper's vehicle (ms 2.45, mus 1, ks 900, bs 7.5, kt 2500, bt 5) at Ts = 1 ms with
/// the default weights: the gain, pinned, and every acceptance check.
///
/// `K` was computed by this solver and agrees with the independent Riccati iteration
/// below to ~1e-12; the pinned tolerance is `1e-9` relative so that a different but
/// correct rounding (another nalgebra version, another CPU) still passes.
#[test]
fn paper_quarter_car_gain_is_stable_and_accurate() {
    let d = quarter_car_gain(&QuarterCarParams::PAPER, &LqrWeights::default(), TS).unwrap();
    let pinned = [
        -582.867_726_406_536_5,
        26.915_239_484_444_53,
        742.312_773_970_768_7,
        2.035_949_572_580_740_6,
    ];
    for (k, p) in d.gain.iter().zip(pinned) {
        assert!((k - p).abs() <= 1e-9 * p.abs(), "K = {:?}", d.gain);
    }
    // Residual: 1e-13 relative (reached ~1e-16; the solver's own acceptance is 1e-9).
    assert!(d.residual <= 1e-13, "residual {}", d.residual);
    // P symmetric (exactly: the solver symmetrises) and positive definite (all states
    // are weighted: ys − yus and yus, hence ys, and their rates through the dynamics).
    let p = DMatrix::from_fn(4, 4, |i, j| d.riccati[i][j]);
    assert_eq!(p, p.transpose());
    assert!(p.clone().symmetric_eigenvalues().min() > 0.0);
    // The closed loop, recomputed here from the problem's matrices and the design's gain.
    let prob =
        QuarterCarLqrProblem::new(&QuarterCarParams::PAPER, &LqrWeights::default(), TS).unwrap();
    let k = DMatrix::from_row_slice(1, 4, &d.gain);
    let rho = spectral_radius(&(&prob.phi - &prob.gamma * &k));
    assert!(rho < 1.0);
    assert!((rho - d.closed_loop_spectral_radius).abs() <= 1e-14);
}

/// The gain with the solver tolerance tightened to 0 (iterate until the iterate stops
/// changing) is the default one to `1e-9` relative, and so is the independent Riccati
/// iteration's (~2600 steps). Measured agreement ~1e-12; `1e-9` is the design accuracy
/// asked of the solver.
#[test]
fn paper_quarter_car_gain_is_converged_and_matches_riccati_iteration() {
    let v = QuarterCarParams::PAPER;
    let w = LqrWeights::default();
    let loose = quarter_car_gain(&v, &w, TS).unwrap();
    let tight = quarter_car_gain_with(
        &v,
        &w,
        TS,
        &DareOptions {
            tolerance: 0.0,
            max_iterations: 200,
            ..DareOptions::default()
        },
    )
    .unwrap();
    let prob = QuarterCarLqrProblem::new(&v, &w, TS).unwrap();
    let (p_it, k_it) = riccati_iteration(&prob.phi, &prob.gamma, &prob.q, &prob.r, &prob.n);
    for j in 0..4 {
        let k = loose.gain[j];
        assert!((tight.gain[j] - k).abs() <= 1e-9 * k.abs(), "{j}");
        assert!((k_it[(0, j)] - k).abs() <= 1e-9 * k.abs(), "{j}: {}", k_it);
    }
    let p = DMatrix::from_fn(4, 4, |i, j| loose.riccati[i][j]);
    assert!(rel(&p, &p_it) <= 1e-9);
}

/// `x_0ᵀ·P·x_0` is the cost of the closed loop from `x_0`: the sum of
/// `zᵀWz + r·c²` along `x_{k+1} = Φx_k + Γc_k`, `c_k = −K·x_k`, with `z` built from the
/// model (`QuarterCar::sprung_acceleration` for `ÿs`), not from `Q, N, R`. This checks
/// `Q = CᵀWC`, `N = CᵀWD`, `R = DᵀWD + r` against the cost they stand for. 20 000 steps:
/// the neglected tail is `O(ρ^40000)` with `ρ ≈ 0.994`, i.e. nothing. Tolerance `1e-9`
/// relative (summation of 2·10⁴ positive terms).
#[test]
fn riccati_solution_is_the_cost_of_the_closed_loop() {
    let v = QuarterCarParams::PAPER;
    let w = LqrWeights {
        q_velocity: 30.0, // exercise every weight
        ..LqrWeights::default()
    };
    let car = QuarterCar::new(v).unwrap();
    let d = quarter_car_gain(&v, &w, TS).unwrap();
    let prob = QuarterCarLqrProblem::new(&v, &w, TS).unwrap();
    for x0 in [[0.01, 0.0, 0.0, 0.0], [0.0, -0.2, 0.003, 0.5]] {
        let mut x = DVector::from_row_slice(&x0);
        let mut cost = 0.0;
        for _ in 0..20_000 {
            let xs = [x[0], x[1], x[2], x[3]];
            let c = -(0..4).map(|j| d.gain[j] * xs[j]).sum::<f64>();
            let z = [
                car.sprung_acceleration(&xs, c, 0.0),
                xs[0] - xs[2],
                xs[2],
                xs[1],
            ];
            cost += w.q_acceleration * z[0] * z[0]
                + w.q_travel * z[1] * z[1]
                + w.q_tire * z[2] * z[2]
                + w.q_velocity * z[3] * z[3]
                + w.r * c * c;
            x = &prob.phi * &x + &prob.gamma * c;
        }
        let x0v = DVector::from_row_slice(&x0);
        let p = DMatrix::from_fn(4, 4, |i, j| d.riccati[i][j]);
        let predicted = (x0v.transpose() * &p * &x0v)[(0, 0)];
        assert!(
            (cost - predicted).abs() <= 1e-9 * predicted,
            "{cost} vs {predicted}"
        );
    }
}

/// The ZOH of the quarter car satisfies `A·Γ = (Φ − I)·b` (from
/// `∫₀^Ts e^{As} ds·A = e^{A·Ts} − I`; an identity the Van Loan computation does not
/// use), and `Φ` equals `e^{A·Ts}` computed alone. Tolerance `1e-13` relative to `‖b‖·Ts`
/// and `1e-14` on `Φ` (O(1) entries; a few ulps).
#[test]
fn quarter_car_zoh_is_consistent() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let lm = car.linear_model();
    let a = DMatrix::from_fn(4, 4, |i, j| lm.a[i][j]);
    let b = DMatrix::from_fn(4, 1, |i, _| lm.b_force[i]);
    let (phi, gamma) = zoh(&a, &b, TS).unwrap();
    let lhs = &a * &gamma;
    let rhs = (&phi - DMatrix::identity(4, 4)) * &b;
    assert!((&lhs - &rhs).norm() <= 1e-13 * b.norm());
    assert!((&phi - (&a * TS).exp()).amax() <= 1e-14);
}

/// `J` is homogeneous in the weights: scaling all five by 7 scales `P` by 7 and leaves
/// `K`. And `r = 0` is accepted with `q_acceleration > 0` (`R = q_acceleration/ms²`).
/// Tolerance `1e-11` relative (two independent solves).
#[test]
fn weights_are_relative_and_r_may_be_zero_with_acceleration_weight() {
    let v = QuarterCarParams::PAPER;
    let w = LqrWeights::default();
    let w7 = LqrWeights {
        q_acceleration: 7.0 * w.q_acceleration,
        q_travel: 7.0 * w.q_travel,
        q_tire: 7.0 * w.q_tire,
        q_velocity: 7.0 * w.q_velocity,
        r: 7.0 * w.r,
    };
    let (a, b) = (
        quarter_car_gain(&v, &w, TS).unwrap(),
        quarter_car_gain(&v, &w7, TS).unwrap(),
    );
    for j in 0..4 {
        assert!((a.gain[j] - b.gain[j]).abs() <= 1e-11 * a.gain[j].abs());
        assert!((7.0 * a.riccati[j][j] - b.riccati[j][j]).abs() <= 1e-11 * b.riccati[j][j]);
    }
    let r0 = quarter_car_gain(&v, &LqrWeights { r: 0.0, ..w }, TS).unwrap();
    assert!(r0.closed_loop_spectral_radius < 1.0);
    assert!(r0.residual <= 1e-12);
}

// ---------------------------------------------------------------- refusals

#[test]
fn no_input_weight_is_refused_with_a_clear_message() {
    let w = LqrWeights {
        q_acceleration: 0.0,
        q_travel: 0.0,
        q_tire: 0.0,
        q_velocity: 0.0,
        r: 0.0,
    };
    let e = quarter_car_gain(&QuarterCarParams::PAPER, &w, TS).unwrap_err();
    assert_eq!(e, LqrError::NoInputWeight);
    let msg = e.to_string();
    assert!(msg.contains("give no solution"), "{msg}");
    assert!(msg.contains("r > 0"), "{msg}");
    // the general solver refuses R = 0 too
    let e = dare(&s(0.5), &s(1.0), &s(1.0), &s(0.0), &s(0.0)).unwrap_err();
    assert_eq!(e, LqrError::InputWeightNotPositiveDefinite);
    assert!(e.to_string().contains("r must be > 0"));
}

/// An undamped car (`bs = bt = 0`) has its modes on the unit circle; with no state
/// weighted (`r > 0`) the optimum is `K = 0`, the closed loop stays marginal, and there
/// is no stabilising solution: refused, naming detectability.
#[test]
fn undetectable_marginal_modes_are_refused() {
    let v = QuarterCarParams {
        suspension_damping: 0.0,
        tire_damping: 0.0,
        ..QuarterCarParams::PAPER
    };
    let w = LqrWeights {
        q_acceleration: 0.0,
        q_travel: 0.0,
        q_tire: 0.0,
        q_velocity: 0.0,
        r: 1.0,
    };
    let e = quarter_car_gain(&v, &w, TS).unwrap_err();
    assert!(
        matches!(e, LqrError::NotStabilising { spectral_radius } if (spectral_radius - 1.0).abs() < 1e-9),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(msg.contains("no stabilising solution"), "{msg}");
    assert!(msg.contains("detectability"), "{msg}");
    // weighting the travel and the wheel makes it detectable, and it is solved
    let ok = quarter_car_gain(
        &v,
        &LqrWeights {
            q_travel: 1e4,
            q_tire: 2.5e4,
            ..w
        },
        TS,
    )
    .unwrap();
    assert!(ok.closed_loop_spectral_radius < 1.0);
}

/// An unstable mode the cost does not see (`x+ = 2x + u`, `q = 0`): the minimal cost
/// is 0 with `u = 0`, so the iteration finds `P = 0`, whose closed loop is unstable —
/// refused. (A stabilising solution `P = 3` exists, but it is not the optimum.)
#[test]
fn unweighted_unstable_mode_is_refused() {
    let e = dare(&s(2.0), &s(1.0), &s(0.0), &s(1.0), &s(0.0)).unwrap_err();
    assert_eq!(
        e,
        LqrError::NotStabilising {
            spectral_radius: 2.0
        }
    );
}

/// An unstable mode the input cannot move but the cost weighs (`Φ = diag(2, 0.5)`,
/// `Γ = [0, 1]ᵀ`, `Q = I`): the cost is infinite, the iteration overflows — refused.
#[test]
fn unstabilisable_weighted_mode_is_refused() {
    let e = dare(
        &m(2, 2, &[2.0, 0.0, 0.0, 0.5]),
        &m(2, 1, &[0.0, 1.0]),
        &DMatrix::identity(2, 2),
        &s(1.0),
        &DMatrix::zeros(2, 1),
    )
    .unwrap_err();
    assert!(matches!(e, LqrError::Diverged { .. }), "{e:?}");
    assert!(e.to_string().contains("stabilisable"));
}

#[test]
fn bad_weights_and_inputs_are_refused_by_name() {
    let v = QuarterCarParams::PAPER;
    for (name, w) in [
        (
            "q_travel",
            LqrWeights {
                q_travel: -1.0,
                ..LqrWeights::default()
            },
        ),
        (
            "r",
            LqrWeights {
                r: f64::NAN,
                ..LqrWeights::default()
            },
        ),
        (
            "q_acceleration",
            LqrWeights {
                q_acceleration: f64::INFINITY,
                ..LqrWeights::default()
            },
        ),
    ] {
        let e = quarter_car_gain(&v, &w, TS).unwrap_err();
        assert!(matches!(e, LqrError::InvalidWeight { name: n, .. } if n == name));
        assert!(e.to_string().contains(&format!("`{name}`")), "{e}");
    }
    assert_eq!(
        quarter_car_gain(&v, &LqrWeights::default(), -1e-3),
        Err(LqrError::InvalidSampleTime(-1e-3))
    );
    let bad = QuarterCarParams {
        sprung_mass: 0.0,
        ..v
    };
    assert!(matches!(
        quarter_car_gain(&bad, &LqrWeights::default(), TS),
        Err(LqrError::Vehicle(_))
    ));
    // an indefinite cost
    assert!(matches!(
        dare(&s(0.5), &s(1.0), &s(1.0), &s(1.0), &s(2.0)),
        Err(LqrError::CostNotPositiveSemidefinite { .. })
    ));
    // an asymmetric Q, a wrong shape
    assert_eq!(
        dare(
            &DMatrix::identity(2, 2),
            &m(2, 1, &[0.0, 1.0]),
            &m(2, 2, &[1.0, 0.5, 0.0, 1.0]),
            &s(1.0),
            &DMatrix::zeros(2, 1)
        ),
        Err(LqrError::NotSymmetric("Q"))
    );
    assert!(matches!(
        dare(&s(0.5), &s(1.0), &s(1.0), &s(1.0), &DMatrix::zeros(2, 1)),
        Err(LqrError::Dimensions(_))
    ));
    // the iteration cap is honoured
    assert!(matches!(
        dare_with(
            &s(0.999_999),
            &s(1e-3),
            &s(1.0),
            &s(1.0),
            &s(0.0),
            &DareOptions {
                max_iterations: 2,
                ..DareOptions::default()
            }
        ),
        Err(LqrError::NoConvergence { iterations: 2, .. })
    ));
}
