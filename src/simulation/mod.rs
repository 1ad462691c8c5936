//! The simulation interface every model implements, whatever its fidelity: a plain [`State`]
//! (what FMU-state save/restore copies), a step that advances it by one communication interval for
//! inputs held over the step, and the [`Outputs`] read off a state. Front ends (FMI shim, command
//! line) see only this; models know nothing of FMI.

use crate::crease::{CreaseLaw, LawError};
use crate::rigid;
use crate::scene::{Fidelity, Scene, SceneError};
use std::fmt;
use std::path::Path;

pub mod fidelity;
pub mod plate;
pub mod table;

/// The dynamic state of a model. Workspaces (factorizations, buffers) are not part of it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct State {
    /// Simulation time (s).
    pub time: f64,
    /// Generalized coordinates (rigid: the mechanism coordinate; flexible: nodal coordinates).
    pub q: Vec<f64>,
    /// Generalized velocities.
    pub v: Vec<f64>,
    /// Inputs of the last completed step (the load the state is in equilibrium with, quasi-statically).
    pub inputs: Vec<f64>,
    /// Work done by the actuators since initialization (J).
    pub w_ext: f64,
    /// Energy dissipated since initialization: inelastic hard stops, and quasi-static steps (J).
    pub e_dissipated: f64,
    /// Flexible models: the unknowns where the kept iteration matrix (the factorized tangent
    /// that the next step starts from) was evaluated; empty when there is none. The factor itself
    /// is workspace, rebuilt from this point after a restore, so that a step's result is a
    /// function of the state alone.
    pub lin: Vec<f64>,
    /// Flexible models under load control: the last converged points of the path before this
    /// state, flattened as (input, unknowns…) per point, oldest first; the predictor of the next
    /// step extrapolates through them and the state. Empty after a snap.
    pub path: Vec<f64>,
    /// Flexible dynamics: the physical accelerations q̈ followed by the algorithmic
    /// accelerations a of the generalized-α recursion (empty otherwise).
    pub acc: Vec<f64>,
    /// Flexible dynamics: the integrator's history, `[λ of the accelerations, proposed next
    /// step (s), step size of the kept iteration matrix (s), E_damping (J)]`. Flexible
    /// quasi-static models: the minimizer's shift memory `[μ]` (the Levenberg–Marquardt shift
    /// its next search for a positive definite iteration matrix starts from), or empty.
    /// Empty otherwise.
    pub hist: Vec<f64>,
}

impl State {
    const MAGIC: u64 = 0x4d454d4252414e33; // "MEMBRAN3"

    fn vectors(&self) -> [&Vec<f64>; 7] {
        [
            &self.q,
            &self.v,
            &self.inputs,
            &self.lin,
            &self.path,
            &self.acc,
            &self.hist,
        ]
    }

    /// Little-endian byte image: magic, the 7 vector lengths, time, w_ext, e_dissipated, then
    /// every vector's f64s.
    pub fn to_bytes(&self) -> Vec<u8> {
        let vs = self.vectors();
        let total: usize = vs.iter().map(|v| v.len()).sum();
        let mut out = Vec::with_capacity(8 * (11 + total));
        let mut put = |x: u64| out.extend_from_slice(&x.to_le_bytes());
        put(Self::MAGIC);
        for v in vs {
            put(v.len() as u64);
        }
        for x in [self.time, self.w_ext, self.e_dissipated]
            .iter()
            .chain(vs.iter().flat_map(|v| v.iter()))
        {
            put(x.to_bits());
        }
        out
    }

    /// The first non-finite number of the state, named; `None` when all are finite.
    pub fn non_finite(&self) -> Option<&'static str> {
        let names = [
            "coordinate",
            "velocity",
            "input",
            "linearization point",
            "path point",
            "acceleration",
            "integrator history value",
        ];
        if !self.time.is_finite() {
            return Some("time");
        }
        if !(self.w_ext.is_finite() && self.e_dissipated.is_finite()) {
            return Some("energy");
        }
        self.vectors()
            .iter()
            .zip(names)
            .find(|(v, _)| v.iter().any(|x| !x.is_finite()))
            .map(|(_, n)| n)
    }

    pub fn from_bytes(bytes: &[u8]) -> Option<State> {
        if !bytes.len().is_multiple_of(8) || bytes.len() < 88 {
            return None;
        }
        let words: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        if words[0] != Self::MAGIC {
            return None;
        }
        let lens: Vec<usize> = words[1..8].iter().map(|&w| w as usize).collect();
        let mut total = 11usize;
        for &l in &lens {
            total = total.checked_add(l)?;
        }
        if words.len() != total {
            return None;
        }
        let f: Vec<f64> = words[8..].iter().map(|w| f64::from_bits(*w)).collect();
        let mut at = 3;
        let mut take = |n: usize| {
            let v = f[at..at + n].to_vec();
            at += n;
            v
        };
        Some(State {
            time: f[0],
            w_ext: f[1],
            e_dissipated: f[2],
            q: take(lens[0]),
            v: take(lens[1]),
            inputs: take(lens[2]),
            lin: take(lens[3]),
            path: take(lens[4]),
            acc: take(lens[5]),
            hist: take(lens[6]),
        })
    }
}

/// What a model reports about a state.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Outputs {
    /// Deployment ratio ρ = A_f/A_flat.
    pub rho: f64,
    /// Deployment error d_e: largest distance of the profile from Σ0 (m).
    pub d_e: f64,
    /// Bilateral fold angle of each crease (rad); length-weighted mean along flexible creases.
    pub theta: Vec<f64>,
    /// Actuator displacements from the rest state along the loads (m).
    pub actuator_disp: Vec<f64>,
    /// Load of each actuator (its input under force control, the reaction under displacement
    /// control).
    pub actuator_force: Vec<f64>,
    /// Stored crease energy relative to the zero-moment angles (J).
    pub e_crease: f64,
    /// Facet strain energy (J); 0 for rigid panels.
    pub e_strain: f64,
    pub e_kinetic: f64,
    pub e_dissipated: f64,
    /// Flexible dynamics: energy dissipated by the damping (J).
    pub e_damping: f64,
    /// Flexible dynamics: numerical dissipation of the integrator (J).
    pub e_num: f64,
    pub w_ext: f64,
    /// Largest von Mises stress in the facets (Pa); 0 for rigid panels.
    pub sigma_vm_max: f64,
    /// `e_strain` and `sigma_vm_max` were left out (NaN): [`Model::cheap_outputs`].
    pub partial: bool,
}

impl Outputs {
    /// Whether the outputs of the state are finite: ρ, d_e, the crease angles and the energies
    /// of the state (crease, strain, kinetic) and W_ext. (σ_vm,max is left out: it is NaN, not a
    /// failed state, where an element's normal degenerates.)
    pub fn state_outputs_finite(&self) -> bool {
        let strain = if self.partial { 0.0 } else { self.e_strain };
        [
            self.rho,
            self.d_e,
            self.e_crease,
            strain,
            self.e_kinetic,
            self.w_ext,
        ]
        .iter()
        .chain(&self.theta)
        .all(|x| x.is_finite())
    }
}

/// A snap of a quasi-static path: at `input` the state jumped to a neighbouring stable
/// equilibrium, its nodes moving by up to `jump` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SnapEvent {
    pub input: f64,
    pub jump: f64,
}

/// The solver's work in one step (zero where a model does not count it).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct StepWork {
    /// Iterations (minimizer or Newton).
    pub iterations: usize,
    /// Path increments or time steps, accepted and rejected.
    pub increments: usize,
    /// Snaps, in order.
    pub snaps: Vec<SnapEvent>,
    /// A symmetric half model: where in this step the accepted states became unstable against
    /// antisymmetric perturbations (input, true: the whole structure leaves the symmetric
    /// branch there) or stable again (false).
    pub symmetry_events: Vec<(f64, bool)>,
    /// A symmetric half model: the step's final state is unstable against antisymmetric
    /// perturbations (its outputs are of the symmetric branch, which the whole structure does
    /// not follow there).
    pub symmetry_unstable: bool,
}

impl StepWork {
    /// Its counts.
    pub fn counts(&self) -> WorkCounts {
        WorkCounts {
            snaps: self.snaps.len(),
            iterations: self.iterations,
            increments: self.increments,
            symmetry_unstable: usize::from(self.symmetry_unstable),
        }
    }
}

/// The counts of a [`StepWork`] (what the FMU outputs and saves with its state).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct WorkCounts {
    pub snaps: usize,
    pub iterations: usize,
    pub increments: usize,
    /// 1 where a half model's state is unstable against antisymmetric perturbations.
    pub symmetry_unstable: usize,
}

/// Why a step could not be taken. The state is unchanged after any of these.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// Quasi-static: the equilibrium path has a limit point before the requested input.
    LimitPoint { input: f64, limit_input: f64 },
    /// The solver did not converge.
    NotConverged { detail: String },
    /// Arguments the model cannot accept (non-finite input, non-positive step).
    BadArgument(String),
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::LimitPoint { input, limit_input } => write!(
                f,
                "limit point: the equilibrium path turns back at input {limit_input:.6} before reaching {input:.6} (load control cannot pass it)"
            ),
            StepError::NotConverged { detail } => write!(f, "not converged: {detail}"),
            StepError::BadArgument(m) => write!(f, "{m}"),
        }
    }
}
impl std::error::Error for StepError {}

/// Why a model could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    Scene(SceneError),
    Law(LawError),
    /// A fidelity/mode combination that does not exist yet.
    NotImplemented(String),
    /// The initial equilibrium could not be found.
    Initial(String),
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Scene(e) => write!(f, "{e}"),
            BuildError::Law(e) => write!(f, "{e}"),
            BuildError::NotImplemented(m) => write!(f, "not implemented: {m}"),
            BuildError::Initial(m) => write!(f, "initial equilibrium: {m}"),
        }
    }
}
impl std::error::Error for BuildError {}
impl From<SceneError> for BuildError {
    fn from(e: SceneError) -> Self {
        BuildError::Scene(e)
    }
}
impl From<LawError> for BuildError {
    fn from(e: LawError) -> Self {
        BuildError::Law(e)
    }
}

/// One element's peak von Mises stress over its Gauss points (flexible models).
#[derive(Clone, Debug)]
pub struct VonMisesSample {
    pub facet: usize,
    /// Element index inside the facet.
    pub element: usize,
    /// Pa.
    pub sigma_vm: f64,
    /// Position of the Gauss point (m), current and reference.
    pub current: nalgebra::Vector3<f64>,
    pub reference: nalgebra::Vector3<f64>,
    /// The named point of the scene (e.g. "o", "F") nearest in the reference configuration, and
    /// its distance (m).
    pub nearest: (String, f64),
}

/// A model of a scene at one fidelity and mode.
pub trait Model: Send {
    fn state(&self) -> &State;
    /// Replaces the state; rejects states of the wrong shape.
    fn set_state(&mut self, s: State) -> Result<(), String>;
    /// Advances by h (s) with `inputs` held over the step. On error the state is unchanged.
    fn step(&mut self, inputs: &[f64], h: f64) -> Result<(), StepError>;
    fn outputs(&self) -> Outputs;
    /// The outputs without the ones that take a pass over every element (`e_strain` and
    /// `sigma_vm_max` NaN, `partial` set): what a step's check needs, and all a master gets
    /// that reads neither. Default: [`Self::outputs`].
    fn cheap_outputs(&self) -> Outputs {
        self.outputs()
    }
    fn n_inputs(&self) -> usize;
    /// A line on the work done so far (time steps, iterations, factorizations), where the
    /// model counts it.
    fn work_report(&self) -> Option<String> {
        None
    }
    /// What the built model does differently from the scene as written, to be said where it is
    /// built (a warning); `None` for none.
    fn build_note(&self) -> Option<String> {
        None
    }
    /// The solver's work in the last completed step. Default: none counted.
    fn step_work(&self) -> StepWork {
        StepWork::default()
    }
    /// The von Mises stress field of the state, one sample per element (empty for models
    /// without one, e.g. rigid panels).
    fn stress_field(&self) -> Vec<VonMisesSample> {
        Vec::new()
    }
    /// The deformed surface of the state sampled with `subdivisions` intervals per element edge,
    /// for viewing ([`crate::field`]); `None` for models without one (rigid panels).
    fn surface_field(&self, _subdivisions: usize) -> Option<crate::field::SurfaceField> {
        None
    }
    /// Quasi-static models: the derivatives of the outputs of the present equilibrium with
    /// respect to the inputs held, along the input direction `du` (d outputs = J·du, J the
    /// Jacobian of the equilibrium's outputs). The equilibrium's sensitivity K·dq = ∂Q_e/∂u·du
    /// is solved exactly; the outputs, functions of the state, are differenced centrally along
    /// dq. Outputs accumulated along the path (`W_ext`, `E_dissipated`, `E_damping`, `E_num`)
    /// are not functions of the present state: their entries are 0. Refused where the
    /// equilibrium is not stable (a limit point), in dynamic mode, and by models without it.
    fn output_derivatives(&mut self, _du: &[f64]) -> Result<Outputs, String> {
        Err("this model does not provide output derivatives".into())
    }
    /// Advances by h with the inputs ramped over the step, u(t) = inputs + slopes·(t − t_n)
    /// (first-order input derivatives from the master). Default, for models that cannot ramp
    /// inside a step: zero slopes are [`Self::step`]; otherwise the input at the end of the
    /// step is used (the equilibrium it leads to, for quasi-static models).
    fn step_ramp(&mut self, inputs: &[f64], slopes: &[f64], h: f64) -> Result<(), StepError> {
        match ramped_inputs(inputs, slopes, h)? {
            None => self.step(inputs, h),
            Some(end) => self.step(&end, h),
        }
    }
}

/// The central difference (plus − minus)/(2δ) of two sets of outputs, field by field; the
/// outputs accumulated along the path are taken as they are in neither (0).
pub fn output_difference(plus: &Outputs, minus: &Outputs, two_delta: f64) -> Outputs {
    let d = |a: f64, b: f64| (a - b) / two_delta;
    let dv = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| d(*a, *b)).collect();
    Outputs {
        rho: d(plus.rho, minus.rho),
        d_e: d(plus.d_e, minus.d_e),
        theta: dv(&plus.theta, &minus.theta),
        actuator_disp: dv(&plus.actuator_disp, &minus.actuator_disp),
        actuator_force: dv(&plus.actuator_force, &minus.actuator_force),
        e_crease: d(plus.e_crease, minus.e_crease),
        e_strain: d(plus.e_strain, minus.e_strain),
        e_kinetic: d(plus.e_kinetic, minus.e_kinetic),
        e_dissipated: 0.0,
        e_damping: 0.0,
        e_num: 0.0,
        w_ext: 0.0,
        sigma_vm_max: d(plus.sigma_vm_max, minus.sigma_vm_max),
        partial: false,
    }
}

/// The step δ of a central difference along `dq`: its largest entry moves by 1e-6 (m, or rad,
/// or a unit gradient), where rounding (1e-16/δ relative) and truncation (δ²) are both below
/// 1e-9 of the outputs' scale; `None` when `dq` is zero.
pub fn difference_step(dq: &[f64]) -> Option<f64> {
    let m = dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    (m > 0.0 && m.is_finite()).then(|| 1e-6 / m)
}

/// Checks the direction of input derivatives: `n` finite numbers.
pub fn check_direction(du: &[f64], n: usize) -> Result<(), String> {
    if du.len() != n || du.iter().any(|x| !x.is_finite()) {
        return Err(format!(
            "the input direction must be {n} finite numbers, got {du:?}"
        ));
    }
    Ok(())
}

/// Inputs are validated up to this multiple of each actuator's `full_load`. At 100 times the
/// shipped full loads the membrane stress F/(L·h) of the Miura-ori unit is about 250 MPa (and q/h
/// of the Z-fold 1.5 GPa), past the tensile strength of the polyimide films these scenes model
/// (about 230 MPa): no result there means anything, and the solvers' work grows without bound.
/// A displacement input gets the same factor; there it is only a bound on the solvers' work (the
/// Miura-ori unit's U of full deployment is about 0.26 m, its bound 25 m): the path ends in a
/// refused step long before.
pub const INPUT_RANGE_FACTOR: f64 = 100.0;

/// Refuses inputs beyond [`INPUT_RANGE_FACTOR`] × `full_load` (in magnitude), naming the actuator
/// and the range; an actuator with a zero full load has no range.
pub fn check_input_range(scene: &Scene, inputs: &[f64]) -> Result<(), String> {
    for (a, &u) in scene.actuators.iter().zip(inputs) {
        let max = INPUT_RANGE_FACTOR * a.full_load;
        if max > 0.0 && u.abs() > max {
            return Err(format!(
                "input {} = {u:e} is outside the validated range ±{max:e} ({INPUT_RANGE_FACTOR} × its full load {:e})",
                a.name, a.full_load
            ));
        }
    }
    Ok(())
}

/// Checks input derivatives against the inputs and returns the inputs advanced by `dt` along
/// them, or `None` when every slope is zero (the inputs are held).
pub fn ramped_inputs(
    inputs: &[f64],
    slopes: &[f64],
    dt: f64,
) -> Result<Option<Vec<f64>>, StepError> {
    if slopes.len() != inputs.len() || slopes.iter().any(|s| !s.is_finite()) {
        return Err(StepError::BadArgument(format!(
            "input derivatives must be {} finite numbers, got {slopes:?}",
            inputs.len()
        )));
    }
    if slopes.iter().all(|s| *s == 0.0) {
        return Ok(None);
    }
    Ok(Some(
        inputs.iter().zip(slopes).map(|(u, d)| u + d * dt).collect(),
    ))
}

/// Builds the model of a scene; `scene_dir` resolves the crease law file.
pub fn build(scene: &Scene, scene_dir: &Path) -> Result<Box<dyn Model>, BuildError> {
    scene.validate()?;
    if let Some(m) = table::PlanModel::new(scene) {
        return Ok(Box::new(m));
    }
    let law = CreaseLaw::from_csv_file(&scene.crease_law_path(scene_dir))?;
    let mut extra = Vec::new();
    for (name, file) in &scene.crease_law.laws {
        extra.push((
            name.clone(),
            CreaseLaw::from_csv_file(&scene_dir.join(file))?,
        ));
    }
    let displacement = scene
        .actuators
        .iter()
        .any(|a| a.control == crate::scene::ActuatorControl::Displacement);
    match scene.simulation.fidelity {
        Fidelity::Rigid if displacement => Err(BuildError::NotImplemented(
            "actuators with control = displacement need fidelity = flexible (the rigid models are driven by forces)".into(),
        )),
        Fidelity::Rigid => Ok(Box::new(rigid::RigidModel::new(scene, law)?)),
        Fidelity::Flexible => Ok(Box::new(crate::flexible::FlexibleModel::with_laws(
            scene, law, &extra,
        )?)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_bytes_round_trip_bit_exactly() {
        let s = State {
            time: 0.1,
            q: vec![1.0, f64::MIN_POSITIVE, -0.0],
            v: vec![3.0],
            inputs: vec![12.69],
            w_ext: 1e-300,
            e_dissipated: 2.5,
            lin: vec![0.5, -1.0],
            path: vec![1.0, 2.0, 3.0],
            acc: vec![4.0, 5.0],
            hist: vec![0.5, 1e-3, 1e-3, 0.25],
        };
        let b = s.to_bytes();
        assert_eq!(State::from_bytes(&b).unwrap(), s);
        assert!(State::from_bytes(&b[..b.len() - 8]).is_none());
        let mut bad = b.clone();
        bad[0] ^= 1;
        assert!(State::from_bytes(&bad).is_none());
    }
}
