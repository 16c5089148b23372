//! Full car: heave, pitch and roll on four corners (SPEC §16, built on the half car of
//! §14, [`crate::half_car`]).
//!
//! A rigid body with heave `z`, pitch `θ` (nose up positive) and roll `φ` (left side up
//! positive) on four corners `i ∈ {fl, fr, rl, rr}` (front left, front right, rear left,
//! rear right) at `(x_i, y_i)` from the centre of gravity, `x` forward and `y` to the left:
//!
//! ```text
//! x_fl = x_fr = a        x_rl = x_rr = −b
//! y_fl = +t_f/2          y_fr = −t_f/2          y_rl = +t_r/2          y_rr = −t_r/2
//! ```
//!
//! Each corner has its suspension spring and damper, an actuator force `f_i` in parallel
//! with them, an unsprung mass and a tire; the front corners share the front values of the
//! half car's keys, the rear corners the rear values. Small angles: the body's corner
//! displacements are
//!
//! ```text
//! zb_i = z + x_i·θ + y_i·φ
//! ```
//!
//! and the force of corner `i` on the body (up positive; the wheel feels `−F_i`) is
//!
//! ```text
//! F_i = −k_i(zb_i − z_i) − c_i(żb_i − ż_i) + f_i          f_i = ū_i + d
//! ```
//!
//! with `ū_i` the corner's held command and `d` the disturbance force, added to *each*
//! corner's command. The equations of motion:
//!
//! ```text
//! ms·z̈   = Σ_i F_i
//! Iy·θ̈   = Σ_i x_i·F_i
//! Ix·φ̈   = Σ_i y_i·F_i
//! m_i·z̈_i = −F_i − kt_i(z_i − y0_i) − bt_i(ż_i − ẏ0_i)
//! ```
//!
//! | symbol | key | meaning | unit | default |
//! |---|---|---|---|---:|
//! | `ms` | `sprung_mass` | body mass | kg | 690 |
//! | `Iy` | `pitch_inertia` | body pitch moment of inertia about the centre of gravity | kg·m² | 1222 |
//! | `Ix` | `roll_inertia` | body roll moment of inertia about the centre of gravity | kg·m² | 400 |
//! | `a` | `front_distance` | centre of gravity to the front axle | m | 1.3 |
//! | `b` | `rear_distance` | centre of gravity to the rear axle | m | 1.5 |
//! | `t_f` | `front_track` | distance between the front wheels | m | 1.5 |
//! | `t_r` | `rear_track` | distance between the rear wheels | m | 1.5 |
//! | `k_i` | `front_/rear_suspension_stiffness` | suspension spring of each front / rear corner | N/m | 18 000, 22 000 |
//! | `c_i` | `front_/rear_suspension_damping` | suspension damper of each front / rear corner | N·s/m | 1 000, 1 000 |
//! | `m_i` | `front_/rear_unsprung_mass` | unsprung mass of each front / rear wheel | kg | 40, 45 |
//! | `kt_i` | `front_/rear_tire_stiffness` | tire stiffness of each front / rear wheel | N/m | 200 000, 200 000 |
//! | `bt_i` | `front_/rear_tire_damping` | tire damping of each front / rear wheel | N·s/m | 0, 0 |
//! | `z`, `θ`, `φ` | | body heave (m) at the centre of gravity, pitch (rad, nose up), roll (rad, left up) | m, rad, rad | |
//! | `z_i` | | unsprung displacement of corner `i`, up positive | m | |
//! | `y0_i` | | road height under wheel `i` | m | |
//! | `ū_i` | | held actuator command of corner `i` | N | |
//! | `d` | | disturbance force added to each corner's command | N | |
//!
//! The defaults are illustrative round values, not any particular vehicle. Displacements
//! are measured from the static equilibrium, so gravity is absent.
//!
//! # State space
//!
//! State `x = [z, ż, θ, θ̇, φ, φ̇, z_fl, ż_fl, z_fr, ż_fr, z_rl, ż_rl, z_rr, ż_rr]` (14,
//! indices [`Z`] … [`Z_RR_DOT`]), commands `ū = [ū_fl, ū_fr, ū_rl, ū_rr]` ([`FL`], [`FR`],
//! [`RL`], [`RR`]), exogenous inputs `w = [y0_fl, y0_fr, y0_rl, y0_rr, d]` ([`ROAD_FL`] …
//! [`ROAD_RR`], [`DISTURBANCE`]):
//!
//! ```text
//! ẋ = A·x + B·ū + Σ_c (value_c·w_c + rate_c·ẇ_c)
//! ```
//!
//! a [`MimoPlant`]`<14, 4>` ([`FullCar::linear_model`]). A road acts on its own wheel
//! through the tire's stiffness on the height (`kt_i/m_i`) and its damping on the rate
//! (`bt_i/m_i`); the disturbance, being added to all four commands, has the value vector
//! `B·[1, 1, 1, 1]ᵀ` and no rate.
//!
//! With first-order actuators (`τ·ḟa_i = ū_i − fa_i`, one `τ` for the four corners) the lag
//! states are appended in corner order, `x = [.., fa_fl, fa_fr, fa_rl, fa_rr]` ([`FA_FL`]
//! … [`FA_RR`]), `N = 18`, and `f_i = fa_i + d` ([`FullCarPlant`]).
//!
//! # Corner coordinates
//!
//! Each corner is measured as `[zb_i, żb_i, z_i, ż_i]` ([`FullCar::corners`]). Four body
//! corner displacements over-determine the three body coordinates `q = [z, θ, φ]`
//! (`zb = G·q`, `G` the 4 × 3 matrix of rows `[1, x_i, y_i]`); [`FullCar::state_from_corners`]
//! takes the least-squares solution `q = (GᵀG)⁻¹·Gᵀ·zb`, which for this geometry
//! (`Σ y_i = Σ x_i·y_i = 0`) is, with the axle means `m_f = (zb_fl + zb_fr)/2`,
//! `m_r = (zb_rl + zb_rr)/2`,
//!
//! ```text
//! z = (b·m_f + a·m_r)/(a + b)      θ = (m_f − m_r)/(a + b)
//! φ = (t_f·(zb_fl − zb_fr) + t_r·(zb_rl − zb_rr))/(t_f² + t_r²)
//! ```
//!
//! (the same for the rates). It is exact when the four corners are consistent, i.e. lie
//! on one plane (`zb = G·q` for some `q`, as [`FullCar::corners`] makes them); otherwise
//! it discards the warp `(zb_fl − zb_fr)/t_f − (zb_rl − zb_rr)/t_r`, the one combination
//! no rigid body can take. The corner's static share of the body is `ms·b/(2(a + b))` at
//! each front corner and `ms·a/(2(a + b))` at each rear one ([`FullCar::corner_masses`]).
//!
//! # Rest state
//!
//! [`FullCar::rest_state`] is the static equilibrium of the linear springs on the four
//! road heights `y0_i` (velocities 0, no force): `K·q = forcing` with `K` the stiffness
//! matrix of the seven displacements, solved exactly. Eliminating the wheels (each
//! corner's suspension and tire in series, `ke_i = k_i·kt_i/(k_i + kt_i)`), the body
//! satisfies `Gᵀ·diag(ke)·(G·q − y0) = 0`, whose solution is, with the road's axle means
//! `ȳ_f`, `ȳ_r` and cross slopes `δ_f = y0_fl − y0_fr`, `δ_r = y0_rl − y0_rr`,
//!
//! ```text
//! z = (b·ȳ_f + a·ȳ_r)/(a + b)      θ = (ȳ_f − ȳ_r)/(a + b)
//! φ = (ke_f·t_f·δ_f + ke_r·t_r·δ_r)/(ke_f·t_f² + ke_r·t_r²)
//! z_i = y0_i + k_i·(zb_i − y0_i)/(k_i + kt_i)
//! ```
//!
//! When the four heights are coplanar the body lies on their plane and every spring is at
//! its static length (`zb_i = z_i = y0_i`). Otherwise the body cannot sit on all four: it
//! takes the stiffness-weighted roll above, the residual `r_i = zb_i − y0_i` is a pure
//! warp (`r_fl = −r_fr`, `r_rl = −r_rr`), and the springs carry the static warp preload
//! `F_i = −ke_i·r_i`, balanced in heave, pitch and roll.
//!
//! # Symmetric car
//!
//! The left and right corners of an axle share their parameters, so with equal left and
//! right roads and the same command left and right the motion stays symmetric: `φ ≡ 0`,
//! `z_fl = z_fr`, `z_rl = z_rr`, and in the coordinates `z, θ, (z_fl + z_fr)/2,
//! (z_rl + z_rr)/2` the full car is two half cars of half the body each (`ms/2`, `Iy/2`,
//! the same axles; SPEC §16; tested).

use alloc::vec;
use alloc::vec::Vec;

use crate::plant::{ActuatorModel, Channel, MimoOutputRow, MimoPlant};
use crate::{positive, ModelError, QuarterCarParams};

/// Index of the body heave `z` (m) in the state.
pub const Z: usize = 0;
/// Index of the body heave rate `ż` (m/s).
pub const Z_DOT: usize = 1;
/// Index of the body pitch `θ` (rad, nose up).
pub const THETA: usize = 2;
/// Index of the body pitch rate `θ̇` (rad/s).
pub const THETA_DOT: usize = 3;
/// Index of the body roll `φ` (rad, left side up).
pub const PHI: usize = 4;
/// Index of the body roll rate `φ̇` (rad/s).
pub const PHI_DOT: usize = 5;
/// Index of the front-left unsprung displacement `z_fl` (m).
pub const Z_FL: usize = 6;
/// Index of the front-left unsprung velocity `ż_fl` (m/s).
pub const Z_FL_DOT: usize = 7;
/// Index of the front-right unsprung displacement `z_fr` (m).
pub const Z_FR: usize = 8;
/// Index of the front-right unsprung velocity `ż_fr` (m/s).
pub const Z_FR_DOT: usize = 9;
/// Index of the rear-left unsprung displacement `z_rl` (m).
pub const Z_RL: usize = 10;
/// Index of the rear-left unsprung velocity `ż_rl` (m/s).
pub const Z_RL_DOT: usize = 11;
/// Index of the rear-right unsprung displacement `z_rr` (m).
pub const Z_RR: usize = 12;
/// Index of the rear-right unsprung velocity `ż_rr` (m/s).
pub const Z_RR_DOT: usize = 13;
/// Index of the front-left actuator's lag state `fa_fl` (N), first-order actuators only.
pub const FA_FL: usize = 14;
/// Index of the front-right actuator's lag state `fa_fr` (N), first-order actuators only.
pub const FA_FR: usize = 15;
/// Index of the rear-left actuator's lag state `fa_rl` (N), first-order actuators only.
pub const FA_RL: usize = 16;
/// Index of the rear-right actuator's lag state `fa_rr` (N), first-order actuators only.
pub const FA_RR: usize = 17;

/// Index of the front-left corner among the commands (and in per-corner arrays).
pub const FL: usize = 0;
/// Index of the front-right corner among the commands (and in per-corner arrays).
pub const FR: usize = 1;
/// Index of the rear-left corner among the commands (and in per-corner arrays).
pub const RL: usize = 2;
/// Index of the rear-right corner among the commands (and in per-corner arrays).
pub const RR: usize = 3;
/// The corners in their order.
pub const CORNERS: [usize; 4] = [FL, FR, RL, RR];

/// Index of the front-left road `y0_fl` (m) among the exogenous inputs.
pub const ROAD_FL: usize = 0;
/// Index of the front-right road `y0_fr` (m) among the exogenous inputs.
pub const ROAD_FR: usize = 1;
/// Index of the rear-left road `y0_rl` (m) among the exogenous inputs.
pub const ROAD_RL: usize = 2;
/// Index of the rear-right road `y0_rr` (m) among the exogenous inputs.
pub const ROAD_RR: usize = 3;
/// Index of the disturbance force `d` (N) among the exogenous inputs.
pub const DISTURBANCE: usize = 4;

/// Index of corner `i`'s unsprung displacement `z_i` (m) in the state.
pub const fn wheel(i: usize) -> usize {
    Z_FL + 2 * i
}

/// Physical parameters of the full car (SI units, see the module table); the fields are
/// named as the keys of `[vehicle]`. Front values apply to both front corners, rear values
/// to both rear corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullCarParams {
    /// Body mass `ms` (kg).
    pub sprung_mass: f64,
    /// Body pitch moment of inertia about the centre of gravity `Iy` (kg·m²).
    pub pitch_inertia: f64,
    /// Body roll moment of inertia about the centre of gravity `Ix` (kg·m²).
    pub roll_inertia: f64,
    /// Centre of gravity to the front axle `a` (m).
    pub front_distance: f64,
    /// Centre of gravity to the rear axle `b` (m).
    pub rear_distance: f64,
    /// Distance between the front wheels `t_f` (m).
    pub front_track: f64,
    /// Distance between the rear wheels `t_r` (m).
    pub rear_track: f64,
    /// Suspension stiffness of each front corner `k_f` (N/m).
    pub front_suspension_stiffness: f64,
    /// Suspension stiffness of each rear corner `k_r` (N/m).
    pub rear_suspension_stiffness: f64,
    /// Suspension damping of each front corner `c_f` (N·s/m).
    pub front_suspension_damping: f64,
    /// Suspension damping of each rear corner `c_r` (N·s/m).
    pub rear_suspension_damping: f64,
    /// Unsprung mass of each front wheel `m_f` (kg).
    pub front_unsprung_mass: f64,
    /// Unsprung mass of each rear wheel `m_r` (kg).
    pub rear_unsprung_mass: f64,
    /// Tire stiffness of each front wheel `kt_f` (N/m).
    pub front_tire_stiffness: f64,
    /// Tire stiffness of each rear wheel `kt_r` (N/m).
    pub rear_tire_stiffness: f64,
    /// Tire damping of each front wheel `bt_f` (N·s/m).
    pub front_tire_damping: f64,
    /// Tire damping of each rear wheel `bt_r` (N·s/m).
    pub rear_tire_damping: f64,
}

impl FullCarParams {
    /// SPEC §16's defaults: §14's values with `roll_inertia` 400 kg·m² and both tracks
    /// 1.5 m (illustrative round values).
    pub const DEFAULT: Self = Self {
        sprung_mass: 690.0,
        pitch_inertia: 1222.0,
        roll_inertia: 400.0,
        front_distance: 1.3,
        rear_distance: 1.5,
        front_track: 1.5,
        rear_track: 1.5,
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

    /// The keys shared with the half car (docs/model.md §14), the body and the axles as
    /// they are (its `sprung_mass` and `pitch_inertia` are the whole body's).
    pub fn pitch_plane(&self) -> crate::HalfCarParams {
        crate::HalfCarParams {
            sprung_mass: self.sprung_mass,
            pitch_inertia: self.pitch_inertia,
            front_distance: self.front_distance,
            rear_distance: self.rear_distance,
            front_suspension_stiffness: self.front_suspension_stiffness,
            rear_suspension_stiffness: self.rear_suspension_stiffness,
            front_suspension_damping: self.front_suspension_damping,
            rear_suspension_damping: self.rear_suspension_damping,
            front_unsprung_mass: self.front_unsprung_mass,
            rear_unsprung_mass: self.rear_unsprung_mass,
            front_tire_stiffness: self.front_tire_stiffness,
            rear_tire_stiffness: self.rear_tire_stiffness,
            front_tire_damping: self.front_tire_damping,
            rear_tire_damping: self.rear_tire_damping,
        }
    }
}

impl Default for FullCarParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// One corner's parameters, taken from its axle's values (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Corner {
    /// `x_i` (m): `a` front, `−b` rear.
    x: f64,
    /// `y_i` (m): `±t/2`, left positive.
    y: f64,
    k: f64,
    c: f64,
    m: f64,
    kt: f64,
    bt: f64,
}

/// The full car with validated parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullCar {
    p: FullCarParams,
}

impl FullCar {
    /// Validate the parameters: masses, inertias, distances, tracks and stiffnesses finite
    /// and `> 0`, dampings finite and `≥ 0`; the error names the key.
    pub fn new(p: FullCarParams) -> Result<Self, ModelError> {
        // the keys it shares with the half car, checked as the half car checks them
        crate::HalfCar::new(p.pitch_plane())?;
        positive("roll_inertia", p.roll_inertia)?;
        positive("front_track", p.front_track)?;
        positive("rear_track", p.rear_track)?;
        Ok(Self { p })
    }

    /// The parameters.
    pub fn params(&self) -> &FullCarParams {
        &self.p
    }

    /// The wheelbase `L = a + b` (m).
    pub fn wheelbase(&self) -> f64 {
        self.p.front_distance + self.p.rear_distance
    }

    /// The delay `τ = (a + b)/V` (s) after which each rear wheel meets the road its front
    /// wheel met, at the speed `speed = V` (m/s, finite, `> 0`).
    pub fn rear_delay(&self, speed: f64) -> Result<f64, ModelError> {
        positive("speed", speed)?;
        Ok(self.wheelbase() / speed)
    }

    /// The corners' positions `(x_i, y_i)` (m) from the centre of gravity, in corner order:
    /// `(a, t_f/2)`, `(a, −t_f/2)`, `(−b, t_r/2)`, `(−b, −t_r/2)`.
    pub fn corner_positions(&self) -> [(f64, f64); 4] {
        let p = &self.p;
        let (a, b) = (p.front_distance, p.rear_distance);
        let (hf, hr) = (0.5 * p.front_track, 0.5 * p.rear_track);
        [(a, hf), (a, -hf), (-b, hr), (-b, -hr)]
    }

    fn corner(&self, i: usize) -> Corner {
        let p = &self.p;
        let (x, y) = self.corner_positions()[i];
        if i == FL || i == FR {
            Corner {
                x,
                y,
                k: p.front_suspension_stiffness,
                c: p.front_suspension_damping,
                m: p.front_unsprung_mass,
                kt: p.front_tire_stiffness,
                bt: p.front_tire_damping,
            }
        } else {
            Corner {
                x,
                y,
                k: p.rear_suspension_stiffness,
                c: p.rear_suspension_damping,
                m: p.rear_unsprung_mass,
                kt: p.rear_tire_stiffness,
                bt: p.rear_tire_damping,
            }
        }
    }

    /// The corners' static shares of the body (kg), in corner order: `ms·b/(2(a + b))` at
    /// each front corner, `ms·a/(2(a + b))` at each rear one.
    pub fn corner_masses(&self) -> [f64; 4] {
        let p = &self.p;
        let l2 = 2.0 * self.wheelbase();
        let front = p.sprung_mass * p.rear_distance / l2;
        let rear = p.sprung_mass * p.front_distance / l2;
        [front, front, rear, rear]
    }

    /// The quarter car of each corner (corner order): its corner mass
    /// ([`Self::corner_masses`]) and that axle's suspension, unsprung mass and tire — the
    /// corner models of the per-corner laws (SPEC §16).
    pub fn corner_quarter_cars(&self) -> [QuarterCarParams; 4] {
        let masses = self.corner_masses();
        core::array::from_fn(|i| {
            let c = self.corner(i);
            QuarterCarParams {
                sprung_mass: masses[i],
                unsprung_mass: c.m,
                suspension_stiffness: c.k,
                suspension_damping: c.c,
                tire_stiffness: c.kt,
                tire_damping: c.bt,
            }
        })
    }

    /// The corner measurement vectors `[zb_i, żb_i, z_i, ż_i]` (m, m/s, m, m/s) of the
    /// state `x`, in corner order: `zb_i = z + x_i·θ + y_i·φ`, `żb_i = ż + x_i·θ̇ + y_i·φ̇`.
    pub fn corners(&self, x: &[f64; 14]) -> [[f64; 4]; 4] {
        let pos = self.corner_positions();
        core::array::from_fn(|i| {
            let (xi, yi) = pos[i];
            let w = wheel(i);
            [
                x[Z] + xi * x[THETA] + yi * x[PHI],
                x[Z_DOT] + xi * x[THETA_DOT] + yi * x[PHI_DOT],
                x[w],
                x[w + 1],
            ]
        })
    }

    /// The state recovered from the four corners `[zb_i, żb_i, z_i, ż_i]` (corner order):
    /// the body's `z`, `θ`, `φ` by least squares over the four `zb_i` (module docs:
    /// `z = (b·m_f + a·m_r)/(a + b)`, `θ = (m_f − m_r)/(a + b)` with the axle means `m_f`,
    /// `m_r`, and `φ = (t_f·(zb_fl − zb_fr) + t_r·(zb_rl − zb_rr))/(t_f² + t_r²)`), the
    /// same for the rates, the wheels as measured. The inverse of [`Self::corners`] (exact
    /// when the corners are consistent).
    pub fn state_from_corners(&self, c: &[[f64; 4]; 4]) -> [f64; 14] {
        let p = &self.p;
        let (a, b) = (p.front_distance, p.rear_distance);
        let (tf, tr) = (p.front_track, p.rear_track);
        let l = a + b;
        let body = |k: usize| -> [f64; 3] {
            let mf = 0.5 * (c[FL][k] + c[FR][k]);
            let mr = 0.5 * (c[RL][k] + c[RR][k]);
            [
                (b * mf + a * mr) / l,
                (mf - mr) / l,
                (tf * (c[FL][k] - c[FR][k]) + tr * (c[RL][k] - c[RR][k])) / (tf * tf + tr * tr),
            ]
        };
        let [z, theta, phi] = body(0);
        let [z_dot, theta_dot, phi_dot] = body(1);
        let mut x = [0.0; 14];
        x[Z] = z;
        x[Z_DOT] = z_dot;
        x[THETA] = theta;
        x[THETA_DOT] = theta_dot;
        x[PHI] = phi;
        x[PHI_DOT] = phi_dot;
        for (i, corner) in c.iter().enumerate() {
            x[wheel(i)] = corner[2];
            x[wheel(i) + 1] = corner[3];
        }
        x
    }

    /// The static equilibrium on the road heights `y0 = [y0_fl, y0_fr, y0_rl, y0_rr]` (m),
    /// velocities 0, no force: the exact solution of the springs' `K·q = forcing` (module
    /// docs, "Rest state"). Coplanar heights put the body on their plane with every spring
    /// at its static length; otherwise the springs carry a static warp preload.
    pub fn rest_state(&self, y0: [f64; 4]) -> [f64; 14] {
        let p = &self.p;
        let (a, b) = (p.front_distance, p.rear_distance);
        let (tf, tr) = (p.front_track, p.rear_track);
        let l = a + b;
        let series = |i: usize| {
            let c = self.corner(i);
            c.k * c.kt / (c.k + c.kt)
        };
        let (kef, ker) = (series(FL), series(RL));
        let yf = 0.5 * (y0[FL] + y0[FR]);
        let yr = 0.5 * (y0[RL] + y0[RR]);
        let mut x = [0.0; 14];
        x[Z] = (b * yf + a * yr) / l;
        x[THETA] = (yf - yr) / l;
        x[PHI] = (kef * tf * (y0[FL] - y0[FR]) + ker * tr * (y0[RL] - y0[RR]))
            / (kef * tf * tf + ker * tr * tr);
        for (i, (xi, yi)) in self.corner_positions().into_iter().enumerate() {
            let c = self.corner(i);
            let zb = x[Z] + xi * x[THETA] + yi * x[PHI];
            x[wheel(i)] = y0[i] + c.k * (zb - y0[i]) / (c.k + c.kt);
        }
        x
    }

    /// The corner forces on the body `F_i = −k_i(zb_i − z_i) − c_i(żb_i − ż_i) + f_i` (N,
    /// corner order) for the state `x` and the actuator forces `f` (N, each `ū_i + d`).
    pub fn corner_forces(&self, x: &[f64; 14], f: &[f64; 4]) -> [f64; 4] {
        let cs = self.corners(x);
        core::array::from_fn(|i| {
            let c = self.corner(i);
            -c.k * (cs[i][0] - cs[i][2]) - c.c * (cs[i][1] - cs[i][3]) + f[i]
        })
    }

    /// `ẋ` for the state `x`, the actuator forces `f` (N, each `ū_i + d`), the road heights
    /// `y` (m) and their rates `y_rate` (m/s), all in corner order: the equations of motion
    /// of the module docs.
    pub fn derivative(
        &self,
        x: &[f64; 14],
        f: &[f64; 4],
        y: &[f64; 4],
        y_rate: &[f64; 4],
    ) -> [f64; 14] {
        let p = &self.p;
        let forces = self.corner_forces(x, f);
        let mut xd = [0.0; 14];
        xd[Z] = x[Z_DOT];
        xd[THETA] = x[THETA_DOT];
        xd[PHI] = x[PHI_DOT];
        let (mut heave, mut pitch, mut roll) = (0.0, 0.0, 0.0);
        for (i, fi) in forces.iter().enumerate() {
            let c = self.corner(i);
            heave += fi;
            pitch += c.x * fi;
            roll += c.y * fi;
            let w = wheel(i);
            let tire = c.kt * (x[w] - y[i]) + c.bt * (x[w + 1] - y_rate[i]);
            xd[w] = x[w + 1];
            xd[w + 1] = (-fi - tire) / c.m;
        }
        xd[Z_DOT] = heave / p.sprung_mass;
        xd[THETA_DOT] = pitch / p.pitch_inertia;
        xd[PHI_DOT] = roll / p.roll_inertia;
        xd
    }

    /// The state-space model `ẋ = A·x + B·f + Σ_c (value_c·w_c + rate_c·ẇ_c)` with the
    /// commands taken as the actuator forces (ideal actuators; columns [`FL`] … [`RR`]) and
    /// the inputs `[y0_fl, y0_fr, y0_rl, y0_rr, d]` ([`ROAD_FL`] … [`ROAD_RR`],
    /// [`DISTURBANCE`]). Units: `A` 1/s, 1/s²; `B` (m/s²)/N and (rad/s²)/N; roads
    /// (m/s²)/m on the value and 1/s on the rate.
    pub fn linear_model(&self) -> MimoPlant<14, 4> {
        let p = &self.p;
        let mut am = [[0.0; 14]; 14];
        am[Z][Z_DOT] = 1.0;
        am[THETA][THETA_DOT] = 1.0;
        am[PHI][PHI_DOT] = 1.0;
        let mut commands = [[0.0; 14]; 4];
        let mut inputs = Vec::with_capacity(5);
        for i in CORNERS {
            let c = self.corner(i);
            let w = wheel(i);
            // the passive part of F_i as a row over x (N per state unit)
            let mut force = [0.0; 14];
            force[Z] = -c.k;
            force[THETA] = -c.k * c.x;
            force[PHI] = -c.k * c.y;
            force[w] = c.k;
            force[Z_DOT] = -c.c;
            force[THETA_DOT] = -c.c * c.x;
            force[PHI_DOT] = -c.c * c.y;
            force[w + 1] = c.c;
            for j in 0..14 {
                am[Z_DOT][j] += force[j] / p.sprung_mass;
                am[THETA_DOT][j] += c.x * force[j] / p.pitch_inertia;
                am[PHI_DOT][j] += c.y * force[j] / p.roll_inertia;
                am[w + 1][j] = -force[j] / c.m;
            }
            am[w][w + 1] = 1.0;
            am[w + 1][w] -= c.kt / c.m;
            am[w + 1][w + 1] -= c.bt / c.m;
            let col = &mut commands[i];
            col[Z_DOT] = 1.0 / p.sprung_mass;
            col[THETA_DOT] = c.x / p.pitch_inertia;
            col[PHI_DOT] = c.y / p.roll_inertia;
            col[w + 1] = -1.0 / c.m;
            let unit = |v: f64| -> [f64; 14] {
                core::array::from_fn(|k| if k == w + 1 { v } else { 0.0 })
            };
            inputs.push(Channel {
                value: unit(c.kt / c.m),
                rate: unit(c.bt / c.m),
            });
        }
        let disturbance: [f64; 14] = core::array::from_fn(|k| {
            commands[FL][k] + commands[FR][k] + commands[RL][k] + commands[RR][k]
        });
        inputs.push(Channel {
            value: disturbance,
            rate: [0.0; 14],
        });
        MimoPlant {
            a: am,
            commands,
            inputs,
        }
    }
}

/// The full car with its four actuators (the same model at every corner), as a plant of
/// `N = 14 + 4·(actuator states)` states: 14 (ideal) or 18 (first order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullCarPlant {
    car: FullCar,
    actuator: ActuatorModel,
}

impl FullCarPlant {
    /// The car driven through `actuator` at every corner (a time constant must be finite
    /// and `> 0`).
    pub fn new(car: FullCar, actuator: ActuatorModel) -> Result<Self, ModelError> {
        if let ActuatorModel::FirstOrder { time_constant } = actuator {
            positive("time_constant", time_constant)?;
        }
        Ok(Self { car, actuator })
    }

    /// The car.
    pub fn car(&self) -> &FullCar {
        &self.car
    }

    /// The actuator (every corner).
    pub fn actuator(&self) -> ActuatorModel {
        self.actuator
    }

    /// The number of states `N` (14 or 18).
    pub fn states(&self) -> usize {
        14 + 4 * self.actuator.states()
    }

    /// The state-space model with `N` states; `None` if `N` is not [`Self::states`].
    /// Commands `[ū_fl, ū_fr, ū_rl, ū_rr]` (N); inputs `[y0_fl, y0_fr, y0_rl, y0_rr, d]`
    /// ([`ROAD_FL`] … [`ROAD_RR`], [`DISTURBANCE`]). With first-order actuators the lag
    /// states [`FA_FL`] … [`FA_RR`] drive the masses as the ideal forces did,
    /// `ḟa_i = (ū_i − fa_i)/τ`, and the disturbance still enters directly
    /// (`f_i = fa_i + d`).
    pub fn linear<const N: usize>(&self) -> Option<MimoPlant<N, 4>> {
        self.car.linear_model().with_actuator(self.actuator)
    }

    /// The static equilibrium on the road heights `y0` (m, corner order) with `N` states
    /// ([`FullCar::rest_state`], the actuator lags at 0 N).
    pub fn rest_state<const N: usize>(&self, y0: [f64; 4]) -> [f64; N] {
        let x = self.car.rest_state(y0);
        core::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0))
    }

    /// The recorded outputs of SPEC §16 as rows `y = c·x + D·ū + f·[y0_fl, y0_fr, y0_rl,
    /// y0_rr, d]`, in this order: `z_ddot` (m/s²), `theta_ddot`, `phi_ddot` (rad/s²), then
    /// `travel_fl`, `travel_fr`, `travel_rl`, `travel_rr` (m, `zb_i − z_i`), then
    /// `tire_force_fl`, `tire_force_fr`, `tire_force_rl`, `tire_force_rr` (N, dynamic,
    /// `kt_i(z_i − y0_i)`). The accelerations use the force acting now: the held command
    /// (in `D`) for ideal actuators, the lag state (in `c`) for first-order ones; `d`
    /// enters through `f`. `None` if `N` is not [`Self::states`].
    pub fn output_matrices<const N: usize>(&self) -> Option<[MimoOutputRow<N, 4>; 11]> {
        let [r0, r1, r2, r3, r4, r5, r6, r7, r8, r9, r10] = self
            .ideal_output_rows()
            .map(|r| r.with_actuator(self.actuator));
        Some([r0?, r1?, r2?, r3?, r4?, r5?, r6?, r7?, r8?, r9?, r10?])
    }

    /// [`Self::output_matrices`] of the car with ideal actuators (14 states).
    fn ideal_output_rows(&self) -> [MimoOutputRow<14, 4>; 11] {
        let lm = self.car.linear_model();
        let acceleration = |name, r: usize| {
            let mut inputs = vec![0.0; 5];
            inputs[DISTURBANCE] = lm.inputs[DISTURBANCE].value[r];
            MimoOutputRow {
                name,
                state: lm.a[r],
                command: core::array::from_fn(|i| lm.commands[i][r]),
                inputs,
            }
        };
        let pos = self.car.corner_positions();
        let travel = |name, i: usize| {
            let (xi, yi) = pos[i];
            let mut state = [0.0; 14];
            state[Z] = 1.0;
            state[THETA] = xi;
            state[PHI] = yi;
            state[wheel(i)] = -1.0;
            MimoOutputRow {
                name,
                state,
                command: [0.0; 4],
                inputs: vec![0.0; 5],
            }
        };
        let tire = |name, i: usize| {
            let kt = self.car.corner(i).kt;
            let mut state = [0.0; 14];
            state[wheel(i)] = kt;
            let mut inputs = vec![0.0; 5];
            inputs[ROAD_FL + i] = -kt;
            MimoOutputRow {
                name,
                state,
                command: [0.0; 4],
                inputs,
            }
        };
        [
            acceleration("z_ddot", Z_DOT),
            acceleration("theta_ddot", THETA_DOT),
            acceleration("phi_ddot", PHI_DOT),
            travel("travel_fl", FL),
            travel("travel_fr", FR),
            travel("travel_rl", RL),
            travel("travel_rr", RR),
            tire("tire_force_fl", FL),
            tire("tire_force_fr", FR),
            tire("tire_force_rl", RL),
            tire("tire_force_rr", RR),
        ]
    }
}

impl From<FullCar> for FullCarPlant {
    fn from(car: FullCar) -> Self {
        Self::new(car, ActuatorModel::Ideal).expect("the ideal actuator has no parameters")
    }
}
