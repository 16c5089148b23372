//! The controller behind the C ABI: the laws of `ridelab-control`, built from
//! [`RidelabParams`] as ridelab's own loop builds them, so that a step gives the command
//! `c_k` of ridelab's trace (`u_cmd`) bit for bit (docs/model.md §15).
//!
//! | shape | law | command(s) |
//! |---|---|---|
//! | quarter car | [`AnyController`] on `m = [ys, ẏs, yus, ẏus]`, zero reference | `c_k` of §4, §12 |
//! | half car, per corner | one [`AnyController`] per axle on its corner's 4 signals ([`PerCorner`]), each with its corner's nominal model | `[c_front, c_rear]` (§14) |
//! | half car, `lqr` | [`StateFeedback`]: `c = −K·(T·m)` | `[c_front, c_rear]` (§14) |

use ridelab_control::mimo::{MultiController, PerCorner, StateFeedback};
use ridelab_control::{
    AnyController, Controller as _, Lqr, Measurement, NominalModel, ParamError, Passive, Skyhook,
    Smc, SuperTwisting, Switching,
};

use crate::params::{
    check_shape, param_err, Error, RidelabParams, Table, HALF_MEASUREMENTS, QUARTER_MEASUREMENTS,
    RIDELAB_ERROR_ARGUMENT, RIDELAB_KIND_HOSMC, RIDELAB_KIND_LQR, RIDELAB_KIND_PASSIVE,
    RIDELAB_KIND_SKYHOOK, RIDELAB_KIND_SMC, RIDELAB_SWITCHING_SAT, RIDELAB_SWITCHING_SIGN,
};

// the state feedback is the largest law; the controller is allocated once, whole
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
enum Law {
    Quarter(AnyController),
    Corners(PerCorner<AnyController, 2>),
    Feedback(StateFeedback<8, 8, 2>),
}

/// A controller of any kind and shape, built once from its parameters; [`Self::step`]
/// never fails on measurements of the right count and never allocates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    params: RidelabParams,
    law: Law,
}

/// The name of a `ridelab-control` parameter error's key in the parameter table, for the
/// corner `prefix` (`""`, `"front_"`, `"rear_"`).
fn control_error(prefix: &str, e: ParamError) -> Error {
    let (what, key, entry) = match e {
        ParamError::NotFinite(k) => ("a finite number", k, None),
        ParamError::NotFiniteEntry(k, i) => ("a finite number", k, Some(i)),
        ParamError::NotPositive(k) => ("a number > 0", k, None),
        ParamError::Negative(k) => ("a number >= 0", k, None),
        ParamError::LaneMismatch(k) => ("consistent lanes", k, None),
    };
    let prefix = match key {
        "sprung_mass" | "suspension_stiffness" | "suspension_damping" => prefix,
        _ => "",
    };
    match entry {
        Some(i) => param_err!("{prefix}{key}[{i}]: expected {what}"),
        None => param_err!("{prefix}{key}: expected {what}"),
    }
}

fn finite(name: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(param_err!("{name}: expected a finite number, found {v}"))
    }
}

/// The law of one corner (or of the quarter car) with the nominal model `n`.
fn corner_law(p: &RidelabParams, n: NominalModel, prefix: &str) -> Result<AnyController, Error> {
    let e = |err| control_error(prefix, err);
    Ok(match p.kind {
        RIDELAB_KIND_PASSIVE => AnyController::Passive(Passive),
        RIDELAB_KIND_SMC => {
            let switching = match p.switching {
                RIDELAB_SWITCHING_SIGN => Switching::Sign,
                RIDELAB_SWITCHING_SAT => Switching::Saturation {
                    boundary_layer: p.boundary_layer,
                },
                _ => Switching::Sigmoid {
                    boundary_layer: p.boundary_layer,
                },
            };
            AnyController::Smc(Smc::new(n, p.alpha, p.k, switching).map_err(e)?)
        }
        RIDELAB_KIND_HOSMC => {
            AnyController::SuperTwisting(SuperTwisting::new(n, p.alpha, p.k1, p.k2).map_err(e)?)
        }
        RIDELAB_KIND_SKYHOOK => {
            AnyController::Skyhook(Skyhook::new(p.c_sky, p.c_ground).map_err(e)?)
        }
        _ => {
            let [k0, k1, k2, k3, ..] = p.gain[0];
            AnyController::Lqr(Lqr::new([k0, k1, k2, k3]).map_err(e)?)
        }
    })
}

impl Controller {
    /// The controller of `params` (docs/model.md §15), or an error naming the first
    /// parameter out of its range.
    pub fn new(params: &RidelabParams) -> Result<Self, Error> {
        let p = *params;
        check_shape(&p)?;
        if !(p.sample_time.is_finite() && p.sample_time > 0.0) {
            return Err(param_err!(
                "sample_time: expected a number > 0 (s), found {}",
                p.sample_time
            ));
        }
        let table = Table::of(&p);
        // K and T (state feedback checks nothing itself)
        for v in table.iter() {
            if let crate::params::Slot::Gain(..) | crate::params::Slot::Recover(..) = v.slot {
                finite(v.name.as_str(), p.get(v.slot).unwrap_or(f64::NAN))?;
            }
        }
        let model = |c: usize| NominalModel {
            sprung_mass: p.nominal[c].sprung_mass,
            suspension_stiffness: p.nominal[c].suspension_stiffness,
            suspension_damping: p.nominal[c].suspension_damping,
        };
        let law = match (p.corners, p.kind) {
            (1, _) => Law::Quarter(corner_law(&p, model(0), "")?),
            (_, RIDELAB_KIND_LQR) => Law::Feedback(StateFeedback {
                recover: p.recover,
                gain: p.gain,
            }),
            _ => Law::Corners(PerCorner {
                corners: [
                    corner_law(&p, model(0), "front_")?,
                    corner_law(&p, model(1), "rear_")?,
                ],
            }),
        };
        Ok(Self { params: p, law })
    }

    /// The parameters it was built from.
    pub fn params(&self) -> &RidelabParams {
        &self.params
    }

    /// How many measurements a step reads (4 or 8).
    pub fn measurements(&self) -> usize {
        if self.params.corners == 2 {
            8
        } else {
            4
        }
    }

    /// How many commands a step writes (1 or 2).
    pub fn commands(&self) -> usize {
        self.params.corners as usize
    }

    /// The name of measurement `i` (trace.csv's column).
    pub fn measurement_name(&self, i: usize) -> Option<&'static core::ffi::CStr> {
        let names: &[(&core::ffi::CStr, &str, &str)] = if self.params.corners == 2 {
            &HALF_MEASUREMENTS
        } else {
            &QUARTER_MEASUREMENTS
        };
        names.get(i).map(|n| n.0)
    }

    /// The name of command `i` (the FMU's output).
    pub fn command_name(&self, i: usize) -> Option<&'static core::ffi::CStr> {
        crate::params::COMMANDS[self.commands() - 1].get(i).copied()
    }

    /// Back to the state of [`Self::new`] (integral states zero).
    pub fn reset(&mut self) {
        match &mut self.law {
            Law::Quarter(c) => ridelab_control::Controller::reset(c),
            Law::Corners(c) => c.reset(),
            Law::Feedback(c) => MultiController::reset(c),
        }
    }

    /// One sample: the commands `c_k` (N) for the measurements `m_k` at `t_k`
    /// (docs/model.md §9: `m.len()` = [`Self::measurements`]), into `commands`
    /// (`len` = [`Self::commands`]). Advances the integral states.
    pub fn step(&mut self, m: &[f64], commands: &mut [f64]) -> Result<(), Error> {
        if m.len() != self.measurements() || commands.len() != self.commands() {
            return Err(Error::new(
                RIDELAB_ERROR_ARGUMENT,
                format_args!(
                    "step: expected {} measurements and {} commands, found {} and {}",
                    self.measurements(),
                    self.commands(),
                    m.len(),
                    commands.len()
                ),
            ));
        }
        let ts = self.params.sample_time;
        match &mut self.law {
            Law::Quarter(c) => {
                commands[0] = c.step(&Measurement::regulate([m[0], m[1], m[2], m[3]]), ts);
            }
            Law::Corners(c) => {
                let u = c.commands(&eight(m), ts);
                commands.copy_from_slice(&u);
            }
            Law::Feedback(c) => {
                let u = c.commands(&eight(m), ts);
                commands.copy_from_slice(&u);
            }
        }
        Ok(())
    }

    /// The super-twisting integral states `v` (m/s², one per corner) that the next step
    /// uses; zeros for the other kinds.
    pub fn integrals(&self) -> [f64; 2] {
        let v = |c: &AnyController| match c {
            AnyController::SuperTwisting(s) => s.integral(),
            _ => 0.0,
        };
        match &self.law {
            Law::Quarter(c) => [v(c), 0.0],
            Law::Corners(c) => [v(&c.corners[0]), v(&c.corners[1])],
            Law::Feedback(_) => [0.0; 2],
        }
    }

    /// Give the super-twisting laws the integral states `v` (m/s², one per corner, as
    /// [`Self::integrals`] gives them) for their next step; the other laws have none.
    pub fn set_integrals(&mut self, v: [f64; 2]) -> Result<(), Error> {
        let set = |c: &mut AnyController, v: f64| -> Result<(), Error> {
            if let AnyController::SuperTwisting(s) = c {
                *s = s.with_integral(v).map_err(|e| control_error("", e))?;
            }
            Ok(())
        };
        match &mut self.law {
            Law::Quarter(c) => set(c, v[0]),
            Law::Corners(c) => {
                set(&mut c.corners[0], v[0])?;
                set(&mut c.corners[1], v[1])
            }
            Law::Feedback(_) => Ok(()),
        }
    }

    /// Whether the law carries a state from step to step (the super-twisting integral):
    /// its gains cannot then change between steps without restarting that state.
    pub fn has_state(&self) -> bool {
        crate::params::law_has_state(&self.params)
    }
}

fn eight(m: &[f64]) -> [f64; 8] {
    let mut x = [0.0; 8];
    x.copy_from_slice(&m[..8]);
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{RidelabNominal, RIDELAB_ERROR_PARAMETER};

    const PAPER: RidelabNominal = RidelabNominal {
        sprung_mass: 2.45,
        suspension_stiffness: 900.0,
        suspension_damping: 7.5,
    };

    fn hosmc() -> RidelabParams {
        RidelabParams {
            kind: RIDELAB_KIND_HOSMC,
            alpha: 10.0,
            k1: 1.43,
            k2: 9.69,
            nominal: [PAPER; 2],
            ..RidelabParams::default()
        }
    }

    #[test]
    fn quarter_car_steps_are_ridelab_control_steps() {
        let mut c = Controller::new(&hosmc()).unwrap();
        let mut reference = SuperTwisting::new(NominalModel::PAPER, 10.0, 1.43, 9.69).unwrap();
        let mut u = [0.0];
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            let m = [
                0.01 * (7.0 * t).sin(),
                0.07 * (7.0 * t).cos(),
                1e-3 * t,
                -2e-3,
            ];
            c.step(&m, &mut u).unwrap();
            let r = reference.step(&Measurement::regulate(m), 1e-3);
            assert_eq!(u[0].to_bits(), r.to_bits());
            assert_eq!(c.integrals()[0].to_bits(), reference.integral().to_bits());
        }
        c.reset();
        assert_eq!(c.integrals(), [0.0; 2]);
    }

    /// A controller given another's integral state goes on exactly as that one does, and
    /// with new gains the state carries over: the next integral is
    /// `v_{k+1} = v_k − k2·sign(σ_k)·Ts` (eq. 36 sampled) with the new `k2`, where
    /// `σ = −α·ys − ẏs` (the zero reference).
    #[test]
    fn integral_states_carry_over_to_a_rebuilt_controller() {
        let ts = 1e-3;
        let m = |k: usize| {
            let t = k as f64 * ts;
            [
                0.01 * (7.0 * t).sin(),
                0.07 * (7.0 * t).cos(),
                1e-3 * t,
                -2e-3,
            ]
        };
        let mut a = Controller::new(&hosmc()).unwrap();
        let (mut ua, mut ub) = ([0.0], [0.0]);
        for k in 0..20 {
            a.step(&m(k), &mut ua).unwrap();
        }
        let v = a.integrals();
        assert!(v[0] != 0.0);
        let mut b = Controller::new(&hosmc()).unwrap();
        b.set_integrals(v).unwrap();
        for k in 20..40 {
            a.step(&m(k), &mut ua).unwrap();
            b.step(&m(k), &mut ub).unwrap();
            assert_eq!(ua[0].to_bits(), ub[0].to_bits(), "step {k}");
        }
        // new gains, the same state
        let mut p = hosmc();
        p.k2 = 20.0;
        let mut c = Controller::new(&p).unwrap();
        let before = a.integrals()[0];
        c.set_integrals(a.integrals()).unwrap();
        let x = m(40);
        c.step(&x, &mut ub).unwrap();
        let sigma: f64 = -10.0 * x[0] - x[1];
        assert_eq!(c.integrals()[0], before - sigma.signum() * (20.0 * ts));
        // a non-finite state is refused by name
        let e = c.set_integrals([f64::NAN, 0.0]).err().unwrap();
        assert!(e.message().contains('v'), "{}", e.message());
    }

    #[test]
    fn half_car_lqr_is_minus_k_t_m() {
        let mut p = RidelabParams {
            kind: RIDELAB_KIND_LQR,
            corners: 2,
            ..RidelabParams::default()
        };
        // T = identity, K = row front [1, 2, 0, …], rear [0, …, 0, 4]
        for i in 0..8 {
            p.recover[i][i] = 1.0;
        }
        p.gain[0][0] = 1.0;
        p.gain[0][1] = 2.0;
        p.gain[1][7] = 4.0;
        let mut c = Controller::new(&p).unwrap();
        let mut u = [0.0; 2];
        c.step(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5], &mut u)
            .unwrap();
        assert_eq!(u, [-3.0, -2.0]);
    }

    #[test]
    fn errors_name_the_parameter_and_the_corner() {
        let mut p = hosmc();
        p.corners = 2;
        p.nominal[1].sprung_mass = 0.0;
        let e = Controller::new(&p).unwrap_err();
        assert_eq!(e.status, RIDELAB_ERROR_PARAMETER);
        assert_eq!(e.message(), "rear_sprung_mass: expected a number > 0");
        let mut p = hosmc();
        p.k2 = -1.0;
        assert_eq!(
            Controller::new(&p).unwrap_err().message(),
            "k2: expected a number >= 0"
        );
        p = hosmc();
        p.sample_time = 0.0;
        assert_eq!(
            Controller::new(&p).unwrap_err().message(),
            "sample_time: expected a number > 0 (s), found 0"
        );
        let mut p = RidelabParams {
            kind: RIDELAB_KIND_LQR,
            corners: 2,
            ..RidelabParams::default()
        };
        p.recover[2][4] = f64::NAN;
        assert_eq!(
            Controller::new(&p).unwrap_err().message(),
            "T_theta_zbr: expected a finite number, found NaN"
        );
        p = RidelabParams {
            kind: 9,
            ..RidelabParams::default()
        };
        assert!(Controller::new(&p)
            .unwrap_err()
            .message()
            .starts_with("kind: expected"));
    }

    #[test]
    fn a_step_of_the_wrong_length_is_an_argument_error() {
        let mut c = Controller::new(&hosmc()).unwrap();
        let e = c.step(&[0.0; 8], &mut [0.0]).unwrap_err();
        assert_eq!(e.status, RIDELAB_ERROR_ARGUMENT);
        assert_eq!(
            e.message(),
            "step: expected 4 measurements and 1 commands, found 8 and 1"
        );
    }
}
