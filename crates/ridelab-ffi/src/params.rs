//! The parameters of an exported controller ([`RidelabParams`], a C struct), their table of
//! named variables ([`Table`]: the FMU's model variables and the parameter file's keys), and
//! the parameter file (`key = value` lines, a subset of TOML) read and written.
//!
//! | model | measurements `m` (inputs) | commands (outputs) |
//! |---|---|---|
//! | quarter car (`corners = 1`) | `ys_meas, ys_dot_meas, yus_meas, yus_dot_meas` (m, m/s) | `u` (N) |
//! | half car (`corners = 2`) | per corner `zb*_meas, zb*_dot_meas, z*_meas, z*_dot_meas`, front then rear | `u_front, u_rear` (N) |
//!
//! Parameters by kind (docs/model.md §4, §12, §14): `smc`: `alpha`, `k`, `switching`,
//! `boundary_layer` (sat and sigmoid); `hosmc`: `alpha`, `k1`, `k2`; both with the nominal
//! model `sprung_mass, suspension_stiffness, suspension_damping` (per corner for the half
//! car: `front_…`, `rear_…`, the corner's share of the body as its mass); `skyhook`:
//! `c_sky`, `c_ground`; `lqr`: the gain `K` of `c = −K·x` (`K_<state>`, per row
//! `K_front_<state>`, `K_rear_<state>` for the half car) and for the half car the state
//! recovery `x = T·m` (`T_<state>_<corner signal>`); every kind `sample_time` `Ts` (s).

use core::ffi::CStr;
use core::fmt::{self, Write as _};

/// Success.
pub const RIDELAB_OK: i32 = 0;
/// A null pointer, a wrong length or text that is not UTF-8.
pub const RIDELAB_ERROR_ARGUMENT: i32 = 1;
/// A parameter that is missing, unknown or out of its range (the message names it).
pub const RIDELAB_ERROR_PARAMETER: i32 = 2;
/// An internal error caught at the boundary (a bug: please report it with the message).
pub const RIDELAB_ERROR_INTERNAL: i32 = 3;

/// `passive`: `c = 0`.
pub const RIDELAB_KIND_PASSIVE: u32 = 0;
/// `smc`: first-order sliding mode control (docs/model.md §4).
pub const RIDELAB_KIND_SMC: u32 = 1;
/// `hosmc`: super-twisting sliding mode control (docs/model.md §4).
pub const RIDELAB_KIND_HOSMC: u32 = 2;
/// `skyhook`: sky-hook and ground-hook damping (docs/model.md §12).
pub const RIDELAB_KIND_SKYHOOK: u32 = 3;
/// `lqr`: state feedback `c = −K·x` (docs/model.md §12, §14).
pub const RIDELAB_KIND_LQR: u32 = 4;

/// `sign(σ)` (SMC's switching function).
pub const RIDELAB_SWITCHING_SIGN: u32 = 0;
/// `clamp(σ/ε, −1, 1)`.
pub const RIDELAB_SWITCHING_SAT: u32 = 1;
/// `σ/(|σ| + ε)`.
pub const RIDELAB_SWITCHING_SIGMOID: u32 = 2;

/// The names of the kinds, by `RIDELAB_KIND_*`.
pub const KIND_NAMES: [&str; 5] = ["passive", "smc", "hosmc", "skyhook", "lqr"];
/// The names of the switching functions, by `RIDELAB_SWITCHING_*`.
pub const SWITCHING_NAMES: [&str; 3] = ["sign", "sat", "sigmoid"];
/// The names of the models, by `corners - 1`.
pub const MODEL_NAMES: [&str; 2] = ["quarter_car", "half_car"];

/// The nominal model of one corner's law (docs/model.md §11, §14).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RidelabNominal {
    /// Sprung mass `ms` (kg) > 0; for a corner of the half car its share of the body.
    pub sprung_mass: f64,
    /// Suspension stiffness `ks` (N/m) ≥ 0.
    pub suspension_stiffness: f64,
    /// Suspension damping `bs` (N·s/m) ≥ 0.
    pub suspension_damping: f64,
}

/// Everything a controller is built from: its kind, gains, nominal model and `Ts`.
/// Fields that the kind does not use are ignored (set them to 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RidelabParams {
    /// `RIDELAB_KIND_*`.
    pub kind: u32,
    /// 1: the quarter car (4 measurements, 1 command); 2: the half car (8, 2).
    pub corners: u32,
    /// The sample time `Ts` (s) > 0: the controller runs at `t_k = k·Ts`.
    pub sample_time: f64,
    /// `smc`, `hosmc`: slope `α` (1/s) > 0 of `σ = −α·ys − ẏs`.
    pub alpha: f64,
    /// `smc`: gain `k` (m/s²) ≥ 0.
    pub k: f64,
    /// `smc`: `RIDELAB_SWITCHING_*`.
    pub switching: u32,
    /// `smc` with `sat` or `sigmoid`: boundary layer `ε` (m/s) > 0.
    pub boundary_layer: f64,
    /// `hosmc`: gain `k1` (m^½/s^1.5) ≥ 0.
    pub k1: f64,
    /// `hosmc`: gain `k2` (m/s³) ≥ 0.
    pub k2: f64,
    /// `skyhook`: sky-hook damping `c_sky` (N·s/m) ≥ 0.
    pub c_sky: f64,
    /// `skyhook`: ground-hook damping `c_ground` (N·s/m) ≥ 0.
    pub c_ground: f64,
    /// `smc`, `hosmc`: the nominal model of each corner (only `[0]` for the quarter car).
    pub nominal: [RidelabNominal; 2],
    /// `lqr`: the gain `K` of `c = −K·x`, one row per command; the quarter car uses
    /// `gain[0][0..4]` on `x = m = [ys, ẏs, yus, ẏus]`, the half car both rows on
    /// `x = [z, ż, θ, θ̇, zf, żf, zr, żr]`.
    pub gain: [[f64; 8]; 2],
    /// `lqr` on the half car: `T` of `x = T·m`, the state from the corners' measurements.
    pub recover: [[f64; 8]; 8],
}

impl Default for RidelabParams {
    /// A passive quarter car at `Ts = 1 ms`, every other field 0.
    fn default() -> Self {
        Self {
            kind: RIDELAB_KIND_PASSIVE,
            corners: 1,
            sample_time: 1e-3,
            alpha: 0.0,
            k: 0.0,
            switching: RIDELAB_SWITCHING_SIGN,
            boundary_layer: 0.0,
            k1: 0.0,
            k2: 0.0,
            c_sky: 0.0,
            c_ground: 0.0,
            nominal: [RidelabNominal::default(); 2],
            gain: [[0.0; 8]; 2],
            recover: [[0.0; 8]; 8],
        }
    }
}

/// Where a variable lives in [`RidelabParams`] (or in the controller's signals).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// Measurement `i` (an input).
    Measurement(usize),
    /// Command `i` (an output).
    Command(usize),
    /// `sample_time`.
    SampleTime,
    /// `alpha`.
    Alpha,
    /// `k`.
    K,
    /// `switching` (an integer: `RIDELAB_SWITCHING_*`).
    Switching,
    /// `boundary_layer`.
    BoundaryLayer,
    /// `k1`.
    K1,
    /// `k2`.
    K2,
    /// `c_sky`.
    CSky,
    /// `c_ground`.
    CGround,
    /// `nominal[corner]`: 0 `sprung_mass`, 1 `suspension_stiffness`, 2 `suspension_damping`.
    Nominal(usize, usize),
    /// `gain[row][column]`.
    Gain(usize, usize),
    /// `recover[row][column]`.
    Recover(usize, usize),
}

/// A variable's name, kept inline (names are built from parts without allocating).
#[derive(Clone, Copy)]
pub struct Name {
    bytes: [u8; 32],
    len: usize,
}

impl Name {
    fn of(parts: &[&str]) -> Self {
        let mut n = Self {
            bytes: [0; 32],
            len: 0,
        };
        for p in parts {
            for &b in p.as_bytes() {
                // every part is an ASCII constant of this module, and no name is longer
                // than 31 bytes (a test lists them all)
                if n.len < n.bytes.len() - 1 {
                    n.bytes[n.len] = b;
                    n.len += 1;
                }
            }
        }
        n
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl PartialEq for Name {
    fn eq(&self, o: &Self) -> bool {
        self.as_str() == o.as_str()
    }
}

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// A measurement, set by the caller before each step.
    Input,
    /// A command, the result of a step.
    Output,
    /// A parameter, fixed after initialisation.
    Fixed,
    /// A parameter that may change between steps (a gain of a law without state).
    Tunable,
}

/// One named variable of an exported controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// The name (the FMU's variable, the parameter file's key).
    pub name: Name,
    /// Where its value is.
    pub slot: Slot,
    /// What it is.
    pub causality: Causality,
    /// Its unit (`"1"` for a ratio).
    pub unit: &'static str,
    /// A line of description.
    pub description: &'static str,
}

impl Variable {
    /// Whether the value is an integer (`switching`); every other variable is real.
    pub fn is_integer(&self) -> bool {
        self.slot == Slot::Switching
    }
}

/// The quarter car's measurements: name, unit, description.
pub const QUARTER_MEASUREMENTS: [(&CStr, &str, &str); 4] = [
    (c"ys_meas", "m", "sprung displacement ys, measured"),
    (c"ys_dot_meas", "m/s", "sprung velocity ys_dot, measured"),
    (c"yus_meas", "m", "unsprung displacement yus, measured"),
    (
        c"yus_dot_meas",
        "m/s",
        "unsprung velocity yus_dot, measured",
    ),
];

/// The half car's measurements (front corner, then rear): name, unit, description.
pub const HALF_MEASUREMENTS: [(&CStr, &str, &str); 8] = [
    (
        c"zbf_meas",
        "m",
        "body displacement at the front axle, measured",
    ),
    (
        c"zbf_dot_meas",
        "m/s",
        "body velocity at the front axle, measured",
    ),
    (c"zf_meas", "m", "front wheel displacement, measured"),
    (c"zf_dot_meas", "m/s", "front wheel velocity, measured"),
    (
        c"zbr_meas",
        "m",
        "body displacement at the rear axle, measured",
    ),
    (
        c"zbr_dot_meas",
        "m/s",
        "body velocity at the rear axle, measured",
    ),
    (c"zr_meas", "m", "rear wheel displacement, measured"),
    (c"zr_dot_meas", "m/s", "rear wheel velocity, measured"),
];

/// A C string constant of this module as text.
pub fn text(s: &'static CStr) -> &'static str {
    s.to_str().unwrap_or("")
}

/// The commands by `corners - 1`: names.
pub const COMMANDS: [&[&CStr]; 2] = [&[c"u"], &[c"u_front", c"u_rear"]];

/// The quarter car's LQR state and the units of `K`'s columns.
const QUARTER_STATES: [(&str, &str); 4] = [
    ("ys", "N/m"),
    ("ys_dot", "N.s/m"),
    ("yus", "N/m"),
    ("yus_dot", "N.s/m"),
];

/// The half car's LQR state `x = [z, ż, θ, θ̇, zf, żf, zr, żr]` and the units of `K`'s
/// columns and of `T`'s rows.
const HALF_STATES: [(&str, &str, &str); 8] = [
    ("z", "N/m", "1"),
    ("z_dot", "N.s/m", "1"),
    ("theta", "N/rad", "rad/m"),
    ("theta_dot", "N.s/rad", "rad/m"),
    ("zf", "N/m", "1"),
    ("zf_dot", "N.s/m", "1"),
    ("zr", "N/m", "1"),
    ("zr_dot", "N.s/m", "1"),
];

const CORNERS: [&str; 2] = ["front", "rear"];
const NOMINAL_KEYS: [(&str, &str); 3] = [
    ("sprung_mass", "kg"),
    ("suspension_stiffness", "N/m"),
    ("suspension_damping", "N.s/m"),
];

/// The most variables a controller has (the half car's LQR: 8 + 2 + 1 + 16 + 64).
pub const MAX_VARIABLES: usize = 96;

/// The variables of one controller, in the order of the FMU's model variables: the
/// measurements, the commands, `sample_time`, the gains, the nominal model, `K`, `T`.
#[derive(Clone, Copy)]
pub struct Table {
    items: [Option<Variable>; MAX_VARIABLES],
    len: usize,
}

impl Table {
    /// The table of `p`'s kind and shape (`p.kind` and `p.corners` must be valid: see
    /// [`check_shape`]).
    pub fn of(p: &RidelabParams) -> Self {
        let mut t = Self {
            items: [None; MAX_VARIABLES],
            len: 0,
        };
        let half = p.corners == 2;
        let meas: &[(&CStr, &str, &str)] = if half {
            &HALF_MEASUREMENTS
        } else {
            &QUARTER_MEASUREMENTS
        };
        for (i, (n, unit, what)) in meas.iter().enumerate() {
            t.push(
                &[text(n)],
                Slot::Measurement(i),
                Causality::Input,
                unit,
                what,
            );
        }
        for (i, n) in COMMANDS[usize::from(half)].iter().enumerate() {
            t.push(
                &[text(n)],
                Slot::Command(i),
                Causality::Output,
                "N",
                "the command c_k before saturation (trace.csv's u_cmd), held from t_k",
            );
        }
        t.push(
            &["sample_time"],
            Slot::SampleTime,
            Causality::Fixed,
            "s",
            "the sample time Ts",
        );
        use Causality::{Fixed, Tunable};
        match p.kind {
            RIDELAB_KIND_SMC => {
                t.push(
                    &["alpha"],
                    Slot::Alpha,
                    Tunable,
                    "1/s",
                    "slope alpha of the sliding surface",
                );
                t.push(&["k"], Slot::K, Tunable, "m/s2", "switching gain k");
                t.push(
                    &["switching"],
                    Slot::Switching,
                    Fixed,
                    "",
                    "switching function: 0 sign, 1 sat, 2 sigmoid",
                );
                if p.switching != RIDELAB_SWITCHING_SIGN {
                    t.push(
                        &["boundary_layer"],
                        Slot::BoundaryLayer,
                        Tunable,
                        "m/s",
                        "boundary layer epsilon",
                    );
                }
            }
            RIDELAB_KIND_HOSMC => {
                // tunable: a new gain keeps the integral state v (Controller::set_integrals)
                t.push(
                    &["alpha"],
                    Slot::Alpha,
                    Tunable,
                    "1/s",
                    "slope alpha of the sliding surface",
                );
                t.push(
                    &["k1"],
                    Slot::K1,
                    Tunable,
                    "m0.5/s1.5",
                    "super-twisting gain k1",
                );
                t.push(&["k2"], Slot::K2, Tunable, "m/s3", "super-twisting gain k2");
            }
            RIDELAB_KIND_SKYHOOK => {
                t.push(&["c_sky"], Slot::CSky, Tunable, "N.s/m", "sky-hook damping");
                t.push(
                    &["c_ground"],
                    Slot::CGround,
                    Tunable,
                    "N.s/m",
                    "ground-hook damping",
                );
            }
            _ => {}
        }
        if matches!(p.kind, RIDELAB_KIND_SMC | RIDELAB_KIND_HOSMC) {
            for (c, corner) in CORNERS.iter().enumerate().take(p.corners as usize) {
                for (j, (key, unit)) in NOMINAL_KEYS.iter().enumerate() {
                    let name = [corner, "_", key];
                    let parts: &[&str] = if half { &name } else { &name[2..] };
                    t.push(
                        parts,
                        Slot::Nominal(c, j),
                        Fixed,
                        unit,
                        "nominal model of the law (docs/model.md §11, §14)",
                    );
                }
            }
        }
        if p.kind == RIDELAB_KIND_LQR {
            if half {
                for (r, corner) in CORNERS.iter().enumerate() {
                    for (j, (state, unit, _)) in HALF_STATES.iter().enumerate() {
                        t.push(
                            &["K_", corner, "_", state],
                            Slot::Gain(r, j),
                            Tunable,
                            unit,
                            "LQR gain K of c = -K x",
                        );
                    }
                }
                for (i, (state, _, unit)) in HALF_STATES.iter().enumerate() {
                    for (j, (m, _, _)) in HALF_MEASUREMENTS.iter().enumerate() {
                        let m = text(m);
                        let m = m.strip_suffix("_meas").unwrap_or(m);
                        t.push(
                            &["T_", state, "_", m],
                            Slot::Recover(i, j),
                            Fixed,
                            unit,
                            "state recovery T of x = T m",
                        );
                    }
                }
            } else {
                for (j, (state, unit)) in QUARTER_STATES.iter().enumerate() {
                    t.push(
                        &["K_", state],
                        Slot::Gain(0, j),
                        Tunable,
                        unit,
                        "LQR gain K of c = -K x",
                    );
                }
            }
        }
        t
    }

    fn push(
        &mut self,
        parts: &[&str],
        slot: Slot,
        causality: Causality,
        unit: &'static str,
        description: &'static str,
    ) {
        if self.len < MAX_VARIABLES {
            self.items[self.len] = Some(Variable {
                name: Name::of(parts),
                slot,
                causality,
                unit,
                description,
            });
            self.len += 1;
        }
    }

    /// The variables, in order (the FMU's value reference is the position).
    pub fn iter(&self) -> impl Iterator<Item = &Variable> {
        self.items[..self.len].iter().flatten()
    }

    /// How many.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none (never: every controller has inputs and outputs).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The variable at `index` (the FMU's value reference).
    pub fn get(&self, index: usize) -> Option<&Variable> {
        self.items.get(index).and_then(Option::as_ref)
    }

    /// The position of the variable `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.iter().position(|v| v.name.as_str() == name)
    }
}

impl RidelabParams {
    /// The value of a parameter slot (`None` for measurements and commands).
    pub fn get(&self, slot: Slot) -> Option<f64> {
        Some(match slot {
            Slot::Measurement(_) | Slot::Command(_) => return None,
            Slot::SampleTime => self.sample_time,
            Slot::Alpha => self.alpha,
            Slot::K => self.k,
            Slot::Switching => f64::from(self.switching),
            Slot::BoundaryLayer => self.boundary_layer,
            Slot::K1 => self.k1,
            Slot::K2 => self.k2,
            Slot::CSky => self.c_sky,
            Slot::CGround => self.c_ground,
            Slot::Nominal(c, j) => {
                let n = self.nominal.get(c)?;
                match j {
                    0 => n.sprung_mass,
                    1 => n.suspension_stiffness,
                    _ => n.suspension_damping,
                }
            }
            Slot::Gain(r, j) => *self.gain.get(r)?.get(j)?,
            Slot::Recover(r, j) => *self.recover.get(r)?.get(j)?,
        })
    }

    /// Set a real parameter slot; `false` for measurements, commands and `switching`
    /// (an integer: [`Self::set_switching`]).
    pub fn set(&mut self, slot: Slot, v: f64) -> bool {
        let target = match slot {
            Slot::Measurement(_) | Slot::Command(_) | Slot::Switching => return false,
            Slot::SampleTime => &mut self.sample_time,
            Slot::Alpha => &mut self.alpha,
            Slot::K => &mut self.k,
            Slot::BoundaryLayer => &mut self.boundary_layer,
            Slot::K1 => &mut self.k1,
            Slot::K2 => &mut self.k2,
            Slot::CSky => &mut self.c_sky,
            Slot::CGround => &mut self.c_ground,
            Slot::Nominal(c, j) => match (self.nominal.get_mut(c), j) {
                (Some(n), 0) => &mut n.sprung_mass,
                (Some(n), 1) => &mut n.suspension_stiffness,
                (Some(n), 2) => &mut n.suspension_damping,
                _ => return false,
            },
            Slot::Gain(r, j) => match self.gain.get_mut(r).and_then(|row| row.get_mut(j)) {
                Some(g) => g,
                None => return false,
            },
            Slot::Recover(r, j) => match self.recover.get_mut(r).and_then(|row| row.get_mut(j)) {
                Some(g) => g,
                None => return false,
            },
        };
        *target = v;
        true
    }

    /// The kind's name (`None` for an unknown `kind`).
    pub fn kind_name(&self) -> Option<&'static str> {
        KIND_NAMES.get(self.kind as usize).copied()
    }
}

/// Whether the law of `p` carries a state from step to step (the super-twisting integral
/// `v`): a change of its gains carries that state over, and a saved or serialised FMU
/// state holds it.
pub fn law_has_state(p: &RidelabParams) -> bool {
    p.kind == RIDELAB_KIND_HOSMC
}

/// Why parameters were refused, or a call failed: a status (`RIDELAB_ERROR_*`) and a
/// message that names the parameter (kept inline, at most 255 bytes).
#[derive(Clone, Copy)]
pub struct Error {
    /// `RIDELAB_ERROR_*`.
    pub status: i32,
    text: [u8; 255],
    len: usize,
}

impl Error {
    /// An error of `status` with the message `args`.
    pub fn new(status: i32, args: fmt::Arguments<'_>) -> Self {
        let mut e = Self {
            status,
            text: [0; 255],
            len: 0,
        };
        let _ = e.write_fmt(args);
        e
    }

    /// The message.
    pub fn message(&self) -> &str {
        core::str::from_utf8(&self.text[..self.len]).unwrap_or("")
    }
}

impl fmt::Write for Error {
    /// Appends, cutting at a character boundary when the message is full.
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for ch in s.chars() {
            let mut b = [0; 4];
            let enc = ch.encode_utf8(&mut b).as_bytes();
            if self.len + enc.len() > self.text.len() {
                break;
            }
            self.text[self.len..self.len + enc.len()].copy_from_slice(enc);
            self.len += enc.len();
        }
        Ok(())
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Error({}, {:?})", self.status, self.message())
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.message())
    }
}

impl std::error::Error for Error {}

/// A parameter error naming what is wrong.
macro_rules! param_err {
    ($($t:tt)*) => { $crate::params::Error::new($crate::params::RIDELAB_ERROR_PARAMETER, format_args!($($t)*)) };
}
pub(crate) use param_err;

/// `Ok` when `p.kind` and `p.corners` name a kind and a shape.
pub fn check_shape(p: &RidelabParams) -> Result<(), Error> {
    if p.kind_name().is_none() {
        return Err(param_err!(
            "kind: expected 0 passive, 1 smc, 2 hosmc, 3 skyhook or 4 lqr, found {}",
            p.kind
        ));
    }
    if !matches!(p.corners, 1 | 2) {
        return Err(param_err!(
            "corners: expected 1 (quarter car) or 2 (half car), found {}",
            p.corners
        ));
    }
    if p.kind == RIDELAB_KIND_SMC && SWITCHING_NAMES.get(p.switching as usize).is_none() {
        return Err(param_err!(
            "switching: expected 0 sign, 1 sat or 2 sigmoid, found {}",
            p.switching
        ));
    }
    Ok(())
}

/// One `key = value` line of a parameter file.
struct Line<'a> {
    number: usize,
    key: &'a str,
    value: &'a str,
}

fn lines(text: &str) -> impl Iterator<Item = Result<Line<'_>, Error>> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let number = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            return None;
        }
        let Some((key, rest)) = line.split_once('=') else {
            return Some(Err(param_err!(
                "line {number}: expected `key = value`, found `{line}`"
            )));
        };
        // a comment after the value (values hold no `#`)
        let value = rest.split('#').next().unwrap_or("").trim();
        Some(Ok(Line {
            number,
            key: key.trim(),
            value,
        }))
    })
}

fn string_value<'a>(l: &Line<'a>) -> Result<&'a str, Error> {
    l.value
        .strip_prefix('"')
        .and_then(|v| v.strip_suffix('"'))
        .ok_or_else(|| {
            param_err!(
                "line {}: {}: expected a quoted name, found `{}`",
                l.number,
                l.key,
                l.value
            )
        })
}

fn choice(l: &Line<'_>, names: &[&str]) -> Result<u32, Error> {
    let v = string_value(l)?;
    names
        .iter()
        .position(|n| *n == v)
        .map(|i| i as u32)
        .ok_or_else(|| {
            let mut e = param_err!("line {}: {}: expected one of ", l.number, l.key);
            for (i, n) in names.iter().enumerate() {
                let _ = write!(e, "{}\"{n}\"", if i > 0 { ", " } else { "" });
            }
            let _ = write!(e, "; found \"{v}\"");
            e
        })
}

/// Read a parameter file: `model` and `kind` (quoted names), `switching` for `smc`, and
/// every parameter of [`Table::of`] for them (no other key, none twice), one
/// `key = value` per line, `#` comments. Numbers are read exactly (correctly rounded).
pub fn parse(text: &str) -> Result<RidelabParams, Error> {
    let mut p = RidelabParams::default();
    let mut seen_head = [false; 3];
    for l in lines(text) {
        let l = l?;
        let (slot, value) = match l.key {
            "model" => (0, choice(&l, &MODEL_NAMES)? + 1),
            "kind" => (1, choice(&l, &KIND_NAMES)?),
            "switching" => (2, choice(&l, &SWITCHING_NAMES)?),
            _ => continue,
        };
        if seen_head[slot] {
            return Err(param_err!("line {}: {} is given twice", l.number, l.key));
        }
        seen_head[slot] = true;
        match slot {
            0 => p.corners = value,
            1 => p.kind = value,
            _ => p.switching = value,
        }
    }
    for (i, key) in ["model", "kind"].iter().enumerate() {
        if !seen_head[i] {
            return Err(param_err!("{key} is missing"));
        }
    }
    if p.kind == RIDELAB_KIND_SMC && !seen_head[2] {
        return Err(param_err!("switching is missing (kind \"smc\")"));
    }
    check_shape(&p)?;
    let table = Table::of(&p);
    let mut seen = [false; MAX_VARIABLES];
    for l in lines(text) {
        let l = l?;
        match l.key {
            "model" | "kind" => continue,
            "switching" if p.kind == RIDELAB_KIND_SMC => continue,
            _ => {}
        }
        let found = table
            .find(l.key)
            .and_then(|i| table.get(i).map(|v| (i, v)))
            .filter(|(_, v)| !matches!(v.causality, Causality::Input | Causality::Output));
        let Some((i, var)) = found else {
            return Err(param_err!(
                "line {}: unknown key {} for a {} {} controller",
                l.number,
                l.key,
                MODEL_NAMES[p.corners as usize - 1],
                KIND_NAMES[p.kind as usize]
            ));
        };
        if seen[i] {
            return Err(param_err!("line {}: {} is given twice", l.number, l.key));
        }
        seen[i] = true;
        let v: f64 = l.value.parse().map_err(|_| {
            param_err!(
                "line {}: {}: expected a number ({}), found `{}`",
                l.number,
                l.key,
                var.unit,
                l.value
            )
        })?;
        p.set(var.slot, v);
    }
    for (i, v) in table.iter().enumerate() {
        if !matches!(v.causality, Causality::Input | Causality::Output)
            && v.slot != Slot::Switching
            && !seen[i]
        {
            return Err(param_err!("{} is missing ({})", v.name.as_str(), v.unit));
        }
    }
    Ok(p)
}

/// The parameter file of `p` ([`parse`] reads it back to `p`, bit for bit): `comment`
/// lines first (each prefixed `# `), then `model`, `kind`, `switching` (for `smc`) and
/// every parameter with its unit, numbers in shortest round-trip form.
pub fn to_text(p: &RidelabParams, comment: &[&str]) -> Result<String, Error> {
    check_shape(p)?;
    let mut s = String::new();
    for c in comment {
        s.push_str("# ");
        s.push_str(c);
        s.push('\n');
    }
    s.push_str(&format!(
        "model = \"{}\"\nkind = \"{}\"\n",
        MODEL_NAMES[p.corners as usize - 1],
        KIND_NAMES[p.kind as usize]
    ));
    if p.kind == RIDELAB_KIND_SMC {
        s.push_str(&format!(
            "switching = \"{}\"\n",
            SWITCHING_NAMES[p.switching as usize]
        ));
    }
    let mut b = ryu::Buffer::new();
    for v in Table::of(p).iter() {
        if matches!(v.causality, Causality::Input | Causality::Output) || v.is_integer() {
            continue;
        }
        let x = p.get(v.slot).unwrap_or(f64::NAN);
        let shown = if x.is_finite() {
            b.format_finite(x).to_string()
        } else {
            return Err(param_err!(
                "{}: expected a finite number, found {x}",
                v.name.as_str()
            ));
        };
        s.push_str(&format!("{} = {shown}  # {}\n", v.name.as_str(), v.unit));
    }
    Ok(s)
}

/// The FMU's GUID for a parameter file: the first 128 bits of its SHA-256, as
/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` (38 characters), so that an FMU's
/// `modelDescription.xml` and its `resources/` can be checked to belong together.
pub fn guid(text: &str) -> [u8; 38] {
    use sha2::{Digest, Sha256};
    let h = Sha256::digest(text.as_bytes());
    let hex = b"0123456789abcdef";
    let mut g = [0u8; 38];
    g[0] = b'{';
    g[37] = b'}';
    let mut at = 1;
    for (i, byte) in h.iter().take(16).enumerate() {
        if matches!(i, 4 | 6 | 8 | 10) {
            g[at] = b'-';
            at += 1;
        }
        g[at] = hex[usize::from(byte >> 4)];
        g[at + 1] = hex[usize::from(byte & 15)];
        at += 2;
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn every_shape() -> Vec<RidelabParams> {
        let mut out = vec![];
        for corners in [1, 2] {
            for kind in 0..5 {
                for switching in 0..3 {
                    if switching > 0 && kind != RIDELAB_KIND_SMC {
                        continue;
                    }
                    out.push(RidelabParams {
                        kind,
                        corners,
                        switching,
                        ..RidelabParams::default()
                    });
                }
            }
        }
        out
    }

    #[test]
    fn names_are_unique_short_and_their_slots_distinct() {
        for p in every_shape() {
            let t = Table::of(&p);
            assert!(t.len() < MAX_VARIABLES);
            let names: Vec<&str> = t.iter().map(|v| v.name.as_str()).collect();
            for (i, n) in names.iter().enumerate() {
                assert!(n.len() < 31 && !n.is_empty(), "{n}");
                assert_eq!(names.iter().position(|m| m == n), Some(i), "{n} twice");
                assert!(
                    n.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_'),
                    "{n}"
                );
            }
            let slots: Vec<Slot> = t.iter().map(|v| v.slot).collect();
            for (i, s) in slots.iter().enumerate() {
                assert_eq!(slots.iter().position(|m| m == s), Some(i));
            }
        }
        let half_lqr = Table::of(&RidelabParams {
            kind: RIDELAB_KIND_LQR,
            corners: 2,
            ..RidelabParams::default()
        });
        // 8 inputs, 2 outputs, Ts, 16 gains, 64 recovery entries
        assert_eq!(half_lqr.len(), 8 + 2 + 1 + 16 + 64);
        assert_eq!(half_lqr.find("T_theta_zbr"), Some(11 + 16 + 2 * 8 + 4));
        assert_eq!(half_lqr.find("K_rear_theta_dot"), Some(11 + 8 + 3));
    }

    #[test]
    fn text_round_trips_bit_for_bit_for_every_shape() {
        for mut p in every_shape() {
            // distinct awkward values in every field the shape uses
            let t = Table::of(&p);
            for (i, v) in t.iter().enumerate() {
                if v.is_integer() {
                    continue;
                }
                p.set(v.slot, (i as f64 + 0.1) * 1e-7 / 3.0 - 1e-300 * i as f64);
            }
            let text = to_text(&p, &["a comment"]).unwrap();
            let back = parse(&text).unwrap();
            for v in t.iter() {
                if let (Some(a), Some(b)) = (p.get(v.slot), back.get(v.slot)) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{:?}", v.name);
                }
            }
            assert_eq!((back.kind, back.corners), (p.kind, p.corners));
            if p.kind == RIDELAB_KIND_SMC {
                assert_eq!(back.switching, p.switching);
            }
        }
    }

    #[test]
    fn bad_files_are_refused_with_the_line_and_the_key() {
        let ok = "model = \"quarter_car\"\nkind = \"skyhook\"\nsample_time = 0.001\nc_sky = 60\nc_ground = 0\n";
        assert_eq!(parse(ok).unwrap().c_sky, 60.0);
        let cases = [
            (ok.replace("c_ground = 0\n", ""), "c_ground is missing (N.s/m)"),
            (ok.to_string() + "k = 1\n", "line 6: unknown key k for a quarter_car skyhook controller"),
            (ok.to_string() + "c_sky = 1\n", "line 6: c_sky is given twice"),
            (ok.replace("c_sky = 60", "c_sky = sixty"), "line 4: c_sky: expected a number (N.s/m), found `sixty`"),
            (ok.replace("\"skyhook\"", "\"pid\""), "line 2: kind: expected one of \"passive\", \"smc\", \"hosmc\", \"skyhook\", \"lqr\"; found \"pid\""),
            (ok.replace("kind = \"skyhook\"\n", ""), "kind is missing"),
            (ok.replace("c_sky = 60", "c_sky 60"), "line 4: expected `key = value`, found `c_sky 60`"),
            (ok.replace("\"quarter_car\"", "quarter_car"), "line 1: model: expected a quoted name, found `quarter_car`"),
            (ok.replace("skyhook", "smc"), "switching is missing (kind \"smc\")"),
            (ok.to_string() + "ys_meas = 1\n", "line 6: unknown key ys_meas for a quarter_car skyhook controller"),
        ];
        for (text, expect) in cases {
            let e = parse(&text).unwrap_err();
            assert_eq!(e.status, RIDELAB_ERROR_PARAMETER);
            assert_eq!(e.message(), expect);
        }
    }

    #[test]
    fn guid_is_the_hash_in_guid_form() {
        // SHA-256("") = e3b0c442 98fc 1c14 9afb f4c8996fb924 27ae41e4…
        assert_eq!(&guid(""), b"{e3b0c442-98fc-1c14-9afb-f4c8996fb924}");
    }

    #[test]
    fn long_messages_are_cut_at_a_character() {
        let e = param_err!("{}", "é".repeat(200));
        assert_eq!(e.message().len(), 254);
        assert!(e.message().chars().all(|c| c == 'é'));
    }
}
