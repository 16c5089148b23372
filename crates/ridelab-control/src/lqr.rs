//! Static state feedback `ū = −K·m`, the law of a linear-quadratic regulator (LQR), on
//! `N` measured states and one command.
//!
//! ```text
//! ū_k = −(K1·m1 + K2·m2 + … + KN·mN)                                [N]
//! ```
//!
//! summed in that order (left to right, no fused multiply-add, so every implementation
//! gives the same bits; [`law_of`] is the one formula, also each command's row of
//! [`crate::mimo::StateFeedback`]). The quarter car's is `Lqr<4>` on its measurement
//! `m_k = [ys, ẏs, yus, ẏus]` of [`crate::Measurement::state`] (m, m/s, m, m/s):
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `K1` | gain on the sprung displacement `ys` | N/m |
//! | `K2` | gain on the sprung velocity `ẏs` | N·s/m |
//! | `K3` | gain on the unsprung displacement `yus` | N/m |
//! | `K4` | gain on the unsprung velocity `ẏus` | N·s/m |
//!
//! The gain is given: this crate only runs the law (no allocation, no linear algebra).
//! The discrete LQR design that computes `K` for a nominal car, a sample period and cost
//! weights lives in the `ridelab-design` crate. The law regulates the state to zero and
//! ignores the reference.
//!
//! Signals: no sliding variable and no equivalent control, so [`crate::Signals`] reports
//! `sigma = integral = equivalent = 0` and `switching = command = ū`.

use crate::quarter_car::feedback_signals;
use crate::{Controller, Measurement, ParamError, Signals};

/// State feedback `ū = −K·m` with a fixed gain `K` of `N` measured states (for the
/// quarter car, `N = 4`: N/m, N·s/m, N/m, N·s/m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lqr<const N: usize> {
    gain: [f64; N],
    last: f64,
}

impl<const N: usize> Lqr<N> {
    /// A controller with gain `K = gain` for `ū = −K·m` (for the quarter car `[K_ys (N/m),
    /// K_ẏs (N·s/m), K_yus (N/m), K_ẏus (N·s/m)]`), every component finite (any sign).
    pub fn new(gain: [f64; N]) -> Result<Self, ParamError> {
        if let Some(i) = gain.iter().position(|g| !g.is_finite()) {
            return Err(ParamError::NotFiniteEntry("gain", i));
        }
        Ok(Self { gain, last: 0.0 })
    }

    /// The gain `K`, for `ū = −K·m`.
    pub fn gain(&self) -> [f64; N] {
        self.gain
    }
}

/// One sample of the law `ū = −K·x` (N), summed left to right ([`law_of`] on `f64`),
/// shared by [`Lqr`] and [`crate::lanes::LqrLanes`].
#[inline(always)]
pub(crate) fn law<const N: usize>(k: &[f64; N], x: &[f64; N]) -> f64 {
    law_of(k, x)
}

/// The law `ū = −K·x` (N) for any [`crate::Real`] and any number `N` of states:
/// `ū = −(K1·x1 + K2·x2 + … + KN·xN)`, the products summed left to right
/// ([`dot_of`]). The one implementation of the state-feedback law: the quarter car's
/// ([`Lqr`], [`crate::lanes::LqrLanes`]) and each command's row of
/// [`crate::mimo::StateFeedback`].
#[inline(always)]
pub fn law_of<V: crate::Real, const N: usize>(k: &[V; N], x: &[V; N]) -> V {
    -dot_of(k, x)
}

/// `a1·b1 + a2·b2 + … + aN·bN`, each product rounded, then added left to right from the
/// first (no fused multiply-add, so every implementation gives the same bits; `−0` for
/// `N = 0`). Starting from the first product is the same, bit for bit, as starting from
/// `−0` (`−0 + p = p` for every `p`), which is how `Iterator::sum` of `f64` starts.
#[inline(always)]
pub fn dot_of<V: crate::Real, const N: usize>(a: &[V; N], b: &[V; N]) -> V {
    if N == 0 {
        return V::splat(-0.0);
    }
    let mut s = a[0] * b[0];
    for j in 1..N {
        s = s + a[j] * b[j];
    }
    s
}

impl Controller for Lqr<4> {
    #[inline]
    fn step(&mut self, m: &Measurement, _dt: f64) -> f64 {
        self.last = law(&self.gain, &m.state);
        self.last
    }

    fn reset(&mut self) {
        self.last = 0.0;
    }

    fn signals(&self) -> Signals {
        feedback_signals(self.last)
    }
}

impl<const N: usize> crate::mimo::MultiController<N, 1> for Lqr<N> {
    #[inline]
    fn commands(&mut self, m: &[f64; N], _dt: f64) -> [f64; 1] {
        self.last = law(&self.gain, m);
        [self.last]
    }

    fn reset(&mut self) {
        self.last = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_matches_hand_computation() {
        let mut c = Lqr::new([100.0, -20.0, 3000.0, 0.5]).unwrap();
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        // −(1 + 4 + 9 + 0.05) = −14.05
        let u = c.step(&m, 1e-3);
        assert!((u + 14.05).abs() < 1e-13);
        let s = c.signals();
        assert_eq!(s.command, u);
        assert_eq!(s.switching, u);
        assert_eq!((s.sigma, s.integral, s.equivalent), (0.0, 0.0, 0.0));
        assert_eq!(c.gain(), [100.0, -20.0, 3000.0, 0.5]);
        c.reset();
        assert_eq!(c.signals(), Signals::default());
    }

    #[test]
    fn ignores_the_reference() {
        let mut c = Lqr::new([1.0, 2.0, 3.0, 4.0]).unwrap();
        let mut m = Measurement::regulate([1.0, 1.0, 1.0, 1.0]);
        let u = c.step(&m, 1e-3);
        assert_eq!(u, -10.0);
        m.reference.position = 3.0;
        assert_eq!(c.step(&m, 1e-3), u);
    }

    #[test]
    fn rejects_non_finite_gains() {
        let e = Lqr::new([0.0, f64::NAN, 0.0, 0.0]).unwrap_err();
        assert_eq!(e, ParamError::NotFiniteEntry("gain", 1));
        // the message, written into a buffer (no allocation in this crate)
        struct Buf([u8; 64], usize);
        impl core::fmt::Write for Buf {
            fn write_str(&mut self, s: &str) -> core::fmt::Result {
                self.0[self.1..self.1 + s.len()].copy_from_slice(s.as_bytes());
                self.1 += s.len();
                Ok(())
            }
        }
        let mut b = Buf([0; 64], 0);
        core::fmt::write(&mut b, format_args!("{e}")).unwrap();
        assert_eq!(&b.0[..b.1], "`gain[1]` must be a finite number".as_bytes());
        assert_eq!(
            Lqr::new([0.0, 0.0, 0.0, f64::NEG_INFINITY]),
            Err(ParamError::NotFiniteEntry("gain", 3))
        );
        assert!(Lqr::new([-1e6, 1e6, 0.0, -0.0]).is_ok());
        assert_eq!(
            Lqr::new([1.0, 2.0, 3.0, 4.0, 5.0, f64::INFINITY]),
            Err(ParamError::NotFiniteEntry("gain", 5))
        );
    }

    #[test]
    fn any_number_of_states_one_command() {
        // −(2·1 + (−1)·3 + 0.5·4) = −1 on three states, as a controller of any shape
        use crate::mimo::MultiController;
        let mut c = Lqr::new([2.0, -1.0, 0.5]).unwrap();
        assert_eq!(c.commands(&[1.0, 3.0, 4.0], 1e-3), [-1.0]);
        // the quarter car's as a controller of four signals and one command gives the
        // bits of its step
        let mut q = Lqr::new([112.3, 48.7, -950.1, 3.25]).unwrap();
        let x = [0.01, -0.2, 0.003, 0.1];
        let u = Controller::step(&mut q, &Measurement::regulate(x), 1e-3);
        assert_eq!(q.commands(&x, 1e-3)[0].to_bits(), u.to_bits());
    }
}
