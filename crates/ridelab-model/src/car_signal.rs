//! The signals a car can measure (docs/model.md §16): what an estimator reads instead of
//! the state, each with its true value and its row of the road-relative output map
//! `y = C·e + D·ū`, `e = [ys − y0, ẏs, yus − y0, ẏus]`.
//!
//! | signal | name | row of `C` | `D` | unit |
//! |---|---|---|---|---|
//! | body velocity | `ys_dot` | `[0, 1, 0, 0]` | 0 | m/s |
//! | wheel velocity | `yus_dot` | `[0, 0, 0, 1]` | 0 | m/s |
//! | body accelerometer | `ys_ddot` | `[−ks, −bs, ks, bs]/ms` | `1/ms` | m/s² |
//! | wheel accelerometer | `yus_ddot` | `[ks, bs, −(ks + kt), −(bs + bt)]/mus` | `−1/mus` | m/s² |
//! | suspension travel | `suspension_travel` | `[1, 0, −1, 0]` | 0 | m |

use core::fmt;

use crate::QuarterCar;

/// A signal a car can measure (names as in the trace).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CarSignal {
    /// Sprung (body) velocity `ẏs` (m/s).
    YsDot,
    /// Unsprung (wheel) velocity `ẏus` (m/s).
    YusDot,
    /// Body accelerometer `ÿs` (m/s²).
    YsDdot,
    /// Wheel accelerometer `ÿus` (m/s²), in [`Self::output_row`] without its road
    /// term `bt·ẏ0/mus`.
    YusDdot,
    /// Suspension travel `ys − yus` (m).
    SuspensionTravel,
}

impl CarSignal {
    /// Every signal, in the order of the module's table.
    pub const ALL: [Self; 5] = [
        Self::YsDot,
        Self::YusDot,
        Self::YsDdot,
        Self::YusDdot,
        Self::SuspensionTravel,
    ];

    /// The signal's name in the trace: `ys_dot`, `yus_dot`, `ys_ddot`, `yus_ddot`,
    /// `suspension_travel`.
    pub fn name(self) -> &'static str {
        match self {
            Self::YsDot => "ys_dot",
            Self::YusDot => "yus_dot",
            Self::YsDdot => "ys_ddot",
            Self::YusDdot => "yus_ddot",
            Self::SuspensionTravel => "suspension_travel",
        }
    }

    /// The signal named `name` (as [`CarSignal::name`]).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The signal's SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::YsDot | Self::YusDot => "m/s",
            Self::YsDdot | Self::YusDdot => "m/s²",
            Self::SuspensionTravel => "m",
        }
    }

    /// The signal's row of `C` (on `e = [ys − y0, ẏs, yus − y0, ẏus]`) and its `D` (on
    /// the previous command `ū_{k−1}`, 1/kg for the accelerations) for `car`.
    pub fn output_row(self, car: &QuarterCar) -> ([f64; 4], f64) {
        let lm = car.linear_model();
        match self {
            Self::YsDot => ([0.0, 1.0, 0.0, 0.0], 0.0),
            Self::YusDot => ([0.0, 0.0, 0.0, 1.0], 0.0),
            Self::YsDdot => (lm.a[1], lm.b_force[1]),
            Self::YusDdot => (lm.a[3], lm.b_force[3]),
            Self::SuspensionTravel => ([1.0, 0.0, -1.0, 0.0], 0.0),
        }
    }
}

impl CarSignal {
    /// The signal's true value (its unit) for the absolute state `x = [ys, ẏs, yus, ẏus]`
    /// of `car`, the force `force = f_a + d` (N) acting between the masses, and the road's
    /// height `y0` (m) and rate `y0_rate` (m/s) under the wheel: the equations of motion of
    /// docs/model.md §1 ([`QuarterCar::derivative`]), the wheel's acceleration with its
    /// road term.
    pub fn value(self, car: &QuarterCar, x: &[f64; 4], force: f64, y0: f64, y0_rate: f64) -> f64 {
        match self {
            Self::YsDot => x[1],
            Self::YusDot => x[3],
            Self::YsDdot => car.derivative(x, force, y0, y0_rate)[1],
            Self::YusDdot => car.derivative(x, force, y0, y0_rate)[3],
            Self::SuspensionTravel => x[0] - x[2],
        }
    }
}

impl fmt::Display for CarSignal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
