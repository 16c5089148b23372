//! The steady-state Kalman filter of the quarter car (`ridelab_design::kalman`) against
//! truth:
//! - the gain and `P⁻` against an independent algorithm: the time-varying filter's
//!   Riccati *recursion* iterated to its fixed point (not the doubling DARE);
//! - Van Loan's `Qd` against Simpson quadrature of its defining integral;
//! - the separation principle: the closed loop of plant, current estimator and LQR,
//!   built from their equations, has the eigenvalues of `Φ − ΓK` and of `(I − LC)Φ`;
//! - the covariance `P = (I − LC)P⁻` against the sample covariance of the error of
//!   `ridelab_control::Kalman` run on the discrete model driven by Gaussian noise of the
//!   model's covariances;
//! - the refusals.
#![allow(clippy::needless_range_loop)] // matrix algebra reads best with indices

use nalgebra::{Complex, DMatrix, Schur, SymmetricEigen};
use ridelab_control::Kalman;
use ridelab_design::{
    quarter_car_estimator_model, quarter_car_gain, road_velocity_intensity, steady_state_kalman,
    CarSignal, EstimatorModel, KalmanDesign, KalmanError, LqrWeights,
};
use ridelab_model::road::IsoClass;
use ridelab_model::{QuarterCar, QuarterCarParams};

use CarSignal::{SuspensionTravel, YsDdot, YsDot, YusDdot};

const TS: f64 = 1e-3;

/// The passenger car of the brief: 400 kg body, 40 kg wheel, no tire damping.
const PASSENGER: QuarterCarParams = QuarterCarParams {
    sprung_mass: 400.0,
    unsprung_mass: 40.0,
    suspension_stiffness: 20_000.0,
    suspension_damping: 1500.0,
    tire_stiffness: 180_000.0,
    tire_damping: 0.0,
};

fn cars() -> [(&'static str, QuarterCarParams); 2] {
    [("paper", QuarterCarParams::PAPER), ("passenger", PASSENGER)]
}

/// Noise standard deviations: 0.05 m/s² for accelerometers, 0.5 mm for the travel
/// sensor, 0.01 m/s for velocities.
fn noise_of(s: CarSignal) -> f64 {
    match s {
        YsDdot | YusDdot => 0.05,
        SuspensionTravel => 5e-4,
        CarSignal::YsDot | CarSignal::YusDot => 0.01,
    }
}

const SETS: [&[CarSignal]; 2] = [
    &[YsDdot, SuspensionTravel],
    &[YsDdot, SuspensionTravel, YusDdot],
];

/// ISO 8608 class C at 20 m/s.
fn intensity() -> f64 {
    road_velocity_intensity(IsoClass::C.gd_n0(), 20.0)
}

fn model(p: QuarterCarParams, signals: &[CarSignal]) -> EstimatorModel {
    model_at(p, signals, TS)
}

fn model_at(p: QuarterCarParams, signals: &[CarSignal], ts: f64) -> EstimatorModel {
    let noise: Vec<f64> = signals.iter().map(|s| noise_of(*s)).collect();
    quarter_car_estimator_model(
        &QuarterCar::new(p).unwrap(),
        signals,
        &noise,
        intensity(),
        ts,
    )
    .unwrap()
}

/// `max_ij |a_ij − b_ij| / √(b_ii·b_jj)`: the error of a covariance in units of its own
/// standard deviations, so that entries of different units (m², m²/s², …) and sizes
/// weigh alike.
fn covariance_error(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..b.nrows() {
        for j in 0..b.ncols() {
            let scale = (b[(i, i)] * b[(j, j)]).sqrt();
            worst = worst.max((a[(i, j)] - b[(i, j)]).abs() / scale);
        }
    }
    worst
}

type M4 = [[f64; 4]; 4];

fn array4(m: &DMatrix<f64>) -> M4 {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// `X = S⁻¹·B` for the symmetric positive definite `S` (`P×P`) and `B` (`P×4`), by
/// Cholesky (plain arrays: this runs ~10⁶ times in a debug build).
fn spd_solve<const P: usize>(s: &[[f64; P]; P], b: &[[f64; 4]; P]) -> [[f64; 4]; P] {
    let mut g = [[0.0; P]; P]; // S = G·Gᵀ, G lower triangular
    for i in 0..P {
        for j in 0..=i {
            let mut v = s[i][j];
            for k in 0..j {
                v -= g[i][k] * g[j][k];
            }
            g[i][j] = if i == j { v.sqrt() } else { v / g[j][j] };
        }
    }
    let mut x = *b;
    for col in 0..4 {
        for i in 0..P {
            let mut v = x[i][col];
            for k in 0..i {
                v -= g[i][k] * x[k][col];
            }
            x[i][col] = v / g[i][i];
        }
        for i in (0..P).rev() {
            let mut v = x[i][col];
            for k in i + 1..P {
                v -= g[k][i] * x[k][col];
            }
            x[i][col] = v / g[i][i];
        }
    }
    x
}

/// One step of the Riccati recursion of the time-varying Kalman filter,
/// `P⁻_{k+1} = Φ(P⁻_k − P⁻_kCᵀ(CP⁻_kCᵀ + R)⁻¹CP⁻_k)Φᵀ + Qd`, symmetrised; also returns
/// `S⁻¹·C·P⁻_k` (`Lᵀ` of the step).
fn riccati_step<const P: usize>(
    phi: &M4,
    qd: &M4,
    c: &[[f64; 4]; P],
    r: &[f64; P],
    p: &M4,
) -> (M4, [[f64; 4]; P]) {
    let cp: [[f64; 4]; P] =
        core::array::from_fn(|i| core::array::from_fn(|j| (0..4).map(|k| c[i][k] * p[k][j]).sum()));
    let s: [[f64; P]; P] = core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            (0..4).map(|k| cp[i][k] * c[j][k]).sum::<f64>() + if i == j { r[i] } else { 0.0 }
        })
    });
    let lt = spd_solve(&s, &cp);
    let post: M4 = core::array::from_fn(|i| {
        core::array::from_fn(|j| p[i][j] - (0..P).map(|k| cp[k][i] * lt[k][j]).sum::<f64>())
    });
    let fp: M4 = core::array::from_fn(|i| {
        core::array::from_fn(|j| (0..4).map(|k| phi[i][k] * post[k][j]).sum())
    });
    let next: M4 = core::array::from_fn(|i| {
        core::array::from_fn(|j| (0..4).map(|k| fp[i][k] * phi[j][k]).sum::<f64>() + qd[i][j])
    });
    let sym = core::array::from_fn(|i| core::array::from_fn(|j| 0.5 * (next[i][j] + next[j][i])));
    (sym, lt)
}

/// The Riccati recursion of [`riccati_step`] from `P⁻_0 = Qd` to its fixed point.
///
/// Stopping: the change of a step (in [`covariance_error`]'s units) decays
/// geometrically, as `ρ^{2k}` (`ρ` the error dynamics' spectral radius, up to 1 − 2e-5
/// here), down to a rounding floor of ~1e-14. Waiting for the change to be tiny is not
/// enough (the distance left is the change over `1 − ρ²`, up to 10⁴ times larger).
/// So the recursion measures its own rate: if it takes `T` steps to go from a change
/// of 1e-8 to 1e-12, it runs another `2T` steps (8 more decades of the geometric decay,
/// far below the floor), at most 5·10⁶ steps in all. Returns `(P⁻, L, steps)`.
fn riccati_recursion<const P: usize>(m: &EstimatorModel) -> (DMatrix<f64>, DMatrix<f64>, usize) {
    let phi = array4(&m.phi);
    let qd = array4(&m.qd);
    let c: [[f64; 4]; P] = core::array::from_fn(|i| core::array::from_fn(|j| m.c[(i, j)]));
    let r: [f64; P] = core::array::from_fn(|i| m.r[(i, i)]);
    let mut p = qd;
    let (mut k1, mut stop) = (None, None);
    for k in 1..=5_000_000 {
        let (next, _) = riccati_step(&phi, &qd, &c, &r, &p);
        let mut change = 0.0f64;
        for i in 0..4 {
            for j in 0..4 {
                change = change.max((next[i][j] - p[i][j]).abs() / (p[i][i] * p[j][j]).sqrt());
            }
        }
        p = next;
        if k1.is_none() && change < 1e-8 {
            k1 = Some(k);
        }
        if let (Some(k1), None) = (k1, stop) {
            if change < 1e-12 {
                stop = Some(k + 2 * (k - k1));
            }
        }
        if stop == Some(k) {
            let (_, lt) = riccati_step(&phi, &qd, &c, &r, &p);
            let pm = DMatrix::from_fn(4, 4, |i, j| p[i][j]);
            let l = DMatrix::from_fn(4, P, |i, j| lt[j][i]);
            return (pm, l, k);
        }
    }
    panic!("the Riccati recursion did not settle in 5·10⁶ steps");
}

/// `L` scaled to a dimensionless gain: `L_ij·√S_jj/√P⁻_ii` (state standard deviations
/// per innovation standard deviation), `S = CP⁻Cᵀ + R`.
fn scaled_gain(l: &DMatrix<f64>, p_prior: &DMatrix<f64>, m: &EstimatorModel) -> DMatrix<f64> {
    let s = &m.c * p_prior * m.c.transpose() + &m.r;
    DMatrix::from_fn(l.nrows(), l.ncols(), |i, j| {
        l[(i, j)] * s[(j, j)].sqrt() / p_prior[(i, i)].sqrt()
    })
}

/// Test 1. The doubling DARE's `P⁻` and `L` against the Riccati recursion's fixed point.
///
/// Both are fixed points of the same map reached by different routes. Tolerances, in
/// standard-deviation units ([`covariance_error`]; for `L`, the largest entry of
/// [`scaled_gain`]'s difference relative to its largest entry):
/// - `P⁻`: `1e-13/(1 − ρ²)`, `ρ` the estimator's spectral radius. The map contracts by
///   only `ρ²` per step along the slow error mode (`ρ = 1 − 2.2e-5` for the passenger
///   car: the road's rate integrates into the absolute body velocity, which the
///   accelerometers and the travel sensor see only through the tire), so a residual of
///   `δ` moves the fixed point by `~δ/(1 − ρ²)`. The SDA's solution has a residual of
///   ~1e-14 in these units (the recursion's, ~1e-16), hence its error, measured
///   4e-10 for the passenger car with three signals (tolerance 2.3e-9) and ≤ 1e-11
///   otherwise (tolerances ≥ 1.4e-10);
/// - `L`: 1e-9 (measured ≤ 2e-12: the gain hardly depends on the slow direction).
#[test]
fn gain_and_prior_covariance_match_the_riccati_recursion() {
    for (name, car) in cars() {
        for signals in SETS {
            let m = model(car, signals);
            let design = steady_state_kalman(&m).unwrap();
            let (p_rec, l_rec, steps) = match signals.len() {
                2 => riccati_recursion::<2>(&m),
                3 => riccati_recursion::<3>(&m),
                _ => unreachable!(),
            };
            let dp = covariance_error(&design.prior_covariance, &p_rec);
            let sl = scaled_gain(&l_rec, &p_rec, &m);
            let dl = (scaled_gain(&design.gain, &p_rec, &m) - &sl).amax() / sl.amax();
            println!(
                "{name} {signals:?}: {steps} recursion steps, ρ = {:.6}, ΔP⁻ = {dp:.2e}, \
                 ΔL = {dl:.2e}",
                design.spectral_radius
            );
            let tolerance = 1e-13 / (1.0 - design.spectral_radius.powi(2));
            assert!(
                dp <= tolerance,
                "{name} {signals:?}: P⁻ differs by {dp:e} > {tolerance:e}"
            );
            assert!(dl <= 1e-9, "{name} {signals:?}: L differs by {dl:e}");
            // and P = (I − LC)P⁻, symmetric, no larger than P⁻ on the diagonal
            let p_post = (DMatrix::identity(4, 4) - &design.gain * &m.c) * &design.prior_covariance;
            assert!(covariance_error(&design.covariance, &p_post) <= 1e-12);
            for i in 0..4 {
                assert!(design.covariance[(i, i)] <= design.prior_covariance[(i, i)]);
            }
        }
    }
}

/// Composite Simpson on `panels` (even) panels of `W·∫₀^Ts e^{As}EEᵀe^{Aᵀs} ds`, with
/// `e^{As}` evaluated at each node by its own exponential.
fn simpson_qd(car: &QuarterCar, w: f64, ts: f64, panels: usize) -> DMatrix<f64> {
    let lm = car.linear_model();
    let a = DMatrix::from_fn(4, 4, |i, j| lm.a[i][j]);
    let p = car.params();
    let e = DMatrix::from_column_slice(4, 1, &[-1.0, 0.0, -1.0, p.tire_damping / p.unsprung_mass]);
    let h = ts / panels as f64;
    let mut sum = DMatrix::<f64>::zeros(4, 4);
    for k in 0..=panels {
        let weight = if k == 0 || k == panels {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let v = (&a * (k as f64 * h)).exp() * &e;
        sum += &v * v.transpose() * weight;
    }
    sum * (w * h / 3.0)
}

/// Test 2. Van Loan's `Qd` against Simpson's rule with 2000 panels. Simpson's error is
/// `~(h·|λ|)⁴/180` relative with `h = Ts/2000 ≤ 5e-6 s` and `|λ| < 100 1/s` here, i.e.
/// `< 1e-15`, so the comparison is limited by rounding (measured 1e-14 to 7e-14): tolerance 1e-10 in standard-deviation units
/// ([`covariance_error`], which is strict for the small velocity entries, `O(Ts³)`
/// against the positions' `O(Ts)`). Also at `Ts = 10 ms`, where `Qd` is less
/// dominated by its first-order term `W·Ts·EEᵀ`.
#[test]
fn van_loan_qd_matches_quadrature() {
    for (name, p) in cars() {
        for ts in [TS, 1e-2] {
            let car = QuarterCar::new(p).unwrap();
            let m = quarter_car_estimator_model(&car, &[YsDdot], &[0.05], intensity(), ts).unwrap();
            let q = simpson_qd(&car, intensity(), ts, 2000);
            let err = covariance_error(&m.qd, &q);
            println!("{name}, Ts = {ts}: Qd vs Simpson {err:.2e}");
            assert!(err <= 1e-10, "{name}, Ts = {ts}: {err:e}");
            // Qd is a covariance: symmetric positive definite
            assert_eq!(m.qd, m.qd.transpose());
            assert!(SymmetricEigen::new(m.qd.clone()).eigenvalues.min() > 0.0);
        }
    }
}

fn eigenvalues(m: DMatrix<f64>) -> Vec<Complex<f64>> {
    Schur::new(m)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect()
}

/// Largest distance between the eigenvalues `got` and `want` when each of `want` takes
/// the nearest of `got` not yet taken (and the counts agree).
fn eigen_distance(got: &[Complex<f64>], want: &[Complex<f64>]) -> f64 {
    assert_eq!(got.len(), want.len());
    let mut free: Vec<Complex<f64>> = got.to_vec();
    let mut worst = 0.0f64;
    for w in want {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        worst = worst.max(d);
        free.swap_remove(i);
    }
    worst
}

/// Test 3. The separation principle. The loop's state is `z_k = (e_k, x̂_{k−1})`; each
/// quantity of one sample is written as a linear map of `z_k` (an `r×8` matrix) straight
/// from the equations of plant, filter and law (no noise):
/// `ū_{k−1} = −K·x̂_{k−1}`, `x̂⁻_k = Φx̂_{k−1} + Γū_{k−1}`, `y_k = Ce_k + Dū_{k−1}`,
/// `x̂_k = x̂⁻_k + L(y_k − Cx̂⁻_k − Dū_{k−1})`, `ū_k = −Kx̂_k`, `e_{k+1} = Φe_k + Γū_k`;
/// so `z_{k+1} = M·z_k`. `M`'s eigenvalues must be those of `Φ − ΓK` and `(I − LC)Φ`:
/// tolerance 1e-9 (eigenvalues of modulus ≤ 1; rounding perturbs them by
/// `~ε·‖M‖·condition`, measured 5e-15 to 4e-14).
#[test]
fn lqg_closed_loop_has_the_separated_eigenvalues() {
    for (name, car) in cars() {
        let k = quarter_car_gain(&car, &LqrWeights::default(), TS)
            .unwrap()
            .gain;
        let k = DMatrix::from_row_slice(1, 4, &k);
        for signals in SETS {
            let m = model(car, signals);
            let d = steady_state_kalman(&m).unwrap();
            let np = signals.len();
            // selectors of z = (e, x̂_prev)
            let mut sel_e = DMatrix::<f64>::zeros(4, 8);
            let mut sel_x = DMatrix::<f64>::zeros(4, 8);
            for i in 0..4 {
                sel_e[(i, i)] = 1.0;
                sel_x[(i, 4 + i)] = 1.0;
            }
            let u_prev = -&k * &sel_x; // 1×8
            let prior = &d.phi * &sel_x + &d.gamma * &u_prev; // 4×8
            let y = &d.c * &sel_e + &d.d * &u_prev; // p×8
            let innovation = &y - &d.c * &prior - &d.d * &u_prev;
            let estimate = &prior + &d.gain * innovation; // 4×8
            let u = -&k * &estimate;
            let e_next = &d.phi * &sel_e + &d.gamma * &u;
            let mut loop_m = DMatrix::<f64>::zeros(8, 8);
            loop_m.view_mut((0, 0), (4, 8)).copy_from(&e_next);
            loop_m.view_mut((4, 0), (4, 8)).copy_from(&estimate);
            let mut want = eigenvalues(&d.phi - &d.gamma * &k);
            let error_dynamics = (DMatrix::identity(4, 4) - &d.gain * &d.c) * &d.phi;
            let est = eigenvalues(error_dynamics);
            assert!(eigen_distance(&est, &d.estimator_eigenvalues) <= 1e-12);
            want.extend(est);
            let dist = eigen_distance(&eigenvalues(loop_m), &want);
            println!("{name} {signals:?} (p = {np}): eigenvalue distance {dist:.2e}");
            assert!(dist <= 1e-9, "{name} {signals:?}: {dist:e}");
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014) with Box–Muller normals, for this test only.
struct Rng {
    state: u64,
    spare: Option<f64>,
}

impl Rng {
    fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * (1.0 - self.uniform()).ln()).sqrt();
        let t = 2.0 * std::f64::consts::PI * self.uniform();
        self.spare = Some(r * t.sin());
        r * t.cos()
    }
}

/// A square root `S` of the symmetric positive semidefinite `q` (`S·Sᵀ = q`), by its
/// eigendecomposition (robust where `q` is nearly singular, as `Qd` is: `O(Ts)` and
/// `O(Ts³)` entries).
fn sqrt_psd(q: &DMatrix<f64>) -> DMatrix<f64> {
    let e = SymmetricEigen::new(q.clone());
    let mut s = e.eigenvectors.clone();
    for (j, l) in e.eigenvalues.iter().enumerate() {
        let r = l.max(0.0).sqrt();
        for i in 0..s.nrows() {
            s[(i, j)] *= r;
        }
    }
    s
}

/// Run `Kalman::update` on the discrete model itself, `e_{k+1} = Φe_k + Γū_k + w_k`,
/// `y_k = Ce_k + Dū_{k−1} + v_k`, `w ~ N(0, Qd)`, `v ~ N(0, R)`, from `e_0 = 0`, with a
/// known command `ū_k = 5 sin(2π·3 Hz·t_k) + 2 cos(2π·11 Hz·t_k)` (N; it cancels in the
/// error, but exercises `Γ` and `D`), and return the sample second moment
/// `(1/n)·Σ (e_k − x̂_k)_i²` over `n` samples after `burn_in` samples.
fn simulate_error<const P: usize>(
    m: &EstimatorModel,
    d: &KalmanDesign,
    seed: u64,
    burn_in: usize,
    n: usize,
) -> [f64; 4] {
    let a = d.arrays::<P>().unwrap();
    let mut filter = Kalman::<4, P>::new(a.phi, a.gamma, a.c, a.d, a.gain).unwrap();
    let sw = array4(&sqrt_psd(&m.qd));
    let sv: [f64; P] = core::array::from_fn(|j| m.r[(j, j)].sqrt());
    let mut rng = Rng::new(seed);
    let mut e = [0.0f64; 4];
    let mut u_prev = 0.0;
    let mut sum = [0.0; 4];
    let tau = 2.0 * std::f64::consts::PI;
    for k in 0..burn_in + n {
        let t = k as f64 * m.sample_time;
        let y: [f64; P] = core::array::from_fn(|j| {
            let mut s = a.d[j] * u_prev;
            for i in 0..4 {
                s += a.c[j][i] * e[i];
            }
            s + sv[j] * rng.normal()
        });
        let est = filter.update(&y);
        if k >= burn_in {
            for i in 0..4 {
                sum[i] += (e[i] - est[i]).powi(2);
            }
        }
        let u = 5.0 * (tau * 3.0 * t).sin() + 2.0 * (tau * 11.0 * t).cos();
        filter.set_command(u);
        let z: [f64; 4] = core::array::from_fn(|_| rng.normal());
        e = core::array::from_fn(|i| {
            let mut s = a.gamma[i] * u;
            for j in 0..4 {
                s += a.phi[i][j] * e[j] + sw[i][j] * z[j];
            }
            s
        });
        u_prev = u;
    }
    sum.map(|s| s / n as f64)
}

/// The standard deviation of the sample second moment `(1/n)·Σ_k ε_{k,i}²` of a
/// stationary zero-mean Gaussian AR(1) process `ε_k = F·ε_{k−1} + noise` of covariance
/// `P`, for each `i`. Its autocovariance is `C(τ) = F^τ·P` and (Isserlis)
/// `Cov(ε_{s,i}², ε_{t,i}²) = 2·C_ii(s − t)²`, so exactly
/// `Var = (2/n)·[P_ii² + 2·Σ_{τ=1}^{n−1} (1 − τ/n)·C_ii(τ)²]`; the sum stops once every
/// `|C_ii(τ)| < 1e-9·P_ii` (the rest is then below 1e-18 of the first term over
/// `1 − ρ²`).
fn second_moment_sd(f: &M4, p: &M4, n: usize) -> [f64; 4] {
    let mut g = *p;
    let mut var: [f64; 4] = core::array::from_fn(|i| p[i][i] * p[i][i]);
    for tau in 1..n {
        g = core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..4).map(|k| f[i][k] * g[k][j]).sum())
        });
        let w = 2.0 * (1.0 - tau as f64 / n as f64);
        for i in 0..4 {
            var[i] += w * g[i][i] * g[i][i];
        }
        if (0..4).all(|i| g[i][i].abs() < 1e-9 * p[i][i]) {
            break;
        }
    }
    var.map(|v| (2.0 * v / n as f64).sqrt())
}

/// Test 4. `P` against the sample covariance of the error of the runtime filter.
///
/// The error `ε_k = e_k − x̂_k` obeys `ε_k = F·ε_{k−1} + (I − LC)·w_{k−1} − L·v_k` with
/// `F = (I − LC)Φ`: it is correlated over `~1/(1 − ρ(F))` steps, so the i.i.d. standard
/// error would be far too small. The standard error used is the exact one of a
/// stationary Gaussian AR(1) process ([`second_moment_sd`], from `F` and `P`; a wrong
/// `P` would shift the sample by much more than it changes the SE). Each diagonal of
/// `P` must lie within 5 SE of the sample second moment over 10⁶ steps (a false alarm
/// at 5 SE has probability ~6e-7 per entry). The burn-in `15/(1 − ρ)` steps lets the
/// error's covariance settle from `ε_0 = 0` to `e^{−30}` of `P`.
///
/// The slow error mode (the absolute velocities, seen only through the tire: test 1)
/// makes the SE of `ẏs`, `ẏus` large at `Ts = 1 ms` with accelerometers and travel
/// alone (`1 − ρ = 2–5e-5`: 10⁶ steps are 20–50 correlation times). So the cases are: those
/// signal sets at `Ts = 10 ms` (same physics, `1 − ρ ≈ 1e-3`), the paper's car with all
/// three at 1 ms, and a set that sees a velocity (`ys_dot`, travel) at 1 ms, which mixes
/// fast; each SE must be under 10 % of `P` so that the check means something (printed:
/// SE 0.1–8 %).
#[test]
fn covariance_matches_the_simulated_error() {
    let cases: [(&str, QuarterCarParams, &[CarSignal], f64); 4] = [
        ("paper", QuarterCarParams::PAPER, SETS[0], 1e-2),
        ("paper", QuarterCarParams::PAPER, SETS[1], 1e-3),
        ("passenger", PASSENGER, SETS[1], 1e-2),
        ("passenger", PASSENGER, &[YsDot, SuspensionTravel], 1e-3),
    ];
    let n = 1_000_000;
    for (seed, (name, car, signals, ts)) in cases.into_iter().enumerate() {
        let m = model_at(car, signals, ts);
        let d = steady_state_kalman(&m).unwrap();
        let burn_in = (15.0 / (1.0 - d.spectral_radius)).ceil() as usize;
        let seed = seed as u64 + 1;
        let moments = match signals.len() {
            2 => simulate_error::<2>(&m, &d, seed, burn_in, n),
            3 => simulate_error::<3>(&m, &d, seed, burn_in, n),
            _ => unreachable!(),
        };
        let f = array4(&((DMatrix::identity(4, 4) - &d.gain * &m.c) * &m.phi));
        let sd = second_moment_sd(&f, &array4(&d.covariance), n);
        for i in 0..4 {
            let want = d.covariance[(i, i)];
            let z = (moments[i] - want) / sd[i];
            println!(
                "{name} {signals:?} Ts = {ts}, state {i}: P = {want:.4e}, sample {:.4e} \
                 ({z:+.2} SE; SE {:.2} % of P)",
                moments[i],
                100.0 * sd[i] / want
            );
            assert!(z.abs() <= 5.0, "{name} {signals:?} state {i}: {z} SE");
            assert!(
                sd[i] <= 0.1 * want,
                "{name} {signals:?} state {i}: SE too large"
            );
        }
    }
}

/// `ys_dot` alone: for a damped car on a stiff tire every mode is stable, so the pair
/// is detectable and the filter exists. With `kt = bt = 0` the car's height over the
/// road is an integrator (eigenvalue 1 of `Φ`, a Jordan block with the common
/// velocity), driven by the road and seen by no signal: refused, naming the signals.
#[test]
fn detectability() {
    let paper = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let m = quarter_car_estimator_model(&paper, &[YsDot], &[0.01], intensity(), TS).unwrap();
    let d = steady_state_kalman(&m).unwrap();
    assert!(d.spectral_radius < 1.0);

    let floating = QuarterCar::new(QuarterCarParams {
        tire_stiffness: 0.0,
        tire_damping: 0.0,
        ..QuarterCarParams::PAPER
    })
    .unwrap();
    for signals in [&[YsDot][..], &[YsDdot, SuspensionTravel, YusDdot][..]] {
        let noise = vec![0.05; signals.len()];
        let m = quarter_car_estimator_model(&floating, signals, &noise, intensity(), TS).unwrap();
        let err = steady_state_kalman(&m).unwrap_err();
        let text = err.to_string();
        println!("{text}");
        assert!(matches!(err, KalmanError::NotDetectable { .. }), "{err:?}");
        for s in signals {
            assert!(text.contains(s.name()), "{text}");
        }
        assert!(text.contains("do not observe the state"), "{text}");
    }
}

#[test]
fn refusals() {
    let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
    let w = intensity();
    let build = |s: &[CarSignal], n: &[f64], w: f64, ts: f64| {
        quarter_car_estimator_model(&car, s, n, w, ts)
    };
    assert_eq!(build(&[], &[], w, TS), Err(KalmanError::NoSignals));
    assert_eq!(
        build(&[YsDdot, SuspensionTravel, YsDdot], &[0.1; 3], w, TS),
        Err(KalmanError::DuplicateSignal(YsDdot))
    );
    assert_eq!(
        build(&[YsDdot, SuspensionTravel], &[0.1], w, TS),
        Err(KalmanError::NoiseLength {
            signals: 2,
            noise: 1
        })
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = build(&[YsDdot, SuspensionTravel], &[0.1, bad], w, TS).unwrap_err();
        assert!(
            matches!(err, KalmanError::InvalidNoise { signal: SuspensionTravel, value } if value.to_bits() == bad.to_bits()),
            "{err:?}"
        );
        assert!(matches!(
            build(&[YsDdot], &[0.1], bad, TS),
            Err(KalmanError::InvalidIntensity(_))
        ));
        assert!(matches!(
            build(&[YsDdot], &[0.1], w, bad),
            Err(KalmanError::InvalidSampleTime(_))
        ));
    }
    let text = build(&[YusDdot], &[0.0], w, TS).unwrap_err().to_string();
    assert!(text.contains("yus_ddot") && text.contains("m/s²"), "{text}");

    // a design of 2 signals asked for 3
    let d = steady_state_kalman(&model(QuarterCarParams::PAPER, SETS[0])).unwrap();
    assert_eq!(
        d.arrays::<3>().unwrap_err(),
        KalmanError::SignalCount {
            design: 2,
            asked: 3
        }
    );
    // a model edited into an inconsistent shape
    let mut m = model(QuarterCarParams::PAPER, SETS[0]);
    m.signals.pop();
    assert!(matches!(
        steady_state_kalman(&m),
        Err(KalmanError::Design(_))
    ));
    let mut m = model(QuarterCarParams::PAPER, SETS[0]);
    m.qd[(0, 0)] = f64::NAN;
    assert!(matches!(
        steady_state_kalman(&m),
        Err(KalmanError::Design(_))
    ));
}

/// `W = 2π²·n0²·Gd(n0)·V`, checked against the PSD it comes from: the one-sided PSD of
/// `ẏ0` at any temporal frequency, `(2πf)²·Gd(f/V)/V`, equals `2W` (to rounding).
#[test]
fn road_intensity_is_half_the_one_sided_rate_psd() {
    let (gd0, v) = (IsoClass::C.gd_n0(), 20.0);
    let w = road_velocity_intensity(gd0, v);
    for f in [0.5, 3.0, 40.0] {
        let n = f / v;
        let gd = gd0 * (n / 0.1f64).powi(-2);
        let one_sided = (2.0 * std::f64::consts::PI * f).powi(2) * gd / v;
        assert!((one_sided - 2.0 * w).abs() <= 1e-14 * one_sided);
    }
    assert!((w - 1.0106e-3).abs() < 1e-7, "{w}");
    // signal names round-trip
    for s in CarSignal::ALL {
        assert_eq!(CarSignal::parse(s.name()), Some(s));
    }
}
