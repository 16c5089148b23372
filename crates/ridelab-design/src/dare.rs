//! The discrete algebraic Riccati equation (DARE) with a cross term, solved by the
//! structure-preserving doubling algorithm (SDA), for `n` states and `m` inputs.
//!
//! # Problem
//!
//! For `x_{k+1} = Φ·x_k + Γ·u_k` minimise
//!
//! ```text
//! J = Σ_k  x_kᵀ·Q·x_k + 2·x_kᵀ·N·u_k + u_kᵀ·R·u_k
//! ```
//!
//! The optimal law is `u_k = −K·x_k` with
//!
//! ```text
//! P = ΦᵀPΦ − (ΦᵀPΓ + N)(R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ) + Q                 (DARE)
//! K = (R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ)
//! ```
//!
//! and `P` the *stabilising* solution: every eigenvalue of `Φ − Γ·K` strictly inside
//! the unit circle. `J* = x_0ᵀ·P·x_0`.
//!
//! | symbol | meaning | size | unit |
//! |---|---|---|---|
//! | `Φ` | discrete state matrix | `n×n` | – |
//! | `Γ` | discrete input matrix | `n×m` | state per input unit |
//! | `Q` | state weight, symmetric | `n×n` | cost per state unit² |
//! | `N` | cross weight | `n×m` | cost per (state unit · input unit) |
//! | `R` | input weight, symmetric positive definite | `m×m` | cost per input unit² |
//! | `P` | Riccati solution, symmetric positive semidefinite | `n×n` | cost per state unit² |
//! | `K` | feedback gain, `u = −K·x` | `m×n` | input unit per state unit |
//!
//! # Assumptions
//!
//! `R` symmetric positive definite, and the cost positive semidefinite: the joint weight
//! `[[Q, N], [Nᵀ, R]] ⪰ 0`, equivalently (`R ≻ 0`) the Schur complement
//! `Q̃ = Q − N·R⁻¹·Nᵀ ⪰ 0`. A stabilising solution then exists when `(Φ, Γ)` is
//! stabilisable and no mode of `Φ̃` on the unit circle is unseen by `Q̃`; the SDA below
//! converges to it when, moreover, `(Q̃, Φ̃)` is detectable (every unstable or marginal
//! mode is weighted in the cost). If a mode is unstable and unweighted, the minimal
//! cost is reached by leaving it alone, the iteration converges to a `P` whose closed
//! loop is unstable, and [`dare()`] refuses it.
//!
//! # Method
//!
//! 1. Remove the cross term (substitute `u = v − R⁻¹·Nᵀ·x`):
//!
//!    ```text
//!    Φ̃ = Φ − Γ·R⁻¹·Nᵀ,    Q̃ = Q − N·R⁻¹·Nᵀ,    G = Γ·R⁻¹·Γᵀ
//!    ```
//!
//!    so that `P` solves the plain DARE `P = Φ̃ᵀ·P·(I + G·P)⁻¹·Φ̃ + Q̃`.
//!
//! 2. Structure-preserving doubling (Chu, Fan, Lin & Wang 2004, "Structure-preserving
//!    algorithms for periodic discrete-time algebraic Riccati equations", Int. J.
//!    Control 77(8), 767–788; convergence: Lin & Xu 2006, SIAM J. Matrix Anal. Appl.
//!    28(1), 26–39): with `A_0 = Φ̃`, `G_0 = G`, `H_0 = Q̃`,
//!
//!    ```text
//!    W_k     = I + G_k·H_k
//!    A_{k+1} = A_k·W_k⁻¹·A_k
//!    G_{k+1} = G_k + A_k·W_k⁻¹·G_k·A_kᵀ
//!    H_{k+1} = H_k + A_kᵀ·H_k·W_k⁻¹·A_k
//!    ```
//!
//!    `H_k` is the Riccati difference iterate after `2^k` steps from `P = 0` (so
//!    `H_k` increases monotonically to `P`), and the convergence is quadratic: the error
//!    after `k` doublings is `O(ρ^{2^{k+1}})`, `ρ` the closed-loop spectral radius. `W_k`
//!    is never singular (`G_k, H_k ⪰ 0` give `G_k·H_k` real non-negative eigenvalues);
//!    it is factored once per step by LU with partial pivoting. `G_k` and `H_k` are
//!    symmetrised after each step. The iteration stops when
//!    `‖H_{k+1} − H_k‖_F ≤ tolerance·‖H_{k+1}‖_F` ([`DareOptions`]).
//!
//! 3. `K = (R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ)` by a Cholesky factorisation of `R + ΓᵀPΓ`, with
//!    the original `Φ`, `N`.
//!
//! # Checks
//!
//! The result is accepted only if
//! - the relative residual of the DARE (with the original `Φ, Γ, Q, R, N`)
//!   `‖ΦᵀPΦ − L·S⁻¹·Lᵀ + Q − P‖_F / (‖ΦᵀPΦ‖_F + ‖L·S⁻¹·Lᵀ‖_F + ‖Q‖_F + ‖P‖_F)`,
//!   `L = ΦᵀPΓ + N`, `S = R + ΓᵀPΓ`, is at most `residual_tolerance`;
//! - `P` is symmetric positive semidefinite: its last unsymmetrised update was symmetric
//!   to `1e-8` relative, and its smallest eigenvalue is `≥ −1e-10·` its largest;
//! - the closed loop `Φ − Γ·K` is stable: its spectral radius is
//!   `≤ 1 − stability_margin`. The margin (default `1e-9`) refuses modes that are on the
//!   unit circle in exact arithmetic but round to just inside it.
//!
//! Otherwise [`dare()`] returns an [`LqrError`] that says which check failed and what to
//! look at.

use nalgebra::{Cholesky, Complex, DMatrix, Schur, SymmetricEigen};

use crate::LqrError;

/// Stopping and acceptance settings of [`dare_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DareOptions {
    /// Stop when the relative change of the doubling iterate `‖H_{k+1} − H_k‖_F /
    /// ‖H_{k+1}‖_F` is at most this (–). Default `1e-12`: with quadratic convergence
    /// the next change would be below rounding. `0` iterates until the iterate stops
    /// changing at all (it does, once `A_k` underflows), for a reference solution.
    pub tolerance: f64,
    /// Give up after this many doubling steps (`2^k` Riccati steps). Default 100: a
    /// stabilising solution typically needs 10–40.
    pub max_iterations: usize,
    /// Largest accepted relative Riccati residual (–), see the module docs. Default
    /// `1e-9`.
    pub residual_tolerance: f64,
    /// The closed-loop spectral radius must be `≤ 1 − stability_margin` (–). Default
    /// `1e-9`.
    pub stability_margin: f64,
}

impl Default for DareOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 100,
            residual_tolerance: 1e-9,
            stability_margin: 1e-9,
        }
    }
}

/// The stabilising solution of the DARE and its feedback gain.
#[derive(Clone, Debug, PartialEq)]
pub struct DareSolution {
    /// `P` (`n×n`, symmetric positive semidefinite; cost per state unit²).
    pub p: DMatrix<f64>,
    /// `K = (R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ)` (`m×n`), for `u = −K·x`.
    pub gain: DMatrix<f64>,
    /// Relative Riccati residual of `P` (–), see the module docs.
    pub residual: f64,
    /// Eigenvalues of `Φ − Γ·K` (–), all strictly inside the unit circle.
    pub closed_loop_eigenvalues: Vec<Complex<f64>>,
    /// Largest modulus of [`DareSolution::closed_loop_eigenvalues`] (–), `< 1`.
    pub closed_loop_spectral_radius: f64,
    /// Doubling steps taken.
    pub iterations: usize,
}

/// The stabilising solution of `P = ΦᵀPΦ − (ΦᵀPΓ + N)(R + ΓᵀPΓ)⁻¹(ΓᵀPΦ + Nᵀ) + Q`
/// with the default [`DareOptions`]; see [`dare_with`] and the module docs.
///
/// `phi` is `n×n`, `gamma` `n×m`, `q` `n×n` symmetric, `r` `m×m` symmetric positive
/// definite, `n` `n×m` (zeros for no cross term).
pub fn dare(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: &DMatrix<f64>,
) -> Result<DareSolution, LqrError> {
    dare_with(phi, gamma, q, r, n, &DareOptions::default())
}

/// [`dare()`] with explicit stopping and acceptance settings.
pub fn dare_with(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: &DMatrix<f64>,
    options: &DareOptions,
) -> Result<DareSolution, LqrError> {
    check_options(options)?;
    let (ns, ni) = (phi.nrows(), gamma.ncols());
    check_shape("Φ", phi, ns, ns)?;
    if ns == 0 || ni == 0 {
        return Err(LqrError::Dimensions(format!(
            "need at least one state and one input, got Φ {}×{}, Γ {}×{}",
            phi.nrows(),
            phi.ncols(),
            gamma.nrows(),
            gamma.ncols()
        )));
    }
    check_shape("Γ", gamma, ns, ni)?;
    check_shape("Q", q, ns, ns)?;
    check_shape("R", r, ni, ni)?;
    check_shape("N", n, ns, ni)?;
    for (name, m) in [("Φ", phi), ("Γ", gamma), ("Q", q), ("R", r), ("N", n)] {
        check_finite(name, m)?;
    }
    let q = symmetric("Q", q)?;
    let r = symmetric("R", r)?;

    // 1. remove the cross term
    let r_chol = Cholesky::new(r.clone()).ok_or(LqrError::InputWeightNotPositiveDefinite)?;
    let r_inv_nt = r_chol.solve(&n.transpose()); // R⁻¹Nᵀ, m×n
    let r_inv_gt = r_chol.solve(&gamma.transpose()); // R⁻¹Γᵀ, m×n
    let phi_t = phi - gamma * &r_inv_nt;
    let n_r_nt = n * &r_inv_nt;
    let q_t = symmetrise(&(&q - &n_r_nt));
    let g = symmetrise(&(gamma * &r_inv_gt));
    let (min_q, max_q) = eigen_range(&q_t)?;
    let scale_q = q.norm() + n_r_nt.norm();
    if min_q < -1e-10 * scale_q.max(max_q.abs()) {
        return Err(LqrError::CostNotPositiveSemidefinite {
            min_eigenvalue: min_q,
        });
    }

    // 2. doubling
    let (p, iterations, asymmetry) = sda(phi_t, g, q_t, options)?;

    // 3. gain, then the checks
    let s = symmetrise(&(&r + gamma.transpose() * &p * gamma));
    let l = phi.transpose() * &p * gamma + n; // n×m
    let s_chol = Cholesky::new(s).ok_or(LqrError::InputWeightNotPositiveDefinite)?;
    let gain = s_chol.solve(&l.transpose()); // m×n
    let residual = relative_residual(phi, &q, &p, &l, &gain);
    check_finite("K", &gain)?;
    if residual.is_nan() || residual > options.residual_tolerance {
        return Err(LqrError::Residual {
            residual,
            tolerance: options.residual_tolerance,
        });
    }
    let (min_p, max_p) = eigen_range(&p)?;
    if asymmetry > 1e-8 || min_p < -1e-10 * max_p.abs() {
        return Err(LqrError::NotPositiveSemidefinite {
            min_eigenvalue: min_p,
            asymmetry,
        });
    }
    let closed = phi - gamma * &gain;
    let closed_loop_eigenvalues: Vec<Complex<f64>> =
        Schur::try_new(closed, f64::EPSILON, SCHUR_MAX_ITERATIONS)
            .ok_or(LqrError::Eigenvalues)?
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
    let closed_loop_spectral_radius = closed_loop_eigenvalues
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    if closed_loop_spectral_radius.is_nan()
        || closed_loop_spectral_radius > 1.0 - options.stability_margin
    {
        return Err(LqrError::NotStabilising {
            spectral_radius: closed_loop_spectral_radius,
        });
    }
    Ok(DareSolution {
        p,
        gain,
        residual,
        closed_loop_eigenvalues,
        closed_loop_spectral_radius,
        iterations,
    })
}

/// Cap on the Schur (QR) iterations of an eigenvalue computation.
const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// The doubling iteration of the module docs; returns `(P, iterations, asymmetry)`,
/// the last the relative asymmetry of the last `H` update before symmetrising.
fn sda(
    mut a: DMatrix<f64>,
    mut g: DMatrix<f64>,
    mut h: DMatrix<f64>,
    options: &DareOptions,
) -> Result<(DMatrix<f64>, usize, f64), LqrError> {
    let id = DMatrix::<f64>::identity(a.nrows(), a.ncols());
    let mut change = f64::INFINITY;
    for k in 1..=options.max_iterations {
        let w = (&id + &g * &h).lu();
        let (Some(wa), Some(wg)) = (w.solve(&a), w.solve(&g)) else {
            return Err(LqrError::Diverged { iterations: k });
        };
        let h_raw = &h + a.transpose() * (&h * &wa);
        let g_next = symmetrise(&(&g + &a * (&wg * a.transpose())));
        let a_next = &a * &wa;
        let h_norm = h_raw.norm();
        let asymmetry = if h_norm > 0.0 {
            (&h_raw - h_raw.transpose()).norm() / h_norm
        } else {
            0.0
        };
        let h_next = symmetrise(&h_raw);
        if !(all_finite(&h_next) && all_finite(&g_next) && all_finite(&a_next)) {
            return Err(LqrError::Diverged { iterations: k });
        }
        let diff = (&h_next - &h).norm();
        change = if h_norm > 0.0 { diff / h_norm } else { diff };
        a = a_next;
        g = g_next;
        h = h_next;
        if change <= options.tolerance {
            return Ok((h, k, asymmetry));
        }
    }
    Err(LqrError::NoConvergence {
        iterations: options.max_iterations,
        change,
    })
}

/// The relative residual of the module docs, for `P`, `L = ΦᵀPΓ + N` and
/// `K = S⁻¹·Lᵀ` (so `L·S⁻¹·Lᵀ = L·K`).
fn relative_residual(
    phi: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
    l: &DMatrix<f64>,
    gain: &DMatrix<f64>,
) -> f64 {
    let ptp = phi.transpose() * p * phi;
    let lk = l * gain;
    let res = &ptp - &lk + q - p;
    let scale = ptp.norm() + lk.norm() + q.norm() + p.norm();
    let num = res.norm();
    if num == 0.0 {
        0.0
    } else {
        num / scale
    }
}

fn check_options(o: &DareOptions) -> Result<(), LqrError> {
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    if !ok(o.tolerance) || !ok(o.residual_tolerance) || !ok(o.stability_margin) {
        return Err(LqrError::Options(
            "tolerance, residual_tolerance and stability_margin must be finite and >= 0",
        ));
    }
    if o.max_iterations == 0 {
        return Err(LqrError::Options("max_iterations must be >= 1"));
    }
    Ok(())
}

fn check_shape(
    name: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LqrError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LqrError::Dimensions(format!(
            "{name} must be {rows}×{cols}, got {}×{}",
            m.nrows(),
            m.ncols()
        )));
    }
    Ok(())
}

/// The largest `‖M‖₁` whose exponential [`expm`] takes. nalgebra's Padé method
/// estimates the norms of powers of `M` up to `M¹⁰`, which overflow past about 1e30; its
/// scaling `2^s` then has `s = log2(∞)` and squares `2⁶⁴` times (a hang). A car's
/// `‖A·Ts‖₁` is of order 1–100.
const EXPM_NORM_LIMIT: f64 = 1e30;

/// `e^M` (nalgebra's Padé scaling and squaring) of `m`, called `name` in errors: its
/// entries finite and `‖m‖₁ ≤ 1e30` ([`EXPM_NORM_LIMIT`]).
pub(crate) fn expm(name: &'static str, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LqrError> {
    check_finite(name, m)?;
    let norm = m
        .column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    // the entries are finite, so the norm is a number (∞ at most)
    if norm > EXPM_NORM_LIMIT {
        return Err(LqrError::ExponentTooLarge { name, norm });
    }
    Ok(m.exp())
}

pub(crate) fn check_finite(name: &'static str, m: &DMatrix<f64>) -> Result<(), LqrError> {
    if all_finite(m) {
        Ok(())
    } else {
        Err(LqrError::NotFinite(name))
    }
}

fn all_finite(m: &DMatrix<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
}

fn symmetrise(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// `m` symmetrised, if it is symmetric to `1e-12` relative (rounding).
fn symmetric(name: &'static str, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LqrError> {
    if (m - m.transpose()).norm() > 1e-12 * m.norm() {
        return Err(LqrError::NotSymmetric(name));
    }
    Ok(symmetrise(m))
}

/// Smallest and largest eigenvalue of the symmetric `m`.
fn eigen_range(m: &DMatrix<f64>) -> Result<(f64, f64), LqrError> {
    let e = SymmetricEigen::try_new(m.clone(), f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .ok_or(LqrError::Eigenvalues)?;
    Ok((e.eigenvalues.min(), e.eigenvalues.max()))
}
