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
use std::hash::{BuildHasherDefault, Hasher};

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

/// How a scalar signal enters the plant: `e_val·y + e_rate·ẏ`.
#[derive(Clone, Copy)]
struct Channel<'v> {
    e_val: &'v [f64; 4],
    e_rate: &'v [f64; 4],
}

/// A channel's response at the end of a step of length `h` to `1` and `s`:
/// `J0·e_val`, `J0·e_rate`, `J1·e_val`.
#[derive(Clone, Copy)]
struct PolyResponse {
    j0v: [f64; 4],
    j0r: [f64; 4],
    j1v: [f64; 4],
}

impl PolyResponse {
    fn new(m: &StepMatrices, c: Channel<'_>) -> Self {
        Self {
            j0v: mv4(&m.j0, c.e_val),
            j0r: mv4(&m.j0, c.e_rate),
            j1v: mv4(&m.j1, c.e_val),
        }
    }
}

/// A channel's response at the end of a step to `cos ωs` and `sin ωs`:
/// `Jc·e_val`, `Jc·e_rate`, `Js·e_val`, `Js·e_rate`.
#[derive(Clone, Copy)]
struct HarmonicResponse {
    cv: [f64; 4],
    cr: [f64; 4],
    sv: [f64; 4],
    sr: [f64; 4],
}

impl HarmonicResponse {
    fn new(m: &HarmonicMatrices, c: Channel<'_>) -> Self {
        Self {
            cv: mv4(&m.jc, c.e_val),
            cr: mv4(&m.jc, c.e_rate),
            sv: mv4(&m.js, c.e_val),
            sr: mv4(&m.js, c.e_rate),
        }
    }
}

/// Hashes an `f64`'s bits with one multiplication (Fibonacci hashing): the keys are a
/// few frequencies, looked up once per harmonic per sample.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (v ^ (v >> 29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Exact `sin`/`cos` are recomputed at least this often (in samples) while phases are
/// advanced by rotation in between: the rotation's rounding (about an ulp per step)
/// stays below 10⁻¹⁴ relative.
const REANCHOR: usize = 64;

/// The phases `(sin ω_iτ, cos ω_iτ)` of a piece's harmonics at the start of sample
/// interval `k`, advanced from one full interval to the next by the rotation through
/// `ω_i·Ts` instead of fresh `sin`/`cos` calls.
#[derive(Default)]
struct Phases {
    /// The piece they belong to: (origin bits, harmonics address, count).
    key: Option<(u64, usize, usize)>,
    /// The interval they are for, and the one of the last exact evaluation.
    k: usize,
    anchor: usize,
    /// `(sin, cos)` of each harmonic's phase, and of its advance `ω_i·Ts`.
    now: Vec<(f64, f64)>,
    step: Vec<(f64, f64)>,
}

impl Phases {
    /// The phases of `piece` at `a` (`τ = a − t_ref`), the start of full interval `k`
    /// (`None`: a partial interval, always exact).
    fn at(&mut self, piece: &Piece<'_>, tau: f64, k: Option<usize>, ts: f64) -> &[(f64, f64)] {
        let key = (
            piece.origin.to_bits(),
            piece.harmonics.as_ptr() as usize,
            piece.harmonics.len(),
        );
        let rotate = match k {
            Some(k) => self.key == Some(key) && self.k + 1 == k && k - self.anchor < REANCHOR,
            None => false,
        };
        if rotate {
            for (p, st) in self.now.iter_mut().zip(&self.step) {
                let (s, c) = *p;
                *p = (s * st.1 + c * st.0, c * st.1 - s * st.0);
            }
        } else {
            if self.key != Some(key) {
                self.step.clear();
                self.step.extend(
                    piece
                        .harmonics
                        .iter()
                        .map(|h| ridelab_model::signal::sin_cos(h.omega * ts)),
                );
            }
            self.now.clear();
            self.now.extend(
                piece
                    .harmonics
                    .iter()
                    .map(|h| ridelab_model::signal::sin_cos(h.omega * tau)),
            );
            self.anchor = k.unwrap_or(0);
        }
        match k {
            Some(k) => {
                self.key = Some(key);
                self.k = k;
            }
            None => self.key = None,
        }
        &self.now
    }
}

/// The response of `channel` to `cos ωs`, `sin ωs` over a step `h`: cached in `cache`
/// for full steps (`h == ts`), computed afresh for partial ones.
fn harmonic_response(
    cache: &mut HashMap<u64, HarmonicResponse, BuildHasherDefault<BitsHasher>>,
    (a, ts, channel): (&M4, f64, Channel<'_>),
    omega: f64,
    h: f64,
) -> HarmonicResponse {
    if h == ts {
        *cache
            .entry(omega.to_bits())
            .or_insert_with(|| HarmonicResponse::new(&harmonic_matrices(a, omega, h), channel))
    } else {
        HarmonicResponse::new(&harmonic_matrices(a, omega, h), channel)
    }
}

/// Full-step responses of one channel, the harmonic ones cached per frequency.
struct ChannelCache<'m> {
    a: &'m M4,
    ts: f64,
    channel: Channel<'m>,
    full: PolyResponse,
    harmonics: HashMap<u64, HarmonicResponse, BuildHasherDefault<BitsHasher>>,
    phases: Phases,
}

impl<'m> ChannelCache<'m> {
    fn new(a: &'m M4, ts: f64, full: &StepMatrices, channel: Channel<'m>) -> Self {
        Self {
            a,
            ts,
            channel,
            full: PolyResponse::new(full, channel),
            harmonics: HashMap::default(),
            phases: Phases::default(),
        }
    }

    /// Add to `acc` the response at `a + h` of the plant to the input
    /// `e_val·y(a + s) + e_rate·ẏ(a + s)`, `s ∈ [0, h]`, with `y` given by `piece`, and
    /// return `y(a)`. `poly` is `None` for full interval `k` (cached responses, phases
    /// by rotation), else the partial interval's matrices.
    fn add_piece(
        &mut self,
        acc: &mut [f64; 4],
        poly: Option<&StepMatrices>,
        k: usize,
        piece: &Piece<'_>,
        a: f64,
        h: f64,
    ) -> f64 {
        // Local expansion around a: y(a + s) = q0 + q1·s + Σ [α cos ωs + β sin ωs],
        // so the input is e_val·q0 + e_rate·q1 + e_val·q1·s + Σ [...], and y(a) = q0 + Σα
        let tau = a - piece.origin;
        let q0 = piece.offset + piece.slope * tau;
        let q1 = piece.slope;
        if q0 != 0.0 || q1 != 0.0 {
            let p = match poly {
                None => self.full,
                Some(m) => PolyResponse::new(m, self.channel),
            };
            axpy4(acc, q0, &p.j0v);
            axpy4(acc, q1, &p.j0r);
            axpy4(acc, q1, &p.j1v);
        }
        let mut y = q0;
        if piece.harmonics.is_empty() {
            return y;
        }
        let full_k = poly.is_none().then_some(k);
        let ctx = (self.a, self.ts, self.channel);
        let now = self.phases.at(piece, tau, full_k, self.ts);
        for (hm, &(s, c)) in piece.harmonics.iter().zip(now) {
            let alpha = hm.cos * c + hm.sin * s;
            let beta = hm.sin * c - hm.cos * s;
            y += alpha;
            // y: α cos + β sin ;  ẏ: ω(β cos − α sin)
            let r = harmonic_response(&mut self.harmonics, ctx, hm.omega, h);
            axpy4(acc, alpha, &r.cv);
            axpy4(acc, hm.omega * beta, &r.cr);
            axpy4(acc, beta, &r.sv);
            axpy4(acc, -hm.omega * alpha, &r.sr);
        }
        y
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
        let full = step_matrices(&plant.a, ts);
        let zero = [0.0; 4];
        let mut road_c = ChannelCache::new(
            &plant.a,
            ts,
            &full,
            Channel {
                e_val: &plant.e_height,
                e_rate: &plant.e_rate,
            },
        );
        let mut force_c = ChannelCache::new(
            &plant.a,
            ts,
            &full,
            Channel {
                e_val: &plant.b_force,
                e_rate: &zero,
            },
        );
        let time = |k: usize| k as f64 * ts;
        let mut road_s = Vec::with_capacity(n);
        let mut dist_s = Vec::with_capacity(n);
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
            let whole = cuts.len() == 2;
            for (j, seg) in cuts.windows(2).enumerate() {
                let (a, b) = (seg[0], seg[1]);
                let (h, part_m) = if whole {
                    (ts, None)
                } else {
                    (b - a, Some(step_matrices(&plant.a, b - a)))
                };
                // the piece after any breakpoint within tol of a: that of the midpoint
                let mid = 0.5 * (a + b);
                let mut part = [0.0; 4];
                let (rp, dp) = (road.piece(mid), disturbance.piece(mid));
                let y = road_c.add_piece(&mut part, part_m.as_ref(), k, &rp, a, h);
                let d = force_c.add_piece(&mut part, part_m.as_ref(), k, &dp, a, h);
                if j == 0 {
                    // y(t_k) on the piece that starts at (or within tol of) t_k
                    road_s.push(y);
                    dist_s.push(d);
                }
                if b < t1 {
                    part = mv4(&transition(&plant.a, t1 - b), &part);
                }
                axpy4(&mut w, 1.0, &part);
            }
            forcing.push(w);
        }
        if n > 0 {
            road_s.push(sample(road, time(n - 1), tol));
            dist_s.push(sample(disturbance, time(n - 1), tol));
        }
        Self {
            road: road_s,
            disturbance: dist_s,
            forcing,
        }
    }
}
