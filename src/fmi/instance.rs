//! One FMU instance: the FMI 2.0 co-simulation state machine as data, parameter and input handling
//! through the variable table, and stepping a [`Model`]. Safe Rust only: the `extern "C"` layer in
//! [`super::ffi`] converts pointers and catches panics, this module never sees either.

use super::model_description::guid;
use super::variables::{
    get_output, get_param, get_work, set_param, table, Binding, Causality, OutputKey, Value,
    VarType, Variable,
};
use crate::scene::Scene;
use crate::simulation::{self, Model, Outputs, State, StepError};
use std::path::{Path, PathBuf};

/// fmi2Status values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// Log categories declared in the model description.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "initialization, steps and state changes"),
    ("logStatusWarning", "warnings"),
    ("logStatusDiscard", "steps that could not be completed"),
    (
        "logStatusError",
        "errors: illegal calls, bad arguments, failed initialization",
    ),
    ("logAll", "everything"),
];

/// States of the FMI 2.0 co-simulation state machine, one bit each so that the allowed states of
/// a function are a mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum FmiState {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    StepCanceled = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
}

/// The functions whose calls the state machine checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValue,
    SetValue,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

const INST: u32 = FmiState::Instantiated as u32;
const INIT: u32 = FmiState::InitializationMode as u32;
const DONE: u32 = FmiState::StepComplete as u32;
const FAIL: u32 = FmiState::StepFailed as u32;
const CANC: u32 = FmiState::StepCanceled as u32;
const TERM: u32 = FmiState::Terminated as u32;
const ERR: u32 = FmiState::Error as u32;

/// Allowed states per function (FMI 2.0 standard, §4.3.1 state machine of a co-simulation slave).
pub const fn allowed_states(f: Func) -> u32 {
    match f {
        Func::SetDebugLogging | Func::FreeInstance | Func::Reset | Func::FmuState => {
            INST | INIT | DONE | FAIL | CANC | TERM | ERR
        }
        Func::SetupExperiment | Func::EnterInitializationMode => INST,
        Func::ExitInitializationMode => INIT,
        Func::Terminate => DONE | FAIL,
        Func::GetValue | Func::GetDirectionalDerivative => INIT | DONE | FAIL | CANC | TERM | ERR,
        Func::SetValue | Func::SetRealInputDerivatives => INST | INIT | DONE,
        Func::GetRealOutputDerivatives => DONE | FAIL | CANC | TERM | ERR,
        Func::DoStep => DONE,
        // Legal only while an asynchronous step is in progress (stepInProgress), which this FMU
        // never has: its steps are synchronous.
        Func::CancelStep => 0,
        Func::GetStatus => DONE | FAIL | CANC | TERM,
    }
}

/// Host logger: (status, category, message).
pub type LogFn = Box<dyn Fn(Status, &str, &str) + Send>;

/// A saved FMU state: everything needed to repeat a step bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    fingerprint: String,
    fmi_state: FmiState,
    /// The inputs held at the save.
    pub inputs: Vec<f64>,
    /// The solver's work of the step before the save (the Integer outputs).
    pub work: simulation::WorkCounts,
    /// The model's state.
    pub model: State,
}

/// FNV-1a, 64 bit: the serialized state's checksum, so that a corrupted byte image (a flipped bit,
/// a torn write) is refused instead of restored as a different state.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Saved {
    const MAGIC: &'static [u8; 8] = b"MEMFMUS4";

    /// The byte image: magic, fingerprint, FMI state, inputs, the solver's work (snaps,
    /// iterations, increments, symmetry_unstable), the model state, and last the FNV-1a
    /// checksum of everything before it.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(Self::MAGIC);
        let fp = self.fingerprint.as_bytes();
        out.extend_from_slice(&(fp.len() as u64).to_le_bytes());
        out.extend_from_slice(fp);
        out.extend_from_slice(&(self.fmi_state as u32 as u64).to_le_bytes());
        out.extend_from_slice(&(self.inputs.len() as u64).to_le_bytes());
        for x in &self.inputs {
            out.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        let w = &self.work;
        for k in [w.snaps, w.iterations, w.increments, w.symmetry_unstable] {
            out.extend_from_slice(&(k as u64).to_le_bytes());
        }
        out.extend_from_slice(&self.model.to_bytes());
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parses a byte image of [`Saved::to_bytes`]; the reason when it is not one.
    pub fn from_bytes(bytes: &[u8]) -> Result<Saved, String> {
        let bad = || "the bytes are not a serialized state of this FMU".to_string();
        let n = bytes.len().checked_sub(8).ok_or_else(bad)?;
        let (b, sum) = bytes.split_at(n);
        if b.get(..8) != Some(Self::MAGIC.as_slice()) {
            return Err(bad());
        }
        if fnv1a(b).to_le_bytes() != sum {
            return Err(
                "the serialized state is corrupted (its checksum does not match its bytes)".into(),
            );
        }
        Self::parse(b).ok_or_else(bad)
    }

    fn parse(b: &[u8]) -> Option<Saved> {
        let word = |i: usize| -> Option<u64> {
            Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?))
        };
        if b.get(..8)? != Self::MAGIC {
            return None;
        }
        let nfp = word(8)? as usize;
        let fp_end = 16usize.checked_add(nfp)?;
        let fingerprint = String::from_utf8(b.get(16..fp_end)?.to_vec()).ok()?;
        let st = word(fp_end)? as u32;
        let fmi_state = [
            FmiState::Instantiated,
            FmiState::InitializationMode,
            FmiState::StepComplete,
            FmiState::StepFailed,
            FmiState::StepCanceled,
            FmiState::Terminated,
            FmiState::Error,
        ]
        .into_iter()
        .find(|s| *s as u32 == st)?;
        let ni = word(fp_end.checked_add(8)?)? as usize;
        let mut p = fp_end.checked_add(16)?;
        let mut inputs = Vec::new();
        for _ in 0..ni {
            inputs.push(f64::from_bits(word(p)?));
            p += 8;
        }
        let count = |i: usize| -> Option<usize> { usize::try_from(word(p + 8 * i)?).ok() };
        let work = simulation::WorkCounts {
            snaps: count(0)?,
            iterations: count(1)?,
            increments: count(2)?,
            symmetry_unstable: count(3).filter(|u| *u <= 1)?,
        };
        p += 32;
        let model = State::from_bytes(b.get(p..)?)?;
        Some(Saved {
            fingerprint,
            fmi_state,
            inputs,
            work,
            model,
        })
    }
}

/// Why fmi2GetDirectionalDerivative gave no derivative.
#[derive(Clone, Debug, PartialEq)]
pub enum DerivativeError {
    /// The arguments (value references, seeds) or the instance's state are wrong: fmi2Error.
    BadArgument(String),
    /// The model has no derivative at this state or in this mode: fmi2Discard, the instance
    /// goes on.
    NotAvailable(String),
}

/// One instance of the FMU.
pub struct Instance {
    pub name: String,
    logger: LogFn,
    pub logging_on: bool,
    pub state: FmiState,
    /// The scene as shipped (for fmi2Reset) and as parameterized now.
    original: Scene,
    scene: Scene,
    scene_dir: PathBuf,
    vars: Vec<Variable>,
    model: Option<Box<dyn Model>>,
    inputs: Vec<f64>,
    /// First derivatives of the inputs for the next fmi2DoStep (fmi2SetRealInputDerivatives);
    /// zero after each completed step, so that without them the input is held.
    slopes: Vec<f64>,
    outputs: Outputs,
    /// The solver's work in the last completed step (zero after initialization; restored with
    /// an FMU state).
    work: simulation::WorkCounts,
    /// A warning of the model's build (`rho_tolerance`) that fmi2ExitInitializationMode returns.
    init_warning: bool,
    start_time: f64,
    last_successful_time: f64,
    /// The ParaView series (parameter `vtk_directory`) and the time of its last frame.
    vtk: Option<(crate::vtk::Series, f64)>,
}

impl Instance {
    /// Reads `scene.toml` from the resources folder and checks the GUID against it.
    pub fn new(
        name: &str,
        guid_given: &str,
        resources: &Path,
        logger: LogFn,
        logging_on: bool,
    ) -> Result<Instance, String> {
        let path = resources.join("scene.toml");
        let scene = Scene::from_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let expected = guid(&scene);
        if guid_given != expected {
            return Err(format!(
                "GUID {guid_given:?} does not match this FMU's model description (expected {expected})"
            ));
        }
        let vars = table(&scene);
        let n_in = scene.actuators.len();
        Ok(Instance {
            name: name.into(),
            logger,
            logging_on,
            state: FmiState::Instantiated,
            original: scene.clone(),
            scene,
            scene_dir: resources.to_path_buf(),
            vars,
            model: None,
            inputs: vec![0.0; n_in],
            slopes: vec![0.0; n_in],
            outputs: Outputs::default(),
            work: simulation::WorkCounts::default(),
            init_warning: false,
            start_time: 0.0,
            last_successful_time: 0.0,
            vtk: None,
        })
    }

    pub fn log(&self, status: Status, category: &str, msg: &str) {
        // Errors and discards always reach the host; the rest only with debug logging on.
        if self.logging_on || status >= Status::Discard {
            (self.logger)(status, category, msg);
        }
    }

    /// Logs an error and enters the error state.
    pub fn fail(&mut self, msg: &str) -> Status {
        self.log(Status::Error, "logStatusError", msg);
        self.state = FmiState::Error;
        Status::Error
    }

    /// Checks that `f` may be called now.
    pub fn check_call(&mut self, f: Func, fname: &str) -> Result<(), Status> {
        if allowed_states(f) & (self.state as u32) == 0 {
            let msg = format!("{fname}: illegal call in state {:?}", self.state);
            return Err(self.fail(&msg));
        }
        Ok(())
    }

    fn ensure_model(&mut self) -> Result<(), String> {
        if self.model.is_none() {
            // The parameters stay as set; `rho_tolerance` chooses the scene the model is built
            // from (the fingerprint of saved states is that of the parameters).
            let (built, note) = simulation::fidelity::apply(&self.scene);
            self.init_warning = note.as_ref().is_some_and(|(warn, _)| *warn);
            if let Some((warn, msg)) = note {
                if warn {
                    self.log(Status::Warning, "logStatusWarning", &msg);
                } else {
                    self.log(Status::Ok, "logEvents", &msg);
                }
            }
            let mut m = simulation::build(&built, &self.scene_dir).map_err(|e| e.to_string())?;
            if let Some(n) = m.build_note() {
                self.init_warning = true;
                self.log(Status::Warning, "logStatusWarning", &n);
            }
            let mut s = m.state().clone();
            s.time = self.start_time;
            m.set_state(s)?;
            self.outputs = m.outputs();
            self.work = simulation::WorkCounts::default();
            self.last_successful_time = self.start_time;
            self.model = Some(m);
            self.vtk = None;
            let dir = self.scene.output.vtk_directory.clone();
            if !dir.is_empty() {
                // Named after the instance, so that instances sharing a directory keep their
                // own series.
                let name: String = self
                    .name
                    .chars()
                    .map(|c| {
                        if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                            c
                        } else {
                            '_'
                        }
                    })
                    .collect();
                let name = if name.is_empty() {
                    self.scene.name.clone()
                } else {
                    name
                };
                match crate::vtk::Series::new(Path::new(&dir), &name) {
                    Ok(series) => {
                        self.vtk = Some((series, f64::NEG_INFINITY));
                        self.write_frame();
                    }
                    Err(e) => self.log(
                        Status::Warning,
                        "logStatusWarning",
                        &format!("vtk_directory {dir:?}: {e}; no ParaView series is written"),
                    ),
                }
            }
        }
        Ok(())
    }

    /// Writes a frame of the ParaView series when one is asked for and `vtk_interval` has
    /// passed since the last; a model without a field, or a failed write, logs a warning and ends
    /// the series (the simulation goes on).
    fn write_frame(&mut self) {
        let (Some((series, last)), Some(model)) = (self.vtk.as_mut(), self.model.as_ref()) else {
            return;
        };
        let t = model.state().time;
        let interval = self.scene.output.vtk_interval;
        if *last > f64::NEG_INFINITY && t - *last < interval * (1.0 - 1e-9) {
            return;
        }
        let result = match model.surface_field(self.scene.output.vtk_subdivisions as usize) {
            None => Err("this fidelity has no field to write (rigid panels)".to_string()),
            Some(f) => series.add(&f, t).map_err(|e| e.to_string()),
        };
        match result {
            Ok(()) => *last = t,
            Err(e) => {
                self.vtk = None;
                self.log(
                    Status::Warning,
                    "logStatusWarning",
                    &format!("vtk_directory: {e}; the ParaView series ends here"),
                );
            }
        }
    }

    fn variable(&self, vr: u32) -> Option<&Variable> {
        self.vars.get((vr as usize).checked_sub(1)?)
    }

    pub fn setup_experiment(&mut self, start: f64) -> Status {
        if !start.is_finite() {
            return self.fail("fmi2SetupExperiment: startTime must be finite");
        }
        self.start_time = start;
        self.model = None;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.state = FmiState::InitializationMode;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(e) = self.ensure_model() {
            return self.fail(&format!("fmi2ExitInitializationMode: {e}"));
        }
        self.state = FmiState::StepComplete;
        self.log(Status::Ok, "logEvents", "initialized: rest state computed");
        if std::mem::take(&mut self.init_warning) {
            return Status::Warning;
        }
        Status::Ok
    }

    pub fn terminate(&mut self) -> Status {
        self.state = FmiState::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        self.scene = self.original.clone();
        self.model = None;
        self.inputs = vec![0.0; self.scene.actuators.len()];
        self.slopes = vec![0.0; self.scene.actuators.len()];
        self.outputs = Outputs::default();
        self.work = simulation::WorkCounts::default();
        self.init_warning = false;
        self.start_time = 0.0;
        self.last_successful_time = 0.0;
        self.state = FmiState::Instantiated;
        Status::Ok
    }

    /// Reads a value of the expected type class.
    fn get_value(&mut self, vr: u32, want: VarType) -> Result<Value, String> {
        let v = self
            .variable(vr)
            .ok_or_else(|| format!("unknown value reference {vr}"))?
            .clone();
        let class_ok = match (v.ty, want) {
            (VarType::Enumeration(_), VarType::Integer) => true,
            (a, b) => a == b,
        };
        if !class_ok {
            return Err(format!("{} (vr {vr}) is not of type {want:?}", v.name));
        }
        Ok(match v.binding {
            Binding::Input(i) => Value::Real(self.inputs[i]),
            Binding::Param(k) => get_param(&self.scene, k),
            Binding::Output(k) => {
                self.ensure_model()?;
                // The element sums of the state on their first read after a step.
                if self.outputs.partial && matches!(k, OutputKey::EStrain | OutputKey::SigmaVmMax) {
                    if let Some(m) = self.model.as_ref() {
                        self.outputs = m.outputs();
                    }
                }
                Value::Real(get_output(&self.outputs, k))
            }
            Binding::Work(k) => {
                self.ensure_model()?;
                Value::Integer(get_work(&self.work, k))
            }
        })
    }

    pub fn get(&mut self, vrs: &[u32], want: VarType) -> Result<Vec<Value>, String> {
        vrs.iter().map(|&vr| self.get_value(vr, want)).collect()
    }

    /// Writes values; all are checked before any is written.
    pub fn set(&mut self, vrs: &[u32], values: &[Value]) -> Result<(), String> {
        let mut scene = self.scene.clone();
        let mut inputs = self.inputs.clone();
        let mut params_changed = false;
        for (&vr, val) in vrs.iter().zip(values) {
            let v = self
                .variable(vr)
                .ok_or_else(|| format!("unknown value reference {vr}"))?
                .clone();
            let type_ok = matches!(
                (v.ty, val),
                (VarType::Real, Value::Real(_))
                    | (
                        VarType::Integer | VarType::Enumeration(_),
                        Value::Integer(_)
                    )
                    | (VarType::String, Value::String(_))
            );
            if !type_ok {
                return Err(format!("{} (vr {vr}) is of type {:?}", v.name, v.ty));
            }
            match (v.causality, v.binding) {
                (Causality::Input, Binding::Input(i)) => {
                    let Value::Real(x) = val else { unreachable!() };
                    if !x.is_finite() {
                        return Err(format!("input {} must be finite, got {x}", v.name));
                    }
                    inputs[i] = *x;
                }
                (Causality::Parameter, Binding::Param(k)) => {
                    if !matches!(
                        self.state,
                        FmiState::Instantiated | FmiState::InitializationMode
                    ) {
                        return Err(format!(
                            "parameter {} has variability fixed: it can only be set before fmi2ExitInitializationMode",
                            v.name
                        ));
                    }
                    if let Value::Real(x) = val {
                        if !x.is_finite() {
                            return Err(format!("parameter {} must be finite, got {x}", v.name));
                        }
                    }
                    set_param(&mut scene, &v.name, k, val)?;
                    params_changed = true;
                }
                _ => {
                    return Err(format!(
                        "{} (vr {vr}) cannot be set: it is an output",
                        v.name
                    ))
                }
            }
        }
        self.inputs = inputs;
        if params_changed {
            self.scene = scene;
            self.model = None;
        }
        Ok(())
    }

    /// Sets first derivatives of inputs (order 1 only); all are checked before any is written.
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), String> {
        let mut slopes = self.slopes.clone();
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = self
                .variable(vr)
                .ok_or_else(|| format!("unknown value reference {vr}"))?;
            let Binding::Input(i) = v.binding else {
                return Err(format!("{} (vr {vr}) is not a real input", v.name));
            };
            if order != 1 {
                return Err(format!(
                    "derivative order {order} of {}: only first derivatives are interpolated",
                    v.name
                ));
            }
            if !x.is_finite() {
                return Err(format!("derivative of {} must be finite, got {x}", v.name));
            }
            slopes[i] = x;
        }
        self.slopes = slopes;
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if !(h > 0.0 && h.is_finite()) {
            return self.fail(&format!(
                "fmi2DoStep: communicationStepSize must be positive and finite, got {h}"
            ));
        }
        let Some(model) = self.model.as_mut() else {
            return self.fail("fmi2DoStep: no model (initialization did not complete)");
        };
        let now = model.state().time;
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            let msg = format!(
                "fmi2DoStep: currentCommunicationPoint {t} does not match the FMU time {now}"
            );
            return self.fail(&msg);
        }
        let end: Vec<f64> = self
            .inputs
            .iter()
            .zip(&self.slopes)
            .map(|(u, d)| u + d * h)
            .collect();
        let range = simulation::check_input_range(&self.scene, &self.inputs)
            .and_then(|()| simulation::check_input_range(&self.scene, &end));
        if let Err(m) = range {
            self.state = FmiState::StepFailed;
            self.log(
                Status::Discard,
                "logStatusDiscard",
                &format!("fmi2DoStep at t = {t}, h = {h}: {m}; the state is unchanged"),
            );
            return Status::Discard;
        }
        let start = model.state().clone();
        let mut result = model.step_ramp(&self.inputs, &self.slopes, h);
        // The outputs of the new state, computed once: for the check below and for the host.
        let mut outputs = None;
        if result.is_ok() {
            // A safety net for states no solver produced (a restored state of garbage numbers):
            // a step that ends in non-finite numbers did not happen.
            let o = model.cheap_outputs();
            let finite = o.state_outputs_finite();
            let what = model.state().non_finite().or((!finite).then_some("output"));
            if let Some(what) = what {
                model.set_state(start).map_err(|e| e.to_string()).ok();
                result = Err(StepError::NotConverged {
                    detail: format!("the step ended in a non-finite {what}"),
                });
            } else {
                outputs = Some(o);
            }
        }
        match result {
            Ok(()) => {
                // The ramp reaches u + du·h at the new communication point.
                for (u, d) in self.inputs.iter_mut().zip(&mut self.slopes) {
                    *u += *d * h;
                    *d = 0.0;
                }
                self.outputs = outputs.unwrap_or_else(|| model.cheap_outputs());
                let work = model.step_work();
                self.work = work.counts();
                self.last_successful_time = model.state().time;
                for snap in &work.snaps {
                    self.log(
                        Status::Ok,
                        "logEvents",
                        &format!(
                            "fmi2DoStep from t = {t}: the structure snapped at input {:.6e} to a neighbouring stable equilibrium, its nodes jumping by up to {:.3e} m",
                            snap.input, snap.jump
                        ),
                    );
                }
                let lost = work.symmetry_events.iter().any(|(_, unstable)| *unstable);
                for &(at, unstable) in &work.symmetry_events {
                    if unstable {
                        self.log(
                            Status::Warning,
                            "logStatusWarning",
                            &format!(
                                "fmi2DoStep from t = {t}: the half model's state at input {at:.6e} is unstable against antisymmetric perturbations: the whole unit leaves the symmetric branch there, and the outputs are of the symmetric branch only while symmetry_unstable = 1 (set half_model = 0 for the whole unit)"
                            ),
                        );
                    } else {
                        self.log(
                            Status::Ok,
                            "logEvents",
                            &format!(
                                "fmi2DoStep from t = {t}: the half model's state at input {at:.6e} is stable against antisymmetric perturbations again (symmetry_unstable = 0): on the shipped meshes the whole unit was measured to come back to the symmetric branch"
                            ),
                        );
                    }
                }
                self.write_frame();
                // Numerical energy creation beyond 0.1% of the work flags an unstable
                // integration (flexible dynamics): say so, the step itself stands.
                let o = &self.outputs;
                if o.e_num < -1e-3 * o.w_ext.abs().max(f64::MIN_POSITIVE) {
                    self.log(
                        Status::Warning,
                        "logStatusWarning",
                        &format!(
                            "t = {}: the integrator created energy: E_num = {:.3e} J against W_ext = {:.3e} J (tighten integrator_tolerance or lower spectral_radius)",
                            self.last_successful_time, o.e_num, o.w_ext
                        ),
                    );
                    return Status::Warning;
                }
                if lost {
                    Status::Warning
                } else {
                    Status::Ok
                }
            }
            Err(StepError::BadArgument(m)) => self.fail(&format!("fmi2DoStep: {m}")),
            Err(e) => {
                self.state = FmiState::StepFailed;
                self.log(
                    Status::Discard,
                    "logStatusDiscard",
                    &format!("fmi2DoStep at t = {t}, h = {h}: {e}; the state is unchanged"),
                );
                Status::Discard
            }
        }
    }

    /// fmi2GetDirectionalDerivative: d(unknowns) = ∂unknowns/∂knowns · dv, the unknowns outputs
    /// and the knowns inputs, at the present state (quasi-static: the derivatives of the
    /// equilibrium's outputs with respect to the inputs held; see
    /// [`Model::output_derivatives`]).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv: &[f64],
    ) -> Result<Vec<f64>, DerivativeError> {
        use DerivativeError::{BadArgument, NotAvailable};
        let mut du = vec![0.0; self.scene.actuators.len()];
        for (&vr, &d) in knowns.iter().zip(dv) {
            let v = self
                .variable(vr)
                .ok_or_else(|| BadArgument(format!("unknown value reference {vr}")))?;
            let Binding::Input(i) = v.binding else {
                return Err(BadArgument(format!(
                    "{} (vr {vr}) is not an input: the knowns must be inputs",
                    v.name
                )));
            };
            if !d.is_finite() {
                return Err(BadArgument(format!(
                    "the seed of {} must be finite, got {d}",
                    v.name
                )));
            }
            du[i] += d;
        }
        let keys = unknowns
            .iter()
            .map(|&vr| {
                let v = self
                    .variable(vr)
                    .ok_or_else(|| BadArgument(format!("unknown value reference {vr}")))?;
                match v.binding {
                    Binding::Output(k) => Ok(k),
                    Binding::Work(_) => Err(BadArgument(format!(
                        "{} (vr {vr}) is an Integer output: derivatives are of Real outputs",
                        v.name
                    ))),
                    _ => Err(BadArgument(format!(
                        "{} (vr {vr}) is not an output: the unknowns must be outputs",
                        v.name
                    ))),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.ensure_model().map_err(BadArgument)?;
        let d = self
            .model
            .as_mut()
            .expect("built")
            .output_derivatives(&du)
            .map_err(NotAvailable)?;
        Ok(keys.iter().map(|&k| get_output(&d, k)).collect())
    }

    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// The parameters a saved state belongs to (the output settings are not among them).
    fn fingerprint(&self) -> String {
        let mut s = self.scene.clone();
        s.output = Default::default();
        guid(&s)
    }

    pub fn save(&mut self) -> Result<Saved, String> {
        self.ensure_model()?;
        let model = self.model.as_ref().expect("built").state().clone();
        Ok(Saved {
            fingerprint: self.fingerprint(),
            fmi_state: self.state,
            inputs: self.inputs.clone(),
            work: self.work,
            model,
        })
    }

    pub fn restore(&mut self, s: &Saved) -> Result<(), String> {
        if s.fingerprint != self.fingerprint() {
            return Err("the FMU state was saved with other parameters or another model".into());
        }
        if let Some(what) = s.model.non_finite() {
            return Err(format!("the FMU state holds a non-finite {what}"));
        }
        if s.inputs.iter().any(|x| !x.is_finite()) {
            return Err("the FMU state holds a non-finite input".into());
        }
        if s.inputs.len() != self.scene.actuators.len() {
            return Err(format!(
                "the FMU state holds {} inputs, this FMU has {}",
                s.inputs.len(),
                self.scene.actuators.len()
            ));
        }
        self.ensure_model()?;
        let m = self.model.as_mut().expect("built");
        m.set_state(s.model.clone())?;
        self.outputs = m.outputs();
        self.work = s.work;
        self.last_successful_time = s.model.time;
        if let Some((series, last)) = self.vtk.as_mut() {
            // The series goes on from the restored time: later frames are dropped.
            if let Err(e) = series.truncate_after(s.model.time) {
                let msg = format!("vtk_directory: {e}");
                self.vtk = None;
                self.log(Status::Warning, "logStatusWarning", &msg);
            } else {
                *last = series.last_time().unwrap_or(f64::NEG_INFINITY);
            }
        }
        self.inputs = s.inputs.clone();
        // Input derivatives belong to the next step of the state they were set in.
        self.slopes = vec![0.0; self.inputs.len()];
        // Restoring a state saved after a completed step makes stepping legal again.
        self.state = match s.fmi_state {
            FmiState::StepFailed | FmiState::StepCanceled => FmiState::StepComplete,
            other => other,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The allowed-state table against the FMI 2.0 co-simulation state machine (§4.3.1, Fig. 10):
    /// (function, states where the call is legal).
    #[test]
    fn state_masks_follow_the_fmi2_cosimulation_state_machine() {
        use FmiState::*;
        // Every state but fatal, every state where values can be read, and all of them.
        const NONFATAL: &[FmiState] = &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ];
        const READABLE: &[FmiState] = NONFATAL.split_at(1).1;
        let all: Vec<FmiState> = NONFATAL.iter().copied().chain([Fatal]).collect();
        let table: &[(Func, &[FmiState])] = &[
            (Func::SetupExperiment, &[Instantiated]),
            (Func::EnterInitializationMode, &[Instantiated]),
            (Func::ExitInitializationMode, &[InitializationMode]),
            (Func::DoStep, &[StepComplete]),
            (Func::CancelStep, &[]),
            (Func::SetDebugLogging, NONFATAL),
            (Func::FreeInstance, NONFATAL),
            (Func::FmuState, NONFATAL),
            (Func::GetDirectionalDerivative, READABLE),
            (
                Func::SetRealInputDerivatives,
                &[Instantiated, InitializationMode, StepComplete],
            ),
            (
                Func::GetRealOutputDerivatives,
                &[StepComplete, StepFailed, StepCanceled, Terminated, Error],
            ),
            (Func::Terminate, &[StepComplete, StepFailed]),
            (
                Func::SetValue,
                &[Instantiated, InitializationMode, StepComplete],
            ),
            (Func::GetValue, READABLE),
            (
                Func::GetStatus,
                &[StepComplete, StepFailed, StepCanceled, Terminated],
            ),
            (Func::Reset, NONFATAL),
        ];
        for (f, ok) in table {
            for &s in &all {
                let allowed = allowed_states(*f) & (s as u32) != 0;
                assert_eq!(allowed, ok.contains(&s), "{f:?} in {s:?}");
            }
        }
        // Nothing is legal after a fatal error.
        for f in [Func::FreeInstance, Func::FmuState, Func::SetDebugLogging] {
            assert_eq!(allowed_states(f) & (Fatal as u32), 0);
        }
    }

    #[test]
    fn saved_state_bytes_round_trip_and_reject_garbage() {
        let s = Saved {
            fingerprint: "{abc}".into(),
            fmi_state: FmiState::StepComplete,
            inputs: vec![1.5],
            work: simulation::WorkCounts {
                snaps: 1,
                iterations: 7,
                increments: 3,
                symmetry_unstable: 1,
            },
            model: State {
                time: 2.0,
                q: vec![0.3],
                v: vec![-0.1],
                inputs: vec![1.5],
                w_ext: 0.25,
                e_dissipated: 0.0,
                lin: Vec::new(),
                path: Vec::new(),
                acc: Vec::new(),
                hist: Vec::new(),
            },
        };
        let b = s.to_bytes();
        assert_eq!(Saved::from_bytes(&b), Ok(s));
        assert!(Saved::from_bytes(&b[..b.len() - 3]).is_err());
        assert!(Saved::from_bytes(b"garbage!").is_err());
        // Any flipped bit is caught by the checksum and named as corruption.
        for bit in [0, 77, 8 * b.len() - 70] {
            let mut c = b.clone();
            c[bit / 8] ^= 1 << (bit % 8);
            let e = Saved::from_bytes(&c).unwrap_err();
            assert!(
                e.contains("corrupted") || e.contains("not a serialized"),
                "{e}"
            );
        }
    }
}
