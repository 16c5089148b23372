//! Static state feedback `ū = −K·m`, the law of a linear-quadratic regulator (LQR).
//!
//! ```text
//! ū_k = −(K1·m1 + K2·m2 + K3·m3 + K4·m4)                           [N]
//! ```
//!
//! with the measurement `m_k = [ys, ẏs, yus, ẏus]` of [`crate::Measurement::state`]
//! (m, m/s, m, m/s), summed in that order (left to right, no fused multiply-add, so every
//! implementation gives the same bits).
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `K1` | gain on the sprung displacement `ys` | N/m |
//! | `K2` | gain on the sprung velocity `ẏs` | N·s/m |
//! | `K3` | gain on the unsprung displacement `yus` | N/m |
//! | `K4` | gain on the unsprung velocity `ẏus` | N·s/m |
//!
//! The gain is given: this crate only runs the law (no allocation, no linear algebra).
//! The discrete LQR design that computes `K` for a nominal quarter car, a sample period
//! and cost weights lives in the `ridelab-design` crate. The law regulates the state to
//! zero and ignores the reference.
//!
//! Signals: no sliding variable and no equivalent control, so [`crate::Signals`] reports
//! `sigma = integral = equivalent = 0` and `switching = command = ū`.

use crate::{skyhook::feedback_signals, Controller, Measurement, ParamError, Signals};

/// State feedback `ū = −K·m` with a fixed gain `K` (N/m, N·s/m, N/m, N·s/m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lqr {
    gain: [f64; 4],
    last: f64,
}

/// Names of the gain's components (in the order of `[ys, ẏs, yus, ẏus]`), for errors.
const GAIN_NAMES: [&str; 4] = ["gain[0]", "gain[1]", "gain[2]", "gain[3]"];

impl Lqr {
    /// A controller with gain `K = gain` for `ū = −K·m`: `[K_ys (N/m), K_ẏs (N·s/m),
    /// K_yus (N/m), K_ẏus (N·s/m)]`, every component finite (any sign).
    pub fn new(gain: [f64; 4]) -> Result<Self, ParamError> {
        for (g, name) in gain.iter().zip(GAIN_NAMES) {
            if !g.is_finite() {
                return Err(ParamError::NotFinite(name));
            }
        }
        Ok(Self { gain, last: 0.0 })
    }

    /// The gain `K` (N/m, N·s/m, N/m, N·s/m), for `ū = −K·m`.
    pub fn gain(&self) -> [f64; 4] {
        self.gain
    }
}

/// One sample of the law `ū = −K·x` (N), summed left to right. The one implementation,
/// shared by [`Lqr`] and [`crate::lanes::LqrLanes`].
#[inline(always)]
pub(crate) fn law(k: &[f64; 4], x: &[f64; 4]) -> f64 {
    law_of(k, x)
}

/// [`law`] for any [`crate::Real`] and any number `N` of states:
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

impl Controller for Lqr {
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
        assert_eq!(
            Lqr::new([0.0, f64::NAN, 0.0, 0.0]),
            Err(ParamError::NotFinite(GAIN_NAMES[1]))
        );
        assert_eq!(
            Lqr::new([0.0, 0.0, 0.0, f64::NEG_INFINITY]),
            Err(ParamError::NotFinite(GAIN_NAMES[3]))
        );
        assert!(Lqr::new([-1e6, 1e6, 0.0, -0.0]).is_ok());
    }
}
