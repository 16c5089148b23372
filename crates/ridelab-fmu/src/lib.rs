//! An FMI 2.0 co-simulation slave (docs/model.md §15) over [`ridelab_controller::Controller`]:
//! one generic library, `binaries/linux64/ridelab_fmu.so` in every FMU that `ridelab export`
//! writes, configured at `fmi2Instantiate` by the FMU's `resources/controller.params` (the
//! parameter file of [`ridelab_controller::params`], whose SHA-256 is the FMU's GUID, so a
//! library never runs with another FMU's description).
//!
//! Variables: value reference `i` is the `i`-th variable of
//! [`ridelab_controller::params::Table`] (inputs: the measurements `m_k`; outputs: the
//! commands; parameters: `sample_time` fixed, the gains tunable (a change keeps the
//! super-twisting integral state), the nominal model and the state recovery fixed).
//!
//! Stepping: with `t_k = t_start + k·Ts` the FMU's time after `k` samples,
//! `fmi2DoStep(t_k, h)` with `h = n·Ts` (`n ≥ 1`, both to `10⁻⁶·Ts`) runs the controller
//! `n` times on the inputs set for `t_k` and sets the outputs to the last command, so a
//! master that records after each step sees at `t_{k+1}` the command `c_k`. A master that
//! steps plant and controller side by side (Jacobi, as FMPy) thus closes the loop with one
//! sample of delay: ridelab's loop with `[actuator] delay_samples = 1`.
//!
//! Supported: every FMI 2.0 function of co-simulation; `fmi2GetFMUstate`,
//! `fmi2SetFMUstate`, `fmi2FreeFMUstate` (a copy of the whole state); serialising a state
//! to bytes and back, for every law (the super-twisting controller's integral `v` is part
//! of it). Not supported, each returning `fmi2Error` with a logged message: directional
//! derivatives, input and output derivatives, asynchronous steps (`fmi2CancelStep`,
//! `fmi2GetStatus`). Memory comes from the master's `allocateMemory` and `freeMemory`.

// The FMI 2.0 names and types, as the standard's headers spell them.
#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    clippy::missing_safety_doc
)]

use core::ffi::{c_char, c_int, c_uint, c_void, CStr};
use core::fmt::{self, Write as _};
use std::panic::{catch_unwind, AssertUnwindSafe};

use ridelab_controller::params::{self, Causality, RidelabParams, Slot, Table};
use ridelab_controller::Controller;

/// `fmi2Component`.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean`.
pub type fmi2Boolean = c_int;
/// `fmi2String`.
pub type fmi2String = *const c_char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;
/// `fmi2Status`.
pub type fmi2Status = c_int;
/// `fmi2Type`.
pub type fmi2Type = c_int;
/// `fmi2StatusKind`.
pub type fmi2StatusKind = c_int;

/// `fmi2OK`.
pub const fmi2OK: fmi2Status = 0;
/// `fmi2Warning`.
pub const fmi2Warning: fmi2Status = 1;
/// `fmi2Discard`.
pub const fmi2Discard: fmi2Status = 2;
/// `fmi2Error`.
pub const fmi2Error: fmi2Status = 3;
/// `fmi2Fatal`.
pub const fmi2Fatal: fmi2Status = 4;
/// `fmi2CoSimulation`.
pub const fmi2CoSimulation: fmi2Type = 1;
/// `fmi2LastSuccessfulTime`.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// `logger`.
    pub logger: fmi2CallbackLogger,
    /// `allocateMemory` (`calloc`'s contract).
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory`.
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (asynchronous steps only: unused).
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    /// `componentEnvironment`.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The FMU's modelIdentifier (the library's file name in `binaries/linux64`).
pub const MODEL_IDENTIFIER: &str = "ridelab_fmu";
/// The resource file read at `fmi2Instantiate`.
pub const PARAMS_FILE: &str = "controller.params";
/// The first bytes of a serialised state.
const SERIAL_MAGIC: &[u8; 8] = b"ridelab1";
/// The tolerance on communication points, as a fraction of `Ts`.
pub const TIME_TOLERANCE: f64 = 1e-6;

/// Where an instance is in the FMI 2.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    Error,
}

/// Everything that `fmi2GetFMUstate` saves.
#[derive(Clone, Copy)]
struct State {
    mode: Mode,
    params: RidelabParams,
    controller: Option<Controller>,
    inputs: [f64; 8],
    outputs: [f64; 2],
    start_time: f64,
    /// Samples run since the start.
    k: u64,
}

struct Instance {
    callbacks: fmi2CallbackFunctions,
    name: [u8; 128],
    logging: bool,
    /// The parameters of `resources/`, for `fmi2Reset`.
    start: RidelabParams,
    table: Table,
    state: State,
}

/// A message kept inline and NUL-terminated.
struct Text {
    bytes: [u8; 512],
    len: usize,
}

impl Text {
    fn new() -> Self {
        Self {
            bytes: [0; 512],
            len: 0,
        }
    }
    fn as_ptr(&self) -> *const c_char {
        self.bytes.as_ptr().cast()
    }
}

impl fmt::Write for Text {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &b in s.as_bytes() {
            // keep the last byte for the NUL; a NUL inside would cut the message
            if self.len + 1 < self.bytes.len() && b != 0 {
                self.bytes[self.len] = b;
                self.len += 1;
            }
        }
        Ok(())
    }
}

impl Instance {
    fn time(&self) -> f64 {
        self.state.start_time + self.state.k as f64 * self.state.params.sample_time
    }

    /// Log `args` with `status` (errors and warnings always, other messages when debug
    /// logging is on).
    fn log(&self, status: fmi2Status, args: fmt::Arguments<'_>) {
        if status == fmi2OK && !self.logging {
            return;
        }
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        let mut t = Text::new();
        let _ = t.write_fmt(args);
        let category: &CStr = match status {
            fmi2OK => c"logAll",
            fmi2Warning => c"logStatusWarning",
            _ => c"logStatusError",
        };
        // SAFETY: the master's logger, with NUL-terminated strings; "%s" keeps the message
        // from being read as a format
        unsafe {
            logger(
                self.callbacks.componentEnvironment,
                self.name.as_ptr().cast(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                t.as_ptr(),
            )
        };
    }

    /// Log an error and return `fmi2Error`.
    fn error(&self, args: fmt::Arguments<'_>) -> fmi2Status {
        self.log(fmi2Error, args);
        fmi2Error
    }

    /// `fmi2Error` unless the instance is in one of `modes`.
    fn require(&self, function: &str, modes: &[Mode]) -> Result<(), fmi2Status> {
        if modes.contains(&self.state.mode) {
            Ok(())
        } else {
            Err(self.error(format_args!(
                "{function} is not allowed in the {:?} state",
                self.state.mode
            )))
        }
    }

    fn variable(&self, vr: fmi2ValueReference) -> Result<params::Variable, fmi2Status> {
        self.table
            .get(vr as usize)
            .copied()
            .ok_or_else(|| self.error(format_args!("no variable has the value reference {vr}")))
    }

    fn get_real(&self, vr: fmi2ValueReference) -> Result<f64, fmi2Status> {
        let v = self.variable(vr)?;
        match v.slot {
            Slot::Measurement(i) => Ok(self.state.inputs[i]),
            Slot::Command(i) => Ok(self.state.outputs[i]),
            Slot::Switching => Err(self.error(format_args!(
                "{} is an Enumeration: read it with fmi2GetInteger",
                v.name.as_str()
            ))),
            s => Ok(self.state.params.get(s).unwrap_or(f64::NAN)),
        }
    }

    /// Whether a parameter may be set now; in step mode the controller is rebuilt with
    /// the new value (only laws without a state have tunable parameters).
    fn set_parameter(
        &mut self,
        v: &params::Variable,
        apply: impl FnOnce(&mut RidelabParams),
    ) -> fmi2Status {
        let mut candidate = self.state.params;
        apply(&mut candidate);
        match (self.state.mode, v.causality) {
            (Mode::Instantiated | Mode::Initialization, _) => {
                self.state.params = candidate;
                fmi2OK
            }
            (Mode::Step, Causality::Tunable) => {
                // the new gains take over the integral states (super-twisting)
                let integrals = self.state.controller.as_ref().map(Controller::integrals);
                let built = match (Controller::new(&candidate), integrals) {
                    (Ok(mut c), Some(v)) => c.set_integrals(v).map(|()| c),
                    (built, _) => built,
                };
                match built {
                    Ok(c) => {
                        self.state.params = candidate;
                        self.state.controller = Some(c);
                        fmi2OK
                    }
                    Err(e) => self.error(format_args!("{} refused: {e}", v.name.as_str())),
                }
            }
            _ => self.error(format_args!(
                "{} is a fixed parameter: set it before fmi2ExitInitializationMode",
                v.name.as_str()
            )),
        }
    }

    fn set_real(&mut self, vr: fmi2ValueReference, x: f64) -> fmi2Status {
        let v = match self.variable(vr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        match v.slot {
            Slot::Measurement(i) => {
                if self.state.mode == Mode::Terminated {
                    return self.error(format_args!("inputs cannot be set after fmi2Terminate"));
                }
                self.state.inputs[i] = x;
                fmi2OK
            }
            Slot::Command(_) => self.error(format_args!(
                "{} is an output: it cannot be set",
                v.name.as_str()
            )),
            Slot::Switching => self.error(format_args!(
                "{} is an Enumeration: set it with fmi2SetInteger",
                v.name.as_str()
            )),
            slot => self.set_parameter(&v, |p| {
                p.set(slot, x);
            }),
        }
    }

    fn set_integer(&mut self, vr: fmi2ValueReference, x: fmi2Integer) -> fmi2Status {
        let v = match self.variable(vr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if v.slot != Slot::Switching {
            return self.error(format_args!(
                "{} is a Real: set it with fmi2SetReal",
                v.name.as_str()
            ));
        }
        if !(0..params::SWITCHING_NAMES.len() as fmi2Integer).contains(&x) {
            return self.error(format_args!(
                "switching: expected 0 sign, 1 sat or 2 sigmoid, found {x}"
            ));
        }
        self.set_parameter(&v, |p| p.switching = x as u32)
    }

    /// A block for one `T` from the master's allocator.
    fn allocate<T>(&self) -> Result<*mut T, fmi2Status> {
        let Some(alloc) = self.callbacks.allocateMemory else {
            return Err(self.error(format_args!("allocateMemory is null")));
        };
        // SAFETY: the master's allocator (calloc's contract)
        let p = unsafe { alloc(1, core::mem::size_of::<T>()) }.cast::<T>();
        if p.is_null() || !(p as usize).is_multiple_of(core::mem::align_of::<T>()) {
            return Err(self.error(format_args!("allocateMemory gave no suitable block")));
        }
        Ok(p)
    }

    /// The parameters of the table, in order.
    fn parameters(&self) -> impl Iterator<Item = &params::Variable> {
        self.table
            .iter()
            .filter(|v| !matches!(v.causality, Causality::Input | Causality::Output))
    }

    fn serialized_len(&self) -> usize {
        SERIAL_MAGIC.len() + 8 * (2 + 1 + 8 + 2) + 8 * self.parameters().count() + 8 * 2
    }

    /// `s` as bytes (`out.len()` = [`Self::serialized_len`]): the magic `ridelab1`, then
    /// little-endian the mode and the sample count (u64), the start time, the 8 inputs,
    /// the 2 outputs, every parameter of the table (f64; `switching` as its number) and
    /// the law's 2 integral states (f64, zeros for the laws without one): the law is
    /// rebuilt from these exactly.
    fn serialize(&self, s: &State, out: &mut [u8]) {
        let mut at = 0;
        let mut put = |b: &[u8]| {
            out[at..at + b.len()].copy_from_slice(b);
            at += b.len();
        };
        put(SERIAL_MAGIC);
        put(&(s.mode as u64).to_le_bytes());
        put(&s.k.to_le_bytes());
        put(&s.start_time.to_le_bytes());
        for x in s.inputs.iter().chain(&s.outputs) {
            put(&x.to_le_bytes());
        }
        for v in self.parameters() {
            put(&s.params.get(v.slot).unwrap_or(f64::NAN).to_le_bytes());
        }
        let integrals = s
            .controller
            .as_ref()
            .map_or([0.0; 2], Controller::integrals);
        for v in integrals {
            put(&v.to_le_bytes());
        }
    }

    /// The state of bytes of [`Self::serialize`].
    fn deserialize(&self, bytes: &[u8]) -> Result<State, String> {
        if bytes.len() != self.serialized_len() || !bytes.starts_with(SERIAL_MAGIC) {
            return Err(format!(
                "expected {} bytes of this FMU's serialised state, found {}",
                self.serialized_len(),
                bytes.len()
            ));
        }
        let word = |i: usize| {
            let at = SERIAL_MAGIC.len() + 8 * i;
            u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or([0; 8]))
        };
        let mode = match word(0) {
            0 => Mode::Instantiated,
            1 => Mode::Initialization,
            2 => Mode::Step,
            3 => Mode::Terminated,
            _ => Mode::Error,
        };
        let mut s = fresh_state(&self.start);
        s.mode = mode;
        s.k = word(1);
        s.start_time = f64::from_bits(word(2));
        for (j, x) in s.inputs.iter_mut().chain(s.outputs.iter_mut()).enumerate() {
            *x = f64::from_bits(word(3 + j));
        }
        let count = self.parameters().count();
        for (j, v) in self.parameters().enumerate() {
            let x = f64::from_bits(word(13 + j));
            if v.is_integer() {
                s.params.switching = x as u32;
            } else {
                s.params.set(v.slot, x);
            }
        }
        let integrals = [0, 1].map(|i| f64::from_bits(word(13 + count + i)));
        if matches!(mode, Mode::Step | Mode::Terminated) {
            let mut c = Controller::new(&s.params).map_err(|e| e.to_string())?;
            c.set_integrals(integrals).map_err(|e| e.to_string())?;
            s.controller = Some(c);
        }
        Ok(s)
    }

    fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        if let Err(s) = self.require("fmi2DoStep", &[Mode::Step]) {
            return s;
        }
        let ts = self.state.params.sample_time;
        let tol = TIME_TOLERANCE * ts;
        let now = self.time();
        // (a NaN t is refused too)
        let on_time = (t - now).abs() <= tol;
        if !on_time {
            return self.error(format_args!(
                "fmi2DoStep at t = {t} s: the FMU is at t = {now} s (after {} samples of Ts = {ts} s)",
                self.state.k
            ));
        }
        let n = (h / ts).round();
        let whole = n >= 1.0 && (h - n * ts).abs() <= tol && n < 1e15;
        if !whole {
            return self.error(format_args!(
                "fmi2DoStep with h = {h} s: expected a whole multiple n >= 1 of Ts = {ts} s"
            ));
        }
        let Some(c) = self.state.controller.as_mut() else {
            return self.error(format_args!(
                "no controller (fmi2ExitInitializationMode failed)"
            ));
        };
        let m = c.measurements();
        let u = c.commands();
        let mut out = [0.0; 2];
        for _ in 0..n as u64 {
            if let Err(e) = c.step(&self.state.inputs[..m], &mut out[..u]) {
                return self.error(format_args!("{e}"));
            }
        }
        self.state.outputs = out;
        self.state.k += n as u64;
        fmi2OK
    }
}

/// `f()`, or `fallback` if it panicked (nothing unwinds into the master).
fn guard<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// The instance behind `c`.
///
/// # Safety
/// `c` is null or a live pointer from `fmi2Instantiate`.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    // SAFETY: the master's contract
    unsafe { c.cast::<Instance>().as_mut() }
}

/// Run `f` on the instance `c` under `catch_unwind` (`fmi2Error` for a null `c` or a panic).
unsafe fn with(c: fmi2Component, f: impl FnOnce(&mut Instance) -> fmi2Status) -> fmi2Status {
    match unsafe { instance(c) } {
        Some(i) => guard(fmi2Fatal, || f(i)),
        None => fmi2Error,
    }
}

/// The value references and values of a get or set call as slices.
unsafe fn slices<'a, T>(
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const T,
) -> Option<(&'a [fmi2ValueReference], &'a [T])> {
    if n == 0 {
        return Some((&[], &[]));
    }
    if vr.is_null() || v.is_null() {
        return None;
    }
    // SAFETY: the master gives `n` elements at each
    Some(unsafe {
        (
            core::slice::from_raw_parts(vr, n),
            core::slice::from_raw_parts(v, n),
        )
    })
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// percent-decoded.
fn resource_dir(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // an authority: empty or localhost
        let slash = r.find('/')?;
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &r[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(std::path::PathBuf::from(String::from_utf8(out).ok()?))
}

/// The parameters of the FMU in `resource_uri`, checked against `guid`.
fn load(resource_uri: &str, guid: &str) -> Result<RidelabParams, String> {
    let dir = resource_dir(resource_uri)
        .ok_or_else(|| format!("fmuResourceLocation `{resource_uri}`: expected a file: URI"))?;
    let path = dir.join(PARAMS_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let expected = params::guid(&text);
    let expected = std::str::from_utf8(&expected).unwrap_or("");
    if guid != expected {
        return Err(format!(
            "fmuGUID {guid} is not the GUID {expected} of {}: the FMU's modelDescription.xml and resources/ do not belong together",
            path.display()
        ));
    }
    let p = params::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Controller::new(&p).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(p)
}

fn fresh_state(p: &RidelabParams) -> State {
    State {
        mode: Mode::Instantiated,
        params: *p,
        controller: None,
        inputs: [0.0; 8],
        outputs: [0.0; 2],
        start_time: 0.0,
        k: 0,
    }
}

unsafe fn text<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: a NUL-terminated string from the master
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

// ---------------------------------------------------------------------------------------
// The FMI 2.0 functions

/// `"default"`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `"2.0"`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Debug logging on or off (the categories are those of the modelDescription; errors and
/// warnings are logged whatever is set).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    _nCategories: usize,
    _categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            i.logging = loggingOn != 0;
            fmi2OK
        })
    }
}

/// A new instance of the controller of `resources/controller.params` (null on error,
/// with the reason logged).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: the master's contract
    let Some(callbacks) = (unsafe { functions.as_ref() }).copied() else {
        return core::ptr::null_mut();
    };
    guard(core::ptr::null_mut(), || {
        let mut name = [0u8; 128];
        let given = unsafe { text(instanceName) }.unwrap_or("");
        let n = given.len().min(name.len() - 1);
        name[..n].copy_from_slice(&given.as_bytes()[..n]);
        let mut probe = Instance {
            callbacks,
            name,
            logging: loggingOn != 0,
            start: RidelabParams::default(),
            table: Table::of(&RidelabParams::default()),
            state: fresh_state(&RidelabParams::default()),
        };
        if fmuType != fmi2CoSimulation {
            probe.error(format_args!(
                "this FMU is for co-simulation only (fmuType = 1), found {fmuType}"
            ));
            return core::ptr::null_mut();
        }
        let (Some(guid), Some(uri)) = (unsafe { text(fmuGUID) }, unsafe {
            text(fmuResourceLocation)
        }) else {
            probe.error(format_args!(
                "fmuGUID and fmuResourceLocation must be UTF-8 strings"
            ));
            return core::ptr::null_mut();
        };
        let p = match load(uri, guid) {
            Ok(p) => p,
            Err(e) => {
                probe.error(format_args!("{e}"));
                return core::ptr::null_mut();
            }
        };
        let Some(alloc) = callbacks.allocateMemory else {
            probe.error(format_args!("allocateMemory is null"));
            return core::ptr::null_mut();
        };
        probe.start = p;
        probe.table = Table::of(&p);
        probe.state = fresh_state(&p);
        // SAFETY: the master's allocator (calloc's contract: aligned for any object)
        let mem = unsafe { alloc(1, core::mem::size_of::<Instance>()) }.cast::<Instance>();
        if mem.is_null() || !(mem as usize).is_multiple_of(core::mem::align_of::<Instance>()) {
            probe.error(format_args!("allocateMemory gave no suitable block"));
            return core::ptr::null_mut();
        }
        // SAFETY: a fresh block of the right size and alignment
        unsafe { mem.write(probe) };
        mem.cast()
    })
}

/// Release the instance.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let Some(i) = (unsafe { instance(c) }) else {
        return;
    };
    let free = i.callbacks.freeMemory;
    // SAFETY: written by fmi2Instantiate; Instance holds no resources to drop
    unsafe { core::ptr::drop_in_place(c.cast::<Instance>()) };
    if let Some(free) = free {
        unsafe { free(c) };
    }
}

/// The start time (the samples are at `t_start + k·Ts`); tolerance and stop time are
/// not used.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if let Err(s) = i.require("fmi2SetupExperiment", &[Mode::Instantiated]) {
                return s;
            }
            if !startTime.is_finite() {
                return i.error(format_args!(
                    "startTime: expected a finite time, found {startTime}"
                ));
            }
            i.state.start_time = startTime;
            fmi2OK
        })
    }
}

/// Into initialization mode.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if let Err(s) = i.require("fmi2EnterInitializationMode", &[Mode::Instantiated]) {
                return s;
            }
            i.state.mode = Mode::Initialization;
            fmi2OK
        })
    }
}

/// Build the controller from the parameters as set (an error names the one out of range).
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if let Err(s) = i.require("fmi2ExitInitializationMode", &[Mode::Initialization]) {
                return s;
            }
            match Controller::new(&i.state.params) {
                Ok(ctrl) => {
                    i.state.controller = Some(ctrl);
                    i.state.outputs = [0.0; 2];
                    i.state.k = 0;
                    i.state.mode = Mode::Step;
                    fmi2OK
                }
                Err(e) => {
                    i.state.mode = Mode::Error;
                    i.error(format_args!("the parameters are refused: {e}"))
                }
            }
        })
    }
}

/// End of the simulation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if let Err(s) = i.require("fmi2Terminate", &[Mode::Step]) {
                return s;
            }
            i.state.mode = Mode::Terminated;
            fmi2OK
        })
    }
}

/// Back to the instantiated state with the start values of `resources/`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe {
        with(c, |i| {
            i.state = fresh_state(&i.start);
            fmi2OK
        })
    }
}

/// Real values: inputs, outputs and real parameters.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            let Some((refs, _)) = slices(vr, nvr, value.cast_const()) else {
                return i.error(format_args!("fmi2GetReal: null arrays"));
            };
            // SAFETY: `nvr` writable values (checked non-null by `slices`)
            let out = if nvr == 0 {
                &mut [][..]
            } else {
                core::slice::from_raw_parts_mut(value, nvr)
            };
            for (r, o) in refs.iter().zip(out.iter_mut()) {
                match i.get_real(*r) {
                    Ok(x) => *o = x,
                    Err(s) => return s,
                }
            }
            fmi2OK
        })
    }
}

/// Integer values: `switching` (an Enumeration).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            let Some((refs, _)) = slices(vr, nvr, value.cast_const()) else {
                return i.error(format_args!("fmi2GetInteger: null arrays"));
            };
            let out = if nvr == 0 {
                &mut [][..]
            } else {
                core::slice::from_raw_parts_mut(value, nvr)
            };
            for (r, o) in refs.iter().zip(out.iter_mut()) {
                match i.variable(*r) {
                    Ok(v) if v.slot == Slot::Switching => {
                        *o = i.state.params.switching as fmi2Integer
                    }
                    Ok(v) => {
                        return i.error(format_args!(
                            "{} is a Real: read it with fmi2GetReal",
                            v.name.as_str()
                        ))
                    }
                    Err(s) => return s,
                }
            }
            fmi2OK
        })
    }
}

/// The FMU has no Boolean variables: any value reference is an error.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { with(c, |i| none_of(i, "Boolean", nvr)) }
}

/// The FMU has no String variables: any value reference is an error.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { with(c, |i| none_of(i, "String", nvr)) }
}

fn none_of(i: &Instance, kind: &str, nvr: usize) -> fmi2Status {
    if nvr == 0 {
        fmi2OK
    } else {
        i.error(format_args!("the FMU has no {kind} variables"))
    }
}

/// Set inputs (any time before fmi2Terminate) and parameters (fixed ones before
/// fmi2ExitInitializationMode, tunable ones also between steps).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            let Some((refs, values)) = slices(vr, nvr, value) else {
                return i.error(format_args!("fmi2SetReal: null arrays"));
            };
            for (r, x) in refs.iter().zip(values) {
                let s = i.set_real(*r, *x);
                if s != fmi2OK {
                    return s;
                }
            }
            fmi2OK
        })
    }
}

/// Set `switching` (before fmi2ExitInitializationMode).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            let Some((refs, values)) = slices(vr, nvr, value) else {
                return i.error(format_args!("fmi2SetInteger: null arrays"));
            };
            for (r, x) in refs.iter().zip(values) {
                let s = i.set_integer(*r, *x);
                if s != fmi2OK {
                    return s;
                }
            }
            fmi2OK
        })
    }
}

/// No Boolean variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe { with(c, |i| none_of(i, "Boolean", nvr)) }
}

/// No String variables.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe { with(c, |i| none_of(i, "String", nvr)) }
}

/// A copy of the whole state (reusing `*FMUstate` when it is one already).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if FMUstate.is_null() {
                return i.error(format_args!("fmi2GetFMUstate: FMUstate is null"));
            }
            let mut target = (*FMUstate).cast::<State>();
            if target.is_null() {
                target = match i.allocate::<State>() {
                    Ok(t) => t,
                    Err(s) => return s,
                };
            }
            target.write(i.state);
            *FMUstate = target.cast();
            fmi2OK
        })
    }
}

/// Restore a state of `fmi2GetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with(c, |i| match FMUstate.cast::<State>().as_ref() {
            Some(s) => {
                i.state = *s;
                fmi2OK
            }
            None => i.error(format_args!("fmi2SetFMUstate: FMUstate is null")),
        })
    }
}

/// Release a state of `fmi2GetFMUstate` (and set `*FMUstate` to null).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if FMUstate.is_null() || (*FMUstate).is_null() {
                return fmi2OK;
            }
            if let Some(free) = i.callbacks.freeMemory {
                free(*FMUstate);
            }
            *FMUstate = core::ptr::null_mut();
            fmi2OK
        })
    }
}

fn unsupported(i: &Instance, what: &str) -> fmi2Status {
    i.error(format_args!(
        "{what} is not supported by this FMU (see its modelDescription.xml)"
    ))
}

/// The size of a serialised state (laws without a state of their own; see
/// [`Instance::serialize`]).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if FMUstate.is_null() || size.is_null() {
                return i.error(format_args!("fmi2SerializedFMUstateSize: null pointer"));
            }
            *size = i.serialized_len();
            fmi2OK
        })
    }
}

/// Serialise a state of `fmi2GetFMUstate` into `size` bytes ([`Instance::serialize`]).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            let Some(state) = FMUstate.cast::<State>().as_ref() else {
                return i.error(format_args!("fmi2SerializeFMUstate: FMUstate is null"));
            };
            if serializedState.is_null() || size != i.serialized_len() {
                return i.error(format_args!(
                    "fmi2SerializeFMUstate: expected a buffer of {} bytes, found {size}",
                    i.serialized_len()
                ));
            }
            let out = core::slice::from_raw_parts_mut(serializedState.cast::<u8>(), size);
            i.serialize(state, out);
            fmi2OK
        })
    }
}

/// A state of `fmi2GetFMUstate` from its serialised bytes (into `*FMUstate`, reused when
/// it is one already).
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if serializedState.is_null() || FMUstate.is_null() {
                return i.error(format_args!("fmi2DeSerializeFMUstate: null pointer"));
            }
            let bytes = core::slice::from_raw_parts(serializedState.cast::<u8>(), size);
            let state = match i.deserialize(bytes) {
                Ok(s) => s,
                Err(e) => return i.error(format_args!("fmi2DeSerializeFMUstate: {e}")),
            };
            let mut target = (*FMUstate).cast::<State>();
            if target.is_null() {
                target = match i.allocate::<State>() {
                    Ok(t) => t,
                    Err(s) => return s,
                };
            }
            target.write(state);
            *FMUstate = target.cast();
            fmi2OK
        })
    }
}

/// Not supported (providesDirectionalDerivative = false): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2GetDirectionalDerivative")) }
}

/// Not supported (canInterpolateInputs = false): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2SetRealInputDerivatives")) }
}

/// Not supported (maxOutputDerivativeOrder = 0): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2GetRealOutputDerivatives")) }
}

/// `n = h/Ts` samples from `t_k` on the inputs set for `t_k` (module docs).
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

/// Not supported (canRunAsynchronuously = false): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2CancelStep")) }
}

/// Not supported (steps are never pending): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2GetStatus")) }
}

/// `fmi2LastSuccessfulTime`: the FMU's time `t_k`; other kinds are an error.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if s != fmi2LastSuccessfulTime || value.is_null() {
                return unsupported(i, "fmi2GetRealStatus other than fmi2LastSuccessfulTime");
            }
            *value = i.time();
            fmi2OK
        })
    }
}

/// Not supported (no Integer status): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2GetIntegerStatus")) }
}

/// `fmi2Terminated`: false (the controller never asks to stop); other kinds are an error.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with(c, |i| {
            if s != fmi2Terminated || value.is_null() {
                return unsupported(i, "fmi2GetBooleanStatus other than fmi2Terminated");
            }
            *value = 0;
            fmi2OK
        })
    }
}

/// Not supported (no String status): `fmi2Error`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { with(c, |i| unsupported(i, "fmi2GetStringStatus")) }
}

/// The FMI 2.0 co-simulation functions this library exports (the names of the standard's
/// `fmi2Functions.h` for co-simulation), for tests of the built library.
pub const FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_of_the_usual_forms() {
        for (uri, path) in [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file:/tmp/x/resources/", "/tmp/x/resources/"),
            ("file://localhost/tmp/x", "/tmp/x"),
        ] {
            assert_eq!(
                resource_dir(uri).unwrap(),
                std::path::PathBuf::from(path),
                "{uri}"
            );
        }
        assert!(resource_dir("http://host/x").is_none());
        assert!(resource_dir("file://elsewhere/x").is_none());
        assert!(resource_dir("file:///bad%zz").is_none());
    }
}
