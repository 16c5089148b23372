//! The units of what ridelab writes: one table that every writer reads — the `units`
//! objects of `indicators.json`, `compromise.json` and `summary.json`, the indicator
//! tables the command line prints, the captions of the figures.
//!
//! Units are written as files write them: ASCII, `^` for powers (decimal exponents), `*`
//! for products, `-` for dimensionless numbers and counts ([`file_unit`] turns the
//! typographic forms of the docs into these). The indicators are those of
//! docs/model.md §5 and §10 (the quarter car) and §14 (the half car): a key that both
//! cars have means the same quantity of the body (or of both axles) and has one unit.

use serde::{Serialize, Serializer};

use crate::scenario::ControllerSpec;

/// One indicator: its `indicators.json` key, its unit and what it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Indicator {
    /// The key (`rci`, `psi3`, `pitch_rci`, …).
    pub key: &'static str,
    /// The unit as files write it.
    pub unit: &'static str,
    /// What it is, in a few words (the quarter car's definition for a key both cars
    /// have; docs/model.md §14 gives the half car's).
    pub what: &'static str,
}

const fn ind(key: &'static str, unit: &'static str, what: &'static str) -> Indicator {
    Indicator { key, unit, what }
}

/// Every indicator of both cars: the quarter car's in the order of
/// [`ridelab_sim::Indicators::NAMES`], then those only the half car has
/// ([`crate::half_car::HalfCarIndicators::NAMES`]).
pub const INDICATORS: [Indicator; 27] = [
    ind("rci", "m/s^2", "ride comfort, rms(ys_ddot)"),
    ind("rhi", "N", "road holding, rms(kt(yus - y0))"),
    ind("cei", "N", "control effort, rms(u)"),
    ind("ci", "N/s", "chattering, rms(u_dot)"),
    ind("psi1", "m", "sum |x1r - ys|"),
    ind("psi2", "N/s", "rms(u_dot)"),
    ind("psi3", "-", "sign changes of ys_ddot"),
    ind("psi4", "N", "mean |u - mean|u||"),
    ind("psi5", "m/s^2", "mean |ys_ddot - mean|ys_ddot||"),
    ind("max_suspension_travel", "m", "max |ys - yus|"),
    ind("rms_suspension_travel", "m", "rms(ys - yus)"),
    ind(
        "max_tire_force_ratio",
        "-",
        "max |kt(yus - y0)| / static load",
    ),
    ind("max_abs_u", "N", "max |u|"),
    ind("max_abs_ys_ddot", "m/s^2", "max |ys_ddot|"),
    ind("aw_rms", "m/s^2", "ISO 2631-1 Wk-weighted rms(a_w)"),
    ind(
        "vdv",
        "m/s^1.75",
        "vibration dose value (Ts sum a_w^4)^(1/4)",
    ),
    ind("mtvv", "m/s^2", "max 1 s running rms of a_w"),
    ind("crest_factor", "-", "max |a_w| / aw_rms"),
    // the half car's own (docs/model.md §14)
    ind("pitch_rci", "rad/s^2", "pitch comfort, rms(theta_ddot)"),
    ind("rhi_front", "N", "road holding, rms(ktf(zf - yf))"),
    ind("rhi_rear", "N", "road holding, rms(ktr(zr - yr))"),
    ind("cei_front", "N", "control effort, rms(uf)"),
    ind("cei_rear", "N", "control effort, rms(ur)"),
    ind("ci_front", "N/s", "chattering, rms(uf_dot)"),
    ind("ci_rear", "N/s", "chattering, rms(ur_dot)"),
    ind("max_suspension_travel_front", "m", "max |zbf - zf|"),
    ind("max_suspension_travel_rear", "m", "max |zbr - zr|"),
];

/// The indicator `key`, if it is one.
pub fn indicator(key: &str) -> Option<&'static Indicator> {
    INDICATORS.iter().find(|i| i.key == key)
}

/// The unit of indicator `key`, if it is one.
pub fn indicator_unit(key: &str) -> Option<&'static str> {
    indicator(key).map(|i| i.unit)
}

/// The indicators called `names` (a car's names, e.g. [`ridelab_sim::Indicators::NAMES`]),
/// in that order; a name that is not in [`INDICATORS`] is left out (the tests check that
/// every car's names are).
pub fn indicators<'a>(names: &'a [&str]) -> impl Iterator<Item = &'static Indicator> + 'a {
    names.iter().filter_map(|n| indicator(n))
}

/// The units of the quarter car's `lqr_gain` (`K` of `c = −K·m`), element by element.
pub const LQR_GAIN: [&str; 4] = ["N/m", "N*s/m", "N/m", "N*s/m"];

/// The units of the half car's LQR gain `K` (2 × 8, `c = −K·x`), column by column, for
/// each row (front, rear), as `indicators.json` and `compromise.json` write them.
pub const HALF_CAR_LQR_GAIN: &str =
    "N/m, N·s/m, N/rad, N·s/rad, N/m, N·s/m, N/m, N·s/m (per row: front, rear)";

/// A unit as written in files: ASCII, `^` for powers (decimal exponents), `*` for
/// products, `-` for dimensionless numbers and counts (`m^½/s^1.5` → `m^0.5/s^1.5`,
/// `N·s/m` → `N*s/m`, `m/s²` → `m/s^2`).
pub fn file_unit(unit: &str) -> String {
    let mut s = String::with_capacity(unit.len() + 4);
    for c in unit.chars() {
        match c {
            '½' => s.push_str("0.5"),
            '²' => s.push_str("^2"),
            '³' => s.push_str("^3"),
            '·' => s.push('*'),
            '–' => s.push('-'),
            c => s.push(c),
        }
    }
    s
}

/// The unit of one key of a `units` object: one unit, or one per element of an array.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum Unit {
    /// The unit of a number (or of every element of an array).
    One(String),
    /// The unit of each element of an array, in order.
    Each(Vec<String>),
}

impl From<&str> for Unit {
    fn from(u: &str) -> Self {
        Self::One(u.to_string())
    }
}

impl From<String> for Unit {
    fn from(u: String) -> Self {
        Self::One(u)
    }
}

/// A `units` object: key (a dotted path for nested keys, `indicators.rci`) → unit, in
/// the order the keys were first given; giving a key again replaces its unit in place.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Units(Vec<(String, Unit)>);

impl Units {
    /// No units.
    pub fn new() -> Self {
        Self::default()
    }

    /// Set the unit of `key`.
    pub fn insert(&mut self, key: impl Into<String>, unit: impl Into<Unit>) {
        let (key, unit) = (key.into(), unit.into());
        match self.0.iter_mut().find(|(k, _)| *k == key) {
            Some(entry) => entry.1 = unit,
            None => self.0.push((key, unit)),
        }
    }

    /// Set the units of several keys, in order.
    pub fn extend<K: Into<String>, U: Into<Unit>>(
        &mut self,
        units: impl IntoIterator<Item = (K, U)>,
    ) {
        for (k, u) in units {
            self.insert(k, u);
        }
    }

    /// The unit of `key`.
    pub fn get(&self, key: &str) -> Option<&Unit> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, u)| u)
    }

    /// The keys and their units, in order.
    pub fn entries(&self) -> &[(String, Unit)] {
        &self.0
    }

    /// `prefix + name` of each indicator of `names` ([`indicators`]) with its unit.
    pub fn indicators(&mut self, prefix: &str, names: &[&str]) {
        self.extend(indicators(names).map(|i| (format!("{prefix}{}", i.key), i.unit)));
    }

    /// The units of the gains of `spec` (`gains.KEY`).
    pub fn gains(&mut self, spec: &ControllerSpec) {
        self.extend(
            spec.parameters()
                .into_iter()
                .map(|(k, _, u)| (format!("gains.{k}"), file_unit(u))),
        );
    }

    /// The units of the keys of [`crate::output::StabilityDocument`] for `spec`
    /// (`stability.KEY`; none for kinds without stability conditions).
    pub fn stability(&mut self, spec: &ControllerSpec) {
        let margins = spec.kind().stability_units();
        if margins.is_empty() {
            return;
        }
        self.extend([
            ("stability.disturbance_bound", "N"),
            ("stability.delta", "m/s^2"),
            ("stability.satisfied", "-"),
        ]);
        self.extend(margins.iter().copied());
    }
}

impl Serialize for Units {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, u)| (k, u)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::half_car::HalfCarIndicators;
    use ridelab_sim::Indicators;

    #[test]
    fn every_indicator_of_both_cars_has_one_unit() {
        for names in [&Indicators::NAMES[..], &HalfCarIndicators::NAMES[..]] {
            for n in names {
                assert!(indicator(n).is_some(), "{n} has no unit");
            }
        }
        let mut keys: Vec<&str> = INDICATORS.iter().map(|i| i.key).collect();
        let n = keys.len();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), n, "a key twice");
        // the quarter car's come first, in its order
        let quarter: Vec<&str> = INDICATORS[..Indicators::NAMES.len()]
            .iter()
            .map(|i| i.key)
            .collect();
        assert_eq!(quarter, Indicators::NAMES);
    }

    #[test]
    fn the_table_has_every_half_car_indicator() {
        let listed: Vec<&str> = indicators(&HalfCarIndicators::NAMES)
            .map(|i| i.key)
            .collect();
        assert_eq!(listed, HalfCarIndicators::NAMES);
    }

    #[test]
    fn units_keep_the_first_position_of_a_key() {
        let mut u = Units::new();
        u.insert("a", "m");
        u.insert("b", "s");
        u.insert("a", "N");
        u.insert("k", Unit::Each(vec!["N/m".into(), "N*s/m".into()]));
        assert_eq!(
            serde_json::to_string(&u).unwrap(),
            r#"{"a":"N","b":"s","k":["N/m","N*s/m"]}"#
        );
        assert_eq!(u.get("b"), Some(&Unit::from("s")));
    }

    #[test]
    fn file_units_are_ascii() {
        assert_eq!(file_unit("m^½/s^1.5"), "m^0.5/s^1.5");
        assert_eq!(file_unit("N·s/m"), "N*s/m");
        assert_eq!(file_unit("m/s²"), "m/s^2");
        for i in INDICATORS {
            assert!(i.unit.is_ascii(), "{}", i.key);
        }
    }
}
