//! Controllers whose parameters `ridelab tune` searches (docs/model.md §6, §12): the decision
//! variables, their default bounds and scale, a controller from a decision vector, and
//! the stability conditions as constraints `g ≤ 0`.
//!
//! | kind | decision vector `x` (default bounds) | stability constraints |
//! |---|---|---|
//! | `smc` | `k` ∈ [0, 5] m/s²; then `alpha` if bounded | `g1 = Δ − k` |
//! | `hosmc` | `k1` ∈ [0, 10] m^½/s^1.5, `k2` ∈ [0, 50] m/s³; then `alpha` if bounded | `g1 = 2Δ − k1`, `g2 = k1Δ²/(8(k1 − 2Δ)) − k2` (0 while `k1 ≤ 2Δ`) |
//! | `skyhook` | `c_sky`, `c_ground` ∈ [0, 2000] N·s/m | none |
//! | `lqr` | `log10_q_acceleration` ∈ [−2, 2], `log10_q_travel` ∈ [2, 6], `log10_q_tire` ∈ [2, 6], `log10_q_velocity` ∈ [−2, 4], `log10_r` ∈ [−4, 0] | none |
//!
//! `Δ = D/ms` (m/s²). The LQR weights are searched on a log10 scale (`[tuning.bounds]`
//! still gives them in their own units, so both ends must be > 0): each spans decades, and
//! only their ratios matter. The default ranges are centred on docs/model.md §12's defaults
//! (`q_acceleration` 1, `q_travel` 1e4, `q_tire` 2.5e4, `r` 1e-2) two decades either side;
//! `q_velocity`, 0 by default, from 1e-2 (negligible next to the others) to 1e4 (a
//! velocity weight as strong as the travel's). `alpha` is a decision variable of `smc`
//! and `hosmc` only when `[tuning.bounds] alpha` is given, and comes last.

use ridelab_control::{stability, Switching};

use super::controller::{ControllerKind, ControllerSpec};
use super::raw::{self, Unit};

/// How a parameter maps to its decision variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// `x = value`.
    Linear,
    /// `x = log10(value)`; bounds must be > 0.
    Log10,
}

/// A parameter a kind can tune.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TunedParameter {
    /// The key in `[controller]` and `[tuning.bounds]`.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The default bounds, in the parameter's unit; `None` for a parameter tuned only
    /// when `[tuning.bounds]` names it (`alpha`).
    pub default_bounds: Option<(f64, f64)>,
    /// The decision variable's scale.
    pub scale: Scale,
    /// Whether a bound's lower end may be 0 (else it must be > 0).
    pub zero_allowed: bool,
}

impl TunedParameter {
    const fn gain(name: &'static str, unit: &'static str, hi: f64) -> Self {
        Self {
            name,
            unit,
            default_bounds: Some((0.0, hi)),
            scale: Scale::Linear,
            zero_allowed: true,
        }
    }
    const fn weight(name: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        Self {
            name,
            unit,
            default_bounds: Some((lo, hi)),
            scale: Scale::Log10,
            zero_allowed: false,
        }
    }
    const ALPHA: Self = Self {
        name: "alpha",
        unit: raw::PerSecond::NAME,
        default_bounds: None,
        scale: Scale::Linear,
        zero_allowed: false,
    };

    /// The decision variable's name: the key, or `log10_KEY`.
    pub fn variable_name(&self) -> String {
        match self.scale {
            Scale::Linear => self.name.to_string(),
            Scale::Log10 => format!("log10_{}", self.name),
        }
    }

    /// Check a `[lower, upper]` bound given in the parameter's unit.
    pub fn check_bounds(&self, (lo, hi): (f64, f64)) -> Result<(), String> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!(
                "expected [lower, upper] with finite lower < upper ({}), found [{lo}, {hi}]",
                self.unit
            ));
        }
        if self.zero_allowed && lo < 0.0 {
            return Err(format!("the lower bound must be >= 0, found {lo}"));
        }
        if !self.zero_allowed && lo <= 0.0 {
            return Err(format!(
                "the lower bound must be > 0{}, found {lo}",
                match self.scale {
                    Scale::Log10 => " (searched on a log10 scale)",
                    Scale::Linear => " (α > 0 for stability)",
                }
            ));
        }
        Ok(())
    }
}

/// One decision variable of a tuning.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The parameter.
    pub parameter: TunedParameter,
    /// Bounds of the decision variable (log10 of the parameter's for [`Scale::Log10`]).
    pub bounds: (f64, f64),
}

impl Variable {
    /// The parameter's value at decision value `x`.
    pub fn value(&self, x: f64) -> f64 {
        match self.parameter.scale {
            Scale::Linear => x,
            Scale::Log10 => 10f64.powf(x),
        }
    }
}

/// A controller kind with parameters to tune.
pub trait Tunable: Sync {
    /// The kind.
    fn kind(&self) -> ControllerKind;

    /// The parameters, in the decision vector's order (optional ones last).
    fn parameters(&self) -> &'static [TunedParameter];

    /// `spec` (of this kind) with parameter `name` set to `value`.
    fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec;

    /// Number of stability constraints (docs/model.md §4); 0 for a kind without conditions.
    fn constraint_count(&self) -> usize;

    /// The stability constraints `g ≤ 0` of `spec` for `Δ = D/ms` (m/s²).
    fn constraints(&self, spec: &ControllerSpec, delta: f64) -> Vec<f64>;

    /// The decision variables with `given` bounds (from `[tuning.bounds]`, in the
    /// parameters' units) over the defaults; a bound of a parameter this kind does not
    /// tune is an error naming the kinds that do.
    fn variables(&self, given: &[(&'static str, (f64, f64))]) -> Result<Vec<Variable>, String> {
        for (name, _) in given {
            if !self.parameters().iter().any(|p| p.name == *name) {
                let owners: Vec<&str> = TUNABLE
                    .iter()
                    .filter(|t| t.parameters().iter().any(|p| p.name == *name))
                    .map(|t| t.kind().name())
                    .collect();
                return Err(format!(
                    "{name} is a parameter of {}, not of \"{}\"",
                    kinds_phrase(&owners),
                    self.kind().name()
                ));
            }
        }
        let mut out = Vec::new();
        for p in self.parameters() {
            let given = given.iter().find(|(n, _)| *n == p.name).map(|(_, b)| *b);
            let Some((lo, hi)) = given.or(p.default_bounds) else {
                continue;
            };
            let bounds = match p.scale {
                Scale::Linear => (lo, hi),
                Scale::Log10 => (lo.log10(), hi.log10()),
            };
            out.push(Variable {
                parameter: *p,
                bounds,
            });
        }
        Ok(out)
    }

    /// The controller at decision vector `x`: `base` (of this kind) with each variable's
    /// parameter set.
    fn build(&self, base: ControllerSpec, variables: &[Variable], x: &[f64]) -> ControllerSpec {
        variables.iter().zip(x).fold(base, |s, (v, &xi)| {
            self.set(s, v.parameter.name, v.value(xi))
        })
    }
}

/// `kind "a"` or `kinds "a" and "b"`.
pub fn kinds_phrase(kinds: &[&str]) -> String {
    let q: Vec<String> = kinds.iter().map(|k| format!("\"{k}\"")).collect();
    match q.as_slice() {
        [one] => format!("kind {one}"),
        [init @ .., last] => format!("kinds {} and {last}", init.join(", ")),
        [] => "no kind".into(),
    }
}

/// `smc`.
pub struct SmcTuning;
/// `hosmc`.
pub struct HosmcTuning;
/// `skyhook`.
pub struct SkyhookTuning;
/// `lqr`.
pub struct LqrTuning;

/// Every tunable kind.
pub const TUNABLE: [&dyn Tunable; 4] = [&SmcTuning, &HosmcTuning, &SkyhookTuning, &LqrTuning];

impl ControllerKind {
    /// The kind's [`Tunable`], `None` for the passive car.
    pub fn tunable(self) -> Option<&'static dyn Tunable> {
        match self {
            Self::Passive => None,
            Self::Smc => Some(&SmcTuning),
            Self::Hosmc => Some(&HosmcTuning),
            Self::Skyhook => Some(&SkyhookTuning),
            Self::Lqr => Some(&LqrTuning),
        }
    }
}

/// The parameter `name` of any tunable kind.
pub fn tuned_parameter(name: &str) -> Option<TunedParameter> {
    TUNABLE
        .iter()
        .flat_map(|t| t.parameters().iter())
        .find(|p| p.name == name)
        .copied()
}

impl Tunable for SmcTuning {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Smc
    }
    fn parameters(&self) -> &'static [TunedParameter] {
        const P: &[TunedParameter] = &[
            TunedParameter::gain("k", raw::MPerS2::NAME, 5.0),
            TunedParameter::ALPHA,
        ];
        P
    }
    fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec {
        match (spec, name) {
            (
                ControllerSpec::Smc {
                    alpha, switching, ..
                },
                "k",
            ) => ControllerSpec::Smc {
                alpha,
                k: value,
                switching,
            },
            (ControllerSpec::Smc { k, switching, .. }, "alpha") => ControllerSpec::Smc {
                alpha: value,
                k,
                switching,
            },
            (s, n) => unreachable!("smc has no parameter {n} ({s:?})"),
        }
    }
    fn constraint_count(&self) -> usize {
        1
    }
    fn constraints(&self, spec: &ControllerSpec, delta: f64) -> Vec<f64> {
        match *spec {
            ControllerSpec::Smc { k, .. } => vec![delta - k],
            ref s => unreachable!("not an smc: {s:?}"),
        }
    }
}

impl Tunable for HosmcTuning {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Hosmc
    }
    fn parameters(&self) -> &'static [TunedParameter] {
        const P: &[TunedParameter] = &[
            TunedParameter::gain("k1", raw::K1Unit::NAME, 10.0),
            TunedParameter::gain("k2", raw::K2Unit::NAME, 50.0),
            TunedParameter::ALPHA,
        ];
        P
    }
    fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec {
        let ControllerSpec::SuperTwisting {
            mut alpha,
            mut k1,
            mut k2,
        } = spec
        else {
            unreachable!("not a hosmc: {spec:?}")
        };
        match name {
            "k1" => k1 = value,
            "k2" => k2 = value,
            "alpha" => alpha = value,
            n => unreachable!("hosmc has no parameter {n}"),
        }
        ControllerSpec::SuperTwisting { alpha, k1, k2 }
    }
    fn constraint_count(&self) -> usize {
        2
    }
    fn constraints(&self, spec: &ControllerSpec, d: f64) -> Vec<f64> {
        let ControllerSpec::SuperTwisting { k1, k2, .. } = *spec else {
            unreachable!("not a hosmc: {spec:?}")
        };
        let g2 = if k1 > 2.0 * d {
            stability::super_twisting_k2_bound(k1, d) - k2
        } else {
            0.0
        };
        vec![2.0 * d - k1, g2]
    }
}

impl Tunable for SkyhookTuning {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Skyhook
    }
    fn parameters(&self) -> &'static [TunedParameter] {
        const P: &[TunedParameter] = &[
            TunedParameter::gain("c_sky", raw::NsPerM::NAME, 2000.0),
            TunedParameter::gain("c_ground", raw::NsPerM::NAME, 2000.0),
        ];
        P
    }
    fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec {
        let ControllerSpec::Skyhook {
            mut c_sky,
            mut c_ground,
        } = spec
        else {
            unreachable!("not a skyhook: {spec:?}")
        };
        match name {
            "c_sky" => c_sky = value,
            "c_ground" => c_ground = value,
            n => unreachable!("skyhook has no parameter {n}"),
        }
        ControllerSpec::Skyhook { c_sky, c_ground }
    }
    fn constraint_count(&self) -> usize {
        0
    }
    fn constraints(&self, _: &ControllerSpec, _: f64) -> Vec<f64> {
        vec![]
    }
}

impl Tunable for LqrTuning {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Lqr
    }
    fn parameters(&self) -> &'static [TunedParameter] {
        const P: &[TunedParameter] = &[
            TunedParameter::weight("q_acceleration", raw::PerAcc2::NAME, 1e-2, 1e2),
            TunedParameter::weight("q_travel", raw::PerM2::NAME, 1e2, 1e6),
            TunedParameter::weight("q_tire", raw::PerM2::NAME, 1e2, 1e6),
            TunedParameter::weight("q_velocity", raw::PerVel2::NAME, 1e-2, 1e4),
            TunedParameter::weight("r", raw::PerN2::NAME, 1e-4, 1.0),
        ];
        P
    }
    fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec {
        let ControllerSpec::Lqr {
            mut q_acceleration,
            mut q_travel,
            mut q_tire,
            mut q_velocity,
            mut r,
        } = spec
        else {
            unreachable!("not an lqr: {spec:?}")
        };
        match name {
            "q_acceleration" => q_acceleration = value,
            "q_travel" => q_travel = value,
            "q_tire" => q_tire = value,
            "q_velocity" => q_velocity = value,
            "r" => r = value,
            n => unreachable!("lqr has no parameter {n}"),
        }
        ControllerSpec::Lqr {
            q_acceleration,
            q_travel,
            q_tire,
            q_velocity,
            r,
        }
    }
    fn constraint_count(&self) -> usize {
        0
    }
    fn constraints(&self, _: &ControllerSpec, _: f64) -> Vec<f64> {
        vec![]
    }
}

/// The controller a tuning of `kind` starts from: the kind's defaults, with `α` and the
/// switching function of `current` (the scenario's controller) where it has them.
pub fn tuning_base(kind: ControllerKind, current: &ControllerSpec) -> ControllerSpec {
    let alpha = match *current {
        ControllerSpec::Smc { alpha, .. } | ControllerSpec::SuperTwisting { alpha, .. } => alpha,
        ControllerSpec::Passive | ControllerSpec::Skyhook { .. } | ControllerSpec::Lqr { .. } => {
            ControllerSpec::DEFAULT_ALPHA
        }
    };
    match ControllerSpec::default_for(kind) {
        ControllerSpec::Smc { k, .. } => ControllerSpec::Smc {
            alpha,
            k,
            switching: match *current {
                ControllerSpec::Smc { switching, .. } => switching,
                _ => Switching::Sign,
            },
        },
        ControllerSpec::SuperTwisting { k1, k2, .. } => {
            ControllerSpec::SuperTwisting { alpha, k1, k2 }
        }
        other @ (ControllerSpec::Passive
        | ControllerSpec::Skyhook { .. }
        | ControllerSpec::Lqr { .. }) => {
            if current.kind() == kind {
                *current
            } else {
                other
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smc_and_hosmc_keep_their_decision_vectors() {
        let v = SmcTuning.variables(&[]).unwrap();
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].parameter.name, v[0].bounds), ("k", (0.0, 5.0)));
        let v = SmcTuning
            .variables(&[("alpha", (2.0, 20.0)), ("k", (0.0, 2.0))])
            .unwrap();
        let names: Vec<String> = v.iter().map(|v| v.parameter.variable_name()).collect();
        assert_eq!(names, ["k", "alpha"]);
        let base = ControllerSpec::default_for(ControllerKind::Smc);
        assert_eq!(
            SmcTuning.build(base, &v, &[0.7, 3.0]),
            ControllerSpec::Smc {
                alpha: 3.0,
                k: 0.7,
                switching: Switching::Sign
            }
        );
        let v = HosmcTuning.variables(&[]).unwrap();
        assert_eq!(
            v.iter().map(|v| v.bounds).collect::<Vec<_>>(),
            [(0.0, 10.0), (0.0, 50.0)]
        );
        let s = HosmcTuning.build(ControllerSpec::default(), &v, &[2.0, 3.0]);
        assert_eq!(
            s,
            ControllerSpec::SuperTwisting {
                alpha: 10.0,
                k1: 2.0,
                k2: 3.0
            }
        );
        assert_eq!(HosmcTuning.constraints(&s, 0.5)[0], -1.0);
    }

    #[test]
    fn bounds_of_another_kind_are_named() {
        let e = SmcTuning.variables(&[("k1", (0.0, 1.0))]).unwrap_err();
        assert_eq!(e, "k1 is a parameter of kind \"hosmc\", not of \"smc\"");
        let e = LqrTuning.variables(&[("alpha", (1.0, 2.0))]).unwrap_err();
        assert_eq!(
            e,
            "alpha is a parameter of kinds \"smc\" and \"hosmc\", not of \"lqr\""
        );
    }

    #[test]
    fn lqr_weights_on_a_log_scale() {
        let v = LqrTuning.variables(&[("r", (1e-3, 1e-1))]).unwrap();
        assert_eq!(v.len(), 5);
        assert_eq!(v[4].bounds, (-3.0, -1.0));
        assert_eq!(v[0].parameter.variable_name(), "log10_q_acceleration");
        let s = LqrTuning.build(
            ControllerSpec::default_for(ControllerKind::Lqr),
            &v,
            &[0.0, 4.0, 2.0, -2.0, -2.0],
        );
        let ControllerSpec::Lqr { q_travel, r, .. } = s else {
            panic!()
        };
        assert_eq!((q_travel, r), (1e4, 1e-2));
        let p = tuned_parameter("q_tire").unwrap();
        assert!(p.check_bounds((0.0, 1.0)).unwrap_err().contains("log10"));
        assert!(tuned_parameter("k")
            .unwrap()
            .check_bounds((0.0, 1.0))
            .is_ok());
        assert!(tuned_parameter("alpha")
            .unwrap()
            .check_bounds((0.0, 1.0))
            .is_err());
    }

    #[test]
    fn every_tunable_parameter_has_a_bounds_key() {
        let t: toml::Table = TUNABLE
            .iter()
            .flat_map(|t| t.parameters())
            .map(|p| {
                (
                    p.name.to_string(),
                    toml::Value::Array(vec![1.into(), 2.into()]),
                )
            })
            .collect();
        let mut root = toml::Table::new();
        root.insert(
            "tuning".into(),
            toml::Value::Table(
                [("bounds".to_string(), toml::Value::Table(t))]
                    .into_iter()
                    .collect(),
            ),
        );
        let raw = super::super::raw::read(root, "t").unwrap();
        let given = raw.tuning.unwrap().bounds.unwrap().given();
        assert_eq!(given.len(), 11);
        for (name, _, unit) in given {
            assert_eq!(tuned_parameter(name).unwrap().unit, unit, "{name}");
        }
    }
}
