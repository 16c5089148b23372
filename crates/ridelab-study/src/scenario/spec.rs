//! The validated tables beyond the plant, road and controller: actuator (docs/model.md §8),
//! sensors (§9), uncertainty (§11), frequency response (§13) and tuning (§6, §12).
//!
//! Value types a caller may build ([`ActuatorSpec`], [`SensorSpec`]) have public fields and
//! a `check` that [`super::Scenario`]'s constructors run; types only a file makes
//! ([`TuningSpec`], [`UncertaintySpec`], [`FrequencySpec`]) keep their fields private.

use super::raw::{self, Unit};
use crate::scenario::ControllerKind;
use ridelab_model::CarSignal;

/// How the actuator turns the held command `ū` into a force (docs/model.md §8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ActuatorKind {
    /// `f_a(t) = ū_k` on `[t_k, t_{k+1})` (default).
    Ideal,
    /// `τ·ḟ_a = ū(t) − f_a`, `f_a(0) = 0`: a fifth plant state.
    FirstOrder {
        /// Time constant `τ` (s), > 0; default [`ActuatorSpec::DEFAULT_TIME_CONSTANT`].
        time_constant: f64,
    },
    /// A semi-active damper (docs/model.md §8.5): the command becomes the nearest force
    /// `−(c − bs)·(ẏs − ẏus)` with `damping_min ≤ c ≤ damping_max`, the vehicle's `bs`
    /// being the setting a zero command holds.
    SemiActive {
        /// `c_min` (N·s/m), ≥ 0 and ≤ the vehicle's `suspension_damping`.
        damping_min: f64,
        /// `c_max` (N·s/m), finite and ≥ the vehicle's `suspension_damping`.
        damping_max: f64,
    },
}

/// `[actuator]` (docs/model.md §8): saturation, rate limit and delay of the command, then the
/// actuator's dynamics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorSpec {
    /// The actuator's dynamics.
    pub kind: ActuatorKind,
    /// Saturation `F_max` (N), > 0; `f64::INFINITY` for none (default).
    pub force_limit: f64,
    /// Rate limit `R` (N/s), > 0; `f64::INFINITY` for none (default).
    pub rate_limit: f64,
    /// Delay `D` in samples (default 0; 1 is the classic computation delay).
    pub delay_samples: usize,
}

impl ActuatorSpec {
    /// The default of `time_constant` for `kind = "first_order"` (s).
    pub const DEFAULT_TIME_CONSTANT: f64 = 0.005;

    /// The default: an ideal actuator, no limits, no delay (the paper's loop).
    pub const IDEAL: Self = Self {
        kind: ActuatorKind::Ideal,
        force_limit: f64::INFINITY,
        rate_limit: f64::INFINITY,
        delay_samples: 0,
    };

    /// `"ideal"`, `"first_order"` or `"semi_active"`.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ActuatorKind::Ideal => "ideal",
            ActuatorKind::FirstOrder { .. } => "first_order",
            ActuatorKind::SemiActive { .. } => "semi_active",
        }
    }

    /// Whether this is the default, which changes nothing in the loop.
    pub fn is_ideal(&self) -> bool {
        *self == Self::IDEAL
    }

    /// For a semi-active damper, whether the passive damping `bs` (N·s/m) of the car it
    /// is built into is one of its settings (the first key that says otherwise, and why).
    pub fn check_with_damping(&self, bs: f64) -> Result<(), (&'static str, String)> {
        if let ActuatorKind::SemiActive {
            damping_min,
            damping_max,
        } = self.kind
        {
            if !(damping_min <= bs && bs <= damping_max) {
                let key = if bs < damping_min {
                    "damping_min"
                } else {
                    "damping_max"
                };
                return Err((
                    key,
                    format!(
                        "the damper's range [{damping_min}, {damping_max}] N·s/m must contain \
                         [vehicle] suspension_damping = {bs} N·s/m, the setting a zero command \
                         holds (the passive car)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The first key whose value is not allowed, and what it takes.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        match self.kind {
            ActuatorKind::Ideal => {}
            ActuatorKind::FirstOrder { time_constant } => {
                positive::<raw::Second>("time_constant", time_constant)?;
            }
            ActuatorKind::SemiActive {
                damping_min,
                damping_max,
            } => {
                non_negative::<raw::NsPerM>("damping_min", damping_min)?;
                non_negative::<raw::NsPerM>("damping_max", damping_max)?;
                if damping_max < damping_min {
                    return Err((
                        "damping_max",
                        format!(
                            "expected a number >= damping_min = {damping_min} (N·s/m), found {damping_max}"
                        ),
                    ));
                }
            }
        }
        limit::<raw::Newton>("force_limit", self.force_limit)?;
        limit::<raw::NPerS>("rate_limit", self.rate_limit)?;
        Ok(())
    }
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// Where the controller's velocities come from (docs/model.md §9).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocitySource {
    /// Measured like the positions (default).
    Measured,
    /// Backward differences of the measured positions (encoders); 0 at `k = 0`.
    Difference,
}

impl VelocitySource {
    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Measured => "measured",
            Self::Difference => "difference",
        }
    }
}

/// `[sensors]` (docs/model.md §9): what the controller measures of `x = [ys, ẏs, yus, ẏus]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorSpec {
    /// Standard deviations `σ_i` of additive white noise (m, m/s, m, m/s), ≥ 0.
    pub noise: [f64; 4],
    /// Quantization steps `q_i` (m, m/s, m, m/s), ≥ 0; 0 for none.
    pub quantization: [f64; 4],
    /// Measured velocities or differences of the positions.
    pub velocity: VelocitySource,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl SensorSpec {
    /// The default: the true state, noiseless (the paper's loop).
    pub const IDEAL: Self = Self {
        noise: [0.0; 4],
        quantization: [0.0; 4],
        velocity: VelocitySource::Measured,
        seed: 1,
    };

    /// Whether the controller sees the true state (the seed then does not matter).
    pub fn is_ideal(&self) -> bool {
        self.noise == [0.0; 4]
            && self.quantization == [0.0; 4]
            && self.velocity == VelocitySource::Measured
    }

    /// The first key whose value is not allowed, and what it takes.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for (key, v) in [("noise", self.noise), ("quantization", self.quantization)] {
            if v.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err((
                    key,
                    format!(
                        "expected four finite numbers >= 0 ({}), found {v:?}",
                        raw::StateUnits::NAME
                    ),
                ));
            }
            if self.velocity == VelocitySource::Difference && (v[1] != 0.0 || v[3] != 0.0) {
                return Err((
                    key,
                    format!(
                        "with velocity = \"difference\" the velocities are differences of the measured positions, so the 2nd and 4th entries (m/s) must be 0, found {v:?}"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// `[sensors] signals` other than the state (docs/model.md §16): the signals a car's
/// sensors read, each with the noise and quantisation of §9.
#[derive(Clone, Debug, PartialEq)]
pub struct CarSensorSpec {
    /// The signals, in order, each once.
    pub signals: Vec<CarSignal>,
    /// Noise standard deviations `σ_i` (each signal's unit), ≥ 0.
    pub noise: Vec<f64>,
    /// Quantisation steps `q_i` (each signal's unit), ≥ 0; 0 for none.
    pub quantization: Vec<f64>,
}

/// `[estimator]` (docs/model.md §16): the steady-state Kalman filter that gives the laws
/// the state from a car's signals, designed on the controller's nominal model.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatorSpec {
    /// The intensity `W` of the white road rate the filter assumes (m²/s), > 0.
    pub road_intensity: f64,
    /// The noise standard deviations the filter assumes, one per signal (their units),
    /// > 0; by default the sensors' own.
    pub noise: Vec<f64>,
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self::IDEAL
    }
}

/// A plant parameter that `[uncertainty]` may draw (docs/model.md §11), in the canonical order of
/// [`ParamKey::ALL`]: the keys of `[vehicle]` in the table's order, then
/// `actuator.time_constant`, `disturbance.amplitude`, `disturbance.frequency`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ParamKey {
    /// `vehicle.sprung_mass` (kg, > 0).
    SprungMass,
    /// `vehicle.unsprung_mass` (kg, > 0).
    UnsprungMass,
    /// `vehicle.suspension_stiffness` (N/m, ≥ 0).
    SuspensionStiffness,
    /// `vehicle.suspension_damping` (N·s/m, ≥ 0).
    SuspensionDamping,
    /// `vehicle.tire_stiffness` (N/m, ≥ 0).
    TireStiffness,
    /// `vehicle.tire_damping` (N·s/m, ≥ 0).
    TireDamping,
    /// `vehicle.pitch_inertia` of the half car (kg·m², > 0, docs/model.md §14).
    PitchInertia,
    /// `vehicle.front_distance` of the half car (m, > 0, docs/model.md §14).
    FrontDistance,
    /// `vehicle.rear_distance` of the half car (m, > 0, docs/model.md §14).
    RearDistance,
    /// `vehicle.front_suspension_stiffness` of the half car (N/m, > 0, docs/model.md §14).
    FrontSuspensionStiffness,
    /// `vehicle.rear_suspension_stiffness` of the half car (N/m, > 0, docs/model.md §14).
    RearSuspensionStiffness,
    /// `vehicle.front_suspension_damping` of the half car (N·s/m, ≥ 0, docs/model.md §14).
    FrontSuspensionDamping,
    /// `vehicle.rear_suspension_damping` of the half car (N·s/m, ≥ 0, docs/model.md §14).
    RearSuspensionDamping,
    /// `vehicle.front_unsprung_mass` of the half car (kg, > 0, docs/model.md §14).
    FrontUnsprungMass,
    /// `vehicle.rear_unsprung_mass` of the half car (kg, > 0, docs/model.md §14).
    RearUnsprungMass,
    /// `vehicle.front_tire_stiffness` of the half car (N/m, > 0, docs/model.md §14).
    FrontTireStiffness,
    /// `vehicle.rear_tire_stiffness` of the half car (N/m, > 0, docs/model.md §14).
    RearTireStiffness,
    /// `vehicle.front_tire_damping` of the half car (N·s/m, ≥ 0, docs/model.md §14).
    FrontTireDamping,
    /// `vehicle.rear_tire_damping` of the half car (N·s/m, ≥ 0, docs/model.md §14).
    RearTireDamping,
    /// `actuator.time_constant` (s, > 0).
    ActuatorTimeConstant,
    /// `disturbance.amplitude` (N, any sign).
    DisturbanceAmplitude,
    /// `disturbance.frequency` (Hz, ≥ 0).
    DisturbanceFrequency,
}

/// The values a parameter may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// Any finite number.
    Any,
}

impl ParamKey {
    /// Every key, in the canonical order (the half car's vehicle keys after the quarter
    /// car's: `sprung_mass` is both cars').
    pub const ALL: [Self; 22] = [
        Self::SprungMass,
        Self::UnsprungMass,
        Self::SuspensionStiffness,
        Self::SuspensionDamping,
        Self::TireStiffness,
        Self::TireDamping,
        Self::PitchInertia,
        Self::FrontDistance,
        Self::RearDistance,
        Self::FrontSuspensionStiffness,
        Self::RearSuspensionStiffness,
        Self::FrontSuspensionDamping,
        Self::RearSuspensionDamping,
        Self::FrontUnsprungMass,
        Self::RearUnsprungMass,
        Self::FrontTireStiffness,
        Self::RearTireStiffness,
        Self::FrontTireDamping,
        Self::RearTireDamping,
        Self::ActuatorTimeConstant,
        Self::DisturbanceAmplitude,
        Self::DisturbanceFrequency,
    ];

    /// `(table, key)`, e.g. `("vehicle", "sprung_mass")`.
    pub fn parts(self) -> (&'static str, &'static str) {
        match self {
            Self::SprungMass => ("vehicle", "sprung_mass"),
            Self::UnsprungMass => ("vehicle", "unsprung_mass"),
            Self::SuspensionStiffness => ("vehicle", "suspension_stiffness"),
            Self::SuspensionDamping => ("vehicle", "suspension_damping"),
            Self::TireStiffness => ("vehicle", "tire_stiffness"),
            Self::TireDamping => ("vehicle", "tire_damping"),
            Self::PitchInertia => ("vehicle", "pitch_inertia"),
            Self::FrontDistance => ("vehicle", "front_distance"),
            Self::RearDistance => ("vehicle", "rear_distance"),
            Self::FrontSuspensionStiffness => ("vehicle", "front_suspension_stiffness"),
            Self::RearSuspensionStiffness => ("vehicle", "rear_suspension_stiffness"),
            Self::FrontSuspensionDamping => ("vehicle", "front_suspension_damping"),
            Self::RearSuspensionDamping => ("vehicle", "rear_suspension_damping"),
            Self::FrontUnsprungMass => ("vehicle", "front_unsprung_mass"),
            Self::RearUnsprungMass => ("vehicle", "rear_unsprung_mass"),
            Self::FrontTireStiffness => ("vehicle", "front_tire_stiffness"),
            Self::RearTireStiffness => ("vehicle", "rear_tire_stiffness"),
            Self::FrontTireDamping => ("vehicle", "front_tire_damping"),
            Self::RearTireDamping => ("vehicle", "rear_tire_damping"),
            Self::ActuatorTimeConstant => ("actuator", "time_constant"),
            Self::DisturbanceAmplitude => ("disturbance", "amplitude"),
            Self::DisturbanceFrequency => ("disturbance", "frequency"),
        }
    }

    /// `table.key`, e.g. `vehicle.sprung_mass`.
    pub fn name(self) -> String {
        let (t, k) = self.parts();
        format!("{t}.{k}")
    }

    /// The unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::SprungMass | Self::UnsprungMass => raw::Kg::NAME,
            Self::SuspensionStiffness | Self::TireStiffness => raw::NPerM::NAME,
            Self::SuspensionDamping | Self::TireDamping => raw::NsPerM::NAME,
            Self::ActuatorTimeConstant => raw::Second::NAME,
            Self::DisturbanceAmplitude => raw::Newton::NAME,
            Self::DisturbanceFrequency => raw::Hertz::NAME,
            Self::PitchInertia => raw::KgM2::NAME,
            Self::FrontDistance | Self::RearDistance => raw::Metre::NAME,
            Self::FrontSuspensionStiffness
            | Self::RearSuspensionStiffness
            | Self::FrontTireStiffness
            | Self::RearTireStiffness => raw::NPerM::NAME,
            Self::FrontSuspensionDamping
            | Self::RearSuspensionDamping
            | Self::FrontTireDamping
            | Self::RearTireDamping => raw::NsPerM::NAME,
            Self::FrontUnsprungMass | Self::RearUnsprungMass => raw::Kg::NAME,
        }
    }

    /// The values the parameter may take.
    pub fn domain(self) -> Domain {
        match self {
            Self::SprungMass
            | Self::UnsprungMass
            | Self::TireStiffness
            | Self::ActuatorTimeConstant => Domain::Positive,
            Self::SuspensionStiffness
            | Self::SuspensionDamping
            | Self::TireDamping
            | Self::DisturbanceFrequency => Domain::NonNegative,
            Self::DisturbanceAmplitude => Domain::Any,
            Self::PitchInertia
            | Self::FrontDistance
            | Self::RearDistance
            | Self::FrontSuspensionStiffness
            | Self::RearSuspensionStiffness
            | Self::FrontUnsprungMass
            | Self::RearUnsprungMass
            | Self::FrontTireStiffness
            | Self::RearTireStiffness => Domain::Positive,
            Self::FrontSuspensionDamping
            | Self::RearSuspensionDamping
            | Self::FrontTireDamping
            | Self::RearTireDamping => Domain::NonNegative,
        }
    }

    /// Whether this is a key of the half car's `[vehicle]` (docs/model.md §14);
    /// `sprung_mass` is both cars'.
    pub fn of_half_car(self) -> bool {
        self == Self::SprungMass || (self.parts().0 == "vehicle" && !self.of_quarter_car())
    }

    /// Whether this is a key of the quarter car's `[vehicle]` (docs/model.md §1).
    pub fn of_quarter_car(self) -> bool {
        matches!(
            self,
            Self::SprungMass
                | Self::UnsprungMass
                | Self::SuspensionStiffness
                | Self::SuspensionDamping
                | Self::TireStiffness
                | Self::TireDamping
        )
    }
}

/// A distribution of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on `[low, high]`, `low < high`, both in the parameter's domain.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal; for a parameter that must be positive (or ≥ 0) a draw `<= 0` is drawn
    /// again (docs/model.md §11), so the mean must be `> 0` there.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, ≥ 0.
        std: f64,
    },
}

/// `[uncertainty]` (docs/model.md §11): the population of plants of `ridelab robustness`.
#[derive(Clone, Debug, PartialEq)]
pub struct UncertaintySpec {
    pub(super) samples: usize,
    pub(super) seed: u64,
    pub(super) parameters: Vec<(ParamKey, Distribution)>,
}

impl Default for UncertaintySpec {
    fn default() -> Self {
        Self {
            samples: 1000,
            seed: 1,
            parameters: Vec::new(),
        }
    }
}

impl UncertaintySpec {
    /// Number of plants drawn (default 1000).
    pub fn samples(&self) -> usize {
        self.samples
    }
    /// Seed of the draws (default 1).
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// The drawn parameters in the canonical order of [`ParamKey::ALL`] (not the file's).
    pub fn parameters(&self) -> &[(ParamKey, Distribution)] {
        &self.parameters
    }
}

/// `[frequency]` (docs/model.md §13): the sine roads of `ridelab frequency`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencySpec {
    pub(super) amplitude: f64,
    pub(super) min: f64,
    pub(super) max: f64,
    pub(super) points: usize,
    pub(super) keep_disturbance: bool,
}

impl Default for FrequencySpec {
    fn default() -> Self {
        Self {
            amplitude: 0.005,
            min: 0.5,
            max: 20.0,
            points: 30,
            keep_disturbance: false,
        }
    }
}

impl FrequencySpec {
    /// Road amplitude `a` (m), > 0 (default 0.005).
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    /// Lowest frequency `f_min` (Hz), > 0 (default 0.5).
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Highest frequency `f_max` (Hz), > `f_min` (default 20).
    pub fn max(&self) -> f64 {
        self.max
    }
    /// Number of frequencies `P`, ≥ 2 (default 30).
    pub fn points(&self) -> usize {
        self.points
    }
    /// Whether the disturbance stays on (default false).
    pub fn keep_disturbance(&self) -> bool {
        self.keep_disturbance
    }
    /// `f_j = f_min·(f_max/f_min)^(j/(P−1))`, `j = 0…P−1`, with `f_{P−1} = f_max` exactly.
    pub fn frequencies(&self) -> Vec<f64> {
        let p = self.points;
        (0..p)
            .map(|j| {
                if j + 1 == p {
                    self.max
                } else {
                    self.min * (self.max / self.min).powf(j as f64 / (p - 1) as f64)
                }
            })
            .collect()
    }
}

/// The numeric indicators of `indicators.json` that `[tuning] objectives` and
/// `[tuning.constraints]` may name (docs/model.md §5, §10, and the extra ones of `output.rs`).
pub const INDICATOR_NAMES: &[&str] = &ridelab_sim::Indicators::NAMES;

/// The paper's objectives (docs/model.md §6), the default of `[tuning] objectives`.
pub const PAPER_OBJECTIVES: &[&str] = &["psi1", "psi2", "psi3", "psi4", "psi5"];

/// `[tuning] objectives = "comfort"` (docs/model.md §12): the suspension's classic
/// trade-off — ride comfort (ISO 2631 `aw_rms`), road holding (`rhi`) and rattle space
/// (`max_suspension_travel`) — with no reward for low control effort.
pub const COMFORT_OBJECTIVES: &[&str] = &["aw_rms", "rhi", "max_suspension_travel"];

/// `[tuning]` (docs/model.md §6, §12).
#[derive(Clone, Debug, PartialEq)]
pub struct TuningSpec {
    pub(super) population: Option<usize>,
    pub(super) generations: usize,
    pub(super) seed: u64,
    pub(super) stability_constraint: bool,
    pub(super) disturbance_bound: f64,
    pub(super) algorithm: &'static str,
    pub(super) objectives: Vec<&'static str>,
    pub(super) constraints: Vec<(&'static str, f64)>,
    pub(super) bounds: Vec<(&'static str, (f64, f64))>,
    pub(super) kind_bounds: Vec<(ControllerKind, &'static str, (f64, f64))>,
}

impl TuningSpec {
    /// Population size (`None`: the algorithm's default, 100 for NSGA-II).
    pub fn population(&self) -> Option<usize> {
        self.population
    }
    /// Number of generations (default 100).
    pub fn generations(&self) -> usize {
        self.generations
    }
    /// Seed of the optimiser (default 1).
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Whether the stability conditions of docs/model.md §4 are constraints (default false).
    pub fn stability_constraint(&self) -> bool {
        self.stability_constraint
    }
    /// Disturbance force bound `D` (N) of the stability conditions (default: the
    /// disturbance's amplitude).
    pub fn disturbance_bound(&self) -> f64 {
        self.disturbance_bound
    }
    /// `"nsga2"` (default), `"nsga3"` or `"gamultiobj"`.
    pub fn algorithm(&self) -> &'static str {
        self.algorithm
    }
    /// The indicators minimised, in the file's order (default `psi1 … psi5`); each one of
    /// [`INDICATOR_NAMES`], no duplicates.
    pub fn objectives(&self) -> &[&'static str] {
        &self.objectives
    }
    /// Upper bounds on indicators, `(name, bound)` in the order of [`INDICATOR_NAMES`].
    pub fn constraints(&self) -> &[(&'static str, f64)] {
        &self.constraints
    }
    /// The bounds given in `[tuning.bounds]` (in the parameters' own units), in the order
    /// of the `Tunable` parameter lists; the others take their kind's defaults.
    pub fn bounds(&self) -> &[(&'static str, (f64, f64))] {
        &self.bounds
    }
    /// The bounds given in `[tuning.bounds.KIND]`: `(kind, name, bound)`, in the order
    /// of the kinds and their parameter lists.
    pub fn kind_bounds(&self) -> &[(ControllerKind, &'static str, (f64, f64))] {
        &self.kind_bounds
    }
    /// The bounds a tuning of `kind` reads: `[tuning.bounds]`, each overridden by
    /// `[tuning.bounds.KIND]`'s own for that parameter.
    pub fn bounds_for(&self, kind: ControllerKind) -> Vec<(&'static str, (f64, f64))> {
        let own = self.kind_bounds.iter().filter(|(k, _, _)| *k == kind);
        let mut out: Vec<(&'static str, (f64, f64))> = self
            .bounds
            .iter()
            .filter(|(n, _)| !own.clone().any(|(_, m, _)| m == n))
            .copied()
            .collect();
        out.extend(own.map(|(_, n, b)| (*n, *b)));
        out
    }
    /// The bound given for `name`, if any.
    pub fn bound(&self, name: &str) -> Option<(f64, f64)> {
        self.bounds
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, b)| *b)
    }
}

/// `name` must be a finite number > 0.
pub(super) fn positive<U: Unit>(name: &'static str, v: f64) -> Result<(), (&'static str, String)> {
    if !v.is_finite() {
        return Err((
            name,
            format!("expected a finite number ({}), found {v}", U::NAME),
        ));
    }
    if v <= 0.0 {
        return Err((
            name,
            format!("expected a number > 0 ({}), found {v}", U::NAME),
        ));
    }
    Ok(())
}

/// `name` must be a finite number ≥ 0.
pub(super) fn non_negative<U: Unit>(
    name: &'static str,
    v: f64,
) -> Result<(), (&'static str, String)> {
    if !v.is_finite() {
        return Err((
            name,
            format!("expected a finite number ({}), found {v}", U::NAME),
        ));
    }
    if v < 0.0 {
        return Err((
            name,
            format!("expected a number >= 0 ({}), found {v}", U::NAME),
        ));
    }
    Ok(())
}

/// `name` must be finite.
pub(super) fn finite<U: Unit>(name: &'static str, v: f64) -> Result<(), (&'static str, String)> {
    if !v.is_finite() {
        return Err((
            name,
            format!("expected a finite number ({}), found {v}", U::NAME),
        ));
    }
    Ok(())
}

/// A limit: `> 0`, `inf` for none.
fn limit<U: Unit>(name: &'static str, v: f64) -> Result<(), (&'static str, String)> {
    if v.is_nan() || v <= 0.0 {
        return Err((
            name,
            format!(
                "expected a number > 0 ({}; inf for no limit), found {v}",
                U::NAME
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequencies_end_exactly_on_the_maximum() {
        let f = FrequencySpec::default().frequencies();
        assert_eq!(f.len(), 30);
        assert_eq!(f[0], 0.5);
        assert_eq!(f[29], 20.0);
        assert!(f.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn actuator_and_sensor_checks() {
        assert!(ActuatorSpec::IDEAL.check().is_ok());
        let a = ActuatorSpec {
            force_limit: 0.0,
            ..ActuatorSpec::IDEAL
        };
        assert_eq!(a.check().unwrap_err().0, "force_limit");
        let a = ActuatorSpec {
            kind: ActuatorKind::FirstOrder {
                time_constant: f64::INFINITY,
            },
            ..ActuatorSpec::IDEAL
        };
        assert_eq!(a.check().unwrap_err().0, "time_constant");
        let s = SensorSpec {
            noise: [0.0, 1e-3, 0.0, 0.0],
            velocity: VelocitySource::Difference,
            ..SensorSpec::IDEAL
        };
        let (key, msg) = s.check().unwrap_err();
        assert_eq!(key, "noise");
        assert!(msg.contains("difference"), "{msg}");
        assert!(SensorSpec {
            noise: [1e-3, 0.0, 1e-3, 0.0],
            ..s
        }
        .check()
        .is_ok());
    }
}
