//! Cantilever strip under end shear: Sze, K.Y., Liu, X.H., Lo, S.H. (2004),
//! "Popular benchmark problems for geometric nonlinear analysis of shells",
//! Finite Elements in Analysis and Design 40, 1551–1569, §3.1
//! (`/work/shared/reference/sze2004_cantilever_end_shear.csv`, ABAQUS S4R 16×1).
//!
//! L = 10, b = 1, h = 0.1, E = 1.2·10⁶, ν = 0; clamped at x = 0 (all 9
//! coordinates of the clamped nodes fixed); end shear P_max = 4 as a
//! fixed-direction line load 4/b on the free edge; 16×1 elements. Tip
//! displacement = mean of the free-edge nodes. The strip may be rotated in
//! its plane by `angle` about z (geometry, load and supports rotate with it);
//! `u` is then measured along the rotated axis.

use std::time::Instant;

use nalgebra::{Rotation3, Vector3};

use super::CaseResult;
use crate::element::PlateMaterial;
use crate::mesh::Facet;
use crate::problem::{EdgeSupport, Load, PlateProblem, StaticModel};
use crate::solve::{solve_path, PathOptions, PathReport, SparseSolver};

/// Reference table (load factor, −u, w) of Sze et al. (2004), copied from the CSV.
pub const SZE_TABLE: [(f64, f64, f64); 20] = [
    (0.05, 0.026, 0.663),
    (0.10, 0.103, 1.309),
    (0.15, 0.224, 1.922),
    (0.20, 0.381, 2.493),
    (0.25, 0.563, 3.015),
    (0.30, 0.763, 3.488),
    (0.35, 0.971, 3.912),
    (0.40, 1.184, 4.292),
    (0.45, 1.396, 4.631),
    (0.50, 1.604, 4.933),
    (0.55, 1.807, 5.202),
    (0.60, 2.002, 5.444),
    (0.65, 2.190, 5.660),
    (0.70, 2.370, 5.855),
    (0.75, 2.541, 6.031),
    (0.80, 2.705, 6.190),
    (0.85, 2.861, 6.335),
    (0.90, 3.010, 6.467),
    (0.95, 3.151, 6.588),
    (1.00, 3.286, 6.698),
];

/// Exudyn 1.13.6 `ObjectANCFThinPlate` 16×1 at P_max (reference README).
pub const EXUDYN_TIP: (f64, f64) = (3.2892, 6.6996);

/// Strip problem rotated by `angle` (rad) about z, `nx × ny` mesh.
pub fn problem(angle: f64, nx: usize, ny: usize) -> PlateProblem {
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
    let facet = Facet {
        origin: Vector3::zeros(),
        a: rot * Vector3::new(10.0, 0.0, 0.0),
        b: rot * Vector3::new(0.0, 1.0, 0.0),
        nx,
        ny,
        grading: 1.0,
        refine: [crate::mesh::facet::Refine::Both; 2],
    };
    let mat = PlateMaterial {
        young: 1.2e6,
        poisson: 0.0,
        thickness: 0.1,
        density: 1.0,
    };
    let mut p = PlateProblem::single(facet, mat);
    p.supports = vec![[
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::FullyFixed,
    ]];
    p.loads.push(Load::EdgeForce {
        facet: 0,
        edge: 1,
        force_per_length: Vector3::new(0.0, 0.0, 4.0 / 1.0),
    });
    p
}

/// Result of a strip run: (λ, −u, w) at every converged step, the path report, seconds.
pub struct StripRun {
    /// (λ, −u_tip, w_tip) per converged step.
    pub points: Vec<(f64, f64, f64)>,
    /// Path report (steps, timings).
    pub report: PathReport,
    /// Wall time (s).
    pub seconds: f64,
}

/// Runs the load path, hitting every reference load factor.
pub fn run(angle: f64, nx: usize) -> StripRun {
    let t = Instant::now();
    let p = problem(angle, nx, 1);
    let axis = p.facets[0].a.normalize();
    let mut model = StaticModel::new(&p);
    let mut solver = SparseSolver::new(&model.pattern).expect("symbolic");
    let mut x = model.initial_state();
    let tip = model.mesh.edge_nodes(0, 1);
    let opts = PathOptions {
        initial_increment: 0.05,
        max_increment: 0.05,
        targets: SZE_TABLE.iter().map(|r| r.0).collect(),
        ..Default::default()
    };
    // Store converged states; outputs are computed after the path, since the
    // model is mutably borrowed by the solver during it.
    let mut states: Vec<(f64, Vec<f64>)> = Vec::new();
    let report = solve_path(&mut model, &mut solver, &mut x, &opts, |rec, x| {
        states.push((rec.lambda, x.to_vec()))
    })
    .expect("strip path must converge");
    let points = states
        .iter()
        .map(|(lam, xs)| {
            let d = model.mean_displacement(xs, &tip);
            (*lam, -d.dot(&axis), d.z)
        })
        .collect();
    StripRun {
        points,
        report,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// Rows: worst path deviation vs the Sze table (relative to the final tip
/// displacement magnitude, tolerance 1 %), final −u and w vs Sze and vs Exudyn.
pub fn cases() -> (Vec<CaseResult>, StripRun) {
    let run = run(0.0, 16);
    let mesh = "16x1";
    let fin = (SZE_TABLE[19].1.powi(2) + SZE_TABLE[19].2.powi(2)).sqrt();
    let mut worst = (0.0, 0.0);
    for &(lam, ru, rw) in SZE_TABLE.iter() {
        let p = run
            .points
            .iter()
            .find(|p| (p.0 - lam).abs() < 1e-9)
            .expect("target hit");
        let dev = (p.1 - ru).abs().max((p.2 - rw).abs()) / fin;
        if dev > worst.0 {
            worst = (dev, lam);
        }
    }
    let last = run.points.last().unwrap();
    let rows = vec![
        CaseResult::with_error(
            &format!("sze_strip max dev @lam={:.2}", worst.1),
            0.0,
            worst.0,
            worst.0,
            0.01,
            mesh,
            run.seconds,
        ),
        CaseResult::relative(
            "sze_strip -u(P_max) vs Sze",
            SZE_TABLE[19].1,
            last.1,
            0.01,
            mesh,
            0.0,
        ),
        CaseResult::relative(
            "sze_strip w(P_max) vs Sze",
            SZE_TABLE[19].2,
            last.2,
            0.01,
            mesh,
            0.0,
        ),
        CaseResult::relative(
            "sze_strip -u(P_max) vs exudyn",
            EXUDYN_TIP.0,
            last.1,
            1e-3,
            mesh,
            0.0,
        ),
        CaseResult::relative(
            "sze_strip w(P_max) vs exudyn",
            EXUDYN_TIP.1,
            last.2,
            1e-3,
            mesh,
            0.0,
        ),
    ];
    (rows, run)
}
