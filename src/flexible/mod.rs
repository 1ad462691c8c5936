//! Flexible models (fidelity = flexible): ANCF thin plate facets joined at creases by shared
//! position and along-crease gradient (Eq. 3, d_c = 0) and loaded by the crease springs of the
//! moment–angle law (Eq. 4).
//!
//! Initialization is the form-finding of §3.2 (Fig. 6): the rigid rest state e0ʳ is the
//! stress-free reference, and Newton iterations on Q_s + Q_c = 0 from it give the prestressed
//! equilibrium e0ᶠ, the starting state. Quasi-static steps then follow the path of stable
//! equilibria from the last converged state to the new input in adaptive increments, each a
//! minimization of the potential energy ([`crate::solve::minimize`]): past a limit point or a
//! bifurcation the structure snaps to the neighbouring stable equilibrium, as a slowly loaded real
//! one does. The input is the actuator force, or under `control = "displacement"` the
//! work-conjugate displacement U of the load pattern (the force is then an output). Where no
//! stable equilibrium is found the step fails and the state is unchanged (fmi2Discard).

pub mod layout;

use crate::assembly::SparseMatrix;
use crate::crease::CreaseLaw;
use crate::element::{PlateMaterial, Quadrature, Vec36};
use crate::mesh::{slot, Facet, Refine};
use crate::problem::{CreaseCouple, EdgeSupport, Load, NodeCoord, PlateProblem, StaticModel};
use crate::rigid::mechanism::projected_area;
use crate::rigid::RigidModel;
use crate::scene::{ActuatorControl, Mode, Scene, SceneError};
use crate::simulation::{BuildError, Model, Outputs, State, StepError, VonMisesSample};
use crate::solve::dynamics::{DynError, DynState, Integrator, IntegratorOptions, StepCounters};
use crate::solve::linear::SparseSolver;
use crate::solve::minimize::{minimize, Control, EnergySystem, IterationMatrix, MinimizeOptions};
use crate::solve::newton::{newton_solve, NewtonOptions, NonlinearSystem, SolveError};
use crate::solve::Counters;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

use layout::{Layout, Place, UnitLoad};
use nalgebra::Vector3;

/// What form-finding reports.
#[derive(Clone, Debug, Default)]
pub struct FormFinding {
    pub iterations: usize,
    pub residual: f64,
}

/// Parameters of the path following of flexible models: plain data, lengths relative to the
/// structure's size ([`Layout::size`]) and increments relative to the actuator's full load, so
/// that crease patterns of any size behave alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathParameters {
    /// Largest node motion of an accepted increment, × size (default 0.1); a longer increment
    /// is cut in half. The next increment aims at half of it. It also sets how densely a
    /// recorded path (`membrane study`, `membrane plan`) samples the steep start. Measured at
    /// 0.2 (`membrane bench --paths`, tangents / factorizations, 0.1 against 0.2): 4×4 356/408
    /// → 287/347, 6×6 308/325 → 238/279, 8×8 341/369 → 285/351, 10×10 482/640 → 391/531, 16×16
    /// 669/1033 → 525/784, Z-fold 20×10 158/191 → 158/205, the same equilibria (where
    /// `scripts/compare_paths.py` flagged a difference, a direct run in small steps to that
    /// load reaches the new path's point: the old path's linear interpolation was off); but
    /// the sparser recorded paths interpolate worse: the plan from the 4×4 path replays within
    /// 5.5e-3 of its line instead of 4.0e-3, and 16 instead of 24 of 25 displacement-driven
    /// points lie within 5e-4 of the interpolated force-driven path (`tests/flexible_models.rs`;
    /// at 0.15: 5.5e-3). Exact Newton from the tangent predictor (a new tangent every iteration,
    /// full steps) takes 3, 4, 5 and 7 tangents to the tolerance for increments that move the
    /// 8×8 unit's nodes by 0.5, 1.0, 1.9 and 3.6 mm, and leaves the stable region at 5.5 mm.
    pub max_motion: f64,
    /// Largest distance, × size, of an increment's solution from its predictor (default 0.05):
    /// farther, the path is not smooth over the increment (a jump), which is cut in half
    /// until it persists at the smallest increment (a snap). Under displacement control,
    /// which has no predictor, the increment's whole motion is held to this.
    pub jump_motion: f64,
    /// Load increment, × the input scale (default 1e-3), down to which a jump is cut: one that
    /// persists at this size is a snap (a jump between stable branches at a fixed load),
    /// located to this resolution of the load.
    pub snap_resolution: f64,
    /// Smallest load increment of a smooth stretch, × the input scale (default 1e-5): the
    /// first increment and the floor of the increments' adaptation (the start of the Miura-ori
    /// path is steep: ρ doubles within 1e-3 of the load).
    pub min_increment: f64,
    /// Smallest increment of U under displacement control, × `jump_motion` × size
    /// (default 1e-3).
    pub displacement_resolution: f64,
    /// Largest node motion of one minimizer iteration, × `jump_motion` × size (default 5).
    pub max_step: f64,
    /// An iteration that reduces the residual by less than this factor triggers a new tangent
    /// (default 0.5; see [`MinimizeOptions::refresh_ratio`]).
    pub refresh_ratio: f64,
    /// Node motion from the last certified tangent, × size, up to which a converged increment is
    /// accepted as stable without a new tangent, and under which the kept factor serves as the
    /// iteration matrix from the start of an increment (default 0.002, 0.1 mm on the 50 mm
    /// Miura-ori unit; see [`MinimizeOptions::stale_motion`]). The small steps of a controller's
    /// loop then cost about a residual and a solve; a loss of stability is seen at the latest
    /// after this much motion. 0 certifies every increment.
    pub stale_motion: f64,
    /// Where no extrapolation applies, an increment starts from the tangent predictor of the
    /// kept factor (default true).
    pub tangent_predictor: bool,
    /// Degree of the polynomial through the last converged points of the path (kept across
    /// steps in [`State::path`]) that predicts the next one (1 is the secant; default 0: none,
    /// the tangent predictor). Measured on the Miura-ori ramp (`membrane bench --paths`), the
    /// tangent predictor needs the fewest tangents: at 8×8, 551 against 621 (secant) and 987
    /// (quadratic), with 719, 782 and 1701 factorizations. An extrapolation through points of
    /// a path that turns leaves the stable branch by more than the tangent does, and the
    /// minimizer pays for it with shifted (Levenberg–Marquardt) steps. The recorded paths
    /// (`scripts/compare_paths.py`) stay within 7.6e-5 (4×4) and 5.4e-4 (8×8) in ρ and
    /// 0.026° in the crease angles of those of the old solver (92c496b).
    pub predictor_order: usize,
    /// Degree of the polynomial through the last converged points that predicts an increment
    /// as long as their closest spacing (within 25%), in the direction they run, and small
    /// (see `extrapolation_motion`): the
    /// communication steps of a controller or of a fixed-step master (default 3; 0: as other
    /// increments). Evenly spaced points are where extrapolation is at its best. A 1 mN step
    /// of the 4×4 unit at 0.5 N starts from a residual 270 times smaller than from the
    /// tangent predictor, whose straight line stretches the membranes of the folding facets to
    /// second order, and it converges with the kept factor, without a tangent: 0.8–0.9 ms a
    /// step against 4.0–4.3 ms (`scripts/bench_stepping.py`, 2026-12-23). An extrapolation the
    /// solution does not follow (off by more than half the step's motion: near a bifurcation
    /// it can start the minimizer in another branch's basin) is discarded and the increment
    /// taken again from the last state with the tangent predictor.
    pub uniform_order: usize,
    /// The uniform increments' extrapolation applies where the last increment moved the nodes
    /// by at most this, × size (default 0.002, the `stale_motion`: 0.1 mm on the Miura-ori
    /// unit). The ramp's increments (5% of the size) are not such steps: with 0.02 its 8×8
    /// path took 389 tangents instead of 341 (`membrane bench --paths`).
    pub extrapolation_motion: f64,
    /// ... and where the increment is at most this × the input scale (default 0.01): the
    /// steps of a controller or of a fixed-step master, not a coarse ramp's. The Z-fold's
    /// 20-step ramp, whose last steps move the nodes by less than `extrapolation_motion`,
    /// took 271 tangents and 695 factorizations with the cubic against 186 and 257 with the
    /// tangent predictor (`membrane bench --paths`): near flat, the cubic's start needs
    /// shifted tangents.
    pub extrapolation_increment: f64,
    /// An increment longer than the snap resolution is abandoned as a jump (and cut) as soon
    /// as an accepted iterate lies farther than this × the jump limit from its predictor
    /// (default 1, the jump test itself): its solution would be discarded anyway, and the
    /// minimizer's way across a snap takes tens of iterations (10×10: attempts abandoned after
    /// 38–54 iterations instead of crossing in 60–80; at 2 none was abandoned, the crossings
    /// end 3.3–4.1 mm from the predictor). Infinite: every increment solved to the end.
    pub jump_abandon: f64,
    /// Minimizer iterations after which an increment longer than the snap resolution is
    /// abandoned and cut (default 60). A smooth increment of the Miura-ori ramp takes at most
    /// 25 up to 16×16 elements per facet, but some converge slowly within the jump limit (the
    /// uniform 8×8 mesh at 1 N: 60 iterations); the minimizations that do not converge in 200
    /// are what this stops (16×16: 698 tangents and 1235 factorizations at 60, 810 and 1413 at
    /// 40, 1646 and 3291 without; the uniform 8×8 path 1025 iterations at 60, 1103 at 40).
    /// At the snap resolution the minimizer's own limit applies.
    pub cut_iterations: usize,
    /// An increment longer than the snap resolution is also abandoned and cut when its
    /// minimization is stuck: over 8 iterations the residual fell by less than 1% while no
    /// step moved the nodes by more than this × size (default 1e-8, 0.5 nm on the unit; see
    /// [`MinimizeOptions::stall_motion`]). 0: never. On the 16×16 ramp a minimization with
    /// steps of 3e-8 m down to 1e-21 m (shifts of 1e13 to 1e30) ended after 23 iterations
    /// instead of 60 (698 → 660 tangents, 1235 → 1000 factorizations, before the crawl rule
    /// below). At 1e-5 the Z-fold's slow but
    /// converging shifted crawls (steps of 2e-7 m) were stopped too: 186 → 333 tangents.
    pub stall_motion: f64,
    /// An increment abandoned as a jump (`jump_abandon`) after more than this many minimizer
    /// iterations is retried at the snap resolution rather than at half its length (default
    /// 10): the minimizer was crawling, as it does across a snap, and a half as long
    /// increment usually crawls as far again before it is abandoned. Abandoned sooner: halved
    /// (a smooth but curved stretch, which a shorter increment resolves). An increment that
    /// fails to converge is halved. Measured (`membrane bench --paths`, with the stall exit
    /// above), tangents / factorizations: 4×4 389/466 → 356/415, 8×8 341/376 unchanged,
    /// 10×10 638/937 → 459/593 (attempts at the snap near 0.98 N abandoned after 38–54
    /// iterations, now once instead of two or three times), Z-fold unchanged, 16×16 660/1000
    /// → 878/1578: its stretch of indefinite tangents at 0.63–0.79 N is crossed by another
    /// sequence of increments, four of which run 60 iterations without converging. The
    /// 16×16 figure swings with small changes of these rules (660–878 tangents).
    pub crawl_iterations: usize,
}

impl Default for PathParameters {
    fn default() -> Self {
        PathParameters {
            max_motion: 0.1,
            jump_motion: 0.05,
            snap_resolution: 1e-3,
            min_increment: 1e-5,
            displacement_resolution: 1e-3,
            max_step: 5.0,
            refresh_ratio: 0.5,
            stale_motion: 0.002,
            tangent_predictor: true,
            predictor_order: 0,
            uniform_order: 3,
            extrapolation_motion: 0.002,
            extrapolation_increment: 0.01,
            jump_abandon: 1.0,
            cut_iterations: 60,
            stall_motion: 1e-8,
            crawl_iterations: 10,
        }
    }
}

/// The next increment after one of `increment` was abandoned as a jump after `iterations`
/// minimizer iterations: half as long, or the snap resolution `snap` when the minimizer was
/// crawling (more than `crawl_iterations`, [`PathParameters::crawl_iterations`]).
fn cut_increment(increment: f64, iterations: usize, snap: f64, crawl_iterations: usize) -> f64 {
    let half = 0.5 * increment.abs();
    if iterations > crawl_iterations {
        // Just below the resolution, so that the rounding of s + ds − s cannot make the retry
        // an increment longer than it (which would be abandoned and halved again).
        half.min(snap * (1.0 - 1e-9))
    } else {
        half
    }
}

/// [`State::hist`] of a quasi-static step's end: the minimizer's shift memory
/// ([`IterationMatrix::shift_memory`]), empty when it has none.
fn quasi_static_history(kept: &IterationMatrix) -> Vec<f64> {
    let mu = kept.shift_memory();
    if mu > 0.0 {
        vec![mu]
    } else {
        Vec::new()
    }
}

/// The fold angle at one crease couple ([`FlexibleModel::crease_profile`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreaseSample {
    /// Crease index (scene order).
    pub crease: usize,
    /// Distance from the crease's end at the vertex (m, reference state).
    pub distance: f64,
    /// Fold angle θ (rad).
    pub theta: f64,
    /// Tributary crease length of the couple (m).
    pub length: f64,
}

/// A flexible model of a scene.
pub struct FlexibleModel {
    pub sys: StaticModel,
    /// The kept iteration matrix (workspace; rebuilt from [`State::lin`] after a restore).
    kept: IterationMatrix,
    /// The internal energy (strain + creases) of the last state a quasi-static step ended in,
    /// with that state's unknowns (workspace: the next step starts there and need not
    /// evaluate it again).
    internal_energy: (Vec<f64>, f64),
    /// A factor of the tangent at the state for output derivatives, where the kept one is not
    /// (workspace, made on the first request).
    sensitivity: Option<IterationMatrix>,
    /// Path-following parameters.
    pub path: PathParameters,
    /// Increments of the last step (accepted and rejected).
    pub last_increments: usize,
    /// The converged points before the current one (load control), handed from the state to
    /// the predictor of [`Self::trace_path`] and back.
    prior: Vec<(f64, Vec<f64>)>,
    pub layout: Layout,
    newton: NewtonOptions,
    /// Full-slot load vector per unit input (for the work).
    unit_load: Vec<f64>,
    /// Reduced load vector of each actuator at unit input (the first is `sys.load`).
    unit_loads: Vec<Vec<f64>>,
    outline_nodes: Vec<usize>,
    disp_nodes: Vec<(Vec<usize>, Vector3<f64>)>,
    disp_rest: Vec<f64>,
    n_creases: usize,
    pub form_finding: FormFinding,
    /// Newton iterations of the last step (all sub-increments).
    pub last_iterations: usize,
    /// Sum of |unit load| over the slots: U per metre of motion of the loaded points.
    load_total: f64,
    /// Mass matrix: the metric of the energy minimization.
    mass: SparseMatrix,
    /// Full load of the actuator (scale of the input).
    input_scale: f64,
    /// Snaps (jumps between stable branches at a fixed input) since the start.
    pub snaps: usize,
    /// The snaps of the last step (input, largest node jump).
    last_snaps: Vec<crate::simulation::SnapEvent>,
    /// A half model: the first input at which an accepted state was unstable against
    /// antisymmetric perturbations (the whole unit leaves the symmetric branch there). Not part
    /// of [`State`]: it is the history of this instance's path.
    pub symmetry_lost: Option<f64>,
    /// Antisymmetric checks made (one per accepted increment).
    pub antisymmetric_checks: usize,
    /// The last input at which the antisymmetric check passed (0 before any).
    pub symmetric_stable_at: f64,
    /// Whether the current state failed the antisymmetric check.
    symmetry_unstable: bool,
    /// Changes of `symmetry_unstable` in the last step: (input, unstable from there).
    symmetry_events: Vec<(f64, bool)>,
    /// When set, every converged path increment is appended as (input, unknowns).
    pub recorder: Option<Vec<(f64, Vec<f64>)>>,
    /// The actuator's input is the work-conjugate displacement U (from the initial state).
    displacement: bool,
    /// Qᵀx of the initial state (U = Qᵀx − u_ref).
    u_ref: f64,
    /// The actuator load of the current state (the input, or the reaction under displacement
    /// control).
    force: f64,
    state: State,
    /// The time integrator of mode = dynamic (None: quasi-static).
    dynamics: Option<Dynamics>,
}

/// Workspace of flexible dynamics.
struct Dynamics {
    integ: Integrator,
    /// Internal energy (strain + creases) of the initial state (J).
    e_int0: f64,
}

fn scene_err(key: &str, message: String) -> BuildError {
    BuildError::Scene(SceneError {
        key: key.into(),
        message,
    })
}

fn nodes_of(sys_mesh: &crate::mesh::Mesh, p: &Place) -> Vec<(usize, usize)> {
    match *p {
        Place::Corner { facet, corner } => {
            vec![(facet, sys_mesh.facets[facet].corner_node(corner))]
        }
        Place::Edge { facet, edge } => sys_mesh.facets[facet]
            .edge_nodes(edge)
            .into_iter()
            .map(|n| (facet, n))
            .collect(),
    }
}

/// The plate loads of an actuator's unit loads.
fn loads_of(unit: &[UnitLoad], mesh: &crate::mesh::Mesh) -> Vec<Load> {
    unit.iter()
        .map(|l| match l {
            UnitLoad::Corner {
                facet,
                corner,
                force,
            } => Load::PointForce {
                facet: *facet,
                node: mesh.facets[*facet].corner_node(*corner),
                force: *force,
            },
            UnitLoad::Edge {
                facet,
                edge,
                force_per_length,
            } => Load::EdgeForce {
                facet: *facet,
                edge: *edge,
                force_per_length: *force_per_length,
            },
        })
        .collect()
}

/// Bounds of the path increments of [`FlexibleModel::trace_path`] (in the path parameter).
#[derive(Clone, Copy, Debug)]
struct Increments {
    /// Smallest increment of a smooth stretch, and the floor below which a failing solve is an
    /// error.
    min: f64,
    /// Jumps are cut down to this; one that persists at it is a snap.
    snap: f64,
    /// Largest increment.
    max: f64,
}

/// Lagrange extrapolation through the points of `history` (parameter, unknowns) to `s`,
/// written into `out`.
fn extrapolate(history: &[(f64, Vec<f64>)], s: f64, out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (i, (si, xi)) in history.iter().enumerate() {
        let mut w = 1.0;
        for (j, (sj, _)) in history.iter().enumerate() {
            if i != j {
                w *= (s - sj) / (si - sj);
            }
        }
        for (o, v) in out.iter_mut().zip(xi) {
            *o += w * v;
        }
    }
}

/// The plate problem of a layout: mesh, supports, crease couples, loads per unit input.
pub fn plate_problem(
    scene: &Scene,
    layout: &Layout,
    law: CreaseLaw,
) -> Result<PlateProblem, BuildError> {
    plate_problem_with_laws(scene, layout, law, &[])
}

/// [`plate_problem`] with the named laws (`crease_law.laws` of the scene, loaded) that a
/// pattern's creases may name.
pub fn plate_problem_with_laws(
    scene: &Scene,
    layout: &Layout,
    law: CreaseLaw,
    extra: &[(String, CreaseLaw)],
) -> Result<PlateProblem, BuildError> {
    // Each crease's law: 0 the scene's, k ≥ 1 the k-th of `extra`.
    let mut law_index = vec![0; layout.creases.len()];
    if let crate::scene::Geometry::Pattern { creases, .. } = &scene.geometry {
        for (ci, c) in creases.iter().enumerate() {
            if let Some(name) = &c.law {
                let k = extra.iter().position(|(n, _)| n == name).ok_or_else(|| {
                    scene_err(
                        &format!("geometry.creases[{ci}].law"),
                        format!("the crease law {name:?} is not loaded (crease_law.laws)"),
                    )
                })?;
                if let Some(slot) = law_index.get_mut(ci) {
                    *slot = k + 1;
                }
            }
        }
    }
    if scene.mesh.half_model && !matches!(scene.geometry, crate::scene::Geometry::MiuraUnit { .. })
    {
        return Err(scene_err(
            "mesh.half_model",
            "the symmetric half model is the Miura-ori unit's (mirror plane y = 0 through o)"
                .into(),
        ));
    }
    if scene.actuators.is_empty() || layout.loads.len() != scene.actuators.len() {
        return Err(scene_err(
            "actuators",
            "the flexible model needs the loads of every actuator".into(),
        ));
    }
    // Grading towards the crease edges: edge 0 (η = 0) and 2 (η = 1) run along A and are refined
    // across in B, edges 3 (ξ = 0) and 1 (ξ = 1) in A.
    let refine_of = |fi: usize| {
        let edges: Vec<usize> = layout
            .creases
            .iter()
            .flat_map(|c| {
                [(c.fi, c.ei), (c.fj, c.ej)]
                    .into_iter()
                    .filter(|(f, _)| *f == fi)
                    .map(|(_, e)| e)
            })
            .collect();
        let side = |start: usize, end: usize| match (edges.contains(&start), edges.contains(&end)) {
            (true, true) => Refine::Both,
            (true, false) => Refine::Start,
            (false, true) => Refine::End,
            (false, false) => Refine::Uniform,
        };
        [side(3, 1), side(0, 2)]
    };
    let facets: Vec<Facet> = layout
        .facets
        .iter()
        .enumerate()
        .map(|(i, f)| Facet {
            origin: f.origin,
            a: f.a,
            b: f.b,
            nx: f.nx,
            ny: f.ny,
            grading: scene.mesh.crease_grading,
            refine: refine_of(i),
        })
        .collect();
    let mesh = crate::mesh::Mesh::new(&facets);
    let m = &scene.material;
    let material = PlateMaterial {
        young: m.young,
        poisson: m.nu,
        thickness: m.h,
        density: m.density,
    };
    let mut fixes = Vec::new();
    for (i, s) in scene.supports.iter().enumerate() {
        let places = layout.place(&s.at).ok_or_else(|| {
            scene_err(
                &format!("supports[{i}].at"),
                format!("{:?} is not a support place of the flexible model", s.at),
            )
        })?;
        for p in places {
            for (facet, node) in nodes_of(&mesh, p) {
                for c in &s.fix {
                    let coord = match c.as_str() {
                        "x" => 0,
                        "y" => 1,
                        _ => 2,
                    };
                    fixes.push(NodeCoord { facet, node, coord });
                }
            }
        }
    }
    let mut shares = Vec::new();
    let mut creases = Vec::new();
    for (ci, c) in layout.creases.iter().enumerate() {
        let (mi, mj) = (&mesh.facets[c.fi], &mesh.facets[c.fj]);
        let (ni, nj) = (mi.edge_nodes(c.ei), mj.edge_nodes(c.ej));
        if ni.len() != nj.len() {
            return Err(scene_err(
                "mesh",
                format!(
                    "crease {}: the meshes of facets {} and {} do not match along the crease ({} and {} nodes); node couples need matching meshes",
                    ci + 1,
                    c.fi,
                    c.fj,
                    ni.len(),
                    nj.len()
                ),
            ));
        }
        let (ti, kti, _) = mi.edge_tangent(c.ei);
        let (tj, ktj, _) = mj.edge_tangent(c.ej);
        if (ti - tj).norm() > 1e-9 {
            return Err(scene_err(
                "geometry",
                format!(
                    "crease {}: the facet edges run in opposite directions",
                    ci + 1
                ),
            ));
        }
        let len = (mi.positions[ni[ni.len() - 1]] - mi.positions[ni[0]]).norm();
        let ne = (ni.len() - 1) as f64;
        for (k, (&a, &b)) in ni.iter().zip(&nj).enumerate() {
            if (mi.positions[a] - mj.positions[b]).norm() > 1e-9 * len {
                return Err(scene_err(
                    "mesh",
                    format!(
                        "crease {}: node couple {k} does not coincide{}",
                        ci + 1,
                        if scene.mesh.crease_grading != 1.0 {
                            " (the graded meshes of its two facets space their nodes along it differently: a pattern whose facets across a crease differ in which of their other edges are creases needs crease_grading = 1)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
            for coord in (0..3).chain(3 * kti..3 * kti + 3) {
                let cj = if coord < 3 {
                    coord
                } else {
                    coord - 3 * kti + 3 * ktj
                };
                shares.push((
                    NodeCoord {
                        facet: c.fi,
                        node: a,
                        coord,
                    },
                    NodeCoord {
                        facet: c.fj,
                        node: b,
                        coord: cj,
                    },
                ));
            }
            let flip_i = layout.facets[c.fi].flip;
            // Index of facet i's along-crease gradient in [p1, p2] after the optional swap.
            let tangent = if flip_i { 2 - kti } else { kti - 1 };
            // Tributary length: half of the two crease segments next to the couple (trapezoid
            // rule along the crease, so that Σ L·M(θ) is the integral of the moment on graded
            // meshes too; uniform meshes keep the exact len/ne).
            let length = if scene.mesh.crease_grading == 1.0 {
                len / ne
                    * if k == 0 || k + 1 == ni.len() {
                        0.5
                    } else {
                        1.0
                    }
            } else {
                let seg = |u: usize, v: usize| (mi.positions[ni[v]] - mi.positions[ni[u]]).norm();
                0.5 * (if k > 0 { seg(k - 1, k) } else { 0.0 }
                    + if k + 1 < ni.len() { seg(k, k + 1) } else { 0.0 })
            };
            creases.push(CreaseCouple {
                crease: ci,
                node_i: (c.fi, a),
                node_j: (c.fj, b),
                flip_i,
                flip_j: layout.facets[c.fj].flip,
                tangent,
                length,
                law: law_index[ci],
            });
        }
    }
    let loads = loads_of(&layout.loads[0], &mesh);
    Ok(PlateProblem {
        supports: vec![[EdgeSupport::Free; 4]; facets.len()],
        facets,
        material,
        quadrature: Quadrature::default(),
        curvature: Default::default(),
        fixes,
        shares,
        remove_inplane_rigid: false,
        loads,
        creases,
        crease_law: Some(law),
        extra_laws: extra.iter().map(|(_, l)| l.clone()).collect(),
        // The Miura-ori unit's mirror plane y = 0 through o holds the creases x1 and x3.
        mirror: scene.mesh.half_model.then_some(1),
    })
}

impl FlexibleModel {
    pub fn new(scene: &Scene, law: CreaseLaw) -> Result<FlexibleModel, BuildError> {
        FlexibleModel::with_laws(scene, law, &[])
    }

    /// [`FlexibleModel::new`] with the scene's named crease laws (`crease_law.laws`), loaded.
    pub fn with_laws(
        scene: &Scene,
        law: CreaseLaw,
        extra: &[(String, CreaseLaw)],
    ) -> Result<FlexibleModel, BuildError> {
        if scene.simulation.mode == Mode::Dynamic
            && scene.actuators[0].control == ActuatorControl::Displacement
        {
            return Err(BuildError::NotImplemented(
                "fidelity = flexible with mode = dynamic and control = displacement: a prescribed U(t) of the work-conjugate displacement is a constraint on the motion (an index-3 DAE with the force as its multiplier), which the integrator does not have; drive the dynamic unit by force (MiuraOri.fmu) or use mode = quasistatic".into(),
            ));
        }
        if scene.mesh.half_model
            && (scene.simulation.mode == Mode::Dynamic
                || scene.actuators.len() > 1
                || scene.actuators[0].control == ActuatorControl::Displacement)
        {
            return Err(BuildError::NotImplemented(
                "mesh.half_model = true with mode = dynamic, control = displacement or several actuators: the half model checks its states for stability against antisymmetric perturbations on the quasi-static path of one force-controlled actuator only; use the whole unit".into(),
            ));
        }
        // The stress-free reference: a pattern's folded rest state, else the rigid rest state.
        let q_rest = match scene.geometry {
            crate::scene::Geometry::Pattern { .. } => f64::NAN,
            _ => RigidModel::new(scene, law.clone())?.rest_coordinate(),
        };
        let layout =
            Layout::new(scene, q_rest).map_err(|e| scene_err("geometry", e.to_string()))?;
        let problem = plate_problem_with_laws(scene, &layout, law, extra)?;
        let mut sys =
            StaticModel::try_new(&problem).map_err(|e| scene_err("geometry", e.to_string()))?;
        let mut solver = SparseSolver::new(&sys.pattern)
            .map_err(|e| BuildError::Initial(format!("symbolic factorization: {e:?}")))?;
        let newton = NewtonOptions {
            tol_residual: scene.solver.tolerance.max(1e-13),
            max_iterations: scene.solver.max_iterations as usize,
            ..NewtonOptions::default()
        };
        // Form-finding: Q_s + Q_c = 0 from the stress-free rigid rest state.
        let mut x = sys.initial_state();
        let report = newton_solve(&mut sys, &mut solver, &mut x, 0.0, &newton)
            .map_err(|e| BuildError::Initial(format!("form-finding did not converge: {e:?}")))?;
        let mesh = &sys.mesh;
        let mut outline_nodes: Vec<usize> = Vec::new();
        for &(f, e, rev) in &layout.outline {
            let mut n = mesh.facets[f].edge_nodes(e);
            if rev {
                n.reverse();
            }
            for ln in n {
                let g = mesh.global_node(f, ln);
                if outline_nodes.last() != Some(&g) && outline_nodes.first() != Some(&g) {
                    outline_nodes.push(g);
                }
            }
        }
        let disp_nodes: Vec<(Vec<usize>, Vector3<f64>)> = layout
            .disp_outputs
            .iter()
            .map(|d| {
                let nodes = d
                    .places
                    .iter()
                    .flat_map(|p| nodes_of(mesh, p))
                    .map(|(f, n)| mesh.global_node(f, n))
                    .collect();
                (nodes, d.direction)
            })
            .collect();
        // Each actuator's reduced load at unit input: the first is the model's own.
        let unit_loads: Vec<Vec<f64>> = std::iter::once(sys.load.clone())
            .chain(
                layout.loads[1..]
                    .iter()
                    .map(|l| sys.reduced_load(&loads_of(l, &sys.mesh))),
            )
            .collect();
        if let Some(k) = unit_loads.iter().position(|l| l.iter().all(|v| *v == 0.0)) {
            return Err(scene_err(
                &if unit_loads.len() == 1 {
                    "actuators".to_string()
                } else {
                    format!("actuators[{k}]")
                },
                "the actuator's load acts on fixed coordinates only".into(),
            ));
        }
        let loaded = sys.load.iter().filter(|v| **v != 0.0).count();
        if scene.actuators[0].control == ActuatorControl::Displacement
            && sys
                .pattern
                .position(
                    sys.load.iter().rposition(|v| *v != 0.0).unwrap(),
                    sys.load.iter().position(|v| *v != 0.0).unwrap(),
                )
                .is_none()
        {
            return Err(scene_err(
                "actuators",
                format!("displacement control couples the {loaded} loaded coordinates; at most 256 are supported"),
            ));
        }
        let unit_load = sys.load_full.clone();
        let n_act = unit_loads.len();
        if n_act > 1
            && (scene.simulation.mode == Mode::Dynamic
                || scene
                    .actuators
                    .iter()
                    .any(|a| a.control == ActuatorControl::Displacement))
        {
            return Err(BuildError::NotImplemented(format!(
                "{n_act} actuators: the flexible model moves several inputs in quasi-static mode under force control only"
            )));
        }
        let mass = sys.mass_matrix();
        let input_scale = scene.actuators[0].full_load.abs().max(1e-12);
        let n_creases = layout.creases.len();
        let state = State {
            time: 0.0,
            q: x,
            v: Vec::new(),
            inputs: vec![0.0; n_act],
            w_ext: 0.0,
            e_dissipated: 0.0,
            lin: Vec::new(),
            path: Vec::new(),
            acc: Vec::new(),
            hist: Vec::new(),
        };
        // The form-finding's symbolic analysis serves the path following.
        let kept = IterationMatrix::with_solver(solver, &sys.pattern);
        let mut m = FlexibleModel {
            sys,
            kept,
            sensitivity: None,
            path: PathParameters::default(),
            last_increments: 0,
            prior: Vec::new(),
            layout,
            newton,
            unit_load,
            unit_loads,
            outline_nodes,
            disp_nodes,
            disp_rest: Vec::new(),
            n_creases,
            form_finding: FormFinding {
                iterations: report.iterations,
                residual: report.residual,
            },
            last_iterations: 0,
            load_total: 0.0,
            mass,
            input_scale,
            snaps: 0,
            last_snaps: Vec::new(),
            symmetry_lost: None,
            antisymmetric_checks: 0,
            symmetric_stable_at: 0.0,
            symmetry_unstable: false,
            symmetry_events: Vec::new(),
            recorder: None,
            internal_energy: (Vec::new(), 0.0),
            displacement: scene.actuators[0].control == ActuatorControl::Displacement,
            u_ref: 0.0,
            force: 0.0,
            state,
            dynamics: None,
        };
        m.u_ref = dot(&m.sys.load, &m.state.q);
        if m.displacement {
            let x = m.state.q.clone();
            m.force = m.reaction(&x);
        }
        m.disp_rest = m.displacements_abs(&m.sys.coordinates(&m.state.q));
        m.load_total = m.unit_load.iter().map(|v| v.abs()).sum();
        if scene.simulation.mode == Mode::Dynamic {
            let so = &scene.solver;
            let opts = IntegratorOptions {
                spectral_radius: so.spectral_radius,
                tolerance: so.integrator_tolerance,
                fixed_step: so.integrator_fixed_step,
                rayleigh_mass: so.rayleigh_alpha,
                rayleigh_stiffness: so.rayleigh_beta,
                material_damping: so.material_damping,
                ..IntegratorOptions::default()
            };
            // Dynamics starts at rest in a stable equilibrium: the form-found state is a
            // stationary point of the potential, and where it is a saddle (the prestressed
            // facets can lower their energy by bending) the motion would leave it at the
            // first step. The stable equilibrium at zero load next to it, as the
            // quasi-static path's first point, is the rest state.
            let mut q0 = m.state.q.clone();
            let mopts = m.minimize_options();
            let rep = minimize(
                &mut m.sys,
                &mut m.kept,
                &m.mass,
                &mut q0,
                Control::Force(0.0),
                0.0,
                &mopts,
            )
            .map_err(|e| {
                BuildError::Initial(format!(
                    "no stable rest state next to the form-found one: {e}"
                ))
            })?;
            if std::env::var_os("MEMBRANE_DEBUG").is_some() {
                eprintln!(
                    "dynamic rest state: {} its, {} shifted, {} escapes, moved {:.3e} m",
                    rep.iterations,
                    rep.shifted,
                    rep.escapes,
                    m.max_node_move(&m.state.q, &q0)
                );
            }
            m.kept.invalidate();
            m.state.q = q0.clone();
            m.disp_rest = m.displacements_abs(&m.sys.coordinates(&m.state.q));
            let g = scene.simulation.gravity;
            let gravity = m.sys.gravity_load(Vector3::new(g[0], g[1], g[2]));
            let integ = Integrator::new(
                &mut m.sys,
                m.mass.clone(),
                gravity,
                m.layout.size,
                &q0,
                opts,
            )
            .map_err(|e| BuildError::Initial(format!("time integrator: {e}")))?;
            let n = q0.len();
            m.state.v = vec![0.0; n];
            m.dynamics = Some(Dynamics {
                integ,
                e_int0: m.sys.strain_energy(&q0) + m.sys.crease_energy(&q0),
            });
        }
        Ok(m)
    }

    fn displacements_abs(&self, q: &[f64]) -> Vec<f64> {
        self.disp_nodes
            .iter()
            .map(|(nodes, d)| {
                nodes
                    .iter()
                    .map(|&n| Vector3::new(q[slot(n, 0)], q[slot(n, 1)], q[slot(n, 2)]).dot(d))
                    .sum::<f64>()
                    / nodes.len() as f64
            })
            .collect()
    }

    fn work_conjugate(&self, q: &[f64]) -> f64 {
        self.unit_load.iter().zip(q).map(|(l, x)| l * x).sum()
    }

    /// Per crease: (length-weighted mean θ, min θ, max θ) (rad).
    pub fn crease_angle_stats(&self, x: &[f64]) -> Vec<(f64, f64, f64)> {
        let mut acc = vec![(0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY); self.n_creases];
        for (c, th, l) in self.sys.crease_angles(x) {
            let a = &mut acc[c];
            a.0 += l * th;
            a.1 += l;
            a.2 = a.2.min(th);
            a.3 = a.3.max(th);
        }
        acc.iter().map(|a| (a.0 / a.1, a.2, a.3)).collect()
    }

    /// Per crease couple, in crease order: the crease, the couple's distance (m, reference state)
    /// from the crease's end at the vertex `o` (the end nearest to `o`; its first node where the
    /// layout has no `o`), the fold angle θ (rad) and the couple's tributary length (m).
    pub fn crease_profile(&self, x: &[f64]) -> Vec<CreaseSample> {
        let mesh = &self.sys.mesh;
        let vertex = self.layout.place("o").and_then(|ps| {
            ps.iter().find_map(|p| match *p {
                Place::Corner { facet, corner } => {
                    Some(mesh.reference_position(mesh.corner_node(facet, corner)))
                }
                Place::Edge { .. } => None,
            })
        });
        let ends: Vec<Vector3<f64>> = self
            .layout
            .creases
            .iter()
            .map(|c| {
                let nodes = mesh.edge_nodes(c.fi, c.ei);
                let (a, b) = (
                    mesh.reference_position(nodes[0]),
                    mesh.reference_position(*nodes.last().unwrap_or(&nodes[0])),
                );
                match vertex {
                    Some(o) if (b - o).norm() < (a - o).norm() => b,
                    _ => a,
                }
            })
            .collect();
        self.sys
            .crease_angles(x)
            .into_iter()
            .zip(self.sys.couples())
            .map(|((crease, theta, length), c)| {
                let p = mesh.reference_position(mesh.global_node(c.node_i.0, c.node_i.1));
                CreaseSample {
                    crease,
                    distance: (p - ends[crease]).norm(),
                    theta,
                    length,
                }
            })
            .collect()
    }

    /// Per element, the largest von Mises stress over its Gauss points and where that Gauss
    /// point sits (current and reference positions).
    pub fn von_mises_field(&self, x: &[f64]) -> Vec<VonMisesSample> {
        let q = self.sys.coordinates(x);
        let mels = self.sys.mesh.elements();
        self.sys
            .elements
            .iter()
            .zip(&self.sys.element_slots)
            .zip(&mels)
            .map(|((el, s), me)| {
                let e: Vec36 = self.sys.mesh.gather(&q, s);
                let (vm, (xi, eta)) = el.von_mises_gauss_max(&e);
                let reference = el.position(el.reference(), xi, eta);
                VonMisesSample {
                    facet: me.facet,
                    element: me.local,
                    sigma_vm: vm,
                    current: el.position(&e, xi, eta),
                    reference,
                    nearest: {
                        let (n, d) = self.nearest_named_point(&reference);
                        (n.to_string(), d)
                    },
                }
            })
            .collect()
    }

    /// The named point of the layout (a facet corner: "o", "A", … "H") nearest to the
    /// reference position `p`, and its distance (m).
    pub fn nearest_named_point(&self, p: &Vector3<f64>) -> (&str, f64) {
        let mut best = ("", f64::INFINITY);
        for (name, places) in &self.layout.places {
            for pl in places {
                if let layout::Place::Corner { facet, corner } = *pl {
                    let node = self.sys.mesh.corner_node(facet, corner);
                    let d = (self.sys.mesh.reference_position(node) - p).norm();
                    if d < best.1 {
                        best = (name, d);
                    }
                }
            }
        }
        best
    }

    /// Largest von Mises stress over the Gauss points and the element where it sits.
    pub fn von_mises_max(&self, x: &[f64]) -> (f64, usize) {
        let q = self.sys.coordinates(x);
        let mut best = (0.0, 0);
        for (i, (el, s)) in self
            .sys
            .elements
            .iter()
            .zip(&self.sys.element_slots)
            .enumerate()
        {
            let e: Vec36 = self.sys.mesh.gather(&q, s);
            let (vm, _) = el.von_mises_gauss_max(&e);
            if vm > best.0 {
                best = (vm, i);
            }
        }
        best
    }

    /// Follows the path of stable equilibria from `x` (in equilibrium with input `f0`) to input
    /// `f1` under load control: each increment minimizes the potential ([`minimize`]) from the
    /// last state, so that where the path has a limit point or a bifurcation the structure snaps
    /// to the neighbouring stable equilibrium, as a slowly loaded real one does. Increments are
    /// sized by [`PathParameters`]: halved while the state moves by more than `max_motion` or
    /// its solution lies farther than `jump_motion` from the predictor; a jump that persists at
    /// `snap_resolution` of the full load is a snap and is counted in [`Self::snaps`].
    /// Increments grow after easy ones. Returns the iterations; on failure `x` is unspecified.
    fn follow(&mut self, x: &mut [f64], f0: f64, f1: f64) -> Result<usize, StepError> {
        let scale = self.input_scale.max((f1 - f0).abs());
        let steps = Increments {
            min: self.path.min_increment * scale,
            snap: self.path.snap_resolution * scale,
            max: scale,
        };
        self.trace_path(x, (f0, f1), f0, steps, false)
            .map(|(iterations, _, _)| iterations)
    }

    /// Follows the path of stable equilibria under displacement control from `x` (at Qᵀx = `ua`,
    /// holding load `fa`) to Qᵀx = `ub`, with increments of U that move the structure by at most
    /// `jump_motion` (smallest `displacement_resolution` of that). Returns the iterations, the
    /// actuator work ∫F dU (trapezoid over the increments) and the final load.
    fn follow_displacement(
        &mut self,
        x: &mut [f64],
        ua: f64,
        ub: f64,
        fa: f64,
    ) -> Result<(usize, f64, f64), StepError> {
        let min_du = self.path.displacement_resolution * self.jump_limit();
        let steps = Increments {
            min: min_du,
            snap: min_du,
            max: f64::INFINITY,
        };
        self.trace_path(x, (ua, ub), fa, steps, true)
    }

    /// The increment loop of [`Self::follow`] (`displacement = false`: the path parameter is the
    /// load) and [`Self::follow_displacement`] (the parameter is Qᵀx, the load the multiplier),
    /// from parameter `from` (state `x`, load `load`) to `to`, with increments within `steps`.
    /// The first increment comes from the kept tangent and the predictor from the path points
    /// of the state, so that the state alone decides them and a restored FMU state continues
    /// bit for bit. Returns the iterations, the trapezoidal work ∫F d(parameter) and the final
    /// load.
    fn trace_path(
        &mut self,
        x: &mut [f64],
        (from, to): (f64, f64),
        load: f64,
        steps: Increments,
        displacement: bool,
    ) -> Result<(usize, f64, f64), StepError> {
        let (mut s, mut f) = (from, load);
        // First increment: the one that moves the structure by half `max_move` along the tangent
        // of the kept factor (dU = c·dF with c = QᵀK⁻¹Q under displacement control).
        let mut ds = (to - from).abs();
        // Under displacement control (no predictor) the increments' motion is held to the jump
        // limit.
        let max_move = if displacement {
            self.jump_limit()
        } else {
            self.max_move()
        };
        let compliance = self
            .kept
            .point()
            .and_then(|_| self.kept.compliance(&self.sys));
        match compliance {
            Some((m, c)) if displacement => ds = ds.min((0.5 * max_move * c / m).max(steps.min)),
            Some((m, _)) => ds = ds.min((0.5 * max_move / m).max(steps.min)),
            None if displacement => ds = ds.min(max_move),
            None => {}
        }
        let (mut iterations, mut work) = (0, 0.0);
        let stale = self.path.stale_motion * self.layout.size;
        let mut trial = x.to_vec();
        let mut pred = x.to_vec();
        // The last converged states of this call (none after a snap): (parameter, unknowns),
        // newest last, for the polynomial predictor.
        let mut history = std::mem::take(&mut self.prior);
        history.push((s, x.to_vec()));
        while s != to {
            let st = if (to - s).abs() <= ds * (1.0 + 1e-12) {
                to
            } else {
                s + ds * (to - s).signum()
            };
            // Predictor, taken whole (its energy is not checked: the structure is moved along
            // the path, the minimization then settles it): under load control the polynomial
            // through the last path points, else the tangent of the kept factor; under
            // displacement control the minimizer's first step restores Qᵀx = U.
            trial.copy_from_slice(x);
            let mut extrapolated = false;
            if !displacement {
                // Extrapolation no farther than twice the closest spacing of the points it
                // uses (their solver error is amplified by the inverse spacing).
                let spacing = history
                    .windows(2)
                    .map(|w| (w[1].0 - w[0].0).abs())
                    .fold(f64::INFINITY, f64::min);
                let n_h = history.len();
                // Lagrange extrapolation needs distinct points; it is only taken through points
                // that run towards the new one (a path that turned back repeats its loads).
                let onward = history
                    .windows(2)
                    .all(|w| (w[1].0 - w[0].0) * (st - s) > 0.0);
                let uniform = n_h >= 2
                    && onward
                    && self.path.uniform_order > 0
                    && ((st - s).abs() - spacing).abs() <= 0.25 * spacing
                    && (st - s).abs() <= self.path.extrapolation_increment * self.input_scale
                    && self.max_node_move(&history[n_h - 2].1, &history[n_h - 1].1)
                        <= self.path.extrapolation_motion * self.layout.size;
                extrapolated = uniform;
                // The degree of the polynomial predictor, 0 for none.
                let order = if uniform {
                    self.path.uniform_order
                } else if n_h >= 2 && onward && (st - s).abs() <= 2.0 * spacing {
                    self.path.predictor_order
                } else {
                    0
                };
                if order > 0 {
                    let k = n_h.min(order + 1);
                    extrapolate(&history[n_h - k..], st, &mut trial);
                } else if self.path.tangent_predictor {
                    // Small steps leave the tangent predictor to the minimizer's first
                    // iteration (the same step, line-searched).
                    let small = compliance.is_some_and(|(m, _)| m * (st - s).abs() <= stale);
                    if let (Some(aq), false) = (self.kept.load_compliance(), small) {
                        for (t, d) in trial.iter_mut().zip(aq) {
                            *t += d * (st - s);
                        }
                    }
                }
            }
            // Nor is one that steps over a crease's contact barrier.
            if self.sys.admissible(x, &trial).is_err() {
                trial.copy_from_slice(x);
                extrapolated = false;
            }
            self.last_increments += 1;
            pred.copy_from_slice(&trial);
            let (control, start) = if displacement {
                (Control::Displacement(st), f)
            } else {
                (Control::Force(st), st)
            };
            let mut opts = self.minimize_options();
            if !displacement && (st - s).abs() > steps.snap {
                opts.max_travel = self.path.jump_abandon * self.jump_limit();
                opts.max_iterations = opts.max_iterations.min(self.path.cut_iterations);
                opts.stall_motion = self.path.stall_motion * self.layout.size;
            }
            let res = minimize(
                &mut self.sys,
                &mut self.kept,
                &self.mass,
                &mut trial,
                control,
                start,
                &opts,
            );
            let debug = std::env::var_os("MEMBRANE_DEBUG").is_some();
            match res {
                Err(SolveError::Travelled { iteration, motion }) => {
                    // A jump seen before its end: cut as below.
                    if debug {
                        eprintln!(
                            "follow {s:.6} -> {st:.6}: abandoned at iteration {iteration}, {motion:.3e} m from the predictor, {:?}",
                            self.kept.counters
                        );
                    }
                    // `iteration` is the 0-based index of the iteration that travelled too far.
                    ds = cut_increment(
                        st - s,
                        iteration + 1,
                        steps.snap,
                        self.path.crawl_iterations,
                    );
                }
                Ok(rep) => {
                    iterations += rep.iterations;
                    let ft = if displacement { rep.lambda } else { st };
                    let mv = self.max_node_move(x, &trial);
                    if debug {
                        eprintln!(
                            "follow {s:.6} -> {st:.6}: load {ft:.6}, {} its, {} shifted, {} escapes, move {mv:.3e}, {:?}",
                            rep.iterations, rep.shifted, rep.escapes, self.kept.counters
                        );
                    }
                    // A jump: the solution lies farther from the predictor than a smooth path
                    // allows (the predictor's error falls with the increment, a jump's does
                    // not). It is cut until it persists at the smallest increment: a snap.
                    let corr = if displacement {
                        mv
                    } else {
                        self.max_node_move(&pred, &trial)
                    };
                    // An extrapolation that the solution did not follow (its error is a small
                    // fraction of the motion on a smooth path): near a bifurcation the
                    // polynomial can start the minimizer in the basin of another branch, and
                    // the path would zigzag between the two (seen on 8×8 at 0.68 N in steps
                    // of 1 mN). The increment again from the last state with the tangent
                    // predictor, the history anew from that state.
                    if extrapolated && corr > (0.5 * mv).max(1e-4 * self.layout.size) {
                        let n_h = history.len();
                        history.drain(..n_h - 1);
                        if debug {
                            eprintln!("follow {s:.6} -> {st:.6}: the extrapolation was off by {corr:.3e} m of a {mv:.3e} m move; again from the last state");
                        }
                        continue;
                    }
                    let jump = self.jump_limit();
                    let too_far = mv > max_move || corr > jump;
                    if too_far && (st - s).abs() > steps.snap {
                        ds = 0.5 * (st - s).abs();
                        continue;
                    }
                    if too_far {
                        self.snaps += 1;
                        self.last_snaps.push(crate::simulation::SnapEvent {
                            input: if displacement { st - self.u_ref } else { st },
                            jump: mv,
                        });
                        history.clear();
                    }
                    // A point much closer to the last than that one to its predecessor starts
                    // the history anew from the last, so that the spacing stays even (a
                    // polynomial through the wider points before it would extrapolate over
                    // their spacing, and steps after a coarser stretch never become uniform).
                    // So does a point that turns back along the path (the points before it
                    // would repeat its loads).
                    let n_h = history.len();
                    if n_h >= 2 && {
                        let (last, before) = (history[n_h - 1].0, history[n_h - 2].0);
                        (st - last).abs() < 0.25 * (last - before).abs()
                            || (st - last) * (last - before) <= 0.0
                    } {
                        history.drain(..n_h - 1);
                    }
                    if history.len() > self.path.predictor_order.max(self.path.uniform_order) {
                        history.remove(0);
                    }
                    history.push((st, trial.clone()));
                    x.copy_from_slice(&trial);
                    if !displacement {
                        if let Some(stable) = self.sys.antisymmetric_stable(&trial) {
                            self.antisymmetric_checks += 1;
                            if debug {
                                eprintln!("antisymmetric check at {st:.6}: {stable}");
                            }
                            if stable {
                                self.symmetric_stable_at = st;
                            } else if self.symmetry_lost.is_none() {
                                self.symmetry_lost = Some(st);
                            }
                            if stable == self.symmetry_unstable {
                                self.symmetry_unstable = !stable;
                                self.symmetry_events.push((st, !stable));
                            }
                        }
                    }
                    if let Some(r) = &mut self.recorder {
                        r.push((ft, trial.clone()));
                    }
                    work += 0.5 * (f + ft) * (st - s);
                    // Next increment: aim at half the allowed motion and half the jump limit of
                    // the predictor's error.
                    let grow = (0.5 * max_move / mv.max(1e-300))
                        .min(0.5 * jump / corr.max(1e-300))
                        .clamp(0.5, 2.0);
                    ds = (grow * (st - s).abs()).clamp(steps.min, steps.max);
                    s = st;
                    f = ft;
                }
                Err(e) => {
                    if debug {
                        let th: Vec<String> = self
                            .crease_angle_stats(&trial)
                            .iter()
                            .map(|(_, lo, hi)| {
                                format!("{:.2}..{:.2}", lo.to_degrees(), hi.to_degrees())
                            })
                            .collect();
                        eprintln!(
                            "follow {s:.6} -> {st:.6}: failed {e:?}; theta range of the last iterate {} deg",
                            th.join(", ")
                        );
                    }
                    ds = 0.5 * (st - s).abs();
                    if ds < 0.5 * steps.min {
                        let detail = if displacement {
                            format!(
                                "no stable equilibrium found from U = {} towards {}: {e:?}",
                                s - self.u_ref,
                                to - self.u_ref
                            )
                        } else {
                            format!(
                                "no stable equilibrium found from input {s} towards {to}: {e:?}"
                            )
                        };
                        let detail = match self.closed_crease(&trial) {
                            Some(c) => format!(
                                "{detail}; crease {c} is pressed shut on its facets' contact in the last iterate"
                            ),
                            None => detail,
                        };
                        return Err(StepError::NotConverged { detail });
                    }
                }
            }
        }
        if !displacement {
            history.pop();
            self.prior = history;
        }
        Ok((iterations, work, f))
    }

    /// The first crease (1-based) with a couple pressed shut, inside its law's contact zone
    /// ([`crate::crease::Contact`]), at unknowns `x`: where a failed step ends, a hint at why.
    fn closed_crease(&self, x: &[f64]) -> Option<usize> {
        self.sys
            .crease_angles(x)
            .iter()
            .enumerate()
            .find(|(k, (_, th, _))| {
                self.sys
                    .couple_law(*k)
                    .is_some_and(|law| law.contact().active(*th))
            })
            .map(|(_, (c, _, _))| c + 1)
    }

    /// The actuator load that holds state `x` in equilibrium: λ = Qᵀr_int/QᵀQ.
    pub fn reaction(&mut self, x: &[f64]) -> f64 {
        let mut r = vec![0.0; x.len()];
        self.sys.residual(x, 0.0, &mut r);
        let q = &self.sys.load;
        dot(q, &r) / dot(q, q)
    }

    /// Whether the input is the work-conjugate displacement (displacement control).
    pub fn is_displacement_controlled(&self) -> bool {
        self.displacement
    }

    fn minimize_options(&self) -> MinimizeOptions {
        MinimizeOptions {
            tol_residual: self.newton.tol_residual,
            max_iterations: 4 * self.newton.max_iterations,
            max_step: self.path.max_step * self.jump_limit(),
            refresh_ratio: self.path.refresh_ratio,
            stale_motion: self.path.stale_motion * self.layout.size,
            ..MinimizeOptions::default()
        }
    }

    /// Traces the path of stable equilibria under displacement control of U = Qᵀx from the
    /// current state in increments of at most `du_max` (halved while the state moves by more
    /// than `max_move`), until the input reaches `f_end` or U grew by `u_span`;
    /// `on_step(model, U, F)` after every converged increment. The state is left at the last
    /// converged point.
    pub fn trace_displacement(
        &mut self,
        f_end: f64,
        u_span: f64,
        du_max: f64,
        mut on_step: impl FnMut(&Self, f64, f64),
    ) -> Result<(), StepError> {
        let q = self.sys.load.clone();
        let mut x = self.state.q.clone();
        let (u0, mut f) = (dot(&q, &x), self.state.inputs[0]);
        let mut u = u0;
        let mut du = du_max;
        while f < f_end && u - u0 < u_span {
            let (x1, f1) =
                self.solve_displacement(&x, f, u + du)
                    .map_err(|e| StepError::NotConverged {
                        detail: format!("displacement control stalled at U = {u}, F = {f}: {e}"),
                    })?;
            if self.max_node_move(&x, &x1) > self.jump_limit() && du > 1e-6 * du_max {
                du *= 0.5;
                continue;
            }
            x = x1;
            u += du;
            f = f1;
            self.state.q.copy_from_slice(&x);
            self.state.inputs[0] = f;
            on_step(self, u, f);
            du = (du * 1.5).min(du_max);
        }
        Ok(())
    }

    /// The stable equilibrium with Qᵀx = `u` near `x` (at input `f`): the state and the input
    /// that holds it.
    pub fn solve_displacement(
        &mut self,
        x: &[f64],
        f: f64,
        u: f64,
    ) -> Result<(Vec<f64>, f64), String> {
        let mut x1 = x.to_vec();
        let opts = self.minimize_options();
        let rep = minimize(
            &mut self.sys,
            &mut self.kept,
            &self.mass,
            &mut x1,
            Control::Displacement(u),
            f,
            &opts,
        )
        .map_err(|e| format!("{e:?}"))?;
        Ok((x1, rep.lambda))
    }

    /// Increment of U that moves the loaded points by about the jump limit (`jump_motion` of
    /// the structure's size).
    pub fn default_du(&self) -> f64 {
        self.jump_limit() * self.load_total
    }

    /// Largest node motion of an accepted path increment (m).
    fn max_move(&self) -> f64 {
        self.path.max_motion * self.layout.size
    }

    /// Largest distance of an increment's solution from its predictor (m): the jump limit.
    fn jump_limit(&self) -> f64 {
        self.path.jump_motion * self.layout.size
    }

    /// Work done by the solver since the model was built.
    pub fn counters(&self) -> Counters {
        self.kept.counters
    }

    /// A quasi-static step of several actuators (force control): the inputs move linearly from
    /// the last ones u0 to `u1`, the load Q(u0) + λ·(Q(u1) − Q(u0)) with λ from 0 to 1 (the dead
    /// part held by [`StaticModel::set_loads`]), followed as the one-input path is. The path
    /// history is not kept across such steps (its parameter is the step's own λ). A failed step
    /// leaves the state as it was.
    fn step_inputs(&mut self, u1: &[f64], h: f64) -> Result<(), StepError> {
        let n = self.state.q.len();
        let combine = |u: &[f64]| {
            let mut v = vec![0.0; n];
            for (uk, l) in u.iter().zip(&self.unit_loads) {
                for (vi, li) in v.iter_mut().zip(l) {
                    *vi += uk * li;
                }
            }
            v
        };
        let base = combine(&self.state.inputs);
        let end = combine(u1);
        let dir: Vec<f64> = end.iter().zip(&base).map(|(e, b)| e - b).collect();
        let mut x = self.state.q.clone();
        let e_before = self.internal_energy_of(&x);
        self.last_increments = 0;
        self.last_snaps.clear();
        let result = if dir.iter().all(|d| *d == 0.0) {
            Ok(0)
        } else {
            let saved = (self.sys.load.clone(), self.load_total, self.input_scale);
            self.sys.set_loads(dir.clone(), base);
            self.load_total = dir.iter().map(|v| v.abs()).sum();
            self.input_scale = 1.0;
            let r = self
                .kept
                .reload(&self.sys)
                .map_err(|e| StepError::NotConverged {
                    detail: format!("the kept factor: {e}"),
                })
                .and_then(|_| self.ensure_iteration_matrix())
                .and_then(|_| {
                    self.prior.clear();
                    self.follow(&mut x, 0.0, 1.0)
                });
            self.sys.set_loads(saved.0, Vec::new());
            self.load_total = saved.1;
            self.input_scale = saved.2;
            // A kept A⁻¹Q that cannot be brought back to the first load is dropped, not kept
            // stale.
            if self.kept.reload(&self.sys).is_err() {
                self.kept.invalidate();
            }
            r
        };
        let iterations = result?;
        self.last_iterations = iterations;
        // The path ran over s ∈ [0, 1] from the state's inputs to `u1`: a snap's input is the
        // first actuator's there.
        let (a, b) = (self.state.inputs[0], u1[0]);
        for e in &mut self.last_snaps {
            e.input = a + e.input * (b - a);
        }
        let w: f64 = end
            .iter()
            .zip(x.iter().zip(&self.state.q))
            .map(|(e, (a, b))| e * (a - b))
            .sum();
        let e_after = self.sys.strain_energy(&x) + self.sys.crease_energy(&x);
        self.internal_energy = (x.clone(), e_after);
        let s = &mut self.state;
        s.w_ext += w;
        s.e_dissipated += w - (e_after - e_before);
        s.q = x;
        s.inputs.copy_from_slice(u1);
        s.time += h;
        s.lin = self.kept.point().map(<[f64]>::to_vec).unwrap_or_default();
        s.hist = quasi_static_history(&self.kept);
        s.path.clear();
        self.prior.clear();
        self.force = u1[0];
        Ok(())
    }

    /// Makes the kept iteration matrix the one of the state: the tangent at `State::lin`, or at
    /// the state itself when it has none. Deterministic, so that a restored state continues
    /// exactly as the original did. Quasi-static steps only: there `State::hist` holds the
    /// minimizer's shift memory ([`quasi_static_history`]); a dynamic model's `hist` is the
    /// integrator's (and such a model has one actuator, so it never reaches `step_inputs`).
    fn ensure_iteration_matrix(&mut self) -> Result<(), StepError> {
        // The minimizer's shift search starts where the state says, not where the steps before
        // it left it (a restored state replays bit for bit).
        self.kept
            .set_shift_memory(self.state.hist.first().copied().unwrap_or(0.0));
        let lin = if self.state.lin.is_empty() {
            self.state.q.clone()
        } else {
            self.state.lin.clone()
        };
        if self.kept.point() == Some(&lin[..]) {
            return Ok(());
        }
        self.kept
            .refresh(&mut self.sys, &self.mass, &lin, 0.0, self.displacement, 0.0)
            .map(|_| ())
            .map_err(|e| StepError::NotConverged {
                detail: format!("the tangent of the state cannot be factorized: {e}"),
            })
    }

    /// Largest node displacement between two states (m).
    fn max_node_move(&self, a: &[f64], b: &[f64]) -> f64 {
        let (qa, qb) = (self.sys.coordinates(a), self.sys.coordinates(b));
        (0..self.sys.mesh.num_nodes)
            .map(|n| {
                (0..3)
                    .map(|c| (qa[slot(n, c)] - qb[slot(n, c)]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max)
    }

    /// Residual of unknowns `x` under actuator load `f` against the solver's convergence bound,
    /// ‖r‖ / (tol·(‖f Q‖ + reaction) + rounding floor): at most 1 for a converged equilibrium.
    pub fn residual_ratio(&mut self, x: &[f64], f: f64) -> f64 {
        let mut r = vec![0.0; self.sys.num_unknowns()];
        let n = self.sys.residual(x, f, &mut r);
        n.residual
            / (self.newton.tol_residual * (n.load + n.reaction) + n.floor).max(f64::MIN_POSITIVE)
    }

    /// Residual norm of the current state under actuator load `f`.
    pub fn residual_norm_at(&mut self, f: f64) -> f64 {
        let mut r = vec![0.0; self.sys.num_unknowns()];
        let x = self.state.q.clone();
        self.sys.residual(&x, f, &mut r).residual
    }

    /// Residual norm of the current state under its actuator load.
    pub fn residual_norm(&mut self) -> f64 {
        self.residual_norm_at(self.force)
    }
}

impl Model for FlexibleModel {
    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, s: State) -> Result<(), String> {
        let n = self.state.q.len();
        let dynamic = self.dynamics.is_some();
        let shape_ok = if dynamic {
            s.v.len() == n
                && (s.acc.is_empty() || s.acc.len() == 2 * n)
                && (s.hist.is_empty() || s.hist.len() == 4)
                && s.path.is_empty()
        } else {
            s.v.is_empty()
                && s.acc.is_empty()
                && (s.hist.is_empty() || (s.hist.len() == 1 && s.hist[0] > 0.0))
        };
        if !shape_ok
            || s.q.len() != n
            || s.inputs.len() != self.unit_loads.len()
            || !(s.lin.is_empty() || s.lin.len() == s.q.len())
            || !s.path.len().is_multiple_of(s.q.len() + 1)
        {
            return Err("state does not belong to this model".into());
        }
        self.state = s;
        self.force = if self.displacement {
            let x = self.state.q.clone();
            self.reaction(&x)
        } else {
            self.state.inputs[0]
        };
        // A half model: whether the restored state is off the whole unit's path (the changes
        // are told from it).
        let q = self.state.q.clone();
        if let Some(stable) = self.sys.antisymmetric_stable(&q) {
            self.symmetry_unstable = !stable;
        }
        Ok(())
    }

    fn n_inputs(&self) -> usize {
        self.unit_loads.len()
    }

    fn step(&mut self, inputs: &[f64], h: f64) -> Result<(), StepError> {
        let n_act = self.unit_loads.len();
        if inputs.len() != n_act || inputs.iter().any(|u| !u.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "inputs must be {n_act} finite number(s), got {inputs:?}"
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "step size must be positive and finite, got {h}"
            )));
        }
        if n_act > 1 {
            return self.step_inputs(inputs, h);
        }
        if self.dynamics.is_some() {
            return self.step_dynamic(inputs[0], 0.0, h);
        }
        let (f0, f1) = (self.state.inputs[0], inputs[0]);
        self.ensure_iteration_matrix()?;
        self.last_increments = 0;
        self.last_snaps.clear();
        // The path points before the state, for the predictor.
        let n = self.state.q.len();
        self.prior = self
            .state
            .path
            .chunks_exact(n + 1)
            .map(|c| (c[0], c[1..].to_vec()))
            .collect();
        let mut x = self.state.q.clone();
        let e_before = self.internal_energy_of(&x);
        let q_before = self.sys.coordinates(&x);
        let w = if self.displacement {
            let (its, w, _) =
                self.follow_displacement(&mut x, self.u_ref + f0, self.u_ref + f1, self.force)?;
            self.last_iterations = its;
            // The reaction as a function of the state alone (equal to the solver's multiplier
            // to the tolerance), so that a restored FMU state continues bit for bit.
            self.force = self.reaction(&x);
            w
        } else {
            // A failed step leaves the symmetry record as it was.
            let kept = (
                self.symmetry_lost,
                self.symmetric_stable_at,
                self.symmetry_unstable,
            );
            self.symmetry_events.clear();
            self.last_iterations = self.follow(&mut x, f0, f1).inspect_err(|_| {
                (
                    self.symmetry_lost,
                    self.symmetric_stable_at,
                    self.symmetry_unstable,
                ) = kept;
                self.symmetry_events.clear();
            })?;
            self.force = f1;
            let q_after = self.sys.coordinates(&x);
            f1 * (self.work_conjugate(&q_after) - self.work_conjugate(&q_before))
        };
        let e_after = self.sys.strain_energy(&x) + self.sys.crease_energy(&x);
        self.internal_energy = (x.clone(), e_after);
        let s = &mut self.state;
        s.w_ext += w;
        s.e_dissipated += w - (e_after - e_before);
        s.q = x;
        s.inputs[0] = f1;
        s.time += h;
        s.lin = self.kept.point().map(<[f64]>::to_vec).unwrap_or_default();
        s.hist = quasi_static_history(&self.kept);
        s.path.clear();
        for (f, x) in std::mem::take(&mut self.prior) {
            s.path.push(f);
            s.path.extend_from_slice(&x);
        }
        Ok(())
    }

    fn outputs(&self) -> Outputs {
        self.outputs_at(&self.state.q, self.force)
    }

    fn cheap_outputs(&self) -> Outputs {
        self.outputs_with(&self.state.q, self.force, false)
    }

    fn stress_field(&self) -> Vec<VonMisesSample> {
        self.von_mises_field(&self.state.q)
    }

    fn output_derivatives(&mut self, du: &[f64]) -> Result<Outputs, String> {
        crate::simulation::check_direction(du, 1)?;
        if self.dynamics.is_some() {
            return Err("output derivatives are provided in quasi-static mode only (in dynamic mode the outputs at a communication point do not depend on the input held over the next step)".into());
        }
        let x = self.state.q.clone();
        let displacement = self.displacement;
        // dx/dF = K⁻¹Q: from the kept factor where it is the tangent of this state, else from a
        // factor of its own (so that the kept one, and the steps after, are as without this call).
        // Under displacement control (input U = Qᵀx) dx/dU = K⁻¹Q/(QᵀK⁻¹Q), from a factor of
        // K + k·QQᵀ (with the solver's large k, positive definite where K is on the plane Qᵀdx = 0, the stability
        // of a displacement-controlled state; its A⁻¹Q is parallel to K⁻¹Q).
        let aq = if !displacement && self.kept.point() == Some(&x[..]) {
            self.kept.load_compliance().map(<[f64]>::to_vec)
        } else {
            if self.sensitivity.is_none() {
                self.sensitivity = Some(
                    IterationMatrix::new(&self.sys.pattern)
                        .map_err(|e| format!("symbolic factorization: {e:?}"))?,
                );
            }
            let m = self.sensitivity.as_mut().expect("made above");
            if m.point() != Some(&x[..]) || displacement {
                let stable = m
                    .refresh(&mut self.sys, &self.mass, &x, 0.0, displacement, 0.0)
                    .map_err(|e| format!("the tangent cannot be factorized: {e}"))?;
                if !stable {
                    m.invalidate();
                    return Err(format!(
                        "the tangent at input {} is not positive definite (a limit point or an unstable state): no derivative",
                        if displacement { self.state.inputs[0] } else { self.force }
                    ));
                }
            }
            m.load_compliance().map(<[f64]>::to_vec)
        };
        let aq = aq.ok_or("no factor of the tangent")?;
        let per_input = if displacement {
            let c = dot(&self.sys.load, &aq);
            if !(c > 0.0 && c.is_finite()) {
                return Err(
                    "the load pattern has no compliance at this state: no derivative".into(),
                );
            }
            1.0 / c
        } else {
            1.0
        };
        let dx: Vec<f64> = aq.iter().map(|a| a * per_input * du[0]).collect();
        let Some(delta) = crate::simulation::difference_step(&dx) else {
            let o = self.outputs();
            return Ok(crate::simulation::output_difference(&o, &o, 1.0));
        };
        let at = |m: &mut Self, sign: f64| {
            let xs: Vec<f64> = x
                .iter()
                .zip(&dx)
                .map(|(a, d)| a + sign * delta * d)
                .collect();
            // The load: the input under force control; under displacement control the reaction
            // of the state, as after a step.
            let force = if displacement {
                m.reaction(&xs)
            } else {
                m.force + sign * delta * du[0]
            };
            m.outputs_at(&xs, force)
        };
        let (plus, minus) = (at(self, 1.0), at(self, -1.0));
        Ok(crate::simulation::output_difference(
            &plus,
            &minus,
            2.0 * delta,
        ))
    }

    fn surface_field(&self, subdivisions: usize) -> Option<crate::field::SurfaceField> {
        Some(crate::field::surface(
            &self.sys,
            &self.state.q,
            subdivisions,
        ))
    }

    fn step_work(&self) -> crate::simulation::StepWork {
        crate::simulation::StepWork {
            iterations: self.last_iterations,
            increments: self.last_increments,
            snaps: self.last_snaps.clone(),
            symmetry_events: self.symmetry_events.clone(),
            symmetry_unstable: self.symmetry_unstable,
        }
    }

    fn build_note(&self) -> Option<String> {
        let fixes = self.sys.mirrored_fixes();
        if fixes.is_empty() {
            return None;
        }
        let mut named: Vec<String> = fixes
            .iter()
            .map(|&s| {
                let (node, c) = (s / 9, s % 9);
                let (name, _) = self.nearest_named_point(&self.sys.mesh.reference_position(node));
                let what = [
                    "x", "y", "z", "r_x.x", "r_x.y", "r_x.z", "r_y.x", "r_y.y", "r_y.z",
                ][c];
                format!("{name} in {what}")
            })
            .collect();
        named.sort();
        named.dedup();
        Some(format!(
            "half model: the scene's supports are not mirror-symmetric, and the half model holds the mirror images too ({} fixed as well): it is the unit with symmetric supports. With the scene's supports the whole unit carries the loads' moment about the mirror normal at one support and is not symmetric from the first load on",
            named.join(", ")
        ))
    }

    fn work_report(&self) -> Option<String> {
        let (st, c) = self.dynamic_counters()?;
        Some(format!(
            "time steps {} (rejected {}, restarts {}), Newton iterations {}, tangents {}, factorizations {}, residuals {}; assembly {:.3} s, factorization {:.3} s, solve {:.3} s, residual {:.3} s",
            st.steps,
            st.rejected,
            st.restarts,
            st.iterations,
            c.tangents,
            c.factorizations,
            c.residuals,
            c.assembly,
            c.factorization,
            c.solve,
            c.residual
        ))
    }

    fn step_ramp(&mut self, inputs: &[f64], slopes: &[f64], h: f64) -> Result<(), StepError> {
        let n_act = self.unit_loads.len();
        if slopes.len() != n_act || slopes.iter().any(|s| !s.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "input derivatives must be {n_act} finite number(s), got {slopes:?}"
            )));
        }
        if self.dynamics.is_some() && inputs.len() == 1 && inputs[0].is_finite() {
            if !(h > 0.0 && h.is_finite()) {
                return Err(StepError::BadArgument(format!(
                    "step size must be positive and finite, got {h}"
                )));
            }
            return self.step_dynamic(inputs[0], slopes[0], h);
        }
        // Quasi-static: the equilibrium of the input at the end of the step.
        match crate::simulation::ramped_inputs(inputs, slopes, h)? {
            None => self.step(inputs, h),
            Some(end) => self.step(&end, h),
        }
    }
}

impl FlexibleModel {
    /// One communication step of mode = dynamic: the equations of motion integrated from the
    /// state's time over `h` with the actuator load F(t) = f + slope·(t − t_n). On error the
    /// state is unchanged.
    fn step_dynamic(&mut self, f: f64, slope: f64, h: f64) -> Result<(), StepError> {
        let n = self.state.q.len();
        let d = self.dynamics.as_mut().expect("dynamic model");
        let st = &self.state;
        let hist = if st.hist.len() == 4 {
            [st.hist[0], st.hist[1], st.hist[2], st.hist[3]]
        } else {
            [f64::NAN, 0.0, 0.0, 0.0]
        };
        // The kept iteration matrix is workspace: rebuilt from the state after a restore.
        let (at, fh) = d.integ.factor_point();
        if at != &st.lin[..] || (fh != hist[2] && !st.lin.is_empty()) {
            d.integ
                .restore_factor(&mut self.sys, &st.lin, hist[2], 0.0)
                .map_err(|e| StepError::NotConverged {
                    detail: format!("the iteration matrix of the state: {e}"),
                })?;
        }
        let (acc, alg) = if st.acc.len() == 2 * n {
            (st.acc[..n].to_vec(), st.acc[n..].to_vec())
        } else {
            (Vec::new(), Vec::new())
        };
        let mut ds = DynState {
            t: st.time,
            q: st.q.clone(),
            v: st.v.clone(),
            acc,
            alg,
            lambda: hist[0],
            h: hist[1],
            w_ext: st.w_ext,
            e_damping: hist[3],
        };
        let t0 = st.time;
        let t1 = t0 + h;
        let before = d.integ.steps;
        d.integ
            .advance(&mut self.sys, &mut ds, t1, &|t| f + slope * (t - t0))
            .map_err(|e| match e {
                DynError::BadArgument(m) => StepError::BadArgument(m),
                e => StepError::NotConverged {
                    detail: e.to_string(),
                },
            })?;
        let e_int = self.sys.strain_energy(&ds.q) + self.sys.crease_energy(&ds.q);
        let e_kin = d.integ.kinetic_energy(&ds.v);
        let (lin, fh) = d.integ.factor_point();
        let s = &mut self.state;
        s.lin = lin.to_vec();
        s.hist = vec![ds.lambda, ds.h, fh, ds.e_damping];
        s.e_dissipated = ds.w_ext - (e_int - d.e_int0) - e_kin;
        s.w_ext = ds.w_ext;
        s.q = ds.q;
        s.v = ds.v;
        s.acc = ds.acc;
        s.acc.extend_from_slice(&ds.alg);
        s.inputs[0] = f + slope * h;
        s.time = t1;
        self.force = s.inputs[0];
        let done = d.integ.steps.since(&before);
        self.last_increments = done.steps + done.rejected;
        self.last_iterations = done.iterations;
        self.last_snaps.clear();
        Ok(())
    }

    /// Time-integration counters of a dynamic model.
    pub fn dynamic_counters(&self) -> Option<(StepCounters, Counters)> {
        self.dynamics
            .as_ref()
            .map(|d| (d.integ.steps, d.integ.counters))
    }
}

impl FlexibleModel {
    /// Strain + crease energy at `x`, from the last step's end where `x` is that state.
    fn internal_energy_of(&self, x: &[f64]) -> f64 {
        if self.internal_energy.0 == x {
            return self.internal_energy.1;
        }
        self.sys.strain_energy(x) + self.sys.crease_energy(x)
    }

    /// The outputs of unknowns `x` in equilibrium with the actuator load `force` (energies of
    /// work and dissipation from the current state).
    pub fn outputs_at(&self, x: &[f64], force: f64) -> Outputs {
        self.outputs_with(x, force, true)
    }

    /// The outputs at unknowns `x` and actuator load `force`; without the element sums
    /// (`e_strain`, `sigma_vm_max`) unless `full`.
    fn outputs_with(&self, x: &[f64], force: f64, full: bool) -> Outputs {
        let q = self.sys.coordinates(x);
        let pos = |n: usize| [q[slot(n, 0)], q[slot(n, 1)], q[slot(n, 2)]];
        let outline: Vec<[f64; 3]> = self.outline_nodes.iter().map(|&n| pos(n)).collect();
        let (p0, nrm) = self.layout.plane;
        let d_e = (0..self.sys.mesh.num_nodes)
            .map(|n| (Vector3::from(pos(n)) - p0).dot(&nrm).abs())
            .fold(0.0, f64::max);
        let disp = self.displacements_abs(&q);
        Outputs {
            rho: projected_area(&outline, [nrm.x, nrm.y, nrm.z]) / self.layout.flat_area,
            d_e,
            theta: self.crease_angle_stats(x).iter().map(|s| s.0).collect(),
            actuator_disp: disp
                .iter()
                .zip(&self.disp_rest)
                .map(|(a, b)| a - b)
                .collect(),
            actuator_force: vec![force],
            e_crease: self.sys.crease_energy(x),
            e_strain: if full {
                self.sys.strain_energy(x)
            } else {
                f64::NAN
            },
            e_kinetic: self
                .dynamics
                .as_ref()
                .map(|d| d.integ.kinetic_energy(&self.state.v))
                .unwrap_or(0.0),
            e_dissipated: self.state.e_dissipated,
            e_damping: self.state.hist.get(3).copied().unwrap_or(0.0),
            e_num: if self.dynamics.is_some() {
                self.state.e_dissipated - self.state.hist.get(3).copied().unwrap_or(0.0)
            } else {
                0.0
            },
            w_ext: self.state.w_ext,
            sigma_vm_max: if full {
                self.von_mises_max(x).0
            } else {
                f64::NAN
            },
            partial: !full,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{cut_increment, extrapolate};

    #[test]
    fn a_crawling_jump_is_retried_at_the_snap_resolution() {
        // Abandoned quickly: halved, whatever its size, in either direction.
        assert_eq!(cut_increment(0.08, 4, 0.0127, 10), 0.04);
        assert_eq!(cut_increment(-0.08, 10, 0.0127, 10), 0.04);
        // After a crawl: the snap resolution, or half when that is shorter.
        let snap = 0.01269;
        let at = snap * (1.0 - 1e-9);
        assert_eq!(cut_increment(0.08, 11, snap, 10), at);
        assert_eq!(cut_increment(-0.08, 52, snap, 10), at);
        assert_eq!(cut_increment(0.02, 52, snap, 10), 0.01);
        // The retry is an increment at the snap resolution whatever the rounding of s + ds − s
        // (the path follower treats longer ones as cuttable).
        for k in 0..10_000 {
            let s = 0.001 * k as f64 + 1.234567e-3;
            let ds = cut_increment(0.08, 52, snap, 10);
            assert!(((s + ds) - s).abs() <= snap, "at s = {s}");
        }
    }

    #[test]
    fn extrapolation_is_exact_for_polynomials_of_its_degree() {
        // x(s) = (1 + 2s − 3s², −s + s²) through three unevenly spaced points, extrapolated.
        let f = |s: f64| vec![1.0 + 2.0 * s - 3.0 * s * s, -s + s * s];
        let history: Vec<(f64, Vec<f64>)> = [0.1, 0.25, 0.3].iter().map(|&s| (s, f(s))).collect();
        let mut out = vec![0.0; 2];
        extrapolate(&history, 0.42, &mut out);
        for (a, b) in out.iter().zip(f(0.42)) {
            assert!((a - b).abs() < 1e-13, "{a} vs {b}");
        }
        // Two points: the secant.
        extrapolate(&history[1..], 0.4, &mut out);
        let secant = |k: usize| f(0.3)[k] + (f(0.3)[k] - f(0.25)[k]) * (0.4 - 0.3) / 0.05;
        assert!((out[0] - secant(0)).abs() < 1e-13 && (out[1] - secant(1)).abs() < 1e-13);
    }
}
