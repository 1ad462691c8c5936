//! Parallelogram-element checks.
//!
//! * Patch tests on a 3×3 mesh of a parallelogram with a 60° angle
//!   (|A| = 2, |B| = 1.5): rigid motion → zero force; affine membrane field →
//!   zero interior residual and exact strains; equal edge moments on all four
//!   edges (a uniform isotropic moment `M = m I`) → constant curvature
//!   `κ11 = κ22 = m / (D (1 + ν))`, `κ12 = 0`.
//! * Morley's skew plate: simply supported rhombus, 30° acute corners, ν = 0.3,
//!   uniform load, centre deflection 4.08·10⁻⁴ q L⁴ / D (Morley, L.S.D., 1963,
//!   *Skew Plates and Structures*, Pergamon; reference README). The obtuse
//!   corners are singular, so convergence is slow.
//! * The Sze strip rotated by 30° about z reproduces the unrotated tip response.

use std::time::Instant;

use nalgebra::{Rotation3, Vector3};

use super::CaseResult;
use crate::element::PlateMaterial;
use crate::mesh::{slot, Facet};
use crate::problem::{EdgeSupport, Load, NodeCoord, PlateProblem, StaticModel};
use crate::solve::newton::NonlinearSystem;
use crate::solve::{newton_solve, NewtonOptions, SparseSolver};

fn skew_facet(n: usize) -> Facet {
    skew_facet_angle(n, 60.0)
}

fn skew_facet_angle(n: usize, deg: f64) -> Facet {
    let ang = deg.to_radians();
    Facet {
        origin: Vector3::new(0.3, -0.2, 0.0),
        a: Vector3::new(2.0, 0.0, 0.0),
        b: Vector3::new(1.5 * ang.cos(), 1.5 * ang.sin(), 0.0),
        nx: n,
        ny: n,
        grading: 1.0,
        refine: [crate::mesh::facet::Refine::Both; 2],
    }
}

fn material() -> PlateMaterial {
    PlateMaterial {
        young: 1.0e6,
        poisson: 0.3,
        thickness: 0.01,
        density: 1.0,
    }
}

/// Rigid motion (rotation 40° about an oblique axis + translation): max |Q_s| / (E h L).
pub fn rigid_motion() -> f64 {
    let model = StaticModel::new(&PlateProblem::single(skew_facet(3), material()));
    let rot = Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8)),
        40f64.to_radians(),
    );
    let t = Vector3::new(0.7, -1.1, 2.3);
    let q0 = model.mesh.reference_coordinates();
    let mut q = q0.clone();
    for n in 0..model.mesh.num_nodes {
        let p = |k: usize| {
            Vector3::new(
                q0[slot(n, 3 * k)],
                q0[slot(n, 3 * k + 1)],
                q0[slot(n, 3 * k + 2)],
            )
        };
        let (r, gx, gy) = (rot * p(0) + t, rot * p(1), rot * p(2));
        for c in 0..3 {
            q[slot(n, c)] = r[c];
            q[slot(n, 3 + c)] = gx[c];
            q[slot(n, 6 + c)] = gy[c];
        }
    }
    let f = model.full_elastic_force(&q);
    let m = material();
    f.iter().fold(0.0f64, |a, v| a.max(v.abs())) / (m.young * m.thickness * 2.0)
}

/// Affine membrane field `r = F X` (F = I + H): returns
/// (max interior |Q_s| / max boundary |Q_s|, max strain error / strain scale).
pub fn constant_membrane_strain() -> (f64, f64) {
    let model = StaticModel::new(&PlateProblem::single(skew_facet(3), material()));
    let h = nalgebra::Matrix3::new(1e-3, 4e-4, 0.0, -2e-4, -6e-4, 0.0, 0.0, 0.0, 0.0);
    let fm = nalgebra::Matrix3::identity() + h;
    let q0 = model.mesh.reference_coordinates();
    let mut q = q0.clone();
    for n in 0..model.mesh.num_nodes {
        for k in 0..3 {
            let v = Vector3::new(
                q0[slot(n, 3 * k)],
                q0[slot(n, 3 * k + 1)],
                q0[slot(n, 3 * k + 2)],
            );
            let w = fm * v;
            for c in 0..3 {
                q[slot(n, 3 * k + c)] = w[c];
            }
        }
    }
    let f = model.full_elastic_force(&q);
    let fmesh = &model.mesh.facets[0];
    let mut boundary = vec![false; fmesh.num_nodes()];
    for e in 0..4 {
        for n in fmesh.edge_nodes(e) {
            boundary[n] = true;
        }
    }
    let (mut fi, mut fb) = (0.0f64, 0.0f64);
    for n in 0..fmesh.num_nodes() {
        for c in 0..9 {
            let v = f[slot(n, c)].abs();
            if boundary[n] {
                fb = fb.max(v)
            } else {
                fi = fi.max(v)
            }
        }
    }
    // Exact Green–Lagrange strain in the frame e1 = Â, e2 ⊥ Â in-plane.
    let e1 = fmesh.a_hat;
    let e2 = Vector3::z().cross(&e1);
    let c = fm.transpose() * fm;
    let ex = Vector3::new(
        0.5 * (e1.dot(&(c * e1)) - 1.0),
        0.5 * (e2.dot(&(c * e2)) - 1.0),
        e1.dot(&(c * e2)),
    );
    let mut err = 0.0f64;
    for (ei, el) in model.elements.iter().enumerate() {
        let e = model.mesh.gather(&q, &model.element_slots[ei]);
        for &(xi, eta) in &[(0.5, 0.5), (0.1, 0.8), (0.9, 0.2)] {
            let (eps, _) = el.membrane_strain_and_curvature(&e, xi, eta);
            err = err.max((eps - ex).amax());
        }
    }
    (fi / fb, err / ex.amax())
}

/// Edge moments `m` on all four edges (sign so that the moment about the
/// counter-clockwise tangent is the same everywhere): max relative deviation
/// of the curvature from `(k, k, 0)`, `k = m/(D(1+ν))`, over a 3×3 skew mesh.
pub fn constant_curvature() -> f64 {
    constant_curvature_angle(60.0)
}

/// [`constant_curvature`] on a parallelogram with angle `deg` (degrees).
pub fn constant_curvature_angle(deg: f64) -> f64 {
    let mat = material();
    let d = mat.flexural_rigidity();
    let k = 1e-6; // small: linear regime
    let m = k * d * (1.0 + mat.poisson);
    let mut p = PlateProblem::single(skew_facet_angle(3, deg), mat);
    // CCW traversal: edges 0, 1 run along +Â, +B̂; edges 2, 3 along −Â, −B̂.
    for (edge, s) in [(0, 1.0), (1, 1.0), (2, -1.0), (3, -1.0)] {
        p.loads.push(Load::EdgeMoment {
            facet: 0,
            edge,
            moment_per_length: s * m,
        });
    }
    // Statically determinate out-of-plane support: w at three corners.
    let fm = crate::mesh::FacetMesh::new(&p.facets[0]);
    for c in [0, 1, 3] {
        p.fixes.push(NodeCoord {
            facet: 0,
            node: fm.corner_node(c),
            coord: 2,
        });
    }
    p.remove_inplane_rigid = true;
    let mut model = StaticModel::new(&p);
    let mut solver = SparseSolver::new(&model.pattern).unwrap();
    let mut x = model.initial_state();
    newton_solve(
        &mut model,
        &mut solver,
        &mut x,
        1.0,
        &NewtonOptions::default(),
    )
    .expect("converges");
    let q = model.coordinates(&x);
    let mut err = 0.0f64;
    for (ei, el) in model.elements.iter().enumerate() {
        let e = model.mesh.gather(&q, &model.element_slots[ei]);
        for &(xi, eta) in &[(0.5, 0.5), (0.1, 0.8), (0.9, 0.2)] {
            let (_, kap) = el.membrane_strain_and_curvature(&e, xi, eta);
            let s = kap[0].signum();
            err = err.max((s * kap - Vector3::new(k, k, 0.0)).amax() / k);
        }
    }
    err
}

/// Grading exponent of the Morley benchmark's graded meshes.
pub const MORLEY_GRADING: f64 = 4.0;

/// Morley centre deflection ratio `w D/(q L⁴)` on an `n × n` mesh (n even).
pub fn morley(n: usize) -> f64 {
    morley_angle(n, 30.0)
}

/// Centre deflection `w D/(q L⁴)` of the simply supported rhombus of side 1
/// with angle `deg` between the edges (same code path as [`morley`]).
pub fn morley_angle(n: usize, deg: f64) -> f64 {
    morley_graded(n, deg, 1.0)
}

/// [`morley_angle`] on a mesh graded towards the corners with exponent `grading`
/// (see [`crate::mesh::facet::grading_fractions`]; the centre stays a node).
pub fn morley_graded(n: usize, deg: f64, grading: f64) -> f64 {
    let ang = deg.to_radians();
    let facet = Facet {
        origin: Vector3::zeros(),
        a: Vector3::new(1.0, 0.0, 0.0),
        b: Vector3::new(ang.cos(), ang.sin(), 0.0),
        nx: n,
        ny: n,
        grading,
        refine: [crate::mesh::facet::Refine::Both; 2],
    };
    let mat = material();
    let d = mat.flexural_rigidity();
    let q = 1e-6 * mat.thickness * d / 4.08e-4;
    let mut p = PlateProblem::single(facet, mat);
    p.supports = vec![[EdgeSupport::SimplySupported; 4]];
    p.remove_inplane_rigid = true;
    p.loads.push(Load::Pressure {
        facet: 0,
        traction: Vector3::new(0.0, 0.0, q),
    });
    let mut model = StaticModel::new(&p);
    let mut solver = SparseSolver::new(&model.pattern).unwrap();
    let mut x = model.initial_state();
    if grading == 1.0 {
        newton_solve(
            &mut model,
            &mut solver,
            &mut x,
            1.0,
            &NewtonOptions::default(),
        )
        .expect("converges");
    } else {
        // On graded meshes the Newton rounding floor ε√n·max K_ii·max|q| is
        // dominated by the tiny corner elements (≈ 60 vs a load norm ≈ 8e-8 at
        // 32×32, p = 4) and accepts the undeformed state. The problem is
        // linear at this load (w ≈ 1e-6 h), so take two tangent steps instead.
        let mut r = vec![0.0; model.num_unknowns()];
        for _ in 0..2 {
            model.residual_and_tangent(&x, 1.0, &mut r);
            solver
                .factorize(model.tangent_values())
                .expect("factorizes");
            solver.solve_in_place(&mut r).expect("solves");
            for (xi, ri) in x.iter_mut().zip(&r) {
                *xi -= ri;
            }
        }
    }
    let c = model
        .mesh
        .global_node(0, model.mesh.facets[0].node(n / 2, n / 2));
    model.coordinates(&x)[slot(c, 2)] * d / q
}

/// All rows of this module.
pub fn cases(morley_meshes: &[usize]) -> Vec<CaseResult> {
    let mut rows = Vec::new();
    let t = Instant::now();
    let r = rigid_motion();
    rows.push(CaseResult::with_error(
        "patch rigid motion |Q|/(EhL)",
        0.0,
        r,
        r,
        1e-10,
        "3x3 skew60",
        t.elapsed().as_secs_f64(),
    ));
    let t = Instant::now();
    let (fi, es) = constant_membrane_strain();
    let sec = t.elapsed().as_secs_f64();
    rows.push(CaseResult::with_error(
        "patch membrane interior/bdry Q",
        0.0,
        fi,
        fi,
        1e-9,
        "3x3 skew60",
        sec,
    ));
    rows.push(CaseResult::with_error(
        "patch membrane strain error",
        0.0,
        es,
        es,
        1e-9,
        "3x3 skew60",
        0.0,
    ));
    let t = Instant::now();
    let kc = constant_curvature();
    rows.push(CaseResult::with_error(
        "patch const curvature rel err",
        0.0,
        kc,
        kc,
        1e-4,
        "3x3 skew60",
        t.elapsed().as_secs_f64(),
    ));
    // Uniform meshes: informational. The obtuse (150°) corners carry the
    // singularity w ~ r^(π/β) = r^1.2, so the centre deflection converges only
    // like h^(2(π/β−1)) = h^0.4 (observed ratio ≈ 1.4 per halving) for any
    // element on uniform meshes; this element reaches −5.6 % at 256×256.
    // Graded meshes (power grading p = 4 towards the corners) restore fast
    // convergence; the pass criterion is on those.
    for (grading, name, tol_last) in [
        (1.0, "morley skew30 uniform (info)", f64::INFINITY),
        (MORLEY_GRADING, "morley skew30 graded p=4", 0.02),
    ] {
        let mut prev: Option<(usize, f64)> = None;
        for &n in morley_meshes {
            let t = Instant::now();
            let a = morley_graded(n, 30.0, grading);
            let sec = t.elapsed().as_secs_f64();
            let tol = if n == *morley_meshes.last().unwrap() {
                tol_last
            } else {
                f64::INFINITY
            };
            let mesh = if grading == 1.0 {
                format!("{n}x{n} rhombus30")
            } else {
                format!("{n}x{n} graded")
            };
            rows.push(CaseResult::relative(name, 4.08e-4, a, tol, &mesh, sec));
            if let Some((_, pa)) = prev {
                let ratio = (pa - 4.08e-4) / (a - 4.08e-4);
                rows.push(CaseResult::with_error(
                    "morley err ratio (info)",
                    0.0,
                    ratio,
                    0.0,
                    f64::INFINITY,
                    &mesh,
                    0.0,
                ));
            }
            prev = Some((n, a));
        }
    }
    // Rotated strip.
    let t = Instant::now();
    let base = super::strip::run(0.0, 16);
    let rot = super::strip::run(30f64.to_radians(), 16);
    let sec = t.elapsed().as_secs_f64();
    let (b, r) = (base.points.last().unwrap(), rot.points.last().unwrap());
    let mag = (b.1 * b.1 + b.2 * b.2).sqrt();
    let dev = base
        .points
        .iter()
        .zip(&rot.points)
        .map(|(p, q)| (p.1 - q.1).abs().max((p.2 - q.2).abs()))
        .fold(0.0f64, f64::max)
        / mag;
    rows.push(CaseResult::with_error(
        "sze_strip rotated 30deg max dev",
        0.0,
        dev,
        dev,
        1e-6,
        "16x1 rotated",
        sec,
    ));
    rows.push(CaseResult::relative(
        "sze_strip rotated w(P_max)",
        b.2,
        r.2,
        1e-6,
        "16x1 rotated",
        0.0,
    ));
    rows
}
