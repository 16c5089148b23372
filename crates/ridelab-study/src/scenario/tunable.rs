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

use super::controller::{ControllerKind, ControllerSpec};
use super::raw::{self, Unit};
use ridelab_model::QuarterCarParams;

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
    /// A gain searched on `[0, hi]`, linearly.
    pub const fn gain(name: &'static str, unit: &'static str, hi: f64) -> Self {
        Self {
            name,
            unit,
            default_bounds: Some((0.0, hi)),
            scale: Scale::Linear,
            zero_allowed: true,
        }
    }
    /// A weight searched on `[lo, hi]` on a log10 scale.
    pub const fn weight(name: &'static str, unit: &'static str, lo: f64, hi: f64) -> Self {
        Self {
            name,
            unit,
            default_bounds: Some((lo, hi)),
            scale: Scale::Log10,
            zero_allowed: false,
        }
    }
    /// The sliding surface's slope `α` (1/s): tuned only when `[tuning.bounds]` names it.
    pub const ALPHA: Self = Self {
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

/// A controller kind with parameters to tune (its [`ControllerKind::tuned_parameters`]
/// are not empty): the decision vector and its constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tunable {
    kind: ControllerKind,
}

impl ControllerKind {
    /// The kind's [`Tunable`], `None` for a kind without parameters to tune (the passive
    /// car).
    pub fn tunable(self) -> Option<Tunable> {
        (!self.tuned_parameters().is_empty()).then_some(Tunable { kind: self })
    }
}

/// Every tunable kind, in order.
pub fn tunable_kinds() -> impl Iterator<Item = Tunable> {
    ControllerKind::ALL.iter().filter_map(|k| k.tunable())
}

/// The tunable kinds' names for a message: `smc, hosmc, skyhook or lqr`.
pub fn tunable_names() -> String {
    let kinds: Vec<&str> = tunable_kinds().map(|t| t.kind().name()).collect();
    match kinds.split_last() {
        Some((last, [])) => (*last).to_string(),
        Some((last, init)) => format!("{} or {last}", init.join(", ")),
        None => "no kind".into(),
    }
}

impl Tunable {
    /// The kind.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The parameters, in the decision vector's order (optional ones last).
    pub fn parameters(&self) -> &'static [TunedParameter] {
        self.kind.tuned_parameters()
    }

    /// `spec` (of this kind) with parameter `name` set to `value`.
    pub fn set(&self, spec: ControllerSpec, name: &str, value: f64) -> ControllerSpec {
        debug_assert_eq!(spec.kind(), self.kind);
        spec.with(name, value)
    }

    /// Number of stability constraints (docs/model.md §4); 0 for a kind without conditions.
    pub fn constraint_count(&self) -> usize {
        self.kind.constraint_count()
    }

    /// The stability constraints `g ≤ 0` of `spec` for `Δ = D/ms` (m/s²).
    pub fn constraints(&self, spec: &ControllerSpec, delta: f64) -> Vec<f64> {
        spec.constraints(delta)
    }

    /// The decision variables with `given` bounds (from `[tuning.bounds]`, in the
    /// parameters' units) over the defaults on `car` (docs/model.md §12: those of a
    /// parameter that scales with the car multiplied by its factor); a bound of a
    /// parameter this kind does not tune is an error naming the kinds that do.
    pub fn variables(
        &self,
        given: &[(&'static str, (f64, f64))],
        car: &QuarterCarParams,
    ) -> Result<Vec<Variable>, String> {
        for (name, _) in given {
            if !self.parameters().iter().any(|p| p.name == *name) {
                let owners: Vec<&str> = tunable_kinds()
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
            let Some((lo, hi)) = given.or(self.default_bounds(p, car)) else {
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

    /// The default bounds of `p` on `car`: the rig's multiplied by the parameter's factor
    /// ([`ControllerKind::car_scale`]).
    pub fn default_bounds(&self, p: &TunedParameter, car: &QuarterCarParams) -> Option<(f64, f64)> {
        let f = self.kind.car_scale(p.name, car);
        p.default_bounds.map(|(lo, hi)| (lo * f, hi * f))
    }

    /// The controller at decision vector `x`: `base` (of this kind) with each variable's
    /// parameter set.
    pub fn build(&self, base: ControllerSpec, variables: &[Variable], x: &[f64]) -> ControllerSpec {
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

/// The parameter `name` of any tunable kind.
pub fn tuned_parameter(name: &str) -> Option<TunedParameter> {
    tunable_kinds()
        .flat_map(|t| t.parameters().iter())
        .find(|p| p.name == name)
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::controller::{HosmcSpec, LqrSpec, ReferenceSpec, SmcSpec};
    use ridelab_control::Switching;

    fn smc() -> Tunable {
        ControllerKind::Smc.tunable().unwrap()
    }
    fn hosmc() -> Tunable {
        ControllerKind::Hosmc.tunable().unwrap()
    }
    fn lqr() -> Tunable {
        ControllerKind::Lqr.tunable().unwrap()
    }

    #[test]
    fn smc_and_hosmc_keep_their_decision_vectors() {
        let v = smc().variables(&[], &QuarterCarParams::PAPER).unwrap();
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].parameter.name, v[0].bounds), ("k", (0.0, 5.0)));
        let v = smc()
            .variables(
                &[("alpha", (2.0, 20.0)), ("k", (0.0, 2.0))],
                &QuarterCarParams::PAPER,
            )
            .unwrap();
        let names: Vec<String> = v.iter().map(|v| v.parameter.variable_name()).collect();
        assert_eq!(names, ["k", "alpha"]);
        let base = ControllerSpec::default_for(ControllerKind::Smc);
        assert_eq!(
            smc().build(base, &v, &[0.7, 3.0]),
            ControllerSpec::Smc(SmcSpec {
                alpha: 3.0,
                k: 0.7,
                switching: Switching::Sign,
                reference: ReferenceSpec::Zero,
            })
        );
        let v = hosmc().variables(&[], &QuarterCarParams::PAPER).unwrap();
        assert_eq!(
            v.iter().map(|v| v.bounds).collect::<Vec<_>>(),
            [(0.0, 10.0), (0.0, 50.0)]
        );
        let s = hosmc().build(ControllerSpec::default(), &v, &[2.0, 3.0]);
        assert_eq!(
            s,
            ControllerSpec::Hosmc(HosmcSpec {
                alpha: 10.0,
                k1: 2.0,
                k2: 3.0,
                anti_windup: false,
                reference: ReferenceSpec::Zero,
            })
        );
        assert_eq!(hosmc().constraints(&s, 0.5)[0], -1.0);
    }

    #[test]
    fn bounds_of_another_kind_are_named() {
        let e = smc()
            .variables(&[("k1", (0.0, 1.0))], &QuarterCarParams::PAPER)
            .unwrap_err();
        assert_eq!(e, "k1 is a parameter of kind \"hosmc\", not of \"smc\"");
        let e = lqr()
            .variables(&[("alpha", (1.0, 2.0))], &QuarterCarParams::PAPER)
            .unwrap_err();
        assert_eq!(
            e,
            "alpha is a parameter of kinds \"smc\" and \"hosmc\", not of \"lqr\""
        );
    }

    #[test]
    fn lqr_weights_on_a_log_scale() {
        let v = lqr()
            .variables(&[("r", (1e-3, 1e-1))], &QuarterCarParams::PAPER)
            .unwrap();
        assert_eq!(v.len(), 5);
        assert_eq!(v[4].bounds, (-3.0, -1.0));
        assert_eq!(v[0].parameter.variable_name(), "log10_q_acceleration");
        let s = lqr().build(
            ControllerSpec::default_for(ControllerKind::Lqr),
            &v,
            &[0.0, 4.0, 2.0, -2.0, -2.0],
        );
        let ControllerSpec::Lqr(LqrSpec { q_travel, r, .. }) = s else {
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
    fn every_tuned_parameter_is_a_bounds_key_of_its_own_table_and_of_its_kind() {
        let mut text = String::from("[tuning.bounds]\n");
        let mut names: Vec<&str> = Vec::new();
        for p in tunable_kinds().flat_map(|t| t.parameters()) {
            if !names.contains(&p.name) {
                names.push(p.name);
                text += &format!("{} = [1, 2]\n", p.name);
            }
        }
        for t in tunable_kinds() {
            text += &format!("[tuning.bounds.{}]\n", t.kind().name());
            for p in t.parameters() {
                text += &format!("{} = [3, 4]\n", p.name);
            }
        }
        let s = crate::scenario::Scenario::parse(&text, "t.toml", None).unwrap();
        let shared: Vec<&str> = s.tuning().bounds().iter().map(|(n, _)| *n).collect();
        assert_eq!(shared, names);
        assert!(s.tuning().bounds().iter().all(|(_, b)| *b == (1.0, 2.0)));
        for t in tunable_kinds() {
            let own: Vec<&str> = t.parameters().iter().map(|p| p.name).collect();
            let got = s.tuning().bounds_for(t.kind());
            for name in own {
                let b = got.iter().find(|(n, _)| *n == name).map(|(_, b)| *b);
                assert_eq!(b, Some((3.0, 4.0)), "{} {name}", t.kind().name());
            }
        }
    }
}
