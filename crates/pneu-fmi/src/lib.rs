//! The FMI 2.0 co-simulation functions (`fmi2Instantiate`, `fmi2DoStep`, ...) of the library
//! inside every FMU pneu exports. Each function checks its pointers, turns the call into a
//! method of [`pneu_fmu::slave::Slave`] (where every check and all the work is), logs an
//! error through the importer's logger with the message that names the variable, and
//! answers `fmi2Error`. A panic never crosses into the importer: it is caught, logged and
//! answered with `fmi2Fatal`.
//!
//! The library reads its bench from the FMU's `resources/` folder (`fmuResourceLocation`) at
//! `fmi2Instantiate`, and refuses a GUID that is not the one its resources give.
// the C boundary: raw pointers from the importer, checked for null before use
#![allow(unsafe_code)]
#![allow(non_snake_case, non_camel_case_types)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use pneu_fmu::slave::{Description, Slave};
use pneu_fmu::variables::Value;

type fmi2Status = c_int;
const OK: fmi2Status = 0;
const DISCARD: fmi2Status = 2;
const ERROR: fmi2Status = 3;
const FATAL: fmi2Status = 4;
type fmi2Component = *mut c_void;
type fmi2FMUstate = *mut c_void;
type fmi2String = *const c_char;
type fmi2Boolean = c_int;
type fmi2ValueReference = c_uint;
const CO_SIMULATION: c_int = 1;

type Logger = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    component_environment: *mut c_void,
}

/// One instance: the slave and what the importer gave to report to it.
struct Component {
    slave: Slave,
    name: CString,
    logger: Option<Logger>,
    env: *mut c_void,
    /// The strings `fmi2GetString` returned last (valid until the next call).
    strings: Vec<CString>,
}

impl Component {
    fn log(&self, status: fmi2Status, message: &str) {
        log_to(self.logger, self.env, &self.name, status, message);
    }

    /// Logs an error result and answers `fmi2Error`.
    fn answer(&self, what: &str, r: Result<(), String>) -> fmi2Status {
        match r {
            Ok(()) => OK,
            Err(e) => {
                self.log(ERROR, &format!("{what}: {e}"));
                ERROR
            }
        }
    }
}

fn log_to(logger: Option<Logger>, env: *mut c_void, name: &CStr, status: fmi2Status, message: &str) {
    let Some(logger) = logger else { return };
    let category: &CStr = if status >= ERROR { c"logStatusError" } else { c"logAll" };
    // the message is the format, its `%` doubled: printf-style loggers (most C importers) print
    // it as it is, and loggers that do not format (FMPy's) read it whole; no argument follows
    let msg = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
    // SAFETY: the importer's logger, called as FMI 2.0 specifies, with a format that has no
    // conversion left
    unsafe { logger(env, name.as_ptr(), status, category.as_ptr(), msg.as_ptr()) };
}

/// Runs `f` on the component behind `c`, catching a panic (answered `fmi2Fatal`).
fn with(c: fmi2Component, f: impl FnOnce(&mut Component) -> fmi2Status) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: `c` came from fmi2Instantiate (a leaked Box<Component>) and is not yet freed;
    // FMI 2.0 forbids concurrent calls on one instance
    let comp = unsafe { &mut *(c as *mut Component) };
    match catch_unwind(AssertUnwindSafe(|| f(comp))) {
        Ok(s) => s,
        Err(_) => {
            comp.log(FATAL, "internal error (a panic in pneu): please report it");
            FATAL
        }
    }
}

/// The slice behind `(ptr, n)`, or `None` for a null pointer with `n > 0`.
///
/// # Safety
/// `ptr` must point to `n` valid elements when it is not null.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if ptr.is_null() {
        return None;
    }
    // SAFETY: the caller's contract
    Some(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// `ptr` must point to `n` writable elements when it is not null.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if ptr.is_null() {
        return None;
    }
    // SAFETY: the caller's contract
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// # Safety
/// `s` must be null or a NUL-terminated string.
unsafe fn string(s: fmi2String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: the caller's contract
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

/// The folder a `file:` URI names (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`), with
/// `%XX` escapes decoded; a plain path is taken as it is.
fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://localhost") {
        r
    } else if let Some(r) = uri.strip_prefix("file://") {
        r
    } else if let Some(r) = uri.strip_prefix("file:") {
        r
    } else {
        uri
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = hex {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let path = String::from_utf8(out).map_err(|_| format!("fmuResourceLocation {uri:?} is not UTF-8"))?;
    if path.is_empty() {
        return Err(format!("fmuResourceLocation {uri:?} names no folder"));
    }
    Ok(PathBuf::from(path))
}

/// `fmi2GetTypesPlatform`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> fmi2String {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: errors are always logged; there are no other categories.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    _on: fmi2Boolean,
    _n: usize,
    _cats: *const fmi2String,
) -> fmi2Status {
    with(c, |_| OK)
}

/// `fmi2Instantiate`: reads the bench from the resources; null (with a logged error) for a
/// model-exchange request, a GUID that is not the resources' or resources it cannot read.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    _logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: null or the importer's callback struct
    let (logger, env) = match unsafe { functions.as_ref() } {
        Some(f) => (f.logger, f.component_environment),
        None => (None, std::ptr::null_mut()),
    };
    // SAFETY: null or NUL-terminated strings, per FMI 2.0
    let (name, guid, location) = unsafe { (string(instance_name), string(guid), string(resource_location)) };
    let name = CString::new(name.unwrap_or_else(|| "pneu".into())).unwrap_or_default();
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Component, String> {
        if fmu_type != CO_SIMULATION {
            return Err("this FMU is for co-simulation only (fmuType = fmi2CoSimulation)".into());
        }
        let location = location.ok_or("no fmuResourceLocation: the library needs its resources folder")?;
        let dir = resource_dir(&location)?;
        let desc = Description::from_resources(&dir)?;
        let want = desc.guid();
        match guid {
            Some(g) if g == want => {}
            g => {
                return Err(format!(
                    "fmuGUID {g:?} is not this FMU's ({want:?}): the model description and the resources differ"
                ));
            }
        }
        Ok(Component { slave: Slave::new(desc), name: name.clone(), logger, env, strings: Vec::new() })
    }));
    match made {
        Ok(Ok(c)) => Box::into_raw(Box::new(c)) as fmi2Component,
        Ok(Err(e)) => {
            log_to(logger, env, &name, ERROR, &format!("fmi2Instantiate: {e}"));
            std::ptr::null_mut()
        }
        Err(_) => {
            log_to(logger, env, &name, FATAL, "fmi2Instantiate: internal error (a panic in pneu)");
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be null or an instance from `fmi2Instantiate`, not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: the Box leaked by fmi2Instantiate
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    with(c, |comp| {
        let stop = (stop_time_defined != 0).then_some(stop_time);
        let r = comp.slave.setup_experiment(start_time, stop);
        comp.answer("fmi2SetupExperiment", r)
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, |comp| {
        let r = comp.slave.enter_initialization();
        comp.answer("fmi2EnterInitializationMode", r)
    })
}

/// `fmi2ExitInitializationMode`: builds and validates the bench from the parameters.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, |comp| {
        let r = comp.slave.exit_initialization();
        comp.answer("fmi2ExitInitializationMode", r)
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with(c, |_| OK)
}

/// `fmi2Reset`: back to the instantiated state, every variable at its start value.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with(c, |comp| {
        comp.slave.reset();
        OK
    })
}

/// Reads `n` variables through `get`, refusing a null array.
fn get_values<T>(
    comp: &mut Component,
    what: &str,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    mut get: impl FnMut(&mut Component, &Value) -> Result<T, String>,
) -> fmi2Status {
    // SAFETY: the importer's arrays of n elements (checked for null)
    let (Some(vr), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_mut(out, n) }) else {
        comp.log(ERROR, &format!("{what}: a null array"));
        return ERROR;
    };
    for (r, o) in vr.iter().zip(out.iter_mut()) {
        let v = match comp.slave.get(*r) {
            Ok(v) => v.clone(),
            Err(e) => {
                comp.log(ERROR, &format!("{what}: {e}"));
                return ERROR;
            }
        };
        match get(comp, &v) {
            Ok(x) => *o = x,
            Err(e) => {
                let name = comp.slave.description().variables[*r as usize].name.clone();
                comp.log(ERROR, &format!("{what}: {name} {e}"));
                return ERROR;
            }
        }
    }
    OK
}

/// Writes `n` variables, refusing a null array; stops at the first refused value.
fn set_values<T: Copy>(
    comp: &mut Component,
    what: &str,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    to_value: impl Fn(T) -> Result<Value, String>,
) -> fmi2Status {
    // SAFETY: the importer's arrays of n elements (checked for null)
    let (Some(vr), Some(values)) = (unsafe { slice(vr, n) }, unsafe { slice(values, n) }) else {
        comp.log(ERROR, &format!("{what}: a null array"));
        return ERROR;
    };
    for (r, x) in vr.iter().zip(values) {
        let r2 = to_value(*x).and_then(|v| comp.slave.set(*r, v));
        if let Err(e) = r2 {
            comp.log(ERROR, &format!("{what}: {e}"));
            return ERROR;
        }
    }
    OK
}

/// `fmi2GetReal`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut f64,
) -> fmi2Status {
    with(c, |comp| {
        get_values(comp, "fmi2GetReal", vr, n, value, |_, v| match v {
            Value::Real(x) => Ok(*x),
            _ => Err("is not a Real".into()),
        })
    })
}

/// `fmi2GetInteger`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut c_int,
) -> fmi2Status {
    with(c, |comp| {
        get_values(comp, "fmi2GetInteger", vr, n, value, |_, v| match v {
            Value::Integer(x) => Ok(*x),
            _ => Err("is not an Integer".into()),
        })
    })
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with(c, |comp| {
        get_values(comp, "fmi2GetBoolean", vr, n, value, |_, v| match v {
            Value::Boolean(x) => Ok(c_int::from(*x)),
            _ => Err("is not a Boolean".into()),
        })
    })
}

/// `fmi2GetString`: the strings stay valid until the next call on this instance.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    with(c, |comp| {
        comp.strings.clear();
        get_values(comp, "fmi2GetString", vr, n, value, |comp, v| match v {
            Value::String(s) => {
                let cs = CString::new(s.as_str()).unwrap_or_default();
                let p = cs.as_ptr();
                comp.strings.push(cs);
                Ok(p)
            }
            _ => Err("is not a String".into()),
        })
    })
}

/// `fmi2SetReal`: a non-finite value, a variable that cannot be set now: `fmi2Error`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const f64,
) -> fmi2Status {
    with(c, |comp| set_values(comp, "fmi2SetReal", vr, n, value, |x| Ok(Value::Real(x))))
}

/// `fmi2SetInteger`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const c_int,
) -> fmi2Status {
    with(c, |comp| set_values(comp, "fmi2SetInteger", vr, n, value, |x| Ok(Value::Integer(x))))
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with(c, |comp| set_values(comp, "fmi2SetBoolean", vr, n, value, |x| Ok(Value::Boolean(x != 0))))
}

/// `fmi2SetString`: the FMUs have no string parameter or input.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    with(c, |comp| {
        set_values(comp, "fmi2SetString", vr, n, value, |s| {
            // SAFETY: the importer's NUL-terminated strings (or null)
            Ok(Value::String(unsafe { string(s) }.unwrap_or_default()))
        })
    })
}

/// `fmi2GetFMUstate`: a copy of the whole instance.
///
/// # Safety
/// `state` must point to a writable `fmi2FMUstate` (null or from an earlier call).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with(c, |comp| {
        if state.is_null() {
            comp.log(ERROR, "fmi2GetFMUstate: a null state pointer");
            return ERROR;
        }
        // SAFETY: checked for null; the importer's slot
        let slot = unsafe { &mut *state };
        let copy = comp.slave.clone();
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(copy)) as fmi2FMUstate;
        } else {
            // SAFETY: a state this library allocated
            unsafe { *(*slot as *mut Slave) = copy };
        }
        OK
    })
}

/// `fmi2SetFMUstate`: restores a copy.
///
/// # Safety
/// `state` must be a state from `fmi2GetFMUstate` of an instance of the same FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with(c, |comp| {
        if state.is_null() {
            comp.log(ERROR, "fmi2SetFMUstate: a null state");
            return ERROR;
        }
        // SAFETY: a state this library allocated
        let saved = unsafe { &*(state as *const Slave) };
        if saved.description().guid() != comp.slave.description().guid() {
            comp.log(ERROR, "fmi2SetFMUstate: the state is another FMU's");
            return ERROR;
        }
        comp.slave = saved.clone();
        OK
    })
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` must be null or point to null or a state from `fmi2GetFMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with(c, |_| {
        if !state.is_null() {
            // SAFETY: checked for null; the importer's slot
            let slot = unsafe { &mut *state };
            if !slot.is_null() {
                // SAFETY: a state this library allocated
                drop(unsafe { Box::from_raw(*slot as *mut Slave) });
                *slot = std::ptr::null_mut();
            }
        }
        OK
    })
}

fn unsupported(c: fmi2Component, what: &str) -> fmi2Status {
    with(c, |comp| {
        comp.log(ERROR, &format!("{what}: not supported by this FMU (see its model description's capability flags)"));
        ERROR
    })
}

/// `fmi2SerializedFMUstateSize`: not supported (`canSerializeFMUstate = false`).
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    _s: fmi2FMUstate,
    _size: *mut usize,
) -> fmi2Status {
    unsupported(c, "fmi2SerializedFMUstateSize")
}

/// `fmi2SerializeFMUstate`: not supported.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    _s: fmi2FMUstate,
    _b: *mut c_char,
    _n: usize,
) -> fmi2Status {
    unsupported(c, "fmi2SerializeFMUstate")
}

/// `fmi2DeSerializeFMUstate`: not supported.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    _b: *const c_char,
    _n: usize,
    _s: *mut fmi2FMUstate,
) -> fmi2Status {
    unsupported(c, "fmi2DeSerializeFMUstate")
}

/// `fmi2GetDirectionalDerivative`: not supported (`providesDirectionalDerivative = false`).
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _u: *const fmi2ValueReference,
    _nu: usize,
    _k: *const fmi2ValueReference,
    _nk: usize,
    _dk: *const f64,
    _du: *mut f64,
) -> fmi2Status {
    unsupported(c, "fmi2GetDirectionalDerivative")
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs = false`).
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _v: *const f64,
) -> fmi2Status {
    unsupported(c, "fmi2SetRealInputDerivatives")
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder = 0`).
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> fmi2Status {
    unsupported(c, "fmi2GetRealOutputDerivatives")
}

/// `fmi2DoStep`: one communication step, run to its end before returning.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: f64, h: f64, _no_set_prior: fmi2Boolean) -> fmi2Status {
    with(c, |comp| {
        let r = comp.slave.do_step(t, h);
        comp.answer("fmi2DoStep", r)
    })
}

/// `fmi2CancelStep`: steps never run asynchronously, so there is none to cancel.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsupported(c, "fmi2CancelStep")
}

/// `fmi2GetStatus`: steps finish before `fmi2DoStep` returns; nothing is pending.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, _kind: c_int, value: *mut fmi2Status) -> fmi2Status {
    with(c, |_| {
        if !value.is_null() {
            // SAFETY: checked for null
            unsafe { *value = OK };
        }
        DISCARD
    })
}

/// `fmi2GetRealStatus`: not supported (no asynchronous steps).
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, _kind: c_int, _value: *mut f64) -> fmi2Status {
    with(c, |_| DISCARD)
}

/// `fmi2GetIntegerStatus`: not supported.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, _kind: c_int, _value: *mut c_int) -> fmi2Status {
    with(c, |_| DISCARD)
}

/// `fmi2GetBooleanStatus`: not supported.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, _kind: c_int, _value: *mut fmi2Boolean) -> fmi2Status {
    with(c, |_| DISCARD)
}

/// `fmi2GetStringStatus`: not supported.
///
/// # Safety
/// The pointers must be null or valid as FMI 2.0 specifies for this function.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, _kind: c_int, _value: *mut fmi2String) -> fmi2Status {
    with(c, |_| DISCARD)
}

#[cfg(test)]
mod tests {
    use super::resource_dir;
    use std::path::PathBuf;

    #[test]
    fn resource_uris_give_their_folder() {
        assert_eq!(resource_dir("file:///tmp/x/resources").unwrap(), PathBuf::from("/tmp/x/resources"));
        assert_eq!(resource_dir("file:/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_dir("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_dir("file:///tmp/a%20b/r").unwrap(), PathBuf::from("/tmp/a b/r"));
        assert_eq!(resource_dir("/plain/path").unwrap(), PathBuf::from("/plain/path"));
        assert!(resource_dir("file://").is_err());
    }
}
