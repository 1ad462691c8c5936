//! Load stepping `λ: 0 → 1` with adaptive increments.
//!
//! Each step solves `r(x, λ_k) = 0` by [`newton_solve`] from a predictor:
//! the last converged state, linearly extrapolated along the previous step
//! (secant predictor) when enabled. Increment control:
//! * converged in ≤ `fast_iterations` → next increment ×1.5 (capped);
//! * failed → restore the last converged state, increment ×0.5, retry;
//! * increment below `min_increment` → [`PathError::IncrementTooSmall`]
//!   carrying the last solver error (never a silent wrong answer).
//!
//! `targets` are load levels the path must hit exactly (e.g. the load
//! factors of a reference table); `λ = 1` is always a target.

use super::linear::{FactorKind, SparseSolver};
use super::newton::{newton_solve, NewtonOptions, NonlinearSystem, SolveError};
use super::timing::Timings;

/// Path-following options.
#[derive(Clone, Debug)]
pub struct PathOptions {
    /// First increment `Δλ`.
    pub initial_increment: f64,
    /// Smallest allowed increment.
    pub min_increment: f64,
    /// Largest allowed increment.
    pub max_increment: f64,
    /// Steps converging within this many iterations grow the increment.
    pub fast_iterations: usize,
    /// Load levels that must be hit exactly (sorted internally).
    pub targets: Vec<f64>,
    /// Secant predictor from the last two converged states.
    pub extrapolate: bool,
    /// Maximum number of attempted steps (including failed ones).
    pub max_attempts: usize,
    /// Newton options of every step.
    pub newton: NewtonOptions,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            initial_increment: 0.1,
            min_increment: 1e-4,
            max_increment: 0.25,
            fast_iterations: 4,
            targets: Vec::new(),
            extrapolate: true,
            max_attempts: 10_000,
            newton: NewtonOptions::default(),
        }
    }
}

/// One converged load step.
#[derive(Clone, Debug)]
pub struct StepRecord {
    /// Step number (1-based, converged steps only).
    pub step: usize,
    /// Load factor reached.
    pub lambda: f64,
    /// Increment used.
    pub increment: f64,
    /// Newton corrections.
    pub iterations: usize,
    /// Final residual norm.
    pub residual: f64,
    /// Factorizations of this step that were not Cholesky.
    pub non_cholesky: usize,
}

/// Path failure.
#[derive(Clone, Debug, PartialEq)]
pub enum PathError {
    /// The increment had to be cut below the minimum.
    IncrementTooSmall {
        /// Last converged load factor.
        lambda: f64,
        /// Increment that failed.
        increment: f64,
        /// Why the last attempt failed.
        cause: SolveError,
    },
    /// `max_attempts` exhausted.
    TooManySteps {
        /// Last converged load factor.
        lambda: f64,
    },
}

impl std::fmt::Display for PathError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}
impl std::error::Error for PathError {}

/// Completed path.
#[derive(Clone, Debug, Default)]
pub struct PathReport {
    /// Converged steps in order.
    pub steps: Vec<StepRecord>,
    /// Failed attempts (increment cuts).
    pub cuts: usize,
    /// Timings of all Newton iterations (failed attempts included).
    pub timings: Timings,
}

/// Follows the load path from the state `x` at `λ = 0` to `λ = 1`; `x` holds
/// the final state on success. `on_step(record, x)` is called after every
/// converged step (outputs, CSV rows).
pub fn solve_path<S: NonlinearSystem>(
    system: &mut S,
    solver: &mut SparseSolver,
    x: &mut [f64],
    opts: &PathOptions,
    mut on_step: impl FnMut(&StepRecord, &[f64]),
) -> Result<PathReport, PathError> {
    let mut targets: Vec<f64> = opts
        .targets
        .iter()
        .copied()
        .filter(|t| *t > 0.0 && *t < 1.0)
        .collect();
    targets.push(1.0);
    targets.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let eps = 1e-12;
    let mut report = PathReport::default();
    let mut lambda = 0.0;
    let mut inc = opts.initial_increment.min(opts.max_increment);
    let mut x_conv = x.to_vec();
    let mut x_prev: Option<(Vec<f64>, f64)> = None; // state and λ before the last step
    let mut attempts = 0;
    while lambda < 1.0 - eps {
        attempts += 1;
        if attempts > opts.max_attempts {
            return Err(PathError::TooManySteps { lambda });
        }
        let next_target = targets
            .iter()
            .copied()
            .find(|t| *t > lambda + eps)
            .unwrap_or(1.0);
        let mut lam_new = (lambda + inc).min(next_target);
        // Avoid a sliver step just before a target.
        if next_target - lam_new < 0.1 * inc {
            lam_new = next_target;
        }
        let step_inc = lam_new - lambda;
        // Predictor.
        x.copy_from_slice(&x_conv);
        if opts.extrapolate {
            if let Some((xp, lp)) = &x_prev {
                let f = step_inc / (lambda - lp);
                for i in 0..x.len() {
                    x[i] += f * (x_conv[i] - xp[i]);
                }
            }
        }
        match newton_solve(system, solver, x, lam_new, &opts.newton) {
            Ok(nr) => {
                report.timings.extend(&nr.timings);
                let rec = StepRecord {
                    step: report.steps.len() + 1,
                    lambda: lam_new,
                    increment: step_inc,
                    iterations: nr.iterations,
                    residual: nr.residual,
                    non_cholesky: nr
                        .factorizations
                        .iter()
                        .filter(|k| **k != FactorKind::Cholesky)
                        .count(),
                };
                system.accept(x);
                on_step(&rec, x);
                report.steps.push(rec);
                x_prev = Some((std::mem::replace(&mut x_conv, x.to_vec()), lambda));
                lambda = lam_new;
                if nr.iterations <= opts.fast_iterations {
                    inc = (inc * 1.5).min(opts.max_increment);
                }
            }
            Err(e) => {
                report.cuts += 1;
                inc *= 0.5;
                if inc < opts.min_increment {
                    x.copy_from_slice(&x_conv);
                    return Err(PathError::IncrementTooSmall {
                        lambda,
                        increment: inc,
                        cause: e,
                    });
                }
            }
        }
    }
    Ok(report)
}
