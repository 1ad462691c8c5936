//! Random FMI call sequences through the C entry points, in process, on the rigid and on a small
//! flexible Miura-ori model (quasi-static and dynamic). The oracle is the co-simulation state
//! machine of the FMI 2.0 standard as encoded in `src/fmi/instance.rs` (`allowed_states`, itself
//! checked against the standard's table there): a legal call behaves as documented, an illegal one
//! returns fmi2Error with a logged reason and puts the instance in the error state, and no call
//! panics (a caught panic would be logged as an internal error, which fails the test).
//!
//! The host logger of the standard is variadic; the FMU always calls it with the format "%s" and
//! the message as the one variadic argument, so a six-argument C function receives it unchanged
//! under the x86-64 and AArch64 Linux calling conventions (variadic arguments travel in the
//! same registers as fixed ones there).
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

mod common;
use common::*;
use membrane::fmi::ffi::*;
use membrane::fmi::instance::{allowed_states, FmiState, Func};
use membrane::fmi::model_description::guid;
use membrane::fmi::variables::{get_param, table, Binding, Causality, Value, VarType, Variable};
use membrane::Scene;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{TestCaseError, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;
use std::sync::Mutex;

type Log = Mutex<Vec<(i32, String)>>;

unsafe extern "C" fn record(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    _category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    let log = &*(env as *const Log);
    let fmt = CStr::from_ptr(format).to_string_lossy();
    assert_eq!(fmt, "%s", "the FMU passed a format other than \"%s\"");
    let msg = CStr::from_ptr(message).to_string_lossy().into_owned();
    log.lock().unwrap().push((status, msg));
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Six = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    // SAFETY: see the module comment; the FMU passes exactly one variadic argument.
    let logger = unsafe {
        std::mem::transmute::<
            Six,
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(record)
    };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

fn config(default: u32) -> proptest::test_runner::Config {
    proptest_config(default, 29)
}

// ------------------------------------------------------------------ calls

#[derive(Clone, Copy, Debug)]
enum Vr {
    Input,
    Output(Index),
    Param(Index),
    Unknown(u32),
}

#[derive(Clone, Copy, Debug)]
enum Real {
    /// A fraction of the full load.
    Load(f64),
    Huge,
    HugeNegative,
    Nan,
    Inf,
}

#[derive(Clone, Copy, Debug)]
enum Time {
    Now,
    Wrong,
    Nan,
}

#[derive(Clone, Debug)]
enum Call {
    SetDebugLogging(bool, bool),
    Setup(bool),
    Enter,
    Exit,
    Terminate,
    Reset,
    GetReal(Vr),
    GetInteger(Vr),
    GetString(Vr),
    GetBoolean,
    SetReal(Vr, Real),
    SetInteger(Vr),
    SetString(bool),
    SetBoolean,
    DoStep(Time, f64),
    GetState(usize),
    SetState(usize),
    FreeState(usize),
    Serialize(usize),
    InputDerivative(i32, Real),
    DirectionalDerivative,
    CancelStep,
    GetStatus,
    GetRealStatus(i32),
    GetBooleanStatus(i32),
    NullVr,
}

fn vr() -> impl Strategy<Value = Vr> {
    prop_oneof![
        3 => Just(Vr::Input),
        3 => any::<Index>().prop_map(Vr::Output),
        2 => any::<Index>().prop_map(Vr::Param),
        1 => prop_oneof![Just(0u32), Just(10_000u32), Just(u32::MAX)].prop_map(Vr::Unknown),
    ]
}

fn real() -> impl Strategy<Value = Real> {
    prop_oneof![
        6 => prop::sample::select(vec![0.05, 0.2, 0.5, 1.0, -0.3]).prop_map(Real::Load),
        1 => Just(Real::Huge),
        1 => Just(Real::HugeNegative),
        1 => Just(Real::Nan),
        1 => Just(Real::Inf),
    ]
}

fn call() -> impl Strategy<Value = Call> {
    let h = prop::sample::select(vec![0.01, 0.01, 0.2, 0.0, -0.01, f64::NAN]);
    let time = prop_oneof![8 => Just(Time::Now), 1 => Just(Time::Wrong), 1 => Just(Time::Nan)];
    prop_oneof![
        1 => (any::<bool>(), any::<bool>()).prop_map(|(a, b)| Call::SetDebugLogging(a, b)),
        2 => prop::bool::weighted(0.9).prop_map(Call::Setup),
        3 => Just(Call::Enter),
        3 => Just(Call::Exit),
        1 => Just(Call::Terminate),
        2 => Just(Call::Reset),
        4 => vr().prop_map(Call::GetReal),
        1 => vr().prop_map(Call::GetInteger),
        1 => vr().prop_map(Call::GetString),
        1 => Just(Call::GetBoolean),
        6 => (vr(), real()).prop_map(|(v, r)| Call::SetReal(v, r)),
        1 => vr().prop_map(Call::SetInteger),
        1 => any::<bool>().prop_map(Call::SetString),
        1 => Just(Call::SetBoolean),
        8 => (time, h).prop_map(|(t, h)| Call::DoStep(t, h)),
        2 => (0usize..2).prop_map(Call::GetState),
        2 => (0usize..2).prop_map(Call::SetState),
        1 => (0usize..2).prop_map(Call::FreeState),
        1 => (0usize..2).prop_map(Call::Serialize),
        1 => (prop_oneof![4 => Just(1), 1 => Just(2)], real())
            .prop_map(|(o, r)| Call::InputDerivative(o, r)),
        1 => Just(Call::DirectionalDerivative),
        1 => Just(Call::CancelStep),
        1 => Just(Call::GetStatus),
        1 => prop_oneof![Just(2), Just(0)].prop_map(Call::GetRealStatus),
        1 => prop_oneof![Just(3), Just(1)].prop_map(Call::GetBooleanStatus),
        1 => Just(Call::NullVr),
    ]
}

// ------------------------------------------------------------------ the host and its oracle

const OK: i32 = 0;
const WARNING: i32 = 1;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;

struct Slot {
    state: fmi2FMUstate,
    fmi: FmiState,
    time: f64,
    /// The input held at the save, and ρ where it could be read then.
    input: f64,
    rho: Option<u64>,
}

struct Host<'a> {
    c: fmi2Component,
    vars: &'a [Variable],
    full_load: f64,
    log: &'a Log,
    /// The state the oracle expects the instance to be in.
    state: FmiState,
    /// The FMU time the oracle expects (valid once a model exists).
    time: f64,
    start: f64,
    slots: [Option<Slot>; 2],
    counts: &'a RefCell<BTreeMap<String, usize>>,
    /// Whether the instance holds a model now (built at initialization, by a get of an output
    /// or a state; dropped by fmi2SetupExperiment, a parameter change and fmi2Reset).
    built: bool,
    scene: &'a Scene,
    /// The input and its derivative the next step will use.
    input: f64,
    slope: f64,
}

impl Host<'_> {
    fn pick(&self, v: Vr, want: Option<Causality>) -> u32 {
        let of = |c: Causality| -> Vec<&Variable> {
            self.vars.iter().filter(|x| x.causality == c).collect()
        };
        match v {
            Vr::Input => of(Causality::Input)[0].vr,
            Vr::Output(i) => i.get(&of(want.unwrap_or(Causality::Output))).vr,
            Vr::Param(i) => i.get(&of(Causality::Parameter)).vr,
            Vr::Unknown(u) => u,
        }
    }

    /// ρ's bits, read only where reading is legal in the expected state (an illegal read would
    /// change the state).
    unsafe fn read_rho(&self, state: FmiState) -> Option<u64> {
        if allowed_states(Func::GetValue) & (state as u32) == 0 || !self.built {
            return None;
        }
        let (vr, mut x) = (self.rho(), f64::NAN);
        (fmi2GetReal(self.c, &vr, 1, &mut x) == OK).then_some(x.to_bits())
    }

    fn rho(&self) -> u32 {
        self.vars.iter().find(|v| v.name == "rho").unwrap().vr
    }

    fn var(&self, vr: u32) -> Option<&Variable> {
        self.vars.iter().find(|v| v.vr == vr)
    }

    fn value(&self, r: Real) -> f64 {
        match r {
            Real::Load(f) => f * self.full_load,
            Real::Huge => 1e12,
            Real::HugeNegative => -1e12,
            Real::Nan => f64::NAN,
            Real::Inf => f64::INFINITY,
        }
    }

    /// Runs one call through the C entry points; returns (status, the statuses the oracle
    /// allows, the next state when the call succeeds).
    unsafe fn run(&mut self, call: &Call) -> Result<(), String> {
        let c = self.c;
        let n_log = self.log.lock().unwrap().len();
        let in_state = self.state;
        let (func, status, allowed, next): (Func, i32, Vec<i32>, Option<FmiState>) = match *call {
            Call::SetDebugLogging(on, unknown) => {
                let cat = CString::new(if unknown { "logNothing" } else { "logAll" }).unwrap();
                let cats = [cat.as_ptr()];
                let s = fmi2SetDebugLogging(c, on as c_int, 1, cats.as_ptr());
                (
                    Func::SetDebugLogging,
                    s,
                    vec![if unknown { WARNING } else { OK }],
                    None,
                )
            }
            Call::Setup(finite) => {
                let start = if finite { 0.5 } else { f64::NAN };
                let s = fmi2SetupExperiment(c, 0, 0.0, start, 0, 0.0);
                if s == OK {
                    self.start = start;
                    self.built = false;
                }
                (
                    Func::SetupExperiment,
                    s,
                    vec![if finite { OK } else { ERROR }],
                    None,
                )
            }
            Call::Enter => (
                Func::EnterInitializationMode,
                fmi2EnterInitializationMode(c),
                vec![OK],
                Some(FmiState::InitializationMode),
            ),
            Call::Exit => {
                let s = fmi2ExitInitializationMode(c);
                if s == OK && !self.built {
                    self.time = self.start;
                    self.built = true;
                }
                (
                    Func::ExitInitializationMode,
                    s,
                    vec![OK],
                    Some(FmiState::StepComplete),
                )
            }
            Call::Terminate => (
                Func::Terminate,
                fmi2Terminate(c),
                vec![OK],
                Some(FmiState::Terminated),
            ),
            Call::Reset => {
                let s = fmi2Reset(c);
                if s == OK {
                    self.start = 0.0;
                    self.time = 0.0;
                    self.built = false;
                    self.input = 0.0;
                    self.slope = 0.0;
                }
                (Func::Reset, s, vec![OK], Some(FmiState::Instantiated))
            }
            Call::GetReal(v) => {
                let vr = self.pick(v, None);
                let mut x = f64::NAN;
                let s = fmi2GetReal(c, &vr, 1, &mut x);
                let ok = self.var(vr).is_some_and(|v| v.ty == VarType::Real);
                if s == OK && !x.is_finite() {
                    return Err(format!("fmi2GetReal of vr {vr} gave {x}"));
                }
                if s == OK
                    && matches!(self.var(vr).map(|v| v.causality), Some(Causality::Output))
                    && !self.built
                {
                    self.time = self.start;
                    self.built = true;
                }
                (Func::GetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::GetInteger(v) => {
                let vr = self.pick(v, Some(Causality::Parameter));
                let mut x: c_int = 0;
                let s = fmi2GetInteger(c, &vr, 1, &mut x);
                let ok = self
                    .var(vr)
                    .is_some_and(|v| matches!(v.ty, VarType::Integer | VarType::Enumeration(_)));
                (Func::GetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::GetString(v) => {
                let vr = self.pick(v, Some(Causality::Parameter));
                let mut p: fmi2String = std::ptr::null();
                let s = fmi2GetString(c, &vr, 1, &mut p);
                let ok = self.var(vr).is_some_and(|v| v.ty == VarType::String);
                if s == OK && CStr::from_ptr(p).to_str().is_err() {
                    return Err("fmi2GetString returned a string that is not UTF-8".into());
                }
                (Func::GetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::GetBoolean => {
                let vr = 1;
                let mut b: c_int = 0;
                (
                    Func::GetValue,
                    fmi2GetBoolean(c, &vr, 1, &mut b),
                    vec![ERROR],
                    None,
                )
            }
            Call::SetReal(v, r) => {
                let vr = self.pick(v, None);
                let var = self.var(vr).cloned();
                // A real parameter is set to its own value (always valid): what is checked is
                // the state rule, not the range (the range checks have their own tests).
                let x = match var.as_ref().map(|v| (v.causality, v.binding)) {
                    Some((Causality::Parameter, Binding::Param(k))) => {
                        match get_param(self.scene, k) {
                            Value::Real(x) => x,
                            _ => 1.0,
                        }
                    }
                    _ => self.value(r),
                };
                let s = fmi2SetReal(c, &vr, 1, &x);
                if s == OK
                    && var
                        .as_ref()
                        .is_some_and(|v| v.causality == Causality::Input)
                {
                    self.input = x;
                }
                if s == OK
                    && var
                        .as_ref()
                        .is_some_and(|v| v.causality == Causality::Parameter)
                {
                    self.built = false;
                }
                let ok = match var {
                    Some(v) if v.ty == VarType::Real => match v.causality {
                        Causality::Input => x.is_finite(),
                        Causality::Parameter => matches!(
                            self.state,
                            FmiState::Instantiated | FmiState::InitializationMode
                        ),
                        _ => false,
                    },
                    _ => false,
                };
                (Func::SetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::SetInteger(v) => {
                let vr = self.pick(v, Some(Causality::Parameter));
                let var = self.var(vr).cloned();
                let int_param = var.as_ref().is_some_and(|v| {
                    v.causality == Causality::Parameter
                        && matches!(v.ty, VarType::Integer | VarType::Enumeration(_))
                });
                let cur: c_int = match var.as_ref().map(|v| v.binding) {
                    Some(Binding::Param(k)) => match get_param(self.scene, k) {
                        Value::Integer(i) => i,
                        _ => 1,
                    },
                    _ => 1,
                };
                let s = fmi2SetInteger(c, &vr, 1, &cur);
                if s == OK {
                    self.built = false;
                }
                let ok = int_param
                    && matches!(
                        self.state,
                        FmiState::Instantiated | FmiState::InitializationMode
                    );
                (Func::SetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::SetString(good) => {
                let vr = self
                    .vars
                    .iter()
                    .find(|v| v.ty == VarType::String)
                    .expect("a string parameter")
                    .vr;
                let f = CString::new(if good {
                    "crease_law.csv"
                } else {
                    "../../etc/x"
                })
                .unwrap();
                let p = [f.as_ptr()];
                let s = fmi2SetString(c, &vr, 1, p.as_ptr());
                if s == OK {
                    self.built = false;
                }
                let ok = good
                    && matches!(
                        self.state,
                        FmiState::Instantiated | FmiState::InitializationMode
                    );
                (Func::SetValue, s, vec![if ok { OK } else { ERROR }], None)
            }
            Call::SetBoolean => {
                let (vr, b) = (1, 1);
                (
                    Func::SetValue,
                    fmi2SetBoolean(c, &vr, 1, &b),
                    vec![ERROR],
                    None,
                )
            }
            Call::DoStep(t, h) => {
                let at = match t {
                    Time::Now => self.time,
                    Time::Wrong => self.time + 1.0,
                    Time::Nan => f64::NAN,
                };
                let before = self.read_rho(self.state);
                let s = fmi2DoStep(c, at, h, 1);
                let good = matches!(t, Time::Now) && h > 0.0 && h.is_finite();
                let max = 100.0 * self.full_load;
                let out_of_range =
                    self.input.abs() > max || (self.input + self.slope * h).abs() > max;
                if s == DISCARD {
                    // A discarded step leaves the state as it was.
                    let after = self.read_rho(FmiState::StepFailed);
                    if after != before {
                        return Err(format!(
                            "a discarded step changed rho: {before:?} -> {after:?}"
                        ));
                    }
                }
                if matches!(s, OK | WARNING) {
                    self.input += self.slope * h;
                    self.slope = 0.0;
                    self.time += h;
                    let rho = self.rho();
                    let mut x = f64::NAN;
                    if fmi2GetReal(c, &rho, 1, &mut x) != OK || !x.is_finite() {
                        return Err(format!("after a step the first output is {x}"));
                    }
                }
                *self
                    .counts
                    .borrow_mut()
                    .entry(format!("doStep {s}"))
                    .or_default() += 1;
                // Beyond the validated input range exactly a discard; inside, a step or a discard
                // with a reason (a solve that fails, a limit point).
                let allowed = if !good {
                    vec![ERROR]
                } else if out_of_range {
                    vec![DISCARD]
                } else {
                    vec![OK, WARNING, DISCARD]
                };
                let next = match s {
                    DISCARD => Some(FmiState::StepFailed),
                    _ => None,
                };
                (Func::DoStep, s, allowed, next)
            }
            Call::GetState(k) => {
                let mut st: fmi2FMUstate = self.slots[k]
                    .as_ref()
                    .map_or(std::ptr::null_mut(), |s| s.state);
                let s = fmi2GetFMUstate(c, &mut st);
                if s == OK {
                    if !self.built {
                        self.time = self.start;
                        self.built = true;
                    }
                    let rho = self.read_rho(self.state);
                    self.slots[k] = Some(Slot {
                        state: st,
                        fmi: self.state,
                        time: self.time,
                        input: self.input,
                        rho,
                    });
                }
                (Func::FmuState, s, vec![OK], None)
            }
            Call::SetState(k) => {
                let st = self.slots[k]
                    .as_ref()
                    .map_or(std::ptr::null_mut(), |s| s.state);
                let s = fmi2SetFMUstate(c, st);
                let (allowed, next) = match &self.slots[k] {
                    Some(slot) => {
                        let next = match slot.fmi {
                            FmiState::StepFailed | FmiState::StepCanceled => FmiState::StepComplete,
                            other => other,
                        };
                        if s == OK {
                            self.time = slot.time;
                            self.built = true;
                            self.input = slot.input;
                            self.slope = 0.0;
                            let saved_rho = slot.rho;
                            if let (Some(a), Some(b)) = (saved_rho, self.read_rho(next)) {
                                if a != b {
                                    return Err("a restored state gives another rho".into());
                                }
                            }
                        }
                        (vec![OK], Some(next))
                    }
                    None => (vec![ERROR], None),
                };
                (Func::FmuState, s, allowed, next)
            }
            Call::FreeState(k) => {
                let mut st = self.slots[k]
                    .as_ref()
                    .map_or(std::ptr::null_mut(), |s| s.state);
                let s = fmi2FreeFMUstate(c, &mut st);
                if s == OK {
                    if !st.is_null() {
                        return Err("fmi2FreeFMUstate did not clear the pointer".into());
                    }
                    self.slots[k] = None;
                }
                (Func::FmuState, s, vec![OK], None)
            }
            Call::Serialize(k) => {
                let st = self.slots[k]
                    .as_ref()
                    .map_or(std::ptr::null_mut(), |s| s.state);
                let mut size = 0usize;
                let s = fmi2SerializedFMUstateSize(c, st, &mut size);
                if s != OK {
                    let allowed = if self.slots[k].is_some() { OK } else { ERROR };
                    return self.after(Func::FmuState, in_state, s, &[allowed], None, n_log);
                }
                let mut bytes = vec![0 as c_char; size];
                let s = fmi2SerializeFMUstate(c, st, bytes.as_mut_ptr(), size);
                if s != OK {
                    return Err(format!("fmi2SerializeFMUstate returned {s}"));
                }
                let mut fresh: fmi2FMUstate = std::ptr::null_mut();
                let s = fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut fresh);
                if s == OK {
                    let mut old = st;
                    if fmi2FreeFMUstate(c, &mut old) != OK {
                        return Err("freeing a state failed".into());
                    }
                    self.slots[k].as_mut().unwrap().state = fresh;
                }
                (Func::FmuState, s, vec![OK], None)
            }
            Call::InputDerivative(order, r) => {
                let vr = self.pick(Vr::Input, None);
                let x = self.value(r);
                let s = fmi2SetRealInputDerivatives(c, &vr, 1, &order, &x);
                let ok = order == 1 && x.is_finite();
                if s == OK {
                    self.slope = x;
                }
                (
                    Func::SetRealInputDerivatives,
                    s,
                    vec![if ok { OK } else { ERROR }],
                    None,
                )
            }
            Call::DirectionalDerivative => {
                let (u, k) = (self.rho(), self.pick(Vr::Input, None));
                let (dk, mut du) = (1.0, 0.0);
                let s = fmi2GetDirectionalDerivative(c, &u, 1, &k, 1, &dk, &mut du);
                if s == OK && !du.is_finite() {
                    return Err(format!("drho/dF1 = {du}"));
                }
                // Quasi-static equilibria give dρ/dF1; dynamic mode and unstable states decline
                // with fmi2Discard (logged) and the instance goes on.
                (Func::GetDirectionalDerivative, s, vec![OK, DISCARD], None)
            }
            Call::CancelStep => (Func::CancelStep, fmi2CancelStep(c), vec![ERROR], None),
            Call::GetStatus => {
                let mut v: fmi2Status = 0;
                (
                    Func::GetStatus,
                    fmi2GetStatus(c, 0, &mut v),
                    vec![DISCARD],
                    None,
                )
            }
            Call::GetRealStatus(kind) => {
                let mut v = f64::NAN;
                let s = fmi2GetRealStatus(c, kind, &mut v);
                if s == OK && (v - self.time).abs() > 1e-12 * self.time.abs().max(1.0) {
                    return Err(format!(
                        "last successful time {v}, the host's clock {}",
                        self.time
                    ));
                }
                (
                    Func::GetStatus,
                    s,
                    vec![if kind == 2 { OK } else { DISCARD }],
                    None,
                )
            }
            Call::GetBooleanStatus(kind) => {
                let mut v: c_int = -1;
                let s = fmi2GetBooleanStatus(c, kind, &mut v);
                if s == OK && v != 0 {
                    return Err(format!(
                        "fmi2Terminated status {v}: a step never ends the run"
                    ));
                }
                (
                    Func::GetStatus,
                    s,
                    vec![if kind == 3 { OK } else { DISCARD }],
                    None,
                )
            }
            Call::NullVr => {
                let mut x = 0.0;
                (
                    Func::GetValue,
                    fmi2GetReal(c, std::ptr::null(), 1, &mut x),
                    vec![ERROR],
                    None,
                )
            }
        };
        self.after(func, in_state, status, &allowed, next, n_log)
    }

    /// Checks a status against the oracle and moves the expected state.
    fn after(
        &mut self,
        func: Func,
        in_state: FmiState,
        status: i32,
        allowed: &[i32],
        next: Option<FmiState>,
        n_log: usize,
    ) -> Result<(), String> {
        let log = self.log.lock().unwrap();
        let new: Vec<&(i32, String)> = log[n_log..].iter().collect();
        if let Some((_, m)) = new.iter().find(|(_, m)| m.contains("internal error")) {
            return Err(format!("a panic was caught: {m}"));
        }
        let legal = allowed_states(func) & (in_state as u32) != 0;
        let expect: &[i32] = if legal { allowed } else { &[ERROR] };
        if !expect.contains(&status) {
            return Err(format!(
                "{func:?} in {in_state:?} returned {status}, the oracle allows {expect:?} ({:?})",
                new.last().map(|(_, m)| m)
            ));
        }
        if status >= DISCARD && !new.iter().any(|(s, _)| *s == status) {
            return Err(format!(
                "{func:?} in {in_state:?} returned {status} without logging a reason"
            ));
        }
        drop(log);
        *self
            .counts
            .borrow_mut()
            .entry(if legal { "legal" } else { "illegal" }.into())
            .or_default() += 1;
        if status == ERROR {
            self.state = FmiState::Error;
        } else if let Some(n) = next {
            self.state = n;
        }
        Ok(())
    }
}

fn scene_dir(dir: &Path, flexible: bool, dynamic: bool) -> (Scene, std::path::PathBuf) {
    let res = resources("miura.toml", dir);
    let mut text = std::fs::read_to_string(res.join("scene.toml")).unwrap();
    if flexible {
        text = text
            .replace("fidelity = \"rigid\"", "fidelity = \"flexible\"")
            .replace("[mesh]\nn = 12", "[mesh]\nn = 1");
        assert!(
            text.contains("[mesh]\nn = 1\n"),
            "the scene's [mesh] block moved"
        );
    }
    if dynamic {
        text = text.replace("mode = \"quasistatic\"", "mode = \"dynamic\"");
    }
    std::fs::write(res.join("scene.toml"), &text).unwrap();
    (Scene::from_toml_str(&text).unwrap(), res)
}

fn run_sequences(flexible: bool, dynamic: bool, cases: u32) {
    let dir = tempdir(&format!("seq-{flexible}-{dynamic}"));
    let (scene, res) = scene_dir(&dir, flexible, dynamic);
    let vars = table(&scene);
    let g = CString::new(guid(&scene)).unwrap();
    let uri = CString::new(format!("file://{}", res.display())).unwrap();
    let name = CString::new("sequence").unwrap();
    let counts = RefCell::new(BTreeMap::new());
    let mut runner = TestRunner::new(config(cases));
    // Most sequences start as a host does (setup, initialization) and re-initialize after a reset
    // now and then, so that stepping is reached; the rest start anywhere.
    let strategy = (
        prop::bool::weighted(0.85),
        prop::collection::vec(
            prop_oneof![12 => call().prop_map(|c| vec![c]), 4 => real().prop_map(|r| vec![
                Call::SetReal(Vr::Input, r),
                Call::DoStep(Time::Now, 0.01),
            ]), 1 => Just(vec![
                Call::Reset,
                Call::Setup(true),
                Call::Enter,
                Call::Exit,
            ])],
            1..40,
        ),
    );
    let r = runner.run(&strategy, |(init, groups)| {
        let mut calls = Vec::new();
        if init {
            calls.extend([Call::Setup(true), Call::Enter, Call::Exit]);
        }
        calls.extend(groups.into_iter().flatten());
        let log: Log = Mutex::new(Vec::new());
        let cb = callbacks(&log);
        let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), uri.as_ptr(), &cb, 0, 0) };
        prop_assert!(!c.is_null());
        let mut host = Host {
            c,
            vars: &vars,
            full_load: scene.actuators[0].full_load,
            log: &log,
            state: FmiState::Instantiated,
            time: 0.0,
            start: 0.0,
            slots: [None, None],
            counts: &counts,
            built: false,
            scene: &scene,
            input: 0.0,
            slope: 0.0,
        };
        let mut trace = Vec::new();
        for call in &calls {
            trace.push(format!("{call:?} in {:?}", host.state));
            let r = unsafe { host.run(call) };
            if let Err(e) = r {
                return Err(TestCaseError::fail(format!(
                    "{e}\ncalls:\n  {}",
                    trace.join("\n  ")
                )));
            }
        }
        // Every state frees, in any state but fatal, and the instance frees last.
        for slot in host.slots.iter_mut() {
            if let Some(s) = slot.take() {
                let mut p = s.state;
                prop_assert_eq!(unsafe { fmi2FreeFMUstate(c, &mut p) }, OK);
            }
        }
        unsafe { fmi2FreeInstance(c) };
        Ok(())
    });
    eprintln!(
        "FMI sequences (flexible {flexible}, dynamic {dynamic}): {:?}",
        counts.borrow()
    );
    if let Err(e) = r {
        panic!("{e}");
    }
    let counts = counts.into_inner();
    assert!(counts.get("illegal").copied().unwrap_or(0) > 0);
    assert!(
        counts.get("doStep 0").copied().unwrap_or(0) > 0,
        "no step was taken"
    );
}

#[test]
fn random_call_sequences_rigid_quasistatic() {
    run_sequences(false, false, 256);
}

#[test]
fn random_call_sequences_rigid_dynamic() {
    run_sequences(false, true, 128);
}

#[test]
fn random_call_sequences_flexible_quasistatic() {
    run_sequences(true, false, 48);
}

#[test]
fn random_call_sequences_flexible_dynamic() {
    run_sequences(true, true, 24);
}

// ------------------------------------------------------------------ explicit cases

/// An initialized instance through the C API.
struct Fmu<'a> {
    c: fmi2Component,
    vars: Vec<Variable>,
    log: &'a Log,
    t: f64,
}

impl<'a> Fmu<'a> {
    fn new(scene: &Scene, res: &Path, log: &'a Log, cb: &fmi2CallbackFunctions) -> Fmu<'a> {
        let g = CString::new(guid(scene)).unwrap();
        let uri = CString::new(format!("file://{}", res.display())).unwrap();
        let name = CString::new("explicit").unwrap();
        let c = unsafe { fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), uri.as_ptr(), cb, 0, 0) };
        assert!(!c.is_null());
        let mut f = Fmu {
            c,
            vars: table(scene),
            log,
            t: 0.0,
        };
        f.init();
        f
    }

    fn init(&mut self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), OK);
        }
        self.t = 0.0;
    }

    /// Every output: the real ones as bit patterns, then the Integer ones (the solver's work).
    fn outputs(&self) -> Vec<u64> {
        let of = |ty: VarType| -> Vec<u32> {
            self.vars
                .iter()
                .filter(|v| v.causality == Causality::Output && v.ty == ty)
                .map(|v| v.vr)
                .collect()
        };
        let (reals, ints) = (of(VarType::Real), of(VarType::Integer));
        let mut x = vec![0.0; reals.len()];
        let mut k = vec![0; ints.len()];
        unsafe {
            assert_eq!(
                fmi2GetReal(self.c, reals.as_ptr(), reals.len(), x.as_mut_ptr()),
                OK
            );
            assert_eq!(
                fmi2GetInteger(self.c, ints.as_ptr(), ints.len(), k.as_mut_ptr()),
                OK
            );
        }
        x.iter()
            .map(|v| v.to_bits())
            .chain(k.iter().map(|&i| i as u64))
            .collect()
    }

    fn step(&mut self, u: f64, h: f64) -> i32 {
        let vr = self
            .vars
            .iter()
            .find(|v| v.causality == Causality::Input)
            .unwrap()
            .vr;
        let s = unsafe { fmi2SetReal(self.c, &vr, 1, &u) };
        if s != OK {
            return s;
        }
        let s = unsafe { fmi2DoStep(self.c, self.t, h, 1) };
        if matches!(s, OK | WARNING) {
            self.t += h;
        }
        s
    }

    fn last_log(&self) -> (i32, String) {
        self.log.lock().unwrap().last().cloned().unwrap_or_default()
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Inputs that make no physical sense: finite ones beyond the validated range are discarded with
/// the state unchanged and the reason logged (never fmi2Error); non-finite ones are errors; the
/// instance is usable after fmi2Reset. Rigid and flexible, quasi-static and dynamic.
#[test]
fn nonsense_inputs_are_discarded_or_refused_and_reset_recovers() {
    for (flexible, dynamic) in [(false, false), (false, true), (true, false), (true, true)] {
        let dir = tempdir(&format!("nonsense-{flexible}-{dynamic}"));
        let (scene, res) = scene_dir(&dir, flexible, dynamic);
        let full = scene.actuators[0].full_load;
        let log: Log = Mutex::new(Vec::new());
        let cb = callbacks(&log);
        let mut f = Fmu::new(&scene, &res, &log, &cb);
        // A sudden load presses a flexible crease onto its facets' contact within a
        // millisecond; the dynamic runs start gently.
        let u0 = if dynamic { 0.01 * full } else { 0.2 * full };
        assert_eq!(f.step(u0, 0.01), OK, "{:?}", f.last_log());
        let saved: fmi2FMUstate = {
            let mut s = std::ptr::null_mut();
            assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, OK);
            s
        };
        let before = f.outputs();
        for u in [1e12, -1e12, 101.0 * full, -101.0 * full] {
            let s = f.step(u, 0.01);
            let (ls, msg) = f.last_log();
            assert_eq!(
                s, DISCARD,
                "u = {u} (flexible {flexible}, dynamic {dynamic}): {msg}"
            );
            assert_eq!(ls, DISCARD);
            assert!(
                msg.contains("validated range") && msg.contains(&scene.actuators[0].name),
                "{msg}"
            );
            assert_eq!(f.outputs(), before, "a discarded step changed the outputs");
            // Back to the saved state, and on.
            assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, OK);
            f.t = 0.01;
            assert_eq!(f.outputs(), before);
        }
        // Inside the range, a load far past folding (negative) and a large one: a step or a
        // discard with a reason, never an error.
        for u in [-0.5 * full, -50.0 * full, 20.0 * full, 99.0 * full] {
            let s = f.step(u, 0.01);
            eprintln!(
                "flexible {flexible}, dynamic {dynamic}: input = {:.1} x full load -> status {s}{}",
                u / full,
                if s == DISCARD {
                    format!(" ({})", f.last_log().1)
                } else {
                    String::new()
                }
            );
            assert!(
                matches!(s, OK | WARNING | DISCARD),
                "u = {u}: {s} {:?}",
                f.last_log()
            );
            if s == DISCARD {
                assert_eq!(f.outputs(), before);
                let (_, msg) = f.last_log();
                assert!(!msg.is_empty());
            }
            assert_eq!(unsafe { fmi2SetFMUstate(f.c, saved) }, OK);
            f.t = 0.01;
        }
        for u in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(f.step(u, 0.01), ERROR, "u = {u}");
            assert_eq!(f.last_log().0, ERROR);
            assert_eq!(unsafe { fmi2Reset(f.c) }, OK);
            f.init();
            assert_eq!(f.step(u0, 0.01), OK, "after a reset");
        }
        let mut st = saved;
        assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut st) }, OK);
    }
}

/// fmi2Reset returns an instance to a state whose outputs equal a fresh instance's, bit for bit,
/// at initialization and after the same steps.
#[test]
fn reset_is_a_fresh_instance_bit_for_bit() {
    for (flexible, dynamic) in [(false, false), (false, true), (true, false), (true, true)] {
        let dir = tempdir(&format!("reset-{flexible}-{dynamic}"));
        let (scene, res) = scene_dir(&dir, flexible, dynamic);
        let full = scene.actuators[0].full_load;
        let log: Log = Mutex::new(Vec::new());
        let cb = callbacks(&log);
        let mut used = Fmu::new(&scene, &res, &log, &cb);
        let du = if dynamic { 0.002 * full } else { 0.15 * full };
        for k in 1..=5 {
            let s = used.step(du * k as f64, 0.01);
            assert_eq!(
                s,
                OK,
                "step {k} (flexible {flexible}, dynamic {dynamic}): {:?}",
                used.last_log()
            );
        }
        // Change a parameter on the way (before initialization), then reset.
        assert_eq!(unsafe { fmi2Reset(used.c) }, OK);
        let e = used.vars.iter().find(|v| v.name == "E").unwrap().vr;
        assert_eq!(unsafe { fmi2SetReal(used.c, &e, 1, &1e9) }, OK);
        assert_eq!(unsafe { fmi2Reset(used.c) }, OK);
        used.init();
        let fresh = Fmu::new(&scene, &res, &log, &cb);
        assert_eq!(used.outputs(), fresh.outputs(), "at initialization");
        let mut fresh = fresh;
        for k in 1..=3 {
            let u = du * k as f64;
            assert_eq!(used.step(u, 0.01), OK);
            assert_eq!(fresh.step(u, 0.01), OK);
            assert_eq!(used.outputs(), fresh.outputs(), "after step {k}");
        }
    }
}

/// One instance's whole run: every output's bits after each step.
fn trajectory(scene: &Scene, res: &Path, steps: usize, du: f64) -> Vec<Vec<u64>> {
    let log: Log = Mutex::new(Vec::new());
    let cb = callbacks(&log);
    let mut f = Fmu::new(scene, res, &log, &cb);
    let mut out = vec![f.outputs()];
    for k in 1..=steps {
        assert_eq!(f.step(du * k as f64, 0.01), OK, "{:?}", f.last_log());
        out.push(f.outputs());
    }
    out
}

/// Several flexible instances stepped in parallel threads give bit-identical results to the
/// same instances stepped one after another (no shared mutable state in the library).
#[test]
fn flexible_instances_in_parallel_threads_are_bit_identical_to_sequential() {
    let dir = tempdir("threads");
    // (mesh edit, dynamic, load increment per step as a fraction of the full load)
    let cases: Vec<(bool, f64, &str)> = vec![
        (false, 0.05, "n = 2"),
        (false, 0.08, "n = 1"),
        (true, 0.002, "n = 1"),
        (true, 0.001, "n = 2"),
    ];
    let setups: Vec<(Scene, std::path::PathBuf, f64)> = cases
        .iter()
        .enumerate()
        .map(|(i, (dynamic, frac, mesh))| {
            let (_, res) = scene_dir(&dir.join(i.to_string()), true, *dynamic);
            let text = std::fs::read_to_string(res.join("scene.toml"))
                .unwrap()
                .replace("[mesh]\nn = 1", &format!("[mesh]\n{mesh}"));
            std::fs::write(res.join("scene.toml"), &text).unwrap();
            let scene = Scene::from_toml_str(&text).unwrap();
            let du = frac * scene.actuators[0].full_load;
            (scene, res, du)
        })
        .collect();
    let steps = 6;
    let sequential: Vec<_> = setups
        .iter()
        .map(|(s, r, du)| trajectory(s, r, steps, *du))
        .collect();
    let parallel: Vec<_> = std::thread::scope(|sc| {
        let handles: Vec<_> = setups
            .iter()
            .map(|(s, r, du)| sc.spawn(move || trajectory(s, r, steps, *du)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (a, b)) in sequential.iter().zip(&parallel).enumerate() {
        assert_eq!(a, b, "instance {i} differs between threads and sequence");
        assert_ne!(a[0], a[steps], "instance {i} did not move");
    }
}
