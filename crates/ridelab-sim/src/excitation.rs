//! The plant's exogenous inputs — road and disturbance — sampled and integrated once
//! per scenario.
//!
//! The road (`y0`, `ẏ0`) and the disturbance `d` do not depend on the controller, so
//! their exact contribution to the state over each sample interval,
//!
//! ```text
//! w_k = ∫_{t_k}^{t_{k+1}} e^{A(t_{k+1}−s)}·[b·d(s) + e_y·y0(s) + e_v·ẏ0(s)] ds,
//! ```
//!
//! is computed here once (with the matrices of [`crate::discrete`]), after which every
//! closed-loop run is `x_{k+1} = Φ·x_k + Γ·ū_k + w_k`. This also makes tuning cheap: one
//! scenario, thousands of controllers.
//!
//! **Breakpoints** (a bump's ends, a step, table knots) split an interval into pieces,
//! each integrated with its own closed form and carried to `t_{k+1}` with
//! `e^{A(t_{k+1}−b)}`; no formula is used across a breakpoint. A breakpoint within
//! `10⁻⁹·Ts` of a sample instant counts as on it: it does not split an interval, and the
//! sampled value at that instant is the one after the breakpoint.

use std::collections::HashMap;

use ridelab_model::{LinearModel, Piece, Signal};

use crate::discrete::{
    harmonic_matrices, step_matrices, transition, HarmonicMatrices, StepMatrices, M4,
};
use crate::linalg::{axpy4, mv4};

/// Sampled and integrated exogenous inputs of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Excitation {
    /// Road height `y0(t_k)` (m), `k = 0 … n−1`.
    pub road: Vec<f64>,
    /// Disturbance force `d(t_k)` (N), `k = 0 … n−1`.
    pub disturbance: Vec<f64>,
    /// `w_k` (m, m/s), `k = 0 … n−2`: the inputs' contribution to `x(t_{k+1})`.
    pub forcing: Vec<[f64; 4]>,
}

/// The relative tolerance (of `Ts`) within which a breakpoint counts as on a sample.
pub const BREAKPOINT_TOLERANCE: f64 = 1e-9;

/// Matrices for full-length intervals, cached per frequency.
struct Cache<'m> {
    a: &'m M4,
    ts: f64,
    full: StepMatrices,
    harmonics: HashMap<u64, HarmonicMatrices>,
}

impl Cache<'_> {
    fn harmonic(&mut self, omega: f64, h: f64) -> HarmonicMatrices {
        if h == self.ts {
            let a = self.a;
            *self
                .harmonics
                .entry(omega.to_bits())
                .or_insert_with(|| harmonic_matrices(a, omega, h))
        } else {
            harmonic_matrices(self.a, omega, h)
        }
    }
}

/// How a scalar signal enters the plant: `e_val·y + e_rate·ẏ`.
struct Channel<'v> {
    e_val: &'v [f64; 4],
    e_rate: &'v [f64; 4],
}

/// Add to `acc` the response at `a + h` of the plant to the input
/// `e_val·y(a + s) + e_rate·ẏ(a + s)`, `s ∈ [0, h]`, with `y` given by `piece`.
fn add_piece_response(
    acc: &mut [f64; 4],
    cache: &mut Cache<'_>,
    poly: &StepMatrices,
    piece: &Piece<'_>,
    a: f64,
    h: f64,
    channel: &Channel<'_>,
) {
    let (e_val, e_rate) = (channel.e_val, channel.e_rate);
    // Local expansion around a: y(a + s) = q0 + q1·s + Σ [α cos ωs + β sin ωs]
    let tau = a - piece.origin;
    let q0 = piece.offset + piece.slope * tau;
    let q1 = piece.slope;
    // constant part: e_val·q0 + e_rate·q1 ; linear part: e_val·q1
    if q0 != 0.0 || q1 != 0.0 {
        let mut p0 = [0.0; 4];
        axpy4(&mut p0, q0, e_val);
        axpy4(&mut p0, q1, e_rate);
        let r0 = mv4(&poly.j0, &p0);
        axpy4(acc, 1.0, &r0);
        if q1 != 0.0 {
            let r1 = mv4(&poly.j1, e_val);
            axpy4(acc, q1, &r1);
        }
    }
    for hm in piece.harmonics {
        let (s, c) = ridelab_model::signal::sin_cos(hm.omega * tau);
        let alpha = hm.cos * c + hm.sin * s;
        let beta = hm.sin * c - hm.cos * s;
        // y: α cos + β sin ;  ẏ: ω(β cos − α sin)
        let mut vc = [0.0; 4];
        axpy4(&mut vc, alpha, e_val);
        axpy4(&mut vc, hm.omega * beta, e_rate);
        let mut vs = [0.0; 4];
        axpy4(&mut vs, beta, e_val);
        axpy4(&mut vs, -hm.omega * alpha, e_rate);
        let m = cache.harmonic(hm.omega, h);
        axpy4(acc, 1.0, &mv4(&m.jc, &vc));
        axpy4(acc, 1.0, &mv4(&m.js, &vs));
    }
}

/// The first breakpoint of either signal strictly after `t`.
fn next_breakpoint(road: &dyn Signal, dist: &dyn Signal, t: f64) -> Option<f64> {
    match (road.next_breakpoint(t), dist.next_breakpoint(t)) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// `y(t_k)`, where a breakpoint within `tol` of `t_k` counts as on it.
fn sample(signal: &dyn Signal, t: f64, tol: f64) -> f64 {
    match signal.next_breakpoint(t - tol) {
        Some(b) if b <= t + tol => signal.value(b.max(t)),
        _ => signal.value(t),
    }
}

impl Excitation {
    /// Sample and integrate `road` and `disturbance` for `plant` on `t_k = k·ts`,
    /// `k = 0 … n−1`.
    pub fn new(
        plant: &LinearModel<4>,
        road: &dyn Signal,
        disturbance: &dyn Signal,
        ts: f64,
        n: usize,
    ) -> Self {
        let tol = BREAKPOINT_TOLERANCE * ts;
        let mut cache = Cache {
            a: &plant.a,
            ts,
            full: step_matrices(&plant.a, ts),
            harmonics: HashMap::new(),
        };
        let zero = [0.0; 4];
        let road_channel = Channel {
            e_val: &plant.e_height,
            e_rate: &plant.e_rate,
        };
        let force_channel = Channel {
            e_val: &plant.b_force,
            e_rate: &zero,
        };
        let time = |k: usize| k as f64 * ts;
        let road_s: Vec<f64> = (0..n).map(|k| sample(road, time(k), tol)).collect();
        let dist_s: Vec<f64> = (0..n).map(|k| sample(disturbance, time(k), tol)).collect();
        let mut forcing = Vec::with_capacity(n.saturating_sub(1));
        let mut cuts: Vec<f64> = Vec::new();
        for k in 0..n.saturating_sub(1) {
            let (t0, t1) = (time(k), time(k + 1));
            cuts.clear();
            cuts.push(t0);
            let mut s = t0 + tol;
            while let Some(b) = next_breakpoint(road, disturbance, s) {
                if b >= t1 - tol {
                    break;
                }
                cuts.push(b);
                s = b + tol;
            }
            cuts.push(t1);
            let mut w = [0.0; 4];
            for seg in cuts.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let whole = cuts.len() == 2;
                let h = if whole { ts } else { b - a };
                let poly = if whole {
                    cache.full
                } else {
                    step_matrices(&plant.a, h)
                };
                let mid = 0.5 * (a + b);
                let mut part = [0.0; 4];
                let rp = road.piece(mid);
                add_piece_response(&mut part, &mut cache, &poly, &rp, a, h, &road_channel);
                let dp = disturbance.piece(mid);
                add_piece_response(&mut part, &mut cache, &poly, &dp, a, h, &force_channel);
                if b < t1 {
                    part = mv4(&transition(&plant.a, t1 - b), &part);
                }
                axpy4(&mut w, 1.0, &part);
            }
            forcing.push(w);
        }
        Self {
            road: road_s,
            disturbance: dist_s,
            forcing,
        }
    }
}
