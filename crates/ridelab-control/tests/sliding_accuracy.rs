//! Sliding accuracy of the sampled controllers against theory.
//!
//! Levant (1993, "Sliding order and sliding accuracy in sliding mode control", Int. J.
//! Control 58(6); 2003, "Higher-order sliding modes, differentiation and output-feedback
//! control", Int. J. Control 76(9–10)): with the controller sampled every `τ`, a
//! first-order sliding mode keeps `|σ| = O(τ)` and the super-twisting algorithm (a
//! second-order sliding mode) keeps `|σ| = O(τ²)`. Halving `Ts` therefore shrinks the
//! steady band of `|σ|` about 2× for SMC with `sign` switching and about 4× for
//! super-twisting.
//!
//! # Plant
//!
//! A pure double integrator driven through the controllers' own sliding variable: the
//! nominal model has `ks = bs = 0`, so the drift `f = 0`, and the state is
//! `[x1, x2, 0, 0]` with
//!
//! ```text
//! ẋ1 = x2,    ẋ2 = ū/m + δ(t),    δ(t) = 0.5 sin(t) + 0.3 cos(2.3 t)   [m/s²]
//! ```
//!
//! `|δ| ≤ 0.8` m/s² and `|δ̇| ≤ 0.5 + 0.69 = 1.19 ≤ L = 1.2` m/s³: bounded with a bounded
//! derivative, as super-twisting needs. With `σ = −α·x1 − x2` and the equivalent control
//! `ū_eq = m·φ = −m·α·x2`, the closed loop on `σ` is (eq. 13 of the paper)
//!
//! ```text
//! SMC:             σ̇ = −k·s(σ_k) − δ(t)
//! super-twisting:  σ̇ = −k1·|σ_k|^½·sign(σ_k) + v_k − δ(t),  v_{k+1} = v_k − k2·sign(σ_k)·τ
//! ```
//!
//! between samples, with the command held. The plant is integrated **exactly** between
//! samples ([`DoubleIntegrator::step`]: the held command and each sinusoid of `δ`
//! integrated twice in closed form), so the only discretisation is the controller's
//! sampling, which is what the theory is about.
//!
//! # Gains
//!
//! Super-twisting: `k1 = 3`, `k2 = 5` for `|δ̇| ≤ L = 1.2`. They satisfy
//! - Levant (1993)'s sufficient condition (in the form of Levant 1998, eq. 5):
//!   `k2 > L` and `k1² ≥ 4L(k2 + L)/(k2 − L)`: `9 ≥ 7.83`;
//! - Moreno & Osorio (2012, "Strict Lyapunov functions for the super-twisting algorithm",
//!   IEEE TAC 57(4)), with the perturbation entirely in the integral channel
//!   (`δ1 = 0`, `δ2 = L`): `k2 > k1·(6L + 4(L/k1)²)/(2k1) = 3L + 2L²/k1² = 3.92`.
//!
//! SMC: `k = 2 > max|δ| = 0.8` (the reaching condition `k > Δ`).

use ridelab_control::{Controller, Measurement, NominalModel, Smc, SuperTwisting, Switching};

/// Sprung mass of the paper (kg); any positive value would do.
const M: f64 = 2.45;
/// Sliding-surface slope (1/s), the default of docs/model.md §4.
const ALPHA: f64 = 10.0;
/// The nominal model with zero drift.
const MODEL: NominalModel = NominalModel {
    sprung_mass: M,
    suspension_stiffness: 0.0,
    suspension_damping: 0.0,
};
/// Bound on `|δ̇|` (m/s³).
const L: f64 = 1.2;
const K1: f64 = 3.0;
const K2: f64 = 5.0;
const K_SMC: f64 = 2.0;
/// Bound on `|δ|` (m/s²).
const DELTA_MAX: f64 = 0.8;

/// SMC reaching condition `k > max|δ|`.
fn smc_reaches(k: f64, delta_max: f64) -> bool {
    k > delta_max
}

/// Levant (1993)'s sufficient condition for `|δ̇| ≤ l`: `k2 > l`, `k1² ≥ 4l(k2 + l)/(k2 − l)`.
fn levant_1993(k1: f64, k2: f64, l: f64) -> bool {
    k2 > l && k1 * k1 >= 4.0 * l * (k2 + l) / (k2 - l)
}

/// Moreno & Osorio (2012) with `δ1 = 0`, `δ2 = l`: `k2 > 3l + 2l²/k1²`.
fn moreno_osorio_2012(k1: f64, k2: f64, l: f64) -> bool {
    k1 > 0.0 && k2 > 3.0 * l + 2.0 * l * l / (k1 * k1)
}

/// One sinusoid `a·sin(ωt) + b·cos(ωt)` of the disturbance acceleration (m/s²).
#[derive(Clone, Copy, Debug)]
struct Sinusoid {
    a: f64,
    b: f64,
    omega: f64,
}

/// `θ − sin θ`, without cancellation for small `θ`.
fn theta_minus_sin(th: f64) -> f64 {
    if th.abs() < 0.1 {
        // θ³/3! − θ⁵/5! + θ⁷/7! − θ⁹/9!; the next term is < 2e-15 relative at θ = 0.1.
        let t2 = th * th;
        th * t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)))
    } else {
        th - th.sin()
    }
}

/// `ẋ1 = x2`, `ẋ2 = ū/m + Σ sinusoids`, integrated exactly for a held `ū`.
#[derive(Clone, Debug)]
struct DoubleIntegrator {
    mass: f64,
    disturbance: Vec<Sinusoid>,
}

impl DoubleIntegrator {
    fn delta(&self, t: f64) -> f64 {
        self.disturbance
            .iter()
            .map(|s| s.a * (s.omega * t).sin() + s.b * (s.omega * t).cos())
            .sum()
    }

    /// The state at `t + h` from `x` at `t` with `ū` held on `[t, t + h]`.
    ///
    /// With `I1 = ∫ δ(r) dr` and `I2 = ∫ (t + h − r)·δ(r) dr` over `[t, t + h]`:
    /// `x2' = x2 + ū h/m + I1`, `x1' = x1 + x2 h + ū h²/(2m) + I2`. For `r = t + s`,
    /// `sin(ωr) = sin(ωt)cos(ωs) + cos(ωt)sin(ωs)` and, with `θ = ωh`,
    ///
    /// ```text
    /// ∫₀ʰ cos ωs ds = sin θ/ω              ∫₀ʰ sin ωs ds = (1 − cos θ)/ω
    /// ∫₀ʰ (h−s) cos ωs ds = (1 − cos θ)/ω²  ∫₀ʰ (h−s) sin ωs ds = (θ − sin θ)/ω²
    /// ```
    ///
    /// (`1 − cos θ` as `2 sin²(θ/2)`, `θ − sin θ` by its series for small `θ`).
    fn step(&self, x: [f64; 2], u: f64, t: f64, h: f64) -> [f64; 2] {
        let acc = u / self.mass;
        let (mut i1, mut i2) = (0.0, 0.0);
        for s in &self.disturbance {
            let w = s.omega;
            let th = w * h;
            let (sn, cs) = (w * t).sin_cos();
            let half = (0.5 * th).sin();
            let one_minus_cos = 2.0 * half * half;
            let c1 = th.sin() / w; // ∫ cos
            let s1 = one_minus_cos / w; // ∫ sin
            let c2 = one_minus_cos / (w * w); // ∫ (h−s) cos
            let s2 = theta_minus_sin(th) / (w * w); // ∫ (h−s) sin
                                                    // sin(ωt + ωs) = sn·cos ωs + cs·sin ωs ; cos(ωt + ωs) = cs·cos ωs − sn·sin ωs
            i1 += s.a * (sn * c1 + cs * s1) + s.b * (cs * c1 - sn * s1);
            i2 += s.a * (sn * c2 + cs * s2) + s.b * (cs * c2 - sn * s2);
        }
        [
            x[0] + x[1] * h + 0.5 * acc * h * h + i2,
            x[1] + acc * h + i1,
        ]
    }
}

fn plant() -> DoubleIntegrator {
    DoubleIntegrator {
        mass: M,
        disturbance: vec![
            Sinusoid {
                a: 0.5,
                b: 0.0,
                omega: 1.0,
            },
            Sinusoid {
                a: 0.0,
                b: 0.3,
                omega: 2.3,
            },
        ],
    }
}

/// A sampled closed-loop run: `t_k = k·Ts`, `σ_k` and `ū_k`.
struct Run {
    t: Vec<f64>,
    sigma: Vec<f64>,
    u: Vec<f64>,
}

impl Run {
    /// `max |σ_k|` over `t_k ≥ from`.
    fn band(&self, from: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.sigma)
            .filter(|(t, _)| **t >= from)
            .fold(0.0, |m, (_, s)| m.max(s.abs()))
    }

    /// The first `t_k` from which `|σ| ≤ eps` for the rest of the run.
    fn entry_time(&self, eps: f64) -> Option<f64> {
        let last_out = self.sigma.iter().rposition(|s| s.abs() > eps);
        match last_out {
            None => Some(0.0),
            Some(k) if k + 1 < self.t.len() => Some(self.t[k + 1]),
            Some(_) => None,
        }
    }

    /// `max |ū_k − ū_{k−1}|` over `t_k ≥ from`.
    fn max_jump(&self, from: f64) -> f64 {
        (1..self.u.len())
            .filter(|&k| self.t[k] >= from)
            .fold(0.0, |m, k| m.max((self.u[k] - self.u[k - 1]).abs()))
    }

    /// The chattering index of docs/model.md §5, `ci = rms(u̇)`, `u̇_0 = 0` included.
    fn ci(&self, ts: f64) -> f64 {
        let n = self.u.len() as f64;
        let sum: f64 = self
            .u
            .windows(2)
            .map(|w| ((w[1] - w[0]) / ts).powi(2))
            .sum();
        (sum / n).sqrt()
    }
}

/// Initial state: `x1 = 0.05 m`, `x2 = 0.5 m/s`, so `σ0 = −α·x1 − x2 = −1 m/s`.
const X0: [f64; 2] = [0.05, 0.5];
const DURATION: f64 = 10.0;
/// The steady band is measured on `[STEADY_FROM, DURATION]`.
const STEADY_FROM: f64 = 5.0;

fn run<C: Controller + ?Sized>(c: &mut C, ts: f64) -> Run {
    let p = plant();
    let n = (DURATION / ts).round() as usize + 1;
    let mut r = Run {
        t: Vec::with_capacity(n),
        sigma: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
    };
    c.reset();
    let mut x = X0;
    for k in 0..n {
        let t = k as f64 * ts;
        let u = c.step(&Measurement::regulate([x[0], x[1], 0.0, 0.0]), ts);
        // eq. 12 with the zero reference, with one rounding (as a fused multiply-add)
        let sigma = ALPHA.mul_add(-x[0], -x[1]);
        assert_eq!(c.signals().sigma, sigma, "the controller's σ is eq. 12");
        assert!(u.is_finite());
        r.t.push(t);
        r.sigma.push(sigma);
        r.u.push(u);
        x = p.step(x, u, t, ts);
    }
    r
}

fn super_twisting() -> SuperTwisting {
    SuperTwisting::new(MODEL, ALPHA, K1, K2).unwrap()
}

fn smc(switching: Switching) -> Smc {
    Smc::new(MODEL, ALPHA, K_SMC, switching).unwrap()
}

// ---------------------------------------------------------------------------------------
// The exact integrator itself
// ---------------------------------------------------------------------------------------

/// `∫₀ᵗ δ` and `∫₀ᵗ (t − r) δ(r) dr`, written directly from the antiderivatives.
fn delta_integrals(p: &DoubleIntegrator, t: f64) -> (f64, f64) {
    let (mut v, mut x) = (0.0, 0.0);
    for s in &p.disturbance {
        let w = s.omega;
        // a sin ωr: ∫ = a(1 − cos ωt)/ω, ∫∫ = a(t/ω − sin ωt/ω²)
        // b cos ωr: ∫ = b sin ωt/ω,       ∫∫ = b(1 − cos ωt)/ω²
        v += s.a * (1.0 - (w * t).cos()) / w + s.b * (w * t).sin() / w;
        x += s.a * (t / w - (w * t).sin() / (w * w)) + s.b * (1.0 - (w * t).cos()) / (w * w);
    }
    (x, v)
}

#[test]
fn integrator_matches_the_analytic_trajectory_for_a_constant_command() {
    let p = plant();
    let (u0, x0) = (1.7, [0.3, -0.4]);
    let ts = 1e-3;
    let mut x = x0;
    let (mut e1, mut e2, mut m1, mut m2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..=10_000 {
        let t = k as f64 * ts;
        let (dx, dv) = delta_integrals(&p, t);
        let x1 = x0[0] + x0[1] * t + 0.5 * u0 / M * t * t + dx;
        let x2 = x0[1] + u0 / M * t + dv;
        e1 = e1.max((x[0] - x1).abs());
        e2 = e2.max((x[1] - x2).abs());
        m1 = m1.max(x1.abs());
        m2 = m2.max(x2.abs());
        x = p.step(x, u0, t, ts);
    }
    println!("constant command: max error x1 {e1:.3e} (of {m1:.3}), x2 {e2:.3e} (of {m2:.3})");
    assert!(e1 <= 1e-12 * m1 && e2 <= 1e-12 * m2);
}

#[test]
fn integrator_matches_superposition_for_a_held_varying_command() {
    // ū_k held on [t_k, t_k+1): at t_n each pulse has added ū_k·h/m to x2 and
    // ū_k/m·(h²/2 + h·(t_n − t_{k+1})) to x1 (superposition, independent of `step`).
    let p = plant();
    let ts = 2e-3;
    let n = 2_000;
    let u = |k: usize| 3.0 * (0.37 * k as f64).sin() + [-2.0, 1.0, 1.0][k % 3];
    let mut x = [0.0, 0.0];
    let mut xs = vec![x];
    for k in 0..n {
        x = p.step(x, u(k), k as f64 * ts, ts);
        xs.push(x);
    }
    let (mut e1, mut e2) = (0.0f64, 0.0f64);
    for i in (0..=n).step_by(50) {
        let tn = i as f64 * ts;
        let (dx, dv) = delta_integrals(&p, tn);
        let (mut x1, mut x2) = (dx, dv);
        for k in 0..i {
            let tk1 = (k + 1) as f64 * ts;
            x2 += u(k) * ts / M;
            x1 += u(k) / M * (0.5 * ts * ts + ts * (tn - tk1));
        }
        e1 = e1.max((xs[i][0] - x1).abs());
        e2 = e2.max((xs[i][1] - x2).abs());
    }
    println!("held varying command: max error x1 {e1:.3e}, x2 {e2:.3e}");
    assert!(e1 < 1e-12 && e2 < 1e-12);
}

#[test]
fn integrator_steps_compose() {
    // One step of length H equals 64 steps of H/64 with the same held command.
    let p = plant();
    let (x0, u, t0, h) = ([0.01, -0.02], -0.7, 3.3, 0.064);
    let one = p.step(x0, u, t0, h);
    let mut x = x0;
    for j in 0..64 {
        x = p.step(x, u, t0 + j as f64 * h / 64.0, h / 64.0);
    }
    assert!((one[0] - x[0]).abs() < 1e-16 && (one[1] - x[1]).abs() < 1e-15);
    assert!((theta_minus_sin(0.099_999) - (0.099_999 - 0.099_999f64.sin())).abs() < 1e-17);
}

#[test]
fn disturbance_satisfies_the_stated_bounds() {
    let p = plant();
    let h = 1e-4;
    let (mut dmax, mut rmax) = (0.0f64, 0.0f64);
    for k in 0..200_000 {
        let t = k as f64 * h;
        dmax = dmax.max(p.delta(t).abs());
        rmax = rmax.max(((p.delta(t + 1e-6) - p.delta(t - 1e-6)) / 2e-6).abs());
    }
    assert!(dmax <= DELTA_MAX, "{dmax}");
    assert!(rmax <= L, "{rmax}");
    // The gain conditions stated in the module docs.
    assert!(smc_reaches(K_SMC, DELTA_MAX));
    assert!(levant_1993(K1, K2, L));
    assert!(moreno_osorio_2012(K1, K2, L));
}

// ---------------------------------------------------------------------------------------
// Super-twisting: finite-time convergence and O(τ²) accuracy; SMC: O(τ)
// ---------------------------------------------------------------------------------------

/// Sample times of the accuracy study (s): from 4 ms, the asymptotic regime holds for
/// both controllers with these gains.
const SAMPLE_TIMES: [f64; 4] = [4e-3, 2e-3, 1e-3, 5e-4];

#[test]
fn super_twisting_converges_in_finite_time() {
    // From σ0 = −1 m/s (v0 = 0), |σ| enters and stays in 1e-3 m/s by 1 s, for every Ts.
    // Finite time: the entry into each run's own O(τ²) band (twice its steady max) happens
    // at the same time (measured ≈ 0.85 s) although the band is 64× smaller at 0.5 ms than
    // at 4 ms; an asymptotic (e.g. exponential, rate λ) convergence would need ln(64)/λ
    // longer to reach it.
    let mut times = Vec::new();
    for ts in SAMPLE_TIMES {
        let r = run(&mut super_twisting(), ts);
        assert_eq!(r.sigma[0], -1.0);
        let t_band = r.entry_time(1e-3).expect("stays within 1e-3");
        // entry into its own O(τ²) band: twice the steady max.
        let t_own = r
            .entry_time(2.0 * r.band(STEADY_FROM))
            .expect("stays within band");
        println!("super-twisting Ts = {ts:.0e}: |σ| ≤ 1e-3 from t = {t_band:.3} s, ≤ 2·band from t = {t_own:.3} s");
        assert!(t_band <= 1.0, "Ts = {ts}: t = {t_band}");
        times.push(t_own);
    }
    let spread = times.iter().cloned().fold(f64::MIN, f64::max)
        - times.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        times.iter().all(|&t| t <= 1.0) && spread < 0.05,
        "{times:?}"
    );
}

fn bands_and_ratios(name: &str, make: &dyn Fn() -> Box<dyn Controller>) -> (Vec<f64>, Vec<f64>) {
    let bands: Vec<f64> = SAMPLE_TIMES
        .iter()
        .map(|&ts| run(&mut *make(), ts).band(STEADY_FROM))
        .collect();
    let ratios: Vec<f64> = bands.windows(2).map(|w| w[0] / w[1]).collect();
    for (ts, b) in SAMPLE_TIMES.iter().zip(&bands) {
        println!(
            "{name}: Ts = {ts:.0e} s  max|σ| on [{STEADY_FROM}, {DURATION}] s = {b:.4e} m/s  (band/Ts = {:.3}, band/Ts² = {:.3})",
            b / ts,
            b / (ts * ts)
        );
    }
    println!("{name}: ratios on halving Ts = {ratios:.3?}");
    (bands, ratios)
}

#[test]
fn super_twisting_band_is_second_order_in_ts() {
    let (bands, ratios) = bands_and_ratios("super-twisting", &|| Box::new(super_twisting()));
    for r in &ratios {
        assert!((3.0..=5.0).contains(r), "ratio {r} not ≈ 4: {ratios:?}");
    }
    // and it is much tighter than first-order SMC's at the same Ts
    let smc_band = run(&mut smc(Switching::Sign), 1e-3).band(STEADY_FROM);
    assert!(bands[2] < smc_band / 50.0);
}

#[test]
fn smc_sign_band_is_first_order_in_ts() {
    let (bands, ratios) = bands_and_ratios("smc(sign)", &|| Box::new(smc(Switching::Sign)));
    for r in &ratios {
        assert!((1.6..=2.5).contains(r), "ratio {r} not ≈ 2: {ratios:?}");
    }
    // |σ_k+1 − σ_k| ≤ (k + max|δ|)·Ts once on the surface: band ≤ (k + 0.8)·Ts
    for (b, ts) in bands.iter().zip(SAMPLE_TIMES) {
        assert!(*b <= (K_SMC + DELTA_MAX) * ts * 1.000_001);
    }
}

// ---------------------------------------------------------------------------------------
// Boundary layers remove the chattering of SMC
// ---------------------------------------------------------------------------------------

#[test]
fn boundary_layer_switching_gives_a_continuous_command() {
    let ts = 1e-3;
    let eps = 0.05;
    let full_jump = 2.0 * K_SMC * M; // a sign flip of the switching part
    let sign = run(&mut smc(Switching::Sign), ts);
    let (sign_jump, sign_ci) = (sign.max_jump(STEADY_FROM), sign.ci(ts));
    println!(
        "smc sign: steady max|Δū| = {sign_jump:.4} N (2km = {full_jump:.2} N), ci = {sign_ci:.1} N/s"
    );
    // sign chatters: jumps of about 2km between consecutive samples in steady state
    assert!(sign_jump > 0.9 * full_jump);
    for (name, sw) in [
        (
            "sat",
            Switching::Saturation {
                boundary_layer: eps,
            },
        ),
        (
            "sigmoid",
            Switching::Sigmoid {
                boundary_layer: eps,
            },
        ),
    ] {
        let r = run(&mut smc(sw), ts);
        let (jump, ci) = (r.max_jump(STEADY_FROM), r.ci(ts));
        println!(
            "smc {name} (ε = {eps}): steady max|Δū| = {jump:.3e} N, ci = {ci:.2} N/s, steady max|σ| = {:.3e}",
            r.band(STEADY_FROM)
        );
        assert!(jump < 1e-3 * full_jump, "{name}: {jump}");
        assert!(ci < sign_ci / 10.0, "{name}: ci {ci} vs sign {sign_ci}");
        // the price: σ is held in the layer, not at O(Ts)
        assert!(r.band(STEADY_FROM) < eps);
    }
}
