//! Exact discretisation of the linear plant over one sample period (docs/model.md §3).
//!
//! For `ẋ = A·x + f(t)` the variation-of-constants formula gives, over `[t_k, t_k + h]`,
//!
//! ```text
//! x(t_k + h) = e^{Ah}·x(t_k) + ∫₀ʰ e^{A(h−s)}·f(t_k + s) ds.
//! ```
//!
//! Every input this crate feeds the plant is, between breakpoints, a combination of
//! `1`, `s`, `cos(ωs)` and `sin(ωs)` (a zero-order-held command, a table road, a bump or
//! sine road, a sinusoidal disturbance; see `ridelab_model::signal`). The integral is then
//! exact with the matrices
//!
//! ```text
//! Φ  = e^{Ah}
//! J0 = ∫₀ʰ e^{A(h−s)} ds          J1 = ∫₀ʰ e^{A(h−s)}·s ds
//! Jc = ∫₀ʰ e^{A(h−s)} cos(ωs) ds   Js = ∫₀ʰ e^{A(h−s)} sin(ωs) ds
//! ```
//!
//! each read off one block exponential (Van Loan 1978): with `n × n` blocks,
//!
//! ```text
//! exp([[A, I, 0], [0, 0, I], [0, 0, 0]]·h)   = [[Φ, J0, J1], …]
//! exp([[A, I, 0], [0, 0, −ωI], [0, ωI, 0]]·h) = [[Φ, Jc, −Js], …]
//! ```
//!
//! (the second and third block rows generate `(1, s)` and `(cos ωs, sin ωs)`). The
//! zero-order-held command enters as `Γ·ū` with `Γ = J0·b`.
//!
//! A harmonic input only ever enters along a few vectors `v` (a channel's value and
//! rate vectors), so its responses `Jc·v`, `Js·v` are read off a smaller block instead,
//! with one oscillator per vector ([`harmonic_responses`]): for `K` vectors,
//!
//! ```text
//! exp([[A, v_1·e_1ᵀ, …, v_K·e_1ᵀ], [0, Ω, …, 0], …, [0, …, 0, Ω]]·h),   Ω = [[0, −ω], [ω, 0]],
//! ```
//!
//! of `N + 2K` rows, whose top-right columns are `Jc·v_j` and `−Js·v_j` (the oscillator
//! started at `(1, 0)` runs `(cos ωs, sin ωs)`, started at `(0, 1)` runs
//! `(−sin ωs, cos ωs)`, and the plant sees its first component). For the augmented
//! quarter car (`N = 13`, `K = 2`) that is 17 rows instead of 39, about 12× fewer
//! operations per exponential. This is exact up to the
//! rounding of the exponential (≈ 10⁻¹⁵ relative), so the simulator meets docs/model.md
//! §3's `10⁻⁶` by orders of magnitude (≤ 3.1·10⁻¹³ in `tests/closed_form.rs`), for any `Ts` and at one matrix–vector
//! product per sample.

use crate::linalg::Mat;

/// `N × N` matrix, row-major.
pub type Matrix<const N: usize> = [[f64; N]; N];

/// `4 × 4` matrix, row-major (the quarter car with an ideal actuator).
pub type M4 = Matrix<4>;

/// The polynomial-input matrices of a step of length `h` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMatrices<const N: usize> {
    /// `Φ = e^{Ah}` (dimensionless).
    pub phi: Matrix<N>,
    /// `J0 = ∫₀ʰ e^{A(h−s)} ds` (s).
    pub j0: Matrix<N>,
    /// `J1 = ∫₀ʰ e^{A(h−s)}·s ds` (s²).
    pub j1: Matrix<N>,
}

fn block_exp<const N: usize>(a: &Matrix<N>, h: f64, lower: impl Fn(&mut Mat)) -> Mat {
    let mut m = Mat::zeros(3 * N);
    for i in 0..N {
        for j in 0..N {
            m[(i, j)] = a[i][j] * h;
        }
        m[(i, N + i)] = h;
    }
    lower(&mut m);
    m.exp()
}

/// `Φ`, `J0`, `J1` for step length `h` (s).
pub fn step_matrices<const N: usize>(a: &Matrix<N>, h: f64) -> StepMatrices<N> {
    let e = block_exp(a, h, |m| {
        for i in 0..N {
            m[(N + i, 2 * N + i)] = h;
        }
    });
    StepMatrices {
        phi: e.block(0, 0),
        j0: e.block(0, N),
        j1: e.block(0, 2 * N),
    }
}

/// `Φ = e^{Ah}` alone.
pub fn transition<const N: usize>(a: &Matrix<N>, h: f64) -> Matrix<N> {
    let mut m = Mat::zeros(N);
    for i in 0..N {
        for j in 0..N {
            m[(i, j)] = a[i][j] * h;
        }
    }
    m.exp().block(0, 0)
}

/// `Φ = e^{Ah}` with `J0·v`, `J1·v` for each `v` of `values` and `J0·r` for each `r` of
/// `rates`, for step length `h` (s), from one block exponential of `N + 2K + K'` rows
/// (`K`, `K'` the nonzero vectors), the same construction as [`harmonic_responses`]:
/// a value vector drives the plant through a state pair `(p, q)`, `ṗ = q`, `q̇ = 0`
/// (started at `(1, 0)` it is `1`, at `(0, 1)` it is `s`: the columns of `J0·v` and
/// `J1·v`), a rate vector through a constant state. A zero vector's responses are `+0`;
/// each vector is scaled by a power of two in the block and its responses scaled back.
/// For the augmented quarter car (`N = 13`, two value and two rate vectors with the
/// command's) that is 19 rows instead of [`step_matrices`]' 39.
pub fn step_responses<const N: usize>(
    a: &Matrix<N>,
    h: f64,
    values: &[[f64; N]],
    rates: &[[f64; N]],
) -> StepResponses<N> {
    let (lv, lr) = (nonzero(values), nonzero(rates));
    let mut m = scaled_block(a, h, N + 2 * lv.len() + lr.len());
    for (q, &(j, e)) in lv.iter().enumerate() {
        let p = N + 2 * q;
        couple(&mut m, p, (&values[j], e), h);
        m[(p, p + 1)] = h;
    }
    let r0 = N + 2 * lv.len();
    for (q, &(j, e)) in lr.iter().enumerate() {
        couple(&mut m, r0 + q, (&rates[j], e), h);
    }
    let e = m.exp();
    let column = |col: usize, ex: i32| -> [f64; N] {
        let back = 2f64.powi(ex);
        core::array::from_fn(|i| e[(i, col)] * back)
    };
    let mut poly = vec![[[0.0; N]; 2]; values.len()];
    for (q, &(j, ex)) in lv.iter().enumerate() {
        poly[j] = [column(N + 2 * q, ex), column(N + 2 * q + 1, ex)];
    }
    let mut flat = vec![[0.0; N]; rates.len()];
    for (q, &(j, ex)) in lr.iter().enumerate() {
        flat[j] = column(r0 + q, ex);
    }
    StepResponses {
        phi: e.block(0, 0),
        values: poly,
        rates: flat,
    }
}

/// What [`step_responses`] gives.
#[derive(Clone, Debug, PartialEq)]
pub struct StepResponses<const N: usize> {
    /// `Φ = e^{Ah}` (dimensionless).
    pub phi: Matrix<N>,
    /// `[J0·v, J1·v]` (s, s²: times the vector's unit) for each value vector `v`.
    pub values: Vec<[[f64; N]; 2]>,
    /// `J0·r` (s: times the vector's unit) for each rate vector `r`.
    pub rates: Vec<[f64; N]>,
}

/// `[Jc·v, Js·v]` for each `v` of `vs`, for step length `h` (s) and angular frequency
/// `omega` (rad/s), from one block exponential of `N + 2K'` rows (module docs), `K'`
/// the number of nonzero vectors; a zero vector's responses are `+0`.
///
/// Each vector is scaled by a power of two (exactly) to `‖v‖∞ ∈ [½, 1)` in the block and
/// its responses scaled back, so that the block's norm — and the exponential's scaling —
/// is set by `A·h` and `ω·h` alone.
pub fn harmonic_responses<const N: usize, const K: usize>(
    a: &Matrix<N>,
    omega: f64,
    h: f64,
    vs: &[[f64; N]; K],
) -> [[[f64; N]; 2]; K] {
    let mut out = [[[0.0; N]; 2]; K];
    let live = nonzero(vs);
    if live.is_empty() {
        return out;
    }
    let mut m = scaled_block(a, h, N + 2 * live.len());
    for (q, &(j, e)) in live.iter().enumerate() {
        let (c, s) = (N + 2 * q, N + 2 * q + 1);
        couple(&mut m, c, (&vs[j], e), h);
        m[(c, s)] = -omega * h;
        m[(s, c)] = omega * h;
    }
    let e = m.exp();
    for (q, &(j, ex)) in live.iter().enumerate() {
        let (c, s) = (N + 2 * q, N + 2 * q + 1);
        let back = 2f64.powi(ex);
        for i in 0..N {
            out[j][0][i] = e[(i, c)] * back;
            out[j][1][i] = -e[(i, s)] * back;
        }
    }
    out
}

/// The indices of the nonzero vectors of `vs`, each with the exponent that scales it to
/// `‖v‖∞ ∈ [½, 1)` ([`exponent_of`]).
fn nonzero<const N: usize>(vs: &[[f64; N]]) -> Vec<(usize, i32)> {
    vs.iter()
        .enumerate()
        .filter_map(|(j, v)| {
            let top = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            (top != 0.0).then(|| (j, exponent_of(top)))
        })
        .collect()
}

/// A block of `n` rows, zero but for `A·h` in its top-left corner.
fn scaled_block<const N: usize>(a: &Matrix<N>, h: f64, n: usize) -> Mat {
    let mut m = Mat::zeros(n);
    for i in 0..N {
        for j in 0..N {
            m[(i, j)] = a[i][j] * h;
        }
    }
    m
}

/// Column `col` of the block's first `N` rows: `v·2^{−e}·h`.
fn couple<const N: usize>(m: &mut Mat, col: usize, (v, e): (&[f64; N], i32), h: f64) {
    let scale = 2f64.powi(-e);
    for i in 0..N {
        m[(i, col)] = v[i] * scale * h;
    }
}

/// `e` with `2^{e−1} ≤ x < 2^e` for a finite `x > 0` (NaN and infinities: 0, so that
/// they reach the exponential unscaled, which then gives NaN).
fn exponent_of(x: f64) -> i32 {
    if !x.is_finite() {
        return 0;
    }
    // clamped so that 2^±e stays finite and normal: a vector of subnormals is scaled
    // up by 2^1000 only, still exactly
    frexp_exponent(x).clamp(-1000, 1000)
}

fn frexp_exponent(x: f64) -> i32 {
    let (mut e, mut y) = (0i32, x);
    // frexp by halving and doubling: exact, and at most ~2100 steps for any finite f64
    while y >= 1.0 {
        y *= 0.5;
        e += 1;
    }
    while y < 0.5 {
        y *= 2.0;
        e -= 1;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar plant ẋ = λx: every matrix has a closed form.
    fn scalar(l: f64) -> M4 {
        let mut a = [[0.0; 4]; 4];
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = l;
        }
        a
    }

    #[test]
    fn scalar_closed_forms() {
        let (l, h, w) = (-7.0f64, 0.05f64, 11.0f64);
        let s = step_matrices(&scalar(l), h);
        let e = (l * h).exp();
        // J0 = (e^{λh} − 1)/λ ; J1 = ∫ e^{λ(h−s)} s ds = (e^{λh} − 1 − λh)/λ²
        assert!((s.phi[0][0] - e).abs() < 1e-15);
        assert!((s.j0[0][0] - (e - 1.0) / l).abs() < 1e-16);
        assert!((s.j1[0][0] - (e - 1.0 - l * h) / (l * l)).abs() < 1e-17);
        assert_eq!(s.j0[0][1], 0.0);
        // Jc = ∫ e^{λ(h−s)} cos ωs ds = [λ(e^{λh} − cos ωh) + ω sin ωh]/(λ² + ω²)... derive:
        // ∫₀ʰ e^{λ(h−s)} e^{iωs} ds = (e^{iωh} − e^{λh})/(iω − λ)
        let (c, sn) = ((w * h).cos(), (w * h).sin());
        // (c − e + i sn)/(−λ + iω) = (c − e + i sn)(−λ − iω)/(λ² + ω²)
        let den = l * l + w * w;
        let re = (-(c - e) * l + sn * w) / den;
        let im = (-(c - e) * w - sn * l) / den;
        // along 3·e_0 (a scale that is not a power of two), e_2 and a zero vector;
        // the values are O(h) = O(0.05), so 1e-16 is a few ulps
        let vs = [[3.0, 0.0, 0.0, 0.0], [0.0; 4], [0.0, 0.0, 1.0, 0.0]];
        let r = harmonic_responses(&scalar(l), w, h, &vs);
        assert!(
            (r[0][0][0] - 3.0 * re).abs() < 3e-16,
            "{} {}",
            r[0][0][0],
            re
        );
        assert!(
            (r[0][1][0] - 3.0 * im).abs() < 3e-16,
            "{} {}",
            r[0][1][0],
            im
        );
        assert!((r[2][0][2] - re).abs() < 1e-16, "{} {}", r[2][0][2], re);
        assert!((r[2][1][2] - im).abs() < 1e-16, "{} {}", r[2][1][2], im);
        for (j, i) in [(0, 1), (0, 2), (2, 0), (2, 3)] {
            assert_eq!(r[j][0][i], 0.0);
            assert_eq!(r[j][1][i], 0.0);
        }
        assert!(r[1].iter().flatten().all(|v| v.to_bits() == 0));
    }

    /// Uniform on [−½, ½) (xorshift64).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A stable-looking 13-state plant with ‖A·h‖ ≈ 1 at h = 1 ms (entries ±150 1/s,
    /// −400 1/s on the diagonal).
    fn plant13(next: &mut impl FnMut() -> f64) -> Matrix<13> {
        let mut a = [[0.0; 13]; 13];
        for (i, row) in a.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v = 300.0 * next();
            }
            row[i] -= 400.0;
        }
        a
    }

    /// Gauss–Legendre nodes and weights on [−1, 1] (Newton on `P_n`).
    fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                loop {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        (p0, p1) = (p1, p2);
                    }
                    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        return (x, 2.0 / ((1.0 - x * x) * dp * dp));
                    }
                }
            })
            .collect()
    }

    /// The responses of a 13-state plant with ‖A·h‖ ≈ 1 (the augmented quarter car's
    /// size) against Gauss–Legendre quadrature of their defining integrals, 40 nodes on
    /// an entire integrand (converged to rounding), with `e^{A(h−s)}` by [`transition`].
    /// Observed: ≤ 1.1e-15 relative to the largest entry (AMD EPYC); asserted 1e-14.
    #[test]
    fn harmonic_responses_are_their_integrals() {
        const N: usize = 13;
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let h = 1e-3;
        let a = plant13(&mut next);
        let vs = [
            core::array::from_fn(|i| 2500.0 * next() * (i % 3) as f64),
            core::array::from_fn(|_| 7.0 * next()),
        ];
        for omega in [0.0, 6.0, 25.0, 2000.0] {
            let r = harmonic_responses(&a, omega, h, &vs);
            let nodes = gauss_legendre(40);
            for (j, v) in vs.iter().enumerate() {
                let (mut c, mut s) = ([0.0; N], [0.0; N]);
                for &(x, wt) in &nodes {
                    let t = 0.5 * h * (x + 1.0);
                    let p = transition(&a, h - t);
                    let pv = crate::linalg::mv(&p, v);
                    for i in 0..N {
                        c[i] += 0.5 * h * wt * pv[i] * (omega * t).cos();
                        s[i] += 0.5 * h * wt * pv[i] * (omega * t).sin();
                    }
                }
                let scale = c.iter().chain(&s).fold(0.0f64, |m, x| m.max(x.abs()));
                for i in 0..N {
                    let (ec, es) = ((r[j][0][i] - c[i]).abs(), (r[j][1][i] - s[i]).abs());
                    assert!(
                        ec.max(es) <= 1e-14 * scale,
                        "ω {omega}, v{j}, row {i}: {ec:e} {es:e} of {scale:e}"
                    );
                }
            }
        }
    }

    /// [`step_responses`] against the closed forms of the scalar plant (a value and a
    /// rate vector, scales that are not powers of two, a zero vector) and against
    /// [`step_matrices`]' full `J0`, `J1` on a 13-state plant. Observed: within 7e-16
    /// of the largest entry of each (AMD EPYC); asserted 1e-14.
    #[test]
    fn step_responses_are_the_step_matrices_along_vectors() {
        let (l, h) = (-7.0f64, 0.05f64);
        let e = (l * h).exp();
        let (j0, j1) = ((e - 1.0) / l, (e - 1.0 - l * h) / (l * l));
        let values = [[3.0, 0.0, 0.0, 0.0], [0.0; 4]];
        let rates = [[0.0, 0.0, 0.3, 0.0]];
        let StepResponses {
            phi,
            values: poly,
            rates: flat,
        } = step_responses(&scalar(l), h, &values, &rates);
        assert!((phi[0][0] - e).abs() < 1e-15 && (phi[3][3] - e).abs() < 1e-15);
        assert!(
            (poly[0][0][0] - 3.0 * j0).abs() < 3e-16,
            "{}",
            poly[0][0][0]
        );
        assert!(
            (poly[0][1][0] - 3.0 * j1).abs() < 3e-17,
            "{}",
            poly[0][1][0]
        );
        assert!((flat[0][2] - 0.3 * j0).abs() < 3e-17, "{}", flat[0][2]);
        assert!(poly[1].iter().flatten().all(|v| v.to_bits() == 0));
        assert_eq!((poly[0][0][1], flat[0][0]), (0.0, 0.0));

        const N: usize = 13;
        let mut next = uniform(0x2545_f491_4f6c_dd1d);
        let a = plant13(&mut next);
        let v: [[f64; N]; 2] = [
            core::array::from_fn(|_| 2500.0 * next()),
            core::array::from_fn(|_| next()),
        ];
        let r: [[f64; N]; 2] = [core::array::from_fn(|_| 5.0 * next()), [0.0; N]];
        let full = step_matrices(&a, 1e-3);
        let StepResponses {
            phi,
            values: poly,
            rates: flat,
        } = step_responses(&a, 1e-3, &v, &r);
        let close = |got: &[f64; N], want: &[f64; N], what: &str| {
            let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..N {
                let d = (got[i] - want[i]).abs();
                assert!(d <= 1e-14 * scale, "{what} row {i}: {d:e} of {scale:e}");
            }
        };
        for i in 0..N {
            close(&phi[i], &full.phi[i], "Φ");
        }
        for j in 0..2 {
            close(&poly[j][0], &crate::linalg::mv(&full.j0, &v[j]), "J0·v");
            close(&poly[j][1], &crate::linalg::mv(&full.j1, &v[j]), "J1·v");
            close(&flat[j], &crate::linalg::mv(&full.j0, &r[j]), "J0·r");
        }
    }

    #[test]
    fn exponents_bracket_the_value() {
        for x in [1.0, 0.5, 0.75, 3.0, 1e-300, 1e300, f64::MAX] {
            let e = frexp_exponent(x);
            assert!(2f64.powi(e - 1) <= x && x < 2f64.powi(e), "{x}: {e}");
        }
        assert_eq!(exponent_of(5e-324), -1000);
        assert_eq!(exponent_of(f64::NAN), 0);
    }
}
