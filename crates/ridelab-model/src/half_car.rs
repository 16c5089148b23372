//! Half car: the pitch-plane active suspension (docs/model.md §14).
//!
//! A rigid body with heave `z` and pitch `θ` (nose up positive) on a front axle at `a`
//! ahead of the centre of gravity and a rear axle at `b` behind it; each axle `i ∈ {f, r}`
//! has its suspension spring and damper, an actuator force `fi` in parallel with them, an
//! unsprung mass and a tire. Small angles: the body's corner displacements are
//!
//! ```text
//! zbf = z + a·θ          zbr = z − b·θ
//! ```
//!
//! and the force of axle `i` on the body (up positive; the wheel feels `−Fi`) is
//!
//! ```text
//! Fi = −ksi(zbi − zi) − bsi(żbi − żi) + fi          fi = ūi + d
//! ```
//!
//! with `ūi` the axle's held command and `d` the disturbance force, added to *each* axle's
//! command. The equations of motion:
//!
//! ```text
//! ms·z̈  = Ff + Fr
//! I·θ̈   = a·Ff − b·Fr
//! mf·z̈f = −Ff − ktf(zf − yf) − btf(żf − ẏf)
//! mr·z̈r = −Fr − ktr(zr − yr) − btr(żr − ẏr)
//! ```
//!
//! | symbol | key | meaning | unit | default |
//! |---|---|---|---|---:|
//! | `ms` | `sprung_mass` | body mass | kg | 690 |
//! | `I` | `pitch_inertia` | body pitch moment of inertia about the centre of gravity | kg·m² | 1222 |
//! | `a` | `front_distance` | centre of gravity to the front axle | m | 1.3 |
//! | `b` | `rear_distance` | centre of gravity to the rear axle | m | 1.5 |
//! | `ksf`, `ksr` | `front_/rear_suspension_stiffness` | suspension springs | N/m | 18 000, 22 000 |
//! | `bsf`, `bsr` | `front_/rear_suspension_damping` | suspension dampers | N·s/m | 1 000, 1 000 |
//! | `mf`, `mr` | `front_/rear_unsprung_mass` | unsprung masses | kg | 40, 45 |
//! | `ktf`, `ktr` | `front_/rear_tire_stiffness` | tire stiffnesses | N/m | 200 000, 200 000 |
//! | `btf`, `btr` | `front_/rear_tire_damping` | tire dampings | N·s/m | 0, 0 |
//! | `z`, `θ` | | body heave (m) at the centre of gravity and pitch (rad, nose up) | m, rad | |
//! | `zf`, `zr` | | front / rear unsprung displacement, up positive | m | |
//! | `yf`, `yr` | | front / rear road height under the wheel | m | |
//! | `ūf`, `ūr` | | held actuator commands | N | |
//! | `d` | | disturbance force added to each axle's command | N | |
//!
//! The defaults are illustrative round values for one side of a mid-size car, not any
//! particular vehicle. Displacements are measured from the static equilibrium, so gravity
//! is absent.
//!
//! # State space
//!
//! State `x = [z, ż, θ, θ̇, zf, żf, zr, żr]` (indices [`Z`] … [`ZR_DOT`]), commands
//! `ū = [ūf, ūr]` ([`FRONT`], [`REAR`]), exogenous inputs `w = [yf, yr, d]`
//! ([`ROAD_FRONT`], [`ROAD_REAR`], [`DISTURBANCE`]):
//!
//! ```text
//! ẋ = A·x + B·ū + Σ_c (value_c·w_c + rate_c·ẇ_c)
//! ```
//!
//! a [`MimoPlant`]`<8, 2>` ([`HalfCar::linear_model`]). A road acts through its tire's
//! stiffness on the height and its damping on the rate; the disturbance, being added to
//! both commands, has the value vector `B·[1, 1]ᵀ` and no rate.
//!
//! With first-order actuators (`τ·ḟai = ūi − fai`, one `τ` for both axles) the lag states
//! are appended, `x = [.., fa_f, fa_r]` ([`FA_FRONT`], [`FA_REAR`]), `N = 10`, and
//! `fi = fai + d` ([`HalfCarPlant`]).
//!
//! # Corner coordinates and the decoupling theorem
//!
//! Each corner is measured as `[zbi, żbi, zi, żi]` ([`HalfCar::corners`]); the body is
//! recovered from the two corners by `z = (b·zbf + a·zbr)/(a + b)`,
//! `θ = (zbf − zbr)/(a + b)` ([`HalfCar::state_from_corners`]). The corner's static share
//! of the body is `msf = ms·b/(a + b)` front and `msr = ms·a/(a + b)` rear
//! ([`HalfCar::corner_masses`]).
//!
//! In corner coordinates the body's mass matrix is
//! `(1/L²)·[[ms·b² + I, ms·a·b − I], [ms·a·b − I, ms·a² + I]]`, `L = a + b`. When
//! `I = ms·a·b` it is `diag(msf, msr)`, so the half car is *exactly* two quarter cars
//! (docs/model.md §1), each with its corner mass and that axle's springs, dampers,
//! unsprung mass and tire ([`HalfCar::corner_quarter_cars`]). The tests check the model
//! against that theorem.

use alloc::vec;

use crate::plant::{ActuatorModel, Channel, MimoOutputRow, MimoPlant};
use crate::{non_negative, positive, ModelError, QuarterCarParams};

/// Index of the body heave `z` (m) in the state.
pub const Z: usize = 0;
/// Index of the body heave rate `ż` (m/s).
pub const Z_DOT: usize = 1;
/// Index of the body pitch `θ` (rad, nose up).
pub const THETA: usize = 2;
/// Index of the body pitch rate `θ̇` (rad/s).
pub const THETA_DOT: usize = 3;
/// Index of the front unsprung displacement `zf` (m).
pub const ZF: usize = 4;
/// Index of the front unsprung velocity `żf` (m/s).
pub const ZF_DOT: usize = 5;
/// Index of the rear unsprung displacement `zr` (m).
pub const ZR: usize = 6;
/// Index of the rear unsprung velocity `żr` (m/s).
pub const ZR_DOT: usize = 7;
/// Index of the front actuator's lag state `fa_f` (N), first-order actuators only.
pub const FA_FRONT: usize = 8;
/// Index of the rear actuator's lag state `fa_r` (N), first-order actuators only.
pub const FA_REAR: usize = 9;

/// Index of the front axle among the commands (and in per-axle arrays).
pub const FRONT: usize = 0;
/// Index of the rear axle among the commands (and in per-axle arrays).
pub const REAR: usize = 1;

/// Index of the front road `yf` (m) among the exogenous inputs.
pub const ROAD_FRONT: usize = 0;
/// Index of the rear road `yr` (m) among the exogenous inputs.
pub const ROAD_REAR: usize = 1;
/// Index of the disturbance force `d` (N) among the exogenous inputs.
pub const DISTURBANCE: usize = 2;

/// Physical parameters of the half car (SI units, see the module table); the fields are
/// named as the keys of `[vehicle]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCarParams {
    /// Body mass `ms` (kg).
    pub sprung_mass: f64,
    /// Body pitch moment of inertia about the centre of gravity `I` (kg·m²).
    pub pitch_inertia: f64,
    /// Centre of gravity to the front axle `a` (m).
    pub front_distance: f64,
    /// Centre of gravity to the rear axle `b` (m).
    pub rear_distance: f64,
    /// Front suspension stiffness `ksf` (N/m).
    pub front_suspension_stiffness: f64,
    /// Rear suspension stiffness `ksr` (N/m).
    pub rear_suspension_stiffness: f64,
    /// Front suspension damping `bsf` (N·s/m).
    pub front_suspension_damping: f64,
    /// Rear suspension damping `bsr` (N·s/m).
    pub rear_suspension_damping: f64,
    /// Front unsprung mass `mf` (kg).
    pub front_unsprung_mass: f64,
    /// Rear unsprung mass `mr` (kg).
    pub rear_unsprung_mass: f64,
    /// Front tire stiffness `ktf` (N/m).
    pub front_tire_stiffness: f64,
    /// Rear tire stiffness `ktr` (N/m).
    pub rear_tire_stiffness: f64,
    /// Front tire damping `btf` (N·s/m).
    pub front_tire_damping: f64,
    /// Rear tire damping `btr` (N·s/m).
    pub rear_tire_damping: f64,
}

impl HalfCarParams {
    /// docs/model.md §14's defaults: illustrative round values for one side of a
    /// mid-size car.
    pub const DEFAULT: Self = Self {
        sprung_mass: 690.0,
        pitch_inertia: 1222.0,
        front_distance: 1.3,
        rear_distance: 1.5,
        front_suspension_stiffness: 18_000.0,
        rear_suspension_stiffness: 22_000.0,
        front_suspension_damping: 1_000.0,
        rear_suspension_damping: 1_000.0,
        front_unsprung_mass: 40.0,
        rear_unsprung_mass: 45.0,
        front_tire_stiffness: 200_000.0,
        rear_tire_stiffness: 200_000.0,
        front_tire_damping: 0.0,
        rear_tire_damping: 0.0,
    };
}

impl Default for HalfCarParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The half car with validated parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCar {
    p: HalfCarParams,
}

impl HalfCar {
    /// Validate the parameters: masses, inertia, distances and stiffnesses finite and
    /// `> 0`, dampings finite and `≥ 0`; the error names the key.
    pub fn new(p: HalfCarParams) -> Result<Self, ModelError> {
        positive("sprung_mass", p.sprung_mass)?;
        positive("pitch_inertia", p.pitch_inertia)?;
        positive("front_distance", p.front_distance)?;
        positive("rear_distance", p.rear_distance)?;
        positive("front_suspension_stiffness", p.front_suspension_stiffness)?;
        positive("rear_suspension_stiffness", p.rear_suspension_stiffness)?;
        non_negative("front_suspension_damping", p.front_suspension_damping)?;
        non_negative("rear_suspension_damping", p.rear_suspension_damping)?;
        positive("front_unsprung_mass", p.front_unsprung_mass)?;
        positive("rear_unsprung_mass", p.rear_unsprung_mass)?;
        positive("front_tire_stiffness", p.front_tire_stiffness)?;
        positive("rear_tire_stiffness", p.rear_tire_stiffness)?;
        non_negative("front_tire_damping", p.front_tire_damping)?;
        non_negative("rear_tire_damping", p.rear_tire_damping)?;
        let car = Self { p };
        // the rows of z̈, θ̈, z̈f and z̈r: the forces (and moments) over their mass (inertia)
        let m = car.linear_model();
        for (i, mass) in [
            (Z_DOT, "sprung_mass"),
            (THETA_DOT, "pitch_inertia"),
            (ZF_DOT, "front_unsprung_mass"),
            (ZR_DOT, "rear_unsprung_mass"),
        ] {
            let mut row = m.a[i]
                .iter()
                .chain(m.commands.iter().map(|c| &c[i]))
                .chain(m.inputs.iter().flat_map(|c| [&c.value[i], &c.rate[i]]));
            if !row.all(|v| v.is_finite()) {
                return Err(ModelError::Overflow(mass));
            }
        }
        if !car.wheelbase().is_finite() {
            return Err(ModelError::NotFinite("front_distance + rear_distance"));
        }
        Ok(car)
    }

    /// The parameters.
    pub fn params(&self) -> &HalfCarParams {
        &self.p
    }

    /// The wheelbase `L = a + b` (m).
    pub fn wheelbase(&self) -> f64 {
        self.p.front_distance + self.p.rear_distance
    }

    /// The delay `τ = (a + b)/V` (s) after which the rear wheel meets the road the front
    /// wheel met, at the speed `speed = V` (m/s, finite, `> 0`).
    pub fn rear_delay(&self, speed: f64) -> Result<f64, ModelError> {
        positive("speed", speed)?;
        Ok(self.wheelbase() / speed)
    }

    /// The corners' static shares of the body `[ms·b/(a + b), ms·a/(a + b)]` (kg, front,
    /// rear).
    pub fn corner_masses(&self) -> [f64; 2] {
        let p = &self.p;
        let l = self.wheelbase();
        [
            p.sprung_mass * p.rear_distance / l,
            p.sprung_mass * p.front_distance / l,
        ]
    }

    /// The quarter car of each corner (front, rear): its corner mass
    /// ([`Self::corner_masses`]) and that axle's suspension, unsprung mass and tire. The
    /// half car is exactly these two when `I = ms·a·b` (module docs); otherwise they are
    /// the corner models of the per-axle laws (docs/model.md §14).
    pub fn corner_quarter_cars(&self) -> [QuarterCarParams; 2] {
        let p = &self.p;
        let [mcf, mcr] = self.corner_masses();
        [
            QuarterCarParams {
                sprung_mass: mcf,
                unsprung_mass: p.front_unsprung_mass,
                suspension_stiffness: p.front_suspension_stiffness,
                suspension_damping: p.front_suspension_damping,
                tire_stiffness: p.front_tire_stiffness,
                tire_damping: p.front_tire_damping,
            },
            QuarterCarParams {
                sprung_mass: mcr,
                unsprung_mass: p.rear_unsprung_mass,
                suspension_stiffness: p.rear_suspension_stiffness,
                suspension_damping: p.rear_suspension_damping,
                tire_stiffness: p.rear_tire_stiffness,
                tire_damping: p.rear_tire_damping,
            },
        ]
    }

    /// The corner measurement vectors `[zbi, żbi, zi, żi]` (m, m/s, m, m/s) of the state
    /// `x`, front then rear: `zbf = z + a·θ`, `zbr = z − b·θ`.
    pub fn corners(&self, x: &[f64; 8]) -> [[f64; 4]; 2] {
        let (a, b) = (self.p.front_distance, self.p.rear_distance);
        [
            [
                x[Z] + a * x[THETA],
                x[Z_DOT] + a * x[THETA_DOT],
                x[ZF],
                x[ZF_DOT],
            ],
            [
                x[Z] - b * x[THETA],
                x[Z_DOT] - b * x[THETA_DOT],
                x[ZR],
                x[ZR_DOT],
            ],
        ]
    }

    /// The state recovered from the two corners `[zbi, żbi, zi, żi]`:
    /// `z = (b·zbf + a·zbr)/(a + b)`, `θ = (zbf − zbr)/(a + b)` and the same for the rates;
    /// the inverse of [`Self::corners`].
    pub fn state_from_corners(&self, front: &[f64; 4], rear: &[f64; 4]) -> [f64; 8] {
        let (a, b) = (self.p.front_distance, self.p.rear_distance);
        let l = a + b;
        [
            (b * front[0] + a * rear[0]) / l,
            (b * front[1] + a * rear[1]) / l,
            (front[0] - rear[0]) / l,
            (front[1] - rear[1]) / l,
            front[2],
            front[3],
            rear[2],
            rear[3],
        ]
    }

    /// The static equilibrium on the road heights `yf0` (front) and `yr0` (rear), m:
    /// `zf = zbf = yf0`, `zr = zbr = yr0`, velocities 0.
    pub fn rest_state(&self, yf0: f64, yr0: f64) -> [f64; 8] {
        self.state_from_corners(&[yf0, 0.0, yf0, 0.0], &[yr0, 0.0, yr0, 0.0])
    }

    /// The axle forces on the body `[Ff, Fr]` (N), `Fi = −ksi(zbi − zi) − bsi(żbi − żi) +
    /// fi`, for the state `x` and the actuator forces `f = [ff, fr]` (N, each `ūi + d`).
    pub fn axle_forces(&self, x: &[f64; 8], f: &[f64; 2]) -> [f64; 2] {
        let p = &self.p;
        let [cf, cr] = self.corners(x);
        [
            -p.front_suspension_stiffness * (cf[0] - cf[2])
                - p.front_suspension_damping * (cf[1] - cf[3])
                + f[FRONT],
            -p.rear_suspension_stiffness * (cr[0] - cr[2])
                - p.rear_suspension_damping * (cr[1] - cr[3])
                + f[REAR],
        ]
    }

    /// `ẋ` for the state `x`, the actuator forces `f = [ff, fr]` (N, each `ūi + d`), the
    /// road heights `y = [yf, yr]` (m) and their rates `y_rate` (m/s): the equations of
    /// motion of the module docs.
    pub fn derivative(
        &self,
        x: &[f64; 8],
        f: &[f64; 2],
        y: &[f64; 2],
        y_rate: &[f64; 2],
    ) -> [f64; 8] {
        let p = &self.p;
        let [ff, fr] = self.axle_forces(x, f);
        let (a, b) = (p.front_distance, p.rear_distance);
        let tire_f = p.front_tire_stiffness * (x[ZF] - y[FRONT])
            + p.front_tire_damping * (x[ZF_DOT] - y_rate[FRONT]);
        let tire_r = p.rear_tire_stiffness * (x[ZR] - y[REAR])
            + p.rear_tire_damping * (x[ZR_DOT] - y_rate[REAR]);
        [
            x[Z_DOT],
            (ff + fr) / p.sprung_mass,
            x[THETA_DOT],
            (a * ff - b * fr) / p.pitch_inertia,
            x[ZF_DOT],
            (-ff - tire_f) / p.front_unsprung_mass,
            x[ZR_DOT],
            (-fr - tire_r) / p.rear_unsprung_mass,
        ]
    }

    /// The state-space model `ẋ = A·x + B·f + Σ_c (value_c·w_c + rate_c·ẇ_c)` with the
    /// commands taken as the actuator forces (ideal actuators) and the inputs
    /// `[yf, yr, d]` ([`ROAD_FRONT`], [`ROAD_REAR`], [`DISTURBANCE`]). Units: `A` 1/s,
    /// 1/s²; `B` (m/s²)/N and (rad/s²)/N; roads (m/s²)/m on the value and 1/s on the rate.
    pub fn linear_model(&self) -> MimoPlant<8, 2> {
        let p = &self.p;
        let (ms, inertia, a, b) = (
            p.sprung_mass,
            p.pitch_inertia,
            p.front_distance,
            p.rear_distance,
        );
        let (ksf, ksr, bsf, bsr) = (
            p.front_suspension_stiffness,
            p.rear_suspension_stiffness,
            p.front_suspension_damping,
            p.rear_suspension_damping,
        );
        let (mf, mr) = (p.front_unsprung_mass, p.rear_unsprung_mass);
        let (ktf, ktr, btf, btr) = (
            p.front_tire_stiffness,
            p.rear_tire_stiffness,
            p.front_tire_damping,
            p.rear_tire_damping,
        );
        // the passive parts of Ff and Fr as rows over x (N per state unit)
        let f_front = [-ksf, -bsf, -ksf * a, -bsf * a, ksf, bsf, 0.0, 0.0];
        let f_rear = [-ksr, -bsr, ksr * b, bsr * b, 0.0, 0.0, ksr, bsr];
        let mut am = [[0.0; 8]; 8];
        am[Z][Z_DOT] = 1.0;
        am[THETA][THETA_DOT] = 1.0;
        am[ZF][ZF_DOT] = 1.0;
        am[ZR][ZR_DOT] = 1.0;
        for j in 0..8 {
            am[Z_DOT][j] = (f_front[j] + f_rear[j]) / ms;
            am[THETA_DOT][j] = (a * f_front[j] - b * f_rear[j]) / inertia;
            am[ZF_DOT][j] = -f_front[j] / mf;
            am[ZR_DOT][j] = -f_rear[j] / mr;
        }
        am[ZF_DOT][ZF] -= ktf / mf;
        am[ZF_DOT][ZF_DOT] -= btf / mf;
        am[ZR_DOT][ZR] -= ktr / mr;
        am[ZR_DOT][ZR_DOT] -= btr / mr;
        let mut front = [0.0; 8];
        front[Z_DOT] = 1.0 / ms;
        front[THETA_DOT] = a / inertia;
        front[ZF_DOT] = -1.0 / mf;
        let mut rear = [0.0; 8];
        rear[Z_DOT] = 1.0 / ms;
        rear[THETA_DOT] = -b / inertia;
        rear[ZR_DOT] = -1.0 / mr;
        let unit = |i: usize, v: f64| -> [f64; 8] {
            core::array::from_fn(|k| if k == i { v } else { 0.0 })
        };
        let disturbance: [f64; 8] = core::array::from_fn(|k| front[k] + rear[k]);
        MimoPlant {
            a: am,
            commands: [front, rear],
            inputs: vec![
                Channel {
                    value: unit(ZF_DOT, ktf / mf),
                    rate: unit(ZF_DOT, btf / mf),
                },
                Channel {
                    value: unit(ZR_DOT, ktr / mr),
                    rate: unit(ZR_DOT, btr / mr),
                },
                Channel {
                    value: disturbance,
                    rate: [0.0; 8],
                },
            ],
        }
    }
}

/// The half car with its two actuators (the same model for both axles), as a plant of
/// `N = 8 + 2·(actuator states)` states: 8 (ideal) or 10 (first order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfCarPlant {
    car: HalfCar,
    actuator: ActuatorModel,
}

impl HalfCarPlant {
    /// The car driven through `actuator` on both axles (a time constant must be finite
    /// and `> 0`).
    pub fn new(car: HalfCar, actuator: ActuatorModel) -> Result<Self, ModelError> {
        if let ActuatorModel::FirstOrder { time_constant } = actuator {
            positive("time_constant", time_constant)?;
        }
        Ok(Self { car, actuator })
    }

    /// The car.
    pub fn car(&self) -> &HalfCar {
        &self.car
    }

    /// The actuator (both axles).
    pub fn actuator(&self) -> ActuatorModel {
        self.actuator
    }

    /// The number of states `N` (8 or 10).
    pub fn states(&self) -> usize {
        8 + 2 * self.actuator.states()
    }

    /// The state-space model with `N` states; `None` if `N` is not [`Self::states`].
    /// Commands `[ūf, ūr]` (N); inputs `[yf, yr, d]` ([`ROAD_FRONT`], [`ROAD_REAR`],
    /// [`DISTURBANCE`]). With first-order actuators the lag states [`FA_FRONT`],
    /// [`FA_REAR`] drive the masses as the ideal forces did, `ḟai = (ūi − fai)/τ`, and the
    /// disturbance still enters directly (`fi = fai + d`).
    pub fn linear<const N: usize>(&self) -> Option<MimoPlant<N, 2>> {
        self.car.linear_model().with_actuator(self.actuator)
    }

    /// The static equilibrium on the road heights `yf0`, `yr0` (m) with `N` states
    /// ([`HalfCar::rest_state`], the actuator lags at 0 N).
    pub fn rest_state<const N: usize>(&self, yf0: f64, yr0: f64) -> [f64; N] {
        let x = self.car.rest_state(yf0, yr0);
        core::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0))
    }

    /// The recorded outputs of docs/model.md §14 as rows `y = c·x + D·ū + f·[yf, yr, d]`,
    /// in this order: `z_ddot` (m/s²), `theta_ddot` (rad/s²), `travel_front`,
    /// `travel_rear` (m, `zbi − zi`), `tire_force_front`, `tire_force_rear` (N, dynamic,
    /// `kti(zi − yi)`). The accelerations use the force acting now: the held command
    /// (in `D`) for ideal actuators, the lag state (in `c`) for first-order ones; `d`
    /// enters through `f`. `None` if `N` is not [`Self::states`].
    pub fn output_matrices<const N: usize>(&self) -> Option<[MimoOutputRow<N, 2>; 6]> {
        let [a, b, c, d, e, f] = self
            .ideal_output_rows()
            .map(|r| r.with_actuator(self.actuator));
        Some([a?, b?, c?, d?, e?, f?])
    }

    /// [`Self::output_matrices`] of the car with ideal actuators (8 states).
    fn ideal_output_rows(&self) -> [MimoOutputRow<8, 2>; 6] {
        let p = self.car.params();
        let lm = self.car.linear_model();
        let (a, b) = (p.front_distance, p.rear_distance);
        let (ktf, ktr) = (p.front_tire_stiffness, p.rear_tire_stiffness);
        // an acceleration row of A, the force entering as the command
        let acceleration = |name, r: usize| {
            let per_force = [lm.commands[FRONT][r], lm.commands[REAR][r]];
            MimoOutputRow {
                name,
                state: lm.a[r],
                command: per_force,
                inputs: vec![0.0, 0.0, per_force[FRONT] + per_force[REAR]],
            }
        };
        let row = |name, entries: &[(usize, f64)], inputs| MimoOutputRow {
            name,
            state: core::array::from_fn(|j| {
                entries
                    .iter()
                    .filter(|(k, _)| *k == j)
                    .map(|(_, v)| v)
                    .sum()
            }),
            command: [0.0; 2],
            inputs,
        };
        [
            acceleration("z_ddot", Z_DOT),
            acceleration("theta_ddot", THETA_DOT),
            row(
                "travel_front",
                &[(Z, 1.0), (THETA, a), (ZF, -1.0)],
                vec![0.0; 3],
            ),
            row(
                "travel_rear",
                &[(Z, 1.0), (THETA, -b), (ZR, -1.0)],
                vec![0.0; 3],
            ),
            row("tire_force_front", &[(ZF, ktf)], vec![-ktf, 0.0, 0.0]),
            row("tire_force_rear", &[(ZR, ktr)], vec![0.0, -ktr, 0.0]),
        ]
    }
}

impl From<HalfCar> for HalfCarPlant {
    fn from(car: HalfCar) -> Self {
        Self::new(car, ActuatorModel::Ideal).expect("the ideal actuator has no parameters")
    }
}
