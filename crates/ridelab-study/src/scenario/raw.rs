//! The scenario file as written: a serde mirror of its tables, every key optional,
//! unknown keys refused (`deny_unknown_fields`).
//!
//! Nothing here checks a range or a default; [`super::validate`] does, once. What this
//! layer does check is the *type* of every value, with the unit it is read in, so that a
//! wrong type is reported as `expected a number (kg), found a string` with the path of the
//! key (through `serde_path_to_error`).
//!
//! The text is parsed by `toml` into a tree first, `--set` overrides are applied to that
//! tree ([`apply_override`]), and the tree is then deserialized by [`De`], a deserializer
//! over `toml::Value` whose error type ([`RawError`]) keeps the kind of the failure
//! (unknown key, wrong type, message) instead of a formatted sentence.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

use serde::de::value::{MapDeserializer, SeqDeserializer};
use serde::de::{self, DeserializeSeed, Deserializer, IntoDeserializer, Unexpected, Visitor};
use serde::Deserialize;
use toml::Value;

use super::InputError;

// ---------------------------------------------------------------------------------------
// Units: the unit a number is read in is part of its type, so that the type error, the
// range check and the printed scenario all quote the same unit.

/// A unit of measurement, as quoted in messages and in the printed scenario.
pub trait Unit {
    /// E.g. `kg`, `N·s/m`.
    const NAME: &'static str;
}

macro_rules! units {
    ($($(#[$doc:meta])* $t:ident = $s:literal;)*) => {
        $( $(#[$doc])* #[derive(Clone, Copy, Debug, PartialEq)] pub struct $t;
           impl Unit for $t { const NAME: &'static str = $s; } )*
    };
}

units! {
    /// Kilogram.
    Kg = "kg";
    /// Stiffness.
    NPerM = "N/m";
    /// Damping.
    NsPerM = "N·s/m";
    /// Metre.
    Metre = "m";
    /// Second.
    Second = "s";
    /// Hertz.
    Hertz = "Hz";
    /// Newton.
    Newton = "N";
    /// Force rate.
    NPerS = "N/s";
    /// Inverse second (the sliding slope α).
    PerSecond = "1/s";
    /// Speed.
    MPerS = "m/s";
    /// Acceleration (the SMC gain k).
    MPerS2 = "m/s²";
    /// The super-twisting gain k1.
    K1Unit = "m^½/s^1.5";
    /// The super-twisting gain k2.
    K2Unit = "m/s³";
    /// Spatial frequency.
    CyclePerM = "cycle/m";
    /// The four measured states `ys, ẏs, yus, ẏus`.
    StateUnits = "m, m/s, m, m/s";
    /// A ratio (dimensionless).
    Ratio = "-";
    /// The intensity of a white road rate, `E[ẏ0(t)ẏ0(s)] = W·δ(t − s)`.
    RoadIntensity = "m²/s";
    /// LQR weight of the sprung acceleration.
    PerAcc2 = "1/(m/s²)²";
    /// LQR weight of a displacement.
    PerM2 = "1/m²";
    /// LQR weight of a velocity.
    PerVel2 = "1/(m/s)²";
    /// LQR weight of the command.
    PerN2 = "1/N²";
    /// Moment of inertia.
    KgM2 = "kg·m²";
    /// LQR weight of the pitch acceleration.
    PerPitchAcc2 = "1/(rad/s²)²";
    /// An indicator's own unit (see `indicators.json`).
    IndicatorUnit = "the indicator's unit";
}

// ---------------------------------------------------------------------------------------
// Leaf types.

/// A number (a TOML integer or float) in unit `U`; NaN and ±inf pass here and are judged
/// by the validation.
pub struct Num<U>(pub f64, PhantomData<fn() -> U>);

impl<U> Clone for Num<U> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<U> Copy for Num<U> {}
impl<U> fmt::Debug for Num<U> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<'de, U: Unit> Deserialize<'de> for Num<U> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<U>(PhantomData<U>);
        impl<U: Unit> Visitor<'_> for V<U> {
            type Value = f64;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a number ({})", U::NAME)
            }
            fn visit_f64<E>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_i64<E>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
        }
        d.deserialize_any(V::<U>(PhantomData))
            .map(|x| Num(x, PhantomData))
    }
}

/// A TOML integer `>= MIN`.
#[derive(Clone, Copy, Debug)]
pub struct Int<const MIN: i64>(pub i64);

impl<'de, const MIN: i64> Deserialize<'de> for Int<MIN> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const MIN: i64>;
        impl<const MIN: i64> Visitor<'_> for V<MIN> {
            type Value = i64;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an integer >= {MIN}")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<i64, E> {
                if v < MIN {
                    return Err(E::invalid_value(Unexpected::Signed(v), &self));
                }
                Ok(v)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<i64, E> {
                i64::try_from(v)
                    .map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &self))
                    .and_then(|v| self.visit_i64(v))
            }
        }
        d.deserialize_any(V::<MIN>).map(Int)
    }
}

/// `true` or `false`.
#[derive(Clone, Copy, Debug)]
pub struct Flag(pub bool);

impl<'de> Deserialize<'de> for Flag {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = bool;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("true or false")
            }
            fn visit_bool<E>(self, v: bool) -> Result<bool, E> {
                Ok(v)
            }
        }
        d.deserialize_any(V).map(Flag)
    }
}

/// A string described by `what` (e.g. a path).
#[derive(Clone, Debug)]
pub struct Text(pub String);

impl<'de> Deserialize<'de> for Text {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = String;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a string")
            }
            fn visit_str<E>(self, v: &str) -> Result<String, E> {
                Ok(v.to_string())
            }
            fn visit_string<E>(self, v: String) -> Result<String, E> {
                Ok(v)
            }
        }
        d.deserialize_any(V).map(Text)
    }
}

/// A closed set of names (a `kind`, a switching function, …).
pub trait Names {
    /// The accepted names, in the order they are listed in messages.
    fn names() -> &'static [&'static str];
}

/// `"a" | "b" | "c"`: the names of `N` as a message lists them.
pub fn choices<N: Names>() -> String {
    N::names()
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// One of the names of `N` (the matched name, as `&'static str`).
pub struct Choice<N>(pub &'static str, PhantomData<fn() -> N>);

impl<N> Clone for Choice<N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<N> Copy for Choice<N> {}
impl<N> fmt::Debug for Choice<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<'de, N: Names> Deserialize<'de> for Choice<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<N>(PhantomData<N>);
        impl<N: Names> Visitor<'_> for V<N> {
            type Value = &'static str;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(&choices::<N>())
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<&'static str, E> {
                N::names()
                    .iter()
                    .find(|n| **n == v)
                    .copied()
                    .ok_or_else(|| E::invalid_value(Unexpected::Str(v), &self))
            }
        }
        d.deserialize_any(V::<N>(PhantomData))
            .map(|s| Choice(s, PhantomData))
    }
}

/// `[x1, …, xN]`, `N` numbers in unit `U`.
pub struct Nums<U, const N: usize>(pub [f64; N], PhantomData<fn() -> U>);

impl<U, const N: usize> Clone for Nums<U, N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<U, const N: usize> Copy for Nums<U, N> {}
impl<U, const N: usize> fmt::Debug for Nums<U, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<'de, U: Unit, const N: usize> Deserialize<'de> for Nums<U, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumsVisitor::<N>(U::NAME))
            .map(|a| Nums(a, PhantomData))
    }
}

/// `[x1, …, xN]` in the unit named by the field.
struct NumsVisitor<const N: usize>(&'static str);

impl<'de, const N: usize> Visitor<'de> for NumsVisitor<N> {
    type Value = [f64; N];
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if N == 2 {
            write!(f, "[lower, upper], two numbers ({})", self.0)
        } else {
            write!(f, "an array of {N} numbers ({})", self.0)
        }
    }
    fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut out = [0.0; N];
        let mut n = 0;
        while let Some(x) = seq.next_element::<AnyNumber>()? {
            if n < N {
                out[n] = x.0;
            }
            n += 1;
        }
        if n != N {
            return Err(de::Error::invalid_length(n, &self));
        }
        Ok(out)
    }
}

/// `[lower, upper]` in a unit known only at run time (a tuned parameter's): the seed of
/// [`read_seed_at`].
pub struct Pair(pub &'static str);

impl<'de> DeserializeSeed<'de> for Pair {
    type Value = [f64; 2];
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[f64; 2], D::Error> {
        d.deserialize_any(NumsVisitor::<2>(self.0))
    }
}

/// A table whose keys are read later, one by one ([`read_seed_at`]).
#[derive(Debug, Default)]
pub struct Table(pub toml::Table);

impl<'de> Deserialize<'de> for Table {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = toml::Table;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<toml::Table, A::Error> {
                let mut t = toml::Table::new();
                while let Some((k, v)) = map.next_entry::<String, Value>()? {
                    t.insert(k, v);
                }
                Ok(t)
            }
        }
        d.deserialize_any(V).map(Table)
    }
}

/// An element of a [`Nums`] array.
struct AnyNumber(f64);

impl<'de> Deserialize<'de> for AnyNumber {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = f64;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_i64<E>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
        }
        d.deserialize_any(V).map(AnyNumber)
    }
}

/// An array of numbers of any length (each in the unit of its place, known only once a
/// sibling key is read: `[sensors] noise` after `signals`).
#[derive(Clone, Debug)]
pub struct NumList(pub Vec<f64>);

impl<'de> Deserialize<'de> for NumList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec<f64>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an array of numbers")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
                let mut out = Vec::new();
                while let Some(AnyNumber(x)) = seq.next_element::<AnyNumber>()? {
                    out.push(x);
                }
                Ok(out)
            }
        }
        d.deserialize_any(V).map(NumList)
    }
}

/// An array of strings.
#[derive(Clone, Debug)]
pub struct TextList(pub Vec<String>);

impl<'de> Deserialize<'de> for TextList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec<String>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an array of strings")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<String>, A::Error> {
                let mut out = Vec::new();
                while let Some(Text(s)) = seq.next_element::<Text>()? {
                    out.push(s);
                }
                Ok(out)
            }
        }
        d.deserialize_any(V).map(TextList)
    }
}

/// `[tuning] objectives`: a preset's name or an array of indicator names.
#[derive(Clone, Debug)]
pub enum Objectives {
    /// `"paper"` or `"comfort"`.
    Preset(String),
    /// The indicators.
    List(Vec<String>),
}

impl<'de> Deserialize<'de> for Objectives {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Objectives;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"paper\", \"comfort\" or an array of indicator names")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Objectives, E> {
                Ok(Objectives::Preset(v.to_string()))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<Objectives, A::Error> {
                TextList::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(|l| Objectives::List(l.0))
            }
        }
        d.deserialize_any(V)
    }
}

// ---------------------------------------------------------------------------------------
// Name sets.

macro_rules! names {
    ($($(#[$doc:meta])* $t:ident = [$($n:literal),*];)*) => {
        $( $(#[$doc])* #[derive(Clone, Copy, Debug)] pub struct $t;
           impl Names for $t { fn names() -> &'static [&'static str] { &[$($n),*] } } )*
    };
}

names! {
    /// `[vehicle] model`.
    VehicleModels = ["quarter_car", "half_car"];
    /// `[road] kind`.
    RoadKinds = ["flat", "bump", "sine", "step", "csv", "table", "iso8608"];
    /// `[road] class`.
    IsoClasses = ["A", "B", "C", "D", "E", "F", "G", "H"];
    /// `[disturbance] kind`.
    DisturbanceKinds = ["sine", "none"];
    /// `[controller] switching`.
    SwitchingNames = ["sign", "sat", "sigmoid"];
    /// `[controller] reference` of `smc` and `hosmc`.
    ReferenceNames = ["zero", "skyhook"];
    /// `[actuator] kind`.
    ActuatorKinds = ["ideal", "first_order", "semi_active"];
    /// `[sensors] velocity`.
    VelocityNames = ["measured", "difference"];
    /// `[estimator] kind`.
    EstimatorKinds = ["none", "kalman"];
    /// `[tuning] algorithm`.
    Algorithms = ["nsga2", "nsga3", "gamultiobj"];
}

/// `[controller] kind`: the names of [`super::ControllerKind::ALL`].
#[derive(Clone, Copy, Debug)]
pub struct ControllerKinds;

impl Names for ControllerKinds {
    fn names() -> &'static [&'static str] {
        static NAMES: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
        NAMES.get_or_init(super::ControllerKind::names)
    }
}

// ---------------------------------------------------------------------------------------
// The tables.

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawScenario {
    pub vehicle: Option<RawVehicle>,
    pub road: Option<RawRoad>,
    pub disturbance: Option<RawDisturbance>,
    pub controller: Option<RawController>,
    pub actuator: Option<RawActuator>,
    pub sensors: Option<RawSensors>,
    pub estimator: Option<RawEstimator>,
    pub simulation: Option<RawSimulation>,
    pub tuning: Option<RawTuning>,
    pub uncertainty: Option<RawUncertainty>,
    pub frequency: Option<RawFrequency>,
    pub compare: Option<RawCompare>,
}

/// `[compare]` (read into cases by `super::cases`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawCompare {
    pub controllers: Option<TextList>,
    pub cases: Option<BTreeMap<String, RawCase>>,
}

/// `[compare.cases.NAME]`: the tables it replaces, each read with the case's scenario.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawCase {
    pub controller: Option<Table>,
    pub actuator: Option<Table>,
    pub sensors: Option<Table>,
    pub estimator: Option<Table>,
}

/// `[vehicle]` and `[controller.nominal]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawVehicle {
    pub model: Option<Choice<VehicleModels>>,
    pub sprung_mass: Option<Num<Kg>>,
    pub unsprung_mass: Option<Num<Kg>>,
    pub suspension_stiffness: Option<Num<NPerM>>,
    pub suspension_damping: Option<Num<NsPerM>>,
    pub tire_stiffness: Option<Num<NPerM>>,
    pub tire_damping: Option<Num<NsPerM>>,
    // the half car's (docs/model.md §14)
    pub pitch_inertia: Option<Num<KgM2>>,
    pub front_distance: Option<Num<Metre>>,
    pub rear_distance: Option<Num<Metre>>,
    pub front_suspension_stiffness: Option<Num<NPerM>>,
    pub rear_suspension_stiffness: Option<Num<NPerM>>,
    pub front_suspension_damping: Option<Num<NsPerM>>,
    pub rear_suspension_damping: Option<Num<NsPerM>>,
    pub front_unsprung_mass: Option<Num<Kg>>,
    pub rear_unsprung_mass: Option<Num<Kg>>,
    pub front_tire_stiffness: Option<Num<NPerM>>,
    pub rear_tire_stiffness: Option<Num<NPerM>>,
    pub front_tire_damping: Option<Num<NsPerM>>,
    pub rear_tire_damping: Option<Num<NsPerM>>,
}

impl RawVehicle {
    /// The quarter car's keys given (`sprung_mass` is both cars').
    pub fn quarter_keys(&self) -> Vec<&'static str> {
        given(&[
            ("unsprung_mass", self.unsprung_mass.is_some()),
            ("suspension_stiffness", self.suspension_stiffness.is_some()),
            ("suspension_damping", self.suspension_damping.is_some()),
            ("tire_stiffness", self.tire_stiffness.is_some()),
            ("tire_damping", self.tire_damping.is_some()),
        ])
    }

    /// The half car's own keys given.
    pub fn half_keys(&self) -> Vec<&'static str> {
        given(&[
            ("pitch_inertia", self.pitch_inertia.is_some()),
            ("front_distance", self.front_distance.is_some()),
            ("rear_distance", self.rear_distance.is_some()),
            (
                "front_suspension_stiffness",
                self.front_suspension_stiffness.is_some(),
            ),
            (
                "rear_suspension_stiffness",
                self.rear_suspension_stiffness.is_some(),
            ),
            (
                "front_suspension_damping",
                self.front_suspension_damping.is_some(),
            ),
            (
                "rear_suspension_damping",
                self.rear_suspension_damping.is_some(),
            ),
            ("front_unsprung_mass", self.front_unsprung_mass.is_some()),
            ("rear_unsprung_mass", self.rear_unsprung_mass.is_some()),
            ("front_tire_stiffness", self.front_tire_stiffness.is_some()),
            ("rear_tire_stiffness", self.rear_tire_stiffness.is_some()),
            ("front_tire_damping", self.front_tire_damping.is_some()),
            ("rear_tire_damping", self.rear_tire_damping.is_some()),
        ])
    }
}

/// `[road]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawRoad {
    pub kind: Option<Choice<RoadKinds>>,
    pub height: Option<Num<Metre>>,
    pub start: Option<Num<Second>>,
    pub length: Option<Num<Second>>,
    pub amplitude: Option<Num<Metre>>,
    pub frequency: Option<Num<Hertz>>,
    pub path: Option<Text>,
    pub time_s: Option<NumList>,
    pub height_m: Option<NumList>,
    pub class: Option<Choice<IsoClasses>>,
    pub speed: Option<Num<MPerS>>,
    pub seed: Option<Int<0>>,
    pub harmonics: Option<Int<1>>,
    pub min_spatial_frequency: Option<Num<CyclePerM>>,
    pub max_spatial_frequency: Option<Num<CyclePerM>>,
}

impl RawRoad {
    /// The keys given, besides `kind`.
    pub fn given(&self) -> Vec<&'static str> {
        given(&[
            ("height", self.height.is_some()),
            ("start", self.start.is_some()),
            ("length", self.length.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("frequency", self.frequency.is_some()),
            ("path", self.path.is_some()),
            ("time_s", self.time_s.is_some()),
            ("height_m", self.height_m.is_some()),
            ("class", self.class.is_some()),
            ("speed", self.speed.is_some()),
            ("seed", self.seed.is_some()),
            ("harmonics", self.harmonics.is_some()),
            (
                "min_spatial_frequency",
                self.min_spatial_frequency.is_some(),
            ),
            (
                "max_spatial_frequency",
                self.max_spatial_frequency.is_some(),
            ),
        ])
    }
}

/// `[disturbance]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawDisturbance {
    pub kind: Option<Choice<DisturbanceKinds>>,
    pub amplitude: Option<Num<Newton>>,
    pub frequency: Option<Num<Hertz>>,
}

impl RawDisturbance {
    /// The keys given, besides `kind`.
    pub fn given(&self) -> Vec<&'static str> {
        given(&[
            ("amplitude", self.amplitude.is_some()),
            ("frequency", self.frequency.is_some()),
        ])
    }
}

/// `[controller]`, with its sub-table `[controller.nominal]`: the keys every kind
/// shares, and the kind's own (read by its module, [`super::controller::Kind::Raw`]).
#[derive(Debug, Default)]
pub struct RawController {
    pub kind: Option<Choice<ControllerKinds>>,
    /// The half car's LQR weight on the pitch acceleration (docs/model.md §14).
    pub q_pitch_acceleration: Option<Num<PerPitchAcc2>>,
    pub nominal: Option<RawVehicle>,
    /// The other keys, for the kind to read.
    pub keys: toml::Table,
}

impl<'de> Deserialize<'de> for RawController {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(expecting = "a table")]
        struct Shared {
            #[serde(default)]
            kind: Option<Choice<ControllerKinds>>,
            #[serde(default)]
            q_pitch_acceleration: Option<Num<PerPitchAcc2>>,
            #[serde(default)]
            nominal: Option<RawVehicle>,
            #[serde(flatten)]
            keys: toml::Table,
        }
        let s = Shared::deserialize(d)?;
        Ok(Self {
            kind: s.kind,
            q_pitch_acceleration: s.q_pitch_acceleration,
            nominal: s.nominal,
            keys: s.keys,
        })
    }
}

impl RawController {
    /// The keys given, besides `kind`.
    pub fn given(&self) -> Vec<&str> {
        let mut out: Vec<&str> = self.keys.keys().map(String::as_str).collect();
        if self.q_pitch_acceleration.is_some() {
            out.push("q_pitch_acceleration");
        }
        if self.nominal.is_some() {
            out.push("nominal");
        }
        out
    }
}

/// The keys of the `#[derive(Deserialize)]` table `T` (the names serde gives
/// `deserialize_struct`).
pub fn keys_of<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    struct Fields<'a>(&'a mut &'static [&'static str]);
    impl<'de> Deserializer<'de> for Fields<'_> {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(de::Error::custom("fields read"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Fields(&mut fields));
    fields
}

/// Read the table `value` at `path` (its table names, e.g. `["controller"]`) of `file`
/// as `T`, with the messages of [`read`].
pub fn read_at<T: serde::de::DeserializeOwned>(
    value: Value,
    file: &str,
    path: &[&str],
) -> Result<T, InputError> {
    read_seed_at(PhantomData::<T>, value, file, path)
}

/// [`read_at`] with a seed (a reader that carries run-time data, e.g. [`Pair`]'s unit).
pub fn read_seed_at<'de, S: DeserializeSeed<'de>>(
    seed: S,
    value: Value,
    file: &str,
    path: &[&str],
) -> Result<S::Value, InputError> {
    let mut track = serde_path_to_error::Track::new();
    seed.deserialize(serde_path_to_error::Deserializer::new(
        De(value),
        &mut track,
    ))
    .map_err(|e| {
        let segments: Vec<String> = path
            .iter()
            .map(|s| s.to_string())
            .chain(track.path().iter().map(segment))
            .collect();
        describe(file, &segments, &e)
    })
}

/// `[actuator]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawActuator {
    pub kind: Option<Choice<ActuatorKinds>>,
    pub time_constant: Option<Num<Second>>,
    pub damping_min: Option<Num<NsPerM>>,
    pub damping_max: Option<Num<NsPerM>>,
    pub force_limit: Option<Num<Newton>>,
    pub rate_limit: Option<Num<NPerS>>,
    pub delay_samples: Option<Int<0>>,
}

/// `[estimator]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawEstimator {
    pub kind: Option<Choice<EstimatorKinds>>,
    pub road_intensity: Option<Num<RoadIntensity>>,
    pub noise: Option<NumList>,
}

/// `[sensors]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawSensors {
    pub signals: Option<TextList>,
    pub noise: Option<NumList>,
    pub quantization: Option<NumList>,
    pub velocity: Option<Choice<VelocityNames>>,
    pub seed: Option<Int<0>>,
}

/// `[simulation]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawSimulation {
    pub duration: Option<Num<Second>>,
    pub sample_time: Option<Num<Second>>,
}

/// `[tuning]`, with `[tuning.bounds]` and `[tuning.constraints]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawTuning {
    pub population: Option<Int<4>>,
    pub generations: Option<Int<1>>,
    pub seed: Option<Int<0>>,
    pub stability_constraint: Option<Flag>,
    pub disturbance_bound: Option<Num<Newton>>,
    pub algorithm: Option<Choice<Algorithms>>,
    pub objectives: Option<Objectives>,
    /// `[tuning.bounds]`: bounds of tuned parameters and per-kind tables, read key by key
    /// against the tunable kinds (`validate::tuning`).
    pub bounds: Option<Table>,
    pub constraints: Option<BTreeMap<String, Num<IndicatorUnit>>>,
}

/// `[uncertainty]` and its sub-tables.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawUncertainty {
    pub samples: Option<Int<1>>,
    pub seed: Option<Int<0>>,
    pub vehicle: Option<RawUncertainVehicle>,
    pub actuator: Option<RawUncertainActuator>,
    pub disturbance: Option<RawUncertainDisturbance>,
}

/// `[uncertainty.vehicle]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawUncertainVehicle {
    pub sprung_mass: Option<RawDistribution<Kg>>,
    pub unsprung_mass: Option<RawDistribution<Kg>>,
    pub suspension_stiffness: Option<RawDistribution<NPerM>>,
    pub suspension_damping: Option<RawDistribution<NsPerM>>,
    pub tire_stiffness: Option<RawDistribution<NPerM>>,
    pub tire_damping: Option<RawDistribution<NsPerM>>,
    // the half car's (docs/model.md §14)
    pub pitch_inertia: Option<RawDistribution<KgM2>>,
    pub front_distance: Option<RawDistribution<Metre>>,
    pub rear_distance: Option<RawDistribution<Metre>>,
    pub front_suspension_stiffness: Option<RawDistribution<NPerM>>,
    pub rear_suspension_stiffness: Option<RawDistribution<NPerM>>,
    pub front_suspension_damping: Option<RawDistribution<NsPerM>>,
    pub rear_suspension_damping: Option<RawDistribution<NsPerM>>,
    pub front_unsprung_mass: Option<RawDistribution<Kg>>,
    pub rear_unsprung_mass: Option<RawDistribution<Kg>>,
    pub front_tire_stiffness: Option<RawDistribution<NPerM>>,
    pub rear_tire_stiffness: Option<RawDistribution<NPerM>>,
    pub front_tire_damping: Option<RawDistribution<NsPerM>>,
    pub rear_tire_damping: Option<RawDistribution<NsPerM>>,
}

/// `[uncertainty.actuator]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawUncertainActuator {
    pub time_constant: Option<RawDistribution<Second>>,
}

/// `[uncertainty.disturbance]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawUncertainDisturbance {
    pub amplitude: Option<RawDistribution<Newton>>,
    pub frequency: Option<RawDistribution<Hertz>>,
}

/// `{ uniform = [low, high] }` or `{ normal = [mean, std] }`.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    bound = "",
    expecting = "{ uniform = [low, high] } or { normal = [mean, std] }"
)]
pub struct RawDistribution<U: Unit> {
    #[serde(default)]
    pub uniform: Option<Nums<U, 2>>,
    #[serde(default)]
    pub normal: Option<Nums<U, 2>>,
}

/// `[frequency]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default, expecting = "a table")]
pub struct RawFrequency {
    pub amplitude: Option<Num<Metre>>,
    pub min: Option<Num<Hertz>>,
    pub max: Option<Num<Hertz>>,
    pub points: Option<Int<2>>,
    pub keep_disturbance: Option<Flag>,
}

fn given(keys: &[(&'static str, bool)]) -> Vec<&'static str> {
    keys.iter().filter(|(_, p)| *p).map(|(k, _)| *k).collect()
}

// ---------------------------------------------------------------------------------------
// The deserializer and its errors.

/// Why a value could not be read, before any formatting.
#[derive(Debug)]
pub enum RawError {
    /// A key the table does not have.
    UnknownKey {
        /// The key.
        key: String,
        /// The keys the table has.
        expected: &'static [&'static str],
    },
    /// A value of the wrong TOML type.
    WrongType {
        /// `a string`, `an integer`, …
        found: &'static str,
        /// What the key takes, with its unit.
        expected: String,
    },
    /// A value of the right type outside what the type allows.
    WrongValue {
        /// The value as written.
        found: String,
        /// What the key takes.
        expected: String,
    },
    /// Anything else.
    Message(String),
}

impl fmt::Display for RawError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownKey { key, expected } => {
                write!(
                    f,
                    "unknown key `{key}`; expected one of: {}",
                    expected.join(", ")
                )
            }
            Self::WrongType { found, expected } => write!(f, "expected {expected}, found {found}"),
            Self::WrongValue { found, expected } => write!(f, "expected {expected}, found {found}"),
            Self::Message(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for RawError {}

fn type_name(u: &Unexpected<'_>) -> &'static str {
    match u {
        Unexpected::Bool(_) => "a boolean",
        Unexpected::Signed(_) | Unexpected::Unsigned(_) => "an integer",
        Unexpected::Float(_) => "a float",
        Unexpected::Str(_) | Unexpected::Char(_) => "a string",
        Unexpected::Seq => "an array",
        Unexpected::Map => "a table",
        Unexpected::Other("a datetime") => "a datetime",
        _ => "another type",
    }
}

fn value_text(u: &Unexpected<'_>) -> String {
    match u {
        Unexpected::Signed(i) => i.to_string(),
        Unexpected::Unsigned(i) => i.to_string(),
        Unexpected::Float(x) => x.to_string(),
        Unexpected::Str(s) => format!("\"{s}\""),
        other => type_name(other).to_string(),
    }
}

impl de::Error for RawError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self::Message(msg.to_string())
    }
    fn invalid_type(unexp: Unexpected<'_>, exp: &dyn de::Expected) -> Self {
        // serde's maps (`[tuning.constraints]`, `[compare.cases]`) are TOML's tables
        let expected = match exp.to_string() {
            e if e == "a map" => "a table".to_string(),
            e => e,
        };
        Self::WrongType {
            found: type_name(&unexp),
            expected,
        }
    }
    fn invalid_value(unexp: Unexpected<'_>, exp: &dyn de::Expected) -> Self {
        Self::WrongValue {
            found: value_text(&unexp),
            expected: exp.to_string(),
        }
    }
    fn invalid_length(len: usize, exp: &dyn de::Expected) -> Self {
        Self::WrongValue {
            found: format!("an array of {len}"),
            expected: exp.to_string(),
        }
    }
    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        Self::UnknownKey {
            key: field.to_string(),
            expected,
        }
    }
}

/// A deserializer over a parsed TOML value, with [`RawError`]s.
pub struct De(pub Value);

impl<'de> Deserializer<'de> for De {
    type Error = RawError;

    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RawError> {
        match self.0 {
            Value::Boolean(b) => v.visit_bool(b),
            Value::Integer(i) => v.visit_i64(i),
            Value::Float(x) => v.visit_f64(x),
            Value::String(s) => v.visit_string(s),
            Value::Datetime(_) => Err(de::Error::invalid_type(Unexpected::Other("a datetime"), &v)),
            Value::Array(a) => {
                let mut seq = SeqDeserializer::new(a.into_iter().map(De));
                let out = v.visit_seq(&mut seq)?;
                seq.end()?;
                Ok(out)
            }
            Value::Table(t) => {
                let mut map = MapDeserializer::new(t.into_iter().map(|(k, x)| (k, De(x))));
                let out = v.visit_map(&mut map)?;
                map.end()?;
                Ok(out)
            }
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RawError> {
        v.visit_some(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct newtype_struct seq tuple tuple_struct map struct enum identifier
        ignored_any
    }
}

impl IntoDeserializer<'_, RawError> for De {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

// ---------------------------------------------------------------------------------------
// Text → tree → raw scenario.

/// Parse TOML text into a tree.
pub fn parse_toml(text: &str, file: &str) -> Result<toml::Table, InputError> {
    text.parse::<toml::Table>()
        .map_err(|e| InputError(format!("{file}: invalid TOML: {e}")))
}

/// Deserialize the tree; a failure names the file, the table and the key.
pub fn read(root: toml::Table, file: &str) -> Result<RawScenario, InputError> {
    serde_path_to_error::deserialize(De(Value::Table(root))).map_err(|e| {
        let segments: Vec<String> = e.path().iter().map(segment).collect();
        describe(file, &segments, e.inner())
    })
}

fn segment(s: &serde_path_to_error::Segment) -> String {
    match s {
        serde_path_to_error::Segment::Seq { index } => format!("[{index}]"),
        serde_path_to_error::Segment::Map { key } => key.clone(),
        serde_path_to_error::Segment::Enum { variant } => variant.clone(),
        serde_path_to_error::Segment::Unknown => "?".into(),
    }
}

/// The message for an error at `path` (table keys, then `[i]` for array elements).
fn describe(file: &str, path: &[String], err: &RawError) -> InputError {
    // `a.b[1]`: array indices stick to their key
    let mut keys: Vec<String> = Vec::new();
    for s in path {
        match (s.starts_with('['), keys.last_mut()) {
            (true, Some(last)) => last.push_str(s),
            _ => keys.push(s.clone()),
        }
    }
    if let RawError::UnknownKey { key, expected } = err {
        // serde_path_to_error's path ends at the table (or, for some maps, at the key)
        if keys.last() == Some(key) {
            keys.pop();
        }
        if keys.is_empty() {
            return InputError(format!(
                "{file}: unknown top-level key `{key}`; expected the tables {}",
                expected
                    .iter()
                    .map(|t| format!("[{t}]"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        return InputError(format!("{file}: [{}]: {err}", keys.join(".")));
    }
    if let RawError::WrongType { found, expected } = err {
        if expected == "a table" {
            return InputError(format!(
                "{file}: `{}` must be a table, found {found}",
                keys.join(".")
            ));
        }
    }
    match keys.split_last() {
        None => InputError(format!("{file}: {err}")),
        Some((key, [])) => InputError(format!("{file}: `{key}`: {err}")),
        Some((key, table)) => InputError(format!("{file}: [{}] {key}: {err}", table.join("."))),
    }
}

/// Apply one `--set TABLE.KEY=VALUE` to the tree. `VALUE` is TOML (`0.8`, `[0, 2]`,
/// `"sat"`); a bare word that is not TOML is taken as a string (`kind=smc`), but a number
/// that does not fit a 64-bit float or integer is an error, not a string.
pub fn apply_override(root: &mut toml::Table, o: &str) -> Result<(), InputError> {
    let bad = |why: &str| InputError(format!("--set {o}: {why}"));
    let usage = "expected TABLE.KEY=VALUE, e.g. controller.k=0.8";
    let (path, value) = o.split_once('=').ok_or_else(|| bad(usage))?;
    let keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    if keys.len() < 2 || keys.iter().any(|k| k.is_empty()) {
        return Err(bad(usage));
    }
    let value = value.trim();
    let parsed = match format!("v = {value}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").ok_or_else(|| bad(usage))?,
        Err(_) if looks_numeric(value) => {
            return Err(bad(&format!(
                "[{}] {}: the number {value} is out of range (a float must be within ±1.8e308, an integer within ±9.2e18)",
                keys[..keys.len() - 1].join("."),
                keys[keys.len() - 1]
            )))
        }
        Err(_) => Value::String(value.to_string()),
    };
    let mut table = root;
    for k in &keys[..keys.len() - 1] {
        let entry = table
            .entry(k.to_string())
            .or_insert_with(|| Value::Table(toml::Table::new()));
        table = match entry {
            Value::Table(t) => t,
            _ => return Err(bad(&format!("`{k}` is not a table"))),
        };
    }
    table.insert(keys[keys.len() - 1].to_string(), parsed);
    Ok(())
}

/// Apply one `--unset TABLE.KEY`: remove the key from the tree (before any `--set`), so
/// that a key of one kind can go when `--set` changes the kind. A key that is not there is
/// an error: an `--unset` that removes nothing is a typo.
pub fn apply_unset(root: &mut toml::Table, o: &str) -> Result<(), InputError> {
    let bad = |why: &str| InputError(format!("--unset {o}: {why}"));
    let keys: Vec<&str> = o.trim().split('.').map(str::trim).collect();
    if keys.len() < 2 || keys.iter().any(|k| k.is_empty()) {
        return Err(bad("expected TABLE.KEY, e.g. controller.alpha"));
    }
    let (key, tables) = keys.split_last().expect("two keys or more");
    let mut table = root;
    for k in tables {
        table = match table.get_mut(*k) {
            Some(Value::Table(t)) => t,
            _ => {
                return Err(bad(&format!(
                    "the scenario has no table [{}]",
                    tables.join(".")
                )))
            }
        };
    }
    match table.remove(*key) {
        Some(_) => Ok(()),
        None => Err(bad(&format!(
            "[{}] has no key {key} to remove",
            tables.join(".")
        ))),
    }
}

/// Whether `s` reads as a decimal number (so that failing to parse it as TOML means it
/// is out of range).
fn looks_numeric(s: &str) -> bool {
    let t = s.replace('_', "");
    let t = t.trim_start_matches(['+', '-']);
    !t.is_empty()
        && t.starts_with(|c: char| c.is_ascii_digit() || c == '.')
        && t.parse::<f64>().is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        read(parse_toml(text, "f.toml").unwrap(), "f.toml")
            .unwrap_err()
            .0
    }

    #[test]
    fn type_errors_quote_the_unit_and_the_path() {
        assert_eq!(
            err("[vehicle]\nsprung_mass = \"x\"\n"),
            "f.toml: [vehicle] sprung_mass: expected a number (kg), found a string"
        );
        assert_eq!(
            err("[controller.nominal]\nsprung_mass = true\n"),
            "f.toml: [controller.nominal] sprung_mass: expected a number (kg), found a boolean"
        );
        assert_eq!(
            err("[tuning]\npopulation = 2\n"),
            "f.toml: [tuning] population: expected an integer >= 4, found 2"
        );
        assert_eq!(
            err("[tuning]\nseed = 1.5\n"),
            "f.toml: [tuning] seed: expected an integer >= 0, found a float"
        );
        assert_eq!(
            err("[controller]\nkind = \"pid\"\n"),
            "f.toml: [controller] kind: expected \"passive\" | \"smc\" | \"hosmc\" | \"skyhook\" | \"lqr\", found \"pid\""
        );
        // `[sensors] noise` has as many entries as signals: its length is checked with
        // them (scenario::tests::sensor_arrays_have_one_entry_per_signal)
        assert_eq!(
            err("[sensors]\nnoise = [1, 2, \"x\", 3]\n"),
            "f.toml: [sensors] noise[2]: expected a number, found a string"
        );
        assert_eq!(
            err("[uncertainty.vehicle]\nsprung_mass = { uniform = [1, 2], lognormal = 3 }\n"),
            "f.toml: [uncertainty.vehicle.sprung_mass]: unknown key `lognormal`; expected one of: uniform, normal"
        );
        assert_eq!(
            err("[uncertainty.vehicle]\nsprung_mass = 3\n"),
            "f.toml: [uncertainty.vehicle] sprung_mass: expected { uniform = [low, high] } or { normal = [mean, std] }, found an integer"
        );
        assert_eq!(
            err("[tuning.constraints]\nrci = \"low\"\n"),
            "f.toml: [tuning.constraints] rci: expected a number (the indicator's unit), found a string"
        );
        assert_eq!(
            err("[simulation]\nduration = 1979-05-27\n"),
            "f.toml: [simulation] duration: expected a number (s), found a datetime"
        );
        assert!(err("road = 3\n").contains("`road` must be a table, found an integer"));
        assert!(err("[controller]\nnominal = 3\n")
            .contains("`controller.nominal` must be a table, found an integer"));
    }

    #[test]
    fn unknown_keys_name_the_table_and_list_the_keys() {
        let e = err("[road]\nheigth = 1\n");
        assert!(
            e.starts_with("f.toml: [road]: unknown key `heigth`; expected one of: kind, height"),
            "{e}"
        );
        let e = err("[wheels]\n");
        assert!(
            e.starts_with(
                "f.toml: unknown top-level key `wheels`; expected the tables [vehicle], [road]"
            ),
            "{e}"
        );
    }

    #[test]
    fn overrides_out_of_range_and_bare_words() {
        let mut t = toml::Table::new();
        let e = apply_override(&mut t, "controller.k=1e400").unwrap_err().0;
        assert!(
            e.contains("[controller] k") && e.contains("out of range"),
            "{e}"
        );
        let e = apply_override(&mut t, "tuning.seed=99999999999999999999")
            .unwrap_err()
            .0;
        assert!(e.contains("out of range"), "{e}");
        apply_override(&mut t, "controller.kind=smc").unwrap();
        apply_override(&mut t, "road.path=my road.csv").unwrap();
        apply_override(&mut t, "controller.k=-1e-3").unwrap();
        assert_eq!(t["controller"]["kind"].as_str(), Some("smc"));
        assert_eq!(t["road"]["path"].as_str(), Some("my road.csv"));
        assert_eq!(t["controller"]["k"].as_float(), Some(-1e-3));
        assert!(!looks_numeric("inf") && !looks_numeric("smc") && looks_numeric("-1_000e999"));
    }
}
