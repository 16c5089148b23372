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
//! zero-order-held command enters as `Γ·ū` with `Γ = J0·b`. This is exact up to the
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

/// The harmonic-input matrices of a step of length `h` (s) at `ω` (rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarmonicMatrices<const N: usize> {
    /// `Jc = ∫₀ʰ e^{A(h−s)} cos(ωs) ds` (s).
    pub jc: Matrix<N>,
    /// `Js = ∫₀ʰ e^{A(h−s)} sin(ωs) ds` (s).
    pub js: Matrix<N>,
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

/// `Jc`, `Js` for step length `h` (s) and angular frequency `omega` (rad/s).
pub fn harmonic_matrices<const N: usize>(a: &Matrix<N>, omega: f64, h: f64) -> HarmonicMatrices<N> {
    let e = block_exp(a, h, |m| {
        for i in 0..N {
            m[(N + i, 2 * N + i)] = -omega * h;
            m[(2 * N + i, N + i)] = omega * h;
        }
    });
    let mjs: Matrix<N> = e.block(0, 2 * N);
    HarmonicMatrices {
        jc: e.block(0, N),
        js: mjs.map(|row| row.map(|v| -v)),
    }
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
        let hm = harmonic_matrices(&scalar(l), w, h);
        let (c, sn) = ((w * h).cos(), (w * h).sin());
        // (c − e + i sn)/(−λ + iω) = (c − e + i sn)(−λ − iω)/(λ² + ω²)
        let den = l * l + w * w;
        let re = (-(c - e) * l + sn * w) / den;
        let im = (-(c - e) * w - sn * l) / den;
        assert!((hm.jc[0][0] - re).abs() < 1e-16, "{} {}", hm.jc[0][0], re);
        assert!((hm.js[0][0] - im).abs() < 1e-16, "{} {}", hm.js[0][0], im);
    }
}
