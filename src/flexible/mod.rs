//! Flexible models (fidelity = flexible): ANCF thin plate facets joined at creases by shared
//! position and along-crease gradient (Eq. 3, d_c = 0) and loaded by the crease springs of the
//! moment–angle law (Eq. 4).
//!
//! Initialization is the form-finding of §3.2 (Fig. 6): the rigid rest state e0ʳ is the
//! stress-free reference, and Newton iterations on Q_s + Q_c = 0 from it give the prestressed
//! equilibrium e0ᶠ, the starting state. Quasi-static steps then follow the equilibrium path from
//! the last converged state to the equilibrium for the new input (adaptive sub-increments when a
//! direct Newton solve fails; fmi2Discard with the state unchanged when even they fail).

pub mod layout;

use crate::crease::CreaseLaw;
use crate::element::{PlateMaterial, Quadrature, Vec36};
use crate::mesh::{slot, Facet};
use crate::problem::{CreaseCouple, EdgeSupport, Load, NodeCoord, PlateProblem, StaticModel};
use crate::rigid::mechanism::projected_area;
use crate::rigid::RigidModel;
use crate::scene::{Mode, Scene, SceneError};
use crate::simulation::{BuildError, Model, Outputs, State, StepError};
use crate::solve::bordered::bordered_solve;
use crate::solve::linear::SparseSolver;
use crate::solve::linear::{FactorKind, LinearError};
use crate::solve::newton::{newton_solve, NewtonOptions, NonlinearSystem};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn fail_linear(e: LinearError, f: f64) -> StepError {
    StepError::NotConverged {
        detail: format!("tangent at input {f}: {e:?}"),
    }
}
use layout::{Layout, Place, UnitLoad};
use nalgebra::Vector3;

/// What form-finding reports.
#[derive(Clone, Debug, Default)]
pub struct FormFinding {
    pub iterations: usize,
    pub residual: f64,
}

/// A flexible model of a scene.
pub struct FlexibleModel {
    pub sys: StaticModel,
    solver: SparseSolver,
    pub layout: Layout,
    newton: NewtonOptions,
    /// Full-slot load vector per unit input (for the work).
    unit_load: Vec<f64>,
    outline_nodes: Vec<usize>,
    disp_nodes: Vec<(Vec<usize>, Vector3<f64>)>,
    disp_rest: Vec<f64>,
    n_creases: usize,
    pub form_finding: FormFinding,
    /// Newton iterations of the last step (all sub-increments).
    pub last_iterations: usize,
    /// Largest node motion per path increment (m), and the matching increment of U.
    max_move: f64,
    max_du: f64,
    state: State,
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

/// The plate problem of a layout: mesh, supports, crease couples, loads per unit input.
pub fn plate_problem(
    scene: &Scene,
    layout: &Layout,
    law: CreaseLaw,
) -> Result<PlateProblem, BuildError> {
    if scene.actuators.len() != 1 {
        return Err(scene_err(
            "actuators",
            "the flexible model drives exactly one actuator".into(),
        ));
    }
    let facets: Vec<Facet> = layout
        .facets
        .iter()
        .map(|f| Facet {
            origin: f.origin,
            a: f.a,
            b: f.b,
            nx: f.nx,
            ny: f.ny,
            grading: 1.0,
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
                    format!("crease {}: node couple {k} does not coincide", ci + 1),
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
            let end = k == 0 || k + 1 == ni.len();
            creases.push(CreaseCouple {
                crease: ci,
                node_i: (c.fi, a),
                node_j: (c.fj, b),
                flip_i,
                flip_j: layout.facets[c.fj].flip,
                tangent,
                length: len / ne * if end { 0.5 } else { 1.0 },
            });
        }
    }
    let mut loads = Vec::new();
    for l in &layout.loads[0] {
        loads.push(match l {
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
        });
    }
    Ok(PlateProblem {
        supports: vec![[EdgeSupport::Free; 4]; facets.len()],
        facets,
        material,
        quadrature: Quadrature::default(),
        fixes,
        shares,
        remove_inplane_rigid: false,
        loads,
        creases,
        crease_law: Some(law),
    })
}

impl FlexibleModel {
    pub fn new(scene: &Scene, law: CreaseLaw) -> Result<FlexibleModel, BuildError> {
        if scene.simulation.mode == Mode::Dynamic {
            return Err(BuildError::NotImplemented(
                "fidelity = flexible with mode = dynamic: flexible dynamics is not available yet (use mode = quasistatic, or fidelity = rigid for dynamics)".into(),
            ));
        }
        let rigid = RigidModel::new(scene, law.clone())?;
        let layout = Layout::new(scene, rigid.rest_coordinate());
        let problem = plate_problem(scene, &layout, law)?;
        let mut sys = StaticModel::new(&problem);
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
        let unit_load = sys.load_full.clone();
        let n_creases = layout.creases.len();
        let state = State {
            time: 0.0,
            q: x,
            v: Vec::new(),
            inputs: vec![0.0],
            w_ext: 0.0,
            e_dissipated: 0.0,
        };
        let mut m = FlexibleModel {
            sys,
            solver,
            layout,
            newton,
            unit_load,
            outline_nodes,
            disp_nodes,
            disp_rest: Vec::new(),
            n_creases,
            form_finding: FormFinding {
                iterations: report.iterations,
                residual: report.residual,
            },
            last_iterations: 0,
            max_move: 0.0,
            max_du: 0.0,
            state,
        };
        m.disp_rest = m.displacements_abs(&m.sys.coordinates(&m.state.q));
        // Increments of U move the loaded points by about 2% of the structure's size.
        m.max_move = 0.02 * m.layout.size;
        let total: f64 = m.unit_load.iter().map(|v| v.abs()).sum();
        m.max_du = m.max_move * total;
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

    /// Follows the equilibrium path from `x` (in equilibrium with input `f0`) to input `f1`.
    ///
    /// The path is traced under displacement control of the load pattern's work-conjugate
    /// displacement U = Qᵀx ([`bordered_solve`]): the structure is a mechanism stiffened only by
    /// the creases, so under load control a tiny load change is a large motion along the soft
    /// mode and Newton wanders (and can jump to another branch); under displacement control each
    /// increment is well posed. Increments of U follow the tangent predictor, are cut on failure
    /// and grown after easy ones; the target input is bracketed and found by secant iterations on
    /// U, and a final load-controlled Newton solve lands on the input exactly. If the input turns
    /// back before the target, the path has a limit point: reported, never jumped over.
    /// Returns the Newton iterations spent; on failure `x` is unspecified.
    fn follow(&mut self, x: &mut [f64], f0: f64, f1: f64) -> Result<usize, StepError> {
        if f1 == f0 {
            return Ok(0);
        }
        let q = self.sys.load.clone();
        let dir = (f1 - f0).signum();
        let tol = self.newton.tol_residual;
        let maxit = self.newton.max_iterations;
        let mut iterations = 0;
        let (mut u, mut f) = (dot(&q, x), f0);
        let mut fmax = f0;
        let mut du_cap = self.max_du;
        let mut trial = x.to_vec();
        let mut a = vec![0.0; q.len()];
        // The input of a converged corrector is known to about the solver tolerance: a smaller
        // backward move is no evidence of another branch.
        let noise = 1e3 * tol * f0.abs().max(f1.abs()).max(1e-12);
        let fail = |f: f64| StepError::NotConverged {
            detail: format!(
                "the equilibrium path from input {f0} to {f1} could not be followed beyond {f}"
            ),
        };
        for _ in 0..100_000 {
            // Tangent direction a = K⁻¹Q and compliance c = Qᵀa at the current equilibrium.
            let mut r = vec![0.0; q.len()];
            self.sys.residual_and_tangent(x, f, &mut r);
            let kind = self
                .solver
                .factorize(self.sys.tangent_values())
                .map_err(|e| fail_linear(e, f))?;
            if kind != FactorKind::Cholesky {
                // The tangent stopped being positive definite: the equilibrium is unstable under
                // load control (a limit point or a bifurcation was passed on the way here).
                return Err(StepError::LimitPoint {
                    input: f1,
                    limit_input: fmax,
                });
            }
            a.copy_from_slice(&q);
            self.solver
                .solve_in_place(&mut a)
                .map_err(|e| fail_linear(e, f))?;
            // Compliance c = dU/dF along the path, positive on a stable path.
            let c = dot(&q, &a);
            let mut du = if c > 0.0 {
                ((f1 - f) * c).abs().min(du_cap) * dir
            } else {
                du_cap * dir
            };
            loop {
                // Predictor along the tangent, corrector under displacement control.
                let mut ft = f;
                trial.copy_from_slice(x);
                if c > 0.0 {
                    ft += du / c;
                    for i in 0..x.len() {
                        trial[i] += du / c * a[i];
                    }
                }
                match bordered_solve(
                    &mut self.sys,
                    &mut self.solver,
                    &mut trial,
                    &mut ft,
                    &q,
                    u + du,
                    tol,
                    maxit,
                ) {
                    // An increment whose input moved against the path direction jumped to another
                    // branch, or crossed a limit point (then the tangent test above reports it at
                    // a smaller increment): cut it.
                    Ok(rep) if self.is_continuous(x, &trial) && (ft - f) * dir > -noise => {
                        iterations += rep.iterations;
                        if (ft - f1) * dir >= 0.0 {
                            return self.land(x, &trial, (u, f), (u + du, ft), f1, iterations);
                        }
                        x.copy_from_slice(&trial);
                        u += du;
                        f = ft;
                        fmax = if dir > 0.0 { fmax.max(f) } else { fmax.min(f) };
                        if rep.iterations <= 4 {
                            du_cap = (du_cap * 1.5).min(self.max_du);
                        }
                        break;
                    }
                    _ => {
                        du *= 0.5;
                        du_cap = du.abs();
                        if du.abs() < 1e-9 * self.max_du {
                            return Err(fail(f));
                        }
                    }
                }
            }
        }
        Err(fail(f))
    }

    /// Traces the equilibrium path under displacement control of U = Qᵀx from the current state
    /// in increments of at most `du_max`, cut on failure, until the input reaches `f_end` or U
    /// grew by `u_span`; `on_step(model, U, F)` after every converged increment. The state is left
    /// at the last converged point (a study tool: limit points of F(U) are passed, not reported).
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
        let mut trial = x.clone();
        while f < f_end && u - u0 < u_span {
            trial.copy_from_slice(&x);
            let mut ft = f;
            match bordered_solve(
                &mut self.sys,
                &mut self.solver,
                &mut trial,
                &mut ft,
                &q,
                u + du,
                self.newton.tol_residual,
                self.newton.max_iterations,
            ) {
                Ok(rep) if self.is_continuous(&x, &trial) => {
                    x.copy_from_slice(&trial);
                    u += du;
                    f = ft;
                    self.state.q.copy_from_slice(&x);
                    self.state.inputs[0] = f;
                    on_step(self, u, f);
                    if rep.iterations <= 4 {
                        du = (du * 1.5).min(du_max);
                    }
                }
                _ => {
                    du *= 0.5;
                    if du < 1e-9 * du_max {
                        return Err(StepError::NotConverged {
                            detail: format!("displacement control stalled at U = {u}, F = {f}"),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Increment of U that moves the loaded points by about 2% of the structure's size.
    pub fn default_du(&self) -> f64 {
        self.max_du
    }

    /// The target input lies between the equilibria (u_a, f_a) at `x` and (u_b, f_b) at `xb`:
    /// load-controlled Newton at exactly `f1` from the state interpolated between them (close to
    /// the solution, so the soft mode does not send Newton astray); where that fails, Illinois
    /// false-position iterations on U bracket the input first.
    fn land(
        &mut self,
        x: &mut [f64],
        xb: &[f64],
        (mut ua, mut fa): (f64, f64),
        (mut ub, mut fb): (f64, f64),
        f1: f64,
        mut iterations: usize,
    ) -> Result<usize, StepError> {
        let q = self.sys.load.clone();
        let tol = self.newton.tol_residual;
        let maxit = self.newton.max_iterations;
        let mut xa = x.to_vec();
        let mut xb = xb.to_vec();
        let mut trial = x.to_vec();
        let w = ((f1 - fa) / (fb - fa)).clamp(0.0, 1.0);
        for i in 0..trial.len() {
            trial[i] = xa[i] + w * (xb[i] - xa[i]);
        }
        if let Ok(rep) = newton_solve(
            &mut self.sys,
            &mut self.solver,
            &mut trial,
            f1,
            &self.newton,
        ) {
            if self.max_node_move(&xa, &trial) <= self.max_node_move(&xa, &xb) + 1e-12 {
                x.copy_from_slice(&trial);
                return Ok(iterations + rep.iterations);
            }
        }
        let mut side = 0i32;
        for _ in 0..60 {
            let w = ((f1 - fa) / (fb - fa)).clamp(0.0, 1.0);
            let us = ua + w * (ub - ua);
            for i in 0..trial.len() {
                trial[i] = xa[i] + w * (xb[i] - xa[i]);
            }
            let mut fs = fa + w * (fb - fa);
            let rep = bordered_solve(
                &mut self.sys,
                &mut self.solver,
                &mut trial,
                &mut fs,
                &q,
                us,
                tol,
                maxit,
            )
            .map_err(|e| StepError::NotConverged {
                detail: format!("bracketing input {f1}: {e:?}"),
            })?;
            iterations += rep.iterations;
            if (fs - f1).abs() <= 1e-9 * f1.abs().max(fa.abs()).max(1e-12) {
                break;
            }
            // Illinois: halve the stale end's residual when the same end moves twice.
            if (fs - f1) * (fb - fa).signum() < 0.0 {
                (ua, fa) = (us, fs);
                xa.copy_from_slice(&trial);
                if side == -1 {
                    fb = f1 + 0.5 * (fb - f1);
                }
                side = -1;
            } else {
                (ub, fb) = (us, fs);
                xb.copy_from_slice(&trial);
                if side == 1 {
                    fa = f1 + 0.5 * (fa - f1);
                }
                side = 1;
            }
        }
        let rep = newton_solve(
            &mut self.sys,
            &mut self.solver,
            &mut trial,
            f1,
            &self.newton,
        )
        .map_err(|e| StepError::NotConverged {
            detail: format!("final load-controlled solve at input {f1}: {e:?}"),
        })?;
        x.copy_from_slice(&trial);
        Ok(iterations + rep.iterations)
    }

    /// Whether `b` continues the path from `a`: no node moved by more than twice the increment's
    /// nominal motion and no crease couple turned by more than 0.2 rad. A corrector can converge
    /// to a distant equilibrium (a crease couple snapping to the other side, a facet buckling the
    /// other way); such a jump is rejected and the increment cut.
    fn is_continuous(&self, a: &[f64], b: &[f64]) -> bool {
        if self.max_node_move(a, b) > 2.0 * self.max_move {
            return false;
        }
        let (ta, tb) = (self.sys.crease_angles(a), self.sys.crease_angles(b));
        ta.iter().zip(&tb).all(|(x, y)| (x.1 - y.1).abs() <= 0.2)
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

    /// Residual norm of the current state at its input.
    pub fn residual_norm(&mut self) -> f64 {
        let mut r = vec![0.0; self.sys.num_unknowns()];
        let x = self.state.q.clone();
        self.sys.residual(&x, self.state.inputs[0], &mut r).residual
    }
}

impl Model for FlexibleModel {
    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, s: State) -> Result<(), String> {
        if s.q.len() != self.state.q.len() || !s.v.is_empty() || s.inputs.len() != 1 {
            return Err("state does not belong to this model".into());
        }
        self.state = s;
        Ok(())
    }

    fn n_inputs(&self) -> usize {
        1
    }

    fn step(&mut self, inputs: &[f64], h: f64) -> Result<(), StepError> {
        if inputs.len() != 1 || !inputs[0].is_finite() {
            return Err(StepError::BadArgument(format!(
                "inputs must be 1 finite number, got {inputs:?}"
            )));
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(StepError::BadArgument(format!(
                "step size must be positive and finite, got {h}"
            )));
        }
        let (f0, f1) = (self.state.inputs[0], inputs[0]);
        let mut x = self.state.q.clone();
        let e_before = self.sys.strain_energy(&x) + self.sys.crease_energy(&x);
        let q_before = self.sys.coordinates(&x);
        self.last_iterations = self.follow(&mut x, f0, f1)?;
        let q_after = self.sys.coordinates(&x);
        let e_after = self.sys.strain_energy(&x) + self.sys.crease_energy(&x);
        let w = f1 * (self.work_conjugate(&q_after) - self.work_conjugate(&q_before));
        let s = &mut self.state;
        s.w_ext += w;
        s.e_dissipated += w - (e_after - e_before);
        s.q = x;
        s.inputs[0] = f1;
        s.time += h;
        Ok(())
    }

    fn outputs(&self) -> Outputs {
        let x = &self.state.q;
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
            e_crease: self.sys.crease_energy(x),
            e_strain: self.sys.strain_energy(x),
            e_kinetic: 0.0,
            e_dissipated: self.state.e_dissipated,
            w_ext: self.state.w_ext,
            sigma_vm_max: self.von_mises_max(x).0,
        }
    }
}
