//! The FMI 2.0 co-simulation C interface: the types of the standard's
//! `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h` (written here from the
//! standard's text) and every `fmi2*` function a co-simulation FMU
//! exports. Each function checks its pointers, runs the [`Instance`]
//! method inside `catch_unwind` (a panic becomes fmi2Fatal and a logged
//! message, never an unwind into C) and hands the instance's messages
//! to the master's logger.
//!
//! # Safety
//!
//! Every exported function follows the FMI 2.0 calling rules: `c` is a
//! component returned by [`fmi2Instantiate`] and not yet freed, arrays
//! hold `nvr` elements, strings are NUL-terminated, and calls on one
//! instance are not made from two threads at once.

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use crate::instance::{Instance, Message, Status};
use crate::variables::{Fmu, PART_RESOURCE, SCENARIO_RESOURCE};

/// fmi2Component: the instance handle.
pub type Fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment: the master's pointer handed back to the logger.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// fmi2String.
pub type Fmi2String = *const c_char;
/// fmi2Boolean (fmi2True = 1, fmi2False = 0).
pub type Fmi2Boolean = c_int;
/// fmi2Real.
pub type Fmi2Real = f64;
/// fmi2Integer.
pub type Fmi2Integer = c_int;
/// fmi2ValueReference.
pub type Fmi2ValueReference = c_uint;
/// fmi2Status (an enum: OK, Warning, Discard, Error, Fatal, Pending).
pub type Fmi2Status = c_int;
/// fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1.
pub type Fmi2Type = c_int;
/// fmi2StatusKind: DoStepStatus, PendingStatus, LastSuccessfulTime, Terminated.
pub type Fmi2StatusKind = c_int;
/// fmi2FMUstate (not supported: `canGetAndSetFMUstate = false`).
pub type Fmi2FmuState = *mut c_void;
/// fmi2Byte.
pub type Fmi2Byte = c_char;

/// fmi2CoSimulation.
const CO_SIMULATION: Fmi2Type = 1;
/// fmi2LastSuccessfulTime.
const LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;

/// fmi2CallbackLogger: `(environment, instance name, status, category,
/// message, ...)`, the message a printf format.
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    ...
);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The logger (may be null).
    pub logger: Option<Fmi2CallbackLogger>,
    /// allocateMemory(nobj, size) (unused: the FMU allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory(obj) (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (unused: fmi2DoStep is synchronous).
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    /// Handed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// What the C side keeps: the instance, its name and the master's logger.
struct Component {
    instance: Instance,
    name: CString,
    logger: Option<Fmi2CallbackLogger>,
    environment: Fmi2ComponentEnvironment,
    /// Whether informative messages (events) are logged; errors always are.
    logging: bool,
}

impl Component {
    /// Hand the instance's messages to the logger.
    fn flush(&mut self) {
        for m in self.instance.take_messages() {
            if m.status == Status::Ok && !self.logging {
                continue;
            }
            log(self.logger, self.environment, &self.name, &m);
        }
    }
}

/// Send `m` to `logger` (the text escaped for its printf format).
fn log(
    logger: Option<Fmi2CallbackLogger>,
    environment: Fmi2ComponentEnvironment,
    name: &CStr,
    m: &Message,
) {
    let Some(logger) = logger else { return };
    let text = CString::new(m.text.replace('%', "%%").replace('\0', " ")).unwrap_or_default();
    let category = CString::new(m.category).unwrap_or_default();
    // SAFETY: the master's logger, called with its own environment and
    // NUL-terminated strings that live for the call; the message has no
    // conversion left (every `%` doubled), so no variadic argument is read.
    unsafe {
        logger(
            environment,
            name.as_ptr(),
            m.status as Fmi2Status,
            category.as_ptr(),
            text.as_ptr(),
        );
    }
}

/// Run `f` on the component `c` inside `catch_unwind`, then log its
/// messages. A null component is fmi2Error; a panic fmi2Fatal, logged.
fn with(c: Fmi2Component, f: impl FnOnce(&mut Instance) -> Status) -> Fmi2Status {
    if c.is_null() {
        return Status::Error as Fmi2Status;
    }
    // SAFETY: a non-null `c` is a `Component` boxed by fmi2Instantiate and
    // not yet freed (module Safety), used by one thread at a time.
    let component = unsafe { &mut *c.cast::<Component>() };
    let status = match catch_unwind(AssertUnwindSafe(|| f(&mut component.instance))) {
        Ok(status) => status,
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_string());
            let m = Message {
                status: Status::Fatal,
                category: "logStatusError",
                text: format!("internal error (a bug of auvtrack): {why}"),
            };
            log(component.logger, component.environment, &component.name, &m);
            Status::Fatal
        }
    };
    component.flush();
    status as Fmi2Status
}

/// The `nvr` elements at `p` (empty for `nvr` = 0, whatever `p`).
///
/// # Safety
///
/// `p` points to `nvr` valid elements when `nvr` > 0.
unsafe fn slice<'a, T>(p: *const T, nvr: usize) -> Option<&'a [T]> {
    if nvr == 0 {
        return Some(&[]);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller's promise: `p` holds `nvr` elements.
    Some(unsafe { std::slice::from_raw_parts(p, nvr) })
}

/// As [`slice`], mutable.
///
/// # Safety
///
/// `p` points to `nvr` valid, writable elements when `nvr` > 0.
unsafe fn slice_mut<'a, T>(p: *mut T, nvr: usize) -> Option<&'a mut [T]> {
    if nvr == 0 {
        return Some(&mut []);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: the caller's promise: `p` holds `nvr` writable elements.
    Some(unsafe { std::slice::from_raw_parts_mut(p, nvr) })
}

/// A C string as text (`None` for null or not UTF-8).
///
/// # Safety
///
/// `s` is null or NUL-terminated.
unsafe fn text<'a>(s: Fmi2String) -> Option<&'a str> {
    if s.is_null() {
        return None;
    }
    // SAFETY: the caller's promise: a NUL-terminated string.
    unsafe { CStr::from_ptr(s) }.to_str().ok()
}

/// The folder of a `file:` URI (`file:///a/b`, `file://localhost/a/b`,
/// `file:/a/b`), percent-decoded.
fn folder_of_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = match rest.strip_prefix("//") {
        Some(authority) => &authority[authority.find('/')?..],
        None => rest,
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
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// The instance described by the resources at `location` with `guid`.
fn instantiate(location: &str, guid: &str) -> Result<Instance, String> {
    let folder = folder_of_uri(location)
        .ok_or_else(|| format!("fmuResourceLocation `{location}` is not a file: URI"))?;
    let read = |name: &str| {
        std::fs::read_to_string(folder.join(name))
            .map_err(|e| format!("cannot read {}: {e}", folder.join(name).display()))
    };
    let fmu = Fmu::from_resources(&read(PART_RESOURCE)?, &read(SCENARIO_RESOURCE)?)?;
    if fmu.guid() != guid {
        return Err(format!(
            "the GUID {guid} is not this FMU's {} (modelDescription.xml and resources/ do not belong together)",
            fmu.guid()
        ));
    }
    Ok(Instance::new(fmu))
}

/// fmi2GetTypesPlatform: `"default"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> Fmi2String {
    c"default".as_ptr()
}

/// fmi2GetVersion: `"2.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> Fmi2String {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: a co-simulation instance of the FMU whose resources
/// are at `resource_location`, or null (the reason logged).
///
/// # Safety
///
/// See the module's Safety section; `functions` is null or valid for the
/// instance's lifetime.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(|| {
        // SAFETY: null or the master's callbacks (module Safety).
        let callbacks = unsafe { functions.as_ref() };
        let logger = callbacks.and_then(|f| f.logger);
        let environment = callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment);
        // SAFETY: NUL-terminated strings or null (module Safety).
        let (name, guid, location) =
            unsafe { (text(instance_name), text(guid), text(resource_location)) };
        let name = CString::new(name.unwrap_or("auvtrack")).unwrap_or_default();
        let made = if fmu_type != CO_SIMULATION {
            Err(
                "this FMU is for co-simulation only (fmi2CoSimulation), not model exchange"
                    .to_string(),
            )
        } else {
            match (guid, location) {
                (Some(guid), Some(location)) => instantiate(location, guid),
                _ => Err("fmi2Instantiate needs the GUID and the fmuResourceLocation".to_string()),
            }
        };
        match made {
            Ok(instance) => Box::into_raw(Box::new(Component {
                instance,
                name,
                logger,
                environment,
                logging: logging_on != 0,
            }))
            .cast::<c_void>(),
            Err(text) => {
                let m = Message {
                    status: Status::Error,
                    category: "logStatusError",
                    text: format!("fmi2Instantiate: {text}"),
                };
                log(logger, environment, &name, &m);
                std::ptr::null_mut()
            }
        }
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
///
/// See the module's Safety section; `c` is not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if !c.is_null() {
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate and is
        // freed once (module Safety).
        let component = unsafe { Box::from_raw(c.cast::<Component>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(component)));
    }
}

/// fmi2SetDebugLogging: informative messages on or off (errors are always logged).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    _n_categories: usize,
    _categories: *const Fmi2String,
) -> Fmi2Status {
    if c.is_null() {
        return Status::Error as Fmi2Status;
    }
    // SAFETY: a live component (module Safety).
    unsafe { (*c.cast::<Component>()).logging = logging_on != 0 };
    Status::Ok as Fmi2Status
}

/// fmi2SetupExperiment: the start time must be 0; the stop time is not
/// one (a master may step past the scenario's duration).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: Fmi2Real,
) -> Fmi2Status {
    with(c, |i| i.setup_experiment(start_time))
}

/// fmi2EnterInitializationMode.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, Instance::enter_initialization)
}

/// fmi2ExitInitializationMode: the parameters are validated here.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, Instance::exit_initialization)
}

/// fmi2Terminate.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, Instance::terminate)
}

/// fmi2Reset.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, Instance::reset)
}

/// Get `nvr` values of type Real or Integer (`integer`) into `write`.
fn get_values(
    c: Fmi2Component,
    call: &'static str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    integer: bool,
    mut write: impl FnMut(usize, f64) -> bool,
) -> Fmi2Status {
    with(c, |inst| {
        // SAFETY: `vr` holds `nvr` references (module Safety).
        let Some(refs) = (unsafe { slice(vr, nvr) }) else {
            return inst.error(format!("{call}: null value reference array"));
        };
        for (k, &r) in refs.iter().enumerate() {
            match inst.get(call, r, integer) {
                Ok(x) => {
                    if !write(k, x) {
                        return inst.error(format!("{call}: null value array"));
                    }
                }
                Err(s) => return s,
            }
        }
        Status::Ok
    })
}

/// fmi2GetReal.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: `value` holds `nvr` writable reals (module Safety).
    let mut out = unsafe { slice_mut(value, nvr) };
    get_values(c, "fmi2GetReal", vr, nvr, false, |k, x| {
        out.as_mut().map(|o| o[k] = x).is_some()
    })
}

/// fmi2GetInteger (`end_code`).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: `value` holds `nvr` writable integers (module Safety).
    let mut out = unsafe { slice_mut(value, nvr) };
    get_values(c, "fmi2GetInteger", vr, nvr, true, |k, x| {
        out.as_mut().map(|o| o[k] = x as Fmi2Integer).is_some()
    })
}

/// fmi2SetReal: parameters before initialisation, inputs; a non-finite
/// value is refused (fmi2Error naming the variable).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        // SAFETY: `vr` and `value` hold `nvr` elements (module Safety).
        let (Some(refs), Some(values)) = (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) })
        else {
            return inst.error("fmi2SetReal: null array".to_string());
        };
        for (&r, &x) in refs.iter().zip(values) {
            let s = inst.set(r, x);
            if s != Status::Ok {
                return s;
            }
        }
        Status::Ok
    })
}

/// Refuse `nvr` > 0 values of a type this FMU has no variable of.
fn no_variables(c: Fmi2Component, call: &'static str, nvr: usize) -> Fmi2Status {
    with(c, |inst| {
        if nvr == 0 {
            Status::Ok
        } else {
            inst.error(format!("{call}: this FMU has no variable of this type"))
        }
    })
}

/// fmi2SetInteger: no Integer variable is settable.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Integer,
) -> Fmi2Status {
    no_variables(c, "fmi2SetInteger", nvr)
}

/// fmi2GetBoolean: the FMU has no Boolean variable.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    no_variables(c, "fmi2GetBoolean", nvr)
}

/// fmi2SetBoolean: the FMU has no Boolean variable.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2Boolean,
) -> Fmi2Status {
    no_variables(c, "fmi2SetBoolean", nvr)
}

/// fmi2GetString: the FMU has no String variable.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    no_variables(c, "fmi2GetString", nvr)
}

/// fmi2SetString: the FMU has no String variable.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const Fmi2String,
) -> Fmi2Status {
    no_variables(c, "fmi2SetString", nvr)
}

/// Refuse a capability the model description says the FMU lacks.
fn unsupported(c: Fmi2Component, call: &'static str, why: &str) -> Fmi2Status {
    with(c, |inst| {
        inst.error(format!("{call} is not supported: {why}"))
    })
}

/// fmi2GetFMUstate: not supported (`canGetAndSetFMUstate = false`).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: Fmi2Component,
    _state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsupported(c, "fmi2GetFMUstate", "canGetAndSetFMUstate is false")
}

/// fmi2SetFMUstate: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, _state: Fmi2FmuState) -> Fmi2Status {
    unsupported(c, "fmi2SetFMUstate", "canGetAndSetFMUstate is false")
}

/// fmi2FreeFMUstate: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    _state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsupported(c, "fmi2FreeFMUstate", "canGetAndSetFMUstate is false")
}

/// fmi2SerializedFMUstateSize: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    _state: Fmi2FmuState,
    _size: *mut usize,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2SerializedFMUstateSize",
        "canSerializeFMUstate is false",
    )
}

/// fmi2SerializeFMUstate: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    _state: Fmi2FmuState,
    _bytes: *mut Fmi2Byte,
    _size: usize,
) -> Fmi2Status {
    unsupported(c, "fmi2SerializeFMUstate", "canSerializeFMUstate is false")
}

/// fmi2DeSerializeFMUstate: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    _bytes: *const Fmi2Byte,
    _size: usize,
    _state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2DeSerializeFMUstate",
        "canSerializeFMUstate is false",
    )
}

/// fmi2GetDirectionalDerivative: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknowns: *const Fmi2ValueReference,
    _n_unknowns: usize,
    _knowns: *const Fmi2ValueReference,
    _n_knowns: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetDirectionalDerivative",
        "providesDirectionalDerivative is false",
    )
}

/// fmi2SetRealInputDerivatives: not supported (inputs are held).
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2SetRealInputDerivatives",
        "canInterpolateInputs is false",
    )
}

/// fmi2GetRealOutputDerivatives: not supported.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    unsupported(
        c,
        "fmi2GetRealOutputDerivatives",
        "maxOutputDerivativeOrder is 0",
    )
}

/// fmi2DoStep: a whole number of control periods from the present sample.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    with(c, |i| {
        i.do_step(current_communication_point, communication_step_size)
    })
}

/// fmi2CancelStep: fmi2DoStep never runs asynchronously.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    unsupported(c, "fmi2CancelStep", "fmi2DoStep is synchronous")
}

/// fmi2GetStatus: fmi2DoStep never returns fmi2Pending.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2Status,
) -> Fmi2Status {
    unsupported(c, "fmi2GetStatus", "fmi2DoStep is synchronous")
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime, the FMU's time.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    with(c, |inst| {
        if kind != LAST_SUCCESSFUL_TIME || value.is_null() {
            return inst.error("fmi2GetRealStatus answers fmi2LastSuccessfulTime only".to_string());
        }
        // SAFETY: a non-null, writable real (module Safety).
        unsafe { *value = inst.time() };
        Status::Ok
    })
}

/// fmi2GetIntegerStatus: no integer status.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2Integer,
) -> Fmi2Status {
    unsupported(c, "fmi2GetIntegerStatus", "fmi2DoStep is synchronous")
}

/// fmi2GetBooleanStatus: no boolean status.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2Boolean,
) -> Fmi2Status {
    unsupported(c, "fmi2GetBooleanStatus", "fmi2DoStep is synchronous")
}

/// fmi2GetStringStatus: no string status.
///
/// # Safety
///
/// See the module's Safety section.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    unsupported(c, "fmi2GetStringStatus", "fmi2DoStep is synchronous")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_of_every_form_name_the_folder() {
        let want = PathBuf::from("/tmp/a b/resources");
        for uri in [
            "file:///tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
        ] {
            assert_eq!(folder_of_uri(uri), Some(want.clone()), "{uri}");
        }
        assert_eq!(folder_of_uri("http://host/x"), None);
        assert_eq!(folder_of_uri("file:///bad%2"), None);
    }

    #[test]
    fn a_panic_is_fatal_and_stops_at_the_boundary() {
        let fmu = Fmu::new(
            auvtrack_sim::Scenario::load("paper").unwrap(),
            crate::Part::ClosedLoop,
            auvtrack_sim::ControllerKind::Adrc,
        )
        .unwrap();
        let c = Box::into_raw(Box::new(Component {
            instance: Instance::new(fmu),
            name: CString::new("test").unwrap(),
            logger: None,
            environment: std::ptr::null_mut(),
            logging: true,
        }))
        .cast::<c_void>();
        assert_eq!(with(c, |_| panic!("a bug")), Status::Fatal as Fmi2Status);
        assert_eq!(
            with(std::ptr::null_mut(), |_| Status::Ok),
            Status::Error as Fmi2Status
        );
        // SAFETY: the component boxed above, freed once.
        unsafe { fmi2FreeInstance(c) };
    }
}
