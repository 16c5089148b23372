//! Exact zero-order-hold (ZOH) discretisation of a linear plant.
//!
//! For `ẋ = A·x + B·u` with `u` held constant on `[t_k, t_k + Ts)`:
//!
//! ```text
//! x_{k+1} = Φ·x_k + Γ·u_k,     Φ = e^{A·Ts},     Γ = ∫₀^Ts e^{A·s} ds · B
//! ```
//!
//! Both come from one block exponential (Van Loan 1978, "Computing integrals involving
//! the matrix exponential", IEEE Trans. Autom. Control 23(3), 395–404):
//!
//! ```text
//!       ⎡ A  B ⎤          ⎡ Φ  Γ ⎤
//! exp ( ⎣ 0  0 ⎦ · Ts ) = ⎣ 0  I ⎦
//! ```
//!
//! evaluated by nalgebra's scaling-and-squaring Padé approximant (Higham 2005). No
//! inverse of `A` is needed, so singular `A` (integrators) is fine.
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `A` | continuous state matrix, `n×n` | 1/s (entries of `ẋ` per state) |
//! | `B` | continuous input matrix, `n×m` | `ẋ` per input unit |
//! | `Ts` | sample period | s |
//! | `Φ` | discrete state matrix | – (state per state) |
//! | `Γ` | discrete input matrix | state per input unit |

use nalgebra::DMatrix;

use crate::LqrError;

/// `(Φ, Γ)` of the exact ZOH discretisation of `ẋ = A·x + B·u` at sample period
/// `sample_time` (s), by the Van Loan block exponential (see the module docs).
///
/// `a` is `n×n`, `b` is `n×m`; every entry finite; `sample_time` finite and > 0.
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    sample_time: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    if n == 0 || a.ncols() != n {
        return Err(LqrError::Dimensions(format!(
            "A must be square and non-empty, got {}×{}",
            a.nrows(),
            a.ncols()
        )));
    }
    if b.nrows() != n || m == 0 {
        return Err(LqrError::Dimensions(format!(
            "B must be {n}×m with m ≥ 1, got {}×{}",
            b.nrows(),
            b.ncols()
        )));
    }
    crate::dare::check_finite("A", a)?;
    crate::dare::check_finite("B", b)?;
    if !sample_time.is_finite() || sample_time <= 0.0 {
        return Err(LqrError::InvalidSampleTime(sample_time));
    }
    let mut block = DMatrix::<f64>::zeros(n + m, n + m);
    block.view_mut((0, 0), (n, n)).copy_from(&(a * sample_time));
    block.view_mut((0, n), (n, m)).copy_from(&(b * sample_time));
    let e = crate::dare::expm("[A·Ts, B·Ts]", &block)?;
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gamma = e.view((0, n), (n, m)).into_owned();
    crate::dare::check_finite("e^{A·Ts}", &phi)?;
    crate::dare::check_finite("Γ", &gamma)?;
    Ok((phi, gamma))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar plant `ẋ = a·x + b·u`: `Φ = e^{a·Ts}`, `Γ = b·(e^{a·Ts} − 1)/a` in closed
    /// form. Tolerance 1e-14 relative: the Padé approximant is accurate to a few ulps.
    #[test]
    fn scalar_closed_form() {
        let (a, b, ts) = (-2.0, 3.0, 0.1);
        let (phi, gamma) = zoh(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            ts,
        )
        .unwrap();
        let e = (a * ts).exp();
        assert!((phi[(0, 0)] - e).abs() <= 1e-14 * e);
        let g = b * (e - 1.0) / a;
        assert!((gamma[(0, 0)] - g).abs() <= 1e-14 * g.abs());
    }

    /// A plant whose `A·Ts` is too large for the exponential is an error, at once (it
    /// was a hang: nalgebra's scaling of an overflowing norm).
    #[test]
    fn huge_exponent_is_an_error() {
        for a in [1e40, 1e300, f64::MAX] {
            let e = zoh(
                &DMatrix::from_element(2, 2, a),
                &DMatrix::from_element(2, 1, 1.0),
                0.5,
            )
            .unwrap_err();
            assert!(
                matches!(
                    e,
                    LqrError::ExponentTooLarge { .. } | LqrError::NotFinite(_)
                ),
                "{a}: {e}"
            );
        }
    }

    /// Double integrator `ẍ = u`: `Φ = [[1, Ts], [0, 1]]`, `Γ = [Ts²/2, Ts]` (A singular:
    /// the Van Loan form needs no inverse). Tolerance 1e-15 absolute on O(1) entries.
    #[test]
    fn double_integrator_closed_form() {
        let ts = 0.05;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (phi, gamma) = zoh(&a, &b, ts).unwrap();
        let phi_exact = DMatrix::from_row_slice(2, 2, &[1.0, ts, 0.0, 1.0]);
        let gamma_exact = DMatrix::from_row_slice(2, 1, &[ts * ts / 2.0, ts]);
        assert!((phi - phi_exact).amax() <= 1e-15);
        assert!((gamma - gamma_exact).amax() <= 1e-15);
    }

    #[test]
    fn rejects_bad_input() {
        let a = DMatrix::<f64>::zeros(2, 2);
        let b = DMatrix::<f64>::zeros(2, 1);
        assert_eq!(zoh(&a, &b, 0.0), Err(LqrError::InvalidSampleTime(0.0)));
        assert!(matches!(
            zoh(&a, &DMatrix::zeros(3, 1), 1e-3),
            Err(LqrError::Dimensions(_))
        ));
        let mut bad = a.clone();
        bad[(1, 0)] = f64::NAN;
        assert_eq!(zoh(&bad, &b, 1e-3), Err(LqrError::NotFinite("A")));
    }
}
