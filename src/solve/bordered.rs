//! Newton–Raphson under displacement control of one load pattern (a bordered system).
//!
//! Unknowns (x, λ): r(x, λ) = Q_int(x) − λ Q = 0 and g(x) = Qᵀx − U = 0, where Q is the reduced
//! load vector per unit input, so that U is the work-conjugate displacement of the load pattern.
//! Each iteration solves K a = Q and K b = −r with one factorization of the tangent K and sets
//!   Δλ = (−g − Qᵀb)/(Qᵀa),  Δx = b + Δλ a,
//! which stays well posed where K is nearly singular along the soft (mechanism) mode — exactly
//! where load control stalls — and through limit points of λ(U) where K becomes indefinite
//! (the linear solver then falls back from Cholesky to LDLᵀ/LU).

use super::linear::SparseSolver;
use super::newton::{NonlinearSystem, SolveError};

/// Outcome of a converged displacement-controlled solve.
#[derive(Clone, Debug)]
pub struct BorderedReport {
    pub iterations: usize,
    pub residual: f64,
    /// The load factor that holds the prescribed displacement.
    pub lambda: f64,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Solves for (x, λ) with Qᵀx = `u_target`, starting from (`x`, `lambda`); `q` is the reduced load
/// vector of the system (r = Q_int − λ q). Converged when ‖r‖ ≤ tol·(|λ|‖q‖ + reaction) (+ the
/// rounding floor after the first correction) and |g| ≤ tol·(|U| + ‖q‖·‖Δx‖).
#[allow(clippy::too_many_arguments)]
pub fn bordered_solve<S: NonlinearSystem>(
    system: &mut S,
    solver: &mut SparseSolver,
    x: &mut [f64],
    lambda: &mut f64,
    q: &[f64],
    u_target: f64,
    tol: f64,
    max_iterations: usize,
) -> Result<BorderedReport, SolveError> {
    let n = x.len();
    let mut r = vec![0.0; n];
    let mut a = vec![0.0; n];
    let mut b = vec![0.0; n];
    let qn = dot(q, q).sqrt();
    for it in 0..=max_iterations {
        let norms = system.residual_and_tangent(x, *lambda, &mut r);
        if !norms.residual.is_finite() {
            return Err(SolveError::Diverged { iteration: it });
        }
        let g = dot(q, x) - u_target;
        let scale = lambda.abs() * qn + norms.reaction;
        let floor = if it > 0 { norms.floor } else { 0.0 };
        let gscale = u_target.abs().max(1e-30);
        if it > 0 && norms.residual <= tol * scale + floor && g.abs() <= tol * gscale {
            return Ok(BorderedReport {
                iterations: it,
                residual: norms.residual,
                lambda: *lambda,
            });
        }
        if it == max_iterations {
            return Err(SolveError::NotConverged {
                iterations: it,
                residual: norms.residual,
            });
        }
        solver
            .factorize(system.tangent_values())
            .map_err(SolveError::Linear)?;
        a.copy_from_slice(q);
        solver.solve_in_place(&mut a).map_err(SolveError::Linear)?;
        for i in 0..n {
            b[i] = -r[i];
        }
        solver.solve_in_place(&mut b).map_err(SolveError::Linear)?;
        let qa = dot(q, &a);
        if qa == 0.0 || !qa.is_finite() {
            return Err(SolveError::Diverged { iteration: it });
        }
        let dl = (-g - dot(q, &b)) / qa;
        for i in 0..n {
            x[i] += b[i] + dl * a[i];
        }
        *lambda += dl;
    }
    unreachable!("the loop returns")
}
