//! The one table of model variables per scene: names, value references, causality, variability,
//! initial, start, unit, description, and what each is bound to. The model description, the
//! get/set dispatch of the FMI shim and the documentation are all generated from it.

use crate::scene::{Fidelity, Geometry, Mode, Scene};
use crate::simulation::Outputs;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    String,
    /// An Enumeration of the named type (accessed through fmi2Get/SetInteger).
    Enumeration(&'static str),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    /// Changes only at communication points (the solver's work of the last step).
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// What a variable reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    Input(usize),
    Output(OutputKey),
    Param(ParamKey),
    /// The solver's work in the last completed step (Integer outputs; no derivatives).
    Work(WorkKey),
}

/// What [`Binding::Work`] reads from [`crate::simulation::WorkCounts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkKey {
    /// 1 while a half model's state is unstable against antisymmetric perturbations.
    SymmetryUnstable,
    Snaps,
    Iterations,
    Increments,
}

/// The value of a work output.
pub fn get_work(w: &crate::simulation::WorkCounts, key: WorkKey) -> i32 {
    let v = match key {
        WorkKey::Snaps => w.snaps,
        WorkKey::Iterations => w.iterations,
        WorkKey::Increments => w.increments,
        WorkKey::SymmetryUnstable => w.symmetry_unstable,
    };
    i32::try_from(v).unwrap_or(i32::MAX)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKey {
    Rho,
    De,
    Theta(usize),
    Phi,
    Disp(usize),
    Force(usize),
    ECrease,
    EStrain,
    EKinetic,
    EDissipated,
    EDamping,
    ENum,
    WExt,
    SigmaVmMax,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKey {
    Fidelity,
    Mode,
    Young,
    Nu,
    Thickness,
    Density,
    CreaseLength,
    SectorAngle,
    FacetLength,
    FacetWidth,
    Mesh,
    MeshX,
    MeshY,
    CreaseGrading,
    CreaseLawFile,
    Tolerance,
    MaxIterations,
    IntegratorTolerance,
    SpectralRadius,
    RayleighAlpha,
    RayleighBeta,
    VtkDirectory,
    VtkInterval,
    VtkSubdivisions,
    RhoTolerance,
    /// A plan FMU's time shift (`plan.shift_time`).
    ShiftTime,
    /// `mesh.half_model` (0 or 1).
    HalfModel,
}

/// A value as held by a variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    String(String),
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub unit: Option<&'static str>,
    pub display_unit: Option<&'static str>,
    pub description: String,
    pub binding: Binding,
}

/// A unit: name, SI base-unit exponents (kg, m, s, rad), display units (name, factor).
pub type UnitDef = (&'static str, [i32; 4], &'static [(&'static str, f64)]);

pub const UNITS: &[UnitDef] = &[
    ("m", [0, 1, 0, 0], &[("mm", 1000.0)]),
    ("N", [1, 1, -2, 0], &[]),
    ("N/m", [1, 0, -2, 0], &[("N/mm", 0.001)]),
    ("rad", [0, 0, 0, 1], &[("deg", 57.29577951308232)]),
    ("J", [1, 2, -2, 0], &[]),
    ("Pa", [1, -1, -2, 0], &[("MPa", 1e-6)]),
    ("kg/m3", [1, -3, 0, 0], &[]),
    ("s", [0, 0, 1, 0], &[]),
    ("1/s", [0, 0, -1, 0], &[]),
];

/// Enumeration types: name, items (name, description), values 1, 2, …
pub const ENUMS: &[(&str, &[(&str, &str)])] = &[
    (
        "Fidelity",
        &[
            ("rigid", "rigid panels with crease springs"),
            ("flexible", "ANCF thin plate facets"),
        ],
    ),
    (
        "Mode",
        &[
            (
                "quasistatic",
                "equilibrium for the input held over each step",
            ),
            ("dynamic", "equations of motion integrated over each step"),
        ],
    ),
];

struct TableBuilder {
    vars: Vec<Variable>,
}

impl TableBuilder {
    fn push(
        &mut self,
        name: &str,
        ty: VarType,
        causality: Causality,
        unit: Option<&'static str>,
        description: &str,
        binding: Binding,
    ) {
        let (variability, initial) = match causality {
            Causality::Input => (Variability::Continuous, None),
            Causality::Output if ty != VarType::Real => {
                (Variability::Discrete, Some(Initial::Calculated))
            }
            Causality::Output => (Variability::Continuous, Some(Initial::Calculated)),
            Causality::Parameter => (Variability::Fixed, Some(Initial::Exact)),
            Causality::CalculatedParameter => (Variability::Fixed, Some(Initial::Calculated)),
        };
        let display_unit = match unit {
            Some("rad") => Some("deg"),
            Some("N/m") => Some("N/mm"),
            _ => None,
        };
        let vr = self.vars.len() as u32 + 1;
        self.vars.push(Variable {
            name: name.into(),
            vr,
            ty,
            causality,
            variability,
            initial,
            unit,
            display_unit,
            description: description.into(),
            binding,
        });
    }
}

/// The variable table of a scene.
/// The validated input range of an actuator, as the documentation states it.
fn input_range(full_load: f64, unit: &str) -> String {
    let f = crate::simulation::INPUT_RANGE_FACTOR;
    if full_load > 0.0 {
        format!(
            "validated for |value| <= {f} x the full load = {:e} {unit}: a step beyond is discarded (fmi2Discard, state unchanged)",
            f * full_load
        )
    } else {
        "no validated range (full load 0)".into()
    }
}

pub fn table(scene: &Scene) -> Vec<Variable> {
    use Causality::*;
    use VarType::*;
    let mut t = TableBuilder { vars: Vec::new() };
    if let Some(plan) = &scene.plan {
        plan_table(&mut t, scene, plan);
        return t.vars;
    }
    for (i, a) in scene.actuators.iter().enumerate() {
        let (unit, desc) = match a.pattern {
            crate::scene::LoadPattern::DiagonalCorners => (
                "N",
                "dragging force F1 at corners F and G along the facet diagonals in the deployment plane; F4 = F1*tan(gamma0/2) at E and H",
            ),
            crate::scene::LoadPattern::FreeEdges => (
                "N/m",
                "dragging load per unit length on both free edges, in the deployment plane, perpendicular to the crease",
            ),
            crate::scene::LoadPattern::PointForces => (
                "N",
                "scale of the actuator's point and edge forces (the scene's forces per unit input, fixed in direction)",
            ),
        };
        let desc = if matches!(scene.geometry, Geometry::MiuraSheet { .. })
            && a.pattern == crate::scene::LoadPattern::DiagonalCorners
        {
            "dragging force F1 at the sheet's corners corner_F and corner_G along the unit's facet diagonals in the deployment plane; F4 = F1*tan(gamma0/2) at corner_E and corner_H"
        } else {
            desc
        };
        if a.control == crate::scene::ActuatorControl::Displacement {
            let udesc = match a.pattern {
                crate::scene::LoadPattern::DiagonalCorners => "work-conjugate displacement of the dragging forces from the initial state, U = u_F + u_G + tan(gamma0/2)*(u_E + u_H), = 2*u1 + 2*tan(gamma0/2)*u4 for a mirror-symmetric deformation (prescribed; the force is the output)",
                crate::scene::LoadPattern::FreeEdges => "work-conjugate displacement of the edge load from the initial state, per unit edge length (prescribed; the load is the output)",
                crate::scene::LoadPattern::PointForces => "work-conjugate displacement of the point and edge forces from the initial state (prescribed; the force scale is the output)",
            };
            let d = format!("{udesc}; {}", input_range(a.full_load, "m"));
            t.push(&a.name, Real, Input, Some("m"), &d, Binding::Input(i));
        } else {
            let d = format!("{desc}; {}", input_range(a.full_load, unit));
            t.push(&a.name, Real, Input, Some(unit), &d, Binding::Input(i));
        }
    }
    for (i, a) in scene.actuators.iter().enumerate() {
        if let (crate::scene::ActuatorControl::Displacement, Some(r)) = (a.control, &a.reaction) {
            let unit = match a.pattern {
                crate::scene::LoadPattern::DiagonalCorners
                | crate::scene::LoadPattern::PointForces => "N",
                crate::scene::LoadPattern::FreeEdges => "N/m",
            };
            t.push(
                r,
                Real,
                Output,
                Some(unit),
                "the load that holds the prescribed displacement (F1 at F and G; F4 = F1*tan(gamma0/2) at E and H)",
                Binding::Output(OutputKey::Force(i)),
            );
        }
    }
    t.push(
        "rho",
        Real,
        Output,
        None,
        "deployment ratio: projected area on the deployment plane / flat area",
        Binding::Output(OutputKey::Rho),
    );
    t.push(
        "d_e",
        Real,
        Output,
        Some("m"),
        "deployment error: largest distance of the structure from the deployment plane",
        Binding::Output(OutputKey::De),
    );
    let nc = scene.geometry.n_creases();
    // A pattern's creases by their vertices and where they lie on the flat sheet.
    let pattern = match &scene.geometry {
        Geometry::MiuraSheet {
            crease_length,
            sector_angle_deg,
            units,
            ..
        } => Some(crate::rigid::sheet::sheet_pattern(
            &crate::rigid::MiuraUnit::new(*crease_length, sector_angle_deg.to_radians()),
            1.0,
            [units[0] as usize, units[1] as usize],
        )),
        Geometry::Pattern { .. } => scene.geometry.pattern(),
        _ => None,
    };
    for c in 0..nc {
        let place = pattern
            .as_ref()
            .and_then(|p| p.creases.get(c).map(|k| (p, k)))
            .map(|(p, k)| {
                let [u, w] = k.vertices;
                let (a, b) = (p.flat[u], p.flat[w]);
                format!(
                    ", {:?} from v{u} to v{w}, flat midpoint ({:.1}, {:.1}) mm",
                    k.assignment,
                    500.0 * (a[0] + b[0]),
                    500.0 * (a[1] + b[1])
                )
                .to_lowercase()
            })
            .unwrap_or_default();
        t.push(
            &format!("theta[{}]", c + 1),
            Real,
            Output,
            Some("rad"),
            &format!(
                "bilateral fold angle of crease {}{place} (pi = flat; length-weighted mean along the crease)",
                c + 1
            ),
            Binding::Output(OutputKey::Theta(c)),
        );
    }
    match &scene.geometry {
        Geometry::MiuraUnit { .. } | Geometry::MiuraSheet { .. } => {
            t.push(
                "u1",
                Real,
                Output,
                Some("m"),
                "displacement of corner F along F1 from the rest state (G moves alike)",
                Binding::Output(OutputKey::Disp(0)),
            );
            t.push(
                "u4",
                Real,
                Output,
                Some("m"),
                "displacement of corner E along F4 from the rest state (H moves alike)",
                Binding::Output(OutputKey::Disp(1)),
            );
        }
        Geometry::Pattern { .. } => {
            t.push(
                "u",
                Real,
                Output,
                Some("m"),
                "displacement of the first actuator's first loaded vertex along its force from the rest state",
                Binding::Output(OutputKey::Disp(0)),
            );
        }
        Geometry::Zfold { .. } => {
            t.push(
                "phi",
                Real,
                Output,
                Some("rad"),
                "unilateral deployment angle theta/2 at the crease",
                Binding::Output(OutputKey::Phi),
            );
            t.push(
                "u",
                Real,
                Output,
                Some("m"),
                "displacement of a loaded edge along its load from the rest state",
                Binding::Output(OutputKey::Disp(0)),
            );
        }
    }
    for (name, key, desc) in [
        (
            "E_crease",
            OutputKey::ECrease,
            "energy stored in the creases, relative to the zero-moment angle",
        ),
        (
            "E_strain",
            OutputKey::EStrain,
            "strain energy of the facets (0 for rigid panels)",
        ),
        ("E_kinetic", OutputKey::EKinetic, "kinetic energy"),
        (
            "E_dissipated",
            OutputKey::EDissipated,
            "energy dissipated since initialization (hard stops; quasi-static steps; flexible dynamics: E_damping + E_num)",
        ),
        (
            "E_damping",
            OutputKey::EDamping,
            "flexible dynamics: energy dissipated by the Rayleigh damping, integrated from v'Cv",
        ),
        (
            "E_num",
            OutputKey::ENum,
            "flexible dynamics: numerical dissipation of the integrator, W_ext - dE_strain - dE_crease - E_kinetic - E_damping",
        ),
        (
            "W_ext",
            OutputKey::WExt,
            "work done by the actuators since initialization",
        ),
    ] {
        t.push(name, Real, Output, Some("J"), desc, Binding::Output(key));
    }
    t.push(
        "sigma_vm_max",
        Real,
        Output,
        Some("Pa"),
        "largest von Mises stress in the facets (0 for rigid panels)",
        Binding::Output(OutputKey::SigmaVmMax),
    );
    t.push(
        "fidelity",
        Enumeration("Fidelity"),
        Parameter,
        None,
        "facet model",
        Binding::Param(ParamKey::Fidelity),
    );
    t.push(
        "mode",
        Enumeration("Mode"),
        Parameter,
        None,
        "quasi-static equilibrium per step or dynamics",
        Binding::Param(ParamKey::Mode),
    );
    t.push(
        "E",
        Real,
        Parameter,
        Some("Pa"),
        "Young's modulus of the membrane",
        Binding::Param(ParamKey::Young),
    );
    t.push(
        "nu",
        Real,
        Parameter,
        None,
        "Poisson's ratio of the membrane",
        Binding::Param(ParamKey::Nu),
    );
    t.push(
        "h",
        Real,
        Parameter,
        Some("m"),
        "membrane thickness",
        Binding::Param(ParamKey::Thickness),
    );
    t.push(
        "density",
        Real,
        Parameter,
        Some("kg/m3"),
        "membrane density",
        Binding::Param(ParamKey::Density),
    );
    match &scene.geometry {
        Geometry::MiuraUnit { .. } | Geometry::MiuraSheet { .. } => {
            t.push(
                "L",
                Real,
                Parameter,
                Some("m"),
                "crease length (side of the rhombic facets)",
                Binding::Param(ParamKey::CreaseLength),
            );
            t.push(
                "gamma0",
                Real,
                Parameter,
                Some("rad"),
                "obtuse sector angle of the facets",
                Binding::Param(ParamKey::SectorAngle),
            );
        }
        Geometry::Pattern { .. } => {}
        Geometry::Zfold { .. } => {
            t.push(
                "facet_length",
                Real,
                Parameter,
                Some("m"),
                "facet length in the deployment direction",
                Binding::Param(ParamKey::FacetLength),
            );
            t.push(
                "facet_width",
                Real,
                Parameter,
                Some("m"),
                "facet width along the crease (crease length)",
                Binding::Param(ParamKey::FacetWidth),
            );
            t.push(
                "mesh_x",
                Integer,
                Parameter,
                None,
                "flexible model: elements per facet along the deployment direction",
                Binding::Param(ParamKey::MeshX),
            );
            t.push(
                "mesh_y",
                Integer,
                Parameter,
                None,
                "flexible model: elements per facet along the crease",
                Binding::Param(ParamKey::MeshY),
            );
        }
    }
    if !matches!(scene.geometry, Geometry::Zfold { .. }) {
        t.push(
            "mesh",
            Integer,
            Parameter,
            None,
            "flexible model: elements along each facet edge",
            Binding::Param(ParamKey::Mesh),
        );
    }
    t.push(
        "mesh_crease_grading",
        Real,
        Parameter,
        None,
        "flexible model: power grading p >= 1 of the facet meshes towards the creases (node fractions t^p from a crease; 1 = uniform)",
        Binding::Param(ParamKey::CreaseGrading),
    );
    t.push(
        "crease_law_file",
        String,
        Parameter,
        None,
        "crease law CSV in the FMU resources (phi in deg, M in N*m/m)",
        Binding::Param(ParamKey::CreaseLawFile),
    );
    t.push(
        "tolerance",
        Real,
        Parameter,
        None,
        "relative tolerance of equilibrium solves and of the time integrator",
        Binding::Param(ParamKey::Tolerance),
    );
    t.push(
        "max_iterations",
        Integer,
        Parameter,
        None,
        "maximum Newton iterations per solve",
        Binding::Param(ParamKey::MaxIterations),
    );
    for (name, unit, desc, key) in [
        (
            "integrator_tolerance",
            None,
            "flexible dynamics: local position error per time step, relative to the structure's size",
            ParamKey::IntegratorTolerance,
        ),
        (
            "spectral_radius",
            None,
            "flexible dynamics: generalized-alpha spectral radius at infinite frequency (1 = no numerical dissipation)",
            ParamKey::SpectralRadius,
        ),
        (
            "rayleigh_alpha",
            Some("1/s"),
            "flexible dynamics: mass-proportional Rayleigh damping",
            ParamKey::RayleighAlpha,
        ),
        (
            "rayleigh_beta",
            Some("s"),
            "flexible dynamics: stiffness-proportional Rayleigh damping (tangent at the initial state)",
            ParamKey::RayleighBeta,
        ),
    ] {
        t.push(name, Real, Parameter, unit, desc, Binding::Param(key));
    }
    t.push(
        "vtk_directory",
        String,
        Parameter,
        None,
        "flexible model: directory for a ParaView series of the deformed membrane (<instance name>.pvd, a frame per communication point, see vtk_interval); empty: none",
        Binding::Param(ParamKey::VtkDirectory),
    );
    t.push(
        "vtk_interval",
        Real,
        Parameter,
        Some("s"),
        "least simulated time between two ParaView frames (0: every communication point)",
        Binding::Param(ParamKey::VtkInterval),
    );
    t.push(
        "vtk_subdivisions",
        Integer,
        Parameter,
        None,
        "sample intervals per element edge in the ParaView frames (1 to 16; the ANCF field is cubic)",
        Binding::Param(ParamKey::VtkSubdivisions),
    );
    // Last, so that the value references of the earlier variables stay as they were.
    for (name, key, desc) in [
        (
            "solver_snaps",
            WorkKey::Snaps,
            "snaps in the last communication step: jumps of the flexible quasi-static path to a neighbouring stable equilibrium past a limit point (each is logged, category logEvents, with its input (of the first actuator) and jump); 0 for rigid models and in dynamics",
        ),
        (
            "solver_iterations",
            WorkKey::Iterations,
            "solver iterations of the last communication step (flexible: minimizer iterations quasi-statically, Newton iterations in dynamics; 0 for rigid models)",
        ),
        (
            "solver_increments",
            WorkKey::Increments,
            "solver increments of the last communication step (flexible: path increments quasi-statically, accepted and rejected; time steps in dynamics; 0 for rigid models)",
        ),
    ] {
        t.push(name, Integer, Output, None, desc, Binding::Work(key));
    }
    t.push(
        "rho_tolerance",
        Real,
        Parameter,
        None,
        "fidelity from a tolerance: when > 0, the model is built with the fidelity, mesh and grading of the cheapest setting whose measured error in rho (from 10% of the load on, against a converged reference) is within it, whatever those parameters are set to (they read back as set); measured on the shipped Miura-ori unit and Z-fold, quasi-static; the choice is logged, and fmi2ExitInitializationMode returns a warning where the data do not apply or no setting meets it (0: off)",
        Binding::Param(ParamKey::RhoTolerance),
    );
    if matches!(scene.geometry, Geometry::MiuraUnit { .. }) {
        t.push(
            "half_model",
            Integer,
            Parameter,
            None,
            "flexible, quasi-static under force control: 1 = the symmetric half model (the facets on one side of the mirror plane y = 0, where creases x1 and x3 lie): the unit held in z at D as well as at B (the paper holds B alone, which then carries the loads' moment about y and makes the whole unit asymmetric: up to 0.034 in rho and 3.9 deg in the crease angles on 4x4 to 8x8 meshes, p = 3; the half model logs this as a warning at initialization); on the unit held at B and D it equals the whole unit (rho within 1e-6) at 1.3 to 2.7x less cost, and each accepted state is checked for stability against antisymmetric perturbations (symmetry_unstable, logged with its input); 0 = the whole unit",
            Binding::Param(ParamKey::HalfModel),
        );
        t.push(
            "symmetry_unstable",
            Integer,
            Output,
            None,
            "half model (half_model = 1): 1 while the state is unstable against antisymmetric perturbations (the whole unit is off the symmetric branch there, and the outputs are of the symmetric branch only; each change is logged with its input); always 0 for the whole unit",
            Binding::Work(WorkKey::SymmetryUnstable),
        );
    }
    t.vars
}

/// The variables of a plan FMU: the planned input, the deployment ratio it aims at, the time
/// shift.
fn plan_table(t: &mut TableBuilder, scene: &Scene, plan: &crate::scene::ForcePlan) {
    use Causality::*;
    use VarType::*;
    let (i, a) = scene
        .actuators
        .iter()
        .enumerate()
        .find(|(_, a)| a.name == plan.input)
        .expect("a validated plan names an actuator");
    let unit = match (a.control, a.pattern) {
        (crate::scene::ActuatorControl::Displacement, _) => "m",
        (_, crate::scene::LoadPattern::FreeEdges) => "N/m",
        _ => "N",
    };
    let (t0, t1) = (plan.time[0], plan.time[plan.time.len() - 1]);
    t.push(
        &plan.input,
        Real,
        Output,
        Some(unit),
        &format!(
            "planned input {} at t - shift_time: linear between the plan's {} samples over {t0}..{t1} s, held beyond them; connect it to the structure FMU's input of the same name",
            plan.input,
            plan.time.len()
        ),
        Binding::Output(OutputKey::Force(i)),
    );
    t.push(
        "rho_ref",
        Real,
        Output,
        None,
        "the deployment ratio the plan aims at, at t - shift_time (a reference for feedback)",
        Binding::Output(OutputKey::Rho),
    );
    t.push(
        "shift_time",
        Real,
        Parameter,
        Some("s"),
        "the table is read at t - shift_time: a negative value leads the plan, e.g. -h to make up for a master's one-step delay of the connection when the driven FMU is quasi-static (its state at t_k+1 is the equilibrium for the input set at t_k)",
        Binding::Param(ParamKey::ShiftTime),
    );
}

/// Reads a parameter from the scene.
pub fn get_param(scene: &Scene, key: ParamKey) -> Value {
    use Value::*;
    let g = &scene.geometry;
    match key {
        ParamKey::Fidelity => Integer(match scene.simulation.fidelity {
            Fidelity::Rigid => 1,
            Fidelity::Flexible => 2,
        }),
        ParamKey::Mode => Integer(match scene.simulation.mode {
            Mode::Quasistatic => 1,
            Mode::Dynamic => 2,
        }),
        ParamKey::Young => Real(scene.material.young),
        ParamKey::Nu => Real(scene.material.nu),
        ParamKey::Thickness => Real(scene.material.h),
        ParamKey::Density => Real(scene.material.density),
        ParamKey::CreaseLength => match g {
            Geometry::MiuraUnit { crease_length, .. }
            | Geometry::MiuraSheet { crease_length, .. } => Real(*crease_length),
            _ => Real(f64::NAN),
        },
        ParamKey::SectorAngle => match g {
            Geometry::MiuraUnit {
                sector_angle_deg, ..
            }
            | Geometry::MiuraSheet {
                sector_angle_deg, ..
            } => Real(sector_angle_deg.to_radians()),
            _ => Real(f64::NAN),
        },
        ParamKey::FacetLength => match g {
            Geometry::Zfold { facet_length, .. } => Real(*facet_length),
            _ => Real(f64::NAN),
        },
        ParamKey::FacetWidth => match g {
            Geometry::Zfold { facet_width, .. } => Real(*facet_width),
            _ => Real(f64::NAN),
        },
        ParamKey::Mesh => Integer(scene.mesh.n as i32),
        ParamKey::MeshX => Integer(scene.mesh.nx as i32),
        ParamKey::MeshY => Integer(scene.mesh.ny as i32),
        ParamKey::CreaseLawFile => String(scene.crease_law.file.clone()),
        ParamKey::Tolerance => Real(scene.solver.tolerance),
        ParamKey::CreaseGrading => Real(scene.mesh.crease_grading),
        ParamKey::MaxIterations => Integer(scene.solver.max_iterations as i32),
        ParamKey::IntegratorTolerance => Real(scene.solver.integrator_tolerance),
        ParamKey::SpectralRadius => Real(scene.solver.spectral_radius),
        ParamKey::RayleighAlpha => Real(scene.solver.rayleigh_alpha),
        ParamKey::RayleighBeta => Real(scene.solver.rayleigh_beta),
        ParamKey::VtkDirectory => String(scene.output.vtk_directory.clone()),
        ParamKey::VtkInterval => Real(scene.output.vtk_interval),
        ParamKey::VtkSubdivisions => Integer(scene.output.vtk_subdivisions as i32),
        ParamKey::RhoTolerance => Real(scene.simulation.rho_tolerance),
        ParamKey::ShiftTime => Real(scene.plan.as_ref().map_or(f64::NAN, |p| p.shift_time)),
        ParamKey::HalfModel => Integer(i32::from(scene.mesh.half_model)),
    }
}

/// Writes a parameter into the scene, then validates the scene; on any problem the scene is left
/// unchanged and the message names the variable and the accepted range.
pub fn set_param(scene: &mut Scene, name: &str, key: ParamKey, v: &Value) -> Result<(), String> {
    let mut s = scene.clone();
    let bad = || format!("{name}: wrong value type {v:?}");
    match (key, v) {
        (ParamKey::Fidelity, Value::Integer(i)) => {
            s.simulation.fidelity = match i {
                1 => Fidelity::Rigid,
                2 => Fidelity::Flexible,
                _ => {
                    return Err(format!(
                        "{name}: {i} is not an item of Fidelity (1 rigid, 2 flexible)"
                    ))
                }
            }
        }
        (ParamKey::Mode, Value::Integer(i)) => {
            s.simulation.mode = match i {
                1 => Mode::Quasistatic,
                2 => Mode::Dynamic,
                _ => {
                    return Err(format!(
                        "{name}: {i} is not an item of Mode (1 quasistatic, 2 dynamic)"
                    ))
                }
            }
        }
        (ParamKey::Young, Value::Real(x)) => s.material.young = *x,
        (ParamKey::Nu, Value::Real(x)) => s.material.nu = *x,
        (ParamKey::Thickness, Value::Real(x)) => s.material.h = *x,
        (ParamKey::Density, Value::Real(x)) => s.material.density = *x,
        (ParamKey::CreaseLength, Value::Real(x)) => match &mut s.geometry {
            Geometry::MiuraUnit { crease_length, .. }
            | Geometry::MiuraSheet { crease_length, .. } => *crease_length = *x,
            _ => return Err(bad()),
        },
        (ParamKey::SectorAngle, Value::Real(x)) => match &mut s.geometry {
            Geometry::MiuraUnit {
                sector_angle_deg, ..
            }
            | Geometry::MiuraSheet {
                sector_angle_deg, ..
            } => *sector_angle_deg = x.to_degrees(),
            _ => return Err(bad()),
        },
        (ParamKey::FacetLength, Value::Real(x)) => match &mut s.geometry {
            Geometry::Zfold { facet_length, .. } => *facet_length = *x,
            _ => return Err(bad()),
        },
        (ParamKey::FacetWidth, Value::Real(x)) => match &mut s.geometry {
            Geometry::Zfold { facet_width, .. } => *facet_width = *x,
            _ => return Err(bad()),
        },
        (
            ParamKey::Mesh | ParamKey::MeshX | ParamKey::MeshY | ParamKey::MaxIterations,
            Value::Integer(i),
        ) => {
            if *i < 1 {
                return Err(format!("{name}: {i} must be at least 1"));
            }
            let u = *i as u32;
            match key {
                ParamKey::Mesh => s.mesh.n = u,
                ParamKey::MeshX => s.mesh.nx = u,
                ParamKey::MeshY => s.mesh.ny = u,
                _ => s.solver.max_iterations = u,
            }
        }
        (ParamKey::CreaseLawFile, Value::String(f)) => {
            if f.contains("..") || f.starts_with('/') || f.contains('\\') {
                return Err(format!(
                    "{name}: {f:?} must be a file name inside the FMU resources"
                ));
            }
            s.crease_law.file = f.clone()
        }
        (ParamKey::Tolerance, Value::Real(x)) => s.solver.tolerance = *x,
        (ParamKey::CreaseGrading, Value::Real(x)) => s.mesh.crease_grading = *x,
        (ParamKey::IntegratorTolerance, Value::Real(x)) => s.solver.integrator_tolerance = *x,
        (ParamKey::SpectralRadius, Value::Real(x)) => s.solver.spectral_radius = *x,
        (ParamKey::RayleighAlpha, Value::Real(x)) => s.solver.rayleigh_alpha = *x,
        (ParamKey::RayleighBeta, Value::Real(x)) => s.solver.rayleigh_beta = *x,
        (ParamKey::VtkDirectory, Value::String(d)) => s.output.vtk_directory = d.clone(),
        (ParamKey::VtkInterval, Value::Real(x)) => s.output.vtk_interval = *x,
        (ParamKey::RhoTolerance, Value::Real(x)) => s.simulation.rho_tolerance = *x,
        (ParamKey::ShiftTime, Value::Real(x)) => match s.plan.as_mut() {
            Some(p) => p.shift_time = *x,
            None => return Err(bad()),
        },
        (ParamKey::HalfModel, Value::Integer(i)) => {
            s.mesh.half_model = match i {
                0 => false,
                1 => true,
                _ => {
                    return Err(format!(
                        "{name}: {i} must be 0 (whole unit) or 1 (half model)"
                    ))
                }
            }
        }
        (ParamKey::VtkSubdivisions, Value::Integer(i)) => {
            if !(1..=16).contains(i) {
                return Err(format!("{name}: {i} must be in 1..=16"));
            }
            s.output.vtk_subdivisions = *i as u32
        }
        _ => return Err(bad()),
    }
    s.validate().map_err(|e| format!("{name}: {}", e.message))?;
    *scene = s;
    Ok(())
}

/// Reads an output.
pub fn get_output(o: &Outputs, key: OutputKey) -> f64 {
    match key {
        OutputKey::Rho => o.rho,
        OutputKey::De => o.d_e,
        OutputKey::Theta(i) => o.theta.get(i).copied().unwrap_or(f64::NAN),
        OutputKey::Phi => 0.5 * o.theta.first().copied().unwrap_or(f64::NAN),
        OutputKey::Disp(i) => o.actuator_disp.get(i).copied().unwrap_or(f64::NAN),
        OutputKey::Force(i) => o.actuator_force.get(i).copied().unwrap_or(f64::NAN),
        OutputKey::ECrease => o.e_crease,
        OutputKey::EStrain => o.e_strain,
        OutputKey::EKinetic => o.e_kinetic,
        OutputKey::EDissipated => o.e_dissipated,
        OutputKey::EDamping => o.e_damping,
        OutputKey::ENum => o.e_num,
        OutputKey::WExt => o.w_ext,
        OutputKey::SigmaVmMax => o.sigma_vm_max,
    }
}

/// Markdown documentation of a table (for the FMU's documentation and the README).
pub fn markdown(vars: &[Variable]) -> String {
    let mut s =
        String::from("| name | causality | type | unit | description |\n|---|---|---|---|---|\n");
    for v in vars {
        s.push_str(&format!(
            "| `{}` | {:?} | {:?} | {} | {} |\n",
            v.name,
            v.causality,
            v.ty,
            v.unit.unwrap_or("1"),
            v.description
        ));
    }
    s
}
