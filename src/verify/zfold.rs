//! The Z-fold verification of §4.1: the flexible single-crease Z-fold (two 25 × 50 mm ANCF facets
//! joined by a crease spring) under the dragging load q on its free edges.
//!
//! Checks that can fail:
//! * moment balance of each facet: the crease moment per length averaged along the crease equals
//!   q times the crease's mean height above the loaded edges (the lever arm of q), within 1% at
//!   every load step. The mean heights integrate the cubic Hermite edges (nodal z and dz/dy); the
//!   balance is exact for a straight crease and holds to discretization accuracy otherwise (the
//!   crease bows slightly along its length through anticlastic bending);
//! * with facets made stiff (E × 1e4) and a small load (q = 20–50 N/m, where φ is sensitive to the
//!   crease law) the flexible φ comes within 1° of the rigid Z-fold model.
//!
//! The mesh study of Fig. 9–10 reports φ (mean and spread along the crease) and d_e at full load.

use super::CaseResult;
use crate::crease::CreaseLaw;
use crate::flexible::FlexibleModel;
use crate::mesh::slot;
use crate::rigid::RigidModel;
use crate::scene::{Fidelity, Scene};
use crate::simulation::Model;
use std::time::Instant;

const SCENE: &str = include_str!("../../fmu/scenes/zfold.toml");

/// The built-in Z-fold scene with a mesh, a stiffness factor, quasi-static and flexible.
pub fn scene(nx: u32, ny: u32, stiffness: f64) -> Scene {
    let mut s = Scene::from_toml_str(SCENE).expect("built-in scene");
    s.mesh.nx = nx;
    s.mesh.ny = ny;
    s.material.young *= stiffness;
    s.simulation.fidelity = Fidelity::Flexible;
    s
}

/// One converged load step.
#[derive(Clone, Debug)]
pub struct ZfoldStep {
    pub q: f64,
    /// Unilateral angle φ = θ/2 along the crease: length-weighted mean, min, max (rad).
    pub phi_mean: f64,
    pub phi_min: f64,
    pub phi_max: f64,
    pub d_e: f64,
    /// Mean crease moment per length (N·m/m) and q × mean lever arm (N·m/m).
    pub moment: f64,
    pub lever_moment: f64,
    pub iterations: usize,
}

/// Quasi-static load stepping to `q_max` in `steps` equal increments.
pub fn run(nx: u32, ny: u32, stiffness: f64, q_max: f64, steps: usize) -> (Vec<ZfoldStep>, f64) {
    let (out, secs, err) = try_run(nx, ny, stiffness, q_max, steps);
    if let Some(e) = err {
        panic!("Z-fold {nx}x{ny} step failed: {e}");
    }
    (out, secs)
}

/// Like [`run`], stopping at the first failed step (returned with the steps before it).
pub fn try_run(
    nx: u32,
    ny: u32,
    stiffness: f64,
    q_max: f64,
    steps: usize,
) -> (Vec<ZfoldStep>, f64, Option<String>) {
    try_run_graded(nx, ny, stiffness, 1.0, q_max, steps)
}

/// Like [`try_run`] on a mesh graded towards the crease with exponent `grading`.
pub fn try_run_graded(
    nx: u32,
    ny: u32,
    stiffness: f64,
    grading: f64,
    q_max: f64,
    steps: usize,
) -> (Vec<ZfoldStep>, f64, Option<String>) {
    let mut sc = scene(nx, ny, stiffness);
    sc.mesh.crease_grading = grading;
    let t0 = Instant::now();
    let mut m = FlexibleModel::new(&sc, CreaseLaw::default_law()).expect("Z-fold builds");
    let mut out = Vec::new();
    for k in 1..=steps {
        let q = q_max * k as f64 / steps as f64;
        if let Err(e) = m.step(&[q], 1.0) {
            return (
                out,
                t0.elapsed().as_secs_f64(),
                Some(format!("at q = {q}: {e}")),
            );
        }
        out.push(measure(&m, q));
    }
    (out, t0.elapsed().as_secs_f64(), None)
}

fn measure(m: &FlexibleModel, q: f64) -> ZfoldStep {
    let x = &m.state().q;
    let coords = m.sys.coordinates(x);
    let law = m.sys.crease_law().expect("creases");
    let (mut lm, mut l, mut pmin, mut pmax, mut lphi) =
        (0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for (_, th, len) in m.sys.crease_angles(x) {
        lm += len * law.moment_theta_with_contact(th).0;
        l += len;
        lphi += len * th / 2.0;
        pmin = pmin.min(th / 2.0);
        pmax = pmax.max(th / 2.0);
    }
    // Lever arm of the edge load: crease height minus the mean height of the loaded edge, both
    // integrated with the cubic Hermite interpolation of the element edges (nodal z and dz/dy):
    // ∫ z dy = Σ h (z_a + z_b)/2 + h² (z'_a − z'_b)/12.
    let mesh = &m.sys.mesh;
    let mean_height = |facet: usize, edge: usize| {
        let nodes: Vec<usize> = mesh.facets[facet]
            .edge_nodes(edge)
            .into_iter()
            .map(|n| mesh.global_node(facet, n))
            .collect();
        let (_, kt, _) = mesh.facets[facet].edge_tangent(edge);
        let total = (mesh.reference_position(nodes[nodes.len() - 1])
            - mesh.reference_position(nodes[0]))
        .norm();
        let h = total / (nodes.len() - 1) as f64;
        nodes
            .windows(2)
            .map(|w| {
                let (za, zb) = (coords[slot(w[0], 2)], coords[slot(w[1], 2)]);
                let (da, db) = (
                    coords[slot(w[0], 3 * kt + 2)],
                    coords[slot(w[1], 3 * kt + 2)],
                );
                h * (za + zb) / 2.0 + h * h * (da - db) / 12.0
            })
            .sum::<f64>()
            / total
    };
    let ze = mean_height(0, 1);
    let zc = mean_height(0, 3);
    ZfoldStep {
        q,
        phi_mean: lphi / l,
        phi_min: pmin,
        phi_max: pmax,
        d_e: m.outputs().d_e,
        moment: lm / l,
        lever_moment: q * (zc - ze),
        iterations: m.last_iterations,
    }
}

/// The rigid Z-fold's φ at load q (rad).
pub fn rigid_phi(q: f64) -> f64 {
    let sc = Scene::from_toml_str(SCENE).expect("built-in scene");
    let mut r = RigidModel::new(&sc, CreaseLaw::default_law()).expect("rigid Z-fold");
    r.step(&[q], 1.0).expect("rigid equilibrium");
    0.5 * r.outputs().theta[0]
}

/// Fast cases: moment balance along a coarse path, stiff facets against the rigid model.
pub fn cases() -> Vec<CaseResult> {
    let mut rows = Vec::new();
    let (nx, ny) = (10, 10);
    let (path, secs) = run(nx, ny, 1.0, 1460.0, 10);
    let worst = worst_balance(&path);
    let last = path.last().expect("steps");
    rows.push(CaseResult::with_error(
        "zfold moment balance (worst step)",
        last.lever_moment,
        last.moment,
        worst,
        0.01,
        &format!("{nx}x{ny}"),
        secs,
    ));
    for q in [20.0, 50.0] {
        let t = Instant::now();
        let (p, _) = run(8, 4, 1e4, q, 2);
        let phi = p.last().expect("steps").phi_mean;
        let rigid = rigid_phi(q);
        rows.push(CaseResult::with_error(
            &format!("zfold stiff q={q} phi vs rigid [deg]"),
            rigid.to_degrees(),
            phi.to_degrees(),
            (phi - rigid).to_degrees(),
            1.0,
            "8x4 Ex1e4",
            t.elapsed().as_secs_f64(),
        ));
    }
    rows
}

/// Worst relative moment-balance error along a path.
pub fn worst_balance(path: &[ZfoldStep]) -> f64 {
    path.iter()
        .map(|s| (s.moment - s.lever_moment).abs() / s.lever_moment.abs())
        .fold(0.0, f64::max)
}

/// One row of the mesh study.
pub struct StudyRow {
    pub mesh: (u32, u32),
    pub last: ZfoldStep,
    pub iterations: usize,
    pub worst_balance: f64,
    pub seconds: f64,
    /// Why the path stopped short of full load, if it did.
    pub failure: Option<String>,
    /// Every converged load step.
    pub path: Vec<ZfoldStep>,
}

/// The mesh study of Fig. 9–10 at full load.
pub fn mesh_study(meshes: &[(u32, u32)], steps: usize) -> Vec<StudyRow> {
    mesh_study_graded(meshes, 1.0, steps)
}

/// [`mesh_study`] on meshes graded towards the crease with exponent `grading`.
pub fn mesh_study_graded(meshes: &[(u32, u32)], grading: f64, steps: usize) -> Vec<StudyRow> {
    meshes
        .iter()
        .map(|&(nx, ny)| {
            let (path, seconds, failure) = try_run_graded(nx, ny, 1.0, grading, 1460.0, steps);
            StudyRow {
                mesh: (nx, ny),
                last: path.last().cloned().unwrap_or(ZfoldStep {
                    q: 0.0,
                    phi_mean: f64::NAN,
                    phi_min: f64::NAN,
                    phi_max: f64::NAN,
                    d_e: f64::NAN,
                    moment: f64::NAN,
                    lever_moment: f64::NAN,
                    iterations: 0,
                }),
                iterations: path.iter().map(|s| s.iterations).sum(),
                worst_balance: worst_balance(&path),
                seconds,
                failure,
                path,
            }
        })
        .collect()
}
