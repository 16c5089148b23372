//! Sky-hook and ground-hook damping (Karnopp's sky-hook damper), a baseline controller.
//!
//! ```text
//! ū = −c_sky·ẏs + c_ground·ẏus                                     [N]
//! ```
//!
//! with the measured velocities `ẏs = m_2`, `ẏus = m_4` of [`crate::Measurement::state`].
//!
//! | symbol | meaning | unit | default |
//! |---|---|---|---|
//! | `c_sky` | damper between the sprung mass and an inertial ("sky") reference | N·s/m | 60 |
//! | `c_ground` | damper between the unsprung mass and the ground (ground-hook) | N·s/m | 0 |
//! | `ẏs`, `ẏus` | absolute sprung and unsprung velocities, up positive | m/s | |
//! | `ū` | actuator command | N | |
//!
//! The actuator force pushes the sprung mass up and the unsprung mass down, so
//! `−c_sky·ẏs` damps the body's absolute motion and `+c_ground·ẏus` (a force `−c_ground·ẏus`
//! on the wheel) damps the wheel's. The law is static (no controller state) and ignores
//! the reference: it regulates to rest. With `c_sky = c_ground = 0` it is the passive
//! suspension, bit for bit for every finite measurement: the command is normalised so
//! that a zero command is `+0.0`.
//!
//! Signals: a sky-hook damper has no sliding variable and no equivalent control, so
//! [`crate::Signals`] reports `sigma = integral = equivalent = 0` and
//! `switching = command = ū` (the whole command is feedback).

use crate::{check_non_negative, Controller, Measurement, ParamError, Signals};

/// Karnopp's sky-hook damper on the body plus a ground-hook damper on the wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Skyhook {
    c_sky: f64,
    c_ground: f64,
    last: f64,
}

impl Skyhook {
    /// Default sky-hook damping `c_sky` (N·s/m).
    pub const DEFAULT_SKY: f64 = 60.0;
    /// Default ground-hook damping `c_ground` (N·s/m).
    pub const DEFAULT_GROUND: f64 = 0.0;

    /// A controller with sky-hook damping `c_sky` and ground-hook damping `c_ground`
    /// (both N·s/m, finite and ≥ 0); checked here so that `step` never fails.
    pub fn new(c_sky: f64, c_ground: f64) -> Result<Self, ParamError> {
        check_non_negative("c_sky", c_sky)?;
        check_non_negative("c_ground", c_ground)?;
        Ok(Self {
            c_sky,
            c_ground,
            last: 0.0,
        })
    }

    /// The law in place of the passive damper `bs` (N·s/m, ≥ 0): the command gives the
    /// damper's force back, `ū = −c_sky·ẏs + c_ground·ẏus + bs·(ẏs − ẏus)`, so the
    /// suspension's whole damping force is the sky-hook's and ground-hook's (docs/model.md
    /// §12). It is computed as the plain law with the gains `(c_sky − bs, c_ground − bs)`,
    /// which may be negative. On a semi-active damper (docs/model.md §8.5) this is
    /// Karnopp's clipped sky-hook.
    pub fn replacing(c_sky: f64, c_ground: f64, bs: f64) -> Result<Self, ParamError> {
        check_non_negative("c_sky", c_sky)?;
        check_non_negative("c_ground", c_ground)?;
        check_non_negative("bs", bs)?;
        Ok(Self {
            c_sky: c_sky - bs,
            c_ground: c_ground - bs,
            last: 0.0,
        })
    }

    /// The gains `(c_sky, c_ground)` of the law `ū = −c_sky·ẏs + c_ground·ẏus` (N·s/m):
    /// those given to [`Skyhook::new`], or less the passive damping for
    /// [`Skyhook::replacing`].
    pub fn gains(&self) -> (f64, f64) {
        (self.c_sky, self.c_ground)
    }
}

impl Default for Skyhook {
    /// `c_sky = 60 N·s/m`, `c_ground = 0`.
    fn default() -> Self {
        Self {
            c_sky: Self::DEFAULT_SKY,
            c_ground: Self::DEFAULT_GROUND,
            last: 0.0,
        }
    }
}

/// One sample of the sky-hook law: `ū = −c_sky·x2 + c_ground·x4` (N). The one
/// implementation, shared by [`Skyhook`] and [`crate::lanes::SkyhookLanes`]. The final
/// `+ 0.0` turns a `−0.0` (e.g. zero gains and `x4 < 0`) into `+0.0`, the passive
/// command's bits, and changes no other value.
#[inline(always)]
pub(crate) fn law((c_sky, c_ground): (f64, f64), x: &[f64; 4]) -> f64 {
    law_of((c_sky, c_ground), x)
}

/// [`law`] for any [`crate::Real`].
#[inline(always)]
pub fn law_of<V: crate::Real>((c_sky, c_ground): (V, V), x: &[V; 4]) -> V {
    -c_sky * x[1] + c_ground * x[3] + V::splat(0.0)
}

impl Controller for Skyhook {
    #[inline]
    fn step(&mut self, m: &Measurement, _dt: f64) -> f64 {
        self.last = law((self.c_sky, self.c_ground), &m.state);
        self.last
    }

    fn reset(&mut self) {
        self.last = 0.0;
    }

    fn signals(&self) -> Signals {
        feedback_signals(self.last)
    }
}

/// The [`Signals`] of a static state-feedback law: the whole command is feedback.
#[inline]
pub(crate) fn feedback_signals(command: f64) -> Signals {
    Signals {
        sigma: 0.0,
        integral: 0.0,
        equivalent: 0.0,
        switching: command,
        command,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Passive;

    #[test]
    fn law_matches_hand_computation() {
        let mut c = Skyhook::new(60.0, 15.0).unwrap();
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        // −60·(−0.2) + 15·0.1 = 12 + 1.5
        let u = c.step(&m, 1e-3);
        assert!((u - 13.5).abs() < 1e-13);
        let s = c.signals();
        assert_eq!(s.command, u);
        assert_eq!(s.switching, u);
        assert_eq!((s.sigma, s.integral, s.equivalent), (0.0, 0.0, 0.0));
        c.reset();
        assert_eq!(c.signals(), Signals::default());
    }

    #[test]
    fn replacing_the_passive_damper_gives_its_force_back() {
        // ū = −c_sky·ẏs + c_ground·ẏus + bs·(ẏs − ẏus), within rounding of the form
        let (c_sky, c_ground, bs) = (3000.0, 200.0, 1500.0);
        let mut c = Skyhook::replacing(c_sky, c_ground, bs).unwrap();
        assert_eq!(c.gains(), (1500.0, -1300.0));
        let m = Measurement::regulate([0.01, -0.2, 0.003, 0.1]);
        let want = -c_sky * -0.2 + c_ground * 0.1 + bs * (-0.2 - 0.1);
        assert!((c.step(&m, 1e-3) - want).abs() < 1e-12);
        assert!(Skyhook::replacing(1.0, 1.0, -1.0).is_err());
    }

    #[test]
    fn only_velocities_and_not_the_reference_matter() {
        let mut c = Skyhook::default();
        assert_eq!(c.gains(), (60.0, 0.0));
        let mut m = Measurement::regulate([5.0, 0.5, -3.0, 7.0]);
        let u = c.step(&m, 1e-3);
        assert_eq!(u, -30.0);
        m.reference.position = 1.0;
        m.reference.velocity = 2.0;
        m.state[0] = -1.0;
        m.state[2] = 9.0;
        assert_eq!(c.step(&m, 0.5), u);
    }

    #[test]
    fn zero_dampings_are_the_passive_suspension_bit_for_bit() {
        let mut c = Skyhook::new(0.0, 0.0).unwrap();
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            -1e-300,
            3.7e5,
            -2.2e-7,
            f64::MAX,
            f64::MIN,
        ];
        for &a in &values {
            for &b in &values {
                let m = Measurement::regulate([b, a, -b, b]);
                let m2 = Measurement::regulate([a, a, b, b]);
                let m3 = Measurement::regulate([-a, a, a, -b]);
                for m in [m, m2, m3] {
                    let u = c.step(&m, 1e-3);
                    let p = Passive.step(&m, 1e-3);
                    assert_eq!(u.to_bits(), p.to_bits(), "{m:?}");
                    assert_eq!(u.to_bits(), 0.0f64.to_bits());
                }
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(Skyhook::new(-1.0, 0.0), Err(ParamError::Negative("c_sky")));
        assert_eq!(
            Skyhook::new(1.0, -1e-9),
            Err(ParamError::Negative("c_ground"))
        );
        assert_eq!(
            Skyhook::new(f64::NAN, 0.0),
            Err(ParamError::NotFinite("c_sky"))
        );
        assert_eq!(
            Skyhook::new(0.0, f64::INFINITY),
            Err(ParamError::NotFinite("c_ground"))
        );
    }
}
