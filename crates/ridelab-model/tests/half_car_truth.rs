//! The half car (docs/model.md §14) against truth written independently of the model:
//!
//! - the equations of motion written out here, term by term, at random states and inputs;
//! - the decoupling theorem: with `I = ms·a·b` the body's mass matrix in corner
//!   coordinates is diagonal and the half car is exactly two quarter cars (docs/model.md §1)
//!   of corner masses `ms·b/(a+b)` and `ms·a/(a+b)`, built here from `QuarterCar`;
//! - the undamped modes: closed-form roots of `det(K − ω²M) = 0` for the 2-DOF cases, and
//!   the symmetric eigenproblem of `M^{-1/2}·K·M^{-1/2}` for the 4-DOF car with `M`, `K`
//!   written out by hand, against the eigenvalues of `A` (a general real Schur form);
//! - the recorded outputs written out from §14's formulas.
//!
//! Tolerances: a linear map evaluated two ways differs by rounding only, a few ulps of the
//! largest term summed; "1e-12 relative" below is relative to that largest term (`scale`),
//! so that a result that cancels to near zero is still held to the terms' rounding.
//! Eigenvalues of the non-symmetric `A` are accurate to about `ε·‖A‖·κ` (κ the
//! eigenvector condition), hence the looser 1e-9 there; each test says why.

use nalgebra::{Complex, DMatrix, Schur, SymmetricEigen};
use ridelab_model::half_car::{
    DISTURBANCE, FA_FRONT, FA_REAR, FRONT, REAR, ROAD_FRONT, ROAD_REAR, THETA, THETA_DOT, Z, ZF,
    ZF_DOT, ZR, ZR_DOT, Z_DOT,
};
use ridelab_model::{
    ActuatorModel, HalfCar, HalfCarParams, HalfCarPlant, MimoPlant, ModelError, QuarterCar,
    QuarterCarParams,
};

/// SplitMix64: a small deterministic generator for test inputs, uniform in `[lo, hi)`.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }

    fn array<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        core::array::from_fn(|_| self.uniform(lo, hi))
    }
}

/// A general, asymmetric car with every damping non-zero, so no term of the equations can
/// hide behind a zero coefficient.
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

fn undamped(mut p: HalfCarParams) -> HalfCarParams {
    p.front_suspension_damping = 0.0;
    p.rear_suspension_damping = 0.0;
    p.front_tire_damping = 0.0;
    p.rear_tire_damping = 0.0;
    p
}

fn decoupled(mut p: HalfCarParams) -> HalfCarParams {
    p.pitch_inertia = p.sprung_mass * p.front_distance * p.rear_distance;
    p
}

/// §14's equations of motion, written out: `ẋ` and, per row, the largest magnitude of the
/// terms summed (the scale of its rounding). `f = [ff, fr]` the actuator forces (N).
fn equations_of_motion(
    p: &HalfCarParams,
    x: &[f64; 8],
    f: [f64; 2],
    y: [f64; 2],
    yd: [f64; 2],
) -> ([f64; 8], [f64; 8]) {
    let (a, b) = (p.front_distance, p.rear_distance);
    let (z, zd, th, thd, zf, zfd, zr, zrd) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
    let (zbf, zbfd) = (z + a * th, zd + a * thd);
    let (zbr, zbrd) = (z - b * th, zd - b * thd);
    let terms_f = [
        -p.front_suspension_stiffness * (zbf - zf),
        -p.front_suspension_damping * (zbfd - zfd),
        f[0],
    ];
    let terms_r = [
        -p.rear_suspension_stiffness * (zbr - zr),
        -p.rear_suspension_damping * (zbrd - zrd),
        f[1],
    ];
    let ff: f64 = terms_f.iter().sum();
    let fr: f64 = terms_r.iter().sum();
    let big = |t: &[f64]| t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // the suspension terms' own inputs (a·θ next to z) also round
    let sf = big(&terms_f).max(p.front_suspension_stiffness * (z.abs() + (a * th).abs()));
    let sr = big(&terms_r).max(p.rear_suspension_stiffness * (z.abs() + (b * th).abs()));
    let tire_f = [
        -p.front_tire_stiffness * (zf - y[0]),
        -p.front_tire_damping * (zfd - yd[0]),
    ];
    let tire_r = [
        -p.rear_tire_stiffness * (zr - y[1]),
        -p.rear_tire_damping * (zrd - yd[1]),
    ];
    let mf = p.front_unsprung_mass;
    let mr = p.rear_unsprung_mass;
    let xd = [
        zd,
        (ff + fr) / p.sprung_mass,
        thd,
        (a * ff - b * fr) / p.pitch_inertia,
        zfd,
        (-ff + tire_f[0] + tire_f[1]) / mf,
        zrd,
        (-fr + tire_r[0] + tire_r[1]) / mr,
    ];
    let scale = [
        zd.abs(),
        (sf + sr) / p.sprung_mass,
        thd.abs(),
        (a * sf + b * sr) / p.pitch_inertia,
        zfd.abs(),
        sf.max(big(&tire_f))
            .max(p.front_tire_stiffness * y[0].abs())
            / mf,
        zrd.abs(),
        sr.max(big(&tire_r)).max(p.rear_tire_stiffness * y[1].abs()) / mr,
    ];
    (xd, scale)
}

fn assert_close(got: f64, want: f64, scale: f64, tol: f64, what: &str) {
    let err = (got - want).abs();
    assert!(
        err <= tol * scale.max(want.abs()),
        "{what}: got {got:e}, want {want:e}, error {err:e} > {tol:e}·{:e}",
        scale.max(want.abs())
    );
}

fn dm<const N: usize>(a: &[[f64; N]; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| a[i][j])
}

/// Positive roots `ω` (rad/s) of `α·s² + β·s + γ = 0` in `s = ω²` (`α, γ > 0 > β`, two
/// positive roots), ascending, by the cancellation-free quadratic formula.
fn quadratic_frequencies(alpha: f64, beta: f64, gamma: f64) -> [f64; 2] {
    let disc = (beta * beta - 4.0 * alpha * gamma).sqrt();
    let big = (-beta + disc) / (2.0 * alpha);
    let small = gamma / (alpha * big);
    [small.sqrt(), big.sqrt()]
}

/// The undamped 2-DOF quarter car's frequencies (rad/s): `det(K − ω²M) = 0` with
/// `M = diag(ms, mus)`, `K = [[ks, −ks], [−ks, ks + kt]]`, i.e.
/// `ms·mus·ω⁴ − (ks·mus + (ks + kt)·ms)·ω² + ks·kt = 0`.
fn quarter_car_frequencies(q: &QuarterCarParams) -> [f64; 2] {
    let (m1, m2, ks, kt) = (
        q.sprung_mass,
        q.unsprung_mass,
        q.suspension_stiffness,
        q.tire_stiffness,
    );
    quadratic_frequencies(m1 * m2, -(ks * m2 + (ks + kt) * m1), ks * kt)
}

/// `M` and `K` of the undamped half car in `(z, θ, zf, zr)`, by hand from the potential
/// `½ksf(z + aθ − zf)² + ½ksr(z − bθ − zr)² + ½ktf·zf² + ½ktr·zr²`.
fn mass_and_stiffness(p: &HalfCarParams) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = (p.front_distance, p.rear_distance);
    let (kf, kr) = (p.front_suspension_stiffness, p.rear_suspension_stiffness);
    let (ktf, ktr) = (p.front_tire_stiffness, p.rear_tire_stiffness);
    let m = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[
        p.sprung_mass,
        p.pitch_inertia,
        p.front_unsprung_mass,
        p.rear_unsprung_mass,
    ]));
    #[rustfmt::skip]
    let k = DMatrix::from_row_slice(4, 4, &[
        kf + kr,          a * kf - b * kr,           -kf,      -kr,
        a * kf - b * kr,  a * a * kf + b * b * kr,   -a * kf,  b * kr,
        -kf,              -a * kf,                   kf + ktf, 0.0,
        -kr,              b * kr,                    0.0,      kr + ktr,
    ]);
    (m, k)
}

/// `ω` (rad/s, ascending) of `det(K − ω²M) = 0` from the symmetric eigenvalues of
/// `M^{-1/2}·K·M^{-1/2}` (M diagonal).
fn symmetric_frequencies(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let s = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (m[(i, i)] * m[(j, j)]).sqrt());
    let mut w: Vec<f64> = SymmetricEigen::new(s)
        .eigenvalues
        .iter()
        .map(|l| l.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// The eigenvalues of `A` (general real Schur form), computed as those of `A + σ·I` less
/// `σ`, `σ = √max|A_ij|` (about the largest `|λ|`). The shift is needed by nalgebra 0.33's
/// Schur iteration, which decides that a subdiagonal entry is negligible relative to its
/// neighbouring *diagonal* entries only: the undamped cars' `A` has a zero diagonal, and
/// the unshifted iteration never deflates (it does not converge). The shift costs an
/// absolute error of `ε·σ`, far below the tolerances used.
fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let sigma = a.amax().sqrt();
    let n = a.nrows();
    Schur::try_new(a + DMatrix::identity(n, n) * sigma, f64::EPSILON, 100_000)
        .expect("the Schur iteration converges")
        .complex_eigenvalues()
        .iter()
        .map(|l| l - sigma)
        .collect()
}

/// The imaginary parts `> 0` of an undamped car's eigenvalues, ascending, after checking
/// that the real parts vanish to `tol` relative to `|λ|`.
fn oscillation_frequencies(eig: &[Complex<f64>], tol: f64) -> Vec<f64> {
    for l in eig {
        assert!(
            l.re.abs() <= tol * l.norm(),
            "undamped eigenvalue {l} not imaginary"
        );
    }
    let mut w: Vec<f64> = eig.iter().filter(|l| l.im > 0.0).map(|l| l.im).collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Every eigenvalue in `got` is within `tol·|λ|` of a distinct one in `want`.
fn assert_same_spectrum(got: &[Complex<f64>], want: &[Complex<f64>], tol: f64) {
    assert_eq!(got.len(), want.len());
    let mut free: Vec<Complex<f64>> = want.to_vec();
    for g in got {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, w)| (i, (g - w).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        assert!(d <= tol * g.norm(), "eigenvalue {g}: nearest is {} away", d);
        free.swap_remove(i);
    }
}

/// The plant's derivative at random states and inputs equals §14's equations written out,
/// for two cars (the defaults, with zero tire damping, and an asymmetric one with every
/// damping non-zero), both through the state-space data and through `HalfCar::derivative`.
/// Tolerance 1e-12 relative to the largest term summed: the same products, summed in
/// another order.
#[test]
fn derivative_matches_the_equations_of_motion() {
    let mut rng = Rng(1);
    for p in [HalfCarParams::DEFAULT, asymmetric()] {
        let car = HalfCar::new(p).unwrap();
        let plant = HalfCarPlant::from(car);
        let lp: MimoPlant<8, 2> = plant.linear::<8>().unwrap();
        assert_eq!(lp, car.linear_model());
        assert_eq!(lp.inputs.len(), 3);
        for _ in 0..200 {
            let mut x: [f64; 8] = rng.array(-0.05, 0.05);
            for i in [Z_DOT, THETA_DOT, ZF_DOT, ZR_DOT] {
                x[i] *= 20.0; // velocities up to 1 m/s (1 rad/s)
            }
            let u: [f64; 2] = rng.array(-500.0, 500.0);
            let d = rng.uniform(-50.0, 50.0);
            let y: [f64; 2] = rng.array(-0.05, 0.05);
            let yd: [f64; 2] = rng.array(-1.0, 1.0);
            let (want, scale) = equations_of_motion(&p, &x, [u[0] + d, u[1] + d], y, yd);
            let got = lp.derivative(&x, &u, &[y[0], y[1], d], &[yd[0], yd[1], 0.0]);
            let direct = car.derivative(&x, &[u[0] + d, u[1] + d], &y, &yd);
            for i in 0..8 {
                assert_close(
                    got[i],
                    want[i],
                    scale[i],
                    1e-12,
                    &format!("state-space row {i}"),
                );
                assert_close(
                    direct[i],
                    want[i],
                    scale[i],
                    1e-12,
                    &format!("derivative row {i}"),
                );
            }
        }
        // the disturbance's value vector is the sum of the two command columns
        for i in 0..8 {
            assert_eq!(
                lp.inputs[DISTURBANCE].value[i],
                lp.commands[FRONT][i] + lp.commands[REAR][i]
            );
            assert_eq!(lp.inputs[DISTURBANCE].rate[i], 0.0);
        }
        // each road enters its own wheel only
        assert!(lp.inputs[ROAD_FRONT]
            .value
            .iter()
            .enumerate()
            .all(|(i, v)| (i == ZF_DOT) == (*v != 0.0)));
        assert!(lp.inputs[ROAD_REAR]
            .value
            .iter()
            .enumerate()
            .all(|(i, v)| (i == ZR_DOT) == (*v != 0.0)));
    }
}

/// First-order actuators: the masses feel `fai + d` (the equations written out, 1e-12
/// relative to the terms as above) and `ḟai = (ūi − fai)/τ` (exact up to one rounding of
/// each of `ūi/τ` and `fai/τ`: 1e-12 relative to `|ūi|/τ + |fai|/τ`).
#[test]
fn first_order_actuators_add_two_lag_states() {
    let mut rng = Rng(2);
    let p = asymmetric();
    let car = HalfCar::new(p).unwrap();
    let tau = 0.005;
    let plant = HalfCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: tau }).unwrap();
    assert_eq!(plant.states(), 10);
    assert!(plant.linear::<8>().is_none());
    assert!(HalfCarPlant::from(car).linear::<10>().is_none());
    assert!(plant.output_matrices::<8>().is_none());
    let lp = plant.linear::<10>().unwrap();
    for _ in 0..100 {
        let mut x: [f64; 10] = rng.array(-0.05, 0.05);
        x[FA_FRONT] = rng.uniform(-800.0, 800.0);
        x[FA_REAR] = rng.uniform(-800.0, 800.0);
        let u: [f64; 2] = rng.array(-500.0, 500.0);
        let d = rng.uniform(-50.0, 50.0);
        let y: [f64; 2] = rng.array(-0.05, 0.05);
        let yd: [f64; 2] = rng.array(-1.0, 1.0);
        let x8: [f64; 8] = core::array::from_fn(|i| x[i]);
        let (want, scale) = equations_of_motion(&p, &x8, [x[FA_FRONT] + d, x[FA_REAR] + d], y, yd);
        let got = lp.derivative(&x, &u, &[y[0], y[1], d], &[yd[0], yd[1], 0.0]);
        for i in 0..8 {
            assert_close(got[i], want[i], scale[i], 1e-12, &format!("row {i}"));
        }
        for (lag, ui) in [(FA_FRONT, u[0]), (FA_REAR, u[1])] {
            let want = (ui - x[lag]) / tau;
            assert_close(
                got[lag],
                want,
                (ui.abs() + x[lag].abs()) / tau,
                1e-12,
                "lag",
            );
        }
    }
    assert_eq!(
        HalfCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: 0.0 }),
        Err(ModelError::NotPositive("time_constant"))
    );
    assert_eq!(
        HalfCarPlant::new(
            car,
            ActuatorModel::FirstOrder {
                time_constant: f64::NAN
            }
        ),
        Err(ModelError::NotFinite("time_constant"))
    );
}

/// The corner coordinates `x_c = T·x = [zbf, żbf, zf, żf, zbr, żbr, zr, żr]` and their
/// inverse, written out here from `zbf = z + aθ`, `zbr = z − bθ`.
fn corner_transform(p: &HalfCarParams) -> (DMatrix<f64>, DMatrix<f64>) {
    let (a, b) = (p.front_distance, p.rear_distance);
    let l = a + b;
    let mut t = DMatrix::zeros(8, 8);
    let mut ti = DMatrix::zeros(8, 8);
    for (d, (row_f, row_r)) in [(0, (0, 4)), (1, (1, 5))] {
        // d = 0: displacements, d = 1: rates
        t[(row_f, Z + d)] = 1.0;
        t[(row_f, THETA + d)] = a;
        t[(row_r, Z + d)] = 1.0;
        t[(row_r, THETA + d)] = -b;
        ti[(Z + d, row_f)] = b / l;
        ti[(Z + d, row_r)] = a / l;
        ti[(THETA + d, row_f)] = 1.0 / l;
        ti[(THETA + d, row_r)] = -1.0 / l;
    }
    for (c, s) in [(2, ZF), (3, ZF_DOT), (6, ZR), (7, ZR_DOT)] {
        t[(c, s)] = 1.0;
        ti[(s, c)] = 1.0;
    }
    (t, ti)
}

/// The decoupling theorem: with `I = ms·a·b`, `T·A·T⁻¹` is block-diagonal with the two
/// quarter cars' `A` (corner masses `ms·b/(a+b)`, `ms·a/(a+b)`), and the command, road and
/// disturbance columns map to the quarter cars' force and road vectors. Tolerance: each
/// entry within 1e-12 of the largest entry of its row of the quarter-car matrix (the
/// transformed entries are sums of products whose cancellations — the off-diagonal blocks
/// are exactly zero — leave rounding of that size).
#[test]
fn decoupled_half_car_is_two_quarter_cars() {
    for base in [HalfCarParams::DEFAULT, asymmetric()] {
        let p = decoupled(base);
        let car = HalfCar::new(p).unwrap();
        let l = p.front_distance + p.rear_distance;
        let quarter = |ms: f64, mus, ks, bs, kt, bt| QuarterCarParams {
            sprung_mass: ms,
            unsprung_mass: mus,
            suspension_stiffness: ks,
            suspension_damping: bs,
            tire_stiffness: kt,
            tire_damping: bt,
        };
        let qf = quarter(
            p.sprung_mass * p.rear_distance / l,
            p.front_unsprung_mass,
            p.front_suspension_stiffness,
            p.front_suspension_damping,
            p.front_tire_stiffness,
            p.front_tire_damping,
        );
        let qr = quarter(
            p.sprung_mass * p.front_distance / l,
            p.rear_unsprung_mass,
            p.rear_suspension_stiffness,
            p.rear_suspension_damping,
            p.rear_tire_stiffness,
            p.rear_tire_damping,
        );
        assert_eq!(car.corner_quarter_cars(), [qf, qr]);
        let mf = QuarterCar::new(qf).unwrap().linear_model();
        let mr = QuarterCar::new(qr).unwrap().linear_model();
        let (t, ti) = corner_transform(&p);
        assert!((&t * &ti - DMatrix::identity(8, 8)).amax() < 1e-15);
        let lp = car.linear_model();
        let ac = &t * dm(&lp.a) * &ti;
        let mut want = DMatrix::zeros(8, 8);
        want.view_mut((0, 0), (4, 4)).copy_from(&dm(&mf.a));
        want.view_mut((4, 4), (4, 4)).copy_from(&dm(&mr.a));
        for i in 0..8 {
            let scale = want.row(i).amax().max(1.0);
            for j in 0..8 {
                assert_close(
                    ac[(i, j)],
                    want[(i, j)],
                    scale,
                    1e-12,
                    &format!("TAT⁻¹ ({i},{j})"),
                );
            }
        }
        let col = |v: &[f64; 8]| &t * nalgebra::DVector::from_row_slice(v);
        let stack = |top: [f64; 4], bottom: [f64; 4]| {
            nalgebra::DVector::from_iterator(8, top.into_iter().chain(bottom))
        };
        let checks = [
            (
                "front command",
                col(&lp.commands[FRONT]),
                stack(mf.b_force, [0.0; 4]),
            ),
            (
                "rear command",
                col(&lp.commands[REAR]),
                stack([0.0; 4], mr.b_force),
            ),
            (
                "front road",
                col(&lp.inputs[ROAD_FRONT].value),
                stack(mf.e_height, [0.0; 4]),
            ),
            (
                "front road rate",
                col(&lp.inputs[ROAD_FRONT].rate),
                stack(mf.e_rate, [0.0; 4]),
            ),
            (
                "rear road",
                col(&lp.inputs[ROAD_REAR].value),
                stack([0.0; 4], mr.e_height),
            ),
            (
                "rear road rate",
                col(&lp.inputs[ROAD_REAR].rate),
                stack([0.0; 4], mr.e_rate),
            ),
            (
                "disturbance",
                col(&lp.inputs[DISTURBANCE].value),
                stack(mf.b_force, mr.b_force),
            ),
        ];
        for (what, got, want) in checks {
            let scale = want.amax().max(1e-300);
            for i in 0..8 {
                assert_close(got[i], want[i], scale, 1e-12, &format!("{what} row {i}"));
            }
        }
    }
}

/// In the decoupled case the half car's eigenvalues are the two quarter cars': undamped,
/// the closed-form roots of each quarter car's `det(K − ω²M) = 0`; damped, the numerical
/// eigenvalues of the two 4×4 quarter-car matrices. Tolerance 1e-9 relative to `|λ|`:
/// eigenvalues of a non-symmetric matrix from a Schur form carry `ε·‖A‖·κ` (‖A‖ ≈ 5·10³
/// s⁻² against |λ| ≥ 7 s⁻¹ for the slowest mode).
#[test]
fn decoupled_modes_are_the_quarter_cars_modes() {
    for base in [HalfCarParams::DEFAULT, asymmetric()] {
        // undamped: closed form
        let p = decoupled(undamped(base));
        let car = HalfCar::new(p).unwrap();
        let [qf, qr] = car.corner_quarter_cars();
        let mut want: Vec<f64> = quarter_car_frequencies(&qf)
            .into_iter()
            .chain(quarter_car_frequencies(&qr))
            .collect();
        want.sort_by(f64::total_cmp);
        let got = oscillation_frequencies(&eigenvalues(&dm(&car.linear_model().a)), 1e-9);
        assert_eq!(got.len(), 4);
        for (g, w) in got.iter().zip(&want) {
            assert_close(*g, *w, *w, 1e-9, "undamped decoupled frequency");
        }
        // damped: the union of the quarter cars' spectra
        let p = decoupled(base);
        let car = HalfCar::new(p).unwrap();
        let [qf, qr] = car.corner_quarter_cars();
        let union: Vec<Complex<f64>> = [qf, qr]
            .iter()
            .flat_map(|q| eigenvalues(&dm(&QuarterCar::new(*q).unwrap().linear_model().a)))
            .collect();
        assert_same_spectrum(&eigenvalues(&dm(&car.linear_model().a)), &union, 1e-9);
    }
}

/// The coupled undamped car (the defaults have `I = 1222 ≠ ms·a·b = 1345.5 kg·m²`, and the
/// asymmetric car too): `A`'s eigenvalues are `±i·ω` with `ω²` the four roots of the
/// quartic `det(K − ω²M) = 0`, `M = diag(ms, I, mf, mr)` and `K` written out by hand,
/// computed by the symmetric eigenproblem of `M^{-1/2}·K·M^{-1/2}` (backward stable:
/// `ω²` to `ε·‖K‖/m`). Tolerance 1e-9 relative on `ω`, as for the decoupled modes. The
/// quartic is also checked directly: `det(K − ω²M)` vanishes at each `ω` to 1e-9 of the
/// product of its diagonal's magnitudes.
#[test]
fn coupled_undamped_modes_are_the_four_dof_frequencies() {
    for base in [HalfCarParams::DEFAULT, asymmetric()] {
        let p = undamped(base);
        assert!(
            (p.pitch_inertia - p.sprung_mass * p.front_distance * p.rear_distance).abs() > 50.0
        );
        let car = HalfCar::new(p).unwrap();
        let (m, k) = mass_and_stiffness(&p);
        let want = symmetric_frequencies(&m, &k);
        let got = oscillation_frequencies(&eigenvalues(&dm(&car.linear_model().a)), 1e-9);
        assert_eq!(got.len(), 4);
        for (g, w) in got.iter().zip(&want) {
            assert_close(*g, *w, *w, 1e-9, "coupled frequency");
            let km = &k - &m * (w * w);
            let size: f64 = (0..4)
                .map(|i| k[(i, i)].abs() + m[(i, i)] * w * w)
                .product();
            assert!(
                km.determinant().abs() <= 1e-9 * size,
                "det(K − ω²M) at ω = {w}"
            );
        }
        // the coupling is real: the half car's modes are not the corner quarter cars'
        let [qf, qr] = car.corner_quarter_cars();
        let body_low = quarter_car_frequencies(&qf)[0].min(quarter_car_frequencies(&qr)[0]);
        assert!((got[0] - body_low).abs() > 1e-3 * body_low);
    }
}

/// The rigid-tire limit: with `kt = 10¹⁰ N/m` the two body modes tend to those of the body
/// on its two suspension springs, `ms·I·ω⁴ − (ms·K₂₂ + I·K₁₁)·ω² + (K₁₁K₂₂ − K₁₂²) = 0`
/// with `K₁₁ = ksf + ksr`, `K₁₂ = a·ksf − b·ksr`, `K₂₂ = a²ksf + b²ksr` (closed form).
/// Through the tires in series each spring is `ks·kt/(ks + kt)`, `ω²` moves by at most
/// `ks/kt ≈ 2.4·10⁻⁶` relative, so `ω` agrees to 3e-6 (the 4-DOF symmetric frequencies)
/// and to 3e-6 also from `A`'s eigenvalues (their rounding, `ε·‖A‖ ≈ 6·10⁻⁸ s⁻¹`, adds
/// about 10⁻⁸ relative at 6 rad/s). With `a·ksf = b·ksr` the body's heave and pitch
/// separate: `ω² = (ksf + ksr)/ms` and `(a²ksf + b²ksr)/I`.
#[test]
fn rigid_tire_limit_is_the_body_on_two_springs() {
    let balanced = {
        let mut p = HalfCarParams::DEFAULT;
        p.rear_suspension_stiffness =
            p.front_distance * p.front_suspension_stiffness / p.rear_distance;
        p
    };
    for base in [HalfCarParams::DEFAULT, asymmetric(), balanced] {
        let mut p = undamped(base);
        p.front_tire_stiffness = 1e10;
        p.rear_tire_stiffness = 1e10;
        let (a, b) = (p.front_distance, p.rear_distance);
        let (kf, kr) = (p.front_suspension_stiffness, p.rear_suspension_stiffness);
        let (k11, k12, k22) = (kf + kr, a * kf - b * kr, a * a * kf + b * b * kr);
        let (ms, inertia) = (p.sprung_mass, p.pitch_inertia);
        let want = quadratic_frequencies(
            ms * inertia,
            -(ms * k22 + inertia * k11),
            k11 * k22 - k12 * k12,
        );
        let (m, k) = mass_and_stiffness(&p);
        let four_dof = symmetric_frequencies(&m, &k);
        let car = HalfCar::new(p).unwrap();
        let from_a = oscillation_frequencies(&eigenvalues(&dm(&car.linear_model().a)), 1e-9);
        for i in 0..2 {
            assert_close(
                four_dof[i],
                want[i],
                want[i],
                3e-6,
                "rigid-tire body mode (4-DOF)",
            );
            assert_close(
                from_a[i],
                want[i],
                want[i],
                3e-6,
                "rigid-tire body mode (A)",
            );
        }
        if k12 == 0.0 {
            let mut separate = [(k11 / ms).sqrt(), (k22 / inertia).sqrt()];
            separate.sort_by(f64::total_cmp);
            for i in 0..2 {
                assert_close(want[i], separate[i], separate[i], 1e-14, "heave/pitch");
            }
        }
    }
    assert_eq!(
        balanced.front_distance * balanced.front_suspension_stiffness,
        balanced.rear_distance * balanced.rear_suspension_stiffness
    );
}

/// The output rows equal §14's recorded signals written out, for both actuators:
/// `z̈ = (Ff + Fr)/ms`, `θ̈ = (a·Ff − b·Fr)/I` with `Fi = −ksi(zbi − zi) − bsi(żbi − żi) + fi`,
/// `fi = ūi + d` (ideal) or `fai + d` (first order), `travel_i = zbi − zi`,
/// `tire_force_i = kti(zi − yi)`. Tolerance 1e-12 relative to the largest term. The
/// acceleration rows also equal the plant's own `ż`, `θ̇` derivative rows.
#[test]
fn output_rows_are_the_recorded_signals() {
    fn check<const N: usize>(plant: &HalfCarPlant, rng: &mut Rng) {
        let p = *plant.car().params();
        let rows = plant.output_matrices::<N>().unwrap();
        let names: Vec<&str> = rows.iter().map(|r| r.name).collect();
        assert_eq!(
            names,
            [
                "z_ddot",
                "theta_ddot",
                "travel_front",
                "travel_rear",
                "tire_force_front",
                "tire_force_rear"
            ]
        );
        let lp = plant.linear::<N>().unwrap();
        let (a, b) = (p.front_distance, p.rear_distance);
        for _ in 0..100 {
            let mut x: [f64; N] = rng.array(-0.05, 0.05);
            if N == 10 {
                x[FA_FRONT] = rng.uniform(-800.0, 800.0);
                x[FA_REAR] = rng.uniform(-800.0, 800.0);
            }
            let u: [f64; 2] = rng.array(-500.0, 500.0);
            let d = rng.uniform(-50.0, 50.0);
            let y: [f64; 2] = rng.array(-0.05, 0.05);
            let w = [y[0], y[1], d];
            let (ff, fr) = if N == 10 {
                (x[FA_FRONT] + d, x[FA_REAR] + d)
            } else {
                (u[0] + d, u[1] + d)
            };
            let x8: [f64; 8] = core::array::from_fn(|i| x[i]);
            let (want_xd, scale_xd) = equations_of_motion(&p, &x8, [ff, fr], y, [0.0; 2]);
            let (zbf, zbr) = (x[Z] + a * x[THETA], x[Z] - b * x[THETA]);
            let (zbfd, zbrd) = (x[Z_DOT] + a * x[THETA_DOT], x[Z_DOT] - b * x[THETA_DOT]);
            let big_f = -p.front_suspension_stiffness * (zbf - x[ZF])
                - p.front_suspension_damping * (zbfd - x[ZF_DOT])
                + ff;
            let big_r = -p.rear_suspension_stiffness * (zbr - x[ZR])
                - p.rear_suspension_damping * (zbrd - x[ZR_DOT])
                + fr;
            let want = [
                ((big_f + big_r) / p.sprung_mass, scale_xd[Z_DOT]),
                (
                    (a * big_f - b * big_r) / p.pitch_inertia,
                    scale_xd[THETA_DOT],
                ),
                (zbf - x[ZF], x[Z].abs() + (a * x[THETA]).abs() + x[ZF].abs()),
                (zbr - x[ZR], x[Z].abs() + (b * x[THETA]).abs() + x[ZR].abs()),
                (
                    p.front_tire_stiffness * (x[ZF] - y[0]),
                    p.front_tire_stiffness * (x[ZF].abs() + y[0].abs()),
                ),
                (
                    p.rear_tire_stiffness * (x[ZR] - y[1]),
                    p.rear_tire_stiffness * (x[ZR].abs() + y[1].abs()),
                ),
            ];
            for (row, (value, scale)) in rows.iter().zip(want) {
                assert_close(row.evaluate(&x, &u, &w), value, scale, 1e-12, row.name);
            }
            let xd = lp.derivative(&x, &u, &w, &[0.0; 3]);
            assert_close(
                rows[0].evaluate(&x, &u, &w),
                xd[Z_DOT],
                scale_xd[Z_DOT],
                1e-12,
                "z̈ = ż'",
            );
            assert_close(xd[Z_DOT], want_xd[Z_DOT], scale_xd[Z_DOT], 1e-12, "ż'");
            assert_close(
                rows[1].evaluate(&x, &u, &w),
                xd[THETA_DOT],
                scale_xd[THETA_DOT],
                1e-12,
                "θ̈ = θ̇'",
            );
        }
    }
    let mut rng = Rng(3);
    for p in [HalfCarParams::DEFAULT, asymmetric()] {
        let car = HalfCar::new(p).unwrap();
        check::<8>(&HalfCarPlant::from(car), &mut rng);
        let fo = HalfCarPlant::new(
            car,
            ActuatorModel::FirstOrder {
                time_constant: 0.005,
            },
        )
        .unwrap();
        check::<10>(&fo, &mut rng);
        // ideal: the commands in D; first order: in the lag states' columns of C
        let ideal = HalfCarPlant::from(car).output_matrices::<8>().unwrap();
        assert_eq!(ideal[0].command, [1.0 / p.sprung_mass; 2]);
        let lag = fo.output_matrices::<10>().unwrap();
        assert_eq!(lag[0].command, [0.0; 2]);
        assert_eq!(lag[0].state[FA_FRONT], 1.0 / p.sprung_mass);
        assert_eq!(lag[1].state[FA_REAR], -p.rear_distance / p.pitch_inertia);
    }
}

/// The corner maps and the rest state: `corners` and `state_from_corners` are inverse
/// (to 1e-15 relative: one division by `a + b`), `rest_state(yf0, yr0)` puts each corner
/// and wheel on its road with every spring at its static length, so `ẋ` there is zero to
/// the rounding of `zbi − yi0` (1e-15 m) times the stiffnesses over the masses.
#[test]
fn corner_maps_and_rest_state() {
    let mut rng = Rng(4);
    let p = asymmetric();
    let car = HalfCar::new(p).unwrap();
    let (a, b) = (p.front_distance, p.rear_distance);
    for _ in 0..100 {
        let x: [f64; 8] = rng.array(-0.1, 0.1);
        let [cf, cr] = car.corners(&x);
        assert_eq!(
            cf,
            [
                x[Z] + a * x[THETA],
                x[Z_DOT] + a * x[THETA_DOT],
                x[ZF],
                x[ZF_DOT]
            ]
        );
        assert_eq!(
            cr,
            [
                x[Z] - b * x[THETA],
                x[Z_DOT] - b * x[THETA_DOT],
                x[ZR],
                x[ZR_DOT]
            ]
        );
        let back = car.state_from_corners(&cf, &cr);
        for i in 0..8 {
            assert_close(back[i], x[i], 0.1, 1e-14, "corner round trip");
        }
    }
    let [mcf, mcr] = car.corner_masses();
    assert_close(
        mcf,
        p.sprung_mass * b / (a + b),
        p.sprung_mass,
        1e-15,
        "front corner mass",
    );
    assert_close(
        mcr,
        p.sprung_mass * a / (a + b),
        p.sprung_mass,
        1e-15,
        "rear corner mass",
    );
    assert_close(
        mcf + mcr,
        p.sprung_mass,
        p.sprung_mass,
        1e-15,
        "corner masses",
    );
    let (yf0, yr0) = (0.031, -0.012);
    let x0 = car.rest_state(yf0, yr0);
    let [cf, cr] = car.corners(&x0);
    assert_close(cf[0], yf0, 0.05, 1e-15, "zbf at rest");
    assert_close(cr[0], yr0, 0.05, 1e-15, "zbr at rest");
    assert_eq!((cf[1], cf[2], cf[3]), (0.0, yf0, 0.0));
    assert_eq!((cr[1], cr[2], cr[3]), (0.0, yr0, 0.0));
    let xd = car.derivative(&x0, &[0.0; 2], &[yf0, yr0], &[0.0; 2]);
    for (i, v) in xd.iter().enumerate() {
        assert!(v.abs() <= 1e-10, "ẋ[{i}] = {v} at rest");
    }
    let fo = HalfCarPlant::new(
        car,
        ActuatorModel::FirstOrder {
            time_constant: 0.01,
        },
    )
    .unwrap();
    let x10: [f64; 10] = fo.rest_state(yf0, yr0);
    assert_eq!(&x10[..8], &x0[..]);
    assert_eq!(&x10[8..], &[0.0, 0.0]);
}

/// The wheelbase and the rear road's delay `τ = (a + b)/V`; a speed that is not finite and
/// `> 0` is refused by name.
#[test]
fn wheelbase_and_rear_delay() {
    let car = HalfCar::new(HalfCarParams::DEFAULT).unwrap();
    assert_eq!(car.wheelbase(), 1.3 + 1.5);
    assert_close(
        car.rear_delay(20.0).unwrap(),
        2.8 / 20.0,
        0.14,
        1e-15,
        "τ at 20 m/s",
    );
    assert_eq!(car.rear_delay(0.0), Err(ModelError::NotPositive("speed")));
    assert_eq!(car.rear_delay(-3.0), Err(ModelError::NotPositive("speed")));
    assert_eq!(
        car.rear_delay(f64::NAN),
        Err(ModelError::NotFinite("speed"))
    );
    assert_eq!(
        car.rear_delay(f64::INFINITY),
        Err(ModelError::NotFinite("speed"))
    );
}

/// Every key is validated and named: masses, inertia, distances and stiffnesses must be
/// `> 0`, dampings `≥ 0`, all finite.
#[test]
fn rejects_non_physical_parameters_by_key() {
    type Field = fn(&mut HalfCarParams) -> &mut f64;
    let strictly_positive: [(&str, Field); 10] = [
        ("sprung_mass", |p| &mut p.sprung_mass),
        ("pitch_inertia", |p| &mut p.pitch_inertia),
        ("front_distance", |p| &mut p.front_distance),
        ("rear_distance", |p| &mut p.rear_distance),
        ("front_suspension_stiffness", |p| {
            &mut p.front_suspension_stiffness
        }),
        ("rear_suspension_stiffness", |p| {
            &mut p.rear_suspension_stiffness
        }),
        ("front_unsprung_mass", |p| &mut p.front_unsprung_mass),
        ("rear_unsprung_mass", |p| &mut p.rear_unsprung_mass),
        ("front_tire_stiffness", |p| &mut p.front_tire_stiffness),
        ("rear_tire_stiffness", |p| &mut p.rear_tire_stiffness),
    ];
    let non_negative: [(&str, Field); 4] = [
        ("front_suspension_damping", |p| {
            &mut p.front_suspension_damping
        }),
        ("rear_suspension_damping", |p| {
            &mut p.rear_suspension_damping
        }),
        ("front_tire_damping", |p| &mut p.front_tire_damping),
        ("rear_tire_damping", |p| &mut p.rear_tire_damping),
    ];
    let with = |field: Field, v: f64| {
        let mut p = HalfCarParams::DEFAULT;
        *field(&mut p) = v;
        HalfCar::new(p)
    };
    for (name, field) in strictly_positive {
        assert_eq!(with(field, 0.0), Err(ModelError::NotPositive(name)));
        assert_eq!(with(field, -1.0), Err(ModelError::NotPositive(name)));
        assert_eq!(with(field, f64::NAN), Err(ModelError::NotFinite(name)));
        assert_eq!(with(field, f64::INFINITY), Err(ModelError::NotFinite(name)));
    }
    for (name, field) in non_negative {
        assert!(with(field, 0.0).is_ok());
        assert_eq!(with(field, -1.0), Err(ModelError::Negative(name)));
        assert_eq!(with(field, f64::NAN), Err(ModelError::NotFinite(name)));
    }
    assert_eq!(HalfCarParams::default(), HalfCarParams::DEFAULT);
    assert!(HalfCar::new(HalfCarParams::DEFAULT).is_ok());
}
