//! A steady-state discrete Kalman filter in current-estimate (predictor–corrector) form,
//! `N` states and `P` measured signals, one held command (docs/model.md §16).
//!
//! For the model `e_{k+1} = Φ·e_k + Γ·ū_k + w_k`, `y_k = C·e_k + D·ū_{k−1} + v_k`
//! (`ū_k` the command held on `[t_k, t_{k+1})`, `ū_{−1} = 0`), each sample `t_k` does
//!
//! ```text
//! x̂⁻_k = Φ·x̂_{k−1} + Γ·ū_{k−1}                 prior (x̂_{−1} = 0, so x̂⁻_0 = 0)
//! ν_k  = y_k − C·x̂⁻_k − D·ū_{k−1}               innovation
//! x̂_k  = x̂⁻_k + L·ν_k                            estimate
//! ```
//!
//! with a fixed gain `L` (`N×P`). [`Kalman::update`] does one sample and returns `x̂_k`;
//! [`Kalman::set_command`] tells the filter the command `ū_k` applied on
//! `[t_k, t_{k+1})`, which the next update uses as `ū_{k−1}`. Until it is called again
//! the last command set stays in force (the hold), `0` after [`Kalman::new`] and
//! [`Kalman::reset`].
//!
//! For the quarter car (`N = 4`) the state is the road-relative
//! `e = [ys − y0, ẏs, yus − y0, ẏus]` (m, m/s, m, m/s), the signals any of `ẏs`, `ẏus`
//! (m/s), `ÿs`, `ÿus` (m/s²) and `ys − yus` (m), the command in N; the gain and the
//! matrices come from `ridelab_design::steady_state_kalman`. The filter itself is
//! generic: it knows nothing of cars.
//!
//! **Evaluation order.** Every sum is a chain of fused multiply-adds ([`crate::mul_add`],
//! one rounding each) started from `+0` and taken in index order, the command last:
//!
//! ```text
//! x̂⁻_i = fma(Γ_i, ū, fma(Φ_{i,N−1}, x̂_{N−1}, … fma(Φ_{i,0}, x̂_0, 0)))
//! ŷ_j  = fma(D_j, ū, fma(C_{j,N−1}, x̂⁻_{N−1}, … fma(C_{j,0}, x̂⁻_0, 0)))
//! ν_j  = y_j − ŷ_j
//! x̂_i  = fma(L_{i,P−1}, ν_{P−1}, … fma(L_{i,0}, ν_0, x̂⁻_i))
//! ```
//!
//! so the result is the same bits on every platform (with or without `std`).
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `Φ` | discrete state matrix, `N×N` | – |
//! | `Γ` | discrete input vector, `N` | state unit per N |
//! | `C` | output matrix, `P×N` | signal unit per state unit |
//! | `D` | feedthrough of `ū_{k−1}`, `P` | signal unit per N |
//! | `L` | Kalman gain, `N×P` | state unit per signal unit |
//! | `ū` | command | N |

use crate::{mul_add, ParamError};

/// A steady-state Kalman filter (current estimate) with `N` states and `P` signals; see
/// the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kalman<const N: usize, const P: usize> {
    phi: [[f64; N]; N],
    gamma: [f64; N],
    c: [[f64; N]; P],
    d: [f64; P],
    gain: [[f64; P]; N],
    estimate: [f64; N],
    command: f64,
}

/// The first non-finite entry of the row-major `rows`, as its flat index.
fn first_non_finite<const R: usize, const K: usize>(rows: &[[f64; K]; R]) -> Option<usize> {
    rows.iter().flatten().position(|v| !v.is_finite())
}

impl<const N: usize, const P: usize> Kalman<N, P> {
    /// A filter for `Φ = phi` (row-major), `Γ = gamma`, `C = c` (row `j` for signal `j`),
    /// `D = d` and the gain `L = gain` (row `i` for state `i`, column `j` for signal `j`),
    /// every entry finite ([`ParamError::NotFiniteEntry`] names the array and the
    /// row-major index of the first one that is not). The estimate and the command start
    /// at zero.
    pub fn new(
        phi: [[f64; N]; N],
        gamma: [f64; N],
        c: [[f64; N]; P],
        d: [f64; P],
        gain: [[f64; P]; N],
    ) -> Result<Self, ParamError> {
        if let Some(i) = first_non_finite(&phi) {
            return Err(ParamError::NotFiniteEntry("phi", i));
        }
        if let Some(i) = first_non_finite(&[gamma]) {
            return Err(ParamError::NotFiniteEntry("gamma", i));
        }
        if let Some(i) = first_non_finite(&c) {
            return Err(ParamError::NotFiniteEntry("c", i));
        }
        if let Some(i) = first_non_finite(&[d]) {
            return Err(ParamError::NotFiniteEntry("d", i));
        }
        if let Some(i) = first_non_finite(&gain) {
            return Err(ParamError::NotFiniteEntry("gain", i));
        }
        Ok(Self {
            phi,
            gamma,
            c,
            d,
            gain,
            estimate: [0.0; N],
            command: 0.0,
        })
    }

    /// Back to the start: `x̂_{−1} = 0` and `ū_{−1} = 0`.
    pub fn reset(&mut self) {
        self.estimate = [0.0; N];
        self.command = 0.0;
    }

    /// The command `u` (N) applied on `[t_k, t_{k+1})`; the next [`Kalman::update`] uses
    /// it as `ū_{k−1}`. It stays in force until set again.
    pub fn set_command(&mut self, u: f64) {
        self.command = u;
    }

    /// One sample: the measurement `y = y_k` (signal units) in, the estimate `x̂_k` out
    /// (state units), by the formulas and in the evaluation order of the module docs.
    pub fn update(&mut self, y: &[f64; P]) -> [f64; N] {
        let u = self.command;
        let prior: [f64; N] = core::array::from_fn(|i| {
            let mut acc = 0.0;
            for (p, x) in self.phi[i].iter().zip(&self.estimate) {
                acc = mul_add(*p, *x, acc);
            }
            mul_add(self.gamma[i], u, acc)
        });
        let innovation: [f64; P] = core::array::from_fn(|j| {
            let mut acc = 0.0;
            for (c, x) in self.c[j].iter().zip(&prior) {
                acc = mul_add(*c, *x, acc);
            }
            y[j] - mul_add(self.d[j], u, acc)
        });
        self.estimate = core::array::from_fn(|i| {
            let mut acc = prior[i];
            for (l, v) in self.gain[i].iter().zip(&innovation) {
                acc = mul_add(*l, *v, acc);
            }
            acc
        });
        self.estimate
    }

    /// The last estimate `x̂_k` (zeros before the first update).
    pub fn estimate(&self) -> [f64; N] {
        self.estimate
    }

    /// The command the next update takes as `ū_{k−1}` (N).
    pub fn command(&self) -> f64 {
        self.command
    }

    /// The gain `L` (row `i` for state `i`).
    pub fn gain(&self) -> [[f64; P]; N] {
        self.gain
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One state, one signal, numbers chosen so every step is exact in binary floating
    /// point (dyadic values), so the check is `==`: `Φ = 0.5`, `Γ = 2`, `C = 3`,
    /// `D = 0.25`, `L = 0.125`.
    #[test]
    fn update_follows_its_formulas_by_hand() {
        let mut k = Kalman::<1, 1>::new([[0.5]], [2.0], [[3.0]], [0.25], [[0.125]]).unwrap();
        // k = 0: x̂⁻ = 0.5·0 + 2·0 = 0; ν = 8 − 0 − 0 = 8; x̂ = 0 + 0.125·8 = 1
        assert_eq!(k.update(&[8.0]), [1.0]);
        k.set_command(1.0);
        // k = 1: x̂⁻ = 0.5·1 + 2·1 = 2.5; ν = 10 − 3·2.5 − 0.25·1 = 2.25;
        //        x̂ = 2.5 + 0.125·2.25 = 2.78125
        assert_eq!(k.update(&[10.0]), [2.78125]);
        // k = 2, the command held (1): x̂⁻ = 0.5·2.78125 + 2 = 3.390625;
        //        ν = 4 − 10.171875 − 0.25 = −6.421875; x̂ = 3.390625 − 0.802734375
        assert_eq!(k.update(&[4.0]), [2.587890625]);
        assert_eq!(k.estimate(), [2.587890625]);
        k.reset();
        assert_eq!(k.estimate(), [0.0]);
        assert_eq!(k.command(), 0.0);
        assert_eq!(k.update(&[8.0]), [1.0]);
    }

    /// Two states, two signals: each output against the module's formulas written out
    /// with plain arithmetic (the fma chains round less, so 1e-15 relative: a few ulps).
    #[test]
    fn update_matches_the_formulas_in_two_dimensions() {
        let phi = [[0.9, 0.1], [-0.2, 0.95]];
        let gamma = [0.01, 0.2];
        let c = [[1.0, 0.0], [0.3, -0.7]];
        let d = [0.0, 0.5];
        let l = [[0.4, 0.1], [0.05, -0.3]];
        let mut k = Kalman::<2, 2>::new(phi, gamma, c, d, l).unwrap();
        let mut x = [0.0f64; 2];
        let mut u_prev = 0.0;
        for step in 0..20 {
            let y = [(step as f64 * 0.7).sin(), (step as f64 * 0.3).cos()];
            let prior = [
                phi[0][0] * x[0] + phi[0][1] * x[1] + gamma[0] * u_prev,
                phi[1][0] * x[0] + phi[1][1] * x[1] + gamma[1] * u_prev,
            ];
            let nu = [
                y[0] - (c[0][0] * prior[0] + c[0][1] * prior[1] + d[0] * u_prev),
                y[1] - (c[1][0] * prior[0] + c[1][1] * prior[1] + d[1] * u_prev),
            ];
            x = [
                prior[0] + l[0][0] * nu[0] + l[0][1] * nu[1],
                prior[1] + l[1][0] * nu[0] + l[1][1] * nu[1],
            ];
            let got = k.update(&y);
            for i in 0..2 {
                assert!(
                    (got[i] - x[i]).abs() <= 1e-15 * (1.0 + x[i].abs()),
                    "{got:?} {x:?}"
                );
            }
            u_prev = step as f64 - 3.0;
            k.set_command(u_prev);
        }
    }

    #[test]
    fn rejects_non_finite_entries() {
        let ok = || {
            (
                [[0.5, 0.0], [0.0, 0.5]],
                [1.0, 0.0],
                [[1.0, 0.0]],
                [0.0],
                [[0.1], [0.2]],
            )
        };
        let (phi, g, c, d, l) = ok();
        assert!(Kalman::<2, 1>::new(phi, g, c, d, l).is_ok());
        let mut bad = phi;
        bad[1][0] = f64::NAN;
        assert_eq!(
            Kalman::<2, 1>::new(bad, g, c, d, l),
            Err(ParamError::NotFiniteEntry("phi", 2))
        );
        assert_eq!(
            Kalman::<2, 1>::new(phi, [1.0, f64::INFINITY], c, d, l),
            Err(ParamError::NotFiniteEntry("gamma", 1))
        );
        assert_eq!(
            Kalman::<2, 1>::new(phi, g, [[f64::NAN, 0.0]], d, l),
            Err(ParamError::NotFiniteEntry("c", 0))
        );
        assert_eq!(
            Kalman::<2, 1>::new(phi, g, c, [f64::NEG_INFINITY], l),
            Err(ParamError::NotFiniteEntry("d", 0))
        );
        assert_eq!(
            Kalman::<2, 1>::new(phi, g, c, d, [[0.1], [f64::NAN]]),
            Err(ParamError::NotFiniteEntry("gain", 1))
        );
    }
}
