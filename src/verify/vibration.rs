//! Free vibration of a cantilever (clamped–free–free–free) square plate, ν = 0.3.
//!
//! Reference (`/work/shared/reference/README.md`): converged Ritz frequency
//! parameters `λ = ω a² √(ρh/D)` = 3.471, 8.506, 21.28, 27.20, 30.96, 54.19
//! (Leissa 1969, NASA SP-160, lists 3.4917 … 54.443, 0.2–0.7 % high).
//!
//! `K` is the tangent at the flat reference, `M` the consistent mass. At the
//! flat state the linear problem decouples into membrane and bending parts,
//! so all in-plane coordinates (x, y of r, r_x, r_y) are fixed and only the
//! out-of-plane ones (z of r, r_x, r_y) remain; the clamped edge x = 0 has all
//! 9 coordinates fixed. The dense generalized symmetric eigenproblem
//! `K φ = ω² M φ` is reduced with the Cholesky factor of `M`:
//! `L⁻¹ K L⁻ᵀ ψ = ω² ψ`.

use std::time::Instant;

use super::CaseResult;
use crate::problem::{EdgeSupport, NodeCoord, PlateProblem, StaticModel};

/// Reference frequency parameters.
pub const LAMBDA_REF: [f64; 6] = [3.471, 8.506, 21.28, 27.20, 30.96, 54.19];

/// First `k` frequency parameters of the CFFF plate on an `n × n` mesh.
pub fn frequency_parameters(n: usize, k: usize) -> Vec<f64> {
    let mat = super::kirchhoff::material();
    let mut p = PlateProblem::single(super::kirchhoff::unit_square(n), mat);
    p.supports = vec![[
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::Free,
        EdgeSupport::FullyFixed,
    ]];
    for node in 0..(n + 1) * (n + 1) {
        for coord in [0, 1, 3, 4, 6, 7] {
            p.fixes.push(NodeCoord {
                facet: 0,
                node,
                coord,
            });
        }
    }
    let mut model = StaticModel::new(&p);
    let x0 = model.initial_state();
    let kd = model.dense_tangent(&x0);
    let md = model.mass_matrix().to_dense(&model.pattern);
    let l = md.cholesky().expect("mass matrix is SPD").l();
    let li = l.clone().try_inverse().expect("invertible");
    let c = &li * kd * li.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let mut ev: Vec<f64> = c.symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let scale = (mat.density * mat.thickness / mat.flexural_rigidity()).sqrt(); // a = 1
    ev.iter()
        .take(k)
        .map(|w2| w2.max(0.0).sqrt() * scale)
        .collect()
}

/// Rows: the six modes on an `n × n` mesh, tolerance 1 %.
pub fn cases(n: usize) -> Vec<CaseResult> {
    let t = Instant::now();
    let lam = frequency_parameters(n, 6);
    let sec = t.elapsed().as_secs_f64();
    let mesh = format!("{n}x{n} z-only");
    (0..6)
        .map(|i| {
            CaseResult::relative(
                &format!("cfff_plate lambda_{}", i + 1),
                LAMBDA_REF[i],
                lam[i],
                0.01,
                &mesh,
                if i == 0 { sec } else { 0.0 },
            )
        })
        .collect()
}
