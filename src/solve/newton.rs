//! Newton–Raphson for `r(x, λ) = Q_s(x) − λ Q_ext = 0` at fixed `λ`.
//!
//! Iteration `k`: assemble `r_k`, `K_k = ∂r/∂x`; solve `K_k Δx = −r_k`;
//! energy norm `e_k = |Δxᵀ r_k|`. Converged when
//!
//! * `‖r_k‖ ≤ tol_r · (‖λ Q_ext‖ + reaction scale)` — the reaction scale is
//!   the norm of the internal forces on eliminated (fixed) coordinates, so
//!   that problems loaded only through supports still have a force scale; and
//!   A floating-point floor [`ResidualNorms::floor`] is added to the bound.
//! * `e_k ≤ tol_e · e_0` (`e_0` the energy norm of the first iteration of the
//!   step; waived once the residual is below the rounding floor), which guards against small residuals with large corrections
//!   (mixed force/moment units of the gradient coordinates).
//!
//! The update `x ← x + αΔx` uses a backtracking line search: `α = 1, ½, ¼, …`
//! is accepted as soon as the residual norm decreases (Armijo-like,
//! `‖r(α)‖ ≤ (1 − 10⁻⁴α)‖r_k‖`) or the energy slope `|Δxᵀ r(x + αΔx)|` drops
//! below `0.8 |Δxᵀ r_k|` (the residual norm may rise on a good Newton step in
//! strongly nonlinear bending, while the energy along the direction falls).
//! If no trial is acceptable the best one is taken; a diverging iteration then
//! surfaces as [`SolveError::NotConverged`], never as a silent answer.

use std::time::Instant;

use super::linear::{FactorKind, LinearError, SparseSolver};
use super::timing::{IterationTiming, Timings};
use crate::assembly::SparsePattern;

/// Norms returned by a residual evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub struct ResidualNorms {
    /// `‖r(x, λ)‖` over the free unknowns.
    pub residual: f64,
    /// `‖λ Q_ext‖` (reduced external load at this level).
    pub load: f64,
    /// Norm of the internal forces on fixed coordinates (reaction scale).
    pub reaction: f64,
    /// Floating-point floor of the residual: the residual of an exact solution
    /// cannot be smaller than the rounding of its largest terms (stiffness ×
    /// coordinate magnitude); without it, tiny loads on stiff membranes could
    /// never converge. The model supplies it (0 = none).
    pub floor: f64,
}

/// A discretised static problem the solvers can drive.
pub trait NonlinearSystem {
    /// Number of free unknowns.
    fn num_unknowns(&self) -> usize;
    /// Sparse pattern of the tangent (lower CSC).
    fn pattern(&self) -> &SparsePattern;
    /// Writes `r(x, λ)` into `r`.
    fn residual(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms;
    /// Writes `r(x, λ)` into `r` and refills the tangent values in place.
    fn residual_and_tangent(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms;
    /// Lower-triangle tangent values from the last `residual_and_tangent`.
    fn tangent_values(&self) -> &[f64];
    /// `x` is a converged state of the path: a system whose residual is continued along the
    /// path (an angle that passes ±π) takes its branch from here. Default: nothing.
    fn accept(&mut self, _x: &[f64]) {}
}

/// Newton options.
#[derive(Clone, Copy, Debug)]
pub struct NewtonOptions {
    /// Relative residual tolerance `tol_r`.
    pub tol_residual: f64,
    /// Relative energy tolerance `tol_e`.
    pub tol_energy: f64,
    /// Maximum iterations per solve.
    pub max_iterations: usize,
    /// Maximum number of halvings in the line search (0 = full steps only).
    pub max_line_search: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol_residual: 1e-8,
            tol_energy: 1e-12,
            max_iterations: 30,
            max_line_search: 6,
        }
    }
}

/// Typed solver failures.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// Iteration limit reached.
    NotConverged {
        /// Iterations performed.
        iterations: usize,
        /// Residual norm at the end.
        residual: f64,
    },
    /// Residual became NaN/∞ (e.g. a degenerate element configuration).
    Diverged {
        /// Iteration at which it happened.
        iteration: usize,
    },
    /// The linear solver failed.
    Linear(LinearError),
    /// An iterate moved farther from the start than the caller allows
    /// ([`super::minimize::MinimizeOptions::max_travel`]): the solution it would reach is one
    /// the caller discards anyway (a jump it cuts), so the rest of the work is saved.
    Travelled {
        /// Iteration at which it happened.
        iteration: usize,
        /// Largest node motion from the start (m).
        motion: f64,
    },
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}
impl std::error::Error for SolveError {}

/// Outcome of a converged Newton solve.
#[derive(Clone, Debug)]
pub struct NewtonReport {
    /// Newton iterations (tangent factorizations) performed.
    pub iterations: usize,
    /// Final residual norm.
    pub residual: f64,
    /// Convergence scale `‖λQ_ext‖ + reaction`.
    pub scale: f64,
    /// Final energy norm `|Δxᵀ r|`.
    pub energy: f64,
    /// Factorization kind of every iteration (anything but `Cholesky` means
    /// the tangent was not positive definite).
    pub factorizations: Vec<FactorKind>,
    /// Per-iteration timings.
    pub timings: Timings,
}

/// Solves `r(x, λ) = 0` starting from `x` (updated in place).
pub fn newton_solve<S: NonlinearSystem>(
    system: &mut S,
    solver: &mut SparseSolver,
    x: &mut [f64],
    lambda: f64,
    opts: &NewtonOptions,
) -> Result<NewtonReport, SolveError> {
    let n = system.num_unknowns();
    assert_eq!(x.len(), n);
    // Work vectors: allocated once per solve, reused by every iteration.
    let mut r = vec![0.0; n];
    let mut dx = vec![0.0; n];
    let mut xt = vec![0.0; n];
    let mut rt = vec![0.0; n];
    let mut report = NewtonReport {
        iterations: 0,
        residual: f64::NAN,
        scale: 0.0,
        energy: f64::NAN,
        factorizations: Vec::new(),
        timings: Timings::default(),
    };
    let mut e0 = 0.0;
    for it in 0..=opts.max_iterations {
        let mut tm = IterationTiming::default();
        let t = Instant::now();
        let norms = system.residual_and_tangent(x, lambda, &mut r);
        tm.assembly = t.elapsed();
        if !norms.residual.is_finite() {
            return Err(SolveError::Diverged { iteration: it });
        }
        let scale = (norms.load + norms.reaction).max(f64::MIN_POSITIVE);
        if std::env::var_os("STATICS_DEBUG").is_some() {
            eprintln!("newton it {it}: {norms:?}");
        }
        report.residual = norms.residual;
        report.scale = scale;
        if norms.residual == 0.0 {
            report.energy = 0.0;
            report.timings.iterations.push(tm);
            return Ok(report);
        }
        if it == opts.max_iterations {
            report.timings.iterations.push(tm);
            break;
        }
        let t = Instant::now();
        let kind = solver
            .factorize(system.tangent_values())
            .map_err(SolveError::Linear)?;
        tm.factorization = t.elapsed();
        report.factorizations.push(kind);
        let t = Instant::now();
        for i in 0..n {
            dx[i] = -r[i];
        }
        solver.solve_in_place(&mut dx).map_err(SolveError::Linear)?;
        tm.solve = t.elapsed();
        let energy = dot(&dx, &r).abs();
        if it == 0 {
            e0 = energy;
        }
        report.energy = energy;
        // Below the rounding floor the energy norm is noise too, so it cannot be required.
        // The floor only counts after a correction: a start whose residual merely hides under
        // the floor (tiny loads on stiff small elements) must still take a Newton step, never be
        // returned unchanged as converged.
        let floor = if it > 0 { norms.floor } else { 0.0 };
        if norms.residual <= opts.tol_residual * scale + floor
            && (energy <= opts.tol_energy * e0 || (it > 0 && norms.residual <= norms.floor))
        {
            report.timings.iterations.push(tm);
            return Ok(report);
        }
        report.iterations = it + 1;

        // Backtracking line search.
        let t = Instant::now();
        let slope0 = dot(&dx, &r).abs();
        let mut alpha = 1.0;
        let mut best = (f64::INFINITY, 1.0);
        let mut accepted = None;
        for _ in 0..=opts.max_line_search {
            for i in 0..n {
                xt[i] = x[i] + alpha * dx[i];
            }
            let nt = system.residual(&xt, lambda, &mut rt);
            if nt.residual.is_finite() {
                if nt.residual < best.0 {
                    best = (nt.residual, alpha);
                }
                let slope = dot(&dx, &rt).abs();
                if nt.residual <= (1.0 - 1e-4 * alpha) * norms.residual
                    || slope <= 0.8 * slope0
                    || nt.residual <= opts.tol_residual * scale + nt.floor
                {
                    accepted = Some(alpha);
                    break;
                }
            }
            alpha *= 0.5;
        }
        let alpha = accepted.unwrap_or(best.1);
        for i in 0..n {
            x[i] += alpha * dx[i];
        }
        tm.line_search = t.elapsed();
        report.timings.iterations.push(tm);
    }
    Err(SolveError::NotConverged {
        iterations: report.iterations,
        residual: report.residual,
    })
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
