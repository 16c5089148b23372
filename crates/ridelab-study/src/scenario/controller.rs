//! `[controller]`: the controller kinds and their parameters (docs/model.md §4, §12).
//!
//! | kind (file) | [`ControllerSpec`] | parameters (defaults) |
//! |---|---|---|
//! | `passive` | [`ControllerSpec::Passive`] | — |
//! | `smc` | [`ControllerSpec::Smc`] | `alpha` 10 1/s, `k` 0.55 m/s², `switching` `"sign"` (or `"sat"`, `"sigmoid"` with `boundary_layer` 0.01 m/s) |
//! | `hosmc` | [`ControllerSpec::SuperTwisting`] | `alpha` 10 1/s, `k1` 1.43 m^½/s^1.5, `k2` 9.69 m/s³ |
//! | `skyhook` | [`ControllerSpec::Skyhook`] | `c_sky` 60 N·s/m, `c_ground` 0 N·s/m |
//! | `lqr` | [`ControllerSpec::Lqr`] | `q_acceleration` 1, `q_travel` 1e4, `q_tire` 2.5e4, `q_velocity` 0, `r` 1e-2 |
//!
//! `smc`, `hosmc` and `lqr` also read the controller's model, `[controller.nominal]`
//! (docs/model.md §11). A key of another kind is an error naming the kind that would use it
//! ([`KEY_OWNERS`]).

use ridelab_control::Switching;

use super::raw::{self, Unit};
use super::spec::{non_negative, positive};

/// The controller kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// `ū = 0`.
    Passive,
    /// First-order sliding mode control (eqs. 7–8).
    Smc,
    /// Super-twisting sliding mode control with equivalent control (eqs. 35–37).
    Hosmc,
    /// Sky-hook and ground-hook damping (docs/model.md §12).
    Skyhook,
    /// Discrete LQR state feedback on the nominal model (docs/model.md §12).
    Lqr,
}

impl ControllerKind {
    /// Every kind, in the order files and messages list them.
    pub const ALL: [Self; 5] = [
        Self::Passive,
        Self::Smc,
        Self::Hosmc,
        Self::Skyhook,
        Self::Lqr,
    ];

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Passive => "passive",
            Self::Smc => "smc",
            Self::Hosmc => "hosmc",
            Self::Skyhook => "skyhook",
            Self::Lqr => "lqr",
        }
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Whether the control law uses a model of the car (`[controller.nominal]`).
    pub fn uses_model(self) -> bool {
        match self {
            Self::Smc | Self::Hosmc | Self::Lqr => true,
            Self::Passive | Self::Skyhook => false,
        }
    }
}

/// Which kinds take each key of `[controller]` besides `kind` (`nominal` is the
/// sub-table `[controller.nominal]`).
pub const KEY_OWNERS: &[(&str, &[&str])] = &[
    ("alpha", &["smc", "hosmc"]),
    ("k", &["smc"]),
    ("switching", &["smc"]),
    ("boundary_layer", &["smc"]),
    ("k1", &["hosmc"]),
    ("k2", &["hosmc"]),
    ("c_sky", &["skyhook"]),
    ("c_ground", &["skyhook"]),
    ("q_acceleration", &["lqr"]),
    ("q_travel", &["lqr"]),
    ("q_tire", &["lqr"]),
    ("q_velocity", &["lqr"]),
    ("r", &["lqr"]),
    ("q_pitch_acceleration", &["lqr"]),
    ("nominal", &["smc", "hosmc", "lqr"]),
];

/// Default boundary layer `ε` (m/s) of the `sat` and `sigmoid` switching functions.
pub const DEFAULT_BOUNDARY_LAYER: f64 = 0.01;

/// A controller and its parameters. Build any variant freely; [`ControllerSpec::check`]
/// (run by every constructor of [`super::Scenario`] and by
/// [`super::Scenario::build_controller`]) tells whether its values are allowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControllerSpec {
    /// `passive`: `ū = 0`.
    Passive,
    /// `smc`: `ū = ms·φ + ms·k·s(σ)`.
    Smc {
        /// Sliding-surface slope `α` (1/s), > 0.
        alpha: f64,
        /// Gain `k` (m/s²), ≥ 0.
        k: f64,
        /// Switching function `s`.
        switching: Switching,
    },
    /// `hosmc`: `ū = ms·φ + ms·k1·|σ|^½·sign σ − ms·v`, `v_{k+1} = v_k − k2·sign(σ_k)·Ts`.
    SuperTwisting {
        /// Sliding-surface slope `α` (1/s), > 0.
        alpha: f64,
        /// Gain `k1` (m^½/s^1.5), ≥ 0.
        k1: f64,
        /// Gain `k2` (m/s³), ≥ 0.
        k2: f64,
    },
    /// `skyhook`: `c = −c_sky·ẏs + c_ground·ẏus` (measured velocities).
    Skyhook {
        /// Sky-hook damping `c_sky` (N·s/m), ≥ 0.
        c_sky: f64,
        /// Ground-hook damping `c_ground` (N·s/m), ≥ 0.
        c_ground: f64,
    },
    /// `lqr`: `c = −K·m`, `K` the discrete LQR gain of the nominal model with the
    /// weights `W = diag(q_acceleration, q_travel, q_tire, q_velocity)` on
    /// `z = [ÿs, ys − yus, yus, ẏs]` and `r` on the command.
    Lqr {
        /// Weight of `ÿs` (1/(m/s²)²), ≥ 0.
        q_acceleration: f64,
        /// Weight of the suspension travel `ys − yus` (1/m²), ≥ 0.
        q_travel: f64,
        /// Weight of the wheel position `yus` (1/m²), ≥ 0.
        q_tire: f64,
        /// Weight of `ẏs` (1/(m/s)²), ≥ 0.
        q_velocity: f64,
        /// Weight of the command (1/N²), ≥ 0 (> 0 when `q_acceleration` = 0).
        r: f64,
    },
}

impl Default for ControllerSpec {
    /// The paper scenario's controller: `hosmc` with the paper's Table 1 gains.
    fn default() -> Self {
        Self::default_for(ControllerKind::Hosmc)
    }
}

impl ControllerSpec {
    /// Default `α` (1/s) of `smc` and `hosmc`.
    pub const DEFAULT_ALPHA: f64 = 10.0;

    /// The defaults of docs/model.md of `kind` (the paper's Table 1 gains for `smc` and `hosmc`).
    pub fn default_for(kind: ControllerKind) -> Self {
        match kind {
            ControllerKind::Passive => Self::Passive,
            ControllerKind::Smc => Self::Smc {
                alpha: Self::DEFAULT_ALPHA,
                k: 0.55,
                switching: Switching::Sign,
            },
            ControllerKind::Hosmc => Self::SuperTwisting {
                alpha: Self::DEFAULT_ALPHA,
                k1: 1.43,
                k2: 9.69,
            },
            ControllerKind::Skyhook => Self::Skyhook {
                c_sky: 60.0,
                c_ground: 0.0,
            },
            ControllerKind::Lqr => Self::Lqr {
                q_acceleration: 1.0,
                q_travel: 1e4,
                q_tire: 2.5e4,
                q_velocity: 0.0,
                r: 1e-2,
            },
        }
    }

    /// The kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::Passive => ControllerKind::Passive,
            Self::Smc { .. } => ControllerKind::Smc,
            Self::SuperTwisting { .. } => ControllerKind::Hosmc,
            Self::Skyhook { .. } => ControllerKind::Skyhook,
            Self::Lqr { .. } => ControllerKind::Lqr,
        }
    }

    /// The numeric parameters as `(key, value, unit)`, in the order files list them
    /// (the switching function and its boundary layer aside).
    pub fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        match *self {
            Self::Passive => vec![],
            Self::Smc { alpha, k, .. } => vec![
                ("alpha", alpha, raw::PerSecond::NAME),
                ("k", k, raw::MPerS2::NAME),
            ],
            Self::SuperTwisting { alpha, k1, k2 } => vec![
                ("alpha", alpha, raw::PerSecond::NAME),
                ("k1", k1, raw::K1Unit::NAME),
                ("k2", k2, raw::K2Unit::NAME),
            ],
            Self::Skyhook { c_sky, c_ground } => vec![
                ("c_sky", c_sky, raw::NsPerM::NAME),
                ("c_ground", c_ground, raw::NsPerM::NAME),
            ],
            Self::Lqr {
                q_acceleration,
                q_travel,
                q_tire,
                q_velocity,
                r,
            } => vec![
                ("q_acceleration", q_acceleration, raw::PerAcc2::NAME),
                ("q_travel", q_travel, raw::PerM2::NAME),
                ("q_tire", q_tire, raw::PerM2::NAME),
                ("q_velocity", q_velocity, raw::PerVel2::NAME),
                ("r", r, raw::PerN2::NAME),
            ],
        }
    }

    /// The numeric parameter `name` (a key of [`Self::parameters`]), if this kind has it.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters()
            .into_iter()
            .find(|(k, _, _)| *k == name)
            .map(|(_, v, _)| v)
    }

    /// The first key whose value is not allowed, and what it takes.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        match *self {
            Self::Passive => Ok(()),
            Self::Smc {
                alpha,
                k,
                switching,
            } => {
                positive::<raw::PerSecond>("alpha", alpha)?;
                non_negative::<raw::MPerS2>("k", k)?;
                match switching {
                    Switching::Sign => Ok(()),
                    Switching::Saturation { boundary_layer }
                    | Switching::Sigmoid { boundary_layer } => {
                        positive::<raw::MPerS>("boundary_layer", boundary_layer)
                    }
                }
            }
            Self::SuperTwisting { alpha, k1, k2 } => {
                positive::<raw::PerSecond>("alpha", alpha)?;
                non_negative::<raw::K1Unit>("k1", k1)?;
                non_negative::<raw::K2Unit>("k2", k2)
            }
            Self::Skyhook { c_sky, c_ground } => {
                non_negative::<raw::NsPerM>("c_sky", c_sky)?;
                non_negative::<raw::NsPerM>("c_ground", c_ground)
            }
            Self::Lqr {
                q_acceleration,
                q_travel,
                q_tire,
                q_velocity,
                r,
            } => {
                non_negative::<raw::PerAcc2>("q_acceleration", q_acceleration)?;
                non_negative::<raw::PerM2>("q_travel", q_travel)?;
                non_negative::<raw::PerM2>("q_tire", q_tire)?;
                non_negative::<raw::PerVel2>("q_velocity", q_velocity)?;
                non_negative::<raw::PerN2>("r", r)?;
                if r == 0.0 && q_acceleration == 0.0 {
                    return Err((
                        "r",
                        "expected a number > 0 (1/N²) when q_acceleration = 0 (the command must cost something), found 0".into(),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// The name of a switching function in files.
pub fn switching_name(s: &Switching) -> &'static str {
    match s {
        Switching::Sign => "sign",
        Switching::Saturation { .. } => "sat",
        Switching::Sigmoid { .. } => "sigmoid",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_defaults_that_pass_its_check_and_keys_that_it_owns() {
        use super::raw::Names;
        for kind in ControllerKind::ALL {
            let s = ControllerSpec::default_for(kind);
            assert_eq!(s.kind(), kind);
            assert_eq!(ControllerKind::parse(kind.name()), Some(kind));
            s.check().unwrap();
            for (key, _, _) in s.parameters() {
                let owners = KEY_OWNERS.iter().find(|(k, _)| *k == key).unwrap().1;
                assert!(owners.contains(&kind.name()), "{key} of {kind:?}");
            }
            let nominal = KEY_OWNERS.iter().find(|(k, _)| *k == "nominal").unwrap().1;
            assert_eq!(nominal.contains(&kind.name()), kind.uses_model());
        }
        assert_eq!(
            raw::ControllerKinds::NAMES,
            ControllerKind::ALL.map(|k| k.name())
        );
    }

    #[test]
    fn checks_name_the_key() {
        let s = ControllerSpec::Smc {
            alpha: 10.0,
            k: 1.0,
            switching: Switching::Sigmoid {
                boundary_layer: 0.0,
            },
        };
        assert_eq!(s.check().unwrap_err().0, "boundary_layer");
        let s = ControllerSpec::Lqr {
            q_acceleration: 1.0,
            q_travel: 1.0,
            q_tire: 1.0,
            q_velocity: f64::NAN,
            r: 1.0,
        };
        assert_eq!(s.check().unwrap_err().0, "q_velocity");
    }
}
