//! Truth reference for the ISO 2631-1 weighted sprung acceleration `a_w` (docs/model.md §10) of the
//! passive quarter car under sinusoidal inputs, independent of the simulator.
//!
//! Include it in a test with `mod wk_reference;`.
//!
//! The passive car (`ū = 0`, so `F = d(t)`) on the road `y0 = a·sin(ω_r t)` with the
//! disturbance `d = D·sin(ω_d t)` (N), plant and filter together: the augmented state
//! `X = [x (4), z (8)]` (12) obeys `Ẋ = M·X + w(t)` with
//!
//! ```text
//! ẋ  = A·x + b_F·d + e_y·y0 + e_v·ẏ0                                   (quarter car)
//! ÿs = row 2 of ẋ = A[1]·x + b_F[1]·d + e_y[1]·y0 + e_v[1]·ẏ0
//! ż  = A_w·z + b_w·ÿs                                                  (Wk, at rest)
//! a_w = c_wᵀ·z + d_w·ÿs
//!
//! M = [ A          0   ]      w(t) = Im(V_r·e^{jω_r t}) + Im(V_d·e^{jω_d t})
//!     [ b_w·A[1]   A_w ]      V_r = a·(ê_y + jω_r·ê_v),  V_d = D·b̂_F,
//!                             ê = [e; b_w·e[1]] for e = e_y, e_v, b_F
//! ```
//!
//! (`sin ωt = Im e^{jωt}`, `cos ωt = Im(j·e^{jωt})`). The exact solution from
//! `X(0) = 0` (the car at rest on `y0(0) = 0`, the filter at rest) is
//!
//! ```text
//! X(t) = X_p(t) + e^{M·t}·(X(0) − X_p(0)),   X_p(t) = Σ Im(P·e^{jωt}),  P = (jωI − M)⁻¹·V
//! ```
//!
//! The particular part is evaluated at each `t_k = k·Ts` directly; the homogeneous part is
//! stepped, `h_{k+1} = E·h_k` with `E = e^{M·Ts}` (nalgebra's Padé exponential, computed
//! once). `M` is stable, so rounding in the steps decays instead of accumulating, and the
//! steady state is exact at every sample however long the run: the reference does not
//! drift with `k`. (Mind the slowest mode when discarding the transient: the body's,
//! 0.835 1/s for the paper's car, i.e. e^{−0.835·t}.)

#![allow(dead_code)] // each test file uses a part

use nalgebra::{Complex, DMatrix, DVector, Matrix4, Vector4};
use ridelab_model::iso2631::{WkFilter, WK_STATES};
use ridelab_model::QuarterCar;
use std::f64::consts::TAU;

/// `amplitude·sin(2π·frequency·t)` (amplitude in m or N, frequency in Hz).
#[derive(Clone, Copy, Debug)]
pub struct Sine {
    /// Amplitude (m for a road, N for a force).
    pub amplitude: f64,
    /// Frequency (Hz).
    pub frequency: f64,
}

impl Sine {
    /// No signal.
    pub const NONE: Sine = Sine {
        amplitude: 0.0,
        frequency: 0.0,
    };
}

/// The reference signals at `t_k = k·Ts`, `k = 0 … n−1`.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Plant state `[ys, ẏs, yus, ẏus]` (m, m/s, m, m/s).
    pub x: Vec<[f64; 4]>,
    /// Sprung acceleration `ÿs` (m/s²), with `F = d(t_k)`.
    pub ys_ddot: Vec<f64>,
    /// Weighted acceleration `a_w` (m/s²).
    pub a_w: Vec<f64>,
}

const NX: usize = 4;
const NZ: usize = WK_STATES;
const N: usize = NX + NZ;

type C = Complex<f64>;

/// The reference of the module docs: the passive `car` on the sine `road` (m) with the
/// sine `disturbance` force (N), `n` samples every `ts` (s).
pub fn passive_sine_reference(
    car: &QuarterCar,
    road: Sine,
    disturbance: Sine,
    ts: f64,
    n: usize,
) -> Reference {
    let lm = car.linear_model();
    let wk = WkFilter::new();
    let mut m = DMatrix::<f64>::zeros(N, N);
    for i in 0..NX {
        for j in 0..NX {
            m[(i, j)] = lm.a[i][j];
        }
    }
    for i in 0..NZ {
        for j in 0..NZ {
            m[(NX + i, NX + j)] = wk.a[i][j];
        }
        for j in 0..NX {
            m[(NX + i, j)] = wk.b[i] * lm.a[1][j];
        }
    }
    // ê = [e; b_w·e[1]]
    let hat = |e: &[f64; 4]| -> DVector<f64> {
        DVector::from_fn(N, |i, _| if i < NX { e[i] } else { wk.b[i - NX] * e[1] })
    };
    let (ey, ev, bf) = (hat(&lm.e_height), hat(&lm.e_rate), hat(&lm.b_force));
    let (wr, wd) = (TAU * road.frequency, TAU * disturbance.frequency);
    let phasor = |w: f64, v: DVector<C>| -> DVector<C> {
        let jm = DMatrix::<C>::identity(N, N) * C::new(0.0, w) - m.map(|x| C::new(x, 0.0));
        jm.lu().solve(&v).expect("jω is not an eigenvalue of M")
    };
    let p_r = phasor(
        wr,
        DVector::from_fn(N, |i, _| {
            C::new(road.amplitude * ey[i], road.amplitude * wr * ev[i])
        }),
    );
    let p_d = phasor(
        wd,
        DVector::from_fn(N, |i, _| C::new(disturbance.amplitude * bf[i], 0.0)),
    );
    let particular = |t: f64| -> DVector<f64> {
        let (er, ed) = (C::from_polar(1.0, wr * t), C::from_polar(1.0, wd * t));
        DVector::from_fn(N, |i, _| (p_r[i] * er).im + (p_d[i] * ed).im)
    };
    let e = (m * ts).exp();
    let mut h = -particular(0.0); // X(0) = 0
    let mut out = Reference {
        x: Vec::with_capacity(n),
        ys_ddot: Vec::with_capacity(n),
        a_w: Vec::with_capacity(n),
    };
    for k in 0..n {
        if k > 0 {
            h = &e * &h;
        }
        let t = k as f64 * ts;
        let state = particular(t) + &h;
        let (sr, cr) = (wr * t).sin_cos();
        let y0 = road.amplitude * sr;
        let y0_rate = road.amplitude * wr * cr;
        let d = disturbance.amplitude * (wd * t).sin();
        let mut ydd = lm.b_force[1] * d + lm.e_height[1] * y0 + lm.e_rate[1] * y0_rate;
        for j in 0..NX {
            ydd += lm.a[1][j] * state[j];
        }
        let mut aw = wk.d * ydd;
        for i in 0..NZ {
            aw += wk.c[i] * state[NX + i];
        }
        out.x.push([state[0], state[1], state[2], state[3]]);
        out.ys_ddot.push(ydd);
        out.a_w.push(aw);
    }
    out
}
/// `H_acc(j·2π·f)`: the steady-state ratio of the sprung acceleration `ÿs` (m/s²) to the
/// road height `y0` (m) of the passive `car` at `f` (Hz), 1/s²:
/// `H_acc = A[1]·(jωI − A)⁻¹·(e_y + jω·e_v) + e_y[1] + jω·e_v[1]`.
pub fn road_to_acceleration(car: &QuarterCar, f_hz: f64) -> Complex<f64> {
    let lm = car.linear_model();
    let w = TAU * f_hz;
    let c = |v: f64| Complex::new(v, 0.0);
    let a = Matrix4::from_fn(|i, j| lm.a[i][j]);
    let m = Matrix4::<Complex<f64>>::identity() * Complex::new(0.0, w) - a.map(c);
    let u = Vector4::from_fn(|i, _| Complex::new(lm.e_height[i], w * lm.e_rate[i]));
    let x = m.lu().solve(&u).expect("jω is not an eigenvalue of A");
    let row = Vector4::from_fn(|j, _| c(lm.a[1][j]));
    row.dot(&x) + Complex::new(lm.e_height[1], w * lm.e_rate[1])
}

/// `Wk(j·2π·f)` of the crate's rational form (–).
pub fn wk(f_hz: f64) -> Complex<f64> {
    let (re, im) = ridelab_model::iso2631::wk_response(f_hz);
    Complex::new(re, im)
}
