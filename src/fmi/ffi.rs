//! The `extern "C"` FMI 2.0 co-simulation entry points (all 34 of the common and co-simulation
//! interfaces). Every function goes through one helper, [`call`], that null-checks the instance,
//! checks the call against the function's allowed states, catches panics (none crosses the C
//! boundary) and converts the status; the work is done by safe [`Instance`] methods.
//!
//! The host logger is variadic: messages are always passed as the argument of a "%s" format.
#![allow(non_snake_case, non_camel_case_types, clippy::missing_safety_doc)]

use super::instance::{DerivativeError, FmiState, Func, Instance, LogFn, Saved, Status};
use super::variables::{Value, VarType};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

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
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// fmi2CallbackFunctions, laid out as in fmi2FunctionTypes.h.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

const FMI2_COSIMULATION: fmi2Type = 1;
const COMPONENT_MAGIC: u64 = 0x4d454d42_434f4d50;
const STATE_MAGIC: u64 = 0x4d454d42_53544154;

struct Component {
    magic: u64,
    inst: Instance,
    /// Strings handed out by fmi2GetString, valid until the next call.
    strings: Vec<CString>,
}

struct StateBox {
    magic: u64,
    saved: Saved,
}

fn make_logger(
    functions: *const fmi2CallbackFunctions,
    name: &str,
) -> (
    LogFn,
    Option<
        unsafe extern "C" fn(
            fmi2ComponentEnvironment,
            fmi2String,
            fmi2Status,
            fmi2String,
            fmi2String,
            ...
        ),
    >,
    usize,
) {
    let (logger, env) = if functions.is_null() {
        (None, 0usize)
    } else {
        // SAFETY: the host hands a valid callback struct for the lifetime of the instance.
        let f = unsafe { &*functions };
        (f.logger, f.componentEnvironment as usize)
    };
    let cname = CString::new(name.replace('\0', "")).unwrap_or_default();
    let f: LogFn = Box::new(move |status: Status, category: &str, msg: &str| {
        if let Some(log) = logger {
            let cat = CString::new(category.replace('\0', "")).unwrap_or_default();
            let m = CString::new(msg.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the logger is the host's; the message goes as the "%s" argument, never as
            // the format.
            unsafe {
                log(
                    env as fmi2ComponentEnvironment,
                    cname.as_ptr(),
                    status as fmi2Status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    m.as_ptr(),
                )
            };
        }
    });
    (f, logger, env)
}

/// Converts a resource location URI (file:///path, file:/path, file://localhost/path, or a plain
/// path) into a path, percent-decoding it.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = if let Some(r) = uri.strip_prefix("file://localhost/") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file:///") {
        format!("/{r}")
    } else if let Some(r) = uri.strip_prefix("file:/") {
        format!("/{}", r.trim_start_matches('/'))
    } else if uri.starts_with("file:") {
        return Err(format!("unsupported resource URI {uri:?}"));
    } else {
        uri.to_string()
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).unwrap_or("zz");
            if let Ok(b) = u8::from_str_radix(hex, 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let s = String::from_utf8(out).map_err(|_| format!("resource URI {uri:?} is not UTF-8"))?;
    Ok(PathBuf::from(s))
}

unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// The uniform body of every instance function: validate the handle, check the state machine,
/// run `body` without letting a panic escape, return the status.
unsafe fn call(
    c: fmi2Component,
    f: Func,
    fname: &str,
    body: impl FnOnce(&mut Component) -> Status,
) -> fmi2Status {
    if c.is_null() {
        return Status::Error as fmi2Status;
    }
    let comp = &mut *(c as *mut Component);
    if comp.magic != COMPONENT_MAGIC {
        return Status::Error as fmi2Status;
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        if let Err(s) = comp.inst.check_call(f, fname) {
            return s;
        }
        body(comp)
    }));
    match r {
        Ok(s) => s as fmi2Status,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            let _ = catch_unwind(AssertUnwindSafe(|| {
                comp.inst
                    .fail(&format!("{fname}: internal error (panic: {what})"))
            }));
            comp.inst.state = FmiState::Error;
            Status::Error as fmi2Status
        }
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

// ---------------------------------------------------------------- common functions (25)

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, Func::SetDebugLogging, "fmi2SetDebugLogging", |comp| {
        let Some(cats) = slice(categories, nCategories) else {
            return comp.inst.fail("fmi2SetDebugLogging: categories is NULL");
        };
        comp.inst.logging_on = loggingOn != 0;
        for &p in cats {
            let name = cstr(p).unwrap_or("");
            if !super::instance::LOG_CATEGORIES
                .iter()
                .any(|(c, _)| *c == name)
            {
                comp.inst.log(
                    Status::Warning,
                    "logStatusWarning",
                    &format!("fmi2SetDebugLogging: unknown log category {name:?}"),
                );
                return Status::Warning;
            }
        }
        Status::Ok
    })
}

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
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = cstr(instanceName).unwrap_or("").to_string();
        let (log, _, _) = make_logger(functions, &name);
        let fail = |msg: String| {
            log(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut::<c_void>()
        };
        if name.is_empty() {
            return fail("instanceName must be a non-empty string".into());
        }
        if fmuType != FMI2_COSIMULATION {
            return fail(format!(
                "fmuType {fmuType} is not supported: this FMU provides co-simulation (fmi2CoSimulation = 1) only"
            ));
        }
        let Some(guid) = cstr(fmuGUID) else {
            return fail("fmuGUID is NULL".into());
        };
        let Some(uri) = cstr(fmuResourceLocation) else {
            return fail(
                "fmuResourceLocation is NULL: the scene is read from the resources".into(),
            );
        };
        let dir = match resource_path(uri) {
            Ok(d) => d,
            Err(e) => return fail(e),
        };
        let (inst_log, _, _) = make_logger(functions, &name);
        match Instance::new(&name, guid, &dir, inst_log, loggingOn != 0) {
            Ok(inst) => Box::into_raw(Box::new(Component {
                magic: COMPONENT_MAGIC,
                inst,
                strings: Vec::new(),
            })) as fmi2Component,
            Err(e) => fail(e),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let status = call(c, Func::FreeInstance, "fmi2FreeInstance", |_| Status::Ok);
    if status == Status::Ok as fmi2Status {
        let comp = c as *mut Component;
        (*comp).magic = 0;
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(comp))));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    _stopTimeDefined: fmi2Boolean,
    _stopTime: fmi2Real,
) -> fmi2Status {
    call(c, Func::SetupExperiment, "fmi2SetupExperiment", |comp| {
        comp.inst.setup_experiment(startTime)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        Func::EnterInitializationMode,
        "fmi2EnterInitializationMode",
        |comp| comp.inst.enter_initialization_mode(),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        Func::ExitInitializationMode,
        "fmi2ExitInitializationMode",
        |comp| comp.inst.exit_initialization_mode(),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, Func::Terminate, "fmi2Terminate", |comp| {
        comp.inst.terminate()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, Func::Reset, "fmi2Reset", |comp| comp.inst.reset())
}

unsafe fn get_values(
    c: fmi2Component,
    fname: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    ty: VarType,
    mut write: impl FnMut(&mut Component, usize, Value),
    out_null: bool,
) -> fmi2Status {
    call(c, Func::GetValue, fname, |comp| {
        let Some(vrs) = slice(vr, nvr) else {
            return comp.inst.fail(&format!("{fname}: vr is NULL"));
        };
        if out_null && nvr > 0 {
            return comp.inst.fail(&format!("{fname}: value is NULL"));
        }
        match comp.inst.get(vrs, ty) {
            Ok(vals) => {
                for (i, v) in vals.into_iter().enumerate() {
                    write(comp, i, v);
                }
                Status::Ok
            }
            Err(e) => comp.inst.fail(&format!("{fname}: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let out = slice_mut(value, nvr);
    let null = out.is_none();
    let out = out.unwrap_or(&mut []);
    let write = |_: &mut Component, i: usize, v: Value| {
        if let Value::Real(x) = v {
            out[i] = x;
        }
    };
    get_values(c, "fmi2GetReal", vr, nvr, VarType::Real, write, null)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let out = slice_mut(value, nvr);
    let null = out.is_none();
    let out = out.unwrap_or(&mut []);
    let write = |_: &mut Component, i: usize, v: Value| {
        if let Value::Integer(x) = v {
            out[i] = x;
        }
    };
    get_values(c, "fmi2GetInteger", vr, nvr, VarType::Integer, write, null)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let _ = value;
    call(c, Func::GetValue, "fmi2GetBoolean", |comp| {
        if nvr == 0 {
            Status::Ok
        } else if vr.is_null() {
            comp.inst.fail("fmi2GetBoolean: vr is NULL")
        } else {
            comp.inst
                .fail("fmi2GetBoolean: the model has no Boolean variables")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let out = slice_mut(value, nvr);
    let null = out.is_none();
    let out = out.unwrap_or(&mut []);
    get_values(
        c,
        "fmi2GetString",
        vr,
        nvr,
        VarType::String,
        |comp, i, v| {
            if i == 0 {
                comp.strings.clear();
            }
            if let Value::String(s) = v {
                comp.strings
                    .push(CString::new(s.replace('\0', "")).unwrap_or_default());
                out[i] = comp.strings.last().expect("pushed").as_ptr();
            }
        },
        null,
    )
}

unsafe fn set_values(
    c: fmi2Component,
    fname: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    values: Option<Vec<Value>>,
) -> fmi2Status {
    call(c, Func::SetValue, fname, |comp| {
        let Some(vrs) = slice(vr, nvr) else {
            return comp.inst.fail(&format!("{fname}: vr is NULL"));
        };
        let Some(vals) = values else {
            return comp
                .inst
                .fail(&format!("{fname}: value is NULL or not valid UTF-8"));
        };
        match comp.inst.set(vrs, &vals) {
            Ok(()) => Status::Ok,
            Err(e) => comp.inst.fail(&format!("{fname}: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let vals = slice(value, nvr).map(|v| v.iter().map(|x| Value::Real(*x)).collect());
    set_values(c, "fmi2SetReal", vr, nvr, vals)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    let vals = slice(value, nvr).map(|v| v.iter().map(|x| Value::Integer(*x)).collect());
    set_values(c, "fmi2SetInteger", vr, nvr, vals)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let _ = value;
    call(c, Func::SetValue, "fmi2SetBoolean", |comp| {
        if nvr == 0 {
            Status::Ok
        } else if vr.is_null() {
            comp.inst.fail("fmi2SetBoolean: vr is NULL")
        } else {
            comp.inst
                .fail("fmi2SetBoolean: the model has no Boolean variables")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let vals = slice(value, nvr).and_then(|v| {
        v.iter()
            .map(|p| cstr(*p).map(|s| Value::String(s.to_string())))
            .collect::<Option<Vec<_>>>()
    });
    set_values(c, "fmi2SetString", vr, nvr, vals)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    call(c, Func::FmuState, "fmi2GetFMUstate", |comp| {
        if state.is_null() {
            return comp.inst.fail("fmi2GetFMUstate: FMUstate is NULL");
        }
        match comp.inst.save() {
            Ok(saved) => {
                let existing = *state as *mut StateBox;
                if !existing.is_null() && (*existing).magic == STATE_MAGIC {
                    // The host asks to overwrite a state it got before.
                    (*existing).saved = saved;
                } else {
                    *state = Box::into_raw(Box::new(StateBox {
                        magic: STATE_MAGIC,
                        saved,
                    })) as fmi2FMUstate;
                }
                Status::Ok
            }
            Err(e) => comp.inst.fail(&format!("fmi2GetFMUstate: {e}")),
        }
    })
}

unsafe fn state_ref<'a>(s: fmi2FMUstate) -> Option<&'a StateBox> {
    let b = s as *const StateBox;
    (!b.is_null() && (*b).magic == STATE_MAGIC).then(|| &*b)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    call(c, Func::FmuState, "fmi2SetFMUstate", |comp| {
        let Some(b) = state_ref(state) else {
            return comp
                .inst
                .fail("fmi2SetFMUstate: not an FMU state of this FMU");
        };
        match comp.inst.restore(&b.saved) {
            Ok(()) => Status::Ok,
            Err(e) => comp.inst.fail(&format!("fmi2SetFMUstate: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, Func::FmuState, "fmi2FreeFMUstate", |comp| {
        if state.is_null() || (*state).is_null() {
            return Status::Ok;
        }
        if state_ref(*state).is_none() {
            return comp
                .inst
                .fail("fmi2FreeFMUstate: not an FMU state of this FMU");
        }
        let b = *state as *mut StateBox;
        (*b).magic = 0;
        drop(Box::from_raw(b));
        *state = std::ptr::null_mut();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, Func::FmuState, "fmi2SerializedFMUstateSize", |comp| {
        let Some(b) = state_ref(state) else {
            return comp
                .inst
                .fail("fmi2SerializedFMUstateSize: not an FMU state of this FMU");
        };
        if size.is_null() {
            return comp.inst.fail("fmi2SerializedFMUstateSize: size is NULL");
        }
        *size = b.saved.to_bytes().len();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, Func::FmuState, "fmi2SerializeFMUstate", |comp| {
        let Some(b) = state_ref(state) else {
            return comp
                .inst
                .fail("fmi2SerializeFMUstate: not an FMU state of this FMU");
        };
        let bytes = b.saved.to_bytes();
        if bytes.len() != size {
            return comp.inst.fail(&format!(
                "fmi2SerializeFMUstate: size {size} does not match the state size {}",
                bytes.len()
            ));
        }
        let Some(out) = slice_mut(serializedState as *mut u8, size) else {
            return comp
                .inst
                .fail("fmi2SerializeFMUstate: serializedState is NULL");
        };
        out.copy_from_slice(&bytes);
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, Func::FmuState, "fmi2DeSerializeFMUstate", |comp| {
        let Some(bytes) = slice(serializedState as *const u8, size) else {
            return comp
                .inst
                .fail("fmi2DeSerializeFMUstate: serializedState is NULL");
        };
        if state.is_null() {
            return comp.inst.fail("fmi2DeSerializeFMUstate: FMUstate is NULL");
        }
        match Saved::from_bytes(bytes) {
            Ok(saved) => {
                *state = Box::into_raw(Box::new(StateBox {
                    magic: STATE_MAGIC,
                    saved,
                })) as fmi2FMUstate;
                Status::Ok
            }
            Err(e) => comp.inst.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    call(
        c,
        Func::GetDirectionalDerivative,
        "fmi2GetDirectionalDerivative",
        |comp| {
            let fname = "fmi2GetDirectionalDerivative";
            let (Some(unknowns), Some(knowns), Some(dv)) = (
                slice(vUnknown_ref, nUnknown),
                slice(vKnown_ref, nKnown),
                slice(dvKnown, nKnown),
            ) else {
                return comp.inst.fail(&format!(
                    "{fname}: vUnknown_ref, vKnown_ref or dvKnown is NULL"
                ));
            };
            let Some(out) = slice_mut(dvUnknown, nUnknown) else {
                return comp.inst.fail(&format!("{fname}: dvUnknown is NULL"));
            };
            match comp.inst.directional_derivative(unknowns, knowns, dv) {
                Ok(d) => {
                    out.copy_from_slice(&d);
                    Status::Ok
                }
                Err(DerivativeError::BadArgument(e)) => comp.inst.fail(&format!("{fname}: {e}")),
                Err(DerivativeError::NotAvailable(e)) => {
                    comp.inst.log(
                        Status::Discard,
                        "logStatusDiscard",
                        &format!("{fname}: {e}"),
                    );
                    Status::Discard
                }
            }
        },
    )
}

// ---------------------------------------------------------------- co-simulation functions (9)

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    call(
        c,
        Func::SetRealInputDerivatives,
        "fmi2SetRealInputDerivatives",
        |comp| {
            let fname = "fmi2SetRealInputDerivatives";
            let (Some(vrs), Some(orders), Some(vals)) =
                (slice(vr, nvr), slice(order, nvr), slice(value, nvr))
            else {
                return comp
                    .inst
                    .fail(&format!("{fname}: vr, order or value is NULL"));
            };
            match comp.inst.set_input_derivatives(vrs, orders, vals) {
                Ok(()) => Status::Ok,
                Err(e) => comp.inst.fail(&format!("{fname}: {e}")),
            }
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    call(
        c,
        Func::GetRealOutputDerivatives,
        "fmi2GetRealOutputDerivatives",
        |comp| {
            comp.inst
                .fail("fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)")
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    call(c, Func::DoStep, "fmi2DoStep", |comp| {
        comp.inst
            .do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // Steps are synchronous, so there is never a pending step: the state check refuses the call.
    call(c, Func::CancelStep, "fmi2CancelStep", |_| Status::Ok)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call(c, Func::GetStatus, "fmi2GetStatus", |comp| {
        let _ = (s, value);
        comp.inst.log(
            Status::Discard,
            "logStatusDiscard",
            "fmi2GetStatus: steps are synchronous, no status is pending",
        );
        Status::Discard
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, Func::GetStatus, "fmi2GetRealStatus", |comp| {
        const LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
        if value.is_null() {
            return comp.inst.fail("fmi2GetRealStatus: value is NULL");
        }
        if s == LAST_SUCCESSFUL_TIME {
            *value = comp.inst.last_successful_time();
            Status::Ok
        } else {
            comp.inst.log(
                Status::Discard,
                "logStatusDiscard",
                &format!("fmi2GetRealStatus: status kind {s} is not available"),
            );
            Status::Discard
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, Func::GetStatus, "fmi2GetIntegerStatus", |comp| {
        let _ = value;
        comp.inst.log(
            Status::Discard,
            "logStatusDiscard",
            &format!("fmi2GetIntegerStatus: status kind {s} is not available"),
        );
        Status::Discard
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, Func::GetStatus, "fmi2GetBooleanStatus", |comp| {
        const TERMINATED: fmi2StatusKind = 3;
        if value.is_null() {
            return comp.inst.fail("fmi2GetBooleanStatus: value is NULL");
        }
        if s == TERMINATED {
            // A discarded step does not end the simulation: the state is unchanged.
            *value = 0;
            Status::Ok
        } else {
            comp.inst.log(
                Status::Discard,
                "logStatusDiscard",
                &format!("fmi2GetBooleanStatus: status kind {s} is not available"),
            );
            Status::Discard
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, Func::GetStatus, "fmi2GetStringStatus", |comp| {
        let _ = value;
        comp.inst.log(
            Status::Discard,
            "logStatusDiscard",
            &format!("fmi2GetStringStatus: status kind {s} is not available"),
        );
        Status::Discard
    })
}
