//! Scene descriptions: what to simulate, read from TOML with serde.
//!
//! Units are SI (m, N, Pa, rad, s); a key ending in `_deg` is in degrees. Unknown keys are
//! rejected by serde (`deny_unknown_fields`) and out-of-range values by [`Scene::validate`], both
//! with a message naming the key.
//!
//! The geometry is a template with its parameters (the facets, creases and named points of the
//! paper's structures follow from them), so that geometry is tunable from the FMU's parameters.

pub mod plate;

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};

/// Which model represents the facets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Fidelity {
    /// Rigid panels with crease springs: the analytic one-DOF models of §3.1 and §4.1.
    #[default]
    Rigid,
    /// ANCF thin plate facets (§2.3).
    Flexible,
}

/// How a communication step advances the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Each step goes from the last converged equilibrium to the equilibrium for the input held
    /// over the step.
    #[default]
    Quasistatic,
    /// The equations of motion are integrated to the end of the step.
    Dynamic,
}

pub use crate::pattern::Assignment;

/// Geometry templates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Geometry {
    /// Four-crease Miura-ori unit (§3): rhombic facets of side `crease_length` around the vertex o,
    /// creases x1…x4 with sector angles γ0 (x1–x2), π−γ0 (x2–x3), π−γ0 (x3–x4), γ0 (x4–x1).
    /// Named points: o, A…D (crease ends), E = A+B, F = B+C, G = C+D, H = D+A.
    MiuraUnit {
        /// Crease length L (m).
        crease_length: f64,
        /// Obtuse sector angle γ0 (deg), in (90, 180).
        sector_angle_deg: f64,
        /// Assignment of creases x1…x4.
        assignment: [Assignment; 4],
    },
    /// Miura-ori sheet of `units` = [m, n] units (the unit above repeated m times along the
    /// straight creases x1–x3 and n times along the zigzag x2–x4; [`crate::rigid::sheet::SheetLayout`]),
    /// rigidly foldable with the unit's one degree of freedom. Named points: the reference unit
    /// (m/2, n/2) keeps the unit's o, A…H (supports as for the unit); the sheet's corners
    /// corner_E, corner_F, corner_G, corner_H carry the dragging forces of `diagonal_corners`.
    MiuraSheet {
        /// Crease length L (m).
        crease_length: f64,
        /// Obtuse sector angle γ0 (deg), in (90, 180).
        sector_angle_deg: f64,
        /// Assignment of the unit's creases x1…x4 (the sheet repeats it).
        assignment: [Assignment; 4],
        /// Units along x1–x3 and along x2–x4, each 1…MAX_SHEET_UNITS.
        units: [u32; 2],
    },
    /// A crease pattern as data ([`crate::pattern`]): inline (`vertices`, `folded`, `facets`,
    /// `creases`, `names`) or read from a FOLD file (`fold`, [`crate::pattern::fold`]) when the
    /// scene is loaded from its file. Flexible fidelity only. Named points: `names` and `v<k>`
    /// (vertex k, from 0 as in FOLD); supports fix vertices, `point_forces` actuators load them.
    /// The folded rest state's z = 0 is the deployment plane Σ0.
    Pattern {
        /// FOLD file, relative to the scene file; empty: the pattern is inline.
        #[serde(default, skip_serializing_if = "String::is_empty")]
        fold: String,
        /// Length unit of the FOLD file ("m", "cm", "mm", "um", "in") where its frame_unit
        /// says none; default the file's.
        #[serde(default, skip_serializing_if = "String::is_empty")]
        fold_unit: String,
        /// The FOLD file's folded-form frame (index in file_frames); default the first.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fold_frame: Option<u32>,
        /// Flat vertex coordinates (m).
        #[serde(default)]
        vertices: Vec<[f64; 2]>,
        /// Folded rest-state coordinates (m): the stress-free reference.
        #[serde(default)]
        folded: Vec<[f64; 3]>,
        /// Parallelogram facets, four vertex indices in order around each.
        #[serde(default)]
        facets: Vec<[usize; 4]>,
        #[serde(default)]
        creases: Vec<CreaseSpec>,
        /// Vertex names for supports and actuators (besides `v<k>`).
        #[serde(default)]
        names: std::collections::BTreeMap<String, usize>,
    },
    /// Single-crease Z-fold (§4.1): two rectangular facets joined along one edge, symmetric about
    /// the plane through the crease; the loaded free edges lie in Σ0.
    /// Named places: crease (the crease line), crease_end (its end at y = 0), edge1, edge2 (the
    /// free edges), edge1_ends, edge2_ends (their end points).
    Zfold {
        /// Facet length in the deployment direction (m).
        facet_length: f64,
        /// Facet width along the crease = crease length (m).
        facet_width: f64,
        assignment: Assignment,
    },
}

impl Geometry {
    /// Names of the points and lines supports and loads can refer to.
    pub fn point_names(&self) -> &'static [&'static str] {
        match self {
            Geometry::MiuraUnit { .. } => &["o", "A", "B", "C", "D", "E", "F", "G", "H"],
            Geometry::MiuraSheet { .. } => &[
                "o", "A", "B", "C", "D", "E", "F", "G", "H", "corner_E", "corner_F", "corner_G",
                "corner_H",
            ],
            Geometry::Pattern { .. } => &[],
            Geometry::Zfold { .. } => &[
                "crease",
                "crease_end",
                "edge1",
                "edge2",
                "edge1_ends",
                "edge2_ends",
            ],
        }
    }
    pub fn n_creases(&self) -> usize {
        match self {
            Geometry::MiuraUnit { .. } => 4,
            Geometry::MiuraSheet { units, .. } => {
                let (m, n) = (units[0] as usize, units[1] as usize);
                8 * m * n - 2 * m - 2 * n
            }
            Geometry::Pattern { creases, .. } => creases.len(),
            Geometry::Zfold { .. } => 1,
        }
    }
}

/// A crease of a pattern: the side between two vertices and its assignment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreaseSpec {
    pub vertices: [usize; 2],
    pub assignment: Assignment,
    /// A law of `crease_law.laws` by name; default the scene's law (`crease_law.file`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<String>,
}

impl Geometry {
    /// The pattern of a `pattern` geometry (inline data; a FOLD file is read by
    /// [`Scene::from_file`]).
    pub fn pattern(&self) -> Option<crate::pattern::Pattern> {
        let Geometry::Pattern {
            vertices,
            folded,
            facets,
            creases,
            names,
            ..
        } = self
        else {
            return None;
        };
        Some(crate::pattern::Pattern {
            flat: vertices.clone(),
            folded: folded.clone(),
            facets: facets.clone(),
            creases: creases
                .iter()
                .map(|c| crate::pattern::PatternCrease {
                    vertices: c.vertices,
                    assignment: c.assignment,
                })
                .collect(),
            names: names.iter().map(|(k, v)| (k.clone(), *v)).collect(),
        })
    }

    /// A `pattern` geometry holding `p` inline (every crease on the scene's law).
    pub fn from_pattern(p: &crate::pattern::Pattern) -> Geometry {
        Geometry::Pattern {
            fold: String::new(),
            fold_unit: String::new(),
            fold_frame: None,
            vertices: p.flat.clone(),
            folded: p.folded.clone(),
            facets: p.facets.clone(),
            creases: p
                .creases
                .iter()
                .map(|c| CreaseSpec {
                    vertices: c.vertices,
                    assignment: c.assignment,
                    law: None,
                })
                .collect(),
            names: p.names.iter().cloned().collect(),
        }
    }

    /// Whether supports and loads can refer to the point `name`.
    pub fn has_point(&self, name: &str) -> bool {
        match self {
            // As Pattern::vertex: a name of `names`, else `v<k>`.
            Geometry::Pattern {
                names, vertices, ..
            } => {
                names.contains_key(name)
                    || crate::pattern::indexed_vertex(name, vertices.len()).is_some()
            }
            _ => self.point_names().contains(&name),
        }
    }
}

/// Plate material (§4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Young's modulus E (Pa). Default 4.8e9.
    #[serde(rename = "E")]
    pub young: f64,
    /// Poisson's ratio ν. Default 0.3.
    pub nu: f64,
    /// Thickness h (m). Default 100e-6.
    pub h: f64,
    /// Density (kg/m³). Default 1420.
    pub density: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            young: 4.8e9,
            nu: 0.3,
            h: 100e-6,
            density: 1420.0,
        }
    }
}

/// Where the crease law comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CreaseLawSpec {
    /// CSV file (φ in degrees, M in N·m/m), relative to the scene file. Default `crease_law.csv`.
    pub file: String,
    /// Pattern scenes: further laws by name (name = CSV file, relative to the scene file), for
    /// creases that name one (`geometry.creases[k].law`). Flexible models only.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub laws: std::collections::BTreeMap<String, String>,
}

impl Default for CreaseLawSpec {
    fn default() -> Self {
        CreaseLawSpec {
            file: "crease_law.csv".into(),
            laws: Default::default(),
        }
    }
}

/// A support: components of a named point's position held fixed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Named point of the geometry.
    pub at: String,
    /// Fixed global components, any of "x", "y", "z".
    pub fix: Vec<String>,
}

/// How an actuator's input is distributed over the structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadPattern {
    /// Miura-ori dragging forces along the facet diagonals in the deployment plane (Eq. 29–32):
    /// the input F1 (N) at F and G, F1·tan(γ0/2) at E and H.
    DiagonalCorners,
    /// Z-fold dragging load: the input q (N/m) per unit length on both free edges, in Σ0,
    /// perpendicular to the crease, outward.
    FreeEdges,
    /// Pattern scenes: the forces of the actuator's `forces` list (N per unit input) at named
    /// vertices and of its `edge_forces` list (N/m per unit input) along boundary sides, fixed in
    /// direction.
    PointForces,
}

/// A point force of a `point_forces` actuator: `force` (N per unit input) at vertex `at`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointForce {
    pub at: String,
    pub force: [f64; 3],
}

/// An edge force of a `point_forces` actuator: `force_per_length` (N/m per unit input, fixed in
/// direction) along the boundary side between the vertices `edge`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeForce {
    pub edge: [String; 2],
    pub force_per_length: [f64; 3],
}

/// What the input of an actuator prescribes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorControl {
    /// The load (N or N/m) of the pattern.
    #[default]
    Force,
    /// The work-conjugate displacement of the load pattern from the initial state (m), e.g.
    /// U = 2·u1 + 2·tan(γ0/2)·u4 for the Miura-ori corners; the load becomes the output
    /// named `reaction` (a position-controlled motor; the path can pass limit points).
    Displacement,
}

/// A named input of the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Input name (the FMU variable).
    pub name: String,
    pub pattern: LoadPattern,
    /// Full input used by the default experiment and the README job (N or N/m; m under
    /// displacement control).
    pub full_load: f64,
    /// What the input prescribes. Default: force.
    #[serde(default)]
    pub control: ActuatorControl,
    /// Under displacement control: the name of the output holding the load (the reaction).
    #[serde(default)]
    pub reaction: Option<String>,
    /// `point_forces`: the forces per unit input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub forces: Vec<PointForce>,
    /// `point_forces`: the forces per length along boundary sides, per unit input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub edge_forces: Vec<EdgeForce>,
}

/// Default fidelity, mode and experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Simulation {
    pub fidelity: Fidelity,
    pub mode: Mode,
    /// Default experiment stop time (s). Default 10.
    pub stop_time: f64,
    /// Default communication step (s). Default 0.01.
    pub step_size: f64,
    /// Uniform acceleration field (m/s²) acting on the facets' mass in dynamic runs, e.g.
    /// `[0, 0, -9.81]` for a ground test. Default `[0, 0, 0]`: the scene is in space.
    pub gravity: [f64; 3],
    /// Fidelity from a tolerance: when positive, the FMU replaces `fidelity` and the mesh at
    /// initialization by the cheapest measured setting whose error in ρ is within it
    /// ([`crate::simulation::fidelity`]), and logs the choice. Default 0: off.
    pub rho_tolerance: f64,
}

impl Default for Simulation {
    fn default() -> Self {
        Simulation {
            fidelity: Fidelity::Rigid,
            mode: Mode::Quasistatic,
            stop_time: 10.0,
            step_size: 0.01,
            gravity: [0.0; 3],
            rho_tolerance: 0.0,
        }
    }
}

/// Mesh of the flexible model (elements per facet).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mesh {
    /// Elements along each facet edge (Miura-ori). Default 8.
    pub n: u32,
    /// Elements along the deployment direction (Z-fold). Default 20.
    pub nx: u32,
    /// Elements along the crease (Z-fold). Default 10.
    pub ny: u32,
    /// Flexible models: power grading p ≥ 1 of the node spacing towards the creases, across them
    /// (node fractions t^p from a crease edge; 1 = uniform, the paper's meshes). The facets bend
    /// in a boundary layer along each crease that uniform meshes do not resolve. Default 1.
    pub crease_grading: f64,
    /// Flexible Miura-ori unit, quasi-static under force control: the symmetric half model
    /// (facets on one side of the mirror plane y = 0 through o, where the creases x1 and x3 lie).
    /// Its supports are the scene's and their mirror images (a support at B implies one at D:
    /// said as a warning where the scene lacks it). It follows the symmetric branch only: each
    /// accepted state is checked for stability against antisymmetric perturbations, and where
    /// that fails the whole unit leaves the branch (the outputs say so). Default false.
    pub half_model: bool,
}

impl Default for Mesh {
    fn default() -> Self {
        Mesh {
            n: 8,
            nx: 20,
            ny: 10,
            crease_grading: 1.0,
            half_model: false,
        }
    }
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Relative tolerance of equilibrium solves (and of the rigid models' time integrator).
    /// Default 1e-10.
    pub tolerance: f64,
    /// Maximum Newton iterations per solve. Default 50.
    pub max_iterations: u32,
    /// Flexible dynamics: local error of the positions per time step, × the structure's size.
    /// Default 1e-4 (see the README's dynamics section for what it buys).
    pub integrator_tolerance: f64,
    /// Flexible dynamics: spectral radius ρ∞ of the generalized-α method at infinite frequency
    /// (1: no numerical dissipation). Default 0.9.
    pub spectral_radius: f64,
    /// Flexible dynamics: a fixed time step (s) instead of adaptive steps; 0 adapts the step
    /// to `integrator_tolerance`. Default 0.
    pub integrator_fixed_step: f64,
    /// Flexible dynamics: mass-proportional Rayleigh damping α_M (1/s). Default 0.
    pub rayleigh_alpha: f64,
    /// Flexible dynamics: stiffness-proportional Rayleigh damping β_K (s), with the tangent of
    /// the initial state. Default 1e-6 s: damping ratio βω/2, 5e-4 at 1 kHz, critical above
    /// 2e6 rad/s. Without it the unresolved in-plane modes of the facets ring undamped and the
    /// adaptive steps collapse to about 50 µs (the 4×4 Miura-ori slope: 0.2 s simulated per
    /// minute); ρ(t) at 1e-6, 3e-6 and 1e-5 s converges to β → 0 (README).
    pub rayleigh_beta: f64,
    /// Flexible dynamics: β_K multiplies the facets' material (strain-rate) stiffness at the
    /// start of each time step instead of the tangent of the initial state: damping of the
    /// strain rates only (Kelvin–Voigt), zero on rigid motion, where the initial tangent also
    /// resists the facets' large rotations during folding. Default false.
    pub material_damping: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            tolerance: 1e-10,
            max_iterations: 50,
            integrator_tolerance: 1e-4,
            spectral_radius: 0.9,
            integrator_fixed_step: 0.0,
            rayleigh_alpha: 0.0,
            rayleigh_beta: 1e-6,
            material_damping: false,
        }
    }
}

/// What a run writes besides its outputs: the ParaView series of the deformed membrane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// Directory of the ParaView series (`<name>.pvd` and its `.vtu` frames, [`crate::vtk`]);
    /// empty: none is written. Flexible models only.
    pub vtk_directory: String,
    /// Least simulated time between two frames (s); 0: a frame at every communication point.
    pub vtk_interval: f64,
    /// Sample intervals per element edge in the frames (≥ 1). Default 3.
    pub vtk_subdivisions: u32,
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            vtk_directory: String::new(),
            vtk_interval: 0.0,
            vtk_subdivisions: 3,
        }
    }
}

/// A complete scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Model name; also the FMU's modelIdentifier (letters, digits, underscore).
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub geometry: Geometry,
    #[serde(default)]
    pub supports: Vec<Support>,
    pub actuators: Vec<Actuator>,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub crease_law: CreaseLawSpec,
    #[serde(default)]
    pub simulation: Simulation,
    #[serde(default)]
    pub mesh: Mesh,
    #[serde(default)]
    pub solver: SolverSettings,
    #[serde(default)]
    pub output: OutputSettings,
    /// A driving-force plan (`membrane plan --fmu`): the scene is then a table source whose FMU
    /// outputs the planned input of one actuator against time; the rest of the scene says which
    /// structure the plan was made for, and no physics runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<ForcePlan>,
}

/// A planned input history: samples of an actuator's input and of the deployment ratio the plan
/// aims at, against time, interpolated linearly between samples and held beyond the first and
/// the last (as a system simulator's time table, e.g. Modelica's CombiTimeTable with
/// `extrapolation = HoldLastPoint`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcePlan {
    /// The actuator whose input is planned (its name is the FMU's output).
    pub input: String,
    /// How the plan was made (model, mesh, target), for the FMU's description.
    #[serde(default)]
    pub source: String,
    /// Sample times (s), strictly increasing.
    pub time: Vec<f64>,
    /// The planned input at the sample times (the actuator's unit: N, N/m).
    pub value: Vec<f64>,
    /// The deployment ratio the plan aims at, at the sample times (1).
    pub rho: Vec<f64>,
    /// The table is read at t − shift_time (s): a negative shift leads the plan, e.g. by one
    /// communication step to make up for a master's one-step delay of a connection.
    #[serde(default)]
    pub shift_time: f64,
}

/// Most samples a plan may hold.
pub const MAX_PLAN_SAMPLES: usize = 1_000_000;

impl ForcePlan {
    /// The planned (input, ρ) at time t: linear between samples, held beyond the ends.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let x = t - self.shift_time;
        let n = self.time.len();
        if x <= self.time[0] {
            return (self.value[0], self.rho[0]);
        }
        if x >= self.time[n - 1] {
            return (self.value[n - 1], self.rho[n - 1]);
        }
        // The interval [time[k], time[k+1]) holding x.
        let k = self.time.partition_point(|&s| s <= x) - 1;
        let (t0, t1) = (self.time[k], self.time[k + 1]);
        let w = (x - t0) / (t1 - t0);
        let lerp = |a: &[f64]| a[k] + w * (a[k + 1] - a[k]);
        (lerp(&self.value), lerp(&self.rho))
    }

    fn validate(&self, actuators: &[Actuator]) -> Result<(), SceneError> {
        if !actuators.iter().any(|a| a.name == self.input) {
            return Err(err(
                "plan.input",
                format!("{:?} names no actuator of the scene", self.input),
            ));
        }
        let n = self.time.len();
        if !(2..=MAX_PLAN_SAMPLES).contains(&n) {
            return Err(err(
                "plan.time",
                format!("a plan needs 2 to {MAX_PLAN_SAMPLES} samples, got {n}"),
            ));
        }
        for (key, v) in [("plan.value", &self.value), ("plan.rho", &self.rho)] {
            if v.len() != n {
                return Err(err(key, format!("{} samples, plan.time has {n}", v.len())));
            }
        }
        for (key, v) in [
            ("plan.time", &self.time),
            ("plan.value", &self.value),
            ("plan.rho", &self.rho),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(err(key, format!("sample {i} is not finite")));
            }
        }
        if let Some(i) = self.time.windows(2).position(|w| w[1] <= w[0]) {
            return Err(err(
                "plan.time",
                format!(
                    "times must increase strictly: sample {} ({}) follows {}",
                    i + 1,
                    self.time[i + 1],
                    self.time[i]
                ),
            ));
        }
        check_range("plan.shift_time", self.shift_time, -1e9, 1e9, true, true)
    }
}

/// A problem with a scene, naming the key.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub key: String,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "scene: {}", self.message)
        } else {
            write!(f, "scene key `{}`: {}", self.key, self.message)
        }
    }
}
impl std::error::Error for SceneError {}

fn err(key: &str, message: impl Into<String>) -> SceneError {
    SceneError {
        key: key.into(),
        message: message.into(),
    }
}

/// Shortest crease or facet length a scene may give (m): below it areas underflow (a length of
/// 1e-300 m made ρ = 0/0, found by the generated scenes).
pub const MIN_LENGTH: f64 = 1e-6;

/// Largest `mesh.n` (elements per facet edge of the Miura-ori unit) a scene may ask for.
pub const MAX_MESH_N: u32 = 32;
/// Largest number of flexible plate elements of a sheet or pattern (facets × mesh.n², checked for
/// fidelity = flexible): the
/// Miura-ori unit's largest mesh, 4 × 32². The 3 × 3 sheet's 8 × 8 (2304 elements) ran 487 s.
pub const MAX_ELEMENTS: u32 = 4096;

/// Why a pattern scene cannot be rigid (scene validation and the rigid models say it alike).
pub const NO_RIGID_PATTERN: &str = "a pattern scene has no rigid model (rigid kinematics are built for miura_unit, miura_sheet and zfold): use fidelity = \"flexible\"";

/// Largest number of units along either direction of a Miura-ori sheet.
pub const MAX_SHEET_UNITS: u32 = 8;
/// Largest `mesh.nx`, `mesh.ny` (elements per Z-fold facet, across and along the crease).
pub const MAX_MESH_XY: u32 = 64;

/// Checks lo < v < hi (open) or with closed ends as flagged; names the key and the range.
fn check_range(
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_closed: bool,
    hi_closed: bool,
) -> Result<(), SceneError> {
    let ok_lo = if lo_closed { v >= lo } else { v > lo };
    let ok_hi = if hi_closed { v <= hi } else { v < hi };
    if v.is_finite() && ok_lo && ok_hi {
        Ok(())
    } else {
        Err(err(
            key,
            format!(
                "{v} is out of range {}{lo}, {hi}{}",
                if lo_closed { "[" } else { "(" },
                if hi_closed { "]" } else { ")" }
            ),
        ))
    }
}

/// A TOML or serde error of a scene text, with the offending key and its line.
pub(crate) fn toml_error(text: &str, e: &toml::de::Error) -> SceneError {
    let msg = e.message().to_string();
    // serde names the offending key in its message ("unknown field `x`, expected …"); for a
    // wrong value ("invalid type: string …") the key is the one on the line the error points at.
    let key = msg
        .split('`')
        .nth(1)
        .filter(|_| msg.contains("field"))
        .map(str::to_string)
        .or_else(|| e.span().and_then(|sp| key_at(text, sp.start)))
        .unwrap_or_default();
    let at = e
        .span()
        .map(|s| {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            format!(" (line {line})")
        })
        .unwrap_or_default();
    err(&key, format!("{msg}{at}"))
}

/// The dotted key (`table.key`) of the `key = value` line that holds byte `offset` of a TOML text.
pub(crate) fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?;
    let trimmed = line.trim();
    if trimmed.starts_with('[') {
        // A table header, `[x]` or `[[x]]`: the key is the table.
        let t = trimmed.trim_matches(|c| c == '[' || c == ']').trim();
        return (!t.is_empty()).then(|| t.to_string());
    }
    let key = line.split_once('=')?.0.trim().trim_matches('"');
    if key.is_empty() {
        return None;
    }
    let table = text[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_string(),
    })
}

impl Scene {
    /// Parses and validates a scene (a pattern's FOLD file needs [`Scene::from_file`]).
    pub fn from_toml_str(text: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        scene.validate()?;
        Ok(scene)
    }

    /// Reads, resolves (a pattern's FOLD file, relative to the scene file: the scene then holds
    /// the pattern inline) and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| err("", format!("cannot read {}: {e}", path.display())))?;
        let mut scene: Scene = toml::from_str(&text).map_err(|e| toml_error(&text, &e))?;
        scene.resolve_fold(path.parent().unwrap_or(Path::new(".")))?;
        scene.validate()?;
        Ok(scene)
    }

    /// Reads a pattern's FOLD file into the scene (relative to `dir`); other scenes unchanged.
    pub fn resolve_fold(&mut self, dir: &Path) -> Result<(), SceneError> {
        let Geometry::Pattern {
            fold,
            fold_unit,
            fold_frame,
            vertices,
            folded,
            facets,
            creases,
            ..
        } = &mut self.geometry
        else {
            return Ok(());
        };
        if fold.is_empty() {
            return Ok(());
        }
        if !(vertices.is_empty() && folded.is_empty() && facets.is_empty() && creases.is_empty()) {
            return Err(err(
                "geometry.fold",
                "give the pattern inline or as a FOLD file, not both",
            ));
        }
        let path = dir.join(&*fold);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            err(
                "geometry.fold",
                format!("cannot read {}: {e}", path.display()),
            )
        })?;
        let unit = (!fold_unit.is_empty()).then_some(fold_unit.as_str());
        let (p, _) = crate::pattern::fold::import(&text, unit, fold_frame.map(|f| f as usize))
            .map_err(|e| err("geometry.fold", format!("{}: {e}", path.display())))?;
        // The pattern inline, the scene's vertex names kept.
        let mut resolved = Geometry::from_pattern(&p);
        if let (Geometry::Pattern { names: to, .. }, Geometry::Pattern { names: from, .. }) =
            (&mut resolved, &self.geometry)
        {
            *to = from.clone();
        }
        self.geometry = resolved;
        Ok(())
    }

    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("scene serializes")
    }

    /// Path of the crease law file, relative to the scene's directory.
    pub fn crease_law_path(&self, scene_dir: &Path) -> PathBuf {
        scene_dir.join(&self.crease_law.file)
    }

    /// Range checks of every value, with the key and the range in the message.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
            || self.name.starts_with(|c: char| c.is_ascii_digit())
        {
            return Err(err(
                "name",
                format!(
                    "{:?} must be a C identifier (letters, digits, underscore)",
                    self.name
                ),
            ));
        }
        match &self.geometry {
            Geometry::MiuraUnit {
                crease_length,
                sector_angle_deg,
                ..
            }
            | Geometry::MiuraSheet {
                crease_length,
                sector_angle_deg,
                ..
            } => {
                check_range(
                    "geometry.crease_length",
                    *crease_length,
                    MIN_LENGTH,
                    1e3,
                    true,
                    true,
                )?;
                check_range(
                    "geometry.sector_angle_deg",
                    *sector_angle_deg,
                    90.0,
                    180.0,
                    false,
                    false,
                )?;
                if let Geometry::MiuraSheet { units, .. } = &self.geometry {
                    for (k, u) in units.iter().enumerate() {
                        check_range(
                            &format!("geometry.units[{k}]"),
                            f64::from(*u),
                            1.0,
                            f64::from(MAX_SHEET_UNITS),
                            true,
                            true,
                        )?;
                    }
                }
            }
            Geometry::Pattern { fold, .. } => {
                if !fold.is_empty() {
                    return Err(err(
                        "geometry.fold",
                        "a FOLD file is read relative to its scene file: load the scene from its file",
                    ));
                }
                let p = self.geometry.pattern().expect("a pattern geometry");
                let c = p.check().map_err(|e| err("geometry", e.to_string()))?;
                let size = c.largest_side();
                check_range(
                    "geometry (largest facet side, m)",
                    size,
                    MIN_LENGTH,
                    1e3,
                    true,
                    true,
                )?;
                if self.simulation.fidelity == Fidelity::Rigid {
                    return Err(err("simulation.fidelity", NO_RIGID_PATTERN));
                }
            }
            Geometry::Zfold {
                facet_length,
                facet_width,
                ..
            } => {
                check_range(
                    "geometry.facet_length",
                    *facet_length,
                    MIN_LENGTH,
                    1e3,
                    true,
                    true,
                )?;
                check_range(
                    "geometry.facet_width",
                    *facet_width,
                    MIN_LENGTH,
                    1e3,
                    true,
                    true,
                )?;
            }
        }
        let m = &self.material;
        check_range("material.E", m.young, 0.0, 1e15, false, true)?;
        check_range("material.nu", m.nu, 0.0, 0.5, true, false)?;
        check_range("material.h", m.h, 1e-9, 1.0, true, true)?;
        check_range("material.density", m.density, 0.0, 1e5, false, true)?;
        if self.crease_law.file.is_empty() {
            return Err(err("crease_law.file", "must name a CSV file"));
        }
        for (name, file) in &self.crease_law.laws {
            if file.is_empty() {
                return Err(err(
                    &format!("crease_law.laws.{name}"),
                    "must name a CSV file",
                ));
            }
        }
        match &self.geometry {
            Geometry::Pattern { creases, .. } => {
                for (k, c) in creases.iter().enumerate() {
                    if let Some(name) = &c.law {
                        if !self.crease_law.laws.contains_key(name) {
                            return Err(err(
                                &format!("geometry.creases[{k}].law"),
                                format!("{name:?} is not a law of crease_law.laws"),
                            ));
                        }
                    }
                }
            }
            _ if !self.crease_law.laws.is_empty() => {
                return Err(err(
                    "crease_law.laws",
                    "named laws are for the creases of pattern scenes",
                ));
            }
            _ => {}
        }
        let names = self.geometry.point_names();
        for (i, s) in self.supports.iter().enumerate() {
            if !self.geometry.has_point(&s.at) {
                return Err(err(
                    &format!("supports[{i}].at"),
                    if matches!(self.geometry, Geometry::Pattern { .. }) {
                        format!("{:?} is not a vertex of the pattern (a name of geometry.names or v<k>)", s.at)
                    } else {
                        format!("{:?} is not a point of this geometry ({names:?})", s.at)
                    },
                ));
            }
            for c in &s.fix {
                if !["x", "y", "z"].contains(&c.as_str()) {
                    return Err(err(
                        &format!("supports[{i}].fix"),
                        format!("{c:?} is not one of \"x\", \"y\", \"z\""),
                    ));
                }
            }
        }
        if self.actuators.is_empty() {
            return Err(err("actuators", "at least one actuator is needed"));
        }
        for (i, a) in self.actuators.iter().enumerate() {
            let ok = a
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !a.name.is_empty();
            if !ok {
                return Err(err(
                    &format!("actuators[{i}].name"),
                    format!("{:?} must be letters, digits, underscore", a.name),
                ));
            }
            let fits = matches!(
                (&self.geometry, a.pattern),
                (
                    Geometry::MiuraUnit { .. } | Geometry::MiuraSheet { .. },
                    LoadPattern::DiagonalCorners
                ) | (Geometry::Zfold { .. }, LoadPattern::FreeEdges)
                    | (Geometry::Pattern { .. }, LoadPattern::PointForces)
            );
            if !fits {
                return Err(err(
                    &format!("actuators[{i}].pattern"),
                    format!("{:?} does not apply to this geometry", a.pattern),
                ));
            }
            if a.pattern != LoadPattern::PointForces && !a.edge_forces.is_empty() {
                return Err(err(
                    &format!("actuators[{i}].edge_forces"),
                    "edge forces belong to point_forces actuators of pattern scenes",
                ));
            }
            if a.pattern == LoadPattern::PointForces {
                if a.forces.is_empty() && a.edge_forces.is_empty() {
                    return Err(err(
                        &format!("actuators[{i}].forces"),
                        "point_forces needs at least one force ({ at = \"v3\", force = [fx, fy, fz] }) or edge force ({ edge = [\"v0\", \"v1\"], force_per_length = [fx, fy, fz] })",
                    ));
                }
                for (k, f) in a.edge_forces.iter().enumerate() {
                    for v in &f.edge {
                        if !self.geometry.has_point(v) {
                            return Err(err(
                                &format!("actuators[{i}].edge_forces[{k}].edge"),
                                format!("{v:?} is not a vertex of the pattern"),
                            ));
                        }
                    }
                    for (c, x) in ["x", "y", "z"].iter().zip(f.force_per_length) {
                        check_range(
                            &format!("actuators[{i}].edge_forces[{k}].force_per_length.{c}"),
                            x,
                            -1e8,
                            1e8,
                            true,
                            true,
                        )?;
                    }
                }
                for (k, f) in a.forces.iter().enumerate() {
                    if !self.geometry.has_point(&f.at) {
                        return Err(err(
                            &format!("actuators[{i}].forces[{k}].at"),
                            format!("{:?} is not a vertex of the pattern", f.at),
                        ));
                    }
                    for (c, x) in ["x", "y", "z"].iter().zip(f.force) {
                        check_range(
                            &format!("actuators[{i}].forces[{k}].force.{c}"),
                            x,
                            -1e6,
                            1e6,
                            true,
                            true,
                        )?;
                    }
                }
                if a.forces.iter().all(|f| f.force == [0.0; 3])
                    && a.edge_forces.iter().all(|f| f.force_per_length == [0.0; 3])
                {
                    return Err(err(
                        &format!("actuators[{i}].forces"),
                        "every force is zero",
                    ));
                }
            } else if !a.forces.is_empty() {
                return Err(err(
                    &format!("actuators[{i}].forces"),
                    "forces belong to point_forces actuators",
                ));
            }
            if a.control == ActuatorControl::Displacement {
                let ok = a.reaction.as_ref().is_some_and(|r| {
                    !r.is_empty()
                        && r.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                        && r != &a.name
                });
                if !ok {
                    return Err(err(
                        &format!("actuators[{i}].reaction"),
                        "displacement control needs `reaction`, the name of the load output (letters, digits, underscore; not the input's name)",
                    ));
                }
            }
            check_range(
                &format!("actuators[{i}].full_load"),
                a.full_load,
                0.0,
                1e9,
                true,
                true,
            )?;
        }
        let s = &self.simulation;
        check_range("simulation.stop_time", s.stop_time, 0.0, 1e9, false, true)?;
        check_range("simulation.step_size", s.step_size, 0.0, 1e9, false, true)?;
        check_range(
            "simulation.rho_tolerance",
            s.rho_tolerance,
            0.0,
            1.0,
            true,
            true,
        )?;
        for (k, g) in ["x", "y", "z"].iter().zip(s.gravity) {
            check_range(&format!("simulation.gravity.{k}"), g, -1e3, 1e3, true, true)?;
        }
        let me = &self.mesh;
        // The validated maxima, two to three times the largest meshes the benchmarks and studies
        // ran (Miura-ori 16×16; Z-fold 20×10 and 10×20). Beyond them a build takes hours and
        // gigabytes, which a host would see as a hang.
        for (k, v, max) in [
            ("mesh.n", me.n, MAX_MESH_N),
            ("mesh.nx", me.nx, MAX_MESH_XY),
            ("mesh.ny", me.ny, MAX_MESH_XY),
        ] {
            check_range(k, v as f64, 1.0, max as f64, true, true)?;
        }
        let facets = match &self.geometry {
            Geometry::MiuraSheet { units, .. } => Some(4 * units[0] * units[1]),
            Geometry::Pattern { facets, .. } => Some(facets.len() as u32),
            _ => None,
        };
        if let (Some(f), Fidelity::Flexible) = (facets, self.simulation.fidelity) {
            let elements = u64::from(f) * u64::from(me.n) * u64::from(me.n);
            if elements > u64::from(MAX_ELEMENTS) {
                return Err(err(
                    "mesh.n",
                    format!(
                        "{f} facets of {0} x {0} elements are {elements} elements, more than the {MAX_ELEMENTS} validated",
                        me.n
                    ),
                ));
            }
        }
        check_range(
            "mesh.crease_grading",
            me.crease_grading,
            1.0,
            4.0,
            true,
            true,
        )?;
        check_range(
            "solver.tolerance",
            self.solver.tolerance,
            1e-15,
            1e-2,
            true,
            true,
        )?;
        let so = &self.solver;
        check_range(
            "solver.integrator_tolerance",
            so.integrator_tolerance,
            1e-12,
            1e-1,
            true,
            true,
        )?;
        check_range(
            "solver.spectral_radius",
            so.spectral_radius,
            0.0,
            1.0,
            true,
            true,
        )?;
        check_range(
            "solver.integrator_fixed_step",
            so.integrator_fixed_step,
            0.0,
            1e3,
            true,
            true,
        )?;
        check_range(
            "solver.rayleigh_alpha",
            so.rayleigh_alpha,
            0.0,
            1e6,
            true,
            true,
        )?;
        check_range(
            "solver.rayleigh_beta",
            so.rayleigh_beta,
            0.0,
            1e3,
            true,
            true,
        )?;
        check_range(
            "solver.max_iterations",
            self.solver.max_iterations as f64,
            1.0,
            1e4,
            true,
            true,
        )?;
        check_range(
            "output.vtk_interval",
            self.output.vtk_interval,
            0.0,
            1e9,
            true,
            true,
        )?;
        check_range(
            "output.vtk_subdivisions",
            f64::from(self.output.vtk_subdivisions),
            1.0,
            16.0,
            true,
            true,
        )?;
        if let Some(p) = &self.plan {
            p.validate(&self.actuators)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIURA: &str = include_str!("../../fmu/scenes/miura.toml");
    const ZFOLD: &str = include_str!("../../fmu/scenes/zfold.toml");

    #[test]
    fn built_in_scenes_parse() {
        let m = Scene::from_toml_str(MIURA).unwrap();
        assert_eq!(m.name, "MiuraOri");
        assert_eq!(m.geometry.n_creases(), 4);
        let z = Scene::from_toml_str(ZFOLD).unwrap();
        assert_eq!(z.name, "ZFold");
        // Round trip through the serializer.
        assert_eq!(Scene::from_toml_str(&m.to_toml_string()).unwrap(), m);
    }

    #[test]
    fn unknown_keys_are_rejected_with_their_name() {
        let bad = MIURA.replace("density = 1420.0", "density = 1420.0\ncolour = 3");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key, "colour", "{e}");
        let bad = MIURA.replace("crease_length =", "crease_lenght =");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert!(e.to_string().contains("crease_lenght"), "{e}");
    }

    #[test]
    fn out_of_range_values_name_key_and_range() {
        let bad = MIURA.replace("nu = 0.3", "nu = 0.7");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key, "material.nu");
        assert!(e.to_string().contains("[0, 0.5)"), "{e}");
        let bad = MIURA.replace("sector_angle_deg = 104.0", "sector_angle_deg = 80.0");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key, "geometry.sector_angle_deg", "{e}");
        let sheet = include_str!("../../fmu/scenes/miura_sheet.toml");
        let bad = sheet
            .replace("units = [3, 3]", "units = [8, 8]")
            .replace("n = 4", "n = 8");
        // The mesh matters to the flexible model only.
        assert!(Scene::from_toml_str(&bad).is_ok());
        let bad = bad.replace("fidelity = \"rigid\"", "fidelity = \"flexible\"");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key, "mesh.n", "{e}");
        assert!(e.to_string().contains("4096"), "{e}");
        let bad = sheet.replace("units = [3, 3]", "units = [9, 1]");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert_eq!(e.key, "geometry.units[0]", "{e}");
        let bad = MIURA.replace("at = \"B\"", "at = \"Q\"");
        let e = Scene::from_toml_str(&bad).unwrap_err();
        assert!(e.key.starts_with("supports["), "{e}");
    }
}
