//! Quarter-car active suspension (paper eqs. 30–34, docs/model.md §1).
//!
//! ```text
//! ms·ÿs  = −bs(ẏs − ẏus) − ks(ys − yus) + F
//! mus·ÿus =  bs(ẏs − ẏus) + ks(ys − yus) − bt(ẏus − ẏ0) − kt(yus − y0) − F
//! F = ū + d
//! ```
//!
//! | symbol | meaning | unit | paper default |
//! |---|---|---|---|
//! | `ms` | sprung mass | kg | 2.45 |
//! | `mus` | unsprung mass | kg | 1.0 |
//! | `ks` | suspension stiffness | N/m | 900 |
//! | `bs` | suspension damping | N·s/m | 7.5 |
//! | `kt` | tire stiffness | N/m | 2500 |
//! | `bt` | tire damping | N·s/m | 5 |
//! | `ys, yus` | sprung / unsprung displacement from static equilibrium, up positive | m | |
//! | `y0` | road height | m | |
//! | `ū` | actuator command | N | |
//! | `d` | disturbance force added to the command (§IV) | N | |
//!
//! State `x = [ys, ẏs, yus, ẏus]`. The actuator force `F` pushes the sprung mass up and
//! the unsprung mass down. Gravity is absent because displacements are measured from the
//! static equilibrium; the static tire load `(ms + mus)·g` matters only for the
//! relative dynamic tire force indicator.
//!
//! In state-space form `ẋ = A·x + b·F + e_y·y0 + e_v·ẏ0` ([`LinearModel`]).

use crate::{non_negative, positive, ModelError, GRAVITY};

/// Physical parameters of the quarter car (SI units, see the module table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCarParams {
    /// Sprung mass `ms` (kg).
    pub sprung_mass: f64,
    /// Unsprung mass `mus` (kg).
    pub unsprung_mass: f64,
    /// Suspension stiffness `ks` (N/m).
    pub suspension_stiffness: f64,
    /// Suspension damping `bs` (N·s/m).
    pub suspension_damping: f64,
    /// Tire stiffness `kt` (N/m).
    pub tire_stiffness: f64,
    /// Tire damping `bt` (N·s/m).
    pub tire_damping: f64,
}

impl QuarterCarParams {
    /// The paper's values (the Quanser active suspension rig).
    pub const PAPER: Self = Self {
        sprung_mass: 2.45,
        unsprung_mass: 1.0,
        suspension_stiffness: 900.0,
        suspension_damping: 7.5,
        tire_stiffness: 2500.0,
        tire_damping: 5.0,
    };
}

impl Default for QuarterCarParams {
    fn default() -> Self {
        Self::PAPER
    }
}

/// A linear time-invariant plant `ẋ = A·x + b·F + e_y·y0 + e_v·ẏ0` with `N` states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearModel<const N: usize> {
    /// State matrix `A` (1/s and 1/s² entries), row-major.
    pub a: [[f64; N]; N],
    /// Input vector of the actuator force `F` (1/kg).
    pub b_force: [f64; N],
    /// Input vector of the road height `y0` (1/s²).
    pub e_height: [f64; N],
    /// Input vector of the road rate `ẏ0` (1/s).
    pub e_rate: [f64; N],
}

/// The quarter-car plant with validated parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCar {
    p: QuarterCarParams,
}

impl QuarterCar {
    /// Validate the parameters: masses > 0, stiffnesses and dampings ≥ 0, all finite.
    pub fn new(p: QuarterCarParams) -> Result<Self, ModelError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("unsprung_mass", p.unsprung_mass)?;
        non_negative("suspension_stiffness", p.suspension_stiffness)?;
        non_negative("suspension_damping", p.suspension_damping)?;
        non_negative("tire_stiffness", p.tire_stiffness)?;
        non_negative("tire_damping", p.tire_damping)?;
        let car = Self { p };
        // the rows of ÿs and ÿus: the forces over ms and mus
        let m = car.linear_model();
        for (i, mass) in [(1, "sprung_mass"), (3, "unsprung_mass")] {
            let mut row = m.a[i]
                .iter()
                .chain([&m.b_force[i], &m.e_height[i], &m.e_rate[i]]);
            if !row.all(|v| v.is_finite()) {
                return Err(ModelError::Overflow(mass));
            }
        }
        Ok(car)
    }

    /// The parameters.
    pub fn params(&self) -> &QuarterCarParams {
        &self.p
    }

    /// `ẋ` (m/s, m/s²) for state `x`, actuator force `force = ū + d` (N), road height
    /// `y0` (m) and rate `y0_rate` (m/s).
    #[inline]
    pub fn derivative(&self, x: &[f64; 4], force: f64, y0: f64, y0_rate: f64) -> [f64; 4] {
        let p = &self.p;
        let fs = p.suspension_damping * (x[1] - x[3]) + p.suspension_stiffness * (x[0] - x[2]);
        let ft = p.tire_damping * (x[3] - y0_rate) + p.tire_stiffness * (x[2] - y0);
        [
            x[1],
            (-fs + force) / p.sprung_mass,
            x[3],
            (fs - ft - force) / p.unsprung_mass,
        ]
    }

    /// Sprung-mass acceleration `ÿs = (−[bs(x2 − x4) + ks(x1 − x3)] + f + d)·(1/ms)`
    /// (m/s²) for state `x`, actuator force `f` (N) and disturbance force `d` (N) — the
    /// one formula of it (docs/model.md §5, §8); `inv_ms` is `1/ms`, precomputed by
    /// callers in a loop.
    #[inline(always)]
    pub fn sprung_acceleration_inv(&self, x: [f64; 4], f: f64, d: f64, inv_ms: f64) -> f64 {
        self.sprung_acceleration_of(x, f, d, inv_ms)
    }

    /// [`Self::sprung_acceleration_inv`] for any number type with the four operations
    /// (`f64`, or lanes packed in a SIMD vector: the same operations lane by lane).
    #[inline(always)]
    pub fn sprung_acceleration_of<T>(&self, x: [T; 4], f: T, d: T, inv_ms: T) -> T
    where
        T: Copy
            + From<f64>
            + core::ops::Add<Output = T>
            + core::ops::Sub<Output = T>
            + core::ops::Mul<Output = T>
            + core::ops::Neg<Output = T>,
    {
        Self::sprung_acceleration_given(self.suspension_force_of(x), f, d, inv_ms)
    }

    /// The suspension force `bs(ẏs − ẏus) + ks(ys − yus)` (N) of state `x`, for any number
    /// type with the four operations: the part of [`Self::sprung_acceleration_of`] that
    /// depends on the state.
    #[inline(always)]
    pub fn suspension_force_of<T>(&self, x: [T; 4]) -> T
    where
        T: Copy
            + From<f64>
            + core::ops::Add<Output = T>
            + core::ops::Sub<Output = T>
            + core::ops::Mul<Output = T>,
    {
        let p = &self.p;
        Self::suspension_force_given(
            (
                T::from(p.suspension_damping),
                T::from(p.suspension_stiffness),
            ),
            x,
        )
    }

    /// [`Self::suspension_force_of`] given `(bs, ks)` in the number type (one vector of
    /// several cars' coefficients, say): the one formula of the suspension force.
    #[inline(always)]
    pub fn suspension_force_given<T>((bs, ks): (T, T), x: [T; 4]) -> T
    where
        T: Copy
            + core::ops::Add<Output = T>
            + core::ops::Sub<Output = T>
            + core::ops::Mul<Output = T>,
    {
        bs * (x[1] - x[3]) + ks * (x[0] - x[2])
    }

    /// `ÿs = (−suspension + f + d)·(1/ms)` (m/s²) from the suspension force (N), the
    /// actuator force `f` and the disturbance `d` (N): the rest of
    /// [`Self::sprung_acceleration_of`].
    #[inline(always)]
    pub fn sprung_acceleration_given<T>(suspension: T, f: T, d: T, inv_ms: T) -> T
    where
        T: Copy
            + core::ops::Add<Output = T>
            + core::ops::Mul<Output = T>
            + core::ops::Neg<Output = T>,
    {
        (-suspension + f + d) * inv_ms
    }

    /// [`Self::sprung_acceleration_inv`] with `1/ms` computed here.
    pub fn sprung_acceleration(&self, x: &[f64; 4], f: f64, d: f64) -> f64 {
        self.sprung_acceleration_inv(*x, f, d, 1.0 / self.p.sprung_mass)
    }

    /// Static tire load `(ms + mus)·g` (N).
    pub fn static_tire_load(&self) -> f64 {
        (self.p.sprung_mass + self.p.unsprung_mass) * GRAVITY
    }

    /// The state-space matrices of eqs. 31–34.
    pub fn linear_model(&self) -> LinearModel<4> {
        let p = &self.p;
        let (ms, mus) = (p.sprung_mass, p.unsprung_mass);
        let (ks, bs, kt, bt) = (
            p.suspension_stiffness,
            p.suspension_damping,
            p.tire_stiffness,
            p.tire_damping,
        );
        LinearModel {
            a: [
                [0.0, 1.0, 0.0, 0.0],
                [-ks / ms, -bs / ms, ks / ms, bs / ms],
                [0.0, 0.0, 0.0, 1.0],
                [ks / mus, bs / mus, -(ks + kt) / mus, -(bs + bt) / mus],
            ],
            b_force: [0.0, 1.0 / ms, 0.0, -1.0 / mus],
            e_height: [0.0, 0.0, 0.0, kt / mus],
            e_rate: [0.0, 0.0, 0.0, bt / mus],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // matrix algebra reads best with indices
    fn state_space_matches_derivative() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let m = car.linear_model();
        let x = [0.01, -0.3, 0.004, 0.7];
        let (f, y0, v0) = (1.7, 0.002, -0.05);
        let d = car.derivative(&x, f, y0, v0);
        for i in 0..4 {
            let mut s = m.b_force[i] * f + m.e_height[i] * y0 + m.e_rate[i] * v0;
            for j in 0..4 {
                s += m.a[i][j] * x[j];
            }
            assert!((s - d[i]).abs() <= 1e-12 * d[i].abs().max(1.0), "row {i}");
        }
        assert!((car.sprung_acceleration(&x, f, 0.0) - d[1]).abs() < 1e-13);
    }

    #[test]
    fn equilibrium_on_raised_road_is_at_rest() {
        let car = QuarterCar::new(QuarterCarParams::PAPER).unwrap();
        let h = 0.02;
        assert_eq!(car.derivative(&[h, 0.0, h, 0.0], 0.0, h, 0.0), [0.0; 4]);
    }

    #[test]
    fn rejects_non_physical() {
        let mut p = QuarterCarParams::PAPER;
        p.sprung_mass = 0.0;
        assert_eq!(
            QuarterCar::new(p),
            Err(ModelError::NotPositive("sprung_mass"))
        );
        p = QuarterCarParams::PAPER;
        p.tire_damping = f64::NAN;
        assert_eq!(
            QuarterCar::new(p),
            Err(ModelError::NotFinite("tire_damping"))
        );
        p = QuarterCarParams::PAPER;
        p.suspension_stiffness = -1.0;
        assert_eq!(
            QuarterCar::new(p),
            Err(ModelError::Negative("suspension_stiffness"))
        );
        // each in range, but the equations overflow: 900 N/m over 1e-307 kg
        p = QuarterCarParams::PAPER;
        p.sprung_mass = 1e-307;
        assert_eq!(QuarterCar::new(p), Err(ModelError::Overflow("sprung_mass")));
        p = QuarterCarParams::PAPER;
        p.tire_stiffness = f64::MAX;
        p.suspension_stiffness = f64::MAX;
        assert_eq!(
            QuarterCar::new(p),
            Err(ModelError::Overflow("unsprung_mass"))
        );
    }
}
