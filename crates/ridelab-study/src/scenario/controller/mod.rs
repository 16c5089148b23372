//! `[controller]`: the controller kinds, one module each (docs/model.md §4, §12).
//!
//! | kind (file) | module | [`ControllerSpec`] | parameters (defaults) |
//! |---|---|---|---|
//! | `passive` | [`passive`] | [`ControllerSpec::Passive`] | — |
//! | `smc` | [`smc`] | [`ControllerSpec::Smc`] | `alpha` 10 1/s, `k` 0.55 m/s², `switching` `"sign"` (or `"sat"`, `"sigmoid"` with `boundary_layer` 0.01 m/s) |
//! | `hosmc` | [`hosmc`] | [`ControllerSpec::Hosmc`] | `alpha` 10 1/s, `k1` 1.43 m^½/s^1.5, `k2` 9.69 m/s³ |
//! | `skyhook` | [`skyhook`] | [`ControllerSpec::Skyhook`] | `c_sky` 60 N·s/m, `c_ground` 0 N·s/m |
//! | `lqr` | [`lqr`] | [`ControllerSpec::Lqr`] | `q_acceleration` 1, `q_travel` 1e4, `q_tire` 2.5e4, `q_velocity` 0, `r` 1e-2 |
//!
//! `smc`, `hosmc` and `lqr` also read the controller's model, `[controller.nominal]`
//! (docs/model.md §11). A key of another kind is an error naming the kind that would use it
//! ([`key_owners`]).
//!
//! # Adding a kind
//! A kind is one module implementing [`Kind`] — its parameters and their scenario keys
//! (`Kind::Raw`), defaults, checks, the parameters a tuning searches with their bounds and
//! stability constraints, the law it builds on a nominal model and that law's lane bank —
//! and one line in the [`kinds!`] list below, which makes the arms of [`ControllerKind`]
//! and [`ControllerSpec`] and every dispatch over them. Its law itself lives in
//! `ridelab-control` (no_std), its C ABI code in `ridelab-controller`.

use std::fmt;
use std::sync::OnceLock;

use ridelab_control::lanes::PackedLanes;
use ridelab_control::{AnyController, NominalModel, ParamError, Stability, Switching};
use ridelab_controller::params::RidelabParams;
use ridelab_design::LqrWeights;
use ridelab_model::QuarterCarParams;
use serde::de::DeserializeOwned;

use super::raw::{self, Unit};
use super::spec::ActuatorSpec;
use super::tunable::TunedParameter;
use super::InputError;
use crate::output::Margins;

pub mod hosmc;
pub mod lqr;
pub mod passive;
pub mod skyhook;
pub mod smc;

pub use hosmc::HosmcSpec;
pub use lqr::LqrSpec;
pub use passive::PassiveSpec;
pub use skyhook::SkyhookSpec;
pub use smc::SmcSpec;

/// Default boundary layer `ε` (m/s) of the `sat` and `sigmoid` switching functions.
pub const DEFAULT_BOUNDARY_LAYER: f64 = 0.01;

/// A value of a `[controller]` key, as files write it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyValue {
    /// A number and its unit.
    Num(f64, &'static str),
    /// A name (`switching = "sat"`).
    Text(&'static str),
    /// A switch (`anti_windup = true`).
    Flag(bool),
}

/// What a law is built on: the nominal model it computes with (docs/model.md §11) and,
/// for a law designed on the whole quarter car (the LQR), that car and the sample time.
#[derive(Clone, Copy, Debug)]
pub struct LawModel<'a> {
    /// The model of the law's equivalent control (a corner's share on the half car).
    pub model: NominalModel,
    /// The nominal quarter car and `Ts` (s), for a design on the whole car; `None` for
    /// a corner of a larger car.
    pub quarter_car: Option<(&'a QuarterCarParams, f64)>,
    /// The actuator's force limit `F` (N, `∞` for none, docs/model.md §8), for a law that
    /// conditions its integrator on it (`hosmc`'s `anti_windup`).
    pub force_limit: f64,
}

/// One controller kind: its parameters (`Self`), their scenario keys, checks, tuning, law
/// and lanes.
pub trait Kind:
    Copy + fmt::Debug + PartialEq + Into<ControllerSpec> + Send + Sync + 'static
{
    /// The kind.
    const KIND: ControllerKind;
    /// The name in files and on the command line.
    const NAME: &'static str;
    /// The name in messages and reports (`SMC`).
    const LABEL: &'static str;
    /// Whether the law uses a model of the car (`[controller.nominal]`).
    const USES_MODEL: bool;
    /// Whether the law has a sliding variable `σ` (the trace's `sigma` is worth a figure).
    const SLIDING: bool = false;
    /// The parameters a tuning searches, in the decision vector's order (optional ones
    /// last); empty for a kind that is not tuned.
    const TUNED: &'static [TunedParameter] = &[];
    /// The number of stability constraints of a tuning (docs/model.md §4).
    const CONSTRAINTS: usize = 0;
    /// The units of the stability margins' keys in documents (`stability.KEY`).
    const STABILITY_UNITS: &'static [(&'static str, &'static str)] = &[];

    /// The keys of `[controller]` this kind reads (besides `kind`, `nominal` and the half
    /// car's `q_pitch_acceleration`), each `Option<…>` of its unit.
    type Raw: DeserializeOwned + Default;
    /// The law on one quarter car (or corner).
    type Law: Copy + fmt::Debug;
    /// `L` laws in lockstep.
    type Bank<const L: usize>: PackedLanes<L> + Clone;

    /// The defaults of docs/model.md.
    fn defaults() -> Self;
    /// The parameters from the keys given, `defaults` for the rest; an error names the
    /// key.
    fn from_raw(raw: Self::Raw, defaults: Self) -> Result<Self, (&'static str, String)>;
    /// The numeric parameters as `(key, value, unit)`, in the order files list them.
    fn parameters(&self) -> Vec<(&'static str, f64, &'static str)>;
    /// Every key as files write it (the parameters, then any named choice).
    fn keys(&self) -> Vec<(&'static str, KeyValue)> {
        numeric_keys(self.parameters())
    }
    /// The first key whose value is not allowed, and what it takes.
    fn check(&self) -> Result<(), (&'static str, String)>;
    /// `self` with the tuned parameter `name` (one of [`Self::TUNED`]) set to `value`.
    fn set(&mut self, name: &str, value: f64) {
        let _ = (name, value);
    }
    /// The stability constraints `g ≤ 0` for `Δ = D/ms` (m/s²), [`Self::CONSTRAINTS`] of
    /// them.
    fn constraints(&self, delta: f64) -> Vec<f64> {
        let _ = delta;
        vec![]
    }
    /// The stability conditions of docs/model.md §4, if the kind has them.
    fn stability(&self, delta: f64) -> Option<Stability> {
        let _ = delta;
        None
    }
    /// The margins of [`Self::stability`]'s check `s`, for documents.
    fn margins(&self, s: &Stability) -> Option<Margins> {
        let _ = s;
        None
    }
    /// The width of the band `|σ| ≤ b` the sampled law keeps (docs/model.md §13), for a
    /// sliding-mode law.
    fn sliding_band(&self, delta: f64, disturbance_hz: f64, ts: f64) -> Option<f64> {
        let _ = (delta, disturbance_hz, ts);
        None
    }
    /// The sliding surface's slope `α` (1/s), for a sliding-mode law.
    fn alpha(&self) -> Option<f64> {
        None
    }
    /// The reference a sliding-mode law tracks (docs/model.md §17); the zero reference
    /// for the others.
    fn reference(&self) -> ReferenceSpec {
        ReferenceSpec::Zero
    }
    /// The controller a tuning of this kind starts from, given the scenario's: the
    /// defaults on `car` ([`defaults_for`]), with what the scenario's controller says of the
    /// surface (its `α`, its switching function, its reference) where it has it; the
    /// scenario's own if of this kind.
    fn tuning_base(current: &ControllerSpec, car: &QuarterCarParams) -> Self {
        match current.as_kind::<Self>() {
            Some(s) => s,
            None => defaults_for::<Self>(car),
        }
    }
    /// The factor (–) by which the default of parameter `name` (docs/model.md, sized for the
    /// paper's rig) and its default tuning bounds are multiplied on `car`: `None` for a
    /// parameter that does not scale with the car (the sliding-mode gains are per unit of
    /// mass already). See [`defaults_for`].
    fn car_scale(_name: &str, _car: &QuarterCarParams) -> Option<f64> {
        None
    }
    /// The weights of a law designed on the whole car's model (the LQR), not per corner.
    fn whole_car_weights(&self) -> Option<LqrWeights> {
        None
    }
    /// The law on `on`; an error says why it cannot run.
    fn law(&self, on: &LawModel<'_>) -> Result<Self::Law, String>;
    /// The law as [`AnyController`].
    fn any(law: Self::Law) -> AnyController;
    /// The law, if `c` is one of this kind's.
    fn of_any(c: &AnyController) -> Option<Self::Law>;
    /// `L` laws as one bank.
    fn bank<const L: usize>(laws: &[Self::Law; L]) -> Result<Self::Bank<L>, ParamError>;
    /// `run` with the bank type of this controller's laws: [`Self::Bank`] unless a variant
    /// of the law has a bank type of its own (`hosmc`'s anti-windup), chosen once per run so
    /// that no loop step branches on it.
    fn with_bank<const L: usize, R: BankRun<L, Self::Law>>(&self, run: R) -> R::Out {
        run.with(Self::bank::<L>)
    }
    /// The C library's kind and gains (docs/model.md §15) into `p`.
    fn export(&self, p: &mut RidelabParams);
    /// The first key that the scenario's actuator (docs/model.md §8) does not allow, and
    /// why (a law that needs the actuator's force limit).
    fn check_with(&self, _actuator: &ActuatorSpec) -> Result<(), (&'static str, String)> {
        Ok(())
    }
    /// The controller's largest feedback coefficient relative to the car's own
    /// suspension (–): position gains over `ks`, velocity gains over the body's critical
    /// damping `2·√(ks·ms)`, on the plant `car`, for a law designed on `nominal` at `ts`
    /// (s). `None` for a law whose gains scale with the car by construction (per unit of
    /// mass: `smc`, `hosmc`) or that has none.
    fn feedback_scale(
        &self,
        _car: &QuarterCarParams,
        _nominal: &QuarterCarParams,
        _ts: f64,
    ) -> Option<f64> {
        None
    }
    /// Why this controller cannot be exported (a variant the C library lacks), if so.
    fn exportable(&self) -> Result<(), String> {
        Ok(())
    }
}

/// The scale of a car's own suspension: `(ks, 2·√(ks·ms))` (N/m, N·s/m), `None` without
/// a spring.
pub fn suspension_scale(car: &QuarterCarParams) -> Option<(f64, f64)> {
    let ks = car.suspension_stiffness;
    (ks > 0.0 && car.sprung_mass > 0.0).then(|| (ks, 2.0 * (ks * car.sprung_mass).sqrt()))
}

/// The numeric parameters `(name, value, unit)` as keys.
pub fn numeric_keys(
    parameters: Vec<(&'static str, f64, &'static str)>,
) -> Vec<(&'static str, KeyValue)> {
    parameters
        .into_iter()
        .map(|(k, v, u)| (k, KeyValue::Num(v, u)))
        .collect()
}

/// Something done with a bank type of laws `C` ([`Kind::with_bank`]).
pub trait BankRun<const L: usize, C> {
    /// What it gives.
    type Out;
    /// Do it with banks made by `bank`.
    fn with<B: PackedLanes<L> + Clone>(
        self,
        bank: fn(&[C; L]) -> Result<B, ParamError>,
    ) -> Self::Out;
    /// Do it with the laws themselves as the bank, one scalar law per lane (a variant whose
    /// lanes have no packed form: a law with a reference model, docs/model.md §17), in the
    /// recording loop only.
    fn with_scalar_lanes(self) -> Self::Out
    where
        C: ridelab_control::Controller + Clone;
}

/// Something done with one kind's type (a generic function over [`Kind`], called by
/// [`ControllerKind::visit`]).
pub trait KindVisitor {
    /// What it gives.
    type Out;
    /// Do it for kind `K`.
    fn visit<K: Kind>(self) -> Self::Out;
}

/// Something done with one controller's parameters (called by [`ControllerSpec::visit`]).
pub trait SpecVisitor {
    /// What it gives.
    type Out;
    /// Do it for `spec`.
    fn visit<K: Kind>(self, spec: &K) -> Self::Out;
}

/// The list of kinds: one line each, `Variant(Type) = "name"`, in the order files and
/// messages list them. It makes [`ControllerKind`], [`ControllerSpec`] and their
/// dispatch.
macro_rules! kinds {
    ($($(#[$doc:meta])* $v:ident($t:ty),)*) => {
        /// The controller kinds.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum ControllerKind {
            $($(#[$doc])* $v,)*
        }

        /// A controller and its parameters. Build any variant freely;
        /// [`ControllerSpec::check`] (run by every constructor of [`super::Scenario`]
        /// and by [`super::Scenario::build_controller`]) tells whether its values are
        /// allowed.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum ControllerSpec {
            $($(#[$doc])* $v($t),)*
        }

        $(impl From<$t> for ControllerSpec {
            fn from(s: $t) -> Self {
                Self::$v(s)
            }
        })*

        impl ControllerKind {
            /// Every kind, in the order files and messages list them.
            pub const ALL: &'static [Self] = &[$(Self::$v),*];

            /// Call `v` with this kind's type.
            pub fn visit<V: KindVisitor>(self, v: V) -> V::Out {
                match self {
                    $(Self::$v => v.visit::<$t>(),)*
                }
            }
        }

        impl ControllerSpec {
            /// Call `v` with these parameters.
            pub fn visit<V: SpecVisitor>(&self, v: V) -> V::Out {
                match self {
                    $(Self::$v(s) => v.visit(s),)*
                }
            }

            /// The parameters, if of kind `K`.
            pub fn as_kind<K: Kind>(&self) -> Option<K> {
                let any: &dyn std::any::Any = match self {
                    $(Self::$v(s) => s,)*
                };
                any.downcast_ref::<K>().copied()
            }
        }
    };
}

kinds! {
    /// `passive`: `ū = 0`.
    Passive(PassiveSpec),
    /// `smc`: first-order sliding mode control (eqs. 7–8).
    Smc(SmcSpec),
    /// `hosmc`: super-twisting sliding mode control with equivalent control (eqs. 35–37).
    Hosmc(HosmcSpec),
    /// `skyhook`: sky-hook and ground-hook damping (docs/model.md §12).
    Skyhook(SkyhookSpec),
    /// `lqr`: discrete LQR state feedback on the nominal model (docs/model.md §12).
    Lqr(LqrSpec),
}

/// A constant of the kind `K`, read through [`ControllerKind::visit`].
macro_rules! kind_const {
    ($kind:expr, $ty:ty, $c:ident) => {{
        struct C;
        impl KindVisitor for C {
            type Out = $ty;
            fn visit<K: Kind>(self) -> $ty {
                K::$c
            }
        }
        $kind.visit(C)
    }};
}

impl ControllerKind {
    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        kind_const!(self, &'static str, NAME)
    }

    /// The name in messages and reports: `passive`, `SMC`, `HOSMC`, `sky-hook`, `LQR`.
    pub fn label(self) -> &'static str {
        kind_const!(self, &'static str, LABEL)
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == s)
    }

    /// The names of every kind, in order.
    pub fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|k| k.name()).collect()
    }

    /// Whether the control law uses a model of the car (`[controller.nominal]`).
    pub fn uses_model(self) -> bool {
        kind_const!(self, bool, USES_MODEL)
    }

    /// Whether the law has a sliding variable `σ`.
    pub fn sliding(self) -> bool {
        kind_const!(self, bool, SLIDING)
    }

    /// The parameters a tuning of this kind searches (empty: not tunable).
    pub fn tuned_parameters(self) -> &'static [TunedParameter] {
        kind_const!(self, &'static [TunedParameter], TUNED)
    }

    /// The number of stability constraints of a tuning.
    pub fn constraint_count(self) -> usize {
        kind_const!(self, usize, CONSTRAINTS)
    }

    /// The units of the stability margins' keys (`stability.KEY`).
    pub fn stability_units(self) -> &'static [(&'static str, &'static str)] {
        kind_const!(
            self,
            &'static [(&'static str, &'static str)],
            STABILITY_UNITS
        )
    }

    /// The keys of `[controller]` this kind reads (besides `kind` and `nominal`).
    pub fn keys(self) -> &'static [&'static str] {
        struct V;
        impl KindVisitor for V {
            type Out = &'static [&'static str];
            fn visit<K: Kind>(self) -> Self::Out {
                raw::keys_of::<K::Raw>()
            }
        }
        self.visit(V)
    }

    /// The kind's defaults (docs/model.md: the rig's).
    pub fn defaults(self) -> ControllerSpec {
        struct V;
        impl KindVisitor for V {
            type Out = ControllerSpec;
            fn visit<K: Kind>(self) -> ControllerSpec {
                K::defaults().into()
            }
        }
        self.visit(V)
    }

    /// The kind's defaults on `car` ([`defaults_for`]).
    pub fn defaults_for(self, car: &QuarterCarParams) -> ControllerSpec {
        struct V<'a>(&'a QuarterCarParams);
        impl KindVisitor for V<'_> {
            type Out = ControllerSpec;
            fn visit<K: Kind>(self) -> ControllerSpec {
                defaults_for::<K>(self.0).into()
            }
        }
        self.visit(V(car))
    }

    /// The factor of parameter `name`'s default and default bounds on `car`
    /// ([`Kind::car_scale`]), 1 for one that does not scale.
    pub fn car_scale(self, name: &str, car: &QuarterCarParams) -> f64 {
        struct V<'a>(&'a str, &'a QuarterCarParams);
        impl KindVisitor for V<'_> {
            type Out = f64;
            fn visit<K: Kind>(self) -> f64 {
                car_factor::<K>(self.0, self.1).unwrap_or(1.0)
            }
        }
        self.visit(V(name, car))
    }

    /// The controller a tuning of this kind on `car` starts from ([`Kind::tuning_base`]).
    pub fn tuning_base(self, current: &ControllerSpec, car: &QuarterCarParams) -> ControllerSpec {
        struct V<'a>(&'a ControllerSpec, &'a QuarterCarParams);
        impl KindVisitor for V<'_> {
            type Out = ControllerSpec;
            fn visit<K: Kind>(self) -> ControllerSpec {
                K::tuning_base(self.0, self.1).into()
            }
        }
        self.visit(V(current, car))
    }
}

/// Why a kind's `[controller]` keys could not be read.
#[derive(Debug)]
pub enum ReadError {
    /// A key of the wrong type (the message names the file, the table and the key).
    Input(InputError),
    /// A value the kind does not allow: the key, and what it takes.
    Value(&'static str, String),
}

impl ControllerKind {
    /// The kind's parameters from its `[controller]` keys `keys` of `file` (the kind's
    /// defaults on `car` for the keys not given).
    pub fn read(
        self,
        file: &str,
        keys: toml::Table,
        car: &QuarterCarParams,
    ) -> Result<ControllerSpec, ReadError> {
        struct V<'a>(&'a str, toml::Table, &'a QuarterCarParams);
        impl KindVisitor for V<'_> {
            type Out = Result<ControllerSpec, ReadError>;
            fn visit<K: Kind>(self) -> Self::Out {
                let raw: K::Raw = raw::read_at(toml::Value::Table(self.1), self.0, &["controller"])
                    .map_err(ReadError::Input)?;
                K::from_raw(raw, defaults_for::<K>(self.2))
                    .map(Into::into)
                    .map_err(|(k, what)| ReadError::Value(k, what))
            }
        }
        self.visit(V(file, keys, car))
    }
}

/// Which kinds take each key of `[controller]` besides `kind` (`nominal` is the sub-table
/// `[controller.nominal]`, `q_pitch_acceleration` the half car's LQR weight), from the
/// kinds' own keys.
pub fn key_owners() -> &'static [(&'static str, Vec<&'static str>)] {
    static OWNERS: OnceLock<Vec<(&'static str, Vec<&'static str>)>> = OnceLock::new();
    OWNERS.get_or_init(|| {
        let mut out: Vec<(&'static str, Vec<&'static str>)> = Vec::new();
        for &kind in ControllerKind::ALL {
            let mut keys: Vec<&'static str> = kind.keys().to_vec();
            if kind.uses_model() {
                keys.push("nominal");
            }
            if kind == ControllerKind::Lqr {
                keys.push("q_pitch_acceleration");
            }
            for key in keys {
                match out.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, owners)) => owners.push(kind.name()),
                    None => out.push((key, vec![kind.name()])),
                }
            }
        }
        out
    })
}

/// The value of a `&dyn Fn`-free dispatch: `f(spec)` for the spec's kind.
macro_rules! spec_fn {
    ($spec:expr, $ty:ty, |$s:ident| $body:expr) => {{
        struct V;
        impl SpecVisitor for V {
            type Out = $ty;
            fn visit<K: Kind>(self, $s: &K) -> $ty {
                $body
            }
        }
        $spec.visit(V)
    }};
}

impl Default for ControllerSpec {
    /// The paper scenario's controller: `hosmc` with the paper's Table 1 gains.
    fn default() -> Self {
        Self::Hosmc(HosmcSpec::default())
    }
}

impl ControllerSpec {
    /// The defaults of docs/model.md of `kind` (the paper's Table 1 gains for `smc` and `hosmc`).
    pub fn default_for(kind: ControllerKind) -> Self {
        kind.defaults()
    }

    /// The kind.
    pub fn kind(&self) -> ControllerKind {
        spec_fn!(self, ControllerKind, |_s| K::KIND)
    }

    /// The numeric parameters as `(key, value, unit)`, in the order files list them
    /// (the switching function and its boundary layer aside).
    pub fn parameters(&self) -> Vec<(&'static str, f64, &'static str)> {
        spec_fn!(self, Vec<(&'static str, f64, &'static str)>, |s| s
            .parameters())
    }

    /// Every key of `[controller]` besides `kind`, as files write them.
    pub fn keys(&self) -> Vec<(&'static str, KeyValue)> {
        spec_fn!(self, Vec<(&'static str, KeyValue)>, |s| s.keys())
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
        spec_fn!(self, Result<(), (&'static str, String)>, |s| s.check())
    }

    /// [`Kind::feedback_scale`].
    pub fn feedback_scale(
        &self,
        car: &QuarterCarParams,
        nominal: &QuarterCarParams,
        ts: f64,
    ) -> Option<f64> {
        struct V<'a>(&'a QuarterCarParams, &'a QuarterCarParams, f64);
        impl SpecVisitor for V<'_> {
            type Out = Option<f64>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.feedback_scale(self.0, self.1, self.2)
            }
        }
        self.visit(V(car, nominal, ts))
    }

    /// [`Kind::check_with`]: the first key that `actuator` does not allow.
    pub fn check_with(&self, actuator: &ActuatorSpec) -> Result<(), (&'static str, String)> {
        struct V<'a>(&'a ActuatorSpec);
        impl SpecVisitor for V<'_> {
            type Out = Result<(), (&'static str, String)>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.check_with(self.0)
            }
        }
        self.visit(V(actuator))
    }

    /// The stability conditions of docs/model.md §4 for `Δ = D/ms` (m/s²), if the kind
    /// has them.
    pub fn stability(&self, delta: f64) -> Option<Stability> {
        struct V(f64);
        impl SpecVisitor for V {
            type Out = Option<Stability>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.stability(self.0)
            }
        }
        self.visit(V(delta))
    }

    /// The margins of the stability check `st`, for documents.
    pub fn margins(&self, st: &Stability) -> Option<Margins> {
        struct V<'a>(&'a Stability);
        impl SpecVisitor for V<'_> {
            type Out = Option<Margins>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.margins(self.0)
            }
        }
        self.visit(V(st))
    }

    /// [`Kind::sliding_band`].
    pub fn sliding_band(&self, delta: f64, disturbance_hz: f64, ts: f64) -> Option<f64> {
        struct V(f64, f64, f64);
        impl SpecVisitor for V {
            type Out = Option<f64>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.sliding_band(self.0, self.1, self.2)
            }
        }
        self.visit(V(delta, disturbance_hz, ts))
    }

    /// The sliding surface's slope `α` (1/s), for a sliding-mode law.
    pub fn alpha(&self) -> Option<f64> {
        spec_fn!(self, Option<f64>, |s| s.alpha())
    }

    /// The reference the law tracks (the zero reference for a law without one).
    pub fn reference(&self) -> ReferenceSpec {
        spec_fn!(self, ReferenceSpec, |s| s.reference())
    }

    /// The weights of a law designed on the whole car (the LQR).
    pub fn whole_car_weights(&self) -> Option<LqrWeights> {
        spec_fn!(self, Option<LqrWeights>, |s| s.whole_car_weights())
    }

    /// The law on `on`, as [`AnyController`].
    pub fn law(&self, on: &LawModel<'_>) -> Result<AnyController, String> {
        struct V<'a, 'b>(&'a LawModel<'b>);
        impl SpecVisitor for V<'_, '_> {
            type Out = Result<AnyController, String>;
            fn visit<K: Kind>(self, s: &K) -> Self::Out {
                s.law(self.0).map(K::any)
            }
        }
        self.visit(V(on))
    }

    /// The C library's kind and gains into `p`, or why this controller cannot be exported.
    pub fn export(&self, p: &mut RidelabParams) -> Result<(), String> {
        struct V<'a>(&'a mut RidelabParams);
        impl SpecVisitor for V<'_> {
            type Out = Result<(), String>;
            fn visit<K: Kind>(self, s: &K) -> Result<(), String> {
                s.exportable()?;
                s.export(self.0);
                Ok(())
            }
        }
        self.visit(V(p))
    }

    /// `self` with the tuned parameter `name` of its kind set to `value`.
    pub fn with(self, name: &str, value: f64) -> Self {
        struct V<'a>(&'a str, f64);
        impl SpecVisitor for V<'_> {
            type Out = ControllerSpec;
            fn visit<K: Kind>(self, s: &K) -> ControllerSpec {
                let mut s = *s;
                s.set(self.0, self.1);
                s.into()
            }
        }
        self.visit(V(name, value))
    }

    /// The stability constraints `g ≤ 0` of a tuning for `Δ = D/ms` (m/s²).
    pub fn constraints(&self, delta: f64) -> Vec<f64> {
        struct V(f64);
        impl SpecVisitor for V {
            type Out = Vec<f64>;
            fn visit<K: Kind>(self, s: &K) -> Vec<f64> {
                s.constraints(self.0)
            }
        }
        self.visit(V(delta))
    }
}

/// The sprung-mass reference the sliding-mode laws track (`[controller] reference` of
/// `smc` and `hosmc`, docs/model.md §4, §17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceSpec {
    /// `x1r = 0`: the paper's regulation of the body's height (default).
    Zero,
    /// The ideal sky-hook body on the measured wheel, with sky damping
    /// `c_sky = 2·ζ·√(ks·ms)` of the controller's nominal model.
    Skyhook {
        /// The sky-hook damping ratio `ζ` (–), ≥ 0 (`reference_damping_ratio`).
        damping_ratio: f64,
    },
}

impl ReferenceSpec {
    /// The default `reference_damping_ratio` (–): the damping ratio of the sky-hook body.
    pub const DEFAULT_DAMPING_RATIO: f64 = 0.7;

    /// From the keys `reference` and `reference_damping_ratio`.
    pub(super) fn from_raw(
        reference: Option<raw::Choice<raw::ReferenceNames>>,
        ratio: Option<raw::Num<raw::Ratio>>,
    ) -> Result<Self, (&'static str, String)> {
        match reference.map_or("zero", |c| c.0) {
            "zero" => match ratio {
                Some(_) => Err((
                    "reference_damping_ratio",
                    "only applies with reference = \"skyhook\", not with \"zero\"; remove it or choose that reference".into(),
                )),
                None => Ok(Self::Zero),
            },
            _ => Ok(Self::Skyhook {
                damping_ratio: ratio.map_or(Self::DEFAULT_DAMPING_RATIO, |n| n.0),
            }),
        }
    }

    /// The keys files write for it (nothing for the default).
    pub(super) fn keys(&self, keys: &mut Vec<(&'static str, KeyValue)>) {
        if let Self::Skyhook { damping_ratio } = self {
            keys.push(("reference", KeyValue::Text("skyhook")));
            keys.push((
                "reference_damping_ratio",
                KeyValue::Num(*damping_ratio, raw::Ratio::NAME),
            ));
        }
    }

    /// The first key whose value is not allowed, and what it takes.
    pub(super) fn check(&self) -> Result<(), (&'static str, String)> {
        match self {
            Self::Zero => Ok(()),
            Self::Skyhook { damping_ratio } => {
                super::spec::non_negative::<raw::Ratio>("reference_damping_ratio", *damping_ratio)
            }
        }
    }

    /// The reference model of the law on `on` (docs/model.md §17): the sky-hook body of the
    /// nominal model discretised at the loop's `Ts`; `None` for the zero reference.
    pub(super) fn model(
        &self,
        on: &LawModel<'_>,
    ) -> Result<Option<ridelab_control::SkyhookReference>, String> {
        let Self::Skyhook { damping_ratio } = *self else {
            return Ok(None);
        };
        let Some((_, ts)) = on.quarter_car else {
            return Err("reference = \"skyhook\" is the quarter car's so far; the half car's corners track x1r = 0".into());
        };
        let m = on.model;
        let c_sky = 2.0 * damping_ratio * (m.suspension_stiffness * m.sprung_mass).sqrt();
        ridelab_design::skyhook_reference(
            m.sprung_mass,
            m.suspension_stiffness,
            m.suspension_damping,
            c_sky,
            ts,
        )
        .map(|d| Some(d.model()))
        .map_err(|e| e.to_string())
    }
}

/// The defaults of kind `K` on `car`: those of docs/model.md (the rig's), each parameter
/// that scales with the car ([`Kind::car_scale`]) multiplied by its factor. On the rig
/// itself every factor is exactly 1.
pub fn defaults_for<K: Kind>(car: &QuarterCarParams) -> K {
    let mut d = K::defaults();
    for (name, value, _) in d.parameters() {
        if let Some(f) = car_factor::<K>(name, car) {
            d.set(name, value * f);
        }
    }
    d
}

/// [`Kind::car_scale`] where it is a positive finite number (a car without a spring or a
/// damper keeps the rig's defaults).
pub(crate) fn car_factor<K: Kind>(name: &str, car: &QuarterCarParams) -> Option<f64> {
    K::car_scale(name, car).filter(|f| f.is_finite() && *f > 0.0)
}

/// `(x/x_rig)²`, `x` a rate of the car (`ks/ms`, …) and `x_rig` the paper rig's: how an LQR
/// weight of a quantity that `x` turns into an acceleration scales.
pub(crate) fn squared_ratio(x: f64, rig: f64) -> f64 {
    let r = x / rig;
    r * r
}

/// Why a law with `reference` cannot be exported, if so: the C library and the FMU carry
/// the zero reference.
fn reference_exportable(reference: &ReferenceSpec) -> Result<(), String> {
    match reference {
        ReferenceSpec::Zero => Ok(()),
        ReferenceSpec::Skyhook { .. } => Err("the C library and the FMU carry the laws with \
             x1r = 0; export of reference = \"skyhook\" is not supported yet"
            .into()),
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
        for &kind in ControllerKind::ALL {
            let s = ControllerSpec::default_for(kind);
            assert_eq!(s.kind(), kind);
            assert_eq!(ControllerKind::parse(kind.name()), Some(kind));
            s.check().unwrap();
            let owners = key_owners();
            for (key, _) in s.keys() {
                let o = &owners.iter().find(|(k, _)| *k == key).unwrap().1;
                assert!(o.contains(&kind.name()), "{key} of {kind:?}");
                assert!(kind.keys().contains(&key), "{key} of {kind:?}");
            }
            let nominal = &owners.iter().find(|(k, _)| *k == "nominal").unwrap().1;
            assert_eq!(nominal.contains(&kind.name()), kind.uses_model());
            // a tuned parameter is a key of the kind, and the spec sets it
            for p in kind.tuned_parameters() {
                assert!(kind.keys().contains(&p.name), "{} of {kind:?}", p.name);
                let v = s.parameter(p.name).unwrap() + 0.5;
                assert_eq!(s.with(p.name, v).parameter(p.name), Some(v));
            }
            assert_eq!(
                s.as_kind::<PassiveSpec>().is_some(),
                kind == ControllerKind::Passive
            );
        }
    }

    #[test]
    fn checks_name_the_key() {
        let s = ControllerSpec::Smc(SmcSpec {
            alpha: 10.0,
            k: 1.0,
            switching: Switching::Sigmoid {
                boundary_layer: 0.0,
            },
            reference: ReferenceSpec::Zero,
        });
        assert_eq!(s.check().unwrap_err().0, "boundary_layer");
        let s = ControllerSpec::Lqr(LqrSpec {
            q_acceleration: 1.0,
            q_travel: 1.0,
            q_tire: 1.0,
            q_velocity: f64::NAN,
            r: 1.0,
        });
        assert_eq!(s.check().unwrap_err().0, "q_velocity");
    }
}
