//! The full car (SPEC §16) against truth written independently of the model:
//!
//! - the equations of motion written out here, term by term, at random states and inputs;
//! - the symmetric-car theorem: with equal left and right roads and the same commands left
//!   and right, `φ ≡ 0` and the full car is two half cars of half the body each
//!   (`HalfCar` with `sprung_mass/2`, `pitch_inertia/2`, the same axles), under the change
//!   of coordinates to the symmetric combination of left and right;
//! - the roll mode in the rigid-tire limit against the closed form of a body on four
//!   springs, and the 7-DOF undamped modes from `M`, `K` written out by hand;
//! - the recorded outputs written out from §16's formulas;
//! - the corner maps (round trip; least squares when the corners are inconsistent, against
//!   nalgebra's SVD solution), and the rest state against `K·q = forcing` solved by
//!   nalgebra with `K` written out by hand.
//!
//! Tolerances: a linear map evaluated two ways differs by rounding only, a few ulps of the
//! largest term summed; "1e-12 relative" below is relative to that largest term (`scale`),
//! so that a result that cancels to near zero is still held to the terms' rounding.
//! Eigenvalues of the non-symmetric `A` are accurate to about `ε·‖A‖·κ`, hence 1e-9 there;
//! each test says why.

use nalgebra::{Complex, DMatrix, DVector, Schur, SymmetricEigen};
use ridelab_model::full_car::{
    wheel, DISTURBANCE, FA_FL, FA_FR, FA_RR, FL, FR, PHI, PHI_DOT, RL, ROAD_FL, ROAD_FR, ROAD_RL,
    ROAD_RR, RR, THETA, THETA_DOT, Z, Z_DOT, Z_FL, Z_FR, Z_RL, Z_RR,
};
use ridelab_model::half_car;
use ridelab_model::{
    ActuatorModel, FullCar, FullCarParams, FullCarPlant, HalfCar, HalfCarParams, MimoPlant,
    ModelError,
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

/// A general car: front and rear different, unequal tracks, every damping non-zero, so no
/// term of the equations can hide behind a zero coefficient or a symmetry.
fn asymmetric() -> FullCarParams {
    FullCarParams {
        sprung_mass: 731.0,
        pitch_inertia: 1187.0,
        roll_inertia: 433.0,
        front_distance: 1.21,
        rear_distance: 1.63,
        front_track: 1.52,
        rear_track: 1.47,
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

fn undamped(mut p: FullCarParams) -> FullCarParams {
    p.front_suspension_damping = 0.0;
    p.rear_suspension_damping = 0.0;
    p.front_tire_damping = 0.0;
    p.rear_tire_damping = 0.0;
    p
}

/// One corner's values written out from the keys: `(x_i, y_i, k, c, m, kt, bt)`.
fn corner(p: &FullCarParams, i: usize) -> (f64, f64, f64, f64, f64, f64, f64) {
    let front = (
        p.front_suspension_stiffness,
        p.front_suspension_damping,
        p.front_unsprung_mass,
        p.front_tire_stiffness,
        p.front_tire_damping,
    );
    let rear = (
        p.rear_suspension_stiffness,
        p.rear_suspension_damping,
        p.rear_unsprung_mass,
        p.rear_tire_stiffness,
        p.rear_tire_damping,
    );
    let (x, y, v) = match i {
        0 => (p.front_distance, p.front_track / 2.0, front),
        1 => (p.front_distance, -p.front_track / 2.0, front),
        2 => (-p.rear_distance, p.rear_track / 2.0, rear),
        _ => (-p.rear_distance, -p.rear_track / 2.0, rear),
    };
    (x, y, v.0, v.1, v.2, v.3, v.4)
}

/// §16's equations of motion, written out: `ẋ` and, per row, the largest magnitude of the
/// terms summed (the scale of its rounding). `f` the actuator forces (N, corner order).
fn equations_of_motion(
    p: &FullCarParams,
    x: &[f64],
    f: [f64; 4],
    y: [f64; 4],
    yd: [f64; 4],
) -> ([f64; 14], [f64; 14]) {
    let (z, zd, th, thd, ph, phd) = (x[0], x[1], x[2], x[3], x[4], x[5]);
    let mut xd = [0.0; 14];
    let mut scale = [0.0; 14];
    let big = |t: &[f64]| t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut sum_f, mut sum_xf, mut sum_yf) = (0.0, 0.0, 0.0);
    let (mut s_f, mut s_xf, mut s_yf) = (0.0, 0.0, 0.0);
    for (i, fi) in f.iter().enumerate() {
        let (xi, yi, k, c, m, kt, bt) = corner(p, i);
        let (zi, zid) = (x[6 + 2 * i], x[7 + 2 * i]);
        let zb = z + xi * th + yi * ph;
        let zbd = zd + xi * thd + yi * phd;
        let terms = [-k * (zb - zi), -c * (zbd - zid), *fi];
        let force: f64 = terms.iter().sum();
        // the suspension terms' own inputs (x_i·θ, y_i·φ next to z) also round
        let s = big(&terms)
            .max(k * (z.abs() + (xi * th).abs() + (yi * ph).abs() + zi.abs()))
            .max(c * (zd.abs() + (xi * thd).abs() + (yi * phd).abs() + zid.abs()));
        sum_f += force;
        sum_xf += xi * force;
        sum_yf += yi * force;
        s_f += s;
        s_xf += xi.abs() * s;
        s_yf += yi.abs() * s;
        let tire = [-kt * (zi - y[i]), -bt * (zid - yd[i])];
        xd[6 + 2 * i] = zid;
        scale[6 + 2 * i] = zid.abs();
        xd[7 + 2 * i] = (-force + tire[0] + tire[1]) / m;
        scale[7 + 2 * i] = s
            .max(big(&tire))
            .max(kt * (zi.abs() + y[i].abs()))
            .max(bt * (zid.abs() + yd[i].abs()))
            / m;
    }
    xd[0] = zd;
    xd[1] = sum_f / p.sprung_mass;
    xd[2] = thd;
    xd[3] = sum_xf / p.pitch_inertia;
    xd[4] = phd;
    xd[5] = sum_yf / p.roll_inertia;
    scale[0] = zd.abs();
    scale[1] = s_f / p.sprung_mass;
    scale[2] = thd.abs();
    scale[3] = s_xf / p.pitch_inertia;
    scale[4] = phd.abs();
    scale[5] = s_yf / p.roll_inertia;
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

fn random_state<const N: usize>(rng: &mut Rng) -> [f64; N] {
    let mut x: [f64; N] = rng.array(-0.05, 0.05);
    for i in (1..14).step_by(2) {
        x[i] *= 20.0; // velocities up to 1 m/s (1 rad/s)
    }
    for v in x.iter_mut().skip(14) {
        *v = rng.uniform(-800.0, 800.0); // lag forces (N)
    }
    x
}

/// The plant's derivative at random states and inputs equals §16's equations written
/// out, for the defaults (zero tire damping) and an asymmetric car (every damping
/// non-zero, unequal tracks), through the state-space data of `linear_model`, of
/// `FullCarPlant::linear::<14>` and through `FullCar::derivative`. Tolerance 1e-12
/// relative to the largest term summed: the same products, summed in another order.
#[test]
fn derivative_matches_the_equations_of_motion() {
    let mut rng = Rng(1);
    for p in [FullCarParams::DEFAULT, asymmetric()] {
        let car = FullCar::new(p).unwrap();
        let plant = FullCarPlant::from(car);
        assert_eq!(plant.states(), 14);
        let lp: MimoPlant<14, 4> = plant.linear::<14>().unwrap();
        assert_eq!(lp, car.linear_model());
        assert_eq!(lp.inputs.len(), 5);
        for _ in 0..200 {
            let x: [f64; 14] = random_state(&mut rng);
            let u: [f64; 4] = rng.array(-500.0, 500.0);
            let d = rng.uniform(-50.0, 50.0);
            let y: [f64; 4] = rng.array(-0.05, 0.05);
            let yd: [f64; 4] = rng.array(-1.0, 1.0);
            let f = u.map(|ui| ui + d);
            let (want, scale) = equations_of_motion(&p, &x, f, y, yd);
            let w = [y[0], y[1], y[2], y[3], d];
            let w_rate = [yd[0], yd[1], yd[2], yd[3], 0.0];
            let got = lp.derivative(&x, &u, &w, &w_rate);
            let direct = car.derivative(&x, &f, &y, &yd);
            for i in 0..14 {
                assert_close(
                    got[i],
                    want[i],
                    scale[i],
                    1e-12,
                    &format!("state space {i}"),
                );
                assert_close(
                    direct[i],
                    want[i],
                    scale[i],
                    1e-12,
                    &format!("derivative {i}"),
                );
            }
        }
        // the disturbance's value vector is the sum of the four command columns, no rate
        for i in 0..14 {
            let sum: f64 = lp.commands.iter().map(|c| c[i]).sum();
            assert_close(
                lp.inputs[DISTURBANCE].value[i],
                sum,
                lp.commands.iter().map(|c| c[i].abs()).sum(),
                1e-15,
                "disturbance column",
            );
            assert_eq!(lp.inputs[DISTURBANCE].rate[i], 0.0);
        }
        // each road enters its own wheel only: kt_i/m_i on the value, bt_i/m_i on the rate
        for (c, road) in [(FL, ROAD_FL), (FR, ROAD_FR), (RL, ROAD_RL), (RR, ROAD_RR)] {
            let (_, _, _, _, m, kt, bt) = corner(&p, c);
            let row = wheel(c) + 1;
            for i in 0..14 {
                let (v, r) = if i == row {
                    (kt / m, bt / m)
                } else {
                    (0.0, 0.0)
                };
                assert_eq!(lp.inputs[road].value[i], v, "road {road} value row {i}");
                assert_eq!(lp.inputs[road].rate[i], r, "road {road} rate row {i}");
            }
        }
    }
}

/// First-order actuators: `N = 18`, the masses feel `fa_i + d` (the equations written
/// out, 1e-12 relative to the terms as above) and `ḟa_i = (ū_i − fa_i)/τ` (one rounding of
/// each of `ū_i/τ` and `fa_i/τ`: 1e-12 relative to `(|ū_i| + |fa_i|)/τ`). A wrong `N` is
/// refused (`None`), and so is a time constant that is not finite and `> 0`, by name.
#[test]
fn first_order_actuators_add_four_lag_states() {
    let mut rng = Rng(2);
    let p = asymmetric();
    let car = FullCar::new(p).unwrap();
    let tau = 0.005;
    let plant = FullCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: tau }).unwrap();
    assert_eq!(plant.states(), 18);
    assert!(plant.linear::<14>().is_none());
    assert!(FullCarPlant::from(car).linear::<18>().is_none());
    assert!(plant.output_matrices::<14>().is_none());
    assert!(FullCarPlant::from(car).output_matrices::<18>().is_none());
    let lp = plant.linear::<18>().unwrap();
    for _ in 0..100 {
        let x: [f64; 18] = random_state(&mut rng);
        let u: [f64; 4] = rng.array(-500.0, 500.0);
        let d = rng.uniform(-50.0, 50.0);
        let y: [f64; 4] = rng.array(-0.05, 0.05);
        let yd: [f64; 4] = rng.array(-1.0, 1.0);
        let f: [f64; 4] = core::array::from_fn(|i| x[FA_FL + i] + d);
        let (want, scale) = equations_of_motion(&p, &x, f, y, yd);
        let got = lp.derivative(
            &x,
            &u,
            &[y[0], y[1], y[2], y[3], d],
            &[yd[0], yd[1], yd[2], yd[3], 0.0],
        );
        for i in 0..14 {
            assert_close(got[i], want[i], scale[i], 1e-12, &format!("row {i}"));
        }
        for (i, ui) in u.iter().enumerate() {
            let lag = FA_FL + i;
            assert_close(
                got[lag],
                (ui - x[lag]) / tau,
                (ui.abs() + x[lag].abs()) / tau,
                1e-12,
                "lag",
            );
        }
    }
    assert_eq!(FA_RR, 17);
    assert_eq!(
        FullCarPlant::new(car, ActuatorModel::FirstOrder { time_constant: 0.0 }),
        Err(ModelError::NotPositive("time_constant"))
    );
    assert_eq!(
        FullCarPlant::new(
            car,
            ActuatorModel::FirstOrder {
                time_constant: f64::NAN
            }
        ),
        Err(ModelError::NotFinite("time_constant"))
    );
}

/// The half car of half the body: `HalfCar` with `ms/2`, `Iy/2` and the same axles.
fn half_of(p: &FullCarParams) -> HalfCarParams {
    HalfCarParams {
        sprung_mass: p.sprung_mass / 2.0,
        pitch_inertia: p.pitch_inertia / 2.0,
        front_distance: p.front_distance,
        rear_distance: p.rear_distance,
        front_suspension_stiffness: p.front_suspension_stiffness,
        rear_suspension_stiffness: p.rear_suspension_stiffness,
        front_suspension_damping: p.front_suspension_damping,
        rear_suspension_damping: p.rear_suspension_damping,
        front_unsprung_mass: p.front_unsprung_mass,
        rear_unsprung_mass: p.rear_unsprung_mass,
        front_tire_stiffness: p.front_tire_stiffness,
        rear_tire_stiffness: p.rear_tire_stiffness,
        front_tire_damping: p.front_tire_damping,
        rear_tire_damping: p.rear_tire_damping,
    }
}

/// The change of coordinates of the symmetric-car theorem: the embedding `E` (14 × 8) of
/// a half-car state `h = [z, ż, θ, θ̇, zf, żf, zr, żr]` as the symmetric full-car state
/// (`φ = φ̇ = 0`, both wheels of an axle at `zf` resp. `zr`), and the symmetric
/// combination `S` (8 × 14): body as is, `zf = (z_fl + z_fr)/2`, `zr = (z_rl + z_rr)/2`
/// and their rates. `S·E = I₈`; `I − E·S` projects on the antisymmetric part.
fn symmetric_maps() -> (DMatrix<f64>, DMatrix<f64>) {
    let mut e = DMatrix::zeros(14, 8);
    let mut s = DMatrix::zeros(8, 14);
    for (h, full) in [
        (half_car::Z, Z),
        (half_car::Z_DOT, Z_DOT),
        (half_car::THETA, THETA),
        (half_car::THETA_DOT, THETA_DOT),
    ] {
        e[(full, h)] = 1.0;
        s[(h, full)] = 1.0;
    }
    for (h, left, right) in [
        (half_car::ZF, Z_FL, Z_FR),
        (half_car::ZF_DOT, Z_FL + 1, Z_FR + 1),
        (half_car::ZR, Z_RL, Z_RR),
        (half_car::ZR_DOT, Z_RL + 1, Z_RR + 1),
    ] {
        e[(left, h)] = 1.0;
        e[(right, h)] = 1.0;
        s[(h, left)] = 0.5;
        s[(h, right)] = 0.5;
    }
    (e, s)
}

/// The symmetric-car theorem of §16: left and right corners share their parameters, so the
/// symmetric subspace (`φ = φ̇ = 0`, `z_fl = z_fr`, `z_rl = z_rr` and rates) is invariant
/// under `A` and is reached by the same command left and right and equal left and right
/// roads — hence `φ ≡ 0` — and on it the full car is the half car of half the body:
///
/// - `S·A·E = A_half` and `(I − E·S)·A·E = 0` (the roll row and the left−right
///   differences vanish);
/// - `S·(B_fl + B_fr) = B_front`, `S·(B_rl + B_rr) = B_rear`, each without an
///   antisymmetric part;
/// - `S·(road_fl + road_fr) = road_front` (value and rate), rear alike, and
///   `S·d_full = d_half`.
///
/// For the defaults (equal tracks, as §16 states it), an asymmetric front/rear car with
/// equal tracks, and the asymmetric car with unequal tracks (the theorem needs only the
/// left/right mirror symmetry, which the shared keys always give). Tolerance: each entry
/// within 1e-12 of the largest entry of its row of the half-car matrix (or of the vector):
/// the transformed entries are sums of products whose cancellations leave rounding of that
/// size; the antisymmetric parts are held to the same scale.
#[test]
fn symmetric_full_car_is_two_half_cars() {
    let equal_tracks = {
        let mut p = asymmetric();
        p.rear_track = p.front_track;
        p
    };
    for p in [FullCarParams::DEFAULT, equal_tracks, asymmetric()] {
        let full = FullCar::new(p).unwrap().linear_model();
        let half = HalfCar::new(half_of(&p)).unwrap().linear_model();
        let (e, s) = symmetric_maps();
        assert!((&s * &e - DMatrix::identity(8, 8)).amax() == 0.0);
        let anti = DMatrix::identity(14, 14) - &e * &s;
        let a = dm(&full.a);
        let got = &s * &a * &e;
        let leak = &anti * &a * &e;
        let want = dm(&half.a);
        for i in 0..8 {
            let scale = want.row(i).amax().max(1.0);
            for j in 0..8 {
                assert_close(
                    got[(i, j)],
                    want[(i, j)],
                    scale,
                    1e-12,
                    &format!("SAE ({i},{j})"),
                );
            }
        }
        let scale = want.amax();
        for i in 0..14 {
            for j in 0..8 {
                assert_close(
                    leak[(i, j)],
                    0.0,
                    scale,
                    1e-12,
                    &format!("(I−ES)AE ({i},{j})"),
                );
            }
        }
        // φ ≡ 0: the roll rows of A·E are zero exactly (the left and right terms cancel)
        let ae = &a * &e;
        for j in 0..8 {
            assert_close(ae[(PHI, j)], 0.0, scale, 1e-12, "roll");
            assert_close(ae[(PHI_DOT, j)], 0.0, scale, 1e-12, "roll rate");
        }
        let v = |c: &[f64; 14]| DVector::from_row_slice(c);
        let v8 = |c: &[f64; 8]| DVector::from_row_slice(c);
        let pair = |l: &[f64; 14], r: &[f64; 14]| v(l) + v(r);
        let checks = [
            (
                "front commands",
                pair(&full.commands[FL], &full.commands[FR]),
                v8(&half.commands[half_car::FRONT]),
            ),
            (
                "rear commands",
                pair(&full.commands[RL], &full.commands[RR]),
                v8(&half.commands[half_car::REAR]),
            ),
            (
                "front roads",
                pair(&full.inputs[ROAD_FL].value, &full.inputs[ROAD_FR].value),
                v8(&half.inputs[half_car::ROAD_FRONT].value),
            ),
            (
                "front road rates",
                pair(&full.inputs[ROAD_FL].rate, &full.inputs[ROAD_FR].rate),
                v8(&half.inputs[half_car::ROAD_FRONT].rate),
            ),
            (
                "rear roads",
                pair(&full.inputs[ROAD_RL].value, &full.inputs[ROAD_RR].value),
                v8(&half.inputs[half_car::ROAD_REAR].value),
            ),
            (
                "rear road rates",
                pair(&full.inputs[ROAD_RL].rate, &full.inputs[ROAD_RR].rate),
                v8(&half.inputs[half_car::ROAD_REAR].rate),
            ),
            (
                "disturbance",
                v(&full.inputs[DISTURBANCE].value),
                v8(&half.inputs[half_car::DISTURBANCE].value),
            ),
        ];
        for (what, column, want) in checks {
            let got = &s * &column;
            let leak = &anti * &column;
            let scale = want.amax().max(1e-300);
            for i in 0..8 {
                assert_close(got[i], want[i], scale, 1e-12, &format!("{what} row {i}"));
            }
            for i in 0..14 {
                assert_close(leak[i], 0.0, scale, 1e-12, &format!("{what} antisym {i}"));
            }
        }
    }
}

/// The eigenvalues of `A` (general real Schur form), computed as those of `A + σ·I` less
/// `σ`, `σ = √max|A_ij|`: nalgebra 0.33's Schur iteration does not deflate an undamped
/// car's zero-diagonal `A` unshifted (see half_car_truth.rs). The shift costs an absolute
/// error of `ε·σ`, far below the tolerances used.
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

/// `M` and `K` of the undamped full car in `(z, θ, φ, z_fl, z_fr, z_rl, z_rr)`, by hand
/// from the potential `½Σ k_i(z + x_i·θ + y_i·φ − z_i)² + ½Σ kt_i·z_i²`:
/// `K = Σ k_i·v_i·v_iᵀ + diag(0, 0, 0, kt_i)`, `v_i = e_z + x_i·e_θ + y_i·e_φ − e_{z_i}`.
fn mass_and_stiffness(p: &FullCarParams) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut m = DMatrix::zeros(7, 7);
    m[(0, 0)] = p.sprung_mass;
    m[(1, 1)] = p.pitch_inertia;
    m[(2, 2)] = p.roll_inertia;
    let mut k = DMatrix::zeros(7, 7);
    for i in 0..4 {
        let (xi, yi, ki, _, mi, kti, _) = corner(p, i);
        m[(3 + i, 3 + i)] = mi;
        let mut v = DVector::zeros(7);
        v[0] = 1.0;
        v[1] = xi;
        v[2] = yi;
        v[3 + i] = -1.0;
        k += &v * v.transpose() * ki;
        k[(3 + i, 3 + i)] += kti;
    }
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

/// Positive roots `ω` (rad/s) of `α·s² + β·s + γ = 0` in `s = ω²`, ascending, by the
/// cancellation-free quadratic formula.
fn quadratic_frequencies(alpha: f64, beta: f64, gamma: f64) -> [f64; 2] {
    let disc = (beta * beta - 4.0 * alpha * gamma).sqrt();
    let big = (-beta + disc) / (2.0 * alpha);
    let small = gamma / (alpha * big);
    [small.sqrt(), big.sqrt()]
}

/// The roll mode in the rigid-tire limit (`kt = 10¹⁰ N/m`): the body on its four
/// suspension springs. Left/right symmetry makes roll separate from heave and pitch
/// (`Σ k_i·y_i = Σ k_i·x_i·y_i = 0`), so `ω_roll² = Σ k_i·y_i²/Ix =
/// (k_f·t_f² + k_r·t_r²)/(2·Ix)`, and heave/pitch are the half car's closed form with two
/// springs per axle: `ms·Iy·ω⁴ − (ms·K₂₂ + Iy·K₁₁)·ω² + (K₁₁K₂₂ − K₁₂²) = 0`,
/// `K₁₁ = 2(k_f + k_r)`, `K₁₂ = 2(a·k_f − b·k_r)`, `K₂₂ = 2(a²k_f + b²k_r)`. The three body
/// frequencies from `A`'s eigenvalues (the three lowest) against these closed forms:
/// through the tires in series each spring is `k·kt/(k + kt)`, `ω²` moves by at most
/// `k/kt ≈ 2.4·10⁻⁶` relative, so 3e-6 on `ω` (eigenvalue rounding, `ε·‖A‖ ≈ 6·10⁻⁸ s⁻¹`,
/// adds ~10⁻⁸ relative). The roll mode is also identified by its eigenvector: the
/// eigenvalue's mode shape from the 7-DOF symmetric problem is pure roll.
#[test]
fn rigid_tire_roll_mode_is_the_body_on_four_springs() {
    for base in [FullCarParams::DEFAULT, asymmetric()] {
        let mut p = undamped(base);
        p.front_tire_stiffness = 1e10;
        p.rear_tire_stiffness = 1e10;
        let (a, b) = (p.front_distance, p.rear_distance);
        let (kf, kr) = (p.front_suspension_stiffness, p.rear_suspension_stiffness);
        let (tf, tr) = (p.front_track, p.rear_track);
        let roll = ((kf * tf * tf + kr * tr * tr) / (2.0 * p.roll_inertia)).sqrt();
        let (k11, k12, k22) = (
            2.0 * (kf + kr),
            2.0 * (a * kf - b * kr),
            2.0 * (a * a * kf + b * b * kr),
        );
        let (ms, iy) = (p.sprung_mass, p.pitch_inertia);
        let [w1, w2] =
            quadratic_frequencies(ms * iy, -(ms * k22 + iy * k11), k11 * k22 - k12 * k12);
        let mut want = [roll, w1, w2];
        want.sort_by(f64::total_cmp);
        let car = FullCar::new(p).unwrap();
        let from_a = oscillation_frequencies(&eigenvalues(&dm(&car.linear_model().a)), 1e-9);
        assert_eq!(from_a.len(), 7);
        let (m, k) = mass_and_stiffness(&p);
        let seven = symmetric_frequencies(&m, &k);
        for i in 0..3 {
            assert_close(from_a[i], want[i], want[i], 3e-6, "body mode (A)");
            assert_close(seven[i], want[i], want[i], 3e-6, "body mode (7-DOF)");
        }
        // the mode nearest the closed-form roll frequency is pure roll
        let s = DMatrix::from_fn(7, 7, |i, j| k[(i, j)] / (m[(i, i)] * m[(j, j)]).sqrt());
        let eig = SymmetricEigen::new(s);
        let (j, _) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|x, y| {
                (x.1.sqrt() - roll)
                    .abs()
                    .total_cmp(&(y.1.sqrt() - roll).abs())
            })
            .unwrap();
        let shape = eig.eigenvectors.column(j);
        assert!(shape[2].abs() > 0.99, "roll mode shape {shape}");
        for i in [0, 1] {
            assert!(shape[i].abs() < 1e-9, "roll mode has heave/pitch {shape}");
        }
    }
}

/// At the real tire stiffnesses the seven undamped frequencies from `A`'s eigenvalues equal
/// those of `det(K − ω²M) = 0` with `M`, `K` written out by hand (symmetric eigenproblem,
/// backward stable), 1e-9 relative on `ω`: the non-symmetric eigenvalues carry
/// `ε·‖A‖·κ` (‖A‖ ≈ 5·10³ s⁻² against |ω| ≥ 6 s⁻¹).
#[test]
fn undamped_modes_are_the_seven_dof_frequencies() {
    for base in [FullCarParams::DEFAULT, asymmetric()] {
        let p = undamped(base);
        let car = FullCar::new(p).unwrap();
        let (m, k) = mass_and_stiffness(&p);
        let want = symmetric_frequencies(&m, &k);
        let got = oscillation_frequencies(&eigenvalues(&dm(&car.linear_model().a)), 1e-9);
        assert_eq!(got.len(), 7);
        for (g, w) in got.iter().zip(&want) {
            assert_close(*g, *w, *w, 1e-9, "7-DOF frequency");
        }
    }
}

/// The output rows equal §16's recorded signals written out, for both actuators:
/// `z̈ = ΣF_i/ms`, `θ̈ = Σx_i·F_i/Iy`, `φ̈ = Σy_i·F_i/Ix` with
/// `F_i = −k_i(zb_i − z_i) − c_i(żb_i − ż_i) + f_i`, `f_i = ū_i + d` (ideal) or `fa_i + d`
/// (first order), `travel_i = zb_i − z_i`, `tire_force_i = kt_i(z_i − y0_i)`. Tolerance
/// 1e-12 relative to the largest term. The acceleration rows also equal the plant's own
/// `ż`, `θ̇`, `φ̇` derivative rows.
#[test]
fn output_rows_are_the_recorded_signals() {
    fn check<const N: usize>(plant: &FullCarPlant, rng: &mut Rng) {
        let p = *plant.car().params();
        let rows = plant.output_matrices::<N>().unwrap();
        let names: Vec<&str> = rows.iter().map(|r| r.name).collect();
        assert_eq!(
            names,
            [
                "z_ddot",
                "theta_ddot",
                "phi_ddot",
                "travel_fl",
                "travel_fr",
                "travel_rl",
                "travel_rr",
                "tire_force_fl",
                "tire_force_fr",
                "tire_force_rl",
                "tire_force_rr",
            ]
        );
        let lp = plant.linear::<N>().unwrap();
        for _ in 0..100 {
            let x: [f64; N] = random_state(rng);
            let u: [f64; 4] = rng.array(-500.0, 500.0);
            let d = rng.uniform(-50.0, 50.0);
            let y: [f64; 4] = rng.array(-0.05, 0.05);
            let w = [y[0], y[1], y[2], y[3], d];
            let f: [f64; 4] = if N == 18 {
                core::array::from_fn(|i| x[FA_FL + i] + d)
            } else {
                u.map(|ui| ui + d)
            };
            let (want_xd, scale_xd) = equations_of_motion(&p, &x, f, y, [0.0; 4]);
            let mut want = vec![
                (want_xd[Z_DOT], scale_xd[Z_DOT]),
                (want_xd[THETA_DOT], scale_xd[THETA_DOT]),
                (want_xd[PHI_DOT], scale_xd[PHI_DOT]),
            ];
            for i in 0..4 {
                let (xi, yi, ..) = corner(&p, i);
                let zi = x[6 + 2 * i];
                let zb = x[Z] + xi * x[THETA] + yi * x[PHI];
                let scale = x[Z].abs() + (xi * x[THETA]).abs() + (yi * x[PHI]).abs() + zi.abs();
                want.push((zb - zi, scale));
            }
            for i in 0..4 {
                let (.., kt, _) = corner(&p, i);
                let zi = x[6 + 2 * i];
                want.push((kt * (zi - y[i]), kt * (zi.abs() + y[i].abs())));
            }
            for (row, (value, scale)) in rows.iter().zip(want) {
                assert_close(row.evaluate(&x, &u, &w), value, scale, 1e-12, row.name);
            }
            let xd = lp.derivative(&x, &u, &w, &[0.0; 5]);
            for (row, r) in rows.iter().zip([Z_DOT, THETA_DOT, PHI_DOT]) {
                assert_close(
                    row.evaluate(&x, &u, &w),
                    xd[r],
                    scale_xd[r],
                    1e-12,
                    row.name,
                );
            }
        }
    }
    let mut rng = Rng(3);
    for p in [FullCarParams::DEFAULT, asymmetric()] {
        let car = FullCar::new(p).unwrap();
        check::<14>(&FullCarPlant::from(car), &mut rng);
        let fo = FullCarPlant::new(
            car,
            ActuatorModel::FirstOrder {
                time_constant: 0.005,
            },
        )
        .unwrap();
        check::<18>(&fo, &mut rng);
        // ideal: the commands in D; first order: in the lag states' columns of C
        let ideal = FullCarPlant::from(car).output_matrices::<14>().unwrap();
        assert_eq!(ideal[0].command, [1.0 / p.sprung_mass; 4]);
        let lag = fo.output_matrices::<18>().unwrap();
        assert_eq!(lag[0].command, [0.0; 4]);
        assert_eq!(lag[0].state[FA_FL], 1.0 / p.sprung_mass);
        assert_eq!(lag[1].state[FA_RR], -p.rear_distance / p.pitch_inertia);
        assert_eq!(lag[2].state[FA_FR], -0.5 * p.front_track / p.roll_inertia);
    }
}

/// `G` (4 × 3): the rows `[1, x_i, y_i]` with `zb = G·[z, θ, φ]`.
fn corner_geometry(p: &FullCarParams) -> DMatrix<f64> {
    DMatrix::from_fn(4, 3, |i, j| {
        let (xi, yi, ..) = corner(p, i);
        [1.0, xi, yi][j]
    })
}

/// The corner maps: `corners` is `zb_i = z + x_i·θ + y_i·φ` (and rates) written out,
/// exactly (the same two products and sums); `state_from_corners ∘ corners` is the
/// identity to 1e-14 relative to the state's size (a few roundings in the axle means and
/// the divisions). For inconsistent corners (random `zb_i`, a warp) the recovered body is
/// the least-squares solution: equal to nalgebra's SVD solution of `G·q = zb` to 1e-12,
/// and the residual is orthogonal to `G`'s columns (normal equations, 1e-14 of `|zb|`).
/// The corner masses sum to `ms`.
#[test]
fn corner_maps_round_trip_and_least_squares() {
    let mut rng = Rng(4);
    for p in [FullCarParams::DEFAULT, asymmetric()] {
        let car = FullCar::new(p).unwrap();
        for _ in 0..100 {
            let x: [f64; 14] = rng.array(-0.1, 0.1);
            let c = car.corners(&x);
            for (i, ci) in c.iter().enumerate() {
                let (xi, yi, ..) = corner(&p, i);
                assert_eq!(
                    *ci,
                    [
                        x[Z] + xi * x[THETA] + yi * x[PHI],
                        x[Z_DOT] + xi * x[THETA_DOT] + yi * x[PHI_DOT],
                        x[wheel(i)],
                        x[wheel(i) + 1],
                    ]
                );
            }
            let back = car.state_from_corners(&c);
            for i in 0..14 {
                assert_close(back[i], x[i], 0.1, 1e-14, "corner round trip");
            }
        }
        let g = corner_geometry(&p);
        let svd = g.clone().svd(true, true);
        for _ in 0..100 {
            let c: [[f64; 4]; 4] = core::array::from_fn(|_| rng.array(-0.1, 0.1));
            let x = car.state_from_corners(&c);
            for (k, idx) in [(0, [Z, THETA, PHI]), (1, [Z_DOT, THETA_DOT, PHI_DOT])] {
                let zb = DVector::from_fn(4, |i, _| c[i][k]);
                let want = svd.solve(&zb, 1e-14).unwrap();
                let q = DVector::from_fn(3, |j, _| x[idx[j]]);
                for j in 0..3 {
                    assert_close(q[j], want[j], 0.1, 1e-12, "least squares");
                }
                let normal = g.transpose() * (&zb - &g * &q);
                assert!(normal.amax() <= 1e-14 * 4.0, "normal equations {normal}");
            }
            for i in 0..4 {
                assert_eq!((x[wheel(i)], x[wheel(i) + 1]), (c[i][2], c[i][3]));
            }
        }
        let (a, b, ms) = (p.front_distance, p.rear_distance, p.sprung_mass);
        let masses = car.corner_masses();
        let front = ms * b / (2.0 * (a + b));
        let rear = ms * a / (2.0 * (a + b));
        for (got, want) in masses.iter().zip([front, front, rear, rear]) {
            assert_close(*got, want, ms, 1e-15, "corner mass");
        }
        assert_close(masses.iter().sum(), ms, ms, 1e-15, "corner masses");
        for (q, m) in car.corner_quarter_cars().iter().zip(masses) {
            assert_eq!(q.sprung_mass, m);
        }
        assert_eq!(
            car.corner_quarter_cars()[FR].tire_stiffness,
            p.front_tire_stiffness
        );
        assert_eq!(
            car.corner_quarter_cars()[RL].unsprung_mass,
            p.rear_unsprung_mass
        );
    }
}

/// The rest state is the static equilibrium of the springs on the four road heights:
///
/// - for arbitrary heights (a warped road) it solves `K·q = forcing` exactly, `K` the 7 × 7
///   stiffness matrix written out by hand and `forcing = Σ kt_i·y0_i·e_{z_i}`, solved by
///   nalgebra's LU: 1e-12 relative to `max|y0|` (`K`'s condition, ~10², times rounding);
/// - `ẋ = 0` there (velocities and actuator forces 0) from the equations written out, to
///   1e-12 relative to their largest term;
/// - for coplanar heights (`y0_i = z0 + x_i·θ0 + y_i·φ0`) the body lies on the plane and
///   every corner and wheel is on its road, to 1e-15 of the heights (a few roundings);
/// - the springs carry a pure warp preload: the residual `zb_i − y0_i` is opposite left
///   and right on each axle (1e-15 of the heights);
/// - `FullCarPlant::rest_state` with 18 states appends four zero lags.
#[test]
fn rest_state_is_the_static_equilibrium() {
    let mut rng = Rng(5);
    for p in [FullCarParams::DEFAULT, asymmetric()] {
        let car = FullCar::new(p).unwrap();
        let (_, k) = mass_and_stiffness(&p);
        let lu = k.clone().lu();
        for _ in 0..50 {
            let y0: [f64; 4] = rng.array(-0.05, 0.05);
            let size = y0.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let x = car.rest_state(y0);
            let forcing = DVector::from_fn(7, |i, _| {
                if i >= 3 {
                    corner(&p, i - 3).5 * y0[i - 3]
                } else {
                    0.0
                }
            });
            let want = lu.solve(&forcing).unwrap();
            let got = [x[Z], x[THETA], x[PHI], x[Z_FL], x[Z_FR], x[Z_RL], x[Z_RR]];
            for i in 0..7 {
                assert_close(got[i], want[i], size, 1e-12, &format!("K·q = forcing {i}"));
            }
            for i in (1..14).step_by(2) {
                assert_eq!(x[i], 0.0);
            }
            let (xd, scale) = equations_of_motion(&p, &x, [0.0; 4], y0, [0.0; 4]);
            for i in 0..14 {
                assert_close(xd[i], 0.0, scale[i], 1e-12, &format!("ẋ[{i}] at rest"));
            }
            let c = car.corners(&x);
            let r: [f64; 4] = core::array::from_fn(|i| c[i][0] - y0[i]);
            assert_close(r[FL], -r[FR], size, 1e-15, "front warp");
            assert_close(r[RL], -r[RR], size, 1e-15, "rear warp");
            // coplanar
            let q0: [f64; 3] = [
                rng.uniform(-0.05, 0.05),
                rng.uniform(-0.02, 0.02),
                rng.uniform(-0.02, 0.02),
            ];
            let plane: [f64; 4] = core::array::from_fn(|i| {
                let (xi, yi, ..) = corner(&p, i);
                q0[0] + xi * q0[1] + yi * q0[2]
            });
            let x = car.rest_state(plane);
            for (j, idx) in [Z, THETA, PHI].into_iter().enumerate() {
                assert_close(x[idx], q0[j], 0.05, 1e-15, "on the plane");
            }
            for (i, ci) in car.corners(&x).iter().enumerate() {
                assert_close(ci[0], plane[i], 0.05, 1e-15, "corner on its road");
                assert_close(ci[2], plane[i], 0.05, 1e-15, "wheel on its road");
            }
        }
        let fo = FullCarPlant::new(
            car,
            ActuatorModel::FirstOrder {
                time_constant: 0.01,
            },
        )
        .unwrap();
        let y0 = [0.031, -0.012, 0.004, 0.02];
        let x18: [f64; 18] = fo.rest_state(y0);
        assert_eq!(&x18[..14], &car.rest_state(y0)[..]);
        assert_eq!(&x18[14..], &[0.0; 4]);
        let x14: [f64; 14] = FullCarPlant::from(car).rest_state(y0);
        assert_eq!(x14, car.rest_state(y0));
    }
}

/// The wheelbase and the rear roads' delay `τ = (a + b)/V`; a speed that is not finite and
/// `> 0` is refused by name. The corner positions are §16's `(x_i, y_i)`.
#[test]
fn wheelbase_rear_delay_and_corner_positions() {
    let car = FullCar::new(FullCarParams::DEFAULT).unwrap();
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
    let p = asymmetric();
    let car = FullCar::new(p).unwrap();
    let pos = car.corner_positions();
    for (i, pi) in pos.iter().enumerate() {
        let (xi, yi, ..) = corner(&p, i);
        assert_eq!(*pi, (xi, yi));
    }
    assert_eq!(pos[FL], (1.21, 0.76));
    assert_eq!(pos[RR], (-1.63, -0.735));
}

/// Every key is validated and named: masses, inertias, distances, tracks and stiffnesses
/// must be `> 0`, dampings `≥ 0`, all finite. The defaults are §16's.
#[test]
fn rejects_non_physical_parameters_by_key() {
    type Field = fn(&mut FullCarParams) -> &mut f64;
    let strictly_positive: [(&str, Field); 13] = [
        ("sprung_mass", |p| &mut p.sprung_mass),
        ("pitch_inertia", |p| &mut p.pitch_inertia),
        ("roll_inertia", |p| &mut p.roll_inertia),
        ("front_distance", |p| &mut p.front_distance),
        ("rear_distance", |p| &mut p.rear_distance),
        ("front_track", |p| &mut p.front_track),
        ("rear_track", |p| &mut p.rear_track),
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
        let mut p = FullCarParams::DEFAULT;
        *field(&mut p) = v;
        FullCar::new(p)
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
    assert_eq!(FullCarParams::default(), FullCarParams::DEFAULT);
    let d = FullCarParams::DEFAULT;
    assert_eq!(
        (d.roll_inertia, d.front_track, d.rear_track),
        (400.0, 1.5, 1.5)
    );
    let h = HalfCarParams::DEFAULT;
    assert_eq!(
        (
            d.sprung_mass,
            d.pitch_inertia,
            d.front_distance,
            d.rear_distance
        ),
        (
            h.sprung_mass,
            h.pitch_inertia,
            h.front_distance,
            h.rear_distance
        )
    );
    assert!(FullCar::new(FullCarParams::DEFAULT).is_ok());
}
